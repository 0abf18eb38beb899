//! The controller FMU: the generated VDC controller of `vdcgen simulate`, fed measurements and
//! a reference (the model's demonstration motion or the reference inputs).

use vdcgen::codegen::control::layout::{ControlLayout, Group, Mode};
use vdcgen::codegen::model::Model;
use vdcgen::engine::control::{ControlEngine, GeneratedControlEngine};
use vdcgen::export::fmu::Settings;
use vdcgen::reference::{joint_reference, CartesianPath};
use vdcgen::simulate::closed_loop::{controller_spec, estimate_columns, MeasurementSlots};
use vdcgen::simulate::words::{put_slice, Words};

/// A [`ControllerRun`]'s state ([`ControllerRun::snapshot`]).
#[derive(Clone)]
pub struct ControllerSnapshot {
    engine: GeneratedControlEngine,
    before: Option<GeneratedControlEngine>,
    k: usize,
}

/// A controller run. Its command at a communication point depends on the inputs there (a
/// sampled controller with direct feedthrough): it is computed when an output is read, from the
/// controller's state at the point's start (kept, so that new inputs at the same point
/// recompute it), and committed by `fmi2DoStep`.
pub struct ControllerRun {
    model: Model,
    engine: GeneratedControlEngine,
    /// The controller before the current point's tick, while that tick is computed.
    before: Option<GeneratedControlEngine>,
    mode: Mode,
    path: Option<CartesianPath>,
    demo: bool,
    layout: ControlLayout,
    estimates: Vec<usize>,
    measurement: Vec<f64>,
    slots: MeasurementSlots,
    reference: Vec<f64>,
    desired: [Vec<f64>; 3],
    /// The tick at the current communication point.
    k: usize,
    t_s: f64,
}

impl ControllerRun {
    /// The controller of `vdcgen simulate` configured as the settings say (mode, adaptation,
    /// gains), fresh.
    pub fn new(s: &Settings) -> Result<ControllerRun, String> {
        let model = &s.model;
        let mode = if s.options.motion == vdcgen::simulate::closed_loop::Motion::Cartesian {
            Mode::Cartesian
        } else {
            Mode::Joint
        };
        let layout = ControlLayout::new(model, mode);
        if layout.hydraulic != model.cylinders.len() {
            return Err(format!(
                "model `{}` has no controller data for its cylinders (hydraulics incomplete)",
                model.name
            ));
        }
        let mut engine = GeneratedControlEngine::for_model(model, mode).map_err(|e| e.to_string())?;
        engine
            .set_config(&layout.config_values_of(&controller_spec(model, &s.options)))
            .map_err(|e| e.to_string())?;
        let path = match mode {
            Mode::Cartesian if s.demo_reference => Some(
                CartesianPath::of_model(model)
                    .map_err(|e| e.to_string())?
                    .ok_or_else(|| format!("model `{}` has no `cartesian_motion:`", model.name))?,
            ),
            _ => None,
        };
        let estimates = estimate_columns(model)
            .iter()
            .map(|(_, part, i)| layout.range(Group::State, &format!("{part}_estimate")).start + i)
            .collect();
        let n = model.coordinates.len();
        Ok(ControllerRun {
            engine,
            before: None,
            mode,
            path,
            demo: s.demo_reference,
            measurement: vec![0.0; layout.len(Group::Measurement)],
            slots: MeasurementSlots::new(&layout),
            reference: vec![0.0; layout.len(Group::Reference)],
            layout,
            estimates,
            desired: [vec![0.0; n], vec![0.0; n], vec![0.0; n]],
            k: 0,
            t_s: model.controller.sample_time,
            model: model.clone(),
        })
    }

    /// The command and estimates at the current point for `inputs` ([`vdcgen::export::fmu::variables`]'
    /// controller order), into `out`; the tick stays uncommitted until [`ControllerRun::commit`].
    pub fn outputs(&mut self, inputs: &[f64], out: &mut [f64]) -> Result<(), String> {
        let (n, nc) = (self.model.coordinates.len(), self.model.cylinders.len());
        let time = self.k as f64 * self.t_s;
        // The same measurement as the closed loop's without noise: exact θ̇, flag "measured".
        let r = |g, name: &str| self.layout.range(g, name);
        let p = 2 * n + 2 * nc;
        self.slots.write(
            &mut self.measurement,
            &inputs[..n],
            &inputs[n..2 * n],
            &inputs[2 * n..2 * n + nc],
            &inputs[2 * n + nc..p],
            (inputs[p], inputs[p + 1]),
            true,
        );
        let joint = &inputs[p + 2..p + 2 + 3 * n];
        let cartesian = &inputs[p + 2 + 3 * n..p + 2 + 3 * n + 9];
        let names = match self.mode {
            Mode::Cartesian => ["position", "velocity", "acceleration"],
            Mode::Joint => ["theta", "theta_dot", "theta_ddot"],
        };
        // The reference written in place: nothing is allocated per tick.
        let demo_path = match (self.mode, self.demo) {
            (Mode::Cartesian, true) => {
                let (pos, vel, acc) =
                    self.path.as_ref().map_or(([0.0; 3], [0.0; 3], [0.0; 3]), |p| p.at(time));
                Some([pos, vel, acc])
            }
            _ => None,
        };
        if let (Mode::Joint, true) = (self.mode, self.demo) {
            let [a, b, c] = &mut self.desired;
            joint_reference(&self.model, time, a, b, c).map_err(|e| e.to_string())?;
        }
        for (order, name) in names.iter().enumerate() {
            let slot = &mut self.reference[self.layout.range(Group::Reference, name)];
            match (self.mode, &demo_path) {
                (Mode::Cartesian, Some(demo)) => slot.copy_from_slice(&demo[order]),
                (Mode::Joint, _) if self.demo => slot.copy_from_slice(&self.desired[order]),
                (Mode::Cartesian, _) => slot.copy_from_slice(&cartesian[3 * order..3 * order + 3]),
                (Mode::Joint, _) => slot.copy_from_slice(&joint[n * order..n * (order + 1)]),
            }
        }
        // A second read at the same point starts again from the point's state.
        match &self.before {
            Some(b) => self.engine = b.clone(),
            None => self.before = Some(self.engine.clone()),
        }
        let command = self
            .engine
            .step(&self.measurement, &self.reference)
            .map_err(|e| format!("at t = {time:.4} s the controller stopped: {e}"))?;
        let (valve, torque) = (r(Group::Command, "valve"), r(Group::Command, "drive_torque"));
        let mut k = 0;
        for &v in command[valve].iter().chain(&command[torque]) {
            out[k] = v;
            k += 1;
        }
        let state = self.engine.state();
        for &e in &self.estimates {
            out[k] = state[e];
            k += 1;
        }
        Ok(())
    }

    /// The controller's state at the current point: the engine (generated, so cloneable: its
    /// state is plain data), the one before the point's uncommitted tick, and the tick.
    pub fn snapshot(&self) -> ControllerSnapshot {
        ControllerSnapshot { engine: self.engine.clone(), before: self.before.clone(), k: self.k }
    }

    /// Back to the point of `s` (a snapshot of this run).
    pub fn restore(&mut self, s: &ControllerSnapshot) {
        self.engine.clone_from(&s.engine);
        self.before.clone_from(&s.before);
        self.k = s.k;
    }

    /// Appends the snapshot as words (the controller states, the one before the point's tick
    /// when there is one, and the tick).
    pub fn write(s: &ControllerSnapshot, out: &mut Vec<u64>) {
        put_slice(out, s.engine.state());
        match &s.before {
            Some(b) => {
                out.push(1);
                put_slice(out, b.state());
            }
            None => out.push(0),
        }
        out.push(s.k as u64);
    }

    /// Reads words written by [`ControllerRun::write`] into `s` (a snapshot of this run).
    pub fn read(s: &mut ControllerSnapshot, w: &mut Words<'_>) -> Result<(), String> {
        let mut state = s.engine.state().to_vec();
        w.slice(&mut state).map_err(|e| e.to_string())?;
        s.engine.set_state(&state).map_err(|e| e.to_string())?;
        s.before = match w.flag().map_err(|e| e.to_string())? {
            true => {
                w.slice(&mut state).map_err(|e| e.to_string())?;
                let mut b = s.engine.clone();
                b.set_state(&state).map_err(|e| e.to_string())?;
                Some(b)
            }
            false => None,
        };
        s.k = w.word().map_err(|e| e.to_string())? as usize;
        Ok(())
    }

    /// Commits the current point's tick (computed by [`ControllerRun::outputs`]) and moves to
    /// the next point.
    pub fn commit(&mut self) {
        self.before = None;
        self.k += 1;
    }
}
