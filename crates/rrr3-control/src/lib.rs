//! # rrr3-control: reference trajectories and control laws
//!
//! Built on `rrr3-dynamics`. It provides the references of SPEC §8 (the paper's circle with a
//! cubic time scaling of the path angle, and lines, arcs, polylines and C²-splines with cubic,
//! quintic or trapezoidal time scaling, all with analytic ṙ and r̈: [`Reference`]) and the
//! control laws of SPEC §7 behind one trait [`Controller`]:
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
//! Each returns the applied torque τ and the second task's torque τs separately. The layer
//! knows nothing about integration or files (that is `rrr3-sim`).
//!
//! ```
//! use rrr3_control::Reference;
//! let r = Reference::paper_circle();
//! let start = r.at(0.0);
//! assert!((start.r.x - 0.23).abs() < 1e-15 && (start.r.y - 0.20).abs() < 1e-15);
//! assert!((r.duration_s() - 2.0 * std::f64::consts::PI * 0.07 / 0.2).abs() < 1e-12);
//! ```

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
