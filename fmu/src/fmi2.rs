//! The C types of the FMI 2.0 standard's `fmi2TypesPlatform.h` and `fmi2FunctionTypes.h` that
//! the exported functions take.

use std::ffi::{c_char, c_int, c_uint, c_void};

/// `fmi2Component`: the instance.
pub type Component = *mut c_void;
/// `fmi2ComponentEnvironment`: the master's pointer, handed back to its logger.
pub type Environment = *mut c_void;
/// `fmi2FMUstate`.
pub type FmuState = *mut c_void;
/// `fmi2ValueReference`.
pub type ValueReference = c_uint;
/// `fmi2Real`.
pub type Real = f64;
/// `fmi2Integer`.
pub type Integer = c_int;
/// `fmi2Boolean` (`fmi2True` 1, `fmi2False` 0).
pub type Boolean = c_int;
/// `fmi2String`.
pub type FmiString = *const c_char;
/// `fmi2Byte`.
pub type Byte = c_char;

/// `fmi2Status`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// `fmi2OK`.
    Ok = 0,
    /// `fmi2Warning`.
    Warning = 1,
    /// `fmi2Discard`.
    Discard = 2,
    /// `fmi2Error`.
    Error = 3,
    /// `fmi2Fatal`.
    Fatal = 4,
    /// `fmi2Pending`.
    Pending = 5,
}

/// `fmi2Type`'s `fmi2CoSimulation`.
pub const CO_SIMULATION: c_int = 1;

/// `fmi2CallbackLogger`: `printf`-style, so the message always goes through `"%s"`.
pub type Logger = Option<unsafe extern "C" fn(Environment, FmiString, Status, FmiString, FmiString, ...)>;

/// `fmi2CallbackFunctions`.
#[repr(C)]
#[derive(Clone, Copy)]
pub struct CallbackFunctions {
    /// The logger.
    pub logger: Logger,
    /// `allocateMemory` (not used: the FMU allocates with Rust's allocator).
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    /// `freeMemory` (not used).
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    /// `stepFinished` (not used: `fmi2DoStep` never returns `fmi2Pending`).
    pub step_finished: Option<unsafe extern "C" fn(Environment, Status)>,
    /// The master's pointer for the logger.
    pub component_environment: Environment,
}
