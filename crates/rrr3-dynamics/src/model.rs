//! The 7-coordinate Lagrangian model (eqs. 16–21) and the reduced model (eq. 26).

use nalgebra::{Matrix2x3, Matrix3, RowVector3, SMatrix, SVector, Vector2, Vector3, Vector4};
use rrr3_geometry::{
    BranchOptions, Configuration, FkInfo, Leg, Manipulator, PotentialScale, Trig,
    follow_branch_trig, follow_branch_with,
};
use rrr3_velocity::{BodyId, Kinematics, PointChain, Rates, VelocitySet};

use crate::DynamicsError;

/// 7×7 matrix.
pub type Matrix7 = SMatrix<f64, 7, 7>;
/// 7-vector.
pub type Vector7 = SVector<f64, 7>;

/// One rigid body with its mass-centre chain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassBody {
    /// Which body.
    pub id: BodyId,
    /// Its mass centre as a chain from a base pivot.
    pub centre: PointChain,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Inertia about the mass centre, kg·m².
    pub inertia_kg_m2: f64,
}

/// The constant parts of the mass matrix `M(q)`, for the reduced model.
///
/// Every body's mass centre is a chain `base + Σ_t L_t·e(q_{c_t} + δ_t)`, so
/// `M_kl = Σ_b m_b Σ_{t∈b, c_t=k} Σ_{u∈b, c_u=l} L_t L_u cos(q_k − q_l + δ_t − δ_u)` (plus the
/// rotational inertias on the diagonal). The diagonal is constant, and each coupled pair
/// `k < l` is `A·cos(q_k − q_l) − B·sin(q_k − q_l)` with constants `A = Σ m L_t L_u cos Δ`,
/// `B = Σ m L_t L_u sin Δ`, `Δ = δ_t − δ_u`. The paper's mechanism couples five pairs:
/// `(θ_i, φ_i)` through the passive links and the platform, and `(θ_1, α)`, `(φ_1, α)`
/// through the platform written through leg 1.
#[derive(Debug, Clone, Copy, PartialEq)]
struct MassConstants {
    /// `M_kk`, kg·m².
    diag: [f64; 7],
    /// The coupled pairs `(k, l, A, B)`, `k < l`, with `k` a θ: the first `n_theta`.
    theta_pairs: [Pair; MAX_PAIRS],
    n_theta: usize,
    /// The coupled pairs of two passive coordinates (φ or α): the first `n_passive`.
    passive_pairs: [Pair; MAX_PAIRS],
    n_passive: usize,
}

/// A coupled pair `(k, l, A, B)`: `M_kl = A·cos(q_k − q_l) − B·sin(q_k − q_l)`.
type Pair = (usize, usize, f64, f64);

/// Coupled coordinate pairs a body chain of at most three terms can create, over 7 bodies.
const MAX_PAIRS: usize = 21;

impl MassConstants {
    fn of(bodies: &[MassBody; 7]) -> Self {
        let mut diag = [0.0; 7];
        let mut pairs: Vec<Pair> = Vec::new();
        for b in bodies {
            diag[b.id.angle_index()] += b.inertia_kg_m2;
            let terms = b.centre.terms();
            for (i, t) in terms.iter().enumerate() {
                diag[t.coord] += b.mass_kg * t.length_m * t.length_m;
                for u in &terms[i + 1..] {
                    // Order the pair (k, l), k < l, and the phase Δ = δ_k − δ_l with it.
                    let (tk, tl) = if t.coord < u.coord { (t, u) } else { (u, t) };
                    let w = b.mass_kg * tk.length_m * tl.length_m;
                    let cos_d = tk.cos_off * tl.cos_off + tk.sin_off * tl.sin_off;
                    let sin_d = tk.sin_off * tl.cos_off - tk.cos_off * tl.sin_off;
                    let key = (tk.coord, tl.coord);
                    match pairs.iter_mut().find(|p| (p.0, p.1) == key) {
                        Some(p) => {
                            p.2 += w * cos_d;
                            p.3 += w * sin_d;
                        }
                        None => pairs.push((key.0, key.1, w * cos_d, w * sin_d)),
                    }
                }
            }
        }
        let mut theta_pairs = [(0, 0, 0.0, 0.0); MAX_PAIRS];
        let mut passive_pairs = [(0, 0, 0.0, 0.0); MAX_PAIRS];
        let (mut n_theta, mut n_passive) = (0, 0);
        for p in pairs {
            if p.0 < 3 {
                theta_pairs[n_theta] = p;
                n_theta += 1;
            } else {
                passive_pairs[n_passive] = p;
                n_passive += 1;
            }
        }
        Self {
            diag,
            theta_pairs,
            n_theta,
            passive_pairs,
            n_passive,
        }
    }
}

/// The dynamic model of a manipulator: its seven bodies, ready for evaluation.
#[derive(Debug, Clone)]
pub struct Model {
    manip: Manipulator,
    bodies: [MassBody; 7],
    mass: MassConstants,
    centroid: PointChain,
    /// The leg (0-based) the platform's chain runs through; the other two vertices are the
    /// cut joints whose forces the multipliers carry.
    platform_leg: Leg,
}

/// The reduced model `Mθ·θ̈ + Cθ·θ̇ = τ` at one state (eq. 26), with Mθ factored once.
///
/// Read-only: the Cholesky factor belongs to Mθ, so neither can change alone (build a new
/// one with [`Reduced::new`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reduced {
    m_theta: Matrix3<f64>,
    c_theta_theta_dot: Vector3<f64>,
    s: f64,
    /// Lower Cholesky factor of Mθ (valid when `positive_definite`).
    chol: [f64; 6],
    positive_definite: bool,
}

impl Reduced {
    /// Builds the reduced model and factors Mθ (3×3 Cholesky).
    #[inline]
    pub fn new(m_theta: Matrix3<f64>, c_theta_theta_dot: Vector3<f64>, s: f64) -> Self {
        let a = &m_theta;
        let d0 = a[(0, 0)];
        let l00 = d0.sqrt();
        let l10 = a[(1, 0)] / l00;
        let l20 = a[(2, 0)] / l00;
        let d1 = a[(1, 1)] - l10 * l10;
        let l11 = d1.sqrt();
        let l21 = (a[(2, 1)] - l20 * l10) / l11;
        let d2 = a[(2, 2)] - l20 * l20 - l21 * l21;
        let l22 = d2.sqrt();
        // Relative pivot floor: Mθ is "not positive definite" once a pivot loses all but
        // ~1e-14 of the diagonal's magnitude (it blows up like 1/S² near a singularity).
        let floor = 1e-14 * a[(0, 0)].abs().max(a[(1, 1)].abs()).max(a[(2, 2)].abs());
        let positive_definite = d0 > floor && d1 > floor && d2 > floor && l22.is_finite();
        Self {
            m_theta,
            c_theta_theta_dot,
            s,
            chol: [l00, l10, l11, l20, l21, l22],
            positive_definite,
        }
    }

    /// `Mθ = Jqθᵀ·M·Jqθ` (3×3).
    #[inline]
    pub fn m_theta(&self) -> &Matrix3<f64> {
        &self.m_theta
    }

    /// `Cθ·θ̇ = Jqθᵀ·(M·J̇qθ·θ̇ + C·q̇)`.
    #[inline]
    pub fn c_theta_theta_dot(&self) -> &Vector3<f64> {
        &self.c_theta_theta_dot
    }

    /// S at the configuration (carried into errors).
    #[inline]
    pub fn s(&self) -> f64 {
        self.s
    }

    /// Whether Mθ is (numerically) positive definite.
    #[inline]
    pub fn is_positive_definite(&self) -> bool {
        self.positive_definite
    }

    /// Forward dynamics `θ̈ = Mθ⁻¹·(τ − Cθ·θ̇)`.
    ///
    /// # Errors
    /// [`DynamicsError::NonFiniteInput`] for a NaN or infinite τ,
    /// [`DynamicsError::Singular`] when Mθ is not positive definite (near S = 0).
    #[inline]
    pub fn forward(&self, tau: &Vector3<f64>) -> Result<Vector3<f64>, DynamicsError> {
        if !tau.iter().all(|v| v.is_finite()) {
            return Err(DynamicsError::NonFiniteInput { what: "tau" });
        }
        self.solve(&(tau - self.c_theta_theta_dot))
    }

    /// Solves `Mθ·x = rhs` with the stored Cholesky factor.
    ///
    /// # Errors
    /// [`DynamicsError::Singular`] when Mθ is not positive definite.
    #[inline]
    pub fn solve(&self, rhs: &Vector3<f64>) -> Result<Vector3<f64>, DynamicsError> {
        if !self.positive_definite {
            return Err(DynamicsError::Singular { s_value: self.s });
        }
        let [l00, l10, l11, l20, l21, l22] = self.chol;
        let y0 = rhs[0] / l00;
        let y1 = (rhs[1] - l10 * y0) / l11;
        let y2 = (rhs[2] - l20 * y0 - l21 * y1) / l22;
        let x2 = y2 / l22;
        let x1 = (y1 - l21 * x2) / l11;
        let x0 = (y0 - l10 * x1 - l20 * x2) / l00;
        let x = Vector3::new(x0, x1, x2);
        if x.iter().all(|v| v.is_finite()) {
            Ok(x)
        } else {
            Err(DynamicsError::Singular { s_value: self.s })
        }
    }

    /// Inverse dynamics `τ = Mθ·θ̈ + Cθ·θ̇`.
    #[inline]
    pub fn inverse(&self, theta_ddot: &Vector3<f64>) -> Vector3<f64> {
        self.m_theta * theta_ddot + self.c_theta_theta_dot
    }

    /// Kinetic energy `T = ½·θ̇ᵀ·Mθ·θ̇`, joules.
    #[inline]
    pub fn kinetic_energy(&self, theta_dot: &Vector3<f64>) -> f64 {
        0.5 * theta_dot.dot(&(self.m_theta * theta_dot))
    }
}

/// The multiplier form's solution (eq. 21), made by [`Model`] only (`#[non_exhaustive]`).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct MultiplierSolution {
    /// `q̈` (7).
    pub q_ddot: Vector7,
    /// `λ = (λ12, λ34)`, newtons: the multipliers of η12 and η34.
    pub lambda: Vector4<f64>,
    /// Force exerted on the platform at each vertex `p1, p2, p3` by the leg attached there,
    /// newtons, world frame. At the two vertices where the platform is cut from its legs (all
    /// but the leg of [`Model::with_platform_leg`]) `f1 = −λ12`, `f2 = λ12 − λ34`, `f3 = λ34`;
    /// at the remaining vertex (p1 by default) from the platform's Newton equation.
    pub joint_force_on_platform_n: [[f64; 2]; 3],
}

impl Model {
    /// The model of `manip` with the platform's mass centre written through leg 1.
    pub fn new(manip: Manipulator) -> Self {
        Self::with_platform_leg(manip, Leg::One)
    }

    /// The model with the platform's mass centre written through leg `leg`.
    /// The reduced model does not depend on this choice (tested).
    pub fn with_platform_leg(manip: Manipulator, leg: Leg) -> Self {
        let spec = manip.spec().clone();
        let mk = |id: BodyId, local: [f64; 2], b: rrr3_geometry::Body| MassBody {
            id,
            centre: PointChain::new(&manip, id, local, leg),
            mass_kg: b.mass_kg,
            inertia_kg_m2: b.inertia_kg_m2,
        };
        // Uniform links: mass centres at their midpoints; the platform's at its centroid.
        let bodies: [MassBody; 7] = std::array::from_fn(|k| match k {
            0..3 => mk(
                BodyId::Active(Leg::ALL[k]),
                [manip.l(k) / 2.0, 0.0],
                spec.active_body[k],
            ),
            3..6 => mk(
                BodyId::Passive(Leg::ALL[k - 3]),
                [manip.r(k - 3) / 2.0, 0.0],
                spec.passive_body[k - 3],
            ),
            _ => mk(BodyId::Platform, manip.centroid_local(), spec.platform_body),
        });
        let centroid = PointChain::centroid(&manip);
        Self {
            manip,
            mass: MassConstants::of(&bodies),
            bodies,
            centroid,
            platform_leg: leg,
        }
    }

    /// The paper's manipulator.
    pub fn paper() -> Self {
        Self::new(Manipulator::paper())
    }

    /// The manipulator.
    #[inline]
    pub fn manipulator(&self) -> &Manipulator {
        &self.manip
    }

    /// The seven bodies.
    #[inline]
    pub fn bodies(&self) -> &[MassBody; 7] {
        &self.bodies
    }

    /// The platform centroid's chain (the task point).
    #[inline]
    pub fn centroid(&self) -> &PointChain {
        &self.centroid
    }

    /// The mass matrix `M(q) = Σ (m·Jvᵀ·Jv + I·Jωᵀ·Jω)` (7×7, eq. 17).
    pub fn mass_matrix(&self, t: &Trig) -> Matrix7 {
        let mut mm = Matrix7::zeros();
        for b in &self.bodies {
            let jv = b.centre.jacobian(t);
            mm += jv.transpose() * jv * b.mass_kg;
            let k = b.id.angle_index();
            mm[(k, k)] += b.inertia_kg_m2;
        }
        mm
    }

    /// `∂M/∂q_k` (analytic). Column `k` of each body's Jv is `L·e'(q_k + δ)`, whose derivative
    /// is `−L·e(q_k + δ)`; the other columns do not depend on `q_k`.
    ///
    /// # Panics
    /// If `k ≥ 7`: `q` has seven coordinates (θ1..θ3, φ1..φ3, α), and a larger index is a
    /// bug in the caller, as an index out of a slice is (it used to give silent zeros).
    pub fn dmass_dq(&self, t: &Trig, k: usize) -> Matrix7 {
        assert!(
            k < 7,
            "dmass_dq: coordinate index {k} out of range: q has 7 coordinates (0..7)"
        );
        let mut d = Matrix7::zeros();
        for b in &self.bodies {
            let jv = b.centre.jacobian(t);
            let mut djv = SMatrix::<f64, 2, 7>::zeros();
            for term in b.centre.terms() {
                if term.coord == k {
                    let v = term.vector(t);
                    djv[(0, k)] -= v[0];
                    djv[(1, k)] -= v[1];
                }
            }
            let prod = djv.transpose() * jv;
            d += (prod + prod.transpose()) * b.mass_kg;
        }
        d
    }

    /// `C(q, q̇)·q̇` from the Christoffel symbols (eq. 18) with the analytic ∂M/∂q.
    pub fn coriolis_christoffel(&self, t: &Trig, q_dot: &Vector7) -> Vector7 {
        let dm: [Matrix7; 7] = std::array::from_fn(|k| self.dmass_dq(t, k));
        let mut out = Vector7::zeros();
        for i in 0..7 {
            let mut acc = 0.0;
            for j in 0..7 {
                for k in 0..7 {
                    acc +=
                        0.5 * (dm[k][(i, j)] + dm[j][(i, k)] - dm[i][(k, j)]) * q_dot[k] * q_dot[j];
                }
            }
            out[i] = acc;
        }
        out
    }

    /// `C(q, q̇)·q̇ = Σ m·Jvᵀ·(J̇v·q̇)`, the planar-body form (rotational terms vanish because
    /// each body's Jω is constant).
    pub fn coriolis_planar(&self, t: &Trig, q_dot: &Vector7) -> Vector7 {
        let mut out = Vector7::zeros();
        for b in &self.bodies {
            let jv = b.centre.jacobian(t);
            out += jv.transpose() * b.centre.bias(t, q_dot) * b.mass_kg;
        }
        out
    }

    /// The reduced model from the 7×7 matrices: `Mθ = Jqθᵀ M Jqθ`,
    /// `Cθθ̇ = Jqθᵀ (M J̇qθθ̇ + C q̇)` (eq. 26). The reference for [`Model::reduced`].
    pub fn reduced_from_full(&self, kin: &Kinematics, rates: &Rates) -> Reduced {
        let jq = kin.j_q_theta();
        let mm = self.mass_matrix(kin.trig());
        let c = self.coriolis_planar(kin.trig(), &rates.q_dot);
        Reduced::new(
            jq.transpose() * mm * jq,
            jq.transpose() * (mm * rates.jdot_q_theta_theta_dot + c),
            kin.s(),
        )
    }

    /// The reduced model (eq. 26) without forming 7×7 matrices, from the sparse mass matrix
    /// (a constant diagonal and one `A·cos − B·sin` term per coupled coordinate pair, computed
    /// once per model): `Mθ = Σ_kl M_kl·r_kᵀ r_l` over the rows `r_k` of `Jqθ` (unit rows
    /// for θ, rows of Jφθ for φ and α), and `Cθθ̇ = Jqθᵀ·(M·J̇qθθ̇ + C·q̇)` with the planar
    /// centripetal form `(C·q̇)_k = Σ_l Y_kl·q̇_l²`, `Y_kl = A sin(q_k − q_l) + B cos(q_k − q_l)`
    /// for a pair `k < l` and `Y_lk = −Y_kl`. The hot path; [`Model::reduced_from_full`] is the
    /// reference it is tested against.
    #[inline]
    pub fn reduced(&self, kin: &Kinematics, rates: &Rates) -> Reduced {
        let t = kin.trig();
        let jpt = kin.j_phi_theta();
        // Rows of Jqθ for the passive coordinates φ, α (rows of Jφθ); those of θ are unit rows.
        let mut rows = [[0.0; 3]; 7];
        for k in 0..4 {
            for c in 0..3 {
                rows[3 + k][c] = jpt[(k, c)];
            }
        }
        let qd = &rates.q_dot;
        let b = &rates.jdot_q_theta_theta_dot;
        let mc = &self.mass;
        // Mθ, symmetric, as a full 3×3 array (the lower triangle copied at the end).
        let mut mt = [[0.0; 3]; 3];
        // h = M·(J̇qθ·θ̇) + C·q̇ (7), whose θ-projection is Cθθ̇.
        let mut h = [0.0; 7];
        for k in 0..3 {
            mt[k][k] += mc.diag[k];
        }
        for k in 3..7 {
            let (d, r) = (mc.diag[k], &rows[k]);
            for i in 0..3 {
                for j in i..3 {
                    mt[i][j] += d * r[i] * r[j];
                }
            }
            h[k] += d * b[k];
        }
        // A pair (k, l) adds M_kl·(r_kᵀ r_l + r_lᵀ r_k) to Mθ and its terms to h.
        let pair_terms = |k: usize, l: usize, a: f64, bb: f64, h: &mut [f64; 7]| {
            let cd = t.c[k] * t.c[l] + t.s[k] * t.s[l];
            let sd = t.s[k] * t.c[l] - t.c[k] * t.s[l];
            let m_kl = a * cd - bb * sd;
            let y = a * sd + bb * cd;
            h[k] += m_kl * b[l] + y * qd[l] * qd[l];
            h[l] += m_kl * b[k] - y * qd[k] * qd[k];
            m_kl
        };
        for &(k, l, a, bb) in &mc.theta_pairs[..mc.n_theta] {
            // r_k is the unit row e_k: row and column k of Mθ gain M_kl·r_l.
            let m_kl = pair_terms(k, l, a, bb, &mut h);
            let rl = &rows[l];
            for j in 0..3 {
                let v = m_kl * rl[j];
                if j < k {
                    mt[j][k] += v;
                } else if j > k {
                    mt[k][j] += v;
                } else {
                    mt[k][k] += 2.0 * v;
                }
            }
        }
        for &(k, l, a, bb) in &mc.passive_pairs[..mc.n_passive] {
            let m_kl = pair_terms(k, l, a, bb, &mut h);
            let (rk, rl) = (&rows[k], &rows[l]);
            for i in 0..3 {
                for j in i..3 {
                    mt[i][j] += m_kl * (rk[i] * rl[j] + rl[i] * rk[j]);
                }
            }
        }
        let mut c = [h[0], h[1], h[2]];
        for k in 3..7 {
            for (i, ci) in c.iter_mut().enumerate() {
                *ci += rows[k][i] * h[k];
            }
        }
        let m_theta = Matrix3::new(
            mt[0][0], mt[0][1], mt[0][2], //
            mt[0][1], mt[1][1], mt[1][2], //
            mt[0][2], mt[1][2], mt[2][2],
        );
        Reduced::new(m_theta, Vector3::from(c), kin.s())
    }

    /// Kinetic energy `½ q̇ᵀ M q̇` from the 7-coordinate model, joules.
    pub fn kinetic_energy_full(&self, t: &Trig, q_dot: &Vector7) -> f64 {
        0.5 * q_dot.dot(&(self.mass_matrix(t) * q_dot))
    }

    /// The multiplier form (eq. 21) as one linear system:
    /// `[M −Jηqᵀ; Jηq 0]·[q̈; λ] = [τ_q − C q̇; −J̇ηq q̇]`, with `τ_q = (τ, 0, 0, 0, 0)`.
    ///
    /// # Errors
    /// [`DynamicsError::NonFiniteInput`] for a NaN or infinite τ,
    /// [`DynamicsError::Singular`] when the KKT matrix cannot be factored.
    pub fn multipliers(
        &self,
        kin: &Kinematics,
        rates: &Rates,
        tau: &Vector3<f64>,
    ) -> Result<MultiplierSolution, DynamicsError> {
        if !tau.iter().all(|v| v.is_finite()) {
            return Err(DynamicsError::NonFiniteInput { what: "tau" });
        }
        let t = &kin.trig();
        let mm = self.mass_matrix(t);
        let jq = kin.j_eta_q();
        let mut kkt = SMatrix::<f64, 11, 11>::zeros();
        kkt.fixed_view_mut::<7, 7>(0, 0).copy_from(&mm);
        kkt.fixed_view_mut::<7, 4>(0, 7)
            .copy_from(&(-jq.transpose()));
        kkt.fixed_view_mut::<4, 7>(7, 0).copy_from(&jq);
        let c = self.coriolis_planar(t, &rates.q_dot);
        let g = kin.jdot_eta_q_q_dot(&self.manip, &rates.q_dot);
        let mut rhs = SVector::<f64, 11>::zeros();
        for i in 0..7 {
            rhs[i] = -c[i] + if i < 3 { tau[i] } else { 0.0 };
        }
        for i in 0..4 {
            rhs[7 + i] = -g[i];
        }
        let x = kkt
            .lu()
            .solve(&rhs)
            .filter(|x| x.iter().all(|v| v.is_finite()))
            .ok_or(DynamicsError::Singular { s_value: kin.s() })?;
        let q_ddot = Vector7::from_iterator(x.iter().take(7).copied());
        let lambda = Vector4::new(x[7], x[8], x[9], x[10]);
        // Virtual work λ12·δη12 + λ34·δη34 = Σ_cut f_i·(δp_i(platform) − δp_i(leg i)).
        let mut f = [
            [-lambda[0], -lambda[1]],
            [lambda[0] - lambda[2], lambda[1] - lambda[3]],
            [lambda[2], lambda[3]],
        ];
        // The vertex the platform's chain runs through: m·a_c = f1 + f2 + f3.
        let j = self.platform_leg.index();
        let pl = &self.bodies[6];
        let a_c = pl.centre.jacobian(t) * q_ddot + pl.centre.bias(t, &rates.q_dot);
        f[j] = [pl.mass_kg * a_c[0], pl.mass_kg * a_c[1]];
        for i in (0..3).filter(|&i| i != j) {
            f[j][0] -= f[i][0];
            f[j][1] -= f[i][1];
        }
        Ok(MultiplierSolution {
            q_ddot,
            lambda,
            joint_force_on_platform_n: f,
        })
    }
}

/// `NonFiniteInput` for a NaN or infinite θ or θ̇ (they would otherwise surface as a
/// misleading "singular" much later).
#[inline]
fn check_state(theta: &Vector3<f64>, theta_dot: &Vector3<f64>) -> Result<(), DynamicsError> {
    if !theta.iter().all(|v| v.is_finite()) {
        return Err(DynamicsError::NonFiniteInput { what: "theta" });
    }
    if !theta_dot.iter().all(|v| v.is_finite()) {
        return Err(DynamicsError::NonFiniteInput { what: "theta_dot" });
    }
    Ok(())
}

/// Everything one evaluation of the per-step hot path computes, made by [`Model::evaluate`]
/// and its forms, or as a buffer to build in ([`StepEval::buffer`]); `#[non_exhaustive]`.
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct StepEval {
    /// The configuration found by branch-following FK.
    pub config: Configuration,
    /// FK diagnostics.
    pub fk: FkInfo,
    /// The velocity set (Jacobians, rates, J1, J̇1θ̇, ∂P/∂θ).
    pub vel: VelocitySet,
    /// The reduced model.
    pub reduced: Reduced,
}

impl StepEval {
    /// A buffer for [`Model::evaluate_from_into`]: `kin`'s configuration at rest (zero
    /// rates, J1, J̇1·θ̇ and ∂P/∂θ, an identity Mθ), meant to be overwritten.
    pub fn buffer(kin: &Kinematics) -> Self {
        StepEval {
            config: *kin.config(),
            fk: FkInfo::default(),
            vel: VelocitySet {
                kin: kin.clone(),
                rates: Rates {
                    theta_dot: Vector3::zeros(),
                    q_dot: Vector7::zeros(),
                    jdot_q_theta_theta_dot: Vector7::zeros(),
                },
                j1: Matrix2x3::zeros(),
                j1_dot_theta_dot: Vector2::zeros(),
                dp_dtheta: RowVector3::zeros(),
            },
            reduced: Reduced::new(Matrix3::identity(), Vector3::zeros(), kin.s()),
        }
    }
}

impl Model {
    /// The per-step hot path without the control law: branch-following FK from `prev` to
    /// `theta`, the velocity set at `theta_dot`, and the reduced model. Allocation-free.
    ///
    /// # Errors
    /// [`DynamicsError::NonFiniteInput`] for a NaN or infinite θ or θ̇, FK failures
    /// ([`DynamicsError::Geometry`]) and singularities ([`DynamicsError::Velocity`]).
    #[inline]
    pub fn evaluate(
        &self,
        prev: &Configuration,
        theta: &Vector3<f64>,
        theta_dot: &Vector3<f64>,
        scale: PotentialScale,
        opts: &BranchOptions,
    ) -> Result<StepEval, DynamicsError> {
        check_state(theta, theta_dot)?;
        let solution = follow_branch_trig(&self.manip, prev, theta, opts)?;
        self.finish(solution, theta_dot, scale, opts)
    }

    /// As [`Model::evaluate`], predicting FK from an already evaluated configuration `prev`
    /// (its `Jφθ` is reused; an integrator's stages all start from the step's start).
    ///
    /// # Errors
    /// As [`Model::evaluate`].
    #[inline(always)]
    pub fn evaluate_from(
        &self,
        prev: &Kinematics,
        theta: &Vector3<f64>,
        theta_dot: &Vector3<f64>,
        scale: PotentialScale,
        opts: &BranchOptions,
    ) -> Result<StepEval, DynamicsError> {
        let solution = self.follow_from(prev, theta, theta_dot, opts)?;
        self.finish(solution, theta_dot, scale, opts)
    }

    /// As [`Model::evaluate_from`], writing the evaluation into `out` where it lives (the
    /// runner keeps its stages in place, so that no ~1 kB evaluation is moved per call).
    /// `out` may hold any earlier evaluation; on error its contents are unspecified, though
    /// still a value of the type.
    ///
    /// # Errors
    /// As [`Model::evaluate`].
    #[inline(always)]
    pub fn evaluate_from_into(
        &self,
        prev: &Kinematics,
        theta: &Vector3<f64>,
        theta_dot: &Vector3<f64>,
        scale: PotentialScale,
        opts: &BranchOptions,
        out: &mut StepEval,
    ) -> Result<(), DynamicsError> {
        let (config, trig, fk) = self.follow_from(prev, theta, theta_dot, opts)?;
        out.vel
            .kin
            .set_with_trig(&self.manip, &config, &trig, opts.s_threshold)?;
        out.config = config;
        out.fk = fk;
        // Written field by field where they live (as `velocity_parts` computes them for the
        // by-value forms): a tuple assigned back costs the hot path a copy.
        let vel = &mut out.vel;
        let kin = &vel.kin;
        vel.rates = kin.rates(&self.manip, theta_dot);
        (vel.j1, vel.j1_dot_theta_dot) = kin.point_task(&self.centroid, &vel.rates);
        vel.dp_dtheta = kin.dp_dtheta(&self.manip, scale);
        out.reduced = self.reduced(kin, &vel.rates);
        Ok(())
    }

    /// Branch-following FK from an evaluated configuration, after the state check.
    #[inline(always)]
    fn follow_from(
        &self,
        prev: &Kinematics,
        theta: &Vector3<f64>,
        theta_dot: &Vector3<f64>,
        opts: &BranchOptions,
    ) -> Result<(Configuration, Trig, FkInfo), DynamicsError> {
        check_state(theta, theta_dot)?;
        Ok(follow_branch_with(
            &self.manip,
            prev.config(),
            prev.predictor(),
            theta,
            opts,
        )?)
    }

    /// What an evaluation computes from its factored kinematics: the rates, J1 and J̇1·θ̇,
    /// ∂P/∂θ and the reduced model.
    #[inline(always)]
    fn velocity_parts(
        &self,
        kin: &Kinematics,
        theta_dot: &Vector3<f64>,
        scale: PotentialScale,
    ) -> (
        Rates,
        Matrix2x3<f64>,
        Vector2<f64>,
        RowVector3<f64>,
        Reduced,
    ) {
        let rates = kin.rates(&self.manip, theta_dot);
        let (j1, j1_dot_theta_dot) = kin.point_task(&self.centroid, &rates);
        let dp_dtheta = kin.dp_dtheta(&self.manip, scale);
        let reduced = self.reduced(kin, &rates);
        (rates, j1, j1_dot_theta_dot, dp_dtheta, reduced)
    }

    /// The by-value forms' common end: the kinematics factored at FK's solution, refused
    /// below `opts.s_threshold` exactly as [`Model::evaluate_from_into`] refuses it, then the
    /// velocity set and the reduced model.
    #[inline(always)]
    fn finish(
        &self,
        (config, trig, fk): (Configuration, Trig, FkInfo),
        theta_dot: &Vector3<f64>,
        scale: PotentialScale,
        opts: &BranchOptions,
    ) -> Result<StepEval, DynamicsError> {
        let kin = Kinematics::with_trig(&self.manip, &config, trig, opts.s_threshold)?;
        // Built field by field so the ~0.5 kB Kinematics is moved once, not three times.
        let (rates, j1, j1_dot_theta_dot, dp_dtheta, reduced) =
            self.velocity_parts(&kin, theta_dot, scale);
        let vel = VelocitySet {
            kin,
            rates,
            j1,
            j1_dot_theta_dot,
            dp_dtheta,
        };
        Ok(StepEval {
            config,
            fk,
            vel,
            reduced,
        })
    }
}
