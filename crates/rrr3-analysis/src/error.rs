//! The analysis layer's error type.

use thiserror::Error;

/// Everything that can go wrong while computing a map of the singularity function.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum AnalysisError {
    /// A numeric input is out of its allowed range (a resolution, an orientation).
    #[error("{what} = {value} is out of range: {allowed}")]
    OutOfRange {
        /// Which input.
        what: &'static str,
        /// The value given.
        value: f64,
        /// The allowed range.
        allowed: &'static str,
    },
    /// A region of the plane is empty, inverted (`x_min >= x_max`, ...) or not finite.
    #[error("empty region: x in [{x_min}, {x_max}] m, y in [{y_min}, {y_max}] m")]
    EmptyRegion {
        /// Left edge, metres.
        x_min: f64,
        /// Right edge, metres.
        x_max: f64,
        /// Bottom edge, metres.
        y_min: f64,
        /// Top edge, metres.
        y_max: f64,
    },
    /// A corridor profile to turn into a plan is empty (the path is blocked at its start).
    #[error("the corridor has no profile to plan from (blocked at the start)")]
    NoProfile,
    /// From the control layer (an orientation plan that cannot be built).
    #[error("orientation plan")]
    Control(#[from] rrr3_control::ControlError),
}
