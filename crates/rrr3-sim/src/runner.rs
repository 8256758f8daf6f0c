//! The simulation loop: fixed-step RK4 or adaptive Dormand–Prince 5(4) on the state
//! `(θ, θ̇, W)`, with branch-following FK at every stage (`docs/model.md` §9).
//!
//! `W = ∫τ·θ̇ dt` is integrated with the state so that the energy balance `ΔT = W` can be
//! checked to integration accuracy.
//!
//! Both integrators write records on one output grid ([`RunSettings::output_interval_s`]);
//! the summary's aggregates ([`RunStats`]) are accumulated at every step. Written records go
//! to a [`RecordSink`] as the run goes (the CLI streams them to `timeseries.csv`), and
//! [`RunResult::records`] keeps what [`RunOptions::keep`] asks for, so that a run's memory
//! does not grow with its length unless the caller keeps every record.

use std::sync::atomic::{AtomicBool, Ordering};

use nalgebra::{SVector, Vector3};
use rrr3_control::{
    ControlError, ControlInput, ControlOutput, Controller, RefPoint, Reference, Side,
};
use rrr3_dynamics::{DynamicsError, Model, StepEval};
use rrr3_geometry::{
    BranchJumpKind, BranchOptions, Configuration, GeometryError, Leg, OrientationIk, Pose,
    PotentialScale, WorkingMode, inverse_kinematics,
};
use rrr3_velocity::{Kinematics, VelocityError};

use crate::robust::{DelayLine, Robustness, plant_start, same_geometry};
use crate::{RunStats, SimError};

/// The integrated state `(θ, θ̇, W)`.
pub type State = SVector<f64, 7>;

/// The time integrator (`#[non_exhaustive]`: integrators may be added).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Integrator {
    /// Classical fixed-step Runge–Kutta 4.
    Rk4 {
        /// Step, seconds (default 1e-4).
        dt_s: f64,
    },
    /// Adaptive embedded Runge–Kutta, Dormand–Prince 5(4) with FSAL.
    DormandPrince {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance (rad, rad/s, J).
        atol: f64,
        /// Largest step, seconds.
        max_step_s: f64,
    },
}

/// When the controller runs (`#[non_exhaustive]`: timings may be added).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum ControlTiming {
    /// Inside every integrator stage (the paper's idealisation).
    Continuous,
    /// Sampled at `rate_hz` with a zero-order hold (the realistic case).
    Sampled {
        /// Control rate, Hz.
        rate_hz: f64,
    },
}

/// Everything about a run except the model, controller and reference.
///
/// `#[non_exhaustive]`: start from [`RunSettings::paper`] (or [`crate::Scenario::settings`])
/// and set fields; [`SimulationBuilder::build`] checks them ([`RunSettings::validate`]).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct RunSettings {
    /// The integrator.
    pub integrator: Integrator,
    /// Simulated time, seconds (the paper: 2.5).
    pub duration_s: f64,
    /// Controller timing.
    pub control: ControlTiming,
    /// The run stops with [`StopReason::Singularity`] when `|S|` falls below this.
    pub s_stop: f64,
    /// The output grid of both integrators, seconds (default 1e-3): RK4 writes a record every
    /// `n = max(1, round(output_interval_s / dt_s))` steps (so the grid is `n·dt_s`);
    /// Dormand–Prince clips its steps to land on it. A record is also written at t = 0 and
    /// at the last step reached, on the grid or not (the end, a stop, an interrupt).
    pub output_interval_s: f64,
    /// Scale of the potential P (used in the records and by the avoidance law).
    pub potential: PotentialScale,
    /// Branch-following FK options.
    pub branch: BranchOptions,
}

impl RunSettings {
    /// The paper's run: RK4 at 1e-4 s, 2.5 s, continuous control, stop below |S| = 1e-3.
    pub fn paper() -> Self {
        Self {
            integrator: Integrator::Rk4 { dt_s: PAPER_DT_S },
            duration_s: PAPER_DURATION_S,
            control: ControlTiming::Continuous,
            s_stop: DEFAULT_S_STOP,
            output_interval_s: DEFAULT_OUTPUT_INTERVAL_S,
            potential: PotentialScale::DetJEtaPhi,
            branch: BranchOptions::default(),
        }
    }
}

impl RunSettings {
    /// Checks that the settings give a run that ends: every step, tolerance, interval and
    /// rate finite and positive (steps and intervals at least [`MIN_STEP_S`]), the duration
    /// finite and not negative, the stop threshold finite and not negative.
    /// [`SimulationBuilder::build`] calls it, so that a library caller who skips the scenario
    /// file cannot build a run that never ends (RK4 at `dt_s = 0` would take `usize::MAX`
    /// steps, Dormand–Prince at `output_interval_s = 0` would not advance).
    ///
    /// # Errors
    /// [`SimError::InvalidSettings`] naming the first field out of range and its value.
    pub fn validate(&self) -> Result<(), SimError> {
        let check = |field: &'static str, value: f64, ok: bool, allowed: &'static str| {
            if ok {
                Ok(())
            } else {
                Err(SimError::InvalidSettings {
                    field,
                    value,
                    allowed,
                })
            }
        };
        let step = |field, v: f64| {
            check(
                field,
                v,
                v.is_finite() && v >= MIN_STEP_S,
                "a finite number >= 1e-7 s",
            )
        };
        let positive =
            |field, v: f64| check(field, v, v.is_finite() && v > 0.0, "a finite number > 0");
        match self.integrator {
            Integrator::Rk4 { dt_s } => step("integrator.dt_s", dt_s)?,
            Integrator::DormandPrince {
                rtol,
                atol,
                max_step_s,
            } => {
                positive("integrator.rtol", rtol)?;
                positive("integrator.atol", atol)?;
                step("integrator.max_step_s", max_step_s)?;
            }
        }
        step("output_interval_s", self.output_interval_s)?;
        check(
            "duration_s",
            self.duration_s,
            self.duration_s.is_finite() && self.duration_s >= 0.0,
            "a finite number >= 0 s",
        )?;
        if let ControlTiming::Sampled { rate_hz } = self.control {
            positive("control.rate_hz", rate_hz)?;
        }
        check(
            "s_stop",
            self.s_stop,
            self.s_stop.is_finite() && self.s_stop >= 0.0,
            "a finite number >= 0",
        )
    }
}

/// The smallest integrator step, largest step and output interval a run accepts, seconds
/// ([`RunSettings::validate`]; the scenario file's bound too, and so its largest control
/// rate, 1e7 Hz): below it a run of any length would take more steps than it could finish.
pub const MIN_STEP_S: f64 = 1e-7;

/// The paper's RK4 step, seconds.
pub const PAPER_DT_S: f64 = 1e-4;

/// The paper's run length, seconds (its figures' time axis).
pub const PAPER_DURATION_S: f64 = 2.5;

/// Every this many RK4 steps the step's end is evaluated with fresh `sin_cos`; the other
/// evaluations rotate the step start's cosines and sines (exact to rounding,
/// `rrr3_geometry::Trig::rotate`), so rounding accumulates over at most this many steps.
pub const FRESH_TRIG_EVERY: usize = 256;

/// Default output grid of both integrators, seconds (one record per millisecond).
pub const DEFAULT_OUTPUT_INTERVAL_S: f64 = 1e-3;

/// Default `|S|` at which a run is declared singular. At the paper's scale `|S| = 1e-3`
/// means `|det Jηφ| ≈ 6e-7 m⁴` and a condition number of Jηφ in the thousands: the
/// torques needed to follow the path grow like `1/S` from there.
pub const DEFAULT_S_STOP: f64 = 1e-3;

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
                let mut msg = format!("failed at t = {t_s:.4} s: {error}");
                let mut src = std::error::Error::source(error);
                while let Some(e) = src {
                    msg.push_str(": ");
                    msg.push_str(&e.to_string());
                    src = e.source();
                }
                msg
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

/// One recorded instant of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Record {
    /// Time, seconds.
    pub t_s: f64,
    /// The configuration.
    pub config: Configuration,
    /// θ̇, rad/s.
    pub theta_dot: Vector3<f64>,
    /// Platform centroid, metres.
    pub position_m: [f64; 2],
    /// Reference point, metres.
    pub reference_m: [f64; 2],
    /// Tracking error `r1 − r1d`, metres.
    pub error_m: [f64; 2],
    /// S (eq. 37).
    pub s: f64,
    /// `det Jηφ`, m⁴.
    pub det_j_eta_phi: f64,
    /// Applied torque τ, N·m: what the motors give the plant, after the actuators' delay
    /// and saturation ([`Simulation::robustness`]).
    pub tau: Vector3<f64>,
    /// Second-task torque τs, N·m (of the controller's output being applied).
    pub tau_s: Vector3<f64>,
    /// The torque the controller commanded at its latest evaluation, before delay and
    /// saturation, N·m (equal to `tau` in the ideal loop).
    pub tau_cmd: Vector3<f64>,
    /// Which joints' applied torque is clipped at the torque limit.
    pub saturated: [bool; 3],
    /// The tracking error as the controller estimated it at its latest evaluation (its own
    /// FK of the measured θ, its own model), metres. `error_m` is the plant's true error.
    pub error_est_m: [f64; 2],
    /// `|η|∞`, metres.
    pub loop_residual_m: f64,
    /// Kinetic energy, joules.
    pub kinetic_energy_j: f64,
    /// Work done by the actuators since t = 0, joules.
    pub work_j: f64,
}

/// What a run produced: the records it was asked to keep, the aggregates of every step, and
/// why it stopped. Made by a run only (`#[non_exhaustive]`).
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct RunResult {
    /// The records kept, in time order, by the policy of [`RunOptions::keep`]: with
    /// [`KeepRecords::All`] (what [`Simulation::run`] does) every written record, i.e. every
    /// point of the output grid up to the stop; with [`KeepRecords::Every`] or
    /// [`KeepRecords::AtMost`] a strided subset that always ends with the last written
    /// record; with [`KeepRecords::None`] nothing. The summary never depends on it: see
    /// [`RunResult::stats`].
    pub records: Vec<Record>,
    /// Records written on the output grid (to the sink, if any), whether kept or not.
    pub records_written: usize,
    /// Aggregates over every step (not only the written records).
    pub stats: RunStats,
    /// Why the run stopped.
    pub stop: StopReason,
    /// Wall-clock time of the integration, seconds; NaN (not measured) without the
    /// `wall-clock` feature.
    pub wall_time_s: f64,
    /// Integrator steps taken (accepted).
    pub steps: usize,
    /// Steps rejected by the adaptive integrator.
    pub rejected_steps: usize,
    /// Derivative evaluations (FK + dynamics + control).
    pub evaluations: usize,
}

/// Which written records a run keeps in [`RunResult::records`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum KeepRecords {
    /// Every written record (memory grows with the run's length).
    All,
    /// Every n-th written record (n ≥ 1), and the last one.
    Every(usize),
    /// At most about this many records, evenly strided over the run's expected length, and
    /// the last one: a bounded, decimated copy (what the CLI's figures draw).
    AtMost(usize),
    /// None: only the sink sees the records; [`RunResult::stats`] is complete all the same.
    None,
}

/// Where a run's written records go, one at a time, as the run goes (e.g.
/// [`crate::CsvWriter`], which streams them to `timeseries.csv`).
pub trait RecordSink {
    /// Takes the next written record.
    ///
    /// # Errors
    /// Any [`SimError`]; it ends the run ([`Simulation::run_with`] returns it).
    fn record(&mut self, record: &Record) -> Result<(), SimError>;
}

impl<F: FnMut(&Record) -> Result<(), SimError>> RecordSink for F {
    fn record(&mut self, record: &Record) -> Result<(), SimError> {
        self(record)
    }
}

/// How to run: what to keep, where the records go, progress and interruption.
pub struct RunOptions<'a> {
    /// What [`RunResult::records`] keeps.
    pub keep: KeepRecords,
    /// Receives every written record, in time order.
    pub sink: Option<&'a mut dyn RecordSink>,
    /// Called with the simulated time now and then (every 2000 RK4 steps, every 0.2 s of
    /// Dormand–Prince time).
    pub progress: Option<&'a mut dyn FnMut(f64)>,
    /// Checked before every step: once it reads `true` the run stops with
    /// [`StopReason::Interrupted`] at the time reached, and the last step's record is written.
    pub interrupt: Option<&'a AtomicBool>,
}

impl RunOptions<'_> {
    /// Keep every record; no sink, progress or interrupt (what [`Simulation::run`] does).
    pub fn keep_all() -> Self {
        Self {
            keep: KeepRecords::All,
            sink: None,
            progress: None,
            interrupt: None,
        }
    }
}

/// The run's bookkeeping: the aggregates of every step, the output grid, the kept records.
struct Recorder<'a> {
    sink: Option<&'a mut dyn RecordSink>,
    /// Keep every `keep_stride`-th written record; 0: none.
    keep_stride: usize,
    records: Vec<Record>,
    written: usize,
    stats: RunStats,
    /// The last step's record, when it was not on the grid (written by `finish`).
    pending: Option<Record>,
    /// The last written record, when it was not kept (kept by `finish`).
    unkept: Option<Record>,
}

impl<'a> Recorder<'a> {
    fn new(sink: Option<&'a mut dyn RecordSink>, keep: KeepRecords, expected: usize) -> Self {
        let keep_stride = match keep {
            KeepRecords::All => 1,
            KeepRecords::Every(n) => n.max(1),
            KeepRecords::AtMost(m) => expected.div_ceil(m.max(2)).max(1),
            KeepRecords::None => 0,
        };
        // Bounded: a long run with `All` grows the vector as it goes.
        let reserve = expected
            .checked_div(keep_stride)
            .map_or(0, |n| (n + 2).min(1 << 16));
        Self {
            sink,
            keep_stride,
            records: Vec::with_capacity(reserve),
            written: 0,
            stats: RunStats::new(),
            pending: None,
            unkept: None,
        }
    }

    /// One step's record: into the aggregates always, to the output if `on_grid`.
    #[inline]
    fn step(&mut self, r: Record, on_grid: bool) -> Result<(), SimError> {
        self.stats.add(&r);
        if on_grid {
            self.pending = None;
            self.emit(r)
        } else {
            self.pending = Some(r);
            Ok(())
        }
    }

    fn emit(&mut self, r: Record) -> Result<(), SimError> {
        if let Some(s) = self.sink.as_deref_mut() {
            s.record(&r)?;
        }
        if self.keep_stride > 0 {
            if self.written.is_multiple_of(self.keep_stride) {
                self.records.push(r);
                self.unkept = None;
            } else {
                self.unkept = Some(r);
            }
        }
        self.written += 1;
        Ok(())
    }

    /// Writes the last step reached if it was off the grid; keeps the last written record.
    fn finish(&mut self) -> Result<(), SimError> {
        if let Some(r) = self.pending.take() {
            self.emit(r)?;
        }
        if let Some(r) = self.unkept.take() {
            self.records.push(r);
        }
        Ok(())
    }
}

/// A ready-to-run simulation, made by [`Simulation::builder`] (or [`crate::Scenario::build`]).
///
/// Its parts are read-only (the accessors below): the builder checks them together, so none
/// can be changed alone afterwards.
pub struct Simulation {
    model: Model,
    plant: Option<Model>,
    robustness: Robustness,
    controller: Box<dyn Controller>,
    reference: Reference,
    mode: WorkingMode,
    start: Configuration,
    theta_dot0: Vector3<f64>,
    fixed_alpha: Option<f64>,
    settings: RunSettings,
    blocked: Option<StopReason>,
}

/// The parts of a [`Simulation`] before it is built ([`Simulation::builder`]): the five
/// without a default are the builder's arguments, the rest have the defaults named on their
/// setters.
#[must_use = "a builder does nothing until `build` is called"]
pub struct SimulationBuilder {
    model: Model,
    controller: Box<dyn Controller>,
    reference: Reference,
    mode: WorkingMode,
    start_pose: Pose,
    theta_dot0: Vector3<f64>,
    fixed_alpha: Option<f64>,
    settings: RunSettings,
    plant: Option<Model>,
    robustness: Robustness,
    blocked: Option<StopReason>,
}

impl SimulationBuilder {
    /// The start rates θ̇(0), rad/s (default: at rest).
    pub fn theta_dot0(mut self, theta_dot0: Vector3<f64>) -> Self {
        self.theta_dot0 = theta_dot0;
        self
    }

    /// The orientation the controller holds, radians (then reachability is checked at that
    /// α); default: none (the controller moves α).
    pub fn fixed_alpha(mut self, alpha_rad: f64) -> Self {
        self.fixed_alpha = Some(alpha_rad);
        self
    }

    /// The run's settings (default: [`RunSettings::paper`]), checked by
    /// [`SimulationBuilder::build`].
    pub fn settings(mut self, settings: RunSettings) -> Self {
        self.settings = settings;
        self
    }

    /// A different plant for robustness studies (model mismatch); default: the plant is the
    /// controller's model. If its geometry differs (link-length errors), the plant has its
    /// own FK and loop closure: the records show its true configuration, while the
    /// controller computes from its own FK of the measured θ (`docs/model.md` §9.3).
    pub fn plant(mut self, plant: Model) -> Self {
        self.plant = Some(plant);
        self
    }

    /// Sensors and actuators between the controller and the plant (default: the ideal
    /// loop).
    pub fn robustness(mut self, robustness: Robustness) -> Self {
        self.robustness = robustness;
        self
    }

    /// A stop known before the run starts (the `planned` controller without a corridor):
    /// the run records t = 0 and stops with it. Default: none.
    pub fn blocked(mut self, stop: StopReason) -> Self {
        self.blocked = Some(stop);
        self
    }

    /// The simulation, its start configuration the IK of the start pose in the working mode.
    ///
    /// # Errors
    /// [`SimError::InvalidSettings`] for settings that would not give a finite run
    /// ([`RunSettings::validate`]); [`SimError::Geometry`] with
    /// [`GeometryError::Unreachable`] if the start pose is out of reach.
    pub fn build(self) -> Result<Simulation, SimError> {
        self.settings.validate()?;
        let start = inverse_kinematics(self.model.manipulator(), &self.start_pose, self.mode)?;
        Ok(Simulation {
            model: self.model,
            plant: self.plant,
            robustness: self.robustness,
            controller: self.controller,
            reference: self.reference,
            mode: self.mode,
            start,
            theta_dot0: self.theta_dot0,
            fixed_alpha: self.fixed_alpha,
            settings: self.settings,
            blocked: self.blocked,
        })
    }
}

/// The closed loop evaluated at one instant: the plant's branch-following FK, velocity set
/// and reduced model, the controller's output and what the actuators applied, and the
/// derivative of the state. Made by [`Simulation::evaluate`] and [`Simulation::step`].
#[derive(Debug, Clone)]
pub struct Stage {
    /// The plant's evaluation (its true configuration).
    eval: StepEval,
    /// Everything else: the controller's output, what the actuators applied, the derivative.
    parts: StageParts,
}

/// A stage's parts besides the plant's evaluation (which is built where it lives).
#[derive(Debug, Clone)]
struct StageParts {
    /// The controller's output being applied (before saturation).
    ctrl: ControlOutput,
    /// The controller's latest output (`ctrl` unless the actuators delay it).
    cmd: ControlOutput,
    /// Whether the controller ran at this stage (then `cmd` is its output).
    fresh: bool,
    /// The applied torque (after saturation) and the clipped joints.
    tau: Vector3<f64>,
    saturated: [bool; 3],
    /// The controller's own kinematics at its latest evaluation, when it differs from the
    /// plant's (sensor errors or another geometry): the hint of its next FK. Boxed, so that
    /// the ideal loop does not move it around with every stage (at the cost of one
    /// allocation per step when the estimate is apart).
    est_kin: Option<Box<Kinematics>>,
    deriv: State,
    kinetic_energy_j: f64,
}

impl Stage {
    /// A stage to build in: the evaluation is `kin`'s at rest, everything else zero. Its
    /// contents are never read before a stage is built into it.
    fn empty(kin: &Kinematics) -> Self {
        Stage {
            eval: StepEval::buffer(kin),
            parts: StageParts {
                ctrl: ControlOutput::default(),
                cmd: ControlOutput::default(),
                fresh: false,
                tau: Vector3::zeros(),
                saturated: [false; 3],
                est_kin: None,
                deriv: State::zeros(),
                kinetic_energy_j: 0.0,
            },
        }
    }

    fn hint(&self) -> Hint<'_> {
        Hint {
            plant: &self.eval.vel.kin,
            est: self.parts.est_kin.as_deref(),
        }
    }

    fn held(&self) -> Held {
        Held {
            out: self.parts.ctrl,
            cmd: self.parts.cmd,
        }
    }
}

/// Where the branch-following FK of a stage starts: the plant's and the controller's.
#[derive(Clone, Copy)]
struct Hint<'a> {
    plant: &'a Kinematics,
    est: Option<&'a Kinematics>,
}

/// A held (zero-order-hold) output: the one applied, and the controller's latest.
#[derive(Clone, Copy)]
struct Held {
    out: ControlOutput,
    cmd: ControlOutput,
}

/// What drives the plant at a stage.
#[derive(Clone, Copy)]
enum Drive<'a> {
    /// Evaluate the controller and apply its output.
    Control,
    /// Apply a held output; the controller does not run.
    Hold(&'a Held),
    /// A control sample with a delay: apply this (older) output, and evaluate the controller
    /// for the delay line.
    Delayed(&'a ControlOutput),
}

impl<'a> Drive<'a> {
    fn of(held: Option<&'a Held>) -> Self {
        held.map_or(Drive::Control, Drive::Hold)
    }
}

/// Where a stage's controller takes the reference from.
#[derive(Clone, Copy)]
enum Target<'a> {
    /// The reference at the stage's time, from this side of a jump of r̈1d.
    At(Side),
    /// Already known (RK4's k2 and k3 share their time exactly).
    Known(&'a RefPoint),
}

fn stop_from_dynamics(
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

fn stop_from_geometry(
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

impl Simulation {
    /// A simulation of `model` under `controller` tracking `reference` in working mode
    /// `mode`, from `start_pose`; the other parts have defaults ([`SimulationBuilder`]).
    pub fn builder(
        model: Model,
        controller: Box<dyn Controller>,
        reference: Reference,
        mode: WorkingMode,
        start_pose: Pose,
    ) -> SimulationBuilder {
        SimulationBuilder {
            model,
            controller,
            reference,
            mode,
            start_pose,
            theta_dot0: Vector3::zeros(),
            fixed_alpha: None,
            settings: RunSettings::paper(),
            plant: None,
            robustness: Robustness::default(),
            blocked: None,
        }
    }

    /// The controller's dynamic model (and the plant's, unless [`Simulation::plant`] is set:
    /// the paper's exact-model assumption).
    #[inline]
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The plant, when it differs from the controller's model ([`SimulationBuilder::plant`]).
    #[inline]
    pub fn plant(&self) -> Option<&Model> {
        self.plant.as_ref()
    }

    /// Sensors and actuators between the controller and the plant.
    #[inline]
    pub fn robustness(&self) -> &Robustness {
        &self.robustness
    }

    /// The control law.
    #[inline]
    pub fn controller(&self) -> &dyn Controller {
        self.controller.as_ref()
    }

    /// The reference trajectory.
    #[inline]
    pub fn reference(&self) -> &Reference {
        &self.reference
    }

    /// The working mode.
    #[inline]
    pub fn mode(&self) -> WorkingMode {
        self.mode
    }

    /// The start configuration (the IK of the start pose).
    #[inline]
    pub fn start(&self) -> &Configuration {
        &self.start
    }

    /// The start rates θ̇(0), rad/s.
    #[inline]
    pub fn theta_dot0(&self) -> &Vector3<f64> {
        &self.theta_dot0
    }

    /// The orientation the controller holds, if it holds one, radians.
    #[inline]
    pub fn fixed_alpha(&self) -> Option<f64> {
        self.fixed_alpha
    }

    /// The run's settings.
    #[inline]
    pub fn settings(&self) -> &RunSettings {
        &self.settings
    }

    /// The stop known before the run starts, if any ([`SimulationBuilder::blocked`]).
    #[inline]
    pub fn blocked(&self) -> Option<&StopReason> {
        self.blocked.as_ref()
    }

    /// Checks, at 400 instants, that the reference can be reached in the working mode:
    /// at the held α for a fixed-orientation controller, at some α otherwise.
    pub fn check_reference(&self) -> Option<StopReason> {
        let m = self.model.manipulator();
        let dur = self.reference.duration_s().min(self.settings.duration_s);
        let n = 400;
        // Orientations tried for a free-α controller: 720 values, scanned outward from the
        // last one that worked (neighbouring path points are usually reachable at the same α).
        const N_ALPHA: usize = 720;
        let alpha_of =
            |j: usize| -std::f64::consts::PI + j as f64 * std::f64::consts::TAU / N_ALPHA as f64;
        let mut last_ok = ((self.start.alpha + std::f64::consts::PI) / std::f64::consts::TAU
            * N_ALPHA as f64)
            .round()
            .rem_euclid(N_ALPHA as f64) as usize;
        // The IK kernel of every orientation tried, built once (vertex offsets per α).
        let held = self
            .fixed_alpha
            .map(|a| OrientationIk::new(m, self.mode, a));
        let scan: Vec<OrientationIk> = if held.is_some() {
            Vec::new()
        } else {
            (0..N_ALPHA)
                .map(|j| OrientationIk::new(m, self.mode, alpha_of(j)))
                .collect()
        };
        for k in 0..=n {
            let t = dur * k as f64 / n as f64;
            let r = self.reference.at(t).r;
            let reachable = |ik: &OrientationIk| ik.trig_at(r[0], r[1]).is_ok();
            let ok = match &held {
                Some(ik) => reachable(ik),
                None => {
                    let found = (0..N_ALPHA).find_map(|d| {
                        let j = (last_ok
                            + if d % 2 == 0 {
                                d / 2
                            } else {
                                N_ALPHA - d.div_ceil(2)
                            })
                            % N_ALPHA;
                        reachable(&scan[j]).then_some(j)
                    });
                    if let Some(j) = found {
                        last_ok = j;
                    }
                    found.is_some()
                }
            };
            if !ok {
                return Some(StopReason::ReferenceOutOfReach {
                    t_s: t,
                    point_m: [r[0], r[1]],
                });
            }
        }
        None
    }

    /// The closed loop at `(t_s, y)`, FK followed from `hint` (a configuration near `y`'s, on
    /// the branch to stay on: the last accepted one), with the controller computing afresh.
    /// The first stage of a run is `evaluate(0.0, &y0, &Kinematics::new(m, &sim.start)?)`.
    ///
    /// # Errors
    /// The [`StopReason`] the run would stop with here.
    pub fn evaluate(&self, t_s: f64, y: &State, hint: &Kinematics) -> Result<Stage, StopReason> {
        self.stage(
            t_s,
            y,
            Hint {
                plant: hint,
                est: None,
            },
            Drive::Control,
        )
    }

    /// One RK4 step of size `dt_s` from `(t_s, y)`, whose evaluation is `start`, exactly as
    /// [`Simulation::run`] takes it under continuous control: three inner stages, a split at
    /// a jump of the reference's acceleration inside the step, and the evaluation at the
    /// step's end, written into `end` (the next step's `start`; the run alternates two
    /// stages, so that no evaluation is moved). Returns the state at the step's end. `end`
    /// may hold any earlier stage; after an error its contents are unspecified. Exposed so
    /// that benchmarks and tests time and check the runner's own step rather than a copy of
    /// it.
    ///
    /// # Errors
    /// The [`StopReason`] the run would stop with in this step.
    pub fn step(
        &self,
        t_s: f64,
        dt_s: f64,
        y: &State,
        start: &Stage,
        end: &mut Stage,
    ) -> Result<State, StopReason> {
        self.rk4_advance(t_s, t_s + dt_s, y, start, None, Drive::Control, false, end)
            .map(|(y1, _)| y1)
    }

    /// The derivative `(θ̇, θ̈, τ·θ̇)` at a stage.
    pub fn derivative_of(stage: &Stage) -> &State {
        &stage.parts.deriv
    }

    /// The RK4 step from `t` to `t1` of the run loop: `held` is the zero-order hold's output
    /// (`None`: continuous control), `end` what drives the plant at the step's end (the
    /// control sample, if one falls due there), `fresh_trig` whether the end's FK calls
    /// `sin_cos` afresh instead of rotating the step start's (the run does so every
    /// [`FRESH_TRIG_EVERY`] steps, so that rounding cannot accumulate). The evaluation at
    /// the step's end is written into `out` (whose evaluation is also the inner stages'
    /// scratch). Returns the new state and the number of evaluations made.
    #[allow(
        clippy::too_many_arguments,
        reason = "internal: the run loop's state for one step"
    )]
    #[inline(always)]
    fn rk4_advance(
        &self,
        t: f64,
        t1: f64,
        y: &State,
        cur: &Stage,
        held: Option<&Held>,
        end: Drive<'_>,
        fresh_trig: bool,
        out: &mut Stage,
    ) -> Result<(State, usize), StopReason> {
        let dt = t1 - t;
        // A jump of the reference acceleration inside the step: split the step there, so
        // that RK4 never integrates across a discontinuity of its right-hand side.
        let split = self
            .reference
            .breakpoints()
            .iter()
            .find(|&&b| b > t + 1e-9 * dt && b < t1 - 1e-9 * dt);
        // The last inner stage and the step's end are at the same instant t1: they share
        // the reference (computed if either runs the controller).
        let end_ref = (held.is_none() || !matches!(end, Drive::Hold(_)))
            .then(|| self.reference.at_side(t1, Side::Right));
        let at_end = end_ref
            .as_ref()
            .map_or(Target::At(Side::Right), Target::Known);
        let (y1, evals) = match split {
            None => {
                let y1 = self.rk4_step(
                    t,
                    dt,
                    t1,
                    y,
                    &cur.parts.deriv,
                    cur.hint(),
                    held,
                    at_end,
                    &mut out.eval,
                )?;
                self.stage_into(t1, &y1, cur.hint(), end, !fresh_trig, at_end, out)?;
                (y1, 4)
            }
            Some(&tb) => {
                let ya = self.rk4_step(
                    t,
                    tb - t,
                    tb,
                    y,
                    &cur.parts.deriv,
                    cur.hint(),
                    held,
                    Target::At(Side::Left),
                    &mut out.eval,
                )?;
                // Rare (once per breakpoint): the mid stage is a copy, then built in place.
                let mut mid = cur.clone();
                self.stage_into(
                    tb,
                    &ya,
                    cur.hint(),
                    Drive::of(held),
                    false,
                    Target::At(Side::Right),
                    &mut mid,
                )?;
                let y1 = self.rk4_step(
                    tb,
                    t1 - tb,
                    t1,
                    &ya,
                    &mid.parts.deriv,
                    mid.hint(),
                    held,
                    at_end,
                    &mut out.eval,
                )?;
                self.stage_into(t1, &y1, mid.hint(), end, !fresh_trig, at_end, out)?;
                (y1, 8)
            }
        };
        Ok((y1, evals))
    }

    /// The derivative only, for inner integrator stages, where nothing else is kept: the
    /// evaluation is built in `scratch`.
    #[inline]
    #[allow(
        clippy::too_many_arguments,
        reason = "internal: one inner stage's inputs"
    )]
    fn derivative(
        &self,
        t: f64,
        y: &State,
        hint: Hint<'_>,
        held: Option<&Held>,
        target: Target<'_>,
        scratch: &mut StepEval,
    ) -> Result<State, StopReason> {
        self.stage_core(t, y, hint, Drive::of(held), true, true, target, scratch)
            .map(|parts| parts.deriv)
    }

    /// One classical RK4 step of size `h` from `(t, y)` with `k1` known, ending at `t_end`
    /// (the caller's end time, `t + h` up to rounding, so that the last stage and the step's
    /// end see the same instant); `end_target` is the reference the last stage sees (from the
    /// left when the step ends on a breakpoint, or already known).
    #[inline]
    #[allow(clippy::too_many_arguments, reason = "internal: one RK4 step's inputs")]
    fn rk4_step(
        &self,
        t: f64,
        h: f64,
        t_end: f64,
        y: &State,
        k1: &State,
        q0: Hint<'_>,
        held: Option<&Held>,
        end_target: Target<'_>,
        scratch: &mut StepEval,
    ) -> Result<State, StopReason> {
        // k2 and k3 share their time exactly, so under continuous control they share the
        // reference too (a held output needs none).
        let t_mid = t + 0.5 * h;
        let mid_ref = held
            .is_none()
            .then(|| self.reference.at_side(t_mid, Side::Right));
        let mid = mid_ref
            .as_ref()
            .map_or(Target::At(Side::Right), Target::Known);
        let k2 = self.derivative(t_mid, &(y + k1 * (0.5 * h)), q0, held, mid, scratch)?;
        let k3 = self.derivative(t_mid, &(y + k2 * (0.5 * h)), q0, held, mid, scratch)?;
        let k4 = self.derivative(t_end, &(y + k3 * h), q0, held, end_target, scratch)?;
        Ok(y + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0))
    }

    /// A stage, as a new value (the first of a run, and the rare ones off the step pattern).
    #[inline]
    fn stage(
        &self,
        t: f64,
        y: &State,
        hint: Hint<'_>,
        drive: Drive<'_>,
    ) -> Result<Stage, StopReason> {
        // Any value of the type will do as the space to build in: the hint's own evaluation
        // is at hand only as kinematics, so start from an empty stage of it.
        let mut out = Stage::empty(hint.plant);
        self.stage_into(t, y, hint, drive, false, Target::At(Side::Right), &mut out)?;
        Ok(out)
    }

    /// The model the plant's configuration comes from: the plant's own if its geometry
    /// differs from the controller's model, else the controller's (the same FK).
    #[inline]
    fn truth_model(&self) -> &Model {
        match &self.plant {
            Some(p) if !same_geometry(p.manipulator(), self.model.manipulator()) => p,
            _ => &self.model,
        }
    }

    /// Whether the controller's view differs from the plant's configuration (sensor errors,
    /// or a plant of another geometry): then it runs its own FK of the measured θ.
    #[inline]
    fn estimates_apart(&self) -> bool {
        !self.robustness.sensors.is_exact() || !std::ptr::eq(self.truth_model(), &self.model)
    }

    /// The actuators' delay in control samples (0 under continuous control).
    fn delay_samples(&self) -> usize {
        match self.settings.control {
            ControlTiming::Continuous => 0,
            ControlTiming::Sampled { .. } => self.robustness.actuators.delay_samples,
        }
    }

    /// The delay line of a run whose first stage is `first`, if the actuators delay.
    fn delay_line(&self, first: &Stage) -> Option<DelayLine> {
        let n = self.delay_samples();
        (n > 0).then(|| DelayLine::new(n, first.parts.cmd))
    }

    /// The controller at one instant: the measurement of the plant's `(θ, θ̇)`, the
    /// controller's own evaluation of it when it differs from the plant's (`est_hint` starts
    /// its FK), and the law. Returns the output and the controller's kinematics (when apart).
    #[allow(
        clippy::too_many_arguments,
        reason = "internal: one controller evaluation's inputs"
    )]
    #[inline(always)]
    fn control(
        &self,
        t: f64,
        theta: &Vector3<f64>,
        theta_dot: &Vector3<f64>,
        eval: &StepEval,
        est_hint: Option<&Kinematics>,
        branch: &BranchOptions,
        target: Target<'_>,
    ) -> Result<(ControlOutput, Option<Box<Kinematics>>), StopReason> {
        let est_eval;
        let mut theta_dot_m = *theta_dot;
        let est = if self.estimates_apart() {
            let sample = match self.settings.control {
                ControlTiming::Sampled { rate_hz } => Some((t * rate_hz).round() as u64),
                ControlTiming::Continuous => None,
            };
            let (theta_m, td) = self.robustness.sensors.measure(sample, theta, theta_dot);
            theta_dot_m = td;
            let hint = est_hint.unwrap_or(&eval.vel.kin);
            est_eval = self
                .model
                .evaluate_from(
                    hint,
                    &theta_m,
                    &theta_dot_m,
                    self.settings.potential,
                    branch,
                )
                .map_err(|e| stop_from_dynamics(&e, t, hint.config(), &self.model))?;
            if est_eval.vel.kin.s().abs() < self.settings.s_stop {
                return Err(StopReason::Singularity {
                    t_s: t,
                    s: est_eval.vel.kin.s(),
                    pose: rrr3_geometry::closure::pose_of(
                        self.model.manipulator(),
                        &est_eval.config,
                    ),
                });
            }
            Some(&est_eval)
        } else {
            None
        };
        let input = ControlInput {
            model: &self.model,
            eval: est.unwrap_or(eval),
            theta_dot: &theta_dot_m,
            reference: match target {
                Target::At(side) => self.reference.at_side(t, side),
                Target::Known(r) => *r,
            },
            t_s: t,
        };
        let out = self.controller.compute(&input).map_err(|e| match e {
            ControlError::TaskSingular { det, .. } => StopReason::TaskSingular { t_s: t, det },
            ControlError::Dynamics(d) => stop_from_dynamics(&d, t, &input.eval.config, &self.model),
            error => StopReason::Failed { t_s: t, error },
        })?;
        Ok((out, est.map(|e| Box::new(e.vel.kin.clone()))))
    }

    /// A stage built in `out`; `incremental_trig` lets its FK rotate the hint's cosines and
    /// sines instead of calling `sin_cos` (if [`RunSettings::branch`] allows it); `target`
    /// is where its controller takes the reference from.
    #[allow(clippy::too_many_arguments, reason = "internal: one stage's inputs")]
    #[inline(always)]
    fn stage_into(
        &self,
        t: f64,
        y: &State,
        hint: Hint<'_>,
        drive: Drive<'_>,
        incremental_trig: bool,
        target: Target<'_>,
        out: &mut Stage,
    ) -> Result<(), StopReason> {
        let parts = self.stage_core(
            t,
            y,
            hint,
            drive,
            false,
            incremental_trig,
            target,
            &mut out.eval,
        )?;
        out.parts = parts;
        Ok(())
    }

    /// The body of a stage: the plant's evaluation, built in `eval`, and the rest of the
    /// stage's parts; `inner` marks an integrator's inner stage (discarded after its
    /// derivative: it needs no hint for a next FK, nor its kinetic energy).
    #[allow(clippy::too_many_arguments, reason = "internal: one stage's inputs")]
    #[inline(always)]
    fn stage_core(
        &self,
        t: f64,
        y: &State,
        hint: Hint<'_>,
        drive: Drive<'_>,
        inner: bool,
        incremental_trig: bool,
        target: Target<'_>,
        eval: &mut StepEval,
    ) -> Result<StageParts, StopReason> {
        if !y.iter().all(|v| v.is_finite()) {
            return Err(StopReason::NonFiniteState { t_s: t });
        }
        let theta = Vector3::new(y[0], y[1], y[2]);
        let theta_dot = Vector3::new(y[3], y[4], y[5]);
        let mut branch = self.settings.branch;
        branch.incremental_trig &= incremental_trig;
        let truth = self.truth_model();
        truth
            .evaluate_from_into(
                hint.plant,
                &theta,
                &theta_dot,
                self.settings.potential,
                &branch,
                eval,
            )
            .map_err(|e| stop_from_dynamics(&e, t, hint.plant.config(), truth))?;
        let eval = &*eval;
        if eval.vel.kin.s().abs() < self.settings.s_stop {
            return Err(StopReason::Singularity {
                t_s: t,
                s: eval.vel.kin.s(),
                pose: rrr3_geometry::closure::pose_of(truth.manipulator(), &eval.config),
            });
        }
        let (ctrl, cmd, fresh, est_kin) = match drive {
            Drive::Hold(h) => (
                h.out,
                h.cmd,
                false,
                hint.est.filter(|_| !inner).map(|k| Box::new(k.clone())),
            ),
            Drive::Control | Drive::Delayed(_) => {
                let (out, k) =
                    self.control(t, &theta, &theta_dot, eval, hint.est, &branch, target)?;
                let applied = match drive {
                    Drive::Delayed(d) => *d,
                    _ => out,
                };
                (applied, out, true, k)
            }
        };
        let (tau, saturated) = self.robustness.actuators.saturate(&ctrl.tau);
        let own_reduced;
        let plant_reduced = match &self.plant {
            Some(p) if std::ptr::eq(truth, &self.model) => {
                own_reduced = p.reduced(&eval.vel.kin, &eval.vel.rates);
                &own_reduced
            }
            _ => &eval.reduced,
        };
        let acc = plant_reduced
            .forward(&tau)
            .map_err(|e| stop_from_dynamics(&e, t, &eval.config, truth))?;
        let power = tau.dot(&theta_dot);
        let deriv = State::from_column_slice(&[
            theta_dot[0],
            theta_dot[1],
            theta_dot[2],
            acc[0],
            acc[1],
            acc[2],
            power,
        ]);
        if !deriv.iter().all(|v| v.is_finite()) {
            return Err(StopReason::NonFiniteState { t_s: t });
        }
        let kinetic_energy_j = if inner {
            0.0
        } else {
            plant_reduced.kinetic_energy(&theta_dot)
        };
        Ok(StageParts {
            ctrl,
            cmd,
            fresh,
            tau,
            saturated,
            est_kin,
            deriv,
            kinetic_energy_j,
        })
    }

    fn record(&self, t: f64, y: &State, st: &Stage) -> Record {
        let truth = self.truth_model();
        let m = truth.manipulator();
        let kin = &st.eval.vel.kin;
        let pc = truth.centroid().position(kin.trig());
        let rp = self.reference.at(t);
        let theta_dot = Vector3::new(y[3], y[4], y[5]);
        Record {
            t_s: t,
            config: st.eval.config,
            theta_dot,
            position_m: pc,
            reference_m: [rp.r[0], rp.r[1]],
            error_m: [pc[0] - rp.r[0], pc[1] - rp.r[1]],
            s: kin.s(),
            det_j_eta_phi: -m.det_scale() * kin.s(),
            tau: st.parts.tau,
            tau_s: st.parts.ctrl.tau_s,
            tau_cmd: st.parts.cmd.tau,
            saturated: st.parts.saturated,
            error_est_m: [st.parts.cmd.error[0], st.parts.cmd.error[1]],
            loop_residual_m: rrr3_geometry::closure::eta(m, kin.trig()).amax(),
            kinetic_energy_j: st.parts.kinetic_energy_j,
            work_j: y[6],
        }
    }

    fn initial_state(&self) -> State {
        let q = &self.start;
        State::from_column_slice(&[
            q.theta[0],
            q.theta[1],
            q.theta[2],
            self.theta_dot0[0],
            self.theta_dot0[1],
            self.theta_dot0[2],
            0.0,
        ])
    }

    /// Runs to completion or to the first stop, keeping every written record. Never panics
    /// on a numerical failure: the records up to that moment are returned with the reason.
    pub fn run(&self) -> RunResult {
        self.run_unfailing(RunOptions::keep_all())
    }

    /// As [`Simulation::run`], calling `progress(t)` now and then.
    pub fn run_with_progress(&self, progress: &mut dyn FnMut(f64)) -> RunResult {
        self.run_unfailing(RunOptions {
            progress: Some(progress),
            ..RunOptions::keep_all()
        })
    }

    fn run_unfailing(&self, opts: RunOptions<'_>) -> RunResult {
        debug_assert!(opts.sink.is_none());
        match self.run_with(opts) {
            Ok(r) => r,
            // Only a sink can fail, and there is none.
            Err(e) => unreachable!("a run without a sink failed: {e}"),
        }
    }

    /// Runs with the given options: the written records go to `opts.sink` as the run goes,
    /// [`RunResult::records`] keeps what `opts.keep` says, and `opts.interrupt` can stop the
    /// run between two steps. Memory does not grow with the run's length unless
    /// [`KeepRecords::All`] is asked for.
    ///
    /// # Errors
    /// Only the sink's: the first error it returns ends the run.
    pub fn run_with(&self, opts: RunOptions<'_>) -> Result<RunResult, SimError> {
        let clock = WallClock::start();
        let RunOptions {
            keep,
            sink,
            progress,
            interrupt,
        } = opts;
        let mut no_progress = |_t: f64| {};
        let progress: &mut dyn FnMut(f64) = match progress {
            Some(p) => p,
            None => &mut no_progress,
        };
        let interrupted = || interrupt.is_some_and(|f| f.load(Ordering::Relaxed));
        // Saturating: a float-to-int cast saturates, and the sum must not overflow.
        let expected =
            ((self.settings.duration_s / self.output_step_s()).ceil() as usize).saturating_add(2);
        let mut rec = Recorder::new(sink, keep, expected);
        let mut steps = (0, 0, 0);
        let stop = self.run_into(&mut rec, &mut steps, progress, &interrupted)?;
        rec.finish()?;
        let (steps, rejected_steps, evaluations) = steps;
        Ok(RunResult {
            records: rec.records,
            records_written: rec.written,
            stats: rec.stats,
            stop,
            wall_time_s: clock.elapsed_s(),
            steps,
            rejected_steps,
            evaluations,
        })
    }

    /// The spacing of the written records, seconds (RK4: a whole number of steps).
    fn output_step_s(&self) -> f64 {
        match self.settings.integrator {
            Integrator::Rk4 { dt_s } => dt_s * self.rk4_stride(dt_s) as f64,
            Integrator::DormandPrince { .. } => self.settings.output_interval_s,
        }
    }

    /// RK4 writes every `rk4_stride`-th step.
    fn rk4_stride(&self, dt_s: f64) -> usize {
        ((self.settings.output_interval_s / dt_s).round() as usize).max(1)
    }

    /// The run from t = 0; `counts` are (accepted steps, rejected steps, evaluations).
    fn run_into(
        &self,
        rec: &mut Recorder<'_>,
        counts: &mut (usize, usize, usize),
        progress: &mut dyn FnMut(f64),
        interrupted: &dyn Fn() -> bool,
    ) -> Result<StopReason, SimError> {
        let y0 = self.initial_state();
        let start_kin = match Kinematics::new(self.model.manipulator(), &self.start) {
            Ok(k) => k,
            Err(e) => return Ok(stop_from_dynamics(&e.into(), 0.0, &self.start, &self.model)),
        };
        // A plant of its own geometry starts at its own configuration at the same θ.
        let truth = self.truth_model();
        let plant_kin = if std::ptr::eq(truth, &self.model) {
            None
        } else {
            let Some(q) = plant_start(truth.manipulator(), &self.start, self.mode) else {
                return Ok(StopReason::FkNotConverged {
                    t_s: 0.0,
                    iterations: 0,
                    residual_m: f64::INFINITY,
                });
            };
            match Kinematics::new(truth.manipulator(), &q) {
                Ok(k) => Some(k),
                Err(e) => return Ok(stop_from_dynamics(&e.into(), 0.0, &q, truth)),
            }
        };
        let hint = match &plant_kin {
            Some(p) => Hint {
                plant: p,
                est: Some(&start_kin),
            },
            None => Hint {
                plant: &start_kin,
                est: self.estimates_apart().then_some(&start_kin),
            },
        };
        // With a delay, the motors give nothing until the first output arrives.
        let idle = ControlOutput::default();
        let drive = if self.delay_samples() > 0 {
            Drive::Delayed(&idle)
        } else {
            Drive::Control
        };
        let first = match self.stage(0.0, &y0, hint, drive) {
            Ok(s) => s,
            Err(stop) => return Ok(stop),
        };
        counts.2 += 1;
        rec.step(self.record(0.0, &y0, &first), true)?;
        if let Some(stop) = self.blocked.clone().or_else(|| self.check_reference()) {
            return Ok(stop);
        }
        match self.settings.integrator {
            Integrator::Rk4 { dt_s } => {
                self.run_rk4(dt_s, y0, first, rec, counts, progress, interrupted)
            }
            Integrator::DormandPrince {
                rtol,
                atol,
                max_step_s,
            } => self.run_dopri(
                rtol,
                atol,
                max_step_s,
                self.settings.output_interval_s,
                y0,
                first,
                rec,
                counts,
                progress,
                interrupted,
            ),
        }
    }

    fn sample_period(&self) -> Option<f64> {
        match self.settings.control {
            ControlTiming::Continuous => None,
            ControlTiming::Sampled { rate_hz } => Some(1.0 / rate_hz),
        }
    }

    fn run_rk4(
        &self,
        dt: f64,
        mut y: State,
        mut cur: Stage,
        rec: &mut Recorder<'_>,
        counts: &mut (usize, usize, usize),
        progress: &mut dyn FnMut(f64),
        interrupted: &dyn Fn() -> bool,
    ) -> Result<StopReason, SimError> {
        let n_steps = (self.settings.duration_s / dt).round() as usize;
        let stride = self.rk4_stride(dt);
        let period = self.sample_period();
        let mut held: Option<Held> = period.map(|_| cur.held());
        let mut line = self.delay_line(&cur);
        let mut next_sample = period.unwrap_or(f64::INFINITY);
        // Two stages, alternated: each step builds its end in the other one.
        let mut spare = cur.clone();
        let (mut cur, mut next) = (&mut cur, &mut spare);
        for k in 0..n_steps {
            let t = k as f64 * dt;
            let t1 = (k + 1) as f64 * dt;
            if k % 2000 == 0 {
                progress(t);
            }
            if interrupted() {
                return Ok(StopReason::Interrupted { t_s: t });
            }
            let h = held.as_ref();
            // The ZOH sample at the end of this step, if one falls due there.
            let sample_now = period.is_some() && t1 >= next_sample - 1e-9 * dt;
            let drive = match (&line, sample_now) {
                (_, false) => Drive::of(h),
                (Some(l), true) => Drive::Delayed(l.front()),
                (None, true) => Drive::Control,
            };
            let fresh_trig = (k + 1) % FRESH_TRIG_EVERY == 0;
            let (y1, evals) = match self.rk4_advance(t, t1, &y, cur, h, drive, fresh_trig, next) {
                Ok(v) => v,
                Err(stop) => {
                    // A failed step counts its four stages.
                    counts.2 += 4;
                    return Ok(stop);
                }
            };
            counts.2 += evals;
            y = y1;
            if let Some(p) = period
                && sample_now
            {
                if let Some(l) = &mut line
                    && next.parts.fresh
                {
                    l.advance(next.parts.cmd);
                }
                held = Some(next.held());
                while next_sample <= t1 + 1e-9 * dt {
                    next_sample += p;
                }
            }
            std::mem::swap(&mut cur, &mut next);
            counts.0 += 1;
            let on_grid = (k + 1) % stride == 0 || k + 1 == n_steps;
            rec.step(self.record(t1, &y, cur), on_grid)?;
        }
        Ok(StopReason::Completed)
    }

    #[allow(
        clippy::too_many_arguments,
        reason = "internal: the integrator's own settings"
    )]
    fn run_dopri(
        &self,
        rtol: f64,
        atol: f64,
        max_step: f64,
        out_dt: f64,
        mut y: State,
        mut cur: Stage,
        rec: &mut Recorder<'_>,
        counts: &mut (usize, usize, usize),
        progress: &mut dyn FnMut(f64),
        interrupted: &dyn Fn() -> bool,
    ) -> Result<StopReason, SimError> {
        const C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
        const A: [[f64; 6]; 7] = [
            [0.0; 6],
            [0.2, 0.0, 0.0, 0.0, 0.0, 0.0],
            [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
            [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
            [
                19372.0 / 6561.0,
                -25360.0 / 2187.0,
                64448.0 / 6561.0,
                -212.0 / 729.0,
                0.0,
                0.0,
            ],
            [
                9017.0 / 3168.0,
                -355.0 / 33.0,
                46732.0 / 5247.0,
                49.0 / 176.0,
                -5103.0 / 18656.0,
                0.0,
            ],
            [
                35.0 / 384.0,
                0.0,
                500.0 / 1113.0,
                125.0 / 192.0,
                -2187.0 / 6784.0,
                11.0 / 84.0,
            ],
        ];
        const E: [f64; 7] = [
            71.0 / 57600.0,
            0.0,
            -71.0 / 16695.0,
            71.0 / 1920.0,
            -17253.0 / 339200.0,
            22.0 / 525.0,
            -1.0 / 40.0,
        ];
        let t_end = self.settings.duration_s;
        let breaks = self.reference.breakpoints();
        let period = self.sample_period();
        let mut held: Option<Held> = period.map(|_| cur.held());
        let mut line = self.delay_line(&cur);
        let mut next_sample = period.unwrap_or(f64::INFINITY);
        let mut next_out = out_dt;
        // Two stages, alternated: each step builds its new point in the other one.
        let mut spare = cur.clone();
        let (mut cur, mut next) = (&mut cur, &mut spare);
        let mut t = 0.0;
        let mut h = (1e-4f64).min(max_step);
        let h_min = 1e-12;
        let mut last_progress = 0.0;
        while t < t_end - 1e-12 {
            if t - last_progress > 0.2 {
                progress(t);
                last_progress = t;
            }
            if interrupted() {
                return Ok(StopReason::Interrupted { t_s: t });
            }
            // Land exactly on the output grid, the control samples and the end.
            let next_break = breaks
                .iter()
                .copied()
                .find(|&b| b > t + 1e-12)
                .unwrap_or(f64::INFINITY);
            let limit = next_out.min(next_sample).min(t_end).min(next_break);
            let mut hs = h.min(max_step);
            let clipped = t + hs >= limit - 1e-12;
            if clipped {
                hs = limit - t;
            }
            let q0 = cur.hint();
            let hold = held.as_ref();
            let at_sample_drive = match &line {
                Some(l) => Drive::Delayed(l.front()),
                None => Drive::Control,
            };
            // The new point's stage sees the step from its left: the held output (a control
            // sample due there is taken after the step is accepted, so that the error
            // estimate never sees the jump of the torque), and the reference from before a
            // breakpoint.
            let new_side = if (t + hs) >= next_break - 1e-12 {
                Side::Left
            } else {
                Side::Right
            };
            // Stages 5 and 6 are both at t + hs (c = 1): seen from the same side under
            // continuous control, they share the reference.
            let new_ref = (new_side == Side::Right && hold.is_none())
                .then(|| self.reference.at_side(t + C[6] * hs, Side::Right));
            let mut k: [State; 7] = [cur.parts.deriv; 7];
            let mut failed: Option<StopReason> = None;
            for i in 1..7 {
                let mut yi = y;
                for j in 0..i {
                    yi += k[j] * (hs * A[i][j]);
                }
                let ti = t + C[i] * hs;
                let target = match (&new_ref, i) {
                    (Some(r), 5 | 6) => Target::Known(r),
                    (_, 6) => Target::At(new_side),
                    _ => Target::At(Side::Right),
                };
                // Inner stages rotate the step start's trig and keep their derivative only.
                // The last stage is the new point: its trig is fresh, it is built in `next`.
                let done = if i < 6 {
                    self.derivative(ti, &yi, q0, hold, target, &mut next.eval)
                        .map(|d| k[i] = d)
                } else {
                    self.stage_into(ti, &yi, q0, Drive::of(hold), false, target, next)
                        .map(|()| k[i] = next.parts.deriv)
                };
                if let Err(stop) = done {
                    failed = Some(stop);
                    break;
                }
            }
            counts.2 += 6;
            if let Some(stop) = failed {
                // A failed stage: retry smaller; give up below h_min.
                h = hs * 0.25;
                counts.1 += 1;
                if h < h_min {
                    return Ok(stop);
                }
                continue;
            }
            let mut y_new = y;
            for j in 0..6 {
                y_new += k[j] * (hs * A[6][j]);
            }
            let mut err = 0.0;
            for c in 0..7 {
                let mut e = 0.0;
                for j in 0..7 {
                    e += E[j] * k[j][c];
                }
                let sc = atol + rtol * y[c].abs().max(y_new[c].abs());
                err += (hs * e / sc).powi(2);
            }
            let err = (err / 7.0).sqrt();
            let factor = if err == 0.0 {
                5.0
            } else {
                (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
            };
            if err <= 1.0 {
                t += hs;
                y = y_new;
                std::mem::swap(&mut cur, &mut next);
                counts.0 += 1;
                if let Some(p) = period
                    && t >= next_sample - 1e-12
                {
                    // The control sample at the new point: the controller runs there, and its
                    // output drives the next step.
                    match self.stage(t, &y, cur.hint(), at_sample_drive) {
                        Ok(s) => *cur = s,
                        Err(stop) => return Ok(stop),
                    }
                    counts.2 += 1;
                    if let Some(l) = &mut line
                        && cur.parts.fresh
                    {
                        l.advance(cur.parts.cmd);
                    }
                    held = Some(cur.held());
                    while next_sample <= t + 1e-12 {
                        next_sample += p;
                    }
                }
                if t >= next_break - 1e-12 {
                    // No first-same-as-last across a breakpoint: the next step starts from the
                    // reference's value after it.
                    match self.stage(t, &y, cur.hint(), Drive::of(held.as_ref())) {
                        Ok(s) => *cur = s,
                        Err(stop) => return Ok(stop),
                    }
                    counts.2 += 1;
                }
                let on_grid = t >= next_out - 1e-12 || t >= t_end - 1e-12;
                rec.step(self.record(t, &y, cur), on_grid)?;
                if on_grid {
                    while next_out <= t + 1e-12 {
                        next_out += out_dt;
                    }
                }
                // Do not let a clipped step shrink the controller's idea of a good step.
                h = if clipped {
                    h.max(hs * factor)
                } else {
                    hs * factor
                };
            } else {
                counts.1 += 1;
                h = hs * factor;
                // A clipped step was stretched to its limit: retry at most half of it, so
                // that the stretch cannot give back the same rejected step for ever.
                if clipped {
                    h = h.min(0.5 * hs);
                }
                if h < h_min {
                    return Ok(StopReason::StepSizeTooSmall { t_s: t, h_s: h });
                }
            }
        }
        Ok(StopReason::Completed)
    }
}

/// The integration's wall clock. `std::time::Instant::now` panics on
/// wasm32-unknown-unknown, which has no clock in std: without the `wall-clock` feature (on by
/// default; the WebAssembly build leaves it off and times the run in JavaScript) nothing is
/// measured and the time reads NaN.
#[derive(Clone, Copy)]
struct WallClock {
    #[cfg(feature = "wall-clock")]
    start: std::time::Instant,
}

impl WallClock {
    fn start() -> Self {
        Self {
            #[cfg(feature = "wall-clock")]
            start: std::time::Instant::now(),
        }
    }

    fn elapsed_s(&self) -> f64 {
        #[cfg(feature = "wall-clock")]
        let t = self.start.elapsed().as_secs_f64();
        #[cfg(not(feature = "wall-clock"))]
        let t = f64::NAN;
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// [`StopReason::TAGS`] is every variant's tag, in order. The match has no wildcard, so a
    /// new reason does not compile until it is listed here (and in `TAGS`).
    #[test]
    fn tags_lists_every_reason() {
        let pose = Pose {
            x_m: 0.0,
            y_m: 0.0,
            alpha_rad: 0.0,
        };
        let mode = WorkingMode::PAPER;
        let reasons = [
            StopReason::Completed,
            StopReason::Singularity {
                t_s: 0.0,
                s: 0.0,
                pose,
            },
            StopReason::FkNotConverged {
                t_s: 0.0,
                iterations: 0,
                residual_m: 0.0,
            },
            StopReason::TypeISingularity {
                t_s: 0.0,
                legs: Vec::new(),
                modes_before: mode,
                modes_after: mode,
                pose,
            },
            StopReason::BranchJump {
                t_s: 0.0,
                mode,
                correction_rad: 0.0,
            },
            StopReason::ReferenceOutOfReach {
                t_s: 0.0,
                point_m: [0.0; 2],
            },
            StopReason::TaskSingular { t_s: 0.0, det: 0.0 },
            StopReason::NonFiniteState { t_s: 0.0 },
            StopReason::Failed {
                t_s: 0.0,
                error: ControlError::Dynamics(DynamicsError::NonFiniteInput { what: "theta" }),
            },
            StopReason::StepSizeTooSmall { t_s: 0.0, h_s: 0.0 },
            StopReason::NoCorridor {
                s_m: 0.0,
                t_s: 0.0,
                point_m: [0.0; 2],
                alpha_rad: 0.0,
            },
            StopReason::Interrupted { t_s: 0.0 },
        ];
        for r in &reasons {
            match r {
                StopReason::Completed
                | StopReason::Singularity { .. }
                | StopReason::FkNotConverged { .. }
                | StopReason::TypeISingularity { .. }
                | StopReason::BranchJump { .. }
                | StopReason::ReferenceOutOfReach { .. }
                | StopReason::TaskSingular { .. }
                | StopReason::NonFiniteState { .. }
                | StopReason::Failed { .. }
                | StopReason::StepSizeTooSmall { .. }
                | StopReason::NoCorridor { .. }
                | StopReason::Interrupted { .. } => {}
            }
        }
        let tags: Vec<&str> = reasons.iter().map(StopReason::tag).collect();
        assert_eq!(tags, StopReason::TAGS);
    }
}
