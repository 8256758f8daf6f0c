//! The dynamics layer: the 7-coordinate model, the reduced model and the multiplier form.

use nalgebra::{Vector3, Vector4};
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use rrr3_dynamics::{Model, MultiplierSolution, Reduced, Vector7};
use rrr3_geometry::Trig;
use rrr3_velocity::{Kinematics, Rates};

use crate::convert::{array1, array2, vector};
use crate::geometry::{PyManipulator, RowError, config_arg, solved_config_arg, solved_row};
use crate::{batch, errors};

/// The dynamic model of a manipulator: seven rigid bodies (uniform links with their mass
/// centres at mid-length, the platform's at its centroid) on q = (θ, φ, α), closed by
/// η(q) = 0. No gravity: the mechanism moves in a horizontal plane.
///
/// Every method takes the configuration ``q`` as a ``Configuration`` (from ``ik``,
/// ``fk_all``, ``follow_branch``) or a 7-vector; θ alone does not fix the state of a
/// parallel manipulator (up to six assembly modes share it). Methods that need a solved
/// configuration check max|η(q)| ≤ 1e-9 m.
#[pyclass(name = "Model", module = "rrr3", frozen)]
pub struct PyModel {
    inner: Model,
    platform_leg: usize,
}

impl PyModel {
    fn state(
        &self,
        q: &Bound<'_, PyAny>,
        theta_dot: &Bound<'_, PyAny>,
    ) -> PyResult<(Kinematics, Rates)> {
        let m = self.inner.manipulator();
        let q = solved_config_arg(m, q, "q")?;
        let theta_dot = vector::<3>(theta_dot, "theta_dot")?;
        if !theta_dot.iter().all(|v| v.is_finite()) {
            return Err(PyValueError::new_err("theta_dot is not finite"));
        }
        let kin = Kinematics::new(m, &q).map_err(errors::velocity)?;
        let rates = kin.rates(m, &theta_dot);
        Ok((kin, rates))
    }
}

#[pymethods]
impl PyModel {
    /// The model of ``manipulator``. ``platform_leg`` (1, 2 or 3) is the leg through which
    /// the platform's mass centre is written; the two other vertices are the cut joints whose
    /// forces ``multipliers`` reports. The reduced model does not depend on it.
    #[new]
    #[pyo3(signature = (manipulator, platform_leg = 1))]
    fn new(manipulator: &Bound<'_, PyManipulator>, platform_leg: usize) -> PyResult<Self> {
        let Some(leg) = rrr3_geometry::Leg::from_number(platform_leg) else {
            return Err(PyValueError::new_err(format!(
                "platform_leg: {platform_leg} is not 1, 2 or 3"
            )));
        };
        Ok(Self {
            inner: Model::with_platform_leg(manipulator.get().inner.clone(), leg),
            platform_leg,
        })
    }

    /// The paper's manipulator's model.
    #[staticmethod]
    fn paper() -> Self {
        Self {
            inner: Model::paper(),
            platform_leg: 1,
        }
    }

    /// The manipulator.
    #[getter]
    fn manipulator(&self) -> PyManipulator {
        PyManipulator {
            inner: self.inner.manipulator().clone(),
        }
    }

    /// The leg (1-based) that carries the platform's mass centre.
    #[getter]
    fn platform_leg(&self) -> usize {
        self.platform_leg
    }

    /// The mass matrix M(q) = Σ (m·Jvᵀ·Jv + I·Jωᵀ·Jω) (7×7, eq. 17), in q's order
    /// (θ1, θ2, θ3, φ1, φ2, φ3, α). Defined for any q, solved or not.
    fn mass_matrix<'py>(&self, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let py = q.py();
        let q = config_arg(q, "q")?;
        Ok(array2(py, &self.inner.mass_matrix(&Trig::new(&q))))
    }

    /// C(q, q̇)·q̇ (7,), the Coriolis and centripetal forces of the 7-coordinate model, from
    /// any q and q̇.
    fn coriolis<'py>(
        &self,
        q: &Bound<'py, PyAny>,
        q_dot: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let py = q.py();
        let qq = config_arg(q, "q")?;
        let q_dot: Vector7 = vector::<7>(q_dot, "q_dot")?;
        let c = self.inner.coriolis_planar(&Trig::new(&qq), &q_dot);
        Ok(array1(py, c.as_slice()))
    }

    /// The reduced model Mθ·θ̈ + Cθ·θ̇ = τ at the state (q, θ̇) (eq. 26). Unpacks as
    /// ``m_theta, c_theta_theta_dot = model.reduced(q, theta_dot)``.
    fn reduced(&self, q: &Bound<'_, PyAny>, theta_dot: &Bound<'_, PyAny>) -> PyResult<PyReduced> {
        let (kin, rates) = self.state(q, theta_dot)?;
        Ok(PyReduced {
            inner: self.inner.reduced(&kin, &rates),
        })
    }

    /// Forward dynamics θ̈ = Mθ⁻¹·(τ − Cθ·θ̇) (3,), rad/s².
    ///
    /// Raises ``SingularError`` near S = 0, ``ValueError`` for non-finite input.
    ///
    /// Batches: ``q`` (..., 7), ``theta_dot`` (..., 3) and ``tau`` (..., 3), any of them a
    /// single point, broadcast against each other by numpy's rule and give θ̈ of shape
    /// (broadcast leading shape, 3), each row equal to the one-point call. A row is NaN where
    /// the one-point call raises ``SingularError`` or one of its inputs has a NaN or an
    /// infinity (an unreachable row of a batched ``ik``); a finite q that does not close the
    /// loop raises ``ValueError`` with its index. The loop runs with the GIL released.
    #[pyo3(signature = (q, theta_dot, tau))]
    fn forward_dynamics<'py>(
        &self,
        q: &Bound<'py, PyAny>,
        theta_dot: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let py = q.py();
        if batch::is_batch(q)? || batch::is_batch(theta_dot)? || batch::is_batch(tau)? {
            let mut bs =
                batch::broadcast(&[(q, "q", 7), (theta_dot, "theta_dot", 3), (tau, "tau", 3)])?;
            let (b_tau, b_td, b_q) = (bs.pop().unwrap(), bs.pop().unwrap(), bs.pop().unwrap());
            let m = self.inner.manipulator();
            let model = &self.inner;
            let out = batch::new_array(py, &b_q.lead, &[3]);
            batch::fill(py, &out, 3, |i, row| {
                let (td, tau) = (
                    Vector3::from(b_td.row::<3>(i)),
                    Vector3::from(b_tau.row::<3>(i)),
                );
                if !(td.iter().chain(tau.iter()).all(|v| v.is_finite())) {
                    return Ok(());
                }
                let Some(q) = solved_row(m, b_q.row::<7>(i))? else {
                    return Ok(());
                };
                let kin = match Kinematics::new(m, &q) {
                    Ok(kin) => kin,
                    Err(rrr3_velocity::VelocityError::Singular { .. }) => return Ok(()),
                    Err(e) => return Err(RowError::Velocity(e)),
                };
                let rates = kin.rates(m, &td);
                match model.reduced(&kin, &rates).forward(&tau) {
                    Ok(acc) => row.copy_from_slice(acc.as_slice()),
                    Err(rrr3_dynamics::DynamicsError::Singular { .. }) => {}
                    Err(e) => return Err(RowError::Dynamics(e)),
                }
                Ok(())
            })?
            .map_err(|(i, e)| e.into_py("q", &b_q.lead, i))?;
            return Ok(out.into_any());
        }
        let tau = vector::<3>(tau, "tau")?;
        let (kin, rates) = self.state(q, theta_dot)?;
        let acc = self
            .inner
            .reduced(&kin, &rates)
            .forward(&tau)
            .map_err(errors::dynamics)?;
        Ok(array1(py, acc.as_slice()).into_any())
    }

    /// Inverse dynamics τ = Mθ·θ̈ + Cθ·θ̇ (3,), N·m.
    fn inverse_dynamics<'py>(
        &self,
        q: &Bound<'py, PyAny>,
        theta_dot: &Bound<'py, PyAny>,
        theta_ddot: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let acc = vector::<3>(theta_ddot, "theta_ddot")?;
        let (kin, rates) = self.state(q, theta_dot)?;
        let tau = self.inner.reduced(&kin, &rates).inverse(&acc);
        Ok(array1(q.py(), tau.as_slice()))
    }

    /// The multiplier form (eq. 21), one KKT solve: q̈ (7), the multipliers λ of the two
    /// loop-closure equations, and the force each leg exerts on the platform at its vertex.
    fn multipliers(
        &self,
        q: &Bound<'_, PyAny>,
        theta_dot: &Bound<'_, PyAny>,
        tau: &Bound<'_, PyAny>,
    ) -> PyResult<PyMultipliers> {
        let tau = vector::<3>(tau, "tau")?;
        let (kin, rates) = self.state(q, theta_dot)?;
        let sol = self
            .inner
            .multipliers(&kin, &rates, &tau)
            .map_err(errors::dynamics)?;
        Ok(PyMultipliers {
            inner: sol,
            platform_leg: self.platform_leg,
        })
    }

    /// Kinetic energy T = ½·θ̇ᵀ·Mθ·θ̇ at the state (q, θ̇), joules.
    fn energy(&self, q: &Bound<'_, PyAny>, theta_dot: &Bound<'_, PyAny>) -> PyResult<f64> {
        let (kin, rates) = self.state(q, theta_dot)?;
        Ok(self
            .inner
            .reduced(&kin, &rates)
            .kinetic_energy(&rates.theta_dot))
    }

    fn __repr__(&self) -> String {
        format!("Model(platform_leg={})", self.platform_leg)
    }
}

/// For benches/python_overhead.py, not API: the mean time, seconds, of the work of
/// `Model.forward_dynamics` (loop check, Jacobians, reduced model, solve) done `n` times in
/// Rust, without the Python call; the difference to a call from Python is the binding's
/// overhead.
#[pyfunction]
pub fn _bench_forward_dynamics(
    model: &Bound<'_, PyModel>,
    q: &Bound<'_, PyAny>,
    theta_dot: &Bound<'_, PyAny>,
    tau: &Bound<'_, PyAny>,
    n: usize,
) -> PyResult<f64> {
    let model = &model.get().inner;
    let m = model.manipulator();
    let q = solved_config_arg(m, q, "q")?;
    let theta_dot = vector::<3>(theta_dot, "theta_dot")?;
    let tau = vector::<3>(tau, "tau")?;
    let n = n.max(1);
    let start = std::time::Instant::now();
    for _ in 0..n {
        let q = std::hint::black_box(q);
        let closed = rrr3_geometry::closure::loop_residual(m, &q) <= crate::geometry::CLOSED_TOL_M;
        let kin = Kinematics::new(m, &q).map_err(errors::velocity)?;
        let rates = kin.rates(m, &std::hint::black_box(theta_dot));
        let acc = model
            .reduced(&kin, &rates)
            .forward(&std::hint::black_box(tau))
            .map_err(errors::dynamics)?;
        std::hint::black_box((acc, closed));
    }
    Ok(start.elapsed().as_secs_f64() / n as f64)
}

/// The reduced model at one state: Mθ (3×3) and Cθ·θ̇ (3,), with Mθ factored once.
#[pyclass(name = "Reduced", module = "rrr3", frozen)]
pub struct PyReduced {
    inner: Reduced,
}

#[pymethods]
impl PyReduced {
    /// Mθ = Jqθᵀ·M·Jqθ (3×3), kg·m².
    #[getter]
    fn m_theta<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        array2(py, self.inner.m_theta())
    }

    /// Cθ·θ̇ = Jqθᵀ·(M·J̇qθ·θ̇ + C·q̇) (3,), N·m.
    #[getter]
    fn c_theta_theta_dot<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, self.inner.c_theta_theta_dot().as_slice())
    }

    /// S at the configuration.
    #[getter]
    fn s(&self) -> f64 {
        self.inner.s()
    }

    /// Whether Mθ is (numerically) positive definite.
    #[getter]
    fn positive_definite(&self) -> bool {
        self.inner.is_positive_definite()
    }

    /// θ̈ = Mθ⁻¹·(τ − Cθ·θ̇), rad/s².
    fn forward<'py>(
        &self,
        py: Python<'py>,
        tau: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let tau: Vector3<f64> = vector::<3>(tau, "tau")?;
        let acc = self.inner.forward(&tau).map_err(errors::dynamics)?;
        Ok(array1(py, acc.as_slice()))
    }

    /// τ = Mθ·θ̈ + Cθ·θ̇, N·m.
    fn inverse<'py>(
        &self,
        py: Python<'py>,
        theta_ddot: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let acc = vector::<3>(theta_ddot, "theta_ddot")?;
        Ok(array1(py, self.inner.inverse(&acc).as_slice()))
    }

    fn __iter__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let t = PyTuple::new(
            py,
            [
                self.m_theta(py).into_any(),
                self.c_theta_theta_dot(py).into_any(),
            ],
        )?;
        Ok(t.try_iter()?.into_any())
    }

    fn __repr__(&self) -> String {
        format!(
            "Reduced(m_theta={:?}, c_theta_theta_dot={:?}, s={})",
            self.inner.m_theta().as_slice(),
            self.inner.c_theta_theta_dot().as_slice(),
            self.inner.s()
        )
    }
}

/// The multiplier form's solution at one state.
#[pyclass(name = "Multipliers", module = "rrr3", frozen)]
pub struct PyMultipliers {
    inner: MultiplierSolution,
    platform_leg: usize,
}

#[pymethods]
impl PyMultipliers {
    /// q̈ (7,), in q's order.
    #[getter]
    fn q_ddot<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, self.inner.q_ddot.as_slice())
    }

    /// θ̈ (3,), the first three entries of q̈.
    #[getter]
    fn theta_ddot<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, &self.inner.q_ddot.as_slice()[..3])
    }

    /// λ = (λ12, λ34) (4,), newtons: the multipliers of the loop-closure equations η12, η34
    /// in ``M·q̈ + C·q̇ = τ_q + Jηqᵀ·λ``.
    #[getter]
    fn lambda_n<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let l: Vector4<f64> = self.inner.lambda;
        array1(py, l.as_slice())
    }

    /// The force on the platform at each vertex p1, p2, p3 (3×2, rows = vertices), newtons,
    /// world frame, exerted by the leg attached there. At the two cut vertices (all but
    /// ``platform_leg``) it comes from λ; at the remaining one from the platform's Newton
    /// equation.
    #[getter]
    fn joint_force_on_platform_n<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let f = self.inner.joint_force_on_platform_n;
        array2(py, &nalgebra::Matrix3x2::from_fn(|i, j| f[i][j]))
    }

    /// The leg (1-based) whose vertex force comes from the platform's Newton equation.
    #[getter]
    fn platform_leg(&self) -> usize {
        self.platform_leg
    }

    fn __repr__(&self) -> String {
        format!(
            "Multipliers(q_ddot={:?}, lambda_n={:?})",
            self.inner.q_ddot.as_slice(),
            self.inner.lambda.as_slice()
        )
    }
}
