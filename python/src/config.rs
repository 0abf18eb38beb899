//! The controller's configuration from Python: the flat `ControllerConfig` values
//! ([`Group::Config`] of the [`ControlLayout`]) by slot name. The checks a configuration must
//! pass are `vdcgen::control_config::validate`'s, the rules every binding applies.

use vdcgen::codegen::control::layout::{ControlLayout, Group, Slot};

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
