//! Model information and the model functions: cylinder forces, the full evaluation (flat),
//! derivatives (flat), forward dynamics.

use core::ffi::c_char;

use vdcgen_generated as model;

use crate::status::{
    domain_code, guard, write_text, VDCGEN_ABI_VERSION, VDCGEN_BUFFER_TOO_SMALL, VDCGEN_INVALID_ARGUMENT,
    VDCGEN_NULL_POINTER, VDCGEN_OK,
};

/// The sizes of the compiled-in model: the lengths of every array the functions read or write.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct VdcgenModelInfo {
    /// [`VDCGEN_ABI_VERSION`](crate::VDCGEN_ABI_VERSION) of the library (compare with the header's).
    pub abi_version: u32,
    /// Fingerprint of the model (its numbers and names).
    pub fingerprint: u64,
    /// Independent coordinates θ (length of `theta`, `theta_dot`, `theta_ddot`).
    pub coordinates: usize,
    /// Cylinders (length of the cylinder forces).
    pub cylinders: usize,
    /// Directly driven joints.
    pub drives: usize,
    /// Actuators: cylinders, then drives (length of forward dynamics' `actuators`).
    pub actuators: usize,
    /// Frames of the recursion.
    pub frames: usize,
    /// Length of the flat evaluation ([`vdcgen_evaluate`](crate::vdcgen_evaluate), layout [`VdcgenSolutionLayout`](crate::VdcgenSolutionLayout)).
    pub solution_len: usize,
    /// Length of the flat derivatives ([`vdcgen_derivatives`](crate::vdcgen_derivatives)).
    pub derivatives_len: usize,
    /// Length of the flat controller configuration ([`vdcgen_controller_default_config`](crate::vdcgen_controller_default_config)).
    pub controller_config_len: usize,
    /// Length of the flat controller command ([`vdcgen_controller_step`](crate::vdcgen_controller_step)).
    pub command_len: usize,
    /// Runtime parameters (the model's `runtime_parameters:`, 13 per body; 0 without them):
    /// the length of `parameters` of the `*_with_parameters` functions.
    pub parameters: usize,
    /// Bodies (of the VDC regressor, model order).
    pub bodies: usize,
    /// Standard parameters `π` of the regressor (10 per body).
    pub regressor_parameters: usize,
    /// Length of the flat regressor ([`vdcgen_regressor`](crate::vdcgen_regressor)):
    /// `actuators × regressor_parameters + actuators + bodies × 6 × 13`.
    pub regressor_len: usize,
}

/// Offsets (in `double`s) of the fields in the flat evaluation, and its length. Per-frame blocks
/// are frame-major (`velocity[frame * 6 + k]`), rotations row-major per frame (frame to world).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct VdcgenSolutionLayout {
    /// Cylinder forces, N (positive pushes the rod out): `cylinders` values.
    pub actuator_forces: usize,
    /// Drive torques, N·m: `drives` values.
    pub actuator_torques: usize,
    /// Cylinder strokes, m: `cylinders`.
    pub strokes: usize,
    /// Stroke rates, m/s: `cylinders`.
    pub stroke_rates: usize,
    /// Stroke accelerations, m/s²: `cylinders`.
    pub stroke_accelerations: usize,
    /// Velocity `[v; ω]` of every frame in its own coordinates: `frames × 6`.
    pub velocity: usize,
    /// Its time derivative: `frames × 6`.
    pub acceleration: usize,
    /// Force `[f; m]` the parent side exerts on every frame: `frames × 6`.
    pub force: usize,
    /// World position of every frame's origin, m: `frames × 3`.
    pub position: usize,
    /// World rotation of every frame, by rows: `frames × 9`.
    pub rotation: usize,
    /// The ground's reaction on the base (world, about the origin): 6.
    pub base_reaction: usize,
    /// Total length (= `VdcgenModelInfo::solution_len`).
    pub len: usize,
}

const A: usize = model::ACTUATORS;
const N: usize = model::COORDINATES;
const C: usize = model::CYLINDERS;
const F: usize = model::FRAMES;

/// The flat evaluation's layout: the field order of `vdcgen_generated::Solution`.
const SOLUTION_LAYOUT: VdcgenSolutionLayout = {
    let actuator_torques = C;
    let strokes = actuator_torques + model::DRIVES;
    let stroke_rates = strokes + C;
    let stroke_accelerations = stroke_rates + C;
    let velocity = stroke_accelerations + C;
    let acceleration = velocity + 6 * F;
    let force = acceleration + 6 * F;
    let position = force + 6 * F;
    let rotation = position + 3 * F;
    let base_reaction = rotation + 9 * F;
    VdcgenSolutionLayout {
        actuator_forces: 0,
        actuator_torques,
        strokes,
        stroke_rates,
        stroke_accelerations,
        velocity,
        acceleration,
        force,
        position,
        rotation,
        base_reaction,
        len: base_reaction + 6,
    }
};

/// The flat derivatives: `d_theta`, `d_theta_dot`, `d_theta_ddot`, `actuator_jacobian` (each
/// `actuators × coordinates`, row-major), `mass_matrix` (`coordinates²`), `bias` (`coordinates`).
const DERIVATIVES_LEN: usize = 4 * A * N + N * N + N;

/// Bodies of the VDC regressor.
const BODIES: usize = model::VDC_PARAMETERS.len();
/// Standard parameters of the regressor.
const P: usize = model::REGRESSOR_PARAMETERS.len();
/// Length of the flat regressor: `Y` (`actuators × P`), `a_wrench` (`actuators`), the VDC
/// regressor (`bodies × 6 × 13`).
pub(crate) const REGRESSOR_LEN: usize = model::ACTUATORS * P + model::ACTUATORS + BODIES * 6 * 13;

/// Copies `N` values from `p` (NULL: `None`).
///
/// # Safety
/// `p` is NULL or valid for `K` reads.
pub(crate) unsafe fn read<const K: usize>(p: *const f64) -> Option<[f64; K]> {
    if p.is_null() {
        return None;
    }
    let mut out = [0.0; K];
    // SAFETY: the caller gives `K` readable values at `p`.
    out.copy_from_slice(unsafe { core::slice::from_raw_parts(p, K) });
    Some(out)
}

/// Copies `values` to `p` (which the caller has checked for NULL).
///
/// # Safety
/// `p` is valid for `values.len()` writes.
pub(crate) unsafe fn write(p: *mut f64, values: &[f64]) {
    // SAFETY: the caller gives `values.len()` writable values at `p`.
    unsafe { core::slice::from_raw_parts_mut(p, values.len()) }.copy_from_slice(values);
}

/// Copies the blocks one after the other to `p` (which the caller has checked for NULL).
///
/// # Safety
/// `p` is valid for the blocks' total length of writes.
pub(crate) unsafe fn write_blocks(p: *mut f64, blocks: &[&[f64]]) {
    let mut offset = 0;
    for values in blocks {
        // SAFETY: the caller gives the total length; `offset + values.len()` is inside it.
        unsafe { write(p.add(offset), values) };
        offset += values.len();
    }
}

/// The guarded body of the functions that write constants of the model: `values` to `out`, or
/// [`VDCGEN_NULL_POINTER`](crate::VDCGEN_NULL_POINTER), or [`VDCGEN_BUFFER_TOO_SMALL`](crate::VDCGEN_BUFFER_TOO_SMALL)
/// when `out_len < values.len()` (nothing written).
///
/// # Safety
/// `out` is NULL or valid for `out_len` writes.
pub(crate) unsafe fn write_constant(out: *mut f64, out_len: usize, values: &[f64]) -> i32 {
    guard(|| {
        if out.is_null() {
            return VDCGEN_NULL_POINTER;
        }
        if out_len < values.len() {
            return VDCGEN_BUFFER_TOO_SMALL;
        }
        // SAFETY: contract.
        unsafe { write(out, values) };
        VDCGEN_OK
    })
}

/// The state of `theta` (required) and the optional rates, accelerations, wrench (NULL:
/// zeros) and runtime parameters (NULL: the model's values).
///
/// # Safety
/// Each pointer is NULL or valid for its length.
pub(crate) unsafe fn state(
    theta: *const f64,
    theta_dot: *const f64,
    theta_ddot: *const f64,
    wrench: *const f64,
    parameters: *const f64,
) -> Option<model::State> {
    // SAFETY: forwarded contract.
    unsafe {
        Some(model::State {
            theta: read::<N>(theta)?,
            theta_dot: read::<N>(theta_dot).unwrap_or([0.0; N]),
            theta_ddot: read::<N>(theta_ddot).unwrap_or([0.0; N]),
            wrench: read::<6>(wrench).unwrap_or([0.0; 6]),
            parameters: read::<{ model::PARAMETERS }>(parameters).unwrap_or(model::DEFAULT_PARAMETERS),
        })
    }
}

/// The guarded body of the state functions: the state of `inputs` (`theta`, `theta_dot`,
/// `theta_ddot`, `wrench`, `parameters`, as [`state`]), NULL checks, the output's length
/// (`out_len` at least `needed`, else [`VDCGEN_BUFFER_TOO_SMALL`](crate::VDCGEN_BUFFER_TOO_SMALL)
/// before anything is computed or written), then `f` (which writes to `out`), its error as a
/// status code.
///
/// # Safety
/// Each input is NULL or valid for its length.
pub(crate) unsafe fn with_state(
    inputs: [*const f64; 5],
    (out, out_len, needed): (*mut f64, usize, usize),
    f: impl FnOnce(&model::State) -> Result<(), model::DomainError>,
) -> i32 {
    let [theta, theta_dot, theta_ddot, wrench, parameters] = inputs;
    guard(|| {
        // SAFETY: forwarded contract.
        let Some(s) = (unsafe { state(theta, theta_dot, theta_ddot, wrench, parameters) }) else {
            return VDCGEN_NULL_POINTER;
        };
        if out.is_null() {
            return VDCGEN_NULL_POINTER;
        }
        if out_len < needed {
            return VDCGEN_BUFFER_TOO_SMALL;
        }
        match f(&s) {
            Ok(()) => VDCGEN_OK,
            Err(e) => domain_code(&e),
        }
    })
}

/// Fills `*out` with the model's sizes. Returns [`VDCGEN_OK`](crate::VDCGEN_OK) or [`VDCGEN_NULL_POINTER`](crate::VDCGEN_NULL_POINTER).
///
/// # Safety
/// `out` is NULL or valid for writing one [`VdcgenModelInfo`](crate::VdcgenModelInfo).
#[no_mangle]
pub unsafe extern "C" fn vdcgen_model_info(out: *mut VdcgenModelInfo) -> i32 {
    guard(|| {
        if out.is_null() {
            return VDCGEN_NULL_POINTER;
        }
        let info = VdcgenModelInfo {
            abi_version: VDCGEN_ABI_VERSION,
            fingerprint: model::MODEL_FINGERPRINT,
            coordinates: N,
            cylinders: C,
            drives: model::DRIVES,
            actuators: A,
            frames: F,
            solution_len: SOLUTION_LAYOUT.len,
            derivatives_len: DERIVATIVES_LEN,
            controller_config_len: model::ControllerConfig::LEN,
            command_len: model::Command::LEN,
            parameters: model::PARAMETERS,
            bodies: BODIES,
            regressor_parameters: P,
            regressor_len: REGRESSOR_LEN,
        };
        // SAFETY: `out` is valid for one write (contract) and not NULL.
        unsafe { out.write(info) };
        VDCGEN_OK
    })
}

/// Fills `*out` with the offsets of the flat evaluation ([`vdcgen_evaluate`](crate::vdcgen_evaluate)).
///
/// # Safety
/// `out` is NULL or valid for writing one [`VdcgenSolutionLayout`](crate::VdcgenSolutionLayout).
#[no_mangle]
pub unsafe extern "C" fn vdcgen_solution_layout(out: *mut VdcgenSolutionLayout) -> i32 {
    guard(|| {
        if out.is_null() {
            return VDCGEN_NULL_POINTER;
        }
        // SAFETY: `out` is valid for one write (contract) and not NULL.
        unsafe { out.write(SOLUTION_LAYOUT) };
        VDCGEN_OK
    })
}

/// Name kind for [`vdcgen_name`](crate::vdcgen_name): the model's name (index 0).
pub const VDCGEN_NAME_MODEL: i32 = 0;
/// Name kind: a coordinate (`coordinates` of them).
pub const VDCGEN_NAME_COORDINATE: i32 = 1;
/// Name kind: a cylinder (`cylinders`).
pub const VDCGEN_NAME_CYLINDER: i32 = 2;
/// Name kind: an actuator (`actuators`: cylinders, then drives).
pub const VDCGEN_NAME_ACTUATOR: i32 = 3;
/// Name kind: a frame (`frames`).
pub const VDCGEN_NAME_FRAME: i32 = 4;
/// Name kind: a runtime parameter (`parameters`: `body.mass`, `body.com.x`, …, `body.inertia.zz`).
pub const VDCGEN_NAME_PARAMETER: i32 = 5;
/// Name kind: a standard parameter of the regressor (`regressor_parameters`: `body.m`,
/// `body.m_cx`, …).
pub const VDCGEN_NAME_REGRESSOR_PARAMETER: i32 = 6;

/// Writes name `index` of `kind` (`VDCGEN_NAME_*`) into `buf` (`len` bytes with the NUL).
/// Returns [`VDCGEN_OK`](crate::VDCGEN_OK), [`VDCGEN_INVALID_ARGUMENT`](crate::VDCGEN_INVALID_ARGUMENT) (kind or index out of range),
/// [`VDCGEN_BUFFER_TOO_SMALL`](crate::VDCGEN_BUFFER_TOO_SMALL) or [`VDCGEN_NULL_POINTER`](crate::VDCGEN_NULL_POINTER).
///
/// # Safety
/// `buf` is NULL or valid for `len` bytes.
#[no_mangle]
pub unsafe extern "C" fn vdcgen_name(kind: i32, index: usize, buf: *mut c_char, len: usize) -> i32 {
    guard(|| {
        let names: &[&str] = match kind {
            VDCGEN_NAME_MODEL => &[model::MODEL_NAME],
            VDCGEN_NAME_COORDINATE => &model::COORDINATE_NAMES,
            VDCGEN_NAME_CYLINDER => &model::CYLINDER_NAMES,
            VDCGEN_NAME_ACTUATOR => &model::ACTUATOR_NAMES,
            VDCGEN_NAME_FRAME => &model::FRAME_NAMES,
            VDCGEN_NAME_PARAMETER => &model::PARAMETER_NAMES,
            VDCGEN_NAME_REGRESSOR_PARAMETER => &model::REGRESSOR_PARAMETER_NAMES,
            _ => return VDCGEN_INVALID_ARGUMENT,
        };
        match names.get(index) {
            // SAFETY: forwarded contract.
            Some(name) => unsafe { write_text(name, buf, len) },
            None => VDCGEN_INVALID_ARGUMENT,
        }
    })
}

/// Writes the home configuration (`coordinates` values) to `out`.
///
/// # Safety
/// `out` is NULL or valid for `out_len` writes.
#[no_mangle]
pub unsafe extern "C" fn vdcgen_home(out: *mut f64, out_len: usize) -> i32 {
    // SAFETY: forwarded contract.
    unsafe { write_constant(out, out_len, &model::HOME) }
}

/// Writes the model file's values of the runtime parameters (`parameters` values; none when the
/// model declares no `runtime_parameters:`) to `out`.
///
/// # Safety
/// `out` is NULL or valid for `out_len` writes.
#[no_mangle]
pub unsafe extern "C" fn vdcgen_default_parameters(out: *mut f64, out_len: usize) -> i32 {
    // SAFETY: forwarded contract.
    unsafe { write_constant(out, out_len, &model::DEFAULT_PARAMETERS) }
}

/// The cylinder forces, N (`cylinders` values, positive pushes the rod out), that hold the
/// motion `theta`, `theta_dot`, `theta_ddot` (`coordinates` values each) against the wrench the
/// end effector exerts (`[f; m]`, 6 values, in its frame). `theta_dot`, `theta_ddot` and
/// `wrench` may be NULL (zeros); `theta` and `out` may not. On an error `out` is not written.
/// At the model's runtime parameters (see [`vdcgen_cylinder_forces_with_parameters`](crate::vdcgen_cylinder_forces_with_parameters)).
///
/// # Safety
/// Each pointer is NULL or valid for its length.
#[no_mangle]
pub unsafe extern "C" fn vdcgen_cylinder_forces(
    theta: *const f64,
    theta_dot: *const f64,
    theta_ddot: *const f64,
    wrench: *const f64,
    out: *mut f64,
    out_len: usize,
) -> i32 {
    // SAFETY: forwarded contract.
    unsafe {
        vdcgen_cylinder_forces_with_parameters(
            theta,
            theta_dot,
            theta_ddot,
            wrench,
            core::ptr::null(),
            out,
            out_len,
        )
    }
}

/// [`vdcgen_cylinder_forces`](crate::vdcgen_cylinder_forces) with the runtime parameters `parameters` (`parameters` values of
/// [`VdcgenModelInfo`](crate::VdcgenModelInfo), names by [`VDCGEN_NAME_PARAMETER`](crate::VDCGEN_NAME_PARAMETER): per runtime body its mass, centre of
/// mass x, y, z and inertia about it by rows; NULL: the model's values,
/// [`vdcgen_default_parameters`](crate::vdcgen_default_parameters)). A parameter that is not finite is [`VDCGEN_NON_FINITE`](crate::VDCGEN_NON_FINITE).
///
/// # Safety
/// Each pointer is NULL or valid for its length.
#[no_mangle]
pub unsafe extern "C" fn vdcgen_cylinder_forces_with_parameters(
    theta: *const f64,
    theta_dot: *const f64,
    theta_ddot: *const f64,
    wrench: *const f64,
    parameters: *const f64,
    out: *mut f64,
    out_len: usize,
) -> i32 {
    let body = |s: &model::State| {
        let f = model::cylinder_forces(s)?;
        // SAFETY: contract (`cylinders` values).
        unsafe { write(out, &f) };
        Ok(())
    };
    // SAFETY: forwarded contract.
    unsafe { with_state([theta, theta_dot, theta_ddot, wrench, parameters], (out, out_len, C), body) }
}

/// Everything the recursion computes at the state (arguments as [`vdcgen_cylinder_forces`](crate::vdcgen_cylinder_forces)),
/// written flat to `out` (`solution_len` values, offsets by [`vdcgen_solution_layout`](crate::vdcgen_solution_layout)).
///
/// # Safety
/// Each pointer is NULL or valid for its length.
#[no_mangle]
pub unsafe extern "C" fn vdcgen_evaluate(
    theta: *const f64,
    theta_dot: *const f64,
    theta_ddot: *const f64,
    wrench: *const f64,
    out: *mut f64,
    out_len: usize,
) -> i32 {
    // SAFETY: forwarded contract.
    unsafe {
        vdcgen_evaluate_with_parameters(theta, theta_dot, theta_ddot, wrench, core::ptr::null(), out, out_len)
    }
}

/// [`vdcgen_evaluate`](crate::vdcgen_evaluate) with runtime parameters (as [`vdcgen_cylinder_forces_with_parameters`](crate::vdcgen_cylinder_forces_with_parameters)).
///
/// # Safety
/// Each pointer is NULL or valid for its length.
#[no_mangle]
pub unsafe extern "C" fn vdcgen_evaluate_with_parameters(
    theta: *const f64,
    theta_dot: *const f64,
    theta_ddot: *const f64,
    wrench: *const f64,
    parameters: *const f64,
    out: *mut f64,
    out_len: usize,
) -> i32 {
    let body = |s: &model::State| {
        let mut sol = model::Solution::ZERO;
        model::evaluate_into(s, &mut sol)?;
        let l = SOLUTION_LAYOUT;
        let blocks: [(usize, &[f64]); 11] = [
            (l.actuator_forces, &sol.actuator_forces),
            (l.actuator_torques, &sol.actuator_torques),
            (l.strokes, &sol.strokes),
            (l.stroke_rates, &sol.stroke_rates),
            (l.stroke_accelerations, &sol.stroke_accelerations),
            (l.velocity, sol.velocity.as_flattened()),
            (l.acceleration, sol.acceleration.as_flattened()),
            (l.force, sol.force.as_flattened()),
            (l.position, sol.position.as_flattened()),
            (l.rotation, sol.rotation.as_flattened().as_flattened()),
            (l.base_reaction, &sol.base_reaction),
        ];
        for (offset, values) in blocks {
            // SAFETY: contract (`solution_len` values), offsets inside it by construction.
            unsafe { write(out.add(offset), values) };
        }
        Ok(())
    };
    // SAFETY: forwarded contract.
    unsafe {
        with_state(
            [theta, theta_dot, theta_ddot, wrench, parameters],
            (out, out_len, SOLUTION_LAYOUT.len),
            body,
        )
    }
}

/// The derivatives at the state (arguments as [`vdcgen_cylinder_forces`](crate::vdcgen_cylinder_forces)), written flat to
/// `out` (`derivatives_len` values): `∂a/∂θ`, `∂a/∂θ̇`, `∂a/∂θ̈`, the actuator Jacobian `J`
/// (each `actuators × coordinates`, row-major), the mass matrix `M` (`coordinates²`,
/// row-major) and the bias `h` (`coordinates`), with `Jᵀ a = M θ̈ + h`.
///
/// # Safety
/// Each pointer is NULL or valid for its length.
#[no_mangle]
pub unsafe extern "C" fn vdcgen_derivatives(
    theta: *const f64,
    theta_dot: *const f64,
    theta_ddot: *const f64,
    wrench: *const f64,
    out: *mut f64,
    out_len: usize,
) -> i32 {
    // SAFETY: forwarded contract.
    unsafe {
        vdcgen_derivatives_with_parameters(
            theta,
            theta_dot,
            theta_ddot,
            wrench,
            core::ptr::null(),
            out,
            out_len,
        )
    }
}

/// [`vdcgen_derivatives`](crate::vdcgen_derivatives) with runtime parameters (as [`vdcgen_cylinder_forces_with_parameters`](crate::vdcgen_cylinder_forces_with_parameters)).
///
/// # Safety
/// Each pointer is NULL or valid for its length.
#[no_mangle]
pub unsafe extern "C" fn vdcgen_derivatives_with_parameters(
    theta: *const f64,
    theta_dot: *const f64,
    theta_ddot: *const f64,
    wrench: *const f64,
    parameters: *const f64,
    out: *mut f64,
    out_len: usize,
) -> i32 {
    let body = |s: &model::State| {
        let d = model::derivatives(s)?;
        let blocks: [&[f64]; 6] = [
            d.d_theta.as_flattened(),
            d.d_theta_dot.as_flattened(),
            d.d_theta_ddot.as_flattened(),
            d.actuator_jacobian.as_flattened(),
            d.mass_matrix.as_flattened(),
            &d.bias,
        ];
        // SAFETY: contract (`derivatives_len` values); the blocks sum to it.
        unsafe { write_blocks(out, &blocks) };
        Ok(())
    };
    // SAFETY: forwarded contract.
    unsafe {
        with_state([theta, theta_dot, theta_ddot, wrench, parameters], (out, out_len, DERIVATIVES_LEN), body)
    }
}

/// Forward dynamics: the accelerations θ̈ (`coordinates` values, to `theta_ddot_out`) that the
/// actuator outputs `actuators` (`actuators` values: cylinder forces in N, then drive torques
/// in N·m) and the wrench produce at `theta`, `theta_dot`. `theta_dot` and `wrench` may be
/// NULL (zeros).
///
/// # Safety
/// Each pointer is NULL or valid for its length.
#[no_mangle]
pub unsafe extern "C" fn vdcgen_forward_dynamics(
    theta: *const f64,
    theta_dot: *const f64,
    wrench: *const f64,
    actuators: *const f64,
    theta_ddot_out: *mut f64,
    out_len: usize,
) -> i32 {
    // SAFETY: forwarded contract.
    unsafe {
        vdcgen_forward_dynamics_with_parameters(
            theta,
            theta_dot,
            wrench,
            actuators,
            core::ptr::null(),
            theta_ddot_out,
            out_len,
        )
    }
}

/// [`vdcgen_forward_dynamics`](crate::vdcgen_forward_dynamics) with runtime parameters (as [`vdcgen_cylinder_forces_with_parameters`](crate::vdcgen_cylinder_forces_with_parameters)).
///
/// # Safety
/// Each pointer is NULL or valid for its length.
#[no_mangle]
pub unsafe extern "C" fn vdcgen_forward_dynamics_with_parameters(
    theta: *const f64,
    theta_dot: *const f64,
    wrench: *const f64,
    actuators: *const f64,
    parameters: *const f64,
    theta_ddot_out: *mut f64,
    out_len: usize,
) -> i32 {
    guard(|| {
        // SAFETY: forwarded contract.
        let (Some(s), Some(a)) = (unsafe {
            (state(theta, theta_dot, core::ptr::null(), wrench, parameters), read::<A>(actuators))
        }) else {
            return VDCGEN_NULL_POINTER;
        };
        if theta_ddot_out.is_null() {
            return VDCGEN_NULL_POINTER;
        }
        if out_len < N {
            return VDCGEN_BUFFER_TOO_SMALL;
        }
        match model::forward_dynamics(&s, &a) {
            Ok(tdd) => {
                // SAFETY: contract.
                unsafe { write(theta_ddot_out, &tdd) };
                VDCGEN_OK
            }
            Err(e) => domain_code(&e),
        }
    })
}

/// Writes the located message of the state's error (which value is not finite, which cylinder
/// leaves its stroke; arguments as [`vdcgen_cylinder_forces`](crate::vdcgen_cylinder_forces)) into `buf` (`len` bytes with the
/// NUL), or `"ok"` when the cylinder forces can be computed. Returns the status of writing.
///
/// # Safety
/// Each pointer is NULL or valid for its length.
#[no_mangle]
pub unsafe extern "C" fn vdcgen_state_error_message(
    theta: *const f64,
    theta_dot: *const f64,
    theta_ddot: *const f64,
    wrench: *const f64,
    buf: *mut c_char,
    len: usize,
) -> i32 {
    // SAFETY: forwarded contract.
    unsafe {
        vdcgen_state_error_message_with_parameters(
            theta,
            theta_dot,
            theta_ddot,
            wrench,
            core::ptr::null(),
            buf,
            len,
        )
    }
}

/// [`vdcgen_state_error_message`](crate::vdcgen_state_error_message) at the runtime parameters `parameters` (as
/// [`vdcgen_cylinder_forces_with_parameters`](crate::vdcgen_cylinder_forces_with_parameters); NULL: the model's): a parameter that is not
/// finite is named.
///
/// # Safety
/// Each pointer is NULL or valid for its length.
#[no_mangle]
pub unsafe extern "C" fn vdcgen_state_error_message_with_parameters(
    theta: *const f64,
    theta_dot: *const f64,
    theta_ddot: *const f64,
    wrench: *const f64,
    parameters: *const f64,
    buf: *mut c_char,
    len: usize,
) -> i32 {
    guard(|| {
        // SAFETY: forwarded contract.
        let Some(s) = (unsafe { state(theta, theta_dot, theta_ddot, wrench, parameters) }) else {
            return VDCGEN_NULL_POINTER;
        };
        // SAFETY: forwarded contract.
        match model::cylinder_forces(&s) {
            Ok(_) => unsafe { write_text(&"ok", buf, len) },
            Err(e) => unsafe { write_text(&e, buf, len) },
        }
    })
}
