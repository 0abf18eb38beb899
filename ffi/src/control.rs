//! The VDC controller behind an opaque handle the caller owns (vdc-control.md): new, step,
//! reset, last error, free.

use core::ffi::c_char;

use vdcgen_generated as model;
use vdcgen_generated::SafeCommand as _;

use crate::dynamics::{read, write, write_constant};
use crate::status::{
    control_code, guard, write_text, VDCGEN_BUFFER_TOO_SMALL, VDCGEN_INVALID_ARGUMENT, VDCGEN_INVALID_CONFIG,
    VDCGEN_NULL_POINTER, VDCGEN_OK,
};

/// A VDC controller: its configuration, its state and its last refusal. Opaque: made by
/// [`vdcgen_controller_new`](crate::vdcgen_controller_new), released by [`vdcgen_controller_free`](crate::vdcgen_controller_free). A handle may move between
/// threads but must not be used by two at once; separate handles are independent.
pub struct VdcgenController {
    controller: model::Controller,
    last_error: Option<model::ControlError>,
}

/// One tick's measurement (SI units: rad or m, Pa). The arrays are read during the call only.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct VdcgenMeasurement {
    /// Coordinates θ: `coordinates` values.
    pub theta: *const f64,
    /// Coordinate rates θ̇ (`coordinates` values) when measured; NULL: the controller
    /// differences its filtered θ.
    pub theta_dot: *const f64,
    /// Chamber A pressure per cylinder: `cylinders` values.
    pub pressure_a: *const f64,
    /// Chamber B pressure per cylinder: `cylinders` values.
    pub pressure_b: *const f64,
    /// Supply pressure pS.
    pub supply_pressure: f64,
    /// Return pressure pR.
    pub return_pressure: f64,
}

/// Reference mode: the coordinates follow θ_d (vdc-control.md §2.2).
pub const VDCGEN_REFERENCE_JOINT: i32 = 0;
/// Reference mode: the end effector's origin follows p_d in world axes.
pub const VDCGEN_REFERENCE_CARTESIAN: i32 = 1;

/// The desired motion of one tick.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct VdcgenReference {
    /// [`VDCGEN_REFERENCE_JOINT`](crate::VDCGEN_REFERENCE_JOINT) or [`VDCGEN_REFERENCE_CARTESIAN`](crate::VDCGEN_REFERENCE_CARTESIAN).
    pub mode: i32,
    /// Joint: θ_d (`coordinates` values); Cartesian: p_d, m (3 values).
    pub value: *const f64,
    /// Its rate: θ̇_d or ṗ_d (NULL: zeros).
    pub rate: *const f64,
    /// Its acceleration: θ̈_d or p̈_d (NULL: zeros).
    pub acceleration: *const f64,
}

/// Writes the model's controller configuration (`controller_config_len` values, in the field
/// order of `vdcgen_generated::ControllerConfig`: `sample_time` first) to `out`, to edit and
/// pass to [`vdcgen_controller_new`](crate::vdcgen_controller_new).
///
/// `out_len` is the buffer's length in `double`s: shorter than `controller_config_len` is
/// [`VDCGEN_BUFFER_TOO_SMALL`](crate::VDCGEN_BUFFER_TOO_SMALL) and nothing is written.
///
/// # Safety
/// `out` is NULL or valid for `out_len` writes.
#[no_mangle]
pub unsafe extern "C" fn vdcgen_controller_default_config(out: *mut f64, out_len: usize) -> i32 {
    // SAFETY: forwarded contract.
    unsafe { write_constant(out, out_len, &model::ControllerConfig::default().to_flat()) }
}

/// The configuration `config` (`config_len` values) as the controller reads it, checked by the
/// rules every binding applies (`vdcgen_runtime::config`): every value finite, the sample time
/// positive, switches 0 or 1, gains and adaptation rates not negative, bounds in order, initial
/// estimates inside them.
///
/// # Safety
/// `config` is NULL or valid for `config_len` reads.
unsafe fn checked_config(
    config: *const f64,
    config_len: usize,
) -> Result<model::ControllerConfig, ConfigFailure> {
    if config.is_null() {
        return Ok(model::ControllerConfig::default());
    }
    if config_len != model::ControllerConfig::LEN {
        return Err(ConfigFailure::Length(config_len));
    }
    // SAFETY: contract (`config_len` values, checked above to be the configuration's length).
    let flat = unsafe { read::<{ model::ControllerConfig::LEN }>(config) }
        .unwrap_or([0.0; model::ControllerConfig::LEN]);
    let c = model::ControllerConfig::from_flat(&flat);
    vdcgen_runtime::check_controller_config!(c).map_err(ConfigFailure::Rule)?;
    Ok(c)
}

/// Why a configuration was refused.
enum ConfigFailure {
    /// `config_len` is not the configuration's length.
    Length(usize),
    /// A value breaks a rule.
    Rule(vdcgen_runtime::config::ConfigError),
}

impl core::fmt::Display for ConfigFailure {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            ConfigFailure::Length(n) => write!(
                f,
                "the controller configuration has {n} values, expected {} (controller_config_len)",
                model::ControllerConfig::LEN
            ),
            ConfigFailure::Rule(e) => e.fmt(f),
        }
    }
}

impl ConfigFailure {
    fn code(&self) -> i32 {
        match self {
            ConfigFailure::Length(_) => VDCGEN_INVALID_ARGUMENT,
            ConfigFailure::Rule(_) => VDCGEN_INVALID_CONFIG,
        }
    }
}

/// Writes why `config` (`config_len` values) would be refused by
/// [`vdcgen_controller_new`](crate::vdcgen_controller_new) — the slot, index and value, e.g.
/// ``controller configuration `sample_time`[0] must be positive, found 0`` — into `buf` (`len`
/// bytes with the NUL), or `"ok"` when it would be taken. Returns the status of writing.
///
/// # Safety
/// `config` is NULL or valid for `config_len` reads; `buf` is NULL or valid for `len` bytes.
#[no_mangle]
pub unsafe extern "C" fn vdcgen_config_error_message(
    config: *const f64,
    config_len: usize,
    buf: *mut c_char,
    len: usize,
) -> i32 {
    guard(|| {
        // SAFETY: forwarded contract.
        match unsafe { checked_config(config, config_len) } {
            // SAFETY: contract.
            Ok(_) => unsafe { write_text(&"ok", buf, len) },
            // SAFETY: contract.
            Err(e) => unsafe { write_text(&e, buf, len) },
        }
    })
}

/// Makes a fresh controller into `*out`: with the flat configuration `config`
/// (`config_len` values, `controller_config_len`) or, when `config` is NULL, the model's.
/// Release it with [`vdcgen_controller_free`](crate::vdcgen_controller_free). `*out` is NULL on
/// an error: [`VDCGEN_INVALID_ARGUMENT`](crate::VDCGEN_INVALID_ARGUMENT) for a wrong
/// `config_len`, [`VDCGEN_INVALID_CONFIG`](crate::VDCGEN_INVALID_CONFIG) for a value that breaks
/// a rule (a sample time of 0, NaN or −1e-3, a NaN or negative gain, …; the located message by
/// [`vdcgen_config_error_message`](crate::vdcgen_config_error_message)).
///
/// # Safety
/// `config` is NULL or valid for `config_len` reads; `out` is valid for one write.
#[no_mangle]
pub unsafe extern "C" fn vdcgen_controller_new(
    config: *const f64,
    config_len: usize,
    out: *mut *mut VdcgenController,
) -> i32 {
    guard(|| {
        if out.is_null() {
            return VDCGEN_NULL_POINTER;
        }
        // SAFETY: contract.
        unsafe { out.write(core::ptr::null_mut()) };
        // SAFETY: contract.
        let config = match unsafe { checked_config(config, config_len) } {
            Ok(c) => c,
            Err(e) => return e.code(),
        };
        let handle =
            Box::new(VdcgenController { controller: model::Controller::new(&config), last_error: None });
        // SAFETY: contract.
        unsafe { out.write(Box::into_raw(handle)) };
        VDCGEN_OK
    })
}

/// Releases a controller (NULL: nothing happens).
///
/// # Safety
/// `controller` is NULL or a handle from [`vdcgen_controller_new`](crate::vdcgen_controller_new) not yet freed.
#[no_mangle]
pub unsafe extern "C" fn vdcgen_controller_free(controller: *mut VdcgenController) {
    let _ = guard(|| {
        if !controller.is_null() {
            // SAFETY: the handle came from `Box::into_raw` (contract).
            drop(unsafe { Box::from_raw(controller) });
        }
        VDCGEN_OK
    });
}

/// Back to a fresh controller with the same configuration.
///
/// # Safety
/// `controller` is NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn vdcgen_controller_reset(controller: *mut VdcgenController) -> i32 {
    guard(|| {
        // SAFETY: contract.
        let Some(c) = (unsafe { controller.as_mut() }) else {
            return VDCGEN_NULL_POINTER;
        };
        c.controller.reset();
        c.last_error = None;
        VDCGEN_OK
    })
}

/// One tick (call once per `sample_time`, the configuration's first value): the command for
/// `measurement` and `reference`, written flat to `command` (`command_len` values: valve
/// openings in [-1, 1] per cylinder, cylinder forces N, drive torques N·m, θ̇ the controller
/// used). On a refused tick (a value not finite, a pressure or coordinate out of range) the
/// state is kept, `command` gets the safe command (valves centred, all zeros) and the code
/// says why ([`vdcgen_controller_last_error`](crate::vdcgen_controller_last_error) has the located message).
///
/// # Safety
/// `controller` is NULL or a live handle; `command` is NULL or valid for `command_len` writes
/// (fewer than `command_len` of [`VdcgenModelInfo`](crate::VdcgenModelInfo) is
/// [`VDCGEN_BUFFER_TOO_SMALL`](crate::VDCGEN_BUFFER_TOO_SMALL), nothing written); every other
/// pointer (and those in `measurement` and `reference`) is NULL or valid for its length.
#[no_mangle]
pub unsafe extern "C" fn vdcgen_controller_step(
    controller: *mut VdcgenController,
    measurement: *const VdcgenMeasurement,
    reference: *const VdcgenReference,
    command: *mut f64,
    command_len: usize,
) -> i32 {
    const N: usize = model::COORDINATES;
    const C: usize = model::CYLINDERS;
    guard(|| {
        // SAFETY: contract.
        let (Some(c), Some(m), Some(r)) =
            (unsafe { (controller.as_mut(), measurement.as_ref(), reference.as_ref()) })
        else {
            return VDCGEN_NULL_POINTER;
        };
        if command.is_null() {
            return VDCGEN_NULL_POINTER;
        }
        if command_len < model::Command::LEN {
            return VDCGEN_BUFFER_TOO_SMALL;
        }
        // SAFETY: contract (the arrays in `m` and `r`).
        let inputs = unsafe {
            (read::<N>(m.theta), read::<C>(m.pressure_a), read::<C>(m.pressure_b), read::<N>(m.theta_dot))
        };
        let (Some(theta), Some(pressure_a), Some(pressure_b), theta_dot) = inputs else {
            return VDCGEN_NULL_POINTER;
        };
        let measurement = model::Measurement {
            theta,
            theta_dot,
            pressure_a,
            pressure_b,
            supply_pressure: m.supply_pressure,
            return_pressure: m.return_pressure,
        };
        // SAFETY: contract.
        let reference = unsafe {
            match r.mode {
                VDCGEN_REFERENCE_JOINT => match read::<N>(r.value) {
                    Some(theta) => model::Reference::Joint {
                        theta,
                        theta_dot: read::<N>(r.rate).unwrap_or([0.0; N]),
                        theta_ddot: read::<N>(r.acceleration).unwrap_or([0.0; N]),
                    },
                    None => return VDCGEN_NULL_POINTER,
                },
                VDCGEN_REFERENCE_CARTESIAN => match read::<3>(r.value) {
                    Some(position) => model::Reference::Cartesian {
                        position,
                        velocity: read::<3>(r.rate).unwrap_or([0.0; 3]),
                        acceleration: read::<3>(r.acceleration).unwrap_or([0.0; 3]),
                    },
                    None => return VDCGEN_NULL_POINTER,
                },
                _ => return VDCGEN_INVALID_ARGUMENT,
            }
        };
        let (cmd, code) = match c.controller.step(&measurement, &reference) {
            Ok(cmd) => {
                c.last_error = None;
                (cmd, VDCGEN_OK)
            }
            Err(e) => {
                c.last_error = Some(e);
                (e.safe_command(), control_code(&e))
            }
        };
        // SAFETY: contract (`command_len` values).
        unsafe { write(command, &cmd.to_flat()) };
        code
    })
}

/// Writes the located message of the controller's last refused tick (`"ok"` when the last
/// tick succeeded) into `buf` (`len` bytes with the NUL).
///
/// # Safety
/// `controller` is NULL or a live handle; `buf` is NULL or valid for `len` bytes.
#[no_mangle]
pub unsafe extern "C" fn vdcgen_controller_last_error(
    controller: *const VdcgenController,
    buf: *mut c_char,
    len: usize,
) -> i32 {
    guard(|| {
        // SAFETY: contract.
        let Some(c) = (unsafe { controller.as_ref() }) else {
            return VDCGEN_NULL_POINTER;
        };
        // SAFETY: contract.
        match &c.last_error {
            None => unsafe { write_text(&"ok", buf, len) },
            Some(e) => unsafe { write_text(e, buf, len) },
        }
    })
}
