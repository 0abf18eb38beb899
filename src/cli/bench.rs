//! `vdcgen bench`: both engines, one process, the same pseudo-random states.

use super::{default_model, load, Failure};
use serde_json::json;
use std::hint::black_box;
use std::path::PathBuf;
use std::time::Instant;
use vdcgen::engine::{Engine, GeneratedEngine, GenericEngine};
use vdcgen::sampling::{self, Spread};

/// Arguments of `vdcgen bench`.
#[derive(clap::Args)]
pub struct Args {
    /// Model file.
    #[arg(long, default_value_os_t = default_model())]
    model: PathBuf,
    /// States per batch.
    #[arg(long, default_value_t = 1000)]
    states: usize,
    /// Timed batches (the median is reported).
    #[arg(long, default_value_t = 31)]
    batches: usize,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
}

/// Median ns per evaluation over `batches` passes through `states`.
fn time(
    e: &mut dyn Engine,
    states: &[sampling::State],
    batches: usize,
    forces_only: bool,
) -> Result<f64, Failure> {
    let mut per = Vec::with_capacity(batches);
    for b in 0..=batches {
        let start = Instant::now();
        for (t, td, tdd, w) in states {
            let r = if forces_only { e.evaluate_forces(t, td, tdd, w) } else { e.evaluate(t, td, tdd, w) };
            r.map_err(|err| Failure::Domain(err.to_string()))?;
            black_box(e.actuator_forces());
        }
        // The first pass warms caches and branch predictors; it is not counted.
        if b > 0 {
            per.push(start.elapsed().as_nanos() as f64 / states.len() as f64);
        }
    }
    per.sort_by(f64::total_cmp);
    Ok(per[per.len() / 2])
}

/// Runs `vdcgen bench`.
pub fn run(a: Args) -> Result<(), Failure> {
    let model = load(&a.model)?;
    if a.states == 0 || a.batches == 0 {
        return Err(Failure::usage("--states and --batches must be at least 1"));
    }
    let states = sampling::states(&model, a.states, 0x5eed, Spread::default());
    let mut generic = GenericEngine::new(model.clone());
    let generic_ns = time(&mut generic, &states, a.batches, false)?;
    let generated = GeneratedEngine::for_model(&model).ok();
    let (gen_all, gen_forces) = match generated {
        Some(mut g) => {
            (Some(time(&mut g, &states, a.batches, false)?), Some(time(&mut g, &states, a.batches, true)?))
        }
        None => (None, None),
    };
    if a.json {
        outln!(
            "{}",
            json!({
                "model": model.name,
                "states": a.states,
                "batches": a.batches,
                "generic_ns_per_eval": generic_ns,
                "generated_ns_per_eval": gen_all,
                "generated_forces_ns_per_eval": gen_forces,
                "speedup": gen_all.map(|g| generic_ns / g),
            })
        );
        return Ok(());
    }
    outln!("model `{}`: {} states per batch, median of {} batches", model.name, a.states, a.batches);
    outln!("  generic evaluator (everything):   {generic_ns:>9.1} ns/eval");
    match (gen_all, gen_forces) {
        (Some(all), Some(forces)) => {
            outln!(
                "  generated, everything (evaluate): {all:>9.1} ns/eval   {:.1}× faster",
                generic_ns / all
            );
            outln!(
                "  generated, cylinder forces only:  {forces:>9.1} ns/eval   {:.1}× faster",
                generic_ns / forces
            );
        }
        _ => {
            outln!("  generated: not built from this model (rebuild with VDCGEN_MODEL={})", a.model.display())
        }
    }
    Ok(())
}
