//! The checks of what the numbers mean physically: a cylinder triangle that closes, homes and
//! ranges that keep every stroke inside its cylinder on one assembly branch, and inertia
//! tensors a real body can have.

use super::context::Ctx;
use super::error::ModelError;
use super::four_bar::{self, FourBarGeometry};
use super::show::{angle, interval, shown};
use super::triangle::Triangle;
use super::{intersect, CoordinateKind};
use crate::domain_rule::{COORDINATE_TOLERANCE, FLAT_SIN, SINGULAR_SIN, STROKE_TOLERANCE};
use nalgebra::Matrix3;
use std::f64::consts::PI;

/// A segment's cylinder and coordinate, as its checks see them.
pub(super) struct SegmentCheck<'a> {
    /// The segment's field path: `structures[i].revolute` or `structures[i].prismatic[j]`.
    pub(super) path: &'a str,
    /// The cylinder's name as the segment writes it.
    pub(super) cylinder: &'a str,
    /// The cylinder's stroke, m (NaN when the segment has no cylinder).
    pub(super) stroke: f64,
    /// The coordinate's home, rad or m.
    pub(super) home: f64,
    /// The coordinate's declared range, when given.
    pub(super) range: Option<(f64, f64)>,
}

/// Checks that the triangle closes within the stroke, that home and the declared range keep the
/// stroke inside `[0, stroke]` on one assembly branch; returns the coordinate's range (the
/// stroke-feasible one ∩ the declared one) when everything holds.
pub(super) fn check_triangle(ctx: &mut Ctx, seg: &Triangle, t: &SegmentCheck) -> Option<(f64, f64)> {
    let SegmentCheck { path: p, cylinder, stroke: s, home, range } = *t;
    let (l, lt, x0) = (seg.pivot_to_joint, seg.joint_to_tip, seg.dead_length);
    // The pin-to-pin length d = x0 + x must reach [|L − Lt|, L + Lt] for some x in [0, s].
    let (dmin, dmax) = ((l - lt).abs(), l + lt);
    if x0.max(dmin) > (x0 + s).min(dmax) + STROKE_TOLERANCE {
        ctx.error(
            ModelError::at(
                format!("{p}.cylinder"),
                format!(
                    "the triangle of cylinder `{cylinder}` cannot close anywhere in its stroke: its pin-to-pin \
                     length dead_length + [0, stroke] = [{x0:.4}, {:.4}] m never meets the lengths the triangle \
                     allows, [|L − Lt|, L + Lt] = [{dmin:.4}, {dmax:.4}] m",
                    x0 + s
                ),
            )
            .expected("pivot_to_joint, joint_to_tip, dead_length and stroke of a triangle that can be assembled"),
        );
        return None;
    }
    let stroke_ok = |x: f64| (-STROKE_TOLERANCE..=s + STROKE_TOLERANCE).contains(&x);
    let feasible = seg.stroke_range(s, home);
    // "at home θ = 1.2 rad (68.75°) cylinder `lift` would be at stroke 0.7000 m, outside …".
    let outside = |ctx: &mut Ctx, path: String, at: &str, theta: f64, x: f64, expected: String| {
        ctx.error(
            ModelError::at(
                path,
                format!(
                    "{at} θ = {} cylinder `{cylinder}` would be at stroke {x:.4} m, outside its stroke [0, {s}] m",
                    angle(theta)
                ),
            )
            .expected(expected),
        );
    };
    let x_home = seg.stroke_at(home);
    if !stroke_ok(x_home) {
        let expected = format!(
            "a home angle in {} (this assembly branch), where the stroke is inside [0, {s}] m",
            interval(CoordinateKind::Angle, feasible)
        );
        outside(ctx, format!("{p}.home"), "at home", home, x_home, expected);
        return None;
    }
    let q_home = seg.joint_angle(home);
    if q_home.sin().abs() < FLAT_SIN {
        ctx.error(
            ModelError::at(
                format!("{p}.home"),
                format!(
                    "at home θ = {} the triangle of cylinder `{cylinder}` is flat (q = {}): the cylinder has no \
                     lever arm",
                    angle(home),
                    angle(q_home)
                ),
            )
            .expected("a home angle where sin q ≠ 0 (q = offset + sign·θ)"),
        );
        return None;
    }
    let Some((lo, hi)) = range else {
        return Some(feasible);
    };
    let mut ok = home_in_range(ctx, p, home, (lo, hi));
    for (k, end, which) in [(0, lo, "minimum"), (1, hi, "maximum")] {
        let x = seg.stroke_at(end);
        if !stroke_ok(x) {
            let expected = format!(
                "a range inside {}, where the stroke stays inside the cylinder",
                interval(CoordinateKind::Angle, feasible)
            );
            outside(ctx, format!("{p}.range[{k}]"), &format!("at the range's {which}"), end, x, expected);
            ok = false;
        }
    }
    // On one branch (sin q of one sign) the stroke is monotonic in q, so both ends inside the
    // stroke mean all of the range is; q must not pass a multiple of π in between.
    let (qa, qb) = (seg.joint_angle(lo), seg.joint_angle(hi));
    let (q1, q2) = (qa.min(qb), qa.max(qb));
    let k = (q1 / PI).floor() + 1.0;
    if k * PI < q2 {
        ctx.error(
            ModelError::at(
                format!("{p}.range"),
                format!(
                    "over the range {} the joint angle q = offset + sign·θ passes {}: the triangle of cylinder \
                     `{cylinder}` goes flat and changes assembly branch",
                    interval(CoordinateKind::Angle, (lo, hi)),
                    angle(k * PI)
                ),
            )
            .expected("a range over which sin q keeps one sign"),
        );
        ok = false;
    }
    ok.then(|| intersect(feasible, range))
}

/// Checks a four-bar segment: that at home the linkage closes, away from both dead centres, with
/// the stroke inside `[0, stroke]` and the rocker's triangle not flat; that the declared range
/// stays where all of that holds ([`four_bar::stroke_range`], scanned from home); returns the
/// coordinate's range (that interval ∩ the declared one) when everything holds. `tri`'s offset
/// and sign are the output joint's.
pub(super) fn check_four_bar(
    ctx: &mut Ctx,
    tri: &Triangle,
    g: &FourBarGeometry<f64>,
    t: &SegmentCheck,
) -> Option<(f64, f64)> {
    let SegmentCheck { path: p, cylinder, stroke: s, home, range } = *t;
    let feasible = four_bar::stroke_range(g, tri, s, home);
    if feasible.0 >= feasible.1 {
        let c = four_bar::close(g, tri.joint_angle(home), 0.0, 0.0);
        let rocker = Triangle { offset: 0.0, sign: 1.0, ..*tri };
        let why = if c.chord2.is_nan() || c.chord2 < 0.0 {
            let pin = [g.output_joint[0] + c.crank[0] - g.pivot_to_hinge, g.output_joint[1] + c.crank[1]];
            let d = pin[0].hypot(pin[1]);
            let (lr, lc) = (g.rocker_length, g.coupler_length);
            format!(
                "the four-bar of cylinder `{}` cannot close: the output pin is {d:.4} m from the rocker hinge, \
                 outside [|Lr − lc|, Lr + lc] = [{:.4}, {:.4}] m",
                shown(cylinder),
                (lr - lc).abs(),
                lr + lc
            )
        } else if c.coupler.sin.abs() < SINGULAR_SIN {
            format!(
                "the rocker and the coupler of cylinder `{}` are aligned (a dead centre)",
                shown(cylinder)
            )
        } else if (c.crank_lever / c.crank[0].hypot(c.crank[1])).abs() < SINGULAR_SIN {
            format!(
                "the coupler of cylinder `{}` is aligned with the output crank (a dead centre: no lever on the \
                 output link)",
                shown(cylinder)
            )
        } else if c.rocker.sin.abs() < FLAT_SIN {
            format!(
                "the triangle of cylinder `{}` is flat: the cylinder has no lever arm on the rocker",
                shown(cylinder)
            )
        } else {
            format!(
                "cylinder `{}` would be at stroke {:.4} m, outside its stroke [0, {s}] m",
                shown(cylinder),
                rocker.stroke_at(c.rocker.pos)
            )
        };
        ctx.error(
            ModelError::at(format!("{p}.home"), format!("at home θ = {} {why}", angle(home))).expected(
                "a home angle (with output_joint, output_pin, coupler_length and branch) where the linkage closes \
                 away from its dead centres with the stroke inside the cylinder",
            ),
        );
        return None;
    }
    let Some((lo, hi)) = range else {
        return Some(feasible);
    };
    let mut ok = home_in_range(ctx, p, home, (lo, hi));
    for (k, end, bad) in
        [(0, lo, lo < feasible.0 - COORDINATE_TOLERANCE), (1, hi, hi > feasible.1 + COORDINATE_TOLERANCE)]
    {
        if bad {
            ctx.error(
                ModelError::at(
                    format!("{p}.range[{k}]"),
                    format!(
                        "θ = {} is outside the angles where the four-bar of cylinder `{}` works, {}",
                        angle(end),
                        shown(cylinder),
                        interval(CoordinateKind::Angle, feasible)
                    ),
                )
                .expected(format!(
                    "a range inside {}: there the linkage closes away from its dead centres and the stroke stays \
                     inside the cylinder",
                    interval(CoordinateKind::Angle, feasible)
                )),
            );
            ok = false;
        }
    }
    ok.then(|| intersect(feasible, range))
}

/// Checks that a prismatic segment's home and declared range keep the stroke inside the
/// cylinder, `[0, stroke]`; returns the coordinate's range (`[0, stroke]` ∩ the declared one)
/// when everything holds. `stroke` is NaN when the segment has no cylinder (reported already).
pub(super) fn check_stroke(ctx: &mut Ctx, t: &SegmentCheck) -> Option<(f64, f64)> {
    let SegmentCheck { path: p, cylinder, stroke, home, range } = *t;
    // "home stroke 0.7 m is outside the stroke of cylinder `lift`, [0, 0.59] m".
    let outside = |ctx: &mut Ctx, path: String, value: String, expected: &str| {
        ctx.error(
            ModelError::at(
                path,
                format!("{value} m is outside the stroke of cylinder `{}`, [0, {stroke}] m", shown(cylinder)),
            )
            .expected(format!("{expected} [0, {stroke}] m")),
        );
    };
    let mut ok = home.is_finite() && stroke > 0.0;
    if ok && !(-COORDINATE_TOLERANCE..=stroke + COORDINATE_TOLERANCE).contains(&home) {
        outside(ctx, format!("{p}.home"), format!("home stroke {home}"), "a home stroke in");
        ok = false;
    }
    if let (Some((lo, hi)), true) = (range, ok) {
        if !(lo - COORDINATE_TOLERANCE..=hi + COORDINATE_TOLERANCE).contains(&home) {
            ctx.error(
                ModelError::at(
                    format!("{p}.range"),
                    format!("home stroke {home} m is outside the declared range [{lo}, {hi}] m"),
                )
                .expected("a range that contains home"),
            );
            ok = false;
        }
        for (k, end, bad) in
            [(0, lo, lo < -COORDINATE_TOLERANCE), (1, hi, hi > stroke + COORDINATE_TOLERANCE)]
        {
            if bad {
                outside(ctx, format!("{p}.range[{k}]"), format!("range end {end}"), "a range inside");
                ok = false;
            }
        }
    }
    ok.then(|| intersect((0.0, stroke), range))
}

/// Checks symmetry, positive semidefiniteness and the triangle inequality of principal moments
/// (a point mass, all moments zero, and a thin rod, one moment zero, pass).
pub(super) fn check_inertia(m: &Matrix3<f64>, path: &str, ctx: &mut Ctx) {
    if !m.iter().all(|v| v.is_finite()) {
        return;
    }
    let tol = 1e-9 * m.abs().max().max(1.0);
    for (i, j) in [(0, 1), (0, 2), (1, 2)] {
        if (m[(i, j)] - m[(j, i)]).abs() > tol {
            ctx.error(
                ModelError::at(
                    format!("{path}[{j}][{i}]"),
                    format!(
                        "inertia tensor is not symmetric: row {i} column {j} is {}, row {j} column {i} is {}",
                        m[(i, j)],
                        m[(j, i)]
                    ),
                )
                .expected("a symmetric 3×3 tensor (I_ij = I_ji)"),
            );
            return;
        }
    }
    let eig = m.symmetric_eigenvalues();
    let mut e = [eig[0], eig[1], eig[2]];
    e.sort_by(f64::total_cmp);
    let [a, b, c] = e;
    // Positive semidefinite, not definite: a point mass has no principal moment, a thin rod none
    // about its axis. The tolerance is relative to the largest moment, so the rounding of a
    // rotated thin rod's tensor (a ≈ −1e-17) passes and a real negative moment does not.
    let tol = 1e-9 * c.abs();
    if a < -tol {
        ctx.error(
            ModelError::at(
                path,
                format!(
                    "inertia tensor is not positive semidefinite: principal moment {a:.6} is negative (principal \
                     moments {a:.6}, {b:.6}, {c:.6})"
                ),
            )
            .expected(
                "principal moments ≥ 0 (a symmetric positive semidefinite tensor, kg·m²; zero for a point mass, \
                 zero about the axis of a thin rod)",
            ),
        );
    } else if c > a + b + tol {
        ctx.error(
            ModelError::at(
                path,
                format!(
                    "principal moments {a:.6}, {b:.6}, {c:.6} violate the triangle inequality: {c:.6} > {a:.6} + {b:.6}"
                ),
            )
            .expected("each principal moment at most the sum of the other two (no real body has these)"),
        );
    }
}

/// Whether the declared range `(lo, hi)` of the angle at `p` contains home; reports when not.
fn home_in_range(ctx: &mut Ctx, p: &str, home: f64, (lo, hi): (f64, f64)) -> bool {
    if (lo - COORDINATE_TOLERANCE..=hi + COORDINATE_TOLERANCE).contains(&home) {
        return true;
    }
    ctx.error(
        ModelError::at(
            format!("{p}.range"),
            format!(
                "home θ = {} is outside the declared range {}",
                angle(home),
                interval(CoordinateKind::Angle, (lo, hi))
            ),
        )
        .expected("a range that contains home"),
    );
    false
}
