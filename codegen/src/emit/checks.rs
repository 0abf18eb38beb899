//! The domain in the generated code: the `if`s of [`domain::checks`] and the `DomainError` they
//! return, both from the one rule of [`crate::domain_rule`] and [`crate::vdc::domain`].

use super::function::{Context, Function};
use super::tokens::{self, literal};
use super::{GenerateError, Precision};
use crate::domain_rule::{self, Kind, Test};
use crate::model::Model;
use crate::vdc::domain;
use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

/// The `if`s of [`domain::checks`], each writing the comparisons of [`domain_rule::Test::fails`].
pub fn statements(cx: &Context<'_>, body: &Function<'_>) -> Result<TokenStream, GenerateError> {
    let mut out = vec![
        tokens::comment("Domain: every stroke inside its cylinder, every triangle on its home branch, no rod aligned with its link"),
    ];
    let strokes = domain::stroke_coordinates(cx.model);
    for c in domain::checks(&cx.traced.mech, &cx.traced.ws) {
        let x = body.value(&c.value)?;
        let fails = match c.test {
            Test::Stroke { max } => {
                let max = literal(max)?;
                quote!(!(-STROKE_TOLERANCE..=#max + STROKE_TOLERANCE).contains(&#x))
            }
            Test::Branch { branch } if branch > 0.0 => quote!(#x <= 0.0),
            Test::Branch { .. } => quote!(#x >= 0.0),
            Test::Singular => quote!(#x > -SINGULAR_SIN && #x < SINGULAR_SIN),
        };
        let kind = c.test.kind();
        let (variant, field) = (format_ident!("{}", kind.variant()), format_ident!("{}", kind.field()));
        let cylinder = format_ident!("{}", cx.names.cylinder_index(c.cylinder));
        // A stroke error carries the coordinate the stroke follows, for its message.
        let theta = kind.has_max().then(|| {
            let i = Literal::usize_unsuffixed(strokes[c.cylinder].coordinate);
            quote!(, theta: state.theta[#i])
        });
        out.push(quote! {
            if #fails {
                return Err(DomainError::#variant { cylinder: cylinder::#cylinder, #field: #x #theta });
            }
        });
    }
    Ok(quote!(#(#out)*))
}

/// The tolerances (of `precision`), the stroke coordinates, `DomainError`, its `Display` and
/// the finiteness check, from [`crate::domain_rule`].
pub fn items(model: &Model, precision: Precision) -> Result<TokenStream, GenerateError> {
    let tolerances = match precision {
        Precision::F64 => (domain_rule::STROKE_TOLERANCE, domain_rule::SINGULAR_SIN),
        Precision::F32 => (domain_rule::F32_STROKE_TOLERANCE, domain_rule::F32_SINGULAR_SIN),
    };
    let (stroke_tolerance, singular_sin) = (literal(tolerances.0)?, literal(tolerances.1)?);
    let strokes = domain::stroke_coordinates(model);
    let (n_l, nc_l) =
        (Literal::usize_unsuffixed(model.coordinates.len()), Literal::usize_unsuffixed(strokes.len()));
    let stroke_coordinates = strokes.iter().map(|s| Literal::usize_unsuffixed(s.coordinate));
    let stroke_ranges = strokes
        .iter()
        .map(|s| {
            let (lo, hi) = (literal(s.range.0)?, literal(s.range.1)?);
            Ok(quote!([#lo, #hi]))
        })
        .collect::<Result<Vec<_>, GenerateError>>()?;
    let units = model.coordinates.iter().map(|c| domain::unit(c.kind));
    let allow = super::template::allow();
    let variants = Kind::ALL.map(|k| {
        let (variant, field) = (format_ident!("{}", k.variant()), format_ident!("{}", k.field()));
        let (doc, field_doc) = (format!(" {}", k.doc()), format!(" {}", k.field_doc()));
        let theta = k.has_max().then(|| {
            quote! {
                /// The value of the coordinate the stroke follows
                /// (`state.theta[STROKE_COORDINATES[cylinder]]`), rad or m.
                theta: f64,
            }
        });
        quote! {
            #[doc = #doc]
            #variant {
                /// Cylinder index, in `CYLINDER_NAMES` order.
                cylinder: usize,
                #[doc = #field_doc]
                #field: f64,
                #theta
            },
        }
    });
    let arms = Kind::ALL.map(|k| {
        let (variant, field) = (format_ident!("{}", k.variant()), format_ident!("{}", k.field()));
        let message = k.message();
        if k.has_max() {
            // The coordinate and its range are constants of the model, looked up by cylinder.
            return quote! {
                DomainError::#variant { cylinder, #field, theta } => {
                    let coordinate = STROKE_COORDINATES.get(cylinder).copied().unwrap_or(usize::MAX);
                    let [lo, hi] = STROKE_RANGES.get(cylinder).copied().unwrap_or([f64::NAN; 2]);
                    write!(
                        f,
                        #message,
                        cylinder = CYLINDER_NAMES.get(cylinder).unwrap_or(&"?"),
                        value = #field,
                        max = STROKE_LIMITS.get(cylinder).unwrap_or(&f64::NAN),
                        coordinate = COORDINATE_NAMES.get(coordinate).unwrap_or(&"?"),
                        theta = theta,
                        lo = lo,
                        hi = hi,
                        unit = COORDINATE_UNITS.get(coordinate).unwrap_or(&"?"),
                    )
                }
            };
        }
        quote! {
            DomainError::#variant { cylinder, #field } => write!(
                f, #message, cylinder = CYLINDER_NAMES.get(cylinder).unwrap_or(&"?"), value = #field
            ),
        }
    });
    let non_finite = domain_rule::NON_FINITE_MESSAGE;
    let non_finite_result = domain_rule::NON_FINITE_RESULT_MESSAGE;
    let too_large = domain_rule::TOO_LARGE_MESSAGE;
    // The inputs an overflow is blamed on, in the order of `domain_rule::largest_input`.
    let blamed = domain_rule::BLAMED_INPUTS.map(|what| {
        let field = format_ident!("{what}");
        quote!((#what, &state.#field))
    });
    let nb = proc_macro2::Literal::usize_unsuffixed(blamed.len());
    Ok(quote! {
        /// Slack of the stroke check, m: a stroke in `[-STROKE_TOLERANCE, STROKE_LIMITS[i] +
        /// STROKE_TOLERANCE]` is inside cylinder `i` (the rounding of the loop closure at the end stops).
        pub const STROKE_TOLERANCE: f64 = #stroke_tolerance;
        /// Smallest `|sin|` of a rod-tip angle accepted: below it the rod is aligned with its link.
        pub const SINGULAR_SIN: f64 = #singular_sin;
        /// Per cylinder (`CYLINDER_NAMES` order), the coordinate its stroke follows (index into
        /// `COORDINATE_NAMES`): the angle of the revolute segment it turns, or the stroke of the
        /// prismatic segment it pushes.
        pub const STROKE_COORDINATES: [usize; #nc_l] = [#(#stroke_coordinates),*];
        /// Per cylinder, `[min, max]` of that coordinate (rad or m) over which its stroke stays in
        /// `[0, STROKE_LIMITS[i]]`, on the assembly branch and turn of `HOME`; a
        /// [`DomainError::StrokeOutOfRange`] names it. Not narrowed to a declared range, unlike
        /// `COORDINATE_RANGES`.
        #allow
        pub const STROKE_RANGES: [[f64; 2]; #nc_l] = [#(#stroke_ranges),*];
        /// Unit of every coordinate, `COORDINATE_NAMES` order: `"rad"` for an angle, `"m"` for a
        /// stroke.
        pub const COORDINATE_UNITS: [&str; #n_l] = [#(#units),*];

        /// Why a state cannot be evaluated.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub enum DomainError {
            /// An input is NaN or infinite.
            NonFinite {
                /// The `State` field: `theta`, `theta_dot`, `theta_ddot`, `wrench` or `parameters`.
                what: &'static str,
                /// Index in it.
                index: usize,
                /// The value.
                value: f64,
            },
            /// A result is not finite: an input too large for `f64` arithmetic (or a mass
            /// matrix that is not positive definite, in `forward_dynamics`).
            NonFiniteResult {
                /// The result: `d_theta`, `mass_matrix`, `theta_ddot`, `regressor`, …
                what: &'static str,
                /// Index in it, row-major for a matrix.
                index: usize,
            },
            /// A cylinder force or drive torque is not finite: input `what[index] = value`, the
            /// rate, acceleration, wrench or parameter of largest magnitude, is too large for
            /// `f64` arithmetic.
            TooLarge {
                /// The `State` field: `theta_dot`, `theta_ddot`, `wrench` or `parameters`.
                what: &'static str,
                /// Index in it.
                index: usize,
                /// Its value.
                value: f64,
                /// The outputs that are not finite: `actuator_forces` or `actuator_torques`.
                result: &'static str,
            },
            #(#variants)*
        }

        impl core::fmt::Display for DomainError {
            fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
                match *self {
                    DomainError::NonFinite { what, index, value } => write!(f, #non_finite),
                    DomainError::NonFiniteResult { what, index } => write!(f, #non_finite_result),
                    DomainError::TooLarge { what, index, value, result } => write!(f, #too_large),
                    #(#arms)*
                }
            }
        }

        /// `?` into `Box<dyn Error>` works, with or without `std` (`core::error::Error`).
        impl core::error::Error for DomainError {}

        fn check_finite(state: &State) -> Result<(), DomainError> {
            let fields: [(&'static str, &[f64]); 5] = [
                ("theta", &state.theta),
                ("theta_dot", &state.theta_dot),
                ("theta_ddot", &state.theta_ddot),
                ("wrench", &state.wrench),
                ("parameters", &state.parameters),
            ];
            for (what, values) in fields {
                for (index, &value) in values.iter().enumerate() {
                    if !value.is_finite() {
                        return Err(DomainError::NonFinite { what, index, value });
                    }
                }
            }
            Ok(())
        }

        /// The error of outputs `result` whose element `index` is not finite: the input of largest
        /// magnitude among the rates, accelerations, wrench and parameters is named (the first
        /// of equals), or the result itself when all of them are zero.
        #[cold]
        #[inline(never)]
        fn too_large(state: &State, result: &'static str, index: usize) -> DomainError {
            let inputs: [(&'static str, &[f64]); #nb] = [#(#blamed),*];
            let mut worst: Option<(&'static str, usize, f64)> = None;
            for (what, values) in inputs {
                for (i, &value) in values.iter().enumerate() {
                    let bound = match worst {
                        Some((_, _, w)) => if w < 0.0 { -w } else { w },
                        None => 0.0,
                    };
                    if value > bound || -value > bound {
                        worst = Some((what, i, value));
                    }
                }
            }
            match worst {
                Some((what, index, value)) => DomainError::TooLarge { what, index, value, result },
                None => DomainError::NonFiniteResult { what: result, index },
            }
        }

        /// `Ok` when every output in `values` is finite, the error of [`too_large`] otherwise.
        #[inline]
        fn check_outputs(state: &State, result: &'static str, values: &[f64]) -> Result<(), DomainError> {
            match values.iter().position(|v| !v.is_finite()) {
                Some(index) => Err(too_large(state, result, index)),
                None => Ok(()),
            }
        }

        /// The first value of `values` (a result, row-major) that is not finite, as an error.
        #[allow(dead_code)]
        fn check_results(what: &'static str, values: &[f64]) -> Result<(), DomainError> {
            match values.iter().position(|v| !v.is_finite()) {
                Some(index) => Err(DomainError::NonFiniteResult { what, index }),
                None => Ok(()),
            }
        }
    })
}
