//! Test support: an independent world-frame rigid-body formulation of a vdcgen model
//! ([`world`]), the time-jet arithmetic it differentiates with ([`jet`]) and an allocation
//! counter ([`alloc`]); the random states come from vdcgen's one generator,
//! `vdcgen::sampling::Rng`. `models.rs` (beside this module) wraps the generated code of every
//! test model in engines.
//!
//! Nothing here calls `vdcgen_codegen::vdc`, `vdcgen_codegen::spatial` or `Mechanism`: only the
//! resolved [`Model`] data is read, so an error in the recursion cannot be mirrored here.

pub mod alloc;
pub mod inertia;
pub mod jet;
pub mod world;

use vdcgen_codegen::model::Model;

/// The default model (the IHA manipulator) at the workspace root.
pub fn default_model() -> Model {
    Model::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/model.yaml")).expect("model.yaml loads")
}

/// Name of the default model in [`all_models`].
pub const DEFAULT_MODEL: &str = "model.yaml";

/// A model the tests run on, with a short name for messages.
#[derive(Debug, Clone)]
pub struct NamedModel {
    /// [`DEFAULT_MODEL`], or the file stem of a test model (`one_structure`, …).
    pub name: String,
    /// The resolved model.
    pub model: Model,
}

impl NamedModel {
    /// Whether this is the default model.
    pub fn is_default(&self) -> bool {
        self.name == DEFAULT_MODEL
    }
}

/// The test models: every `tests/models/*.yaml`, found at run time and sorted by file name,
/// so a model added there is picked up without touching the tests. At least three must exist.
pub fn test_models() -> Vec<NamedModel> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/models");
    let mut paths: Vec<std::path::PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("cannot list {}: {e}", dir.display()))
        .map(|entry| entry.unwrap_or_else(|e| panic!("cannot list {}: {e}", dir.display())).path())
        .filter(|p| p.is_file() && p.extension().is_some_and(|x| x == "yaml"))
        .collect();
    paths.sort();
    assert!(paths.len() >= 3, "expected at least 3 test models in {}, found {paths:?}", dir.display());
    paths
        .iter()
        .map(|p| NamedModel {
            name: p.file_stem().expect("a file name").to_string_lossy().into_owned(),
            model: Model::from_path(p).unwrap_or_else(|e| panic!("{} does not load: {e}", p.display())),
        })
        .collect()
}

/// The default model followed by every test model ([`test_models`]).
pub fn all_models() -> Vec<NamedModel> {
    let mut out = vec![NamedModel { name: DEFAULT_MODEL.to_string(), model: default_model() }];
    out.extend(test_models());
    out
}

/// Default range of a drive coordinate without a declared `range`, rad: one turn about zero.
pub const DRIVE_RANGE: (f64, f64) = (-std::f64::consts::PI, std::f64::consts::PI);

/// The range of every coordinate the tests sample: [`Model::coordinate_ranges`] for the
/// structures' coordinates; for a drive's coordinate its declared `range`, or [`DRIVE_RANGE`].
///
/// Drives are taken from the model's coordinates directly because `coordinate_ranges` visits
/// structures only: it reports `(0, 0)` for a drive's coordinate, declared range or not, and
/// random states drawn from it would hold every drive at zero.
pub fn coordinate_ranges(model: &Model) -> Vec<(f64, f64)> {
    let mut out = model.coordinate_ranges();
    for d in &model.drives {
        out[d.coordinate] = model.coordinates[d.coordinate].range.unwrap_or(DRIVE_RANGE);
    }
    out
}

/// [`coordinate_ranges`] shrunk by `fraction` of its width at each end, so random states keep
/// off the stroke end stops (where the evaluator's domain check sits).
pub fn shrunk_ranges(model: &Model, fraction: f64) -> Vec<(f64, f64)> {
    coordinate_ranges(model)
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
