//! The dynamics layer's error type.

use rrr3_geometry::GeometryError;
use rrr3_velocity::VelocityError;
use thiserror::Error;

/// Errors of the dynamics layer.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum DynamicsError {
    /// The reduced mass matrix Mθ (or the KKT matrix) cannot be factored: the configuration is
    /// at or near a type-II singularity.
    #[error("dynamics singular near a type-II singularity: S = {s_value:.3e}")]
    Singular {
        /// The singularity function S (eq. 37) at the configuration.
        s_value: f64,
    },
    /// An input (torque, rate) is not finite.
    #[error("input {what} is not finite")]
    NonFiniteInput {
        /// Which input.
        what: &'static str,
    },
    /// From the velocity layer (e.g. Jηφ singular).
    #[error(transparent)]
    Velocity(#[from] VelocityError),
    /// From the geometry layer (e.g. branch-following FK failed).
    #[error(transparent)]
    Geometry(#[from] GeometryError),
}
