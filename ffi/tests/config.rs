//! Controller configurations and buffer lengths through the C ABI (ABI v3): a sample time of 0,
//! NaN or −1e-3, a NaN or negative gain and a wrong configuration length are refused by
//! `vdcgen_controller_new` with a typed status and a located message, and no handle is made;
//! every buffer-filling function refuses a buffer shorter than its length and writes nothing.
//! The same cases in C (tests/c/bad_config.c) run under valgrind when it is installed.
#![cfg(unix)]

use core::ptr::{null, null_mut};
use std::path::{Path, PathBuf};
use std::process::Command;
use vdcgen_ffi::*;
use vdcgen_generated as model;

const LEN: usize = model::ControllerConfig::LEN;

fn message(config: &[f64]) -> String {
    let mut buf = [0 as core::ffi::c_char; 256];
    let code =
        unsafe { vdcgen_config_error_message(config.as_ptr(), config.len(), buf.as_mut_ptr(), buf.len()) };
    assert_eq!(code, VDCGEN_OK);
    unsafe { core::ffi::CStr::from_ptr(buf.as_ptr()) }.to_str().unwrap().to_string()
}

fn new(config: &[f64]) -> (i32, bool) {
    let mut handle: *mut VdcgenController = std::ptr::dangling_mut();
    let code = unsafe { vdcgen_controller_new(config.as_ptr(), config.len(), &mut handle) };
    let made = !handle.is_null();
    if made {
        unsafe { vdcgen_controller_free(handle) };
    }
    (code, made)
}

#[test]
fn bad_sample_times_and_gains_are_refused_with_the_slot_named() {
    let mut config = [0.0; LEN];
    assert_eq!(unsafe { vdcgen_controller_default_config(config.as_mut_ptr(), LEN) }, VDCGEN_OK);
    // The negative control: the model's configuration is taken.
    assert_eq!(new(&config), (VDCGEN_OK, true));
    assert_eq!(message(&config), "ok");
    let cases: [(usize, f64, &str); 5] = [
        (0, 0.0, "`sample_time`[0] must be positive, found 0"),
        (0, f64::NAN, "`sample_time`[0] is not finite (NaN)"),
        (0, -1e-3, "`sample_time`[0] must be positive, found -0.001"),
        (1, f64::NAN, "`joint_gain`[0] is not finite (NaN)"),
        (2, -5.0, "`joint_gain`[1] must not be negative, found -5"),
    ];
    for (i, value, expected) in cases {
        let mut bad = config;
        bad[i] = value;
        assert_eq!(new(&bad), (VDCGEN_INVALID_CONFIG, false), "{expected}");
        let m = message(&bad);
        assert!(m.contains(expected), "{m}");
    }
    // A wrong length is an invalid argument, located too.
    let (code, made) = {
        let mut handle = null_mut();
        (unsafe { vdcgen_controller_new(config.as_ptr(), LEN - 1, &mut handle) }, !handle.is_null())
    };
    assert_eq!((code, made), (VDCGEN_INVALID_ARGUMENT, false));
    let mut buf = [0 as core::ffi::c_char; 256];
    unsafe { vdcgen_config_error_message(config.as_ptr(), LEN - 1, buf.as_mut_ptr(), buf.len()) };
    let m = unsafe { core::ffi::CStr::from_ptr(buf.as_ptr()) }.to_str().unwrap().to_string();
    assert!(m.contains(&format!("has {} values, expected {LEN}", LEN - 1)), "{m}");
}

#[test]
fn short_buffers_are_refused_and_not_written() {
    // The default configuration, guessed one short: refused, nothing written (it used to write
    // all `controller_config_len` values whatever the caller's buffer).
    let mut config = vec![-7.0; LEN];
    assert_eq!(
        unsafe { vdcgen_controller_default_config(config.as_mut_ptr(), LEN - 1) },
        VDCGEN_BUFFER_TOO_SMALL
    );
    assert!(config.iter().all(|&v| v == -7.0));
    let mut home = vec![-7.0; model::COORDINATES];
    assert_eq!(unsafe { vdcgen_home(home.as_mut_ptr(), model::COORDINATES - 1) }, VDCGEN_BUFFER_TOO_SMALL);
    assert!(home.iter().all(|&v| v == -7.0));
    assert_eq!(unsafe { vdcgen_home(home.as_mut_ptr(), home.len()) }, VDCGEN_OK);
    assert_eq!(home, model::HOME);
    let mut forces = vec![-7.0; model::CYLINDERS];
    let t = model::HOME;
    let short = model::CYLINDERS - 1;
    assert_eq!(
        unsafe { vdcgen_cylinder_forces(t.as_ptr(), null(), null(), null(), forces.as_mut_ptr(), short) },
        VDCGEN_BUFFER_TOO_SMALL
    );
    assert!(forces.iter().all(|&v| v == -7.0));
    assert_eq!(
        unsafe {
            vdcgen_cylinder_forces(t.as_ptr(), null(), null(), null(), forces.as_mut_ptr(), forces.len())
        },
        VDCGEN_OK
    );
    let mut sol = vec![-7.0; 4096];
    let mut info = core::mem::MaybeUninit::<VdcgenModelInfo>::uninit();
    assert_eq!(unsafe { vdcgen_model_info(info.as_mut_ptr()) }, VDCGEN_OK);
    let info = unsafe { info.assume_init() };
    for (f, len) in [
        (vdcgen_evaluate as unsafe extern "C" fn(_, _, _, _, _, _) -> i32, info.solution_len),
        (vdcgen_derivatives, info.derivatives_len),
        (vdcgen_regressor, info.regressor_len),
    ] {
        sol.resize(len, -7.0);
        assert_eq!(
            unsafe { f(t.as_ptr(), null(), null(), null(), sol.as_mut_ptr(), len - 1) },
            VDCGEN_BUFFER_TOO_SMALL
        );
        assert!(sol.iter().all(|&v| v == -7.0));
    }
    let mut tdd = vec![-7.0; model::COORDINATES];
    assert_eq!(
        unsafe { vdcgen_forward_dynamics(t.as_ptr(), null(), null(), forces.as_ptr(), tdd.as_mut_ptr(), 0) },
        VDCGEN_BUFFER_TOO_SMALL
    );
    assert!(tdd.iter().all(|&v| v == -7.0));
}

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("ffi/ in the workspace").to_path_buf()
}

#[test]
fn bad_configurations_in_c_under_valgrind() {
    let exe = std::env::current_exe().unwrap();
    let lib = exe.with_file_name("libvdcgen_ffi.a");
    assert!(lib.exists(), "static library {} not built", lib.display());
    let root = workspace_root();
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("bad_config");
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let compile = Command::new(&cc)
        .args(["-std=c99", "-g", "-Wall", "-Wextra", "-Werror", "-I"])
        .arg(root.join("ffi/include"))
        .arg(root.join("ffi/tests/c/bad_config.c"))
        .arg(&lib)
        .args(["-lm", "-lpthread", "-ldl", "-o"])
        .arg(&out)
        .output()
        .expect("a C compiler (cc) or CC");
    assert!(compile.status.success(), "{}", String::from_utf8_lossy(&compile.stderr));
    let valgrind = Command::new("valgrind").arg("--version").output().is_ok_and(|o| o.status.success());
    let run = if valgrind {
        Command::new("valgrind")
            .args(["--quiet", "--error-exitcode=99", "--leak-check=full", "--errors-for-leak-kinds=definite"])
            .arg(&out)
            .output()
            .unwrap()
    } else {
        eprintln!("valgrind not installed: running bad_config without it");
        Command::new(&out).output().unwrap()
    };
    // valgrind itself dying by a signal before the program printed anything (seen on this
    // machine: SIGSEGV inside valgrind at start-up) says nothing about the program: run it
    // natively then, so that its results are still checked, and say so.
    let run = if run.status.code().is_none() && run.stdout.is_empty() {
        eprintln!(
            "valgrind died by a signal before bad_config printed anything: running it without valgrind"
        );
        Command::new(&out).output().unwrap()
    } else {
        run
    };
    let stdout = String::from_utf8_lossy(&run.stdout).to_string();
    assert!(
        run.status.success(),
        "rc {:?}\n{stdout}\n{}",
        run.status.code(),
        String::from_utf8_lossy(&run.stderr)
    );
    let line = |case: &str| -> Vec<String> {
        let l = stdout
            .lines()
            .find(|l| l.split(' ').next() == Some(case))
            .unwrap_or_else(|| panic!("{case}: {stdout}"));
        l.split(' ').skip(1).map(String::from).collect()
    };
    assert_eq!(line("short_default")[..2], [VDCGEN_BUFFER_TOO_SMALL.to_string(), "-7".into()]);
    assert_eq!(
        line("default")[..2],
        [VDCGEN_OK.to_string(), "-7".into()],
        "the guard past the end is untouched"
    );
    for case in ["sample_time_zero", "sample_time_nan", "sample_time_negative", "gain_nan", "gain_negative"] {
        let l = line(case);
        assert_eq!(l[..2], [VDCGEN_INVALID_CONFIG.to_string(), "null".into()], "{case}: {l:?}");
    }
    assert!(line("sample_time_negative")
        .join(" ")
        .contains("`sample_time`[0] must be positive, found -0.001"));
    assert_eq!(line("wrong_length"), [VDCGEN_INVALID_ARGUMENT.to_string(), "null".into()]);
    assert_eq!(line("good"), [VDCGEN_OK.to_string()]);
    assert_eq!(line("short_command"), [VDCGEN_BUFFER_TOO_SMALL.to_string(), "-7".into()]);
    assert_eq!(line("step"), [VDCGEN_OK.to_string()]);
    assert_eq!(line("short_forces"), [VDCGEN_BUFFER_TOO_SMALL.to_string(), "-7".into()]);
}
