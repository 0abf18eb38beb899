//! Token-level pieces of the output: literals that parse back to the same bits, and the block
//! comments, which token streams cannot carry: each is emitted as a marker macro call and turned
//! into a `//` line after formatting.

use super::{sanitize, GenerateError};
use proc_macro2::{Literal, TokenStream};
use quote::quote;

/// A block comment, as a marker statement for [`comments`] to turn into `//` lines, one per
/// line of `text`. Its text is the emitter's own ASCII prose and sanitized names, passed through
/// [`sanitize::comment_text`] here.
pub fn comment(text: &str) -> TokenStream {
    let lines = text.lines().map(sanitize::comment_text);
    quote!(__vdcgen_comment!(#(#lines),*);)
}

/// Turns the block markers into `//` comment lines after a blank line. prettyplease may break a
/// long marker over several lines; its texts have no quote or backslash (see
/// [`sanitize::comment_text`]), so each literal runs from a `"` to the next.
pub fn comments(src: &str) -> String {
    const MARK: &str = "__vdcgen_comment!(";
    let mut out = String::with_capacity(src.len());
    let mut rest = src;
    while let Some(at) = rest.find(MARK) {
        let line_start = rest[..at].rfind('\n').map_or(0, |i| i + 1);
        let indent = &rest[line_start..at];
        out.push_str(&rest[..line_start]);
        let mut after = &rest[at + MARK.len()..];
        let mut first = true;
        // Literals up to the closing `);`.
        while let Some(open) = after.find(['"', ')']).filter(|&i| after.as_bytes()[i] == b'"') {
            let text = &after[open + 1..];
            let Some(close) = text.find('"') else { break };
            out.push_str(if first { "\n" } else { "" });
            out.push_str(indent);
            out.push_str("// ");
            out.push_str(&text[..close]);
            out.push('\n');
            first = false;
            after = &text[close + 1..];
        }
        // The marker's own line end follows `);`: the last comment line has ended already.
        rest = match after.find(");") {
            Some(i) => after[i + 2..].strip_prefix('\n').unwrap_or(&after[i + 2..]),
            None => "",
        };
    }
    out.push_str(rest);
    out
}

/// A literal that parses back to exactly `v` (Rust's `{:?}` is the shortest round trip).
pub fn literal(v: f64) -> Result<TokenStream, GenerateError> {
    if !v.is_finite() {
        return Err(GenerateError::NonFinite(v));
    }
    let mut s = format!("{:?}", v.abs());
    if !s.contains(['.', 'e']) {
        s.push_str(".0");
    }
    let lit: Literal = s.parse().map_err(|_| GenerateError::Parse(format!("bad literal {s}")))?;
    Ok(if v < 0.0 { quote!(-#lit) } else { quote!(#lit) })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every literal parses back to the same bits, negative ones through a unary minus.
    #[test]
    fn literals_round_trip_exactly() {
        let values = [
            0.0,
            1.0,
            -1.0,
            0.1,
            1e-9,
            -2.0735050579281933,
            std::f64::consts::PI,
            f64::MIN_POSITIVE,
            5e-324,
            1.7976931348623157e308,
            123456789.0,
            1e21,
            0.30901132665325,
            -9.71445146547012e-15,
        ];
        for v in values {
            let tokens = literal(v).unwrap().to_string().replace(' ', "");
            let back: f64 = tokens.parse().unwrap();
            assert_eq!(
                back.to_bits(),
                if v == 0.0 { 0.0f64.to_bits() } else { v.to_bits() },
                "{v:?} → {tokens}"
            );
            assert!(syn::parse_str::<syn::Expr>(&tokens).is_ok(), "{tokens}");
        }
        assert!(matches!(literal(f64::NAN), Err(GenerateError::NonFinite(_))));
        assert!(matches!(literal(f64::INFINITY), Err(GenerateError::NonFinite(_))));
    }

    /// Block markers become `//` lines at the statement's indentation, after a blank line, even
    /// when the formatter broke the marker over several lines; a marker of several texts gives
    /// one line each.
    #[test]
    fn comment_markers_become_line_comments() {
        let src = "fn f() {\n    let a = 1;\n    __vdcgen_comment!(\n        \"Frame b11 (revolute): dV/dt\"\n    );\n    let b = 2;\n}\n";
        let out = comments(src);
        assert_eq!(
            out,
            "fn f() {\n    let a = 1;\n\n    // Frame b11 (revolute): dV/dt\n    let b = 2;\n}\n"
        );
        let src = "    let a = 1;\n    __vdcgen_comment!(\n        \"first, (x)\",\n        \"second\"\n    );\n    let b = 2;\n";
        assert_eq!(comments(src), "    let a = 1;\n\n    // first, (x)\n    // second\n    let b = 2;\n");
        let marker = comment("one\ntwo */");
        let file = syn::parse2::<syn::File>(quote!(fn f() { #marker })).unwrap();
        assert_eq!(comments(&prettyplease::unparse(&file)), "fn f() {\n\n    // one\n    // two * /\n}\n");
    }
}
