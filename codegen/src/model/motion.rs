//! The demonstration motions beyond plain sines about home: what a `reference_motion` sine
//! prescribes (`kind: position | velocity`), and the end effector's Cartesian path
//! (`cartesian_motion:`), read and checked with located errors like the rest of the model.
//!
//! Evaluating them (positions, rates and accelerations at a time) is the root crate's
//! `vdcgen::reference`; here are the data and the model checks.

use super::context::Ctx;
use super::error::ModelError;
use super::schema;
use super::show::shown;
use super::suggest::one_of;
use std::f64::consts::TAU;

/// What the sine of a `reference_motion` entry prescribes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MotionKind {
    /// The coordinate itself: `θ_d = home + A sin ωt` (the default, so files written before
    /// `kind` existed keep their meaning).
    #[default]
    Position,
    /// The coordinate's rate: `θ̇_d = A sin ωt`, integrated from home exactly,
    /// `θ_d = home + (A/ω)(1 − cos ωt)`, `θ̈_d = Aω cos ωt` — the published joint-mode demo
    /// (vdc-control.md §2.2), whose own code integrates by forward Euler at 1 ms instead.
    Velocity,
}

impl MotionKind {
    /// The names a model file may write.
    const NAMES: [&'static str; 2] = ["position", "velocity"];

    /// The offsets from home that the sine `amplitude·sin(2π·frequency·t)` of this kind sweeps,
    /// `(min, max)`, over all `t ≥ 0`: `±|A|` for a position; for a velocity, from 0 to the
    /// turning point `2A/ω` (the position `(A/ω)(1 − cos ωt)` never crosses home); a velocity
    /// of frequency 0 is zero, so it stays at home.
    pub fn swing(self, amplitude: f64, frequency: f64) -> (f64, f64) {
        match self {
            MotionKind::Position => (-amplitude.abs(), amplitude.abs()),
            MotionKind::Velocity if frequency == 0.0 => (0.0, 0.0),
            MotionKind::Velocity => {
                let turn = 2.0 * amplitude / (TAU * frequency);
                (turn.min(0.0), turn.max(0.0))
            }
        }
    }

    /// The kind as a model file writes it.
    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }
}

/// A world axis of a Cartesian motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axis {
    /// World x.
    X,
    /// World y.
    Y,
    /// World z.
    Z,
}

impl Axis {
    /// The names a model file may write.
    const NAMES: [&'static str; 3] = ["x", "y", "z"];

    /// Index of the axis in a world vector (x 0, y 1, z 2).
    pub fn index(self) -> usize {
        self as usize
    }

    /// The axis as a model file writes it.
    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }

    fn from_index(i: usize) -> Axis {
        [Axis::X, Axis::Y, Axis::Z][i]
    }
}

/// The end effector's Cartesian path (`cartesian_motion:`): the origin of the end-effector
/// frame in world axes goes from its position at home through `points` (back to the first one
/// when `closed`), then home again, one quintic segment per leg with zero velocity and
/// acceleration at both ends (vdc-control.md §4, the published diamond). Axes the points do
/// not give stay at home's value.
#[derive(Debug, Clone, PartialEq)]
pub struct CartesianMotion {
    /// The world axes the points give, in the order written (distinct, at least one).
    pub axes: Vec<Axis>,
    /// The points, one coordinate per axis in `axes` order, m (at least one).
    pub points: Vec<Vec<f64>>,
    /// Whether the path returns to the first point before going home.
    pub closed: bool,
    /// Duration of every leg, s (> 0).
    pub segment_duration: f64,
}

impl CartesianMotion {
    /// Which world axes the path prescribes (`[x, y, z]`).
    pub fn controlled(&self) -> [bool; 3] {
        let mut c = [false; 3];
        for a in &self.axes {
            c[a.index()] = true;
        }
        c
    }

    /// The corners of the path in world axes, from home to home: `home`, the points (their
    /// missing axes at home's value), the first point again when closed, `home`.
    pub fn waypoints(&self, home: [f64; 3]) -> Vec<[f64; 3]> {
        let full = |p: &Vec<f64>| {
            let mut w = home;
            for (a, v) in self.axes.iter().zip(p) {
                w[a.index()] = *v;
            }
            w
        };
        let mut out = vec![home];
        out.extend(self.points.iter().map(full));
        if self.closed {
            out.extend(self.points.first().map(full));
        }
        out.push(home);
        out
    }

    /// The number of legs (quintic segments): one more than the corners between the two homes.
    pub fn segments(&self) -> usize {
        self.points.len() + usize::from(self.closed) + 1
    }

    /// The path's duration, s.
    pub fn duration(&self) -> f64 {
        self.segments() as f64 * self.segment_duration
    }
}

impl Ctx {
    /// The kind of `reference_motion[…]` at `path` (`path.kind`): position unless written.
    pub(super) fn motion_kind(&mut self, kind: &Option<String>, path: &str) -> MotionKind {
        let Some(k) = kind else { return MotionKind::Position };
        match MotionKind::NAMES.iter().position(|n| n == k) {
            Some(0) => MotionKind::Position,
            Some(_) => MotionKind::Velocity,
            None => {
                self.error(
                    ModelError::at(format!("{path}.kind"), format!("unknown motion kind `{}`", shown(k)))
                        .expected(format!(
                            "{}: the sine is the coordinate or its rate",
                            one_of(k, &MotionKind::NAMES)
                        )),
                );
                MotionKind::Position
            }
        }
    }

    /// Reads and checks `cartesian_motion:`: axes among x, y, z, each once; at least one
    /// point, each with one coordinate per axis; a positive segment duration. `None` when the
    /// file has none, or when it has errors (they are reported).
    pub(super) fn cartesian_motion(
        &mut self,
        c: &Option<schema::CartesianMotion>,
    ) -> Option<CartesianMotion> {
        let c = c.as_ref()?;
        let p = "cartesian_motion";
        let mut ok = true;
        let axes: Vec<Axis> = match &c.axes {
            None => vec![Axis::X, Axis::Y, Axis::Z],
            Some(names) => {
                let mut axes: Vec<Axis> = Vec::new();
                for (i, name) in names.iter().enumerate() {
                    let at = format!("{p}.axes[{i}]");
                    match Axis::NAMES.iter().position(|n| n == name) {
                        None => {
                            ok = false;
                            self.error(
                                ModelError::at(&at, format!("no world axis named `{}`", shown(name)))
                                    .expected("`x`, `y` or `z`"),
                            );
                        }
                        Some(k) if axes.contains(&Axis::from_index(k)) => {
                            ok = false;
                            let first = names.iter().position(|n| n == name).unwrap_or(0);
                            let line = self.line_of(&format!("{p}.axes[{first}]"));
                            self.error(
                                ModelError::at(
                                    &at,
                                    format!("axis `{name}` is listed twice (first at {line})"),
                                )
                                .expected("each of x, y, z at most once"),
                            );
                        }
                        Some(k) => axes.push(Axis::from_index(k)),
                    }
                }
                if names.is_empty() {
                    ok = false;
                    self.error(
                        ModelError::at(format!("{p}.axes"), "the Cartesian motion names no axis")
                            .expected("the world axes its points give, e.g. `[x, y]`"),
                    );
                }
                axes
            }
        };
        let written = c.axes.as_ref().map_or(3, Vec::len);
        if c.points.is_empty() {
            ok = false;
            self.error(
                ModelError::at(format!("{p}.points"), "the Cartesian motion has no points")
                    .expected("at least one point, e.g. `[[2.5, 1.0]]`"),
            );
        }
        let mut points = Vec::with_capacity(c.points.len());
        for (i, point) in c.points.iter().enumerate() {
            let at = format!("{p}.points[{i}]");
            if point.len() != written {
                ok = false;
                let axes = c.axes.as_ref().map_or("x, y, z".into(), |a| a.join(", "));
                self.error(
                    ModelError::at(
                        &at,
                        format!(
                            "point has {} coordinate{}, the motion's axes are {written} ({axes})",
                            point.len(),
                            if point.len() == 1 { "" } else { "s" }
                        ),
                    )
                    .expected("one coordinate per axis, in the order of `axes`"),
                );
            }
            let values: Vec<f64> =
                point.iter().enumerate().map(|(j, v)| self.num(v, &format!("{at}[{j}]"))).collect();
            ok &= values.iter().all(|v| v.is_finite());
            points.push(values);
        }
        let segment_duration =
            self.positive(&c.segment_duration, &format!("{p}.segment_duration"), "segment duration");
        ok &= segment_duration > 0.0;
        ok.then_some(CartesianMotion { axes, points, closed: c.closed, segment_duration })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The swing of a velocity sine against the extremes of its closed-form position sampled
    /// finely (an independent formulation: the integral, not the turning-point formula).
    #[test]
    fn a_velocity_sine_swings_from_home_to_its_turning_point() {
        for (a, f) in [(0.3, 0.15), (-0.2, 0.25), (0.1, 0.0)] {
            let (lo, hi) = MotionKind::Velocity.swing(a, f);
            let w = TAU * f;
            let pos = |t: f64| if w == 0.0 { 0.0 } else { a / w * (1.0 - (w * t).cos()) };
            let samples: Vec<f64> = (0..=20_000).map(|k| pos(k as f64 * 1e-3)).collect();
            let (min, max) = samples.iter().fold((0.0f64, 0.0f64), |(l, h), &v| (l.min(v), h.max(v)));
            assert!((min - lo).abs() < 1e-9 && (max - hi).abs() < 1e-9, "{a} {f}: {lo} {hi} vs {min} {max}");
        }
        assert_eq!(MotionKind::Position.swing(-0.2, 1.0), (-0.2, 0.2));
    }

    #[test]
    fn waypoints_run_from_home_through_the_points_to_home() {
        let m = CartesianMotion {
            axes: vec![Axis::Y, Axis::X],
            points: vec![vec![1.0, 2.0], vec![3.0, 4.0]],
            closed: true,
            segment_duration: 2.0,
        };
        let h = [0.5, 0.6, 0.7];
        assert_eq!(m.waypoints(h), [h, [2.0, 1.0, 0.7], [4.0, 3.0, 0.7], [2.0, 1.0, 0.7], h]);
        assert_eq!((m.segments(), m.duration(), m.controlled()), (4, 8.0, [true, true, false]));
        let open = CartesianMotion { closed: false, ..m };
        assert_eq!((open.waypoints(h).len(), open.duration()), (4, 6.0));
    }
}
