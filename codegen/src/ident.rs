//! The identifier rule: which model names may become identifiers of generated code.
//!
//! Names of frames, bodies, cylinders, coordinates, drives and structures are pasted into the
//! generated Rust as identifiers, so they must be identifiers and nothing else. The rule lives
//! here, in a leaf module, because two rooms apply it: the model validator refuses a name with
//! the [`IdentRefusal`] as its reason, and the emitter ([`crate::emit::sanitize::ident`]) turns
//! an accepted name into the identifier it writes.
//!
//! Accepted: an ASCII letter, then ASCII letters, digits and `_`; not a Rust keyword in any
//! letter case (generated code folds case to lower). Everything else — quotes, braces, `//`,
//! `*/`, spaces, newlines, non-ASCII letters, a leading digit or `_`, a keyword — is refused,
//! not repaired: the caller decides what to do (the validator reports it, the emitter falls back
//! to a numbered name).

/// The rule in words, as the validator states what it expected.
pub const RULE: &str = "an ASCII letter, then ASCII letters, digits or `_`, not a Rust keyword \
                        (e.g. `B11`, `lift_rod`)";

/// Rust's strict and reserved keywords (2021 edition and later), which a generated name must not
/// be.
const KEYWORDS: &[&str] = &[
    "as", "break", "const", "continue", "crate", "else", "enum", "extern", "false", "fn", "for", "if",
    "impl", "in", "let", "loop", "match", "mod", "move", "mut", "pub", "ref", "return", "self", "static",
    "struct", "super", "trait", "true", "type", "unsafe", "use", "where", "while", "async", "await", "dyn",
    "abstract", "become", "box", "do", "final", "macro", "override", "priv", "typeof", "unsized", "virtual",
    "yield", "try", "gen", "union",
];

/// Why a name is not an identifier, the first reason in the order the rule reads.
///
/// Its text completes "the name …": "is empty", "starts with `1`", "contains `-`",
/// "is a Rust keyword" (characters escaped, so the text stays on one line).
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum IdentRefusal {
    /// The name has no characters.
    #[error("is empty")]
    Empty,
    /// The first character is not an ASCII letter (a digit, `_`, a non-ASCII letter, …).
    #[error("starts with `{}`", .0.escape_debug())]
    BadFirst(char),
    /// A later character is not an ASCII letter, digit or `_` (the first such one).
    #[error("contains `{}`", .0.escape_debug())]
    BadChar(char),
    /// The name is a Rust keyword, in some letter case (`fn`, `Self`, `TYPE`).
    #[error("is a Rust keyword")]
    Keyword,
}

/// Whether `name` may become an identifier; the reason when not.
pub fn check(name: &str) -> Result<(), IdentRefusal> {
    let first = name.chars().next().ok_or(IdentRefusal::Empty)?;
    if !first.is_ascii_alphabetic() {
        return Err(IdentRefusal::BadFirst(first));
    }
    if let Some(c) = name.chars().find(|c| !(c.is_ascii_alphanumeric() || *c == '_')) {
        return Err(IdentRefusal::BadChar(c));
    }
    // Compared after folding, as generated code folds the name (`Self` would become `self`).
    if KEYWORDS.iter().any(|k| k.eq_ignore_ascii_case(name)) {
        return Err(IdentRefusal::Keyword);
    }
    Ok(())
}

/// The snake_case identifier generated code uses for `name` (ASCII case folded to lower).
pub fn snake_case(name: &str) -> Result<String, IdentRefusal> {
    check(name)?;
    Ok(name.to_ascii_lowercase())
}

#[cfg(test)]
mod tests {
    use super::IdentRefusal::*;
    use super::*;

    #[test]
    fn accepts_plain_names_and_folds_case() {
        assert_eq!(snake_case("Bc1"), Ok("bc1".into()));
        assert_eq!(snake_case("lift_rod"), Ok("lift_rod".into()));
        assert_eq!(snake_case("a_"), Ok("a_".into()));
    }

    #[test]
    fn refuses_anything_that_could_inject_code_with_its_reason() {
        for (bad, why) in [
            ("", Empty),
            ("1abc", BadFirst('1')),
            ("_", BadFirst('_')),
            ("é", BadFirst('é')),
            ("\nx", BadFirst('\n')),
            ("a b", BadChar(' ')),
            ("a\"b", BadChar('"')),
            ("a}b", BadChar('}')),
            ("a//b", BadChar('/')),
            ("a*/b", BadChar('*')),
            ("a\nb", BadChar('\n')),
            ("r#x", BadChar('#')),
            ("ä1", BadFirst('ä')),
            ("a-b", BadChar('-')),
            ("a::b", BadChar(':')),
            ("fn", Keyword),
            ("Self", Keyword),
            ("self", Keyword),
            ("TYPE", Keyword),
            ("union", Keyword),
        ] {
            assert_eq!(check(bad), Err(why), "{bad:?}");
            assert_eq!(snake_case(bad), Err(why), "{bad:?}");
        }
    }

    #[test]
    fn a_bad_character_is_reported_before_a_keyword() {
        // `fn-` is no keyword; what is wrong with it is the `-`.
        assert_eq!(check("fn-"), Err(BadChar('-')));
    }

    #[test]
    fn refusals_read_as_the_end_of_a_sentence_on_one_line() {
        let text = |r: IdentRefusal| r.to_string();
        assert_eq!(text(Empty), "is empty");
        assert_eq!(text(BadFirst('1')), "starts with `1`");
        assert_eq!(text(BadFirst('\n')), "starts with `\\n`");
        assert_eq!(text(BadChar('\u{202e}')), "contains `\\u{202e}`");
        assert_eq!(text(BadChar('-')), "contains `-`");
        assert_eq!(text(Keyword), "is a Rust keyword");
    }
}
