//! The geometry layer's error type.

use thiserror::Error;

use crate::WorkingMode;

/// Why branch following refused a step (the test that failed, in the order they are made).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum BranchJumpKind {
    /// S changed sign: the step crossed a type-II singularity (S = 0).
    SignOfS,
    /// A leg's sign of `sin(φ_i − θ_i)` changed: the step passed a type-I singularity, and
    /// the working mode changed.
    WorkingMode,
    /// Neither, but Newton's correction was out of proportion to the predicted change: the
    /// solution found belongs to another assembly mode.
    Correction,
}

impl std::fmt::Display for BranchJumpKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            BranchJumpKind::SignOfS => "S changed sign",
            BranchJumpKind::WorkingMode => "the working mode changed",
            BranchJumpKind::Correction => "the Newton correction left the branch",
        })
    }
}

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
        "branch jump in forward kinematics ({kind}): S went from {s_before:.4e} to {s_after:.4e}, modes {modes_before} -> {modes_after}, correction {correction_rad:.3e} rad"
    )]
    BranchJump {
        /// Which test refused the step.
        kind: BranchJumpKind,
        /// S at the previous configuration.
        s_before: f64,
        /// S at the new configuration.
        s_after: f64,
        /// Working mode before.
        modes_before: WorkingMode,
        /// Working mode after.
        modes_after: WorkingMode,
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
