//! The Rust layers' errors as Python exceptions.
//!
//! The exception classes are defined in Python (`rrr3/_errors.py`), so that they carry their
//! fields as attributes, pickle (a Dask worker's error reaches the client) and document
//! themselves; this module fills them in. Bad input is a `ValueError` (or a subclass of it:
//! `UnreachableError`, `ScenarioError`); a singular configuration is `SingularError`.

use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rrr3_dynamics::DynamicsError;
use rrr3_geometry::GeometryError;
use rrr3_sim::SimError;
use rrr3_velocity::VelocityError;

/// An instance of `rrr3._errors.<class>` with `message` and keyword fields.
fn raise(
    class: &str,
    message: String,
    fields: impl FnOnce(&Bound<'_, PyDict>) -> PyResult<()>,
) -> PyErr {
    Python::attach(|py| {
        let make = || -> PyResult<PyErr> {
            let cls = py.import("rrr3._errors")?.getattr(class)?;
            let kw = PyDict::new(py);
            fields(&kw)?;
            Ok(PyErr::from_value(cls.call((message.clone(),), Some(&kw))?))
        };
        // Only a broken installation lacks rrr3._errors; say what happened all the same.
        make().unwrap_or_else(|e| PyRuntimeError::new_err(format!("{message} ({e})")))
    })
}

fn singular(message: String, s_value: f64, threshold: Option<f64>) -> PyErr {
    raise("SingularError", message, |kw| {
        kw.set_item("s_value", s_value)?;
        kw.set_item("threshold", threshold)
    })
}

/// A geometry error as a Python exception.
pub fn geometry(e: GeometryError) -> PyErr {
    let message = e.to_string();
    match e {
        GeometryError::Unreachable {
            leg,
            distance_m,
            min_m,
            max_m,
            excess_m,
        } => raise("UnreachableError", message, |kw| {
            kw.set_item("leg", leg)?;
            kw.set_item("distance_m", distance_m)?;
            kw.set_item("min_m", min_m)?;
            kw.set_item("max_m", max_m)?;
            kw.set_item("excess_m", excess_m)
        }),
        GeometryError::Singular { s_value, threshold } => {
            singular(message, s_value, Some(threshold))
        }
        GeometryError::NotConverged {
            iterations,
            residual,
        } => raise("NotConvergedError", message, |kw| {
            kw.set_item("iterations", iterations)?;
            kw.set_item("residual", residual)
        }),
        GeometryError::BranchJump {
            kind,
            s_before,
            s_after,
            modes_before,
            modes_after,
            correction_rad,
        } => raise("BranchJumpError", message, |kw| {
            kw.set_item("s_before", s_before)?;
            kw.set_item("s_after", s_after)?;
            kw.set_item("kind", format!("{kind:?}"))?;
            kw.set_item("modes_before", modes_before.to_string())?;
            kw.set_item("modes_after", modes_after.to_string())?;
            kw.set_item("correction_rad", correction_rad)
        }),
        GeometryError::EigenFailed { .. } => raise("Rrr3Error", message, |_| Ok(())),
        // NonPositive, NonFinite, DegenerateBase, BadWorkingMode, NonFiniteInput, and any
        // variant added later: bad input.
        _ => PyValueError::new_err(message),
    }
}

/// A velocity error as a Python exception.
pub fn velocity(e: VelocityError) -> PyErr {
    let message = e.to_string();
    match e {
        VelocityError::Singular { s_value, threshold } => {
            singular(message, s_value, Some(threshold))
        }
        VelocityError::Geometry(g) => geometry(g),
        _ => raise("Rrr3Error", message, |_| Ok(())),
    }
}

/// A dynamics error as a Python exception.
pub fn dynamics(e: DynamicsError) -> PyErr {
    let message = e.to_string();
    match e {
        DynamicsError::Singular { s_value } => singular(message, s_value, None),
        DynamicsError::NonFiniteInput { .. } => PyValueError::new_err(message),
        DynamicsError::Velocity(v) => velocity(v),
        DynamicsError::Geometry(g) => geometry(g),
        _ => raise("Rrr3Error", message, |_| Ok(())),
    }
}

/// A sim (set-up) error as a Python exception.
pub fn sim(e: SimError) -> PyErr {
    let message = rrr3_sim::error_chain(&e);
    match e {
        SimError::OutOfRange { key, .. } | SimError::Parse { key, .. } => {
            raise("ScenarioError", message, |kw| kw.set_item("key", key))
        }
        SimError::Io { source, .. } => {
            if source.kind() == std::io::ErrorKind::NotFound {
                PyFileNotFoundError::new_err(message)
            } else {
                PyOSError::new_err(message)
            }
        }
        SimError::Geometry(g) => with_prefix(geometry(g), "start: "),
        SimError::Manipulator(g) => with_prefix(geometry(g), "manipulator: "),
        SimError::Plant(g) => with_prefix(geometry(g), "plant: "),
        SimError::Control(c) => PyValueError::new_err(message_of(c)),
        _ => raise("Rrr3Error", message, |_| Ok(())),
    }
}

fn message_of(e: impl std::fmt::Display) -> String {
    format!("path: {e}")
}

/// The same exception with its message prefixed (the field attributes stay).
pub fn with_prefix(err: PyErr, prefix: &str) -> PyErr {
    Python::attach(|py| {
        let v = err.value(py);
        if let Ok(args) = v.getattr("args")
            && let Ok(first) = args.get_item(0)
            && let Ok(s) = first.extract::<String>()
        {
            let _ = v.setattr("args", (format!("{prefix}{s}"),));
        }
        err
    })
}

/// A design error as a Python exception: a bad variable or bound is a `ScenarioError` naming
/// the variable, a bad option a `ValueError`, a scenario the layers refuse as `sim` maps it,
/// its message prefixed with which scenario.
pub fn design(e: rrr3_design::DesignError) -> PyErr {
    use rrr3_design::DesignError;
    let message = rrr3_sim::error_chain(&e);
    match e {
        DesignError::Vary { name, .. } | DesignError::Bound { name, .. } => {
            raise("ScenarioError", message, |kw| kw.set_item("key", name))
        }
        DesignError::Scenario { context, source } => {
            with_prefix(sim(source), &format!("{context}: "))
        }
        _ => PyValueError::new_err(message),
    }
}
