//! The settings of one `vdcgen simulate` run, turned into the models and [`LoopOptions`] the
//! closed loop runs: the one place where `vdcgen simulate`, `vdcgen sweep` and Python's
//! `vdcgen.sweep` build a run, so that a run of a sweep is the run `vdcgen simulate` makes with
//! the same settings.

use super::{check, ControllerKind, LoopError, LoopOptions, Motion, Uncertainty};
use crate::reference::CartesianPath;
use crate::simulate::plant::PlantError;
use vdcgen_codegen::model::Model;

/// A controller gain a run may set (the names of the FMU's parameters): λ of a coordinate
/// (joint mode), λ of a Cartesian axis, k_x or k_f of a hydraulic cylinder.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Gain {
    /// `joint_gain_<coordinate>`: λ of the coordinate (index), 1/s.
    Joint(usize),
    /// `cartesian_gain_<x|y|z>`: λ of the world axis (0, 1, 2), 1/s.
    Cartesian(usize),
    /// `position_gain_<cylinder>`: k_x of the cylinder (index), m.
    Position(usize),
    /// `force_gain_<cylinder>`: k_f of the cylinder (index), m²/(s·N).
    Force(usize),
}

impl Gain {
    /// The gain called `name` on `model` (`joint_gain_theta1`, `cartesian_gain_x`,
    /// `position_gain_lift`, `force_gain_lift`), or `None`.
    pub fn parse(model: &Model, name: &str) -> Option<Gain> {
        let find = |prefix: &str, names: Vec<&str>| {
            name.strip_prefix(prefix).and_then(|rest| names.iter().position(|n| *n == rest))
        };
        let controlled = model.controller.cylinders.len();
        let cylinders = || model.cylinders.iter().take(controlled).map(|c| c.name.as_str()).collect();
        find("joint_gain_", model.coordinates.iter().map(|c| c.name.as_str()).collect())
            .map(Gain::Joint)
            .or_else(|| find("cartesian_gain_", vec!["x", "y", "z"]).map(Gain::Cartesian))
            .or_else(|| find("position_gain_", cylinders()).map(Gain::Position))
            .or_else(|| find("force_gain_", cylinders()).map(Gain::Force))
    }

    /// Every gain of `model`, in the FMU's parameter order: λ per coordinate, per Cartesian
    /// axis, then k_x per controlled cylinder, then k_f.
    pub fn all(model: &Model) -> Vec<Gain> {
        let (n, nc) = (model.coordinates.len(), model.controller.cylinders.len().min(model.cylinders.len()));
        (0..n)
            .map(Gain::Joint)
            .chain((0..3).map(Gain::Cartesian))
            .chain((0..nc).map(Gain::Position))
            .chain((0..nc).map(Gain::Force))
            .collect()
    }

    /// The gain's name on `model` (what [`Gain::parse`] reads).
    pub fn name(self, model: &Model) -> String {
        match self {
            Gain::Joint(j) => format!("joint_gain_{}", model.coordinates[j].name),
            Gain::Cartesian(a) => format!("cartesian_gain_{}", ["x", "y", "z"][a]),
            Gain::Position(i) => format!("position_gain_{}", model.cylinders[i].name),
            Gain::Force(i) => format!("force_gain_{}", model.cylinders[i].name),
        }
    }

    /// The gain's value in `model`'s controller data.
    pub fn value(self, model: &Model) -> f64 {
        let c = &model.controller;
        match self {
            Gain::Joint(j) => c.joint_gain[j],
            Gain::Cartesian(a) => c.cartesian.gain[a],
            Gain::Position(i) => c.cylinders[i].position_gain,
            Gain::Force(i) => c.cylinders[i].force_gain,
        }
    }

    /// What the gain is, in words (the FMU's parameter descriptions).
    pub fn description(self) -> &'static str {
        match self {
            Gain::Joint(_) => "joint-mode gain λ, 1/s",
            Gain::Cartesian(_) => "Cartesian-mode gain λ of this world axis, 1/s",
            Gain::Position(_) => "position feedback gain k_x",
            Gain::Force(_) => "force feedback gain k_f",
        }
    }

    /// Sets the gain on `model`'s controller data (run-time values of the generated
    /// controller: the fingerprint stays, the generated code still matches).
    pub fn set(self, model: &mut Model, value: f64) {
        let c = &mut model.controller;
        match self {
            Gain::Joint(j) => c.joint_gain[j] = value,
            Gain::Cartesian(a) => c.cartesian.gain[a] = value,
            Gain::Position(i) => c.cylinders[i].position_gain = value,
            Gain::Force(i) => c.cylinders[i].force_gain = value,
        }
    }
}

/// Name of the payload's body in the plant's model ([`Model::with_point_mass`]).
pub const PAYLOAD_BODY: &str = "payload";

/// Everything `vdcgen simulate` takes beyond the model, with its defaults ([`Settings::new`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// The motion.
    pub motion: Motion,
    /// Simulated time, s; `None`: the motion's own ([`default_duration`]).
    pub duration: Option<f64>,
    /// The controller.
    pub controller: ControllerKind,
    /// Adaptation on.
    pub adaptation: bool,
    /// Published sensor noise.
    pub noise: bool,
    /// The noise's seed.
    pub seed: u64,
    /// The model file's joint damping.
    pub damping: bool,
    /// Where the estimates start.
    pub uncertainty: Uncertainty,
    /// Plant step, s; `None`: the sample time.
    pub plant_step: Option<f64>,
    /// A point mass at the end effector, kg, in the plant only (the controller keeps the
    /// model's masses); 0: none, the plant is the model.
    pub payload_kg: f64,
    /// Controller gains set on the model before the run, in order.
    pub gains: Vec<(Gain, f64)>,
}

/// A run ready to go: the controller's model, the plant's and the loop's options.
#[derive(Debug, Clone)]
pub struct Prepared {
    /// The model with the run's gains: the controller's, the reference's.
    pub model: Model,
    /// The plant's model: `model`, with the payload when there is one.
    pub plant: Model,
    /// The closed loop's options.
    pub options: LoopOptions,
}

/// Why a run's settings do not make a run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SettingsError {
    /// The payload is negative or not finite.
    #[error("payload {0} kg is invalid: expected a finite mass ≥ 0 kg")]
    Payload(f64),
    /// A gain is not positive and finite.
    #[error("gain {value} is invalid: expected a positive, finite number")]
    Gain {
        /// The value given.
        value: f64,
    },
    /// The uncertainty factor is negative or not finite.
    #[error("uncertainty factor {0} is invalid: expected a finite factor ≥ 0")]
    Uncertainty(f64),
    /// `damping` on a model without `joint_damping:`.
    #[error(transparent)]
    Damping(PlantError),
    /// The duration or plant step ([`check`]); boxed, a rare and large error.
    #[error(transparent)]
    Loop(Box<LoopError>),
}

impl From<LoopError> for SettingsError {
    fn from(e: LoopError) -> Self {
        SettingsError::Loop(Box::new(e))
    }
}

impl Settings {
    /// `vdcgen simulate`'s defaults on `motion`: VDC with adaptation, the published uncertainty,
    /// no noise (seed 23341), no damping, the plant step at the sample time, no payload.
    pub fn new(motion: Motion) -> Self {
        Settings {
            motion,
            duration: None,
            controller: ControllerKind::Vdc,
            adaptation: true,
            noise: false,
            seed: 23341,
            damping: false,
            uncertainty: Uncertainty::Published,
            plant_step: None,
            payload_kg: 0.0,
            gains: Vec::new(),
        }
    }

    /// The run on `model`: its gains set, the payload's plant, the options checked
    /// ([`check`]).
    pub fn prepare(&self, model: &Model) -> Result<Prepared, SettingsError> {
        let mut m = model.clone();
        for &(g, v) in &self.gains {
            if !(v > 0.0 && v.is_finite()) {
                return Err(SettingsError::Gain { value: v });
            }
            g.set(&mut m, v);
        }
        let mut o = LoopOptions::published(&m, self.motion.clone());
        o.duration = self.duration.unwrap_or_else(|| default_duration(&m, &o.motion));
        o.controller = self.controller;
        o.adaptation = self.adaptation;
        o.noise = self.noise;
        o.seed = self.seed;
        if let Uncertainty::Scaled(f) = self.uncertainty {
            if !(f >= 0.0 && f.is_finite()) {
                return Err(SettingsError::Uncertainty(f));
            }
        }
        o.uncertainty = self.uncertainty;
        if self.damping {
            o.plant.model_damping(&m).map_err(SettingsError::Damping)?;
        }
        if let Some(h) = self.plant_step {
            o.plant_step = h;
        }
        check(&m, &o)?;
        let p = self.payload_kg;
        if !(p >= 0.0 && p.is_finite()) {
            return Err(SettingsError::Payload(p));
        }
        let plant = if p > 0.0 { m.with_point_mass(PAYLOAD_BODY, m.end_effector, p) } else { m.clone() };
        Ok(Prepared { model: m, plant, options: o })
    }
}

/// The duration of a run that names none: the Cartesian path's, the sampled motion's (at
/// least one sample time), else 30 s.
pub fn default_duration(model: &Model, motion: &Motion) -> f64 {
    match motion {
        Motion::Cartesian => CartesianPath::of_model(model).ok().flatten().map_or(30.0, |p| p.duration()),
        Motion::Samples(m) => m.time.last().copied().unwrap_or(0.0).max(model.controller.sample_time),
        Motion::Joint => 30.0,
    }
}
