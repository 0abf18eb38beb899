//! A plant whose runtime body carries another load than the model file's
//! ([`LoopOptions::plant_parameters`]) against the model file with that load written in: the
//! runtime side is the generated code of model.yaml with `runtime_parameters: { bodies:
//! [end_object] }` fed the parameters at run time; the written side is the generic evaluator
//! of the edited file, whose mass goes through the model reader and is folded like any other
//! number. Both controllers start from the same estimates (the unedited model's), as a
//! controller that does not know the payload would.

use super::pairs::difference;
use super::*;
use crate::models::RUNTIME_VARIANTS;
use vdcgen::simulate::closed_loop::{Engines, LoopError};

/// The end body's mass as model.yaml writes it, and the payload's: 200 kg more.
const MASS_LINE: &str = "    mass: 570.18877059\n";
const PAYLOAD: f64 = 770.18877059;

/// The runtime-parameter variant's section (test-models generates its code).
const RUNTIME: &str = "runtime_parameters:\n  bodies: [end_object]\n";

/// The plant's engines: the runtime variant's generated code for the model with runtime
/// bodies, the generic evaluator and controller for the edited file (another fingerprint).
const ENGINES: Engines = Engines {
    plant: |m| {
        if m.runtime_bodies.is_empty() {
            Box::new(GenericEngine::new(m.clone()))
        } else {
            (RUNTIME_VARIANTS[0].1)()
        }
    },
    controller: Engines::COMPILED_IN.controller,
};

fn text() -> String {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/model.yaml")).unwrap();
    assert_eq!(text.matches(MASS_LINE).count(), 1, "model.yaml's end_object mass line changed");
    assert_eq!(RUNTIME_VARIANTS[0].0, RUNTIME, "test-models' first runtime variant changed");
    text
}

/// One second of the joint demo under the published VDC: every row and the summary.
fn run(model: &Model, parameters: Option<Vec<f64>>) -> (Vec<Vec<f64>>, closed_loop::Summary) {
    let mut o = LoopOptions::published(model, Motion::Joint);
    (o.duration, o.plant_parameters) = (1.0, parameters);
    let mut rows = Vec::new();
    let summary = closed_loop::run_with(model, &o, ENGINES, &mut |r, _| {
        rows.push(r.to_vec());
        Ok(())
    })
    .unwrap();
    (rows, summary)
}

/// Measured (2026-12-25): the two runs agree bit for bit over 1000 ticks, every column (the
/// generated code computes with a runtime parameter what the evaluator computes with the folded
/// number); the test requires that. Negative control: the runtime model without the parameters
/// (the model's 570 kg) misses by 4.2 relative (checked > 1e-4). The power balance, computed
/// from the bodies with the parameters written in ([`Model::with_parameters`]), is the same
/// number too.
#[test]
fn a_payload_as_runtime_parameters_runs_as_the_model_file_with_it_written_in() {
    let text = text();
    let runtime = Model::from_str_named(&format!("{text}\n{RUNTIME}"), "model.yaml + runtime").unwrap();
    let mut written =
        Model::from_str_named(&text.replace(MASS_LINE, &format!("    mass: {PAYLOAD}\n")), "edited").unwrap();
    // The controller does not know the payload: the unedited model's estimates and bounds.
    written.controller = runtime.controller.clone();
    let mut p = runtime.default_parameters();
    assert_eq!(runtime.parameter_names()[0], "end_object.mass");
    p[0] = PAYLOAD;
    let (with, s_with) = run(&runtime, Some(p));
    let (edited, s_edited) = run(&written, None);
    let (without, _) = run(&runtime, None);
    let worst = difference(&with, &edited);
    let control = difference(&without, &edited);
    eprintln!(
        "payload as parameters against written in: {worst:e}; not applied: {control:e}; power balance {:e} / {:e}",
        s_with.power_balance_error, s_edited.power_balance_error
    );
    assert_eq!(worst, 0.0);
    assert!(control > 1e-4, "negative control {control:e}");
    assert_eq!(s_with.power_balance_error, s_edited.power_balance_error);
}

/// Parameters of the wrong count are refused before the run starts, naming the option and the
/// count expected.
#[test]
fn plant_parameters_of_the_wrong_count_are_refused() {
    let runtime = Model::from_str_named(&format!("{}\n{RUNTIME}", text()), "model.yaml + runtime").unwrap();
    let mut o = LoopOptions::published(&runtime, Motion::Joint);
    o.plant_parameters = Some(vec![600.0]);
    let e = closed_loop::ClosedLoop::with_engines(&runtime, &o, ENGINES).err().unwrap();
    assert!(matches!(e, LoopError::PlantParameters { got: 1, expected: 13, .. }), "{e:?}");
    let msg = e.to_string();
    assert!(msg.contains("plant_parameters: 1 values given, expected 13"), "{msg}");
}
