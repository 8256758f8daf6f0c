#![doc = include_str!("../README.md")]
//! ## The API
//!
//! [`Kinematics`] factors Jηφ once at a solved configuration and gives `Jηθ`, `Jηφ`, `Jηq`,
//! `Jφθ = −Jηφ⁻¹Jηθ` (eq. 12), `Jqθ = [I3; Jφθ]` (eq. 14), the acceleration bias
//! `J̇qθ·θ̇ = [0; −Jηφ⁻¹(J̇ηq·q̇)]` ([`Rates`]), and the gradients `∂S/∂φ`, `∂S/∂θ`, `∂P/∂θ` of
//! the singularity function and the artificial potential (eqs. 37–39). [`PointChain`] is any
//! point of any body ([`BodyId`]) with its Jacobian `Jpq` (eq. 15) and bias `J̇pq·q̇`;
//! [`Kinematics::point_task`] gives the task Jacobian `J1` of the platform centroid and `J̇1·θ̇`
//! (eqs. 29–30). [`VelocitySet`] is everything a controller needs, in one call. The equations:
//! `docs/model.md` §3–4.
//!
//! Near a type-II singularity (`|S| <` [`S_THRESHOLD`]) whatever must invert Jηφ returns
//! [`VelocityError::Singular`].

mod error;
mod kinematics;
mod point;

pub use error::VelocityError;
pub use kinematics::{Kinematics, Rates, S_THRESHOLD, VelocitySet};
pub use point::{BodyId, ChainTerm, PointChain};

/// The geometry types in this crate's signatures.
pub use rrr3_geometry::{Configuration, GeometryError, Manipulator, Trig};
/// The layer below and the linear algebra, re-exported so a dependent of this crate alone
/// need not match their versions by hand.
pub use {nalgebra, rrr3_geometry};
