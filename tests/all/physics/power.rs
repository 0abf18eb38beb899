//! The power balance along the reference motion: the actuators' power against the rate of the
//! total energy.

use super::*;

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
