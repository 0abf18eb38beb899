//! Forward pass: every frame's transform, velocity, velocity derivative, gravity and world pose.
//!
//! For a frame `{B}` with parent `{A}`, `ᴬR_B = R`, `ᴬr_AB = r`:
//! `ᴮV = ᴬU_Bᵀ ᴬV + z_τ q̇` (revolute, eqs. 18, 20, 24, 34, 38, 39),
//! `ᴮV = ᴬU_Bᵀ ᴬV + x_f ẋ` (prismatic, eqs. 19, 35, 42),
//! `ᴮV = ᴬU_Bᵀ ᴬV` (fixed, eqs. 21, 41, 45).
//! The derivatives are those of the coordinate vectors (what eq. 17 multiplies by `M_A`):
//! with `R = R0·Rz(q)`, `Ṙ = R (ω_rel×)`, `ω_rel = e_z q̇` and `ṙ = e_x ẋ`,
//! `ω̇_B = Rᵀ ω̇_A − ω_rel × Rᵀ ω_A + e_z q̈` and
//! `v̇_B = Rᵀ (v̇_A + ω̇_A × r + ω_A × ṙ + r̈) − ω_rel × v_B`.

use super::{Mechanism, Workspace};
use crate::model::Joint;
use crate::scalar::Scalar;
use crate::spatial::{rot_z, Motion};
use nalgebra::Vector3;

/// Fills `rot`, `trans`, `vel`, `acc`, `gravity`, `world_rot`, `world_pos` from the joint
/// variables. The base (parent: the world) is fixed: zero velocity.
pub fn forward<S: Scalar>(mech: &Mechanism<S>, ws: &mut Workspace<S>) {
    let zero = S::zero();
    for (i, f) in mech.frames.iter().enumerate() {
        // This frame's transform and the relative motion of its joint.
        let (rot, r, r_dot, r_ddot, w_rel, w_rel_dot) = match f.joint {
            Joint::Fixed => (f.rotation, f.translation, None, None, None, None),
            Joint::Revolute(v) => {
                let j = ws.vars[v.0];
                // ᴾR_F = R0·Rz(q): R0 is the identity in triangles (folded away), a mounting
                // rotation for drives.
                let rz = rot_z(j.cos, j.sin);
                let rot = if f.identity { rz } else { f.rotation * rz };
                (rot, f.translation, None, None, Some(j.vel), Some(j.acc))
            }
            Joint::Prismatic(v) => {
                let j = ws.vars[v.0];
                let r = f.translation + Vector3::new(j.pos, zero, zero);
                (
                    f.rotation,
                    r,
                    Some(Vector3::new(j.vel, zero, zero)),
                    Some(Vector3::new(j.acc, zero, zero)),
                    None,
                    None,
                )
            }
        };
        ws.rot[i] = rot;
        ws.trans[i] = r;
        let Some(p) = f.parent else {
            // The base: fixed in the world.
            ws.vel[i] = Motion::zero();
            ws.acc[i] = Motion::zero();
            ws.gravity[i] = rot.tr_mul(&mech.gravity_w);
            ws.world_rot[i] = rot;
            ws.world_pos[i] = r;
            continue;
        };
        let (va, aa) = (ws.vel[p], ws.acc[p]);
        ws.gravity[i] = rot.tr_mul(&ws.gravity[p]);
        ws.world_pos[i] = ws.world_pos[p] + ws.world_rot[p] * r;
        ws.world_rot[i] = ws.world_rot[p] * rot;

        // ᴮV = ᴬU_Bᵀ ᴬV (+ the joint's own term).
        let mut u = va.lin + va.ang.cross(&r);
        let mut u_dot = aa.lin + aa.ang.cross(&r);
        if let (Some(rd), Some(rdd)) = (r_dot, r_ddot) {
            u += rd;
            u_dot += va.ang.cross(&rd) + rdd;
        }
        let w_parent = rot.tr_mul(&va.ang);
        let mut vel = Motion { lin: rot.tr_mul(&u), ang: w_parent };
        let mut acc = Motion { lin: rot.tr_mul(&u_dot), ang: rot.tr_mul(&aa.ang) };
        if let (Some(qd), Some(qdd)) = (w_rel, w_rel_dot) {
            let w_rel = Vector3::new(zero, zero, qd);
            acc.ang += Vector3::new(zero, zero, qdd) - w_rel.cross(&w_parent);
            acc.lin -= w_rel.cross(&vel.lin);
            vel.ang.z += qd;
        }
        ws.vel[i] = vel;
        ws.acc[i] = acc;
    }
}
