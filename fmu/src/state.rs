//! `fmi2GetFMUstate` / `fmi2SetFMUstate`: a copy of everything an instance's future depends
//! on ([`InstanceState`]): every variable's value (parameters, the inputs last set, the outputs),
//! the phase, the stop time, the tick, and the run's state as data (the plant's continuous and
//! discrete state, the controller's state with its estimates and filters, the noise generator,
//! the commands held, the counters; [`vdcgen::simulate::closed_loop::LoopSnapshot`]). Taking one
//! allocates; restoring into the run it was taken of does not.

use crate::closed::ClosedSnapshot;
use crate::controller::ControllerSnapshot;
use crate::instance::{Instance, Phase, Run};
use vdcgen::simulate::SimulatorSnapshot;

/// The run's part of a saved state, by kind.
enum RunState {
    Plant(SimulatorSnapshot),
    Controller(Box<ControllerSnapshot>),
    Closed(Box<ClosedSnapshot>),
}

/// A saved instance state (the `fmi2FMUstate` the master holds).
pub struct InstanceState {
    values: Vec<f64>,
    phase: Phase,
    stop: Option<f64>,
    tick: usize,
    stale: bool,
    run: Option<RunState>,
}

impl Instance {
    /// The instance's state now.
    pub fn save(&self) -> InstanceState {
        let run = self.run.as_ref().map(|r| match r {
            Run::Plant(p) => RunState::Plant(p.snapshot()),
            Run::Controller(c) => RunState::Controller(Box::new(c.snapshot())),
            Run::Closed(c) => RunState::Closed(Box::new(c.snapshot())),
        });
        InstanceState {
            values: self.values.clone(),
            phase: self.phase,
            stop: self.stop,
            tick: self.tick,
            stale: self.stale,
            run,
        }
    }

    /// Back to the saved state `s` (of this FMU). A run in progress is kept and its state
    /// replaced; without one (after `fmi2Reset`, or a state saved while stepping restored
    /// before initialization) the run is built again from the saved parameters first.
    pub fn load(&mut self, s: &InstanceState) -> Result<(), String> {
        if s.values.len() != self.values.len() {
            return Err(format!(
                "the FMU state has {} variables, this FMU {}: it belongs to another FMU",
                s.values.len(),
                self.values.len()
            ));
        }
        let np = self.vars.parameters.len();
        let same_parameters =
            self.values[..np].iter().zip(&s.values[..np]).all(|(a, b)| a.to_bits() == b.to_bits());
        self.values.copy_from_slice(&s.values);
        self.stop = s.stop;
        match &s.run {
            None => self.run = None,
            Some(saved) => {
                if self.run.is_none() || !same_parameters {
                    self.run = Some(self.build()?);
                }
                match (self.run.as_mut(), saved) {
                    (Some(Run::Plant(p)), RunState::Plant(x)) => p.restore(x)?,
                    (Some(Run::Controller(c)), RunState::Controller(x)) => c.restore(x),
                    (Some(Run::Closed(c)), RunState::Closed(x)) => c.restore(x)?,
                    _ => return Err("the FMU state is of another kind of FMU".into()),
                }
            }
        }
        self.phase = s.phase;
        self.tick = s.tick;
        self.stale = s.stale;
        Ok(())
    }
}
