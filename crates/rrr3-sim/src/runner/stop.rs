//! Why a run stopped ([`StopReason`]), and the lower layers' errors as stop reasons.

use super::*;

/// Why a run stopped (an outcome, not an error).
///
/// New reasons may be added (hence `#[non_exhaustive]`): match on the ones you handle and
/// treat the rest by [`StopReason::tag`] or [`StopReason::is_completed`].
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum StopReason {
    /// The run reached its duration.
    Completed,
    /// `|S|` fell below the stop threshold, or S changed sign within a step.
    Singularity {
        /// Time, seconds.
        t_s: f64,
        /// S at the last evaluated configuration.
        s: f64,
        /// Pose there.
        pose: Pose,
    },
    /// Branch-following FK did not converge.
    FkNotConverged {
        /// Time, seconds.
        t_s: f64,
        /// Newton iterations.
        iterations: usize,
        /// Residual, metres.
        residual_m: f64,
    },
    /// A leg passed a loss-type (type-I) singularity — its links aligned — so the working
    /// mode changed: the motion left the scenario's working mode.
    TypeISingularity {
        /// Time, seconds.
        t_s: f64,
        /// The legs whose sign of `sin(φ_i − θ_i)` flipped, in order.
        legs: Vec<Leg>,
        /// Working mode before.
        modes_before: WorkingMode,
        /// Working mode after.
        modes_after: WorkingMode,
        /// Pose at the last configuration before it.
        pose: Pose,
    },
    /// Branch-following FK would have jumped to another assembly mode: Newton's correction
    /// was out of proportion to the predicted change, with S and the working mode unchanged.
    BranchJump {
        /// Time, seconds.
        t_s: f64,
        /// Working mode (the same before and after).
        mode: WorkingMode,
        /// Size (max-norm) of the correction away from the prediction, radians.
        correction_rad: f64,
    },
    /// The reference leaves the reachable workspace.
    ReferenceOutOfReach {
        /// Time, seconds.
        t_s: f64,
        /// The unreachable reference point, metres.
        point_m: [f64; 2],
    },
    /// The task Jacobian became singular (the controller cannot invert it).
    TaskSingular {
        /// Time, seconds.
        t_s: f64,
        /// The vanishing determinant.
        det: f64,
    },
    /// The state, or its derivative, stopped being finite.
    NonFiniteState {
        /// Time, seconds.
        t_s: f64,
    },
    /// A lower layer failed in a way none of the other reasons describes (e.g. the
    /// controller rejected its input): its typed error is kept.
    Failed {
        /// Time, seconds.
        t_s: f64,
        /// The error, from the control layer or below.
        error: ControlError,
    },
    /// The adaptive integrator's step fell below its minimum.
    StepSizeTooSmall {
        /// Time, seconds.
        t_s: f64,
        /// The step, seconds.
        h_s: f64,
    },
    /// The `planned` controller found no orientation corridor: no orientation profile takes
    /// the path through without meeting S = 0 (or leaving the reachable region), so the run
    /// stops at t = 0. The fields say where the path is blocked.
    NoCorridor {
        /// Distance along the path of the blockage, metres.
        s_m: f64,
        /// Time at which the reference gets there, seconds.
        t_s: f64,
        /// The path point there, metres.
        point_m: [f64; 2],
        /// The best profile's orientation just before it, radians.
        alpha_rad: f64,
    },
    /// The caller asked the run to stop ([`RunOptions::interrupt`]: Ctrl-C or SIGTERM in the
    /// CLI). Not a failure of the scenario: the records reach `t_s`.
    Interrupted {
        /// The time reached, seconds.
        t_s: f64,
    },
}

impl StopReason {
    /// Every tag of [`StopReason::tag`], in the order of the variants (the Python stubs'
    /// `stop_reason` literals are checked against it, `tests/output.rs`).
    pub const TAGS: &'static [&'static str] = &[
        "completed",
        "singularity",
        "fk_not_converged",
        "type_i_singularity",
        "branch_jump",
        "reference_out_of_reach",
        "task_singular",
        "non_finite_state",
        "failed",
        "step_size_too_small",
        "no_corridor",
        "interrupted",
    ];

    /// A short machine-readable tag (`completed`, `singularity`, ...).
    pub fn tag(&self) -> &'static str {
        match self {
            StopReason::Completed => "completed",
            StopReason::Singularity { .. } => "singularity",
            StopReason::FkNotConverged { .. } => "fk_not_converged",
            StopReason::TypeISingularity { .. } => "type_i_singularity",
            StopReason::BranchJump { .. } => "branch_jump",
            StopReason::ReferenceOutOfReach { .. } => "reference_out_of_reach",
            StopReason::TaskSingular { .. } => "task_singular",
            StopReason::NonFiniteState { .. } => "non_finite_state",
            StopReason::Failed { .. } => "failed",
            StopReason::StepSizeTooSmall { .. } => "step_size_too_small",
            StopReason::NoCorridor { .. } => "no_corridor",
            StopReason::Interrupted { .. } => "interrupted",
        }
    }

    /// Whether the run reached its duration.
    #[inline]
    pub fn is_completed(&self) -> bool {
        matches!(self, StopReason::Completed)
    }

    /// The time of the stop, seconds (`None` for [`StopReason::Completed`]).
    pub fn time_s(&self) -> Option<f64> {
        match self {
            StopReason::Completed => None,
            StopReason::Singularity { t_s, .. }
            | StopReason::FkNotConverged { t_s, .. }
            | StopReason::TypeISingularity { t_s, .. }
            | StopReason::BranchJump { t_s, .. }
            | StopReason::ReferenceOutOfReach { t_s, .. }
            | StopReason::TaskSingular { t_s, .. }
            | StopReason::NonFiniteState { t_s }
            | StopReason::Failed { t_s, .. }
            | StopReason::StepSizeTooSmall { t_s, .. }
            | StopReason::NoCorridor { t_s, .. }
            | StopReason::Interrupted { t_s } => Some(*t_s),
        }
    }

    /// A one-line human description.
    pub fn describe(&self) -> String {
        match self {
            StopReason::Completed => "completed".into(),
            StopReason::Singularity { t_s, s, pose } => format!(
                "type-II singularity at t = {t_s:.4} s: S = {s:.3e} at (x, y, α) = ({:.4} m, {:.4} m, {:.4} rad)",
                pose.x_m, pose.y_m, pose.alpha_rad
            ),
            StopReason::FkNotConverged {
                t_s,
                iterations,
                residual_m,
            } => format!(
                "forward kinematics did not converge at t = {t_s:.4} s ({iterations} iterations, residual {residual_m:.3e} m)"
            ),
            StopReason::TypeISingularity {
                t_s,
                legs,
                modes_before,
                modes_after,
                pose,
            } => {
                let legs: Vec<String> = legs.iter().map(Leg::to_string).collect();
                format!(
                    "type-I singularity at t = {t_s:.4} s: leg(s) {} aligned, working mode {modes_before} -> {modes_after}, at (x, y, α) = ({:.4} m, {:.4} m, {:.4} rad)",
                    legs.join(", "),
                    pose.x_m,
                    pose.y_m,
                    pose.alpha_rad
                )
            }
            StopReason::BranchJump {
                t_s,
                mode,
                correction_rad,
            } => format!(
                "branch jump at t = {t_s:.4} s: the FK correction {correction_rad:.3e} rad left the branch (working mode {mode})"
            ),
            StopReason::ReferenceOutOfReach { t_s, point_m } => format!(
                "reference out of reach at t = {t_s:.4} s: ({:.4}, {:.4}) m",
                point_m[0], point_m[1]
            ),
            StopReason::TaskSingular { t_s, det } => {
                format!("task Jacobian singular at t = {t_s:.4} s (det {det:.3e})")
            }
            StopReason::NonFiniteState { t_s } => format!("non-finite state at t = {t_s:.4} s"),
            StopReason::Failed { t_s, error } => {
                format!("failed at t = {t_s:.4} s: {}", crate::error_chain(error))
            }
            StopReason::StepSizeTooSmall { t_s, h_s } => {
                format!("step size {h_s:.3e} s too small at t = {t_s:.4} s")
            }
            StopReason::NoCorridor {
                s_m,
                t_s,
                point_m,
                alpha_rad,
            } => format!(
                "no orientation corridor: the path is blocked at s = {s_m:.4} m (t = {t_s:.4} s, point ({:.4}, {:.4}) m, best α before it {alpha_rad:.4} rad)",
                point_m[0], point_m[1]
            ),
            StopReason::Interrupted { t_s } => format!("interrupted at t = {t_s:.4} s"),
        }
    }
}

pub(super) fn stop_from_dynamics(
    e: &DynamicsError,
    t_s: f64,
    last: &Configuration,
    model: &Model,
) -> StopReason {
    let pose_at = |q: &Configuration| rrr3_geometry::closure::pose_of(model.manipulator(), q);
    match e {
        DynamicsError::Geometry(g) => stop_from_geometry(g, t_s, last, model),
        DynamicsError::Velocity(VelocityError::Singular { s_value, .. })
        | DynamicsError::Singular { s_value } => StopReason::Singularity {
            t_s,
            s: *s_value,
            pose: pose_at(last),
        },
        DynamicsError::Velocity(VelocityError::Geometry(g)) => {
            stop_from_geometry(g, t_s, last, model)
        }
        DynamicsError::NonFiniteInput { .. } => StopReason::NonFiniteState { t_s },
        e => StopReason::Failed {
            t_s,
            error: ControlError::Dynamics(e.clone()),
        },
    }
}

pub(super) fn stop_from_geometry(
    g: &GeometryError,
    t_s: f64,
    last: &Configuration,
    model: &Model,
) -> StopReason {
    let pose = rrr3_geometry::closure::pose_of(model.manipulator(), last);
    match g {
        GeometryError::NotConverged {
            iterations,
            residual,
        } => StopReason::FkNotConverged {
            t_s,
            iterations: *iterations,
            residual_m: *residual,
        },
        GeometryError::BranchJump {
            kind,
            s_before,
            s_after,
            modes_before,
            modes_after,
            correction_rad,
        } => match kind {
            // Crossing S = 0 between two evaluations: a singularity, seen from both sides.
            BranchJumpKind::SignOfS => StopReason::Singularity {
                t_s,
                s: if s_before.abs() < s_after.abs() {
                    *s_before
                } else {
                    *s_after
                },
                pose,
            },
            BranchJumpKind::WorkingMode => StopReason::TypeISingularity {
                t_s,
                legs: modes_before.legs_differing(*modes_after).collect(),
                modes_before: *modes_before,
                modes_after: *modes_after,
                pose,
            },
            _ => StopReason::BranchJump {
                t_s,
                mode: *modes_before,
                correction_rad: *correction_rad,
            },
        },
        GeometryError::Singular { s_value, .. } => StopReason::Singularity {
            t_s,
            s: *s_value,
            pose,
        },
        GeometryError::NonFiniteInput { .. } => StopReason::NonFiniteState { t_s },
        g => StopReason::Failed {
            t_s,
            error: ControlError::Dynamics(DynamicsError::Geometry(g.clone())),
        },
    }
}
