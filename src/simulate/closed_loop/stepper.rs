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
    /// The plant's model (`model` unless the plant carries what the controller does not know).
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
    m_theta: Range<usize>,
    m_theta_dot: Range<usize>,
    m_measured: Range<usize>,
    m_pa: Range<usize>,
    m_pb: Range<usize>,
    m_ps: Range<usize>,
    m_pr: Range<usize>,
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
    valve: Vec<f64>,
    torque: Vec<f64>,
    values: Vec<f64>,
    zeros: Vec<f64>,
    measured_theta: Vec<f64>,
    measured_rate: Vec<f64>,
    measured_pressure: Vec<[f64; 2]>,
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
        let plant_model = plant.clone();
        let mut plant = Plant::new(plant, (engines.plant)(plant), options.plant.clone())?;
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
            tcp_engine: (engines.plant)(model),
            ee: model.end_effector.0,
            supply,
            ret,
            measurement: vec![0.0; layout.len(Group::Measurement)],
            reference: vec![0.0; layout.len(Group::Reference)],
            m_theta: r(Group::Measurement, "theta"),
            m_theta_dot: r(Group::Measurement, "theta_dot"),
            m_measured: r(Group::Measurement, "theta_dot_measured"),
            m_pa: r(Group::Measurement, "pressure_a"),
            m_pb: r(Group::Measurement, "pressure_b"),
            m_ps: r(Group::Measurement, "supply_pressure"),
            m_pr: r(Group::Measurement, "return_pressure"),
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
            valve: vec![0.0; nc],
            torque: vec![0.0; nd],
            values: Vec::with_capacity(super::columns(model, options.noise).len()),
            zeros: vec![0.0; n],
            measured_theta: vec![0.0; n],
            measured_rate: vec![f64::NAN; n],
            measured_pressure: vec![[0.0; 2]; nc],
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
                let (pos, vel, acc) = p.at(time);
                self.reference[s0].copy_from_slice(&pos);
                self.reference[s1].copy_from_slice(&vel);
                self.reference[s2].copy_from_slice(&acc);
                self.desired.fill(f64::NAN);
                pos
            }
            None => {
                match &self.motion {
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
        // Measurement (vdc-control.md §1 item 1, §3.6).
        let noise = self.noise;
        let rng = &mut self.rng;
        for (j, m) in self.measured_theta.iter_mut().enumerate() {
            *m = theta[j] + if noise { ENCODER_SIGMA * gaussian(rng) } else { 0.0 };
        }
        let mut noisy = |p: f64| p + if noise { PRESSURE_SIGMA * gaussian(rng) } else { 0.0 };
        for (i, m) in self.measured_pressure.iter_mut().enumerate() {
            *m = [noisy(x[l.pa().start + i]), noisy(x[l.pb().start + i])];
        }
        for (i, m) in self.measured_pressure.iter().enumerate().take(self.m_pa.len()) {
            self.measurement[self.m_pa.start + i] = m[0];
            self.measurement[self.m_pb.start + i] = m[1];
        }
        if !self.m_ps.is_empty() {
            self.measurement[self.m_ps.start] = noisy(self.supply);
            self.measurement[self.m_pr.start] = noisy(self.ret);
        }
        let feedforward = self.feedforward;
        if feedforward {
            self.measurement[self.m_theta.clone()].copy_from_slice(&self.ff_theta);
            self.measurement[self.m_theta_dot.clone()].copy_from_slice(&self.ff_rate);
        } else {
            self.measurement[self.m_theta.clone()].copy_from_slice(&self.measured_theta);
            self.measurement[self.m_theta_dot.clone()].copy_from_slice(theta_dot);
        }
        if !self.m_measured.is_empty() {
            self.measurement[self.m_measured.start] = if noise && !feedforward { 0.0 } else { 1.0 };
        }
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
                values.extend(self.measured_pressure[i]);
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
