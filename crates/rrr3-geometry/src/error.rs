//! The geometry layer's error type.

use thiserror::Error;

/// Everything that can go wrong in geometry, inverse or forward kinematics.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum GeometryError {
    /// A length, mass or inertia that must be positive and finite is not.
    #[error("{field} must be positive and finite, got {value}")]
    NonPositive {
        /// Which parameter (e.g. `active_length_m[1]`).
        field: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A parameter that must be finite is not (NaN or infinite).
    #[error("{field} must be finite, got {value}")]
    NonFinite {
        /// Which parameter.
        field: &'static str,
        /// The offending value.
        value: f64,
    },
    /// The three base points are (nearly) collinear or coincident.
    #[error(
        "degenerate base: the base triangle has area {area_m2:.3e} m^2 (minimum {min_area_m2:.1e} m^2)"
    )]
    DegenerateBase {
        /// Area of the base triangle.
        area_m2: f64,
        /// The smallest accepted area.
        min_area_m2: f64,
    },
    /// Inverse kinematics: the platform vertex of `leg` is out of that leg's annulus.
    #[error(
        "pose out of reach: leg {leg} needs |p - b| = {distance_m:.6} m but reaches only [{min_m:.6}, {max_m:.6}] m ({excess_m:.3e} m out of reach)"
    )]
    Unreachable {
        /// Leg number, 1-based as in the paper.
        leg: usize,
        /// Distance from the base pivot to the platform vertex.
        distance_m: f64,
        /// Inner radius |l - r| of the leg's annulus.
        min_m: f64,
        /// Outer radius l + r of the leg's annulus.
        max_m: f64,
        /// How far outside the annulus the vertex is.
        excess_m: f64,
    },
    /// A working-mode string could not be parsed.
    #[error("bad working mode {text:?}: expected three signs such as \"+-+\" or \"+,-,+\"")]
    BadWorkingMode {
        /// The text given.
        text: String,
    },
    /// Newton's method on the loop-closure equations did not converge.
    #[error(
        "forward kinematics did not converge after {iterations} iterations (residual {residual:.3e} m)"
    )]
    NotConverged {
        /// Iterations spent.
        iterations: usize,
        /// Max-norm of η at the last iterate.
        residual: f64,
    },
    /// Branch following would change the assembly or working mode.
    #[error(
        "branch jump in forward kinematics: S went from {s_before:.4e} to {s_after:.4e}, modes {modes_before} -> {modes_after}, correction {correction_rad:.3e} rad"
    )]
    BranchJump {
        /// S at the previous configuration.
        s_before: f64,
        /// S at the new configuration.
        s_after: f64,
        /// Working mode before.
        modes_before: String,
        /// Working mode after.
        modes_after: String,
        /// Size (max-norm) of the Newton correction away from the prediction.
        correction_rad: f64,
    },
    /// The passive Jacobian Jηφ is (numerically) singular: a type-II singularity.
    #[error("type-II singularity: S = {s_value:.3e} (|S| below {threshold:.1e})")]
    Singular {
        /// Value of the singularity function S (eq. 37).
        s_value: f64,
        /// The threshold it fell below.
        threshold: f64,
    },
    /// The eigenvalue solver of the forward-kinematics polynomial failed.
    #[error("eigenvalue solver failed on the degree-{degree} forward-kinematics polynomial")]
    EigenFailed {
        /// Degree of the polynomial.
        degree: usize,
    },
    /// An input value is not finite.
    #[error("input {what} is not finite: {value}")]
    NonFiniteInput {
        /// Which input.
        what: &'static str,
        /// The value.
        value: f64,
    },
}
