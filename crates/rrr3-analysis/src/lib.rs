#![doc = include_str!("../README.md")]
//! ## The API
//!
//! - The atlas ([`atlas`]): `S(x, y)` at one α and working mode on a grid of nodes
//!   ([`atlas_grid`], one closed-form IK per node, the per-α work done once in [`SField`];
//!   unreachable nodes are `None`, never `S = 0`) over a [`Region`] of the plane such as
//!   [`Region::workspace`]; [`s_by_ik`] is the angle-based reference the field is tested against.
//! - The path map ([`path`]): the reference path sampled by distance ([`path_points`],
//!   [`path_points_uniform`], [`path_distance_at`]) and `S` over (distance along the path, α)
//!   ([`path_alpha_map`]).
//! - Level curves ([`contour`]): marching squares on a [`Grid`], chained into polylines
//!   ([`contours`]).
//! - The figures' finished data ([`maps`]): a [`SnapshotMap`] (`S(x, y)` with its `S = 0`
//!   curves: [`snapshot_map`], [`snapshot_maps`], [`mode_maps`]), the path map in the units a
//!   figure draws ([`PathMapDegrees`] from [`path_map_degrees`]), the path as a polyline
//!   ([`path_polyline`]), distances along it ([`path_distances_at`]), `S` along it at a fixed
//!   orientation ([`fixed_orientation_s`]), and all of a run's ([`RunMaps`] from
//!   [`run_maps`] of a [`RunMapSpec`]). A figure crate draws them as they are.
//! - The orientation corridor ([`corridor`](mod@corridor), `docs/model.md` §7): [`corridor()`]
//!   and [`corridor_grid`] with [`CorridorOptions`], and [`plan_from_profile`], the smooth
//!   orientation plan that the `Planned` controller of `rrr3-control` follows; the grid
//!   is sized from the slope bound ([`GridSpec`], [`grid_spec`]) and evaluated a row at a
//!   time by [`AlphaColumn`] ([`column`](mod@column)), `|S|` at one point over many orientations.
//!
//! Every result is plain data; errors are [`AnalysisError`].

pub mod atlas;
pub mod column;
pub mod contour;
pub mod corridor;
mod error;
pub mod maps;
pub mod path;

pub use atlas::{Grid, MAX_RESOLUTION, Region, SField, atlas_grid, s_by_ik};
pub use column::AlphaColumn;
pub use contour::{Polyline, contours};
pub use corridor::{
    Corridor, CorridorGrid, CorridorOptions, CorridorSample, GridSpec, PlanInfo, corridor,
    corridor_grid, corridor_margin, grid_spec, grid_specs, plan_from_profile,
};
pub use error::AnalysisError;
pub use maps::{
    PathMapDegrees, PathMapSpec, RunMapSpec, RunMaps, SnapshotMap, fixed_orientation_s, mode_maps,
    path_distances_at, path_map_degrees, path_polyline, run_maps, snapshot_map, snapshot_maps,
};
pub use path::{
    PathAlphaMap, PathPoint, path_alpha_map, path_distance_at, path_points, path_points_uniform,
};
pub use rrr3_geometry::OrientationIk;

/// The lower-layer types in this crate's signatures.
pub use rrr3_control::{AlphaPlan, ControlError, Reference};
pub use rrr3_geometry::{Manipulator, WorkingMode};
/// The layers below, re-exported so a dependent of this crate alone need not match their
/// versions by hand.
pub use {rrr3_control, rrr3_geometry};
