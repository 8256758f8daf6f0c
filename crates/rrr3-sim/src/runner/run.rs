//! A run from t = 0: the entry points ([`Simulation::run`], [`Simulation::run_with`]), the
//! output grid, and the loop shared by both integrators.

use super::*;

impl Simulation {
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

    pub(super) fn run_unfailing(&self, opts: RunOptions<'_>) -> RunResult {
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
        let mut counts = StepCounts::default();
        let stop = self.run_into(&mut rec, &mut counts, progress, &interrupted)?;
        rec.finish()?;
        Ok(RunResult {
            records: rec.records,
            records_written: rec.written,
            stats: rec.stats,
            stop,
            wall_time_s: clock.elapsed_s(),
            steps: counts.accepted,
            rejected_steps: counts.rejected,
            evaluations: counts.evaluations,
        })
    }

    /// The spacing of the written records, seconds (RK4: a whole number of steps).
    pub(super) fn output_step_s(&self) -> f64 {
        match self.settings.integrator {
            Integrator::Rk4 { dt_s } => dt_s * self.rk4_stride(dt_s) as f64,
            Integrator::DormandPrince { .. } => self.settings.output_interval_s,
        }
    }

    /// The run from t = 0, counting its steps and evaluations into `counts`.
    pub(super) fn run_into(
        &self,
        rec: &mut Recorder<'_>,
        counts: &mut StepCounts,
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
        counts.evaluations += 1;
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
                first_step_s,
                min_step_s,
            } => {
                let p = DopriParams {
                    rtol,
                    atol,
                    max_step: max_step_s,
                    first_step: first_step_s,
                    min_step: min_step_s,
                    out_dt: self.settings.output_interval_s,
                };
                self.run_dopri(p, y0, first, rec, counts, progress, interrupted)
            }
        }
    }

    pub(super) fn sample_period(&self) -> Option<f64> {
        match self.settings.control {
            ControlTiming::Continuous => None,
            ControlTiming::Sampled { rate_hz } => Some(1.0 / rate_hz),
        }
    }
}
