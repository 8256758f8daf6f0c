//! The run figures: the paper's figures 2 and 4–10 from a run (and its no-avoidance
//! baseline, if given).
//!
//! Files: `chart.rs` (what the figures share), `path.rs` (fig. 4), `time_series.rs` (figs. 2,
//! 5–8), `contour.rs` (figs. 9–10), `path_map.rs` (|S| over (path, α)); this file the
//! options and `write_run_figures`.

mod chart;
mod contour;
mod path;
mod path_map;
mod time_series;

pub(crate) use chart::*;
pub(crate) use contour::*;
use path::*;
pub(crate) use path_map::*;
use time_series::*;

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use rrr3_geometry::{Manipulator, Pose, WorkingMode, platform_vertices};
use rrr3_sim::Record;

use crate::PlotError;
use crate::colour::{self, AbsBands, SBands};
use crate::data::{RunData, decimate};
use crate::render::{
    Chart2, DrawResult, FigureFile, Formats, Key, Painter, colour_bar_abs, colour_bar_s,
    draw_field, draw_polylines, font, legend_line, legend_strip, line, note, padded_range, render,
    title_block,
};
use rrr3_analysis::{
    CorridorGrid, Grid, PathMapDegrees, PathMapSpec, Polyline, Region, RunMapSpec, RunMaps,
    SnapshotMap,
};

/// The paper's snapshot poses of figs. 9 and 10 (as printed; `docs/reproduction.md` compares them), `(x, y, α)` in m, m, rad.
pub const PAPER_SNAPSHOTS: [Pose; 5] = [
    Pose {
        x_m: 0.2325,
        y_m: 0.2300,
        alpha_rad: -0.0033,
    },
    Pose {
        x_m: 0.2611,
        y_m: 0.2560,
        alpha_rad: 0.3196,
    },
    Pose {
        x_m: 0.2992,
        y_m: 0.2670,
        alpha_rad: 0.7244,
    },
    Pose {
        x_m: 0.3700,
        y_m: 0.2420,
        alpha_rad: 0.7050,
    },
    Pose {
        x_m: 0.2852,
        y_m: 0.1350,
        alpha_rad: -1.0207,
    },
];

const PAPER_SNAPSHOT_NAMES: [&str; 5] = ["fig09a", "fig09b", "fig09c", "fig10a", "fig10b"];

/// What a run's figures need besides the records: the scenario it came from.
#[derive(Debug, Clone, Copy)]
pub struct RunContext<'a> {
    /// Scenario name (in every title).
    pub scenario_name: &'a str,
    /// The control law, e.g. `paper, k = 115 N·m` (in subtitles).
    pub controller: &'a str,
    /// How legends name this run's curves, e.g. `with avoidance` (`α with avoidance`).
    pub run_label: &'a str,
    /// The manipulator.
    pub manipulator: &'a Manipulator,
    /// Its working mode.
    pub mode: WorkingMode,
    /// The start orientation α0, radians (fig. 7's fixed-orientation comparison).
    pub alpha0_rad: f64,
    /// The run's planned duration, seconds (the time axes).
    pub duration_s: f64,
    /// Whether the run is of the paper's own task (its manipulator, path and start): only
    /// then do the snapshots of figs. 9–10 print the paper's snapshot pose beside the run's.
    pub compare_with_paper: bool,
}

impl RunContext<'_> {
    fn subtitle(&self, extra: &str) -> String {
        let mut s = format!("{} · mode {}", self.controller, self.mode);
        if !extra.is_empty() {
            s.push_str(" · ");
            s.push_str(extra);
        }
        s
    }
    fn subtitle_short(&self, extra: &str) -> String {
        if extra.is_empty() {
            format!("mode {}", self.mode)
        } else {
            format!("mode {} · {extra}", self.mode)
        }
    }
    fn title(&self, what: &str, run: &RunData) -> String {
        format!(
            "{what} — {}{}",
            self.scenario_name,
            run.status.title_suffix()
        )
    }
}

/// Where the contour snapshots are taken.
#[derive(Debug, Clone, PartialEq)]
pub enum Snapshots {
    /// t = 0 (fig. 2) and the run instants nearest the paper's five snapshot points.
    Paper,
    /// The run instants nearest these times, seconds.
    Times(Vec<f64>),
    /// No snapshots.
    None,
}

/// Options of [`write_run_figures`].
#[derive(Debug, Clone, PartialEq)]
pub struct RunFigureOptions {
    /// File formats.
    pub formats: Formats,
    /// Contour snapshots.
    pub snapshots: Snapshots,
    /// Grid nodes per side of the contour snapshots.
    pub contour_resolution: usize,
    /// Most points drawn per line series (the records are strided down to it).
    pub max_line_points: usize,
    /// Also draw the |S|(path position, α) map with the run's α on top.
    pub path_map: bool,
}

impl RunFigureOptions {
    /// SVG and PNG, the paper's snapshots, 200-node grids, 2000 points per line, the path map.
    pub fn paper() -> Self {
        Self {
            formats: Formats::BOTH,
            snapshots: Snapshots::Paper,
            contour_resolution: 200,
            max_line_points: 2000,
            path_map: true,
        }
    }
}

/// Width/height of the map of a contour snapshot (figs. 2, 9, 10): the 800 × 650 figure less
/// its 54 px title and 95 px colour bar. [`RunFigureOptions::map_spec`] asks for snapshots of
/// this shape, so that the grid fills the plotting area.
pub const SNAPSHOT_ASPECT: f64 = xy_plot_aspect((800 - 95, 650 - 54), 60);

/// Nodes of the run figures' path map along the path and along α.
const RUN_PATH_MAP_NODES: usize = 360;

/// Points of the path drawn in the run and atlas figures (`rrr3_analysis::path_polyline`).
pub const PATH_SAMPLES: usize = 720;

impl RunFigureOptions {
    /// What [`write_run_figures`] draws that a run's records do not hold, for
    /// `rrr3_analysis::run_maps` to compute: the orientation of each contour snapshot (which
    /// records the snapshots show is chosen here, from [`Self::snapshots`]), their shape
    /// ([`SNAPSHOT_ASPECT`]) and resolution, the path map's orientations (the run's and the
    /// baseline's α, within at least ±180°), S at the start orientation along the path, and
    /// the instants of the records (their distance along the path).
    ///
    /// # Errors
    /// [`PlotError::OutOfRange`] for a bad snapshot time.
    pub fn map_spec(
        &self,
        ctx: &RunContext<'_>,
        run: &RunData,
        baseline: Option<&RunData>,
    ) -> Result<RunMapSpec, PlotError> {
        check_snapshot_times(&self.snapshots)?;
        let picks = snapshot_picks(ctx, run, &self.snapshots);
        let times = |r: &RunData| r.records.iter().map(|x| x.t_s).collect::<Vec<f64>>();
        Ok(RunMapSpec {
            snapshot_alphas_rad: picks.iter().map(|p| p.alpha).collect(),
            snapshot_aspect: SNAPSHOT_ASPECT,
            snapshot_resolution: self.contour_resolution,
            path_samples: PATH_SAMPLES,
            fixed_alpha_rad: ctx.alpha0_rad,
            duration_s: ctx.duration_s,
            fixed_samples: self.max_line_points,
            path_map: self.path_map.then(|| PathMapSpec {
                n_path: RUN_PATH_MAP_NODES,
                n_alpha: RUN_PATH_MAP_NODES,
                alpha_range_rad: alpha_range_of(std::iter::once(run).chain(baseline)),
            }),
            run_times_s: times(run),
            baseline_times_s: baseline.map(times).unwrap_or_default(),
        })
    }
}

fn check_snapshot_times(snaps: &Snapshots) -> Result<(), PlotError> {
    if let Snapshots::Times(ts) = snaps {
        for &t in ts {
            if !(t.is_finite() && t >= 0.0) {
                return Err(PlotError::OutOfRange {
                    what: "snapshot time",
                    value: t,
                    allowed: "a finite time >= 0 s",
                });
            }
        }
    }
    Ok(())
}

/// The orientations of a path map that shows every α of `runs`: at least [−180°, 180°].
pub(crate) fn alpha_range_of<'r>(runs: impl Iterator<Item = &'r RunData>) -> (f64, f64) {
    let mut lo = -180f64;
    let mut hi = 180f64;
    for r in runs.flat_map(|r| r.records.iter()) {
        lo = lo.min(r.config.alpha.to_degrees());
        hi = hi.max(r.config.alpha.to_degrees());
    }
    (lo.to_radians(), hi.to_radians())
}

/// Errors unless `got == expected`.
pub(crate) fn check_count(
    what: &'static str,
    expected: usize,
    got: usize,
) -> Result<(), PlotError> {
    if expected == got {
        Ok(())
    } else {
        Err(PlotError::MapsDoNotMatch {
            what,
            expected: expected as f64,
            got: got as f64,
        })
    }
}

/// Writes every run figure into `dir` and returns what was written: the records drawn over
/// `maps`, which `rrr3_analysis::run_maps` computed from [`RunFigureOptions::map_spec`] of
/// the same context, run, baseline and options.
///
/// A failed run is drawn up to its last record, with `FAILED: <reason>` in every title; a
/// run with no records still gets its axes and a note.
///
/// # Errors
/// [`PlotError::OutOfRange`] for a bad snapshot time; [`PlotError::MapsDoNotMatch`] for maps
/// of another spec (another number of snapshots or orientation, records or path map);
/// [`PlotError::Io`] and drawing or encoding errors.
pub fn write_run_figures(
    dir: &Path,
    ctx: &RunContext<'_>,
    run: &RunData,
    baseline: Option<&RunData>,
    maps: &RunMaps,
    opts: &RunFigureOptions,
) -> Result<Vec<FigureFile>, PlotError> {
    check_snapshot_times(&opts.snapshots)?;
    let picks = snapshot_picks(ctx, run, &opts.snapshots);
    check_count("contour snapshots", picks.len(), maps.snapshots.len())?;
    for (p, m) in picks.iter().zip(&maps.snapshots) {
        if p.alpha.to_bits() != m.alpha_rad.to_bits() || m.mode != ctx.mode {
            return Err(PlotError::MapsDoNotMatch {
                what: "contour snapshot orientation (rad)",
                expected: p.alpha,
                got: m.alpha_rad,
            });
        }
    }
    check_count(
        "path map",
        opts.path_map as usize,
        maps.path_map.is_some() as usize,
    )?;
    check_count(
        "run distances along the path",
        run.records.len(),
        maps.run_distance_m.len(),
    )?;
    check_count(
        "baseline distances along the path",
        baseline.map_or(0, |b| b.records.len()),
        maps.baseline_distance_m.len(),
    )?;
    let idx = run.decimated(opts.max_line_points);
    let base_idx = baseline.map(|b| b.decimated(opts.max_line_points));
    let base = baseline.zip(base_idx.as_deref());
    let mut out = Vec::new();
    let f = Formats { ..opts.formats };
    let desired = maps.path.as_slice();
    out.push(render(&PathFigure::new(ctx, run, &idx, desired), dir, f)?);
    out.push(render(&ErrorFigure::new(ctx, run, &idx), dir, f)?);
    out.push(render(&AlphaFigure::new(ctx, run, &idx, base), dir, f)?);
    out.push(render(
        &SFigure::new(ctx, run, &idx, base, &maps.fixed_s),
        dir,
        f,
    )?);
    out.push(render(&TorqueFigure::new(ctx, run, &idx), dir, f)?);
    for c in contour_figures(ctx, run, picks, &maps.snapshots, desired) {
        out.push(render(&c, dir, f)?);
    }
    if let Some(map) = &maps.path_map {
        let fig = PathMapFigure {
            ctx: *ctx,
            map,
            bands: AbsBands::for_max(map.grid_deg.max_abs()),
            name: "fig_path_alpha_map".into(),
            run: Some(Trace {
                run,
                idx: &idx,
                distance_m: &maps.run_distance_m,
            }),
            base: base.map(|(b, bi)| Trace {
                run: b,
                idx: bi,
                distance_m: &maps.baseline_distance_m,
            }),
            corridor: None,
        };
        out.push(render(&fig, dir, f)?);
    }
    Ok(out)
}

fn xy(r: &Record) -> (f64, f64) {
    (r.position_m[0], r.position_m[1])
}

/// Index of the record nearest `(x, y)` in position.
fn nearest_in_space(records: &[Record], x: f64, y: f64) -> Option<usize> {
    (0..records.len()).min_by(|&a, &b| {
        let d = |k: usize| (records[k].position_m[0] - x).hypot(records[k].position_m[1] - y);
        d(a).total_cmp(&d(b))
    })
}

/// Index of the record nearest time `t`.
fn nearest_in_time(records: &[Record], t: f64) -> Option<usize> {
    (0..records.len()).min_by(|&a, &b| {
        (records[a].t_s - t)
            .abs()
            .total_cmp(&(records[b].t_s - t).abs())
    })
}
