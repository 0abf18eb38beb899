//! vdcgen: models of parallel–serial hydraulic manipulators after virtual decomposition control
//! (VDC), evaluated generically at run time or by code generated for one model.
//!
//! - [`codegen`] (the `vdcgen-codegen` crate): the model file, the recursion written once over a
//!   generic scalar, the generic evaluator and the code generator (also usable from a build.rs).
//! - [`engine`]: one [`engine::Engine`] trait over the generic evaluator and the generated code
//!   of the default model (`vdcgen-generated`).
#![warn(missing_docs)]

pub mod draw;
pub mod engine;
pub mod plot;
pub mod sampling;
pub mod trajectory;

pub use vdcgen_codegen as codegen;
pub use vdcgen_generated as generated;
