//! The plant and its integrator against formulations that share no
//! code with them: the engine's strokes (the plant has its own closed-form stroke map), the
//! closed-form energies of the mechanism and of the compressed oil, the linear hydraulic
//! spring's frequency `√(β (Aa²/Va + Ab²/Vb)/m_eff)`, and halving the plant step.

use vdcgen::codegen::model::Model;
use vdcgen::engine::{Engine, GeneratedEngine, GenericEngine};
use vdcgen::simulate::{
    mechanical_energy, EndStops, Plant, PlantError, PlantOptions, PressureLimit, Simulator, Work,
};

mod output;
mod pairs;
mod payload;
mod plant;
mod snapshot;
mod tracking;

fn model() -> Model {
    Model::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/model.yaml")).unwrap()
}

fn engine(model: &Model) -> Box<dyn Engine> {
    Box::new(GeneratedEngine::for_model(model).unwrap())
}

/// The passive plant: valves closed, no friction, no damping (end stops on, never reached:
/// checked by the strokes staying inside).
fn passive(model: &Model) -> PlantOptions {
    PlantOptions { friction: false, ..PlantOptions::published(model) }
}

/// 200 states `(θ, θ̇)` spread uniformly over the coordinate ranges, rates in ±0.5 (drawn from
/// `seed`).
fn random_states(model: &Model, seed: u64) -> Vec<(Vec<f64>, Vec<f64>)> {
    let ranges = model.coordinate_ranges();
    let mut rng = vdcgen::sampling::Rng::new(seed);
    let mut uniform = |lo: f64, hi: f64| rng.range(lo, hi);
    (0..200)
        .map(|_| {
            let theta: Vec<f64> = ranges.iter().map(|&(lo, hi)| uniform(lo, hi)).collect();
            let rates: Vec<f64> = theta.iter().map(|_| uniform(-0.5, 0.5)).collect();
            (theta, rates)
        })
        .collect()
}

use vdcgen::simulate::closed_loop::{self, ControllerKind, LoopOptions, Motion, Uncertainty};

/// Runs the closed loop and keeps every row.
fn closed(options: &LoopOptions) -> (Result<closed_loop::Summary, closed_loop::LoopError>, Vec<Vec<f64>>) {
    let model = model();
    let mut rows = Vec::new();
    let result = closed_loop::run(&model, options, &mut |r, _| {
        rows.push(r.to_vec());
        Ok(())
    });
    (result, rows)
}
