//! Load weighing (`vdcgen::identify::weigh`) on simulated truth: the plant is a second model
//! file (`docs/examples/iha_200kg_load.yaml`), model.yaml with a 200 kg load the weighing's
//! model does not know, 10 cm ahead of and 5 cm below the end effector `D22`; the log is the closed loop's along the joint demo. The
//! plant integrates the forward dynamics of the loaded crane and its hydraulics; the weighing
//! runs the unloaded model's inverse dynamics and its wrench map on the logged encoders and
//! pressures: the two share the recursion's code but not its direction, and nothing of the
//! load.

use std::fmt::Write as _;
use vdcgen::codegen::model::Model;
use vdcgen::identify::{self, WeighOptions, Weighed};
use vdcgen::simulate::closed_loop::{self, Engines, LoopOptions, Motion, Uncertainty};
use vdcgen::trajectory::ReadOptions;
use vdcgen_runtime::weigh::{Estimate, WeigherOptions};

const LOAD: (f64, [f64; 2]) = (200.0, [0.10, -0.05]);

// The example plant's generated model functions (vdcgen-test-models compiles the example file).
use vdcgen_test_models::iha_200kg_load;
vdcgen::generated_engine!(LoadedEngine, iha_200kg_load);

/// The plant's engines: the example's generated code for the example itself (its fingerprint
/// decides), the generic evaluator for the negative controls' other loads.
const ENGINES: Engines = Engines {
    plant: |m| match LoadedEngine::for_model(m) {
        Ok(e) => Box::new(e),
        Err(_) => (Engines::COMPILED_IN.plant)(m),
    },
    controller: Engines::COMPILED_IN.controller,
};

pub(super) fn model_text() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/model.yaml")).unwrap()
}

/// The weighing guide's example plant, `docs/examples/iha_200kg_load.yaml`: model.yaml with a
/// 200 kg point load at [`LOAD`]'s centre of mass.
const EXAMPLE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/examples/iha_200kg_load.yaml");

/// The example's lines that are not model.yaml's: its header comment and the load's body.
fn example_parts() -> (String, String, String) {
    let text = std::fs::read_to_string(EXAMPLE).unwrap();
    let header_end = text.find("# vdcgen model:").expect("model.yaml's first line");
    let body_at = text.find("\n  - name: unknown_load").expect("the load's body");
    let body_end = text.find("\nend_effector: D22").expect("model.yaml's end effector");
    (text[..header_end].to_string(), text[body_at..body_end].to_string(), text)
}

/// The example plant with the load's mass `mass`.
pub(super) fn loaded(mass: f64) -> Model {
    let (_, body, text) = example_parts();
    let text = text.replace(&body, &body.replace("mass: 200\n", &format!("mass: {mass}\n")));
    Model::from_str_named(&text, EXAMPLE).unwrap()
}

/// The example is model.yaml and the load: nothing else drifts.
#[test]
fn the_weighing_example_is_model_yaml_with_a_load() {
    let (header, body, text) = example_parts();
    assert_eq!(text.replacen(&header, "", 1).replacen(&body, "", 1), model_text());
    let load = loaded(LOAD.0).bodies.pop().unwrap();
    assert_eq!((load.name.as_str(), load.mass), ("unknown_load", LOAD.0));
    assert_eq!([load.com.x, load.com.y, load.com.z], [LOAD.1[0], LOAD.1[1], 0.0]);
    assert!(
        LoadedEngine::for_model(&loaded(LOAD.0)).is_ok(),
        "the logs' plant runs the example's generated code"
    );
    assert!(LoadedEngine::for_model(&loaded(250.0)).is_err(), "another load is another model");
}

/// `duration` s of the joint demo on `plant` under VDC, written as a log of what a machine's
/// logger records: time, the encoders and the chamber pressures, measured (with the published
/// noise) or true; or, with `all`, the closed loop's whole CSV (true rates and accelerations
/// included).
fn log(plant: &Model, duration: f64, noise: bool, all: bool) -> std::path::PathBuf {
    log_of(plant, Motion::Joint, duration, noise, all)
}

/// [`log`] of another motion.
pub(super) fn log_of(
    plant: &Model,
    motion: Motion,
    duration: f64,
    noise: bool,
    all: bool,
) -> std::path::PathBuf {
    let tag = match motion {
        Motion::Joint => "joint",
        Motion::Cartesian => "cartesian",
        Motion::Samples(_) => "samples",
    };
    let mut o = LoopOptions::published(plant, motion);
    (o.duration, o.noise, o.uncertainty) = (duration, noise, Uncertainty::None);
    let names = closed_loop::columns(plant, noise);
    let mut pick: Vec<(String, usize)> = Vec::new();
    let col = |n: &str| names.iter().position(|c| c == n).unwrap_or_else(|| panic!("no column {n}"));
    if all {
        pick = names.iter().enumerate().map(|(i, n)| (n.clone(), i)).collect();
    } else {
        let m = if noise { "_measured" } else { "" };
        pick.push(("t".into(), 0));
        for (c, u) in [("theta1", "rad"), ("theta2", "rad"), ("x3", "m")] {
            pick.push((c.into(), col(&format!("{c}{m}_{u}"))));
        }
        for c in &plant.cylinders {
            for side in ["a", "b"] {
                pick.push((
                    format!("pressure_{side}_{}_Pa", c.name),
                    col(&format!("pressure_{side}{m}_{}_Pa", c.name)),
                ));
            }
        }
    }
    let mut text = pick.iter().map(|(n, _)| n.as_str()).collect::<Vec<_>>().join(",") + "\n";
    closed_loop::run_with(plant, &o, ENGINES, &mut |row, _| {
        let fields: Vec<String> = pick.iter().map(|(_, i)| format!("{}", row[*i])).collect();
        writeln!(text, "{}", fields.join(",")).unwrap();
        Ok(())
    })
    .unwrap();
    let path = std::env::temp_dir().join(format!(
        "vdcgen-identify-{}-{}-{noise}-{all}-{duration}-{tag}.csv",
        std::process::id(),
        plant.bodies.last().map_or(0.0, |b| b.mass)
    ));
    std::fs::write(&path, text).unwrap();
    path
}

fn weigh(model: &Model, path: &std::path::Path, window: usize) -> Weighed {
    let l = identify::read_log(path, model, &ReadOptions::window(window), false).unwrap();
    // model.yaml's generated code, or the generic evaluator for another model.
    let mut e = (Engines::COMPILED_IN.plant)(model);
    identify::weigh(model, e.as_mut(), &l, WeighOptions::default()).unwrap()
}

/// 3 s of a noise-free log with the closed loop's true rates and accelerations (`vdcgen simulate
/// -o`'s CSV as it is): the weighing gives the load back to 1.0e-7 of its mass and 2.3e-6 m of
/// its centre of mass (measured; what is left is the friction states' integration, per sample
/// here and within the plant's step there). Tolerances 1e-6 and 1e-5 m.
#[test]
fn weighing_a_noise_free_log_gives_the_load_back() {
    let model = Model::from_str_named(&model_text(), "model.yaml").unwrap();
    let path = log(&loaded(LOAD.0), 3.0, false, true);
    let w = weigh(&model, &path, 11);
    std::fs::remove_file(&path).ok();
    eprintln!("{w:?}");
    assert!((w.mass - LOAD.0).abs() < 1e-6 * LOAD.0, "{w:?}");
    for k in 0..2 {
        assert!((w.com[k] - LOAD.1[k]).abs() < 1e-5, "{w:?}");
    }
    assert!(w.com[2].is_nan(), "a planar crane's load across its plane is not felt: {w:?}");
}

/// 30 s of the joint demo with the published sensor noise (encoders σ 1e-4 rad or m, pressures
/// 0.22 bar), rates and accelerations differentiated over 161 samples: the mass within 1 % of
/// the truth and within 2σ, the centre of mass within 2σ. Measured: 200.15 ± 0.26 kg, x 94.1 ±
/// 10.2 mm, y −48.4 ± 17.3 mm. Negative controls: the lift cylinder's bore 1 % larger in the
/// weighing's model (245.5 kg), and 5 s of a 250 kg load (245.9 ± 1.9 kg), each miss the 200 kg by more than 1 % and 2σ.
#[test]
fn weighing_a_noisy_log_finds_the_load_within_its_sigma() {
    let text = model_text();
    let model = Model::from_str_named(&text, "model.yaml").unwrap();
    let path = log(&loaded(LOAD.0), 30.0, true, false);
    let w = weigh(&model, &path, 161);
    eprintln!("{w:?}");
    let good = |w: &Weighed| (w.mass - LOAD.0).abs() < (0.01 * LOAD.0).min(2.0 * w.mass_sigma);
    assert!(good(&w), "{w:?}");
    for k in 0..2 {
        assert!((w.com[k] - LOAD.1[k]).abs() < 2.0 * w.com_sigma[k], "{w:?}");
    }
    // (a) A wrong cylinder area.
    let (bore, wider) = ("    bore: 0.080                      # piston diameter", "    bore: 0.0808");
    assert_eq!(text.matches(bore).count(), 1, "model.yaml's lift bore");
    let wrong = Model::from_str_named(&text.replacen(bore, wider, 1), "wider.yaml").unwrap();
    let a = weigh(&wrong, &path, 161);
    eprintln!("wrong area: {a:?}");
    assert!(!good(&a), "negative control (a): {a:?}");
    std::fs::remove_file(&path).ok();
    // (b) A log of another load.
    let other = log(&loaded(250.0), 5.0, true, false);
    let b = weigh(&model, &other, 161);
    std::fs::remove_file(&other).ok();
    eprintln!("another load: {b:?}");
    assert!(!good(&b), "negative control (b): {b:?}");
}

fn weigh_online(model: &Model, path: &std::path::Path, window: usize) -> Vec<(f64, Estimate)> {
    // The log's columns are the sensors' (`log_of` writes the measured values under the plain names).
    let l = identify::read_log(path, model, &ReadOptions::window(window), false).unwrap();
    let mut e = (Engines::COMPILED_IN.plant)(model);
    identify::weigh_online(model, e.as_mut(), &l, WeighOptions::default(), WeigherOptions::default()).unwrap()
}

/// The online weigher (`vdcgen_runtime::weigh::Weigher`, default options: 10 s memory) along
/// 30 s of the Cartesian demo with the published sensor noise, read as the sensors saw it (the
/// encoders differentiated over 161 samples): from 5 s of motion on within 2 % of the load and
/// its ±2σ band holding the truth, mass and centre of mass. Measured (2026-12-25): 200.10 ±
/// 1.41 kg at 30 s, centre of mass (94.7 ± 29.3, −45.8 ± 24.5) mm; the σ is a few times the
/// error seen (the correlation count 250 is a cautious one). At the end it is 0.08 kg from the
/// batch weighing of the same log (200.18 ± 0.18 kg), which weighs every sample alike where the
/// weigher forgets: 0.5 kg
/// allowed. Negative controls: the lift bore 1 % larger in the weigher's model (240.3 ± 2.1 kg),
/// and 10 s of a 250 kg load (250.3 ± 2.2 kg), each leave the band.
#[test]
fn the_online_weigher_finds_the_load_as_the_crane_moves() {
    let text = model_text();
    let model = Model::from_str_named(&text, "model.yaml").unwrap();
    let path = log_of(&loaded(LOAD.0), Motion::Cartesian, 30.0, true, false);
    let online = weigh_online(&model, &path, 161);
    let inside = |e: &Estimate| (e.mass - LOAD.0).abs() < (0.02 * LOAD.0).min(2.0 * e.mass_sigma);
    let after = |series: &[(f64, Estimate)], t0: f64| series.iter().filter(|(t, _)| *t >= t0).count();
    assert!(after(&online, 5.0) > 20_000, "the log is 30 s at 1 kHz");
    for (t, e) in online.iter().filter(|(t, _)| *t >= 5.0) {
        assert!(inside(e), "t = {t} s: {e:?}");
        for k in 0..2 {
            assert!((e.com[k] - LOAD.1[k]).abs() < 2.0 * e.com_sigma[k], "t = {t} s: {e:?}");
        }
        assert!(e.com[2].is_nan(), "a planar crane does not feel the load across its plane: {e:?}");
    }
    let end = online.last().unwrap().1;
    let l = identify::read_log(&path, &model, &ReadOptions::window(161), false).unwrap();
    let mut eng = (Engines::COMPILED_IN.plant)(&model);
    let batch = identify::weigh(&model, eng.as_mut(), &l, WeighOptions::default()).unwrap();
    eprintln!("online at the end {end:?}\nbatch {batch:?}");
    assert!((end.mass - batch.mass).abs() < 0.5, "{end:?} against {batch:?}");
    // (a) A wrong cylinder area in the weigher's model.
    let (bore, wider) = ("    bore: 0.080                      # piston diameter", "    bore: 0.0808");
    let wrong = Model::from_str_named(&text.replacen(bore, wider, 1), "wider.yaml").unwrap();
    let a = weigh_online(&wrong, &path, 161).last().unwrap().1;
    std::fs::remove_file(&path).ok();
    eprintln!("wrong area: {a:?}");
    assert!(!inside(&a), "negative control (a): {a:?}");
    // (b) A log of another load.
    let other = log_of(&loaded(250.0), Motion::Cartesian, 10.0, true, false);
    let b = weigh_online(&model, &other, 161).last().unwrap().1;
    std::fs::remove_file(&other).ok();
    eprintln!("another load: {b:?}");
    assert!(!inside(&b), "negative control (b): {b:?}");
}

/// `vdcgen identify --weigh -o identified.yaml --plot weigh.png` on 3 s of the noise-free log:
/// the written file is model.yaml's text with one body added (nothing else changed, comments
/// kept), every other command takes it, its forces along the log are the truth model's
/// (measured: 5.8e-8 of the largest force, 89.8 kN; 3e-7 allowed) where model.yaml's miss by the
/// load's (the negative control: 0.26), and weighing the same log against it finds no load left
/// (measured 5.5e-4 ± 1.3e-3 kg; 2e-3 kg allowed).
#[test]
fn the_identified_model_file_carries_the_weighed_load() {
    use vdcgen::engine::{Engine, GenericEngine};
    let dir = std::env::temp_dir().join(format!("vdcgen-identified-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = log(&loaded(LOAD.0), 3.0, false, true);
    let (out, png) = (dir.join("identified.yaml"), dir.join("weigh.png"));
    let run = |args: &[&str]| {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_vdcgen"))
            .args(args)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .unwrap();
        assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    let (o, p, l) = (out.to_str().unwrap(), png.to_str().unwrap(), path.to_str().unwrap());
    run(&[
        "identify",
        "--model",
        "model.yaml",
        "--log",
        l,
        "--weigh",
        "--smooth",
        "11",
        "-o",
        o,
        "--plot",
        p,
    ]);
    assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"), "the plot is a PNG");
    // model.yaml's text as it was, and the payload's block after its last body.
    let text = std::fs::read_to_string(&out).unwrap();
    let original = model_text();
    let start = text.find("\n\n  # weighed by").expect("the payload's block") + 1;
    let last = "    inertia: [[0, 0, 0], [0, 0, 0], [0, 0, 0]]\n";
    let end = start + text[start..].find(last).expect("the payload's inertia") + last.len();
    eprintln!("the payload's block:\n{}", &text[start..end]);
    assert!(text[start..end].contains("- name: weighed_payload\n    frame: D22\n"));
    assert_eq!(format!("{}{}", &text[..start], &text[end..]), original, "the rest of the file kept");
    for args in [
        vec!["check", "--model", o],
        vec!["eval", "--model", o, "--theta", "0.7853981633974483,-1.5707963267948966,0.5"],
        vec!["simulate", "--model", o, "--duration", "0.05", "-o", dir.join("s.csv").to_str().unwrap()],
    ] {
        run(&args);
    }
    let identified = Model::from_path(&out).unwrap();
    let unloaded = Model::from_str_named(&original, "model.yaml").unwrap();
    let log_read = identify::read_log(&path, &unloaded, &ReadOptions::window(11), false).unwrap();
    let m = &log_read.motion;
    let forces = |model: &Model| -> Vec<f64> {
        let mut e = GenericEngine::new(model.clone());
        let mut out = Vec::new();
        for i in (0..m.time.len()).step_by(50) {
            e.evaluate_forces(&m.theta[i], &m.theta_dot[i], &m.theta_ddot[i], &[0.0; 6]).unwrap();
            out.extend_from_slice(e.actuator_forces());
        }
        out
    };
    let truth = forces(&loaded(LOAD.0));
    let largest = truth.iter().fold(0.0f64, |a, f| a.max(f.abs()));
    let gap = |model: &Model| {
        forces(model).iter().zip(&truth).fold(0.0f64, |a, (f, t)| a.max((f - t).abs())) / largest
    };
    let (ours, none) = (gap(&identified), gap(&unloaded));
    eprintln!("forces against the truth: identified {ours:.2e}, model.yaml {none:.2e} of {largest:.0} N");
    assert!(ours < 3e-7, "{ours:e}");
    assert!(none > 1e-3, "negative control: {none:e}");
    let again = weigh(&identified, &path, 11);
    eprintln!("weighed again: {again:?}");
    assert!(again.mass.abs() < 2e-3, "{again:?}");
    std::fs::remove_file(&path).ok();
    std::fs::remove_dir_all(&dir).ok();
}

/// The generated crate's `Weigher` (the model's functions called directly, `END_EFFECTOR`,
/// `GRAVITY`) gives what the runtime's estimator gives on the rows the weighing builds through
/// the `Engine` trait, along 3 s of the loaded crane's log: the same numbers to 1e-9 kg
/// (measured: equal to the bit). The actuators are the log's piston forces with their friction
/// (233 kg, not the load: the point here is the plumbing, the physics is the tests above).
/// Negative control: the same rows with the actuators 1 % off give another mass (242 kg).
#[test]
fn the_generated_weigher_is_the_runtime_weigher_on_the_model_functions() {
    use vdcgen::engine::{Engine, GeneratedEngine};
    use vdcgen::generated as g;
    use vdcgen_runtime::weigh::Weigher;
    let model = Model::from_str_named(&model_text(), "model.yaml").unwrap();
    let path = log(&loaded(LOAD.0), 3.0, false, true);
    let l = identify::read_log(&path, &model, &ReadOptions::window(11), false).unwrap();
    std::fs::remove_file(&path).ok();
    let m = &l.motion;
    let mut generated = g::Weigher::new(WeigherOptions::default()).unwrap();
    let mut runtime = Weigher::new(WeigherOptions::default()).unwrap();
    let mut off = Weigher::new(WeigherOptions::default()).unwrap();
    let mut e = GeneratedEngine::new();
    let gravity = [model.gravity.x, model.gravity.y, model.gravity.z];
    for i in 0..m.time.len() {
        let (th, td, tdd) = (&m.theta[i], &m.theta_dot[i], &m.theta_ddot[i]);
        let state = g::State {
            theta: th.as_slice().try_into().unwrap(),
            theta_dot: td.as_slice().try_into().unwrap(),
            theta_ddot: tdd.as_slice().try_into().unwrap(),
            ..Default::default()
        };
        let f: [f64; g::CYLINDERS] = l.actuators[i].as_slice().try_into().unwrap();
        generated.update(&state, &f).unwrap();
        e.evaluate(th, td, tdd, &[0.0; 6]).unwrap();
        let a0 = e.actuator_forces().to_vec();
        let ee = identify::end_effector(&e, model.end_effector.0, gravity);
        let mut b = vec![[0.0; 6]; a0.len()];
        identify::wrench_map(&mut e, th, td, tdd, &a0, &mut b).unwrap();
        let y: Vec<f64> = f.iter().zip(&a0).map(|(f, a)| f - a).collect();
        runtime.update(&ee, &b, &y).unwrap();
        let y_off: Vec<f64> = f.iter().zip(&a0).map(|(f, a)| 1.01 * f - a).collect();
        off.update(&ee, &b, &y_off).unwrap();
    }
    let (a, b, c) = (generated.estimate(), runtime.estimate(), off.estimate());
    eprintln!("generated {a:?}\nruntime {b:?}\noff {c:?}");
    assert!((a.mass - b.mass).abs() < 1e-9 && (a.com[0] - b.com[0]).abs() < 1e-12, "{a:?} against {b:?}");
    assert!((c.mass - b.mass).abs() > 1.0, "negative control: {c:?}");
}
