//! The model's demonstration motions evaluated at a time: the joint reference
//! (`reference_motion`, sines of positions or of velocities) and the end effector's Cartesian
//! path (`cartesian_motion`), each with its exact first and second time derivatives — what a
//! controller's reference inputs are (vdc-control.md §2.2).
//!
//! Nothing allocates per call: [`joint_reference`] writes into the caller's slices and
//! [`CartesianPath`] is built once (its corners, including home's end-effector position from
//! the generic evaluator) and then evaluated into fixed arrays.

use crate::codegen::eval::{EvalError, Evaluator};
use crate::codegen::model::{CartesianMotion, Model, MotionKind};
use std::f64::consts::TAU;

/// Why a reference cannot be evaluated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ReferenceError {
    /// An output slice does not have one entry per coordinate.
    #[error("{what} has {got} entries, the model has {expected} coordinates")]
    Length {
        /// Which output.
        what: &'static str,
        /// Its length.
        got: usize,
        /// The number of coordinates.
        expected: usize,
    },
    /// The model's home configuration cannot be evaluated (so its end-effector position is
    /// unknown).
    #[error("the end-effector position at home cannot be evaluated: {0}")]
    Home(EvalError),
}

/// One sine `A sin ωt` (`ω = 2π·frequency`) of the given kind: the offset from the start
/// value, the rate and the acceleration at `t`.
///
/// - [`MotionKind::Position`]: `A sin ωt`, `Aω cos ωt`, `−Aω² sin ωt`.
/// - [`MotionKind::Velocity`]: the sine is the rate, integrated exactly from 0:
///   `(A/ω)(1 − cos ωt)` (written `(2A/ω) sin²(ωt/2)`, which keeps its digits where `ωt` is
///   small), `A sin ωt`, `Aω cos ωt`. The published demo (vdc-control.md §2.2) integrates the
///   same rate by forward Euler at its 1 ms sample time instead, which lags this by up to
///   `|A|·T/2`. A frequency of 0 is a zero rate: the coordinate stays at its start.
///
/// ```
/// use vdcgen::codegen::model::MotionKind;
/// let (a, f) = (0.2, 0.25);
/// let w = std::f64::consts::TAU * f;
/// // Half a period in, a velocity sine has reached its turning point 2A/ω and is at rest.
/// let (x, v, _) = vdcgen::reference::sine(MotionKind::Velocity, a, f, 0.5 / f);
/// assert!((x - 2.0 * a / w).abs() < 1e-15 && v.abs() < 1e-15);
/// ```
pub fn sine(kind: MotionKind, amplitude: f64, frequency: f64, t: f64) -> (f64, f64, f64) {
    let w = TAU * frequency;
    let (s, c) = (w * t).sin_cos();
    match kind {
        MotionKind::Position => (amplitude * s, amplitude * w * c, -amplitude * w * w * s),
        MotionKind::Velocity if w == 0.0 => (0.0, 0.0, 0.0),
        MotionKind::Velocity => {
            let half = (0.5 * w * t).sin();
            (2.0 * amplitude / w * half * half, amplitude * s, amplitude * w * c)
        }
    }
}

/// The model's joint reference at `t` (s): every coordinate at home plus its
/// `reference_motion` sine, if it has one, of the sine's kind ([`sine`]); rates and
/// accelerations exact. Writes `theta`, `theta_dot`, `theta_ddot` (model coordinate order,
/// rad or m, per s, per s²); allocates nothing.
///
/// ```
/// let model = vdcgen::codegen::model::Model::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/model.yaml")).unwrap();
/// let n = model.coordinates.len();
/// let (mut th, mut td, mut tdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
/// vdcgen::reference::joint_reference(&model, 0.0, &mut th, &mut td, &mut tdd).unwrap();
/// assert_eq!(th, model.home());
/// ```
pub fn joint_reference(
    model: &Model,
    t: f64,
    theta: &mut [f64],
    theta_dot: &mut [f64],
    theta_ddot: &mut [f64],
) -> Result<(), ReferenceError> {
    let expected = model.coordinates.len();
    for (what, got) in
        [("theta", theta.len()), ("theta_dot", theta_dot.len()), ("theta_ddot", theta_ddot.len())]
    {
        if got != expected {
            return Err(ReferenceError::Length { what, got, expected });
        }
    }
    for (k, c) in model.coordinates.iter().enumerate() {
        (theta[k], theta_dot[k], theta_ddot[k]) = (c.home, 0.0, 0.0);
    }
    for m in &model.reference_motion {
        let (x, v, a) = sine(m.kind, m.amplitude, m.frequency, t);
        theta[m.coordinate] += x;
        theta_dot[m.coordinate] += v;
        theta_ddot[m.coordinate] += a;
    }
    Ok(())
}

/// The world position of the model's end-effector frame at home, m (the generic evaluator's
/// forward kinematics; for the IHA crane its TCP, (2.7459, 0.3918, −0.0092) m by
/// vdc-control.md §4).
pub fn home_end_effector(model: &Model) -> Result<[f64; 3], EvalError> {
    let home = model.home();
    let zeros = vec![0.0; home.len()];
    let mut ev = Evaluator::new(model.clone());
    ev.evaluate(&home, &zeros, &zeros, &[0.0; 6])?;
    Ok(ev.workspace().world_pos[model.end_effector.0].into())
}

/// A Cartesian path ready to evaluate: its corners in world axes (home first and last) and the
/// duration of each leg. Each leg is the quintic blend `p = P_k + (P_k+1 − P_k)·s(τ)`,
/// `s = 10τ³ − 15τ⁴ + 6τ⁵`, `τ = (t − kT)/T`: the one quintic with `s(0) = 0`, `s(1) = 1` and zero
/// first and second derivatives at both ends, so the path stops at every corner and is C²
/// (vdc-control.md §4).
#[derive(Debug, Clone, PartialEq)]
pub struct CartesianPath {
    waypoints: Vec<[f64; 3]>,
    segment_duration: f64,
    controlled: [bool; 3],
}

impl CartesianPath {
    /// The path of `motion` starting and ending at `home` (the end effector's position at home).
    pub fn new(motion: &CartesianMotion, home: [f64; 3]) -> CartesianPath {
        CartesianPath {
            waypoints: motion.waypoints(home),
            segment_duration: motion.segment_duration,
            controlled: motion.controlled(),
        }
    }

    /// The model's `cartesian_motion` from its end effector's position at home
    /// ([`home_end_effector`]); `None` when the model has none.
    pub fn of_model(model: &Model) -> Result<Option<CartesianPath>, ReferenceError> {
        let Some(motion) = &model.cartesian_motion else { return Ok(None) };
        let home = home_end_effector(model).map_err(ReferenceError::Home)?;
        Ok(Some(CartesianPath::new(motion, home)))
    }

    /// The corners, home first and last, m.
    pub fn waypoints(&self) -> &[[f64; 3]] {
        &self.waypoints
    }

    /// Which world axes (x, y, z) the motion prescribes; the others stay at home's value.
    pub fn controlled(&self) -> [bool; 3] {
        self.controlled
    }

    /// Duration of each leg, s.
    pub fn segment_duration(&self) -> f64 {
        self.segment_duration
    }

    /// Duration of the whole path, s.
    pub fn duration(&self) -> f64 {
        (self.waypoints.len() - 1) as f64 * self.segment_duration
    }

    /// Position, velocity and acceleration at `t` (s), m, m/s, m/s². Before the start and after
    /// the end the end effector rests at home.
    pub fn at(&self, t: f64) -> ([f64; 3], [f64; 3], [f64; 3]) {
        let legs = self.waypoints.len() - 1;
        let rest = |p: [f64; 3]| (p, [0.0; 3], [0.0; 3]);
        if t <= 0.0 {
            return rest(self.waypoints[0]);
        }
        let big_t = self.segment_duration;
        // Saturating: a t past the end (or infinite) is the last corner.
        let k = (t / big_t).floor() as usize;
        if k >= legs {
            return rest(self.waypoints[legs]);
        }
        let tau = (t - k as f64 * big_t) / big_t;
        let (t2, t3) = (tau * tau, tau * tau * tau);
        let s = t3 * (10.0 - 15.0 * tau + 6.0 * t2);
        let ds = 30.0 * t2 * (1.0 - 2.0 * tau + t2) / big_t;
        let dds = 60.0 * tau * (1.0 - 3.0 * tau + 2.0 * t2) / (big_t * big_t);
        let (a, b) = (self.waypoints[k], self.waypoints[k + 1]);
        let (mut p, mut v, mut acc) = ([0.0; 3], [0.0; 3], [0.0; 3]);
        for i in 0..3 {
            let d = b[i] - a[i];
            (p[i], v[i], acc[i]) = (a[i] + d * s, d * ds, d * dds);
        }
        (p, v, acc)
    }
}

/// The desired end-effector position, velocity and acceleration of `path` at `t` (s):
/// [`CartesianPath::at`], the Cartesian-mode reference of vdc-control.md §2.2.
pub fn cartesian_reference(path: &CartesianPath, t: f64) -> ([f64; 3], [f64; 3], [f64; 3]) {
    path.at(t)
}
