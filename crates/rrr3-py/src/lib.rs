//! # rrr3-py: the planar 3-RRR from Python
//!
//! The extension module `rrr3._rrr3` behind the Python package `rrr3` (PyO3, the stable ABI
//! from CPython 3.9, built by maturin). It is thin: every number is computed by the Rust
//! layers (`rrr3-geometry`, `rrr3-velocity`, `rrr3-dynamics`, `rrr3-analysis`, `rrr3-sim`, `rrr3-design`); this crate only
//! converts arguments (numpy arrays of any strides, sequences) and results (numpy arrays,
//! dicts), maps the layers' errors to Python exceptions (`errors.rs`) and releases the GIL
//! around runs and sweeps. The pure-Python part (`python/rrr3/`) holds the exception
//! classes, `rrr3.sweep` with its Dask path, and the type stubs.
//!
//! It knows nothing of plotting: figures are matplotlib's business in Python.

mod analysis;
mod batch;
mod convert;
mod design;
mod dynamics;
mod errors;
mod geometry;
mod sim;

use pyo3::prelude::*;

/// The extension module.
#[pymodule]
fn _rrr3(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<geometry::PyManipulator>()?;
    m.add_class::<geometry::PyConfiguration>()?;
    m.add_class::<dynamics::PyModel>()?;
    m.add_class::<dynamics::PyReduced>()?;
    m.add_class::<dynamics::PyMultipliers>()?;
    m.add_class::<sim::PyScenario>()?;
    m.add_class::<sim::PyRunResult>()?;
    m.add_function(wrap_pyfunction!(geometry::ik, m)?)?;
    m.add_function(wrap_pyfunction!(geometry::fk_all, m)?)?;
    m.add_function(wrap_pyfunction!(geometry::follow_branch, m)?)?;
    m.add_function(wrap_pyfunction!(geometry::j_phi_theta, m)?)?;
    m.add_function(wrap_pyfunction!(geometry::j_q_theta, m)?)?;
    m.add_function(wrap_pyfunction!(geometry::j1, m)?)?;
    m.add_function(wrap_pyfunction!(geometry::dp_dtheta, m)?)?;
    m.add_function(wrap_pyfunction!(geometry::ds_dtheta, m)?)?;
    m.add_function(wrap_pyfunction!(geometry::det_j_eta_phi, m)?)?;
    m.add_function(wrap_pyfunction!(dynamics::_bench_forward_dynamics, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::corridor, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::s_map, m)?)?;
    m.add_function(wrap_pyfunction!(design::_design, m)?)?;
    m.add_function(wrap_pyfunction!(design::_design_evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(sim::_sweep, m)?)?;
    m.add_function(wrap_pyfunction!(sim::_grid_len, m)?)?;
    m.add("CSV_COLUMNS", rrr3_sim::CSV_COLUMNS.to_vec())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
