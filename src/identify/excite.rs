//! Excitation motions for identification (`vdcgen excite`): a Fourier series per coordinate,
//! inside the ranges and the speed and acceleration limits, chosen to minimize the condition
//! number of the stacked regressor of a full identification ([`super::full`]).
//!
//! Each coordinate moves as `θ_j(t) = home_j + w(t) g_j(t)`, with
//! `g_j = s_j (o_j + Σ_l a_jl sin(lωt) + b_jl cos(lωt))`, `ω = 2π/period`: the window `w` rises from 0 to 1 over the first `ramp`
//! seconds and falls back over the last (the quintic smoothstep, whose first and second
//! derivatives vanish at both ends), so the motion starts and ends at home at rest, where the
//! closed loop starts. For any coefficients, the scale `s_j` is the largest that keeps
//! `home + g` inside the coordinate's range (less a margin), `|θ̇|` below the rate at which
//! the coordinate's cylinder reaches `speed_share` of its valve's nominal flow over its piston
//! area, and `|θ̈|` below `max_acceleration`, through the ramps too (bounded by the product
//! rule with the window's largest derivatives), so every candidate is feasible and the search
//! is unconstrained. The search is a (1+1) evolution strategy with the one-fifth success rule
//! over the coefficients `(o, a, b)` from a seeded start: the objective, the condition number
//! over one period, is cheap (100 states) but not smooth (the scales are minima), where a
//! gradient method would stall; the strategy is a dozen lines.

use super::full::{scaled_condition, BaseParameters, IDENTIFIED_FRICTION};
use super::IdentifyError;
use crate::codegen::hydraulics::{friction_regressor, FrictionConstants};
use crate::codegen::inertial::STANDARD_PARAMETERS;
use crate::codegen::model::Model;
use crate::engine::Engine;
use crate::sampling::Rng;
use crate::trajectory::{Derivatives, Sampled};
use nalgebra::DMatrix;

/// Options of [`excite`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExciteOptions {
    /// The motion's length, s, ramps included.
    pub duration: f64,
    /// The Fourier series' period, s.
    pub period: f64,
    /// Harmonics per coordinate.
    pub harmonics: usize,
    /// The window's rise and fall, s.
    pub ramp: f64,
    /// Largest coordinate acceleration, rad/s² or m/s².
    pub max_acceleration: f64,
    /// Share of each cylinder's valve-limited speed (nominal flow over piston area) allowed.
    pub speed_share: f64,
    /// Share of each coordinate's range kept free at each end.
    pub margin: f64,
    /// Candidates tried.
    pub iterations: usize,
    /// Seed of the search.
    pub seed: u64,
    /// The motion's sample time, s.
    pub sample_time: f64,
}

impl ExciteOptions {
    /// The defaults for `model`: 40 s, period 10 s, 4 harmonics, 2 s ramps, 1 rad/s² (or m/s²),
    /// half the valves' speed, 5 % margins, 600 candidates, sampled at the controller's sample
    /// time.
    pub fn of(model: &Model) -> Self {
        ExciteOptions {
            duration: 40.0,
            period: 10.0,
            harmonics: 4,
            ramp: 2.0,
            max_acceleration: 1.0,
            speed_share: 0.5,
            margin: 0.05,
            iterations: 600,
            seed: 1,
            sample_time: model.controller.sample_time,
        }
    }
}

/// An excitation motion.
#[derive(Debug, Clone)]
pub struct Excitation {
    /// The motion, sampled, with its analytic rates and accelerations.
    pub motion: Sampled,
    /// The condition number of its stacked regressor over one period (unit columns, as
    /// [`super::full::Identified::condition_number`]).
    pub condition_number: f64,
    /// The same of the model's `reference_motion` (the published sines for the IHA crane)
    /// over `duration`, sampled alike; infinite where it leaves a parameter unexcited.
    pub reference_condition_number: f64,
    /// Per coordinate, the largest rate allowed, rad/s or m/s.
    pub rate_limits: Vec<f64>,
}

/// Samples of the condition number's states per period.
const STATES_PER_PERIOD: usize = 100;
/// Samples per period of the scale's peaks (a trigonometric polynomial of a few harmonics:
/// its peaks between samples exceed the sampled ones by less than 0.1 %; 2 % are kept free).
const PEAK_SAMPLES: usize = 400;
const SAFETY: f64 = 0.98;

/// The quintic smoothstep window over `[0, duration]` with rises of `ramp`: value, first and
/// second derivative.
fn window(t: f64, duration: f64, ramp: f64) -> [f64; 3] {
    let rise = |u: f64, sign: f64| {
        let u = u.clamp(0.0, 1.0);
        let w = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
        let dw = 30.0 * u * u * (1.0 - u) * (1.0 - u) / ramp;
        let ddw = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / (ramp * ramp);
        [w, sign * dw, ddw]
    };
    if t < ramp {
        rise(t / ramp, 1.0)
    } else if t > duration - ramp {
        rise((duration - t) / ramp, -1.0)
    } else {
        [1.0, 0.0, 0.0]
    }
}

/// The search's candidate: per coordinate `[o, a_1, b_1, …, a_L, b_L]`.
struct Series<'a> {
    coefficients: &'a [f64],
    harmonics: usize,
    omega: f64,
}

impl Series<'_> {
    /// `g_j` at unit scale and its two derivatives.
    fn at(&self, j: usize, t: f64) -> [f64; 3] {
        let c = &self.coefficients[j * (2 * self.harmonics + 1)..(j + 1) * (2 * self.harmonics + 1)];
        let mut out = [c[0], 0.0, 0.0];
        for l in 1..=self.harmonics {
            let w = l as f64 * self.omega;
            let (s, co) = (w * t).sin_cos();
            let (a, b) = (c[2 * l - 1], c[2 * l]);
            out[0] += a * s + b * co;
            out[1] += w * (a * co - b * s);
            out[2] -= w * w * (a * s + b * co);
        }
        out
    }
}

/// What the search needs of the model, found once.
struct Setup<'a> {
    model: &'a Model,
    base: BaseParameters,
    home: Vec<f64>,
    ranges: Vec<(f64, f64)>,
    rate_limits: Vec<f64>,
    friction: Vec<(usize, FrictionConstants<f64>)>,
    options: ExciteOptions,
}

impl Setup<'_> {
    /// Per coordinate, the largest scale that keeps `home + s g` in range and `θ̇`, `θ̈`
    /// within their limits through the ramps.
    fn scales(&self, series: &Series) -> Vec<f64> {
        let o = &self.options;
        // The window's largest |w'| and |w''|: 15/(8 R) and 10/(√3 R²).
        let (dw, ddw) = (15.0 / (8.0 * o.ramp), 10.0 / (3f64.sqrt() * o.ramp * o.ramp));
        (0..self.home.len())
            .map(|j| {
                let (mut lo, mut hi, mut g1, mut g2) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
                let mut g0 = 0.0f64;
                for k in 0..PEAK_SAMPLES {
                    let [g, d, dd] = series.at(j, k as f64 * o.period / PEAK_SAMPLES as f64);
                    (lo, hi) = (lo.min(g), hi.max(g));
                    g0 = g0.max(g.abs());
                    g1 = g1.max(d.abs());
                    g2 = g2.max(dd.abs());
                }
                let (a, b) = self.ranges[j];
                let free = o.margin * (b - a);
                let (down, up) = (self.home[j] - (a + free), (b - free) - self.home[j]);
                let mut s = f64::INFINITY;
                if hi > 0.0 {
                    s = s.min(up / hi);
                }
                if lo < 0.0 {
                    s = s.min(down / -lo);
                }
                s = s.min(self.rate_limits[j] / (g1 + dw * g0));
                s = s.min(o.max_acceleration / (g2 + 2.0 * dw * g1 + ddw * g0));
                if s.is_finite() {
                    SAFETY * s.max(0.0)
                } else {
                    0.0
                }
            })
            .collect()
    }

    /// The condition number of the stacked regressor over `states`: the base parameters'
    /// columns and, per cylinder with friction, its Coulomb and viscous columns at steady
    /// sliding (bristles deflected `z_ss` along the motion, the standstill filter at `|ẋ|`).
    fn condition(
        &self,
        engine: &mut dyn Engine,
        states: impl Iterator<Item = (Vec<f64>, Vec<f64>, Vec<f64>)>,
    ) -> Result<f64, IdentifyError> {
        let nb = self.base.len();
        let q = nb + IDENTIFIED_FRICTION.len() * self.friction.len();
        let p = STANDARD_PARAMETERS * self.model.bodies.len();
        let mut a = DMatrix::<f64>::zeros(q, q);
        let mut x = vec![0.0; q];
        for (th, td, tdd) in states {
            let at = |source| IdentifyError::State { time: f64::NAN, source };
            engine.evaluate(&th, &td, &tdd, &[0.0; 6]).map_err(at)?;
            let rates = engine.stroke_rates().to_vec();
            engine.evaluate_regressor(&th, &td, &tdd, &[0.0; 6]).map_err(at)?;
            for (r, row) in engine.regressor().chunks(p).enumerate() {
                x.iter_mut().for_each(|v| *v = 0.0);
                for (j, &c) in self.base.leading.iter().enumerate() {
                    x[j] = row[c];
                }
                if let Some(k) = self.friction.iter().position(|(c, _)| *c == r) {
                    let f = &self.friction[k].1;
                    let v = rates[r];
                    let phi = friction_regressor(f, v, f.bristle * v.signum(), v.abs(), 0.0);
                    for (i, &c) in IDENTIFIED_FRICTION.iter().enumerate() {
                        x[nb + IDENTIFIED_FRICTION.len() * k + i] = phi[c];
                    }
                }
                for i in 0..q {
                    for j in 0..q {
                        a[(i, j)] += x[i] * x[j];
                    }
                }
            }
        }
        Ok(scaled_condition(&a, nb))
    }

    /// One period of the scaled series (no window), for the condition number.
    fn period_states<'s>(
        &'s self,
        series: &'s Series,
        scales: &'s [f64],
    ) -> impl Iterator<Item = (Vec<f64>, Vec<f64>, Vec<f64>)> + 's {
        (0..STATES_PER_PERIOD).map(move |k| {
            let t = k as f64 * self.options.period / STATES_PER_PERIOD as f64;
            let mut out = (self.home.clone(), vec![0.0; scales.len()], vec![0.0; scales.len()]);
            for (j, s) in scales.iter().enumerate() {
                let [g, d, dd] = series.at(j, t);
                (out.0[j], out.1[j], out.2[j]) = (self.home[j] + s * g, s * d, s * dd);
            }
            out
        })
    }
}

/// Per coordinate, the rate at which some cylinder it moves reaches `share` of its valve's
/// nominal flow over its piston area, over seeded states of the workspace (a coordinate no
/// cylinder with a valve moves: 1 rad/s or m/s).
fn rate_limits(model: &Model, engine: &mut dyn Engine, share: f64) -> Result<Vec<f64>, IdentifyError> {
    let n = model.coordinates.len();
    let states = crate::sampling::states(model, 50, 3, crate::sampling::Spread::default());
    let mut limits = vec![f64::INFINITY; n];
    for (th, _, _, _) in &states {
        for (j, limit) in limits.iter_mut().enumerate() {
            let mut td = vec![0.0; n];
            td[j] = 1.0;
            engine
                .evaluate(th, &td, &vec![0.0; n], &[0.0; 6])
                .map_err(|source| IdentifyError::State { time: f64::NAN, source })?;
            for (c, &rate) in model.cylinders.iter().zip(engine.stroke_rates()) {
                if let (Some(q), true) = (c.valve_nominal_flow, rate.abs() > 1e-9) {
                    *limit = limit.min(share * q / c.piston_area() / rate.abs());
                }
            }
        }
    }
    Ok(limits.into_iter().map(|l| if l.is_finite() { l } else { 1.0 }).collect())
}

/// The excitation motion of `model` (with `engine`, of `model`) that minimizes the condition
/// number of a full identification's regressor.
pub fn excite(
    model: &Model,
    engine: &mut dyn Engine,
    options: ExciteOptions,
) -> Result<Excitation, IdentifyError> {
    let o = options;
    let ok = |x: f64| x.is_finite() && x > 0.0;
    if !(ok(o.duration) && ok(o.period) && ok(o.ramp) && ok(o.max_acceleration) && ok(o.speed_share))
        || o.duration < 2.0 * o.ramp + o.period
        || o.harmonics == 0
        || !(0.0..0.5).contains(&o.margin)
        || !ok(o.sample_time)
    {
        return Err(IdentifyError::Excitation(format!(
            "expected positive durations with duration ≥ 2 ramps + one period ({} s ≥ 2·{} + {} s), \
             at least one harmonic, a margin in [0, 0.5), positive limits",
            o.duration, o.ramp, o.period
        )));
    }
    let setup = Setup {
        model,
        base: BaseParameters::of(model, engine, 20261225)?,
        home: model.home(),
        ranges: model.coordinate_ranges(),
        rate_limits: rate_limits(model, engine, o.speed_share)?,
        friction: model
            .cylinders
            .iter()
            .enumerate()
            .filter_map(|(c, cyl)| cyl.friction.map(|f| (c, FrictionConstants::of(&f))))
            .collect(),
        options: o,
    };
    let n = setup.home.len();
    let per = 2 * o.harmonics + 1;
    let omega = 2.0 * std::f64::consts::PI / o.period;
    let mut rng = Rng::new(o.seed);
    let mut normal = move || {
        // Box–Muller.
        let (u, v) = (rng.range(f64::MIN_POSITIVE, 1.0), rng.range(0.0, 1.0));
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    };
    let cost = |c: &[f64], engine: &mut dyn Engine| -> Result<f64, IdentifyError> {
        let series = Series { coefficients: c, harmonics: o.harmonics, omega };
        let scales = setup.scales(&series);
        setup.condition(engine, setup.period_states(&series, &scales))
    };
    // Start: every harmonic of every coordinate, amplitudes falling as 1/l.
    let mut best: Vec<f64> = (0..n * per).map(|k| normal() / (k % per).div_ceil(2).max(1) as f64).collect();
    let mut best_cost = cost(&best, engine)?;
    let mut step = 0.3;
    for _ in 0..o.iterations {
        let candidate: Vec<f64> = best.iter().map(|x| x + step * normal()).collect();
        let c = cost(&candidate, engine)?;
        if c < best_cost {
            (best, best_cost) = (candidate, c);
            step *= 1.5;
        } else {
            // One success in five keeps the step: 1.5 · 0.9036⁴ = 1.
            step *= 0.9036;
        }
        step = step.clamp(1e-3, 3.0);
    }
    let series = Series { coefficients: &best, harmonics: o.harmonics, omega };
    let scales = setup.scales(&series);
    let count = (o.duration / o.sample_time).round() as usize + 1;
    let mut motion = Sampled {
        time: Vec::with_capacity(count),
        theta: Vec::with_capacity(count),
        theta_dot: Vec::with_capacity(count),
        theta_ddot: Vec::with_capacity(count),
        derivatives: Derivatives::Analytic,
    };
    for k in 0..count {
        let t = (k as f64 * o.sample_time).min(o.duration);
        let [w, dw, ddw] = window(t, o.duration, o.ramp);
        let (mut th, mut td, mut tdd) = (setup.home.clone(), vec![0.0; n], vec![0.0; n]);
        for (j, s) in scales.iter().enumerate() {
            let [g, d, dd] = series.at(j, t - o.ramp).map(|v| v * s);
            th[j] += w * g;
            td[j] = dw * g + w * d;
            tdd[j] = ddw * g + 2.0 * dw * d + w * dd;
        }
        motion.time.push(t);
        motion.theta.push(th);
        motion.theta_dot.push(td);
        motion.theta_ddot.push(tdd);
    }
    // The model's reference motion over the same duration, 10 states a second.
    let states = (0..(10.0 * o.duration) as usize).map(|k| {
        let (mut th, mut td, mut tdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let _ = crate::reference::joint_reference(model, k as f64 * 0.1, &mut th, &mut td, &mut tdd);
        (th, td, tdd)
    });
    let reference_condition_number = setup.condition(engine, states)?;
    Ok(Excitation {
        motion,
        condition_number: best_cost,
        reference_condition_number,
        rate_limits: setup.rate_limits.clone(),
    })
}
