//! The independent coordinates (in state-vector order), the joint variables, and the reference
//! motion, which must keep every coordinate inside the range where its stroke is feasible (a
//! velocity sine's drift from home included).

use super::context::Ctx;
use super::error::ModelError;
use super::names::NameSet;
use super::schema;
use super::show::{coord, interval, shown};
use super::suggest::one_of;
use super::{Coordinate, CoordinateKind, MotionKind, Sinusoid, VarId};
use crate::domain_rule::COORDINATE_TOLERANCE;
use std::collections::HashMap;

/// The coordinates and joint variables declared so far.
pub(super) struct Coordinates {
    /// Coordinate names (unique ignoring case).
    names: NameSet,
    /// The coordinates in state-vector order: drives first, then each structure's revolute and
    /// prismatic segments.
    pub(super) list: Vec<Coordinate>,
    /// Per coordinate: the range the reference motion must stay in, when it could be computed.
    allowed: Vec<Option<(f64, f64)>>,
    /// Joint variables allocated so far.
    pub(super) var_count: usize,
}

impl Coordinates {
    /// No coordinates yet.
    pub(super) fn new() -> Coordinates {
        Coordinates { names: NameSet::new("coordinate"), list: Vec::new(), allowed: Vec::new(), var_count: 0 }
    }

    /// Checks a coordinate's name, given at `path`.
    pub(super) fn name(&mut self, ctx: &mut Ctx, name: &str, path: &str) {
        self.names.add(ctx, name, path);
    }

    /// Adds a coordinate and the range its reference motion must stay in (when it could be
    /// computed); returns its index.
    pub(super) fn push(&mut self, c: Coordinate, allowed: Option<(f64, f64)>) -> usize {
        self.list.push(c);
        self.allowed.push(allowed);
        self.list.len() - 1
    }

    /// A new joint variable.
    pub(super) fn next_var(&mut self) -> VarId {
        self.var_count += 1;
        VarId(self.var_count - 1)
    }

    /// Reads and checks `reference_motion:` against the coordinates.
    pub(super) fn reference_motion(&self, motion: &[schema::Sinusoid], ctx: &mut Ctx) -> Vec<Sinusoid> {
        let mut reference_motion = Vec::new();
        let mut moved: HashMap<usize, String> = HashMap::new();
        for (i, m) in motion.iter().enumerate() {
            let p = format!("reference_motion[{i}]");
            let amplitude = ctx.num(&m.amplitude, &format!("{p}.amplitude"));
            let frequency = ctx.num(&m.frequency, &format!("{p}.frequency"));
            let kind = ctx.motion_kind(&m.kind, &p);
            if frequency < 0.0 {
                ctx.error(
                    ModelError::at(format!("{p}.frequency"), format!("frequency is negative, {frequency} Hz"))
                        .expected("a frequency ≥ 0 Hz (a negative one is the same motion with the amplitude's sign flipped)"),
                );
            }
            let Some(k) = self.list.iter().position(|c| c.name == m.coordinate) else {
                let known: Vec<&str> = self.list.iter().map(|c| c.name.as_str()).collect();
                ctx.error(
                    ModelError::at(
                        format!("{p}.coordinate"),
                        format!("no coordinate named `{}`", shown(&m.coordinate)),
                    )
                    .expected(one_of(&m.coordinate, &known)),
                );
                continue;
            };
            if let Some(first) = moved.get(&k) {
                let at = format!("{}, {first}", ctx.line_of(first));
                ctx.error(
                    ModelError::at(
                        format!("{p}.coordinate"),
                        format!(
                            "coordinate `{}` already has a reference motion (at {at})",
                            shown(&m.coordinate)
                        ),
                    )
                    .expected("at most one reference motion per coordinate"),
                );
            } else {
                moved.insert(k, format!("{p}.coordinate"));
            }
            let c = &self.list[k];
            let finite = amplitude.is_finite() && frequency.is_finite() && c.home.is_finite();
            if let (Some((lo, hi)), true) = (self.allowed[k], finite) {
                let (down, up) = kind.swing(amplitude, frequency);
                let (a, b) = (c.home + down, c.home + up);
                if a < lo - COORDINATE_TOLERANCE || b > hi + COORDINATE_TOLERANCE {
                    let what = if c.range.is_some() {
                        "its declared range, inside which every stroke stays in its cylinder"
                    } else {
                        "the range where every stroke stays inside its cylinder"
                    };
                    // Room on each side of home; a velocity sine moves to one side only, by
                    // 2|A|/ω (motion::MotionKind::swing), so its largest amplitude is ω/2 times
                    // the room on that side.
                    let room = (c.home - lo).max(0.0).min((hi - c.home).max(0.0));
                    let (how, largest) = match kind {
                        MotionKind::Position => ("home ± amplitude", coord(c.kind, room)),
                        MotionKind::Velocity => {
                            let side = if amplitude > 0.0 { hi - c.home } else { c.home - lo };
                            let rate = side.max(0.0) * std::f64::consts::PI * frequency;
                            let unit = if c.kind == CoordinateKind::Angle { "rad/s" } else { "m/s" };
                            (
                                "home + (A/ω)(1 − cos ωt) for the velocity A sin ωt",
                                format!("{rate:.4} {unit}"),
                            )
                        }
                    };
                    ctx.error(
                        ModelError::at(
                            format!("{p}.amplitude"),
                            format!(
                                "the reference motion of `{}` swings over {} ({how}), leaving {what}, {}",
                                shown(&c.name),
                                interval(c.kind, (a, b)),
                                interval(c.kind, (lo, hi))
                            ),
                        )
                        .expected(format!("an amplitude of at most {largest}")),
                    );
                }
            }
            reference_motion.push(Sinusoid { coordinate: k, amplitude, frequency, kind });
        }
        reference_motion
    }
}
