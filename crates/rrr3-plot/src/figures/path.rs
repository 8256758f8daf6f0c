//! Fig. 4: the path, the trace and the legs at the start.

use super::*;

pub(super) struct PathFigure<'a> {
    pub(super) ctx: RunContext<'a>,
    pub(super) run: &'a RunData,
    pub(super) idx: &'a [usize],
    pub(super) desired: &'a [(f64, f64)],
}

impl<'a> PathFigure<'a> {
    pub(super) fn new(
        ctx: &RunContext<'a>,
        run: &'a RunData,
        idx: &'a [usize],
        desired: &'a [(f64, f64)],
    ) -> Self {
        Self {
            ctx: *ctx,
            run,
            idx,
            desired,
        }
    }
}

impl PathFigure<'_> {
    /// The subtitle's extra text: the largest tracking error.
    pub(super) fn error_note(&self) -> String {
        let recs = &self.run.records;
        let e_max_mm = recs
            .iter()
            .map(|r| r.error_m[0].hypot(r.error_m[1]))
            .fold(0.0, f64::max)
            * 1e3;
        if recs.is_empty() {
            "no records".to_string()
        } else {
            format!("max |e| = {e_max_mm:.2e} mm: the two curves coincide at this scale")
        }
    }

    /// The chart with equal axes over the desired path and the drawn records.
    pub(super) fn chart<'c, DB: DrawingBackend + 'c>(
        &self,
        area: &'c DrawingArea<DB, Shift>,
    ) -> DrawResult<Chart2<'c, DB>, DB> {
        let recs = &self.run.records;
        let xs = self
            .desired
            .iter()
            .map(|p| p.0)
            .chain(self.idx.iter().map(|&k| recs[k].position_m[0]));
        let ys = self
            .desired
            .iter()
            .map(|p| p.1)
            .chain(self.idx.iter().map(|&k| recs[k].position_m[1]));
        let (x0, x1) = padded_range(xs);
        let (y0, y1) = padded_range(ys);
        let (w, h) = area.dim_in_pixel();
        let region = Region {
            x_min: x0,
            x_max: x1,
            y_min: y0,
            y_max: y1,
        }
        .with_aspect((w as f64 - 95.0) / (h as f64 - 75.0));
        let mut chart = ChartBuilder::on(area)
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(65)
            .build_cartesian_2d(region.x_min..region.x_max, region.y_min..region.y_max)?;
        chart
            .configure_mesh()
            .max_light_lines(1)
            .max_light_lines(1)
            .light_line_style(MESH_LIGHT)
            .bold_line_style(MESH_BOLD)
            .x_desc("x (m)")
            .y_desc("y (m)")
            .label_style(font(14))
            .axis_desc_style(font(16))
            .draw()?;
        Ok(chart)
    }
}

impl Painter for PathFigure<'_> {
    fn name(&self) -> String {
        "fig04_path".into()
    }
    fn size(&self) -> (u32, u32) {
        (800, 700)
    }
    fn series(&self) -> Vec<String> {
        vec![
            "desired path".into(),
            "generated path".into(),
            "start".into(),
        ]
    }
    fn paint<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<(), DB> {
        root.fill(&WHITE)?;
        let recs = &self.run.records;
        let area = title_block(
            root,
            &self
                .ctx
                .title("Path tracked vs desired path (paper fig. 4)", self.run),
            &self.ctx.subtitle(&self.error_note()),
        )?;
        let mut chart = self.chart(&area)?;
        let s = self.series();
        let desired = ShapeStyle {
            color: RGBColor(120, 180, 240).to_rgba(),
            filled: false,
            stroke_width: 6,
        };
        chart
            .draw_series(LineSeries::new(self.desired.iter().copied(), desired))?
            .label(&s[0])
            .legend(legend_line(desired));
        let traced = line(colour::RUN, 2);
        chart
            .draw_series(LineSeries::new(
                self.idx.iter().map(|&k| xy(&recs[k])),
                traced,
            ))?
            .label(&s[1])
            .legend(legend_line(traced));
        let start = self.desired.first().copied().unwrap_or((0.0, 0.0));
        let cross = ShapeStyle {
            color: BLACK.to_rgba(),
            filled: false,
            stroke_width: 2,
        };
        chart
            .draw_series(std::iter::once(Cross::new(start, 8, cross)))?
            .label(&s[2])
            .legend(move |(x, y)| Cross::new((x + 10, y), 6, cross));
        if recs.is_empty() {
            note(&area, "no records")?;
        }
        legend(&mut chart, SeriesLabelPosition::UpperRight)
    }
}

// ---------------------------------------------------------------- fig. 5: errors
