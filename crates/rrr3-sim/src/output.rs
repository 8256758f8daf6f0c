//! Run outputs: `timeseries.csv` and `summary.json` (a contract; see the README).

use std::io::Write;
use std::path::Path;

use serde::Serialize;

use crate::{Record, RecordSink, RunResult, SimError, StopReason};

/// The CSV header, in order.
pub const CSV_COLUMNS: [&str; 27] = [
    "t_s",
    "theta1_rad",
    "theta2_rad",
    "theta3_rad",
    "dtheta1_rad_s",
    "dtheta2_rad_s",
    "dtheta3_rad_s",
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
    "det_j_eta_phi",
    "tau1_nm",
    "tau2_nm",
    "tau3_nm",
    "taus1_nm",
    "taus2_nm",
    "taus3_nm",
    "loop_residual",
    "kinetic_energy_j",
];

/// The numbers of one record in [`CSV_COLUMNS`] order.
pub fn record_row(r: &Record) -> [f64; 27] {
    let q = &r.config;
    [
        r.t_s,
        q.theta[0],
        q.theta[1],
        q.theta[2],
        r.theta_dot[0],
        r.theta_dot[1],
        r.theta_dot[2],
        q.phi[0],
        q.phi[1],
        q.phi[2],
        q.alpha,
        r.position_m[0],
        r.position_m[1],
        r.reference_m[0],
        r.reference_m[1],
        r.error_m[0],
        r.error_m[1],
        r.s,
        r.det_j_eta_phi,
        r.tau[0],
        r.tau[1],
        r.tau[2],
        r.tau_s[0],
        r.tau_s[1],
        r.tau_s[2],
        r.loop_residual_m,
        r.kinetic_energy_j,
    ]
}

/// Writes `timeseries.csv` one record at a time (a [`RecordSink`]), so that a run of any
/// length streams to disk in bounded memory. Every value written is finite: records are only
/// made from finite states (and a non-finite value, which would be a bug, is written as 0
/// rather than as text a CSV reader cannot parse). Values are written in their shortest
/// round-trip form (ryu): every value reads back bit-exact.
pub struct CsvWriter<W: Write> {
    w: W,
    name: String,
    line: String,
    buf: ryu::Buffer,
}

impl CsvWriter<std::io::BufWriter<std::fs::File>> {
    /// Creates (truncates) the file and writes the header.
    ///
    /// # Errors
    /// [`SimError::Io`].
    pub fn create(path: &Path) -> Result<Self, SimError> {
        let name = path.display().to_string();
        let f = std::fs::File::create(path).map_err(|source| SimError::Io {
            path: name.clone(),
            source,
        })?;
        Self::new(std::io::BufWriter::new(f), name)
    }
}

impl<W: Write> CsvWriter<W> {
    /// Writes the header to `w`; `name` names the destination in errors.
    ///
    /// # Errors
    /// [`SimError::Io`].
    pub fn new(mut w: W, name: impl Into<String>) -> Result<Self, SimError> {
        let name = name.into();
        writeln!(w, "{}", CSV_COLUMNS.join(",")).map_err(|source| SimError::Io {
            path: name.clone(),
            source,
        })?;
        Ok(Self {
            w,
            name,
            line: String::with_capacity(27 * 24),
            buf: ryu::Buffer::new(),
        })
    }

    fn io(&self, source: std::io::Error) -> SimError {
        SimError::Io {
            path: self.name.clone(),
            source,
        }
    }

    /// Writes one row.
    ///
    /// # Errors
    /// [`SimError::Io`].
    pub fn write(&mut self, r: &Record) -> Result<(), SimError> {
        self.line.clear();
        for (i, v) in record_row(r).iter().enumerate() {
            if i > 0 {
                self.line.push(',');
            }
            self.line
                .push_str(self.buf.format_finite(if v.is_finite() { *v } else { 0.0 }));
        }
        self.line.push('\n');
        let res = self.w.write_all(self.line.as_bytes());
        res.map_err(|e| self.io(e))
    }

    /// Flushes and returns the writer.
    ///
    /// # Errors
    /// [`SimError::Io`].
    pub fn finish(mut self) -> Result<W, SimError> {
        match self.w.flush() {
            Ok(()) => Ok(self.w),
            Err(e) => Err(self.io(e)),
        }
    }
}

impl<W: Write> RecordSink for CsvWriter<W> {
    fn record(&mut self, record: &Record) -> Result<(), SimError> {
        self.write(record)
    }
}

/// Writes the records as CSV ([`CsvWriter`] over a whole slice).
///
/// # Errors
/// [`SimError::Io`].
pub fn write_csv(path: &Path, records: &[Record]) -> Result<(), SimError> {
    let mut w = CsvWriter::create(path)?;
    for r in records {
        w.write(r)?;
    }
    w.finish().map(drop)
}

/// Aggregates of a run, accumulated one instant at a time: the runner adds every step, not
/// only the written records, so the extrema do not depend on the output grid.
#[derive(Debug, Clone, PartialEq)]
pub struct RunStats {
    /// Instants added.
    pub samples: usize,
    /// Time of the last instant, seconds.
    pub t_end_s: f64,
    /// Smallest α, radians.
    pub alpha_min_rad: f64,
    /// Largest α, radians.
    pub alpha_max_rad: f64,
    /// Smallest |S|.
    pub s_min_abs: f64,
    /// When it occurred, seconds.
    pub t_s_min_abs_s: f64,
    /// Largest tracking error norm, metres.
    pub e_max_m: f64,
    /// Smallest torque per joint, N·m.
    pub tau_min_nm: [f64; 3],
    /// Largest torque per joint, N·m.
    pub tau_max_nm: [f64; 3],
    /// Largest |τs| per joint, N·m.
    pub tau_s_max_abs_nm: [f64; 3],
    /// Largest `|η|∞`, metres.
    pub loop_residual_max: f64,
    /// Kinetic energy at the first instant, joules.
    pub kinetic_energy_start_j: f64,
    /// Largest `|T − T(0) − W|`, joules.
    pub energy_residual_j: f64,
    /// `∫|e|² dt` over the instants added (trapezoidal), m²·s.
    pub e_sq_integral_m2_s: f64,
    /// Time of the first instant, seconds.
    pub t_start_s: f64,
    /// Largest norm of the controller's estimated error ([`Record::error_est_m`]), metres.
    pub e_est_max_m: f64,
    /// Time each joint's applied torque was clipped at its limit, seconds (an instant's
    /// flag holds until the next instant: exact under a zero-order hold).
    pub saturated_time_s: [f64; 3],
    /// The previous instant (time, |e|², clipped joints), for the time integrals.
    prev: Option<(f64, f64, [bool; 3])>,
}

impl Default for RunStats {
    fn default() -> Self {
        Self::new()
    }
}

impl RunStats {
    /// Nothing added yet (the extrema start at ±∞; [`Summary`] writes them as 0 while
    /// `samples` is 0).
    pub fn new() -> Self {
        Self {
            samples: 0,
            t_end_s: 0.0,
            alpha_min_rad: f64::INFINITY,
            alpha_max_rad: f64::NEG_INFINITY,
            s_min_abs: f64::INFINITY,
            t_s_min_abs_s: 0.0,
            e_max_m: 0.0,
            tau_min_nm: [f64::INFINITY; 3],
            tau_max_nm: [f64::NEG_INFINITY; 3],
            tau_s_max_abs_nm: [0.0; 3],
            loop_residual_max: 0.0,
            kinetic_energy_start_j: 0.0,
            energy_residual_j: 0.0,
            e_sq_integral_m2_s: 0.0,
            t_start_s: 0.0,
            e_est_max_m: 0.0,
            saturated_time_s: [0.0; 3],
            prev: None,
        }
    }

    /// The aggregates of a slice of records.
    pub fn of_records(records: &[Record]) -> Self {
        let mut s = Self::new();
        records.iter().for_each(|r| s.add(r));
        s
    }

    /// Adds one instant.
    #[inline]
    pub fn add(&mut self, r: &Record) {
        if self.samples == 0 {
            self.kinetic_energy_start_j = r.kinetic_energy_j;
            self.t_start_s = r.t_s;
        }
        let e_sq = r.error_m[0].powi(2) + r.error_m[1].powi(2);
        if let Some((t0, e0_sq, sat)) = self.prev {
            let dt = r.t_s - t0;
            self.e_sq_integral_m2_s += 0.5 * (e0_sq + e_sq) * dt;
            for j in 0..3 {
                if sat[j] {
                    self.saturated_time_s[j] += dt;
                }
            }
        }
        self.prev = Some((r.t_s, e_sq, r.saturated));
        self.e_est_max_m = self
            .e_est_max_m
            .max(r.error_est_m[0].hypot(r.error_est_m[1]));
        self.samples += 1;
        self.t_end_s = r.t_s;
        self.alpha_min_rad = self.alpha_min_rad.min(r.config.alpha);
        self.alpha_max_rad = self.alpha_max_rad.max(r.config.alpha);
        if r.s.abs() < self.s_min_abs {
            self.s_min_abs = r.s.abs();
            self.t_s_min_abs_s = r.t_s;
        }
        self.e_max_m = self.e_max_m.max(r.error_m[0].hypot(r.error_m[1]));
        for j in 0..3 {
            self.tau_min_nm[j] = self.tau_min_nm[j].min(r.tau[j]);
            self.tau_max_nm[j] = self.tau_max_nm[j].max(r.tau[j]);
            self.tau_s_max_abs_nm[j] = self.tau_s_max_abs_nm[j].max(r.tau_s[j].abs());
        }
        self.loop_residual_max = self.loop_residual_max.max(r.loop_residual_m);
        self.energy_residual_j = self
            .energy_residual_j
            .max((r.kinetic_energy_j - self.kinetic_energy_start_j - r.work_j).abs());
    }
}

/// A run's outcome in three words: the `status` of `summary.json` and of `sweep.csv`.
///
/// `#[non_exhaustive]`: match the ones you handle, or use [`Outcome::as_str`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Outcome {
    /// The run reached its duration.
    Completed,
    /// The run stopped early for a reason of the scenario (a singularity, …).
    Failed,
    /// The caller stopped the run ([`StopReason::Interrupted`]).
    Interrupted,
}

impl Outcome {
    /// The outcome of a stop.
    pub fn of(stop: &StopReason) -> Self {
        match stop {
            StopReason::Completed => Outcome::Completed,
            StopReason::Interrupted { .. } => Outcome::Interrupted,
            _ => Outcome::Failed,
        }
    }

    /// Every outcome, in the order of [`Outcome::as_str`]'s words (the Python stubs'
    /// `status` literals are checked against it).
    pub const ALL: [Outcome; 3] = [Outcome::Completed, Outcome::Failed, Outcome::Interrupted];

    /// `"completed"`, `"failed"` or `"interrupted"`, as written to the files.
    pub fn as_str(self) -> &'static str {
        match self {
            Outcome::Completed => "completed",
            Outcome::Failed => "failed",
            Outcome::Interrupted => "interrupted",
        }
    }
}

impl std::fmt::Display for Outcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl std::str::FromStr for Outcome {
    type Err = ();
    /// Reads the word written by [`Outcome::as_str`] (from a `summary.json` or `sweep.csv`).
    fn from_str(s: &str) -> Result<Self, ()> {
        match s {
            "completed" => Ok(Outcome::Completed),
            "failed" => Ok(Outcome::Failed),
            "interrupted" => Ok(Outcome::Interrupted),
            _ => Err(()),
        }
    }
}

/// Aggregates of a run (the body of `summary.json`, less the scenario).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct Summary {
    /// The outcome (`"completed"`, `"failed"` or `"interrupted"` in the files).
    pub status: Outcome,
    /// Tag of the stop reason.
    pub stop_reason: &'static str,
    /// One-line description of the stop reason.
    pub stop_detail: String,
    /// Time of the last step reached (and of the last record written), seconds.
    pub t_end_s: f64,
    /// Smallest α over every step, radians.
    pub alpha_min_rad: f64,
    /// Largest α over every step, radians.
    pub alpha_max_rad: f64,
    /// Smallest |S| over every step.
    pub s_min_abs: f64,
    /// When it occurred, seconds.
    pub t_s_min_abs_s: f64,
    /// Largest tracking error norm over every step, metres (the plant's true error).
    pub e_max_m: f64,
    /// Smallest torque per joint over every step, N·m.
    pub tau_min_nm: [f64; 3],
    /// Largest torque per joint over every step, N·m.
    pub tau_max_nm: [f64; 3],
    /// Largest |τs| per joint over every step, N·m.
    pub tau_s_max_abs_nm: [f64; 3],
    /// Largest `|η|∞` over every step, metres.
    pub loop_residual_max: f64,
    /// Largest `|ΔT − ∫τ·θ̇ dt|` over every step, joules.
    pub energy_residual_j: f64,
    /// Wall-clock time of the integration, seconds.
    pub wall_time_s: f64,
    /// Records written (on the output grid, plus the last step reached).
    pub records: usize,
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps (adaptive integrator).
    pub rejected_steps: usize,
    /// Derivative evaluations.
    pub evaluations: usize,
    /// Root mean square of the tracking error norm over the run (time-weighted), metres.
    pub e_rms_m: f64,
    /// Largest norm of the tracking error as the controller estimated it, metres (equal to
    /// `e_max_m` with exact sensors and the model's geometry).
    pub e_est_max_m: f64,
    /// Time each joint's torque was clipped at `actuators.torque_limit_nm`, seconds.
    pub saturated_time_s: [f64; 3],
}

impl Summary {
    /// The summary of a run, from its [`RunResult::stats`] (every step), whatever records it
    /// kept.
    pub fn of(run: &RunResult) -> Self {
        let st = &run.stats;
        let empty = st.samples == 0;
        // Keep the JSON free of infinities: an empty run has no extremes.
        let or0 = |v: f64| if empty { 0.0 } else { v };
        Summary {
            status: Outcome::of(&run.stop),
            stop_reason: run.stop.tag(),
            stop_detail: run.stop.describe(),
            t_end_s: st.t_end_s,
            alpha_min_rad: or0(st.alpha_min_rad),
            alpha_max_rad: or0(st.alpha_max_rad),
            s_min_abs: or0(st.s_min_abs),
            t_s_min_abs_s: st.t_s_min_abs_s,
            e_max_m: st.e_max_m,
            tau_min_nm: st.tau_min_nm.map(or0),
            tau_max_nm: st.tau_max_nm.map(or0),
            tau_s_max_abs_nm: st.tau_s_max_abs_nm,
            loop_residual_max: st.loop_residual_max,
            energy_residual_j: st.energy_residual_j,
            wall_time_s: run.wall_time_s,
            records: run.records_written,
            steps: run.steps,
            rejected_steps: run.rejected_steps,
            evaluations: run.evaluations,
            e_rms_m: if st.t_end_s > st.t_start_s {
                (st.e_sq_integral_m2_s / (st.t_end_s - st.t_start_s)).sqrt()
            } else {
                st.e_max_m
            },
            e_est_max_m: st.e_est_max_m,
            saturated_time_s: st.saturated_time_s,
        }
    }
}

/// The body of `summary.json`: the [`Summary`]'s fields and, under `"scenario"`, the
/// scenario that ran.
///
/// # Errors
/// [`SimError::Serialize`].
pub fn summary_json(
    summary: &Summary,
    scenario: &impl Serialize,
) -> Result<serde_json::Value, SimError> {
    let mut v = serde_json::to_value(summary).map_err(|e| SimError::Serialize {
        what: "summary.json",
        message: e.to_string(),
    })?;
    let sc = serde_json::to_value(scenario).map_err(|e| SimError::Serialize {
        what: "summary.json",
        message: e.to_string(),
    })?;
    if let serde_json::Value::Object(map) = &mut v {
        map.insert("scenario".into(), sc);
    }
    Ok(v)
}

/// Writes `summary.json`: the [`Summary`] and the scenario that ran ([`summary_json`]).
///
/// # Errors
/// [`SimError::Io`], [`SimError::Serialize`].
pub fn write_summary(
    path: &Path,
    summary: &Summary,
    scenario: &impl Serialize,
) -> Result<(), SimError> {
    let v = summary_json(summary, scenario)?;
    let text = serde_json::to_string_pretty(&v).map_err(|e| SimError::Serialize {
        what: "summary.json",
        message: e.to_string(),
    })?;
    std::fs::write(path, text + "\n").map_err(|source| SimError::Io {
        path: path.display().to_string(),
        source,
    })
}
