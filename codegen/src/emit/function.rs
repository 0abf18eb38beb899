//! The scheduler and namer of one generated function.
//!
//! A function computes some roots of the traced graph (its outputs and, when checked, the values
//! the domain checks read). The scheduler marks what they need, then emits it block by block in
//! the plan's order (each node after its operands, the domain checks after the loop closure), so
//! the code reads as the recursion runs. The namer gives inputs and the plan's labels their
//! names (first label wins, clashes get a numbered suffix) and every other node a temporary
//! name. Operations are counted as they are emitted.

use super::plan::{Names, Plan, SPATIAL};
use super::tokens::{self, literal};
use super::{checks, GenerateError, Math, OpCounts};
use crate::model::Model;
use crate::symbolic::{Graph, Node, Sym};
use crate::trace::Traced;
use crate::vdc::domain;
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};
use std::collections::{HashMap, HashSet};

/// What every function of one model is emitted from.
pub struct Context<'a> {
    /// The model.
    pub model: &'a Model,
    /// Its traced recursion.
    pub traced: &'a Traced,
    /// Identifiers for its names.
    pub names: &'a Names,
    /// The commented blocks, in order.
    pub plan: &'a Plan,
    /// The math library called.
    pub math: Math,
}

/// One function, scheduled and named: its statements and the names of its nodes.
pub struct Function<'g> {
    graph: &'g Graph,
    needed: Vec<bool>,
    done: Vec<bool>,
    names: HashMap<u32, Ident>,
    stmts: Vec<TokenStream>,
    ops: OpCounts,
    math: Math,
}

impl Function<'_> {
    /// The statements, in order.
    pub fn statements(&self) -> TokenStream {
        let stmts = &self.stmts;
        quote!(#(#stmts)*)
    }

    /// The operations emitted.
    pub fn ops(&self) -> OpCounts {
        self.ops
    }

    /// The expression of an output or a checked value.
    pub fn value(&self, s: &Sym) -> Result<TokenStream, GenerateError> {
        self.tok(s.0)
    }
}

/// Schedules and names the function computing `outputs`, with the domain checks when `checked`.
pub fn function<'a>(cx: &Context<'a>, outputs: &[Sym], checked: bool) -> Result<Function<'a>, GenerateError> {
    let outputs: Vec<u32> = outputs.iter().map(|s| s.0).collect();
    let graph = &cx.traced.graph;
    let checks: Vec<u32> = if checked {
        domain::checks(&cx.traced.mech, &cx.traced.ws).map(|c| c.value.0).collect()
    } else {
        Vec::new()
    };
    let mut needed = vec![false; graph.nodes().len()];
    let mut stack: Vec<u32> = outputs.iter().chain(&checks).copied().collect();
    while let Some(id) = stack.pop() {
        if !std::mem::replace(&mut needed[id as usize], true) {
            stack.extend(graph.nodes()[id as usize].operands());
        }
    }
    let mut depth = vec![0usize; graph.nodes().len()];
    for (id, n) in graph.nodes().iter().enumerate() {
        if needed[id] && !matches!(n, Node::Const(_) | Node::Input(_)) {
            depth[id] = 1 + n.operands().map(|o| depth[o as usize]).max().unwrap_or(0);
        }
    }
    let critical_path = outputs.iter().chain(&checks).map(|&o| depth[o as usize]).max().unwrap_or(0);
    let mut body = Function {
        graph,
        needed,
        done: vec![false; graph.nodes().len()],
        names: HashMap::new(),
        stmts: Vec::new(),
        ops: OpCounts { critical_path, ..OpCounts::default() },
        math: cx.math,
    };
    // Every name in the function is unique: the parameters and the generated items it
    // calls are reserved, inputs and labels are claimed in order (a clash gets a numbered
    // suffix), and only temporaries look like `t<digits>`.
    let mut taken: HashSet<String> =
        ["state", "out", "check_finite", "libm", "core"].into_iter().map(String::from).collect();
    let is_temp = |s: &str| s.len() > 1 && s.starts_with('t') && s[1..].bytes().all(|b| b.is_ascii_digit());
    let mut claim = |base: &str| {
        let mut name = base.to_string();
        let mut k = 1;
        while taken.contains(&name) || is_temp(&name) {
            name = format!("{base}_{k}");
            k += 1;
        }
        taken.insert(name.clone());
        Ident::new(&name, Span::call_site())
    };
    // Inputs: a `let` for each one used.
    for (k, (name, src)) in input_names(cx).into_iter().enumerate() {
        if let Some(id) = graph.find(Node::Input(k as u32)).filter(|&id| body.needed[id as usize]) {
            let name = claim(&name);
            body.stmts.push(quote!(let #name = #src;));
            body.names.insert(id, name);
        }
    }
    // Labels: first one wins; a label of a literal or input is not a name.
    for b in &cx.plan.blocks {
        for (label, s) in &b.items {
            let n = graph.nodes()[s.0 as usize];
            if body.needed[s.0 as usize]
                && !matches!(n, Node::Const(_) | Node::Input(_))
                && !body.names.contains_key(&s.0)
            {
                body.names.insert(s.0, claim(label));
            }
        }
    }
    for (bi, b) in cx.plan.blocks.iter().enumerate() {
        let start = body.stmts.len();
        for (_, s) in &b.items {
            if body.needed[s.0 as usize] {
                body.emit(s.0)?;
            }
        }
        if body.stmts.len() > start {
            body.stmts.insert(start, tokens::comment(&b.title));
        }
        if checked && bi + 1 == cx.plan.closure_blocks {
            body.stmts.push(checks::statements(cx, &body)?);
        }
    }
    for &o in &outputs {
        body.emit(o)?;
    }
    Ok(body)
}

/// The name and source of every runtime input, in [`crate::trace::InputLayout`] order.
fn input_names(cx: &Context<'_>) -> Vec<(String, TokenStream)> {
    let n = cx.model.coordinates.len();
    let mut out = Vec::new();
    for (group, suffix) in [("theta", ""), ("theta_dot", "_dot"), ("theta_ddot", "_ddot")] {
        let g = Ident::new(group, Span::call_site());
        for k in 0..n {
            let name = format!("{}{}", cx.names.coordinates[k], suffix);
            let idx = Literal::usize_unsuffixed(k);
            out.push((name, quote!(state.#g[#idx])));
        }
    }
    for (k, s) in SPATIAL.iter().enumerate() {
        let idx = Literal::usize_unsuffixed(k);
        out.push((format!("wrench_{s}"), quote!(state.wrench[#idx])));
    }
    const PARAMETER: [&str; 13] =
        ["mass", "com_x", "com_y", "com_z", "ixx", "ixy", "ixz", "iyx", "iyy", "iyz", "izx", "izy", "izz"];
    for (j, &b) in cx.model.runtime_bodies.iter().enumerate() {
        for (k, what) in PARAMETER.iter().enumerate() {
            let idx = Literal::usize_unsuffixed(13 * j + k);
            out.push((format!("p_{}_{what}", cx.names.bodies[b]), quote!(state.parameters[#idx])));
        }
    }
    out
}

impl Function<'_> {
    /// The expression naming node `id` (a literal, an input or a `let` already emitted).
    pub fn tok(&self, id: u32) -> Result<TokenStream, GenerateError> {
        match self.graph.nodes()[id as usize] {
            Node::Const(bits) => literal(f64::from_bits(bits)),
            _ => {
                let n = &self.names[&id];
                Ok(quote!(#n))
            }
        }
    }

    fn call(&self, f: &str, args: &[TokenStream]) -> TokenStream {
        let f = Ident::new(f, Span::call_site());
        match self.math {
            Math::Libm => quote!(libm::#f(#(#args),*)),
            Math::Std => quote!(f64::#f(#(#args),*)),
        }
    }

    /// Emits `id` after everything it depends on (iteratively: graphs are deep).
    fn emit(&mut self, root: u32) -> Result<(), GenerateError> {
        let mut stack = vec![(root, false)];
        while let Some((id, expanded)) = stack.pop() {
            if self.done[id as usize] {
                continue;
            }
            let node = self.graph.nodes()[id as usize];
            if matches!(node, Node::Const(_) | Node::Input(_)) {
                self.done[id as usize] = true;
                continue;
            }
            if !expanded {
                stack.push((id, true));
                for o in node.operands() {
                    if !self.done[o as usize] {
                        stack.push((o, false));
                    }
                }
                continue;
            }
            self.statement(id, node)?;
        }
        Ok(())
    }

    fn name(&mut self, id: u32) -> Ident {
        self.names.entry(id).or_insert_with(|| format_ident!("t{}", id)).clone()
    }

    fn statement(&mut self, id: u32, node: Node) -> Result<(), GenerateError> {
        let a = |b: &Self, k| b.tok(k);
        let expr = match node {
            Node::Add(x, y) => {
                self.ops.add += 1;
                let (x, y) = (a(self, x)?, a(self, y)?);
                quote!(#x + #y)
            }
            Node::Sub(x, y) => {
                self.ops.add += 1;
                let (x, y) = (a(self, x)?, a(self, y)?);
                quote!(#x - #y)
            }
            Node::Mul(x, y) => {
                self.ops.mul += 1;
                let (x, y) = (a(self, x)?, a(self, y)?);
                quote!(#x * #y)
            }
            Node::Div(x, y) => {
                self.ops.div += 1;
                let (x, y) = (a(self, x)?, a(self, y)?);
                quote!(#x / #y)
            }
            Node::Neg(x) => {
                self.ops.neg += 1;
                let x = a(self, x)?;
                quote!(-#x)
            }
            Node::Sqrt(x) => {
                self.ops.sqrt += 1;
                let x = a(self, x)?;
                self.call("sqrt", &[x])
            }
            Node::Atan2(y, x) => {
                self.ops.trig += 1;
                let (y, x) = (a(self, y)?, a(self, x)?);
                self.call("atan2", &[y, x])
            }
            Node::Sin(x) | Node::Cos(x) => {
                self.ops.trig += 1;
                let partner = match node {
                    Node::Sin(_) => Node::Cos(x),
                    _ => Node::Sin(x),
                };
                let arg = a(self, x)?;
                // sin and cos of one angle: one `sin_cos` call when both are needed.
                if let Some(p) =
                    self.graph.find(partner).filter(|&p| self.needed[p as usize] && !self.done[p as usize])
                {
                    self.ops.trig += 1;
                    let (s, c) = if matches!(node, Node::Sin(_)) { (id, p) } else { (p, id) };
                    let (sn, cn) = (self.name(s), self.name(c));
                    let call = match self.math {
                        Math::Libm => quote!(libm::sincos(#arg)),
                        Math::Std => quote!(f64::sin_cos(#arg)),
                    };
                    self.stmts.push(quote!(let (#sn, #cn) = #call;));
                    self.done[s as usize] = true;
                    self.done[c as usize] = true;
                    return Ok(());
                }
                // A lone sine or cosine still goes through sincos (libm), so that it is the same
                // number the generic evaluator computes (see `Scalar for f64`).
                match (self.math, node) {
                    (Math::Libm, Node::Sin(_)) => quote!(libm::sincos(#arg).0),
                    (Math::Libm, _) => quote!(libm::sincos(#arg).1),
                    (Math::Std, Node::Sin(_)) => quote!(f64::sin(#arg)),
                    (Math::Std, _) => quote!(f64::cos(#arg)),
                }
            }
            Node::Const(_) | Node::Input(_) => return Ok(()),
        };
        let n = self.name(id);
        self.stmts.push(quote!(let #n = #expr;));
        self.done[id as usize] = true;
        Ok(())
    }
}
