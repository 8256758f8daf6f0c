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

/// Time tolerance of the step control, seconds: a step that ends within it of an output
/// point, a control sample, a breakpoint or the end lands there.
const LAND_TOL_S: f64 = 1e-12;

/// Dormand–Prince's settings for one run ([`Integrator::DormandPrince`] and the output grid).
#[derive(Clone, Copy)]
pub(super) struct DopriParams {
    pub(super) rtol: f64,
    pub(super) atol: f64,
    pub(super) max_step: f64,
    pub(super) first_step: f64,
    pub(super) min_step: f64,
    pub(super) out_dt: f64,
}

/// The step-size controller: the factor from the error norm of an accepted or rejected step
/// to the next step (order 5, safety 0.9, between 0.2 and 5).
fn step_factor(err: f64) -> f64 {
    if err == 0.0 {
        5.0
    } else {
        (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
    }
}

/// The step-size controller: the step to try after a step of size `hs` (the controller's
/// own step `h`, or less where it was clipped) with error norm `err`. An accepted clipped
/// step does not shrink the controller's idea of a good step; a rejected clipped step was
/// stretched to its limit, so it retries at most half of itself (the stretch cannot give
/// back the same rejected step for ever).
fn next_step(h: f64, hs: f64, err: f64, clipped: bool) -> f64 {
    let factor = step_factor(err);
    match (err <= 1.0, clipped) {
        (true, true) => h.max(hs * factor),
        (false, true) => (hs * factor).min(0.5 * hs),
        (_, false) => hs * factor,
    }
}

/// The step from `t` of size `h`, clipped to land on `limit` when it would end within
/// [`LAND_TOL_S`] of it or beyond; and whether it was clipped.
fn clip_step(t: f64, h: f64, limit: f64) -> (f64, bool) {
    if t + h >= limit - LAND_TOL_S {
        (limit - t, true)
    } else {
        (h, false)
    }
}

impl Simulation {
    pub(super) fn run_dopri(
        &self,
        p: DopriParams,
        mut y: State,
        mut cur: Stage,
        rec: &mut Recorder<'_>,
        counts: &mut StepCounts,
        progress: &mut dyn FnMut(f64),
        interrupted: &dyn Fn() -> bool,
    ) -> Result<StopReason, SimError> {
        let t_end = self.settings.duration_s;
        let mut zoh = Sampler::new(self, &cur);
        let mut next_out = p.out_dt;
        // Two stages, alternated: each step builds its new point in the other one.
        let mut spare = cur.clone();
        let (mut cur, mut next) = (&mut cur, &mut spare);
        let mut t = 0.0;
        let mut h = p.first_step.min(p.max_step);
        let mut last_progress = 0.0;
        while t < t_end - LAND_TOL_S {
            if t - last_progress > 0.2 {
                progress(t);
                last_progress = t;
            }
            if interrupted() {
                return Ok(StopReason::Interrupted { t_s: t });
            }
            // Land exactly on the output grid, the control samples, the breakpoints and the end.
            let next_break = self.next_breakpoint(t);
            let limit = next_out.min(zoh.next()).min(t_end).min(next_break);
            let (hs, clipped) = clip_step(t, h.min(p.max_step), limit);
            let trial = self.dopri_trial((t, hs), next_break, &y, cur, next, zoh.held(), p);
            counts.evaluations += 6;
            let (y_new, err) = match trial {
                Ok(r) => r,
                Err(stop) => {
                    // A failed stage: retry smaller; give up below the smallest step.
                    h = hs * 0.25;
                    counts.rejected += 1;
                    if h < p.min_step {
                        return Ok(stop);
                    }
                    continue;
                }
            };
            h = next_step(h, hs, err, clipped);
            if err <= 1.0 {
                t += hs;
                y = y_new;
                std::mem::swap(&mut cur, &mut next);
                counts.accepted += 1;
                if let Err(stop) = self.dopri_landed(t, &y, cur, &mut zoh, next_break, counts) {
                    return Ok(stop);
                }
                let on_grid = t >= next_out - LAND_TOL_S || t >= t_end - LAND_TOL_S;
                rec.step(self.record(t, &y, cur), on_grid)?;
                while on_grid && next_out <= t + LAND_TOL_S {
                    next_out += p.out_dt;
                }
            } else {
                counts.rejected += 1;
                if h < p.min_step {
                    return Ok(StopReason::StepSizeTooSmall { t_s: t, h_s: h });
                }
            }
        }
        Ok(StopReason::Completed)
    }

    /// The first breakpoint of the reference after `t` (infinite if none).
    fn next_breakpoint(&self, t: f64) -> f64 {
        self.reference
            .breakpoints()
            .iter()
            .copied()
            .find(|&b| b > t + LAND_TOL_S)
            .unwrap_or(f64::INFINITY)
    }

    /// After an accepted step to `t` (its new point `cur`): the control sample, if one falls
    /// due there (the controller runs, and its output drives the next step), and a fresh
    /// stage after a breakpoint (no first-same-as-last across it: the next step starts from
    /// the reference's value after it).
    fn dopri_landed(
        &self,
        t: f64,
        y: &State,
        cur: &mut Stage,
        zoh: &mut Sampler,
        next_break: f64,
        counts: &mut StepCounts,
    ) -> Result<(), StopReason> {
        if zoh.due(t, LAND_TOL_S) {
            *cur = self.stage(t, y, cur.hint(), zoh.at_sample())?;
            counts.evaluations += 1;
            zoh.take(cur, t, LAND_TOL_S);
        }
        if t >= next_break - LAND_TOL_S {
            *cur = self.stage(t, y, cur.hint(), Drive::of(zoh.held()))?;
            counts.evaluations += 1;
        }
        Ok(())
    }

    /// One trial step of Dormand–Prince from `(t, y)` (its stage `cur`) of size `hs`: the six
    /// new stages (the last, the new point, is built in `next`), the fifth-order solution and
    /// the error norm (RMS over the state of the estimate scaled by `atol + rtol·|y|`).
    /// `next_break` is the reference's next breakpoint, which the new point may sit on. A
    /// stage that fails gives its stop reason.
    #[allow(
        clippy::too_many_arguments,
        reason = "internal: one trial step's inputs"
    )]
    fn dopri_trial(
        &self,
        (t, hs): (f64, f64),
        next_break: f64,
        y: &State,
        cur: &Stage,
        next: &mut Stage,
        hold: Option<&Held>,
        p: DopriParams,
    ) -> Result<(State, f64), StopReason> {
        // The new point's stage sees the step from its left: the held output (a control
        // sample due there is taken after the step is accepted, so that the error estimate
        // never sees the jump of the torque), and the reference from before a breakpoint.
        let new_side = if (t + hs) >= next_break - LAND_TOL_S {
            Side::Left
        } else {
            Side::Right
        };
        // Stages 5 and 6 are both at t + hs (c = 1): seen from the same side under
        // continuous control, they share the reference.
        let new_ref = (new_side == Side::Right && hold.is_none())
            .then(|| self.reference.at_side(t + C[6] * hs, Side::Right));
        let new_ref = new_ref.as_ref();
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
            let sc = p.atol + p.rtol * y[c].abs().max(y_new[c].abs());
            err += (hs * e / sc).powi(2);
        }
        Ok((y_new, (err / 7.0).sqrt()))
    }
}
