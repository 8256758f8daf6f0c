//! Run outputs: `timeseries.csv` and `summary.json` (a contract; see the README).

use std::io::Write;
use std::path::Path;

use serde::Serialize;

use crate::{Record, RecordSink, RunResult, SimError, StopReason};

/// The columns of `timeseries.csv`, in order: each name with the number it takes from a
/// record. [`CSV_COLUMNS`] and [`Record::csv_row`] are read from this one table.
type Column = (&'static str, fn(&Record) -> f64);
const TIMESERIES_COLUMNS: [Column; 27] = [
    ("t_s", |r| r.t_s),
    ("theta1_rad", |r| r.config.theta[0]),
    ("theta2_rad", |r| r.config.theta[1]),
    ("theta3_rad", |r| r.config.theta[2]),
    ("dtheta1_rad_s", |r| r.theta_dot[0]),
    ("dtheta2_rad_s", |r| r.theta_dot[1]),
    ("dtheta3_rad_s", |r| r.theta_dot[2]),
    ("phi1_rad", |r| r.config.phi[0]),
    ("phi2_rad", |r| r.config.phi[1]),
    ("phi3_rad", |r| r.config.phi[2]),
    ("alpha_rad", |r| r.config.alpha),
    ("x_m", |r| r.position_m[0]),
    ("y_m", |r| r.position_m[1]),
    ("xd_m", |r| r.reference_m[0]),
    ("yd_m", |r| r.reference_m[1]),
    ("ex_m", |r| r.error_m[0]),
    ("ey_m", |r| r.error_m[1]),
    ("s", |r| r.s),
    ("det_j_eta_phi", |r| r.det_j_eta_phi),
    ("tau1_nm", |r| r.tau[0]),
    ("tau2_nm", |r| r.tau[1]),
    ("tau3_nm", |r| r.tau[2]),
    ("taus1_nm", |r| r.tau_s[0]),
    ("taus2_nm", |r| r.tau_s[1]),
    ("taus3_nm", |r| r.tau_s[2]),
    ("loop_residual", |r| r.loop_residual_m),
    ("kinetic_energy_j", |r| r.kinetic_energy_j),
];

/// The CSV header, in order.
pub const CSV_COLUMNS: [&str; 27] = {
    let mut names = [""; 27];
    let mut i = 0;
    while i < names.len() {
        names[i] = TIMESERIES_COLUMNS[i].0;
        i += 1;
    }
    names
};

impl Record {
    /// The numbers of this record in [`CSV_COLUMNS`] order (a row of `timeseries.csv`).
    pub fn csv_row(&self) -> [f64; 27] {
        TIMESERIES_COLUMNS.map(|(_, value)| value(self))
    }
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
        for (i, v) in r.csv_row().iter().enumerate() {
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

/// A run's aggregates over every step: the extrema, the integrals and when they occurred.
/// [`RunStats::finish`] gives them; [`Summary`] carries them (and `summary.json` and
/// `sweep.csv` write them) under these names.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct Aggregates {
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
    /// Root mean square of the tracking error norm over the run (time-weighted,
    /// trapezoidal), metres; the largest error if the run has one instant.
    pub e_rms_m: f64,
    /// Largest norm of the tracking error as the controller estimated it
    /// ([`Record::error_est_m`]), metres (equal to `e_max_m` with exact sensors and the
    /// model's geometry).
    pub e_est_max_m: f64,
    /// Time each joint's applied torque was clipped at `actuators.torque_limit_nm`, seconds
    /// (an instant's flag holds until the next instant: exact under a zero-order hold).
    pub saturated_time_s: [f64; 3],
}

/// Aggregates of a run, accumulated one instant at a time: the runner adds every step, not
/// only the written records, so the extrema do not depend on the output grid.
/// [`RunStats::finish`] reads them.
#[derive(Debug, Clone, PartialEq)]
pub struct RunStats {
    /// Instants added.
    samples: usize,
    /// The aggregates so far: the extrema start at ±∞, and `e_rms_m` is left to
    /// [`RunStats::finish`].
    agg: Aggregates,
    /// Kinetic energy at the first instant, joules.
    kinetic_energy_start_j: f64,
    /// `∫|e|² dt` over the instants added (trapezoidal), m²·s.
    e_sq_integral_m2_s: f64,
    /// Time of the first instant, seconds.
    t_start_s: f64,
    /// The previous instant (time, |e|², clipped joints), for the time integrals.
    prev: Option<(f64, f64, [bool; 3])>,
}

impl Default for RunStats {
    fn default() -> Self {
        Self::new()
    }
}

impl RunStats {
    /// Nothing added yet.
    pub fn new() -> Self {
        Self {
            samples: 0,
            agg: Aggregates {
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
                energy_residual_j: 0.0,
                e_rms_m: 0.0,
                e_est_max_m: 0.0,
                saturated_time_s: [0.0; 3],
            },
            kinetic_energy_start_j: 0.0,
            e_sq_integral_m2_s: 0.0,
            t_start_s: 0.0,
            prev: None,
        }
    }

    /// The aggregates of a slice of records.
    pub fn of_records(records: &[Record]) -> Self {
        let mut s = Self::new();
        records.iter().for_each(|r| s.add(r));
        s
    }

    /// Instants added.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// The aggregates of the instants added, free of infinities: with none added, the
    /// extrema are 0 (there are none).
    pub fn finish(&self) -> Aggregates {
        let empty = self.samples == 0;
        let or0 = |v: f64| if empty { 0.0 } else { v };
        let a = &self.agg;
        Aggregates {
            alpha_min_rad: or0(a.alpha_min_rad),
            alpha_max_rad: or0(a.alpha_max_rad),
            s_min_abs: or0(a.s_min_abs),
            tau_min_nm: a.tau_min_nm.map(or0),
            tau_max_nm: a.tau_max_nm.map(or0),
            e_rms_m: if a.t_end_s > self.t_start_s {
                (self.e_sq_integral_m2_s / (a.t_end_s - self.t_start_s)).sqrt()
            } else {
                a.e_max_m
            },
            ..a.clone()
        }
    }

    /// Adds one instant.
    #[inline]
    pub fn add(&mut self, r: &Record) {
        if self.samples == 0 {
            self.kinetic_energy_start_j = r.kinetic_energy_j;
            self.t_start_s = r.t_s;
        }
        let a = &mut self.agg;
        let e_sq = r.error_m[0].powi(2) + r.error_m[1].powi(2);
        if let Some((t0, e0_sq, sat)) = self.prev {
            let dt = r.t_s - t0;
            self.e_sq_integral_m2_s += 0.5 * (e0_sq + e_sq) * dt;
            for j in 0..3 {
                if sat[j] {
                    a.saturated_time_s[j] += dt;
                }
            }
        }
        self.prev = Some((r.t_s, e_sq, r.saturated));
        a.e_est_max_m = a.e_est_max_m.max(r.error_est_m[0].hypot(r.error_est_m[1]));
        self.samples += 1;
        a.t_end_s = r.t_s;
        a.alpha_min_rad = a.alpha_min_rad.min(r.config.alpha);
        a.alpha_max_rad = a.alpha_max_rad.max(r.config.alpha);
        if r.s.abs() < a.s_min_abs {
            a.s_min_abs = r.s.abs();
            a.t_s_min_abs_s = r.t_s;
        }
        a.e_max_m = a.e_max_m.max(r.error_m[0].hypot(r.error_m[1]));
        for j in 0..3 {
            a.tau_min_nm[j] = a.tau_min_nm[j].min(r.tau[j]);
            a.tau_max_nm[j] = a.tau_max_nm[j].max(r.tau[j]);
            a.tau_s_max_abs_nm[j] = a.tau_s_max_abs_nm[j].max(r.tau_s[j].abs());
        }
        a.loop_residual_max = a.loop_residual_max.max(r.loop_residual_m);
        a.energy_residual_j = a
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

/// Aggregates of a run (the body of `summary.json`, less the scenario): the outcome, the
/// [`Aggregates`] over every step (flattened: their fields are the summary's own in the
/// files), and the integrator's counts.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct Summary {
    /// The outcome (`"completed"`, `"failed"` or `"interrupted"` in the files).
    pub status: Outcome,
    /// Tag of the stop reason.
    pub stop_reason: &'static str,
    /// One-line description of the stop reason.
    pub stop_detail: String,
    /// The extrema and integrals over every step ([`RunStats::finish`]).
    #[serde(flatten)]
    pub stats: Aggregates,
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
}

impl Summary {
    /// The summary of a run, from its [`RunResult::stats`] (every step), whatever records it
    /// kept.
    pub fn of(run: &RunResult) -> Self {
        Summary {
            status: Outcome::of(&run.stop),
            stop_reason: run.stop.tag(),
            stop_detail: run.stop.describe(),
            stats: run.stats.finish(),
            wall_time_s: run.wall_time_s,
            records: run.records_written,
            steps: run.steps,
            rejected_steps: run.rejected_steps,
            evaluations: run.evaluations,
        }
    }

    /// The summary's fields as the files write them, in order, each with its number of
    /// entries (3 for a per-joint array): read from the type's own serialisation, so that
    /// the sweep's columns cannot drift from it.
    pub fn columns() -> Vec<(String, usize)> {
        let probe = Summary::of(&RunResult::empty());
        // serde_json writes a struct's fields in declaration order (flattened ones in
        // place); `OrderedKeys` reads them back in that order.
        let text = serde_json::to_string(&probe).unwrap_or_default();
        serde_json::from_str::<OrderedKeys>(&text)
            .map(|k| k.0)
            .unwrap_or_default()
    }
}

/// The keys of a JSON object in the order written, each with its number of entries.
pub(crate) struct OrderedKeys(pub(crate) Vec<(String, usize)>);

impl<'de> serde::Deserialize<'de> for OrderedKeys {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visit;
        impl<'de> serde::de::Visitor<'de> for Visit {
            type Value = OrderedKeys;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a JSON object")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                mut map: A,
            ) -> Result<OrderedKeys, A::Error> {
                let mut keys = Vec::new();
                while let Some((k, v)) = map.next_entry::<String, serde_json::Value>()? {
                    keys.push((k, v.as_array().map_or(1, Vec::len)));
                }
                Ok(OrderedKeys(keys))
            }
        }
        d.deserialize_map(Visit)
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
