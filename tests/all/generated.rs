//! Generated code against the generic evaluator, for the default model and every model in
//! `tests/models/` (compiled by the `vdcgen-test-models` crate), and the expression-graph interpreter
//! against the generic evaluator (which finds code-generation bugs without compiling).
//!
//! The generated code and the evaluator run the same recursion, so this does not check the
//! physics (tests/all/physics/ does); it checks that tracing, simplification, pruning and
//! emission change nothing.

use vdcgen::codegen::model::Model;
use vdcgen::engine::{Engine, GeneratedEngine, GenericEngine};
use vdcgen::sampling::{self, Spread};

/// Wider than the benchmark's: rates ±2, accelerations ±5, wrench ±1 kN, 2 % margin.
const SPREAD: Spread = Spread { margin: 0.02, rate: 2.0, acceleration: 5.0, wrench: 1000.0 };

use crate::models;

fn load(path: &str) -> Model {
    Model::from_path(format!("{}/{path}", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

/// `|a − b|` in units of `1e-12·(max(|a|, |b|) + 1)`: at most 1 passes.
fn err(a: f64, b: f64) -> f64 {
    (a - b).abs() / (1e-12 * (a.abs().max(b.abs()) + 1.0))
}

fn close(a: f64, b: f64) -> bool {
    err(a, b) <= 1.0
}

/// Compares every output of two engines at `states`; returns how many states were compared.
/// Prints the largest difference seen (both engines use libm and every rewrite of the generator
/// is exact, so it is 0 today; the tolerance leaves room for inexact optimizations later).
fn compare(model: &Model, a: &mut dyn Engine, b: &mut dyn Engine, states: usize, seed: u64) -> usize {
    let mut compared = 0;
    let worst = std::cell::Cell::new(0.0f64);
    for (t, td, tdd, w) in sampling::states(model, states, seed, SPREAD) {
        let ra = a.evaluate(&t, &td, &tdd, &w);
        let rb = b.evaluate(&t, &td, &tdd, &w);
        assert_eq!(
            ra.is_ok(),
            rb.is_ok(),
            "{}: engines disagree on the domain at {t:?}: {ra:?} vs {rb:?}",
            model.name
        );
        if ra.is_err() {
            continue;
        }
        compared += 1;
        let check = |what: &str, x: &[f64], y: &[f64]| {
            for (k, (p, q)) in x.iter().zip(y).enumerate() {
                worst.set(worst.get().max(err(*p, *q) * 1e-12));
                assert!(close(*p, *q), "{}: {what}[{k}] generic {p} vs generated {q} at {t:?}", model.name);
            }
        };
        check("actuator_forces", a.actuator_forces(), b.actuator_forces());
        check("actuator_torques", a.actuator_torques(), b.actuator_torques());
        check("strokes", a.strokes(), b.strokes());
        check("stroke_rates", a.stroke_rates(), b.stroke_rates());
        check("base_reaction", &a.base_reaction(), &b.base_reaction());
        for i in 0..model.frames.len() {
            let name = &model.frames[i].name;
            check(&format!("velocity {name}"), &a.velocity(i), &b.velocity(i));
            check(&format!("acceleration {name}"), &a.acceleration(i), &b.acceleration(i));
            check(&format!("force {name}"), &a.force(i), &b.force(i));
            check(&format!("position {name}"), &a.position(i), &b.position(i));
            check(&format!("rotation {name}"), a.rotation(i).as_flattened(), b.rotation(i).as_flattened());
        }
        // The forces-only entry point gives the same forces.
        b.evaluate_forces(&t, &td, &tdd, &w).unwrap();
        check("cylinder_forces", a.actuator_forces(), b.actuator_forces());
        // The analyses, on every tenth state (the generic derivatives are 3n passes of the
        // recursion, its regressor ten backward passes per body).
        if compared % 10 == 1 {
            let outputs: Vec<f64> = a.actuator_forces().iter().chain(a.actuator_torques()).copied().collect();
            a.evaluate_derivatives(&t, &td, &tdd, &w).unwrap();
            b.evaluate_derivatives(&t, &td, &tdd, &w).unwrap();
            use vdcgen::codegen::vdc::derivatives::Wrt;
            for wrt in [Wrt::Theta, Wrt::ThetaDot, Wrt::ThetaDdot] {
                check(&format!("derivative {wrt:?}"), a.derivative(wrt), b.derivative(wrt));
            }
            check("actuator_jacobian", a.actuator_jacobian(), b.actuator_jacobian());
            check("mass_matrix", a.mass_matrix(), b.mass_matrix());
            check("bias", a.bias(), b.bias());
            let fa = a.forward_dynamics(&t, &td, &outputs, &w).unwrap().to_vec();
            let fb = b.forward_dynamics(&t, &td, &outputs, &w).unwrap().to_vec();
            check("forward_dynamics", &fa, &fb);
            a.evaluate_regressor(&t, &td, &tdd, &w).unwrap();
            b.evaluate_regressor(&t, &td, &tdd, &w).unwrap();
            check("regressor", a.regressor(), b.regressor());
            check("regressor_wrench_part", a.regressor_wrench_part(), b.regressor_wrench_part());
            check("regressor_parameters", a.regressor_parameters(), b.regressor_parameters());
            check("vdc_regressor", a.vdc_regressor(), b.vdc_regressor());
            check("vdc_parameters", a.vdc_parameters(), b.vdc_parameters());
        }
    }
    eprintln!(
        "{}: largest difference generic vs generated {:.1e} (relative, floor 1)",
        model.name,
        worst.get()
    );
    compared
}

#[test]
fn generated_equals_generic_on_the_default_model() {
    let model = load("model.yaml");
    let mut generic = GenericEngine::new(model.clone());
    let mut generated = GeneratedEngine::for_model(&model).unwrap();
    let n = compare(&model, &mut generic, &mut generated, 10_000, 1);
    assert!(n >= 9_000, "only {n} of 10 000 states were inside the domain");
}

#[test]
fn generated_equals_generic_on_every_test_model() {
    assert!(models::ALL.len() >= 3, "expected at least three test models, found {}", models::ALL.len());
    for (i, (path, make)) in models::ALL.iter().enumerate() {
        let model = load(path);
        let mut generic = GenericEngine::new(model.clone());
        let mut generated = make();
        let n = compare(&model, &mut generic, generated.as_mut(), 10_000, 100 + i as u64);
        assert!(n >= 9_000, "{path}: only {n} of 10 000 states were inside the domain");
    }
}

#[test]
fn graph_interpreter_equals_generic_on_every_model() {
    let mut paths = vec!["model.yaml"];
    paths.extend(models::ALL.iter().map(|(p, _)| *p));
    for path in paths {
        let model = load(path);
        let traced = vdcgen::codegen::trace::trace(&model).expect("not inside another trace");
        let mut generic = GenericEngine::new(model.clone());
        let mut values = Vec::new();
        for (t, td, tdd, w) in sampling::states(&model, 500, 7, SPREAD) {
            if generic.evaluate(&t, &td, &tdd, &w).is_err() {
                continue;
            }
            traced.graph.eval_into(
                &traced.inputs.flatten(&t, &td, &tdd, &w, &model.default_parameters()),
                &mut values,
            );
            for (k, s) in traced.ws.actuator.iter().enumerate() {
                let (p, q) = (generic.actuator_forces()[k], values[s.id() as usize]);
                assert!(close(p, q), "{path}: cylinder {k}: generic {p} vs graph {q}");
            }
            for (i, f) in traced.ws.force.iter().enumerate() {
                for (p, s) in generic.force(i).iter().zip(f.to_array()) {
                    assert!(close(*p, values[s.id() as usize]), "{path}: force at frame {i}");
                }
            }
        }
    }
}

/// Outside the domain both engines refuse the same states with the same check, coordinate or
/// cylinder, value and words: the generated `DomainError` comes back typed.
#[test]
fn engines_refuse_states_with_the_same_error() {
    use vdcgen::codegen::eval::EvalError;
    use vdcgen::engine::{DomainError, EngineError};
    let model = load("model.yaml");
    let mut generic = GenericEngine::new(model.clone());
    let mut generated = GeneratedEngine::for_model(&model).unwrap();
    let ranges = model.coordinate_ranges();
    let mut rng = vdcgen::sampling::Rng::new(5);
    let mut refused = [0usize; 4];
    for _ in 0..2000 {
        // Coordinates up to half their feasible range beyond either end.
        let theta: Vec<f64> =
            ranges.iter().map(|&(a, b)| rng.range(a - (b - a) / 2.0, b + (b - a) / 2.0)).collect();
        let rates = [0.1, -0.2, 0.05];
        let (ra, rb) = (
            generic.evaluate(&theta, &rates, &rates, &[0.0; 6]),
            generated.evaluate(&theta, &rates, &rates, &[0.0; 6]),
        );
        let (Err(EngineError::Generic(a)), Err(EngineError::Generated(b))) = (&ra, &rb) else {
            assert_eq!(ra.is_ok(), rb.is_ok(), "at {theta:?}: {ra:?} vs {rb:?}");
            continue;
        };
        assert_eq!(a.to_string(), b.to_string(), "at {theta:?}");
        // One type: the generic error is the generated one, names as `String`s.
        assert_eq!(*a, EvalError::from(b.map_names(String::from)), "at {theta:?}");
        let k = match *b {
            DomainError::CoordinateOutOfRange { coordinate, name, value, .. } => {
                assert_eq!((name, value), (model.coordinates[coordinate].name.as_str(), theta[coordinate]));
                // The first coordinate outside its range is named.
                let first =
                    ranges.iter().zip(&theta).position(|(&(lo, hi), &t)| t < lo - 1e-9 || t > hi + 1e-9);
                assert_eq!(Some(coordinate), first, "at {theta:?}");
                0
            }
            DomainError::StrokeOutOfRange { .. } => 1,
            DomainError::Branch { .. } => 2,
            DomainError::Singular { .. } => 3,
            other => panic!("unexpected {other:?}"),
        };
        refused[k] += 1;
    }
    // Every state outside the ranges is refused by the coordinate check, before the loop
    // closure: the stroke and branch checks see only states inside the ranges (their ends are
    // where a stroke runs out or a triangle goes flat), so this sampling reaches none of them.
    assert!(refused[0] > 500, "coordinates refused: {refused:?}");
    // A non-finite input: the same field, index and value.
    let theta = model.home();
    let bad = [0.0, f64::INFINITY, 0.0];
    let a = generic.evaluate(&theta, &bad, &[0.0; 3], &[0.0; 6]).unwrap_err();
    let b = generated.evaluate(&theta, &bad, &[0.0; 3], &[0.0; 6]).unwrap_err();
    assert_eq!(
        b,
        EngineError::Generated(DomainError::NonFinite { what: "theta_dot", index: 1, value: f64::INFINITY })
    );
    assert_eq!(a.to_string(), b.to_string());
}

/// The end of coordinate `j`'s valid interval around home, in direction `dir` (±1), the other
/// coordinates at home: walked out in steps of 0.01 until `engine` refuses the state, then
/// bisected to the float. `None` when nothing within 40 (rad or m) is refused. This reads only
/// the engine's yes or no, not the range the domain rule computes.
fn domain_end(engine: &mut dyn Engine, home: &[f64], j: usize, dir: f64) -> Option<(f64, f64)> {
    let z = vec![0.0; home.len()];
    let mut ok = |t: f64| {
        let mut theta = home.to_vec();
        theta[j] = t;
        engine.evaluate(&theta, &z, &z, &[0.0; 6]).is_ok()
    };
    let (mut inside, mut outside) = (home[j], None);
    for k in 1..=4000 {
        let t = home[j] + dir * 0.01 * f64::from(k);
        if !ok(t) {
            outside = Some(t);
            break;
        }
        inside = t;
    }
    let mut outside = outside?;
    while (outside - inside).abs() > 1e-13 * (1.0 + inside.abs()) {
        let mid = 0.5 * (inside + outside);
        if ok(mid) {
            inside = mid;
        } else {
            outside = mid;
        }
    }
    Some((inside, outside))
}

/// A coordinate error names the range the coordinate must lie in, in every model: each end of
/// it equals the end of the valid interval found by bisection on the generic evaluator's yes or
/// no ([`domain_end`]), to 5e-7 (measured worst 1.0e-9: the coordinate check's slack); both
/// engines refuse the state just beyond with the same words and fields. An end where the
/// triangle goes flat is refused a little inside as a rod aligned with its link (skipped, as
/// ends beyond 40 are).
#[test]
fn coordinate_errors_name_the_range_bisection_finds() {
    use vdcgen::codegen::eval::EvalError;
    use vdcgen::engine::{DomainError, EngineError};
    const TOL: f64 = 5e-7;
    let mut cases: Vec<(&str, models::MakeEngine)> =
        vec![("model.yaml", || Box::new(GeneratedEngine::new()))];
    cases.extend(models::ALL.iter().copied());
    let (mut named, mut worst) = (0, 0.0f64);
    for (path, make) in cases {
        let model = load(path);
        let (mut generic, mut generated) = (GenericEngine::new(model.clone()), make());
        let home = model.home();
        let z = vec![0.0; home.len()];
        for j in 0..home.len() {
            for dir in [-1.0, 1.0] {
                let Some((inside, outside)) = domain_end(&mut generic, &home, j, dir) else { continue };
                let mut theta = home.clone();
                theta[j] = outside;
                let first = generic.evaluate(&theta, &z, &z, &[0.0; 6]).unwrap_err();
                if !matches!(
                    first,
                    EngineError::Generic(EvalError::Domain(d)) if matches!(d.as_ref(), DomainError::CoordinateOutOfRange { .. })
                ) {
                    continue;
                }
                // Just beyond the end, by more than the tolerance.
                theta[j] = outside + dir * 10.0 * TOL;
                let a = generic.evaluate(&theta, &z, &z, &[0.0; 6]).unwrap_err();
                let b = generated.evaluate(&theta, &z, &z, &[0.0; 6]).unwrap_err();
                assert_eq!(a.to_string(), b.to_string(), "{path}: at {theta:?}");
                let EngineError::Generic(EvalError::Domain(d)) = &a else { panic!("{path}: {a:?}") };
                let DomainError::CoordinateOutOfRange { name: coordinate, value, range, unit, .. } = &**d
                else {
                    panic!("{path}: {a:?}");
                };
                let want_unit = match model.coordinates[j].kind {
                    vdcgen::codegen::model::CoordinateKind::Angle => "rad",
                    vdcgen::codegen::model::CoordinateKind::Length => "m",
                };
                assert_eq!(
                    (coordinate.as_str(), *value, *unit),
                    (model.coordinates[j].name.as_str(), theta[j], want_unit),
                    "{path}: {a}"
                );
                let end = if dir > 0.0 { range[1] } else { range[0] };
                let off = (end - inside).abs().min((end - outside).abs());
                worst = worst.max(off);
                assert!(
                    off <= TOL,
                    "{path}: {} end {end}, bisection {inside}..{outside}: {a}",
                    model.coordinates[j].name
                );
                // Negative control: a range off by 10·TOL would be caught.
                assert!((end + dir * 10.0 * TOL - inside).abs() > TOL);
                let EngineError::Generated(DomainError::CoordinateOutOfRange {
                    coordinate: k,
                    range: r,
                    value: g,
                    ..
                }) = b
                else {
                    panic!("{path}: generated {b:?} for generic {a:?}");
                };
                assert_eq!((k, r, g), (j, *range, theta[j]), "{path}");
                let text = format!(
                    "coordinate `{}` = {} {unit} is outside its range [{:.4}, {:.4}] {unit}",
                    coordinate, theta[j], range[0], range[1]
                );
                assert!(a.to_string().starts_with(&text), "{a}");
                named += 1;
            }
        }
    }
    println!("{named} range ends named; worst distance to the bisected end {worst:.2e}");
    assert!(named >= 6, "only {named} range ends reached");
}

/// Inputs so large that the forces overflow: both engines (whole evaluation and forces only)
/// refuse them with the same error, naming the same input.
#[test]
fn engines_refuse_inputs_too_large_with_the_same_error() {
    use vdcgen::engine::{DomainError, EngineError};
    let model = load("model.yaml");
    let mut generic = GenericEngine::new(model.clone());
    let mut generated = GeneratedEngine::for_model(&model).unwrap();
    let theta = [0.785, -1.571, 0.5];
    type Case = ([f64; 3], [f64; 3], [f64; 6], &'static str, usize, f64);
    let cases: [Case; 4] = [
        ([1e200, 0.0, 0.0], [0.0; 3], [0.0; 6], "theta_dot", 0, 1e200),
        ([0.3, -2e250, 1e200], [1.0; 3], [0.0; 6], "theta_dot", 1, -2e250),
        ([0.0; 3], [1e308, -1e308, 0.0], [0.0; 6], "theta_ddot", 0, 1e308),
        ([0.0; 3], [0.0; 3], [1e308, 1e308, 0.0, 0.0, 0.0, 0.0], "wrench", 0, 1e308),
    ];
    for (td, tdd, w, what, index, value) in cases {
        let expected = DomainError::TooLarge { what, index, value, result: "actuator_forces" };
        for forces_only in [false, true] {
            let run = |e: &mut dyn Engine| match forces_only {
                false => e.evaluate(&theta, &td, &tdd, &w),
                true => e.evaluate_forces(&theta, &td, &tdd, &w),
            };
            let (a, b) = (run(&mut generic).unwrap_err(), run(&mut generated).unwrap_err());
            assert_eq!(b, EngineError::Generated(expected), "{td:?} {tdd:?} {w:?}");
            assert_eq!(a.to_string(), b.to_string());
        }
    }
    let b = generated.evaluate(&theta, &[1e200, 0.0, 0.0], &[0.0; 3], &[0.0; 6]).unwrap_err();
    assert_eq!(
        b.to_string(),
        "theta_dot[0] = 1e200 is too large: the actuator_forces overflow f64 arithmetic"
    );
    // Large but representable: 1e150 rad/s squared is 1e300, still finite.
    assert!(generated.evaluate(&theta, &[1e100, 0.0, 0.0], &[0.0; 3], &[0.0; 6]).is_ok());
}

#[test]
fn generated_engine_refuses_another_model() {
    let other = load(models::ALL[0].0);
    let err = GeneratedEngine::for_model(&other).unwrap_err().to_string();
    assert!(err.contains("is not the model compiled into the generated engine"), "{err}");
}

/// The emitted code of the default model, compared with the committed snapshot. Run with
/// `VDCGEN_BLESS=1` to rewrite the snapshot after an intended change of the generator. The
/// snapshot holds the model's functions; the controller (three times their size) is left out,
/// and checked bit for bit against the generic controller by tests/generated_control.rs.
#[test]
fn emitted_code_of_the_default_model_matches_its_snapshot() {
    let model = load("model.yaml");
    let code = vdcgen::codegen::emit::Config::new().controller(false).generate(&model).unwrap().code;
    let path = format!("{}/tests/snapshots/iha_manipulator.rs", env!("CARGO_MANIFEST_DIR"));
    if std::env::var_os("VDCGEN_BLESS").is_some() {
        std::fs::write(&path, &code).unwrap();
    }
    let snapshot = std::fs::read_to_string(&path).expect("snapshot missing: run with VDCGEN_BLESS=1");
    assert!(snapshot == code, "generated code differs from {path}; if intended, rerun with VDCGEN_BLESS=1");
    // Generating twice gives the same text (no hash-map order leaks into the output).
    assert_eq!(code, vdcgen::codegen::emit::Config::new().controller(false).generate(&model).unwrap().code);
    let full = vdcgen::codegen::emit::Config::new().generate(&model).unwrap().code;
    assert_eq!(full, vdcgen::codegen::emit::Config::new().generate(&model).unwrap().code);
}

/// The unchecked variants compute the same numbers as the checked ones inside the domain.
#[test]
fn unchecked_variants_equal_checked_ones_inside_the_domain() {
    use vdcgen::generated as g;
    let model = load("model.yaml");
    let (mut a, mut b) = (g::Solution::ZERO, g::Solution::ZERO);
    let mut n = 0;
    for (t, td, tdd, w) in sampling::states(&model, 2000, 9, SPREAD) {
        let mut s = g::State { wrench: w, ..Default::default() };
        s.theta.copy_from_slice(&t);
        s.theta_dot.copy_from_slice(&td);
        s.theta_ddot.copy_from_slice(&tdd);
        let Ok(f) = g::cylinder_forces(&s) else { continue };
        n += 1;
        assert_eq!(f, g::cylinder_forces_unchecked(&s));
        g::evaluate_into(&s, &mut a).unwrap();
        g::evaluate_into_unchecked(&s, &mut b);
        assert_eq!(a, b);
    }
    assert!(n > 1500);
}

/// Runtime inertial parameters: the generated code with the payload (or every body) as inputs
/// equals the generic evaluator for random parameter values, equals the folded code to the bit at
/// the model's values, and setting parameters at run time is the same as editing the model.
#[test]
fn runtime_parameters_match_the_generic_evaluator_and_the_folded_code() {
    let text = std::fs::read_to_string(format!("{}/model.yaml", env!("CARGO_MANIFEST_DIR"))).unwrap();
    let folded_model = load("model.yaml");
    let mut folded = GeneratedEngine::for_model(&folded_model).unwrap();
    for (i, (extra, make)) in models::RUNTIME_VARIANTS.iter().enumerate() {
        let model = Model::from_str_named(&format!("{text}\n{extra}"), "variant").unwrap();
        let defaults = model.default_parameters();
        assert_eq!(defaults.len(), 13 * model.runtime_bodies.len());
        let mut generic = GenericEngine::new(model.clone());
        let mut generated = make();
        // At the model's own values: bit-identical to the fully folded code.
        for (t, td, tdd, w) in sampling::states(&model, 200, 40 + i as u64, SPREAD) {
            if folded.evaluate(&t, &td, &tdd, &w).is_err() {
                continue;
            }
            generated.evaluate(&t, &td, &tdd, &w).unwrap();
            assert_eq!(folded.actuator_forces(), generated.actuator_forces(), "{extra}");
        }
        // Random parameters: a payload from empty to a tonne, anywhere near the end object.
        let mut rng = vdcgen::sampling::Rng::new(77 + i as u64);
        for round in 0..20 {
            let mut p = defaults.clone();
            for body in p.chunks_exact_mut(13) {
                body[0] *= rng.range(0.0, 2.0);
                for c in &mut body[1..4] {
                    *c += rng.range(-0.2, 0.2);
                }
                let scale = rng.range(0.5, 2.0);
                for v in &mut body[4..] {
                    *v *= scale;
                }
            }
            generic.set_parameters(&p).unwrap();
            generated.set_parameters(&p).unwrap();
            let n = compare(&model, &mut generic, generated.as_mut(), 100, 1000 * round + i as u64);
            assert!(n > 80);
            // The same numbers as a model whose bodies carry those values.
            let mut edited = model.clone();
            for (&k, b) in model.runtime_bodies.iter().zip(p.chunks_exact(13)) {
                edited.bodies[k].mass = b[0];
                edited.bodies[k].com = nalgebra::Vector3::new(b[1], b[2], b[3]);
                edited.bodies[k].inertia = nalgebra::Matrix3::from_row_slice(&b[4..]);
            }
            let mut reference = GenericEngine::new(edited);
            let home = model.home();
            let z = vec![0.0; home.len()];
            reference.evaluate(&home, &z, &z, &[0.0; 6]).unwrap();
            generic.evaluate(&home, &z, &z, &[0.0; 6]).unwrap();
            assert_eq!(reference.actuator_forces(), generic.actuator_forces());
        }
        assert!(generated.set_parameters(&[1.0]).is_err());
    }
}

/// `State::default()` is a state of the model (at rest at `HOME`), so `..Default::default()` in a
/// user's code starts from a valid configuration; the generated `DomainError` is a
/// `core::error::Error` (so `?` into `Box<dyn Error>` compiles). Negative control: the zero
/// coordinates the default used to have lie outside the tilt angle's range.
#[test]
fn default_state_is_home_and_valid() {
    use vdcgen_generated as g;
    let s = g::State::default();
    assert_eq!(s.theta, g::HOME);
    let home = load("model.yaml").home();
    assert_eq!(s.theta.to_vec(), home);
    assert!(g::cylinder_forces(&s).is_ok());
    let zero = g::State { theta: [0.0; g::COORDINATES], ..s };
    let e: Box<dyn std::error::Error> = Box::new(g::cylinder_forces(&zero).unwrap_err());
    assert!(e.to_string().starts_with("coordinate `theta2` = 0 rad is outside its range"), "{e}");
}

/// Degrees given for radians: θ = [45, −90, 0.5] wraps modulo 2π onto angles where the strokes
/// fit, so without a check of the coordinate ranges every engine returned plausible forces
/// (48.3 / 32.3 / −4.8 kN). Every checked function of both engines refuses it, naming `theta1`
/// and the likely mistake, before the loop closure.
#[test]
fn degrees_given_for_radians_are_refused_by_every_function() {
    use vdcgen::generated as g;
    let model = load("model.yaml");
    let (theta, z) = ([45.0, -90.0, 0.5], [0.0; 3]);
    let name = &model.coordinates[0].name;
    let refused = |m: String| {
        assert!(m.starts_with(&format!("coordinate `{name}` = 45 rad is outside its range")), "{m}");
        assert!(m.ends_with("did you give degrees? 45° is 0.7854 rad"), "{m}");
    };
    let mut generic = GenericEngine::new(model.clone());
    let mut generated = GeneratedEngine::for_model(&model).unwrap();
    for e in [&mut generic as &mut dyn Engine, &mut generated] {
        refused(e.evaluate(&theta, &z, &z, &[0.0; 6]).unwrap_err().to_string());
        refused(e.evaluate_forces(&theta, &z, &z, &[0.0; 6]).unwrap_err().to_string());
        refused(e.evaluate_derivatives(&theta, &z, &z, &[0.0; 6]).unwrap_err().to_string());
        refused(e.evaluate_regressor(&theta, &z, &z, &[0.0; 6]).unwrap_err().to_string());
        refused(e.forward_dynamics(&theta, &z, &[0.0; 3], &[0.0; 6]).unwrap_err().to_string());
    }
    let s = g::State { theta, ..Default::default() };
    refused(g::cylinder_forces(&s).unwrap_err().to_string());
    refused(g::drive_torques(&s).unwrap_err().to_string());
    refused(g::evaluate(&s).unwrap_err().to_string());
    refused(g::derivatives(&s).unwrap_err().to_string());
    refused(g::forward_dynamics(&s, &[0.0; 3]).unwrap_err().to_string());
    refused(g::regressor(&s).unwrap_err().to_string());
    // Negative control: the same state in radians is evaluated.
    let s = g::State { theta: [45f64.to_radians(), -90f64.to_radians(), 0.5], ..Default::default() };
    assert!(g::cylinder_forces(&s).is_ok() && generic.evaluate(&s.theta, &z, &z, &[0.0; 6]).is_ok());
}

/// The ends of every coordinate's range, in both engines and every function of them: the end
/// ± half the slack (`COORDINATE_TOLERANCE`, 1e-9) passes the coordinate check (and is evaluated,
/// except where the triangle goes flat), the end ± twice the slack outside is refused as a
/// coordinate out of its range, the other coordinates at home.
#[test]
fn coordinate_range_ends_are_compared_with_their_slack() {
    const SLACK: f64 = 1e-9;
    let model = load("model.yaml");
    let mut generic = GenericEngine::new(model.clone());
    let mut generated = GeneratedEngine::for_model(&model).unwrap();
    let home = model.home();
    let z = vec![0.0; home.len()];
    let mut accepted = 0;
    for (j, (lo, hi)) in model.coordinate_ranges().into_iter().enumerate() {
        for (end, dir) in [(lo, -1.0), (hi, 1.0)] {
            for e in [&mut generic as &mut dyn Engine, &mut generated] {
                let mut theta = home.clone();
                // Half the slack either side of the end: evaluated, or (at an end where the
                // triangle goes flat) refused by a later check, never as a coordinate out of its
                // range.
                for side in [-0.5, 0.5] {
                    theta[j] = end + dir * side * SLACK;
                    for r in [
                        e.evaluate(&theta, &z, &z, &[0.0; 6]),
                        e.evaluate_derivatives(&theta, &z, &z, &[0.0; 6]),
                    ] {
                        match r {
                            Ok(()) => accepted += 1,
                            Err(err) => {
                                assert!(!err.to_string().starts_with("coordinate `"), "{theta:?}: {err}")
                            }
                        }
                    }
                }
                theta[j] = end + dir * 2.0 * SLACK;
                let name = &model.coordinates[j].name;
                for r in [
                    e.evaluate(&theta, &z, &z, &[0.0; 6]).map_err(|e| e.to_string()),
                    e.evaluate_forces(&theta, &z, &z, &[0.0; 6]).map_err(|e| e.to_string()),
                    e.evaluate_derivatives(&theta, &z, &z, &[0.0; 6]).map_err(|e| e.to_string()),
                    e.evaluate_regressor(&theta, &z, &z, &[0.0; 6]).map_err(|e| e.to_string()),
                    e.forward_dynamics(&theta, &z, &[0.0; 3], &[0.0; 6])
                        .map(|_| ())
                        .map_err(|e| e.to_string()),
                ] {
                    let m = r.unwrap_err();
                    assert!(m.starts_with(&format!("coordinate `{name}` = ")), "{}: {m}", e.name());
                }
            }
        }
    }
    // Every end but the lift's upper one (its triangle flat) evaluates just inside and just
    // beyond: 5 ends, 2 engines, 2 states, 2 functions.
    assert_eq!(accepted, 40);
}
