//! The problem: tasks, variables, objectives; and the evaluation of one design.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use rrr3_sim::{KeepRecords, Outcome, RunOptions, Scenario, Summary};
use serde::{Deserialize, Serialize};

use crate::{DesignError, Var};
use rrr3_sim::error_chain;

/// The equilateral-base key: varying it replaces the scenario's `manipulator.base_m`.
pub const BASE_SIDE_KEY: &str = "manipulator.base_side_m";
/// The base placement key (the equilateral base's centre).
pub const BASE_CENTRE_KEY: &str = "manipulator.base_centre_m";

/// A secondary objective of the Pareto front (the primary one is the margin).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Objective {
    /// Peak |τ| (N·m) of the `planned` controller's run of every task (lower is better).
    Torque,
    /// Footprint: the largest distance between two base pivots, m (lower is better).
    Size,
}

impl Objective {
    /// The name in options and outputs (`torque`, `size`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Torque => "torque",
            Self::Size => "size",
        }
    }

    /// A figure's axis label.
    pub fn label(self) -> &'static str {
        match self {
            Self::Torque => "peak |τ| of the planned runs (N·m)",
            Self::Size => "footprint: largest base-pivot distance (m)",
        }
    }

    /// The objective named `name` (`torque`, `size`).
    pub fn from_name(name: &str) -> Result<Self, DesignError> {
        match name {
            "torque" => Ok(Self::Torque),
            "size" => Ok(Self::Size),
            other => Err(DesignError::Option {
                option: "objective",
                why: format!("{other:?} is not one of \"torque\", \"size\""),
            }),
        }
    }

    /// The design's value of this objective, if it has one.
    pub fn of(self, e: &Evaluation) -> Option<f64> {
        match self {
            Self::Torque => e.torque_nm,
            Self::Size => e.size_m,
        }
    }
}

/// A task: a scenario and the directory its relative files (a CSV path) are read from.
#[derive(Clone, Debug)]
pub struct Task {
    /// The name in the outputs (the scenario's name, made unique by [`Problem::new`]).
    pub name: String,
    /// The scenario.
    pub scenario: Scenario,
    /// Where its relative files are read from.
    pub base_dir: PathBuf,
}

impl Task {
    /// A task named `name`.
    pub fn new(name: impl Into<String>, scenario: Scenario, base_dir: impl AsRef<Path>) -> Self {
        Self {
            name: name.into(),
            scenario,
            base_dir: base_dir.as_ref().to_path_buf(),
        }
    }
}

/// One task's result for a design.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TaskResult {
    /// The task.
    pub name: String,
    /// Its corridor margin m* (0 without a corridor).
    pub margin: f64,
    /// min |S| along the path at the start orientation held.
    pub fixed_orientation_min_abs_s: f64,
}

/// One evaluated design.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// Its number in the search (`usize::MAX` for the baseline).
    pub index: usize,
    /// The variables' values, in the problem's order.
    pub values: Vec<f64>,
    /// The least margin over the tasks (0 when a task has no corridor, or the design is
    /// refused).
    pub margin: f64,
    /// Per task.
    pub per_task: Vec<TaskResult>,
    /// Peak |τ| of the `planned` runs, when asked and every run completed.
    pub torque_nm: Option<f64>,
    /// The footprint: the largest distance between two base pivots.
    pub size_m: Option<f64>,
    /// Why the design scores 0 when no task says so (a refused geometry, the footprint).
    pub note: Option<String>,
}

/// What the search works on: the tasks, the variables, the objectives.
///
/// The robot is one robot: every design is the first task's scenario with the variables set
/// through the scenario parser, and the other tasks take its `[manipulator]` (keeping their
/// own working mode), contributing their path, start and `[corridor]`.
#[derive(Clone, Debug)]
pub struct Problem {
    /// The first task with its base in the form the variables need.
    first: Scenario,
    tasks: Vec<Task>,
    vars: Vec<Var>,
    objectives: Vec<Objective>,
    max_extent_m: Option<f64>,
}

impl Problem {
    /// The problem of `tasks` (at least one; repeated names get `#k`) over `vars` (distinct
    /// names), with secondary `objectives` and designs wider than `max_extent_m` scoring 0.
    ///
    /// When a variable is the equilateral base ([`BASE_SIDE_KEY`], [`BASE_CENTRE_KEY`]), the
    /// first task's `base_m` is replaced by the equilateral base of its b1–b2 side and
    /// centroid (a base without a centre: its path's centroid), and the centre is written
    /// out, so that the baseline is in the design space and every task shares one robot.
    /// Each bound is tried through the parser (the other variables at their baseline), so a
    /// bound the scenario refuses is named here, before any search.
    pub fn new(
        mut tasks: Vec<Task>,
        vars: Vec<Var>,
        objectives: Vec<Objective>,
        max_extent_m: Option<f64>,
    ) -> Result<Self, DesignError> {
        if tasks.is_empty() {
            return Err(DesignError::Option {
                option: "tasks",
                why: "at least one scenario".into(),
            });
        }
        if vars.is_empty() {
            return Err(DesignError::Option {
                option: "vary",
                why: "at least one design variable".into(),
            });
        }
        for k in 1..tasks.len() {
            if tasks[..k].iter().any(|t| t.name == tasks[k].name) {
                tasks[k].name = format!("{}#{}", tasks[k].name, k + 1);
            }
        }
        for (i, v) in vars.iter().enumerate() {
            if vars[..i].iter().any(|w| w.name() == v.name()) {
                return Err(DesignError::Vary {
                    name: v.name().to_string(),
                    why: "given twice".into(),
                });
            }
        }
        if let Some(m) = max_extent_m
            && !(m.is_finite() && m > 0.0)
        {
            return Err(DesignError::Option {
                option: "max_extent_m",
                why: format!("{m}: a finite length > 0, m"),
            });
        }
        let first = equilateral_first(&tasks[0].scenario, &vars)?;
        let p = Self {
            first,
            tasks,
            vars,
            objectives,
            max_extent_m,
        };
        let base = p.baseline_values()?;
        for (i, var) in p.vars.iter().enumerate() {
            for bound in [var.lo(), var.hi()] {
                let mut x = base.clone();
                x[i] = bound;
                p.task_scenarios(&x).map_err(|e| DesignError::Bound {
                    name: var.name().to_string(),
                    bound,
                    source: Box::new(e),
                })?;
            }
        }
        Ok(p)
    }

    /// The tasks.
    pub fn tasks(&self) -> &[Task] {
        &self.tasks
    }

    /// The design variables.
    pub fn vars(&self) -> &[Var] {
        &self.vars
    }

    /// The secondary objectives.
    pub fn objectives(&self) -> &[Objective] {
        &self.objectives
    }

    /// The footprint limit.
    pub fn max_extent_m(&self) -> Option<f64> {
        self.max_extent_m
    }

    /// The scenario edits of a design: each variable's key set to its value (an array
    /// filled, or one element replaced, as the key's current value in the first task is
    /// shaped; an integer key rounded).
    fn edits(&self, x: &[f64]) -> Result<Vec<(String, Option<toml::Value>)>, DesignError> {
        let mut edits: Vec<(String, Option<toml::Value>)> = Vec::new();
        for (var, &v) in self.vars.iter().zip(x) {
            let bad = |why: String| DesignError::Vary {
                name: var.name().to_string(),
                why,
            };
            let current = match edits.iter().find(|(k, _)| k == var.key()) {
                Some((_, value)) => value.clone(),
                None => self
                    .first
                    .get(var.key())
                    .map_err(|e| bad(error_chain(&e)))?,
            };
            let number = |old: Option<&toml::Value>| match old {
                Some(toml::Value::Integer(_)) => toml::Value::Integer(v.round() as i64),
                _ => toml::Value::Float(v),
            };
            let value = match (current, var.index()) {
                (Some(toml::Value::Array(mut a)), Some(i)) => {
                    let n = a.len();
                    let slot = a
                        .get_mut(i)
                        .ok_or_else(|| bad(format!("`{}` has {n} elements", var.key())))?;
                    *slot = number(Some(slot));
                    toml::Value::Array(a)
                }
                (Some(toml::Value::Array(a)), None) => {
                    toml::Value::Array(a.iter().map(|e| number(Some(e))).collect())
                }
                (_, Some(_)) => {
                    return Err(bad(format!(
                        "`{}` is not an array in the scenario",
                        var.key()
                    )));
                }
                (old, None) => number(old.as_ref()),
            };
            match edits.iter_mut().find(|(k, _)| k == var.key()) {
                Some(e) => e.1 = Some(value),
                None => edits.push((var.key().to_string(), Some(value))),
            }
        }
        Ok(edits)
    }

    /// The first task's scenario of a design, through the parser.
    pub fn candidate(&self, x: &[f64]) -> Result<Scenario, DesignError> {
        if x.len() != self.vars.len() {
            return Err(DesignError::Option {
                option: "design",
                why: format!("{} values for {} variables", x.len(), self.vars.len()),
            });
        }
        let edits = self.edits(x)?;
        let refs: Vec<(&str, Option<toml::Value>)> =
            edits.iter().map(|(k, v)| (k.as_str(), v.clone())).collect();
        self.first
            .with_edits(&refs)
            .map_err(|e| DesignError::scenario(format!("task {}", self.tasks[0].name), e))
    }

    /// Every task's scenario of a design (each keeps its working mode).
    pub fn task_scenarios(&self, x: &[f64]) -> Result<Vec<Scenario>, DesignError> {
        let first = self.candidate(x)?;
        self.with_robot(&first)
    }

    /// Every task's scenario with the manipulator of `first` (a first task's scenario).
    fn with_robot(&self, first: &Scenario) -> Result<Vec<Scenario>, DesignError> {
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
                sc.validate().map_err(|e| {
                    DesignError::scenario(format!("task {}: the design's manipulator", t.name), e)
                })?;
                Ok(sc)
            })
            .collect()
    }

    /// The variables' values in the first (prepared) scenario: the baseline design.
    pub fn baseline_values(&self) -> Result<Vec<f64>, DesignError> {
        self.vars
            .iter()
            .map(|var| {
                let bad = |why: String| DesignError::Vary {
                    name: var.name().to_string(),
                    why,
                };
                let v = self
                    .first
                    .get(var.key())
                    .map_err(|e| bad(error_chain(&e)))?;
                let elem = match (&v, var.index()) {
                    (Some(toml::Value::Array(a)), i) => a.get(i.unwrap_or(0)).cloned(),
                    (other, _) => other.clone(),
                };
                match elem {
                    Some(toml::Value::Float(f)) => Ok(f),
                    Some(toml::Value::Integer(i)) => Ok(i as f64),
                    _ => Err(bad("the scenario has no number there".into())),
                }
            })
            .collect()
    }

    /// The baseline: the first task's own robot, as given (not its equilateral form, which
    /// differs from it by rounding), on every task; an error if the layers refuse it.
    pub fn baseline(&self) -> Result<Evaluation, DesignError> {
        let values = self.baseline_values()?;
        let scenarios = self.with_robot(&self.tasks[0].scenario)?;
        let e = self.evaluate_scenarios(usize::MAX, &values, &scenarios, None);
        Ok(e)
    }

    /// Evaluates design `x` (never fails: a design the layers refuse scores 0 with a note).
    /// `interrupt` cuts the torque runs short.
    pub fn evaluate(&self, index: usize, x: &[f64], interrupt: Option<&AtomicBool>) -> Evaluation {
        match self.task_scenarios(x) {
            Ok(scenarios) => self.evaluate_scenarios(index, x, &scenarios, interrupt),
            Err(err) => Evaluation {
                note: Some(error_chain(&err)),
                ..empty(index, x)
            },
        }
    }

    /// Evaluates the robot of `scenarios` (one per task) on every task.
    fn evaluate_scenarios(
        &self,
        index: usize,
        x: &[f64],
        scenarios: &[Scenario],
        interrupt: Option<&AtomicBool>,
    ) -> Evaluation {
        let mut e = empty(index, x);
        match scenarios[0].base_pivots() {
            Ok(b) => {
                let d = |i: usize, j: usize| (b[i][0] - b[j][0]).hypot(b[i][1] - b[j][1]);
                e.size_m = Some(d(0, 1).max(d(1, 2)).max(d(2, 0)));
            }
            Err(err) => e.note = Some(error_chain(&err)),
        }
        let mut margin = f64::INFINITY;
        for (t, sc) in self.tasks.iter().zip(scenarios) {
            // The corridor at the task's grid, as `rrr3 corridor` reports it (its `margin`),
            // without the check at twice the resolution, which is a fifth of the cost.
            let (m, fixed) = match sc.corridor_grid(&t.base_dir) {
                Ok(c) if c.feasible => (c.margin, c.fixed_orientation_min_abs_s),
                Ok(c) => (0.0, c.fixed_orientation_min_abs_s),
                Err(err) => {
                    e.note
                        .get_or_insert_with(|| format!("{}: {}", t.name, error_chain(&err)));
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
            e.note = Some(format!("footprint {size:.4} m > max_extent_m {max}"));
            e.margin = 0.0;
        }
        if self.objectives.contains(&Objective::Torque) && e.margin > 0.0 {
            e.torque_nm = self.peak_torque(scenarios, interrupt);
        }
        e
    }

    /// Peak |τ| over the `planned` runs of every task; `None` if one does not complete.
    pub fn peak_torque(
        &self,
        scenarios: &[Scenario],
        interrupt: Option<&AtomicBool>,
    ) -> Option<f64> {
        let mut peak: f64 = 0.0;
        for (t, sc) in self.tasks.iter().zip(scenarios) {
            let s = planned_run(sc, &t.base_dir, interrupt).ok()?;
            if s.status != Outcome::Completed {
                return None;
            }
            peak = peak.max(
                (0..3)
                    .map(|j| s.stats.tau_min_nm[j].abs().max(s.stats.tau_max_nm[j].abs()))
                    .fold(0.0, f64::max),
            );
        }
        Some(peak)
    }

    /// The baseline's peak torque (the first task's own robot), for a figure.
    pub fn baseline_peak_torque(&self) -> Option<f64> {
        let scenarios = self.with_robot(&self.tasks[0].scenario).ok()?;
        self.peak_torque(&scenarios, None)
    }
}

fn empty(index: usize, x: &[f64]) -> Evaluation {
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

/// The first task prepared for the variables (see [`Problem::new`]).
fn equilateral_first(sc: &Scenario, vars: &[Var]) -> Result<Scenario, DesignError> {
    let mut first = sc.clone();
    if !vars
        .iter()
        .any(|v| v.key() == BASE_SIDE_KEY || v.key() == BASE_CENTRE_KEY)
    {
        return Ok(first);
    }
    let err = |e| DesignError::scenario("the first task's base as an equilateral one", e);
    let centre = |c: [f64; 2]| toml::Value::Array(c.iter().map(|&v| v.into()).collect());
    if let Some(b) = first.manipulator.base_m {
        // The scenario's own base as an equilateral one: its b1–b2 side, its centroid.
        let side = (b[1][0] - b[0][0]).hypot(b[1][1] - b[0][1]);
        let c = [0, 1].map(|k| (b[0][k] + b[1][k] + b[2][k]) / 3.0);
        first = first
            .with_edits(&[
                ("manipulator.base_m", None),
                (BASE_SIDE_KEY, Some(toml::Value::Float(side))),
                (BASE_CENTRE_KEY, Some(centre(c))),
            ])
            .map_err(err)?;
    }
    if first.manipulator.base_centre_m.is_none() {
        // A scenario's equilateral base without a centre is on its path's centroid; the
        // design writes it out, so that the other tasks share the first one's robot.
        let b = first.base_pivots().map_err(err)?;
        let c = [0, 1].map(|k| (b[0][k] + b[1][k] + b[2][k]) / 3.0);
        first = first
            .with_edits(&[(BASE_CENTRE_KEY, Some(centre(c)))])
            .map_err(err)?;
    }
    Ok(first)
}

/// The `planned` controller's run of a scenario, summarised.
fn planned_run(
    sc: &Scenario,
    base_dir: &Path,
    interrupt: Option<&AtomicBool>,
) -> Result<Summary, rrr3_sim::SimError> {
    let sc = sc.with_set("controller.kind", toml::Value::String("planned".into()))?;
    let sim = sc.build(base_dir)?;
    let run = sim.run_with(RunOptions {
        keep: KeepRecords::None,
        interrupt,
        ..RunOptions::keep_all()
    })?;
    Ok(Summary::of(&run))
}
