//! Test support: an independent world-frame rigid-body formulation of a vdcgen model
//! ([`world`]), the time-jet arithmetic it differentiates with ([`jet`]), and a deterministic
//! random generator ([`rng`]).
//!
//! Nothing here calls `vdcgen_codegen::vdc`, `vdcgen_codegen::spatial` or `Mechanism`: only the
//! resolved [`Model`] data is read, so an error in the recursion cannot be mirrored here.

// Each integration-test crate that declares `mod common;` uses its own subset of these helpers.
#![allow(dead_code)]

pub mod jet;
pub mod rng;
pub mod world;

use vdcgen_codegen::model::Model;

/// The default model (the IHA manipulator) at the workspace root.
pub fn default_model() -> Model {
    Model::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/model.yaml")).expect("model.yaml loads")
}

/// [`Model::coordinate_ranges`] shrunk by `fraction` of its width at each end, so random states
/// keep off the stroke end stops (where the evaluator's domain check sits).
pub fn shrunk_ranges(model: &Model, fraction: f64) -> Vec<(f64, f64)> {
    model
        .coordinate_ranges()
        .into_iter()
        .map(|(lo, hi)| {
            let w = hi - lo;
            (lo + fraction * w, hi - fraction * w)
        })
        .collect()
}

/// `|a − b| / max(|b|, floor)`: the relative disagreement with a floor for values near zero.
pub fn rel_err(a: f64, b: f64, floor: f64) -> f64 {
    (a - b).abs() / b.abs().max(floor)
}

/// Vector version of [`rel_err`] on the Euclidean norm.
pub fn rel_err_vec(a: &nalgebra::Vector3<f64>, b: &nalgebra::Vector3<f64>, floor: f64) -> f64 {
    (a - b).norm() / b.norm().max(floor)
}
