//! The analysis layer: the orientation corridor of a scenario and the singularity atlas at
//! one orientation, as dicts and numpy arrays.

use numpy::{PyArray1, PyArray2, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rrr3_analysis::{CorridorSample, SField, path_alpha_map};

use crate::convert::{array1, from_json};
use crate::errors;
use crate::geometry::PyManipulator;
use crate::sim::PyScenario;

/// Orientations of the corridor map: one turn about the start, widened to the profile.
const MAP_ALPHAS: usize = 361;

/// The orientation corridor of ``scenario``'s path (``rrr3 corridor``): can any orientation
/// profile with ``|dα/ds| ≤ ρ`` take the path through without meeting ``S = 0``, and with
/// what margin ``m*``?
///
/// ``max_turn_rad_per_m`` overrides ``corridor.max_turn_rad_per_m`` (ρ, rad/m). Returns the
/// fields of ``rrr3 corridor --json`` (``feasible``, ``margin``, ``bottleneck``,
/// ``fixed_orientation_min_abs_s``, ``grid``, ``effective_max_turn_rad_per_m``,
/// ``converged``, ``margin_fine``, …) plus ``profile``, a dict of numpy arrays (``s_m``,
/// ``t_s``, ``x_m``, ``y_m``, ``alpha_rad``, ``abs_s``: one entry per path sample), and
/// ``map``, ``|S|`` over (path, α): ``s_m`` (n_path), ``alpha_rad`` (361), ``abs_s``
/// (361 × n_path, NaN where a pose is out of reach or S has the other sign than at the
/// start). Raises ``rrr3.ScenarioError`` for a bad option, naming the key.
#[pyfunction]
#[pyo3(signature = (scenario, max_turn_rad_per_m = None))]
pub fn corridor<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyScenario>,
    max_turn_rad_per_m: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let s = scenario.borrow();
    let mut sc = s.inner.clone();
    if let Some(r) = max_turn_rad_per_m {
        sc.corridor.max_turn_rad_per_m = r;
    }
    let base = s.base_dir.clone();
    let (c, map) = py
        .detach(|| -> Result<_, rrr3_sim::SimError> {
            let c = sc.corridor(&base)?;
            let (m, mode, r) = (
                sc.manipulator()?,
                sc.manipulator.working_mode,
                sc.reference(&base)?,
            );
            let prof = &c.coarse.profile;
            let (lo, hi) = prof.iter().map(|p| p.alpha_rad).fold(
                (-std::f64::consts::PI, std::f64::consts::PI),
                |(lo, hi), a| (lo.min(a - 0.1), hi.max(a + 0.1)),
            );
            let n_path = c.coarse.grid[0].clamp(2, 400);
            let map = path_alpha_map(&m, mode, &r, n_path, MAP_ALPHAS, (lo, hi))?;
            Ok((c, map))
        })
        .map_err(errors::sim)?;
    let d = from_json(py, &rrr3_sim::corridor_json(&c))?.cast_into::<PyDict>()?;
    let prof = PyDict::new(py);
    let p = &c.coarse.profile;
    let col = |f: fn(&CorridorSample) -> f64| -> Vec<f64> { p.iter().map(f).collect() };
    prof.set_item("s_m", array1(py, &col(|q| q.s_m)))?;
    prof.set_item("t_s", array1(py, &col(|q| q.t_s)))?;
    prof.set_item("x_m", array1(py, &col(|q| q.x_m)))?;
    prof.set_item("y_m", array1(py, &col(|q| q.y_m)))?;
    prof.set_item("alpha_rad", array1(py, &col(|q| q.alpha_rad)))?;
    prof.set_item("abs_s", array1(py, &col(|q| q.abs_s)))?;
    d.set_item("profile", prof)?;
    let sign = c.coarse.start_sign;
    let (na, np) = (map.alphas_rad.len(), map.points.len());
    let abs_s = PyArray2::<f64>::zeros(py, [na, np], false);
    {
        let mut w = abs_s.try_readwrite()?;
        let mut a = w.as_array_mut();
        for r in 0..na {
            for k in 0..np {
                a[[r, k]] = match map.values[r * np + k] {
                    Some(v) if v * sign > 0.0 => v.abs(),
                    _ => f64::NAN,
                };
            }
        }
    }
    let md = PyDict::new(py);
    let s_m: Vec<f64> = map.points.iter().map(|q| q.distance_m).collect();
    md.set_item("s_m", array1(py, &s_m))?;
    md.set_item("alpha_rad", array1(py, &map.alphas_rad))?;
    md.set_item("abs_s", abs_s)?;
    d.set_item("map", md)?;
    Ok(d)
}

/// ``S`` at centroids ``(xs, ys)`` (numpy arrays of one shape, metres) at orientation
/// ``alpha`` (radians) in working mode ``mode``: the singularity atlas at one α
/// (``rrr3 atlas``), by closed-form IK at every point. Returns an array of the same shape;
/// NaN where some leg cannot reach its vertex.
#[pyfunction]
pub fn s_map<'py>(
    py: Python<'py>,
    manipulator: &Bound<'py, PyManipulator>,
    mode: &str,
    xs: &Bound<'py, PyAny>,
    ys: &Bound<'py, PyAny>,
    alpha: f64,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let mode: rrr3_geometry::WorkingMode = mode.parse().map_err(errors::geometry)?;
    if !alpha.is_finite() {
        return Err(PyValueError::new_err(format!(
            "s_map: alpha = {alpha} is not a finite angle"
        )));
    }
    let np = py.import("numpy")?;
    let as_f64 = |a: &Bound<'py, PyAny>, what: &str| -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        np.getattr("ascontiguousarray")?
            .call1((a, "float64"))?
            .cast_into::<PyArrayDyn<f64>>()
            .map_err(|_| PyValueError::new_err(format!("s_map: {what} is not an array of numbers")))
    };
    let (x, y) = (as_f64(xs, "xs")?, as_f64(ys, "ys")?);
    if x.shape() != y.shape() {
        return Err(PyValueError::new_err(format!(
            "s_map: xs has shape {:?} and ys {:?}; they must match (numpy.meshgrid makes a grid)",
            x.shape(),
            y.shape()
        )));
    }
    let (xr, yr) = (x.try_readonly()?, y.try_readonly()?);
    let (xv, yv) = (xr.as_slice()?, yr.as_slice()?);
    let field = SField::new(&manipulator.get().inner, mode, alpha);
    let out: Vec<f64> = py.detach(|| {
        xv.iter()
            .zip(yv)
            .map(|(&x, &y)| field.at(x, y).unwrap_or(f64::NAN))
            .collect()
    });
    let arr = PyArray1::from_vec(py, out);
    arr.reshape(x.shape().to_vec())
}
