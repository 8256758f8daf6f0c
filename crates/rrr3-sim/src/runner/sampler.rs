//! The zero-order hold of sampled control, shared by both integrators: when the next control
//! sample falls due, what drives the plant there, and what is held until the one after.

use super::*;

/// The sampling state of a run: the held output, the actuators' delay line and the time of
/// the next sample. Under continuous control it holds nothing and no sample is ever due.
pub(super) struct Sampler {
    /// The control period, seconds (`None`: continuous control).
    period: Option<f64>,
    /// The output applied between samples (`None`: continuous control).
    held: Option<Held>,
    /// The actuators' delay line, if they delay.
    line: Option<DelayLine>,
    /// The time of the next sample, seconds (infinite under continuous control).
    next: f64,
}

impl Sampler {
    /// The sampler of a run whose first stage (t = 0, itself a sample) is `first`.
    pub(super) fn new(sim: &Simulation, first: &Stage) -> Self {
        let period = sim.sample_period();
        Self {
            period,
            held: period.map(|_| first.held()),
            line: sim.delay_line(first),
            next: period.unwrap_or(f64::INFINITY),
        }
    }

    /// The output held now (`None`: continuous control, the controller runs at every stage).
    pub(super) fn held(&self) -> Option<&Held> {
        self.held.as_ref()
    }

    /// The time of the next sample, seconds (infinite under continuous control).
    pub(super) fn next(&self) -> f64 {
        self.next
    }

    /// Whether a sample falls due at `t`, to within `tol` seconds.
    pub(super) fn due(&self, t: f64, tol: f64) -> bool {
        self.period.is_some() && t >= self.next - tol
    }

    /// What drives the plant at a sample: the delay line's oldest output while the
    /// controller runs for the line, or the controller's own output without a delay.
    pub(super) fn at_sample(&self) -> Drive<'_> {
        match &self.line {
            Some(l) => Drive::Delayed(l.front()),
            None => Drive::Control,
        }
    }

    /// Takes the sample evaluated at `t` (the stage `at`): the delay line takes the
    /// controller's fresh output, the hold takes the stage's, and the next sample moves past
    /// `t` (to within `tol`). Does nothing under continuous control.
    pub(super) fn take(&mut self, at: &Stage, t: f64, tol: f64) {
        let Some(p) = self.period else { return };
        if let Some(l) = &mut self.line
            && at.parts.fresh
        {
            l.advance(at.parts.cmd);
        }
        self.held = Some(at.held());
        while self.next <= t + tol {
            self.next += p;
        }
    }
}
