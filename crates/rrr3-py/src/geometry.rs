//! The geometry and velocity layers: the mechanism, configurations, IK, FK, and the
//! Jacobians as numpy arrays.

use nalgebra::Vector3;
use numpy::{PyArray1, PyArray2, PyArrayDyn, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple, PyType};
use rrr3_geometry::{
    BranchOptions, Configuration, Manipulator, Pose, PotentialScale, Trig, WorkingMode, closure,
};
use rrr3_velocity::{Kinematics, PointChain};

use crate::convert::{array1, array2, vector};
use crate::{batch, errors};

/// The mechanism: base pivots, platform, link lengths, masses and inertias.
///
/// Make one with ``Manipulator.paper()`` or ``Manipulator.from_toml(text)``.
#[pyclass(name = "Manipulator", module = "rrr3", frozen)]
pub struct PyManipulator {
    pub inner: Manipulator,
}

#[pymethods]
impl PyManipulator {
    /// The manipulator of the paper's section 5 (equilateral base of side 0.54 m,
    /// a = 0.135 m, l = 0.25 m, r = 1/6 m, the paper's masses and inertias).
    #[staticmethod]
    fn paper() -> Self {
        Self {
            inner: Manipulator::paper(),
        }
    }

    /// A manipulator from TOML text: either a whole scenario file (its ``[manipulator]``
    /// table is used) or the keys of that table alone (``platform_side_m = 0.135`` …).
    /// Omitted keys take the paper's values; unknown keys and bad values raise
    /// ``rrr3.ScenarioError`` (a ``ValueError``) naming the key.
    #[staticmethod]
    fn from_toml(text: &str) -> PyResult<Self> {
        let table: toml::Table = text.parse().map_err(|e: toml::de::Error| {
            errors::sim(rrr3_sim::SimError::Parse {
                key: ".".into(),
                message: e.message().to_string(),
            })
        })?;
        let sc = if table.contains_key("manipulator") {
            rrr3_sim::Scenario::from_toml(text)
        } else {
            let mut t = toml::Table::new();
            t.insert("manipulator".into(), toml::Value::Table(table));
            rrr3_sim::Scenario::from_toml(&t.to_string())
        }
        .map_err(errors::sim)?;
        Ok(Self {
            inner: sc.manipulator().map_err(errors::sim)?,
        })
    }

    /// Base pivots b1, b2, b3 (3×2), metres.
    #[getter]
    fn base_m<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let b = self.inner.spec().base_m;
        array2(py, &nalgebra::Matrix3x2::from_fn(|i, j| b[i][j]))
    }

    /// Platform side a, metres.
    #[getter]
    fn platform_side_m(&self) -> f64 {
        self.inner.a()
    }

    /// Active link lengths l1..l3, metres.
    #[getter]
    fn active_length_m<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, &self.inner.spec().active_length_m)
    }

    /// Passive link lengths r1..r3, metres.
    #[getter]
    fn passive_length_m<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, &self.inner.spec().passive_length_m)
    }

    /// Active link masses, kg (uniform rods: mass centre at l/2).
    #[getter]
    fn active_mass_kg<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, &self.inner.spec().active_body.map(|b| b.mass_kg))
    }

    /// Active link inertias about their mass centres, kg·m².
    #[getter]
    fn active_inertia_kg_m2<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, &self.inner.spec().active_body.map(|b| b.inertia_kg_m2))
    }

    /// Passive link masses, kg (uniform rods: mass centre at r/2).
    #[getter]
    fn passive_mass_kg<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, &self.inner.spec().passive_body.map(|b| b.mass_kg))
    }

    /// Passive link inertias about their mass centres, kg·m².
    #[getter]
    fn passive_inertia_kg_m2<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, &self.inner.spec().passive_body.map(|b| b.inertia_kg_m2))
    }

    /// Platform mass, kg (mass centre at the centroid).
    #[getter]
    fn platform_mass_kg(&self) -> f64 {
        self.inner.spec().platform_body.mass_kg
    }

    /// Platform inertia about its centroid, kg·m².
    #[getter]
    fn platform_inertia_kg_m2(&self) -> f64 {
        self.inner.spec().platform_body.inertia_kg_m2
    }

    /// The platform vertices p1, p2, p3 in the platform frame (3×2; p1 at the origin,
    /// p1→p2 along x), metres.
    #[getter]
    fn vertices_local_m<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        array2(
            py,
            &nalgebra::Matrix3x2::from_fn(|i, j| self.inner.vertex(i)[j]),
        )
    }

    /// The platform centroid in the platform frame, metres.
    #[getter]
    fn centroid_local_m<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, &self.inner.centroid_local())
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyManipulator>()
            .is_ok_and(|o| o.get().inner == self.inner)
    }

    fn __repr__(&self) -> String {
        let s = self.inner.spec();
        format!(
            "Manipulator(platform_side_m={}, active_length_m={:?}, passive_length_m={:?})",
            s.platform_side_m, s.active_length_m, s.passive_length_m
        )
    }
}

/// A configuration q = (θ1, θ2, θ3, φ1, φ2, φ3, α): absolute angles, radians.
///
/// ``ik``, ``fk_all`` and ``follow_branch`` return solved ones (η(q) = 0);
/// ``Configuration(theta, phi, alpha)`` builds one from numbers.
#[pyclass(name = "Configuration", module = "rrr3", frozen)]
#[derive(Clone)]
pub struct PyConfiguration {
    pub q: Configuration,
}

#[pymethods]
impl PyConfiguration {
    #[new]
    fn new(theta: &Bound<'_, PyAny>, phi: &Bound<'_, PyAny>, alpha: f64) -> PyResult<Self> {
        Ok(Self {
            q: Configuration {
                theta: vector::<3>(theta, "theta")?,
                phi: vector::<3>(phi, "phi")?,
                alpha,
            },
        })
    }

    /// A configuration from the 7-vector q = (θ1, θ2, θ3, φ1, φ2, φ3, α).
    #[staticmethod]
    fn from_q(q: &Bound<'_, PyAny>) -> PyResult<Self> {
        Ok(Self {
            q: Configuration::from_q(&vector::<7>(q, "q")?),
        })
    }

    /// Active joint angles θ1..θ3 (absolute), radians.
    #[getter]
    fn theta<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, self.q.theta.as_slice())
    }

    /// Passive link angles φ1..φ3 (absolute), radians.
    #[getter]
    fn phi<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, self.q.phi.as_slice())
    }

    /// Platform orientation α, radians.
    #[getter]
    fn alpha(&self) -> f64 {
        self.q.alpha
    }

    /// The 7-vector q = (θ1, θ2, θ3, φ1, φ2, φ3, α).
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, self.q.q().as_slice())
    }

    /// The singularity function S (eq. 37); type-II singular at S = 0.
    #[getter]
    fn s(&self) -> f64 {
        closure::singularity_s(&Trig::new(&self.q))
    }

    /// The working mode, the signs of sin(φi − θi), e.g. ``"+-+"``.
    #[getter]
    fn mode(&self) -> String {
        WorkingMode::of(&self.q).to_string()
    }

    /// The pose ``(x_m, y_m, alpha_rad)`` of the platform centroid on ``manipulator``.
    fn pose(&self, manipulator: &Bound<'_, PyManipulator>) -> (f64, f64, f64) {
        let p = closure::pose_of(&manipulator.get().inner, &self.q);
        (p.x_m, p.y_m, p.alpha_rad)
    }

    /// The loop-closure residual max|η(q)| on ``manipulator``, metres.
    fn loop_residual(&self, manipulator: &Bound<'_, PyManipulator>) -> f64 {
        closure::loop_residual(&manipulator.get().inner, &self.q)
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyConfiguration>()
            .is_ok_and(|o| o.get().q == self.q)
    }

    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyType>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let q = slf.get().q;
        let args = PyTuple::new(
            py,
            [
                PyTuple::new(py, q.theta.iter())?.into_any(),
                PyTuple::new(py, q.phi.iter())?.into_any(),
                q.alpha.into_pyobject(py)?.into_any(),
            ],
        )?;
        Ok((slf.get_type(), args))
    }

    fn __repr__(&self) -> String {
        let q = &self.q;
        format!(
            "Configuration(theta=[{}, {}, {}], phi=[{}, {}, {}], alpha={}, mode='{}', s={:.6})",
            q.theta[0],
            q.theta[1],
            q.theta[2],
            q.phi[0],
            q.phi[1],
            q.phi[2],
            q.alpha,
            WorkingMode::of(q),
            closure::singularity_s(&Trig::new(q))
        )
    }
}

/// A configuration argument: a ``Configuration`` or a 7-vector q.
pub fn config_arg(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Configuration> {
    if let Ok(c) = obj.cast::<PyConfiguration>() {
        return Ok(c.get().q);
    }
    Ok(Configuration::from_q(&vector::<7>(obj, what)?))
}

/// Largest loop-closure residual a configuration argument may have where the formulas need
/// a solved configuration, metres.
pub const CLOSED_TOL_M: f64 = 1e-9;

/// A solved configuration argument: as [`config_arg`], with η(q) = 0 checked.
pub fn solved_config_arg(
    m: &Manipulator,
    obj: &Bound<'_, PyAny>,
    what: &str,
) -> PyResult<Configuration> {
    let q = config_arg(obj, what)?;
    let r = closure::loop_residual(m, &q);
    if !(r <= CLOSED_TOL_M) {
        return Err(PyValueError::new_err(format!(
            "{what}: the configuration does not close the loop (max|η| = {r:.3e} m > {CLOSED_TOL_M:.0e} m); take it from ik, fk_all or follow_branch"
        )));
    }
    Ok(q)
}

fn mode_arg(mode: &str) -> PyResult<WorkingMode> {
    mode.parse().map_err(errors::geometry)
}

/// A batched ``ik`` of at least this many poses runs on every core (below it, threads cost
/// more than they save).
const PARALLEL_ROWS: usize = 8192;

/// Inverse kinematics of ``pose = (x_m, y_m, alpha_rad)`` in working mode ``mode``
/// (``"+-+"``, ``"+,-,+"``), closed form.
///
/// One pose (shape (3,)) gives a ``Configuration`` and raises ``rrr3.UnreachableError`` (a
/// ``ValueError``) naming the first leg out of reach. An array of poses of shape (..., 3)
/// gives a dict of arrays over the leading shape (...): ``theta`` (..., 3), ``phi``
/// (..., 3), ``alpha`` (...), ``q`` (..., 7), ``s`` (...) (the singularity function S, as
/// ``Configuration.s``) and ``reachable`` (...) (bool). Where a pose has no solution (out of
/// reach, or not finite) ``reachable`` is False and its numbers are NaN; nothing is raised.
/// Every reachable row equals the one-pose call bit for bit. The loop runs in Rust with the
/// GIL released, split over every core from 8192 poses on (the rows are independent).
#[pyfunction]
#[pyo3(signature = (manipulator, pose, mode = "+-+"))]
pub fn ik<'py>(
    manipulator: &Bound<'py, PyManipulator>,
    pose: &Bound<'py, PyAny>,
    mode: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let py = pose.py();
    let mode = mode_arg(mode)?;
    let m = &manipulator.get().inner;
    if batch::is_batch(pose)? {
        return ik_batch(m, pose, mode);
    }
    let p = vector::<3>(pose, "pose")?;
    let pose = Pose {
        x_m: p[0],
        y_m: p[1],
        alpha_rad: p[2],
    };
    let q = rrr3_geometry::inverse_kinematics(m, &pose, mode).map_err(errors::geometry)?;
    Ok(Bound::new(py, PyConfiguration { q })?.into_any())
}

/// The batched ``ik``: the dict of arrays over the poses' leading shape.
fn ik_batch<'py>(
    m: &Manipulator,
    pose: &Bound<'py, PyAny>,
    mode: WorkingMode,
) -> PyResult<Bound<'py, PyAny>> {
    let py = pose.py();
    let b = batch::broadcast(&[(pose, "pose", 3)])?.remove(0);
    let lead = &b.lead;
    let theta = batch::new_array(py, lead, &[3]);
    let phi = batch::new_array(py, lead, &[3]);
    let alpha = batch::new_array(py, lead, &[]);
    let q7 = batch::new_array(py, lead, &[7]);
    let s = batch::new_array(py, lead, &[]);
    let reachable = PyArrayDyn::<bool>::zeros(py, lead.clone(), false);
    {
        let (mut tw, mut pw, mut aw) = (theta.readwrite(), phi.readwrite(), alpha.readwrite());
        let (mut qw, mut sw, mut rw) = (q7.readwrite(), s.readwrite(), reachable.readwrite());
        let rows = IkRows {
            q: qw.as_slice_mut()?,
            theta: tw.as_slice_mut()?,
            phi: pw.as_slice_mut()?,
            alpha: aw.as_slice_mut()?,
            s: sw.as_slice_mut()?,
            reachable: rw.as_slice_mut()?,
        };
        py.detach(|| rows.fill(m, mode, &b));
    }
    let d = PyDict::new(py);
    d.set_item("theta", theta)?;
    d.set_item("phi", phi)?;
    d.set_item("alpha", alpha)?;
    d.set_item("q", q7)?;
    d.set_item("s", s)?;
    d.set_item("reachable", reachable)?;
    Ok(d.into_any())
}

/// The output arrays of a batched ``ik`` (or a slice of their rows), as flat slices.
struct IkRows<'a> {
    q: &'a mut [f64],
    theta: &'a mut [f64],
    phi: &'a mut [f64],
    alpha: &'a mut [f64],
    s: &'a mut [f64],
    reachable: &'a mut [bool],
}

impl<'a> IkRows<'a> {
    /// Every row of `b`. Rows are independent: a large batch is split over the cores (each
    /// row is the one-pose computation, so the split does not change a bit).
    fn fill(self, m: &Manipulator, mode: WorkingMode, b: &batch::Batch) {
        let n = b.len();
        let threads = if n >= PARALLEL_ROWS {
            std::thread::available_parallelism().map_or(1, |c| c.get())
        } else {
            1
        };
        let per = n.div_ceil(threads).max(1);
        std::thread::scope(|scope| {
            for (c, rows) in self.chunks(per).enumerate() {
                scope.spawn(move || rows.fill_from(m, mode, b, c * per));
            }
        });
    }

    /// The rows split in slices of `per` rows.
    fn chunks(self, per: usize) -> impl Iterator<Item = IkRows<'a>> {
        self.q
            .chunks_mut(7 * per)
            .zip(self.theta.chunks_mut(3 * per))
            .zip(self.phi.chunks_mut(3 * per))
            .zip(self.alpha.chunks_mut(per))
            .zip(self.s.chunks_mut(per))
            .zip(self.reachable.chunks_mut(per))
            .map(|(((((q, theta), phi), alpha), s), reachable)| IkRows {
                q,
                theta,
                phi,
                alpha,
                s,
                reachable,
            })
    }

    /// These rows, the first being row `first` of `b`.
    fn fill_from(self, m: &Manipulator, mode: WorkingMode, b: &batch::Batch, first: usize) {
        for j in 0..self.alpha.len() {
            let [x_m, y_m, alpha_rad] = b.row::<3>(first + j);
            let pose = Pose {
                x_m,
                y_m,
                alpha_rad,
            };
            let (q, si) = match rrr3_geometry::inverse_kinematics(m, &pose, mode) {
                Ok(q) => {
                    self.reachable[j] = true;
                    (q.q(), closure::singularity_s(&Trig::new(&q)))
                }
                Err(_) => (nalgebra::SVector::<f64, 7>::repeat(f64::NAN), f64::NAN),
            };
            self.q[7 * j..7 * j + 7].copy_from_slice(q.as_slice());
            self.theta[3 * j..3 * j + 3].copy_from_slice(&q.as_slice()[..3]);
            self.phi[3 * j..3 * j + 3].copy_from_slice(&q.as_slice()[3..6]);
            self.alpha[j] = q[6];
            self.s[j] = si;
        }
    }
}

/// Forward kinematics: every real assembly mode for active angles ``theta``, sorted by α
/// (from the degree-6 polynomial, each root polished by Newton).
///
/// One θ (shape (3,)) gives a list of ``Configuration``. An array of shape (..., 3) gives
/// nested lists over the leading shape (as ``numpy.ndarray.tolist`` nests them), one list
/// of configurations per θ, each equal to the one-θ call; a θ with a NaN (an unreachable
/// row of a batched ``ik``) has the empty list. The loop runs in Rust with the GIL
/// released; an error of one θ is raised with its index.
#[pyfunction]
pub fn fk_all<'py>(
    manipulator: &Bound<'py, PyManipulator>,
    theta: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let py = theta.py();
    let m = &manipulator.get().inner;
    if batch::is_batch(theta)? {
        let b = batch::broadcast(&[(theta, "theta", 3)])?.remove(0);
        let sols: Vec<Result<Vec<Configuration>, rrr3_geometry::GeometryError>> = py.detach(|| {
            (0..b.len())
                .map(|i| {
                    let t = Vector3::from(b.row::<3>(i));
                    if t.iter().any(|v| v.is_nan()) {
                        return Ok(Vec::new());
                    }
                    rrr3_geometry::forward_kinematics_all(m, &t)
                        .map(|(s, _)| s.into_iter().map(|s| s.config).collect())
                })
                .collect()
        });
        let mut lists = Vec::with_capacity(sols.len());
        for (i, r) in sols.into_iter().enumerate() {
            let qs = r.map_err(|e| batch::at_row(errors::geometry(e), "theta", &b.lead, i))?;
            let items = qs
                .into_iter()
                .map(|q| Bound::new(py, PyConfiguration { q }))
                .collect::<PyResult<Vec<_>>>()?;
            lists.push(PyList::new(py, items)?.into_any());
        }
        return nest(py, lists, &b.lead);
    }
    let theta = vector::<3>(theta, "theta")?;
    let (sols, _) = rrr3_geometry::forward_kinematics_all(m, &theta).map_err(errors::geometry)?;
    let items = sols
        .into_iter()
        .map(|s| Bound::new(py, PyConfiguration { q: s.config }))
        .collect::<PyResult<Vec<_>>>()?;
    Ok(PyList::new(py, items)?.into_any())
}

/// `items` (in C order over `lead`) as nested lists of shape `lead`.
fn nest<'py>(
    py: Python<'py>,
    items: Vec<Bound<'py, PyAny>>,
    lead: &[usize],
) -> PyResult<Bound<'py, PyAny>> {
    match lead {
        [] | [_] => Ok(PyList::new(py, items)?.into_any()),
        [n, rest @ ..] => {
            let chunk: usize = rest.iter().product();
            let mut it = items.into_iter();
            let mut outer = Vec::with_capacity(*n);
            for _ in 0..*n {
                let part: Vec<_> = it.by_ref().take(chunk).collect();
                outer.push(nest(py, part, rest)?);
            }
            Ok(PyList::new(py, outer)?.into_any())
        }
    }
}

/// Branch-following forward kinematics: from the solved configuration ``start``, the
/// solution on the same branch at active angles ``theta`` (predictor Jφθ·Δθ, Newton
/// corrector, step halving).
///
/// Raises ``SingularError`` near S = 0, ``BranchJumpError`` when the step would change the
/// assembly or working mode, ``NotConvergedError`` when Newton fails.
#[pyfunction]
pub fn follow_branch(
    manipulator: &Bound<'_, PyManipulator>,
    start: &Bound<'_, PyAny>,
    theta: &Bound<'_, PyAny>,
) -> PyResult<PyConfiguration> {
    let m = &manipulator.get().inner;
    let prev = solved_config_arg(m, start, "start")?;
    let theta = vector::<3>(theta, "theta")?;
    let (q, _) = rrr3_geometry::follow_branch(m, &prev, &theta, &BranchOptions::default())
        .map_err(errors::geometry)?;
    Ok(PyConfiguration { q })
}

fn potential_arg(potential: &str) -> PyResult<PotentialScale> {
    match potential {
        "det" => Ok(PotentialScale::DetJEtaPhi),
        "s" | "S" => Ok(PotentialScale::S),
        other => Err(PyValueError::new_err(format!(
            "potential: {other:?} is not \"det\" (P = |det Jηφ|) or \"s\" (P = |S|)"
        ))),
    }
}

fn kinematics(
    manipulator: &Bound<'_, PyManipulator>,
    q: &Bound<'_, PyAny>,
) -> PyResult<(Manipulator, Kinematics)> {
    let m = manipulator.get().inner.clone();
    let q = solved_config_arg(&m, q, "q")?;
    let kin = Kinematics::new(&m, &q).map_err(errors::velocity)?;
    Ok((m, kin))
}

/// Why one row of a batch has no result, where the one-point call raises: the row is not a
/// closed configuration (bad input: the batch raises), or the layers refused it.
pub enum RowError {
    /// max|η(q)| of a finite q above [`CLOSED_TOL_M`], metres.
    Open(f64),
    /// The velocity layer's refusal.
    Velocity(rrr3_velocity::VelocityError),
    /// The dynamics layer's refusal.
    Dynamics(rrr3_dynamics::DynamicsError),
}

impl RowError {
    /// The exception for row `row` of the batch argument `what` of leading shape `lead`.
    pub fn into_py(self, what: &str, lead: &[usize], row: usize) -> PyErr {
        let err = match self {
            RowError::Open(r) => PyValueError::new_err(format!(
                "the configuration does not close the loop (max|η| = {r:.3e} m > {CLOSED_TOL_M:.0e} m); take it from ik, fk_all or follow_branch"
            )),
            RowError::Velocity(e) => errors::velocity(e),
            RowError::Dynamics(e) => errors::dynamics(e),
        };
        batch::at_row(err, what, lead, row)
    }
}

/// Row `q` of a batch as a solved configuration: `None` where it has a non-finite entry (a
/// NaN row of a batched ``ik``: its result stays NaN), an error where it does not close the
/// loop (as the one-point call's check).
pub fn solved_row(m: &Manipulator, q: [f64; 7]) -> Result<Option<Configuration>, RowError> {
    if !q.iter().all(|v| v.is_finite()) {
        return Ok(None);
    }
    let q = Configuration::from_q(&nalgebra::SVector::<f64, 7>::from(q));
    let r = closure::loop_residual(m, &q);
    if !(r <= CLOSED_TOL_M) {
        return Err(RowError::Open(r));
    }
    Ok(Some(q))
}

/// A velocity-layer point call over a batch of q (..., 7): `f` writes the `k` numbers of one
/// row, which get the trailing shape `tail`. A row stays NaN where q has a non-finite entry
/// or Jηφ is singular (where the one-point call raises ``SingularError``).
fn kin_batch<'py>(
    manipulator: &Bound<'py, PyManipulator>,
    q: &Bound<'py, PyAny>,
    tail: &[usize],
    f: impl Fn(&Manipulator, &Kinematics, &mut [f64]) + Send + Sync,
) -> PyResult<Bound<'py, PyAny>> {
    let py = q.py();
    let m = &manipulator.get().inner;
    let b = batch::broadcast(&[(q, "q", 7)])?.remove(0);
    let k: usize = tail.iter().product();
    let out = batch::new_array(py, &b.lead, tail);
    batch::fill(py, &out, k, |i, row| {
        let Some(q) = solved_row(m, b.row::<7>(i))? else {
            return Ok(());
        };
        match Kinematics::new(m, &q) {
            Ok(kin) => f(m, &kin, row),
            Err(rrr3_velocity::VelocityError::Singular { .. }) => {}
            Err(e) => return Err(RowError::Velocity(e)),
        }
        Ok(())
    })?
    .map_err(|(i, e)| e.into_py("q", &b.lead, i))?;
    Ok(out.into_any())
}

/// The entries of a fixed-size matrix into `row`, in C order.
fn put<const R: usize, const C: usize>(row: &mut [f64], a: &nalgebra::SMatrix<f64, R, C>) {
    for i in 0..R {
        for j in 0..C {
            row[i * C + j] = a[(i, j)];
        }
    }
}

/// ``Jφθ = −Jηφ⁻¹·Jηθ`` (4×3, eq. 12): rates of (φ1, φ2, φ3, α) per active rate.
///
/// ``q`` is one configuration (a ``Configuration`` or a 7-vector; raises ``SingularError``
/// for |S| < 1e-10) or an array of them (..., 7), which gives (..., 4, 3), NaN where a row
/// is singular or has a NaN; a finite row that does not close the loop raises
/// ``ValueError`` with its index. The same holds for every Jacobian below.
#[pyfunction]
pub fn j_phi_theta<'py>(
    manipulator: &Bound<'py, PyManipulator>,
    q: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    if batch::is_batch(q)? {
        return kin_batch(manipulator, q, &[4, 3], |_, kin, row| {
            put(row, kin.j_phi_theta())
        });
    }
    let (_, kin) = kinematics(manipulator, q)?;
    Ok(array2(q.py(), kin.j_phi_theta()).into_any())
}

/// ``Jqθ = [I; Jφθ]`` (7×3, eq. 13): q̇ = Jqθ·θ̇. A batch (..., 7) gives (..., 7, 3).
#[pyfunction]
pub fn j_q_theta<'py>(
    manipulator: &Bound<'py, PyManipulator>,
    q: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    if batch::is_batch(q)? {
        return kin_batch(manipulator, q, &[7, 3], |_, kin, row| {
            put(row, &kin.j_q_theta())
        });
    }
    let (_, kin) = kinematics(manipulator, q)?;
    Ok(array2(q.py(), &kin.j_q_theta()).into_any())
}

fn j1_of(m: &Manipulator, kin: &Kinematics) -> nalgebra::Matrix2x3<f64> {
    let rates = kin.rates(m, &Vector3::zeros());
    kin.point_task(&PointChain::centroid(m), &rates).0
}

/// ``J1 = ∂r1/∂θ`` (2×3, eq. 29): the platform centroid's velocity per active rate. A batch
/// (..., 7) gives (..., 2, 3).
#[pyfunction]
pub fn j1<'py>(
    manipulator: &Bound<'py, PyManipulator>,
    q: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    if batch::is_batch(q)? {
        return kin_batch(manipulator, q, &[2, 3], |m, kin, row| {
            put(row, &j1_of(m, kin))
        });
    }
    let (m, kin) = kinematics(manipulator, q)?;
    Ok(array2(q.py(), &j1_of(&m, &kin)).into_any())
}

/// ``∂P/∂θ`` (3,), the gradient of the potential P (``"det"``: P = |det Jηφ|, the preset;
/// ``"s"``: P = |S|, eq. 38 as printed) with respect to θ. A batch (..., 7) gives (..., 3).
#[pyfunction]
#[pyo3(signature = (manipulator, q, potential = "det"))]
pub fn dp_dtheta<'py>(
    manipulator: &Bound<'py, PyManipulator>,
    q: &Bound<'py, PyAny>,
    potential: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let scale = potential_arg(potential)?;
    if batch::is_batch(q)? {
        return kin_batch(manipulator, q, &[3], |m, kin, row| {
            row.copy_from_slice(kin.dp_dtheta(m, scale).as_slice())
        });
    }
    let (m, kin) = kinematics(manipulator, q)?;
    Ok(array1(q.py(), kin.dp_dtheta(&m, scale).as_slice()).into_any())
}

/// ``∂S/∂θ`` (3,), the gradient of the singularity function with respect to θ. A batch
/// (..., 7) gives (..., 3).
#[pyfunction]
pub fn ds_dtheta<'py>(
    manipulator: &Bound<'py, PyManipulator>,
    q: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    if batch::is_batch(q)? {
        return kin_batch(manipulator, q, &[3], |_, kin, row| {
            row.copy_from_slice(kin.ds_dtheta().as_slice())
        });
    }
    let (_, kin) = kinematics(manipulator, q)?;
    Ok(array1(q.py(), kin.ds_dtheta().as_slice()).into_any())
}

/// ``det Jηφ`` (= −a·r1·r2·r3·S, eq. 36), of any q (solved or not). A batch (..., 7) gives
/// an array (...) (NaN where q has a NaN).
#[pyfunction]
pub fn det_j_eta_phi<'py>(
    manipulator: &Bound<'py, PyManipulator>,
    q: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let py = q.py();
    let m = &manipulator.get().inner;
    let det = |q: &Configuration| closure::j_eta_phi(m, &Trig::new(q)).determinant();
    if batch::is_batch(q)? {
        let b = batch::broadcast(&[(q, "q", 7)])?.remove(0);
        let out = batch::new_array(py, &b.lead, &[]);
        let _ = batch::fill(py, &out, 1, |i, row| {
            let q = Configuration::from_q(&nalgebra::SVector::<f64, 7>::from(b.row::<7>(i)));
            row[0] = det(&q);
            Ok::<(), ()>(())
        })?;
        return Ok(out.into_any());
    }
    let q = config_arg(q, "q")?;
    Ok(det(&q).into_pyobject(py)?.into_any())
}
