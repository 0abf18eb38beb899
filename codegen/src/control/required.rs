//! Required coordinate rates θ̇_r and their time derivatives θ̈_r (vdc-control.md §2.2).
//!
//! - Joint mode: `θ̇_r = θ̇_d + λ(θ_d − θ)`, `θ̈_r = θ̈_d + λ(θ̇_d − θ̇)`.
//! - Cartesian mode, for the end-effector origin `p` in world axes: `u = ẋ_d + Λ(x_d − p)` on
//!   the controlled axes, `θ̇_r = Jᵀ(JJᵀ + μ²I)⁻¹u` (damped least squares; `μ = 0` is the
//!   pseudo-inverse of the published controller), `J` the 3×n Jacobian of `p`. Everything is
//!   computed on [`Dual`] numbers whose tangent is the time derivative along the measured motion
//!   (θ's tangent θ̇): `J`'s tangent is `J̇`, `u`'s is `u̇ = ẍ_d + Λ(ẋ_d − J θ̇)`, and the tangent
//!   of `θ̇_r` is θ̈_r, exactly (no second formula to keep in step).
//!
//! An uncontrolled axis is masked rather than dropped (its row of `J` and its `u` times 0, its
//! diagonal of `JJᵀ + μ²I` plus 1): the system is then block-diagonal with the controlled block
//! exactly the dropped-row one and a zero solution on the masked axes, so the axes can be a
//! runtime input of the generated code.

use crate::dual::Dual;
use crate::scalar::Scalar;
use crate::spatial::Force;
use crate::vdc::derivatives::cholesky_solve;
use crate::vdc::{closure, kinematics, Input, Mechanism, Workspace};
use nalgebra::{DMatrix, Vector3};

/// Joint mode, per coordinate `k`: `rate[k] = θ̇_d + λ(θ_d − θ)`, `acc[k] = θ̈_d + λ(θ̇_d − θ̇)`.
#[allow(clippy::too_many_arguments)]
pub fn joint<S: Scalar>(
    gain: &[S],
    theta: &[S],
    theta_dot: &[S],
    desired: &[S],
    desired_dot: &[S],
    desired_ddot: &[S],
    rate: &mut [S],
    acc: &mut [S],
) {
    for k in 0..rate.len() {
        rate[k] = desired_dot[k] + gain[k] * (desired[k] - theta[k]);
        acc[k] = desired_ddot[k] + gain[k] * (desired_dot[k] - theta_dot[k]);
    }
}

/// The Cartesian mode's Dual workspaces, sized once.
#[derive(Debug, Clone)]
pub struct CartesianScratch<S: Scalar> {
    /// The kinematics of the Jacobian passes.
    pub ws: Workspace<Dual<S>>,
    theta: Vec<Dual<S>>,
    unit: Vec<Dual<S>>,
    zeros: Vec<Dual<S>>,
    /// `J` by columns, world axes: value `J`, tangent `J̇`.
    pub jacobian: Vec<Vector3<Dual<S>>>,
    masked: Vec<Vector3<Dual<S>>>,
    gram: DMatrix<Dual<S>>,
}

impl<S: Scalar> CartesianScratch<S> {
    /// Workspaces for `mech`.
    pub fn new(mech: &Mechanism<Dual<S>>) -> Self {
        let n = mech.coordinate_count;
        let z = vec![Dual::constant(S::zero()); n];
        CartesianScratch {
            ws: Workspace::new(mech),
            theta: z.clone(),
            unit: z.clone(),
            zeros: z,
            jacobian: vec![Vector3::zeros(); n],
            masked: vec![Vector3::zeros(); n],
            gram: DMatrix::from_element(3, 3, Dual::constant(S::zero())),
        }
    }
}

/// Fills `cs.jacobian`: column `j` is the world velocity of the end-effector origin for a unit
/// θ̇_j at θ (`ᵂR_E ᴱv`), its tangent the time derivative along θ̇ (one kinematics pass each).
pub fn jacobian<S: Scalar>(
    mech: &Mechanism<Dual<S>>,
    cs: &mut CartesianScratch<S>,
    theta: &[S],
    theta_dot: &[S],
) {
    let n = theta.len();
    for k in 0..n {
        cs.theta[k] = Dual::new(theta[k], theta_dot[k]);
    }
    let e = mech.end_effector;
    for j in 0..n {
        for k in 0..n {
            cs.unit[k] = Dual::constant(if k == j { S::one() } else { S::zero() });
        }
        let input =
            Input { theta: &cs.theta, theta_dot: &cs.unit, theta_ddot: &cs.zeros, wrench: Force::zero() };
        closure::close_loops(mech, &input, &mut cs.ws);
        kinematics::forward(mech, &mut cs.ws);
        cs.jacobian[j] = cs.ws.world_rot[e] * cs.ws.vel[e].lin;
    }
}

/// The Cartesian reference and gains of one tick (world axes).
#[derive(Debug, Clone, Copy)]
pub struct CartesianTarget<S: Scalar> {
    /// Desired position x_d, m.
    pub position: [S; 3],
    /// Desired velocity ẋ_d, m/s.
    pub velocity: [S; 3],
    /// Desired acceleration ẍ_d, m/s².
    pub acceleration: [S; 3],
    /// Λ per axis, 1/s.
    pub gain: [S; 3],
    /// 1 for a controlled axis, 0 for a free one.
    pub axes: [S; 3],
    /// DLS damping μ, m.
    pub damping: S,
}

/// Cartesian mode: θ̇_r into `rate`, θ̈_r into `acc`, from `cs.jacobian` ([`jacobian`] has run),
/// the end-effector position `p` and the measured θ̇.
pub fn cartesian<S: Scalar>(
    cs: &mut CartesianScratch<S>,
    target: &CartesianTarget<S>,
    p: &Vector3<S>,
    theta_dot: &[S],
    rate: &mut [S],
    acc: &mut [S],
) {
    let n = theta_dot.len();
    // ṗ = J θ̇, summed from zero in coordinate order.
    let mut p_dot = [S::zero(); 3];
    for (j, col) in cs.jacobian.iter().enumerate() {
        for (i, pd) in p_dot.iter_mut().enumerate() {
            *pd += col[i].re * theta_dot[j];
        }
    }
    // u (value) and u̇ (tangent), masked.
    let mut u = [Dual::constant(S::zero()); 3];
    for i in 0..3 {
        let t = target;
        let value = t.velocity[i] + t.gain[i] * (t.position[i] - p[i]);
        let tangent = t.acceleration[i] + t.gain[i] * (t.velocity[i] - p_dot[i]);
        u[i] = Dual::new(value * t.axes[i], tangent * t.axes[i]);
    }
    for (m, col) in cs.masked.iter_mut().zip(&cs.jacobian) {
        for i in 0..3 {
            m[i] = col[i] * Dual::constant(target.axes[i]);
        }
    }
    // JJᵀ + μ²I (+ 1 on the masked diagonals).
    let mu2 = Dual::constant(target.damping * target.damping);
    for r in 0..3 {
        for c in 0..3 {
            let mut s = Dual::constant(S::zero());
            for col in &cs.masked {
                s += col[r] * col[c];
            }
            if r == c {
                s += mu2 + Dual::constant(S::one() - target.axes[r]);
            }
            cs.gram[(r, c)] = s;
        }
    }
    cholesky_solve(&mut cs.gram, &mut u);
    for j in 0..n {
        let col = &cs.masked[j];
        let mut s = Dual::constant(S::zero());
        for (i, y) in u.iter().enumerate() {
            s += col[i] * *y;
        }
        rate[j] = s.re;
        acc[j] = s.eps;
    }
}
