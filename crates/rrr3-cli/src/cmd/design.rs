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
    let (p, options) = problem_of(a)?;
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
    let (run, interrupted) = search_with_bar(a, &p, &options)?;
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

/// The problem (tasks, `--vary`, `--objective`, `--max-extent-m`) and the search's options.
fn problem_of(a: &DesignArgs) -> Result<(Problem, SearchOptions)> {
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
    Ok((p, options))
}

/// The search on `--threads` threads under a progress bar that shows the best margin so far,
/// and whether Ctrl-C / SIGTERM interrupted it.
fn search_with_bar(
    a: &DesignArgs,
    p: &Problem,
    options: &SearchOptions,
) -> Result<(DesignRun, bool)> {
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
    let run = rrr3_design::search(p, options, &threads)?;
    bar.finish_and_clear();
    let interrupted = run.interrupted || stop.load(Ordering::Relaxed);
    Ok((run, interrupted))
}

/// A robot of the figures: its label, scenario, parts, corridor (first task) and start.
struct Drawn {
    label: String,
    scenario: Scenario,
    parts: crate::common::ScenarioParts,
    corridor: rrr3_analysis::Corridor,
    start: rrr3_geometry::Configuration,
}

/// The figures: the corridor maps of the baseline and the best design side by side (first
/// task, one colour scale), the two robots at the start pose, and the Pareto front when a
/// secondary objective was asked.
fn write_figures(dir: &Path, p: &Problem, run: &DesignRun) -> Result<()> {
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
    let drawn = robots
        .into_iter()
        .map(|(label, scenario)| {
            Ok(Drawn {
                parts: crate::common::ScenarioParts::of(&scenario, &task.base_dir)?,
                corridor: scenario.corridor(&task.base_dir)?,
                start: *scenario.build(&task.base_dir)?.start(),
                label,
                scenario,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    if let [baseline, best] = drawn.as_slice() {
        write_corridor_maps(dir, baseline, best)?;
    }
    write_robots(dir, p, &drawn)?;
    if let Some(o) = p.objectives().first().copied() {
        write_pareto(dir, p, run, o)?;
    }
    Ok(())
}

/// `corridor_maps.png`: the two corridors side by side, over one α range (the union of each
/// one's) and one colour scale.
fn write_corridor_maps(dir: &Path, left: &Drawn, right: &Drawn) -> Result<()> {
    use rrr3_plot::{CorridorPanel, Formats, PathMapSpec, corridor_map_spec, write_corridor_pair};
    let specs = [left, right].map(|d| corridor_map_spec(&d.corridor.coarse, None));
    let lo = specs[0].alpha_range_rad.0.min(specs[1].alpha_range_rad.0);
    let hi = specs[0].alpha_range_rad.1.max(specs[1].alpha_range_rad.1);
    let map = |d: &Drawn, spec: &PathMapSpec| {
        let spec = PathMapSpec {
            alpha_range_rad: (lo, hi),
            ..*spec
        };
        rrr3_analysis::path_map_degrees(
            &d.parts.manipulator,
            d.parts.mode,
            &d.parts.reference,
            &spec,
        )
    };
    let maps = [map(left, &specs[0])?, map(right, &specs[1])?];
    fn panel<'a>(d: &'a Drawn, map: &'a rrr3_plot::PathMapDegrees) -> CorridorPanel<'a> {
        let mut ctx = d.parts.context(&d.scenario);
        ctx.scenario_name = &d.label;
        CorridorPanel {
            ctx,
            corridor: &d.corridor.coarse,
            map,
        }
    }
    write_corridor_pair(
        dir,
        "corridor_maps",
        panel(left, &maps[0]),
        panel(right, &maps[1]),
        Formats::PNG,
    )?;
    Ok(())
}

/// `design_robots.png`: the robots at the first task's start pose, with every task's path.
fn write_robots(dir: &Path, p: &Problem, drawn: &[Drawn]) -> Result<()> {
    use rrr3_plot::{DesignRobot, DesignRobots, Formats, write_design_robots};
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
            title: format!(
                "rrr3 design: the robots at the start pose of {}",
                p.tasks()[0].name
            ),
            robots: drawn
                .iter()
                .map(|d| DesignRobot {
                    label: d.label.clone(),
                    manipulator: &d.parts.manipulator,
                    config: d.start,
                })
                .collect(),
            paths,
        },
        Formats::PNG,
    )?;
    Ok(())
}

/// `design_pareto.png`: the margin against the first secondary objective, every design with
/// a corridor, the front, the baseline and the best.
fn write_pareto(dir: &Path, p: &Problem, run: &DesignRun, o: rrr3_design::Objective) -> Result<()> {
    use rrr3_plot::{DesignPareto, Formats, write_design_pareto};
    let pt = |e: &Evaluation| o.of(e).map(|v| (e.margin, v));
    let baseline_pt = match o {
        rrr3_design::Objective::Torque => {
            p.baseline_peak_torque().map(|t| (run.baseline.margin, t))
        }
        _ => pt(&run.baseline),
    };
    let names = |it: Vec<&str>| it.join(", ");
    write_design_pareto(
        dir,
        &DesignPareto {
            title: format!("rrr3 design: margin against {}", o.label()),
            subtitle: format!(
                "{} designs over {}; tasks: {}",
                run.evaluations.len(),
                names(
                    p.vars()
                        .iter()
                        .map(|v| v.name().trim_start_matches("manipulator."))
                        .collect()
                ),
                names(p.tasks().iter().map(|t| t.name.as_str()).collect())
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
    Ok(())
}
