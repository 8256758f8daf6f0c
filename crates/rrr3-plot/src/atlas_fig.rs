//! The atlas figures: S(x, y) at one α and mode, the eight modes side by side, and |S| over
//! (path position, α).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::PlotError;
use crate::colour::{self, SBands};
use crate::data::RunData;
use crate::figures::{PathMapFigure, RunContext, draw_s_map, xy_chart, xy_plot_aspect};
use crate::render::{
    DrawResult, FigureFile, Formats, Painter, colour_bar_s, font, legend_line, line, render,
    title_block,
};
use rrr3_analysis::{CorridorGrid, Grid, Polyline, Region, atlas_grid, contours, path_points};
use rrr3_geometry::WorkingMode;

/// Options of the atlas figures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AtlasOptions {
    /// The orientation α of the S(x, y) maps, radians.
    pub alpha_rad: f64,
    /// Grid nodes per side.
    pub resolution: usize,
    /// The region of the S(x, y) maps; `None`: [`Region::workspace`].
    pub region: Option<Region>,
    /// File formats.
    pub formats: Formats,
}

fn mode_tag(mode: WorkingMode) -> String {
    mode.to_string().replace('+', "p").replace('-', "m")
}

fn angle_tag(alpha: f64) -> String {
    format!("{:.1}deg", alpha.to_degrees()).replace('-', "m")
}

struct XyFigure<'a> {
    ctx: RunContext<'a>,
    alpha: f64,
    grid: Grid,
    zero: Vec<Vec<(f64, f64)>>,
    bands: SBands,
    desired: Vec<(f64, f64)>,
}

impl Painter for XyFigure<'_> {
    fn name(&self) -> String {
        format!(
            "atlas_xy_{}_{}",
            angle_tag(self.alpha),
            mode_tag(self.ctx.mode)
        )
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
        v.push("the path of the scenario".into());
        v
    }
    fn paint<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<(), DB> {
        root.fill(&WHITE)?;
        let area = title_block(
            root,
            &format!(
                "Singularity atlas: S(x, y) at α = {:.4} rad ({:.1}°), mode {} — {}",
                self.alpha,
                self.alpha.to_degrees(),
                self.ctx.mode,
                self.ctx.scenario_name
            ),
            &format!(
                "centroid positions; reachable: {:.0} % of the view; grid {}×{}",
                100.0 * self.grid.reachable_fraction(),
                self.grid.nx,
                self.grid.ny
            ),
        )?;
        let (main, bar) = area.split_horizontally(area.dim_in_pixel().0 - 95);
        let (mut chart, _) = xy_chart(&main, self.grid.region, 60)?;
        draw_s_map(&mut chart, &self.grid, &self.zero, &self.bands)?;
        let s = self.series();
        let ds = line(colour::DESIRED, 2);
        chart
            .draw_series(DashedLineSeries::new(
                self.desired.iter().copied(),
                8,
                4,
                ds,
            ))?
            .label(s.last().map_or("", |v| v.as_str()))
            .legend(legend_line(ds));
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(150, 150, 150))
            .label_font(font(13))
            .draw()?;
        colour_bar_s(&bar, &self.bands, "S")
    }
}

/// (a) S(x, y) at one α in the scenario's working mode, with the S = 0 curves, the
/// unreachable region and the scenario's path.
///
/// # Errors
/// As [`rrr3_analysis::atlas_grid`]; I/O, drawing and encoding errors.
pub fn write_atlas_xy(
    dir: &Path,
    ctx: &RunContext<'_>,
    opts: &AtlasOptions,
) -> Result<FigureFile, PlotError> {
    opts.region.as_ref().map_or(Ok(()), Region::validate)?;
    let region = opts
        .region
        .unwrap_or_else(|| Region::workspace(ctx.manipulator))
        .with_aspect(xy_plot_aspect((800 - 95, 650 - 54), 60));
    let grid = atlas_grid(
        ctx.manipulator,
        ctx.mode,
        opts.alpha_rad,
        region,
        opts.resolution,
        opts.resolution,
    )?;
    let zero = contours(&grid, 0.0);
    let bands = SBands::for_max(grid.max_abs());
    let desired = path_points(ctx.reference, 720)
        .iter()
        .map(|p| (p.xy[0], p.xy[1]))
        .collect();
    let fig = XyFigure {
        ctx: *ctx,
        alpha: opts.alpha_rad,
        grid,
        zero,
        bands,
        desired,
    };
    render(&fig, dir, opts.formats)
}

/// One working mode's grid and S = 0 curves.
type ModePanel = (WorkingMode, Grid, Vec<Polyline>);

struct ModesFigure<'a> {
    ctx: RunContext<'a>,
    alpha: f64,
    panels: Vec<ModePanel>,
    bands: SBands,
    desired: Vec<(f64, f64)>,
}

impl Painter for ModesFigure<'_> {
    fn name(&self) -> String {
        format!("atlas_modes_{}", angle_tag(self.alpha))
    }
    fn size(&self) -> (u32, u32) {
        (1500, 820)
    }
    fn series(&self) -> Vec<String> {
        self.panels
            .iter()
            .map(|(m, _, _)| format!("mode {m}"))
            .collect()
    }
    fn paint<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<(), DB> {
        root.fill(&WHITE)?;
        let area = title_block(
            root,
            &format!(
                "S(x, y) in all eight working modes at α = {:.4} rad ({:.1}°) — {}",
                self.alpha,
                self.alpha.to_degrees(),
                self.ctx.scenario_name
            ),
            &format!(
                "black: S = 0 · grey: unreachable · dashed blue: the scenario's path · the scenario's mode is {}",
                self.ctx.mode
            ),
        )?;
        let (main, bar) = area.split_horizontally(area.dim_in_pixel().0 - 95);
        for ((mode, grid, zero), panel) in self.panels.iter().zip(main.split_evenly((2, 4)).iter())
        {
            let mark = if *mode == self.ctx.mode {
                " (scenario)"
            } else {
                ""
            };
            let (title, rest) = panel.split_vertically(24);
            let (w, _) = title.dim_in_pixel();
            title.draw(&Text::new(
                format!("mode {mode}{mark}"),
                (w as i32 / 2, 4),
                font(16).pos(plotters::style::text_anchor::Pos::new(
                    plotters::style::text_anchor::HPos::Center,
                    plotters::style::text_anchor::VPos::Top,
                )),
            ))?;
            let (mut chart, _) = xy_chart(&rest, grid.region, 50)?;
            crate::render::draw_field(
                &mut chart,
                grid,
                |v| self.bands.band(v),
                |b| self.bands.colour(b),
                None,
            )?;
            for l in zero {
                chart.draw_series(std::iter::once(PathElement::new(
                    l.clone(),
                    line(colour::ZERO_CURVE, 2),
                )))?;
            }
            chart.draw_series(DashedLineSeries::new(
                self.desired.iter().copied(),
                6,
                3,
                line(colour::DESIRED, 2),
            ))?;
        }
        colour_bar_s(&bar, &self.bands, "S")
    }
}

/// (b) S(x, y) at one α in all eight working modes side by side (one colour scale).
///
/// # Errors
/// As [`write_atlas_xy`].
pub fn write_atlas_modes(
    dir: &Path,
    ctx: &RunContext<'_>,
    opts: &AtlasOptions,
) -> Result<FigureFile, PlotError> {
    opts.region.as_ref().map_or(Ok(()), Region::validate)?;
    let panel = ((1500 - 95) / 4, (820 - 54) / 2 - 24);
    let region = opts
        .region
        .unwrap_or_else(|| Region::workspace(ctx.manipulator))
        .with_aspect(xy_plot_aspect(panel, 50));
    let mut panels = Vec::with_capacity(8);
    for mode in WorkingMode::all() {
        let g = atlas_grid(
            ctx.manipulator,
            mode,
            opts.alpha_rad,
            region,
            opts.resolution,
            opts.resolution,
        )?;
        let z = contours(&g, 0.0);
        panels.push((mode, g, z));
    }
    let max = panels.iter().map(|p| p.1.max_abs()).fold(0.0, f64::max);
    let desired = path_points(ctx.reference, 720)
        .iter()
        .map(|p| (p.xy[0], p.xy[1]))
        .collect();
    let fig = ModesFigure {
        ctx: *ctx,
        alpha: opts.alpha_rad,
        panels,
        bands: SBands::for_max(max),
        desired,
    };
    render(&fig, dir, opts.formats)
}

/// (c) |S| over (distance along the scenario's path, α ∈ [−180°, 180°]) with the S = 0
/// curves, the start orientation held fixed, and the α a run took (if given) on top.
/// `resolution` nodes along the path and along α.
///
/// # Errors
/// As [`rrr3_analysis::path_alpha_map`]; I/O, drawing and encoding errors.
pub fn write_atlas_path(
    dir: &Path,
    ctx: &RunContext<'_>,
    run: Option<&RunData>,
    baseline: Option<&RunData>,
    resolution: usize,
    formats: Formats,
) -> Result<FigureFile, PlotError> {
    let idx = run.map(|r| r.decimated(3000));
    let bidx = baseline.map(|r| r.decimated(3000));
    let base = baseline.zip(bidx.as_deref());
    let fig = match (run, idx.as_deref()) {
        (Some(run), Some(idx)) => {
            let mut f = PathMapFigure::new(ctx, run, idx, base, resolution, resolution)?;
            f.name = "atlas_path_alpha".into();
            f
        }
        _ => PathMapFigure::without_run(
            ctx,
            resolution,
            resolution,
            (-std::f64::consts::PI, std::f64::consts::PI),
        )?,
    };
    render(&fig, dir, formats)
}

/// The corridor figure: `|S|` over (distance along the path, α) with the corridor's best
/// profile, its bottleneck (or, without a corridor, where the path is blocked), the start
/// orientation held fixed, and the α a run took (if given). Written as `dir/<name>.*`.
///
/// # Errors
/// As [`rrr3_analysis::path_alpha_map`]; I/O, drawing and encoding errors.
pub fn write_corridor_figure(
    dir: &Path,
    name: &str,
    ctx: &RunContext<'_>,
    corridor: &CorridorGrid,
    run: Option<&RunData>,
    formats: Formats,
) -> Result<FigureFile, PlotError> {
    let idx = run.map(|r| r.decimated(3000));
    let mut fig = PathMapFigure::with_corridor(
        ctx,
        corridor,
        run.zip(idx.as_deref()),
        corridor.grid[0].min(400),
        360,
    )?;
    fig.name = name.to_string();
    render(&fig, dir, formats)
}
