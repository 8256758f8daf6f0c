//! The avoidance study of `docs/avoidance.md`: every controller at every gain on 20
//! scenarios, beside the corridor margin m* of each scenario.
//!
//! `cargo run --release --example avoidance [OUT_DOC]`
//!
//! It runs 1,100 simulations on all cores (a few minutes on 2 cores), then rewrites the
//! generated blocks of `docs/avoidance.md` (between `<!-- generated:NAME -->` and
//! `<!-- /generated:NAME -->`), writes every run to `docs/avoidance-runs.csv`, and draws
//! `docs/figures/avoidance_matrix.png` and the corridor maps of two cases where a fixed
//! orientation fails but a corridor exists. Nothing in those tables is typed by hand.

mod common;

use common::replace_block;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use rrr3::analysis::corridor::{Corridor, CorridorOptions, corridor};
use rrr3::analysis::{CorridorGrid, path_distances_at, path_map_degrees};
use rrr3::control::Reference;
use rrr3::geometry::WorkingMode;
use rrr3::plot::{
    CellOutcome, ColumnGroup, Formats, PathTrace, RunContext, RunData, SuccessMatrix,
    corridor_map_spec, write_corridor_figure, write_success_matrix,
};
use rrr3::sim::{ControllerKind, Scenario, Summary};

/// The corridor figure `fig_dir/<name>.png`: the analysis layer computes the map and the
/// run's distances along the path, the plot layer draws them.
fn corridor_figure(
    fig_dir: &Path,
    name: &str,
    ctx: &RunContext<'_>,
    reference: &Reference,
    corridor: &CorridorGrid,
    run: &RunData,
) -> Result<(), Box<dyn std::error::Error>> {
    let spec = corridor_map_spec(corridor, Some(run));
    let map = path_map_degrees(ctx.manipulator, ctx.mode, reference, &spec)?;
    let distance_m = path_distances_at(reference, run.records.iter().map(|r| r.t_s));
    let trace = PathTrace {
        run,
        distance_m: &distance_m,
    };
    write_corridor_figure(
        fig_dir,
        name,
        ctx,
        corridor,
        &map,
        Some(trace),
        Formats::PNG,
    )?;
    Ok(())
}

/// The gains of the study, N·m.
const KS: [f64; 13] = [
    0.0, 10.0, 25.0, 50.0, 75.0, 100.0, 115.0, 150.0, 200.0, 300.0, 400.0, 600.0, 1000.0,
];

/// A controller of the study.
#[derive(Clone, Copy)]
struct Ctl {
    name: &'static str,
    kind: ControllerKind,
    damping: Option<f64>,
}

const CTLS: [Ctl; 7] = [
    Ctl {
        name: "paper",
        kind: ControllerKind::Paper,
        damping: None,
    },
    Ctl {
        name: "paper + damping 5/s",
        kind: ControllerKind::Paper,
        damping: Some(5.0),
    },
    Ctl {
        name: "barrier",
        kind: ControllerKind::Barrier,
        damping: None,
    },
    Ctl {
        name: "servo",
        kind: ControllerKind::Servo,
        damping: None,
    },
    Ctl {
        name: "planned",
        kind: ControllerKind::Planned,
        damping: None,
    },
    Ctl {
        name: "fixed-orientation",
        kind: ControllerKind::FixedOrientation,
        damping: None,
    },
    Ctl {
        name: "no-avoidance",
        kind: ControllerKind::NoAvoidance,
        damping: None,
    },
];

struct Case {
    name: String,
    sc: Scenario,
}

/// The paper's circle with a radius, mean speed and working mode; the run lasts the motion
/// plus 0.3 s of hold (the paper: 2.2 s + 0.3 s).
fn case(radius: f64, speed: f64, mode: WorkingMode) -> Case {
    let mut sc = Scenario::paper();
    let rrr3::sim::PathShape::Circle { radius_m, .. } = &mut sc.path.shape else {
        panic!("the paper's path is a circle");
    };
    *radius_m = radius;
    sc.path.mean_speed_m_s = Some(speed);
    sc.manipulator.working_mode = mode;
    let t = std::f64::consts::TAU * radius / speed;
    sc.run.duration_s = ((t + 0.3) * 1e4).round() / 1e4;
    let mut name = format!("r {radius:.2} m, v {speed:.2} m/s, {mode}");
    if radius == 0.07 && speed == 0.2 && mode == WorkingMode::PAPER {
        name = format!("paper ({name})");
    }
    sc.name = name.clone();
    Case { name, sc }
}

fn cases() -> Vec<Case> {
    let paper = WorkingMode::PAPER;
    let mut v = vec![case(0.07, 0.2, paper)];
    for speed in [0.25, 0.30, 0.40] {
        v.push(case(0.07, speed, paper));
    }
    for r in [0.08, 0.09] {
        v.push(case(r, 0.2, paper));
    }
    for mode in WorkingMode::all().into_iter().filter(|m| *m != paper) {
        v.push(case(0.07, 0.2, mode));
    }
    for mode in WorkingMode::all().into_iter().filter(|m| *m != paper) {
        v.push(case(0.09, 0.2, mode));
    }
    v
}

struct Job {
    case: usize,
    ctl: usize,
    k: Option<f64>,
}

struct Outcome {
    summary: Summary,
    tau_max_abs_nm: f64,
}

fn run_job(cases: &[Case], job: &Job) -> Result<Outcome, String> {
    let mut sc = cases[job.case].sc.clone();
    let c = CTLS[job.ctl];
    sc.controller.kind = c.kind;
    sc.controller.null_damping_per_s = c.damping;
    if let Some(k) = job.k {
        sc.controller.k_nm = k;
    }
    let sim = sc.build(Path::new(".")).map_err(|e| e.to_string())?;
    let run = sim.run();
    let summary = Summary::of(&run);
    let tau_max_abs_nm = (0..3)
        .map(|j| {
            summary.stats.tau_min_nm[j]
                .abs()
                .max(summary.stats.tau_max_nm[j].abs())
        })
        .fold(0.0, f64::max);
    Ok(Outcome {
        summary,
        tau_max_abs_nm,
    })
}

/// Runs `f` over `n` items on all cores with work stealing (runs differ 100× in length).
fn parallel<T: Send>(n: usize, f: impl Fn(usize) -> T + Sync) -> Vec<T> {
    let next = AtomicUsize::new(0);
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut out: Vec<(usize, T)> = std::thread::scope(|s| {
        let hs: Vec<_> = (0..threads)
            .map(|_| {
                s.spawn(|| {
                    let mut mine = Vec::new();
                    loop {
                        let i = next.fetch_add(1, Ordering::Relaxed);
                        if i >= n {
                            break mine;
                        }
                        mine.push((i, f(i)));
                    }
                })
            })
            .collect();
        hs.into_iter()
            .flat_map(|h| h.join().expect("a study thread panicked"))
            .collect()
    });
    out.sort_by_key(|(i, _)| *i);
    out.into_iter().map(|(_, t)| t).collect()
}

/// One table cell: `✓ min|S| · max|τ|` or the stop.
fn cell(o: &Result<Outcome, String>) -> String {
    match o {
        Ok(o) if o.summary.stop_reason == "completed" => {
            format!(
                "✓ {:.3} · {:.2}",
                o.summary.stats.s_min_abs, o.tau_max_abs_nm
            )
        }
        Ok(o) => {
            let short = match o.summary.stop_reason {
                "singularity" => "S=0",
                "type_i_singularity" => "type I",
                "no_corridor" => "no corridor",
                other => other,
            };
            format!("✗ {short} {:.2}s", o.summary.stats.t_end_s)
        }
        Err(e) => format!("error: {e}"),
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let doc_path = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("docs/avoidance.md"));
    let docs_dir = doc_path
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."));
    let fig_dir = docs_dir.join("figures");
    std::fs::create_dir_all(&fig_dir)?;
    let cases = cases();

    // The corridor of every case (ρ = the scenario default, 30 rad/m).
    eprintln!("corridors of {} scenarios ...", cases.len());
    let corridors: Vec<Corridor> = parallel(cases.len(), |i| {
        let sc = &cases[i].sc;
        let m = sc.manipulator().expect("valid manipulator");
        let mode = sc.manipulator.working_mode;
        let r = sc.reference(Path::new(".")).expect("valid path");
        let mut o = CorridorOptions::new(sc.start.alpha_rad);
        o.max_turn_rad_per_m = sc.corridor.max_turn_rad_per_m;
        corridor(&m, mode, &r, &o).expect("valid options")
    });

    // Every run.
    let mut jobs = Vec::new();
    for c in 0..cases.len() {
        for (k, ctl) in CTLS.iter().enumerate() {
            if ctl.kind.uses_k() {
                jobs.extend(KS.iter().map(|&kv| Job {
                    case: c,
                    ctl: k,
                    k: Some(kv),
                }));
            } else {
                jobs.push(Job {
                    case: c,
                    ctl: k,
                    k: None,
                });
            }
        }
    }
    eprintln!("{} runs on all cores ...", jobs.len());
    let clock = std::time::Instant::now();
    let results = parallel(jobs.len(), |i| run_job(&cases, &jobs[i]));
    eprintln!("done in {:.1} s", clock.elapsed().as_secs_f64());
    let find = |c: usize, ctl: usize, k: Option<f64>| -> &Result<Outcome, String> {
        let i = jobs
            .iter()
            .position(|j| j.case == c && j.ctl == ctl && (j.k == k || j.k.is_none()))
            .expect("every combination was run");
        &results[i]
    };

    // CSV of every run.
    let mut csv = String::from(
        "scenario,controller,k_nm,status,stop_reason,t_end_s,min_abs_s,corridor_margin,max_abs_tau_nm\n",
    );
    for (j, r) in jobs.iter().zip(&results) {
        let (status, reason, t_end, smin, tau) = match r {
            Ok(o) => (
                o.summary.status.to_string(),
                o.summary.stop_reason.to_string(),
                o.summary.stats.t_end_s,
                o.summary.stats.s_min_abs,
                o.tau_max_abs_nm,
            ),
            Err(e) => ("error".into(), e.replace(',', ";"), 0.0, 0.0, 0.0),
        };
        writeln!(
            csv,
            "\"{}\",{},{},{},{},{:.4},{:.5},{:.5},{:.4}",
            cases[j.case].name,
            CTLS[j.ctl].name,
            j.k.map_or(String::new(), |k| k.to_string()),
            status,
            reason,
            t_end,
            smin,
            corridors[j.case].margin(),
            tau
        )?;
    }
    std::fs::write(docs_dir.join("avoidance-runs.csv"), &csv)?;

    // The corridor table.
    let mut t_corr = String::from(
        "| scenario | m* (400 × 720) | m* (799 × 1440) | converged | min \\|S\\| at fixed α = 0 | bottleneck s (m), t (s), α (°) |\n|---|---:|---:|:---:|---:|---|\n",
    );
    for (c, k) in cases.iter().zip(&corridors) {
        let b = k.coarse.bottleneck;
        writeln!(
            t_corr,
            "| {} | {} | {:.3} | {} | {:.3} | {:.3}, {:.3}, {:.1} |",
            c.name,
            if k.feasible() {
                format!("{:.3}", k.margin())
            } else {
                "none".into()
            },
            k.margin_fine,
            if k.converged { "yes" } else { "no" },
            k.coarse.fixed_orientation_min_abs_s,
            b.s_m,
            b.t_s,
            b.alpha_rad.to_degrees()
        )?;
    }

    // The per-scenario tables.
    let mut t_runs = String::new();
    for (c, case) in cases.iter().enumerate() {
        let mstar = corridors[c].margin();
        writeln!(
            t_runs,
            "\n#### {}\n\nm* = {:.3}; fixed α: min |S| = {:.3}. Cells: ✓ min \\|S\\| · max \\|τ\\| (N·m), or ✗ the stop and its time.\n",
            case.name, mstar, corridors[c].coarse.fixed_orientation_min_abs_s
        )?;
        t_runs.push_str("| controller |");
        for k in KS {
            write!(t_runs, " k = {k} |")?;
        }
        t_runs.push_str("\n|---|");
        for _ in KS {
            t_runs.push_str("---|");
        }
        t_runs.push('\n');
        for (ci, ctl) in CTLS.iter().enumerate() {
            write!(t_runs, "| {} |", ctl.name)?;
            if ctl.kind.uses_k() {
                for k in KS {
                    write!(t_runs, " {} |", cell(find(c, ci, Some(k))))?;
                }
            } else {
                write!(t_runs, " {} (no k) |", cell(find(c, ci, None)))?;
                for _ in 1..KS.len() {
                    t_runs.push_str(" |");
                }
            }
            t_runs.push('\n');
        }
    }

    // The targets, measured.
    let ok =
        |r: &Result<Outcome, String>| matches!(r, Ok(o) if o.summary.stop_reason == "completed");
    let smin = |r: &Result<Outcome, String>| r.as_ref().map_or(0.0, |o| o.summary.stats.s_min_abs);
    let (servo, planned, fixed, barrier) = (3, 4, 5, 2);
    let mut servo_misses = Vec::new();
    let mut servo_k0_mismatch = Vec::new();
    let mut servo_ratio_hi = f64::INFINITY;
    let mut servo_ratio_lo = f64::INFINITY;
    let mut servo_ratio_lo_where = String::new();
    let mut planned_misses = Vec::new();
    let mut planned_ratio = f64::INFINITY;
    for (c, case) in cases.iter().enumerate() {
        let mstar = corridors[c].margin();
        if mstar > 0.05 {
            for k in KS.iter().filter(|&&k| k >= 25.0) {
                if !ok(find(c, servo, Some(*k))) {
                    servo_misses.push(format!(
                        "{} at k = {k}: {}",
                        case.name,
                        cell(find(c, servo, Some(*k)))
                    ));
                }
            }
            let p = find(c, planned, None);
            if !ok(p) {
                planned_misses.push(format!("{}: {}", case.name, cell(p)));
            } else {
                planned_ratio = planned_ratio.min(smin(p) / mstar);
            }
        } else if corridors[c].feasible() {
            // Feasible but thin: the target does not cover it; reported in the tables.
        } else if !matches!(find(c, planned, None), Ok(o) if o.summary.stop_reason == "no_corridor")
        {
            planned_misses.push(format!(
                "{}: expected no_corridor, got {}",
                case.name,
                cell(find(c, planned, None))
            ));
        }
        if ok(find(c, servo, Some(0.0))) != ok(find(c, fixed, None)) {
            servo_k0_mismatch.push(case.name.clone());
        }
        if mstar > 0.05 && c != 0 {
            for k in KS {
                let r = find(c, servo, Some(k));
                if !ok(r) {
                    continue;
                }
                let q = smin(r) / mstar;
                if k >= 115.0 {
                    servo_ratio_hi = servo_ratio_hi.min(q);
                } else if k >= 25.0 && q < servo_ratio_lo {
                    servo_ratio_lo = q;
                    servo_ratio_lo_where = format!("{} at k = {k}", case.name);
                }
            }
        }
    }
    let paper_servo_min = KS
        .iter()
        .map(|&k| smin(find(0, servo, Some(k))))
        .fold(f64::INFINITY, f64::min);
    let paper_servo_tau = find(0, servo, Some(115.0))
        .as_ref()
        .map_or(f64::NAN, |o| o.tau_max_abs_nm);
    let paper_paper = find(0, 0, Some(115.0));
    let barrier_misses: Vec<String> = KS
        .iter()
        .filter(|&&k| k >= 25.0 && !ok(find(0, barrier, Some(k))))
        .map(|k| format!("k = {k}: {}", cell(find(0, barrier, Some(*k)))))
        .collect();
    let yes_no = |b: bool| if b { "met" } else { "**missed**" };
    let list = |v: &[String]| {
        if v.is_empty() {
            "none".to_string()
        } else {
            v.join("; ")
        }
    };
    let mut t_targets = String::from("| target | measured | verdict |\n|---|---|---|\n");
    writeln!(
        t_targets,
        "| servo completes every run with m* > 0.05 at every k ≥ 25 | failures: {} | {} |",
        list(&servo_misses),
        yes_no(servo_misses.is_empty())
    )?;
    writeln!(
        t_targets,
        "| servo at k = 0 completes exactly where fixed-orientation does | scenarios where they differ: {} | {} |",
        list(&servo_k0_mismatch),
        yes_no(servo_k0_mismatch.is_empty())
    )?;
    writeln!(
        t_targets,
        "| servo on the paper's circle: min \\|S\\| ≥ 0.62 at every k | smallest min \\|S\\| over k: {paper_servo_min:.4} | {} |",
        yes_no(paper_servo_min >= 0.62)
    )?;
    writeln!(
        t_targets,
        "| servo on the paper's circle: max \\|τ\\| ≤ 1 N·m at k = 115 (paper's law: 0.046, 3.2 N·m) | {paper_servo_tau:.3} N·m (paper's law here: min \\|S\\| {:.3}, max \\|τ\\| {:.2} N·m) | {} |",
        smin(paper_paper),
        paper_paper.as_ref().map_or(f64::NAN, |o| o.tau_max_abs_nm),
        yes_no(paper_servo_tau <= 1.0)
    )?;
    writeln!(
        t_targets,
        "| servo elsewhere: min \\|S\\| ≥ 0.7·m* for k ≥ 115 | smallest min \\|S\\|/m* (completed runs, m* > 0.05): {servo_ratio_hi:.3} | {} |",
        yes_no(servo_ratio_hi >= 0.7)
    )?;
    writeln!(
        t_targets,
        "| servo at 25 ≤ k < 115 (reported, no target) | smallest min \\|S\\|/m*: {servo_ratio_lo:.3} ({servo_ratio_lo_where}) | — |"
    )?;
    writeln!(
        t_targets,
        "| planned completes every scenario with m* > 0.05 with min \\|S\\| ≥ 0.9·m*, and says no_corridor for the others | failures: {}; smallest min \\|S\\|/m*: {planned_ratio:.3} | {} |",
        list(&planned_misses),
        yes_no(planned_misses.is_empty() && planned_ratio >= 0.9)
    )?;
    writeln!(
        t_targets,
        "| barrier on the paper's circle completes every k ≥ 25 | failures: {} | {} |",
        list(&barrier_misses),
        yes_no(barrier_misses.is_empty())
    )?;
    // Success counts per controller.
    let mut t_counts = String::from(
        "| controller | runs | completed | of them with m* > 0.05 |\n|---|---:|---:|---:|\n",
    );
    for (ci, ctl) in CTLS.iter().enumerate() {
        let mine: Vec<(usize, &Result<Outcome, String>)> = jobs
            .iter()
            .zip(&results)
            .filter(|(j, _)| j.ctl == ci)
            .map(|(j, r)| (j.case, r))
            .collect();
        let done = mine.iter().filter(|(_, r)| ok(r)).count();
        let feas: Vec<_> = mine
            .iter()
            .filter(|(c, _)| corridors[*c].margin() > 0.05)
            .collect();
        let feas_done = feas.iter().filter(|(_, r)| ok(r)).count();
        writeln!(
            t_counts,
            "| {} | {} | {} | {} of {} |",
            ctl.name,
            mine.len(),
            done,
            feas_done,
            feas.len()
        )?;
    }

    // The success matrix.
    let groups: Vec<ColumnGroup> = CTLS
        .iter()
        .map(|c| ColumnGroup {
            name: match c.name {
                "paper + damping 5/s" => "paper, damping 5/s".into(),
                "fixed-orientation" => "fixed α".into(),
                "no-avoidance" => "none".into(),
                other => other.into(),
            },
            columns: if c.kind.uses_k() {
                KS.iter().map(|k| format!("{k}")).collect()
            } else {
                vec![String::new()]
            },
        })
        .collect();
    let cells: Vec<Vec<CellOutcome>> = (0..cases.len())
        .map(|c| {
            let mstar = corridors[c].margin();
            let mut row = Vec::new();
            for (ci, ctl) in CTLS.iter().enumerate() {
                let ks: Vec<Option<f64>> = if ctl.kind.uses_k() {
                    KS.iter().map(|k| Some(*k)).collect()
                } else {
                    vec![None]
                };
                for k in ks {
                    row.push(match find(c, ci, k) {
                        Ok(o) => match o.summary.stop_reason {
                            "completed" => CellOutcome::Completed {
                                quality: (mstar > 0.0).then(|| o.summary.stats.s_min_abs / mstar),
                            },
                            "singularity" => CellOutcome::Singular,
                            "type_i_singularity" => CellOutcome::TypeI,
                            "no_corridor" => CellOutcome::NoCorridor,
                            _ => CellOutcome::OtherFailure,
                        },
                        Err(_) => CellOutcome::OtherFailure,
                    });
                }
            }
            row
        })
        .collect();
    let matrix = SuccessMatrix {
        title: "Which controller gets through: 20 scenarios × 7 controllers × k".into(),
        rows: cases
            .iter()
            .map(|c| c.name.replace(" m/s", "").replace(" m,", ","))
            .collect(),
        groups,
        cells,
    };
    write_success_matrix(&fig_dir, "avoidance_matrix", &matrix, Formats::PNG)?;

    // Corridor maps of two cases where a fixed orientation fails but a corridor exists.
    let mut shown = Vec::new();
    for (c, case) in cases.iter().enumerate() {
        if shown.len() == 2 {
            break;
        }
        if corridors[c].feasible() && !ok(find(c, fixed, None)) {
            let sc = {
                let mut s = case.sc.clone();
                s.controller.kind = ControllerKind::Planned;
                s
            };
            let sim = sc.build(Path::new("."))?;
            let run = RunData::from_run(&sim.run());
            let name = format!("avoidance_corridor_{}", shown.len() + 1);
            let m = sc.manipulator()?;
            let reference = sc.reference(Path::new("."))?;
            let label = format!("planned, ρ = {} rad/m", sc.corridor.max_turn_rad_per_m);
            let ctx = RunContext {
                scenario_name: &case.name,
                controller: &label,
                run_label: "along the planned corridor",
                manipulator: &m,
                mode: sc.manipulator.working_mode,
                alpha0_rad: sc.start.alpha_rad,
                duration_s: sc.run.duration_s,
                compare_with_paper: false,
            };
            corridor_figure(
                &fig_dir,
                &name,
                &ctx,
                &reference,
                &corridors[c].coarse,
                &run,
            )?;
            shown.push(format!(
                "![Corridor of {}](figures/{name}.png)\n\n*{}: the fixed-orientation run ends with {}; the corridor's margin is m* = {:.3}; the planned run (red) {}.*\n",
                case.name,
                case.name,
                cell(find(c, fixed, None)),
                corridors[c].margin(),
                cell(find(c, planned, None))
            ));
        }
    }

    // The paper's circle at ρ = 2/R, with the α that the paper's law (k = 115) and the
    // servo (k = 115) took.
    {
        let sc = Scenario::paper();
        let m = sc.manipulator()?;
        let reference = sc.reference(Path::new("."))?;
        let mut o = sc.corridor_options();
        o.max_turn_rad_per_m = 2.0 / 0.07;
        let g = rrr3::analysis::corridor_grid(&m, sc.manipulator.working_mode, &reference, &o)?;
        let mut servo_sc = sc.clone();
        servo_sc.controller.kind = ControllerKind::Servo;
        let run = RunData::from_run(&servo_sc.build(Path::new("."))?.run());
        let ctx = RunContext {
            scenario_name: "the paper's circle",
            controller: "servo, k = 115 N·m",
            run_label: "with the orientation servo",
            manipulator: &m,
            mode: sc.manipulator.working_mode,
            alpha0_rad: 0.0,
            duration_s: sc.run.duration_s,
            compare_with_paper: true,
        };
        corridor_figure(&fig_dir, "corridor_paper", &ctx, &reference, &g, &run)?;
    }

    let doc = std::fs::read_to_string(&doc_path).unwrap_or_default();
    let doc = replace_block(&doc, "corridors", &t_corr);
    let doc = replace_block(&doc, "targets", &t_targets);
    let doc = replace_block(&doc, "counts", &t_counts);
    let doc = replace_block(&doc, "maps", &shown.join("\n"));
    let doc = replace_block(&doc, "runs", &t_runs);
    std::fs::write(&doc_path, doc)?;
    eprintln!(
        "wrote {}, {} and {}",
        doc_path.display(),
        docs_dir.join("avoidance-runs.csv").display(),
        fig_dir.join("avoidance_matrix.png").display()
    );
    Ok(())
}
