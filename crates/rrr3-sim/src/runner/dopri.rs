//! The adaptive Dormand–Prince 5(4) integrator with its step-size control, dense output on
//! the output grid, and zero-order-hold control samples.

use super::*;

/// The Dormand–Prince 5(4) tableau: nodes, stages (the last row is the fifth-order
/// solution, first same as last) and the error weights (fifth minus fourth order).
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

impl Simulation {
    #[allow(
        clippy::too_many_arguments,
        reason = "internal: the integrator's own settings"
    )]
    pub(super) fn run_dopri(
        &self,
        rtol: f64,
        atol: f64,
        max_step: f64,
        out_dt: f64,
        mut y: State,
        mut cur: Stage,
        rec: &mut Recorder<'_>,
        counts: &mut StepCounts,
        progress: &mut dyn FnMut(f64),
        interrupted: &dyn Fn() -> bool,
    ) -> Result<StopReason, SimError> {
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
            let trial = self.dopri_trial(
                (t, hs),
                &y,
                cur,
                next,
                hold,
                (new_side, new_ref.as_ref()),
                (rtol, atol),
            );
            counts.evaluations += 6;
            let (y_new, err) = match trial {
                Ok(r) => r,
                Err(stop) => {
                    // A failed stage: retry smaller; give up below h_min.
                    h = hs * 0.25;
                    counts.rejected += 1;
                    if h < h_min {
                        return Ok(stop);
                    }
                    continue;
                }
            };
            let factor = if err == 0.0 {
                5.0
            } else {
                (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
            };
            if err <= 1.0 {
                t += hs;
                y = y_new;
                std::mem::swap(&mut cur, &mut next);
                counts.accepted += 1;
                if let Some(p) = period
                    && t >= next_sample - 1e-12
                {
                    // The control sample at the new point: the controller runs there, and its
                    // output drives the next step.
                    match self.stage(t, &y, cur.hint(), at_sample_drive) {
                        Ok(s) => *cur = s,
                        Err(stop) => return Ok(stop),
                    }
                    counts.evaluations += 1;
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
                    counts.evaluations += 1;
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
                counts.rejected += 1;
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

    /// One trial step of Dormand–Prince from `(t, y)` (its stage `cur`) of size `hs`: the six
    /// new stages (the last, the new point, is built in `next`), the fifth-order solution and
    /// the error norm (RMS over the state of the estimate scaled by `atol + rtol·|y|`). `new`
    /// is the new point's side of a breakpoint and, when known, its reference. A stage that
    /// fails gives its stop reason.
    fn dopri_trial(
        &self,
        (t, hs): (f64, f64),
        y: &State,
        cur: &Stage,
        next: &mut Stage,
        hold: Option<&Held>,
        (new_side, new_ref): (Side, Option<&RefPoint>),
        (rtol, atol): (f64, f64),
    ) -> Result<(State, f64), StopReason> {
        let q0 = cur.hint();
        let mut k: [State; 7] = [cur.parts.deriv; 7];
        for i in 1..7 {
            let mut yi = *y;
            for j in 0..i {
                yi += k[j] * (hs * A[i][j]);
            }
            let ti = t + C[i] * hs;
            let target = match (new_ref, i) {
                (Some(r), 5 | 6) => Target::Known(r),
                (_, 6) => Target::At(new_side),
                _ => Target::At(Side::Right),
            };
            // Inner stages rotate the step start's trig and keep their derivative only.
            // The last stage is the new point: its trig is fresh, it is built in `next`.
            if i < 6 {
                k[i] = self.derivative(ti, &yi, q0, hold, target, &mut next.eval)?;
            } else {
                self.stage_into(ti, &yi, q0, Drive::of(hold), false, target, next)?;
                k[i] = next.parts.deriv;
            }
        }
        let mut y_new = *y;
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
        Ok((y_new, (err / 7.0).sqrt()))
    }
}
