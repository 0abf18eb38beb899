//! The plant's viscous joint damping ([`Model::joint_damping`](super::Model::joint_damping)),
//! read from the model file's `joint_damping:` section: a `default` for every revolute joint and
//! per-coordinate values by name, each finite and ≥ 0.
//!
//! The damping is plant data (vdc-control.md §3.5: the published crane's joints are damped in
//! its Simscape model); nothing generated depends on it, only `vdcgen simulate --damping`.

use super::context::Ctx;
use super::error::ModelError;
use super::schema;
use super::show::shown;
use super::suggest::one_of;
use super::{Coordinate, CoordinateKind, Structure};

/// Viscous damping `τ = −c q̇` at the mechanism's joints, resolved per joint.
///
/// Every revolute joint gets the section's `default` (0 when it gives none): each triangle's
/// coordinate joint `q = offset + sign θ` and its two passive joints (the cylinder's angle at
/// its pivot `q_cylinder` and the rod's angle at the tip `q_tip`), and each drive's joint.
/// Slides get 0. A coordinate named under `coordinates:` gets its own value at its own joint
/// (a slide's in N·s/m); the passive joints keep the default.
#[derive(Debug, Clone, PartialEq)]
pub struct JointDamping {
    /// Per coordinate, in [`Model::coordinates`](super::Model::coordinates) order: the damping
    /// of its own joint, N·m·s/rad (N·s/m for a slide).
    pub coordinates: Vec<f64>,
    /// Per cylinder, in [`Model::cylinders`](super::Model::cylinders) order: its triangle's
    /// passive joints `[q_cylinder, q_tip]`, N·m·s/rad; `[0, 0]` for a cylinder that pushes a
    /// slide (it has no passive joints).
    pub passive: Vec<[f64; 2]>,
}

/// Reads and checks `joint_damping:`, when given. `structures` are the linked structures
/// (`None`: reported); `cylinders` is the number of cylinders.
pub(super) fn read(
    file: Option<&schema::JointDamping>,
    coordinates: &[Coordinate],
    structures: &[Option<Structure>],
    cylinders: usize,
    ctx: &mut Ctx,
) -> Option<JointDamping> {
    const P: &str = "joint_damping";
    let file = file?;
    let revolute =
        file.default.as_ref().map_or(0.0, |n| non_negative(ctx, n, &format!("{P}.default"), REVOLUTE));
    let mut out = JointDamping {
        coordinates: coordinates
            .iter()
            .map(|c| if c.kind == CoordinateKind::Angle { revolute } else { 0.0 })
            .collect(),
        passive: vec![[0.0; 2]; cylinders],
    };
    for s in structures.iter().flatten() {
        if let Some(p) = out.passive.get_mut(s.revolute.cylinder) {
            *p = [revolute; 2];
        }
    }
    let known: Vec<&str> = coordinates.iter().map(|c| c.name.as_str()).collect();
    for (name, n) in &file.coordinates.0 {
        let p = format!("{P}.coordinates.{name}");
        match known.iter().position(|k| k == name) {
            Some(i) => {
                let unit = match coordinates[i].kind {
                    CoordinateKind::Angle => REVOLUTE,
                    CoordinateKind::Length => "N·s/m (the slide's force is −c ẋ)",
                };
                out.coordinates[i] = non_negative(ctx, n, &p, unit);
            }
            None => {
                // Still evaluated, so that a wrong expression is reported as well.
                ctx.num(n, &p);
                ctx.error(
                    ModelError::at(&p, format!("no coordinate named `{}`", shown(name)))
                        .expected(one_of(name, &known)),
                );
            }
        }
    }
    Some(out)
}

/// The unit of a revolute joint's damping, as messages give it.
const REVOLUTE: &str = "N·m·s/rad (the joint's torque is −c q̇)";

/// A damping coefficient: finite (else reported by [`Ctx::num`]) and ≥ 0; `unit` as
/// [`REVOLUTE`].
fn non_negative(ctx: &mut Ctx, n: &schema::Num, path: &str, unit: &str) -> f64 {
    let v = ctx.num(n, path);
    if v.is_finite() && v < 0.0 {
        ctx.error(
            ModelError::at(path, format!("joint damping must not be negative, found {v}"))
                .expected(format!("a damping coefficient c ≥ 0, {unit}")),
        );
    }
    v
}

#[cfg(test)]
mod tests {
    use crate::model::Model;

    fn forestry_crane() -> String {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/models/forestry_crane.yaml");
        std::fs::read_to_string(path).unwrap()
    }

    /// The forestry crane has two drives, two triangles and two slides: the default reaches the
    /// drives', the triangles' and the triangles' passive joints, not the slides nor their
    /// cylinders; a named coordinate (an angle or a slide) gets its own value, its triangle's
    /// passive joints keep the default. Expected values written per name, independently of the
    /// coordinates' order.
    #[test]
    fn the_default_reaches_every_revolute_joint_and_names_override_it() {
        let text =
            forestry_crane() + "\njoint_damping:\n  default: 0.2\n  coordinates: { theta2: 3, x2: 50 }\n";
        let model = Model::from_str_named(&text, "forestry_crane.yaml").unwrap_or_else(|e| panic!("{e}"));
        let d = model.joint_damping.as_ref().unwrap();
        let expected =
            [("theta_s", 0.2), ("theta_r", 0.2), ("theta1", 0.2), ("theta2", 3.0), ("x1", 0.0), ("x2", 50.0)];
        assert_eq!(d.coordinates.len(), expected.len());
        for (name, c) in expected {
            let i = model.coordinates.iter().position(|k| k.name == name).unwrap();
            assert_eq!(d.coordinates[i], c, "{name}");
        }
        let passive = [("lift", [0.2; 2]), ("jib", [0.2; 2]), ("tele1", [0.0; 2]), ("tele2", [0.0; 2])];
        assert_eq!(d.passive.len(), passive.len());
        for (name, p) in passive {
            let i = model.cylinders.iter().position(|k| k.name == name).unwrap();
            assert_eq!(d.passive[i], p, "{name}");
        }
    }

    /// Without the section the model has no damping and keeps its fingerprint; with it the
    /// fingerprint changes with every value (plant data, as the cylinders' friction).
    #[test]
    fn the_section_is_optional_and_counts_in_the_fingerprint() {
        let text = forestry_crane();
        let plain = Model::from_str_named(&text, "m.yaml").unwrap();
        assert_eq!(plain.joint_damping, None);
        let with = |v: &str| {
            Model::from_str_named(&format!("{text}\njoint_damping: {{ default: {v} }}\n"), "m.yaml").unwrap()
        };
        let (a, b) = (with("0.1"), with("0.2"));
        assert_ne!(a.fingerprint, plain.fingerprint);
        assert_ne!(a.fingerprint, b.fingerprint);
        assert_eq!(a.fingerprint, with("1e-1").fingerprint, "how a number is written does not count");
        // An empty section is a section: every joint undamped.
        let empty = Model::from_str_named(&format!("{text}\njoint_damping: {{}}\n"), "m.yaml").unwrap();
        let d = empty.joint_damping.unwrap();
        assert!(d.coordinates.iter().chain(d.passive.iter().flatten()).all(|&c| c == 0.0));
    }
}
