//! The success matrix of a study: one row per scenario, one column per controller (and
//! gain), each cell coloured by how the run ended.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::PlotError;
use crate::render::{DrawResult, FigureFile, Formats, Painter, font, render, title_block};

/// How one run of a study ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CellOutcome {
    /// Completed; `quality` = min |S| of the run over the corridor margin m* (clamped to
    /// [0, 1] for the colour; `None` when m* is 0).
    Completed {
        /// `min |S| / m*`.
        quality: Option<f64>,
    },
    /// Stopped at a type-II singularity.
    Singular,
    /// Stopped at a type-I singularity (a leg straightened).
    TypeI,
    /// The planned controller found no corridor.
    NoCorridor,
    /// Any other stop.
    OtherFailure,
    /// Not run (the controller does not use this column's gain).
    NotRun,
}

/// A column group of the matrix: a controller and the labels of its columns (gains).
#[derive(Debug, Clone, PartialEq)]
pub struct ColumnGroup {
    /// The controller's name.
    pub name: String,
    /// One label per column (e.g. the k values), or one empty label for a single column.
    pub columns: Vec<String>,
}

/// A study's outcome grid.
#[derive(Debug, Clone, PartialEq)]
pub struct SuccessMatrix {
    /// Figure title.
    pub title: String,
    /// Row labels (scenarios).
    pub rows: Vec<String>,
    /// Column groups, left to right.
    pub groups: Vec<ColumnGroup>,
    /// `cells[row][column]`, columns counted across all groups.
    pub cells: Vec<Vec<CellOutcome>>,
}

const CELL_W: i32 = 17;
const CELL_H: i32 = 20;
const ROW_LABEL_W: i32 = 190;
const GROUP_GAP: i32 = 8;
const SINGLE_W: i32 = 70;
const HEADER_H: i32 = 56;
const LEGEND_H: i32 = 70;

impl SuccessMatrix {
    fn n_columns(&self) -> usize {
        self.groups.iter().map(|g| g.columns.len()).sum()
    }

    fn validate(&self) -> Result<(), PlotError> {
        let n = self.n_columns();
        if self.rows.is_empty() || n == 0 || self.cells.len() != self.rows.len() {
            return Err(PlotError::OutOfRange {
                what: "success matrix rows",
                value: self.cells.len() as f64,
                allowed: "one row of cells per row label, at least one row and column",
            });
        }
        if let Some(r) = self.cells.iter().find(|r| r.len() != n) {
            return Err(PlotError::OutOfRange {
                what: "success matrix columns",
                value: r.len() as f64,
                allowed: "one cell per column of every group",
            });
        }
        Ok(())
    }

    /// Width of the columns of group `g`: a group of one column is wide enough for its name.
    fn width_of(&self, g: usize) -> i32 {
        if self.groups[g].columns.len() == 1 {
            SINGLE_W
        } else {
            CELL_W
        }
    }

    /// x of the left edge of column `c` (counted across groups) and its width.
    fn column_x(&self, c: usize) -> (i32, i32) {
        let mut seen = 0;
        let mut x = ROW_LABEL_W;
        for (g, grp) in self.groups.iter().enumerate() {
            let w = self.width_of(g);
            if c < seen + grp.columns.len() {
                return (x + (c - seen) as i32 * w, w);
            }
            seen += grp.columns.len();
            x += grp.columns.len() as i32 * w + GROUP_GAP;
        }
        (x, CELL_W)
    }
}

/// The colour of a cell.
pub(crate) fn cell_colour(c: &CellOutcome) -> RGBColor {
    match c {
        CellOutcome::Completed { quality } => {
            // light green (min |S| far below m*) to dark green (at m*)
            let q = quality.unwrap_or(1.0).clamp(0.0, 1.0);
            let mix = |a: u8, b: u8| (a as f64 + (b as f64 - a as f64) * q).round() as u8;
            RGBColor(mix(199, 0), mix(233, 109), mix(192, 44))
        }
        CellOutcome::Singular => RGBColor(215, 48, 39),
        CellOutcome::TypeI => RGBColor(253, 174, 97),
        CellOutcome::NoCorridor => RGBColor(69, 117, 180),
        CellOutcome::OtherFailure => RGBColor(120, 120, 120),
        CellOutcome::NotRun => RGBColor(255, 255, 255),
    }
}

struct MatrixFigure<'a> {
    m: &'a SuccessMatrix,
    name: String,
}

impl Painter for MatrixFigure<'_> {
    fn name(&self) -> String {
        self.name.clone()
    }
    fn size(&self) -> (u32, u32) {
        let w = self.m.column_x(self.m.n_columns()).0 + 20;
        let h = 54 + HEADER_H + self.m.rows.len() as i32 * CELL_H + LEGEND_H;
        (w.max(760) as u32, h as u32)
    }
    fn series(&self) -> Vec<String> {
        self.m.groups.iter().map(|g| g.name.clone()).collect()
    }
    fn paint<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<(), DB> {
        root.fill(&WHITE)?;
        let area = title_block(
            root,
            &self.m.title,
            "each cell is one run; column groups are controllers, columns their gain k (N·m)",
        )?;
        self.draw_header(&area)?;
        self.draw_cells(&area)?;
        self.draw_legend(&area)
    }
}

impl MatrixFigure<'_> {
    /// Group headers and column labels.
    fn draw_header<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult<(), DB> {
        let centre = Pos::new(HPos::Center, VPos::Center);
        let mut c0 = 0;
        for grp in &self.m.groups {
            let x0 = self.m.column_x(c0).0;
            let (xl, wl) = self.m.column_x(c0 + grp.columns.len() - 1);
            let x1 = xl + wl;
            area.draw(&Text::new(
                grp.name.clone(),
                ((x0 + x1) / 2, 12),
                font(13).pos(centre),
            ))?;
            area.draw(&PathElement::new(
                vec![(x0, 22), (x1 - 1, 22)],
                BLACK.stroke_width(1),
            ))?;
            for (k, lab) in grp.columns.iter().enumerate() {
                let (xc, wc) = self.m.column_x(c0 + k);
                let x = xc + wc / 2;
                // Column labels stacked in two lines to fit narrow cells.
                let y = if k % 2 == 0 { 33 } else { 46 };
                area.draw(&Text::new(lab.clone(), (x, y), font(10).pos(centre)))?;
            }
            c0 += grp.columns.len();
        }
        Ok(())
    }

    /// The row labels and the cells.
    fn draw_cells<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult<(), DB> {
        let right = Pos::new(HPos::Right, VPos::Center);
        for (r, (label, row)) in self.m.rows.iter().zip(&self.m.cells).enumerate() {
            let y = HEADER_H + r as i32 * CELL_H;
            area.draw(&Text::new(
                label.clone(),
                (ROW_LABEL_W - 8, y + CELL_H / 2),
                font(12).pos(right),
            ))?;
            for (c, cell) in row.iter().enumerate() {
                let (x, w) = self.m.column_x(c);
                area.draw(&Rectangle::new(
                    [(x, y), (x + w - 1, y + CELL_H - 1)],
                    cell_colour(cell).filled(),
                ))?;
                if matches!(cell, CellOutcome::NotRun) {
                    area.draw(&Rectangle::new(
                        [(x, y), (x + w - 1, y + CELL_H - 1)],
                        RGBColor(220, 220, 220).stroke_width(1),
                    ))?;
                }
            }
        }
        Ok(())
    }

    /// The outcomes' colours, in two rows of three below the cells.
    fn draw_legend<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult<(), DB> {
        let y = HEADER_H + self.m.rows.len() as i32 * CELL_H + 14;
        let items = [
            (
                CellOutcome::Completed { quality: Some(1.0) },
                "completed, min |S| = m*",
            ),
            (
                CellOutcome::Completed { quality: Some(0.0) },
                "completed, min |S| ≪ m*",
            ),
            (CellOutcome::Singular, "type-II singularity"),
            (CellOutcome::TypeI, "type-I singularity"),
            (CellOutcome::NoCorridor, "no corridor"),
            (CellOutcome::OtherFailure, "other stop"),
        ];
        for (k, (cell, text)) in items.iter().enumerate() {
            let x = 20 + (k % 3) as i32 * 250;
            let yy = y + (k / 3) as i32 * 22;
            area.draw(&Rectangle::new(
                [(x, yy), (x + 22, yy + 14)],
                cell_colour(cell).filled(),
            ))?;
            area.draw(&Text::new(text.to_string(), (x + 30, yy), font(13)))?;
        }
        Ok(())
    }
}

/// Writes the success matrix as `dir/<name>.svg` / `.png`.
///
/// # Errors
/// [`PlotError::OutOfRange`] for a ragged matrix; I/O, drawing and encoding errors.
pub fn write_success_matrix(
    dir: &Path,
    name: &str,
    matrix: &SuccessMatrix,
    formats: Formats,
) -> Result<FigureFile, PlotError> {
    matrix.validate()?;
    render(
        &MatrixFigure {
            m: matrix,
            name: name.to_string(),
        },
        dir,
        formats,
    )
}
