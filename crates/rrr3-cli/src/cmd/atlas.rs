//! `rrr3 atlas`: the singularity maps.

use std::path::{Path, PathBuf};

use crate::cmd::run::*;
use anyhow::{Context, Result, bail};
use clap::ValueEnum;
use rrr3_analysis::{
    MAX_RESOLUTION, Region, mode_maps, path_map_degrees, path_polyline, snapshot_map,
};
use rrr3_geometry::WorkingMode;
use rrr3_plot::{
    ATLAS_MODES_ASPECT, ATLAS_XY_ASPECT, FigureFile, Formats, PATH_SAMPLES, PathTrace, RunData,
    atlas_path_map_spec, write_atlas_modes, write_atlas_path, write_atlas_xy,
};
use rrr3_sim::Scenario;

use crate::common::*;

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum AtlasWhat {
    /// S(x, y) at one α in the scenario's (or --mode) working mode.
    Xy,
    /// S(x, y) at one α in all eight working modes.
    Modes,
    /// |S| over (distance along the path, α) with the controller's α on top.
    Path,
}

#[derive(clap::Args)]
pub(crate) struct AtlasArgs {
    /// Scenario file (TOML) for the manipulator, working mode and path; default: the paper's.
    #[arg(long)]
    pub(crate) config: Option<PathBuf>,
    /// Output directory.
    #[arg(long, default_value = "rrr3-atlas")]
    pub(crate) out: PathBuf,
    /// Orientation α of the S(x, y) maps, radians (degrees with --deg); default: the
    /// scenario's start α.
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) alpha: Option<f64>,
    /// --alpha is in degrees.
    #[arg(long)]
    pub(crate) deg: bool,
    /// Working mode, e.g. `+-+`; default: the scenario's.
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) mode: Option<String>,
    /// Grid nodes per side (the eight-mode figure uses at most 200, the path map at most 360).
    #[arg(long, default_value_t = 400)]
    pub(crate) resolution: usize,
    /// Region of the S(x, y) maps `X0,X1,Y0,Y1` in metres; default: the workspace.
    #[arg(long, allow_hyphen_values = true, value_name = "X0,X1,Y0,Y1")]
    pub(crate) region: Option<String>,
    /// Which figures (comma-separated); default: all three.
    #[arg(long, value_enum, value_delimiter = ',')]
    pub(crate) what: Vec<AtlasWhat>,
    /// Take the α the controller took from this run directory (written by `rrr3 run`)
    /// instead of running the scenario.
    #[arg(long)]
    pub(crate) run: Option<PathBuf>,
    /// Draw the path map without any run's α.
    #[arg(long)]
    pub(crate) no_run: bool,
    /// PNG only (no SVG).
    #[arg(long)]
    pub(crate) png_only: bool,
}

/// What `rrr3 atlas` draws, resolved from its arguments and the scenario.
struct Settings {
    /// The orientation of the S(x, y) maps, radians.
    alpha_rad: f64,
    /// `--region`, if given (else the workspace).
    region: Option<Region>,
    formats: Formats,
    what: Vec<AtlasWhat>,
}

impl Settings {
    fn of(a: &AtlasArgs, sc: &Scenario) -> Result<Self> {
        let alpha_rad = match a.alpha {
            Some(v) if a.deg => v.to_radians(),
            Some(v) => v,
            None => sc.start.alpha_rad,
        };
        if !alpha_rad.is_finite() {
            bail!("--alpha: {alpha_rad} is not finite");
        }
        let region = match &a.region {
            Some(text) => Some(region_arg(text)?),
            None => None,
        };
        if !(2..=MAX_RESOLUTION).contains(&a.resolution) {
            bail!(
                "--resolution: {} is out of range 2 ..= {}",
                a.resolution,
                MAX_RESOLUTION
            );
        }
        let formats = if a.png_only {
            Formats::PNG
        } else {
            Formats::BOTH
        };
        let what = if a.what.is_empty() {
            vec![AtlasWhat::Xy, AtlasWhat::Modes, AtlasWhat::Path]
        } else {
            a.what.clone()
        };
        Ok(Self {
            alpha_rad,
            region,
            formats,
            what,
        })
    }
}

/// `--region X0,X1,Y0,Y1`.
fn region_arg(text: &str) -> Result<Region> {
    let v = parse_list(text, "--region")?;
    if v.len() != 4 {
        bail!("--region: expected four numbers X0,X1,Y0,Y1, got {text:?}");
    }
    let r = Region {
        x_min: v[0],
        x_max: v[1],
        y_min: v[2],
        y_max: v[3],
    };
    r.validate()?;
    Ok(r)
}

pub(crate) fn cmd_atlas(a: &AtlasArgs) -> Result<()> {
    let (mut sc, base) = load_scenario(a.config.as_deref())?;
    if let Some(m) = &a.mode {
        let mode: WorkingMode = m.parse()?;
        sc.manipulator.working_mode = mode;
    }
    let parts = ScenarioParts::of(&sc, &base)?;
    let ctx = parts.context(&sc);
    let set = Settings::of(a, &sc)?;
    let (alpha, formats) = (set.alpha_rad, set.formats);
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("creating output directory {}", a.out.display()))?;
    // The analysis layer computes each map over the shape of its figure's plotting area;
    // the figures draw them.
    let (m, mode) = (&parts.manipulator, parts.mode);
    let region = set.region.unwrap_or_else(|| Region::workspace(m));
    let path = path_polyline(&parts.reference, PATH_SAMPLES);
    let mut written = Vec::new();
    if set.what.contains(&AtlasWhat::Xy) {
        let r = region.with_aspect(ATLAS_XY_ASPECT);
        let map = snapshot_map(m, mode, alpha, r, a.resolution)?;
        written.push(write_atlas_xy(&a.out, &ctx, &map, &path, formats)?);
    }
    if set.what.contains(&AtlasWhat::Modes) {
        let r = region.with_aspect(ATLAS_MODES_ASPECT);
        let maps = mode_maps(m, alpha, r, a.resolution.min(200))?;
        written.push(write_atlas_modes(&a.out, &ctx, &maps, &path, formats)?);
    }
    if set.what.contains(&AtlasWhat::Path) {
        written.push(write_path(a, &sc, &base, &parts, formats)?);
    }
    for f in &written {
        for p in f.svg.iter().chain(f.png.iter()) {
            println!("{}", p.display());
        }
    }
    eprintln!(
        "rrr3: wrote {} atlas figure(s) into {}",
        written.len(),
        a.out.display()
    );
    Ok(())
}

/// The path map, with the α of `--run`'s directory, of a run of the scenario, or of none
/// (`--no-run`).
fn write_path(
    a: &AtlasArgs,
    sc: &Scenario,
    base: &Path,
    parts: &ScenarioParts,
    formats: Formats,
) -> Result<FigureFile> {
    let run = if a.no_run {
        None
    } else if let Some(dir) = &a.run {
        Some(RunData::read_dir(dir)?)
    } else {
        let sim = sc.build(base)?;
        Some(run_for_figure(&sim))
    };
    let spec = atlas_path_map_spec(run.as_ref(), None, a.resolution.min(360));
    let map = path_map_degrees(&parts.manipulator, parts.mode, &parts.reference, &spec)?;
    let distances = run_distances(&parts.reference, run.as_ref());
    let trace = run
        .as_ref()
        .zip(distances.as_deref())
        .map(|(run, distance_m)| PathTrace { run, distance_m });
    let ctx = parts.context(sc);
    Ok(write_atlas_path(&a.out, &ctx, &map, trace, None, formats)?)
}
