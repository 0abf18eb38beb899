//! What code generation is refused past, before any time is spent on it.
//!
//! The generic evaluator is linear in the number of structures in series, but the generated
//! code is not: the derivative functions hold `actuators × coordinates` partial derivatives and
//! the `coordinates²` mass matrix, and every structure's kinematics depends on all the
//! structures below it, so the expression graph grows about quadratically with the chain (graph
//! nodes before pruning, measured: 1 589 at 1 structure, 7 692 at 3, 59 153 at 10), and the
//! generator's time and memory with it. A chain longer than [`MAX_GENERATED_STRUCTURES`] is
//! refused with a message that says so (the generic engine still evaluates it).

use crate::model::Model;
use std::fmt;

/// Most structures in series whose code is generated. Measured (release build, 2-core shared
/// VM, 2026-12-21, `vdcgen check` of examples/scale.rs-style chains): see the README's
/// performance section; 100 structures took 37 s and 6.3 GB, so the limit keeps generation
/// within seconds.
pub const MAX_GENERATED_STRUCTURES: usize = 32;

/// A model too large to generate code for.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TooLarge {
    /// The model's name.
    pub model: String,
    /// Its structures.
    pub structures: usize,
}

impl fmt::Display for TooLarge {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "model `{}` has {} structures in series: code is generated for at most {MAX_GENERATED_STRUCTURES} \
             (the generated derivatives and mass matrix grow with the square of the chain); evaluate it with \
             the generic engine (`--engine generic`) instead",
            self.model, self.structures
        )
    }
}

impl std::error::Error for TooLarge {}

/// Refuses a model past [`MAX_GENERATED_STRUCTURES`].
pub fn check_generation(model: &Model) -> Result<(), TooLarge> {
    if model.structures.len() > MAX_GENERATED_STRUCTURES {
        return Err(TooLarge { model: model.name.clone(), structures: model.structures.len() });
    }
    Ok(())
}
