//! The plant and its integrator against formulations that share no
//! code with them: the engine's strokes (the plant has its own closed-form stroke map), the
//! closed-form energies of the mechanism and of the compressed oil, the linear hydraulic
//! spring's frequency `√(β (Aa²/Va + Ab²/Vb)/m_eff)`, and halving the plant step.

use vdcgen::codegen::model::Model;
use vdcgen::engine::{Engine, GeneratedEngine, GenericEngine};
use vdcgen::simulate::{
    mechanical_energy, EndStops, Plant, PlantError, PlantOptions, PressureLimit, Simulator, Work,
};

fn model() -> Model {
    Model::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/model.yaml")).unwrap()
}

fn engine(model: &Model) -> Box<dyn Engine> {
    Box::new(GeneratedEngine::for_model(model).unwrap())
}

/// The passive plant: valves closed, no friction, no damping (end stops on, never reached:
/// checked by the strokes staying inside).
fn passive(model: &Model) -> PlantOptions {
    PlantOptions { friction: false, ..PlantOptions::published(model) }
}

/// 200 states `(θ, θ̇)` spread uniformly over the coordinate ranges, rates in ±0.5 (an LCG
/// from `seed`).
fn random_states(model: &Model, mut seed: u64) -> Vec<(Vec<f64>, Vec<f64>)> {
    let ranges = model.coordinate_ranges();
    let mut uniform = |lo: f64, hi: f64| {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((seed >> 11) as f64 / (1u64 << 53) as f64)
    };
    (0..200)
        .map(|_| {
            let theta: Vec<f64> = ranges.iter().map(|&(lo, hi)| uniform(lo, hi)).collect();
            let rates: Vec<f64> = theta.iter().map(|_| uniform(-0.5, 0.5)).collect();
            (theta, rates)
        })
        .collect()
}

/// The plant's closed-form strokes and stroke rates (seed eqs. 1, 5) equal the engine's
/// (which come from the VDC kinematics) on states spread over the coordinate ranges. Measured
/// worst 2.2e-16 (m and m/s); tolerance 1e-12. Negative control: the lift stroke of the state
/// with every coordinate 0.05 rad (m) further differs by at least 1.0e-4 m (checked > 1e-6).
#[test]
fn strokes_match_the_engine() {
    let model = model();
    let plant = Plant::new(&model, engine(&model), passive(&model)).unwrap();
    let mut ev = GenericEngine::new(model.clone());
    let (mut worst, mut control) = (0.0f64, f64::MAX);
    for (theta, rates) in random_states(&model, 7u64) {
        ev.evaluate(&theta, &rates, &[0.0; 3], &[0.0; 6]).unwrap();
        let mut x = plant.initial_state(&theta, &[100e5; 3], &[100e5; 3]).unwrap();
        x[plant.layout().theta_dot()].copy_from_slice(&rates);
        let mut xdot = [0.0; 3];
        plant.stroke_rates(&x, &mut xdot);
        for (c, v) in xdot.iter().enumerate() {
            let (_, s, _) = plant.stroke_jacobian(&theta, c);
            worst = worst.max((s - ev.strokes()[c]).abs()).max((v - ev.stroke_rates()[c]).abs());
        }
        let other: Vec<f64> = theta.iter().map(|v| v + 0.05).collect();
        let (_, s, _) = plant.stroke_jacobian(&other, 0);
        control = control.min((s - ev.strokes()[0]).abs());
    }
    eprintln!("strokes: worst {worst:e}, control {control:e}");
    assert!(worst < 1e-12, "worst {worst:e}");
    assert!(control > 1e-6, "negative control {control:e}");
}

/// Runs the passive plant from the rest pressures at home, pa off by +5, −5, +10 bar (lift,
/// tilt, extension; the published initial pressures of vdc-control.md §3.5 swing the lift's pb
/// onto the return-pressure clamp within 0.16 s, which is not a passive run any more), for `duration` at plant step `h` and
/// returns the largest drift of `T + U + E_oil` (J) over samples every 10 ms, and the same
/// without the oil's energy (the negative control).
fn passive_drift(h: f64, duration: f64) -> (f64, f64) {
    let model = model();
    let mut plant = Plant::new(&model, engine(&model), passive(&model)).unwrap();
    let (mut pa, pb) = plant.rest_pressures(&model.home()).unwrap();
    for (p, d) in pa.iter_mut().zip([5e5, -5e5, 10e5]) {
        *p += d;
    }
    let x0 = plant.initial_state(&model.home(), &pa, &pb).unwrap();
    let mut sim = Simulator::new(plant, x0, h).unwrap();
    let l = sim.plant().layout();
    let mut e = GenericEngine::new(model.clone());
    let theta0 = &sim.initial()[l.theta()].to_vec();
    let (k0, u0) = mechanical_energy(&mut e, &model, theta0, &[0.0; 3]).unwrap();
    let (mut drift, mut without) = (0.0f64, 0.0f64);
    let ticks = (duration / 1e-3).round() as usize;
    for k in 1..=ticks {
        sim.tick(&[0.0; 3], &[]).unwrap();
        for p in sim.state()[l.pa().start..l.pb().end].iter() {
            assert!(*p > 10e5 && *p < 190e5, "pressure limit reached");
        }
        if k % 10 == 0 {
            let x = sim.state().to_vec();
            let (kin, pot) = mechanical_energy(&mut e, &model, &x[l.theta()], &x[l.theta_dot()]).unwrap();
            let oil = sim.plant().compression_energy(&x, sim.initial());
            drift = drift.max((kin - k0 + pot - u0 + oil).abs());
            without = without.max((kin - k0 + pot - u0).abs());
            for c in 0..3 {
                let (_, s, _) = sim.plant().stroke_jacobian(&x[l.theta()], c);
                assert!(s > 0.0 && s < model.cylinders[c].stroke, "end stop reached");
            }
        }
    }
    (drift, without)
}

/// Passive runs keep the energy to the integrator's order. With the valves closed the
/// plant conserves `T + U + E_oil` exactly (kinetic `½ θ̇ᵀ M θ̇` from the engine's mass
/// matrix, potential from the bodies' centres of mass, `E_oil = −Σ (p + β) V`: its rate is
/// `−Σ f_p ẋ`, the work the oil does on the pistons). Over 0.5 s the largest drift at
/// h = 1, 0.5, 0.25 ms measured 1.24e-4, 3.83e-6, 1.19e-7 J (of 10.3 J swinging between the
/// mechanism and the oil): ratios 32.4 and 32.3 = 2⁵. That is RK4's order for the energy of an
/// oscillation (its amplification |R(iωh)|² = 1 − (ωh)⁶/72 + … loses O(h⁶) per step, O(h⁵)
/// per unit time), one more than the state's h⁴ (the step study below: ratios 16.6, 16.4).
/// Checked: drift at 1 ms < 1e-3 J and each ratio in [24, 40]. Negative control: the
/// mechanism's energy alone swings by 10.3 J (checked > 1 J).
#[test]
fn passive_runs_conserve_energy_to_fourth_order() {
    let runs: Vec<(f64, f64)> = [1e-3, 5e-4, 2.5e-4].iter().map(|&h| passive_drift(h, 0.5)).collect();
    eprintln!("passive drift {:?}", runs);
    assert!(runs[0].0 < 1e-3, "drift {:e}", runs[0].0);
    for w in runs.windows(2) {
        let ratio = w[0].0 / w[1].0;
        assert!((24.0..40.0).contains(&ratio), "convergence ratio {ratio}");
    }
    assert!(runs[0].1 > 1.0, "negative control {:e}", runs[0].1);
}

/// The hydraulic oscillation of one free coordinate (the others frozen, valves closed, no
/// friction) and its linear prediction `ω = √(k/m_eff)`: `k = β (Aa²/Va + Ab²/Vb)` the oil
/// spring in stroke at the mean stroke, `m_eff = M_jj/J_jj²` with `M_jj` the engine's mass
/// matrix entry of the coordinate and `J_jj = dx/dθ_j` the engine's actuator Jacobian entry
/// (the one cylinder that moves with it): the mechanism's inertia seen along the stroke.
/// Returns (measured, predicted, predicted with β × 1.1) frequencies in Hz.
fn locked_frequency(free: usize) -> (f64, f64, f64) {
    let model = model();
    let mut options = passive(&model);
    options.frozen = (0..3).map(|j| j != free).collect();
    let mut plant = Plant::new(&model, engine(&model), options).unwrap();
    let home = model.home();
    let (mut pa, pb) = plant.rest_pressures(&home).unwrap();
    pa[free] += 5e5; // 5 bar off the equilibrium
    let x0 = plant.initial_state(&home, &pa, &pb).unwrap();
    let mut sim = Simulator::new(plant, x0, 2.5e-4).unwrap();
    let mut samples = Vec::new();
    for _ in 0..2000 {
        sim.tick(&[0.0; 3], &[]).unwrap();
        samples.push((sim.time(), sim.state()[free]));
    }
    let (lo, hi) = samples.iter().fold((f64::MAX, f64::MIN), |(a, b), s| (a.min(s.1), b.max(s.1)));
    let mid = 0.5 * (lo + hi);
    let mut ups = Vec::new();
    for w in samples.windows(2) {
        let (a, b) = (w[0].1 - mid, w[1].1 - mid);
        if a < 0.0 && b >= 0.0 {
            ups.push(w[0].0 + (w[1].0 - w[0].0) * a / (a - b));
        }
    }
    let measured = (ups.len() - 1) as f64 / (ups[ups.len() - 1] - ups[0]);
    let mut theta = home.clone();
    theta[free] = mid;
    let mut e = GenericEngine::new(model.clone());
    e.evaluate_derivatives(&theta, &[0.0; 3], &[0.0; 3], &[0.0; 6]).unwrap();
    let m = e.mass_matrix()[free * 3 + free];
    let cylinder = model.coordinate_cylinders()[free].unwrap();
    let jac = e.actuator_jacobian()[cylinder * 3 + free];
    e.evaluate(&theta, &[0.0; 3], &[0.0; 3], &[0.0; 6]).unwrap();
    let s = e.strokes()[cylinder];
    let c = &model.cylinders[cylinder];
    let [v0a, v0b] = c.hose_volumes.unwrap();
    let (aa, ab) = (c.piston_area(), c.annulus_area());
    let spring = |beta: f64| beta * (aa * aa / (v0a + aa * s) + ab * ab / (v0b + ab * (c.stroke - s)));
    let beta = model.hydraulics.unwrap().bulk_modulus;
    let m_eff = m / (jac * jac);
    let f = |beta| (spring(beta) / m_eff).sqrt() / std::f64::consts::TAU;
    (measured, f(beta), f(1.1 * beta))
}

/// A locked cylinder's hydraulic oscillation matches `√(β (Aa²/Va + Ab²/Vb)/m_eff)`.
/// Extension (x3 free: a translation, so gravity adds no stiffness) measured 5.68082 Hz against
/// 5.68077 Hz predicted, 8.7e-6 apart; lift (θ1 free, the whole arm on the lift cylinder's oil)
/// 1.8351 Hz against 1.8206 Hz, 0.80 % apart (the linear formula leaves out the stiffness of
/// gravity and of the cylinder force's changing lever arm). Tolerances 1e-3 and 3 %. Negative
/// control: β × 1.1 in the formula misses by 4.7 % and 3.9 % (checked > the tolerances).
#[test]
fn locked_cylinder_oscillation_matches_the_oil_spring() {
    let (ext, ext_pred, ext_wrong) = locked_frequency(2);
    let (lift, lift_pred, lift_wrong) = locked_frequency(0);
    eprintln!("extension {ext} Hz vs {ext_pred} Hz; lift {lift} Hz vs {lift_pred} Hz");
    let rel = |a: f64, b: f64| (a - b).abs() / b;
    eprintln!("controls {} {}", rel(ext, ext_wrong), rel(lift, lift_wrong));
    assert!(rel(ext, ext_pred) < 1e-3, "extension {ext} vs {ext_pred}");
    assert!(rel(lift, lift_pred) < 3e-2, "lift {lift} vs {lift_pred}");
    assert!(rel(ext, ext_wrong) > 1e-3, "negative control {ext} vs {ext_wrong}");
    assert!(rel(lift, lift_wrong) > 3e-2, "negative control {lift} vs {lift_wrong}");
}

/// An open-loop run of the published plant (friction on, first-order hold, rate limit, clamp):
/// the valves follow slow sines of a few percent opening for `duration`; returns the
/// coordinates sampled every tick and the simulator.
fn open_loop(h: f64, duration: f64, beta_factor: f64) -> (Vec<[f64; 3]>, Simulator) {
    let mut model = model();
    if let Some(hy) = model.hydraulics.as_mut() {
        hy.bulk_modulus *= beta_factor;
    }
    // (The bulk modulus does not enter the mechanism, so the compiled engine still fits.)
    let e: Box<dyn Engine> = Box::new(GeneratedEngine::new());
    let mut plant = Plant::new(&model, e, PlantOptions::published(&model)).unwrap();
    let home = model.home();
    let (pa, pb) = plant.rest_pressures(&home).unwrap();
    let x0 = plant.initial_state(&home, &pa, &pb).unwrap();
    let mut sim = Simulator::new(plant, x0, h).unwrap();
    let mut out = Vec::new();
    for k in 0..(duration / 1e-3).round() as usize {
        let s = (std::f64::consts::TAU * 0.5 * k as f64 * 1e-3).sin();
        sim.tick(&[0.08 * s, -0.08 * s, 0.05 * s], &[]).unwrap();
        out.push([sim.state()[0], sim.state()[1], sim.state()[2]]);
    }
    (out, sim)
}

/// Largest difference of two runs, per coordinate relative to the coordinate's excursion.
fn difference(a: &[[f64; 3]], b: &[[f64; 3]]) -> f64 {
    (0..3)
        .map(|j| {
            let (lo, hi) = a.iter().fold((f64::MAX, f64::MIN), |(l, h), s| (l.min(s[j]), h.max(s[j])));
            a.iter().zip(b).map(|(x, y)| (x[j] - y[j]).abs()).fold(0.0, f64::max) / (hi - lo)
        })
        .fold(0.0, f64::max)
}

/// Convergence in the plant step, the step-size study. The open-loop run of the
/// published plant (friction on) over 2 s at h = 1, 0.5, 0.25, 0.125 ms: halving the step
/// changes the trajectory by at most 2.57e-6, 1.55e-7, 9.45e-9 of each coordinate's excursion
/// (ratios 16.6, 16.4: RK4's h⁴ survives the friction, the hold and the rate limit, whose
/// switches sit at ticks). So the coarsest step, h = T = 1 ms, is already far inside the 1 %
/// criterion: the default. Checked: < 1e-4 at 1 ms. Negative control: 1 % more bulk modulus
/// changes the run by 5.8e-3 (checked > 1e-5), so the measure sees the hydraulics.
#[test]
fn plant_step_study() {
    let runs: Vec<Vec<[f64; 3]>> =
        [1e-3, 5e-4, 2.5e-4, 1.25e-4].iter().map(|&h| open_loop(h, 2.0, 1.0).0).collect();
    let d: Vec<f64> = runs.windows(2).map(|w| difference(&w[1], &w[0])).collect();
    eprintln!("step study: halving changes {d:?}");
    assert!(d[0] < 1e-4, "1 ms vs 0.5 ms: {:e}", d[0]);
    let (other, _) = open_loop(1e-3, 2.0, 1.01);
    let control = difference(&runs[0], &other);
    eprintln!("control {control:e}");
    assert!(control > 1e-5, "negative control {control:e}");
}

/// The power balance over an open-loop run with friction. Mechanism: `ΔT + ΔU` against
/// `∫ (F ẋ − c θ̇²)`; chambers: the closed-form oil energy against `−∫ f_p ẋ − β ∫ Σ Q`; supply:
/// `∫ P_in = ∫ (P_valve + P_leak + P_compression + f_p ẋ)`. Measured relative error 5.3e-10
/// at 1 ms over 2 s (7.2 kJ in, 7.5 kJ lost in the valves, 0.39 kJ friction); tolerance 1e-6.
/// Negative control: leaving the friction loss out of the mechanism's balance gives 1.4e-2
/// (checked > 1e-3).
#[test]
fn power_balance_closes() {
    let model = model();
    let (_, mut sim) = open_loop(1e-3, 2.0, 1.0);
    let b = sim.balance(&model).unwrap();
    let rel = b.relative_error();
    eprintln!("balance {b:?}\nrelative error {rel:e}");
    assert!(rel < 1e-6, "relative error {rel:e}");
    assert!(b.get(Work::Friction) > 0.0 && b.get(Work::Valve) > 0.0 && b.get(Work::HydraulicIn) > 0.0);
    let mut wrong = b;
    wrong.mechanical_residual += b.get(Work::Friction);
    let control = wrong.relative_error();
    eprintln!("control {control:e}");
    assert!(control > 1e-3, "negative control {control:e}");
}

/// Leaving the model's domain stops with a clear message: with the published end stops
/// (at the stroke ends, where the domain ends) the extension valve held wide open drives its
/// stroke past the end.
#[test]
fn leaving_the_domain_is_an_error() {
    let model = model();
    let options = PlantOptions { end_stops: EndStops::PUBLISHED, ..PlantOptions::published(&model) };
    let mut plant = Plant::new(&model, engine(&model), options).unwrap();
    let home = model.home();
    let (pa, pb) = plant.rest_pressures(&home).unwrap();
    let x0 = plant.initial_state(&home, &pa, &pb).unwrap();
    let mut sim = Simulator::new(plant, x0, 1e-3).unwrap();
    let err = (0..20_000).find_map(|_| sim.tick(&[0.0, 0.0, 1.0], &[]).err()).expect("leaves the stroke");
    let text = err.to_string();
    assert!(matches!(err, PlantError::Domain { .. }), "{text}");
    assert!(
        text.contains("coordinate `x3`") && text.contains("is outside its range [0.0000, 1.1000] m"),
        "{text}"
    );
}

/// The end stops act inside the domain. The extension valve held at `opening` drives
/// the extension onto its upper stop (10 mm inside the 1.1 m stroke) for 4 s. Checked against
/// the engine (which shares no code with the plant's stroke map and stop): the stroke the
/// engine computes stays inside `[0, stroke]` at every tick and ends past the stop by δ
/// (measured 0.40 mm at 0.3 opening: 40 kN on 1e8 N/m; tolerance: δ < the 10 mm margin); at the
/// end, at rest, the recorded force (`force_extension_N`: piston force minus friction plus the
/// stop's, −4.04 kN) equals the engine's inverse dynamics at the plant's θ, θ̇, θ̈ (measured
/// 1.1e-16 relative, tolerance 1e-7), the stop's force (−40.1 kN) is `−k δ − c ẋ` with the
/// engine's stroke (measured 0 relative, tolerance 1e-6) and carries the piston force
/// (|F_stop| > 0.9 f_p). Negative control: the published stops (at the stroke end, 1e6 N/m)
/// leave the domain in the same run.
#[test]
fn end_stops_hold_the_stroke_inside_the_domain() {
    let model = model();
    let run = |stops: EndStops| -> Result<(Simulator, f64), PlantError> {
        let options = PlantOptions { end_stops: stops, ..PlantOptions::published(&model) };
        let mut plant = Plant::new(&model, engine(&model), options).unwrap();
        let home = model.home();
        let (pa, pb) = plant.rest_pressures(&home).unwrap();
        let x0 = plant.initial_state(&home, &pa, &pb).unwrap();
        let mut sim = Simulator::new(plant, x0, 1e-3).unwrap();
        let mut e = GenericEngine::new(model.clone());
        let mut highest = 0.0f64;
        for _ in 0..12_000 {
            sim.tick(&[0.0, 0.0, 0.3], &[])?;
            let l = sim.plant().layout();
            e.evaluate(&sim.state()[l.theta()], &[0.0; 3], &[0.0; 3], &[0.0; 6]).unwrap();
            let s = e.strokes()[2];
            assert!(s > 0.0 && s < model.cylinders[2].stroke, "stroke {s}");
            highest = highest.max(s);
        }
        Ok((sim, highest))
    };
    let stops = EndStops::INSIDE;
    let (mut sim, highest) = run(stops).unwrap();
    let stroke = model.cylinders[2].stroke;
    let penetration = highest - (stroke - stops.margin);
    let l = sim.plant().layout();
    let x = sim.state().to_vec();
    let o = sim.observe().unwrap().clone();
    let mut e = GenericEngine::new(model.clone());
    e.evaluate(&x[l.theta()], &x[l.theta_dot()], &o.theta_ddot, &[0.0; 6]).unwrap();
    let (f, recorded) = (e.actuator_forces()[2], o.force[2]);
    let s = e.strokes()[2];
    let expected = -stops.stiffness * (s - (stroke - stops.margin)) - stops.damping * e.stroke_rates()[2];
    let inverse = (f - recorded).abs() / f.abs();
    let spring = (o.end_stop[2] - expected).abs() / expected.abs();
    eprintln!(
        "penetration {penetration:e} m; force {recorded} N vs inverse dynamics {f} N ({inverse:e}); \
         stop {} N vs {expected} N ({spring:e}); piston {} N",
        o.end_stop[2], o.piston[2]
    );
    assert!(penetration > 0.0 && penetration < stops.margin, "penetration {penetration}");
    assert!(inverse < 1e-7, "{inverse:e}");
    assert!(spring < 1e-6, "{spring:e}");
    assert!(-o.end_stop[2] > 0.9 * o.piston[2], "{} vs {}", o.end_stop[2], o.piston[2]);
    let (worst, inside) = stops.check(&model).unwrap();
    eprintln!("largest static penetration {worst:e} m");
    assert!(inside);
    let err = run(EndStops::PUBLISHED).expect_err("the published stops let the stroke out");
    assert!(err.to_string().contains("coordinate `x3`"), "{err}");
}

/// Bad options are errors, not panics.
#[test]
fn bad_options_are_errors() {
    let model = model();
    let plant = Plant::new(&model, engine(&model), PlantOptions::published(&model)).unwrap();
    let x0 = plant.initial_state(&model.home(), &[100e5; 3], &[100e5; 3]).unwrap();
    assert!(matches!(Simulator::new(plant, x0, 3e-4), Err(PlantError::Invalid { .. })));
    let plant = Plant::new(&model, engine(&model), PlantOptions::published(&model)).unwrap();
    assert!(plant.initial_state(&model.home(), &[300e5; 3], &[100e5; 3]).is_err());
    let bad = PlantOptions { damping: vec![0.1], ..PlantOptions::published(&model) };
    assert!(matches!(Plant::new(&model, engine(&model), bad), Err(PlantError::Length { .. })));
}

/// Runs the passive plant with `options` for 0.5 s at 0.5 ms from rest pressures off by a few
/// bar; returns the coordinates every tick and the energy balance.
fn passive_with(options: impl Fn(&Model) -> PlantOptions) -> (Vec<[f64; 3]>, vdcgen::simulate::Balance) {
    let model = model();
    let mut plant = Plant::new(&model, engine(&model), options(&model)).unwrap();
    let (mut pa, pb) = plant.rest_pressures(&model.home()).unwrap();
    for (p, d) in pa.iter_mut().zip([5e5, -5e5, 10e5]) {
        *p += d;
    }
    let x0 = plant.initial_state(&model.home(), &pa, &pb).unwrap();
    let mut sim = Simulator::new(plant, x0, 5e-4).unwrap();
    let mut out = Vec::new();
    for _ in 0..500 {
        sim.tick(&[0.0; 3], &[]).unwrap();
        out.push([sim.state()[0], sim.state()[1], sim.state()[2]]);
    }
    (out, sim.balance(&model).unwrap())
}

/// Joint damping at every revolute joint, passive ones included (vdc-control.md §3.5).
/// (a) The fast path (the damping's generalized force carried by the coordinate's cylinder into
/// the engine's forward dynamics) against the mass-matrix path `M θ̈ = Jᵀ F − h + Q`: the two
/// runs agree to 1.4e-13 of the excursion (tolerance 1e-10). (b) The mechanism's balance, which
/// books `∫ −Q·θ̇` (0.045 J here), closes to 1.6e-7 relative with the published damping
/// (tolerance 1e-5); without the damping term it is off by 2.2e-3 (negative control, checked >
/// 1e-3).
#[test]
fn damped_paths_agree_and_book_the_loss() {
    let published = |m: &Model| {
        let mut o = passive(m);
        o.model_damping(m).unwrap();
        o
    };
    let (fast, b) = passive_with(published);
    let (slow, _) = passive_with(|m| PlantOptions { frozen: vec![false; 3], ..published(m) });
    let d = difference(&fast, &slow);
    let rel = b.relative_error();
    let mut wrong = b;
    wrong.mechanical_residual -= b.get(Work::Damping);
    let control = wrong.relative_error();
    eprintln!(
        "paths differ {d:e}; damped balance {rel:e}, damping {} J, control {control:e}",
        b.get(Work::Damping)
    );
    assert!(d < 1e-10, "paths differ by {d:e}");
    assert!(rel < 1e-5, "damped balance {rel:e}");
    assert!(b.get(Work::Damping) > 0.0);
    assert!(control > 1e-3, "negative control {control:e}");
}

/// The passive joints' damping against the evaluator's joint rates. On 200 states
/// spread over the coordinate ranges the plant's damping power `−Q·θ̇` (its own closed form
/// `Q_j = −Σ c a² θ̇_j`) equals `Σ c q̇²` over θ1, q11, q12, θ2, q21, q22 with q̇ from the
/// generic evaluator's loop closure (its workspace's joint variables): measured worst 3.8e-16
/// relative, tolerance 1e-12. Negative control: without the rod-tip joints q12, q22 the sum
/// misses by at least 1.1e-2 (checked > 1e-4).
#[test]
fn passive_damping_is_the_virtual_power_of_the_joint_rates() {
    let model = model();
    let mut options = passive(&model);
    options.model_damping(&model).unwrap();
    assert_eq!(options.damping[1], 0.1 * 180.0 / std::f64::consts::PI);
    let c = (options.damping.clone(), options.passive_damping.clone());
    let mut plant = Plant::new(&model, engine(&model), options).unwrap();
    let mut ev = GenericEngine::new(model.clone());
    let (mut worst, mut control) = (0.0f64, f64::MAX);
    for (theta, rates) in random_states(&model, 11u64) {
        plant.damping_force(&theta, &rates);
        let power: f64 = -plant.outputs().damping.iter().zip(&rates).map(|(q, v)| q * v).sum::<f64>();
        ev.evaluate(&theta, &rates, &[0.0; 3], &[0.0; 6]).unwrap();
        let vars = &ev.evaluator().workspace().vars;
        let (mut sum, mut without_tip) = (0.0, 0.0);
        for t in &ev.evaluator().mechanism().triangles {
            let [cc, ct] = c.1[t.cylinder];
            let (q, q1, q2) = (vars[t.q.0].vel, vars[t.q_cylinder.0].vel, vars[t.q_tip.0].vel);
            let joint = c.0[t.coordinate] * q * q + cc * q1 * q1;
            sum += joint + ct * q2 * q2;
            without_tip += joint;
        }
        worst = worst.max((power - sum).abs() / sum.abs().max(1e-12));
        control = control.min((power - without_tip).abs() / sum.abs().max(1e-12));
    }
    eprintln!("passive damping: worst {worst:e}, control {control:e}");
    assert!(worst < 1e-12, "worst {worst:e}");
    assert!(control > 1e-4, "negative control {control:e}");
}

/// model.yaml's `joint_damping:` section gives `--damping` vdc-control.md §3.5's values, joint
/// by joint, written out here from §3.5's text (not read from the file): 0.1 N·m·s/rad at θ1
/// and at the passive joints q11, q12 (lift) and q21, q22 (tilt), 0.1 N·m/(deg/s) at θ2, none
/// at the slide x3 or at the extension cylinder (it has no passive joints). Equal to the bit
/// (these are also the values the plant hard-coded before they moved into the model file:
/// `vdcgen simulate --damping` wrote byte-identical CSVs before and after, 3 s of the joint
/// and the Cartesian demo and 10 s of the joint demo). Negative control: without the θ2 line θ2 gets the default 0.1.
#[test]
fn damping_is_the_model_files_published_values() {
    let model = model();
    let mut options = passive(&model);
    options.model_damping(&model).unwrap();
    let per_degree = 0.1 / (std::f64::consts::PI / 180.0);
    assert_eq!(options.damping, [0.1, per_degree, 0.0]);
    assert_eq!(options.passive_damping, [[0.1, 0.1], [0.1, 0.1], [0.0, 0.0]]);
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/model.yaml")).unwrap();
    let line = text.lines().find(|l| l.trim_start().starts_with("theta2: 0.1 / deg")).unwrap();
    let without = Model::from_str_named(&text.replacen(line, "", 1), "model.yaml").unwrap();
    let mut other = passive(&without);
    other.model_damping(&without).unwrap();
    assert_eq!(other.damping, [0.1, 0.1, 0.0], "negative control");
}

/// `--damping` on a model without a `joint_damping:` section is an error naming the section
/// (vdcgen does not invent damping), both from the library and from the CLI; the options are
/// left as they were.
#[test]
fn damping_without_the_section_is_an_error() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/models/forestry_crane.yaml");
    let model = Model::from_path(path).unwrap();
    assert!(model.joint_damping.is_none());
    let mut options = passive(&model);
    let err = options.model_damping(&model).unwrap_err();
    assert!(matches!(err, PlantError::NoJointDamping(_)), "{err:?}");
    assert!(err.to_string().contains("has no `joint_damping:` section"), "{err}");
    assert!(options.damping.is_empty() && options.passive_damping.is_empty());
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_vdcgen"))
        .args(["simulate", "--model", path, "--duration", "0.01", "--damping", "--json"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{stderr}");
    assert!(
        stderr.contains("model `forestry-crane-slewing-telescopic-rotator` has no `joint_damping:` section"),
        "{stderr}"
    );
    assert!(out.stdout.is_empty(), "{}", String::from_utf8_lossy(&out.stdout));
}

/// The smooth pressure limit keeps the published initial pressures (whose lift pb swings onto
/// the return pressure within 0.16 s, vdc-control.md §3.5) inside `[pR, pS]` without the clamp
/// acting, and the run stays finite. Negative control: with the clamp the lift's pb sits on pR.
#[test]
fn smooth_pressure_limit_keeps_the_range() {
    let model = model();
    let run = |limit| {
        let options =
            PlantOptions { pressure_limit: limit, friction: false, ..PlantOptions::published(&model) };
        let plant = Plant::new(&model, engine(&model), options).unwrap();
        let x0 =
            plant.initial_state(&model.home(), &[130e5, 90e5, 95e5], &[30.9148e5, 35.7169e5, 95e5]).unwrap();
        let mut sim = Simulator::new(plant, x0, 5e-4).unwrap();
        let l = sim.plant().layout();
        let mut lowest = f64::MAX;
        for _ in 0..500 {
            sim.tick(&[0.0; 3], &[]).unwrap();
            lowest = lowest.min(sim.state()[l.pb().start]);
        }
        lowest
    };
    let smooth = run(PressureLimit::Smooth { width: 2e5 });
    let clamped = run(PressureLimit::Clamp);
    eprintln!("lowest lift pb: smooth {smooth}, clamp {clamped}");
    assert!(smooth > 10e5, "smooth {smooth}");
    assert_eq!(clamped, 10e5);
}

use vdcgen::simulate::closed_loop::{self, ControllerKind, LoopOptions, Motion, Uncertainty};

/// Runs the closed loop and keeps every row.
fn closed(options: &LoopOptions) -> (Result<closed_loop::Summary, closed_loop::LoopError>, Vec<Vec<f64>>) {
    let model = model();
    let mut rows = Vec::new();
    let result = closed_loop::run(&model, options, &mut |r, _| {
        rows.push(r.to_vec());
        Ok(())
    });
    (result, rows)
}

/// Along a simulated trajectory (damping off) the recorded θ, θ̇, θ̈ give back the
/// recorded `force_*` through the inverse dynamics (`vdcgen eval`'s engine; the plant used the
/// forward dynamics): 5 s of the joint demo under VDC, every 10th tick. Measured worst 1.1e-15
/// relative (of max(|F|, 1 kN)); tolerance 1e-7. Negative control: with θ̈ = 0 the forces miss
/// by up to 0.43 relative (checked > 1e-5).
#[test]
fn recorded_forces_are_the_inverse_dynamics() {
    let model = model();
    let mut options = LoopOptions::published(&model, Motion::Joint);
    options.duration = 5.0;
    let (result, rows) = closed(&options);
    result.unwrap();
    let names = closed_loop::columns(&model, false);
    let col = |name: &str| names.iter().position(|c| c == name).unwrap();
    let coords = ["theta1_rad", "theta2_rad", "x3_m"];
    let mut e = GenericEngine::new(model.clone());
    let (mut worst, mut control) = (0.0f64, 0.0f64);
    for row in rows.iter().step_by(10) {
        let theta: Vec<f64> = coords.iter().map(|c| row[col(c)]).collect();
        let rates: Vec<f64> = theta.iter().enumerate().map(|(j, _)| row[col(coords[j]) + 1]).collect();
        let accel: Vec<f64> = theta.iter().enumerate().map(|(j, _)| row[col(coords[j]) + 2]).collect();
        let recorded: Vec<f64> =
            model.cylinders.iter().map(|c| row[col(&format!("force_{}_N", c.name))]).collect();
        e.evaluate(&theta, &rates, &accel, &[0.0; 6]).unwrap();
        for (f, r) in e.actuator_forces().iter().zip(&recorded) {
            worst = worst.max((f - r).abs() / r.abs().max(1e3));
        }
        e.evaluate(&theta, &rates, &[0.0; 3], &[0.0; 6]).unwrap();
        for (f, r) in e.actuator_forces().iter().zip(&recorded) {
            control = control.max((f - r).abs() / r.abs().max(1e3));
        }
    }
    eprintln!("inverse dynamics: worst {worst:e}, control {control:e}");
    assert!(worst < 1e-7, "worst {worst:e}");
    assert!(control > 1e-5, "negative control {control:e}");
}

/// The loop with exact parameters and no noise tracks the joint demo within a bound
/// that follows from what the controller's model lacks. Two effects are not in it: the valve
/// path's lag (the 30 Hz spool's 2ζ/ωn = 7.5 ms and one sample, so at most θ̇_d,max·(2ζ/ωn + T)
/// of error) and the jump of the friction force by 2 F_C at every reversal (the controller
/// compensates it from its own friction states, one sample late, and the jump first compresses
/// the oil spring k = β (Aa²/Va + Ab²/Vb): 2 F_C/k in stroke, over dx/dθ in the coordinate).
/// Their sum at home: θ1 1.5 + 3.8 = 5.3 mrad, θ2 2.2 + 4.5 = 6.8 mrad, x3 0.85 + 10.9 = 11.7
/// mm; measured largest errors over 30 s 2.5 mrad, 3.0 mrad, 2.9 mm (RMS 0.54 mrad, 0.96 mrad,
/// 0.72 mm). Negative control: the published initial estimates without adaptation leave θ1
/// beyond its bound (its error reaches 37.7 mrad).
#[test]
fn exact_loop_tracks_the_joint_demo() {
    let model = model();
    let mut options = LoopOptions::published(&model, Motion::Joint);
    options.uncertainty = Uncertainty::None;
    let (result, rows) = closed(&options);
    let s = result.unwrap();
    let plant = Plant::new(&model, engine(&model), PlantOptions::published(&model)).unwrap();
    let h = model.hydraulics.unwrap();
    let home = model.home();
    let lag = 2.0 * h.valve_damping / (std::f64::consts::TAU * h.valve_bandwidth) + 1e-3;
    let rate = [10f64.to_radians(), 15f64.to_radians(), 0.1];
    let bound: Vec<f64> = (0..3)
        .map(|j| {
            let c = &model.cylinders[j];
            let (_, x, dx) = plant.stroke_jacobian(&home, j);
            let [va, vb] = c.hose_volumes.unwrap();
            let (aa, ab) = (c.piston_area(), c.annulus_area());
            let k = h.bulk_modulus * (aa * aa / (va + aa * x) + ab * ab / (vb + ab * (c.stroke - x)));
            let coulomb = c.friction.unwrap().parameters[0];
            rate[j] * lag + 2.0 * coulomb / k / dx.abs()
        })
        .collect();
    eprintln!("bounds {bound:?}, max errors {:?}, rms {:?}", s.coordinate_error_max, s.coordinate_error_rms);
    assert_eq!(rows.len(), 30_000);
    for (j, (e, b)) in s.coordinate_error_max.iter().zip(&bound).enumerate() {
        assert!(e < b, "coordinate {j}: {e} ≥ {b}");
    }
    let mut frozen = LoopOptions::published(&model, Motion::Joint);
    frozen.adaptation = false;
    let (r, _) = closed(&frozen);
    let f = r.unwrap();
    eprintln!("negative control: max errors {:?}", f.coordinate_error_max);
    assert!(f.coordinate_error_max[0] > bound[0]);
}

/// The estimates stay within their bounds along both demos with the published
/// uncertainty, noise and adaptation; the published Cartesian demo's power balance closes.
#[test]
fn estimates_stay_within_bounds() {
    let model = model();
    for motion in [Motion::Cartesian, Motion::Joint] {
        let mut options = LoopOptions::published(&model, motion);
        options.noise = true;
        let (result, _) = closed(&options);
        let s = result.unwrap();
        eprintln!("{s:?}");
        assert!(s.estimates_within_bounds);
        assert!(s.power_balance_error < 1e-6, "{}", s.power_balance_error);
    }
}

/// A joint motion from home that drives the extension at 0.2 m/s onto its stroke end (1.1 m)
/// and holds it there: θ1, θ2 at home, x3 a ramp, sampled every 10 ms for `duration`.
fn ramp_to_the_stroke_end(model: &Model, duration: f64) -> vdcgen::trajectory::Sampled {
    let home = model.home();
    let end = model.cylinders[2].stroke;
    let reach = (end - home[2]) / 0.2;
    let mut m = vdcgen::trajectory::Sampled {
        time: Vec::new(),
        theta: Vec::new(),
        theta_dot: Vec::new(),
        theta_ddot: Vec::new(),
        derivatives: vdcgen::trajectory::Derivatives::Given,
    };
    for k in 0..=(duration / 1e-2).round() as usize {
        let t = k as f64 * 1e-2;
        let (x, v) = if t < reach { (home[2] + 0.2 * t, 0.2) } else { (end, 0.0) };
        m.time.push(t);
        m.theta.push(vec![home[0], home[1], x]);
        m.theta_dot.push(vec![0.0, 0.0, v]);
        m.theta_ddot.push(vec![0.0; 3]);
    }
    m
}

/// A simulation that leaves the model's domain stops with a clear message and keeps
/// the rows so far: VDC drives the extension onto its stroke end (reached by the reference at
/// 3.0 s) with the published end stops, which sit at the end of the domain; the stroke
/// overshoots (x3 = 1.100012 m, outside its range) and the run stops at 3.0000 s with its 3001 rows. Negative control: with
/// the plant's default stops (inside the domain) the same run completes.
#[test]
fn leaving_the_domain_keeps_the_rows() {
    let model = model();
    let mut options = LoopOptions::published(&model, Motion::Samples(ramp_to_the_stroke_end(&model, 5.0)));
    options.duration = 5.0;
    options.plant.end_stops = EndStops::PUBLISHED;
    let (result, rows) = closed(&options);
    let err = result.unwrap_err();
    let text = err.to_string();
    eprintln!("{text}; {} rows", rows.len());
    assert!(
        text.contains("coordinate `x3`") && text.contains("outside its range") && text.contains("t = 3.0"),
        "{text}"
    );
    assert!((3000..3100).contains(&rows.len()), "{} rows", rows.len());
    options.plant.end_stops = EndStops::INSIDE;
    let (result, rows) = closed(&options);
    result.unwrap();
    assert_eq!(rows.len(), 5000);
}

/// `vdcgen simulate`: the CSV's header is the documented column list and its rows stream to
/// the end; the JSON summary has the documented keys.
#[test]
fn simulate_cli_writes_the_csv_and_the_summary() {
    let dir = std::env::temp_dir().join(format!("vdcgen-simulate-{}", std::process::id()));
    let csv = dir.join("sim.csv");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_vdcgen"))
        .args([
            "simulate",
            "--model",
            concat!(env!("CARGO_MANIFEST_DIR"), "/model.yaml"),
            "--motion",
            "joint",
        ])
        .args(["--duration", "0.5", "--noise", "--json", "-o"])
        .arg(&csv)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "tcp_error_rms_mm",
        "tcp_error_max_mm",
        "coordinate_error_rms",
        "coordinate_error_max",
        "valve_saturated_fraction",
        "estimates_within_bounds",
        "power_balance_error",
        "real_time_factor",
    ] {
        assert!(summary.get(key).is_some(), "{key} missing: {summary}");
    }
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    assert_eq!(header.split(',').collect::<Vec<_>>(), closed_loop::columns(&model(), true));
    assert_eq!(lines.count(), 500);
    // The CSV is a motion file: the true motion read back as the reference of another run.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_vdcgen"))
        .args([
            "simulate",
            "--model",
            concat!(env!("CARGO_MANIFEST_DIR"), "/model.yaml"),
            "--json",
            "--motion",
        ])
        .arg(&csv)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let replay: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!((replay["duration_s"].as_f64().unwrap() - 0.499).abs() < 1e-9, "{replay}");
    std::fs::remove_dir_all(&dir).ok();
}

/// The step-size study on the closed loop: the published Cartesian demo under VDC (10 s)
/// at plant steps of 1 and 0.5 ms. Halving the step changes the TCP error RMS by 1.8e-7
/// relative (over 30 s, `vdcgen simulate --plant-step`: 1.3e-5 Cartesian, 1.7e-5 joint, and
/// 1.0e-5, 5.7e-6 for the next halvings, where the lift's pa reaches the supply clamp): far
/// below the 1 % criterion, so the default plant step is the sample time, 1 ms. Checked < 1e-3.
/// Negative control: without adaptation the error RMS is 5.2 times larger (checked > 1 %).
#[test]
fn closed_loop_step_study() {
    let model = model();
    let run = |h: f64, adaptation: bool| {
        let mut o = LoopOptions::published(&model, Motion::Cartesian);
        (o.duration, o.plant_step, o.adaptation) = (10.0, h, adaptation);
        closed(&o).0.unwrap().tcp_error_rms_mm
    };
    let (coarse, fine) = (run(1e-3, true), run(5e-4, true));
    let change = (coarse - fine).abs() / fine;
    let frozen = run(1e-3, false);
    eprintln!("TCP RMS {coarse} mm at 1 ms, {fine} mm at 0.5 ms: {change:e}; frozen {frozen} mm");
    assert!(change < 1e-3, "{change:e}");
    assert!((frozen - coarse).abs() / coarse > 1e-2);
}

/// Every CSV column docs/simulation.md lists, spelled out here for the published crane (not
/// from `columns`), is in the header of a run with noise, and the measured columns are what the
/// controller measured: encoder readings off the true θ by the published σ = 1e-4 (measured
/// sample σ within 3 % over 2000 ticks, tolerance 10 %), chamber pressures by σ = 2.24e4 Pa
/// (same; measured 0.37 % and 0.13 % off), θ̇ as the controller got it (its filtered θ
/// differenced) near the true θ̇ (RMS difference measured 5.2e-3 rad/s of a 0.26 rad/s peak,
/// bound 0.05); without adaptation the estimate columns stay at the model file's initial
/// factors (0.9 × mass, 0.95/β for the lift, 1.05/β for the tilt: vdc-control.md §4), and they
/// are NaN without a controller. Negative control: without noise the measured columns are
/// absent.
#[test]
fn the_csv_has_the_issues_columns() {
    let model = model();
    let mut options = LoopOptions::published(&model, Motion::Joint);
    (options.duration, options.noise, options.adaptation) = (2.0, true, false);
    let (result, rows) = closed(&options);
    result.unwrap();
    let names = closed_loop::columns(&model, true);
    let mut listed = vec!["time_s".to_string()];
    for (c, u) in [("theta1", "rad"), ("theta2", "rad"), ("x3", "m")] {
        for s in ["", "_dot", "_ddot", "_measured", "_dot_measured", "_desired"] {
            let unit = match (s, u) {
                ("_dot" | "_dot_measured", _) => format!("{u}_per_s"),
                ("_ddot", _) => format!("{u}_per_s2"),
                _ => u.to_string(),
            };
            listed.push(format!("{c}{s}_{unit}"));
        }
    }
    for cyl in ["lift", "tilt", "extension"] {
        for c in ["force_{}_N", "pressure_a_{}_Pa", "pressure_b_{}_Pa", "pressure_a_measured_{}_Pa"] {
            listed.push(c.replace("{}", cyl));
        }
        for c in ["pressure_b_measured_{}_Pa", "valve_{}", "spool_{}"] {
            listed.push(c.replace("{}", cyl));
        }
        listed.push(format!("inverse_bulk_modulus_estimate_{cyl}_per_Pa"));
        listed.push(format!("coulomb_pos_estimate_{cyl}_N"));
    }
    for a in ["x", "y", "z"] {
        listed.push(format!("tcp_{a}_m"));
        listed.push(format!("tcp_desired_{a}_m"));
    }
    for b in &model.bodies {
        listed.push(format!("mass_estimate_{}_kg", b.name));
    }
    for l in &listed {
        assert!(names.contains(l), "{l} missing from {names:?}");
    }
    let col = |name: &str| names.iter().position(|c| c == name).unwrap();
    let sigma = |a: usize, b: usize| {
        let d: Vec<f64> = rows.iter().map(|r| r[a] - r[b]).collect();
        let mean = d.iter().sum::<f64>() / d.len() as f64;
        (d.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / d.len() as f64).sqrt()
    };
    let encoder = sigma(col("theta1_measured_rad"), col("theta1_rad"));
    let pressure = sigma(col("pressure_a_measured_tilt_Pa"), col("pressure_a_tilt_Pa"));
    let (a, b) = (col("theta2_dot_measured_rad_per_s"), col("theta2_dot_rad_per_s"));
    let rate = (rows.iter().skip(100).map(|r| (r[a] - r[b]).powi(2)).sum::<f64>() / 1900.0).sqrt();
    eprintln!("σ encoder {encoder:e}, pressure {pressure:e}; θ̇2 measured vs true RMS {rate:e}");
    assert!((encoder / 1e-4 - 1.0).abs() < 0.1, "{encoder:e}");
    assert!((pressure / 2.24e4 - 1.0).abs() < 0.1, "{pressure:e}");
    assert!(rate < 0.05, "{rate:e}");
    let first = &rows[rows.len() - 1];
    let beta = model.hydraulics.unwrap().bulk_modulus;
    for b in &model.bodies {
        let e = first[col(&format!("mass_estimate_{}_kg", b.name))];
        assert!((e - 0.9 * b.mass).abs() <= 1e-9 * b.mass, "{} {e}", b.name);
    }
    for (cyl, f) in [("lift", 0.95), ("tilt", 1.05)] {
        let e = first[col(&format!("inverse_bulk_modulus_estimate_{cyl}_per_Pa"))];
        assert!((e * beta - f).abs() < 1e-9, "{cyl} {}", e * beta);
    }
    let quiet = closed_loop::columns(&model, false);
    assert!(!quiet.iter().any(|c| c.contains("measured")), "{quiet:?}");
    let mut none = LoopOptions::published(&model, Motion::Joint);
    (none.duration, none.controller) = (0.01, ControllerKind::None);
    let (_, rows) = closed(&none);
    let q = |n: &str| quiet.iter().position(|c| c == n).unwrap();
    assert!(rows[0][q(&format!("mass_estimate_{}_kg", model.bodies[1].name))].is_nan());
}

/// Through the command line: a run that stops keeps the CSV written so far (the
/// writer thread's last batch included) and says where it is. The motion file drives the
/// extension at 0.2 m/s past its 1.1 m stroke end: the plant's end stop holds the extension
/// inside the domain, so the desired motion is what leaves it (its coordinate `x3` past the
/// range's end), at 3.001 s, after 3001 rows.
/// Negative control: the same file cut at 2.5 s runs to its end.
#[test]
fn simulate_cli_keeps_the_csv_of_a_stopped_run() {
    let dir = std::env::temp_dir().join(format!("vdcgen-simulate-stop-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let run = |until: f64| {
        let mut motion = String::from("t,theta1,theta2,x3\n");
        let home = model().home();
        for k in 0..=(until / 1e-2).round() as usize {
            let t = k as f64 * 1e-2;
            motion += &format!("{t},{},{},{}\n", home[0], home[1], home[2] + 0.2 * t);
        }
        let file = dir.join(format!("ramp-{until}.csv"));
        std::fs::write(&file, motion).unwrap();
        let csv = dir.join(format!("out-{until}.csv"));
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_vdcgen"))
            .args(["simulate", "--model", concat!(env!("CARGO_MANIFEST_DIR"), "/model.yaml"), "--motion"])
            .arg(&file)
            .arg("-o")
            .arg(&csv)
            .output()
            .unwrap();
        let rows = std::fs::read_to_string(&csv).unwrap().lines().count() - 1;
        (out.status.success(), String::from_utf8_lossy(&out.stderr).into_owned(), rows)
    };
    let (ok, stderr, rows) = run(4.0);
    eprintln!("{stderr}; {rows} rows");
    assert!(!ok);
    assert!(stderr.contains("t = 3.0010 s the desired motion left the model's domain"), "{stderr}");
    assert!(stderr.contains("coordinate `x3`") && stderr.contains("the CSV so far is in"), "{stderr}");
    assert_eq!(rows, 3001);
    let (ok, stderr, rows) = run(2.5);
    assert!(ok, "{stderr}");
    assert_eq!(rows, 2500);
    std::fs::remove_dir_all(&dir).ok();
}

/// The feed-forward controller (the required forces of the desired motion, fed the
/// desired motion, no feedback) follows the Cartesian demo: over its first 10 s the TCP error
/// RMS measured 1.7 mm against 699 mm with the valves closed (0.24 %; over 30 s 7.0 mm against
/// 690 mm), checked < 5 %. Fed the measured motion instead (the first pass's definition), its
/// flow term `(Aa/ha + Ab/hb) ẋ` only kept the crane's own velocity and the run drifted to
/// 716 mm RMS, more than with the valves closed. Negative control: the valves closed miss by
/// more than 100 mm RMS.
#[test]
fn feedforward_follows_the_cartesian_demo() {
    let model = model();
    let run = |controller| {
        let mut o = LoopOptions::published(&model, Motion::Cartesian);
        (o.duration, o.controller) = (10.0, controller);
        closed(&o).0.unwrap().tcp_error_rms_mm
    };
    let (ff, none) = (run(ControllerKind::Feedforward), run(ControllerKind::None));
    eprintln!("feedforward {ff} mm, valves closed {none} mm");
    assert!(ff < 0.05 * none, "{ff} vs {none}");
    assert!(none > 100.0, "negative control {none}");
}

/// The power balance on a model with drives (the forestry crane's slew and rotator,
/// tests/models/forestry_crane.yaml): valves closed, friction off, constant drive torques of
/// 2 kN·m (slew) and −150 N·m (rotator) for 0.3 s at 1 ms, the generic engine. The drives'
/// work `∫ τ q̇` (37.8 J here) is booked with the delivered work; the balance closes to 1.1e-11
/// relative (tolerance 1e-6). Negative control: without the drives' work (the delivered work
/// cut to the cylinders' `∫ F ẋ`) it is off by 0.43 (checked > 1e-3).
#[test]
fn power_balance_closes_with_drives() {
    let model =
        Model::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/models/forestry_crane.yaml")).unwrap();
    let options = PlantOptions { friction: false, ..PlantOptions::published(&model) };
    let mut plant = Plant::new(&model, Box::new(GenericEngine::new(model.clone())), options).unwrap();
    let home = model.home();
    let (pa, pb) = plant.rest_pressures(&home).unwrap();
    let x0 = plant.initial_state(&home, &pa, &pb).unwrap();
    let mut sim = Simulator::new(plant, x0, 1e-3).unwrap();
    let valves = vec![0.0; model.cylinders.len()];
    for _ in 0..300 {
        sim.tick(&valves, &[2000.0, -150.0]).unwrap();
    }
    let b = sim.balance(&model).unwrap();
    let rel = b.relative_error();
    let drives =
        b.get(Work::Delivered) - (b.get(Work::Piston) - b.get(Work::Friction) - b.get(Work::EndStop));
    let mut wrong = b;
    wrong.mechanical_residual += drives;
    let control = wrong.relative_error();
    eprintln!("balance with drives {rel:e}, drive work {drives} J, control {control:e}");
    assert!(rel < 1e-6, "{rel:e}");
    assert!(control > 1e-3, "negative control {control:e}");
}

/// On a model with drives (the forestry crane): along 0.2 s of its joint demo under VDC
/// the recorded θ, θ̇, θ̈ give back the recorded `force_*` and `torque_*` through the inverse
/// dynamics: θ̈ is the plant's just after the tick, with the torques the row records. Measured
/// worst 9.1e-15 relative (of max(|F|, 1 kN or 1 kN·m)); tolerance 1e-7. (The first pass's
/// rows, θ̈ with the previous tick's torques, missed by 8.8e-3.) Negative control: θ̈ = 0
/// misses by 3.3 (checked > 1e-5).
#[test]
fn recorded_torques_are_the_inverse_dynamics() {
    let model =
        Model::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/models/forestry_crane.yaml")).unwrap();
    let mut options = LoopOptions::published(&model, Motion::Joint);
    options.duration = 0.2;
    let mut rows = Vec::new();
    closed_loop::run(&model, &options, &mut |r, _| {
        rows.push(r.to_vec());
        Ok(())
    })
    .unwrap();
    let names = closed_loop::columns(&model, false);
    let col = |name: &str| names.iter().position(|c| c == name).unwrap();
    let n = model.coordinates.len();
    let starts: Vec<usize> = model
        .coordinates
        .iter()
        .map(|c| col(&format!("{}_{}", c.name, vdcgen::trajectory::unit_suffix(c.kind, 0))))
        .collect();
    let mut e = GenericEngine::new(model.clone());
    let (mut worst, mut control) = (0.0f64, 0.0f64);
    for row in rows.iter().skip(1).step_by(10) {
        let pick = |k: usize| -> Vec<f64> { starts.iter().map(|&s| row[s + k]).collect() };
        let (theta, rates, accel) = (pick(0), pick(1), pick(2));
        let forces: Vec<f64> =
            model.cylinders.iter().map(|c| row[col(&format!("force_{}_N", c.name))]).collect();
        let torques: Vec<f64> =
            model.drives.iter().map(|d| row[col(&format!("torque_{}_Nm", d.name))]).collect();
        let wrench = [0.0; 6];
        e.evaluate(&theta, &rates, &accel, &wrench).unwrap();
        let miss = |e: &GenericEngine| {
            e.actuator_forces()
                .iter()
                .zip(&forces)
                .chain(e.actuator_torques().iter().zip(&torques))
                .map(|(a, b)| (a - b).abs() / b.abs().max(1e3))
                .fold(0.0, f64::max)
        };
        worst = worst.max(miss(&e));
        e.evaluate(&theta, &rates, &vec![0.0; n], &wrench).unwrap();
        control = control.max(miss(&e));
    }
    eprintln!("forestry crane inverse dynamics: worst {worst:e}, control {control:e}");
    assert!(worst < 1e-7, "worst {worst:e}");
    assert!(control > 1e-5, "negative control {control:e}");
}

/// The forestry crane (tests/models/forestry_crane.yaml: two drives, two telescope stages)
/// tracks its joint demo under VDC, published uncertainty: its first second (the generic engine
/// in a debug build; both defects below show within it). Measured: no valve saturates (checked
/// < 1 % of ticks × valves), slew error RMS 1.4 mrad (checked < 15 mrad), telescopes 0.5 and
/// 0.5 mm (checked < 5 mm); TCP 61.5 mm RMS, the sag while the 0.9·true mass estimates adapt
/// (21.2 mm over 30 s, 4685 mm with the valves closed). The feed-forward controller (the drive
/// torques of the required force recursion applied by the plant, no feedback) keeps the drives
/// within 0.1 and 0.2 mrad RMS (checked < 2 mrad; valves closed and no torque: 48 mrad of
/// slew): the torques reach the right joints with the right sign.
///
/// Negative controls, the two defects of the model this test was written for: (1) without the
/// `controller:` section the telescopes take the default k_x = 5e-3, k_f = 2e-8, ring at ≈ 28 Hz
/// and saturate their valves at 36 % of the ticks × valves (x1 11 mm, x2 13 mm RMS); (2) the
/// same amplitudes as position sines `home + A sin ωt` start at θ̇_d = Aω (0.22 rad/s of slew)
/// with the crane at rest; the drives' only feedback is K_A (`M ṡ = −ΣK_A s` for `s = ė + λe`,
/// the slew's `M/ΣK_A` = 26 200 kg·m² / 1285 N·m·s = 20 s at home), so `e → s/λ = Aω/λ` =
/// 73 mrad: the slew misses by 47 mrad RMS.
#[test]
fn forestry_crane_tracks_its_joint_demo() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/models/forestry_crane.yaml");
    let text = std::fs::read_to_string(path).unwrap();
    let model = Model::from_str_named(&text, path).unwrap();
    let index = |name: &str| model.coordinates.iter().position(|c| c.name == name).unwrap();
    let (slew, rotator, x1, x2) = (index("theta_s"), index("theta_r"), index("x1"), index("x2"));
    let run = |text: &str, controller| {
        let model = Model::from_str_named(text, path).unwrap();
        let mut o = LoopOptions::published(&model, Motion::Joint);
        (o.duration, o.controller) = (1.0, controller);
        closed_loop::run(&model, &o, &mut |_, _| Ok(())).unwrap()
    };
    let good = |s: &closed_loop::Summary| {
        let e = &s.coordinate_error_rms;
        let ok = s.valve_saturated_fraction < 0.01 && e[slew] < 15e-3 && e[x1] < 5e-3 && e[x2] < 5e-3;
        eprintln!(
            "TCP {:.1} mm, saturated {:.3}, slew {:.2e}, x1 {:.2e}, x2 {:.2e}: {ok}",
            s.tcp_error_rms_mm, s.valve_saturated_fraction, e[slew], e[x1], e[x2]
        );
        ok
    };
    let vdc = run(&text, ControllerKind::Vdc);
    assert!(good(&vdc), "{vdc:?}");
    let (ff, none) = (run(&text, ControllerKind::Feedforward), run(&text, ControllerKind::None));
    let drives = ff.coordinate_error_rms[slew].max(ff.coordinate_error_rms[rotator]);
    eprintln!("feedforward drives {drives:e} rad RMS, valves closed {:e}", none.coordinate_error_rms[slew]);
    assert!(drives < 2e-3, "{ff:?}");
    assert!(none.coordinate_error_rms[slew] > 2e-3, "negative control {none:?}");
    let s = run(&text[..text.find("\ncontroller:").unwrap()], ControllerKind::Vdc);
    assert!(!good(&s) && s.valve_saturated_fraction > 0.1, "negative control (1) {s:?}");
    let s = run(&text.replace(", kind: velocity", ""), ControllerKind::Vdc);
    assert!(!good(&s) && s.coordinate_error_rms[slew] > 15e-3, "negative control (2) {s:?}");
}
