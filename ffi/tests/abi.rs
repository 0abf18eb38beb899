//! The C ABI called from Rust as C would: NULL pointers, short buffers and bad arguments are
//! refused with their codes; derivatives and forward dynamics are the generated functions';
//! controller handles in several threads are independent.

use core::ffi::c_char;
use core::ptr::null;

use vdcgen_ffi::*;
use vdcgen_generated as model;

fn info() -> VdcgenModelInfo {
    let mut i = core::mem::MaybeUninit::uninit();
    assert_eq!(unsafe { vdcgen_model_info(i.as_mut_ptr()) }, VDCGEN_OK);
    unsafe { i.assume_init() }
}

fn text(buf: &[c_char]) -> String {
    let bytes: Vec<u8> = buf.iter().take_while(|c| **c != 0).map(|c| *c as u8).collect();
    String::from_utf8(bytes).expect("UTF-8")
}

#[test]
fn sizes_are_the_models() {
    let i = info();
    assert_eq!(i.abi_version, VDCGEN_ABI_VERSION);
    assert_eq!((i.coordinates, i.cylinders, i.frames), (model::COORDINATES, model::CYLINDERS, model::FRAMES));
    assert_eq!(i.solution_len, core::mem::size_of::<model::Solution>() / 8);
    assert_eq!(i.derivatives_len, core::mem::size_of::<model::Derivatives>() / 8);
    assert_eq!(i.command_len, model::Command::LEN);
    let mut buf = [0 as c_char; 32];
    let n = buf.len();
    assert_eq!(unsafe { vdcgen_name(VDCGEN_NAME_CYLINDER, 0, buf.as_mut_ptr(), n) }, VDCGEN_OK);
    assert_eq!(text(&buf), model::CYLINDER_NAMES[0]);
    assert_eq!(
        unsafe { vdcgen_name(VDCGEN_NAME_CYLINDER, 99, buf.as_mut_ptr(), n) },
        VDCGEN_INVALID_ARGUMENT
    );
    assert_eq!(unsafe { vdcgen_name(42, 0, buf.as_mut_ptr(), n) }, VDCGEN_INVALID_ARGUMENT);
}

#[test]
fn null_pointers_short_buffers_and_codes() {
    let theta = model::HOME;
    let mut out = [0.0; model::CYLINDERS];
    unsafe {
        assert_eq!(
            vdcgen_cylinder_forces(null(), null(), null(), null(), out.as_mut_ptr(), out.len()),
            VDCGEN_NULL_POINTER
        );
        assert_eq!(
            vdcgen_cylinder_forces(theta.as_ptr(), null(), null(), null(), core::ptr::null_mut(), 0),
            VDCGEN_NULL_POINTER
        );
        assert_eq!(vdcgen_model_info(core::ptr::null_mut()), VDCGEN_NULL_POINTER);
        assert_eq!(
            vdcgen_controller_step(core::ptr::null_mut(), null(), null(), out.as_mut_ptr(), out.len()),
            VDCGEN_NULL_POINTER
        );
        assert_eq!(vdcgen_error_message(VDCGEN_OK, core::ptr::null_mut(), 10), VDCGEN_NULL_POINTER);
        vdcgen_controller_free(core::ptr::null_mut());
    }
    // A short buffer keeps what fits, NUL-terminated; zero length writes nothing.
    let mut buf = [1 as c_char; 6];
    assert_eq!(
        unsafe { vdcgen_error_message(VDCGEN_NON_FINITE, buf.as_mut_ptr(), 6) },
        VDCGEN_BUFFER_TOO_SMALL
    );
    assert_eq!(text(&buf), "an in");
    assert_eq!(unsafe { vdcgen_error_message(VDCGEN_OK, buf.as_mut_ptr(), 0) }, VDCGEN_BUFFER_TOO_SMALL);
    // Every code has its own message; unknown codes say so.
    let mut seen = std::collections::HashSet::new();
    for code in 0..=VDCGEN_PANIC {
        let mut b = [0 as c_char; 256];
        assert_eq!(unsafe { vdcgen_error_message(code, b.as_mut_ptr(), 256) }, VDCGEN_OK);
        assert!(seen.insert(text(&b)), "code {code} repeats a message");
    }
    let mut b = [0 as c_char; 256];
    unsafe { vdcgen_error_message(-1, b.as_mut_ptr(), 256) };
    assert_eq!(text(&b), "unknown status code");
    // Outside the strokes: VDCGEN_DOMAIN, with the cylinder named in the located message.
    let far = [model::COORDINATE_RANGES[0][1] + 0.5, theta[1], theta[2]];
    assert_eq!(
        unsafe { vdcgen_cylinder_forces(far.as_ptr(), null(), null(), null(), out.as_mut_ptr(), out.len()) },
        VDCGEN_DOMAIN
    );
    unsafe { vdcgen_state_error_message(far.as_ptr(), null(), null(), null(), b.as_mut_ptr(), 256) };
    let expected =
        model::cylinder_forces(&model::State { theta: far, ..Default::default() }).unwrap_err().to_string();
    assert_eq!(text(&b), expected);
    // The same through the runtime-parameter variant at the model's parameters (NULL), and
    // "ok" at home.
    let mut c = [0 as c_char; 256];
    let params = model::DEFAULT_PARAMETERS;
    for p in [null(), params.as_ptr()] {
        unsafe {
            vdcgen_state_error_message_with_parameters(
                far.as_ptr(),
                null(),
                null(),
                null(),
                p,
                c.as_mut_ptr(),
                256,
            )
        };
        assert_eq!(text(&c), expected);
        unsafe {
            vdcgen_state_error_message_with_parameters(
                theta.as_ptr(),
                null(),
                null(),
                null(),
                p,
                c.as_mut_ptr(),
                256,
            )
        };
        assert_eq!(text(&c), "ok");
    }
}

#[test]
fn derivatives_and_forward_dynamics_are_the_generated_ones() {
    let state = model::State {
        theta: model::HOME,
        theta_dot: [0.1, -0.2, 0.05],
        theta_ddot: [0.3, 0.1, -0.2],
        ..Default::default()
    };
    let i = info();
    let mut flat = vec![0.0; i.derivatives_len];
    assert_eq!(
        unsafe {
            vdcgen_derivatives(
                state.theta.as_ptr(),
                state.theta_dot.as_ptr(),
                state.theta_ddot.as_ptr(),
                state.wrench.as_ptr(),
                flat.as_mut_ptr(),
                flat.len(),
            )
        },
        VDCGEN_OK
    );
    let d = model::derivatives(&state).unwrap();
    let expected: Vec<f64> = [
        d.d_theta.as_flattened(),
        d.d_theta_dot.as_flattened(),
        d.d_theta_ddot.as_flattened(),
        d.actuator_jacobian.as_flattened(),
        d.mass_matrix.as_flattened(),
        &d.bias,
    ]
    .concat();
    assert_eq!(flat, expected);
    // The forces of this motion give its θ̈ back (forward dynamics inverts the recursion).
    let forces = model::cylinder_forces(&state).unwrap();
    let mut tdd = [0.0; model::COORDINATES];
    assert_eq!(
        unsafe {
            vdcgen_forward_dynamics(
                state.theta.as_ptr(),
                state.theta_dot.as_ptr(),
                null(),
                forces.as_ptr(),
                tdd.as_mut_ptr(),
                tdd.len(),
            )
        },
        VDCGEN_OK
    );
    assert_eq!(tdd, model::forward_dynamics(&state, &forces).unwrap());
    // Measured worst 1.3e-15 (rad/s², m/s²); the tolerance is 1e-12 (~1000×).
    assert!(tdd.iter().zip(state.theta_ddot).all(|(a, b)| (a - b).abs() < 1e-12), "{tdd:?}");
}

/// Runs `ticks` controller ticks on its own handle; the last command.
fn run_controller(ticks: usize, amplitude: f64) -> Vec<f64> {
    let i = info();
    let mut handle = core::ptr::null_mut();
    assert_eq!(unsafe { vdcgen_controller_new(null(), 0, &mut handle) }, VDCGEN_OK);
    let (pa, pb) = ([100e5; model::CYLINDERS], [80e5; model::CYLINDERS]);
    // The crane at rest at home, the measurement of every tick.
    let m = VdcgenMeasurement {
        theta: model::HOME.as_ptr(),
        theta_dot: null(),
        pressure_a: pa.as_ptr(),
        pressure_b: pb.as_ptr(),
        supply_pressure: 190e5,
        return_pressure: 10e5,
    };
    let mut command = vec![0.0; i.command_len];
    for k in 0..ticks {
        let mut theta_d = model::HOME;
        theta_d[0] += amplitude * (k as f64 * 1e-3).sin();
        let r = VdcgenReference {
            mode: VDCGEN_REFERENCE_JOINT,
            value: theta_d.as_ptr(),
            rate: null(),
            acceleration: null(),
        };
        assert_eq!(
            unsafe { vdcgen_controller_step(handle, &m, &r, command.as_mut_ptr(), command.len()) },
            VDCGEN_OK
        );
    }
    let bad = VdcgenReference { mode: 7, value: model::HOME.as_ptr(), rate: null(), acceleration: null() };
    let mut scratch = vec![0.0; i.command_len];
    assert_eq!(
        unsafe { vdcgen_controller_step(handle, &m, &bad, scratch.as_mut_ptr(), scratch.len()) },
        VDCGEN_INVALID_ARGUMENT
    );
    unsafe { vdcgen_controller_free(handle) };
    command
}

#[test]
fn controller_handles_are_independent_across_threads() {
    // Sequential runs first, then the same runs at once in threads: each thread's result is its
    // sequential one (no state shared between handles). Different amplitudes give different
    // commands, so a shared state would show.
    let amplitudes = [0.0, 0.02, 0.05, 0.1];
    let sequential: Vec<_> = amplitudes.iter().map(|a| run_controller(200, *a)).collect();
    assert_ne!(sequential[1], sequential[3]);
    let threads: Vec<_> = amplitudes
        .iter()
        .map(|a| {
            let a = *a;
            std::thread::spawn(move || run_controller(200, a))
        })
        .collect();
    for (t, s) in threads.into_iter().zip(&sequential) {
        assert_eq!(&t.join().unwrap(), s);
    }
}

/// Degrees given for radians: θ = [45, −90, 0.5] wraps modulo 2π onto angles where the strokes
/// fit; `vdcgen_cylinder_forces` returned status 0 and plausible forces. Now the domain status,
/// and the located message names the coordinate and the likely mistake.
#[test]
fn degrees_given_for_radians_are_a_domain_error() {
    let theta = [45.0, -90.0, 0.5];
    let mut out = [0.0; model::CYLINDERS];
    let status = unsafe {
        vdcgen_cylinder_forces(theta.as_ptr(), null(), null(), null(), out.as_mut_ptr(), out.len())
    };
    assert_eq!(status, VDCGEN_DOMAIN);
    let mut b = [0 as c_char; 256];
    unsafe { vdcgen_state_error_message(theta.as_ptr(), null(), null(), null(), b.as_mut_ptr(), 256) };
    let m = text(&b);
    assert!(m.starts_with("coordinate `theta1` = 45 rad is outside its range"), "{m}");
    assert!(m.ends_with("did you give degrees? 45° is 0.7854 rad"), "{m}");
    // Negative control: in radians, the forces.
    let theta = [45f64.to_radians(), -90f64.to_radians(), 0.5];
    let status = unsafe {
        vdcgen_cylinder_forces(theta.as_ptr(), null(), null(), null(), out.as_mut_ptr(), out.len())
    };
    assert_eq!(status, VDCGEN_OK);
}
