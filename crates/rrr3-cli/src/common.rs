//! What the commands share: the interrupt handlers, the value enums of the flags, the
//! number-list parser, the scenario loader, the owned parts of a scenario, the labels of a
//! scenario's controller and the progress bar.

use std::io::IsTerminal as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{Context, Result, anyhow, bail};
use clap::ValueEnum;
use rrr3_control::Reference;
use rrr3_geometry::{Manipulator, WorkingMode};
use rrr3_plot::RunContext;
use rrr3_sim::{ControllerKind, PotentialKind, Scenario};

/// Exit status of a command ended by a signal, as shells report it: 128 + the signal (130
/// for Ctrl-C, 143 for SIGTERM).
pub(crate) fn exit_interrupted() -> ExitCode {
    let sig = SIGNAL.load(Ordering::Relaxed);
    ExitCode::from(128 + u8::try_from(sig).unwrap_or(2).min(127))
}

/// The signal that set the interrupt flag (SIGINT unless SIGTERM came).
pub(crate) static SIGNAL: std::sync::LazyLock<Arc<std::sync::atomic::AtomicUsize>> =
    std::sync::LazyLock::new(|| Arc::new(std::sync::atomic::AtomicUsize::new(2)));

/// Records the figures of a run keep at most: a decimated copy, whatever the run's length
/// (the CSV has every record).
pub(crate) const FIGURE_RECORDS: usize = 20_000;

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
pub(crate) enum CliController {
    Paper,
    NoAvoidance,
    FixedOrientation,
    Servo,
    Barrier,
    Planned,
}

#[derive(Clone, Copy, ValueEnum)]
pub(crate) enum CliPotential {
    Det,
    S,
}

#[derive(Clone, Copy, ValueEnum)]
pub(crate) enum CliIntegrator {
    Rk4,
    Dopri5,
}

pub(crate) fn parse_triple(text: &str, what: &str) -> Result<[f64; 3]> {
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

pub(crate) fn parse_list(text: &str, what: &str) -> Result<Vec<f64>> {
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

pub(crate) fn load_scenario(config: Option<&Path>) -> Result<(Scenario, PathBuf)> {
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

pub(crate) fn angle_out(x: f64, deg: bool) -> f64 {
    if deg { x.to_degrees() } else { x }
}

/// What the atlas and the animation need from a scenario, owned.
pub(crate) struct ScenarioParts {
    pub(crate) manipulator: Manipulator,
    pub(crate) mode: WorkingMode,
    pub(crate) reference: Reference,
    pub(crate) label: String,
}

impl ScenarioParts {
    pub(crate) fn of(sc: &Scenario, base: &Path) -> Result<Self> {
        sc.validate()?;
        Ok(Self {
            manipulator: sc.manipulator()?,
            mode: sc.manipulator.working_mode,
            reference: sc.reference(base)?,
            label: controller_label(sc),
        })
    }
    pub(crate) fn context<'a>(&'a self, sc: &'a Scenario) -> RunContext<'a> {
        run_context(sc, &self.label, &self.manipulator, self.mode)
    }
}

/// The figures' view of a scenario: the one place a [`RunContext`] is built (from a
/// scenario's owned parts, or from a built simulation by `cmd::run::sim_context`).
pub(crate) fn run_context<'a>(
    sc: &'a Scenario,
    controller: &'a str,
    manipulator: &'a Manipulator,
    mode: WorkingMode,
) -> RunContext<'a> {
    RunContext {
        scenario_name: &sc.name,
        controller,
        run_label: run_label(sc),
        manipulator,
        mode,
        alpha0_rad: sc.start.alpha_rad,
        duration_s: sc.run.duration_s,
        compare_with_paper: is_papers_task(sc),
    }
}

/// Whether `sc` is the paper's own task: its manipulator (with the working mode), path and
/// start. The controller, integrator and run may differ, as in the paper's own comparisons.
/// Only then do the figures set the run's snapshots beside the paper's poses.
pub(crate) fn is_papers_task(sc: &Scenario) -> bool {
    let paper = Scenario::paper();
    sc.manipulator == paper.manipulator && sc.path == paper.path && sc.start == paper.start
}

/// Each record's distance along the path of `reference`, for a figure's run trace (the
/// distances a [`rrr3_plot::PathTrace`] borrows).
pub(crate) fn run_distances(
    reference: &Reference,
    run: Option<&rrr3_plot::RunData>,
) -> Option<Vec<f64>> {
    run.map(|r| rrr3_analysis::path_distances_at(reference, r.records.iter().map(|x| x.t_s)))
}

/// How the figures' subtitles name the control law.
pub(crate) fn controller_label(sc: &Scenario) -> String {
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
pub(crate) fn run_label(sc: &Scenario) -> &'static str {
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

/// The progress bar of `len` `units` (`"runs"`, `"designs"`): on stderr when it is a
/// terminal, hidden otherwise.
pub(crate) fn progress_bar(len: usize, units: &str) -> indicatif::ProgressBar {
    if !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::with_draw_target(
        Some(len as u64),
        indicatif::ProgressDrawTarget::stderr(),
    );
    if let Ok(style) = indicatif::ProgressStyle::with_template(&format!(
        "rrr3: {{bar:30}} {{pos}}/{{len}} {units}, {{elapsed}} elapsed, ETA {{eta}} {{msg}}"
    )) {
        bar.set_style(style);
    }
    bar
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Figs. 9–10 compare with the paper's poses for the paper's task only (issue 20,
    /// defect 6: a user's spline in mode −−+ printed the paper's snapshot pose).
    #[test]
    fn only_the_papers_task_compares_with_the_paper() {
        assert!(is_papers_task(&Scenario::paper()));
        let mut k0 = Scenario::paper();
        k0.controller.k_nm = 0.0;
        k0.name = "no avoidance".into();
        assert!(
            is_papers_task(&k0),
            "another controller on the paper's task"
        );
        let spline = Scenario::from_toml(
            "[manipulator]\nworking_mode = \"--+\"\n[path]\nkind = \"spline\"\n\
             points_m = [[0.23, 0.20], [0.26, 0.23], [0.30, 0.22]]\nduration_s = 2.0\n",
        )
        .unwrap();
        assert!(!is_papers_task(&spline), "a user's path");
        let mut mode = Scenario::paper();
        mode.manipulator.working_mode = "--+".parse().unwrap();
        assert!(!is_papers_task(&mode), "another working mode");
        let mut start = Scenario::paper();
        start.start.alpha_rad = 0.3;
        assert!(!is_papers_task(&start), "another start");
        let m = Manipulator::paper();
        let c = run_context(&spline, "x", &m, WorkingMode::PAPER);
        assert!(!c.compare_with_paper);
    }
}
