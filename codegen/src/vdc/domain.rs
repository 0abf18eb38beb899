//! The domain of the recursion: where a configuration is one the machine can be in.
//!
//! Every tolerance of the domain rule lives here, so the model validator (which checks home and
//! the declared ranges), the generic evaluator and the generated code (which check every state)
//! apply the same numbers.

/// Slack of stroke limits and of triangle closure, m: far below any manufacturing tolerance,
/// far above the rounding of the loop closure at the end stops.
pub const STROKE_TOLERANCE: f64 = 1e-9;

/// Slack of coordinate comparisons (a home or a motion inside a declared range), rad or m.
pub const COORDINATE_TOLERANCE: f64 = 1e-9;

/// `|sin q|` below which a triangle counts as flat at home: the cylinder has no lever arm there.
pub const FLAT_SIN: f64 = 1e-9;

/// Smallest `|sin|` of a rod-tip angle accepted at run time: below it the rod is aligned with
/// the link and the cylinder cannot turn it.
pub const SINGULAR_SIN: f64 = 1e-6;
