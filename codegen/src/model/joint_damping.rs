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
        file.default.as_ref().map_or(0.0, |n| non_negative(ctx, n, &format!("{P}.default"), "N·m·s/rad"));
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
                    CoordinateKind::Angle => "N·m·s/rad",
                    CoordinateKind::Length => "N·s/m (a slide)",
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

/// A damping coefficient: finite (else reported by [`Ctx::num`]) and ≥ 0.
fn non_negative(ctx: &mut Ctx, n: &schema::Num, path: &str, unit: &str) -> f64 {
    let v = ctx.num(n, path);
    if v.is_finite() && v < 0.0 {
        ctx.error(
            ModelError::at(path, format!("joint damping must not be negative, found {v}"))
                .expected(format!("a damping coefficient c ≥ 0, {unit} (the joint torque is −c q̇)")),
        );
    }
    v
}
