//! The one way text from a model file reaches generated code.
//!
//! Model names become identifiers only through [`ident`], and appear elsewhere only as string
//! literals built by `proc_macro2::Literal::string` (which escapes everything) or in comments
//! through [`comment_text`]. Nothing else from the model file is ever pasted into the output.

/// Rust's strict and reserved keywords (2021 edition and later), which a generated name must not
/// be.
const KEYWORDS: &[&str] = &[
    "as", "break", "const", "continue", "crate", "else", "enum", "extern", "false", "fn", "for", "if",
    "impl", "in", "let", "loop", "match", "mod", "move", "mut", "pub", "ref", "return", "self", "static",
    "struct", "super", "trait", "true", "type", "unsafe", "use", "where", "while", "async", "await", "dyn",
    "abstract", "become", "box", "do", "final", "macro", "override", "priv", "typeof", "unsized", "virtual",
    "yield", "try", "gen", "union",
];

/// A snake_case identifier for a model name, or `None` when the name is not one.
///
/// Accepted: ASCII letters, digits and `_`, starting with a letter (case is folded to lower).
/// Everything else — quotes, braces, `//`, `*/`, spaces, newlines, non-ASCII letters, a leading
/// digit, a keyword, a name of only underscores — is refused, not repaired: the caller decides
/// (the model checker reports it; the emitter falls back to a numbered name).
pub fn ident(name: &str) -> Option<String> {
    let first = name.chars().next()?;
    if !first.is_ascii_alphabetic() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
        return None;
    }
    let lower = name.to_ascii_lowercase();
    if KEYWORDS.contains(&lower.as_str()) {
        return None;
    }
    Some(lower)
}

/// Text safe inside a `//` comment and a string literal: model names through [`ident`] or a
/// numbered fallback, plus the emitter's own ASCII prose. Characters outside a small ASCII set
/// become `?`; `//`, `/*` and `*/` are broken up, so the text can neither end the comment nor
/// open a block comment.
pub fn comment_text(text: &str) -> String {
    let mut out: String = text
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() || " _-+.,:;()[]=<>'#/*".contains(c) { c } else { '?' })
        .collect();
    for (bad, good) in [("//", "/ /"), ("/*", "/ *"), ("*/", "* /")] {
        while out.contains(bad) {
            out = out.replace(bad, good);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accepts_plain_names_and_folds_case() {
        assert_eq!(ident("Bc1").as_deref(), Some("bc1"));
        assert_eq!(ident("lift_rod").as_deref(), Some("lift_rod"));
    }

    #[test]
    fn refuses_anything_that_could_inject_code() {
        for bad in [
            "", "1abc", "_", "a b", "a\"b", "a}b", "a//b", "a*/b", "a\nb", "fn", "Self", "self", "r#x", "é",
            "ä1", "a-b", "a::b",
        ] {
            assert_eq!(ident(bad), None, "{bad:?}");
        }
    }

    #[test]
    fn comment_text_cannot_close_or_break_a_comment() {
        for text in ["x */ y // z\n\"w\"", "a///b", "*/*/", "/*/", "\\n\r\u{2028}é"] {
            let t = comment_text(text);
            assert!(!t.contains("*/") && !t.contains("//") && !t.contains("/*"), "{t}");
            assert!(t.chars().all(|c| c.is_ascii() && !c.is_ascii_control() && c != '"' && c != '\\'), "{t}");
        }
        assert_eq!(comment_text("V and dV/dt, F*"), "V and dV/dt, F*");
    }
}
