//! A 1 kHz control loop that uses the generated crate for feed-forward.
//!
//! Every tick it evaluates the reference motion (sinusoids about home, with analytic rates and
//! accelerations), asks the generated code for the cylinder forces that motion needs, and turns
//! each force into chamber pressure set points with the cylinder areas: the chamber that must
//! push is raised, the other is held at return pressure.
//!
//! ```sh
//! cargo run --release --example controller            # 10 s of simulated ticks, as fast as possible
//! cargo run --release --example controller -- --real-time   # paced at 1 kHz by the clock
//! ```
//!
//! After editing `model.yaml`, rebuild (`cargo build`): the generated crate's build script
//! regenerates the code, and this loop picks up the new geometry and masses unchanged. To use
//! another model file, `VDCGEN_MODEL=path/to/model.yaml cargo run --example controller` (the path is
//! relative to `generated/`).

use std::time::{Duration, Instant};
use vdcgen_generated as model;

/// Return (tank) pressure the passive chamber is held at, Pa (the IHA rig's 10 bar).
const RETURN_PRESSURE: f64 = 10e5;
/// Supply pressure, the most a chamber can get, Pa (190 bar).
const SUPPLY_PRESSURE: f64 = 190e5;
/// Control period.
const DT: f64 = 1e-3;

/// Amplitudes (rad or m) and frequencies (Hz) of the reference motion about home.
const AMPLITUDE: [f64; 3] = [10.0 * std::f64::consts::PI / 180.0, 15.0 * std::f64::consts::PI / 180.0, 0.1];
const FREQUENCY: [f64; 3] = [0.15, 0.25, 0.20];

/// Chamber pressures `(p_A, p_B)` that produce force `f` (positive pushes the rod out):
/// `f = p_A·A_A − p_B·A_B` with the passive chamber at return pressure.
fn pressures(f: f64, area_a: f64, area_b: f64) -> (f64, f64) {
    if f >= 0.0 {
        ((f + RETURN_PRESSURE * area_b) / area_a, RETURN_PRESSURE)
    } else {
        (RETURN_PRESSURE, (RETURN_PRESSURE * area_a - f) / area_b)
    }
}

fn main() {
    assert_eq!(model::COORDINATES, 3, "this example's reference motion is written for three coordinates");
    let real_time = std::env::args().any(|a| a == "--real-time");
    let ticks = 10_000;
    let mut state = model::State::default();
    let mut compute = Vec::with_capacity(ticks);
    let mut peak_pressure = [0.0f64; model::CYLINDERS];
    let start = Instant::now();
    println!(
        "model `{}` ({:#018x}), {} Hz feed-forward",
        model::MODEL_NAME,
        model::MODEL_FINGERPRINT,
        1.0 / DT
    );
    for k in 0..ticks {
        let t = k as f64 * DT;
        let tick = Instant::now();
        // Reference motion: θ = home + A sin(ωt), with its analytic derivatives.
        for i in 0..model::COORDINATES {
            let w = std::f64::consts::TAU * FREQUENCY[i];
            let (s, c) = (w * t).sin_cos();
            state.theta[i] = model::HOME[i] + AMPLITUDE[i] * s;
            state.theta_dot[i] = AMPLITUDE[i] * w * c;
            state.theta_ddot[i] = -AMPLITUDE[i] * w * w * s;
        }
        // Feed-forward: the forces this motion needs, then pressure set points.
        let forces = match model::cylinder_forces(&state) {
            Ok(f) => f,
            Err(e) => {
                eprintln!("t = {t:.3} s: {e}; holding the last set points");
                continue;
            }
        };
        let mut set_points = [(0.0, 0.0); model::CYLINDERS];
        for (c, f) in forces.iter().enumerate() {
            set_points[c] = pressures(*f, model::PISTON_AREAS[c], model::ANNULUS_AREAS[c]);
            peak_pressure[c] = peak_pressure[c].max(set_points[c].0).max(set_points[c].1);
        }
        compute.push(tick.elapsed());
        if k % 2000 == 0 {
            let line: Vec<String> = model::CYLINDER_NAMES
                .iter()
                .zip(&forces)
                .zip(&set_points)
                .map(|((n, f), (pa, pb))| {
                    format!("{n} {:7.2} kN (A {:5.1} bar, B {:5.1} bar)", f / 1e3, pa / 1e5, pb / 1e5)
                })
                .collect();
            println!("t = {t:5.2} s  {}", line.join("  "));
        }
        if real_time {
            let next = start + Duration::from_secs_f64((k + 1) as f64 * DT);
            if let Some(wait) = next.checked_duration_since(Instant::now()) {
                std::thread::sleep(wait);
            }
        }
    }
    compute.sort();
    let median = compute[compute.len() / 2];
    let worst = compute[compute.len() - 1];
    println!(
        "{} ticks: feed-forward + pressures took {:?} median, {:?} worst per tick (budget {:?})",
        compute.len(),
        median,
        worst,
        Duration::from_secs_f64(DT)
    );
    for (c, name) in model::CYLINDER_NAMES.iter().enumerate() {
        let ok = if peak_pressure[c] <= SUPPLY_PRESSURE { "within" } else { "ABOVE" };
        println!(
            "  {name}: peak chamber pressure {:.1} bar, {ok} the {:.0} bar supply",
            peak_pressure[c] / 1e5,
            SUPPLY_PRESSURE / 1e5
        );
    }
}
