//! # rrr3-dynamics: constrained Lagrangian dynamics of the planar 3-RRR
//!
//! Built on `rrr3-velocity` (and through it `rrr3-geometry`). SPEC §6:
//!
//! - the 7-coordinate model: `M(q) = Σ (m·Jvᵀ·Jv + I·Jωᵀ·Jω)` (eq. 17) and `C(q, q̇)·q̇` in two
//!   independent forms, Christoffel symbols with an analytic `∂M/∂q` (eq. 18,
//!   [`Model::coriolis_christoffel`]) and the planar-body form `Σ m·Jvᵀ·(J̇v·q̇)`
//!   ([`Model::coriolis_planar`]);
//! - the reduced model on the active coordinates (eq. 26): `Mθ = Jqθᵀ·M·Jqθ`,
//!   `Cθ·θ̇ = Jqθᵀ·(M·J̇qθ·θ̇ + C·q̇)`, forward and inverse dynamics, energy ([`Reduced`]);
//! - the multiplier form (eq. 21) as one KKT solve, which also gives the constraint forces
//!   that the loop-closing joints carry ([`Model::multipliers`]).
//!
//! Everything per step is on the stack: no heap allocation (a counting-allocator test holds
//! this). The model is valid only away from `S = 0`; near it every function that needs Jηφ⁻¹
//! or Mθ⁻¹ returns a typed error carrying S. It knows nothing of control laws or integrators.
//!
//! ```
//! use nalgebra::Vector3;
//! use rrr3_dynamics::Model;
//! use rrr3_geometry::{inverse_kinematics, Pose, WorkingMode};
//! use rrr3_velocity::Kinematics;
//! let model = Model::paper();
//! let m = model.manipulator();
//! let q = inverse_kinematics(m, &Pose { x_m: 0.23, y_m: 0.20, alpha_rad: 0.0 }, WorkingMode::PAPER)?;
//! let kin = Kinematics::new(m, &q)?;
//! let rates = kin.rates(m, &Vector3::new(0.3, -0.2, 0.5));
//! let red = model.reduced(&kin, &rates);
//! let tau = Vector3::new(0.1, 0.0, -0.1);
//! let acc = red.forward(&tau)?;                       // θ̈ = Mθ⁻¹(τ − Cθ θ̇)
//! let kkt = model.multipliers(&kin, &rates, &tau)?;   // eq. 21, same θ̈
//! assert!((acc - kkt.q_ddot.fixed_rows::<3>(0)).amax() < 1e-9 * acc.amax());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod error;
mod model;

pub use error::DynamicsError;
pub use model::{MassBody, Matrix7, Model, MultiplierSolution, Reduced, StepEval, Vector7};
