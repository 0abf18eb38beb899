//! The rules a VDC controller configuration must pass before a controller takes it, in one
//! place for every binding: the Rust engines and Python walk the flat values slot by slot
//! (`vdcgen::control_config`), the C ABI walks `ControllerConfig`'s fields, and both call
//! [`check_slot`] and [`check_bounds`]. They restate, on the flat values, the rules the model
//! file's `controller:` section is read with: every value finite, a positive sample time,
//! switches 0 or 1, gains and adaptation rates not negative, each estimate's bounds in order
//! with its initial value inside them (vdc-control.md §5's projection needs `θ⁻ ≤ θ̂(0) ≤ θ⁺`).
//!
//! No allocation: an error names its slot by a `&'static str` and its index.

use core::fmt;

/// Slots holding a 0/1 switch.
pub const FLAGS: [&str; 3] = ["cartesian_axes", "adapt", "friction_compensation"];
/// Slots that must not be negative: gains, damping, adaptation rates.
pub const NON_NEGATIVE: [&str; 10] = [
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
/// The adaptive parameter vectors: each has `<part>_lower`, `<part>_upper`, `<part>_initial`.
pub const ADAPTIVE: [&str; 4] = ["body", "hydraulic", "valve", "friction"];

/// Which rule a configuration value breaks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ConfigRule {
    /// The value is NaN or infinite.
    NotFinite,
    /// The sample time is zero or negative.
    NotPositive,
    /// A switch is neither 0 nor 1.
    NotSwitch,
    /// A gain or a rate is negative.
    Negative,
    /// A lower bound is above its upper bound (`other` is the upper bound).
    BoundsReversed {
        /// The upper bound.
        upper: f64,
    },
    /// An initial estimate lies outside its bounds.
    OutsideBounds {
        /// The lower bound.
        lower: f64,
        /// The upper bound.
        upper: f64,
    },
}

/// A configuration value that breaks a rule: its slot, its index in the slot (flat, row-major)
/// and the value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConfigError {
    /// The slot (`ControllerConfig`'s field), e.g. `sample_time`, `joint_gain`.
    pub slot: &'static str,
    /// The index within the slot (row-major for a matrix).
    pub index: usize,
    /// The value found.
    pub value: f64,
    /// The rule broken.
    pub rule: ConfigRule,
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (s, i, v) = (self.slot, self.index, self.value);
        match self.rule {
            ConfigRule::NotFinite => write!(f, "controller configuration `{s}`[{i}] is not finite ({v})"),
            ConfigRule::NotPositive => {
                write!(f, "controller configuration `{s}`[{i}] must be positive, found {v}")
            }
            ConfigRule::NotSwitch => {
                write!(f, "controller configuration `{s}`[{i}] is a switch: 0 or 1, found {v}")
            }
            ConfigRule::Negative => {
                write!(f, "controller configuration `{s}`[{i}] must not be negative, found {v}")
            }
            ConfigRule::BoundsReversed { upper } => {
                write!(f, "controller configuration `{s}`[{i}] = {v} is above its upper bound {upper}")
            }
            ConfigRule::OutsideBounds { lower, upper } => write!(
                f,
                "controller configuration `{s}`[{i}] = {v} is outside its bounds [{lower}, {upper}]"
            ),
        }
    }
}

// `core::error::Error` (Rust 1.81): typed errors without the `std` feature, which would also
// switch the math to std's.
impl core::error::Error for ConfigError {}

/// Checks the values of one slot: finite; `sample_time` positive; a switch ([`FLAGS`]) 0 or 1;
/// a gain or rate ([`NON_NEGATIVE`]) not negative.
pub fn check_slot(slot: &'static str, values: &[f64]) -> Result<(), ConfigError> {
    let err = |index, value, rule| Err(ConfigError { slot, index, value, rule });
    let flag = FLAGS.contains(&slot);
    let non_negative = NON_NEGATIVE.contains(&slot);
    for (i, &v) in values.iter().enumerate() {
        if !v.is_finite() {
            return err(i, v, ConfigRule::NotFinite);
        }
        if slot == "sample_time" && v <= 0.0 {
            return err(i, v, ConfigRule::NotPositive);
        }
        if flag && v != 0.0 && v != 1.0 {
            return err(i, v, ConfigRule::NotSwitch);
        }
        if non_negative && v < 0.0 {
            return err(i, v, ConfigRule::Negative);
        }
    }
    Ok(())
}

/// Checks one adaptive vector's bounds (`lower ≤ upper`, element by element) and its initial
/// estimate (`lower ≤ initial ≤ upper`); the slots are named `lower_slot`, `initial_slot`.
pub fn check_bounds(
    lower_slot: &'static str,
    initial_slot: &'static str,
    lower: &[f64],
    upper: &[f64],
    initial: &[f64],
) -> Result<(), ConfigError> {
    for (i, ((&l, &h), &x)) in lower.iter().zip(upper).zip(initial).enumerate() {
        if l > h {
            return Err(ConfigError {
                slot: lower_slot,
                index: i,
                value: l,
                rule: ConfigRule::BoundsReversed { upper: h },
            });
        }
        if !(x >= l && x <= h) {
            return Err(ConfigError {
                slot: initial_slot,
                index: i,
                value: x,
                rule: ConfigRule::OutsideBounds { lower: l, upper: h },
            });
        }
    }
    Ok(())
}

/// A configuration field as its flat values (a scalar, a vector or a matrix, row-major).
pub trait Flat {
    /// The values.
    fn flat(&self) -> &[f64];
}

impl Flat for f64 {
    fn flat(&self) -> &[f64] {
        core::slice::from_ref(self)
    }
}

impl<const N: usize> Flat for [f64; N] {
    fn flat(&self) -> &[f64] {
        self
    }
}

impl<const M: usize, const N: usize> Flat for [[f64; M]; N] {
    fn flat(&self) -> &[f64] {
        self.as_flattened()
    }
}

/// Checks a generated `ControllerConfig` (every field by name, then the adaptive bounds) with
/// [`check_slot`] and [`check_bounds`]: an expression of type `Result<(), ConfigError>`. The
/// fields are the controller layout's config slots, the same in every model.
#[macro_export]
macro_rules! check_controller_config {
    ($config:expr) => {{
        use $crate::config::{check_bounds, check_slot, Flat as _};
        let c = &$config;
        (|| -> Result<(), $crate::config::ConfigError> {
            check_slot("sample_time", c.sample_time.flat())?;
            check_slot("joint_gain", c.joint_gain.flat())?;
            check_slot("cartesian_gain", c.cartesian_gain.flat())?;
            check_slot("cartesian_axes", c.cartesian_axes.flat())?;
            check_slot("cartesian_damping", c.cartesian_damping.flat())?;
            check_slot("input_filter", c.input_filter.flat())?;
            check_slot("acceleration_filter", c.acceleration_filter.flat())?;
            check_slot("force_rate_filter", c.force_rate_filter.flat())?;
            check_slot("adapt", c.adapt.flat())?;
            check_slot("body_gain", c.body_gain.flat())?;
            check_slot("body_rate", c.body_rate.flat())?;
            check_slot("body_lower", c.body_lower.flat())?;
            check_slot("body_upper", c.body_upper.flat())?;
            check_slot("body_initial", c.body_initial.flat())?;
            check_slot("position_gain", c.position_gain.flat())?;
            check_slot("force_gain", c.force_gain.flat())?;
            check_slot("friction_compensation", c.friction_compensation.flat())?;
            check_slot("hydraulic_rate", c.hydraulic_rate.flat())?;
            check_slot("hydraulic_lower", c.hydraulic_lower.flat())?;
            check_slot("hydraulic_upper", c.hydraulic_upper.flat())?;
            check_slot("hydraulic_initial", c.hydraulic_initial.flat())?;
            check_slot("valve_rate", c.valve_rate.flat())?;
            check_slot("valve_lower", c.valve_lower.flat())?;
            check_slot("valve_upper", c.valve_upper.flat())?;
            check_slot("valve_initial", c.valve_initial.flat())?;
            check_slot("friction_rate", c.friction_rate.flat())?;
            check_slot("friction_lower", c.friction_lower.flat())?;
            check_slot("friction_upper", c.friction_upper.flat())?;
            check_slot("friction_initial", c.friction_initial.flat())?;
            check_bounds(
                "body_lower",
                "body_initial",
                c.body_lower.flat(),
                c.body_upper.flat(),
                c.body_initial.flat(),
            )?;
            check_bounds(
                "hydraulic_lower",
                "hydraulic_initial",
                c.hydraulic_lower.flat(),
                c.hydraulic_upper.flat(),
                c.hydraulic_initial.flat(),
            )?;
            check_bounds(
                "valve_lower",
                "valve_initial",
                c.valve_lower.flat(),
                c.valve_upper.flat(),
                c.valve_initial.flat(),
            )?;
            check_bounds(
                "friction_lower",
                "friction_initial",
                c.friction_lower.flat(),
                c.friction_upper.flat(),
                c.friction_initial.flat(),
            )?;
            Ok(())
        })()
    }};
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_rule_refuses_its_value_and_passes_its_neighbour() {
        assert_eq!(check_slot("sample_time", &[1e-3]), Ok(()));
        for bad in [0.0, -1e-3, f64::NAN] {
            assert!(check_slot("sample_time", &[bad]).is_err(), "{bad}");
        }
        assert_eq!(check_slot("adapt", &[1.0]), Ok(()));
        assert_eq!(check_slot("adapt", &[0.5]).unwrap_err().rule, ConfigRule::NotSwitch);
        assert_eq!(check_slot("joint_gain", &[0.0, 10.0]), Ok(()));
        let e = check_slot("joint_gain", &[10.0, -1.0]).unwrap_err();
        assert_eq!((e.index, e.rule), (1, ConfigRule::Negative));
        assert_eq!(check_slot("input_filter", &[-0.5]), Ok(()), "filters may be negative");
        assert_eq!(check_bounds("a_lower", "a_initial", &[0.0], &[1.0], &[1.0]), Ok(()));
        assert!(check_bounds("a_lower", "a_initial", &[0.0], &[1.0], &[1.5]).is_err());
        assert!(check_bounds("a_lower", "a_initial", &[2.0], &[1.0], &[1.5]).is_err());
        assert!(check_bounds("a_lower", "a_initial", &[0.0], &[1.0], &[f64::NAN]).is_err());
    }
}
