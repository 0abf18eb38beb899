//! The controller's refusals: [`ControlError`] and its words (vdc-control.md, the fail-safe
//! rule): before a tick every measurement and reference value is finite, every pressure and
//! coordinate in its range; after it every command and next-state value is finite. On an error
//! the state is not advanced and the safe command (valves centred) applies.

use crate::real::Real;
use core::fmt;

/// The input groups a [`ControlError`] names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ControlGroup {
    /// The measurement (sensors).
    Measurement,
    /// The reference (joint or Cartesian).
    Reference,
}

impl ControlGroup {
    /// The group's name in messages.
    pub fn name(self) -> &'static str {
        match self {
            ControlGroup::Measurement => "measurement",
            ControlGroup::Reference => "reference",
        }
    }
}

/// Why a controller tick was refused: the state is unchanged and the safe command applies.
/// `R` is the generated code's number type. Not `#[non_exhaustive]`: the engines of vdcgen
/// match every variant, so a new one is a new major version.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ControlError<R = f64> {
    /// An input value is NaN or infinite.
    NonFinite {
        /// Measurement or reference.
        group: ControlGroup,
        /// The field.
        field: &'static str,
        /// Index in it (row-major).
        index: usize,
        /// The value.
        value: R,
    },
    /// A pressure or coordinate is outside its valid range.
    OutOfRange {
        /// Measurement.
        group: ControlGroup,
        /// The field.
        field: &'static str,
        /// Index in it.
        index: usize,
        /// The value.
        value: R,
        /// Smallest valid value.
        min: R,
        /// Largest valid value.
        max: R,
    },
    /// The tick computed a command value that is not finite (an input too large for the
    /// arithmetic, or a singular Cartesian Jacobian without damping).
    NonFiniteCommand {
        /// The command field.
        field: &'static str,
        /// Index in it.
        index: usize,
        /// The value.
        value: R,
    },
    /// The tick computed a next-state value that is not finite (an input too large for the
    /// arithmetic); the state is kept as it was.
    NonFiniteState {
        /// The controller state's field.
        field: &'static str,
        /// Index in it.
        index: usize,
        /// The value.
        value: R,
    },
}

impl<R: Real> fmt::Display for ControlError<R> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            ControlError::NonFinite { group, field, index, value } => {
                write_non_finite(f, group.name(), field, index, value)
            }
            ControlError::OutOfRange { group, field, index, value, min, max } => {
                write_out_of_range(f, group.name(), field, index, value, [min, max])
            }
            ControlError::NonFiniteCommand { field, index, value } => {
                write_non_finite_command(f, field, index, value)
            }
            ControlError::NonFiniteState { field, index, value } => {
                write_non_finite_state(f, field, index, value)
            }
        }
    }
}

/// `?` into `Box<dyn Error>` works, with or without `std`.
impl<R: Real> core::error::Error for ControlError<R> {}

/// The message of [`ControlError::NonFinite`] (`group` by its name).
pub fn write_non_finite<R: Real>(
    f: &mut fmt::Formatter<'_>,
    group: &str,
    field: &str,
    index: usize,
    value: R,
) -> fmt::Result {
    write!(f, "{group} {field}[{index}] is not finite ({value})")
}

/// The message of [`ControlError::OutOfRange`]: `value` outside `[min, max]`.
pub fn write_out_of_range<R: Real>(
    f: &mut fmt::Formatter<'_>,
    group: &str,
    field: &str,
    index: usize,
    value: R,
    [min, max]: [R; 2],
) -> fmt::Result {
    write!(f, "{group} {field}[{index}] = {value} is outside [{min}, {max}]")
}

/// The message of [`ControlError::NonFiniteCommand`].
pub fn write_non_finite_command<R: Real>(
    f: &mut fmt::Formatter<'_>,
    field: &str,
    index: usize,
    value: R,
) -> fmt::Result {
    write!(f, "command {field}[{index}] is not finite ({value}): the safe command applies")
}

/// The message of [`ControlError::NonFiniteState`].
pub fn write_non_finite_state<R: Real>(
    f: &mut fmt::Formatter<'_>,
    field: &str,
    index: usize,
    value: R,
) -> fmt::Result {
    write!(f, "state {field}[{index}] would not be finite ({value}): an input is too large")
}

/// Whether every value is finite (no early exit, so the loop vectorizes).
#[inline]
pub fn all_finite<R: Real>(values: &[R]) -> bool {
    values.iter().fold(true, |ok, v| ok & v.finite())
}
