//! What the figures share: the mesh colours, the legend and where it goes, tick labels, the
//! time and x–y charts, a run's trace and the baseline run's curve.

use super::*;

pub(super) const MESH_LIGHT: RGBColor = RGBColor(238, 238, 238);

pub(super) const MESH_BOLD: RGBColor = RGBColor(215, 215, 215);

pub(super) fn legend<'c, DB: DrawingBackend + 'c>(
    chart: &mut Chart2<'c, DB>,
    pos: SeriesLabelPosition,
) -> DrawResult<(), DB> {
    chart
        .configure_series_labels()
        .position(pos)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(150, 150, 150))
        .label_font(font(13))
        .draw()
}

/// The chart corner whose box (`w_frac × h_frac` of the ranges) holds the fewest points.
pub(super) fn emptiest_corner(
    pts: impl Iterator<Item = (f64, f64)>,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
    (w_frac, h_frac): (f64, f64),
) -> SeriesLabelPosition {
    let (wx, hy) = (w_frac * (x1 - x0), h_frac * (y1 - y0));
    let mut n = [0usize; 4]; // UL, UR, LL, LR
    for (x, y) in pts {
        let (left, right) = (x <= x0 + wx, x >= x1 - wx);
        let (low, high) = (y <= y0 + hy, y >= y1 - hy);
        n[0] += (left && high) as usize;
        n[1] += (right && high) as usize;
        n[2] += (left && low) as usize;
        n[3] += (right && low) as usize;
    }
    let order = [
        SeriesLabelPosition::UpperRight,
        SeriesLabelPosition::UpperLeft,
        SeriesLabelPosition::LowerRight,
        SeriesLabelPosition::LowerLeft,
    ];
    let count = |p: &SeriesLabelPosition| match p {
        SeriesLabelPosition::UpperLeft => n[0],
        SeriesLabelPosition::UpperRight => n[1],
        SeriesLabelPosition::LowerLeft => n[2],
        _ => n[3],
    };
    order
        .into_iter()
        .min_by_key(count)
        .unwrap_or(SeriesLabelPosition::UpperRight)
}

// ---------------------------------------------------------------- fig. 4: the path

/// Tick labels with enough digits for an axis spanning `span`.
pub(crate) fn tick_format(span: f64) -> impl Fn(&f64) -> String {
    move |v: &f64| {
        let v = if v.abs() < 1e-12 * span.abs().max(1e-300) {
            0.0
        } else {
            *v
        };
        if v == 0.0 {
            "0".to_string()
        } else if !(1e-3..1e5).contains(&span.abs()) {
            format!("{v:.1e}")
        } else {
            let d = (1.0 - span.abs().log10().floor()).clamp(0.0, 6.0) as usize;
            format!("{v:.d$}")
        }
    }
}

pub(super) fn time_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    t_end: f64,
    (y0, y1): (f64, f64),
    y_desc: &str,
) -> DrawResult<Chart2<'a, DB>, DB> {
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .margin_right(25)
        .x_label_area_size(40)
        .y_label_area_size(75)
        .build_cartesian_2d(0.0..t_end, y0..y1)?;
    let fmt = tick_format(y1 - y0);
    chart
        .configure_mesh()
        .y_label_formatter(&fmt)
        .max_light_lines(1)
        .light_line_style(MESH_LIGHT)
        .bold_line_style(MESH_BOLD)
        .x_desc("time t (s)")
        .y_desc(y_desc)
        .label_style(font(13))
        .axis_desc_style(font(15))
        .draw()?;
    Ok(chart)
}

pub(super) type Base<'a> = Option<(&'a RunData, &'a [usize])>;

pub(super) fn baseline_label(b: &RunData, what: &str) -> String {
    match (&b.status, b.records.last()) {
        (crate::RunStatus::Failed { reason, .. }, Some(r)) => {
            format!(
                "{what} without avoidance (stopped at t = {:.3} s: {reason})",
                r.t_s
            )
        }
        (crate::RunStatus::Failed { reason, .. }, None) => {
            format!("{what} without avoidance (no records: {reason})")
        }
        _ => format!("{what} without avoidance"),
    }
}

/// The no-avoidance baseline's `value` over time, dashed, with a cross where it failed.
pub(super) fn draw_baseline_curve<'c, DB: DrawingBackend + 'c>(
    chart: &mut Chart2<'c, DB>,
    b: &RunData,
    bi: &[usize],
    value: impl Fn(&Record) -> f64,
    label: &str,
) -> DrawResult<(), DB> {
    let bs = line(colour::BASELINE, 2);
    chart
        .draw_series(DashedLineSeries::new(
            bi.iter().map(|&k| (b.records[k].t_s, value(&b.records[k]))),
            8,
            5,
            bs,
        ))?
        .label(label)
        .legend(legend_line(bs));
    if let (true, Some(r)) = (b.status.failed(), b.records.last()) {
        chart.draw_series(std::iter::once(Cross::new(
            (r.t_s, value(r)),
            7,
            line(BLACK, 2),
        )))?;
    }
    Ok(())
}

/// Width/height of the plotting area that [`xy_chart`] makes in an area of `(w, h)` pixels.
/// A `const fn`, so that the figures' map shapes are constants: `⌊0.75·label_size⌋` is
/// written as the integer `3·label_size / 4`, which is the same number.
pub(crate) const fn xy_plot_aspect((w, h): (u32, u32), label_size: u32) -> f64 {
    let m = 12.0;
    let pw = w as f64 - label_size as f64 - 20.0 - 2.0 * m;
    let ph = h as f64 - (3 * label_size / 4) as f64 - 2.0 * m;
    pw.max(10.0) / ph.max(10.0)
}

/// A chart with equal axis scales over (at least) `region`, in `area`.
pub(crate) fn xy_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    region: Region,
    label_size: u32,
) -> DrawResult<(Chart2<'a, DB>, Region), DB> {
    let (w, h) = area.dim_in_pixel();
    let m = 12.0;
    let region = region.with_aspect(xy_plot_aspect((w, h), label_size));
    let mut chart = ChartBuilder::on(area)
        .margin(m as u32)
        .x_label_area_size((label_size as f64 * 0.75) as u32)
        .y_label_area_size(label_size + 20)
        .build_cartesian_2d(region.x_min..region.x_max, region.y_min..region.y_max)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(6)
        .y_labels(8)
        .x_desc("x (m)")
        .y_desc("y (m)")
        .label_style(font(13))
        .axis_desc_style(font(15))
        .draw()?;
    Ok((chart, region))
}

/// A run drawn on the path map: its records, the ones drawn, and each record's distance
/// along the path.
#[derive(Clone, Copy)]
pub(crate) struct Trace<'a> {
    pub(crate) run: &'a RunData,
    pub(crate) idx: &'a [usize],
    /// `distance_m[k]`: record `k`'s distance along the path, metres.
    pub(crate) distance_m: &'a [f64],
}

impl Trace<'_> {
    /// (distance along the path, α in degrees) of record `i`.
    pub(super) fn at(&self, i: usize) -> (f64, f64) {
        (
            self.distance_m[i],
            self.run.records[i].config.alpha.to_degrees(),
        )
    }
    /// The point of the last record, if the run failed there.
    pub(super) fn failed_end(&self) -> Option<(f64, f64)> {
        let n = self.run.records.len();
        (self.run.status.failed() && n > 0).then(|| self.at(n - 1))
    }
}

/// The first legend entries of every map of S: the unreachable patch (when the map has
/// unreachable nodes) and the S = 0 curves (saying so when none is in view).
pub(crate) fn map_series(unreachable: bool, no_zero_curve: bool) -> Vec<String> {
    let mut v = Vec::new();
    if unreachable {
        v.push("unreachable in this mode".to_string());
    }
    v.push(if no_zero_curve {
        "S = 0 (singular) (none in view)".into()
    } else {
        "S = 0 (singular)".into()
    });
    v
}
