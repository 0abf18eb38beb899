//! The VDC controller configuration's rules ([`vdcgen_runtime::config`]) applied to the flat
//! values of a [`ControlLayout`]'s [`Group::Config`]: what both Rust controller engines and the
//! Python binding check before a controller takes a configuration (the C ABI applies the same
//! rules to `ControllerConfig`'s fields).

use crate::codegen::control::layout::{ControlLayout, Group};
use vdcgen_runtime::config::{check_bounds, check_slot, ADAPTIVE};
pub use vdcgen_runtime::config::{ConfigError, ConfigRule};

/// The first rule `config` breaks (slot order, then the adaptive bounds), with the slot and
/// index it is at. `config` must have the layout's length.
pub fn validate(layout: &ControlLayout, config: &[f64]) -> Result<(), ConfigError> {
    for s in layout.slots(Group::Config) {
        check_slot(s.name, &config[s.range()])?;
    }
    for part in ADAPTIVE {
        let slot = |suffix: &str| layout.slot(Group::Config, &format!("{part}_{suffix}"));
        if let (Some(lo), Some(hi), Some(init)) = (slot("lower"), slot("upper"), slot("initial")) {
            check_bounds(
                lo.name,
                init.name,
                &config[lo.range()],
                &config[hi.range()],
                &config[init.range()],
            )?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::codegen::control::layout::Mode;
    use crate::codegen::model::Model;

    #[test]
    fn the_model_configuration_passes_and_a_bad_sample_time_is_located() {
        let model = Model::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/model.yaml")).unwrap();
        let layout = ControlLayout::new(&model, Mode::Joint);
        let mut config = layout.config_values(&model);
        assert_eq!(validate(&layout, &config), Ok(()));
        let t = layout.range(Group::Config, "sample_time").start;
        for bad in [0.0, -1e-3, f64::NAN] {
            config[t] = bad;
            let e = validate(&layout, &config).unwrap_err();
            assert_eq!((e.slot, e.index), ("sample_time", 0), "{bad}: {e}");
        }
        config[t] = 1e-3;
        let g = layout.range(Group::Config, "joint_gain").start + 1;
        config[g] = f64::NAN;
        let e = validate(&layout, &config).unwrap_err();
        assert_eq!((e.slot, e.index, e.rule), ("joint_gain", 1, ConfigRule::NotFinite));
    }
}
