//! `rrr3 sweep`: one scenario over the cartesian product of values of any scenario keys
//! (`--set KEY=VALUES`, repeatable), on all cores, optionally one deterministic shard of it;
//! and `rrr3 sweep merge`, which joins shards back into grid order.
//!
//! The grid, its values' grammar, the shards, the runs and the files are `rrr3_sim`'s
//! (`GridAxis::parse`, `Grid`, `Shard`, `run_grid_with_progress`, `SweepFile`); this module
//! reads the arguments, draws the progress bar, prints the table and draws the figures.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use anyhow::{Context, Result, anyhow, bail};
use rrr3_plot::{Formats, SweepAxis, SweepCell, SweepFigure, write_sweep_figures};
use rrr3_sim::{
    Grid, GridAxis, GridRow, Outcome, Scenario, Shard, SweepFile, run_grid_with_progress,
};
use serde_json::{Map, Value};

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

/// A TOML value as a user writes it on the command line.
fn show(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// The grid of `--set`, each value checked alone against
/// `base` with the single-valued keys set, through the scenario parser, so that an error
/// names the key and the value.
fn grid_of(a: &SweepArgs, base: &Scenario) -> Result<Grid> {
    let mut axes = Vec::new();
    for spec in &a.set {
        let (key, values) = spec
            .split_once('=')
            .ok_or_else(|| anyhow!("--set {spec}: expected KEY=VALUES"))?;
        axes.push(GridAxis::parse(key, values).map_err(|e| anyhow!("--set: {e}"))?);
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

/// The figure data: the grid's axes (labels of their values) and one cell per point.
/// Keys given a single value are left out (they do not change the order of the points);
/// `None` unless the rows are the whole grid.
fn figure(file: &SweepFile) -> Option<SweepFigure> {
    if file.rows().len() != file.points() {
        return None;
    }
    let axes = file
        .grid()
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
    let cells = file
        .rows()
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

/// A value's label on a figure axis.
fn label(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        other => other.to_string(),
    }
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
    announce(&grid, shard, &sc);
    let (rows, interrupted) = run_with_bar(&sc, &base_dir, &grid, shard, a.threads)?;
    let file = SweepFile::new(&grid, &sc, shard, &rows, interrupted)?;
    if !a.quiet {
        print_table(&file)?;
    }
    let ok = rows
        .iter()
        .filter(|r| r.summary.status == Outcome::Completed)
        .count();
    eprintln!("rrr3: {ok} of {} runs completed", rows.len());
    if let Some(dir) = &a.out {
        let written = write_files(&file, dir, a.no_plots)?;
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

/// The line on stderr that says what is about to run.
fn announce(grid: &Grid, shard: Shard, sc: &Scenario) {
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
}

/// The shard's runs on `threads` threads under a progress bar that counts the failures, and
/// whether Ctrl-C / SIGTERM interrupted them.
fn run_with_bar(
    sc: &Scenario,
    base_dir: &Path,
    grid: &Grid,
    shard: Shard,
    threads: usize,
) -> Result<(Vec<GridRow>, bool)> {
    let bar = crate::common::progress_bar(grid.shard_range(shard).len(), "runs");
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
    let rows = run_grid_with_progress(sc, base_dir, grid, shard, threads, &on_done, Some(&stop))?;
    let interrupted = stop.load(Ordering::Relaxed);
    bar.finish_and_clear();
    Ok((rows, interrupted))
}

/// `rrr3 sweep merge`: the shards' rows, checked to be one grid of one scenario, each point
/// exactly once, in grid order (`SweepFile::merge`).
fn merge(dirs: &[PathBuf], out: &Path, no_plots: bool) -> Result<()> {
    let files = dirs
        .iter()
        .map(|d| SweepFile::read(d).map(|f| (d.display().to_string(), f)))
        .collect::<Result<Vec<_>, _>>()?;
    let merged = SweepFile::merge(files)?;
    let written = write_files(&merged, out, no_plots)?;
    eprintln!(
        "rrr3: merged {} row(s) from {} shard(s) into {} ({} file(s))",
        merged.rows().len(),
        dirs.len(),
        out.display(),
        written.len()
    );
    Ok(())
}

/// `sweep.json`, `sweep.csv` and (unless `no_plots`) the figures, into `dir`.
fn write_files(file: &SweepFile, dir: &Path, no_plots: bool) -> Result<Vec<PathBuf>> {
    let mut written = file.write(dir)?;
    if !no_plots && let Some(fig) = figure(file) {
        for f in write_sweep_figures(dir, &fig, Formats::BOTH)? {
            written.extend(f.svg.into_iter().chain(f.png));
        }
    }
    Ok(written)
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
    for r in file.rows() {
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
