//! Times the plant: 30 s of simulated time with the published plant of the
//! default model, the generated engine's forward dynamics, RK4 at `--step` (default 1e-3 s),
//! the valves driven open loop by slow sines (there is no controller in this measurement).
//! Prints wall time, the real-time factor and ns per plant step (4 right-hand sides each).
//!
//! `cargo run --release --example simulate_bench -- [--step S] [--generic]`

use std::time::Instant;
use vdcgen::codegen::model::Model;
use vdcgen::engine::{Engine, GeneratedEngine, GenericEngine};
use vdcgen::simulate::{Plant, PlantOptions, Simulator};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let step = args
        .iter()
        .position(|a| a == "--step")
        .and_then(|i| args.get(i + 1))
        .map_or(1e-3, |s| s.parse().expect("--step takes seconds"));
    let model = Model::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/model.yaml")).expect("model.yaml");
    let engine: Box<dyn Engine> = if args.iter().any(|a| a == "--generic") {
        Box::new(GenericEngine::new(model.clone()))
    } else {
        Box::new(GeneratedEngine::for_model(&model).expect("compiled model"))
    };
    let mut plant = Plant::new(&model, engine, PlantOptions::published(&model)).expect("plant");
    let home = model.home();
    let (pa, pb) = plant.rest_pressures(&home).expect("home");
    let x0 = plant.initial_state(&home, &pa, &pb).expect("state");
    let mut sim = Simulator::new(plant, x0, step).expect("step");
    let (duration, t) = (30.0, model.controller.sample_time);
    let ticks = (duration / t).round() as usize;
    let start = Instant::now();
    for k in 0..ticks {
        let s = (std::f64::consts::TAU * 0.2 * k as f64 * t).sin();
        sim.tick(&[0.05 * s, -0.05 * s, 0.03 * s], &[]).expect("inside the domain");
    }
    let wall = start.elapsed().as_secs_f64();
    let steps = ticks as f64 * (t / sim.step_size()).round();
    println!(
        "{} s simulated in {wall:.3} s: real-time factor {:.0}, {:.0} ns per plant step ({} steps of {} s)",
        duration,
        duration / wall,
        wall / steps * 1e9,
        steps,
        sim.step_size()
    );
    let theta = &sim.state()[sim.plant().layout().theta()];
    println!("final θ {theta:?}");
}
