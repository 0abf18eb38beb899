//! The controller in the generated code: [`crate::control::step`] traced on
//! [`crate::symbolic::Sym`], emitted as `control_step_joint` / `control_step_cartesian` (each
//! mode's input checks and required rates) and `control_tick` (the rest of the tick, shared by
//! both modes), with the structures of its inputs and outputs (one per
//! [`crate::control::layout::Group`] of the [`crate::control::layout::ControlLayout`], fields
//! from its slots), the fail-safe checks of [`crate::control::checks`] and the user's
//! `Controller` around them.
//!
//! - [`trace`]: the traces, and the commented blocks that name what the tick computes;
//! - `step`: the step functions and the shared tick;
//! - `checks`: the input checks, `ControlError` and the results' finiteness checks;
//! - `structs`: the group structures, their flat conversions, the defaults;
//! - `api`: `Measurement`, `Reference`, `Controller`.

mod api;
mod checks;
mod step;
mod structs;
pub mod trace;

use super::{sanitize, GenerateError, Math, OpCounts};
use crate::control::layout::{Group, Mode, Slot};
use crate::model::Model;
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;

/// The groups a mode's step reads, in input-numbering order.
pub const INPUT_GROUPS: [Group; 4] = [Group::Config, Group::State, Group::Measurement, Group::Reference];

/// The groups the shared tick reads before its rates, in input-numbering order.
pub const TICK_GROUPS: [Group; 3] = [Group::Config, Group::State, Group::Measurement];

/// The parameter of the step function that holds group `g`.
fn parameter(g: Group) -> Ident {
    let name = match g {
        Group::Config => "config",
        Group::State => "state",
        Group::Measurement => "measurement",
        Group::Reference => "reference",
        Group::Command => "command",
    };
    Ident::new(name, Span::call_site())
}

/// The generated structure of group `g` (`mode` picks the reference's).
fn struct_name(g: Group, mode: Mode) -> Ident {
    let name = match (g, mode) {
        (Group::Config, _) => "ControllerConfig",
        (Group::State, _) => "ControllerState",
        (Group::Measurement, _) => "RawMeasurement",
        (Group::Reference, Mode::Joint) => "JointReference",
        (Group::Reference, Mode::Cartesian) => "CartesianReference",
        (Group::Command, _) => "Command",
    };
    Ident::new(name, Span::call_site())
}

/// A slot's field name, which must be an identifier (the layout's names are the emitter's own
/// words, checked here all the same: nothing reaches the code unchecked).
fn field(s: &Slot) -> Result<Ident, GenerateError> {
    match sanitize::ident(s.name) {
        Some(n) if n == s.name => Ok(Ident::new(&n, Span::call_site())),
        _ => Err(GenerateError::Parse(format!(
            "controller slot `{}` is not a field name",
            s.name.escape_debug()
        ))),
    }
}

/// The number of values of a slot.
fn size(s: &Slot) -> usize {
    s.len()
}

/// Every index of a slot, row-major (the layout's flat order).
fn indices(dims: &[usize]) -> Vec<Vec<usize>> {
    dims.iter().fold(vec![Vec::new()], |acc, &d| {
        acc.into_iter().flat_map(|prefix| (0..d).map(move |i| [prefix.clone(), vec![i]].concat())).collect()
    })
}

/// The Rust type of a slot: `f64`, `[f64; n]`, `[[f64; m]; n]`, …
fn slot_type(dims: &[usize]) -> TokenStream {
    dims.iter().rev().fold(quote!(f64), |t, &d| {
        let d = Literal::usize_unsuffixed(d);
        quote!([#t; #d])
    })
}

/// The nested array literal of a slot from its flat values (row-major).
fn nest(dims: &[usize], values: &[TokenStream]) -> TokenStream {
    match dims.split_first() {
        None => values.first().cloned().unwrap_or_else(|| quote!(0.0)),
        Some((&n, rest)) => {
            let chunk: usize = rest.iter().product();
            let items = (0..n).map(|i| nest(rest, &values[i * chunk..(i + 1) * chunk]));
            quote!([#(#items),*])
        }
    }
}

/// `[i][j]…` of one index.
fn subscript(index: &[usize]) -> TokenStream {
    let idx = index.iter().map(|&i| Literal::usize_unsuffixed(i));
    quote!(#([#idx])*)
}

/// A slot's documentation as a doc line. The layout's docs are the controller's own words
/// (Greek letters and all, no model text); control characters are blanked all the same, so a
/// doc is one line whatever it holds (a doc attribute's string literal escapes the rest).
fn doc(s: &Slot) -> String {
    let text: String = s
        .doc
        .chars()
        .map(|c| if c.is_control() || matches!(c, '\u{2028}' | '\u{2029}') { ' ' } else { c })
        .collect();
    format!(" {text}")
}

/// The values of a slot of `dims.len()` dimensions at `place` as one slice, row-major.
fn flat_of(place: TokenStream, rank: usize) -> TokenStream {
    match rank {
        0 => quote!(core::slice::from_ref(&#place)),
        1 => quote!(&#place),
        2 => quote!(#place.as_flattened()),
        _ => quote!(#place.as_flattened().as_flattened()),
    }
}

/// The values of a slot at `place` as the receiver of a slice method, row-major.
fn flat_mut_of(place: TokenStream, rank: usize) -> TokenStream {
    match rank {
        0 => quote!(core::slice::from_mut(&mut #place)),
        1 => place,
        2 => quote!(#place.as_flattened_mut()),
        _ => quote!(#place.as_flattened_mut().as_flattened_mut()),
    }
}

/// Everything the controller adds to the generated file.
pub struct ControlItems {
    /// The items.
    pub tokens: TokenStream,
    /// Operations of `control_step_joint` (its rates and the shared tick).
    pub joint_ops: OpCounts,
    /// Operations of `control_step_cartesian` (its rates and the shared tick).
    pub cartesian_ops: OpCounts,
    /// Nodes of the three traced graphs (both modes' rates, the shared tick) before pruning.
    pub graph_nodes: usize,
}

/// Traces both modes and emits the controller's items.
pub fn items(model: &Model, math: Math) -> Result<ControlItems, GenerateError> {
    let joint = trace::trace_rates(model, Mode::Joint)?;
    let cartesian = trace::trace_rates(model, Mode::Cartesian)?;
    let tick = trace::trace_tick(model)?;
    // The modes differ only in their reference: one configuration, state, measurement and
    // command structure serve both.
    for g in [Group::Config, Group::State, Group::Measurement, Group::Command] {
        let a: Vec<_> = joint.layout.slots(g).map(|s| (s.name, s.dims.clone(), s.offset)).collect();
        let b: Vec<_> = cartesian.layout.slots(g).map(|s| (s.name, s.dims.clone(), s.offset)).collect();
        if a != b {
            return Err(GenerateError::Parse("the controller's layouts differ between modes".into()));
        }
    }
    // Model constants are printed as numbers here: names belong to the model's functions.
    let unnamed = |g: &crate::symbolic::Graph| vec![None; g.names().len()];
    let (nj, nc, nt) = (unnamed(&joint.graph), unnamed(&cartesian.graph), unnamed(&tick.graph));
    let functions = step::functions([&joint, &cartesian], &tick, math, [&nj, &nc, &nt])?;
    let l = &joint.layout;
    let structs = [
        structs::group_struct(l, Group::Config, Mode::Joint, "The controller's gains, filter coefficients, adaptation rates, bounds and initial estimates (vdc-control.md §2, §4); `Default` is the model's.")?,
        structs::group_struct(l, Group::State, Mode::Joint, "Everything the controller remembers between ticks: filter states, histories, estimates and their last adaptation signals.")?,
        structs::group_struct(l, Group::Measurement, Mode::Joint, "One tick's measurement as the step functions read it (`Measurement` is the user's form).")?,
        structs::group_struct(l, Group::Reference, Mode::Joint, "The desired motion in joint mode: coordinates, rates, accelerations.")?,
        structs::group_struct(&cartesian.layout, Group::Reference, Mode::Cartesian, "The desired motion in Cartesian mode: end-effector position, velocity and acceleration in world axes.")?,
        structs::group_struct(l, Group::Command, Mode::Joint, "One tick's command: valve commands, required cylinder forces and drive torques, required coordinate rates.")?,
    ];
    let default = structs::config_default(l, model)?;
    let initial = structs::initial_state(l, model)?;
    let checks = [checks::input_checks(l, model)?, checks::input_checks(&cartesian.layout, model)?];
    let steps = functions.items([&checks[0], &checks[1]])?;
    let user = api::user_api(l, &cartesian.layout)?;
    let errors = checks::error_items(l)?;
    Ok(ControlItems {
        tokens: quote! {
            #(#structs)*
            #default
            #initial
            #user
            #errors
            #steps
        },
        joint_ops: functions.ops(Mode::Joint),
        cartesian_ops: functions.ops(Mode::Cartesian),
        graph_nodes: joint.graph.nodes().len() + cartesian.graph.nodes().len() + tick.graph.nodes().len(),
    })
}
