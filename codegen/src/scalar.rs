//! The scalar the recursion is written over.
//!
//! The VDC recursion is written once, generic over [`Scalar`]: with `f64` it is the generic
//! evaluator; with the code generator's symbolic expression it records the arithmetic as a graph
//! that is then simplified and emitted as Rust. The trait therefore asks only for what a symbolic
//! value can provide (arithmetic, a few elementary functions, literals): no comparisons, no
//! branching on values.

use nalgebra::{ClosedAddAssign, ClosedDivAssign, ClosedMulAssign, ClosedSubAssign};
use num_traits::{One, Zero};
use std::ops::Neg;

/// A number the recursion can compute with.
pub trait Scalar:
    nalgebra::Scalar
    + Copy
    + Zero
    + One
    + ClosedAddAssign
    + ClosedSubAssign
    + ClosedMulAssign
    + ClosedDivAssign
    + Neg<Output = Self>
{
    /// A model constant or a literal.
    fn lit(value: f64) -> Self;
    /// A model constant the model file names (`L11`): the same number as `lit(value)`, which a
    /// symbolic scalar can print by its name.
    fn named(value: f64, name: &str) -> Self {
        let _ = name;
        Self::lit(value)
    }
    /// Sine.
    fn sin(self) -> Self;
    /// Cosine.
    fn cos(self) -> Self;
    /// Square root.
    fn sqrt(self) -> Self;
    /// Four-quadrant arc tangent of `self / x`.
    fn atan2(self, x: Self) -> Self;
}

/// `f64` computes its elementary functions with `libm`, as the generated code does by default,
/// so the two engines agree to the last bit (every rewrite of the generator is exact). Sine and
/// cosine both come from `libm::sincos`, which the generated code calls once per angle: its
/// results are not always bit-identical to `libm::sin` and `libm::cos`.
impl Scalar for f64 {
    #[inline]
    fn lit(value: f64) -> Self {
        value
    }
    #[inline]
    fn sin(self) -> Self {
        libm::sincos(self).0
    }
    #[inline]
    fn cos(self) -> Self {
        libm::sincos(self).1
    }
    #[inline]
    fn sqrt(self) -> Self {
        libm::sqrt(self)
    }
    #[inline]
    fn atan2(self, x: Self) -> Self {
        libm::atan2(self, x)
    }
}
