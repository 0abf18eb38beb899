//! A body's inertial parameters in the two forms the forces are linear in: the 10 standard
//! (identification) parameters and the 13 VDC parameters of vdc-control.md §5.
//!
//! A leaf: the model file's controller section (initial estimates and bounds per parameter), the
//! regressors of [`crate::vdc::regressor`], the generic evaluator and the emitter all count and
//! order the parameters by this one list.

use nalgebra::{Matrix3, Vector3};

/// Standard inertial parameters per body.
pub const STANDARD_PARAMETERS: usize = 10;

/// Names of the standard parameters, in their order.
pub const STANDARD_PARAMETER_NAMES: [&str; STANDARD_PARAMETERS] =
    ["m", "m_cx", "m_cy", "m_cz", "Ixx", "Ixy", "Iyy", "Ixz", "Iyz", "Izz"];

/// VDC parameters per body (vdc-control.md §5).
pub const VDC_PARAMETERS: usize = 13;

/// The standard parameters of a body from its mass, centre of mass and inertia about the centre
/// of mass (the model file's form).
pub fn standard_parameters(
    mass: f64,
    com: &Vector3<f64>,
    inertia: &Matrix3<f64>,
) -> [f64; STANDARD_PARAMETERS] {
    let io = inertia + (Matrix3::identity() * com.norm_squared() - com * com.transpose()) * mass;
    let h = com * mass;
    [mass, h.x, h.y, h.z, io[(0, 0)], io[(0, 1)], io[(1, 1)], io[(0, 2)], io[(1, 2)], io[(2, 2)]]
}

/// A body's 13 VDC parameters from its mass, centre of mass `r` and inertia `I` about the centre
/// of mass (§5): `[m, m rx, m ry, m rz, m rx², m ry², m rz², m rx ry − Ixy, m rx rz − Ixz,
/// m ry rz − Iyz, Ixx, Iyy, Izz]`.
pub fn vdc_parameters(mass: f64, r: &Vector3<f64>, i: &Matrix3<f64>) -> [f64; VDC_PARAMETERS] {
    let m = mass;
    [
        m,
        m * r.x,
        m * r.y,
        m * r.z,
        m * r.x * r.x,
        m * r.y * r.y,
        m * r.z * r.z,
        m * r.x * r.y - i[(0, 1)],
        m * r.x * r.z - i[(0, 2)],
        m * r.y * r.z - i[(1, 2)],
        i[(0, 0)],
        i[(1, 1)],
        i[(2, 2)],
    ]
}
