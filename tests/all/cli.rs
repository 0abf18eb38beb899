//! The `vdcgen` program as a user runs it: outputs, exit codes and error messages.

use std::path::Path;
use std::process::{Command, Output};
use vdcgen::codegen::model::Model;
use vdcgen::engine::{Engine, GeneratedEngine, GenericEngine};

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

/// The default model, which the program reads when given no `--model`.
fn model() -> Model {
    Model::from_path(Path::new(env!("CARGO_MANIFEST_DIR")).join("model.yaml")).expect("model.yaml loads")
}

/// Values as the command line takes them: `a,b,c`, each printed to round-trip exactly.
fn list(values: &[f64]) -> String {
    values.iter().map(f64::to_string).collect::<Vec<_>>().join(",")
}

/// The default model's home configuration, as a `--theta` argument.
fn home() -> String {
    list(&model().home())
}

#[test]
fn eval_json_has_every_documented_field() {
    let model = model();
    let (theta, theta_dot) = (model.home(), [0.1, -0.2, 0.05]);
    let o = vdcgen(&["eval", "--theta", &list(&theta), "--theta-dot", &list(&theta_dot), "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    for key in ["actuator_forces", "strokes", "stroke_rates"] {
        assert_eq!(v[key].as_array().map(Vec::len), Some(model.cylinders.len()), "{key}");
    }
    let frames = v["frames"].as_object().unwrap();
    let names: Vec<&str> = frames.keys().map(String::as_str).collect();
    assert_eq!(names, model.frames.iter().map(|f| f.name.as_str()).collect::<Vec<_>>());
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
    // The numbers are the library's (JSON numbers round-trip exactly).
    let mut e = GenericEngine::new(model.clone());
    let zeros = vec![0.0; theta.len()];
    e.evaluate(&theta, &theta_dot, &zeros, &[0.0; 6]).unwrap();
    let column =
        |key: &str| -> Vec<f64> { v[key].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect() };
    assert_eq!(column("actuator_forces"), e.actuator_forces());
    assert_eq!(column("strokes"), e.strokes());
    assert_eq!(column("stroke_rates"), e.stroke_rates());
}

#[test]
fn both_engines_print_the_same_table() {
    let a = vdcgen(&["eval", "--theta", &home(), "--engine", "generic"]);
    let b = vdcgen(&["eval", "--theta", &home(), "--engine", "generated"]);
    assert!(a.status.success() && b.status.success());
    let strip = |s: String| s.lines().skip(1).collect::<Vec<_>>().join("\n");
    assert_eq!(strip(stdout(&a)), strip(stdout(&b)));
    assert!(stdout(&a).contains("force [kN]") && stdout(&a).contains("stroke [mm]"));
}

#[test]
fn a_state_outside_the_domain_exits_1() {
    let model = model();
    let (lift, extension) = (&model.cylinders[0], &model.cylinders[2]);
    for engine in ["generic", "generated"] {
        let mut library: Box<dyn Engine> = match engine {
            "generic" => Box::new(GenericEngine::new(model.clone())),
            _ => Box::new(GeneratedEngine::for_model(&model).unwrap()),
        };
        // The program reports the library's error, and exits 1.
        let mut outside = |theta: [f64; 3]| {
            let o = vdcgen(&["eval", "--theta", &list(&theta), "--engine", engine]);
            assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
            let z = [0.0; 3];
            let err = library.evaluate(&theta, &z, &z, &[0.0; 6]).expect_err("outside the domain");
            assert_eq!(stderr(&o), format!("error: {err}\n"));
            err.to_string()
        };
        // Below the lift cylinder's shortest length: the coordinate is outside its range (no
        // declared ranges in this model, so the stroke-feasible range is the model's
        // coordinate range), refused before the loop closure.
        let (lo, hi) = model.coordinate_ranges()[0];
        let name = &model.coordinates[0].name;
        let e = outside([-0.5, -1.57, 0.5]);
        assert_eq!(e, format!("coordinate `{name}` = -0.5 rad is outside its range [{lo:.4}, {hi:.4}] rad"));
        // The mirrored triangle has the same cylinder length but lies beyond the range too.
        let e = outside([3.0, -1.57, 0.5]);
        assert!(e.starts_with(&format!("coordinate `{name}` = 3 rad is outside its range")), "{e}");
        // The extension's stroke is its coordinate.
        let e = outside([0.78, -1.57, 5.0]);
        let want = format!(
            "coordinate `{}` = 5 m is outside its range [0.0000, {:.4}] m",
            model.coordinates[2].name, extension.stroke
        );
        assert_eq!(e, want);
        // Just inside the range, the lift's stroke at its shortest: evaluated.
        let o = vdcgen(&["eval", "--theta", &list(&[lo + 1e-6, -1.57, 0.5]), "--engine", engine]);
        assert!(o.status.success(), "{} (lift stroke {})", stderr(&o), lift.stroke);
    }
}

/// Results that overflow are errors naming the input, in both engines, never `null`s;
/// implausible rates and accelerations that still give numbers are warnings.
#[test]
fn inputs_too_large_exit_1_and_implausible_ones_warn() {
    let theta = "0.785,-1.571,0.5";
    for engine in ["generic", "generated"] {
        let o = vdcgen(&["eval", "--theta", theta, "--theta-dot", "1e200,0,0", "--json", "--engine", engine]);
        assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
        assert!(stdout(&o).is_empty(), "{}", stdout(&o));
        assert!(
            stderr(&o).ends_with(
                "error: theta_dot[0] = 1e200 is too large: the actuator_forces overflow f64 arithmetic\n"
            ),
            "{}",
            stderr(&o)
        );
        let o = vdcgen(&["eval", "--theta", theta, "--wrench", "1e308,1e308,0,0,0,0", "--engine", engine]);
        assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
        assert!(stderr(&o).contains("error: wrench[0] = 1e308 is too large"), "{}", stderr(&o));
        // Finite but implausible: the numbers, with a warning per coordinate.
        let o = vdcgen(&["eval", "--theta", theta, "--theta-ddot", "1e160,1e160,0", "--engine", engine]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let err = stderr(&o);
        assert_eq!(err.matches("warning: theta_ddot[").count(), 2, "{err}");
        assert!(err.contains("theta_ddot[0] = 1e160 rad/s²"), "{err}");
    }
    // Plausible inputs stay quiet.
    let o = vdcgen(&["eval", "--theta", theta, "--theta-dot", "0.5,-0.5,0.2"]);
    assert_eq!((o.status.code(), stderr(&o).as_str()), (Some(0), ""));
}

/// Coordinates outside their ranges in eval, draw and a motion file are refused (exit 1) by the
/// engines, naming the likely unit mistake (45 rad would wrap into the boom's range).
#[test]
fn coordinates_in_degrees_or_millimetres_are_refused_with_a_hint() {
    let model = model();
    let degrees = format!("coordinate `{}` = 45 rad is outside its range", model.coordinates[0].name);
    let o = vdcgen(&["eval", "--theta", "45,-90,0.5"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).starts_with(&format!("error: {degrees}")), "{}", stderr(&o));
    assert!(stderr(&o).contains("did you give degrees? 45° is 0.7854 rad"), "{}", stderr(&o));
    let o = vdcgen(&["draw", "--theta", "45,-90,0.5", "-o", "/dev/null"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("did you give degrees?"), "{}", stderr(&o));
    // A stroke of 500 m; the hint says what was meant.
    let o = vdcgen(&["eval", "--theta", "0.785,-1.571,500"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).ends_with("did you give millimetres? 500 mm is 0.5 m\n"), "{}", stderr(&o));
    // A motion file in degrees.
    let dir = std::env::temp_dir().join(format!("vdcgen-cli-deg-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("motion.csv");
    let names: Vec<&str> = model.coordinates.iter().map(|c| c.name.as_str()).collect();
    let mut text = format!("t,{}\n", names.join(","));
    for i in 0..30 {
        text += &format!("{},45,-90,0.5\n", f64::from(i) * 0.01);
    }
    std::fs::write(&csv, text).unwrap();
    let out = dir.join("forces.csv");
    let (csv, out) = (csv.to_str().unwrap(), out.to_str().unwrap());
    let o = vdcgen(&["trajectory", "--input", csv, "-o", out, "--no-plot"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains(&format!("at t = 0 s: {degrees}")), "{}", stderr(&o));
    assert!(stderr(&o).contains("did you give degrees?"), "{}", stderr(&o));
    std::fs::remove_dir_all(&dir).ok();
}

/// A scratch directory for one test, removed by the test at its end.
fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("vdcgen-cli-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `vdcgen trajectory --input <dir>/<name>` with `text` as the file, to `<dir>/<name>.out.csv`:
/// the run and the output's text.
fn run_motion(dir: &Path, name: &str, text: &str, extra: &[&str]) -> (Output, String) {
    let (input, out) = (dir.join(name), dir.join(format!("{name}.out.csv")));
    std::fs::write(&input, text).unwrap();
    let mut args =
        vec!["trajectory", "--input", input.to_str().unwrap(), "-o", out.to_str().unwrap(), "--no-plot"];
    args.extend_from_slice(extra);
    let o = vdcgen(&args);
    (o, std::fs::read_to_string(&out).unwrap_or_default())
}

/// A motion about home: theta1 a sine, sampled at 100 Hz for 2 s, as rows of `t, θ1, θ2, x3,
/// θ̇1` (each number printed to round-trip).
fn sine_rows() -> Vec<[f64; 5]> {
    let home = model().home();
    let w = std::f64::consts::TAU * 0.5;
    (0..=200)
        .map(|i| {
            let t = f64::from(i) / 100.0;
            [t, home[0] + 0.1 * (w * t).sin(), home[1], home[2], 0.1 * w * (w * t).cos()]
        })
        .collect()
}

/// Motion files separated by `;` (with decimal commas) or tabs give the same output as the
/// comma-separated file; a forced delimiter that does not fit says which would.
#[test]
fn motion_files_with_semicolons_or_tabs_read_like_commas() {
    let dir = scratch("delimiters");
    let file = |sep: &str, decimal: &str| {
        let mut s = format!("# exported\n{}\n", ["t", "theta1", "theta2", "x3"].join(sep));
        for r in sine_rows() {
            let row: Vec<String> = r[..4].iter().map(|v| v.to_string().replace('.', decimal)).collect();
            s += &(row.join(sep) + "\n");
        }
        s
    };
    let (o, comma) = run_motion(&dir, "comma.csv", &file(",", "."), &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(comma.lines().count() == 203 && comma.lines().nth(2).unwrap().starts_with("0,"), "{comma}");
    for (name, text, extra) in [
        ("semicolon.csv", file(";", ","), &[][..]),
        ("forced.csv", file(";", "."), &["--delimiter", ";"][..]),
        ("tab.tsv", file("\t", "."), &[][..]),
        ("tab-forced.tsv", file("\t", ","), &["--delimiter", "tab"][..]),
    ] {
        let (o, out) = run_motion(&dir, name, &text, extra);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        assert_eq!(out, comma, "{name}");
    }
    let (o, _) = run_motion(&dir, "wrong.csv", &file(";", "."), &["--delimiter", ","]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).ends_with("wrong.csv:2: the header, split at `,`, is one column, but `;` splits it into 4: is the delimiter `;`?\n"),
        "{}",
        stderr(&o)
    );
    let o = vdcgen(&["trajectory", "--delimiter", "|", "--input", "x.csv"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("expected `,`, `;` or `tab`"), "{}", stderr(&o));
    std::fs::remove_dir_all(&dir).ok();
}

/// A misspelt column is an error at its line and column with the likely name; a rate without
/// its acceleration is fine (the acceleration differentiated from it, and said so); vdcgen's
/// own output reads back with its derivatives as given.
#[test]
fn motion_columns_are_checked_and_any_derivatives_may_be_given() {
    let dir = scratch("columns");
    let rows: String =
        sine_rows().iter().map(|r| format!("{},{},{},{},{}\n", r[0], r[1], r[2], r[3], r[4])).collect();
    let (o, _) = run_motion(&dir, "typo.csv", &format!("# c\nt,theta1,theta_2,x3,theta1_dot\n{rows}"), &[]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(
        err.contains("typo.csv:2: column 3 (`theta_2`): unknown column (did you mean `theta2`?)"),
        "{err}"
    );
    assert!(err.contains("typo.csv:2: no column `theta2`"), "{err}");
    let (o, out) = run_motion(&dir, "rate.csv", &format!("t,theta1,theta2,x3,theta1_dot\n{rows}"), &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        out.starts_with("# vdcgen trajectory: model iha-manipulator, generated engine, rates and accelerations: theta1 rate given, acceleration differentiated from it; theta2 both differentiated; x3 both differentiated (smoothing differentiator: local quadratic least-squares fit over 11 samples)\n"),
        "{}",
        out.lines().next().unwrap_or_default()
    );
    assert!(stdout(&o).contains("  motion: rates and accelerations: theta1 rate given"), "{}", stdout(&o));
    // The given rate comes out as it went in.
    let rates: Vec<f64> =
        out.lines().skip(2).map(|l| l.split(',').nth(4).unwrap().parse().unwrap()).collect();
    assert_eq!(rates, sine_rows().iter().map(|r| r[4]).collect::<Vec<_>>());
    // The output, strokes, forces and all, reads back as a motion with given derivatives.
    let (o, again) = run_motion(&dir, "rate.csv.out.csv", &out, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(again.starts_with("# vdcgen trajectory: model iha-manipulator, generated engine, rates and accelerations as given in the input\n"), "{again}");
    assert_eq!(again.lines().skip(1).collect::<Vec<_>>(), out.lines().skip(1).collect::<Vec<_>>());
    std::fs::remove_dir_all(&dir).ok();
}

/// A hold–ramp–hold position file differentiates to acceleration spikes at its corners (and
/// forces of hundreds of kN): a warning names the coordinate, the time and a wider window; a
/// sine of the same size gets none.
#[test]
fn differentiated_acceleration_spikes_are_warned_about() {
    let dir = scratch("spikes");
    let home = model().home();
    let motion = |f: &dyn Fn(f64) -> f64| {
        let mut s = String::from("t,theta1,theta2,x3\n");
        for i in 0..=3000 {
            let t = f64::from(i) / 1000.0;
            s += &format!("{t},{},{},{}\n", home[0] + f(t), home[1], home[2]);
        }
        s
    };
    let (o, _) = run_motion(&dir, "hrh.csv", &motion(&|t| 0.2 * (t - 1.0).clamp(0.0, 1.0)), &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    let warnings: Vec<&str> = err.lines().filter_map(|l| l.strip_prefix("warning: ")).collect();
    assert_eq!(warnings.len(), 2, "{}", stderr(&o));
    for (w, (a, t)) in warnings.iter().zip([("34.9650", 1), ("-34.9650", 2)]) {
        assert!(
            w.contains(&format!(
                "hrh.csv: the differentiated acceleration of `theta1` jumps to {a} rad/s² at t = {t} s"
            )),
            "{w}"
        );
        assert!(w.ends_with("smooth over more samples (`--smooth 55`; now 11) or give `theta1_ddot`"), "{w}");
    }
    let (o, _) =
        run_motion(&dir, "sine.csv", &motion(&|t| 0.2 * (std::f64::consts::TAU * 0.5 * t).sin()), &[]);
    assert!(o.status.success() && stderr(&o).is_empty(), "{}", stderr(&o));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn usage_and_model_errors_exit_2() {
    let o = vdcgen(&["eval", "--theta", "1,2"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--theta has 2 values, expected 3"), "{}", stderr(&o));

    let o = vdcgen(&["eval", "--model", "no/such/model.yaml", "--theta", &home()]);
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
    let model = model();
    let cylinders = format!("{} cylinders", model.cylinders.len());
    let fingerprint = format!("{:#018x}", model.fingerprint);
    for needle in
        ["fingerprint", &fingerprint, &cylinders, "cylinder_forces:", "evaluate:", "mul", "sqrt", "trig"]
    {
        assert!(s.contains(needle), "missing {needle:?} in\n{s}");
    }
}

/// From a folder without a model file the program uses the compiled-in model and says so;
/// `check` and `generate` take `--model` as the other commands do, and their positional form.
#[test]
fn outside_the_repository_the_compiled_in_model_is_used() {
    let dir = std::env::temp_dir().join(format!("vdcgen-cli-away-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let away = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_vdcgen")).args(args).current_dir(&dir).output().unwrap()
    };
    let model = model();
    let note = format!(
        "note: no --model given and no model.yaml here: using the compiled-in model `{}`\n",
        model.name
    );
    let o = away(&["eval", "--theta", &home(), "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stderr(&o), note);
    // The same numbers as with the repository's file, from the generated engine.
    let here = vdcgen(&["eval", "--theta", &home(), "--json"]);
    assert_eq!((stdout(&o), stderr(&here)), (stdout(&here), String::new()));
    let o = away(&["check"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains(&format!("{:#018x}", model.fingerprint)), "{}", stdout(&o));
    assert!(stdout(&o).contains("(compiled-in model.yaml)"), "{}", stdout(&o));
    std::fs::remove_dir_all(&dir).ok();

    // `--model` and the positional form give the same.
    let flag = vdcgen(&["check", "--model", "model.yaml"]);
    assert!(flag.status.success(), "{}", stderr(&flag));
    let positional = vdcgen(&["check", "model.yaml"]);
    let counts =
        |o: &Output| stdout(o).lines().filter(|l| !l.contains("generated in")).collect::<Vec<_>>().join("\n");
    assert_eq!(counts(&flag), counts(&positional));
    let generated = vdcgen(&["generate", "--model", "model.yaml"]);
    assert!(generated.status.success(), "{}", stderr(&generated));
    assert_eq!(stdout(&generated), stdout(&vdcgen(&["generate", "model.yaml"])));
    // Both at once is a usage error.
    let o = vdcgen(&["check", "model.yaml", "--model", "model.yaml"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

#[test]
fn generate_writes_code_that_matches_the_library() {
    let dir = std::env::temp_dir().join(format!("vdcgen-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("model.rs");
    let o = vdcgen(&["generate", "model.yaml", "--no-controller", "-o", out.to_str().unwrap()]);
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
    assert_eq!(v["model"].as_str(), Some(model().name.as_str()));
    assert_eq!((v["states"].as_u64(), v["batches"].as_u64()), (Some(50), Some(3)));
    // Timings cannot be predicted; they are times, and the speedup is their ratio.
    let ns = |key: &str| v[key].as_f64().unwrap_or_else(|| panic!("{key} missing in {v}"));
    let (generic, generated) = (ns("generic_ns_per_eval"), ns("generated_ns_per_eval"));
    for t in [generic, generated, ns("generated_forces_ns_per_eval")] {
        assert!(t.is_finite() && t > 0.0, "{v}");
    }
    assert_eq!(ns("speedup"), generic / generated);
}

/// A JSON matrix (list of rows) flattened row-major.
fn flat(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .flat_map(|r| r.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()))
        .collect()
}

fn numbers(v: &serde_json::Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

/// `eval --derivatives --regressor --json`: the documented keys, their shapes, and the library's
/// numbers, for both engines.
#[test]
fn eval_prints_derivatives_and_regressor() {
    use vdcgen::codegen::vdc::derivatives::Wrt;
    let model = model();
    let (n, na, nb) =
        (model.coordinates.len(), model.cylinders.len() + model.drives.len(), model.bodies.len());
    let (theta, theta_dot, theta_ddot) = (model.home(), [0.1, -0.2, 0.05], [0.3, 0.1, -0.2]);
    for engine in ["generic", "generated"] {
        let o = vdcgen(&[
            "eval",
            "--theta",
            &list(&theta),
            "--theta-dot",
            &list(&theta_dot),
            "--theta-ddot",
            &list(&theta_ddot),
            "--derivatives",
            "--regressor",
            "--engine",
            engine,
            "--json",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
        let mut e = GenericEngine::new(model.clone());
        e.evaluate_derivatives(&theta, &theta_dot, &theta_ddot, &[0.0; 6]).unwrap();
        for (key, wrt) in [
            ("d_actuators_d_theta", Wrt::Theta),
            ("d_actuators_d_theta_dot", Wrt::ThetaDot),
            ("d_actuators_d_theta_ddot", Wrt::ThetaDdot),
        ] {
            assert_eq!(v[key].as_array().unwrap().len(), na, "{key} rows");
            assert_eq!(flat(&v[key]), e.derivative(wrt), "{engine}: {key}");
        }
        assert_eq!(v["mass_matrix"].as_array().unwrap().len(), n);
        assert_eq!(flat(&v["mass_matrix"]), e.mass_matrix(), "{engine}");
        assert_eq!(numbers(&v["bias"]), e.bias(), "{engine}");
        e.evaluate_regressor(&theta, &theta_dot, &theta_ddot, &[0.0; 6]).unwrap();
        assert_eq!(v["regressor"].as_array().unwrap().len(), na);
        assert_eq!(v["regressor"][0].as_array().unwrap().len(), 10 * nb);
        assert_eq!(flat(&v["regressor"]), e.regressor(), "{engine}");
        assert_eq!(numbers(&v["regressor_parameters"]), e.regressor_parameters(), "{engine}");
        assert_eq!(numbers(&v["regressor_wrench_part"]), e.regressor_wrench_part(), "{engine}");
        assert_eq!(v["regressor_parameter_names"][0], format!("{}.m", model.bodies[0].name));
    }
}

/// `vdcgen forward`: the forces of a state give back its accelerations; bad counts are usage
/// errors (exit 2), a state outside the domain exit 1.
#[test]
fn forward_inverts_eval() {
    let model = model();
    let (theta, theta_dot, theta_ddot) = (model.home(), [0.1, -0.2, 0.05], [0.3, 0.1, -0.2]);
    let mut e = GenericEngine::new(model.clone());
    e.evaluate(&theta, &theta_dot, &theta_ddot, &[0.0; 6]).unwrap();
    let forces = e.actuator_forces().to_vec();
    for engine in ["generic", "generated"] {
        let args = ["forward", "--theta", &list(&theta), "--theta-dot", &list(&theta_dot)];
        let o = vdcgen(&[&args[..], &["--forces", &list(&forces), "--engine", engine, "--json"]].concat());
        assert!(o.status.success(), "{}", stderr(&o));
        let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
        let got = numbers(&v["theta_ddot"]);
        let want = e.forward_dynamics(&theta, &theta_dot, &forces, &[0.0; 6]).unwrap().to_vec();
        assert_eq!(got, want, "{engine}: the library's forward dynamics");
        for (g, w) in got.iter().zip(theta_ddot) {
            assert!((g - w).abs() < 1e-12, "{engine}: θ̈ {got:?} vs {theta_ddot:?}");
        }
    }
    let o = vdcgen(&["forward", "--theta", &home(), "--forces", "1,2"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--forces has 2 values, expected 3"), "{}", stderr(&o));
    let mut far = model.home();
    far[0] += 3.0;
    let o = vdcgen(&["forward", "--theta", &list(&far), "--forces", &list(&forces)]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let forestry = "tests/models/forestry_crane.yaml";
    let fm = Model::from_path(Path::new(env!("CARGO_MANIFEST_DIR")).join(forestry)).unwrap();
    let o = vdcgen(&[
        "forward",
        "--model",
        forestry,
        "--theta",
        &list(&fm.home()),
        "--forces",
        &list(&vec![0.0; fm.cylinders.len()]),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("give their torques with --torques"), "{}", stderr(&o));
}

/// `vdcgen control --exact-parameters` with desired = measured: its required forces are
/// `vdcgen eval`'s forces at θ̈ = the desired θ̈ (the controller's exact-parameter identity), both values read from the
/// programs' JSON, on both engines. Measured worst 6e-16 relative (the two paths round
/// differently: the controller's forces come from F*_r = Y_A θ̂ at V_r = V, the evaluator's from
/// m, c, I); the tolerance is 1e-12. Negative control: without `--exact-parameters` (estimates at
/// 0.9 × the truth) the forces differ by more than 1 %.
#[test]
fn control_with_exact_parameters_gives_evals_forces() {
    let model = model();
    let home = model.home();
    let states: [([f64; 3], [f64; 3], [f64; 3]); 3] = [
        ([0.0; 3], [0.0; 3], [0.0; 3]),
        ([0.05, -0.03, 0.02], [0.1, -0.2, 0.05], [0.5, 0.3, -0.2]),
        ([-0.04, 0.06, 0.1], [-0.15, 0.1, -0.08], [-0.4, 0.6, 0.3]),
    ];
    for (offset, rate, acc) in states {
        let theta: Vec<f64> = home.iter().zip(offset).map(|(h, o)| h + o).collect();
        let measured_rate = rate;
        let (theta, rate, acc) = (list(&theta), list(&rate), list(&acc));
        let eval = vdcgen(&["eval", "--theta", &theta, "--theta-dot", &rate, "--theta-ddot", &acc, "--json"]);
        assert!(eval.status.success(), "{}", stderr(&eval));
        let e: serde_json::Value = serde_json::from_str(&stdout(&eval)).unwrap();
        let expected = numbers(&e["actuator_forces"]);
        for engine in ["generic", "generated"] {
            let run = |exact: bool| {
                let mut args =
                    vec!["control", "--theta", &theta, "--theta-dot", &rate, "--desired-theta", &theta];
                args.extend([
                    "--desired-theta-dot",
                    &rate,
                    "--desired-theta-ddot",
                    &acc,
                    "--engine",
                    engine,
                    "--json",
                ]);
                if exact {
                    args.push("--exact-parameters");
                }
                let o = vdcgen(&args);
                assert!(o.status.success(), "{}", stderr(&o));
                let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
                for key in ["required_theta_dot", "required_actuator_torques", "valve_commands"] {
                    assert!(v[key].is_array(), "{key} missing in {v}");
                }
                (numbers(&v["required_actuator_forces"]), numbers(&v["required_theta_dot"]))
            };
            let (forces, rates) = run(true);
            assert_eq!(forces.len(), expected.len());
            for (k, (f, g)) in forces.iter().zip(&expected).enumerate() {
                assert!(
                    (f - g).abs() <= 1e-12 * g.abs().max(1.0),
                    "{engine}: cylinder {k}: control {f} vs eval {g}"
                );
            }
            // Desired = measured: the required rates are the measured ones (to the filter's rounding).
            for (r, m) in rates.iter().zip(measured_rate) {
                assert!((r - m).abs() < 1e-12, "{engine}: required rate {r} vs {m}");
            }
            let (inexact, _) = run(false);
            assert!(
                inexact.iter().zip(&expected).any(|(f, g)| (f - g).abs() > 1e-2 * g.abs()),
                "{engine}: the estimates' error does not show: {inexact:?} vs {expected:?}"
            );
        }
    }
}

/// A cylinder pair's force is reported for the pair (`force_<c>_N`, what the joint needs) and
/// for each cylinder (`force_<c>_each_N`, what one cylinder's bore and pressure must give):
/// half of it, on every row; a single cylinder gets no such column. The summary says both.
#[test]
fn a_cylinder_pair_reports_the_force_of_each() {
    let dir = scratch("pair");
    let out = dir.join("forces.csv");
    let args = ["trajectory", "--model", "tests/models/excavator_full.yaml", "--duration", "0.5"];
    let o = vdcgen(&[&args[..], &["-o", out.to_str().unwrap(), "--no-plot"]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("kN in each of 2)"), "{}", stdout(&o));
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| head.iter().position(|h| *h == n);
    let (pair, each) = (col("force_boom_N").unwrap(), col("force_boom_each_N").unwrap());
    assert_eq!(col("force_arm_each_N"), None);
    let mut rows = 0;
    for line in lines {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        assert!(v[pair].abs() > 1e4 && v[each] == v[pair] / 2.0, "{line}");
        rows += 1;
    }
    assert_eq!(rows, 501);
    std::fs::remove_dir_all(&dir).ok();
}

/// `vdcgen identify --weigh --json` reads `vdcgen simulate -o`'s CSV as a log (its columns for
/// bodies the weighing's model lacks ignored) and prints the documented keys; a log held still
/// weighs the mass and leaves the centre of mass undetermined.
#[test]
fn identify_weighs_a_simulated_log() {
    let dir = scratch("identify");
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("model.yaml")).unwrap();
    let at = text.find("\nend_effector: D22").unwrap();
    let load = "\n  - name: load\n    frame: D22\n    mass: 150\n    com: [0, 0, 0]\n    inertia: [[0, 0, 0], [0, 0, 0], [0, 0, 0]]\n";
    let truth = dir.join("truth.yaml");
    std::fs::write(&truth, format!("{}{load}{}", &text[..at], &text[at..])).unwrap();
    let csv = dir.join("log.csv");
    let (truth, csv) = (truth.to_str().unwrap(), csv.to_str().unwrap());
    let o = vdcgen(&["simulate", "--model", truth, "--motion", "joint", "--duration", "3", "-o", csv]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = vdcgen(&["identify", "--log", csv, "--weigh", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    for key in ["payload_mass_kg", "payload_mass_sigma_kg", "residual_rms_N", "condition_number"] {
        assert!(v[key].is_f64(), "{key}: {v}");
    }
    assert_eq!(v["payload_com_m"].as_array().map(Vec::len), Some(3), "{v}");
    let mass = v["payload_mass_kg"].as_f64().unwrap();
    assert!((mass - 150.0).abs() < 1e-3, "{v}");
    // Held still at home: the forces give the mass; of the centre of mass only its component
    // across gravity, a mix of x and y here, so no component alone.
    let still = dir.join("still.csv");
    let mut rows = String::from("t,theta1,theta2,x3,force_lift_N,force_tilt_N,force_extension_N\n");
    for i in 0..50 {
        let t = f64::from(i) * 0.01;
        rows += &format!("{t},0.7853981633974483,-1.5707963267948966,0.5,57433.4,34391.1,-3996.8\n");
    }
    std::fs::write(&still, rows).unwrap();
    let o = vdcgen(&["identify", "--log", still.to_str().unwrap(), "--weigh", "--smooth", "11", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert!(v["payload_mass_kg"].as_f64().is_some_and(|m| m > 0.0), "{v}");
    let undetermined = v["payload_com_m"].as_array().unwrap().iter().filter(|c| c.is_null()).count();
    assert_eq!(undetermined, 3, "{v}");
    std::fs::remove_dir_all(&dir).ok();
}

/// `vdcgen export fmu` without a source tree to build from stops before building, naming the
/// directory it looked in and the option to give (the build itself runs in `.ci/run`, whose
/// FMUs `python/tests/test_fmu.py` checks).
#[test]
fn export_fmu_without_a_source_tree_says_where_it_looked() {
    let out = scratch("export-fmu").join("crane.fmu");
    let out = out.to_str().expect("a UTF-8 path");
    let o = vdcgen(&["export", "fmu", "--model", "model.yaml", "-o", out, "--source", "no/such/tree"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("no vdcgen source tree at no/such/tree"), "{}", stderr(&o));
    assert!(stderr(&o).contains("--source"), "{}", stderr(&o));
    assert!(!Path::new(out).exists());
    // The control: an unknown kind is a different error (clap's), so the message above is the
    // source tree's.
    let o = vdcgen(&["export", "fmu", "--kind", "valve", "-o", out]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!stderr(&o).contains("source tree"), "{}", stderr(&o));
}
