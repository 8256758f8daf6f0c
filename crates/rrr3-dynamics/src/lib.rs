#![doc = include_str!("../README.md")]
//! ## The API
//!
//! `docs/model.md` §5:
//!
//! - the 7-coordinate model: `M(q) = Σ (m·Jvᵀ·Jv + I·Jωᵀ·Jω)` (eq. 17, [`Model::mass_matrix`])
//!   and `C(q, q̇)·q̇` in two independent forms, Christoffel symbols with an analytic `∂M/∂q`
//!   (eq. 18, [`Model::coriolis_christoffel`]) and the planar-body form `Σ m·Jvᵀ·(J̇v·q̇)`
//!   ([`Model::coriolis_planar`]);
//! - the reduced model on the active coordinates (eq. 26): `Mθ = Jqθᵀ·M·Jqθ`,
//!   `Cθ·θ̇ = Jqθᵀ·(M·J̇qθ·θ̇ + C·q̇)`, forward and inverse dynamics, energy ([`Reduced`],
//!   built body by body by [`Model::reduced`]);
//! - the multiplier form (eq. 21) as one KKT solve, which also gives the constraint forces
//!   that the loop-closing joints carry ([`Model::multipliers`], [`MultiplierSolution`]);
//! - the per-step evaluation: branch-following FK, the velocity set and the reduced model in one
//!   call ([`Model::evaluate`], [`Model::evaluate_from`], [`Model::evaluate_from_into`],
//!   [`StepEval`]).
//!
//! The per-step functions keep their matrices on the stack (a counting-allocator test holds the
//! evaluation of a step that branch-following FK does not have to halve to zero allocations). The
//! model is valid only away from `S = 0`; near it every function that needs Jηφ⁻¹ or Mθ⁻¹ returns
//! a typed error ([`DynamicsError`]) carrying S.

mod error;
mod model;

pub use error::DynamicsError;
pub use model::{MassBody, Matrix7, Model, MultiplierSolution, Reduced, StepEval, Vector7};

/// The geometry types in this crate's signatures.
pub use rrr3_geometry::{
    BranchOptions, Configuration, FkInfo, GeometryError, Manipulator, Pose, PotentialScale, Trig,
    WorkingMode, inverse_kinematics,
};
/// The velocity types in this crate's signatures.
pub use rrr3_velocity::{Kinematics, Rates, VelocityError, VelocitySet};
/// The layers below and the linear algebra, re-exported so a dependent of this crate alone
/// need not match their versions by hand.
pub use {nalgebra, rrr3_geometry, rrr3_velocity};
