//! vdcgen's core: the model file, the virtual decomposition control (VDC) recursion of a
//! parallel–serial hydraulic manipulator written once over a generic scalar, and the generic
//! evaluator that runs it in `f64`.
//!
//! The modules are layers that import only downward (`tests/layers.rs` checks it): the leaves
//! [`scalar`], [`ident`], [`domain_rule`] (the domain's tolerances and tests) and
//! [`inertial`] (a body's parameter lists), [`source`] (the bounded file reader) and [`rng`]
//! (the one seeded random generator); the numbers [`dual`], [`spatial`], [`symbolic`];
//! [`model`] (the file → the resolved model); [`vdc`] and [`hydraulics`] (the recursion and the
//! cylinders over any scalar); [`control`]; [`eval`] and [`trace`] (the recursion in `f64` and on
//! symbols); [`emit`]; and [`harness`] (text → model → code → graph vs evaluator).
//!
//! ```
//! use vdcgen_codegen::{model::Model, eval::Evaluator};
//! let model = Model::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/../model.yaml")).unwrap();
//! let home = model.home();
//! let zeros = vec![0.0; home.len()];
//! let mut ev = Evaluator::new(model);
//! ev.evaluate(&home, &zeros, &zeros, &[0.0; 6]).unwrap();
//! let forces = ev.actuator_forces(); // N, lift, tilt, extension
//! assert_eq!(forces.len(), 3);
//! ```
#![warn(missing_docs)]

pub mod control;
pub mod domain_rule;
pub mod dual;
pub mod emit;
pub mod eval;
pub mod harness;
pub mod hydraulics;
pub mod ident;
pub mod inertial;
pub mod limits;
pub mod model;
pub mod rng;
pub mod scalar;
pub mod source;
pub mod spatial;
pub mod symbolic;
pub mod trace;
pub mod vdc;

/// The README's example (a build script), compiled by `cargo test --doc`.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
