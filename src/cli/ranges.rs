//! Coordinates outside their ranges: the generic and the generated engine accept any angle
//! whose strokes fit (45 rad is 45 − 7·2π, inside the boom's range), so the program refuses
//! the coordinates the model's ranges exclude itself, naming the likely mistake (degrees for
//! radians, millimetres for metres).

use std::f64::consts::TAU;
use vdcgen::codegen::domain_rule::COORDINATE_TOLERANCE;
use vdcgen::codegen::model::{CoordinateKind, Model};

/// Per coordinate, the range the program accepts: [`Model::coordinate_ranges`], except that a
/// drive without a declared range may turn a full turn either way.
fn ranges(model: &Model) -> Vec<(f64, f64)> {
    let mut r = model.coordinate_ranges();
    for d in &model.drives {
        if model.coordinates[d.coordinate].range.is_none() {
            r[d.coordinate] = (-TAU, TAU);
        }
    }
    r
}

fn inside((lo, hi): (f64, f64), v: f64) -> bool {
    v >= lo - COORDINATE_TOLERANCE && v <= hi + COORDINATE_TOLERANCE
}

/// The likely unit mistake of coordinate `i` given as `v`, outside its range `r`: an angle
/// beyond a full turn whose value in degrees fits, or a length of 10 m or more whose value in
/// millimetres fits.
fn mistake(kind: CoordinateKind, r: (f64, f64), v: f64) -> Option<String> {
    match kind {
        CoordinateKind::Angle if v.abs() > TAU && inside(r, v.to_radians()) => {
            Some(format!("did you give degrees? {v}° is {:.4} rad", v.to_radians()))
        }
        CoordinateKind::Length if v.abs() >= 10.0 && inside(r, v / 1e3) => {
            Some(format!("did you give millimetres? {v} mm is {} m", v / 1e3))
        }
        _ => None,
    }
}

/// The hint for the first coordinate of `theta` that looks like a unit mistake, as a line to
/// append to an engine's error.
pub fn hint(model: &Model, theta: &[f64]) -> Option<String> {
    let r = ranges(model);
    model.coordinates.iter().zip(&r).zip(theta).find_map(|((c, &r), &v)| {
        let m = (!inside(r, v)).then(|| mistake(c.kind, r, v)).flatten()?;
        Some(format!("hint: {} = {v}: {m}", c.name))
    })
}

/// The error of the first coordinate of `theta` outside its range, with the likely mistake
/// when there is one; `None` when every coordinate is inside.
pub fn outside(model: &Model, theta: &[f64]) -> Option<String> {
    Ranges::of(model).outside(model, theta)
}

/// The accepted ranges of a model's coordinates, computed once (a motion checks every sample
/// without allocating).
pub struct Ranges(Vec<(f64, f64)>);

impl Ranges {
    /// The ranges of `model`'s coordinates.
    pub fn of(model: &Model) -> Self {
        Ranges(ranges(model))
    }

    /// [`outside`] with these ranges (allocates only for the error).
    pub fn outside(&self, model: &Model, theta: &[f64]) -> Option<String> {
        let r = self.0.iter().copied();
        model.coordinates.iter().zip(r).zip(theta).find_map(|((c, (lo, hi)), &v)| {
            if inside((lo, hi), v) {
                return None;
            }
            let unit = match c.kind {
                CoordinateKind::Angle => "rad",
                CoordinateKind::Length => "m",
            };
            let mut m = format!(
                "coordinate `{}` = {v} {unit} is outside its range [{lo:.4}, {hi:.4}] {unit}",
                c.name
            );
            if let Some(likely) = mistake(c.kind, (lo, hi), v) {
                m += &format!(": {likely}");
            }
            Some(m)
        })
    }
}

/// An engine's error at `theta`, with the hint of [`hint`] on a second line when there is one.
pub fn with_hint(model: &Model, theta: &[f64], error: impl std::fmt::Display) -> String {
    match hint(model, theta) {
        Some(h) => format!("{error}\n{h}"),
        None => error.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn degrees_and_millimetres_are_named() {
        let model = Model::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/model.yaml")).unwrap();
        let home = model.home();
        assert_eq!(outside(&model, &home), None);
        let m = outside(&model, &[45.0, -90.0, 0.5]).unwrap();
        assert!(
            m.starts_with(&format!("coordinate `{}` = 45 rad is outside", model.coordinates[0].name)),
            "{m}"
        );
        assert!(m.ends_with("did you give degrees? 45° is 0.7854 rad"), "{m}");
        let m = outside(&model, &[home[0], home[1], 500.0]).unwrap();
        assert!(m.ends_with("did you give millimetres? 500 mm is 0.5 m"), "{m}");
        // Outside, but no likely mistake: no hint.
        assert!(!outside(&model, &[home[0], home[1], 5.0]).unwrap().contains("did you"));
        assert_eq!(hint(&model, &[home[0], home[1], 5.0]), None);
        assert!(hint(&model, &[45.0, home[1], home[2]]).unwrap().contains("did you give degrees?"));
    }
}
