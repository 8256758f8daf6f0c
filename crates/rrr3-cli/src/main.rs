//! The `rrr3` command: `ik`, `fk`, `run`, `init`, `atlas`, `animate`, `sweep`, `corridor`.

// First: its `println!`/`eprintln!` shadow the standard ones in every module below.
#[macro_use]
mod out;
mod corridor;
mod sweep;

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use anyhow::{Context, Result, anyhow, bail};
use clap::{Parser, Subcommand, ValueEnum};
use nalgebra::Vector3;
use rrr3_analysis::{MAX_RESOLUTION, Region};
use rrr3_control::Reference;
use rrr3_geometry::{
    Manipulator, Pose, Trig, WorkingMode, closure, forward_kinematics_all, inverse_kinematics,
};
use rrr3_plot::{
    AnimationOptions, AtlasOptions, Formats, RunContext, RunData, RunFigureOptions, Snapshots,
    write_animation, write_atlas_modes, write_atlas_path, write_atlas_xy, write_run_figures,
};
use rrr3_sim::{
    ControllerKind, CsvWriter, IntegratorKind, KeepRecords, Outcome, PAPER_TEMPLATE, PotentialKind,
    RunOptions, RunResult, Scenario, Simulation, StopReason, Summary, write_summary,
};
use serde_json::json;

#[derive(Parser)]
#[command(
    name = "rrr3",
    version,
    about = "Planar 3-RRR parallel manipulator: kinematics, dynamics, singularity-avoiding control",
    long_about = "Planar 3-RRR parallel manipulator: kinematics, dynamics, singularity-avoiding control.\n\n\
        `rrr3 run` with no arguments reproduces the paper's section 5 (Nasa & Bandyopadhyay) into ./rrr3-out/.\n\
        `rrr3 init` writes that scenario as a commented TOML file to edit and run with --config."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Inverse kinematics of a pose (centroid x, y and orientation α).
    Ik {
        /// The pose `X,Y,ALPHA` (metres, radians; degrees with --deg).
        #[arg(long, allow_hyphen_values = true, value_name = "X,Y,ALPHA")]
        pose: String,
        /// Working mode (`+-+`, `+,-,+`) or `all` for the eight modes. Default: the scenario's.
        #[arg(long, allow_hyphen_values = true)]
        modes: Option<String>,
        /// Angles in degrees (input and table).
        #[arg(long)]
        deg: bool,
        /// JSON output.
        #[arg(long)]
        json: bool,
        /// Take the manipulator from a scenario file (default: the paper's).
        #[arg(long)]
        config: Option<PathBuf>,
    },
    /// Forward kinematics: every assembly mode for given active angles.
    Fk {
        /// Active angles `T1,T2,T3` (radians; degrees with --deg).
        #[arg(long, allow_hyphen_values = true, value_name = "T1,T2,T3")]
        theta: String,
        /// Angles in degrees (input and table).
        #[arg(long)]
        deg: bool,
        /// JSON output.
        #[arg(long)]
        json: bool,
        /// Take the manipulator from a scenario file (default: the paper's).
        #[arg(long)]
        config: Option<PathBuf>,
    },
    /// Run a scenario (default: the paper's circle) and write timeseries.csv, summary.json,
    /// scenario.toml and the figures (SVG and PNG; see docs/figures.md).
    Run(RunArgs),
    /// The singularity atlas: S(x, y) at one α and working mode, all eight modes, and |S|
    /// over (path position, α) with the α the controller took.
    Atlas(AtlasArgs),
    /// Animate a run as a GIF: legs, platform, path, trace and the moving S = 0 curve.
    Animate(AnimateArgs),
    /// Run a scenario over a grid of values of any scenario keys (`--set KEY=VALUES`,
    /// repeatable) on all cores, or one shard of it, and tabulate where it works; `--out`
    /// writes sweep.csv, sweep.json and the figures; `rrr3 sweep merge` joins shards.
    Sweep(sweep::SweepArgs),
    /// The orientation corridor: whether any orientation profile takes the scenario's path
    /// through without meeting S = 0, with what margin, and where it is tightest (exit 0 if
    /// a corridor exists, 1 if none does).
    Corridor(corridor::CorridorArgs),
    /// Write the paper's scenario as a commented TOML file (`-` for stdout).
    Init {
        /// Where to write it.
        #[arg(default_value = "rrr3-scenario.toml")]
        file: PathBuf,
        /// Overwrite an existing file.
        #[arg(long)]
        force: bool,
    },
}

/// Exit status of a command ended by a signal, as shells report it: 128 + the signal (130
/// for Ctrl-C, 143 for SIGTERM).
pub(crate) fn exit_interrupted() -> ExitCode {
    let sig = SIGNAL.load(Ordering::Relaxed);
    ExitCode::from(128 + u8::try_from(sig).unwrap_or(2).min(127))
}

/// The signal that set the interrupt flag (SIGINT unless SIGTERM came).
static SIGNAL: std::sync::LazyLock<Arc<std::sync::atomic::AtomicUsize>> =
    std::sync::LazyLock::new(|| Arc::new(std::sync::atomic::AtomicUsize::new(2)));

/// Records the figures of a run keep at most: a decimated copy, whatever the run's length
/// (the CSV has every record).
const FIGURE_RECORDS: usize = 20_000;

/// The Ctrl-C / SIGTERM handlers of a long command (`run`, `sweep`): the first signal sets
/// the flag, and the run stops at its next step, writes its files and says `interrupted`; a
/// second one ends the process at once (status 130 for SIGINT, 143 for SIGTERM).
pub(crate) fn interrupt_flag() -> Result<Arc<AtomicBool>> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let flag = Arc::new(AtomicBool::new(false));
    for (sig, code) in [(SIGINT, 130), (SIGTERM, 143)] {
        // In this order: the shutdown sees the flag as the earlier signal left it.
        signal_hook::flag::register_conditional_shutdown(sig, code, Arc::clone(&flag))
            .context("installing the signal handler")?;
        signal_hook::flag::register_usize(sig, Arc::clone(&SIGNAL), sig as usize)
            .context("installing the signal handler")?;
        signal_hook::flag::register(sig, Arc::clone(&flag))
            .context("installing the signal handler")?;
    }
    Ok(flag)
}

#[derive(Clone, Copy, ValueEnum)]
enum CliController {
    Paper,
    NoAvoidance,
    FixedOrientation,
    Servo,
    Barrier,
    Planned,
}

#[derive(Clone, Copy, ValueEnum)]
enum CliPotential {
    Det,
    S,
}

#[derive(Clone, Copy, ValueEnum)]
enum CliIntegrator {
    Rk4,
    Dopri5,
}

#[derive(clap::Args)]
struct RunArgs {
    /// Scenario file (TOML); default: the paper's scenario.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Output directory.
    #[arg(long, default_value = "rrr3-out")]
    out: PathBuf,
    /// Avoidance gain k, N·m.
    #[arg(long, allow_hyphen_values = true)]
    k: Option<f64>,
    /// Working mode, e.g. `+,-,+`.
    #[arg(long, allow_hyphen_values = true)]
    modes: Option<String>,
    /// Potential scale: `det` (|det Jηφ|) or `s` (|S|, eq. 38 as printed).
    #[arg(long, value_enum)]
    potential: Option<CliPotential>,
    /// Control law.
    #[arg(long, value_enum)]
    controller: Option<CliController>,
    /// RK4 step, seconds.
    #[arg(long, allow_hyphen_values = true)]
    dt: Option<f64>,
    /// Output grid of both integrators, seconds (default 0.001: one CSV row per ms); the
    /// summary's extrema are over every step all the same.
    #[arg(long, allow_hyphen_values = true, value_name = "SECONDS")]
    output_interval: Option<f64>,
    /// Integrator.
    #[arg(long, value_enum)]
    integrator: Option<CliIntegrator>,
    /// Simulated duration, seconds.
    #[arg(long, allow_hyphen_values = true)]
    duration: Option<f64>,
    /// Control rate in Hz with a zero-order hold (0: continuous).
    #[arg(long, allow_hyphen_values = true)]
    control_rate: Option<f64>,
    /// No summary table on stdout.
    #[arg(long)]
    quiet: bool,
    /// Do not draw the figures.
    #[arg(long)]
    no_plots: bool,
    /// Also run the same scenario without avoidance (controller no-avoidance) into
    /// OUT/baseline/ and overlay it on the figures.
    #[arg(long)]
    compare_baseline: bool,
    /// Times of the S(x, y) contour snapshots, seconds (default: t = 0 and the run instants
    /// nearest the paper's five snapshot points).
    #[arg(long, allow_hyphen_values = true, value_name = "T1,T2,...")]
    snapshots: Option<String>,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum AtlasWhat {
    /// S(x, y) at one α in the scenario's (or --mode) working mode.
    Xy,
    /// S(x, y) at one α in all eight working modes.
    Modes,
    /// |S| over (distance along the path, α) with the controller's α on top.
    Path,
}

#[derive(clap::Args)]
struct AtlasArgs {
    /// Scenario file (TOML) for the manipulator, working mode and path; default: the paper's.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Output directory.
    #[arg(long, default_value = "rrr3-atlas")]
    out: PathBuf,
    /// Orientation α of the S(x, y) maps, radians (degrees with --deg); default: the
    /// scenario's start α.
    #[arg(long, allow_hyphen_values = true)]
    alpha: Option<f64>,
    /// --alpha is in degrees.
    #[arg(long)]
    deg: bool,
    /// Working mode, e.g. `+-+`; default: the scenario's.
    #[arg(long, allow_hyphen_values = true)]
    mode: Option<String>,
    /// Grid nodes per side (the eight-mode figure uses at most 200, the path map at most 360).
    #[arg(long, default_value_t = 400)]
    resolution: usize,
    /// Region of the S(x, y) maps `X0,X1,Y0,Y1` in metres; default: the workspace.
    #[arg(long, allow_hyphen_values = true, value_name = "X0,X1,Y0,Y1")]
    region: Option<String>,
    /// Which figures (comma-separated); default: all three.
    #[arg(long, value_enum, value_delimiter = ',')]
    what: Vec<AtlasWhat>,
    /// Take the α the controller took from this run directory (written by `rrr3 run`)
    /// instead of running the scenario.
    #[arg(long)]
    run: Option<PathBuf>,
    /// Draw the path map without any run's α.
    #[arg(long)]
    no_run: bool,
    /// PNG only (no SVG).
    #[arg(long)]
    png_only: bool,
}

#[derive(clap::Args)]
struct AnimateArgs {
    /// A run directory written by `rrr3 run` (timeseries.csv, scenario.toml); without it the
    /// scenario (--config, default: the paper's) is run first.
    #[arg(long, conflicts_with = "config")]
    run: Option<PathBuf>,
    /// Scenario file (TOML) to run and animate.
    #[arg(long)]
    config: Option<PathBuf>,
    /// The GIF to write; default: RUN/animation.gif, or rrr3-animation.gif.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Number of frames.
    #[arg(long, default_value_t = 80)]
    frames: usize,
    /// Frame width and height, pixels.
    #[arg(long, default_value_t = 400)]
    size: u32,
    /// Delay between frames, hundredths of a second.
    #[arg(long, default_value_t = 4)]
    delay_cs: u16,
    /// Grid nodes per side for the S = 0 curve.
    #[arg(long, default_value_t = 150)]
    resolution: usize,
}

fn parse_triple(text: &str, what: &str) -> Result<[f64; 3]> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        bail!("{what}: expected three comma-separated numbers, got {text:?}");
    }
    let mut out = [0.0; 3];
    for (i, p) in parts.iter().enumerate() {
        let v: f64 = p
            .parse()
            .map_err(|_| anyhow!("{what}: {p:?} is not a number"))?;
        if !v.is_finite() {
            bail!("{what}: {p:?} is not finite");
        }
        out[i] = v;
    }
    Ok(out)
}

fn parse_list(text: &str, what: &str) -> Result<Vec<f64>> {
    let mut out = Vec::new();
    for p in text.split(',').map(str::trim) {
        let v: f64 = p
            .parse()
            .map_err(|_| anyhow!("{what}: {p:?} is not a number"))?;
        if !v.is_finite() {
            bail!("{what}: {p:?} is not finite");
        }
        out.push(v);
    }
    Ok(out)
}

fn load_scenario(config: Option<&Path>) -> Result<(Scenario, PathBuf)> {
    match config {
        Some(p) => {
            let sc = Scenario::from_file(p)?;
            let dir = p
                .parent()
                .map(Path::to_path_buf)
                .unwrap_or_else(|| PathBuf::from("."));
            Ok((sc, dir))
        }
        None => Ok((Scenario::paper(), PathBuf::from("."))),
    }
}

fn angle_out(x: f64, deg: bool) -> f64 {
    if deg { x.to_degrees() } else { x }
}

fn cmd_ik(
    pose: &str,
    modes: Option<&str>,
    deg: bool,
    json_out: bool,
    config: Option<&Path>,
) -> Result<()> {
    let (sc, _) = load_scenario(config)?;
    let m = sc.manipulator()?;
    let [x, y, a] = parse_triple(pose, "--pose")?;
    let alpha = if deg { a.to_radians() } else { a };
    let pose = Pose {
        x_m: x,
        y_m: y,
        alpha_rad: alpha,
    };
    let all = matches!(modes, Some("all"));
    let list: Vec<WorkingMode> = match modes {
        Some("all") => WorkingMode::all().to_vec(),
        Some(s) => vec![s.parse()?],
        None => vec![sc.working_mode()?],
    };
    let mut items = Vec::new();
    for mode in list {
        let q = match inverse_kinematics(&m, &pose, mode) {
            Ok(q) => q,
            Err(e) if !all => return Err(e.into()),
            Err(e) => return Err(anyhow!("mode {mode}: {e}")),
        };
        let t = Trig::new(&q);
        let s = closure::singularity_s(&t);
        let det = closure::j_eta_phi(&m, &t).determinant();
        items.push((mode, q, s, det, closure::type_i_measure(&t)));
    }
    if json_out {
        let v: Vec<_> = items
            .iter()
            .map(|(mode, q, s, det, t1)| {
                json!({
                    "theta_rad": [q.theta[0], q.theta[1], q.theta[2]],
                    "phi_rad": [q.phi[0], q.phi[1], q.phi[2]],
                    "alpha_rad": q.alpha,
                    "modes": mode.to_string(),
                    "s": s,
                    "det_j_eta_phi": det,
                    "type_i_measure": t1,
                    "x_m": x,
                    "y_m": y,
                })
            })
            .collect();
        let out = if all { json!(v) } else { v[0].clone() };
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        let u = if deg { "deg" } else { "rad" };
        println!(
            "IK of (x, y, α) = ({x} m, {y} m, {} {u})",
            angle_out(alpha, deg)
        );
        println!(
            "{:<5} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>11} {:>12}",
            "mode",
            format!("θ1 {u}"),
            format!("θ2 {u}"),
            format!("θ3 {u}"),
            format!("φ1 {u}"),
            format!("φ2 {u}"),
            format!("φ3 {u}"),
            "S",
            "det Jηφ"
        );
        for (mode, q, s, det, _) in &items {
            println!(
                "{:<5} {:>10.5} {:>10.5} {:>10.5} {:>10.5} {:>10.5} {:>10.5} {:>11.4e} {:>12.4e}",
                mode.to_string(),
                angle_out(q.theta[0], deg),
                angle_out(q.theta[1], deg),
                angle_out(q.theta[2], deg),
                angle_out(q.phi[0], deg),
                angle_out(q.phi[1], deg),
                angle_out(q.phi[2], deg),
                s,
                det
            );
        }
    }
    Ok(())
}

fn cmd_fk(theta: &str, deg: bool, json_out: bool, config: Option<&Path>) -> Result<()> {
    let (sc, _) = load_scenario(config)?;
    let m: Manipulator = sc.manipulator()?;
    let mut th = parse_triple(theta, "--theta")?;
    if deg {
        th.iter_mut().for_each(|v| *v = v.to_radians());
    }
    let (sols, info) = forward_kinematics_all(&m, &Vector3::from(th))?;
    if json_out {
        let v: Vec<_> = sols
            .iter()
            .map(|s| {
                json!({
                    "phi_rad": [s.config.phi[0], s.config.phi[1], s.config.phi[2]],
                    "alpha_rad": s.config.alpha,
                    "x_m": s.centroid_m[0],
                    "y_m": s.centroid_m[1],
                    "modes": s.mode.to_string(),
                    "s": s.s,
                    "residual": s.residual,
                })
            })
            .collect();
        let out = json!({
            "theta_rad": th,
            "solutions": v,
            "polynomial_degree": info.degree,
            "alpha_shift_rad": info.alpha_shift_rad,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        let u = if deg { "deg" } else { "rad" };
        println!(
            "FK of θ = ({:.6}, {:.6}, {:.6}) {u}: {} real assembly mode(s) (degree-{} polynomial)",
            angle_out(th[0], deg),
            angle_out(th[1], deg),
            angle_out(th[2], deg),
            sols.len(),
            info.degree
        );
        if !sols.is_empty() {
            println!(
                "{:>2} {:<5} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>11} {:>9}",
                "#",
                "mode",
                "x m",
                "y m",
                format!("α {u}"),
                format!("φ1 {u}"),
                format!("φ2 {u}"),
                format!("φ3 {u}"),
                "S",
                "|η|"
            );
        }
        for (i, s) in sols.iter().enumerate() {
            println!(
                "{:>2} {:<5} {:>10.6} {:>10.6} {:>10.5} {:>10.5} {:>10.5} {:>10.5} {:>11.4e} {:>9.1e}",
                i + 1,
                s.mode.to_string(),
                s.centroid_m[0],
                s.centroid_m[1],
                angle_out(s.config.alpha, deg),
                angle_out(s.config.phi[0], deg),
                angle_out(s.config.phi[1], deg),
                angle_out(s.config.phi[2], deg),
                s.s,
                s.residual
            );
        }
    }
    Ok(())
}

fn apply_overrides(sc: &mut Scenario, a: &RunArgs) -> Result<()> {
    if let Some(k) = a.k {
        sc.controller.k_nm = k;
    }
    if let Some(m) = &a.modes {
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
        // The flag is the output grid: it replaces an old file's `run.record_every`.
        sc.run.record_every = None;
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

fn cmd_run(a: &RunArgs) -> Result<ExitCode> {
    let (mut sc, base) = load_scenario(a.config.as_deref())?;
    apply_overrides(&mut sc, a)?;
    let snapshots = match &a.snapshots {
        Some(t) => {
            let ts = parse_list(t, "--snapshots")?;
            if let Some(bad) = ts.iter().find(|t| **t < 0.0) {
                bail!("--snapshots: {bad} is negative; times are seconds from the start");
            }
            Snapshots::Times(ts)
        }
        None => Snapshots::Paper,
    };
    let sim = sc.build(&base)?;
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("creating output directory {}", a.out.display()))?;
    eprintln!(
        "rrr3: running scenario {:?} ({}, k = {} N·m, mode {}, {} s) into {}",
        sc.name,
        sim.controller.name(),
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
    let (run, summary) = run_to_files(&a.out, &sc, &sim, keep, &stop, Some(&mut progress))?;
    if last > 0.0 {
        eprintln!();
    }
    if !a.quiet {
        print_summary(&summary);
    }
    eprintln!(
        "rrr3: wrote {}, {} and scenario.toml ({} records)",
        a.out.join("timeseries.csv").display(),
        a.out.join("summary.json").display(),
        summary.records
    );
    let interrupted = |r: &RunResult| matches!(r.stop, StopReason::Interrupted { .. });
    let mut was_interrupted = interrupted(&run);
    let baseline = if a.compare_baseline && !was_interrupted {
        let mut bsc = sc.clone();
        bsc.controller.kind = ControllerKind::NoAvoidance;
        let bsim = bsc.build(&base)?;
        let dir = a.out.join("baseline");
        std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
        let (brun, bs) = run_to_files(&dir, &bsc, &bsim, keep, &stop, None)?;
        eprintln!(
            "rrr3: baseline (no-avoidance): {}; written to {}",
            bs.stop_detail,
            dir.display()
        );
        was_interrupted |= interrupted(&brun);
        Some(RunData::from_run(&brun))
    } else {
        None
    };
    if was_interrupted {
        eprintln!(
            "rrr3: interrupted at t = {:.4} s; the files hold the run up to there (figures not drawn)",
            summary.t_end_s
        );
        return Ok(exit_interrupted());
    }
    if !a.no_plots {
        let clock = Instant::now();
        let data = RunData {
            status: rrr3_plot::RunStatus::of(&run.stop),
            records: run.records,
        };
        let label = controller_label(&sc);
        let ctx = sim_context(&sc, &sim, &label);
        let opts = RunFigureOptions {
            snapshots,
            ..RunFigureOptions::paper()
        };
        let figs = write_run_figures(&a.out, &ctx, &data, baseline.as_ref(), &opts)?;
        eprintln!(
            "rrr3: wrote {} figures (SVG and PNG) into {} in {:.2} s",
            figs.len(),
            a.out.display(),
            clock.elapsed().as_secs_f64()
        );
    }
    Ok(if summary.status == Outcome::Completed {
        ExitCode::SUCCESS
    } else {
        eprintln!("rrr3: run failed: {}", summary.stop_detail);
        ExitCode::from(1)
    })
}

/// Runs `sim` into `dir`: scenario.toml first, then the records streamed to timeseries.csv
/// as the run goes, then summary.json. The result keeps `keep` of the records.
fn run_to_files(
    dir: &Path,
    sc: &Scenario,
    sim: &Simulation,
    keep: KeepRecords,
    interrupt: &AtomicBool,
    progress: Option<&mut dyn FnMut(f64)>,
) -> Result<(RunResult, Summary)> {
    std::fs::write(dir.join("scenario.toml"), sc.to_toml()?)
        .with_context(|| format!("writing {}", dir.join("scenario.toml").display()))?;
    let mut csv = CsvWriter::create(&dir.join("timeseries.csv"))?;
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
        sink: Some(&mut csv),
        progress,
        interrupt: Some(interrupt),
    })?;
    csv.finish()?;
    let summary = Summary::of(&run);
    write_summary(&dir.join("summary.json"), &summary, sc)?;
    Ok((run, summary))
}

/// A run for a figure (`atlas`, `animate`): a bounded, decimated copy of its records.
fn run_for_figure(sim: &Simulation) -> RunData {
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

/// How the figures' subtitles name the control law.
fn controller_label(sc: &Scenario) -> String {
    let c = &sc.controller;
    match c.kind {
        ControllerKind::Paper => format!(
            "paper controller, k = {} N·m, P = {}",
            c.k_nm,
            match c.potential {
                PotentialKind::Det => "|det Jηφ|",
                PotentialKind::S => "|S|",
            }
        ),
        ControllerKind::NoAvoidance => "no-avoidance controller".into(),
        ControllerKind::FixedOrientation => "fixed-orientation controller".into(),
        ControllerKind::Servo => format!("orientation servo, k = {} N·m", c.k_nm),
        ControllerKind::Barrier => format!(
            "log-barrier controller, k = {} N·m, c = {} /s",
            c.k_nm,
            c.null_damping_per_s
                .unwrap_or(rrr3_sim::BARRIER_NULL_DAMPING_PER_S)
        ),
        ControllerKind::Planned => format!(
            "planned (corridor, ρ = {} rad/m)",
            sc.corridor.max_turn_rad_per_m
        ),
    }
}

/// How the figures' legends name a run of this scenario's controller.
fn run_label(sc: &Scenario) -> &'static str {
    match sc.controller.kind {
        ControllerKind::Paper if sc.controller.k_nm > 0.0 => "with avoidance",
        ControllerKind::Paper => "with avoidance at k = 0",
        ControllerKind::NoAvoidance => "without avoidance",
        ControllerKind::FixedOrientation => "at fixed orientation",
        ControllerKind::Servo => "with the orientation servo",
        ControllerKind::Barrier => "with the log barrier",
        ControllerKind::Planned => "along the planned corridor",
    }
}

/// The figures' view of a built simulation.
fn sim_context<'a>(sc: &'a Scenario, sim: &'a Simulation, label: &'a str) -> RunContext<'a> {
    RunContext {
        scenario_name: &sc.name,
        controller: label,
        run_label: run_label(sc),
        manipulator: sim.model.manipulator(),
        mode: sim.mode,
        reference: &sim.reference,
        alpha0_rad: sim.start.alpha,
        duration_s: sc.run.duration_s,
    }
}

/// What the atlas and the animation need from a scenario, owned.
struct ScenarioParts {
    manipulator: Manipulator,
    mode: WorkingMode,
    reference: Reference,
    label: String,
}

impl ScenarioParts {
    fn of(sc: &Scenario, base: &Path) -> Result<Self> {
        sc.validate()?;
        Ok(Self {
            manipulator: sc.manipulator()?,
            mode: sc.working_mode()?,
            reference: sc.reference(base)?,
            label: controller_label(sc),
        })
    }
    fn context<'a>(&'a self, sc: &'a Scenario) -> RunContext<'a> {
        RunContext {
            scenario_name: &sc.name,
            controller: &self.label,
            run_label: run_label(sc),
            manipulator: &self.manipulator,
            mode: self.mode,
            reference: &self.reference,
            alpha0_rad: sc.start.alpha_rad,
            duration_s: sc.run.duration_s,
        }
    }
}

fn cmd_atlas(a: &AtlasArgs) -> Result<()> {
    let (mut sc, base) = load_scenario(a.config.as_deref())?;
    if let Some(m) = &a.mode {
        let mode: WorkingMode = m.parse()?;
        sc.manipulator.working_mode = mode;
    }
    let parts = ScenarioParts::of(&sc, &base)?;
    let ctx = parts.context(&sc);
    let alpha = match a.alpha {
        Some(v) if a.deg => v.to_radians(),
        Some(v) => v,
        None => sc.start.alpha_rad,
    };
    if !alpha.is_finite() {
        bail!("--alpha: {alpha} is not finite");
    }
    let region = match &a.region {
        Some(text) => {
            let v = parse_list(text, "--region")?;
            if v.len() != 4 {
                bail!("--region: expected four numbers X0,X1,Y0,Y1, got {text:?}");
            }
            let r = Region {
                x_min: v[0],
                x_max: v[1],
                y_min: v[2],
                y_max: v[3],
            };
            r.validate()?;
            Some(r)
        }
        None => None,
    };
    if !(2..=MAX_RESOLUTION).contains(&a.resolution) {
        bail!(
            "--resolution: {} is out of range 2 ..= {}",
            a.resolution,
            MAX_RESOLUTION
        );
    }
    let formats = if a.png_only {
        Formats::PNG
    } else {
        Formats::BOTH
    };
    let what = if a.what.is_empty() {
        vec![AtlasWhat::Xy, AtlasWhat::Modes, AtlasWhat::Path]
    } else {
        a.what.clone()
    };
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("creating output directory {}", a.out.display()))?;
    let opts = AtlasOptions {
        alpha_rad: alpha,
        resolution: a.resolution,
        region,
        formats,
    };
    let mut written = Vec::new();
    if what.contains(&AtlasWhat::Xy) {
        written.push(write_atlas_xy(&a.out, &ctx, &opts)?);
    }
    if what.contains(&AtlasWhat::Modes) {
        let o = AtlasOptions {
            resolution: a.resolution.min(200),
            ..opts
        };
        written.push(write_atlas_modes(&a.out, &ctx, &o)?);
    }
    if what.contains(&AtlasWhat::Path) {
        let run = if a.no_run {
            None
        } else if let Some(dir) = &a.run {
            Some(RunData::read_dir(dir)?)
        } else {
            let sim = sc.build(&base)?;
            Some(run_for_figure(&sim))
        };
        written.push(write_atlas_path(
            &a.out,
            &ctx,
            run.as_ref(),
            None,
            a.resolution.min(360),
            formats,
        )?);
    }
    for f in &written {
        for p in f.svg.iter().chain(f.png.iter()) {
            println!("{}", p.display());
        }
    }
    eprintln!(
        "rrr3: wrote {} atlas figure(s) into {}",
        written.len(),
        a.out.display()
    );
    Ok(())
}

fn cmd_animate(a: &AnimateArgs) -> Result<()> {
    let opts = AnimationOptions {
        size_px: a.size,
        frames: a.frames,
        frame_delay_cs: a.delay_cs,
        contour_resolution: a.resolution,
    };
    opts.validate()?;
    let (sc, base, run) = match &a.run {
        Some(dir) => {
            let file = dir.join("scenario.toml");
            let sc = Scenario::from_file(&file)?;
            // A relative CSV path in the scenario is resolved from the run directory.
            (sc, dir.clone(), RunData::read_dir(dir)?)
        }
        None => {
            let (sc, base) = load_scenario(a.config.as_deref())?;
            let sim = sc.build(&base)?;
            let run = run_for_figure(&sim);
            (sc, base, run)
        }
    };
    let parts = ScenarioParts::of(&sc, &base)?;
    let ctx = parts.context(&sc);
    let out = match (&a.out, &a.run) {
        (Some(o), _) => o.clone(),
        (None, Some(dir)) => dir.join("animation.gif"),
        (None, None) => PathBuf::from("rrr3-animation.gif"),
    };
    let info = write_animation(&out, &ctx, &run, &opts)?;
    eprintln!(
        "rrr3: wrote {} ({} frames of {}x{} px, {:.2} MB){}",
        out.display(),
        info.frames,
        info.size_px.0,
        info.size_px.1,
        info.bytes as f64 / 1e6,
        if run.status.failed() {
            format!(
                "; the run failed: {}",
                match &run.status {
                    rrr3_plot::RunStatus::Failed { detail, .. } => detail.as_str(),
                    rrr3_plot::RunStatus::Completed => "",
                }
            )
        } else {
            String::new()
        }
    );
    Ok(())
}

fn print_summary(s: &Summary) {
    println!("status            {} ({})", s.status, s.stop_detail);
    println!("t_end             {:.4} s", s.t_end_s);
    println!(
        "alpha range       [{:.4}, {:.4}] rad = [{:.2}, {:.2}] deg",
        s.alpha_min_rad,
        s.alpha_max_rad,
        s.alpha_min_rad.to_degrees(),
        s.alpha_max_rad.to_degrees()
    );
    println!(
        "min |S|           {:.4e} at t = {:.4} s",
        s.s_min_abs, s.t_s_min_abs_s
    );
    println!("max |e|           {:.3e} m", s.e_max_m);
    for j in 0..3 {
        println!(
            "tau{}              [{:+.4}, {:+.4}] N·m   max |tau_s| {:.4} N·m",
            j + 1,
            s.tau_min_nm[j],
            s.tau_max_nm[j],
            s.tau_s_max_abs_nm[j]
        );
    }
    println!("loop residual     {:.2e} m (max)", s.loop_residual_max);
    println!(
        "energy residual   {:.2e} J (max |ΔT − ∫τ·θ̇ dt|)",
        s.energy_residual_j
    );
    println!(
        "steps             {} ({} evaluations) in {:.3} s wall",
        s.steps, s.evaluations, s.wall_time_s
    );
}

fn cmd_init(file: &Path, force: bool) -> Result<()> {
    if file == Path::new("-") {
        print!("{PAPER_TEMPLATE}");
        return Ok(());
    }
    if file.exists() && !force {
        bail!("{} exists; use --force to overwrite", file.display());
    }
    std::fs::write(file, PAPER_TEMPLATE).with_context(|| format!("writing {}", file.display()))?;
    eprintln!(
        "rrr3: wrote the paper's scenario to {}; run it with `rrr3 run --config {}`",
        file.display(),
        file.display()
    );
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let res = match &cli.command {
        Command::Ik {
            pose,
            modes,
            deg,
            json,
            config,
        } => cmd_ik(pose, modes.as_deref(), *deg, *json, config.as_deref())
            .map(|()| ExitCode::SUCCESS),
        Command::Fk {
            theta,
            deg,
            json,
            config,
        } => cmd_fk(theta, *deg, *json, config.as_deref()).map(|()| ExitCode::SUCCESS),
        Command::Run(a) => cmd_run(a),
        Command::Atlas(a) => cmd_atlas(a).map(|()| ExitCode::SUCCESS),
        Command::Animate(a) => cmd_animate(a).map(|()| ExitCode::SUCCESS),
        Command::Sweep(a) => sweep::cmd_sweep(a),
        Command::Corridor(a) => corridor::cmd_corridor(a),
        Command::Init { file, force } => cmd_init(file, *force).map(|()| ExitCode::SUCCESS),
    };
    let res = res.and_then(|code| match out::stdout_error() {
        // A closed pipe is a quiet end; another failed write to stdout is an error.
        Some(e) => Err(anyhow::Error::new(e).context("writing to stdout")),
        None => Ok(code),
    });
    match res {
        Ok(code) => code,
        Err(e) => {
            // One line: the error and its causes, each printed once (no error in the
            // workspace repeats its source in its own message).
            eprintln!("rrr3: error: {e:#}");
            ExitCode::from(2)
        }
    }
}
