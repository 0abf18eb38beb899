//! Valve, chamber and friction physics of a hydraulic cylinder (vdc-control.md §2.6, §3.2–3.4),
//! shared by the controller's actuator level (`control::actuator`) and the plant of a
//! closed-loop simulation, all generic over [`Scalar`] and free of allocation.
//!
//! Every saturation and sign switch is a [`Scalar`] choice ([`signed_sqrt`], [`step`],
//! [`clamp`], [`Scalar::select`]), never a Rust `if` on a value, so the same functions run in
//! `f64` and trace into the generated code bit for bit.
//!
//! Notation (vdc-control.md §2.6): `x` the stroke, `ẋ` its rate, `pa`, `pb` the chamber
//! pressures, `pS`, `pR` supply and return, `u` the valve command, `θ_v = [cp1, cn1, cp2, cn2]`
//! the orifice coefficients, `θ_d = [1/β, Aa, Ab, c_l]`, `θ_f = [F_C+, F_C−, k0, b+, b−, F_S+,
//! F_S−]`.

use crate::model::{Cylinder, Hydraulics};
use crate::scalar::{clamp, signed_sqrt, step, Scalar};

/// A cylinder's chamber geometry: what the effective lengths and the continuity equations need.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Chambers<S> {
    /// Piston-side area Aa, m².
    pub piston_area: S,
    /// Rod-side (annulus) area Ab, m².
    pub annulus_area: S,
    /// Hose (dead) volumes `[V0a, V0b]`, m³.
    pub hose_volumes: [S; 2],
    /// Stroke sp, m.
    pub stroke: S,
}

impl<S: Scalar> Chambers<S> {
    /// The model's cylinder, when it has hose volumes.
    pub fn from_cylinder(cylinder: &Cylinder) -> Option<Self> {
        let [va, vb] = cylinder.hose_volumes?;
        Some(Chambers {
            piston_area: S::lit(cylinder.piston_area()),
            annulus_area: S::lit(cylinder.annulus_area()),
            hose_volumes: [S::lit(va), S::lit(vb)],
            stroke: S::lit(cylinder.stroke),
        })
    }
}

/// The true orifice coefficients `θ_v = [cp1, cn1, cp2, cn2]`, all `Q_N/√Δp_N` (vdc-control.md
/// §3.2), m³/(s·√Pa), when the model gives the cylinder's valve nominal flow.
pub fn valve_coefficients(cylinder: &Cylinder, hydraulics: &Hydraulics) -> Option<[f64; 4]> {
    let c = cylinder.valve_nominal_flow? / hydraulics.valve_nominal_pressure_drop.sqrt();
    Some([c; 4])
}

/// Oil data of the continuity equations (vdc-control.md §3.3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Oil<S> {
    /// Bulk modulus β, Pa.
    pub bulk_modulus: S,
    /// Internal leakage coefficient c_l, m³/(s·Pa): `Q_L = c_l (pa − pb)`.
    pub leakage: S,
}

/// The pressures the valve sees, Pa.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pressures<S> {
    /// Chamber A (piston side), pa.
    pub a: S,
    /// Chamber B (rod side), pb.
    pub b: S,
    /// Supply, pS.
    pub supply: S,
    /// Return, pR.
    pub ret: S,
}

/// The constants of the friction model of vdc-control.md §3.4 (Zhu & Piedboeuf).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrictionConstants<S> {
    /// Bristle deflection at steady sliding z_ss, m.
    pub bristle: S,
    /// Standstill switch gain δ1, s/m: `L = 1/(1 + (δ1 w)³)`.
    pub standstill: S,
    /// Softening δ of the static term, 1/N: `φ_f(F) = F/(1 + δ|F|)`.
    pub softening: S,
    /// Viscous scale φ_v (the regressor's viscous columns are `φ_v ẋ`).
    pub viscous_scale: S,
    /// Corner of the speed filter of the standstill switch, 1/s: `ẇ = c (|ẋ| − w)`.
    pub standstill_filter: S,
}

impl FrictionConstants<f64> {
    /// The constants of a cylinder's friction data.
    pub fn of(f: &crate::model::controller::Friction) -> Self {
        FrictionConstants {
            bristle: f.bristle,
            standstill: f.standstill,
            softening: f.softening,
            viscous_scale: f.viscous_scale,
            standstill_filter: f.standstill_filter,
        }
    }

    /// The same constants in another scalar type (`Sym::lit` for a traced graph).
    pub fn map<T>(self, f: impl Fn(f64) -> T) -> FrictionConstants<T> {
        FrictionConstants {
            bristle: f(self.bristle),
            standstill: f(self.standstill),
            softening: f(self.softening),
            viscous_scale: f(self.viscous_scale),
            standstill_filter: f(self.standstill_filter),
        }
    }

    /// The published constants (vdc-control.md §4): z_ss 5e-4 m, δ1 3e4 s/m, δ 1 N⁻¹, φ_v 5,
    /// filter 10 s⁻¹.
    pub const PUBLISHED: Self = FrictionConstants {
        bristle: 5e-4,
        standstill: 3e4,
        softening: 1.0,
        viscous_scale: 5.0,
        standstill_filter: 10.0,
    };
}

/// `Σ a_i b_i`, left to right: a regressor times its parameters.
pub fn dot<S: Scalar, const N: usize>(a: &[S; N], b: &[S; N]) -> S {
    a.iter().zip(b).fold(S::zero(), |acc, (&x, &y)| acc + x * y)
}

/// The effective lengths `[ha, hb] = [V0a/Aa + x, V0b/Ab + sp − x]` (vdc-control.md §2.6),
/// which include the hose volumes, m.
pub fn effective_lengths<S: Scalar>(c: &Chambers<S>, x: S) -> [S; 2] {
    [c.hose_volumes[0] / c.piston_area + x, c.hose_volumes[1] / c.annulus_area + c.stroke - x]
}

/// The piston force `f_p = Aa pa − Ab pb` (vdc-control.md §2.6 item 1, §3.4), N.
pub fn piston_force<S: Scalar>(c: &Chambers<S>, pa: S, pb: S) -> S {
    c.piston_area * pa - c.annulus_area * pb
}

/// The orifice flows `[Qa, Qb]` into the chambers for the valve opening `u` (vdc-control.md
/// §3.2), m³/s:
/// `Qa = cp1 √̃(pS−pa) u S(u) + cn1 √̃(pa−pR) u S(−u)`,
/// `Qb = −cn2 √̃(pb−pR) u S(u) − cp2 √̃(pS−pb) u S(−u)`.
pub fn orifice_flows<S: Scalar>(valve: &[S; 4], u: S, p: &Pressures<S>) -> [S; 2] {
    let [cp1, cn1, cp2, cn2] = *valve;
    let (open, close) = (step(u), step(-u));
    let qa = cp1 * signed_sqrt(p.supply - p.a) * u * open + cn1 * signed_sqrt(p.a - p.ret) * u * close;
    let qb = -(cn2 * signed_sqrt(p.b - p.ret) * u * open) - cp2 * signed_sqrt(p.supply - p.b) * u * close;
    [qa, qb]
}

/// The chamber pressure rates `[ṗa, ṗb]` of the continuity equations with internal leakage
/// `Q_L = c_l (pa − pb)` (vdc-control.md §3.3), Pa/s:
/// `ṗa = β (Qa − Aa ẋ − Q_L)/(V0a + Aa x)`, `ṗb = β (Qb + Ab ẋ + Q_L)/(V0b + Ab (sp − x))`.
///
/// The published plant also clamps the integrated pressures to `[pR, pS]`; that is the
/// integrator's business ([`clamp_pressure`]), not applied here.
pub fn chamber_rates<S: Scalar>(
    c: &Chambers<S>,
    oil: &Oil<S>,
    flows: [S; 2],
    x: S,
    xdot: S,
    pa: S,
    pb: S,
) -> [S; 2] {
    let leak = oil.leakage * (pa - pb);
    let va = c.hose_volumes[0] + c.piston_area * x;
    let vb = c.hose_volumes[1] + c.annulus_area * (c.stroke - x);
    [
        oil.bulk_modulus * (flows[0] - c.piston_area * xdot - leak) / va,
        oil.bulk_modulus * (flows[1] + c.annulus_area * xdot + leak) / vb,
    ]
}

/// The published plant's pressure limit: `p` clamped to `[pR, pS]` (vdc-control.md §3.3).
pub fn clamp_pressure<S: Scalar>(p: S, ret: S, supply: S) -> S {
    clamp(p, ret, supply)
}

/// The hydraulic regressor `Y_d` for the piston force rate `ḟ` (vdc-control.md §2.6 item 4):
/// `[ḟ, ẋ/ha, ẋ/hb, (pa − pb)(Aa V0b + Ab V0a + Aa Ab sp)/((V0a + Aa x)(V0b + Ab (sp − x)))]`,
/// so that with the true `θ_d = [1/β, Aa, Ab, c_l]` and `ḟ = Aa ṗa − Ab ṗb` of
/// [`chamber_rates`], `Y_d θ_d = Qa/ha − Qb/hb`.
pub fn flow_regressor<S: Scalar>(c: &Chambers<S>, force_rate: S, x: S, xdot: S, pa: S, pb: S) -> [S; 4] {
    let [ha, hb] = effective_lengths(c, x);
    let (aa, ab) = (c.piston_area, c.annulus_area);
    let [va, vb] = c.hose_volumes;
    let leak =
        (pa - pb) * (aa * vb + ab * va + aa * ab * c.stroke) / ((va + aa * x) * (vb + ab * (c.stroke - x)));
    [force_rate, xdot / ha, xdot / hb, leak]
}

/// The valve command that makes `Y_v(u) θ_v = y_r`, by the sign of `y_r` (vdc-control.md
/// §2.6 item 5), before saturation (the caller saturates to [−1, 1]):
/// `y_r > 0`: `u = y_r/(cp1 √̃(pS−pa)/ha + cn2 √̃(pb−pR)/hb)`, else
/// `u = y_r/(cp2 √̃(pS−pb)/hb + cn1 √̃(pa−pR)/ha)`.
///
/// When the chosen denominator is not positive (no flow is possible in that direction, e.g.
/// `pa = pS` and `pb = pR`, or pressures outside [pR, pS]) the command is `sgn(y_r)`, the limit
/// of a vanishing positive denominator, instead of an infinite or NaN quotient.
pub fn valve_command<S: Scalar>(c: &Chambers<S>, valve: &[S; 4], y_r: S, x: S, p: &Pressures<S>) -> S {
    let [cp1, cn1, cp2, cn2] = *valve;
    let [ha, hb] = effective_lengths(c, x);
    let extend = cp1 * signed_sqrt(p.supply - p.a) / ha + cn2 * signed_sqrt(p.b - p.ret) / hb;
    let retract = cp2 * signed_sqrt(p.supply - p.b) / hb + cn1 * signed_sqrt(p.a - p.ret) / ha;
    let den = S::select(y_r, extend, retract);
    let sign = S::select(y_r, S::one(), S::select(-y_r, -S::one(), S::zero()));
    S::select(den, y_r / den, sign)
}

/// The valve regressor `Y_v(u)` (vdc-control.md §2.6 item 6), evaluated with the unsaturated
/// command: `[√̃(pS−pa)S(u)u/ha, √̃(pa−pR)S(−u)u/ha, √̃(pS−pb)S(−u)u/hb, √̃(pb−pR)S(u)u/hb]`,
/// so that `Y_v θ_v = Qa/ha − Qb/hb` with [`orifice_flows`].
pub fn valve_regressor<S: Scalar>(c: &Chambers<S>, u: S, x: S, p: &Pressures<S>) -> [S; 4] {
    let [ha, hb] = effective_lengths(c, x);
    let (open, close) = (step(u), step(-u));
    [
        signed_sqrt(p.supply - p.a) * open * u / ha,
        signed_sqrt(p.a - p.ret) * close * u / ha,
        signed_sqrt(p.supply - p.b) * close * u / hb,
        signed_sqrt(p.b - p.ret) * open * u / hb,
    ]
}

/// The standstill switch `L = 1/(1 + (δ1 |w|)³)` (vdc-control.md §3.4): one at rest, towards
/// zero when sliding. (`w ≥ 0` by its update; the `|·|` keeps `L` finite for any state.)
pub fn standstill_switch<S: Scalar>(f: &FrictionConstants<S>, w: S) -> S {
    let s = f.standstill * w.abs();
    S::one() / (S::one() + s * s * s)
}

/// The friction regressor `Y_f(ẋ, z, w, F)` (vdc-control.md §3.4), 7 columns for
/// `θ_f = [F_C+, F_C−, k0, b+, b−, F_S+, F_S−]`:
/// `[(1−L)g(z)S(z), −(1−L)g(−z)S(−z), (1−L), (1−L)S(ẋ)φ_v ẋ, (1−L)S(−ẋ)φ_v ẋ, S(F)Lφ_f(F),
/// S(−F)Lφ_f(F)]`, with `g(z) = sat(z/z_ss, 0, 1)`, `L` of [`standstill_switch`] and
/// `φ_f(F) = F/(1 + δ|F|)`; `F` is the piston force `f_p`.
pub fn friction_regressor<S: Scalar>(f: &FrictionConstants<S>, xdot: S, z: S, w: S, force: S) -> [S; 7] {
    let l = standstill_switch(f, w);
    let m = S::one() - l;
    let g = |z: S| clamp(z / f.bristle, S::zero(), S::one());
    let phi = force / (S::one() + f.softening * force.abs());
    [
        m * g(z) * step(z),
        -(m * g(-z) * step(-z)),
        m,
        m * step(xdot) * f.viscous_scale * xdot,
        m * step(-xdot) * f.viscous_scale * xdot,
        step(force) * l * phi,
        step(-force) * l * phi,
    ]
}

/// One forward-Euler step of length `dt` of the friction states `[z, w]` (vdc-control.md
/// §3.4): `ż = ẋ − |ẋ| z/z_ss`, `ẇ = c (|ẋ| − w)`, evaluated at the current state (the
/// regressor of this sample uses the states before the step).
///
/// The new `z` is kept in `[−z_ss, z_ss]`, where the continuous `z` stays. This never acts
/// while `dt |ẋ|/z_ss ≤ 1` (|ẋ| ≤ 0.5 m/s at the published 1 ms and 5e-4 m): then the Euler
/// map is monotone and keeps that interval, as published. Faster, the published map overshoots
/// and, beyond `dt |ẋ|/z_ss = 2`, diverges; the limit keeps the state finite (and `g(z)`
/// saturates at `|z| = z_ss` anyway).
pub fn friction_update<S: Scalar>(f: &FrictionConstants<S>, xdot: S, z: S, w: S, dt: S) -> [S; 2] {
    let speed = xdot.abs();
    let z_next = z + dt * (xdot - speed * z / f.bristle);
    let w_next = w + dt * f.standstill_filter * (speed - w);
    [clamp(z_next, -f.bristle, f.bristle), w_next]
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::symbolic::{trace, Sym};

    pub(crate) use crate::rng::Rng;

    pub(crate) const SUPPLY: f64 = 190e5;
    pub(crate) const RETURN: f64 = 10e5;
    pub(crate) const BETA: f64 = 800e6;

    /// The published lift and extension cylinders (vdc-control.md §4): D 80/45 mm, sp 0.59 m,
    /// V0 3e-3 m³; D 50/30 mm, sp 1.1 m, V0 5e-3 m³; with their valve coefficients.
    pub(crate) fn published() -> [(Chambers<f64>, [f64; 4]); 2] {
        let area = |d: f64| std::f64::consts::FRAC_PI_4 * d * d;
        let c1 = 100e-3 / 60.0 / 70e5f64.sqrt();
        let c3 = 40e-3 / 60.0 / 70e5f64.sqrt();
        [
            (
                Chambers {
                    piston_area: area(0.08),
                    annulus_area: area(0.08) - area(0.045),
                    hose_volumes: [3e-3; 2],
                    stroke: 0.59,
                },
                [c1; 4],
            ),
            (
                Chambers {
                    piston_area: area(0.05),
                    annulus_area: area(0.05) - area(0.03),
                    hose_volumes: [5e-3; 2],
                    stroke: 1.1,
                },
                [c3; 4],
            ),
        ]
    }

    /// A random cylinder state: stroke inside its range, rate, pressures in [pR, pS].
    pub(crate) fn state(rng: &mut Rng, c: &Chambers<f64>) -> (f64, f64, Pressures<f64>) {
        let x = rng.range(0.0, c.stroke);
        let xdot = rng.range(-0.5, 0.5);
        let p = Pressures {
            a: rng.range(RETURN, SUPPLY),
            b: rng.range(RETURN, SUPPLY),
            supply: SUPPLY,
            ret: RETURN,
        };
        (x, xdot, p)
    }

    /// `Qa/ha − Qb/hb`, the flow term of vdc-control.md §2.6, from the flows.
    fn flow_term(c: &Chambers<f64>, q: [f64; 2], x: f64) -> f64 {
        let [ha, hb] = effective_lengths(c, x);
        q[0] / ha - q[1] / hb
    }

    /// The model's cylinders map onto the published numbers (vdc-control.md §4: Aa 5.02655e-3,
    /// Ab 3.43612e-3 m², c 6.29941e-7 m³/(s·√Pa) for the lift cylinder).
    #[test]
    fn model_cylinders_give_the_published_numbers() {
        let model =
            crate::model::Model::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/../model.yaml")).unwrap();
        let hydraulics = model.hydraulics.unwrap();
        let lift = &model.cylinders[0];
        let c = Chambers::<f64>::from_cylinder(lift).unwrap();
        assert!((c.piston_area - 5.02655e-3).abs() < 5e-9 && (c.annulus_area - 3.43612e-3).abs() < 5e-9);
        assert_eq!(c.hose_volumes, [3e-3; 2]);
        let v = valve_coefficients(lift, &hydraulics).unwrap();
        assert!((v[0] - 6.29941e-7).abs() < 5e-13);
    }

    /// vdc-control.md §2.6 item 4: `Y_d(ḟ_p) θ_d = Qa/ha − Qb/hb` with `ḟ_p = Aa ṗa − Ab ṗb` from
    /// the continuity equations (leakage included; c_l up to 1e-11 so that it matters), on
    /// random states and openings. Measured worst 4.7e-16 relative to the largest term; tolerance
    /// 1e-14. Negative control: the rates without leakage miss by at least 3.8e-6 (checked
    /// > 1e-6) on every sample.
    #[test]
    fn flow_regressor_matches_the_continuity_equations() {
        let mut rng = Rng::new(1);
        let (mut worst, mut control) = (0.0f64, f64::INFINITY);
        for (c, valve) in published() {
            for _ in 0..2000 {
                let (x, xdot, p) = state(&mut rng, &c);
                let u = rng.range(-1.0, 1.0);
                let oil = Oil { bulk_modulus: BETA, leakage: rng.range(1e-12, 1e-11) };
                let q = orifice_flows(&valve, u, &p);
                let theta_d = [1.0 / BETA, c.piston_area, c.annulus_area, oil.leakage];
                let force_rate = |oil: &Oil<f64>| {
                    let r = chamber_rates(&c, oil, q, x, xdot, p.a, p.b);
                    c.piston_area * r[0] - c.annulus_area * r[1]
                };
                let y = flow_regressor(&c, force_rate(&oil), x, xdot, p.a, p.b);
                let want = flow_term(&c, q, x);
                let scale = y.iter().zip(&theta_d).map(|(a, b)| (a * b).abs()).fold(want.abs(), f64::max);
                worst = worst.max((dot(&y, &theta_d) - want).abs() / scale);
                let dry = Oil { leakage: 0.0, ..oil };
                let y = flow_regressor(&c, force_rate(&dry), x, xdot, p.a, p.b);
                control = control.min((dot(&y, &theta_d) - want).abs() / scale);
            }
        }
        assert!(worst < 1e-14, "worst {worst:e}");
        assert!(control > 1e-6, "negative control {control:e}");
    }

    /// vdc-control.md §2.6 item 6: `Y_v(u) θ_v = Qa/ha − Qb/hb` with the orifice flows, random
    /// (distinct) coefficients. Measured worst 4.7e-16 relative; tolerance 1e-14. Negative
    /// control: θ_v in another order (cp1 ↔ cn1, cp2 ↔ cn2) misses by up to 1.6 (checked > 1e-3).
    #[test]
    fn valve_regressor_matches_the_orifice_flows() {
        let mut rng = Rng::new(2);
        let (mut worst, mut control) = (0.0f64, 0.0f64);
        for (c, nominal) in published() {
            for _ in 0..2000 {
                let (x, _, p) = state(&mut rng, &c);
                let u = rng.range(-1.0, 1.0);
                let valve = nominal.map(|v| v * rng.range(0.5, 1.5));
                let want = flow_term(&c, orifice_flows(&valve, u, &p), x);
                let y = valve_regressor(&c, u, x, &p);
                let scale = want.abs().max(1e-300);
                worst = worst.max((dot(&y, &valve) - want).abs() / scale);
                let swapped = [valve[1], valve[0], valve[3], valve[2]];
                control = control.max((dot(&y, &swapped) - want).abs() / scale);
            }
        }
        assert!(worst < 1e-14, "worst {worst:e}");
        assert!(control > 1e-3, "negative control {control:e}");
    }

    /// vdc-control.md §2.6 item 5: the command inverts the valve map. For random states and
    /// required flow terms in the reachable range, the unsaturated `u` satisfies `Y_v(u) θ_v =
    /// y_r` and the plant's orifice flows deliver it. Measured worst 4.4e-16 relative; tolerance
    /// 1e-14. Negative control: dividing by the other direction's denominator misses by at least
    /// 0.1 (checked > 1e-3) on states whose two denominators differ by 10 %.
    #[test]
    fn valve_command_inverts_the_valve_map() {
        let mut rng = Rng::new(3);
        let (mut worst, mut control, mut unsaturated) = (0.0f64, f64::INFINITY, 0);
        for (c, nominal) in published() {
            for _ in 0..4000 {
                let (x, _, p) = state(&mut rng, &c);
                let valve = nominal.map(|v| v * rng.range(0.7, 1.4));
                let [ha, hb] = effective_lengths(&c, x);
                let reach = valve[0] * (SUPPLY - RETURN).sqrt() * (1.0 / ha + 1.0 / hb);
                let y_r = rng.range(-0.5, 0.5) * reach;
                let u = valve_command(&c, &valve, y_r, x, &p);
                assert!(u.is_finite() && (u > 0.0) == (y_r > 0.0));
                if u.abs() > 1.0 {
                    continue;
                }
                unsaturated += 1;
                let y = dot(&valve_regressor(&c, u, x, &p), &valve);
                let delivered = flow_term(&c, orifice_flows(&valve, u, &p), x);
                worst = worst.max((y - y_r).abs() / y_r.abs()).max((delivered - y_r).abs() / y_r.abs());
                // The other branch's command (−y_r's denominator, with y_r's sign).
                let other = -valve_command(&c, &valve, -y_r, x, &p);
                let [e, r] = [
                    valve[0] * signed_sqrt(p.supply - p.a) / ha + valve[3] * signed_sqrt(p.b - p.ret) / hb,
                    valve[2] * signed_sqrt(p.supply - p.b) / hb + valve[1] * signed_sqrt(p.a - p.ret) / ha,
                ];
                if (e - r).abs() > 0.1 * e.max(r) && other.abs() <= 1.0 {
                    let y = dot(&valve_regressor(&c, other, x, &p), &valve);
                    control = control.min((y - y_r).abs() / y_r.abs());
                }
            }
        }
        assert!(unsaturated > 4000, "{unsaturated} unsaturated samples");
        assert!(worst < 1e-14, "worst {worst:e}");
        assert!(control > 1e-3, "negative control {control:e}");
    }

    /// No NaN or infinity at the pressure extremes: every pressure at pS or pR exactly (√̃0),
    /// including the corners where neither direction can flow, and the zero command.
    #[test]
    fn extreme_pressures_stay_finite() {
        for (c, valve) in published() {
            for (a, b) in [(SUPPLY, RETURN), (RETURN, SUPPLY), (SUPPLY, SUPPLY), (RETURN, RETURN)] {
                let p = Pressures { a, b, supply: SUPPLY, ret: RETURN };
                for y_r in [-1.0, -1e-9, 0.0, 1e-9, 1.0] {
                    let u = valve_command(&c, &valve, y_r, 0.3, &p);
                    assert!(u.is_finite(), "u({a}, {b}, {y_r}) = {u}");
                    assert!(u == 0.0 || (u > 0.0) == (y_r > 0.0));
                    let y = valve_regressor(&c, u, 0.3, &p);
                    let q = orifice_flows(&valve, u, &p);
                    assert!(y.iter().chain(&q).all(|v| v.is_finite()));
                }
            }
        }
        // The corner pa = pS, pb = pR: no extending flow, so full opening.
        let (c, valve) = published()[0];
        let p = Pressures { a: SUPPLY, b: RETURN, supply: SUPPLY, ret: RETURN };
        assert_eq!(valve_command(&c, &valve, 1e-3, 0.3, &p), 1.0);
        assert_eq!(clamp_pressure(200e5, RETURN, SUPPLY), SUPPLY);
        assert_eq!(clamp_pressure(5e5, RETURN, SUPPLY), RETURN);
    }

    /// Runs the friction states to convergence at a constant rate.
    fn converge(f: &FrictionConstants<f64>, xdot: f64, steps: usize) -> [f64; 2] {
        let mut s = [0.0, 0.0];
        for _ in 0..steps {
            s = friction_update(f, xdot, s[0], s[1], 1e-3);
        }
        s
    }

    /// vdc-control.md §3.4: in steady sliding (z = ±z_ss, w = |ẋ|, converged by iterating the
    /// state update for 20 s at 1 ms) the friction is `(1 − L)(±F_C± + k0 + φ_v b± ẋ) +
    /// L φ_f(F) F_S±` with `L = 1/(1 + (δ1 |ẋ|)³)`, written out independently here; at the
    /// published numbers and ẋ = 0.1 m/s that is `F_C+ + 5 b+ ẋ = 5500 N` up to L ≈ 3.7e-11.
    /// Measured worst 2.5e-14 relative; tolerance 1e-12. Negative control: after one step from
    /// rest the friction is far from it.
    #[test]
    fn steady_sliding_friction() {
        let f = FrictionConstants::PUBLISHED;
        let mut rng = Rng::new(4);
        let mut worst = 0.0f64;
        for _ in 0..200 {
            let xdot = rng.range(0.01, 0.45) * if rng.range(0.0, 1.0) < 0.5 { -1.0 } else { 1.0 };
            let theta = [0; 7].map(|_| rng.range(0.0, 5000.0));
            let force = rng.range(-5e4, 5e4);
            let [z, w] = converge(&f, xdot, 20_000);
            let got = dot(&friction_regressor(&f, xdot, z, w, force), &theta);
            let l = 1.0 / (1.0 + (3e4 * xdot.abs()).powi(3));
            let phi = force / (1.0 + force.abs());
            let (coulomb, viscous) = if xdot > 0.0 { (theta[0], theta[3]) } else { (-theta[1], theta[4]) };
            let stat = if force > 0.0 { theta[5] } else { theta[6] };
            let want = (1.0 - l) * (coulomb + theta[2] + 5.0 * viscous * xdot) + l * phi * stat;
            worst = worst.max((got - want).abs() / want.abs());
            // Negative control: one step from rest.
            let [z1, w1] = friction_update(&f, xdot, 0.0, 0.0, 1e-3);
            let early = dot(&friction_regressor(&f, xdot, z1, w1, force), &theta);
            assert!((early - want).abs() > 1e-6 * want.abs());
        }
        assert!(worst < 1e-12, "worst {worst:e}");
        // The published numbers.
        let nominal = [4000.0, 4000.0, 0.0, 3000.0, 3000.0, 0.0, 0.0];
        let [z, w] = converge(&f, 0.1, 20_000);
        let got = dot(&friction_regressor(&f, 0.1, z, w, 1e4), &nominal);
        assert!((got - 5500.0).abs() < 1e-6, "{got}");
    }

    /// L → 1 at rest (vdc-control.md §3.4): from a sliding state, 5 s at ẋ = 0 bring w to
    /// 1.5e-22 of its value and L to one; the Coulomb and viscous columns vanish and the static
    /// one is `φ_f(F)`. Negative control: while sliding at 0.1 m/s L is below 1e-9.
    #[test]
    fn standstill_switch_goes_to_one_at_rest() {
        let f = FrictionConstants::PUBLISHED;
        let [mut z, mut w] = converge(&f, 0.1, 5000);
        assert!(standstill_switch(&f, w) < 1e-9);
        for _ in 0..5000 {
            [z, w] = friction_update(&f, 0.0, z, w, 1e-3);
        }
        assert_eq!(standstill_switch(&f, w), 1.0);
        let y = friction_regressor(&f, 0.0, z, w, 2.0);
        assert_eq!(y[..5], [0.0; 5]);
        assert_eq!(y[5], 2.0 / 3.0);
    }

    /// The state update keeps z in [−z_ss, z_ss] and finite even where the published forward
    /// Euler map diverges (dt |ẋ|/z_ss > 2: |ẋ| > 1 m/s); inside the monotone range it is the
    /// unlimited Euler step. Negative control: the unlimited map at 1.5 m/s overflows.
    #[test]
    fn friction_state_stays_finite() {
        let f = FrictionConstants::PUBLISHED;
        let mut rng = Rng::new(5);
        for _ in 0..1000 {
            let (xdot, z, w) = (rng.range(-0.5, 0.5), rng.range(-5e-4, 5e-4), rng.range(0.0, 1.0));
            let euler = z + 1e-3 * (xdot - xdot.abs() * z / 5e-4);
            assert_eq!(friction_update(&f, xdot, z, w, 1e-3)[0], euler);
        }
        let [z, _] = converge(&f, 1.5, 10_000);
        assert!(z.abs() <= 5e-4);
        let mut unlimited = 0.0f64;
        for _ in 0..10_000 {
            unlimited += 1e-3 * (1.5 - 1.5 * unlimited / 5e-4);
        }
        assert!(!unlimited.is_finite());
    }

    /// The traced graph computes what `f64` does, bit for bit (up to the sign of a zero, which
    /// the graph does not keep and which no choice here depends on: `select` and `step` treat
    /// ±0 alike, and no division by a zero is ever selected): the valve command, both
    /// regressors, the flows, the chamber rates and the friction update traced once on `Sym`
    /// and interpreted with `Graph::eval_into` on random states (both signs of every switch,
    /// pressures at the extremes). Negative control: another state gives other values.
    #[test]
    fn traced_graph_agrees_with_f64_bitwise() {
        let (c, valve) = published()[0];
        let f = FrictionConstants::PUBLISHED;
        // inputs: y_r, x, ẋ, pa, pb, z, w, force rate
        fn all<S: Scalar>(c: &Chambers<S>, valve: &[S; 4], f: &FrictionConstants<S>, i: &[S; 8]) -> Vec<S> {
            let [y_r, x, xdot, pa, pb, z, w, rate] = *i;
            let p = Pressures { a: pa, b: pb, supply: S::lit(SUPPLY), ret: S::lit(RETURN) };
            let u = valve_command(c, valve, y_r, x, &p);
            let oil = Oil { bulk_modulus: S::lit(BETA), leakage: S::lit(1e-16) };
            let q = orifice_flows(valve, u, &p);
            let mut out = vec![u];
            out.extend(valve_regressor(c, u, x, &p));
            out.extend(q);
            out.extend(chamber_rates(c, &oil, q, x, xdot, pa, pb));
            out.extend(flow_regressor(c, rate, x, xdot, pa, pb));
            out.extend(friction_regressor(f, xdot, z, w, piston_force(c, pa, pb)));
            out.extend(friction_update(f, xdot, z, w, S::lit(1e-3)));
            out
        }
        // The constants are literals of the traced graph, so they are made inside the trace.
        let (graph, outputs) = trace(|| {
            let lit = |v: f64| Sym::lit(v);
            let cs = Chambers {
                piston_area: lit(c.piston_area),
                annulus_area: lit(c.annulus_area),
                hose_volumes: c.hose_volumes.map(lit),
                stroke: lit(c.stroke),
            };
            let fs = f.map(lit);
            all(&cs, &valve.map(lit), &fs, &std::array::from_fn(|k| Sym::input(k as u32)))
        })
        .unwrap();
        let mut rng = Rng::new(6);
        let mut values = Vec::new();
        let mut previous: Option<Vec<f64>> = None;
        for n in 0..2000 {
            let (x, xdot, mut p) = state(&mut rng, &c);
            if n % 10 == 0 {
                p.a = SUPPLY;
            }
            if n % 15 == 0 {
                p.b = RETURN;
            }
            let y_r = rng.range(-0.3, 0.3) * if n % 7 == 0 { 0.0 } else { 1.0 };
            let inputs =
                [y_r, x, xdot, p.a, p.b, rng.range(-6e-4, 6e-4), rng.range(0.0, 0.01), rng.range(-1e7, 1e7)];
            let want = all(&c, &valve, &f, &inputs);
            graph.eval_into(&inputs, &mut values);
            let got: Vec<f64> = outputs.iter().map(|s| values[s.id() as usize]).collect();
            // The graph treats −0 and +0 as one number (symbolic/mod.rs), so zeros compare by value.
            let bits =
                |v: &Vec<f64>| v.iter().map(|&x| if x == 0.0 { 0 } else { x.to_bits() }).collect::<Vec<_>>();
            assert_eq!(bits(&got), bits(&want), "inputs {inputs:?}");
            if let Some(prev) = &previous {
                assert_ne!(prev, &got);
            }
            previous = Some(got);
        }
    }

    /// `count` identical cylinders with connected chambers, summed one by one, against the one
    /// cylinder `Cylinder::grouped` makes of them: each cylinder carries `F/n` of the group's
    /// force `F` and `1/n` of its flows, slides at the group's speed with the same bristle and
    /// speed states, and sees the group's pressures. The group's friction (every column of the
    /// §3.4 regressor times θ_f) and its chamber pressure rates agree with the sums to 6.1e-16
    /// relative (measured, of the value or of its terms' size where they cancel); tolerance
    /// 4e-15. Negative control: without `δ/n` the friction misses by 0.22 (pair) and 2.0e-2
    /// (three) relative.
    #[test]
    fn a_group_of_cylinders_is_the_sum_of_its_members() {
        use crate::model::controller::Friction;
        let friction = Friction {
            parameters: [900.0, 700.0, 120.0, 2.5e3, 2.0e3, 0.4, 0.3],
            bristle: Friction::BRISTLE,
            standstill: Friction::STANDSTILL,
            softening: 1e-3,
            viscous_scale: Friction::VISCOUS_SCALE,
            standstill_filter: Friction::STANDSTILL_FILTER,
        };
        let one = Cylinder {
            name: "boom".into(),
            count: 1,
            bore: 0.105,
            rod: 0.075,
            stroke: 1.2,
            hose_volumes: Some([2e-3, 2.5e-3]),
            valve_nominal_flow: Some(3e-3),
            leakage: Some(2e-13),
            friction: Some(friction),
        };
        let friction_force = |c: &Cylinder, xdot: f64, z: f64, w: f64, force: f64| {
            let f = c.friction.as_ref().unwrap();
            dot(&friction_regressor(&FrictionConstants::of(f), xdot, z, w, force), &f.parameters)
        };
        let rates = |c: &Cylinder, q: [f64; 2], x: f64, xdot: f64, pa: f64, pb: f64| {
            let oil = Oil { bulk_modulus: BETA, leakage: c.leakage.unwrap() };
            chamber_rates(&Chambers::from_cylinder(c).unwrap(), &oil, q, x, xdot, pa, pb)
        };
        // Relative to the value, or to a size of its terms where they cancel to less.
        let rel = |a: f64, b: f64, floor: f64| (a - b).abs() / a.abs().max(b.abs()).max(floor);
        let mut rng = Rng::new(21);
        for n in [2u32, 3] {
            let group = Cylinder { count: n, ..one.clone() }.grouped();
            let nf = f64::from(n);
            let (mut worst, mut control) = (0.0f64, 0.0f64);
            let mut wrong = group.clone();
            wrong.friction.as_mut().unwrap().softening = one.friction.unwrap().softening;
            for _ in 0..500 {
                let (xdot, z) = (rng.range(-0.3, 0.3), rng.range(-6e-4, 6e-4));
                let (w, force) = (rng.range(0.0, 0.01), rng.range(-4e5, 4e5));
                let members = nf * friction_force(&one, xdot, z, w, force / nf);
                let coulomb = nf * one.friction.unwrap().parameters[0];
                worst = worst.max(rel(friction_force(&group, xdot, z, w, force), members, coulomb));
                control = control.max(rel(friction_force(&wrong, xdot, z, w, force), members, coulomb));
                let (x, pa, pb) = (rng.range(0.0, 1.2), rng.range(RETURN, SUPPLY), rng.range(RETURN, SUPPLY));
                let q = [rng.range(-3e-3, 3e-3), rng.range(-3e-3, 3e-3)];
                let each = rates(&one, q.map(|v| v / nf), x, xdot, pa, pb);
                let all = rates(&group, q, x, xdot, pa, pb);
                // The rates' terms (flow, piston speed, leakage) cancel: relative to their sizes.
                let leak = group.leakage.unwrap() * (pa - pb).abs();
                let va = group.hose_volumes.unwrap()[0] + group.piston_area() * x;
                let vb = group.hose_volumes.unwrap()[1] + group.annulus_area() * (group.stroke - x);
                let size_a = BETA * (q[0].abs() + group.piston_area() * xdot.abs() + leak) / va;
                let size_b = BETA * (q[1].abs() + group.annulus_area() * xdot.abs() + leak) / vb;
                worst = worst.max(rel(all[0], each[0], size_a)).max(rel(all[1], each[1], size_b));
            }
            eprintln!("{n} cylinders: worst {worst:e}, negative control {control:e}");
            assert!(worst < 4e-15, "{n} cylinders: {worst:e}");
            assert!(control > 1e-3, "{n} cylinders: negative control {control:e}");
            assert_eq!(group.force_of_each(nf * 1234.5), 1234.5);
        }
    }
}
