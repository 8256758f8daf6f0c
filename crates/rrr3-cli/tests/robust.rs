//! The `rrr3` command under a closed pipe and under Ctrl-C / SIGTERM.
//!
//! - A reader that has gone (`rrr3 ik ... --json | head -1`, `rrr3 run | head -1`): the
//!   command ends quietly, exit 0 (never a panic, exit 101), and `run` still writes its files.
//! - SIGINT or SIGTERM during a run: exit 130 / 143, the CSV is complete up to the summary's
//!   `t_end_s` (every row whole and finite), and the summary says `interrupted`.
//! - SIGINT during a sweep: exit 130, and the JSON holds only runs that ended on their own.
//!
//! Signals are sent with the system's `kill` command (the test only runs on Unix).

use std::io::Read;
use std::path::Path;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

use rrr3_sim::CSV_COLUMNS;
use serde_json::Value;

/// How long a test waits for the command to reach a state (start streaming, stop after the
/// signal) before it gives up and fails, instead of hanging. Not a speed assertion: a run
/// stops at its next step (microseconds); this only bounds a broken build's wait.
const PATIENCE: Duration = Duration::from_secs(120);

mod common;
use common::TempDir;

fn rrr3() -> Command {
    Command::new(env!("CARGO_BIN_EXE_rrr3"))
}

/// Spawns with stdout (and stderr, if `both`) on a pipe whose reader is closed at once, before
/// the command has written anything (it is still starting up), so that its writes fail with
/// EPIPE.
fn spawn_with_closed_pipe(cmd: &mut Command, both: bool) -> Child {
    cmd.stdin(Stdio::null()).stdout(Stdio::piped());
    cmd.stderr(if both { Stdio::piped() } else { Stdio::null() });
    let mut child = cmd.spawn().expect("spawn rrr3");
    drop(child.stdout.take());
    drop(child.stderr.take());
    child
}

fn wait(child: &mut Child) -> ExitStatus {
    let t0 = Instant::now();
    loop {
        if let Some(st) = child.try_wait().expect("wait") {
            return st;
        }
        if t0.elapsed() > PATIENCE {
            let _ = child.kill();
            panic!("rrr3 did not end within {PATIENCE:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Exit 0, or death by SIGPIPE (141 in a shell), and never a panic (101).
fn assert_quiet_end(st: ExitStatus, what: &str) {
    use std::os::unix::process::ExitStatusExt;
    assert!(
        st.code() == Some(0) || st.signal() == Some(13),
        "{what}: exit {st:?}"
    );
}

#[test]
fn ik_json_into_a_closed_pipe_ends_quietly() {
    let mut child = spawn_with_closed_pipe(
        rrr3().args(["ik", "--pose", "0.23,0.2,0", "--mode", "all", "--json"]),
        true,
    );
    assert_quiet_end(wait(&mut child), "ik --json");
    let mut child = spawn_with_closed_pipe(
        rrr3().args(["fk", "--theta", "0.0751,-3.1197,-2.5075"]),
        true,
    );
    assert_quiet_end(wait(&mut child), "fk");
}

#[test]
fn run_into_a_closed_pipe_ends_quietly_and_writes_its_files() {
    let dir = TempDir::new("pipe");
    let out = dir.path().join("out");
    let mut child = spawn_with_closed_pipe(
        rrr3()
            .args(["run", "--no-plots", "--duration", "0.05", "--out"])
            .arg(&out),
        true,
    );
    assert_quiet_end(wait(&mut child), "run");
    let summary = read_summary(&out);
    assert_eq!(summary["status"], "completed");
    let rows = read_rows(&out);
    assert_eq!(rows.len() as u64, summary["records"].as_u64().unwrap());
}

/// Reading what a run has written and parsing it.
fn read_summary(dir: &Path) -> Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).expect("summary.json");
    serde_json::from_str(&text).expect("summary is JSON")
}

/// The CSV's rows; each is whole (every column) and finite.
fn read_rows(dir: &Path) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(dir.join("timeseries.csv")).expect("timeseries.csv");
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some(CSV_COLUMNS.join(",").as_str()));
    lines
        .enumerate()
        .map(|(i, l)| {
            let row: Vec<f64> = l
                .split(',')
                .map(|f| f.parse::<f64>().expect("a number"))
                .collect();
            assert_eq!(row.len(), CSV_COLUMNS.len(), "row {i} is whole: {l}");
            assert!(row.iter().all(|v| v.is_finite()), "row {i} is finite");
            row
        })
        .collect()
}

/// Waits until the file holds at least `bytes`.
fn wait_for_file(path: &Path, bytes: u64, child: &mut Child) {
    let t0 = Instant::now();
    while std::fs::metadata(path).map_or(0, |m| m.len()) < bytes {
        if let Some(st) = child.try_wait().expect("wait") {
            panic!("rrr3 ended ({st:?}) before writing {}", path.display());
        }
        if t0.elapsed() > PATIENCE {
            let _ = child.kill();
            panic!("{} did not grow to {bytes} bytes", path.display());
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn kill(child: &Child, signal: &str) {
    let st = Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .expect("run kill");
    assert!(st.success(), "kill {signal}");
}

/// A run that would take an hour (the barrier controller stays clear of S = 0 for as long as
/// one likes) is interrupted once its CSV is streaming.
fn interrupted_run(signal: &str, code: i32) {
    let dir = TempDir::new("interrupt");
    let out = dir.path().join("out");
    let mut child = rrr3()
        .args([
            "run",
            "--controller",
            "barrier",
            "--duration",
            "3600",
            "--out",
        ])
        .arg(&out)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn rrr3");
    // 64 KiB: the header and well over a hundred rows have reached the file.
    wait_for_file(&out.join("timeseries.csv"), 1 << 16, &mut child);
    kill(&child, signal);
    let st = wait(&mut child);
    let mut stderr = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut stderr)
        .unwrap();
    assert_eq!(
        st.code(),
        Some(code),
        "{signal}: exit {st:?}, stderr {stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");

    let summary = read_summary(&out);
    assert_eq!(summary["status"], "interrupted", "{summary}");
    assert_eq!(summary["stop_reason"], "interrupted");
    let t_end = summary["t_end_s"].as_f64().unwrap();
    assert!(t_end > 0.0 && t_end < 3600.0, "t_end_s = {t_end}");
    let rows = read_rows(&out);
    assert_eq!(rows.len() as u64, summary["records"].as_u64().unwrap());
    // The CSV reaches the time the summary says, exactly (shortest round-trip floats).
    assert_eq!(rows.last().unwrap()[0], t_end);
    // The rows are on the 1 ms grid up to the last, which is the step reached.
    for (i, r) in rows.iter().enumerate().take(rows.len() - 1) {
        assert!(
            (r[0] - i as f64 * 1e-3).abs() < 1e-9,
            "row {i} at t = {}",
            r[0]
        );
    }
    assert!(out.join("scenario.toml").is_file());
}

#[test]
fn sigint_ends_a_run_with_its_files_complete() {
    interrupted_run("-INT", 130);
}

#[test]
fn sigterm_ends_a_run_with_its_files_complete() {
    interrupted_run("-TERM", 143);
}

/// Arranged so that one run has finished when the interrupt comes and one cannot have: a
/// 2 ms run (20 RK4 steps, milliseconds of wall time) and an hour-long one, on their own
/// threads. The finished one must be in the file, the other not.
#[test]
fn an_interrupted_sweep_keeps_only_finished_rows() {
    let dir = TempDir::new("sweep");
    let scenario = dir.path().join("long.toml");
    std::fs::write(&scenario, "[controller]\nkind = \"barrier\"\n").unwrap();
    let out = dir.path().join("out");
    let json = out.join("sweep.json");
    let mut child = rrr3()
        .args([
            "sweep",
            "--set",
            "run.duration_s=0.002,3600",
            "--no-plots",
            "--config",
        ])
        .arg(&scenario)
        .arg("--out")
        .arg(&out)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("spawn rrr3");
    // A thousand times the short run's wall time, even on a loaded machine.
    std::thread::sleep(Duration::from_secs(3));
    kill(&child, "-INT");
    let st = wait(&mut child);
    assert_eq!(st.code(), Some(130), "exit {st:?}");
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["interrupted"], true);
    // The grid sweep's JSON: one flat row per finished run (the set key, then the summary).
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(
        rows.len(),
        1,
        "the 2 ms run finished and the hour-long one cannot have: {rows:?}"
    );
    let p = &rows[0];
    assert_eq!(p["run.duration_s"].as_f64(), Some(0.002), "{p}");
    assert_eq!(p["index"], 0, "{p}");
    assert_eq!(p["status"], "completed", "{p}");
    // The last step is at 20·dt: 0.002 s to the rounding of one product.
    let t_end = p["t_end_s"].as_f64().unwrap();
    assert!((t_end - 0.002).abs() < 1e-15, "{p}");
}
