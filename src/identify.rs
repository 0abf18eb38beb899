//! Load weighing from a log of encoders and chamber pressures (`vdcgen identify --weigh`).
//!
//! A payload the model does not know hangs at the end effector: a point mass `m` at `c` in the
//! end-effector frame's axes. Everything else is the model file's. Along a logged motion the
//! actuators carry the model's forces plus the payload's, and the payload acts on the mechanism
//! only through the wrench the end effector exerts on it,
//!
//! `F = m (a_o − g) + α × h + ω × (ω × h)`, `M = h × (a_o − g) + I_o α + ω × (I_o ω)`,
//!
//! with `h = m c`, `a_o` the end effector's origin's acceleration, `ω`, `α` its angular
//! velocity and acceleration, `g` gravity, all in its axes, and `I_o = m (|c|² E − c cᵀ)` the
//! point mass's inertia about the origin (Newton–Euler of the payload about the frame's
//! origin). The actuator outputs are affine in the wrench, `a = a₀ + B w`, so the payload's
//! `(m, h)` enter linearly but for `I_o`: [`weigh()`] solves the linear least squares in
//! `(m, h)` with `I_o` taken from the previous estimate, three times from `I_o = 0` (the
//! rotational term is a small share of a slowly moving payload's load, and each pass shrinks
//! its error by about that share).
//!
//! A cylinder's force is its piston force `p_A A_A − p_B A_B` from the logged pressures, less
//! the model's friction (vdc-control.md §3.4) with its states `z`, `w` integrated along the
//! logged stroke rates, as the plant does; or the logged force on the mechanism
//! (`force_<c>_N`, which `vdcgen simulate` writes) as it is.

use crate::codegen::hydraulics::{dot, friction_regressor, friction_update, FrictionConstants};
use crate::codegen::model::Model;
use crate::engine::{Engine, EngineError};
use crate::trajectory::{
    read_csv_file_keeping, smooth_derivatives, unit_suffix, Derivatives, MotionError, ReadOptions, Sampled,
};
use nalgebra::{Matrix3, Matrix4, Vector4};
use std::path::Path;
use vdcgen_runtime::weigh::{self, EndEffector, Estimate, PayloadMotion, Weigher, WeigherOptions};

pub mod consistent;
mod covariance;
pub mod excite;
pub mod full;

/// Why a log cannot be weighed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum IdentifyError {
    /// The log cannot be read as a motion.
    #[error(transparent)]
    Log(#[from] MotionError),
    /// The log lacks what an actuator's force needs.
    #[error("{file}: {message}")]
    Columns {
        /// The log.
        file: String,
        /// What is missing.
        message: String,
    },
    /// A logged state is outside the model's domain.
    #[error("at t = {time} s: {source}")]
    State {
        /// The sample's time, s.
        time: f64,
        /// The engine's refusal.
        source: EngineError,
    },
    /// The online weigher refused an option or an input.
    #[error("{0}")]
    Weigher(weigh::WeighError),
    /// The log does not determine the payload's mass (no actuator carries a load that
    /// changes with it).
    #[error(
        "the log does not determine the payload's mass (condition number {condition:.3e}): is \
         the load carried by the actuators the log records?"
    )]
    Undetermined {
        /// The condition number of the least-squares problem.
        condition: f64,
    },
    /// An excitation motion's options are inconsistent.
    #[error("vdcgen excite: {0}")]
    Excitation(String),
    /// The log does not excite one of the parameters a full identification estimates.
    #[error(
        "the log does not determine `{parameter}` (condition number {condition:.3e}): it needs a \
         motion that moves every joint both ways, fast and slow"
    )]
    Unexcited {
        /// The condition number of the least squares (unit columns).
        condition: f64,
        /// The parameter with the largest share of the least excited direction.
        parameter: String,
    },
}

/// How a cylinder's force was read from the log.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ForceSource {
    /// From the chamber pressures, less the model's friction.
    Pressures,
    /// From the chamber pressures; the model has no friction for it (or friction is off).
    PressuresNoFriction,
    /// The logged force on the mechanism.
    Logged,
}

/// A log: the motion and, per sample, the force of each cylinder on the mechanism and the
/// torque of each drive.
#[derive(Debug, Clone)]
pub struct Log {
    /// Time, coordinates and their rates and accelerations (given or differentiated).
    pub motion: Sampled,
    /// Per sample: the cylinders' piston forces (from the pressures) or forces on the
    /// mechanism (logged), N, then the drives' torques, N·m.
    pub actuators: Vec<Vec<f64>>,
    /// Per cylinder, where its force comes from.
    pub sources: Vec<ForceSource>,
}

/// Reads a log: time, the coordinates (rates and accelerations optional, differentiated as
/// `vdcgen trajectory --input` does), per cylinder `pressure_a_<c>_Pa` and `pressure_b_<c>_Pa`
/// or else `force_<c>_N`, per drive `torque_<d>_Nm`; other columns are ignored. `vdcgen
/// simulate -o`'s CSV is a log.
///
/// With `measured`, the log is `vdcgen simulate --noise`'s CSV read as the sensors saw it: the
/// coordinates from `<c>_measured_rad` (or `_m`) with their rates and accelerations
/// differentiated, the pressures from `pressure_a_measured_<c>_Pa` and `pressure_b_measured_…`.
pub fn read_log(
    path: &Path,
    model: &Model,
    options: &ReadOptions,
    measured: bool,
) -> Result<Log, IdentifyError> {
    let m = if measured { "_measured" } else { "" };
    let mut names = Vec::new();
    for c in &model.cylinders {
        let n = &c.name;
        names.extend([
            format!("pressure_a{m}_{n}_Pa"),
            format!("pressure_b{m}_{n}_Pa"),
            format!("force_{n}_N"),
        ]);
    }
    names.extend(model.drives.iter().map(|d| format!("torque_{}_Nm", d.name)));
    let first_coordinate = names.len();
    if measured {
        names.extend(
            model.coordinates.iter().map(|c| format!("{}_measured_{}", c.name, unit_suffix(c.kind, 0))),
        );
    }
    let (mut motion, kept) = read_csv_file_keeping(path, model, options, &names, true)?;
    if measured {
        let missing = (first_coordinate..names.len()).find(|&k| !kept.present[k]);
        if let Some(k) = missing {
            return Err(IdentifyError::Columns {
                file: path.display().to_string(),
                message: format!(
                    "no `{}`: a log read as measured is `vdcgen simulate --noise`'s CSV",
                    names[k]
                ),
            });
        }
        for (k, j) in (first_coordinate..names.len()).enumerate() {
            let theta: Vec<f64> = kept.values.iter().map(|row| row[j]).collect();
            let (d1, d2) = smooth_derivatives(&motion.time, &theta, options.window);
            for i in 0..theta.len() {
                (motion.theta[i][k], motion.theta_dot[i][k], motion.theta_ddot[i][k]) =
                    (theta[i], d1[i], d2[i]);
            }
        }
        motion.derivatives = Derivatives::Smoothed { window: options.window };
    }
    let missing = |message: String| IdentifyError::Columns { file: path.display().to_string(), message };
    let mut sources = Vec::new();
    for (i, c) in model.cylinders.iter().enumerate() {
        let (pa, pb, f) = (kept.present[3 * i], kept.present[3 * i + 1], kept.present[3 * i + 2]);
        sources.push(match (pa && pb, f) {
            (true, _) if c.friction.is_some() => ForceSource::Pressures,
            (true, _) => ForceSource::PressuresNoFriction,
            (false, true) => ForceSource::Logged,
            (false, false) => {
                return Err(missing(format!(
                    "no force of cylinder `{}`: the log needs its chamber pressures `{}` and `{}`, or \
                     its force `{}`",
                    c.name,
                    names[3 * i],
                    names[3 * i + 1],
                    names[3 * i + 2]
                )))
            }
        });
    }
    let nc = model.cylinders.len();
    for (d, drive) in model.drives.iter().enumerate() {
        if !kept.present[3 * nc + d] {
            return Err(missing(format!(
                "no torque of drive `{}`: the log needs `{}`",
                drive.name,
                names[3 * nc + d]
            )));
        }
    }
    let actuators = kept
        .values
        .iter()
        .map(|row| {
            let cylinders = model.cylinders.iter().zip(&sources).enumerate().map(|(i, (c, s))| match s {
                ForceSource::Logged => row[3 * i + 2],
                _ => row[3 * i] * c.piston_area() - row[3 * i + 1] * c.annulus_area(),
            });
            cylinders.chain(row[3 * nc..].iter().copied()).collect()
        })
        .collect();
    Ok(Log { motion, actuators, sources })
}

/// Options of [`weigh()`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WeighOptions {
    /// Subtract the model's friction from the piston forces of the cylinders that have it.
    pub friction: bool,
    /// How long the residuals stay correlated, s: the longest lag of the covariance's
    /// Newey–West sum.
    pub correlation_time: f64,
}

impl Default for WeighOptions {
    fn default() -> Self {
        WeighOptions { friction: true, correlation_time: 0.25 }
    }
}

/// A weighed payload.
#[derive(Debug, Clone, PartialEq)]
pub struct Weighed {
    /// Mass, kg.
    pub mass: f64,
    /// Its standard deviation, kg (the sandwich covariance of correlated residuals, see
    /// [`WeighOptions::correlation_time`]).
    pub mass_sigma: f64,
    /// Centre of mass in the end-effector frame's axes, m; NaN for a component the log does not
    /// determine by itself: one no actuator feels (a planar machine's across its plane), or one
    /// that the undetermined direction mixes in (held still, the centre of mass along gravity
    /// is not determined: every axis gravity's direction has a share of).
    pub com: [f64; 3],
    /// Their standard deviations, m (first order in the estimate's covariance); NaN where the
    /// component is undetermined.
    pub com_sigma: [f64; 3],
    /// RMS of the residual actuator outputs (N; N·m for drives), over every sample and actuator.
    pub residual_rms: f64,
    /// Condition number of the least-squares problem in `(m, m c)` (of its normal matrix's
    /// square root).
    pub condition_number: f64,
    /// Samples used.
    pub samples: usize,
}

/// The weighing's linear least squares: `Σ XᵀX`, `Σ Xᵀy`, `Σ yᵀy` and the rows.
#[derive(Default)]
struct Normal {
    a: Matrix4<f64>,
    b: Vector4<f64>,
    yy: f64,
    rows: usize,
}

/// Per sample, what the weighing reads of the engine: the wrench-to-actuator map `B` (6
/// columns), the residual `y = f − a₀` the payload must explain, and the end effector's `a_o −
/// g`, `ω`, `α` in its axes.
struct Sample {
    b: Vec<[f64; 6]>,
    y: Vec<f64>,
    accel: [f64; 3],
    omega: [f64; 3],
    alpha: [f64; 3],
}

/// A direction of the least squares counts as undetermined below this share of the largest
/// eigenvalue of its normal matrix (a condition number of 1e6; an exact null direction rounds
/// to about 1e-16 of it).
const UNDETERMINED: f64 = 1e-12;

/// Unit of the wrench columns of `B`: large enough that `a(w) − a₀` keeps its digits beside
/// forces of 1e5 N, small enough to stay in the linear model's validity (it is exactly affine).
const WRENCH_UNIT: f64 = 1e3;

/// What the weighing reads of each sample of `log`: the engine's evaluation without the
/// payload, the wrench map, the residual less the model's friction.
fn samples(
    model: &Model,
    engine: &mut dyn Engine,
    log: &Log,
    options: WeighOptions,
) -> Result<Vec<Sample>, IdentifyError> {
    let m = &log.motion;
    let nc = model.cylinders.len();
    let ee = model.end_effector.0;
    let gravity = [model.gravity.x, model.gravity.y, model.gravity.z];
    let friction: Vec<Option<(FrictionConstants<f64>, [f64; 7])>> = model
        .cylinders
        .iter()
        .zip(&log.sources)
        .map(|(c, s)| match (s, c.friction) {
            (ForceSource::Pressures, Some(f)) if options.friction => {
                Some((FrictionConstants::of(&f), f.parameters))
            }
            _ => None,
        })
        .collect();
    let mut states = vec![[0.0f64; 2]; nc];
    let mut samples = Vec::with_capacity(m.time.len());
    for i in 0..m.time.len() {
        let (th, td, tdd) = (&m.theta[i], &m.theta_dot[i], &m.theta_ddot[i]);
        let at = |source| IdentifyError::State { time: m.time[i], source };
        engine.evaluate(th, td, tdd, &[0.0; 6]).map_err(at)?;
        let a0 =
            engine.actuator_forces().iter().chain(engine.actuator_torques()).copied().collect::<Vec<_>>();
        let rates = engine.stroke_rates().to_vec();
        let (accel, omega, alpha) = end_effector(engine, ee, gravity).kinematics();
        let mut b = vec![[0.0; 6]; a0.len()];
        wrench_map(engine, th, td, tdd, &a0, &mut b).map_err(at)?;
        let mut y: Vec<f64> = log.actuators[i].iter().zip(&a0).map(|(f, a)| f - a).collect();
        for (j, f) in friction.iter().enumerate() {
            if let Some((k, theta_f)) = f {
                let [z, w] = states[j];
                y[j] -= dot(&friction_regressor(k, rates[j], z, w, log.actuators[i][j]), theta_f);
                // The plant advances the states once a sample with the stroke rate of the tick.
                let dt = m.time.get(i + 1).map_or(0.0, |t| t - m.time[i]);
                states[j] = friction_update(k, rates[j], z, w, dt);
            }
        }
        samples.push(Sample { b, y, accel, omega, alpha });
    }
    Ok(samples)
}

/// The online weigher ([`Weigher`]) run along `log` as a controller would run it, one update
/// per sample with the same rows as [`weigh()`]: per sample its time and the estimate after it.
pub fn weigh_online(
    model: &Model,
    engine: &mut dyn Engine,
    log: &Log,
    options: WeighOptions,
    weigher: WeigherOptions,
) -> Result<Vec<(f64, Estimate)>, IdentifyError> {
    let samples = samples(model, engine, log, options)?;
    let mut w = Weigher::new(weigher).map_err(IdentifyError::Weigher)?;
    let mut out = Vec::with_capacity(samples.len());
    for (s, t) in samples.iter().zip(&log.motion.time) {
        w.update_motion(s.accel, s.omega, s.alpha, &s.b, &s.y).map_err(IdentifyError::Weigher)?;
        out.push((*t, w.estimate()));
    }
    Ok(out)
}

/// Weighs the payload of `log` on `model` (which must not contain it), with `engine` (of
/// `model`: generic or generated).
pub fn weigh(
    model: &Model,
    engine: &mut dyn Engine,
    log: &Log,
    options: WeighOptions,
) -> Result<Weighed, IdentifyError> {
    let m = &log.motion;
    let samples = samples(model, engine, log, options)?;
    // (m, h) from I_o = 0, then I_o from the estimate, twice.
    let mut estimate = Vector4::<f64>::zeros();
    let mut normal = Normal::default();
    let mut solved = Solved::default();
    for _ in 0..3 {
        let io = point_inertia(&estimate);
        normal = Normal::default();
        for s in &samples {
            accumulate(&mut normal, s, &io);
        }
        solved = Solved::of(&normal);
        estimate = solved.estimate;
    }
    let (used, condition, inv) = (solved.determined, solved.condition, solved.pseudo_inverse);
    if !used[0] {
        return Err(IdentifyError::Undetermined { condition });
    }
    // Residual sum of squares: yᵀy − 2 pᵀb + pᵀ A p.
    let rss = (normal.yy - 2.0 * estimate.dot(&normal.b) + estimate.dot(&(normal.a * estimate))).max(0.0);
    // The residuals of neighbouring samples are correlated (the differentiator's window, the
    // model's errors along the motion), so the covariance is the sandwich `A⁻¹ S A⁻¹` with
    // Newey–West's `S` (Bartlett weights) over the samples' scores `g_t = Σ x r` up to a lag of
    // `options.correlation_time`; at lag 0 it is White's, which for independent residuals of
    // equal variance is `σ² A⁻¹`.
    let io = point_inertia(&estimate);
    let scores: Vec<Vector4<f64>> = samples
        .iter()
        .map(|s| {
            let mut g = Vector4::zeros();
            for_each_row(s, &io, |x, target| g += x * (target - x.dot(&estimate)));
            g
        })
        .collect();
    let dt = if m.time.len() > 1 {
        (m.time[m.time.len() - 1] - m.time[0]) / (m.time.len() - 1) as f64
    } else {
        1.0
    };
    let lags = ((options.correlation_time / dt).round() as usize).min(scores.len().saturating_sub(1));
    let flat: Vec<f64> = scores.iter().flat_map(|g| g.iter().copied()).collect();
    let meat = Matrix4::from_iterator(covariance::newey_west(&flat, 4, lags).iter().copied());
    let cov = inv * meat * inv;
    let mass = estimate[0];
    let com: [f64; 3] = std::array::from_fn(|k| if used[k + 1] { estimate[k + 1] / mass } else { f64::NAN });
    // c_k = h_k/m: var ≈ (var h_k − 2 c_k cov(m, h_k) + c_k² var m)/m².
    let com_sigma = std::array::from_fn(|k| {
        let var = cov[(k + 1, k + 1)] - 2.0 * com[k] * cov[(0, k + 1)] + com[k] * com[k] * cov[(0, 0)];
        if used[k + 1] {
            var.max(0.0).sqrt() / mass.abs()
        } else {
            f64::NAN
        }
    });
    Ok(Weighed {
        mass,
        mass_sigma: cov[(0, 0)].max(0.0).sqrt(),
        com,
        com_sigma,
        residual_rms: (rss / normal.rows.max(1) as f64).sqrt(),
        condition_number: condition,
        samples: samples.len(),
    })
}

/// The least squares' solution over the directions the log determines.
#[derive(Default)]
struct Solved {
    /// The minimum-norm solution (no part along the undetermined directions).
    estimate: Vector4<f64>,
    /// `A⁺`, the pseudo-inverse over the determined directions.
    pseudo_inverse: Matrix4<f64>,
    /// Per parameter, whether the log determines it (it lies within the determined directions).
    determined: [bool; 4],
    /// `√(λ_max/λ_min)` over the determined directions.
    condition: f64,
}

impl Solved {
    /// The solution of `A p = b` by `A`'s eigenvectors: a direction whose eigenvalue is below
    /// [`UNDETERMINED`] of the largest is left out (a component of `h` no actuator feels, such
    /// as a planar machine's `h_z`, or the one that holding still leaves: `h` along gravity);
    /// a parameter with more than 1e-6 of its unit vector along those is undetermined.
    fn of(n: &Normal) -> Self {
        let eig = n.a.symmetric_eigen();
        let largest = eig.eigenvalues.max();
        let mut out = Solved { determined: [true; 4], ..Solved::default() };
        let mut smallest = f64::INFINITY;
        let mut dropped = [0.0f64; 4];
        for (k, &l) in eig.eigenvalues.iter().enumerate() {
            let v = eig.eigenvectors.column(k);
            if l > UNDETERMINED * largest && l > 0.0 {
                out.estimate += v * (v.dot(&n.b) / l);
                out.pseudo_inverse += v * v.transpose() / l;
                smallest = smallest.min(l);
            } else {
                dropped.iter_mut().zip(v.iter()).for_each(|(d, x)| *d += x * x);
            }
        }
        out.determined = dropped.map(|d| d < 1e-6);
        out.condition = if smallest.is_finite() { (largest / smallest).sqrt() } else { f64::INFINITY };
        out
    }
}

/// `I_o` of an estimate `(m, h)` ([`weigh::point_inertia`]).
fn point_inertia(estimate: &Vector4<f64>) -> Matrix3<f64> {
    let i = weigh::point_inertia(&[estimate[0], estimate[1], estimate[2], estimate[3]]);
    Matrix3::from_fn(|r, c| i[r][c])
}

/// Adds one sample's rows to the normal equations.
fn accumulate(n: &mut Normal, s: &Sample, io: &Matrix3<f64>) {
    for_each_row(s, io, |x, target| {
        n.a += x * x.transpose();
        n.b += x * target;
        n.yy += target * target;
        n.rows += 1;
    });
}

/// Calls `f(x, target)` for each actuator row of a sample: `target = y − B w_I = B W (m, h) =
/// xᵀ (m, h)`, with `W` the wrench's map from `(m, h)` and `w_I = [0; I_o α + ω × (I_o ω)]` the
/// point mass's rotational part at the current `I_o`.
fn for_each_row(s: &Sample, io: &Matrix3<f64>, mut f: impl FnMut(Vector4<f64>, f64)) {
    let io = [
        [io[(0, 0)], io[(0, 1)], io[(0, 2)]],
        [io[(1, 0)], io[(1, 1)], io[(1, 2)]],
        [io[(2, 0)], io[(2, 1)], io[(2, 2)]],
    ];
    let motion = PayloadMotion::new(s.accel, s.omega, s.alpha, &io);
    for (row, y) in s.b.iter().zip(&s.y) {
        let (x, target) = motion.row(row, *y);
        f(Vector4::from(x), target);
    }
}

/// The end effector's motion of the engine's last evaluation, as the weighing reads it.
pub fn end_effector(engine: &dyn Engine, ee: usize, gravity: [f64; 3]) -> EndEffector {
    EndEffector {
        velocity: engine.velocity(ee),
        acceleration: engine.acceleration(ee),
        rotation: engine.rotation(ee),
        gravity,
    }
}

/// The wrench-to-actuator map `B` at a state (one row per actuator: cylinders, then drives;
/// `[f; m]` columns in the end effector's axes), from six force evaluations with unit wrenches
/// beside `a0`, the actuator outputs at no wrench. The outputs are exactly affine in the
/// wrench, so the differences are `B`'s columns to rounding.
pub fn wrench_map(
    engine: &mut dyn Engine,
    theta: &[f64],
    theta_dot: &[f64],
    theta_ddot: &[f64],
    a0: &[f64],
    b: &mut [[f64; 6]],
) -> Result<(), EngineError> {
    for k in 0..6 {
        let mut w = [0.0; 6];
        w[k] = WRENCH_UNIT;
        engine.evaluate_forces(theta, theta_dot, theta_ddot, &w)?;
        let out = engine.actuator_forces().iter().chain(engine.actuator_torques());
        for (row, (x, x0)) in b.iter_mut().zip(out.zip(a0)) {
            row[k] = (x - x0) / WRENCH_UNIT;
        }
    }
    Ok(())
}
