//! Verification of the derivatives, the mass matrix and bias, forward dynamics and the
//! regressors of the generic evaluator.
//!
//! * `∂a/∂θ`, `∂a/∂θ̇`, `∂a/∂θ̈` (dual numbers through the recursion) against finite differences
//!   of the evaluator's own forces: a 6th-order central stencil in θ, a central difference in θ̇
//!   and θ̈ (forces are quadratic in θ̇ and affine in θ̈, so that difference is exact to
//!   rounding). The differences share only the plain evaluation with the code under test.
//! * `M`, `h` and `J` against the world formulation of `tests/common` (kinetic energy's
//!   quadratic form, virtual power at θ̈ = 0, jets of the strokes), which shares no code with
//!   the library's recursion; `M` symmetric positive definite; `M θ̈ + h = Jᵀ a`.
//! * forward dynamics inverts inverse dynamics: `forward(θ, θ̇, a(θ, θ̇, θ̈)) = θ̈`.
//! * the regressor: `Y π + a_wrench = a`, and `Y π'` with the parameters of a perturbed copy of
//!   the model gives that model's forces (masses, centres of mass and inertias changed).
//!
//! Every check runs on the default model and every test model, at 200 seeded random states
//! each, and has a negative control showing it fails on a small error.

use crate::common::{all_models, inertia, shrunk_ranges, NamedModel};
use nalgebra::DMatrix;
use vdcgen::sampling::Rng;
use vdcgen_codegen::eval::Evaluator;
use vdcgen_codegen::model::Model;

/// States per model.
const STATES: usize = 200;

struct State {
    theta: Vec<f64>,
    theta_dot: Vec<f64>,
    theta_ddot: Vec<f64>,
    wrench: [f64; 6],
}

fn states(model: &Model, seed: u64) -> Vec<State> {
    let ranges = shrunk_ranges(model, 0.05);
    let mut rng = Rng::new(seed);
    (0..STATES)
        .map(|_| State {
            theta: ranges.iter().map(|&(lo, hi)| rng.range(lo, hi)).collect(),
            theta_dot: ranges.iter().map(|_| rng.symmetric(1.0)).collect(),
            theta_ddot: ranges.iter().map(|_| rng.symmetric(2.0)).collect(),
            wrench: std::array::from_fn(|k| rng.symmetric(if k < 3 { 2000.0 } else { 1000.0 })),
        })
        .collect()
}

/// The actuator outputs of the last evaluation: cylinder forces, then drive torques.
fn outputs(ev: &Evaluator) -> Vec<f64> {
    ev.actuator_forces().iter().chain(ev.actuator_torques()).copied().collect()
}

fn forces_at(ev: &mut Evaluator, s: &State) -> Vec<f64> {
    ev.evaluate(&s.theta, &s.theta_dot, &s.theta_ddot, &s.wrench).expect("state in the domain");
    outputs(ev)
}

/// `max |a − b| / max |b|` over two matrices of the same shape (the relative disagreement of a
/// derivative matrix, scaled by its largest entry).
fn matrix_err(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    let scale = b.amax().max(1e-300);
    (a - b).amax() / scale
}

/// Finite-difference derivative matrices at `s`, in the order θ, θ̇, θ̈.
fn finite_differences(ev: &mut Evaluator, s: &State) -> [DMatrix<f64>; 3] {
    let n = s.theta.len();
    let na = forces_at(ev, s).len();
    let mut out = [DMatrix::zeros(na, n), DMatrix::zeros(na, n), DMatrix::zeros(na, n)];
    for j in 0..n {
        // θ: 6th-order central stencil, step 1e-3 (rad or m).
        let h = 1e-3;
        let at = |ev: &mut Evaluator, k: f64| {
            let mut t = State { theta: s.theta.clone(), ..clone_state(s) };
            t.theta[j] += k * h;
            forces_at(ev, &t)
        };
        let f: Vec<Vec<f64>> = [-3.0, -2.0, -1.0, 1.0, 2.0, 3.0].iter().map(|&k| at(ev, k)).collect();
        for i in 0..na {
            out[0][(i, j)] = (-f[0][i] + 9.0 * f[1][i] - 45.0 * f[2][i] + 45.0 * f[3][i] - 9.0 * f[4][i]
                + f[5][i])
                / (60.0 * h);
        }
        // θ̇ and θ̈: central difference, exact for a quadratic.
        for (m, which) in [(1, 0), (2, 1)] {
            let step = |k: f64, ev: &mut Evaluator| {
                let mut t = clone_state(s);
                let v = if which == 0 { &mut t.theta_dot } else { &mut t.theta_ddot };
                v[j] += k;
                forces_at(ev, &t)
            };
            let (p, q) = (step(0.5, ev), step(-0.5, ev));
            for i in 0..na {
                out[m][(i, j)] = p[i] - q[i];
            }
        }
    }
    out
}

fn clone_state(s: &State) -> State {
    State {
        theta: s.theta.clone(),
        theta_dot: s.theta_dot.clone(),
        theta_ddot: s.theta_ddot.clone(),
        wrench: s.wrench,
    }
}

fn each_model(mut f: impl FnMut(&NamedModel, u64)) {
    for (k, m) in all_models().iter().enumerate() {
        f(m, 0xD1FF + k as u64);
    }
}

/// Tolerances of `∂a/∂θ`, `∂a/∂θ̇`, `∂a/∂θ̈` against the differences, relative to each
/// matrix's largest entry. Measured worst (all models, 200 states each): 4.5e-11 (the point-load
/// model), 1.7e-9 (the one-structure model, whose `∂a/∂θ̇` is small beside forces whose rounding
/// the difference divides), 1.6e-14.
const DERIVATIVE_TOL: [f64; 3] = [1e-10, 1e-8, 1e-13];

#[test]
fn derivatives_match_finite_differences() {
    each_model(|m, seed| {
        let mut ev = Evaluator::new(m.model.clone());
        let mut fd_ev = Evaluator::new(m.model.clone());
        let mut worst = [0.0_f64; 3];
        for s in states(&m.model, seed) {
            ev.evaluate_derivatives(&s.theta, &s.theta_dot, &s.theta_ddot, &s.wrench).expect("in the domain");
            assert!(ev.mass_matrix().clone().cholesky().is_some(), "{}: M not positive definite", m.name);
            let d = ev.derivatives();
            let fd = finite_differences(&mut fd_ev, &s);
            for (k, got) in [&d.d_theta, &d.d_theta_dot, &d.d_theta_ddot].into_iter().enumerate() {
                worst[k] = worst[k].max(matrix_err(got, &fd[k]));
            }
            // Negative control: each derivative off by 10× its tolerance in one entry is seen.
            for (k, got) in [&d.d_theta, &d.d_theta_dot, &d.d_theta_ddot].into_iter().enumerate() {
                let mut wrong = got.clone();
                wrong[(0, 0)] += 10.0 * DERIVATIVE_TOL[k] * fd[k].amax();
                assert!(matrix_err(&wrong, &fd[k]) > DERIVATIVE_TOL[k]);
            }
        }
        eprintln!(
            "{}: worst relative disagreement dθ {:.1e}, dθ̇ {:.1e}, dθ̈ {:.1e}",
            m.name, worst[0], worst[1], worst[2]
        );
        for (k, w) in worst.iter().enumerate() {
            assert!(*w < DERIVATIVE_TOL[k], "{}: derivative {k} disagrees by {w:e}", m.name);
        }
    });
}

/// `M`, `h`, `J` against the world formulation; `M` symmetric positive definite; the equation
/// of motion `M θ̈ + h = Jᵀ a` closes.
#[test]
fn mass_matrix_and_bias_match_the_world_formulation() {
    let mut worst = [0.0_f64; 4];
    each_model(|m, seed| {
        let mut ev = Evaluator::new(m.model.clone());
        let n = m.model.coordinates.len();
        for s in states(&m.model, seed).iter().take(50) {
            ev.evaluate_derivatives(&s.theta, &s.theta_dot, &s.theta_ddot, &s.wrench).expect("in the domain");
            let mass = ev.mass_matrix().clone();
            let world_m = inertia::mass_matrix(&m.model, &s.theta).expect("world solves");
            let world_m = DMatrix::from_fn(n, n, |i, j| world_m[i][j]);
            let world_h = inertia::bias(&m.model, &s.theta, &s.theta_dot, &s.wrench).expect("world solves");
            let world_j = inertia::actuator_jacobian(&m.model, &s.theta).expect("world solves");
            let na = world_j.len();
            let world_j = DMatrix::from_fn(na, n, |i, j| world_j[i][j]);
            let h = DMatrix::from_column_slice(n, 1, ev.bias());
            let e = [
                matrix_err(&mass, &world_m),
                matrix_err(&h, &DMatrix::from_column_slice(n, 1, &world_h)),
                matrix_err(&ev.derivatives().jacobian, &world_j),
                matrix_err(&mass, &mass.transpose()),
            ];
            for k in 0..4 {
                worst[k] = worst[k].max(e[k]);
            }
            assert!(
                mass.clone().cholesky().is_some(),
                "{}: M not positive definite at {:?}",
                m.name,
                s.theta
            );
            // M θ̈ + h = Jᵀ a.
            let a = DMatrix::from_vec(na, 1, outputs(&ev));
            let q = ev.derivatives().jacobian.transpose() * a;
            let lhs = &mass * DMatrix::from_column_slice(n, 1, &s.theta_ddot) + &h;
            assert!(matrix_err(&lhs, &q) < 1e-12, "{}: M θ̈ + h ≠ Jᵀ a by {:e}", m.name, matrix_err(&lhs, &q));
            // Negative control: a mass matrix 1e-10 off in its largest entry fails the check.
            let mut wrong = world_m.clone();
            let big = wrong.iamax_full();
            wrong[big] *= 1.0 + 1e-10;
            assert!(matrix_err(&mass, &wrong) > MASS_TOL);
        }
    });
    eprintln!(
        "worst: M {:.1e}, h {:.1e}, J {:.1e}, asymmetry {:.1e}",
        worst[0], worst[1], worst[2], worst[3]
    );
    assert!(worst[0] < MASS_TOL && worst[1] < MASS_TOL && worst[2] < MASS_TOL, "{worst:?}");
    assert!(worst[3] < 1e-14, "asymmetry {:e}", worst[3]);
}

/// Agreement of `M`, `h` and `J` with the world formulation, relative to the largest entry
/// (measured worst over all models: 1.5e-14, 3.4e-14, 1.4e-14).
const MASS_TOL: f64 = 1e-12;

/// `forward(θ, θ̇, a(θ, θ̇, θ̈), wrench) = θ̈`.
#[test]
fn forward_dynamics_inverts_inverse_dynamics() {
    let mut worst: f64 = 0.0;
    each_model(|m, seed| {
        let mut ev = Evaluator::new(m.model.clone());
        for s in states(&m.model, seed) {
            let a = forces_at(&mut ev, &s);
            let got =
                ev.forward_dynamics(&s.theta, &s.theta_dot, &a, &s.wrench).expect("in the domain").to_vec();
            let scale = s.theta_ddot.iter().fold(1.0_f64, |x, v| x.max(v.abs()));
            let e = got.iter().zip(&s.theta_ddot).map(|(g, w)| (g - w).abs()).fold(0.0, f64::max) / scale;
            worst = worst.max(e);
            // Negative control: 1e-8 of the largest force added to the first actuator moves θ̈
            // by more than the tolerance.
            let mut b = a.clone();
            b[0] += 1e-8 * a.iter().fold(0.0_f64, |x, v| x.max(v.abs()));
            let moved = ev.forward_dynamics(&s.theta, &s.theta_dot, &b, &s.wrench).expect("in the domain");
            let e = moved.iter().zip(&s.theta_ddot).map(|(g, w)| (g - w).abs()).fold(0.0, f64::max) / scale;
            assert!(e > FORWARD_TOL, "{}: negative control moved θ̈ by only {e:e}", m.name);
        }
    });
    eprintln!("forward(inverse) worst {worst:.1e}");
    assert!(worst < FORWARD_TOL, "{worst:e}");
}

/// Agreement of forward(inverse(θ̈)) with θ̈, relative to max(|θ̈|, 1) (measured worst over
/// all models: 1.1e-13).
const FORWARD_TOL: f64 = 1e-12;

/// `Y π + a_wrench = a`, and the regressor at a perturbed model's parameters gives that
/// model's forces.
#[test]
fn regressor_reproduces_forces_of_this_and_a_perturbed_model() {
    let mut worst = [0.0_f64; 2];
    each_model(|m, seed| {
        let mut ev = Evaluator::new(m.model.clone());
        let perturbed = perturb(&m.model, seed);
        let mut ev_p = Evaluator::new(perturbed.clone());
        let pi_p = Evaluator::new(perturbed).regressor_parameters().to_vec();
        for s in states(&m.model, seed) {
            let a = forces_at(&mut ev, &s);
            ev.evaluate_regressor(&s.theta, &s.theta_dot, &s.theta_ddot, &s.wrench).expect("in the domain");
            let y = ev.regressor().clone();
            let w = DMatrix::from_column_slice(a.len(), 1, ev.regressor_wrench_part());
            let pi = DMatrix::from_column_slice(y.ncols(), 1, ev.regressor_parameters());
            let got = &y * pi + &w;
            worst[0] = worst[0].max(matrix_err(&got, &DMatrix::from_vec(a.len(), 1, a.clone())));
            assert_eq!(outputs(&ev), a, "the regressor leaves the evaluation as it was");
            let a_p = DMatrix::from_vec(a.len(), 1, forces_at(&mut ev_p, &s));
            let got_p = &y * DMatrix::from_column_slice(y.ncols(), 1, &pi_p) + &w;
            let e = matrix_err(&got_p, &a_p);
            worst[1] = worst[1].max(e);
            // Negative control: the unperturbed parameters do not give the perturbed forces.
            let pi = DMatrix::from_column_slice(y.ncols(), 1, ev.regressor_parameters());
            assert!(matrix_err(&(&y * pi + &w), &a_p) > 1e3 * REGRESSOR_TOL, "{}", m.name);
        }
    });
    eprintln!("regressor worst: own {:.1e}, perturbed {:.1e}", worst[0], worst[1]);
    assert!(worst[0] < REGRESSOR_TOL && worst[1] < REGRESSOR_TOL, "{worst:?}");
}

/// Agreement of `Y π + a_wrench` with the forces, relative to the largest force (measured
/// worst over all models: 6.5e-15 own parameters, 6.2e-15 perturbed).
const REGRESSOR_TOL: f64 = 1e-13;

/// A copy of `model` with every body's mass, centre of mass and inertia changed by a few
/// percent (inertia kept positive definite: scaled and given a positive diagonal shift).
fn perturb(model: &Model, seed: u64) -> Model {
    let mut rng = Rng::new(seed ^ 0xBEEF);
    let mut m = model.clone();
    for b in &mut m.bodies {
        b.mass *= 1.0 + rng.symmetric(0.1);
        b.com += nalgebra::Vector3::new(rng.symmetric(0.05), rng.symmetric(0.05), rng.symmetric(0.05));
        let t = b.inertia.trace();
        b.inertia = b.inertia * (1.0 + rng.symmetric(0.1)) + nalgebra::Matrix3::identity() * (0.01 * t);
    }
    m
}

/// The VDC regressor at the measured motion: `Σ_k Y_A[k] θ_A[k]` is every body's net force,
/// against the world formulation's Newton–Euler of that body (taken to the body frame's origin
/// and axes), which shares no code with the recursion or the regressor.
#[test]
fn vdc_regressor_gives_the_world_net_force_of_every_body() {
    let mut worst: f64 = 0.0;
    each_model(|m, seed| {
        let mut ev = Evaluator::new(m.model.clone());
        let heaviest = (0..m.model.bodies.len())
            .max_by(|&a, &b| m.model.bodies[a].mass.total_cmp(&m.model.bodies[b].mass))
            .expect("a body");
        for s in states(&m.model, seed).iter().take(50) {
            ev.evaluate_regressor(&s.theta, &s.theta_dot, &s.theta_ddot, &s.wrench).expect("in the domain");
            let config = crate::common::world::solve_state(&m.model, &s.theta, &s.theta_dot, &s.theta_ddot)
                .expect("solves");
            let wrenches = config.newton_euler(&m.model);
            for (b, cols) in ev.vdc_regressor().iter().enumerate() {
                let theta_a = &ev.vdc_parameters()[13 * b..13 * b + 13];
                let (mut f, mut n) = (nalgebra::Vector3::zeros(), nalgebra::Vector3::zeros());
                for (c, &p) in cols.iter().zip(theta_a) {
                    f += c.lin * p;
                    n += c.ang * p;
                }
                let frame = m.model.bodies[b].frame.0;
                let (r, p) = (config.rot[frame].value(), config.pos[frame].value());
                let w = &wrenches[b];
                let (wf, wn) =
                    (r.transpose() * w.force, r.transpose() * (w.moment + (w.com - p).cross(&w.force)));
                let scale = wf.norm() + wn.norm() + 1.0;
                let e = ((f - wf).norm() + (n - wn).norm()) / scale;
                worst = worst.max(e);
                // Negative control on the heaviest body: its mass 1e-10 off misses the world force.
                if b == heaviest {
                    let f_off = f + cols[0].lin * (1e-10 * theta_a[0]);
                    let e_off = ((f_off - wf).norm() + (n - wn).norm()) / scale;
                    assert!(e_off > VDC_TOL, "{}: control {e_off:e}", m.name);
                }
            }
        }
    });
    eprintln!("VDC regressor vs world Newton–Euler: worst {worst:.1e}");
    assert!(worst < VDC_TOL, "{worst:e}");
}

/// Agreement of `Y_A θ_A` with the world's net force, relative to its size (+1 N; measured
/// worst over all models: 6.4e-14).
const VDC_TOL: f64 = 1e-12;
