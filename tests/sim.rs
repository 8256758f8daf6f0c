//! Integration tests of the simulation layer on the shared paper scenario (docs/model.md §6, §8–10).
//!
//! - The paper's run ([`Scenario::paper`]): completes, `|S|` bounded away from zero, tracking
//!   error at integration accuracy, loop closure at FK accuracy, energy balance `ΔT = W`.
//! - Without the second task (`k = 0`, and the minimum-norm law): a singularity part-way round
//!   the circle, with files that hold every record up to it.
//! - RK4 against Dormand–Prince; sampled (ZOH) control against continuous control.
//! - Scenario files: the template is the preset, TOML round trip, a table of bad files whose
//!   errors name the dotted key, and mutated files that never panic.
//! - Unreachable references and start poses; the other path kinds and time scalings.
//!
//! The paper's run is shared by several tests through a [`OnceLock`] so that it runs once.
//!
//! # Tolerances
//! Each bound is a named constant with its justification and the value measured when it was
//! written (x86-64, test profile).
mod common;
use common::outside_strings;

use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::sync::atomic::{AtomicUsize, Ordering};

use proptest::prelude::*;
use rrr3::geometry::GeometryError;
use rrr3::sim::{
    CSV_COLUMNS, ControllerKind, IntegratorKind, PAPER_TEMPLATE, Record, RunResult, Scenario,
    SimError, StopReason, Summary, write_csv, write_summary,
};

// ---------------------------------------------------------------------------------------------
// Tolerances and reference values.

/// Smallest `|S|` the paper's run may reach. Measured: 4.62e-2 at t ≈ 1.6 s (the closest pass,
/// near the bottom-left of the circle); the start has S = 1.234. The run stops at `|S| < 1e-3`
/// ([`rrr3::sim::DEFAULT_S_STOP`]), so 1e-2 is a decade clear of the stop threshold.
const S_MIN_PAPER: f64 = 1e-2;

/// Largest tracking error with continuous control and the exact model, metres. The error
/// dynamics `ë + Kv ė + Kp e = 0` start from `e = ė = 0`, so the error is the integrator's:
/// RK4 at dt = 1e-4 s gives 1.1e-8 m (measured). The worst case is the kick where the cubic
/// scaling's acceleration jumps to the hold at T, between two steps: at most 2e-7 m (see
/// [`kick_bound_m`]). 1e-6 m is 1 µm.
const E_MAX_CONTINUOUS_M: f64 = 1e-6;

/// Largest loop-closure residual `|η|∞`, metres: branch-following FK polishes to 1e-13 m
/// (`BranchOptions::default().tol_m`). Measured 9.4e-14 m.
const LOOP_RESIDUAL_M: f64 = 1e-12;

/// Largest energy residual `|ΔT − ∫τ·θ̇ dt|`, joules. Both sides are integrated to RK4
/// accuracy (local error ∝ dt⁵); measured 6.5e-11 J on the paper's run, whose kinetic
/// energy peaks at ~1e-2 J.
const ENERGY_RESIDUAL_J: f64 = 1e-6;

/// RK4 and Dormand–Prince (rtol 1e-10) agree on α(t) to this, degrees. Measured: 4e-6 deg
/// (6e-8 rad, at the end of the run, where the undamped null-space motion has grown α to 2 rad).
const ALPHA_AGREEMENT_DEG: f64 = 1e-3;

/// How far a change that only reorders floating-point work may move the paper run's α(t),
/// radians: rounding (1e-16 per operation) grown over 25 000 steps of a run whose
/// null-space motion is undamped. The performance issue's bound.
const ALPHA_REGRESSION_RAD: f64 = 1e-12;

/// The same for the centroid, metres (it tracks the reference to 1e-8 m, so rounding moves it
/// far less than α).
const CENTROID_REGRESSION_M: f64 = 1e-12;

/// Paper RK4 step, seconds (docs/model.md §10).
const DT_S: f64 = 1e-4;

/// The output grid of the preset, seconds: one record every 10 steps.
const OUT_S: f64 = 1e-3;

/// ZOH control rate, Hz.
const ZOH_RATE_HZ: f64 = 1000.0;

/// With a 1 kHz zero-order hold the tracking error is no longer the integrator's: measured
/// 1.0e-5 m (10 µm), against 1.1e-8 m continuous. It must exceed the continuous error by at
/// least this factor...
const ZOH_ERROR_FACTOR: f64 = 10.0;
/// ...and stay below this (a sampled computed-torque loop at kp = 1000 still tracks to well
/// under a millimetre), metres.
const ZOH_E_MAX_M: f64 = 1e-3;

/// Duration of the paper's circle, seconds: `T = 2π·0.07/0.2` (docs/model.md §8.4).
fn circle_duration_s() -> f64 {
    std::f64::consts::TAU * 0.07 / 0.2
}

// ---------------------------------------------------------------------------------------------
// Helpers.

/// A directory under the system temp dir, unique per process and call, removed on drop.
struct TempDir(PathBuf);

impl TempDir {
    fn new(tag: &str) -> Self {
        static COUNTER: AtomicUsize = AtomicUsize::new(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let dir =
            std::env::temp_dir().join(format!("rrr3-sim-test-{}-{tag}-{n}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("create temp dir");
        Self(dir)
    }
    fn path(&self) -> &Path {
        &self.0
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn run(sc: &Scenario) -> RunResult {
    sc.build(Path::new("."))
        .unwrap_or_else(|e| panic!("scenario {:?} builds: {e}", sc.name))
        .run()
}

/// The paper's run, once per test process.
fn paper_run() -> &'static RunResult {
    static RUN: OnceLock<RunResult> = OnceLock::new();
    RUN.get_or_init(|| run(&Scenario::paper()))
}

fn e_max(records: &[Record]) -> f64 {
    records
        .iter()
        .map(|r| r.error_m[0].hypot(r.error_m[1]))
        .fold(0.0, f64::max)
}

fn s_min_abs(records: &[Record]) -> f64 {
    records
        .iter()
        .map(|r| r.s.abs())
        .fold(f64::INFINITY, f64::min)
}

/// Parses a written CSV: the header and the rows as numbers.
fn read_csv(path: &Path) -> (String, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).expect("read CSV");
    let mut lines = text.lines();
    let header = lines.next().expect("CSV header").to_string();
    let rows = lines
        .map(|l| {
            l.split(',')
                .map(|f| {
                    f.parse::<f64>()
                        .unwrap_or_else(|_| panic!("CSV field {f:?} is a number"))
                })
                .collect()
        })
        .collect();
    (header, rows)
}

/// A run that stops at a singularity before the circle closes, and its files: everything up
/// to that moment, nothing non-finite, status "failed".
fn check_singular_run_and_files(sc: &Scenario, tag: &str) {
    let r = run(sc);
    let StopReason::Singularity { t_s: t_stop, s, .. } = r.stop else {
        panic!("{tag}: expected a singularity, got {:?}", r.stop);
    };
    assert!(
        t_stop < circle_duration_s(),
        "{tag}: the singularity ({t_stop} s) comes before the circle closes ({} s)",
        circle_duration_s()
    );
    assert!(s.abs() < sc.run.s_stop, "{tag}: stop S = {s}");
    let last = r.records.last().expect("records up to the stop");
    // The last record is the last step reached, on the output grid or not; the stop is found
    // at an RK4 stage of the step after it: t + dt/2 or t + dt.
    assert!(
        t_stop >= last.t_s && t_stop - last.t_s <= DT_S * (1.0 + 1e-9),
        "{tag}: last record {} s, stop {t_stop} s",
        last.t_s
    );
    let on_grid = (last.t_s / OUT_S).floor() as usize + 1;
    let off_grid = usize::from((last.t_s / OUT_S - (last.t_s / OUT_S).round()).abs() > 1e-6);
    assert_eq!(
        r.records.len(),
        on_grid + off_grid,
        "{tag}: the 1 ms grid, and the last step"
    );

    let dir = TempDir::new(tag);
    let csv = dir.path().join("timeseries.csv");
    let json = dir.path().join("summary.json");
    write_csv(&csv, &r.records).expect("write CSV");
    let summary = Summary::of(&r);
    write_summary(&json, &summary, sc).expect("write summary");

    let (header, rows) = read_csv(&csv);
    assert_eq!(header, CSV_COLUMNS.join(","), "{tag}: header");
    assert_eq!(rows.len(), r.records.len(), "{tag}: one row per record");
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(row.len(), CSV_COLUMNS.len(), "{tag}: row {i} width");
        assert!(
            row.iter().all(|v| v.is_finite()),
            "{tag}: row {i} is finite: {row:?}"
        );
    }
    let t_last_csv = rows.last().expect("rows")[0];
    // 12 significant digits are written.
    assert!((t_last_csv - last.t_s).abs() <= 1e-12 * last.t_s.max(1.0));
    assert!(
        t_stop - t_last_csv <= DT_S * (1.0 + 1e-9),
        "{tag}: CSV ends within a step of the stop"
    );

    let text = std::fs::read_to_string(&json).expect("read summary");
    assert!(text.contains("\"status\": \"failed\""), "{tag}: {text}");
    assert!(
        text.contains("\"stop_reason\": \"singularity\""),
        "{tag}: {text}"
    );
    // serde_json writes a non-finite number as `null`; keys and strings may contain "null".
    let bare = outside_strings(&text);
    assert!(
        !bare.contains("null"),
        "{tag}: summary has only finite numbers: {text}"
    );
    assert_eq!(summary.status, rrr3::sim::Outcome::Failed);
    assert_eq!(summary.stop_reason, "singularity");
    assert_eq!(summary.records, r.records.len());
    assert_eq!(summary.stats.t_end_s, last.t_s);
}

// ---------------------------------------------------------------------------------------------
// The paper's run.

/// The paper run's α(t) and centroid, every 50 ms, as recorded by the code before the
/// hot-path work of the performance issue (`tests/data/paper_alpha.csv`, 17 significant
/// digits). A speed-up may change results by rounding only: α within
/// [`ALPHA_REGRESSION_RAD`], the centroid within [`CENTROID_REGRESSION_M`].
/// `RRR3_BLESS=1 cargo test --test sim paper_run_matches` rewrites the file (for a change
/// that is meant to move the numbers, said so in its commit).
#[test]
fn paper_run_matches_the_recorded_alpha_and_centroid() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/paper_alpha.csv");
    let run = paper_run();
    let picked: Vec<&Record> = run
        .records
        .iter()
        .filter(|r| ((r.t_s / 0.05).round() * 0.05 - r.t_s).abs() < 1e-9)
        .collect();
    assert_eq!(picked.len(), 51, "t = 0, 0.05, …, 2.5 s");
    if std::env::var_os("RRR3_BLESS").is_some() {
        let mut text = String::from("t_s,alpha_rad,x_m,y_m\n");
        for r in &picked {
            text.push_str(&format!(
                "{:.3},{:.17e},{:.17e},{:.17e}\n",
                r.t_s, r.config.alpha, r.position_m[0], r.position_m[1]
            ));
        }
        std::fs::write(&path, text).expect("writes the recorded values");
        return;
    }
    let text = std::fs::read_to_string(&path).expect("tests/data/paper_alpha.csv");
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().expect("a number")).collect())
        .collect();
    assert_eq!(rows.len(), picked.len());
    let (mut da, mut dp) = (0.0f64, 0.0f64);
    for (row, r) in rows.iter().zip(&picked) {
        assert!((row[0] - r.t_s).abs() < 1e-9);
        da = da.max((row[1] - r.config.alpha).abs());
        dp = dp.max(
            (row[2] - r.position_m[0])
                .abs()
                .max((row[3] - r.position_m[1]).abs()),
        );
    }
    println!(
        "paper run against the recorded values: max |Δα| = {da:.2e} rad, max |Δr| = {dp:.2e} m"
    );
    assert!(da <= ALPHA_REGRESSION_RAD, "max |Δα| = {da:e} rad");
    assert!(dp <= CENTROID_REGRESSION_M, "max |Δr| = {dp:e} m");
}

#[test]
fn paper_run_completes_away_from_the_singularity() {
    let r = paper_run();
    assert_eq!(r.stop, StopReason::Completed);
    let n = (2.5 / OUT_S).round() as usize;
    assert_eq!(
        r.records.len(),
        n + 1,
        "a record at t = 0 and on the 1 ms grid"
    );
    assert!((r.records.last().unwrap().t_s - 2.5).abs() < 1e-12);

    let s_min = s_min_abs(&r.records);
    assert!(s_min > S_MIN_PAPER, "min |S| = {s_min:e}");
    let e = e_max(&r.records);
    assert!(e < E_MAX_CONTINUOUS_M, "max |e| = {e:e} m");
    let loop_max = r
        .records
        .iter()
        .map(|r| r.loop_residual_m)
        .fold(0.0, f64::max);
    assert!(loop_max <= LOOP_RESIDUAL_M, "max |η| = {loop_max:e} m");
    let t0 = r.records[0].kinetic_energy_j;
    assert_eq!(t0, 0.0, "the paper starts at rest");
    let energy = r
        .records
        .iter()
        .map(|r| (r.kinetic_energy_j - t0 - r.work_j).abs())
        .fold(0.0, f64::max);
    assert!(energy <= ENERGY_RESIDUAL_J, "max |ΔT − W| = {energy:e} J");

    // The summary, taken over every step, is at least as extreme as the records.
    let s = Summary::of(r);
    assert_eq!(s.status, rrr3::sim::Outcome::Completed);
    assert!(s.stats.s_min_abs <= s_min && s.stats.s_min_abs > S_MIN_PAPER);
    assert!(s.stats.e_max_m >= e && s.stats.e_max_m < E_MAX_CONTINUOUS_M);
    assert!(s.stats.energy_residual_j >= energy && s.stats.energy_residual_j <= ENERGY_RESIDUAL_J);

    // The paper's figs. 9–10 (docs/reproduction.md): α changes a lot to keep away from S = 0 — up to ≈ 0.71 rad at
    // t ≈ 0.9 s (top right of the circle), down to ≈ −1.17 rad at t ≈ 1.6 s (bottom left).
    // The paper's snapshots give 0.72 and −1.02 rad. (After the circle closes at 2.2 s the
    // reference holds but the undamped null-space motion keeps turning the platform: α reaches
    // 2.0 rad at 2.5 s.)
    let alpha_at = |t: f64| r.records[(t / OUT_S).round() as usize].config.alpha;
    assert!(alpha_at(0.9) > 0.5, "α(0.9 s) = {}", alpha_at(0.9));
    assert!(alpha_at(1.55) < -0.8, "α(1.55 s) = {}", alpha_at(1.55));
}

#[test]
fn without_the_second_task_the_run_stops_at_a_singularity_and_keeps_its_records() {
    // Measured: TaskPriority with k = 0 stops at t = 0.948 s, at (0.356, 0.242) m, α = 0.93 rad.
    let mut sc = Scenario::paper();
    sc.controller.k_nm = 0.0;
    check_singular_run_and_files(&sc, "k0");
}

#[test]
fn minimum_norm_controller_stops_at_a_singularity_and_keeps_its_records() {
    // Measured: t = 0.916 s, at (0.350, 0.249) m, α = 0.95 rad.
    let mut sc = Scenario::paper();
    sc.controller.kind = ControllerKind::NoAvoidance;
    check_singular_run_and_files(&sc, "no-avoidance");
}

#[test]
fn rk4_and_dormand_prince_agree_on_alpha() {
    let rk4 = paper_run();
    let mut sc = Scenario::paper();
    sc.integrator.kind = IntegratorKind::Dopri5;
    sc.integrator.rtol = 1e-10;
    sc.integrator.atol = 1e-12;
    sc.integrator.output_interval_s = 1e-3;
    let dp = run(&sc);
    assert_eq!(dp.stop, StopReason::Completed);
    // A record at t = 0 and on the 1 ms grid.
    assert_eq!(dp.records.len(), 2501);
    let mut worst: f64 = 0.0;
    for r in &dp.records {
        let k = (r.t_s / OUT_S).round() as usize;
        let q = &rk4.records[k];
        // The grid times are accumulated sums of steps: equal up to rounding.
        assert!((q.t_s - r.t_s).abs() < 1e-9, "{} vs {}", q.t_s, r.t_s);
        worst = worst.max((q.config.alpha - r.config.alpha).abs().to_degrees());
    }
    assert!(worst <= ALPHA_AGREEMENT_DEG, "max |Δα| = {worst:e} deg");
    assert!(
        dp.rejected_steps < dp.steps,
        "adaptive steps mostly accepted"
    );
}

#[test]
fn sampled_control_has_a_realistic_error_and_piecewise_constant_torque() {
    let mut sc = Scenario::paper();
    sc.run.control_rate_hz = ZOH_RATE_HZ;
    // Every step, to see the hold between two samples.
    sc.integrator.output_interval_s = DT_S;
    let r = run(&sc);
    assert_eq!(r.stop, StopReason::Completed);
    let e_zoh = e_max(&r.records);
    let e_cont = e_max(&paper_run().records);
    assert!(
        e_zoh > ZOH_ERROR_FACTOR * e_cont && e_zoh < ZOH_E_MAX_M,
        "ZOH max |e| = {e_zoh:e} m, continuous {e_cont:e} m"
    );
    // A sample is taken at every multiple of 1 ms (every 10 steps); the torque is held until
    // the next one: records 10j ..= 10j + 9 share one τ exactly.
    let per = (1.0 / (ZOH_RATE_HZ * DT_S)).round() as usize;
    let mut changes = 0;
    for (j, chunk) in r.records.chunks(per).enumerate() {
        for rec in chunk {
            assert_eq!(
                rec.tau, chunk[0].tau,
                "τ held within sample {j} (t = {} s)",
                rec.t_s
            );
            assert_eq!(rec.tau_s, chunk[0].tau_s);
        }
        if j > 0 && chunk[0].tau != r.records[(j - 1) * per].tau {
            changes += 1;
        }
    }
    let samples = r.records.len().div_ceil(per);
    assert_eq!(changes, samples - 1, "a new torque at every sample");
}

// ---------------------------------------------------------------------------------------------
// Scenario files.

/// The paper's numbers have one source per layer (`rrr3::control::paper`,
/// `ManipulatorSpec::paper`, `RunSettings::paper`); the scenario defaults are built from
/// them, and here they are seen to agree exactly, so no copy can drift.
#[test]
fn the_paper_scenario_equals_the_layer_presets() {
    use rrr3::control::{Reference, TaskPriority};
    use rrr3::geometry::{ManipulatorSpec, WorkingMode};
    use rrr3::sim::RunSettings;
    let sc = Scenario::paper();
    assert_eq!(
        sc.manipulator_spec().expect("valid"),
        ManipulatorSpec::paper()
    );
    assert_eq!(sc.manipulator.working_mode, WorkingMode::PAPER);
    assert_eq!(sc.settings(), RunSettings::paper());
    assert_eq!(
        sc.reference(Path::new(".")).expect("valid"),
        Reference::paper_circle()
    );
    let tp = TaskPriority::paper();
    let c = &sc.controller;
    assert_eq!(c.kind, ControllerKind::Paper);
    assert_eq!(c.kp, tp.gains.kp);
    assert_eq!(c.kv.unwrap_or(2.0 * c.kp.sqrt()), tp.gains.kv);
    assert_eq!(c.k_nm, tp.k_nm);
    assert_eq!(sc.settings().potential, tp.scale);
    assert_eq!(c.null_damping_per_s.unwrap_or(0.0), tp.null_damping_per_s);
}

#[test]
fn template_is_the_paper_scenario_and_toml_round_trips() {
    let parsed = Scenario::from_toml(PAPER_TEMPLATE).expect("template parses");
    assert_eq!(parsed, Scenario::paper());
    let text = Scenario::paper().to_toml().expect("serialises");
    assert_eq!(
        Scenario::from_toml(&text).expect("round trip parses"),
        Scenario::paper()
    );
    // An empty file is the paper's scenario too (every key defaults).
    assert_eq!(
        Scenario::from_toml("").expect("empty parses"),
        Scenario::paper()
    );
}

/// Bad files, each with the dotted key its error must name.
const BAD_FILES: &[(&str, &str, &str)] = &[
    ("unknown top-level key", "bogus = 1\n", "bogus"),
    (
        "unknown nested key",
        "[controller]\nkpp = 1.0\n",
        "controller.kpp",
    ),
    (
        "wrong type",
        "[controller]\nkp = \"high\"\n",
        "controller.kp",
    ),
    (
        "wrong type (integer for a table)",
        "controller = 3\n",
        "controller",
    ),
    ("negative kp", "[controller]\nkp = -1.0\n", "controller.kp"),
    ("negative kv", "[controller]\nkv = -5.0\n", "controller.kv"),
    (
        "negative k",
        "[controller]\nk_nm = -1.0\n",
        "controller.k_nm",
    ),
    (
        "unknown controller kind",
        "[controller]\nkind = \"pid\"\n",
        "controller.kind",
    ),
    (
        "unknown potential",
        "[controller]\npotential = \"square\"\n",
        "controller.potential",
    ),
    ("dt = 0", "[integrator]\ndt_s = 0.0\n", "integrator.dt_s"),
    (
        "dt too large",
        "[integrator]\ndt_s = 0.5\n",
        "integrator.dt_s",
    ),
    (
        "unknown integrator",
        "[integrator]\nkind = \"euler\"\n",
        "integrator.kind",
    ),
    ("rtol >= 1", "[integrator]\nrtol = 2.0\n", "integrator.rtol"),
    (
        "bad working mode",
        "[manipulator]\nworking_mode = \"+x+\"\n",
        "manipulator.working_mode",
    ),
    (
        "base of two points",
        "[manipulator]\nbase_m = [[0.0, 0.0], [0.54, 0.0]]\n",
        "manipulator.base_m",
    ),
    (
        "zero link length",
        "[manipulator]\nactive_length_m = [0.25, 0.0, 0.25]\n",
        "manipulator.active_length_m[1]",
    ),
    (
        "negative platform mass",
        "[manipulator]\nplatform_mass_kg = -0.2\n",
        "manipulator.platform_mass_kg",
    ),
    (
        "path key not used by the kind",
        "[path]\nkind = \"circle\"\ncentre_m = [0.3, 0.2]\nradius_m = 0.07\nsweep_rad = 1.0\n",
        "path.sweep_rad",
    ),
    (
        "circle key on a line",
        "[path]\nkind = \"line\"\nfrom_m = [0.23, 0.2]\nto_m = [0.3, 0.2]\nradius_m = 0.07\n",
        "path.radius_m",
    ),
    (
        "missing radius for a circle",
        "[path]\nkind = \"circle\"\ncentre_m = [0.3, 0.2]\n",
        "path.radius_m",
    ),
    (
        "missing end of a line",
        "[path]\nkind = \"line\"\nfrom_m = [0.23, 0.2]\n",
        "path.to_m",
    ),
    ("missing csv file", "[path]\nkind = \"csv\"\n", "path.file"),
    (
        "unknown path kind",
        "[path]\nkind = \"square\"\n",
        "path.kind",
    ),
    (
        "negative radius",
        "[path]\nkind = \"circle\"\ncentre_m = [0.3, 0.2]\nradius_m = -0.07\n",
        "path.radius_m",
    ),
    (
        "accel_fraction without trapezoidal",
        "[path]\nkind = \"circle\"\ncentre_m = [0.3, 0.2]\nradius_m = 0.07\naccel_fraction = 0.2\n",
        "path.accel_fraction",
    ),
    (
        "accel_fraction out of range",
        "[path]\nkind = \"circle\"\ncentre_m = [0.3, 0.2]\nradius_m = 0.07\ntime_scaling = \"trapezoidal\"\naccel_fraction = 0.7\n",
        "path.accel_fraction",
    ),
    (
        "one spline point",
        "[path]\nkind = \"spline\"\npoints_m = [[0.23, 0.2]]\n",
        "path.points_m",
    ),
    (
        "zero mean speed",
        "[path]\nkind = \"circle\"\ncentre_m = [0.3, 0.2]\nradius_m = 0.07\nmean_speed_m_s = 0.0\n",
        "path.mean_speed_m_s",
    ),
    ("s_stop out of range", "[run]\ns_stop = 2.0\n", "run.s_stop"),
    ("s_stop zero", "[run]\ns_stop = 0.0\n", "run.s_stop"),
    (
        "control rate not a multiple of dt",
        "[run]\ncontrol_rate_hz = 3000.0\n",
        "run.control_rate_hz",
    ),
    (
        "negative control rate",
        "[run]\ncontrol_rate_hz = -1.0\n",
        "run.control_rate_hz",
    ),
    (
        "zero duration",
        "[run]\nduration_s = 0.0\n",
        "run.duration_s",
    ),
    (
        "the removed record_every",
        "[run]\nrecord_every = 1\n",
        "record_every",
    ),
    (
        "non-finite start",
        "[start]\nalpha_rad = nan\n",
        "start.alpha_rad",
    ),
    (
        "start rates of two",
        "[start]\ntheta_dot_rad_s = [0.0, 0.0]\n",
        "start.theta_dot_rad_s",
    ),
    (
        "zero plant scale",
        "[plant]\nlink_mass_scale = 0.0\n",
        "plant.link_mass_scale",
    ),
];

#[test]
fn bad_scenario_files_name_the_key() {
    for (case, text, key) in BAD_FILES {
        match Scenario::from_toml(text) {
            Ok(sc) => panic!("{case}: accepted {text:?} as {sc:?}"),
            Err(e) => {
                let msg = e.to_string();
                assert!(msg.contains(key), "{case}: message {msg:?} names `{key}`");
                assert!(!msg.contains('\n'), "{case}: one line: {msg:?}");
            }
        }
    }
    // A syntax error is an error too (at the document root).
    assert!(matches!(
        Scenario::from_toml("[controller\nkp = 1"),
        Err(SimError::Parse { .. })
    ));
}

#[test]
fn a_valid_scenario_that_cannot_be_built_is_a_typed_error() {
    // A degenerate (collinear) base passes the range checks and fails in the geometry layer.
    let text = "[manipulator]\nbase_m = [[0.0, 0.0], [0.27, 0.0], [0.54, 0.0]]\n";
    let sc = Scenario::from_toml(text).expect("in range");
    let e = sc.build(Path::new(".")).err();
    assert!(
        matches!(
            e,
            Some(SimError::Manipulator(GeometryError::DegenerateBase { .. }))
        ),
        "{e:?}"
    );
    // It says that the manipulator failed, not the start configuration.
    assert_eq!(e.map(|e| e.to_string()).as_deref(), Some("the manipulator"));
    // A CSV path whose file does not exist.
    let sc = Scenario::from_toml("[path]\nkind = \"csv\"\nfile = \"no-such-file.csv\"\n")
        .expect("in range");
    let dir = TempDir::new("missing-csv");
    assert!(matches!(sc.build(dir.path()), Err(SimError::Io { .. })));
}

// The mutation fuzzer over the template.

/// Tokens that replace a number in a mutated file.
const TOKENS: &[&str] = &[
    "-1", "nan", "1e999", "\"x\"", "[]", "0", "1", "2.5", "-0.0", "1e-300",
];
/// Mutations applied to one file.
const MUTATIONS_PER_FILE: std::ops::RangeInclusive<usize> = 1..=3;
/// Proptest cases (each builds and runs a 1 ms scenario).
const FUZZ_CASES: u32 = 64;
/// Simulated time of a mutated scenario's run, seconds.
const FUZZ_DURATION_S: f64 = 1e-3;

#[derive(Debug, Clone)]
enum Mutation {
    DeleteLine(usize),
    DuplicateLine(usize),
    ReplaceNumber(usize, &'static str),
    Truncate(usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        any::<usize>().prop_map(Mutation::DeleteLine),
        any::<usize>().prop_map(Mutation::DuplicateLine),
        (any::<usize>(), proptest::sample::select(TOKENS))
            .prop_map(|(i, t)| Mutation::ReplaceNumber(i, t)),
        any::<usize>().prop_map(Mutation::Truncate),
    ]
}

/// Byte spans of the numbers in `text` (a digit, or `-`/`+`/`.` then a digit, and what follows
/// of `[0-9.eE+-_]`).
fn number_spans(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut spans = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = b[i].is_ascii_digit()
            || (matches!(b[i], b'-' | b'+' | b'.') && b.get(i + 1).is_some_and(u8::is_ascii_digit));
        let after_ident = i > 0 && (b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_');
        if starts && !after_ident {
            let mut j = i + 1;
            while j < b.len() && (b[j].is_ascii_digit() || b"._eE+-".contains(&b[j])) {
                j += 1;
            }
            spans.push((i, j));
            i = j;
        } else {
            i += 1;
        }
    }
    spans
}

fn apply(text: &str, m: &Mutation) -> String {
    let lines: Vec<&str> = text.lines().collect();
    if lines.is_empty() && matches!(m, Mutation::DeleteLine(_) | Mutation::DuplicateLine(_)) {
        // An earlier mutation (a truncation) left nothing to delete or duplicate.
        return text.to_string();
    }
    match *m {
        Mutation::DeleteLine(i) => {
            let k = i % lines.len();
            lines
                .iter()
                .enumerate()
                .filter(|&(j, _)| j != k)
                .map(|(_, l)| format!("{l}\n"))
                .collect()
        }
        Mutation::DuplicateLine(i) => {
            let k = i % lines.len();
            let mut out = String::new();
            for (j, l) in lines.iter().enumerate() {
                out.push_str(l);
                out.push('\n');
                if j == k {
                    out.push_str(l);
                    out.push('\n');
                }
            }
            out
        }
        Mutation::ReplaceNumber(i, token) => {
            let spans = number_spans(text);
            if spans.is_empty() {
                return text.to_string();
            }
            let (a, b) = spans[i % spans.len()];
            format!("{}{token}{}", &text[..a], &text[b..])
        }
        Mutation::Truncate(i) => {
            let mut k = i % (text.len() + 1);
            while !text.is_char_boundary(k) {
                k -= 1;
            }
            text[..k].to_string()
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: FUZZ_CASES, ..ProptestConfig::default() })]

    /// A mutated file gives a typed error or a scenario that builds (or fails to build with a
    /// typed error) and runs; nothing panics.
    #[test]
    fn mutated_files_never_panic(muts in proptest::collection::vec(mutation(), MUTATIONS_PER_FILE)) {
        let mut text = PAPER_TEMPLATE.to_string();
        for m in &muts {
            text = apply(&text, m);
        }
        if let Ok(mut sc) = Scenario::from_toml(&text) {
            sc.run.duration_s = FUZZ_DURATION_S;
            let dir = std::env::temp_dir();
            if let Ok(sim) = sc.build(&dir) {
                let r = sim.run();
                prop_assert!(!r.records.is_empty() || r.stop != StopReason::Completed);
                for rec in &r.records {
                    prop_assert!(rec.csv_row().iter().all(|v| v.is_finite()));
                }
            }
        }
    }
}

#[test]
fn number_spans_find_the_numbers() {
    let spans = number_spans("a_m2 = [0.25, -1e-3]\nb = 3 # x2\n");
    let text = "a_m2 = [0.25, -1e-3]\nb = 3 # x2\n";
    let found: Vec<&str> = spans.iter().map(|&(a, b)| &text[a..b]).collect();
    assert_eq!(found, ["0.25", "-1e-3", "3"]);
}

// ---------------------------------------------------------------------------------------------
// Out of reach.

#[test]
fn a_circle_leaving_the_workspace_is_a_typed_outcome() {
    // Measured: r = 0.15 and 0.2 start in reach and leave it (t = 1.775 s and 0.588 s);
    // r = 0.3 and 0.4 start out of reach (leg 2).
    let mut seen_out_of_reach = false;
    let mut seen_start_error = false;
    for radius in [0.15, 0.2, 0.3, 0.4] {
        let mut sc = Scenario::paper();
        let rrr3::sim::PathShape::Circle { radius_m, .. } = &mut sc.path.shape else {
            panic!("the paper's path is a circle");
        };
        *radius_m = radius;
        match sc.build(Path::new(".")) {
            Err(SimError::Geometry(GeometryError::Unreachable { .. })) => seen_start_error = true,
            Err(e) => panic!("radius {radius}: unexpected error {e}"),
            Ok(sim) => {
                let r = sim.run();
                let StopReason::ReferenceOutOfReach { t_s, point_m } = r.stop else {
                    panic!("radius {radius}: expected out of reach, got {:?}", r.stop);
                };
                let on_circle = (point_m[0] - 0.3).hypot(point_m[1] - 0.2);
                assert!(
                    (on_circle - radius).abs() < 1e-12,
                    "the point is on the circle"
                );
                assert!(t_s > 0.0 && t_s < std::f64::consts::TAU * radius / 0.2);
                // Checked before integrating: only the start record.
                assert_eq!(r.records.len(), 1);
                seen_out_of_reach = true;
            }
        }
    }
    assert!(seen_out_of_reach && seen_start_error);
}

#[test]
fn a_start_pose_out_of_reach_is_a_geometry_error() {
    let mut sc = Scenario::paper();
    sc.start.position_m = Some([1.0, 1.0]);
    let err = sc.build(Path::new(".")).err().expect("out of reach");
    assert!(
        matches!(err, SimError::Geometry(GeometryError::Unreachable { .. })),
        "{err}"
    );
}

// ---------------------------------------------------------------------------------------------
// Other paths and time scalings.

/// Tracking error bound for smooth references, metres. As for the circle, the error is the
/// integrator's: each path starts on its first point at rest. Measured ≤ 3.6e-10 m (quintic
/// polyline, spline, CSV and arc).
const E_MAX_SMOOTH_M: f64 = 1e-6;

/// Peak tracking error after an RK4 step across a jump `jump_m_s2` of the reference
/// acceleration, metres. With exact computed torque the plant's acceleration follows r̈d at
/// each stage, so one step integrates r̈d by RK4's quadrature, which on a step function is
/// off by up to `dt/3` times the jump (weights 1/6, 2/3, 1/6 at 0, ½, 1): a velocity kick
/// `ė0 ≤ jump·dt/3` that the critically damped loop turns into a peak `ė0/(ω·e)`, `ω = √kp`.
/// Reference discontinuities fall between RK4 steps in general (the runner does not land on
/// them); the paper's circle has one at T = 2.2 s (`|Δr̈d| = 0.55 m/s²`, bound 2e-7 m).
fn kick_bound_m(jump_m_s2: f64) -> f64 {
    let omega = Scenario::paper().controller.kp.sqrt();
    jump_m_s2 * DT_S / 3.0 / (omega * std::f64::consts::E)
}

/// Points of the polyline, spline and CSV paths (near the paper's start, inside the
/// workspace in mode `+-+` at α ≈ 0).
const POINTS: [[f64; 2]; 4] = [[0.23, 0.20], [0.25, 0.23], [0.29, 0.24], [0.32, 0.21]];

fn points_toml() -> String {
    let p: Vec<String> = POINTS
        .iter()
        .map(|p| format!("[{}, {}]", p[0], p[1]))
        .collect();
    format!("[{}]", p.join(", "))
}

/// Builds the scenario in `base`, runs it to the end of the reference plus 50 ms, and checks
/// it completes with a tracking error under `e_bound(reference)`. Returns the simulation's
/// reference and the run.
fn run_path(
    tag: &str,
    path_toml: &str,
    base: &Path,
    e_bound: impl Fn(&rrr3::control::Reference) -> f64,
) -> (rrr3::control::Reference, RunResult) {
    let mut sc = Scenario::from_toml(path_toml).unwrap_or_else(|e| panic!("{tag}: {e}"));
    let probe = sc.build(base).unwrap_or_else(|e| panic!("{tag}: {e}"));
    sc.run.duration_s = probe.reference().duration_s() + 0.05;
    let sim = sc.build(base).unwrap_or_else(|e| panic!("{tag}: {e}"));
    let r = sim.run();
    assert_eq!(r.stop, StopReason::Completed, "{tag}");
    let e = e_max(&r.records);
    let bound = e_bound(sim.reference());
    assert!(e < bound, "{tag}: max |e| = {e:e} m, bound {bound:e} m");
    let end = sim.reference().at(sim.reference().duration_s()).r;
    let last = r.records.last().unwrap();
    assert!(
        (last.position_m[0] - end[0]).hypot(last.position_m[1] - end[1]) < bound,
        "{tag}: ends at the end of the path"
    );
    (sim.reference().clone(), r)
}

#[test]
fn line_path_runs() {
    // Cubic time scaling: r̈d jumps by 6·L/T² at the end of the motion (σ''(1) = −6), and the
    // hold. Measured 1.18e-6 m, against a kick bound of 1.45e-6 m.
    let (reference, _) = run_path(
        "line",
        "[path]\nkind = \"line\"\nfrom_m = [0.23, 0.2]\nto_m = [0.28, 0.24]\n",
        Path::new("."),
        |r| {
            let len = 0.05f64.hypot(0.04);
            let big_t = r.duration_s();
            E_MAX_SMOOTH_M + kick_bound_m(6.0 * len / (big_t * big_t))
        },
    );
    let end = reference.at(reference.duration_s()).r;
    assert!((end[0] - 0.28).abs() < 1e-15 && (end[1] - 0.24).abs() < 1e-15);
}

#[test]
fn polyline_path_runs_and_stops_at_each_corner() {
    // Quintic: zero acceleration at every corner, no kicks.
    let text = format!(
        "[path]\nkind = \"polyline\"\npoints_m = {}\ntime_scaling = \"quintic\"\n",
        points_toml()
    );
    let (reference, _) = run_path("polyline", &text, Path::new("."), |_| E_MAX_SMOOTH_M);
    assert_eq!(reference.segments().len(), POINTS.len() - 1);
    let mut t = 0.0;
    for (seg, p) in reference.segments().iter().zip(&POINTS) {
        let rp = reference.at(t);
        assert!((rp.r[0] - p[0]).abs() < 1e-15 && (rp.r[1] - p[1]).abs() < 1e-15);
        assert!(rp.v.amax() < 1e-15, "rest-to-rest segments");
        t += seg.duration_s;
    }
}

#[test]
fn spline_path_runs() {
    let text = format!(
        "[path]\nkind = \"spline\"\npoints_m = {}\ntime_scaling = \"quintic\"\n",
        points_toml()
    );
    run_path("spline", &text, Path::new("."), |_| E_MAX_SMOOTH_M);
}

/// Smallest distance from `p` to the reference, sampled at `n` instants over its motion.
/// With `n` samples the distance is overestimated by at most half a sample's travel.
fn distance_to_reference(
    reference: &rrr3::control::Reference,
    p: [f64; 2],
    n: usize,
) -> (f64, f64) {
    let dur = reference.duration_s();
    let mut best = f64::INFINITY;
    let mut v_max: f64 = 0.0;
    for k in 0..=n {
        let rp = reference.at(dur * k as f64 / n as f64);
        best = best.min((rp.r[0] - p[0]).hypot(rp.r[1] - p[1]));
        v_max = v_max.max(rp.v.norm());
    }
    (best, 0.5 * v_max * dur / n as f64)
}

#[test]
fn csv_path_runs_and_passes_through_its_points() {
    let dir = TempDir::new("csv-path");
    let mut csv = String::from("x_m,y_m\n# points of a test path\n");
    for p in POINTS {
        csv.push_str(&format!("{},{}\n", p[0], p[1]));
    }
    std::fs::write(dir.path().join("points.csv"), csv).expect("write points");
    let text = "[path]\nkind = \"csv\"\nfile = \"points.csv\"\ntime_scaling = \"quintic\"\n";
    let (reference, _) = run_path("csv", text, dir.path(), |_| E_MAX_SMOOTH_M);
    let start = reference.at(0.0).r;
    let end = reference.at(reference.duration_s()).r;
    assert!((start[0] - POINTS[0][0]).abs() < 1e-15 && (start[1] - POINTS[0][1]).abs() < 1e-15);
    assert!((end[0] - POINTS[3][0]).abs() < 1e-15 && (end[1] - POINTS[3][1]).abs() < 1e-15);
    // The CSV path is the spline through the file's points.
    let spline = format!(
        "[path]\nkind = \"spline\"\npoints_m = {}\ntime_scaling = \"quintic\"\n",
        points_toml()
    );
    let spline = Scenario::from_toml(&spline)
        .expect("spline")
        .build(Path::new("."))
        .expect("builds");
    assert_eq!(&reference, spline.reference());
    for p in &POINTS[1..3] {
        let (d, bound) = distance_to_reference(&reference, *p, 100_000);
        assert!(
            d <= bound,
            "{p:?}: {d:e} m from the reference (sampling bound {bound:e} m)"
        );
    }
}

/// A quarter of the paper's circle (clockwise from the leftmost point) with `scaling`.
fn arc_toml(scaling: &str) -> String {
    format!(
        "[path]\nkind = \"arc\"\ncentre_m = [0.3, 0.2]\nradius_m = 0.07\nstart_angle_rad = {}\nsweep_rad = {}\n{scaling}\n",
        std::f64::consts::PI,
        -std::f64::consts::FRAC_PI_2
    )
}

#[test]
fn trapezoidal_time_scaling_runs() {
    // r̈d jumps by `L·a/T²` (a = 1/(f(1−f)) in path units) where the acceleration phases
    // start and end: at u = f, 1 − f and 1 (u = 0 falls on the first step).
    const F: f64 = 0.25;
    run_path(
        "trapezoidal",
        &arc_toml(&format!(
            "time_scaling = \"trapezoidal\"\naccel_fraction = {F}"
        )),
        Path::new("."),
        |r| {
            let len = 0.07 * std::f64::consts::FRAC_PI_2;
            let big_t = r.duration_s();
            let jump = len / (F * (1.0 - F)) / (big_t * big_t);
            // Measured 6.3e-7 m, bound 3.3e-6 m.
            E_MAX_SMOOTH_M + 3.0 * kick_bound_m(jump)
        },
    );
}

#[test]
fn quintic_time_scaling_runs() {
    run_path(
        "quintic",
        &arc_toml("time_scaling = \"quintic\""),
        Path::new("."),
        |_| E_MAX_SMOOTH_M,
    );
}

// ---------------------------------------------------------------------------------------------
// A simulation assembled in code (issue 20, defect 2), and the runner's public step.

/// Settings that would never end a run are refused where the simulation is built, with the
/// field and the value: RK4 at `dt_s = 0` took `usize::MAX` steps, Dormand–Prince at
/// `output_interval_s = 0` did not advance, and an infinite duration never ends. The paper's
/// settings build.
#[test]
fn the_builder_refuses_settings_that_would_not_end_naming_the_field() {
    use rrr3::sim::{ControlTiming, Integrator, RunSettings, Simulation};
    let build = |settings: RunSettings| {
        Simulation::builder(
            rrr3::dynamics::Model::paper(),
            Scenario::paper().controller(),
            rrr3::control::Reference::paper_circle(),
            rrr3::geometry::WorkingMode::PAPER,
            rrr3::reference::PAPER_START_POSE,
        )
        .settings(settings)
        .build()
    };
    let paper = RunSettings::paper();
    assert!(build(paper).is_ok(), "the paper's settings build");
    // Built from the paper's by setting fields (the type is `#[non_exhaustive]`).
    let with = |f: &dyn Fn(&mut RunSettings)| {
        let mut s = paper;
        f(&mut s);
        s
    };
    let dopri = |rtol: f64, max_step_s: f64| Integrator::dormand_prince(rtol, 1e-10, max_step_s);
    let cases = [
        (
            with(&|s| s.integrator = Integrator::Rk4 { dt_s: 0.0 }),
            "integrator.dt_s",
            0.0,
        ),
        (
            with(&|s| s.integrator = Integrator::Rk4 { dt_s: -1e-4 }),
            "integrator.dt_s",
            -1e-4,
        ),
        (
            with(&|s| {
                s.integrator = dopri(1e-8, 1e-3);
                s.output_interval_s = 0.0;
            }),
            "output_interval_s",
            0.0,
        ),
        (
            with(&|s| s.integrator = dopri(1e-8, 0.0)),
            "integrator.max_step_s",
            0.0,
        ),
        (
            with(&|s| s.integrator = dopri(0.0, 1e-3)),
            "integrator.rtol",
            0.0,
        ),
        (
            with(&|s| s.duration_s = f64::INFINITY),
            "duration_s",
            f64::INFINITY,
        ),
        (
            with(&|s| s.control = ControlTiming::Sampled { rate_hz: 0.0 }),
            "control.rate_hz",
            0.0,
        ),
        (with(&|s| s.s_stop = f64::NAN), "s_stop", f64::NAN),
        (
            with(&|s| {
                s.integrator = Integrator::DormandPrince {
                    rtol: 1e-8,
                    atol: 1e-10,
                    max_step_s: 1e-3,
                    first_step_s: 0.0,
                    min_step_s: 1e-12,
                }
            }),
            "integrator.first_step_s",
            0.0,
        ),
        (
            with(&|s| {
                s.integrator = Integrator::DormandPrince {
                    rtol: 1e-8,
                    atol: 1e-10,
                    max_step_s: 1e-3,
                    first_step_s: 1e-4,
                    min_step_s: 2e-3,
                }
            }),
            "integrator.min_step_s",
            2e-3,
        ),
    ];
    for (settings, want_field, want_value) in cases {
        match build(settings) {
            Err(e @ SimError::InvalidSettings { field, value, .. }) => {
                assert_eq!(field, want_field, "{e}");
                assert!(
                    value.to_bits() == want_value.to_bits(),
                    "{want_field}: value {value} in {e}"
                );
                let msg = e.to_string();
                assert!(msg.contains(want_field), "{msg}");
            }
            Err(other) => panic!("{want_field}: another error: {other:?}"),
            Ok(_) => panic!("{want_field} = {want_value}: built"),
        }
    }
}

/// Dormand–Prince's first and smallest steps are the settings' own. A first step of 1e-7 s
/// (the default is 1e-4 s) changes the steps taken but not the trajectory beyond the
/// tolerance; a smallest step of 1e-3 s, with tolerances that ask for a smaller step, stops
/// the run with `StepSizeTooSmall` below that step, where the default (1e-12 s) lets it
/// complete.
#[test]
fn dormand_prince_takes_its_first_and_smallest_steps_from_the_settings() {
    use rrr3::sim::{Integrator, Simulation};
    let run = |first_step_s: f64, min_step_s: f64, rtol: f64| {
        let sc = Scenario::paper();
        let mut settings = sc.settings();
        settings.duration_s = 0.2;
        settings.integrator = Integrator::DormandPrince {
            rtol,
            atol: rtol * 1e-2,
            max_step_s: 1e-2,
            first_step_s,
            min_step_s,
        };
        Simulation::builder(
            rrr3::dynamics::Model::paper(),
            sc.controller(),
            rrr3::control::Reference::paper_circle(),
            rrr3::geometry::WorkingMode::PAPER,
            rrr3::reference::PAPER_START_POSE,
        )
        .settings(settings)
        .build()
        .expect("the settings are valid")
        .run()
    };
    let default = run(1e-4, 1e-12, 1e-8);
    let tiny_first = run(1e-7, 1e-12, 1e-8);
    assert!(default.stop.is_completed(), "{:?}", default.stop);
    assert!(tiny_first.stop.is_completed(), "{:?}", tiny_first.stop);
    assert_ne!(
        (default.steps, default.evaluations),
        (tiny_first.steps, tiny_first.evaluations),
        "the first step is used"
    );
    let (a, b) = (
        default.records.last().expect("a record"),
        tiny_first.records.last().expect("a record"),
    );
    assert_eq!(a.t_s, b.t_s, "both end on the output grid's last point");
    for i in 0..3 {
        // Two runs at rtol 1e-8 over 0.2 s: their ends agree far inside 1e-6 rad.
        let (ta, tb) = (a.config.theta[i], b.config.theta[i]);
        assert!((ta - tb).abs() < 1e-6, "θ{i}: {ta} against {tb}");
    }
    // A first step of 10 ms at rtol 1e-13 is rejected, and the step it asks for next is
    // below a smallest step of 1 ms.
    let coarse = run(1e-2, 1e-3, 1e-13);
    assert!(run(1e-2, 1e-12, 1e-13).stop.is_completed());
    match coarse.stop {
        StopReason::StepSizeTooSmall { h_s, .. } => assert!(h_s < 1e-3, "h = {h_s}"),
        other => panic!("expected StepSizeTooSmall, got {other:?}"),
    }
}

/// Steps of the step check: well below the runner's `FRESH_TRIG_EVERY` (256), where the run
/// calls `sin_cos` afresh and [`rrr3::sim::Simulation::step`] does not.
const STEP_CHECK_STEPS: usize = 40;

/// [`rrr3::sim::Simulation::step`], the RK4 step that `benches/sim.rs` times, is the run's own:
/// chained from the run's first stage, alternating two stages as the run does, it gives every
/// record of [`rrr3::sim::Simulation::run`] bit for bit (θ, θ̇, the passive angles, W). The
/// step is a power of two, 2⁻¹³ s, so that `t + dt` (what `step` adds) and `(k + 1)·dt` (what
/// the run multiplies) are the same number.
#[test]
fn the_public_step_is_the_runs_step_bit_for_bit() {
    let mut sc = Scenario::paper();
    let dt = 1.0 / 8192.0;
    sc.integrator.dt_s = dt;
    sc.integrator.output_interval_s = dt;
    sc.run.duration_s = STEP_CHECK_STEPS as f64 * dt;
    let sim = sc
        .build(Path::new("."))
        .expect("the paper's scenario builds");
    let run = sim.run();
    assert_eq!(run.stop, StopReason::Completed);
    assert_eq!(
        run.records.len(),
        STEP_CHECK_STEPS + 1,
        "every step recorded"
    );
    let (q0, td0) = (sim.start(), sim.theta_dot0());
    let mut y = rrr3::sim::State::from_column_slice(&[
        q0.theta[0],
        q0.theta[1],
        q0.theta[2],
        td0[0],
        td0[1],
        td0[2],
        0.0,
    ]);
    let kin0 = rrr3::velocity::Kinematics::new(sim.model().manipulator(), q0).expect("regular");
    let mut cur = sim.evaluate(0.0, &y, &kin0).expect("regular start");
    let mut next = cur.clone();
    for (k, rec) in run.records.iter().enumerate().skip(1) {
        let t = (k - 1) as f64 * dt;
        y = sim
            .step(t, dt, &y, &cur, &mut next)
            .expect("a regular step");
        std::mem::swap(&mut cur, &mut next);
        assert_eq!(rec.t_s, t + dt, "step {k}");
        assert_eq!(
            rec.config.theta.as_slice(),
            &y.as_slice()[0..3],
            "θ, step {k}"
        );
        assert_eq!(rec.theta_dot.as_slice(), &y.as_slice()[3..6], "θ̇, step {k}");
        assert_eq!(rec.work_j, y[6], "W, step {k}");
    }
}
