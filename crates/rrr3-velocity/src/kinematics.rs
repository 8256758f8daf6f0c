//! The velocity set at one configuration (`docs/model.md` §3, eqs. 10–15).

use nalgebra::{
    Matrix2x3, Matrix3, Matrix4, Matrix4x3, RowVector3, RowVector4, SMatrix, SVector, Vector2,
    Vector3, Vector4,
};
use rrr3_geometry::closure::{self, PassiveSolver, ds_dphi, j_eta_theta, singularity_s};
use rrr3_geometry::{Configuration, Manipulator, PotentialScale, Trig};

use crate::{PointChain, VelocityError};

/// Default `|S|` below which the velocity layer refuses to invert Jηφ
/// (same as [`rrr3_geometry::SINGULAR_S_THRESHOLD`]).
pub const S_THRESHOLD: f64 = rrr3_geometry::SINGULAR_S_THRESHOLD;

/// Jacobians of the loop closure at one solved configuration, with Jηφ factored once.
///
/// Read-only: every quantity is computed from the configuration by the constructor, and
/// the factorisation of Jηφ belongs to them, so none can be changed alone (build a new
/// `Kinematics` for another configuration).
#[derive(Debug, Clone)]
pub struct Kinematics {
    config: Configuration,
    trig: Trig,
    j_phi_theta: Matrix4x3<f64>,
    s: f64,
    solver: PassiveSolver,
    /// `l1, l2, l3, r1, r2, r3, a`: what Jηθ and Jηφ need besides the trig (they are
    /// rebuilt on demand, so the hot path does not carry 224 bytes it rarely reads).
    lengths: [f64; 7],
}

/// Rates of the whole mechanism for given active rates θ̇.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rates {
    /// θ̇, rad/s.
    pub theta_dot: Vector3<f64>,
    /// `q̇ = Jqθ·θ̇` (eq. 13).
    pub q_dot: SVector<f64, 7>,
    /// `J̇qθ·θ̇ = [0; −Jηφ⁻¹·(J̇ηq·q̇)]`, the acceleration bias of q (eq. 23).
    pub jdot_q_theta_theta_dot: SVector<f64, 7>,
}

/// S, the factored Jηφ and `Jφθ = −Jηφ⁻¹·Jηθ` at a configuration with cosines and sines
/// `trig`, or `Singular` when `|S| <` the threshold or Jηφ fails to factor.
#[inline(always)]
fn factor(
    m: &Manipulator,
    trig: &Trig,
    s_threshold: f64,
) -> Result<(f64, PassiveSolver, Matrix4x3<f64>), VelocityError> {
    let s = singularity_s(trig);
    let singular = VelocityError::Singular {
        s_value: s,
        threshold: s_threshold,
    };
    if !(s.abs() >= s_threshold) {
        return Err(singular);
    }
    let j_eta_theta = j_eta_theta(m, trig);
    let Some(solver) = PassiveSolver::new(m, trig, s_threshold) else {
        return Err(singular);
    };
    let j_phi_theta = -solver.solve3(&j_eta_theta);
    Ok((s, solver, j_phi_theta))
}

/// The lengths [`Kinematics`] keeps to rebuild Jηθ and Jηφ on demand.
#[inline(always)]
fn lengths_of(m: &Manipulator) -> [f64; 7] {
    [m.l(0), m.l(1), m.l(2), m.r(0), m.r(1), m.r(2), m.a()]
}

impl Kinematics {
    /// Factors Jηφ at `q` with the default threshold [`S_THRESHOLD`].
    ///
    /// # Errors
    /// [`VelocityError::Singular`] when `|S| <` the threshold or Jηφ fails to factor.
    #[inline]
    pub fn new(m: &Manipulator, q: &Configuration) -> Result<Self, VelocityError> {
        Self::with_threshold(m, q, S_THRESHOLD)
    }

    /// As [`Kinematics::new`] with an explicit `|S|` threshold.
    ///
    /// # Errors
    /// [`VelocityError::Singular`].
    #[inline]
    pub fn with_threshold(
        m: &Manipulator,
        q: &Configuration,
        s_threshold: f64,
    ) -> Result<Self, VelocityError> {
        Self::with_trig(m, q, Trig::new(q), s_threshold)
    }

    /// As [`Kinematics::with_threshold`] with the cosines and sines of `q` already known
    /// (`trig` must be `Trig::new(q)`, e.g. as returned by branch-following FK).
    ///
    /// # Errors
    /// [`VelocityError::Singular`].
    #[inline(always)]
    pub fn with_trig(
        m: &Manipulator,
        q: &Configuration,
        trig: Trig,
        s_threshold: f64,
    ) -> Result<Self, VelocityError> {
        let (s, solver, j_phi_theta) = factor(m, &trig, s_threshold)?;
        Ok(Self {
            config: *q,
            trig,
            j_phi_theta,
            s,
            solver,
            lengths: lengths_of(m),
        })
    }

    /// As [`Kinematics::with_trig`], re-factoring this value in place at `q` (the hot path
    /// builds its evaluations where they live instead of moving ~0.5 kB per call). On error
    /// `self` is unchanged.
    ///
    /// # Errors
    /// [`VelocityError::Singular`].
    #[inline(always)]
    pub fn set_with_trig(
        &mut self,
        m: &Manipulator,
        q: &Configuration,
        trig: &Trig,
        s_threshold: f64,
    ) -> Result<(), VelocityError> {
        let (s, solver, j_phi_theta) = factor(m, trig, s_threshold)?;
        self.config = *q;
        self.trig = *trig;
        self.j_phi_theta = j_phi_theta;
        self.s = s;
        self.solver = solver;
        self.lengths = lengths_of(m);
        Ok(())
    }

    /// The configuration.
    #[inline]
    pub fn config(&self) -> &Configuration {
        &self.config
    }

    /// Its cosines and sines.
    #[inline]
    pub fn trig(&self) -> &Trig {
        &self.trig
    }

    /// `Jηθ` (4×3), built from the trig.
    #[inline]
    pub fn j_eta_theta(&self) -> Matrix4x3<f64> {
        let l = &self.lengths;
        closure::j_eta_theta_of([l[0], l[1], l[2]], &self.trig)
    }

    /// `Jηφ` (4×4), built from the trig.
    #[inline]
    pub fn j_eta_phi(&self) -> Matrix4<f64> {
        let l = &self.lengths;
        closure::j_eta_phi_of([l[3], l[4], l[5]], l[6], &self.trig)
    }

    /// `Jφθ = −Jηφ⁻¹·Jηθ` (4×3, eq. 12).
    #[inline]
    pub fn j_phi_theta(&self) -> &Matrix4x3<f64> {
        &self.j_phi_theta
    }

    /// The singularity function S (eq. 37).
    #[inline]
    pub fn s(&self) -> f64 {
        self.s
    }

    /// `det Jηφ`, equal to `−a·r1·r2·r3·S` (eq. 36).
    #[inline]
    pub fn det_j_eta_phi(&self) -> f64 {
        self.j_eta_phi().determinant()
    }

    /// Solves `Jηφ·x = rhs` (closed form, see [`PassiveSolver`]).
    #[inline]
    pub fn solve_j_eta_phi(&self, rhs: &Vector4<f64>) -> Vector4<f64> {
        self.solver.solve(rhs)
    }

    /// `Jηq = [Jηθ Jηφ]` (4×7).
    pub fn j_eta_q(&self) -> SMatrix<f64, 4, 7> {
        let mut j = SMatrix::<f64, 4, 7>::zeros();
        j.fixed_view_mut::<4, 3>(0, 0)
            .copy_from(&self.j_eta_theta());
        j.fixed_view_mut::<4, 4>(0, 3).copy_from(&self.j_eta_phi());
        j
    }

    /// `Jqθ = [I3; Jφθ]` (7×3, eq. 14).
    #[inline]
    pub fn j_q_theta(&self) -> SMatrix<f64, 7, 3> {
        let mut j = SMatrix::<f64, 7, 3>::zeros();
        j.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&Matrix3::identity());
        j.fixed_view_mut::<4, 3>(3, 0).copy_from(&self.j_phi_theta);
        j
    }

    /// `q̇ = Jqθ·θ̇`.
    #[inline]
    pub fn q_dot(&self, theta_dot: &Vector3<f64>) -> SVector<f64, 7> {
        let p = self.j_phi_theta * theta_dot;
        SVector::<f64, 7>::from_column_slice(&[
            theta_dot[0],
            theta_dot[1],
            theta_dot[2],
            p[0],
            p[1],
            p[2],
            p[3],
        ])
    }

    /// `J̇ηq·q̇`, the centripetal part of η̈: each `L·e(x)` of η contributes `−L·e(x)·ẋ²`.
    #[inline]
    pub fn jdot_eta_q_q_dot(&self, m: &Manipulator, q_dot: &SVector<f64, 7>) -> Vector4<f64> {
        let t = &self.trig;
        let w2 = |k: usize| q_dot[k] * q_dot[k];
        let leg =
            |i: usize, c: usize| m.l(i) * t.e(i)[c] * w2(i) + m.r(i) * t.e(3 + i)[c] * w2(3 + i);
        let a = m.a();
        let ea = t.e(6);
        let ea2 = t.e_alpha_2pi3();
        let mut g = Vector4::zeros();
        for c in 0..2 {
            g[c] = -(leg(0, c) + a * ea[c] * w2(6) - leg(1, c));
            g[2 + c] = -(leg(1, c) + a * ea2[c] * w2(6) - leg(2, c));
        }
        g
    }

    /// q̇ and the acceleration bias `J̇qθ·θ̇` for active rates θ̇.
    #[inline]
    pub fn rates(&self, m: &Manipulator, theta_dot: &Vector3<f64>) -> Rates {
        let q_dot = self.q_dot(theta_dot);
        let g = self.jdot_eta_q_q_dot(m, &q_dot);
        let b = -self.solve_j_eta_phi(&g);
        Rates {
            theta_dot: *theta_dot,
            q_dot,
            jdot_q_theta_theta_dot: SVector::<f64, 7>::from_column_slice(&[
                0.0, 0.0, 0.0, b[0], b[1], b[2], b[3],
            ]),
        }
    }

    /// `∂S/∂φ_p` (1×4).
    #[inline]
    pub fn ds_dphi(&self) -> RowVector4<f64> {
        ds_dphi(&self.trig)
    }

    /// `∂S/∂θ = (∂S/∂φ_p)·Jφθ` (1×3): the total derivative along the constraint manifold.
    #[inline]
    pub fn ds_dtheta(&self) -> RowVector3<f64> {
        self.ds_dphi() * self.j_phi_theta
    }

    /// `∂P/∂θ` for `P = scale·|S|` (eqs. 38–39).
    #[inline]
    pub fn dp_dtheta(&self, m: &Manipulator, scale: PotentialScale) -> RowVector3<f64> {
        self.ds_dtheta() * (scale.factor(m) * self.s.signum())
    }

    /// The potential `P = scale·|S|`.
    #[inline]
    pub fn potential(&self, m: &Manipulator, scale: PotentialScale) -> f64 {
        scale.factor(m) * self.s.abs()
    }

    /// Type-I (loss-type) measure `min_i |sin(φ_i − θ_i)|`.
    #[inline]
    pub fn type_i_measure(&self) -> f64 {
        closure::type_i_measure(&self.trig)
    }

    /// The predictor that branch-following FK can start from at this configuration.
    #[inline]
    pub fn predictor(&self) -> rrr3_geometry::Predictor<'_> {
        rrr3_geometry::Predictor {
            j_phi_theta: &self.j_phi_theta,
            s: self.s,
            mode: rrr3_geometry::WorkingMode::of_trig(&self.trig),
            trig: &self.trig,
        }
    }

    /// Type-II (gain-type) measure `|S|`.
    #[inline]
    pub fn type_ii_measure(&self) -> f64 {
        self.s.abs()
    }

    /// The task Jacobian of a point, `J = Jpq·Jqθ` (2×3), and its bias `J̇·θ̇`.
    ///
    /// For the centroid this is `J1` of eq. 29 and `J̇1·θ̇` of eq. 30:
    /// `J̇1·θ̇ = J̇pq·q̇ + Jpq·(J̇qθ·θ̇)`.
    #[inline]
    pub fn point_task(&self, p: &PointChain, rates: &Rates) -> (Matrix2x3<f64>, Vector2<f64>) {
        // Term by term: column k of Jpq is perp(v) for the term L·e(q_k + δ) = v, so
        // `J = Σ perp(v)·(row k of Jqθ)` and `J̇·θ̇ = Σ (−v·q̇_k² + perp(v)·(J̇qθθ̇)_k)`,
        // without forming Jpq (2×7) or Jqθ (7×3).
        let mut j = Matrix2x3::zeros();
        let mut bias = Vector2::zeros();
        let (qd, b) = (&rates.q_dot, &rates.jdot_q_theta_theta_dot);
        for term in p.terms() {
            let v = term.vector(&self.trig);
            let k = term.coord;
            let col = [-v[1], v[0]];
            if k < 3 {
                j[(0, k)] += col[0];
                j[(1, k)] += col[1];
            } else {
                for c in 0..3 {
                    let r = self.j_phi_theta[(k - 3, c)];
                    j[(0, c)] += col[0] * r;
                    j[(1, c)] += col[1] * r;
                }
            }
            let w2 = qd[k] * qd[k];
            bias[0] += -v[0] * w2 + col[0] * b[k];
            bias[1] += -v[1] * w2 + col[1] * b[k];
        }
        (j, bias)
    }
}

/// Everything the controller needs from kinematics, in one call (the `velocity_all` bench).
#[derive(Debug, Clone)]
pub struct VelocitySet {
    /// The factored Jacobians.
    pub kin: Kinematics,
    /// q̇ and `J̇qθ·θ̇`.
    pub rates: Rates,
    /// `J1 = ∂r1/∂θ` of the centroid (2×3, eq. 29).
    pub j1: Matrix2x3<f64>,
    /// `J̇1·θ̇` (eq. 30).
    pub j1_dot_theta_dot: Vector2<f64>,
    /// `∂P/∂θ` (eq. 39 without the gain).
    pub dp_dtheta: RowVector3<f64>,
}

impl VelocitySet {
    /// Computes Jφθ, Jqθ, q̇, J̇qθ·θ̇, J1, J̇1·θ̇ and ∂P/∂θ at a solved configuration.
    ///
    /// # Errors
    /// [`VelocityError::Singular`] near a type-II singularity.
    #[inline]
    pub fn new(
        m: &Manipulator,
        centroid: &PointChain,
        q: &Configuration,
        theta_dot: &Vector3<f64>,
        scale: PotentialScale,
    ) -> Result<Self, VelocityError> {
        Self::from_kinematics(m, centroid, Kinematics::new(m, q)?, theta_dot, scale)
    }

    /// As [`VelocitySet::new`] from an already factored [`Kinematics`].
    #[inline(always)]
    pub fn from_kinematics(
        m: &Manipulator,
        centroid: &PointChain,
        kin: Kinematics,
        theta_dot: &Vector3<f64>,
        scale: PotentialScale,
    ) -> Result<Self, VelocityError> {
        let rates = kin.rates(m, theta_dot);
        let (j1, j1_dot_theta_dot) = kin.point_task(centroid, &rates);
        let dp_dtheta = kin.dp_dtheta(m, scale);
        Ok(Self {
            kin,
            rates,
            j1,
            j1_dot_theta_dot,
            dp_dtheta,
        })
    }
}
