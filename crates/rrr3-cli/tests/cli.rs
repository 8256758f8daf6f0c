//! Tests of the `rrr3` command as a user runs it: `ik`, `fk`, `init` and `run`, their JSON
//! and files, negative numbers after flags, and bad input (exit code 2, one line on stderr,
//! never a panic).

use std::path::Path;

use rrr3_geometry::{Manipulator, Pose, WorkingMode, inverse_kinematics};
use rrr3_sim::{CSV_COLUMNS, Scenario};
use serde_json::Value;

/// Two evaluations of one closed form (the CLI's and this test's) differ by rounding only, and
/// the numbers pass through JSON (written shortest-round-trip; serde_json's default parser may
/// be off by an ulp): a few ulps of quantities of order 1.
const ROUNDING: f64 = 1e-12;

/// The paper's start pose, as the CLI takes it.
const START_POSE: &str = "0.23,0.2,0";

fn f64_at(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} is a number in {v}"))
}

fn vec_at(v: &Value, key: &str) -> Vec<f64> {
    v[key]
        .as_array()
        .unwrap_or_else(|| panic!("{key} is an array in {v}"))
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

mod common;
use common::{TempDir, rrr3, stdout_json};

fn paper_ik() -> rrr3_geometry::Configuration {
    let pose = Pose {
        x_m: 0.23,
        y_m: 0.2,
        alpha_rad: 0.0,
    };
    inverse_kinematics(&Manipulator::paper(), &pose, WorkingMode::PAPER).expect("reachable")
}

// ---------------------------------------------------------------------------------------------
// ik and fk.

#[test]
fn ik_json_has_the_documented_fields() {
    let v = stdout_json(&rrr3(&["ik", "--pose", START_POSE, "--json"]));
    let q = paper_ik();
    let theta = vec_at(&v, "theta_rad");
    let phi = vec_at(&v, "phi_rad");
    assert_eq!(theta.len(), 3);
    assert_eq!(phi.len(), 3);
    for i in 0..3 {
        assert!((theta[i] - q.theta[i]).abs() <= ROUNDING, "θ{}", i + 1);
        assert!((phi[i] - q.phi[i]).abs() <= ROUNDING, "φ{}", i + 1);
    }
    assert!(f64_at(&v, "alpha_rad").abs() <= ROUNDING);
    assert_eq!(v["modes"], "+-+", "the paper preset's working mode");
    // det Jηφ = −a·r³·S (docs/model.md §4.1, eq. 36).
    let s = f64_at(&v, "s");
    let det = f64_at(&v, "det_j_eta_phi");
    let (a, r) = (0.135, 1.0 / 6.0);
    let expected = -a * r * r * r * s;
    assert!(
        (det - expected).abs() <= ROUNDING * expected.abs(),
        "det {det:e} vs −a r³ S = {expected:e}"
    );
    assert!(
        s.abs() > 1.0,
        "the start is far from the singularity (S = {s})"
    );
}

#[test]
fn ik_all_modes_gives_eight_distinct_solutions() {
    let v = stdout_json(&rrr3(&[
        "ik", "--pose", START_POSE, "--mode", "all", "--json",
    ]));
    let items = v.as_array().expect("an array");
    assert_eq!(items.len(), 8);
    let mut modes: Vec<&str> = items
        .iter()
        .map(|x| x["modes"].as_str().expect("modes"))
        .collect();
    modes.sort_unstable();
    modes.dedup();
    assert_eq!(modes.len(), 8, "{modes:?}");
    for x in items {
        assert_eq!(vec_at(x, "theta_rad").len(), 3);
    }
}

#[test]
fn fk_of_the_ik_angles_has_two_assembly_modes_one_of_them_the_ik_pose() {
    let q = paper_ik();
    let theta = format!("{},{},{}", q.theta[0], q.theta[1], q.theta[2]);
    let v = stdout_json(&rrr3(&["fk", "--theta", &theta, "--json"]));
    let sols = v["solutions"].as_array().expect("solutions");
    // docs/model.md §2.3: at the paper's start pose there are exactly two real assembly modes.
    assert_eq!(sols.len(), 2, "{v}");
    let matching: Vec<&Value> = sols
        .iter()
        .filter(|s| {
            let phi = vec_at(s, "phi_rad");
            // FK polishes by Newton to |η| ≤ 1e-13 m; angles agree to ~1e-12 rad.
            (0..3).all(|i| (phi[i] - q.phi[i]).abs() < 1e-9)
                && (f64_at(s, "alpha_rad") - q.alpha).abs() < 1e-9
        })
        .collect();
    assert_eq!(matching.len(), 1, "exactly one solution is the IK's: {v}");
    let m = matching[0];
    assert!((f64_at(m, "x_m") - 0.23).abs() < 1e-9 && (f64_at(m, "y_m") - 0.2).abs() < 1e-9);
    assert_eq!(m["modes"], "+-+");
}

#[test]
fn negative_numbers_after_flags_are_values() {
    let v = stdout_json(&rrr3(&["fk", "--theta", "-0.5,1.2,3", "--json"]));
    assert_eq!(vec_at(&v, "theta_rad"), [-0.5, 1.2, 3.0]);
    let v = stdout_json(&rrr3(&["ik", "--pose", "0.2,0.2,-0.3", "--json"]));
    assert!((f64_at(&v, "alpha_rad") + 0.3).abs() <= ROUNDING);
    assert_eq!(f64_at(&v, "x_m"), 0.2);
}

#[test]
fn bad_input_exits_2_with_one_line_and_no_panic() {
    let cases: &[(&str, &[&str])] = &[
        ("unparsable number", &["ik", "--pose", "0.2,abc,0"]),
        ("two numbers", &["fk", "--theta", "1,2"]),
        ("non-finite number", &["ik", "--pose", "nan,0.2,0"]),
        ("unreachable pose", &["ik", "--pose", "1.0,1.0,0", "--json"]),
        (
            "unreachable pose, all modes",
            &["ik", "--pose", "1.0,1.0,0", "--mode", "all"],
        ),
        (
            "bad mode string",
            &["ik", "--pose", START_POSE, "--mode", "+x+"],
        ),
        (
            "missing config file",
            &[
                "fk",
                "--theta",
                "0,1,2",
                "--config",
                "/nonexistent/rrr3.toml",
            ],
        ),
    ];
    for (case, args) in cases {
        let out = rrr3(args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{case}: exit code; stderr {stderr}"
        );
        assert_eq!(
            stderr.trim_end().lines().count(),
            1,
            "{case}: one line: {stderr:?}"
        );
        assert!(stderr.starts_with("rrr3: error: "), "{case}: {stderr:?}");
        assert!(!stderr.contains("panicked"), "{case}: {stderr:?}");
        assert!(out.stdout.is_empty(), "{case}: nothing on stdout");
    }
}

// ---------------------------------------------------------------------------------------------
// init and run.

/// `--no-plots` if this build's `run` has it (plots are not what these tests check, and
/// skipping them keeps the tests fast).
fn no_plots() -> Vec<&'static str> {
    let help = rrr3(&["run", "--help"]);
    if String::from_utf8_lossy(&help.stdout).contains("--no-plots") {
        vec!["--no-plots"]
    } else {
        Vec::new()
    }
}

/// The fields `summary.json` documents, with their JSON kinds.
const SUMMARY_NUMBERS: &[&str] = &[
    "t_end_s",
    "alpha_min_rad",
    "alpha_max_rad",
    "s_min_abs",
    "t_s_min_abs_s",
    "e_max_m",
    "loop_residual_max",
    "energy_residual_j",
    "wall_time_s",
    "e_rms_m",
    "e_est_max_m",
];
const SUMMARY_TRIPLES: &[&str] = &["tau_min_nm", "tau_max_nm", "saturated_time_s"];

fn read_summary(dir: &Path) -> Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).expect("summary.json");
    let v: Value = serde_json::from_str(&text).expect("summary.json is JSON");
    for key in SUMMARY_NUMBERS {
        assert!(f64_at(&v, key).is_finite(), "{key}");
    }
    for key in SUMMARY_TRIPLES {
        let t = vec_at(&v, key);
        assert!(
            t.len() == 3 && t.iter().all(|x| x.is_finite()),
            "{key}: {t:?}"
        );
    }
    assert!(v["status"].is_string() && v["stop_reason"].is_string());
    assert!(v["scenario"].is_object(), "the scenario that ran");
    v
}

/// Header and rows of `timeseries.csv`, every field a finite number.
fn read_timeseries(dir: &Path) -> (String, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(dir.join("timeseries.csv")).expect("timeseries.csv");
    let mut lines = text.lines();
    let header = lines.next().expect("header").to_string();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            l.split(',')
                .map(|f| f.parse::<f64>().expect("a number"))
                .collect()
        })
        .collect();
    for row in &rows {
        assert_eq!(row.len(), CSV_COLUMNS.len());
        assert!(row.iter().all(|x| x.is_finite()), "{row:?}");
    }
    (header, rows)
}

#[test]
fn init_then_run_writes_the_documented_files() {
    let dir = TempDir::new("init-run");
    let file = dir.path().join("scenario.toml");
    let file_s = file.to_str().expect("utf-8 path");
    let out = rrr3(&["init", file_s]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        Scenario::from_file(&file).expect("parses"),
        Scenario::paper(),
        "init writes the paper's scenario"
    );
    // A second init does not overwrite.
    let again = rrr3(&["init", file_s]);
    assert_eq!(again.status.code(), Some(2));

    let out_dir = dir.path().join("out");
    let out_s = out_dir.to_str().expect("utf-8 path");
    let mut args = vec![
        "run",
        "--config",
        file_s,
        "--duration",
        "0.05",
        "--out",
        out_s,
        "--quiet",
    ];
    args.extend(no_plots());
    let out = rrr3(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(!String::from_utf8_lossy(&out.stderr).contains("panicked"));

    let (header, rows) = read_timeseries(&out_dir);
    let columns: Vec<&str> = header.split(',').collect();
    assert_eq!(
        columns, CSV_COLUMNS,
        "header: exactly the columns, in order"
    );
    // RK4 at 1e-4 s for 0.05 s, written on the 1 ms output grid: t = 0 and 50 rows.
    assert_eq!(rows.len(), 51);
    assert!((rows[50][0] - 0.05).abs() < 1e-12);

    let v = read_summary(&out_dir);
    assert_eq!(v["status"], "completed");
    assert_eq!(v["stop_reason"], "completed");
    assert!((f64_at(&v, "t_end_s") - 0.05).abs() < 1e-12);
    assert!(
        f64_at(&v, "s_min_abs") > 1.0,
        "the first 50 ms stay near S = 1.23"
    );
    assert!(f64_at(&v, "e_max_m") < 1e-6);
    assert!(f64_at(&v, "loop_residual_max") <= 1e-12);
    let tmin = vec_at(&v, "tau_min_nm");
    let tmax = vec_at(&v, "tau_max_nm");
    assert!((0..3).all(|j| tmin[j] <= tmax[j]));
    assert_eq!(v["scenario"]["controller"]["kp"], 1000.0);
    assert_eq!(
        v["scenario"]["run"]["duration_s"], 0.05,
        "the scenario as it ran"
    );
}

#[test]
fn a_failed_run_exits_non_zero_and_still_writes_both_files() {
    let dir = TempDir::new("k0");
    let out_s = dir.path().to_str().expect("utf-8 path");
    let mut args = vec!["run", "--k", "0", "--out", out_s, "--quiet"];
    args.extend(no_plots());
    let out = rrr3(&args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "a failed run: {stderr}");
    assert!(!stderr.contains("panicked"));

    let v = read_summary(dir.path());
    assert_eq!(v["status"], "failed");
    assert_eq!(v["stop_reason"], "singularity");
    let t_end = f64_at(&v, "t_end_s");
    assert!(
        t_end > 0.0 && t_end < std::f64::consts::TAU * 0.07 / 0.2,
        "t_end = {t_end}"
    );
    let (_, rows) = read_timeseries(dir.path());
    // The 1 ms output grid up to the stop, and the last step reached.
    let off_grid = usize::from((t_end / 1e-3 - (t_end / 1e-3).round()).abs() > 1e-6);
    assert_eq!(
        rows.len(),
        (t_end / 1e-3).floor() as usize + 1 + off_grid,
        "the grid up to the stop"
    );
    // The CSV writes 12 significant digits, the JSON the shortest round-trip form.
    assert!((rows.last().expect("rows")[0] - t_end).abs() <= 1e-12);
}

#[test]
fn corridor_json_contract_exit_codes_and_files() {
    // The paper's circle: a corridor exists (exit 0); the JSON carries the contract fields.
    let dir = TempDir::new("corridor");
    let out = rrr3(&[
        "corridor",
        "--json",
        "--max-turn-rad-per-m",
        "28.571428571428573",
        "--out",
        dir.0.to_str().unwrap(),
        "--png-only",
    ]);
    let v = stdout_json(&out);
    assert_eq!(v["feasible"], Value::Bool(true));
    let margin = f64_at(&v, "margin");
    // The target (an independent implementation): 0.637 ± 0.005, and 0.629 at α = 0.
    assert!((margin - 0.637).abs() <= 0.005, "{margin}");
    assert!((f64_at(&v, "fixed_orientation_min_abs_s") - 0.629).abs() <= 0.005);
    // 400 path samples; the cell sized from ρ (w = 4 cells of ρΔs/4, one periodic turn).
    let grid = vec_at(&v, "grid");
    assert_eq!(grid[0], 400.0);
    assert_eq!(v["periodic"], Value::Bool(true));
    assert!((grid[1] * f64_at(&v, "alpha_step_rad") - std::f64::consts::TAU).abs() < 1e-9);
    assert_eq!(v["converged"], Value::Bool(true));
    assert!((f64_at(&v, "max_turn_rad_per_m") - 2.0 / 0.07).abs() < ROUNDING);
    let eff = f64_at(&v, "effective_max_turn_rad_per_m");
    assert!((0.98 * 2.0 / 0.07..=2.0 / 0.07).contains(&eff), "{eff}");
    for k in ["s_m", "t_s", "x_m", "y_m", "alpha_rad"] {
        assert!(v["bottleneck"][k].is_f64(), "bottleneck.{k}");
    }
    // corridor.csv: one row per path sample, the contract's columns, |S| ≥ m* everywhere.
    let csv = std::fs::read_to_string(dir.0.join("corridor.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("s_m,t_s,x_m,y_m,alpha_rad,abs_s"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 400);
    assert!(rows.iter().all(|r| r[5] >= margin - 1e-15));
    assert!(dir.0.join("corridor.png").exists());

    // An out-of-reach line: no corridor (exit 1), and the output says where it is blocked.
    let sc = dir.0.join("line.toml");
    std::fs::write(
        &sc,
        "[path]\nkind = \"line\"\nfrom_m = [0.23, 0.20]\nto_m = [0.23, 0.90]\n",
    )
    .unwrap();
    let out = rrr3(&["corridor", "--json", "--config", sc.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["feasible"], Value::Bool(false));
    assert_eq!(f64_at(&v, "margin"), 0.0);
    let s = v["bottleneck"]["s_m"].as_f64().unwrap();
    assert!(s > 0.0 && s < 0.7, "{s}");

    // Bad input: exit 2 and the key named.
    let out = rrr3(&["corridor", "--max-turn-rad-per-m", "-1"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("corridor.max_turn_rad_per_m"), "{err}");
}

#[test]
fn run_accepts_the_new_controllers() {
    for c in ["servo", "barrier", "planned"] {
        let dir = TempDir::new(c);
        let out = rrr3(&[
            "run",
            "--controller",
            c,
            "--no-plots",
            "--dt",
            "0.0005",
            "--out",
            dir.0.to_str().unwrap(),
        ]);
        assert!(
            out.status.success(),
            "{c}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let s: Value =
            serde_json::from_str(&std::fs::read_to_string(dir.0.join("summary.json")).unwrap())
                .unwrap();
        assert_eq!(s["status"], Value::String("completed".into()), "{c}");
        assert_eq!(s["scenario"]["controller"]["kind"], Value::String(c.into()));
    }
}

/// `min |S|` by IK (the geometry layer alone, not the corridor's kernel) along the paper's
/// circle, at `n` points, for the orientation profile `alpha(s)`; 0 where a pose is out of
/// reach or S changes sign.
fn min_abs_s_along_the_paper_circle(n: usize, alpha: impl Fn(f64) -> f64) -> f64 {
    let m = Manipulator::paper();
    let (cx, cy, r) = (0.23 + 0.07, 0.20, 0.07);
    let len = std::f64::consts::TAU * r;
    let mut worst = f64::INFINITY;
    for k in 0..n {
        let s = len * k as f64 / (n - 1) as f64;
        // clockwise from the leftmost point
        let th = std::f64::consts::PI - s / r;
        let pose = Pose {
            x_m: cx + r * th.cos(),
            y_m: cy + r * th.sin(),
            alpha_rad: alpha(s),
        };
        let v = inverse_kinematics(&m, &pose, WorkingMode::PAPER)
            .map(|q| rrr3_geometry::closure::singularity_s(&rrr3_geometry::Trig::new(&q)))
            .map_or(0.0, |s| if s > 0.0 { s } else { 0.0 });
        worst = worst.min(v);
    }
    worst
}

#[test]
fn a_slow_turn_is_honoured_and_beats_the_fixed_orientation() {
    // At ρ = 3 rad/m the old grid moved 0 cells per sample and answered the fixed-orientation
    // margin. Now the bound applied is within 2 % of 3 and the margin is above it.
    let out = rrr3(&["corridor", "--json", "--max-turn-rad-per-m", "3"]);
    assert_eq!(out.status.code(), Some(0));
    let v = stdout_json(&out);
    let eff = f64_at(&v, "effective_max_turn_rad_per_m");
    assert!((0.98 * 3.0..=3.0).contains(&eff), "{eff}");
    let margin = f64_at(&v, "margin");
    let fixed = f64_at(&v, "fixed_orientation_min_abs_s");
    // An independent brute force over a family of admissible profiles (turn at ρ = 3 to a,
    // hold, turn back at ρ to b from s_d, hold), by IK alone: the best of them beats α held
    // at 0, so a slow turn does help here, and the corridor finds at least as much.
    let rho = 3.0;
    let mut best = f64::NEG_INFINITY;
    for ia in -10..=10 {
        let a = 0.02 * ia as f64;
        for isd in 0..=10 {
            let s_d = 0.04 * isd as f64;
            for ib in -4..=4 {
                let b = 0.05 * ib as f64;
                let profile = |s: f64| {
                    let up = (rho * s).min(a.abs()) * a.signum();
                    if s <= s_d {
                        up
                    } else {
                        let at = (rho * s_d).min(a.abs()) * a.signum();
                        let turn = rho * (s - s_d);
                        at + (b - at).clamp(-turn, turn)
                    }
                };
                best = best.max(min_abs_s_along_the_paper_circle(400, profile));
            }
        }
    }
    let held = min_abs_s_along_the_paper_circle(400, |_| 0.0);
    assert!((held - fixed).abs() < 1e-3, "{held} vs {fixed}");
    assert!(best > fixed + 0.002, "brute force {best} vs fixed {fixed}");
    assert!(margin > fixed + 0.002, "corridor {margin} vs fixed {fixed}");
    assert!(
        margin >= best - 0.002,
        "corridor {margin} vs brute force {best}"
    );
}
