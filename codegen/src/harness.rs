//! The fuzz and property-test harness: any text through the whole generator — parse and
//! validate ([`Model::from_str_named`]), generate ([`Config::generate`]), trace the recursion
//! and interpret its expression graph at the home state, and compare that with the generic
//! evaluator there.
//!
//! This is the one copy of that round: the fuzz target
//! (`fuzz/fuzz_targets/parse_validate_generate.rs`) and the property tests
//! (`tests/all/properties/`) both call [`check_bytes`] or [`check_text`]. A rejected model or a
//! model the generator refuses is an answer, not a finding; a finding is a panic, an abort, a
//! hang, or [`HarnessError::Disagreement`] ([`HarnessError::is_finding`]).

use crate::emit::{Config, GenerateError, Generated};
use crate::eval::Evaluator;
use crate::model::{Model, ModelErrors};
use crate::trace;

/// Agreement required of the interpreted graph and the generic evaluator:
/// `|a − b| ≤ AGREEMENT·max(|a|, |b|, 1)`. They run the same recursion on the same `f64`
/// operations, so they agree to the bit today; the margin leaves room for exact rewrites of
/// the graph that reassociate.
pub const AGREEMENT: f64 = 1e-12;

/// What a text that went all the way through gives.
#[derive(Debug, Clone)]
pub struct Checked {
    /// The validated model.
    pub model: Model,
    /// Its generated code.
    pub generated: Generated,
    /// Whether the generic evaluator accepted the home state, so that the interpreted graph
    /// was compared with it there (home is inside every stroke by validation, but an extreme
    /// model can still be singular there).
    pub compared_at_home: bool,
}

/// Why a text did not go all the way through.
#[derive(Debug, thiserror::Error)]
pub enum HarnessError {
    /// The text is not a valid model (an answer: the errors are for its author).
    #[error("{0}")]
    Model(#[from] ModelErrors),
    /// The model is valid, but the generator refused it (an answer, e.g. a non-finite constant).
    #[error("{0}")]
    Generate(#[from] GenerateError),
    /// At home, the interpreted expression graph and the generic evaluator disagree on an
    /// actuator output (a finding: the generator's graph is not the recursion).
    #[error("at home, {output}: generic evaluator {evaluator:e} vs interpreted graph {graph:e}")]
    Disagreement {
        /// `cylinder <name>` or `drive <name>`.
        output: String,
        /// The evaluator's value.
        evaluator: f64,
        /// The interpreted graph's value.
        graph: f64,
    },
}

impl HarnessError {
    /// Whether this is a bug of vdcgen rather than an answer about the input.
    pub fn is_finding(&self) -> bool {
        matches!(self, HarnessError::Disagreement { .. })
    }
}

/// [`check_text`] on bytes decoded as UTF-8 (invalid sequences replaced), as a fuzzer
/// supplies them.
pub fn check_bytes(bytes: &[u8], name: &str) -> Result<Checked, HarnessError> {
    check_text(&String::from_utf8_lossy(bytes), name)
}

/// Parses and validates `text` (named `name` in messages), generates its code, interprets the
/// traced graph at home with the model's runtime parameters, and compares every cylinder force
/// and drive torque with the generic evaluator's where the evaluator accepts home.
pub fn check_text(text: &str, name: &str) -> Result<Checked, HarnessError> {
    let model = Model::from_str_named(text, name)?;
    let generated = Config::new().generate(&model)?;
    let traced = trace::trace(&model).map_err(GenerateError::from)?;
    let home = model.home();
    let zeros = vec![0.0; home.len()];
    let wrench = [0.0; 6];
    let mut values = Vec::new();
    let inputs = traced.inputs.flatten(&home, &zeros, &zeros, &wrench, &model.default_parameters());
    traced.graph.eval_into(&inputs, &mut values);
    let mut ev = Evaluator::new(model.clone());
    let compared_at_home = ev.evaluate(&home, &zeros, &zeros, &wrench).is_ok();
    if compared_at_home {
        let ws = ev.workspace();
        let cylinders = ws.actuator.iter().zip(&traced.ws.actuator).zip(&model.cylinders);
        let cylinders = cylinders.map(|(pair, c)| (pair, format!("cylinder {}", c.name)));
        let drives = ws.torque.iter().zip(&traced.ws.torque).zip(&model.drives);
        let drives = drives.map(|(pair, d)| (pair, format!("drive {}", d.name)));
        for ((&evaluator, s), output) in cylinders.chain(drives) {
            let graph = values[s.id() as usize];
            if !agree(evaluator, graph) {
                return Err(HarnessError::Disagreement { output, evaluator, graph });
            }
        }
    }
    Ok(Checked { model, generated, compared_at_home })
}

/// Equal, both NaN, or within [`AGREEMENT`].
fn agree(a: f64, b: f64) -> bool {
    a == b || (a.is_nan() && b.is_nan()) || (a - b).abs() <= AGREEMENT * a.abs().max(b.abs()).max(1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    const MODEL: &str = include_str!("../../model.yaml");

    #[test]
    fn the_default_model_goes_through_and_is_compared_at_home() {
        let checked = check_text(MODEL, "model.yaml").unwrap();
        assert!(checked.compared_at_home);
        assert_eq!(checked.model, Model::from_str_named(MODEL, "model.yaml").unwrap());
        assert_eq!(checked.generated.code, Config::new().generate(&checked.model).unwrap().code);
    }

    #[test]
    fn rejected_text_is_an_answer_not_a_finding() {
        let e = check_bytes(b"frames: [\xff", "bytes.yaml").unwrap_err();
        assert!(matches!(e, HarnessError::Model(_)) && !e.is_finding(), "{e}");
        assert!(e.to_string().starts_with("error:"), "{e}");
    }

    /// A check started inside a symbolic trace is refused with an error, not a panic and not
    /// a graph mixed into the outer one; outside, the same text goes through.
    #[test]
    fn a_check_inside_a_trace_is_refused() {
        let (_, inner) = crate::symbolic::trace(|| check_text(MODEL, "model.yaml")).unwrap();
        let e = inner.unwrap_err();
        assert!(matches!(e, HarnessError::Generate(GenerateError::NestedTrace(_))) && !e.is_finding(), "{e}");
        assert!(check_text(MODEL, "model.yaml").is_ok());
    }

    #[test]
    fn agreement_allows_rounding_and_nan_only() {
        assert!(agree(f64::INFINITY, f64::INFINITY) && agree(f64::NAN, f64::NAN));
        assert!(agree(1e6, 1e6 * (1.0 + 0.5 * AGREEMENT)) && agree(0.0, 0.5 * AGREEMENT));
        assert!(!agree(1e6, 1e6 * (1.0 + 2.0 * AGREEMENT)) && !agree(1.0, f64::NAN));
    }
}
