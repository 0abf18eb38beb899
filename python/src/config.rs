//! The controller's configuration from Python: the flat `ControllerConfig` values
//! ([`Group::Config`] of the [`ControlLayout`]) by slot name, and the checks a configuration
//! must pass before a controller takes it (the rules the model file's `controller:` is read
//! with, codegen's `model/controller/read.rs`, restated on the flat values).

use vdcgen::codegen::control::layout::{ControlLayout, Group, Slot};

/// Slots holding a 0/1 switch.
const FLAGS: [&str; 3] = ["cartesian_axes", "adapt", "friction_compensation"];
/// Slots that must not be negative: gains, damping, adaptation rates.
const NON_NEGATIVE: [&str; 10] = [
    "joint_gain",
    "cartesian_gain",
    "cartesian_damping",
    "body_gain",
    "position_gain",
    "force_gain",
    "body_rate",
    "hydraulic_rate",
    "valve_rate",
    "friction_rate",
];
/// The adaptive parameter vectors: their `<part>_lower`, `<part>_upper`, `<part>_initial`.
const ADAPTIVE: [&str; 4] = ["body", "hydraulic", "valve", "friction"];

/// The config slot `name`, or the error naming every slot.
pub fn slot<'a>(layout: &'a ControlLayout, name: &str) -> Result<&'a Slot, String> {
    layout.slot(Group::Config, name).ok_or_else(|| {
        let known: Vec<_> = layout.slots(Group::Config).map(|s| s.name).collect();
        format!("the controller configuration has no `{name}` (it has {})", known.join(", "))
    })
}

/// Writes `values` into slot `name` of the flat configuration `config`.
pub fn put(layout: &ControlLayout, config: &mut [f64], name: &str, values: &[f64]) -> Result<(), String> {
    let s = slot(layout, name)?;
    let one_for_all = values.len() == 1 && !s.is_empty();
    if values.len() != s.len() && !one_for_all {
        return Err(format!(
            "`{name}` has {} values, expected {} (shape {:?}: {}), or one for all",
            values.len(),
            s.len(),
            s.dims,
            s.doc
        ));
    }
    let dst = &mut config[s.range()];
    if values.len() == 1 {
        dst.fill(values[0]);
    } else {
        dst.copy_from_slice(values);
    }
    Ok(())
}

/// The first rule `config` breaks: a value that is not finite, a sample time that is not
/// positive, a switch that is not 0 or 1, a negative gain or rate, bounds in the wrong order, an
/// initial estimate outside its bounds.
pub fn validate(layout: &ControlLayout, config: &[f64]) -> Result<(), String> {
    let values = |name: &str| &config[layout.range(Group::Config, name)];
    for s in layout.slots(Group::Config) {
        if let Some(i) = config[s.range()].iter().position(|v| !v.is_finite()) {
            return Err(format!("`{}`[{i}] is not finite ({})", s.name, config[s.offset + i]));
        }
    }
    if let Some(&t) = values("sample_time").first() {
        if t <= 0.0 {
            return Err(format!("`sample_time` must be positive, found {t}"));
        }
    }
    for name in FLAGS {
        if let Some((i, v)) = values(name).iter().enumerate().find(|(_, v)| **v != 0.0 && **v != 1.0) {
            return Err(format!("`{name}`[{i}] is a switch: 0 or 1, found {v}"));
        }
    }
    for name in NON_NEGATIVE {
        if let Some((i, v)) = values(name).iter().enumerate().find(|(_, v)| **v < 0.0) {
            return Err(format!("`{name}`[{i}] must not be negative, found {v}"));
        }
    }
    for part in ADAPTIVE {
        let (lo, hi, init) = (
            values(&format!("{part}_lower")),
            values(&format!("{part}_upper")),
            values(&format!("{part}_initial")),
        );
        for (i, ((l, h), x)) in lo.iter().zip(hi).zip(init).enumerate() {
            if l > h {
                return Err(format!("`{part}_lower`[{i}] = {l} is above `{part}_upper`[{i}] = {h}"));
            }
            if x < l || x > h {
                return Err(format!("`{part}_initial`[{i}] = {x} is outside its bounds [{l}, {h}]"));
            }
        }
    }
    Ok(())
}
