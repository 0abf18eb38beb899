//! The scalar the recursion is written over.
//!
//! The VDC recursion is written once, generic over [`Scalar`]: with `f64` it is the generic
//! evaluator; with the code generator's symbolic expression it records the arithmetic as a graph
//! that is then simplified and emitted as Rust. The trait therefore asks only for what a symbolic
//! value can provide (arithmetic, a few elementary functions, literals) and, for the controller's
//! saturations and sign switches, branch-free choices ([`Scalar::select`], [`Scalar::max`],
//! [`Scalar::min`], [`Scalar::abs`]) that the generator writes as `if` expressions: no control
//! flow depends on a value.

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
    /// Absolute value.
    fn abs(self) -> Self;
    /// The larger of the two (IEEE maxNum, libm `fmax`: a NaN operand yields the other).
    fn max(self, o: Self) -> Self;
    /// The smaller of the two (IEEE minNum, libm `fmin`).
    fn min(self, o: Self) -> Self;
    /// `if cond > 0 { then } else { other }`: both branches are computed; a NaN `cond` picks
    /// `other`.
    fn select(cond: Self, then: Self, other: Self) -> Self;
}

/// `x` limited to `[lo, hi]` (`lo ≤ hi`): `min(max(x, lo), hi)`.
pub fn clamp<S: Scalar>(x: S, lo: S, hi: S) -> S {
    x.max(lo).min(hi)
}

/// `sgn(x)·√|x|`, the signed square root of the orifice equations (vdc-control.md §2.6, §3.2).
pub fn signed_sqrt<S: Scalar>(x: S) -> S {
    let r = x.abs().sqrt();
    S::select(x, r, -r)
}

/// The step function `S(x)` of vdc-control.md §2.6: one if `x > 0`, else zero.
pub fn step<S: Scalar>(x: S) -> S {
    S::select(x, S::one(), S::zero())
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
    #[inline]
    fn abs(self) -> Self {
        libm::fabs(self)
    }
    #[inline]
    fn max(self, o: Self) -> Self {
        libm::fmax(self, o)
    }
    #[inline]
    fn min(self, o: Self) -> Self {
        libm::fmin(self, o)
    }
    #[inline]
    fn select(cond: Self, then: Self, other: Self) -> Self {
        if cond > 0.0 {
            then
        } else {
            other
        }
    }
}
