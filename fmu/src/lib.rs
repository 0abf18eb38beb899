//! The FMI 2.0 co-simulation binary of `vdcgen export fmu`: the plant, the VDC controller and
//! the closed loop of `vdcgen simulate` for the model the crate was built for (`VDCGEN_MODEL`,
//! as for `vdcgen-generated`), behind the FMI 2.0 C functions.
//!
//! One binary serves the three kinds of FMU ([`vdcgen::export::fmu::Kind`]): `fmi2Instantiate` picks
//! the kind by the GUID of the FMU's `modelDescription.xml` ([`vdcgen::export::fmu::guid`]), so
//! `vdcgen export fmu` builds it once and copies it into each FMU under the kind's
//! `modelIdentifier`. The variables and their value references are those of
//! [`vdcgen::export::fmu::variables`], the same list the program writes into the XML.
//!
//! Every function catches a panic and returns `fmi2Error` (or a null instance): none crosses
//! the C boundary. An error (a step past the model's domain, a bad value reference, a call out
//! of order) goes to the master's logger with its message and returns `fmi2Error`.
//! The FMU's state can be saved and restored (`fmi2GetFMUstate`, `fmi2SetFMUstate`,
//! `fmi2FreeFMUstate`; the `state` module) and serialized (`fmi2SerializeFMUstate`, …); the
//! derivatives and the asynchronous-step status return `fmi2Error`.

mod closed;
mod controller;
mod fmi2;
mod instance;
mod plant;
mod state;

use fmi2::{
    Boolean, Byte, CallbackFunctions, Component, Environment, FmiString, FmuState, Integer, Real, Status,
    ValueReference,
};
use instance::{Instance, Phase};
use std::ffi::{c_char, c_int, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use vdcgen::codegen::model::Model;
use vdcgen::export::fmu::{guid, Kind, Type};

/// The compiled-in model (the one `vdcgen-generated` was generated from).
fn compiled_model() -> Result<Model, String> {
    Model::from_str_named(vdcgen::generated::MODEL_SOURCE, "the compiled-in model").map_err(|e| e.to_string())
}

/// Runs `f` on the instance `c`, catching a panic: a null instance or a panic is `fmi2Error`.
///
/// # Safety
/// `c` is null or an instance from [`fmi2Instantiate`] not yet freed.
unsafe fn with(c: Component, f: impl FnOnce(&mut Instance) -> Status) -> Status {
    if c.is_null() {
        return Status::Error;
    }
    // SAFETY: by the caller's contract.
    let inst = unsafe { &mut *(c as *mut Instance) };
    match catch_unwind(AssertUnwindSafe(|| f(&mut *inst))) {
        Ok(s) => s,
        Err(_) => {
            let _ =
                catch_unwind(AssertUnwindSafe(|| inst.fail("internal error (a panic in the FMU, caught)")));
            Status::Error
        }
    }
}

/// A C string as `&str` (`None` for null or non-UTF-8).
///
/// # Safety
/// `s` is null or a NUL-terminated string.
unsafe fn text<'a>(s: FmiString) -> Option<&'a str> {
    if s.is_null() {
        None
    } else {
        // SAFETY: by the caller's contract.
        unsafe { CStr::from_ptr(s) }.to_str().ok()
    }
}

/// `fmi2GetTypesPlatform`: `"default"`.
#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

/// `fmi2GetVersion`: `"2.0"`.
#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// `fmi2Instantiate`: co-simulation only; the kind from the GUID.
///
/// # Safety
/// The FMI 2.0 contract: NUL-terminated strings, `functions` pointing to the callbacks.
#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: FmiString,
    fmu_type: c_int,
    fmu_guid: FmiString,
    _resource_location: FmiString,
    functions: *const CallbackFunctions,
    _visible: Boolean,
    logging_on: Boolean,
) -> Component {
    if functions.is_null() {
        return std::ptr::null_mut();
    }
    // SAFETY: by the contract; copied, as the master's struct need not outlive the call.
    let callbacks = unsafe { *functions };
    // SAFETY: by the contract.
    let name = unsafe { text(instance_name) }.unwrap_or("vdcgen");
    let name = CString::new(name).unwrap_or_default();
    // SAFETY: by the contract.
    let given_guid = unsafe { text(fmu_guid) }.unwrap_or("").to_string();
    let made = catch_unwind(AssertUnwindSafe(|| -> Result<Instance, String> {
        let model = compiled_model()?;
        if fmu_type != fmi2::CO_SIMULATION {
            return Err("this FMU supports co-simulation only (fmi2CoSimulation)".into());
        }
        match Kind::ALL.into_iter().find(|&k| guid(&model, k) == given_guid) {
            Some(kind) => Ok(Instance::new(name.clone(), callbacks, logging_on != 0, kind, model)),
            None => Err(format!(
                "GUID {given_guid} is not one of this binary's (model `{}`: {}): the modelDescription.xml belongs to \
                 another model or build",
                model.name,
                Kind::ALL.map(|k| guid(&model, k)).join(", ")
            )),
        }
    }));
    match made {
        Ok(Ok(inst)) => Box::into_raw(Box::new(inst)) as Component,
        Ok(Err(msg)) => {
            let _ =
                catch_unwind(AssertUnwindSafe(|| instance::log_to(&callbacks, &name, Status::Error, &msg)));
            std::ptr::null_mut()
        }
        Err(_) => std::ptr::null_mut(),
    }
}

/// `fmi2FreeInstance`.
///
/// # Safety
/// `c` is null or an instance from [`fmi2Instantiate`] not yet freed.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: Component) {
    if !c.is_null() {
        // SAFETY: by the contract; a panic in a drop is caught.
        let _ = catch_unwind(AssertUnwindSafe(|| drop(unsafe { Box::from_raw(c as *mut Instance) })));
    }
}

/// `fmi2SetDebugLogging`: turns the informational messages on or off (errors are always
/// logged).
///
/// # Safety
/// `c` as for [`fmi2FreeInstance`].
#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: Component,
    logging_on: Boolean,
    _n: usize,
    _categories: *const FmiString,
) -> Status {
    // SAFETY: by the contract.
    unsafe {
        with(c, |i| {
            i.logging = logging_on != 0;
            Status::Ok
        })
    }
}

/// `fmi2SetupExperiment`: the start time must be 0 (the model's demonstration motions and
/// the plant start there); the stop time bounds the closed loop's run.
///
/// # Safety
/// `c` as for [`fmi2FreeInstance`].
#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: Component,
    _tolerance_defined: Boolean,
    _tolerance: Real,
    start_time: Real,
    stop_time_defined: Boolean,
    stop_time: Real,
) -> Status {
    // SAFETY: by the contract.
    unsafe {
        with(c, |i| {
            if i.phase != Phase::Instantiated {
                return i.fail("fmi2SetupExperiment: only right after fmi2Instantiate or fmi2Reset");
            }
            if start_time != 0.0 {
                return i.fail(&format!("start time {start_time} s: this FMU starts at 0 s"));
            }
            i.stop = (stop_time_defined != 0).then_some(stop_time);
            Status::Ok
        })
    }
}

/// `fmi2EnterInitializationMode`.
///
/// # Safety
/// `c` as for [`fmi2FreeInstance`].
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Component) -> Status {
    // SAFETY: by the contract.
    unsafe {
        with(c, |i| {
            if i.phase != Phase::Instantiated {
                return i.fail("fmi2EnterInitializationMode: only after fmi2Instantiate or fmi2Reset");
            }
            i.phase = Phase::Initialization;
            Status::Ok
        })
    }
}

/// `fmi2ExitInitializationMode`: the run is built from the parameters, the outputs computed
/// at time 0.
///
/// # Safety
/// `c` as for [`fmi2FreeInstance`].
#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Component) -> Status {
    // SAFETY: by the contract.
    unsafe {
        with(c, |i| {
            if i.phase != Phase::Initialization {
                return i.fail("fmi2ExitInitializationMode: only after fmi2EnterInitializationMode");
            }
            match i.start() {
                Ok(()) => {
                    i.phase = Phase::Stepping;
                    Status::Ok
                }
                Err(e) => i.fail(&e),
            }
        })
    }
}

/// `fmi2Terminate`.
///
/// # Safety
/// `c` as for [`fmi2FreeInstance`].
#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: Component) -> Status {
    // SAFETY: by the contract.
    unsafe {
        with(c, |i| {
            i.phase = Phase::Terminated;
            Status::Ok
        })
    }
}

/// `fmi2Reset`: back to the state after `fmi2Instantiate`.
///
/// # Safety
/// `c` as for [`fmi2FreeInstance`].
#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: Component) -> Status {
    // SAFETY: by the contract.
    unsafe {
        with(c, |i| {
            i.reset();
            Status::Ok
        })
    }
}

/// `fmi2DoStep`: a whole number of controller periods from the current point.
///
/// # Safety
/// `c` as for [`fmi2FreeInstance`].
#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: Component,
    current_communication_point: Real,
    communication_step_size: Real,
    _no_set_fmu_state_prior: Boolean,
) -> Status {
    // SAFETY: by the contract.
    unsafe {
        with(c, |i| {
            if i.phase != Phase::Stepping {
                return i.fail("fmi2DoStep: only after fmi2ExitInitializationMode (and not after an error)");
            }
            match i.step(current_communication_point, communication_step_size) {
                Ok(()) => Status::Ok,
                Err(e) => i.fail(&e),
            }
        })
    }
}

/// Gets or sets `n` values of type `ty` through `get`/`set` per checked value reference.
///
/// # Safety
/// `vr` points to `n` value references (or `n` is 0).
unsafe fn each(
    i: &mut Instance,
    vr: *const ValueReference,
    n: usize,
    ty: Type,
    mut f: impl FnMut(&mut Instance, usize, usize) -> Result<(), String>,
) -> Status {
    if n == 0 {
        return Status::Ok;
    }
    if vr.is_null() {
        return i.fail("a null array of value references");
    }
    // SAFETY: by the contract.
    let refs = unsafe { std::slice::from_raw_parts(vr, n) };
    for (k, &r) in refs.iter().enumerate() {
        let result = i.check(r, ty).and_then(|v| f(i, k, v));
        if let Err(e) = result {
            return i.fail(&e);
        }
    }
    Status::Ok
}

/// Reads values: outputs are computed first if inputs changed since.
///
/// # Safety
/// `c` as for [`fmi2FreeInstance`]; `vr` and `value` point to `n` elements.
unsafe fn get(
    c: Component,
    vr: *const ValueReference,
    n: usize,
    ty: Type,
    mut put: impl FnMut(usize, f64),
) -> Status {
    // SAFETY: by the contract.
    unsafe {
        with(c, |i| {
            if i.phase == Phase::Stepping {
                if let Err(e) = i.refresh() {
                    return i.fail(&e);
                }
            }
            each(i, vr, n, ty, |i, k, v| {
                put(k, i.values[v]);
                Ok(())
            })
        })
    }
}

/// `fmi2GetReal`.
///
/// # Safety
/// `c` as for [`fmi2FreeInstance`]; `vr` and `value` point to `n` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: Component,
    vr: *const ValueReference,
    n: usize,
    value: *mut Real,
) -> Status {
    if n > 0 && value.is_null() {
        return Status::Error;
    }
    // SAFETY: by the contract: `value` holds `n` reals.
    unsafe { get(c, vr, n, Type::Real, |k, v| *value.add(k) = v) }
}

/// `fmi2GetBoolean`.
///
/// # Safety
/// `c` as for [`fmi2FreeInstance`]; `vr` and `value` point to `n` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: Component,
    vr: *const ValueReference,
    n: usize,
    value: *mut Boolean,
) -> Status {
    if n > 0 && value.is_null() {
        return Status::Error;
    }
    // SAFETY: by the contract: `value` holds `n` booleans.
    unsafe { get(c, vr, n, Type::Boolean, |k, v| *value.add(k) = Boolean::from(v != 0.0)) }
}

/// `fmi2SetReal`.
///
/// # Safety
/// `c` as for [`fmi2FreeInstance`]; `vr` and `value` point to `n` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: Component,
    vr: *const ValueReference,
    n: usize,
    value: *const Real,
) -> Status {
    if n > 0 && value.is_null() {
        return Status::Error;
    }
    // SAFETY: by the contract.
    unsafe { with(c, |i| each(i, vr, n, Type::Real, |i, k, v| i.set(v, *value.add(k)))) }
}

/// `fmi2SetBoolean`.
///
/// # Safety
/// `c` as for [`fmi2FreeInstance`]; `vr` and `value` point to `n` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: Component,
    vr: *const ValueReference,
    n: usize,
    value: *const Boolean,
) -> Status {
    if n > 0 && value.is_null() {
        return Status::Error;
    }
    // SAFETY: by the contract.
    unsafe {
        with(c, |i| {
            each(i, vr, n, Type::Boolean, |i, k, v| i.set(v, f64::from(u8::from(*value.add(k) != 0))))
        })
    }
}

/// Logs that the FMU has no variable of a type and fails unless nothing was asked.
///
/// # Safety
/// `c` as for [`fmi2FreeInstance`].
unsafe fn none_of(c: Component, n: usize, what: &str) -> Status {
    // SAFETY: by the contract.
    unsafe {
        with(c, |i| if n == 0 { Status::Ok } else { i.fail(&format!("this FMU has no {what} variables")) })
    }
}

/// `fmi2GetInteger`: the FMU has no Integer variables.
///
/// # Safety
/// `c` as for [`fmi2FreeInstance`].
#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: Component,
    _vr: *const ValueReference,
    n: usize,
    _v: *mut Integer,
) -> Status {
    // SAFETY: by the contract.
    unsafe { none_of(c, n, "Integer") }
}

/// `fmi2SetInteger`: the FMU has no Integer variables.
///
/// # Safety
/// `c` as for [`fmi2FreeInstance`].
#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: Component,
    _vr: *const ValueReference,
    n: usize,
    _v: *const Integer,
) -> Status {
    // SAFETY: by the contract.
    unsafe { none_of(c, n, "Integer") }
}

/// `fmi2GetString`: the FMU has no String variables.
///
/// # Safety
/// `c` as for [`fmi2FreeInstance`].
#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: Component,
    _vr: *const ValueReference,
    n: usize,
    _v: *mut FmiString,
) -> Status {
    // SAFETY: by the contract.
    unsafe { none_of(c, n, "String") }
}

/// `fmi2SetString`: the FMU has no String variables.
///
/// # Safety
/// `c` as for [`fmi2FreeInstance`].
#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: Component,
    _vr: *const ValueReference,
    n: usize,
    _v: *const FmiString,
) -> Status {
    // SAFETY: by the contract.
    unsafe { none_of(c, n, "String") }
}

/// `fmi2GetFMUstate`: a copy of the instance's whole state into `*s` (a new one when `*s` is
/// null, else the one the master passes back, overwritten).
///
/// # Safety
/// `c` as for [`fmi2FreeInstance`]; `s` points to null or to a state from this function not
/// yet freed.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: Component, s: *mut FmuState) -> Status {
    // SAFETY: by the contract.
    unsafe {
        with(c, |i| {
            if s.is_null() {
                return i.fail("fmi2GetFMUstate: a null pointer for the state");
            }
            let saved = i.save();
            let old = *s as *mut state::InstanceState;
            if old.is_null() {
                *s = Box::into_raw(Box::new(saved)) as FmuState;
            } else {
                *old = saved;
            }
            Status::Ok
        })
    }
}

/// `fmi2SetFMUstate`: the instance back to a state from [`fmi2GetFMUstate`].
///
/// # Safety
/// `c` as for [`fmi2FreeInstance`]; `s` is null or a state from [`fmi2GetFMUstate`] of this
/// FMU not yet freed.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: Component, s: FmuState) -> Status {
    // SAFETY: by the contract.
    unsafe {
        with(c, |i| {
            if s.is_null() {
                return i.fail("fmi2SetFMUstate: a null state");
            }
            match i.load(&*(s as *const state::InstanceState)) {
                Ok(()) => Status::Ok,
                Err(e) => i.fail(&format!("fmi2SetFMUstate: {e}")),
            }
        })
    }
}

/// `fmi2FreeFMUstate`: frees a state from [`fmi2GetFMUstate`] and nulls `*s` (a null `*s` is
/// nothing to free).
///
/// # Safety
/// `c` as for [`fmi2FreeInstance`]; `s` is null or points to null or to a state from
/// [`fmi2GetFMUstate`] not yet freed.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: Component, s: *mut FmuState) -> Status {
    // SAFETY: by the contract.
    unsafe {
        with(c, |_| {
            if !s.is_null() && !(*s).is_null() {
                drop(Box::from_raw(*s as *mut state::InstanceState));
                *s = std::ptr::null_mut();
            }
            Status::Ok
        })
    }
}

/// `fmi2SerializedFMUstateSize`: the bytes [`fmi2SerializeFMUstate`] writes for `s`.
///
/// # Safety
/// `c` as for [`fmi2FreeInstance`]; `s` a state from [`fmi2GetFMUstate`] not yet freed; `size`
/// writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(c: Component, s: FmuState, size: *mut usize) -> Status {
    // SAFETY: by the contract.
    unsafe {
        with(c, |i| {
            if s.is_null() || size.is_null() {
                return i.fail("fmi2SerializedFMUstateSize: a null state or size");
            }
            *size = i.serialize(&*(s as *const state::InstanceState)).len();
            Status::Ok
        })
    }
}

/// `fmi2SerializeFMUstate`: `s` into `size` bytes (the size of
/// [`fmi2SerializedFMUstateSize`]).
///
/// # Safety
/// `c` as for [`fmi2FreeInstance`]; `s` a state from [`fmi2GetFMUstate`] not yet freed; `bytes`
/// points to `size` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: Component,
    s: FmuState,
    bytes: *mut Byte,
    size: usize,
) -> Status {
    // SAFETY: by the contract.
    unsafe {
        with(c, |i| {
            if s.is_null() || bytes.is_null() {
                return i.fail("fmi2SerializeFMUstate: a null state or buffer");
            }
            let data = i.serialize(&*(s as *const state::InstanceState));
            if data.len() != size {
                return i.fail(&format!(
                    "fmi2SerializeFMUstate: a buffer of {size} bytes, the state has {} (fmi2SerializedFMUstateSize)",
                    data.len()
                ));
            }
            std::ptr::copy_nonoverlapping(data.as_ptr(), bytes as *mut u8, size);
            Status::Ok
        })
    }
}

/// `fmi2DeSerializeFMUstate`: a state from `size` bytes of [`fmi2SerializeFMUstate`] of this
/// FMU, into `*s` (a new one when `*s` is null, else overwritten).
///
/// # Safety
/// `c` as for [`fmi2FreeInstance`]; `bytes` points to `size` bytes; `s` as for
/// [`fmi2GetFMUstate`].
#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: Component,
    bytes: *const Byte,
    size: usize,
    s: *mut FmuState,
) -> Status {
    // SAFETY: by the contract.
    unsafe {
        with(c, |i| {
            if s.is_null() || (bytes.is_null() && size > 0) {
                return i.fail("fmi2DeSerializeFMUstate: a null state pointer or buffer");
            }
            let data = if size == 0 { &[][..] } else { std::slice::from_raw_parts(bytes as *const u8, size) };
            let read = match i.deserialize(data) {
                Ok(r) => r,
                Err(e) => return i.fail(&format!("fmi2DeSerializeFMUstate: {e}")),
            };
            let old = *s as *mut state::InstanceState;
            if old.is_null() {
                *s = Box::into_raw(Box::new(read)) as FmuState;
            } else {
                *old = read;
            }
            Status::Ok
        })
    }
}

/// Fails with "not supported" (`canGetAndSetFMUstate`, derivatives, asynchronous steps).
///
/// # Safety
/// `c` as for [`fmi2FreeInstance`].
unsafe fn unsupported(c: Component, what: &str) -> Status {
    // SAFETY: by the contract.
    unsafe {
        with(c, |i| {
            i.log(Status::Error, &format!("{what} is not supported by this FMU"));
            Status::Error
        })
    }
}

/// Declares functions that return `fmi2Error` with a "not supported" message.
macro_rules! unsupported {
    ($($name:ident($($arg:ident: $ty:ty),*);)*) => {$(
        #[doc = concat!("`", stringify!($name), "`: not supported (`fmi2Error`).")]
        ///
        /// # Safety
        /// `c` as for [`fmi2FreeInstance`].
        #[no_mangle]
        pub unsafe extern "C" fn $name(c: Component, $(_: $ty),*) -> Status {
            // SAFETY: by the contract.
            unsafe { unsupported(c, stringify!($name)) }
        }
    )*};
}

unsupported! {
    fmi2GetDirectionalDerivative(u: *const ValueReference, nu: usize, z: *const ValueReference, nz: usize, du: *const Real, dz: *mut Real);
    fmi2SetRealInputDerivatives(vr: *const ValueReference, n: usize, order: *const Integer, value: *const Real);
    fmi2GetRealOutputDerivatives(vr: *const ValueReference, n: usize, order: *const Integer, value: *mut Real);
    fmi2CancelStep();
    fmi2GetStatus(kind: c_int, value: *mut Status);
    fmi2GetRealStatus(kind: c_int, value: *mut Real);
    fmi2GetIntegerStatus(kind: c_int, value: *mut Integer);
    fmi2GetBooleanStatus(kind: c_int, value: *mut Boolean);
    fmi2GetStringStatus(kind: c_int, value: *mut FmiString);
}

/// The environment type is part of the logger's signature only.
const _: Option<Environment> = None;
