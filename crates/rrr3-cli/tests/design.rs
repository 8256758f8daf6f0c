//! Tests of `rrr3 design` as a user runs it: the search against a brute-force grid, the same
//! seed giving the same result, bad variables and bounds (exit 2 naming the key), `best.toml`
//! read back by `rrr3 corridor` and `rrr3 run`, and a task no design can reach (exit 1).
//!
//! Every test uses a coarse corridor grid (`--set corridor.path_samples=…`) and a small
//! budget; the brute force uses the same grid through the same scenario parser.

use std::path::Path;
use std::process::Output;

use rrr3_sim::Scenario;
use serde_json::Value;

mod common;
use common::{TempDir, rrr3, stdout_json};

/// The coarse corridor grid of these tests: path samples × orientation samples per turn.
const PATH_SAMPLES: usize = 60;
const ALPHA_SAMPLES: usize = 144;

fn coarse() -> Vec<String> {
    vec![
        "--set".into(),
        format!("corridor.path_samples={PATH_SAMPLES}"),
        "--set".into(),
        format!("corridor.alpha_samples={ALPHA_SAMPLES}"),
    ]
}

fn design(args: &[&str]) -> Output {
    let mut all: Vec<String> = vec!["design".into()];
    all.extend(coarse());
    all.extend(args.iter().map(|s| s.to_string()));
    let refs: Vec<&str> = all.iter().map(String::as_str).collect();
    rrr3(&refs)
}

fn s(p: &Path) -> &str {
    p.to_str().expect("UTF-8 temp path")
}

/// The 2-variable problem of the paper's circle: platform side a and passive length r,
/// each within ±30 % of the paper's.
const A_BOUNDS: (f64, f64) = (0.0945, 0.1755);
const R_BOUNDS: (f64, f64) = (0.116_666_666_666_666_67, 0.216_666_666_666_666_67);

/// The brute-force best margin of an `n × n` grid over the bounds, each point through the
/// scenario parser with the tests' corridor grid.
fn brute_force(n: usize) -> f64 {
    let base = Scenario::paper()
        .with_edits(&[
            (
                "corridor.path_samples",
                Some(toml::Value::Integer(PATH_SAMPLES as i64)),
            ),
            (
                "corridor.alpha_samples",
                Some(toml::Value::Integer(ALPHA_SAMPLES as i64)),
            ),
        ])
        .expect("valid");
    let at = |i: usize, (lo, hi): (f64, f64)| lo + (hi - lo) * i as f64 / (n - 1) as f64;
    let margin = |k: usize| -> f64 {
        let (a, r) = (at(k / n, A_BOUNDS), at(k % n, R_BOUNDS));
        let sc = base
            .with_edits(&[
                ("manipulator.platform_side_m", Some(toml::Value::Float(a))),
                (
                    "manipulator.passive_length_m",
                    Some(toml::Value::try_from([r, r, r]).expect("array")),
                ),
            ])
            .expect("in range");
        match sc.corridor(Path::new(".")) {
            Ok(c) if c.feasible() => c.margin(),
            _ => 0.0,
        }
    };
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|t| {
                scope.spawn(move || (t..n * n).step_by(threads).map(margin).fold(0.0, f64::max))
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("no panic"))
            .fold(0.0, f64::max)
    })
}

#[test]
fn the_search_finds_the_brute_force_best_within_400_designs() {
    let grid_best = brute_force(41);
    let out = design(&[
        "--vary",
        &format!("manipulator.platform_side_m={}:{}", A_BOUNDS.0, A_BOUNDS.1),
        "--vary",
        &format!("manipulator.passive_length_m={}:{}", R_BOUNDS.0, R_BOUNDS.1),
        "--budget",
        "400",
        "--seed",
        "7",
        "--json",
    ]);
    let v = stdout_json(&out);
    let best = v["best"]["margin"].as_f64().expect("a best design");
    assert!(v["evaluations"].as_u64().expect("count") <= 400);
    assert!(
        best >= 0.99 * grid_best,
        "search {best} < 0.99 × grid {grid_best}"
    );
    // The baseline is the paper's robot on the same grid, which the optimum beats.
    let baseline = v["baseline"]["margin"].as_f64().expect("baseline");
    assert!(best > baseline, "{best} <= {baseline}");
    eprintln!("search best {best}, 41 × 41 grid best {grid_best}, paper {baseline}");
}

#[test]
fn the_same_seed_gives_the_same_result_and_the_front_is_non_dominated() {
    let args = [
        "--vary",
        "manipulator.platform_side_m=0.1:0.17",
        "--vary",
        "manipulator.base_side_m=0.45:0.6",
        "--objective",
        "size",
        "--budget",
        "24",
        "--particles",
        "8",
        "--seed",
        "3",
        "--json",
    ];
    let a = design(&args);
    let b = design(&args);
    assert_eq!(a.stdout, b.stdout, "same seed, different output");
    let v = stdout_json(&a);
    assert_eq!(v["seed"], 3);
    assert_eq!(v["evaluations"], 24);
    let mut other = args.to_vec();
    other[11] = "4";
    let c = stdout_json(&design(&other));
    assert_ne!(v["pareto"], c["pareto"], "another seed, the same designs");
    let front = v["pareto"].as_array().expect("pareto");
    assert!(!front.is_empty());
    let key = |e: &Value| {
        (
            e["margin"].as_f64().expect("margin"),
            e["size_m"].as_f64().expect("size"),
        )
    };
    for e in front {
        let (m, s) = key(e);
        assert!(m > 0.0);
        for f in front {
            let (m2, s2) = key(f);
            assert!(
                !((m2 >= m && s2 <= s) && (m2 > m || s2 < s)),
                "{e} is dominated by {f}"
            );
        }
        // The footprint of an equilateral base is its side.
        let side = e["values"]["manipulator.base_side_m"].as_f64().expect("b");
        assert!((s - side).abs() < 1e-12, "{s} vs {side}");
    }
}

#[test]
fn bad_keys_and_bounds_are_exit_2_naming_the_key() {
    for (vary, named) in [
        (
            "manipulator.platform_sid_m=0.1:0.2",
            "manipulator.platform_sid_m",
        ),
        (
            "manipulator.platform_side_m=0.2:0.1",
            "manipulator.platform_side_m",
        ),
        (
            "manipulator.platform_side_m=0.1:x",
            "manipulator.platform_side_m",
        ),
        (
            "manipulator.platform_side_m=-0.1:0.2",
            "manipulator.platform_side_m",
        ),
        (
            "manipulator.passive_length_m=0.0:0.2",
            "manipulator.passive_length_m",
        ),
        ("manipulator.working_mode=0:1", "manipulator.working_mode"),
        (
            "manipulator.base_centre_m[5]=0:1",
            "manipulator.base_centre_m",
        ),
    ] {
        let out = design(&["--vary", vary, "--budget", "2"]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{vary}: {err}");
        assert!(err.contains(named), "{vary}: {err}");
    }
}

#[test]
fn best_toml_is_a_scenario_that_corridor_and_run_accept_with_the_same_margin() {
    let dir = TempDir::new("design-best");
    let out = design(&[
        "--vary",
        "manipulator.base_side_m=0.45:0.6",
        "--vary",
        "manipulator.active_length_m=0.2:0.3",
        "--set",
        "run.duration_s=0.01",
        "--budget",
        "12",
        "--particles",
        "6",
        "--json",
        "--no-plots",
        "--out",
        s(dir.path()),
    ]);
    let v = stdout_json(&out);
    let margin = v["best"]["margin"].as_f64().expect("best");
    let best = dir.join("best.toml");
    let c = rrr3(&["corridor", "--config", s(&best), "--json"]);
    let c = stdout_json(&c);
    let again = c["margin"].as_f64().expect("margin");
    assert!((again - margin).abs() <= 1e-9, "{again} vs {margin}");
    let sc = Scenario::from_file(&best).expect("best.toml parses");
    let b = sc.base_pivots().expect("base");
    let side = (b[1][0] - b[0][0]).hypot(b[1][1] - b[0][1]);
    let want = v["best"]["values"]["manipulator.base_side_m"]
        .as_f64()
        .expect("b");
    assert!((side - want).abs() < 1e-12);
    let l = v["best"]["values"]["manipulator.active_length_m"]
        .as_f64()
        .expect("l");
    assert_eq!(sc.manipulator.active_length_m, [l; 3]);
    let run_dir = dir.join("run");
    let r = rrr3(&[
        "run",
        "--config",
        s(&best),
        "--out",
        s(&run_dir),
        "--no-plots",
    ]);
    assert!(
        r.status.success(),
        "rrr3 run: {}",
        String::from_utf8_lossy(&r.stderr)
    );
    for f in ["evaluations.csv", "pareto.csv", "design.json"] {
        assert!(dir.join(f).is_file(), "{f}");
    }
    let rows = std::fs::read_to_string(dir.join("evaluations.csv")).expect("csv");
    assert_eq!(rows.lines().count(), 1 + 12);
}

#[test]
fn a_task_no_design_can_reach_is_exit_1_naming_it() {
    let dir = TempDir::new("design-far");
    let far = dir.join("far.toml");
    std::fs::write(
        &far,
        "name = \"far-circle\"\n[path]\nkind = \"circle\"\ncentre_m = [2.0, 2.0]\nradius_m = 0.07\n",
    )
    .expect("write");
    let out = design(&[
        "--config",
        s(&far),
        "--vary",
        "manipulator.platform_side_m=0.1:0.17",
        "--budget",
        "4",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("far-circle"), "{err}");
    assert!(err.contains("no design"), "{err}");
}

#[test]
fn max_extent_m_scores_wider_designs_zero() {
    // The base side is the footprint of an equilateral base: sides above 0.5 m are refused.
    let out = design(&[
        "--vary",
        "manipulator.base_side_m=0.4:0.6",
        "--max-extent-m",
        "0.5",
        "--objective",
        "size",
        "--budget",
        "16",
        "--particles",
        "8",
        "--json",
    ]);
    let v = stdout_json(&out);
    let best = &v["best"];
    assert!(best["size_m"].as_f64().expect("size") <= 0.5, "{best}");
    let front = v["pareto"].as_array().expect("pareto");
    assert!(!front.is_empty());
    for e in front {
        assert!(e["size_m"].as_f64().expect("size") <= 0.5, "{e}");
    }
    let bad = design(&[
        "--vary",
        "manipulator.base_side_m=0.4:0.6",
        "--max-extent-m=-1",
        "--budget",
        "2",
    ]);
    let err = String::from_utf8_lossy(&bad.stderr);
    assert_eq!(bad.status.code(), Some(2), "{err}");
    assert!(err.contains("max_extent_m"), "{err}");
}

#[test]
fn max_extent_m_below_every_design_is_exit_1() {
    let out = design(&[
        "--vary",
        "manipulator.base_side_m=0.4:0.6",
        "--max-extent-m",
        "0.3",
        "--budget",
        "4",
        "--json",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let v: Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert!(v["best"].is_null(), "{v}");
    assert_eq!(v["evaluations"], 4);
}

/// Ctrl-C during a search: exit 130, and the JSON and the files hold every design finished
/// before it, with the best of them.
#[test]
fn ctrl_c_keeps_the_best_found_so_far() {
    use std::io::{BufRead as _, BufReader, Read as _};
    use std::process::{Command, Stdio};
    let dir = TempDir::new("design-sigint");
    let mut child = Command::new(env!("CARGO_BIN_EXE_rrr3"))
        .args([
            "design",
            "--vary",
            "manipulator.platform_side_m=0.1:0.17",
            "--budget",
            "100000",
            "--threads",
            "1",
            "--json",
            "--no-plots",
            "--out",
            s(dir.path()),
        ])
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn rrr3");
    let mut stderr = BufReader::new(child.stderr.take().expect("stderr"));
    let mut first = String::new();
    stderr.read_line(&mut first).expect("stderr line");
    assert!(first.contains("design over"), "{first}");
    // The search has started; about a second of designs (each a few ms).
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let st = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill");
    assert!(st.success());
    let mut out = String::new();
    child
        .stdout
        .take()
        .expect("stdout")
        .read_to_string(&mut out)
        .expect("read");
    let mut rest = String::new();
    stderr.read_to_string(&mut rest).expect("read");
    let st = child.wait().expect("wait");
    assert_eq!(st.code(), Some(130), "{rest}");
    assert!(rest.contains("interrupted after"), "{rest}");
    let v: Value = serde_json::from_str(&out).expect("JSON");
    assert_eq!(v["interrupted"], true);
    let n = v["evaluations"].as_u64().expect("n");
    assert!(n > 0 && n < 100_000, "{n}");
    assert!(v["best"]["margin"].as_f64().expect("best") > 0.0);
    let rows = std::fs::read_to_string(dir.join("evaluations.csv")).expect("csv");
    assert_eq!(rows.lines().count() as u64, 1 + n);
    assert!(dir.join("best.toml").is_file());
}
