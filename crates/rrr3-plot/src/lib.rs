//! # rrr3-plot: figures, atlas figures and animations
//!
//! The drawing layer of rrr3, built on `rrr3-geometry` (the platform), `rrr3-control` (the
//! reference path), `rrr3-analysis` (the maps of S it draws: the atlas grid, the
//! (path, α) map, contours) and `rrr3-sim` (run records, stop reasons, scenario files). It
//! draws with plotters to SVG and PNG (text through a bundled DejaVu Sans, so no system font
//! is needed) and encodes GIFs with the `gif` crate. It computes no map itself: the numbers
//! come from `rrr3-analysis`.
//!
//! - Run figures ([`write_run_figures`]): the paper's figs. 4–8 (path, errors in mm, α(t),
//!   S(t) beside S at fixed α0 along the same path, torques) and the S(x, y) contour
//!   snapshots of figs. 2, 9 and 10, plus the |S|(path position, α) map with the α the
//!   controller took. A failed run is drawn up to its last record with `FAILED: <reason>`
//!   in every title.
//! - Atlas figures: `S(x, y)` at one α and working mode ([`write_atlas_xy`]), the eight
//!   working modes side by side ([`write_atlas_modes`]) and `S` over (path position, α)
//!   ([`write_atlas_path`]), from `rrr3_analysis::atlas_grid`, `rrr3_analysis::contours` and
//!   `rrr3_analysis::path_alpha_map`.
//! - The animation ([`write_animation`]): base, legs, platform, the path and the trace, and
//!   the S = 0 curve of the current α.
//!
//! It deliberately knows nothing about integrating a run or parsing command lines: runs come
//! in as records ([`RunData`]), from memory or from the `timeseries.csv` that `rrr3 run`
//! writes.
//!
//! ```
//! use rrr3_analysis::Region;
//! use rrr3_plot::PlotError;
//! // The analysis layer's errors reach a figure's caller wrapped, with their data.
//! let empty = Region { x_min: 1.0, x_max: 0.0, y_min: 0.0, y_max: 1.0 };
//! assert!(matches!(
//!     empty.validate().map_err(PlotError::from),
//!     Err(PlotError::Analysis(rrr3_analysis::AnalysisError::EmptyRegion { .. }))
//! ));
//! ```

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
pub use data::{RunData, RunStatus};
pub use error::PlotError;
pub use figures::{PAPER_SNAPSHOTS, RunContext, RunFigureOptions, Snapshots, write_run_figures};
pub use render::{FigureFile, Formats};
/// The region type of [`AtlasOptions::region`].
pub use rrr3_analysis::Region;

mod matrix;
pub use matrix::{CellOutcome, ColumnGroup, SuccessMatrix, write_success_matrix};
mod sweep_fig;
pub use sweep_fig::{SweepAxis, SweepCell, SweepFigure, write_sweep_figures};
