#![doc = include_str!("../README.md")]
//! ## The API
//!
//! Built on `rrr3-geometry` (the platform), `rrr3-control` (the reference path), `rrr3-analysis`
//! (the maps of S it draws) and `rrr3-sim` (run records, stop reasons, scenario files).
//!
//! - Run figures ([`write_run_figures`], [`RunContext`], [`RunFigureOptions`], [`Snapshots`]).
//! - Atlas figures: [`write_atlas_xy`], [`write_atlas_modes`], [`write_atlas_path`] and
//!   [`write_corridor_figure`], from `rrr3_analysis::atlas_grid`, `rrr3_analysis::contours`,
//!   `rrr3_analysis::path_alpha_map` and `rrr3_analysis::corridor`.
//! - The animation ([`write_animation`], [`AnimationOptions`]).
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

pub use animate::{AnimationInfo, AnimationOptions, write_animation};
pub use atlas_fig::{
    AtlasOptions, write_atlas_modes, write_atlas_path, write_atlas_xy, write_corridor_figure,
};
pub use data::{READ_DIR_MAX_RECORDS, RunData, RunStatus};
pub use error::PlotError;
pub use figures::{PAPER_SNAPSHOTS, RunContext, RunFigureOptions, Snapshots, write_run_figures};
pub use render::{FigureFile, Formats};
/// The region type of [`AtlasOptions::region`].
pub use rrr3_analysis::Region;

mod matrix;
pub use matrix::{CellOutcome, ColumnGroup, SuccessMatrix, write_success_matrix};
mod sweep_fig;
mod work_precision;
pub use sweep_fig::{SweepAxis, SweepCell, SweepFigure, write_sweep_figures};
pub use work_precision::{
    WorkPrecision, WorkPrecisionPoint, WorkPrecisionSeries, write_work_precision,
};
