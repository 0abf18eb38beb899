//! Fixed-step RK4 of the plant between controller ticks, and the energy bookkeeping.
//!
//! A controller tick sets the valve commands ([`Plant::command`]); the period that follows is
//! integrated in `T/h` classical Runge–Kutta steps of the plant step `h` (which must divide the
//! sample time T), the pressures clamped after each step (vdc-control.md §3.3); then the
//! friction states take their forward-Euler step (§3.4). Within a period every input is smooth
//! (the held command is linear in time), so the steps keep RK4's fourth order wherever no
//! pressure limit, friction switch or end stop acts.
//!
//! The energy integrals ([`Work`]) ride along in the state; [`Simulator::balance`] compares
//! them with the closed-form energies of the mechanism (kinetic `½ θ̇ᵀ M θ̇`, potential from the
//! bodies' centres of mass) and of the compressed oil.

use super::plant::{Outputs, Plant, PlantError, PlantSnapshot, Work, WORK_COUNT};
use super::words::{put, put_slice, Words, WordsError};
use crate::engine::{Engine, EngineError};
use vdcgen_codegen::model::Model;

/// Most plant steps per controller tick: 10 000 (a plant step of 0.1 µs at T = 1 ms). Finer
/// steps buy no accuracy (RK4's error at T/10 is already below the pressures' rounding) and
/// would make a second of simulation take hours.
pub const MAX_SUBSTEPS: usize = 10_000;

/// The plant steps per controller tick of sample time `t` (s) at plant step `step` (s): `step`
/// must divide `t`, at most [`MAX_SUBSTEPS`] times.
pub fn substeps(t: f64, step: f64) -> Result<usize, PlantError> {
    let n = (t / step).round();
    if !(step > 0.0 && n >= 1.0 && (n * step - t).abs() <= 1e-9 * t) {
        return Err(PlantError::Invalid {
            what: "plant step",
            value: step,
            why: "it must divide the controller's sample time (e.g. 1e-3, 5e-4, 2.5e-4 s at T = 1 ms)",
        });
    }
    if n > MAX_SUBSTEPS as f64 {
        return Err(PlantError::Invalid {
            what: "plant step",
            value: step,
            why:
                "it is below a 10 000th of the controller's sample time (at most 10 000 plant steps per tick)",
        });
    }
    Ok(n as usize)
}

/// The RK4 simulator of a [`Plant`].
#[derive(Debug)]
pub struct Simulator {
    plant: Plant,
    x: Vec<f64>,
    x0: Vec<f64>,
    k: [Vec<f64>; 4],
    tmp: Vec<f64>,
    xdot: Vec<f64>,
    /// The stroke rates of the last RK4 step's first stage (at the step's start).
    k1_stroke_rate: Vec<f64>,
    substeps: usize,
    step: f64,
    time: f64,
}

impl Simulator {
    /// A simulator of `plant` from the continuous state `x0` ([`Plant::initial_state`]) at
    /// time 0, with plant step `step` (s), which must divide the sample time.
    pub fn new(plant: Plant, x0: Vec<f64>, step: f64) -> Result<Simulator, PlantError> {
        let t = plant.options().sample_time;
        let n = substeps(t, step)? as f64;
        let l = plant.layout();
        if x0.len() != l.len() {
            return Err(PlantError::Length { what: "initial state", got: x0.len(), expected: l.len() });
        }
        let len = l.len();
        Ok(Simulator {
            k: [vec![0.0; len], vec![0.0; len], vec![0.0; len], vec![0.0; len]],
            tmp: vec![0.0; len],
            xdot: vec![0.0; l.cylinders],
            k1_stroke_rate: vec![0.0; l.cylinders],
            substeps: n as usize,
            step: t / n,
            x: x0.clone(),
            x0,
            plant,
            time: 0.0,
        })
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The continuous state now.
    pub fn state(&self) -> &[f64] {
        &self.x
    }

    /// The initial continuous state.
    pub fn initial(&self) -> &[f64] {
        &self.x0
    }

    /// The plant.
    pub fn plant(&self) -> &Plant {
        &self.plant
    }

    /// The plant, mutably (e.g. its engine).
    pub fn plant_mut(&mut self) -> &mut Plant {
        &mut self.plant
    }

    /// The plant step actually used (T divided by the number of steps per period), s.
    pub fn step_size(&self) -> f64 {
        self.step
    }

    /// One controller period: command the valves (one per cylinder, [−1, 1]) and the drives,
    /// integrate `T/h` RK4 steps, advance the friction states.
    pub fn tick(&mut self, valve: &[f64], torques: &[f64]) -> Result<(), PlantError> {
        self.plant.command(valve, torques)?;
        for s in 0..self.substeps {
            let tau = s as f64 * self.step;
            self.rk4(tau).map_err(|source| PlantError::Domain { time: self.time + tau, source })?;
            if s == 0 {
                // The stroke rates at the period's start: the first stage's, evaluated there
                // ([`Plant::stroke_rates`] computes the same products, so the same bits).
                self.xdot.copy_from_slice(&self.k1_stroke_rate);
            }
        }
        self.plant.advance_friction(&self.xdot);
        self.time += self.plant.options().sample_time;
        Ok(())
    }

    /// One classical RK4 step of length `h` from `tau` into the period.
    fn rk4(&mut self, tau: f64) -> Result<(), EngineError> {
        let h = self.step;
        let [k1, k2, k3, k4] = &mut self.k;
        self.plant.rates(tau, &self.x, k1)?;
        self.k1_stroke_rate.copy_from_slice(&self.plant.outputs().stroke_rate);
        for ((t, &x), &k) in self.tmp.iter_mut().zip(&self.x).zip(k1.iter()) {
            *t = x + 0.5 * h * k;
        }
        self.plant.rates(tau + 0.5 * h, &self.tmp, k2)?;
        for ((t, &x), &k) in self.tmp.iter_mut().zip(&self.x).zip(k2.iter()) {
            *t = x + 0.5 * h * k;
        }
        self.plant.rates(tau + 0.5 * h, &self.tmp, k3)?;
        for ((t, &x), &k) in self.tmp.iter_mut().zip(&self.x).zip(k3.iter()) {
            *t = x + h * k;
        }
        self.plant.rates(tau + h, &self.tmp, k4)?;
        for (i, x) in self.x.iter_mut().enumerate() {
            *x += h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        }
        self.plant.project(&mut self.x);
        Ok(())
    }

    /// Evaluates the plant at the current state (end of the last period, its command still
    /// held) and returns its outputs: forces, flows, θ̈, …
    pub fn observe(&mut self) -> Result<&Outputs, PlantError> {
        let t = self.plant.options().sample_time;
        self.plant
            .rates(t, &self.x, &mut self.tmp)
            .map_err(|source| PlantError::Domain { time: self.time, source })?;
        Ok(self.plant.outputs())
    }

    /// [`Simulator::observe`] with the drive torques `torques` held from now on (the ones the
    /// next [`Simulator::tick`] will command): θ̈ just after a tick that changes the torques.
    pub fn observe_with_torques(&mut self, torques: &[f64]) -> Result<&Outputs, PlantError> {
        self.plant.hold_torques(torques)?;
        self.observe()
    }

    /// The energy budget since the start ([`Balance`]).
    pub fn balance(&mut self, model: &Model) -> Result<Balance, PlantError> {
        let l = self.plant.layout();
        let domain = |source| PlantError::Domain { time: 0.0, source };
        let (k0, u0) =
            mechanical_energy(self.plant.engine_mut(), model, &self.x0[l.theta()], &self.x0[l.theta_dot()])
                .map_err(domain)?;
        let (k1, u1) =
            mechanical_energy(self.plant.engine_mut(), model, &self.x[l.theta()], &self.x[l.theta_dot()])
                .map_err(domain)?;
        let w = |k: Work| self.x[l.work(k)] - self.x0[l.work(k)];
        let mut work = [0.0; WORK_COUNT];
        for (i, v) in work.iter_mut().enumerate() {
            *v = self.x[l.work(Work::HydraulicIn) + i] - self.x0[l.work(Work::HydraulicIn) + i];
        }
        let compression = self.plant.compression_energy(&self.x, &self.x0);
        let beta = self.plant.bulk_modulus();
        Ok(Balance {
            work,
            kinetic: k1 - k0,
            potential: u1 - u0,
            compression,
            mechanical_residual: (k1 - k0) + (u1 - u0) - (w(Work::Delivered) - w(Work::Damping)),
            chamber_residual: compression + w(Work::Piston) + beta * w(Work::Volume) + w(Work::Limit),
            supply_residual: w(Work::HydraulicIn)
                - w(Work::Valve)
                - w(Work::Leakage)
                - w(Work::Compression)
                - w(Work::Piston),
        })
    }
}

/// A simulator's state as data ([`Simulator::snapshot`]): the continuous state, the initial
/// one (the energy balance's reference), the time and the plant's discrete state.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulatorSnapshot {
    x: Vec<f64>,
    x0: Vec<f64>,
    time: f64,
    plant: PlantSnapshot,
}

impl Simulator {
    /// The state now (allocates the snapshot).
    pub fn snapshot(&self) -> SimulatorSnapshot {
        SimulatorSnapshot {
            x: self.x.clone(),
            x0: self.x0.clone(),
            time: self.time,
            plant: self.plant.snapshot(),
        }
    }

    /// The state now, into a snapshot of this simulator (no allocation).
    pub fn save_into(&self, s: &mut SimulatorSnapshot) {
        s.x.clone_from(&self.x);
        s.x0.clone_from(&self.x0);
        s.time = self.time;
        self.plant.save_into(&mut s.plant);
    }

    /// Back to the state of `s` (a snapshot of a simulator of the same model and step): the
    /// steps that follow are, bit for bit, those that followed the snapshot. Nothing is
    /// allocated.
    pub fn restore(&mut self, s: &SimulatorSnapshot) -> Result<(), PlantError> {
        if s.x.len() != self.x.len() || s.x0.len() != self.x0.len() {
            return Err(PlantError::Length {
                what: "snapshot's state",
                got: s.x.len(),
                expected: self.x.len(),
            });
        }
        self.plant.restore(&s.plant)?;
        self.x.copy_from_slice(&s.x);
        self.x0.copy_from_slice(&s.x0);
        self.time = s.time;
        Ok(())
    }
}

impl SimulatorSnapshot {
    /// Appends the snapshot as words ([`crate::simulate::words`]).
    pub fn write(&self, out: &mut Vec<u64>) {
        put_slice(out, &self.x);
        put_slice(out, &self.x0);
        put(out, self.time);
        self.plant.write(out);
    }

    /// Reads words written by [`SimulatorSnapshot::write`] into this snapshot (of the same
    /// simulator).
    pub fn read(&mut self, w: &mut Words<'_>) -> Result<(), WordsError> {
        w.slice(&mut self.x)?;
        w.slice(&mut self.x0)?;
        self.time = w.number()?;
        self.plant.read(w)
    }
}

/// The energy budget of a run, J (each a change since the start).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Balance {
    /// The [`Work`] integrals, indexed by `Work as usize`.
    pub work: [f64; WORK_COUNT],
    /// Change of the mechanism's kinetic energy `½ θ̇ᵀ M θ̇`.
    pub kinetic: f64,
    /// Change of its potential energy `−Σ m g·r_com`.
    pub potential: f64,
    /// Change of the compressed oil's energy ([`Plant::compression_energy`]).
    pub compression: f64,
    /// `ΔT + ΔU − (W_delivered − W_damping)`: the mechanism's balance, closed-form energies
    /// against the integrated power `F ẋ` (zero to the integrator's order).
    pub mechanical_residual: f64,
    /// `ΔE_oil + W_piston + β ∫Σ(Qa + Qb) + W_limit`: the chambers' balance, closed form
    /// against the integrals (zero to the integrator's order).
    pub chamber_residual: f64,
    /// `W_in − W_valve − W_leakage − W_compression − W_piston`: the supply side, every term an
    /// integral (zero to rounding: the bookkeeping's own consistency).
    pub supply_residual: f64,
}

impl Balance {
    /// One of the [`Work`] integrals.
    pub fn get(&self, w: Work) -> f64 {
        self.work[w as usize]
    }

    /// The relative power-balance error of the run: the three residuals' magnitudes over the
    /// sum of the magnitudes of every term they contain.
    pub fn relative_error(&self) -> f64 {
        let scale = self.work.iter().take(Work::Volume as usize).map(|v| v.abs()).sum::<f64>()
            + self.kinetic.abs()
            + self.potential.abs()
            + self.compression.abs();
        let r = self.mechanical_residual.abs() + self.chamber_residual.abs() + self.supply_residual.abs();
        if scale > 0.0 {
            r / scale
        } else {
            r
        }
    }
}

/// The mechanism's kinetic energy `½ θ̇ᵀ M(θ) θ̇` (the engine's mass matrix) and potential
/// energy `−Σ m g·r_com` (every body's centre of mass in the world, from the engine's frame
/// positions and rotations; `g` the model's physical gravity), J.
pub fn mechanical_energy(
    engine: &mut dyn Engine,
    model: &Model,
    theta: &[f64],
    theta_dot: &[f64],
) -> Result<(f64, f64), EngineError> {
    let n = theta.len();
    let zeros = vec![0.0; n];
    engine.evaluate_derivatives(theta, theta_dot, &zeros, &[0.0; 6])?;
    let m = engine.mass_matrix();
    let mut kinetic = 0.0;
    for r in 0..n {
        for c in 0..n {
            kinetic += 0.5 * theta_dot[r] * m[r * n + c] * theta_dot[c];
        }
    }
    engine.evaluate(theta, theta_dot, &zeros, &[0.0; 6])?;
    let mut potential = 0.0;
    for b in &model.bodies {
        let (p, r) = (engine.position(b.frame.0), engine.rotation(b.frame.0));
        for (i, g) in model.gravity.iter().enumerate() {
            let world = p[i] + r[i][0] * b.com[0] + r[i][1] * b.com[1] + r[i][2] * b.com[2];
            potential -= b.mass * g * world;
        }
    }
    Ok((kinetic, potential))
}
