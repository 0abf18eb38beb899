//! A four-bar segment: the cylinder triangle turns a passive rocker, a coupler carries the
//! rocker's pin to a pin on the output link, and the output link's joint angle is the
//! coordinate (the excavator's bucket linkage, the outer boom of a linkage crane).
//!
//! All four pins turn about parallel z axes, so the linkage is planar in the triangle's base
//! frame `Bc` (x towards the rocker hinge `R = (L, 0)`):
//! - the output joint `J = (jx, jy)` turns the output frame by `q = offset + sign·θ`;
//! - the output pin `C = J + Rz(q)·c`, `c` fixed in the output frame;
//! - the shared pin `P = R + Lr·e(φ)` on the rocker (`Lr`, the triangle's `joint_to_tip`: the rod
//!   tip, the rocker's end and the coupler's start are one pin), `|C − P| = lc`.
//!
//! Given `q`, `P` is an intersection of the circle about `R` of radius `Lr` and the circle about
//! `C` of radius `lc`; `branch` picks which one (+1: `P` to the left of `R → C`). Differentiating
//! `|C − P|² = lc²` gives the rates and accelerations of the rocker angle `φ` and the coupler's
//! absolute angle `γ` in closed form ([`close`]): written once over any [`Scalar`], it is the loop
//! closure of both engines and of the controller, and (in `f64`) the validator's map from the
//! coordinate to the rocker angle. The triangle then closes on `φ` as on any link angle.

use super::triangle::Triangle;
use crate::domain_rule::{FLAT_SIN, SINGULAR_SIN};
use crate::scalar::Scalar;
use std::f64::consts::PI;

/// A four-bar's numbers (the model's [`super::FourBarLinkage`] without its frames).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FourBarGeometry<S> {
    /// Cylinder pivot to rocker hinge, `L` (along x of `Bc`).
    pub pivot_to_hinge: S,
    /// Rocker hinge to the shared pin, `Lr`.
    pub rocker_length: S,
    /// The output joint `J` in `Bc` axes.
    pub output_joint: [S; 2],
    /// The output pin `C` in the output frame's axes (at `q = 0` those of `Bc`).
    pub output_pin: [S; 2],
    /// Shared pin to output pin, `lc`.
    pub coupler_length: S,
    /// +1 when `P` lies to the left of `R → C` (counter-clockwise about z), −1 to the right.
    pub branch: S,
}

/// An angle with its rate, acceleration, cosine and sine.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Angle<S> {
    /// rad.
    pub pos: S,
    /// rad/s.
    pub vel: S,
    /// rad/s².
    pub acc: S,
    /// `cos pos`.
    pub cos: S,
    /// `sin pos`.
    pub sin: S,
}

/// The closed linkage at one state of the output joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Closed<S> {
    /// The rocker angle `φ` from the x axis of `Bc`: the triangle's joint angle.
    pub rocker: Angle<S>,
    /// The coupler's angle `ψ = γ − φ` relative to the rocker (its frame's joint variable).
    pub coupler: Angle<S>,
    /// `C − J` in `Bc` axes: the output crank, the lever of the coupler's pull on the output link.
    pub crank: [S; 2],
    /// `r × e(γ)`: the output crank's lever arm for a force along the coupler, m (zero at the
    /// force dead centre, coupler and crank aligned).
    pub crank_lever: S,
    /// `Lr² − a²`, the squared half-chord of the two circles: negative where the loop cannot
    /// close, zero where rocker and coupler are aligned (the dead centre of the rocker).
    pub chord2: S,
}

/// Closes the four-bar at the output joint angle `q` (with its rate and acceleration), in `Bc`
/// axes. Where the loop cannot close `chord2 < 0` and the results are NaN; the caller's domain
/// (the coordinate's accepted range) keeps every state inside.
pub fn close<S: Scalar>(g: &FourBarGeometry<S>, q: S, qd: S, qdd: S) -> Closed<S> {
    let two = S::lit(2.0);
    let (lr, lc) = (g.rocker_length, g.coupler_length);
    let (cq, sq) = (q.cos(), q.sin());
    let [cx, cy] = g.output_pin;
    // The crank r = C − J and the pin C; Ċ = q̇ ẑ×r, C̈ = q̈ ẑ×r − q̇² r.
    let r = [cx * cq - cy * sq, cx * sq + cy * cq];
    let c = [g.output_joint[0] + r[0], g.output_joint[1] + r[1]];
    let cd = [-r[1] * qd, r[0] * qd];
    let qd2 = qd * qd;
    let cdd = [-r[1] * qdd - r[0] * qd2, r[0] * qdd - r[1] * qd2];

    // P − R = (a·D + branch·h·ẑ×D)/d, D = C − R: the circles' intersection.
    let dv = [c[0] - g.pivot_to_hinge, c[1]];
    let d2 = dv[0] * dv[0] + dv[1] * dv[1];
    let d = d2.sqrt();
    let a = (lr * lr - lc * lc + d2) / (two * d);
    let chord2 = lr * lr - a * a;
    let h = g.branch * chord2.sqrt();
    let e = [(a * dv[0] - h * dv[1]) / d, (a * dv[1] + h * dv[0]) / d];
    let (cphi, sphi) = (e[0] / lr, e[1] / lr);
    // The coupler u = C − P and its direction e(γ).
    let u = [dv[0] - e[0], dv[1] - e[1]];
    let (cg, sg) = (u[0] / lc, u[1] / lc);
    // sin ψ = e(φ) × e(γ); u·ẑ×e(φ) = lc sin ψ.
    let (cpsi, spsi) = (cg * cphi + sg * sphi, sg * cphi - cg * sphi);
    let lever = lr * lc * spsi;

    // d/dt |u|² = 0: u·(Ċ − Ṗ) = 0 with Ṗ = Lr φ̇ ẑ×e(φ).
    let phid = (u[0] * cd[0] + u[1] * cd[1]) / lever;
    let pd = [-e[1] * phid, e[0] * phid];
    let ud = [cd[0] - pd[0], cd[1] - pd[1]];
    // u = lc e(γ): u̇ = lc γ̇ ẑ×e(γ).
    let gammad = (cg * ud[1] - sg * ud[0]) / lc;
    // d²/dt² |u|² = 0: u·C̈ − Lr φ̈ (lc sin ψ) + Lr φ̇² (u·e(φ)) + |u̇|² = 0, with
    // P̈ = Lr (φ̈ ẑ×e(φ) − φ̇² e(φ)).
    let u_e = u[0] * cphi + u[1] * sphi;
    let phidd =
        (u[0] * cdd[0] + u[1] * cdd[1] + lr * phid * phid * u_e + ud[0] * ud[0] + ud[1] * ud[1]) / lever;
    let phid2 = phid * phid;
    let pdd = [-e[1] * phidd - e[0] * phid2, e[0] * phidd - e[1] * phid2];
    let udd = [cdd[0] - pdd[0], cdd[1] - pdd[1]];
    // ü = lc (γ̈ ẑ×e(γ) − γ̇² e(γ)).
    let gammadd = (cg * udd[1] - sg * udd[0]) / lc;

    let phi = sphi.atan2(cphi);
    let rocker = Angle { pos: phi, vel: phid, acc: phidd, cos: cphi, sin: sphi };
    let coupler =
        Angle { pos: sg.atan2(cg) - phi, vel: gammad - phid, acc: gammadd - phidd, cos: cpsi, sin: spsi };
    Closed { rocker, coupler, crank: r, crank_lever: r[0] * sg - r[1] * cg, chord2 }
}

/// The pin the output link's pull acts on, the coupler's force from two moment balances about z
/// (the pins carry no moment): the coupler about the shared pin, `M_K − lc·gy = 0`, and the
/// output link about its joint, `M_J + r × g = 0`; `g = (gx, gy)` is the force the output link
/// exerts on the coupler at `C`, in coupler axes. `m_coupler` and `m_output` are the tree sums'
/// moments about z (`ᴷF.n_z`, `ᴶF.n_z`), `closed` the linkage at this state.
pub fn coupler_force<S: Scalar>(lc: S, closed: &Closed<S>, m_coupler: S, m_output: S) -> [S; 2] {
    let gy = m_coupler / lc;
    // r × e⊥(γ) with e⊥(γ) = ẑ×e(γ), in terms of sin and cos of γ = φ + ψ.
    let (r, cg, sg) = (closed.crank, gamma_cos(closed), gamma_sin(closed));
    let r_perp = r[0] * cg + r[1] * sg;
    let gx = -(m_output + gy * r_perp) / closed.crank_lever;
    [gx, gy]
}

/// `cos γ`, the coupler's direction in `Bc` axes.
pub fn gamma_cos<S: Scalar>(closed: &Closed<S>) -> S {
    closed.rocker.cos * closed.coupler.cos - closed.rocker.sin * closed.coupler.sin
}

/// `sin γ`.
pub fn gamma_sin<S: Scalar>(closed: &Closed<S>) -> S {
    closed.rocker.sin * closed.coupler.cos + closed.rocker.cos * closed.coupler.sin
}

/// Whether the linkage closes at `q` on the side of both dead centres that `home` is on, with
/// `|sin|` of both at least [`SINGULAR_SIN`]: the rocker and the coupler not aligned (where the
/// two circles touch and the loop stops closing), the coupler and the output crank not aligned
/// (where the cylinder's lever on the output vanishes).
fn closes_like(g: &FourBarGeometry<f64>, q: f64, home: &Closed<f64>) -> Option<Closed<f64>> {
    let c = close(g, q, 0.0, 0.0);
    let crank = c.crank[0].hypot(c.crank[1]);
    let (rocker_sin, crank_sin) = (c.coupler.sin, c.crank_lever / crank);
    let same = |a: f64, b: f64| a * b > 0.0 && a.abs() >= SINGULAR_SIN;
    (c.chord2 > 0.0 && same(rocker_sin, home.coupler.sin) && same(crank_sin, home.crank_lever)).then_some(c)
}

/// The interval of the coordinate around `near` (usually home) where the linkage closes away
/// from both dead centres on `near`'s side of each (`closes_like`), the rocker angle keeps the
/// sign of its sine at `near` (the triangle's assembly branch, flat at `|sin| <` [`FLAT_SIN`])
/// and `stroke_ok(rocker angle)` holds; `q(θ)` is the output joint's angle. Scanned outward in
/// steps of 1 mrad for at most half a turn each way (the first step that fails ends the interval),
/// then bisected to the last bit; `(near, near)` when `near` itself fails.
pub fn valid_interval(
    g: &FourBarGeometry<f64>,
    q: impl Fn(f64) -> f64,
    near: f64,
    stroke_ok: impl Fn(f64) -> bool,
) -> (f64, f64) {
    let home = close(g, q(near), 0.0, 0.0);
    let side = home.rocker.sin;
    let valid = |theta: f64| {
        closes_like(g, q(theta), &home).is_some_and(|c| {
            c.rocker.sin * side > 0.0 && c.rocker.sin.abs() >= FLAT_SIN && stroke_ok(c.rocker.pos)
        })
    };
    if !valid(near) {
        return (near, near);
    }
    const STEP: f64 = 1e-3;
    let edge = |dir: f64| {
        let mut inside = near;
        for k in 1..=(PI / STEP) as usize {
            let x = near + dir * STEP * k as f64;
            if !valid(x) {
                let (mut a, mut b) = (inside, x);
                // Halving 1 mrad 60 times reaches below an ulp of any angle.
                for _ in 0..60 {
                    let m = 0.5 * (a + b);
                    if m == a || m == b {
                        break;
                    }
                    if valid(m) {
                        a = m;
                    } else {
                        b = m;
                    }
                }
                return a;
            }
            inside = x;
        }
        inside
    };
    (edge(-1.0), edge(1.0))
}

/// [`valid_interval`] with the stroke of the rocker's triangle `tri` inside `[0, stroke]`;
/// `tri`'s offset and sign are the output joint's, `q = offset + sign·θ`.
pub(super) fn stroke_range(g: &FourBarGeometry<f64>, tri: &Triangle, stroke: f64, near: f64) -> (f64, f64) {
    let rocker = Triangle { offset: 0.0, sign: 1.0, ..*tri };
    valid_interval(
        g,
        |theta| tri.joint_angle(theta),
        near,
        |phi| (0.0..=stroke).contains(&rocker.stroke_at(phi)),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A parallelogram: `R = (1, 0)`, `J = (0, 0)`, `Lr = |c| = 0.5`, `lc = 1`: the rocker turns
    /// with the output link (`φ = q`) and the coupler stays parallel to `Bc`'s x axis.
    fn parallelogram() -> FourBarGeometry<f64> {
        FourBarGeometry {
            pivot_to_hinge: 1.0,
            rocker_length: 0.5,
            output_joint: [0.0, 0.0],
            output_pin: [0.5, 0.0],
            coupler_length: 1.0,
            branch: -1.0,
        }
    }

    #[test]
    fn a_parallelogram_turns_the_rocker_with_the_output() {
        let g = parallelogram();
        let s = close(&g, 0.7, 0.3, -0.2);
        let close_to = |a: f64, b: f64| (a - b).abs() < 1e-12;
        assert!(close_to(s.rocker.pos, 0.7), "{:?}", s.rocker);
        assert!(close_to(s.rocker.vel, 0.3) && close_to(s.rocker.acc, -0.2), "{:?}", s.rocker);
        // The coupler from P back to C points along −x; ψ = γ − φ = π − q.
        assert!(close_to(gamma_cos(&s), -1.0) && close_to(gamma_sin(&s), 0.0));
        assert!(close_to(s.coupler.vel, -0.3) && close_to(s.coupler.acc, 0.2));
        // Negative control: the other branch is a crossed linkage, φ ≠ q.
        let crossed = close(&FourBarGeometry { branch: 1.0, ..g }, 0.7, 0.3, -0.2);
        assert!((crossed.rocker.pos - 0.7).abs() > 0.1, "{:?}", crossed.rocker);
    }

    /// Rates and accelerations against central differences of the positions, on a linkage that is
    /// neither symmetric nor a parallelogram, on both branches.
    #[test]
    fn rates_are_the_derivatives_of_the_positions() {
        for branch in [1.0, -1.0] {
            let g = FourBarGeometry {
                pivot_to_hinge: 0.9,
                rocker_length: 0.45,
                output_joint: [1.6, 0.2],
                output_pin: [-0.35, 0.25],
                coupler_length: 0.8,
                branch,
            };
            let (q0, qd, qdd) = (0.4, 0.7, -1.3);
            // q(t) = q0 + qd t + qdd t²/2 about t = 0.
            let at = |t: f64| close(&g, q0 + qd * t + 0.5 * qdd * t * t, qd + qdd * t, qdd);
            let h = 1e-4;
            let (m, z, p) = (at(-h), at(0.0), at(h));
            let unwrap = |a: f64, b: f64| {
                a + (b - a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
            };
            for (name, f) in [
                ("rocker", (|s: &Closed<f64>| s.rocker) as fn(&Closed<f64>) -> Angle<f64>),
                ("coupler", |s| s.coupler),
            ] {
                let (fm, fz, fp) = (f(&m), f(&z), f(&p));
                let vel = (unwrap(fz.pos, fp.pos) - unwrap(fz.pos, fm.pos)) / (2.0 * h);
                let acc = (fp.vel - fm.vel) / (2.0 * h);
                assert!((vel - fz.vel).abs() < 1e-7, "{name} {branch}: {vel} vs {}", fz.vel);
                assert!((acc - fz.acc).abs() < 1e-6, "{name} {branch}: {acc} vs {}", fz.acc);
            }
            assert!(z.chord2 > 0.0);
        }
    }

    #[test]
    fn a_loop_that_cannot_close_has_a_negative_chord() {
        // The output pin 3 m from the hinge: 0.5 + 1 cannot reach it.
        let g = FourBarGeometry { output_joint: [4.0, 0.0], ..parallelogram() };
        let s = close(&g, 0.0, 0.0, 0.0);
        assert!(s.chord2 < 0.0 && s.rocker.pos.is_nan(), "{s:?}");
    }
}
