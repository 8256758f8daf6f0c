//! The fixed-step RK4 integrator: one step ([`Simulation::step`]'s), and the run on its
//! output grid.

use super::*;

impl Simulation {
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
    pub(super) fn rk4_advance(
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
        let split = self.breakpoint_inside(t, t1);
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
                    t1 - t,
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
            Some(tb) => {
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

    /// A jump of the reference acceleration strictly inside the step from `t` to `t1` (more
    /// than a billionth of the step from either end): the step is split there, so that RK4
    /// never integrates across a discontinuity of its right-hand side.
    #[inline]
    fn breakpoint_inside(&self, t: f64, t1: f64) -> Option<f64> {
        let dt = t1 - t;
        self.reference
            .breakpoints()
            .iter()
            .copied()
            .find(|&b| b > t + 1e-9 * dt && b < t1 - 1e-9 * dt)
    }

    /// One classical RK4 step of size `h` from `(t, y)` with `k1` known, ending at `t_end`
    /// (the caller's end time, `t + h` up to rounding, so that the last stage and the step's
    /// end see the same instant); `end_target` is the reference the last stage sees (from the
    /// left when the step ends on a breakpoint, or already known).
    #[inline]
    #[allow(clippy::too_many_arguments, reason = "internal: one RK4 step's inputs")]
    pub(super) fn rk4_step(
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

    /// RK4 writes every `rk4_stride`-th step.
    pub(super) fn rk4_stride(&self, dt_s: f64) -> usize {
        ((self.settings.output_interval_s / dt_s).round() as usize).max(1)
    }

    pub(super) fn run_rk4(
        &self,
        dt: f64,
        mut y: State,
        mut cur: Stage,
        rec: &mut Recorder<'_>,
        counts: &mut StepCounts,
        progress: &mut dyn FnMut(f64),
        interrupted: &dyn Fn() -> bool,
    ) -> Result<StopReason, SimError> {
        let n_steps = (self.settings.duration_s / dt).round() as usize;
        let stride = self.rk4_stride(dt);
        // A sample is due at a step's end to within a billionth of a step.
        let tol = 1e-9 * dt;
        let mut zoh = Sampler::new(self, &cur);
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
            // The ZOH sample at the end of this step, if one falls due there.
            let sample_now = zoh.due(t1, tol);
            let drive = if sample_now {
                zoh.at_sample()
            } else {
                Drive::of(zoh.held())
            };
            let fresh_trig = (k + 1) % FRESH_TRIG_EVERY == 0;
            let advanced = self.rk4_advance(t, t1, &y, cur, zoh.held(), drive, fresh_trig, next);
            let (y1, evals) = match advanced {
                Ok(v) => v,
                Err(stop) => {
                    // A failed step counts its four stages.
                    counts.evaluations += 4;
                    return Ok(stop);
                }
            };
            counts.evaluations += evals;
            y = y1;
            if sample_now {
                zoh.take(next, t1, tol);
            }
            std::mem::swap(&mut cur, &mut next);
            counts.accepted += 1;
            let on_grid = (k + 1) % stride == 0 || k + 1 == n_steps;
            rec.step(self.record(t1, &y, cur), on_grid)?;
        }
        Ok(StopReason::Completed)
    }
}
