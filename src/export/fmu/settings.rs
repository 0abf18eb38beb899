//! An FMU's parameters applied: the model and the loop options they give.

use super::{variables, Kind};
use crate::codegen::model::Model;
use crate::simulate::closed_loop::{LoopOptions, Motion};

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
    let on = |v: f64| v != 0.0;
    for (v, &x) in vars.parameters.iter().zip(values) {
        let name = v.name.as_str();
        let index = |prefix: &str, names: &[&str]| {
            name.strip_prefix(prefix).and_then(|rest| names.iter().position(|n| *n == rest))
        };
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
                let coordinates: Vec<&str> = model.coordinates.iter().map(|c| c.name.as_str()).collect();
                let cylinders: Vec<&str> = model.cylinders.iter().map(|c| c.name.as_str()).collect();
                if let Some(j) = index("joint_gain_", &coordinates) {
                    m.controller.joint_gain[j] = x;
                } else if let Some(a) = index("cartesian_gain_", &["x", "y", "z"]) {
                    m.controller.cartesian.gain[a] = x;
                } else if let Some(i) = index("position_gain_", &cylinders) {
                    m.controller.cylinders[i].position_gain = x;
                } else if let Some(i) = index("force_gain_", &cylinders) {
                    m.controller.cylinders[i].force_gain = x;
                }
            }
        }
    }
    let mut options = LoopOptions::published(&m, if cartesian { Motion::Cartesian } else { Motion::Joint });
    options.adaptation = adapt;
    options.duration = duration;
    Settings { model: m, options, demo_reference: demo }
}
