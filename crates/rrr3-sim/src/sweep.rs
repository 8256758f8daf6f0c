//! Parameter sweeps: the same scenario run over a range of one parameter, in parallel.
//!
//! The paper tuned `k` "through numerical experiments" and warns that it must be tuned;
//! The paper's law leaves its null-space motion undamped (`docs/model.md` §6.2), which makes
//! success sensitive to `k`. A sweep
//! shows exactly where the scheme works, and how model mismatch or a sampled controller
//! changes that.

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

use serde::Serialize;

use crate::{KeepRecords, RunOptions, Scenario, SimError, StopReason, Summary};

/// The parameter a sweep varies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SweepParam {
    /// Avoidance gain `controller.k_nm`, N·m.
    KNm,
    /// Tracking gain `controller.kp` (kv follows as 2√kp unless set), 1/s².
    Kp,
    /// Null-space damping `controller.null_damping_per_s`, 1/s.
    NullDamping,
    /// `run.control_rate_hz` (0: continuous), Hz.
    ControlRateHz,
    /// `plant.platform_mass_scale` (payload mismatch).
    PlatformMassScale,
    /// `plant.link_mass_scale`.
    LinkMassScale,
}

impl SweepParam {
    /// The scenario key it sets.
    pub fn key(self) -> &'static str {
        match self {
            SweepParam::KNm => "controller.k_nm",
            SweepParam::Kp => "controller.kp",
            SweepParam::NullDamping => "controller.null_damping_per_s",
            SweepParam::ControlRateHz => "run.control_rate_hz",
            SweepParam::PlatformMassScale => "plant.platform_mass_scale",
            SweepParam::LinkMassScale => "plant.link_mass_scale",
        }
    }

    /// Parses a key (the dotted scenario key or its last part).
    pub fn parse(text: &str) -> Option<Self> {
        let all = [
            SweepParam::KNm,
            SweepParam::Kp,
            SweepParam::NullDamping,
            SweepParam::ControlRateHz,
            SweepParam::PlatformMassScale,
            SweepParam::LinkMassScale,
        ];
        all.into_iter().find(|p| {
            let k = p.key();
            text == k
                || Some(text) == k.rsplit('.').next()
                || (text == "k" && *p == SweepParam::KNm)
        })
    }

    fn apply(self, sc: &mut Scenario, v: f64) {
        match self {
            SweepParam::KNm => sc.controller.k_nm = v,
            SweepParam::Kp => sc.controller.kp = v,
            SweepParam::NullDamping => sc.controller.null_damping_per_s = Some(v),
            SweepParam::ControlRateHz => sc.run.control_rate_hz = v,
            SweepParam::PlatformMassScale => sc.plant.platform_mass_scale = v,
            SweepParam::LinkMassScale => sc.plant.link_mass_scale = v,
        }
    }
}

/// One point of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepPoint {
    /// The parameter's value.
    pub value: f64,
    /// The run's summary (`status`, `stop_reason`, `s_min_abs`, …).
    pub summary: Summary,
    /// Largest |τ| over the joints, N·m.
    pub tau_max_abs_nm: f64,
}

/// Runs `base` once per value of `param`, on all cores. Runs that cannot start (e.g. an
/// out-of-range value) are errors; runs that stop early are results.
///
/// # Errors
/// The first set-up error ([`SimError`]) met.
pub fn sweep(
    base: &Scenario,
    base_dir: &Path,
    param: SweepParam,
    values: &[f64],
) -> Result<Vec<SweepPoint>, SimError> {
    sweep_with(base, base_dir, param, values, None)
}

/// As [`sweep`], stoppable: once `interrupt` reads `true` the running runs stop and no new
/// one starts. The result holds the runs that ended on their own (completed or failed), in
/// the order of `values`; the interrupted and the unstarted ones are left out. No run keeps
/// its records (only its summary), so memory does not grow with the runs' length.
///
/// # Errors
/// The first set-up error ([`SimError`]) met.
pub fn sweep_with(
    base: &Scenario,
    base_dir: &Path,
    param: SweepParam,
    values: &[f64],
    interrupt: Option<&AtomicBool>,
) -> Result<Vec<SweepPoint>, SimError> {
    let sims = values
        .iter()
        .map(|&v| {
            let mut sc = base.clone();
            param.apply(&mut sc, v);
            sc.build(base_dir).map(|sim| (v, sim))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .max(1);
    let mut out: Vec<Option<SweepPoint>> = vec![None; sims.len()];
    let chunk = sims.len().div_ceil(threads).max(1);
    std::thread::scope(|scope| {
        for (sims, slots) in sims.chunks(chunk).zip(out.chunks_mut(chunk)) {
            scope.spawn(move || {
                for ((v, sim), slot) in sims.iter().zip(slots.iter_mut()) {
                    if interrupt.is_some_and(|f| f.load(Ordering::Relaxed)) {
                        break;
                    }
                    let opts = RunOptions {
                        keep: KeepRecords::None,
                        interrupt,
                        ..RunOptions::keep_all()
                    };
                    // No sink: nothing can fail.
                    let Ok(run) = sim.run_with(opts) else {
                        continue;
                    };
                    if matches!(run.stop, StopReason::Interrupted { .. }) {
                        break;
                    }
                    let summary = Summary::of(&run);
                    let tau_max_abs_nm = (0..3)
                        .map(|j| summary.tau_min_nm[j].abs().max(summary.tau_max_nm[j].abs()))
                        .fold(0.0, f64::max);
                    *slot = Some(SweepPoint {
                        value: *v,
                        summary,
                        tau_max_abs_nm,
                    });
                }
            });
        }
    });
    Ok(out.into_iter().flatten().collect())
}
