//! The atlas figures: S(x, y) at one α and mode, the eight modes side by side, and |S| over
//! (path position, α).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::PlotError;
use crate::colour::{self, AbsBands, SBands};
use crate::data::RunData;
use crate::figures::{
    PathMapFigure, RunContext, Trace, alpha_range_of, check_count, draw_s_map, map_series,
    xy_chart, xy_plot_aspect,
};
use crate::render::{
    DrawResult, FigureFile, Formats, Painter, colour_bar_s, font, legend_line, line, render,
    title_block,
};
use rrr3_analysis::{CorridorGrid, PathMapDegrees, PathMapSpec, SnapshotMap};
use rrr3_geometry::WorkingMode;

/// Width/height of the map of [`write_atlas_xy`] (the 800 × 650 figure less its 54 px title
/// and 95 px colour bar): give `rrr3_analysis::snapshot_map` a region of this shape
/// (`Region::with_aspect`), so that the grid fills the plotting area.
pub const ATLAS_XY_ASPECT: f64 = xy_plot_aspect((800 - 95, 650 - 54), 60);

/// Width/height of each of the eight panels of [`write_atlas_modes`] (a 4 × 2 split of the
/// 1500 × 820 figure less its title, colour bar and panel titles).
pub const ATLAS_MODES_ASPECT: f64 = xy_plot_aspect(((1500 - 95) / 4, (820 - 54) / 2 - 24), 50);

/// A run drawn on a path map ([`write_atlas_path`], [`write_corridor_figure`]): its records
/// and the distance along the path of each (`rrr3_analysis::path_distances_at` of the
/// records' instants).
#[derive(Debug, Clone, Copy)]
pub struct PathTrace<'a> {
    /// The run.
    pub run: &'a RunData,
    /// `distance_m[k]`: the distance along the path of record `k`, metres.
    pub distance_m: &'a [f64],
}

impl<'a> PathTrace<'a> {
    /// The trace, drawn at `idx`, after checking one distance per record.
    fn with(&self, idx: &'a [usize], what: &'static str) -> Result<Trace<'a>, PlotError> {
        check_count(what, self.run.records.len(), self.distance_m.len())?;
        Ok(Trace {
            run: self.run,
            idx,
            distance_m: self.distance_m,
        })
    }
}

fn mode_tag(mode: WorkingMode) -> String {
    mode.to_string().replace('+', "p").replace('-', "m")
}

fn angle_tag(alpha: f64) -> String {
    format!("{:.1}deg", alpha.to_degrees()).replace('-', "m")
}

struct XyFigure<'a> {
    ctx: RunContext<'a>,
    map: &'a SnapshotMap,
    bands: SBands,
    desired: &'a [(f64, f64)],
}

impl Painter for XyFigure<'_> {
    fn name(&self) -> String {
        format!(
            "atlas_xy_{}_{}",
            angle_tag(self.map.alpha_rad),
            mode_tag(self.map.mode)
        )
    }
    fn size(&self) -> (u32, u32) {
        (800, 650)
    }
    fn series(&self) -> Vec<String> {
        let mut v = map_series(
            self.map.grid.values.iter().any(|v| v.is_none()),
            self.map.zero.is_empty(),
        );
        v.push("the path of the scenario".into());
        v
    }
    fn paint<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<(), DB> {
        root.fill(&WHITE)?;
        let area = title_block(
            root,
            &format!(
                "Singularity atlas: S(x, y) at α = {:.4} rad ({:.1}°), mode {} — {}",
                self.map.alpha_rad,
                self.map.alpha_rad.to_degrees(),
                self.map.mode,
                self.ctx.scenario_name
            ),
            &format!(
                "centroid positions; reachable: {:.0} % of the view; grid {}×{}",
                100.0 * self.map.grid.reachable_fraction(),
                self.map.grid.nx,
                self.map.grid.ny
            ),
        )?;
        let (main, bar) = area.split_horizontally(area.dim_in_pixel().0 - 95);
        let (mut chart, _) = xy_chart(&main, self.map.grid.region, 60)?;
        draw_s_map(&mut chart, &self.map.grid, &self.map.zero, &self.bands)?;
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

/// (a) S(x, y) at one α in one working mode (`map`, from `rrr3_analysis::snapshot_map`
/// over a region of shape [`ATLAS_XY_ASPECT`]), with the S = 0 curves, the unreachable
/// region and the scenario's path (`path`, e.g. `rrr3_analysis::path_polyline` of
/// [`PATH_SAMPLES`](crate::PATH_SAMPLES) points). Written as
/// `dir/atlas_xy_<α>deg_<mode>.*`.
///
/// # Errors
/// I/O, drawing and encoding errors.
pub fn write_atlas_xy(
    dir: &Path,
    ctx: &RunContext<'_>,
    map: &SnapshotMap,
    path: &[(f64, f64)],
    formats: Formats,
) -> Result<FigureFile, PlotError> {
    let fig = XyFigure {
        ctx: *ctx,
        map,
        bands: SBands::for_max(map.grid.max_abs()),
        desired: path,
    };
    render(&fig, dir, formats)
}

struct ModesFigure<'a> {
    ctx: RunContext<'a>,
    alpha: f64,
    panels: &'a [SnapshotMap],
    bands: SBands,
    desired: &'a [(f64, f64)],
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
            .map(|p| format!("mode {}", p.mode))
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
        for (map, panel) in self.panels.iter().zip(main.split_evenly((2, 4)).iter()) {
            let (mode, grid, zero) = (map.mode, &map.grid, &map.zero);
            let mark = if mode == self.ctx.mode {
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

/// (b) S(x, y) at one α in the working modes side by side on one colour scale: `maps`, one
/// per panel, from `rrr3_analysis::mode_maps` over a region of shape
/// [`ATLAS_MODES_ASPECT`], with the scenario's path (`path`). Written as
/// `dir/atlas_modes_<α>deg.*`, α that of the first map.
///
/// # Errors
/// [`PlotError::OutOfRange`] for no maps or more than eight; I/O, drawing and encoding
/// errors.
pub fn write_atlas_modes(
    dir: &Path,
    ctx: &RunContext<'_>,
    maps: &[SnapshotMap],
    path: &[(f64, f64)],
    formats: Formats,
) -> Result<FigureFile, PlotError> {
    let Some(first) = maps.first().filter(|_| maps.len() <= 8) else {
        return Err(PlotError::OutOfRange {
            what: "mode panels",
            value: maps.len() as f64,
            allowed: "1 ..= 8 maps",
        });
    };
    let max = maps.iter().map(|p| p.grid.max_abs()).fold(0.0, f64::max);
    let fig = ModesFigure {
        ctx: *ctx,
        alpha: first.alpha_rad,
        panels: maps,
        bands: SBands::for_max(max),
        desired: path,
    };
    render(&fig, dir, formats)
}

/// What [`write_atlas_path`] draws, for `rrr3_analysis::path_map_degrees`: `resolution`
/// nodes along the path and along α, over α ∈ [−180°, 180°] widened to every α of `run`
/// and `baseline` (without a run: [−π, π]).
pub fn atlas_path_map_spec(
    run: Option<&RunData>,
    baseline: Option<&RunData>,
    resolution: usize,
) -> PathMapSpec {
    PathMapSpec {
        n_path: resolution,
        n_alpha: resolution,
        alpha_range_rad: match run {
            Some(r) => alpha_range_of(std::iter::once(r).chain(baseline)),
            None => (-std::f64::consts::PI, std::f64::consts::PI),
        },
    }
}

/// (c) |S| over (distance along the scenario's path, α) — `map`, from
/// `rrr3_analysis::path_map_degrees` of [`atlas_path_map_spec`] — with the S = 0 curves,
/// the start orientation held fixed, and the α a run (and its baseline) took on top, if
/// given (a baseline is drawn only beside a run). Written as `dir/atlas_path_alpha.*`.
///
/// # Errors
/// [`PlotError::MapsDoNotMatch`] for a trace without one distance per record; I/O, drawing
/// and encoding errors.
pub fn write_atlas_path(
    dir: &Path,
    ctx: &RunContext<'_>,
    map: &PathMapDegrees,
    run: Option<PathTrace<'_>>,
    baseline: Option<PathTrace<'_>>,
    formats: Formats,
) -> Result<FigureFile, PlotError> {
    let idx = run.map(|r| r.run.decimated(3000));
    let bidx = baseline.map(|r| r.run.decimated(3000));
    let trace = match (run, idx.as_deref()) {
        (Some(t), Some(i)) => Some(t.with(i, "run distances along the path")?),
        _ => None,
    };
    let base = match (trace, baseline, bidx.as_deref()) {
        (Some(_), Some(t), Some(i)) => Some(t.with(i, "baseline distances along the path")?),
        _ => None,
    };
    let fig = PathMapFigure {
        ctx: *ctx,
        map,
        bands: AbsBands::for_max(map.grid_deg.max_abs()),
        name: "atlas_path_alpha".into(),
        run: trace,
        base,
        corridor: None,
    };
    render(&fig, dir, formats)
}

/// What [`write_corridor_figure`] draws, for `rrr3_analysis::path_map_degrees`: the
/// corridor's path samples (at most 400) by 360 orientations, over α ∈ [−180°, 180°]
/// widened to 10° beyond the corridor's profile, its bottleneck and every α of `run`.
pub fn corridor_map_spec(corridor: &CorridorGrid, run: Option<&RunData>) -> PathMapSpec {
    let mut lo = -180f64;
    let mut hi = 180f64;
    let run_alphas = run
        .iter()
        .flat_map(|r| r.records.iter().map(|x| x.config.alpha));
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
    PathMapSpec {
        n_path: corridor.grid[0].min(400),
        n_alpha: 360,
        alpha_range_rad: (lo.to_radians(), hi.to_radians()),
    }
}

/// The corridor figure: `|S|` over (distance along the path, α) — `map`, from
/// `rrr3_analysis::path_map_degrees` of [`corridor_map_spec`] — with the corridor's best
/// profile, its bottleneck (or, without a corridor, where the path is blocked), the start
/// orientation held fixed, and the α a run took (if given). Written as `dir/<name>.*`.
///
/// # Errors
/// [`PlotError::MapsDoNotMatch`] for a trace without one distance per record; I/O, drawing
/// and encoding errors.
pub fn write_corridor_figure(
    dir: &Path,
    name: &str,
    ctx: &RunContext<'_>,
    corridor: &CorridorGrid,
    map: &PathMapDegrees,
    run: Option<PathTrace<'_>>,
    formats: Formats,
) -> Result<FigureFile, PlotError> {
    let idx = run.map(|r| r.run.decimated(3000));
    let trace = match (run, idx.as_deref()) {
        (Some(t), Some(i)) => Some(t.with(i, "run distances along the path")?),
        _ => None,
    };
    let fig = PathMapFigure {
        ctx: *ctx,
        map,
        bands: AbsBands::for_max(map.grid_deg.max_abs()),
        name: name.to_string(),
        run: trace,
        base: None,
        corridor: Some(corridor),
    };
    render(&fig, dir, formats)
}

/// One panel of [`write_corridor_pair`]: a corridor and its `|S|` map (as for
/// [`write_corridor_figure`]); `ctx.scenario_name` titles the panel.
#[derive(Debug, Clone, Copy)]
pub struct CorridorPanel<'a> {
    /// The panel's scenario (its name is the panel's title).
    pub ctx: RunContext<'a>,
    /// The corridor drawn on the map.
    pub corridor: &'a CorridorGrid,
    /// `|S|` over (distance along the path, α).
    pub map: &'a PathMapDegrees,
}

/// Two corridor figures side by side, on one colour scale (the larger of the two maps'
/// maxima), e.g. a baseline design and the best one.
struct CorridorPair<'a> {
    name: String,
    panels: [PathMapFigure<'a>; 2],
}

impl Painter for CorridorPair<'_> {
    fn name(&self) -> String {
        self.name.clone()
    }
    fn size(&self) -> (u32, u32) {
        let (w, h) = self.panels[0].size();
        (2 * w, h)
    }
    fn series(&self) -> Vec<String> {
        self.panels.iter().flat_map(Painter::series).collect()
    }
    fn paint<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<(), DB> {
        root.fill(&WHITE)?;
        let (left, right) = root.split_horizontally(root.dim_in_pixel().0 / 2);
        self.panels[0].paint(&left)?;
        self.panels[1].paint(&right)
    }
}

/// The corridor figures of `left` and `right` side by side, on one colour scale, written as
/// `dir/<name>.*`.
///
/// # Errors
/// I/O, drawing and encoding errors.
pub fn write_corridor_pair<'a>(
    dir: &Path,
    name: &str,
    left: CorridorPanel<'a>,
    right: CorridorPanel<'a>,
    formats: Formats,
) -> Result<FigureFile, PlotError> {
    let max = left
        .map
        .grid_deg
        .max_abs()
        .max(right.map.grid_deg.max_abs());
    let panel = |p: CorridorPanel<'a>| PathMapFigure {
        ctx: p.ctx,
        map: p.map,
        bands: AbsBands::for_max(max),
        name: name.to_string(),
        run: None,
        base: None,
        corridor: Some(p.corridor),
    };
    let fig = CorridorPair {
        name: name.to_string(),
        panels: [panel(left), panel(right)],
    };
    render(&fig, dir, formats)
}
