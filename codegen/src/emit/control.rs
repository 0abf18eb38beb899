//! The controller in the generated code: [`crate::control::step::step`] traced on [`Sym`] in
//! each mode, emitted as `control_step_joint` / `control_step_cartesian`, with the structures of
//! its inputs and outputs (one per [`Group`] of the [`ControlLayout`], fields from its slots),
//! the fail-safe checks of [`crate::control::checks`] as `if`s, and the user's `Controller`
//! around them.
//!
//! The trace numbers the inputs group after group — Config, State, Measurement, Reference, each
//! at its layout offsets — and returns the new State, then the Command. Everything in the
//! configuration stays an input (gains, bounds and initial estimates change at run time without
//! rebuilding); only the model's geometry folds.

use super::function::{self, Function, Source};
use super::tokens::literal;
use super::{sanitize, GenerateError, Math, OpCounts};
use crate::control::checks::{self, Test};
use crate::control::layout::{ControlLayout, Group, Mode, Slot};
use crate::control::step::{self, ControlPlan, ControlScratch, StepInput, StepOutput};
use crate::model::Model;
use crate::symbolic::{self, Graph, Sym};
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};

/// The groups the step reads, in input-numbering order.
pub const INPUT_GROUPS: [Group; 4] = [Group::Config, Group::State, Group::Measurement, Group::Reference];

/// One mode's traced tick.
#[derive(Debug, Clone)]
pub struct TracedControl {
    /// All operations.
    pub graph: Graph,
    /// The layout of its inputs and outputs.
    pub layout: ControlLayout,
    /// The mode traced.
    pub mode: Mode,
    /// The fail-safe `if`s on its inputs.
    pub checks: TokenStream,
    /// The new state, in [`Group::State`] layout order.
    pub state: Vec<Sym>,
    /// The command, in [`Group::Command`] layout order.
    pub command: Vec<Sym>,
}

impl TracedControl {
    /// The input index of the first value of group `g` ([`INPUT_GROUPS`] order).
    pub fn first_input(&self, g: Group) -> usize {
        INPUT_GROUPS.iter().take_while(|&&h| h != g).map(|&h| self.layout.len(h)).sum()
    }

    /// Flattens one tick's inputs in the trace's numbering (config, state, measurement,
    /// reference), for [`Graph::eval_into`].
    pub fn flatten(&self, config: &[f64], state: &[f64], measurement: &[f64], reference: &[f64]) -> Vec<f64> {
        config.iter().chain(state).chain(measurement).chain(reference).copied().collect()
    }
}

/// Runs one controller tick of `model` in `mode` on symbols.
pub fn trace(model: &Model, mode: Mode) -> Result<TracedControl, GenerateError> {
    let layout = ControlLayout::new(model, mode);
    let checks = input_checks(&layout, model)?;
    let lens = INPUT_GROUPS.map(|g| layout.len(g));
    let (nstate, ncommand) = (layout.len(Group::State), layout.len(Group::Command));
    let (graph, (state, command)) = symbolic::trace(|| {
        let plan = ControlPlan::<Sym>::new(model, mode);
        let mut scratch = ControlScratch::new(&plan);
        let mut next = 0u32;
        let inputs = lens.map(|len| {
            (0..len)
                .map(|_| {
                    next += 1;
                    Sym::input(next - 1)
                })
                .collect::<Vec<_>>()
        });
        let zero = <Sym as num_traits::Zero>::zero();
        let (mut state, mut command) = (vec![zero; nstate], vec![zero; ncommand]);
        let input = StepInput {
            config: &inputs[0],
            state: &inputs[1],
            measurement: &inputs[2],
            reference: &inputs[3],
        };
        step::step(&plan, &mut scratch, &input, &mut StepOutput { state: &mut state, command: &mut command });
        (state, command)
    })?;
    Ok(TracedControl { graph, layout, mode, checks, state, command })
}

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

/// The `let` names and sources of every input of `t`, in input numbering: `<slot>_<i>_<j>`
/// read from `<parameter>.<slot>[i][j]`; reference values are `desired_…` (the measurement
/// has the same slot names).
fn input_names(t: &TracedControl) -> Result<Vec<(String, TokenStream)>, GenerateError> {
    let mut out = Vec::new();
    for g in INPUT_GROUPS {
        let p = parameter(g);
        let prefix = if g == Group::Reference { "desired_" } else { "" };
        let mut values = vec![(String::new(), TokenStream::new()); t.layout.len(g)];
        for s in t.layout.slots(g) {
            let f = field(s)?;
            for (k, index) in indices(&s.dims).into_iter().enumerate() {
                let suffix: String = index.iter().map(|i| format!("_{i}")).collect();
                let sub = subscript(&index);
                values[s.offset + k] = (format!("{prefix}{}{suffix}", s.name), quote!(#p.#f #sub));
            }
        }
        out.extend(values);
    }
    Ok(out)
}

/// Names the body of a step function must not take.
const RESERVED: [&str; 8] =
    ["config", "state", "measurement", "reference", "next", "command", "libm", "core"];

/// One mode's step function, scheduled.
pub struct StepFunction<'a> {
    /// The trace.
    pub traced: &'a TracedControl,
    /// Its body.
    pub body: Function<'a>,
}

/// Schedules the step function of a traced mode.
pub fn function<'a>(
    t: &'a TracedControl,
    math: Math,
    constants: &'a [Option<function::Constant>],
) -> Result<StepFunction<'a>, GenerateError> {
    let source = Source {
        graph: &t.graph,
        constants,
        math,
        inputs: input_names(t)?,
        blocks: &[],
        reserved: &RESERVED,
    };
    let roots: Vec<Sym> = t.command.iter().chain(&t.state).copied().collect();
    Ok(StepFunction { traced: t, body: function::schedule(&source, &roots, None, false)? })
}

impl StepFunction<'_> {
    /// Operations of the tick.
    pub fn ops(&self) -> OpCounts {
        self.body.ops()
    }

    /// The literal of group `g`'s structure from the traced values `values`.
    fn literal(&self, g: Group, values: &[Sym]) -> Result<TokenStream, GenerateError> {
        let name = struct_name(g, self.traced.mode);
        let fields = self
            .traced
            .layout
            .slots(g)
            .map(|s| {
                let f = field(s)?;
                let v = values[s.offset..s.offset + size(s)]
                    .iter()
                    .map(|v| self.body.value(v))
                    .collect::<Result<Vec<_>, _>>()?;
                let v = nest(&s.dims, &v);
                Ok(quote!(#f: #v))
            })
            .collect::<Result<Vec<_>, GenerateError>>()?;
        Ok(quote!(#name { #(#fields),* }))
    }

    /// `control_step_joint` or `control_step_cartesian`.
    pub fn item(&self) -> Result<TokenStream, GenerateError> {
        let t = self.traced;
        let (name, what) = match t.mode {
            Mode::Joint => (
                format_ident!("control_step_joint"),
                "joint mode: desired coordinates, rates and accelerations",
            ),
            Mode::Cartesian => (
                format_ident!("control_step_cartesian"),
                "Cartesian mode: desired end-effector position, velocity and acceleration",
            ),
        };
        let reference = struct_name(Group::Reference, t.mode);
        let doc = format!(
            " One controller tick in {what} (vdc-control.md §1): filters, measured kinematics, required \
             rates, required velocities and their derivatives, adaptive required net forces, the force \
             recursion on them and the actuator level. On an input error nothing is written; on a \
             result that is not finite `next` and `command` hold it: discard both (as [`Controller`] \
             does) and apply [`SafeCommand::safe_command`]."
        );
        let checks = &t.checks;
        let body = self.body.statements();
        let command = self.literal(Group::Command, &t.command)?;
        let state = self.literal(Group::State, &t.state)?;
        let allow = super::template::allow();
        Ok(quote! {
            #[doc = #doc]
            ///
            /// # Errors
            /// A measurement or reference value that is not finite, a pressure outside
            /// `[0, 2 ×` the model's supply pressure`]`, a coordinate outside `COORDINATE_RANGES`;
            /// a command or next state that is not finite.
            #allow
            #[allow(clippy::too_many_arguments, unused_variables)]
            pub fn #name(
                config: &ControllerConfig,
                state: &ControllerState,
                measurement: &RawMeasurement,
                reference: &#reference,
                next: &mut ControllerState,
                command: &mut Command,
            ) -> Result<(), ControlError> {
                #checks
                #body
                *command = #command;
                *next = #state;
                command.check()?;
                next.check()
            }
        })
    }
}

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

/// The generated `ControlGroup` variant of a group.
fn group_variant(g: Group) -> Ident {
    format_ident!("{}", format!("{g:?}"))
}

/// The fail-safe `if`s of [`checks::input_checks`] on the raw measurement and reference, in
/// its order, each writing the comparisons of [`checks::Test::fails`].
fn input_checks(layout: &ControlLayout, model: &Model) -> Result<TokenStream, GenerateError> {
    let mut out = Vec::new();
    for c in checks::input_checks(layout, model) {
        let v = value_of(layout, c.group, c.field, c.index)?;
        let (group, field, index) = (group_variant(c.group), c.field, Literal::usize_unsuffixed(c.index));
        out.push(match c.test {
            Test::Finite => quote! {
                if !#v.is_finite() {
                    return Err(ControlError::NonFinite { group: ControlGroup::#group, field: #field, index: #index, value: #v });
                }
            },
            Test::Range { min, max } => {
                let (lo, hi) = (literal(min)?, literal(max)?);
                quote! {
                    if !(#v >= #lo && #v <= #hi) {
                        return Err(ControlError::OutOfRange {
                            group: ControlGroup::#group, field: #field, index: #index, value: #v, min: #lo, max: #hi,
                        });
                    }
                }
            }
        });
    }
    Ok(quote!(#(#out)*))
}

/// `ControlGroup`, `ControlError` (the runtime's, in this code's number type: the variants of
/// [`checks::ControlError`] a tick can return, with its words), `safe_command` and
/// `Command::check` ([`checks::check_command`]).
fn error_items(layout: &ControlLayout) -> Result<TokenStream, GenerateError> {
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

        #command_check
        #state_check
    })
}

/// `fn check(&self)` of group `g`'s structure: `Ok` when every value is finite, else the
/// `variant` error naming the first one (the order of `control::checks::check_command` and
/// `check_state`: slot by slot, row-major).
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

/// The structure of group `g` (its fields the layout's slots, documented), with `LEN`,
/// `from_flat` and `to_flat` in layout order.
fn group_struct(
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
        let all = indices(&s.dims);
        let flat: Vec<TokenStream> = (0..all.len())
            .map(|k| {
                let i = Literal::usize_unsuffixed(s.offset + k);
                quote!(values[#i])
            })
            .collect();
        let v = nest(&s.dims, &flat);
        from.push(quote!(#f: #v,));
        for (k, index) in all.iter().enumerate() {
            let (i, sub) = (Literal::usize_unsuffixed(s.offset + k), subscript(index));
            to.push(quote!(out[#i] = self.#f #sub;));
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
            #[allow(clippy::too_many_lines)]
            pub fn from_flat(values: &[f64; #len]) -> Self {
                #name { #(#from)* }
            }

            /// The values in layout order.
            #[allow(clippy::too_many_lines)]
            pub fn to_flat(&self) -> [f64; #len] {
                let mut out = [0.0; #len];
                #(#to)*
                out
            }
        }
    })
}

/// `ControllerConfig::default()`: the model's values (`ControlLayout::config_values`).
fn config_default(layout: &ControlLayout, model: &Model) -> Result<TokenStream, GenerateError> {
    let values = layout.config_values(model).into_iter().map(literal).collect::<Result<Vec<_>, _>>()?;
    let len = Literal::usize_unsuffixed(values.len());
    Ok(quote! {
        /// The model's controller values (its `controller:` section or the published defaults).
        #[allow(clippy::approx_constant, clippy::pedantic)]
        pub const DEFAULT_CONTROLLER_CONFIG: [f64; #len] = [#(#values),*];

        impl Default for ControllerConfig {
            /// The model's values: [`DEFAULT_CONTROLLER_CONFIG`].
            fn default() -> Self {
                ControllerConfig::from_flat(&DEFAULT_CONTROLLER_CONFIG)
            }
        }
    })
}

/// Everything the controller adds to the generated file.
pub struct ControlItems {
    /// The items.
    pub tokens: TokenStream,
    /// Operations of `control_step_joint`.
    pub joint_ops: OpCounts,
    /// Operations of `control_step_cartesian`.
    pub cartesian_ops: OpCounts,
    /// Nodes of the two traced graphs before pruning.
    pub graph_nodes: usize,
}

/// Traces both modes and emits the controller's items.
pub fn items(model: &Model, math: Math) -> Result<ControlItems, GenerateError> {
    let joint = trace(model, Mode::Joint)?;
    let cartesian = trace(model, Mode::Cartesian)?;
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
    let (nj, nc) = (vec![None; joint.graph.names().len()], vec![None; cartesian.graph.names().len()]);
    let fj = function(&joint, math, &nj)?;
    let fc = function(&cartesian, math, &nc)?;
    let l = &joint.layout;
    let structs = [
        group_struct(l, Group::Config, Mode::Joint, "The controller's gains, filter coefficients, adaptation rates, bounds and initial estimates (vdc-control.md §2, §4); `Default` is the model's.")?,
        group_struct(l, Group::State, Mode::Joint, "Everything the controller remembers between ticks: filter states, histories, estimates and their last adaptation signals.")?,
        group_struct(l, Group::Measurement, Mode::Joint, "One tick's measurement as the step functions read it (`Measurement` is the user's form).")?,
        group_struct(l, Group::Reference, Mode::Joint, "The desired motion in joint mode: coordinates, rates, accelerations.")?,
        group_struct(&cartesian.layout, Group::Reference, Mode::Cartesian, "The desired motion in Cartesian mode: end-effector position, velocity and acceleration in world axes.")?,
        group_struct(l, Group::Command, Mode::Joint, "One tick's command: valve commands, required cylinder forces and drive torques, required coordinate rates.")?,
    ];
    let default = config_default(l, model)?;
    let initial = initial_state(l, model)?;
    let (sj, sc) = (fj.item()?, fc.item()?);
    let user = user_api(l, &cartesian.layout)?;
    let errors = error_items(l)?;
    Ok(ControlItems {
        tokens: quote! {
            #(#structs)*
            #default
            #initial
            #user
            #errors
            #sj
            #sc
        },
        joint_ops: fj.ops(),
        cartesian_ops: fc.ops(),
        graph_nodes: joint.graph.nodes().len() + cartesian.graph.nodes().len(),
    })
}

/// `ControllerState::initial`: a fresh controller's state (`ControlLayout::initial_state`).
fn initial_state(layout: &ControlLayout, model: &Model) -> Result<TokenStream, GenerateError> {
    let values = layout.initial_state(model).into_iter().map(literal).collect::<Result<Vec<_>, _>>()?;
    let len = Literal::usize_unsuffixed(values.len());
    Ok(quote! {
        /// A fresh controller's state at the model's configuration.
        #[allow(clippy::approx_constant, clippy::pedantic)]
        pub const INITIAL_CONTROLLER_STATE: [f64; #len] = [#(#values),*];
    })
}

/// The slot of the measurement saying whether `theta_dot` was measured (1) or is to be
/// differenced from the filtered θ (0).
const MEASURED_FLAG: &str = "theta_dot_measured";

/// The user's API around the step functions: `Measurement` (θ̇ optional), `Reference` (either
/// mode), `Controller` (state committed only on success).
fn user_api(joint: &ControlLayout, cartesian: &ControlLayout) -> Result<TokenStream, GenerateError> {
    // Measurement: the raw slots, θ̇ an Option, without the flag.
    let mut fields = Vec::new();
    let mut raw = Vec::new();
    let mut from_raw = Vec::new();
    for s in joint.slots(Group::Measurement) {
        let (f, ty, d) = (field(s)?, slot_type(&s.dims), doc(s));
        match s.name {
            MEASURED_FLAG => raw.push(quote!(#f: if self.theta_dot.is_some() { 1.0 } else { 0.0 },)),
            "theta_dot" => {
                let flag = format_ident!("{MEASURED_FLAG}");
                from_raw.push(quote!(theta_dot: if raw.#flag > 0.0 { Some(raw.theta_dot) } else { None },));
                let zero = nest(&s.dims, &vec![quote!(0.0); size(s)]);
                fields.push(quote! {
                    /// Coordinate rates, rad/s or m/s, when measured; `None`: the controller
                    /// differences its filtered θ (two samples apart, as published).
                    pub theta_dot: Option<#ty>,
                });
                raw.push(quote!(theta_dot: self.theta_dot.unwrap_or(#zero),));
            }
            _ => {
                fields.push(quote!(#[doc = #d] pub #f: #ty,));
                raw.push(quote!(#f: self.#f,));
                from_raw.push(quote!(#f: raw.#f,));
            }
        }
    }
    let variant = |l: &ControlLayout, name: &str| -> Result<(TokenStream, TokenStream), GenerateError> {
        let mut fs = Vec::new();
        let mut names = Vec::new();
        for s in l.slots(Group::Reference) {
            let (f, ty, d) = (field(s)?, slot_type(&s.dims), doc(s));
            fs.push(quote!(#[doc = #d] #f: #ty,));
            names.push(f);
        }
        let v = format_ident!("{name}");
        Ok((quote!(#(#fs)*), quote!(Reference::#v { #(#names),* })))
    };
    let (jfields, jpat) = variant(joint, "Joint")?;
    let (cfields, cpat) = variant(cartesian, "Cartesian")?;
    let jnames = joint.slots(Group::Reference).map(field).collect::<Result<Vec<_>, _>>()?;
    let cnames = cartesian.slots(Group::Reference).map(field).collect::<Result<Vec<_>, _>>()?;
    // A fresh state: the layout's, with every estimate at the configuration's initial value
    // (`<x>_estimate` from `<x>_initial`), so a configuration changed at run time starts there.
    let mut seeds = Vec::new();
    for s in joint.slots(Group::State) {
        if let Some(base) = s.name.strip_suffix("_estimate") {
            let init = format!("{base}_initial");
            if let Some(c) = joint.slots(Group::Config).find(|c| c.name == init && c.dims == s.dims) {
                let (fs, fc) = (field(s)?, field(c)?);
                seeds.push(quote!(state.#fs = config.#fc;));
            }
        }
    }
    Ok(quote! {
        /// One tick's measurement (SI units: rad, m, Pa).
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct Measurement {
            #(#fields)*
        }

        impl Measurement {
            /// The raw form the step functions read.
            pub fn raw(&self) -> RawMeasurement {
                RawMeasurement { #(#raw)* }
            }

            /// The measurement of a raw one (θ̇ measured when its flag is positive).
            pub fn from_raw(raw: &RawMeasurement) -> Self {
                Measurement { #(#from_raw)* }
            }
        }

        impl From<JointReference> for Reference {
            fn from(r: JointReference) -> Self {
                let JointReference { #(#jnames),* } = r;
                #jpat
            }
        }

        impl From<CartesianReference> for Reference {
            fn from(r: CartesianReference) -> Self {
                let CartesianReference { #(#cnames),* } = r;
                #cpat
            }
        }

        /// The desired motion of one tick.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub enum Reference {
            /// Joint mode: the coordinates follow θ_d (vdc-control.md §2.2).
            Joint { #jfields },
            /// Cartesian mode: the end effector's origin follows p_d in world axes.
            Cartesian { #cfields },
        }

        impl ControllerState {
            /// A fresh controller's state for `config`: nothing filtered yet, every estimate at
            /// its initial value.
            pub fn initial(config: &ControllerConfig) -> Self {
                let mut state = ControllerState::from_flat(&INITIAL_CONTROLLER_STATE);
                #(#seeds)*
                let _ = config;
                state
            }
        }

        /// The VDC controller of this manipulator: fixed-size state, no
        /// allocation, no panics. Call [`Controller::step`] once per sample period
        /// (`ControllerConfig::sample_time`).
        #[derive(Debug, Clone)]
        pub struct Controller {
            config: ControllerConfig,
            /// Two states: the current one and the one a tick writes, swapped on success (so a
            /// failed tick leaves the controller as it was, without copying the state).
            states: [ControllerState; 2],
            current: usize,
        }

        impl Controller {
            /// A fresh controller with `config` (its estimates at their initial values).
            pub fn new(config: &ControllerConfig) -> Self {
                let state = ControllerState::initial(config);
                Controller { config: *config, states: [state, state], current: 0 }
            }

            /// A controller resumed from `state`.
            pub fn with_state(config: &ControllerConfig, state: &ControllerState) -> Self {
                Controller { config: *config, states: [*state, *state], current: 0 }
            }

            /// Back to a fresh controller (same configuration).
            pub fn reset(&mut self) {
                *self = Controller::new(&self.config);
            }

            /// The configuration.
            pub fn config(&self) -> &ControllerConfig {
                &self.config
            }

            /// The state after the last successful tick.
            pub fn state(&self) -> &ControllerState {
                match self.current {
                    0 => &self.states[0],
                    _ => &self.states[1],
                }
            }

            /// One tick: the command for `measurement` and `reference`; the state advances only
            /// when it is `Ok`. On an error apply [`SafeCommand::safe_command`].
            ///
            /// # Errors
            /// A measurement or reference value that is not finite, a pressure outside
            /// `[0, 2 ×` the model's supply pressure`]`, a coordinate outside `COORDINATE_RANGES`;
            /// a command or next state that is not finite.
            pub fn step(&mut self, measurement: &Measurement, reference: &Reference) -> Result<Command, ControlError> {
                let raw = measurement.raw();
                let mut command = Command::ZERO;
                let [a, b] = &mut self.states;
                let (from, to) = match self.current {
                    0 => (&*a, b),
                    _ => (&*b, a),
                };
                match *reference {
                    #jpat => control_step_joint(&self.config, from, &raw, &JointReference { #(#jnames),* }, to, &mut command)?,
                    #cpat => control_step_cartesian(&self.config, from, &raw, &CartesianReference { #(#cnames),* }, to, &mut command)?,
                }
                self.current ^= 1;
                Ok(command)
            }
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::step::{ControlPlan, ControlScratch};

    fn model() -> Model {
        Model::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/../model.yaml")).unwrap()
    }

    /// The traced tick, interpreted, computes what the `f64` tick computes, bit for bit, over a
    /// few ticks carrying the state (codegen bugs found without compiling anything); a changed
    /// gain changes the command (negative control).
    #[test]
    fn traced_tick_equals_the_f64_tick() {
        let model = model();
        for mode in [Mode::Joint, Mode::Cartesian] {
            let t = trace(&model, mode).unwrap();
            let l = &t.layout;
            let plan = ControlPlan::<f64>::new(&model, mode);
            let mut scratch = ControlScratch::new(&plan);
            let config = l.config_values(&model);
            let mut state = l.initial_state(&model);
            let home = model.home();
            let mut values = Vec::new();
            for k in 0..20 {
                let mut m = vec![0.0; l.len(Group::Measurement)];
                let mut r = vec![0.0; l.len(Group::Reference)];
                let x = 1e-3 * k as f64;
                for (i, h) in home.iter().enumerate() {
                    m[l.range(Group::Measurement, "theta").start + i] = h + x * (i as f64 + 1.0) * 0.1;
                    m[l.range(Group::Measurement, "theta_dot").start + i] = 0.05 * (i as f64 - 1.0);
                }
                m[l.range(Group::Measurement, "theta_dot_measured").start] = (k % 2) as f64;
                for (j, v) in m[l.range(Group::Measurement, "pressure_a")].iter_mut().enumerate() {
                    *v = 80e5 + 1e5 * j as f64 + 1e4 * k as f64;
                }
                for v in &mut m[l.range(Group::Measurement, "pressure_b")] {
                    *v = 60e5 - 2e4 * k as f64;
                }
                for (name, v) in [("supply_pressure", 190e5), ("return_pressure", 10e5)] {
                    if let Some(s) = l.slot(Group::Measurement, name) {
                        m[s.offset] = v;
                    }
                }
                for (i, v) in r.iter_mut().enumerate() {
                    *v = match mode {
                        Mode::Joint if i < home.len() => home[i] + 0.01,
                        _ => 0.1 * (i as f64 + 1.0) + x,
                    };
                }
                let (mut next, mut command) = (vec![0.0; state.len()], vec![0.0; l.len(Group::Command)]);
                let input = StepInput { config: &config, state: &state, measurement: &m, reference: &r };
                step::step(
                    &plan,
                    &mut scratch,
                    &input,
                    &mut StepOutput { state: &mut next, command: &mut command },
                );
                t.graph.eval_into(&t.flatten(&config, &state, &m, &r), &mut values);
                for (i, (s, v)) in t.command.iter().zip(&command).enumerate() {
                    assert_eq!(values[s.0 as usize].to_bits(), v.to_bits(), "{mode:?} tick {k}: command {i}");
                }
                for (i, (s, v)) in t.state.iter().zip(&next).enumerate() {
                    assert_eq!(values[s.0 as usize].to_bits(), v.to_bits(), "{mode:?} tick {k}: state {i}");
                }
                // Negative control: another body gain, another command.
                let mut other = config.clone();
                // The last body's (the base's does not reach the cylinders).
                other[l.range(Group::Config, "body_gain").end - 5] *= 2.0;
                let mut changed = Vec::new();
                t.graph.eval_into(&t.flatten(&other, &state, &m, &r), &mut changed);
                assert!(t.command.iter().any(|s| changed[s.0 as usize] != values[s.0 as usize]));
                state = next;
            }
        }
    }

    /// The file with the controller parses, names both step functions and the user's API, and
    /// reports their operations.
    #[test]
    fn the_controller_is_emitted() {
        let model = model();
        let g = crate::emit::Config::new().generate(&model).unwrap();
        for item in [
            "pub fn control_step_joint(",
            "pub fn control_step_cartesian(",
            "pub struct Controller {",
            "pub struct ControllerConfig {",
            "pub enum Reference {",
            "fn safe_command(&self) -> Command",
        ] {
            assert!(g.code.contains(item), "missing: {item}");
        }
        let (j, c) = (g.control_joint_ops.unwrap(), g.control_cartesian_ops.unwrap());
        assert!(j.total() > g.evaluate_ops.total() && c.total() > j.total() / 2, "{j} / {c}");
        assert!(j.choice > 0, "{j}");
        let without = crate::emit::Config::new().controller(false).generate(&model).unwrap();
        assert!(!without.code.contains("control_step_joint") && without.control_joint_ops.is_none());
    }
}
