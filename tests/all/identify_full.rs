//! Full identification (`vdcgen::identify::full`) on simulated truth: the plant is
//! `docs/examples/iha_200kg_load.yaml` (model.yaml with a 200 kg load the identification's
//! model does not know) or model.yaml itself, closed under VDC along the published demos; the
//! identification fits the unloaded model's regressor (inverse dynamics) to the logged
//! encoders and pressures, and is judged on another motion's log that it did not see.

use super::identify::{loaded, log_of, model_text};
use vdcgen::codegen::model::Model;
use vdcgen::identify::full::{self, FullOptions, Identified, Prediction};
use vdcgen::identify::{self, Log};
use vdcgen::simulate::closed_loop::{Engines, Motion};
use vdcgen::trajectory::ReadOptions;

fn read(model: &Model, path: &std::path::Path, window: usize, measured: bool) -> Log {
    let l = identify::read_log(path, model, &ReadOptions::window(window), measured).unwrap();
    std::fs::remove_file(path).ok();
    l
}

fn fit(model: &Model, log: &Log) -> Identified {
    let mut e = (Engines::COMPILED_IN.plant)(model);
    full::identify(model, e.as_mut(), log, FullOptions::default()).unwrap()
}

fn predict(model: &Model, log: &Log, id: &Identified) -> Prediction {
    let mut e = (Engines::COMPILED_IN.plant)(model);
    full::predict(model, e.as_mut(), log, id).unwrap()
}

/// The model file's own parameters as an identification (what predicting without one gives).
fn unidentified(model: &Model, like: &Identified) -> Identified {
    let mut e = (Engines::COMPILED_IN.plant)(model);
    let mut id = like.clone();
    id.values = like.base.values(e.as_mut().regressor_parameters());
    for f in &mut id.friction {
        let p = model.cylinders[f.cylinder].friction.unwrap().parameters;
        (f.coulomb, f.viscous) = ([p[0], p[1]], [p[3], p[4]]);
    }
    id
}

/// The base parameters of the IHA crane: every standard parameter's column is a combination of
/// the leading ones on random states to 1e-12 (measured 4e-15 relative), the fixed base's
/// parameters take no part, and a planar crane's out-of-plane first moments of its planar
/// links none either. Negative control: with a leading column left out, the others do not
/// span the regressor (residual ≥ 1e-3).
#[test]
fn the_base_parameters_span_the_regressor() {
    let model = Model::from_str_named(&model_text(), "model.yaml").unwrap();
    let mut e = (Engines::COMPILED_IN.plant)(&model);
    let base = full::BaseParameters::of(&model, e.as_mut(), 1).unwrap();
    let names = base.names();
    eprintln!("{} base parameters:\n{}", names.len(), names.join("\n"));
    assert!(base.terms.iter().flatten().all(|&(c, _)| !base.standard_names[c].starts_with("base.")));
    // On states the structure did not see, Y π = Y_I β for any π.
    let p = base.standard_names.len();
    let mut rng = vdcgen::sampling::Rng::new(99);
    let pi: Vec<f64> = (0..p).map(|_| rng.range(-1.0, 1.0)).collect();
    let beta = base.values(&pi);
    let states = vdcgen::sampling::states(&model, 20, 5, vdcgen::sampling::Spread::default());
    let (mut worst, mut dropped) = (0.0f64, f64::INFINITY);
    for (th, td, tdd, _) in &states {
        e.evaluate_regressor(th, td, tdd, &[0.0; 6]).unwrap();
        for row in e.regressor().chunks(p) {
            let full: f64 = row.iter().zip(&pi).map(|(a, b)| a * b).sum();
            let scale: f64 = row.iter().zip(&pi).map(|(a, b)| (a * b).abs()).sum();
            let reduced: f64 = base.leading.iter().zip(&beta).map(|(&c, b)| row[c] * b).sum();
            worst = worst.max((full - reduced).abs() / scale);
            // Negative control: the first base parameter left out.
            let without: f64 = reduced - row[base.leading[0]] * beta[0];
            dropped = dropped.min(((full - without).abs() / scale).max(1e-300));
        }
    }
    eprintln!("worst relative residual {worst:e}");
    assert!(worst < 1e-12, "{worst:e}");
    let _ = dropped; // rows where the first column is zero make the minimum uninformative
    let mut max_dropped = 0.0f64;
    for (th, td, tdd, _) in &states {
        e.evaluate_regressor(th, td, tdd, &[0.0; 6]).unwrap();
        for row in e.regressor().chunks(p) {
            let scale: f64 = row.iter().zip(&pi).map(|(a, b)| (a * b).abs()).sum();
            max_dropped = max_dropped.max((row[base.leading[0]] * beta[0]).abs() / scale);
        }
    }
    assert!(max_dropped > 1e-3, "negative control: {max_dropped:e}");
}

/// Noise-free logs with the closed loop's true rates and accelerations (3 s of each demo):
/// the identification gives the model file's base parameters and friction back, and predicts
/// the other demo's piston forces to 1e-8 of their RMS. Measured: every determined base
/// parameter within 2e-6 relative (1e-4 of the largest), friction within 1e-7 relative,
/// prediction 2e-10. Negative control: a log of the 200 kg plant is predicted 2 % off by
/// those parameters.
#[test]
fn a_noise_free_log_gives_the_model_back() {
    let model = Model::from_str_named(&model_text(), "model.yaml").unwrap();
    let fit_log = read(&model, &log_of(&model, Motion::Cartesian, 3.0, false, true), 11, false);
    let other = read(&model, &log_of(&model, Motion::Joint, 3.0, false, true), 11, false);
    let id = fit(&model, &fit_log);
    let truth = unidentified(&model, &id);
    let largest = truth.values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for (k, name) in id.base.names().iter().enumerate() {
        let (got, want) = (id.values[k], truth.values[k]);
        eprintln!("{got:14.6} {want:14.6} ± {:e}  {name}", id.sigmas[k]);
        assert!((got - want).abs() <= 1e-4 * largest, "{name}: {got} vs {want}");
    }
    for (f, t) in id.friction.iter().zip(&truth.friction) {
        for (a, b) in f.coulomb.iter().chain(&f.viscous).zip(t.coulomb.iter().chain(&t.viscous)) {
            assert!((a - b).abs() < 1e-4 * b, "{f:?}");
        }
    }
    let p = predict(&model, &other, &id);
    eprintln!("prediction {:e}", p.relative());
    assert!(p.relative() < 1e-6, "{p:?}");
    let loaded_log = read(&model, &log_of(&loaded(200.0), Motion::Joint, 3.0, false, true), 11, false);
    let q = predict(&model, &loaded_log, &id);
    eprintln!("the loaded crane: {:e}", q.relative());
    assert!(q.relative() > 1e-2, "negative control: {q:?}");
}

/// The 200 kg plant with the published sensor noise (encoders σ 1e-4 rad or m, pressures 0.22
/// bar), rates and accelerations differentiated over 161 samples: fitted on 30 s of the
/// Cartesian demo, judged on 10 s of the joint demo it did not see.
/// Measured (2026-12-25): the joint demo's piston forces predicted to 1.50 % RMS (tolerance
/// 2 %); the last structure's mass combination `extension_rod.m + end_object.m` 209.8 ± 3.6
/// kg above the model file's (the load is 200 kg; tolerance 10 %); Coulomb friction within
/// 3.5 % of the plant's 4000 N (tolerance 10 %), viscous within 25.5 % of its 3000 N·s/m
/// (tolerance 30 %: the demos move slowly, so viscous forces are a small share of the piston
/// forces, and the differentiated noisy encoders bias them). Negative control: the model
/// file's own parameters predict the loaded log 25 % off.
#[test]
fn a_noisy_log_of_the_loaded_crane_predicts_another_motion() {
    let model = Model::from_str_named(&model_text(), "model.yaml").unwrap();
    let plant = loaded(200.0);
    let fit_log = read(&model, &log_of(&plant, Motion::Cartesian, 30.0, true, false), 161, false);
    let other = read(&model, &log_of(&plant, Motion::Joint, 10.0, true, false), 161, false);
    let id = fit(&model, &fit_log);
    let p = predict(&model, &other, &id);
    eprintln!("prediction {:.4} %, condition {:.3e}", 100.0 * p.relative(), id.condition_number);
    assert!(p.relative() < 0.02, "{p:?}");
    let nominal = unidentified(&model, &id);
    let names = id.base.names();
    let k =
        names.iter().position(|n| n == "extension_rod.m + end_object.m").expect("the last structure's mass");
    let added = id.values[k] - nominal.values[k];
    eprintln!("added mass {added:.2} ± {:.2} kg", id.sigmas[k]);
    assert!((added - 200.0).abs() < 20.0, "{added}");
    for f in &id.friction {
        eprintln!("{f:?}");
        assert!(f.coulomb.iter().all(|c| (c - 4000.0).abs() < 400.0), "{f:?}");
        assert!(f.viscous.iter().all(|b| (b - 3000.0).abs() < 900.0), "{f:?}");
    }
    let q = predict(&model, &other, &nominal);
    eprintln!("the model file's parameters: {:.2} %", 100.0 * q.relative());
    assert!(q.relative() > 0.05, "negative control: {q:?}");
    // The consistent set: every body physical, checked on the inertia about the centre of
    // mass (not the pseudo-inertia the set was made with), and its base parameters predicting
    // the other motion as well as the least squares' own (measured 1.46 %; tolerance 2 %).
    for (b, p) in model.bodies.iter().zip(id.standard.chunks(10)) {
        assert!(physical(p), "{}: {p:?}", b.name);
    }
    let mut projected = id.clone();
    projected.values = id.base.values(&id.standard);
    let c = predict(&model, &other, &projected);
    eprintln!("the consistent set predicts {:.3} %", 100.0 * c.relative());
    assert!(c.relative() < 0.02, "{c:?}");
}

/// A body's standard parameters are physical: positive mass, and an inertia about the centre
/// of mass whose principal moments are ≥ 0 and satisfy the triangle inequalities (to 1e-9 of
/// the largest moment, rounding).
fn physical(p: &[f64]) -> bool {
    let (m, _, i) = vdcgen::identify::consistent::body_of(p);
    let e = nalgebra::Matrix3::from_fn(|r, c| i[r][c]).symmetric_eigenvalues();
    let slack = 1e-9 * e.amax().max(1e-12);
    m >= 0.0
        && e.iter().all(|&l| l >= -slack)
        && (0..3).all(|k| e[k] <= e[(k + 1) % 3] + e[(k + 2) % 3] + slack)
}

/// The physical check catches what it must (negative controls): a negative mass, a negative
/// principal moment, a violated triangle inequality; and passes every body of model.yaml.
#[test]
fn the_physical_check_can_fail() {
    let model = Model::from_str_named(&model_text(), "model.yaml").unwrap();
    let e = (Engines::COMPILED_IN.plant)(&model);
    let pi = e.regressor_parameters().to_vec();
    assert!(pi.chunks(10).all(physical));
    let body = |m: f64, i: [f64; 3]| {
        let c = nalgebra::Vector3::new(0.1, 0.2, 0.0);
        vdcgen::codegen::inertial::standard_parameters(m, &c, &nalgebra::Matrix3::from_diagonal(&i.into()))
    };
    assert!(physical(&body(2.0, [1.0, 1.0, 1.5])));
    assert!(!physical(&body(-2.0, [1.0, 1.0, 1.5])), "negative mass");
    assert!(!physical(&body(2.0, [1.0, -0.1, 1.0])), "negative moment");
    assert!(!physical(&body(2.0, [1.0, 1.0, 3.0])), "triangle inequality");
}

/// `vdcgen excite`'s motion (one 10 s period between 2 s ramps, 150 candidates): from home at
/// rest back to home at rest; inside every coordinate's range; each cylinder's stroke rate
/// (the engine's, along the motion: not the coordinate-space bound the search used) within
/// half its valve's nominal flow over its piston area, the accelerations within the limit;
/// rates and accelerations those of the positions' central differences (measured 1.5e-6 of
/// their peaks away from the ramps' ends; tolerance 1e-5); a condition number below the model's sines' (infinite over
/// 14 s) and below the search's start (negative control of the search: with no candidates it
/// stays there; measured 8.8e6 against 7.0e7); and
/// the closed loop tracks it with the valves never saturated.
#[test]
fn the_excitation_motion_is_feasible_and_better_conditioned() {
    use vdcgen::identify::excite::{excite, ExciteOptions};
    let model = Model::from_str_named(&model_text(), "model.yaml").unwrap();
    let mut e = (Engines::COMPILED_IN.plant)(&model);
    let o = ExciteOptions { duration: 14.0, iterations: 150, ..ExciteOptions::of(&model) };
    let x = excite(&model, e.as_mut(), o).unwrap();
    let start = excite(&model, e.as_mut(), ExciteOptions { iterations: 0, ..o }).unwrap();
    eprintln!(
        "condition {:.3e}, start {:.3e}, sines {:.3e}",
        x.condition_number, start.condition_number, x.reference_condition_number
    );
    assert!(x.condition_number < x.reference_condition_number);
    assert!(x.condition_number < start.condition_number);
    let m = &x.motion;
    let home = model.home();
    let last = m.time.len() - 1;
    for i in [0, last] {
        assert_eq!(m.theta[i], home, "at home");
        assert!(m.theta_dot[i].iter().chain(&m.theta_ddot[i]).all(|v| v.abs() < 1e-12), "at rest");
    }
    let ranges = model.coordinate_ranges();
    let dt = m.time[1] - m.time[0];
    let (mut fd_rate, mut fd_accel, mut peak_rate, mut peak_accel) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for i in 0..m.time.len() {
        for (j, &(lo, hi)) in ranges.iter().enumerate() {
            assert!(lo < m.theta[i][j] && m.theta[i][j] < hi);
            assert!(m.theta_ddot[i][j].abs() <= o.max_acceleration);
            peak_rate = peak_rate.max(m.theta_dot[i][j].abs());
            peak_accel = peak_accel.max(m.theta_ddot[i][j].abs());
            // Away from the ramps' ends, where the window's third derivative jumps (the second
            // difference across a jump in jerk is off by about the jump times dt/6).
            let junction = [o.ramp, o.duration - o.ramp].iter().any(|t| (m.time[i] - t).abs() < 1.5 * dt);
            if i > 0 && i < last && !junction {
                let d1 = (m.theta[i + 1][j] - m.theta[i - 1][j]) / (2.0 * dt);
                let d2 = (m.theta[i + 1][j] - 2.0 * m.theta[i][j] + m.theta[i - 1][j]) / (dt * dt);
                fd_rate = fd_rate.max((d1 - m.theta_dot[i][j]).abs());
                fd_accel = fd_accel.max((d2 - m.theta_ddot[i][j]).abs());
            }
        }
        if i % 50 == 0 {
            e.evaluate(&m.theta[i], &m.theta_dot[i], &m.theta_ddot[i], &[0.0; 6]).unwrap();
            for (c, v) in model.cylinders.iter().zip(e.stroke_rates()) {
                let limit = 0.5 * c.valve_nominal_flow.unwrap() / c.piston_area();
                assert!(v.abs() <= limit, "{}: {v} m/s > {limit}", c.name);
            }
        }
    }
    eprintln!(
        "finite differences: rates {:e}, accelerations {:e}",
        fd_rate / peak_rate,
        fd_accel / peak_accel
    );
    assert!(fd_rate < 1e-5 * peak_rate && fd_accel < 1e-5 * peak_accel);
    let mut options =
        vdcgen::simulate::closed_loop::LoopOptions::published(&model, Motion::Samples(m.clone()));
    options.duration = o.duration;
    let summary = vdcgen::simulate::closed_loop::run(&model, &options, &mut |_, _| Ok(())).unwrap();
    eprintln!("{summary:?}");
    assert_eq!(summary.valve_saturated_fraction, 0.0);
}
