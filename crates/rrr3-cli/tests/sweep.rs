//! Tests of `rrr3 sweep` as a user runs it: a grid over two keys, bad keys, values and
//! ranges (exit 2 naming the key), shards merged back into the unsharded sweep, the
//! table, and the figures.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

fn rrr3(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rrr3"))
        .args(args)
        .output()
        .expect("run rrr3")
}

fn ok(out: &Output) {
    assert!(
        out.status.success(),
        "exit {:?}, stderr: {}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
}

mod common;
use common::TempDir;

fn s(p: &Path) -> &str {
    p.to_str().expect("UTF-8 temp path")
}

fn rows(dir: &Path) -> Vec<serde_json::Map<String, Value>> {
    let v: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("sweep.json")).expect("read"))
            .expect("sweep.json is JSON");
    v["rows"]
        .as_array()
        .expect("rows")
        .iter()
        .map(|r| r.as_object().expect("row object").clone())
        .collect()
}

/// The cells of one CSV line (RFC 4180 quoting, no line breaks inside cells).
fn csv_cells(line: &str) -> Vec<String> {
    let mut cells = vec![String::new()];
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '"' if quoted && chars.peek() == Some(&'"') => {
                chars.next();
                cells.last_mut().expect("a cell").push('"');
            }
            '"' => quoted = !quoted,
            ',' if !quoted => cells.push(String::new()),
            c => cells.last_mut().expect("a cell").push(c),
        }
    }
    cells
}

/// `sweep.csv` as its header and rows, the `wall_time_s` column blanked (it is the only
/// field that differs between two runs of the same point).
fn csv_without_wall_time(dir: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(dir.join("sweep.csv")).expect("read sweep.csv");
    let mut lines = text.lines();
    let header = csv_cells(lines.next().expect("header"));
    let wall = header
        .iter()
        .position(|h| h == "wall_time_s")
        .expect("wall_time_s column");
    let body = lines
        .map(|l| {
            let mut c = csv_cells(l);
            assert_eq!(c.len(), header.len(), "{l}");
            c[wall].clear();
            c
        })
        .collect();
    (header, body)
}

/// A short paper run: long enough to take a few hundred steps, short enough for a test.
const SHORT: &str = "run.duration_s=0.05";

#[test]
fn a_two_key_grid_runs_every_combination_once_in_row_major_order() {
    let tmp = TempDir::new("grid");
    let out = tmp.join("out");
    let o = rrr3(&[
        "sweep",
        "--set",
        "controller.k_nm=100:130:15",
        "--set",
        "manipulator.working_mode=+-+,+++",
        "--set",
        SHORT,
        "--quiet",
        "--no-plots",
        "--out",
        s(&out),
    ]);
    ok(&o);
    let rows = rows(&out);
    assert_eq!(rows.len(), 3 * 2);
    let mut seen = BTreeSet::new();
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r["index"], i);
        let k = r["controller.k_nm"].as_i64().expect("integer k");
        let mode = r["manipulator.working_mode"]
            .as_str()
            .expect("mode")
            .to_string();
        // Row-major: the last key (the mode) varies fastest.
        assert_eq!(k, 100 + 15 * (i as i64 / 2));
        assert_eq!(mode, ["+-+", "+++"][i % 2]);
        assert!(seen.insert((k, mode)), "point {i} twice");
        assert_eq!(r["status"], "completed");
        assert_eq!(r["run.duration_s"], 0.05);
    }
    // The CSV: index, the keys set, then the summary fields; one row per run.
    let (header, body) = csv_without_wall_time(&out);
    assert_eq!(
        header[..5],
        [
            "index",
            "controller.k_nm",
            "manipulator.working_mode",
            "run.duration_s",
            "status"
        ]
    );
    assert_eq!(body.len(), 6);
    assert_eq!(body[3][1..3], ["115".to_string(), "+++".to_string()]);
    // The two modes are different mechanisms: their runs differ.
    assert_ne!(rows[0]["s_min_abs"], rows[1]["s_min_abs"]);
}

#[test]
fn bad_keys_values_and_ranges_exit_2_naming_the_key() {
    for (set, named) in [
        ("controller.k_mn=1,2", "controller.k_mn"),
        ("controler.k_nm=1", "controler.k_nm"),
        ("controller.kp=1000,-1", "controller.kp=-1"),
        ("controller.kp=abc", "controller.kp=abc"),
        (
            "manipulator.working_mode=+-+,+x+",
            "manipulator.working_mode=+x+",
        ),
        ("controller.kind=paper,sevro", "controller.kind=sevro"),
        ("controller.k_nm=130:100:10", "controller.k_nm"),
        ("controller.k_nm=0:100:0", "controller.k_nm"),
        ("controller.k_nm=0:100", "controller.k_nm"),
        ("controller.k_nm=a:100:1", "controller.k_nm"),
        ("controller.k_nm=", "controller.k_nm"),
        ("controller.k_nm", "controller.k_nm"),
    ] {
        let o = rrr3(&["sweep", "--set", set, "--set", SHORT]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{set}: {err}");
        assert!(err.contains(named), "{set}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{set}: one line: {err}");
        assert!(!err.contains("panicked"), "{set}: {err}");
    }
    for shard in ["3/3", "1-3", "0/0"] {
        let o = rrr3(&["sweep", "--set", SHORT, "--shard", shard]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{shard}: {err}");
        assert!(err.contains("shard"), "{shard}: {err}");
    }
}

#[test]
fn shards_merged_equal_the_unsharded_sweep_row_for_row() {
    let tmp = TempDir::new("shards");
    // Two keys, some runs failing early (k = 0 meets the singularity near t = 0.95 s), so
    // that the runs differ in length and in outcome.
    let grid = [
        "--set",
        "controller.k_nm=0:150:75",
        "--set",
        "controller.kind=paper,servo",
        "--set",
        "run.duration_s=1.2",
        "--quiet",
    ];
    let all = tmp.join("all");
    let mut args = vec!["sweep"];
    args.extend(grid);
    args.extend(["--out", s(&all)]);
    ok(&rrr3(&args));
    let n = 4;
    let dirs: Vec<PathBuf> = (0..n).map(|i| tmp.join(&format!("shard{i}"))).collect();
    for (i, d) in dirs.iter().enumerate() {
        let shard = format!("{i}/{n}");
        let mut args = vec!["sweep"];
        args.extend(grid);
        args.extend(["--shard", &shard, "--no-plots", "--out", s(d)]);
        ok(&rrr3(&args));
    }
    let merged = tmp.join("merged");
    // Shards given out of order: merge puts the rows back in grid order.
    let mut args = vec!["sweep", "merge"];
    args.extend(dirs.iter().rev().map(|d| s(d)));
    args.extend(["--out", s(&merged)]);
    ok(&rrr3(&args));

    let strip = |mut rows: Vec<serde_json::Map<String, Value>>| {
        for r in &mut rows {
            r.remove("wall_time_s").expect("wall_time_s");
        }
        rows
    };
    let a = strip(rows(&all));
    assert_eq!(a.len(), 3 * 2);
    assert!(a.iter().any(|r| r["status"] == "failed"));
    assert!(a.iter().any(|r| r["status"] == "completed"));
    assert_eq!(strip(rows(&merged)), a);
    assert_eq!(csv_without_wall_time(&merged), csv_without_wall_time(&all));
    // The merged sweep is the whole grid, so it has its figure, as the unsharded one does.
    for d in [&all, &merged] {
        assert!(d.join("sweep.png").is_file() && d.join("sweep.svg").is_file());
    }
    // A missing or repeated shard is an error, not a silently short table.
    let bad = tmp.join("bad");
    let o = rrr3(&["sweep", "merge", s(&dirs[0]), s(&dirs[2]), "--out", s(&bad)]);
    assert_eq!(o.status.code(), Some(2));
    let o = rrr3(&[
        "sweep",
        "merge",
        s(&dirs[0]),
        s(&dirs[1]),
        s(&dirs[1]),
        s(&dirs[2]),
        s(&dirs[3]),
        "--out",
        s(&bad),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("more than one shard"));
}

#[test]
fn the_table_has_one_line_per_run() {
    let o = rrr3(&[
        "sweep",
        "--set",
        "controller.kp=900:1100:100",
        "--set",
        SHORT,
    ]);
    ok(&o);
    let table = String::from_utf8_lossy(&o.stdout);
    assert_eq!(table.lines().count(), 1 + 3, "{table}");
    assert!(table.lines().next().unwrap_or("").contains("controller.kp"));
}

#[test]
fn robustness_keys_sweep_once_their_control_rate_is_set() {
    let tmp = TempDir::new("robust-grid");
    let out = tmp.join("out");
    // The noise needs a sampled controller: a key given one value holds for the whole grid,
    // so `run.control_rate_hz=1000` makes the noise values valid.
    let o = rrr3(&[
        "sweep",
        "--set",
        "run.control_rate_hz=1000",
        "--set",
        "sensors.noise_std_rad=0,1e-4",
        "--set",
        "actuators.torque_limit_nm=0,0.05",
        "--set",
        SHORT,
        "--quiet",
        "--no-plots",
        "--out",
        s(&out),
    ]);
    ok(&o);
    let rows = rows(&out);
    assert_eq!(rows.len(), 4);
    for r in &rows {
        let sat = r["saturated_time_s"].as_array().expect("three joints");
        assert_eq!(sat.len(), 3);
        let limited = r["actuators.torque_limit_nm"].as_f64() == Some(0.05);
        let any = sat.iter().any(|t| t.as_f64().expect("seconds") > 0.0);
        // The paper's start needs 0.084 and 0.096 N·m on joints 1 and 2: 0.05 clips them
        // from t = 0; without a limit nothing is clipped.
        assert_eq!(any, limited, "{r:?}");
    }
    let (header, _) = csv_without_wall_time(&out);
    for col in [
        "e_rms_m",
        "e_est_max_m",
        "saturated_time_s_1",
        "saturated_time_s_3",
    ] {
        assert!(header.iter().any(|h| h == col), "{col}");
    }
    // Without the rate the same values are an error naming the key.
    let o = rrr3(&[
        "sweep",
        "--set",
        "sensors.noise_std_rad=0,1e-4",
        "--set",
        SHORT,
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("sensors.noise_std_rad"), "{err}");
}
