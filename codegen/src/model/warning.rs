//! Warnings: numbers that are valid but implausible for a manipulator (a bore of 50 m is
//! millimetres given as metres, a home of 45 rad is degrees given as radians), and a model with
//! no bodies. The model still resolves; the warnings travel with it ([`super::Model::warnings`])
//! and are not part of its fingerprint.

use super::error::ModelError;
use std::f64::consts::TAU;
use std::fmt;

/// One warning about a model file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ModelWarning {
    /// The file, as given by the caller.
    pub file: String,
    /// 1-based line, when known.
    pub line: Option<usize>,
    /// 1-based column, when known.
    pub column: Option<usize>,
    /// Field path such as `cylinders[0].bore` (empty for the whole file).
    pub path: String,
    /// What looks wrong.
    pub message: String,
    /// The likely mistake, when there is one.
    pub hint: Option<String>,
}

impl ModelWarning {
    /// A warning at a field; the location is filled in later from the path.
    fn at(path: &str, message: String, hint: String) -> Self {
        ModelWarning {
            file: String::new(),
            line: None,
            column: None,
            path: path.into(),
            message,
            hint: Some(hint),
        }
    }
}

impl fmt::Display for ModelWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // The layout of an error (message, `-->` location, field), with `warning:` and a hint.
        let located = ModelError {
            file: self.file.clone(),
            line: self.line,
            column: self.column,
            path: self.path.clone(),
            message: self.message.clone(),
            expected: None,
        };
        let text = located.to_string();
        write!(f, "warning{}", text.strip_prefix("error").unwrap_or(&text))?;
        if let Some(h) = &self.hint {
            write!(f, "\n   = hint: {h}")?;
        }
        Ok(())
    }
}

/// Largest plausible length (segment lengths, translations, centres of mass, dead lengths), m.
pub const MAX_LENGTH: f64 = 20.0;
/// Largest plausible cylinder bore or rod diameter, m.
pub const MAX_DIAMETER: f64 = 1.0;
/// Largest plausible cylinder stroke or prismatic coordinate, m.
pub const MAX_STROKE: f64 = 10.0;
/// Largest plausible angle magnitude (homes, ranges, offsets, axis rotations), rad.
pub const MAX_ANGLE: f64 = TAU;

/// What a field holds, as far as its plausible magnitude goes.
#[derive(Clone, Copy)]
enum Magnitude {
    Length,
    Diameter,
    Stroke,
    Angle,
}

/// The magnitude a field path holds, when it has a plausible bound.
fn magnitude(path: &str) -> Option<Magnitude> {
    // The last field name, without a trailing `[k]`: `translation[2]` → `translation`.
    let field_of = |p: &str| {
        let last = p.rsplit('.').next().unwrap_or(p);
        last.split('[').next().unwrap_or(last).to_string()
    };
    let field = field_of(path);
    let holder = path.rsplit_once('.').map_or("", |(h, _)| h);
    let revolute = path.contains(".revolute.") || path.starts_with("drives[");
    Some(match field.as_str() {
        "bore" | "rod" if path.starts_with("cylinders[") => Magnitude::Diameter,
        "stroke" if path.starts_with("cylinders[") => Magnitude::Stroke,
        "pivot_to_joint" | "joint_to_tip" | "dead_length" | "rod_offset" | "stroke_offset"
        | "translation" | "com" => Magnitude::Length,
        "points" if path.starts_with("cartesian_motion.") => Magnitude::Length,
        "home" | "range" if revolute => Magnitude::Angle,
        "home" | "range" => Magnitude::Stroke,
        "offset" if holder.ends_with("joint_angle") => Magnitude::Angle,
        "x" | "y" | "z" if field_of(holder) == "rotation" => Magnitude::Angle,
        _ => return None,
    })
}

/// The warning for value `v` at `path`, when it is implausibly large for what the field holds.
pub(super) fn implausible(path: &str, v: f64) -> Option<ModelWarning> {
    let kind = magnitude(path)?;
    let (limit, what) = match kind {
        Magnitude::Length => (MAX_LENGTH, "length"),
        Magnitude::Diameter => (MAX_DIAMETER, "diameter"),
        Magnitude::Stroke => (MAX_STROKE, "stroke"),
        Magnitude::Angle => (MAX_ANGLE, "angle"),
    };
    if !v.is_finite() || v.abs() <= limit {
        return None;
    }
    let (message, hint) = match kind {
        Magnitude::Angle => (
            format!("angle {v} rad is beyond ±2π (it is {:.1}° as radians)", v.to_degrees()),
            format!("angles are in radians: did you give degrees? `{v} * deg` is {:.6} rad", v.to_radians()),
        ),
        _ => (
            format!("{what} {v} m is implausibly large (over {limit} m)"),
            format!("lengths are in metres: did you give millimetres? {v} mm is {} m", v / 1000.0),
        ),
    };
    Some(ModelWarning::at(path, message, hint))
}

/// The warning for a model without bodies.
pub(super) fn no_bodies() -> ModelWarning {
    ModelWarning::at(
        "bodies",
        "the model has no bodies: with no mass anywhere, every cylinder force and drive torque will be \
         zero except what an end-effector wrench causes"
            .into(),
        "a `bodies:` list with each link's mass, centre of mass and inertia".into(),
    )
}

#[cfg(test)]
mod tests {
    use super::implausible;

    #[test]
    fn classifies_fields_by_path() {
        for (path, v, warns) in [
            ("cylinders[0].bore", 50.0, true),
            ("cylinders[0].bore", 0.05, false),
            ("cylinders[1].rod", 1.5, true),
            ("cylinders[0].stroke", 590.0, true),
            ("cylinders[0].dead_length", 830.0, true),
            ("structures[0].revolute.home", 45.0, true),
            ("structures[0].revolute.home", -1.6, false),
            ("structures[0].revolute.range[1]", 7.0, true),
            ("structures[0].prismatic.home", 7.0, false),
            ("structures[0].prismatic[1].home", 500.0, true),
            ("structures[0].revolute.joint_angle.offset", -119.0, true),
            ("drives[0].home", 90.0, true),
            ("frames[2].rotation.z", 90.0, true),
            ("frames[2].translation[0]", 1200.0, true),
            ("bodies[1].com[1]", -25.0, true),
            ("bodies[1].mass", 5000.0, false),
            ("hydraulics.supply_pressure", 160e5, false),
        ] {
            assert_eq!(implausible(path, v).is_some(), warns, "{path} = {v}");
        }
        let w = implausible("cylinders[0].bore", 50.0).expect("a warning");
        assert!(
            w.message.contains("diameter 50 m") && w.hint.as_deref().is_some_and(|h| h.contains("0.05 m"))
        );
    }
}
