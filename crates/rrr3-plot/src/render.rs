//! Drawing to SVG and PNG (and raw RGB for the GIF) through one painter per figure, and
//! the drawing pieces the figures share.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::PlotError;
use crate::colour::{self, AbsBands, SBands};
use crate::font::FAMILY;
use rrr3_analysis::Grid;

/// The result of one drawing call on backend `DB`.
pub(crate) type DrawResult<T, DB> =
    Result<T, DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// A 2-D chart with `f64` axes.
pub(crate) type Chart2<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Which files a figure is written as.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Formats {
    /// Write `<name>.svg`.
    pub svg: bool,
    /// Write `<name>.png`.
    pub png: bool,
}

impl Formats {
    /// Both SVG and PNG.
    pub const BOTH: Formats = Formats {
        svg: true,
        png: true,
    };
    /// PNG only (for committed docs).
    pub const PNG: Formats = Formats {
        svg: false,
        png: true,
    };
}

/// A written figure.
#[derive(Debug, Clone, PartialEq)]
pub struct FigureFile {
    /// File stem, e.g. `fig06_alpha`.
    pub name: String,
    /// The SVG file, if written.
    pub svg: Option<PathBuf>,
    /// The PNG file, if written.
    pub png: Option<PathBuf>,
    /// Size in pixels (both formats).
    pub size_px: (u32, u32),
    /// The legend labels of the data series drawn, in order.
    pub series: Vec<String>,
}

/// One figure: its name, size, series and how to draw it on any backend.
pub(crate) trait Painter {
    fn name(&self) -> String;
    fn size(&self) -> (u32, u32);
    fn series(&self) -> Vec<String>;
    fn paint<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<(), DB>;
}

fn draw_err(figure: &str, e: impl std::fmt::Display) -> PlotError {
    PlotError::Draw {
        figure: figure.to_string(),
        message: e.to_string(),
    }
}

/// Draws a painter into an RGB buffer (`3·w·h` bytes).
pub(crate) fn render_rgb<P: Painter>(p: &P) -> Result<Vec<u8>, PlotError> {
    crate::font::ensure()?;
    let (w, h) = p.size();
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let backend = crate::raster::Raster::new(
            BitMapBackend::with_buffer(&mut buf, (w, h)),
            crate::font::face()?,
        );
        let root = backend.into_drawing_area();
        p.paint(&root).map_err(|e| draw_err(&p.name(), e))?;
        root.present().map_err(|e| draw_err(&p.name(), e))?;
    }
    Ok(buf)
}

/// Encodes an RGB buffer as PNG.
pub(crate) fn write_png(path: &Path, rgb: &[u8], (w, h): (u32, u32)) -> Result<(), PlotError> {
    let f = std::fs::File::create(path).map_err(PlotError::io(path))?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(f), w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_compression(png::Compression::Fast);
    let mut writer = enc.write_header()?;
    writer.write_image_data(rgb)?;
    writer.finish()?;
    Ok(())
}

/// Draws a painter as SVG text.
pub(crate) fn render_svg<P: Painter>(p: &P) -> Result<String, PlotError> {
    crate::font::ensure()?;
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, p.size()).into_drawing_area();
        p.paint(&root).map_err(|e| draw_err(&p.name(), e))?;
        root.present().map_err(|e| draw_err(&p.name(), e))?;
    }
    Ok(s)
}

/// Writes a painter as `dir/<name>.svg` and/or `.png`.
pub(crate) fn render<P: Painter>(
    p: &P,
    dir: &Path,
    formats: Formats,
) -> Result<FigureFile, PlotError> {
    let name = p.name();
    let mut out = FigureFile {
        name: name.clone(),
        svg: None,
        png: None,
        size_px: p.size(),
        series: p.series(),
    };
    if formats.svg {
        let path = dir.join(format!("{name}.svg"));
        let text = render_svg(p)?;
        std::fs::write(&path, text).map_err(PlotError::io(&path))?;
        out.svg = Some(path);
    }
    if formats.png {
        let path = dir.join(format!("{name}.png"));
        let rgb = render_rgb(p)?;
        write_png(&path, &rgb, p.size())?;
        out.png = Some(path);
    }
    Ok(out)
}

/// A font of the bundled family.
pub(crate) fn font(size: u32) -> TextStyle<'static> {
    TextStyle::from((FAMILY, size))
}

/// Writes a title (and a smaller second line) at the top; returns the area below.
pub(crate) fn title_block<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    subtitle: &str,
) -> DrawResult<DrawingArea<DB, Shift>, DB> {
    let h = if subtitle.is_empty() { 34 } else { 54 };
    let (top, rest) = root.split_vertically(h);
    let w = top.dim_in_pixel().0 as i32;
    let centre = Pos::new(HPos::Center, VPos::Top);
    let red = title.contains("FAILED");
    let style = font(19)
        .pos(centre)
        .color(if red { &colour::RUN } else { &BLACK });
    top.draw(&Text::new(title.to_string(), (w / 2, 8), style))?;
    if !subtitle.is_empty() {
        top.draw(&Text::new(
            subtitle.to_string(),
            (w / 2, 33),
            font(14).pos(centre).color(&RGBColor(60, 60, 60)),
        ))?;
    }
    Ok(rest)
}

/// `(min, max)` of finite values padded by 5 % (`(−1, 1)` around a constant, `(0, 1)` if
/// there are none).
pub(crate) fn padded_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-12 * (1.0 + hi.abs()) {
        let d = if hi.abs() > 0.0 { 0.1 * hi.abs() } else { 1.0 };
        return (lo - d, hi + d);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

/// A line style.
pub(crate) fn line(c: RGBColor, width: u32) -> ShapeStyle {
    ShapeStyle {
        color: c.to_rgba(),
        filled: false,
        stroke_width: width,
    }
}

/// Legend marker: a short line.
pub(crate) fn legend_line(style: ShapeStyle) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style)
}

/// Draws a grid as filled cells (runs of equal band merged per row, so the SVG stays
/// small), the unreachable cells grey as their own labelled series.
pub(crate) fn draw_field<'c, DB: DrawingBackend + 'c>(
    chart: &mut Chart2<'c, DB>,
    grid: &Grid,
    band: impl Fn(f64) -> i32,
    colour: impl Fn(i32) -> RGBColor,
    unreachable_label: Option<&str>,
) -> DrawResult<(), DB> {
    let dx = (grid.region.x_max - grid.region.x_min) / (grid.nx - 1) as f64;
    let dy = (grid.region.y_max - grid.region.y_min) / (grid.ny - 1) as f64;
    let r = grid.region;
    let cell = |i0: usize, i1: usize, j: usize| {
        let x0 = (grid.x(i0) - 0.5 * dx).max(r.x_min);
        let x1 = (grid.x(i1) + 0.5 * dx).min(r.x_max);
        let y0 = (grid.y(j) - 0.5 * dy).max(r.y_min);
        let y1 = (grid.y(j) + 0.5 * dy).min(r.y_max);
        [(x0, y0), (x1, y1)]
    };
    let mut filled = Vec::new();
    let mut grey = Vec::new();
    for j in 0..grid.ny {
        let mut i = 0;
        while i < grid.nx {
            let key = grid.get(i, j).map(&band);
            let mut k = i;
            while k + 1 < grid.nx && grid.get(k + 1, j).map(&band) == key {
                k += 1;
            }
            match key {
                Some(b) => filled.push(Rectangle::new(cell(i, k, j), colour(b).filled())),
                None => grey.push(Rectangle::new(cell(i, k, j), colour::UNREACHABLE.filled())),
            }
            i = k + 1;
        }
    }
    chart.draw_series(filled)?;
    let any_grey = !grey.is_empty();
    let anno = chart.draw_series(grey)?;
    if let (Some(label), true) = (unreachable_label, any_grey) {
        anno.label(label).legend(|(x, y)| {
            Rectangle::new([(x, y - 6), (x + 20, y + 6)], colour::UNREACHABLE.filled())
        });
    }
    Ok(())
}

/// Draws contour polylines as one labelled series.
pub(crate) fn draw_polylines<'c, DB: DrawingBackend + 'c>(
    chart: &mut Chart2<'c, DB>,
    lines: &[Vec<(f64, f64)>],
    style: ShapeStyle,
    label: &str,
) -> DrawResult<(), DB> {
    let mut first = true;
    for l in lines {
        let anno = chart.draw_series(std::iter::once(PathElement::new(l.clone(), style)))?;
        if first {
            anno.label(label).legend(legend_line(style));
            first = false;
        }
    }
    if first {
        // No curve in view: keep the legend entry, drawn nowhere.
        chart
            .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())?
            .label(format!("{label} (none in view)"))
            .legend(legend_line(style));
    }
    Ok(())
}

/// A vertical colour bar for signed S.
pub(crate) fn colour_bar_s<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    bands: &SBands,
    caption: &str,
) -> DrawResult<(), DB> {
    let mut c = ChartBuilder::on(area)
        .margin_top(40)
        .margin_bottom(60)
        .margin_right(8)
        .caption(caption, font(15))
        .y_label_area_size(55)
        .build_cartesian_2d(0.0..1.0, -bands.limit..bands.limit)?;
    c.configure_mesh()
        .disable_x_mesh()
        .disable_y_mesh()
        .disable_x_axis()
        .y_labels(9)
        .y_label_style(font(12))
        .draw()?;
    c.draw_series((-bands.bands..bands.bands).map(|b| {
        let y0 = b as f64 * bands.step();
        Rectangle::new(
            [(0.0, y0), (1.0, y0 + bands.step())],
            bands.colour(b).filled(),
        )
    }))?;
    c.draw_series(std::iter::once(PathElement::new(
        vec![(0.0, 0.0), (1.0, 0.0)],
        line(colour::ZERO_CURVE, 2),
    )))?;
    Ok(())
}

/// A vertical colour bar for |S|.
pub(crate) fn colour_bar_abs<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    bands: &AbsBands,
    caption: &str,
) -> DrawResult<(), DB> {
    let mut c = ChartBuilder::on(area)
        .margin_top(40)
        .margin_bottom(60)
        .margin_right(8)
        .caption(caption, font(15))
        .y_label_area_size(55)
        .build_cartesian_2d(0.0..1.0, 0.0..bands.limit)?;
    c.configure_mesh()
        .disable_x_mesh()
        .disable_y_mesh()
        .disable_x_axis()
        .y_labels(9)
        .y_label_style(font(12))
        .draw()?;
    c.draw_series((0..bands.bands).map(|b| {
        let y0 = b as f64 * bands.step();
        Rectangle::new(
            [(0.0, y0), (1.0, y0 + bands.step())],
            bands.colour(b).filled(),
        )
    }))?;
    Ok(())
}

/// A centred note in a chart area (e.g. "no records").
pub(crate) fn note<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
) -> DrawResult<(), DB> {
    let (w, h) = area.dim_in_pixel();
    area.draw(&Text::new(
        text.to_string(),
        (w as i32 / 2, h as i32 / 2),
        font(16)
            .pos(Pos::new(HPos::Center, VPos::Center))
            .color(&colour::RUN),
    ))
}

/// How a legend entry is keyed.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Key {
    /// A line.
    Line(ShapeStyle),
    /// A filled patch.
    Patch(RGBColor),
    /// A (light) line on a dark patch.
    LineOnDark(ShapeStyle),
}

/// A legend drawn in its own strip (below a chart), `columns` entries a row.
pub(crate) fn legend_strip<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    items: &[(Key, String)],
    columns: usize,
) -> DrawResult<(), DB> {
    let (w, _) = area.dim_in_pixel();
    let col_w = (w as i32 - 90) / columns.max(1) as i32;
    for (k, (key, label)) in items.iter().enumerate() {
        let x = 80 + (k % columns) as i32 * col_w;
        let y = 6 + (k / columns) as i32 * 20;
        match key {
            Key::Line(st) => {
                area.draw(&PathElement::new(vec![(x, y + 8), (x + 24, y + 8)], *st))?
            }
            Key::Patch(c) => {
                area.draw(&Rectangle::new([(x, y + 2), (x + 24, y + 14)], c.filled()))?
            }
            Key::LineOnDark(st) => {
                area.draw(&Rectangle::new(
                    [(x, y + 2), (x + 24, y + 14)],
                    RGBColor(68, 1, 84).filled(),
                ))?;
                area.draw(&PathElement::new(vec![(x, y + 8), (x + 24, y + 8)], *st))?;
            }
        }
        area.draw(&Text::new(label.clone(), (x + 32, y + 1), font(13)))?;
    }
    Ok(())
}
