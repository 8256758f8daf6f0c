//! `rrr3 design`: the manipulator's geometry optimised for the corridor margin of one or more
//! tasks (scenarios), by a derivative-free global search. The problem, the search and the
//! output files are `rrr3_design`'s; this module reads the arguments, prints, draws the
//! figures and maps the outcome to an exit status.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Mutex;
use std::sync::atomic::Ordering;

use anyhow::{Result, anyhow};
use rrr3_design::{DesignRun, Evaluation, Problem, SearchOptions, Task, Threads, Var};
use rrr3_sim::Scenario;

use crate::common::load_scenario;

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum ObjectiveArg {
    /// Peak |τ| (N·m) of the `planned` controller's run of every task (lower is better).
    Torque,
    /// Footprint: the largest distance between two base pivots, m (lower is better).
    Size,
}

#[derive(clap::Args)]
pub(crate) struct DesignArgs {
    /// A design variable and its bounds, `KEY=LO:HI` (repeatable): any numeric scenario key
    /// (`manipulator.platform_side_m`); an array key with a scalar sets every element
    /// (`manipulator.active_length_m`: a symmetric design), `KEY[i]` one element
    /// (`manipulator.base_centre_m[0]`). Varying `manipulator.base_side_m` or
    /// `manipulator.base_centre_m` writes the scenario's `base_m` as the equilateral base of
    /// its b1–b2 side and centroid (a scenario with `base_side_m` and no centre: its path's
    /// centroid), so that the baseline is in the design space.
    #[arg(long = "vary", value_name = "KEY=LO:HI", required = true)]
    vary: Vec<String>,
    /// A task: a scenario file (TOML), repeatable; every design must pass all of them.
    /// Default: the paper's scenario.
    #[arg(long = "config")]
    config: Vec<PathBuf>,
    /// A scenario key set in every task before the search, `KEY=VALUE` (repeatable), e.g.
    /// `corridor.path_samples=100` for a coarser corridor grid.
    #[arg(long = "set", value_name = "KEY=VALUE", allow_hyphen_values = true)]
    set: Vec<String>,
    /// Secondary objectives of the Pareto front (repeatable).
    #[arg(long = "objective", value_enum)]
    objective: Vec<ObjectiveArg>,
    /// Designs whose footprint (largest distance between base pivots) exceeds this, m,
    /// score 0.
    #[arg(long)]
    max_extent_m: Option<f64>,
    /// Designs to evaluate (the search's budget).
    #[arg(long, default_value_t = 400)]
    budget: usize,
    /// Seed of the search: the same seed gives the same result bit for bit.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Particles of the swarm (0: 10 + 5 per variable, at most the budget).
    #[arg(long, default_value_t = 0)]
    particles: usize,
    /// Worker threads (0: all cores).
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Print the result as JSON.
    #[arg(long)]
    json: bool,
    /// Write best.toml (the first task with the best design; best_task2.toml, … for the
    /// others), evaluations.csv, pareto.csv, design.json and the figures here.
    #[arg(long)]
    out: Option<PathBuf>,
    /// With --out: no figures.
    #[arg(long)]
    no_plots: bool,
}

impl ObjectiveArg {
    fn objective(self) -> rrr3_design::Objective {
        match self {
            Self::Torque => rrr3_design::Objective::Torque,
            Self::Size => rrr3_design::Objective::Size,
        }
    }
}

/// `KEY=VALUE` of `--set`, the value as a file would give it.
fn parse_set(text: &str) -> Result<(String, toml::Value)> {
    let (key, v) = text
        .split_once('=')
        .ok_or_else(|| anyhow!("--set {text}: expected KEY=VALUE"))?;
    let v = v.trim();
    let value = if let Ok(i) = v.parse::<i64>() {
        toml::Value::Integer(i)
    } else if let Ok(f) = v.parse::<f64>() {
        toml::Value::Float(f)
    } else if let Ok(b) = v.parse::<bool>() {
        toml::Value::Boolean(b)
    } else {
        toml::Value::String(v.to_string())
    };
    Ok((key.trim().to_string(), value))
}

fn print_summary(p: &Problem, run: &DesignRun) {
    let show = |label: &str, e: &Evaluation| {
        println!("{label:<10} margin {:.4}", e.margin);
        for (var, v) in p.vars().iter().zip(&e.values) {
            println!("           {} = {v:.6}", var.name());
        }
        for t in &e.per_task {
            println!(
                "           task {}: m* = {:.4} (fixed α: min |S| = {:.4})",
                t.name, t.margin, t.fixed_orientation_min_abs_s
            );
        }
        if let Some(t) = e.torque_nm {
            println!("           peak |τ| (planned) = {t:.4} N·m");
        }
        if let Some(s) = e.size_m {
            println!("           footprint = {s:.4} m");
        }
        if let Some(n) = &e.note {
            println!("           note: {n}");
        }
    };
    show("baseline", &run.baseline);
    match run.best() {
        Some(b) => show("best", b),
        None => println!(
            "best       none of the {} designs has a corridor through every task",
            run.evaluations.len()
        ),
    }
    println!(
        "searched   {} designs (seed {}), Pareto front of {}",
        run.evaluations.len(),
        run.options.seed,
        run.pareto.len()
    );
}

/// The tasks (`--config`, default the paper's scenario), each with the `--set` keys applied.
fn tasks_of(a: &DesignArgs) -> Result<Vec<Task>> {
    let sets = a
        .set
        .iter()
        .map(|s| parse_set(s))
        .collect::<Result<Vec<_>>>()?;
    let edits: Vec<(&str, Option<toml::Value>)> = sets
        .iter()
        .map(|(k, v)| (k.as_str(), Some(v.clone())))
        .collect();
    let configs: Vec<Option<&Path>> = if a.config.is_empty() {
        vec![None]
    } else {
        a.config.iter().map(|p| Some(p.as_path())).collect()
    };
    configs
        .into_iter()
        .map(|c| {
            let (sc, base_dir) = load_scenario(c)?;
            let sc = sc.with_edits(&edits).map_err(|e| anyhow!("--set: {e}"))?;
            Ok(Task::new(sc.name.clone(), sc, base_dir))
        })
        .collect()
}

pub(crate) fn cmd_design(a: &DesignArgs) -> Result<ExitCode> {
    if a.budget == 0 {
        return Err(anyhow!("--budget: at least 1 design"));
    }
    let vars = a
        .vary
        .iter()
        .map(|v| Var::parse(v))
        .collect::<Result<Vec<_>, _>>()?;
    let objectives = a.objective.iter().map(|o| o.objective()).collect();
    let p = Problem::new(tasks_of(a)?, vars, objectives, a.max_extent_m)?;
    let options = SearchOptions {
        budget: a.budget,
        seed: a.seed,
        particles: a.particles,
    };
    eprintln!(
        "rrr3: design over {} ({} task(s)), {} designs, {} particles, seed {}",
        p.vars()
            .iter()
            .map(|v| format!("{} ∈ [{}, {}]", v.name(), v.lo(), v.hi()))
            .collect::<Vec<_>>()
            .join(", "),
        p.tasks().len(),
        a.budget,
        options.particles_for(p.vars().len()),
        a.seed
    );
    let bar = crate::common::progress_bar(a.budget, "designs");
    let best_so_far = Mutex::new(0.0f64);
    let on_done = |e: &Evaluation| {
        if let Ok(mut b) = best_so_far.lock()
            && e.margin > *b
        {
            *b = e.margin;
            bar.set_message(format!("best margin {:.4}", e.margin));
        }
        bar.inc(1);
    };
    let stop = crate::common::interrupt_flag()?;
    let threads = Threads::new(a.threads)
        .with_interrupt(&stop)
        .with_on_done(&on_done);
    let run = rrr3_design::search(&p, &options, &threads)?;
    bar.finish_and_clear();
    let interrupted = run.interrupted || stop.load(Ordering::Relaxed);
    if a.json {
        println!("{}", serde_json::to_string_pretty(&run.to_json(&p))?);
    } else {
        print_summary(&p, &run);
    }
    if let Some(dir) = &a.out {
        rrr3_design::write_files(dir, &p, &run)?;
        if !a.no_plots {
            write_figures(dir, &p, &run)?;
        }
        eprintln!("rrr3: wrote {}", dir.display());
    }
    if interrupted {
        eprintln!(
            "rrr3: interrupted after {} designs; the result is the best so far",
            run.evaluations.len()
        );
        return Ok(crate::common::exit_interrupted());
    }
    if run.best().is_some() {
        return Ok(ExitCode::SUCCESS);
    }
    let never = run.tasks_never_passed(&p);
    eprintln!(
        "rrr3: no design of the {} evaluated has a corridor through every task; {}",
        run.evaluations.len(),
        if never.is_empty() {
            "each task was passed by some design, but never all by one".to_string()
        } else {
            format!(
                "no design has a corridor through task(s) {} (out of reach, or S = 0 on every \
                 orientation profile)",
                never.join(", ")
            )
        }
    );
    Ok(ExitCode::from(1))
}

/// The figures: the corridor maps of the baseline and the best design side by side (first
/// task, one colour scale), the two robots at the start pose, and the Pareto front when a
/// secondary objective was asked.
fn write_figures(dir: &Path, p: &Problem, run: &DesignRun) -> Result<()> {
    use crate::common::ScenarioParts;
    use rrr3_plot::{
        CorridorPanel, DesignPareto, DesignRobot, DesignRobots, Formats, PathMapSpec,
        corridor_map_spec, write_corridor_pair, write_design_pareto, write_design_robots,
    };
    let task = &p.tasks()[0];
    let mut robots: Vec<(String, Scenario)> = vec![(
        format!("baseline: m* = {:.4}", run.baseline.margin),
        task.scenario.clone(),
    )];
    if let Some(b) = run.best() {
        robots.push((
            format!("best: m* = {:.4}", b.margin),
            p.candidate(&b.values)?,
        ));
    }
    let mut built = Vec::new();
    for (label, sc) in &robots {
        let parts = ScenarioParts::of(sc, &task.base_dir)?;
        let c = sc.corridor(&task.base_dir)?;
        let start = *sc.build(&task.base_dir)?.start();
        built.push((label.clone(), parts, c, start));
    }
    if built.len() == 2 {
        // One α range for both maps: the union of each one's.
        let specs: Vec<PathMapSpec> = built
            .iter()
            .map(|(_, _, c, _)| corridor_map_spec(&c.coarse, None))
            .collect();
        let lo = specs
            .iter()
            .map(|s| s.alpha_range_rad.0)
            .fold(f64::INFINITY, f64::min);
        let hi = specs
            .iter()
            .map(|s| s.alpha_range_rad.1)
            .fold(f64::NEG_INFINITY, f64::max);
        let mut maps = Vec::new();
        for ((_, parts, _, _), spec) in built.iter().zip(&specs) {
            let spec = PathMapSpec {
                alpha_range_rad: (lo, hi),
                ..*spec
            };
            maps.push(rrr3_analysis::path_map_degrees(
                &parts.manipulator,
                parts.mode,
                &parts.reference,
                &spec,
            )?);
        }
        let panel = |k: usize| {
            let (label, parts, c, _) = &built[k];
            let sc = &robots[k].1;
            let mut ctx = parts.context(sc);
            ctx.scenario_name = label;
            CorridorPanel {
                ctx,
                corridor: &c.coarse,
                map: &maps[k],
            }
        };
        write_corridor_pair(dir, "corridor_maps", panel(0), panel(1), Formats::PNG)?;
    }
    let paths = p
        .tasks()
        .iter()
        .map(|t| {
            let r = t.scenario.reference(&t.base_dir)?;
            Ok(rrr3_analysis::path_polyline(&r, 400)
                .iter()
                .map(|&(x, y)| [x, y])
                .collect())
        })
        .collect::<Result<Vec<Vec<[f64; 2]>>>>()?;
    write_design_robots(
        dir,
        &DesignRobots {
            title: format!("rrr3 design: the robots at the start pose of {}", task.name),
            robots: built
                .iter()
                .map(|(label, parts, _, c)| DesignRobot {
                    label: label.clone(),
                    manipulator: &parts.manipulator,
                    config: *c,
                })
                .collect(),
            paths,
        },
        Formats::PNG,
    )?;
    if let Some(o) = p.objectives().first().copied() {
        let pt = |e: &Evaluation| o.of(e).map(|v| (e.margin, v));
        let baseline_pt = match o {
            rrr3_design::Objective::Torque => {
                p.baseline_peak_torque().map(|t| (run.baseline.margin, t))
            }
            _ => pt(&run.baseline),
        };
        write_design_pareto(
            dir,
            &DesignPareto {
                title: format!("rrr3 design: margin against {}", o.label()),
                subtitle: format!(
                    "{} designs over {}; tasks: {}",
                    run.evaluations.len(),
                    p.vars()
                        .iter()
                        .map(|v| v.name().trim_start_matches("manipulator."))
                        .collect::<Vec<_>>()
                        .join(", "),
                    p.tasks()
                        .iter()
                        .map(|t| t.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
                objective_label: o.label().to_string(),
                designs: run
                    .evaluations
                    .iter()
                    .filter(|e| e.margin > 0.0)
                    .filter_map(pt)
                    .collect(),
                front: run.pareto.iter().filter_map(pt).collect(),
                baseline: baseline_pt,
                best: run.best().and_then(pt),
            },
            Formats::PNG,
        )?;
    }
    Ok(())
}
