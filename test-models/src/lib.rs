//! The generated code of every test model, for vdcgen's tests and benchmarks (not published).
//!
//! `build.rs` runs the code generator on every `tests/models/*.yaml` of the workspace and on two
//! variants of `model.yaml` with runtime inertial parameters (the payload's, and every body's),
//! and compiles each into a module named after its file (`one_structure`, …;
//! `iha_runtime_payload`, `iha_runtime_all_bodies`). A model added to `tests/models/` gets a
//! module without touching any code. A few model files kept elsewhere are compiled as plants
//! for the tests that simulate them (`iha_200kg_load`: the weighing guide's loaded crane).
//!
//! The crate depends on no part of vdcgen at run time (only its build script runs the
//! generator), so the `vdcgen` package can have it as a dev-dependency without compiling itself
//! twice. [`for_each_test_model!`] hands the list of modules to a macro of the caller, which
//! wraps each in `vdcgen::generated_engine!` (tests/all/models.rs does).
#![warn(missing_docs)]

include!(concat!(env!("OUT_DIR"), "/models.rs"));
