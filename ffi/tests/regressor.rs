//! The regressor and the runtime parameters through the C ABI: `Y π + a_wrench` against the
//! cylinder forces of the recursion, the flat regressor against `vdcgen eval --regressor
//! --json` (both engines), and the `*_with_parameters` functions against the regressor's
//! linear form at changed parameters (the parallel-axis theorem restated here).

use core::ptr::null;
use std::path::PathBuf;
use std::process::Command;

use vdcgen_ffi::*;
use vdcgen_generated as model;

const A: usize = model::ACTUATORS;
const N: usize = model::COORDINATES;

fn info() -> VdcgenModelInfo {
    let mut i = core::mem::MaybeUninit::uninit();
    assert_eq!(unsafe { vdcgen_model_info(i.as_mut_ptr()) }, VDCGEN_OK);
    unsafe { i.assume_init() }
}

/// A few states inside the domain: home, moved joints, rates, accelerations (deterministic).
fn states() -> Vec<([f64; N], [f64; N], [f64; N])> {
    (0..6)
        .map(|k| {
            let s = k as f64;
            let theta =
                core::array::from_fn(|j| model::HOME[j] + 0.03 * ((s + 1.0) * (j as f64 + 1.0)).sin());
            let td = core::array::from_fn(|j| 0.2 * ((s + 2.0) * (j as f64 + 0.5)).cos());
            let tdd = core::array::from_fn(|j| 0.8 * ((s + 3.0) * (j as f64 + 0.3)).sin());
            (theta, td, tdd)
        })
        .collect()
}

/// `(Y, a_wrench, Y_A)` through `vdcgen_regressor`.
fn regressor(t: &[f64; N], td: &[f64; N], tdd: &[f64; N], w: &[f64; 6]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let i = info();
    let mut flat = vec![f64::NAN; i.regressor_len];
    let code = unsafe {
        vdcgen_regressor(t.as_ptr(), td.as_ptr(), tdd.as_ptr(), w.as_ptr(), flat.as_mut_ptr(), flat.len())
    };
    assert_eq!(code, VDCGEN_OK);
    let p = i.regressor_parameters;
    let vdc = flat.split_off(A * p + A);
    let wrench = flat.split_off(A * p);
    (flat, wrench, vdc)
}

/// `Y π + a_wrench`.
fn linear_form(y: &[f64], pi: &[f64], wrench: &[f64]) -> Vec<f64> {
    (0..A)
        .map(|r| {
            y[r * pi.len()..(r + 1) * pi.len()].iter().zip(pi).map(|(a, b)| a * b).sum::<f64>() + wrench[r]
        })
        .collect()
}

fn forces_with(
    t: &[f64; N],
    td: &[f64; N],
    tdd: &[f64; N],
    w: &[f64; 6],
    parameters: *const f64,
) -> (i32, Vec<f64>) {
    let mut out = vec![f64::NAN; model::CYLINDERS];
    let code = unsafe {
        vdcgen_cylinder_forces_with_parameters(
            t.as_ptr(),
            td.as_ptr(),
            tdd.as_ptr(),
            w.as_ptr(),
            parameters,
            out.as_mut_ptr(),
            out.len(),
        )
    };
    (code, out)
}

/// A `*_with_parameters` state function of the C ABI.
type WithParameters =
    unsafe extern "C" fn(*const f64, *const f64, *const f64, *const f64, *const f64, *mut f64, usize) -> i32;

/// `f` at a state (no wrench) into `len` values: the values and the status.
fn call(
    f: WithParameters,
    len: usize,
    t: &[f64; N],
    td: &[f64; N],
    tdd: &[f64; N],
    p: *const f64,
) -> (Vec<f64>, i32) {
    let mut out = vec![f64::NAN; len];
    let code = unsafe { f(t.as_ptr(), td.as_ptr(), tdd.as_ptr(), null(), p, out.as_mut_ptr(), out.len()) };
    (out, code)
}

/// The flat solution of `vdcgen_evaluate_with_parameters`.
fn evaluate_with(t: &[f64; N], td: &[f64; N], tdd: &[f64; N], p: *const f64) -> (Vec<f64>, i32) {
    call(vdcgen_evaluate_with_parameters, info().solution_len, t, td, tdd, p)
}

/// The flat derivatives of `vdcgen_derivatives_with_parameters`.
fn derivatives_with(t: &[f64; N], td: &[f64; N], tdd: &[f64; N], p: *const f64) -> (Vec<f64>, i32) {
    call(vdcgen_derivatives_with_parameters, info().derivatives_len, t, td, tdd, p)
}

#[test]
fn regressor_linear_form_is_the_recursions_forces() {
    let i = info();
    assert_eq!(i.regressor_len, A * i.regressor_parameters + A + i.bodies * 78);
    let mut pi = vec![0.0; i.regressor_parameters];
    assert_eq!(unsafe { vdcgen_regressor_parameters(pi.as_mut_ptr(), pi.len()) }, VDCGEN_OK);
    assert_eq!(pi, model::REGRESSOR_PARAMETERS);
    let mut vdc = vec![0.0; i.bodies * 13];
    assert_eq!(unsafe { vdcgen_vdc_parameters(vdc.as_mut_ptr(), vdc.len()) }, VDCGEN_OK);
    let wrench = [40.0, -120.0, 15.0, 3.0, -2.0, 8.0];
    let mut worst = 0.0f64;
    for (t, td, tdd) in states() {
        let (y, yw, _) = regressor(&t, &td, &tdd, &wrench);
        let (code, f) = forces_with(&t, &td, &tdd, &wrench, null());
        assert_eq!(code, VDCGEN_OK);
        let lin = linear_form(&y, &pi, &yw);
        let scale = f.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        for (a, b) in lin.iter().zip(&f) {
            worst = worst.max((a - b).abs() / scale);
        }
        // Negative control: 1 % more mass on every body is visible.
        let heavier: Vec<f64> = pi.iter().map(|v| v * 1.01).collect();
        let off = linear_form(&y, &heavier, &yw);
        assert!(off.iter().zip(&f).any(|(a, b)| (a - b).abs() > 1e-4 * scale));
    }
    // Measured worst 3.0e-16 relative (two routes: the recursion, and Y's columns summed).
    eprintln!("Y π + a_wrench vs the forces: {worst:e}");
    assert!(worst <= 1e-13, "Y π + a_wrench vs the forces: {worst:e}");
    // NULL and errors.
    let mut out = vec![0.0; i.regressor_len];
    let h = model::HOME;
    assert_eq!(
        unsafe { vdcgen_regressor(null(), null(), null(), null(), out.as_mut_ptr(), out.len()) },
        VDCGEN_NULL_POINTER
    );
    assert_eq!(
        unsafe { vdcgen_regressor(h.as_ptr(), null(), null(), null(), core::ptr::null_mut(), 0) },
        VDCGEN_NULL_POINTER
    );
    assert_eq!(unsafe { vdcgen_regressor_parameters(core::ptr::null_mut(), 0) }, VDCGEN_NULL_POINTER);
    let mut nan = h;
    nan[0] = f64::NAN;
    assert_eq!(
        unsafe { vdcgen_regressor(nan.as_ptr(), null(), null(), null(), out.as_mut_ptr(), out.len()) },
        VDCGEN_NON_FINITE
    );
    let mut outside = h;
    outside[N - 1] = 5.0;
    assert_eq!(
        unsafe { vdcgen_regressor(outside.as_ptr(), null(), null(), null(), out.as_mut_ptr(), out.len()) },
        VDCGEN_DOMAIN
    );
}

fn workspace_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The numbers of the JSON value of `key` (an array, however nested) in `json`.
fn json_numbers(json: &str, key: &str) -> Vec<f64> {
    let start =
        json.find(&format!("\"{key}\":")).unwrap_or_else(|| panic!("{key} in the JSON")) + key.len() + 3;
    let mut depth = 0;
    let end = start
        + json[start..]
            .char_indices()
            .find(|&(_, c)| {
                depth += match c {
                    '[' => 1,
                    ']' => -1,
                    _ => 0,
                };
                depth == 0
            })
            .expect("end of the array")
            .0;
    json[start..end]
        .split(['[', ']', ','])
        .filter(|w| !w.trim().is_empty())
        .map(|w| w.trim().parse().expect("a number"))
        .collect()
}

/// `vdcgen eval --regressor --json` at a state, or `None` when the program is not built here.
fn cli_regressor(engine: &str, t: &[f64; N], td: &[f64; N], tdd: &[f64; N]) -> Option<String> {
    let exe = std::env::current_exe()
        .ok()?
        .parent()?
        .parent()?
        .join(format!("vdcgen{}", std::env::consts::EXE_SUFFIX));
    if !exe.exists() {
        eprintln!(
            "note: {} not built: the comparison with `vdcgen eval --regressor` is skipped",
            exe.display()
        );
        return None;
    }
    let list = |v: &[f64; N]| v.map(|x| format!("{x:?}")).join(",");
    let out = Command::new(&exe)
        .arg("eval")
        .arg("--model")
        .arg(workspace_root().join("model.yaml"))
        .arg(format!("--theta={}", list(t)))
        .arg(format!("--theta-dot={}", list(td)))
        .arg(format!("--theta-ddot={}", list(tdd)))
        .args(["--engine", engine, "--regressor", "--json"])
        .output()
        .expect("run vdcgen eval");
    assert!(out.status.success(), "vdcgen eval: {}", String::from_utf8_lossy(&out.stderr));
    Some(String::from_utf8(out.stdout).expect("UTF-8 JSON"))
}

#[test]
fn regressor_equals_vdcgen_eval() {
    let mut worst = 0.0f64;
    for (t, td, tdd) in states().into_iter().take(3) {
        let (y, yw, vdc) = regressor(&t, &td, &tdd, &[0.0; 6]);
        let Some(generated) = cli_regressor("generated", &t, &td, &tdd) else { return };
        // The generated engine runs the same generated function: to the bit.
        assert_eq!(json_numbers(&generated, "regressor"), y);
        assert_eq!(json_numbers(&generated, "regressor_wrench_part"), yw);
        assert_eq!(json_numbers(&generated, "vdc_regressor"), vdc);
        assert_eq!(json_numbers(&generated, "regressor_parameters"), model::REGRESSOR_PARAMETERS);
        assert_eq!(json_numbers(&generated, "vdc_parameters"), model::VDC_PARAMETERS.as_flattened());
        // The generic evaluator (another evaluation order of the same recursion).
        let generic = cli_regressor("generic", &t, &td, &tdd).unwrap();
        for (key, ours) in [("regressor", &y), ("regressor_wrench_part", &yw), ("vdc_regressor", &vdc)] {
            let theirs = json_numbers(&generic, key);
            assert_eq!(theirs.len(), ours.len());
            let scale = theirs.iter().fold(1.0f64, |m, v| m.max(v.abs()));
            for (a, b) in theirs.iter().zip(ours.iter()) {
                worst = worst.max((a - b).abs() / scale);
            }
        }
    }
    // Measured worst 0 (bit-identical); bound 1e-12 relative.
    eprintln!("generic vs C regressor: {worst:e}");
    assert!(worst <= 1e-12, "generic vs C regressor: {worst:e}");
}

/// The standard parameters `[m, m c, I_O (xx, xy, yy, xz, yz, zz)]` of a body from its mass,
/// centre of mass and inertia about the centre of mass (by rows): `I_O = I_c + m (|c|² E − c cᵀ)`.
fn standard(mass: f64, c: [f64; 3], ic: [f64; 9]) -> [f64; 10] {
    let io = |r: usize, k: usize| {
        let d = if r == k { c.iter().map(|x| x * x).sum::<f64>() } else { 0.0 };
        ic[3 * r + k] + mass * (d - c[r] * c[k])
    };
    [mass, mass * c[0], mass * c[1], mass * c[2], io(0, 0), io(0, 1), io(1, 1), io(0, 2), io(1, 2), io(2, 2)]
}

#[test]
fn runtime_parameters() {
    let i = info();
    assert_eq!(i.parameters, model::PARAMETERS);
    let mut defaults = vec![f64::NAN; i.parameters];
    assert_eq!(unsafe { vdcgen_default_parameters(defaults.as_mut_ptr(), defaults.len()) }, VDCGEN_OK);
    assert_eq!(defaults, model::DEFAULT_PARAMETERS);
    let mut buf = [0 as core::ffi::c_char; 64];
    let n = buf.len();
    for k in 0..i.parameters {
        assert_eq!(unsafe { vdcgen_name(VDCGEN_NAME_PARAMETER, k, buf.as_mut_ptr(), n) }, VDCGEN_OK);
    }
    assert_eq!(
        unsafe { vdcgen_name(VDCGEN_NAME_PARAMETER, i.parameters, buf.as_mut_ptr(), n) },
        VDCGEN_INVALID_ARGUMENT
    );
    assert_eq!(unsafe { vdcgen_name(VDCGEN_NAME_REGRESSOR_PARAMETER, 0, buf.as_mut_ptr(), n) }, VDCGEN_OK);
    let wrench = [0.0; 6];
    for (t, td, tdd) in states() {
        // NULL and the model's own values: the plain functions' results, to the bit.
        let plain = forces_with(&t, &td, &tdd, &wrench, null());
        assert_eq!(forces_with(&t, &td, &tdd, &wrench, defaults.as_ptr()), plain);
        let mut a = [0.0; A];
        a[..model::CYLINDERS].copy_from_slice(&plain.1);
        let (mut acc_plain, mut acc) = ([0.0; N], [0.0; N]);
        unsafe {
            assert_eq!(
                vdcgen_forward_dynamics(
                    t.as_ptr(),
                    td.as_ptr(),
                    null(),
                    a.as_ptr(),
                    acc_plain.as_mut_ptr(),
                    acc_plain.len()
                ),
                VDCGEN_OK
            );
            let p = defaults.as_ptr();
            assert_eq!(
                vdcgen_forward_dynamics_with_parameters(
                    t.as_ptr(),
                    td.as_ptr(),
                    null(),
                    a.as_ptr(),
                    p,
                    acc.as_mut_ptr(),
                    acc.len()
                ),
                VDCGEN_OK
            );
        }
        assert_eq!(acc, acc_plain);
        // The default model declares no runtime parameters: the rest runs for a library built with
        // VDCGEN_MODEL set to a model that does (measured with `runtime_parameters: { bodies:
        // [tilt_link, end_object] }` appended to model.yaml: worst 4.6e-16 relative).
        if i.parameters == 0 {
            continue;
        }
        // Changed parameters (a heavier body, its centre of mass moved, its inertia scaled) against
        // the regressor's linear form with π from the parallel-axis theorem.
        let mut changed = defaults.clone();
        for body in changed.chunks_mut(13) {
            body[0] *= 1.3;
            body[1] += 0.05;
            body[4..].iter_mut().for_each(|v| *v *= 1.2);
        }
        let (code, f) = forces_with(&t, &td, &tdd, &wrench, changed.as_ptr());
        assert_eq!(code, VDCGEN_OK);
        // The other functions take the same parameters: the evaluation's forces are these, and
        // the mass matrix changes.
        assert_eq!(evaluate_with(&t, &td, &tdd, changed.as_ptr()).0[..model::CYLINDERS], f[..]);
        assert_ne!(
            derivatives_with(&t, &td, &tdd, changed.as_ptr()),
            derivatives_with(&t, &td, &tdd, null())
        );
        let (y, yw, _) = regressor(&t, &td, &tdd, &wrench);
        let mut pi = model::REGRESSOR_PARAMETERS.to_vec();
        for (k, body) in changed.chunks(13).enumerate() {
            let name = model::PARAMETER_NAMES[13 * k].strip_suffix(".mass").expect("body.mass");
            let col = model::REGRESSOR_PARAMETER_NAMES
                .iter()
                .position(|p| *p == format!("{name}.m"))
                .expect("its column");
            let ic: [f64; 9] = body[4..13].try_into().unwrap();
            pi[col..col + 10].copy_from_slice(&standard(body[0], [body[1], body[2], body[3]], ic));
        }
        let lin = linear_form(&y, &pi, &yw);
        let scale = f.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        let worst = lin.iter().zip(&f).map(|(a, b)| (a - b).abs() / scale).fold(0.0, f64::max);
        eprintln!("runtime parameters: Y π' + a_wrench vs the forces at π': {worst:e}");
        assert!(worst <= 1e-13, "{worst:e}");
        // Negative control: the defaults' forces differ.
        assert!(plain.1.iter().zip(&f).any(|(a, b)| (a - b).abs() > 1e-6 * scale));
        let mut bad = changed.clone();
        bad[0] = f64::NAN;
        assert_eq!(forces_with(&t, &td, &tdd, &wrench, bad.as_ptr()).0, VDCGEN_NON_FINITE);
    }
}
