//! # rrr3-plot: figures, the singularity atlas and animations
//!
//! The top library layer of rrr3, built on `rrr3-geometry` (IK, S, the platform),
//! `rrr3-control` (the reference path) and `rrr3-sim` (run records, stop reasons, scenario
//! files). It draws with plotters to SVG and PNG (text through a bundled DejaVu Sans, so no
//! system font is needed) and encodes GIFs with the `gif` crate.
//!
//! - Run figures ([`write_run_figures`]): the paper's figs. 4–8 (path, errors in mm, α(t),
//!   S(t) beside S at fixed α0 along the same path, torques) and the S(x, y) contour
//!   snapshots of figs. 2, 9 and 10, plus the |S|(path position, α) map with the α the
//!   controller took. A failed run is drawn up to its last record with `FAILED: <reason>`
//!   in every title.
//! - The atlas ([`atlas`]): `S(x, y)` at one α and working mode on a grid
//!   ([`atlas::atlas_grid`], one closed-form IK per node; unreachable nodes are `None`, never
//!   `S = 0`), its zero curves by marching squares ([`atlas::contours`]), and `S` over
//!   (path position, α) ([`atlas::path_alpha_map`]); figures [`write_atlas_xy`],
//!   [`write_atlas_modes`], [`write_atlas_path`].
//! - The animation ([`write_animation`]): base, legs, platform, the path and the trace, and
//!   the S = 0 curve of the current α.
//!
//! It deliberately knows nothing about integrating a run or parsing command lines: runs come
//! in as records ([`RunData`]), from memory or from the `timeseries.csv` that `rrr3 run`
//! writes.
//!
//! ```
//! use rrr3_geometry::{Manipulator, WorkingMode};
//! use rrr3_plot::atlas::{atlas_grid, s_by_ik, Region};
//! let m = Manipulator::paper();
//! let region = Region { x_min: 0.15, x_max: 0.40, y_min: 0.10, y_max: 0.35 };
//! // S(x, y) at α = 0 in the paper's mode on a 51 × 51 grid
//! let g = atlas_grid(&m, WorkingMode::PAPER, 0.0, region, 51, 51)?;
//! let (x, y) = (g.x(16), g.y(20));
//! let pose = rrr3_geometry::Pose { x_m: x, y_m: y, alpha_rad: 0.0 };
//! let by_ik = s_by_ik(&m, WorkingMode::PAPER, &pose);
//! assert!(matches!((g.get(16, 20), by_ik), (Some(a), Some(b)) if (a - b).abs() < 1e-12));
//! // the start of the paper's circle is reachable and not singular at α = 0
//! assert!(rrr3_plot::atlas::SField::new(&m, WorkingMode::PAPER, 0.0).at(0.23, 0.20).unwrap() > 1.0);
//! # Ok::<(), rrr3_plot::PlotError>(())
//! ```

mod animate;
pub mod atlas;
mod atlas_fig;
mod colour;
mod data;
mod error;
mod figures;
mod font;
mod raster;
mod render;

pub use animate::{AnimationInfo, AnimationOptions, write_animation};
pub use atlas_fig::{AtlasOptions, write_atlas_modes, write_atlas_path, write_atlas_xy};
pub use data::{RunData, RunStatus};
pub use error::PlotError;
pub use figures::{PAPER_SNAPSHOTS, RunContext, RunFigureOptions, Snapshots, write_run_figures};
pub use render::{FigureFile, Formats};

mod matrix;
pub use matrix::{CellOutcome, ColumnGroup, SuccessMatrix, write_success_matrix};
