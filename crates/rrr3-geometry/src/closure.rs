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
    let mut j = Matrix4x3::zeros();
    let d = |i: usize| {
        let p = perp(t.e(i));
        [m.l(i) * p[0], m.l(i) * p[1]]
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
    let mut j = Matrix4::zeros();
    let a = m.a();
    let pa = perp(t.e(6));
    let pa2 = perp(t.e_alpha_2pi3());
    let d = |i: usize| {
        let p = perp(t.e(3 + i));
        [m.r(i) * p[0], m.r(i) * p[1]]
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
/// With per-leg passive lengths, `det Jηφ = −a·r1·r2·r3·S` (eq. 36, sign fixed by SPEC §5).
#[inline]
pub fn singularity_s(t: &Trig) -> f64 {
    let (s1a, s23, s12, sa3) = s_terms(t);
    s1a.0 * s23.0 + s12.0 * sa3.0
}

/// `(sin, cos)` of `φ1 − α`, `φ2 − φ3`, `φ1 − φ2`, `α + 2π/3 − φ3`, from cached trig.
#[inline]
fn s_terms(t: &Trig) -> ((f64, f64), (f64, f64), (f64, f64), (f64, f64)) {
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
    (sub(3, 6), sub(4, 5), sub(3, 4), sa3)
}

/// `∂S/∂φ_p` (1×4), columns `φ1, φ2, φ3, α`.
#[inline]
pub fn ds_dphi(t: &Trig) -> RowVector4<f64> {
    let ((s1a, c1a), (s23, c23), (s12, c12), (sa3, ca3)) = s_terms(t);
    RowVector4::new(
        c1a * s23 + c12 * sa3,
        s1a * c23 - c12 * sa3,
        -s1a * c23 - s12 * ca3,
        -c1a * s23 + s12 * ca3,
    )
}

/// Which scale the artificial potential uses (SPEC §7).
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

/// The platform centroid `pc`, the tracked point (SPEC §2).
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
