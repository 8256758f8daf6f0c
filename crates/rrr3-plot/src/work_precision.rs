//! The work–precision diagram of an integrator study: the error of a run against a
//! reference solution, against the wall time it took, on log–log axes, one line per
//! integrator (its settings from coarse to fine). The data come finished; this module only
//! draws them.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::PlotError;
use crate::render::{
    DrawResult, FigureFile, Formats, Key, Painter, font, legend_strip, render, title_block,
};

/// One measured setting of an integrator.
#[derive(Debug, Clone, PartialEq)]
pub struct WorkPrecisionPoint {
    /// Its setting, as a label beside the point (`dt = 1e-4 s`, `rtol = 1e-8`).
    pub label: String,
    /// Wall time of the run, seconds (median of repeats).
    pub wall_s: f64,
    /// Largest |α − α_ref| over the output grid, radians.
    pub alpha_error_rad: f64,
    /// Largest |r − r_ref| of the centroid over the output grid, metres.
    pub centroid_error_m: f64,
}

/// One integrator's line.
#[derive(Debug, Clone, PartialEq)]
pub struct WorkPrecisionSeries {
    /// The integrator (`RK4`, `Dormand–Prince 5(4)`).
    pub name: String,
    /// Its settings, coarse to fine.
    pub points: Vec<WorkPrecisionPoint>,
}

/// A work–precision diagram.
#[derive(Debug, Clone, PartialEq)]
pub struct WorkPrecision {
    /// Figure title.
    pub title: String,
    /// Second line (the reference, the machine).
    pub subtitle: String,
    /// The lines.
    pub series: Vec<WorkPrecisionSeries>,
    /// A target drawn as a dashed box corner: (wall time, α error), if any.
    pub target: Option<(f64, f64)>,
    /// How far the reference itself is known: (α, centroid) agreement with an independent
    /// solution, drawn as a dotted line below which errors are not resolved.
    pub floor: Option<(f64, f64)>,
}

/// Writes `work_precision.{svg,png}` into `dir`.
///
/// # Errors
/// [`PlotError::OutOfRange`] for a figure without a positive, finite point; drawing and
/// file errors.
pub fn write_work_precision(
    dir: &Path,
    figure: &WorkPrecision,
    formats: Formats,
) -> Result<Vec<FigureFile>, PlotError> {
    let ok = |v: f64| v.is_finite() && v > 0.0;
    let n = figure
        .series
        .iter()
        .flat_map(|s| &s.points)
        .filter(|p| ok(p.wall_s) && ok(p.alpha_error_rad) && ok(p.centroid_error_m))
        .count();
    if n == 0 {
        return Err(PlotError::OutOfRange {
            what: "work-precision points",
            value: 0.0,
            allowed: "at least one point with positive, finite time and errors",
        });
    }
    Ok(vec![render(&Diagram { f: figure }, dir, formats)?])
}

const COLOURS: [RGBColor; 4] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
];

struct Diagram<'a> {
    f: &'a WorkPrecision,
}

/// Decade bounds around positive values.
fn decades(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite() && *v > 0.0) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi {
        return (1e-3, 1.0);
    }
    // A fifth of a decade clear of the extremes, so no point sits on an axis.
    let (a, b) = ((lo.log10() - 0.2).floor(), (hi.log10() + 0.2).ceil());
    (10f64.powf(a), 10f64.powf(b.max(a + 1.0)))
}

impl Painter for Diagram<'_> {
    fn name(&self) -> String {
        "work_precision".into()
    }
    fn size(&self) -> (u32, u32) {
        (900, 980)
    }
    fn series(&self) -> Vec<String> {
        self.f.series.iter().map(|s| s.name.clone()).collect()
    }
    fn paint<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<(), DB> {
        root.fill(&WHITE)?;
        let area = title_block(root, &self.f.title, &self.f.subtitle)?;
        let (body, legend) = area.split_vertically(area.dim_in_pixel().1 as i32 - 40);
        let panels = body.split_evenly((2, 1));
        let x_range = decades(self.points().map(|p| p.wall_s));
        let metrics: [(&str, Metric); 2] = [
            ("max |α − α_ref| (rad)", |p| p.alpha_error_rad),
            ("max |r − r_ref| of the centroid (m)", |p| {
                p.centroid_error_m
            }),
        ];
        for (k, (panel, (desc, value))) in panels.iter().zip(metrics).enumerate() {
            self.panel(panel, k == 0, x_range, desc, value)?;
        }
        let keys: Vec<(Key, String)> = self
            .f
            .series
            .iter()
            .enumerate()
            .map(|(i, s)| {
                (
                    Key::Line(COLOURS[i % COLOURS.len()].stroke_width(2)),
                    s.name.clone(),
                )
            })
            .collect();
        legend_strip(&legend, &keys, keys.len().max(1))?;
        Ok(())
    }
}

/// What a panel plots of a point.
type Metric = fn(&WorkPrecisionPoint) -> f64;

/// A panel's chart: log–log.
type LogChart<'a, DB> = ChartContext<'a, DB, Cartesian2d<LogCoord<f64>, LogCoord<f64>>>;

impl Diagram<'_> {
    /// Every point of every line.
    fn points(&self) -> impl Iterator<Item = &WorkPrecisionPoint> {
        self.f.series.iter().flat_map(|s| s.points.iter())
    }

    /// One panel: `value` (labelled `desc`) against the wall time; the first (the α error)
    /// also has the target.
    fn panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        first: bool,
        (x0, x1): (f64, f64),
        desc: &str,
        value: Metric,
    ) -> DrawResult<(), DB> {
        let floor = self.f.floor.map(|(a, r)| if first { a } else { r });
        let target = self.f.target.filter(|_| first);
        let (y0, y1) = decades(
            self.points()
                .map(value)
                .chain(target.map(|t| t.1))
                .chain(floor),
        );
        let mut chart = ChartBuilder::on(area)
            .margin(10)
            .margin_right(30)
            .x_label_area_size(45)
            .y_label_area_size(80)
            .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())?;
        chart
            .configure_mesh()
            .x_desc("wall time of the 2.5 s run (s)")
            .y_desc(desc)
            .x_label_formatter(&|x| format!("{x:.0e}"))
            .y_label_formatter(&|y| format!("{y:.0e}"))
            .label_style(font(13))
            .axis_desc_style(font(14))
            .draw()?;
        if let Some((tw, te)) = target {
            let dash = RGBColor(120, 120, 120).stroke_width(1);
            chart.draw_series(DashedLineSeries::new(
                vec![(x0, te), (tw, te), (tw, y0)],
                6,
                4,
                dash,
            ))?;
            chart.draw_series(std::iter::once(Text::new(
                "target",
                (tw * 1.08, te * 1.5),
                font(12).color(&RGBColor(90, 90, 90)),
            )))?;
        }
        if let Some(fl) = floor {
            let grey = RGBColor(150, 150, 150);
            chart.draw_series(DashedLineSeries::new(
                vec![(x0, fl), (x1, fl)],
                2,
                4,
                grey.stroke_width(1),
            ))?;
            chart.draw_series(std::iter::once(Text::new(
                "reference known to here",
                (x0 * 1.15, fl * 0.6),
                font(12).color(&RGBColor(90, 90, 90)),
            )))?;
        }
        for (i, s) in self.f.series.iter().enumerate() {
            draw_line(&mut chart, s, COLOURS[i % COLOURS.len()], value)?;
        }
        Ok(())
    }
}

/// One integrator's line of a panel: its points (those with positive, finite coordinates)
/// joined, marked and labelled with their settings.
fn draw_line<DB: DrawingBackend>(
    chart: &mut LogChart<'_, DB>,
    s: &WorkPrecisionSeries,
    c: RGBColor,
    value: Metric,
) -> DrawResult<(), DB> {
    let xy: Vec<(f64, f64)> = s
        .points
        .iter()
        .map(|p| (p.wall_s, value(p)))
        .filter(|(x, y)| x.is_finite() && *x > 0.0 && y.is_finite() && *y > 0.0)
        .collect();
    chart.draw_series(LineSeries::new(xy.iter().copied(), c.stroke_width(2)))?;
    chart.draw_series(xy.iter().map(|&p| Circle::new(p, 4, c.filled())))?;
    chart.draw_series(
        s.points
            .iter()
            .filter(|p| p.wall_s > 0.0 && value(p) > 0.0)
            .map(|p| {
                Text::new(
                    p.label.clone(),
                    (p.wall_s * 1.08, value(p)),
                    font(11).color(&c),
                )
            }),
    )?;
    Ok(())
}
