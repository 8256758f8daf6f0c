//! The time series: the tracking error (figs. 5–6), α (fig. 7), S (fig. 2) and the torques
//! (fig. 8).

use super::*;

pub(super) struct ErrorFigure<'a> {
    pub(super) ctx: RunContext<'a>,
    pub(super) run: &'a RunData,
    pub(super) idx: &'a [usize],
}

impl<'a> ErrorFigure<'a> {
    pub(super) fn new(ctx: &RunContext<'a>, run: &'a RunData, idx: &'a [usize]) -> Self {
        Self {
            ctx: *ctx,
            run,
            idx,
        }
    }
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

pub(super) struct AlphaFigure<'a> {
    pub(super) ctx: RunContext<'a>,
    pub(super) run: &'a RunData,
    pub(super) idx: &'a [usize],
    pub(super) base: Base<'a>,
}

impl<'a> AlphaFigure<'a> {
    pub(super) fn new(
        ctx: &RunContext<'a>,
        run: &'a RunData,
        idx: &'a [usize],
        base: Base<'a>,
    ) -> Self {
        Self {
            ctx: *ctx,
            run,
            idx,
            base,
        }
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
            draw_baseline_curve(&mut chart, b, bi, deg, &s[1])?;
        }
        if recs.is_empty() {
            note(&area, "no records")?;
        }
        legend(&mut chart, corner)
    }
}

// ---------------------------------------------------------------- fig. 7: S

pub(super) struct SFigure<'a> {
    pub(super) ctx: RunContext<'a>,
    pub(super) run: &'a RunData,
    pub(super) idx: &'a [usize],
    pub(super) base: Base<'a>,
    /// S along the reference path at α0 by IK, in pieces where reachable.
    pub(super) fixed: &'a [Polyline],
}

impl<'a> SFigure<'a> {
    pub(super) fn new(
        ctx: &RunContext<'a>,
        run: &'a RunData,
        idx: &'a [usize],
        base: Base<'a>,
        fixed: &'a [Polyline],
    ) -> Self {
        Self {
            ctx: *ctx,
            run,
            idx,
            base,
            fixed,
        }
    }
}

impl SFigure<'_> {
    /// The S axis's range (holding 0) and the legend's corner.
    pub(super) fn y_range_and_legend_corner(&self) -> ((f64, f64), SeriesLabelPosition) {
        let recs = &self.run.records;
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
        (yr, corner)
    }

    /// S at the fixed start orientation, dashed, piece by piece (or a legend entry saying
    /// the path is out of reach there).
    pub(super) fn draw_fixed<'c, DB: DrawingBackend + 'c>(
        &self,
        chart: &mut Chart2<'c, DB>,
        label: &str,
    ) -> DrawResult<(), DB> {
        let fs = line(colour::FIXED, 2);
        let mut first = true;
        for piece in self.fixed {
            let a = chart.draw_series(DashedLineSeries::new(piece.iter().copied(), 10, 5, fs))?;
            if first {
                a.label(label).legend(legend_line(fs));
                first = false;
            }
        }
        if first {
            chart
                .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())?
                .label(format!("{label} — out of reach"))
                .legend(legend_line(fs));
        }
        Ok(())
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
        let (yr, corner) = self.y_range_and_legend_corner();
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
        self.draw_fixed(&mut chart, &s[1])?;
        if let Some((b, bi)) = self.base {
            draw_baseline_curve(&mut chart, b, bi, |r| r.s, &s[2])?;
        }
        if recs.is_empty() {
            note(&area, "no records")?;
        }
        legend(&mut chart, corner)
    }
}

// ---------------------------------------------------------------- fig. 8: torques

pub(super) struct TorqueFigure<'a> {
    pub(super) ctx: RunContext<'a>,
    pub(super) run: &'a RunData,
    pub(super) idx: &'a [usize],
}

impl<'a> TorqueFigure<'a> {
    pub(super) fn new(ctx: &RunContext<'a>, run: &'a RunData, idx: &'a [usize]) -> Self {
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
