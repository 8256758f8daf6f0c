//! `rrr3 corridor`: does an orientation profile exist that takes the path through, and with
//! what margin?

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use rrr3_analysis::corridor::Corridor;
use rrr3_analysis::path_map_degrees;
use rrr3_geometry::WorkingMode;
use rrr3_plot::{Formats, PathTrace, RunData, corridor_map_spec, write_corridor_figure};
use rrr3_sim::{corridor_json, write_corridor_csv};

use crate::common::{ScenarioParts, load_scenario, run_distances};

#[derive(clap::Args)]
pub(crate) struct CorridorArgs {
    /// Scenario file (TOML) for the manipulator, working mode, path and start α; default:
    /// the paper's.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Largest platform turn per metre of path, rad/m (overrides
    /// `corridor.max_turn_rad_per_m`; default 30; the paper's circle: 2/R = 28.6).
    #[arg(long, allow_hyphen_values = true)]
    max_turn_rad_per_m: Option<f64>,
    /// Working mode, e.g. `+-+`; default: the scenario's.
    #[arg(long, allow_hyphen_values = true)]
    mode: Option<String>,
    /// Path samples of the grid (overrides `corridor.path_samples`).
    #[arg(long)]
    path_samples: Option<usize>,
    /// The coarsest orientation cell, as cells per turn (overrides `corridor.alpha_samples`;
    /// the cell is sized from the turn bound, at most 2π/N).
    #[arg(long)]
    alpha_samples: Option<usize>,
    /// Print the result as JSON.
    #[arg(long)]
    json: bool,
    /// Write `corridor.csv` and the figure (`corridor.svg`, `corridor.png`) here.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Draw the α a run took (a directory written by `rrr3 run`) on the figure.
    #[arg(long)]
    run: Option<PathBuf>,
    /// PNG only (no SVG).
    #[arg(long)]
    png_only: bool,
}

fn print_summary(c: &Corridor, name: &str, mode: WorkingMode) {
    let g = &c.coarse;
    let b = g.bottleneck;
    println!("scenario          {name} (working mode {mode})");
    if g.feasible {
        println!(
            "corridor          exists: m* = {:.4} on {} × {}; {:.4} on {} × {} ({})",
            g.margin,
            g.grid[0],
            g.grid[1],
            c.margin_fine,
            c.fine.path_samples,
            c.fine.alpha_columns,
            if c.converged {
                "converged"
            } else {
                "NOT converged: refine the grid"
            }
        );
        println!(
            "bottleneck        s = {:.4} m (t = {:.4} s) at ({:.4}, {:.4}) m, α = {:.4} rad ({:.2}°), |S| = {:.4}",
            b.s_m,
            b.t_s,
            b.x_m,
            b.y_m,
            b.alpha_rad,
            b.alpha_rad.to_degrees(),
            b.abs_s
        );
    } else {
        println!(
            "corridor          NONE: no orientation profile passes (checked on {} × {}; {} on the {} × {} check)",
            g.grid[0],
            g.grid[1],
            if c.converged { "none" } else { "differs" },
            c.fine.path_samples,
            c.fine.alpha_columns,
        );
        println!(
            "blocked at        s = {:.4} m (t = {:.4} s) at ({:.4}, {:.4}) m; the best profile had α = {:.4} rad ({:.2}°) just before",
            b.s_m,
            b.t_s,
            b.x_m,
            b.y_m,
            b.alpha_rad,
            b.alpha_rad.to_degrees()
        );
    }
    println!(
        "fixed α           min |S| = {:.4} with α held at the start{}",
        g.fixed_orientation_min_abs_s,
        if g.fixed_orientation_min_abs_s == 0.0 {
            " (it leaves the reachable region or changes the sign of S)"
        } else {
            ""
        }
    );
    let sp = &g.spec;
    println!(
        "max turn          {} rad/m asked, {:.4} rad/m applied ({} cells of {:.3}° per path step of {:.2} mm; {})",
        c.max_turn_rad_per_m,
        sp.effective_max_turn_rad_per_m,
        sp.window_cells,
        sp.alpha_step_rad.to_degrees(),
        sp.path_step_m * 1e3,
        if sp.periodic {
            "α periodic"
        } else {
            "the orientations a profile can reach"
        }
    );
}

pub(crate) fn cmd_corridor(a: &CorridorArgs) -> Result<ExitCode> {
    let (mut sc, base) = load_scenario(a.config.as_deref())?;
    if let Some(m) = &a.mode {
        let mode: WorkingMode = m.parse()?;
        sc.manipulator.working_mode = mode;
    }
    if let Some(r) = a.max_turn_rad_per_m {
        sc.corridor.max_turn_rad_per_m = r;
    }
    if let Some(n) = a.path_samples {
        sc.corridor.path_samples = n;
    }
    if let Some(n) = a.alpha_samples {
        sc.corridor.alpha_samples = n;
    }
    sc.validate()?;
    if a.run.is_some() && a.out.is_none() {
        bail!("--run: only used with --out (it is drawn on the figure)");
    }
    let c = sc.corridor(&base)?;
    let mode = sc.manipulator.working_mode;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&corridor_json(&c))?);
    } else {
        print_summary(&c, &sc.name, mode);
    }
    if let Some(dir) = &a.out {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("creating output directory {}", dir.display()))?;
        write_corridor_csv(&dir.join("corridor.csv"), &c.coarse)?;
        let run = match &a.run {
            Some(d) => Some(RunData::read_dir(d)?),
            None => None,
        };
        let formats = if a.png_only {
            Formats::PNG
        } else {
            Formats::BOTH
        };
        let parts = ScenarioParts::of(&sc, &base)?;
        let spec = corridor_map_spec(&c.coarse, run.as_ref());
        let map = path_map_degrees(&parts.manipulator, parts.mode, &parts.reference, &spec)?;
        let distances = run_distances(&parts.reference, run.as_ref());
        let trace = run
            .as_ref()
            .zip(distances.as_deref())
            .map(|(run, distance_m)| PathTrace { run, distance_m });
        let f = write_corridor_figure(
            dir,
            "corridor",
            &parts.context(&sc),
            &c.coarse,
            &map,
            trace,
            formats,
        )?;
        eprintln!(
            "rrr3: wrote {} and {}",
            dir.join("corridor.csv").display(),
            f.png
                .as_ref()
                .or(f.svg.as_ref())
                .map_or(String::new(), |p| p.display().to_string())
        );
    }
    Ok(if c.feasible() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
