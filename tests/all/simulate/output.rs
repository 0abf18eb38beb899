//! What `vdcgen simulate` writes: the CSV's columns and the summary, and the CSV of a stopped run.

use super::*;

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
fn the_csv_has_every_documented_column() {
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
