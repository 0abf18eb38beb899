//! The `vdcgen` program as a user runs it: outputs, exit codes and error messages.

use std::path::Path;
use std::process::{Command, Output};

fn vdcgen(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vdcgen"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the vdcgen binary runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

const HOME: &str = "0.7853981633974483,-1.5707963267948966,0.5";

#[test]
fn eval_json_has_every_documented_field() {
    let o = vdcgen(&["eval", "--theta", HOME, "--theta-dot", "0.1,-0.2,0.05", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    for key in ["actuator_forces", "strokes", "stroke_rates"] {
        assert_eq!(v[key].as_array().map(Vec::len), Some(3), "{key}");
    }
    let frames = v["frames"].as_object().unwrap();
    assert_eq!(frames.len(), 14);
    for (name, f) in frames {
        assert_eq!(f["position"].as_array().map(Vec::len), Some(3), "{name}");
        assert_eq!(
            f["rotation"].as_array().map(|r| r.len() * r[0].as_array().unwrap().len()),
            Some(9),
            "{name}"
        );
        for key in ["velocity", "acceleration", "force"] {
            assert_eq!(f[key].as_array().map(Vec::len), Some(6), "{name}.{key}");
        }
    }
    // The lift cylinder holds the boom up: tens of kN, pushing.
    let lift = v["actuator_forces"][0].as_f64().unwrap();
    assert!(lift > 1e4 && lift < 1e5, "{lift}");
}

#[test]
fn both_engines_print_the_same_table() {
    let a = vdcgen(&["eval", "--theta", HOME, "--engine", "generic"]);
    let b = vdcgen(&["eval", "--theta", HOME, "--engine", "generated"]);
    assert!(a.status.success() && b.status.success());
    let strip = |s: String| s.lines().skip(1).collect::<Vec<_>>().join("\n");
    assert_eq!(strip(stdout(&a)), strip(stdout(&b)));
    assert!(stdout(&a).contains("force [kN]") && stdout(&a).contains("stroke [mm]"));
}

#[test]
fn a_state_outside_the_domain_exits_1() {
    for engine in ["generic", "generated"] {
        // Below the lift cylinder's shortest length.
        let o = vdcgen(&["eval", "--theta", "-0.5,-1.57,0.5", "--engine", engine]);
        assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
        let e = stderr(&o);
        assert!(
            e.starts_with("error: ") && e.contains("cylinder `lift`") && e.contains("outside [0, 0.59] m"),
            "{e}"
        );
        // The mirrored triangle has the same cylinder length but is not the machine's assembly.
        let o = vdcgen(&["eval", "--theta", "3.0,-1.57,0.5", "--engine", engine]);
        assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
        assert!(stderr(&o).contains("other assembly branch"), "{}", stderr(&o));
        let o = vdcgen(&["eval", "--theta", "0.78,-1.57,5.0", "--engine", engine]);
        assert_eq!(o.status.code(), Some(1));
        assert!(
            stderr(&o).contains("cylinder `extension` stroke 5.000000 m is outside [0, 1.1] m"),
            "{}",
            stderr(&o)
        );
    }
}

#[test]
fn usage_and_model_errors_exit_2() {
    let o = vdcgen(&["eval", "--theta", "1,2"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--theta has 2 values, expected 3"), "{}", stderr(&o));

    let o = vdcgen(&["eval", "--model", "no/such/model.yaml", "--theta", HOME]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("no/such/model.yaml"), "{}", stderr(&o));

    let o = vdcgen(&["bogus-command"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn the_generated_engine_refuses_a_model_it_was_not_built_from() {
    let o = vdcgen(&[
        "eval",
        "--model",
        "tests/models/two_structures.yaml",
        "--theta",
        "0.5,-0.87",
        "--engine",
        "generated",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("is not the model compiled into the generated engine"), "{}", stderr(&o));
    // Without --engine the generic engine takes over, and says so in the table.
    let o = vdcgen(&["eval", "--model", "tests/models/two_structures.yaml", "--theta", "0.5,-0.87"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("generic engine"));
}

#[test]
fn check_prints_a_summary_and_operation_counts() {
    let o = vdcgen(&["check", "model.yaml"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = stdout(&o);
    for needle in ["fingerprint", "3 cylinders", "cylinder_forces:", "evaluate:", "mul", "sqrt", "trig"] {
        assert!(s.contains(needle), "missing {needle:?} in\n{s}");
    }
}

#[test]
fn generate_writes_code_that_matches_the_library() {
    let dir = std::env::temp_dir().join(format!("vdcgen-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("model.rs");
    let o = vdcgen(&["generate", "model.yaml", "-o", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let code = std::fs::read_to_string(&out).unwrap();
    assert!(code.starts_with("// @generated by vdcgen"));
    let snapshot = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/snapshots/iha_manipulator.rs"),
    )
    .unwrap();
    assert!(code == snapshot, "`vdcgen generate` output differs from tests/snapshots/iha_manipulator.rs");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bench_json_reports_both_engines() {
    let o = vdcgen(&["bench", "--states", "50", "--batches", "3", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert!(v["generic_ns_per_eval"].as_f64().unwrap() > 0.0);
    assert!(v["generated_ns_per_eval"].as_f64().unwrap() > 0.0);
}
