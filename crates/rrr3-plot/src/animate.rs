//! The animation of a run as a GIF: base, legs, platform, the path and the trace, and the
//! S = 0 curve (with the unreachable region) of the current α moving with it.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use rrr3_geometry::{Trig, closure};

use crate::PlotError;
use crate::colour;
use crate::data::RunData;
use crate::figures::RunContext;
use crate::render::{Chart2, DrawResult, Painter, font, line, render_rgb};
use rrr3_analysis::{AnalysisError, Region, SnapshotMap};

/// Options of [`write_animation`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnimationOptions {
    /// Width and height of the square frames, pixels (100..=1200).
    pub size_px: u32,
    /// Number of frames, evenly in time over the records (2..=1000).
    pub frames: usize,
    /// Delay between frames, hundredths of a second (1..=1000).
    pub frame_delay_cs: u16,
    /// Grid nodes per side for the S = 0 curve and the unreachable region (10..=400).
    pub contour_resolution: usize,
}

impl AnimationOptions {
    /// 400×400 px, 80 frames, 4 cs apart, a 150-node grid.
    pub fn readme() -> Self {
        Self {
            size_px: 400,
            frames: 80,
            frame_delay_cs: 4,
            contour_resolution: 150,
        }
    }

    /// Checks the ranges.
    ///
    /// # Errors
    /// [`PlotError::OutOfRange`] naming the first option out of range.
    pub fn validate(&self) -> Result<(), PlotError> {
        let bad = |what, value: f64, allowed| {
            Err(PlotError::OutOfRange {
                what,
                value,
                allowed,
            })
        };
        if !(100..=1200).contains(&self.size_px) {
            return bad("animation size", self.size_px as f64, "100 ..= 1200 px");
        }
        if !(2..=1000).contains(&self.frames) {
            return bad("frames", self.frames as f64, "2 ..= 1000");
        }
        if !(1..=1000).contains(&self.frame_delay_cs) {
            return bad("frame delay", self.frame_delay_cs as f64, "1 ..= 1000 cs");
        }
        if !(10..=400).contains(&self.contour_resolution) {
            return bad(
                "contour resolution",
                self.contour_resolution as f64,
                "10 ..= 400 nodes",
            );
        }
        Ok(())
    }
}

/// What [`write_animation`] wrote.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnimationInfo {
    /// Frames written.
    pub frames: usize,
    /// File size, bytes.
    pub bytes: u64,
    /// Frame size, pixels.
    pub size_px: (u32, u32),
}

struct Frame<'a> {
    ctx: RunContext<'a>,
    run: &'a RunData,
    /// The record shown (None: no records).
    at: Option<usize>,
    view: Region,
    size: u32,
    background: SnapshotMap,
    desired: &'a [(f64, f64)],
    last: bool,
}

const ACTIVE: RGBColor = RGBColor(0, 51, 153);
const PASSIVE: RGBColor = RGBColor(255, 102, 0);
const PLATFORM: RGBColor = RGBColor(153, 204, 153);
const SHADE: RGBColor = RGBColor(224, 224, 224);

impl Frame<'_> {
    /// The scenario and mode, the instant's t, α and S, and the key, in `head`.
    fn draw_header<DB: DrawingBackend>(
        &self,
        head: &DrawingArea<DB, Shift>,
        fs: u32,
    ) -> DrawResult<(), DB> {
        let failed = self.run.status.failed() && self.last;
        let title = format!(
            "{} · mode {}{}",
            self.ctx.scenario_name,
            self.ctx.mode,
            if failed {
                self.run.status.title_suffix()
            } else {
                String::new()
            }
        );
        head.draw(&Text::new(
            title,
            (6, 4),
            font(fs).color(if failed { &colour::RUN } else { &BLACK }),
        ))?;
        let info = match self.at {
            Some(i) => {
                let r = &self.run.records[i];
                format!(
                    "t = {:.3} s   α = {:+.1}°   S = {:+.3}",
                    r.t_s,
                    r.config.alpha.to_degrees(),
                    r.s
                )
            }
            None => "no records".into(),
        };
        head.draw(&Text::new(info, (6, fs as i32 + 8), font(fs)))?;
        let hw = head.dim_in_pixel().0 as i32;
        let key = plotters::style::text_anchor::Pos::new(
            plotters::style::text_anchor::HPos::Right,
            plotters::style::text_anchor::VPos::Top,
        );
        head.draw(&Text::new(
            "black: S = 0",
            (hw - 6, 4),
            font(fs - 2).pos(key),
        ))?;
        head.draw(&Text::new(
            "grey: out of reach",
            (hw - 6, fs as i32 + 8),
            font(fs - 2).pos(key),
        ))?;
        Ok(())
    }

    /// Unreachable centroid positions at this α (grey, row by row), then the S = 0 curves.
    fn draw_background<'c, DB: DrawingBackend + 'c>(
        &self,
        chart: &mut Chart2<'c, DB>,
    ) -> DrawResult<(), DB> {
        let g = &self.background.grid;
        let dx = (g.region.x_max - g.region.x_min) / (g.nx - 1) as f64;
        let dy = (g.region.y_max - g.region.y_min) / (g.ny - 1) as f64;
        let mut shade = Vec::new();
        for j in 0..g.ny {
            let mut i = 0;
            while i < g.nx {
                if g.get(i, j).is_some() {
                    i += 1;
                    continue;
                }
                let mut k = i;
                while k + 1 < g.nx && g.get(k + 1, j).is_none() {
                    k += 1;
                }
                shade.push(Rectangle::new(
                    [
                        (g.x(i) - 0.5 * dx, g.y(j) - 0.5 * dy),
                        (g.x(k) + 0.5 * dx, g.y(j) + 0.5 * dy),
                    ],
                    SHADE.filled(),
                ));
                i = k + 1;
            }
        }
        chart.draw_series(shade)?;
        for l in &self.background.zero {
            chart.draw_series(std::iter::once(PathElement::new(l.clone(), line(BLACK, 2))))?;
        }
        Ok(())
    }

    /// The trace up to record `i`, the platform, the legs and the centroid there.
    fn draw_mechanism<'c, DB: DrawingBackend + 'c>(
        &self,
        chart: &mut Chart2<'c, DB>,
        i: usize,
    ) -> DrawResult<(), DB> {
        let m = self.ctx.manipulator;
        let recs = &self.run.records;
        let idx = crate::data::decimate(i + 1, 600);
        chart.draw_series(LineSeries::new(
            idx.iter()
                .map(|&k| (recs[k].position_m[0], recs[k].position_m[1])),
            line(colour::RUN, 2),
        ))?;
        let t = Trig::new(&recs[i].config);
        let p: Vec<(f64, f64)> = (0..3)
            .map(|k| {
                let v = closure::vertex_through_leg(m, &t, k);
                (v[0], v[1])
            })
            .collect();
        chart.draw_series(std::iter::once(Polygon::new(p.clone(), PLATFORM.filled())))?;
        let mut outline = p.clone();
        outline.push(p[0]);
        chart.draw_series(std::iter::once(PathElement::new(
            outline,
            line(RGBColor(0, 102, 0), 2),
        )))?;
        for k in 0..3 {
            let base = (m.base(k)[0], m.base(k)[1]);
            let e = closure::elbow(m, &t, k);
            let e = (e[0], e[1]);
            chart.draw_series(std::iter::once(PathElement::new(
                vec![base, e],
                line(ACTIVE, 4),
            )))?;
            chart.draw_series(std::iter::once(PathElement::new(
                vec![e, p[k]],
                line(PASSIVE, 3),
            )))?;
            chart.draw_series(std::iter::once(Rectangle::new(
                [
                    (base.0 - 0.006, base.1 - 0.006),
                    (base.0 + 0.006, base.1 + 0.006),
                ],
                BLACK.filled(),
            )))?;
            chart.draw_series(std::iter::once(Circle::new(e, 3, BLACK.filled())))?;
        }
        let c = (recs[i].position_m[0], recs[i].position_m[1]);
        chart.draw_series(std::iter::once(Circle::new(c, 3, colour::RUN.filled())))?;
        Ok(())
    }
}

impl Painter for Frame<'_> {
    fn name(&self) -> String {
        "animation".into()
    }
    fn size(&self) -> (u32, u32) {
        (self.size, self.size)
    }
    fn series(&self) -> Vec<String> {
        vec![]
    }
    fn paint<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<(), DB> {
        root.fill(&WHITE)?;
        let m = self.ctx.manipulator;
        let fs = (self.size / 30).max(10);
        let (head, rest) = root.split_vertically(fs * 2 + 14);
        self.draw_header(&head, fs)?;
        let v = self.view;
        let mut chart = ChartBuilder::on(&rest)
            .margin(6)
            .x_label_area_size(fs + 8)
            .y_label_area_size(fs * 3)
            .build_cartesian_2d(v.x_min..v.x_max, v.y_min..v.y_max)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(5)
            .y_labels(5)
            .label_style(font(fs - 2))
            .draw()?;
        self.draw_background(&mut chart)?;
        // Base triangle and the desired path.
        let b: Vec<(f64, f64)> = (0..4)
            .map(|i| (m.base(i % 3)[0], m.base(i % 3)[1]))
            .collect();
        chart.draw_series(DashedLineSeries::new(
            b,
            4,
            4,
            line(RGBColor(102, 102, 102), 1),
        ))?;
        chart.draw_series(std::iter::once(PathElement::new(
            self.desired.to_vec(),
            line(colour::DESIRED, 1),
        )))?;
        match self.at {
            Some(i) => self.draw_mechanism(&mut chart, i),
            None => Ok(()),
        }
    }
}

/// The region the animation shows: the base, and every elbow and platform vertex of the
/// run, grown by 6 %, square.
fn view_of(ctx: &RunContext<'_>, run: &RunData) -> Region {
    let m = ctx.manipulator;
    let mut r = Region {
        x_min: f64::INFINITY,
        x_max: f64::NEG_INFINITY,
        y_min: f64::INFINITY,
        y_max: f64::NEG_INFINITY,
    };
    let mut add = |p: [f64; 2]| {
        r.x_min = r.x_min.min(p[0]);
        r.x_max = r.x_max.max(p[0]);
        r.y_min = r.y_min.min(p[1]);
        r.y_max = r.y_max.max(p[1]);
    };
    for i in 0..3 {
        add(m.base(i));
    }
    for rec in run.records.iter().step_by(50) {
        let t = Trig::new(&rec.config);
        for k in 0..3 {
            add(closure::elbow(m, &t, k));
            add(closure::vertex_through_leg(m, &t, k));
        }
    }
    r.grown(0.06).with_aspect(1.0)
}

/// Points of the path drawn in the animation (`rrr3_analysis::path_polyline`).
pub const ANIMATION_PATH_SAMPLES: usize = 360;

/// Where an animation's frame backgrounds come from: called once per frame, as the frame is
/// drawn, with the frame's orientation α (radians), the view (the region the frame shows)
/// and [`AnimationOptions::contour_resolution`]; it returns `S(x, y)` there with its `S = 0`
/// curves, normally `rrr3_analysis::snapshot_map(m, mode, α, view, resolution)`. A callback
/// rather than a list, so that a long animation holds one map at a time.
pub type FrameBackground<'a> =
    dyn FnMut(f64, Region, usize) -> Result<SnapshotMap, AnalysisError> + 'a;

/// Writes the animation of a run as a GIF (looping, the last frame held for 1.5 s): the
/// mechanism at each frame's record over `background` at its α, with `path` (the reference
/// path, e.g. `rrr3_analysis::path_polyline` of [`ANIMATION_PATH_SAMPLES`] points).
///
/// # Errors
/// [`PlotError::OutOfRange`] for bad options; [`PlotError::Analysis`] from `background`;
/// I/O, drawing and encoding errors.
pub fn write_animation(
    path: &Path,
    ctx: &RunContext<'_>,
    run: &RunData,
    desired: &[(f64, f64)],
    opts: &AnimationOptions,
    background: &mut FrameBackground<'_>,
) -> Result<AnimationInfo, PlotError> {
    opts.validate()?;
    let view = view_of(ctx, run);
    let n = run.records.len();
    let picks: Vec<Option<usize>> = if n == 0 {
        vec![None]
    } else {
        let f = opts.frames.min(n);
        (0..f)
            .map(|k| Some(if f == 1 { 0 } else { k * (n - 1) / (f - 1) }))
            .collect()
    };
    let size = opts.size_px;
    let file = std::fs::File::create(path).map_err(PlotError::io(path))?;
    let palette = colour::gif_palette();
    let mut enc = gif::Encoder::new(
        std::io::BufWriter::new(file),
        size as u16,
        size as u16,
        &palette,
    )?;
    enc.set_repeat(gif::Repeat::Infinite)?;
    let mut indexed = vec![0u8; (size * size) as usize];
    for (k, at) in picks.iter().enumerate() {
        let alpha = at.map_or(ctx.alpha0_rad, |i| run.records[i].config.alpha);
        let background = background(alpha, view, opts.contour_resolution)?;
        let frame = Frame {
            ctx: *ctx,
            run,
            at: *at,
            view,
            size,
            background,
            desired,
            last: k + 1 == picks.len(),
        };
        let rgb = render_rgb(&frame)?;
        for (px, o) in rgb.chunks_exact(3).zip(indexed.iter_mut()) {
            *o = colour::gif_index(px[0], px[1], px[2]);
        }
        let mut f =
            gif::Frame::from_indexed_pixels(size as u16, size as u16, indexed.clone(), None);
        f.delay = if k + 1 == picks.len() {
            150
        } else {
            opts.frame_delay_cs
        };
        enc.write_frame(&f)?;
    }
    drop(enc);
    let bytes = std::fs::metadata(path).map_err(PlotError::io(path))?.len();
    Ok(AnimationInfo {
        frames: picks.len(),
        bytes,
        size_px: (size, size),
    })
}
