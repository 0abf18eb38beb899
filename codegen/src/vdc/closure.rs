//! Loop closure of the cylinder triangles: strokes and passive angles with their first and
//! second time derivatives.
//!
//! The triangle is pivot `Bci` – joint `Bi1` – rod tip `Tci`. In `Bci` the tip sits at
//! `p = (Li + Li1 cos q, Li1 sin q)`, so the cylinder length is `|p|` (seed eq. 1:
//! `xi + xi0 = √(Li² + Li1² + 2 Li Li1 cos qi)`), the cylinder angle is the direction of `p`
//! and the tip angle closes the rotations, `qi = qi1 + qi2`. Writing `qi1` as the direction of
//! `p` instead of the seed's `−acos(…)` (eqs. 2–3) gives the same angle on the seed's branch
//! (`sin qi < 0`), works on the other branch too, and needs no acos: `cos qi1 = px/|p|`,
//! `sin qi1 = py/|p|`. The rates (eqs. 5–7) and accelerations follow by differentiating `p`.
//!
//! A triangle that turns a four-bar's rocker closes the linkage first
//! ([`crate::model::four_bar::close`]): the output link's angle gives the rocker's, on which the
//! triangle then closes as on any link angle.

use super::{Input, JointState, Mechanism, Workspace};
use crate::model::four_bar;
use crate::scalar::Scalar;

/// Fills the joint variables and cylinder strokes from the coordinates.
pub fn close_loops<S: Scalar>(mech: &Mechanism<S>, input: &Input<'_, S>, ws: &mut Workspace<S>) {
    for (i, t) in mech.triangles.iter().enumerate() {
        let k = t.coordinate;
        // q = offset + sign·θ (eqs. 4, 30 in the model's convention): the link's angle, or with a
        // four-bar the output link's, whose closed linkage gives the rocker angle the triangle
        // turns.
        let q = t.offset + t.sign * input.theta[k];
        let (qd, qdd) = (t.sign * input.theta_dot[k], t.sign * input.theta_ddot[k]);
        let (q, qd, qdd, c, s) = match &t.four_bar {
            None => (q, qd, qdd, q.cos(), q.sin()),
            Some(fb) => {
                let closed = four_bar::close(&fb.geometry, q, qd, qdd);
                ws.vars[fb.q_output.0] = JointState { pos: q, vel: qd, acc: qdd, cos: q.cos(), sin: q.sin() };
                let a = closed.coupler;
                ws.vars[fb.q_coupler.0] =
                    JointState { pos: a.pos, vel: a.vel, acc: a.acc, cos: a.cos, sin: a.sin };
                ws.four_bar[i] = closed;
                let r = closed.rocker;
                (r.pos, r.vel, r.acc, r.cos, r.sin)
            }
        };
        let (l, lt) = (t.pivot_to_joint, t.joint_to_tip);

        // The tip in Bci and its derivatives.
        let (px, py) = (l + lt * c, lt * s);
        let (vx, vy) = (-lt * s * qd, lt * c * qd);
        let qd2 = qd * qd;
        let (ax, ay) = (-lt * (c * qd2 + s * qdd), lt * (c * qdd - s * qd2));

        // Cylinder length d = xi + xi0 (eq. 1) and its rates (eq. 5 and its derivative).
        let d2 = px * px + py * py;
        let d = d2.sqrt();
        let dd = (px * vx + py * vy) / d;
        let ddd = (vx * vx + vy * vy + px * ax + py * ay - dd * dd) / d;

        // Cylinder angle qi1 = atan2(py, px) (eq. 2) and its rates (eq. 6 and its derivative).
        let (c1, s1) = (px / d, py / d);
        let q1d = (px * vy - py * vx) / d2;
        let q1dd = (px * ay - py * ax) / d2 - S::lit(2.0) * dd * q1d / d;
        let q1 = py.atan2(px);

        // Tip angle qi2 = qi − qi1 (eq. 3; eq. 7 for its rate).
        let cyl = JointState { pos: q1, vel: q1d, acc: q1dd, cos: c1, sin: s1 };
        let tip = JointState {
            pos: q - q1,
            vel: qd - q1d,
            acc: qdd - q1dd,
            cos: c * c1 + s * s1,
            sin: s * c1 - c * s1,
        };
        let stroke = JointState { pos: d - t.dead_length, vel: dd, acc: ddd, cos: S::one(), sin: S::zero() };

        ws.vars[t.q.0] = JointState { pos: q, vel: qd, acc: qdd, cos: c, sin: s };
        ws.vars[t.q_cylinder.0] = cyl;
        ws.vars[t.q_tip.0] = tip;
        ws.vars[t.stroke.0] = stroke;
        ws.stroke[t.cylinder] = stroke;
        ws.length[t.cylinder] = d;
    }
    // Directly driven joints: q = offset + sign·θ, nothing to close.
    for d in &mech.drives {
        let k = d.coordinate;
        let q = d.offset + d.sign * input.theta[k];
        let (c, s) = (q.cos(), q.sin());
        ws.vars[d.var.0] = JointState {
            pos: q,
            vel: d.sign * input.theta_dot[k],
            acc: d.sign * input.theta_ddot[k],
            cos: c,
            sin: s,
        };
    }
    for p in &mech.slides {
        let k = p.coordinate;
        let stroke = JointState {
            pos: input.theta[k],
            vel: input.theta_dot[k],
            acc: input.theta_ddot[k],
            cos: S::one(),
            sin: S::zero(),
        };
        ws.vars[p.var.0] = stroke;
        ws.stroke[p.cylinder] = stroke;
    }
}
