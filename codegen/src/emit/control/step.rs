//! The step functions: `control_step_joint` and `control_step_cartesian` (the input checks and
//! the mode's required rates), each handing its rates to `control_tick`, the rest of the tick,
//! which both modes share.

use super::trace::{TracedRates, TracedTick};
use super::{field, indices, nest, parameter, struct_name, subscript, INPUT_GROUPS, TICK_GROUPS};
use crate::control::layout::{ControlLayout, Group, Mode};
use crate::emit::function::{self, Function, Source};
use crate::emit::{GenerateError, Math, OpCounts};
use crate::symbolic::{Graph, Sym};
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};

/// The name and source of every input of `groups` of `layout`, in input numbering: read from
/// `<parameter>.<slot>[i][j]` where used, or, when many operations read it, as
/// `<slot>_<i>_<j>` (reference values `desired_…`: the measurement has the same slot names).
fn group_inputs(
    layout: &ControlLayout,
    groups: &[Group],
) -> Result<Vec<(String, TokenStream)>, GenerateError> {
    let mut out = Vec::new();
    for &g in groups {
        let p = parameter(g);
        let prefix = if g == Group::Reference { "desired_" } else { "" };
        let mut values = vec![(String::new(), TokenStream::new()); layout.len(g)];
        for s in layout.slots(g) {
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

/// The rate parameters of `control_tick`, in its input order.
const RATES: [&str; 4] = ["theta", "theta_dot", "theta_r", "theta_r_dot"];

/// Names the body of a step function must not take.
const RESERVED: [&str; 19] = [
    "config",
    "state",
    "measurement",
    "reference",
    "next",
    "command",
    "libm",
    "core",
    "vdcgen_runtime",
    "control_tick",
    "theta",
    "theta_dot",
    "theta_r",
    "theta_r_dot",
    "abs",
    "clamp",
    "max",
    "min",
    "select",
];

fn source<'a>(
    graph: &'a Graph,
    constants: &'a [Option<function::Constant>],
    math: Math,
    inputs: Vec<(String, TokenStream)>,
    blocks: &'a [crate::emit::plan::Block],
) -> Source<'a> {
    Source { graph, constants, math, inputs, blocks, reserved: &RESERVED, inline_inputs: true }
}

/// The slots of the state that `state` writes whole, with their values; an error for a slot
/// written in part.
fn written_slots<'s>(
    layout: &'s ControlLayout,
    state: &[Option<Sym>],
) -> Result<Vec<(&'s crate::control::layout::Slot, Vec<Sym>)>, GenerateError> {
    let mut out = Vec::new();
    for s in layout.slots(Group::State) {
        let values: Vec<Option<Sym>> = state[s.range()].to_vec();
        match (values.iter().all(Option::is_some), values.iter().all(Option::is_none)) {
            (true, _) => out.push((s, values.into_iter().flatten().collect())),
            (_, true) => {}
            _ => {
                return Err(GenerateError::Parse(format!(
                    "controller state slot `{}` is written in part by one piece of the tick",
                    s.name.escape_debug()
                )))
            }
        }
    }
    Ok(out)
}

/// A mode's step function and the shared tick, scheduled.
pub struct StepFunctions<'a> {
    rates: [(&'a TracedRates, Function<'a>); 2],
    tick: (&'a TracedTick, Function<'a>),
}

/// Schedules the step functions of both modes' rates and the shared tick.
pub fn functions<'a>(
    rates: [&'a TracedRates; 2],
    tick: &'a TracedTick,
    math: Math,
    constants: [&'a [Option<function::Constant>]; 3],
) -> Result<StepFunctions<'a>, GenerateError> {
    let rate = |r: &'a TracedRates, constants| -> Result<_, GenerateError> {
        let src = source(&r.graph, constants, math, group_inputs(&r.layout, &INPUT_GROUPS)?, &r.blocks);
        let roots: Vec<Sym> = r.rates.iter().copied().chain(r.state.iter().flatten().copied()).collect();
        Ok((r, function::schedule(&src, &roots, None, false)?))
    };
    let mut inputs = group_inputs(&tick.layout, &TICK_GROUPS)?;
    for what in RATES {
        let p = Ident::new(what, Span::call_site());
        inputs.extend((0..tick.layout.coordinates).map(|k| {
            let i = Literal::usize_unsuffixed(k);
            (format!("{what}_{k}"), quote!(#p[#i]))
        }));
    }
    let src = source(&tick.graph, constants[2], math, inputs, &tick.blocks);
    let roots: Vec<Sym> = tick.command.iter().copied().chain(tick.state.iter().flatten().copied()).collect();
    let tick_fn = function::schedule(&src, &roots, None, false)?;
    Ok(StepFunctions {
        rates: [rate(rates[0], constants[0])?, rate(rates[1], constants[1])?],
        tick: (tick, tick_fn),
    })
}

/// The operations of a tick: its rates and the shared tick (critical paths in series).
fn sum(a: OpCounts, b: OpCounts) -> OpCounts {
    OpCounts {
        add: a.add + b.add,
        mul: a.mul + b.mul,
        div: a.div + b.div,
        neg: a.neg + b.neg,
        sqrt: a.sqrt + b.sqrt,
        trig: a.trig + b.trig,
        choice: a.choice + b.choice,
        critical_path: a.critical_path + b.critical_path,
    }
}

impl StepFunctions<'_> {
    /// Operations of one tick in `mode`: its rates, then the shared tick.
    pub fn ops(&self, mode: Mode) -> OpCounts {
        let r = &self.rates[usize::from(mode == Mode::Cartesian)].1;
        sum(r.ops(), self.tick.1.ops())
    }

    /// `control_step_joint`, `control_step_cartesian` and `control_tick`.
    pub fn items(&self, checks: [&TokenStream; 2]) -> Result<TokenStream, GenerateError> {
        let mut out = Vec::new();
        for ((t, body), checks) in self.rates.iter().zip(checks) {
            out.push(step_item(t, body, checks)?);
        }
        out.push(self.tick_item()?);
        Ok(quote!(#(#out)*))
    }

    fn tick_item(&self) -> Result<TokenStream, GenerateError> {
        let (t, body) = (&self.tick.0, &self.tick.1);
        let n = Literal::usize_unsuffixed(t.layout.coordinates);
        let mut command = Vec::new();
        for s in t.layout.slots(Group::Command) {
            let f = field(s)?;
            let v = t.command[s.range()].iter().map(|v| body.value(v)).collect::<Result<Vec<_>, _>>()?;
            let v = nest(&s.dims, &v);
            command.push(quote!(#f: #v));
        }
        let mut state = Vec::new();
        for (s, values) in written_slots(&t.layout, &t.state)? {
            let f = field(s)?;
            let v = values.iter().map(|v| body.value(v)).collect::<Result<Vec<_>, _>>()?;
            let v = nest(&s.dims, &v);
            state.push(quote!(#f: #v));
        }
        let stmts = body.statements();
        let allow = crate::emit::template::allow();
        let rates = RATES.map(|r| Ident::new(r, Span::call_site()));
        Ok(quote! {
            /// The tick after the required rates, shared by both modes: the pressure filters,
            /// the measured kinematics, the required velocities and their derivatives (the
            /// forward pass on dual numbers), each body's adaptation and required net force, the
            /// force recursion on them and the actuator level (vdc-control.md §2.1, §2.3–§2.6),
            /// from the filtered coordinates `theta`, the rates `theta_dot` and the required
            /// rates `theta_r`, `theta_r_dot`. Writes the state the rates did not.
            ///
            /// # Errors
            /// A command or next state that is not finite.
            #allow
            #[allow(clippy::too_many_arguments, unused_variables)]
            #[inline(never)]
            fn control_tick(
                config: &ControllerConfig,
                state: &ControllerState,
                measurement: &RawMeasurement,
                #(#rates: &[f64; #n],)*
                next: &mut ControllerState,
                command: &mut Command,
            ) -> Result<(), ControlError> {
                #stmts
                *command = Command { #(#command),* };
                *next = ControllerState { #(#state,)* ..*next };
                command.check()?;
                next.check()
            }
        })
    }
}

/// One mode's step function: its checks, its rates, the state they write, the shared tick.
fn step_item(
    t: &TracedRates,
    body: &Function<'_>,
    checks: &TokenStream,
) -> Result<TokenStream, GenerateError> {
    let (name, what) = match t.mode {
        Mode::Joint => {
            (format_ident!("control_step_joint"), "joint mode: desired coordinates, rates and accelerations")
        }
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
    let stmts = body.statements();
    let mut writes = Vec::new();
    for (s, values) in written_slots(&t.layout, &t.state)? {
        let f = field(s)?;
        let v = values.iter().map(|v| body.value(v)).collect::<Result<Vec<_>, _>>()?;
        let v = nest(&s.dims, &v);
        writes.push(quote!(next.#f = #v;));
    }
    let n = t.layout.coordinates;
    let rates = (0..4)
        .map(|r| {
            let v =
                t.rates[r * n..(r + 1) * n].iter().map(|v| body.value(v)).collect::<Result<Vec<_>, _>>()?;
            Ok(quote!(&[#(#v),*]))
        })
        .collect::<Result<Vec<_>, GenerateError>>()?;
    let allow = crate::emit::template::allow();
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
            #stmts
            #(#writes)*
            control_tick(config, state, measurement, #(#rates,)* next, command)
        }
    })
}
