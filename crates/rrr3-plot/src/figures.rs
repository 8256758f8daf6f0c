//! The run figures: the paper's figures 2 and 4–10 from a run (and its no-avoidance
//! baseline, if given).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use rrr3_control::Reference;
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
    CorridorGrid, Grid, PathAlphaMap, Region, SField, atlas_grid, contours, path_alpha_map,
    path_distance_at, path_points,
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
    /// The reference trajectory.
    pub reference: &'a Reference,
    /// The start orientation α0, radians (fig. 7's fixed-orientation comparison).
    pub alpha0_rad: f64,
    /// The run's planned duration, seconds (the time axes).
    pub duration_s: f64,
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

/// Writes every run figure into `dir` and returns what was written.
///
/// A failed run is drawn up to its last record, with `FAILED: <reason>` in every title; a
/// run with no records still gets its axes and a note.
///
/// # Errors
/// [`PlotError::Io`] and drawing or encoding errors; [`PlotError::OutOfRange`] for a bad
/// resolution or snapshot time.
pub fn write_run_figures(
    dir: &Path,
    ctx: &RunContext<'_>,
    run: &RunData,
    baseline: Option<&RunData>,
    opts: &RunFigureOptions,
) -> Result<Vec<FigureFile>, PlotError> {
    if let Snapshots::Times(ts) = &opts.snapshots {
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
    let idx = run.decimated(opts.max_line_points);
    let base_idx = baseline.map(|b| b.decimated(opts.max_line_points));
    let base = baseline.zip(base_idx.as_deref());
    let mut out = Vec::new();
    let f = Formats { ..opts.formats };
    out.push(render(&PathFigure::new(ctx, run, &idx), dir, f)?);
    out.push(render(&ErrorFigure::new(ctx, run, &idx), dir, f)?);
    out.push(render(&AlphaFigure::new(ctx, run, &idx, base), dir, f)?);
    out.push(render(
        &SFigure::new(ctx, run, &idx, base, opts.max_line_points),
        dir,
        f,
    )?);
    out.push(render(&TorqueFigure::new(ctx, run, &idx), dir, f)?);
    for c in contour_figures(ctx, run, &opts.snapshots, opts.contour_resolution)? {
        out.push(render(&c, dir, f)?);
    }
    if opts.path_map {
        let fig = PathMapFigure::new(ctx, run, &idx, base, 360, 360)?;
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
    desired: Vec<(f64, f64)>,
}

impl<'a> PathFigure<'a> {
    fn new(ctx: &RunContext<'a>, run: &'a RunData, idx: &'a [usize]) -> Self {
        let desired = path_points(ctx.reference, 720)
            .iter()
            .map(|p| (p.xy[0], p.xy[1]))
            .collect();
        Self {
            ctx: *ctx,
            run,
            idx,
            desired,
        }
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
        let e_max_mm = recs
            .iter()
            .map(|r| r.error_m[0].hypot(r.error_m[1]))
            .fold(0.0, f64::max)
            * 1e3;
        let extra = if recs.is_empty() {
            "no records".to_string()
        } else {
            format!("max |e| = {e_max_mm:.2e} mm: the two curves coincide at this scale")
        };
        let area = title_block(
            root,
            &self
                .ctx
                .title("Path tracked vs desired path (paper fig. 4)", self.run),
            &self.ctx.subtitle(&extra),
        )?;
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
        let mut chart = ChartBuilder::on(&area)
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
            let bs = line(colour::BASELINE, 2);
            chart
                .draw_series(DashedLineSeries::new(
                    bi.iter().map(|&k| (b.records[k].t_s, deg(&b.records[k]))),
                    8,
                    5,
                    bs,
                ))?
                .label(&s[1])
                .legend(legend_line(bs));
            if let (true, Some(r)) = (b.status.failed(), b.records.last()) {
                chart.draw_series(std::iter::once(Cross::new(
                    (r.t_s, deg(r)),
                    7,
                    line(BLACK, 2),
                )))?;
            }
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
    fixed: Vec<Vec<(f64, f64)>>,
}

impl<'a> SFigure<'a> {
    fn new(
        ctx: &RunContext<'a>,
        run: &'a RunData,
        idx: &'a [usize],
        base: Base<'a>,
        n: usize,
    ) -> Self {
        let field = SField::new(ctx.manipulator, ctx.mode, ctx.alpha0_rad);
        let mut fixed: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
        for k in 0..=n {
            let t = ctx.duration_s * k as f64 / n as f64;
            let r = ctx.reference.at(t).r;
            match field.at(r.x, r.y) {
                Some(s) => fixed.last_mut().map_or((), |l| l.push((t, s))),
                None => {
                    if fixed.last().is_some_and(|l| !l.is_empty()) {
                        fixed.push(Vec::new());
                    }
                }
            }
        }
        fixed.retain(|l| !l.is_empty());
        Self {
            ctx: *ctx,
            run,
            idx,
            base,
            fixed,
        }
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
        let fs = line(colour::FIXED, 2);
        let mut first = true;
        for piece in &self.fixed {
            let a = chart.draw_series(DashedLineSeries::new(piece.iter().copied(), 10, 5, fs))?;
            if first {
                a.label(&s[1]).legend(legend_line(fs));
                first = false;
            }
        }
        if first {
            chart
                .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())?
                .label(format!("{} — out of reach", s[1]))
                .legend(legend_line(fs));
        }
        if let Some((b, bi)) = self.base {
            let bs = line(colour::BASELINE, 2);
            chart
                .draw_series(DashedLineSeries::new(
                    bi.iter().map(|&k| (b.records[k].t_s, b.records[k].s)),
                    8,
                    5,
                    bs,
                ))?
                .label(&s[2])
                .legend(legend_line(bs));
            if let (true, Some(r)) = (b.status.failed(), b.records.last()) {
                chart.draw_series(std::iter::once(Cross::new((r.t_s, r.s), 7, line(BLACK, 2))))?;
            }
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
    grid: Grid,
    zero: Vec<Vec<(f64, f64)>>,
    bands: SBands,
    desired: Vec<(f64, f64)>,
    paper: Option<(usize, Pose)>,
}

fn contour_figures<'a>(
    ctx: &RunContext<'a>,
    run: &'a RunData,
    snaps: &Snapshots,
    resolution: usize,
) -> Result<Vec<ContourFigure<'a>>, PlotError> {
    let recs = &run.records;
    // (file stem, record shown, the paper's snapshot it stands for)
    type Pick = (String, Option<usize>, Option<(usize, Pose)>);
    let mut picks: Vec<Pick> = Vec::new();
    match snaps {
        Snapshots::None => {}
        Snapshots::Paper => {
            picks.push((
                "fig02_contours".into(),
                (!recs.is_empty()).then_some(0),
                None,
            ));
            if !recs.is_empty() {
                for (k, p) in PAPER_SNAPSHOTS.iter().enumerate() {
                    let i = nearest_in_space(recs, p.x_m, p.y_m);
                    picks.push((
                        format!("{}_contours", PAPER_SNAPSHOT_NAMES[k]),
                        i,
                        Some((k, *p)),
                    ));
                }
            }
        }
        Snapshots::Times(ts) => {
            for &t in ts {
                picks.push((format!("contours_t{t:.3}s"), nearest_in_time(recs, t), None));
            }
        }
    }
    // The grid fills the plotting area (the figure is 800 × 650 with a 54 px title and a
    // 95 px colour bar).
    let region =
        Region::workspace(ctx.manipulator).with_aspect(xy_plot_aspect((800 - 95, 650 - 54), 60));
    let desired: Vec<(f64, f64)> = path_points(ctx.reference, 720)
        .iter()
        .map(|p| (p.xy[0], p.xy[1]))
        .collect();
    let mut figs = Vec::with_capacity(picks.len());
    for (name, at, paper) in picks {
        let (alpha, t_s) = match at {
            Some(i) => (recs[i].config.alpha, recs[i].t_s),
            None => (ctx.alpha0_rad, 0.0),
        };
        let grid = atlas_grid(
            ctx.manipulator,
            ctx.mode,
            alpha,
            region,
            resolution,
            resolution,
        )?;
        let zero = contours(&grid, 0.0);
        figs.push(ContourFigure {
            ctx: *ctx,
            run,
            name,
            at,
            alpha,
            t_s,
            grid,
            zero,
            bands: SBands::for_max(1.0),
            desired: desired.clone(),
            paper,
        });
    }
    // One colour scale for all snapshots, so that they compare.
    let max = figs.iter().map(|f| f.grid.max_abs()).fold(0.0, f64::max);
    let bands = SBands::for_max(max);
    for f in &mut figs {
        f.bands = bands;
    }
    Ok(figs)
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
pub(crate) fn xy_plot_aspect((w, h): (u32, u32), label_size: u32) -> f64 {
    let m = 12.0;
    let pw = w as f64 - label_size as f64 - 20.0 - 2.0 * m;
    let ph = h as f64 - (label_size as f64 * 0.75).floor() - 2.0 * m;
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

impl Painter for ContourFigure<'_> {
    fn name(&self) -> String {
        self.name.clone()
    }
    fn size(&self) -> (u32, u32) {
        (800, 650)
    }
    fn series(&self) -> Vec<String> {
        let mut v = vec![];
        if self.grid.values.iter().any(|v| v.is_none()) {
            v.push("unreachable in this mode".to_string());
        }
        v.push(if self.zero.is_empty() {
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
            (Some((_, p)), Some(i)) => {
                let r = &self.run.records[i];
                format!(
                    "paper: (x, y, α) = ({:.4}, {:.4}, {:.4}); run: ({:.4}, {:.4}, {:.4})",
                    p.x_m, p.y_m, p.alpha_rad, r.position_m[0], r.position_m[1], r.config.alpha
                )
            }
            (_, None) => "no records: the start orientation".into(),
            _ => String::new(),
        };
        let area = title_block(
            root,
            &self.ctx.title(&what, self.run),
            &self.ctx.subtitle_short(&extra),
        )?;
        let (main, bar) = area.split_horizontally(area.dim_in_pixel().0 - 95);
        let (mut chart, _) = xy_chart(&main, self.grid.region, 60)?;
        draw_s_map(&mut chart, &self.grid, &self.zero, &self.bands)?;
        let s = self.series();
        let off = if self.grid.values.iter().any(|v| v.is_none()) {
            2
        } else {
            1
        };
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
            let recs = &self.run.records;
            let idx = decimate(i + 1, 1500);
            let ts = line(colour::RUN, 3);
            chart
                .draw_series(LineSeries::new(idx.iter().map(|&k| xy(&recs[k])), ts))?
                .label(&s[off + 1])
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
                .label(&s[off + 2])
                .legend(|(x, y)| Circle::new((x + 10, y), 5, RGBColor(0, 102, 0).filled()));
        }
        legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        colour_bar_s(&bar, &self.bands, "S")
    }
}

// ---------------------------------------------------------------- the path map

/// |S| over (distance along the path, α) with the run's α on top.
pub(crate) struct PathMapFigure<'a> {
    pub(crate) ctx: RunContext<'a>,
    pub(crate) run: Option<&'a RunData>,
    pub(crate) idx: Option<&'a [usize]>,
    pub(crate) base: Base<'a>,
    pub(crate) map: PathAlphaMap,
    pub(crate) grid_deg: Grid,
    pub(crate) zero_deg: Vec<Vec<(f64, f64)>>,
    pub(crate) bands: AbsBands,
    pub(crate) name: String,
    /// A corridor drawn on top: its profile and bottleneck (or blockage).
    pub(crate) corridor: Option<&'a CorridorGrid>,
}

impl<'a> PathMapFigure<'a> {
    /// The map around a corridor's profile (and a run's α, if given).
    pub(crate) fn with_corridor(
        ctx: &RunContext<'a>,
        corridor: &'a CorridorGrid,
        run: Option<(&'a RunData, &'a [usize])>,
        n_path: usize,
        n_alpha: usize,
    ) -> Result<Self, PlotError> {
        let mut lo = -180f64;
        let mut hi = 180f64;
        let run_alphas = run
            .iter()
            .flat_map(|(r, _)| r.records.iter().map(|x| x.config.alpha));
        for a in corridor
            .profile
            .iter()
            .map(|p| p.alpha_rad)
            .chain(std::iter::once(corridor.bottleneck.alpha_rad))
            .chain(run_alphas)
        {
            lo = lo.min(a.to_degrees() - 10.0);
            hi = hi.max(a.to_degrees() + 10.0);
        }
        let mut f = Self::without_run(ctx, n_path, n_alpha, (lo.to_radians(), hi.to_radians()))?;
        if let Some((r, idx)) = run {
            f.run = Some(r);
            f.idx = Some(idx);
        }
        f.corridor = Some(corridor);
        f.name = "corridor".into();
        Ok(f)
    }

    pub(crate) fn new(
        ctx: &RunContext<'a>,
        run: &'a RunData,
        idx: &'a [usize],
        base: Base<'a>,
        n_path: usize,
        n_alpha: usize,
    ) -> Result<Self, PlotError> {
        let mut lo = -180f64;
        let mut hi = 180f64;
        for r in run
            .records
            .iter()
            .chain(base.iter().flat_map(|b| b.0.records.iter()))
        {
            lo = lo.min(r.config.alpha.to_degrees());
            hi = hi.max(r.config.alpha.to_degrees());
        }
        let mut f = Self::without_run(ctx, n_path, n_alpha, (lo.to_radians(), hi.to_radians()))?;
        f.run = Some(run);
        f.idx = Some(idx);
        f.base = base;
        f.name = "fig_path_alpha_map".into();
        Ok(f)
    }

    pub(crate) fn without_run(
        ctx: &RunContext<'a>,
        n_path: usize,
        n_alpha: usize,
        alpha_range: (f64, f64),
    ) -> Result<Self, PlotError> {
        let map = path_alpha_map(
            ctx.manipulator,
            ctx.mode,
            ctx.reference,
            n_path,
            n_alpha,
            alpha_range,
        )?;
        let mut grid_deg = map.as_grid();
        grid_deg.region.y_min = grid_deg.region.y_min.to_degrees();
        grid_deg.region.y_max = grid_deg.region.y_max.to_degrees();
        let zero_deg = contours(&grid_deg, 0.0);
        let abs_max = grid_deg.max_abs();
        Ok(Self {
            ctx: *ctx,
            run: None,
            idx: None,
            base: None,
            map,
            grid_deg,
            zero_deg,
            bands: AbsBands::for_max(abs_max),
            name: "atlas_path_alpha".into(),
            corridor: None,
        })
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
        if self.map.values.iter().any(|v| v.is_none()) {
            v.push("unreachable in this mode".to_string());
        }
        v.push(if self.zero_deg.is_empty() {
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
        if let Some((b, _)) = self.base {
            v.push(baseline_label(b, "α"));
        }
        v
    }
    fn paint<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<(), DB> {
        root.fill(&WHITE)?;
        let failed = self.run.map_or(String::new(), |r| r.status.title_suffix());
        let (title, subtitle) = match self.corridor {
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
        };
        let area = title_block(root, &title, &subtitle)?;
        let (left, bar) = area.split_horizontally(area.dim_in_pixel().0 - 95);
        let (main, strip) = left.split_vertically(left.dim_in_pixel().1 - 68);
        let mut keys: Vec<Key> = Vec::new();
        let r = self.grid_deg.region;
        let fmt = tick_format(r.y_max - r.y_min);
        let mut chart = ChartBuilder::on(&main)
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
            &self.grid_deg,
            |v| self.bands.band(v),
            |b| self.bands.colour(b),
            Some("unreachable in this mode"),
        )?;
        if self.map.values.iter().any(|v| v.is_none()) {
            keys.push(Key::Patch(colour::UNREACHABLE));
        }
        draw_polylines(
            &mut chart,
            &self.zero_deg,
            line(RGBColor(255, 255, 255), 2),
            "S = 0 (singular)",
        )?;
        keys.push(Key::LineOnDark(line(RGBColor(255, 255, 255), 2)));
        let s = self.series();
        let mut k = if self.map.values.iter().any(|v| v.is_none()) {
            2
        } else {
            1
        };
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
            let cs = line(RGBColor(0, 229, 255), 3);
            keys.push(Key::Line(cs));
            chart
                .draw_series(LineSeries::new(
                    c.profile.iter().map(|p| (p.s_m, p.alpha_rad.to_degrees())),
                    cs,
                ))?
                .label(&s[k])
                .legend(legend_line(cs));
            k += 1;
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
            k += 1;
        }
        if let (Some(run), Some(idx)) = (self.run, self.idx) {
            let rs = line(RGBColor(255, 51, 51), 3);
            keys.push(Key::Line(rs));
            let pts = idx.iter().map(|&i| {
                let rec = &run.records[i];
                (
                    path_distance_at(self.ctx.reference, rec.t_s),
                    rec.config.alpha.to_degrees(),
                )
            });
            chart
                .draw_series(LineSeries::new(pts, rs))?
                .label(&s[k])
                .legend(legend_line(rs));
            k += 1;
            if let (true, Some(rec)) = (run.status.failed(), run.records.last()) {
                let p = (
                    path_distance_at(self.ctx.reference, rec.t_s),
                    rec.config.alpha.to_degrees(),
                );
                chart.draw_series(std::iter::once(Cross::new(
                    p,
                    8,
                    line(RGBColor(255, 51, 51), 3),
                )))?;
            }
        }
        if let Some((b, bi)) = self.base {
            let bs = line(RGBColor(255, 255, 255), 2);
            keys.push(Key::Line(line(RGBColor(150, 150, 150), 2)));
            let pts = bi.iter().map(|&i| {
                let rec = &b.records[i];
                (
                    path_distance_at(self.ctx.reference, rec.t_s),
                    rec.config.alpha.to_degrees(),
                )
            });
            chart
                .draw_series(DashedLineSeries::new(pts, 6, 4, bs))?
                .label(&s[k])
                .legend(legend_line(bs));
            if let (true, Some(rec)) = (b.status.failed(), b.records.last()) {
                let p = (
                    path_distance_at(self.ctx.reference, rec.t_s),
                    rec.config.alpha.to_degrees(),
                );
                chart.draw_series(std::iter::once(Cross::new(
                    p,
                    8,
                    line(RGBColor(255, 255, 255), 3),
                )))?;
            }
        }
        let items: Vec<(Key, String)> = keys.into_iter().zip(self.series()).collect();
        legend_strip(&strip, &items, 2)?;
        colour_bar_abs(&bar, &self.bands, "|S|")
    }
}
