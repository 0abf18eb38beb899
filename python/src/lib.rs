//! `vdcgen._native`: the Rust side of the `vdcgen` Python package.
//!
//! One class, `_Engine`, holds either engine of the root crate behind [`Engine`]: the generic
//! evaluator of any model file (no compile step) or the generated code of the compiled-in model.
//! The Python package (`vdcgen/__init__.py`) turns its arguments into C-contiguous `float64`
//! arrays of one row per state; the batched loops here then read and write those buffers in
//! place and allocate nothing per state, with the GIL released (`Python::allow_threads`), so
//! other Python threads run while a batch or a simulation computes.

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::sync::{Mutex, MutexGuard, PoisonError, TryLockError};
use vdcgen::codegen::control::layout::{ControlLayout, Group, Mode};
use vdcgen::codegen::inertial::STANDARD_PARAMETER_NAMES;
use vdcgen::codegen::model::{CoordinateKind, Model};
use vdcgen::codegen::vdc::derivatives::Wrt;
use vdcgen::engine::control::{ControlEngine, GeneratedControlEngine, GenericControlEngine};
use vdcgen::engine::{Engine, EngineError, GeneratedEngine, GenericEngine};

mod config;
mod simulate;
mod sweep;

create_exception!(
    _native,
    ModelError,
    PyValueError,
    "A model file that cannot be read: every error, located."
);
create_exception!(
    _native,
    DomainError,
    PyValueError,
    "A state (or input) the model cannot evaluate: NaN, a stroke outside its cylinder, a singular rod …"
);

create_exception!(
    _native,
    ShapeError,
    PyValueError,
    "An input of the wrong shape or length: a batch with the wrong number of columns, a wrench of 5 values …"
);

create_exception!(
    _native,
    ConfigError,
    PyValueError,
    "A controller configuration that breaks a rule: an unknown slot, a wrong length, a negative gain …"
);

/// The keys of the three derivative matrices (`vdcgen eval --json --derivatives`'s).
const DERIVATIVE_KEYS: [(&str, Wrt); 3] = [
    ("d_actuators_d_theta", Wrt::Theta),
    ("d_actuators_d_theta_dot", Wrt::ThetaDot),
    ("d_actuators_d_theta_ddot", Wrt::ThetaDdot),
];

/// An engine and the model it evaluates (for the names of `evaluate`'s dict).
///
/// `frozen`: Python threads share one `Model` freely. The engine's scratch space (its results
/// of the last state) and the parameters sit behind a [`Mutex`], taken for one call: concurrent
/// calls on one object run one after the other instead of failing with PyO3's "Already
/// borrowed" (a `&mut self` method borrows the whole object). The batched loops take the lock
/// with the GIL released, so a thread waiting for it never holds the GIL.
#[pyclass(module = "vdcgen._native", frozen)]
struct _Engine {
    model: Model,
    inner: Mutex<Inner>,
    /// Zero rates, accelerations of one state: the default of an absent input.
    zeros: Vec<f64>,
}

/// The mutable part of an [`_Engine`].
struct Inner {
    engine: Box<dyn Engine + Send + Sync>,
    /// The runtime parameters in force (the model's until `set_parameters`).
    parameters: Vec<f64>,
}

/// Takes a lock where the GIL is released; a panic in another call (caught by PyO3 as an
/// exception) leaves the engine usable: every call overwrites the scratch space it reads.
fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Takes a lock while holding the GIL, without ever waiting for it with the GIL held: the
/// holder may itself be waiting for the GIL (a call that builds Python objects under the lock
/// can run a finalizer, and the interpreter hands the GIL to another thread there), and a
/// thread blocked on the lock with the GIL would wait for it forever. So the lock is tried, and
/// while it is taken the GIL is released for a moment, as often as needed.
fn lock_gil<'a, T>(py: Python<'_>, m: &'a Mutex<T>) -> MutexGuard<'a, T> {
    loop {
        match m.try_lock() {
            Ok(g) => return g,
            Err(TryLockError::Poisoned(p)) => return p.into_inner(),
            Err(TryLockError::WouldBlock) => py.allow_threads(std::thread::yield_now),
        }
    }
}

/// A model error as Python shows it: `ModelError: <message>`, without the command line's
/// leading `error: ` (Python names the class already).
fn model_error(e: impl std::fmt::Display) -> PyErr {
    ModelError::new_err(strip_prefix(e.to_string()))
}

/// The text without a leading `error: `.
fn strip_prefix(text: String) -> String {
    match text.strip_prefix("error: ") {
        Some(rest) => rest.to_string(),
        None => text,
    }
}

fn domain_error(e: impl std::fmt::Display) -> PyErr {
    DomainError::new_err(strip_prefix(e.to_string()))
}

/// The error of state `k` of a batch (the row is named only when the input was a batch).
fn row_error(batch: bool, k: usize, e: impl std::fmt::Display) -> PyErr {
    if batch {
        DomainError::new_err(format!("state {k}: {e}"))
    } else {
        domain_error(e)
    }
}

/// The rows of a row-major matrix with `cols` columns (as `vdcgen eval --json` prints them).
fn rows(v: &[f64], cols: usize) -> Vec<Vec<f64>> {
    v.chunks(cols.max(1)).map(<[f64]>::to_vec).collect()
}

/// A 2-D array of `rows × cols` values, row-major, as numpy.
fn matrix<'py>(py: Python<'py>, v: &[f64], cols: usize) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let n = v.len().checked_div(cols).unwrap_or(0);
    PyArray1::from_slice(py, v).reshape([n, cols])
}

/// Checks the shape of an optional batch input: `None` or `[n_rows, cols]`.
fn check_shape(
    what: &str,
    a: Option<&PyReadonlyArray2<'_, f64>>,
    n_rows: usize,
    cols: usize,
) -> PyResult<()> {
    match a {
        Some(a) if a.shape() != [n_rows, cols] => {
            Err(ShapeError::new_err(format!("{what} has shape {:?}, expected ({n_rows}, {cols})", a.shape())))
        }
        _ => Ok(()),
    }
}

/// One state's inputs, unpacked from 1-D arrays (absent ones are zeros).
struct One {
    theta: Vec<f64>,
    theta_dot: Vec<f64>,
    theta_ddot: Vec<f64>,
    wrench: [f64; 6],
}

fn wrench_of(w: Option<&[f64]>) -> PyResult<[f64; 6]> {
    let mut out = [0.0; 6];
    if let Some(w) = w {
        if w.len() != 6 {
            return Err(ShapeError::new_err(format!("wrench has {} values, expected 6", w.len())));
        }
        out.copy_from_slice(w);
    }
    Ok(out)
}

impl _Engine {
    fn new(model: Model, engine: Box<dyn Engine + Send + Sync>) -> Self {
        let zeros = vec![0.0; model.coordinates.len()];
        let parameters = model.default_parameters();
        _Engine { model, inner: Mutex::new(Inner { engine, parameters }), zeros }
    }

    fn actuators(&self) -> usize {
        self.model.cylinders.len() + self.model.drives.len()
    }

    fn one(
        &self,
        theta: PyReadonlyArray1<'_, f64>,
        theta_dot: Option<PyReadonlyArray1<'_, f64>>,
        theta_ddot: Option<PyReadonlyArray1<'_, f64>>,
        wrench: Option<PyReadonlyArray1<'_, f64>>,
    ) -> PyResult<One> {
        let or_zeros = |a: Option<PyReadonlyArray1<'_, f64>>| -> PyResult<Vec<f64>> {
            Ok(match a {
                Some(a) => a.as_slice()?.to_vec(),
                None => self.zeros.clone(),
            })
        };
        let wrench = match &wrench {
            Some(w) => wrench_of(Some(w.as_slice()?))?,
            None => [0.0; 6],
        };
        Ok(One {
            theta: theta.as_slice()?.to_vec(),
            theta_dot: or_zeros(theta_dot)?,
            theta_ddot: or_zeros(theta_ddot)?,
            wrench,
        })
    }
}

#[pymethods]
impl _Engine {
    /// The generic evaluator of the model file at `path`.
    #[new]
    fn from_path(py: Python<'_>, path: &str) -> PyResult<Self> {
        // The GIL is released while the file is read: a FIFO's open blocks until its writer
        // opens it, and that writer may be another Python thread.
        let model = py.allow_threads(|| Model::from_path(path)).map_err(model_error)?;
        let engine = Box::new(GenericEngine::new(model.clone()));
        Ok(Self::new(model, engine))
    }

    /// The generated code of the compiled-in model.
    #[staticmethod]
    fn compiled() -> PyResult<Self> {
        let model = Model::from_str_named(vdcgen::generated::MODEL_SOURCE, "compiled-in model.yaml")
            .map_err(model_error)?;
        let engine = GeneratedEngine::for_model(&model).map_err(model_error)?;
        Ok(Self::new(model, Box::new(engine)))
    }

    /// `"generic"` or `"generated"`.
    #[getter]
    fn engine(&self, py: Python<'_>) -> &'static str {
        lock_gil(py, &self.inner).engine.name()
    }

    /// The model's name.
    #[getter]
    fn name(&self) -> &str {
        &self.model.name
    }

    /// Coordinate names, model order.
    #[getter]
    fn coordinates(&self) -> Vec<String> {
        self.model.coordinates.iter().map(|c| c.name.clone()).collect()
    }

    /// Actuator names: cylinders, then drives.
    #[getter]
    fn actuator_names(&self) -> Vec<String> {
        let cylinders = self.model.cylinders.iter().map(|c| c.name.clone());
        cylinders.chain(self.model.drives.iter().map(|d| d.name.clone())).collect()
    }

    /// The home configuration.
    #[getter]
    fn home<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.model.home())
    }

    /// Names of the runtime parameters (the model's `runtime_parameters:`, 13 per body: mass,
    /// centre of mass x, y, z, inertia by rows), in `parameters` order; empty without them.
    #[getter]
    fn parameter_names(&self) -> Vec<String> {
        self.model.parameter_names()
    }

    /// The runtime parameters in force.
    #[getter]
    fn parameters<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &lock_gil(py, &self.inner).parameters)
    }

    /// The model file's values of the runtime parameters.
    #[getter]
    fn default_parameters<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.model.default_parameters())
    }

    /// Sets the runtime parameters (every later evaluation uses them); on an error (a
    /// `DomainError`: a wrong length, a value that is not finite) the old ones stay.
    fn set_parameters(&self, py: Python<'_>, values: PyReadonlyArray1<'_, f64>) -> PyResult<()> {
        let v = values.as_slice()?;
        // Both engines then refuse the same values (the generated one checks them only when a
        // state is evaluated).
        if let Some(i) = v.iter().position(|x| !x.is_finite()) {
            let name = self.model.parameter_names().get(i).cloned().unwrap_or_default();
            return Err(DomainError::new_err(format!("parameters[{i}] ({name}) is not finite ({})", v[i])));
        }
        let mut inner = lock_gil(py, &self.inner);
        inner.engine.set_parameters(v).map_err(domain_error)?;
        inner.parameters.clear();
        inner.parameters.extend_from_slice(v);
        Ok(())
    }

    /// The model's joint reference motion at `times` (s): θ, θ̇, θ̈, each `[times × coordinates]`.
    #[allow(clippy::type_complexity)]
    fn reference<'py>(
        &self,
        py: Python<'py>,
        times: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>)> {
        let (times, n) = (times.as_slice()?, self.zeros.len());
        let (mut th, mut td, mut tdd) =
            (vec![0.0; times.len() * n], vec![0.0; times.len() * n], vec![0.0; times.len() * n]);
        for (k, &t) in times.iter().enumerate() {
            let r = k * n..(k + 1) * n;
            vdcgen::reference::joint_reference(
                &self.model,
                t,
                &mut th[r.clone()],
                &mut td[r.clone()],
                &mut tdd[r],
            )
            .map_err(domain_error)?;
        }
        Ok((matrix(py, &th, n)?, matrix(py, &td, n)?, matrix(py, &tdd, n)?))
    }

    /// Actuator outputs (cylinder forces, then drive torques) of every row, `[rows × actuators]`.
    #[pyo3(signature = (theta, theta_dot, theta_ddot, wrench, batch))]
    fn forces<'py>(
        &self,
        py: Python<'py>,
        theta: PyReadonlyArray2<'py, f64>,
        theta_dot: Option<PyReadonlyArray2<'py, f64>>,
        theta_ddot: Option<PyReadonlyArray2<'py, f64>>,
        wrench: Option<PyReadonlyArray2<'py, f64>>,
        batch: bool,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (n, na, nc) = (self.zeros.len(), self.actuators(), self.model.cylinders.len());
        let n_rows = theta.shape()[0];
        check_shape("theta", Some(&theta), n_rows, n)?;
        check_shape("theta_dot", theta_dot.as_ref(), n_rows, n)?;
        check_shape("theta_ddot", theta_ddot.as_ref(), n_rows, n)?;
        check_shape("wrench", wrench.as_ref(), n_rows, 6)?;
        let t = theta.as_slice()?;
        let td = theta_dot.as_ref().map(|a| a.as_slice()).transpose()?;
        let tdd = theta_ddot.as_ref().map(|a| a.as_slice()).transpose()?;
        let w = wrench.as_ref().map(|a| a.as_slice()).transpose()?;
        let out = PyArray2::<f64>::zeros(py, [n_rows, na], false);
        {
            let mut rw = out.readwrite();
            let o = rw.as_slice_mut()?;
            let (inner, zeros) = (&self.inner, &self.zeros[..]);
            fn row<'a>(s: Option<&'a [f64]>, zeros: &'a [f64], k: usize, n: usize) -> &'a [f64] {
                s.map_or(zeros, |s| &s[k * n..(k + 1) * n])
            }
            // Only slices and the lock cross into the GIL-free section (all `Send`); the lock is
            // taken there, so a thread waiting for it does not hold the GIL.
            py.allow_threads(|| -> Result<(), (usize, EngineError)> {
                let mut guard = lock(inner);
                let engine = &mut *guard.engine;
                for k in 0..n_rows {
                    let mut wk = [0.0; 6];
                    if let Some(w) = w {
                        wk.copy_from_slice(&w[k * 6..k * 6 + 6]);
                    }
                    engine
                        .evaluate_forces(
                            &t[k * n..(k + 1) * n],
                            row(td, zeros, k, n),
                            row(tdd, zeros, k, n),
                            &wk,
                        )
                        .map_err(|e| (k, e))?;
                    let dst = &mut o[k * na..(k + 1) * na];
                    dst[..nc].copy_from_slice(engine.actuator_forces());
                    dst[nc..].copy_from_slice(engine.actuator_torques());
                }
                Ok(())
            })
            .map_err(|(k, e)| row_error(batch, k, e))?;
        }
        Ok(out)
    }

    /// Forward dynamics of every row: θ̈ `[rows × coordinates]`.
    #[pyo3(signature = (theta, theta_dot, actuators, wrench, batch))]
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        theta: PyReadonlyArray2<'py, f64>,
        theta_dot: Option<PyReadonlyArray2<'py, f64>>,
        actuators: PyReadonlyArray2<'py, f64>,
        wrench: Option<PyReadonlyArray2<'py, f64>>,
        batch: bool,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (n, na) = (self.zeros.len(), self.actuators());
        let n_rows = theta.shape()[0];
        check_shape("theta", Some(&theta), n_rows, n)?;
        check_shape("theta_dot", theta_dot.as_ref(), n_rows, n)?;
        check_shape("actuators", Some(&actuators), n_rows, na)?;
        check_shape("wrench", wrench.as_ref(), n_rows, 6)?;
        let (t, a) = (theta.as_slice()?, actuators.as_slice()?);
        let td = theta_dot.as_ref().map(|a| a.as_slice()).transpose()?;
        let w = wrench.as_ref().map(|a| a.as_slice()).transpose()?;
        let out = PyArray2::<f64>::zeros(py, [n_rows, n], false);
        {
            let mut rw = out.readwrite();
            let o = rw.as_slice_mut()?;
            let (inner, zeros) = (&self.inner, &self.zeros[..]);
            py.allow_threads(|| -> Result<(), (usize, EngineError)> {
                let mut guard = lock(inner);
                let engine = &mut *guard.engine;
                for k in 0..n_rows {
                    let mut wk = [0.0; 6];
                    if let Some(w) = w {
                        wk.copy_from_slice(&w[k * 6..k * 6 + 6]);
                    }
                    let tdk = td.map_or(zeros, |s| &s[k * n..(k + 1) * n]);
                    let acc = engine
                        .forward_dynamics(&t[k * n..(k + 1) * n], tdk, &a[k * na..(k + 1) * na], &wk)
                        .map_err(|e| (k, e))?;
                    o[k * n..(k + 1) * n].copy_from_slice(acc);
                }
                Ok(())
            })
            .map_err(|(k, e)| row_error(batch, k, e))?;
        }
        Ok(out)
    }

    /// Everything at one state, as `vdcgen eval --json` prints it (lists, not arrays).
    #[pyo3(signature = (theta, theta_dot=None, theta_ddot=None, wrench=None, derivatives=false, regressor=false))]
    #[allow(clippy::too_many_arguments)]
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        theta: PyReadonlyArray1<'py, f64>,
        theta_dot: Option<PyReadonlyArray1<'py, f64>>,
        theta_ddot: Option<PyReadonlyArray1<'py, f64>>,
        wrench: Option<PyReadonlyArray1<'py, f64>>,
        derivatives: bool,
        regressor: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        let s = self.one(theta, theta_dot, theta_ddot, wrench)?;
        let mut inner = lock_gil(py, &self.inner);
        let e = &mut inner.engine;
        e.evaluate(&s.theta, &s.theta_dot, &s.theta_ddot, &s.wrench).map_err(domain_error)?;
        if derivatives {
            e.evaluate_derivatives(&s.theta, &s.theta_dot, &s.theta_ddot, &s.wrench).map_err(domain_error)?;
        }
        if regressor {
            e.evaluate_regressor(&s.theta, &s.theta_dot, &s.theta_ddot, &s.wrench).map_err(domain_error)?;
        }
        let (m, e) = (&self.model, &inner.engine);
        let d = PyDict::new(py);
        d.set_item("model", &m.name)?;
        d.set_item("engine", e.name())?;
        d.set_item("cylinders", m.cylinders.iter().map(|c| c.name.as_str()).collect::<Vec<_>>())?;
        d.set_item("actuator_forces", e.actuator_forces())?;
        d.set_item("drives", m.drives.iter().map(|c| c.name.as_str()).collect::<Vec<_>>())?;
        d.set_item("actuator_torques", e.actuator_torques())?;
        d.set_item("strokes", e.strokes())?;
        d.set_item("stroke_rates", e.stroke_rates())?;
        d.set_item("base_reaction", e.base_reaction())?;
        let frames = PyDict::new(py);
        for (i, f) in m.frames.iter().enumerate() {
            let fr = PyDict::new(py);
            fr.set_item("position", e.position(i))?;
            fr.set_item("rotation", e.rotation(i))?;
            fr.set_item("velocity", e.velocity(i))?;
            fr.set_item("acceleration", e.acceleration(i))?;
            fr.set_item("force", e.force(i))?;
            frames.set_item(&f.name, fr)?;
        }
        d.set_item("frames", frames)?;
        let n = m.coordinates.len();
        if derivatives {
            d.set_item("actuators", self.actuator_names())?;
            for (key, wrt) in DERIVATIVE_KEYS {
                d.set_item(key, rows(e.derivative(wrt), n))?;
            }
            d.set_item("actuator_jacobian", rows(e.actuator_jacobian(), n))?;
            d.set_item("mass_matrix", rows(e.mass_matrix(), n))?;
            d.set_item("bias", e.bias())?;
        }
        if regressor {
            let names: Vec<String> = m
                .bodies
                .iter()
                .flat_map(|b| STANDARD_PARAMETER_NAMES.iter().map(move |k| format!("{}.{k}", b.name)))
                .collect();
            d.set_item("regressor", rows(e.regressor(), e.regressor_parameters().len()))?;
            d.set_item("regressor_parameter_names", names)?;
            d.set_item("regressor_parameters", e.regressor_parameters())?;
            d.set_item("regressor_wrench_part", e.regressor_wrench_part())?;
            let vdc: Vec<_> = e.vdc_regressor().chunks(6 * 13).map(|b| rows(b, 13)).collect();
            d.set_item("vdc_regressor", vdc)?;
            d.set_item("vdc_parameters", rows(e.vdc_parameters(), 13))?;
        }
        Ok(d)
    }

    /// The derivatives at one state as numpy arrays.
    #[pyo3(signature = (theta, theta_dot=None, theta_ddot=None, wrench=None))]
    fn derivatives<'py>(
        &self,
        py: Python<'py>,
        theta: PyReadonlyArray1<'py, f64>,
        theta_dot: Option<PyReadonlyArray1<'py, f64>>,
        theta_ddot: Option<PyReadonlyArray1<'py, f64>>,
        wrench: Option<PyReadonlyArray1<'py, f64>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let s = self.one(theta, theta_dot, theta_ddot, wrench)?;
        let mut inner = lock_gil(py, &self.inner);
        let e = &mut inner.engine;
        e.evaluate_derivatives(&s.theta, &s.theta_dot, &s.theta_ddot, &s.wrench).map_err(domain_error)?;
        let n = self.zeros.len();
        let d = PyDict::new(py);
        for (key, wrt) in DERIVATIVE_KEYS {
            d.set_item(key, matrix(py, e.derivative(wrt), n)?)?;
        }
        d.set_item("actuator_jacobian", matrix(py, e.actuator_jacobian(), n)?)?;
        d.set_item("mass_matrix", matrix(py, e.mass_matrix(), n)?)?;
        d.set_item("bias", PyArray1::from_slice(py, e.bias()))?;
        Ok(d)
    }

    /// The identification regressor at one state as numpy arrays: `a = Y π + a_wrench`.
    #[pyo3(signature = (theta, theta_dot=None, theta_ddot=None, wrench=None))]
    fn regressor<'py>(
        &self,
        py: Python<'py>,
        theta: PyReadonlyArray1<'py, f64>,
        theta_dot: Option<PyReadonlyArray1<'py, f64>>,
        theta_ddot: Option<PyReadonlyArray1<'py, f64>>,
        wrench: Option<PyReadonlyArray1<'py, f64>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let s = self.one(theta, theta_dot, theta_ddot, wrench)?;
        let mut inner = lock_gil(py, &self.inner);
        let e = &mut inner.engine;
        e.evaluate_regressor(&s.theta, &s.theta_dot, &s.theta_ddot, &s.wrench).map_err(domain_error)?;
        let d = PyDict::new(py);
        d.set_item("matrix", matrix(py, e.regressor(), e.regressor_parameters().len())?)?;
        d.set_item("parameters", PyArray1::from_slice(py, e.regressor_parameters()))?;
        d.set_item("wrench_part", PyArray1::from_slice(py, e.regressor_wrench_part()))?;
        let bodies = self.model.bodies.len();
        d.set_item("vdc", PyArray1::from_slice(py, e.vdc_regressor()).reshape([bodies, 6, 13])?)?;
        d.set_item("vdc_parameters", matrix(py, e.vdc_parameters(), 13)?)?;
        Ok(d)
    }

    /// The model summary of `vdcgen check` (without the generated code's counts) and its warnings.
    fn check<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let m = &self.model;
        let d = PyDict::new(py);
        d.set_item("model", &m.name)?;
        d.set_item("fingerprint", format!("{:#018x}", m.fingerprint))?;
        d.set_item("structures", m.structures.len())?;
        d.set_item("frames", m.frames.iter().map(|f| f.name.as_str()).collect::<Vec<_>>())?;
        d.set_item("bodies", m.bodies.iter().map(|b| b.name.as_str()).collect::<Vec<_>>())?;
        d.set_item("total_mass", m.bodies.iter().map(|b| b.mass).sum::<f64>())?;
        let coords = PyList::empty(py);
        for (c, (lo, hi)) in m.coordinates.iter().zip(m.coordinate_ranges()) {
            let x = PyDict::new(py);
            x.set_item("name", &c.name)?;
            let kind = match c.kind {
                CoordinateKind::Angle => "angle",
                CoordinateKind::Length => "length",
            };
            x.set_item("kind", kind)?;
            x.set_item("home", c.home)?;
            x.set_item("range", (lo, hi))?;
            coords.append(x)?;
        }
        d.set_item("coordinates", coords)?;
        let cyls = PyList::empty(py);
        for c in &m.cylinders {
            let x = PyDict::new(py);
            x.set_item("name", &c.name)?;
            x.set_item("bore", c.bore)?;
            x.set_item("rod", c.rod)?;
            x.set_item("stroke", c.stroke)?;
            x.set_item("piston_area", c.piston_area())?;
            x.set_item("annulus_area", c.annulus_area())?;
            cyls.append(x)?;
        }
        d.set_item("cylinders", cyls)?;
        d.set_item("drives", m.drives.iter().map(|c| c.name.as_str()).collect::<Vec<_>>())?;
        d.set_item("warnings", m.warnings.iter().map(|w| w.to_string()).collect::<Vec<_>>())?;
        Ok(d)
    }

    /// The closed loop of `vdcgen simulate` (the model file's parameters, its own engines): a
    /// dict of the CSV's columns (numpy arrays) and `"summary"` (its `--json` object).
    #[pyo3(signature = (motion, samples, smooth, duration, controller, adaptation, noise, uncertainty, damping, plant_step, seed, states))]
    #[allow(clippy::too_many_arguments)]
    fn simulate<'py>(
        &self,
        py: Python<'py>,
        motion: String,
        samples: Option<simulate::SampleArrays<'py>>,
        smooth: usize,
        duration: Option<f64>,
        controller: String,
        adaptation: bool,
        noise: bool,
        uncertainty: String,
        damping: Option<Vec<f64>>,
        plant_step: Option<f64>,
        seed: Option<u64>,
        states: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        let request = simulate::Request {
            motion,
            samples,
            smooth,
            duration,
            controller,
            adaptation,
            noise,
            uncertainty,
            damping,
            plant_step,
            seed,
            states,
        };
        simulate::run(py, &self.model, &request)
    }

    /// The VDC controller of this model in `mode` (`"joint"` or `"cartesian"`), of this engine's kind.
    #[pyo3(signature = (mode="joint"))]
    fn controller(&self, py: Python<'_>, mode: &str) -> PyResult<_Controller> {
        let mode = match mode {
            "joint" => Mode::Joint,
            "cartesian" => Mode::Cartesian,
            other => {
                return Err(PyValueError::new_err(format!(
                    "mode `{other}`: expected \"joint\" or \"cartesian\""
                )))
            }
        };
        let generated = lock_gil(py, &self.inner).engine.name() == "generated";
        let engine: Box<dyn ControlEngine + Send + Sync> = if generated {
            Box::new(GeneratedControlEngine::for_model(&self.model, mode).map_err(domain_error)?)
        } else {
            Box::new(GenericControlEngine::new(&self.model, mode))
        };
        let layout = ControlLayout::new(&self.model, mode);
        let config = layout.config_values(&self.model);
        Ok(_Controller {
            layout,
            model: self.model.clone(),
            inner: Mutex::new(ControllerInner { config, engine }),
        })
    }
}

/// A VDC controller: flat measurement and reference in, the command out. `frozen`, its state
/// behind a [`Mutex`] as [`_Engine`]'s: threads sharing one controller take turns.
#[pyclass(module = "vdcgen._native", frozen)]
struct _Controller {
    model: Model,
    layout: ControlLayout,
    inner: Mutex<ControllerInner>,
}

/// The mutable part of a [`_Controller`].
struct ControllerInner {
    /// The configuration in force ([`Group::Config`] order; the model's until `configure`).
    config: Vec<f64>,
    engine: Box<dyn ControlEngine + Send + Sync>,
}

fn group(name: &str) -> PyResult<Group> {
    Ok(match name {
        "config" => Group::Config,
        "state" => Group::State,
        "measurement" => Group::Measurement,
        "reference" => Group::Reference,
        "command" => Group::Command,
        other => return Err(PyValueError::new_err(format!("no group `{other}`"))),
    })
}

#[pymethods]
impl _Controller {
    /// The slots of a group (`"measurement"`, `"reference"`, `"command"`, `"state"`, `"config"`):
    /// `[(name, offset, length)]`.
    fn slots(&self, group_name: &str) -> PyResult<Vec<(&'static str, usize, usize)>> {
        Ok(self.layout.slots(group(group_name)?).map(|s| (s.name, s.offset, s.len())).collect())
    }

    /// The number of values of a group.
    fn size(&self, group_name: &str) -> PyResult<usize> {
        Ok(self.layout.len(group(group_name)?))
    }

    /// A measurement of the manipulator resting at `theta` (pressures balancing gravity).
    fn resting_measurement<'py>(
        &self,
        py: Python<'py>,
        theta: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let t = theta.as_slice()?;
        if t.len() != self.model.coordinates.len() {
            return Err(ShapeError::new_err(format!(
                "theta has {} values, expected {}",
                t.len(),
                self.model.coordinates.len()
            )));
        }
        let m = vdcgen::engine::control::resting_measurement(&self.model, &self.layout, t);
        Ok(PyArray1::from_vec(py, m))
    }

    /// One tick: the command; on an error (a `DomainError`) the state is unchanged.
    fn step<'py>(
        &self,
        py: Python<'py>,
        measurement: PyReadonlyArray1<'py, f64>,
        reference: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let mut inner = lock_gil(py, &self.inner);
        let c = inner.engine.step(measurement.as_slice()?, reference.as_slice()?).map_err(domain_error)?;
        Ok(PyArray1::from_slice(py, c))
    }

    /// The controller state after the last successful tick.
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, lock_gil(py, &self.inner).engine.state())
    }

    /// Back to a fresh controller.
    fn reset(&self, py: Python<'_>) {
        lock_gil(py, &self.inner).engine.reset();
    }

    /// The configuration in force: slot name → value (a float, or an array of the slot's shape).
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let inner = lock_gil(py, &self.inner);
        for s in self.layout.slots(Group::Config) {
            let v = &inner.config[s.range()];
            if s.dims.is_empty() {
                d.set_item(s.name, v[0])?;
            } else {
                d.set_item(s.name, PyArray1::from_slice(py, v).reshape(s.dims.clone())?)?;
            }
        }
        Ok(d)
    }

    /// Replaces the named slots (name → flat float64 array: all the slot's values, or one for
    /// all), checks the whole configuration, and resets the controller to it. On an error (a
    /// `ConfigError`) nothing changes.
    fn configure(&self, values: &Bound<'_, PyDict>) -> PyResult<()> {
        let py = values.py();
        let mut inner = lock_gil(py, &self.inner);
        let mut next = inner.config.clone();
        for (k, v) in values.iter() {
            let name: String = k.extract()?;
            let v: PyReadonlyArray1<'_, f64> = v.extract()?;
            config::put(&self.layout, &mut next, &name, v.as_slice()?).map_err(ConfigError::new_err)?;
        }
        vdcgen::control_config::validate(&self.layout, &next)
            .map_err(|e| ConfigError::new_err(e.to_string()))?;
        inner.engine.set_config(&next).map_err(|e| ConfigError::new_err(e.to_string()))?;
        inner.config = next;
        Ok(())
    }
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<_Engine>()?;
    m.add_class::<_Controller>()?;
    m.add_function(wrap_pyfunction!(sweep::_sweep, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::_sweep_run, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::_sweep_size, m)?)?;
    m.add("ModelError", m.py().get_type::<ModelError>())?;
    m.add("DomainError", m.py().get_type::<DomainError>())?;
    m.add("ConfigError", m.py().get_type::<ConfigError>())?;
    m.add("ShapeError", m.py().get_type::<ShapeError>())?;
    Ok(())
}
