#![doc = include_str!("../README.md")]
//! ## The API
//!
//! Built on `rrr3-geometry` (the platform and its legs), `rrr3-analysis` (the types of the
//! maps it draws) and `rrr3-sim` (run records, stop reasons, scenario files).
//!
//! Plot never computes a map: it draws what analysis computed. Every grid of S, every S = 0
//! curve, the path and each record's distance along it come in finished, as
//! `rrr3-analysis` values; what this crate decides is which records a figure shows and the
//! shape of its plotting area, and it says so in a spec for the analysis layer to compute:
//!
//! - Run figures ([`write_run_figures`], [`RunContext`], [`RunFigureOptions`], [`Snapshots`])
//!   over the [`RunMaps`] that `rrr3_analysis::run_maps` computes from
//!   [`RunFigureOptions::map_spec`].
//! - Atlas figures: [`write_atlas_xy`] of a [`SnapshotMap`] (`rrr3_analysis::snapshot_map`
//!   over a region of shape [`ATLAS_XY_ASPECT`]), [`write_atlas_modes`] of the eight
//!   (`rrr3_analysis::mode_maps`, [`ATLAS_MODES_ASPECT`]), [`write_atlas_path`] and
//!   [`write_corridor_figure`] of a [`PathMapDegrees`] (`rrr3_analysis::path_map_degrees` of
//!   [`atlas_path_map_spec`] or [`corridor_map_spec`]), a run on them as a [`PathTrace`].
//! - The animation ([`write_animation`], [`AnimationOptions`]), each frame's background from
//!   a [`FrameBackground`] callback (normally `rrr3_analysis::snapshot_map`).
//! - The success matrix of a controller study ([`write_success_matrix`]).
//!
//! Runs come in as [`RunData`], from memory or from a `timeseries.csv`. Errors are [`PlotError`].

mod animate;
mod atlas_fig;
mod colour;
mod data;
mod error;
mod figures;
mod font;
mod raster;
mod render;

pub use animate::{
    ANIMATION_PATH_SAMPLES, AnimationInfo, AnimationOptions, FrameBackground, write_animation,
};
pub use atlas_fig::{
    ATLAS_MODES_ASPECT, ATLAS_XY_ASPECT, CorridorPanel, PathTrace, atlas_path_map_spec,
    corridor_map_spec, write_atlas_modes, write_atlas_path, write_atlas_xy, write_corridor_figure,
    write_corridor_pair,
};
pub use data::{READ_DIR_MAX_RECORDS, RunData, RunStatus};
pub use error::PlotError;
pub use figures::{
    PAPER_SNAPSHOTS, PATH_SAMPLES, RunContext, RunFigureOptions, SNAPSHOT_ASPECT, Snapshots,
    write_run_figures,
};
pub use render::{FigureFile, Formats};
/// The analysis layer's types in this crate's signatures (the maps it draws and the specs it
/// asks them by).
pub use rrr3_analysis::{
    AnalysisError, CorridorGrid, PathMapDegrees, PathMapSpec, Region, RunMapSpec, RunMaps,
    SnapshotMap,
};

mod design_fig;
pub use design_fig::{
    DesignPareto, DesignRobot, DesignRobots, write_design_pareto, write_design_robots,
};
mod matrix;
pub use matrix::{CellOutcome, ColumnGroup, SuccessMatrix, write_success_matrix};
mod sweep_fig;
mod work_precision;
pub use sweep_fig::{SweepAxis, SweepCell, SweepFigure, write_sweep_figures};
pub use work_precision::{
    WorkPrecision, WorkPrecisionPoint, WorkPrecisionSeries, write_work_precision,
};
