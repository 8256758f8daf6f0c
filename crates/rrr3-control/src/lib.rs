#![doc = include_str!("../README.md")]
//! ## The API
//!
//! The references of `docs/model.md` §8 ([`Reference`]: segments of [`Primitive`] paths, each
//! with a [`TimeScaling`]; [`Reference::paper_circle`]), and the control laws of
//! `docs/model.md` §6 behind one trait [`Controller`] (input [`ControlInput`], output
//! [`ControlOutput`], gains [`Gains`]):
//!
//! 1. [`TaskPriority`]: the paper's task-priority law with singularity avoidance (eqs. 34, 39,
//!    41, 42) and computed torque: `θ̈ = J1#·h1 + (I − J1#J1)·Mθ⁻¹(k·∂P/∂θ − Cθθ̇)`;
//! 2. [`MinimumNorm`]: tracking only, `θ̈ = J1#·h1`;
//! 3. [`FixedOrientation`]: computed-torque tracking of `(x, y, α0)`;
//!
//! and three laws beyond the paper, which avoid singularities without tuning k:
//!
//! 4. [`Servo`]: reactive; turns α toward the nearest ridge of `|S|` on the current fibre
//!    ([`nearest_ridge`]), imposed exactly through the null vector of J1;
//! 5. [`LogBarrier`]: eq. 42 with the potential `P = log|det Jηφ|` and null-space damping;
//! 6. [`Planned`]: look-ahead; tracks `(x, y, α_plan(t))` for an [`AlphaPlan`] given as data
//!    (the corridor of `rrr3-analysis` makes one).
//!
//! Errors are [`ControlError`].

mod controller;
mod error;
mod plan;
mod reference;
mod servo;

pub use controller::{
    ControlInput, ControlOutput, Controller, FixedOrientation, Gains, LogBarrier, MinimumNorm,
    Planned, TaskPriority,
};
pub use error::ControlError;
pub use plan::{AlphaPlan, AlphaRef};
pub use reference::{Primitive, RefPoint, Reference, Segment, Side, Spline, TimeScaling};
pub use servo::{Ridge, Servo, nearest_ridge};

/// The paper's section-5 numbers for this layer (`docs/model.md` §10): the one source that
/// [`Gains::paper`], [`TaskPriority::paper`], [`Reference::paper_circle`] and the scenario
/// defaults of `rrr3-sim` are built from (a test there ties them together).
pub mod paper {
    /// Proportional gain `kp`, 1/s² (`kv = 2√kp`).
    pub const KP: f64 = 1000.0;
    /// Avoidance gain `k`, N·m.
    pub const K_NM: f64 = 115.0;
    /// Centre of the circle, metres.
    pub const CIRCLE_CENTRE_M: [f64; 2] = [0.30, 0.20];
    /// Radius of the circle, metres.
    pub const CIRCLE_RADIUS_M: f64 = 0.07;
    /// Angle of the start point seen from the centre, radians: the leftmost point.
    pub const CIRCLE_START_ANGLE_RAD: f64 = std::f64::consts::PI;
    /// Mean speed along the circle, m/s: `T = 2π·0.07/0.2` s.
    pub const MEAN_SPEED_M_S: f64 = 0.2;
}

/// The lower-layer types in this crate's signatures.
pub use rrr3_dynamics::{DynamicsError, Model, StepEval};
pub use rrr3_geometry::{Manipulator, PotentialScale, WorkingMode};
/// The layers below and the linear algebra, re-exported so a dependent of this crate alone
/// need not match their versions by hand.
pub use {nalgebra, rrr3_dynamics, rrr3_geometry};
