//! The output grid and the streamed outputs of a run (issue 10).
//!
//! - RK4 and Dormand–Prince write on `integrator.output_interval_s`: the record times are the
//!   grid's, to rounding, with t = 0 and the last step reached added.
//! - The summary's extrema are taken over every step: a run on the 1 ms grid has exactly the
//!   aggregates of the same run written at every step.
//! - The CSV streamed through [`CsvWriter`] is byte for byte what [`write_csv`] writes of the
//!   kept records; [`KeepRecords`] keeps what it says and always the last record.
//! - The removed `run.record_every` is an unknown key.
//! - An interrupt between two steps stops the run at the time reached, with its last record.

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

use rrr3::sim::{
    CsvWriter, IntegratorKind, KeepRecords, Record, RunOptions, RunResult, RunStats, Scenario,
    SimError, StopReason, Summary, write_csv,
};

/// The paper's RK4 step, seconds.
const DT_S: f64 = 1e-4;

/// Simulated time of the grid runs, seconds: long enough for 300 records on the default grid.
const GRID_RUN_S: f64 = 0.3;

/// Record times are sums of steps (RK4: `k·dt`; Dormand–Prince: accumulated steps clipped to
/// the grid): equal to the grid's up to a few ulps of t ≤ 1 s.
const TIME_ROUNDING_S: f64 = 1e-12;

fn paper(duration_s: f64) -> Scenario {
    let mut sc = Scenario::paper();
    sc.run.duration_s = duration_s;
    sc
}

fn run_with(sc: &Scenario, opts: RunOptions<'_>) -> RunResult {
    sc.build(Path::new("."))
        .expect("the scenario builds")
        .run_with(opts)
        .expect("the sink does not fail")
}

fn run(sc: &Scenario) -> RunResult {
    sc.build(Path::new(".")).expect("the scenario builds").run()
}

/// The record times are `0, h, 2h, ...` and the end.
fn assert_on_grid(r: &RunResult, h: f64, duration_s: f64, what: &str) {
    assert_eq!(r.stop, StopReason::Completed, "{what}");
    let n = (duration_s / h + 1e-9).floor() as usize;
    let ends_on_grid = (duration_s / h - (duration_s / h).round()).abs() < 1e-9;
    assert_eq!(
        r.records.len(),
        n + 1 + usize::from(!ends_on_grid),
        "{what}: records"
    );
    for (i, rec) in r.records.iter().take(n + 1).enumerate() {
        assert!(
            (rec.t_s - i as f64 * h).abs() <= TIME_ROUNDING_S,
            "{what}: record {i} at {} s, grid {} s",
            rec.t_s,
            i as f64 * h
        );
    }
    let last = r.records.last().unwrap();
    assert!((last.t_s - duration_s).abs() <= TIME_ROUNDING_S, "{what}");
    assert_eq!(r.records_written, r.records.len());
}

#[test]
fn rk4_writes_on_the_requested_output_grid() {
    // 1 ms (the default, 10 steps), 2.5 ms (25 steps; 0.3 s is not a multiple: the end is
    // added), 0.1 ms (every step), and an interval shorter than the step (every step).
    for (h, grid) in [
        (1e-3, 1e-3),
        (2.5e-3, 2.5e-3),
        (DT_S, DT_S),
        (DT_S / 3.0, DT_S),
    ] {
        let mut sc = paper(GRID_RUN_S);
        sc.integrator.output_interval_s = h;
        assert_on_grid(&run(&sc), grid, GRID_RUN_S, &format!("rk4, {h} s"));
    }
    assert_eq!(
        Scenario::paper().integrator.output_interval_s,
        1e-3,
        "the default grid"
    );
}

#[test]
fn dormand_prince_writes_on_the_same_grid() {
    for h in [1e-3, 2.5e-3] {
        let mut sc = paper(GRID_RUN_S);
        sc.integrator.kind = IntegratorKind::Dopri5;
        sc.integrator.output_interval_s = h;
        assert_on_grid(&run(&sc), h, GRID_RUN_S, &format!("dopri5, {h} s"));
    }
}

#[test]
fn the_summary_is_taken_over_every_step_not_the_written_records() {
    // The paper's run to the closest pass by S = 0 (t ≈ 1.64 s), where min |S| falls between
    // two grid points.
    let duration = 1.7;
    let grid = run(&paper(duration));
    let mut sc = paper(duration);
    sc.integrator.output_interval_s = DT_S;
    let every = run(&sc);
    assert_eq!(every.records.len(), 17_001);
    assert_eq!(grid.records.len(), 1_701);

    // The same steps in the same order: the aggregates agree bit for bit.
    let of_every_step = RunStats::of_records(&every.records);
    assert_eq!(grid.stats, of_every_step);
    assert_eq!(every.stats, of_every_step);
    let (a, b) = (Summary::of(&grid), Summary::of(&every));
    assert_eq!(
        (a.stats.s_min_abs, a.stats.t_s_min_abs_s),
        (b.stats.s_min_abs, b.stats.t_s_min_abs_s)
    );
    assert_eq!(
        (a.stats.e_max_m, a.stats.energy_residual_j),
        (b.stats.e_max_m, b.stats.energy_residual_j)
    );
    assert_eq!(
        (a.stats.tau_min_nm, a.stats.tau_max_nm),
        (b.stats.tau_min_nm, b.stats.tau_max_nm)
    );
    assert_eq!(a.stats.tau_s_max_abs_nm, b.stats.tau_s_max_abs_nm);
    assert_eq!(
        (a.stats.alpha_min_rad, a.stats.alpha_max_rad),
        (b.stats.alpha_min_rad, b.stats.alpha_max_rad)
    );
    assert_eq!(a.stats.loop_residual_max, b.stats.loop_residual_max);
    assert_eq!((a.stats.t_end_s, a.steps), (b.stats.t_end_s, b.steps));
    assert_eq!((a.records, b.records), (1_701, 17_001));

    // And the written records alone would miss the true minimum of |S|: it lies off the grid.
    let of_records = RunStats::of_records(&grid.records);
    assert!(
        of_records.finish().s_min_abs > a.stats.s_min_abs,
        "{of_records:?} vs {a:?}"
    );
    let k = (a.stats.t_s_min_abs_s / DT_S).round() as usize;
    assert_ne!(k % 10, 0, "the closest step is not on the 1 ms grid");
}

#[test]
fn the_streamed_csv_is_what_write_csv_writes_and_keep_keeps_what_it_says() {
    let sc = paper(GRID_RUN_S);
    let all = run(&sc);

    let dir = std::env::temp_dir().join(format!("rrr3-output-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("timeseries.csv");
    write_csv(&file, &all.records).unwrap();
    let whole = std::fs::read(&file).unwrap();
    let _ = std::fs::remove_dir_all(&dir);

    for keep in [
        KeepRecords::None,
        KeepRecords::Every(7),
        KeepRecords::AtMost(50),
        KeepRecords::All,
    ] {
        let mut csv = CsvWriter::new(Vec::new(), "memory").unwrap();
        let r = run_with(
            &sc,
            RunOptions {
                keep,
                sink: Some(&mut csv),
                ..RunOptions::keep_all()
            },
        );
        let bytes = csv.finish().unwrap();
        assert!(bytes == whole, "{keep:?}: the stream is the file");
        assert_eq!(r.records_written, all.records.len());
        assert_eq!(r.stats, all.stats, "{keep:?}: the same aggregates");
        let kept: Vec<f64> = r.records.iter().map(|x| x.t_s).collect();
        let expect: Vec<f64> = match keep {
            KeepRecords::None => Vec::new(),
            KeepRecords::All => all.records.iter().map(|x| x.t_s).collect(),
            KeepRecords::Every(n) => {
                let mut v: Vec<f64> = all.records.iter().step_by(n).map(|x| x.t_s).collect();
                v.push(all.records.last().unwrap().t_s);
                v
            }
            KeepRecords::AtMost(m) => {
                assert!(kept.len() <= m + 1, "{} records kept", kept.len());
                assert!(kept.len() >= m / 2, "{} records kept", kept.len());
                kept.clone()
            }
            _ => unreachable!("the four kinds"),
        };
        assert_eq!(kept, expect, "{keep:?}");
        if keep != KeepRecords::None {
            assert_eq!(
                kept.last().copied(),
                all.records.last().map(|x| x.t_s),
                "ends with the last"
            );
        }
    }
}

#[test]
fn the_removed_record_every_key_is_refused_naming_it() {
    // 0.1.0 has never been published: the output grid (`integrator.output_interval_s`) is the
    // one way to thin the rows, and the old key is an unknown key like any other.
    let text = format!("[run]\nduration_s = {GRID_RUN_S}\nrecord_every = 4\n");
    let e = Scenario::from_toml(&text).unwrap_err().to_string();
    assert!(e.contains("record_every"), "{e}");
}

#[test]
fn an_interrupt_stops_the_run_at_the_time_reached_with_its_last_record() {
    let sc = paper(2.0);
    let stop = AtomicBool::new(false);
    let mut seen = 0usize;
    let mut last_t = f64::NAN;
    // The sink raises the flag at the 100th record (t = 0.099 s); the run notices before the
    // next step.
    let mut sink = |r: &Record| -> Result<(), SimError> {
        seen += 1;
        last_t = r.t_s;
        if seen == 100 {
            stop.store(true, Ordering::Relaxed);
        }
        Ok(())
    };
    let r = run_with(
        &sc,
        RunOptions {
            keep: KeepRecords::All,
            sink: Some(&mut sink),
            progress: None,
            interrupt: Some(&stop),
        },
    );
    let StopReason::Interrupted { t_s } = r.stop else {
        panic!("expected an interrupt, got {:?}", r.stop);
    };
    assert!((t_s - 0.099).abs() <= TIME_ROUNDING_S, "t = {t_s}");
    assert_eq!(Summary::of(&r).status, rrr3::sim::Outcome::Interrupted);
    assert_eq!(r.stats.finish().t_end_s, t_s);
    assert_eq!(r.records.last().unwrap().t_s, t_s);
    assert_eq!((seen, last_t), (r.records_written, t_s));
}

/// The literal strings of a `-> Literal[...]` return type of `def name` in a Python stub.
fn stub_literals(stub: &str, name: &str) -> Vec<String> {
    let at = stub
        .find(&format!("def {name}("))
        .unwrap_or_else(|| panic!("no `def {name}` in the stub"));
    let rest = &stub[at..];
    let open = rest.find("Literal[").expect("a Literal return type") + "Literal[".len();
    let close = open + rest[open..].find(']').expect("a closed Literal");
    rest[open..close]
        .split(',')
        .map(|s| s.trim().trim_matches('"').to_string())
        .filter(|s| !s.is_empty())
        .collect()
}

/// The Python stubs' `RunResult.status` and `RunResult.stop_reason` literals are exactly the
/// strings the Rust layer writes ([`rrr3::sim::Outcome::as_str`], [`StopReason::tag`]; issue
/// 20: `failed`, `no_corridor` and `interrupted` were missing).
#[test]
fn the_python_stubs_list_every_status_and_stop_reason() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/crates/rrr3-py/python/rrr3/_rrr3.pyi"
    );
    let stub = std::fs::read_to_string(path).expect("the stub");
    let status: Vec<&str> = rrr3::sim::Outcome::ALL.map(|o| o.as_str()).to_vec();
    assert_eq!(stub_literals(&stub, "status"), status);
    assert_eq!(stub_literals(&stub, "stop_reason"), StopReason::TAGS);
}
