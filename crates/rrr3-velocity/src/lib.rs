//! # rrr3-velocity: rates and accelerations of the planar 3-RRR
//!
//! Built on `rrr3-geometry`. From a solved configuration it gives the Jacobians of SPEC §5:
//! `Jηθ`, `Jηφ`, `Jηq`, `Jφθ = −Jηφ⁻¹Jηθ` (eq. 12), `Jqθ = [I3; Jφθ]` (eq. 14), the acceleration
//! bias `J̇qθ·θ̇ = [0; −Jηφ⁻¹(J̇ηq·q̇)]`, the Jacobian `Jpq` of any point of any body (eq. 15)
//! with its bias `J̇pq·q̇`, the task Jacobian `J1` of the platform centroid and `J̇1·θ̇`
//! (eqs. 29–30), and the gradients `∂S/∂φ`, `∂S/∂θ`, `∂P/∂θ` of the singularity function and
//! the artificial potential (eqs. 37–39). Everything is analytic; Jηφ is factored once.
//!
//! It knows nothing of masses, forces or time integration (the dynamics and sim layers).
//! Near a type-II singularity (`|S| <` [`S_THRESHOLD`]) whatever must invert Jηφ returns
//! [`VelocityError::Singular`].
//!
//! ```
//! use nalgebra::Vector3;
//! use rrr3_geometry::{inverse_kinematics, Manipulator, Pose, WorkingMode};
//! use rrr3_velocity::Kinematics;
//! let m = Manipulator::paper();
//! let q = inverse_kinematics(&m, &Pose { x_m: 0.23, y_m: 0.20, alpha_rad: 0.0 }, WorkingMode::PAPER)?;
//! let kin = Kinematics::new(&m, &q)?;
//! // Jηq·Jqθ = 0: any active motion keeps the loops closed.
//! assert!((kin.j_eta_q() * kin.j_q_theta()).amax() < 1e-14);
//! // det Jηφ = −a·r³·S (eq. 36)
//! assert!((kin.det_j_eta_phi() + m.det_scale() * kin.s).abs() < 1e-15);
//! # let _ = Vector3::<f64>::zeros();
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod error;
mod kinematics;
mod point;

pub use error::VelocityError;
pub use kinematics::{Kinematics, Rates, S_THRESHOLD, VelocitySet};
pub use point::{BodyId, ChainTerm, PointChain};
