//! Verification of the VDC controller through the generic controller.
//!
//! * The exact-parameter identity: exact parameters, desired = measured, a fresh controller ⇒ the
//!   required cylinder forces and drive torques are the evaluator's inverse dynamics at
//!   θ̈ = θ̈_d. The evaluator shares the recursion but not the controller path (filters,
//!   required rates, duals, the 13-parameter regressor, adaptation).
//! * Desired ≠ measured: `F*_r` per body against [`dynamics::net_force`] with `(V_r, dV_r/dt)`
//!   plus `K(V_r − V)`, and `dV_r/dt` against a central difference in time of `V_r` along
//!   `θ(t) = θ + θ̇ t`, `θ̇_r(t)` (joint mode: `θ̇_r(t)` explicit), through plain `f64` passes.
//! * Cartesian mode: `J` against finite differences of the end-effector position; with `J`
//!   square and zero damping, `J θ̇_r = ẋ_d + Λ(x_d − p)` on the controlled axes.
//! * The projection keeps every estimate in its bounds over long random runs.
//! * The virtual power flows telescope along the chain.
//! * Fail safe: non-finite or out-of-range inputs give the typed error, leave the state as it
//!   was and never a non-finite command.
//!
//! Every check runs on the default model and every test model and has a negative control.

mod cartesian;
mod power;
mod required;
mod safety;

use crate::common;
use crate::common::alloc::allocations;

use common::{all_models, shrunk_ranges, NamedModel};
use vdcgen::sampling::Rng;
use vdcgen_codegen::control::layout::{ControlLayout, Group, Mode};
use vdcgen_codegen::eval::control::GenericController;
use vdcgen_codegen::eval::Evaluator;
use vdcgen_codegen::model::Model;

/// Random states per model.
pub const STATES: usize = 200;

/// Puts `values` into slot `name` of group `g` of `buf`.
pub fn put(l: &ControlLayout, g: Group, buf: &mut [f64], name: &str, values: &[f64]) {
    let r = l.range(g, name);
    assert_eq!(r.len(), values.len(), "slot {name}");
    buf[r].copy_from_slice(values);
}

/// The values of slot `name` of group `g` of `buf`.
pub fn get<'a>(l: &ControlLayout, g: Group, buf: &'a [f64], name: &str) -> &'a [f64] {
    &buf[l.range(g, name)]
}

/// A controller with the model's true parameters and no friction compensation (the exact-parameter identity), with
/// the body estimates scaled by `factor` (1: exact).
pub fn exact_controller(model: &Model, mode: Mode, factor: f64) -> GenericController {
    let c = GenericController::new(model, mode);
    let mut spec = model.controller.with_exact_parameters(model);
    for b in &mut spec.bodies {
        for v in &mut b.parameters.initial {
            *v *= factor;
        }
    }
    let values = c.layout().config_values_of(&spec);
    c.with_values(values).expect("config of the layout")
}

/// A measurement at `theta`, `theta_dot` (given), mid-range pressures.
pub fn measurement(l: &ControlLayout, model: &Model, theta: &[f64], theta_dot: &[f64]) -> Vec<f64> {
    let mut m = vec![0.0; l.len(Group::Measurement)];
    put(l, Group::Measurement, &mut m, "theta", theta);
    put(l, Group::Measurement, &mut m, "theta_dot", theta_dot);
    put(l, Group::Measurement, &mut m, "theta_dot_measured", &[1.0]);
    if let Some(h) = model.hydraulics.filter(|_| l.hydraulic > 0) {
        let mid = vec![0.5 * (h.supply_pressure + h.return_pressure); l.hydraulic];
        put(l, Group::Measurement, &mut m, "pressure_a", &mid);
        put(l, Group::Measurement, &mut m, "pressure_b", &mid);
        put(l, Group::Measurement, &mut m, "supply_pressure", &[h.supply_pressure]);
        put(l, Group::Measurement, &mut m, "return_pressure", &[h.return_pressure]);
    }
    m
}

/// A joint reference.
pub fn joint_reference(l: &ControlLayout, theta: &[f64], theta_dot: &[f64], theta_ddot: &[f64]) -> Vec<f64> {
    let mut r = vec![0.0; l.len(Group::Reference)];
    put(l, Group::Reference, &mut r, "theta", theta);
    put(l, Group::Reference, &mut r, "theta_dot", theta_dot);
    put(l, Group::Reference, &mut r, "theta_ddot", theta_ddot);
    r
}

pub struct State {
    pub theta: Vec<f64>,
    pub theta_dot: Vec<f64>,
    pub theta_ddot: Vec<f64>,
}

pub fn states(model: &Model, seed: u64) -> Vec<State> {
    let ranges = shrunk_ranges(model, 0.05);
    let mut rng = Rng::new(seed);
    let mut state = || {
        let theta = ranges.iter().map(|&(lo, hi)| rng.range(lo, hi)).collect();
        let mut draw = |a: f64| ranges.iter().map(|_| rng.symmetric(a)).collect();
        let (theta_dot, theta_ddot) = (draw(1.0), draw(2.0));
        State { theta, theta_dot, theta_ddot }
    };
    (0..STATES).map(|_| state()).collect()
}

/// `max_i |a_i − b_i| / max(max_i |b_i|, floor)`.
pub fn rel(a: &[f64], b: &[f64], floor: f64) -> f64 {
    let scale = b.iter().fold(floor, |m, x| m.max(x.abs()));
    a.iter().zip(b).fold(0.0, |m: f64, (x, y)| m.max((x - y).abs())) / scale
}

/// The worst item-8 disagreement of `model` over [`STATES`] random states with body estimates
/// `factor` × the truth.
fn identity_worst(named: &NamedModel, factor: f64) -> f64 {
    let model = &named.model;
    let mut c = exact_controller(model, Mode::Joint, factor);
    let mut ev = Evaluator::new(model.clone());
    let l = c.layout().clone();
    let mut worst: f64 = 0.0;
    for s in states(model, 8) {
        c.reset();
        let m = measurement(&l, model, &s.theta, &s.theta_dot);
        let r = joint_reference(&l, &s.theta, &s.theta_dot, &s.theta_ddot);
        let cmd = c.step(&m, &r).unwrap_or_else(|e| panic!("{}: {e}", named.name)).to_vec();
        ev.evaluate(&s.theta, &s.theta_dot, &s.theta_ddot, &[0.0; 6]).expect("evaluates");
        let mut got = get(&l, Group::Command, &cmd, "cylinder_force").to_vec();
        got.extend_from_slice(get(&l, Group::Command, &cmd, "drive_torque"));
        let mut want = ev.actuator_forces().to_vec();
        want.extend_from_slice(ev.actuator_torques());
        worst = worst.max(rel(&got, &want, 1.0));
    }
    worst
}

/// The exact-parameter identity: exact parameters and desired = measured ⇒ the required actuator outputs are the
/// model's inverse dynamics at θ̈_d. Measured worst 2.2e-14 (model.yaml; relative to the
/// largest output, floor 1 N). Negative control: θ̂ = 0.9·truth is off by about 10 %.
#[test]
fn exact_parameters_reproduce_inverse_dynamics() {
    const TOL: f64 = 1e-12;
    for named in all_models() {
        let worst = identity_worst(&named, 1.0);
        eprintln!("{}: item-8 identity worst {worst:.2e}", named.name);
        assert!(worst < TOL, "{}: worst {worst:e}", named.name);
        let off = identity_worst(&named, 0.9);
        assert!(off > 1e-3, "{}: the negative control passes ({off:e})", named.name);
    }
}

/// The exact-parameter identity against the independent world formulation of `common/world.rs` (Newton–Euler
/// per body in the world, projected by virtual power; no code shared with the recursion) on 50
/// states per model. Measured worst 1.1e-13 (relative to the largest output, floor 1 N).
/// Negative control: θ̂ = 0.9·truth.
#[test]
fn exact_parameters_match_the_world_formulation() {
    const TOL: f64 = 1e-11;
    let (mut worst, mut neg) = (0.0f64, f64::MAX);
    for named in all_models() {
        let model = &named.model;
        let (mut exact, mut off) =
            (exact_controller(model, Mode::Joint, 1.0), exact_controller(model, Mode::Joint, 0.9));
        let l = exact.layout().clone();
        let mut model_neg = 0.0f64;
        for s in states(model, 17).iter().take(50) {
            let vp =
                common::world::virtual_power_forces(model, &s.theta, &s.theta_dot, &s.theta_ddot, &[0.0; 6])
                    .unwrap_or_else(|e| panic!("{}: {e}", named.name));
            let want: Vec<f64> = vp.forces.iter().chain(&vp.torques).copied().collect();
            let m = measurement(&l, model, &s.theta, &s.theta_dot);
            let r = joint_reference(&l, &s.theta, &s.theta_dot, &s.theta_ddot);
            for (c, negative) in [(&mut exact, false), (&mut off, true)] {
                c.reset();
                let cmd = c.step(&m, &r).expect("steps");
                let mut got = get(&l, Group::Command, cmd, "cylinder_force").to_vec();
                got.extend_from_slice(get(&l, Group::Command, cmd, "drive_torque"));
                let e = rel(&got, &want, 1.0);
                if negative {
                    model_neg = model_neg.max(e);
                } else {
                    worst = worst.max(e);
                }
            }
        }
        neg = neg.min(model_neg);
    }
    eprintln!(
        "exact-parameter identity against the world formulation: worst {worst:.2e}, negative {neg:.2e}"
    );
    assert!(worst < TOL, "worst {worst:e}");
    assert!(neg > 1e-3, "negative control {neg:e}");
}

/// A tick allocates nothing (both modes, every model, valid and refused inputs). Negative
/// control: the counter does see an allocation.
#[test]
fn ticks_do_not_allocate() {
    for named in all_models() {
        let model = &named.model;
        for mode in [Mode::Joint, Mode::Cartesian] {
            let mut c = GenericController::new(model, mode);
            let l = c.layout().clone();
            let s = &states(model, 6)[0];
            let m = measurement(&l, model, &s.theta, &s.theta_dot);
            let mut r = vec![0.0; l.len(Group::Reference)];
            if mode == Mode::Joint {
                r = joint_reference(&l, &s.theta, &s.theta_dot, &s.theta_ddot);
            }
            let mut bad = m.clone();
            bad[0] = f64::NAN;
            let before = allocations();
            for _ in 0..20 {
                let _ = c.step(&m, &r);
                let _ = c.step(&bad, &r);
            }
            assert_eq!(allocations(), before, "{} {mode:?}: a tick allocated", named.name);
        }
    }
    let before = allocations();
    let v = std::hint::black_box(vec![1u8; 3]);
    assert!(allocations() > before && v.len() == 3, "negative control");
}
