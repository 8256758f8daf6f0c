//! Run outputs: `timeseries.csv` and `summary.json` (a contract; see the README).

use std::io::Write;
use std::path::Path;

use serde::Serialize;

use crate::{Record, RunResult, SimError, StopReason};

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

/// Writes the records as CSV. Every value written is finite: records are only made from
/// finite states (and a non-finite value, which would be a bug, is written as 0 rather than
/// as text a CSV reader cannot parse).
///
/// # Errors
/// [`SimError::Io`].
pub fn write_csv(path: &Path, records: &[Record]) -> Result<(), SimError> {
    let io = |source| SimError::Io {
        path: path.display().to_string(),
        source,
    };
    let f = std::fs::File::create(path).map_err(io)?;
    let mut w = std::io::BufWriter::new(f);
    writeln!(w, "{}", CSV_COLUMNS.join(",")).map_err(io)?;
    // Shortest round-trip representation (ryu): every value reads back bit-exact.
    let mut buf = ryu::Buffer::new();
    let mut line = String::with_capacity(27 * 24);
    for r in records {
        line.clear();
        for (i, v) in record_row(r).iter().enumerate() {
            if i > 0 {
                line.push(',');
            }
            line.push_str(buf.format_finite(if v.is_finite() { *v } else { 0.0 }));
        }
        line.push('\n');
        w.write_all(line.as_bytes()).map_err(io)?;
    }
    w.flush().map_err(io)
}

/// Aggregates of a run (the body of `summary.json`, less the scenario).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// `"completed"` or `"failed"`.
    pub status: &'static str,
    /// Tag of the stop reason.
    pub stop_reason: &'static str,
    /// One-line description of the stop reason.
    pub stop_detail: String,
    /// Time of the last record, seconds.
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
    /// Largest `|ΔT − ∫τ·θ̇ dt|`, joules.
    pub energy_residual_j: f64,
    /// Wall-clock time of the integration, seconds.
    pub wall_time_s: f64,
    /// Records written.
    pub records: usize,
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps (adaptive integrator).
    pub rejected_steps: usize,
    /// Derivative evaluations.
    pub evaluations: usize,
}

impl Summary {
    /// Computes the aggregates of a run.
    pub fn of(run: &RunResult) -> Self {
        let recs = &run.records;
        let mut s = Summary {
            status: if run.stop == StopReason::Completed {
                "completed"
            } else {
                "failed"
            },
            stop_reason: run.stop.tag(),
            stop_detail: run.stop.describe(),
            t_end_s: recs.last().map_or(0.0, |r| r.t_s),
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
            wall_time_s: run.wall_time_s,
            records: recs.len(),
            steps: run.steps,
            rejected_steps: run.rejected_steps,
            evaluations: run.evaluations,
        };
        let t0 = recs.first().map_or(0.0, |r| r.kinetic_energy_j);
        for r in recs {
            s.alpha_min_rad = s.alpha_min_rad.min(r.config.alpha);
            s.alpha_max_rad = s.alpha_max_rad.max(r.config.alpha);
            if r.s.abs() < s.s_min_abs {
                s.s_min_abs = r.s.abs();
                s.t_s_min_abs_s = r.t_s;
            }
            s.e_max_m = s.e_max_m.max(r.error_m[0].hypot(r.error_m[1]));
            for j in 0..3 {
                s.tau_min_nm[j] = s.tau_min_nm[j].min(r.tau[j]);
                s.tau_max_nm[j] = s.tau_max_nm[j].max(r.tau[j]);
                s.tau_s_max_abs_nm[j] = s.tau_s_max_abs_nm[j].max(r.tau_s[j].abs());
            }
            s.loop_residual_max = s.loop_residual_max.max(r.loop_residual_m);
            s.energy_residual_j = s
                .energy_residual_j
                .max((r.kinetic_energy_j - t0 - r.work_j).abs());
        }
        if recs.is_empty() {
            // Keep the JSON free of infinities: an empty run has no extremes.
            s.alpha_min_rad = 0.0;
            s.alpha_max_rad = 0.0;
            s.s_min_abs = 0.0;
            s.tau_min_nm = [0.0; 3];
            s.tau_max_nm = [0.0; 3];
        }
        s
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
