//! Required coordinate rates θ̇_r and their time derivatives θ̈_r (vdc-control.md §2.2), the
//! required accelerations dV_r/dt (§2.3, §2.4) and the required net forces with the body
//! adaptation (§2.4).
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

use super::layout::Mode;
use super::step::{array, filter_state, ControlPlan, ControlScratch, StepInput, StepOutput};
use super::{adapt, filter};
use crate::dual::Dual;
use crate::inertial::VDC_PARAMETERS;
use crate::scalar::Scalar;
use crate::spatial::{Force, Motion};
use crate::vdc::derivatives::cholesky_solve;
use crate::vdc::regressor::vdc_columns;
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

/// θ̇_r and θ̈_r of the mode (§2.2) into the scratch.
pub(crate) fn required_rates<S: Scalar>(
    plan: &ControlPlan<S>,
    scratch: &mut ControlScratch<S>,
    input: &StepInput<'_, S>,
) {
    let (ix, n) = (&plan.index, plan.layout.coordinates);
    let (cfg, r) = (input.config, input.reference);
    match plan.layout.mode {
        Mode::Joint => joint(
            &cfg[ix.joint_gain..][..n],
            &scratch.theta,
            &scratch.theta_dot,
            &r[ix.r_theta..][..n],
            &r[ix.r_theta_dot..][..n],
            &r[ix.r_theta_ddot..][..n],
            &mut scratch.theta_r,
            &mut scratch.theta_r_dot,
        ),
        Mode::Cartesian => {
            let target = CartesianTarget {
                position: array(r, ix.r_position),
                velocity: array(r, ix.r_velocity),
                acceleration: array(r, ix.r_acceleration),
                gain: array(cfg, ix.cartesian_gain),
                axes: array(cfg, ix.cartesian_axes),
                damping: cfg[ix.cartesian_damping],
            };
            jacobian(&plan.dual, &mut scratch.cartesian, &scratch.theta, &scratch.theta_dot);
            let p = scratch.ws.world_pos[plan.mech.end_effector];
            cartesian(
                &mut scratch.cartesian,
                &target,
                &p,
                &scratch.theta_dot,
                &mut scratch.theta_r,
                &mut scratch.theta_r_dot,
            );
        }
    }
}

/// `dV_r/dt` of body `k`, whose frame's required velocity is `v` (value `V_r`, tangent the
/// analytic derivative): the tangent (Analytic), or the published
/// `LPF[(V_r[k] − V_r[k−2])/(2T)]` (Difference, §2.4), its history and filter in `state`.
fn required_acceleration<S: Scalar>(
    plan: &ControlPlan<S>,
    k: usize,
    v: &Motion<Dual<S>>,
    input: &StepInput<'_, S>,
    state: &mut [S],
) -> Motion<S> {
    let tangent = Motion { lin: v.lin.map(|x| x.eps), ang: v.ang.map(|x| x.eps) };
    if !plan.layout.difference {
        return tangent;
    }
    let (ix, cfg, st) = (&plan.index, input.config, input.state);
    let started = st[ix.started];
    let two_t = cfg[ix.sample_time] + cfg[ix.sample_time];
    let coef: [S; 5] = array(cfg, ix.acceleration_filter);
    let value = [v.lin.x.re, v.lin.y.re, v.lin.z.re, v.ang.x.re, v.ang.y.re, v.ang.z.re];
    let mut acc = [S::zero(); 6];
    for (i, &x) in value.iter().enumerate() {
        let h = ix.velocity_history + 2 * (6 * k + i);
        let (back1, back2) = (S::select(started, st[h], x), S::select(started, st[h + 1], x));
        state[h] = x;
        state[h + 1] = back1;
        let d = (x - back2) / two_t;
        let f = ix.acceleration_state + 4 * (6 * k + i);
        let mut fs = filter_state(started, st, f, d);
        acc[i] = filter::step(&coef, &mut fs, d);
        state[f..][..4].copy_from_slice(&fs);
    }
    Motion { lin: Vector3::new(acc[0], acc[1], acc[2]), ang: Vector3::new(acc[3], acc[4], acc[5]) }
}

/// Per body (§2.4): dV_r/dt into `scratch.body_acc`, `Y_A`, `s = Y_Aᵀ(V_r − V)`, θ̂ by the clamped trapezoid (rate × adapt; θ̂[k]
/// uses s[k], as published), `F*_r = Y_A θ̂ + K_A(V_r − V)` into `scratch.ws.body_net`.
pub(crate) fn bodies<S: Scalar>(
    plan: &ControlPlan<S>,
    scratch: &mut ControlScratch<S>,
    input: &StepInput<'_, S>,
    output: &mut StepOutput<'_, S>,
) {
    let ix = &plan.index;
    let (cfg, st) = (input.config, input.state);
    let started = st[ix.started];
    let half_t = cfg[ix.sample_time] * S::lit(0.5);
    let adapt_on = cfg[ix.adapt];
    const P: usize = VDC_PARAMETERS;
    for (k, b) in plan.mech.bodies.iter().enumerate() {
        let f = b.frame;
        let dv = scratch.required.vel[f];
        scratch.body_acc[k] = required_acceleration(plan, k, &dv, input, output.state);
        let vr = Motion { lin: dv.lin.map(|x| x.re), ang: dv.ang.map(|x| x.re) };
        let v = scratch.ws.vel[f];
        let cols = vdc_columns(&v.ang, &vr, &scratch.body_acc[k], &scratch.ws.gravity[f]);
        let e = Motion { lin: vr.lin - v.lin, ang: vr.ang - v.ang }.to_array();
        let gain: [S; 6] = array(cfg, ix.body_gain + 6 * k);
        let mut net = [S::zero(); 6];
        for (i, col) in cols.iter().enumerate() {
            let y = col.to_array();
            let mut s = S::zero();
            for r in 0..6 {
                s += y[r] * e[r];
            }
            let at = P * k + i;
            let previous = S::select(started, st[ix.body_estimate + at], cfg[ix.body_initial + at]);
            let previous_signal = S::select(started, st[ix.body_signal + at], S::zero());
            let estimate = adapt::update(
                previous,
                s,
                previous_signal,
                cfg[ix.body_rate + at] * adapt_on,
                half_t,
                cfg[ix.body_lower + at],
                cfg[ix.body_upper + at],
            );
            output.state[ix.body_estimate + at] = estimate;
            output.state[ix.body_signal + at] = s;
            for r in 0..6 {
                net[r] += y[r] * estimate;
            }
        }
        for r in 0..6 {
            net[r] += gain[r] * e[r];
        }
        scratch.ws.body_net[k] = Force::from_array(net);
    }
}
