//! The structures of the controller's groups (`ControllerConfig`, `ControllerState`,
//! `RawMeasurement`, the references, `Command`), their flat conversions and defaults.

use super::{doc, field, flat_mut_of, flat_of, nest, size, slot_type, struct_name};
use crate::control::layout::{ControlLayout, Group, Mode};
use crate::emit::tokens::literal;
use crate::emit::GenerateError;
use crate::model::Model;
use proc_macro2::{Literal, TokenStream};
use quote::quote;

/// The structure of group `g` (its fields the layout's slots, documented), with `LEN`,
/// `from_flat` and `to_flat` in layout order.
pub(super) fn group_struct(
    layout: &ControlLayout,
    g: Group,
    mode: Mode,
    what: &str,
) -> Result<TokenStream, GenerateError> {
    let name = struct_name(g, mode);
    let len = Literal::usize_unsuffixed(layout.len(g));
    let mut fields = Vec::new();
    let mut from = Vec::new();
    let mut to = Vec::new();
    for s in layout.slots(g) {
        let (f, ty, d) = (field(s)?, slot_type(&s.dims), doc(s));
        fields.push(quote!(#[doc = #d] pub #f: #ty,));
        let (a, b) = (Literal::usize_unsuffixed(s.offset), Literal::usize_unsuffixed(s.offset + size(s)));
        let (r, w) = (flat_of(quote!(self.#f), s.dims.len()), flat_mut_of(quote!(out.#f), s.dims.len()));
        if s.dims.is_empty() {
            from.push(quote!(out.#f = values[#a];));
            to.push(quote!(out[#a] = self.#f;));
        } else {
            from.push(quote!(#w.copy_from_slice(&values[#a..#b]);));
            to.push(quote!(out[#a..#b].copy_from_slice(#r);));
        }
    }
    let zero = {
        let z = layout.slots(g).map(|s| {
            let f = field(s)?;
            let ty = s.dims.iter().rev().fold(quote!(0.0), |t, &d| {
                let d = Literal::usize_unsuffixed(d);
                quote!([#t; #d])
            });
            Ok(quote!(#f: #ty,))
        });
        z.collect::<Result<Vec<_>, GenerateError>>()?
    };
    let what = format!(" {what}");
    Ok(quote! {
        #[doc = #what]
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct #name {
            #(#fields)*
        }

        impl #name {
            /// Number of values, in the flat order of `from_flat` and `to_flat`.
            pub const LEN: usize = #len;
            /// Every value zero.
            pub const ZERO: #name = #name { #(#zero)* };

            /// The structure from its values in layout order (the generic controller's).
            pub fn from_flat(values: &[f64; #len]) -> Self {
                let mut out = #name::ZERO;
                #(#from)*
                out
            }

            /// The values in layout order.
            pub fn to_flat(&self) -> [f64; #len] {
                let mut out = [0.0; #len];
                #(#to)*
                out
            }
        }
    })
}

/// The literal of group `g`'s structure holding `values` (layout order), slot by slot.
fn values_literal(layout: &ControlLayout, g: Group, values: &[f64]) -> Result<TokenStream, GenerateError> {
    let name = struct_name(g, Mode::Joint);
    let fields = layout
        .slots(g)
        .map(|s| {
            let f = field(s)?;
            let v = values[s.range()].iter().map(|&v| literal(v)).collect::<Result<Vec<_>, _>>()?;
            let v = nest(&s.dims, &v);
            Ok(quote!(#f: #v))
        })
        .collect::<Result<Vec<_>, GenerateError>>()?;
    Ok(quote!(#name { #(#fields),* }))
}

/// `ControllerConfig::default()`: the model's values (`ControlLayout::config_values`).
pub(super) fn config_default(layout: &ControlLayout, model: &Model) -> Result<TokenStream, GenerateError> {
    let value = values_literal(layout, Group::Config, &layout.config_values(model))?;
    Ok(quote! {
        /// The model's controller values (its `controller:` section or the published defaults).
        #[allow(clippy::approx_constant, clippy::pedantic)]
        pub const DEFAULT_CONTROLLER_CONFIG: ControllerConfig = #value;

        impl Default for ControllerConfig {
            /// The model's values: [`DEFAULT_CONTROLLER_CONFIG`].
            fn default() -> Self {
                DEFAULT_CONTROLLER_CONFIG
            }
        }
    })
}

/// `ControllerState::initial`: a fresh controller's state (`ControlLayout::initial_state`).
pub(super) fn initial_state(layout: &ControlLayout, model: &Model) -> Result<TokenStream, GenerateError> {
    let value = values_literal(layout, Group::State, &layout.initial_state(model))?;
    Ok(quote! {
        /// A fresh controller's state at the model's configuration.
        #[allow(clippy::approx_constant, clippy::pedantic)]
        pub const INITIAL_CONTROLLER_STATE: ControllerState = #value;
    })
}
