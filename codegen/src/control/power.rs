//! Virtual power flows `p_A = (ᴬV_r − ᴬV)ᵀ(ᴬF_r − ᴬF)` at every frame (vdc-control.md §2.4): the
//! quantity VDC's stability argument rests on.
//!
//! `V_r`, `V` and `F_r` are the last tick's (the required velocities, the measured ones and the
//! required force recursion on `F*_r`); `F` is the model's own force recursion at the measured
//! motion, `(θ, θ̇)` of the tick and `θ̈` from the caller (a simulator knows it; a controller on
//! a machine does not, which is why this is a separate, optional output). Along the chain the
//! flows telescope: with `ΔV = V_r − V`, `ΔF = F_r − F` and `ᴮV = ᴬU_Bᵀ ᴬV + e q̇` the frame
//! relation `ᴬF = ᴬF* + Σ_B ᴬU_B ᴮF` gives
//! `p_A = ΔV_Aᵀ ΔF*_A + Σ_B (p_B − Δq̇_B e_Bᵀ ΔF_B)`, the child's flow less the power its joint
//! takes (a cylinder's stroke, a drive; zero at a passive pin), plus the loop-closure forces,
//! whose powers cancel between the rod and the link of each triangle.

use super::plan::{ControlPlan, ControlScratch};
use crate::scalar::Scalar;
use crate::spatial::Force;
use crate::vdc::{closure, dynamics, kinematics, Input, Workspace};

/// The model's force recursion at the measured motion, sized once.
#[derive(Debug, Clone)]
pub struct PowerScratch<S: Scalar> {
    /// The model's own recursion at (θ, θ̇, θ̈): `F*`, `F` of every frame.
    pub ws: Workspace<S>,
}

impl<S: Scalar> PowerScratch<S> {
    /// A workspace for `plan`.
    pub fn new(plan: &ControlPlan<S>) -> Self {
        PowerScratch { ws: Workspace::new(&plan.mech) }
    }
}

/// `p_A` of every frame (model order) into `out` after a tick, with `theta_ddot` the measured
/// accelerations (coordinate order).
pub fn power_flows<S: Scalar>(
    plan: &ControlPlan<S>,
    scratch: &ControlScratch<S>,
    power: &mut PowerScratch<S>,
    theta_ddot: &[S],
    out: &mut [S],
) {
    let input =
        Input { theta: &scratch.theta, theta_dot: &scratch.theta_dot, theta_ddot, wrench: Force::zero() };
    let ws = &mut power.ws;
    closure::close_loops(&plan.mech, &input, ws);
    kinematics::forward(&plan.mech, ws);
    dynamics::net_forces(&plan.mech, ws, None);
    dynamics::backward(&plan.mech, Force::zero(), ws);
    for (i, p) in out.iter_mut().enumerate().take(plan.mech.frames.len()) {
        let vr = scratch.required.vel[i];
        let (v, fr, f) = (scratch.ws.vel[i], scratch.ws.force[i], ws.force[i]);
        let mut s = S::zero();
        for k in 0..3 {
            s += (vr.lin[k].re - v.lin[k]) * (fr.lin[k] - f.lin[k]);
        }
        for k in 0..3 {
            s += (vr.ang[k].re - v.ang[k]) * (fr.ang[k] - f.ang[k]);
        }
        *p = s;
    }
}
