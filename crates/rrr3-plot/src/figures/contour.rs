//! Figs. 9–10: S(x, y) at a snapshot's α with its S = 0 curves, the platform and the trace.

use super::*;

/// One contour snapshot.
pub(crate) struct ContourFigure<'a> {
    pub(super) ctx: RunContext<'a>,
    pub(super) run: &'a RunData,
    pub(super) name: String,
    /// The record shown (None: no records; then α0 at t = 0).
    pub(super) at: Option<usize>,
    pub(super) alpha: f64,
    pub(super) t_s: f64,
    pub(super) map: &'a SnapshotMap,
    pub(super) bands: SBands,
    pub(super) desired: &'a [(f64, f64)],
    pub(super) paper: Option<(usize, Pose)>,
}

/// Which records the contour snapshots show.
pub(super) struct Pick {
    /// The file stem.
    pub(super) name: String,
    /// The record shown (None: no records; then α0 at t = 0).
    pub(super) at: Option<usize>,
    /// The paper's snapshot it stands for.
    pub(super) paper: Option<(usize, Pose)>,
    /// The orientation of its map, radians.
    pub(super) alpha: f64,
    /// The instant shown, seconds.
    pub(super) t_s: f64,
}

pub(super) fn snapshot_picks(ctx: &RunContext<'_>, run: &RunData, snaps: &Snapshots) -> Vec<Pick> {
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
pub(super) fn contour_figures<'a>(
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

impl ContourFigure<'_> {
    pub(super) fn has_unreachable(&self) -> bool {
        self.map.grid.values.iter().any(|v| v.is_none())
    }

    /// The title and the subtitle's extra text.
    pub(super) fn headings(&self) -> (String, String) {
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
    pub(super) fn draw_trace_and_platform<'c, DB: DrawingBackend + 'c>(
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
        let mut v = map_series(self.has_unreachable(), self.map.zero.is_empty());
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
