//! `vdcgen.sweep`: the runs of [`Sweep`] from Python, all at once on threads (no client) or
//! one per call (a Dask task each), every row a dict keyed by [`Sweep::columns`], the CSV
//! columns of `vdcgen sweep`.

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::Path;
use vdcgen::codegen::model::Model;
use vdcgen::simulate::sweep::{Cell, Row, Sweep};

use crate::{model_error, ConfigError};

/// The model file at `model` and the sweep in `text` (named `name`, its motion files relative
/// to `dir`), read with the GIL released.
fn load(py: Python<'_>, model: &str, text: &str, name: &str, dir: &str) -> PyResult<(Model, Sweep)> {
    let m = py.allow_threads(|| Model::from_path(model)).map_err(model_error)?;
    let s = py
        .allow_threads(|| Sweep::from_str_named(text, name, Path::new(dir), &m))
        .map_err(|e| ConfigError::new_err(e.to_string()))?;
    Ok((m, s))
}

/// A row as a dict: integers, floats, bools, strings, `None` for an empty cell.
fn dict<'py>(py: Python<'py>, sweep: &Sweep, model: &Model, row: &Row) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, c) in sweep.columns(model).iter().zip(row.cells(model)) {
        match c {
            Cell::Integer(n) => d.set_item(k, n)?,
            Cell::Number(x) => d.set_item(k, x)?,
            Cell::Bool(b) => d.set_item(k, b)?,
            Cell::Text(t) => d.set_item(k, t)?,
            Cell::Empty => d.set_item(k, py.None())?,
        }
    }
    Ok(d)
}

/// The number of runs of a sweep.
#[pyfunction]
pub fn _sweep_size(py: Python<'_>, model: &str, text: &str, name: &str, dir: &str) -> PyResult<usize> {
    Ok(load(py, model, text, name, dir)?.1.len())
}

/// Run `index` of a sweep, as a dict (a failed run's dict has `status` `failed` and `error`).
#[pyfunction]
pub fn _sweep_run<'py>(
    py: Python<'py>,
    model: &str,
    text: &str,
    name: &str,
    dir: &str,
    index: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let (m, s) = load(py, model, text, name, dir)?;
    if index >= s.len() {
        return Err(ConfigError::new_err(format!("run {index}: the sweep has {} runs", s.len())));
    }
    let row = py.allow_threads(|| s.run_one(&m, index));
    dict(py, &s, &m, &row)
}

/// Every run of a sweep on `jobs` threads, the rows in run order.
#[pyfunction]
pub fn _sweep<'py>(
    py: Python<'py>,
    model: &str,
    text: &str,
    name: &str,
    dir: &str,
    jobs: usize,
) -> PyResult<Bound<'py, PyList>> {
    let (m, s) = load(py, model, text, name, dir)?;
    let mut rows = Vec::with_capacity(s.len());
    py.allow_threads(|| {
        s.run(&m, jobs, &mut |r| {
            rows.push(r);
            Ok(())
        })
    })
    .map_err(|e| ConfigError::new_err(e.to_string()))?;
    let out = PyList::empty(py);
    for r in &rows {
        out.append(dict(py, &s, &m, r)?)?;
    }
    Ok(out)
}
