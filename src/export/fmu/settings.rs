//! An FMU's parameters applied: the model and the loop options they give.

use super::{variables, Kind};
use crate::codegen::model::Model;
use crate::simulate::closed_loop::{Gain, LoopOptions, Motion};

/// What the parameters of an FMU set, beyond the model.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// The model with the parameters' supply pressure and controller gains (its fingerprint
    /// unchanged: these are run-time values of the generated code, not part of it).
    pub model: Model,
    /// The closed loop's options (`vdcgen simulate`'s defaults with the parameters' motion and
    /// adaptation): the closed loop runs them, the controller takes its configuration from
    /// them.
    pub options: LoopOptions,
    /// Controller: the model's demonstration motion as the reference (else the inputs).
    pub demo_reference: bool,
}

/// The settings of `kind`'s parameter values `values` ([`super::Variables::parameters`]
/// order) on `model`; the closed loop's duration is `duration` (s).
pub fn configure(model: &Model, kind: Kind, values: &[f64], duration: f64) -> Settings {
    let vars = variables(model, kind);
    let mut m = model.clone();
    let (mut cartesian, mut adapt, mut demo) = (false, model.controller.adapt, true);
    // The runtime bodies' parameters, the model's until a parameter says otherwise.
    let mut plant = model.default_parameters();
    let bodies: Vec<&str> = model.runtime_bodies.iter().map(|&k| model.bodies[k].name.as_str()).collect();
    let on = |v: f64| v != 0.0;
    for (v, &x) in vars.parameters.iter().zip(values) {
        let name = v.name.as_str();
        match name {
            "supply_pressure_Pa" => {
                if let Some(h) = m.hydraulics.as_mut() {
                    h.supply_pressure = x;
                }
            }
            "cartesian" => cartesian = on(x),
            "adaptation" => adapt = on(x),
            "demo_reference" => demo = on(x),
            _ => {
                if let Some((slot, mirror)) = body_parameter(name, &bodies) {
                    plant[slot] = x;
                    plant[mirror] = x;
                } else if let Some(g) = Gain::parse(model, name) {
                    g.set(&mut m, x);
                }
            }
        }
    }
    let mut options = LoopOptions::published(&m, if cartesian { Motion::Cartesian } else { Motion::Joint });
    options.adaptation = adapt;
    options.duration = duration;
    if !model.runtime_bodies.is_empty() && kind != Kind::Controller {
        // The plant's: the controller keeps the model's estimates.
        options.plant_parameters = Some(plant);
    }
    Settings { model: m, options, demo_reference: demo }
}

/// The slot of [`Model::default_parameters`] a body parameter of
/// [`super::body_parameters`] sets, and the slot of its mirror (itself but for an off-diagonal
/// inertia entry), by the parameter's name; `None` for another name.
fn body_parameter(name: &str, bodies: &[&str]) -> Option<(usize, usize)> {
    use crate::codegen::model::PARAMETERS_PER_BODY as P;
    for (b, body) in bodies.iter().enumerate() {
        let base = P * b;
        if name == format!("mass_{body}_kg") {
            return Some((base, base));
        }
        for (i, a) in super::AXES.iter().enumerate() {
            if name == format!("com_{body}_{a}_m") {
                return Some((base + 1 + i, base + 1 + i));
            }
        }
        for (r, c) in super::INERTIA_ENTRIES {
            if name == format!("inertia_{body}_{}{}_kg_m2", super::AXES[r], super::AXES[c]) {
                // By rows after the mass and the centre of mass.
                return Some((base + 4 + 3 * r + c, base + 4 + 3 * c + r));
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    /// model.yaml with its end body's inertial parameters at run time.
    fn payload_model() -> Model {
        let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/model.yaml")).unwrap();
        Model::from_str_named(&format!("{text}\nruntime_parameters:\n  bodies: [end_object]\n"), "payload")
            .unwrap()
    }

    /// Every body parameter lands where the model reads it back: each FMU parameter set to a
    /// distinct value, the plant's parameters written into the model
    /// ([`Model::with_parameters`]) give the body those values by name (mass, com by axis,
    /// inertia by row and column, mirrored). Negative control: the model's own values differ.
    #[test]
    fn body_parameters_reach_the_plant_by_name() {
        let model = payload_model();
        for kind in [Kind::Plant, Kind::ClosedLoop] {
            let vars = variables(&model, kind);
            let values: Vec<f64> = vars
                .parameters
                .iter()
                .enumerate()
                .map(|(k, v)| if v.name.contains("end_object") { 1000.0 + k as f64 } else { v.start })
                .collect();
            let s = configure(&model, kind, &values, 1.0);
            let p = s.options.plant_parameters.expect("a runtime body gives plant parameters");
            let m = model.with_parameters(&p).unwrap();
            let b = m.bodies.iter().find(|b| b.name == "end_object").unwrap();
            let value = |name: &str| values[vars.parameters.iter().position(|v| v.name == name).unwrap()];
            assert_eq!(b.mass, value("mass_end_object_kg"));
            for (i, a) in ["x", "y", "z"].iter().enumerate() {
                assert_eq!(b.com[i], value(&format!("com_end_object_{a}_m")));
                for (j, c) in ["x", "y", "z"].iter().enumerate() {
                    let (r, c) = if i <= j { (*a, *c) } else { (*c, *a) };
                    assert_eq!(b.inertia[(i, j)], value(&format!("inertia_end_object_{r}{c}_kg_m2")));
                }
            }
            let own = model.bodies.iter().find(|b| b.name == "end_object").unwrap();
            assert_ne!(own.mass, b.mass);
        }
        // The controller has none, and a model without runtime bodies gives none.
        let none = configure(&model, Kind::Controller, &[], 1.0);
        assert!(none.options.plant_parameters.is_none());
        assert!(!variables(&model, Kind::Controller).parameters.iter().any(|v| v.name.starts_with("mass_")));
    }
}
