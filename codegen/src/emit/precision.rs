//! Single precision: the `f64` items respelled in `f32`, token by token, before formatting.
//!
//! Everything is traced, folded and emitted in `f64` (so the two precisions compute the same
//! recursion from the same folded constants); [`respell`] then rewrites the items in one pass:
//! - the type `f64` becomes `f32` (in types and in paths: `f32::NAN`, `f32::sin_cos`, …);
//! - every float literal is rounded once, from the folded `f64`, to the nearest `f32` and printed
//!   as its shortest round trip (a constant that overflows `f32` is [`GenerateError::NonFinite`]);
//! - the math of `vdcgen_runtime::math` is generic over the number type, so its calls stay as
//!   they are (the runtime calls libm's `sincosf`, `sqrtf`, … for `f32`);
//! - the sign mask of the inlined `abs` (`f64::to_bits(x) & 0x7fff_ffff_ffff_ffff`) becomes
//!   the `f32` one;
//! - `f64` in documentation and message strings reads `f32`.
//!
//! The domain tolerances are not rounded from the `f64` ones but chosen for `f32` rounding in
//! [`crate::domain_rule`] ([`crate::domain_rule::F32_STROKE_TOLERANCE`], [`crate::domain_rule::F32_SINGULAR_SIN`]).

use super::GenerateError;
use proc_macro2::{Group, Ident, Literal, TokenStream, TokenTree};

/// The number type of the generated code.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Precision {
    /// `f64` throughout (the default).
    #[default]
    F64,
    /// `f32` throughout, for single-precision FPUs (Cortex-M4F/M7 and the like): the constants
    /// are folded in `f64` at generation and rounded once to `f32`; the domain checks use
    /// tolerances sized for `f32` rounding ([`crate::domain_rule::F32_STROKE_TOLERANCE`], [`crate::domain_rule::F32_SINGULAR_SIN`]).
    F32,
}

/// The sign mask of the inlined `abs` of `f64`, as the emitter writes it (function.rs).
const F64_SIGN_MASK: &str = "0x7fff_ffff_ffff_ffff";
/// The one of `f32`.
const F32_SIGN_MASK: &str = "0x7fff_ffff";

/// `items` in `precision`: unchanged for [`Precision::F64`], respelled in `f32` otherwise (see
/// the module documentation).
pub fn respell(precision: Precision, items: TokenStream) -> Result<TokenStream, GenerateError> {
    match precision {
        Precision::F64 => Ok(items),
        Precision::F32 => f32_tokens(items),
    }
}

fn f32_tokens(items: TokenStream) -> Result<TokenStream, GenerateError> {
    items
        .into_iter()
        .map(|tt| {
            Ok(match tt {
                TokenTree::Group(g) => {
                    let mut group = Group::new(g.delimiter(), f32_tokens(g.stream())?);
                    group.set_span(g.span());
                    TokenTree::Group(group)
                }
                TokenTree::Ident(id) if id == "f64" => TokenTree::Ident(Ident::new("f32", id.span())),
                TokenTree::Literal(lit) => TokenTree::Literal(f32_literal(lit)?),
                other => other,
            })
        })
        .collect()
}

/// A float literal rounded to `f32`, a string with `f64` in it reading `f32`, the `f64` sign
/// mask made the `f32` one; any other literal unchanged.
fn f32_literal(lit: Literal) -> Result<Literal, GenerateError> {
    let text = lit.to_string();
    // A string, or a raw one (`///` comments in `quote!` are `#[doc = r"…"]`).
    if text.starts_with(['"', 'r']) {
        return Ok(match text.contains("f64") {
            true => respan(&text.replace("f64", "f32"), &lit)?,
            false => lit,
        });
    }
    if text == F64_SIGN_MASK {
        return respan(F32_SIGN_MASK, &lit);
    }
    let is_float = !text.starts_with("0x")
        && text.contains(['.', 'e', 'E'])
        && text.bytes().all(|b| b.is_ascii_digit() || b"._eE-+".contains(&b));
    if !is_float {
        return Ok(lit);
    }
    let v: f64 =
        text.replace('_', "").parse().map_err(|_| GenerateError::Parse(format!("bad literal {text}")))?;
    // The one rounding of a folded constant (`as` rounds to nearest, ties to even).
    let single = v as f32;
    if !single.is_finite() {
        return Err(GenerateError::NonFinite(v));
    }
    let mut s = format!("{single:?}");
    if !s.contains(['.', 'e']) {
        s.push_str(".0");
    }
    respan(&s, &lit)
}

fn respan(text: &str, like: &Literal) -> Result<Literal, GenerateError> {
    let mut lit: Literal = text.parse().map_err(|_| GenerateError::Parse(format!("bad literal {text}")))?;
    lit.set_span(like.span());
    Ok(lit)
}

#[cfg(test)]
mod tests {
    use super::*;
    use quote::quote;

    fn f32_text(t: TokenStream) -> String {
        respell(Precision::F32, t).unwrap().to_string()
    }

    /// Types, paths, literals, the sign mask and strings are respelled; integers, other
    /// identifiers (the runtime's generic math among them) and f64 output are left alone.
    #[test]
    fn items_are_respelled_in_f32() {
        let t = quote! {
            /// an overflow of `f64`
            #[doc = " too large for `f64`"]
            pub const A: [f64; 3] = [0.1, -2.0735050579281933, 1e-9];
            fn g(x: f64) -> f64 {
                let (s, c) = vdcgen_runtime::math::sin_cos(x);
                let y = vdcgen_runtime::math::sqrt(x) + f64::from_bits(f64::to_bits(x) & 0x7fff_ffff_ffff_ffff);
                let z = if f64::is_nan(y) { f64::NAN } else { vdcgen_runtime::math::atan2(s, c) };
                out[2] = z * 123456789.0 + state.theta[0];
            }
        };
        let s = f32_text(t.clone());
        // Each literal is the f32 nearest the f64 one, printed so that it parses back to it.
        let rounded = |v: f64| format!("{:?}", v as f32);
        let array = format!("[0.1 , - {} , 1e-9]", rounded(2.0735050579281933));
        assert_eq!(rounded(2.0735050579281933).parse::<f32>().unwrap(), 2.0735050579281933f64 as f32);
        for want in [
            "\" too large for `f32`\"",
            "r\" an overflow of `f32`\"",
            "[f32 ; 3]",
            &array,
            "vdcgen_runtime :: math :: sin_cos (x)",
            "vdcgen_runtime :: math :: sqrt (x)",
            "f32 :: from_bits (f32 :: to_bits (x) & 0x7fff_ffff)",
            "f32 :: is_nan (y)",
            "f32 :: NAN",
            "vdcgen_runtime :: math :: atan2 (s , c)",
            &format!("out [2] = z * {} + state . theta [0]", rounded(123456789.0)),
        ] {
            assert!(s.contains(want), "missing {want} in {s}");
        }
        assert!(!s.contains("f64"), "{s}");
        assert_eq!(respell(Precision::F64, t.clone()).unwrap().to_string(), t.to_string());
    }

    /// model.yaml in `f32`: no `f64` left, the runtime's math and error in `f32`, the `f32`
    /// tolerances; its `f64` code is the default's.
    #[test]
    fn a_model_in_f32() {
        use crate::domain_rule;
        use crate::emit::Config;
        use crate::model::Model;
        let model = Model::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/../model.yaml")).unwrap();
        let mut config = Config::new();
        let double = config.controller(false).generate(&model).unwrap().code;
        let single = config.precision(Precision::F32).generate(&model).unwrap().code;
        assert_eq!(double, Config::new().controller(false).generate(&model).unwrap().code);
        assert!(!single.lines().skip(4).any(|l| l.contains("f64")));
        for want in [
            "vdcgen_runtime::math::sin_cos(".to_string(),
            "pub type DomainError = vdcgen_runtime::DomainError<f32>;".into(),
            "pub fn cylinder_forces(state: &State) -> Result<[f32; 3], DomainError>".into(),
            format!("pub const STROKE_TOLERANCE: f32 = {:?};", domain_rule::F32_STROKE_TOLERANCE as f32),
            format!("pub const SINGULAR_SIN: f32 = {:?};", domain_rule::F32_SINGULAR_SIN as f32),
        ] {
            assert!(single.contains(&want), "missing {want}");
        }
        assert!(double.contains("vdcgen_runtime::DomainError<f64>;") && !double.contains("libm::"));
    }

    /// A constant that overflows `f32` has no `f32` literal.
    #[test]
    fn overflow_is_an_error() {
        assert!(matches!(
            respell(Precision::F32, quote!(const X: f64 = 1e300;)),
            Err(GenerateError::NonFinite(v)) if v == 1e300
        ));
    }
}
