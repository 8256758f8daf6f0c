//! Loop closure η(q) (eqs. 1–4), its first partial derivatives, and the singularity
//! function S (eq. 37).
//!
//! The partials `Jηθ` and `Jηφ` live here (not in the velocity layer) because Newton's
//! method for forward kinematics needs them.

use nalgebra::{Matrix4, Matrix4x3, RowVector4, Vector4};

use crate::{Configuration, Manipulator, Trig};

/// `e'(x) = de/dx = (−sin x, cos x)` from a cached `e(x)`.
#[inline]
pub fn perp(e: [f64; 2]) -> [f64; 2] {
    [-e[1], e[0]]
}

/// The loop-closure residual η(q) (eqs. 1–4), metres.
///
/// `η12 = b1 + l1 e(θ1) + r1 e(φ1) + a e(α) − b2 − l2 e(θ2) − r2 e(φ2)` and
/// `η34 = b2 + l2 e(θ2) + r2 e(φ2) + a e(α + 2π/3) − b3 − l3 e(θ3) − r3 e(φ3)`.
#[inline]
pub fn eta(m: &Manipulator, t: &Trig) -> Vector4<f64> {
    let a = m.a();
    let ea = t.e(6);
    let ea2 = t.e_alpha_2pi3();
    let mut out = Vector4::zeros();
    for c in 0..2 {
        let leg = |i: usize| m.base(i)[c] + m.l(i) * t.e(i)[c] + m.r(i) * t.e(3 + i)[c];
        out[c] = leg(0) + a * ea[c] - leg(1);
        out[2 + c] = leg(1) + a * ea2[c] - leg(2);
    }
    out
}

/// Max-norm of η at a configuration (the loop residual reported everywhere), metres.
pub fn loop_residual(m: &Manipulator, q: &Configuration) -> f64 {
    eta(m, &Trig::new(q)).amax()
}

/// `Jηθ = ∂η/∂θ` (4×3).
#[inline]
pub fn j_eta_theta(m: &Manipulator, t: &Trig) -> Matrix4x3<f64> {
    j_eta_theta_of([m.l(0), m.l(1), m.l(2)], t)
}

/// [`j_eta_theta`] from the active lengths `l` alone.
#[inline]
pub fn j_eta_theta_of(l: [f64; 3], t: &Trig) -> Matrix4x3<f64> {
    let mut j = Matrix4x3::zeros();
    let d = |i: usize| {
        let p = perp(t.e(i));
        [l[i] * p[0], l[i] * p[1]]
    };
    let (d0, d1, d2) = (d(0), d(1), d(2));
    for c in 0..2 {
        j[(c, 0)] = d0[c];
        j[(c, 1)] = -d1[c];
        j[(2 + c, 1)] = d1[c];
        j[(2 + c, 2)] = -d2[c];
    }
    j
}

/// `Jηφ = ∂η/∂φ_p` (4×4), columns `φ1, φ2, φ3, α`.
#[inline]
pub fn j_eta_phi(m: &Manipulator, t: &Trig) -> Matrix4<f64> {
    j_eta_phi_of([m.r(0), m.r(1), m.r(2)], m.a(), t)
}

/// [`j_eta_phi`] from the passive lengths `r` and the platform side `a` alone.
#[inline]
pub fn j_eta_phi_of(r: [f64; 3], a: f64, t: &Trig) -> Matrix4<f64> {
    let mut j = Matrix4::zeros();
    let pa = perp(t.e(6));
    let pa2 = perp(t.e_alpha_2pi3());
    let d = |i: usize| {
        let p = perp(t.e(3 + i));
        [r[i] * p[0], r[i] * p[1]]
    };
    let (d0, d1, d2) = (d(0), d(1), d(2));
    for c in 0..2 {
        j[(c, 0)] = d0[c];
        j[(c, 1)] = -d1[c];
        j[(2 + c, 1)] = d1[c];
        j[(2 + c, 2)] = -d2[c];
        j[(c, 3)] = a * pa[c];
        j[(2 + c, 3)] = a * pa2[c];
    }
    j
}

/// The singularity function (eq. 37):
/// `S = sin(φ1 − α)·sin(φ2 − φ3) + sin(φ1 − φ2)·sin(α + 2π/3 − φ3)`.
///
/// With per-leg passive lengths, `det Jηφ = −a·r1·r2·r3·S` (eq. 36; the sign: `docs/model.md` §4.1).
#[inline]
pub fn singularity_s(t: &Trig) -> f64 {
    let [s1a, s23, s12, sa3] = s_terms(t);
    s1a.0 * s23.0 + s12.0 * sa3.0
}

/// `(sin, cos)` of `φ1 − α`, `φ2 − φ3`, `φ1 − φ2`, `α + 2π/3 − φ3`, from cached trig.
#[inline]
fn s_terms(t: &Trig) -> [SinCos; 4] {
    let sub = |i: usize, j: usize| {
        (
            t.s[i] * t.c[j] - t.c[i] * t.s[j],
            t.c[i] * t.c[j] + t.s[i] * t.s[j],
        )
    };
    let ea2 = t.e_alpha_2pi3();
    let sa3 = (
        ea2[1] * t.c[5] - ea2[0] * t.s[5],
        ea2[0] * t.c[5] + ea2[1] * t.s[5],
    );
    [sub(3, 6), sub(4, 5), sub(3, 4), sa3]
}

/// `(sin, cos)` of one angle difference.
type SinCos = (f64, f64);

/// `∂S/∂φ_p` (1×4), columns `φ1, φ2, φ3, α`.
#[inline]
pub fn ds_dphi(t: &Trig) -> RowVector4<f64> {
    let [(s1a, c1a), (s23, c23), (s12, c12), (sa3, ca3)] = s_terms(t);
    RowVector4::new(
        c1a * s23 + c12 * sa3,
        s1a * c23 - c12 * sa3,
        -s1a * c23 - s12 * ca3,
        -c1a * s23 + s12 * ca3,
    )
}

/// Which scale the artificial potential uses (`docs/model.md` §4.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum PotentialScale {
    /// `P = |det Jηφ| = a·r1·r2·r3·|S|`: the scale consistent with the paper's figures 6–10
    /// (the paper preset).
    #[default]
    DetJEtaPhi,
    /// `P = |S|`: eq. 38 as printed.
    S,
}

impl PotentialScale {
    /// The factor multiplying `|S|`.
    #[inline]
    pub fn factor(self, m: &Manipulator) -> f64 {
        match self {
            PotentialScale::DetJEtaPhi => m.det_scale(),
            PotentialScale::S => 1.0,
        }
    }
}

/// The artificial potential `P` (eq. 38) at the chosen scale.
#[inline]
pub fn potential(m: &Manipulator, t: &Trig, scale: PotentialScale) -> f64 {
    scale.factor(m) * singularity_s(t).abs()
}

/// Platform vertex `p_i` as reached through leg `i`: `b_i + l_i e(θ_i) + r_i e(φ_i)`.
#[inline]
pub fn vertex_through_leg(m: &Manipulator, t: &Trig, i: usize) -> [f64; 2] {
    let b = m.base(i);
    let (et, ep) = (t.e(i), t.e(3 + i));
    [
        b[0] + m.l(i) * et[0] + m.r(i) * ep[0],
        b[1] + m.l(i) * et[1] + m.r(i) * ep[1],
    ]
}

/// Elbow (active–passive joint) of leg `i`: `b_i + l_i e(θ_i)`.
#[inline]
pub fn elbow(m: &Manipulator, t: &Trig, i: usize) -> [f64; 2] {
    let b = m.base(i);
    let et = t.e(i);
    [b[0] + m.l(i) * et[0], b[1] + m.l(i) * et[1]]
}

/// A point given in the platform frame, placed through leg 1 (`p1 + R(α)·local`).
#[inline]
pub fn platform_point(m: &Manipulator, t: &Trig, local: [f64; 2]) -> [f64; 2] {
    let p1 = vertex_through_leg(m, t, 0);
    let (c, s) = (t.c[6], t.s[6]);
    [
        p1[0] + c * local[0] - s * local[1],
        p1[1] + s * local[0] + c * local[1],
    ]
}

/// The platform centroid `pc`, the tracked point (`docs/model.md` §1.2).
#[inline]
pub fn centroid(m: &Manipulator, t: &Trig) -> [f64; 2] {
    platform_point(m, t, m.centroid_local())
}

/// The pose `(pc, α)` of a configuration.
pub fn pose_of(m: &Manipulator, q: &Configuration) -> crate::Pose {
    let t = Trig::new(q);
    let pc = centroid(m, &t);
    crate::Pose {
        x_m: pc[0],
        y_m: pc[1],
        alpha_rad: q.alpha,
    }
}

/// Type-I (loss-type) singularity measure: `min_i |sin(φ_i − θ_i)|`; zero when a leg is
/// stretched out or folded.
#[inline]
pub fn type_i_measure(t: &Trig) -> f64 {
    (0..3)
        .map(|i| (t.s[3 + i] * t.c[i] - t.c[3 + i] * t.s[i]).abs())
        .fold(f64::INFINITY, f64::min)
}

/// A closed-form solver for `Jηφ·x = b`, exploiting the sparsity of Jηφ (φ1 appears only in
/// η12, φ3 only in η34).
///
/// With `u_i = e'(φ_i)`, `u_a = e'(α)`, `u_b = e'(α + 2π/3)` the system is
/// `r1 u1 x1 − r2 u2 x2 + a u_a x4 = b12` and `r2 u2 x2 − r3 u3 x3 + a u_b x4 = b34`.
/// Crossing the first with `u1` and the second with `u3` removes `x1` and `x3` and leaves a
/// 2×2 system in `(x2, x4)` whose determinant is `a·r2·S`; `x1`, `x3` follow by projection.
/// About ten times cheaper than a pivoted 4×4 LU, and exact to rounding.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PassiveSolver {
    u: [[f64; 2]; 5],
    r: [f64; 3],
    a: f64,
    /// Inverse of the reduced 2×2 matrix, row-major.
    inv: [f64; 4],
    /// The singularity function S at the configuration.
    pub s: f64,
}

#[inline]
fn cross(u: [f64; 2], v: [f64; 2]) -> f64 {
    u[0] * v[1] - u[1] * v[0]
}

impl PassiveSolver {
    /// Prepares the solver at a configuration; `None` when `|S| < s_threshold`.
    #[inline]
    pub fn new(m: &Manipulator, t: &Trig, s_threshold: f64) -> Option<Self> {
        let s = singularity_s(t);
        if !(s.abs() >= s_threshold) {
            return None;
        }
        let u = [
            perp(t.e(3)),
            perp(t.e(4)),
            perp(t.e(5)),
            perp(t.e(6)),
            perp(t.e_alpha_2pi3()),
        ];
        let (r, a) = ([m.r(0), m.r(1), m.r(2)], m.a());
        let m00 = -r[1] * cross(u[0], u[1]);
        let m01 = a * cross(u[0], u[3]);
        let m10 = r[1] * cross(u[2], u[1]);
        let m11 = a * cross(u[2], u[4]);
        let det = m00 * m11 - m01 * m10;
        if !(det.abs() > 0.0 && det.is_finite()) {
            return None;
        }
        let inv = [m11 / det, -m01 / det, -m10 / det, m00 / det];
        Some(Self { u, r, a, inv, s })
    }

    /// Solves `Jηφ·x = b`.
    #[inline]
    pub fn solve(&self, b: &Vector4<f64>) -> Vector4<f64> {
        let [u1, u2, u3, ua, ub] = self.u;
        let b12 = [b[0], b[1]];
        let b34 = [b[2], b[3]];
        let c1 = cross(u1, b12);
        let c3 = cross(u3, b34);
        let x2 = self.inv[0] * c1 + self.inv[1] * c3;
        let x4 = self.inv[2] * c1 + self.inv[3] * c3;
        let (r, a) = (self.r, self.a);
        let w1 = [
            b12[0] + r[1] * u2[0] * x2 - a * ua[0] * x4,
            b12[1] + r[1] * u2[1] * x2 - a * ua[1] * x4,
        ];
        let w3 = [
            b34[0] - r[1] * u2[0] * x2 - a * ub[0] * x4,
            b34[1] - r[1] * u2[1] * x2 - a * ub[1] * x4,
        ];
        let x1 = (u1[0] * w1[0] + u1[1] * w1[1]) / r[0];
        let x3 = -(u3[0] * w3[0] + u3[1] * w3[1]) / r[2];
        Vector4::new(x1, x2, x3, x4)
    }

    /// Solves `Jηφ·X = B` for three right-hand sides (e.g. `B = Jηθ`).
    #[inline]
    pub fn solve3(&self, b: &nalgebra::Matrix4x3<f64>) -> nalgebra::Matrix4x3<f64> {
        let mut x = nalgebra::Matrix4x3::zeros();
        for c in 0..3 {
            let col = self.solve(&b.column(c).into_owned());
            x.set_column(c, &col);
        }
        x
    }
}

#[cfg(test)]
mod solver_tests {
    use super::*;
    use crate::{Pose, WorkingMode, inverse_kinematics};

    #[test]
    fn closed_form_solve_matches_lu() {
        let m = Manipulator::paper();
        for (k, mode) in WorkingMode::all().into_iter().enumerate() {
            let pose = Pose {
                x_m: 0.23 + 0.01 * k as f64,
                y_m: 0.2,
                alpha_rad: 0.1 * k as f64 - 0.3,
            };
            let Ok(q) = inverse_kinematics(&m, &pose, mode) else {
                continue;
            };
            let t = Trig::new(&q);
            let j = j_eta_phi(&m, &t);
            let solver = PassiveSolver::new(&m, &t, 1e-10).unwrap();
            let b = Vector4::new(0.3, -0.7, 1.1, 0.2);
            let x = solver.solve(&b);
            // Residual relative to |J|·|x| + |b|: a backward-stable solve leaves ~1e-16 of it.
            let res = (j * x - b).amax();
            assert!(
                res <= 1e-14 * (j.amax() * x.amax() + b.amax()),
                "{mode}: {res:e}"
            );
            let x_lu = j.lu().solve(&b).unwrap();
            assert!((x - x_lu).amax() <= 1e-11 * x_lu.amax(), "{mode}");
        }
    }
}
