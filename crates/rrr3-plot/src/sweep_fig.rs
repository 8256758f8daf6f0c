//! Figures of a grid sweep (`rrr3 sweep --out`): for one key, the outcome, min |S| and
//! max |τ| against the key's value; for two keys, a heat map of min |S| with the failed
//! cells coloured by their stop reason. The data come finished (one [`SweepCell`] per grid
//! point, row-major); this module only draws them.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::PlotError;
use crate::matrix::{CellOutcome, cell_colour};
use crate::render::{
    DrawResult, FigureFile, Formats, Key, Painter, font, legend_strip, padded_range, render,
    title_block,
};

/// One key of a sweep and its values, in grid order.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepAxis {
    /// The dotted key (`controller.k_nm`).
    pub key: String,
    /// Each value as text (`115`, `+-+`, `servo`).
    pub labels: Vec<String>,
    /// The values as numbers, when every one is a number (the 1-D figure then puts them on
    /// a numeric axis; otherwise the labels are evenly spaced categories).
    pub numbers: Option<Vec<f64>>,
}

/// How one grid point's run came out.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepCell {
    /// The run completed.
    pub completed: bool,
    /// Its stop reason tag (`completed`, `singularity`, `type_i_singularity`, …).
    pub stop_reason: String,
    /// min |S| over the run (`None`: not recorded).
    pub s_min_abs: Option<f64>,
    /// max |τ| over the joints and the run, N·m.
    pub tau_max_abs_nm: Option<f64>,
}

/// A sweep's grid and its outcomes.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepFigure {
    /// Figure title.
    pub title: String,
    /// The grid's keys, in axis order.
    pub axes: Vec<SweepAxis>,
    /// One cell per grid point, row-major (the last axis fastest).
    pub cells: Vec<SweepCell>,
}

impl SweepFigure {
    fn validate(&self) -> Result<(), PlotError> {
        let n: usize = self.axes.iter().map(|a| a.labels.len()).product();
        if self.axes.is_empty() || n == 0 || n != self.cells.len() {
            return Err(PlotError::OutOfRange {
                what: "sweep figure cells",
                value: self.cells.len() as f64,
                allowed: "one cell per grid point (the product of the axes' lengths), at least one",
            });
        }
        if let Some(a) = self.axes.iter().find(|a| {
            a.numbers
                .as_ref()
                .is_some_and(|v| v.len() != a.labels.len())
        }) {
            return Err(PlotError::OutOfRange {
                what: "sweep axis numbers",
                value: a.numbers.as_ref().map_or(0, Vec::len) as f64,
                allowed: "one number per label",
            });
        }
        Ok(())
    }
}

/// The outcome class of a failed cell, as the success matrix colours it.
fn outcome(c: &SweepCell) -> CellOutcome {
    match c.stop_reason.as_str() {
        _ if c.completed => CellOutcome::Completed { quality: None },
        "singularity" => CellOutcome::Singular,
        "type_i_singularity" => CellOutcome::TypeI,
        "no_corridor" => CellOutcome::NoCorridor,
        _ => CellOutcome::OtherFailure,
    }
}

/// The failure legend: each stop class with its colour.
fn failure_keys() -> Vec<(Key, String)> {
    [
        (CellOutcome::Singular, "type-II singularity"),
        (CellOutcome::TypeI, "type-I singularity"),
        (CellOutcome::NoCorridor, "no corridor"),
        (CellOutcome::OtherFailure, "other stop"),
    ]
    .into_iter()
    .map(|(c, t)| (Key::Patch(cell_colour(&c)), t.to_string()))
    .collect()
}

/// Completed cells: light (min |S| = 0) to dark green (the grid's largest min |S|).
fn ramp(q: f64) -> RGBColor {
    cell_colour(&CellOutcome::Completed {
        quality: Some(q.clamp(0.0, 1.0)),
    })
}

/// What a panel of the 1-D figure plots of a cell.
type Metric = fn(&SweepCell) -> Option<f64>;

struct Line1d<'a> {
    f: &'a SweepFigure,
}

/// The 1-D figure's x axis: the key's values (or, for values that are not all numbers, the
/// categories' indices), their range, and their labels.
struct XAxis<'a> {
    key: &'a str,
    xs: Vec<f64>,
    range: (f64, f64),
    /// The labels of a categorical axis; `None` for a numeric one.
    categories: Option<&'a [String]>,
}

impl XAxis<'_> {
    /// The label at `x`: a category's at its index (none between), a number as itself.
    fn label(&self, x: &f64) -> String {
        match self.categories {
            Some(labels) => {
                let i = x.round();
                if (x - i).abs() < 1e-9 && i >= 0.0 && (i as usize) < labels.len() {
                    labels[i as usize].clone()
                } else {
                    String::new()
                }
            }
            None => format!("{x}"),
        }
    }

    /// How many labels the mesh asks for.
    fn n_labels(&self) -> usize {
        match self.categories {
            Some(labels) => labels.len() + 2,
            None => 10,
        }
    }
}

impl Line1d<'_> {
    /// The x axis: the grid's one key.
    fn x_axis(&self) -> XAxis<'_> {
        let a = &self.f.axes[0];
        let xs = match &a.numbers {
            Some(v) => v.clone(),
            None => (0..a.labels.len()).map(|i| i as f64).collect(),
        };
        XAxis {
            key: a.key.as_str(),
            range: padded_range(xs.iter().copied()),
            xs,
            categories: a.numbers.is_none().then_some(a.labels.as_slice()),
        }
    }

    /// One panel: `value` (labelled `desc`) of every cell against the key, each point in the
    /// colour of its outcome.
    fn panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        axis: &XAxis<'_>,
        desc: &str,
        value: Metric,
    ) -> DrawResult<(), DB> {
        let ys: Vec<Option<f64>> = self
            .f
            .cells
            .iter()
            .map(|c| value(c).filter(|v| v.is_finite()))
            .collect();
        let (y0, y1) = if desc.starts_with("outcome") {
            (-0.2, 1.2)
        } else {
            padded_range(ys.iter().flatten().copied())
        };
        let (x0, x1) = axis.range;
        let mut chart = ChartBuilder::on(area)
            .margin(10)
            .margin_right(25)
            .x_label_area_size(40)
            .y_label_area_size(75)
            .build_cartesian_2d(x0..x1, y0..y1)?;
        chart
            .configure_mesh()
            .x_labels(axis.n_labels())
            .x_label_formatter(&|v| axis.label(v))
            .max_light_lines(1)
            .x_desc(axis.key)
            .y_desc(desc)
            .label_style(font(13))
            .axis_desc_style(font(14))
            .draw()?;
        let pts: Vec<(f64, f64)> = axis
            .xs
            .iter()
            .zip(&ys)
            .filter_map(|(x, y)| y.map(|y| (*x, y)))
            .collect();
        chart.draw_series(LineSeries::new(
            pts.iter().copied(),
            RGBColor(150, 150, 150).stroke_width(1),
        ))?;
        chart.draw_series(axis.xs.iter().zip(&ys).zip(&self.f.cells).filter_map(
            |((x, y), c)| {
                let colour = match outcome(c) {
                    CellOutcome::Completed { .. } => RGBColor(0, 109, 44),
                    other => cell_colour(&other),
                };
                y.map(|y| Circle::new((*x, y), 4, colour.filled()))
            },
        ))?;
        Ok(())
    }
}

impl Painter for Line1d<'_> {
    fn name(&self) -> String {
        "sweep".into()
    }
    fn size(&self) -> (u32, u32) {
        (900, 860)
    }
    fn series(&self) -> Vec<String> {
        vec!["outcome".into(), "min |S|".into(), "max |τ|".into()]
    }
    fn paint<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<(), DB> {
        root.fill(&WHITE)?;
        let done = self.f.cells.iter().filter(|c| c.completed).count();
        let area = title_block(
            root,
            &self.f.title,
            &format!(
                "{done} of {} runs completed; failed runs in the colour of their stop",
                self.f.cells.len()
            ),
        )?;
        let (body, legend) = area.split_vertically(area.dim_in_pixel().1 as i32 - 50);
        let panels = body.split_evenly((3, 1));
        let axis = self.x_axis();
        let series: [(&str, Metric); 3] = [
            ("outcome (1: completed)", |c| {
                Some(if c.completed { 1.0 } else { 0.0 })
            }),
            ("min |S|", |c| c.s_min_abs),
            ("max |τ| (N·m)", |c| c.tau_max_abs_nm),
        ];
        for (panel, (desc, value)) in panels.iter().zip(series.iter()) {
            self.panel(panel, &axis, desc, *value)?;
        }
        let mut keys = vec![(Key::Patch(RGBColor(0, 109, 44)), "completed".to_string())];
        keys.extend(failure_keys());
        legend_strip(&legend, &keys, 5)?;
        Ok(())
    }
}

const CELL_MIN: i32 = 14;
const LEFT: i32 = 150;
const TOP: i32 = 20;
const BOTTOM: i32 = 90;

struct Heat2d<'a> {
    f: &'a SweepFigure,
}

impl Heat2d<'_> {
    /// Cell width and height, pixels: the map fills about 640 × 480 px, cells at least 14 px.
    fn cell(&self) -> (i32, i32) {
        let (nx, ny) = (
            self.f.axes[1].labels.len() as i32,
            self.f.axes[0].labels.len() as i32,
        );
        ((640 / nx).max(CELL_MIN), (480 / ny).max(CELL_MIN))
    }
}

impl Painter for Heat2d<'_> {
    fn name(&self) -> String {
        "sweep".into()
    }
    fn size(&self) -> (u32, u32) {
        let (cw, ch) = self.cell();
        let (nx, ny) = (
            self.f.axes[1].labels.len() as i32,
            self.f.axes[0].labels.len() as i32,
        );
        let w = (LEFT + nx * cw + 40).max(760);
        let h = 54 + TOP + ny * ch + BOTTOM + 50;
        (w as u32, h as u32)
    }
    fn series(&self) -> Vec<String> {
        vec!["min |S|".into(), "failed".into()]
    }
    fn paint<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<(), DB> {
        root.fill(&WHITE)?;
        let (ya, xa) = (&self.f.axes[0], &self.f.axes[1]);
        let top = self
            .f
            .cells
            .iter()
            .filter(|c| c.completed)
            .filter_map(|c| c.s_min_abs)
            .filter(|v| v.is_finite())
            .fold(0.0, f64::max);
        let area = title_block(
            root,
            &self.f.title,
            &format!(
                "min |S| of each completed run (light: 0, dark: {top:.3}); failed runs in the colour of their stop"
            ),
        )?;
        let (cw, ch) = self.cell();
        let nx = xa.labels.len();
        let centre = Pos::new(HPos::Center, VPos::Top);
        let right = Pos::new(HPos::Right, VPos::Center);
        for (i, cell) in self.f.cells.iter().enumerate() {
            let (r, c) = (i / nx, i % nx);
            let (x, y) = (LEFT + c as i32 * cw, TOP + r as i32 * ch);
            let colour = match outcome(cell) {
                CellOutcome::Completed { .. } => {
                    let s = cell.s_min_abs.unwrap_or(0.0);
                    ramp(if top > 0.0 { s / top } else { 1.0 })
                }
                other => cell_colour(&other),
            };
            area.draw(&Rectangle::new(
                [(x, y), (x + cw - 1, y + ch - 1)],
                colour.filled(),
            ))?;
        }
        let ny = ya.labels.len();
        // Label every k-th value so that labels do not overlap.
        let every = |px: i32, need: i32| ((need + px - 1) / px.max(1)).max(1) as usize;
        let ky = every(ch, 14);
        for (r, lab) in ya.labels.iter().enumerate().step_by(ky) {
            area.draw(&Text::new(
                lab.clone(),
                (LEFT - 6, TOP + r as i32 * ch + ch / 2),
                font(12).pos(right),
            ))?;
        }
        let kx = every(cw, 48);
        for (c, lab) in xa.labels.iter().enumerate().step_by(kx) {
            area.draw(&Text::new(
                lab.clone(),
                (LEFT + c as i32 * cw + cw / 2, TOP + ny as i32 * ch + 4),
                font(12).pos(centre),
            ))?;
        }
        let y_bottom = TOP + ny as i32 * ch;
        area.draw(&Text::new(
            xa.key.clone(),
            (LEFT + nx as i32 * cw / 2, y_bottom + 24),
            font(14).pos(centre),
        ))?;
        area.draw(&Text::new(
            ya.key.clone(),
            (8, TOP - 16),
            font(14).pos(Pos::new(HPos::Left, VPos::Top)),
        ))?;
        let (_, legend) = area.split_vertically(y_bottom + 50);
        let mut keys = vec![
            (Key::Patch(ramp(1.0)), format!("min |S| = {top:.3}")),
            (Key::Patch(ramp(0.0)), "min |S| → 0".to_string()),
        ];
        keys.extend(failure_keys());
        legend_strip(&legend, &keys, 3)?;
        Ok(())
    }
}

/// Writes the figure of a sweep as `dir/sweep.svg` / `.png`: for one key the outcome, min
/// |S| and max |τ| against its value; for two keys the heat map of min |S| (rows: the first
/// key, columns: the second) with failed cells coloured by stop reason. A grid of three or
/// more keys has no figure (an empty list).
///
/// # Errors
/// [`PlotError::OutOfRange`] when the cells do not match the axes; I/O, drawing and encoding
/// errors.
pub fn write_sweep_figures(
    dir: &Path,
    figure: &SweepFigure,
    formats: Formats,
) -> Result<Vec<FigureFile>, PlotError> {
    figure.validate()?;
    Ok(match figure.axes.len() {
        1 => vec![render(&Line1d { f: figure }, dir, formats)?],
        2 => vec![render(&Heat2d { f: figure }, dir, formats)?],
        _ => Vec::new(),
    })
}
