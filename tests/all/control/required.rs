//! Desired ≠ measured in joint mode: `F*_r` per body, and `dV_r/dt` against a difference in
//! time of `V_r` computed by plain `f64` passes (no dual numbers).

use super::common::all_models;
use super::{exact_controller, get, joint_reference, measurement, put, rel, states};
use nalgebra::Vector3;
use vdcgen::sampling::Rng;
use vdcgen_codegen::control::layout::{ControlLayout, Group, Mode};
use vdcgen_codegen::eval::control::GenericController;
use vdcgen_codegen::model::{Model, RequiredAcceleration};
use vdcgen_codegen::spatial::{Force, Motion};
use vdcgen_codegen::vdc::{closure, dynamics, kinematics, Input, Mechanism, Workspace};

/// The exact controller of `model` with adaptation off (θ̂ stays at the truth, so `F*_r` has a
/// closed form) and `name` set to `values`.
pub fn frozen(
    model: &vdcgen_codegen::model::Model,
    mode: Mode,
    name: &str,
    values: &[f64],
) -> GenericController {
    let c = exact_controller(model, mode, 1.0);
    let mut config = c.config().to_vec();
    put(c.layout(), Group::Config, &mut config, "adapt", &[0.0]);
    if !name.is_empty() {
        put(c.layout(), Group::Config, &mut config, name, values);
    }
    c.with_values(config).expect("config")
}

/// A frozen exact controller of `model` in joint mode, its layout and a plain workspace.
fn setup(model: &Model) -> (GenericController, ControlLayout, Mechanism<f64>, Workspace<f64>) {
    let c = frozen(model, Mode::Joint, "", &[]);
    let l = c.layout().clone();
    let mech = Mechanism::<f64>::new(model);
    let ws = Workspace::new(&mech);
    (c, l, mech, ws)
}

/// `V` of every frame by a plain pass at `theta`, `rates`.
pub fn velocities(
    mech: &Mechanism<f64>,
    ws: &mut Workspace<f64>,
    theta: &[f64],
    rates: &[f64],
) -> Vec<Motion<f64>> {
    let zeros = vec![0.0; theta.len()];
    let input = Input { theta, theta_dot: rates, theta_ddot: &zeros, wrench: Force::zero() };
    closure::close_loops(mech, &input, ws);
    kinematics::forward(mech, ws);
    ws.vel.clone()
}

fn motion_rel(a: &Motion<f64>, b: &Motion<f64>, floor: f64) -> f64 {
    rel(&a.to_array(), &b.to_array(), floor)
}

/// A desired motion near the measured one.
fn desired(rng: &mut Rng, theta: &[f64]) -> [Vec<f64>; 3] {
    [
        theta.iter().map(|x| x + rng.symmetric(0.02)).collect(),
        theta.iter().map(|_| rng.symmetric(1.0)).collect(),
        theta.iter().map(|_| rng.symmetric(2.0)).collect(),
    ]
}

/// `F*_r = Y_A θ_A + K_A(V_r − V)` with exact θ_A is `dynamics::net_force` at `(V_r, dV_r/dt)`
/// plus `K(V_r − V)`; `dV_r/dt` (the dual tangent) is the 4th-order central difference of
/// `V_r(t)` along `θ(t) = θ + θ̇t`, `θ̇_r(t) = θ̇_d(t) + λ(θ_d(t) − θ(t))`, h = 1e-3 s.
/// Measured worst: F*_r 1.3e-15, dV_r/dt 3.8e-12 (relative, floor 1). Negative controls: the
/// net force at V instead of V_r; the difference with θ held still.
#[test]
fn required_net_forces_and_accelerations() {
    const FORCE_TOL: f64 = 1e-13;
    const ACC_TOL: f64 = 1e-10;
    let (mut worst_f, mut worst_a, mut worst_neg_f, mut worst_neg_a) = (0.0f64, 0.0f64, f64::MAX, f64::MAX);
    for named in all_models() {
        let model = &named.model;
        let (mut c, l, mech, mut ws) = setup(model);
        let lambda = get(&l, Group::Config, c.config(), "joint_gain").to_vec();
        let gain = get(&l, Group::Config, c.config(), "body_gain").to_vec();
        let mut rng = Rng::new(21);
        let (mut model_neg_f, mut model_neg_a) = (0.0f64, 0.0f64);
        for s in states(model, 9).iter().take(60) {
            c.reset();
            let [td, tdd, tddd] = desired(&mut rng, &s.theta);
            let m = measurement(&l, model, &s.theta, &s.theta_dot);
            c.step(&m, &joint_reference(&l, &td, &tdd, &tddd))
                .unwrap_or_else(|e| panic!("{}: {e}", named.name));
            let sc = c.scratch();
            for (k, b) in mech.bodies.iter().enumerate() {
                let f = b.frame;
                let vr = Motion {
                    lin: sc.required.vel[f].lin.map(|x| x.re),
                    ang: sc.required.vel[f].ang.map(|x| x.re),
                };
                let (v, g) = (sc.ws.vel[f], sc.ws.gravity[f]);
                let ar = sc.body_acc[k];
                let net = dynamics::net_force(b.mass, &b.com, &b.inertia, &v.ang, &vr, &ar, &g).to_array();
                let e = Motion { lin: vr.lin - v.lin, ang: vr.ang - v.ang }.to_array();
                let want: Vec<f64> = (0..6).map(|r| net[r] + gain[6 * k + r] * e[r]).collect();
                let got = sc.ws.body_net[k].to_array();
                worst_f = worst_f.max(rel(&got, &want, 1.0));
                let wrong = dynamics::net_force(b.mass, &b.com, &b.inertia, &v.ang, &v, &ar, &g).to_array();
                let wrong: Vec<f64> = (0..6).map(|r| wrong[r] + gain[6 * k + r] * e[r]).collect();
                model_neg_f = model_neg_f.max(rel(&got, &wrong, 1.0));
            }
            // V_r(t) by plain passes, the measured motion moving (and, for the negative
            // control, held still).
            let (theta, theta_dot) = (sc.theta.clone(), sc.theta_dot.clone());
            let at = |t: f64, moving: bool, ws: &mut Workspace<f64>| {
                let th: Vec<f64> = (0..theta.len())
                    .map(|k| theta[k] + if moving { theta_dot[k] * t } else { 0.0 })
                    .collect();
                let rates: Vec<f64> = (0..theta.len())
                    .map(|k| {
                        let (d, dd) = (td[k] + tdd[k] * t + 0.5 * tddd[k] * t * t, tdd[k] + tddd[k] * t);
                        dd + lambda[k] * (d - th[k])
                    })
                    .collect();
                velocities(&mech, ws, &th, &rates)
            };
            let h = 1e-3;
            for moving in [true, false] {
                let p: Vec<Vec<Motion<f64>>> =
                    [-2.0, -1.0, 1.0, 2.0].iter().map(|&k| at(k * h, moving, &mut ws)).collect();
                for (fr, required) in sc.required.vel.iter().enumerate() {
                    let fd = |i: usize| -> f64 {
                        let g = |m: &Motion<f64>| m.to_array()[i];
                        (g(&p[0][fr]) - 8.0 * g(&p[1][fr]) + 8.0 * g(&p[2][fr]) - g(&p[3][fr])) / (12.0 * h)
                    };
                    let fd = Motion {
                        lin: Vector3::new(fd(0), fd(1), fd(2)),
                        ang: Vector3::new(fd(3), fd(4), fd(5)),
                    };
                    let dual = Motion { lin: required.lin.map(|x| x.eps), ang: required.ang.map(|x| x.eps) };
                    let r = motion_rel(&dual, &fd, 1.0);
                    if moving {
                        worst_a = worst_a.max(r);
                    } else {
                        model_neg_a = model_neg_a.max(r);
                    }
                }
            }
        }
        worst_neg_f = worst_neg_f.min(model_neg_f);
        worst_neg_a = worst_neg_a.min(model_neg_a);
        eprintln!("{}: F*_r negative {model_neg_f:.2e}, dV_r/dt negative {model_neg_a:.2e}", named.name);
    }
    eprintln!("F*_r worst {worst_f:.2e}, dV_r/dt worst {worst_a:.2e}");
    assert!(worst_f < FORCE_TOL, "F*_r worst {worst_f:e}");
    assert!(worst_a < ACC_TOL, "dV_r/dt worst {worst_a:e}");
    assert!(worst_neg_f > 100.0 * FORCE_TOL, "F*_r negative control {worst_neg_f:e}");
    assert!(worst_neg_a > 100.0 * ACC_TOL, "dV_r/dt negative control {worst_neg_a:e}");
}

/// The required stroke rates `ẋ_r` are the required velocities' own (the dual pass's values):
/// a plain pass at (θ, θ̇_r) gives the same `V_r`, bit for bit (the dual value arithmetic is
/// the plain one). Negative control: at (θ, θ̇) it differs.
#[test]
fn required_velocities_are_the_plain_recursion_at_the_required_rates() {
    for named in all_models() {
        let model = &named.model;
        let (mut c, l, mech, mut ws) = setup(model);
        let mut rng = Rng::new(5);
        for s in states(model, 10).iter().take(20) {
            c.reset();
            let [td, tdd, tddd] = desired(&mut rng, &s.theta);
            let m = measurement(&l, model, &s.theta, &s.theta_dot);
            c.step(&m, &joint_reference(&l, &td, &tdd, &tddd)).expect("steps");
            let sc = c.scratch();
            let plain = velocities(&mech, &mut ws, &sc.theta, &sc.theta_r);
            let measured = velocities(&mech, &mut ws, &sc.theta, &sc.theta_dot);
            let mut differs = false;
            for (i, v) in plain.iter().enumerate() {
                let dual = Motion {
                    lin: sc.required.vel[i].lin.map(|x| x.re),
                    ang: sc.required.vel[i].ang.map(|x| x.re),
                };
                assert_eq!(&dual, v, "{}: frame {i}", named.name);
                differs |= measured[i] != *v;
            }
            assert!(differs, "{}: negative control", named.name);
        }
    }
}

/// The published Difference option: with θ held still and `θ_d(t) = θ + c t` (so `V_r` is
/// linear in time), the filtered two-sample difference settles on the analytic `dV_r/dt`
/// (DC gain 1): after 0.8 s of 1 ms ticks, measured worst 1.4e-13 (relative, floor 1e-3).
/// Negative control: 20 ticks in, the 8 Hz filter has not settled.
#[test]
fn difference_mode_settles_on_the_analytic_acceleration() {
    const TOL: f64 = 1e-11;
    let (mut worst, mut early) = (0.0f64, f64::MAX);
    for named in all_models() {
        let mut model = named.model.clone();
        model.controller.required_acceleration = RequiredAcceleration::Difference { cutoff: 8.0 };
        let mut c = GenericController::new(&model, Mode::Joint);
        let l = c.layout().clone();
        assert!(l.difference && l.slot(Group::State, "required_velocity_history").is_some());
        let s = &states(&model, 15)[0];
        let zeros = vec![0.0; s.theta.len()];
        let rate: Vec<f64> = s.theta.iter().map(|_| 0.05).collect();
        let m = measurement(&l, &model, &s.theta, &zeros);
        let mut model_early = 0.0f64;
        for k in 0..800 {
            let t = k as f64 * 1e-3;
            let desired: Vec<f64> = s.theta.iter().zip(&rate).map(|(x, c)| x + c * t).collect();
            c.step(&m, &joint_reference(&l, &desired, &rate, &zeros)).expect("steps");
            if k == 20 || k == 799 {
                let sc = c.scratch();
                let mut r = 0.0f64;
                for (b, body) in c.plan().mech.bodies.iter().enumerate() {
                    let v = sc.required.vel[body.frame];
                    let analytic: Vec<f64> = v.lin.iter().chain(v.ang.iter()).map(|x| x.eps).collect();
                    r = r.max(rel(&sc.body_acc[b].to_array(), &analytic, 1e-3));
                }
                if k == 20 {
                    model_early = r;
                } else {
                    worst = worst.max(r);
                }
            }
        }
        early = early.min(model_early);
    }
    eprintln!("Difference mode: settled worst {worst:.2e}, 20 ticks in {early:.2e}");
    assert!(worst < TOL, "worst {worst:e}");
    assert!(early > 100.0 * TOL, "negative control {early:e}");
}
