//! Parameter sweeps: the same scenario run over a range of one parameter, in parallel.
//!
//! The paper tuned `k` "through numerical experiments" and warns that it must be tuned;
//! The paper's law leaves its null-space motion undamped (`docs/model.md` §6.2), which makes
//! success sensitive to `k`. A sweep
//! shows exactly where the scheme works, and how model mismatch or a sampled controller
//! changes that.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use serde::Serialize;

use crate::{Grid, GridAxis, Scenario, Shard, SimError, Summary, run_grid_with_progress};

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

/// Runs `base` once per value of `param`, on all cores: the one-key case of [`crate::run_grid`]
/// (each value set through the scenario parser, threads taking the next run as they finish
/// one). Runs that cannot start (e.g. an out-of-range value) are errors; runs that stop early
/// are results.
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
/// its records (only its summary), so memory does not grow with the runs' length. It is the
/// one-key case of [`crate::run_grid`].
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
    if values.is_empty() {
        return Ok(Vec::new());
    }
    let grid = Grid::new(vec![GridAxis::floats(param.key(), values)])?;
    Ok(
        run_grid_with_progress(base, base_dir, &grid, Shard::ALL, 0, &|_, _| {}, interrupt)?
            .into_iter()
            .map(|row| SweepPoint {
                value: values[row.index],
                summary: row.summary,
                tau_max_abs_nm: row.tau_max_abs_nm,
            })
            .collect(),
    )
}
