//! The `rrr3` command: `ik`, `fk`, `run`, `init`.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{anyhow, bail, Context, Result};
use clap::{Parser, Subcommand, ValueEnum};
use nalgebra::Vector3;
use rrr3_geometry::{
    closure, forward_kinematics_all, inverse_kinematics, Manipulator, Pose, Trig, WorkingMode,
};
use rrr3_sim::{
    write_csv, write_summary, ControllerKind, IntegratorKind, PotentialKind, Scenario, Summary,
    PAPER_TEMPLATE,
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
    /// Run a scenario (default: the paper's circle) and write timeseries.csv and summary.json.
    Run(RunArgs),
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

#[derive(Clone, Copy, ValueEnum)]
enum CliController {
    Paper,
    NoAvoidance,
    FixedOrientation,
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

fn load_scenario(config: Option<&Path>) -> Result<(Scenario, PathBuf)> {
    match config {
        Some(p) => {
            let sc = Scenario::from_file(p)?;
            let dir = p.parent().map(Path::to_path_buf).unwrap_or_else(|| PathBuf::from("."));
            Ok((sc, dir))
        }
        None => Ok((Scenario::paper(), PathBuf::from("."))),
    }
}

fn angle_out(x: f64, deg: bool) -> f64 {
    if deg { x.to_degrees() } else { x }
}

fn cmd_ik(pose: &str, modes: Option<&str>, deg: bool, json_out: bool, config: Option<&Path>) -> Result<()> {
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
            "mode", format!("θ1 {u}"), format!("θ2 {u}"), format!("θ3 {u}"), format!("φ1 {u}"), format!("φ2 {u}"), format!("φ3 {u}"), "S", "det Jηφ"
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
                "#", "mode", "x m", "y m", format!("α {u}"), format!("φ1 {u}"), format!("φ2 {u}"), format!("φ3 {u}"), "S", "|η|"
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
        sc.manipulator.working_mode = mode.to_string();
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
        };
    }
    if let Some(dt) = a.dt {
        sc.integrator.dt_s = dt;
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
    let run = sim.run_with_progress(&mut progress);
    if last > 0.0 {
        eprintln!();
    }
    let summary = Summary::of(&run);
    let csv = a.out.join("timeseries.csv");
    let js = a.out.join("summary.json");
    write_csv(&csv, &run.records)?;
    write_summary(&js, &summary, &sc)?;
    std::fs::write(a.out.join("scenario.toml"), sc.to_toml()?)
        .with_context(|| format!("writing {}", a.out.join("scenario.toml").display()))?;
    if !a.quiet {
        print_summary(&summary);
    }
    eprintln!(
        "rrr3: wrote {}, {} and scenario.toml ({} records)",
        csv.display(),
        js.display(),
        run.records.len()
    );
    Ok(if summary.status == "completed" {
        ExitCode::SUCCESS
    } else {
        eprintln!("rrr3: run failed: {}", summary.stop_detail);
        ExitCode::from(1)
    })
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
    println!("min |S|           {:.4e} at t = {:.4} s", s.s_min_abs, s.t_s_min_abs_s);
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
    println!("energy residual   {:.2e} J (max |ΔT − ∫τ·θ̇ dt|)", s.energy_residual_j);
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
        } => cmd_ik(pose, modes.as_deref(), *deg, *json, config.as_deref()).map(|()| ExitCode::SUCCESS),
        Command::Fk {
            theta,
            deg,
            json,
            config,
        } => cmd_fk(theta, *deg, *json, config.as_deref()).map(|()| ExitCode::SUCCESS),
        Command::Run(a) => cmd_run(a),
        Command::Init { file, force } => cmd_init(file, *force).map(|()| ExitCode::SUCCESS),
    };
    match res {
        Ok(code) => code,
        Err(e) => {
            // One line: the error and its causes.
            let mut msg = e.to_string();
            for c in e.chain().skip(1) {
                msg.push_str(": ");
                msg.push_str(&c.to_string());
            }
            eprintln!("rrr3: error: {msg}");
            ExitCode::from(2)
        }
    }
}
