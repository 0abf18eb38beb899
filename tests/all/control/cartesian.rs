//! Cartesian mode: the Jacobian, the required rates, and θ̈_r through the whole controller.

use super::common::all_models;
use super::required::frozen;
use super::{get, measurement, put, rel, states};
use nalgebra::{DMatrix, Vector3};
use vdcgen::sampling::Rng;
use vdcgen_codegen::control::layout::{ControlLayout, Group, Mode};
use vdcgen_codegen::eval::control::GenericController;
use vdcgen_codegen::model::Model;
use vdcgen_codegen::spatial::Force;
use vdcgen_codegen::vdc::{closure, kinematics, Input, Mechanism, Workspace};

/// World position of frame `frame`'s origin at `theta`.
fn position(mech: &Mechanism<f64>, ws: &mut Workspace<f64>, theta: &[f64], frame: usize) -> Vector3<f64> {
    let zeros = vec![0.0; theta.len()];
    let input = Input { theta, theta_dot: &zeros, theta_ddot: &zeros, wrench: Force::zero() };
    closure::close_loops(mech, &input, ws);
    kinematics::forward(mech, ws);
    ws.world_pos[frame]
}

/// 4th-order central difference of `f` at 0 with step `h`.
fn central<T: FnMut(f64) -> Vector3<f64>>(mut f: T, h: f64) -> Vector3<f64> {
    let (a, b, c, d) = (f(-2.0 * h), f(-h), f(h), f(2.0 * h));
    (a - b * 8.0 + c * 8.0 - d) / (12.0 * h)
}

fn cartesian_reference(l: &ControlLayout, x: &[f64; 3], v: &[f64; 3], a: &[f64; 3]) -> Vec<f64> {
    let mut r = vec![0.0; l.len(Group::Reference)];
    put(l, Group::Reference, &mut r, "position", x);
    put(l, Group::Reference, &mut r, "velocity", v);
    put(l, Group::Reference, &mut r, "acceleration", a);
    r
}

/// A random Cartesian target near `p`.
fn target(rng: &mut Rng, p: &Vector3<f64>) -> [[f64; 3]; 3] {
    let mut r = |a: f64| std::array::from_fn(|_| rng.symmetric(a));
    let d: [f64; 3] = r(0.01);
    [[p.x + d[0], p.y + d[1], p.z + d[2]], r(0.3), r(1.0)]
}

/// The best-conditioned set of world axes for the Jacobian columns `j`, as many as the rank
/// allows (at most 3, at most the coordinates): its `JJᵀ`'s smallest eigenvalue relative to the
/// largest (above 1e-6), and the axes.
fn best_axes(j: &DMatrix<f64>) -> (f64, [bool; 3]) {
    for m in (1..=j.ncols().min(3)).rev() {
        let mut best = (0.0, [false; 3]);
        for mask in 1u8..8 {
            let axes: [bool; 3] = std::array::from_fn(|i| mask >> i & 1 == 1);
            if axes.iter().filter(|&&a| a).count() != m {
                continue;
            }
            let rows: Vec<usize> = (0..3).filter(|&i| axes[i]).collect();
            let jc = DMatrix::from_fn(rows.len(), j.ncols(), |r, c| j[(rows[r], c)]);
            let e = (&jc * jc.transpose()).symmetric_eigenvalues();
            let ratio = e.min() / e.max().max(1e-300);
            if ratio > best.0 {
                best = (ratio, axes);
            }
        }
        if best.0 > 1e-6 {
            return best;
        }
    }
    (0.0, [false; 3])
}

fn controller(model: &Model, axes: [bool; 3], damping: f64) -> GenericController {
    let c = frozen(model, Mode::Cartesian, "cartesian_axes", &axes.map(|a| if a { 1.0 } else { 0.0 }));
    let mut config = c.config().to_vec();
    put(c.layout(), Group::Config, &mut config, "cartesian_damping", &[damping]);
    c.with_values(config).expect("config")
}

/// `J` (the dual Jacobian passes) against the 4th-order central difference of the end-effector
/// origin's world position (h = 1e-3, rounding-limited): measured worst 3.0e-10 (forestry
/// crane, relative to the largest entry of the column, floor 1e-3 m; 1.2e-12 the others).
/// Then, with the best-conditioned axes (as many as the rank allows, up to 3) and zero
/// damping, `J θ̇_r = ẋ_d + Λ(x_d − p)` on them: measured worst 1.5e-14 (floor 1e-3 m/s).
/// Negative controls: the difference of the end-effector's parent frame origin; damping 0.05 m.
#[test]
fn jacobian_and_required_rates() {
    const J_TOL: f64 = 1e-8;
    const U_TOL: f64 = 1e-12;
    let (mut worst_j, mut worst_u, mut neg_j, mut neg_u) = (0.0f64, 0.0f64, f64::MAX, f64::MAX);
    for named in all_models() {
        let model = &named.model;
        let mech = Mechanism::<f64>::new(model);
        let mut ws = Workspace::new(&mech);
        let ee = mech.end_effector;
        let parent = mech.frames[ee].parent.expect("the end effector has a parent");
        let offset = mech.frames[ee].translation.norm() > 1e-3;
        let mut rng = Rng::new(33);
        let mut c = controller(model, [true, true, false], 0.05);
        let n = model.coordinates.len();
        let (mut model_neg_j, mut model_neg_u, mut used, mut model_j) = (0.0f64, 0.0f64, 0, 0.0f64);
        for s in states(model, 12).iter().take(40) {
            let p = position(&mech, &mut ws, &s.theta, ee);
            let [x, v, a] = target(&mut rng, &p);
            let l = c.layout().clone();
            let m = measurement(&l, model, &s.theta, &s.theta_dot);
            c.reset();
            c.step(&m, &cartesian_reference(&l, &x, &v, &a))
                .unwrap_or_else(|e| panic!("{}: {e}", named.name));
            let theta = c.scratch().theta.clone();
            let jac = DMatrix::from_fn(3, n, |i, j| c.scratch().cartesian.jacobian[j][i].re);
            for j in 0..n {
                let shifted = |frame: usize, ws: &mut Workspace<f64>| {
                    let mut ws2 = ws.clone();
                    central(
                        |t| {
                            let mut th = theta.clone();
                            th[j] += t;
                            position(&mech, &mut ws2, &th, frame)
                        },
                        1e-3,
                    )
                };
                let fd = shifted(ee, &mut ws);
                let col: Vec<f64> = (0..3).map(|i| jac[(i, j)]).collect();
                model_j = model_j.max(rel(&col, fd.as_slice(), 1e-3));
                if offset {
                    model_neg_j = model_neg_j.max(rel(&col, shifted(parent, &mut ws).as_slice(), 1e-3));
                }
            }
            // J θ̇_r = u on well-conditioned axes, zero damping.
            let (ratio, axes) = best_axes(&jac);
            if ratio < 1e-6 {
                continue;
            }
            used += 1;
            for (damping, negative) in [(0.0, false), (0.05, true)] {
                let mut c2 = controller(model, axes, damping);
                let l = c2.layout().clone();
                let cmd = c2.step(&m, &cartesian_reference(&l, &x, &v, &a)).expect("steps").to_vec();
                let rates = get(&l, Group::Command, &cmd, "theta_dot");
                let lam = get(&l, Group::Config, c2.config(), "cartesian_gain").to_vec();
                let p = c2.scratch().ws.world_pos[ee];
                let (mut got, mut want) = (Vec::new(), Vec::new());
                for i in (0..3).filter(|&i| axes[i]) {
                    got.push((0..n).map(|j| jac[(i, j)] * rates[j]).sum::<f64>());
                    want.push(v[i] + lam[i] * (x[i] - p[i]));
                }
                let r = rel(&got, &want, 1e-3);
                if negative {
                    model_neg_u = model_neg_u.max(r);
                } else {
                    worst_u = worst_u.max(r);
                }
            }
        }
        assert!(used >= 10, "{}: only {used} well-conditioned states", named.name);
        eprintln!(
            "{}: J {model_j:.2e}, negative {model_neg_j:.2e}, Jθ̇_r negative {model_neg_u:.2e}",
            named.name
        );
        worst_j = worst_j.max(model_j);
        if offset {
            neg_j = neg_j.min(model_neg_j);
        }
        neg_u = neg_u.min(model_neg_u);
    }
    eprintln!("J worst {worst_j:.2e}, J θ̇_r worst {worst_u:.2e}");
    assert!(worst_j < J_TOL, "J worst {worst_j:e}");
    assert!(worst_u < U_TOL, "J θ̇_r worst {worst_u:e}");
    assert!(neg_j > 100.0 * J_TOL && neg_u > 100.0 * U_TOL, "negative controls {neg_j:e} {neg_u:e}");
}

/// θ̈_r (the tangent of the DLS solve, with J̇ from the dual Jacobian passes) against the
/// 4th-order central difference in time of θ̇_r from fresh controllers along
/// `θ(t) = θ + θ̇t`, `x_d(t) = x_d + ẋ_d t + ẍ_d t²/2` (h = 1e-4 s; damping 0.05 m keeps the
/// solve smooth everywhere). Measured worst 1.4e-10 (relative, floor 1e-2). Negative control:
/// the difference with θ held still.
#[test]
fn required_acceleration_is_the_time_derivative_of_the_required_rate() {
    const TOL: f64 = 1e-8;
    let (mut worst, mut neg) = (0.0f64, f64::MAX);
    for named in all_models() {
        let model = &named.model;
        let mech = Mechanism::<f64>::new(model);
        let mut ws = Workspace::new(&mech);
        let mut c = controller(model, [true, true, false], 0.05);
        let l = c.layout().clone();
        let mut rng = Rng::new(44);
        let mut model_neg = 0.0f64;
        for s in states(model, 13).iter().take(20) {
            let p = position(&mech, &mut ws, &s.theta, mech.end_effector);
            let [x, v, a] = target(&mut rng, &p);
            let mut rate_at = |t: f64, moving: bool| -> Vec<f64> {
                let th: Vec<f64> = (0..s.theta.len())
                    .map(|k| s.theta[k] + if moving { s.theta_dot[k] * t } else { 0.0 })
                    .collect();
                let xt: [f64; 3] = std::array::from_fn(|i| x[i] + v[i] * t + 0.5 * a[i] * t * t);
                let vt: [f64; 3] = std::array::from_fn(|i| v[i] + a[i] * t);
                c.reset();
                let m = measurement(&l, model, &th, &s.theta_dot);
                let cmd = c.step(&m, &cartesian_reference(&l, &xt, &vt, &a)).expect("steps");
                get(&l, Group::Command, cmd, "theta_dot").to_vec()
            };
            let h = 1e-4;
            let mut fd = |moving: bool| -> Vec<f64> {
                let r: Vec<Vec<f64>> =
                    [-2.0, -1.0, 1.0, 2.0].iter().map(|&k| rate_at(k * h, moving)).collect();
                (0..r[0].len())
                    .map(|j| (r[0][j] - 8.0 * r[1][j] + 8.0 * r[2][j] - r[3][j]) / (12.0 * h))
                    .collect()
            };
            let (moving, still) = (fd(true), fd(false));
            c.reset();
            c.step(&measurement(&l, model, &s.theta, &s.theta_dot), &cartesian_reference(&l, &x, &v, &a))
                .expect("steps");
            let dual = c.scratch().theta_r_dot.clone();
            worst = worst.max(rel(&dual, &moving, 1e-2));
            model_neg = model_neg.max(rel(&dual, &still, 1e-2));
        }
        eprintln!("{}: θ̈_r negative {model_neg:.2e}", named.name);
        neg = neg.min(model_neg);
    }
    eprintln!("θ̈_r worst {worst:.2e}");
    assert!(worst < TOL, "θ̈_r worst {worst:e}");
    assert!(neg > 100.0 * TOL, "negative control {neg:e}");
}
