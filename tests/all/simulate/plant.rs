//! The plant and its integrator: strokes against the engine, energy and power balances, the
//! oil spring's frequency, halving the step, the domain and the end stops, damping, the pressure
//! limit.

use super::*;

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
