//! The run figures: the paper's figures 2 and 4–10 from a run (and its no-avoidance
//! baseline, if given).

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

const MESH_LIGHT: RGBColor = RGBColor(238, 238, 238);
const MESH_BOLD: RGBColor = RGBColor(215, 215, 215);

fn legend<'c, DB: DrawingBackend + 'c>(
    chart: &mut Chart2<'c, DB>,
    pos: SeriesLabelPosition,
) -> DrawResult<(), DB> {
    chart
        .configure_series_labels()
        .position(pos)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(150, 150, 150))
        .label_font(font(13))
        .draw()
}

/// The chart corner whose box (`w_frac × h_frac` of the ranges) holds the fewest points.
fn emptiest_corner(
    pts: impl Iterator<Item = (f64, f64)>,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
    (w_frac, h_frac): (f64, f64),
) -> SeriesLabelPosition {
    let (wx, hy) = (w_frac * (x1 - x0), h_frac * (y1 - y0));
    let mut n = [0usize; 4]; // UL, UR, LL, LR
    for (x, y) in pts {
        let (left, right) = (x <= x0 + wx, x >= x1 - wx);
        let (low, high) = (y <= y0 + hy, y >= y1 - hy);
        n[0] += (left && high) as usize;
        n[1] += (right && high) as usize;
        n[2] += (left && low) as usize;
        n[3] += (right && low) as usize;
    }
    let order = [
        SeriesLabelPosition::UpperRight,
        SeriesLabelPosition::UpperLeft,
        SeriesLabelPosition::LowerRight,
        SeriesLabelPosition::LowerLeft,
    ];
    let count = |p: &SeriesLabelPosition| match p {
        SeriesLabelPosition::UpperLeft => n[0],
        SeriesLabelPosition::UpperRight => n[1],
        SeriesLabelPosition::LowerLeft => n[2],
        _ => n[3],
    };
    order
        .into_iter()
        .min_by_key(count)
        .unwrap_or(SeriesLabelPosition::UpperRight)
}

// ---------------------------------------------------------------- fig. 4: the path

struct PathFigure<'a> {
    ctx: RunContext<'a>,
    run: &'a RunData,
    idx: &'a [usize],
    desired: &'a [(f64, f64)],
}

impl<'a> PathFigure<'a> {
    fn new(
        ctx: &RunContext<'a>,
        run: &'a RunData,
        idx: &'a [usize],
        desired: &'a [(f64, f64)],
    ) -> Self {
        Self {
            ctx: *ctx,
            run,
            idx,
            desired,
        }
    }
}

impl PathFigure<'_> {
    /// The subtitle's extra text: the largest tracking error.
    fn error_note(&self) -> String {
        let recs = &self.run.records;
        let e_max_mm = recs
            .iter()
            .map(|r| r.error_m[0].hypot(r.error_m[1]))
            .fold(0.0, f64::max)
            * 1e3;
        if recs.is_empty() {
            "no records".to_string()
        } else {
            format!("max |e| = {e_max_mm:.2e} mm: the two curves coincide at this scale")
        }
    }

    /// The chart with equal axes over the desired path and the drawn records.
    fn chart<'c, DB: DrawingBackend + 'c>(
        &self,
        area: &'c DrawingArea<DB, Shift>,
    ) -> DrawResult<Chart2<'c, DB>, DB> {
        let recs = &self.run.records;
        let xs = self
            .desired
            .iter()
            .map(|p| p.0)
            .chain(self.idx.iter().map(|&k| recs[k].position_m[0]));
        let ys = self
            .desired
            .iter()
            .map(|p| p.1)
            .chain(self.idx.iter().map(|&k| recs[k].position_m[1]));
        let (x0, x1) = padded_range(xs);
        let (y0, y1) = padded_range(ys);
        let (w, h) = area.dim_in_pixel();
        let region = Region {
            x_min: x0,
            x_max: x1,
            y_min: y0,
            y_max: y1,
        }
        .with_aspect((w as f64 - 95.0) / (h as f64 - 75.0));
        let mut chart = ChartBuilder::on(area)
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(65)
            .build_cartesian_2d(region.x_min..region.x_max, region.y_min..region.y_max)?;
        chart
            .configure_mesh()
            .max_light_lines(1)
            .max_light_lines(1)
            .light_line_style(MESH_LIGHT)
            .bold_line_style(MESH_BOLD)
            .x_desc("x (m)")
            .y_desc("y (m)")
            .label_style(font(14))
            .axis_desc_style(font(16))
            .draw()?;
        Ok(chart)
    }
}

impl Painter for PathFigure<'_> {
    fn name(&self) -> String {
        "fig04_path".into()
    }
    fn size(&self) -> (u32, u32) {
        (800, 700)
    }
    fn series(&self) -> Vec<String> {
        vec![
            "desired path".into(),
            "generated path".into(),
            "start".into(),
        ]
    }
    fn paint<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<(), DB> {
        root.fill(&WHITE)?;
        let recs = &self.run.records;
        let area = title_block(
            root,
            &self
                .ctx
                .title("Path tracked vs desired path (paper fig. 4)", self.run),
            &self.ctx.subtitle(&self.error_note()),
        )?;
        let mut chart = self.chart(&area)?;
        let s = self.series();
        let desired = ShapeStyle {
            color: RGBColor(120, 180, 240).to_rgba(),
            filled: false,
            stroke_width: 6,
        };
        chart
            .draw_series(LineSeries::new(self.desired.iter().copied(), desired))?
            .label(&s[0])
            .legend(legend_line(desired));
        let traced = line(colour::RUN, 2);
        chart
            .draw_series(LineSeries::new(
                self.idx.iter().map(|&k| xy(&recs[k])),
                traced,
            ))?
            .label(&s[1])
            .legend(legend_line(traced));
        let start = self.desired.first().copied().unwrap_or((0.0, 0.0));
        let cross = ShapeStyle {
            color: BLACK.to_rgba(),
            filled: false,
            stroke_width: 2,
        };
        chart
            .draw_series(std::iter::once(Cross::new(start, 8, cross)))?
            .label(&s[2])
            .legend(move |(x, y)| Cross::new((x + 10, y), 6, cross));
        if recs.is_empty() {
            note(&area, "no records")?;
        }
        legend(&mut chart, SeriesLabelPosition::UpperRight)
    }
}

// ---------------------------------------------------------------- fig. 5: errors

struct ErrorFigure<'a> {
    ctx: RunContext<'a>,
    run: &'a RunData,
    idx: &'a [usize],
}

impl<'a> ErrorFigure<'a> {
    fn new(ctx: &RunContext<'a>, run: &'a RunData, idx: &'a [usize]) -> Self {
        Self {
            ctx: *ctx,
            run,
            idx,
        }
    }
}

/// Tick labels with enough digits for an axis spanning `span`.
pub(crate) fn tick_format(span: f64) -> impl Fn(&f64) -> String {
    move |v: &f64| {
        let v = if v.abs() < 1e-12 * span.abs().max(1e-300) {
            0.0
        } else {
            *v
        };
        if v == 0.0 {
            "0".to_string()
        } else if !(1e-3..1e5).contains(&span.abs()) {
            format!("{v:.1e}")
        } else {
            let d = (1.0 - span.abs().log10().floor()).clamp(0.0, 6.0) as usize;
            format!("{v:.d$}")
        }
    }
}

fn time_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    t_end: f64,
    (y0, y1): (f64, f64),
    y_desc: &str,
) -> DrawResult<Chart2<'a, DB>, DB> {
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .margin_right(25)
        .x_label_area_size(40)
        .y_label_area_size(75)
        .build_cartesian_2d(0.0..t_end, y0..y1)?;
    let fmt = tick_format(y1 - y0);
    chart
        .configure_mesh()
        .y_label_formatter(&fmt)
        .max_light_lines(1)
        .light_line_style(MESH_LIGHT)
        .bold_line_style(MESH_BOLD)
        .x_desc("time t (s)")
        .y_desc(y_desc)
        .label_style(font(13))
        .axis_desc_style(font(15))
        .draw()?;
    Ok(chart)
}

impl Painter for ErrorFigure<'_> {
    fn name(&self) -> String {
        "fig05_errors".into()
    }
    fn size(&self) -> (u32, u32) {
        (800, 650)
    }
    fn series(&self) -> Vec<String> {
        vec!["x(t) − xd(t)".into(), "y(t) − yd(t)".into()]
    }
    fn paint<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<(), DB> {
        root.fill(&WHITE)?;
        let recs = &self.run.records;
        let area = title_block(
            root,
            &self.ctx.title("Tracking errors (paper fig. 5)", self.run),
            &self
                .ctx
                .subtitle("exact model: the error is at integration accuracy"),
        )?;
        let panels = area.split_evenly((2, 1));
        let s = self.series();
        for (c, panel) in panels.iter().enumerate() {
            let vals = self.idx.iter().map(|&k| recs[k].error_m[c] * 1e3);
            let (y0, y1) = padded_range(vals.clone());
            let pts = self
                .idx
                .iter()
                .map(|&k| (recs[k].t_s, recs[k].error_m[c] * 1e3));
            let corner = emptiest_corner(pts, (0.0, self.ctx.duration_s), (y0, y1), (0.3, 0.3));
            let mut chart = time_chart(
                panel,
                self.ctx.duration_s,
                (y0, y1),
                &format!("{} (mm)", s[c]),
            )?;
            let st = line(if c == 0 { colour::RUN } else { colour::DESIRED }, 2);
            chart
                .draw_series(LineSeries::new(
                    self.idx
                        .iter()
                        .map(|&k| (recs[k].t_s, recs[k].error_m[c] * 1e3)),
                    st,
                ))?
                .label(&s[c])
                .legend(legend_line(st));
            if recs.is_empty() {
                note(panel, "no records")?;
            }
            legend(&mut chart, corner)?;
        }
        Ok(())
    }
}

// ---------------------------------------------------------------- fig. 6: alpha

type Base<'a> = Option<(&'a RunData, &'a [usize])>;

struct AlphaFigure<'a> {
    ctx: RunContext<'a>,
    run: &'a RunData,
    idx: &'a [usize],
    base: Base<'a>,
}

impl<'a> AlphaFigure<'a> {
    fn new(ctx: &RunContext<'a>, run: &'a RunData, idx: &'a [usize], base: Base<'a>) -> Self {
        Self {
            ctx: *ctx,
            run,
            idx,
            base,
        }
    }
}

fn baseline_label(b: &RunData, what: &str) -> String {
    match (&b.status, b.records.last()) {
        (crate::RunStatus::Failed { reason, .. }, Some(r)) => {
            format!(
                "{what} without avoidance (stopped at t = {:.3} s: {reason})",
                r.t_s
            )
        }
        (crate::RunStatus::Failed { reason, .. }, None) => {
            format!("{what} without avoidance (no records: {reason})")
        }
        _ => format!("{what} without avoidance"),
    }
}

/// The no-avoidance baseline's `value` over time, dashed, with a cross where it failed.
fn draw_baseline_curve<'c, DB: DrawingBackend + 'c>(
    chart: &mut Chart2<'c, DB>,
    b: &RunData,
    bi: &[usize],
    value: impl Fn(&Record) -> f64,
    label: &str,
) -> DrawResult<(), DB> {
    let bs = line(colour::BASELINE, 2);
    chart
        .draw_series(DashedLineSeries::new(
            bi.iter().map(|&k| (b.records[k].t_s, value(&b.records[k]))),
            8,
            5,
            bs,
        ))?
        .label(label)
        .legend(legend_line(bs));
    if let (true, Some(r)) = (b.status.failed(), b.records.last()) {
        chart.draw_series(std::iter::once(Cross::new(
            (r.t_s, value(r)),
            7,
            line(BLACK, 2),
        )))?;
    }
    Ok(())
}

impl Painter for AlphaFigure<'_> {
    fn name(&self) -> String {
        "fig06_alpha".into()
    }
    fn size(&self) -> (u32, u32) {
        (800, 600)
    }
    fn series(&self) -> Vec<String> {
        let mut v = vec![format!("α {}", self.ctx.run_label)];
        if let Some((b, _)) = self.base {
            v.push(baseline_label(b, "α"));
        }
        v
    }
    fn paint<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<(), DB> {
        root.fill(&WHITE)?;
        let recs = &self.run.records;
        let area = title_block(
            root,
            &self.ctx.title(
                "Orientation α along the trajectory (paper fig. 6)",
                self.run,
            ),
            &self.ctx.subtitle(""),
        )?;
        let deg = |r: &Record| r.config.alpha.to_degrees();
        let mut vals: Vec<f64> = self.idx.iter().map(|&k| deg(&recs[k])).collect();
        if let Some((b, bi)) = self.base {
            vals.extend(bi.iter().map(|&k| deg(&b.records[k])));
        }
        let yr = padded_range(vals.iter().copied());
        let mut pts: Vec<(f64, f64)> = self
            .idx
            .iter()
            .map(|&k| (recs[k].t_s, deg(&recs[k])))
            .collect();
        if let Some((b, bi)) = self.base {
            pts.extend(bi.iter().map(|&k| (b.records[k].t_s, deg(&b.records[k]))));
        }
        let corner = emptiest_corner(pts.into_iter(), (0.0, self.ctx.duration_s), yr, (0.55, 0.2));
        let mut chart = time_chart(&area, self.ctx.duration_s, yr, "α (deg)")?;
        let s = self.series();
        let st = line(colour::RUN, 2);
        chart
            .draw_series(LineSeries::new(
                self.idx.iter().map(|&k| (recs[k].t_s, deg(&recs[k]))),
                st,
            ))?
            .label(&s[0])
            .legend(legend_line(st));
        if let Some((b, bi)) = self.base {
            draw_baseline_curve(&mut chart, b, bi, deg, &s[1])?;
        }
        if recs.is_empty() {
            note(&area, "no records")?;
        }
        legend(&mut chart, corner)
    }
}

// ---------------------------------------------------------------- fig. 7: S

struct SFigure<'a> {
    ctx: RunContext<'a>,
    run: &'a RunData,
    idx: &'a [usize],
    base: Base<'a>,
    /// S along the reference path at α0 by IK, in pieces where reachable.
    fixed: &'a [Polyline],
}

impl<'a> SFigure<'a> {
    fn new(
        ctx: &RunContext<'a>,
        run: &'a RunData,
        idx: &'a [usize],
        base: Base<'a>,
        fixed: &'a [Polyline],
    ) -> Self {
        Self {
            ctx: *ctx,
            run,
            idx,
            base,
            fixed,
        }
    }
}

impl SFigure<'_> {
    /// The S axis's range (holding 0) and the legend's corner.
    fn y_range_and_legend_corner(&self) -> ((f64, f64), SeriesLabelPosition) {
        let recs = &self.run.records;
        let mut vals: Vec<f64> = self.idx.iter().map(|&k| recs[k].s).collect();
        vals.extend(self.fixed.iter().flatten().map(|p| p.1));
        vals.push(0.0);
        if let Some((b, bi)) = self.base {
            vals.extend(bi.iter().map(|&k| b.records[k].s));
        }
        let yr = padded_range(vals.iter().copied());
        let mut pts: Vec<(f64, f64)> = self.idx.iter().map(|&k| (recs[k].t_s, recs[k].s)).collect();
        pts.extend(self.fixed.iter().flatten().copied());
        if let Some((b, bi)) = self.base {
            pts.extend(bi.iter().map(|&k| (b.records[k].t_s, b.records[k].s)));
        }
        let corner = emptiest_corner(
            pts.into_iter(),
            (0.0, self.ctx.duration_s),
            yr,
            (0.65, 0.22),
        );
        (yr, corner)
    }

    /// S at the fixed start orientation, dashed, piece by piece (or a legend entry saying
    /// the path is out of reach there).
    fn draw_fixed<'c, DB: DrawingBackend + 'c>(
        &self,
        chart: &mut Chart2<'c, DB>,
        label: &str,
    ) -> DrawResult<(), DB> {
        let fs = line(colour::FIXED, 2);
        let mut first = true;
        for piece in self.fixed {
            let a = chart.draw_series(DashedLineSeries::new(piece.iter().copied(), 10, 5, fs))?;
            if first {
                a.label(label).legend(legend_line(fs));
                first = false;
            }
        }
        if first {
            chart
                .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())?
                .label(format!("{label} — out of reach"))
                .legend(legend_line(fs));
        }
        Ok(())
    }
}

impl Painter for SFigure<'_> {
    fn name(&self) -> String {
        "fig07_s".into()
    }
    fn size(&self) -> (u32, u32) {
        (800, 600)
    }
    fn series(&self) -> Vec<String> {
        let mut v = vec![
            format!("S {}", self.ctx.run_label),
            format!(
                "S along the same path at fixed α = α0 = {:.3} rad (IK)",
                self.ctx.alpha0_rad
            ),
        ];
        if let Some((b, _)) = self.base {
            v.push(baseline_label(b, "S"));
        }
        v
    }
    fn paint<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<(), DB> {
        root.fill(&WHITE)?;
        let recs = &self.run.records;
        let area = title_block(
            root,
            &self.ctx.title(
                "Singularity function S along the trajectory (paper fig. 7)",
                self.run,
            ),
            &self.ctx.subtitle("S = 0: type-II singularity"),
        )?;
        let (yr, corner) = self.y_range_and_legend_corner();
        let mut chart = time_chart(&area, self.ctx.duration_s, yr, "S")?;
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(0.0, 0.0), (self.ctx.duration_s, 0.0)],
            line(BLACK, 1),
        )))?;
        let s = self.series();
        let st = line(colour::RUN, 2);
        chart
            .draw_series(LineSeries::new(
                self.idx.iter().map(|&k| (recs[k].t_s, recs[k].s)),
                st,
            ))?
            .label(&s[0])
            .legend(legend_line(st));
        self.draw_fixed(&mut chart, &s[1])?;
        if let Some((b, bi)) = self.base {
            draw_baseline_curve(&mut chart, b, bi, |r| r.s, &s[2])?;
        }
        if recs.is_empty() {
            note(&area, "no records")?;
        }
        legend(&mut chart, corner)
    }
}

// ---------------------------------------------------------------- fig. 8: torques

struct TorqueFigure<'a> {
    ctx: RunContext<'a>,
    run: &'a RunData,
    idx: &'a [usize],
}

impl<'a> TorqueFigure<'a> {
    fn new(ctx: &RunContext<'a>, run: &'a RunData, idx: &'a [usize]) -> Self {
        Self {
            ctx: *ctx,
            run,
            idx,
        }
    }
}

impl Painter for TorqueFigure<'_> {
    fn name(&self) -> String {
        "fig08_torques".into()
    }
    fn size(&self) -> (u32, u32) {
        (800, 900)
    }
    fn series(&self) -> Vec<String> {
        (1..=3)
            .flat_map(|j| {
                [
                    format!("total torque τ{j}"),
                    format!("torque due to the second task τs{j}"),
                ]
            })
            .collect()
    }
    fn paint<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<(), DB> {
        root.fill(&WHITE)?;
        let recs = &self.run.records;
        let area = title_block(
            root,
            &self.ctx.title(
                "Joint torques along the trajectory (paper fig. 8)",
                self.run,
            ),
            &self.ctx.subtitle("second task: τs = k ∂P/∂θ"),
        )?;
        let s = self.series();
        for (j, panel) in area.split_evenly((3, 1)).iter().enumerate() {
            let vals = self
                .idx
                .iter()
                .flat_map(|&k| [recs[k].tau[j], recs[k].tau_s[j]]);
            let yr = padded_range(vals);
            let pts = self.idx.iter().flat_map(|&k| {
                [
                    (recs[k].t_s, recs[k].tau[j]),
                    (recs[k].t_s, recs[k].tau_s[j]),
                ]
            });
            let corner = emptiest_corner(pts, (0.0, self.ctx.duration_s), yr, (0.5, 0.35));
            let mut chart =
                time_chart(panel, self.ctx.duration_s, yr, &format!("τ{} (N·m)", j + 1))?;
            let st = line(colour::RUN, 2);
            chart
                .draw_series(LineSeries::new(
                    self.idx.iter().map(|&k| (recs[k].t_s, recs[k].tau[j])),
                    st,
                ))?
                .label(&s[2 * j])
                .legend(legend_line(st));
            let ss = line(colour::SECOND_TASK, 2);
            chart
                .draw_series(LineSeries::new(
                    self.idx.iter().map(|&k| (recs[k].t_s, recs[k].tau_s[j])),
                    ss,
                ))?
                .label(&s[2 * j + 1])
                .legend(legend_line(ss));
            if recs.is_empty() {
                note(panel, "no records")?;
            }
            legend(&mut chart, corner)?;
        }
        Ok(())
    }
}

// ---------------------------------------------------------------- figs. 2, 9, 10: contours

/// One contour snapshot.
pub(crate) struct ContourFigure<'a> {
    ctx: RunContext<'a>,
    run: &'a RunData,
    name: String,
    /// The record shown (None: no records; then α0 at t = 0).
    at: Option<usize>,
    alpha: f64,
    t_s: f64,
    map: &'a SnapshotMap,
    bands: SBands,
    desired: &'a [(f64, f64)],
    paper: Option<(usize, Pose)>,
}

/// Which records the contour snapshots show.
struct Pick {
    /// The file stem.
    name: String,
    /// The record shown (None: no records; then α0 at t = 0).
    at: Option<usize>,
    /// The paper's snapshot it stands for.
    paper: Option<(usize, Pose)>,
    /// The orientation of its map, radians.
    alpha: f64,
    /// The instant shown, seconds.
    t_s: f64,
}

fn snapshot_picks(ctx: &RunContext<'_>, run: &RunData, snaps: &Snapshots) -> Vec<Pick> {
    let recs = &run.records;
    let pick = |name: String, at: Option<usize>, paper: Option<(usize, Pose)>| {
        let (alpha, t_s) = match at {
            Some(i) => (recs[i].config.alpha, recs[i].t_s),
            None => (ctx.alpha0_rad, 0.0),
        };
        Pick {
            name,
            at,
            paper,
            alpha,
            t_s,
        }
    };
    let mut picks = Vec::new();
    match snaps {
        Snapshots::None => {}
        Snapshots::Paper => {
            picks.push(pick(
                "fig02_contours".into(),
                (!recs.is_empty()).then_some(0),
                None,
            ));
            if !recs.is_empty() {
                for (k, p) in PAPER_SNAPSHOTS.iter().enumerate() {
                    let i = nearest_in_space(recs, p.x_m, p.y_m);
                    picks.push(pick(
                        format!("{}_contours", PAPER_SNAPSHOT_NAMES[k]),
                        i,
                        Some((k, *p)),
                    ));
                }
            }
        }
        Snapshots::Times(ts) => {
            for &t in ts {
                picks.push(pick(
                    format!("contours_t{t:.3}s"),
                    nearest_in_time(recs, t),
                    None,
                ));
            }
        }
    }
    picks
}

/// The snapshots of `picks` over their maps, on one colour scale, so that they compare.
fn contour_figures<'a>(
    ctx: &RunContext<'a>,
    run: &'a RunData,
    picks: Vec<Pick>,
    maps: &'a [SnapshotMap],
    desired: &'a [(f64, f64)],
) -> Vec<ContourFigure<'a>> {
    let max = maps.iter().map(|m| m.grid.max_abs()).fold(0.0, f64::max);
    let bands = SBands::for_max(max);
    picks
        .into_iter()
        .zip(maps)
        .map(|(p, map)| ContourFigure {
            ctx: *ctx,
            run,
            name: p.name,
            at: p.at,
            alpha: p.alpha,
            t_s: p.t_s,
            map,
            bands,
            desired,
            paper: p.paper,
        })
        .collect()
}

/// Draws S over the workspace: cells, unreachable grey, the S = 0 curve.
pub(crate) fn draw_s_map<'c, DB: DrawingBackend + 'c>(
    chart: &mut Chart2<'c, DB>,
    grid: &Grid,
    zero: &[Vec<(f64, f64)>],
    bands: &SBands,
) -> DrawResult<(), DB> {
    draw_field(
        chart,
        grid,
        |v| bands.band(v),
        |b| bands.colour(b),
        Some("unreachable in this mode"),
    )?;
    draw_polylines(chart, zero, line(colour::ZERO_CURVE, 3), "S = 0 (singular)")
}

/// Width/height of the plotting area that [`xy_chart`] makes in an area of `(w, h)` pixels.
/// A `const fn`, so that the figures' map shapes are constants: `⌊0.75·label_size⌋` is
/// written as the integer `3·label_size / 4`, which is the same number.
pub(crate) const fn xy_plot_aspect((w, h): (u32, u32), label_size: u32) -> f64 {
    let m = 12.0;
    let pw = w as f64 - label_size as f64 - 20.0 - 2.0 * m;
    let ph = h as f64 - (3 * label_size / 4) as f64 - 2.0 * m;
    pw.max(10.0) / ph.max(10.0)
}

/// A chart with equal axis scales over (at least) `region`, in `area`.
pub(crate) fn xy_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    region: Region,
    label_size: u32,
) -> DrawResult<(Chart2<'a, DB>, Region), DB> {
    let (w, h) = area.dim_in_pixel();
    let m = 12.0;
    let region = region.with_aspect(xy_plot_aspect((w, h), label_size));
    let mut chart = ChartBuilder::on(area)
        .margin(m as u32)
        .x_label_area_size((label_size as f64 * 0.75) as u32)
        .y_label_area_size(label_size + 20)
        .build_cartesian_2d(region.x_min..region.x_max, region.y_min..region.y_max)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(6)
        .y_labels(8)
        .x_desc("x (m)")
        .y_desc("y (m)")
        .label_style(font(13))
        .axis_desc_style(font(15))
        .draw()?;
    Ok((chart, region))
}

impl ContourFigure<'_> {
    fn has_unreachable(&self) -> bool {
        self.map.grid.values.iter().any(|v| v.is_none())
    }

    /// The title and the subtitle's extra text.
    fn headings(&self) -> (String, String) {
        let what = match self.paper {
            Some((k, _)) => format!(
                "S(x, y) at α = {:.4} rad, t = {:.3} s (paper fig. {})",
                self.alpha,
                self.t_s,
                if k < 3 {
                    format!("9{}", ['a', 'b', 'c'][k])
                } else {
                    format!("10{}", ['a', 'b'][k - 3])
                }
            ),
            None if self.name.starts_with("fig02") => {
                format!(
                    "S(x, y) at α = {:.4} rad, t = {:.3} s (paper fig. 2)",
                    self.alpha, self.t_s
                )
            }
            None => format!(
                "S(x, y) at α = {:.4} rad, t = {:.3} s",
                self.alpha, self.t_s
            ),
        };
        let extra = match (self.paper, self.at) {
            // The paper's pose beside the run's only for the paper's own task: another
            // scenario's run passes elsewhere, and its snapshot is only where it came nearest.
            (Some((_, p)), Some(i)) if self.ctx.compare_with_paper => {
                let r = &self.run.records[i];
                format!(
                    "paper: (x, y, α) = ({:.4}, {:.4}, {:.4}); run: ({:.4}, {:.4}, {:.4})",
                    p.x_m, p.y_m, p.alpha_rad, r.position_m[0], r.position_m[1], r.config.alpha
                )
            }
            (Some(_), Some(i)) => {
                let r = &self.run.records[i];
                format!(
                    "run: (x, y, α) = ({:.4}, {:.4}, {:.4})",
                    r.position_m[0], r.position_m[1], r.config.alpha
                )
            }
            (_, None) => "no records: the start orientation".into(),
            _ => String::new(),
        };
        (what, extra)
    }

    /// The trace up to record `i`, the platform there and its centroid.
    fn draw_trace_and_platform<'c, DB: DrawingBackend + 'c>(
        &self,
        chart: &mut Chart2<'c, DB>,
        i: usize,
        labels: (&str, &str),
    ) -> DrawResult<(), DB> {
        let recs = &self.run.records;
        let idx = decimate(i + 1, 1500);
        let ts = line(colour::RUN, 3);
        chart
            .draw_series(LineSeries::new(idx.iter().map(|&k| xy(&recs[k])), ts))?
            .label(labels.0)
            .legend(legend_line(ts));
        let r = &recs[i];
        let pose = Pose {
            x_m: r.position_m[0],
            y_m: r.position_m[1],
            alpha_rad: r.config.alpha,
        };
        let v = platform_vertices(self.ctx.manipulator, &pose);
        let mut tri: Vec<(f64, f64)> = v.iter().map(|p| (p[0], p[1])).collect();
        tri.push(tri[0]);
        let ps = line(RGBColor(0, 102, 0), 2);
        chart.draw_series(std::iter::once(PathElement::new(tri, ps)))?;
        chart
            .draw_series(std::iter::once(Circle::new(
                xy(r),
                5,
                RGBColor(0, 102, 0).filled(),
            )))?
            .label(labels.1)
            .legend(|(x, y)| Circle::new((x + 10, y), 5, RGBColor(0, 102, 0).filled()));
        Ok(())
    }
}

impl Painter for ContourFigure<'_> {
    fn name(&self) -> String {
        self.name.clone()
    }
    fn size(&self) -> (u32, u32) {
        (800, 650)
    }
    fn series(&self) -> Vec<String> {
        let mut v = vec![];
        if self.has_unreachable() {
            v.push("unreachable in this mode".to_string());
        }
        v.push(if self.map.zero.is_empty() {
            "S = 0 (singular) (none in view)".into()
        } else {
            "S = 0 (singular)".into()
        });
        v.push("desired path".into());
        if self.at.is_some() {
            v.extend(["trace so far".into(), "current point and platform".into()]);
        }
        v
    }
    fn paint<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<(), DB> {
        root.fill(&WHITE)?;
        let (what, extra) = self.headings();
        let area = title_block(
            root,
            &self.ctx.title(&what, self.run),
            &self.ctx.subtitle_short(&extra),
        )?;
        let (main, bar) = area.split_horizontally(area.dim_in_pixel().0 - 95);
        let (mut chart, _) = xy_chart(&main, self.map.grid.region, 60)?;
        draw_s_map(&mut chart, &self.map.grid, &self.map.zero, &self.bands)?;
        let s = self.series();
        let off = if self.has_unreachable() { 2 } else { 1 };
        let ds = line(colour::DESIRED, 2);
        chart
            .draw_series(DashedLineSeries::new(
                self.desired.iter().copied(),
                8,
                4,
                ds,
            ))?
            .label(&s[off])
            .legend(legend_line(ds));
        if let Some(i) = self.at {
            self.draw_trace_and_platform(&mut chart, i, (&s[off + 1], &s[off + 2]))?;
        }
        legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        colour_bar_s(&bar, &self.bands, "S")
    }
}

// ---------------------------------------------------------------- the path map

/// A run drawn on the path map: its records, the ones drawn, and each record's distance
/// along the path.
#[derive(Clone, Copy)]
pub(crate) struct Trace<'a> {
    pub(crate) run: &'a RunData,
    pub(crate) idx: &'a [usize],
    /// `distance_m[k]`: record `k`'s distance along the path, metres.
    pub(crate) distance_m: &'a [f64],
}

impl Trace<'_> {
    /// (distance along the path, α in degrees) of record `i`.
    fn at(&self, i: usize) -> (f64, f64) {
        (
            self.distance_m[i],
            self.run.records[i].config.alpha.to_degrees(),
        )
    }
    /// The point of the last record, if the run failed there.
    fn failed_end(&self) -> Option<(f64, f64)> {
        let n = self.run.records.len();
        (self.run.status.failed() && n > 0).then(|| self.at(n - 1))
    }
}

/// |S| over (distance along the path, α) with the run's α on top.
pub(crate) struct PathMapFigure<'a> {
    pub(crate) ctx: RunContext<'a>,
    pub(crate) map: &'a PathMapDegrees,
    pub(crate) bands: AbsBands,
    pub(crate) name: String,
    pub(crate) run: Option<Trace<'a>>,
    pub(crate) base: Option<Trace<'a>>,
    /// A corridor drawn on top: its profile and bottleneck (or blockage).
    pub(crate) corridor: Option<&'a CorridorGrid>,
}

impl PathMapFigure<'_> {
    fn has_unreachable(&self) -> bool {
        self.map.grid_deg.values.iter().any(|v| v.is_none())
    }

    fn headings(&self) -> (String, String) {
        let failed = self
            .run
            .map_or(String::new(), |r| r.run.status.title_suffix());
        match self.corridor {
            Some(c) => (
                format!(
                    "Orientation corridor — {}{}",
                    self.ctx.scenario_name,
                    if c.feasible { "" } else { " — NO CORRIDOR" }
                ),
                format!(
                    "mode {} · |dα/ds| ≤ {:.1} rad/m · grid {} × {} · {} · fixed α: min |S| = {:.3}",
                    self.ctx.mode,
                    c.max_turn_rad_per_m,
                    c.grid[0],
                    c.grid[1],
                    if c.feasible {
                        format!("m* = {:.3}", c.margin)
                    } else {
                        "no profile passes".into()
                    },
                    c.fixed_orientation_min_abs_s
                ),
            ),
            None => (
                format!(
                    "|S| along the path over orientation α — {}{failed}",
                    self.ctx.scenario_name
                ),
                self.ctx
                    .subtitle("dark bands: an orientation held there meets a singularity"),
            ),
        }
    }

    /// The axes, the |S| cells and the S = 0 curves.
    fn draw_map<'c, DB: DrawingBackend + 'c>(
        &self,
        main: &'c DrawingArea<DB, Shift>,
        keys: &mut Vec<Key>,
    ) -> DrawResult<Chart2<'c, DB>, DB> {
        let r = self.map.grid_deg.region;
        let fmt = tick_format(r.y_max - r.y_min);
        let mut chart = ChartBuilder::on(main)
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(r.x_min..r.x_max, r.y_min..r.y_max)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("distance along the path (m)")
            .y_desc("platform orientation α (deg)")
            .y_label_formatter(&fmt)
            .label_style(font(13))
            .axis_desc_style(font(15))
            .draw()?;
        draw_field(
            &mut chart,
            &self.map.grid_deg,
            |v| self.bands.band(v),
            |b| self.bands.colour(b),
            Some("unreachable in this mode"),
        )?;
        if self.has_unreachable() {
            keys.push(Key::Patch(colour::UNREACHABLE));
        }
        draw_polylines(
            &mut chart,
            &self.map.zero_deg,
            line(RGBColor(255, 255, 255), 2),
            "S = 0 (singular)",
        )?;
        keys.push(Key::LineOnDark(line(RGBColor(255, 255, 255), 2)));
        Ok(chart)
    }

    /// The corridor's best profile and its bottleneck (or where it is blocked).
    fn draw_corridor<'c, DB: DrawingBackend + 'c>(
        chart: &mut Chart2<'c, DB>,
        c: &CorridorGrid,
        label: &str,
        keys: &mut Vec<Key>,
    ) -> DrawResult<(), DB> {
        let cs = line(RGBColor(0, 229, 255), 3);
        keys.push(Key::Line(cs));
        chart
            .draw_series(LineSeries::new(
                c.profile.iter().map(|p| (p.s_m, p.alpha_rad.to_degrees())),
                cs,
            ))?
            .label(label)
            .legend(legend_line(cs));
        let b = c.bottleneck;
        let at = (b.s_m, b.alpha_rad.to_degrees());
        let mark = RGBColor(255, 221, 0);
        keys.push(Key::Patch(mark));
        if c.feasible {
            chart.draw_series(std::iter::once(Circle::new(at, 8, mark.filled())))?;
            chart.draw_series(std::iter::once(Circle::new(at, 8, BLACK.stroke_width(2))))?;
        } else {
            chart.draw_series(std::iter::once(Cross::new(at, 10, mark.stroke_width(4))))?;
        }
        Ok(())
    }

    /// The α a run took (solid red), with a cross where it failed.
    fn draw_run<'c, DB: DrawingBackend + 'c>(
        chart: &mut Chart2<'c, DB>,
        t: &Trace<'_>,
        label: &str,
        keys: &mut Vec<Key>,
    ) -> DrawResult<(), DB> {
        let rs = line(RGBColor(255, 51, 51), 3);
        keys.push(Key::Line(rs));
        chart
            .draw_series(LineSeries::new(t.idx.iter().map(|&i| t.at(i)), rs))?
            .label(label)
            .legend(legend_line(rs));
        if let Some(p) = t.failed_end() {
            chart.draw_series(std::iter::once(Cross::new(
                p,
                8,
                line(RGBColor(255, 51, 51), 3),
            )))?;
        }
        Ok(())
    }

    /// The α the baseline took (dashed white), with a cross where it failed.
    fn draw_baseline<'c, DB: DrawingBackend + 'c>(
        chart: &mut Chart2<'c, DB>,
        t: &Trace<'_>,
        label: &str,
        keys: &mut Vec<Key>,
    ) -> DrawResult<(), DB> {
        let bs = line(RGBColor(255, 255, 255), 2);
        keys.push(Key::Line(line(RGBColor(150, 150, 150), 2)));
        chart
            .draw_series(DashedLineSeries::new(
                t.idx.iter().map(|&i| t.at(i)),
                6,
                4,
                bs,
            ))?
            .label(label)
            .legend(legend_line(bs));
        if let Some(p) = t.failed_end() {
            chart.draw_series(std::iter::once(Cross::new(
                p,
                8,
                line(RGBColor(255, 255, 255), 3),
            )))?;
        }
        Ok(())
    }
}

impl Painter for PathMapFigure<'_> {
    fn name(&self) -> String {
        self.name.clone()
    }
    fn size(&self) -> (u32, u32) {
        (900, 740)
    }
    fn series(&self) -> Vec<String> {
        let mut v = vec![];
        if self.has_unreachable() {
            v.push("unreachable in this mode".to_string());
        }
        v.push(if self.map.zero_deg.is_empty() {
            "S = 0 (singular) (none in view)".into()
        } else {
            "S = 0 (singular)".into()
        });
        v.push(format!(
            "fixed α = α0 = {:.1}°",
            self.ctx.alpha0_rad.to_degrees()
        ));
        if let Some(c) = self.corridor {
            if c.feasible {
                v.push(format!("best profile: min |S| = m* = {:.3}", c.margin));
                v.push("its bottleneck".into());
            } else {
                v.push("best profile until blocked".into());
                v.push("where every profile is blocked".into());
            }
        }
        if self.run.is_some() {
            v.push("α taken by the controller".into());
        }
        if let Some(b) = self.base {
            v.push(baseline_label(b.run, "α"));
        }
        v
    }
    fn paint<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<(), DB> {
        root.fill(&WHITE)?;
        let (title, subtitle) = self.headings();
        let area = title_block(root, &title, &subtitle)?;
        let (left, bar) = area.split_horizontally(area.dim_in_pixel().0 - 95);
        let (main, strip) = left.split_vertically(left.dim_in_pixel().1 - 68);
        let mut keys: Vec<Key> = Vec::new();
        let mut chart = self.draw_map(&main, &mut keys)?;
        let s = self.series();
        let mut k = if self.has_unreachable() { 2 } else { 1 };
        let r = self.map.grid_deg.region;
        let a0 = self.ctx.alpha0_rad.to_degrees();
        let fs = line(colour::FIXED, 3);
        keys.push(Key::Line(fs));
        chart
            .draw_series(DashedLineSeries::new(
                [(r.x_min, a0), (r.x_max, a0)],
                12,
                6,
                fs,
            ))?
            .label(&s[k])
            .legend(legend_line(fs));
        k += 1;
        if let Some(c) = self.corridor {
            Self::draw_corridor(&mut chart, c, &s[k], &mut keys)?;
            k += 2;
        }
        if let Some(t) = &self.run {
            Self::draw_run(&mut chart, t, &s[k], &mut keys)?;
            k += 1;
        }
        if let Some(t) = &self.base {
            Self::draw_baseline(&mut chart, t, &s[k], &mut keys)?;
        }
        let items: Vec<(Key, String)> = keys.into_iter().zip(self.series()).collect();
        legend_strip(&strip, &items, 2)?;
        colour_bar_abs(&bar, &self.bands, "|S|")
    }
}
