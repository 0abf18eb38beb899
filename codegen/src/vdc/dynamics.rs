//! Net forces of the bodies and the force recursion from the end effector to the base.

use super::{Mechanism, Workspace};
use crate::model::four_bar;
use crate::scalar::Scalar;
use crate::spatial::{Force, Motion};
use nalgebra::Vector3;

/// `ᴬF* = M_A d/dt(ᴬV_r) + C_A(ᴬω) ᴬV_r + G_A` (seed eqs. 13–15, 17) for one body.
///
/// Multiplied out on 3-vectors, with `c = ᴬr_AB` the centre of mass, `I` the inertia about it
/// and `g = ᴬR_W ᵂg`:
/// `f = m (v̇_r + ω̇_r × c + ω × v_r + ω × (ω_r × c) + g)`,
/// `n = c × f + I (ω̇_r + ω × ω_r) + ω × (I ω_r)`.
/// Row by row this is eq. 13 times `V̇_r` plus eq. 14 times `V_r` plus eq. 15; with `V_r = V` it
/// is the Newton–Euler equation of the body written at `{A}`.
pub fn net_force<S: Scalar>(
    mass: S,
    com: &Vector3<S>,
    inertia: &nalgebra::Matrix3<S>,
    omega: &Vector3<S>,
    required: &Motion<S>,
    required_dot: &Motion<S>,
    gravity: &Vector3<S>,
) -> Force<S> {
    let (vr, wr) = (&required.lin, &required.ang);
    let (vr_dot, wr_dot) = (&required_dot.lin, &required_dot.ang);
    let lin = (vr_dot + wr_dot.cross(com) + omega.cross(vr) + omega.cross(&wr.cross(com)) + gravity) * mass;
    let ang = com.cross(&lin) + inertia * (wr_dot + omega.cross(wr)) + omega.cross(&(inertia * wr));
    Force { lin, ang }
}

/// Required velocities `V_r` of every frame and their time derivatives (VDC control).
#[derive(Debug, Clone, Copy)]
pub struct Required<'a, S: Scalar> {
    /// `ᴬV_r` per frame.
    pub vel: &'a [Motion<S>],
    /// `d/dt ᴬV_r` per frame.
    pub acc: &'a [Motion<S>],
}

/// Fills `body_net` for every body, with the required velocity `V_r` (and its derivative) of
/// every frame when given, else the measured one.
pub fn net_forces<S: Scalar>(mech: &Mechanism<S>, ws: &mut Workspace<S>, required: Option<Required<'_, S>>) {
    for (k, b) in mech.bodies.iter().enumerate() {
        let f = b.frame;
        let (vr, vr_dot) = match required {
            Some(r) => (r.vel[f], r.acc[f]),
            None => (ws.vel[f], ws.acc[f]),
        };
        ws.body_net[k] = net_force(b.mass, &b.com, &b.inertia, &ws.vel[f].ang, &vr, &vr_dot, &ws.gravity[f]);
    }
}

/// A four-bar's second loop, cut at the output pin `C`: the output link pulls the coupler there
/// with `g = (gx, gy)` in coupler axes, found from the two pins' moment balances about z
/// ([`four_bar::coupler_force`]); `g` is taken off the coupler (and, through its hinge, off the
/// rocker, the frame `rocker`) and put on the output link, so that the rocker's moment the
/// triangle then balances includes the coupler's pull. As with the triangle, every frame outside
/// the loop keeps its tree sum: the pull is internal to the structure.
fn four_bar_pull<S: Scalar>(fb: &super::FourBarData<S>, k: usize, rocker: usize, ws: &mut Workspace<S>) {
    let zero = S::zero();
    let closed = ws.four_bar[k];
    let lc = fb.geometry.coupler_length;
    let (m_coupler, m_output) = (ws.force[fb.coupler_frame].ang.z, ws.force[fb.output_frame].ang.z);
    let [gx, gy] = four_bar::coupler_force(lc, &closed, m_coupler, m_output);
    ws.coupler[k] = [gx, gy];

    // Off the coupler at C = (lc, 0, 0) in its axes, and through its hinge off the rocker.
    let kf = fb.coupler_frame;
    let pull = Force { lin: Vector3::new(gx, gy, zero), ang: Vector3::new(zero, zero, lc * gy) };
    ws.force[kf] = ws.force[kf] - pull;
    let up = pull.to_parent(&ws.rot[kf], &ws.trans[kf]);
    ws.force[rocker] = ws.force[rocker] - up;

    // On the output link at its pin c: g in base axes (rotated by γ), then in the output
    // frame's (by −q).
    let (cg, sg) = (four_bar::gamma_cos(&closed), four_bar::gamma_sin(&closed));
    let (bx, by) = (gx * cg - gy * sg, gx * sg + gy * cg);
    let out = ws.vars[fb.q_output.0];
    let (ox, oy) = (out.cos * bx + out.sin * by, out.cos * by - out.sin * bx);
    let [cx, cy] = fb.geometry.output_pin;
    let on_output =
        Force { lin: Vector3::new(ox, oy, zero), ang: Vector3::new(zero, zero, cx * oy - cy * ox) };
    let jf = fb.output_frame;
    ws.force[jf] = ws.force[jf] + on_output;
}

/// The force recursion: `ᴬF = ᴬF* + Σ_children ᴬU_C ᶜF` from the end effector (where the
/// wrench enters, as `ᴾ³²F = ᴾ³²F* + ᴾ³²U_D22 ᴰ²²F` in the seed) down to the base, then the
/// cylinder forces.
///
/// Every cylinder triangle is a closed loop; its three pins carry no moment about their z
/// axes. The tree sum above treats link, cylinder and rod as if each hung from its parent
/// alone, which is exact for every frame outside the triangle (the force between rod and link
/// is internal there and cancels). Inside, the rod pushes the link at the tip with an in-plane
/// force `(fx, fy)` in rod axes, found from two moment balances about z:
/// - cylinder + rod about the pivot: `M_cyl + d·fy = 0`, `M_cyl = z_τᵀ ᴮ³F*_tree`;
/// - the link about its joint: `M_link = Li1 (−sin qi2·fx + cos qi2·fy)`, `M_link = z_τᵀ ᴮ¹F_tree`;
///
/// and the cylinder force is the rod's axial balance, `f_c = x_fᵀ ᴮ⁴F = x_fᵀ ᴮ⁴F* + fx`. This is
/// the seed's closed form for `f_c1`, `f_c2` (its last display), derived again from the two
/// balances; out-of-plane loads go through the link joint. For a prismatic segment
/// `f_c = x_fᵀ ᴮ⁵F`.
pub fn backward<S: Scalar>(mech: &Mechanism<S>, wrench: Force<S>, ws: &mut Workspace<S>) {
    for f in ws.force.iter_mut() {
        *f = Force::zero();
    }
    for (k, b) in mech.bodies.iter().enumerate() {
        ws.force[b.frame] = ws.force[b.frame] + ws.body_net[k];
    }
    ws.force[mech.end_effector] = ws.force[mech.end_effector] + wrench;
    for i in (0..mech.frames.len()).rev() {
        if let Some(p) = mech.frames[i].parent {
            let up = ws.force[i].to_parent(&ws.rot[i], &ws.trans[i]);
            ws.force[p] = ws.force[p] + up;
        }
    }

    let zero = S::zero();
    for (k, t) in mech.triangles.iter().enumerate() {
        if let Some(fb) = &t.four_bar {
            four_bar_pull(fb, k, t.joint, ws);
        }
        let tip = ws.vars[t.q_tip.0];
        let d = ws.length[t.cylinder];
        let m_cyl = ws.force[t.cylinder_frame].ang.z;
        let m_link = ws.force[t.joint].ang.z;
        let fy = -m_cyl / d;
        let fx = (t.joint_to_tip * tip.cos * fy - m_link) / (t.joint_to_tip * tip.sin);
        ws.balance[k] = super::Balance { m_cyl, m_link, fx, fy };

        // The rod's push on the link, in rod axes at the tip, taken to the rod frame Bi4 …
        let lc = t.dead_length - mech.frames[t.rod_frame].translation.x;
        let push = Force { lin: Vector3::new(fx, fy, zero), ang: Vector3::new(zero, zero, lc * fy) };
        ws.force[t.rod_frame] = ws.force[t.rod_frame] + push;
        let up = push.to_parent(&ws.rot[t.rod_frame], &ws.trans[t.rod_frame]);
        ws.force[t.cylinder_frame] = ws.force[t.cylinder_frame] + up;

        // … and, in link axes (Rz(qi2)ᵀ), taken off the link at Tci and at Bi1.
        let on_link = Force {
            lin: Vector3::new(tip.cos * fx + tip.sin * fy, tip.cos * fy - tip.sin * fx, zero),
            ang: Vector3::zeros(),
        };
        ws.force[t.tip] = ws.force[t.tip] - on_link;
        let up = on_link.to_parent(&ws.rot[t.tip], &ws.trans[t.tip]);
        ws.force[t.joint] = ws.force[t.joint] - up;

        ws.actuator[t.cylinder] = ws.force[t.rod_frame].lin.x;
    }
    for p in &mech.slides {
        ws.actuator[p.cylinder] = ws.force[p.rod_frame].lin.x;
    }
    // A drive's torque is the moment about its axis that the parent side must exert.
    for (k, d) in mech.drives.iter().enumerate() {
        ws.torque[k] = ws.force[d.frame].ang.z;
    }
}
