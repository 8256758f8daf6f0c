//! Integration tests of the dynamics layer (docs/model.md §5).
//!
//! Invariants at random non-singular configurations in all eight working modes: M and Mθ
//! symmetric positive definite, `Ṁ − 2C` skew-symmetric, the analytic `∂M/∂q` against central
//! differences, the two forms of `C·q̇`, the fast reduced model against the 7×7 one, the
//! reduced θ̈ against the multiplier form (with the constraint forces checked by the platform's
//! and the passive links' moment equations), `Cθ·θ̇` against Lagrange's equations applied by
//! finite differences to `T(θ, θ̇)`, independence of the reduced model and of the joint forces
//! from the platform's chain, `evaluate_from` against `evaluate`. Then energy conservation
//! without torque and the power balance with torque over 2.5 s of RK4, typed errors (never NaN)
//! at a type-II singularity, and non-finite inputs reported as such.
//!
//! # Tolerances
//! - Two analytic evaluations of one quantity differ only by rounding: [`ROUNDING`] times the
//!   quantity's natural scale (written next to each check), never relative to a value that may
//!   cancel to zero.
//! - A central difference with step h of a function f has error ≈ `h²·|f'''|/6 + δ/h`, with δ the
//!   absolute noise of one evaluation of f (`eps·|f|` for closed forms, the forward-kinematics
//!   tolerance for functions of θ). The steps and bounds are derived at each finite-difference
//!   check.
//! - Solves (Cholesky of Mθ, LU of the 11×11 KKT matrix) lose `cond·eps`; [`SOLVE`] allows
//!   `cond ≲ 4·10⁶`, far above what the `|S| ≥ S_MIN` filter lets through (≲ 5·10²).

use std::ops::Range;

use nalgebra::{Matrix3, Vector2, Vector3};
use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;
use rrr3::control::{ControlError, ControlInput, ControlOutput, Controller, Reference};
use rrr3::dynamics::{DynamicsError, Matrix7, Model, Vector7};
use rrr3::geometry::closure::{self, loop_residual, singularity_s};
use rrr3::geometry::{
    BranchOptions, Configuration, GeometryError, Leg, Manipulator, Pose, PotentialScale, Trig,
    WorkingMode, follow_branch, inverse_kinematics,
};
use rrr3::sim::{Integrator, RunSettings, Simulation, StopReason};
use rrr3::velocity::{BodyId, Kinematics, VelocityError};

// ---------------------------------------------------------------------------------------------
// Sampling ranges (metres, radians, rad/s, N·m).

/// Platform centroid x for random poses.
const X_RANGE: Range<f64> = 0.15..0.40;
/// Platform centroid y for random poses.
const Y_RANGE: Range<f64> = 0.05..0.35;
/// Platform orientation α for random poses.
const ALPHA_RANGE: Range<f64> = -1.2..1.2;
/// Smallest `|S|` accepted: away from type-II singularities. `|Jφθ|` grows like `1/|S|`; over
/// 20000 samples at `|S| ≥ 0.1` it stayed below 21, the condition number of Mθ below 3·10² and
/// that of the 11×11 KKT matrix below 5·10². (Derivatives in θ grow faster: see
/// [`LAGRANGE_H`].)
const S_MIN: f64 = 0.1;
/// Smallest type-I measure `min |sin(φi − θi)|` accepted (no leg near stretched or folded).
const TYPE_I_MIN: f64 = 0.1;
/// Each component of θ̇ is in `±THETA_DOT_MAX`, so `|θ̇| ≤ √3·1.7 ≈ 2.9 rad/s`.
const THETA_DOT_MAX: f64 = 1.7;
/// Each component of τ is in `±TAU_MAX`.
const TAU_MAX: f64 = 1.0;
/// Random cases per property.
const CASES: u32 = 256;

// ---------------------------------------------------------------------------------------------
// Tolerances.

/// Machine epsilon.
const EPS: f64 = f64::EPSILON;
/// Two analytic evaluations of the same sum: the longest sums here are the Christoffel sums,
/// 7³ = 343 products each rounded to ~eps of the scale, amplified by `|Jφθ| ≲ 21` where the
/// reduced model is involved (see [`S_MIN`]): `4096·eps ≈ 9·10⁻¹³` of the scale.
const ROUNDING: f64 = 4096.0 * EPS;
/// Two linear solves of the same system (Cholesky of Mθ, LU of the KKT matrix) differ by
/// `≈ cond·eps` of the scale, `≲ 10⁻¹³` at the condition numbers of [`S_MIN`]; 10⁻⁹ is the
/// agreement the dynamics layer promises, leaving room for conditions up to ~4·10⁶.
const SOLVE: f64 = 1e-9;

fn manip() -> Manipulator {
    Manipulator::paper()
}

/// Tighter than the default (1e-13 m) so finite differences of functions of θ, which go through
/// forward kinematics, see noise near rounding: η is a sum of terms of size ≤ 0.54 m, so its
/// rounding floor is a few 1e-16 m.
fn tight_fk() -> BranchOptions {
    BranchOptions {
        tol_m: 1e-15,
        max_iter: 20,
        ..BranchOptions::default()
    }
}

// ---------------------------------------------------------------------------------------------
// Strategies.

/// A random reachable configuration in a random working mode, filtered on `|S| ≥ S_MIN` and
/// type-I measure `≥ TYPE_I_MIN`.
fn configuration() -> impl Strategy<Value = Configuration> {
    (X_RANGE, Y_RANGE, ALPHA_RANGE, 0usize..8).prop_filter_map(
        "pose unreachable or near a singularity",
        |(x_m, y_m, alpha_rad, k)| {
            let m = manip();
            let mode = WorkingMode::all()[k];
            let q = inverse_kinematics(
                &m,
                &Pose {
                    x_m,
                    y_m,
                    alpha_rad,
                },
                mode,
            )
            .ok()?;
            let kin = Kinematics::new(&m, &q).ok()?;
            (kin.s().abs() >= S_MIN && kin.type_i_measure() >= TYPE_I_MIN).then_some(q)
        },
    )
}

fn vector3(range: f64) -> impl Strategy<Value = Vector3<f64>> {
    (-range..range, -range..range, -range..range).prop_map(|(a, b, c)| Vector3::new(a, b, c))
}

fn theta_dot() -> impl Strategy<Value = Vector3<f64>> {
    vector3(THETA_DOT_MAX)
}

fn torque() -> impl Strategy<Value = Vector3<f64>> {
    vector3(TAU_MAX)
}

fn unit7() -> impl Strategy<Value = Vector7> {
    proptest::array::uniform7(-1.0..1.0f64).prop_map(Vector7::from)
}

fn config() -> ProptestConfig {
    ProptestConfig {
        cases: CASES,
        failure_persistence: Some(Box::new(FileFailurePersistence::WithSource("regressions"))),
        ..ProptestConfig::default()
    }
}

// ---------------------------------------------------------------------------------------------
// Helpers.

fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

fn norm(a: [f64; 2]) -> f64 {
    a[0].hypot(a[1])
}

/// Smallest inertia of the seven bodies: M ⪰ diag(I) (each body's angle is its own coordinate
/// and the translational terms are positive semidefinite), so `λmin(M) ≥ I_MIN`, and
/// `Mθ = Jqθᵀ M Jqθ ⪰ λmin(M)·(I + JφθᵀJφθ) ⪰ I_MIN·I`.
fn min_inertia(model: &Model) -> f64 {
    model
        .bodies()
        .iter()
        .map(|b| b.inertia_kg_m2)
        .fold(f64::INFINITY, f64::min)
}

/// The Christoffel matrix `C_ij = ½ Σ_k (∂M_ij/∂q_k + ∂M_ik/∂q_j − ∂M_kj/∂q_i)·q̇_k` and
/// `Ṁ = Σ_k ∂M/∂q_k·q̇_k`.
fn christoffel_matrix(model: &Model, t: &Trig, q_dot: &Vector7) -> (Matrix7, Matrix7) {
    let dm: [Matrix7; 7] = std::array::from_fn(|k| model.dmass_dq(t, k));
    let mut c = Matrix7::zeros();
    let mut m_dot = Matrix7::zeros();
    for i in 0..7 {
        for j in 0..7 {
            let mut acc = 0.0;
            for k in 0..7 {
                acc += 0.5 * (dm[k][(i, j)] + dm[j][(i, k)] - dm[i][(k, j)]) * q_dot[k];
            }
            c[(i, j)] = acc;
        }
    }
    for k in 0..7 {
        m_dot += dm[k] * q_dot[k];
    }
    (c, m_dot)
}

/// Mθ at active angles θ on the branch of `base` (branch-following FK).
fn m_theta_at(model: &Model, base: &Configuration, theta: &Vector3<f64>) -> Matrix3<f64> {
    let m = model.manipulator();
    let (q, _) = follow_branch(m, base, theta, &tight_fk())
        .unwrap_or_else(|e| panic!("FK from {base:?} to {theta:?}: {e}"));
    let kin = Kinematics::new(m, &q).expect("regular");
    let rates = kin.rates(m, &Vector3::zeros());
    *model.reduced(&kin, &rates).m_theta()
}

// ---------------------------------------------------------------------------------------------
// Mass matrices.

proptest! {
    #![proptest_config(config())]

    /// M (7×7) and Mθ (3×3) are symmetric, and their smallest eigenvalue is at least the
    /// smallest body inertia (see [`min_inertia`]), up to rounding of the eigen-solver.
    #[test]
    fn mass_matrices_are_symmetric_positive_definite(q in configuration()) {
        let model = Model::paper();
        let m = model.manipulator();
        let kin = Kinematics::new(m, &q).unwrap();
        let rates = kin.rates(m, &Vector3::zeros());
        let i_min = min_inertia(&model);

        let mm = model.mass_matrix(kin.trig());
        prop_assert!((mm - mm.transpose()).amax() <= ROUNDING * mm.amax());
        let lmin = mm.symmetric_eigenvalues().min();
        prop_assert!(lmin >= i_min * (1.0 - ROUNDING) - ROUNDING * mm.amax(), "λmin(M) = {lmin:e}");

        for red in [model.reduced(&kin, &rates), model.reduced_from_full(&kin, &rates)] {
            let mt = red.m_theta();
            prop_assert!((mt - mt.transpose()).amax() <= ROUNDING * mt.amax());
            let sym = (mt + mt.transpose()) * 0.5;
            let lmin = sym.symmetric_eigenvalues().min();
            prop_assert!(lmin >= i_min * (1.0 - ROUNDING) - ROUNDING * mt.amax(), "λmin(Mθ) = {lmin:e}");
            prop_assert!(mt.cholesky().is_some());
            prop_assert!(red.is_positive_definite());
        }
    }

    /// `∂M/∂q_k` (analytic) against central differences of M along q_k (M depends on q only,
    /// not on the constraints, so q is perturbed freely). Every entry of M is a sum of
    /// `m·L·L'·cos(q_a − q_b + δ)` terms (and constants), so `|∂³M/∂q_k³| ≤ |M|₁ =: μ`, the
    /// sum of the absolute amplitudes, bounded by `Σ m·(Σ L)²` over the bodies. Error
    /// `≤ h²μ/6 + eps·μ/h`, smallest at `h = (3 eps)^{1/3} ≈ 9·10⁻⁶`; the bound is then
    /// `≈ 1.2·10⁻¹⁰·μ`, and we allow 4 times that.
    #[test]
    fn mass_matrix_derivative_matches_central_differences(q in configuration()) {
        let model = Model::paper();
        let t = Trig::new(&q);
        let mu: f64 = model
            .bodies()
            .iter()
            .map(|b| b.mass_kg * b.centre.terms().iter().map(|x| x.length_m).sum::<f64>().powi(2) + b.inertia_kg_m2)
            .sum();
        let h = (3.0 * EPS).cbrt();
        let bound = 4.0 * (h * h * mu / 6.0 + EPS * mu / h);
        for k in 0..7 {
            let mut qp = q.q();
            let mut qm = q.q();
            qp[k] += h;
            qm[k] -= h;
            let mp = model.mass_matrix(&Trig::new(&Configuration::from_q(&qp)));
            let mmn = model.mass_matrix(&Trig::new(&Configuration::from_q(&qm)));
            let fd = (mp - mmn) / (2.0 * h);
            let an = model.dmass_dq(&t, k);
            let err = (fd - an).amax();
            prop_assert!(err <= bound, "k = {k}: |FD − analytic| = {err:e} > {bound:e}");
        }
    }

    /// `Ṁ − 2C` is skew-symmetric (Christoffel C, 7 coordinates, q̇ = Jqθ·θ̇ on the constraint
    /// manifold), `xᵀ(Ṁ − 2C)x = 0`, and `C·q̇` from the matrix equals
    /// [`Model::coriolis_christoffel`]. Scale: `Σ_k |∂M/∂q_k|·|q̇_k|`.
    #[test]
    fn m_dot_minus_two_c_is_skew_symmetric(q in configuration(), td in theta_dot(), x in unit7()) {
        let model = Model::paper();
        let m = model.manipulator();
        let kin = Kinematics::new(m, &q).unwrap();
        let rates = kin.rates(m, &td);
        let qd = rates.q_dot;
        let (c, m_dot) = christoffel_matrix(&model, kin.trig(), &qd);
        let scale: f64 = (0..7).map(|k| model.dmass_dq(kin.trig(), k).amax() * qd[k].abs()).sum();
        let n = m_dot - c * 2.0;
        prop_assert!((n + n.transpose()).amax() <= ROUNDING * scale);
        prop_assert!(x.dot(&(n * x)).abs() <= ROUNDING * scale * x.norm_squared());
        let cq = model.coriolis_christoffel(kin.trig(), &qd);
        prop_assert!((c * qd - cq).amax() <= ROUNDING * scale * qd.amax());
    }

    /// The two independent forms of `C·q̇` (Christoffel symbols with the analytic ∂M/∂q, and
    /// `Σ m·Jvᵀ·J̇v·q̇`) agree. Scale `|M|·|q̇|²`: every term is `m·L·L'·q̇_a·q̇_b`.
    #[test]
    fn coriolis_forms_agree(q in configuration(), td in theta_dot()) {
        let model = Model::paper();
        let m = model.manipulator();
        let kin = Kinematics::new(m, &q).unwrap();
        let qd = kin.rates(m, &td).q_dot;
        let a = model.coriolis_christoffel(kin.trig(), &qd);
        let b = model.coriolis_planar(kin.trig(), &qd);
        let scale = model.mass_matrix(kin.trig()).amax() * qd.amax().powi(2);
        prop_assert!((a - b).amax() <= ROUNDING * scale, "{:e} vs scale {scale:e}", (a - b).amax());
    }

    /// The body-by-body reduced model equals `Jqθᵀ M Jqθ`, `Jqθᵀ (M J̇qθθ̇ + C q̇)`. Scales
    /// `|Mθ|` and `|Mθ|·|q̇|² + |M|·|J̇qθθ̇|·|Jqθ|`.
    #[test]
    fn fast_reduced_model_equals_the_seven_coordinate_one(q in configuration(), td in theta_dot()) {
        let model = Model::paper();
        let m = model.manipulator();
        let kin = Kinematics::new(m, &q).unwrap();
        let rates = kin.rates(m, &td);
        let fast = model.reduced(&kin, &rates);
        let full = model.reduced_from_full(&kin, &rates);
        let mm = model.mass_matrix(kin.trig());
        let jq = kin.j_q_theta().amax();
        prop_assert!((fast.m_theta() - full.m_theta()).amax() <= ROUNDING * full.m_theta().amax());
        let c_scale = mm.amax() * jq * jq * rates.q_dot.amax().powi(2)
            + mm.amax() * rates.jdot_q_theta_theta_dot.amax() * jq;
        prop_assert!(
            (fast.c_theta_theta_dot() - full.c_theta_theta_dot()).amax() <= ROUNDING * c_scale,
            "{:e} vs scale {c_scale:e}", (fast.c_theta_theta_dot() - full.c_theta_theta_dot()).amax()
        );
        prop_assert_eq!(fast.s(), kin.s());
        let e_full = model.kinetic_energy_full(kin.trig(), &rates.q_dot);
        prop_assert!((fast.kinetic_energy(&td) - e_full).abs() <= ROUNDING * e_full);
    }

    /// The reduced model and the multiplier form (eq. 21) give the same θ̈; `Reduced::inverse`
    /// undoes `forward`; the multiplier solution satisfies the acceleration constraint
    /// `Jηq q̈ + J̇ηq q̇ = 0`; and the joint forces on the platform satisfy the platform's moment
    /// equation about its centroid and each passive link's moment equation about its elbow.
    #[test]
    fn multiplier_form_matches_reduced_model_and_joint_forces_balance(
        q in configuration(), td in theta_dot(), tau in torque()
    ) {
        let model = Model::paper();
        check_multipliers(&model, &q, &td, &tau)?;
    }

    /// The platform's mass centre may be written through any leg: the reduced model does not
    /// change. Scales as in [`fast_reduced_model_equals_the_seven_coordinate_one`].
    #[test]
    fn reduced_model_does_not_depend_on_the_platform_chain(q in configuration(), td in theta_dot()) {
        let m = manip();
        let kin = Kinematics::new(&m, &q).unwrap();
        let rates = kin.rates(&m, &td);
        let reds: Vec<_> = Leg::ALL
            .into_iter()
            .map(|leg| Model::with_platform_leg(m.clone(), leg).reduced(&kin, &rates))
            .collect();
        let mt_scale = reds[0].m_theta().amax();
        let c_scale = mt_scale * rates.q_dot.amax().powi(2)
            + mt_scale * rates.jdot_q_theta_theta_dot.amax();
        for r in &reds[1..] {
            prop_assert!((r.m_theta() - reds[0].m_theta()).amax() <= ROUNDING * mt_scale);
            prop_assert!((r.c_theta_theta_dot() - reds[0].c_theta_theta_dot()).amax() <= ROUNDING * c_scale);
        }
    }

    /// The joint forces are physical: whichever leg the platform's chain runs through, the
    /// multiplier form gives the same q̈ and the same forces on the platform, and they pass the
    /// moment checks of [`check_multipliers`]. (The multipliers λ themselves differ: they
    /// belong to the off-manifold extension of T that the chain defines.)
    #[test]
    fn joint_forces_do_not_depend_on_the_platform_chain(
        q in configuration(), td in theta_dot(), tau in torque()
    ) {
        let m = manip();
        let kin = Kinematics::new(&m, &q).unwrap();
        let rates = kin.rates(&m, &td);
        let sols: Vec<_> = Leg::ALL
            .into_iter()
            .map(|leg| {
                let model = Model::with_platform_leg(m.clone(), leg);
                check_multipliers(&model, &q, &td, &tau).map(|()| model.multipliers(&kin, &rates, &tau).unwrap())
            })
            .collect::<Result<_, _>>()?;
        let f_scale = sols[0].joint_force_on_platform_n.iter().map(|f| norm(*f)).fold(0.0, f64::max);
        for s in &sols[1..] {
            prop_assert!((s.q_ddot - sols[0].q_ddot).amax() <= SOLVE * sols[0].q_ddot.amax());
            for i in 0..3 {
                let d = sub(s.joint_force_on_platform_n[i], sols[0].joint_force_on_platform_n[i]);
                prop_assert!(norm(d) <= SOLVE * f_scale, "vertex {}: {:?} vs {:?}", i + 1,
                    s.joint_force_on_platform_n[i], sols[0].joint_force_on_platform_n[i]);
            }
        }
    }

    /// [`Model::evaluate_from`] (FK predicted from the previous step's factored Jacobians, FK's
    /// trig reused) and [`Model::evaluate`] (everything from the configuration) agree. Both FK
    /// results satisfy `|η|∞ ≤ tol` (1e-13 m), so their passive angles differ by at most
    /// `2·tol·|Jηφ⁻¹|∞` (to first order), and everything downstream by rounding on top of that.
    #[test]
    fn evaluate_from_kinematics_matches_evaluate(
        q in configuration(), td in theta_dot(), step in vector3(1.0)
    ) {
        let model = Model::paper();
        let m = model.manipulator();
        let opts = BranchOptions::default();
        let scale = PotentialScale::default();
        let kin = Kinematics::new(m, &q).unwrap();
        // A step well inside the fold's distance ~S² (see LAGRANGE_H).
        let theta = q.theta + step * (EVALUATE_STEP * kin.s() * kin.s());
        let a = model.evaluate(&q, &theta, &td, scale, &opts).unwrap();
        let b = model.evaluate_from(&kin, &theta, &td, scale, &opts).unwrap();
        prop_assert_eq!(a.config.theta, b.config.theta);
        let inv = a.vel.kin.j_eta_phi().try_inverse().unwrap();
        let inv_norm = (0..4).map(|i| inv.row(i).abs().sum()).fold(0.0, f64::max);
        let dphi_bound = 2.0 * opts.tol_m * inv_norm + ROUNDING;
        let dphi = (a.config.phi_p() - b.config.phi_p()).amax();
        prop_assert!(dphi <= dphi_bound, "φ_p differ by {dphi:e} > {dphi_bound:e}");
        // Mθ moves with φ_p at a rate ≲ |Mθ|·|Jφθ|²/S² per radian (the fold scaling).
        let rel = dphi_bound * (1.0 + a.vel.kin.j_phi_theta().amax()).powi(2) / (kin.s() * kin.s()) + ROUNDING;
        let mt = a.reduced.m_theta().amax();
        prop_assert!((a.reduced.m_theta() - b.reduced.m_theta()).amax() <= rel * mt);
        let c_scale = mt * a.vel.rates.q_dot.amax().powi(2) + mt * a.vel.rates.jdot_q_theta_theta_dot.amax();
        prop_assert!((a.reduced.c_theta_theta_dot() - b.reduced.c_theta_theta_dot()).amax() <= rel * c_scale);
    }

    /// [`Model::evaluate_from_into`] builds, in a buffer holding an unrelated evaluation,
    /// exactly what [`Model::evaluate_from`] returns: the same operations on the same inputs,
    /// so bit for bit, with nothing left over from the buffer's earlier contents.
    #[test]
    fn evaluate_from_into_equals_evaluate_from(
        q in configuration(), q_other in configuration(), td in theta_dot(), step in vector3(1.0)
    ) {
        let model = Model::paper();
        let m = model.manipulator();
        let opts = BranchOptions::default();
        let scale = PotentialScale::default();
        let kin = Kinematics::new(m, &q).unwrap();
        let theta = q.theta + step * (EVALUATE_STEP * kin.s() * kin.s());
        let by_value = model.evaluate_from(&kin, &theta, &td, scale, &opts).unwrap();
        let kin_other = Kinematics::new(m, &q_other).unwrap();
        let mut out = model
            .evaluate_from(&kin_other, &q_other.theta, &(td * -2.0), scale, &opts)
            .unwrap();
        model.evaluate_from_into(&kin, &theta, &td, scale, &opts, &mut out).unwrap();
        prop_assert_eq!(out.config, by_value.config);
        prop_assert_eq!(out.fk, by_value.fk);
        prop_assert_eq!(out.vel.kin.trig(), by_value.vel.kin.trig());
        prop_assert_eq!(out.vel.kin.j_phi_theta(), by_value.vel.kin.j_phi_theta());
        prop_assert_eq!(out.vel.kin.s(), by_value.vel.kin.s());
        prop_assert_eq!(out.vel.kin.j_eta_phi(), by_value.vel.kin.j_eta_phi());
        prop_assert_eq!(out.vel.rates, by_value.vel.rates);
        prop_assert_eq!(out.vel.j1, by_value.vel.j1);
        prop_assert_eq!(out.vel.j1_dot_theta_dot, by_value.vel.j1_dot_theta_dot);
        prop_assert_eq!(out.vel.dp_dtheta, by_value.vel.dp_dtheta);
        prop_assert_eq!(out.reduced.m_theta(), by_value.reduced.m_theta());
        prop_assert_eq!(out.reduced.c_theta_theta_dot(), by_value.reduced.c_theta_theta_dot());
        let tau = Vector3::new(0.1, -0.2, 0.3);
        prop_assert_eq!(out.reduced.forward(&tau).unwrap(), by_value.reduced.forward(&tau).unwrap());
    }

    /// `Cθ·θ̇` equals Lagrange's equations on the reduced kinetic energy
    /// `T(θ, θ̇) = ½ θ̇ᵀ Mθ(θ) θ̇` with θ̈ = 0: `Cθθ̇ = Ṁθ θ̇ − ∂T/∂θ`, where Ṁθ is the derivative
    /// of Mθ along `θ(t) = θ + t θ̇` and `∂T/∂θ_k = ½ θ̇ᵀ (∂Mθ/∂θ_k) θ̇`, both by finite
    /// differences; each Mθ(θ') comes from branch-following FK (tolerance 1e-15 m). See
    /// [`LAGRANGE_H`] and [`LAGRANGE_TOL`] for the step and the allowance.
    #[test]
    fn reduced_coriolis_matches_lagrange_by_finite_differences(q in configuration(), td in theta_dot()) {
        let model = Model::paper();
        let m = model.manipulator();
        let kin = Kinematics::new(m, &q).unwrap();
        let red = model.reduced(&kin, &kin.rates(m, &td));
        let s2 = kin.s() * kin.s();
        let h = LAGRANGE_H * s2;
        // Richardson: the h² terms of the two central differences cancel.
        let fd = (lagrange_fd(&model, &q, &td, 0.5 * h) * 4.0 - lagrange_fd(&model, &q, &td, h)) / 3.0;
        let scale = red.m_theta().amax() * td.amax().powi(2) / s2;
        let err = (fd - red.c_theta_theta_dot()).amax();
        prop_assert!(err <= LAGRANGE_TOL * scale, "|FD − Cθθ̇| = {err:e}, scale {scale:e}, S = {}", kin.s());
    }
}

/// Size of the random FK step of [`evaluate_from_kinematics_matches_evaluate`] per component,
/// in units of `S²` (radians).
const EVALUATE_STEP: f64 = 1e-2;

/// Step of the Lagrange finite differences (max-norm of the change of θ) in units of `S²`.
///
/// Near a type-II singularity forward kinematics has a fold: the distance in θ to it shrinks
/// like `S²`, and so does every length over which Mθ(θ) varies (its k-th derivatives grow like
/// `S^{-2k}`). So the step is `h = LAGRANGE_H·S²` and errors are measured against
/// `|Mθ|·|θ̇|²/S²` (the size of one θ-derivative of Mθ times |θ̇|²).
const LAGRANGE_H: f64 = 1e-3;
/// Allowance of the Lagrange finite differences, relative to `|Mθ|·|θ̇|²/S²`.
///
/// Central differences at h and h/2 combined by Richardson leave `≈ c·h⁴` truncation plus
/// `≈ 3δ/h` of noise, δ the FK-limited noise of Mθ (`≲ 10⁻¹⁵` relative, so `≲ 3·10⁻¹⁰` at
/// the smallest step `10⁻³·S_MIN² = 10⁻⁵`). Calibration over 3000 random cases: the largest
/// error was `8·10⁻⁷` of the scale, and it fell by `10⁴` when `LAGRANGE_H` fell from 10⁻² to
/// 10⁻³ — the h⁴ law of truncation, not a model error (a wrong term would not shrink with h).
/// We allow about 12 times the largest seen.
const LAGRANGE_TOL: f64 = 1e-5;

/// `Ṁθθ̇ − ∂T/∂θ` by central differences with step `h` (max-norm of the change of θ).
fn lagrange_fd(model: &Model, q: &Configuration, td: &Vector3<f64>, h: f64) -> Vector3<f64> {
    let th = q.theta;
    // Ṁθ·θ̇ along θ + tθ̇: step h/|θ̇|∞ in t.
    let ht = h / td.amax();
    let m_dot = (m_theta_at(model, q, &(th + td * ht)) - m_theta_at(model, q, &(th - td * ht)))
        / (2.0 * ht);
    let mut dt_dtheta = Vector3::zeros();
    for k in 0..3 {
        let mut e = Vector3::zeros();
        e[k] = h;
        let dm = (m_theta_at(model, q, &(th + e)) - m_theta_at(model, q, &(th - e))) / (2.0 * h);
        dt_dtheta[k] = 0.5 * td.dot(&(dm * td));
    }
    m_dot * td - dt_dtheta
}

/// The checks of [`multiplier_form_matches_reduced_model_and_joint_forces_balance`].
fn check_multipliers(
    model: &Model,
    q: &Configuration,
    td: &Vector3<f64>,
    tau: &Vector3<f64>,
) -> Result<(), TestCaseError> {
    let m = model.manipulator();
    let kin = Kinematics::new(m, q).unwrap();
    let rates = kin.rates(m, td);
    let red = model.reduced(&kin, &rates);
    let acc = red.forward(tau).unwrap();
    // Scale of θ̈: |Mθ⁻¹|·|τ − Cθθ̇|.
    let inv = red.m_theta().try_inverse().unwrap();
    let acc_scale = inv.amax() * (tau - red.c_theta_theta_dot()).amax();
    prop_assert!(
        (red.inverse(&acc) - tau).amax() <= SOLVE * (tau.amax() + red.c_theta_theta_dot().amax())
    );

    let sol = model.multipliers(&kin, &rates, tau).unwrap();
    let qdd = sol.q_ddot;
    let acc_kkt = qdd.fixed_rows::<3>(0).into_owned();
    prop_assert!(
        (acc_kkt - acc).amax() <= SOLVE * acc_scale,
        "θ̈ reduced {acc:?} vs multipliers {acc_kkt:?}"
    );
    // q̈ = Jqθ θ̈ + J̇qθ θ̇ (eq. 23).
    let qdd_red = kin.j_q_theta() * acc + rates.jdot_q_theta_theta_dot;
    let qdd_scale = kin.j_q_theta().amax() * acc_scale + rates.jdot_q_theta_theta_dot.amax();
    prop_assert!((qdd - qdd_red).amax() <= SOLVE * qdd_scale);

    // Acceleration-level constraint.
    let jeq = kin.j_eta_q();
    let g = kin.jdot_eta_q_q_dot(m, &rates.q_dot);
    let res = jeq * qdd + g;
    let c_scale = jeq.amax() * qdd.amax() + g.amax();
    prop_assert!(res.amax() <= SOLVE * c_scale, "Jηq q̈ + J̇ηq q̇ = {res:?}");

    // Platform: I_p·α̈ = Σ (p_i − pc) × f_i.
    let t = &kin.trig();
    let f = sol.joint_force_on_platform_n;
    let pc = closure::centroid(m, t);
    let ip = m.spec().platform_body.inertia_kg_m2;
    let mut moment = 0.0;
    let mut m_scale = ip * qdd[6].abs();
    for i in 0..3 {
        let arm = sub(closure::vertex_through_leg(m, t, i), pc);
        moment += cross(arm, f[i]);
        m_scale += norm(arm) * norm(f[i]);
    }
    prop_assert!(
        (ip * qdd[6] - moment).abs() <= SOLVE * m_scale,
        "platform: I α̈ = {:e}, Σ (p − pc) × f = {moment:e}",
        ip * qdd[6]
    );

    // Passive link i (no torque at either of its joints): about its elbow e_i,
    // m (c − e_i) × a_c + I φ̈_i = (p_i − e_i) × (−f_i).
    for i in 0..3 {
        let body = model
            .bodies()
            .iter()
            .find(|b| b.id == BodyId::Passive(Leg::ALL[i]))
            .unwrap();
        let c = body.centre.position(t);
        let a_c: Vector2<f64> = body.centre.jacobian(t) * qdd + body.centre.bias(t, &rates.q_dot);
        let e = closure::elbow(m, t, i);
        let lhs =
            body.mass_kg * cross(sub(c, e), [a_c[0], a_c[1]]) + body.inertia_kg_m2 * qdd[3 + i];
        let arm = sub(closure::vertex_through_leg(m, t, i), e);
        let rhs = -cross(arm, f[i]);
        let scale = body.mass_kg * norm(sub(c, e)) * a_c.norm()
            + body.inertia_kg_m2 * qdd[3 + i].abs()
            + norm(arm) * norm(f[i]);
        prop_assert!(
            (lhs - rhs).abs() <= SOLVE * scale,
            "passive link {}: dH/dt = {lhs:e}, moment of −f = {rhs:e}",
            i + 1
        );
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Free and forced motion.

/// An open-loop "controller": it applies `τ(t)` whatever the state, so that the runner's
/// RK4 integrates the plant under a known torque.
struct OpenLoop<F>(F);

impl<F: Fn(f64) -> Vector3<f64> + Send + Sync> Controller for OpenLoop<F> {
    fn name(&self) -> &'static str {
        "open-loop"
    }
    fn compute(&self, input: &ControlInput<'_>) -> Result<ControlOutput, ControlError> {
        Ok(ControlOutput {
            tau: (self.0)(input.t_s),
            tau_s: Vector3::zeros(),
            theta_ddot: Vector3::zeros(),
            error: Vector2::zeros(),
            error_rate: Vector2::zeros(),
        })
    }
}

/// What a run reports.
struct Run {
    /// Largest `|T(t) − T(0) − W(t)|`, joules (W = ∫τ·θ̇ dt).
    max_power_balance_error_j: f64,
    /// `T(0)`, joules.
    initial_energy_j: f64,
    /// Largest `|T(t) − T(0)|`, joules.
    max_energy_change_j: f64,
    /// Largest loop residual, metres.
    max_loop_residual_m: f64,
    /// Smallest `|S|` along the run.
    min_abs_s: f64,
    /// Largest `|T − ½ q̇ᵀ M q̇|` (reduced against 7-coordinate energy), joules.
    max_energy_form_gap_j: f64,
}

/// The runner's fixed-step RK4 on `(θ, θ̇, W)` (branch-following FK at every stage) under
/// the open-loop torque `tau`, from `q0` at rates `theta_dot0`, every step recorded; the
/// invariants are read from the records.
fn rk4_run(
    model: &Model,
    q0: &Configuration,
    theta_dot0: &Vector3<f64>,
    tau: impl Fn(f64) -> Vector3<f64> + Send + Sync + 'static,
    dt: f64,
    steps: usize,
) -> Run {
    let m = model.manipulator();
    let mut settings = RunSettings::paper();
    settings.integrator = Integrator::Rk4 { dt_s: dt };
    settings.duration_s = steps as f64 * dt;
    settings.output_interval_s = dt;
    let sim = Simulation::builder(
        model.clone(),
        Box::new(OpenLoop(tau)),
        Reference::paper_circle(),
        WorkingMode::of(q0),
        closure::pose_of(m, q0),
    )
    .theta_dot0(*theta_dot0)
    .settings(settings)
    .build()
    .expect("valid settings, the start is reachable");
    let result = sim.run();
    assert_eq!(
        result.stop,
        StopReason::Completed,
        "{}",
        result.stop.describe()
    );
    assert_eq!(result.records.len(), steps + 1, "every step recorded");
    let e0 = result.records[0].kinetic_energy_j;
    let mut run = Run {
        max_power_balance_error_j: 0.0,
        initial_energy_j: e0,
        max_energy_change_j: 0.0,
        max_loop_residual_m: 0.0,
        min_abs_s: f64::INFINITY,
        max_energy_form_gap_j: 0.0,
    };
    for r in &result.records {
        let energy = r.kinetic_energy_j;
        run.max_energy_change_j = run.max_energy_change_j.max((energy - e0).abs());
        run.max_power_balance_error_j = run
            .max_power_balance_error_j
            .max((energy - e0 - r.work_j).abs());
        run.max_loop_residual_m = run.max_loop_residual_m.max(loop_residual(m, &r.config));
        run.min_abs_s = run.min_abs_s.min(r.s.abs());
        let kin = Kinematics::new(m, &r.config).expect("regular along the run");
        let rates = kin.rates(m, &r.theta_dot);
        let e_full = model.kinetic_energy_full(kin.trig(), &rates.q_dot);
        run.max_energy_form_gap_j = run.max_energy_form_gap_j.max((energy - e_full).abs());
    }
    run
}

/// RK4 step, s.
const DT_S: f64 = 1e-4;
/// Duration of the runs, s (as the paper's figures).
const DURATION_S: f64 = 2.5;
/// Initial active rates of the free and forced runs from the paper's start pose, rad/s
/// (norm 0.3). Chosen so the free motion stays far from S = 0 (|S| ≥ 1.2 throughout, reported
/// by the test); (0.1, 0.2, −0.2) for instance drifts to |S| ≈ 6·10⁻⁴ within 2.5 s.
const THETA_DOT0: [f64; 3] = [-0.2, 0.1, 0.2];
/// Amplitude of the smooth test torques, N·m.
const TAU_AMPLITUDE: f64 = 0.05;
/// Angular frequencies of the smooth test torques, rad/s.
const TAU_OMEGA: [f64; 3] = [6.0, 7.0, 8.0];
/// Energy conservation (relative). RK4's error per unit time is ~(ω·dt)⁴·ω with ω ≲ 1 rad/s
/// here, ~10⁻¹⁶ over the run; what remains is forward kinematics at 10⁻¹³ m per stage.
const ENERGY_REL_TOL: f64 = 1e-9;
/// Power balance `|T(t) − T(0) − ∫τ·θ̇ dt|`, joules.
const POWER_TOL_J: f64 = 1e-8;
/// Loop residual along the runs, metres (forward kinematics converges to 10⁻¹³ m).
const LOOP_TOL_M: f64 = 1e-12;

fn steps() -> usize {
    (DURATION_S / DT_S).round() as usize
}

#[test]
fn free_motion_conserves_kinetic_energy() {
    let (m, q0) = rrr3::reference::paper_start();
    let model = Model::new(m);
    let run = rk4_run(
        &model,
        &q0,
        &Vector3::from(THETA_DOT0),
        |_| Vector3::zeros(),
        DT_S,
        steps(),
    );
    let rel = run.max_energy_change_j / run.initial_energy_j;
    println!(
        "free motion: T0 = {:.6e} J, max |ΔT|/T0 = {rel:.2e}, max loop residual {:.2e} m, min |S| {:.3}",
        run.initial_energy_j, run.max_loop_residual_m, run.min_abs_s
    );
    assert!(run.initial_energy_j > 0.0);
    assert!(rel <= ENERGY_REL_TOL, "max |ΔT|/T0 = {rel:e}");
    assert!(
        run.max_loop_residual_m <= LOOP_TOL_M,
        "loop residual {:e}",
        run.max_loop_residual_m
    );
    assert!(run.max_energy_form_gap_j <= ROUNDING * run.initial_energy_j);
    assert!(
        run.min_abs_s > S_MIN,
        "the run came near a singularity: min |S| = {}",
        run.min_abs_s
    );
}

#[test]
fn forced_motion_balances_work_and_kinetic_energy() {
    let (m, q0) = rrr3::reference::paper_start();
    let model = Model::new(m);
    // Smooth torques: cosines of different frequencies, TAU_AMPLITUDE each. Cosines give the
    // rates no mean drift (∫cos = sin/ω); with sines, or at lower frequencies, the motion runs
    // into S = 0 within 2.5 s.
    let tau = |t: f64| {
        Vector3::new(
            (TAU_OMEGA[0] * t).cos(),
            (TAU_OMEGA[1] * t).cos(),
            (TAU_OMEGA[2] * t).cos(),
        ) * TAU_AMPLITUDE
    };
    let run = rk4_run(&model, &q0, &Vector3::from(THETA_DOT0), tau, DT_S, steps());
    println!(
        "forced motion: T0 = {:.6e} J, max |ΔT| = {:.3e} J, max |ΔT − W| = {:.2e} J, loop residual {:.2e} m, min |S| {:.3}",
        run.initial_energy_j,
        run.max_energy_change_j,
        run.max_power_balance_error_j,
        run.max_loop_residual_m,
        run.min_abs_s
    );
    // The torques do real work: the balance is not trivially satisfied.
    assert!(run.max_energy_change_j > 1e3 * POWER_TOL_J);
    assert!(
        run.max_power_balance_error_j <= POWER_TOL_J,
        "|ΔT − W| = {:e} J",
        run.max_power_balance_error_j
    );
    assert!(run.max_loop_residual_m <= LOOP_TOL_M);
    assert!(run.min_abs_s > S_MIN, "min |S| = {}", run.min_abs_s);
}

// ---------------------------------------------------------------------------------------------
// Singular configurations.

/// Position of the α search for S = 0 (the paper's circle centre).
const SINGULAR_SEARCH_XY: (f64, f64) = (0.30, 0.20);
/// Step of the α scan that brackets a sign change of S.
const SINGULAR_SCAN_STEP_RAD: f64 = 0.01;

/// A configuration with `|S|` at rounding level, by bisection on α of IK at a fixed position:
/// the bracket's ends and the configuration in between stay in one working mode.
fn singular_configuration(m: &Manipulator) -> (Configuration, Configuration) {
    let (x_m, y_m) = SINGULAR_SEARCH_XY;
    let ik = |alpha_rad: f64| {
        inverse_kinematics(
            m,
            &Pose {
                x_m,
                y_m,
                alpha_rad,
            },
            WorkingMode::PAPER,
        )
        .ok()
    };
    let s_of = |q: &Configuration| singularity_s(&Trig::new(q));
    let n = (2.0 * std::f64::consts::PI / SINGULAR_SCAN_STEP_RAD) as usize;
    for j in 0..n {
        let a0 = -std::f64::consts::PI + j as f64 * SINGULAR_SCAN_STEP_RAD;
        let a1 = a0 + SINGULAR_SCAN_STEP_RAD;
        let (Some(q0), Some(q1)) = (ik(a0), ik(a1)) else {
            continue;
        };
        if closure::type_i_measure(&Trig::new(&q0)) < TYPE_I_MIN || s_of(&q0) * s_of(&q1) >= 0.0 {
            continue;
        }
        let (mut lo, mut hi, s_lo) = (a0, a1, s_of(&q0));
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            let s = s_of(&ik(mid).expect("inside a reachable bracket"));
            if s * s_lo > 0.0 { lo = mid } else { hi = mid }
        }
        return (ik(0.5 * (lo + hi)).unwrap(), q0);
    }
    panic!("no sign change of S found along α at {SINGULAR_SEARCH_XY:?}");
}

#[test]
fn singular_configurations_give_typed_errors_never_nan() {
    let model = Model::paper();
    let m = model.manipulator();
    let (qs, q_regular) = singular_configuration(m);
    let s = singularity_s(&Trig::new(&qs));
    assert!(s.abs() < 1e-12, "bisection reached only |S| = {s:e}");
    assert!(loop_residual(m, &qs) < 1e-14);

    // The velocity layer refuses to invert Jηφ.
    match Kinematics::new(m, &qs) {
        Err(VelocityError::Singular { s_value, .. }) => assert_eq!(s_value, s),
        other => panic!("expected VelocityError::Singular, got {other:?}"),
    }
    let td = Vector3::new(0.3, -0.2, 0.5);
    let opts = BranchOptions::default();
    // From the singular configuration: branch following cannot even predict.
    match model.evaluate(&qs, &qs.theta, &td, PotentialScale::default(), &opts) {
        Err(DynamicsError::Geometry(GeometryError::Singular { .. })) => {}
        other => panic!("expected a geometry Singular error, got {other:?}"),
    }
    // From a regular configuration nearby onto the singular active angles: an error of some
    // kind, or a finite result if FK stops short of S = 0 outside the threshold.
    match model.evaluate(&q_regular, &qs.theta, &td, PotentialScale::default(), &opts) {
        Err(e) => assert!(!e.to_string().is_empty()),
        Ok(ev) => {
            assert!(ev.vel.kin.s().abs() >= opts.s_threshold);
            assert!(
                ev.reduced
                    .m_theta()
                    .iter()
                    .chain(ev.reduced.c_theta_theta_dot().iter())
                    .all(|v| v.is_finite())
            );
        }
    }
    // Walk toward the singularity on its branch, along the IK path θ(α) at the fixed position:
    // every evaluation is Ok and finite (with |S| above the threshold) or a typed error.
    let (alpha_r, alpha_s) = (q_regular.alpha, qs.alpha);
    let (x_m, y_m) = SINGULAR_SEARCH_XY;
    let mut prev = q_regular;
    let steps = 200;
    let (mut errors, mut min_s) = (0, f64::INFINITY);
    for k in 1..=steps {
        let alpha_rad = alpha_r + (alpha_s - alpha_r) * (k as f64 / steps as f64);
        let th = inverse_kinematics(
            m,
            &Pose {
                x_m,
                y_m,
                alpha_rad,
            },
            WorkingMode::PAPER,
        )
        .unwrap()
        .theta;
        match model.evaluate(&prev, &th, &td, PotentialScale::default(), &opts) {
            Ok(ev) => {
                min_s = min_s.min(ev.vel.kin.s().abs());
                assert!(ev.vel.kin.s().abs() >= opts.s_threshold);
                assert!(ev.reduced.m_theta().iter().all(|v| v.is_finite()));
                assert!(ev.reduced.c_theta_theta_dot().iter().all(|v| v.is_finite()));
                let tau = Vector3::new(0.1, 0.0, -0.1);
                match ev.reduced.forward(&tau) {
                    Ok(acc) => assert!(acc.iter().all(|v| v.is_finite())),
                    Err(e) => assert!(matches!(e, DynamicsError::Singular { .. }), "{e}"),
                }
                match model.multipliers(&ev.vel.kin, &ev.vel.rates, &tau) {
                    Ok(sol) => assert!(
                        sol.q_ddot
                            .iter()
                            .chain(sol.lambda.iter())
                            .all(|v| v.is_finite())
                    ),
                    Err(e) => assert!(matches!(e, DynamicsError::Singular { .. }), "{e}"),
                }
                prev = ev.config;
            }
            Err(e) => {
                errors += 1;
                assert!(!e.to_string().contains("NaN"), "{e}");
            }
        }
    }
    // The walk really went to the singularity: it ended in errors, or came within 10⁻³ of S = 0.
    assert!(
        errors >= 1 || min_s < 1e-3,
        "errors {errors}, min |S| {min_s:e}"
    );

    // Inverting anyway (threshold 0): Mθ⁻¹ is refused or finite, never NaN.
    if let Ok(kin) = Kinematics::with_threshold(m, &qs, 0.0) {
        let rates = kin.rates(m, &td);
        let red = model.reduced(&kin, &rates);
        if let Ok(acc) = red.forward(&Vector3::new(0.1, 0.0, -0.1)) {
            assert!(acc.iter().all(|v| v.is_finite()));
        }
    }
}

#[test]
fn paper_start_reduced_model_is_regular() {
    // The reference start pose is far from both kinds of singularity, and the mass matrices
    // there are positive definite (the deterministic companion of the random tests).
    let (m, q0) = rrr3::reference::paper_start();
    let model = Model::new(m.clone());
    let kin = Kinematics::new(&m, &q0).unwrap();
    assert!(kin.s().abs() > 1.0 && kin.type_i_measure() > 0.5);
    let td = Vector3::new(0.3, -0.2, 0.5);
    let red = model.reduced(&kin, &kin.rates(&m, &td));
    assert!(red.m_theta().cholesky().is_some());
    check_multipliers(&model, &q0, &td, &Vector3::new(0.1, 0.0, -0.1)).unwrap();
}

#[test]
fn non_finite_inputs_are_reported_as_such_not_as_singularities() {
    let (m, q0) = rrr3::reference::paper_start();
    let model = Model::new(m.clone());
    let kin = Kinematics::new(&m, &q0).unwrap();
    let td = Vector3::new(0.3, -0.2, 0.5);
    let rates = kin.rates(&m, &td);
    let red = model.reduced(&kin, &rates);
    let nan = Vector3::new(f64::NAN, 0.0, 0.0);
    let inf = Vector3::new(0.0, f64::INFINITY, 0.0);
    let opts = BranchOptions::default();
    let scale = PotentialScale::default();
    for bad in [nan, inf] {
        assert!(
            matches!(red.forward(&bad), Err(DynamicsError::NonFiniteInput { .. })),
            "forward: {:?}",
            red.forward(&bad)
        );
        let r = model.multipliers(&kin, &rates, &bad);
        assert!(
            matches!(r, Err(DynamicsError::NonFiniteInput { .. })),
            "multipliers: {r:?}"
        );
        let r = model
            .evaluate(&q0, &q0.theta, &bad, scale, &opts)
            .map(|e| e.reduced);
        assert!(
            matches!(r, Err(DynamicsError::NonFiniteInput { .. })),
            "evaluate θ̇: {r:?}"
        );
        let r = model
            .evaluate(&q0, &(q0.theta + bad), &td, scale, &opts)
            .map(|e| e.reduced);
        assert!(
            matches!(r, Err(DynamicsError::NonFiniteInput { .. })),
            "evaluate θ: {r:?}"
        );
    }
}

/// The three forms of the hot path refuse the same configurations (issue 20, defect 3:
/// `evaluate` used the velocity layer's default threshold and ignored `opts.s_threshold`).
/// A step from the paper's start along a seeded direction changes |S|; with the threshold
/// between |S| before and after (their geometric mean), FK accepts the start (it checks the
/// start only) and every form refuses the solution with the same `Singular` error; with the
/// threshold below both, every form accepts it and they give the same θ.
#[test]
fn the_three_evaluations_agree_on_the_s_threshold() {
    let model = Model::paper();
    let m = model.manipulator();
    let (_, q) = rrr3::reference::paper_start();
    let td = Vector3::new(0.1, -0.2, 0.05);
    let scale = PotentialScale::default();
    let theta1 = q.theta + rrr3::reference::seeded_dtheta(7, 2e-2);
    let default = BranchOptions::default();
    let q1 = model
        .evaluate(&q, &theta1, &td, scale, &default)
        .expect("a regular step")
        .config;
    let s_of = |c: &Configuration| singularity_s(&Trig::new(c)).abs();
    // From the larger |S| to the smaller one.
    let (hi, lo) = if s_of(&q) > s_of(&q1) {
        (q, q1)
    } else {
        (q1, q)
    };
    let (s_hi, s_lo) = (s_of(&hi), s_of(&lo));
    // Far above rounding (|S| ≈ 1.2 here), so the threshold lies strictly between.
    assert!(s_hi - s_lo > 1e-6 * s_hi, "|S| {s_hi} → {s_lo}");
    let kin_hi = Kinematics::new(m, &hi).expect("regular");
    let three = |opts: &BranchOptions| {
        let a = model.evaluate(&hi, &lo.theta, &td, scale, opts);
        let b = model.evaluate_from(&kin_hi, &lo.theta, &td, scale, opts);
        let mut out = model
            .evaluate(&hi, &hi.theta, &td, scale, &default)
            .expect("regular");
        let c = model
            .evaluate_from_into(&kin_hi, &lo.theta, &td, scale, opts, &mut out)
            .map(|()| out);
        [a, b, c]
    };
    let between = BranchOptions {
        s_threshold: (s_hi * s_lo).sqrt(),
        ..default
    };
    for (form, r) in ["evaluate", "evaluate_from", "evaluate_from_into"]
        .iter()
        .zip(three(&between))
    {
        match r {
            Err(DynamicsError::Velocity(VelocityError::Singular { s_value, threshold })) => {
                assert_eq!(threshold, between.s_threshold, "{form}");
                assert!(
                    (s_value.abs() - s_lo).abs() <= 1e-9 * s_lo,
                    "{form}: S = {s_value}"
                );
            }
            other => panic!(
                "{form}: {other:?}, expected Singular below {}",
                between.s_threshold
            ),
        }
    }
    let below = BranchOptions {
        s_threshold: 0.5 * s_lo,
        ..default
    };
    let [a, b, c] = three(&below).map(|r| r.expect("accepted below both"));
    assert_eq!(a.config.theta, lo.theta);
    assert_eq!(b.config.theta, lo.theta);
    assert_eq!(c.config.theta, lo.theta);
}

/// `Model::dmass_dq` with a coordinate index past the seventh is a panic that says so (issue
/// 20: it gave silent zeros, which a Christoffel sum over a wrong range would take as a
/// valid term). Caught here with `catch_unwind`, so the test asserts the message it panics with.
#[test]
fn dmass_dq_past_the_seventh_coordinate_panics_with_a_message() {
    let model = Model::paper();
    let (_, q) = rrr3::reference::paper_start();
    let t = Trig::new(&q);
    assert!(model.dmass_dq(&t, 6).amax() > 0.0, "∂M/∂α is not zero");
    let caught = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| model.dmass_dq(&t, 7)));
    let payload = caught.expect_err("k = 7 must not give a matrix");
    let msg = payload
        .downcast_ref::<String>()
        .map(String::as_str)
        .or_else(|| payload.downcast_ref::<&str>().copied())
        .unwrap_or_default();
    assert!(msg.contains("coordinate index 7"), "{msg}");
}
