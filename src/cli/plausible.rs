//! Plausibility limits on the rates and accelerations given on the command line: beyond them
//! the numbers are still evaluated (exit 0), with a warning on standard error, since they are
//! more likely a unit mistake or a typo than a motion of a hydraulic manipulator.

use vdcgen::codegen::model::{CoordinateKind, Model};

/// Largest plausible rate of an angle, rad/s (about 570 °/s; hydraulic booms move at about
/// 1 rad/s).
pub const ANGLE_RATE: f64 = 10.0;
/// Largest plausible angular acceleration, rad/s².
pub const ANGLE_ACCELERATION: f64 = 100.0;
/// Largest plausible stroke rate, m/s (hydraulic cylinders run at up to about 1 m/s).
pub const LENGTH_RATE: f64 = 2.0;
/// Largest plausible stroke acceleration, m/s².
pub const LENGTH_ACCELERATION: f64 = 20.0;

/// The warnings for `values` (`what` is `theta_dot` or `theta_ddot`, `order` 1 or 2), one per
/// coordinate beyond its limit, without the `warning: ` prefix.
pub fn warnings(model: &Model, what: &str, order: usize, values: &[f64]) -> Vec<String> {
    let mut out = Vec::new();
    for (i, (c, &v)) in model.coordinates.iter().zip(values).enumerate() {
        let (limit, unit) = match (c.kind, order) {
            (CoordinateKind::Angle, 1) => (ANGLE_RATE, "rad/s"),
            (CoordinateKind::Angle, _) => (ANGLE_ACCELERATION, "rad/s²"),
            (CoordinateKind::Length, 1) => (LENGTH_RATE, "m/s"),
            (CoordinateKind::Length, _) => (LENGTH_ACCELERATION, "m/s²"),
        };
        if v.abs() > limit {
            let v = if v.abs() < 1e6 { format!("{v}") } else { format!("{v:e}") };
            out.push(format!(
                "{what}[{i}] = {v} {unit} (`{}`) is beyond the plausible {limit} {unit} of a \
                 hydraulic manipulator: is it a unit mistake?",
                c.name
            ));
        }
    }
    out
}

/// Prints the warnings of the rates and accelerations on standard error.
pub fn warn(model: &Model, theta_dot: &[f64], theta_ddot: &[f64]) {
    let rates = warnings(model, "theta_dot", 1, theta_dot);
    for w in rates.into_iter().chain(warnings(model, "theta_ddot", 2, theta_ddot)) {
        eprintln!("warning: {w}");
    }
}

/// Prints the warnings of a motion's peak rates and accelerations (per coordinate, the sample
/// of largest magnitude), once per coordinate.
pub fn warn_peaks(model: &Model, theta_dot: &[Vec<f64>], theta_ddot: &[Vec<f64>]) {
    let peak = |samples: &[Vec<f64>]| -> Vec<f64> {
        let mut p = vec![0.0f64; model.coordinates.len()];
        for s in samples {
            for (p, &v) in p.iter_mut().zip(s) {
                if v.abs() > p.abs() {
                    *p = v;
                }
            }
        }
        p
    };
    let rates = warnings(model, "peak theta_dot", 1, &peak(theta_dot));
    for w in rates.into_iter().chain(warnings(model, "peak theta_ddot", 2, &peak(theta_ddot))) {
        eprintln!("warning: {w}");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_values_beyond_the_limits_are_warned_about() {
        let model = Model::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/model.yaml")).unwrap();
        assert!(warnings(&model, "theta_dot", 1, &[10.0, -10.0, 2.0]).is_empty());
        let w = warnings(&model, "theta_dot", 1, &[0.0, -11.0, 2.5]);
        assert_eq!(w.len(), 2);
        assert!(w[0].starts_with("theta_dot[1] = -11 rad/s"), "{}", w[0]);
        assert!(w[1].contains("m/s"), "{}", w[1]);
        let w = warnings(&model, "theta_ddot", 2, &[1e160, 1e160, 0.0]);
        assert_eq!(w.len(), 2);
        assert!(w[0].starts_with("theta_ddot[0] = 1e160 rad/s²"), "{}", w[0]);
    }
}
