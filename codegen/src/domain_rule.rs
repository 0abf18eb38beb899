//! The domain rule's numbers: the tolerances of the domain of the recursion (where a
//! configuration is one the machine can be in) and what each run-time check tests
//! ([`Test::fails`]). A failure is reported by both engines as the runtime's
//! [`vdcgen_runtime::DomainError`], in its words ([`vdcgen_runtime::domain`]).
//!
//! A leaf: it imports nothing of the crate, so the model validator (which checks home and the
//! declared ranges with the same tolerances as the run-time checks), the recursion's list of
//! checks over any scalar (`vdc::domain`), the generic evaluator and the emitter (which writes the
//! comparisons of [`Test::fails`] into the generated code) all read the one rule.

/// Slack of stroke limits and of triangle closure, m: far below any manufacturing tolerance,
/// far above the rounding of the loop closure at the end stops.
pub const STROKE_TOLERANCE: f64 = 1e-9;

/// Slack of coordinate comparisons (a home or a motion inside a declared range, a state's
/// coordinate inside its accepted range, [`CoordinateTest`]), rad or m.
pub const COORDINATE_TOLERANCE: f64 = 1e-9;

/// [`COORDINATE_TOLERANCE`] of generated code in single precision
/// ([`crate::emit::Precision::F32`]), rad or m. `f32` rounds a coordinate and the range end it
/// is compared with by half an ulp each: measured 2.4e-7 together (tests/f32.rs across every
/// range end of every test model; the largest at a drive's full turn, 2π, where an `f32` ulp is
/// 4.8e-7). 5e-6, 21 times that, as [`F32_STROKE_TOLERANCE`] is sized, so that `f32` never
/// refuses a coordinate `f64` accepts.
pub const F32_COORDINATE_TOLERANCE: f64 = 5e-6;

/// `|sin q|` below which a triangle counts as flat at home: the cylinder has no lever arm there.
pub const FLAT_SIN: f64 = 1e-9;

/// Smallest `|sin|` of a rod-tip angle accepted at run time: below it the rod is aligned with
/// the link and the cylinder cannot turn it.
pub const SINGULAR_SIN: f64 = 1e-6;

/// [`STROKE_TOLERANCE`] of generated code in single precision
/// ([`crate::emit::Precision::F32`]), m. `f32` moves a stroke at an end stop by up to 3.7e-7 m
/// (measured by tests/f32.rs across every range end of every test model: the coordinate
/// rounded to `f32`, then the loop closure in `f32`); 5 µm, 13 times that, so that `f32` never
/// refuses a stroke `f64` accepts, and still far below any manufacturing tolerance.
pub const F32_STROKE_TOLERANCE: f64 = 5e-6;

/// [`SINGULAR_SIN`] of generated code in single precision ([`crate::emit::Precision::F32`]).
/// `f32` moves the rod-tip sine by up to 1.6e-7 and the joint's sine (read by the branch check,
/// which has no tolerance) by up to 2.2e-7 (measured by tests/f32.rs across model.yaml's flat
/// triangle, the one range end where these checks decide). Half of [`SINGULAR_SIN`] leaves
/// 5e-7, three times the first, so that `f32` never refuses an alignment `f64` accepts; a state
/// `f64` accepts has a rod-tip sine of at least 1e-6, so its joint sine is far from the 2.2e-7
/// that could flip the branch check.
pub const F32_SINGULAR_SIN: f64 = SINGULAR_SIN / 2.0;

/// The test of a state's coordinate against its accepted range
/// ([`crate::vdc::domain::accepted_ranges`]), applied to the input before the loop closure (so
/// nothing is computed for a refused state) by every function of both engines and by the
/// controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoordinateTest {
    /// Smallest value of the range, rad or m.
    pub min: f64,
    /// Largest value of the range, rad or m.
    pub max: f64,
}

impl CoordinateTest {
    /// Whether `value` fails: it lies outside `[min − COORDINATE_TOLERANCE, max +
    /// COORDINATE_TOLERANCE]` (a NaN does; the finite checks come first). The comparison the
    /// emitter writes into the generated code, term for term.
    pub fn fails(self, value: f64) -> bool {
        !(self.min - COORDINATE_TOLERANCE..=self.max + COORDINATE_TOLERANCE).contains(&value)
    }
}

/// The inputs an overflowing result is blamed on, in the order [`largest_input`] reads them:
/// positions cannot overflow (they enter through sines and bounded strokes), so a result that
/// is not finite comes from a rate, an acceleration, the wrench or a runtime parameter.
pub const BLAMED_INPUTS: [&str; 4] = ["theta_dot", "theta_ddot", "wrench", "parameters"];

/// The input element of largest magnitude (`what`, index, value), the first of equals, in the
/// order given; `None` when every one is zero. Both engines name it when a result overflows,
/// with the same rule (the generated code writes this loop), so both report the same input.
pub fn largest_input<'a>(
    inputs: impl IntoIterator<Item = (&'static str, &'a [f64])>,
) -> Option<(&'static str, usize, f64)> {
    vdcgen_runtime::domain::largest_input(inputs)
}

/// Which check failed: one variant of the runtime's [`vdcgen_runtime::DomainError`] each (the
/// error of both engines).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A cylinder outside its stroke.
    Stroke,
    /// A triangle on the other assembly branch than at home.
    Branch,
    /// A rod aligned with its link.
    Singular,
}

impl Kind {
    /// Every kind, in the order of [`crate::vdc::domain::checks`].
    pub const ALL: [Kind; 3] = [Kind::Stroke, Kind::Branch, Kind::Singular];
}

/// What one check tests, with the bound it compares against.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Test {
    /// The stroke lies in `[−STROKE_TOLERANCE, max + STROKE_TOLERANCE]`; a NaN does not.
    Stroke {
        /// The cylinder's stroke, m.
        max: f64,
    },
    /// `sin q` has the sign of home's, `branch` (±1); a NaN passes.
    Branch {
        /// +1 or −1.
        branch: f64,
    },
    /// `|sin qi2| ≥ SINGULAR_SIN`; a NaN passes.
    Singular,
}

impl Test {
    /// Which check this is.
    pub fn kind(self) -> Kind {
        match self {
            Test::Stroke { .. } => Kind::Stroke,
            Test::Branch { .. } => Kind::Branch,
            Test::Singular => Kind::Singular,
        }
    }

    /// Whether `value` fails. These are the comparisons the emitter writes into the generated
    /// code, term for term, so both engines refuse exactly the same states.
    pub fn fails(self, value: f64) -> bool {
        match self {
            Test::Stroke { max } => !(-STROKE_TOLERANCE..=max + STROKE_TOLERANCE).contains(&value),
            Test::Branch { branch } if branch > 0.0 => value <= 0.0,
            Test::Branch { .. } => value >= 0.0,
            Test::Singular => value > -SINGULAR_SIN && value < SINGULAR_SIN,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tests_refuse_what_they_should() {
        let stroke = Test::Stroke { max: 0.5 };
        assert!(!stroke.fails(0.0) && !stroke.fails(0.5) && !stroke.fails(-STROKE_TOLERANCE));
        assert!(stroke.fails(-2e-9) && stroke.fails(0.5 + 2e-9) && stroke.fails(f64::NAN));
        let up = Test::Branch { branch: 1.0 };
        let down = Test::Branch { branch: -1.0 };
        assert!(!up.fails(0.1) && up.fails(0.0) && up.fails(-0.1) && !up.fails(f64::NAN));
        assert!(!down.fails(-0.1) && down.fails(0.0) && down.fails(0.1) && !down.fails(f64::NAN));
        let s = Test::Singular;
        assert!(s.fails(0.0) && s.fails(9e-7) && s.fails(-9e-7));
        assert!(!s.fails(SINGULAR_SIN) && !s.fails(-SINGULAR_SIN) && !s.fails(f64::NAN));
    }

    #[test]
    fn coordinates_are_compared_with_their_slack() {
        let t = CoordinateTest { min: -0.5, max: 2.0 };
        let half = 0.5 * COORDINATE_TOLERANCE;
        assert!(!t.fails(-0.5) && !t.fails(2.0) && !t.fails(-0.5 - half) && !t.fails(2.0 + half));
        assert!(t.fails(-0.5 - 2.0 * COORDINATE_TOLERANCE) && t.fails(2.0 + 2.0 * COORDINATE_TOLERANCE));
        assert!(t.fails(f64::NAN) && t.fails(45.0) && t.fails(f64::INFINITY));
    }

    /// The words of the evaluator's errors (the runtime's type with `String` names).
    #[test]
    fn messages_read_as_before() {
        type DomainError = vdcgen_runtime::DomainError<f64, String>;
        let name = || "lift".to_string();
        let stroke = DomainError::StrokeOutOfRange {
            cylinder: 0,
            name: name(),
            stroke: 0.6,
            max: 0.59,
            coordinate: 0,
            coordinate_name: "theta1".into(),
            theta: 2.5,
            range: [-0.16126, 2.0735],
            unit: "rad",
        };
        assert_eq!(
            stroke.to_string(),
            "cylinder `lift` stroke 0.600000 m is outside [0, 0.59] m: coordinate `theta1` = 2.5 rad \
             must lie in [-0.1613, 2.0735] rad"
        );
        assert_eq!(
            DomainError::Branch { cylinder: 0, name: name(), sin: 0.25 }.to_string(),
            "cylinder `lift`: the configuration is on the other assembly branch of its triangle \
             (sin q = 2.500e-1, home has the opposite sign)"
        );
        assert_eq!(
            DomainError::Singular { cylinder: 0, name: name(), sin: 1e-7 }.to_string(),
            "cylinder `lift` is singular: its rod is aligned with the link (sin q = 1.00e-7)"
        );
        let too_large =
            DomainError::TooLarge { what: "theta_dot", index: 0, value: 1e200, result: "actuator_forces" };
        assert_eq!(
            too_large.to_string(),
            "theta_dot[0] = 1e200 is too large: the actuator_forces overflow f64 arithmetic"
        );
    }

    #[test]
    fn the_largest_input_is_blamed() {
        let (rates, wrench) = ([0.5, -1e200, 0.0], [1e3, 0.0, 0.0, 0.0, 0.0, 0.0]);
        let inputs = [("theta_dot", &rates[..]), ("wrench", &wrench[..])];
        assert_eq!(largest_input(inputs), Some(("theta_dot", 1, -1e200)));
        assert_eq!(largest_input([("wrench", &[0.0, 2.0, -2.0][..])]), Some(("wrench", 1, 2.0)));
        assert_eq!(largest_input([("theta_dot", &[0.0; 3][..])]), None);
    }
}
