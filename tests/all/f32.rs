//! Single precision against double: the generated `f32` code of model.yaml and of every test
//! model (`vdcgen-test-models`' `f32_*` modules, `Config::precision(Precision::F32)`) against
//! `f64`, over the workspace.
//!
//! Forces: states sampled over the coordinate ranges less 2 % at each end, with rates ±1,
//! accelerations ±2 and a wrench of ±1 kN per component; the `f32` code gets them rounded to
//! `f32`, as a controller with `f32` sensors would, the generic evaluator gets them in `f64`.
//! The force error is per actuator, `|F32_k − F64_k| / max(|F64_k|, 1 % of actuator k's full
//! scale)`, the full scale being its largest `|F64_k|` over the sampled states: an actuator near
//! zero force carries the rounding of the large terms that cancel in it, so its own relative
//! error says nothing; the floor judges it against what that cylinder sees. Drive torques the
//! same way. The 2 % keep the
//! states off a flat triangle: at model.yaml's θ1 = 118.8° (its range ends where the lift
//! triangle flattens) the forces grow as `1/sin` of the rod-tip angle, 3.6e8 N within 1e-4 rad of
//! the end, and so does any input error: `f32`'s rounding there moves them by 8.8e-4 (measured on
//! the whole ranges and printed, not asserted).
//!
//! Domain: scanned across both ends of every range in steps far below a stroke tolerance,
//! `f32` refuses no state `f64` accepts; where both refuse, the values the checks read differ by
//! what `f32` rounding moves them (printed; the tolerances of `domain_rule` are sized from it).
//!
//! Negative control: `f32_iha_perturbed` (model.yaml with one link 1 % heavier, in `f32`)
//! against the unperturbed `f64` model exceeds the force tolerance.

use vdcgen::codegen::domain_rule;
use vdcgen::codegen::model::Model;
use vdcgen::engine::{Engine, GenericEngine};
use vdcgen::sampling::{self, Spread};

/// Realistic rates, accelerations and wrench; 2 % off each end of the ranges.
const SPREAD: Spread = Spread { margin: 0.02, rate: 1.0, acceleration: 2.0, wrench: 1000.0 };

/// [`SPREAD`] over the whole ranges.
const WHOLE: Spread = Spread { margin: 0.0, ..SPREAD };

/// The floor of an error's scale, as a fraction of the actuator's full scale (module
/// documentation).
const FLOOR: f64 = 0.01;

/// Sampled states per model and spread.
const STATES: usize = 3000;

/// Largest accepted force (and torque) error, per actuator relative to its force or 1 % of its
/// full scale (module documentation). Measured worst over every model: 1.6e-5 (the excavator; model.yaml 1.5e-5,
/// 1.6e-5 also with the reference evaluated at the rounded state: the rounding of the `f32`
/// arithmetic, not of its inputs); the one-link perturbation of the negative control gives
/// 1.6e-3.
const FORCE_TOLERANCE: f64 = 5e-5;

/// The scan across a range end: steps of `STEP` (rad or m), `SCAN_STEPS` each way.
const STEP: f64 = 2e-8;
const SCAN_STEPS: i32 = 500;

/// What one model's comparison found.
#[derive(Debug, Default, Clone, Copy)]
struct Found {
    /// Worst force error over [`SPREAD`] (module documentation).
    force: f64,
    /// Worst torque error over [`SPREAD`].
    torque: f64,
    /// Worst force error over [`WHOLE`].
    force_whole: f64,
    /// States both precisions evaluated.
    compared: usize,
}

/// What the scans of one model's range ends found.
#[derive(Debug, Default, Clone, Copy)]
struct Scanned {
    /// States `f64` and `f32` refused.
    refused: [usize; 2],
    /// Largest `|θ_f32 − θ_f64| + |end_f32 − end_f64|`, rad or m, where both refused a
    /// coordinate outside its range: what `f32` rounding moves the comparison by.
    coordinate: f64,
    /// Largest `|stroke_f32 − stroke_f64|`, m, where both refused a stroke.
    stroke: f64,
    /// Largest `|sin_f32 − sin_f64|` where both refused a branch.
    branch: f64,
    /// Largest `|sin_f32 − sin_f64|` where both refused an aligned rod.
    singular: f64,
}

fn widen(v: &[f32]) -> Vec<f64> {
    v.iter().map(|&x| f64::from(x)).collect()
}

fn load(path: &str) -> Model {
    Model::from_path(format!("{}/{}", env!("CARGO_MANIFEST_DIR"), path)).unwrap()
}

/// Compares the `f32` module `$m` with the generic `f64` evaluator of the model at `$path` (from
/// the package root), over `$spread`: (worst force error, worst torque error, states compared),
/// the errors by [`errors`]. Every state `f64` accepts, `f32` must accept.
macro_rules! compare {
    ($m:ident, $path:expr, $spread:expr) => {{
        use vdcgen_test_models::$m as single;
        let model = load($path);
        let mut reference = GenericEngine::new(model.clone());
        let (mut forces, mut torques) = (Vec::new(), Vec::new());
        for (t, td, tdd, w) in sampling::states(&model, STATES, 13, $spread) {
            let double = reference.evaluate(&t, &td, &tdd, &w);
            let state = single::State {
                theta: core::array::from_fn(|k| t[k] as f32),
                theta_dot: core::array::from_fn(|k| td[k] as f32),
                theta_ddot: core::array::from_fn(|k| tdd[k] as f32),
                wrench: w.map(|v| v as f32),
                ..Default::default()
            };
            let out = match (double, single::evaluate(&state)) {
                (Ok(()), Ok(out)) => out,
                (Ok(()), Err(e)) => panic!("{}: f32 refuses a state f64 accepts, {t:?}: {e}", $path),
                (Err(_), _) => continue,
            };
            forces.push((widen(&out.actuator_forces), reference.actuator_forces().to_vec()));
            torques.push((widen(&out.actuator_torques), reference.actuator_torques().to_vec()));
        }
        (errors(&forces), errors(&torques), forces.len())
    }};
}

/// The worst error of `(f32, f64)` outputs over states: per actuator, `|f32 − f64|` relative to
/// `max(|f64|, FLOOR · full scale)`, full scale being the actuator's largest `|f64|` over the
/// states.
fn errors(pairs: &[(Vec<f64>, Vec<f64>)]) -> f64 {
    let n = pairs.first().map_or(0, |p| p.1.len());
    let full: Vec<f64> = (0..n).map(|k| pairs.iter().fold(0.0f64, |m, p| m.max(p.1[k].abs()))).collect();
    let mut worst = 0.0f64;
    for (single, double) in pairs {
        for k in 0..n {
            let scale = double[k].abs().max(FLOOR * full[k]);
            if scale > 0.0 {
                worst = worst.max((single[k] - double[k]).abs() / scale);
            }
        }
    }
    worst
}

/// Scans every coordinate of `$m` (f32) and `$d` (the same model's f64 code) across both ends
/// of its range, the others at home, at rest.
macro_rules! scan {
    ($m:ident, $d:ident, $path:expr) => {{
        use vdcgen_test_models::{$d as double, $m as single};
        let model = load($path);
        let home: Vec<f64> = model.coordinates.iter().map(|c| c.home).collect();
        let mut found = Scanned::default();
        // The ranges the functions accept (a drive without a declared range: a full turn either way).
        for (k, range) in vdcgen::codegen::vdc::domain::accepted_ranges(&model).into_iter().enumerate() {
            for end in [range.0, range.1] {
                for j in -SCAN_STEPS..=SCAN_STEPS {
                    let mut t = home.clone();
                    t[k] = end + f64::from(j) * STEP;
                    let d = double::evaluate(&double::State {
                        theta: core::array::from_fn(|i| t[i]),
                        ..Default::default()
                    });
                    let s = single::evaluate(&single::State {
                        theta: core::array::from_fn(|i| t[i] as f32),
                        ..Default::default()
                    });
                    found.refused[0] += usize::from(d.is_err());
                    found.refused[1] += usize::from(s.is_err());
                    use double::DomainError as D;
                    use single::DomainError as S;
                    let moved = |a: f64, b: f32| (a - f64::from(b)).abs();
                    match (d, s) {
                        (Ok(_), Err(e)) => panic!("{}: f32 refuses {t:?}, f64 accepts it: {e}", $path),
                        (
                            Err(D::CoordinateOutOfRange { value: a, range: ra, .. }),
                            Err(S::CoordinateOutOfRange { value: b, range: rb, .. }),
                        ) => {
                            let end = moved(ra[0], rb[0]).max(moved(ra[1], rb[1]));
                            found.coordinate = found.coordinate.max(moved(a, b) + end)
                        }
                        (
                            Err(D::StrokeOutOfRange { stroke: a, .. }),
                            Err(S::StrokeOutOfRange { stroke: b, .. }),
                        ) => found.stroke = found.stroke.max(moved(a, b)),
                        (Err(D::Branch { sin: a, .. }), Err(S::Branch { sin: b, .. })) => {
                            found.branch = found.branch.max(moved(a, b))
                        }
                        (Err(D::Singular { sin: a, .. }), Err(S::Singular { sin: b, .. })) => {
                            found.singular = found.singular.max(moved(a, b))
                        }
                        _ => {}
                    }
                }
            }
        }
        found
    }};
}

macro_rules! all {
    (models: [$(($m:ident, $d:ident, $path:literal)),* $(,)?]) => {
        /// Every f32 model: its path and what its comparison found.
        fn compare_all() -> Vec<(&'static str, Found)> {
            vec![$({
                let (force, torque, compared) = compare!($m, $path, SPREAD);
                let (force_whole, _, _) = compare!($m, $path, WHOLE);
                let found = Found { force, torque, force_whole, compared };
                println!("{:<36} {found:?}", $path);
                ($path, found)
            }),*]
        }

        /// Every f32 model: its path and what the scans of its range ends found.
        fn scan_all() -> Vec<(&'static str, Scanned)> {
            vec![$({
                let found = scan!($m, $d, $path);
                println!("{:<36} {found:?}", $path);
                ($path, found)
            }),*]
        }
    };
}
vdcgen_test_models::for_each_f32_model!(all);

/// The forces of every model in `f32` agree with `f64` to [`FORCE_TOLERANCE`] of the state's
/// largest force, and `f32` accepts every state `f64` accepts.
#[test]
fn f32_forces_agree_with_f64_over_the_workspace() {
    let found = compare_all();
    assert!(found.len() >= 8, "{found:?}");
    for (path, f) in &found {
        assert!(f.compared > STATES / 2, "{path}: {f:?}");
        assert!(f.force <= FORCE_TOLERANCE && f.torque <= FORCE_TOLERANCE, "{path}: {f:?}");
    }
    let worst = found.iter().map(|(_, f)| f.force.max(f.torque)).fold(0.0, f64::max);
    let whole = found.iter().map(|(_, f)| f.force_whole).fold(0.0, f64::max);
    println!("worst relative force error {worst:.2e} (on the whole ranges {whole:.2e})");
}

/// Negative control: model.yaml with one link 1 % heavier, in `f32`, fails the tolerance.
#[test]
fn a_perturbed_model_fails_the_tolerance() {
    let (force, _, compared) = compare!(f32_iha_perturbed, "model.yaml", SPREAD);
    println!("perturbed: {force:.2e} over {compared} states");
    assert!(force > 3.0 * FORCE_TOLERANCE, "{force:e}");
}

/// Across every range end, `f32` refuses no state `f64` accepts (checked in [`scan`]), and the
/// values its checks read move by less than the slack of the `f32` tolerances (the difference
/// of `F32_COORDINATE_TOLERANCE` and `COORDINATE_TOLERANCE`, of `F32_STROKE_TOLERANCE` and
/// `STROKE_TOLERANCE`, of `SINGULAR_SIN` and `F32_SINGULAR_SIN`).
#[test]
fn f32_accepts_every_state_f64_accepts_at_the_range_ends() {
    let found = scan_all();
    let worst = found.iter().fold(Scanned::default(), |w, (_, s)| Scanned {
        refused: [w.refused[0] + s.refused[0], w.refused[1] + s.refused[1]],
        coordinate: w.coordinate.max(s.coordinate),
        stroke: w.stroke.max(s.stroke),
        branch: w.branch.max(s.branch),
        singular: w.singular.max(s.singular),
    });
    println!("all models: {worst:?}");
    assert!(worst.refused[0] > 0 && worst.refused[1] > 0, "the scans never leave the domain: {worst:?}");
    // What f32 rounding moves the values by fits in the slack its tolerances add.
    assert!(worst.coordinate > 0.0, "no coordinate refused by both: {worst:?}");
    assert!(
        worst.coordinate <= domain_rule::F32_COORDINATE_TOLERANCE - domain_rule::COORDINATE_TOLERANCE,
        "{worst:?}"
    );
    assert!(worst.stroke <= domain_rule::F32_STROKE_TOLERANCE - domain_rule::STROKE_TOLERANCE, "{worst:?}");
    assert!(worst.singular <= domain_rule::SINGULAR_SIN - domain_rule::F32_SINGULAR_SIN, "{worst:?}");
    assert!(worst.branch <= domain_rule::SINGULAR_SIN - domain_rule::F32_SINGULAR_SIN, "{worst:?}");
}

/// The controller in `f32` (the excavator's, generated with it) follows the `f64` one: 2000
/// ticks of a slow sine on the first coordinate, the measured coordinates lagging the
/// reference by 50 ms (so the feedback and the adaptation work), constant pressures. The valve
/// commands (in [−1, 1]) differ by at most [`VALVE_TOLERANCE`], the required forces by at most
/// [`CONTROL_FORCE_TOLERANCE`] of their largest magnitude over the run. Negative control: the
/// `f32` controller given a reference 1e-3 rad off fails both.
#[test]
fn the_f32_controller_follows_the_f64_one() {
    let (valve, force) = controllers(0.0);
    println!("controller: valve commands differ by {valve:.2e}, forces by {force:.2e}");
    assert!(valve <= VALVE_TOLERANCE && force <= CONTROL_FORCE_TOLERANCE, "{valve:e}, {force:e}");
    let (valve, force) = controllers(1e-3);
    println!("negative control: {valve:.2e}, {force:.2e}");
    assert!(valve > VALVE_TOLERANCE && force > CONTROL_FORCE_TOLERANCE, "{valve:e}, {force:e}");
}

/// The run of [`the_f32_controller_follows_the_f64_one`], the `f32` reference `offset` off on
/// the first coordinate: the largest valve difference and the largest force difference
/// relative to the largest force.
fn controllers(offset: f64) -> (f64, f64) {
    use vdcgen_test_models::{excavator as double, f32_excavator as single};
    let (mut c64, mut c32) = (
        double::Controller::new(&double::ControllerConfig::default()),
        single::Controller::new(&single::ControllerConfig::default()),
    );
    let dt = double::ControllerConfig::default().sample_time;
    let w = 2.0 * std::f64::consts::PI * 0.5;
    let (mut valve, mut force, mut full) = (0.0f64, 0.0f64, 0.0f64);
    for k in 0..2000 {
        let t = k as f64 * dt;
        let mut theta = double::HOME;
        theta[0] += 0.05 * (w * t).sin();
        let mut measured = double::HOME;
        measured[0] += 0.05 * (w * (t - 0.05)).sin();
        let measurement = double::Measurement {
            theta: measured,
            theta_dot: None,
            pressure_a: core::array::from_fn(|i| 100e5 - 5e5 * i as f64),
            pressure_b: core::array::from_fn(|i| 70e5 + 2e5 * i as f64),
            supply_pressure: 190e5,
            return_pressure: 10e5,
        };
        let mut theta_dot = [0.0; double::HOME.len()];
        theta_dot[0] = 0.05 * w * (w * t).cos();
        let mut theta_ddot = [0.0; double::HOME.len()];
        theta_ddot[0] = -0.05 * w * w * (w * t).sin();
        let reference = double::Reference::Joint { theta, theta_dot, theta_ddot };
        let mut shifted = theta;
        shifted[0] += offset;
        let narrow = |v: &[f64]| -> Vec<f32> { v.iter().map(|&x| x as f32).collect() };
        let a = c64.step(&measurement, &reference).unwrap();
        let b = c32
            .step(
                &single::Measurement {
                    theta: narrow(&measurement.theta).try_into().unwrap(),
                    theta_dot: None,
                    pressure_a: narrow(&measurement.pressure_a).try_into().unwrap(),
                    pressure_b: narrow(&measurement.pressure_b).try_into().unwrap(),
                    supply_pressure: 190e5,
                    return_pressure: 10e5,
                },
                &single::Reference::Joint {
                    theta: narrow(&shifted).try_into().unwrap(),
                    theta_dot: narrow(&theta_dot).try_into().unwrap(),
                    theta_ddot: narrow(&theta_ddot).try_into().unwrap(),
                },
            )
            .unwrap();
        for (x, y) in a.valve.iter().zip(b.valve) {
            valve = valve.max((x - f64::from(y)).abs());
        }
        for (x, y) in a.cylinder_force.iter().zip(b.cylinder_force) {
            force = force.max((x - f64::from(y)).abs());
            full = full.max(x.abs());
        }
    }
    assert!(full > 0.0);
    (valve, force / full)
}

/// Largest difference of the valve commands of the two controllers; measured: 2.3e-4.
const VALVE_TOLERANCE: f64 = 1e-3;
/// Largest difference of their required forces, relative to the largest; measured: 1.4e-4.
const CONTROL_FORCE_TOLERANCE: f64 = 1e-3;
