//! The controller's fail-safe rule, in one place.
//!
//! Before a tick: every measurement and reference value is finite, every pressure lies in
//! `[0, 2 × supply_pressure]` (the model's supply pressure), every coordinate inside its range
//! (the model functions' rule and slack, [`crate::vdc::domain::accepted_ranges`] and
//! [`CoordinateTest::fails`]). After it: every command value and every next-state value is
//! finite. A failure is a
//! typed [`Refusal`] (the runtime's `ControlError`) and the command to apply is [`safe_command`]: valves 0 (the spools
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
use vdcgen_runtime::ControlGroup;

/// A refusal of a tick: the runtime's type, which the generated controller returns too, so both
/// engines report a refused tick as the same value in the same words.
pub type Refusal = vdcgen_runtime::ControlError<f64>;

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
    /// The refusal of this check failing on `value`.
    pub fn error(&self, value: f64) -> Refusal {
        let (group, field, index) = (control_group(self.group), self.field, self.index);
        match self.test {
            Test::Finite => Refusal::NonFinite { group, field, index, value },
            Test::Range { min, max } | Test::Coordinate(CoordinateTest { min, max }) => {
                Refusal::OutOfRange { group, field, index, value, min, max }
            }
        }
    }
}

/// The runtime's name of an input group: [`Group::Reference`] is
/// [`ControlGroup::Reference`], every other group (the checks read only the measurement and
/// the reference) [`ControlGroup::Measurement`].
pub fn control_group(g: Group) -> ControlGroup {
    match g {
        Group::Reference => ControlGroup::Reference,
        _ => ControlGroup::Measurement,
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
pub fn check_inputs(checks: &[ControlCheck], measurement: &[f64], reference: &[f64]) -> Result<(), Refusal> {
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

/// The first command value that is not finite ([`Refusal::NonFiniteCommand`]).
pub fn check_command(layout: &ControlLayout, command: &[f64]) -> Result<(), Refusal> {
    first_non_finite(layout, Group::Command, command)
        .map_or(Ok(()), |(field, index, value)| Err(Refusal::NonFiniteCommand { field, index, value }))
}

/// The first value of the next state that is not finite ([`Refusal::NonFiniteState`]): a
/// finite but huge measurement (a rate of 1e300) can overflow a signal or a filter while the
/// command stays finite; committing it would poison every later tick.
pub fn check_state(layout: &ControlLayout, state: &[f64]) -> Result<(), Refusal> {
    first_non_finite(layout, Group::State, state)
        .map_or(Ok(()), |(field, index, value)| Err(Refusal::NonFiniteState { field, index, value }))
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

/// Why the generic controller refused a call: a slice of the wrong length (its interface is
/// flat; the generated controller's is fixed-size arrays), or a refusal of the tick itself, the
/// runtime's type. On either the state is unchanged and [`safe_command`] applies.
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
    /// The fail-safe rule refused the tick: an input not finite or out of range, or a command
    /// or next state that would not be finite.
    Refused(Refusal),
}

impl From<Refusal> for ControlError {
    fn from(e: Refusal) -> Self {
        ControlError::Refused(e)
    }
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
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ControlError::Length { group, got, expected } => {
                write!(f, "the {} has {got} values, the controller needs {expected}", group_name(*group))
            }
            ControlError::Refused(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for ControlError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            ControlError::Refused(e) => Some(e),
            ControlError::Length { .. } => None,
        }
    }
}
