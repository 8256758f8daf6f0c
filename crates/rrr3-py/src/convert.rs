//! Conversions between Python objects and the Rust layers' types: numpy arrays (float64,
//! any strides) and sequences in, numpy arrays out; TOML and JSON values both ways.

use nalgebra::{SMatrix, SVector};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

/// A fixed-length vector from a 1-D float64 numpy array (any strides), a list or tuple of
/// numbers, or anything `numpy.asarray(x, dtype=float64)` accepts.
pub fn vector<const N: usize>(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<SVector<f64, N>> {
    // Fast path: a float64 ndarray, read in place whatever its strides.
    if let Ok(a) = obj.cast::<PyArray1<f64>>() {
        let ro = a.try_readonly()?;
        let view = ro.as_array();
        if view.len() != N {
            return Err(shape_error(what, N, &format!("shape ({},)", view.len())));
        }
        return Ok(SVector::<f64, N>::from_iterator(view.iter().copied()));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let n = obj.len()?;
        if n != N {
            return Err(shape_error(what, N, &format!("{n} items")));
        }
        let mut v = SVector::<f64, N>::zeros();
        for (i, item) in obj.try_iter()?.enumerate() {
            v[i] = number(&item?, what)?;
        }
        return Ok(v);
    }
    // Other arrays (int, float32, 0-d, 2-d) and array-likes: let numpy convert, then check.
    let np = obj.py().import("numpy")?;
    let arr = np
        .getattr("asarray")?
        .call1((obj, "float64"))
        .map_err(|_| {
            PyTypeError::new_err(format!(
                "{what}: expected {N} numbers, got {}",
                type_name(obj)
            ))
        })?;
    let arr = arr.cast::<numpy::PyArrayDyn<f64>>()?;
    let shape = arr.shape().to_vec();
    if shape != [N] {
        return Err(shape_error(what, N, &format!("shape {shape:?}")));
    }
    let ro = arr.try_readonly()?;
    Ok(SVector::<f64, N>::from_iterator(
        ro.as_array().iter().copied(),
    ))
}

fn shape_error(what: &str, n: usize, got: &str) -> PyErr {
    PyValueError::new_err(format!("{what}: expected {n} numbers, got {got}"))
}

fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "an object".into())
}

/// A float from a Python number (not a bool, not a string).
pub fn number(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<f64> {
    if obj.is_instance_of::<PyBool>() || obj.is_instance_of::<PyString>() {
        return Err(PyTypeError::new_err(format!(
            "{what}: expected a number, got {}",
            type_name(obj)
        )));
    }
    obj.extract::<f64>().map_err(|_| {
        PyTypeError::new_err(format!("{what}: expected a number, got {}", type_name(obj)))
    })
}

/// A 1-D numpy array.
pub fn array1<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

/// A 2-D numpy array (C order) of a fixed-size matrix.
pub fn array2<'py, const R: usize, const C: usize>(
    py: Python<'py>,
    m: &SMatrix<f64, R, C>,
) -> Bound<'py, PyArray2<f64>> {
    let a = PyArray2::<f64>::zeros(py, [R, C], false);
    {
        let mut rw = a.readwrite();
        let mut view = rw.as_array_mut();
        for i in 0..R {
            for j in 0..C {
                view[[i, j]] = m[(i, j)];
            }
        }
    }
    a
}

/// A TOML value from a Python value: bool, int, float (and numpy scalars), str, and lists,
/// tuples, numpy arrays and dicts of those.
pub fn to_toml(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<toml::Value> {
    if obj.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(obj.extract()?));
    }
    if obj.is_instance_of::<PyInt>() {
        return obj
            .extract::<i64>()
            .map(toml::Value::Integer)
            .map_err(|_| PyValueError::new_err(format!("{what}: integer out of range")));
    }
    if obj.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(obj.extract()?));
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(toml::Value::String(s.to_cow()?.into_owned()));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, v) in d.iter() {
            let k: String = k
                .extract()
                .map_err(|_| PyTypeError::new_err(format!("{what}: table keys must be strings")))?;
            let item = to_toml(&v, &format!("{what}.{k}"))?;
            t.insert(k, item);
        }
        return Ok(toml::Value::Table(t));
    }
    if obj.is_instance_of::<PyList>()
        || obj.is_instance_of::<PyTuple>()
        || obj.hasattr("__array__")?
    {
        // numpy arrays go through tolist(), which also turns numpy scalars into Python ones
        let items = if obj.hasattr("tolist")? && !obj.is_instance_of::<PyList>() {
            obj.call_method0("tolist")?
        } else {
            obj.clone()
        };
        if !(items.is_instance_of::<PyList>() || items.is_instance_of::<PyTuple>()) {
            return to_toml(&items, what);
        }
        let mut out = Vec::with_capacity(items.len()?);
        for (i, v) in items.try_iter()?.enumerate() {
            out.push(to_toml(&v?, &format!("{what}[{i}]"))?);
        }
        return Ok(toml::Value::Array(out));
    }
    // numpy integer scalars and other objects with __index__ / __float__
    if obj.hasattr("__index__")?
        && let Ok(i) = obj.extract::<i64>()
    {
        return Ok(toml::Value::Integer(i));
    }
    if let Ok(f) = obj.extract::<f64>() {
        return Ok(toml::Value::Float(f));
    }
    Err(PyTypeError::new_err(format!(
        "{what}: cannot be a scenario value: {} (use a number, bool, str, list or dict)",
        type_name(obj)
    )))
}

/// A Python value from a TOML value (dates as their TOML text).
pub fn from_toml<'py>(py: Python<'py>, v: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        toml::Value::String(s) => PyString::new(py, s).into_any(),
        toml::Value::Integer(i) => i.into_pyobject(py)?.into_any(),
        toml::Value::Float(f) => PyFloat::new(py, *f).into_any(),
        toml::Value::Boolean(b) => PyBool::new(py, *b).to_owned().into_any(),
        toml::Value::Datetime(d) => PyString::new(py, &d.to_string()).into_any(),
        toml::Value::Array(a) => {
            let items = a
                .iter()
                .map(|x| from_toml(py, x))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any()
        }
        toml::Value::Table(t) => {
            let d = PyDict::new(py);
            for (k, x) in t {
                d.set_item(k, from_toml(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// A Python value from a JSON value (objects as dicts in their order).
pub fn from_json<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        serde_json::Value::Null => py.None().into_bound(py),
        serde_json::Value::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        serde_json::Value::Number(n) => {
            if let Some(i) = n.as_i64() {
                i.into_pyobject(py)?.into_any()
            } else if let Some(u) = n.as_u64() {
                u.into_pyobject(py)?.into_any()
            } else {
                PyFloat::new(py, n.as_f64().unwrap_or(f64::NAN)).into_any()
            }
        }
        serde_json::Value::String(s) => PyString::new(py, s).into_any(),
        serde_json::Value::Array(a) => {
            let items = a
                .iter()
                .map(|x| from_json(py, x))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any()
        }
        serde_json::Value::Object(m) => {
            let d = PyDict::new(py);
            for (k, x) in m {
                d.set_item(k, from_json(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// A JSON value from a Python value (`None`, `bool`, `int`, `float`, `str`, lists, tuples
/// and dicts with string keys); `what` names it in an error. Floats are carried exactly.
pub fn to_json(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<serde_json::Value> {
    use serde_json::Value;
    if obj.is_none() {
        return Ok(Value::Null);
    }
    if let Ok(b) = obj.cast::<PyBool>() {
        return Ok(Value::Bool(b.is_true()));
    }
    if obj.is_instance_of::<pyo3::types::PyInt>() {
        if let Ok(i) = obj.extract::<i64>() {
            return Ok(Value::from(i));
        }
        return Ok(Value::from(obj.extract::<u64>()?));
    }
    if let Ok(f) = obj.cast::<PyFloat>() {
        let v = f.value();
        return serde_json::Number::from_f64(v)
            .map(Value::Number)
            .ok_or_else(|| PyValueError::new_err(format!("{what}: {v} is not finite")));
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(Value::String(s.to_cow()?.into_owned()));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut m = serde_json::Map::new();
        for (k, v) in d.iter() {
            let k: String = k.extract()?;
            let x = to_json(&v, &format!("{what}[{k:?}]"))?;
            m.insert(k, x);
        }
        return Ok(Value::Object(m));
    }
    if obj.cast::<PyList>().is_ok() || obj.cast::<pyo3::types::PyTuple>().is_ok() {
        let mut a = Vec::new();
        for (i, x) in obj.try_iter()?.enumerate() {
            a.push(to_json(&x?, &format!("{what}[{i}]"))?);
        }
        return Ok(Value::Array(a));
    }
    Err(PyTypeError::new_err(format!(
        "{what}: a {} has no JSON form",
        obj.get_type().name()?
    )))
}
