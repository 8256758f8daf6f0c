//! Forward kinematics: every assembly mode from an exact univariate reduction, and branch
//! following along a motion (`docs/model.md` §2.3–2.4).
//!
//! # The reduction
//! Write the platform as `p1 = (x, y)` and `p_j = p1 + R(α) v_j` with `v_j` the vertices in
//! the platform frame, and the elbows `A_i = b_i + l_i e(θ_i)`. The three leg equations
//! `|p_i − A_i|² = r_i²`, differenced against the first, are linear in `p1` with coefficients
//! linear in `(cos α, sin α)`. Cramer's rule gives `p1 = (N_x, N_y)/D` (quadratic forms), and
//! the first leg's equation becomes `F = (N_x − A1x D)² + (N_y − A1y D)² − r1² D² = 0`, a quartic
//! form in `(cos α, sin α)`. With `α = α0 + 2·atan(t)` this is a polynomial of degree 8 in `t`
//! that carries the factor `1 + t²` (the isotropic directions) once: dividing it out leaves
//! the degree-6 polynomial of eq. 9. Its roots are the eigenvalues of the companion matrix
//! (faer). The shift `α0` (0 unless the leading coefficient is too small) keeps `t = ∞`,
//! i.e. `α = α0 + π`, away from every root, so no root can hide at infinity.
//! Each real root is polished by Newton on η and kept only if `|η|∞ ≤ 1e-12`.

use faer::Mat;
use nalgebra::{Vector3, Vector4};

use crate::closure::{PassiveSolver, eta, j_eta_theta, singularity_s};
use crate::{BranchJumpKind, Configuration, GeometryError, Manipulator, Trig, WorkingMode};

/// A solution is accepted when the max-norm of η is at most this, metres.
pub const FK_ACCEPT_RESIDUAL_M: f64 = 1e-12;
/// Two solutions whose passive angles all agree to this many radians are the same.
pub const FK_DEDUPE_RAD: f64 = 1e-7;
/// Eigenvalues with `|Im t| ≤ this·(1 + |t|)` are tried as real roots (Newton decides).
pub const FK_IMAG_TOL: f64 = 1e-3;

/// One assembly mode found by [`forward_kinematics_all`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FkSolution {
    /// The configuration (θ as given, φ and α solved).
    pub config: Configuration,
    /// The working mode `sign(sin(φ_i − θ_i))`.
    pub mode: WorkingMode,
    /// The singularity function S (eq. 37).
    pub s: f64,
    /// `|η|∞` after polishing, metres.
    pub residual: f64,
    /// The platform centroid.
    pub centroid_m: [f64; 2],
}

/// Diagnostics of one [`forward_kinematics_all`] call.
#[derive(Debug, Clone, PartialEq)]
pub struct FkAllInfo {
    /// Degree of the polynomial whose roots were taken (6 after deflation, 8 if the factor
    /// `1 + t²` could not be divided out cleanly).
    pub degree: usize,
    /// The shift α0 of the half-angle substitution, radians.
    pub alpha_shift_rad: f64,
    /// How many eigenvalues were near enough to the real axis to be tried.
    pub candidates: usize,
    /// Coefficients of the polynomial (lowest degree first).
    pub coefficients: Vec<f64>,
}

// ---- small polynomial helpers (coefficients lowest degree first) ----

fn pmul<const A: usize, const B: usize, const C: usize>(a: &[f64; A], b: &[f64; B]) -> [f64; C] {
    let mut out = [0.0; C];
    for i in 0..A {
        for j in 0..B {
            out[i + j] += a[i] * b[j];
        }
    }
    out
}

fn psub<const N: usize>(a: &[f64; N], b: &[f64; N]) -> [f64; N] {
    let mut o = [0.0; N];
    for i in 0..N {
        o[i] = a[i] - b[i];
    }
    o
}

fn pscale<const N: usize>(a: &[f64; N], k: f64) -> [f64; N] {
    let mut o = *a;
    o.iter_mut().for_each(|x| *x *= k);
    o
}

/// `k0 + kc·cos β + ks·sin β` times `(1 + t²)`, with `t = tan(β/2)`.
fn lin(k0: f64, kc: f64, ks: f64) -> [f64; 3] {
    [k0 + kc, 2.0 * ks, k0 - kc]
}

/// The degree-8 numerator of `F(α0 + 2 atan t)·(1 + t²)⁴` (lowest degree first).
pub fn fk_polynomial_deg8(m: &Manipulator, theta: &Vector3<f64>, alpha0: f64) -> [f64; 9] {
    let elbow = |i: usize| {
        let b = m.base(i);
        let (s, c) = theta[i].sin_cos();
        [b[0] + m.l(i) * c, b[1] + m.l(i) * s]
    };
    let a1 = elbow(0);
    let (s0, c0) = alpha0.sin_cos();
    let mut ax = [[0.0; 3]; 2];
    let mut ay = [[0.0; 3]; 2];
    let mut rhs = [[0.0; 3]; 2];
    for (k, j) in [1usize, 2].into_iter().enumerate() {
        let aj = elbow(j);
        let v = m.vertex(j);
        let w = [c0 * v[0] - s0 * v[1], s0 * v[0] + c0 * v[1]];
        let r1 = m.r(0);
        let rj = m.r(j);
        let kj = rj * rj - r1 * r1 - (w[0] * w[0] + w[1] * w[1]) - (aj[0] * aj[0] + aj[1] * aj[1])
            + (a1[0] * a1[0] + a1[1] * a1[1]);
        ax[k] = lin(2.0 * (a1[0] - aj[0]), 2.0 * w[0], -2.0 * w[1]);
        ay[k] = lin(2.0 * (a1[1] - aj[1]), 2.0 * w[1], 2.0 * w[0]);
        rhs[k] = lin(
            kj,
            2.0 * (aj[0] * w[0] + aj[1] * w[1]),
            2.0 * (aj[1] * w[0] - aj[0] * w[1]),
        );
    }
    let d: [f64; 5] = psub(&pmul(&ax[0], &ay[1]), &pmul(&ax[1], &ay[0]));
    let nx: [f64; 5] = psub(&pmul(&rhs[0], &ay[1]), &pmul(&rhs[1], &ay[0]));
    let ny: [f64; 5] = psub(&pmul(&ax[0], &rhs[1]), &pmul(&ax[1], &rhs[0]));
    let gx = psub(&nx, &pscale(&d, a1[0]));
    let gy = psub(&ny, &pscale(&d, a1[1]));
    let r1 = m.r(0);
    let f1: [f64; 9] = pmul(&gx, &gx);
    let f2: [f64; 9] = pmul(&gy, &gy);
    let f3: [f64; 9] = pmul(&d, &d);
    let mut f = [0.0; 9];
    for i in 0..9 {
        f[i] = f1[i] + f2[i] - r1 * r1 * f3[i];
    }
    f
}

/// Divides `f` by `1 + t²`; returns the quotient and the remainder's max-abs coefficient.
fn deflate_isotropic(f: &[f64; 9]) -> ([f64; 7], f64) {
    // f = (t² + 1)·q + (r1 t + r0), highest degree first synthetic division.
    let mut q = [0.0; 7];
    let mut rem = *f;
    for k in (2..9).rev() {
        let c = rem[k];
        q[k - 2] = c;
        rem[k] = 0.0;
        rem[k - 2] -= c;
    }
    (q, rem[0].abs().max(rem[1].abs()))
}

fn max_abs(c: &[f64]) -> f64 {
    c.iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// Real roots (with a tolerance, see [`FK_IMAG_TOL`]) of a polynomial, lowest degree first.
fn real_roots(c: &[f64]) -> Result<Vec<f64>, GeometryError> {
    let mut n = c.len() - 1;
    let scale = max_abs(c);
    while n > 0 && c[n].abs() <= 1e-14 * scale {
        n -= 1;
    }
    if n == 0 {
        return Ok(Vec::new());
    }
    let lead = c[n];
    let comp = Mat::<f64>::from_fn(n, n, |i, j| {
        if j == n - 1 {
            -c[i] / lead
        } else if i == j + 1 {
            1.0
        } else {
            0.0
        }
    });
    let eig = comp
        .eigenvalues()
        .map_err(|_| GeometryError::EigenFailed { degree: n })?;
    Ok(eig
        .iter()
        .filter(|z| z.im.abs() <= FK_IMAG_TOL * (1.0 + z.re.abs()))
        .map(|z| z.re)
        .collect())
}

/// Newton's method on η over `φ_p` at fixed θ. Returns the configuration and `|η|∞`.
fn newton_polish(
    m: &Manipulator,
    start: &Configuration,
    tol: f64,
    max_iter: usize,
) -> (Configuration, f64, usize) {
    let mut q = *start;
    let mut t = Trig::new(&q);
    let mut r = eta(m, &t);
    let mut it = 0;
    while r.amax() > tol && it < max_iter {
        let Some(solver) = PassiveSolver::new(m, &t, 0.0) else {
            break;
        };
        let dx = solver.solve(&r);
        q = q.with_phi_p(&(q.phi_p() - dx));
        t = Trig::new(&q);
        r = eta(m, &t);
        it += 1;
    }
    (q, r.amax(), it)
}

fn angle_close(a: f64, b: f64, tol: f64) -> bool {
    crate::wrap_angle(a - b).abs() <= tol
}

/// All real assembly modes for given active angles θ, sorted by α.
///
/// # Errors
/// [`GeometryError::NonFiniteInput`] for NaN θ, [`GeometryError::EigenFailed`] if the
/// eigenvalue solver fails.
pub fn forward_kinematics_all(
    m: &Manipulator,
    theta: &Vector3<f64>,
) -> Result<(Vec<FkSolution>, FkAllInfo), GeometryError> {
    for k in 0..3 {
        if !theta[k].is_finite() {
            return Err(GeometryError::NonFiniteInput {
                what: "theta",
                value: theta[k],
            });
        }
    }
    let (alpha0, f) = shifted_polynomial(m, theta);
    let (q6, rem) = deflate_isotropic(&f);
    let (coeffs, degree): (Vec<f64>, usize) = if rem <= 1e-9 * max_abs(&f) {
        (q6.to_vec(), 6)
    } else {
        (f.to_vec(), 8)
    };
    let roots = if max_abs(&coeffs) == 0.0 {
        Vec::new()
    } else {
        real_roots(&coeffs)?
    };
    let candidates = roots.len();

    let elbow = |i: usize| {
        let b = m.base(i);
        let (s, c) = theta[i].sin_cos();
        [b[0] + m.l(i) * c, b[1] + m.l(i) * s]
    };
    let el = [elbow(0), elbow(1), elbow(2)];
    let mut sols: Vec<FkSolution> = Vec::new();
    for t in roots {
        let start = start_at_root(m, theta, &el, alpha0 + 2.0 * t.atan());
        if let Some(sol) = polished_solution(m, &start, &sols) {
            sols.push(sol);
        }
    }
    sols.sort_by(|a, b| a.config.alpha.total_cmp(&b.config.alpha));
    Ok((
        sols,
        FkAllInfo {
            degree,
            alpha_shift_rad: alpha0,
            candidates,
            coefficients: coeffs,
        },
    ))
}

/// The degree-8 polynomial in `t = tan((α − α0)/2)` with the shift α0 chosen so that
/// `t = ∞` is far from a root (its leading coefficient not small against the others).
fn shifted_polynomial(m: &Manipulator, theta: &Vector3<f64>) -> (f64, [f64; 9]) {
    let mut best: Option<(f64, [f64; 9], f64)> = None;
    for alpha0 in [0.0, 1.1, 2.3, -0.7, 0.4] {
        let f = fk_polynomial_deg8(m, theta, alpha0);
        let ratio = f[8].abs() / max_abs(&f).max(f64::MIN_POSITIVE);
        if best.as_ref().is_none_or(|b| ratio > b.2) {
            best = Some((alpha0, f, ratio));
        }
        if ratio > 1e-3 {
            break;
        }
    }
    let (alpha0, f, _) = best.expect("at least one shift was tried");
    (alpha0, f)
}

/// The configuration at a root's orientation α, elbows `el`: the first vertex p1 from the
/// two differenced loop equations (Cramer), then each φ_i from its vertex; Newton's start.
fn start_at_root(
    m: &Manipulator,
    theta: &Vector3<f64>,
    el: &[[f64; 2]; 3],
    alpha: f64,
) -> Configuration {
    let (sa, ca) = alpha.sin_cos();
    let mut rows = [[0.0; 3]; 2];
    for (k, j) in [1usize, 2].into_iter().enumerate() {
        let v = m.vertex(j);
        let w = [ca * v[0] - sa * v[1], sa * v[0] + ca * v[1]];
        let aj = el[j];
        let a1 = el[0];
        let rhs = m.r(j).powi(2) - m.r(0).powi(2) + (a1[0] * a1[0] + a1[1] * a1[1])
            - (v[0] * v[0] + v[1] * v[1])
            + 2.0 * (aj[0] * w[0] + aj[1] * w[1])
            - (aj[0] * aj[0] + aj[1] * aj[1]);
        rows[k] = [
            2.0 * (w[0] + a1[0] - aj[0]),
            2.0 * (w[1] + a1[1] - aj[1]),
            rhs,
        ];
    }
    let det = rows[0][0] * rows[1][1] - rows[1][0] * rows[0][1];
    let p1 = if det.abs() > 1e-14 {
        [
            (rows[0][2] * rows[1][1] - rows[1][2] * rows[0][1]) / det,
            (rows[0][0] * rows[1][2] - rows[1][0] * rows[0][2]) / det,
        ]
    } else {
        // Degenerate linear system: start Newton from the first elbow's circle.
        [el[0][0] + m.r(0), el[0][1]]
    };
    let mut phi = Vector3::zeros();
    for i in 0..3 {
        let v = m.vertex(i);
        let p = [p1[0] + ca * v[0] - sa * v[1], p1[1] + sa * v[0] + ca * v[1]];
        phi[i] = (p[1] - el[i][1]).atan2(p[0] - el[i][0]);
    }
    Configuration {
        theta: *theta,
        phi,
        alpha: crate::wrap_angle(alpha),
    }
}

/// Newton's polish of a root's start: the solution, or `None` if it does not close the
/// loop or repeats one of `found`.
fn polished_solution(
    m: &Manipulator,
    start: &Configuration,
    found: &[FkSolution],
) -> Option<FkSolution> {
    let (mut q, res, _) = newton_polish(m, start, 1e-15, 30);
    if !(res <= FK_ACCEPT_RESIDUAL_M) {
        return None;
    }
    for k in 0..3 {
        q.phi[k] = crate::wrap_angle(q.phi[k]);
    }
    q.alpha = crate::wrap_angle(q.alpha);
    let dup = found.iter().any(|s| {
        (0..3).all(|k| angle_close(s.config.phi[k], q.phi[k], FK_DEDUPE_RAD))
            && angle_close(s.config.alpha, q.alpha, FK_DEDUPE_RAD)
    });
    if dup {
        return None;
    }
    let tr = Trig::new(&q);
    Some(FkSolution {
        config: q,
        mode: WorkingMode::of(&q),
        s: singularity_s(&tr),
        residual: eta(m, &tr).amax(),
        centroid_m: crate::closure::centroid(m, &tr),
    })
}

/// Options of [`follow_branch`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BranchOptions {
    /// Newton stops when `|η|∞` is at most this, metres.
    pub tol_m: f64,
    /// Newton iterations per attempt.
    pub max_iter: usize,
    /// A Newton correction larger than this fraction of the predicted change of φ_p (plus
    /// [`BranchOptions::correction_floor_rad`]) is taken as a possible jump: the step is
    /// split in two and tried again.
    pub max_correction_ratio: f64,
    /// Absolute allowance on the correction, radians.
    pub correction_floor_rad: f64,
    /// How many times a step may be halved.
    pub max_halvings: u32,
    /// Below this `|S|` the predictor (which inverts Jηφ) refuses: type-II singularity.
    pub s_threshold: f64,
    /// With a [`Predictor`] that carries the start's cosines and sines, rotate them by the
    /// predicted increment instead of calling `sin_cos` (exact to rounding; see
    /// [`Trig::rotate`]). On by default; the simulation turns it off at the end of every
    /// 256th step, so that rounding cannot accumulate from step to step over a long run.
    pub incremental_trig: bool,
}

impl Default for BranchOptions {
    fn default() -> Self {
        Self {
            tol_m: 1e-13,
            max_iter: 12,
            max_correction_ratio: 0.25,
            correction_floor_rad: 1e-6,
            max_halvings: 12,
            s_threshold: SINGULAR_S_THRESHOLD,
            incremental_trig: true,
        }
    }
}

/// Default `|S|` below which Jηφ is treated as singular (its condition number then exceeds
/// about 1e10 at the paper's scale).
pub const SINGULAR_S_THRESHOLD: f64 = 1e-10;

/// Diagnostics of one [`follow_branch`] call.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FkInfo {
    /// Newton iterations summed over all sub-steps.
    pub iterations: usize,
    /// Final `|η|∞`, metres.
    pub residual_m: f64,
    /// How many times the step was halved.
    pub halvings: u32,
}

/// Branch-following forward kinematics: from a solved configuration `prev`, the solution
/// on the same branch at active angles `theta`.
///
/// The predictor is `φ_p + Jφθ·Δθ` (eq. 12); Newton on η corrects it. A step that changes the
/// working mode, flips the sign of S, or needs a correction out of proportion to the
/// predicted change is halved and retried; when halving cannot rescue it the error says why.
///
/// # Errors
/// [`GeometryError::Singular`] when `|S| <` the threshold at a predictor point,
/// [`GeometryError::NotConverged`], [`GeometryError::BranchJump`].
pub fn follow_branch(
    m: &Manipulator,
    prev: &Configuration,
    theta: &Vector3<f64>,
    opts: &BranchOptions,
) -> Result<(Configuration, FkInfo), GeometryError> {
    let mut info = FkInfo::default();
    let (q, _) = follow_rec(m, prev, None, theta, opts, 0, &mut info)?;
    Ok((q, info))
}

/// As [`follow_branch`], also returning the cosines and sines of the solution (those of
/// Newton's last iterate, rotated from the start's: exact to rounding, see [`Trig::rotate`]),
/// so that the caller need not call `sin_cos` again.
///
/// # Errors
/// As [`follow_branch`].
pub fn follow_branch_trig(
    m: &Manipulator,
    prev: &Configuration,
    theta: &Vector3<f64>,
    opts: &BranchOptions,
) -> Result<(Configuration, Trig, FkInfo), GeometryError> {
    let mut info = FkInfo::default();
    let (q, t) = follow_rec(m, prev, None, theta, opts, 0, &mut info)?;
    Ok((q, t, info))
}

/// The rate map at a solved configuration, known to the caller, that the branch follower
/// may use as its predictor instead of recomputing it.
#[derive(Debug, Clone, Copy)]
pub struct Predictor<'a> {
    /// `Jφθ = −Jηφ⁻¹·Jηθ` at the start configuration.
    pub j_phi_theta: &'a nalgebra::Matrix4x3<f64>,
    /// S at the start configuration.
    pub s: f64,
    /// Working mode at the start configuration.
    pub mode: WorkingMode,
    /// Cosines and sines at the start configuration.
    pub trig: &'a Trig,
}

/// As [`follow_branch`], with the start configuration's `Jφθ` supplied (the hot path: an
/// integrator evaluates several stages from one step start), and returning the cosines and
/// sines of the solution so the caller need not recompute them.
///
/// # Errors
/// As [`follow_branch`].
pub fn follow_branch_with(
    m: &Manipulator,
    prev: &Configuration,
    predictor: Predictor<'_>,
    theta: &Vector3<f64>,
    opts: &BranchOptions,
) -> Result<(Configuration, Trig, FkInfo), GeometryError> {
    let mut info = FkInfo::default();
    let (q, t) = follow_rec(m, prev, Some(predictor), theta, opts, 0, &mut info)?;
    Ok((q, t, info))
}

fn follow_rec(
    m: &Manipulator,
    prev: &Configuration,
    predictor: Option<Predictor<'_>>,
    theta: &Vector3<f64>,
    opts: &BranchOptions,
    depth: u32,
    info: &mut FkInfo,
) -> Result<(Configuration, Trig), GeometryError> {
    match follow_once(m, prev, predictor, theta, opts, info) {
        Ok(q) => Ok(q),
        Err(e) => {
            if depth >= opts.max_halvings || matches!(e, GeometryError::Singular { .. }) {
                return Err(e);
            }
            info.halvings += 1;
            // θ is an angle: split the shortest way round (θ and θ + 2π are the same joint).
            let mid = prev.theta + (theta - prev.theta).map(crate::wrap_angle) * 0.5;
            let (qm, _) = follow_rec(m, prev, predictor, &mid, opts, depth + 1, info)?;
            follow_rec(m, &qm, None, theta, opts, depth + 1, info)
        }
    }
}

#[inline]
// One piece on purpose (about 120 lines): it is the per-step hot path (predictor, Newton
// corrector, branch check). Split into a corrector and a check function it cost 0.15 % more
// instructions on `rrr3 run` (451.7 M -> 452.4 M, callgrind, release; 453.0 M with
// `#[inline(always)]`), for no change in results.
fn follow_once(
    m: &Manipulator,
    prev: &Configuration,
    predictor: Option<Predictor<'_>>,
    theta: &Vector3<f64>,
    opts: &BranchOptions,
    info: &mut FkInfo,
) -> Result<(Configuration, Trig), GeometryError> {
    let dtheta = (theta - prev.theta).map(crate::wrap_angle);
    // The start's trig when this call computed it afresh (no predictor given): rotating it by
    // the step is exact to rounding and cannot accumulate, so the predicted point needs no
    // new sin_cos.
    let mut fresh_start: Option<Trig> = None;
    let (dphi, s_before, mode_before) = match predictor {
        Some(p) => (p.j_phi_theta * dtheta, p.s, p.mode),
        None => {
            let tp = Trig::new(prev);
            let s_before = singularity_s(&tp);
            let singular = GeometryError::Singular {
                s_value: s_before,
                threshold: opts.s_threshold,
            };
            if !(s_before.abs() >= opts.s_threshold) {
                return Err(singular);
            }
            let Some(solver) = PassiveSolver::new(m, &tp, opts.s_threshold) else {
                return Err(singular);
            };
            let x = solver.solve(&(j_eta_theta(m, &tp) * dtheta));
            fresh_start = Some(tp);
            (-x, s_before, WorkingMode::of_trig(&tp))
        }
    };
    if !(s_before.abs() >= opts.s_threshold) {
        return Err(GeometryError::Singular {
            s_value: s_before,
            threshold: opts.s_threshold,
        });
    }
    let predicted: Vector4<f64> = prev.phi_p() + dphi;
    let mut q = Configuration {
        theta: *theta,
        phi: Vector3::new(predicted[0], predicted[1], predicted[2]),
        alpha: predicted[3],
    };
    let start_trig = match (predictor, &fresh_start) {
        (Some(p), _) if opts.incremental_trig => Some(p.trig),
        (None, Some(t)) => Some(t),
        _ => None,
    };
    let mut t = match start_trig {
        Some(start) => {
            let mut t = *start;
            for k in 0..3 {
                t.rotate(k, q.theta[k], dtheta[k]);
                t.rotate(3 + k, q.phi[k], dphi[k]);
            }
            t.rotate(6, q.alpha, dphi[3]);
            t
        }
        _ => Trig::new(&q),
    };
    let mut r = eta(m, &t);
    let mut it = 0;
    while r.amax() > opts.tol_m {
        if it >= opts.max_iter || !r.amax().is_finite() {
            return Err(GeometryError::NotConverged {
                iterations: it,
                residual: r.amax(),
            });
        }
        let Some(solver) = PassiveSolver::new(m, &t, 0.0) else {
            return Err(GeometryError::NotConverged {
                iterations: it,
                residual: r.amax(),
            });
        };
        let dx = solver.solve(&r);
        let p = q.phi_p() - dx;
        q.phi = Vector3::new(p[0], p[1], p[2]);
        q.alpha = p[3];
        // Newton corrections are tiny (≈1e-8 rad from a good predictor): rotate the cached
        // values (exact to rounding), or call sin_cos for a large one.
        for k in 0..3 {
            t.rotate(3 + k, q.phi[k], -dx[k]);
        }
        t.rotate(6, q.alpha, -dx[3]);
        r = eta(m, &t);
        it += 1;
    }
    info.iterations += it;
    info.residual_m = r.amax();
    let correction = (q.phi_p() - predicted).amax();
    let s_after = singularity_s(&t);
    let mode_after = WorkingMode::of_trig(&t);
    let allowed = opts.max_correction_ratio * dphi.amax() + opts.correction_floor_rad;
    // Copy-only fields: building this error (and discarding it when the step is halved)
    // does not allocate.
    let kind = if s_before.signum() != s_after.signum() {
        Some(BranchJumpKind::SignOfS)
    } else if mode_before != mode_after {
        Some(BranchJumpKind::WorkingMode)
    } else if correction > allowed {
        Some(BranchJumpKind::Correction)
    } else {
        None
    };
    if let Some(kind) = kind {
        return Err(GeometryError::BranchJump {
            kind,
            s_before,
            s_after,
            modes_before: mode_before,
            modes_after: mode_after,
            correction_rad: correction,
        });
    }
    Ok((q, t))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Pose, inverse_kinematics};

    #[test]
    fn degree8_polynomial_carries_the_isotropic_factor() {
        let m = Manipulator::paper();
        for th in [[0.3, 1.9, -2.0], [-0.5, 1.2, 3.0], [1.0, 2.0, -1.5]] {
            let f = fk_polynomial_deg8(&m, &Vector3::from(th), 0.0);
            let (_, rem) = deflate_isotropic(&f);
            assert!(
                rem <= 1e-12 * max_abs(&f),
                "remainder {rem:e} vs {:e}",
                max_abs(&f)
            );
        }
    }

    #[test]
    fn paper_start_pose_has_exactly_two_assembly_modes_and_contains_ik() {
        let m = Manipulator::paper();
        let pose = Pose {
            x_m: 0.23,
            y_m: 0.20,
            alpha_rad: 0.0,
        };
        let q = inverse_kinematics(&m, &pose, WorkingMode::PAPER).unwrap();
        let (sols, info) = forward_kinematics_all(&m, &q.theta).unwrap();
        assert_eq!(info.degree, 6);
        assert_eq!(sols.len(), 2, "{sols:?}");
        assert!(
            sols.iter()
                .any(|s| (s.config.alpha - 0.0).abs() < 1e-9 && s.mode == WorkingMode::PAPER)
        );
    }
}
