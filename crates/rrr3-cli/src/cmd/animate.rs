//! `rrr3 animate`: a run as a GIF.

use std::path::PathBuf;

use crate::cmd::run::*;
use anyhow::Result;
use rrr3_analysis::{path_polyline, snapshot_map};
use rrr3_plot::{ANIMATION_PATH_SAMPLES, AnimationOptions, RunData, write_animation};
use rrr3_sim::Scenario;

use crate::common::*;

#[derive(clap::Args)]
pub(crate) struct AnimateArgs {
    /// A run directory written by `rrr3 run` (timeseries.csv, scenario.toml); without it the
    /// scenario (--config, default: the paper's) is run first.
    #[arg(long, conflicts_with = "config")]
    pub(crate) run: Option<PathBuf>,
    /// Scenario file (TOML) to run and animate.
    #[arg(long)]
    pub(crate) config: Option<PathBuf>,
    /// The GIF to write; default: RUN/animation.gif, or rrr3-animation.gif.
    #[arg(long)]
    pub(crate) out: Option<PathBuf>,
    /// Number of frames.
    #[arg(long, default_value_t = 80)]
    pub(crate) frames: usize,
    /// Frame width and height, pixels.
    #[arg(long, default_value_t = 400)]
    pub(crate) size: u32,
    /// Delay between frames, hundredths of a second.
    #[arg(long, default_value_t = 4)]
    pub(crate) delay_cs: u16,
    /// Grid nodes per side for the S = 0 curve.
    #[arg(long, default_value_t = 150)]
    pub(crate) resolution: usize,
}

pub(crate) fn cmd_animate(a: &AnimateArgs) -> Result<()> {
    let opts = AnimationOptions {
        size_px: a.size,
        frames: a.frames,
        frame_delay_cs: a.delay_cs,
        contour_resolution: a.resolution,
    };
    opts.validate()?;
    let (sc, base, run) = match &a.run {
        Some(dir) => {
            let file = dir.join("scenario.toml");
            let sc = Scenario::from_file(&file)?;
            // A relative CSV path in the scenario is resolved from the run directory.
            (sc, dir.clone(), RunData::read_dir(dir)?)
        }
        None => {
            let (sc, base) = load_scenario(a.config.as_deref())?;
            let sim = sc.build(&base)?;
            let run = run_for_figure(&sim);
            (sc, base, run)
        }
    };
    let parts = ScenarioParts::of(&sc, &base)?;
    let ctx = parts.context(&sc);
    let out = match (&a.out, &a.run) {
        (Some(o), _) => o.clone(),
        (None, Some(dir)) => dir.join("animation.gif"),
        (None, None) => PathBuf::from("rrr3-animation.gif"),
    };
    // The analysis layer computes each frame's background as the frame is drawn.
    let path = path_polyline(&parts.reference, ANIMATION_PATH_SAMPLES);
    let (m, mode) = (&parts.manipulator, parts.mode);
    let mut background = |alpha, view, n| snapshot_map(m, mode, alpha, view, n);
    let info = write_animation(&out, &ctx, &run, &path, &opts, &mut background)?;
    eprintln!(
        "rrr3: wrote {} ({} frames of {}x{} px, {:.2} MB){}",
        out.display(),
        info.frames,
        info.size_px.0,
        info.size_px.1,
        info.bytes as f64 / 1e6,
        if run.status.failed() {
            format!(
                "; the run failed: {}",
                match &run.status {
                    rrr3_plot::RunStatus::Failed { detail, .. } => detail.as_str(),
                    rrr3_plot::RunStatus::Completed => "",
                }
            )
        } else {
            String::new()
        }
    );
    Ok(())
}
