//! |S| over (distance along the path, α) with the run's α, a baseline's, and a corridor.

use super::*;

/// |S| over (distance along the path, α) with the run's α on top.
pub(crate) struct PathMapFigure<'a> {
    pub(crate) ctx: RunContext<'a>,
    pub(crate) map: &'a PathMapDegrees,
    pub(crate) bands: AbsBands,
    pub(crate) name: String,
    pub(crate) run: Option<Trace<'a>>,
    pub(crate) base: Option<Trace<'a>>,
    /// A corridor drawn on top: its profile and bottleneck (or blockage).
    pub(crate) corridor: Option<&'a CorridorGrid>,
}

impl PathMapFigure<'_> {
    pub(super) fn has_unreachable(&self) -> bool {
        self.map.grid_deg.values.iter().any(|v| v.is_none())
    }

    pub(super) fn headings(&self) -> (String, String) {
        let failed = self
            .run
            .map_or(String::new(), |r| r.run.status.title_suffix());
        match self.corridor {
            Some(c) => (
                format!(
                    "Orientation corridor — {}{}",
                    self.ctx.scenario_name,
                    if c.feasible { "" } else { " — NO CORRIDOR" }
                ),
                format!(
                    "mode {} · |dα/ds| ≤ {:.1} rad/m · grid {} × {} · {} · fixed α: min |S| = {:.3}",
                    self.ctx.mode,
                    c.max_turn_rad_per_m,
                    c.grid[0],
                    c.grid[1],
                    if c.feasible {
                        format!("m* = {:.3}", c.margin)
                    } else {
                        "no profile passes".into()
                    },
                    c.fixed_orientation_min_abs_s
                ),
            ),
            None => (
                format!(
                    "|S| along the path over orientation α — {}{failed}",
                    self.ctx.scenario_name
                ),
                self.ctx
                    .subtitle("dark bands: an orientation held there meets a singularity"),
            ),
        }
    }

    /// The axes, the |S| cells and the S = 0 curves.
    pub(super) fn draw_map<'c, DB: DrawingBackend + 'c>(
        &self,
        main: &'c DrawingArea<DB, Shift>,
        keys: &mut Vec<Key>,
    ) -> DrawResult<Chart2<'c, DB>, DB> {
        let r = self.map.grid_deg.region;
        let fmt = tick_format(r.y_max - r.y_min);
        let mut chart = ChartBuilder::on(main)
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(r.x_min..r.x_max, r.y_min..r.y_max)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("distance along the path (m)")
            .y_desc("platform orientation α (deg)")
            .y_label_formatter(&fmt)
            .label_style(font(13))
            .axis_desc_style(font(15))
            .draw()?;
        draw_field(
            &mut chart,
            &self.map.grid_deg,
            |v| self.bands.band(v),
            |b| self.bands.colour(b),
            Some("unreachable in this mode"),
        )?;
        if self.has_unreachable() {
            keys.push(Key::Patch(colour::UNREACHABLE));
        }
        draw_polylines(
            &mut chart,
            &self.map.zero_deg,
            line(RGBColor(255, 255, 255), 2),
            "S = 0 (singular)",
        )?;
        keys.push(Key::LineOnDark(line(RGBColor(255, 255, 255), 2)));
        Ok(chart)
    }

    /// The corridor's best profile and its bottleneck (or where it is blocked).
    pub(super) fn draw_corridor<'c, DB: DrawingBackend + 'c>(
        chart: &mut Chart2<'c, DB>,
        c: &CorridorGrid,
        label: &str,
        keys: &mut Vec<Key>,
    ) -> DrawResult<(), DB> {
        let cs = line(RGBColor(0, 229, 255), 3);
        keys.push(Key::Line(cs));
        chart
            .draw_series(LineSeries::new(
                c.profile.iter().map(|p| (p.s_m, p.alpha_rad.to_degrees())),
                cs,
            ))?
            .label(label)
            .legend(legend_line(cs));
        let b = c.bottleneck;
        let at = (b.s_m, b.alpha_rad.to_degrees());
        let mark = RGBColor(255, 221, 0);
        keys.push(Key::Patch(mark));
        if c.feasible {
            chart.draw_series(std::iter::once(Circle::new(at, 8, mark.filled())))?;
            chart.draw_series(std::iter::once(Circle::new(at, 8, BLACK.stroke_width(2))))?;
        } else {
            chart.draw_series(std::iter::once(Cross::new(at, 10, mark.stroke_width(4))))?;
        }
        Ok(())
    }

    /// The α a run took (solid red), with a cross where it failed.
    pub(super) fn draw_run<'c, DB: DrawingBackend + 'c>(
        chart: &mut Chart2<'c, DB>,
        t: &Trace<'_>,
        label: &str,
        keys: &mut Vec<Key>,
    ) -> DrawResult<(), DB> {
        let rs = line(RGBColor(255, 51, 51), 3);
        keys.push(Key::Line(rs));
        chart
            .draw_series(LineSeries::new(t.idx.iter().map(|&i| t.at(i)), rs))?
            .label(label)
            .legend(legend_line(rs));
        if let Some(p) = t.failed_end() {
            chart.draw_series(std::iter::once(Cross::new(
                p,
                8,
                line(RGBColor(255, 51, 51), 3),
            )))?;
        }
        Ok(())
    }

    /// The α the baseline took (dashed white), with a cross where it failed.
    pub(super) fn draw_baseline<'c, DB: DrawingBackend + 'c>(
        chart: &mut Chart2<'c, DB>,
        t: &Trace<'_>,
        label: &str,
        keys: &mut Vec<Key>,
    ) -> DrawResult<(), DB> {
        let bs = line(RGBColor(255, 255, 255), 2);
        keys.push(Key::Line(line(RGBColor(150, 150, 150), 2)));
        chart
            .draw_series(DashedLineSeries::new(
                t.idx.iter().map(|&i| t.at(i)),
                6,
                4,
                bs,
            ))?
            .label(label)
            .legend(legend_line(bs));
        if let Some(p) = t.failed_end() {
            chart.draw_series(std::iter::once(Cross::new(
                p,
                8,
                line(RGBColor(255, 255, 255), 3),
            )))?;
        }
        Ok(())
    }
}

impl Painter for PathMapFigure<'_> {
    fn name(&self) -> String {
        self.name.clone()
    }
    fn size(&self) -> (u32, u32) {
        (900, 740)
    }
    fn series(&self) -> Vec<String> {
        let mut v = map_series(self.has_unreachable(), self.map.zero_deg.is_empty());
        v.push(format!(
            "fixed α = α0 = {:.1}°",
            self.ctx.alpha0_rad.to_degrees()
        ));
        if let Some(c) = self.corridor {
            if c.feasible {
                v.push(format!("best profile: min |S| = m* = {:.3}", c.margin));
                v.push("its bottleneck".into());
            } else {
                v.push("best profile until blocked".into());
                v.push("where every profile is blocked".into());
            }
        }
        if self.run.is_some() {
            v.push("α taken by the controller".into());
        }
        if let Some(b) = self.base {
            v.push(baseline_label(b.run, "α"));
        }
        v
    }
    fn paint<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<(), DB> {
        root.fill(&WHITE)?;
        let (title, subtitle) = self.headings();
        let area = title_block(root, &title, &subtitle)?;
        let (left, bar) = area.split_horizontally(area.dim_in_pixel().0 - 95);
        let (main, strip) = left.split_vertically(left.dim_in_pixel().1 - 68);
        let mut keys: Vec<Key> = Vec::new();
        let mut chart = self.draw_map(&main, &mut keys)?;
        let s = self.series();
        let mut k = if self.has_unreachable() { 2 } else { 1 };
        let r = self.map.grid_deg.region;
        let a0 = self.ctx.alpha0_rad.to_degrees();
        let fs = line(colour::FIXED, 3);
        keys.push(Key::Line(fs));
        chart
            .draw_series(DashedLineSeries::new(
                [(r.x_min, a0), (r.x_max, a0)],
                12,
                6,
                fs,
            ))?
            .label(&s[k])
            .legend(legend_line(fs));
        k += 1;
        if let Some(c) = self.corridor {
            Self::draw_corridor(&mut chart, c, &s[k], &mut keys)?;
            k += 2;
        }
        if let Some(t) = &self.run {
            Self::draw_run(&mut chart, t, &s[k], &mut keys)?;
            k += 1;
        }
        if let Some(t) = &self.base {
            Self::draw_baseline(&mut chart, t, &s[k], &mut keys)?;
        }
        let items: Vec<(Key, String)> = keys.into_iter().zip(self.series()).collect();
        legend_strip(&strip, &items, 2)?;
        colour_bar_abs(&bar, &self.bands, "|S|")
    }
}
