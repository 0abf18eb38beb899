//! One interface over the two VDC controllers: the generic one
//! ([`vdcgen_codegen::eval::control::GenericController`], reading the model at run time) and the
//! generated `Controller` of one model (behind [`generated_control_engine!`](crate::generated_control_engine)).
//!
//! Both take and give flat values in the order of [`ControlLayout`]: a configuration
//! ([`Group::Config`]), a measurement, a reference (of the engine's [`Mode`]); they return the
//! command and keep the state, committed only when a tick succeeds.
//!
//! ```
//! use vdcgen::codegen::control::layout::{ControlLayout, Group, Mode};
//! use vdcgen::codegen::model::Model;
//! use vdcgen::engine::control::{ControlEngine, GeneratedControlEngine, GenericControlEngine};
//!
//! let model = Model::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/model.yaml")).unwrap();
//! let layout = ControlLayout::new(&model, Mode::Joint);
//! let mut engines: Vec<Box<dyn ControlEngine>> = vec![
//!     Box::new(GenericControlEngine::new(&model, Mode::Joint)),
//!     Box::new(GeneratedControlEngine::for_model(&model, Mode::Joint).unwrap()),
//! ];
//! let measurement = vdcgen::engine::control::resting_measurement(&model, &layout, &model.home());
//! let mut reference = vec![0.0; layout.len(Group::Reference)];
//! reference[..model.coordinates.len()].copy_from_slice(&model.home());
//! let a = engines[0].step(&measurement, &reference).unwrap().to_vec();
//! let b = engines[1].step(&measurement, &reference).unwrap().to_vec();
//! // One controller, traced: the same bits.
//! assert_eq!(a, b);
//! ```

use std::fmt;
use vdcgen_codegen::control::checks::ControlError;
use vdcgen_codegen::control::layout::{ControlLayout, Group, Mode};
use vdcgen_codegen::eval::control::GenericController;
use vdcgen_codegen::model::Model;

/// Why a controller tick failed, whichever engine ran it.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum ControlEngineError {
    /// The fail-safe rule refused the tick (both engines report the one type).
    Control(ControlError),
    /// The model given is not the one the generated code was built from.
    ModelMismatch {
        /// Name of the model given.
        given: String,
        /// Name of the compiled model.
        compiled: String,
    },
    /// The configuration breaks a rule ([`crate::control_config`]): a sample time not
    /// positive, a gain not finite or negative, bounds out of order …
    Config(crate::control_config::ConfigError),
    /// An input has the wrong number of values.
    Length {
        /// Which input.
        what: &'static str,
        /// How many were given.
        got: usize,
        /// How many the layout has.
        expected: usize,
    },
}

impl fmt::Display for ControlEngineError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ControlEngineError::Control(e) => e.fmt(f),
            ControlEngineError::Config(e) => e.fmt(f),
            ControlEngineError::ModelMismatch { given, compiled } => write!(
                f,
                "model `{given}` is not the model compiled into the generated controller (`{compiled}`); \
                 rebuild with VDCGEN_MODEL set to its absolute path, or use --engine generic"
            ),
            ControlEngineError::Length { what, got, expected } => {
                write!(f, "{what} has {got} values, expected {expected}")
            }
        }
    }
}

impl std::error::Error for ControlEngineError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            ControlEngineError::Control(e) => Some(e),
            _ => None,
        }
    }
}

impl From<ControlError> for ControlEngineError {
    fn from(e: ControlError) -> Self {
        ControlEngineError::Control(e)
    }
}

/// A VDC controller of one model in one mode.
pub trait ControlEngine {
    /// `"generic"` or `"generated"`.
    fn name(&self) -> &'static str;
    /// The mode: which reference [`ControlEngine::step`] reads.
    fn mode(&self) -> Mode;
    /// Replaces the configuration ([`Group::Config`] layout order) and resets the controller.
    fn set_config(&mut self, config: &[f64]) -> Result<(), ControlEngineError>;
    /// Back to a fresh controller (estimates at their initial values, nothing filtered yet).
    fn reset(&mut self);
    /// One tick: the command ([`Group::Command`] order) for a measurement and a reference
    /// ([`Group::Measurement`], [`Group::Reference`] order). On an error the state is unchanged
    /// and the safe command (all zeros) applies.
    fn step(&mut self, measurement: &[f64], reference: &[f64]) -> Result<&[f64], ControlEngineError>;
    /// The state after the last successful tick ([`Group::State`] order; θ̂ of every body
    /// included).
    fn state(&self) -> &[f64];
    /// Resumes from `state` (a copy of [`ControlEngine::state`] taken earlier, same
    /// configuration): the next tick runs as it would have after that tick. Nothing is
    /// allocated.
    fn set_state(&mut self, state: &[f64]) -> Result<(), ControlEngineError>;
}

/// The generic controller behind [`ControlEngine`].
#[derive(Debug, Clone)]
pub struct GenericControlEngine {
    controller: GenericController,
    mode: Mode,
    model: Model,
}

impl GenericControlEngine {
    /// A fresh controller of `model` in `mode` with the model's configuration.
    pub fn new(model: &Model, mode: Mode) -> Self {
        GenericControlEngine { controller: GenericController::new(model, mode), mode, model: model.clone() }
    }

    /// The underlying controller.
    pub fn controller(&self) -> &GenericController {
        &self.controller
    }
}

impl ControlEngine for GenericControlEngine {
    fn name(&self) -> &'static str {
        "generic"
    }

    fn mode(&self) -> Mode {
        self.mode
    }

    fn set_config(&mut self, config: &[f64]) -> Result<(), ControlEngineError> {
        let controller = GenericController::new(&self.model, self.mode).with_values(config.to_vec())?;
        crate::control_config::validate(controller.layout(), config).map_err(ControlEngineError::Config)?;
        self.controller = controller;
        Ok(())
    }

    fn reset(&mut self) {
        self.controller.reset();
    }

    fn step(&mut self, measurement: &[f64], reference: &[f64]) -> Result<&[f64], ControlEngineError> {
        Ok(self.controller.step(measurement, reference)?)
    }

    fn state(&self) -> &[f64] {
        self.controller.state()
    }

    fn set_state(&mut self, state: &[f64]) -> Result<(), ControlEngineError> {
        Ok(self.controller.set_state(state)?)
    }
}

/// A measurement at rest at `theta` in layout order: rates measured (zero), chamber pressures
/// that balance the model's static cylinder forces at `theta` ([`balancing_pressures`]), supply
/// and return at the model's values.
pub fn resting_measurement(model: &Model, layout: &ControlLayout, theta: &[f64]) -> Vec<f64> {
    let mut m = vec![0.0; layout.len(Group::Measurement)];
    let mut set = |name: &str, values: &[f64]| {
        if let Some(s) = layout.slot(Group::Measurement, name) {
            m[s.offset..s.offset + values.len()].copy_from_slice(values);
        }
    };
    set("theta", theta);
    set("theta_dot_measured", &[1.0]);
    if let Some(h) = &model.hydraulics {
        let (pa, pb) = balancing_pressures(model, theta);
        set("pressure_a", &pa);
        set("pressure_b", &pb);
        set("supply_pressure", &[h.supply_pressure]);
        set("return_pressure", &[h.return_pressure]);
    }
    m
}

/// Chamber pressures that hold the model's static cylinder forces at `theta` (θ̇ = θ̈ = 0, no
/// wrench): `Aa pa − Ab pb = f` with `pa + pb = pS + pR`, the chambers symmetric about the
/// middle of the supply range. Zeros for a model without hydraulics or outside the domain.
pub fn balancing_pressures(model: &Model, theta: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let nc = model.cylinders.len();
    let Some(h) = &model.hydraulics else { return (vec![0.0; nc], vec![0.0; nc]) };
    let zeros = vec![0.0; theta.len()];
    let mut ev = vdcgen_codegen::eval::Evaluator::new(model.clone());
    let forces = match ev.evaluate(theta, &zeros, &zeros, &[0.0; 6]) {
        Ok(()) => ev.actuator_forces().to_vec(),
        Err(_) => vec![0.0; nc],
    };
    let sum = h.supply_pressure + h.return_pressure;
    let (mut pa, mut pb) = (Vec::with_capacity(nc), Vec::with_capacity(nc));
    for (c, f) in model.cylinders.iter().zip(forces) {
        let (aa, ab) = (c.piston_area(), c.annulus_area());
        let a = (f + ab * sum) / (aa + ab);
        pa.push(a);
        pb.push(sum - a);
    }
    (pa, pb)
}

/// A deterministic exercise of a controller without a plant, for the equality tests and the
/// benchmarks: a moving reference (every coordinate on its own sine about home, or the end
/// effector on a circle about its home position), a "measured" motion lagging the desired one
/// with seeded noise on every signal, and chamber pressures varying about
/// [`balancing_pressures`] at home.
pub struct Exercise {
    layout: ControlLayout,
    mode: Mode,
    home: Vec<f64>,
    amplitude: Vec<f64>,
    end_effector: [f64; 3],
    pressures: (Vec<f64>, Vec<f64>),
    supply: (f64, f64),
    measured_rates: bool,
    rng: crate::sampling::Rng,
}

impl Exercise {
    /// The exercise of `model` in `mode`; `measured_rates` false leaves θ̇ to the controller's
    /// differencing.
    pub fn new(model: &Model, mode: Mode, measured_rates: bool, seed: u64) -> Self {
        let home = model.home();
        let mut ranges = model.coordinate_ranges();
        for d in &model.drives {
            ranges[d.coordinate] = model.coordinates[d.coordinate].range.unwrap_or((-1.0, 1.0));
        }
        // A fifth of the way to the nearer end of the range: inside it whatever the home.
        let amplitude =
            home.iter().zip(&ranges).map(|(h, (lo, hi))| 0.2 * (h - lo).min(hi - h).max(0.0)).collect();
        let zeros = vec![0.0; home.len()];
        let mut ev = vdcgen_codegen::eval::Evaluator::new(model.clone());
        let end_effector = match ev.evaluate(&home, &zeros, &zeros, &[0.0; 6]) {
            Ok(()) => ev.workspace().world_pos[model.end_effector.0].into(),
            Err(_) => [0.0; 3],
        };
        let supply = model.hydraulics.as_ref().map_or((0.0, 0.0), |h| (h.supply_pressure, h.return_pressure));
        Exercise {
            layout: ControlLayout::new(model, mode),
            mode,
            pressures: balancing_pressures(model, &home),
            home,
            amplitude,
            end_effector,
            supply,
            measured_rates,
            rng: crate::sampling::Rng::new(seed),
        }
    }

    /// Tick `k`'s measurement and reference, in layout order (sizes of the layout's groups).
    pub fn tick(&mut self, k: usize, measurement: &mut [f64], reference: &mut [f64]) {
        let t = k as f64 * 1e-3;
        let n = self.home.len();
        let put = |out: &mut [f64], group: Group, name: &str, v: &[f64]| {
            if let Some(s) = self.layout.slot(group, name) {
                out[s.offset..s.offset + v.len()].copy_from_slice(v);
            }
        };
        // Coordinate i on a sine of 0.2 + 0.1 i Hz; the measured motion lags it by 50 ms.
        let sine = |i: usize, t: f64| {
            let w = std::f64::consts::TAU * (0.2 + 0.1 * i as f64);
            let a = self.amplitude[i];
            (self.home[i] + a * (w * t).sin(), a * w * (w * t).cos(), -a * w * w * (w * t).sin())
        };
        let mut theta = vec![0.0; n];
        let mut theta_dot = vec![0.0; n];
        for i in 0..n {
            let (p, v, _) = sine(i, t - 0.05);
            theta[i] = p + 1e-3 * self.amplitude[i] * self.rng.range(-1.0, 1.0);
            theta_dot[i] = v + 1e-2 * self.amplitude[i] * self.rng.range(-1.0, 1.0);
        }
        put(measurement, Group::Measurement, "theta", &theta);
        put(measurement, Group::Measurement, "theta_dot", &theta_dot);
        put(
            measurement,
            Group::Measurement,
            "theta_dot_measured",
            &[if self.measured_rates { 1.0 } else { 0.0 }],
        );
        let (pa, pb) = &self.pressures;
        let swing = |p: f64, phase: f64, rng: &mut crate::sampling::Rng| {
            p + 5e5 * (std::f64::consts::TAU * 0.3 * t + phase).sin() + 1e4 * rng.range(-1.0, 1.0)
        };
        let pa: Vec<f64> = pa.iter().map(|&p| swing(p, 0.0, &mut self.rng)).collect();
        let pb: Vec<f64> = pb.iter().map(|&p| swing(p, 1.0, &mut self.rng)).collect();
        let h = self.layout.slot(Group::Measurement, "pressure_a").map_or(0, |s| s.dims.iter().product());
        put(measurement, Group::Measurement, "pressure_a", &pa[..h.min(pa.len())]);
        put(measurement, Group::Measurement, "pressure_b", &pb[..h.min(pb.len())]);
        let (ps, pr) = (
            self.supply.0 + 1e4 * self.rng.range(-1.0, 1.0),
            self.supply.1 + 1e3 * self.rng.range(-1.0, 1.0),
        );
        put(measurement, Group::Measurement, "supply_pressure", &[ps]);
        put(measurement, Group::Measurement, "return_pressure", &[pr]);
        match self.mode {
            Mode::Joint => {
                let (mut p, mut v, mut a) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
                for i in 0..n {
                    (p[i], v[i], a[i]) = sine(i, t);
                }
                put(reference, Group::Reference, "theta", &p);
                put(reference, Group::Reference, "theta_dot", &v);
                put(reference, Group::Reference, "theta_ddot", &a);
            }
            Mode::Cartesian => {
                // A circle of 5 cm radius at 0.25 Hz in the world x-y plane through home.
                let (r, w) = (0.05, std::f64::consts::TAU * 0.25);
                let (s, c) = (w * t).sin_cos();
                let e = self.end_effector;
                put(reference, Group::Reference, "position", &[e[0] + r * s, e[1] + r * (c - 1.0), e[2]]);
                put(reference, Group::Reference, "velocity", &[r * w * c, -r * w * s, 0.0]);
                put(reference, Group::Reference, "acceleration", &[-r * w * w * s, -r * w * w * c, 0.0]);
            }
        }
    }

    /// The layout of the exercised controller.
    pub fn layout(&self) -> &ControlLayout {
        &self.layout
    }
}

/// Implements [`ControlEngine`] for the generated `Controller` of one model.
///
/// `generated_control_engine!(Name, module)` defines `pub struct Name` over the generated items
/// in `module` (the `vdcgen_generated` crate, or a module that `include!`s generated code with
/// its controller).
#[macro_export]
macro_rules! generated_control_engine {
    ($name:ident, $m:ident) => {
        /// The generated controller of one model behind
        /// [`ControlEngine`]($crate::engine::control::ControlEngine).
        #[derive(Debug, Clone)]
        pub struct $name {
            controller: $m::Controller,
            mode: $crate::codegen::control::layout::Mode,
            command: [f64; $m::Command::LEN],
            state: [f64; $m::ControllerState::LEN],
        }

        impl $name {
            /// A fresh controller in `mode` with the model's configuration.
            pub fn new(mode: $crate::codegen::control::layout::Mode) -> Self {
                let controller = $m::Controller::new(&$m::ControllerConfig::default());
                let state = controller.state().to_flat();
                $name { controller, mode, command: [0.0; $m::Command::LEN], state }
            }

            /// Checks that `model` is the compiled one.
            pub fn for_model(
                model: &$crate::codegen::model::Model,
                mode: $crate::codegen::control::layout::Mode,
            ) -> Result<Self, $crate::engine::control::ControlEngineError> {
                if model.fingerprint != $m::MODEL_FINGERPRINT {
                    return Err($crate::engine::control::ControlEngineError::ModelMismatch {
                        given: model.name.clone(),
                        compiled: $m::MODEL_NAME.to_string(),
                    });
                }
                Ok(Self::new(mode))
            }

            /// The generated controller.
            pub fn controller(&self) -> &$m::Controller {
                &self.controller
            }
        }

        impl $crate::engine::control::ControlEngine for $name {
            fn name(&self) -> &'static str {
                "generated"
            }

            fn mode(&self) -> $crate::codegen::control::layout::Mode {
                self.mode
            }

            fn set_config(
                &mut self,
                config: &[f64],
            ) -> Result<(), $crate::engine::control::ControlEngineError> {
                let values: &[f64; $m::ControllerConfig::LEN] =
                    config.try_into().map_err(|_| $crate::engine::control::ControlEngineError::Length {
                        what: "config",
                        got: config.len(),
                        expected: $m::ControllerConfig::LEN,
                    })?;
                let config = $m::ControllerConfig::from_flat(values);
                $crate::runtime::check_controller_config!(config)
                    .map_err($crate::engine::control::ControlEngineError::Config)?;
                self.controller = $m::Controller::new(&config);
                self.state = self.controller.state().to_flat();
                Ok(())
            }

            fn reset(&mut self) {
                self.controller.reset();
                self.state = self.controller.state().to_flat();
            }

            fn step(
                &mut self,
                measurement: &[f64],
                reference: &[f64],
            ) -> Result<&[f64], $crate::engine::control::ControlEngineError> {
                use $crate::codegen::control::layout::Mode;
                use $crate::engine::control::ControlEngineError as E;
                let raw: &[f64; $m::RawMeasurement::LEN] = measurement.try_into().map_err(|_| E::Length {
                    what: "measurement",
                    got: measurement.len(),
                    expected: $m::RawMeasurement::LEN,
                })?;
                let raw = $m::RawMeasurement::from_flat(raw);
                let measurement = $m::Measurement::from_raw(&raw);
                let reference = match self.mode {
                    Mode::Joint => {
                        let r: &[f64; $m::JointReference::LEN] =
                            reference.try_into().map_err(|_| E::Length {
                                what: "reference",
                                got: reference.len(),
                                expected: $m::JointReference::LEN,
                            })?;
                        $m::JointReference::from_flat(r).into()
                    }
                    Mode::Cartesian => {
                        let r: &[f64; $m::CartesianReference::LEN] =
                            reference.try_into().map_err(|_| E::Length {
                                what: "reference",
                                got: reference.len(),
                                expected: $m::CartesianReference::LEN,
                            })?;
                        $m::CartesianReference::from_flat(r).into()
                    }
                };
                let command =
                    self.controller.step(&measurement, &reference).map_err(|e| E::Control(e.into()))?;
                self.command = command.to_flat();
                self.state = self.controller.state().to_flat();
                Ok(&self.command)
            }

            fn state(&self) -> &[f64] {
                &self.state
            }

            fn set_state(
                &mut self,
                state: &[f64],
            ) -> Result<(), $crate::engine::control::ControlEngineError> {
                let values: &[f64; $m::ControllerState::LEN] =
                    state.try_into().map_err(|_| $crate::engine::control::ControlEngineError::Length {
                        what: "state",
                        got: state.len(),
                        expected: $m::ControllerState::LEN,
                    })?;
                let resumed = $m::ControllerState::from_flat(values);
                let config = *self.controller.config();
                self.controller = $m::Controller::with_state(&config, &resumed);
                self.state = *values;
                Ok(())
            }
        }
    };
}

generated_control_engine!(GeneratedControlEngine, vdcgen_generated);
