//! `vdcgen::simulate::sweep` and `vdcgen sweep` against what they stand for:
//!
//! - a run of a sweep is the closed loop built without the sweep's code: `closed_loop::run_plant`
//!   on options written out here and, for a payload, on a plant parsed from model.yaml's text
//!   with the payload's body appended (not `Model::with_point_mass`); and through the program,
//!   `vdcgen simulate --json` with the same flags gives the CSV row's numbers bit for bit;
//! - the payload is in the plant only: the plant's static cylinder forces at rest grow by the
//!   payload's weight mapped through the independent world formulation's Jacobian, while the
//!   controller's estimates start where they start without it;
//! - the uncertainty factor: 1 is `published`, 0 is `none`, 0.5 neither;
//! - a run that fails is a row with its error, the exit code says so; `--jobs 1` and `--jobs 2`
//!   write the same bytes; a random sample is the same for the same seed, in its ranges;
//! - a bad sweep file is an error naming the file and the field.

use crate::common::inertia::{actuator_jacobian, bias};
use std::path::{Path, PathBuf};
use std::process::Command;
use vdcgen::codegen::model::Model;
use vdcgen::simulate::closed_loop::{self, Engines, LoopOptions, Motion, Summary, Uncertainty};
use vdcgen::simulate::sweep::{Sweep, Value};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn model() -> Model {
    Model::from_path(Path::new(ROOT).join("model.yaml")).unwrap()
}

/// model.yaml's text with a point mass of `mass` kg at the end effector's origin appended to
/// its bodies, as a user would write it.
fn loaded(mass: f64) -> Model {
    let text = std::fs::read_to_string(Path::new(ROOT).join("model.yaml")).unwrap();
    let body = format!(
        "  - name: payload\n    frame: D22\n    mass: {mass:?}\n    com: [0, 0, 0]\n    \
         inertia: [[0, 0, 0], [0, 0, 0], [0, 0, 0]]\n\nend_effector: D22"
    );
    let text = text.replacen("\nend_effector: D22", &format!("\n{body}"), 1);
    assert_ne!(text.len(), 0);
    Model::from_str_named(&text, "model.yaml + payload").unwrap()
}

fn sweep(text: &str, model: &Model) -> Sweep {
    Sweep::from_str_named(text, "test.yaml", Path::new(ROOT), model).unwrap()
}

/// Every number of two summaries, bit for bit, but the real-time factor.
fn same(a: &Summary, b: &Summary) -> bool {
    let bits = |s: &Summary| {
        let mut v = vec![
            s.tcp_error_rms_mm,
            s.tcp_error_max_mm,
            s.valve_saturated_fraction,
            s.power_balance_error,
            s.duration,
        ];
        v.extend(&s.coordinate_error_rms);
        v.extend(&s.coordinate_error_max);
        (v.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), s.ticks, s.estimates_within_bounds)
    };
    bits(a) == bits(b)
}

fn rows(s: &Sweep, model: &Model, jobs: usize) -> Vec<vdcgen::simulate::sweep::Row> {
    let mut out = Vec::new();
    s.run(model, jobs, &mut |r| {
        out.push(r);
        Ok(())
    })
    .unwrap();
    out
}

/// Each run of a grid over the payload and the seed (noise on, joint motion, 0.3 s) is the
/// closed loop run directly, bit for bit; a payload's plant is the one parsed from text.
#[test]
fn a_run_is_the_closed_loop_with_its_settings() {
    let m = model();
    let s = sweep(
        "motion: joint\nduration: 0.3\nnoise: true\ngrid:\n  payload_kg: [0, 120]\n  seed: [5, 6]\n",
        &m,
    );
    let got = rows(&s, &m, 2);
    assert_eq!(got.len(), 4);
    for (i, r) in got.iter().enumerate() {
        assert_eq!(r.index, i);
        let (mass, seed) = ([0.0, 120.0][i / 2], [5, 6][i % 2]);
        assert_eq!(r.values, vec![Value::Number(mass), Value::Integer(seed)]);
        let mut o = LoopOptions::published(&m, Motion::Joint);
        (o.duration, o.noise, o.seed) = (0.3, true, seed);
        let plant = if mass > 0.0 { loaded(mass) } else { m.clone() };
        let direct =
            closed_loop::run_plant(&m, &plant, &o, Engines::COMPILED_IN, &mut |_, _| Ok(())).unwrap();
        assert!(same(r.outcome.as_ref().unwrap(), &direct), "run {i}");
    }
    // Negative control: the comparison tells runs apart (another seed, another payload).
    let [a, b, c, _] = &got[..] else { unreachable!() };
    assert!(!same(a.outcome.as_ref().unwrap(), b.outcome.as_ref().unwrap()));
    assert!(!same(a.outcome.as_ref().unwrap(), c.outcome.as_ref().unwrap()));
}

/// The payload is the plant's: at rest at home (the first tick) the cylinders hold it, their
/// forces grown by `F` with `Jᵀ F = Δh`, `Δh` the payload's generalized gravity, both from the
/// independent world formulation; the controller's mass estimates start as without it.
#[test]
fn the_payload_is_in_the_plant_only() {
    let m = model();
    let first_row = |mass: f64| {
        let mut s = closed_loop::Settings::new(Motion::Joint);
        (s.duration, s.payload_kg) = (Some(0.01), mass);
        let p = s.prepare(&m).unwrap();
        let mut first = Vec::new();
        closed_loop::run_plant(&p.model, &p.plant, &p.options, Engines::COMPILED_IN, &mut |row, _| {
            if first.is_empty() {
                first = row.to_vec();
            }
            Ok(())
        })
        .unwrap();
        first
    };
    let cols = closed_loop::columns(&m, false);
    let col = |name: &str| cols.iter().position(|c| c == name).unwrap();
    let (bare, heavy) = (first_row(0.0), first_row(300.0));
    let home = m.home();
    let zeros = vec![0.0; home.len()];
    let dh: Vec<f64> = {
        let (a, b) = (
            bias(&loaded(300.0), &home, &zeros, &[0.0; 6]).unwrap(),
            bias(&m, &home, &zeros, &[0.0; 6]).unwrap(),
        );
        a.iter().zip(&b).map(|(x, y)| x - y).collect()
    };
    let j = actuator_jacobian(&m, &home).unwrap();
    let jt = nalgebra::Matrix3::from_fn(|r, c| j[c][r]);
    let expected = jt.lu().solve(&nalgebra::Vector3::from_column_slice(&dh)).unwrap();
    let mut worst: f64 = 0.0;
    for (i, cyl) in m.cylinders.iter().enumerate() {
        let c = col(&format!("force_{}_N", cyl.name));
        let grown = heavy[c] - bare[c];
        worst = worst.max((grown - expected[i]).abs() / expected.norm());
        // Negative control: 10 % more payload is far outside the agreement.
        assert!(
            (grown - 1.1 * expected[i]).abs() > 0.05 * expected[i].abs().max(1.0) || expected[i].abs() < 1.0
        );
    }
    // Measured 2026-12-25: 4.3e-15 of |F| (rounding: both sides are exact statics).
    assert!(worst < 1e-12, "relative disagreement {worst:e}, expected {expected:?}");
    assert!(expected.norm() > 1e3, "300 kg must take kN: {expected:?}");
    // The controller's side is model.yaml's: its model and configuration untouched, the
    // plant's one body more (the negative control: the plant did change).
    let mut s = closed_loop::Settings::new(Motion::Joint);
    s.payload_kg = 300.0;
    let p = s.prepare(&m).unwrap();
    assert_eq!(p.model, m);
    assert_eq!(
        closed_loop::controller_spec(&p.model, &p.options),
        closed_loop::controller_spec(&m, &p.options)
    );
    assert_eq!(p.plant.bodies.len(), m.bodies.len() + 1);
    assert_ne!(
        p.plant.fingerprint, m.fingerprint,
        "no generated code of model.yaml may run the loaded plant"
    );
    assert!(!cols.iter().any(|c| c.contains("payload")), "the controller has no payload body");
}

/// `uncertainty: 1` is `published`, `0` is `none` (friction compensation on), `0.5` neither.
#[test]
fn the_uncertainty_factor_scales_between_none_and_published() {
    let m = model();
    let s = sweep("motion: joint\nduration: 0.2\ngrid:\n  uncertainty: [published, 1, none, 0, 0.5]\n", &m);
    let r: Vec<Summary> = rows(&s, &m, 2).into_iter().map(|r| r.outcome.unwrap()).collect();
    assert!(same(&r[0], &r[1]) && same(&r[2], &r[3]));
    assert!(!same(&r[0], &r[2]) && !same(&r[4], &r[0]) && !same(&r[4], &r[2]));
    assert_eq!(s.settings(4).unwrap().uncertainty, Uncertainty::Scaled(0.5));
}

/// Gains set by name reach the controller (the row changes) and are the model's gains.
#[test]
fn a_gain_is_set_on_the_controller() {
    let m = model();
    let s = sweep("motion: joint\nduration: 0.2\ngrid:\n  joint_gain_theta1: [3, 6]\n", &m);
    let r = rows(&s, &m, 1);
    let p = s.settings(1).unwrap().prepare(&m).unwrap();
    assert_eq!(p.model.controller.joint_gain[0], 6.0);
    assert_eq!(m.controller.joint_gain[0], 3.0, "model.yaml's published λ");
    assert!(same(
        r[0].outcome.as_ref().unwrap(),
        &closed_loop::run(&m, &s.settings(0).unwrap().prepare(&m).unwrap().options, &mut |_, _| Ok(()))
            .unwrap()
    ));
    assert!(!same(r[0].outcome.as_ref().unwrap(), r[1].outcome.as_ref().unwrap()));
}

/// A random sample: the same seed gives the same runs, every value in its range or list;
/// another seed other runs.
#[test]
fn a_random_sample_is_seeded_and_in_its_ranges() {
    let m = model();
    let text = |seed: u64| {
        format!(
            "motion: joint\nduration: 0.1\nrandom:\n  runs: 50\n  seed: {seed}\n  vary:\n    payload_kg: {{ uniform: [10, 20] }}\n    \
             seed: {{ uniform: [1, 3] }}\n    uncertainty: [published, none]\n"
        )
    };
    let (a, b, c) = (sweep(&text(7), &m), sweep(&text(7), &m), sweep(&text(8), &m));
    let all = |s: &Sweep| (0..s.len()).map(|i| s.values(i).unwrap().to_vec()).collect::<Vec<_>>();
    assert_eq!(all(&a), all(&b));
    assert_ne!(all(&a), all(&c));
    let mut seen = std::collections::BTreeSet::new();
    for v in all(&a) {
        let [Value::Number(p), Value::Integer(seed), Value::Text(u)] = &v[..] else { panic!("{v:?}") };
        assert!((10.0..20.0).contains(p) && (1..=3).contains(seed) && (u == "published" || u == "none"));
        seen.insert((*seed, u.clone()));
    }
    assert_eq!(seen.len(), 6, "every seed and both uncertainties drawn in 50 runs");
}

fn vdcgen(args: &[&str], dir: &Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_vdcgen")).args(args).current_dir(dir).output().unwrap()
}

fn scratch(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Through the program: the CSV's row is `vdcgen simulate --json` with the same flags, bit for
/// bit; `--jobs 1` and `--jobs 2` write the same file; a failing run is a row, exit 1.
#[test]
fn the_program_writes_what_simulate_prints() {
    let dir = scratch("sweep-cli");
    let model = format!("{ROOT}/model.yaml");
    // A motion that leaves θ1's range at t ≈ 0.52 s: that run fails, the others do not.
    let mut csv = String::from("time_s,theta1_rad,theta2_rad,x3_m\n");
    for k in 0..=100 {
        let t = k as f64 * 0.01;
        csv +=
            &format!("{t},{},{},0.5\n", std::f64::consts::FRAC_PI_4 + 2.5 * t, -std::f64::consts::FRAC_PI_2);
    }
    std::fs::write(dir.join("out.csv"), csv).unwrap();
    std::fs::write(
        dir.join("s.yaml"),
        "duration: 0.6\nnoise: true\ngrid:\n  motion: [joint, out.csv]\n  payload_kg: [0, 80]\n  seed: [3]\n",
    )
    .unwrap();
    let run = |jobs: &str, out: &str| {
        vdcgen(&["sweep", "s.yaml", "--model", &model, "--jobs", jobs, "-o", out], &dir)
    };
    let (one, two) = (run("1", "one.csv"), run("2", "two.csv"));
    for o in [&one, &two] {
        assert_eq!(o.status.code(), Some(1), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(String::from_utf8_lossy(&o.stderr).contains("2 of 4 runs failed"));
    }
    let text = std::fs::read_to_string(dir.join("one.csv")).unwrap();
    assert_eq!(text, std::fs::read_to_string(dir.join("two.csv")).unwrap(), "--jobs 1 and 2");
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    let records: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    assert_eq!(records.len(), 4);
    let get = |r: &csv::StringRecord, k: &str| r[header.iter().position(|h| h == k).unwrap()].to_string();
    for (i, r) in records.iter().enumerate() {
        assert_eq!(get(r, "run"), i.to_string());
        let failed = get(r, "motion") == "out.csv";
        assert_eq!(get(r, "status"), if failed { "failed" } else { "ok" });
        assert_eq!(get(r, "error").contains("left the model's domain"), failed, "{r:?}");
        if failed {
            continue;
        }
        let o = vdcgen(
            &[
                "simulate",
                "--model",
                &model,
                "--motion",
                "joint",
                "--duration",
                "0.6",
                "--noise",
                "--seed",
                "3",
                "--payload",
                &get(r, "payload_kg"),
                "--json",
            ],
            &dir,
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let mut compared = 0;
        for (k, v) in j.as_object().unwrap() {
            let mut check = |key: String, v: &serde_json::Value| {
                if let Some(x) = v.as_f64() {
                    let csv_value: f64 = get(r, &key).parse().unwrap();
                    assert_eq!(csv_value.to_bits(), x.to_bits(), "run {i} {key}");
                    compared += 1;
                }
            };
            match (k.as_str(), v) {
                ("real_time_factor" | "model" | "motion", _) => {}
                (_, serde_json::Value::Object(per)) => {
                    per.iter().for_each(|(c, v)| check(format!("{k}_{c}"), v))
                }
                ("estimates_within_bounds", v) => assert_eq!(get(r, k), v.to_string()),
                _ => check(k.clone(), v),
            }
        }
        assert_eq!(compared, 11, "every number of the summary");
    }
    // Negative control: another seed writes other rows.
    std::fs::write(
        dir.join("s4.yaml"),
        std::fs::read_to_string(dir.join("s.yaml")).unwrap().replace("[3]", "[4]"),
    )
    .unwrap();
    vdcgen(&["sweep", "s4.yaml", "--model", &model, "-o", "four.csv"], &dir);
    assert_ne!(text, std::fs::read_to_string(dir.join("four.csv")).unwrap());
}

/// A bad sweep file: exit 2, the file and the field named, what was expected.
#[test]
fn a_bad_sweep_file_names_the_field() {
    let dir = scratch("sweep-bad");
    let model = format!("{ROOT}/model.yaml");
    for (text, field, expected) in [
        ("grid:\n  payload: [1]\n", "grid.payload", "payload_kg"),
        ("grid:\n  payload_kg: [1, -2]\n", "grid.payload_kg[1]", "a mass ≥ 0 kg"),
        ("grid:\n  joint_gain_theta9: [1]\n", "grid.joint_gain_theta9", "joint_gain_<coordinate>"),
        ("duration: 1\n", "grid", "a `grid:` or a `random:`"),
        ("random:\n  runs: 0\n  vary: { seed: [1] }\n", "random.runs", "a number of runs"),
        ("grid:\n  motion: [nowhere.csv]\n", "grid.motion[0]", "no file"),
        ("controller: pid\ngrid: { seed: [1] }\n", "controller", "vdc, feedforward or none"),
    ] {
        std::fs::write(dir.join("bad.yaml"), text).unwrap();
        let o = vdcgen(&["sweep", "bad.yaml", "--model", &model], &dir);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{text}: {err}");
        assert!(
            err.contains("bad.yaml") && err.contains(&format!("`{field}`")) && err.contains(expected),
            "{text}: {err}"
        );
    }
}
