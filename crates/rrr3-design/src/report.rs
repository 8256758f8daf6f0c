//! The outputs of a search: the Pareto front, `design.json`, the CSV rows, `best.toml`.

use std::path::Path;

use serde_json::{Map, Value, json};

use crate::{DesignError, DesignRun, Evaluation, Objective, Problem};

/// The non-dominated designs: margin > 0, higher margin and lower asked objectives (a design
/// without a value of an asked objective is left out); of designs with the same values, the
/// first evaluated. Sorted by margin, highest first.
pub fn pareto(evals: &[Evaluation], objectives: &[Objective]) -> Vec<Evaluation> {
    let score = |e: &Evaluation| -> Option<Vec<f64>> {
        let mut s = vec![-e.margin];
        for o in objectives {
            s.push(o.of(e)?);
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

/// One design as a JSON record: `values` {name: value}, `margin`, `per_task`, the asked
/// objectives (`torque_nm`, `size_m`), and `note` when there is one.
pub fn record_json(e: &Evaluation, p: &Problem) -> Value {
    let mut values = Map::new();
    for (var, v) in p.vars().iter().zip(&e.values) {
        values.insert(var.name().to_string(), json!(v));
    }
    let mut r = Map::new();
    r.insert("values".into(), Value::Object(values));
    r.insert("margin".into(), json!(e.margin));
    r.insert(
        "per_task".into(),
        e.per_task
            .iter()
            .map(|t| {
                json!({
                    "name": t.name,
                    "margin": t.margin,
                    "fixed_orientation_min_abs_s": t.fixed_orientation_min_abs_s,
                })
            })
            .collect(),
    );
    if p.objectives().contains(&Objective::Torque) {
        r.insert("torque_nm".into(), json!(e.torque_nm));
    }
    if p.objectives().contains(&Objective::Size) {
        r.insert("size_m".into(), json!(e.size_m));
    }
    if let Some(n) = &e.note {
        r.insert("note".into(), json!(n));
    }
    Value::Object(r)
}

impl DesignRun {
    /// `design.json` (and `rrr3 design --json`): `best`, `baseline`, `evaluations` (the
    /// count), `seed`, `budget`, `particles`, `vary`, `tasks`, `interrupted`, `pareto`.
    pub fn to_json(&self, p: &Problem) -> Value {
        json!({
            "best": self.best().map(|b| record_json(b, p)),
            "baseline": record_json(&self.baseline, p),
            "evaluations": self.evaluations.len(),
            "seed": self.options.seed,
            "budget": self.options.budget,
            "particles": self.particles,
            "vary": p.vars().iter().map(|v| json!({"key": v.name(), "lo": v.lo(), "hi": v.hi()})).collect::<Vec<_>>(),
            "tasks": p.tasks().iter().map(|t| t.name.clone()).collect::<Vec<_>>(),
            "interrupted": self.interrupted,
            "pareto": self.pareto.iter().map(|e| record_json(e, p)).collect::<Vec<_>>(),
        })
    }
}

/// `evaluations.csv` / `pareto.csv`: one row per design: `index`, each variable, `margin`,
/// per task `margin[NAME]` and `fixed_orientation_min_abs_s[NAME]`, `torque_nm`, `size_m`,
/// `note` (empty where a design has no value).
pub fn evaluations_csv(rows: &[Evaluation], p: &Problem) -> String {
    let mut header: Vec<String> = vec!["index".into()];
    header.extend(p.vars().iter().map(|v| v.name().to_string()));
    header.push("margin".into());
    for t in p.tasks() {
        header.push(format!("margin[{}]", t.name));
        header.push(format!("fixed_orientation_min_abs_s[{}]", t.name));
    }
    header.extend(["torque_nm", "size_m", "note"].map(String::from));
    let cell = |s: &str| {
        if s.contains([',', '"', '\n', '\r']) {
            format!("\"{}\"", s.replace('"', "\"\""))
        } else {
            s.to_string()
        }
    };
    let num = |v: f64| ryu::Buffer::new().format(v).to_string();
    let mut out = header.iter().map(|h| cell(h)).collect::<Vec<_>>().join(",");
    out.push('\n');
    for e in rows {
        let mut cells = vec![e.index.to_string()];
        cells.extend(e.values.iter().map(|v| num(*v)));
        cells.push(num(e.margin));
        for k in 0..p.tasks().len() {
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

/// Writes a search's files into `dir` (made if missing): `design.json`, `evaluations.csv`,
/// `pareto.csv`, and with a best design `best.toml` (the first task with it, a complete
/// scenario that `rrr3 corridor` and `rrr3 run` accept) and `best_task2.toml`, … for the
/// other tasks.
pub fn write_files(dir: &Path, p: &Problem, run: &DesignRun) -> Result<(), DesignError> {
    let io = |path: &Path, e: std::io::Error| DesignError::Option {
        option: "out",
        why: format!("writing {}: {e}", path.display()),
    };
    std::fs::create_dir_all(dir).map_err(|e| io(dir, e))?;
    let write = |name: &str, text: &str| -> Result<(), DesignError> {
        let path = dir.join(name);
        std::fs::write(&path, text).map_err(|e| io(&path, e))
    };
    let json = serde_json::to_string_pretty(&run.to_json(p)).unwrap_or_default();
    write("design.json", &(json + "\n"))?;
    write("evaluations.csv", &evaluations_csv(&run.evaluations, p))?;
    write("pareto.csv", &evaluations_csv(&run.pareto, p))?;
    if let Some(b) = run.best() {
        let scenarios = p.task_scenarios(&b.values)?;
        for (k, (sc, t)) in scenarios.iter().zip(p.tasks()).enumerate() {
            let name = if k == 0 {
                "best.toml".to_string()
            } else {
                format!("best_task{}.toml", k + 1)
            };
            let text = sc
                .to_toml()
                .map_err(|e| DesignError::scenario(format!("task {}: best.toml", t.name), e))?;
            let m = b.per_task.get(k).map_or(0.0, |r| r.margin);
            write(
                &name,
                &format!(
                    "# rrr3 design: the best design found (margin {}), task {} (m* = {m})\n{text}",
                    b.margin, t.name
                ),
            )?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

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
