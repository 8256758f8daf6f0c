//! The work–precision study of docs/performance.md: the paper's run (2.5 s, continuous
//! control) with RK4 at several steps and Dormand–Prince 5(4) at several tolerances, each
//! compared with a reference solution, against its wall time.
//!
//! `cargo run --release --example work_precision [OUT_DIR]` (default `docs/figures`):
//! prints the table, writes `work_precision.csv` and the figure `work_precision.png`.
//!
//! - The reference is Dormand–Prince at rtol 1e-13, atol 1e-13, checked against RK4 at
//!   dt = 1e-6 s (the two must agree far below the errors measured; the table says by how
//!   much).
//! - Errors are the largest |α − α_ref| and |r − r_ref| over a common output grid of 3 ms
//!   (a whole number of steps for every RK4 step used, and landed on exactly by
//!   Dormand–Prince).
//! - Wall time is the integration's, the median of repeats (at least 3, up to about 1 s of
//!   runs), on this machine, in one sitting.

use std::path::{Path, PathBuf};

use rrr3::plot::{Formats, WorkPrecision, WorkPrecisionPoint, WorkPrecisionSeries};
use rrr3::sim::{IntegratorKind, KeepRecords, Record, RunOptions, Scenario, StopReason};

/// The common output grid, seconds.
const GRID_S: f64 = 3e-3;

fn scenario(kind: IntegratorKind, dt_s: f64, rtol: f64, atol: f64) -> Scenario {
    let mut sc = Scenario::paper();
    sc.integrator.kind = kind;
    sc.integrator.dt_s = dt_s;
    sc.integrator.rtol = rtol;
    sc.integrator.atol = atol;
    sc.integrator.output_interval_s = GRID_S;
    sc
}

/// The records of a run on the grid, and the median wall time of its integration.
fn measure(sc: &Scenario) -> Result<(Vec<Record>, f64), Box<dyn std::error::Error>> {
    let sim = sc.build(Path::new("."))?;
    let run = sim.run();
    if run.stop != StopReason::Completed {
        return Err(format!("run stopped: {}", run.stop.describe()).into());
    }
    let mut times = vec![run.wall_time_s];
    while times.len() < 3 || (times.iter().sum::<f64>() < 1.0 && times.len() < 25) {
        let r = sim.run_with(RunOptions {
            keep: KeepRecords::None,
            ..RunOptions::keep_all()
        })?;
        times.push(r.wall_time_s);
    }
    times.sort_by(f64::total_cmp);
    Ok((run.records, times[times.len() / 2]))
}

/// Largest α and centroid differences at the common instants.
fn errors(run: &[Record], reference: &[Record]) -> (f64, f64, usize) {
    let (mut da, mut dr, mut n) = (0.0f64, 0.0f64, 0);
    for r in run {
        let k = (r.t_s / GRID_S).round() as usize;
        if (k as f64 * GRID_S - r.t_s).abs() > 1e-9 {
            continue;
        }
        let Some(q) = reference.get(k) else { continue };
        if (q.t_s - r.t_s).abs() > 1e-9 {
            continue;
        }
        da = da.max((r.config.alpha - q.config.alpha).abs());
        dr = dr.max((r.position_m[0] - q.position_m[0]).hypot(r.position_m[1] - q.position_m[1]));
        n += 1;
    }
    (da, dr, n)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .map_or_else(|| PathBuf::from("docs/figures"), PathBuf::from);
    std::fs::create_dir_all(&out)?;

    eprintln!("reference: Dormand–Prince, rtol 1e-13 …");
    let (reference, t_ref) = measure(&scenario(IntegratorKind::Dopri5, 1e-4, 1e-13, 1e-13))?;
    eprintln!("check: RK4, dt = 1e-6 s …");
    let sc_check = scenario(IntegratorKind::Rk4, 1e-6, 1e-10, 1e-12);
    let check = sc_check.build(Path::new("."))?.run();
    let (check_a, check_r, check_n) = errors(&check.records, &reference);
    println!(
        "reference (Dormand–Prince rtol 1e-13, {t_ref:.3} s) against RK4 dt = 1e-6 s: \
         max |Δα| = {check_a:.2e} rad, max |Δr| = {check_r:.2e} m over {check_n} instants"
    );

    let mut series = Vec::new();
    let mut csv =
        String::from("integrator,setting,wall_s,alpha_error_rad,centroid_error_m,steps\n");
    println!();
    println!(
        "| integrator | setting | wall time (ms) | max abs(α − α_ref) (rad) | max abs(r − r_ref) (m) | steps |"
    );
    println!("|---|---|---:|---:|---:|---:|");
    let mut run_series =
        |name: &str, settings: &[(String, Scenario)]| -> Result<(), Box<dyn std::error::Error>> {
            let mut points = Vec::new();
            for (label, sc) in settings {
                let (recs, wall) = measure(sc)?;
                let (da, dr, _) = errors(&recs, &reference);
                let steps = sc.build(Path::new("."))?.run().steps;
                println!(
                    "| {name} | {label} | {:.2} | {da:.2e} | {dr:.2e} | {steps} |",
                    wall * 1e3
                );
                csv.push_str(&format!(
                    "{name},{label},{wall:.6e},{da:.6e},{dr:.6e},{steps}\n"
                ));
                points.push(WorkPrecisionPoint {
                    label: label.clone(),
                    wall_s: wall,
                    alpha_error_rad: da,
                    centroid_error_m: dr,
                });
            }
            series.push(WorkPrecisionSeries {
                name: name.to_string(),
                points,
            });
            Ok(())
        };
    let rk4: Vec<(String, Scenario)> = [1e-3, 3e-4, 1e-4, 3e-5]
        .iter()
        .map(|&dt| {
            (
                format!("dt {dt:.0e} s"),
                scenario(IntegratorKind::Rk4, dt, 1e-10, 1e-12),
            )
        })
        .collect();
    run_series("RK4", &rk4)?;
    let dp: Vec<(String, Scenario)> = [1e-6, 1e-8, 1e-10, 1e-12]
        .iter()
        .map(|&rtol| {
            (
                format!("rtol {rtol:.0e}"),
                scenario(IntegratorKind::Dopri5, 1e-4, rtol, rtol * 1e-3),
            )
        })
        .collect();
    run_series("Dormand–Prince 5(4)", &dp)?;

    std::fs::write(out.join("work_precision.csv"), csv)?;
    let fig = WorkPrecision {
        title: "Work–precision of the paper's run (2.5 s, continuous control)".into(),
        subtitle: format!(
            "errors against Dormand–Prince at rtol 1e-13 (itself within {check_a:.0e} rad of RK4 at dt = 1e-6 s); wall time: median, this machine"
        ),
        series,
        target: Some((10e-3, 1e-8)),
        floor: Some((check_a, check_r)),
    };
    let files = rrr3::plot::write_work_precision(&out, &fig, Formats::PNG)?;
    for f in files.iter().filter_map(|f| f.png.as_ref()) {
        eprintln!("wrote {}", f.display());
    }
    Ok(())
}
