//! The plant FMU: [`vdcgen::simulate::Simulator`] of `vdcgen simulate`, driven by the valve
//! command and drive torque inputs.

use vdcgen::codegen::model::Model;
use vdcgen::engine::{Engine, GeneratedEngine};
use vdcgen::simulate::{Plant, PlantOptions, Simulator, SimulatorSnapshot};

/// A plant run: the simulator at rest at home, and the engine that places the end effector.
pub struct PlantRun {
    sim: Simulator,
    tcp: GeneratedEngine,
    ee: usize,
    zeros: Vec<f64>,
    valve: Vec<f64>,
    torque: Vec<f64>,
}

impl PlantRun {
    /// The plant of `vdcgen simulate` (its published options) on `model`, at rest at home,
    /// with the runtime bodies' `parameters` (the model's when `None`) in both engines.
    pub fn new(model: &Model, parameters: Option<&[f64]>) -> Result<PlantRun, String> {
        let made = || -> Result<GeneratedEngine, String> {
            let mut e = GeneratedEngine::for_model(model).map_err(|e| e.to_string())?;
            if let Some(p) = parameters {
                e.set_parameters(p).map_err(|e| format!("the runtime bodies' parameters: {e}"))?;
            }
            Ok(e)
        };
        let engine = made()?;
        let mut plant =
            Plant::new(model, Box::new(engine), PlantOptions::published(model)).map_err(|e| e.to_string())?;
        let home = model.home();
        let (pa, pb) = plant.rest_pressures(&home).map_err(|e| e.to_string())?;
        let x0 = plant.initial_state(&home, &pa, &pb).map_err(|e| e.to_string())?;
        let sim = Simulator::new(plant, x0, model.controller.sample_time).map_err(|e| e.to_string())?;
        Ok(PlantRun {
            sim,
            tcp: made()?,
            ee: model.end_effector.0,
            zeros: vec![0.0; model.coordinates.len()],
            valve: vec![0.0; model.cylinders.len()],
            torque: vec![0.0; model.drives.len()],
        })
    }

    /// The outputs at the current state ([`vdcgen::export::fmu::variables`]' plant order) for the
    /// inputs `inputs` (valves, then torques: θ̈ depends on the torques), as the closed loop
    /// observes its plant before each tick.
    pub fn outputs(&mut self, inputs: &[f64], out: &mut [f64]) -> Result<(), String> {
        let (n, nc) = (self.zeros.len(), self.valve.len());
        self.torque.copy_from_slice(&inputs[nc..]);
        let (accel, force) = {
            let o = if self.torque.is_empty() {
                self.sim.observe()
            } else {
                self.sim.observe_with_torques(&self.torque)
            }
            .map_err(|e| e.to_string())?;
            (o.theta_ddot.clone(), o.force.clone())
        };
        let l = self.sim.plant().layout();
        let x = self.sim.state();
        let (theta, theta_dot) = (&x[l.theta()], &x[l.theta_dot()]);
        let mut k = 0;
        let mut put = |v: f64| {
            out[k] = v;
            k += 1;
        };
        for j in 0..n {
            put(theta[j]);
            put(theta_dot[j]);
            put(accel[j]);
        }
        for (i, f) in force.iter().enumerate() {
            put(*f);
            put(x[l.pa().start + i]);
            put(x[l.pb().start + i]);
            put(x[l.spool().start + i]);
        }
        let time = self.sim.time();
        self.tcp
            .evaluate(theta, theta_dot, &self.zeros, &[0.0; 6])
            .map_err(|e| format!("at t = {time:.4} s: {e}"))?;
        for v in self.tcp.position(self.ee) {
            put(v);
        }
        Ok(())
    }

    /// The plant's state at the current point (the inputs are the instance's values).
    pub fn snapshot(&self) -> SimulatorSnapshot {
        self.sim.snapshot()
    }

    /// Back to the point of `s` (a snapshot of this run).
    pub fn restore(&mut self, s: &SimulatorSnapshot) -> Result<(), String> {
        self.sim.restore(s).map_err(|e| e.to_string())
    }

    /// One controller period under the inputs (valves, then torques).
    pub fn tick(&mut self, inputs: &[f64]) -> Result<(), String> {
        let nc = self.valve.len();
        self.valve.copy_from_slice(&inputs[..nc]);
        self.torque.copy_from_slice(&inputs[nc..]);
        self.sim.tick(&self.valve, &self.torque).map_err(|e| e.to_string())
    }
}
