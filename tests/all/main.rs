//! vdcgen's integration tests, in one test binary: the tests share `common` (the independent
//! world-frame formulation and its helpers) and `models` (the generated engines of the test
//! models), which are compiled once, and the binary links the generated crates once.
//!
//! `cargo test --test all` runs them all; `cargo test --test all physics::` one module. Every
//! module's own documentation says what it checks against what.

mod common;
mod models;

mod cli;
mod control;
mod derivatives;
mod docs;
mod f32;
mod generated;
mod generated_control;
mod identify;
mod identify_full;
mod mjcf;
mod model_errors;
mod physics;
mod properties;
mod reference;
mod reliability;
mod simulate;
mod sweep;

/// Every allocation of the test binary is counted per thread ([`common::alloc`]), so the tests
/// that show an evaluation allocates nothing can read the count.
#[global_allocator]
static COUNTING: common::alloc::Counting = common::alloc::Counting;
