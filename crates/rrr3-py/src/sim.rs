//! The sim layer: scenarios, runs with the GIL released, and grid sweeps.

use std::path::{Path, PathBuf};

use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::exceptions::{PyImportError, PyKeyError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString, PyTuple};
use rrr3_sim::{
    CSV_COLUMNS, Grid, GridAxis, Record, Scenario, Shard, StopReason, Summary, run_grid,
    summary_json, write_csv, write_run_dir,
};

use crate::convert::{from_json, from_toml, to_toml};
use crate::errors;
use crate::geometry::PyManipulator;

/// A scenario: the mechanism, working mode, path, controller and gains, integrator, control
/// rate and duration, as in a scenario TOML file (``rrr3 init`` writes a commented one).
///
/// Make one with ``Scenario.paper()``, ``Scenario.from_toml(text)`` or
/// ``Scenario.from_file(path)``; change it with ``set``; run it with ``run``.
#[pyclass(name = "Scenario", module = "rrr3")]
#[derive(Clone)]
pub struct PyScenario {
    pub inner: Scenario,
    /// Where relative files (a CSV path) are resolved: the file's directory, or the current
    /// directory for text.
    pub base_dir: PathBuf,
}

#[pymethods]
impl PyScenario {
    /// The paper's section-5 scenario: the circle of radius 0.07 m about (0.30, 0.20) in
    /// 2.2 s, kp = 1000, k = 115 N·m, RK4 at 0.1 ms, 2.5 s.
    #[staticmethod]
    fn paper() -> Self {
        Self {
            inner: Scenario::paper(),
            base_dir: PathBuf::from("."),
        }
    }

    /// A scenario from TOML text (a ``str``). Omitted keys take the paper's values; an
    /// unknown key, a wrong type or an out-of-range value raises ``rrr3.ScenarioError`` (a
    /// ``ValueError``) naming the key. Relative file names in it (a CSV path) are resolved
    /// against the current directory. A path object raises ``TypeError``: a file is read by
    /// ``Scenario.from_file(path)``; a string is always text, never guessed to be a path.
    #[staticmethod]
    fn from_toml(text: &Bound<'_, PyAny>) -> PyResult<Self> {
        let Ok(text) = text.cast::<PyString>() else {
            let what = if text.hasattr("__fspath__")? {
                "a path; read a file with Scenario.from_file(path)".to_string()
            } else {
                format!("a {}", text.get_type().name()?)
            };
            return Err(PyTypeError::new_err(format!(
                "from_toml: expected TOML text (str), got {what}"
            )));
        };
        Ok(Self {
            inner: Scenario::from_toml(&text.to_cow()?).map_err(errors::sim)?,
            base_dir: PathBuf::from("."),
        })
    }

    /// A scenario from the TOML file at ``path`` (a ``str`` or ``os.PathLike``); relative
    /// file names in it are resolved against the file's directory. Raises
    /// ``FileNotFoundError`` (or ``OSError``) when it cannot be read, and
    /// ``rrr3.ScenarioError`` naming a bad key, as ``from_toml``.
    #[staticmethod]
    fn from_file(path: &Bound<'_, PyAny>) -> PyResult<Self> {
        let p: PathBuf = path.extract().map_err(|_| {
            PyTypeError::new_err(format!(
                "from_file: expected a path (str or os.PathLike), got a {}",
                path.get_type()
                    .name()
                    .map(|n| n.to_string())
                    .unwrap_or_else(|_| "an object".into())
            ))
        })?;
        let inner = Scenario::from_file(&p).map_err(errors::sim)?;
        let base_dir = p
            .parent()
            .filter(|d| !d.as_os_str().is_empty())
            .map_or_else(|| PathBuf::from("."), Path::to_path_buf);
        Ok(Self { inner, base_dir })
    }

    /// Sets the dotted key ``key`` (``"controller.k_nm"``, ``"run.duration_s"``,
    /// ``"integrator.kind"``) to ``value`` (number, bool, str, list, dict) with the same
    /// parser and checks as a scenario file; ``None`` removes the key (its default). On an
    /// error (``ScenarioError`` naming the key) the scenario is unchanged.
    fn set(&mut self, key: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
        if value.is_none() {
            return self.inner.unset(key).map_err(errors::sim);
        }
        let v = to_toml(value, key)?;
        self.inner.set(key, v).map_err(errors::sim)
    }

    /// The value at a dotted key, or ``None`` where it is unset (an optional key such as
    /// ``controller.kv``) or does not exist.
    fn get<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        match self.inner.get(key).map_err(errors::sim)? {
            Some(v) => from_toml(py, &v),
            None => Ok(py.None().into_bound(py)),
        }
    }

    /// The scenario as a dict (the TOML tree).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let t = self.inner.to_toml_value().map_err(errors::sim)?;
        from_toml(py, &toml::Value::Table(t))
    }

    /// The scenario as TOML text (what ``rrr3 run`` writes as ``scenario.toml``).
    fn to_toml(&self) -> PyResult<String> {
        self.inner.to_toml().map_err(errors::sim)
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    /// The directory that relative file names in the scenario (a CSV path) are resolved
    /// against.
    #[getter]
    fn base_dir(&self) -> PathBuf {
        self.base_dir.clone()
    }

    /// The validated manipulator.
    fn manipulator(&self) -> PyResult<PyManipulator> {
        Ok(PyManipulator {
            inner: self.inner.manipulator().map_err(errors::sim)?,
        })
    }

    /// Checks every value and builds the run (the start pose's IK, the path) without running
    /// it; raises what ``run`` would raise before it starts.
    fn validate(&self) -> PyResult<()> {
        self.inner.build(&self.base_dir).map_err(errors::sim)?;
        Ok(())
    }

    /// Runs the scenario (the GIL is released while it integrates) and returns its
    /// ``RunResult``. A run that stops early (a singularity, say) is a result with
    /// ``status == "failed"``, not an exception; a scenario that cannot start raises.
    fn run(&self, py: Python<'_>) -> PyResult<PyRunResult> {
        let sim = self.inner.build(&self.base_dir).map_err(errors::sim)?;
        let run = py.detach(|| sim.run());
        let summary = Summary::of(&run);
        let summary_json = summary_json(&summary, &self.inner).map_err(errors::sim)?;
        Ok(PyRunResult {
            records: run.records,
            stop: run.stop,
            summary,
            summary_json,
            scenario: self.inner.clone(),
        })
    }

    /// A copy.
    fn copy(&self) -> Self {
        self.clone()
    }

    fn __copy__(&self) -> Self {
        self.clone()
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.clone()
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other.cast::<PyScenario>().is_ok_and(|o| {
            let o = o.borrow();
            o.inner == self.inner && o.base_dir == self.base_dir
        })
    }

    /// Rebuilds a pickled scenario.
    #[staticmethod]
    #[pyo3(name = "_from_state")]
    fn from_state(text: &str, base_dir: PathBuf) -> PyResult<Self> {
        Ok(Self {
            inner: Scenario::from_toml(text).map_err(errors::sim)?,
            base_dir,
        })
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String, PathBuf))> {
        let this = slf.borrow();
        let text = this.inner.to_toml().map_err(errors::sim)?;
        Ok((
            slf.get_type().getattr("_from_state")?,
            (text, this.base_dir.clone()),
        ))
    }

    fn __repr__(&self) -> String {
        let c = &self.inner.controller;
        format!(
            "Scenario(name={:?}, controller={:?}, kp={}, k_nm={}, duration_s={})",
            self.inner.name, c.kind, c.kp, c.k_nm, self.inner.run.duration_s
        )
    }
}

/// The result of ``Scenario.run()``: one row per record.
///
/// ``result["alpha_rad"]`` (and every other column of ``timeseries.csv``, listed in
/// ``result.columns``) is a float64 numpy array; ``result.summary`` is the ``summary.json``
/// dict; ``result.status`` is ``"completed"``, ``"failed"`` or ``"interrupted"`` and
/// ``result.stop_reason`` says why it stopped (``"completed"``, ``"singularity"``, …).
#[pyclass(name = "RunResult", module = "rrr3", frozen)]
pub struct PyRunResult {
    records: Vec<Record>,
    stop: StopReason,
    summary: Summary,
    summary_json: serde_json::Value,
    scenario: Scenario,
}

impl PyRunResult {
    fn column_index(name: &str) -> PyResult<usize> {
        CSV_COLUMNS.iter().position(|c| *c == name).ok_or_else(|| {
            PyKeyError::new_err(format!(
                "{name:?} is not a column; the columns are {}",
                CSV_COLUMNS.join(", ")
            ))
        })
    }

    fn column<'py>(&self, py: Python<'py>, k: usize) -> Bound<'py, PyArray1<f64>> {
        let v: Vec<f64> = self.records.iter().map(|r| r.csv_row()[k]).collect();
        PyArray1::from_vec(py, v)
    }
}

#[pymethods]
impl PyRunResult {
    fn __getitem__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self.column(py, Self::column_index(name)?))
    }

    fn __contains__(&self, name: &str) -> bool {
        CSV_COLUMNS.contains(&name)
    }

    /// Number of records (rows).
    fn __len__(&self) -> usize {
        self.records.len()
    }

    fn __iter__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(PyTuple::new(py, CSV_COLUMNS)?.try_iter()?.into_any())
    }

    /// The column names, in ``timeseries.csv`` order.
    #[getter]
    fn columns(&self) -> Vec<&'static str> {
        CSV_COLUMNS.to_vec()
    }

    /// The column names (as ``columns``).
    fn keys(&self) -> Vec<&'static str> {
        CSV_COLUMNS.to_vec()
    }

    /// The ``summary.json`` dict: status, stop reason, extremes, residuals, step counts,
    /// wall time, and the scenario that ran.
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        from_json(py, &self.summary_json)
    }

    /// ``"completed"``, ``"failed"`` or ``"interrupted"`` (as in ``summary.json``).
    #[getter]
    fn status(&self) -> &'static str {
        self.summary.status.as_str()
    }

    /// Why the run stopped: ``"completed"``, ``"singularity"``, ``"type_i_singularity"``,
    /// ``"fk_not_converged"``, ``"branch_jump"``, ``"reference_out_of_reach"``,
    /// ``"task_singular"``, ``"non_finite_state"``, ``"failed"``, ``"step_size_too_small"``,
    /// ``"no_corridor"``, ``"interrupted"``.
    #[getter]
    fn stop_reason(&self) -> &'static str {
        self.stop.tag()
    }

    /// A one-line description of why the run stopped.
    #[getter]
    fn stop_detail(&self) -> String {
        self.stop.describe()
    }

    /// Every column as a dict of numpy arrays.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (k, name) in CSV_COLUMNS.iter().enumerate() {
            d.set_item(name, self.column(py, k))?;
        }
        Ok(d)
    }

    /// All columns as one (rows × 27) float64 array, in ``columns`` order.
    fn to_numpy<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let n = self.records.len();
        let a = PyArray2::<f64>::zeros(py, [n, CSV_COLUMNS.len()], false);
        {
            let mut rw = a.readwrite();
            let mut view = rw.as_array_mut();
            for (i, r) in self.records.iter().enumerate() {
                for (j, v) in r.csv_row().iter().enumerate() {
                    view[[i, j]] = *v;
                }
            }
        }
        a
    }

    /// The columns as a ``pandas.DataFrame`` (needs pandas).
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let pd = py.import("pandas").map_err(|_| {
            PyImportError::new_err("RunResult.to_pandas() needs pandas: pip install pandas")
        })?;
        let d = self.to_dict(py)?;
        let cols = PyList::new(py, CSV_COLUMNS)?;
        let kw = PyDict::new(py);
        kw.set_item("columns", cols)?;
        pd.getattr("DataFrame")?.call((d,), Some(&kw))
    }

    /// Writes ``timeseries.csv``, ``summary.json`` and ``scenario.toml`` into ``out_dir``
    /// (created if missing), exactly as ``rrr3 run --out DIR --no-plots`` does.
    fn write(&self, py: Python<'_>, out_dir: PathBuf) -> PyResult<()> {
        py.detach(|| write_run_dir(&out_dir, &self.scenario, &self.records, &self.summary))
            .map_err(errors::sim)
    }

    /// Writes ``timeseries.csv`` alone to ``path``.
    fn write_csv(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        py.detach(|| write_csv(&path, &self.records))
            .map_err(errors::sim)
    }

    fn __repr__(&self) -> String {
        format!(
            "RunResult(status={:?}, stop_reason={:?}, rows={}, t_end_s={})",
            self.summary.status.as_str(),
            self.stop.tag(),
            self.records.len(),
            self.summary.stats.t_end_s
        )
    }
}

/// The grid of a sweep from ``[(key, [values...]), ...]``.
fn grid_arg(axes: &Bound<'_, PyAny>) -> PyResult<Grid> {
    let mut out = Vec::new();
    for item in axes.try_iter()? {
        let item = item?;
        let (key, values): (String, Bound<'_, PyAny>) = item.extract().map_err(|_| {
            PyTypeError::new_err("sweep: the grid is a mapping of dotted keys to lists of values")
        })?;
        if values.is_instance_of::<PyString>() {
            return Err(PyTypeError::new_err(format!(
                "sweep: the values of {key:?} must be a list, not a string"
            )));
        }
        let mut vs = Vec::new();
        for (i, v) in values.try_iter()?.enumerate() {
            vs.push(to_toml(&v?, &format!("{key}[{i}]"))?);
        }
        out.push(GridAxis { key, values: vs });
    }
    Grid::new(out).map_err(errors::sim)
}

/// The number of points of a grid ``[(key, values), ...]``.
#[pyfunction]
pub fn _grid_len(axes: &Bound<'_, PyAny>) -> PyResult<usize> {
    Ok(grid_arg(axes)?.len())
}

/// Runs shard ``shard_index`` of ``shard_count`` of the grid (``[(key, values), ...]``,
/// row-major, the last key fastest) on ``threads`` threads (0: all cores), with the GIL
/// released; returns one dict per point, in grid order: ``index``, the keys set, every
/// summary field, ``tau_max_abs_nm``. ``rrr3.sweep`` is the public front.
#[pyfunction]
#[pyo3(signature = (scenario, axes, shard_index = 0, shard_count = 1, threads = 0))]
pub fn _sweep<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyScenario>,
    axes: &Bound<'py, PyAny>,
    shard_index: usize,
    shard_count: usize,
    threads: usize,
) -> PyResult<Bound<'py, PyList>> {
    let grid = grid_arg(axes)?;
    let shard = Shard::new(shard_index, shard_count).map_err(errors::sim)?;
    let (sc, dir) = {
        let s = scenario.borrow();
        (s.inner.clone(), s.base_dir.clone())
    };
    let rows = py
        .detach(|| run_grid(&sc, &dir, &grid, shard, threads))
        .map_err(errors::sim)?;
    let out = PyList::empty(py);
    for r in &rows {
        let map = r.to_json().map_err(errors::sim)?;
        out.append(from_json(py, &serde_json::Value::Object(map))?)?;
    }
    Ok(out)
}
