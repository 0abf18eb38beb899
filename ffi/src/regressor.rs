//! The identification regressor (`a = Y π + a_wrench`), its standard parameters `π` and the 13
//! VDC parameters of every body, flat.

use vdcgen_generated as model;

use crate::dynamics::{with_state, write_blocks, write_constant, REGRESSOR_LEN};

/// The identification regressor at the state (arguments as [`vdcgen_cylinder_forces`](crate::vdcgen_cylinder_forces)),
/// written flat to `out` (`regressor_len` values): `Y` (`actuators × regressor_parameters`,
/// row-major: rows cylinders then drives, columns [`VDCGEN_NAME_REGRESSOR_PARAMETER`](crate::VDCGEN_NAME_REGRESSOR_PARAMETER) order),
/// then `a_wrench` (`actuators`: the outputs of the massless mechanism under the wrench), then
/// the VDC regressor `Y_A` of every body at the measured motion (`bodies × 6 × 13`, rows
/// `[f; m]` in the body frame, columns the 13 VDC parameters). With the model's `π`
/// ([`vdcgen_regressor_parameters`](crate::vdcgen_regressor_parameters)), `Y π + a_wrench` is [`vdcgen_cylinder_forces`](crate::vdcgen_cylinder_forces) (then
/// the drive torques). `Y` does not depend on the runtime parameters.
///
/// # Safety
/// Each pointer is NULL or valid for its length.
#[no_mangle]
pub unsafe extern "C" fn vdcgen_regressor(
    theta: *const f64,
    theta_dot: *const f64,
    theta_ddot: *const f64,
    wrench: *const f64,
    out: *mut f64,
    out_len: usize,
) -> i32 {
    let body = |s: &model::State| {
        let r = model::regressor(s)?;
        let blocks: [&[f64]; 3] =
            [r.matrix.as_flattened(), &r.wrench_part, r.vdc.as_flattened().as_flattened()];
        // SAFETY: contract (`regressor_len` values); the blocks sum to it.
        unsafe { write_blocks(out, &blocks) };
        Ok(())
    };
    // SAFETY: forwarded contract.
    unsafe {
        with_state(
            [theta, theta_dot, theta_ddot, wrench, core::ptr::null()],
            (out, out_len, REGRESSOR_LEN),
            body,
        )
    }
}

/// Writes the model's standard parameters `π` (`regressor_parameters` values: per body `m`,
/// `m·c` (x, y, z), the inertia about the body frame's origin Ixx, Ixy, Iyy, Ixz, Iyz, Izz) to
/// `out`.
///
/// # Safety
/// `out` is NULL or valid for `out_len` writes.
#[no_mangle]
pub unsafe extern "C" fn vdcgen_regressor_parameters(out: *mut f64, out_len: usize) -> i32 {
    // SAFETY: forwarded contract.
    unsafe { write_constant(out, out_len, &model::REGRESSOR_PARAMETERS) }
}

/// Writes the model's 13 VDC parameters of every body (`bodies × 13`, vdc-control.md §5 order:
/// `m, m rx, m ry, m rz, m rx², m ry², m rz², m rx ry − Ixy, m rx rz − Ixz, m ry rz − Iyz, Ixx,
/// Iyy, Izz`) to `out`: `Y_A θ_A` of [`vdcgen_regressor`](crate::vdcgen_regressor) is the body's net force.
///
/// # Safety
/// `out` is NULL or valid for `out_len` writes.
#[no_mangle]
pub unsafe extern "C" fn vdcgen_vdc_parameters(out: *mut f64, out_len: usize) -> i32 {
    // SAFETY: forwarded contract.
    unsafe { write_constant(out, out_len, model::VDC_PARAMETERS.as_flattened()) }
}
