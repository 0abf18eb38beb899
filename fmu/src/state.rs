//! `fmi2GetFMUstate` / `fmi2SetFMUstate`: a copy of everything an instance's future depends
//! on ([`InstanceState`]): every variable's value (parameters, the inputs last set, the outputs),
//! the phase, the stop time, the tick, and the run's state as data (the plant's continuous and
//! discrete state, the controller's state with its estimates and filters, the noise generator,
//! the commands held, the counters; [`vdcgen::simulate::closed_loop::LoopSnapshot`]). Taking one
//! allocates; restoring into the run it was taken of does not.

use crate::closed::ClosedSnapshot;
use crate::controller::ControllerRun;
use crate::controller::ControllerSnapshot;
use crate::instance::{Instance, Phase, Run};
use vdcgen::simulate::words::{put_slice, Words};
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
        let run = self.run.as_ref().map(run_state);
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

/// The state of a run.
fn run_state(r: &Run) -> RunState {
    match r {
        Run::Plant(p) => RunState::Plant(p.snapshot()),
        Run::Controller(c) => RunState::Controller(Box::new(c.snapshot())),
        Run::Closed(c) => RunState::Closed(Box::new(c.snapshot())),
    }
}

/// The first word of a serialized state: `vdcgen` and the format, 1.
const MAGIC: u64 = 0x7664_6367_656e_0001;

const PHASES: [Phase; 5] =
    [Phase::Instantiated, Phase::Initialization, Phase::Stepping, Phase::Terminated, Phase::Failed];

impl Instance {
    /// `s` as bytes (`fmi2SerializeFMUstate`): 64-bit little-endian words, numbers by their
    /// bits ([`vdcgen::simulate::words`]).
    pub fn serialize(&self, s: &InstanceState) -> Vec<u8> {
        let kind = vdcgen::export::fmu::Kind::ALL.iter().position(|&k| k == self.kind).unwrap_or(0);
        let mut w = vec![MAGIC, kind as u64];
        put_slice(&mut w, &s.values);
        w.push(PHASES.iter().position(|&p| p == s.phase).unwrap_or(0) as u64);
        match s.stop {
            Some(t) => w.extend([1, t.to_bits()]),
            None => w.push(0),
        }
        w.extend([s.tick as u64, u64::from(s.stale)]);
        match &s.run {
            None => w.push(0),
            Some(RunState::Plant(x)) => {
                w.push(1);
                x.write(&mut w);
            }
            Some(RunState::Controller(x)) => {
                w.push(2);
                ControllerRun::write(x, &mut w);
            }
            Some(RunState::Closed(x)) => {
                w.push(3);
                x.write(&mut w);
            }
        }
        w.iter().flat_map(|x| x.to_le_bytes()).collect()
    }

    /// A state from bytes of [`Instance::serialize`] (`fmi2DeSerializeFMUstate`) of this FMU:
    /// read into a state of a run built from the serialized parameters, which gives every
    /// length to check.
    pub fn deserialize(&mut self, bytes: &[u8]) -> Result<InstanceState, String> {
        if !bytes.len().is_multiple_of(8) {
            return Err(format!(
                "{} bytes: a serialized state of this FMU is whole 8-byte words",
                bytes.len()
            ));
        }
        let words: Vec<u64> =
            bytes.chunks_exact(8).map(|c| u64::from_le_bytes(c.try_into().unwrap_or([0; 8]))).collect();
        let mut r = Words::new(&words);
        let e = |e: vdcgen::simulate::words::WordsError| e.to_string();
        let kind = vdcgen::export::fmu::Kind::ALL.iter().position(|&k| k == self.kind).unwrap_or(0);
        if r.word().map_err(e)? != MAGIC || r.word().map_err(e)? != kind as u64 {
            return Err("the bytes are not a serialized state of this kind of FMU".into());
        }
        let mut values = vec![0.0; self.values.len()];
        r.slice(&mut values).map_err(e)?;
        let phase = *PHASES.get(r.word().map_err(e)? as usize).ok_or("an unknown phase")?;
        let stop = if r.flag().map_err(e)? { Some(r.number().map_err(e)?) } else { None };
        let tick = r.word().map_err(e)? as usize;
        let stale = r.flag().map_err(e)?;
        let run = match r.word().map_err(e)? {
            0 => None,
            tag => {
                // A run of the serialized parameters, whose state the words fill.
                let (own_values, own_stop) = (std::mem::replace(&mut self.values, values.clone()), self.stop);
                self.stop = stop;
                let built = self.build();
                (self.values, self.stop) = (own_values, own_stop);
                let mut state = run_state(&built?);
                match (&mut state, tag) {
                    (RunState::Plant(x), 1) => x.read(&mut r).map_err(e)?,
                    (RunState::Controller(x), 2) => ControllerRun::read(x, &mut r)?,
                    (RunState::Closed(x), 3) => x.read(&mut r)?,
                    _ => return Err("the serialized state is of another kind of FMU".into()),
                }
                Some(state)
            }
        };
        if !r.finished() {
            return Err("the serialized state has more data than this FMU's".into());
        }
        Ok(InstanceState { values, phase, stop, tick, stale, run })
    }
}
