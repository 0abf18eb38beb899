//! The actuator forces against the world formulation: at random states by virtual power, and at
//! rest against the gradient of the potential energy.

use super::*;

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
            let mut rng = Rng::new(g.seed);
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
        let mut rng = Rng::new(0x57A7_1C00);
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
