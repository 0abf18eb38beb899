//! The input checks of a step function, `ControlError` with its words, and the finiteness
//! checks of a tick's results (the rules of [`crate::control::checks`]).

use super::{field, flat_of, parameter, size, struct_name, subscript};
use crate::control::checks::{self, Test};
use crate::control::layout::{ControlLayout, Group, Mode};
use crate::emit::tokens::literal;
use crate::emit::GenerateError;
use crate::model::Model;
use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};

/// The expression of value `index` (row-major) of slot `name` of group `g` in parameter `p`.
fn value_of(
    layout: &ControlLayout,
    g: Group,
    name: &str,
    index: usize,
) -> Result<TokenStream, GenerateError> {
    let s = layout.slot(g, name).ok_or_else(|| {
        GenerateError::Parse(format!("controller check of a missing slot `{}`", name.escape_debug()))
    })?;
    let (p, f) = (parameter(g), field(s)?);
    let mut rest = index;
    let mut index = vec![0; s.dims.len()];
    for (k, &d) in s.dims.iter().enumerate().rev() {
        index[k] = rest % d.max(1);
        rest /= d.max(1);
    }
    let sub = subscript(&index);
    Ok(quote!(#p.#f #sub))
}

/// The generated `ControlGroup` variant of a group ([`checks::control_group`]).
fn group_variant(g: Group) -> Ident {
    format_ident!("{}", format!("{:?}", checks::control_group(g)))
}

/// The fail-safe checks of [`checks::input_checks`] on the raw measurement and reference, in
/// its order, each with the comparisons of [`checks::Test::fails`]: one call of the generated
/// `check_finite_slot` / `check_range_slot` per slot where the checks run over a whole slot in
/// index order (so the first failing value is the one the generic controller names), an `if`
/// otherwise.
pub(super) fn input_checks(layout: &ControlLayout, model: &Model) -> Result<TokenStream, GenerateError> {
    let all = checks::input_checks(layout, model);
    let mut out = Vec::new();
    let mut k = 0;
    while k < all.len() {
        let c = &all[k];
        let (group, name) = (group_variant(c.group), c.field);
        let slot = layout.slot(c.group, c.field).ok_or_else(|| {
            GenerateError::Parse(format!("controller check of a missing slot `{}`", c.field.escape_debug()))
        })?;
        let len = size(slot);
        let run = all[k..].iter().take(len).enumerate().take_while(|(i, d)| {
            d.group == c.group
                && d.field == c.field
                && d.index == *i
                && matches!(
                    (d.test, c.test),
                    (Test::Finite, Test::Finite)
                        | (Test::Range { .. }, Test::Range { .. })
                        | (Test::Coordinate(_), Test::Coordinate(_))
                )
        });
        if c.index == 0 && run.count() == len {
            let (p, f) = (parameter(c.group), field(slot)?);
            let flat = flat_of(quote!(#p.#f), slot.dims.len());
            out.push(match c.test {
                Test::Finite => quote!(check_finite_slot(ControlGroup::#group, #name, #flat)?;),
                Test::Range { .. } => {
                    let bounds = |lo: bool| {
                        all[k..k + len]
                            .iter()
                            .map(|d| match d.test {
                                Test::Range { min, max } => literal(if lo { min } else { max }),
                                Test::Finite | Test::Coordinate(_) => literal(0.0),
                            })
                            .collect::<Result<Vec<_>, _>>()
                    };
                    let (lo, hi) = (bounds(true)?, bounds(false)?);
                    quote!(check_range_slot(ControlGroup::#group, #name, #flat, &[#(#lo),*], &[#(#hi),*])?;)
                }
                // Every coordinate of the slot: the model functions' ranges and slack.
                Test::Coordinate(_) => quote!(check_coordinate_slot(ControlGroup::#group, #name, #flat)?;),
            });
            k += len;
            continue;
        }
        let v = value_of(layout, c.group, c.field, c.index)?;
        let index = Literal::usize_unsuffixed(c.index);
        out.push(match c.test {
            Test::Finite => quote! {
                if !#v.is_finite() {
                    return Err(ControlError::NonFinite { group: ControlGroup::#group, field: #name, index: #index, value: #v });
                }
            },
            Test::Range { min, max } => {
                let (lo, hi) = (literal(min)?, literal(max)?);
                quote! {
                    if !(#v >= #lo && #v <= #hi) {
                        return Err(ControlError::OutOfRange {
                            group: ControlGroup::#group, field: #name, index: #index, value: #v, min: #lo, max: #hi,
                        });
                    }
                }
            }
            Test::Coordinate(t) => {
                let (lo, hi) = (literal(t.min)?, literal(t.max)?);
                quote! {
                    if !(#lo - COORDINATE_TOLERANCE..=#hi + COORDINATE_TOLERANCE).contains(&#v) {
                        return Err(ControlError::OutOfRange {
                            group: ControlGroup::#group, field: #name, index: #index, value: #v, min: #lo, max: #hi,
                        });
                    }
                }
            }
        });
        k += 1;
    }
    Ok(quote!(#(#out)*))
}

/// `ControlGroup`, `ControlError` (the runtime's, in this code's number type: the variants of
/// [`checks::ControlError`] a tick can return, with its words), `safe_command` and
/// `Command::check` ([`checks::check_command`]).
pub(super) fn error_items(layout: &ControlLayout) -> Result<TokenStream, GenerateError> {
    let command_check = check_method(layout, Group::Command, "NonFiniteCommand")?;
    let state_check = check_method(layout, Group::State, "NonFiniteState")?;
    Ok(quote! {
        /// The input groups a [`ControlError`] names.
        pub use vdcgen_runtime::ControlGroup;

        /// Why a controller tick was refused: the state is unchanged and
        /// [`SafeCommand::safe_command`] applies.
        pub type ControlError = vdcgen_runtime::ControlError<f64>;

        /// The command to apply when a tick is refused.
        pub trait SafeCommand {
            /// The command to apply instead: valves centred, no force, torque or rate demanded.
            fn safe_command(&self) -> Command;
        }

        impl SafeCommand for ControlError {
            fn safe_command(&self) -> Command {
                Command::ZERO
            }
        }

        use vdcgen_runtime::control::all_finite;

        /// `Ok` when every value of `group`'s `field` is finite; else the error naming the
        /// first that is not.
        #[inline]
        fn check_finite_slot(group: ControlGroup, field: &'static str, values: &[f64]) -> Result<(), ControlError> {
            match values.iter().position(|v| !v.is_finite()) {
                None => Ok(()),
                Some(index) => Err(ControlError::NonFinite { group, field, index, value: values[index] }),
            }
        }

        /// `Ok` when every value of `group`'s `field` is in `[min[i], max[i]]`; else the error
        /// naming the first that is not.
        #[inline]
        fn check_range_slot(
            group: ControlGroup,
            field: &'static str,
            values: &[f64],
            min: &[f64],
            max: &[f64],
        ) -> Result<(), ControlError> {
            for (index, ((&value, &min), &max)) in values.iter().zip(min).zip(max).enumerate() {
                if !(value >= min && value <= max) {
                    return Err(ControlError::OutOfRange { group, field, index, value, min, max });
                }
            }
            Ok(())
        }

        /// `Ok` when every value of `group`'s `field` (the coordinates, `COORDINATE_NAMES` order)
        /// lies in its `COORDINATE_RANGES` with the slack `COORDINATE_TOLERANCE`, the rule of the
        /// model's functions; else the error naming the first that does not.
        #[inline]
        fn check_coordinate_slot(group: ControlGroup, field: &'static str, values: &[f64]) -> Result<(), ControlError> {
            for (index, (&value, &[min, max])) in values.iter().zip(&COORDINATE_RANGES).enumerate() {
                if !(min - COORDINATE_TOLERANCE..=max + COORDINATE_TOLERANCE).contains(&value) {
                    return Err(ControlError::OutOfRange { group, field, index, value, min, max });
                }
            }
            Ok(())
        }

        #command_check
        #state_check
    })
}

/// `fn check(&self)` of group `g`'s structure: `Ok` when every value is finite, else the
/// `variant` error naming the first one (the order of `control::checks::check_command` and
/// `check_state`: slot by slot, row-major).
///
/// Never inlined: `control_tick` calls it right after writing the state, and inlined, its
/// hundreds of loads of what was just stored sat in the block of those stores, where LLVM's SLP
/// vectorizer then paired few of them (model.yaml, release: 109 packed multiplies in the tick
/// instead of 373, and the tick 1.25 times slower).
fn check_method(layout: &ControlLayout, g: Group, variant: &str) -> Result<TokenStream, GenerateError> {
    let name = struct_name(g, Mode::Joint);
    let variant = format_ident!("{variant}");
    let mut slices = Vec::new();
    let mut firsts = Vec::new();
    for s in layout.slots(g) {
        let f = field(s)?;
        let field_name = s.name;
        let flat = match s.dims.len() {
            0 => quote!(core::slice::from_ref(&self.#f)),
            1 => quote!(self.#f.as_slice()),
            2 => quote!(self.#f.as_flattened()),
            _ => quote!(self.#f.as_flattened().as_flattened()),
        };
        slices.push(quote!(all_finite(#flat)));
        firsts.push(quote! {
            if let Some(index) = #flat.iter().position(|v| !v.is_finite()) {
                return Err(ControlError::#variant { field: #field_name, index, value: #flat[index] });
            }
        });
    }
    Ok(quote! {
        impl #name {
            /// `Ok` when every value is finite; else the error naming the first that is not.
            #[inline(never)]
            #[allow(clippy::too_many_lines)]
            fn check(&self) -> Result<(), ControlError> {
                if #(#slices)&* {
                    return Ok(());
                }
                self.first_non_finite()
            }

            #[cold]
            #[inline(never)]
            #[allow(clippy::too_many_lines)]
            fn first_non_finite(&self) -> Result<(), ControlError> {
                #(#firsts)*
                Ok(())
            }
        }
    })
}
