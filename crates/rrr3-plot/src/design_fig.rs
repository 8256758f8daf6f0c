//! The figures of a geometry design (`rrr3 design`): the Pareto front of the corridor margin
//! against a secondary objective, with every evaluated design, the baseline and the best
//! marked; and the best design drawn beside the baseline at the start pose. The designs come
//! evaluated and the configurations solved; this module only draws them.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use rrr3_geometry::{Configuration, Manipulator, Trig, closure};

use crate::PlotError;
use crate::render::{
    DrawResult, FigureFile, Formats, Key, Painter, font, legend_strip, line, padded_range, render,
    title_block,
};

/// The Pareto figure's data: (margin, objective) of every design, the front, two marks.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignPareto {
    /// Figure title.
    pub title: String,
    /// Second line (the tasks, the budget).
    pub subtitle: String,
    /// The secondary objective's axis label (`peak |τ| of the planned run (N·m)`).
    pub objective_label: String,
    /// Every evaluated design with a margin > 0: (margin, objective).
    pub designs: Vec<(f64, f64)>,
    /// The non-dominated designs, (margin, objective), in order of margin.
    pub front: Vec<(f64, f64)>,
    /// The scenario's own robot, if it has a value of the objective.
    pub baseline: Option<(f64, f64)>,
    /// The best design (highest margin).
    pub best: Option<(f64, f64)>,
}

/// One robot at its start pose.
#[derive(Debug, Clone)]
pub struct DesignRobot<'a> {
    /// Its label (`baseline: m* = 0.637`).
    pub label: String,
    /// The mechanism.
    pub manipulator: &'a Manipulator,
    /// Its configuration at the start pose.
    pub config: Configuration,
}

/// The robots figure's data: robots side by side over the task paths, on one scale.
#[derive(Debug, Clone)]
pub struct DesignRobots<'a> {
    /// Figure title.
    pub title: String,
    /// The robots, one panel each.
    pub robots: Vec<DesignRobot<'a>>,
    /// The tasks' paths (polylines, metres), drawn in every panel.
    pub paths: Vec<Vec<[f64; 2]>>,
}

/// Writes `design_pareto.{svg,png}` into `dir`.
///
/// # Errors
/// [`PlotError::OutOfRange`] for a figure without a finite design; drawing and file errors.
pub fn write_design_pareto(
    dir: &Path,
    figure: &DesignPareto,
    formats: Formats,
) -> Result<FigureFile, PlotError> {
    if !figure
        .designs
        .iter()
        .any(|(m, o)| m.is_finite() && o.is_finite())
    {
        return Err(PlotError::OutOfRange {
            what: "design Pareto points",
            value: 0.0,
            allowed: "at least one design with a finite margin and objective",
        });
    }
    render(&Front { f: figure }, dir, formats)
}

/// Writes `design_robots.{svg,png}` into `dir`.
///
/// # Errors
/// [`PlotError::OutOfRange`] for no robot; drawing and file errors.
pub fn write_design_robots(
    dir: &Path,
    figure: &DesignRobots<'_>,
    formats: Formats,
) -> Result<FigureFile, PlotError> {
    if figure.robots.is_empty() {
        return Err(PlotError::OutOfRange {
            what: "design robots",
            value: 0.0,
            allowed: "at least one robot",
        });
    }
    render(&Robots { f: figure }, dir, formats)
}

const GREY: RGBColor = RGBColor(170, 170, 170);
const FRONT: RGBColor = RGBColor(31, 119, 180);
const BASELINE: RGBColor = RGBColor(214, 39, 40);
const BEST: RGBColor = RGBColor(44, 160, 44);
const ACTIVE: RGBColor = RGBColor(0, 51, 153);
const PASSIVE: RGBColor = RGBColor(255, 102, 0);
const PLATFORM: RGBColor = RGBColor(153, 204, 153);
const PATH: RGBColor = RGBColor(120, 120, 120);

struct Front<'a> {
    f: &'a DesignPareto,
}

impl Painter for Front<'_> {
    fn name(&self) -> String {
        "design_pareto".into()
    }
    fn size(&self) -> (u32, u32) {
        (900, 700)
    }
    fn series(&self) -> Vec<String> {
        vec![
            "designs".into(),
            "front".into(),
            "baseline".into(),
            "best".into(),
        ]
    }
    fn paint<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<(), DB> {
        root.fill(&WHITE)?;
        let area = title_block(root, &self.f.title, &self.f.subtitle)?;
        let (body, legend) = area.split_vertically(area.dim_in_pixel().1 as i32 - 50);
        let ((x0, x1), (y0, y1)) = self.ranges();
        let shown = |p: &&(f64, f64)| p.1 <= y1 && p.1 >= y0;
        let hidden = self.f.designs.iter().filter(|p| !shown(p)).count();
        let mut chart = ChartBuilder::on(&body)
            .margin(10)
            .margin_right(30)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)?;
        chart
            .configure_mesh()
            .x_desc("corridor margin m* (least over the tasks)")
            .y_desc(self.f.objective_label.as_str())
            .label_style(font(13))
            .axis_desc_style(font(14))
            .draw()?;
        chart.draw_series(
            self.f
                .designs
                .iter()
                .filter(shown)
                .map(|&p| Circle::new(p, 2, GREY.filled())),
        )?;
        chart.draw_series(LineSeries::new(
            self.f.front.iter().copied(),
            FRONT.stroke_width(2),
        ))?;
        chart.draw_series(
            self.f
                .front
                .iter()
                .map(|&p| Circle::new(p, 4, FRONT.filled())),
        )?;
        for (mark, c) in [(self.f.baseline, BASELINE), (self.f.best, BEST)] {
            if let Some(p) = mark {
                chart.draw_series(std::iter::once(TriangleMarker::new(p, 9, c.filled())))?;
            }
        }
        let keys = legend_keys(hidden);
        legend_strip(&legend, &keys, 2)?;
        Ok(())
    }
}

impl Front<'_> {
    /// The axes' ranges: the margin over every design, the objective over the front and the
    /// marks with room to spare (four times their largest value); designs above it are
    /// counted in the legend, not drawn.
    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let all = || {
            self.f
                .designs
                .iter()
                .chain(&self.f.front)
                .chain(self.f.baseline.iter())
                .chain(self.f.best.iter())
                .filter(|(m, o)| m.is_finite() && o.is_finite())
        };
        let x = padded_range(all().map(|p| p.0));
        let marks = self
            .f
            .front
            .iter()
            .chain(self.f.baseline.iter())
            .chain(self.f.best.iter())
            .map(|p| p.1)
            .filter(|v| v.is_finite())
            .fold(f64::NEG_INFINITY, f64::max);
        let cap = if marks.is_finite() && marks > 0.0 {
            4.0 * marks
        } else {
            f64::INFINITY
        };
        (x, padded_range(all().map(|p| p.1).filter(|v| *v <= cap)))
    }
}

/// The Pareto figure's legend; `hidden` designs are above the objective's axis.
fn legend_keys(hidden: usize) -> Vec<(Key, String)> {
    vec![
        (
            Key::Patch(GREY),
            if hidden > 0 {
                format!("evaluated designs ({hidden} above the axis)")
            } else {
                "evaluated designs".to_string()
            },
        ),
        (Key::Line(FRONT.stroke_width(2)), "Pareto front".to_string()),
        (Key::Patch(BASELINE), "the scenario's robot".to_string()),
        (Key::Patch(BEST), "best margin".to_string()),
    ]
}

struct Robots<'a, 'b> {
    f: &'a DesignRobots<'b>,
}

/// The points a robot's drawing covers: base pivots, elbows, platform vertices.
fn robot_points(r: &DesignRobot<'_>) -> Vec<[f64; 2]> {
    let t = Trig::new(&r.config);
    let m = r.manipulator;
    (0..3)
        .flat_map(|k| {
            [
                m.base(k),
                closure::elbow(m, &t, k),
                closure::vertex_through_leg(m, &t, k),
            ]
        })
        .collect()
}

impl Painter for Robots<'_, '_> {
    fn name(&self) -> String {
        "design_robots".into()
    }
    fn size(&self) -> (u32, u32) {
        (560 * self.f.robots.len() as u32, 640)
    }
    fn series(&self) -> Vec<String> {
        self.f.robots.iter().map(|r| r.label.clone()).collect()
    }
    fn paint<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<(), DB> {
        root.fill(&WHITE)?;
        let area = title_block(root, &self.f.title, "")?;
        let pts: Vec<[f64; 2]> = self
            .f
            .robots
            .iter()
            .flat_map(robot_points)
            .chain(self.f.paths.iter().flatten().copied())
            .collect();
        // One scale for every panel, equal in x and y.
        let (mut x0, mut x1) = padded_range(pts.iter().map(|p| p[0]));
        let (mut y0, mut y1) = padded_range(pts.iter().map(|p| p[1]));
        let half = 0.5 * (x1 - x0).max(y1 - y0);
        let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
        (x0, x1, y0, y1) = (cx - half, cx + half, cy - half, cy + half);
        let panels = area.split_evenly((1, self.f.robots.len()));
        for (panel, r) in panels.iter().zip(&self.f.robots) {
            let mut chart = ChartBuilder::on(panel)
                .caption(r.label.as_str(), font(15))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(55)
                .build_cartesian_2d(x0..x1, y0..y1)?;
            chart
                .configure_mesh()
                .x_desc("x (m)")
                .y_desc("y (m)")
                .label_style(font(12))
                .axis_desc_style(font(13))
                .draw()?;
            for p in &self.f.paths {
                chart.draw_series(LineSeries::new(
                    p.iter().map(|q| (q[0], q[1])),
                    line(PATH, 2),
                ))?;
            }
            let m = r.manipulator;
            let t = Trig::new(&r.config);
            let v: Vec<(f64, f64)> = (0..3)
                .map(|k| {
                    let q = closure::vertex_through_leg(m, &t, k);
                    (q[0], q[1])
                })
                .collect();
            chart.draw_series(std::iter::once(Polygon::new(v.clone(), PLATFORM.filled())))?;
            let mut outline = v.clone();
            outline.push(v[0]);
            chart.draw_series(std::iter::once(PathElement::new(
                outline,
                line(RGBColor(0, 102, 0), 2),
            )))?;
            let mut base: Vec<(f64, f64)> = (0..3).map(|k| (m.base(k)[0], m.base(k)[1])).collect();
            base.push(base[0]);
            chart.draw_series(DashedLineSeries::new(base.clone(), 4, 4, line(GREY, 1)))?;
            for k in 0..3 {
                let b = base[k];
                let e = closure::elbow(m, &t, k);
                let e = (e[0], e[1]);
                chart.draw_series(std::iter::once(PathElement::new(
                    vec![b, e],
                    line(ACTIVE, 4),
                )))?;
                chart.draw_series(std::iter::once(PathElement::new(
                    vec![e, v[k]],
                    line(PASSIVE, 3),
                )))?;
                chart.draw_series(std::iter::once(Rectangle::new(
                    [(b.0 - 0.006, b.1 - 0.006), (b.0 + 0.006, b.1 + 0.006)],
                    BLACK.filled(),
                )))?;
                chart.draw_series(std::iter::once(Circle::new(e, 3, BLACK.filled())))?;
            }
        }
        Ok(())
    }
}
