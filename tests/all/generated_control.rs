//! The generated controller against the generic one: the same ticks, bit for bit, on every
//! command value and on the whole state (θ̂ of every body, the actuator estimates, filters and
//! histories), over 10 000 ticks of a moving reference with measurement noise, in both modes,
//! with rates measured and differenced, on the default model and test models.
//!
//! The two run the same `control::step` (one traced, one in `f64`), so this checks that
//! tracing, simplification, pruning and emission change nothing; it does not check the control
//! law (tests/control.rs does). A negative control shows the comparison can fail: one gain
//! changed in one engine breaks equality within a few ticks.

use vdcgen::codegen::control::checks::ControlError;
use vdcgen::codegen::control::layout::{Group, Mode};
use vdcgen::codegen::model::Model;
use vdcgen::engine::control::{
    ControlEngine, ControlEngineError, Exercise, GeneratedControlEngine, GenericControlEngine,
};

use vdcgen_test_models::{excavator, excavator_full, forestry_crane};
vdcgen::generated_control_engine!(ExcavatorControl, excavator);
vdcgen::generated_control_engine!(ExcavatorFullControl, excavator_full);
vdcgen::generated_control_engine!(ForestryCraneControl, forestry_crane);

fn load(path: &str) -> Model {
    Model::from_path(format!("{}/{path}", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

/// Ticks of each run.
const TICKS: usize = 10_000;

/// What a run found: ticks compared, ticks refused (by both engines alike).
struct Run {
    compared: usize,
    refused: usize,
}

/// Whether two values are the same bits (a zero's sign included: the config values are
/// normalised to +0, see `ControlLayout::config_values_of`, so no −0 enters the graph's one zero).
fn same(x: f64, y: f64) -> bool {
    x.to_bits() == y.to_bits()
}

/// Runs both engines through the same exercise; panics at the first value that differs in its
/// bits (the tick, the group, the slot and the index are named).
fn run(
    model: &Model,
    a: &mut dyn ControlEngine,
    b: &mut dyn ControlEngine,
    measured: bool,
    seed: u64,
) -> Run {
    let mode = a.mode();
    let mut exercise = Exercise::new(model, mode, measured, seed);
    let layout = exercise.layout().clone();
    let mut measurement = vec![0.0; layout.len(Group::Measurement)];
    let mut reference = vec![0.0; layout.len(Group::Reference)];
    let name = |g: Group, i: usize| {
        layout
            .slots(g)
            .find(|s| (s.offset..s.offset + s.dims.iter().product::<usize>()).contains(&i))
            .map_or(format!("{i}"), |s| format!("{}[{}]", s.name, i - s.offset))
    };
    let mut out = Run { compared: 0, refused: 0 };
    for k in 0..TICKS {
        exercise.tick(k, &mut measurement, &mut reference);
        let ra = a.step(&measurement, &reference).map(<[f64]>::to_vec);
        let rb = b.step(&measurement, &reference).map(<[f64]>::to_vec);
        match (ra, rb) {
            (Ok(ca), Ok(cb)) => {
                for (i, (x, y)) in ca.iter().zip(&cb).enumerate() {
                    assert!(
                        same(*x, *y),
                        "{} {mode:?}: tick {k}: command {}: generic {x:e} vs generated {y:e}",
                        model.name,
                        name(Group::Command, i)
                    );
                }
                out.compared += 1;
            }
            (Err(ea), Err(eb)) => {
                // Compared in words: a NaN value is not equal to itself.
                assert_eq!(
                    ea.to_string(),
                    eb.to_string(),
                    "{} {mode:?}: tick {k}: refused differently",
                    model.name
                );
                out.refused += 1;
            }
            (ra, rb) => panic!("{} {mode:?}: tick {k}: generic {ra:?} vs generated {rb:?}", model.name),
        }
        for (i, (x, y)) in a.state().iter().zip(b.state()).enumerate() {
            assert!(
                same(*x, *y),
                "{} {mode:?}: tick {k}: state {}: generic {x:e} vs generated {y:e}",
                model.name,
                name(Group::State, i)
            );
        }
    }
    assert_eq!(a.state().len(), layout.len(Group::State));
    out
}

/// Both modes, rates measured and differenced, for one model and its generated engine.
fn compare_all(model: &Model, make: &dyn Fn(Mode) -> Box<dyn ControlEngine>) {
    for (m, mode) in [Mode::Joint, Mode::Cartesian].into_iter().enumerate() {
        for (r, measured) in [true, false].into_iter().enumerate() {
            let mut generic = GenericControlEngine::new(model, mode);
            let mut generated = make(mode);
            let out = run(model, &mut generic, generated.as_mut(), measured, 10 * m as u64 + r as u64);
            eprintln!(
                "{} {mode:?} (rates {}): {} ticks bit-identical, {} refused alike",
                model.name,
                if measured { "measured" } else { "differenced" },
                out.compared,
                out.refused
            );
            assert!(
                out.compared >= TICKS * 9 / 10,
                "{}: only {} ticks were accepted",
                model.name,
                out.compared
            );
        }
    }
}

#[test]
fn generated_controller_equals_generic_on_the_default_model() {
    let model = load("model.yaml");
    compare_all(&model, &|mode| Box::new(GeneratedControlEngine::for_model(&model, mode).unwrap()));
}

#[test]
fn generated_controller_equals_generic_on_the_excavator() {
    let model = load("tests/models/excavator.yaml");
    compare_all(&model, &|mode| Box::new(ExcavatorControl::for_model(&model, mode).unwrap()));
}

/// The bucket turned through a four-bar linkage: the linkage's closure and the second loop's
/// cut at the output pin, traced.
#[test]
fn generated_controller_equals_generic_on_the_four_bar_excavator() {
    let model = load("tests/models/excavator_full.yaml");
    compare_all(&model, &|mode| Box::new(ExcavatorFullControl::for_model(&model, mode).unwrap()));
}

#[test]
fn generated_controller_equals_generic_with_drives() {
    let model = load("tests/models/forestry_crane.yaml");
    compare_all(&model, &|mode| Box::new(ForestryCraneControl::for_model(&model, mode).unwrap()));
}

/// Negative control: the same comparison, one body gain changed by one part in 10⁹ in the
/// generated engine only, must fail.
#[test]
fn one_changed_gain_breaks_equality() {
    let model = load("model.yaml");
    let layout = vdcgen::codegen::control::layout::ControlLayout::new(&model, Mode::Joint);
    let mut config = layout.config_values(&model);
    let gain = layout.slot(Group::Config, "body_gain").expect("a body gain slot");
    config[gain.offset + gain.dims.iter().product::<usize>() - 1] *= 1.0 + 1e-9;
    let mut generic = GenericControlEngine::new(&model, Mode::Joint);
    let mut generated = GeneratedControlEngine::for_model(&model, Mode::Joint).unwrap();
    generated.set_config(&config).unwrap();
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        run(&model, &mut generic, &mut generated, true, 1);
    }));
    let message = result.expect_err("a changed gain went unnoticed");
    let text = message.downcast_ref::<String>().cloned().unwrap_or_default();
    assert!(text.contains("generic") && text.contains("generated"), "{text}");
    // With the model's configuration set explicitly the engines agree again.
    generated.set_config(&layout.config_values(&model)).unwrap();
    generic.reset();
    let mut exercise = Exercise::new(&model, Mode::Joint, true, 2);
    let (mut m, mut r) = (vec![0.0; layout.len(Group::Measurement)], vec![0.0; layout.len(Group::Reference)]);
    for k in 0..100 {
        exercise.tick(k, &mut m, &mut r);
        assert_eq!(generic.step(&m, &r).unwrap(), generated.step(&m, &r).unwrap());
    }
}

/// A refused tick leaves both controllers where they were, and both refuse it with the same
/// error; the next good tick continues as if the bad one never came.
#[test]
fn a_refused_tick_changes_nothing() {
    let model = load("model.yaml");
    let mut generic = GenericControlEngine::new(&model, Mode::Joint);
    let mut generated = GeneratedControlEngine::for_model(&model, Mode::Joint).unwrap();
    let mut clean = GenericControlEngine::new(&model, Mode::Joint);
    let mut exercise = Exercise::new(&model, Mode::Joint, true, 3);
    let layout = exercise.layout().clone();
    let (mut m, mut r) = (vec![0.0; layout.len(Group::Measurement)], vec![0.0; layout.len(Group::Reference)]);
    let theta = layout.slot(Group::Measurement, "theta").unwrap().offset;
    for k in 0..200 {
        exercise.tick(k, &mut m, &mut r);
        if k % 7 == 3 {
            let mut bad = m.clone();
            bad[theta] = f64::NAN;
            let (ea, eb) = (generic.step(&bad, &r).unwrap_err(), generated.step(&bad, &r).unwrap_err());
            assert_eq!(ea.to_string(), eb.to_string());
            assert!(ea.to_string().contains("measurement theta[0] is not finite"), "{ea}");
        }
        let a = generic.step(&m, &r).unwrap().to_vec();
        assert_eq!(a, generated.step(&m, &r).unwrap());
        assert_eq!(a, clean.step(&m, &r).unwrap());
        assert_eq!(generic.state(), clean.state());
    }
}

/// The generated `ControlError` says what the generic one says, in the same words, for each
/// kind of refusal (a NaN, a pressure and a coordinate out of range); its safe command is zero.
#[test]
fn generated_errors_read_like_the_generic_ones() {
    use vdcgen::generated as g;
    use vdcgen::generated::SafeCommand as _;
    let model = load("model.yaml");
    let mut exercise = Exercise::new(&model, Mode::Joint, true, 4);
    let layout = exercise.layout().clone();
    let (mut m, mut r) = (vec![0.0; layout.len(Group::Measurement)], vec![0.0; layout.len(Group::Reference)]);
    exercise.tick(0, &mut m, &mut r);
    let supply = model.hydraulics.as_ref().unwrap().supply_pressure;
    let theta_max = model.coordinate_ranges()[1].1;
    for (name, index, value, words) in [
        ("theta", 2, f64::INFINITY, "is not finite"),
        ("pressure_b", 1, 2.5 * supply, "is outside"),
        ("theta", 1, theta_max + 0.1, "is outside"),
        // Twice the model functions' slack beyond the end: their rule, refused.
        ("theta", 1, theta_max + 2e-9, "is outside"),
    ] {
        let mut bad = m.clone();
        bad[layout.range(Group::Measurement, name).start + index] = value;
        let mut generic = GenericControlEngine::new(&model, Mode::Joint);
        let generic_error = generic.step(&bad, &r).unwrap_err();
        let expected = generic_error.to_string();
        let raw = g::RawMeasurement::from_flat(bad.as_slice().try_into().unwrap());
        let reference = g::JointReference::from_flat(r.as_slice().try_into().unwrap()).into();
        let mut controller = g::Controller::new(&g::ControllerConfig::default());
        let before = *controller.state();
        let e = controller.step(&g::Measurement::from_raw(&raw), &reference).unwrap_err();
        assert_eq!(e.to_string(), expected);
        assert!(
            expected.contains(&format!("measurement {name}[{index}]")) && expected.contains(words),
            "{expected}"
        );
        // The one type: the generic controller's refusal is the generated one's value.
        assert_eq!(generic_error, ControlEngineError::Control(ControlError::Refused(e)));
        assert_eq!(e.safe_command(), g::Command::ZERO);
        assert_eq!(*controller.state(), before, "a refused tick moved the state");
    }
    // Half the slack beyond the end: accepted by both (negative control of the case above).
    let mut edge = m.clone();
    edge[layout.range(Group::Measurement, "theta").start + 1] = theta_max + 0.5e-9;
    GenericControlEngine::new(&model, Mode::Joint).step(&edge, &r).unwrap();
    let raw = g::RawMeasurement::from_flat(edge.as_slice().try_into().unwrap());
    let reference = g::JointReference::from_flat(r.as_slice().try_into().unwrap()).into();
    g::Controller::new(&g::ControllerConfig::default())
        .step(&g::Measurement::from_raw(&raw), &reference)
        .unwrap();
}
