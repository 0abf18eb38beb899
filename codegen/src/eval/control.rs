//! The generic controller: [`crate::control::step`] in `f64`, reading the model at run time.
//!
//! One tick checks the measurement and reference ([`checks::input_checks`]), runs the step into
//! a second state buffer, checks the command and that state, and only then commits the new state: on any
//! error the state is exactly the one before the tick and [`GenericController::safe_command`]
//! is the command to apply. Every buffer is allocated in [`GenericController::new`].

use crate::control::checks::{self, ControlCheck, ControlError};
use crate::control::layout::{ControlLayout, Group, Mode};
use crate::control::step::{self, ControlPlan, ControlScratch, StepInput, StepOutput};
use crate::model::Model;

/// The VDC controller of one model in `f64`.
#[derive(Debug, Clone)]
pub struct GenericController {
    plan: ControlPlan<f64>,
    scratch: ControlScratch<f64>,
    checks: Vec<ControlCheck>,
    config: Vec<f64>,
    state: Vec<f64>,
    next: Vec<f64>,
    command: Vec<f64>,
    safe: Vec<f64>,
}

impl GenericController {
    /// A fresh controller of `model` in `mode` with the model's `controller:` values.
    pub fn new(model: &Model, mode: Mode) -> Self {
        let plan = ControlPlan::new(model, mode);
        let scratch = ControlScratch::new(&plan);
        let l = &plan.layout;
        let config = l.config_values(model);
        let state = l.initial_state_of(&config);
        GenericController {
            checks: checks::input_checks(l, model),
            next: state.clone(),
            command: vec![0.0; l.len(Group::Command)],
            safe: checks::safe_command(l),
            config,
            state,
            scratch,
            plan,
        }
    }

    /// The same controller with config values `config` ([`ControlLayout::config_values_of`]
    /// gives them from a `ControllerSpec`), fresh.
    pub fn with_values(mut self, config: Vec<f64>) -> Result<Self, ControlError> {
        let expected = self.plan.layout.len(Group::Config);
        if config.len() != expected {
            return Err(ControlError::Length { group: Group::Config, got: config.len(), expected });
        }
        self.config = config;
        self.reset();
        Ok(self)
    }

    /// The layout of its inputs and outputs.
    pub fn layout(&self) -> &ControlLayout {
        &self.plan.layout
    }

    /// The config values in force.
    pub fn config(&self) -> &[f64] {
        &self.config
    }

    /// The state after the last successful tick.
    pub fn state(&self) -> &[f64] {
        &self.state
    }

    /// The body estimates θ̂_A (13 per body, model order) of the state.
    pub fn estimates(&self) -> &[f64] {
        &self.state[self.plan.layout.range(Group::State, "body_estimate")]
    }

    /// The values of state slot `name` (empty if there is none).
    pub fn state_slot(&self, name: &str) -> &[f64] {
        &self.state[self.plan.layout.range(Group::State, name)]
    }

    /// The command of the last tick (zeros after an error).
    pub fn command(&self) -> &[f64] {
        &self.command
    }

    /// The command to apply after an error: valves 0, forces, torques and rates 0.
    pub fn safe_command(&self) -> &[f64] {
        &self.safe
    }

    /// The intermediates of the last tick (V, V_r, F*_r, F_r …), for analyses and tests.
    pub fn scratch(&self) -> &ControlScratch<f64> {
        &self.scratch
    }

    /// The plan (the model's numbers as the tick reads them).
    pub fn plan(&self) -> &ControlPlan<f64> {
        &self.plan
    }

    /// Back to a fresh controller: `started` = 0, the estimates at the config's initial values.
    pub fn reset(&mut self) {
        self.state = self.plan.layout.initial_state_of(&self.config);
        self.next.clone_from(&self.state);
        self.command.fill(0.0);
    }

    /// One tick: `measurement` and `reference` in the layout's groups. Returns the command;
    /// on error the state is unchanged and [`GenericController::safe_command`] applies.
    pub fn step(&mut self, measurement: &[f64], reference: &[f64]) -> Result<&[f64], ControlError> {
        let l = &self.plan.layout;
        for (group, got) in [(Group::Measurement, measurement.len()), (Group::Reference, reference.len())] {
            let expected = l.len(group);
            if got != expected {
                return Err(ControlError::Length { group, got, expected });
            }
        }
        checks::check_inputs(&self.checks, measurement, reference)?;
        let input = StepInput { config: &self.config, state: &self.state, measurement, reference };
        let mut output = StepOutput { state: &mut self.next, command: &mut self.command };
        step::step(&self.plan, &mut self.scratch, &input, &mut output);
        if let Err(e) =
            checks::check_command(l, &self.command).and_then(|()| checks::check_state(l, &self.next))
        {
            self.command.fill(0.0);
            return Err(e);
        }
        std::mem::swap(&mut self.state, &mut self.next);
        Ok(&self.command)
    }
}
