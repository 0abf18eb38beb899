//! Exports of a model to other tools' formats.
//!
//! - [`mjcf`]: MuJoCo's MJCF, the crane as a multibody with its loops closed by equality
//!   constraints, for an independent physics engine and its viewer.

pub mod mjcf;
mod xml;
