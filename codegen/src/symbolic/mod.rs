//! Symbolic tracing: running the recursion on [`Sym`] records its arithmetic in a [`Graph`].
//!
//! The graph is hash-consed (an operation on the same operands is one node, so shared
//! subexpressions are computed once) and simplified as it is built: constants fold, the zeros
//! and ones of the rotation matrices and spatial transforms vanish (`x·0`, `x·1`, `x + 0`),
//! negations cancel (`−(−x)`), `sin(−x) = −sin x`, `cos(−x) = cos x`, and operands of `+` and
//! `·` are put in a canonical order. Every rewrite is exact in IEEE arithmetic (no
//! reassociation), so the generated code computes the same numbers as the generic evaluator.
//!
//! [`Sym`] is a `Copy` handle into a thread-local graph, so the recursion's `a * b + c` works
//! unchanged; [`trace`] opens a fresh graph, runs a closure and returns the graph.
//!
//! Inputs are runtime values ([`Node::Input`]); model numbers enter through `Scalar::lit` as
//! constants. A model value can be made a runtime parameter instead by giving it an input of
//! its own, which keeps it out of constant folding.

pub mod interp;

use crate::scalar::Scalar;
use std::cell::RefCell;
use std::collections::HashMap;
use std::fmt;
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// One operation of the graph. Operands are node ids, always smaller than the node's own.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Node {
    /// A literal, stored by its bits (so hashing and equality are exact).
    Const(u64),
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
}

impl Node {
    /// The operands.
    pub fn operands(&self) -> impl Iterator<Item = u32> {
        let (a, b) = match *self {
            Node::Const(_) | Node::Input(_) => (None, None),
            Node::Neg(a) | Node::Sin(a) | Node::Cos(a) | Node::Sqrt(a) => (Some(a), None),
            Node::Add(a, b) | Node::Sub(a, b) | Node::Mul(a, b) | Node::Div(a, b) | Node::Atan2(a, b) => {
                (Some(a), Some(b))
            }
        };
        a.into_iter().chain(b)
    }
}

/// A hash-consed expression graph.
#[derive(Debug, Clone, Default)]
pub struct Graph {
    nodes: Vec<Node>,
    index: HashMap<Node, u32>,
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
            Node::Const(bits) => Some(f64::from_bits(bits)),
            _ => None,
        }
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

    fn neg_of(&self, a: u32) -> Option<u32> {
        match self.nodes[a as usize] {
            Node::Neg(x) => Some(x),
            _ => None,
        }
    }

    /// Builds `op` with the simplifications of the module docs.
    fn make(&mut self, n: Node) -> u32 {
        let c = |g: &Self, x: u32| g.constant(x);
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
                _ => match self.neg_of(b) {
                    Some(nb) => self.make(Node::Add(a, nb)),
                    None => self.intern(Node::Sub(a, b)),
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
            Node::Neg(a) => match (c(self, a), self.neg_of(a)) {
                (Some(x), _) => self.lit(-x),
                (_, Some(x)) => x,
                _ => self.intern(Node::Neg(a)),
            },
            Node::Sin(a) => match (c(self, a), self.neg_of(a)) {
                (Some(x), _) => self.lit(Scalar::sin(x)),
                (_, Some(x)) => {
                    let s = self.make(Node::Sin(x));
                    self.make(Node::Neg(s))
                }
                _ => self.intern(Node::Sin(a)),
            },
            Node::Cos(a) => match (c(self, a), self.neg_of(a)) {
                (Some(x), _) => self.lit(Scalar::cos(x)),
                (_, Some(x)) => self.make(Node::Cos(x)),
                _ => self.intern(Node::Cos(a)),
            },
            Node::Sqrt(a) => match c(self, a) {
                Some(x) => self.lit(Scalar::sqrt(x)),
                None => self.intern(Node::Sqrt(a)),
            },
            Node::Atan2(a, b) => match (c(self, a), c(self, b)) {
                (Some(y), Some(x)) => self.lit(Scalar::atan2(y, x)),
                _ => self.intern(Node::Atan2(a, b)),
            },
            Node::Const(_) | Node::Input(_) => self.intern(n),
        }
    }
}

thread_local! {
    static GRAPH: RefCell<Graph> = RefCell::new(Graph::default());
}

/// Runs `f` on a fresh graph and returns what it built along with `f`'s result.
///
/// [`Sym`] values are only meaningful inside `f` (or with the returned graph).
pub fn trace<R>(f: impl FnOnce() -> R) -> (Graph, R) {
    GRAPH.with(|g| *g.borrow_mut() = Graph::default());
    let r = f();
    let g = GRAPH.with(|g| std::mem::take(&mut *g.borrow_mut()));
    (g, r)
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
}

#[cfg(test)]
mod tests {
    use super::*;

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
        });
        assert_eq!(a, Sym(0));
        assert_eq!(c, Sym(0));
        assert!(matches!(g.node(b), Node::Add(p, q) if p == q));
        assert_eq!(g.constant(d.0), Some(0.0));
        assert_eq!(g.constant(e.0), Some(6.0));
    }

    #[test]
    fn negations_move_out_of_products() {
        let (g, (p, q)) = trace(|| {
            let x = Sym::input(0);
            let y = Sym::input(1);
            ((-x) * y, x * (-y))
        });
        assert_eq!(p, q);
        assert!(matches!(g.node(p), Node::Neg(_)));
    }
}
