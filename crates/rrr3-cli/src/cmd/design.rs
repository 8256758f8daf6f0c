//! `rrr3 design`: the manipulator's geometry optimised for the corridor margin of one or more
//! tasks (scenarios), by a derivative-free global search (argmin's particle swarm).
//!
//! A design is a value of each `--vary KEY=LO:HI` (any numeric scenario key; a scalar sets
//! every element of an array key, `KEY[i]` one element). Every candidate is the first task's
//! scenario with those keys set through the scenario parser (`Scenario::with_edits`), so a
//! key or a bound the file would refuse is refused here, naming the key. The robot is one
//! robot: the other tasks take the first task's `[manipulator]` (keeping their own working
//! mode), and contribute their path, start and `[corridor]`. A design's margin is the least
//! over the tasks of the corridor margin m* at each task's ρ; a task without a corridor scores
//! 0. The search only proposes points; every evaluated design is kept here, which gives the
//! Pareto front (margin against `--objective torque` / `size`), the CSV rows, and the best
//! design found so far when Ctrl-C stops the search.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use anyhow::{Context, Result, anyhow, bail};
use argmin::core::{CostFunction, Executor};
use argmin::solver::particleswarm::ParticleSwarm;
use rand_xoshiro::Xoshiro256PlusPlus;
use rand_xoshiro::rand_core::SeedableRng as _;
use rrr3_sim::{Outcome, Scenario, Summary};
use serde_json::{Map, Value, json};

use crate::common::load_scenario;

/// The equilateral-base key: varying it replaces the scenario's `manipulator.base_m`.
const BASE_SIDE: &str = "manipulator.base_side_m";
/// The base placement key (`base_side_m`'s centre).
const BASE_CENTRE: &str = "manipulator.base_centre_m";

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum Objective {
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
    objective: Vec<Objective>,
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

/// One design variable.
struct Var {
    /// As given (`manipulator.base_centre_m[0]`): the name in the outputs.
    name: String,
    /// The scenario key (`manipulator.base_centre_m`).
    key: String,
    /// The element, for `KEY[i]`.
    index: Option<usize>,
    lo: f64,
    hi: f64,
}

/// A task: a scenario and the directory its relative files are read from.
struct Task {
    name: String,
    scenario: Scenario,
    base_dir: PathBuf,
}

/// What the search works on: the prepared first scenario, the tasks, the variables.
struct Problem {
    /// The first task with its base in the form the variables need.
    first: Scenario,
    tasks: Vec<Task>,
    vars: Vec<Var>,
    objectives: Vec<Objective>,
    max_extent_m: Option<f64>,
}

/// One task's result for a design.
#[derive(Clone)]
struct TaskResult {
    name: String,
    margin: f64,
    fixed_orientation_min_abs_s: f64,
}

/// One evaluated design.
#[derive(Clone)]
struct Evaluation {
    index: usize,
    values: Vec<f64>,
    margin: f64,
    per_task: Vec<TaskResult>,
    torque_nm: Option<f64>,
    size_m: Option<f64>,
    /// Why the design scores 0 when no task says so (a refused geometry, the extent).
    note: Option<String>,
}

/// `KEY=LO:HI`.
fn parse_vary(text: &str) -> Result<Var> {
    let (name, range) = text
        .split_once('=')
        .ok_or_else(|| anyhow!("--vary {text}: expected KEY=LO:HI"))?;
    let name = name.trim();
    let bad = |why: &str| anyhow!("--vary {name}: {why} (expected {name}=LO:HI)");
    let (lo, hi) = range.split_once(':').ok_or_else(|| bad("no LO:HI"))?;
    let num = |p: &str| -> Result<f64> {
        let v: f64 = p
            .trim()
            .parse()
            .map_err(|_| bad(&format!("{p:?} is not a number")))?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(bad(&format!("{p:?} is not finite")))
        }
    };
    let (lo, hi) = (num(lo)?, num(hi)?);
    if !(lo < hi) {
        return Err(bad(&format!("the bounds {lo}:{hi} are not LO < HI")));
    }
    let (key, index) = match name.strip_suffix(']').and_then(|s| s.split_once('[')) {
        Some((k, i)) => {
            let i: usize = i
                .parse()
                .map_err(|_| bad(&format!("{i:?} is not an element index")))?;
            (k.to_string(), Some(i))
        }
        None => (name.to_string(), None),
    };
    Ok(Var {
        name: name.to_string(),
        key,
        index,
        lo,
        hi,
    })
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

impl Problem {
    /// The scenario edits of a design: each variable's key set to its value (an array
    /// filled, or one element replaced, as the key's current value in `first` is shaped).
    fn edits(&self, x: &[f64]) -> Result<Vec<(String, Option<toml::Value>)>> {
        let mut edits: Vec<(String, Option<toml::Value>)> = Vec::new();
        for (var, &v) in self.vars.iter().zip(x) {
            let current = match edits.iter().find(|(k, _)| *k == var.key) {
                Some((_, value)) => value.clone(),
                None => self.first.get(&var.key)?,
            };
            let number = |old: Option<&toml::Value>| match old {
                Some(toml::Value::Integer(_)) => toml::Value::Integer(v.round() as i64),
                _ => toml::Value::Float(v),
            };
            let value = match (current, var.index) {
                (Some(toml::Value::Array(mut a)), Some(i)) => {
                    let n = a.len();
                    let slot = a.get_mut(i).ok_or_else(|| {
                        anyhow!("--vary {}: `{}` has {n} elements", var.name, var.key)
                    })?;
                    *slot = number(Some(slot));
                    toml::Value::Array(a)
                }
                (Some(toml::Value::Array(a)), None) => {
                    toml::Value::Array(a.iter().map(|e| number(Some(e))).collect())
                }
                (_, Some(_)) => bail!(
                    "--vary {}: `{}` is not an array in the scenario",
                    var.name,
                    var.key
                ),
                (old, None) => number(old.as_ref()),
            };
            match edits.iter_mut().find(|(k, _)| *k == var.key) {
                Some(e) => e.1 = Some(value),
                None => edits.push((var.key.clone(), Some(value))),
            }
        }
        Ok(edits)
    }

    /// The first task's scenario of a design, through the parser.
    fn candidate(&self, x: &[f64]) -> Result<Scenario> {
        let edits = self.edits(x)?;
        let refs: Vec<(&str, Option<toml::Value>)> =
            edits.iter().map(|(k, v)| (k.as_str(), v.clone())).collect();
        Ok(self.first.with_edits(&refs)?)
    }

    /// Every task's scenario with the design's manipulator (each keeps its working mode).
    fn task_scenarios(&self, first: &Scenario) -> Result<Vec<Scenario>> {
        self.tasks
            .iter()
            .enumerate()
            .map(|(k, t)| {
                if k == 0 {
                    return Ok(first.clone());
                }
                let mut sc = t.scenario.clone();
                let mode = sc.manipulator.working_mode;
                sc.manipulator = first.manipulator.clone();
                sc.manipulator.working_mode = mode;
                sc.validate()
                    .with_context(|| format!("task {}: the design's manipulator", t.name))?;
                Ok(sc)
            })
            .collect()
    }

    /// The variables' values in the first (prepared) scenario: the baseline design.
    fn baseline_values(&self) -> Result<Vec<f64>> {
        self.vars
            .iter()
            .map(|var| {
                let v = self.first.get(&var.key)?;
                let elem = match (&v, var.index) {
                    (Some(toml::Value::Array(a)), i) => a.get(i.unwrap_or(0)).cloned(),
                    (other, _) => other.clone(),
                };
                match elem {
                    Some(toml::Value::Float(f)) => Ok(f),
                    Some(toml::Value::Integer(i)) => Ok(i as f64),
                    _ => bail!("--vary {}: the scenario has no number there", var.name),
                }
            })
            .collect()
    }

    /// Evaluates a design (never fails: a design the layers refuse scores 0 with a note).
    fn evaluate(&self, index: usize, x: &[f64], interrupt: Option<&AtomicBool>) -> Evaluation {
        match self.candidate(x) {
            Ok(first) => self.evaluate_robot(index, x, &first, interrupt),
            Err(err) => Evaluation {
                note: Some(format!("{err:#}")),
                ..self.evaluation(index, x)
            },
        }
    }

    fn evaluation(&self, index: usize, x: &[f64]) -> Evaluation {
        Evaluation {
            index,
            values: x.to_vec(),
            margin: 0.0,
            per_task: Vec::new(),
            torque_nm: None,
            size_m: None,
            note: None,
        }
    }

    /// Evaluates the robot of a first task's scenario on every task.
    fn evaluate_robot(
        &self,
        index: usize,
        x: &[f64],
        first: &Scenario,
        interrupt: Option<&AtomicBool>,
    ) -> Evaluation {
        let mut e = self.evaluation(index, x);
        let scenarios = match self.task_scenarios(first) {
            Ok(s) => s,
            Err(err) => {
                e.note = Some(format!("{err:#}"));
                return e;
            }
        };
        match scenarios[0].base_pivots() {
            Ok(b) => {
                let d = |i: usize, j: usize| (b[i][0] - b[j][0]).hypot(b[i][1] - b[j][1]);
                e.size_m = Some(d(0, 1).max(d(1, 2)).max(d(2, 0)));
            }
            Err(err) => e.note = Some(format!("{err:#}")),
        }
        let mut margin = f64::INFINITY;
        for (t, sc) in self.tasks.iter().zip(&scenarios) {
            let (m, fixed) = match sc.corridor(&t.base_dir) {
                Ok(c) if c.feasible() => (c.margin(), c.coarse.fixed_orientation_min_abs_s),
                Ok(c) => (0.0, c.coarse.fixed_orientation_min_abs_s),
                Err(err) => {
                    e.note.get_or_insert_with(|| format!("{}: {err:#}", t.name));
                    (0.0, 0.0)
                }
            };
            margin = margin.min(m);
            e.per_task.push(TaskResult {
                name: t.name.clone(),
                margin: m,
                fixed_orientation_min_abs_s: fixed,
            });
        }
        e.margin = if margin.is_finite() { margin } else { 0.0 };
        if let (Some(max), Some(size)) = (self.max_extent_m, e.size_m)
            && size > max
        {
            e.note = Some(format!("footprint {size:.4} m > --max-extent-m {max}"));
            e.margin = 0.0;
        }
        if self.objectives.contains(&Objective::Torque) && e.margin > 0.0 {
            e.torque_nm = self.peak_torque(&scenarios, interrupt);
        }
        e
    }

    /// Peak |τ| over the `planned` runs of every task; `None` if one does not complete.
    fn peak_torque(&self, scenarios: &[Scenario], interrupt: Option<&AtomicBool>) -> Option<f64> {
        let mut peak: f64 = 0.0;
        for (t, sc) in self.tasks.iter().zip(scenarios) {
            let s = planned_run(sc, &t.base_dir, interrupt).ok()?;
            if s.status != Outcome::Completed {
                return None;
            }
            peak = peak.max(tau_max_abs(&s));
        }
        Some(peak)
    }
}

/// The `planned` controller's run of a scenario, summarised.
fn planned_run(sc: &Scenario, base_dir: &Path, interrupt: Option<&AtomicBool>) -> Result<Summary> {
    let sc = sc.with_set("controller.kind", toml::Value::String("planned".into()))?;
    let sim = sc.build(base_dir)?;
    let run = sim.run_with(rrr3_sim::RunOptions {
        keep: rrr3_sim::KeepRecords::None,
        interrupt,
        ..rrr3_sim::RunOptions::keep_all()
    })?;
    Ok(Summary::of(&run))
}

fn tau_max_abs(s: &Summary) -> f64 {
    (0..3)
        .map(|j| s.tau_min_nm[j].abs().max(s.tau_max_nm[j].abs()))
        .fold(0.0, f64::max)
}

/// The search's view of the problem: argmin minimises `−margin`; every design evaluated is
/// logged here, batches in parallel.
struct Search<'a> {
    problem: &'a Problem,
    threads: usize,
    budget: usize,
    log: Mutex<Vec<Evaluation>>,
    next_index: AtomicUsize,
    interrupt: Option<&'a AtomicBool>,
    on_done: &'a (dyn Fn(&Evaluation) + Sync),
}

impl Search<'_> {
    /// Evaluates a batch of designs on `threads` workers that each take the next design as
    /// they finish one (the sweep's scheme); the results come back in batch order.
    fn batch(&self, xs: &[&Vec<f64>]) -> Vec<Option<Evaluation>> {
        let start = self.next_index.fetch_add(xs.len(), Ordering::Relaxed);
        let next = AtomicUsize::new(0);
        let done: Mutex<Vec<Option<Evaluation>>> = Mutex::new(vec![None; xs.len()]);
        let threads = self.threads.min(xs.len()).max(1);
        std::thread::scope(|scope| {
            for _ in 0..threads {
                scope.spawn(|| {
                    loop {
                        if self.interrupt.is_some_and(|f| f.load(Ordering::Relaxed)) {
                            break;
                        }
                        let k = next.fetch_add(1, Ordering::Relaxed);
                        let Some(x) = xs.get(k) else { break };
                        if start + k >= self.budget {
                            break;
                        }
                        let e = self.problem.evaluate(start + k, x, self.interrupt);
                        if self.interrupt.is_some_and(|f| f.load(Ordering::Relaxed)) {
                            // Possibly cut off (its torque run): not kept.
                            break;
                        }
                        (self.on_done)(&e);
                        if let Ok(mut d) = done.lock() {
                            d[k] = Some(e);
                        }
                    }
                });
            }
        });
        done.into_inner().unwrap_or_else(|e| e.into_inner())
    }
}

/// The cost function argmin's executor owns: a view of the search, whose log outlives it.
struct Cost<'a>(&'a Search<'a>);

impl CostFunction for Cost<'_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, x: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        Ok(self.bulk_cost(&[x])?[0])
    }

    fn bulk_cost<P>(&self, params: &[P]) -> Result<Vec<f64>, argmin::core::Error>
    where
        P: std::borrow::Borrow<Vec<f64>> + argmin::core::SyncAlias,
    {
        let xs: Vec<&Vec<f64>> = params.iter().map(std::borrow::Borrow::borrow).collect();
        let results = self.0.batch(&xs);
        let costs = results
            .iter()
            .map(|e| e.as_ref().map_or(0.0, |e| -e.margin))
            .collect();
        let complete = results.iter().all(Option::is_some);
        if let Ok(mut log) = self.0.log.lock() {
            log.extend(results.into_iter().flatten());
        }
        if !complete {
            return Err(anyhow!("the search stopped (budget spent or interrupted)"));
        }
        Ok(costs)
    }
}

/// The non-dominated designs: margin > 0, higher margin and lower asked objectives; of
/// designs with the same values, the first evaluated.
fn pareto(evals: &[Evaluation], objectives: &[Objective]) -> Vec<Evaluation> {
    let score = |e: &Evaluation| -> Option<Vec<f64>> {
        let mut s = vec![-e.margin];
        for o in objectives {
            s.push(match o {
                Objective::Torque => e.torque_nm?,
                Objective::Size => e.size_m?,
            });
        }
        Some(s)
    };
    let scored: Vec<(&Evaluation, Vec<f64>)> = evals
        .iter()
        .filter(|e| e.margin > 0.0)
        .filter_map(|e| score(e).map(|s| (e, s)))
        .collect();
    let dominates = |a: &[f64], b: &[f64]| {
        a.iter().zip(b).all(|(x, y)| x <= y) && a.iter().zip(b).any(|(x, y)| x < y)
    };
    let mut front: Vec<Evaluation> = Vec::new();
    for (e, s) in &scored {
        if scored.iter().any(|(_, t)| dominates(t, s)) {
            continue;
        }
        if front.iter().any(|f| f.values == e.values) {
            continue;
        }
        front.push((*e).clone());
    }
    front.sort_by(|a, b| b.margin.total_cmp(&a.margin).then(a.index.cmp(&b.index)));
    front
}

fn record_json(e: &Evaluation, p: &Problem) -> Value {
    let mut values = Map::new();
    for (var, v) in p.vars.iter().zip(&e.values) {
        values.insert(var.name.clone(), json!(v));
    }
    let mut r = json!({
        "values": values,
        "margin": e.margin,
        "per_task": e.per_task.iter().map(|t| json!({
            "name": t.name,
            "margin": t.margin,
            "fixed_orientation_min_abs_s": t.fixed_orientation_min_abs_s,
        })).collect::<Vec<_>>(),
    });
    if let Some(obj) = r.as_object_mut() {
        if p.objectives.contains(&Objective::Torque) {
            obj.insert("torque_nm".into(), json!(e.torque_nm));
        }
        if p.objectives.contains(&Objective::Size) {
            obj.insert("size_m".into(), json!(e.size_m));
        }
        if let Some(n) = &e.note {
            obj.insert("note".into(), json!(n));
        }
    }
    r
}

/// `evaluations.csv` / `pareto.csv`: one row per design.
fn csv(rows: &[Evaluation], p: &Problem) -> String {
    let mut header: Vec<String> = vec!["index".into()];
    header.extend(p.vars.iter().map(|v| v.name.clone()));
    header.push("margin".into());
    for t in &p.tasks {
        header.push(format!("margin[{}]", t.name));
        header.push(format!("fixed_orientation_min_abs_s[{}]", t.name));
    }
    header.push("torque_nm".into());
    header.push("size_m".into());
    header.push("note".into());
    let cell = |s: &str| {
        if s.contains([',', '"', '\n', '\r']) {
            format!("\"{}\"", s.replace('"', "\"\""))
        } else {
            s.to_string()
        }
    };
    let num = |v: f64| {
        let mut b = ryu::Buffer::new();
        b.format(v).to_string()
    };
    let mut out = header.iter().map(|h| cell(h)).collect::<Vec<_>>().join(",");
    out.push('\n');
    for e in rows {
        let mut cells = vec![e.index.to_string()];
        cells.extend(e.values.iter().map(|v| num(*v)));
        cells.push(num(e.margin));
        for k in 0..p.tasks.len() {
            match e.per_task.get(k) {
                Some(t) => {
                    cells.push(num(t.margin));
                    cells.push(num(t.fixed_orientation_min_abs_s));
                }
                None => cells.extend([String::new(), String::new()]),
            }
        }
        cells.push(e.torque_nm.map(num).unwrap_or_default());
        cells.push(e.size_m.map(num).unwrap_or_default());
        cells.push(cell(e.note.as_deref().unwrap_or("")));
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    out
}

/// The tasks, their `--set` keys applied, and the first one prepared for the variables: when
/// a variable is the equilateral base (`base_side_m`, `base_centre_m`), a `base_m` is
/// replaced by the equilateral base of its b1–b2 side, centred on the path's centroid, and
/// the centre is written out, so that every task shares one robot.
fn problem_of(a: &DesignArgs) -> Result<Problem> {
    let sets = a
        .set
        .iter()
        .map(|s| parse_set(s))
        .collect::<Result<Vec<_>>>()?;
    let configs: Vec<Option<&Path>> = if a.config.is_empty() {
        vec![None]
    } else {
        a.config.iter().map(|p| Some(p.as_path())).collect()
    };
    let mut tasks = Vec::new();
    for c in configs {
        let (sc, base_dir) = load_scenario(c)?;
        let edits: Vec<(&str, Option<toml::Value>)> = sets
            .iter()
            .map(|(k, v)| (k.as_str(), Some(v.clone())))
            .collect();
        let sc = sc.with_edits(&edits).map_err(|e| anyhow!("--set: {e}"))?;
        let mut name = sc.name.clone();
        if tasks.iter().any(|t: &Task| t.name == name) {
            name = format!("{name}#{}", tasks.len() + 1);
        }
        tasks.push(Task {
            name,
            scenario: sc,
            base_dir,
        });
    }
    let vars = a
        .vary
        .iter()
        .map(|v| parse_vary(v))
        .collect::<Result<Vec<_>>>()?;
    for (i, v) in vars.iter().enumerate() {
        if vars[..i].iter().any(|w| w.name == v.name) {
            bail!("--vary {}: given twice", v.name);
        }
    }
    let mut first = tasks[0].scenario.clone();
    if vars
        .iter()
        .any(|v| v.key == BASE_SIDE || v.key == BASE_CENTRE)
    {
        if let Some(b) = first.manipulator.base_m {
            // The scenario's own base as an equilateral one: its b1–b2 side, its centroid.
            let side = (b[1][0] - b[0][0]).hypot(b[1][1] - b[0][1]);
            let c = [0, 1].map(|k| (b[0][k] + b[1][k] + b[2][k]) / 3.0);
            first = first.with_edits(&[
                ("manipulator.base_m", None),
                (BASE_SIDE, Some(toml::Value::Float(side))),
                (BASE_CENTRE, Some(toml::Value::try_from(c)?)),
            ])?;
        }
        if first.manipulator.base_centre_m.is_none() {
            // A scenario's equilateral base without a centre is on its path's centroid; the
            // design writes it out, so that the other tasks share the first one's robot.
            let b = first.base_pivots()?;
            let c = [0, 1].map(|k| (b[0][k] + b[1][k] + b[2][k]) / 3.0);
            first = first.with_edits(&[(BASE_CENTRE, Some(toml::Value::try_from(c)?))])?;
        }
    }
    if let Some(m) = a.max_extent_m
        && !(m.is_finite() && m > 0.0)
    {
        bail!("--max-extent-m {m}: a finite length > 0, m");
    }
    let p = Problem {
        first,
        tasks,
        vars,
        objectives: a.objective.clone(),
        max_extent_m: a.max_extent_m,
    };
    // Each bound alone through the parser (the other keys at their baseline), so that a
    // bound the scenario refuses is named before the search starts.
    let base = p.baseline_values()?;
    for (i, var) in p.vars.iter().enumerate() {
        for bound in [var.lo, var.hi] {
            let mut x = base.clone();
            x[i] = bound;
            p.candidate(&x)
                .and_then(|c| p.task_scenarios(&c))
                .with_context(|| format!("--vary {}: the bound {bound}", var.name))?;
        }
    }
    Ok(p)
}

fn print_summary(p: &Problem, best: Option<&Evaluation>, baseline: &Evaluation, n: usize) {
    let show = |label: &str, e: &Evaluation| {
        println!("{label:<10} margin {:.4}", e.margin);
        for (var, v) in p.vars.iter().zip(&e.values) {
            println!("           {} = {v:.6}", var.name);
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
    show("baseline", baseline);
    match best {
        Some(b) if b.margin > 0.0 => show("best", b),
        _ => println!("best       none of the {n} designs has a corridor through every task"),
    }
}

pub(crate) fn cmd_design(a: &DesignArgs) -> Result<ExitCode> {
    if a.budget == 0 {
        bail!("--budget: at least 1 design");
    }
    let p = problem_of(a)?;
    let threads = match a.threads {
        0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
        n => n,
    };
    let particles = match a.particles {
        0 => 10 + 5 * p.vars.len(),
        n => n,
    }
    .min(a.budget)
    .max(1);
    eprintln!(
        "rrr3: design over {} ({} task(s)), {} designs, {particles} particles, seed {}",
        p.vars
            .iter()
            .map(|v| format!("{} ∈ [{}, {}]", v.name, v.lo, v.hi))
            .collect::<Vec<_>>()
            .join(", "),
        p.tasks.len(),
        a.budget,
        a.seed
    );
    // The scenario's own robot, as given (not its equilateral form, which differs from it
    // by rounding).
    let baseline = p.evaluate_robot(
        usize::MAX,
        &p.baseline_values()?,
        &p.tasks[0].scenario,
        None,
    );
    if baseline.per_task.is_empty()
        && let Some(n) = &baseline.note
    {
        bail!("the scenario's own manipulator: {n}");
    }
    let bar = super::sweep::progress_bar(a.budget, "designs");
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
    let search = Search {
        problem: &p,
        threads,
        budget: a.budget,
        log: Mutex::new(Vec::new()),
        next_index: AtomicUsize::new(0),
        interrupt: Some(&stop),
        on_done: &on_done,
    };
    let lower: Vec<f64> = p.vars.iter().map(|v| v.lo).collect();
    let upper: Vec<f64> = p.vars.iter().map(|v| v.hi).collect();
    let solver = ParticleSwarm::new((lower, upper), particles)
        .with_rng_generator(Xoshiro256PlusPlus::seed_from_u64(a.seed));
    // Enough iterations to spend the budget; the last batch is cut at the budget.
    let iterations = a.budget.div_ceil(particles).saturating_sub(1) as u64;
    // The search ends by its iterations, by the budget (its last batch cut short) or by
    // Ctrl-C; either way the log holds every design evaluated, which is the result.
    let _ = Executor::new(Cost(&search), solver)
        .configure(|s| s.max_iters(iterations))
        .run();
    bar.finish_and_clear();
    let interrupted = stop.load(Ordering::Relaxed);
    let mut evals = search.log.into_inner().unwrap_or_else(|e| e.into_inner());
    evals.sort_by_key(|e| e.index);
    let best = evals
        .iter()
        .filter(|e| e.margin > 0.0)
        .fold(None::<&Evaluation>, |b, e| match b {
            Some(b) if b.margin >= e.margin => Some(b),
            _ => Some(e),
        });
    let front = pareto(&evals, &p.objectives);
    let out_json = json!({
        "best": best.map(|b| record_json(b, &p)),
        "baseline": record_json(&baseline, &p),
        "evaluations": evals.len(),
        "seed": a.seed,
        "budget": a.budget,
        "particles": particles,
        "vary": p.vars.iter().map(|v| json!({"key": v.name, "lo": v.lo, "hi": v.hi})).collect::<Vec<_>>(),
        "tasks": p.tasks.iter().map(|t| t.name.clone()).collect::<Vec<_>>(),
        "interrupted": interrupted,
        "pareto": front.iter().map(|e| record_json(e, &p)).collect::<Vec<_>>(),
    });
    if a.json {
        println!("{}", serde_json::to_string_pretty(&out_json)?);
    } else {
        print_summary(&p, best, &baseline, evals.len());
        println!(
            "searched   {} designs (seed {}), Pareto front of {}",
            evals.len(),
            a.seed,
            front.len()
        );
    }
    if let Some(dir) = &a.out {
        write_out(
            dir, &p, &evals, &front, best, &baseline, &out_json, a.no_plots,
        )?;
    }
    if interrupted {
        eprintln!(
            "rrr3: interrupted after {} designs; the result is the best so far",
            evals.len()
        );
        return Ok(crate::common::exit_interrupted());
    }
    Ok(match best {
        Some(_) => ExitCode::SUCCESS,
        None => {
            let never: Vec<&str> = p
                .tasks
                .iter()
                .enumerate()
                .filter(|(k, _)| {
                    evals
                        .iter()
                        .all(|e| e.per_task.get(*k).is_none_or(|t| t.margin <= 0.0))
                })
                .map(|(_, t)| t.name.as_str())
                .collect();
            eprintln!(
                "rrr3: no design of the {} evaluated has a corridor through every task; {}",
                evals.len(),
                if never.is_empty() {
                    "each task was passed by some design, but never all by one".to_string()
                } else {
                    format!(
                        "no design has a corridor through task(s) {} (out of reach, or S = 0 \
                         on every orientation profile)",
                        never.join(", ")
                    )
                }
            );
            ExitCode::from(1)
        }
    })
}

#[allow(
    clippy::too_many_arguments,
    reason = "the output files of one design run"
)]
fn write_out(
    dir: &Path,
    p: &Problem,
    evals: &[Evaluation],
    front: &[Evaluation],
    best: Option<&Evaluation>,
    baseline: &Evaluation,
    out_json: &Value,
    no_plots: bool,
) -> Result<()> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("creating output directory {}", dir.display()))?;
    let write = |name: &str, text: &str| -> Result<()> {
        let path = dir.join(name);
        let mut f =
            std::fs::File::create(&path).with_context(|| format!("writing {}", path.display()))?;
        f.write_all(text.as_bytes())
            .with_context(|| format!("writing {}", path.display()))
    };
    write(
        "design.json",
        &(serde_json::to_string_pretty(out_json)? + "\n"),
    )?;
    write("evaluations.csv", &csv(evals, p))?;
    write("pareto.csv", &csv(front, p))?;
    if let Some(b) = best {
        // best.toml: the first task with the best design; best_task2.toml, …: the others.
        let scenarios = p.task_scenarios(&p.candidate(&b.values)?)?;
        for (k, (sc, t)) in scenarios.iter().zip(&p.tasks).enumerate() {
            let name = if k == 0 {
                "best.toml".to_string()
            } else {
                format!("best_task{}.toml", k + 1)
            };
            write(
                &name,
                &format!(
                    "# rrr3 design: the best design found (margin {}), task {} (m* = {})\n{}",
                    b.margin,
                    t.name,
                    b.per_task.get(k).map_or(f64::NAN, |r| r.margin),
                    sc.to_toml()?
                ),
            )?;
        }
    }
    if !no_plots {
        write_figures(dir, p, evals, front, best, baseline)?;
    }
    eprintln!("rrr3: wrote {}", dir.display());
    Ok(())
}

/// The figures: the corridor maps of the baseline and the best design (first task), the
/// two robots at the start pose, and the Pareto front when a secondary objective was asked.
fn write_figures(
    dir: &Path,
    p: &Problem,
    evals: &[Evaluation],
    front: &[Evaluation],
    best: Option<&Evaluation>,
    baseline: &Evaluation,
) -> Result<()> {
    use crate::common::ScenarioParts;
    use rrr3_plot::{
        DesignPareto, DesignRobot, DesignRobots, Formats, corridor_map_spec, write_corridor_figure,
        write_design_pareto, write_design_robots,
    };
    let task = &p.tasks[0];
    let mut robots: Vec<(String, Scenario)> = vec![(
        format!("baseline: m* = {:.4}", baseline.margin),
        task.scenario.clone(),
    )];
    if let Some(b) = best {
        robots.push((
            format!("best: m* = {:.4}", b.margin),
            p.candidate(&b.values)?,
        ));
    }
    let mut built = Vec::new();
    for (k, (label, sc)) in robots.iter().enumerate() {
        let parts = ScenarioParts::of(sc, &task.base_dir)?;
        let c = sc.corridor(&task.base_dir)?;
        let spec = corridor_map_spec(&c.coarse, None);
        let map = rrr3_analysis::path_map_degrees(
            &parts.manipulator,
            parts.mode,
            &parts.reference,
            &spec,
        )?;
        let name = if k == 0 {
            "corridor_baseline"
        } else {
            "corridor_best"
        };
        write_corridor_figure(
            dir,
            name,
            &parts.context(sc),
            &c.coarse,
            &map,
            None,
            Formats::PNG,
        )?;
        let start = *sc.build(&task.base_dir)?.start();
        built.push((label.clone(), parts.manipulator, start));
    }
    let paths = p
        .tasks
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
                .map(|(label, m, c)| DesignRobot {
                    label: label.clone(),
                    manipulator: m,
                    config: *c,
                })
                .collect(),
            paths,
        },
        Formats::PNG,
    )?;
    if let Some(o) = p.objectives.first() {
        let value = |e: &Evaluation| match o {
            Objective::Torque => e.torque_nm,
            Objective::Size => e.size_m,
        };
        let pt = |e: &Evaluation| value(e).map(|v| (e.margin, v));
        let baseline_pt = match o {
            Objective::Size => pt(baseline),
            Objective::Torque => p
                .peak_torque(&p.task_scenarios(&task.scenario)?, None)
                .map(|t| (baseline.margin, t)),
        };
        write_design_pareto(
            dir,
            &DesignPareto {
                title: format!("rrr3 design: margin against {}", objective_name(*o)),
                subtitle: format!(
                    "{} designs over {}; tasks: {}",
                    evals.len(),
                    p.vars
                        .iter()
                        .map(|v| v.name.trim_start_matches("manipulator."))
                        .collect::<Vec<_>>()
                        .join(", "),
                    p.tasks
                        .iter()
                        .map(|t| t.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
                objective_label: objective_name(*o).to_string(),
                designs: evals
                    .iter()
                    .filter(|e| e.margin > 0.0)
                    .filter_map(pt)
                    .collect(),
                front: front.iter().filter_map(pt).collect(),
                baseline: baseline_pt,
                best: best.and_then(pt),
            },
            Formats::PNG,
        )?;
    }
    Ok(())
}

fn objective_name(o: Objective) -> &'static str {
    match o {
        Objective::Torque => "peak |τ| of the planned runs (N·m)",
        Objective::Size => "footprint: largest base-pivot distance (m)",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vary_parses_keys_elements_and_refuses_bad_bounds() {
        let v = parse_vary("manipulator.platform_side_m=0.1:0.2").unwrap();
        assert_eq!(
            (v.key.as_str(), v.index, v.lo, v.hi),
            ("manipulator.platform_side_m", None, 0.1, 0.2)
        );
        let v = parse_vary("manipulator.base_centre_m[1]=-0.1:0.3").unwrap();
        assert_eq!(
            (v.key.as_str(), v.index),
            ("manipulator.base_centre_m", Some(1))
        );
        for bad in [
            "k=0.2:0.1",
            "k=1:1",
            "k=a:1",
            "k=1",
            "k",
            "k[x]=0:1",
            "k=0:inf",
        ] {
            assert!(parse_vary(bad).is_err(), "{bad}");
        }
    }

    fn eval(index: usize, margin: f64, torque: f64) -> Evaluation {
        Evaluation {
            index,
            values: vec![index as f64],
            margin,
            per_task: Vec::new(),
            torque_nm: Some(torque),
            size_m: None,
            note: None,
        }
    }

    #[test]
    fn the_front_is_the_non_dominated_set() {
        let evals = [
            eval(0, 0.5, 10.0),
            eval(1, 0.6, 12.0),
            eval(2, 0.4, 11.0), // dominated by 0
            eval(3, 0.0, 1.0),  // no corridor
            eval(4, 0.6, 13.0), // dominated by 1
            eval(5, 0.3, 9.0),
        ];
        let f = pareto(&evals, &[Objective::Torque]);
        let idx: Vec<usize> = f.iter().map(|e| e.index).collect();
        assert_eq!(idx, [1, 0, 5]);
        let f = pareto(&evals, &[]);
        let idx: Vec<usize> = f.iter().map(|e| e.index).collect();
        assert_eq!(idx, [1, 4]);
    }
}
