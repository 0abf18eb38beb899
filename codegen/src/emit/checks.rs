//! The domain in the generated code: the `if`s of [`domain::checks`] and the
//! [`vdcgen_runtime::DomainError`] they return, both from the one rule of [`crate::domain_rule`] and [`crate::vdc::domain`].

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
        // The error is built on the cold path by the runtime, from the model's words.
        let cylinder = format_ident!("{}", cx.names.cylinder_index(c.cylinder));
        let error = match c.test.kind() {
            Kind::Stroke => quote!(WORDS.stroke(cylinder::#cylinder, #x, &state.theta)),
            Kind::Branch => quote!(WORDS.branch(cylinder::#cylinder, #x)),
            Kind::Singular => quote!(WORDS.singular(cylinder::#cylinder, #x)),
        };
        out.push(quote! {
            if #fails {
                return Err(#error);
            }
        });
    }
    Ok(quote!(#(#out)*))
}

/// The tolerances (of `precision`), the stroke coordinates, `DomainError` (the runtime's, with
/// this model's words), the finiteness checks and the coordinate check (the comparison of
/// [`domain_rule::CoordinateTest::fails`] over `COORDINATE_RANGES`, [`domain::accepted_ranges`]),
/// from [`crate::vdc::domain`].
pub fn items(model: &Model, precision: Precision) -> Result<TokenStream, GenerateError> {
    let tolerances = match precision {
        Precision::F64 => {
            (domain_rule::COORDINATE_TOLERANCE, domain_rule::STROKE_TOLERANCE, domain_rule::SINGULAR_SIN)
        }
        Precision::F32 => (
            domain_rule::F32_COORDINATE_TOLERANCE,
            domain_rule::F32_STROKE_TOLERANCE,
            domain_rule::F32_SINGULAR_SIN,
        ),
    };
    let (coordinate_tolerance, stroke_tolerance, singular_sin) =
        (literal(tolerances.0)?, literal(tolerances.1)?, literal(tolerances.2)?);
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
    // The inputs an overflow is blamed on, in the order of `domain_rule::largest_input`.
    let blamed = domain_rule::BLAMED_INPUTS.map(|what| {
        let field = format_ident!("{what}");
        quote!((#what, &state.#field))
    });
    let nb = proc_macro2::Literal::usize_unsuffixed(blamed.len());
    Ok(quote! {
        /// Slack of the coordinate check, rad or m: a coordinate in `[COORDINATE_RANGES[i][0] -
        /// COORDINATE_TOLERANCE, COORDINATE_RANGES[i][1] + COORDINATE_TOLERANCE]` is inside its range.
        pub const COORDINATE_TOLERANCE: f64 = #coordinate_tolerance;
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

        /// Why a state cannot be evaluated: the runtime's error in this code's number type,
        /// naming this model's cylinders and coordinates.
        pub type DomainError = vdcgen_runtime::DomainError<f64>;

        /// The words of this model's domain errors.
        const WORDS: vdcgen_runtime::domain::Words<f64> = vdcgen_runtime::domain::Words {
            cylinder_names: &CYLINDER_NAMES,
            stroke_limits: &STROKE_LIMITS,
            stroke_coordinates: &STROKE_COORDINATES,
            stroke_ranges: &STROKE_RANGES,
            coordinate_names: &COORDINATE_NAMES,
            coordinate_units: &COORDINATE_UNITS,
            coordinate_ranges: &COORDINATE_RANGES,
        };

        /// `Ok` when every coordinate of `state` lies in its `COORDINATE_RANGES` (with the slack
        /// `COORDINATE_TOLERANCE`), else [`DomainError::CoordinateOutOfRange`] naming the first
        /// that does not: checked before anything is computed.
        #[inline]
        fn check_coordinates(state: &State) -> Result<(), DomainError> {
            for (index, (&value, &[min, max])) in state.theta.iter().zip(&COORDINATE_RANGES).enumerate() {
                if !(min - COORDINATE_TOLERANCE..=max + COORDINATE_TOLERANCE).contains(&value) {
                    return Err(WORDS.coordinate(index, value));
                }
            }
            Ok(())
        }

        fn check_finite(state: &State) -> Result<(), DomainError> {
            vdcgen_runtime::domain::check_finite(&[
                ("theta", &state.theta),
                ("theta_dot", &state.theta_dot),
                ("theta_ddot", &state.theta_ddot),
                ("wrench", &state.wrench),
                ("parameters", &state.parameters),
            ])
        }

        /// The error of outputs `result` whose element `index` is not finite
        /// (`vdcgen_runtime::domain::too_large` of the rates, accelerations, wrench and
        /// parameters).
        #[cold]
        #[inline(never)]
        fn too_large(state: &State, result: &'static str, index: usize) -> DomainError {
            let inputs: [(&'static str, &[f64]); #nb] = [#(#blamed),*];
            vdcgen_runtime::domain::too_large(&inputs, result, index)
        }

        /// `Ok` when every output in `values` is finite, the error of [`too_large`] otherwise.
        #[inline]
        fn check_outputs(state: &State, result: &'static str, values: &[f64]) -> Result<(), DomainError> {
            match vdcgen_runtime::domain::first_non_finite(values) {
                Some(index) => Err(too_large(state, result, index)),
                None => Ok(()),
            }
        }

        #[allow(unused_imports)]
        use vdcgen_runtime::domain::check_results;
    })
}
