//! Spatial (6D) velocities and forces in the seed's convention: linear part first.
//!
//! `ᴬU_B = [R 0; (r×)R R]` with `R = ᴬR_B`, `r = ᴬr_AB` (seed eq. 12) maps a force from `{B}`
//! to `{A}`, `ᴬF = ᴬU_B ᴮF`, and its transpose a velocity from `{A}` to `{B}`,
//! `ᴮV = ᴬU_Bᵀ ᴬV`. The 6×6 matrix is never formed: both maps are written on the 3-vector halves.

use crate::scalar::Scalar;
use nalgebra::{Matrix3, Vector3};

/// A velocity `V = [v; ω]` (or its time derivative) of a frame, in that frame's coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motion<S: Scalar> {
    /// Linear velocity of the frame's origin, m/s.
    pub lin: Vector3<S>,
    /// Angular velocity, rad/s.
    pub ang: Vector3<S>,
}

/// A force `F = [f; m]` acting at a frame's origin, in that frame's coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Force<S: Scalar> {
    /// Force, N.
    pub lin: Vector3<S>,
    /// Moment about the frame's origin, N·m.
    pub ang: Vector3<S>,
}

impl<S: Scalar> Motion<S> {
    /// The zero velocity.
    pub fn zero() -> Self {
        Motion { lin: Vector3::zeros(), ang: Vector3::zeros() }
    }

    /// `ᴬU_Bᵀ ᴬV`: this velocity of `{A}` seen at `{B}` (`ᴬR_B = rot`, `ᴬr_AB = r`).
    pub fn to_child(&self, rot: &Matrix3<S>, r: &Vector3<S>) -> Self {
        Motion { lin: rot.tr_mul(&(self.lin + self.ang.cross(r))), ang: rot.tr_mul(&self.ang) }
    }

    /// The six components, linear first.
    pub fn to_array(&self) -> [S; 6] {
        [self.lin.x, self.lin.y, self.lin.z, self.ang.x, self.ang.y, self.ang.z]
    }
}

impl<S: Scalar> Force<S> {
    /// The zero force.
    pub fn zero() -> Self {
        Force { lin: Vector3::zeros(), ang: Vector3::zeros() }
    }

    /// From six components, force first.
    pub fn from_array(a: [S; 6]) -> Self {
        Force { lin: Vector3::new(a[0], a[1], a[2]), ang: Vector3::new(a[3], a[4], a[5]) }
    }

    /// `ᴬU_B ᴮF`: this force at `{B}` seen at `{A}` (`ᴬR_B = rot`, `ᴬr_AB = r`).
    pub fn to_parent(&self, rot: &Matrix3<S>, r: &Vector3<S>) -> Self {
        let lin = rot * self.lin;
        Force { lin, ang: r.cross(&lin) + rot * self.ang }
    }

    /// The six components, force first.
    pub fn to_array(&self) -> [S; 6] {
        [self.lin.x, self.lin.y, self.lin.z, self.ang.x, self.ang.y, self.ang.z]
    }
}

impl<S: Scalar> std::ops::Add for Force<S> {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Force { lin: self.lin + o.lin, ang: self.ang + o.ang }
    }
}

impl<S: Scalar> std::ops::Sub for Force<S> {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Force { lin: self.lin - o.lin, ang: self.ang - o.ang }
    }
}

/// `Rz(q)` from its cosine and sine.
pub fn rot_z<S: Scalar>(c: S, s: S) -> Matrix3<S> {
    let (o, z) = (S::one(), S::zero());
    Matrix3::new(c, -s, z, s, c, z, z, z, o)
}
