//! Symbolic tracing: running the recursion on [`Sym`] records its arithmetic in a [`Graph`].
//!
//! The graph is hash-consed (an operation on the same operands is one node, so shared
//! subexpressions are computed once) and simplified as it is built: constants fold, the zeros
//! and ones of the rotation matrices and spatial transforms vanish (`x·0`, `x·1`, `x + 0`),
//! negations move outwards until a sum absorbs them (`(−c)·x = −(c·x)` for a negative constant
//! too, `a + (−b) = a − b`, `(−a) − b = −(a + b)`, `−(−x) = x`), `sin(−x) = −sin x`,
//! `cos(−x) = cos x`, and operands of `+` and `·` are put in a canonical order. Every rewrite is exact in IEEE arithmetic (no
//! reassociation), so the generated code computes the same numbers as the generic evaluator.
//!
//! [`Sym`] is a `Copy` handle into a thread-local graph, so the recursion's `a * b + c` works
//! unchanged; [`trace`] opens a fresh graph, runs a closure and returns the graph.
//!
//! Inputs are runtime values ([`Node::Input`]); model numbers enter through `Scalar::lit` as
//! constants, or through `Scalar::named` as [`Node::Named`] constants that keep the name the
//! model file gives them (so the emitter can print `X10` where the model writes `x10`). A model value can be made a runtime parameter instead by giving it an input of
//! its own, which keeps it out of constant folding.

pub mod interp;

use crate::scalar::Scalar;
use std::cell::{Cell, RefCell};
use std::collections::HashMap;
use std::fmt;
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// One operation of the graph. Operands are node ids, always smaller than the node's own.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Node {
    /// A literal, stored by its bits (so hashing and equality are exact).
    Const(u64),
    /// A literal the model file names: its bits and the index of the name in [`Graph::names`].
    /// The value is the named one or its negation (`−L11`, so `L11·x` and `(−L11)·x` stay one
    /// product); it folds like any literal, and what folding yields is a plain one.
    Named(u64, u32),
    /// A runtime input (coordinate, rate, wrench component or parameter), by index.
    Input(u32),
    /// `a + b`.
    Add(u32, u32),
    /// `a − b`.
    Sub(u32, u32),
    /// `a · b`.
    Mul(u32, u32),
    /// `a / b`.
    Div(u32, u32),
    /// `−a`.
    Neg(u32),
    /// `sin a`.
    Sin(u32),
    /// `cos a`.
    Cos(u32),
    /// `√a`.
    Sqrt(u32),
    /// `atan2(a, b)`.
    Atan2(u32, u32),
    /// `|a|`.
    Abs(u32),
    /// `max(a, b)` (libm `fmax`).
    Max(u32, u32),
    /// `min(a, b)` (libm `fmin`).
    Min(u32, u32),
    /// `if c > 0 { a } else { b }`.
    Select(u32, u32, u32),
}

impl Node {
    /// The operands.
    pub fn operands(&self) -> impl Iterator<Item = u32> {
        let (a, b, c) = match *self {
            Node::Const(_) | Node::Named(..) | Node::Input(_) => (None, None, None),
            Node::Neg(a) | Node::Sin(a) | Node::Cos(a) | Node::Sqrt(a) | Node::Abs(a) => {
                (Some(a), None, None)
            }
            Node::Add(a, b)
            | Node::Sub(a, b)
            | Node::Mul(a, b)
            | Node::Div(a, b)
            | Node::Atan2(a, b)
            | Node::Max(a, b)
            | Node::Min(a, b) => (Some(a), Some(b), None),
            Node::Select(c, a, b) => (Some(c), Some(a), Some(b)),
        };
        a.into_iter().chain(b).chain(c)
    }

    /// Whether the node is a literal or an input: a value, not an operation.
    pub fn is_leaf(&self) -> bool {
        matches!(self, Node::Const(_) | Node::Named(..) | Node::Input(_))
    }
}

/// A hash-consed expression graph.
#[derive(Debug, Clone, Default)]
pub struct Graph {
    nodes: Vec<Node>,
    /// Looked up and filled, never iterated: the hasher cannot change the graph.
    index: HashMap<Node, u32, foldhash::fast::FixedState>,
    /// The names and values of [`Node::Named`] literals.
    names: Vec<(String, f64)>,
}

impl Graph {
    /// All nodes, operands before their users.
    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }

    /// The node behind a handle.
    pub fn node(&self, s: Sym) -> Node {
        self.nodes[s.0 as usize]
    }

    /// The id of an existing node, if the graph has it.
    pub fn find(&self, n: Node) -> Option<u32> {
        self.index.get(&n).copied()
    }

    /// The constant value of a node, if it is one.
    pub fn constant(&self, id: u32) -> Option<f64> {
        match self.nodes[id as usize] {
            Node::Const(bits) | Node::Named(bits, _) => Some(f64::from_bits(bits)),
            _ => None,
        }
    }

    /// The names of the [`Node::Named`] literals and the values they stand for, by index.
    pub fn names(&self) -> &[(String, f64)] {
        &self.names
    }

    fn named(&mut self, v: f64, name: &str) -> u32 {
        if v == 0.0 {
            return self.lit(v);
        }
        let k = match self.names.iter().position(|(n, x)| n == name && x.to_bits() == v.to_bits()) {
            Some(k) => k,
            None => {
                self.names.push((name.to_string(), v));
                self.names.len() - 1
            }
        };
        let k = u32::try_from(k).expect("fewer than 2^32 names");
        self.intern(Node::Named(v.to_bits(), k))
    }

    fn intern(&mut self, n: Node) -> u32 {
        if let Some(&id) = self.index.get(&n) {
            return id;
        }
        let id = u32::try_from(self.nodes.len()).expect("expression graph exceeds 2^32 nodes");
        self.nodes.push(n);
        self.index.insert(n, id);
        id
    }

    fn lit(&mut self, v: f64) -> u32 {
        // −0.0 and 0.0 are one constant: the sign of a zero never changes a force here.
        let v = if v == 0.0 { 0.0 } else { v };
        self.intern(Node::Const(v.to_bits()))
    }

    /// `x` when node `a` is `−x`: a negation, or a negative constant (then `x` is its absolute
    /// value). Constants are folded too, so `c·x` and `(−c)·x` are one product and a negation,
    /// `x + (−c)` is `x − c`: exact, since negation is and rounding is symmetric.
    fn neg_of(&mut self, a: u32) -> Option<u32> {
        match self.nodes[a as usize] {
            Node::Neg(x) => Some(x),
            Node::Const(bits) if f64::from_bits(bits) < 0.0 => Some(self.lit(-f64::from_bits(bits))),
            Node::Named(bits, k) if f64::from_bits(bits) < 0.0 => {
                Some(self.intern(Node::Named((-f64::from_bits(bits)).to_bits(), k)))
            }
            _ => None,
        }
    }

    /// Builds `op` with the simplifications of the module docs.
    fn make(&mut self, n: Node) -> u32 {
        let c = |g: &Self, x: u32| g.constant(x);
        // Every rule folds constant operands before it asks `neg_of`, so a negative constant is
        // only ever unfolded next to a runtime value.
        match n {
            Node::Add(a, b) => match (c(self, a), c(self, b)) {
                (Some(x), Some(y)) => self.lit(x + y),
                (Some(0.0), _) => b,
                (_, Some(0.0)) => a,
                _ => {
                    if let Some(nb) = self.neg_of(b) {
                        return self.make(Node::Sub(a, nb));
                    }
                    if let Some(na) = self.neg_of(a) {
                        return self.make(Node::Sub(b, na));
                    }
                    let (a, b) = if a <= b { (a, b) } else { (b, a) };
                    self.intern(Node::Add(a, b))
                }
            },
            Node::Sub(a, b) => match (c(self, a), c(self, b)) {
                (Some(x), Some(y)) => self.lit(x - y),
                (_, Some(0.0)) => a,
                (Some(0.0), _) => self.make(Node::Neg(b)),
                _ if a == b => self.lit(0.0),
                _ => match (self.neg_of(b), self.nodes[a as usize]) {
                    (Some(nb), _) => self.make(Node::Add(a, nb)),
                    // (−x) − b = −(x + b): the negation moves out, where a sum can absorb it.
                    (None, Node::Neg(x)) => {
                        let s = self.make(Node::Add(x, b));
                        self.make(Node::Neg(s))
                    }
                    (None, _) => self.intern(Node::Sub(a, b)),
                },
            },
            Node::Mul(a, b) => match (c(self, a), c(self, b)) {
                (Some(x), Some(y)) => self.lit(x * y),
                (Some(0.0), _) | (_, Some(0.0)) => self.lit(0.0),
                (Some(1.0), _) => b,
                (_, Some(1.0)) => a,
                (Some(-1.0), _) => self.make(Node::Neg(b)),
                (_, Some(-1.0)) => self.make(Node::Neg(a)),
                _ => match (self.neg_of(a), self.neg_of(b)) {
                    (Some(x), Some(y)) => self.make(Node::Mul(x, y)),
                    (Some(x), None) => {
                        let m = self.make(Node::Mul(x, b));
                        self.make(Node::Neg(m))
                    }
                    (None, Some(y)) => {
                        let m = self.make(Node::Mul(a, y));
                        self.make(Node::Neg(m))
                    }
                    (None, None) => {
                        let (a, b) = if a <= b { (a, b) } else { (b, a) };
                        self.intern(Node::Mul(a, b))
                    }
                },
            },
            Node::Div(a, b) => match (c(self, a), c(self, b)) {
                (Some(x), Some(y)) => self.lit(x / y),
                (Some(0.0), _) => self.lit(0.0),
                (_, Some(1.0)) => a,
                (_, Some(-1.0)) => self.make(Node::Neg(a)),
                _ => match (self.neg_of(a), self.neg_of(b)) {
                    (Some(x), Some(y)) => self.make(Node::Div(x, y)),
                    (Some(x), None) => {
                        let d = self.make(Node::Div(x, b));
                        self.make(Node::Neg(d))
                    }
                    (None, Some(y)) => {
                        let d = self.make(Node::Div(a, y));
                        self.make(Node::Neg(d))
                    }
                    (None, None) => self.intern(Node::Div(a, b)),
                },
            },
            Node::Neg(a) => match (c(self, a), self.nodes[a as usize]) {
                // A named literal's negation keeps the name (−L11).
                (Some(x), Node::Named(_, k)) => self.intern(Node::Named((-x).to_bits(), k)),
                (Some(x), _) => self.lit(-x),
                (None, _) => match self.neg_of(a) {
                    Some(x) => x,
                    None => self.intern(Node::Neg(a)),
                },
            },
            Node::Sin(a) => match c(self, a) {
                Some(x) => self.lit(Scalar::sin(x)),
                None => match self.neg_of(a) {
                    Some(x) => {
                        let s = self.make(Node::Sin(x));
                        self.make(Node::Neg(s))
                    }
                    None => self.intern(Node::Sin(a)),
                },
            },
            Node::Cos(a) => match c(self, a) {
                Some(x) => self.lit(Scalar::cos(x)),
                None => match self.neg_of(a) {
                    Some(x) => self.make(Node::Cos(x)),
                    None => self.intern(Node::Cos(a)),
                },
            },
            Node::Sqrt(a) => match c(self, a) {
                Some(x) => self.lit(Scalar::sqrt(x)),
                None => self.intern(Node::Sqrt(a)),
            },
            Node::Atan2(a, b) => match (c(self, a), c(self, b)) {
                (Some(y), Some(x)) => self.lit(Scalar::atan2(y, x)),
                _ => self.intern(Node::Atan2(a, b)),
            },
            Node::Abs(a) => match c(self, a) {
                Some(x) => self.lit(Scalar::abs(x)),
                // |−x| = |x|, exactly.
                None => match self.neg_of(a) {
                    Some(x) => self.make(Node::Abs(x)),
                    None => self.intern(Node::Abs(a)),
                },
            },
            Node::Max(a, b) => match (c(self, a), c(self, b)) {
                (Some(x), Some(y)) => self.lit(Scalar::max(x, y)),
                _ if a == b => a,
                _ => self.intern(Node::Max(a, b)),
            },
            Node::Min(a, b) => match (c(self, a), c(self, b)) {
                (Some(x), Some(y)) => self.lit(Scalar::min(x, y)),
                _ if a == b => a,
                _ => self.intern(Node::Min(a, b)),
            },
            Node::Select(k, a, b) => match c(self, k) {
                Some(x) if x > 0.0 => a,
                Some(_) => b,
                None if a == b => a,
                None => self.intern(Node::Select(k, a, b)),
            },
            Node::Const(_) | Node::Named(..) | Node::Input(_) => self.intern(n),
        }
    }
}

thread_local! {
    static GRAPH: RefCell<Graph> = RefCell::new(Graph::default());
    /// Whether a [`trace`] is running on this thread.
    static TRACING: Cell<bool> = const { Cell::new(false) };
}

/// [`trace`] was called inside the closure of another [`trace`] on the same thread.
///
/// The graph is one per thread: a second trace would replace it under the first one's symbols,
/// which would then name nodes of the wrong graph (wrong code, or an index out of bounds). So
/// the inner call is refused and the outer trace goes on untouched.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("a symbolic trace cannot start inside another one on the same thread")]
pub struct NestedTrace;

/// Runs `f` on a fresh graph and returns what it built along with `f`'s result; refuses to run
/// `f` inside another trace on the same thread ([`NestedTrace`]).
///
/// [`Sym`] values are only meaningful inside `f` (or with the returned graph).
pub fn trace<R>(f: impl FnOnce() -> R) -> Result<(Graph, R), NestedTrace> {
    /// Ends the trace when dropped, also when `f` panics (the property tests and the fuzz target
    /// catch panics and trace again on the same thread).
    struct Tracing;
    impl Drop for Tracing {
        fn drop(&mut self) {
            TRACING.with(|t| t.set(false));
        }
    }
    if TRACING.with(|t| t.replace(true)) {
        return Err(NestedTrace);
    }
    let _tracing = Tracing;
    GRAPH.with(|g| *g.borrow_mut() = Graph::default());
    let r = f();
    let g = GRAPH.with(|g| std::mem::take(&mut *g.borrow_mut()));
    Ok((g, r))
}

fn build(n: Node) -> Sym {
    Sym(GRAPH.with(|g| g.borrow_mut().make(n)))
}

/// A symbolic scalar: a node of the current thread's graph.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub struct Sym(pub u32);

impl Sym {
    /// Runtime input number `k`.
    pub fn input(k: u32) -> Sym {
        build(Node::Input(k))
    }

    /// A literal the model file names.
    pub fn named(value: f64, name: &str) -> Sym {
        Sym(GRAPH.with(|g| g.borrow_mut().named(value, name)))
    }

    /// The node id.
    pub fn id(self) -> u32 {
        self.0
    }
}

impl fmt::Debug for Sym {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "t{}", self.0)
    }
}

macro_rules! binary {
    ($tr:ident, $m:ident, $tra:ident, $ma:ident, $node:ident) => {
        impl $tr for Sym {
            type Output = Sym;
            fn $m(self, o: Sym) -> Sym {
                build(Node::$node(self.0, o.0))
            }
        }
        impl $tra for Sym {
            fn $ma(&mut self, o: Sym) {
                *self = build(Node::$node(self.0, o.0));
            }
        }
    };
}
binary!(Add, add, AddAssign, add_assign, Add);
binary!(Sub, sub, SubAssign, sub_assign, Sub);
binary!(Mul, mul, MulAssign, mul_assign, Mul);
binary!(Div, div, DivAssign, div_assign, Div);

impl Neg for Sym {
    type Output = Sym;
    fn neg(self) -> Sym {
        build(Node::Neg(self.0))
    }
}

impl num_traits::Zero for Sym {
    fn zero() -> Sym {
        Sym::lit(0.0)
    }
    fn is_zero(&self) -> bool {
        GRAPH.with(|g| g.borrow().constant(self.0) == Some(0.0))
    }
}

impl num_traits::One for Sym {
    fn one() -> Sym {
        Sym::lit(1.0)
    }
}

impl Scalar for Sym {
    fn lit(value: f64) -> Sym {
        Sym(GRAPH.with(|g| g.borrow_mut().lit(value)))
    }
    fn named(value: f64, name: &str) -> Sym {
        Sym::named(value, name)
    }
    fn sin(self) -> Sym {
        build(Node::Sin(self.0))
    }
    fn cos(self) -> Sym {
        build(Node::Cos(self.0))
    }
    fn sqrt(self) -> Sym {
        build(Node::Sqrt(self.0))
    }
    fn atan2(self, x: Sym) -> Sym {
        build(Node::Atan2(self.0, x.0))
    }
    fn abs(self) -> Sym {
        build(Node::Abs(self.0))
    }
    fn max(self, o: Sym) -> Sym {
        build(Node::Max(self.0, o.0))
    }
    fn min(self, o: Sym) -> Sym {
        build(Node::Min(self.0, o.0))
    }
    fn select(cond: Sym, then: Sym, other: Sym) -> Sym {
        build(Node::Select(cond.0, then.0, other.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A trace inside a trace is refused and the outer graph stays whole; the refusal ends with
    /// the outer trace, also when a trace panics (the harness catches panics and traces again).
    #[test]
    fn a_nested_trace_is_refused() {
        let (g, (sum, product, inner)) = trace(|| {
            let sum = Sym::input(0) + Sym::input(1);
            let inner = trace(|| Sym::input(7) * Sym::input(8));
            (sum, sum * Sym::input(0), inner)
        })
        .unwrap();
        assert_eq!(inner.unwrap_err(), NestedTrace);
        assert_eq!(g.nodes(), [Node::Input(0), Node::Input(1), Node::Add(0, 1), Node::Mul(0, 2)]);
        assert_eq!((g.node(sum), g.node(product)), (Node::Add(0, 1), Node::Mul(0, 2)));
        // Control: one trace after the other is no nesting, and each gets a fresh graph.
        let (g2, _) = trace(|| Sym::input(3) + Sym::input(4)).unwrap();
        assert_eq!(g2.nodes(), [Node::Input(3), Node::Input(4), Node::Add(0, 1)]);
        let panicked = std::panic::catch_unwind(|| trace(|| panic!("inside a trace")));
        assert!(panicked.is_err());
        assert!(trace(|| Sym::input(0)).is_ok());
    }

    #[test]
    fn folds_shares_and_simplifies() {
        let (g, (a, b, c, d, e)) = trace(|| {
            let x = Sym::input(0);
            let y = Sym::input(1);
            let zero = Sym::lit(0.0);
            let one = Sym::lit(1.0);
            let a = x * one + zero * y; // x
            let b = x * y + y * x; // shared product
            let c = -(-x); // x
            let d = (-x).sin() + x.sin(); // −sin x + sin x → sin x − sin x → 0
            let e = Sym::lit(2.0) * Sym::lit(3.0); // 6
            (a, b, c, d, e)
        })
        .unwrap();
        assert_eq!(a, Sym(0));
        assert_eq!(c, Sym(0));
        assert!(matches!(g.node(b), Node::Add(p, q) if p == q));
        assert_eq!(g.constant(d.0), Some(0.0));
        assert_eq!(g.constant(e.0), Some(6.0));
    }

    /// Negative constants unfold next to runtime values, so `c·x` and `(−c)·x` share their
    /// product and the negations end in sums; named literals keep their name through it.
    #[test]
    fn negative_constants_fold_into_one_product() {
        let (g, (p, q, r, s, u, v, w)) = trace(|| {
            let x = Sym::input(0);
            let y = Sym::input(1);
            let c = Sym::lit(0.5);
            let p = c * x;
            let q = Sym::lit(-0.5) * x; // −(0.5·x)
            let r = x + Sym::lit(-0.5); // x − 0.5
            let s = -x - y; // −(x + y)
            let l = Sym::named(0.25, "L");
            let u = l * x;
            let v = -l * x; // −(L·x)
            let w = l * Sym::lit(2.0); // folds: a plain 0.5
            (p, q, r, s, u, v, w)
        })
        .unwrap();
        assert_eq!(g.node(q), Node::Neg(p.0));
        assert_eq!(g.node(r), Node::Sub(0, g.find(Node::Const(0.5f64.to_bits())).unwrap()));
        assert!(matches!(g.node(s), Node::Neg(a) if g.nodes()[a as usize] == Node::Add(0, 1)));
        assert_eq!(g.node(v), Node::Neg(u.0));
        assert!(
            matches!(g.node(u), Node::Mul(0, l) | Node::Mul(l, 0) if g.nodes()[l as usize] == Node::Named(0.25f64.to_bits(), 0))
        );
        assert_eq!(g.node(w), Node::Const(0.5f64.to_bits()));
        assert_eq!(g.names(), &[("L".to_string(), 0.25)]);
        // The interpreter computes what f64 does, bit for bit.
        let mut out = Vec::new();
        g.eval_into(&[3.0, 7.0], &mut out);
        assert_eq!(
            [out[q.0 as usize], out[r.0 as usize], out[s.0 as usize], out[v.0 as usize]],
            [-1.5, 2.5, -10.0, -0.75]
        );
    }

    #[test]
    fn negations_move_out_of_products() {
        let (g, (p, q)) = trace(|| {
            let x = Sym::input(0);
            let y = Sym::input(1);
            ((-x) * y, x * (-y))
        })
        .unwrap();
        assert_eq!(p, q);
        assert!(matches!(g.node(p), Node::Neg(_)));
    }

    /// The choices fold on constants and the interpreter computes what `f64` does, on both
    /// sides of every switch (negative control: the other branch differs).
    #[test]
    fn choices_fold_and_interpret_like_f64() {
        let (g, (abs, max, min, sel, folded, same)) = trace(|| {
            let x = Sym::input(0);
            let y = Sym::input(1);
            let folded = Sym::select(Sym::lit(-1.0), x, y);
            let same = Sym::select(y, x, x);
            ((-x).abs(), x.max(y), x.min(y), Sym::select(x - y, x * y, x + y), folded, same)
        })
        .unwrap();
        assert_eq!(folded, Sym(1));
        assert_eq!(same, Sym(0));
        assert_eq!(g.node(abs), Node::Abs(0), "|−x| is |x|");
        let mut out = Vec::new();
        for (x, y) in [(3.0, 7.0), (7.0, 3.0), (-2.0, -2.0), (0.0, -0.5)] {
            g.eval_into(&[x, y], &mut out);
            let got = [out[abs.0 as usize], out[max.0 as usize], out[min.0 as usize], out[sel.0 as usize]];
            let want = [
                Scalar::abs(x),
                Scalar::max(x, y),
                Scalar::min(x, y),
                if x - y > 0.0 { x * y } else { x + y },
            ];
            assert_eq!(got, want);
            assert_ne!(out[sel.0 as usize], if x - y > 0.0 { x + y } else { x * y });
        }
    }
}
