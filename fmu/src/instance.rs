//! One FMU instance: its kind, its variables' values, its phase and the run it steps.

use crate::closed::ClosedRun;
use crate::controller::ControllerRun;
use crate::fmi2::{CallbackFunctions, Status};
use crate::plant::PlantRun;
use std::ffi::{CStr, CString};
use vdcgen::codegen::model::Model;
use vdcgen::export::fmu::{configure, variables, Causality, Kind, Type, Variables};
use vdcgen::simulate::closed_loop::MAX_PLANT_STEPS;

/// Where an instance is in FMI 2.0's co-simulation state machine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// After `fmi2Instantiate` or `fmi2Reset`: parameters and inputs may be set.
    Instantiated,
    /// Between `fmi2EnterInitializationMode` and `fmi2ExitInitializationMode`.
    Initialization,
    /// Stepping.
    Stepping,
    /// After `fmi2Terminate`.
    Terminated,
    /// After an error: only `fmi2Reset`, `fmi2FreeInstance` and the getters.
    Failed,
}

/// The run an instance steps, by kind.
pub enum Run {
    /// The plant.
    Plant(Box<PlantRun>),
    /// The controller.
    Controller(Box<ControllerRun>),
    /// The closed loop.
    Closed(Box<ClosedRun>),
}

/// An FMU instance (the `fmi2Component`).
pub struct Instance {
    /// The instance's name, for the logger.
    pub name: CString,
    /// The master's callbacks.
    pub callbacks: CallbackFunctions,
    /// Whether the master asked for debug messages.
    pub logging: bool,
    /// Which FMU this is.
    pub kind: Kind,
    /// The compiled-in model.
    pub model: Model,
    /// Its variables.
    pub vars: Variables,
    /// Every variable's value, by value reference.
    pub values: Vec<f64>,
    /// The phase.
    pub phase: Phase,
    /// The stop time given to `fmi2SetupExperiment`, if any.
    pub stop: Option<f64>,
    /// The run, from `fmi2ExitInitializationMode` on.
    pub run: Option<Run>,
    /// Whether the outputs must be computed again (inputs set since they were).
    pub stale: bool,
    /// The current communication point's tick.
    pub tick: usize,
}

impl Instance {
    /// A fresh instance of `kind` on `model`, every variable at its start value.
    pub fn new(
        name: CString,
        callbacks: CallbackFunctions,
        logging: bool,
        kind: Kind,
        model: Model,
    ) -> Instance {
        let vars = variables(&model, kind);
        let values = vars.all().map(|v| v.start).collect();
        Instance {
            name,
            callbacks,
            logging,
            kind,
            model,
            vars,
            values,
            phase: Phase::Instantiated,
            stop: None,
            run: None,
            stale: true,
            tick: 0,
        }
    }

    /// Back to the state after `fmi2Instantiate`.
    pub fn reset(&mut self) {
        self.values = self.vars.all().map(|v| v.start).collect();
        self.phase = Phase::Instantiated;
        self.stop = None;
        self.run = None;
        self.stale = true;
        self.tick = 0;
    }

    /// Logs `message` through the master's logger: errors always, the rest when logging is on.
    pub fn log(&self, status: Status, message: &str) {
        if status == Status::Ok && !self.logging {
            return;
        }
        log_to(&self.callbacks, &self.name, status, message);
    }

    /// Logs `message` as an error and fails the instance.
    pub fn fail(&mut self, message: &str) -> Status {
        self.phase = Phase::Failed;
        self.log(Status::Error, message);
        Status::Error
    }

    /// Checks a value reference and its type.
    pub fn check(&self, vr: u32, ty: Type) -> Result<usize, String> {
        let vr = vr as usize;
        match self.vars.all().nth(vr) {
            Some(v) if v.ty == ty => Ok(vr),
            Some(v) => Err(format!("value reference {vr} is `{}`, not of type {ty:?}", v.name)),
            None => Err(format!("value reference {vr}: no such variable (there are {})", self.vars.len())),
        }
    }

    /// Sets variable `vr` (checked): a parameter before initialization ends, an input any time.
    pub fn set(&mut self, vr: usize, value: f64) -> Result<(), String> {
        let v = self.vars.all().nth(vr).map(|v| (v.causality, v.name.clone()));
        match v {
            Some((Causality::Output, name)) => Err(format!("`{name}` is an output: it cannot be set")),
            Some((Causality::Parameter, name))
                if !matches!(self.phase, Phase::Instantiated | Phase::Initialization) =>
            {
                Err(format!("`{name}` is a fixed parameter: it can be set only before initialization ends"))
            }
            Some((_, name)) if !value.is_finite() => {
                Err(format!("`{name}` = {value}: expected a finite number"))
            }
            Some((Causality::Input, _)) => {
                self.values[vr] = value;
                self.stale = true;
                Ok(())
            }
            Some(_) => {
                self.values[vr] = value;
                Ok(())
            }
            None => Err(format!("value reference {vr}: no such variable")),
        }
    }

    /// Builds the run from the parameters (`fmi2ExitInitializationMode`) and computes the
    /// outputs at time 0.
    pub fn start(&mut self) -> Result<(), String> {
        let np = self.vars.parameters.len();
        let t_s = self.model.controller.sample_time;
        // `vdcgen simulate`'s step limit (an hour at 1 kHz) unless the stop time is longer.
        let longest = MAX_PLANT_STEPS * t_s;
        let duration = self.stop.filter(|&d| d > 0.0 && d <= longest).unwrap_or(longest);
        let s = configure(&self.model, self.kind, &self.values[..np], duration);
        if let Some(h) = s.model.hydraulics {
            // Set values are finite (`Instance::set`).
            if h.supply_pressure <= h.return_pressure {
                return Err(format!(
                    "supply_pressure_Pa = {} Pa: expected more than the return pressure, {} Pa",
                    h.supply_pressure, h.return_pressure
                ));
            }
        }
        // The plant's masses (runtime bodies) must be positive: the parameters are finite.
        let masses = self.vars.parameters.iter().zip(&self.values[..np]);
        if let Some((v, m)) = masses.filter(|(v, _)| v.name.starts_with("mass_")).find(|(_, &m)| m <= 0.0) {
            return Err(format!("{} = {m} kg: expected a positive mass", v.name));
        }
        self.run = Some(self.build()?);
        self.tick = 0;
        self.stale = true;
        self.refresh()
    }

    /// A fresh run of the parameters' values, at time 0.
    pub fn build(&self) -> Result<Run, String> {
        let np = self.vars.parameters.len();
        let t_s = self.model.controller.sample_time;
        // `vdcgen simulate`'s step limit (an hour at 1 kHz) unless the stop time is longer.
        let longest = MAX_PLANT_STEPS * t_s;
        let duration = self.stop.filter(|&d| d > 0.0 && d <= longest).unwrap_or(longest);
        let s = configure(&self.model, self.kind, &self.values[..np], duration);
        Ok(match self.kind {
            Kind::Plant => {
                Run::Plant(Box::new(PlantRun::new(&s.model, s.options.plant_parameters.as_deref())?))
            }
            Kind::Controller => Run::Controller(Box::new(ControllerRun::new(&s)?)),
            Kind::ClosedLoop => Run::Closed(Box::new(ClosedRun::new(&s)?)),
        })
    }

    /// Computes the outputs at the current point if inputs changed since they were.
    pub fn refresh(&mut self) -> Result<(), String> {
        if !self.stale {
            return Ok(());
        }
        let (np, ni) = (self.vars.parameters.len(), self.vars.inputs.len());
        let (inputs, outputs) = self.values[np..].split_at_mut(ni);
        match self.run.as_mut() {
            Some(Run::Plant(p)) => p.outputs(inputs, outputs)?,
            Some(Run::Controller(c)) => c.outputs(inputs, outputs)?,
            Some(Run::Closed(c)) => c.outputs(inputs, outputs)?,
            None => return Ok(()),
        }
        self.stale = false;
        Ok(())
    }

    /// `fmi2DoStep` from `t` over `h`: a whole number of controller periods from the current
    /// point.
    pub fn step(&mut self, t: f64, h: f64) -> Result<(), String> {
        let t_s = self.model.controller.sample_time;
        let now = self.tick as f64 * t_s;
        if (t - now).abs() > 1e-9 * t_s.max(now) {
            return Err(format!("fmi2DoStep at t = {t} s: the FMU is at t = {now} s"));
        }
        let m = (h / t_s).round();
        if !(m >= 1.0 && (h - m * t_s).abs() <= 1e-9 * h) {
            return Err(format!(
                "fmi2DoStep over {h} s: expected a whole number of controller periods ({t_s} s; the plant and the \
                 controller change at their ticks)"
            ));
        }
        for _ in 0..m as usize {
            // The outputs of the current point (the controller's tick, the plant's θ̈) before
            // the period is integrated, as `vdcgen simulate` observes its plant each tick.
            self.refresh()?;
            let np = self.vars.parameters.len();
            let ni = self.vars.inputs.len();
            let inputs = &self.values[np..np + ni];
            match self.run.as_mut() {
                Some(Run::Plant(p)) => p.tick(inputs)?,
                Some(Run::Controller(c)) => c.commit(),
                Some(Run::Closed(c)) => c.tick()?,
                None => return Err("fmi2DoStep before fmi2ExitInitializationMode".into()),
            }
            self.tick += 1;
            self.stale = true;
        }
        self.refresh()
    }
}

/// Logs `message` through the logger of `callbacks` as instance `name`.
pub fn log_to(callbacks: &CallbackFunctions, name: &CStr, status: Status, message: &str) {
    if let Some(logger) = callbacks.logger {
        let category = match status {
            Status::Ok => c"logAll",
            Status::Warning => c"logStatusWarning",
            _ => c"logStatusError",
        };
        // A message with a NUL in it is cut there (it cannot cross as a C string).
        let text = CString::new(message.split('\0').next().unwrap_or_default()).unwrap_or_default();
        // SAFETY: the master's logger, with a NUL-terminated format "%s" and one string.
        unsafe {
            logger(
                callbacks.component_environment,
                name.as_ptr(),
                status,
                category.as_ptr(),
                c"%s".as_ptr(),
                text.as_ptr(),
            )
        };
    }
}
