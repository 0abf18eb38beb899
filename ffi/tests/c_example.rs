//! examples/c/home.c, compiled with the system C compiler against the static library and run:
//! its forces are the generated Rust function's to the bit (the same code, through the C ABI)
//! and `vdcgen eval --json`'s (the generated engine to the bit; the generic evaluator, which
//! shares no code with the generated straight line, to 1e-9 relative: measured equal
//! to the bit at home here); its controller tick is the Rust `Controller::step`'s; its NaN case gives the
//! `VDCGEN_NON_FINITE` code and the located message.
// The link line (`-lm -lpthread -ldl`, `lib….a`) is the Unix one; CI runs on Linux.
#![cfg(unix)]

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use vdcgen_generated as model;

/// `target/<profile>`: the test executable lives in its `deps/`.
fn profile_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    exe.parent().and_then(Path::parent).expect("target/<profile>/deps/<test>").to_path_buf()
}

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("ffi/ in the workspace").to_path_buf()
}

/// The static library `cargo test` built with this test: in `deps/`, beside the test executable
/// (`target/<profile>/libvdcgen_ffi.a` is only refreshed by `cargo build`).
fn static_library() -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    let lib = exe.with_file_name(format!("libvdcgen_ffi.{}", if cfg!(windows) { "lib" } else { "a" }));
    assert!(lib.exists(), "static library {} not built", lib.display());
    lib
}

/// Compiles and runs home.c; its output lines by their first word.
fn run_home() -> HashMap<String, String> {
    let root = workspace_root();
    let lib = static_library();
    let exe = Path::new(env!("CARGO_TARGET_TMPDIR")).join("home");
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let compile = Command::new(&cc)
        .args(["-std=c99", "-Wall", "-Wextra", "-Werror", "-I"])
        .arg(root.join("ffi/include"))
        .arg(root.join("examples/c/home.c"))
        .arg(&lib)
        .args(["-lm", "-lpthread", "-ldl", "-o"])
        .arg(&exe)
        .output()
        .unwrap_or_else(|e| {
            panic!("cannot run the C compiler `{cc}` ({e}): install one (cc, gcc or clang) or set CC")
        });
    assert!(
        compile.status.success(),
        "`{cc}` failed on examples/c/home.c:\n{}",
        String::from_utf8_lossy(&compile.stderr)
    );
    let run = Command::new(&exe).output().expect("run the compiled example");
    let stdout = String::from_utf8(run.stdout).expect("UTF-8 output");
    assert!(run.status.success(), "home failed:\n{stdout}\n{}", String::from_utf8_lossy(&run.stderr));
    stdout
        .lines()
        .filter(|l| !l.starts_with('#'))
        .filter_map(|l| l.split_once(' '))
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect()
}

fn numbers(s: &str) -> Vec<f64> {
    s.split([' ', ',']).filter(|w| !w.is_empty()).map(|w| w.parse().expect("a number")).collect()
}

/// The `"actuator_forces":[…]` of `vdcgen eval --json` with `engine` at home, or `None` when the
/// `vdcgen` program is not built in this target directory (`cargo test --workspace` builds it).
fn cli_forces(engine: &str) -> Option<Vec<f64>> {
    let exe = profile_dir().join(format!("vdcgen{}", std::env::consts::EXE_SUFFIX));
    if !exe.exists() {
        eprintln!("note: {} not built: the comparison with `vdcgen eval --json` is skipped (run `cargo test --workspace`)", exe.display());
        return None;
    }
    let theta = model::HOME.map(|v| format!("{v:?}")).join(",");
    let out = Command::new(&exe)
        .arg("eval")
        .arg("--model")
        .arg(workspace_root().join("model.yaml"))
        .arg(format!("--theta={theta}"))
        .args(["--engine", engine, "--json"])
        .output()
        .expect("run vdcgen eval");
    assert!(out.status.success(), "vdcgen eval: {}", String::from_utf8_lossy(&out.stderr));
    let json = String::from_utf8(out.stdout).expect("UTF-8 JSON");
    let start = json.find("\"actuator_forces\":[").expect("actuator_forces in the JSON") + 19;
    let end = start + json[start..].find(']').expect("end of the array");
    Some(numbers(&json[start..end]))
}

#[test]
fn c_example_agrees_with_rust_and_the_cli() {
    let out = run_home();
    // Home and the forces: the generated Rust function's, to the bit (%.17g reads back exactly).
    assert_eq!(numbers(&out["home"]), model::HOME);
    let rust = model::cylinder_forces(&model::State::default()).expect("home is in the domain");
    let c = numbers(&out["forces"]);
    assert_eq!(c, rust, "C forces differ from vdcgen_generated::cylinder_forces");
    assert_eq!(numbers(&out["evaluate_forces"]), rust);
    let solution = model::evaluate(&model::State::default()).unwrap();
    assert_eq!(numbers(&out["strokes"]), solution.strokes);
    // The regressor's linear form, summed in C, against the recursion's forces: measured equal
    // to 5.4e-16 relative (of the largest force); bound 1e-13.
    let scale = rust.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    for (a, b) in numbers(&out["regressor_forces"]).iter().zip(&rust) {
        assert!((a - b).abs() <= 1e-13 * scale, "Y π + a_wrench {a} vs the force {b}");
    }
    assert_eq!(out["parameters"], model::PARAMETERS.to_string());
    assert_eq!(numbers(&out["forces_with_parameters"]), rust);

    // `vdcgen eval --json`: the generated engine to the bit, the generic evaluator to 1e-9
    // relative (a tolerance far above rounding, far below any modelling difference).
    if let Some(generated) = cli_forces("generated") {
        assert_eq!(generated, c, "vdcgen eval --engine generated");
        let generic = cli_forces("generic").unwrap();
        for (g, f) in generic.iter().zip(&c) {
            assert!((g - f).abs() <= 1e-9 * f.abs().max(1.0), "generic {g} vs C {f}");
        }
    }

    // One controller tick: Rust's `Controller::step` with the same inputs, to the bit.
    let mut controller = model::Controller::new(&model::ControllerConfig::default());
    let measurement = model::Measurement {
        theta: model::HOME,
        theta_dot: None,
        pressure_a: [100e5; model::CYLINDERS],
        pressure_b: [80e5; model::CYLINDERS],
        supply_pressure: 190e5,
        return_pressure: 10e5,
    };
    let reference = model::Reference::Joint {
        theta: model::HOME,
        theta_dot: [0.0; model::COORDINATES],
        theta_ddot: [0.0; model::COORDINATES],
    };
    let command = controller.step(&measurement, &reference).expect("a valid tick");
    assert_eq!(numbers(&out["command"]), command.to_flat());

    // The NaN case: code VDCGEN_NON_FINITE (2), its message, the located one; the controller
    // refuses the tick and writes the safe command.
    assert_eq!(out["nan_code"], vdcgen_ffi::VDCGEN_NON_FINITE.to_string());
    assert_eq!(out["nan_message"], "an input value is not finite (NaN or infinite)");
    assert_eq!(out["nan_detail"], "theta[0] is not finite (NaN)");
    assert_eq!(out["tick_nan_code"], vdcgen_ffi::VDCGEN_NON_FINITE.to_string());
    assert_eq!(out["tick_nan_detail"], "measurement theta[0] is not finite (NaN)");
    assert!(numbers(&out["safe_command"]).iter().all(|v| *v == 0.0));
    assert_eq!(out["null_code"], vdcgen_ffi::VDCGEN_NULL_POINTER.to_string());
}
