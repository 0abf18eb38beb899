//! What every step of resolution shares: the evaluated constants, the errors found so far and
//! the locator that turns their field paths into lines and columns.

use super::error::{ModelError, ModelErrors};
use super::locate::Locator;
use super::warning::ModelWarning;
use std::collections::{HashMap, HashSet};

/// The state of one resolution.
pub(super) struct Ctx {
    /// Constants evaluated so far, by name.
    pub(super) constants: HashMap<String, f64>,
    /// Constants whose definition was reported as wrong: expressions using them are not
    /// reported again.
    pub(super) failed: HashSet<String>,
    /// Every problem found, in the order found (sorted by position at the end).
    errors: Vec<ModelError>,
    /// Every warning found (located and sorted by [`Ctx::take_warnings`]).
    warnings: Vec<ModelWarning>,
    locator: Locator,
    /// [`super::Model::named_fields`], as the fields are read.
    pub(super) named_fields: std::collections::BTreeMap<String, String>,
}

impl Ctx {
    /// A resolution of the text `locator` indexes, nothing found yet.
    pub(super) fn new(locator: Locator) -> Ctx {
        Ctx {
            constants: HashMap::new(),
            failed: HashSet::new(),
            errors: Vec::new(),
            warnings: Vec::new(),
            locator,
            named_fields: Default::default(),
        }
    }

    /// Records a problem; resolution goes on to find the others.
    pub(super) fn error(&mut self, e: ModelError) {
        self.errors.push(e);
    }

    /// Records a warning: the model still resolves.
    pub(super) fn warn(&mut self, w: ModelWarning) {
        self.warnings.push(w);
    }

    /// The warnings with file and position, each once, in the order of the file.
    pub(super) fn take_warnings(&mut self, file_name: &str) -> Vec<ModelWarning> {
        let mut seen = HashSet::new();
        let mut out: Vec<ModelWarning> = Vec::new();
        for mut w in std::mem::take(&mut self.warnings) {
            if !seen.insert((w.path.clone(), w.message.clone())) {
                continue;
            }
            w.file = file_name.to_string();
            if let Some((line, col)) = self.locator.find(&w.path) {
                (w.line, w.column) = (Some(line), Some(col));
            }
            out.push(w);
        }
        out.sort_by_key(|w| (w.line.unwrap_or(usize::MAX), w.column.unwrap_or(0)));
        out
    }

    /// "line N" for a field path, to point from one error at another field.
    pub(super) fn line_of(&self, path: &str) -> String {
        match self.locator.find(path) {
            Some((line, _)) => format!("line {line}"),
            None => path.to_string(),
        }
    }

    /// `value` when nothing was reported, else every problem found.
    ///
    /// `value` is `None` only where a name could not be resolved, which is always reported (at
    /// the name, or at the frame declaration that could not be placed); should it ever come
    /// without an error, that is said instead of building a model with a missing part.
    pub(super) fn finish<T>(mut self, value: Option<T>, file_name: &str) -> Result<T, ModelErrors> {
        match value {
            Some(v) if self.errors.is_empty() => return Ok(v),
            None if self.errors.is_empty() => self.error(ModelError::at(
                "",
                "the model could not be resolved: a name was left unresolved without an error \
                 (a bug in vdcgen; please report this model file)",
            )),
            _ => {}
        }
        Err(self.into_errors(file_name))
    }

    /// The collected errors with file and position, each once, in the order of the file.
    fn into_errors(self, file_name: &str) -> ModelErrors {
        let mut seen = HashSet::new();
        let mut errors: Vec<ModelError> = Vec::new();
        for mut e in self.errors {
            if !seen.insert((e.path.clone(), e.message.clone())) {
                continue;
            }
            e.file = file_name.to_string();
            if let Some((line, col)) = self.locator.find(&e.path) {
                e.line = Some(line);
                e.column = Some(col);
            }
            errors.push(e);
        }
        // Stable: errors at one position keep the order they were found in.
        errors.sort_by_key(|e| (e.line.unwrap_or(usize::MAX), e.column.unwrap_or(0)));
        ModelErrors(errors)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_come_once_each_in_file_order() {
        let mut ctx = Ctx::new(Locator::new("a: 1\nb: 2\n"));
        ctx.error(ModelError::at("b", "second"));
        ctx.error(ModelError::at("nowhere", "unlocated"));
        ctx.error(ModelError::at("a", "first"));
        ctx.error(ModelError::at("b", "second"));
        ctx.error(ModelError::at("b", "second, later"));
        let errors = ctx.finish(Some(()), "m.yaml").unwrap_err();
        let got: Vec<_> =
            errors.0.iter().map(|e| (e.message.as_str(), e.file.as_str(), e.line, e.column)).collect();
        assert_eq!(
            got,
            [
                ("first", "m.yaml", Some(1), Some(4)),
                ("second", "m.yaml", Some(2), Some(4)),
                ("second, later", "m.yaml", Some(2), Some(4)),
                ("unlocated", "m.yaml", None, None),
            ]
        );
    }

    #[test]
    fn a_value_without_errors_is_the_result_and_a_missing_one_is_an_error() {
        assert_eq!(Ctx::new(Locator::new("")).finish(Some(7), "m.yaml"), Ok(7));
        let errors = Ctx::new(Locator::new("")).finish(None::<()>, "m.yaml").unwrap_err();
        assert_eq!(errors.0.len(), 1);
        assert!(errors.0[0].message.starts_with("the model could not be resolved"), "{errors}");
    }
}
