//! `rrr3 run`: a scenario to timeseries.csv, summary.json, scenario.toml and the figures.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use rrr3_geometry::WorkingMode;
use rrr3_plot::{RunContext, RunData, RunFigureOptions, Snapshots, write_run_figures};
use rrr3_sim::{
    ControllerKind, IntegratorKind, KeepRecords, Outcome, PotentialKind, RunDirWriter, RunOptions,
    RunResult, Scenario, Simulation, StopReason, Summary,
};

use crate::common::*;

#[derive(clap::Args)]
pub(crate) struct RunArgs {
    /// Scenario file (TOML); default: the paper's scenario.
    #[arg(long)]
    pub(crate) config: Option<PathBuf>,
    /// Output directory.
    #[arg(long, default_value = "rrr3-out")]
    pub(crate) out: PathBuf,
    /// Avoidance gain k, N·m.
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) k: Option<f64>,
    /// Working mode, e.g. `+,-,+`.
    #[arg(long = "mode", allow_hyphen_values = true)]
    pub(crate) mode: Option<String>,
    /// Potential scale: `det` (|det Jηφ|) or `s` (|S|, eq. 38 as printed).
    #[arg(long, value_enum)]
    pub(crate) potential: Option<CliPotential>,
    /// Control law.
    #[arg(long, value_enum)]
    pub(crate) controller: Option<CliController>,
    /// RK4 step, seconds.
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) dt: Option<f64>,
    /// Output grid of both integrators, seconds (default 0.001: one CSV row per ms); the
    /// summary's extrema are over every step all the same.
    #[arg(long, allow_hyphen_values = true, value_name = "SECONDS")]
    pub(crate) output_interval: Option<f64>,
    /// Integrator.
    #[arg(long, value_enum)]
    pub(crate) integrator: Option<CliIntegrator>,
    /// Simulated duration, seconds.
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) duration: Option<f64>,
    /// Control rate in Hz with a zero-order hold (0: continuous).
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) control_rate: Option<f64>,
    /// No summary table on stdout.
    #[arg(long)]
    pub(crate) quiet: bool,
    /// Do not draw the figures.
    #[arg(long)]
    pub(crate) no_plots: bool,
    /// Also run the same scenario without avoidance (controller no-avoidance) into
    /// OUT/baseline/ and overlay it on the figures.
    #[arg(long)]
    pub(crate) compare_baseline: bool,
    /// Times of the S(x, y) contour snapshots, seconds (default: t = 0 and the run instants
    /// nearest the paper's five snapshot points).
    #[arg(long, allow_hyphen_values = true, value_name = "T1,T2,...")]
    pub(crate) snapshots: Option<String>,
}

pub(crate) fn apply_overrides(sc: &mut Scenario, a: &RunArgs) -> Result<()> {
    if let Some(k) = a.k {
        sc.controller.k_nm = k;
    }
    if let Some(m) = &a.mode {
        let mode: WorkingMode = m.parse()?;
        sc.manipulator.working_mode = mode;
    }
    if let Some(p) = a.potential {
        sc.controller.potential = match p {
            CliPotential::Det => PotentialKind::Det,
            CliPotential::S => PotentialKind::S,
        };
    }
    if let Some(c) = a.controller {
        sc.controller.kind = match c {
            CliController::Paper => ControllerKind::Paper,
            CliController::NoAvoidance => ControllerKind::NoAvoidance,
            CliController::FixedOrientation => ControllerKind::FixedOrientation,
            CliController::Servo => ControllerKind::Servo,
            CliController::Barrier => ControllerKind::Barrier,
            CliController::Planned => ControllerKind::Planned,
        };
    }
    if let Some(dt) = a.dt {
        sc.integrator.dt_s = dt;
    }
    if let Some(o) = a.output_interval {
        sc.integrator.output_interval_s = o;
    }
    if let Some(i) = a.integrator {
        sc.integrator.kind = match i {
            CliIntegrator::Rk4 => IntegratorKind::Rk4,
            CliIntegrator::Dopri5 => IntegratorKind::Dopri5,
        };
    }
    if let Some(d) = a.duration {
        sc.run.duration_s = d;
    }
    if let Some(r) = a.control_rate {
        sc.run.control_rate_hz = r;
    }
    sc.validate()?;
    Ok(())
}

pub(crate) fn cmd_run(a: &RunArgs) -> Result<ExitCode> {
    let (mut sc, base) = load_scenario(a.config.as_deref())?;
    apply_overrides(&mut sc, a)?;
    let snapshots = snapshots_of(a)?;
    let sim = sc.build(&base)?;
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("creating output directory {}", a.out.display()))?;
    eprintln!(
        "rrr3: running scenario {:?} ({}, k = {} N·m, mode {}, {} s) into {}",
        sc.name,
        sim.controller().name(),
        sc.controller.k_nm,
        sc.manipulator.working_mode,
        sc.run.duration_s,
        a.out.display()
    );
    let stop = interrupt_flag()?;
    // The figures draw a bounded, decimated copy; the CSV gets every record as the run goes.
    let keep = if a.no_plots {
        KeepRecords::None
    } else {
        KeepRecords::AtMost(FIGURE_RECORDS)
    };
    let (run, summary) = run_with_progress(&a.out, &sc, &sim, keep, &stop)?;
    if !a.quiet {
        print_summary(&summary);
    }
    eprintln!(
        "rrr3: wrote {}, {} and scenario.toml ({} records)",
        a.out.join("timeseries.csv").display(),
        a.out.join("summary.json").display(),
        summary.records
    );
    let mut was_interrupted = interrupted(&run);
    let baseline = if a.compare_baseline && !was_interrupted {
        let brun = run_baseline(&a.out, &sc, &base, keep, &stop)?;
        was_interrupted |= interrupted(&brun);
        Some(RunData::from_run(&brun))
    } else {
        None
    };
    if was_interrupted {
        eprintln!(
            "rrr3: interrupted at t = {:.4} s; the files hold the run up to there (figures not drawn)",
            summary.stats.t_end_s
        );
        return Ok(exit_interrupted());
    }
    if !a.no_plots {
        draw_figures(&a.out, &sc, &sim, run, baseline.as_ref(), snapshots)?;
    }
    Ok(if summary.status == Outcome::Completed {
        ExitCode::SUCCESS
    } else {
        eprintln!("rrr3: run failed: {}", summary.stop_detail);
        ExitCode::from(1)
    })
}

/// The instants of the S(x, y) snapshots: `--snapshots`, else the paper's.
fn snapshots_of(a: &RunArgs) -> Result<Snapshots> {
    Ok(match &a.snapshots {
        Some(t) => {
            let ts = parse_list(t, "--snapshots")?;
            if let Some(bad) = ts.iter().find(|t| **t < 0.0) {
                bail!("--snapshots: {bad} is negative; times are seconds from the start");
            }
            Snapshots::Times(ts)
        }
        None => Snapshots::Paper,
    })
}

fn interrupted(r: &RunResult) -> bool {
    matches!(r.stop, StopReason::Interrupted { .. })
}

/// [`run_to_files`] with the simulated time on stderr (from one second of wall time on, every
/// half second), the line ended after the run.
fn run_with_progress(
    dir: &Path,
    sc: &Scenario,
    sim: &Simulation,
    keep: KeepRecords,
    stop: &AtomicBool,
) -> Result<(RunResult, Summary)> {
    let clock = Instant::now();
    let mut last = 0.0;
    let total = sc.run.duration_s;
    let mut progress = |t: f64| {
        let w = clock.elapsed().as_secs_f64();
        if w > 1.0 && w - last > 0.5 {
            last = w;
            eprint!("\rrrr3: t = {t:.3} / {total:.3} s");
            let _ = std::io::stderr().flush();
        }
    };
    let done = run_to_files(dir, sc, sim, keep, stop, Some(&mut progress))?;
    if last > 0.0 {
        eprintln!();
    }
    Ok(done)
}

/// `--compare-baseline`: the scenario with the no-avoidance controller, into `out/baseline/`.
fn run_baseline(
    out: &Path,
    sc: &Scenario,
    base: &Path,
    keep: KeepRecords,
    stop: &AtomicBool,
) -> Result<RunResult> {
    let mut bsc = sc.clone();
    bsc.controller.kind = ControllerKind::NoAvoidance;
    let bsim = bsc.build(base)?;
    let dir = out.join("baseline");
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let (brun, bs) = run_to_files(&dir, &bsc, &bsim, keep, stop, None)?;
    eprintln!(
        "rrr3: baseline (no-avoidance): {}; written to {}",
        bs.stop_detail,
        dir.display()
    );
    Ok(brun)
}

/// The run's figures into `out`: the analysis layer computes the maps, plot draws them.
fn draw_figures(
    out: &Path,
    sc: &Scenario,
    sim: &Simulation,
    run: RunResult,
    baseline: Option<&RunData>,
    snapshots: Snapshots,
) -> Result<()> {
    let clock = Instant::now();
    let data = RunData {
        status: rrr3_plot::RunStatus::of(&run.stop),
        records: run.records,
    };
    let label = controller_label(sc);
    let ctx = sim_context(sc, sim, &label);
    let opts = RunFigureOptions {
        snapshots,
        ..RunFigureOptions::paper()
    };
    let spec = opts.map_spec(&ctx, &data, baseline)?;
    let maps = rrr3_analysis::run_maps(ctx.manipulator, ctx.mode, sim.reference(), &spec)?;
    let figs = write_run_figures(out, &ctx, &data, baseline, &maps, &opts)?;
    eprintln!(
        "rrr3: wrote {} figures (SVG and PNG) into {} in {:.2} s",
        figs.len(),
        out.display(),
        clock.elapsed().as_secs_f64()
    );
    Ok(())
}

/// Runs `sim` into the run directory `dir` (`rrr3_sim::RunDirWriter`): scenario.toml first,
/// then the records streamed to timeseries.csv as the run goes, then summary.json. The result keeps `keep` of the records.
pub(crate) fn run_to_files(
    dir: &Path,
    sc: &Scenario,
    sim: &Simulation,
    keep: KeepRecords,
    interrupt: &AtomicBool,
    progress: Option<&mut dyn FnMut(f64)>,
) -> Result<(RunResult, Summary)> {
    let mut files = RunDirWriter::create(dir, sc)?;
    #[allow(
        clippy::needless_match,
        reason = "the match re-borrows: it shortens the closure's lifetime to this call's, which `&mut dyn` (invariant in it) does not do by itself"
    )]
    let progress: Option<&mut dyn FnMut(f64)> = match progress {
        Some(p) => Some(p),
        None => None,
    };
    let run = sim.run_with(RunOptions {
        keep,
        sink: Some(&mut files),
        progress,
        interrupt: Some(interrupt),
    })?;
    let summary = Summary::of(&run);
    files.finish(&summary, sc)?;
    Ok((run, summary))
}

/// A run for a figure (`atlas`, `animate`): a bounded, decimated copy of its records.
pub(crate) fn run_for_figure(sim: &Simulation) -> RunData {
    let opts = RunOptions {
        keep: KeepRecords::AtMost(FIGURE_RECORDS),
        ..RunOptions::keep_all()
    };
    match sim.run_with(opts) {
        Ok(run) => RunData::from_run(&run),
        // Only a sink can fail, and there is none.
        Err(e) => unreachable!("a run without a sink failed: {e}"),
    }
}

/// The figures' view of a built simulation.
pub(crate) fn sim_context<'a>(
    sc: &'a Scenario,
    sim: &'a Simulation,
    label: &'a str,
) -> RunContext<'a> {
    run_context(sc, label, sim.model().manipulator(), sim.mode())
}

pub(crate) fn print_summary(s: &Summary) {
    println!("status            {} ({})", s.status, s.stop_detail);
    println!("t_end             {:.4} s", s.stats.t_end_s);
    println!(
        "alpha range       [{:.4}, {:.4}] rad = [{:.2}, {:.2}] deg",
        s.stats.alpha_min_rad,
        s.stats.alpha_max_rad,
        s.stats.alpha_min_rad.to_degrees(),
        s.stats.alpha_max_rad.to_degrees()
    );
    println!(
        "min |S|           {:.4e} at t = {:.4} s",
        s.stats.s_min_abs, s.stats.t_s_min_abs_s
    );
    println!("max |e|           {:.3e} m", s.stats.e_max_m);
    for j in 0..3 {
        println!(
            "tau{}              [{:+.4}, {:+.4}] N·m   max |tau_s| {:.4} N·m",
            j + 1,
            s.stats.tau_min_nm[j],
            s.stats.tau_max_nm[j],
            s.stats.tau_s_max_abs_nm[j]
        );
    }
    println!(
        "loop residual     {:.2e} m (max)",
        s.stats.loop_residual_max
    );
    println!(
        "energy residual   {:.2e} J (max |ΔT − ∫τ·θ̇ dt|)",
        s.stats.energy_residual_j
    );
    println!(
        "steps             {} ({} evaluations) in {:.3} s wall",
        s.steps, s.evaluations, s.wall_time_s
    );
}
