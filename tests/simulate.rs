//! The plant and its integrator (issue 12 items 1, 2, 5) against formulations that share no
//! code with them: the engine's strokes (the plant has its own closed-form stroke map), the
//! closed-form energies of the mechanism and of the compressed oil, the linear hydraulic
//! spring's frequency `√(β (Aa²/Va + Ab²/Vb)/m_eff)`, and halving the plant step.

use vdcgen::codegen::model::Model;
use vdcgen::engine::{Engine, GeneratedEngine, GenericEngine};
use vdcgen::simulate::plant::PUBLISHED_DAMPING;
use vdcgen::simulate::{mechanical_energy, Plant, PlantError, PlantOptions, PressureLimit, Simulator, Work};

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

/// The plant's closed-form strokes and stroke rates (seed eqs. 1, 5) equal the engine's
/// (which come from the VDC kinematics) on states spread over the coordinate ranges. Measured
/// worst 2.2e-16 (m and m/s); tolerance 1e-12. Negative control: the lift stroke of the state
/// with every coordinate 0.05 rad (m) further differs by at least 1.0e-4 m (checked > 1e-6).
#[test]
fn strokes_match_the_engine() {
    let model = model();
    let plant = Plant::new(&model, engine(&model), passive(&model)).unwrap();
    let mut ev = GenericEngine::new(model.clone());
    let ranges = model.coordinate_ranges();
    let mut seed = 7u64;
    let mut uniform = |lo: f64, hi: f64| {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((seed >> 11) as f64 / (1u64 << 53) as f64)
    };
    let (mut worst, mut control) = (0.0f64, f64::MAX);
    for _ in 0..200 {
        let theta: Vec<f64> = ranges.iter().map(|&(lo, hi)| uniform(lo, hi)).collect();
        let rates: Vec<f64> = theta.iter().map(|_| uniform(-0.5, 0.5)).collect();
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

/// Item 5: passive runs keep the energy to the integrator's order. With the valves closed the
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

/// Item 5: a locked cylinder's hydraulic oscillation matches `√(β (Aa²/Va + Ab²/Vb)/m_eff)`.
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

/// Item 2 and 5: convergence in the plant step, the step-size study. The open-loop run of the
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

/// Item 2: the power balance over an open-loop run with friction. Mechanism: `ΔT + ΔU` against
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

/// Item 5: leaving the model's domain stops with a clear message: the extension valve held
/// wide open drives its stroke past the end.
#[test]
fn leaving_the_domain_is_an_error() {
    let model = model();
    let mut plant = Plant::new(&model, engine(&model), PlantOptions::published(&model)).unwrap();
    let home = model.home();
    let (pa, pb) = plant.rest_pressures(&home).unwrap();
    let x0 = plant.initial_state(&home, &pa, &pb).unwrap();
    let mut sim = Simulator::new(plant, x0, 1e-3).unwrap();
    let err = (0..20_000).find_map(|_| sim.tick(&[0.0, 0.0, 1.0], &[]).err()).expect("leaves the stroke");
    let text = err.to_string();
    assert!(matches!(err, PlantError::Domain { .. }), "{text}");
    assert!(text.contains("extension") && text.contains("stroke"), "{text}");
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

/// The damped path (`M θ̈ = Jᵀ F − h − C θ̇` from the engine's mass matrix, actuator Jacobian
/// and bias) against the engine's `forward_dynamics`: with a vanishing damping (1e-300) the two
/// runs agree to 4.2e-14 of the excursion (tolerance 1e-10). With the published damping
/// (0.1 and 5.73 N·m·s/rad at θ1, θ2) the mechanism's balance, which books `∫ c θ̇²`, closes to
/// 1.6e-7 relative (tolerance 1e-5), and the damping took 0.044 J. Negative control: the
/// balance without the damping term is off by 2.2e-3 (checked > 1e-3).
#[test]
fn damped_path_agrees_and_books_its_loss() {
    let (fast, _) = passive_with(passive);
    let (slow, _) = passive_with(|m| PlantOptions { damping: vec![0.0, 0.0, 1e-300], ..passive(m) });
    let d = difference(&fast, &slow);
    let (_, b) = passive_with(|m| PlantOptions { damping: PUBLISHED_DAMPING.to_vec(), ..passive(m) });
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

/// Item 5: along a simulated trajectory (damping off) the recorded θ, θ̇, θ̈ give back the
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

/// Item 5: the loop with exact parameters and no noise tracks the joint demo within a bound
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

/// Item 5: the estimates stay within their bounds along both demos with the published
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

/// Item 5: a simulation that leaves the model's domain stops with a clear message and keeps
/// the rows so far: the feedforward controller on the joint demo lets the lift sink onto its
/// stroke end at 4.1 s.
#[test]
fn leaving_the_domain_keeps_the_rows() {
    let model = model();
    let mut options = LoopOptions::published(&model, Motion::Joint);
    options.controller = ControllerKind::Feedforward;
    let (result, rows) = closed(&options);
    let err = result.unwrap_err();
    let text = err.to_string();
    eprintln!("{text}; {} rows", rows.len());
    assert!(text.contains("lift") && text.contains("stroke") && text.contains("t = 4.1"), "{text}");
    assert!((4000..4200).contains(&rows.len()), "{} rows", rows.len());
}

/// `vdcgen simulate`: the CSV's header is the column list and its rows stream to the
/// end; the JSON summary has the keys.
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
    assert!(header.starts_with(
        "time_s,theta1_rad,theta1_dot_rad_per_s,theta1_ddot_rad_per_s2,theta1_measured_rad,theta1_desired_rad,"
    ));
    assert!(header.contains("force_lift_N,pressure_a_lift_Pa,pressure_b_lift_Pa,valve_lift,spool_lift"));
    assert!(header.ends_with("tcp_x_m,tcp_y_m,tcp_z_m,tcp_desired_x_m,tcp_desired_y_m,tcp_desired_z_m"));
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

/// Item 2's step-size study on the closed loop: the published Cartesian demo under VDC (10 s)
/// at plant steps of 1 and 0.5 ms. Halving the step changes the TCP error RMS by 1.8e-7
/// relative (over 30 s, `vdcgen simulate --plant-step`: 1.3e-5 Cartesian, 1.7e-5 joint, and
/// 1.0e-5, 5.7e-6 for the next halvings, where the lift's pa reaches the supply clamp): far
/// below the 1 %, so the default plant step is the sample time, 1 ms. Checked < 1e-3.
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
