//! The C ABI of the compiled-in model ([`vdcgen_generated`]): cylinder forces, the full
//! evaluation, derivatives, forward dynamics (each also with runtime parameters), the
//! identification regressor, the VDC controller and the online payload weigher, as `extern "C"` functions
//! for C, C++, PLC runtimes and Simulink (header: `include/vdcgen.h`, made by cbindgen).
//!
//! The ABI does not depend on the model: every array is a `double*` whose length the caller
//! reads at run time from [`vdcgen_model_info`] (coordinates, cylinders, the flat lengths of the
//! evaluation, the derivatives, the controller configuration and command), so one header serves
//! every model the library is built for.
//!
//! Every function returns a status code ([`VDCGEN_OK`], [`VDCGEN_DOMAIN`], …; text by
//! [`vdcgen_error_message`]), checks its pointers for NULL and catches panics
//! ([`VDCGEN_PANIC`]): no unwinding crosses into C. There is no global state: the model
//! functions are reentrant, and a controller is a handle the caller owns
//! ([`vdcgen_controller_new`] … [`vdcgen_controller_free`]), usable from any thread, one at a
//! time.
//!
//! Pointer contract (the `# Safety` of every function): a non-NULL pointer points to at least the
//! documented number of `double`s (or bytes), valid and not aliased by an output for the
//! duration of the call.
#![warn(missing_docs)]
#![deny(unsafe_op_in_unsafe_fn)]

mod control;
mod dynamics;
mod regressor;
mod status;
mod weigher;

pub use control::*;
pub use dynamics::*;
pub use regressor::*;
pub use status::*;
pub use weigher::*;
