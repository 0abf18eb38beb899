//! Criterion benchmarks: the generic evaluator against the generated code of the default model,
//! on the same seeded pseudo-random states (`cargo bench -p vdcgen-benches`).
//! `vdcgen bench` measures the same comparison without criterion, in one process.

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use std::hint::black_box;
use vdcgen::codegen::model::Model;
use vdcgen::engine::{Engine, GeneratedEngine, GenericEngine};
use vdcgen::sampling::{self, Spread};

#[path = "../tests/all/models.rs"]
mod models;

fn bench(c: &mut Criterion) {
    let model =
        Model::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/../model.yaml")).expect("default model loads");
    let states = sampling::states(&model, 256, 0x5eed, Spread::default());
    let mut group = c.benchmark_group("iha-manipulator");
    let mut run = |name: &str, e: &mut dyn Engine, forces_only: bool| {
        let mut k = 0;
        group.bench_function(name, |b| {
            b.iter_batched(
                || {
                    k = (k + 1) % states.len();
                    &states[k]
                },
                |(t, td, tdd, w)| {
                    let r = if forces_only {
                        e.evaluate_forces(t, td, tdd, w)
                    } else {
                        e.evaluate(t, td, tdd, w)
                    };
                    black_box(r.is_ok());
                    black_box(e.actuator_forces()[0])
                },
                BatchSize::SmallInput,
            )
        });
    };
    run("generic/evaluate", &mut GenericEngine::new(model.clone()), false);
    let mut generated = GeneratedEngine::for_model(&model).expect("generated from model.yaml");
    run("generated/evaluate", &mut generated, false);
    run("generated/cylinder_forces", &mut generated, true);
    // Runtime inertial parameters (payload only; every body) against the folded code above.
    for ((extra, make), name) in
        models::RUNTIME_VARIANTS.iter().zip(["runtime-payload", "runtime-all-bodies"])
    {
        let _ = extra;
        let mut e = make();
        run(&format!("{name}/evaluate"), e.as_mut(), false);
        run(&format!("{name}/cylinder_forces"), e.as_mut(), true);
    }
    // The generated functions called directly (no trait, no input copies), checked and not.
    let direct: Vec<vdcgen::generated::State> = states
        .iter()
        .map(|(t, td, tdd, w)| {
            let mut s = vdcgen::generated::State { wrench: *w, ..Default::default() };
            s.theta.copy_from_slice(t);
            s.theta_dot.copy_from_slice(td);
            s.theta_ddot.copy_from_slice(tdd);
            s
        })
        .collect();
    let mut k = 0;
    let mut next = || {
        k = (k + 1) % direct.len();
        &direct[k]
    };
    group.bench_function("direct/cylinder_forces", |b| {
        b.iter(|| black_box(vdcgen::generated::cylinder_forces(black_box(next()))))
    });
    group.bench_function("direct/cylinder_forces_unchecked", |b| {
        b.iter(|| black_box(vdcgen::generated::cylinder_forces_unchecked(black_box(next()))))
    });
    let mut out = vdcgen::generated::Solution::ZERO;
    group.bench_function("direct/evaluate_into", |b| {
        b.iter(|| black_box(vdcgen::generated::evaluate_into(black_box(next()), &mut out)))
    });
    group.bench_function("direct/evaluate_into_unchecked", |b| {
        b.iter(|| vdcgen::generated::evaluate_into_unchecked(black_box(next()), black_box(&mut out)))
    });
    // The online weigher: the estimator's update alone on precomputed rows, and the generated
    // crate's whole tick (one evaluation, six force evaluations for `B`, the update).
    {
        use vdcgen_runtime::weigh::{EndEffector, Weigher, WeigherOptions};
        let g = vdcgen::generated::GRAVITY;
        let ticks: Vec<(EndEffector, [[f64; 6]; 3], [f64; 3])> = direct
            .iter()
            .map(|s| {
                vdcgen::generated::evaluate_into(s, &mut out).expect("sampled states are in the domain");
                let ee = vdcgen::generated::END_EFFECTOR;
                let e = EndEffector {
                    velocity: out.velocity[ee],
                    acceleration: out.acceleration[ee],
                    rotation: out.rotation[ee],
                    gravity: g,
                };
                let b = std::array::from_fn(|i| std::array::from_fn(|k| ((i * 6 + k) as f64).sin()));
                (e, b, out.actuator_forces.map(|f| f * 0.01))
            })
            .collect();
        let mut w = Weigher::new(WeigherOptions::default()).expect("default options");
        let mut k = 0;
        group.bench_function("runtime/weigher_update", |b| {
            b.iter(|| {
                k = (k + 1) % ticks.len();
                let (e, rows, y) = &ticks[k];
                black_box(w.update(black_box(e), black_box(rows), black_box(y)).map(|p| p[0]).ok())
            })
        });
        let mut w = vdcgen::generated::Weigher::new(WeigherOptions::default()).expect("default options");
        let mut k = 0;
        group.bench_function("direct/weigher_tick", |b| {
            b.iter(|| {
                k = (k + 1) % direct.len();
                let f = ticks[k].2.map(|y| y * 100.0 + 500.0);
                black_box(w.update(black_box(&direct[k]), black_box(&f)).map(|p| p[0]).ok())
            })
        });
    }
    // The controller: one joint-mode tick of the exercise (moving reference, noisy measurement,
    // every body adapting, every actuator), generic and generated (the user's `Controller`).
    {
        use vdcgen::codegen::control::layout::{Group, Mode};
        use vdcgen::generated as g;
        let mut exercise = vdcgen::engine::control::Exercise::new(&model, Mode::Joint, true, 0x5eed);
        let l = exercise.layout().clone();
        let ticks: Vec<(Vec<f64>, Vec<f64>)> = (0..1000)
            .map(|k| {
                let (mut m, mut r) =
                    (vec![0.0; l.len(Group::Measurement)], vec![0.0; l.len(Group::Reference)]);
                exercise.tick(k, &mut m, &mut r);
                (m, r)
            })
            .collect();
        let mut generic = vdcgen::codegen::eval::control::GenericController::new(&model, Mode::Joint);
        let mut k = 0;
        group.bench_function("generic/control_step", |b| {
            b.iter(|| {
                k = (k + 1) % ticks.len();
                let (m, r) = &ticks[k];
                black_box(generic.step(black_box(m), black_box(r)).map(|c| c[0]).ok())
            })
        });
        let inputs: Vec<(g::Measurement, g::Reference)> = ticks
            .iter()
            .map(|(m, r)| {
                let m = g::RawMeasurement::from_flat(m.as_slice().try_into().expect("measurement length"));
                let r = g::JointReference::from_flat(r.as_slice().try_into().expect("reference length"));
                (g::Measurement::from_raw(&m), r.into())
            })
            .collect();
        let mut controller = g::Controller::new(&g::ControllerConfig::default());
        let mut k = 0;
        group.bench_function("generated/control_step", |b| {
            b.iter(|| {
                k = (k + 1) % inputs.len();
                let (m, r) = &inputs[k];
                black_box(controller.step(black_box(m), black_box(r)).ok())
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
