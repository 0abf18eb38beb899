//! The generic controller: [`crate::control::step`] in `f64`, reading the model at run time.
//!
//! One tick checks the measurement and reference ([`checks::input_checks`]), runs the step into
//! a second state buffer, checks the command and that state, and only then commits the new state: on any
//! error the state is exactly the one before the tick and [`GenericController::safe_command`]
//! is the command to apply. Every buffer is allocated in [`GenericController::new`].

use crate::control::checks::{self, ControlCheck, ControlError};
use crate::control::layout::{ControlLayout, Group, Mode};
use crate::control::power::{self, PowerScratch};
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
    power: PowerScratch<f64>,
    flows: Vec<f64>,
}

impl GenericController {
    /// A fresh controller of `model` in `mode` with the model's `controller:` values.
    pub fn new(model: &Model, mode: Mode) -> Self {
        let plan = ControlPlan::new(model, mode);
        let scratch = ControlScratch::new(&plan);
        let (power, flows) = (PowerScratch::new(&plan), vec![0.0; plan.mech.frames.len()]);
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
            power,
            flows,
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

    /// Resumes from `state` (a copy of [`GenericController::state`], same configuration): the
    /// next tick runs as it would have after the tick that left it. Nothing is allocated.
    pub fn set_state(&mut self, state: &[f64]) -> Result<(), ControlError> {
        let expected = self.state.len();
        if state.len() != expected {
            return Err(ControlError::Length { group: Group::State, got: state.len(), expected });
        }
        self.state.copy_from_slice(state);
        self.next.copy_from_slice(state);
        Ok(())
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

    /// The virtual power flows `p = (V_r − V)ᵀ(F_r − F)` of every frame (model order) of the last
    /// tick, `F` the model's force recursion at the tick's θ, θ̇ and the measured accelerations
    /// `theta_ddot` ([`power::power_flows`]).
    pub fn power_flows(&mut self, theta_ddot: &[f64]) -> Result<&[f64], ControlError> {
        let expected = self.plan.layout.coordinates;
        if theta_ddot.len() != expected {
            return Err(ControlError::Length { group: Group::Measurement, got: theta_ddot.len(), expected });
        }
        power::power_flows(&self.plan, &self.scratch, &mut self.power, theta_ddot, &mut self.flows);
        Ok(&self.flows)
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
            return Err(e.into());
        }
        std::mem::swap(&mut self.state, &mut self.next);
        Ok(&self.command)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::symbolic::{self, Graph, Sym};

    fn model(path: &str) -> Model {
        Model::from_path(format!("{}/../{path}", env!("CARGO_MANIFEST_DIR"))).unwrap()
    }

    /// The end-effector origin's world position at home.
    fn home_position(model: &Model) -> [f64; 3] {
        use crate::vdc::{closure, kinematics, Input, Mechanism, Workspace};
        let mech = Mechanism::<f64>::new(model);
        let mut ws = Workspace::new(&mech);
        let (home, zeros) = (model.home(), vec![0.0; model.coordinates.len()]);
        let input = Input {
            theta: &home,
            theta_dot: &zeros,
            theta_ddot: &zeros,
            wrench: crate::spatial::Force::zero(),
        };
        closure::close_loops(&mech, &input, &mut ws);
        kinematics::forward(&mech, &mut ws);
        ws.world_pos[mech.end_effector].into()
    }

    /// `control::step` traced on symbols (inputs: config, state, measurement, reference in
    /// that order; outputs: state, then command), with the number of operations the outputs
    /// need.
    fn traced(model: &Model, mode: Mode) -> (Graph, Vec<Sym>, usize) {
        let (graph, outputs) = symbolic::trace(|| {
            let plan = ControlPlan::<Sym>::new(model, mode);
            let mut scratch = ControlScratch::new(&plan);
            let l = &plan.layout;
            let mut next = 0u32;
            let mut inputs = |g: Group| -> Vec<Sym> {
                let v = (0..l.len(g)).map(|k| Sym::input(next + k as u32)).collect();
                next += l.len(g) as u32;
                v
            };
            let (config, state) = (inputs(Group::Config), inputs(Group::State));
            let (measurement, reference) = (inputs(Group::Measurement), inputs(Group::Reference));
            let zero = <Sym as num_traits::Zero>::zero();
            let mut out_state = vec![zero; l.len(Group::State)];
            let mut command = vec![zero; l.len(Group::Command)];
            let input = StepInput {
                config: &config,
                state: &state,
                measurement: &measurement,
                reference: &reference,
            };
            step::step(
                &plan,
                &mut scratch,
                &input,
                &mut StepOutput { state: &mut out_state, command: &mut command },
            );
            out_state.extend(command);
            out_state
        })
        .unwrap();
        let mut live = vec![false; graph.nodes().len()];
        let mut stack: Vec<u32> = outputs.iter().map(|s| s.id()).collect();
        while let Some(k) = stack.pop() {
            if !std::mem::replace(&mut live[k as usize], true) {
                stack.extend(graph.nodes()[k as usize].operands());
            }
        }
        let ops = graph.nodes().iter().zip(&live).filter(|(n, &l)| l && !n.is_leaf()).count();
        (graph, outputs, ops)
    }

    /// The traced tick, interpreted, equals the generic controller's bit for bit over 300 ticks
    /// of a moving reference (both modes, from a fresh start; θ̇ given, then differenced; the
    /// default model, with Difference dV_r/dt too, and the forestry crane with its drives): the
    /// step has no value-dependent Rust branch. Prints the traced op counts. Negative control:
    /// the traced outputs of the second tick differ from the first tick's.
    #[test]
    fn traced_step_is_the_generic_step() {
        let mut difference = model("model.yaml");
        difference.controller.required_acceleration =
            crate::model::RequiredAcceleration::Difference { cutoff: 8.0 };
        let cases = [
            (model("model.yaml"), ""),
            (difference, " (Difference)"),
            (model("tests/models/forestry_crane.yaml"), ""),
        ];
        for ((model, note), mode) in cases.iter().flat_map(|c| [(c, Mode::Joint), (c, Mode::Cartesian)]) {
            let (graph, outputs, ops) = traced(model, mode);
            eprintln!("{}{note} {mode:?}: {ops} operations ({} nodes)", model.name, graph.nodes().len());
            let p = home_position(model);
            let mut c = GenericController::new(model, mode);
            let l = c.layout().clone();
            let home = model.home();
            let (mut values, mut first, mut changed) = (Vec::new(), None, false);
            for k in 0..300 {
                let t = k as f64 * 1e-3;
                let mut m = vec![0.0; l.len(Group::Measurement)];
                let theta: Vec<f64> = home.iter().map(|h| h + 0.05 * (3.0 * t).sin()).collect();
                m[l.range(Group::Measurement, "theta")].copy_from_slice(&theta);
                m[l.range(Group::Measurement, "theta_dot_measured")][0] = if k < 150 { 1.0 } else { 0.0 };
                for (i, name) in ["pressure_a", "pressure_b"].iter().enumerate() {
                    for x in &mut m[l.range(Group::Measurement, name)] {
                        *x = 5e6 + 3e6 * i as f64 + 1e5 * (7.0 * t).cos();
                    }
                }
                if let Some(hyd) = model.hydraulics.filter(|_| l.hydraulic > 0) {
                    m[l.range(Group::Measurement, "supply_pressure")][0] = hyd.supply_pressure;
                    m[l.range(Group::Measurement, "return_pressure")][0] = hyd.return_pressure;
                }
                let mut r = vec![0.0; l.len(Group::Reference)];
                match mode {
                    Mode::Joint => r[l.range(Group::Reference, "theta")].copy_from_slice(&home),
                    Mode::Cartesian => r[l.range(Group::Reference, "position")].copy_from_slice(&[
                        p[0],
                        p[1] + 0.1 * t,
                        p[2],
                    ]),
                }
                let flat: Vec<f64> =
                    c.config().iter().chain(c.state()).chain(&m).chain(&r).copied().collect();
                graph.eval_into(&flat, &mut values);
                let want: Vec<f64> = outputs.iter().map(|s| values[s.id() as usize]).collect();
                let cmd = c.step(&m, &r).expect("a valid tick").to_vec();
                let got: Vec<f64> = c.state().iter().chain(&cmd).copied().collect();
                // Bit for bit, but for the sign of a zero (the graph keeps one zero constant).
                let diff = got
                    .iter()
                    .zip(&want)
                    .position(|(a, b)| a.to_bits() != b.to_bits() && !(*a == 0.0 && *b == 0.0));
                assert!(
                    diff.is_none(),
                    "{mode:?} tick {k}: output {diff:?} differs: {:?} {:?}",
                    diff.map(|i| got[i]),
                    diff.map(|i| want[i])
                );
                changed |= first.as_ref().is_some_and(|f: &Vec<f64>| f[..] != want[..]);
                first.get_or_insert(want);
            }
            assert!(changed, "{mode:?}: the comparison saw one output only");
        }
    }
}
