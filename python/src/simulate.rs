//! `Model.simulate`: the closed loop of the root crate ([`closed_loop::run`]) with
//! the options of `vdcgen simulate`, its rows returned as numpy columns named like the CSV's.
//!
//! The options are built from [`LoopOptions::published`] with only the fields the caller names
//! set (as the CLI does), and the column names come from [`closed_loop::columns`], so a field
//! or a column the library gains appears here without a change.

use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use vdcgen::codegen::model::Model;
use vdcgen::reference::CartesianPath;
use vdcgen::simulate::closed_loop::{self, ControllerKind, LoopOptions, Motion, Summary, Uncertainty};
use vdcgen::trajectory::{Derivatives, Sampled};

use crate::DomainError;

/// A sampled joint motion from Python: times `[samples]`, θ, θ̇, θ̈ `[samples × coordinates]`.
pub type SampleArrays<'py> = (
    PyReadonlyArray1<'py, f64>,
    PyReadonlyArray2<'py, f64>,
    PyReadonlyArray2<'py, f64>,
    PyReadonlyArray2<'py, f64>,
);

/// The keyword arguments of `Model.simulate`, as the binding receives them.
pub struct Request<'py> {
    /// `"joint"`, `"cartesian"`, a CSV file of a joint motion, or `"samples"` with `samples`.
    pub motion: String,
    /// The sampled motion when `motion == "samples"`.
    pub samples: Option<SampleArrays<'py>>,
    /// Samples in the smoothing window of a CSV motion without some derivatives.
    pub smooth: usize,
    /// Simulated time, s (`None`: the motion's own, as the CLI's default).
    pub duration: Option<f64>,
    /// `"vdc"`, `"feedforward"` or `"none"`.
    pub controller: String,
    /// Adaptation on.
    pub adaptation: bool,
    /// Published sensor noise.
    pub noise: bool,
    /// `"published"` or `"none"`.
    pub uncertainty: String,
    /// The joint damping of `vdcgen simulate --damping`, the model file's `joint_damping:`
    /// (`Some(empty)`; passive triangle joints included), explicit values per coordinate (their
    /// joints only), or none.
    pub damping: Option<Vec<f64>>,
    /// Plant step, s.
    pub plant_step: Option<f64>,
    /// Noise seed.
    pub seed: Option<u64>,
    /// Also return the controller's state after every tick.
    pub states: bool,
}

fn usage(msg: impl Into<String>) -> PyErr {
    PyValueError::new_err(msg.into())
}

/// The rows of a `[samples × n]` array as vectors.
fn rows_of(a: &PyReadonlyArray2<'_, f64>, what: &str, samples: usize, n: usize) -> PyResult<Vec<Vec<f64>>> {
    if a.shape() != [samples, n] {
        return Err(usage(format!("motion {what} has shape {:?}, expected ({samples}, {n})", a.shape())));
    }
    Ok(a.as_slice()?.chunks(n.max(1)).map(<[f64]>::to_vec).collect())
}

/// The motion of a request.
fn motion(model: &Model, r: &Request<'_>) -> PyResult<Motion> {
    let n = model.coordinates.len();
    Ok(match (r.motion.as_str(), &r.samples) {
        ("joint", None) => Motion::Joint,
        ("cartesian", None) => Motion::Cartesian,
        ("samples", Some((t, th, td, tdd))) => {
            let time = t.as_slice()?.to_vec();
            if time.is_empty()
                || time.windows(2).any(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
                || time.iter().any(|x| !x.is_finite())
            {
                return Err(usage("motion times must be finite and increasing (at least one sample)"));
            }
            let k = time.len();
            Motion::Samples(Sampled {
                time,
                theta: rows_of(th, "theta", k, n)?,
                theta_dot: rows_of(td, "theta_dot", k, n)?,
                theta_ddot: rows_of(tdd, "theta_ddot", k, n)?,
                derivatives: Derivatives::Given,
            })
        }
        (file, None) => {
            let path = std::path::Path::new(file);
            if !path.exists() {
                return Err(usage(format!(
                    "motion {file}: expected \"joint\", \"cartesian\", a CSV file or arrays (no file {file})"
                )));
            }
            if r.smooth < 3 || r.smooth.is_multiple_of(2) {
                return Err(usage("smooth must be an odd number of samples, at least 3"));
            }
            let options = vdcgen::trajectory::ReadOptions::window(r.smooth);
            // The bounded read every binding uses (a FIFO or /dev/zero is refused past the limit).
            Motion::Samples(
                vdcgen::trajectory::read_csv_file(path, model, &options).map_err(|e| usage(e.to_string()))?,
            )
        }
        (other, Some(_)) => return Err(usage(format!("motion `{other}` with sample arrays"))),
    })
}

/// The loop options of a request: [`LoopOptions::published`] and what the request changes
/// (the defaults of `vdcgen simulate`).
pub fn options(model: &Model, r: &Request<'_>) -> PyResult<LoopOptions> {
    let mut o = LoopOptions::published(model, motion(model, r)?);
    o.duration = match r.duration {
        Some(d) if d > 0.0 && d.is_finite() => d,
        Some(d) => return Err(usage(format!("duration {d}: expected a positive number of seconds"))),
        None => match &o.motion {
            Motion::Cartesian => CartesianPath::of_model(model).ok().flatten().map_or(30.0, |p| p.duration()),
            Motion::Samples(m) => m.time.last().copied().unwrap_or(0.0).max(model.controller.sample_time),
            Motion::Joint => 30.0,
        },
    };
    o.controller = match r.controller.as_str() {
        "vdc" => ControllerKind::Vdc,
        "feedforward" => ControllerKind::Feedforward,
        "none" => ControllerKind::None,
        other => {
            return Err(usage(format!("controller `{other}`: expected \"vdc\", \"feedforward\" or \"none\"")))
        }
    };
    o.adaptation = r.adaptation;
    o.noise = r.noise;
    o.uncertainty = match r.uncertainty.as_str() {
        "published" => Uncertainty::Published,
        "none" => Uncertainty::None,
        other => return Err(usage(format!("uncertainty `{other}`: expected \"published\" or \"none\""))),
    };
    let n = model.coordinates.len();
    match &r.damping {
        None => {}
        Some(d) if d.is_empty() => o.plant.model_damping(model).map_err(|e| usage(e.to_string()))?,
        Some(d) if d.len() == n && d.iter().all(|c| c.is_finite() && *c >= 0.0) => {
            o.plant.damping = d.clone()
        }
        Some(d) => {
            return Err(usage(format!(
                "damping has {} values, expected {n} finite non-negative ones (N·m·s/rad or N·s/m)",
                d.len()
            )))
        }
    }
    if let Some(h) = r.plant_step {
        o.plant_step = h;
    }
    if let Some(s) = r.seed {
        o.seed = s;
    }
    // The duration and plant step, before anything runs: a plant configuration error.
    let ticks = closed_loop::check(model, &o).map_err(|e| crate::ConfigError::new_err(e.to_string()))?;
    let width = closed_loop::columns(model, o.noise).len();
    if ticks.saturating_mul(width) > MAX_VALUES {
        return Err(crate::ConfigError::new_err(format!(
            "duration {} s is {ticks} ticks of {width} columns, more than the {MAX_VALUES:.0e} values a simulation \
             returned to Python may hold (they are kept in memory): shorten the duration, or run `vdcgen simulate -o`, \
             which streams its CSV",
            o.duration
        )));
    }
    Ok(o)
}

/// Most values a simulation returns to Python (every tick's columns are kept): 10⁸, 800 MB,
/// about 22 minutes simulated at 1 kHz with the default model's 75 columns.
const MAX_VALUES: usize = 100_000_000;

/// The summary as `vdcgen simulate --json` prints it (per-coordinate errors keyed by name,
/// `None` for NaN), and the tick count.
fn summary<'py>(py: Python<'py>, model: &Model, motion: &str, s: &Summary) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let per = |v: &[f64]| -> PyResult<Bound<'py, PyDict>> {
        let m = PyDict::new(py);
        for (c, &e) in model.coordinates.iter().zip(v) {
            m.set_item(&c.name, e.is_finite().then_some(e))?;
        }
        Ok(m)
    };
    d.set_item("model", &model.name)?;
    d.set_item("motion", motion)?;
    d.set_item("duration_s", s.duration)?;
    d.set_item("tcp_error_rms_mm", s.tcp_error_rms_mm)?;
    d.set_item("tcp_error_max_mm", s.tcp_error_max_mm)?;
    d.set_item("coordinate_error_rms", per(&s.coordinate_error_rms)?)?;
    d.set_item("coordinate_error_max", per(&s.coordinate_error_max)?)?;
    d.set_item("valve_saturated_fraction", s.valve_saturated_fraction)?;
    d.set_item("estimates_within_bounds", s.estimates_within_bounds)?;
    d.set_item("power_balance_error", s.power_balance_error)?;
    d.set_item("real_time_factor", s.real_time_factor)?;
    d.set_item("ticks", s.ticks)?;
    Ok(d)
}

/// The rows so far as a dict of columns (and the controller states when kept).
fn columns<'py>(
    py: Python<'py>,
    names: &[String],
    data: &[f64],
    states: Option<(&[f64], usize)>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let w = names.len().max(1);
    let ticks = data.len() / w;
    for (j, name) in names.iter().enumerate() {
        let col: Vec<f64> = (0..ticks).map(|k| data[k * w + j]).collect();
        d.set_item(name, PyArray1::from_vec(py, col))?;
    }
    if let Some((s, len)) = states {
        let rows = s.len().checked_div(len).unwrap_or(ticks);
        d.set_item("controller_state", PyArray1::from_slice(py, s).reshape([rows, len])?)?;
    }
    Ok(d)
}

/// Runs the closed loop of `model` for a request with the GIL released; the columns and
/// `"summary"`, or a `DomainError` with the rows so far as its `partial` attribute.
pub fn run<'py>(py: Python<'py>, model: &Model, r: &Request<'_>) -> PyResult<Bound<'py, PyDict>> {
    let o = options(model, r)?;
    let names = closed_loop::columns(model, o.noise);
    let ticks = (o.duration / model.controller.sample_time).round().max(1.0) as usize;
    let mut data = Vec::with_capacity(ticks.saturating_mul(names.len()));
    let (mut states, mut state_len) = (Vec::new(), 0);
    let keep = r.states;
    let result = py.allow_threads(|| {
        let mut sink = |row: &[f64], state: &[f64]| -> std::io::Result<()> {
            data.extend_from_slice(row);
            if keep {
                state_len = state.len();
                states.extend_from_slice(state);
            }
            Ok(())
        };
        // The message is all Python gets of an error: keep the closure's result small.
        closed_loop::run(model, &o, &mut sink).map_err(|e| e.to_string())
    });
    let kept = keep.then_some((&states[..], state_len));
    match result {
        Ok(s) => {
            let d = columns(py, &names, &data, kept)?;
            d.set_item("summary", summary(py, model, &r.motion, &s)?)?;
            Ok(d)
        }
        Err(e) => {
            let err = DomainError::new_err(e);
            err.value(py).setattr("partial", columns(py, &names, &data, kept)?)?;
            Err(err)
        }
    }
}
