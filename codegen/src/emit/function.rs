//! The scheduler and namer of one generated function.
//!
//! A function computes some roots of the traced graph (its outputs and, when checked, the values
//! the domain checks read). The scheduler marks what they need, then emits it block by block in
//! the plan's order (each node after its operands, the domain checks after the loop closure), so
//! the code reads as the recursion runs. The namer gives inputs and the plan's labels their
//! names (first label wins, clashes get a numbered suffix) and every other node a temporary
//! name. Operations are counted as they are emitted.

use super::plan::{self, Names, Plan, SPATIAL};
use super::scope::{self, Stmt};
use super::tokens::{self, literal};
use super::{checks, GenerateError, Math, OpCounts};
use crate::model::Model;
use crate::symbolic::{Graph, Node, Sym};
use crate::trace::Traced;
use crate::vdc::domain;
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};
use std::collections::{HashMap, HashSet};

/// A model constant the generated code names.
#[derive(Debug, Clone, PartialEq)]
pub struct Constant {
    /// The `const`'s name.
    pub ident: Ident,
    /// The name in the model file.
    pub name: String,
    /// Its value.
    pub value: f64,
}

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
    /// The number type of the output.
    pub precision: super::Precision,
    /// The `const` of every named model constant, by [`Node::Named`] name index (see
    /// [`constants`]).
    pub constants: Vec<Option<Constant>>,
}

/// One function, scheduled and named: its statements and the names of its nodes.
pub struct Function<'g> {
    graph: &'g Graph,
    /// The names of the model's named constants, by [`Node::Named`] name index.
    constants: &'g [Option<Constant>],
    /// Temporaries named so far.
    temporaries: usize,
    needed: Vec<bool>,
    done: Vec<bool>,
    /// How many emitted nodes (and roots) read each node: a `max` read only by a `min` is
    /// written with it as one `clamp`.
    uses: Vec<u32>,
    names: HashMap<u32, Ident>,
    /// Inputs read where they are used (`config.body_rate[3][7]`), by node.
    inline: HashMap<u32, TokenStream>,
    /// The operands of the clamp being written (its `max` is not a statement of its own).
    clamp_of: Option<(u32, u32, u32)>,
    /// Whether a temporary read once is written into its reader (`let t9 = a * b + c;`)
    /// instead of a `let` of its own, up to [`INLINE_OPERATIONS`] operations per expression
    /// (half the statements of a function, and as many fewer scopes for the compiler; the
    /// operations and their order are the graph's, so the bits are the same).
    inline_single_use: bool,
    /// The expressions written into their one reader: tokens, precedence, operations, and the
    /// named nodes they read.
    exprs: HashMap<u32, (TokenStream, Prec, usize, Vec<u32>)>,
    /// Whether a node is read after the statements (an output or a checked value).
    is_root: Vec<bool>,
    stmts: Vec<Stmt>,
    /// The nodes read after the statements (the outputs; the checks read theirs in place).
    roots: Vec<u32>,
    ops: OpCounts,
    math: Math,
    /// Whether a constant may fold to NaN or an infinity (printed as `f64::NAN`, …): in the
    /// analyses, where a structurally singular mass matrix folds `0/0` in forward dynamics and
    /// the function's result check then reports it at run time, as the generic evaluator does.
    non_finite: bool,
}

impl Function<'_> {
    /// The statements, in order (in scopes of at most [`scope::SCOPE_LETS`] `let`s when there
    /// are more).
    pub fn statements(&self) -> TokenStream {
        scope::scoped(&self.stmts, &self.roots, scope::SCOPE_LETS)
    }

    /// The operations emitted.
    pub fn ops(&self) -> OpCounts {
        self.ops
    }

    /// The model constants the function reads by name, ordered by name.
    pub fn constants(&self) -> Vec<&Constant> {
        let mut used: Vec<&Constant> = Vec::new();
        for (id, n) in self.graph.nodes().iter().enumerate() {
            if let (Node::Named(_, k), true) = (*n, self.needed[id]) {
                if let Some(c) = &self.constants[k as usize] {
                    if !used.contains(&c) {
                        used.push(c);
                    }
                }
            }
        }
        used.sort_by_key(|c| c.ident.to_string());
        used
    }

    /// The expression of an output or a checked value.
    pub fn value(&self, s: &Sym) -> Result<TokenStream, GenerateError> {
        self.tok(s.0)
    }
}

/// The `const` of every name of the graph's [`Node::Named`] literals ([`plan::constant_names`]),
/// with the value it stands for; `None` for a name that is no identifier (the number is printed).
pub fn constants(graph: &Graph) -> Vec<Option<Constant>> {
    let names: Vec<&str> = graph.names().iter().map(|(n, _)| n.as_str()).collect();
    plan::constant_names(&names)
        .into_iter()
        .zip(graph.names())
        .map(|(ident, (name, value))| {
            Some(Constant {
                ident: Ident::new(&ident?, Span::call_site()),
                name: name.clone(),
                value: *value,
            })
        })
        .collect()
}

/// Schedules and names the function computing `outputs`, with the domain checks when `checked`.
pub fn function<'a>(
    cx: &'a Context<'a>,
    outputs: &[Sym],
    checked: bool,
) -> Result<Function<'a>, GenerateError> {
    build(cx, outputs, checked, false)
}

/// [`function`] for an analysis (checked; constants may fold to non-finite values, see
/// [`Function`]).
pub fn analysis_function<'a>(cx: &'a Context<'a>, outputs: &[Sym]) -> Result<Function<'a>, GenerateError> {
    build(cx, outputs, true, true)
}

fn build<'a>(
    cx: &'a Context<'a>,
    outputs: &[Sym],
    checked: bool,
    non_finite: bool,
) -> Result<Function<'a>, GenerateError> {
    let source = Source {
        graph: &cx.traced.graph,
        constants: &cx.constants,
        math: cx.math,
        inputs: input_names(cx),
        blocks: &cx.plan.blocks,
        reserved: &MODEL_RESERVED,
        inline_inputs: false,
    };
    let statements = |body: &Function<'_>| checks::statements(cx, body);
    let checks = checked.then(|| Checks {
        after: cx.plan.closure_blocks,
        roots: domain::checks(&cx.traced.mech, &cx.traced.ws).map(|c| c.value.0).collect(),
        statements: &statements,
    });
    schedule(&source, outputs, checks, non_finite)
}

/// The names a model function's body must not take: its parameters and the generated items it
/// calls.
const MODEL_RESERVED: [&str; 15] = [
    "state",
    "out",
    "actuators",
    "check_finite",
    "check_coordinates",
    "check_results",
    "check_outputs",
    "libm",
    "core",
    "vdcgen_runtime",
    "abs",
    "clamp",
    "max",
    "min",
    "select",
];

/// What one function is scheduled from: a traced graph, the name and source expression of each
/// of its inputs (by [`Node::Input`] index), and the commented blocks that order and name its
/// statements.
pub struct Source<'a> {
    /// The traced graph.
    pub graph: &'a Graph,
    /// The `const` of every named constant of the graph, by [`Node::Named`] name index.
    pub constants: &'a [Option<Constant>],
    /// The math library called.
    pub math: Math,
    /// Per input index, its `let` name and the expression it is read from.
    pub inputs: Vec<(String, TokenStream)>,
    /// The commented blocks, in order.
    pub blocks: &'a [plan::Block],
    /// Names the body must not take (parameters, items it calls).
    pub reserved: &'a [&'a str],
    /// Whether inputs are read where they are used (`config.body_rate[3][7]`) rather than
    /// given a `let` each: the controller's hundreds of gains and bounds, each read once or
    /// twice, read better at their use than in a list of `let`s a screen long.
    pub inline_inputs: bool,
}

/// The most operations reading an input that [`Source::inline_inputs`] reads where used.
pub const INLINE_INPUT_READS: u32 = 16;

/// The most operations of one expression that temporaries read once are written into.
pub const INLINE_OPERATIONS: usize = 3;

/// How tightly an expression binds, for the parentheses of the one that reads it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Prec {
    /// `a + b`, `a - b`.
    Add,
    /// `a * b`, `a / b`.
    Mul,
    /// `-a`, a negative literal.
    Neg,
    /// A name, a literal, a call, a field.
    Atom,
}

/// `x` in parentheses when it binds less tightly than `min`.
fn paren(x: (TokenStream, Prec), min: Prec) -> TokenStream {
    let (t, p) = x;
    if p < min {
        quote!((#t))
    } else {
        t
    }
}

/// `if`s emitted after a block of a function: the values they read and how they are written
/// once those values have names.
pub struct Checks<'c> {
    /// The `if`s follow block `after − 1` (the first `after` blocks).
    pub after: usize,
    /// The graph nodes the checks read (computed even when no output needs them).
    pub roots: Vec<u32>,
    /// The statements, from the scheduled function's names.
    pub statements: &'c dyn Fn(&Function<'_>) -> Result<TokenStream, GenerateError>,
}

/// Schedules and names the function computing `outputs` of `src`, with `checks` when given.
pub fn schedule<'a>(
    src: &Source<'a>,
    outputs: &[Sym],
    checks: Option<Checks<'_>>,
    non_finite: bool,
) -> Result<Function<'a>, GenerateError> {
    let outputs: Vec<u32> = outputs.iter().map(|s| s.0).collect();
    let graph = src.graph;
    let check_roots: &[u32] = checks.as_ref().map_or(&[], |c| &c.roots);
    let mut needed = vec![false; graph.nodes().len()];
    let mut stack: Vec<u32> = outputs.iter().chain(check_roots).copied().collect();
    while let Some(id) = stack.pop() {
        if !std::mem::replace(&mut needed[id as usize], true) {
            stack.extend(graph.nodes()[id as usize].operands());
        }
    }
    let mut depth = vec![0usize; graph.nodes().len()];
    for (id, n) in graph.nodes().iter().enumerate() {
        if needed[id] && !n.is_leaf() {
            depth[id] = 1 + n.operands().map(|o| depth[o as usize]).max().unwrap_or(0);
        }
    }
    let critical_path = outputs.iter().chain(check_roots).map(|&o| depth[o as usize]).max().unwrap_or(0);
    let mut uses = vec![0u32; graph.nodes().len()];
    for (id, n) in graph.nodes().iter().enumerate() {
        if needed[id] {
            for o in n.operands() {
                uses[o as usize] += 1;
            }
        }
    }
    for &o in outputs.iter().chain(check_roots) {
        uses[o as usize] += 1;
    }
    let mut body = Function {
        graph,
        constants: src.constants,
        temporaries: 0,
        needed,
        done: vec![false; graph.nodes().len()],
        uses,
        names: HashMap::new(),
        inline: HashMap::new(),
        clamp_of: None,
        inline_single_use: true,
        exprs: HashMap::new(),
        is_root: {
            let mut r = vec![false; graph.nodes().len()];
            for &o in outputs.iter().chain(check_roots) {
                r[o as usize] = true;
            }
            r
        },
        stmts: Vec::new(),
        roots: outputs.clone(),
        ops: OpCounts { critical_path, ..OpCounts::default() },
        math: src.math,
        non_finite,
    };
    // Every name in the function is unique: the parameters and the generated items it
    // calls are reserved, inputs and labels are claimed in order (a clash gets a numbered
    // suffix), and only temporaries look like `t<digits>`.
    let mut taken: HashSet<String> = src.reserved.iter().map(|s| s.to_string()).collect();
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
    // Inputs: a `let` for each one used, or read where used.
    for (k, (name, source)) in src.inputs.iter().enumerate() {
        if let Some(id) = graph.find(Node::Input(k as u32)).filter(|&id| body.needed[id as usize]) {
            // An input many operations read (the `started` flag, the sample time) keeps its
            // `let`: one short name instead of a long path in hundreds of lines.
            if src.inline_inputs && body.uses[id as usize] <= INLINE_INPUT_READS {
                body.inline.insert(id, source.clone());
                continue;
            }
            let name = claim(name);
            body.stmts.push(Stmt {
                tokens: quote!(let #name = #source;),
                defines: vec![(id, name.clone())],
                reads: Vec::new(),
                heading: false,
            });
            body.names.insert(id, name);
        }
    }
    // What a label names: its node, or, for a negation the code never computes (its users
    // absorbed it), the node it negates, as `neg_<label>` (`neg_fy_lift = m_cyl_lift / len_lift`).
    let target = |s: Sym, needed: &[bool]| match graph.nodes()[s.0 as usize] {
        Node::Neg(x) if !needed[s.0 as usize] && needed[x as usize] => (x, true),
        _ => (s.0, false),
    };
    // Labels: first one wins; a label of a literal or input is not a name.
    for b in src.blocks {
        for (label, s) in &b.items {
            let (id, negated) = target(*s, &body.needed);
            if body.needed[id as usize]
                && !graph.nodes()[id as usize].is_leaf()
                && !body.names.contains_key(&id)
            {
                let name = if negated { claim(&format!("neg_{label}")) } else { claim(label) };
                body.names.insert(id, name);
            }
        }
    }
    for (bi, b) in src.blocks.iter().enumerate() {
        let start = body.stmts.len();
        for (_, s) in &b.items {
            let (id, _) = target(*s, &body.needed);
            if body.needed[id as usize] {
                body.emit(id)?;
            }
        }
        if body.stmts.len() > start {
            body.stmts.insert(start, Stmt { heading: true, ..Stmt::plain(tokens::comment(&b.title)) });
        }
        if let Some(c) = checks.as_ref().filter(|c| bi + 1 == c.after) {
            let tokens = (c.statements)(&body)?;
            body.stmts.push(Stmt { reads: c.roots.clone(), ..Stmt::plain(tokens) });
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
    // The actuator outputs that forward dynamics takes (`actuators`: cylinders, then drives).
    let nc = cx.model.cylinders.len();
    for k in 0..cx.traced.inputs.actuators {
        let idx = Literal::usize_unsuffixed(k);
        let name = match k.checked_sub(nc) {
            None => format!("force_{}", cx.names.cylinders[k]),
            Some(d) => format!("torque_{}", cx.names.drives[d]),
        };
        out.push((name, quote!(actuators[#idx])));
    }
    out
}

impl Function<'_> {
    /// The expression naming node `id` (a literal, an input or a `let` already emitted).
    pub fn tok(&self, id: u32) -> Result<TokenStream, GenerateError> {
        match self.graph.nodes()[id as usize] {
            Node::Const(bits) if self.non_finite && !f64::from_bits(bits).is_finite() => {
                let v = f64::from_bits(bits);
                Ok(match (v.is_nan(), v > 0.0) {
                    (true, _) => quote!(f64::NAN),
                    (false, true) => quote!(f64::INFINITY),
                    (false, false) => quote!(f64::NEG_INFINITY),
                })
            }
            Node::Const(bits) => literal(f64::from_bits(bits)),
            Node::Named(bits, k) => match &self.constants[k as usize] {
                Some(c) if c.value.to_bits() == bits => {
                    let n = &c.ident;
                    Ok(quote!(#n))
                }
                Some(c) if (-c.value).to_bits() == bits => {
                    let n = &c.ident;
                    Ok(quote!(-#n))
                }
                _ => literal(f64::from_bits(bits)),
            },
            _ => match self.inline.get(&id) {
                Some(source) => Ok(source.clone()),
                None if self.exprs.contains_key(&id) => Ok(self.exprs[&id].0.clone()),
                None => {
                    let n = &self.names[&id];
                    Ok(quote!(#n))
                }
            },
        }
    }

    /// `(x, lo, hi)` when node `id` is `min(max(x, lo), hi)` and nothing else reads the `max`
    /// (nor names it): the two are written as one `clamp(x, lo, hi)`.
    fn clamp(&self, id: u32) -> Option<(u32, u32, u32)> {
        let Node::Min(m, hi) = self.graph.nodes()[id as usize] else { return None };
        let Node::Max(x, lo) = self.graph.nodes()[m as usize] else { return None };
        (self.uses[m as usize] == 1 && !self.names.contains_key(&m) && !self.done[m as usize])
            .then_some((x, lo, hi))
    }

    fn call(&self, f: &str, args: &[TokenStream]) -> TokenStream {
        let f = Ident::new(f, Span::call_site());
        match self.math {
            Math::Libm => quote!(vdcgen_runtime::math::#f(#(#args),*)),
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
            if node.is_leaf() {
                self.done[id as usize] = true;
                continue;
            }
            if !expanded {
                stack.push((id, true));
                // A clamp's `max` is written inside it: its operands are the clamp's.
                let operands: Vec<u32> = match self.clamp(id) {
                    Some((x, lo, hi)) => vec![x, lo, hi],
                    None => node.operands().collect(),
                };
                for o in operands {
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

    /// The name of node `id`: its label's, or the next temporary's (`t1`, `t2`, … in the order
    /// they are emitted).
    fn name(&mut self, id: u32) -> Ident {
        let next = &mut self.temporaries;
        self.names
            .entry(id)
            .or_insert_with(|| {
                *next += 1;
                format_ident!("t{}", *next)
            })
            .clone()
    }

    /// The expression of operand `k` with its precedence.
    fn operand(&self, k: u32) -> Result<(TokenStream, Prec), GenerateError> {
        if let Some((t, p, _, _)) = self.exprs.get(&k) {
            return Ok((t.clone(), *p));
        }
        let t = self.tok(k)?;
        let negative = matches!(t.clone().into_iter().next(), Some(proc_macro2::TokenTree::Punct(p)) if p.as_char() == '-');
        Ok((t, if negative { Prec::Neg } else { Prec::Atom }))
    }

    fn statement(&mut self, id: u32, node: Node) -> Result<(), GenerateError> {
        let o = |b: &Self, k| b.operand(k);
        let (expr, prec) = match node {
            // Left-associative: a left operand of the same precedence needs no parentheses, a
            // right one does (floating-point `a - (b - c)` and `a * (b * c)` are other numbers).
            Node::Add(x, y) => {
                self.ops.add += 1;
                let (x, y) = (paren(o(self, x)?, Prec::Add), paren(o(self, y)?, Prec::Mul));
                (quote!(#x + #y), Prec::Add)
            }
            Node::Sub(x, y) => {
                self.ops.add += 1;
                let (x, y) = (paren(o(self, x)?, Prec::Add), paren(o(self, y)?, Prec::Mul));
                (quote!(#x - #y), Prec::Add)
            }
            Node::Mul(x, y) => {
                self.ops.mul += 1;
                let (x, y) = (paren(o(self, x)?, Prec::Mul), paren(o(self, y)?, Prec::Neg));
                (quote!(#x * #y), Prec::Mul)
            }
            Node::Div(x, y) => {
                self.ops.div += 1;
                let (x, y) = (paren(o(self, x)?, Prec::Mul), paren(o(self, y)?, Prec::Neg));
                (quote!(#x / #y), Prec::Mul)
            }
            Node::Neg(x) => {
                self.ops.neg += 1;
                let x = paren(o(self, x)?, Prec::Atom);
                (quote!(-#x), Prec::Neg)
            }
            _ => match self.call_expr(id, node)? {
                Some(e) => (e, Prec::Atom),
                // A `sin_cos` pair, written as one statement.
                None => return Ok(()),
            },
        };
        self.finish(id, node, expr, prec)
    }

    /// The named nodes `operands` read (through the expressions written into them).
    fn named_reads(&self, operands: &[u32]) -> Vec<u32> {
        let mut reads = Vec::new();
        for k in operands {
            match self.exprs.get(k) {
                Some((_, _, _, r)) => reads.extend(r.iter().copied()),
                None => reads.push(*k),
            }
        }
        reads
    }

    /// A statement for `id` (or, for a temporary read once, its expression kept for its reader).
    fn finish(&mut self, id: u32, node: Node, expr: TokenStream, prec: Prec) -> Result<(), GenerateError> {
        let operands: Vec<u32> = match self.clamp_of.take() {
            Some((x, lo, hi)) => vec![x, lo, hi],
            None => node.operands().collect(),
        };
        // The named nodes read, through the expressions written in.
        let size = 1 + operands.iter().map(|k| self.exprs.get(k).map_or(0, |e| e.2)).sum::<usize>();
        let reads = self.named_reads(&operands);
        if self.inline_single_use
            && self.uses[id as usize] == 1
            && !self.is_root[id as usize]
            && !self.names.contains_key(&id)
            && size <= INLINE_OPERATIONS
        {
            self.exprs.insert(id, (expr, prec, size, reads));
            self.done[id as usize] = true;
            return Ok(());
        }
        let n = self.name(id);
        self.stmts.push(Stmt {
            tokens: quote!(let #n = #expr;),
            defines: vec![(id, n)],
            reads,
            heading: false,
        });
        self.done[id as usize] = true;
        Ok(())
    }

    /// The call of a math function or a choice helper for `id` (`None`: a `sin_cos` pair,
    /// emitted here as its own statement).
    fn call_expr(&mut self, id: u32, node: Node) -> Result<Option<TokenStream>, GenerateError> {
        let a = |b: &Self, k| b.tok(k);
        let expr = match node {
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
            // The choices call vdcgen-runtime's helpers (imported by the file's head), written as
            // libm 0.2 computes them
            // (`fabs` clears the sign bit, `fmax`/`fmin` are IEEE maxNum/minNum by one
            // comparison) whatever the math library: the same bits as the generic engine's
            // `Scalar for f64`, inlined (`#[inline(always)]`: libm's `fmax` is not inlined across
            // crates, and 400 calls were half of a controller tick), one line each.
            Node::Abs(x) => {
                self.ops.choice += 1;
                let x = a(self, x)?;
                quote!(abs(#x))
            }
            Node::Min(m, _) if self.clamp(id).is_some() => {
                let Some((x, lo, hi)) = self.clamp(id) else { return Ok(None) };
                // Two choices, as the graph counts them.
                self.ops.choice += 2;
                self.done[m as usize] = true;
                self.clamp_of = Some((x, lo, hi));
                let (x, lo, hi) = (a(self, x)?, a(self, lo)?, a(self, hi)?);
                quote!(clamp(#x, #lo, #hi))
            }
            Node::Max(x, y) => {
                self.ops.choice += 1;
                let (x, y) = (a(self, x)?, a(self, y)?);
                quote!(max(#x, #y))
            }
            Node::Min(x, y) => {
                self.ops.choice += 1;
                let (x, y) = (a(self, x)?, a(self, y)?);
                quote!(min(#x, #y))
            }
            Node::Select(c, x, y) => {
                self.ops.choice += 1;
                let (c, x, y) = (a(self, c)?, a(self, x)?, a(self, y)?);
                quote!(select(#c, #x, #y))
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
                        Math::Libm => quote!(vdcgen_runtime::math::sin_cos(#arg)),
                        Math::Std => quote!(f64::sin_cos(#arg)),
                    };
                    let reads = self.named_reads(&[x]);
                    self.stmts.push(Stmt {
                        tokens: quote!(let (#sn, #cn) = #call;),
                        defines: vec![(s, sn), (c, cn)],
                        reads,
                        heading: false,
                    });
                    self.done[s as usize] = true;
                    self.done[c as usize] = true;
                    return Ok(None);
                }
                // A lone sine or cosine still goes through sincos (libm), so that it is the same
                // number the generic evaluator computes (see `Scalar for f64`).
                match (self.math, node) {
                    (Math::Libm, Node::Sin(_)) => quote!(vdcgen_runtime::math::sin_cos(#arg).0),
                    (Math::Libm, _) => quote!(vdcgen_runtime::math::sin_cos(#arg).1),
                    (Math::Std, Node::Sin(_)) => quote!(f64::sin(#arg)),
                    (Math::Std, _) => quote!(f64::cos(#arg)),
                }
            }
            Node::Const(_) | Node::Named(..) | Node::Input(_) => return Ok(None),
            Node::Add(..) | Node::Sub(..) | Node::Mul(..) | Node::Div(..) | Node::Neg(..) => return Ok(None),
        };
        Ok(Some(expr))
    }
}

#[cfg(test)]
mod tests {
    use crate::emit::Config;
    use crate::model::Model;

    fn code() -> (Model, String) {
        let model = Model::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/../model.yaml")).unwrap();
        // The model's functions: the controller's are checked in emit/control.rs.
        let code = Config::new().unchecked(true).controller(false).generate(&model).unwrap().code;
        (model, code)
    }

    /// The bodies of the generated functions, by name.
    fn bodies(code: &str) -> Vec<(&str, &str)> {
        code.split("\npub fn ")
            .skip(1)
            .map(|f| (f.split('(').next().unwrap_or(""), f.split("\n}\n").next().unwrap_or("")))
            .collect()
    }

    /// Temporaries are numbered from 1 in the order each function emits them.
    #[test]
    fn temporaries_count_up_in_each_function() {
        let (_, code) = code();
        let bodies = bodies(&code);
        assert_eq!(bodies.len(), 9, "{:?}", bodies.iter().map(|b| b.0).collect::<Vec<_>>());
        for (name, body) in bodies {
            let temps: Vec<usize> = body
                .lines()
                .filter_map(|l| l.trim().strip_prefix("let t")?.split(' ').next()?.parse().ok())
                .collect();
            let expected: Vec<usize> = (1..=temps.len()).collect();
            assert_eq!(temps, expected, "{name}");
        }
    }

    /// The lines a reader looks for: named constants where the model names them, transforms
    /// with both frames, the cylinder forces after their actuators with their balances.
    #[test]
    fn the_code_reads_after_the_model() {
        let (model, code) = code();
        let r = &model.structures[1].revolute;
        // A free frame's translation written as a constant (`[lc3, 0, 0]`) prints by name too.
        let lc3 = model.frames.iter().find(|f| f.translation_names[0].as_deref() == Some("lc3")).unwrap();
        for line in [
            "use constants::*;".to_string(),
            format!("pub const LC3: f64 = {:?};", lc3.translation.x),
            "let v_p32_y = v_b52_y + LC3 * v_p22_rz;".into(),
            format!("pub const X20: f64 = {:?};", r.dead_length),
            format!("pub const L21: f64 = {:?};", r.joint_to_tip),
            "let x_tilt = len_tilt - X20;".into(),
            "let x_lift = len_lift - X10;".into(),
            "let pos_b31_b41_x = LC01 + x_lift;".into(),
            "let v_tc1_y = L11 * theta1_dot;".into(),
            "let neg_fy_lift = m_cyl_lift / len_lift;".into(),
            "let fc_lift = fstar_lift_rod_x - neg_fx_lift;".into(),
            "// Cylinder forces, lift: the rod's push (fx, fy) on the link, in rod axes, from".into(),
            "// - cylinder and rod about the pivot: M_cyl + d fy = 0,".into(),
            format!(
                "if !(-STROKE_TOLERANCE..={:?} + STROKE_TOLERANCE).contains(&x_lift) {{",
                model.cylinders[0].stroke
            ),
            "return Err(WORDS.stroke(cylinder::TILT, x_tilt, &state.theta));".into(),
            "actuator_forces: [fc_lift, fc_tilt, fc_extension],".into(),
        ] {
            assert!(code.contains(&line), "missing: {line}");
        }
        // A named length is never printed as its number.
        let l11 = format!("{:?}", model.structures[0].revolute.joint_to_tip);
        assert_eq!(code.matches(&l11).count(), 1, "{l11} outside its const");
    }
}
