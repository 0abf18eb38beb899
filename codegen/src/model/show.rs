//! How names, angles and coordinate values appear in messages.

use super::expr::ExprError;
use super::CoordinateKind;

/// A name as it may be shown in a one-line message (control characters escaped).
pub(super) fn shown(name: &str) -> String {
    name.escape_debug().to_string()
}

/// An angle for messages: radians and degrees.
pub(super) fn angle(v: f64) -> String {
    format!("{v:.4} rad ({:.2}°)", v.to_degrees())
}

/// A coordinate value for messages, by kind.
pub(super) fn coord(kind: CoordinateKind, v: f64) -> String {
    match kind {
        CoordinateKind::Angle => angle(v),
        CoordinateKind::Length => format!("{v:.4} m"),
    }
}

/// A coordinate interval for messages, by kind.
pub(super) fn interval(kind: CoordinateKind, (lo, hi): (f64, f64)) -> String {
    match kind {
        CoordinateKind::Angle => {
            format!("[{lo:.4}, {hi:.4}] rad ([{:.2}°, {:.2}°])", lo.to_degrees(), hi.to_degrees())
        }
        CoordinateKind::Length => format!("[{lo:.4}, {hi:.4}] m"),
    }
}

/// An expression error with a 1-based character position into the expression's text instead of
/// the parser's 0-based byte column.
pub(super) fn expr_message(e: &ExprError, src: &str) -> String {
    let text = e.to_string();
    match e.column() {
        Some(c) => {
            let at = format!(" at column {c}");
            let chars = src.get(..c).map_or(c, |s| s.chars().count());
            text.replacen(&at, &format!(" at character {} of {}", chars + 1, excerpt(src, chars)), 1)
        }
        None => text,
    }
}

/// Characters of an expression shown around an error's position (a 200 kB expression is not
/// echoed whole).
const EXCERPT: usize = 40;

/// `src` quoted whole when short, else the [`EXCERPT`] characters before character `at` and
/// after it, with `…` for what is left out and the full length.
fn excerpt(src: &str, at: usize) -> String {
    let n = src.chars().count();
    if n <= 2 * EXCERPT {
        return format!("`{src}`");
    }
    let from = at.saturating_sub(EXCERPT);
    let to = (at + EXCERPT).min(n);
    let part: String = src.chars().skip(from).take(to - from).collect();
    let (pre, post) = (if from > 0 { "…" } else { "" }, if to < n { "…" } else { "" });
    format!("`{pre}{part}{post}` (an expression of {n} characters)")
}
