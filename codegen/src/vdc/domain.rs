//! The domain of the recursion: the range every coordinate of a state must lie in
//! ([`accepted_ranges`], checked before the loop closure), the list of run-time checks of a
//! closed workspace ([`checks`], over any scalar) and the coordinate each stroke follows
//! ([`stroke_coordinates`]).
//!
//! The tolerances, what each check tests and the words of a failure live in the leaf
//! [`crate::domain_rule`], which the model validator reads too. The generic evaluator evaluates
//! [`checks`] in `f64`; the emitter turns the same list, traced, into the generated code's `if`s
//! returning the runtime's [`vdcgen_runtime::DomainError`], writing the comparisons of [`Test::fails`].

use super::{Mechanism, Workspace};
use crate::domain_rule::{CoordinateTest, Test};
use crate::model::{CoordinateKind, Model};
use crate::scalar::Scalar;

/// The coordinate a cylinder's stroke follows and the range of it where the stroke fits: what
/// a stroke message names, so the user reads which input to change and to what.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrokeCoordinate {
    /// Index into [`Model::coordinates`].
    pub coordinate: usize,
    /// The coordinate's values, rad or m, over which the stroke stays inside `[0, stroke]`:
    /// on the assembly branch and turn of home for a revolute segment's angle
    /// ([`crate::model::RevoluteSegment::stroke_range`]), the stroke itself for a prismatic
    /// segment's. Not intersected with a declared `range`: this is what the stroke check
    /// tests, the declared range is the model's own narrower choice.
    pub range: (f64, f64),
    /// `rad` or `m`.
    pub unit: &'static str,
}

/// The unit of a coordinate in messages.
pub fn unit(kind: CoordinateKind) -> &'static str {
    match kind {
        CoordinateKind::Angle => "rad",
        CoordinateKind::Length => "m",
    }
}

/// Per cylinder (model order), the coordinate its stroke follows, from the segment it drives.
///
/// A valid model has every cylinder drive exactly one segment (the validator refuses an unused
/// one); were one to drive none, it would name coordinate 0 with a NaN range rather than panic.
pub fn stroke_coordinates(model: &Model) -> Vec<StrokeCoordinate> {
    let orphan = StrokeCoordinate { coordinate: 0, range: (f64::NAN, f64::NAN), unit: "?" };
    let mut out = vec![orphan; model.cylinders.len()];
    let mut set = |cylinder: usize, coordinate: usize, range| {
        let unit = unit(model.coordinates[coordinate].kind);
        out[cylinder] = StrokeCoordinate { coordinate, range, unit };
    };
    for s in &model.structures {
        let r = &s.revolute;
        let stroke = model.cylinders[r.cylinder].stroke;
        set(r.cylinder, r.coordinate, r.stroke_range(stroke, model.coordinates[r.coordinate].home));
        for p in &s.prismatic {
            set(p.cylinder, p.coordinate, (0.0, model.cylinders[p.cylinder].stroke));
        }
    }
    out
}

/// Per coordinate (model order), the range a state's coordinate must lie in for any function of
/// either engine, or the controller, to evaluate it; compared with the slack of
/// [`CoordinateTest::fails`].
///
/// A triangle's angle or a prismatic stroke: [`Model::coordinate_ranges`], the declared range
/// (if any) ∩ where the stroke fits, on the assembly branch and turn of home: the loop closure
/// reads angles modulo 2π, so without this an angle a turn away (or 45 given in degrees,
/// 45 − 7·2π rad) would evaluate as a valid state. A drive: its declared range, or a full turn
/// either way, `[−2π, 2π]`, without one (a slewing joint may pass ±π; more than a turn is a unit
/// mistake, not a pose). What samples and draws states keeps [`Model::coordinate_ranges`]
/// (`[−π, π]` for such a drive).
pub fn accepted_ranges(model: &Model) -> Vec<(f64, f64)> {
    let mut out = model.coordinate_ranges();
    for d in &model.drives {
        if model.coordinates[d.coordinate].range.is_none() {
            out[d.coordinate] = (-core::f64::consts::TAU, core::f64::consts::TAU);
        }
    }
    out
}

/// The test of every coordinate of a state ([`accepted_ranges`]), in model order.
pub fn coordinate_tests(model: &Model) -> Vec<CoordinateTest> {
    accepted_ranges(model).into_iter().map(|(min, max)| CoordinateTest { min, max }).collect()
}

/// One domain check: the value `test` reads, of cylinder `cylinder`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Check<S: Scalar> {
    /// Index of the cylinder (into the model's cylinders).
    pub cylinder: usize,
    /// The value tested.
    pub value: S,
    /// What is tested.
    pub test: Test,
}

/// The domain checks of a closed workspace ([`super::closure::close_loops`] has run), in the
/// order both engines apply them: every stroke (model order), every triangle's assembly branch,
/// every triangle's rod-tip alignment.
pub fn checks<'a, S: Scalar>(
    mech: &'a Mechanism<S>,
    ws: &'a Workspace<S>,
) -> impl Iterator<Item = Check<S>> + 'a {
    let strokes = mech.stroke_limits.iter().zip(&ws.stroke).enumerate().map(|(cylinder, (&max, s))| Check {
        cylinder,
        value: s.pos,
        test: Test::Stroke { max },
    });
    let branches = mech.triangles.iter().map(|t| Check {
        cylinder: t.cylinder,
        value: ws.vars[t.q.0].sin,
        test: Test::Branch { branch: t.branch },
    });
    let alignments = mech.triangles.iter().map(|t| Check {
        cylinder: t.cylinder,
        value: ws.vars[t.q_tip.0].sin,
        test: Test::Singular,
    });
    strokes.chain(branches).chain(alignments)
}
