//! The math functions generated code calls, for `f64` and `f32`: libm's by default (no_std, and
//! the same functions as the generic evaluator, so both engines agree to the bit), the standard
//! library's with the `std` feature.

/// The functions of one number type.
pub trait Math: Copy {
    /// `(sin x, cos x)` of one angle, in one call.
    fn sin_cos(self) -> (Self, Self);
    /// `√x`.
    fn sqrt(self) -> Self;
    /// `atan2(self, x)`.
    fn atan2(self, x: Self) -> Self;
}

#[cfg(not(feature = "std"))]
impl Math for f64 {
    #[inline]
    fn sin_cos(self) -> (f64, f64) {
        libm::sincos(self)
    }
    #[inline]
    fn sqrt(self) -> f64 {
        libm::sqrt(self)
    }
    #[inline]
    fn atan2(self, x: f64) -> f64 {
        libm::atan2(self, x)
    }
}

#[cfg(not(feature = "std"))]
impl Math for f32 {
    #[inline]
    fn sin_cos(self) -> (f32, f32) {
        libm::sincosf(self)
    }
    #[inline]
    fn sqrt(self) -> f32 {
        libm::sqrtf(self)
    }
    #[inline]
    fn atan2(self, x: f32) -> f32 {
        libm::atan2f(self, x)
    }
}

#[cfg(feature = "std")]
impl Math for f64 {
    #[inline]
    fn sin_cos(self) -> (f64, f64) {
        f64::sin_cos(self)
    }
    #[inline]
    fn sqrt(self) -> f64 {
        f64::sqrt(self)
    }
    #[inline]
    fn atan2(self, x: f64) -> f64 {
        f64::atan2(self, x)
    }
}

#[cfg(feature = "std")]
impl Math for f32 {
    #[inline]
    fn sin_cos(self) -> (f32, f32) {
        f32::sin_cos(self)
    }
    #[inline]
    fn sqrt(self) -> f32 {
        f32::sqrt(self)
    }
    #[inline]
    fn atan2(self, x: f32) -> f32 {
        f32::atan2(self, x)
    }
}

/// `(sin x, cos x)`.
#[inline]
pub fn sin_cos<T: Math>(x: T) -> (T, T) {
    x.sin_cos()
}

/// `√x`.
#[inline]
pub fn sqrt<T: Math>(x: T) -> T {
    x.sqrt()
}

/// `atan2(y, x)`.
#[inline]
pub fn atan2<T: Math>(y: T, x: T) -> T {
    y.atan2(x)
}
