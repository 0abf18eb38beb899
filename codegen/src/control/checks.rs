//! The controller's fail-safe rule, in one place.
//!
//! Before a tick: every measurement and reference value is finite, every pressure lies in
//! `[0, 2 × supply_pressure]` (the model's supply pressure), every coordinate inside its range
//! (the model functions' rule and slack, [`crate::vdc::domain::accepted_ranges`] and
//! [`CoordinateTest::fails`]). After it: every command value and every next-state value is
//! finite. A failure is a
//! typed [`ControlError`] and the command to apply is [`safe_command`]: valves 0 (the spools
//! centred, the cylinders held by their closed ports), forces, torques and rates 0. The state
//! is not advanced.
//!
//! [`input_checks`] is the list both engines apply, in order (first failure reported): the
//! generic controller evaluates it in `f64`, the emitter writes the same list as `if`s with the
//! comparisons of [`Test::fails`].

use super::layout::{ControlLayout, Group};
use crate::domain_rule::CoordinateTest;
use crate::model::Model;
use std::fmt;

/// What one check tests.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Test {
    /// The value is finite.
    Finite,
    /// The value lies in `[min, max]` (a NaN does not; the finite checks come first).
    Range {
        /// Smallest valid value.
        min: f64,
        /// Largest valid value.
        max: f64,
    },
    /// A measured coordinate lies in its range, with the model functions' slack
    /// ([`CoordinateTest::fails`]).
    Coordinate(CoordinateTest),
}

impl Test {
    /// Whether `value` fails: the comparisons the emitter writes, term for term.
    pub fn fails(self, value: f64) -> bool {
        match self {
            Test::Finite => !value.is_finite(),
            Test::Range { min, max } => !(value >= min && value <= max),
            Test::Coordinate(t) => t.fails(value),
        }
    }
}

/// One check of one input value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlCheck {
    /// [`Group::Measurement`] or [`Group::Reference`].
    pub group: Group,
    /// The slot's name.
    pub field: &'static str,
    /// Index within the slot.
    pub index: usize,
    /// Index within the group.
    pub offset: usize,
    /// What is tested.
    pub test: Test,
}

impl ControlCheck {
    /// The error of this check failing on `value`.
    pub fn error(&self, value: f64) -> ControlError {
        let (group, field, index) = (self.group, self.field, self.index);
        match self.test {
            Test::Finite => ControlError::NonFinite { group, field, index, value },
            Test::Range { min, max } | Test::Coordinate(CoordinateTest { min, max }) => {
                ControlError::OutOfRange { group, field, index, value, min, max }
            }
        }
    }
}

/// The input checks of `model`'s controller with `layout`, in the order they apply: every
/// measurement value finite, every reference value finite, every pressure in
/// `[0, 2 × supply_pressure]`, every measured coordinate in its range.
pub fn input_checks(layout: &ControlLayout, model: &Model) -> Vec<ControlCheck> {
    let mut out = Vec::new();
    for g in [Group::Measurement, Group::Reference] {
        for s in layout.slots(g) {
            for (index, offset) in s.range().enumerate() {
                out.push(ControlCheck { group: g, field: s.name, index, offset, test: Test::Finite });
            }
        }
    }
    if let Some(hyd) = &model.hydraulics {
        let test = Test::Range { min: 0.0, max: 2.0 * hyd.supply_pressure };
        for name in ["pressure_a", "pressure_b", "supply_pressure", "return_pressure"] {
            if let Some(s) = layout.slot(Group::Measurement, name) {
                for (index, offset) in s.range().enumerate() {
                    out.push(ControlCheck { group: Group::Measurement, field: s.name, index, offset, test });
                }
            }
        }
    }
    if let Some(s) = layout.slot(Group::Measurement, "theta") {
        for (index, (offset, t)) in s.range().zip(crate::vdc::domain::coordinate_tests(model)).enumerate() {
            let test = Test::Coordinate(t);
            out.push(ControlCheck { group: Group::Measurement, field: s.name, index, offset, test });
        }
    }
    out
}

/// The first failing check of `checks` on `measurement` and `reference`.
pub fn check_inputs(
    checks: &[ControlCheck],
    measurement: &[f64],
    reference: &[f64],
) -> Result<(), ControlError> {
    for c in checks {
        let value = match c.group {
            Group::Reference => reference[c.offset],
            _ => measurement[c.offset],
        };
        if c.test.fails(value) {
            return Err(c.error(value));
        }
    }
    Ok(())
}

/// The first command value that is not finite ([`ControlError::NonFiniteCommand`]).
pub fn check_command(layout: &ControlLayout, command: &[f64]) -> Result<(), ControlError> {
    first_non_finite(layout, Group::Command, command)
        .map_or(Ok(()), |(field, index, value)| Err(ControlError::NonFiniteCommand { field, index, value }))
}

/// The first value of the next state that is not finite ([`ControlError::NonFiniteState`]): a
/// finite but huge measurement (a rate of 1e300) can overflow a signal or a filter while the
/// command stays finite; committing it would poison every later tick.
pub fn check_state(layout: &ControlLayout, state: &[f64]) -> Result<(), ControlError> {
    first_non_finite(layout, Group::State, state)
        .map_or(Ok(()), |(field, index, value)| Err(ControlError::NonFiniteState { field, index, value }))
}

/// The slot, index and value of the first non-finite value of `values` (group `g`).
fn first_non_finite(layout: &ControlLayout, g: Group, values: &[f64]) -> Option<(&'static str, usize, f64)> {
    for s in layout.slots(g) {
        for (index, offset) in s.range().enumerate() {
            let value = values[offset];
            if !value.is_finite() {
                return Some((s.name, index, value));
            }
        }
    }
    None
}

/// The command to apply when a tick fails: every value 0 (valves centred, no force, torque or
/// rate demanded).
pub fn safe_command(layout: &ControlLayout) -> Vec<f64> {
    vec![0.0; layout.len(Group::Command)]
}

/// Why a controller tick was refused; the state is unchanged and [`safe_command`] applies.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum ControlError {
    /// A group's slice has the wrong length.
    Length {
        /// The group.
        group: Group,
        /// Its length.
        got: usize,
        /// The layout's.
        expected: usize,
    },
    /// An input value is NaN or infinite.
    NonFinite {
        /// Measurement or reference.
        group: Group,
        /// The slot.
        field: &'static str,
        /// Index in it.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A pressure or coordinate is outside its valid range.
    OutOfRange {
        /// Measurement.
        group: Group,
        /// The slot.
        field: &'static str,
        /// Index in it.
        index: usize,
        /// The value.
        value: f64,
        /// Smallest valid value.
        min: f64,
        /// Largest valid value.
        max: f64,
    },
    /// The tick computed a command value that is not finite (an input too large for `f64`, or
    /// a singular Cartesian Jacobian without damping).
    NonFiniteCommand {
        /// The command slot.
        field: &'static str,
        /// Index in it.
        index: usize,
        /// The value.
        value: f64,
    },
    /// The tick computed a next-state value that is not finite (an input too large for
    /// `f64`); the state is kept as it was.
    NonFiniteState {
        /// The state slot.
        field: &'static str,
        /// Index in it.
        index: usize,
        /// The value.
        value: f64,
    },
}

fn group_name(g: Group) -> &'static str {
    match g {
        Group::Config => "config",
        Group::State => "state",
        Group::Measurement => "measurement",
        Group::Reference => "reference",
        Group::Command => "command",
    }
}

impl fmt::Display for ControlError {
    /// The runtime's words ([`vdcgen_runtime::control`]), which the generated controller's
    /// errors print too.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use vdcgen_runtime::control as words;
        match *self {
            ControlError::Length { group, got, expected } => {
                write!(f, "the {} has {got} values, the controller needs {expected}", group_name(group))
            }
            ControlError::NonFinite { group, field, index, value } => {
                words::write_non_finite(f, group_name(group), field, index, value)
            }
            ControlError::OutOfRange { group, field, index, value, min, max } => {
                words::write_out_of_range(f, group_name(group), field, index, value, [min, max])
            }
            ControlError::NonFiniteCommand { field, index, value } => {
                words::write_non_finite_command(f, field, index, value)
            }
            ControlError::NonFiniteState { field, index, value } => {
                words::write_non_finite_state(f, field, index, value)
            }
        }
    }
}

impl std::error::Error for ControlError {}
