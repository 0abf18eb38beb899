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
//! All random states come from a seeded SplitMix64, so failures reproduce exactly.

use crate::common::jet::Jet;
use crate::common::rng::SplitMix64;
use crate::common::world::{self, Actuator, Configuration, CLOSURE_TOLERANCE};
use crate::common::{all_models, coordinate_ranges, rel_err, rel_err_vec, shrunk_ranges};
use nalgebra::Vector3;
use std::f64::consts::TAU;
use vdcgen_codegen::eval::Evaluator;
use vdcgen_codegen::model::{CoordinateKind, Joint, Model, MotionKind, Sinusoid};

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
fn random_state(rng: &mut SplitMix64, ranges: &[(f64, f64)], rate: f64, accel: f64, wrench: bool) -> State {
    let theta = ranges.iter().map(|&(lo, hi)| rng.uniform(lo, hi)).collect();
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

/// A group of random states.
struct Group {
    name: &'static str,
    count: usize,
    rate: f64,
    accel: f64,
    seed: u64,
}

/// Random states in three groups (≥ 200 on the default model, ≥ 60 on each test model); the
/// Evaluator's cylinder forces and drive torques must equal the virtual-power forces and
/// torques of the world Newton–Euler formulation.
///
/// Every other state carries a random end-effector wrench. So that agreement is not vacuous,
/// the test also requires the motion-dependent part of the forces (state minus the static
/// forces at the same configuration) to be far above the tolerance in each group of each model,
/// and, on a model with drives, the same of the torques (floor 1 N·m: a slewing axis along
/// gravity carries no static torque at all): at least 100× the tolerance, in the median.
/// (The smallest share, 2e-4 in the velocity group of `one_structure`, is small for a physical
/// reason: its one moving link turns about a fixed axis, so its centrifugal force passes
/// through the joint and only the cylinder barrel and rod — 9 kg of 89 — carry velocity terms;
/// with those two bodies massless the velocity share is 1e-16.)
#[test]
fn random_states_forces_match_virtual_power() {
    let (mut failures, mut vacuous) = (Vec::new(), Vec::new());
    for named in all_models() {
        let model = &named.model;
        let ranges = shrunk_ranges(model, RANGE_SHRINK);
        let mut ev = Evaluator::new(model.clone());
        // The test models get fewer states than the default one (the recursion is the same
        // code for every model; what they add is topology and 3D geometry).
        let k = if named.is_default() { 1 } else { 2 };
        let groups = [
            Group { name: "mixed", count: 100 / k, rate: 1.0, accel: 2.0, seed: 0x5EED_0001 },
            Group { name: "velocity", count: 60 / k, rate: 4.0, accel: 0.0, seed: 0x5EED_0002 },
            Group { name: "acceleration", count: 60 / k, rate: 0.0, accel: 30.0, seed: 0x5EED_0003 },
        ];
        let nc = model.cylinders.len();
        let mut summary = Vec::new();
        let mut total = 0;
        for g in &groups {
            let mut rng = SplitMix64::new(g.seed);
            let (mut worst, mut worst_torque) = (0.0f64, 0.0f64);
            // Per state, max_c |f_c − f_static,c| / max_c |f_static,c|: how much the motion
            // matters; the same over the drive torques.
            let mut motion: Vec<f64> = Vec::with_capacity(g.count);
            let mut motion_torque: Vec<f64> = Vec::with_capacity(g.count);
            for i in 0..g.count {
                let s = random_state(&mut rng, &ranges, g.rate, g.accel, i % 2 == 1);
                let got = outputs(&mut ev, &s);
                let still = State { theta_dot: zeros(model), theta_ddot: zeros(model), ..s.clone() };
                let got_static = outputs(&mut ev, &still);
                let vp = world::virtual_power_forces(model, &s.theta, &s.theta_dot, &s.theta_ddot, &s.wrench)
                    .unwrap_or_else(|e| panic!("{}: world formulation rejects {s:?}: {e}", named.name));
                let share = |range: std::ops::Range<usize>| {
                    let largest_static = got_static[range.clone()].iter().fold(1.0f64, |m, f| m.max(f.abs()));
                    range.map(|k| (got[k] - got_static[k]).abs()).fold(0.0, f64::max) / largest_static
                };
                motion.push(share(0..nc));
                if !model.drives.is_empty() {
                    motion_torque.push(share(nc..got.len()));
                }
                for (k, (&a, &b)) in got.iter().zip(&vp_outputs(&vp)).enumerate() {
                    let e = rel_err(a, b, 1.0);
                    if k < nc {
                        worst = worst.max(e);
                    } else {
                        worst_torque = worst_torque.max(e);
                    }
                    if e > VIRTUAL_POWER_TOL {
                        let (what, unit) = output_name(model, k);
                        failures.push(format!(
                            "{} {} #{i} {what}: evaluator {a:.9e} {unit}, virtual power {b:.9e} {unit} (rel {e:.2e}) at {s:?}",
                            named.name, g.name
                        ));
                    }
                }
                total += 1;
            }
            // The motion terms must be at least 100× the tolerance for the comparison to test them.
            let mut median = |mut v: Vec<f64>, what: &str| {
                v.sort_by(f64::total_cmp);
                let m = v[v.len() / 2];
                if m <= 1e2 * VIRTUAL_POWER_TOL {
                    vacuous.push(format!(
                        "{} {}: motion barely changes the {what} ({m:.2e})",
                        named.name, g.name
                    ));
                }
                m
            };
            let m = median(motion, "forces");
            let mut line = format!("{} {worst:.2e} (motion share of forces: median {m:.1e})", g.name);
            if !model.drives.is_empty() {
                let mt = median(motion_torque, "torques");
                line += &format!(", torques {worst_torque:.2e} (motion share {mt:.1e})");
            }
            summary.push(line);
        }
        eprintln!(
            "{} ({total} states, {}): max relative disagreement, {} vs virtual power: {}",
            named.name,
            if is_planar(model) { "planar" } else { "joint axes not parallel" },
            if model.drives.is_empty() { "cylinder forces" } else { "cylinder forces and drive torques" },
            summary.join("; ")
        );
        assert!(total >= if named.is_default() { 200 } else { 60 }, "{}: only {total} states", named.name);
    }
    assert!(failures.is_empty(), "{} disagreements:\n{}", failures.len(), failures.join("\n"));
    assert!(vacuous.is_empty(), "{}", vacuous.join("\n"));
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

/// Static states (no motion, no wrench): each cylinder force equals `∂U/∂θ_j / (∂x/∂θ_j)` with
/// `U = −Σ m g·p_com`, both derivatives by central differences of the world configuration
/// solved at values only (no jets in the derivatives, no Newton–Euler, no projection); each
/// drive torque likewise `∂U/∂θ_j / (∂q/∂θ_j)` with its joint angle `q`. Agreement:
/// [`POTENTIAL_TOL`] beyond what the differences' rounding alone can be off by.
///
/// Step: `h = 1e-3` (rad or m) in the fourth-order stencil. `U` and the strokes are smooth,
/// slowly varying functions (lengths ~1 m, `|U|` up to ~10⁴ J on most of these models, ~1.5·10⁵ J
/// on the excavator), so the truncation error `h⁴|U⁽⁵⁾|/30 ~ 3e-13·|U|` stays below the
/// tolerance even where `∂U/∂θ` is only ~10 J/rad. The rounding error `1.5ε|U|/h` (5e-8 J/rad at
/// 1.5·10⁵ J) does not, where `∂U/∂θ` vanishes — the slew of a vertical slewing axis moves no
/// centre of mass up or down, so the estimate is rounding alone (~1e-9 J/rad against
/// `|U| ≈ 5·10⁴ J`) — which is why that bound is allowed for. The truncation is measured
/// instead of trusted: the estimate with `2h` (16× the truncation error) must agree to
/// [`GRADIENT_STEP_TOL`] relative (floor 1 J/rad; 1 mm/rad for the strokes) beyond the two
/// stencils' rounding `2.25ε|U|/h`, on every model, so the estimate at `h` is within 1/15 of
/// that of its truncation.
#[test]
fn static_forces_match_potential_gradient() {
    let mut failures = Vec::new();
    for named in all_models() {
        let model = &named.model;
        let ranges = shrunk_ranges(model, RANGE_SHRINK);
        let mut ev = Evaluator::new(model.clone());
        let mut rng = SplitMix64::new(0x57A7_1C00);
        let (mut worst, mut worst_raw, mut worst_step) = (0.0f64, 0.0f64, 0.0f64);
        let states = if named.is_default() { 40 } else { 20 };
        for i in 0..states {
            let s = random_state(&mut rng, &ranges, 0.0, 0.0, false);
            let got = outputs(&mut ev, &s);
            for g in potential_gradient(model, &s.theta) {
                worst_step = worst_step.max(g.step);
                let k = g.output;
                worst_raw = worst_raw.max(rel_err(got[k], g.value, 1.0));
                let e = gradient_err(got[k], &g);
                worst = worst.max(e);
                if e > POTENTIAL_TOL {
                    let (what, unit) = output_name(model, k);
                    failures.push(format!(
                        "{} state {i} {what}: evaluator {:.9e} {unit}, ∂U/∂θ/(∂x/∂θ) {:.9e} {unit} ± {:.1e} (rel {e:.2e} beyond rounding) at θ {:?}",
                        named.name, got[k], g.value, g.rounding, s.theta
                    ));
                }
            }
        }
        eprintln!(
            "{} ({states} states): max relative disagreement, static {} vs ∂U/∂θ/(∂x/∂θ): {worst:.2e} beyond \
             rounding ({worst_raw:.2e} in all; difference step check beyond rounding {worst_step:.2e})",
            named.name,
            if model.drives.is_empty() { "forces" } else { "forces and torques (∂q/∂θ for a drive)" }
        );
        assert!(
            worst_step < GRADIENT_STEP_TOL,
            "{}: central differences not converged: h vs 2h differ by {worst_step:e}",
            named.name
        );
    }
    assert!(failures.is_empty(), "{} disagreements:\n{}", failures.len(), failures.join("\n"));
}

/// Angle difference reduced to (−π, π].
fn angle_diff(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(TAU);
    if d > std::f64::consts::PI {
        d - TAU
    } else {
        d
    }
}

/// Kinematics: every frame's world pose, its velocity and acceleration in its own coordinates
/// (`v_f = Rᵀṗ`, `ω_f = Rᵀω`, `acc.lin = Rᵀp̈ − ω_f × v_f`, `acc.ang = Rᵀω̇`), every joint
/// variable (position, rate, acceleration; angles modulo 2π) and every stroke, against the
/// numeric closure on jets. Also checks the closure itself: residual below 1e-12 m, derivative
/// residuals at rounding level, rotation closure, positive cylinder lengths.
#[test]
fn kinematics_match_world_formulation() {
    let mut failures = Vec::new();
    for named in all_models() {
        let (name, model) = (&named.name, &named.model);
        let ranges = shrunk_ranges(model, RANGE_SHRINK);
        let mut ev = Evaluator::new(model.clone());
        let mut rng = SplitMix64::new(0x00C1_05E5);
        let (mut pose_err, mut motion_err, mut var_err, mut closure_worst) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        let states = if named.is_default() { 60 } else { 30 };
        for i in 0..states {
            let (rate, accel) = [(1.0, 2.0), (4.0, 0.0), (0.0, 30.0)][i % 3];
            let s = random_state(&mut rng, &ranges, rate, accel, false);
            evaluate(&mut ev, &s);
            let ws = ev.workspace();
            let cfg = world::solve_state(model, &s.theta, &s.theta_dot, &s.theta_ddot)
                .unwrap_or_else(|e| panic!("{name}: world formulation rejects {s:?}: {e}"));
            for c in &cfg.closures {
                let scale = 1.0 + rate * rate + accel;
                closure_worst = closure_worst.max(c.residual);
                if c.residual >= CLOSURE_TOLERANCE
                    || c.residual_rate > 1e-12 * scale
                    || c.residual_accel > 1e-11 * scale
                    || c.rotation_residual > 1e-12
                    || c.length <= 0.0
                {
                    failures.push(format!("{name} state {i}: closure {c:?}"));
                }
            }
            for (f, frame) in model.frames.iter().enumerate() {
                let m = cfg.frame_motion(f);
                let rt = m.rot.transpose();
                let v = rt * m.vel;
                let w = rt * m.omega;
                let a = rt * m.acc - w.cross(&v);
                let al = rt * m.alpha;
                let dp = (ws.world_pos[f] - m.pos).norm();
                let dr = (ws.world_rot[f] - m.rot).abs().max();
                pose_err = pose_err.max(dp).max(dr);
                if dp > POSE_TOL || dr > POSE_TOL {
                    failures.push(format!(
                        "{name} state {i} frame {}: pose off by {dp:.2e} m / {dr:.2e}",
                        frame.name
                    ));
                }
                let checks = [
                    ("vel.lin", ws.vel[f].lin, v),
                    ("vel.ang", ws.vel[f].ang, w),
                    ("acc.lin", ws.acc[f].lin, a),
                    ("acc.ang", ws.acc[f].ang, al),
                ];
                for (what, got, want) in checks {
                    let e = rel_err_vec(&got, &want, 1.0);
                    motion_err = motion_err.max(e);
                    if e > MOTION_TOL {
                        failures.push(format!(
                            "{name} state {i} frame {} {what}: evaluator {:?}, world {:?} (rel {e:.2e})",
                            frame.name,
                            got.as_slice(),
                            want.as_slice()
                        ));
                    }
                }
            }
            for (k, (got, want)) in ws.vars.iter().zip(&cfg.vars).enumerate() {
                let parts = [angle_diff(got.pos, want.v), got.vel - want.d, got.acc - want.dd];
                let e = parts[0].abs().max(rel_err(got.vel, want.d, 1.0)).max(rel_err(got.acc, want.dd, 1.0));
                var_err = var_err.max(e);
                if e > VARIABLE_TOL {
                    failures.push(format!(
                        "{name} state {i} var {k}: evaluator ({}, {}, {}), world {want:?}, differences {parts:?}",
                        got.pos, got.vel, got.acc
                    ));
                }
            }
            for c in 0..model.cylinders.len() {
                let (got, want) = (ws.stroke[c], cfg.stroke(model, c));
                let e = rel_err(got.pos, want.v, 1.0)
                    .max(rel_err(got.vel, want.d, 1.0))
                    .max(rel_err(got.acc, want.dd, 1.0));
                var_err = var_err.max(e);
                if e > VARIABLE_TOL {
                    failures.push(format!(
                        "{name} state {i} stroke {}: evaluator ({}, {}, {}), world {want:?}",
                        model.cylinders[c].name, got.pos, got.vel, got.acc
                    ));
                }
            }
        }
        eprintln!(
            "{name} ({states} states): max disagreement, kinematics: poses {pose_err:.2e}, frame vel/acc (rel) \
             {motion_err:.2e}, joint variables and strokes (rel) {var_err:.2e}; largest closure residual \
             {closure_worst:.2e} m"
        );
    }
    assert!(failures.is_empty(), "{} disagreements:\n{}", failures.len(), failures.join("\n"));
}

/// The base reaction the Evaluator reports (`force[0]`, in base coordinates) equals the sum of
/// every body's momentum rate less gravity plus the end-effector wrench, with moments about the
/// base origin — Newton's and Euler's laws for the whole machine, no projection on coordinates.
#[test]
fn base_reaction_balances_momentum_rates() {
    let mut failures = Vec::new();
    for named in all_models() {
        let (name, model) = (&named.name, &named.model);
        let ranges = shrunk_ranges(model, RANGE_SHRINK);
        let base = model.frames.iter().position(|f| f.parent.is_none()).expect("base frame");
        assert_eq!(base, 0, "{name}: the base is frame 0");
        let mut ev = Evaluator::new(model.clone());
        let mut rng = SplitMix64::new(0xBA5E_0000);
        let mut worst = 0.0f64;
        let states = if named.is_default() { 60 } else { 30 };
        for i in 0..states {
            let (rate, accel) = [(1.0, 2.0), (4.0, 0.0), (0.0, 30.0)][i % 3];
            let s = random_state(&mut rng, &ranges, rate, accel, i % 2 == 0);
            evaluate(&mut ev, &s);
            let got = ev.workspace().force[base];
            let cfg = world::solve_state(model, &s.theta, &s.theta_dot, &s.theta_ddot)
                .unwrap_or_else(|e| panic!("{name}: world formulation rejects {s:?}: {e}"));
            let (f, m) = world::ground_reaction(model, &cfg, &s.wrench);
            let (ef, em) = (rel_err_vec(&got.lin, &f, 1.0), rel_err_vec(&got.ang, &m, 1.0));
            worst = worst.max(ef).max(em);
            if ef > REACTION_TOL || em > REACTION_TOL {
                failures.push(format!(
                    "{name} state {i}: evaluator F {:?} M {:?}, momentum rates F {:?} M {:?} at {s:?}",
                    got.lin.as_slice(),
                    got.ang.as_slice(),
                    f.as_slice(),
                    m.as_slice()
                ));
            }
        }
        eprintln!("{name} ({states} states): max relative disagreement, base reaction vs Σ momentum rates: {worst:.2e}");
    }
    assert!(failures.is_empty(), "{} disagreements:\n{}", failures.len(), failures.join("\n"));
}

/// The motion at time `t`, with its exact first and second time derivatives: per sine
/// `θ = home + A sin ωt` (a position sine), or `θ̇ = A sin ωt` integrated from home,
/// `θ = home + (A/ω)(1 − cos ωt)` (a velocity sine).
fn reference(model: &Model, motion: &[Sinusoid], t: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut th = model.home();
    let (mut td, mut tdd) = (zeros(model), zeros(model));
    for s in motion {
        let w = TAU * s.frequency;
        let (sn, cs) = (w * t).sin_cos();
        let (a, k) = (s.amplitude, s.coordinate);
        match s.kind {
            MotionKind::Position => {
                th[k] += a * sn;
                td[k] += a * w * cs;
                tdd[k] -= a * w * w * sn;
            }
            MotionKind::Velocity => {
                th[k] += if w == 0.0 { 0.0 } else { a / w * (1.0 - cs) };
                td[k] += a * sn;
                tdd[k] += a * w * cs;
            }
        }
    }
    (th, td, tdd)
}

/// A motion for a model without a `reference_motion`: every coordinate swings about home with
/// 20 % of its half-range ([`coordinate_ranges`]: a drive's too), coordinate `j` at
/// `0.15 + 0.05 j` Hz.
fn synthetic_motion(model: &Model) -> Vec<Sinusoid> {
    coordinate_ranges(model)
        .iter()
        .enumerate()
        .map(|(j, &(lo, hi))| Sinusoid {
            coordinate: j,
            amplitude: 0.2 * 0.5 * (hi - lo),
            frequency: 0.15 + 0.05 * j as f64,
            kind: MotionKind::Position,
        })
        .collect()
}

/// Sixth-order central difference of equally spaced samples: the derivative at `f[k]` with
/// spacing `h·stride`, `[−f₋₃ + 9f₋₂ − 45f₋₁ + 45f₁ − 9f₂ + f₃] / 60h`. Truncation error
/// `h⁶ f⁽⁷⁾/140`.
fn grid_derivative(f: &[f64], k: usize, stride: usize, h: f64) -> f64 {
    let at = |m: isize| f[(k as isize + m * stride as isize) as usize];
    (-at(-3) + 9.0 * at(-2) - 45.0 * at(-1) + 45.0 * at(1) - 9.0 * at(2) + at(3)) / (60.0 * h * stride as f64)
}

/// The power balance of [`power_balance_along_reference_motion`] along one motion: the
/// report line, or why it fails.
fn power_balance(label: &str, model: &Model, motion: &[Sinusoid]) -> Result<(), String> {
    let mut ev = Evaluator::new(model.clone());
    let (h, samples, pad) = (0.01, 1000usize, 6usize);
    let mut energy = Vec::with_capacity(samples + 1 + 2 * pad);
    let mut power = Vec::with_capacity(samples + 1);
    for k in 0..samples + 1 + 2 * pad {
        let t = (k as f64 - pad as f64) * h;
        let (th, td, tdd) = reference(model, motion, t);
        let cfg =
            world::solve_state(model, &th, &td, &tdd).unwrap_or_else(|e| panic!("{label}, t = {t}: {e}"));
        energy.push(cfg.kinetic_energy(model) + cfg.potential_energy(model));
        if (pad..=pad + samples).contains(&k) {
            ev.evaluate(&th, &td, &tdd, &[0.0; 6]).unwrap_or_else(|e| panic!("{label}, t = {t}: {e}"));
            // Σ fᵢ ẋᵢ over the cylinders + Σ τ_d q̇_d over the drives.
            let cylinders: f64 =
                (0..model.cylinders.len()).map(|c| ev.actuator_forces()[c] * cfg.stroke(model, c).d).sum();
            let drives: f64 =
                (0..model.drives.len()).map(|k| ev.actuator_torques()[k] * cfg.drive_angle(model, k).d).sum();
            power.push(cylinders + drives);
        }
    }
    let peak = power.iter().fold(0.0f64, |m, p| m.max(p.abs()));
    let (mut worst, mut worst_step, mut worst_at) = (0.0f64, 0.0f64, 0.0);
    let mut bad = Vec::new();
    for (i, &p) in power.iter().enumerate() {
        let t = i as f64 * h;
        let de = grid_derivative(&energy, i + pad, 1, h);
        let de_2h = grid_derivative(&energy, i + pad, 2, h);
        worst_step = worst_step.max((de - de_2h).abs());
        if (p - de).abs() > worst {
            worst = (p - de).abs();
            worst_at = t;
        }
        if (p - de).abs() > POWER_TOL * peak {
            bad.push((t, p, de));
        }
    }
    eprintln!(
        "{label}: max relative disagreement, power balance Σ f ẋ + Σ τ q̇ vs dE/dt: {:.2e} of peak power {peak:.1} W \
         (at t = {worst_at:.2} s; difference step check {:.2e})",
        worst / peak,
        worst_step / peak
    );
    if peak <= 1.0 {
        return Err(format!("{label}: the motion does hardly any work ({peak} W)"));
    }
    if worst_step >= POWER_STEP_TOL * peak {
        return Err(format!("{label}: time differences not converged: {worst_step:e} W"));
    }
    if !bad.is_empty() {
        return Err(format!(
            "{label}: power balance fails at {} samples, e.g. (t, Σfẋ, dE/dt) {:?}",
            bad.len(),
            &bad[..bad.len().min(5)]
        ));
    }
    Ok(())
}

/// Power balance along each model's reference motion (10 s, every 10 ms, no wrench): the
/// actuators' power `Σ f_i ẋ_i + Σ τ_d q̇_d` (Evaluator forces and torques, world-formulation
/// stroke and drive-angle rates) equals `dE/dt`, `E = T + U` from the world formulation. A
/// model without a `reference_motion` gets [`synthetic_motion`]; so that this fallback is itself
/// exercised, the default model is also run along its synthetic motion.
///
/// `dE/dt` is taken by central differences of `E(t)` in time — not from the jets, which keeps
/// the check free of the Newton–Euler algebra — with the sixth-order stencil on the 10 ms
/// sample grid itself. Step: the motions are slow (sinusoids of 0.15–0.3 Hz, so `E` is dominated
/// by combination frequencies below 1 Hz, `ω < 6.3 rad/s`; `E` swings by up to ~10⁴ J), so the
/// truncation `h⁶|E⁽⁷⁾|/140` is below `7e-15·10⁴·6.3⁷ ≈ 3e-5 W` and the rounding
/// `2ε|E|/h ≈ 4e-10 W`. That bound on the truncation is loose, and above [`POWER_TOL`] of a
/// peak power of hundreds of watts, so the truncation is measured rather than bounded: the same
/// stencil at `2h` (64× the truncation error) must agree to [`POWER_STEP_TOL`] of the peak,
/// which puts the truncation at `h` below 1/63 of that, well under the tolerance.
#[test]
fn power_balance_along_reference_motion() {
    let mut runs = Vec::new();
    for named in all_models() {
        let model = &named.model;
        if model.reference_motion.is_empty() {
            runs.push((format!("{} (synthetic motion)", named.name), model.clone(), synthetic_motion(model)));
        } else {
            runs.push((
                format!("{} (reference motion)", named.name),
                model.clone(),
                model.reference_motion.clone(),
            ));
        }
        if named.is_default() {
            assert!(!model.reference_motion.is_empty(), "the default model has a reference motion");
            runs.push((format!("{} (synthetic motion)", named.name), model.clone(), synthetic_motion(model)));
        }
    }
    let failures: Vec<String> =
        runs.iter().filter_map(|(label, model, motion)| power_balance(label, model, motion).err()).collect();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Self-check of the jet machinery: the jets' rates and accelerations of every frame's world
/// pose and every joint variable equal central differences of the configuration solved at
/// values only along `θ(t) = θ0 + θ̇t + ½θ̈t²`. Guards the reference against a wrong chain rule
/// — on every model, since the out-of-plane frames of the three-structure model are where a
/// wrong product order would show.
#[test]
fn jets_match_finite_differences_of_the_configuration() {
    for named in all_models() {
        let model = &named.model;
        let ranges = shrunk_ranges(model, RANGE_SHRINK);
        let mut rng = SplitMix64::new(0x7E75_0000);
        let h = 1e-3;
        let mut worst = 0.0f64;
        for _ in 0..10 {
            let s = random_state(&mut rng, &ranges, 1.0, 2.0, false);
            let jets = world::solve_state(model, &s.theta, &s.theta_dot, &s.theta_ddot)
                .unwrap_or_else(|e| panic!("{}: {e} at {s:?}", named.name));
            let at = |t: f64| -> Configuration {
                let th: Vec<Jet> = (0..s.theta.len())
                    .map(|i| Jet::constant(s.theta[i] + s.theta_dot[i] * t + 0.5 * s.theta_ddot[i] * t * t))
                    .collect();
                world::solve(model, &th).unwrap_or_else(|e| panic!("{}: {e} at {s:?}, t = {t}", named.name))
            };
            let samples: Vec<Configuration> = (-2..=2).map(|k| at(k as f64 * h)).collect();
            // Fourth-order stencils for the first and second derivatives.
            let d1 = |f: &dyn Fn(&Configuration) -> f64| {
                (f(&samples[0]) - 8.0 * f(&samples[1]) + 8.0 * f(&samples[3]) - f(&samples[4])) / (12.0 * h)
            };
            let d2 = |f: &dyn Fn(&Configuration) -> f64| {
                (-f(&samples[0]) + 16.0 * f(&samples[1]) - 30.0 * f(&samples[2]) + 16.0 * f(&samples[3])
                    - f(&samples[4]))
                    / (12.0 * h * h)
            };
            for f in 0..model.frames.len() {
                for r in 0..3 {
                    let p = |c: &Configuration| c.pos[f].0[r].v;
                    worst = worst.max(rel_err(jets.pos[f].0[r].d, d1(&p), 1.0));
                    worst = worst.max(rel_err(jets.pos[f].0[r].dd, d2(&p), 1.0));
                    for col in 0..3 {
                        let e = |c: &Configuration| c.rot[f].0[r][col].v;
                        worst = worst.max(rel_err(jets.rot[f].0[r][col].d, d1(&e), 1.0));
                        worst = worst.max(rel_err(jets.rot[f].0[r][col].dd, d2(&e), 1.0));
                    }
                }
            }
            for k in 0..model.var_count {
                let v = |c: &Configuration| c.vars[k].v;
                worst = worst.max(rel_err(jets.vars[k].d, d1(&v), 1.0));
                worst = worst.max(rel_err(jets.vars[k].dd, d2(&v), 1.0));
            }
        }
        eprintln!("{}: max relative disagreement, jets vs finite differences: {worst:.2e}", named.name);
        assert!(worst < JET_TOL, "{}: jets disagree with finite differences by {worst:e}", named.name);
    }
}

/// The formulation reads only model data, so it must accept any model of the class; as a
/// minimal guard, on every model, every coordinate's actuator must be moved by that coordinate
/// alone (checked inside the projection) and with a non-zero gain (the division in the
/// virtual-power projection relies on it), a prismatic coordinate's gain is exactly one and a
/// drive coordinate's exactly its `sign`. A drive's coordinate must also move no cylinder and
/// no other drive at all, and the drive frame must turn about its own z axis relative to its
/// parent at `q̇`.
#[test]
fn stroke_gains_are_decoupled() {
    for named in all_models() {
        let model = &named.model;
        let s = model.home();
        let z = zeros(model);
        let vp = world::virtual_power_forces(model, &s, &z, &z, &[0.0; 6])
            .unwrap_or_else(|e| panic!("{}: at home: {e}", named.name));
        for (j, a) in world::coordinate_actuators(model).into_iter().enumerate() {
            let (strokes, drives) = (&vp.stroke_gain[j], &vp.drive_gain[j]);
            match a {
                Actuator::Cylinder(c) => {
                    assert!(
                        strokes[c].abs() > 1e-3,
                        "{}: coordinate {j} hardly moves its cylinder: {strokes:?}",
                        named.name
                    );
                    if model.coordinates[j].kind == CoordinateKind::Length {
                        assert!(
                            (strokes[c] - 1.0).abs() < 1e-15,
                            "{}: prismatic gain {strokes:?}",
                            named.name
                        );
                    }
                    assert!(
                        drives.iter().all(|&g| g == 0.0),
                        "{}: coordinate {j} turns a drive {drives:?}",
                        named.name
                    );
                }
                Actuator::Drive(k) => {
                    let d = &model.drives[k];
                    assert_eq!(
                        model.coordinates[j].kind,
                        CoordinateKind::Angle,
                        "{}: drive {}",
                        named.name,
                        d.name
                    );
                    assert!(
                        strokes.iter().all(|&g| g == 0.0),
                        "{}: drive {} moves a cylinder {strokes:?}",
                        named.name,
                        d.name
                    );
                    for (other, &g) in drives.iter().enumerate() {
                        let want = if other == k { d.sign } else { 0.0 };
                        assert!(
                            g == want,
                            "{}: drive {} gains {drives:?}, expected {want} at {other}",
                            named.name,
                            d.name
                        );
                    }
                    // Relative angular velocity of the drive frame in its own axes, for θ̇_j = 1.
                    let mut unit = zeros(model);
                    unit[j] = 1.0;
                    let cfg = world::solve_state(model, &s, &unit, &z).expect("closes");
                    let (f, p) = (d.frame.0, model.frames[d.frame.0].parent.expect("a drive has a parent").0);
                    let (mf, mp) = (cfg.frame_motion(f), cfg.frame_motion(p));
                    let rel = mf.rot.transpose() * (mf.omega - mp.omega);
                    let want = Vector3::new(0.0, 0.0, d.sign);
                    assert!(
                        (rel - want).norm() < 1e-12,
                        "{}: drive {} frame turns at {rel:?} relative to its parent, not {want:?}",
                        named.name,
                        d.name
                    );
                }
            }
        }
    }
}

/// Negative control: the comparisons above must resolve errors far smaller than any plausible
/// bug. The Evaluator is given a slightly wrong copy of the model while the world formulation
/// keeps the true one; each perturbation must push the relevant disagreement over its
/// tolerance, on every model. The bodies are picked by rule (heaviest, largest `I_zz`,
/// lightest body carried by a cylinder; the first fixed frame); each size is a power of ten
/// that the comparison resolves on every model (the ratio to the tolerance is printed; the
/// smallest is about 2). On a model with drives, each drive's torque must also resolve a mass
/// error of the body it carries with the largest `m·r²` about its axis. The static check
/// against the potential's gradient must resolve a mass error of the heaviest body too.
/// Should a future test model fail here, the suite cannot see an error of that size on it:
/// a gap in coverage to look at, not necessarily a bug.
///
/// A perturbed product of inertia about the plane normal's cross axes changes only the
/// reaction moments on a planar model: out-of-plane inertia and the gyroscopic moment `ω × Iω`
/// are perpendicular to every partial angular velocity and do no virtual work, so there the
/// base-reaction test is what covers them. On a model whose joint axes are not all parallel,
/// the same kind of edit on the heaviest body that turns about two non-parallel axes must show
/// in the cylinder forces themselves.
#[test]
fn comparisons_resolve_small_model_errors() {
    /// Which comparison a perturbation must show in.
    #[derive(Debug, Clone, Copy)]
    enum Measure {
        /// Every cylinder force and drive torque against virtual power.
        Forces,
        /// One drive's torque against virtual power.
        Torque(usize),
        /// The base reaction against the momentum rates.
        Reaction,
        /// The static forces and torques (the state without motion and wrench) against the
        /// potential's gradient.
        Potential,
        /// Every frame's world position.
        Poses,
    }
    let (mut lines, mut missed) = (Vec::new(), Vec::new());
    for named in all_models() {
        let truth = &named.model;
        let base = truth.frames.iter().position(|f| f.parent.is_none()).expect("base frame");
        // Whether body b's frame is `frame` or hangs below it.
        let below = |b: usize, frame: usize| {
            let mut at = Some(truth.bodies[b].frame);
            while let Some(f) = at {
                if f.0 == frame {
                    return true;
                }
                at = truth.frames[f.0].parent;
            }
            false
        };
        // The bodies some cylinder carries: a triangle's link, cylinder or rod, or anything
        // below them. (A body carried by a drive alone, such as a slewing column, loads only
        // that drive and the base.)
        let moving: Vec<usize> = (0..truth.bodies.len())
            .filter(|&b| {
                truth
                    .structures
                    .iter()
                    .any(|s| below(b, s.revolute.joint.0) || below(b, s.revolute.cylinder_frame.0))
            })
            .collect();
        let by = |candidates: &[usize], key: &dyn Fn(usize) -> f64| {
            candidates.iter().copied().max_by(|&a, &b| key(a).total_cmp(&key(b)))
        };
        let heaviest = by(&moving, &|b| truth.bodies[b].mass).expect("moving bodies");
        let largest_izz = by(&moving, &|b| truth.bodies[b].inertia[(2, 2)]).expect("moving bodies");
        let lightest = by(&moving, &|b| -truth.bodies[b].mass).expect("moving bodies");
        let fixed_frame = (0..truth.frames.len())
            .find(|&f| f != base && matches!(truth.frames[f].joint, Joint::Fixed))
            .expect("a fixed frame");
        // Bodies whose frame hangs below two revolute joints with non-parallel axes.
        let axes = revolute_axes(truth, &truth.home());
        let spatial: Vec<usize> = moving
            .iter()
            .copied()
            .filter(|&b| {
                let mut chain = Vec::new();
                let mut at = Some(truth.bodies[b].frame);
                while let Some(f) = at {
                    if let Some((_, a)) = axes.iter().find(|(g, _)| *g == f.0) {
                        chain.push(*a);
                    }
                    at = truth.frames[f.0].parent;
                }
                chain.iter().any(|a| !parallel(a, &chain[0]))
            })
            .collect();
        let heaviest_spatial = by(&spatial, &|b| truth.bodies[b].mass);

        type Edit = Box<dyn Fn(&mut Model)>;
        let mut cases: Vec<(String, Measure, Edit)> = vec![
            (
                "heaviest body's mass × (1 + 1e-9)".to_string(),
                Measure::Forces,
                Box::new(move |m| m.bodies[heaviest].mass *= 1.0 + 1e-9),
            ),
            (
                "largest I_zz × (1 + 1e-8)".to_string(),
                Measure::Forces,
                Box::new(move |m| m.bodies[largest_izz].inertia[(2, 2)] *= 1.0 + 1e-8),
            ),
            (
                "lightest body's COM + 10 nm along y".to_string(),
                Measure::Forces,
                Box::new(move |m| m.bodies[lightest].com.y += 1e-8),
            ),
            (
                "heaviest body's I_xz + 5e-7 kg·m²".to_string(),
                Measure::Reaction,
                Box::new(move |m| {
                    m.bodies[heaviest].inertia[(0, 2)] += 5e-7;
                    m.bodies[heaviest].inertia[(2, 0)] += 5e-7;
                }),
            ),
            (
                "a fixed frame's translation + 1 pm along y".to_string(),
                Measure::Poses,
                Box::new(move |m| m.frames[fixed_frame].translation.y += 1e-12),
            ),
            (
                "heaviest body's mass × (1 + 1e-9)".to_string(),
                Measure::Potential,
                Box::new(move |m| m.bodies[heaviest].mass *= 1.0 + 1e-9),
            ),
        ];
        if let Some(b) = heaviest_spatial {
            cases.push((
                format!("{}'s I_xz and I_yz + 5e-7 kg·m²", truth.bodies[b].name),
                Measure::Forces,
                Box::new(move |m| {
                    for k in [0, 1] {
                        m.bodies[b].inertia[(k, 2)] += 5e-7;
                        m.bodies[b].inertia[(2, k)] += 5e-7;
                    }
                }),
            ));
        }
        // Per drive, measured on the drive torques alone: the mass of the body it carries with
        // the largest `m·r²` about its axis at home (the body whose mass the torque feels most).
        let home =
            world::solve_state(truth, &truth.home(), &zeros(truth), &zeros(truth)).expect("home closes");
        for (k, d) in truth.drives.iter().enumerate() {
            let (axis, on_axis) =
                (home.rot[d.frame.0].value().column(2).into_owned(), home.pos[d.frame.0].value());
            let carried: Vec<usize> = (0..truth.bodies.len()).filter(|&b| below(b, d.frame.0)).collect();
            let arm2 = |b: usize| (home.com(truth, b).value() - on_axis).cross(&axis).norm_squared();
            let Some(b) = by(&carried, &|b| truth.bodies[b].mass * arm2(b)) else { continue };
            cases.push((
                format!("drive {}: {}'s mass × (1 + 1e-9)", d.name, truth.bodies[b].name),
                Measure::Torque(k),
                Box::new(move |m| m.bodies[b].mass *= 1.0 + 1e-9),
            ));
        }
        let ranges = shrunk_ranges(truth, RANGE_SHRINK);
        let mut rng = SplitMix64::new(0xC0_47_01);
        let states: Vec<State> = (0..12)
            .map(|i| {
                let (rate, accel) = [(1.0, 2.0), (4.0, 0.0), (0.0, 30.0)][i % 3];
                random_state(&mut rng, &ranges, rate, accel, i % 2 == 1)
            })
            .collect();
        let mut model_lines = Vec::new();
        for (what, measure, edit) in &cases {
            let mut wrong = truth.clone();
            edit(&mut wrong);
            let mut ev = Evaluator::new(wrong);
            let mut worst = 0.0f64;
            for s in &states {
                evaluate(&mut ev, s);
                let cfg = world::solve_state(truth, &s.theta, &s.theta_dot, &s.theta_ddot).expect("closes");
                let vp = || {
                    world::virtual_power_forces(truth, &s.theta, &s.theta_dot, &s.theta_ddot, &s.wrench)
                        .expect("closes")
                };
                let e = match *measure {
                    Measure::Forces => {
                        let vp = vp();
                        let got = ev.actuator_forces().iter().chain(ev.actuator_torques());
                        got.zip(vp_outputs(&vp))
                            .map(|(&a, b)| rel_err(a, b, 1.0) / VIRTUAL_POWER_TOL)
                            .fold(0.0, f64::max)
                    }
                    Measure::Torque(k) => {
                        rel_err(ev.actuator_torques()[k], vp().torques[k], 1.0) / VIRTUAL_POWER_TOL
                    }
                    Measure::Reaction => {
                        let (f, m) = world::ground_reaction(truth, &cfg, &s.wrench);
                        let got = ev.workspace().force[base];
                        rel_err_vec(&got.lin, &f, 1.0).max(rel_err_vec(&got.ang, &m, 1.0)) / REACTION_TOL
                    }
                    Measure::Potential => {
                        let still = State {
                            theta_dot: zeros(truth),
                            theta_ddot: zeros(truth),
                            wrench: [0.0; 6],
                            ..s.clone()
                        };
                        let got = outputs(&mut ev, &still);
                        potential_gradient(truth, &s.theta)
                            .iter()
                            .map(|g| gradient_err(got[g.output], g) / POTENTIAL_TOL)
                            .fold(0.0, f64::max)
                    }
                    Measure::Poses => (0..truth.frames.len())
                        .map(|f| (ev.workspace().world_pos[f] - cfg.pos[f].value()).norm() / POSE_TOL)
                        .fold(0.0, f64::max),
                };
                worst = worst.max(e);
            }
            let measure = match *measure {
                Measure::Forces => "forces".to_string(),
                Measure::Torque(k) => format!("{} torque", truth.drives[k].name),
                Measure::Reaction => "reaction".to_string(),
                Measure::Potential => "static forces vs ∂U/∂θ".to_string(),
                Measure::Poses => "poses".to_string(),
            };
            model_lines.push(format!("{what}: {measure} {worst:.1}× tolerance"));
            if worst <= 1.0 {
                missed.push(format!(
                    "{}: the {measure} comparison misses `{what}` ({worst:.2}× tolerance)",
                    named.name
                ));
            }
        }
        lines.push(format!("{}: {}", named.name, model_lines.join("; ")));
    }
    eprintln!("negative control (wrong model in the evaluator):\n  {}", lines.join("\n  "));
    assert!(missed.is_empty(), "{}", missed.join("\n"));
}
