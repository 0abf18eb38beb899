//! `vdcgen bench`: both engines, one process, the same pseudo-random states.

use super::Failure;
use serde_json::json;
use std::hint::black_box;
use std::time::Instant;
use vdcgen::codegen::control::layout::{Group, Mode};
use vdcgen::codegen::eval::control::GenericController;
use vdcgen::engine::control::Exercise;
use vdcgen::engine::{Engine, GeneratedEngine, GenericEngine};
use vdcgen::sampling::{self, Spread};

/// Arguments of `vdcgen bench`.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    model: super::args::ModelArg,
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

/// What one timed call evaluates.
#[derive(Clone, Copy)]
enum Work {
    /// `evaluate`: everything.
    Everything,
    /// `evaluate_forces`.
    Forces,
    /// `evaluate_derivatives`: the three derivative matrices, `J`, `M`, `h`.
    Derivatives,
    /// `forward_dynamics`, with the forces of the state as inputs.
    Forward,
}

/// Median ns per call over `batches` passes through `states` (`actuators[k]`: the actuator
/// outputs of state `k`, the inputs of forward dynamics).
fn time(
    e: &mut dyn Engine,
    states: &[sampling::State],
    actuators: &[Vec<f64>],
    batches: usize,
    work: Work,
) -> Result<f64, Failure> {
    let mut per = Vec::with_capacity(batches);
    let fail = |err: vdcgen::engine::EngineError| Failure::Domain(err.to_string());
    for b in 0..=batches {
        let start = Instant::now();
        for ((t, td, tdd, w), a) in states.iter().zip(actuators) {
            match work {
                Work::Everything => e.evaluate(t, td, tdd, w).map_err(fail)?,
                Work::Forces => e.evaluate_forces(t, td, tdd, w).map_err(fail)?,
                Work::Derivatives => e.evaluate_derivatives(t, td, tdd, w).map_err(fail)?,
                Work::Forward => {
                    black_box(e.forward_dynamics(t, td, a, w).map_err(fail)?);
                }
            }
            black_box(e.actuator_forces());
            black_box(e.mass_matrix());
        }
        // The first pass warms caches and branch predictors; it is not counted.
        if b > 0 {
            per.push(start.elapsed().as_nanos() as f64 / states.len() as f64);
        }
    }
    per.sort_by(f64::total_cmp);
    Ok(per[per.len() / 2])
}

/// One controller tick's inputs: the flat measurement and reference.
type Tick = (Vec<f64>, Vec<f64>);

/// `count` ticks of the joint-mode exercise of `model` ([`Exercise`]: a moving reference,
/// noisy measurement, rates measured): every body adapting, every actuator controlled, as the
/// model's configuration has it.
fn control_ticks(model: &vdcgen::codegen::model::Model, count: usize) -> Vec<Tick> {
    let mut exercise = Exercise::new(model, Mode::Joint, true, 0x5eed);
    let l = exercise.layout();
    let (nm, nr) = (l.len(Group::Measurement), l.len(Group::Reference));
    (0..count)
        .map(|k| {
            let (mut m, mut r) = (vec![0.0; nm], vec![0.0; nr]);
            exercise.tick(k, &mut m, &mut r);
            (m, r)
        })
        .collect()
}

/// Median ns per tick over `batches` passes of `tick` through `count` ticks (the first pass
/// warms up and is not counted).
fn time_ticks(count: usize, batches: usize, mut tick: impl FnMut(usize)) -> f64 {
    let mut per = Vec::with_capacity(batches);
    for b in 0..=batches {
        let start = Instant::now();
        for k in 0..count {
            tick(k);
        }
        if b > 0 {
            per.push(start.elapsed().as_nanos() as f64 / count as f64);
        }
    }
    per.sort_by(f64::total_cmp);
    per[per.len() / 2]
}

/// The generic and (when built from this model) the generated controller's ns per tick.
fn time_control(model: &vdcgen::codegen::model::Model, count: usize, batches: usize) -> (f64, Option<f64>) {
    let ticks = control_ticks(model, count);
    let mut generic = GenericController::new(model, Mode::Joint);
    let generic_ns = time_ticks(count, batches, |k| {
        let (m, r) = &ticks[k];
        let _ = black_box(generic.step(black_box(m), black_box(r)).map(|c| c[0]));
    });
    if model.fingerprint != vdcgen::generated::MODEL_FINGERPRINT {
        return (generic_ns, None);
    }
    use vdcgen::generated as g;
    let inputs: Vec<(g::Measurement, g::Reference)> = ticks
        .iter()
        .filter_map(|(m, r)| {
            let m = g::Measurement::from_raw(&g::RawMeasurement::from_flat(m.as_slice().try_into().ok()?));
            Some((m, g::JointReference::from_flat(r.as_slice().try_into().ok()?).into()))
        })
        .collect();
    let mut controller = g::Controller::new(&g::ControllerConfig::default());
    let generated_ns = time_ticks(inputs.len(), batches, |k| {
        let (m, r) = &inputs[k];
        let _ = black_box(controller.step(black_box(m), black_box(r)));
    });
    (generic_ns, Some(generated_ns))
}

/// Runs `vdcgen bench`.
pub fn run(a: Args) -> Result<(), Failure> {
    let loaded = a.model.load()?;
    let model = loaded.model;
    if a.states == 0 || a.batches == 0 {
        return Err(Failure::usage("--states and --batches must be at least 1"));
    }
    let states = sampling::states(&model, a.states, 0x5eed, Spread::default());
    let mut generic = GenericEngine::new(model.clone());
    let mut actuators = Vec::with_capacity(states.len());
    for (t, td, tdd, w) in &states {
        generic.evaluate(t, td, tdd, w).map_err(|err| Failure::Domain(err.to_string()))?;
        actuators.push(generic.actuator_forces().iter().chain(generic.actuator_torques()).copied().collect());
    }
    let run = |e: &mut dyn Engine, work| time(e, &states, &actuators, a.batches, work);
    let generic_ns = run(&mut generic, Work::Everything)?;
    let generic_derivatives = run(&mut generic, Work::Derivatives)?;
    let generic_forward = run(&mut generic, Work::Forward)?;
    let generated = match GeneratedEngine::for_model(&model).ok() {
        Some(mut g) => Some([
            run(&mut g, Work::Everything)?,
            run(&mut g, Work::Forces)?,
            run(&mut g, Work::Derivatives)?,
            run(&mut g, Work::Forward)?,
        ]),
        None => None,
    };
    let (generic_control, generated_control) = time_control(&model, a.states, a.batches);
    let pick = |k: usize| generated.map(|g| g[k]);
    let (gen_all, gen_forces, gen_derivatives, gen_forward) = (pick(0), pick(1), pick(2), pick(3));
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
                "generic_derivatives_ns_per_eval": generic_derivatives,
                "generated_derivatives_ns_per_eval": gen_derivatives,
                "generic_forward_ns_per_eval": generic_forward,
                "generated_forward_ns_per_eval": gen_forward,
                "generic_control_ns_per_tick": generic_control,
                "generated_control_ns_per_tick": generated_control,
            })
        );
        return Ok(());
    }
    outln!("model `{}`: {} states per batch, median of {} batches", model.name, a.states, a.batches);
    outln!("  generic evaluator (everything):   {generic_ns:>9.1} ns/eval");
    outln!("  generic derivatives:              {generic_derivatives:>9.1} ns/eval");
    outln!("  generic forward dynamics:         {generic_forward:>9.1} ns/eval");
    outln!("  generic controller (joint mode):  {generic_control:>9.1} ns/tick");
    if let Some(g) = generated_control {
        outln!("  generated controller:             {g:>9.1} ns/tick   {:.1}× faster", generic_control / g);
    }
    match (gen_all, gen_forces, gen_derivatives, gen_forward) {
        (Some(all), Some(forces), Some(derivatives), Some(forward)) => {
            outln!(
                "  generated, everything (evaluate): {all:>9.1} ns/eval   {:.1}× faster",
                generic_ns / all
            );
            outln!(
                "  generated, cylinder forces only:  {forces:>9.1} ns/eval   {:.1}× faster",
                generic_ns / forces
            );
            outln!(
                "  generated derivatives:            {derivatives:>9.1} ns/eval   {:.1}× faster",
                generic_derivatives / derivatives
            );
            outln!(
                "  generated forward dynamics:       {forward:>9.1} ns/eval   {:.1}× faster",
                generic_forward / forward
            );
        }
        _ => {
            // The absolute path: a relative VDCGEN_MODEL is read from `generated/`.
            let path = loaded.path.map(|p| std::fs::canonicalize(&p).unwrap_or(p));
            let path = path.map_or(loaded.origin, |p| p.display().to_string());
            outln!("  generated: not built from this model (rebuild with VDCGEN_MODEL={path})")
        }
    }
    Ok(())
}
