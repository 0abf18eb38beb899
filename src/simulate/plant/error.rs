//! Why a plant cannot be built or stepped.

#[cfg(doc)]
use super::PlantOptions;

use crate::engine::EngineError;

/// Why a plant cannot be built or stepped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PlantError {
    /// The model has no `hydraulics:` section.
    #[error("model `{0}` has no `hydraulics:` section: the plant needs supply, return, bulk modulus and the valve data")]
    NoHydraulics(String),
    /// Joint damping was asked for ([`PlantOptions::model_damping`], `vdcgen simulate
    /// --damping`) but the model gives none.
    #[error(
        "model `{0}` has no `joint_damping:` section: --damping simulates the joint damping the model file \
         gives (e.g. `joint_damping: {{ default: 0.1 }}`, N·m·s/rad at every revolute joint)"
    )]
    NoJointDamping(String),
    /// A cylinder lacks the data its chambers or valve need.
    #[error("cylinder `{name}` has no `{field}`: the plant needs it for the chambers and the valve")]
    Incomplete {
        /// The cylinder.
        name: String,
        /// The missing field.
        field: &'static str,
    },
    /// An option has the wrong number of values.
    #[error("{what} has {got} values, the model has {expected}")]
    Length {
        /// Which option or input.
        what: &'static str,
        /// How many were given.
        got: usize,
        /// How many the model has.
        expected: usize,
    },
    /// An option is out of its range.
    #[error("{what} = {} is invalid: {why}", crate::trajectory::show(*value))]
    Invalid {
        /// Which option.
        what: &'static str,
        /// Its value.
        value: f64,
        /// What it must be.
        why: &'static str,
    },
    /// The state left the model's domain (or the arithmetic overflowed).
    #[error("at t = {time:.4} s the plant left the model's domain: {source}")]
    Domain {
        /// Simulated time, s.
        time: f64,
        /// What the engine reported.
        source: EngineError,
    },
}
