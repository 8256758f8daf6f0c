//! The sweep's files: `sweep.json` (the grid, the base scenario, the shard, the rows) and
//! `sweep.csv` (one row per point), written and read here, and the merge of shards back into
//! one grid. `rrr3 sweep` and `rrr3 sweep merge` call these; nothing else writes them.

use std::path::{Path, PathBuf};

use serde_json::{Map, Value, json};

use crate::{Grid, GridRow, Scenario, Shard, SimError};

/// The summary columns of `sweep.csv`, in order, each with its number of entries (per-joint
/// arrays are written `name_1`, `name_2`, `name_3`): the [`crate::Summary`]'s fields as it
/// serialises them ([`crate::Summary::columns`]), then the row's `tau_max_abs_nm`.
pub fn sweep_summary_columns() -> Vec<(String, usize)> {
    let mut cols = crate::Summary::columns();
    cols.push(("tau_max_abs_nm".into(), 1));
    cols
}

/// What one `sweep.json` holds: the grid, the base scenario, which rows, and the rows.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepFile {
    /// `[{ "key", "values" }]`, in axis order.
    grid: Value,
    /// Number of points of the whole grid.
    points: usize,
    /// The base scenario (TOML), before the grid's keys are set.
    scenario_toml: String,
    /// The shard these rows are (`"0/1"` for the whole grid).
    shard: String,
    /// One flat object per run, in grid order.
    rows: Vec<Map<String, Value>>,
    /// Whether a Ctrl-C / SIGTERM cut the sweep short (the rows are the runs that finished).
    interrupted: bool,
}

impl SweepFile {
    /// The file of `rows` (from [`crate::run_grid`]) of `shard` of `grid` over `base`.
    ///
    /// # Errors
    /// [`SimError::Serialize`] for a value JSON cannot hold.
    pub fn new(
        grid: &Grid,
        base: &Scenario,
        shard: Shard,
        rows: &[GridRow],
        interrupted: bool,
    ) -> Result<Self, SimError> {
        Ok(Self {
            grid: Value::Array(
                grid.axes()
                    .iter()
                    .map(|a| json!({ "key": a.key, "values": a.values }))
                    .collect(),
            ),
            points: grid.len(),
            scenario_toml: base.to_toml()?,
            shard: shard.to_string(),
            rows: rows
                .iter()
                .map(GridRow::to_json)
                .collect::<Result<_, _>>()?,
            interrupted,
        })
    }

    /// The grid's keys, in axis order.
    pub fn keys(&self) -> Vec<String> {
        self.grid
            .as_array()
            .map(|axes| {
                axes.iter()
                    .filter_map(|a| a["key"].as_str().map(str::to_string))
                    .collect()
            })
            .unwrap_or_default()
    }

    /// The grid as `sweep.json` has it: `[{ "key", "values" }]`.
    pub fn grid(&self) -> &Value {
        &self.grid
    }

    /// The number of points of the whole grid.
    pub fn points(&self) -> usize {
        self.points
    }

    /// The rows, one flat object per run, in grid order.
    pub fn rows(&self) -> &[Map<String, Value>] {
        &self.rows
    }

    /// Whether the sweep was cut short.
    pub fn interrupted(&self) -> bool {
        self.interrupted
    }

    /// `sweep.json`'s content.
    pub fn to_json(&self) -> Value {
        json!({
            "grid": self.grid,
            "points": self.points,
            "shard": self.shard,
            "scenario_toml": self.scenario_toml,
            "interrupted": self.interrupted,
            "rows": self.rows,
        })
    }

    /// Reads `dir/sweep.json`.
    ///
    /// # Errors
    /// [`SimError::Io`] for a file that cannot be read, [`SimError::SweepFile`] for one that
    /// is not a sweep file (naming the field).
    pub fn read(dir: &Path) -> Result<Self, SimError> {
        let path = dir.join("sweep.json");
        let shown = path.display().to_string();
        let text = std::fs::read_to_string(&path).map_err(|source| SimError::Io {
            path: shown.clone(),
            source,
        })?;
        let bad = |why: String| SimError::SweepFile {
            path: shown.clone(),
            why,
        };
        let v: Value = serde_json::from_str(&text).map_err(|e| bad(e.to_string()))?;
        let field = |name: &str| v.get(name).ok_or_else(|| bad(format!("no field `{name}`")));
        let rows = field("rows")?
            .as_array()
            .ok_or_else(|| bad("`rows` is not an array".into()))?
            .iter()
            .map(|r| {
                r.as_object()
                    .cloned()
                    .ok_or_else(|| bad("a row is not an object".into()))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let text_of = |name: &str| -> Result<String, SimError> {
            field(name)?
                .as_str()
                .map(str::to_string)
                .ok_or_else(|| bad(format!("`{name}` is not a string")))
        };
        let interrupted = match v.get("interrupted") {
            None => false,
            Some(b) => b
                .as_bool()
                .ok_or_else(|| bad("`interrupted` is not a boolean".into()))?,
        };
        Ok(Self {
            grid: field("grid")?.clone(),
            points: field("points")?
                .as_u64()
                .ok_or_else(|| bad("`points` is not a count".into()))? as usize,
            scenario_toml: text_of("scenario_toml")?,
            shard: text_of("shard")?,
            interrupted,
            rows,
        })
    }

    /// Writes `sweep.json` and `sweep.csv` into `dir` (made if missing); returns their paths.
    ///
    /// # Errors
    /// [`SimError::Io`].
    pub fn write(&self, dir: &Path) -> Result<Vec<PathBuf>, SimError> {
        let io = |p: &Path| {
            let path = p.display().to_string();
            move |source| SimError::Io { path, source }
        };
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        let json =
            serde_json::to_string_pretty(&self.to_json()).map_err(|e| SimError::Serialize {
                what: "sweep.json",
                message: e.to_string(),
            })?;
        let path = dir.join("sweep.json");
        std::fs::write(&path, json + "\n").map_err(io(&path))?;
        let csv = dir.join("sweep.csv");
        std::fs::write(&csv, self.csv()).map_err(io(&csv))?;
        Ok(vec![path, csv])
    }

    /// `sweep.csv`: `index`, every key set, then [`sweep_summary_columns`].
    pub fn csv(&self) -> String {
        let keys = self.keys();
        let columns = sweep_summary_columns();
        let mut header: Vec<String> = vec!["index".into()];
        header.extend(keys.iter().cloned());
        for (name, n) in &columns {
            if *n == 1 {
                header.push(name.clone());
            } else {
                header.extend((1..=*n).map(|j| format!("{name}_{j}")));
            }
        }
        let mut out = header
            .iter()
            .map(|h| csv_cell(h))
            .collect::<Vec<_>>()
            .join(",");
        out.push('\n');
        for row in &self.rows {
            let mut cells = vec![cell(row.get("index"))];
            cells.extend(keys.iter().map(|k| cell(row.get(k))));
            for (name, n) in &columns {
                match (row.get(name.as_str()), *n) {
                    (v, 1) => cells.push(cell(v)),
                    (Some(Value::Array(a)), n) => {
                        cells.extend((0..n).map(|j| cell(a.get(j))));
                    }
                    (_, n) => cells.extend(std::iter::repeat_n(String::new(), n)),
                }
            }
            out.push_str(&cells.join(","));
            out.push('\n');
        }
        out
    }

    /// The shards' files joined back into the whole grid: checked to be one grid of one
    /// scenario, each point exactly once, the rows in grid order. `names` names each file in
    /// errors (its directory).
    ///
    /// # Errors
    /// [`SimError::Merge`] naming the shard or the point that is wrong.
    pub fn merge(files: Vec<(String, SweepFile)>) -> Result<SweepFile, SimError> {
        let bad = |why: String| SimError::Merge { why };
        let mut files = files.into_iter();
        let (first_name, first) = files
            .next()
            .ok_or_else(|| bad("no shard to merge".into()))?;
        let mut merged = SweepFile {
            shard: "0/1".into(),
            ..first
        };
        for (name, f) in files {
            if f.grid != merged.grid || f.points != merged.points {
                return Err(bad(format!(
                    "{name} is a sweep of another grid than {first_name}"
                )));
            }
            if f.scenario_toml != merged.scenario_toml {
                return Err(bad(format!(
                    "{name} is a sweep of another scenario than {first_name}"
                )));
            }
            merged.interrupted |= f.interrupted;
            merged.rows.extend(f.rows);
        }
        let index = |r: &Map<String, Value>| r.get("index").and_then(Value::as_u64);
        if let Some(r) = merged.rows.iter().find(|r| index(r).is_none()) {
            return Err(bad(format!(
                "a row has no index: {}",
                Value::Object(r.clone())
            )));
        }
        merged.rows.sort_by_key(|r| index(r).unwrap_or(u64::MAX));
        for (i, r) in merged.rows.iter().enumerate() {
            let got = index(r).unwrap_or(u64::MAX) as usize;
            if got < i {
                return Err(bad(format!("point {got} is in more than one shard")));
            }
            if got > i {
                return Err(bad(format!(
                    "point {i} is in none of the shards (give every shard once)"
                )));
            }
        }
        if merged.rows.len() != merged.points {
            return Err(bad(format!(
                "points {}..{} are in none of the shards (give every shard once)",
                merged.rows.len(),
                merged.points
            )));
        }
        Ok(merged)
    }
}

/// A JSON value as the text of a CSV cell (strings bare, `null` empty, arrays as JSON).
fn cell(v: Option<&Value>) -> String {
    match v {
        None | Some(Value::Null) => String::new(),
        Some(Value::String(s)) => csv_cell(s),
        Some(other) => csv_cell(&other.to_string()),
    }
}

/// A CSV cell, quoted when it holds a comma, a quote or a line break (RFC 4180).
fn csv_cell(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::GridAxis;

    /// `sweep.csv`'s summary columns, the file contract (`docs/output.md`): the list is
    /// derived from `Summary`, so a change of the struct changes the file, and this pin
    /// makes that a decision.
    const CONTRACT: [(&str, usize); 23] = [
        ("status", 1),
        ("stop_reason", 1),
        ("stop_detail", 1),
        ("t_end_s", 1),
        ("alpha_min_rad", 1),
        ("alpha_max_rad", 1),
        ("s_min_abs", 1),
        ("t_s_min_abs_s", 1),
        ("e_max_m", 1),
        ("tau_min_nm", 3),
        ("tau_max_nm", 3),
        ("tau_s_max_abs_nm", 3),
        ("loop_residual_max", 1),
        ("energy_residual_j", 1),
        ("e_rms_m", 1),
        ("e_est_max_m", 1),
        ("saturated_time_s", 3),
        ("wall_time_s", 1),
        ("records", 1),
        ("steps", 1),
        ("rejected_steps", 1),
        ("evaluations", 1),
        ("tau_max_abs_nm", 1),
    ];

    #[test]
    fn summary_columns_are_a_real_rows_fields_in_order() {
        let mut sc = Scenario::paper();
        sc.run.duration_s = 0.002;
        let grid = Grid::new(vec![GridAxis::floats("controller.k_nm", &[115.0])]).unwrap();
        let row = crate::run_grid(&sc, Path::new("."), &grid, Shard::ALL, 1)
            .unwrap()
            .remove(0);
        let columns = sweep_summary_columns();
        let pinned: Vec<(String, usize)> =
            CONTRACT.iter().map(|(n, k)| ((*n).into(), *k)).collect();
        assert_eq!(columns, pinned);
        // A real run's row, read back in its written order: the summary's fields (the
        // scenario left out), then the row's own `tau_max_abs_nm`, with these arities.
        let text = serde_json::to_string(&row.summary).unwrap();
        let mut of_run = serde_json::from_str::<crate::output::OrderedKeys>(&text)
            .unwrap()
            .0;
        of_run.push(("tau_max_abs_nm".into(), 1));
        assert_eq!(of_run, columns);
        let json = row.to_json().unwrap();
        for (name, n) in &columns {
            let len = json[name.as_str()].as_array().map_or(1, Vec::len);
            assert_eq!(len, *n, "{name}");
        }
    }

    #[test]
    fn csv_cells_are_quoted_only_when_needed() {
        assert_eq!(csv_cell("a"), "a");
        assert_eq!(csv_cell("a,b"), "\"a,b\"");
        assert_eq!(csv_cell("say \"x\""), "\"say \"\"x\"\"\"");
        assert_eq!(cell(Some(&Value::Null)), "");
        assert_eq!(cell(Some(&json!(1.5))), "1.5");
    }

    #[test]
    fn shards_merge_back_into_the_grid_and_a_missing_or_repeated_point_is_named() {
        let mut sc = Scenario::paper();
        sc.run.duration_s = 0.002;
        let grid = Grid::new(vec![GridAxis::floats(
            "controller.k_nm",
            &[100.0, 110.0, 120.0],
        )])
        .unwrap();
        let shard = |i| {
            let s = Shard::new(i, 2).unwrap();
            let rows = crate::run_grid(&sc, Path::new("."), &grid, s, 1).unwrap();
            (
                format!("shard{i}"),
                SweepFile::new(&grid, &sc, s, &rows, false).unwrap(),
            )
        };
        let all = crate::run_grid(&sc, Path::new("."), &grid, Shard::ALL, 1).unwrap();
        let whole = SweepFile::new(&grid, &sc, Shard::ALL, &all, false).unwrap();
        let without_wall = |f: &SweepFile| -> Vec<Map<String, Value>> {
            f.rows()
                .iter()
                .map(|r| {
                    let mut r = r.clone();
                    r.remove("wall_time_s");
                    r
                })
                .collect()
        };
        let merged = SweepFile::merge(vec![shard(1), shard(0)]).unwrap();
        assert_eq!(without_wall(&merged), without_wall(&whole));
        assert_eq!(merged.points(), 3);
        let e = SweepFile::merge(vec![shard(0)]).unwrap_err().to_string();
        assert!(e.contains("points 1..3 are in none"), "{e}");
        let e = SweepFile::merge(vec![shard(0), shard(0), shard(1)])
            .unwrap_err()
            .to_string();
        assert!(e.contains("in more than one shard"), "{e}");
    }

    #[test]
    fn a_file_round_trips_and_a_bad_one_names_its_field() {
        let dir = std::env::temp_dir().join(format!("rrr3-sweep-file-{}", std::process::id()));
        let mut sc = Scenario::paper();
        sc.run.duration_s = 0.002;
        let grid = Grid::new(vec![GridAxis::floats("controller.k_nm", &[115.0])]).unwrap();
        let rows = crate::run_grid(&sc, Path::new("."), &grid, Shard::ALL, 1).unwrap();
        let f = SweepFile::new(&grid, &sc, Shard::ALL, &rows, true).unwrap();
        f.write(&dir).unwrap();
        let back = SweepFile::read(&dir).unwrap();
        assert_eq!(back.to_json(), f.to_json());
        std::fs::write(dir.join("sweep.json"), r#"{"grid": [], "rows": []}"#).unwrap();
        let e = SweepFile::read(&dir).unwrap_err().to_string();
        assert!(e.contains("no field `points`"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
