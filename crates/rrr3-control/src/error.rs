//! The control layer's error type.

use rrr3_dynamics::DynamicsError;
use thiserror::Error;

/// Errors of the control layer.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ControlError {
    /// The task Jacobian cannot be inverted (`det` of `J1·J1ᵀ` or of the 3×3 task Jacobian).
    #[error("task Jacobian singular: det = {det:.3e} (S = {s_value:.3e})")]
    TaskSingular {
        /// The determinant that vanished.
        det: f64,
        /// S at the configuration.
        s_value: f64,
    },
    /// A path definition is invalid.
    #[error("invalid path: {field} {reason} (got {value})")]
    BadPath {
        /// Which field.
        field: &'static str,
        /// What is wrong.
        reason: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A path needs more points.
    #[error("invalid path: {kind} needs at least {min} points, got {got}")]
    TooFewPoints {
        /// Path kind.
        kind: &'static str,
        /// Minimum number.
        min: usize,
        /// Given number.
        got: usize,
    },
    /// A CSV path file could not be parsed.
    #[error("path CSV line {line}: {reason}")]
    BadCsv {
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        reason: &'static str,
    },
    /// From the dynamics layer.
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
}
