//! The one way text from a model file reaches generated code.
//!
//! Model names become identifiers only through [`ident`] (the rule of [`crate::ident`]), and
//! appear elsewhere only as string literals built by `proc_macro2::Literal::string` (which
//! escapes everything) or in comments through [`comment_text`]. Nothing else from the model file is ever pasted into the output.

/// A snake_case identifier for a model name, or `None` when the name is not one.
///
/// The rule is [`crate::ident`]'s (which also says why a name is refused): an ASCII letter,
/// then ASCII letters, digits and `_`, not a keyword; case is folded to lower. A refused name is
/// not repaired: the emitter falls back to a numbered name.
pub fn ident(name: &str) -> Option<String> {
    crate::ident::snake_case(name).ok()
}

/// Text safe inside a `//` comment and a string literal: model names through [`ident`] or a
/// numbered fallback, plus the emitter's own ASCII prose. Characters outside a small ASCII set
/// become `?`; `//`, `/*` and `*/` are broken up, so the text can neither end the comment nor
/// open a block comment.
pub fn comment_text(text: &str) -> String {
    let mut out: String = text
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() || " _-+.,:;()[]=<>'#/*^".contains(c) { c } else { '?' })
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
    fn ident_is_the_identifier_rule() {
        assert_eq!(ident("Bc1").as_deref(), Some("bc1"));
        for bad in ["", "1abc", "a b", "a*/b", "Self"] {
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
        // The emitter's formulas keep their exponents; anything else outside the set is `?`.
        assert_eq!(comment_text("J^T (J J^T + mu^2 I)^-1"), "J^T (J J^T + mu^2 I)^-1");
        assert_eq!(comment_text("Y_A\u{1d40}"), "Y_A?");
    }
}
