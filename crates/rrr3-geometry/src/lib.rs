//! # rrr3-geometry: the planar 3-RRR's geometry and position kinematics
//!
//! The lowest layer of rrr3. It knows the mechanism ([`Manipulator`], SPEC §2), the
//! configuration `q = (θ1, θ2, θ3, φ1, φ2, φ3, α)` ([`Configuration`]), the loop-closure
//! equations η(q) = 0 (eqs. 1–4, [`closure::eta`]) with their first partials `Jηθ`, `Jηφ`
//! (needed by Newton), closed-form inverse kinematics ([`inverse_kinematics`], on the angle-free
//! kernel [`OrientationIk`]), forward
//! kinematics in all assembly modes from an exact degree-6 reduction
//! ([`forward_kinematics_all`], eq. 9) and by branch following ([`follow_branch`]), and the
//! singularity function `S` (eq. 37, [`closure::singularity_s`]) with `det Jηφ = −a·r1·r2·r3·S`.
//!
//! It deliberately knows nothing about time, rates, masses in motion, or control: those are
//! the velocity, dynamics and control layers above it.
//!
//! ```
//! use rrr3_geometry::{forward_kinematics_all, inverse_kinematics, Manipulator, Pose, WorkingMode};
//! let m = Manipulator::paper();
//! let pose = Pose { x_m: 0.23, y_m: 0.20, alpha_rad: 0.0 };
//! let q = inverse_kinematics(&m, &pose, WorkingMode::PAPER)?;
//! let (solutions, _info) = forward_kinematics_all(&m, &q.theta)?;
//! assert_eq!(solutions.len(), 2); // SPEC §3: two real assembly modes here
//! assert!(solutions.iter().any(|s| s.mode == WorkingMode::PAPER && s.config.alpha.abs() < 1e-9));
//! # Ok::<(), rrr3_geometry::GeometryError>(())
//! ```

pub mod closure;
mod config;
mod error;
pub mod fk;
mod ik;
mod manipulator;

pub use closure::PotentialScale;
pub use config::{Configuration, Pose, Sign, TWO_PI_3, Trig, WorkingMode, wrap_angle};
pub use error::GeometryError;
pub use fk::{
    BranchOptions, FkAllInfo, FkInfo, FkSolution, Predictor, SINGULAR_S_THRESHOLD, follow_branch,
    follow_branch_with, forward_kinematics_all,
};
pub use ik::{OrientationIk, REACH_SLACK_M, inverse_kinematics, platform_vertices, vertex_offsets};
pub use manipulator::{Body, MIN_BASE_AREA_RATIO, Manipulator, ManipulatorSpec};
