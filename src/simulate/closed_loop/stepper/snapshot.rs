//! A closed loop's state as data ([`LoopSnapshot`]): what the FMU's `fmi2GetFMUstate` saves and
//! `fmi2SetFMUstate` restores. The engines are boxed trait objects and not cloneable, so the
//! snapshot holds the data they act on, not the engines: the plant's continuous and discrete
//! state, the controller's state (its estimates, filters and history), the noise generator, the
//! tick and whether it was observed, the commands held over the period, the last row, the
//! feed-forward motion and the summary's sums. The rest of [`ClosedLoop`] is either fixed for
//! the run (layout slots, bounds) or recomputed by every observation before it is read.

use super::{ClosedLoop, LoopError, Summary};
use crate::sampling::Rng;
use crate::simulate::integrator::SimulatorSnapshot;
use crate::simulate::words::{put, put_slice, Words, WordsError};

/// The state of a [`ClosedLoop`] at one point of its run ([`ClosedLoop::snapshot`]).
#[derive(Debug, Clone)]
pub struct LoopSnapshot {
    sim: SimulatorSnapshot,
    controller: Vec<f64>,
    rng: Rng,
    k: usize,
    observed: bool,
    valve: Vec<f64>,
    torque: Vec<f64>,
    values: Vec<f64>,
    measured_rate: Vec<f64>,
    desired: [Vec<f64>; 3],
    given: bool,
    given_path: [[f64; 3]; 3],
    ff_theta: Vec<f64>,
    ff_rate: Vec<f64>,
    summary: Summary,
    sq_tcp: f64,
    sq: Vec<f64>,
    maxes: Vec<f64>,
    saturated: usize,
}

impl ClosedLoop {
    /// The loop's state now (allocates the snapshot; restoring it does not).
    pub fn snapshot(&self) -> LoopSnapshot {
        LoopSnapshot {
            sim: self.sim.snapshot(),
            controller: self.controller_state().to_vec(),
            rng: self.rng.clone(),
            k: self.k,
            observed: self.observed,
            valve: self.valve.clone(),
            torque: self.torque.clone(),
            values: self.values.clone(),
            measured_rate: self.measured_rate.clone(),
            desired: [self.desired.clone(), self.desired_dot.clone(), self.desired_ddot.clone()],
            given: self.given,
            given_path: self.given_path,
            ff_theta: self.ff_theta.clone(),
            ff_rate: self.ff_rate.clone(),
            summary: self.summary.clone(),
            sq_tcp: self.sq_tcp,
            sq: self.sq.clone(),
            maxes: self.maxes.clone(),
            saturated: self.saturated,
        }
    }

    /// The loop's state now, into a snapshot of this run (no allocation: the FMU keeps one to
    /// run a tick again when its inputs change at the same point).
    pub fn save_into(&self, s: &mut LoopSnapshot) {
        self.sim.save_into(&mut s.sim);
        s.controller.clear();
        s.controller.extend_from_slice(self.controller_state());
        s.rng.clone_from(&self.rng);
        (s.k, s.observed, s.sq_tcp, s.saturated) = (self.k, self.observed, self.sq_tcp, self.saturated);
        s.valve.clone_from(&self.valve);
        s.torque.clone_from(&self.torque);
        s.values.clone_from(&self.values);
        s.measured_rate.clone_from(&self.measured_rate);
        s.desired[0].clone_from(&self.desired);
        s.desired[1].clone_from(&self.desired_dot);
        s.desired[2].clone_from(&self.desired_ddot);
        (s.given, s.given_path) = (self.given, self.given_path);
        s.ff_theta.clone_from(&self.ff_theta);
        s.ff_rate.clone_from(&self.ff_rate);
        s.summary.clone_from(&self.summary);
        s.sq.clone_from(&self.sq);
        s.maxes.clone_from(&self.maxes);
    }

    /// Back to the state of `s`, a snapshot of this run (the same model and options): the ticks
    /// that follow are, bit for bit, those that followed the snapshot. Nothing is allocated
    /// (the row's buffer keeps its capacity).
    pub fn restore(&mut self, s: &LoopSnapshot) -> Result<(), LoopError> {
        let lengths = [
            ("valve counts", s.valve.len(), self.valve.len()),
            ("drive counts", s.torque.len(), self.torque.len()),
            ("coordinate counts", s.ff_theta.len(), self.ff_theta.len()),
            ("controller states", s.controller.len(), self.controller_state().len()),
        ];
        if let Some((what, _, _)) = lengths.iter().find(|(_, a, b)| a != b) {
            return Err(LoopError::Snapshot(what));
        }
        self.sim.restore(&s.sim)?;
        if let Some(c) = self.controller.as_mut() {
            c.set_state(&s.controller).map_err(|source| LoopError::Controller { time: 0.0, source })?;
        }
        self.rng.clone_from(&s.rng);
        (self.k, self.observed, self.sq_tcp, self.saturated) = (s.k, s.observed, s.sq_tcp, s.saturated);
        self.valve.copy_from_slice(&s.valve);
        self.torque.copy_from_slice(&s.torque);
        self.values.clear();
        self.values.extend_from_slice(&s.values);
        self.measured_rate.copy_from_slice(&s.measured_rate);
        self.desired.copy_from_slice(&s.desired[0]);
        self.desired_dot.copy_from_slice(&s.desired[1]);
        self.desired_ddot.copy_from_slice(&s.desired[2]);
        (self.given, self.given_path) = (s.given, s.given_path);
        self.ff_theta.copy_from_slice(&s.ff_theta);
        self.ff_rate.copy_from_slice(&s.ff_rate);
        self.summary.clone_from(&s.summary);
        self.sq.copy_from_slice(&s.sq);
        self.maxes.copy_from_slice(&s.maxes);
        Ok(())
    }
}

impl LoopSnapshot {
    /// Appends the snapshot as words ([`crate::simulate::words`]).
    pub fn write(&self, out: &mut Vec<u64>) {
        self.sim.write(out);
        put_slice(out, &self.controller);
        out.extend([self.rng.state(), self.k as u64, u64::from(self.observed)]);
        for v in [&self.valve, &self.torque, &self.values, &self.measured_rate] {
            put_slice(out, v);
        }
        for v in &self.desired {
            put_slice(out, v);
        }
        out.push(u64::from(self.given));
        put_slice(out, self.given_path.as_flattened());
        put_slice(out, &self.ff_theta);
        put_slice(out, &self.ff_rate);
        let s = &self.summary;
        for v in [s.tcp_error_rms_mm, s.tcp_error_max_mm, s.valve_saturated_fraction] {
            put(out, v);
        }
        put_slice(out, &s.coordinate_error_rms);
        put_slice(out, &s.coordinate_error_max);
        out.push(u64::from(s.estimates_within_bounds));
        for v in [s.power_balance_error, s.real_time_factor, s.duration] {
            put(out, v);
        }
        out.push(s.ticks as u64);
        put(out, self.sq_tcp);
        put_slice(out, &self.sq);
        put_slice(out, &self.maxes);
        out.push(self.saturated as u64);
    }

    /// Reads words written by [`LoopSnapshot::write`] into this snapshot (of the same run).
    pub fn read(&mut self, w: &mut Words<'_>) -> Result<(), WordsError> {
        self.sim.read(w)?;
        w.slice(&mut self.controller)?;
        self.rng = Rng::new(w.word()?);
        self.k = w.word()? as usize;
        self.observed = w.flag()?;
        w.slice(&mut self.valve)?;
        w.slice(&mut self.torque)?;
        w.vec(&mut self.values)?;
        w.slice(&mut self.measured_rate)?;
        for v in &mut self.desired {
            w.slice(v)?;
        }
        self.given = w.flag()?;
        w.slice(self.given_path.as_flattened_mut())?;
        w.slice(&mut self.ff_theta)?;
        w.slice(&mut self.ff_rate)?;
        let s = &mut self.summary;
        s.tcp_error_rms_mm = w.number()?;
        s.tcp_error_max_mm = w.number()?;
        s.valve_saturated_fraction = w.number()?;
        w.vec(&mut s.coordinate_error_rms)?;
        w.vec(&mut s.coordinate_error_max)?;
        s.estimates_within_bounds = w.flag()?;
        s.power_balance_error = w.number()?;
        s.real_time_factor = w.number()?;
        s.duration = w.number()?;
        s.ticks = w.word()? as usize;
        self.sq_tcp = w.number()?;
        w.slice(&mut self.sq)?;
        w.slice(&mut self.maxes)?;
        self.saturated = w.word()? as usize;
        Ok(())
    }
}
