#![doc = include_str!("../README.md")]
//! ## The API
//!
//! The mechanism ([`Manipulator`], validated from a [`ManipulatorSpec`]; `docs/model.md` §1.2),
//! the configuration `q = (θ1, θ2, θ3, φ1, φ2, φ3, α)` ([`Configuration`]) with the cached
//! cosines and sines of its angles ([`Trig`]), the loop-closure equations η(q) = 0 (eqs. 1–4,
//! [`closure::eta`]) with their first partials `Jηθ`, `Jηφ` (needed by Newton) and the closed-form
//! solver of `Jηφ·x = b` ([`closure::PassiveSolver`]), closed-form inverse kinematics
//! ([`inverse_kinematics`], on the angle-free kernel [`OrientationIk`]; §2.2), forward kinematics
//! in all assembly modes from an exact degree-6 reduction ([`forward_kinematics_all`], eq. 9;
//! §2.3) and by branch following ([`follow_branch`], [`follow_branch_with`]; §2.4), and the
//! singularity function `S` (eq. 37, [`closure::singularity_s`]; §4) with
//! `det Jηφ = −a·r1·r2·r3·S`. Errors are [`GeometryError`].

pub mod closure;
mod config;
mod error;
pub mod fk;
mod ik;
mod manipulator;

pub use closure::PotentialScale;
pub use config::{Configuration, Leg, Pose, Sign, TWO_PI_3, Trig, WorkingMode, wrap_angle};
pub use error::{BranchJumpKind, GeometryError};
pub use fk::{
    BranchOptions, FkAllInfo, FkInfo, FkSolution, Predictor, SINGULAR_S_THRESHOLD, follow_branch,
    follow_branch_trig, follow_branch_with, forward_kinematics_all,
};
pub use ik::{OrientationIk, REACH_SLACK_M, inverse_kinematics, platform_vertices, vertex_offsets};
pub use manipulator::{Body, MIN_BASE_AREA_RATIO, Manipulator, ManipulatorSpec};

/// The linear algebra of every signature here, re-exported so a dependent need not match its
/// version by hand.
pub use nalgebra;
