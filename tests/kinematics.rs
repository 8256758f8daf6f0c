//! Property tests of the kinematics layers (geometry and velocity) through the umbrella crate.
//!
//! Every analytic derivative is checked against central finite differences, with tolerances
//! written from machine epsilon and the step (error of a central difference:
//! `h²·|f'''|/6 + noise/h`); the invariants `Jηq·Jqθ = 0` and `det Jηφ = −a·r³·S` are
//! checked to rounding; forward kinematics is checked against inverse kinematics and against
//! an independent brute-force count of assembly modes; branch following, the paper's start
//! pose and the typed errors have their own tests.

use std::f64::consts::PI;
use std::ops::Range;

use nalgebra::{Matrix4, SMatrix, Vector2, Vector3, Vector4};
use proptest::prelude::*;
use rrr3::geometry::closure::{
    self, centroid, ds_dphi, eta, j_eta_phi, j_eta_theta, loop_residual, singularity_s,
};
use rrr3::geometry::{
    BranchOptions, Configuration, GeometryError, Leg, Manipulator, Pose, PotentialScale,
    REACH_SLACK_M, TWO_PI_3, Trig, WorkingMode, follow_branch, forward_kinematics_all,
    inverse_kinematics, wrap_angle,
};
use rrr3::velocity::{BodyId, Kinematics, PointChain, S_THRESHOLD, VelocityError, VelocitySet};

// ---------------------------------------------------------------------------------------------
// Ranges of the random inputs
// ---------------------------------------------------------------------------------------------

/// Centroid x of random poses, metres: the paper's workspace region (its circle is centred at
/// (0.30, 0.20) with radius 0.07).
const X_RANGE: Range<f64> = 0.15..0.40;
/// Centroid y of random poses, metres.
const Y_RANGE: Range<f64> = 0.05..0.35;
/// Platform orientation of random poses, radians (the paper's α(t) stays within ±1.1).
const ALPHA_RANGE: Range<f64> = -1.2..1.2;
/// Active angles drawn with no regard to reachability, radians.
const THETA_RANGE: Range<f64> = -PI..PI;
/// Active rates, rad/s.
const THETA_DOT_RANGE: Range<f64> = -1.0..1.0;
/// Coordinates of a body point in its body frame, metres (the links are 0.25 and 0.167 m).
const LOCAL_RANGE: Range<f64> = -0.1..0.3;
/// Wide pose region for the reachability test, metres (the base triangle has side 0.54).
const WIDE_XY_RANGE: Range<f64> = -0.5..1.0;
/// Any orientation, radians.
const ANY_ALPHA_RANGE: Range<f64> = -PI..PI;

/// Smallest `|S|` of a "regular" test configuration. `|S|` ranges up to about 1.5 in this
/// region; at 0.05, `‖Jηφ⁻¹‖` stays below about 10³ so finite differences stay meaningful.
const S_MIN: f64 = 0.05;
/// Smallest type-I measure `min |sin(φi − θi)|` of a regular configuration: the IK's `acos`
/// loses accuracy like `ε/|sin|` near stretched or folded legs.
const TYPE_I_MIN: f64 = 0.05;

// ---------------------------------------------------------------------------------------------
// Error scales
// ---------------------------------------------------------------------------------------------

const EPS: f64 = f64::EPSILON;

/// Sum of the magnitudes of the terms of one component of η for the paper's manipulator:
/// `|b2| + |b3| + 2l + 2r + a ≈ 2.05 m` (the η34 row, the larger one). Rounding η costs at
/// most a few ulps of this.
fn eta_term_sum(m: &Manipulator) -> f64 {
    let nb = |i: usize| m.base(i)[0].hypot(m.base(i)[1]);
    let legs = m.l(0) + m.l(1) + m.l(2) + m.r(0) + m.r(1) + m.r(2);
    (nb(0) + nb(1)).max(nb(1) + nb(2)) + legs + m.a()
}

/// Rounding bound of one evaluation of η, metres: seven summed terms, each a length times a
/// `sin`/`cos` correct to an ulp, so `γ₈ = 8ε` times the term sum (≈ 3.6e-15 m here).
fn eta_roundoff(m: &Manipulator) -> f64 {
    8.0 * EPS * eta_term_sum(m)
}

/// Branch-following options for finite differences: Newton down to the rounding floor of η
/// (the default 1e-13 m would put up to `‖Jηφ⁻¹‖·1e-13` of noise into φ).
fn tight_branch(m: &Manipulator) -> BranchOptions {
    BranchOptions {
        tol_m: eta_roundoff(m),
        ..BranchOptions::default()
    }
}

/// The standard bound on rounding in a product of matrices with inner dimension ≤ 7, doubled
/// for the LU backward error of the solve that made one factor (`Jφθ`), and doubled again for
/// pivot growth: `γ` factor applied to `|A|·|B|`.
const PRODUCT_EPS_FACTOR: f64 = 32.0;

/// Safety factor on the Richardson estimate of the truncation error: the estimate
/// `|D(2h) − D(h)|/3` is exact up to `O(h⁴)` terms and its own rounding.
const RICHARDSON_SAFETY: f64 = 4.0;

/// Step for finite differences of closed-form trigonometric sums (η, S, point positions),
/// radians: about `(3·noise/|f'''|)^(1/3)` with `noise ≈ 3.6e-15 m`, `|f'''| ≈ 0.25 m`,
/// where truncation and rounding balance.
const H_CLOSED_FORM: f64 = 3e-5;
/// Step in θ for finite differences through branch-following FK, radians. The FK result
/// carries `‖Jηφ⁻¹‖·3.6e-15` rad of noise (at most 7e-13 over these tests), so noise/h stays
/// below about 3e-8, while the truncation `h²|φ'''|/6` is estimated per case by Richardson
/// (over these tests noise and truncation each make about half of the tolerance).
const H_FK: f64 = 3e-5;

/// Smallest `|θ̇|∞` of a test motion, rad/s (a time step is divided by it).
const THETA_DOT_MIN: f64 = 1e-2;

/// Time step for differences along the motion `θ + t·θ̇`: the active angles move by at most
/// `H_FK`, so truncation (∝ `h²|θ̇|⁴`) and noise/h (∝ `|θ̇|²`) both scale like `J̇·θ̇`.
fn fk_time_step(theta_dot: &Vector3<f64>) -> f64 {
    H_FK / theta_dot.amax().max(THETA_DOT_MIN)
}

/// Conditioning of Jηφ at a configuration, to scale the noise of FK-derived quantities.
#[derive(Debug, Clone, Copy)]
struct Conditioning {
    /// `‖Jηφ⁻¹‖∞`, rad per metre.
    inv_norm: f64,
    /// `κ∞(Jηφ)`.
    kappa: f64,
    /// Noise in φ_p of a converged FK solution: `‖Jηφ⁻¹‖∞·(η rounding) + rounding of the
    /// angle update (4 ulps of π)`, radians.
    phi_noise: f64,
}

impl Conditioning {
    fn at(m: &Manipulator, q: &Configuration) -> Self {
        let j = j_eta_phi(m, &Trig::new(q));
        let inv = j.try_inverse().expect("regular configuration");
        let inv_norm = inf_norm(&inv);
        let kappa = inf_norm(&j) * inv_norm;
        Self {
            inv_norm,
            kappa,
            phi_noise: inv_norm * eta_roundoff(m) + 4.0 * EPS * PI,
        }
    }
    /// Relative noise of a quantity computed by solving with Jηφ at an FK solution: the LU
    /// solve (`16ε` backward error) and the φ noise (a relative change of Jηφ of the same
    /// size, since `∂(r·e'(φ))/∂φ` has the magnitude of `r·e'(φ)`), both amplified by κ.
    fn rel_noise_solved(&self) -> f64 {
        self.kappa * (16.0 * EPS + self.phi_noise)
    }
}

fn inf_norm<const R: usize, const C: usize>(a: &SMatrix<f64, R, C>) -> f64 {
    (0..R)
        .map(|i| (0..C).map(|j| a[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Central differences of `f` at steps `h` and `2h`: returns `D(h) = [f(h) − f(−h)]/(2h)` and
/// the Richardson estimate `|D(2h) − D(h)|/3` of its truncation error `h²·|f'''|/6`.
fn central_diff<const R: usize, const C: usize>(
    f: impl Fn(f64) -> SMatrix<f64, R, C>,
    h: f64,
) -> (SMatrix<f64, R, C>, SMatrix<f64, R, C>) {
    let d1 = (f(h) - f(-h)) / (2.0 * h);
    let d2 = (f(2.0 * h) - f(-2.0 * h)) / (4.0 * h);
    let est = (d2 - d1).abs() / 3.0;
    (d1, est)
}

/// Checks `|analytic − fd| ≤ RICHARDSON_SAFETY·(truncation estimate + noise/h)` entrywise,
/// where `noise` bounds the error of one evaluation of f.
fn check_fd<const R: usize, const C: usize>(
    what: &str,
    analytic: &SMatrix<f64, R, C>,
    fd: &(SMatrix<f64, R, C>, SMatrix<f64, R, C>),
    noise: f64,
    h: f64,
) -> Result<(), TestCaseError> {
    let (d, est) = fd;
    for i in 0..R {
        for j in 0..C {
            let err = (analytic[(i, j)] - d[(i, j)]).abs();
            let tol = RICHARDSON_SAFETY * (est[(i, j)] + noise / h);
            prop_assert!(
                err <= tol,
                "{what}[{i},{j}]: analytic {:.12e} vs FD {:.12e}, error {err:.3e} > tol {tol:.3e}",
                analytic[(i, j)],
                d[(i, j)]
            );
        }
    }
    Ok(())
}

/// Checks `|analytic − fd| ≤ bound` entrywise for an a-priori bound.
fn check_bound<const R: usize, const C: usize>(
    what: &str,
    analytic: &SMatrix<f64, R, C>,
    fd: &SMatrix<f64, R, C>,
    bound: f64,
) -> Result<(), TestCaseError> {
    for i in 0..R {
        for j in 0..C {
            let err = (analytic[(i, j)] - fd[(i, j)]).abs();
            prop_assert!(
                err <= bound,
                "{what}[{i},{j}]: analytic {:.12e} vs FD {:.12e}, error {err:.3e} > {bound:.3e}",
                analytic[(i, j)],
                fd[(i, j)]
            );
        }
    }
    Ok(())
}

/// Central-difference error bound for a closed form: truncation `h²·|f'''|/6` plus rounding
/// `noise/h` (two evaluations, each off by at most `noise`, divided by `2h`).
fn closed_form_bound(h: f64, third_derivative: f64, noise: f64) -> f64 {
    h * h * third_derivative / 6.0 + noise / h
}

fn perturbed(q: &Configuration, k: usize, s: f64) -> Configuration {
    let mut v = q.q();
    v[k] += s;
    Configuration::from_q(&v)
}

/// Branch-following FK from `q` to active angles `theta`, to the rounding floor.
fn fk_from(m: &Manipulator, q: &Configuration, theta: &Vector3<f64>) -> Configuration {
    follow_branch(m, q, theta, &tight_branch(m))
        .expect("a small step from a regular configuration follows its branch")
        .0
}

fn angles_match(a: &Configuration, b: &Configuration, tol: f64) -> bool {
    (0..3).all(|k| {
        wrap_angle(a.theta[k] - b.theta[k]).abs() <= tol
            && wrap_angle(a.phi[k] - b.phi[k]).abs() <= tol
    }) && wrap_angle(a.alpha - b.alpha).abs() <= tol
}

fn max_angle_diff(a: &Vector4<f64>, b: &Vector4<f64>) -> f64 {
    (0..4)
        .map(|k| wrap_angle(a[k] - b[k]).abs())
        .fold(0.0, f64::max)
}

// ---------------------------------------------------------------------------------------------
// Strategies
// ---------------------------------------------------------------------------------------------

fn pose() -> impl Strategy<Value = Pose> {
    (X_RANGE, Y_RANGE, ALPHA_RANGE).prop_map(|(x_m, y_m, alpha_rad)| Pose {
        x_m,
        y_m,
        alpha_rad,
    })
}

fn working_mode() -> impl Strategy<Value = WorkingMode> {
    (0usize..8).prop_map(|k| WorkingMode::all()[k])
}

/// A reachable pose in any of the eight working modes with its IK configuration, kept only
/// away from both kinds of singularity (`|S| ≥ S_MIN`, type-I measure ≥ TYPE_I_MIN).
fn regular_config() -> impl Strategy<Value = (Pose, WorkingMode, Configuration)> {
    (pose(), working_mode()).prop_filter_map("unreachable or near a singularity", |(pose, mode)| {
        let m = Manipulator::paper();
        let q = inverse_kinematics(&m, &pose, mode).ok()?;
        let t = Trig::new(&q);
        (singularity_s(&t).abs() >= S_MIN && closure::type_i_measure(&t) >= TYPE_I_MIN)
            .then_some((pose, mode, q))
    })
}

/// Any reachable pose's IK configuration (singular or not).
fn reachable_config() -> impl Strategy<Value = Configuration> {
    (pose(), working_mode()).prop_filter_map("unreachable", |(pose, mode)| {
        inverse_kinematics(&Manipulator::paper(), &pose, mode).ok()
    })
}

fn theta_dot() -> impl Strategy<Value = Vector3<f64>> {
    (THETA_DOT_RANGE, THETA_DOT_RANGE, THETA_DOT_RANGE)
        .prop_map(|(a, b, c)| Vector3::new(a, b, c))
        .prop_filter("at rest", |v| v.amax() >= THETA_DOT_MIN)
}

fn local_point() -> impl Strategy<Value = [f64; 2]> {
    (LOCAL_RANGE, LOCAL_RANGE).prop_map(|(x, y)| [x, y])
}

// ---------------------------------------------------------------------------------------------
// Invariants
// ---------------------------------------------------------------------------------------------

/// `Jηq·Jqθ = 0` to the rounding of the product and of the solve that made Jφθ;
/// `det Jηφ = −a·r³·S` (eq. 36) to the rounding of a 4×4 determinant.
fn check_closure_invariants_hold(
    (_pose, md, q): (Pose, WorkingMode, Configuration),
) -> Result<(), TestCaseError> {
    let m = Manipulator::paper();
    let kin = Kinematics::new(&m, &q).unwrap();
    let jeq = kin.j_eta_q();
    let jqt = kin.j_q_theta();
    let prod = jeq * jqt;
    // |A|·|B| entrywise, times γ (see PRODUCT_EPS_FACTOR).
    let scale = (jeq.abs() * jqt.abs()).max();
    let tol = PRODUCT_EPS_FACTOR * EPS * scale;
    prop_assert!(
        prod.amax() <= tol,
        "|Jηq·Jqθ| = {:.3e} > {tol:.3e}",
        prod.amax()
    );

    // A perturbation δA of size c·n·ε·‖A‖ moves det A by at most ‖adj A‖·‖δA‖ ≤ ‖A‖³·‖δA‖
    // (Frobenius norms): 16ε·‖A‖_F⁴ with n = 4. S itself is rounded to a few ulps of its
    // two unit-bounded products: 8ε, times a·r³.
    let a_f = kin.j_eta_phi().norm();
    let tol_det = 16.0 * EPS * a_f.powi(4) + 8.0 * EPS * m.det_scale();
    let expected = -m.a() * m.r(0).powi(3) * kin.s();
    prop_assert!(
        (m.det_scale() - m.a() * m.r(0) * m.r(1) * m.r(2)).abs() <= 4.0 * EPS * m.det_scale()
    );
    for (name, det) in [
        ("Kinematics", kin.det_j_eta_phi()),
        ("nalgebra", kin.j_eta_phi().determinant()),
    ] {
        prop_assert!(
            (det - expected).abs() <= tol_det,
            "{name}: det {det:.15e} vs −a r³ S {expected:.15e} (tol {tol_det:.1e})"
        );
    }
    // The IK configuration closes the loops to the rounding of η.
    prop_assert!(loop_residual(&m, &q) <= eta_roundoff(&m));
    prop_assert_eq!(WorkingMode::of(&q), md);
    // Jqθ = [I3; Jφθ].
    prop_assert_eq!(
        jqt.fixed_view::<3, 3>(0, 0).into_owned(),
        nalgebra::Matrix3::identity()
    );
    prop_assert_eq!(
        jqt.fixed_view::<4, 3>(3, 0).into_owned(),
        *kin.j_phi_theta()
    );
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn closure_invariants_hold(config in regular_config()) {
        check_closure_invariants_hold(config)?;
    }
}

// ---------------------------------------------------------------------------------------------
// First derivatives
// ---------------------------------------------------------------------------------------------

/// Jηθ and Jηφ against central differences of η. Each η component depends on one
/// coordinate through a single term `L·e(x)`, so `|f'''| ≤ max L`; the rounding of η is
/// `eta_roundoff`.
fn check_eta_jacobians_match_central_differences(
    (_pose, _mode, q): (Pose, WorkingMode, Configuration),
) -> Result<(), TestCaseError> {
    let m = Manipulator::paper();
    let t = Trig::new(&q);
    let (jt, jp) = (j_eta_theta(&m, &t), j_eta_phi(&m, &t));
    let l_max = [m.l(0), m.l(1), m.l(2), m.r(0), m.r(1), m.r(2), m.a()]
        .into_iter()
        .fold(0.0, f64::max);
    let h = H_CLOSED_FORM;
    let bound = closed_form_bound(h, l_max, eta_roundoff(&m));
    for k in 0..7 {
        let fd = (eta(&m, &Trig::new(&perturbed(&q, k, h)))
            - eta(&m, &Trig::new(&perturbed(&q, k, -h))))
            / (2.0 * h);
        let col = if k < 3 {
            jt.column(k).into_owned()
        } else {
            jp.column(k - 3).into_owned()
        };
        check_bound(&format!("Jηq column {k}"), &col, &fd, bound)?;
    }
    Ok(())
}

/// ∂S/∂φ against central differences of S. S is a sum of two products of sines in which
/// each of φ1, φ2, φ3, α appears in at most one factor per product: `|S'''| ≤ 2`; S is
/// rounded to about 8 ulps of 1.
fn check_ds_dphi_matches_central_differences(
    (_pose, _mode, q): (Pose, WorkingMode, Configuration),
) -> Result<(), TestCaseError> {
    let t = Trig::new(&q);
    let g = ds_dphi(&t);
    let h = H_CLOSED_FORM;
    let bound = closed_form_bound(h, 2.0, 8.0 * EPS);
    for k in 0..4 {
        let fd = (singularity_s(&Trig::new(&perturbed(&q, 3 + k, h)))
            - singularity_s(&Trig::new(&perturbed(&q, 3 + k, -h))))
            / (2.0 * h);
        check_bound(
            &format!("∂S/∂φ[{k}]"),
            &SMatrix::<f64, 1, 1>::new(g[k]),
            &SMatrix::<f64, 1, 1>::new(fd),
            bound,
        )?;
    }
    // The closed form S itself, from the angles (eq. 37), to rounding.
    let (p1, p2, p3, a) = (q.phi[0], q.phi[1], q.phi[2], q.alpha);
    let s = (p1 - a).sin() * (p2 - p3).sin() + (p1 - p2).sin() * (a + TWO_PI_3 - p3).sin();
    prop_assert!(
        (s - singularity_s(&t)).abs() <= 16.0 * EPS,
        "S {s} vs {}",
        singularity_s(&t)
    );
    Ok(())
}

/// Jpq of points on every body against central differences of `PointChain::position` in
/// each coordinate of q. A point is `base + Σ L_k e(q_{c_k} + δ_k)` with one term per
/// coordinate: `|f'''| ≤ max L_k`, rounding ≤ 8ε·(|base| + Σ L_k).
fn check_point_jacobians_match_central_differences(
    (_pose, _mode, q): (Pose, WorkingMode, Configuration),
    locals: Vec<[f64; 2]>,
    through: usize,
) -> Result<(), TestCaseError> {
    let m = Manipulator::paper();
    let bodies = [
        BodyId::Active(Leg::One),
        BodyId::Active(Leg::Two),
        BodyId::Active(Leg::Three),
        BodyId::Passive(Leg::One),
        BodyId::Passive(Leg::Two),
        BodyId::Passive(Leg::Three),
        BodyId::Platform,
    ];
    let t = Trig::new(&q);
    let h = H_CLOSED_FORM;
    for (body, local) in bodies.into_iter().zip(&locals) {
        let p = PointChain::new(&m, body, *local, Leg::ALL[through]);
        let jac = p.jacobian(&t);
        let l_max = p.terms().iter().map(|c| c.length_m).fold(0.0, f64::max);
        let scale =
            p.base_m[0].hypot(p.base_m[1]) + p.terms().iter().map(|c| c.length_m).sum::<f64>();
        let bound = closed_form_bound(h, l_max, 8.0 * EPS * scale);
        for k in 0..7 {
            let pp = p.position(&Trig::new(&perturbed(&q, k, h)));
            let pm = p.position(&Trig::new(&perturbed(&q, k, -h)));
            let fd = Vector2::new(pp[0] - pm[0], pp[1] - pm[1]) / (2.0 * h);
            check_bound(
                &format!("Jpq {body:?} column {k}"),
                &jac.column(k).into_owned(),
                &fd,
                bound,
            )?;
        }
    }
    Ok(())
}

/// A platform point written through leg 1, 2 or 3 is the same point with the same task
/// Jacobian `Jpq·Jqθ`: the chains differ by combinations of η (so positions agree to the
/// loop residual) and their Jpq by combinations of rows of Jηq (so `Jpq·Jqθ` agrees to the
/// rounding of `Jηq·Jqθ`, see PRODUCT_EPS_FACTOR).
fn check_platform_points_agree_through_every_leg(
    (_pose, _mode, q): (Pose, WorkingMode, Configuration),
    local: [f64; 2],
) -> Result<(), TestCaseError> {
    let m = Manipulator::paper();
    let kin = Kinematics::new(&m, &q).unwrap();
    let jqt = kin.j_q_theta();
    let chains: Vec<PointChain> = Leg::ALL
        .into_iter()
        .map(|l| PointChain::new(&m, BodyId::Platform, local, l))
        .collect();
    let pos: Vec<[f64; 2]> = chains.iter().map(|c| c.position(kin.trig())).collect();
    let jpq: Vec<SMatrix<f64, 2, 7>> = chains.iter().map(|c| c.jacobian(kin.trig())).collect();
    let jt: Vec<_> = jpq.iter().map(|j| j * jqt).collect();
    let pos_tol = 2.0 * eta_roundoff(&m);
    let scale = jpq
        .iter()
        .map(|j| (j.abs() * jqt.abs()).max())
        .fold(0.0, f64::max)
        + (kin.j_eta_q().abs() * jqt.abs()).max();
    let j_tol = PRODUCT_EPS_FACTOR * EPS * scale;
    for i in 1..3 {
        for c in 0..2 {
            prop_assert!(
                (pos[i][c] - pos[0][c]).abs() <= pos_tol,
                "position through leg {}: {:?} vs {:?}",
                i + 1,
                pos[i],
                pos[0]
            );
        }
        prop_assert!(
            (jt[i] - jt[0]).amax() <= j_tol,
            "J through leg {}: diff {:.3e} > {j_tol:.3e}",
            i + 1,
            (jt[i] - jt[0]).amax()
        );
    }
    // The platform's own vertex p_i through leg i is `vertex_through_leg`.
    for i in 0..3 {
        let v = m.vertex(i);
        let p = PointChain::new(&m, BodyId::Platform, v, Leg::ALL[i]).position(kin.trig());
        let e = closure::vertex_through_leg(&m, kin.trig(), i);
        prop_assert!((p[0] - e[0]).abs() <= pos_tol && (p[1] - e[1]).abs() <= pos_tol);
    }
    // The centroid chain is the centroid.
    let c = PointChain::centroid(&m).position(kin.trig());
    let e = centroid(&m, kin.trig());
    prop_assert!((c[0] - e[0]).abs() <= pos_tol && (c[1] - e[1]).abs() <= pos_tol);
    Ok(())
}

/// `J̇ηq·q̇` against the derivative of `Jηq(q + s·q̇)·q̇` at s = 0 (q̇ fixed). Each term
/// `±L e'(x)·ẋ` has third s-derivative of size `L·|ẋ|⁴`, so `|f'''| ≤ ΣL·|q̇|∞⁴`; the step
/// is `H_CLOSED_FORM/|q̇|∞` so that the argument moves by at most `H_CLOSED_FORM`; the
/// product `Jηq·q̇` is rounded to `8ε·ΣL·|q̇|∞`.
fn check_jdot_eta_q_matches_central_differences(
    (_pose, _mode, q): (Pose, WorkingMode, Configuration),
    td: Vector3<f64>,
) -> Result<(), TestCaseError> {
    let m = Manipulator::paper();
    let kin = Kinematics::new(&m, &q).unwrap();
    let rates = kin.rates(&m, &td);
    let qd = rates.q_dot;
    let analytic = kin.jdot_eta_q_q_dot(&m, &qd);
    let w = qd.amax().max(1.0);
    let h = H_CLOSED_FORM / w;
    let f = |s: f64| {
        let qs = Configuration::from_q(&(q.q() + qd * s));
        let t = Trig::new(&qs);
        let mut j = SMatrix::<f64, 4, 7>::zeros();
        j.fixed_view_mut::<4, 3>(0, 0)
            .copy_from(&j_eta_theta(&m, &t));
        j.fixed_view_mut::<4, 4>(0, 3).copy_from(&j_eta_phi(&m, &t));
        j * qd
    };
    let fd = (f(h) - f(-h)) / (2.0 * h);
    let sum_l = eta_term_sum(&m);
    let bound = closed_form_bound(h, sum_l * w.powi(4), 8.0 * EPS * sum_l * w);
    check_bound("J̇ηq·q̇", &analytic, &fd, bound)?;
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn eta_jacobians_match_central_differences(config in regular_config()) {
        check_eta_jacobians_match_central_differences(config)?;
    }

    #[test]
    fn ds_dphi_matches_central_differences(config in regular_config()) {
        check_ds_dphi_matches_central_differences(config)?;
    }

    #[test]
    fn point_jacobians_match_central_differences(
        config in regular_config(),
        locals in proptest::collection::vec(local_point(), 7),
        through in 0usize..3,
    ) {
        check_point_jacobians_match_central_differences(config, locals, through)?;
    }

    #[test]
    fn platform_points_agree_through_every_leg(config in regular_config(), local in local_point()) {
        check_platform_points_agree_through_every_leg(config, local)?;
    }

    #[test]
    fn jdot_eta_q_matches_central_differences(config in regular_config(), td in theta_dot()) {
        check_jdot_eta_q_matches_central_differences(config, td)?;
    }
}

/// Jφθ (eq. 12) against central differences of branch-following FK: perturb θ_k by ±h,
/// re-solve from q, difference φ_p. Tolerance: Richardson truncation estimate plus the FK
/// noise `‖Jηφ⁻¹‖·(η rounding)` over h.
fn check_j_phi_theta_matches_fd_of_branch_following(
    (_pose, _mode, q): (Pose, WorkingMode, Configuration),
) -> Result<(), TestCaseError> {
    let m = Manipulator::paper();
    let kin = Kinematics::new(&m, &q).unwrap();
    let cond = Conditioning::at(&m, &q);
    for k in 0..3 {
        let f = |s: f64| {
            let mut th = q.theta;
            th[k] += s;
            fk_from(&m, &q, &th).phi_p()
        };
        let fd = central_diff(f, H_FK);
        check_fd(
            &format!("Jφθ column {k}"),
            &kin.j_phi_theta().column(k).into_owned(),
            &fd,
            cond.phi_noise,
            H_FK,
        )?;
    }
    Ok(())
}

/// `J̇qθ·θ̇` against the time derivative of `Jqθ(q(t))·θ̇` along `q(t) = FK(θ + t·θ̇)`.
/// The noise of `Jqθ·θ̇` at an FK solution is `κ·(16ε + φ noise)` relative.
fn check_jdot_q_theta_matches_fd_along_motion(
    (_pose, _mode, q): (Pose, WorkingMode, Configuration),
    td: Vector3<f64>,
) -> Result<(), TestCaseError> {
    let m = Manipulator::paper();
    let kin = Kinematics::new(&m, &q).unwrap();
    let rates = kin.rates(&m, &td);
    let cond = Conditioning::at(&m, &q);
    let h = fk_time_step(&td);
    let f = |s: f64| {
        let qs = fk_from(&m, &q, &(q.theta + td * s));
        Kinematics::new(&m, &qs).unwrap().q_dot(&td)
    };
    let fd = central_diff(f, h);
    let noise = cond.rel_noise_solved() * rates.q_dot.amax();
    check_fd("J̇qθ·θ̇", &rates.jdot_q_theta_theta_dot, &fd, noise, h)?;
    // q̇ itself is Jqθ·θ̇ and its first three entries are θ̇.
    prop_assert_eq!(rates.q_dot.fixed_rows::<3>(0).into_owned(), td);
    prop_assert!(
        (rates.q_dot - kin.j_q_theta() * td).amax()
            <= 8.0 * EPS * (kin.j_q_theta().abs() * td.abs()).amax()
    );
    Ok(())
}

/// The task bias `J̇·θ̇` of `point_task` against the time derivative of `J(q(t))·θ̇` along
/// `q(t) = FK(θ + t·θ̇)`, for the centroid, a passive-link point and an active-link point;
/// also `J` against FD of the point's position along the same motion (`ṗ = J·θ̇`).
fn check_point_task_bias_matches_fd_along_motion(
    (_pose, _mode, q): (Pose, WorkingMode, Configuration),
    td: Vector3<f64>,
    leg: usize,
    lp: [f64; 2],
    la: [f64; 2],
) -> Result<(), TestCaseError> {
    let m = Manipulator::paper();
    let kin = Kinematics::new(&m, &q).unwrap();
    let rates = kin.rates(&m, &td);
    let cond = Conditioning::at(&m, &q);
    let h = fk_time_step(&td);
    let points = [
        ("centroid", PointChain::centroid(&m)),
        (
            "passive point",
            PointChain::new(&m, BodyId::Passive(Leg::ALL[leg]), lp, Leg::One),
        ),
        (
            "active point",
            PointChain::new(&m, BodyId::Active(Leg::ALL[(leg + 1) % 3]), la, Leg::One),
        ),
    ];
    for (name, p) in points {
        let (j, bias) = kin.point_task(&p, &rates);
        let f = |s: f64| {
            let qs = fk_from(&m, &q, &(q.theta + td * s));
            let ks = Kinematics::new(&m, &qs).unwrap();
            let rs = ks.rates(&m, &td);
            ks.point_task(&p, &rs).0 * td
        };
        let fd = central_diff(f, h);
        let noise = cond.rel_noise_solved() * (j.abs() * td.abs()).amax();
        check_fd(&format!("{name} J̇·θ̇"), &bias, &fd, noise, h)?;

        let g = |s: f64| {
            let qs = fk_from(&m, &q, &(q.theta + td * s));
            let x = p.position(&Trig::new(&qs));
            Vector2::new(x[0], x[1])
        };
        let fd = central_diff(g, h);
        let lengths: f64 = p.terms().iter().map(|c| c.length_m).sum();
        let noise = lengths * cond.phi_noise + 8.0 * EPS * (lengths + 1.0);
        check_fd(&format!("{name} J·θ̇"), &(j * td), &fd, noise, h)?;
    }
    Ok(())
}

/// ∂S/∂θ and ∂P/∂θ (both potential scales) against central differences of S and P along
/// branch-following FK. Noise of S at an FK solution: `|∂S/∂φ|₁·(φ noise) + 8ε`.
fn check_ds_dtheta_and_dp_dtheta_match_fd_of_branch_following(
    (_pose, _mode, q): (Pose, WorkingMode, Configuration),
) -> Result<(), TestCaseError> {
    let m = Manipulator::paper();
    let kin = Kinematics::new(&m, &q).unwrap();
    let cond = Conditioning::at(&m, &q);
    let s_noise = kin.ds_dphi().abs().sum() * cond.phi_noise + 8.0 * EPS;
    let f = |s: f64, k: usize| {
        let mut th = q.theta;
        th[k] += s;
        singularity_s(&Trig::new(&fk_from(&m, &q, &th)))
    };
    let mut ds = SMatrix::<f64, 1, 3>::zeros();
    let mut est = SMatrix::<f64, 1, 3>::zeros();
    for k in 0..3 {
        let (d, e) = central_diff(|s| SMatrix::<f64, 1, 1>::new(f(s, k)), H_FK);
        ds[k] = d[0];
        est[k] = e[0];
    }
    check_fd("∂S/∂θ", &kin.ds_dtheta(), &(ds, est), s_noise, H_FK)?;
    for scale in [PotentialScale::DetJEtaPhi, PotentialScale::S] {
        // |S| ≥ S_MIN, so P = factor·|S| is smooth here and its FD is factor·sign(S)·FD(S).
        let k = scale.factor(&m);
        let mut dp = SMatrix::<f64, 1, 3>::zeros();
        let mut est_p = SMatrix::<f64, 1, 3>::zeros();
        for i in 0..3 {
            let (d, e) = central_diff(
                |s| {
                    let mut th = q.theta;
                    th[i] += s;
                    let t = Trig::new(&fk_from(&m, &q, &th));
                    SMatrix::<f64, 1, 1>::new(closure::potential(&m, &t, scale))
                },
                H_FK,
            );
            dp[i] = d[0];
            est_p[i] = e[0];
        }
        check_fd(
            &format!("∂P/∂θ {scale:?}"),
            &kin.dp_dtheta(&m, scale),
            &(dp, est_p),
            k * s_noise,
            H_FK,
        )?;
        prop_assert!(
            (kin.potential(&m, scale) - k * kin.s().abs()).abs() <= 2.0 * EPS * k * kin.s().abs()
        );
    }
    prop_assert!((m.det_scale() - PotentialScale::DetJEtaPhi.factor(&m)).abs() == 0.0);
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn j_phi_theta_matches_fd_of_branch_following(config in regular_config()) {
        check_j_phi_theta_matches_fd_of_branch_following(config)?;
    }

    #[test]
    fn jdot_q_theta_matches_fd_along_motion(config in regular_config(), td in theta_dot()) {
        check_jdot_q_theta_matches_fd_along_motion(config, td)?;
    }

    #[test]
    fn point_task_bias_matches_fd_along_motion(
        config in regular_config(),
        td in theta_dot(),
        leg in 0usize..3,
        lp in local_point(),
        la in local_point(),
    ) {
        check_point_task_bias_matches_fd_along_motion(config, td, leg, lp, la)?;
    }

    #[test]
    fn ds_dtheta_and_dp_dtheta_match_fd_of_branch_following(config in regular_config()) {
        check_ds_dtheta_and_dp_dtheta_match_fd_of_branch_following(config)?;
    }
}

// ---------------------------------------------------------------------------------------------
// Forward kinematics
// ---------------------------------------------------------------------------------------------

/// FK of IK: the IK configuration is among the FK solutions at its θ, with residual
/// ≤ 1e-12 and the IK's working mode. Two approximate roots of η at the same θ differ by at
/// most `‖Jηφ⁻¹‖·(|η(q_ik)| + |η(q_fk)|)` to first order; doubled for the second order, plus
/// the rounding of the wrapped angles (4 ulps of π).
fn check_fk_of_ik_contains_the_ik_configuration(
    (_pose, md, q): (Pose, WorkingMode, Configuration),
) -> Result<(), TestCaseError> {
    let m = Manipulator::paper();
    let (sols, info) = forward_kinematics_all(&m, &q.theta).unwrap();
    prop_assert!(!sols.is_empty());
    prop_assert!(
        sols.len() <= 6,
        "{} solutions from a degree-{} polynomial",
        sols.len(),
        info.degree
    );
    let cond = Conditioning::at(&m, &q);
    let best = sols
        .iter()
        .min_by(|a, b| {
            max_angle_diff(&a.config.phi_p(), &q.phi_p())
                .total_cmp(&max_angle_diff(&b.config.phi_p(), &q.phi_p()))
        })
        .unwrap();
    let tol = 2.0 * cond.inv_norm * (loop_residual(&m, &q) + best.residual) + 4.0 * EPS * PI;
    let d = max_angle_diff(&best.config.phi_p(), &q.phi_p());
    prop_assert!(
        d <= tol,
        "nearest FK solution is {d:.3e} rad away (tol {tol:.3e}); {sols:?}"
    );
    prop_assert_eq!(best.config.theta, q.theta);
    prop_assert_eq!(best.mode, md);
    for s in &sols {
        prop_assert!(s.residual <= 1e-12, "residual {:e}", s.residual);
        prop_assert!(loop_residual(&m, &s.config) <= 1e-12);
        prop_assert_eq!(s.mode, WorkingMode::of(&s.config));
        prop_assert!((s.s - singularity_s(&Trig::new(&s.config))).abs() <= 0.0);
    }
    prop_assert!(angles_match(&best.config, &q, tol));
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn fk_of_ik_contains_the_ik_configuration(config in regular_config()) {
        check_fk_of_ik_contains_the_ik_configuration(config)?;
    }
}

/// Grid points per angle of the brute-force starts (6⁴ = 1296 starts).
const BRUTE_GRID: usize = 6;
/// Extra seeded pseudo-random starts of the brute force.
const BRUTE_RANDOM_STARTS: usize = 2048;
/// Newton iterations per brute-force start.
const BRUTE_MAX_ITER: usize = 60;
/// A brute-force root is accepted at `|η|∞ ≤ 1e-12 m` (the library's acceptance level).
const BRUTE_ACCEPT_M: f64 = 1e-12;
/// Two roots are the same when all four angles agree to this, radians. Roots are polished
/// to the rounding floor of η and accepted at 1e-12 m at worst, so they lie within
/// `‖Jηφ⁻¹‖·1e-12` of the true root: below 1e-8 while `|S|` ≳ 1e-3. A near-double root
/// (tiny |S|) could be merged or split; the failure report prints S of every root so that
/// such a case can be told from a real miss. (A 600-case run matched everywhere: 276 θ with
/// no solution, 216 with two, 75 with four, 34 with six; smallest |S| 2.8e-3.)
const BRUTE_DEDUPE_RAD: f64 = 1e-6;

/// splitmix64: a tiny seeded generator for reproducible starts.
fn splitmix(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64
}

/// Damped Newton on the full four equations η(φ1, φ2, φ3, α) = 0 at fixed θ; the step is
/// halved until `|η|₂` decreases. Returns the root if `|η|∞ ≤ BRUTE_ACCEPT_M`.
fn brute_newton(
    m: &Manipulator,
    theta: &Vector3<f64>,
    start: Vector4<f64>,
) -> Option<Vector4<f64>> {
    let cfg = |p: &Vector4<f64>| Configuration {
        theta: *theta,
        phi: Vector3::new(p[0], p[1], p[2]),
        alpha: p[3],
    };
    let mut p = start;
    let mut r = eta(m, &Trig::new(&cfg(&p)));
    let floor = eta_roundoff(m);
    for _ in 0..BRUTE_MAX_ITER {
        if r.amax() <= floor {
            break;
        }
        let j: Matrix4<f64> = j_eta_phi(m, &Trig::new(&cfg(&p)));
        let dx = j.lu().solve(&r)?;
        let mut lambda = 1.0;
        loop {
            let pn = p - dx * lambda;
            let rn = eta(m, &Trig::new(&cfg(&pn)));
            if rn.norm() < r.norm() || lambda < 1.0 / 64.0 {
                p = pn;
                r = rn;
                break;
            }
            lambda *= 0.5;
        }
    }
    (r.amax() <= BRUTE_ACCEPT_M).then(|| p.map(wrap_angle))
}

/// All roots found by brute force: Newton from a grid and from seeded random starts.
fn brute_force_fk(m: &Manipulator, theta: &Vector3<f64>) -> Vec<Vector4<f64>> {
    let mut starts = Vec::with_capacity(BRUTE_GRID.pow(4) + BRUTE_RANDOM_STARTS);
    let g = |i: usize| -PI + (i as f64 + 0.5) * 2.0 * PI / BRUTE_GRID as f64;
    for i in 0..BRUTE_GRID.pow(4) {
        let idx = [
            i % BRUTE_GRID,
            (i / BRUTE_GRID) % BRUTE_GRID,
            (i / BRUTE_GRID.pow(2)) % BRUTE_GRID,
            i / BRUTE_GRID.pow(3),
        ];
        starts.push(Vector4::new(g(idx[0]), g(idx[1]), g(idx[2]), g(idx[3])));
    }
    let mut seed = 0x5EED_u64;
    for _ in 0..BRUTE_RANDOM_STARTS {
        let mut v = Vector4::zeros();
        for k in 0..4 {
            v[k] = -PI + 2.0 * PI * splitmix(&mut seed);
        }
        starts.push(v);
    }
    let mut roots: Vec<Vector4<f64>> = Vec::new();
    for s in starts {
        if let Some(r) = brute_newton(m, theta, s)
            && !roots
                .iter()
                .any(|x| max_angle_diff(x, &r) <= BRUTE_DEDUPE_RAD)
        {
            roots.push(r);
        }
    }
    roots
}

/// θ for the brute-force count: the IK of a random reachable pose (at least one solution) or
/// a fully random triple.
fn count_theta() -> impl Strategy<Value = Vector3<f64>> {
    prop_oneof![
        reachable_config().prop_map(|q| q.theta),
        (THETA_RANGE, THETA_RANGE, THETA_RANGE).prop_map(|(a, b, c)| Vector3::new(a, b, c)),
    ]
}

fn check_count_against_brute_force(
    m: &Manipulator,
    theta: &Vector3<f64>,
) -> Result<usize, TestCaseError> {
    let (sols, _info) = forward_kinematics_all(m, theta).unwrap();
    let brute = brute_force_fk(m, theta);
    let s_of = |p: &Vector4<f64>| {
        singularity_s(&Trig::new(&Configuration {
            theta: *theta,
            phi: Vector3::new(p[0], p[1], p[2]),
            alpha: p[3],
        }))
    };
    let report = || {
        let fk: Vec<String> = sols
            .iter()
            .map(|s| format!("{:?} S={:.3e}", s.config.phi_p().as_slice(), s.s))
            .collect();
        let bf: Vec<String> = brute
            .iter()
            .map(|p| format!("{:?} S={:.3e}", p.as_slice(), s_of(p)))
            .collect();
        format!(
            "θ = {:?}\nFK: {fk:#?}\nbrute force: {bf:#?}",
            theta.as_slice()
        )
    };
    prop_assert_eq!(
        sols.len(),
        brute.len(),
        "solution counts differ\n{}",
        report()
    );
    for p in &brute {
        prop_assert!(
            sols.iter()
                .any(|s| max_angle_diff(&s.config.phi_p(), p) <= BRUTE_DEDUPE_RAD),
            "brute-force root {:?} missing from FK\n{}",
            p.as_slice(),
            report()
        );
    }
    Ok(sols.len())
}

/// The number of FK solutions equals an independent brute-force count, and the roots are
/// the same (to BRUTE_DEDUPE_RAD).
fn check_fk_solution_count_matches_brute_force(theta: Vector3<f64>) -> Result<(), TestCaseError> {
    let m = Manipulator::paper();
    check_count_against_brute_force(&m, &theta)?;
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn fk_solution_count_matches_brute_force(theta in count_theta()) {
        check_fk_solution_count_matches_brute_force(theta)?;
    }
}

/// At the paper's start pose (0.23, 0.20, 0) in mode +-+: exactly two real assembly modes
/// (docs/model.md §2.3), one of them the IK configuration; the brute force agrees.
#[test]
fn paper_start_has_exactly_two_assembly_modes() {
    let (m, q) = rrr3::reference::paper_start();
    assert_eq!(WorkingMode::of(&q), WorkingMode::PAPER);
    let (sols, info) = forward_kinematics_all(&m, &q.theta).unwrap();
    assert_eq!(info.degree, 6);
    assert_eq!(sols.len(), 2, "{sols:?}");
    let cond = Conditioning::at(&m, &q);
    let tol = 2.0 * cond.inv_norm * 2.0 * 1e-12 + 4.0 * EPS * PI;
    assert_eq!(
        sols.iter()
            .filter(|s| angles_match(&s.config, &q, tol))
            .count(),
        1
    );
    assert!(
        sols.iter()
            .any(|s| s.mode == WorkingMode::PAPER && s.config.alpha.abs() <= tol)
    );
    assert!(
        sols.iter()
            .all(|s| s.residual <= 1e-12 && s.s.abs() >= S_MIN)
    );
    assert_eq!(check_count_against_brute_force(&m, &q.theta).unwrap(), 2);
}

// ---------------------------------------------------------------------------------------------
// Branch following
// ---------------------------------------------------------------------------------------------

/// Radius of the small circle of poses followed from the paper's start pose, metres.
const PATH_RADIUS_M: f64 = 0.03;
/// Samples per revolution: from coarse (steps of ~2 cm, which the step halving must rescue)
/// to fine (~0.2 mm).
const PATH_SAMPLES: [usize; 4] = [8, 32, 128, 1024];

/// Along a smooth path away from singularities branch following never changes mode and
/// returns the IK solution at every sample.
#[test]
fn branch_following_along_a_smooth_path_keeps_the_mode() {
    let (m, q0) = rrr3::reference::paper_start();
    let start = rrr3::reference::PAPER_START_POSE;
    // Circle through the start pose, centred to its right, at fixed α.
    let pose_at = |beta: f64| Pose {
        x_m: start.x_m + PATH_RADIUS_M * (1.0 + (PI + beta).cos()),
        y_m: start.y_m + PATH_RADIUS_M * (PI + beta).sin(),
        alpha_rad: start.alpha_rad,
    };
    let s0 = singularity_s(&Trig::new(&q0));
    for &n in &PATH_SAMPLES {
        let mut q = q0;
        for k in 1..=n {
            let beta = -2.0 * PI * k as f64 / n as f64;
            let target = inverse_kinematics(&m, &pose_at(beta), WorkingMode::PAPER).unwrap();
            let t = Trig::new(&target);
            assert!(
                singularity_s(&t).abs() >= S_MIN && closure::type_i_measure(&t) >= TYPE_I_MIN,
                "the test path must stay regular"
            );
            let (next, info) = follow_branch(&m, &q, &target.theta, &BranchOptions::default())
                .unwrap_or_else(|e| panic!("n = {n}, sample {k}: {e}"));
            assert_eq!(
                WorkingMode::of(&next),
                WorkingMode::PAPER,
                "n = {n}, sample {k}"
            );
            assert_eq!(singularity_s(&Trig::new(&next)).signum(), s0.signum());
            let res = loop_residual(&m, &next);
            assert!(res <= 1e-12 && info.residual_m <= 1e-12, "residual {res:e}");
            // Same first-order bound as FK of IK.
            let tol =
                2.0 * Conditioning::at(&m, &target).inv_norm * (res + loop_residual(&m, &target))
                    + 4.0 * EPS * PI;
            assert_eq!(next.theta, target.theta);
            let d = max_angle_diff(&next.phi_p(), &target.phi_p());
            assert!(
                d <= tol,
                "n = {n}, sample {k}: {d:.3e} rad from IK (tol {tol:.3e})"
            );
            q = next;
        }
        // Back at the start pose after a full turn.
        assert!(max_angle_diff(&q.phi_p(), &q0.phi_p()) <= 1e-12, "n = {n}");
    }
}

/// Active angles are angles: `θ` and `θ + 2π` are the same joint position, and inverse
/// kinematics returns θ wrapped to (−π, π], so a smooth motion can jump by 2π in the numbers
/// (leg 2 of the paper's start configuration sits at θ2 ≈ −3.12). Following the branch to a
/// θ one whole turn away in one leg must give the same solution as the small step itself.
#[test]
fn follow_branch_treats_active_angles_modulo_two_pi() {
    let (m, q0) = rrr3::reference::paper_start();
    let step = 1e-3;
    for k in 0..3 {
        let mut th_small = q0.theta;
        th_small[k] += step;
        let (q_small, _) = follow_branch(&m, &q0, &th_small, &BranchOptions::default()).unwrap();
        for turns in [-1.0, 1.0] {
            let mut th = th_small;
            th[k] += turns * std::f64::consts::TAU;
            let (q, _) = follow_branch(&m, &q0, &th, &BranchOptions::default())
                .unwrap_or_else(|e| panic!("leg {}, {turns:+} turn: {e}", k + 1));
            assert_eq!(q.theta, th);
            // Both are roots at the same physical θ near q0 (residual ≤ 1e-13 each).
            let tol = 2.0 * Conditioning::at(&m, &q_small).inv_norm * 2e-13 + 4.0 * EPS * PI;
            let d = max_angle_diff(&q.phi_p(), &q_small.phi_p());
            assert!(d <= tol, "leg {}, {turns:+} turn: {d:.3e} rad off", k + 1);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Typed errors
// ---------------------------------------------------------------------------------------------

/// Distances `|p_i − b_i|` of a pose's vertices from their base pivots, computed here from
/// docs/model.md §1.2 independently of the library: `p1 = pc − (a/√3)·e(α + π/6)`, `p2 = p1 + a·e(α)`,
/// `p3 = p2 + a·e(α + 2π/3)`.
fn leg_distances(m: &Manipulator, pose: &Pose) -> [f64; 3] {
    let a = m.a();
    let e = |x: f64| [x.cos(), x.sin()];
    let g = e(pose.alpha_rad + PI / 6.0);
    let p1 = [
        pose.x_m - a / 3f64.sqrt() * g[0],
        pose.y_m - a / 3f64.sqrt() * g[1],
    ];
    let u = e(pose.alpha_rad);
    let p2 = [p1[0] + a * u[0], p1[1] + a * u[1]];
    let w = e(pose.alpha_rad + TWO_PI_3);
    let p3 = [p2[0] + a * w[0], p2[1] + a * w[1]];
    let mut out = [0.0; 3];
    for (i, p) in [p1, p2, p3].into_iter().enumerate() {
        let b = m.base(i);
        out[i] = (p[0] - b[0]).hypot(p[1] - b[1]);
    }
    out
}

/// Poses closer than this to an annulus boundary are skipped: the library accepts
/// `REACH_SLACK_M` of slack and the two computations of the distance differ by rounding.
const REACH_MARGIN_M: f64 = 1e-9;
const _: () = assert!(REACH_SLACK_M < REACH_MARGIN_M);

/// An unreachable pose gives `GeometryError::Unreachable` naming the first leg whose vertex
/// is outside its annulus `[|l − r|, l + r]`, with the right distance; a reachable one
/// gives a closed configuration in the requested mode.
fn check_unreachable_pose_names_the_first_failing_leg(
    x: f64,
    y: f64,
    alpha: f64,
    md: WorkingMode,
) -> Result<(), TestCaseError> {
    let m = Manipulator::paper();
    let pose = Pose {
        x_m: x,
        y_m: y,
        alpha_rad: alpha,
    };
    let d = leg_distances(&m, &pose);
    let (lo, hi) = ((m.l(0) - m.r(0)).abs(), m.l(0) + m.r(0));
    prop_assume!(
        d.iter()
            .all(|&di| (di - lo).abs() > REACH_MARGIN_M && (di - hi).abs() > REACH_MARGIN_M)
    );
    let first_bad = (0..3).find(|&i| d[i] < lo || d[i] > hi);
    match (inverse_kinematics(&m, &pose, md), first_bad) {
        (
            Err(GeometryError::Unreachable {
                leg,
                distance_m,
                min_m,
                max_m,
                excess_m,
            }),
            Some(i),
        ) => {
            prop_assert_eq!(leg, i + 1);
            prop_assert!(
                (distance_m - d[i]).abs() <= 16.0 * EPS,
                "{distance_m} vs {}",
                d[i]
            );
            prop_assert_eq!((min_m, max_m), (lo, hi));
            let excess = if d[i] < lo { lo - d[i] } else { d[i] - hi };
            prop_assert!((excess_m - excess).abs() <= 16.0 * EPS);
            prop_assert!(excess_m > 0.0);
        }
        (Ok(q), None) => {
            prop_assert!(loop_residual(&m, &q) <= 1e-13);
            prop_assert_eq!(WorkingMode::of(&q), md);
        }
        (other, expected) => prop_assert!(
            false,
            "pose {pose:?}: got {other:?}, expected failing leg {expected:?}"
        ),
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn unreachable_pose_names_the_first_failing_leg(
        x in WIDE_XY_RANGE,
        y in WIDE_XY_RANGE,
        alpha in ANY_ALPHA_RANGE,
        md in working_mode(),
    ) {
        check_unreachable_pose_names_the_first_failing_leg(x, y, alpha, md)?;
    }
}

/// Each leg can be the one reported: poses pushed out of reach of leg 1, 2 or 3 only.
#[test]
fn each_leg_can_be_reported_unreachable() {
    let m = Manipulator::paper();
    let start = rrr3::reference::PAPER_START_POSE;
    for leg in 0..3 {
        // Move the centroid away from base pivot `leg` until that leg alone is out of reach.
        let b = m.base(leg);
        let (dx, dy) = (start.x_m - b[0], start.y_m - b[1]);
        let n = dx.hypot(dy);
        let mut found = false;
        for k in 1..400 {
            let s = 0.001 * k as f64;
            let pose = Pose {
                x_m: start.x_m + s * dx / n,
                y_m: start.y_m + s * dy / n,
                alpha_rad: 0.0,
            };
            let d = leg_distances(&m, &pose);
            let bad: Vec<usize> = (0..3)
                .filter(|&i| d[i] > m.l(i) + m.r(i) || d[i] < (m.l(i) - m.r(i)).abs())
                .collect();
            if bad.is_empty() {
                continue;
            }
            if bad == [leg] {
                match inverse_kinematics(&m, &pose, WorkingMode::PAPER) {
                    Err(GeometryError::Unreachable {
                        leg: l, distance_m, ..
                    }) => {
                        assert_eq!(l, leg + 1);
                        assert!((distance_m - d[leg]).abs() <= 16.0 * EPS);
                    }
                    other => panic!("leg {}: {other:?}", leg + 1),
                }
                found = true;
            }
            break;
        }
        assert!(
            found,
            "no pose found where only leg {} is out of reach",
            leg + 1
        );
    }
}

/// Near `S = 0` the velocity layer refuses with `VelocityError::Singular` (and branch
/// following with `GeometryError::Singular`), and just outside the threshold it works.
/// The singular configuration is found by bisection on α at the start position in mode +-+,
/// where S changes sign between α = −1.2 and −1.0.
#[test]
fn near_singular_configuration_is_refused() {
    let m = Manipulator::paper();
    let (x_m, y_m) = (0.23, 0.20);
    let s_at = |alpha: f64| {
        inverse_kinematics(
            &m,
            &Pose {
                x_m,
                y_m,
                alpha_rad: alpha,
            },
            WorkingMode::PAPER,
        )
        .ok()
        .map(|q| (q, singularity_s(&Trig::new(&q))))
    };
    // Scan for a bracket in which the IK is defined at both ends and S changes sign; the IK
    // in a fixed working mode is continuous in the pose, so S has a zero inside.
    let mut bracket = None;
    let mut prev: Option<(f64, f64)> = None;
    for k in 0..=200 {
        let alpha = -1.2 + 0.001 * k as f64;
        match s_at(alpha) {
            Some((_, s)) => {
                if let Some((pa, ps)) = prev
                    && ps.signum() != s.signum()
                {
                    bracket = Some((pa, alpha));
                    break;
                }
                prev = Some((alpha, s));
            }
            None => prev = None,
        }
    }
    let (mut lo, mut hi) = bracket.expect("S changes sign in mode +-+ at (0.23, 0.20)");
    let s_lo = s_at(lo).unwrap().1;
    // Bisect until |S| is far below the threshold, keeping the pair that straddles the zero
    // for the "just outside" check.
    let mut q_far = None;
    let mut q_sing = None;
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        let (q, s) = s_at(mid).expect("the IK is defined inside the bracket");
        if s.abs() >= 1e3 * S_THRESHOLD && s.abs() <= 1e5 * S_THRESHOLD {
            q_far = Some((q, s));
        }
        if s.abs() < 1e-2 * S_THRESHOLD {
            q_sing = Some((q, s));
            break;
        }
        if s.signum() == s_lo.signum() {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let (q, s) = q_sing.expect("bisection reaches |S| < threshold/100");
    assert!(loop_residual(&m, &q) <= eta_roundoff(&m));
    match Kinematics::new(&m, &q) {
        Err(VelocityError::Singular { s_value, threshold }) => {
            assert_eq!(s_value, s);
            assert_eq!(threshold, S_THRESHOLD);
            assert!(s_value.abs() < threshold);
        }
        other => panic!("expected VelocityError::Singular, got {other:?}"),
    }
    let centroid_chain = PointChain::centroid(&m);
    let td = Vector3::new(0.3, -0.2, 0.5);
    assert!(matches!(
        VelocitySet::new(&m, &centroid_chain, &q, &td, PotentialScale::DetJEtaPhi),
        Err(VelocityError::Singular { .. })
    ));
    let th = q.theta + Vector3::new(1e-6, 0.0, 0.0);
    assert!(matches!(
        follow_branch(&m, &q, &th, &BranchOptions::default()),
        Err(GeometryError::Singular { .. })
    ));
    // Just outside the threshold the Jacobians exist and still satisfy eq. 36 and Jηq·Jqθ = 0.
    let (qf, sf) = q_far.expect("bisection passes through 1e3..1e5 × threshold");
    let kin = Kinematics::new(&m, &qf).unwrap();
    assert_eq!(kin.s(), sf);
    let expected = -m.det_scale() * sf;
    assert!(
        (kin.det_j_eta_phi() - expected).abs()
            <= 16.0 * EPS * kin.j_eta_phi().norm().powi(4) + 8.0 * EPS * m.det_scale()
    );
    let prod = kin.j_eta_q() * kin.j_q_theta();
    let scale = (kin.j_eta_q().abs() * kin.j_q_theta().abs()).max();
    assert!(prod.amax() <= PRODUCT_EPS_FACTOR * EPS * scale);
}
