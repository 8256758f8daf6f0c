//! The velocity layer's error type.

use rrr3_geometry::GeometryError;
use thiserror::Error;

/// Errors of the velocity layer.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum VelocityError {
    /// Jηφ cannot be inverted: the configuration is at (or within the threshold of) a
    /// type-II singularity.
    #[error(
        "type-II singularity: S = {s_value:.3e} (|S| below {threshold:.1e}); Jηφ cannot be inverted"
    )]
    Singular {
        /// The singularity function S (eq. 37).
        s_value: f64,
        /// The threshold |S| fell below.
        threshold: f64,
    },
    /// An error from the geometry layer.
    #[error(transparent)]
    Geometry(#[from] GeometryError),
}
