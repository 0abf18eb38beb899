//! Status codes, their messages, and the guard that keeps panics on the Rust side.

use core::ffi::c_char;
use core::fmt::{self, Write};
use std::panic::{catch_unwind, AssertUnwindSafe};

use vdcgen_generated::{ControlError, DomainError};

/// Version of this C ABI: changes when a signature or a layout does (2: `VdcgenModelInfo` gained
/// the parameter and regressor sizes; 3: every function that fills a `double` buffer takes the
/// buffer's length after it, `vdcgen_controller_new` the configuration's length, and a
/// configuration that breaks a rule is refused with [`VDCGEN_INVALID_CONFIG`]).
pub const VDCGEN_ABI_VERSION: u32 = 3;

/// Success.
pub const VDCGEN_OK: i32 = 0;
/// The state is outside the model's domain: a coordinate outside its range (an angle in degrees,
/// a length in millimetres), a stroke outside its cylinder, the other assembly branch of a
/// cylinder triangle, or a rod aligned with its link.
pub const VDCGEN_DOMAIN: i32 = 1;
/// An input value is NaN or infinite.
pub const VDCGEN_NON_FINITE: i32 = 2;
/// A result is not finite: an input too large for `double` arithmetic (for the controller: the
/// command or the next state; the state is kept and the safe command written).
pub const VDCGEN_NON_FINITE_RESULT: i32 = 3;
/// Controller: a pressure or coordinate is outside its valid range.
pub const VDCGEN_OUT_OF_RANGE: i32 = 4;
/// A required pointer is NULL.
pub const VDCGEN_NULL_POINTER: i32 = 5;
/// An argument is invalid: an index out of range, an unknown name kind or reference mode.
pub const VDCGEN_INVALID_ARGUMENT: i32 = 6;
/// A buffer is too short: a text buffer holds the truncated text, NUL-terminated (when
/// `len > 0`); a buffer of `double`s shorter than its documented length is not written at all.
pub const VDCGEN_BUFFER_TOO_SMALL: i32 = 7;
/// A Rust panic was caught (a bug: please report it); outputs are unspecified.
pub const VDCGEN_PANIC: i32 = 8;
/// A controller configuration breaks a rule: a value not finite, a sample time not positive, a
/// switch not 0 or 1, a negative gain or rate, bounds out of order (which value:
/// `vdcgen_config_error_message`).
pub const VDCGEN_INVALID_CONFIG: i32 = 9;

/// The message of a status code (English, one line).
pub(crate) fn code_message(code: i32) -> &'static str {
    match code {
        VDCGEN_OK => "ok",
        VDCGEN_DOMAIN => {
            "the state is outside the model's domain (a coordinate outside its range, a stroke \
             outside its cylinder, the other assembly branch, or a singular cylinder)"
        }
        VDCGEN_NON_FINITE => "an input value is not finite (NaN or infinite)",
        VDCGEN_NON_FINITE_RESULT => "a result is not finite: an input is too large for double arithmetic",
        VDCGEN_OUT_OF_RANGE => "a pressure or coordinate is outside its valid range",
        VDCGEN_NULL_POINTER => "a required pointer is NULL",
        VDCGEN_INVALID_ARGUMENT => "an argument is invalid (an index or a mode out of range)",
        VDCGEN_BUFFER_TOO_SMALL => "a buffer is too short (a text is truncated; numbers are not written)",
        VDCGEN_PANIC => "internal error: a panic was caught at the C boundary",
        VDCGEN_INVALID_CONFIG => {
            "the controller configuration breaks a rule (a value not finite, a sample time not \
             positive, a negative gain, bounds out of order)"
        }
        _ => "unknown status code",
    }
}

/// The status code of a model error.
pub(crate) fn domain_code(e: &DomainError) -> i32 {
    match e {
        DomainError::NonFinite { .. } => VDCGEN_NON_FINITE,
        DomainError::NonFiniteResult { .. } | DomainError::TooLarge { .. } => VDCGEN_NON_FINITE_RESULT,
        DomainError::CoordinateOutOfRange { .. }
        | DomainError::StrokeOutOfRange { .. }
        | DomainError::Branch { .. }
        | DomainError::Singular { .. } => VDCGEN_DOMAIN,
    }
}

/// The status code of a refused controller tick.
pub(crate) fn control_code(e: &ControlError) -> i32 {
    match e {
        ControlError::NonFinite { .. } => VDCGEN_NON_FINITE,
        ControlError::OutOfRange { .. } => VDCGEN_OUT_OF_RANGE,
        ControlError::NonFiniteCommand { .. } | ControlError::NonFiniteState { .. } => {
            VDCGEN_NON_FINITE_RESULT
        }
    }
}

/// Runs `f`, turning a panic into [`VDCGEN_PANIC`](crate::VDCGEN_PANIC) (unwinding into C is undefined behaviour).
pub(crate) fn guard(f: impl FnOnce() -> i32) -> i32 {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or(VDCGEN_PANIC)
}

/// A `fmt::Write` into a caller's C buffer: keeps what fits (whole UTF-8 characters) and one
/// byte for the NUL; no allocation.
struct CBuffer<'a> {
    buf: &'a mut [u8],
    used: usize,
    truncated: bool,
}

impl Write for CBuffer<'_> {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        let room = self.buf.len().saturating_sub(1 + self.used);
        let mut take = s.len().min(room);
        while !s.is_char_boundary(take) {
            take -= 1;
        }
        self.buf[self.used..self.used + take].copy_from_slice(&s.as_bytes()[..take]);
        self.used += take;
        self.truncated |= take < s.len();
        Ok(())
    }
}

/// Writes `value` (formatted) into `buf[..len]`, NUL-terminated: [`VDCGEN_OK`](crate::VDCGEN_OK),
/// [`VDCGEN_BUFFER_TOO_SMALL`](crate::VDCGEN_BUFFER_TOO_SMALL) when truncated, [`VDCGEN_NULL_POINTER`](crate::VDCGEN_NULL_POINTER).
///
/// # Safety
/// `buf` is NULL or valid for `len` bytes.
pub(crate) unsafe fn write_text(value: &dyn fmt::Display, buf: *mut c_char, len: usize) -> i32 {
    if buf.is_null() {
        return VDCGEN_NULL_POINTER;
    }
    if len == 0 {
        return VDCGEN_BUFFER_TOO_SMALL;
    }
    // SAFETY: the caller gives `len` writable bytes at `buf`.
    let bytes = unsafe { core::slice::from_raw_parts_mut(buf.cast::<u8>(), len) };
    let mut w = CBuffer { buf: bytes, used: 0, truncated: false };
    let _ = write!(w, "{value}");
    let end = w.used;
    let truncated = w.truncated;
    bytes[end] = 0;
    if truncated {
        VDCGEN_BUFFER_TOO_SMALL
    } else {
        VDCGEN_OK
    }
}

/// Writes the message of status `code` into `buf` (at most `len` bytes with the terminating
/// NUL). Returns [`VDCGEN_OK`](crate::VDCGEN_OK), [`VDCGEN_BUFFER_TOO_SMALL`](crate::VDCGEN_BUFFER_TOO_SMALL) (truncated) or
/// [`VDCGEN_NULL_POINTER`](crate::VDCGEN_NULL_POINTER). For the located message (which value, which cylinder) see
/// [`vdcgen_state_error_message`](crate::vdcgen_state_error_message) and [`vdcgen_controller_last_error`](crate::vdcgen_controller_last_error).
///
/// # Safety
/// `buf` is NULL or valid for `len` bytes.
#[no_mangle]
pub unsafe extern "C" fn vdcgen_error_message(code: i32, buf: *mut c_char, len: usize) -> i32 {
    // SAFETY: forwarded contract.
    guard(|| unsafe { write_text(&code_message(code), buf, len) })
}
