//! The mass matrix, bias and actuator Jacobian of the independent world formulation
//! ([`super::world`]): nothing of the library's recursion, derivatives or regressor.
//!
//! * `M_ij = Σ_b m_b v_bⁱ·v_bʲ + ω_bⁱ·(I_b,w ω_bʲ)` with `v_bʲ`, `ω_bʲ` the partial velocities
//!   of body `b` (centre of mass, world axes) for a unit rate of coordinate `j`: the kinetic
//!   energy is `½ θ̇ᵀ M θ̇`.
//! * `h = Q(θ, θ̇, θ̈ = 0, wrench)`: the generalized forces by virtual power at rest in θ̈.
//! * `J[c][j] = ∂(stroke or drive angle of actuator c)/∂θ_j`, read off the same partial jets.

use super::world::{self, solve_state, Actuator};
use vdcgen_codegen::model::Model;

/// The world formulation's `M(θ)`, row-major `n × n`.
pub fn mass_matrix(model: &Model, theta: &[f64]) -> Result<Vec<Vec<f64>>, String> {
    let n = theta.len();
    let partials = (0..n)
        .map(|j| {
            let mut unit = vec![0.0; n];
            unit[j] = 1.0;
            let c = solve_state(model, theta, &unit, &vec![0.0; n])?;
            Ok((0..model.bodies.len()).map(|b| c.body_motion(model, b)).collect::<Vec<_>>())
        })
        .collect::<Result<Vec<_>, String>>()?;
    let mut m = vec![vec![0.0; n]; n];
    for i in 0..n {
        for j in 0..n {
            m[i][j] = (0..model.bodies.len())
                .map(|b| {
                    let (a, c) = (&partials[i][b], &partials[j][b]);
                    model.bodies[b].mass * a.vel.dot(&c.vel) + a.omega.dot(&(a.inertia * c.omega))
                })
                .sum();
        }
    }
    Ok(m)
}

/// The world formulation's `h(θ, θ̇, wrench)`.
pub fn bias(model: &Model, theta: &[f64], theta_dot: &[f64], wrench: &[f64; 6]) -> Result<Vec<f64>, String> {
    let zeros = vec![0.0; theta.len()];
    Ok(world::virtual_power_forces(model, theta, theta_dot, &zeros, wrench)?.generalized)
}

/// The world formulation's actuator Jacobian, `[actuators][coordinates]`, actuators as the
/// library orders them (cylinders in model order, then drives).
pub fn actuator_jacobian(model: &Model, theta: &[f64]) -> Result<Vec<Vec<f64>>, String> {
    let n = theta.len();
    let na = model.cylinders.len() + model.drives.len();
    let mut jac = vec![vec![0.0; n]; na];
    for j in 0..n {
        let mut unit = vec![0.0; n];
        unit[j] = 1.0;
        let c = solve_state(model, theta, &unit, &vec![0.0; n])?;
        for (i, row) in jac.iter_mut().enumerate() {
            let a = if i < model.cylinders.len() {
                Actuator::Cylinder(i)
            } else {
                Actuator::Drive(i - model.cylinders.len())
            };
            row[j] = c.actuator_displacement(model, a).d;
        }
    }
    Ok(jac)
}
