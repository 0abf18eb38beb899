//! Regressors: the net forces, and through the force recursion the actuator outputs, written as
//! linear functions of the inertial parameters.
//!
//! - **Identification** (10 standard parameters per body): `a = Y(θ, θ̇, θ̈) π + a_wrench`,
//!   `π_b = [m, m cx, m cy, m cz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz]` with `c` the centre of mass and
//!   `I` the inertia *about the body frame's origin* in the frame's axes,
//!   `I = I_c + m (|c|² 1 − c cᵀ)` (parallel axes). With `β = v̇ + ω × v + g` (the frame
//!   origin's acceleration plus the seed's `ᴬR_W ᵂg`, eq. 15) the net force of eqs. 13–15 is
//!   `f = m β + ω̇ × (m c) + ω × (ω × m c)`, `n = m c × β + I ω̇ + ω × (I ω)`: linear in `π_b`.
//!   The force recursion is linear in the net forces and the wrench, so column `k` of body `b`
//!   is [`super::dynamics::backward`] run with that body's unit-parameter net force alone.
//! - **VDC** (13 parameters per body, `docs/vdc-control.md` §5): the per-body
//!   `Y_A θ_A = M_A V̇_r + C_A(ω) V_r + G_A` that the adaptive controller updates, written column
//!   by column as published.

use super::{dynamics, Mechanism, Workspace};
use crate::inertial::{STANDARD_PARAMETERS, VDC_PARAMETERS};
use crate::scalar::Scalar;
use crate::spatial::{Force, Motion};
use nalgebra::{DMatrix, Vector3};

/// The symmetric unit matrices of the inertia parameters, in [`STANDARD_PARAMETER_NAMES`] order.
const INERTIA_BASIS: [[(usize, usize); 2]; 6] = [
    [(0, 0), (0, 0)],
    [(0, 1), (1, 0)],
    [(1, 1), (1, 1)],
    [(0, 2), (2, 0)],
    [(1, 2), (2, 1)],
    [(2, 2), (2, 2)],
];

/// The net force of a body frame moving with `vel`, `acc` under `gravity` (`ᴬR_W ᵂg`) for each
/// unit standard parameter: column `k` times `π_k`, summed, is eqs. 13–15's `ᴬF*`.
pub fn body_columns<S: Scalar>(
    vel: &Motion<S>,
    acc: &Motion<S>,
    gravity: &Vector3<S>,
) -> [Force<S>; STANDARD_PARAMETERS] {
    let (w, wd) = (&vel.ang, &acc.ang);
    let beta = acc.lin + w.cross(&vel.lin) + gravity;
    let zero = Vector3::zeros();
    let unit = |k: usize| Vector3::from_fn(|i, _| if i == k { S::one() } else { S::zero() });
    let mut out = [Force::zero(); STANDARD_PARAMETERS];
    out[0] = Force { lin: beta, ang: zero };
    for k in 0..3 {
        let e = unit(k);
        out[1 + k] = Force { lin: wd.cross(&e) + w.cross(&w.cross(&e)), ang: e.cross(&beta) };
    }
    for (p, pairs) in INERTIA_BASIS.iter().enumerate() {
        // P u for the symmetric unit matrix P with ones at `pairs`.
        let apply = |u: &Vector3<S>| {
            let mut r = Vector3::zeros();
            let [(i, j), (k, l)] = *pairs;
            r[i] += u[j];
            if (i, j) != (k, l) {
                r[k] += u[l];
            }
            r
        };
        out[4 + p] = Force { lin: zero, ang: apply(wd) + w.cross(&apply(w)) };
    }
    out
}

/// Fills the identification regressor `y` (`[actuators × 10·bodies]`, actuators: cylinders then
/// drives; bodies in model order) and `wrench_part` (the outputs of a massless mechanism under
/// the wrench) from a workspace holding a complete evaluation. The workspace's forces are
/// recomputed by the backward pass on the way and left as they were found.
pub fn regressor<S: Scalar>(
    mech: &Mechanism<S>,
    wrench: Force<S>,
    ws: &mut Workspace<S>,
    y: &mut DMatrix<S>,
    wrench_part: &mut [S],
) {
    let nc = mech.cylinder_count;
    let read = |ws: &Workspace<S>, i: usize| if i < nc { ws.actuator[i] } else { ws.torque[i - nc] };
    let na = nc + mech.drives.len();
    for f in ws.body_net.iter_mut() {
        *f = Force::zero();
    }
    dynamics::backward(mech, wrench, ws);
    for (i, w) in wrench_part.iter_mut().enumerate().take(na) {
        *w = read(ws, i);
    }
    for (b, body) in mech.bodies.iter().enumerate() {
        let f = body.frame;
        let cols = body_columns(&ws.vel[f], &ws.acc[f], &ws.gravity[f]);
        for (k, col) in cols.iter().enumerate() {
            ws.body_net[b] = *col;
            dynamics::backward(mech, Force::zero(), ws);
            for i in 0..na {
                y[(i, STANDARD_PARAMETERS * b + k)] = read(ws, i);
            }
        }
        ws.body_net[b] = Force::zero();
    }
    dynamics::net_forces(mech, ws, None);
    dynamics::backward(mech, wrench, ws);
}

/// The VDC regressor `Y_A` of one body (§5), column by column: with `θ_A` of
/// [`crate::inertial::vdc_parameters`], `Σ_k Y_A[k] θ_A[k] = M_A V̇_r + C_A(ω) V_r + G_A`, i.e. the
/// [`dynamics::net_force`] with required velocity `required`, its derivative `required_dot`,
/// the measured angular velocity `omega` and `gravity = ᴬR_W ᵂg`.
pub fn vdc_columns<S: Scalar>(
    omega: &Vector3<S>,
    required: &Motion<S>,
    required_dot: &Motion<S>,
    gravity: &Vector3<S>,
) -> [Force<S>; VDC_PARAMETERS] {
    let (wx, wy, wz) = (omega.x, omega.y, omega.z);
    let (wxr, wyr, wzr) = (required.ang.x, required.ang.y, required.ang.z);
    let (ax, ay, az) = (required_dot.ang.x, required_dot.ang.y, required_dot.ang.z);
    let b = required_dot.lin + omega.cross(&required.lin) + gravity;
    let z = S::zero();
    let v = Vector3::new;
    let col = |f: Vector3<S>, m: Vector3<S>| Force { lin: f, ang: m };
    let none = Vector3::zeros;
    [
        col(b, none()),
        col(v(-(wy * wyr + wz * wzr), wx * wyr + az, wx * wzr - ay), v(z, -b.z, b.y)),
        col(v(wxr * wy - az, -(wx * wxr + wz * wzr), wy * wzr + ax), v(b.z, z, -b.x)),
        col(v(wxr * wz + ay, wyr * wz - ax, -(wx * wxr + wy * wyr)), v(-b.y, b.x, z)),
        col(none(), v(z, ay - wx * wzr, wx * wyr + az)),
        col(none(), v(wy * wzr + ax, z, az - wxr * wy)),
        col(none(), v(ax - wyr * wz, wxr * wz + ay, z)),
        col(none(), v(wx * wzr - ay, -(wy * wzr + ax), wy * wyr - wx * wxr)),
        col(none(), v(-(wx * wyr + az), wx * wxr - wz * wzr, wyr * wz - ax)),
        col(none(), v(wz * wzr - wy * wyr, wxr * wy - az, -(wxr * wz + ay))),
        col(none(), v(wy * wzr - wyr * wz + ax, wxr * wz, -wxr * wy)),
        col(none(), v(-wyr * wz, wxr * wz - wx * wzr + ay, wx * wyr)),
        col(none(), v(wy * wzr, -wx * wzr, wx * wyr - wxr * wy + az)),
    ]
}

/// Every body's [`vdc_columns`] at the measured motion (`V_r = V`, the recursion's workspace),
/// into `out` (one per body, model order): `Σ_k Y_A[k] θ_A[k]` is then the body's net force
/// `ᴬF*`.
pub fn vdc_body_regressors<S: Scalar>(
    mech: &Mechanism<S>,
    ws: &Workspace<S>,
    out: &mut [[Force<S>; VDC_PARAMETERS]],
) {
    for (b, o) in mech.bodies.iter().zip(out.iter_mut()) {
        let f = b.frame;
        *o = vdc_columns(&ws.vel[f].ang, &ws.vel[f], &ws.acc[f], &ws.gravity[f]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::inertial::{standard_parameters, vdc_parameters};
    use crate::rng::Rng;
    use nalgebra::Matrix3;

    /// The tests' one seeded generator (the LCG of the hydraulics tests), uniform in ±1.
    fn rnd(seed: &mut Rng) -> f64 {
        seed.range(-1.0, 1.0)
    }
    fn v3(seed: &mut Rng) -> Vector3<f64> {
        Vector3::new(rnd(seed), rnd(seed), rnd(seed))
    }
    fn body(seed: &mut Rng) -> (f64, Vector3<f64>, Matrix3<f64>) {
        let a = Matrix3::from_fn(|_, _| rnd(seed));
        (2.0 + rnd(seed), v3(seed), a * a.transpose() + Matrix3::identity())
    }
    fn combine(cols: &[Force<f64>], p: &[f64]) -> Force<f64> {
        cols.iter().zip(p).fold(Force::zero(), |acc, (c, &k)| acc + Force { lin: c.lin * k, ang: c.ang * k })
    }
    fn err(a: &Force<f64>, b: &Force<f64>) -> f64 {
        let d = (a.lin - b.lin).norm() + (a.ang - b.ang).norm();
        d / (b.lin.norm() + b.ang.norm())
    }

    /// Y π against the net force of eqs. 13–15 on random bodies and motions (V_r = V): the
    /// two share no code (the net force works about the centre of mass).
    #[test]
    fn standard_columns_give_the_net_force() {
        let mut s = Rng::new(7);
        let mut worst: f64 = 0.0;
        for _ in 0..200 {
            let (m, c, i) = body(&mut s);
            let vel = Motion { lin: v3(&mut s), ang: v3(&mut s) };
            let acc = Motion { lin: v3(&mut s), ang: v3(&mut s) };
            let g = v3(&mut s) * 10.0;
            let want = dynamics::net_force(m, &c, &i, &vel.ang, &vel, &acc, &g);
            let got = combine(&body_columns(&vel, &acc, &g), &standard_parameters(m, &c, &i));
            worst = worst.max(err(&got, &want));
            // Negative control: the inertia about the centre of mass instead of the origin.
            let mut wrong = standard_parameters(m, &c, &i);
            wrong[4] = i[(0, 0)];
            assert!(err(&combine(&body_columns(&vel, &acc, &g), &wrong), &want) > 1e-6);
        }
        assert!(worst < 1e-14, "worst {worst:e}");
    }

    /// §5's identity `Y_A θ_A = M V̇_r + C(ω) V_r + G` with ω ≠ ω_r.
    #[test]
    fn vdc_columns_give_the_required_net_force() {
        let mut s = Rng::new(11);
        let mut worst: f64 = 0.0;
        for _ in 0..200 {
            let (m, c, i) = body(&mut s);
            let w = v3(&mut s);
            let vr = Motion { lin: v3(&mut s), ang: v3(&mut s) };
            let ar = Motion { lin: v3(&mut s), ang: v3(&mut s) };
            let g = v3(&mut s) * 10.0;
            let want = dynamics::net_force(m, &c, &i, &w, &vr, &ar, &g);
            let got = combine(&vdc_columns(&w, &vr, &ar, &g), &vdc_parameters(m, &c, &i));
            worst = worst.max(err(&got, &want));
            let mut wrong = vdc_parameters(m, &c, &i);
            wrong[7] += 1e-3;
            assert!(err(&combine(&vdc_columns(&w, &vr, &ar, &g), &wrong), &want) > 1e-7);
        }
        assert!(worst < 1e-14, "worst {worst:e}");
    }
}
