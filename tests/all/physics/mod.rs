//! Independent verification of the evaluator's rigid-body dynamics.
//!
//! The code under test ([`Evaluator`]) runs the virtual-decomposition recursion: closed-form
//! loop closure, velocities propagated outwards frame by frame as spatial vectors in local
//! coordinates, forces propagated inwards, cylinder forces read off the triangle force balance.
//! These tests compare it with a formulation that has nothing in common with that except the
//! model data (`tests/common/world.rs`):
//!
//! * world poses straight from the frame chain, each triangle closed by Newton's method on the
//!   mismatch of its two tip paths (no law of cosines, no atan2 closed form);
//! * velocities and accelerations by exact differentiation in time — every quantity is a
//!   second-order Taylor jet (`tests/common/jet.rs`), the Newton iteration included — instead of
//!   a velocity recursion;
//! * Newton–Euler of each body in the world about its centre of mass, projected on the
//!   independent coordinates by virtual power (partial velocities from the same jets seeded with
//!   a unit rate), instead of a force recursion and a triangle force balance;
//! * energies `T`, `U` for the static (`∂U/∂θ`) and power-balance (`dE/dt`) checks, which need
//!   neither forces nor projections.
//!
//! The actuator outputs checked are the cylinder forces and the drive torques (a model's
//! `drives:`, a slewing base or a rotator): everywhere a force is compared, the torques are too,
//! a drive coordinate's generalized force divided by `∂q/∂θ` (`= sign`) as a cylinder's by
//! `∂x/∂θ`.
//!
//! Nothing here touches `vdcgen_codegen::vdc`, `vdcgen_codegen::spatial` or `Mechanism`; only
//! the Evaluator's outputs are read. A shared error would have to be in `model.yaml`'s
//! resolution itself (frame chain, body data), which both sides read.
//!
//! Every test runs on the default model (`model.yaml`) and on every test model in
//! `tests/models/` (found at run time, so a new model is picked up without touching this file).
//! The default model moves in one plane — all its joint axes are parallel — so gyroscopic
//! moments and out-of-plane products of inertia do no virtual work on its cylinders; the
//! three-structure test model rotates about non-parallel axes, where they do.
//!
//! All random states come from a seeded Rng, so failures reproduce exactly.

use crate::common::jet::Jet;
use crate::common::world::{self, Actuator, Configuration, CLOSURE_TOLERANCE};
use crate::common::{all_models, coordinate_ranges, rel_err, rel_err_vec, shrunk_ranges};
use nalgebra::Vector3;
use std::f64::consts::TAU;
use vdcgen::sampling::Rng;
use vdcgen_codegen::eval::Evaluator;
use vdcgen_codegen::model::{CoordinateKind, Joint, Model, MotionKind, Sinusoid};

mod forces;
mod formulation;
mod linkage;
mod motion;
mod power;

// Agreement required of each check: ten to a hundred times the worst disagreement measured over
// every model (each test prints its own; the measured numbers below are from the run that set
// the tolerances), so that an error much above rounding fails; `comparisons_resolve_small_model_errors`
// shows that small errors of the model do. The step checks of the finite differences bound
// their truncation well below the tolerance of the comparison they serve.

/// Cylinder forces and drive torques against virtual power, `|a − b| ≤ TOL·max(|b|, 1 N)`
/// (measured 4.7e-12, model.yaml).
const VIRTUAL_POWER_TOL: f64 = 1e-10;
/// Static forces and torques against the potential's gradient, relative (floor 1 N, 1 N·m) beyond
/// what the central differences' rounding alone can be off by (measured 3.6e-12, model.yaml;
/// 2.4e-9 without the allowance, where the slew of the forestry crane does no work against
/// gravity and the difference is rounding alone).
const POTENTIAL_TOL: f64 = 1e-10;
/// The gradient's step check: `h` against `2h`, relative beyond rounding (measured 9.0e-12); the
/// truncation at `h` is then below 1/15 of it.
const GRADIENT_STEP_TOL: f64 = 1e-10;
/// Frame poses, m and rotation-matrix entries (measured 5.4e-15, excavator).
const POSE_TOL: f64 = 1e-13;
/// Frame velocities and accelerations, relative (floor 1 m/s, rad/s, …; measured 2.7e-13).
const MOTION_TOL: f64 = 1e-11;
/// Joint variables and strokes with their rates and accelerations, relative (floor 1; angles
/// absolute; measured 1.0e-14).
const VARIABLE_TOL: f64 = 1e-12;
/// The base reaction against the momentum rates, relative (floor 1 N, 1 N·m; measured 2.1e-13).
const REACTION_TOL: f64 = 1e-11;
/// The power balance, of the motion's peak power (measured 2.9e-12, three_structures).
const POWER_TOL: f64 = 1e-10;
/// The power balance's step check: `h` against `2h`, of the peak power (measured 1.8e-10); the
/// truncation at `h` is then below 1/63 of it.
const POWER_STEP_TOL: f64 = 1e-9;
/// The jets against finite differences of the configuration, relative (floor 1; measured 5.2e-9,
/// forestry_crane: second differences at 1 ms carry ~ε/h² ≈ 2e-10 of rounding and more).
const JET_TOL: f64 = 5e-8;
/// Fraction of each coordinate range kept clear at both ends.
const RANGE_SHRINK: f64 = 0.02;

/// One state of the manipulator.
#[derive(Debug, Clone)]
struct State {
    theta: Vec<f64>,
    theta_dot: Vec<f64>,
    theta_ddot: Vec<f64>,
    wrench: [f64; 6],
}

/// A random state: `θ` uniform in `ranges`, `θ̇ ∈ ±rate`, `θ̈ ∈ ±accel` per coordinate, and
/// optionally a wrench with forces in ±2 kN and moments in ±1 kN·m.
fn random_state(rng: &mut Rng, ranges: &[(f64, f64)], rate: f64, accel: f64, wrench: bool) -> State {
    let theta = ranges.iter().map(|&(lo, hi)| rng.range(lo, hi)).collect();
    let theta_dot = ranges.iter().map(|_| rng.symmetric(rate)).collect();
    let theta_ddot = ranges.iter().map(|_| rng.symmetric(accel)).collect();
    let mut w = [0.0; 6];
    if wrench {
        for (k, x) in w.iter_mut().enumerate() {
            *x = rng.symmetric(if k < 3 { 2000.0 } else { 1000.0 });
        }
    }
    State { theta, theta_dot, theta_ddot, wrench: w }
}

fn evaluate<'a>(ev: &'a mut Evaluator, s: &State) -> &'a [f64] {
    ev.evaluate(&s.theta, &s.theta_dot, &s.theta_ddot, &s.wrench)
        .unwrap_or_else(|e| panic!("{}: evaluator rejects {s:?}: {e}", ev.model().name));
    ev.actuator_forces()
}

/// Every actuator output of a state: the cylinder forces (N, model order), then the drive
/// torques (N·m, model order) — the order the evaluator reports them in.
fn outputs(ev: &mut Evaluator, s: &State) -> Vec<f64> {
    evaluate(ev, s);
    ev.actuator_forces().iter().chain(ev.actuator_torques()).copied().collect()
}

/// The virtual-power counterpart of [`outputs`].
fn vp_outputs(vp: &world::VirtualPower) -> Vec<f64> {
    vp.forces.iter().chain(&vp.torques).copied().collect()
}

/// Index of an actuator in [`outputs`].
fn output_index(model: &Model, a: Actuator) -> usize {
    match a {
        Actuator::Cylinder(c) => c,
        Actuator::Drive(k) => model.cylinders.len() + k,
    }
}

/// Name of output `k` of [`outputs`] for messages, with its unit.
fn output_name(model: &Model, k: usize) -> (String, &'static str) {
    match k.checked_sub(model.cylinders.len()) {
        None => (format!("cylinder {}", model.cylinders[k].name), "N"),
        Some(d) => (format!("drive {}", model.drives[d].name), "N·m"),
    }
}

/// The world z axes (turning axes) of every revolute frame at `theta`.
fn revolute_axes(model: &Model, theta: &[f64]) -> Vec<(usize, Vector3<f64>)> {
    let jets: Vec<Jet> = theta.iter().map(|&v| Jet::constant(v)).collect();
    let cfg = world::solve(model, &jets).unwrap_or_else(|e| panic!("{}: {e} at {theta:?}", model.name));
    (0..model.frames.len())
        .filter(|&f| matches!(model.frames[f].joint, Joint::Revolute(_)))
        .map(|f| (f, cfg.rot[f].value().column(2).into_owned()))
        .collect()
}

/// Whether two unit axes are parallel (or antiparallel) to rounding.
fn parallel(a: &Vector3<f64>, b: &Vector3<f64>) -> bool {
    a.cross(b).norm() < 1e-9
}

/// Whether every revolute joint of the model turns about parallel axes (at home; the axes
/// keep their directions if they are parallel anywhere): then the model moves in one plane, and
/// out-of-plane inertia and gyroscopic moments do no virtual work.
fn is_planar(model: &Model) -> bool {
    let axes = revolute_axes(model, &model.home());
    axes.iter().all(|(_, a)| parallel(a, &axes[0].1))
}

fn zeros(model: &Model) -> Vec<f64> {
    vec![0.0; model.coordinates.len()]
}

/// Fourth-order central difference from samples at `x + k·h`, `k = −2, −1, 1, 2`:
/// `f'(x) ≈ [f₋₂ − 8f₋₁ + 8f₁ − f₂] / 12h`. Truncation error `h⁴ f⁽⁵⁾/30`.
fn central_difference(f_m2: f64, f_m1: f64, f_p1: f64, f_p2: f64, h: f64) -> f64 {
    (f_m2 - 8.0 * f_m1 + 8.0 * f_p1 - f_p2) / (12.0 * h)
}

/// The static actuator output of coordinate `j` by the potential's gradient at `theta`:
/// `∂U/∂θ_j / (∂x/∂θ_j)`, both derivatives by the fourth-order stencil at [`GRADIENT_STEP`].
struct Gradient {
    /// Index of the coordinate's actuator in [`outputs`].
    output: usize,
    /// `∂U/∂θ_j / (∂x/∂θ_j)`, N or N·m.
    value: f64,
    /// What rounding alone can make `value` be off by: the stencil's coefficient sum
    /// `18/12h` on samples of `U` rounded to `ε|U|` each, divided by `|∂x/∂θ_j|`.
    rounding: f64,
    /// `|h estimate − 2h estimate|` beyond the two stencils' rounding, relative (floor 1 J/rad
    /// for `U`; 1 mm/rad for `x`): a measure of the truncation error.
    step: f64,
}

/// Step of the potential's central differences, rad or m.
const GRADIENT_STEP: f64 = 1e-3;

/// [`Gradient`] of every coordinate at `theta` (no motion), from `world::solve` at values only.
fn potential_gradient(model: &Model, theta: &[f64]) -> Vec<Gradient> {
    let h = GRADIENT_STEP;
    world::coordinate_actuators(model)
        .into_iter()
        .enumerate()
        .map(|(j, a)| {
            // (U, x) at θ_j + k h for k = −4, −2, −1, 1, 2, 4, x the actuator's stroke or drive
            // angle.
            let sample: Vec<(f64, f64)> = [-4.0, -2.0, -1.0, 1.0, 2.0, 4.0]
                .iter()
                .map(|k| {
                    let mut th = theta.to_vec();
                    th[j] += k * h;
                    let jets: Vec<Jet> = th.iter().map(|&v| Jet::constant(v)).collect();
                    let cfg = world::solve(model, &jets)
                        .unwrap_or_else(|e| panic!("{}: {e} at {th:?}", model.name));
                    (cfg.potential_energy(model), cfg.actuator_displacement(model, a).v)
                })
                .collect();
            let d = |pick: fn(&(f64, f64)) -> f64, idx: [usize; 4], step: f64| {
                let f = |k: usize| pick(&sample[idx[k]]);
                central_difference(f(0), f(1), f(2), f(3), step)
            };
            let (fine, coarse) = ([1, 2, 3, 4], [0, 1, 4, 5]);
            let (du, du_2h) = (d(|p| p.0, fine, h), d(|p| p.0, coarse, 2.0 * h));
            let (dx, dx_2h) = (d(|p| p.1, fine, h), d(|p| p.1, coarse, 2.0 * h));
            let u_max = sample.iter().fold(0.0f64, |m, p| m.max(p.0.abs()));
            let rounding_du = 1.5 * f64::EPSILON * u_max / h;
            // The two stencils' rounding together: 18/12h and 18/24h.
            let step_u = ((du - du_2h).abs() - 1.5 * rounding_du).max(0.0) / du_2h.abs().max(1.0);
            Gradient {
                output: output_index(model, a),
                value: du / dx,
                rounding: rounding_du / dx.abs(),
                step: step_u.max(rel_err(dx, dx_2h, 1e-3)),
            }
        })
        .collect()
}

/// How far `got` is from the gradient's value beyond its rounding, relative (floor 1 N, 1 N·m).
fn gradient_err(got: f64, g: &Gradient) -> f64 {
    ((got - g.value).abs() - g.rounding).max(0.0) / g.value.abs().max(1.0)
}
