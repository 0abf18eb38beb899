//! The closed loop: the plant of [`super::plant`] under a controller at its
//! sample time, with the published sensor noise and the model's demonstration motions, one
//! CSV row per tick streamed to a sink, and the run's summary.
//!
//! Per tick k (time kT): the plant's state is observed; the controller gets θ and the chamber
//! pressures (with seeded Gaussian noise of the published σ when asked, vdc-control.md §3.6,
//! and then also the model's input filter and θ̇ by differencing, as published; without noise
//! the exact θ̇ and no input filter) and the reference at kT; its valve command is held over
//! the next period (zero-order at the controller, then the plant's own hold, §3.1).
//!
//! The feed-forward controller ([`ControllerKind::Feedforward`]) is the same controller fed the
//! desired motion instead of the measured one, so nothing of the plant's motion reaches it.

use super::plant::{PlantError, PlantOptions};
use crate::engine::control::{
    ControlEngine, ControlEngineError, GeneratedControlEngine, GenericControlEngine,
};
use crate::engine::{Engine, GeneratedEngine, GenericEngine};
use crate::reference::ReferenceError;
use crate::trajectory::{unit_suffix, Sampled};
use vdcgen_codegen::control::layout::Mode;
use vdcgen_codegen::inertial::VDC_PARAMETERS;
use vdcgen_codegen::model::{ControllerSpec, Model};

mod settings;
mod stepper;
pub use settings::{default_duration, Gain, Prepared, Settings, SettingsError, PAYLOAD_BODY};
pub use stepper::{ClosedLoop, LoopSnapshot, MeasurementSlots};

/// Which controller closes the loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ControllerKind {
    /// The VDC controller, generated when it was built from the model, else generic.
    Vdc,
    /// The required forces of the desired motion with the model's parameters and no feedback:
    /// the same controller with every feedback gain zero (λ, Λ, K_A, k_x, k_f), no adaptation
    /// and exact parameters, fed the desired motion as its "measured" θ, θ̇ (joint mode: θ_d,
    /// θ̇_d; Cartesian mode: its own required rates θ̇_r integrated from home, forward Euler at
    /// T), so its required forces are those of the desired motion and its flow term
    /// `(Aa/ha + Ab/hb) ẋ` carries the desired stroke rates. Only the measured chamber
    /// pressures reach it, in the valve map's `√Δp` (the inversion of §2.6 item 5) and the
    /// friction compensation's `F_d`.
    Feedforward,
    /// No controller: the valves stay closed.
    None,
}

/// Where the controller's estimates start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Uncertainty {
    /// The model's `controller:` initial estimates (the published uncertainty factors).
    Published,
    /// Every estimate at the model's true value (friction compensation stays on).
    None,
    /// Every estimate's distance from the true value the published one's times this factor:
    /// `θ̂(0) = θ + s (θ̂_published(0) − θ)`, clamped into the estimate's bounds (1: the
    /// published estimates, 0: the true values as [`Uncertainty::None`], 2: twice as far off).
    Scaled(f64),
}

/// The motion to track.
#[derive(Debug, Clone, PartialEq)]
pub enum Motion {
    /// The model's `reference_motion` (joint mode).
    Joint,
    /// The model's `cartesian_motion` (Cartesian mode).
    Cartesian,
    /// A sampled joint motion (e.g. read by [`crate::trajectory::read_csv`]), interpolated
    /// linearly in time (θ, θ̇ and θ̈ each), held at its ends (joint mode).
    Samples(Sampled),
}

/// The sampled motion at `t`: θ, θ̇, θ̈ interpolated linearly between the samples around `t`,
/// the first or last sample outside their span.
fn interpolate(m: &Sampled, t: f64, theta: &mut [f64], theta_dot: &mut [f64], theta_ddot: &mut [f64]) {
    let k = m.time.partition_point(|&s| s <= t);
    let (a, b, w) = if k == 0 {
        (0, 0, 0.0)
    } else if k >= m.time.len() {
        (m.time.len() - 1, m.time.len() - 1, 0.0)
    } else {
        (k - 1, k, (t - m.time[k - 1]) / (m.time[k] - m.time[k - 1]))
    };
    for (out, v) in [(theta, &m.theta), (theta_dot, &m.theta_dot), (theta_ddot, &m.theta_ddot)] {
        for (j, o) in out.iter_mut().enumerate() {
            *o = v[a][j] + w * (v[b][j] - v[a][j]);
        }
    }
}

/// Everything a run needs beyond the model.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopOptions {
    /// The motion.
    pub motion: Motion,
    /// Simulated time, s.
    pub duration: f64,
    /// The controller.
    pub controller: ControllerKind,
    /// Adaptation on (the model's `adapt`) or every estimate frozen.
    pub adaptation: bool,
    /// Published sensor noise (and the model's input filter, θ̇ by differencing).
    pub noise: bool,
    /// Seed of the noise (published 23341; the sequence is vdcgen's own, not Simulink's).
    pub seed: u64,
    /// Where the estimates start.
    pub uncertainty: Uncertainty,
    /// The plant.
    pub plant: PlantOptions,
    /// The plant step, s (must divide the sample time).
    pub plant_step: f64,
    /// The plant's runtime parameters (the model's `runtime_parameters`, 13 per runtime body
    /// in [`Model::parameter_names`] order: mass, centre of mass, inertia by rows), set on the
    /// plant's engines: a plant whose load differs from the model file's (a payload) under a
    /// controller that keeps the model's estimates. `None`: the model's values.
    pub plant_parameters: Option<Vec<f64>>,
}

impl LoopOptions {
    /// The published closed loop: VDC with adaptation, published uncertainty, no noise, the
    /// published plant, plant step = sample time (the step-size study's choice), 30 s.
    pub fn published(model: &Model, motion: Motion) -> Self {
        LoopOptions {
            motion,
            duration: 30.0,
            controller: ControllerKind::Vdc,
            adaptation: true,
            noise: false,
            seed: 23341,
            uncertainty: Uncertainty::Published,
            plant: PlantOptions::published(model),
            plant_step: model.controller.sample_time,
            plant_parameters: None,
        }
    }
}

/// Most plant steps a run may take: 3.6·10⁷, an hour simulated at the published 1 kHz (about
/// three minutes of computing at the real-time factor of 200 measured on an idle core). Longer
/// runs are refused before they start ([`check`]).
pub const MAX_PLANT_STEPS: f64 = 3.6e7;

/// Checks a run's duration and plant step before anything starts: the duration positive and
/// finite, the plant step dividing the sample time ([`super::integrator::substeps`]) and the
/// steps, `duration / plant step`, at most [`MAX_PLANT_STEPS`]. Returns the controller ticks.
pub fn check(model: &Model, options: &LoopOptions) -> Result<usize, LoopError> {
    let t_s = model.controller.sample_time;
    let d = options.duration;
    if !(d > 0.0 && d.is_finite()) {
        return Err(LoopError::Duration {
            duration: d,
            why: "it must be a positive, finite number of seconds".into(),
        });
    }
    let substeps = super::integrator::substeps(t_s, options.plant_step)?;
    let ticks = (d / t_s).round().max(1.0);
    let steps = ticks * substeps as f64;
    if steps > MAX_PLANT_STEPS {
        return Err(LoopError::Duration {
            duration: d,
            why: format!(
                "at a plant step of {} s that is {steps:.3e} plant steps, more than the {MAX_PLANT_STEPS:.1e} a run \
                 may take (an hour at 1 kHz, minutes of computing): shorten the duration or lengthen the plant step",
                options.plant_step
            ),
        });
    }
    Ok(ticks as usize)
}

/// Why a run failed or stopped.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LoopError {
    /// The plant could not be built or left the model's domain.
    #[error(transparent)]
    Plant(#[from] PlantError),
    /// The controller refused a tick (its fail-safe rule).
    #[error("at t = {time:.4} s the controller stopped: {source}")]
    Controller {
        /// Simulated time, s.
        time: f64,
        /// Its error.
        source: ControlEngineError,
    },
    /// The reference cannot be evaluated.
    #[error(transparent)]
    Reference(#[from] ReferenceError),
    /// A sampled motion is empty or has the wrong number of coordinates.
    #[error("the motion has no samples or not {0} coordinates per sample")]
    BadSamples(usize),
    /// The model has no Cartesian motion.
    #[error("model `{0}` has no `cartesian_motion:`")]
    NoCartesianMotion(String),
    /// The model's controller has no hydraulic cylinders (the plant needs valves).
    #[error("model `{0}` has no controller data for its cylinders (hydraulics incomplete)")]
    NoHydraulicControl(String),
    /// The duration is not positive and finite, or the run would take too many steps
    /// ([`check`]).
    #[error("duration {duration} s is invalid: {why}")]
    Duration {
        /// The duration asked for, s.
        duration: f64,
        /// What is wrong.
        why: String,
    },
    /// The plant's model has other coordinates, cylinders or drives than the controller's.
    #[error("the plant's model `{0}` has other coordinates, cylinders or drives than the controller's")]
    PlantMismatch(String),
    /// The sink failed (e.g. the CSV file could not be written).
    #[error("cannot write the output: {0}")]
    Io(#[from] std::io::Error),
    /// The desired motion left the model's domain.
    #[error("at t = {time:.4} s the desired motion left the model's domain: {source}")]
    Desired {
        /// Simulated time, s.
        time: f64,
        /// What the engine reported.
        source: crate::engine::EngineError,
    },
    /// The plant's runtime parameters are not 13 finite numbers per runtime body.
    #[error(
        "plant_parameters: {got} values given, expected {expected} finite numbers (13 per runtime body of the \
         model's `runtime_parameters:`, in the order of its parameter names): {why}"
    )]
    PlantParameters {
        /// How many were given.
        got: usize,
        /// How many the model has.
        expected: usize,
        /// What is wrong with them.
        why: String,
    },
    /// A reference given to [`ClosedLoop::set_reference`] has the wrong length.
    #[error("the reference has {got} values per order, expected {expected} (the coordinates in joint mode, x, y, z in Cartesian mode)")]
    BadReference {
        /// Values given.
        got: usize,
        /// Values expected.
        expected: usize,
    },
    /// A reference given to [`ClosedLoop::set_reference`] is not finite.
    #[error("the reference has the value {0}: expected finite numbers")]
    NonFiniteReference(f64),
    /// A snapshot restored into another run than its own ([`ClosedLoop::restore`]).
    #[error("the snapshot is of another run ({0} differ): restore a snapshot into the run it was taken of")]
    Snapshot(&'static str),
    /// The end-effector position could not be evaluated.
    #[error("at t = {time:.4} s: {source}")]
    Engine {
        /// Simulated time, s.
        time: f64,
        /// What the engine reported.
        source: crate::engine::EngineError,
    },
}

/// The run's summary (the JSON keys of `vdcgen simulate --json`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Summary {
    /// RMS of the end effector's distance from its desired position, mm.
    pub tcp_error_rms_mm: f64,
    /// Its largest value, mm.
    pub tcp_error_max_mm: f64,
    /// RMS of θ − θ_d per coordinate (joint motion; NaN for a Cartesian one), rad or m.
    pub coordinate_error_rms: Vec<f64>,
    /// Largest |θ − θ_d| per coordinate, rad or m.
    pub coordinate_error_max: Vec<f64>,
    /// Fraction of ticks × valves at which the command was saturated (|u| ≥ 1).
    pub valve_saturated_fraction: f64,
    /// Whether every estimate stayed inside its bounds at every tick.
    pub estimates_within_bounds: bool,
    /// The relative power-balance error over the run ([`super::Balance::relative_error`]).
    pub power_balance_error: f64,
    /// Simulated over wall-clock time.
    pub real_time_factor: f64,
    /// Ticks simulated.
    pub ticks: usize,
    /// Simulated time, s.
    pub duration: f64,
}

/// The controller's estimates in the CSV: `(column, part, index within the part's block)`,
/// per body its mass, per hydraulic cylinder `1/β`, `c_l`, the four valve coefficients and the
/// friction's Coulomb and viscous parameters (vdc-control.md §2.4, §2.6: `θ̂_A[0]`,
/// `θ̂_d[0, 3]`, `θ̂_v`, `θ̂_f[0, 1, 3, 4]`).
pub fn estimate_columns(model: &Model) -> Vec<(String, &'static str, usize)> {
    let mut c = Vec::new();
    for (b, body) in model.bodies.iter().enumerate() {
        c.push((format!("mass_estimate_{}_kg", body.name), "body", VDC_PARAMETERS * b));
    }
    for (i, cyl) in model.cylinders.iter().enumerate().take(model.controller.cylinders.len()) {
        let n = &cyl.name;
        c.push((format!("inverse_bulk_modulus_estimate_{n}_per_Pa"), "hydraulic", 4 * i));
        c.push((format!("leakage_estimate_{n}_m3_per_s_Pa"), "hydraulic", 4 * i + 3));
        for (k, v) in ["cp1", "cn1", "cp2", "cn2"].iter().enumerate() {
            c.push((format!("valve_{v}_estimate_{n}_m3_per_s_sqrt_Pa"), "valve", 4 * i + k));
        }
        for (k, f) in [(0, "coulomb_pos_estimate"), (1, "coulomb_neg_estimate")] {
            c.push((format!("{f}_{n}_N"), "friction", 7 * i + k));
        }
        for (k, f) in [(3, "viscous_pos_estimate"), (4, "viscous_neg_estimate")] {
            c.push((format!("{f}_{n}_N_s_per_m"), "friction", 7 * i + k));
        }
    }
    c
}

/// The CSV header of a run: `time_s`; per coordinate `<c>_rad` (or `_m`),
/// `<c>_dot_rad_per_s`, `<c>_ddot_rad_per_s2` (the plant's true state; the suffixes of
/// [`unit_suffix`], so `vdcgen trajectory --input` and `--motion FILE.csv` read it back), with
/// noise `<c>_measured_rad` (the encoder's reading) and `<c>_dot_measured_rad_per_s` (θ̇ as the
/// controller got it: its filtered θ differenced; NaN for the feed-forward controller and
/// none), `<c>_desired_rad` (NaN for a Cartesian motion); per cylinder `force_<cyl>_N`,
/// `pressure_a_<cyl>_Pa`, `pressure_b_<cyl>_Pa`, with noise `pressure_a_measured_<cyl>_Pa`,
/// `pressure_b_measured_<cyl>_Pa`, then `valve_<cyl>`, `spool_<cyl>`; per drive
/// `torque_<drive>_Nm`; `tcp_x_m`, `tcp_y_m`, `tcp_z_m`, `tcp_desired_x_m`, …; the controller's
/// estimates at the end of the tick (NaN without a controller): per body
/// `mass_estimate_<body>_kg`, per cylinder `inverse_bulk_modulus_estimate_<cyl>_per_Pa`,
/// `leakage_estimate_<cyl>_m3_per_s_Pa`, `valve_{cp1,cn1,cp2,cn2}_estimate_<cyl>_m3_per_s_sqrt_Pa`,
/// `coulomb_{pos,neg}_estimate_<cyl>_N`, `viscous_{pos,neg}_estimate_<cyl>_N_s_per_m`.
pub fn columns(model: &Model, noise: bool) -> Vec<String> {
    let mut c = vec!["time_s".to_string()];
    for k in &model.coordinates {
        let u = unit_suffix(k.kind, 0);
        let u1 = unit_suffix(k.kind, 1);
        c.push(format!("{}_{u}", k.name));
        c.push(format!("{}_dot_{u1}", k.name));
        c.push(format!("{}_ddot_{}", k.name, unit_suffix(k.kind, 2)));
        if noise {
            c.push(format!("{}_measured_{u}", k.name));
            c.push(format!("{}_dot_measured_{u1}", k.name));
        }
        c.push(format!("{}_desired_{u}", k.name));
    }
    for cyl in &model.cylinders {
        let n = &cyl.name;
        c.extend([format!("force_{n}_N"), format!("pressure_a_{n}_Pa"), format!("pressure_b_{n}_Pa")]);
        if noise {
            c.extend([format!("pressure_a_measured_{n}_Pa"), format!("pressure_b_measured_{n}_Pa")]);
        }
        c.extend([format!("valve_{n}"), format!("spool_{n}")]);
    }
    for d in &model.drives {
        c.push(format!("torque_{}_Nm", d.name));
    }
    for a in ["x", "y", "z"] {
        c.push(format!("tcp_{a}_m"));
    }
    for a in ["x", "y", "z"] {
        c.push(format!("tcp_desired_{a}_m"));
    }
    c.extend(estimate_columns(model).into_iter().map(|e| e.0));
    c
}

/// A standard normal draw (Box–Muller on two uniform draws).
fn gaussian(rng: &mut crate::sampling::Rng) -> f64 {
    let u = rng.range(f64::MIN_POSITIVE, 1.0);
    let v = rng.range(0.0, 1.0);
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

/// Published encoder noise σ, rad or m (vdc-control.md §3.6: power 1e-11 at 1 ms).
pub const ENCODER_SIGMA: f64 = 1e-4;
/// Published pressure noise σ, Pa (vdc-control.md §3.6: power 5e5 at 1 ms).
pub const PRESSURE_SIGMA: f64 = 2.24e4;

/// The controller's configuration for a run: the model's, or exact parameters, with the
/// input filter only under noise, adaptation as asked and zero gains for the feed-forward
/// controller (the FMU's controller takes its configuration from here too).
pub fn controller_spec(model: &Model, o: &LoopOptions) -> ControllerSpec {
    let exact = || {
        let mut s = model.controller.with_exact_parameters(model);
        for (c, cyl) in s.cylinders.iter_mut().zip(&model.cylinders) {
            c.friction_compensation = cyl.friction.is_some();
        }
        s
    };
    let mut s = match (o.uncertainty, o.controller) {
        (Uncertainty::Published, ControllerKind::Vdc) => model.controller.clone(),
        (Uncertainty::Scaled(f), ControllerKind::Vdc) => {
            let (mut s, e) = (model.controller.clone(), exact());
            for (b, t) in s.bodies.iter_mut().zip(&e.bodies) {
                b.parameters = b.parameters.scaled_from(&t.parameters, f);
            }
            for (c, t) in s.cylinders.iter_mut().zip(&e.cylinders) {
                c.hydraulic = c.hydraulic.scaled_from(&t.hydraulic, f);
                c.valve = c.valve.scaled_from(&t.valve, f);
                c.friction = c.friction.scaled_from(&t.friction, f);
            }
            s
        }
        _ => exact(),
    };
    if !o.noise {
        s.input_filter = None;
    }
    s.adapt = s.adapt && o.adaptation;
    if o.controller == ControllerKind::Feedforward {
        s.adapt = false;
        s.joint_gain.iter_mut().for_each(|g| *g = 0.0);
        s.cartesian.gain = [0.0; 3];
        s.bodies.iter_mut().for_each(|b| b.gain = [0.0; 6]);
        for c in &mut s.cylinders {
            c.position_gain = 0.0;
            c.force_gain = 0.0;
        }
    }
    s
}

/// Where a closed loop takes its engines from: the plant's (also the one that reports the TCP)
/// and the controller's, each made for the run's model.
#[derive(Clone, Copy)]
pub struct Engines {
    /// The model functions the plant integrates.
    pub plant: fn(&Model) -> Box<dyn Engine>,
    /// The controller, in the run's mode.
    pub controller: fn(&Model, Mode) -> Box<dyn ControlEngine>,
}

impl Engines {
    /// The generated engines compiled into this library when they were built from the model
    /// (`vdcgen-generated`'s, recognised by the model's fingerprint), the generic evaluator
    /// and controller otherwise: what [`run`] and `vdcgen simulate` use.
    pub const COMPILED_IN: Engines = Engines {
        plant: |m| match GeneratedEngine::for_model(m) {
            Ok(e) => Box::new(e),
            Err(_) => Box::new(GenericEngine::new(m.clone())),
        },
        controller: |m, mode| match GeneratedControlEngine::for_model(m, mode) {
            Ok(e) => Box::new(e),
            Err(_) => Box::new(GenericControlEngine::new(m, mode)),
        },
    };
}

/// What receives each tick's CSV row and the controller's state ([`run`]).
pub type RowSink<'a> = dyn FnMut(&[f64], &[f64]) -> std::io::Result<()> + 'a;

/// Runs the closed loop, handing every tick's CSV row (in [`columns`] order) and the
/// controller's state after the tick (its `ControlLayout`
/// [`Group::State`](vdcgen_codegen::control::layout::Group::State) order; empty without a
/// controller) to `row`. On an error the rows so far have been handed over (so a streamed
/// CSV keeps them) and the error says when and why the run stopped.
///
/// The run is [`ClosedLoop`]'s ticks, one after the other: the FMU of `vdcgen export fmu`
/// steps the same loop one communication step at a time.
pub fn run(model: &Model, options: &LoopOptions, row: &mut RowSink<'_>) -> Result<Summary, LoopError> {
    run_with(model, options, Engines::COMPILED_IN, row)
}

/// [`run`] on the given engines (the generated code of another model than the one compiled
/// into this library); see [`ClosedLoop::with_engines`].
pub fn run_with(
    model: &Model,
    options: &LoopOptions,
    engines: Engines,
    row: &mut RowSink<'_>,
) -> Result<Summary, LoopError> {
    run_plant(model, model, options, engines, row)
}

/// [`run_with`] on a plant whose model is `plant` (see [`ClosedLoop::with_plant`]): the runs
/// of [`super::sweep`] with a payload.
pub fn run_plant(
    model: &Model,
    plant: &Model,
    options: &LoopOptions,
    engines: Engines,
    row: &mut RowSink<'_>,
) -> Result<Summary, LoopError> {
    let mut closed = ClosedLoop::with_plant(model, plant, options, engines)?;
    for _ in 0..closed.ticks() {
        closed.observe()?;
        row(closed.row(), closed.controller_state())?;
        closed.advance()?;
    }
    closed.finish()
}
