//! Names: those that become identifiers of generated code (checked against [`crate::ident`] and
//! unique per kind ignoring case), and the model's own name, which appears in string literals
//! and comments.

use super::context::Ctx;
use super::error::ModelError;
use super::show::shown;
use crate::ident;
use std::collections::HashMap;

/// Longest model name, characters.
const MAX_MODEL_NAME: usize = 80;

/// Names of one kind (frames, bodies, …): each an identifier, unique after ASCII case folding
/// (generated code folds case, so `B11` and `b11` would be one name).
pub(super) struct NameSet {
    kind: &'static str,
    /// Folded name → (name as written, its field path).
    seen: HashMap<String, (String, String)>,
}

impl NameSet {
    /// No names yet of the kind called `kind` in messages ("cylinder").
    pub(super) fn new(kind: &'static str) -> NameSet {
        NameSet { kind, seen: HashMap::new() }
    }

    /// Checks and records `name` at `path`; false when it repeats an earlier name.
    pub(super) fn add(&mut self, ctx: &mut Ctx, name: &str, path: &str) -> bool {
        let kind = self.kind;
        if let Err(refusal) = ident::check(name) {
            ctx.error(
                ModelError::at(
                    path,
                    format!("{kind} name `{}` is not usable as an identifier: it {refusal}", shown(name)),
                )
                .expected(ident::RULE),
            );
        }
        let folded = name.to_ascii_lowercase();
        if let Some((first, first_path)) = self.seen.get(&folded) {
            let at = format!("{}, {first_path}", ctx.line_of(first_path));
            let msg = if first == name {
                format!("{kind} `{}` is declared twice (first at {at})", shown(name))
            } else {
                format!(
                    "{kind} `{}` collides with {kind} `{}` (at {at}): names must differ in more than letter case",
                    shown(name),
                    shown(first)
                )
            };
            ctx.error(
                ModelError::at(path, msg)
                    .expected(format!("unique {kind} names, compared ignoring ASCII case")),
            );
            return false;
        }
        self.seen.insert(folded, (name.to_string(), path.to_string()));
        true
    }
}

/// The model's `name:` appears in string literals and comments of generated code.
pub(super) fn check_model_name(name: &str, ctx: &mut Ctx) {
    // Invisible formatting characters that could make the text read differently than it is
    // (bidirectional overrides, zero-width characters).
    let invisible = |c: char| {
        matches!(c, '\u{00ad}' | '\u{061c}' | '\u{200b}'..='\u{200f}' | '\u{202a}'..='\u{202e}'
            | '\u{2060}'..='\u{206f}' | '\u{feff}')
    };
    let problem = if name.trim().is_empty() {
        Some("the model name is empty".to_string())
    } else if let Some(c) = name.chars().find(|&c| c.is_control() || invisible(c)) {
        Some(format!("the model name contains the control character `{}`", c.escape_unicode()))
    } else if let Some(c) = name.chars().find(|c| matches!(c, '"' | '\'' | '`' | '\\')) {
        Some(format!("the model name contains `{c}`"))
    } else if name.chars().count() > MAX_MODEL_NAME {
        Some(format!("the model name is {} characters long", name.chars().count()))
    } else {
        None
    };
    if let Some(msg) = problem {
        ctx.error(ModelError::at("name", msg).expected(format!(
            "a name of 1 to {MAX_MODEL_NAME} characters: letters, digits, spaces, `-` and punctuation \
             other than quotes and backslashes, no control characters"
        )));
    }
}
