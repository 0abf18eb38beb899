//! The emitter: from a traced model to formatted, straight-line Rust.
//!
//! Tokens are built with `quote`, parsed back with `syn` (so malformed output is an error here,
//! not in the user's build) and formatted with `prettyplease`. The output is deterministic: it
//! depends only on the model's numbers and names. Block comments cannot be carried by token
//! streams, so each is emitted as a marker macro call and turned into a `//` line after
//! formatting; its text is the emitter's own ASCII prose and sanitized names.

pub mod plan;
pub mod sanitize;

use crate::model::Model;
use crate::symbolic::{Graph, Node};
use crate::trace::{self, Traced};
use crate::vdc::domain::{self, Kind, Test, SINGULAR_SIN, STROKE_TOLERANCE};
use plan::{Names, Plan, SPATIAL};
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};
use std::collections::{HashMap, HashSet};
use std::fmt;

/// Which math library the generated code calls for `sin`, `cos`, `sqrt`, `atan2`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Math {
    /// `libm` (works in `no_std`).
    #[default]
    Libm,
    /// The standard library's `f64` methods.
    Std,
}

/// Why code could not be generated.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum GenerateError {
    /// The model file is invalid.
    #[error("{0}")]
    Model(#[from] crate::model::ModelErrors),
    /// A model number is not finite, so it has no Rust literal.
    #[error("the model produces a non-finite constant ({0}); check its values")]
    NonFinite(f64),
    /// The emitted tokens did not parse (a bug in vdcgen: please report it).
    #[error("internal error: generated code does not parse: {0}")]
    Parse(String),
    /// Writing the output failed.
    #[error("cannot write {path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// The reason.
        message: String,
    },
}

/// Operation counts of one generated function.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct OpCounts {
    /// Additions and subtractions.
    pub add: usize,
    /// Multiplications.
    pub mul: usize,
    /// Divisions.
    pub div: usize,
    /// Negations.
    pub neg: usize,
    /// Square roots.
    pub sqrt: usize,
    /// `sin`, `cos`, `atan2` (a `sin_cos` pair counts as two).
    pub trig: usize,
    /// Longest chain of dependent operations: a lower bound on latency, whatever the core's
    /// width.
    pub critical_path: usize,
}

impl OpCounts {
    /// All operations.
    pub fn total(&self) -> usize {
        self.add + self.mul + self.div + self.neg + self.sqrt + self.trig
    }
}

impl fmt::Display for OpCounts {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} add, {} mul, {} div, {} neg, {} sqrt, {} trig ({} in all; longest dependent chain {})",
            self.add,
            self.mul,
            self.div,
            self.neg,
            self.sqrt,
            self.trig,
            self.total(),
            self.critical_path
        )
    }
}

/// Generated source and what it costs.
#[derive(Debug, Clone)]
pub struct Generated {
    /// The formatted Rust source (items only, suitable for `include!`).
    pub code: String,
    /// Operations of `cylinder_forces`.
    pub forces_ops: OpCounts,
    /// Operations of `evaluate`.
    pub evaluate_ops: OpCounts,
    /// Nodes in the traced graph before pruning.
    pub graph_nodes: usize,
}

/// Options of the generator, in the spirit of `prost_build::Config`.
///
/// ```no_run
/// // In a build.rs:
/// vdcgen_codegen::emit::Config::new()
///     .compile("model.yaml", std::env::var("OUT_DIR").unwrap())
///     .unwrap();
/// ```
#[derive(Debug, Clone, Default)]
pub struct Config {
    math: Math,
    file_name: Option<String>,
    unchecked: bool,
}

impl Config {
    /// Defaults: libm, output file `model.rs`.
    pub fn new() -> Self {
        Config::default()
    }

    /// Chooses the math library.
    pub fn math(&mut self, math: Math) -> &mut Self {
        self.math = math;
        self
    }

    /// Also emit `cylinder_forces_unchecked` and `evaluate_into_unchecked`, without the domain
    /// checks (about 10 % faster on the default model; outside the domain they return
    /// meaningless numbers instead of an error).
    pub fn unchecked(&mut self, yes: bool) -> &mut Self {
        self.unchecked = yes;
        self
    }

    /// Name of the file written by [`Config::compile`] (default `model.rs`).
    pub fn file_name(&mut self, name: impl Into<String>) -> &mut Self {
        self.file_name = Some(name.into());
        self
    }

    /// Reads `model`, generates its code and writes it to `out_dir/model.rs`, returning the
    /// path written. Nothing is written unless generation succeeds completely.
    pub fn compile(
        &self,
        model: impl AsRef<std::path::Path>,
        out_dir: impl AsRef<std::path::Path>,
    ) -> Result<std::path::PathBuf, GenerateError> {
        let m = Model::from_path(model)?;
        let g = self.generate(&m)?;
        let path = out_dir.as_ref().join(self.file_name.as_deref().unwrap_or("model.rs"));
        std::fs::write(&path, g.code)
            .map_err(|e| GenerateError::Io { path: path.display().to_string(), message: e.to_string() })?;
        Ok(path)
    }

    /// Generates the code of a resolved model.
    ///
    /// ```
    /// use vdcgen_codegen::{emit::Config, model::Model};
    /// let model = Model::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/../model.yaml")).unwrap();
    /// let g = Config::new().generate(&model).unwrap();
    /// assert!(g.code.starts_with("// @generated by vdcgen"));
    /// assert!(g.code.contains("pub fn cylinder_forces(state: &State)"));
    /// assert!(g.forces_ops.total() < g.evaluate_ops.total());
    /// ```
    pub fn generate(&self, model: &Model) -> Result<Generated, GenerateError> {
        let t = trace::trace(model);
        let names = Names::new(model);
        let plan = plan::plan(model, &t, &names);
        let e = Emitter { model, t: &t, names: &names, plan: &plan, math: self.math };
        let forces_outputs: Vec<u32> = t.ws.actuator.iter().map(|s| s.0).collect();
        let (forces_body, forces_ops) = e.function(&forces_outputs, true)?;
        let all = e.all_outputs();
        let (eval_body, evaluate_ops) = e.function(&all, true)?;
        let torque_outputs: Vec<u32> = t.ws.torque.iter().map(|s| s.0).collect();
        // Without drives there is nothing to compute (and nothing to check) for the torques.
        let (torque_body, _) = e.function(&torque_outputs, !torque_outputs.is_empty())?;
        let unchecked = if self.unchecked {
            Some((e.function(&forces_outputs, false)?.0, e.function(&all, false)?.0))
        } else {
            None
        };
        let items = e.items(forces_body, eval_body, torque_body, unchecked);
        let file = syn::parse2::<syn::File>(items).map_err(|err| GenerateError::Parse(err.to_string()))?;
        let pretty = prettyplease::unparse(&file);
        Ok(Generated {
            code: e.header() + &comments(&pretty),
            forces_ops,
            evaluate_ops,
            graph_nodes: t.graph.nodes().len(),
        })
    }
}

/// Turns the block markers into `//` comment lines. prettyplease may break a long marker over
/// several lines; its text has no quote or backslash (see [`sanitize::comment_text`]), so the
/// literal runs from the first `"` to the next.
fn comments(src: &str) -> String {
    const MARK: &str = "__vdcgen_comment!(";
    let mut out = String::with_capacity(src.len());
    let mut rest = src;
    while let Some(at) = rest.find(MARK) {
        let line_start = rest[..at].rfind('\n').map_or(0, |i| i + 1);
        let indent = &rest[line_start..at];
        out.push_str(&rest[..line_start]);
        let after = &rest[at + MARK.len()..];
        let open = after.find('"').map_or(0, |i| i + 1);
        let close = after[open..].find('"').map_or(0, |i| open + i);
        let end = after[close..].find(");").map_or(after.len(), |i| close + i + 2);
        out.push('\n');
        out.push_str(indent);
        out.push_str("// ");
        out.push_str(&after[open..close]);
        rest = &after[end..];
    }
    out.push_str(rest);
    out
}

/// A literal that parses back to exactly `v` (Rust's `{:?}` is the shortest round trip).
fn literal(v: f64) -> Result<TokenStream, GenerateError> {
    if !v.is_finite() {
        return Err(GenerateError::NonFinite(v));
    }
    let mut s = format!("{:?}", v.abs());
    if !s.contains(['.', 'e']) {
        s.push_str(".0");
    }
    let lit: Literal = s.parse().map_err(|_| GenerateError::Parse(format!("bad literal {s}")))?;
    Ok(if v < 0.0 { quote!(-#lit) } else { quote!(#lit) })
}

/// A function's statements and the tokens of its outputs.
type FnBody = (TokenStream, Vec<TokenStream>);

struct Emitter<'a> {
    model: &'a Model,
    t: &'a Traced,
    names: &'a Names,
    plan: &'a Plan,
    math: Math,
}

/// The state of emitting one function.
struct Body<'g> {
    graph: &'g Graph,
    needed: Vec<bool>,
    done: Vec<bool>,
    names: HashMap<u32, Ident>,
    stmts: Vec<TokenStream>,
    ops: OpCounts,
    math: Math,
}

impl Body<'_> {
    /// The expression naming node `id` (a literal, an input or a `let` already emitted).
    fn tok(&self, id: u32) -> Result<TokenStream, GenerateError> {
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

impl Emitter<'_> {
    fn nc(&self) -> usize {
        self.model.cylinders.len()
    }

    /// Every output of `evaluate`, in `Solution` field order.
    fn all_outputs(&self) -> Vec<u32> {
        let ws = &self.t.ws;
        let mut v: Vec<u32> = ws.actuator.iter().map(|s| s.0).collect();
        v.extend(ws.torque.iter().map(|s| s.0));
        for s in &ws.stroke {
            v.extend([s.pos.0, s.vel.0, s.acc.0]);
        }
        for i in 0..self.model.frames.len() {
            v.extend(
                ws.vel[i]
                    .to_array()
                    .iter()
                    .chain(&ws.acc[i].to_array())
                    .chain(&ws.force[i].to_array())
                    .map(|s| s.0),
            );
            v.extend(ws.world_pos[i].iter().chain(ws.world_rot[i].iter()).map(|s| s.0));
        }
        v.extend(self.t.base_reaction.to_array().iter().map(|s| s.0));
        v
    }

    /// Nodes the domain checks read (see [`domain::checks`]).
    fn check_nodes(&self) -> Vec<u32> {
        domain::checks(&self.t.mech, &self.t.ws).map(|c| c.value.0).collect()
    }

    fn input_names(&self) -> Vec<(String, TokenStream)> {
        let n = self.model.coordinates.len();
        let mut out = Vec::new();
        for (group, suffix) in [("theta", ""), ("theta_dot", "_dot"), ("theta_ddot", "_ddot")] {
            let g = Ident::new(group, Span::call_site());
            for k in 0..n {
                let name = format!("{}{}", self.names.coordinates[k], suffix);
                let idx = Literal::usize_unsuffixed(k);
                out.push((name, quote!(state.#g[#idx])));
            }
        }
        for (k, s) in SPATIAL.iter().enumerate() {
            let idx = Literal::usize_unsuffixed(k);
            out.push((format!("wrench_{s}"), quote!(state.wrench[#idx])));
        }
        const PARAMETER: [&str; 13] = [
            "mass", "com_x", "com_y", "com_z", "ixx", "ixy", "ixz", "iyx", "iyy", "iyz", "izx", "izy", "izz",
        ];
        for (j, &b) in self.model.runtime_bodies.iter().enumerate() {
            for (k, what) in PARAMETER.iter().enumerate() {
                let idx = Literal::usize_unsuffixed(13 * j + k);
                out.push((format!("p_{}_{what}", self.names.bodies[b]), quote!(state.parameters[#idx])));
            }
        }
        out
    }

    /// The body of a function computing `outputs` (with the domain checks when `checked`):
    /// statements and the tokens of each output, plus the operation count.
    fn function(&self, outputs: &[u32], checked: bool) -> Result<(FnBody, OpCounts), GenerateError> {
        let graph = &self.t.graph;
        let checks = if checked { self.check_nodes() } else { Vec::new() };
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
        let mut body = Body {
            graph,
            needed,
            done: vec![false; graph.nodes().len()],
            names: HashMap::new(),
            stmts: Vec::new(),
            ops: OpCounts { critical_path, ..OpCounts::default() },
            math: self.math,
        };
        // Every name in the function is unique: the parameters and the generated items it
        // calls are reserved, inputs and labels are claimed in order (a clash gets a numbered
        // suffix), and only temporaries look like `t<digits>`.
        let mut taken: HashSet<String> =
            ["state", "out", "check_finite", "libm", "core"].into_iter().map(String::from).collect();
        let is_temp =
            |s: &str| s.len() > 1 && s.starts_with('t') && s[1..].bytes().all(|b| b.is_ascii_digit());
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
        for (k, (name, src)) in self.input_names().into_iter().enumerate() {
            if let Some(id) = graph.find(Node::Input(k as u32)).filter(|&id| body.needed[id as usize]) {
                let name = claim(&name);
                body.stmts.push(quote!(let #name = #src;));
                body.names.insert(id, name);
            }
        }
        // Labels: first one wins; a label of a literal or input is not a name.
        for b in &self.plan.blocks {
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
        for (bi, b) in self.plan.blocks.iter().enumerate() {
            let start = body.stmts.len();
            for (_, s) in &b.items {
                if body.needed[s.0 as usize] {
                    body.emit(s.0)?;
                }
            }
            if body.stmts.len() > start {
                let title = sanitize::comment_text(&b.title);
                body.stmts.insert(start, quote!(__vdcgen_comment!(#title);));
            }
            if checked && bi + 1 == self.plan.closure_blocks {
                body.stmts.push(self.domain_checks(&body)?);
            }
        }
        for &o in outputs {
            body.emit(o)?;
        }
        let outs = outputs.iter().map(|&o| body.tok(o)).collect::<Result<Vec<_>, _>>()?;
        let stmts = &body.stmts;
        Ok(((quote!(#(#stmts)*), outs), body.ops))
    }

    /// The `if`s of [`domain::checks`], each writing the comparisons of [`domain::Test::fails`].
    fn domain_checks(&self, body: &Body<'_>) -> Result<TokenStream, GenerateError> {
        let mut out = vec![
            quote!(__vdcgen_comment!("Domain: every stroke inside its cylinder, every triangle on its home branch, no rod aligned with its link");),
        ];
        for c in domain::checks(&self.t.mech, &self.t.ws) {
            let x = body.tok(c.value.0)?;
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
            let cylinder = Literal::usize_unsuffixed(c.cylinder);
            out.push(quote! {
                if #fails {
                    return Err(DomainError::#variant { cylinder: #cylinder, #field: #x });
                }
            });
        }
        Ok(quote!(#(#out)*))
    }

    /// `DomainError`, its `Display` and the finiteness check, from [`domain::Kind`].
    fn domain_error(&self) -> TokenStream {
        let variants = Kind::ALL.map(|k| {
            let (variant, field) = (format_ident!("{}", k.variant()), format_ident!("{}", k.field()));
            let (doc, field_doc) = (format!(" {}", k.doc()), format!(" {}", k.field_doc()));
            quote! {
                #[doc = #doc]
                #variant {
                    /// Cylinder index, in `CYLINDER_NAMES` order.
                    cylinder: usize,
                    #[doc = #field_doc]
                    #field: f64,
                },
            }
        });
        let arms = Kind::ALL.map(|k| {
            let (variant, field) = (format_ident!("{}", k.variant()), format_ident!("{}", k.field()));
            let message = k.message();
            let max = k.has_max().then(|| quote!(, max = STROKE_LIMITS.get(cylinder).unwrap_or(&f64::NAN)));
            quote! {
                DomainError::#variant { cylinder, #field } => write!(
                    f, #message, cylinder = CYLINDER_NAMES.get(cylinder).unwrap_or(&"?"), value = #field #max
                ),
            }
        });
        let non_finite = domain::NON_FINITE_MESSAGE;
        quote! {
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
                #(#variants)*
            }

            impl core::fmt::Display for DomainError {
                fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
                    match *self {
                        DomainError::NonFinite { what, index, value } => write!(f, #non_finite),
                        #(#arms)*
                    }
                }
            }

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
        }
    }

    fn header(&self) -> String {
        let name = sanitize::ident(&self.model.name.replace('-', "_")).unwrap_or_else(|| "model".into());
        format!(
            "// @generated by vdcgen {} from model `{}` (fingerprint {:#018x}).\n\
             // Do not edit: edit the model file and rebuild, or run `vdcgen generate`.\n\
             // Straight-line code of the VDC recursion with every model constant folded in.\n\n",
            env!("CARGO_PKG_VERSION"),
            name,
            self.model.fingerprint
        )
    }

    /// `Solution { … }` from the outputs of `evaluate`, in [`Emitter::all_outputs`] order.
    fn solution(&self, outs: Vec<TokenStream>) -> TokenStream {
        let (nc, nf) = (self.nc(), self.model.frames.len());
        let mut it = outs.into_iter();
        let mut take = |k: usize| (0..k).map(|_| it.next().unwrap_or_default()).collect::<Vec<_>>();
        let actuator = take(nc);
        let torques = take(self.model.drives.len());
        let (mut strokes, mut rates, mut accs) = (Vec::new(), Vec::new(), Vec::new());
        for _ in 0..nc {
            let s = take(3);
            strokes.push(s[0].clone());
            rates.push(s[1].clone());
            accs.push(s[2].clone());
        }
        let (mut vel, mut acc, mut force, mut pos, mut rot) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for _ in 0..nf {
            let v = take(6);
            vel.push(quote!([#(#v),*]));
            let a = take(6);
            acc.push(quote!([#(#a),*]));
            let f = take(6);
            force.push(quote!([#(#f),*]));
            let p = take(3);
            pos.push(quote!([#(#p),*]));
            // nalgebra stores column-major: element (r, c) is at c*3 + r.
            let r = take(9);
            let rows = (0..3).map(|row| {
                let (a, b, c) = (&r[row], &r[3 + row], &r[6 + row]);
                quote!([#a, #b, #c])
            });
            rot.push(quote!([#(#rows),*]));
        }
        let base = take(6);
        quote! {
            Solution {
                actuator_forces: [#(#actuator),*],
                actuator_torques: [#(#torques),*],
                strokes: [#(#strokes),*],
                stroke_rates: [#(#rates),*],
                stroke_accelerations: [#(#accs),*],
                velocity: [#(#vel),*],
                acceleration: [#(#acc),*],
                force: [#(#force),*],
                position: [#(#pos),*],
                rotation: [#(#rot),*],
                base_reaction: [#(#base),*],
            }
        }
    }

    fn items(
        &self,
        forces: FnBody,
        eval: FnBody,
        torques: FnBody,
        unchecked: Option<(FnBody, FnBody)>,
    ) -> TokenStream {
        let (tbody, touts) = torques;
        let m = self.model;
        let (n, nc, nf) = (m.coordinates.len(), self.nc(), m.frames.len());
        let fp: TokenStream = format!("{:#018x}", m.fingerprint).parse().unwrap_or_default();
        let (n_l, nc_l, nf_l) =
            (Literal::usize_unsuffixed(n), Literal::usize_unsuffixed(nc), Literal::usize_unsuffixed(nf));
        let name = Literal::string(&m.name);
        let strs = |v: Vec<&String>| {
            let l = v.into_iter().map(|s| Literal::string(s));
            quote!([#(#l),*])
        };
        let coord_names = strs(m.coordinates.iter().map(|c| &c.name).collect());
        let cyl_names = strs(m.cylinders.iter().map(|c| &c.name).collect());
        let frame_names = strs(m.frames.iter().map(|f| &f.name).collect());
        let frame_consts = self.names.frames.iter().enumerate().map(|(i, f)| {
            let id = format_ident!("{}", f.to_ascii_uppercase());
            let doc = format!(" Index of frame `{f}` in the per-frame arrays.");
            let i = Literal::usize_unsuffixed(i);
            quote!(#[doc = #doc] pub const #id: usize = #i;)
        });
        let cyl_consts = self.names.cylinders.iter().enumerate().map(|(i, c)| {
            let id = format_ident!("{}", c.to_ascii_uppercase());
            let doc = format!(" Index of cylinder `{c}` in the per-cylinder arrays.");
            let i = Literal::usize_unsuffixed(i);
            quote!(#[doc = #doc] pub const #id: usize = #i;)
        });

        let (fbody, fouts) = forces;
        let (ebody, eouts) = eval;
        let solution = self.solution(eouts);
        let unchecked = unchecked.map(|((ubody, uouts), (uebody, ueouts))| {
            let usolution = self.solution(ueouts);
            quote! {
                /// [`cylinder_forces`] without the domain checks: about 10 % faster, for callers that
                /// keep the state inside the domain themselves. Outside it the numbers are
                /// meaningless (NaN or wrong), though nothing panics.
                #[allow(clippy::approx_constant, clippy::excessive_precision, clippy::unreadable_literal, clippy::too_many_lines)]
                pub fn cylinder_forces_unchecked(state: &State) -> [f64; #nc_l] {
                    #ubody
                    [#(#uouts),*]
                }

                /// [`evaluate_into`] without the domain checks (see [`cylinder_forces_unchecked`]).
                #[allow(clippy::approx_constant, clippy::excessive_precision, clippy::unreadable_literal, clippy::too_many_lines)]
                pub fn evaluate_into_unchecked(state: &State, out: &mut Solution) {
                    #uebody
                    *out = #usolution;
                }
            }
        });
        let lits = |v: Vec<f64>| {
            let l = v.into_iter().map(|x| literal(x).unwrap_or_default());
            quote!([#(#l),*])
        };
        let limits = lits(m.cylinders.iter().map(|c| c.stroke).collect());
        let piston = lits(m.cylinders.iter().map(|c| c.piston_area()).collect());
        let annulus = lits(m.cylinders.iter().map(|c| c.annulus_area()).collect());
        let home = lits(m.home());
        let np_l = Literal::usize_unsuffixed(m.default_parameters().len());
        let nd_l = Literal::usize_unsuffixed(m.drives.len());
        let drive_names = strs(m.drives.iter().map(|d| &d.name).collect());
        let param_defaults = lits(m.default_parameters());
        let param_names = strs(m.parameter_names().iter().collect());
        let ranges = m.coordinate_ranges().into_iter().map(|(a, b)| lits(vec![a, b]));
        let domain_error = self.domain_error();
        let (stroke_tol, singular_sin) =
            (literal(STROKE_TOLERANCE).unwrap_or_default(), literal(SINGULAR_SIN).unwrap_or_default());

        quote! {
            /// Name of the model this code was generated from.
            pub const MODEL_NAME: &str = #name;
            /// Fingerprint of the model (numbers and names, not comments or layout).
            pub const MODEL_FINGERPRINT: u64 = #fp;
            /// Number of independent coordinates.
            pub const COORDINATES: usize = #n_l;
            /// Number of cylinders.
            pub const CYLINDERS: usize = #nc_l;
            /// Number of directly driven joints.
            pub const DRIVES: usize = #nd_l;
            /// Drive names, in torque order.
            pub const DRIVE_NAMES: [&str; #nd_l] = #drive_names;
            /// Number of frames.
            pub const FRAMES: usize = #nf_l;
            /// Coordinate names, in state order.
            pub const COORDINATE_NAMES: [&str; #n_l] = #coord_names;
            /// Cylinder names, in force order.
            pub const CYLINDER_NAMES: [&str; #nc_l] = #cyl_names;
            /// Frame names, in the order of the per-frame arrays.
            pub const FRAME_NAMES: [&str; #nf_l] = #frame_names;
            /// Stroke of every cylinder, m.
            #[allow(clippy::approx_constant)]
            pub const STROKE_LIMITS: [f64; #nc_l] = #limits;
            /// Piston-side (A chamber) area of every cylinder, m².
            #[allow(clippy::approx_constant)]
            pub const PISTON_AREAS: [f64; #nc_l] = #piston;
            /// Rod-side (B chamber, annulus) area of every cylinder, m².
            #[allow(clippy::approx_constant)]
            pub const ANNULUS_AREAS: [f64; #nc_l] = #annulus;
            /// The home configuration, in `COORDINATE_NAMES` order.
            #[allow(clippy::approx_constant)]
            pub const HOME: [f64; #n_l] = #home;
            /// Per coordinate, the range over which every stroke stays inside its cylinder.
            #[allow(clippy::approx_constant)]
            pub const COORDINATE_RANGES: [[f64; 2]; #n_l] = [#(#ranges),*];
            /// Slack of the stroke check, m: a stroke in `[-STROKE_TOLERANCE, STROKE_LIMITS[i] +
            /// STROKE_TOLERANCE]` is inside cylinder `i` (the rounding of the loop closure at the end stops).
            pub const STROKE_TOLERANCE: f64 = #stroke_tol;
            /// Smallest `|sin|` of a rod-tip angle accepted: below it the rod is aligned with its link.
            pub const SINGULAR_SIN: f64 = #singular_sin;

            /// Indices of the frames by name.
            pub mod frame {
                #(#frame_consts)*
            }

            /// Indices of the cylinders by name.
            pub mod cylinder {
                #(#cyl_consts)*
            }

            /// Number of runtime parameters (13 per runtime body: mass, centre of mass, inertia by
            /// rows; none when the model declares no `runtime_parameters`).
            pub const PARAMETERS: usize = #np_l;
            /// Names of the runtime parameters, in `State::parameters` order.
            pub const PARAMETER_NAMES: [&str; #np_l] = #param_names;
            /// The model's values of the runtime parameters (the default in `State::default()`).
            #[allow(clippy::approx_constant)]
            pub const DEFAULT_PARAMETERS: [f64; #np_l] = #param_defaults;

            /// The inputs of one evaluation (SI units: rad, m, N, N·m, kg, kg·m²).
            #[derive(Debug, Clone, Copy, PartialEq)]
            pub struct State {
                /// Independent coordinates, in `COORDINATE_NAMES` order.
                pub theta: [f64; #n_l],
                /// Their rates.
                pub theta_dot: [f64; #n_l],
                /// Their accelerations.
                pub theta_ddot: [f64; #n_l],
                /// Wrench the end effector exerts on its environment, `[f; m]` in its frame.
                pub wrench: [f64; 6],
                /// Runtime parameters, `PARAMETER_NAMES` order.
                pub parameters: [f64; #np_l],
            }

            impl Default for State {
                /// At rest at zero coordinates, no wrench, the model's parameter values.
                fn default() -> Self {
                    State {
                        theta: [0.0; #n_l],
                        theta_dot: [0.0; #n_l],
                        theta_ddot: [0.0; #n_l],
                        wrench: [0.0; 6],
                        parameters: DEFAULT_PARAMETERS,
                    }
                }
            }

            /// Everything the recursion computes.
            #[derive(Debug, Clone, Copy, PartialEq)]
            pub struct Solution {
                /// Cylinder forces, N (positive pushes the rod out), in `CYLINDER_NAMES` order.
                pub actuator_forces: [f64; #nc_l],
                /// Drive torques, N·m, in `DRIVE_NAMES` order.
                pub actuator_torques: [f64; #nd_l],
                /// Cylinder strokes, m.
                pub strokes: [f64; #nc_l],
                /// Stroke rates, m/s.
                pub stroke_rates: [f64; #nc_l],
                /// Stroke accelerations, m/s².
                pub stroke_accelerations: [f64; #nc_l],
                /// Velocity `[v; ω]` of every frame, in its own coordinates.
                pub velocity: [[f64; 6]; #nf_l],
                /// Time derivative of every frame's velocity coordinates.
                pub acceleration: [[f64; 6]; #nf_l],
                /// Force `[f; m]` the parent side exerts on every frame, in its coordinates.
                pub force: [[f64; 6]; #nf_l],
                /// World position of every frame's origin, m.
                pub position: [[f64; 3]; #nf_l],
                /// World rotation (frame to world) of every frame, by rows.
                pub rotation: [[[f64; 3]; 3]; #nf_l],
                /// The ground's reaction on the base, world coordinates, about the world origin.
                pub base_reaction: [f64; 6],
            }

            impl Solution {
                /// All zeros: a placeholder before the first evaluation.
                pub const ZERO: Solution = Solution {
                    actuator_forces: [0.0; #nc_l],
                    actuator_torques: [0.0; #nd_l],
                    strokes: [0.0; #nc_l],
                    stroke_rates: [0.0; #nc_l],
                    stroke_accelerations: [0.0; #nc_l],
                    velocity: [[0.0; 6]; #nf_l],
                    acceleration: [[0.0; 6]; #nf_l],
                    force: [[0.0; 6]; #nf_l],
                    position: [[0.0; 3]; #nf_l],
                    rotation: [[[0.0; 3]; 3]; #nf_l],
                    base_reaction: [0.0; 6],
                };
            }

            #domain_error

            /// The drive torques alone, N·m, in `DRIVE_NAMES` order (empty without drives).
            #[allow(clippy::approx_constant, clippy::excessive_precision, clippy::unreadable_literal, clippy::too_many_lines, clippy::nonminimal_bool)]
            pub fn drive_torques(state: &State) -> Result<[f64; #nd_l], DomainError> {
                check_finite(state)?;
                #tbody
                Ok([#(#touts),*])
            }

            /// The cylinder forces alone, N, in `CYLINDER_NAMES` order.
            #[allow(clippy::approx_constant, clippy::excessive_precision, clippy::unreadable_literal, clippy::too_many_lines, clippy::nonminimal_bool)]
            pub fn cylinder_forces(state: &State) -> Result<[f64; #nc_l], DomainError> {
                check_finite(state)?;
                #fbody
                Ok([#(#fouts),*])
            }

            /// Everything: strokes, frame velocities and their derivatives, frame forces, world
            /// poses, cylinder forces and the base reaction.
            pub fn evaluate(state: &State) -> Result<Solution, DomainError> {
                let mut out = Solution::ZERO;
                evaluate_into(state, &mut out)?;
                Ok(out)
            }

            /// [`evaluate`] writing into `out` (no copy of the solution; on error `out` is left
            /// unchanged).
            #[allow(clippy::approx_constant, clippy::excessive_precision, clippy::unreadable_literal, clippy::too_many_lines, clippy::nonminimal_bool)]
            pub fn evaluate_into(state: &State, out: &mut Solution) -> Result<(), DomainError> {
                check_finite(state)?;
                #ebody
                *out = #solution;
                Ok(())
            }

            #unchecked
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every literal parses back to the same bits, negative ones through a unary minus.
    #[test]
    fn literals_round_trip_exactly() {
        let values = [
            0.0,
            1.0,
            -1.0,
            0.1,
            1e-9,
            -2.0735050579281933,
            std::f64::consts::PI,
            f64::MIN_POSITIVE,
            5e-324,
            1.7976931348623157e308,
            123456789.0,
            1e21,
            0.30901132665325,
            -9.71445146547012e-15,
        ];
        for v in values {
            let tokens = literal(v).unwrap().to_string().replace(' ', "");
            let back: f64 = tokens.parse().unwrap();
            assert_eq!(
                back.to_bits(),
                if v == 0.0 { 0.0f64.to_bits() } else { v.to_bits() },
                "{v:?} → {tokens}"
            );
            assert!(syn::parse_str::<syn::Expr>(&tokens).is_ok(), "{tokens}");
        }
        assert!(matches!(literal(f64::NAN), Err(GenerateError::NonFinite(_))));
        assert!(matches!(literal(f64::INFINITY), Err(GenerateError::NonFinite(_))));
    }

    /// Block markers become `//` lines at the statement's indentation, even when the formatter
    /// broke the marker over several lines.
    #[test]
    fn comment_markers_become_line_comments() {
        let src = "fn f() {\n    let a = 1;\n    __vdcgen_comment!(\n        \"Frame b11 (revolute): dV/dt\"\n    );\n    let b = 2;\n}\n";
        let out = comments(src);
        assert_eq!(
            out,
            "fn f() {\n    let a = 1;\n\n    // Frame b11 (revolute): dV/dt\n    let b = 2;\n}\n"
        );
    }
}
