//! The design layer: `rrr3.design`'s search in Rust (the GIL released), its batches on this
//! machine's threads or handed to a Python callable (the Dask path of `rrr3/_design.py`).

use std::sync::atomic::{AtomicBool, Ordering};

use pyo3::prelude::*;
use pyo3::types::PyList;
use rrr3_design::{
    DesignError, DesignRun, Evaluation, Evaluator, Objective, Problem, SearchOptions, Task,
    Threads, Var,
};

use crate::convert::{from_json, to_json};
use crate::errors;
use crate::sim::PyScenario;

/// The problem of `scenarios` over `vary` (`[(key, lo, hi), ...]`).
fn problem(
    scenarios: &Bound<'_, PyList>,
    vary: Vec<(String, f64, f64)>,
    objectives: Vec<String>,
    max_extent_m: Option<f64>,
) -> PyResult<Problem> {
    let mut tasks = Vec::new();
    for s in scenarios.iter() {
        let s = s.cast::<PyScenario>()?.borrow();
        tasks.push(Task::new(
            s.inner.name.clone(),
            s.inner.clone(),
            s.base_dir.clone(),
        ));
    }
    let vars = vary
        .iter()
        .map(|(k, lo, hi)| Var::new(k, *lo, *hi))
        .collect::<Result<Vec<_>, _>>()
        .map_err(errors::design)?;
    let objectives = objectives
        .iter()
        .map(|o| Objective::from_name(o))
        .collect::<Result<Vec<_>, _>>()
        .map_err(errors::design)?;
    Problem::new(tasks, vars, objectives, max_extent_m).map_err(errors::design)
}

/// Batches handed to a Python callable `batch(first_index, xs) -> [evaluation dict, ...]`
/// (each dict as `_design_evaluate` returns it).
struct PyBatch<'a> {
    batch: Py<PyAny>,
    /// Set by Ctrl-C: the batches after it are not evaluated.
    stop: &'a AtomicBool,
}

impl Evaluator for PyBatch<'_> {
    fn evaluate(
        &self,
        _problem: &Problem,
        first_index: usize,
        xs: &[Vec<f64>],
    ) -> Result<Vec<Option<Evaluation>>, DesignError> {
        if self.stop.load(Ordering::Relaxed) {
            return Ok(vec![None; xs.len()]);
        }
        let failed = |why: String| DesignError::Option {
            option: "client",
            why,
        };
        Python::attach(|py| -> Result<Vec<Option<Evaluation>>, DesignError> {
            let out = self
                .batch
                .call1(py, (first_index, xs.to_vec()))
                .map_err(|e| failed(format!("a batch of designs failed: {e}")))?;
            let v = to_json(out.bind(py), "the batch's evaluations")
                .map_err(|e| failed(e.to_string()))?;
            let evals: Vec<Evaluation> = serde_json::from_value(v)
                .map_err(|e| failed(format!("a batch's evaluations: {e}")))?;
            if evals.len() != xs.len() {
                return Err(failed(format!(
                    "{} evaluations for a batch of {}",
                    evals.len(),
                    xs.len()
                )));
            }
            Ok(evals.into_iter().map(Some).collect())
        })
    }
}

/// Runs the design search (``rrr3.design`` is the public front) and returns its JSON as a
/// dict (the CLI's ``design.json``). ``batch`` (optional) evaluates each batch instead of
/// this process's ``threads``. Ctrl-C stops the search; the result is the best so far, with
/// ``interrupted`` true.
#[pyfunction]
#[pyo3(signature = (scenarios, vary, objectives, max_extent_m, budget, seed, particles, threads, batch = None, records = false))]
pub fn _design<'py>(
    py: Python<'py>,
    scenarios: &Bound<'py, PyList>,
    vary: Vec<(String, f64, f64)>,
    objectives: Vec<String>,
    max_extent_m: Option<f64>,
    budget: usize,
    seed: u64,
    particles: usize,
    threads: usize,
    batch: Option<Py<PyAny>>,
    records: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let p = problem(scenarios, vary, objectives, max_extent_m)?;
    let options = SearchOptions {
        budget,
        seed,
        particles,
    };
    let (run, signal) = search_watching_signals(py, &p, &options, batch.as_ref(), threads);
    let run = run.map_err(errors::design)?;
    if let Some(e) = signal
        && !e.is_instance_of::<pyo3::exceptions::PyKeyboardInterrupt>(py)
    {
        // A signal handler that raised something else than KeyboardInterrupt: it stands.
        return Err(e);
    }
    let mut json = run.to_json(&p);
    if records && let Some(obj) = json.as_object_mut() {
        obj.insert("records".into(), records_json(&p, &run).into());
    }
    from_json(py, &json)
}

/// The search on a worker thread, the GIL released, on `threads` threads or through `batch`;
/// the calling thread watches for Ctrl-C (which Python only sees there) and stops the search
/// when a signal handler raises. Returns the search's result and what the handler raised.
fn search_watching_signals(
    py: Python<'_>,
    p: &Problem,
    options: &SearchOptions,
    batch: Option<&Py<PyAny>>,
    threads: usize,
) -> (Result<DesignRun, DesignError>, Option<PyErr>) {
    let stop = AtomicBool::new(false);
    let done = AtomicBool::new(false);
    py.detach(|| {
        std::thread::scope(|scope| {
            let search = scope.spawn(|| {
                let r = match batch {
                    Some(b) => rrr3_design::search(
                        p,
                        options,
                        &PyBatch {
                            batch: Python::attach(|py| b.clone_ref(py)),
                            stop: &stop,
                        },
                    ),
                    None => rrr3_design::search(
                        p,
                        options,
                        &Threads::new(threads).with_interrupt(&stop),
                    ),
                };
                done.store(true, Ordering::Release);
                r
            });
            // This (the calling) thread watches for Ctrl-C, which Python only sees here.
            let mut signal = None;
            while !done.load(Ordering::Acquire) {
                std::thread::sleep(std::time::Duration::from_millis(50));
                if let Err(e) = Python::attach(|py| py.check_signals()) {
                    stop.store(true, Ordering::Relaxed);
                    signal = Some(e);
                    break;
                }
            }
            let run = search.join().unwrap_or_else(|_| {
                Err(DesignError::Option {
                    option: "search",
                    why: "a worker thread panicked".into(),
                })
            });
            (run, signal)
        })
    })
}

/// Every evaluation's record (as `evaluations.csv` has it) with its index.
fn records_json(p: &Problem, run: &DesignRun) -> Vec<serde_json::Value> {
    run.evaluations
        .iter()
        .map(|e| {
            let mut r = rrr3_design::record_json(e, p);
            if let Some(o) = r.as_object_mut() {
                o.insert("index".into(), e.index.into());
            }
            r
        })
        .collect()
}

/// Evaluates designs ``xs`` (numbered from ``first_index``) of the problem on ``threads``
/// threads (GIL released) and returns one dict per design (the Dask task of
/// ``rrr3.design``).
#[pyfunction]
#[pyo3(signature = (scenarios, vary, objectives, max_extent_m, first_index, xs, threads = 1))]
pub fn _design_evaluate<'py>(
    py: Python<'py>,
    scenarios: &Bound<'py, PyList>,
    vary: Vec<(String, f64, f64)>,
    objectives: Vec<String>,
    max_extent_m: Option<f64>,
    first_index: usize,
    xs: Vec<Vec<f64>>,
    threads: usize,
) -> PyResult<Bound<'py, PyList>> {
    let p = problem(scenarios, vary, objectives, max_extent_m)?;
    let evals = py
        .detach(|| Threads::new(threads).evaluate(&p, first_index, &xs))
        .map_err(errors::design)?;
    let out = PyList::empty(py);
    for e in evals.into_iter().flatten() {
        let v = serde_json::to_value(&e).map_err(|e| {
            pyo3::exceptions::PyRuntimeError::new_err(format!("an evaluation: {e}"))
        })?;
        out.append(from_json(py, &v)?)?;
    }
    Ok(out)
}
