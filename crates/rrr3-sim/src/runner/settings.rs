//! What a run is set to: the integrator, the control timing, the duration and the stop
//! threshold, the output grid ([`RunSettings`], checked by [`RunSettings::validate`]), and the
//! paper's values.

use super::*;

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
        /// The first trial step, seconds (default [`DOPRI_FIRST_STEP_S`]; at most
        /// `max_step_s`). The controller grows or shrinks it from there.
        first_step_s: f64,
        /// The run stops with [`StopReason::StepSizeTooSmall`] when a rejected step would
        /// need a step below this, seconds (default [`DOPRI_MIN_STEP_S`]).
        min_step_s: f64,
    },
}

impl Integrator {
    /// Dormand–Prince with the given tolerances and largest step, and the default first
    /// and smallest steps ([`DOPRI_FIRST_STEP_S`], [`DOPRI_MIN_STEP_S`]).
    pub const fn dormand_prince(rtol: f64, atol: f64, max_step_s: f64) -> Self {
        Self::DormandPrince {
            rtol,
            atol,
            max_step_s,
            first_step_s: DOPRI_FIRST_STEP_S,
            min_step_s: DOPRI_MIN_STEP_S,
        }
    }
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
                first_step_s,
                min_step_s,
            } => {
                positive("integrator.rtol", rtol)?;
                positive("integrator.atol", atol)?;
                step("integrator.max_step_s", max_step_s)?;
                positive("integrator.first_step_s", first_step_s)?;
                check(
                    "integrator.min_step_s",
                    min_step_s,
                    min_step_s > 0.0 && min_step_s <= max_step_s,
                    "a number > 0 and <= integrator.max_step_s",
                )?;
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

/// Dormand–Prince's default first trial step, seconds.
pub const DOPRI_FIRST_STEP_S: f64 = 1e-4;

/// Dormand–Prince's default smallest step, seconds: a run whose error control asks for less
/// stops with [`StopReason::StepSizeTooSmall`] (it is stiff there, or the path is singular).
pub const DOPRI_MIN_STEP_S: f64 = 1e-12;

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
