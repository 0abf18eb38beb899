//! The demonstration motions of `vdcgen::reference` against formulations that share no code
//! with them: the published numbers (vdc-control.md §2.2, §4), numerical quadrature of the
//! velocity, finite differences, and the corners of the published diamond. Each check has a
//! negative control: the same check applied to a plausible wrong motion fails.

use crate::common::alloc::allocations;
use std::f64::consts::{PI, TAU};
use vdcgen::codegen::model::{Model, MotionKind};
use vdcgen::reference::{self, CartesianPath, ReferenceError};

fn model() -> Model {
    Model::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/model.yaml")).unwrap_or_else(|e| panic!("{e}"))
}

/// The published joint-mode rates (vdc-control.md §2.2): amplitude (per s) and frequency (Hz)
/// of θ̇1d, θ̇2d, ẋ_t2d, and the published drift `2A/ω` from home (+21.2°, +19.1°, +0.159 m).
const PUBLISHED: [(f64, f64, f64); 3] = [
    (10.0 * PI / 180.0, 0.15, 21.2 * PI / 180.0),
    (15.0 * PI / 180.0, 0.25, 19.1 * PI / 180.0),
    (0.1, 0.2, 0.159),
];

/// The joint reference at `t`: (θ, θ̇, θ̈).
fn joint(model: &Model, t: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = model.coordinates.len();
    let (mut a, mut b, mut c) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    reference::joint_reference(model, t, &mut a, &mut b, &mut c).unwrap();
    (a, b, c)
}

/// Largest |θ(t) − θ(0) − ∫₀ᵗ θ̇| over `t` in [0, 30] s, every 0.25 s, the integral by composite
/// Simpson with h = 1 ms over the rate `rate(t)` (one value per coordinate).
fn quadrature_defect(position: &dyn Fn(f64) -> Vec<f64>, rate: &dyn Fn(f64) -> Vec<f64>) -> f64 {
    let h = 1e-3;
    let start = position(0.0);
    let mut integral = vec![0.0; start.len()];
    let mut worst = 0.0f64;
    // Each Simpson panel spans [t, t + 2h]; every 125 panels is 0.25 s.
    for panel in 0..15_000 {
        let t = 2.0 * h * panel as f64;
        let (f0, f1, f2) = (rate(t), rate(t + h), rate(t + 2.0 * h));
        for k in 0..integral.len() {
            integral[k] += h / 3.0 * (f0[k] + 4.0 * f1[k] + f2[k]);
        }
        if (panel + 1) % 125 == 0 {
            let p = position(t + 2.0 * h);
            for k in 0..integral.len() {
                worst = worst.max((p[k] - start[k] - integral[k]).abs());
            }
        }
    }
    worst
}

/// Largest |θ̈(t) − (θ̇(t + h) − θ̇(t − h))/2h|, h = 0.1 ms, over [0, 30] s every 10 ms.
fn derivative_defect(rate: &dyn Fn(f64) -> Vec<f64>, acceleration: &dyn Fn(f64) -> Vec<f64>) -> f64 {
    let h = 1e-4;
    let mut worst = 0.0f64;
    for i in 0..=3000 {
        let t = i as f64 * 0.01;
        let (a, vp, vm) = (acceleration(t), rate(t + h), rate(t - h));
        for k in 0..a.len() {
            worst = worst.max((a[k] - (vp[k] - vm[k]) / (2.0 * h)).abs());
        }
    }
    worst
}

/// model.yaml's joint reference is the published one: its rates are the published sines, its
/// positions their integral from home (Simpson quadrature), its accelerations their derivative
/// (central differences), and it drifts from home by the published amounts, inside the ranges.
///
/// Measured worst: quadrature 1.2e-14 (rounding of the sum), derivative 1.7e-9 (the
/// difference's truncation, `h²Aω³/6`). Negative controls: the same sines taken as positions fail the quadrature by
/// 0.2; the published forward-Euler integral at T = 1 ms lags by up to `A·T/2` (1.3e-4 rad),
/// far above the tolerance; accelerations of the position reading fail the derivative check.
#[test]
fn the_velocity_demo_integrates_its_rates_exactly() {
    let model = model();
    assert!(model.reference_motion.iter().all(|m| m.kind == MotionKind::Velocity), "the published demo");
    let home = model.home();
    // The rates are the published sines (no shared code: the numbers of vdc-control.md §2.2).
    for i in 0..=300 {
        let t = i as f64 * 0.1;
        let (_, rate, _) = joint(&model, t);
        for (k, &(a, f, _)) in PUBLISHED.iter().enumerate() {
            assert!((rate[k] - a * (TAU * f * t).sin()).abs() < 1e-15, "t = {t}, coordinate {k}");
        }
    }
    let position = |t| joint(&model, t).0;
    let rate = |t| joint(&model, t).1;
    let acceleration = |t| joint(&model, t).2;
    let q = quadrature_defect(&position, &rate);
    let d = derivative_defect(&rate, &acceleration);
    eprintln!("velocity demo: quadrature defect {q:.2e}, derivative defect {d:.2e}");
    assert!(q < 1e-12, "position is not the integral of the rate: {q:e}");
    assert!(d < 1e-7, "acceleration is not the derivative of the rate: {d:e}");

    // Negative controls.
    let as_position = |t: f64| -> Vec<f64> {
        let mut th = home.clone();
        for (k, &(a, f, _)) in PUBLISHED.iter().enumerate() {
            th[k] += a * (TAU * f * t).sin();
        }
        th
    };
    let wrong = quadrature_defect(&as_position, &rate);
    assert!(wrong > 0.1, "the position reading passes the quadrature: {wrong:e}");
    let euler = |t: f64| -> Vec<f64> {
        // The published integration: y[k+1] = y[k] + T·ẏ_d(kT), T = 1 ms.
        let steps = (t / 1e-3).round() as usize;
        let mut th = home.clone();
        for j in 0..steps {
            let v = rate(j as f64 * 1e-3);
            for k in 0..th.len() {
                th[k] += 1e-3 * v[k];
            }
        }
        th
    };
    let lag = (0..=40).map(|i| i as f64 * 0.25).fold(0.0f64, |w, t| {
        let (e, x) = (euler(t), position(t));
        (0..3).fold(w, |w, k| w.max((e[k] - x[k]).abs()))
    });
    eprintln!("published forward Euler at 1 ms vs the exact integral: {lag:.2e} (bound A·T/2 = 1.31e-4)");
    assert!(lag > 1e-6 && lag < 1.4e-4, "forward Euler lags by {lag:e}");
    let position_acceleration = |t: f64| -> Vec<f64> {
        PUBLISHED.iter().map(|&(a, f, _)| -a * (TAU * f).powi(2) * (TAU * f * t).sin()).collect()
    };
    let wrong = derivative_defect(&rate, &position_acceleration);
    assert!(wrong > 1e-2, "a wrong acceleration passes the derivative check: {wrong:e}");

    // The drift: from home by +0 … 2A/ω (the published +21.2°, +19.1°, +0.159 m, to their
    // three digits), inside the coordinate ranges.
    let ranges = model.coordinate_ranges();
    let mut top = [0.0f64; 3];
    for i in 0..=60_000 {
        let th = position(i as f64 * 1e-3);
        for k in 0..3 {
            let off = th[k] - home[k];
            assert!(off >= 0.0 && th[k] >= ranges[k].0 && th[k] <= ranges[k].1, "{k}: {}", th[k]);
            top[k] = top[k].max(off);
        }
    }
    // Half a unit of the published last digit: 0.05°, 0.05°, 0.5 mm.
    let digits = [0.05 * PI / 180.0, 0.05 * PI / 180.0, 5e-4];
    for (k, &(_, _, drift)) in PUBLISHED.iter().enumerate() {
        assert!((top[k] - drift).abs() < digits[k], "coordinate {k}: drift {} vs published {drift}", top[k]);
    }
}

/// The published TCP at home, (2.7459, 0.3918, −0.0092) m (vdc-control.md §4, four decimals),
/// from the generic evaluator's forward kinematics. Measured: 3.0e-5 m (within the published
/// value's rounding, 5e-5). Negative control: with home θ1 0.1° higher the check fails.
#[test]
fn the_home_end_effector_is_the_published_tcp() {
    let model = model();
    let p = reference::home_end_effector(&model).unwrap();
    let published = [2.7459, 0.3918, -0.0092];
    let off = (0..3).fold(0.0f64, |w, i| w.max((p[i] - published[i]).abs()));
    eprintln!("home TCP {p:?}, published {published:?}: {off:.1e} m");
    assert!(off < 5e-5 + 1e-9, "{p:?}");
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/model.yaml")).unwrap();
    let moved = text.replacen("home: 45 * deg", "home: 45.1 * deg", 1);
    let q = reference::home_end_effector(&Model::from_str_named(&moved, "moved.yaml").unwrap()).unwrap();
    assert!((0..3).any(|i| (q[i] - published[i]).abs() > 5e-5), "negative control: {q:?}");
}

/// The quintic legs of a path: through every corner at the leg boundaries, at rest there
/// (velocity and acceleration zero), velocity and acceleration the derivatives of position and
/// velocity (central differences, h = 10 µs, every 1 ms, so also straddling the boundaries),
/// and acceleration continuous across the boundaries (C²: one-sided values 10 ns either side).
/// Returns the worst (corner, rest, velocity, acceleration, jump).
///
/// Straddling a boundary the difference of the velocity is only first-order accurate: the
/// path is C² but its jerk jumps there (from 60ΔP_k/T³ to 60ΔP_k+1/T³), so the defect is about
/// `h·(j₋ + j₊)/4` there, against `h²·p⁗/6` inside a leg.
fn path_defects(
    at: &dyn Fn(f64) -> ([f64; 3], [f64; 3], [f64; 3]),
    corners: &[[f64; 3]],
    leg: f64,
) -> [f64; 5] {
    let max3 = |a: [f64; 3], b: [f64; 3]| (0..3).fold(0.0f64, |w, i| w.max((a[i] - b[i]).abs()));
    let mut worst = [0.0f64; 5];
    for (k, c) in corners.iter().enumerate() {
        let (p, v, a) = at(k as f64 * leg);
        worst[0] = worst[0].max(max3(p, *c));
        worst[1] = worst[1].max(max3(v, [0.0; 3])).max(max3(a, [0.0; 3]));
        if k > 0 && k + 1 < corners.len() {
            let t = k as f64 * leg;
            worst[4] = worst[4].max(max3(at(t - 1e-8).2, at(t + 1e-8).2));
        }
    }
    let h = 1e-5;
    let samples = (leg * (corners.len() - 1) as f64 * 1e3).round() as usize;
    for i in 1..samples {
        let t = i as f64 * 1e-3;
        let (_, v, a) = at(t);
        let ((pp, vp, _), (pm, vm, _)) = (at(t + h), at(t - h));
        let fd = |x: [f64; 3], y: [f64; 3]| std::array::from_fn(|i| (x[i] - y[i]) / (2.0 * h));
        worst[2] = worst[2].max(max3(v, fd(pp, pm)));
        worst[3] = worst[3].max(max3(a, fd(vp, vm)));
    }
    worst
}

/// model.yaml's Cartesian path is the published diamond: home → A → B → C → D → A → home, 5 s
/// per leg, 30 s (vdc-control.md §4), z at home's z throughout, through every corner at rest,
/// C². Measured worst: corners 0, rest 0, velocity 7.1e-11 m/s (rounding of the difference),
/// acceleration 1.3e-6 m/s² (at a boundary, `h·(j₋ + j₊)/4`, see [`path_defects`]), jump
/// 5.3e-9 m/s² over ±10 ns (the jerk 60|ΔP|/T³ ≈ 0.34 m/s³ times 10 ns, both sides). Negative control: the same corners joined by cubic blends
/// `3τ² − 2τ³` (C¹: at rest at the corners but with jumps of 6|ΔP|/T² in acceleration) fail
/// the acceleration and jump checks.
#[test]
fn the_diamond_stops_at_every_corner_and_is_c2() {
    let model = model();
    let path = CartesianPath::of_model(&model).unwrap().expect("model.yaml has a cartesian_motion");
    assert_eq!((path.duration(), path.segment_duration()), (30.0, 5.0));
    assert_eq!(path.controlled(), [true, true, false]);
    let home = reference::home_end_effector(&model).unwrap();
    let z = home[2];
    let published = [[2.5, 1.0, z], [3.0, 1.5, z], [3.5, 1.0, z], [3.0, 0.5, z], [2.5, 1.0, z]];
    let corners: Vec<[f64; 3]> = std::iter::once(home).chain(published).chain([home]).collect();
    assert_eq!(path.waypoints(), &corners[..]);

    let worst = path_defects(&|t| path.at(t), &corners, 5.0);
    eprintln!(
        "diamond: corner {:.1e} m, rest {:.1e}, velocity {:.1e} m/s, acceleration {:.1e} m/s², jump {:.1e} m/s²",
        worst[0], worst[1], worst[2], worst[3], worst[4]
    );
    let tolerance = [1e-12, 1e-12, 1e-9, 2e-5, 1e-7];
    for (i, (w, tol)) in worst.iter().zip(tolerance).enumerate() {
        assert!(*w < tol, "check {i}: {w:e} ≥ {tol:e}");
    }
    // z stays at home's z; at rest at home before and after.
    for i in 0..=3000 {
        let (p, v, a) = path.at(i as f64 * 0.01);
        assert!(p[2] == z && v[2] == 0.0 && a[2] == 0.0, "t = {}", i as f64 * 0.01);
    }
    for t in [-1.0, 30.0, 31.0, f64::INFINITY] {
        assert_eq!(reference::cartesian_reference(&path, t), (home, [0.0; 3], [0.0; 3]), "t = {t}");
    }

    // Negative control: cubic blends.
    let cubic = |t: f64| -> ([f64; 3], [f64; 3], [f64; 3]) {
        let k = ((t / 5.0).floor().max(0.0) as usize).min(corners.len() - 2);
        let tau = ((t - 5.0 * k as f64) / 5.0).clamp(0.0, 1.0);
        let (s, ds, dds) = (
            3.0 * tau * tau - 2.0 * tau.powi(3),
            (6.0 * tau - 6.0 * tau * tau) / 5.0,
            (6.0 - 12.0 * tau) / 25.0,
        );
        let (a, b) = (corners[k], corners[k + 1]);
        (
            std::array::from_fn(|i| a[i] + (b[i] - a[i]) * s),
            std::array::from_fn(|i| (b[i] - a[i]) * ds),
            std::array::from_fn(|i| (b[i] - a[i]) * dds),
        )
    };
    let bad = path_defects(&cubic, &corners, 5.0);
    assert!(bad[3] > 1e-3 && bad[4] > 1e-3, "cubic blends pass the C² checks: {bad:?}");
}

/// A path written without `axes` is in all three world axes, and an open one goes home from
/// its last point: the corners from the file's numbers.
#[test]
fn an_open_path_in_three_axes_goes_home_from_its_last_point() {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/broken/valid_baseline.yaml"))
            .unwrap()
            + "\ncartesian_motion:\n  points: [[1.0, 0.2, 0.1], [0.9, 0.4, -0.1]]\n  segment_duration: 2\n";
    let model = Model::from_str_named(&text, "open.yaml").unwrap_or_else(|e| panic!("{e}"));
    let path = CartesianPath::of_model(&model).unwrap().unwrap();
    let h = reference::home_end_effector(&model).unwrap();
    assert_eq!(path.waypoints(), [h, [1.0, 0.2, 0.1], [0.9, 0.4, -0.1], h]);
    assert_eq!((path.duration(), path.controlled()), (6.0, [true; 3]));
    let worst = path_defects(&|t| path.at(t), path.waypoints(), 2.0);
    assert!(worst[0] < 1e-12 && worst[1] < 1e-12 && worst[4] < 1e-5, "{worst:?}");
    // A model without one has no path.
    let plain =
        Model::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/broken/valid_baseline.yaml")).unwrap();
    assert_eq!(CartesianPath::of_model(&plain), Ok(None));
}

/// Evaluating either reference allocates nothing; wrong output lengths are an error, not a
/// panic.
#[test]
fn evaluating_a_reference_allocates_nothing() {
    let model = model();
    let path = CartesianPath::of_model(&model).unwrap().unwrap();
    let (mut a, mut b, mut c) = ([0.0; 3], [0.0; 3], [0.0; 3]);
    let before = allocations();
    let mut sum = 0.0;
    for i in 0..10_000 {
        let t = i as f64 * 3e-3;
        reference::joint_reference(&model, t, &mut a, &mut b, &mut c).unwrap();
        let (p, v, acc) = reference::cartesian_reference(&path, t);
        sum += a[0] + b[1] + c[2] + p[0] + v[1] + acc[0];
    }
    assert_eq!(allocations() - before, 0, "allocations while evaluating references");
    assert!(sum.is_finite());
    // The counter works: a Vec allocates.
    let before = allocations();
    let v = std::hint::black_box(vec![1u8; 3]);
    assert!(allocations() > before && v.len() == 3, "negative control");
    let mut short = [0.0; 2];
    assert_eq!(
        reference::joint_reference(&model, 0.0, &mut short, &mut b, &mut c),
        Err(ReferenceError::Length { what: "theta", got: 2, expected: 3 })
    );
}

/// `vdcgen trajectory --cartesian` writes the path's CSV (the corner A at t = 5 s, at rest),
/// and `--sine NAME:A:HZ:velocity` is a velocity sine; an unknown kind is a usage error.
#[test]
fn the_command_line_writes_the_path_and_takes_velocity_sines() {
    let dir = std::env::temp_dir().join(format!("vdcgen-reference-{}", std::process::id()));
    let run = |args: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_vdcgen"))
            .args(args)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .expect("the vdcgen binary runs")
    };
    let csv = dir.join("cartesian.csv");
    let o = run(&["trajectory", "--cartesian", "--rate", "100", "-o", csv.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(
        lines[1],
        "time_s,x_m,y_m,z_m,x_dot_m_per_s,y_dot_m_per_s,z_dot_m_per_s,x_ddot_m_per_s2,y_ddot_m_per_s2,z_ddot_m_per_s2"
    );
    assert_eq!(lines.len(), 2 + 3001, "30 s at 100 Hz, both ends");
    let at_a: Vec<f64> = lines[2 + 500].split(',').map(|v| v.parse().unwrap()).collect();
    assert_eq!((at_a[0], at_a[1], at_a[2]), (5.0, 2.5, 1.0));
    assert!(at_a[4..].iter().all(|v| *v == 0.0), "{at_a:?}");

    let out = dir.join("forces.csv");
    let o = run(&[
        "trajectory",
        "--sine",
        "x3:0.1:0.2:velocity",
        "--duration",
        "2",
        "--no-plot",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = run(&["trajectory", "--sine", "x3:0.1:0.2:speed", "--no-plot", "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("NAME:AMPLITUDE:HZ[:KIND]"));
    std::fs::remove_dir_all(&dir).ok();
}

/// The published diamond is reachable: along the whole path (every 0.1 s) a configuration
/// inside the coordinate ranges puts the end effector on it (x and y to 1e-9 m), found by
/// damped least squares from home with a finite-difference Jacobian of the evaluator's forward
/// kinematics (the minimum-norm step, as the published pseudo-inverse, vdc-control.md §2.2).
/// Reports the joint travel the demo needs. Negative control: a point 1 m beyond C is not
/// reached.
#[test]
fn the_diamond_is_reachable_inside_the_ranges() {
    let model = model();
    let path = CartesianPath::of_model(&model).unwrap().unwrap();
    let ranges = model.coordinate_ranges();
    let mut ev = vdcgen::codegen::eval::Evaluator::new(model.clone());
    let z = [0.0; 3];
    let mut tcp = |q: &[f64]| -> Option<[f64; 2]> {
        ev.evaluate(q, &z, &z, &[0.0; 6]).ok()?;
        let p = ev.workspace().world_pos[model.end_effector.0];
        Some([p.x, p.y])
    };
    // Damped least squares towards `goal` from `q`; the residual reached.
    let mut solve = |q: &mut [f64; 3], goal: [f64; 2]| -> f64 {
        let mut residual = f64::INFINITY;
        for _ in 0..100 {
            let Some(p) = tcp(q) else { return f64::INFINITY };
            let e = nalgebra::Vector2::new(goal[0] - p[0], goal[1] - p[1]);
            residual = e.norm();
            if residual < 1e-10 {
                break;
            }
            let mut jac = nalgebra::Matrix2x3::zeros();
            for j in 0..3 {
                let mut dq = *q;
                dq[j] += 1e-7;
                let Some(pj) = tcp(&dq) else { return f64::INFINITY };
                jac[(0, j)] = (pj[0] - p[0]) / 1e-7;
                jac[(1, j)] = (pj[1] - p[1]) / 1e-7;
            }
            let Some(inv) = (jac * jac.transpose() + nalgebra::Matrix2::identity() * 1e-6).try_inverse()
            else {
                return f64::INFINITY;
            };
            let step = jac.transpose() * inv * e;
            for j in 0..3 {
                q[j] = (q[j] + step[j]).clamp(ranges[j].0, ranges[j].1);
            }
        }
        residual
    };
    let home = model.home();
    let mut q = [home[0], home[1], home[2]];
    let (mut lo, mut hi) = (q, q);
    let mut worst = 0.0f64;
    for i in 0..=300 {
        let (p, _, _) = path.at(i as f64 * 0.1);
        let r = solve(&mut q, [p[0], p[1]]);
        worst = worst.max(r);
        assert!(r < 1e-9, "t = {}: not reached ({r:e} m)", i as f64 * 0.1);
        for j in 0..3 {
            (lo[j], hi[j]) = (lo[j].min(q[j]), hi[j].max(q[j]));
        }
    }
    eprintln!(
        "diamond reached to {worst:.1e} m; travel θ1 {:.2}° … {:.2}°, θ2 {:.2}° … {:.2}°, x3 {:.4} … {:.4} m",
        lo[0].to_degrees(),
        hi[0].to_degrees(),
        lo[1].to_degrees(),
        hi[1].to_degrees(),
        lo[2],
        hi[2]
    );
    let mut far = q;
    assert!(solve(&mut far, [4.5, 1.0]) > 1e-3, "negative control: a point out of reach");
}
