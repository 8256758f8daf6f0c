//! Batches: the point calls over arrays of shape `(..., k)`.
//!
//! A point call (`ik`, `fk_all`, the Jacobians, `Model.forward_dynamics`) takes one pose,
//! θ or q, or an array of them with the vector along the last axis. This module tells the two
//! apart (a 1-D argument or a `Configuration` is one point; an array of two or more
//! dimensions is a batch), reads a batch into an owned C-ordered buffer, broadcasts the
//! leading shapes of several arguments the way numpy does (numpy's own `broadcast_shapes` and
//! `broadcast_to`, so the rule is numpy's), runs the per-point function over the rows with
//! the GIL released, and shapes the results back. The per-point function is the one the
//! single call runs, so a batch equals the single calls bit for bit.

use numpy::{PyArray1, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyList, PyTuple};

use crate::geometry::PyConfiguration;

/// A batch: `lead` is the leading shape, `data` the rows of `k` numbers in C order.
pub struct Batch {
    /// The leading shape `(...)` (at least one axis).
    pub lead: Vec<usize>,
    /// `lead.iter().product() * k` numbers, row after row.
    pub data: Vec<f64>,
}

impl Batch {
    /// The number of rows.
    pub fn len(&self) -> usize {
        self.lead.iter().product()
    }

    /// Row `i`.
    pub fn row<const K: usize>(&self, i: usize) -> [f64; K] {
        std::array::from_fn(|j| self.data[i * K + j])
    }
}

/// `obj` as a float64 numpy array (any shape), or a `TypeError` naming `what`.
fn as_array<'py>(obj: &Bound<'py, PyAny>, what: &str) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    if let Ok(c) = obj.cast::<PyConfiguration>() {
        return Ok(PyArray1::from_slice(obj.py(), c.get().q.q().as_slice())
            .to_dyn()
            .clone());
    }
    let np = obj.py().import("numpy")?;
    np.getattr("asarray")?
        .call1((obj, "float64"))
        .and_then(|a| Ok(a.cast_into::<PyArrayDyn<f64>>()?))
        .map_err(|_| {
            PyTypeError::new_err(format!(
                "{what}: expected an array of numbers, got {}",
                obj.get_type()
                    .name()
                    .map(|n| n.to_string())
                    .unwrap_or_else(|_| "an object".into())
            ))
        })
}

/// Whether `obj` is one point (a `Configuration`, a 1-D array, a flat list or tuple of
/// numbers, or anything numpy makes 0-D or 1-D; the single call then checks its length) or a
/// batch (anything numpy makes an array of two or more dimensions).
pub fn is_batch(obj: &Bound<'_, PyAny>) -> PyResult<bool> {
    if obj.cast::<PyConfiguration>().is_ok() {
        return Ok(false);
    }
    if let Ok(a) = obj.cast::<numpy::PyUntypedArray>() {
        return Ok(a.ndim() >= 2);
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        // a flat sequence is one point; a sequence of sequences or arrays is a batch (and
        // its conversion names the argument if it does not hold numbers)
        return match obj.try_iter()?.next() {
            None => Ok(false),
            Some(first) => {
                let first = first?;
                Ok(first.is_instance_of::<PyList>()
                    || first.is_instance_of::<PyTuple>()
                    || first.cast::<numpy::PyUntypedArray>().is_ok())
            }
        };
    }
    Ok(as_array(obj, "").map(|a| a.ndim() >= 2).unwrap_or(false))
}

fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|n| n.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// The arguments `(obj, name, k)` as batches of one broadcast leading shape (numpy's rule),
/// each with its rows of `k` numbers. A `ValueError` names the argument whose last axis is
/// not `k`, or the arguments whose leading shapes do not broadcast.
pub fn broadcast(args: &[(&Bound<'_, PyAny>, &str, usize)]) -> PyResult<Vec<Batch>> {
    let py = args[0].0.py();
    let np = py.import("numpy")?;
    let mut arrays = Vec::with_capacity(args.len());
    let mut leads = Vec::with_capacity(args.len());
    for &(obj, what, k) in args {
        let a = as_array(obj, what)?;
        let shape = a.shape().to_vec();
        if shape.last() != Some(&k) {
            return Err(PyValueError::new_err(format!(
                "{what}: expected shape ({k},) or (..., {k}), got shape {}",
                shape_text(&shape)
            )));
        }
        leads.push(PyTuple::new(py, &shape[..shape.len() - 1])?);
        arrays.push(a);
    }
    let lead: Vec<usize> = np
        .getattr("broadcast_shapes")?
        .call1(PyTuple::new(py, &leads)?)
        .map_err(|_| {
            let names: Vec<String> = args
                .iter()
                .zip(&leads)
                .map(|((_, what, _), l)| {
                    let l: Vec<usize> = l.extract().unwrap_or_default();
                    format!("{what} {}", shape_text(&l))
                })
                .collect();
            PyValueError::new_err(format!(
                "the leading shapes do not broadcast: {}",
                names.join(", ")
            ))
        })?
        .extract()?;
    arrays
        .into_iter()
        .zip(args)
        .map(|(a, &(_, _, k))| {
            let mut full = lead.clone();
            full.push(k);
            let b = np
                .getattr("broadcast_to")?
                .call1((a, PyTuple::new(py, &full)?))?;
            let c = np
                .getattr("ascontiguousarray")?
                .call1((b,))?
                .cast_into::<PyArrayDyn<f64>>()?;
            let ro = c.try_readonly()?;
            Ok(Batch {
                lead: lead.clone(),
                data: ro.as_slice()?.to_vec(),
            })
        })
        .collect()
}

/// The index of row `flat` in the leading shape `lead`, as numpy prints it: `[2, 1]`.
pub fn index_text(lead: &[usize], mut flat: usize) -> String {
    let mut idx = vec![0; lead.len()];
    for (d, &n) in lead.iter().enumerate().rev() {
        idx[d] = flat % n.max(1);
        flat /= n.max(1);
    }
    format!(
        "[{}]",
        idx.iter()
            .map(|i| i.to_string())
            .collect::<Vec<_>>()
            .join(", ")
    )
}

/// A fresh float64 array of shape `lead + tail` (zeros), for [`fill`] to write into.
pub fn new_array<'py>(
    py: Python<'py>,
    lead: &[usize],
    tail: &[usize],
) -> Bound<'py, PyArrayDyn<f64>> {
    let shape: Vec<usize> = lead.iter().chain(tail).copied().collect();
    PyArrayDyn::<f64>::zeros(py, shape, false)
}

/// Runs `f(i, row)` for every row `i` of `out` (rows of `k` numbers), with the GIL released;
/// each row is NaN before `f` sees it, so a row `f` leaves alone stays NaN. The first error
/// stops the loop and comes back with its row. `out` is a fresh array's buffer, written in
/// place (no second copy of a large result).
pub fn fill<E: Send>(
    py: Python<'_>,
    out: &Bound<'_, PyArrayDyn<f64>>,
    k: usize,
    f: impl Fn(usize, &mut [f64]) -> Result<(), E> + Send + Sync,
) -> PyResult<Result<(), (usize, E)>> {
    let mut rw = out.try_readwrite()?;
    let buf = rw.as_slice_mut()?;
    Ok(py.detach(|| {
        if k == 0 {
            return Ok(());
        }
        for (i, row) in buf.chunks_exact_mut(k).enumerate() {
            row.fill(f64::NAN);
            f(i, row).map_err(|e| (i, e))?;
        }
        Ok(())
    }))
}

/// `err` with its message prefixed by `what` and the row's index, its type and fields kept.
pub fn at_row(err: PyErr, what: &str, lead: &[usize], row: usize) -> PyErr {
    crate::errors::with_prefix(err, &format!("{what}{}: ", index_text(lead, row)))
}
