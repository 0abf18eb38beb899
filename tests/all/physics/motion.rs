//! The poses, velocities and accelerations against the world formulation, and the base reaction
//! against the bodies' momentum rates.

use super::*;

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
/// residuals at rounding level, rotation closure, positive cylinder lengths, and a four-bar's
/// output-pin residual with its derivatives at the same levels.
#[test]
fn kinematics_match_world_formulation() {
    let mut failures = Vec::new();
    for named in all_models() {
        let (name, model) = (&named.name, &named.model);
        let ranges = shrunk_ranges(model, RANGE_SHRINK);
        let mut ev = Evaluator::new(model.clone());
        let mut rng = Rng::new(0x00C1_05E5);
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
                    || c.linkage.is_some_and(|[r, rd, rdd]| {
                        r >= CLOSURE_TOLERANCE || rd > 1e-12 * scale || rdd > 1e-11 * scale
                    })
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
        let mut rng = Rng::new(0xBA5E_0000);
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
