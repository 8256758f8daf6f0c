//! What the figures show of a run: its records and how it ended, from memory or from the
//! files `rrr3 run` writes.

use std::path::Path;

use rrr3_sim::{Record, RunResult, StopReason};

use crate::PlotError;

/// How a run ended, as the figures say it.
#[derive(Debug, Clone, PartialEq)]
pub enum RunStatus {
    /// It reached its duration.
    Completed,
    /// It stopped early.
    Failed {
        /// The stop reason's tag (`singularity`, `branch_jump`, ...).
        reason: String,
        /// Its one-line description.
        detail: String,
    },
}

impl RunStatus {
    /// From the sim layer's stop reason.
    pub fn of(stop: &StopReason) -> Self {
        match stop {
            StopReason::Completed => RunStatus::Completed,
            other => RunStatus::Failed {
                reason: other.tag().to_string(),
                detail: other.describe(),
            },
        }
    }

    /// Whether the run failed.
    pub fn failed(&self) -> bool {
        matches!(self, RunStatus::Failed { .. })
    }

    /// What a title appends: empty, or ` — FAILED: <reason>`.
    pub fn title_suffix(&self) -> String {
        match self {
            RunStatus::Completed => String::new(),
            RunStatus::Failed { reason, .. } => format!(" — FAILED: {reason}"),
        }
    }
}

/// A run as the figures see it.
#[derive(Debug, Clone)]
pub struct RunData {
    /// Records in time order (possibly none).
    pub records: Vec<Record>,
    /// How it ended.
    pub status: RunStatus,
}

/// [`RunData::read_dir`] keeps at most about twice this many records (evenly strided), so that
/// the figures and the animation of a run of any length read it in bounded memory.
pub const READ_DIR_MAX_RECORDS: usize = 10_000;

impl RunData {
    /// From a finished run.
    pub fn from_run(run: &RunResult) -> Self {
        Self {
            records: run.records.clone(),
            status: RunStatus::of(&run.stop),
        }
    }

    /// Parses `timeseries.csv` text (`rrr3_sim::parse_timeseries`: header by name, every
    /// column required); `file` names the source in errors.
    ///
    /// # Errors
    /// [`PlotError::Read`] (a missing column, a bad line).
    pub fn records_from_csv(text: &str, file: &str) -> Result<Vec<Record>, PlotError> {
        Ok(rrr3_sim::parse_timeseries(text, file)?)
    }

    /// Reads a run directory written by `rrr3 run` (`rrr3_sim::read_timeseries` and
    /// `rrr3_sim::read_run_end`): `timeseries.csv`, decimated to at most about `2 ·`
    /// [`READ_DIR_MAX_RECORDS`] records, and the status from `summary.json` when it is there
    /// (otherwise the run is taken as completed: a run cut off before its summary).
    ///
    /// # Errors
    /// [`PlotError::Io`], [`PlotError::Read`].
    pub fn read_dir(dir: &Path) -> Result<Self, PlotError> {
        let csv = dir.join(rrr3_sim::TIMESERIES_CSV);
        let f = std::fs::File::open(&csv).map_err(PlotError::io(&csv))?;
        let records =
            rrr3_sim::read_timeseries(std::io::BufReader::new(f), &csv, READ_DIR_MAX_RECORDS)?;
        let status = match rrr3_sim::read_run_end(dir)? {
            Some(e) if e.status != "completed" => RunStatus::Failed {
                reason: e.stop_reason,
                detail: e.stop_detail,
            },
            _ => RunStatus::Completed,
        };
        Ok(Self { records, status })
    }

    /// Indices of at most `max_points` records, evenly strided, always with the last.
    pub fn decimated(&self, max_points: usize) -> Vec<usize> {
        decimate(self.records.len(), max_points)
    }
}

/// Indices `0, k, 2k, ...` of `n` items with at most about `max_points` of them, plus the last.
pub(crate) fn decimate(n: usize, max_points: usize) -> Vec<usize> {
    if n == 0 {
        return Vec::new();
    }
    let stride = n.div_ceil(max_points.max(2)).max(1);
    let mut v: Vec<usize> = (0..n).step_by(stride).collect();
    if v.last() != Some(&(n - 1)) {
        v.push(n - 1);
    }
    v
}
