//! The closed loop one tick at a time: [`ClosedLoop`], which [`super::run`] steps to the end and
//! the FMU of `vdcgen export fmu` one communication step at a time.

use super::{
    check, controller_spec, estimate_columns, gaussian, interpolate, ControllerKind, Engines, LoopError,
    LoopOptions, Motion, Summary, ENCODER_SIGMA, PRESSURE_SIGMA,
};
use crate::engine::control::ControlEngine;
use crate::engine::Engine;
use crate::reference::{joint_reference, CartesianPath};
use crate::simulate::integrator::Simulator;
use crate::simulate::plant::Plant;
use std::ops::Range;
use vdcgen_codegen::control::layout::{ControlLayout, Group, Mode};
use vdcgen_codegen::model::Model;

mod measurement;
mod snapshot;
pub use measurement::MeasurementSlots;
pub use snapshot::LoopSnapshot;

/// An estimate group's state slots and each estimate's admissible interval: the configured
/// bounds widened by 1e-12 of their magnitude (fixed for the run, so computed once).
type EstimateBounds = (Range<usize>, Vec<(f64, f64)>);

/// A closed-loop run in progress: the plant, the controller and the reference of
/// [`super::run`], stepped by the caller.
///
/// Per tick: [`ClosedLoop::observe`] measures the plant at the tick's time, runs the controller
/// and fills the tick's CSV row ([`ClosedLoop::row`], [`super::columns`] order);
/// [`ClosedLoop::advance`] then integrates the plant over the period under the command just
/// computed. [`ClosedLoop::finish`] gives the summary of the ticks observed.
pub struct ClosedLoop {
    model: Model,
    /// The plant's model (`model` unless the plant carries what the controller does not know),
    /// with the run's runtime parameters written in (its energy balance).
    plant_model: Model,
    motion: Motion,
    noise: bool,
    feedforward: bool,
    path: Option<CartesianPath>,
    controller: Option<Box<dyn ControlEngine>>,
    sim: Simulator,
    tcp_engine: Box<dyn Engine>,
    ee: usize,
    supply: f64,
    ret: f64,
    measurement: Vec<f64>,
    reference: Vec<f64>,
    slots: MeasurementSlots,
    c_valve: Range<usize>,
    c_torque: Range<usize>,
    c_rate: Range<usize>,
    bounds: Vec<EstimateBounds>,
    history: usize,
    started_slot: usize,
    reference_slots: [Range<usize>; 3],
    estimates: Vec<usize>,
    t_s: f64,
    ticks: usize,
    rng: crate::sampling::Rng,
    desired: Vec<f64>,
    desired_dot: Vec<f64>,
    desired_ddot: Vec<f64>,
    /// Whether the reference is the caller's ([`ClosedLoop::set_reference`]) instead of the
    /// motion's: in joint mode `desired*`, in Cartesian mode `given_path`.
    given: bool,
    given_path: [[f64; 3]; 3],
    valve: Vec<f64>,
    torque: Vec<f64>,
    values: Vec<f64>,
    zeros: Vec<f64>,
    measured_theta: Vec<f64>,
    measured_rate: Vec<f64>,
    measured_pa: Vec<f64>,
    measured_pb: Vec<f64>,
    accel: Vec<f64>,
    force: Vec<f64>,
    ff_theta: Vec<f64>,
    ff_rate: Vec<f64>,
    back2: Vec<f64>,
    /// The tick observed next (or now, between `observe` and `advance`).
    k: usize,
    /// Whether tick `k` was observed and not yet advanced over.
    observed: bool,
    summary: Summary,
    sq_tcp: f64,
    sq: Vec<f64>,
    maxes: Vec<f64>,
    saturated: usize,
    start: std::time::Instant,
}

impl ClosedLoop {
    /// The run of `options` on `model`, at time 0 before its first tick: checked ([`check`]),
    /// the controller configured, the plant at rest at home; on [`Engines::COMPILED_IN`].
    pub fn new(model: &Model, options: &LoopOptions) -> Result<ClosedLoop, LoopError> {
        Self::with_engines(model, options, Engines::COMPILED_IN)
    }

    /// [`ClosedLoop::new`] on the given engines. Every engine must be `model`'s (a generated
    /// engine made with its `for_model`, which checks the fingerprint): the loop cannot tell
    /// another model's.
    pub fn with_engines(
        model: &Model,
        options: &LoopOptions,
        engines: Engines,
    ) -> Result<ClosedLoop, LoopError> {
        Self::with_plant(model, model, options, engines)
    }

    /// [`ClosedLoop::with_engines`] with a plant whose model is `plant` (`model` with a
    /// payload, [`Model::with_point_mass`]), the controller, the reference and the TCP on
    /// `model`: what the controller does not know is in `plant` only. `plant` must have
    /// `model`'s coordinates and cylinders; its engine is `engines.plant(plant)`.
    pub fn with_plant(
        model: &Model,
        plant: &Model,
        options: &LoopOptions,
        engines: Engines,
    ) -> Result<ClosedLoop, LoopError> {
        let start = std::time::Instant::now();
        let ticks = check(model, options)?;
        let (n, nc, nd) = (model.coordinates.len(), model.cylinders.len(), model.drives.len());
        let mode = match options.motion {
            Motion::Joint | Motion::Samples(_) => Mode::Joint,
            Motion::Cartesian => Mode::Cartesian,
        };
        if let Motion::Samples(m) = &options.motion {
            if m.time.is_empty()
                || m.theta.iter().chain(&m.theta_dot).chain(&m.theta_ddot).any(|r| r.len() != n)
            {
                return Err(LoopError::BadSamples(n));
            }
        }
        let path = match options.motion {
            Motion::Cartesian => Some(
                CartesianPath::of_model(model)?
                    .ok_or_else(|| LoopError::NoCartesianMotion(model.name.clone()))?,
            ),
            Motion::Joint | Motion::Samples(_) => None,
        };
        let layout = ControlLayout::new(model, mode);
        if options.controller != ControllerKind::None && layout.hydraulic != nc {
            return Err(LoopError::NoHydraulicControl(model.name.clone()));
        }
        let spec = controller_spec(model, options);
        let controller: Option<Box<dyn ControlEngine>> = match options.controller {
            ControllerKind::None => None,
            _ => {
                let mut c = (engines.controller)(model, mode);
                let time = 0.0;
                c.set_config(&layout.config_values_of(&spec))
                    .map_err(|source| LoopError::Controller { time, source })?;
                Some(c)
            }
        };
        if plant.coordinates.len() != n || plant.cylinders.len() != nc || plant.drives.len() != nd {
            return Err(LoopError::PlantMismatch(plant.name.clone()));
        }
        // The plant's engines carry the run's runtime parameters (the controller keeps the
        // model's own estimates); the energy balance reads the same bodies.
        let (mut plant_engine, mut tcp_engine) = ((engines.plant)(plant), (engines.plant)(model));
        let mut plant_model = plant.clone();
        if let Some(p) = &options.plant_parameters {
            let expected = vdcgen_codegen::model::PARAMETERS_PER_BODY * plant.runtime_bodies.len();
            let bad = |why: String| LoopError::PlantParameters { got: p.len(), expected, why };
            if let Some(k) = p.iter().position(|v| !v.is_finite()) {
                return Err(bad(format!("value {k} is {}", p[k])));
            }
            plant_engine.set_parameters(p).map_err(|e| bad(e.to_string()))?;
            // The TCP's engine is the controller's model's: only its positions are read, which
            // no inertial parameter changes; it takes them where it has the same bodies.
            if plant.runtime_bodies == model.runtime_bodies {
                tcp_engine.set_parameters(p).map_err(|e| bad(e.to_string()))?;
            }
            if let Some(m) = plant.with_parameters(p) {
                plant_model = m;
            }
        }
        let mut plant = Plant::new(plant, plant_engine, options.plant.clone())?;
        let home = model.home();
        let (pa, pb) = plant.rest_pressures(&home)?;
        let x0 = plant.initial_state(&home, &pa, &pb)?;
        let sim = Simulator::new(plant, x0, options.plant_step)?;
        let (supply, ret) = sim.plant().supply_return();
        let r = |g, name: &str| layout.range(g, name);
        let config = layout.config_values_of(&spec);
        let bounds = ["body", "hydraulic", "valve", "friction"]
            .iter()
            .map(|p| {
                let (lo, hi) =
                    (r(Group::Config, &format!("{p}_lower")), r(Group::Config, &format!("{p}_upper")));
                let limits = config[lo]
                    .iter()
                    .zip(&config[hi])
                    .map(|(&a, &b)| {
                        let slack = 1e-12 * a.abs().max(b.abs());
                        (a.min(b) - slack, a.max(b) + slack)
                    })
                    .collect();
                (r(Group::State, &format!("{p}_estimate")), limits)
            })
            .collect();
        // The reference's slots, looked up once (by name they cost a search per tick).
        let reference_slots = match mode {
            Mode::Cartesian => ["position", "velocity", "acceleration"],
            Mode::Joint => ["theta", "theta_dot", "theta_ddot"],
        }
        .map(|name| r(Group::Reference, name));
        let estimates = estimate_columns(model)
            .iter()
            .map(|(_, part, i)| r(Group::State, &format!("{part}_estimate")).start + i)
            .collect();
        Ok(ClosedLoop {
            motion: options.motion.clone(),
            noise: options.noise,
            feedforward: options.controller == ControllerKind::Feedforward,
            path,
            controller,
            sim,
            tcp_engine,
            ee: model.end_effector.0,
            supply,
            ret,
            measurement: vec![0.0; layout.len(Group::Measurement)],
            slots: MeasurementSlots::new(&layout),
            reference: vec![0.0; layout.len(Group::Reference)],
            c_valve: r(Group::Command, "valve"),
            c_torque: r(Group::Command, "drive_torque"),
            c_rate: r(Group::Command, "theta_dot"),
            bounds,
            history: r(Group::State, "theta_history").start,
            started_slot: r(Group::State, "started").start,
            reference_slots,
            estimates,
            t_s: model.controller.sample_time,
            ticks,
            rng: crate::sampling::Rng::new(options.seed),
            desired: vec![0.0; n],
            desired_dot: vec![0.0; n],
            desired_ddot: vec![0.0; n],
            given: false,
            given_path: [[0.0; 3]; 3],
            valve: vec![0.0; nc],
            torque: vec![0.0; nd],
            values: Vec::with_capacity(super::columns(model, options.noise).len()),
            zeros: vec![0.0; n],
            measured_theta: vec![0.0; n],
            measured_rate: vec![f64::NAN; n],
            measured_pa: vec![0.0; nc],
            measured_pb: vec![0.0; nc],
            accel: vec![0.0; n],
            force: vec![0.0; nc],
            // The feed-forward controller's own motion (Cartesian mode): θ and θ̇ integrated
            // from its required rates.
            ff_theta: home,
            ff_rate: vec![0.0; n],
            back2: vec![0.0; n],
            k: 0,
            observed: false,
            summary: Summary { estimates_within_bounds: true, ..Summary::default() },
            sq_tcp: 0.0,
            sq: vec![0.0; n],
            maxes: vec![0.0; n],
            saturated: 0,
            start,
            model: model.clone(),
            plant_model,
        })
    }

    /// The ticks of the run's duration ([`LoopOptions::duration`] over the sample time).
    pub fn ticks(&self) -> usize {
        self.ticks
    }

    /// The tick observed next (or now, after [`ClosedLoop::observe`]): its time is `k T`.
    pub fn tick_index(&self) -> usize {
        self.k
    }

    /// The plant's simulator (its state and plant).
    pub fn simulator(&self) -> &Simulator {
        &self.sim
    }

    /// The last observed tick's CSV row ([`super::columns`] order; empty before the first).
    pub fn row(&self) -> &[f64] {
        &self.values
    }

    /// The controller's state after the last observed tick (empty without a controller).
    pub fn controller_state(&self) -> &[f64] {
        self.controller.as_ref().map_or(&[][..], |c| c.state())
    }

    /// Whether the current tick was observed (and not yet advanced over).
    pub fn observed(&self) -> bool {
        self.observed
    }

    /// Replaces the motion's reference by `reference` from the next observation on: the desired
    /// position, velocity and acceleration, each n values (joint mode: θ_d, θ̇_d, θ̈_d) or 3
    /// (Cartesian mode: the end effector's in world axes). Held until the next call; the
    /// tick already observed keeps its reference. Nothing is allocated.
    pub fn set_reference(&mut self, reference: [&[f64]; 3]) -> Result<(), LoopError> {
        let want = if self.path.is_some() { 3 } else { self.desired.len() };
        if let Some(r) = reference.iter().find(|r| r.len() != want) {
            return Err(LoopError::BadReference { got: r.len(), expected: want });
        }
        if let Some(v) = reference.iter().flat_map(|r| r.iter()).find(|v| !v.is_finite()) {
            return Err(LoopError::NonFiniteReference(*v));
        }
        if self.path.is_some() {
            for (g, r) in self.given_path.iter_mut().zip(reference) {
                g.copy_from_slice(r);
            }
        } else {
            self.desired.copy_from_slice(reference[0]);
            self.desired_dot.copy_from_slice(reference[1]);
            self.desired_ddot.copy_from_slice(reference[2]);
        }
        self.given = true;
        Ok(())
    }

    /// Observes tick `k` at time `k T`: measures the plant, evaluates the reference, runs the
    /// controller (its command is held over the next period) and fills the tick's row and the
    /// summary's sums. Observing a tick twice is a no-op: the controller runs once per tick.
    pub fn observe(&mut self) -> Result<(), LoopError> {
        if self.observed {
            return Ok(());
        }
        let (n, nc, nd) = (self.desired.len(), self.valve.len(), self.torque.len());
        let time = self.k as f64 * self.t_s;
        {
            let o = self.sim.observe()?;
            self.accel.copy_from_slice(&o.theta_ddot);
            self.force.copy_from_slice(&o.force);
        }
        let l = self.sim.plant().layout();
        let x = self.sim.state();
        let (theta, theta_dot) = (&x[l.theta()], &x[l.theta_dot()]);
        let [s0, s1, s2] = self.reference_slots.clone();
        // Reference.
        let tcp_desired = match &self.path {
            Some(p) => {
                let (pos, vel, acc) = match self.given {
                    true => (self.given_path[0], self.given_path[1], self.given_path[2]),
                    false => p.at(time),
                };
                self.reference[s0].copy_from_slice(&pos);
                self.reference[s1].copy_from_slice(&vel);
                self.reference[s2].copy_from_slice(&acc);
                self.desired.fill(f64::NAN);
                pos
            }
            None => {
                match &self.motion {
                    // The caller's reference is in `desired*` already.
                    _ if self.given => {}
                    Motion::Samples(m) => {
                        interpolate(m, time, &mut self.desired, &mut self.desired_dot, &mut self.desired_ddot)
                    }
                    _ => joint_reference(
                        &self.model,
                        time,
                        &mut self.desired,
                        &mut self.desired_dot,
                        &mut self.desired_ddot,
                    )?,
                }
                self.reference[s0].copy_from_slice(&self.desired);
                self.reference[s1].copy_from_slice(&self.desired_dot);
                self.reference[s2].copy_from_slice(&self.desired_ddot);
                self.ff_theta.copy_from_slice(&self.desired);
                self.ff_rate.copy_from_slice(&self.desired_dot);
                self.tcp_engine
                    .evaluate(&self.desired, &self.zeros, &self.zeros, &[0.0; 6])
                    .map_err(|source| LoopError::Desired { time, source })?;
                self.tcp_engine.position(self.ee)
            }
        };
        // Measurement (vdc-control.md §1 item 1, §3.6): the draws in the published order,
        // encoders, then each cylinder's two chambers, then supply and return.
        let noise = self.noise;
        let rng = &mut self.rng;
        for (j, m) in self.measured_theta.iter_mut().enumerate() {
            *m = theta[j] + if noise { ENCODER_SIGMA * gaussian(rng) } else { 0.0 };
        }
        let mut noisy = |p: f64| p + if noise { PRESSURE_SIGMA * gaussian(rng) } else { 0.0 };
        for (i, (a, b)) in self.measured_pa.iter_mut().zip(&mut self.measured_pb).enumerate() {
            (*a, *b) = (noisy(x[l.pa().start + i]), noisy(x[l.pb().start + i]));
        }
        let supply_return = if self.slots.has_supply() {
            (noisy(self.supply), noisy(self.ret))
        } else {
            (self.supply, self.ret)
        };
        let feedforward = self.feedforward;
        let (measured, rate) = match feedforward {
            true => (&self.ff_theta, &self.ff_rate[..]),
            false => (&self.measured_theta, theta_dot),
        };
        self.slots.write(
            &mut self.measurement,
            measured,
            rate,
            &self.measured_pa,
            &self.measured_pb,
            supply_return,
            // θ̇ is exact unless the noisy θ is differenced (the feed-forward controller gets its own).
            !noise || feedforward,
        );
        // Controller.
        let (history, t_s) = (self.history, self.t_s);
        let state = if let Some(c) = self.controller.as_mut() {
            let started = c.state()[self.started_slot] > 0.0;
            for (j, b) in self.back2.iter_mut().enumerate() {
                *b = c.state()[history + 2 * j + 1];
            }
            let command = c
                .step(&self.measurement, &self.reference)
                .map_err(|source| LoopError::Controller { time, source })?;
            self.valve.copy_from_slice(&command[self.c_valve.clone()]);
            self.torque.copy_from_slice(&command[self.c_torque.clone()]);
            if self.path.is_some() && feedforward {
                // Forward Euler of the feed-forward motion: θ[k+1] = θ[k] + T θ̇_r[k].
                self.ff_rate.copy_from_slice(&command[self.c_rate.clone()]);
                for (t, v) in self.ff_theta.iter_mut().zip(&self.ff_rate) {
                    *t += t_s * v;
                }
            }
            let state = c.state();
            if noise && !feedforward {
                // θ̇ as the controller got it (§2.1): its filtered θ, two samples apart.
                for (j, m) in self.measured_rate.iter_mut().enumerate() {
                    let y = state[history + 2 * j];
                    *m = if started { (y - self.back2[j]) / (2.0 * t_s) } else { 0.0 };
                }
            }
            for (e, limits) in &self.bounds {
                for (v, &(lo, hi)) in state[e.clone()].iter().zip(limits) {
                    if *v < lo || *v > hi {
                        self.summary.estimates_within_bounds = false;
                    }
                }
            }
            state
        } else {
            &[][..]
        };
        self.saturated += self.valve.iter().filter(|u| u.abs() >= 1.0).count();
        if nd > 0 {
            // θ̈ with the torques just commanded (the row's `torque_*`); the cylinders' forces
            // depend on the state only.
            self.accel.copy_from_slice(&self.sim.observe_with_torques(&self.torque)?.theta_ddot);
        }
        let x = self.sim.state();
        let (theta, theta_dot) = (&x[l.theta()], &x[l.theta_dot()]);
        // The row.
        self.tcp_engine
            .evaluate(theta, theta_dot, &self.zeros, &[0.0; 6])
            .map_err(|source| LoopError::Engine { time, source })?;
        let tcp = self.tcp_engine.position(self.ee);
        let values = &mut self.values;
        values.clear();
        values.push(time);
        for j in 0..n {
            values.extend([theta[j], theta_dot[j], self.accel[j]]);
            if noise {
                values.extend([self.measured_theta[j], self.measured_rate[j]]);
            }
            values.push(self.desired[j]);
        }
        for i in 0..nc {
            values.extend([self.force[i], x[l.pa().start + i], x[l.pb().start + i]]);
            if noise {
                values.extend([self.measured_pa[i], self.measured_pb[i]]);
            }
            values.extend([self.valve[i], x[l.spool().start + i]]);
        }
        values.extend(&self.torque);
        values.extend(tcp);
        values.extend(tcp_desired);
        values.extend(self.estimates.iter().map(|&e| state.get(e).copied().unwrap_or(f64::NAN)));
        // Errors.
        let d2: f64 = tcp.iter().zip(&tcp_desired).map(|(a, b)| (a - b) * (a - b)).sum();
        self.sq_tcp += d2;
        self.summary.tcp_error_max_mm = self.summary.tcp_error_max_mm.max(d2.sqrt() * 1e3);
        for (j, t) in theta.iter().enumerate() {
            let e = t - self.desired[j];
            self.sq[j] += e * e;
            self.maxes[j] = self.maxes[j].max(e.abs());
        }
        self.observed = true;
        Ok(())
    }

    /// Integrates the plant over tick `k`'s period under its command (observing the tick first
    /// if it was not), and moves on to tick `k + 1`.
    pub fn advance(&mut self) -> Result<(), LoopError> {
        self.observe()?;
        self.sim.tick(&self.valve, &self.torque)?;
        self.k += 1;
        self.summary.ticks = self.k;
        self.observed = false;
        Ok(())
    }

    /// The summary of the ticks advanced over.
    pub fn finish(mut self) -> Result<Summary, LoopError> {
        let n = self.sq.len();
        let s = &mut self.summary;
        let count = s.ticks.max(1) as f64;
        s.duration = s.ticks as f64 * self.t_s;
        s.tcp_error_rms_mm = (self.sq_tcp / count).sqrt() * 1e3;
        s.coordinate_error_rms = self.sq.iter().map(|v| (v / count).sqrt()).collect();
        s.coordinate_error_max = if self.path.is_some() { vec![f64::NAN; n] } else { self.maxes.clone() };
        s.valve_saturated_fraction = self.saturated as f64 / (count * self.valve.len().max(1) as f64);
        s.power_balance_error = self.sim.balance(&self.plant_model)?.relative_error();
        s.real_time_factor = s.duration / self.start.elapsed().as_secs_f64();
        Ok(self.summary)
    }
}
