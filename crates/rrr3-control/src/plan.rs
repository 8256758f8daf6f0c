//! An orientation plan: a C²-smooth profile `α(t)` handed to the [`crate::Planned`]
//! controller as data.
//!
//! The plan is a clamped cubic spline through `(t_i, α_i)` knots (zero slope at both ends,
//! so that it starts from rest and joins the hold after the motion with a continuous rate).
//! Before the first knot and after the last it holds the end value with zero rate and
//! acceleration. The layer does not know where the knots come from (the corridor of
//! `rrr3-analysis` is one source); it only evaluates them.

use crate::ControlError;

/// `α(t)` as a clamped cubic spline (C² inside the knot span).
#[derive(Debug, Clone, PartialEq)]
pub struct AlphaPlan {
    t: Vec<f64>,
    a: Vec<f64>,
    /// Second derivatives at the knots.
    m: Vec<f64>,
}

/// One evaluation of an [`AlphaPlan`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AlphaRef {
    /// α, radians.
    pub alpha_rad: f64,
    /// α̇, rad/s.
    pub rate_rad_s: f64,
    /// α̈, rad/s².
    pub accel_rad_s2: f64,
}

impl AlphaPlan {
    /// The plan through `times_s` (strictly increasing) and `alphas_rad` (unwrapped: a plan
    /// may run past ±π), with zero slope at both ends.
    ///
    /// # Errors
    /// [`ControlError::TooFewPoints`] for fewer than 2 knots or unequal lengths,
    /// [`ControlError::BadPath`] for a non-finite value or times that do not increase.
    pub fn new(times_s: &[f64], alphas_rad: &[f64]) -> Result<Self, ControlError> {
        let n = times_s.len();
        if n < 2 || alphas_rad.len() != n {
            return Err(ControlError::TooFewPoints {
                kind: "orientation plan",
                min: 2,
                got: n.min(alphas_rad.len()),
            });
        }
        if let Some(&v) = times_s.iter().chain(alphas_rad).find(|v| !v.is_finite()) {
            return Err(ControlError::BadPath {
                field: "orientation plan",
                reason: "must be finite",
                value: v,
            });
        }
        if let Some(w) = times_s.windows(2).find(|w| !(w[1] > w[0])) {
            return Err(ControlError::BadPath {
                field: "orientation plan times",
                reason: "must increase strictly",
                value: w[1],
            });
        }
        let m = clamped_second_derivatives(times_s, alphas_rad);
        Ok(Self {
            t: times_s.to_vec(),
            a: alphas_rad.to_vec(),
            m,
        })
    }

    /// A plan that holds `alpha_rad` for ever.
    pub fn constant(alpha_rad: f64) -> Self {
        Self {
            t: vec![0.0, 1.0],
            a: vec![alpha_rad; 2],
            m: vec![0.0; 2],
        }
    }

    /// The knot span `[t_first, t_last]`, seconds.
    pub fn span_s(&self) -> (f64, f64) {
        (self.t[0], self.t[self.t.len() - 1])
    }

    /// The knots `(t_i, α_i)`.
    pub fn knots(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.t.iter().copied().zip(self.a.iter().copied())
    }

    /// α, α̇, α̈ at time `t` (held outside the knot span).
    pub fn at(&self, t: f64) -> AlphaRef {
        let n = self.t.len();
        if !(t > self.t[0]) {
            return AlphaRef {
                alpha_rad: self.a[0],
                ..AlphaRef::default()
            };
        }
        if t >= self.t[n - 1] {
            return AlphaRef {
                alpha_rad: self.a[n - 1],
                ..AlphaRef::default()
            };
        }
        // Knot interval by bisection.
        let k = self.t.partition_point(|&x| x <= t).clamp(1, n - 1) - 1;
        let h = self.t[k + 1] - self.t[k];
        let (u, w) = ((self.t[k + 1] - t) / h, (t - self.t[k]) / h);
        let (m0, m1) = (self.m[k], self.m[k + 1]);
        let (a0, a1) = (self.a[k], self.a[k + 1]);
        let h2 = h * h;
        AlphaRef {
            alpha_rad: u * a0 + w * a1 + h2 / 6.0 * ((u * u * u - u) * m0 + (w * w * w - w) * m1),
            rate_rad_s: (a1 - a0) / h
                + h / 6.0 * (-(3.0 * u * u - 1.0) * m0 + (3.0 * w * w - 1.0) * m1),
            accel_rad_s2: u * m0 + w * m1,
        }
    }
}

/// Second derivatives of the cubic spline through `(x, y)` with zero first derivative at
/// both ends (the tridiagonal system solved by the Thomas algorithm).
fn clamped_second_derivatives(x: &[f64], y: &[f64]) -> Vec<f64> {
    let n = x.len();
    let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    // Rows: 0 and n−1 are the end conditions s'(x0) = 0, s'(x_{n−1}) = 0.
    let mut sub = vec![0.0; n];
    let mut diag = vec![0.0; n];
    let mut sup = vec![0.0; n];
    let mut rhs = vec![0.0; n];
    diag[0] = h[0] / 3.0;
    sup[0] = h[0] / 6.0;
    rhs[0] = (y[1] - y[0]) / h[0];
    for i in 1..n - 1 {
        sub[i] = h[i - 1] / 6.0;
        diag[i] = (h[i - 1] + h[i]) / 3.0;
        sup[i] = h[i] / 6.0;
        rhs[i] = (y[i + 1] - y[i]) / h[i] - (y[i] - y[i - 1]) / h[i - 1];
    }
    sub[n - 1] = h[n - 2] / 6.0;
    diag[n - 1] = h[n - 2] / 3.0;
    rhs[n - 1] = -(y[n - 1] - y[n - 2]) / h[n - 2];
    for i in 1..n {
        let w = sub[i] / diag[i - 1];
        diag[i] -= w * sup[i - 1];
        rhs[i] -= w * rhs[i - 1];
    }
    let mut m = vec![0.0; n];
    m[n - 1] = rhs[n - 1] / diag[n - 1];
    for i in (0..n - 1).rev() {
        m[i] = (rhs[i] - sup[i] * m[i + 1]) / diag[i];
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_knots_with_zero_end_slopes_and_holds_outside() {
        let t: Vec<f64> = (0..9).map(|i| 0.1 * i as f64).collect();
        let a: Vec<f64> = t.iter().map(|x| (3.0 * x).sin() + 4.0).collect();
        let p = AlphaPlan::new(&t, &a).unwrap();
        for (ti, ai) in t.iter().zip(&a) {
            assert!((p.at(*ti).alpha_rad - ai).abs() < 1e-14);
        }
        // Zero rate at the ends (clamped), from inside.
        assert!(p.at(1e-12).rate_rad_s.abs() < 1e-9);
        assert!(p.at(0.8 - 1e-12).rate_rad_s.abs() < 1e-9);
        let before = p.at(-1.0);
        let after = p.at(2.0);
        assert_eq!(before.alpha_rad, a[0]);
        assert_eq!(after.alpha_rad, a[8]);
        assert_eq!((after.rate_rad_s, after.accel_rad_s2), (0.0, 0.0));
    }

    #[test]
    fn rate_and_acceleration_match_finite_differences() {
        let t: Vec<f64> = (0..12)
            .map(|i| 0.05 * i as f64 + 0.01 * (i * i) as f64)
            .collect();
        let a: Vec<f64> = t.iter().map(|x| (5.0 * x).cos() * 2.0).collect();
        let p = AlphaPlan::new(&t, &a).unwrap();
        let h = 1e-5;
        for k in 1..60 {
            let x = t[0] + (t[11] - t[0]) * k as f64 / 60.0;
            let r = p.at(x);
            let fd1 = (p.at(x + h).alpha_rad - p.at(x - h).alpha_rad) / (2.0 * h);
            let fd2 = (p.at(x + h).rate_rad_s - p.at(x - h).rate_rad_s) / (2.0 * h);
            // central differences: O(h²·|α'''|) truncation plus O(ε/h) rounding
            assert!((r.rate_rad_s - fd1).abs() < 1e-6, "{x}");
            assert!((r.accel_rad_s2 - fd2).abs() < 1e-5, "{x}");
        }
        // C²: the second derivative is continuous across knots.
        for ti in &t[1..11] {
            let l = p.at(ti - 1e-12).accel_rad_s2;
            let r = p.at(ti + 1e-12).accel_rad_s2;
            assert!((l - r).abs() < 1e-6, "{ti}");
        }
    }

    #[test]
    fn bad_knots_are_typed_errors() {
        assert!(matches!(
            AlphaPlan::new(&[0.0], &[1.0]),
            Err(ControlError::TooFewPoints { .. })
        ));
        assert!(matches!(
            AlphaPlan::new(&[0.0, 0.0], &[1.0, 2.0]),
            Err(ControlError::BadPath { .. })
        ));
        assert!(matches!(
            AlphaPlan::new(&[0.0, 1.0], &[f64::NAN, 2.0]),
            Err(ControlError::BadPath { .. })
        ));
    }
}
