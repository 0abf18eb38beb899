//! One cylinder's actuator-level control tick (vdc-control.md §2.6 items 1–7): friction
//! compensation, required piston force and its rate, the required flow term `y_r`, the valve
//! command by inverting the valve map, and the hydraulic, valve and friction adaptations.
//!
//! Generic over [`Scalar`], branch-free and without allocation, so the generic controller and
//! the generated code run the same arithmetic. The physics is [`crate::hydraulics`]'s.
//!
//! Order within the tick, as in the published model (`sbFormingControlActions`): the friction
//! and hydraulic estimates are updated with this sample's signals before they are used (their
//! signals do not depend on them), while the valve estimate is delayed by one sample (its signal
//! needs the command it produces: the published model has a Unit Delay after that integrator),
//! so `u[k]` uses `θ̂_v[k−1]` and `θ̂_v[k]` is formed after `u[k]`.

use crate::control::{adapt, filter};
use crate::hydraulics::{
    dot, flow_regressor, friction_regressor, friction_update, piston_force, valve_command, valve_regressor,
    Chambers, FrictionConstants, Pressures,
};
use crate::scalar::{clamp, Scalar};

/// The controller's state for one cylinder, updated in place by [`tick`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CylinderState<S> {
    /// θ̂_d = [1/β, Aa, Ab, c_l] (1/Pa, m², m², m³/(s·Pa)).
    pub hydraulic: [S; 4],
    /// The last adaptation signal s_d of θ̂_d (the trapezoid's previous sample).
    pub hydraulic_signal: [S; 4],
    /// θ̂_v = [cp1, cn1, cp2, cn2], m³/(s·√Pa).
    pub valve: [S; 4],
    /// The last adaptation signal s_v of θ̂_v.
    pub valve_signal: [S; 4],
    /// θ̂_f = [F_C+, F_C−, k0, b+, b−, F_S+, F_S−] (N, N, N, N·s/m, N·s/m, N, N).
    pub friction: [S; 7],
    /// The last adaptation signal s_f of θ̂_f.
    pub friction_signal: [S; 7],
    /// The controller's friction states `[z, w]` (m, m/s).
    pub friction_state: [S; 2],
    /// The required piston force at the previous two samples `[f_p,r[k−1], f_p,r[k−2]]`, N.
    pub force_history: [S; 2],
    /// The state of the low-pass filter on the force rate (see [`filter::step`]).
    pub force_rate_filter: [S; 4],
}

/// Rates and bounds of one adaptive parameter vector (vdc-control.md §2.4, §4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Adaptation<S, const N: usize> {
    /// ρ per element.
    pub rate: [S; N],
    /// θ⁻.
    pub lower: [S; N],
    /// θ⁺.
    pub upper: [S; N],
}

/// One cylinder's controller gains and settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CylinderGains<S> {
    /// k_x, m: the flow term `y_r` (m²/s, a flow over an effective length) per unit rate error.
    pub position_gain: S,
    /// k_f, m²/(N·s): the flow term per unit force error.
    pub force_gain: S,
    /// θ_d's adaptation.
    pub hydraulic: Adaptation<S, 4>,
    /// θ_v's adaptation.
    pub valve: Adaptation<S, 4>,
    /// θ_f's adaptation.
    pub friction: Adaptation<S, 7>,
    /// 1 = friction compensation on, 0 = off (`f_p,r = f_c,r`, θ̂_f frozen).
    pub friction_compensation: S,
    /// Coefficients of the low-pass on the force rate ([`filter::low_pass`], 8 Hz published).
    pub force_rate_filter: [S; 5],
    /// Half the sample period T/2, s.
    pub half_period: S,
    /// 1 = adapt, 0 = every estimate frozen.
    pub adapt: S,
}

/// The cylinder's constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CylinderConstants<S> {
    /// Areas, hose volumes and stroke (the regressors' constants).
    pub chambers: Chambers<S>,
    /// The friction model's constants.
    pub friction: FrictionConstants<S>,
}

/// What the tick reads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorInput<S> {
    /// The required cylinder force f_c,r of the force recursion, N.
    pub required_force: S,
    /// The required stroke rate ẋ_r, m/s.
    pub required_rate: S,
    /// The measured stroke x, m.
    pub stroke: S,
    /// The measured stroke rate ẋ, m/s.
    pub rate: S,
    /// The filtered pressures p̄a, p̄b, p̄S, p̄R, Pa.
    pub pressures: Pressures<S>,
    /// 0 on a fresh controller's first tick (the force history and the force-rate filter then
    /// start at rest at their first input), 1 afterwards.
    pub started: S,
}

/// One actuator-level tick (vdc-control.md §2.6 items 1–7): returns the valve command
/// saturated to [−1, 1] and the required piston force f_p,r, and updates `state`.
pub fn tick<S: Scalar>(
    constants: &CylinderConstants<S>,
    gains: &CylinderGains<S>,
    input: &ActuatorInput<S>,
    state: &mut CylinderState<S>,
) -> (S, S) {
    let c = &constants.chambers;
    let p = &input.pressures;
    let (x, xdot) = (input.stroke, input.rate);
    let half = gains.half_period;
    let period = half + half;

    // 1. Measured piston force.
    let force = piston_force(c, p.a, p.b);
    let rate_error = input.required_rate - xdot;

    // 2. Friction compensation f_f,r = Y_f θ̂_f, with θ̂_f[k] from s_f[k] = Y_fᵀ(ẋ_r − ẋ); the
    // friction states are this sample's (forward Euler: updated at the end).
    let [z, w] = state.friction_state;
    let yf = friction_regressor(&constants.friction, xdot, z, w, force);
    let sf = yf.map(|y| y * rate_error);
    let friction_rate = gains.adapt * gains.friction_compensation;
    adapt_all(&mut state.friction, &sf, &state.friction_signal, &gains.friction, friction_rate, half);
    state.friction_signal = sf;
    let friction = dot(&yf, &state.friction);

    // 3. Required piston force and its rate LPF[(f_p,r[k] − f_p,r[k−2])/(2T)]. A select, not a
    // product with the flag, so that compensation off gives f_c,r exactly.
    let required =
        S::select(gains.friction_compensation, input.required_force + friction, input.required_force);
    let started = input.started;
    let [h1, h2] = state.force_history.map(|h| S::select(started, h, required));
    let difference = (required - h2) / (period + period);
    let mut rate_filter = state.force_rate_filter;
    let fresh = filter::rest(difference);
    for (s, r) in rate_filter.iter_mut().zip(fresh) {
        *s = S::select(started, *s, r);
    }
    let required_rate = filter::step(&gains.force_rate_filter, &mut rate_filter, difference);
    state.force_rate_filter = rate_filter;
    state.force_history = [required, h1];

    // 4. Required flow term y_r = k_x(ẋ_r − ẋ) + k_f(f_p,r − f_p) + Y_d θ̂_d, with θ̂_d[k] from
    // s_d[k] = Y_dᵀ(f_p,r − f_p) (vdc-control.md §2.6 item 7).
    let force_error = required - force;
    let yd = flow_regressor(c, required_rate, x, xdot, p.a, p.b);
    let sd = yd.map(|y| y * force_error);
    adapt_all(&mut state.hydraulic, &sd, &state.hydraulic_signal, &gains.hydraulic, gains.adapt, half);
    state.hydraulic_signal = sd;
    let y_r = gains.position_gain * rate_error + gains.force_gain * force_error + dot(&yd, &state.hydraulic);

    // 5. Valve command with the previous θ̂_v (delayed one sample, as published).
    let u = valve_command(c, &state.valve, y_r, x, p);

    // 6.–7. Valve regressor at the unsaturated command and θ̂_v's update. The sign follows
    // vdc-control.md §7.5's derivation, not the published model's `+`: from §2.6 and §3.3,
    // ė_f/β = −k_f e_f − k_x e_v − Y_d θ̃_d + Y_v θ̃_v (θ̃ = θ̂ − θ), so the Lyapunov terms cancel
    // with θ̂̇_d = ρ Y_dᵀ e_f and θ̂̇_v = −ρ Y_vᵀ e_f. The signal carries the sign; the rate stays
    // positive.
    let yv = valve_regressor(c, u, x, p);
    let sv = yv.map(|y| -(y * force_error));
    adapt_all(&mut state.valve, &sv, &state.valve_signal, &gains.valve, gains.adapt, half);
    state.valve_signal = sv;

    state.friction_state = friction_update(&constants.friction, xdot, z, w, period);
    (clamp(u, -S::one(), S::one()), required)
}

/// Every element of `estimate` by [`adapt::update`], with rates `adaptation.rate × scale`.
fn adapt_all<S: Scalar, const N: usize>(
    estimate: &mut [S; N],
    signal: &[S; N],
    previous: &[S; N],
    adaptation: &Adaptation<S, N>,
    scale: S,
    half_period: S,
) {
    for i in 0..N {
        estimate[i] = adapt::update(
            estimate[i],
            signal[i],
            previous[i],
            adaptation.rate[i] * scale,
            half_period,
            adaptation.lower[i],
            adaptation.upper[i],
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hydraulics::tests::{published, BETA, RETURN, SUPPLY};
    use crate::hydraulics::{chamber_rates, orifice_flows, Oil};
    use crate::rng::Rng;
    use crate::symbolic::{trace, Sym};

    const LEAKAGE: f64 = 1e-12;

    /// The published lift cylinder (vdc-control.md §4) with its friction constants.
    fn lift() -> (CylinderConstants<f64>, [f64; 4]) {
        let (chambers, valve) = published()[0];
        (CylinderConstants { chambers, friction: FrictionConstants::PUBLISHED }, valve)
    }

    fn true_hydraulic(c: &Chambers<f64>) -> [f64; 4] {
        [1.0 / BETA, c.piston_area, c.annulus_area, LEAKAGE]
    }

    /// The published gains of the lift cylinder (vdc-control.md §4), with bounds wide enough
    /// not to act unless a test sets them.
    fn gains(adapt: f64) -> CylinderGains<f64> {
        let (lo, hi) = (-1e300, 1e300);
        CylinderGains {
            position_gain: 5e-3,
            force_gain: 2e-8,
            hydraulic: Adaptation { rate: [1e-17; 4], lower: [lo; 4], upper: [hi; 4] },
            valve: Adaptation { rate: [1e-17; 4], lower: [lo; 4], upper: [hi; 4] },
            friction: Adaptation { rate: [1e5; 7], lower: [lo; 7], upper: [hi; 7] },
            friction_compensation: 1.0,
            force_rate_filter: filter::low_pass(8.0, 1.0, 1e-3),
            half_period: 0.5e-3,
            adapt,
        }
    }

    /// A random running controller state around the true parameters.
    fn running_state(rng: &mut Rng, c: &Chambers<f64>, valve: [f64; 4]) -> CylinderState<f64> {
        let mut r = |lo: f64, hi: f64| rng.range(lo, hi);
        let f1 = r(-2e4, 2e4);
        let (f2, y1) = (f1 + r(-50.0, 50.0), r(-3e4, 3e4));
        CylinderState {
            hydraulic: true_hydraulic(c),
            hydraulic_signal: [0; 4].map(|_| r(-1e3, 1e3)),
            valve,
            valve_signal: [0; 4].map(|_| r(-1e3, 1e3)),
            friction: [4000.0, 4000.0, 0.0, 3000.0, 3000.0, 0.0, 0.0].map(|v| v * r(0.9, 1.1)),
            friction_signal: [0; 7].map(|_| r(-1.0, 1.0)),
            friction_state: [r(-5e-4, 5e-4), r(0.0, 0.3)],
            force_history: [f1, f2],
            force_rate_filter: [(f1 - f2) / 2e-3, r(-3e4, 3e4), y1, y1 + r(-100.0, 100.0)],
        }
    }

    /// A random running input: pressures in [pR, pS], rates and errors the valve can mostly
    /// serve without saturating.
    fn random_input(rng: &mut Rng, c: &Chambers<f64>) -> ActuatorInput<f64> {
        let (x, _, pressures) = crate::hydraulics::tests::state(rng, c);
        let xdot = rng.range(-0.05, 0.05);
        ActuatorInput {
            required_force: piston_force(c, pressures.a, pressures.b) + rng.range(-2e4, 2e4),
            required_rate: xdot + rng.range(-0.05, 0.05),
            stroke: x,
            rate: xdot,
            pressures,
            started: 1.0,
        }
    }

    /// The plant's `ḟ_p = Aa ṗa − Ab ṗb` at the command `u`, with the true valve and the
    /// continuity equations (vdc-control.md §3.2–3.3).
    /// Also returns the scale of its summands `β A (|Q| + A|ẋ|)/V` (the continuity equations
    /// cancel flow against displacement), for relative tolerances.
    fn plant_force_rate(
        c: &Chambers<f64>,
        valve: &[f64; 4],
        u: f64,
        input: &ActuatorInput<f64>,
    ) -> (f64, f64) {
        let p = &input.pressures;
        let q = orifice_flows(valve, u, p);
        let oil = Oil { bulk_modulus: BETA, leakage: LEAKAGE };
        let r = chamber_rates(c, &oil, q, input.stroke, input.rate, p.a, p.b);
        let (aa, ab, x) = (c.piston_area, c.annulus_area, input.stroke);
        let va = c.hose_volumes[0] + aa * x;
        let vb = c.hose_volumes[1] + ab * (c.stroke - x);
        let scale = BETA
            * (aa * (q[0].abs() + aa * input.rate.abs()) / va
                + ab * (q[1].abs() + ab * input.rate.abs()) / vb);
        (aa * r[0] - ab * r[1], scale)
    }

    /// The force and rate errors `(e_f, e_v) = (f_p,r − f_p, ẋ_r − ẋ)`.
    fn errors(c: &Chambers<f64>, input: &ActuatorInput<f64>, required: f64) -> (f64, f64) {
        (required - piston_force(c, input.pressures.a, input.pressures.b), input.required_rate - input.rate)
    }

    /// The error law. With exact estimates and an unsaturated valve, the plant's true valve and
    /// chamber dynamics turn the command into `Y_d(ḟ_p) θ_d = Y_v(u) θ_v = y_r = k_x e_v +
    /// k_f e_f + Y_d(ḟ_p,r) θ_d` (vdc-control.md §2.6 items 4–6, §3.3), and `Y_d` is linear in
    /// its first argument with coefficient 1/β, so `ḟ_p,r − ḟ_p = β (k_f e_f + k_x e_v)`:
    /// `ė_f = −β (k_f e_f + k_x e_v)` (e_f = f_p,r − f_p, e_v = ẋ_r − ẋ). The plant side is
    /// [`orifice_flows`] and [`chamber_rates`], which the tick does not call. Measured worst
    /// 4.6e-16 relative to |ḟ_p,r| plus the magnitudes of `ḟ_p`'s summands (2999 of 3000 ticks
    /// unsaturated); tolerance 1e-14. Negative control: θ̂_v 3 % off misses by at least 4.8e-6
    /// on every tick (checked > 1e-8).
    #[test]
    fn one_tick_delivers_the_error_law() {
        let (k, valve) = lift();
        let c = &k.chambers;
        let g = gains(0.0);
        let mut rng = Rng::new(21);
        let (mut worst, mut control, mut used) = (0.0f64, f64::INFINITY, 0);
        for _ in 0..3000 {
            let input = random_input(&mut rng, c);
            let initial = running_state(&mut rng, c, valve);
            let mut state = initial;
            let (u, required) = tick(&k, &g, &input, &mut state);
            if u.abs() >= 1.0 {
                continue;
            }
            used += 1;
            let required_rate = state.force_rate_filter[2];
            let (e_f, e_v) = errors(c, &input, required);
            let (rate, scale) = plant_force_rate(c, &valve, u, &input);
            let scale = scale + required_rate.abs();
            worst = worst.max(
                ((required_rate - rate) + BETA * (g.force_gain * e_f + g.position_gain * e_v)).abs() / scale,
            );
            // Negative control: a 3 % valve mismatch.
            let mut off = CylinderState { valve: valve.map(|v| 1.03 * v), ..initial };
            let (u, _) = tick(&k, &g, &input, &mut off);
            let (rate, _) = plant_force_rate(c, &valve, u, &input);
            control = control.min(
                ((required_rate - rate) + BETA * (g.force_gain * e_f + g.position_gain * e_v)).abs() / scale,
            );
        }
        assert!(used > 2000, "{used} unsaturated ticks");
        assert!(worst < 1e-14, "worst {worst:e}");
        assert!(control > 1e-8, "negative control {control:e}");
    }

    /// vdc-control.md §7.5's sign. With wrong estimates (θ̃ = θ̂ − θ), the hydraulic part of the
    /// Lyapunov function `e_f²/(2β) + θ̃_dᵀθ̃_d/(2ρ_d) + θ̃_vᵀθ̃_v/(2ρ_v)` has the rate
    /// `e_f ė_f/β + θ̃_dᵀ s_d + θ̃_vᵀ s_v`, which must reduce to `−k_f e_f² − k_x e_f e_v` (the
    /// cross term is the mechanical side's) when the stored signals are `s_d = Y_dᵀ e_f` and
    /// `s_v = −Y_vᵀ e_f`, with ė_f from the plant. Measured worst 2.6e-16 relative to the sum
    /// of the magnitudes of the terms (1394 of 3000 ticks unsaturated); tolerance 1e-14.
    /// Negative control: the published sign (`s_v = +Y_vᵀ e_f`) leaves 2 θ̃_vᵀ s_v, up to 0.20
    /// (checked > 1e-6).
    #[test]
    fn valve_adaptation_sign_cancels_the_lyapunov_terms() {
        let (k, valve) = lift();
        let c = &k.chambers;
        let g = gains(1.0);
        let mut rng = Rng::new(22);
        let (mut worst, mut control, mut used) = (0.0f64, 0.0f64, 0);
        for _ in 0..3000 {
            let input = random_input(&mut rng, c);
            let mut state = running_state(&mut rng, c, valve);
            state.hydraulic = true_hydraulic(c).map(|v| v * rng.range(0.8, 1.2));
            state.valve = valve.map(|v| v * rng.range(0.8, 1.2));
            let used_valve = state.valve;
            let (u, required) = tick(&k, &g, &input, &mut state);
            if u.abs() >= 1.0 {
                continue;
            }
            used += 1;
            let (e_f, e_v) = errors(c, &input, required);
            let (rate, rate_scale) = plant_force_rate(c, &valve, u, &input);
            let e_f_rate = state.force_rate_filter[2] - rate;
            let h = true_hydraulic(c);
            let terms_d = dot(&std::array::from_fn(|i| state.hydraulic[i] - h[i]), &state.hydraulic_signal);
            let terms_v = dot(&std::array::from_fn(|i| used_valve[i] - valve[i]), &state.valve_signal);
            let lhs = e_f * e_f_rate / BETA + terms_d + terms_v;
            let rhs = -g.force_gain * e_f * e_f - g.position_gain * e_f * e_v;
            let scale = (e_f * (rate_scale + state.force_rate_filter[2].abs()) / BETA).abs()
                + terms_d.abs()
                + terms_v.abs()
                + rhs.abs();
            worst = worst.max((lhs - rhs).abs() / scale);
            control = control.max((lhs - 2.0 * terms_v - rhs).abs() / scale);
        }
        assert!(used > 1000, "{used} unsaturated ticks");
        assert!(worst < 1e-14, "worst {worst:e}");
        assert!(control > 1e-6, "negative control {control:e}");
    }

    /// Friction compensation off gives `f_p,r = f_c,r` bit for bit and freezes θ̂_f. Negative
    /// control: on, it differs.
    #[test]
    fn compensation_off_passes_the_required_force() {
        let (k, valve) = lift();
        let mut g = gains(1.0);
        let mut rng = Rng::new(23);
        for _ in 0..1000 {
            let mut input = random_input(&mut rng, &k.chambers);
            input.rate = rng.range(0.01, 0.3);
            let initial = running_state(&mut rng, &k.chambers, valve);
            g.friction_compensation = 0.0;
            let mut state = initial;
            let (_, required) = tick(&k, &g, &input, &mut state);
            assert_eq!(required.to_bits(), input.required_force.to_bits());
            assert_eq!(state.friction, initial.friction);
            g.friction_compensation = 1.0;
            let mut state = initial;
            let (_, required) = tick(&k, &g, &input, &mut state);
            assert_ne!(required, input.required_force);
        }
    }

    /// A fresh controller (`started` = 0) starts its force history and force-rate filter at
    /// rest at the first input, whatever they held: the same tick as a running controller whose
    /// history is `[f_p,r, f_p,r]` and whose filter is at rest at zero, and `ḟ_p,r = 0`.
    /// Negative control: `started` = 1 with the same garbage differs.
    #[test]
    fn a_fresh_controller_starts_at_rest() {
        let (k, valve) = lift();
        let g = gains(1.0);
        let mut rng = Rng::new(24);
        for _ in 0..500 {
            let mut input = random_input(&mut rng, &k.chambers);
            let garbage = running_state(&mut rng, &k.chambers, valve);
            input.started = 0.0;
            let mut fresh = garbage;
            let (u, required) = tick(&k, &g, &input, &mut fresh);
            assert_eq!(fresh.force_rate_filter, [0.0; 4]);
            assert_eq!(fresh.force_history, [required; 2]);
            input.started = 1.0;
            let mut running =
                CylinderState { force_history: [required; 2], force_rate_filter: [0.0; 4], ..garbage };
            assert_eq!(tick(&k, &g, &input, &mut running), (u, required));
            assert_eq!(running, fresh);
            let mut other = garbage;
            tick(&k, &g, &input, &mut other);
            assert_ne!(other, fresh);
        }
    }

    /// θ̂_v is delayed one sample: the command does not depend on this tick's valve rate (only
    /// the stored estimate does), while θ̂_d's rate acts at once (vdc-control.md §2.6 item 5, the
    /// published Unit Delay).
    #[test]
    fn the_valve_estimate_is_delayed_one_sample() {
        let (k, valve) = lift();
        let mut rng = Rng::new(25);
        for _ in 0..200 {
            let input = random_input(&mut rng, &k.chambers);
            let initial = running_state(&mut rng, &k.chambers, valve);
            let run = |g: &CylinderGains<f64>| {
                let mut s = initial;
                (tick(&k, g, &input, &mut s).0, s)
            };
            let base = gains(1.0);
            let (u, s) = run(&base);
            let fast_valve = CylinderGains { valve: Adaptation { rate: [1e-9; 4], ..base.valve }, ..base };
            let (u_v, s_v) = run(&fast_valve);
            assert_eq!(u, u_v);
            assert_ne!(s.valve, s_v.valve);
            let fast_hydraulic =
                CylinderGains { hydraulic: Adaptation { rate: [1e-9; 4], ..base.hydraulic }, ..base };
            if u.abs() < 1.0 {
                assert_ne!(run(&fast_hydraulic).0, u);
            }
        }
    }

    /// The command stays in [−1, 1] and everything stays finite for random and extreme inputs:
    /// pressures exactly at pS, pR, 0 and 2 pS (√̃0, no flow possible), huge forces and rates,
    /// fresh and running controllers, estimates at their published bounds.
    #[test]
    fn command_is_bounded_and_finite() {
        let (k, valve) = lift();
        let mut rng = Rng::new(26);
        let mut g = gains(1.0);
        // The published bounds (vdc-control.md §4), so the estimates stay physical.
        let h = true_hydraulic(&k.chambers);
        g.hydraulic.lower = [0.5 * h[0], h[1], h[2], h[3] / 100.0];
        g.hydraulic.upper = [1.5 * h[0], h[1], h[2], h[3] * 100.0];
        g.valve.lower = valve.map(|v| std::f64::consts::FRAC_1_SQRT_2 * v);
        g.valve.upper = valve.map(|v| std::f64::consts::SQRT_2 * v);
        g.friction.lower = [0.0, 0.0, -2000.0, 0.0, 0.0, 0.0, 0.0];
        g.friction.upper = [6000.0, 6000.0, 1000.0, 6000.0, 6000.0, 1000.0, 1000.0];
        let special = [0.0, RETURN, SUPPLY, 2.0 * SUPPLY];
        let pick = |rng: &mut Rng, lo: f64, hi: f64| {
            let r = rng.range(0.0, 1.0);
            if r < 0.4 {
                special[(r * 10.0) as usize % 4]
            } else {
                rng.range(lo, hi)
            }
        };
        let mut state = running_state(&mut rng, &k.chambers, valve);
        let mut saturated = 0;
        for n in 0..20_000 {
            let scale = [1e-2, 1.0, 1e3, 1e8][n % 4];
            let pressures = Pressures {
                a: pick(&mut rng, 0.0, 2.0 * SUPPLY),
                b: pick(&mut rng, 0.0, 2.0 * SUPPLY),
                supply: pick(&mut rng, RETURN, 2.0 * SUPPLY),
                ret: pick(&mut rng, 0.0, SUPPLY),
            };
            let input = ActuatorInput {
                required_force: scale * rng.range(-1e5, 1e5),
                required_rate: scale * rng.range(-5.0, 5.0),
                stroke: rng.range(-0.1, k.chambers.stroke + 0.1),
                rate: scale.min(1.0) * rng.range(-5.0, 5.0),
                pressures,
                started: if n % 50 == 0 { 0.0 } else { 1.0 },
            };
            let (u, required) = tick(&k, &g, &input, &mut state);
            assert!((-1.0..=1.0).contains(&u), "u = {u} at {input:?}");
            assert!(required.is_finite(), "f_p,r = {required}");
            let all = state
                .hydraulic
                .iter()
                .chain(&state.valve)
                .chain(&state.friction)
                .chain(&state.friction_state);
            assert!(all.chain(&state.force_history).chain(&state.force_rate_filter).all(|v| v.is_finite()));
            saturated += usize::from(u.abs() == 1.0);
        }
        // Measured: 19 887 saturated, 113 not.
        assert!(saturated > 1000 && saturated < 19_950, "{saturated} saturated");
    }

    const STATE_LEN: usize = 38;

    fn unpack<S: Scalar>(v: &[S]) -> CylinderState<S> {
        let a = |o: usize| -> [S; 4] { std::array::from_fn(|i| v[o + i]) };
        let b = |o: usize| -> [S; 7] { std::array::from_fn(|i| v[o + i]) };
        CylinderState {
            hydraulic: a(0),
            hydraulic_signal: a(4),
            valve: a(8),
            valve_signal: a(12),
            friction: b(16),
            friction_signal: b(23),
            friction_state: [v[30], v[31]],
            force_history: [v[32], v[33]],
            force_rate_filter: a(34),
        }
    }

    fn pack<S: Scalar>(s: &CylinderState<S>) -> Vec<S> {
        let mut v = Vec::with_capacity(STATE_LEN);
        v.extend(s.hydraulic.iter().chain(&s.hydraulic_signal).chain(&s.valve).chain(&s.valve_signal));
        v.extend(s.friction.iter().chain(&s.friction_signal).chain(&s.friction_state));
        v.extend(s.force_history.iter().chain(&s.force_rate_filter));
        v
    }

    /// The tick traced on `Sym` (state and input as runtime inputs, constants and gains as
    /// literals) and interpreted by `Graph::eval_into` computes what `f64` does, bit for bit up
    /// to the sign of a zero (which the graph does not keep), over a 2000-tick run. Negative
    /// control: the traced graph of another gain differs.
    #[test]
    fn traced_tick_agrees_with_f64() {
        let (k, valve) = lift();
        let g = gains(1.0);
        let lit4 = |a: [f64; 4]| a.map(Sym::lit);
        let lit7 = |a: [f64; 7]| a.map(Sym::lit);
        let run_traced = |gain: f64| {
            trace(|| {
                let c = k.chambers;
                let f = k.friction;
                let constants = CylinderConstants {
                    chambers: Chambers {
                        piston_area: Sym::lit(c.piston_area),
                        annulus_area: Sym::lit(c.annulus_area),
                        hose_volumes: c.hose_volumes.map(Sym::lit),
                        stroke: Sym::lit(c.stroke),
                    },
                    friction: FrictionConstants {
                        bristle: Sym::lit(f.bristle),
                        standstill: Sym::lit(f.standstill),
                        softening: Sym::lit(f.softening),
                        viscous_scale: Sym::lit(f.viscous_scale),
                        standstill_filter: Sym::lit(f.standstill_filter),
                    },
                };
                let ad4 = |a: &Adaptation<f64, 4>| Adaptation {
                    rate: lit4(a.rate),
                    lower: lit4(a.lower),
                    upper: lit4(a.upper),
                };
                let ad7 = |a: &Adaptation<f64, 7>| Adaptation {
                    rate: lit7(a.rate),
                    lower: lit7(a.lower),
                    upper: lit7(a.upper),
                };
                let gs = CylinderGains {
                    position_gain: Sym::lit(gain),
                    force_gain: Sym::lit(g.force_gain),
                    hydraulic: ad4(&g.hydraulic),
                    valve: ad4(&g.valve),
                    friction: ad7(&g.friction),
                    friction_compensation: Sym::lit(g.friction_compensation),
                    force_rate_filter: g.force_rate_filter.map(Sym::lit),
                    half_period: Sym::lit(g.half_period),
                    adapt: Sym::lit(g.adapt),
                };
                let i: Vec<Sym> = (0..STATE_LEN as u32 + 9).map(Sym::input).collect();
                let input = ActuatorInput {
                    required_force: i[0],
                    required_rate: i[1],
                    stroke: i[2],
                    rate: i[3],
                    pressures: Pressures { a: i[4], b: i[5], supply: i[6], ret: i[7] },
                    started: i[8],
                };
                let mut state = unpack(&i[9..]);
                let (u, f) = tick(&constants, &gs, &input, &mut state);
                let mut out = vec![u, f];
                out.extend(pack(&state));
                out
            })
            .unwrap()
        };
        let (graph, outputs) = run_traced(g.position_gain);
        let (other, other_outputs) = run_traced(2.0 * g.position_gain);
        let mut rng = Rng::new(27);
        let mut state = running_state(&mut rng, &k.chambers, valve);
        let (mut values, mut other_values) = (Vec::new(), Vec::new());
        let mut differed = false;
        let zeroless =
            |v: &[f64]| v.iter().map(|&x| if x == 0.0 { 0 } else { x.to_bits() }).collect::<Vec<_>>();
        for n in 0..2000 {
            let mut input = random_input(&mut rng, &k.chambers);
            input.started = if n == 0 { 0.0 } else { 1.0 };
            if n % 9 == 0 {
                input.pressures.a = SUPPLY;
                input.pressures.b = RETURN;
            }
            let p = &input.pressures;
            let mut flat = vec![
                input.required_force,
                input.required_rate,
                input.stroke,
                input.rate,
                p.a,
                p.b,
                p.supply,
                p.ret,
                input.started,
            ];
            flat.extend(pack(&state));
            let (u, f) = tick(&k, &g, &input, &mut state);
            let mut want = vec![u, f];
            want.extend(pack(&state));
            graph.eval_into(&flat, &mut values);
            let got: Vec<f64> = outputs.iter().map(|s| values[s.id() as usize]).collect();
            assert_eq!(zeroless(&got), zeroless(&want), "tick {n}");
            other.eval_into(&flat, &mut other_values);
            differed |= other_outputs.iter().zip(&want).any(|(s, w)| other_values[s.id() as usize] != *w);
        }
        assert!(differed, "negative control");
    }
}
