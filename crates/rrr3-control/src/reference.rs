//! Reference trajectories: geometric paths, time scalings, and the paper's circle (`docs/model.md` §8).
//!
//! A [`Reference`] is a sequence of segments; each is a [`Primitive`] path `p(s)`, `s ∈ [0, 1]`,
//! traversed with a [`TimeScaling`] `s = σ(u)`, `u = (t − t0)/T`, so that
//! `ṙ = p'(s)·σ'(u)/T` and `r̈ = p''(s)·(σ'(u)/T)² + p'(s)·σ''(u)/T²`, all analytic.
//! After the last segment the reference holds its end point.

use nalgebra::Vector2;

use crate::ControlError;

/// Position, velocity and acceleration of the reference at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RefPoint {
    /// `r1d`, metres.
    pub r: Vector2<f64>,
    /// `ṙ1d`, m/s.
    pub v: Vector2<f64>,
    /// `r̈1d`, m/s².
    pub a: Vector2<f64>,
}

/// Which one-sided limit to take where the reference acceleration jumps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Side {
    /// The limit from before (`t → t⁻`).
    Left,
    /// The limit from after (`t → t⁺`), the default.
    #[default]
    Right,
}

/// How the path parameter runs from 0 to 1 over a segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TimeScaling {
    /// `σ = 3u² − 2u³`: zero speed at both ends (the paper's "cubic polynomials in time").
    Cubic,
    /// `σ = 10u³ − 15u⁴ + 6u⁵`: zero speed and acceleration at both ends.
    Quintic,
    /// Trapezoidal speed: constant acceleration for the fraction `accel_fraction` of the
    /// time at each end (0 < f ≤ 0.5), constant speed between.
    Trapezoidal {
        /// Fraction of the duration spent accelerating (and the same decelerating).
        accel_fraction: f64,
    },
    /// Constant speed `σ = u` (discontinuous speed at the ends).
    Linear,
}

impl TimeScaling {
    /// `(σ, σ', σ'')` at `u`, the right-hand limit where the scaling's acceleration jumps
    /// (at the start `u = 0` the motion's own acceleration, at the end `u = 1` the hold's
    /// zero); see [`TimeScaling::eval_side`].
    pub fn eval(&self, u: f64) -> (f64, f64, f64) {
        self.eval_side(u, Side::Right)
    }

    /// `(σ, σ', σ'')` at `u` from the given side. The values agree from both sides everywhere
    /// except at the jumps of σ'' (the ends, and a trapezoid's switch points `f`, `1 − f`).
    pub fn eval_side(&self, u: f64, side: Side) -> (f64, f64, f64) {
        let right = side == Side::Right;
        // `lt(a, b)`: "u is before b" from this side.
        let before = |b: f64| if right { u < b } else { u <= b };
        if before(0.0) {
            return (0.0, 0.0, 0.0);
        }
        if !before(1.0) {
            return (1.0, 0.0, 0.0);
        }
        match *self {
            TimeScaling::Cubic => (u * u * (3.0 - 2.0 * u), 6.0 * u * (1.0 - u), 6.0 - 12.0 * u),
            TimeScaling::Quintic => {
                let u2 = u * u;
                let u3 = u2 * u;
                (
                    u3 * (10.0 - 15.0 * u + 6.0 * u2),
                    30.0 * u2 * (1.0 - u) * (1.0 - u),
                    60.0 * u * (1.0 - 3.0 * u + 2.0 * u2),
                )
            }
            TimeScaling::Trapezoidal { accel_fraction: f } => {
                let vmax = 1.0 / (1.0 - f);
                let acc = vmax / f;
                if before(f) {
                    (0.5 * acc * u * u, acc * u, acc)
                } else if before(1.0 - f) {
                    (0.5 * acc * f * f + vmax * (u - f), vmax, 0.0)
                } else {
                    let w = 1.0 - u;
                    (1.0 - 0.5 * acc * w * w, acc * w, -acc)
                }
            }
            TimeScaling::Linear => (u, 1.0, 0.0),
        }
    }

    /// The values of `u` in `[0, 1]` where σ'' jumps.
    pub fn jumps(&self) -> &'static [f64] {
        match *self {
            TimeScaling::Quintic => &[],
            _ => &[0.0, 1.0],
        }
    }

    fn validate(&self) -> Result<(), ControlError> {
        if let TimeScaling::Trapezoidal { accel_fraction: f } = *self
            && !(f > 0.0 && f <= 0.5)
        {
            return Err(ControlError::BadPath {
                field: "accel_fraction",
                reason: "must be in (0, 0.5]",
                value: f,
            });
        }
        Ok(())
    }
}

/// A geometric path `p(s)`, `s ∈ [0, 1]`.
#[derive(Debug, Clone, PartialEq)]
pub enum Primitive {
    /// Straight segment from `from` to `to`.
    Line {
        /// Start point, metres.
        from: [f64; 2],
        /// End point, metres.
        to: [f64; 2],
    },
    /// Circular arc `c + R·e(β0 + sweep·s)`; a full circle has `|sweep| = 2π`
    /// (negative sweep is clockwise).
    Arc {
        /// Centre, metres.
        centre: [f64; 2],
        /// Radius, metres.
        radius: f64,
        /// Start angle β0, radians.
        start_angle: f64,
        /// Swept angle, radians (negative: clockwise).
        sweep: f64,
    },
    /// Natural cubic spline through points (continuous second derivative), parametrised by
    /// normalised cumulative chord length.
    Spline(Spline),
}

impl Primitive {
    /// `(p, dp/ds, d²p/ds²)`.
    pub fn eval(&self, s: f64) -> ([f64; 2], [f64; 2], [f64; 2]) {
        match self {
            Primitive::Line { from, to } => {
                let d = [to[0] - from[0], to[1] - from[1]];
                ([from[0] + s * d[0], from[1] + s * d[1]], d, [0.0, 0.0])
            }
            Primitive::Arc {
                centre,
                radius,
                start_angle,
                sweep,
            } => {
                let (sb, cb) = (start_angle + sweep * s).sin_cos();
                (
                    [centre[0] + radius * cb, centre[1] + radius * sb],
                    [-radius * sweep * sb, radius * sweep * cb],
                    [-radius * sweep * sweep * cb, -radius * sweep * sweep * sb],
                )
            }
            Primitive::Spline(sp) => sp.eval(s),
        }
    }

    /// Path length (exact for lines and arcs, by quadrature for splines), metres.
    pub fn length(&self) -> f64 {
        match self {
            Primitive::Line { from, to } => (to[0] - from[0]).hypot(to[1] - from[1]),
            Primitive::Arc { radius, sweep, .. } => radius * sweep.abs(),
            Primitive::Spline(_) => {
                let n = 2000;
                (0..n)
                    .map(|k| {
                        let (_, d, _) = self.eval((k as f64 + 0.5) / n as f64);
                        d[0].hypot(d[1]) / n as f64
                    })
                    .sum()
            }
        }
    }

    fn validate(&self) -> Result<(), ControlError> {
        let finite = |field: &'static str, v: f64| {
            if v.is_finite() {
                Ok(())
            } else {
                Err(ControlError::BadPath {
                    field,
                    reason: "must be finite",
                    value: v,
                })
            }
        };
        match self {
            Primitive::Line { from, to } => {
                for v in from.iter().chain(to) {
                    finite("line point", *v)?;
                }
            }
            Primitive::Arc {
                centre,
                radius,
                start_angle,
                sweep,
            } => {
                finite("centre_m", centre[0])?;
                finite("centre_m", centre[1])?;
                finite("start_angle_rad", *start_angle)?;
                finite("sweep_rad", *sweep)?;
                if !(*radius > 0.0 && radius.is_finite()) {
                    return Err(ControlError::BadPath {
                        field: "radius_m",
                        reason: "must be positive",
                        value: *radius,
                    });
                }
            }
            Primitive::Spline(_) => {}
        }
        Ok(())
    }
}

/// A natural cubic spline through 2-D points.
#[derive(Debug, Clone, PartialEq)]
pub struct Spline {
    knots: Vec<f64>,
    pts: Vec<[f64; 2]>,
    m2: Vec<[f64; 2]>,
}

impl Spline {
    /// Builds the natural cubic spline through `points` (at least 2, no two consecutive
    /// equal).
    ///
    /// # Errors
    /// [`ControlError::TooFewPoints`], [`ControlError::BadPath`] for repeated or non-finite
    /// points.
    pub fn new(points: &[[f64; 2]]) -> Result<Self, ControlError> {
        let n = points.len();
        if n < 2 {
            return Err(ControlError::TooFewPoints {
                kind: "spline",
                min: 2,
                got: n,
            });
        }
        if let Some(&v) = points.iter().flatten().find(|v| !v.is_finite()) {
            return Err(ControlError::BadPath {
                field: "points",
                reason: "must be finite",
                value: v,
            });
        }
        let mut knots = vec![0.0; n];
        for i in 1..n {
            let d = (points[i][0] - points[i - 1][0]).hypot(points[i][1] - points[i - 1][1]);
            if d <= 1e-12 {
                return Err(ControlError::BadPath {
                    field: "points",
                    reason: "consecutive points must differ",
                    value: d,
                });
            }
            knots[i] = knots[i - 1] + d;
        }
        let total = knots[n - 1];
        knots.iter_mut().for_each(|k| *k /= total);
        // Second derivatives by the tridiagonal (Thomas) algorithm, natural end conditions.
        let mut m2 = vec![[0.0; 2]; n];
        if n > 2 {
            let h: Vec<f64> = (0..n - 1).map(|i| knots[i + 1] - knots[i]).collect();
            for c in 0..2 {
                let mut diag = vec![0.0; n];
                let mut rhs = vec![0.0; n];
                let mut sup = vec![0.0; n];
                for i in 1..n - 1 {
                    diag[i] = 2.0 * (h[i - 1] + h[i]);
                    sup[i] = h[i];
                    rhs[i] = 6.0
                        * ((points[i + 1][c] - points[i][c]) / h[i]
                            - (points[i][c] - points[i - 1][c]) / h[i - 1]);
                }
                // forward sweep over interior rows 1..n-1 (sub-diagonal h[i-1])
                for i in 2..n - 1 {
                    let w = h[i - 1] / diag[i - 1];
                    diag[i] -= w * sup[i - 1];
                    rhs[i] -= w * rhs[i - 1];
                }
                for i in (1..n - 1).rev() {
                    let next = if i + 1 < n - 1 { m2[i + 1][c] } else { 0.0 };
                    m2[i][c] = (rhs[i] - sup[i] * next) / diag[i];
                }
            }
        }
        Ok(Self {
            knots,
            pts: points.to_vec(),
            m2,
        })
    }

    fn eval(&self, s: f64) -> ([f64; 2], [f64; 2], [f64; 2]) {
        let s = s.clamp(0.0, 1.0);
        let n = self.knots.len();
        let i = match self.knots.binary_search_by(|k| k.total_cmp(&s)) {
            Ok(i) => i.min(n - 2),
            Err(i) => (i.max(1) - 1).min(n - 2),
        };
        let h = self.knots[i + 1] - self.knots[i];
        let a = (self.knots[i + 1] - s) / h;
        let b = (s - self.knots[i]) / h;
        let mut p = [0.0; 2];
        let mut d = [0.0; 2];
        let mut dd = [0.0; 2];
        for c in 0..2 {
            let (y0, y1) = (self.pts[i][c], self.pts[i + 1][c]);
            let (m0, m1) = (self.m2[i][c], self.m2[i + 1][c]);
            p[c] = a * y0 + b * y1 + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * h * h / 6.0;
            d[c] = (y1 - y0) / h - (3.0 * a * a - 1.0) * h * m0 / 6.0
                + (3.0 * b * b - 1.0) * h * m1 / 6.0;
            dd[c] = a * m0 + b * m1;
        }
        (p, d, dd)
    }
}

/// One segment of a reference: a path, its time scaling and its duration.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// The geometric path.
    pub path: Primitive,
    /// The time scaling.
    pub scaling: TimeScaling,
    /// Duration, seconds.
    pub duration_s: f64,
}

/// The times in `(0, duration]` where r̈1d jumps, in order (see [`Reference::breakpoints`]).
fn breakpoints_of(segments: &[Segment], starts: &[f64]) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::new();
    for (seg, &t0) in segments.iter().zip(starts) {
        let mut us: Vec<f64> = seg.scaling.jumps().to_vec();
        if let TimeScaling::Trapezoidal { accel_fraction: f } = seg.scaling {
            us.extend([f, 1.0 - f]);
        }
        for u in us {
            let t = t0 + u * seg.duration_s;
            if t > 0.0 && !out.iter().any(|&o| (o - t).abs() <= 1e-12 * (1.0 + t)) {
                out.push(t);
            }
        }
    }
    out.sort_by(f64::total_cmp);
    out
}

/// A reference trajectory `r1d(t)` for the platform centroid.
#[derive(Debug, Clone, PartialEq)]
pub struct Reference {
    segments: Vec<Segment>,
    starts: Vec<f64>,
    /// [`Reference::breakpoints`], computed once (an integrator asks at every step).
    breaks: Vec<f64>,
}

impl Reference {
    /// A reference from segments traversed one after another.
    ///
    /// # Errors
    /// [`ControlError::BadPath`] for a non-positive duration or a bad path.
    pub fn new(segments: Vec<Segment>) -> Result<Self, ControlError> {
        if segments.is_empty() {
            return Err(ControlError::TooFewPoints {
                kind: "reference",
                min: 1,
                got: 0,
            });
        }
        let mut starts = Vec::with_capacity(segments.len());
        let mut t = 0.0;
        for s in &segments {
            if !(s.duration_s > 0.0 && s.duration_s.is_finite()) {
                return Err(ControlError::BadPath {
                    field: "duration_s",
                    reason: "must be positive",
                    value: s.duration_s,
                });
            }
            s.path.validate()?;
            s.scaling.validate()?;
            starts.push(t);
            t += s.duration_s;
        }
        let breaks = breakpoints_of(&segments, &starts);
        Ok(Self {
            segments,
            starts,
            breaks,
        })
    }

    /// The paper's circle (`docs/model.md` §8.4): centre (0.30, 0.20), radius 0.07, clockwise from the
    /// leftmost point, `β(t) = π − 2π·σ(t/T)` with cubic σ and `T = 2π·0.07/0.2` s.
    pub fn paper_circle() -> Self {
        use crate::paper;
        let path = Primitive::Arc {
            centre: paper::CIRCLE_CENTRE_M,
            radius: paper::CIRCLE_RADIUS_M,
            start_angle: paper::CIRCLE_START_ANGLE_RAD,
            sweep: -std::f64::consts::TAU,
        };
        Self::new(vec![Segment {
            duration_s: path.length() / paper::MEAN_SPEED_M_S,
            path,
            scaling: TimeScaling::Cubic,
        }])
        .expect("the paper's circle is a valid reference")
    }

    /// A polyline through `points`, each segment traversed rest-to-rest with `scaling`, the
    /// durations proportional to the segment lengths at mean speed `speed_m_s`.
    ///
    /// # Errors
    /// [`ControlError::TooFewPoints`] or [`ControlError::BadPath`].
    pub fn polyline(
        points: &[[f64; 2]],
        scaling: TimeScaling,
        speed_m_s: f64,
    ) -> Result<Self, ControlError> {
        if points.len() < 2 {
            return Err(ControlError::TooFewPoints {
                kind: "polyline",
                min: 2,
                got: points.len(),
            });
        }
        if !(speed_m_s > 0.0 && speed_m_s.is_finite()) {
            return Err(ControlError::BadPath {
                field: "mean_speed_m_s",
                reason: "must be positive",
                value: speed_m_s,
            });
        }
        let mut segs = Vec::new();
        for w in points.windows(2) {
            let path = Primitive::Line {
                from: w[0],
                to: w[1],
            };
            let len = path.length();
            if len <= 1e-12 {
                return Err(ControlError::BadPath {
                    field: "points",
                    reason: "consecutive points must differ",
                    value: len,
                });
            }
            segs.push(Segment {
                path,
                scaling,
                duration_s: len / speed_m_s,
            });
        }
        Self::new(segs)
    }

    /// The segments.
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// Total duration of the motion, seconds (the reference holds still afterwards).
    pub fn duration_s(&self) -> f64 {
        let last = self.segments.len() - 1;
        self.starts[last] + self.segments[last].duration_s
    }

    /// `r1d`, `ṙ1d`, `r̈1d` at time `t` (held at the start before 0 and at the end after);
    /// at a jump of r̈1d, the value just after it.
    pub fn at(&self, t: f64) -> RefPoint {
        self.at_side(t, Side::Right)
    }

    /// As [`Reference::at`], choosing the one-sided limit at a jump of r̈1d (an integrator
    /// stage that ends exactly on a breakpoint needs the value from before).
    pub fn at_side(&self, t: f64, side: Side) -> RefPoint {
        let k = match side {
            Side::Right => self.starts.iter().rposition(|&s| s <= t),
            Side::Left => self.starts.iter().rposition(|&s| s < t),
        }
        .unwrap_or_default();
        let seg = &self.segments[k];
        let big_t = seg.duration_s;
        let u = (t - self.starts[k]) / big_t;
        let (s, ds, dds) = seg.scaling.eval_side(u, side);
        let (p, dp, ddp) = seg.path.eval(s);
        let sd = ds / big_t;
        let sdd = dds / (big_t * big_t);
        RefPoint {
            r: Vector2::new(p[0], p[1]),
            v: Vector2::new(dp[0] * sd, dp[1] * sd),
            a: Vector2::new(
                ddp[0] * sd * sd + dp[0] * sdd,
                ddp[1] * sd * sd + dp[1] * sdd,
            ),
        }
    }

    /// The times in `(0, duration]` where r̈1d jumps (segment ends, trapezoid switches), in
    /// order. A fixed-step integrator splits its steps there.
    #[inline]
    pub fn breakpoints(&self) -> &[f64] {
        &self.breaks
    }

    /// Reads points from CSV text (`x_m,y_m` per line; a header line and `#` comments are
    /// skipped) for a spline path.
    ///
    /// # Errors
    /// [`ControlError::BadCsv`] naming the line.
    pub fn read_csv_points(text: &str) -> Result<Vec<[f64; 2]>, ControlError> {
        let mut pts = Vec::new();
        for (i, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            if fields.len() < 2 {
                return Err(ControlError::BadCsv {
                    line: i + 1,
                    reason: "expected two columns x_m,y_m",
                });
            }
            match (fields[0].parse::<f64>(), fields[1].parse::<f64>()) {
                (Ok(x), Ok(y)) if x.is_finite() && y.is_finite() => pts.push([x, y]),
                _ if pts.is_empty() && i == 0 => continue, // header
                _ => {
                    return Err(ControlError::BadCsv {
                        line: i + 1,
                        reason: "not two finite numbers",
                    });
                }
            }
        }
        Ok(pts)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const U_RANGE: std::ops::Range<f64> = 0.001..0.999;

    fn check_rates(r: &Reference, t: f64) {
        // Central differences: error ~ h²·r''' ~ 1e-10 at h = 1e-5 for these smooth paths;
        // rounding ~ eps·|r|/h ~ 1e-11.
        let h = 1e-5;
        let (a, b, c) = (r.at(t - h), r.at(t), r.at(t + h));
        let v_fd = (c.r - a.r) / (2.0 * h);
        let a_fd = (c.v - a.v) / (2.0 * h);
        assert!(
            (v_fd - b.v).amax() <= 1e-6 * (1.0 + b.v.amax()),
            "{t}: {v_fd} vs {}",
            b.v
        );
        assert!(
            (a_fd - b.a).amax() <= 1e-5 * (1.0 + b.a.amax()),
            "{t}: {a_fd} vs {}",
            b.a
        );
    }

    proptest! {
        #[test]
        fn paper_circle_rates_match_finite_differences(u in U_RANGE) {
            let r = Reference::paper_circle();
            check_rates(&r, u * r.duration_s());
        }

        #[test]
        fn quintic_and_trapezoid_rates_match_finite_differences(u in U_RANGE) {
            for scaling in [TimeScaling::Quintic, TimeScaling::Trapezoidal { accel_fraction: 0.3 }] {
                let r = Reference::new(vec![Segment {
                    path: Primitive::Arc { centre: [0.3, 0.2], radius: 0.05, start_angle: 0.0, sweep: 3.0 },
                    scaling,
                    duration_s: 1.5,
                }]).unwrap();
                let t = u * 1.5;
                // skip the trapezoid's acceleration switch points, where r̈ jumps
                if (u - 0.3).abs() > 1e-3 && (u - 0.7).abs() > 1e-3 {
                    check_rates(&r, t);
                }
            }
        }

        #[test]
        fn spline_passes_through_its_points_and_has_fd_rates(u in U_RANGE) {
            let pts = [[0.25, 0.2], [0.3, 0.25], [0.35, 0.2], [0.3, 0.15], [0.28, 0.18]];
            let sp = Spline::new(&pts).unwrap();
            for (k, p) in pts.iter().enumerate() {
                let (q, _, _) = sp.eval(sp.knots[k]);
                prop_assert!((q[0] - p[0]).abs() < 1e-14 && (q[1] - p[1]).abs() < 1e-14);
            }
            let r = Reference::new(vec![Segment { path: Primitive::Spline(sp), scaling: TimeScaling::Quintic, duration_s: 2.0 }]).unwrap();
            check_rates(&r, u * 2.0);
        }
    }

    #[test]
    fn paper_circle_starts_left_goes_clockwise_and_closes() {
        let r = Reference::paper_circle();
        let s = r.at(0.0);
        assert!((s.r - Vector2::new(0.23, 0.20)).amax() < 1e-15);
        assert_eq!(s.v, Vector2::zeros());
        // Clockwise from the leftmost point: first moves up (+y).
        assert!(r.at(0.05).r.y > 0.20);
        let e = r.at(r.duration_s());
        assert!((e.r - s.r).amax() < 1e-14);
        assert!((r.duration_s() - 2.0 * std::f64::consts::PI * 0.07 / 0.2).abs() < 1e-15);
        // Holds the end point afterwards.
        assert_eq!(r.at(2.5).v, Vector2::zeros());
        assert_eq!(r.at(2.5).a, Vector2::zeros());
        // At T: from the left the cubic's σ''(1) = −6, from the right the hold's zero.
        let big_t0 = r.duration_s();
        assert_eq!(r.at_side(big_t0, Side::Right).a, Vector2::zeros());
        let left = r.at_side(big_t0, Side::Left).a.norm();
        let expected_end = 0.07 * std::f64::consts::TAU * 6.0 / (big_t0 * big_t0);
        assert!(
            (left - expected_end).abs() < 1e-12,
            "{left} vs {expected_end}"
        );
        assert_eq!(r.breakpoints(), [big_t0]);
        // The start is the motion's own one-sided acceleration (cubic: σ''(0) = 6), not the
        // hold's zero: an integrator's first stage sits exactly at t = 0.
        let big_t = r.duration_s();
        let expected = 0.07 * std::f64::consts::TAU * 6.0 / (big_t * big_t);
        assert!(
            (s.a.norm() - expected).abs() < 1e-12,
            "{} vs {expected}",
            s.a.norm()
        );
    }

    #[test]
    fn trapezoid_breakpoints_and_sides() {
        let r = Reference::new(vec![Segment {
            path: Primitive::Line {
                from: [0.2, 0.2],
                to: [0.3, 0.2],
            },
            scaling: TimeScaling::Trapezoidal {
                accel_fraction: 0.25,
            },
            duration_s: 2.0,
        }])
        .unwrap();
        assert_eq!(r.breakpoints(), [0.5, 1.5, 2.0]);
        // At the end of the acceleration phase: accelerating from the left, cruising from the right.
        assert!(r.at_side(0.5, Side::Left).a.x > 0.0);
        assert_eq!(r.at_side(0.5, Side::Right).a.x, 0.0);
        assert_eq!(r.at_side(1.5, Side::Left).a.x, 0.0);
        assert!(r.at_side(1.5, Side::Right).a.x < 0.0);
        // Positions and speeds agree from both sides.
        for t in [0.5, 1.5, 2.0] {
            let (a, b) = (r.at_side(t, Side::Left), r.at_side(t, Side::Right));
            assert!(
                (a.r - b.r).amax() < 1e-15 && (a.v - b.v).amax() < 1e-15,
                "{t}"
            );
        }
    }

    #[test]
    fn bad_inputs_are_typed_errors() {
        assert!(matches!(
            Reference::polyline(&[[0.0, 0.0]], TimeScaling::Cubic, 0.1),
            Err(ControlError::TooFewPoints { .. })
        ));
        assert!(Reference::polyline(&[[0.0, 0.0], [0.0, 0.0]], TimeScaling::Cubic, 0.1).is_err());
        assert!(Spline::new(&[[0.0, f64::NAN], [1.0, 1.0]]).is_err());
        assert!(matches!(
            Reference::read_csv_points("x,y\n1,2\n3,abc\n"),
            Err(ControlError::BadCsv { line: 3, .. })
        ));
        assert_eq!(
            Reference::read_csv_points("x_m,y_m\n# c\n1,2\n3,4\n").unwrap(),
            vec![[1.0, 2.0], [3.0, 4.0]]
        );
    }
}
