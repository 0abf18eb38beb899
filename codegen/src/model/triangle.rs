//! A revolute segment's cylinder triangle, pivot `Bci` – joint `Bi1` – rod tip `Tci`, as numbers:
//! the law of cosines between the encoder angle and the stroke (seed eq. 1).
//!
//! The validator checks a triangle before the segment's frames exist, and a [`RevoluteSegment`]
//! answers with the same functions, so the check and the model's ranges cannot drift apart.
//!
//! [`RevoluteSegment`]: super::RevoluteSegment

use std::f64::consts::{PI, TAU};

/// The numbers of a cylinder triangle (fields as in [`super::RevoluteSegment`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Triangle {
    /// `q = offset + sign·θ`.
    pub(super) offset: f64,
    /// +1 or −1.
    pub(super) sign: f64,
    /// Pivot to joint, `Li`.
    pub(super) pivot_to_joint: f64,
    /// Joint to rod tip, `Li1`.
    pub(super) joint_to_tip: f64,
    /// Pivot to rod tip at zero stroke, `xi0`.
    pub(super) dead_length: f64,
}

impl Triangle {
    /// The model joint angle `q = offset + sign·θ` at the encoder angle θ.
    pub(super) fn joint_angle(&self, theta: f64) -> f64 {
        self.offset + self.sign * theta
    }

    /// The cylinder's stroke at the encoder angle θ, from the triangle's law of cosines
    /// (seed eq. 1): `x = √(L² + Lt² + 2 L Lt cos q) − x0`.
    pub(super) fn stroke_at(&self, theta: f64) -> f64 {
        let (l, lt) = (self.pivot_to_joint, self.joint_to_tip);
        let d2 = l * l + lt * lt + 2.0 * l * lt * self.joint_angle(theta).cos();
        d2.max(0.0).sqrt() - self.dead_length
    }

    /// The assembly branch at the encoder angle θ: the sign of `sin q` (+1 or −1).
    pub(super) fn branch(&self, theta: f64) -> f64 {
        if self.joint_angle(theta).sin() < 0.0 {
            -1.0
        } else {
            1.0
        }
    }

    /// The encoder angles over which the stroke stays inside `[0, stroke]`, on the assembly
    /// branch and the turn of `q` of the angle `near`; where the triangle cannot reach a stroke
    /// end, that end is the flat triangle (`q` a multiple of π).
    pub(super) fn stroke_range(&self, stroke: f64, near: f64) -> (f64, f64) {
        let (l, lt) = (self.pivot_to_joint, self.joint_to_tip);
        let q_near = self.joint_angle(near);
        let branch = self.branch(near);
        // Whole turns between q_near and the principal range [−π, π) that acos works in.
        let turn = TAU * ((q_near + PI) / TAU).floor();
        // Law of cosines (seed eq. 1 inverted): cos q = (d² − L² − Lt²)/(2 L Lt).
        let q_at = |x: f64| {
            let d = x + self.dead_length;
            let c = ((d * d - l * l - lt * lt) / (2.0 * l * lt)).clamp(-1.0, 1.0);
            turn + branch * c.acos()
        };
        let (qa, qb) = (q_at(0.0), q_at(stroke));
        let (ta, tb) = ((qa - self.offset) * self.sign, (qb - self.offset) * self.sign);
        (ta.min(tb), ta.max(tb))
    }
}
