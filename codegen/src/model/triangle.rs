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

#[cfg(test)]
mod tests {
    use super::*;

    /// `L = Lt = 1`: the pin-to-pin length is `2 cos(q/2)`, so with a dead length of 1 the
    /// stroke is 0 at `q = 2π/3` and `√2 − 1` at `q = π/2`.
    fn isosceles(offset: f64, sign: f64) -> Triangle {
        Triangle { offset, sign, pivot_to_joint: 1.0, joint_to_tip: 1.0, dead_length: 1.0 }
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12
    }

    #[test]
    fn stroke_follows_the_law_of_cosines() {
        let t = isosceles(0.0, 1.0);
        assert!(close(t.stroke_at(2.0 * PI / 3.0), 0.0), "{}", t.stroke_at(2.0 * PI / 3.0));
        assert!(close(t.stroke_at(PI / 2.0), 2f64.sqrt() - 1.0));
        assert_eq!(t.stroke_at(0.0), 1.0);
        // q = offset + sign·θ.
        let t = isosceles(PI, -1.0);
        assert_eq!(t.joint_angle(PI / 2.0), PI / 2.0);
        assert!(close(t.stroke_at(PI / 3.0), 0.0));
    }

    #[test]
    fn stroke_range_is_the_branch_and_turn_of_near() {
        let t = isosceles(0.0, 1.0);
        let s = 2f64.sqrt() - 1.0;
        let (lo, hi) = t.stroke_range(s, 2.0);
        assert!(close(lo, PI / 2.0) && close(hi, 2.0 * PI / 3.0), "{lo} {hi}");
        let (lo, hi) = t.stroke_range(s, -2.0);
        assert!(close(lo, -2.0 * PI / 3.0) && close(hi, -PI / 2.0), "{lo} {hi}");
        let (lo, hi) = t.stroke_range(s, 2.0 + TAU);
        assert!(close(lo, PI / 2.0 + TAU) && close(hi, 2.0 * PI / 3.0 + TAU), "{lo} {hi}");
        assert_eq!((t.branch(2.0), t.branch(-2.0)), (1.0, -1.0));
    }

    #[test]
    fn an_unreachable_stroke_end_is_the_flat_triangle() {
        // The longest pin-to-pin length is L + Lt = 2, stroke 1 beyond the dead length: q = 0.
        let (lo, hi) = isosceles(0.0, 1.0).stroke_range(5.0, 2.0);
        assert!(close(lo, 0.0) && close(hi, 2.0 * PI / 3.0), "{lo} {hi}");
    }

    #[test]
    fn model_triangles_span_the_strokes_they_can_reach() {
        let model =
            crate::model::Model::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/../model.yaml")).unwrap();
        for s in &model.structures {
            let r = &s.revolute;
            let stroke = model.cylinders[r.cylinder].stroke;
            let (lo, hi) = r.stroke_range(stroke, model.coordinates[r.coordinate].home);
            let mut ends = [r.stroke_at(lo), r.stroke_at(hi)];
            ends.sort_by(f64::total_cmp);
            // The strokes the triangle can take: pin-to-pin lengths in [|L − Lt|, L + Lt].
            let (l, lt, x0) = (r.pivot_to_joint, r.joint_to_tip, r.dead_length);
            let want = [((l - lt).abs() - x0).max(0.0), (l + lt - x0).min(stroke)];
            let off = (ends[0] - want[0]).abs().max((ends[1] - want[1]).abs());
            assert!(off <= 1e-9, "{}: strokes {ends:?}, expected {want:?}", s.name);
        }
    }
}
