//! The online payload weigher behind an opaque handle the caller owns (docs/weighing.md): new,
//! update every tick, estimate, reset, free.

use vdcgen_generated as model;
use vdcgen_runtime::weigh::{WeighError, WeigherOptions};

use crate::dynamics::read;
use crate::status::{
    domain_code, guard, VDCGEN_INVALID_ARGUMENT, VDCGEN_NON_FINITE, VDCGEN_NULL_POINTER, VDCGEN_OK,
};

/// An online payload weigher on the compiled-in model. Opaque: made by
/// [`vdcgen_weigher_new`](crate::vdcgen_weigher_new), released by
/// [`vdcgen_weigher_free`](crate::vdcgen_weigher_free). A handle may move between threads but
/// must not be used by two at once.
pub struct VdcgenWeigher {
    weigher: model::Weigher,
}

/// The weigher's estimate: the payload's mass and centre of mass (end-effector axes) with their
/// standard deviations; NaN for a component the motion has not determined.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct VdcgenWeighEstimate {
    /// Mass, kg.
    pub mass: f64,
    /// Its standard deviation, kg.
    pub mass_sigma: f64,
    /// Centre of mass, m.
    pub com: [f64; 3],
    /// Their standard deviations, m.
    pub com_sigma: [f64; 3],
    /// The residual standard deviation over the memory, N.
    pub residual_sigma: f64,
    /// Updates so far.
    pub updates: u64,
}

fn weigh_code(e: &model::WeighError) -> i32 {
    match e {
        model::WeighError::Domain(d) => domain_code(d),
        model::WeighError::Weigher(WeighError::NonFinite { .. }) => VDCGEN_NON_FINITE,
        model::WeighError::Weigher(_) => VDCGEN_INVALID_ARGUMENT,
    }
}

/// A weigher with forgetting factor `forgetting` (in (0, 1]; 0: the default, 1 − 1e-4, a 10 s
/// memory at 1 kHz) and residual correlation `correlation` updates (≥ 1; 0: the default, 250).
/// Writes the handle to `*out` (NULL on failure).
///
/// # Safety
/// `out` is NULL or valid for one write.
#[no_mangle]
pub unsafe extern "C" fn vdcgen_weigher_new(
    forgetting: f64,
    correlation: f64,
    out: *mut *mut VdcgenWeigher,
) -> i32 {
    guard(|| {
        if out.is_null() {
            return VDCGEN_NULL_POINTER;
        }
        // SAFETY: contract.
        unsafe { out.write(core::ptr::null_mut()) };
        let d = WeigherOptions::default();
        let options = WeigherOptions {
            forgetting: if forgetting == 0.0 { d.forgetting } else { forgetting },
            correlation: if correlation == 0.0 { d.correlation } else { correlation },
            ..d
        };
        match model::Weigher::new(options) {
            Ok(weigher) => {
                // SAFETY: contract.
                unsafe { out.write(Box::into_raw(Box::new(VdcgenWeigher { weigher }))) };
                VDCGEN_OK
            }
            Err(e) => weigh_code(&e),
        }
    })
}

/// Releases a weigher (NULL: nothing happens).
///
/// # Safety
/// `weigher` is NULL or a live handle, not used afterwards.
#[no_mangle]
pub unsafe extern "C" fn vdcgen_weigher_free(weigher: *mut VdcgenWeigher) {
    let _ = guard(|| {
        if !weigher.is_null() {
            // SAFETY: the handle came from `Box::into_raw` (contract).
            drop(unsafe { Box::from_raw(weigher) });
        }
        VDCGEN_OK
    });
}

/// Back to a weigher that knows nothing (a new load).
///
/// # Safety
/// `weigher` is NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn vdcgen_weigher_reset(weigher: *mut VdcgenWeigher) -> i32 {
    guard(|| {
        // SAFETY: contract.
        let Some(w) = (unsafe { weigher.as_mut() }) else {
            return VDCGEN_NULL_POINTER;
        };
        w.weigher.reset();
        VDCGEN_OK
    })
}

/// One tick: the measured coordinates `theta`, rates `theta_dot`, accelerations `theta_ddot`
/// (`coordinates` values each) and the actuators' outputs on the mechanism `actuators`
/// (`cylinders` forces, the piston force less friction, N, then the drives' torques). A refused
/// tick leaves the estimate as it was.
///
/// # Safety
/// `weigher` is NULL or a live handle; the arrays are NULL or valid for their lengths.
#[no_mangle]
pub unsafe extern "C" fn vdcgen_weigher_update(
    weigher: *mut VdcgenWeigher,
    theta: *const f64,
    theta_dot: *const f64,
    theta_ddot: *const f64,
    actuators: *const f64,
) -> i32 {
    guard(|| {
        // SAFETY: contract.
        let Some(w) = (unsafe { weigher.as_mut() }) else {
            return VDCGEN_NULL_POINTER;
        };
        // SAFETY: contract.
        let inputs = unsafe { (read(theta), read(theta_dot), read(theta_ddot), read(actuators)) };
        let (Some(theta), Some(theta_dot), Some(theta_ddot), Some(a)) = inputs else {
            return VDCGEN_NULL_POINTER;
        };
        let state = model::State { theta, theta_dot, theta_ddot, ..Default::default() };
        match w.weigher.update(&state, &a) {
            Ok(_) => VDCGEN_OK,
            Err(e) => weigh_code(&e),
        }
    })
}

/// Writes the estimate after the last update to `*out`.
///
/// # Safety
/// `weigher` is NULL or a live handle; `out` is NULL or valid for one write.
#[no_mangle]
pub unsafe extern "C" fn vdcgen_weigher_estimate(
    weigher: *const VdcgenWeigher,
    out: *mut VdcgenWeighEstimate,
) -> i32 {
    guard(|| {
        // SAFETY: contract.
        let (Some(w), false) = (unsafe { weigher.as_ref() }, out.is_null()) else {
            return VDCGEN_NULL_POINTER;
        };
        let e = w.weigher.estimate();
        let value = VdcgenWeighEstimate {
            mass: e.mass,
            mass_sigma: e.mass_sigma,
            com: e.com,
            com_sigma: e.com_sigma,
            residual_sigma: e.residual_sigma,
            updates: e.updates,
        };
        // SAFETY: contract.
        unsafe { out.write(value) };
        VDCGEN_OK
    })
}
