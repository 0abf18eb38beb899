//! The closed loop: recorded forces against the inverse dynamics, tracking the demo motions,
//! bounded estimates, a run that leaves the domain, halving the step.

use super::*;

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

/// `duration` s of `model`'s joint demo under `controller`, exact parameters, no noise.
fn exact_joint_demo(model: &Model, controller: ControllerKind, duration: f64) -> closed_loop::Summary {
    let mut o = LoopOptions::published(model, Motion::Joint);
    (o.duration, o.controller, o.uncertainty) = (duration, controller, Uncertainty::None);
    closed_loop::run(model, &o, &mut |_, _| Ok(())).unwrap()
}

/// The full excavator (slew drive, twin boom cylinders, the bucket turned through a four-bar
/// linkage) tracks its joint demo under VDC with exact parameters: the controller's
/// bucket-cylinder force comes from the recursion's second loop cut at the output pin, the
/// plant's stroke and passive rates from the linkage's closure, and the two meet only through
/// the simulated hydraulics. The plant's power balance (hydraulic power in against kinetic and
/// potential energy and losses) closes along the run, an account the controller's recursion has
/// no part in.
///
/// Measured over 1.5 s (θs, θ1, θ2, θ3 RMS): 1.8, 12.2, 26.5, 12.8 mrad, no valve saturated,
/// power balance 1.1e-12; the triangle excavator (tests/models/excavator.yaml, the same boom and
/// arm, no slew, no linkage, 500 kg less payload) 10.4, 13.6, 8.0 mrad of θ1–θ3 under the same
/// options. Negative control: with the valves closed the bucket falls away from its demo (398
/// mrad RMS).
#[test]
fn four_bar_excavator_tracks_its_joint_demo() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/models/excavator_full.yaml");
    let model = Model::from_path(path).unwrap();
    let run = |controller| exact_joint_demo(&model, controller, 1.5);
    let index = |name: &str| model.coordinates.iter().position(|c| c.name == name).unwrap();
    let bound = [("theta_s", 2e-3), ("theta1", 15e-3), ("theta2", 32e-3), ("theta3", 16e-3)];
    let vdc = run(ControllerKind::Vdc);
    eprintln!(
        "vdc: rms {:?}, saturated {}, power {:e}",
        vdc.coordinate_error_rms, vdc.valve_saturated_fraction, vdc.power_balance_error
    );
    for (name, b) in bound {
        let e = vdc.coordinate_error_rms[index(name)];
        assert!(e < b, "{name}: {e} ≥ {b}");
    }
    assert_eq!(vdc.valve_saturated_fraction, 0.0);
    assert!(vdc.power_balance_error < 1e-11, "{}", vdc.power_balance_error);
    let none = run(ControllerKind::None);
    eprintln!("valves closed: rms {:?}", none.coordinate_error_rms);
    assert!(none.coordinate_error_rms[index("theta3")] > 10.0 * bound[3].1, "negative control {none:?}");
}

/// The linkage loader crane (the outer boom turned through a four-bar, a telescope on the
/// outer boom) tracks its joint demo under VDC with exact parameters; its power balance closes.
///
/// Measured over 1.5 s (RMS): θ1 1.44 mrad, θ2 0.91 mrad, x3 0.22 mm, no valve saturated,
/// power balance 4.8e-15. Negative control: with the valves closed the crane falls away from
/// its demo (θ2 62.7 mrad RMS).
#[test]
fn linkage_crane_tracks_its_joint_demo() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/models/linkage_crane.yaml");
    let model = Model::from_path(path).unwrap();
    let run = |controller| exact_joint_demo(&model, controller, 1.5);
    let bound = [1.8e-3, 1.2e-3, 0.3e-3];
    let vdc = run(ControllerKind::Vdc);
    eprintln!(
        "vdc: rms {:?}, saturated {}, power {:e}",
        vdc.coordinate_error_rms, vdc.valve_saturated_fraction, vdc.power_balance_error
    );
    for (j, (e, b)) in vdc.coordinate_error_rms.iter().zip(bound).enumerate() {
        assert!(*e < b, "coordinate {j}: {e} ≥ {b}");
    }
    assert_eq!(vdc.valve_saturated_fraction, 0.0);
    assert!(vdc.power_balance_error < 5e-14, "{}", vdc.power_balance_error);
    let none = run(ControllerKind::None);
    eprintln!("valves closed: rms {:?}", none.coordinate_error_rms);
    assert!(none.coordinate_error_rms[1] > 10.0 * bound[1], "negative control {none:?}");
}
