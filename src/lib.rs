//! vdcgen: models of parallel–serial hydraulic manipulators after virtual decomposition control
//! (VDC), evaluated generically at run time or by code generated for one model.
//!
//! - [`codegen`] (the `vdcgen-codegen` crate): the model file, the recursion written once over a
//!   generic scalar, the generic evaluator and the code generator (also usable from a build.rs).
//! - [`engine`]: one [`engine::Engine`] trait over the generic evaluator and the generated code
//!   of the default model (`vdcgen-generated`).
//! - [`reference`](mod@reference): the model's demonstration motions (joint sines of positions or velocities,
//!   the end effector's Cartesian path) at a time, with exact derivatives.
//! - [`simulate`]: the hydraulic plant (vdc-control.md §3) and its RK4 integration with energy
//!   bookkeeping, for closed-loop simulation.
//! - [`sampling`] (seeded random states), [`trajectory`] (motions with their derivatives) and
//!   [`draw`] (an SVG sketch of a manipulator): plain Rust on the model, no further dependency.
//! - [`export`]: the model in other tools' formats (MuJoCo's MJCF).
//! - [`output`]: output files written whole or not at all (a temporary, then a rename).
//! - `plot` (feature `plot`): PNG figures of forces and strokes (plotters, image, DejaVu Sans).
//!
//! Features: `cli` (default) builds the `vdcgen` program and turns on `plot`; it is what pulls
//! clap, serde_json, plotters, image and dejavu. A program that links vdcgen as a library
//! depends on it with `default-features = false` (and `features = ["plot"]` for the figures).
#![warn(missing_docs)]

pub mod control_config;
pub mod draw;
pub mod engine;
pub mod export;
pub mod identify;
pub mod output;
pub mod payload;
#[cfg(feature = "plot")]
pub mod plot;
pub mod reference;
pub mod sampling;
pub mod simulate;
pub mod trajectory;

pub use vdcgen_codegen as codegen;
pub use vdcgen_generated as generated;
pub use vdcgen_runtime as runtime;

/// The Rust examples of the README and of every page of the user guide (`docs/`), compiled (and
/// run, unless marked `no_run`) by `cargo test --doc`, so that the documentation cannot drift
/// from the code. (`docs/iha-manipulator.md` and `docs/vdc-control.md` are reference notes
/// copied unchanged, with no Rust in them; `tests/all/docs.rs` runs the `sh` blocks' commands.)
#[cfg(doctest)]
mod documentation {
    /// Declares one doctest item per Markdown file.
    macro_rules! doctests {
        ($($name:ident = $path:literal;)*) => {
            $(
                #[doc = include_str!($path)]
                pub struct $name;
            )*
        };
    }
    doctests! {
        Readme = "../README.md";
        GuideIndex = "../docs/README.md";
        ModelFile = "../docs/model-file.md";
        Commands = "../docs/commands.md";
        Rust = "../docs/rust.md";
        Controller = "../docs/controller.md";
        Simulation = "../docs/simulation.md";
        Python = "../docs/python.md";
        C = "../docs/c.md";
        Embedded = "../docs/embedded.md";
        Testing = "../docs/testing.md";
        Performance = "../docs/performance.md";
        Design = "../docs/design.md";
        GeneratedCrate = "../docs/generated-crate.md";
        Scale = "../docs/scale.md";
        Mujoco = "../docs/mujoco.md";
        Fmu = "../docs/fmu.md";
        Weighing = "../docs/weighing.md";
    }
}
