//! The virtual power flows `p_A = (V_r − V)ᵀ(F_r − F)` telescope along the chain.

use super::common::all_models;
use super::required::frozen;
use super::{joint_reference, measurement, states};
use vdcgen::sampling::Rng;
use vdcgen_codegen::control::layout::Mode;
use vdcgen_codegen::control::power::{power_flows, PowerScratch};
use vdcgen_codegen::model::Joint;
use vdcgen_codegen::spatial::Force;

fn dot(a: &[f64; 6], b: &[f64; 6]) -> f64 {
    (0..6).map(|i| a[i] * b[i]).sum()
}

/// With `ΔV = V_r − V`, `ΔF = F_r − F` (`F` the model's recursion at a random θ̈), at every
/// frame `A`: `p_A = ΔV_Aᵀ ΔF*_A + Σ_children B (p_B − Δq̇_B e_Bᵀ ΔF_B) + ΔV_Aᵀ E_A`, where
/// `E_A` (the residual of `ΔF_A = ΔF*_A + Σ_B ᴬU_B ΔF_B`) is the loop-closure force, non-zero
/// only at triangle tips and rod frames, and whose powers cancel per triangle. Summed, the
/// bodies' virtual power equals the actuators': `Σ_A ΔV_Aᵀ ΔF*_A = Σ Δẋ Δf_c + Σ Δq̇ Δτ`.
/// Measured worst (relative to the rounding scale `|ΔV|(|F_r| + |F|)`): telescoping 3.3e-16,
/// closure 2.7e-16, balance 3.1e-16. Negative control: without the joint terms the telescoping fails.
#[test]
fn power_flows_telescope() {
    const TOL: f64 = 1e-14;
    let (mut worst_t, mut worst_c, mut worst_b, mut neg) = (0.0f64, 0.0f64, 0.0f64, f64::MAX);
    for named in all_models() {
        let model = &named.model;
        let mut c = frozen(model, Mode::Joint, "", &[]);
        let l = c.layout().clone();
        let mut ps = PowerScratch::new(c.plan());
        let mut rng = Rng::new(77);
        let mut model_neg = 0.0f64;
        for s in states(model, 14).iter().take(40) {
            c.reset();
            let td: Vec<f64> = s.theta.iter().map(|x| x + rng.symmetric(0.02)).collect();
            let tdd: Vec<f64> = s.theta.iter().map(|_| rng.symmetric(1.0)).collect();
            c.step(
                &measurement(&l, model, &s.theta, &s.theta_dot),
                &joint_reference(&l, &td, &tdd, &s.theta_ddot),
            )
            .expect("steps");
            let (plan, sc) = (c.plan(), c.scratch());
            let mech = &plan.mech;
            let mut p = vec![0.0; mech.frames.len()];
            let accel: Vec<f64> = s.theta.iter().map(|_| rng.symmetric(2.0)).collect();
            power_flows(plan, sc, &mut ps, &accel, &mut p);
            let (wr, wm) = (&sc.ws, &ps.ws);
            let dv = |i: usize| {
                let (a, b) = (sc.required.vel[i], wr.vel[i]);
                std::array::from_fn::<f64, 6, _>(|k| {
                    let r = if k < 3 { a.lin[k].re } else { a.ang[k - 3].re };
                    r - b.to_array()[k]
                })
            };
            let df = |i: usize| {
                let (a, b) = (wr.force[i].to_array(), wm.force[i].to_array());
                std::array::from_fn::<f64, 6, _>(|k| a[k] - b[k])
            };
            let nf = mech.frames.len();
            // ΔF* at each frame (zero where there is no body).
            let mut dstar = vec![[0.0; 6]; nf];
            for (k, b) in mech.bodies.iter().enumerate() {
                let (a, m) = (wr.body_net[k].to_array(), wm.body_net[k].to_array());
                for r in 0..6 {
                    dstar[b.frame][r] += a[r] - m[r];
                }
            }
            let mut closure = vec![0.0; nf];
            // The rounding scale: Σ |ΔV|(|F_r| + |F|) at the worst frame (ΔF is a difference of
            // forces much larger than itself).
            let norm = |a: [f64; 6]| a.iter().map(|x| x * x).sum::<f64>().sqrt();
            let mut scale = (0..nf)
                .map(|a| norm(dv(a)) * (norm(wr.force[a].to_array()) + norm(wm.force[a].to_array())))
                .fold(1e-12f64, f64::max);
            for (k, b) in mech.bodies.iter().enumerate() {
                let (a, m) = (wr.body_net[k].to_array(), wm.body_net[k].to_array());
                scale = scale.max(norm(dv(b.frame)) * (norm(a) + norm(m)));
            }
            for a in 0..nf {
                let own = dot(&dv(a), &dstar[a]);
                let (mut sum, mut joints, mut residual) = (0.0, 0.0, df(a));
                for r in 0..6 {
                    residual[r] -= dstar[a][r];
                }
                for (b, fb) in mech.frames.iter().enumerate().filter(|(_, f)| f.parent == Some(a)) {
                    let up = Force::from_array(df(b)).to_parent(&wr.rot[b], &wr.trans[b]).to_array();
                    for r in 0..6 {
                        residual[r] -= up[r];
                    }
                    let joint = match fb.joint {
                        Joint::Fixed => 0.0,
                        Joint::Revolute(v) => (sc.required.vars[v.0].vel.re - wr.vars[v.0].vel) * df(b)[5],
                        Joint::Prismatic(v) => (sc.required.vars[v.0].vel.re - wr.vars[v.0].vel) * df(b)[0],
                    };
                    sum += p[b] - joint;
                    joints += joint.abs();
                    scale = scale.max(p[b].abs()).max(joint.abs());
                }
                closure[a] = dot(&dv(a), &residual);
                scale = scale.max(own.abs()).max(p[a].abs()).max(closure[a].abs());
                worst_t = worst_t.max((p[a] - own - sum - closure[a]).abs() / scale);
                if joints > 1e-3 * scale {
                    model_neg = model_neg.max((p[a] - own - (sum + joints) - closure[a]).abs() / scale);
                }
            }
            // Closure forces act only at tips and rod frames (and a four-bar's coupler and output
            // frames, where its second loop is cut) and their powers cancel per loop.
            let cut = |t: &vdcgen_codegen::vdc::TriangleData<f64>| {
                t.four_bar.as_ref().map(|fb| [fb.coupler_frame, fb.output_frame])
            };
            for (a, &e) in closure.iter().enumerate() {
                let at_closure = mech
                    .triangles
                    .iter()
                    .any(|t| t.tip == a || t.rod_frame == a || cut(t).is_some_and(|c| c.contains(&a)));
                if !at_closure {
                    worst_c = worst_c.max(e.abs() / scale);
                }
            }
            for t in &mech.triangles {
                worst_c = worst_c.max((closure[t.tip] + closure[t.rod_frame]).abs() / scale);
                if let Some([k, j]) = cut(t) {
                    worst_c = worst_c.max((closure[k] + closure[j]).abs() / scale);
                }
            }
            // The total: bodies' virtual power = actuators'.
            let bodies: f64 = (0..nf).map(|a| dot(&dv(a), &dstar[a])).sum();
            let mut actuators = 0.0;
            for (k, x) in wr.stroke.iter().enumerate() {
                let xr = sc.required.stroke[k].vel.re;
                actuators += (xr - x.vel) * (wr.actuator[k] - wm.actuator[k]);
            }
            for (k, d) in mech.drives.iter().enumerate() {
                let q = d.var.0;
                actuators += (sc.required.vars[q].vel.re - wr.vars[q].vel) * (wr.torque[k] - wm.torque[k]);
            }
            worst_b = worst_b.max((bodies - actuators).abs() / scale);
            assert_eq!(c.power_flows(&accel).expect("flows"), &p[..], "the controller's accessor");
        }
        eprintln!("{}: power negative {model_neg:.2e}", named.name);
        neg = neg.min(model_neg);
    }
    eprintln!("power: telescoping {worst_t:.2e}, closure {worst_c:.2e}, balance {worst_b:.2e}");
    assert!(worst_t < TOL && worst_c < TOL && worst_b < TOL, "{worst_t:e} {worst_c:e} {worst_b:e}");
    assert!(neg > 100.0 * TOL, "negative control {neg:e}");
}
