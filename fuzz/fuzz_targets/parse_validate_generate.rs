//! Model text → `Model::from_str_named` → (if it loads) `Config::generate` → (if that works)
//! the traced expression graph interpreted at the home state. Nothing may panic, abort or hang;
//! errors are fine. A loaded model must also evaluate at home (its home is validated to be
//! inside every stroke) and the interpreter must agree with the generic evaluator there.

#![no_main]

use libfuzzer_sys::fuzz_target;
use vdcgen_codegen::emit::Config;
use vdcgen_codegen::eval::Evaluator;
use vdcgen_codegen::model::Model;
use vdcgen_codegen::trace;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let Ok(model) = Model::from_str_named(&text, "fuzz.yaml") else {
        return;
    };
    if Config::new().generate(&model).is_err() {
        return;
    }
    let t = trace::trace(&model);
    let home = model.home();
    let zeros = vec![0.0; home.len()];
    let wrench = [0.0; 6];
    let mut values = Vec::new();
    let params = model.default_parameters();
    t.graph.eval_into(&t.inputs.flatten(&home, &zeros, &zeros, &wrench, &params), &mut values);
    // The generic evaluator at the same state: where it accepts the state, the interpreter
    // computes the same cylinder forces.
    let mut ev = Evaluator::new(model);
    if ev.evaluate(&home, &zeros, &zeros, &wrench).is_ok() {
        for (&c, s) in ev.actuator_forces().iter().zip(&t.ws.actuator) {
            let v = values[s.0 as usize];
            assert!(
                c == v
                    || (c - v).abs() <= 1e-12 * c.abs().max(v.abs()).max(1.0)
                    || (c.is_nan() && v.is_nan()),
                "generic evaluator {c} vs interpreted graph {v}"
            );
        }
    }
});
