//! The little XML the exports (and `vdcgen draw`'s SVG) write: attribute values escaped, names checked, numbers spelled
//! so that they read back as the same `f64`.

use vdcgen_codegen::ident;

/// `text` as the inside of a double-quoted XML attribute value: the five markup characters as
/// entities, and every control character (a newline or a tab would be normalized to a space by
/// an XML parser) as a character reference, so the value reads back exactly.
pub fn attr(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            // XML 1.0 cannot hold the other C0 controls at all, not even as references.
            c if (c as u32) < 0x20 && !matches!(c, '\t' | '\n' | '\r') => out.push('\u{FFFD}'),
            c if c.is_control() => out.push_str(&format!("&#x{:X};", c as u32)),
            c => out.push(c),
        }
    }
    out
}

/// A model name (frame, body, cylinder, coordinate, drive) that becomes part of an MJCF name:
/// the model validator's identifier rule, checked again here so that nothing else reaches the
/// output even from a hand-built `Model`.
pub(crate) fn name(kind: &'static str, text: &str) -> Result<String, super::mjcf::ExportError> {
    match ident::check(text) {
        Ok(()) => Ok(text.to_string()),
        Err(refusal) => Err(super::mjcf::ExportError::Name {
            kind,
            name: text.escape_debug().to_string(),
            reason: refusal.to_string(),
        }),
    }
}

/// Space-separated numbers, each the shortest spelling that reads back as the same `f64`
/// (Rust's `Debug` form: `0.1`, `1e-16`).
pub(crate) fn nums(values: &[f64]) -> String {
    values.iter().map(|v| format!("{v:?}")).collect::<Vec<_>>().join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markup_and_controls_are_escaped() {
        assert_eq!(attr(r#"a<b>&"c'"#), "a&lt;b&gt;&amp;&quot;c&apos;");
        assert_eq!(attr("x\ny"), "x&#xA;y");
        assert_eq!(attr("x\u{1}y"), "x\u{FFFD}y");
        assert_eq!(nums(&[0.1, 1e-16, -2.0]), "0.1 1e-16 -2.0");
    }

    #[test]
    fn names_follow_the_identifier_rule() {
        assert!(name("frame", "B11").is_ok());
        let e = name("frame", "a\"b").unwrap_err();
        assert!(e.to_string().contains("frame name `a\\\"b`"), "{e}");
    }
}
