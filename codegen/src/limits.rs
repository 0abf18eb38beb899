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

/// Most structures in series whose code is generated: 16. Measured (release build, 2-core
/// shared VM at a load average of 9–12, 2026-12-21, `codegen/examples/generation_time.rs` on
/// chains of examples/scale.rs's structures; wall time, peak memory, code size):
///
/// | structures | graph nodes | generation | peak memory | code |
/// |---:|---:|---:|---:|---:|
/// | 1 | 1 589 | 1.1 s | 29 MB | 0.38 MB |
/// | 3 | 7 692 | 2.5 s | 71 MB | 0.98 MB |
/// | 10 | 59 153 | 12 s | 267 MB | 4.0 MB |
/// | 16 | 140 919 | 28 s | 503 MB | 7.7 MB |
/// | 30 | 469 512 | 69 s | 1.29 GB | 20 MB |
///
/// (real manipulators have 1 to 3; past 16 a build script would take minutes and gigabytes).
/// Where the time goes (`perf` at 10 structures): hash-consing the expression graph
/// (`symbolic::Graph::intern`/`make` with SipHash, about a quarter) and building, formatting
/// and dropping the token streams of the generated functions (proc-macro2, quote, prettyplease,
/// with the allocator, most of the rest); both grow with the graph, which grows with the
/// square of the chain.
pub const MAX_GENERATED_STRUCTURES: usize = 16;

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_chain_past_the_limit_is_refused_before_any_work() {
        let mut model = Model::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/../model.yaml")).unwrap();
        assert!(check_generation(&model).is_ok(), "the default model is generated");
        let one = model.structures[0].clone();
        model.structures = vec![one; MAX_GENERATED_STRUCTURES + 1];
        let start = std::time::Instant::now();
        let Err(e) = crate::emit::Config::new().generate(&model) else { panic!("generated past the limit") };
        assert!(start.elapsed().as_secs_f64() < 1.0, "refused at once");
        let m = e.to_string();
        assert!(m.contains("17 structures in series: code is generated for at most 16"), "{m}");
        assert!(m.contains("--engine generic"), "{m}");
    }
}
