//! The independent formulation's own checks: its jets against finite differences, its stroke
//! gains, and a negative control showing that the comparisons resolve small model errors.

use super::*;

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
        let mut rng = Rng::new(0x7E75_0000);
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
        let mut rng = Rng::new(0xC0_47_01);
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
