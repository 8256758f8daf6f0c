//! # rrr3-analysis: maps of the singularity function
//!
//! The analysis layer of rrr3, built on `rrr3-geometry` (the IK kernel [`OrientationIk`] and
//! the singularity function `S`, eq. 37) and `rrr3-control` (the reference path). It
//! computes the numbers behind the singularity figures, for any caller: a library user, the
//! plotting crate, the command line.
//!
//! - The atlas ([`atlas`]): `S(x, y)` at one α and working mode on a grid of nodes
//!   ([`atlas_grid`], one closed-form IK per node, the per-α work done once in [`SField`];
//!   unreachable nodes are `None`, never `S = 0`) over a [`Region`] of the plane such as
//!   [`Region::workspace`].
//! - The path map ([`path`]): the reference path sampled by distance ([`path_points`],
//!   [`path_distance_at`]) and `S` over (distance along the path, α) ([`path_alpha_map`]).
//! - Level curves ([`contour`]): marching squares on a [`Grid`], chained into polylines
//!   ([`contours`]).
//!
//! It deliberately neither draws nor steps time: figures are `rrr3-plot`'s, runs are
//! `rrr3-sim`'s. Every result is plain data.
//!
//! ```
//! use rrr3_analysis::{Region, SField, atlas_grid, contours, s_by_ik};
//! use rrr3_geometry::{Manipulator, Pose, WorkingMode};
//! let m = Manipulator::paper();
//! let region = Region { x_min: 0.15, x_max: 0.40, y_min: 0.10, y_max: 0.35 };
//! // S(x, y) at α = 0 in the paper's mode on a 51 × 51 grid
//! let g = atlas_grid(&m, WorkingMode::PAPER, 0.0, region, 51, 51)?;
//! let (x, y) = (g.x(16), g.y(20));
//! let pose = Pose { x_m: x, y_m: y, alpha_rad: 0.0 };
//! let by_ik = s_by_ik(&m, WorkingMode::PAPER, &pose);
//! assert!(matches!((g.get(16, 20), by_ik), (Some(a), Some(b)) if (a - b).abs() < 1e-12));
//! // the start of the paper's circle is reachable and not singular at α = 0
//! assert!(SField::new(&m, WorkingMode::PAPER, 0.0).at(0.23, 0.20).unwrap() > 1.0);
//! // the S = 0 curves of the grid, in metres
//! let zero = contours(&g, 0.0);
//! assert!(zero.iter().flatten().all(|&(x, y)| region.x_min <= x && x <= region.x_max
//!     && region.y_min <= y && y <= region.y_max));
//! # Ok::<(), rrr3_analysis::AnalysisError>(())
//! ```

pub mod atlas;
pub mod contour;
pub mod corridor;
mod error;
pub mod path;

pub use atlas::{Grid, MAX_RESOLUTION, Region, SField, atlas_grid, s_by_ik};
pub use contour::{Polyline, contours};
pub use corridor::{
    Corridor, CorridorGrid, CorridorOptions, CorridorSample, PlanInfo, corridor, corridor_grid,
    plan_from_profile,
};
pub use error::AnalysisError;
pub use path::{
    PathAlphaMap, PathPoint, path_alpha_map, path_distance_at, path_points, path_points_uniform,
};
pub use rrr3_geometry::OrientationIk;
