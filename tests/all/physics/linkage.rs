//! Static equilibrium by virtual work from positions only: the four-bar and the triangles at
//! rest against the gravity potential and the strokes of the world formulation's numeric
//! closure.

use super::*;
use nalgebra::{DMatrix, DVector};

/// Step of the central differences of positions, rad.
const STEP: f64 = 1e-6;
/// Static cylinder forces against virtual work, `|a − b| ≤ TOL·max(|b|, 1 N)`: about three times
/// the worst measured (3.7e-9, excavator_full; 3.0e-9, linkage_crane; 2.2e-9, model.yaml), which is the rounding of
/// the central differences at 1 µrad, `ε|V|/h` against forces of 1e4–1e5 N. The controls
/// disagree by 2.4e-2 (output pin moved 1 cm) and 5.3e-3 (bucket mass +1 %).
const STATIC_TOL: f64 = 1e-8;

/// The test model with the bucket four-bar, as text (for the variants of the controls).
fn linkage_text() -> String {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/models/excavator_full.yaml");
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// Home and five states spread over the coordinate ranges (each coordinate at a different
/// fraction in each state, from 10 % to 90 % of its range, so the finite-difference steps stay
/// inside).
fn spread_states(model: &Model) -> Vec<Vec<f64>> {
    let ranges = model.coordinate_ranges();
    let mut out = vec![model.home()];
    for k in 0..5 {
        out.push(
            ranges
                .iter()
                .enumerate()
                .map(|(j, &(lo, hi))| lo + (hi - lo) * (0.1 + 0.2 * ((k + 2 * j) % 5) as f64))
                .collect(),
        );
    }
    out
}

/// The cylinder forces and drive torques that hold `model` at rest at `theta` by virtual work,
/// from positions alone: `Σ_c f_c ∂x_c/∂θ_j + Σ_d τ_d ∂q_d/∂θ_j = ∂V/∂θ_j` for every coordinate
/// `j`, with `V` the gravity potential of all bodies and `x_c` the strokes of `world::solve` on
/// constant jets (values only, no rate read), both differentiated by central differences at
/// [`STEP`], and `q_d = offset + sign·θ` a drive's joint angle.
fn virtual_work_forces(model: &Model, theta: &[f64]) -> Vec<f64> {
    let (n, nc) = (model.coordinates.len(), model.cylinders.len());
    let nd = model.drives.len();
    let at = |th: &[f64]| {
        let jets: Vec<Jet> = th.iter().map(|&v| Jet::constant(v)).collect();
        let cfg = world::solve(model, &jets).unwrap_or_else(|e| panic!("{}: {e} at {th:?}", model.name));
        let strokes: Vec<f64> = (0..nc).map(|c| cfg.stroke(model, c).v).collect();
        (cfg.potential_energy(model), strokes)
    };
    let (mut gains, mut dv) = (DMatrix::zeros(n, nc + nd), DVector::zeros(n));
    for (d, drive) in model.drives.iter().enumerate() {
        gains[(drive.coordinate, nc + d)] = drive.sign;
    }
    for j in 0..n {
        let mut th = theta.to_vec();
        th[j] = theta[j] + STEP;
        let (vp, xp) = at(&th);
        th[j] = theta[j] - STEP;
        let (vm, xm) = at(&th);
        dv[j] = (vp - vm) / (2.0 * STEP);
        for c in 0..nc {
            gains[(j, c)] = (xp[c] - xm[c]) / (2.0 * STEP);
        }
    }
    gains
        .lu()
        .solve(&dv)
        .unwrap_or_else(|| panic!("{}: singular stroke gains at {theta:?}", model.name))
        .iter()
        .copied()
        .collect()
}

/// The worst relative disagreement, over `states`, between the Evaluator's actuator outputs of
/// `model` at rest (zero rates, zero wrench) and [`virtual_work_forces`] of `positions` (the same
/// model, or a variant of it for a control).
fn worst_disagreement(model: &Model, positions: &Model, states: &[Vec<f64>]) -> f64 {
    let mut ev = Evaluator::new(model.clone());
    let mut worst = 0.0f64;
    for theta in states {
        let s = State {
            theta: theta.clone(),
            theta_dot: zeros(model),
            theta_ddot: zeros(model),
            wrench: [0.0; 6],
        };
        let got = outputs(&mut ev, &s);
        let want = virtual_work_forces(positions, theta);
        for (a, b) in got.iter().zip(&want) {
            worst = worst.max(rel_err(*a, *b, 1.0));
            assert_eq!(got.len(), want.len());
        }
    }
    worst
}

/// At home and at five states spread over the coordinate ranges, the Evaluator's cylinder
/// forces at rest against the forces that virtual work assigns from positions only: the gradient
/// of the gravity potential and the strokes' gains, both by central differences of
/// `world::solve`'s poses, solved as a linear system (the general form of `f = ∂V/∂θ / ∂x/∂θ`).
/// Independent of the recursion twice over: the world side closes the four-bar and the
/// triangles by Newton on their two paths (no circle intersection, no law of cosines) and reads
/// no velocity, no force and no moment balance — the coupler's pull and the triangle's force
/// balance that the Evaluator computes never appear.
///
/// On the four-bar models (`excavator_full`, with a slew drive and a cylinder pair;
/// `linkage_crane`, with a telescope on the output link) and on `model.yaml` (triangles only). Negative
/// controls on the four-bar model, the positions taken from a variant: the coupler's output pin
/// moved 1 cm (the YAML text edited and loaded again), and the bucket's mass 1 % higher; each
/// must disagree by far more than the tolerance.
#[test]
fn static_equilibrium_by_virtual_work_from_positions() {
    let text = linkage_text();
    let linkage = Model::from_str_named(&text, "excavator_full.yaml").expect("excavator_full loads");
    assert!(
        linkage.structures.iter().any(|s| s.revolute.four_bar.is_some()),
        "excavator_full has no four-bar"
    );
    let default = crate::common::default_model();
    let crane_path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/models/linkage_crane.yaml");
    let crane = Model::from_path(crane_path).expect("linkage_crane loads");
    let mut measured = Vec::new();
    for (name, model) in [("excavator_full", &linkage), ("linkage_crane", &crane), ("model.yaml", &default)] {
        let worst = worst_disagreement(model, model, &spread_states(model));
        println!("{name}: static forces against virtual work, worst relative {worst:.2e}");
        assert!(worst <= STATIC_TOL, "{name}: static forces disagree with virtual work by {worst:.3e}");
        measured.push(worst);
    }

    let states = spread_states(&linkage);
    // (a) The output pin 1 cm further along the bucket's x axis.
    let (good, bad) = ("  cx: -0.32 ", "  cx: -0.33 ");
    assert_eq!(text.matches(good).count(), 1, "the output pin's constant `cx` is written once");
    let shifted =
        Model::from_str_named(&text.replacen(good, bad, 1), "shifted.yaml").expect("the variant loads");
    let fb = |m: &Model| m.structures.iter().find_map(|s| s.revolute.four_bar.clone()).expect("a four-bar");
    assert!((fb(&shifted).output_pin[0] - fb(&linkage).output_pin[0] + 0.01).abs() < 1e-12);
    // (b) The bucket 1 % heavier.
    let mut heavier = linkage.clone();
    let bucket = heavier.bodies.iter().position(|b| b.name == "bucket").expect("a bucket body");
    heavier.bodies[bucket].mass *= 1.01;
    for (what, variant) in [("output pin moved 1 cm", &shifted), ("bucket mass +1 %", &heavier)] {
        let worst = worst_disagreement(&linkage, variant, &states);
        println!("control {what}: worst relative {worst:.2e}");
        assert!(worst > 100.0 * STATIC_TOL, "control {what}: disagreement {worst:.3e} is not resolved");
    }
}
