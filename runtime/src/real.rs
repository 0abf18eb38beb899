//! The number types of generated code and the choices (`abs`, `max`, `min`, `select`) as one
//! helper each, for `f64` and `f32`.
//!
//! Each choice is written exactly as libm 0.2 computes it (`fabs` clears the sign bit;
//! `fmax`/`fmin` are IEEE maxNum/minNum by one comparison), which is also what the generic
//! engine's `Scalar for f64` computes: generated and generic results stay identical to the bit.

use core::fmt::{Debug, Display, LowerExp};

mod sealed {
    pub trait Sealed {}
    impl Sealed for f64 {}
    impl Sealed for f32 {}
}

/// The number types generated code is written in: `f64` (the default) and `f32`.
///
/// The formatting bounds are what the error messages of [`crate::DomainError`] and
/// [`crate::ControlError`] print.
pub trait Real: Copy + PartialOrd + Debug + Display + LowerExp + sealed::Sealed {
    /// Zero.
    const ZERO: Self;
    /// Not a number (a placeholder in messages for a value a table does not hold).
    const NAN: Self;
    /// The type's name in messages (`"f64"`, `"f32"`): an overflow is "too large for f64
    /// arithmetic" or "for f32 arithmetic".
    const NAME: &'static str;
    /// `|x|`, by clearing the sign bit (NaN stays NaN).
    fn abs_bits(self) -> Self;
    /// Whether `self` is NaN.
    fn nan(self) -> bool;
    /// Whether `self` is neither NaN nor infinite.
    fn finite(self) -> bool;
    /// `self` as `f64` (exact: both types widen to it), for the arithmetic of a message's hint.
    fn to_f64(self) -> f64;
}

impl Real for f64 {
    const ZERO: Self = 0.0;
    const NAN: Self = f64::NAN;
    const NAME: &'static str = "f64";
    #[inline]
    fn abs_bits(self) -> Self {
        f64::from_bits(f64::to_bits(self) & 0x7fff_ffff_ffff_ffff)
    }
    #[inline]
    fn nan(self) -> bool {
        f64::is_nan(self)
    }
    #[inline]
    fn finite(self) -> bool {
        f64::is_finite(self)
    }
    #[inline]
    fn to_f64(self) -> f64 {
        self
    }
}

impl Real for f32 {
    const ZERO: Self = 0.0;
    const NAN: Self = f32::NAN;
    const NAME: &'static str = "f32";
    #[inline]
    fn abs_bits(self) -> Self {
        f32::from_bits(f32::to_bits(self) & 0x7fff_ffff)
    }
    #[inline]
    fn nan(self) -> bool {
        f32::is_nan(self)
    }
    #[inline]
    fn finite(self) -> bool {
        f32::is_finite(self)
    }
    #[inline]
    fn to_f64(self) -> f64 {
        f64::from(self)
    }
}
/// `|x|` (libm's `fabs`).
#[inline]
pub fn abs<T: Real>(x: T) -> T {
    x.abs_bits()
}

/// The larger of `x` and `y`; a NaN operand gives the other one (libm's `fmax`).
#[inline]
pub fn max<T: Real>(x: T, y: T) -> T {
    if x.nan() || x < y {
        y
    } else {
        x
    }
}

/// The smaller of `x` and `y`; a NaN operand gives the other one (libm's `fmin`).
#[inline]
pub fn min<T: Real>(x: T, y: T) -> T {
    if y.nan() || x < y {
        x
    } else {
        y
    }
}

/// `x` limited to `[lo, hi]`: `min(max(x, lo), hi)`, the generic engine's `scalar::clamp`
/// (a NaN `x` gives `lo`; `hi` wins over `lo` when they cross).
#[inline]
pub fn clamp<T: Real>(x: T, lo: T, hi: T) -> T {
    min(max(x, lo), hi)
}

/// `x` where `c > 0`, `y` otherwise (also for a NaN `c`).
#[inline]
pub fn select<T: Real>(c: T, x: T, y: T) -> T {
    if c > T::ZERO {
        x
    } else {
        y
    }
}

/// The choices of one number type as plain (not generic) functions, which the generated code
/// imports (`use vdcgen_runtime::f64::{abs, clamp, max, min, select};`, the `f32` code the
/// `f32` module's). Measured: a generated controller calling the generic helpers above a
/// thousand times took rustc more than 150 s of CPU in release (the generic instances and their
/// trait methods inlined call by call); calling these, 7.6 s, the same as the helpers written in
/// the file itself. Each computes exactly what its generic twin does (tested below).
macro_rules! choices {
    ($t:ident, $mask:expr) => {
        /// `|x|` (libm's `fabs`): the sign bit cleared.
        #[inline(always)]
        pub fn abs(x: $t) -> $t {
            $t::from_bits($t::to_bits(x) & $mask)
        }

        /// The larger of `x` and `y`; a NaN operand gives the other one (libm's `fmax`).
        #[inline(always)]
        pub fn max(x: $t, y: $t) -> $t {
            if x.is_nan() || x < y {
                y
            } else {
                x
            }
        }

        /// The smaller of `x` and `y`; a NaN operand gives the other one (libm's `fmin`).
        #[inline(always)]
        pub fn min(x: $t, y: $t) -> $t {
            if y.is_nan() || x < y {
                x
            } else {
                y
            }
        }

        /// `x` bounded to `[lo, hi]`: exactly `min(max(x, lo), hi)`.
        #[inline(always)]
        pub fn clamp(x: $t, lo: $t, hi: $t) -> $t {
            min(max(x, lo), hi)
        }

        /// `x` where `c > 0`, `y` otherwise (also for a NaN `c`), as a select LLVM is told not
        /// to predict ([`core::hint::select_unpredictable`]). The plain `if` gives the same
        /// value, but a controller tick's thousand of them, paired by LLVM's SLP vectorizer,
        /// stalled rustc 1.95's VectorCombine pass for minutes in release builds (measured on
        /// model.yaml's `control_tick`: over 10 min of CPU; 4.8 s for the whole file with this).
        #[inline(always)]
        pub fn select(c: $t, x: $t, y: $t) -> $t {
            core::hint::select_unpredictable(c > 0.0, x, y)
        }
    };
}

/// The choices on `f64`, for generated `f64` code.
pub mod f64 {
    choices!(f64, 0x7fff_ffff_ffff_ffff);
}

/// The choices on `f32`, for generated `f32` code.
pub mod f32 {
    choices!(f32, 0x7fff_ffff);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn choices_match_libm() {
        let values = [-2.5, -0.0, 0.0, 1.0, 3.5, f64::INFINITY, f64::NEG_INFINITY, f64::NAN];
        for &x in &values {
            assert_eq!(abs(x).to_bits(), libm::fabs(x).to_bits(), "abs {x}");
            assert_eq!(abs(x as f32).to_bits(), libm::fabsf(x as f32).to_bits(), "abs {x}");
            for &y in &values {
                // libm multiplies by 1.0 (quieting a signalling NaN): same bits for these.
                assert_eq!(max(x, y).to_bits(), libm::fmax(x, y).to_bits(), "max {x} {y}");
                assert_eq!(min(x, y).to_bits(), libm::fmin(x, y).to_bits(), "min {x} {y}");
                let (a, b) = (x as f32, y as f32);
                assert_eq!(max(a, b).to_bits(), libm::fmaxf(a, b).to_bits(), "max {a} {b}");
                assert_eq!(min(a, b).to_bits(), libm::fminf(a, b).to_bits(), "min {a} {b}");
            }
        }
        // Negative control: a max that prefers `x` on ties would differ at ±0.
        let tie_max = |x: f64, y: f64| if x.is_nan() || x <= y { y } else { x };
        assert_ne!(tie_max(-0.0, 0.0).to_bits(), max(-0.0f64, 0.0).to_bits());
    }

    /// `clamp` is the `min(max(·))` composition the graph holds, bit for bit, over ordinary,
    /// signed-zero, infinite and NaN operands (also `lo > hi`); the other order of composition
    /// differs (negative control).
    #[test]
    fn clamp_is_min_of_max() {
        let values = [-2.5, -0.0, 0.0, 1.0, 3.5, f64::INFINITY, f64::NEG_INFINITY, f64::NAN];
        let mut other_order_differs = false;
        for &x in &values {
            for &lo in &values {
                for &hi in &values {
                    let composed = libm::fmin(libm::fmax(x, lo), hi);
                    assert_eq!(clamp(x, lo, hi).to_bits(), composed.to_bits(), "clamp {x} {lo} {hi}");
                    let (a, l, h) = (x as f32, lo as f32, hi as f32);
                    assert_eq!(clamp(a, l, h).to_bits(), libm::fminf(libm::fmaxf(a, l), h).to_bits());
                    other_order_differs |= max(min(x, hi), lo).to_bits() != composed.to_bits();
                }
            }
        }
        assert!(other_order_differs);
        assert_eq!(clamp(5.0, 0.0, 1.0), 1.0);
        assert_eq!(clamp(-5.0, 0.0, 1.0), 0.0);
        assert_eq!(clamp(f64::NAN, 0.0, 1.0), 0.0);
    }

    /// The per-type helpers the generated code calls are their generic twins, bit for bit; a
    /// `max` preferring `x` on ties would not be (negative control above).
    #[test]
    fn per_type_helpers_are_the_generic_ones() {
        let values = [-2.5, -0.0, 0.0, 1.0, 3.5, f64::INFINITY, f64::NEG_INFINITY, f64::NAN];
        for &x in &values {
            assert_eq!(super::f64::abs(x).to_bits(), abs(x).to_bits());
            assert_eq!(super::f32::abs(x as f32).to_bits(), abs(x as f32).to_bits());
            for &y in &values {
                assert_eq!(super::f64::max(x, y).to_bits(), max(x, y).to_bits());
                assert_eq!(super::f64::min(x, y).to_bits(), min(x, y).to_bits());
                assert_eq!(super::f64::select(x, y, 7.0).to_bits(), select(x, y, 7.0).to_bits());
                assert_eq!(super::f64::select(x, 7.0, y).to_bits(), select(x, 7.0, y).to_bits());
                let (a, b) = (x as f32, y as f32);
                assert_eq!(super::f32::select(a, b, 7.0).to_bits(), select(a, b, 7.0).to_bits());
                assert_eq!(super::f32::select(a, 7.0, b).to_bits(), select(a, 7.0, b).to_bits());
                assert_eq!(super::f32::max(a, b).to_bits(), max(a, b).to_bits());
                assert_eq!(super::f32::min(a, b).to_bits(), min(a, b).to_bits());
                for &z in &values {
                    assert_eq!(super::f64::clamp(x, y, z).to_bits(), clamp(x, y, z).to_bits());
                    let c = z as f32;
                    assert_eq!(super::f32::clamp(a, b, c).to_bits(), clamp(a, b, c).to_bits());
                }
            }
        }
    }

    #[test]
    fn select_takes_the_first_only_for_positive() {
        assert_eq!(select(1.0, 2.0, 3.0), 2.0);
        assert_eq!(select(0.0, 2.0, 3.0), 3.0);
        assert_eq!(select(-0.0, 2.0, 3.0), 3.0);
        assert_eq!(select(f64::NAN, 2.0, 3.0), 3.0);
        assert_eq!(select(1.0f32, 2.0, 3.0), 2.0);
        // The per-type selects hand on the chosen value's exact bits (a NaN's payload, a
        // zero's sign) and pick `y` at c = 0 (a mask from `c >= 0` would not).
        let payload = f64::from_bits(0x7ff8_0000_dead_beef);
        assert_eq!(super::f64::select(1.0, payload, 0.0).to_bits(), payload.to_bits());
        assert_eq!(super::f64::select(-1.0, 0.0, -0.0).to_bits(), (-0.0f64).to_bits());
        assert_eq!(super::f64::select(0.0, 2.0, 3.0), 3.0);
        assert_eq!(super::f64::select(f64::NAN, 2.0, 3.0), 3.0);
        let payload = f32::from_bits(0x7fc0_beef);
        assert_eq!(super::f32::select(1.0, payload, 0.0).to_bits(), payload.to_bits());
        assert_eq!(super::f32::select(0.0, 2.0, 3.0), 3.0);
        let wrong = |c: f64, x: f64, y: f64| {
            let mask = u64::from(c >= 0.0).wrapping_neg();
            f64::from_bits((x.to_bits() & mask) | (y.to_bits() & !mask))
        };
        assert_ne!(wrong(0.0, 2.0, 3.0), super::f64::select(0.0, 2.0, 3.0));
    }

    #[test]
    fn clamp_limits() {
        assert_eq!(clamp(5.0, -1.0, 2.0), 2.0);
        assert_eq!(clamp(-5.0, -1.0, 2.0), -1.0);
        assert_eq!(clamp(0.5, -1.0, 2.0), 0.5);
        assert_eq!(clamp(f64::NAN, -1.0, 2.0), -1.0);
        // Crossed bounds: the upper one wins (the order of `x.max(lo).min(hi)`).
        assert_eq!(clamp(0.0, 1.0, -1.0), -1.0);
        assert_eq!(clamp(3.0f32, 0.0, 1.0), 1.0);
    }
}
