//! A second-order truncated Taylor number in time ("jet") and 3-vectors / 3×3 matrices of them.
//!
//! A [`Jet`] carries a quantity together with its first and second time derivatives at one
//! instant: `(x, ẋ, ẍ)`. Arithmetic follows the product and chain rules truncated at second
//! order, so any smooth expression evaluated on jets yields its exact first and second time
//! derivatives (to rounding) — no step size, no truncation error. This is forward-mode
//! automatic differentiation written from scratch for these tests; it shares nothing with the
//! code under test (which carries velocities and accelerations as separate spatial vectors).
//!
//! The same type serves as a plain directional derivative: seeding `d = 1` on one unknown and
//! zero everywhere else gives a column of a Jacobian in the `d` part (the `dd` part is then
//! ignored).

use nalgebra::{Matrix3, Vector3};
use std::ops::{Add, AddAssign, Mul, Neg, Sub};

/// `(value, d/dt, d²/dt²)` of a scalar at one instant.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Jet {
    /// Value.
    pub v: f64,
    /// First time derivative.
    pub d: f64,
    /// Second time derivative.
    pub dd: f64,
}

impl Jet {
    /// Zero (and zero derivatives).
    pub const ZERO: Jet = Jet { v: 0.0, d: 0.0, dd: 0.0 };

    /// A jet from its three parts.
    pub fn new(v: f64, d: f64, dd: f64) -> Jet {
        Jet { v, d, dd }
    }

    /// A constant (derivatives zero).
    pub fn constant(v: f64) -> Jet {
        Jet { v, d: 0.0, dd: 0.0 }
    }

    /// The same value with the derivatives dropped.
    pub fn value_only(self) -> Jet {
        Jet::constant(self.v)
    }

    /// Part `k` (0 value, 1 first derivative, 2 second derivative).
    pub fn part(self, k: usize) -> f64 {
        match k {
            0 => self.v,
            1 => self.d,
            2 => self.dd,
            _ => panic!("a jet has parts 0..=2, not {k}"),
        }
    }

    /// Sets part `k`.
    pub fn set_part(&mut self, k: usize, x: f64) {
        match k {
            0 => self.v = x,
            1 => self.d = x,
            2 => self.dd = x,
            _ => panic!("a jet has parts 0..=2, not {k}"),
        }
    }

    /// `sin` by the chain rule: `(sin x)˙ = cos x ẋ`, `(sin x)¨ = cos x ẍ − sin x ẋ²`.
    pub fn sin(self) -> Jet {
        let (s, c) = self.v.sin_cos();
        Jet { v: s, d: c * self.d, dd: c * self.dd - s * self.d * self.d }
    }

    /// `cos` by the chain rule: `(cos x)˙ = −sin x ẋ`, `(cos x)¨ = −sin x ẍ − cos x ẋ²`.
    pub fn cos(self) -> Jet {
        let (s, c) = self.v.sin_cos();
        Jet { v: c, d: -s * self.d, dd: -s * self.dd - c * self.d * self.d }
    }

    /// `atan2(y, x)`: value from `f64::atan2`, rate `(x ẏ − y ẋ)/(x² + y²)` and its derivative.
    pub fn atan2(y: Jet, x: Jet) -> Jet {
        let r2 = x.v * x.v + y.v * y.v;
        let num = x.v * y.d - y.v * x.d;
        // d/dt (x ẏ − y ẋ) = x ÿ − y ẍ (the ẋẏ terms cancel).
        let num_d = x.v * y.dd - y.v * x.dd;
        let r2_d = 2.0 * (x.v * x.d + y.v * y.d);
        Jet { v: y.v.atan2(x.v), d: num / r2, dd: (num_d * r2 - num * r2_d) / (r2 * r2) }
    }
}

impl Add for Jet {
    type Output = Jet;
    fn add(self, o: Jet) -> Jet {
        Jet { v: self.v + o.v, d: self.d + o.d, dd: self.dd + o.dd }
    }
}

impl AddAssign for Jet {
    fn add_assign(&mut self, o: Jet) {
        *self = *self + o;
    }
}

impl Sub for Jet {
    type Output = Jet;
    fn sub(self, o: Jet) -> Jet {
        Jet { v: self.v - o.v, d: self.d - o.d, dd: self.dd - o.dd }
    }
}

impl Neg for Jet {
    type Output = Jet;
    fn neg(self) -> Jet {
        Jet { v: -self.v, d: -self.d, dd: -self.dd }
    }
}

impl Mul for Jet {
    type Output = Jet;
    /// Leibniz: `(ab)˙ = ȧb + aḃ`, `(ab)¨ = äb + 2ȧḃ + ab̈`.
    fn mul(self, o: Jet) -> Jet {
        Jet {
            v: self.v * o.v,
            d: self.d * o.v + self.v * o.d,
            dd: self.dd * o.v + 2.0 * self.d * o.d + self.v * o.dd,
        }
    }
}

impl Mul<f64> for Jet {
    type Output = Jet;
    fn mul(self, k: f64) -> Jet {
        Jet { v: self.v * k, d: self.d * k, dd: self.dd * k }
    }
}

/// A 3-vector of jets.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct V3(pub [Jet; 3]);

/// A 3×3 matrix of jets, row-major: `self.0[row][col]`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct M3(pub [[Jet; 3]; 3]);

impl V3 {
    /// A constant vector.
    pub fn constant(v: &Vector3<f64>) -> V3 {
        V3([Jet::constant(v[0]), Jet::constant(v[1]), Jet::constant(v[2])])
    }

    /// `s·e_x`.
    pub fn along_x(s: Jet) -> V3 {
        V3([s, Jet::ZERO, Jet::ZERO])
    }

    /// Part `k` of every component as an `f64` vector.
    pub fn part(&self, k: usize) -> Vector3<f64> {
        Vector3::new(self.0[0].part(k), self.0[1].part(k), self.0[2].part(k))
    }

    /// The value.
    pub fn value(&self) -> Vector3<f64> {
        self.part(0)
    }

    /// The first time derivative.
    pub fn rate(&self) -> Vector3<f64> {
        self.part(1)
    }

    /// The second time derivative.
    pub fn accel(&self) -> Vector3<f64> {
        self.part(2)
    }
}

impl Add for V3 {
    type Output = V3;
    fn add(self, o: V3) -> V3 {
        V3([self.0[0] + o.0[0], self.0[1] + o.0[1], self.0[2] + o.0[2]])
    }
}

impl Sub for V3 {
    type Output = V3;
    fn sub(self, o: V3) -> V3 {
        V3([self.0[0] - o.0[0], self.0[1] - o.0[1], self.0[2] - o.0[2]])
    }
}

impl M3 {
    /// The identity.
    pub fn identity() -> M3 {
        M3::constant(&Matrix3::identity())
    }

    /// A constant matrix.
    pub fn constant(m: &Matrix3<f64>) -> M3 {
        let mut out = M3::default();
        for r in 0..3 {
            for c in 0..3 {
                out.0[r][c] = Jet::constant(m[(r, c)]);
            }
        }
        out
    }

    /// `Rz(q)`: rotation by `q` about z (columns are the rotated axes).
    pub fn rz(q: Jet) -> M3 {
        let (c, s) = (q.cos(), q.sin());
        let (o, z) = (Jet::constant(1.0), Jet::ZERO);
        M3([[c, -s, z], [s, c, z], [z, z, o]])
    }

    /// Part `k` of every entry as an `f64` matrix.
    pub fn part(&self, k: usize) -> Matrix3<f64> {
        Matrix3::from_fn(|r, c| self.0[r][c].part(k))
    }

    /// The value.
    pub fn value(&self) -> Matrix3<f64> {
        self.part(0)
    }

    /// Transpose.
    pub fn transpose(&self) -> M3 {
        let mut out = M3::default();
        for r in 0..3 {
            for c in 0..3 {
                out.0[r][c] = self.0[c][r];
            }
        }
        out
    }
}

impl Mul for M3 {
    type Output = M3;
    fn mul(self, o: M3) -> M3 {
        let mut out = M3::default();
        for r in 0..3 {
            for c in 0..3 {
                out.0[r][c] = self.0[r][0] * o.0[0][c] + self.0[r][1] * o.0[1][c] + self.0[r][2] * o.0[2][c];
            }
        }
        out
    }
}

impl Mul<V3> for M3 {
    type Output = V3;
    fn mul(self, v: V3) -> V3 {
        let row = |r: usize| self.0[r][0] * v.0[0] + self.0[r][1] * v.0[1] + self.0[r][2] * v.0[2];
        V3([row(0), row(1), row(2)])
    }
}
