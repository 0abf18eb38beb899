//! Forward-mode dual numbers over any [`Scalar`]: `a + ȧ ε` with `ε² = 0`.
//!
//! Running the recursion on `Dual<S>` carries one directional derivative beside every value,
//! exactly (no step size): seed the tangent of one input with one and every output's tangent is
//! its partial derivative along that input. Because `Dual<S>` is itself a [`Scalar`] for any
//! scalar `S`, the same recursion serves both engines: `Dual<f64>` in the generic evaluator, and
//! `Dual<Sym>` in the tracer, which records the derivative arithmetic as straight-line code (the
//! graph's folding removes every product with a zero tangent).
//!
//! The rules are the textbook ones; each is written so that with `f64` and with the traced graph
//! the same operations happen in the same order (the generated derivatives are then bit-identical
//! to the generic ones).

use crate::scalar::Scalar;
use num_traits::{One, Zero};
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// A value and its derivative along one direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dual<S: Scalar> {
    /// The value.
    pub re: S,
    /// The directional derivative.
    pub eps: S,
}

impl<S: Scalar> Dual<S> {
    /// A value that does not depend on the seeded direction.
    pub fn constant(re: S) -> Self {
        Dual { re, eps: S::zero() }
    }

    /// A value with the given derivative.
    pub fn new(re: S, eps: S) -> Self {
        Dual { re, eps }
    }
}

impl<S: Scalar> Add for Dual<S> {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Dual { re: self.re + o.re, eps: self.eps + o.eps }
    }
}

impl<S: Scalar> Sub for Dual<S> {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Dual { re: self.re - o.re, eps: self.eps - o.eps }
    }
}

impl<S: Scalar> Mul for Dual<S> {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        Dual { re: self.re * o.re, eps: self.re * o.eps + self.eps * o.re }
    }
}

impl<S: Scalar> Div for Dual<S> {
    type Output = Self;
    /// `(a/b)' = (a' − (a/b) b') / b`: one division for the value, one for the tangent.
    fn div(self, o: Self) -> Self {
        let re = self.re / o.re;
        Dual { re, eps: (self.eps - re * o.eps) / o.re }
    }
}

impl<S: Scalar> Neg for Dual<S> {
    type Output = Self;
    fn neg(self) -> Self {
        Dual { re: -self.re, eps: -self.eps }
    }
}

impl<S: Scalar> AddAssign for Dual<S> {
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}

impl<S: Scalar> SubAssign for Dual<S> {
    fn sub_assign(&mut self, o: Self) {
        *self = *self - o;
    }
}

impl<S: Scalar> MulAssign for Dual<S> {
    fn mul_assign(&mut self, o: Self) {
        *self = *self * o;
    }
}

impl<S: Scalar> DivAssign for Dual<S> {
    fn div_assign(&mut self, o: Self) {
        *self = *self / o;
    }
}

impl<S: Scalar> Zero for Dual<S> {
    fn zero() -> Self {
        Dual::constant(S::zero())
    }
    fn is_zero(&self) -> bool {
        self.re.is_zero() && self.eps.is_zero()
    }
}

impl<S: Scalar> One for Dual<S> {
    fn one() -> Self {
        Dual::constant(S::one())
    }
}

impl<S: Scalar> Scalar for Dual<S> {
    fn lit(value: f64) -> Self {
        Dual::constant(S::lit(value))
    }
    fn named(value: f64, name: &str) -> Self {
        Dual::constant(S::named(value, name))
    }
    fn sin(self) -> Self {
        Dual { re: self.re.sin(), eps: self.re.cos() * self.eps }
    }
    fn cos(self) -> Self {
        Dual { re: self.re.cos(), eps: -(self.re.sin() * self.eps) }
    }
    fn sqrt(self) -> Self {
        let re = self.re.sqrt();
        Dual { re, eps: self.eps / (re + re) }
    }
    /// `d atan2(y, x) = (x dy − y dx) / (x² + y²)`.
    fn atan2(self, x: Self) -> Self {
        let (y, x) = (self, x);
        let r2 = x.re * x.re + y.re * y.re;
        Dual { re: y.re.atan2(x.re), eps: (x.re * y.eps - y.re * x.eps) / r2 }
    }
    /// The tangent of the branch the value takes (one-sided at zero: `+ȧ`).
    fn abs(self) -> Self {
        Dual { re: self.re.abs(), eps: S::select(-self.re, -self.eps, self.eps) }
    }
    /// The tangent of the larger operand (`o`'s at a tie).
    fn max(self, o: Self) -> Self {
        Dual { re: self.re.max(o.re), eps: S::select(self.re - o.re, self.eps, o.eps) }
    }
    /// The tangent of the smaller operand (`o`'s at a tie).
    fn min(self, o: Self) -> Self {
        Dual { re: self.re.min(o.re), eps: S::select(o.re - self.re, self.eps, o.eps) }
    }
    /// The chosen branch, value and tangent; the condition's own tangent plays no part.
    fn select(cond: Self, then: Self, other: Self) -> Self {
        Dual { re: S::select(cond.re, then.re, other.re), eps: S::select(cond.re, then.eps, other.eps) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn d(re: f64, eps: f64) -> Dual<f64> {
        Dual::new(re, eps)
    }

    /// Each rule against a central difference of the f64 function (step 1e-6: error ~1e-12).
    #[test]
    fn rules_match_central_differences() {
        let h = 1e-6;
        let cd = |f: &dyn Fn(f64) -> f64, x: f64| (f(x + h) - f(x - h)) / (2.0 * h);
        let x = 0.7_f64;
        type Case<'a> = (&'a dyn Fn(Dual<f64>) -> Dual<f64>, &'a dyn Fn(f64) -> f64);
        let cases: [Case; 6] = [
            (&|a| a * a * a, &|a| a * a * a),
            (&|a| Dual::lit(2.0) / a, &|a| 2.0 / a),
            (&|a| Scalar::sin(a), &|a| a.sin()),
            (&|a| Scalar::cos(a), &|a| a.cos()),
            (&|a| Scalar::sqrt(a), &|a| a.sqrt()),
            (&|a| Scalar::atan2(a, Dual::lit(0.3) - a), &|a| a.atan2(0.3 - a)),
        ];
        for (k, (fd, f)) in cases.iter().enumerate() {
            let got = fd(d(x, 1.0)).eps;
            let want = cd(f, x);
            assert!((got - want).abs() < 1e-8 * want.abs().max(1.0), "case {k}: {got} vs {want}");
        }
        // Negative control: a wrong rule (d sin = −cos) is caught by the same comparison.
        let wrong = -x.cos();
        assert!((wrong - cd(&|a: f64| a.sin(), x)).abs() > 1e-3);
    }

    #[test]
    fn constants_carry_no_tangent() {
        let c = Dual::<f64>::lit(3.0);
        assert_eq!(c.eps, 0.0);
        assert_eq!((c * d(2.0, 1.0)).eps, 3.0);
    }

    /// The choices carry the tangent of the branch taken: against central differences away from
    /// the switch points (negative control: the other branch's tangent).
    #[test]
    fn choices_differentiate_their_branch() {
        use crate::scalar::{clamp, signed_sqrt};
        let f = |x: Dual<f64>| {
            let a = (x * x - Dual::constant(2.0)).abs();
            let b = clamp(x.sin() * Dual::constant(3.0), Dual::constant(-1.0), Dual::constant(1.0));
            a + b + signed_sqrt(x - Dual::constant(0.3)) + x.max(x * x).min(Dual::constant(4.0))
        };
        for x in [-1.9, -0.7, 0.05, 0.5, 1.3, 1.9] {
            let d = f(Dual::new(x, 1.0)).eps;
            let h = 1e-6;
            let fd = (f(Dual::constant(x + h)).re - f(Dual::constant(x - h)).re) / (2.0 * h);
            assert!((d - fd).abs() < 1e-6 * (1.0 + fd.abs()), "x {x}: {d} vs {fd}");
        }
        let wrong = Dual::select(Dual::constant(-1.0), Dual::new(0.0, 1.0), Dual::new(0.0, 2.0)).eps;
        assert_eq!(wrong, 2.0);
    }
}
