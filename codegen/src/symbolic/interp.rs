//! An interpreter of the expression graph: what the generated code will compute, without
//! compiling it, so code-generation bugs show up in unit tests. Elementary functions are the
//! `f64` [`Scalar`] ones (libm), as in the generic evaluator and the generated code.

use super::{Graph, Node};
use crate::scalar::Scalar;

impl Graph {
    /// Values of every node for these runtime inputs (indexed like [`Node::Input`]), into `out`
    /// (resized to the node count).
    pub fn eval_into(&self, inputs: &[f64], out: &mut Vec<f64>) {
        out.clear();
        out.reserve(self.nodes().len());
        for n in self.nodes() {
            let v = |k: u32| out[k as usize];
            let x = match *n {
                Node::Const(bits) | Node::Named(bits, _) => f64::from_bits(bits),
                Node::Input(k) => inputs[k as usize],
                Node::Add(a, b) => v(a) + v(b),
                Node::Sub(a, b) => v(a) - v(b),
                Node::Mul(a, b) => v(a) * v(b),
                Node::Div(a, b) => v(a) / v(b),
                Node::Neg(a) => -v(a),
                Node::Sin(a) => Scalar::sin(v(a)),
                Node::Cos(a) => Scalar::cos(v(a)),
                Node::Sqrt(a) => Scalar::sqrt(v(a)),
                Node::Atan2(a, b) => Scalar::atan2(v(a), v(b)),
                Node::Abs(a) => Scalar::abs(v(a)),
                Node::Max(a, b) => Scalar::max(v(a), v(b)),
                Node::Min(a, b) => Scalar::min(v(a), v(b)),
                Node::Select(c, a, b) => <f64 as Scalar>::select(v(c), v(a), v(b)),
            };
            out.push(x);
        }
    }
}
