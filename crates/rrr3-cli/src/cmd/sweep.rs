//! `rrr3 sweep`: one scenario over the cartesian product of values of any scenario keys
//! (`--set KEY=VALUES`, repeatable), on all cores, optionally one deterministic shard of it;
//! and `rrr3 sweep merge`, which joins shards back into grid order.
//!
//! The grid, the shards and the runs are `rrr3_sim`'s (`Grid`, `Shard`,
//! `run_grid_with_progress`); this module parses the values, draws the progress bar and
//! writes `sweep.csv`, `sweep.json` and the figures. `sweep.csv` is always written from the
//! same JSON rows as `sweep.json`, so a merged `sweep.csv` is the unsharded one byte for
//! byte except the wall times.

use std::io::{IsTerminal as _, Write as _};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use anyhow::{Context, Result, anyhow, bail};
use rrr3_plot::{Formats, SweepAxis, SweepCell, SweepFigure, write_sweep_figures};
use rrr3_sim::{Grid, GridAxis, MAX_GRID_POINTS, Outcome, Scenario, Shard, run_grid_with_progress};
use serde_json::{Map, Value, json};

use crate::common::load_scenario;

#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub(crate) struct SweepArgs {
    #[command(subcommand)]
    action: Option<SweepAction>,
    /// A scenario key and its values, `KEY=FROM:TO:STEP`, `KEY=V1,V2,...` or strings
    /// (`manipulator.working_mode=+++,+-+`, `controller.kind=paper,servo`); repeat it for a
    /// grid (the cartesian product, the last key varying fastest). Every value is checked
    /// alone against the base scenario, then every point, before any run.
    #[arg(long = "set", value_name = "KEY=VALUES", allow_hyphen_values = true)]
    set: Vec<String>,
    /// Old form of `--set`: a parameter name (`k`, `kp`, `null_damping_per_s`, … or a
    /// dotted key), with `--values`.
    #[arg(long, hide = true, requires = "values")]
    param: Option<String>,
    /// Old form of `--set`: the values of `--param`.
    #[arg(long, hide = true, allow_hyphen_values = true, requires = "param")]
    values: Option<String>,
    /// Scenario file (TOML); default: the paper's scenario.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Null-space damping for every run, 1/s (overrides the file).
    #[arg(long, allow_hyphen_values = true)]
    null_damping: Option<f64>,
    /// Run only shard `I/N` (0-based I) of the grid: the I-th of N contiguous, balanced
    /// slices of the grid order. `rrr3 sweep merge` joins the shards.
    #[arg(long, value_name = "I/N")]
    shard: Option<String>,
    /// Worker threads (0: all cores).
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Write `sweep.csv`, `sweep.json` and the figures here.
    #[arg(long)]
    out: Option<PathBuf>,
    /// With --out: no figures.
    #[arg(long)]
    no_plots: bool,
    /// No table on stdout.
    #[arg(long)]
    quiet: bool,
    /// Old option: also write `sweep.json`'s content to this file.
    #[arg(long, hide = true)]
    json: Option<PathBuf>,
}

#[derive(clap::Subcommand)]
enum SweepAction {
    /// Join the shards written by `rrr3 sweep --shard I/N --out DIR` back into grid order
    /// (every point exactly once, the same grid and scenario in every shard).
    Merge {
        /// The shards' output directories.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Where to write the merged `sweep.csv`, `sweep.json` and figures.
        #[arg(long)]
        out: PathBuf,
        /// No figures.
        #[arg(long)]
        no_plots: bool,
    },
}

/// The summary columns of `sweep.csv`, in the order of `Summary`'s fields, with the number of
/// entries of the per-joint arrays (written as `name_1`, `name_2`, `name_3`). A unit test
/// holds this list to the fields the summary really has.
const SUMMARY_COLUMNS: &[(&str, usize)] = &[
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
    ("wall_time_s", 1),
    ("records", 1),
    ("steps", 1),
    ("rejected_steps", 1),
    ("evaluations", 1),
    ("e_rms_m", 1),
    ("e_est_max_m", 1),
    ("saturated_time_s", 3),
    ("tau_max_abs_nm", 1),
];

/// The values of one `--set`: `FROM:TO:STEP`, or a comma-separated list of integers,
/// numbers, booleans or strings.
fn parse_values(key: &str, text: &str) -> Result<Vec<toml::Value>> {
    let bad = |why: String| anyhow!("--set {key}={text}: {why}");
    if text.trim().is_empty() {
        return Err(bad("no values".into()));
    }
    let parts: Vec<&str> = text.split(':').map(str::trim).collect();
    if parts.len() > 1 {
        let [a, b, st] = parts.as_slice() else {
            return Err(bad("a range is FROM:TO:STEP".into()));
        };
        return parse_range(a, b, st).map_err(|e| bad(e.to_string()));
    }
    Ok(text.split(',').map(|p| scalar(p.trim())).collect())
}

/// One list item as the TOML value a file would give it: an integer, a float, a boolean,
/// or else a string (`+-+`, `dopri5`).
fn scalar(p: &str) -> toml::Value {
    if let Ok(i) = p.parse::<i64>() {
        return toml::Value::Integer(i);
    }
    if let Ok(v) = p.parse::<f64>()
        && v.is_finite()
    {
        return toml::Value::Float(v);
    }
    match p {
        "true" => toml::Value::Boolean(true),
        "false" => toml::Value::Boolean(false),
        _ => toml::Value::String(p.to_string()),
    }
}

/// `FROM:TO:STEP`, both ends included when TO lies on the grid (to 1e-9 of a step). Integer
/// texts give integers; decimals give the decimal values exactly rounded (`0:0.3:0.1` is
/// 0, 0.1, 0.2, 0.3, not 0.30000000000000004).
fn parse_range(a: &str, b: &str, st: &str) -> Result<Vec<toml::Value>> {
    let num = |p: &str| -> Result<f64> {
        let v: f64 = p.parse().map_err(|_| anyhow!("{p:?} is not a number"))?;
        if v.is_finite() {
            Ok(v)
        } else {
            bail!("{p:?} is not finite")
        }
    };
    let (fa, fb, fs) = (num(a)?, num(b)?, num(st)?);
    if !(fs > 0.0) {
        bail!("STEP must be > 0");
    }
    if fb < fa {
        bail!("FROM must be <= TO");
    }
    let n = ((fb - fa) / fs + 1e-9).floor();
    if !(n < MAX_GRID_POINTS as f64) {
        bail!("{} points is too many (at most {MAX_GRID_POINTS})", n + 1.0);
    }
    let n = n as i64;
    if let (Ok(ia), Ok(is)) = (a.parse::<i64>(), st.parse::<i64>())
        && b.parse::<i64>().is_ok()
    {
        return Ok((0..=n).map(|i| toml::Value::Integer(ia + is * i)).collect());
    }
    // Plain decimals: count in units of the finest decimal place, so that every value is the
    // correctly rounded decimal.
    let decimals = |p: &str| -> Option<u32> {
        if p.contains(['e', 'E']) {
            return None;
        }
        Some(p.split_once('.').map_or(0, |(_, f)| f.len() as u32))
    };
    if let (Some(da), Some(db), Some(ds)) = (decimals(a), decimals(b), decimals(st)) {
        let d = da.max(db).max(ds);
        let scale = 10f64.powi(d as i32);
        let (ua, us) = ((fa * scale).round(), (fs * scale).round());
        if d <= 12 && (ua.abs() + us * n as f64) < 2f64.powi(52) {
            return Ok((0..=n)
                .map(|i| toml::Value::Float((ua + us * i as f64) / scale))
                .collect());
        }
    }
    Ok((0..=n)
        .map(|i| toml::Value::Float(fa + fs * i as f64))
        .collect())
}

/// A TOML value as a user writes it on the command line.
fn show(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// The grid of `--set` (and the old `--param/--values`), each value checked alone against
/// `base` with the single-valued keys set, through the scenario parser, so that an error
/// names the key and the value.
fn grid_of(a: &SweepArgs, base: &Scenario) -> Result<Grid> {
    let mut axes = Vec::new();
    if let (Some(p), Some(v)) = (&a.param, &a.values) {
        let key = match rrr3_sim::SweepParam::parse(p) {
            Some(param) => param.key().to_string(),
            None => p.clone(),
        };
        axes.push(GridAxis {
            values: parse_values(&key, v)?,
            key,
        });
    }
    for spec in &a.set {
        let (key, values) = spec
            .split_once('=')
            .ok_or_else(|| anyhow!("--set {spec}: expected KEY=VALUES"))?;
        let key = key.trim();
        axes.push(GridAxis {
            key: key.to_string(),
            values: parse_values(key, values)?,
        });
    }
    if axes.is_empty() {
        bail!("sweep: give at least one --set KEY=VALUES");
    }
    // Keys given one value are set first: they hold for the whole grid, and another key's
    // values may need them (`sensors.noise_std_rad` needs `run.control_rate_hz > 0`).
    let mut fixed = base.clone();
    for axis in axes.iter().filter(|a| a.values.len() == 1) {
        fixed = fixed
            .with_set(&axis.key, axis.values[0].clone())
            .with_context(|| format!("--set {}={}", axis.key, show(&axis.values[0])))?;
    }
    for axis in &axes {
        for v in &axis.values {
            fixed
                .with_set(&axis.key, v.clone())
                .with_context(|| format!("--set {}={}", axis.key, show(v)))?;
        }
    }
    Ok(Grid::new(axes)?)
}

/// The grid as `sweep.json` describes it.
fn grid_json(grid: &Grid) -> Value {
    Value::Array(
        grid.axes()
            .iter()
            .map(|a| json!({ "key": a.key, "values": a.values }))
            .collect(),
    )
}

/// What one `sweep.json` holds: the grid, the base scenario, which rows, and the rows.
struct SweepFile {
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
    fn keys(&self) -> Vec<String> {
        self.grid
            .as_array()
            .map(|axes| {
                axes.iter()
                    .filter_map(|a| a["key"].as_str().map(str::to_string))
                    .collect()
            })
            .unwrap_or_default()
    }

    fn to_json(&self) -> Value {
        json!({
            "grid": self.grid,
            "points": self.points,
            "shard": self.shard,
            "scenario_toml": self.scenario_toml,
            "interrupted": self.interrupted,
            "rows": self.rows,
        })
    }

    fn read(dir: &Path) -> Result<Self> {
        let path = dir.join("sweep.json");
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("reading {}", path.display()))?;
        let v: Value =
            serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))?;
        let field = |name: &str| {
            v.get(name)
                .ok_or_else(|| anyhow!("{}: no field `{name}`", path.display()))
        };
        let rows = field("rows")?
            .as_array()
            .ok_or_else(|| anyhow!("{}: `rows` is not an array", path.display()))?
            .iter()
            .map(|r| {
                r.as_object()
                    .cloned()
                    .ok_or_else(|| anyhow!("{}: a row is not an object", path.display()))
            })
            .collect::<Result<Vec<_>>>()?;
        let text_of = |name: &str| -> Result<String> {
            field(name)?
                .as_str()
                .map(str::to_string)
                .ok_or_else(|| anyhow!("{}: `{name}` is not a string", path.display()))
        };
        Ok(Self {
            grid: field("grid")?.clone(),
            points: field("points")?
                .as_u64()
                .ok_or_else(|| anyhow!("{}: `points` is not a count", path.display()))?
                as usize,
            scenario_toml: text_of("scenario_toml")?,
            shard: text_of("shard")?,
            interrupted: v
                .get("interrupted")
                .and_then(Value::as_bool)
                .unwrap_or(false),
            rows,
        })
    }

    /// Writes `sweep.json`, `sweep.csv` and (unless `no_plots`) the figures into `dir`.
    fn write(&self, dir: &Path, no_plots: bool) -> Result<Vec<PathBuf>> {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("creating output directory {}", dir.display()))?;
        let mut written = Vec::new();
        let path = dir.join("sweep.json");
        std::fs::write(&path, serde_json::to_string_pretty(&self.to_json())? + "\n")
            .with_context(|| format!("writing {}", path.display()))?;
        written.push(path);
        let path = dir.join("sweep.csv");
        std::fs::write(&path, self.csv()).with_context(|| format!("writing {}", path.display()))?;
        written.push(path);
        if !no_plots && let Some(fig) = self.figure() {
            for f in write_sweep_figures(dir, &fig, Formats::BOTH)? {
                written.extend(f.svg.into_iter().chain(f.png));
            }
        }
        Ok(written)
    }

    /// `sweep.csv`: `index`, every key set, then the summary fields.
    fn csv(&self) -> String {
        let keys = self.keys();
        let mut header: Vec<String> = vec!["index".into()];
        header.extend(keys.iter().cloned());
        for (name, n) in SUMMARY_COLUMNS {
            if *n == 1 {
                header.push((*name).into());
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
            for (name, n) in SUMMARY_COLUMNS {
                match (row.get(*name), *n) {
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

    /// The figure data: the grid's axes (labels of their values) and one cell per point.
    /// Keys given a single value are left out (they do not change the order of the points);
    /// `None` unless the rows are the whole grid.
    fn figure(&self) -> Option<SweepFigure> {
        if self.rows.len() != self.points {
            return None;
        }
        let axes = self
            .grid
            .as_array()?
            .iter()
            .filter(|a| a["values"].as_array().is_none_or(|v| v.len() > 1))
            .map(|a| {
                let values = a["values"].as_array()?;
                Some(SweepAxis {
                    key: a["key"].as_str()?.to_string(),
                    labels: values.iter().map(label).collect(),
                    numbers: values.iter().map(Value::as_f64).collect::<Option<Vec<_>>>(),
                })
            })
            .collect::<Option<Vec<_>>>()?;
        let cells = self
            .rows
            .iter()
            .map(|r| SweepCell {
                completed: r.get("status").and_then(Value::as_str) == Some("completed"),
                stop_reason: r
                    .get("stop_reason")
                    .and_then(Value::as_str)
                    .unwrap_or("")
                    .to_string(),
                s_min_abs: r.get("s_min_abs").and_then(Value::as_f64),
                tau_max_abs_nm: r.get("tau_max_abs_nm").and_then(Value::as_f64),
            })
            .collect();
        if axes.is_empty() {
            return None;
        }
        Some(SweepFigure {
            title: format!(
                "sweep of {}",
                axes.iter()
                    .map(|a| a.key.as_str())
                    .collect::<Vec<_>>()
                    .join(" × ")
            ),
            axes,
            cells,
        })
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

/// A value's label on a figure axis.
fn label(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        other => other.to_string(),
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

pub(crate) fn cmd_sweep(a: &SweepArgs) -> Result<std::process::ExitCode> {
    if let Some(SweepAction::Merge {
        dirs,
        out,
        no_plots,
    }) = &a.action
    {
        return merge(dirs, out, *no_plots).map(|()| std::process::ExitCode::SUCCESS);
    }
    let (mut sc, base_dir) = load_scenario(a.config.as_deref())?;
    if let Some(d) = a.null_damping {
        sc.controller.null_damping_per_s = Some(d);
    }
    sc.validate()?;
    let grid = grid_of(a, &sc)?;
    let shard: Shard = match &a.shard {
        Some(s) => s.parse().with_context(|| format!("--shard {s}"))?,
        None => Shard::ALL,
    };
    let range = grid.shard_range(shard);
    eprintln!(
        "rrr3: sweeping {} over {} point(s){} of scenario {:?}",
        grid.axes()
            .iter()
            .map(|ax| format!("{} ({})", ax.key, ax.values.len()))
            .collect::<Vec<_>>()
            .join(" × "),
        grid.len(),
        if shard == Shard::ALL {
            String::new()
        } else {
            format!(", shard {shard}: points {}..{}", range.start, range.end)
        },
        sc.name
    );
    let bar = progress_bar(range.len(), "runs");
    let failures = AtomicUsize::new(0);
    let on_done = |_: usize, s: &rrr3_sim::Summary| {
        if s.status != Outcome::Completed {
            let f = failures.fetch_add(1, Ordering::Relaxed) + 1;
            bar.set_message(format!("({f} failed)"));
        }
        bar.inc(1);
    };
    // Ctrl-C / SIGTERM: the running runs stop, no new one starts, and the rows that ended on
    // their own are written, marked `interrupted`.
    let stop = crate::common::interrupt_flag()?;
    let rows = run_grid_with_progress(
        &sc,
        &base_dir,
        &grid,
        shard,
        a.threads,
        &on_done,
        Some(&stop),
    )?;
    let interrupted = stop.load(Ordering::Relaxed);
    bar.finish_and_clear();
    let file = SweepFile {
        grid: grid_json(&grid),
        points: grid.len(),
        scenario_toml: sc.to_toml()?,
        shard: shard.to_string(),
        rows: rows
            .iter()
            .map(rrr3_sim::GridRow::to_json)
            .collect::<Result<_, _>>()?,
        interrupted,
    };
    if !a.quiet {
        print_table(&file)?;
    }
    let ok = rows
        .iter()
        .filter(|r| r.summary.status == Outcome::Completed)
        .count();
    eprintln!("rrr3: {ok} of {} runs completed", rows.len());
    if let Some(path) = &a.json {
        std::fs::write(path, serde_json::to_string_pretty(&file.to_json())? + "\n")
            .with_context(|| format!("writing {}", path.display()))?;
    }
    if let Some(dir) = &a.out {
        let written = file.write(dir, a.no_plots)?;
        eprintln!(
            "rrr3: wrote {} file(s) into {}",
            written.len(),
            dir.display()
        );
    }
    if interrupted {
        eprintln!(
            "rrr3: interrupted: {} of {} runs finished; the files hold those",
            rows.len(),
            range.len()
        );
        return Ok(crate::common::exit_interrupted());
    }
    Ok(std::process::ExitCode::SUCCESS)
}

/// `rrr3 sweep merge`: the shards' rows, checked to be one grid of one scenario, each point
/// exactly once, in grid order.
fn merge(dirs: &[PathBuf], out: &Path, no_plots: bool) -> Result<()> {
    let mut files = dirs
        .iter()
        .map(|d| SweepFile::read(d).map(|f| (d, f)))
        .collect::<Result<Vec<_>>>()?;
    let (first_dir, first) = files.remove(0);
    let mut merged = SweepFile {
        shard: "0/1".into(),
        ..first
    };
    for (dir, f) in files {
        if f.grid != merged.grid || f.points != merged.points {
            bail!(
                "merge: {} is a sweep of another grid than {}",
                dir.display(),
                first_dir.display()
            );
        }
        if f.scenario_toml != merged.scenario_toml {
            bail!(
                "merge: {} is a sweep of another scenario than {}",
                dir.display(),
                first_dir.display()
            );
        }
        merged.rows.extend(f.rows);
    }
    let index = |r: &Map<String, Value>| r.get("index").and_then(Value::as_u64);
    if let Some(r) = merged.rows.iter().find(|r| index(r).is_none()) {
        bail!("merge: a row has no index: {}", Value::Object(r.clone()));
    }
    merged.rows.sort_by_key(|r| index(r).unwrap_or(u64::MAX));
    for (i, r) in merged.rows.iter().enumerate() {
        let got = index(r).unwrap_or(u64::MAX) as usize;
        if got < i {
            bail!("merge: point {got} is in more than one shard");
        }
        if got > i {
            bail!("merge: point {i} is in none of the shards (give every shard once)");
        }
    }
    if merged.rows.len() != merged.points {
        bail!(
            "merge: points {}..{} are in none of the shards (give every shard once)",
            merged.rows.len(),
            merged.points
        );
    }
    let written = merged.write(out, no_plots)?;
    eprintln!(
        "rrr3: merged {} row(s) from {} shard(s) into {} ({} file(s))",
        merged.rows.len(),
        dirs.len(),
        out.display(),
        written.len()
    );
    Ok(())
}

/// The table on stdout: the keys set, then the outcome and the main figures of merit.
fn print_table(file: &SweepFile) -> Result<()> {
    let keys = file.keys();
    let widths: Vec<usize> = keys.iter().map(|k| k.len().max(10)).collect();
    let mut w = std::io::BufWriter::new(std::io::stdout().lock());
    for (k, wd) in keys.iter().zip(&widths) {
        write!(w, "{k:>wd$} ")?;
    }
    writeln!(
        w,
        "{:>20} {:>8} {:>10} {:>9} {:>9} {:>10} {:>10}",
        "outcome", "t_end s", "min |S|", "α min °", "α max °", "max|τ| N·m", "max|e| m"
    )?;
    let num =
        |r: &Map<String, Value>, k: &str| r.get(k).and_then(Value::as_f64).unwrap_or(f64::NAN);
    for r in &file.rows {
        for (k, wd) in keys.iter().zip(&widths) {
            write!(w, "{:>wd$} ", r.get(k).map(label).unwrap_or_default())?;
        }
        writeln!(
            w,
            "{:>20} {:>8.3} {:>10.3e} {:>9.1} {:>9.1} {:>10.3} {:>10.2e}",
            r.get("stop_reason").map(label).unwrap_or_default(),
            num(r, "t_end_s"),
            num(r, "s_min_abs"),
            num(r, "alpha_min_rad").to_degrees(),
            num(r, "alpha_max_rad").to_degrees(),
            num(r, "tau_max_abs_nm"),
            num(r, "e_max_m"),
        )?;
    }
    w.flush()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `SUMMARY_COLUMNS` (the order of `sweep.csv`) is every field of the `Summary` in the
    /// order it declares them (the order of `summary.json`), then the row's own
    /// `tau_max_abs_nm`; and a row's JSON holds exactly those keys with the listed lengths.
    #[test]
    fn summary_columns_are_the_summary_fields_in_order() {
        let mut sc = Scenario::paper();
        sc.run.duration_s = 0.002;
        let grid_row = rrr3_sim::run_grid(
            &sc,
            Path::new("."),
            &Grid::new(vec![GridAxis::floats("controller.k_nm", &[115.0])]).unwrap(),
            Shard::ALL,
            1,
        )
        .unwrap()
        .remove(0);
        // serde writes a struct's fields in declaration order: each field's position in the
        // summary's JSON text gives that order (the JSON object of a row is sorted, so it
        // cannot).
        let text = serde_json::to_string(&grid_row.summary).unwrap();
        let position = |name: &str| {
            text.find(&format!("\"{name}\":"))
                .unwrap_or_else(|| panic!("`{name}` is not a field of the summary: {text}"))
        };
        let (last, of_summary) = SUMMARY_COLUMNS.split_last().unwrap();
        assert_eq!(last.0, "tau_max_abs_nm", "the row's own column comes last");
        for pair in of_summary.windows(2) {
            assert!(
                position(pair[0].0) < position(pair[1].0),
                "`{}` is listed before `{}`, the summary declares them the other way round",
                pair[0].0,
                pair[1].0
            );
        }
        let fields = serde_json::to_value(&grid_row.summary).unwrap();
        assert_eq!(
            of_summary.len(),
            fields.as_object().unwrap().len(),
            "every field listed"
        );
        // The row: exactly the listed columns, `index` and the key set (compared as sets: the
        // order of a JSON object's keys is serde_json's, not ours).
        let row = grid_row.to_json().unwrap();
        let mut listed: Vec<&str> = SUMMARY_COLUMNS.iter().map(|(n, _)| *n).collect();
        listed.push("index");
        listed.push("controller.k_nm");
        listed.sort_unstable();
        let mut keys: Vec<&str> = row.keys().map(String::as_str).collect();
        keys.sort_unstable();
        assert_eq!(listed, keys);
        for (name, n) in SUMMARY_COLUMNS {
            let len = row[*name].as_array().map_or(1, Vec::len);
            assert_eq!(len, *n, "{name}");
        }
    }

    #[test]
    fn values_parse_as_a_file_would() {
        let v = parse_values("k", "0:1000:50").unwrap();
        assert_eq!(v.len(), 21);
        assert_eq!(v[20], toml::Value::Integer(1000));
        let v = parse_values("k", "0:0.3:0.1").unwrap();
        assert_eq!(
            v,
            [0.0, 0.1, 0.2, 0.3].map(toml::Value::Float).to_vec(),
            "decimal ranges are exact decimals"
        );
        let v = parse_values("x", "0.07,0.08,1e-3").unwrap();
        assert_eq!(v, [0.07, 0.08, 1e-3].map(toml::Value::Float).to_vec());
        let v = parse_values("m", "+++,+-+").unwrap();
        assert_eq!(v, vec![toml::Value::from("+++"), toml::Value::from("+-+")]);
        assert_eq!(parse_values("b", "true").unwrap(), vec![true.into()]);
        for bad in ["1:0:1", "0:1:0", "0:1:-1", "0:1", "a:1:1", "0:1:1:2", ""] {
            let e = parse_values("controller.k_nm", bad)
                .unwrap_err()
                .to_string();
            assert!(e.contains("controller.k_nm"), "{bad}: {e}");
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
}
