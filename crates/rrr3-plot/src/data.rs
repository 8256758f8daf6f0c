//! What the figures show of a run: its records and how it ended, from memory or from the
//! files `rrr3 run` writes.

use std::path::Path;

use rrr3_geometry::Configuration;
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

/// The CSV columns the figures read (a subset of `rrr3_sim::CSV_COLUMNS`).
const NEEDED: [&str; 20] = [
    "t_s",
    "theta1_rad",
    "theta2_rad",
    "theta3_rad",
    "phi1_rad",
    "phi2_rad",
    "phi3_rad",
    "alpha_rad",
    "x_m",
    "y_m",
    "xd_m",
    "yd_m",
    "ex_m",
    "ey_m",
    "s",
    "tau1_nm",
    "tau2_nm",
    "tau3_nm",
    "taus1_nm",
    "taus2_nm",
];

impl RunData {
    /// From a finished run.
    pub fn from_run(run: &RunResult) -> Self {
        Self {
            records: run.records.clone(),
            status: RunStatus::of(&run.stop),
        }
    }

    /// Parses `timeseries.csv` text (header by name, so column order does not matter).
    /// Columns the figures do not use may be absent; `file` names the source in errors.
    ///
    /// # Errors
    /// [`PlotError::MissingColumn`], [`PlotError::BadCsv`].
    pub fn records_from_csv(text: &str, file: &str) -> Result<Vec<Record>, PlotError> {
        Self::records_from_lines(text.lines().map(Ok), file, usize::MAX)
    }

    /// As [`RunData::records_from_csv`], reading line by line and keeping at most about
    /// `2 · max_records + 1` evenly strided records (always the first and the last): a CSV of
    /// any length is read in bounded memory.
    ///
    /// # Errors
    /// [`PlotError::Io`], [`PlotError::MissingColumn`], [`PlotError::BadCsv`].
    pub fn records_from_reader(
        reader: impl std::io::BufRead,
        file: &Path,
        max_records: usize,
    ) -> Result<Vec<Record>, PlotError> {
        let name = file.display().to_string();
        let lines = reader.lines().map(|l| l.map_err(PlotError::io(file)));
        Self::records_from_lines(lines, &name, max_records)
    }

    fn records_from_lines<S: AsRef<str>>(
        lines: impl Iterator<Item = Result<S, PlotError>>,
        file: &str,
        max_records: usize,
    ) -> Result<Vec<Record>, PlotError> {
        let mut lines = lines.enumerate();
        let header = match lines.next() {
            Some((_, h)) => h?,
            None => {
                return Err(PlotError::BadCsv {
                    file: file.to_string(),
                    line: 1,
                    reason: "empty file (no header)",
                });
            }
        };
        let header = header.as_ref();
        let names: Vec<&str> = header.split(',').map(str::trim).collect();
        let col = |name: &'static str| names.iter().position(|n| *n == name);
        let mut idx = [0usize; 20];
        for (k, name) in NEEDED.iter().enumerate() {
            idx[k] = col(name).ok_or_else(|| PlotError::MissingColumn {
                file: file.to_string(),
                column: name,
            })?;
        }
        let taus3 = col("taus3_nm");
        let det = col("det_j_eta_phi");
        let resid = col("loop_residual");
        let ke = col("kinetic_energy_j");
        let dth = [
            col("dtheta1_rad_s"),
            col("dtheta2_rad_s"),
            col("dtheta3_rad_s"),
        ];
        let mut out = Vec::new();
        let mut row = Vec::with_capacity(names.len());
        // Decimation: keep every `stride`-th data row; when 2·max are kept, drop every other
        // one and double the stride.
        let max_records = max_records.max(1);
        let (mut stride, mut n, mut last) = (1usize, 0usize, None);
        for (i, line) in lines {
            let line = line?;
            let line = line.as_ref();
            if line.trim().is_empty() {
                continue;
            }
            row.clear();
            for f in line.split(',') {
                match f.trim().parse::<f64>() {
                    Ok(v) if v.is_finite() => row.push(v),
                    _ => {
                        return Err(PlotError::BadCsv {
                            file: file.to_string(),
                            line: i + 1,
                            reason: "a field is not a finite number",
                        });
                    }
                }
            }
            if row.len() != names.len() {
                return Err(PlotError::BadCsv {
                    file: file.to_string(),
                    line: i + 1,
                    reason: "wrong number of fields",
                });
            }
            let v = |k: usize| row[idx[k]];
            let opt = |c: Option<usize>| c.map_or(0.0, |c| row[c]);
            let rec = Record {
                t_s: v(0),
                config: Configuration {
                    theta: [v(1), v(2), v(3)].into(),
                    phi: [v(4), v(5), v(6)].into(),
                    alpha: v(7),
                },
                theta_dot: [opt(dth[0]), opt(dth[1]), opt(dth[2])].into(),
                position_m: [v(8), v(9)],
                reference_m: [v(10), v(11)],
                error_m: [v(12), v(13)],
                s: v(14),
                det_j_eta_phi: opt(det),
                tau: [v(15), v(16), v(17)].into(),
                tau_s: [v(18), v(19), opt(taus3)].into(),
                // Not in the CSV: the command is taken as the applied torque, the estimate
                // as the true error (what they are in the ideal loop).
                tau_cmd: [v(15), v(16), v(17)].into(),
                saturated: [false; 3],
                error_est_m: [v(12), v(13)],
                loop_residual_m: opt(resid),
                kinetic_energy_j: opt(ke),
                work_j: 0.0,
            };
            if n % stride == 0 {
                out.push(rec);
                last = None;
                if max_records < usize::MAX / 2 && out.len() >= 2 * max_records {
                    let mut k = 0;
                    out.retain(|_| {
                        k += 1;
                        (k - 1) % 2 == 0
                    });
                    stride *= 2;
                    // The row just kept sat at an odd place and went: it is the last so far.
                    last = Some(rec);
                }
            } else {
                last = Some(rec);
            }
            n += 1;
        }
        out.extend(last);
        Ok(out)
    }

    /// Reads a run directory written by `rrr3 run`: `timeseries.csv`, decimated to at most
    /// about `2 ·` [`READ_DIR_MAX_RECORDS`] records, and the status from `summary.json` when
    /// it is there (otherwise the run is taken as completed).
    ///
    /// # Errors
    /// [`PlotError::Io`], [`PlotError::BadCsv`], [`PlotError::MissingColumn`].
    pub fn read_dir(dir: &Path) -> Result<Self, PlotError> {
        let csv = dir.join("timeseries.csv");
        let f = std::fs::File::open(&csv).map_err(PlotError::io(&csv))?;
        let records =
            Self::records_from_reader(std::io::BufReader::new(f), &csv, READ_DIR_MAX_RECORDS)?;
        let status = std::fs::read_to_string(dir.join("summary.json"))
            .ok()
            .and_then(|s| serde_json::from_str::<serde_json::Value>(&s).ok())
            .and_then(|v| {
                let st = v.get("status")?.as_str()?;
                if st == "completed" {
                    Some(RunStatus::Completed)
                } else {
                    Some(RunStatus::Failed {
                        reason: v.get("stop_reason")?.as_str()?.to_string(),
                        detail: v.get("stop_detail")?.as_str()?.to_string(),
                    })
                }
            })
            .unwrap_or(RunStatus::Completed);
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
