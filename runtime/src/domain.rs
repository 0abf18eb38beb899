//! The domain of a model's functions: [`DomainError`], its words, and the finiteness checks
//! around every generated function.
//!
//! The messages are written here once, in `Display`, for the generated code and for the generic
//! evaluator (which returns this type with its names as `String`s), so both engines report a
//! refused state in the same words.

use crate::real::Real;
use core::fmt;

/// Why a state cannot be evaluated: the error of every generated model function.
///
/// Model-specific words (cylinder and coordinate names, the stroke, the coordinate's range)
/// are filled in by the generated code from its constants, so the message names them without
/// any table lookup and the type does not depend on the model. `R` is the generated code's
/// number type (`f64`, or `f32` for code generated in single precision). `S` holds the model's
/// names (of cylinders and coordinates): the generated code's are `&'static str` constants; the
/// generic evaluator of vdcgen, which reads its model at run time, holds them as `String`s and
/// returns this same type. Not `#[non_exhaustive]`: the engines and the C ABI of vdcgen match
/// every variant, so a new one is a new major version.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DomainError<R = f64, S = &'static str> {
    /// An input is NaN or infinite.
    NonFinite {
        /// The input: a `State` field (`theta`, `theta_dot`, `theta_ddot`, `wrench`,
        /// `parameters`) or an argument (`actuators`).
        what: &'static str,
        /// Index in it.
        index: usize,
        /// The value.
        value: R,
    },
    /// A result is not finite: an input too large for the arithmetic (or a mass matrix that is
    /// not positive definite, in `forward_dynamics`).
    NonFiniteResult {
        /// The result: `d_theta`, `mass_matrix`, `theta_ddot`, `regressor`, …
        what: &'static str,
        /// Index in it, row-major for a matrix.
        index: usize,
    },
    /// A cylinder force or drive torque is not finite: input `what[index] = value`, the rate,
    /// acceleration, wrench or parameter of largest magnitude, is too large for the arithmetic.
    TooLarge {
        /// The `State` field: `theta_dot`, `theta_ddot`, `wrench` or `parameters`.
        what: &'static str,
        /// Index in it.
        index: usize,
        /// Its value.
        value: R,
        /// The outputs that are not finite: `actuator_forces` or `actuator_torques`.
        result: &'static str,
    },
    /// Coordinate `coordinate` lies outside its range (the model's `COORDINATE_RANGES`, with
    /// the slack `COORDINATE_TOLERANCE`): checked before anything is computed, so an angle given
    /// in degrees is refused instead of wrapping onto one where the strokes fit. The message
    /// names the likely unit mistake (degrees for radians, millimetres for metres).
    CoordinateOutOfRange {
        /// Coordinate index, in the model's `COORDINATE_NAMES` order.
        coordinate: usize,
        /// Its name.
        name: S,
        /// Its value in the state refused, rad or m.
        value: R,
        /// The range it must lie in, rad or m.
        range: [R; 2],
        /// `rad` or `m`.
        unit: &'static str,
    },
    /// The configuration drives cylinder `cylinder` outside its stroke.
    StrokeOutOfRange {
        /// Cylinder index, in the model's `CYLINDER_NAMES` order.
        cylinder: usize,
        /// Its name.
        name: S,
        /// The stroke the configuration needs, m.
        stroke: R,
        /// The cylinder's stroke, m.
        max: R,
        /// The coordinate the stroke follows (the model's `STROKE_COORDINATES[cylinder]`).
        coordinate: usize,
        /// Its name.
        coordinate_name: S,
        /// Its value in the state refused, rad or m.
        theta: R,
        /// Its values over which the stroke fits, rad or m (the model's `STROKE_RANGES`).
        range: [R; 2],
        /// `rad` or `m`.
        unit: &'static str,
    },
    /// The triangle of cylinder `cylinder` is assembled the other way round than at home.
    Branch {
        /// Cylinder index, in `CYLINDER_NAMES` order.
        cylinder: usize,
        /// Its name.
        name: S,
        /// Sine of the joint angle `q`.
        sin: R,
    },
    /// The rod of cylinder `cylinder` is aligned with its link: the cylinder cannot turn it.
    Singular {
        /// Cylinder index, in `CYLINDER_NAMES` order.
        cylinder: usize,
        /// Its name.
        name: S,
        /// Sine of the rod-tip angle.
        sin: R,
    },
}

impl<R: Real, S: AsRef<str>> fmt::Display for DomainError<R, S> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DomainError::NonFinite { what, index, value } => write_non_finite(f, what, *index, *value),
            DomainError::NonFiniteResult { what, index } => write_non_finite_result(f, what, *index, R::NAME),
            DomainError::TooLarge { what, index, value, result } => {
                write_too_large(f, what, *index, *value, result, R::NAME)
            }
            DomainError::CoordinateOutOfRange { name, value, range, unit, .. } => {
                write_coordinate(f, name.as_ref(), *value, *range, unit)
            }
            DomainError::StrokeOutOfRange {
                name, stroke, max, coordinate_name, theta, range, unit, ..
            } => {
                write_stroke(f, name.as_ref(), *stroke, *max, coordinate_name.as_ref(), *theta, *range, unit)
            }
            DomainError::Branch { name, sin, .. } => write_branch(f, name.as_ref(), *sin),
            DomainError::Singular { name, sin, .. } => write_singular(f, name.as_ref(), *sin),
        }
    }
}

impl<R, S> DomainError<R, S> {
    /// The same error with its model names converted by `f`: `map_names(String::from)` turns
    /// a generated function's error into the generic evaluator's, to compare the two.
    pub fn map_names<T>(self, mut f: impl FnMut(S) -> T) -> DomainError<R, T> {
        match self {
            DomainError::NonFinite { what, index, value } => DomainError::NonFinite { what, index, value },
            DomainError::NonFiniteResult { what, index } => DomainError::NonFiniteResult { what, index },
            DomainError::TooLarge { what, index, value, result } => {
                DomainError::TooLarge { what, index, value, result }
            }
            DomainError::CoordinateOutOfRange { coordinate, name, value, range, unit } => {
                DomainError::CoordinateOutOfRange { coordinate, name: f(name), value, range, unit }
            }
            DomainError::StrokeOutOfRange {
                cylinder,
                name,
                stroke,
                max,
                coordinate,
                coordinate_name,
                theta,
                range,
                unit,
            } => DomainError::StrokeOutOfRange {
                cylinder,
                name: f(name),
                stroke,
                max,
                coordinate,
                coordinate_name: f(coordinate_name),
                theta,
                range,
                unit,
            },
            DomainError::Branch { cylinder, name, sin } => {
                DomainError::Branch { cylinder, name: f(name), sin }
            }
            DomainError::Singular { cylinder, name, sin } => {
                DomainError::Singular { cylinder, name: f(name), sin }
            }
        }
    }
}

/// `?` into `Box<dyn Error>` works, with or without `std`.
impl<R: Real, S: AsRef<str> + fmt::Debug> core::error::Error for DomainError<R, S> {}

/// The message of [`DomainError::NonFinite`]: input `what[index]` is `value`.
pub fn write_non_finite<R: Real>(
    f: &mut fmt::Formatter<'_>,
    what: &str,
    index: usize,
    value: R,
) -> fmt::Result {
    write!(f, "{what}[{index}] is not finite ({value})")
}

/// The message of [`DomainError::NonFiniteResult`]: result `what[index]` (row-major for a
/// matrix) in arithmetic of type `ty` (`"f64"`, `"f32"`).
pub fn write_non_finite_result(
    f: &mut fmt::Formatter<'_>,
    what: &str,
    index: usize,
    ty: &str,
) -> fmt::Result {
    write!(f, "result {what}[{index}] is not finite: an input is too large for {ty} arithmetic")
}

/// The message of [`DomainError::TooLarge`]: input `what[index] = value` made the outputs
/// `result` overflow arithmetic of type `ty`.
pub fn write_too_large<R: Real>(
    f: &mut fmt::Formatter<'_>,
    what: &str,
    index: usize,
    value: R,
    result: &str,
    ty: &str,
) -> fmt::Result {
    write!(f, "{what}[{index}] = {value:e} is too large: the {result} overflow {ty} arithmetic")
}

/// The message of [`DomainError::CoordinateOutOfRange`]: coordinate `name` = `value` (`unit`,
/// `rad` or `m`) is outside `range`, with the likely mistake when there is one ([`unit_mistake`]).
pub fn write_coordinate<R: Real>(
    f: &mut fmt::Formatter<'_>,
    name: &str,
    value: R,
    range: [R; 2],
    unit: &str,
) -> fmt::Result {
    let [lo, hi] = range;
    write!(f, "coordinate `{name}` = {value} {unit} is outside its range [{lo:.4}, {hi:.4}] {unit}")?;
    let range = [lo.to_f64(), hi.to_f64()];
    match unit_mistake(value.to_f64(), range, unit) {
        Some(UnitMistake::Degrees { radians }) => {
            write!(f, ": did you give degrees? {value}° is {radians:.4} rad")
        }
        Some(UnitMistake::Millimetres { metres }) => {
            write!(f, ": did you give millimetres? {value} mm is {metres} m")
        }
        None => Ok(()),
    }
}

/// The likely unit mistake behind a coordinate outside its range ([`unit_mistake`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum UnitMistake {
    /// An angle given in degrees: its value in radians.
    Degrees {
        /// The value read as degrees, in radians.
        radians: f64,
    },
    /// A length given in millimetres: its value in metres.
    Millimetres {
        /// The value read as millimetres, in metres.
        metres: f64,
    },
}

/// The likely mistake behind coordinate value `value` outside `range` (`unit` `rad` or `m`): an
/// angle beyond a full turn whose value in degrees lies in the range, or a length of 10 m or
/// more whose value in millimetres does. `None` when neither reading fits.
pub fn unit_mistake(value: f64, [lo, hi]: [f64; 2], unit: &str) -> Option<UnitMistake> {
    let inside = |v: f64| v >= lo && v <= hi;
    match unit {
        "rad" if value.abs() > core::f64::consts::TAU && inside(value.to_radians()) => {
            Some(UnitMistake::Degrees { radians: value.to_radians() })
        }
        "m" if value.abs() >= 10.0 && inside(value / 1e3) => {
            Some(UnitMistake::Millimetres { metres: value / 1e3 })
        }
        _ => None,
    }
}

/// The message of [`DomainError::StrokeOutOfRange`]: cylinder `cylinder` needs `stroke` of
/// `max`; coordinate `coordinate` = `theta` must lie in `range`.
#[allow(clippy::too_many_arguments)] // the words of one message, each a field of the variant
pub fn write_stroke<R: Real>(
    f: &mut fmt::Formatter<'_>,
    cylinder: &str,
    stroke: R,
    max: R,
    coordinate: &str,
    theta: R,
    range: [R; 2],
    unit: &str,
) -> fmt::Result {
    let [lo, hi] = range;
    write!(
        f,
        "cylinder `{cylinder}` stroke {stroke:.6} m is outside [0, {max}] m: \
         coordinate `{coordinate}` = {theta} {unit} must lie in [{lo:.4}, {hi:.4}] {unit}"
    )
}

/// The message of [`DomainError::Branch`].
pub fn write_branch<R: Real>(f: &mut fmt::Formatter<'_>, cylinder: &str, sin: R) -> fmt::Result {
    write!(
        f,
        "cylinder `{cylinder}`: the configuration is on the other assembly branch of its triangle \
         (sin q = {sin:.3e}, home has the opposite sign)"
    )
}

/// The message of [`DomainError::Singular`].
pub fn write_singular<R: Real>(f: &mut fmt::Formatter<'_>, cylinder: &str, sin: R) -> fmt::Result {
    write!(f, "cylinder `{cylinder}` is singular: its rod is aligned with the link (sin q = {sin:.2e})")
}

/// `Ok` when every value of every input `(name, values)` is finite; else
/// [`DomainError::NonFinite`] naming the first that is not (inputs in the order given).
#[inline]
pub fn check_finite<R: Real>(inputs: &[(&'static str, &[R])]) -> Result<(), DomainError<R>> {
    for &(what, values) in inputs {
        for (index, &value) in values.iter().enumerate() {
            if !value.finite() {
                return Err(DomainError::NonFinite { what, index, value });
            }
        }
    }
    Ok(())
}

/// The input element of largest magnitude `(what, index, value)`, the first of equals, in the
/// order given; `None` when every one is zero (or NaN). The rule both engines use to name the
/// input an overflowing result is blamed on.
pub fn largest_input<'a, R: Real + 'a>(
    inputs: impl IntoIterator<Item = (&'static str, &'a [R])>,
) -> Option<(&'static str, usize, R)> {
    let mut worst: Option<(&'static str, usize, R)> = None;
    for (what, values) in inputs {
        for (index, &value) in values.iter().enumerate() {
            let bound = worst.map_or(R::ZERO, |w| w.2.abs_bits());
            if value.abs_bits() > bound {
                worst = Some((what, index, value));
            }
        }
    }
    worst
}

/// The error of outputs `result` whose element `index` is not finite: [`DomainError::TooLarge`]
/// naming the [`largest_input`] of `inputs`, or [`DomainError::NonFiniteResult`] naming the
/// result itself when every input is zero.
#[cold]
#[inline(never)]
pub fn too_large<R: Real>(
    inputs: &[(&'static str, &[R])],
    result: &'static str,
    index: usize,
) -> DomainError<R> {
    match largest_input(inputs.iter().copied()) {
        Some((what, index, value)) => DomainError::TooLarge { what, index, value, result },
        None => DomainError::NonFiniteResult { what: result, index },
    }
}

/// Index of the first value of `values` that is not finite.
#[inline]
pub fn first_non_finite<R: Real>(values: &[R]) -> Option<usize> {
    values.iter().position(|v| !v.finite())
}

/// `Ok` when every value of result `what` (row-major) is finite; else
/// [`DomainError::NonFiniteResult`] naming the first that is not.
#[inline]
pub fn check_results<R: Real>(what: &'static str, values: &[R]) -> Result<(), DomainError<R>> {
    match first_non_finite(values) {
        Some(index) => Err(DomainError::NonFiniteResult { what, index }),
        None => Ok(()),
    }
}

/// The model's words a [`DomainError`] names, as the generated code's constants hold them (one
/// `const` of this type per generated model): the errors of the domain checks are built from
/// it by cylinder index, on the cold path only.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Words<R: 'static = f64> {
    /// Cylinder names, in force order.
    pub cylinder_names: &'static [&'static str],
    /// Stroke of every cylinder, m.
    pub stroke_limits: &'static [R],
    /// Per cylinder, the coordinate its stroke follows (index into `coordinate_names`).
    pub stroke_coordinates: &'static [usize],
    /// Per cylinder, `[min, max]` of that coordinate over which its stroke fits.
    pub stroke_ranges: &'static [[R; 2]],
    /// Coordinate names, in state order.
    pub coordinate_names: &'static [&'static str],
    /// Unit of every coordinate: `"rad"` or `"m"`.
    pub coordinate_units: &'static [&'static str],
    /// Per coordinate, `[min, max]` it must lie in (the model's `COORDINATE_RANGES`).
    pub coordinate_ranges: &'static [[R; 2]],
}

impl<R: Real> Words<R> {
    fn name(&self, cylinder: usize) -> &'static str {
        self.cylinder_names.get(cylinder).copied().unwrap_or("?")
    }

    /// [`DomainError::CoordinateOutOfRange`] of coordinate `coordinate` given as `value` (an
    /// index outside the tables names `?` and NaN rather than panic).
    #[cold]
    #[inline(never)]
    pub fn coordinate(&self, coordinate: usize, value: R) -> DomainError<R> {
        DomainError::CoordinateOutOfRange {
            coordinate,
            name: self.coordinate_names.get(coordinate).copied().unwrap_or("?"),
            value,
            range: self.coordinate_ranges.get(coordinate).copied().unwrap_or([R::NAN; 2]),
            unit: self.coordinate_units.get(coordinate).copied().unwrap_or("?"),
        }
    }

    /// [`DomainError::StrokeOutOfRange`] of `cylinder` needing `stroke`, at coordinates `theta`
    /// (an index outside the tables names `?` and NaN rather than panic).
    #[cold]
    #[inline(never)]
    pub fn stroke(&self, cylinder: usize, stroke: R, theta: &[R]) -> DomainError<R> {
        let coordinate = self.stroke_coordinates.get(cylinder).copied().unwrap_or(usize::MAX);
        DomainError::StrokeOutOfRange {
            cylinder,
            name: self.name(cylinder),
            stroke,
            max: self.stroke_limits.get(cylinder).copied().unwrap_or(R::NAN),
            coordinate,
            coordinate_name: self.coordinate_names.get(coordinate).copied().unwrap_or("?"),
            theta: theta.get(coordinate).copied().unwrap_or(R::NAN),
            range: self.stroke_ranges.get(cylinder).copied().unwrap_or([R::NAN; 2]),
            unit: self.coordinate_units.get(coordinate).copied().unwrap_or("?"),
        }
    }

    /// [`DomainError::Branch`] of `cylinder`, whose joint angle has sine `sin`.
    #[cold]
    #[inline(never)]
    pub fn branch(&self, cylinder: usize, sin: R) -> DomainError<R> {
        DomainError::Branch { cylinder, name: self.name(cylinder), sin }
    }

    /// [`DomainError::Singular`] of `cylinder`, whose rod-tip angle has sine `sin`.
    #[cold]
    #[inline(never)]
    pub fn singular(&self, cylinder: usize, sin: R) -> DomainError<R> {
        DomainError::Singular { cylinder, name: self.name(cylinder), sin }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const WORDS: Words = Words {
        cylinder_names: &["lift", "tilt"],
        stroke_limits: &[0.5, 0.4],
        stroke_coordinates: &[0, 1],
        stroke_ranges: &[[-0.5, 1.0], [-2.0, -1.0]],
        coordinate_names: &["q1", "q2"],
        coordinate_units: &["rad", "rad"],
        coordinate_ranges: &[[-0.5, 1.0], [-2.0, -1.0]],
    };

    /// The messages, written out here by hand (the generic evaluator's tests compare its own
    /// messages with the generated code's).
    #[test]
    fn messages() {
        let e = WORDS.stroke(1, 0.45, &[0.0, -0.5]);
        assert_eq!(
            e.to_string(),
            "cylinder `tilt` stroke 0.450000 m is outside [0, 0.4] m: coordinate `q2` = -0.5 rad \
             must lie in [-2.0000, -1.0000] rad"
        );
        assert_eq!(
            WORDS.branch(0, -0.01).to_string(),
            "cylinder `lift`: the configuration is on the other assembly branch of its triangle \
             (sin q = -1.000e-2, home has the opposite sign)"
        );
        assert_eq!(
            WORDS.singular(0, 1e-7f64).to_string(),
            "cylinder `lift` is singular: its rod is aligned with the link (sin q = 1.00e-7)"
        );
        let e: DomainError<f32> = DomainError::NonFiniteResult { what: "mass_matrix", index: 4 };
        assert_eq!(
            e.to_string(),
            "result mass_matrix[4] is not finite: an input is too large for f32 arithmetic"
        );
        // A coordinate outside its range, with the likely unit mistake when there is one.
        assert_eq!(
            WORDS.coordinate(0, 45.0).to_string(),
            "coordinate `q1` = 45 rad is outside its range [-0.5000, 1.0000] rad: did you give \
             degrees? 45° is 0.7854 rad"
        );
        // 100 rad is beyond a full turn, but 100° is outside the range too: no hint.
        assert_eq!(
            WORDS.coordinate(0, 100.0).to_string(),
            "coordinate `q1` = 100 rad is outside its range [-0.5000, 1.0000] rad"
        );
        // Inside a full turn: read as radians, no hint, even where degrees would fit.
        assert!(!WORDS.coordinate(0, 6.0).to_string().contains("did you"));
        // In f32 the same words, the hint worked out in f64.
        let e: DomainError<f32> = DomainError::CoordinateOutOfRange {
            coordinate: 1,
            name: "q2",
            value: -90.0,
            range: [-2.0, -1.0],
            unit: "rad",
        };
        assert_eq!(
            e.to_string(),
            "coordinate `q2` = -90 rad is outside its range [-2.0000, -1.0000] rad: did you give degrees? \
             -90° is -1.5708 rad"
        );
        assert!(WORDS
            .coordinate(5, 1.0)
            .to_string()
            .starts_with("coordinate `?` = 1 ? is outside its range [NaN, NaN]"));
        // An index outside the tables names `?` instead of panicking.
        let e = WORDS.stroke(7, 1.0, &[]);
        assert!(matches!(e, DomainError::StrokeOutOfRange { name: "?", coordinate: usize::MAX, .. }));
        assert!(e.to_string().starts_with("cylinder `?` stroke 1.000000 m is outside [0, NaN] m"));
    }

    /// `map_names` converts the names and nothing else: every variant reads the same with
    /// `String` names, and a renamed cylinder changes the text exactly where its name was.
    #[test]
    fn names_convert_and_nothing_else() {
        let errors = [
            WORDS.stroke(1, 0.45, &[0.0, -0.5]),
            WORDS.branch(0, -0.01),
            WORDS.singular(1, 1e-7),
            WORDS.coordinate(0, 45.0),
            DomainError::NonFinite { what: "theta", index: 2, value: f64::NAN },
            DomainError::NonFiniteResult { what: "mass_matrix", index: 4 },
            DomainError::TooLarge { what: "wrench", index: 1, value: 1e300, result: "actuator_forces" },
        ];
        for e in errors {
            let owned: DomainError<f64, String> = e.map_names(String::from);
            assert_eq!(owned.to_string(), e.to_string());
            // Every other field kept: renamed, the text changes exactly where a name was.
            let renamed = owned.map_names(|s| s.replace("lift", "boom"));
            assert_eq!(renamed.to_string(), e.to_string().replace("lift", "boom"));
        }
        // Negative control: a renamed cylinder does show in the message.
        let e = WORDS.branch(0, -0.01).map_names(|_| "boom");
        assert!(e.to_string().starts_with("cylinder `boom`"), "{e}");
    }

    /// The unit hints: degrees beyond a full turn, millimetres from 10 m; negative controls
    /// either side of each threshold.
    #[test]
    fn unit_mistakes_are_named_where_the_other_unit_fits() {
        let (angle, length) = ([-0.2, 2.1], [0.0, 1.1]);
        assert_eq!(
            unit_mistake(45.0, angle, "rad"),
            Some(UnitMistake::Degrees { radians: 45f64.to_radians() })
        );
        assert_eq!(unit_mistake(-90.0, angle, "rad"), None, "-90° is outside [-0.2, 2.1] rad");
        assert_eq!(unit_mistake(6.2, [0.0, 0.2], "rad"), None, "inside a full turn");
        assert_eq!(unit_mistake(500.0, length, "m"), Some(UnitMistake::Millimetres { metres: 0.5 }));
        assert_eq!(unit_mistake(9.0, [0.0, 0.01], "m"), None, "below 10 m");
        assert_eq!(unit_mistake(5000.0, length, "m"), None, "5 m is outside [0, 1.1] m");
        assert_eq!(unit_mistake(45.0, angle, "?"), None, "no unit, no hint");
        let words = Words { coordinate_units: &["m", "m"], ..WORDS };
        assert!(words
            .coordinate(0, 500.0)
            .to_string()
            .ends_with("did you give millimetres? 500 mm is 0.5 m"));
    }

    #[test]
    fn largest_input_is_blamed() {
        let (rates, wrench) = ([0.5, -3.0], [3.0, 1.0]);
        let inputs: [(&'static str, &[f64]); 2] = [("theta_dot", &rates), ("wrench", &wrench)];
        // -3.0 and 3.0 have equal magnitude: the first is named.
        assert_eq!(largest_input(inputs), Some(("theta_dot", 1, -3.0)));
        assert_eq!(
            too_large(&inputs, "actuator_forces", 2),
            DomainError::TooLarge { what: "theta_dot", index: 1, value: -3.0, result: "actuator_forces" }
        );
        let zeros: [(&'static str, &[f64]); 1] = [("wrench", &[0.0, -0.0, f64::NAN])];
        assert_eq!(
            too_large(&zeros, "actuator_forces", 2),
            DomainError::NonFiniteResult { what: "actuator_forces", index: 2 }
        );
        assert_eq!(check_finite(&inputs), Ok(()));
        assert_eq!(
            check_finite::<f64>(&[("theta", &[0.0, f64::INFINITY])]),
            Err(DomainError::NonFinite { what: "theta", index: 1, value: f64::INFINITY })
        );
        assert_eq!(
            check_results("bias", &[1.0, f64::NAN]),
            Err(DomainError::NonFiniteResult { what: "bias", index: 1 })
        );
    }
}
