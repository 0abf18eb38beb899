//! The hydraulic manipulator as a plant (vdc-control.md §3): the mechanism's
//! forward dynamics driven by cylinders whose chamber pressures follow the continuity
//! equations, fed by valves with second-order spools, with the published friction and stroke end
//! stops.
//!
//! The plant is the model file: every number comes from it (geometry, inertia, `hydraulics:`,
//! each cylinder's hoses, valve, leakage and friction). The valve, chamber and friction physics
//! are `vdcgen_codegen::hydraulics`, the same functions the controller uses; the mechanism is an
//! [`Engine`]'s forward dynamics (the generated one for speed).
//!
//! Continuous state (what the integrator steps, [`Layout`]): θ, θ̇ per coordinate; pa, pb, the
//! spool position u_v and its rate per cylinder; and the energy integrals of [`Work`]. Discrete
//! state, changed only at controller ticks ([`Plant::command`], [`Plant::advance_friction`]): the held valve command (after the
//! saturation and rate limit of vdc-control.md §3.1) and the friction states z, w (forward Euler
//! at the controller step, as published, §3.4).
//!
//! Nothing allocates per step: every buffer is sized in [`Plant::new`].

mod cylinder;
mod error;
mod layout;
mod options;
mod snapshot;

use cylinder::{CylinderData, StrokeMap};
pub use error::PlantError;
pub use layout::{Layout, Work, WORK_COUNT};
pub use options::{EndStops, Hold, PlantOptions, PressureLimit};
pub use snapshot::PlantSnapshot;

use crate::engine::{Engine, EngineError};
use nalgebra::DMatrix;
use vdcgen_codegen::hydraulics::{
    self, chamber_rates, clamp_pressure, dot, friction_regressor, friction_update, orifice_flows,
    piston_force, Chambers, FrictionConstants, Oil, Pressures,
};
use vdcgen_codegen::model::Model;
use vdcgen_codegen::vdc::derivatives::cholesky_solve;

/// What the plant computed at the last evaluated state (per cylinder unless noted).
#[derive(Debug, Clone, Default)]
pub struct Outputs {
    /// Strokes x, m.
    pub stroke: Vec<f64>,
    /// Stroke rates ẋ, m/s.
    pub stroke_rate: Vec<f64>,
    /// Piston forces `f_p = Aa pa − Ab pb`, N.
    pub piston: Vec<f64>,
    /// Friction forces f_f, N.
    pub friction: Vec<f64>,
    /// End-stop forces, N.
    pub end_stop: Vec<f64>,
    /// The forces the cylinders put on the mechanism, `F = f_p − f_f + f_stop`, N.
    pub force: Vec<f64>,
    /// Orifice flows `[Qa, Qb]` into the chambers, m³/s.
    pub flow: Vec<[f64; 2]>,
    /// The held valve command the spool follows.
    pub held: Vec<f64>,
    /// θ̈ per coordinate.
    pub theta_ddot: Vec<f64>,
    /// The joint damping's generalized force per coordinate, `Q_j = −Σ c q̇ ∂q̇/∂θ̇_j` over
    /// every damped joint, N·m or N ([`Plant::damping_force`]).
    pub damping: Vec<f64>,
}

/// The plant: the model's data, the options, the engine and the scratch buffers.
pub struct Plant {
    layout: Layout,
    cylinders: Vec<CylinderData>,
    supply: f64,
    ret: f64,
    omega: f64,
    zeta: f64,
    options: PlantOptions,
    engine: Box<dyn Engine>,
    /// The mass-matrix path (frozen coordinates, or damping without a cylinder to carry it)
    /// instead of `forward_dynamics`.
    full: bool,
    /// Any joint damping at all.
    damped: bool,
    /// Per coordinate the cylinder whose force carries its damping on the fast path.
    damping_cylinder: Vec<Option<usize>>,
    /// `dx/dθ` per cylinder at the last evaluated state.
    jacobian: Vec<f64>,
    free: Vec<usize>,
    zeros: Vec<f64>,
    factor: DMatrix<f64>,
    rhs: Vec<f64>,
    actuators: Vec<f64>,
    drives: usize,
    /// Per drive its coordinate and the sign of `q = offset + sign θ`.
    drive_map: Vec<(usize, f64)>,
    /// Discrete state: held command samples `[previous, current]` per cylinder.
    command: Vec<[f64; 2]>,
    /// Drive torques commanded, N·m.
    torque: Vec<f64>,
    /// Friction states `[z, w]` per cylinder.
    friction_state: Vec<[f64; 2]>,
    outputs: Outputs,
    /// The bits of the last successful `forward_dynamics` call's θ, θ̇ and actuator forces
    /// (empty: none yet), whose θ̈ is in [`Outputs::theta_ddot`]. A tick's first RK4 stage
    /// evaluates the state the tick's observation just did, and its forces (pressures, spool,
    /// friction states) do not depend on the new command: the same inputs, so the same θ̈ to
    /// the bit, without a second forward dynamics (one of five per tick).
    dynamics_key: Vec<u64>,
}

impl std::fmt::Debug for Plant {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Plant").field("layout", &self.layout).field("engine", &self.engine.name()).finish()
    }
}

impl Plant {
    /// A plant for `model` evaluated by `engine` (which must be the model's).
    pub fn new(model: &Model, engine: Box<dyn Engine>, options: PlantOptions) -> Result<Plant, PlantError> {
        let h = model.hydraulics.ok_or_else(|| PlantError::NoHydraulics(model.name.clone()))?;
        let (n, nc) = (model.coordinates.len(), model.cylinders.len());
        for (what, len) in [("damping", options.damping.len()), ("frozen", options.frozen.len())] {
            if len != 0 && len != n {
                return Err(PlantError::Length { what, got: len, expected: n });
            }
        }
        if !options.passive_damping.is_empty() && options.passive_damping.len() != nc {
            return Err(PlantError::Length {
                what: "passive damping",
                got: options.passive_damping.len(),
                expected: nc,
            });
        }
        for &c in options.damping.iter().chain(options.passive_damping.iter().flatten()) {
            if !(c >= 0.0 && c.is_finite()) {
                return Err(PlantError::Invalid {
                    what: "joint damping",
                    value: c,
                    why: "it must be non-negative and finite",
                });
            }
        }
        let positive = |what, value: f64| {
            if value > 0.0 && value.is_finite() {
                Ok(())
            } else {
                Err(PlantError::Invalid { what, value, why: "it must be positive and finite" })
            }
        };
        positive("sample time", options.sample_time)?;
        positive("rate limit", options.rate_limit)?;
        if let PressureLimit::Smooth { width } = options.pressure_limit {
            positive("pressure limit width", width)?;
        }
        let mut maps = vec![None; nc];
        for s in &model.structures {
            let r = &s.revolute;
            maps[r.cylinder] = Some(match &r.four_bar {
                None => StrokeMap::Triangle {
                    coordinate: r.coordinate,
                    offset: r.offset,
                    sign: r.sign,
                    l: r.pivot_to_joint,
                    lt: r.joint_to_tip,
                    x0: r.dead_length,
                },
                Some(fb) => StrokeMap::FourBar {
                    coordinate: r.coordinate,
                    offset: r.offset,
                    sign: r.sign,
                    x0: r.dead_length,
                    linkage: fb.geometry(r),
                },
            });
            for p in &s.prismatic {
                maps[p.cylinder] = Some(StrokeMap::Prismatic { coordinate: p.coordinate });
            }
        }
        let mut cylinders = Vec::with_capacity(nc);
        for (c, map) in model.cylinders.iter().zip(maps) {
            let missing = |field| PlantError::Incomplete { name: c.name.clone(), field };
            let chambers = Chambers::from_cylinder(c).ok_or_else(|| missing("hose_volumes"))?;
            let valve = hydraulics::valve_coefficients(c, &h).ok_or_else(|| missing("valve_nominal_flow"))?;
            let friction =
                c.friction.filter(|_| options.friction).map(|f| (FrictionConstants::of(&f), f.parameters));
            cylinders.push(CylinderData {
                chambers,
                valve,
                oil: Oil { bulk_modulus: h.bulk_modulus, leakage: c.leakage.unwrap_or(0.0) },
                friction,
                map: map.ok_or_else(|| missing("structure"))?,
            });
        }
        let frozen = |j: usize| options.frozen.get(j).copied().unwrap_or(false);
        let free: Vec<usize> = (0..n).filter(|&j| !frozen(j)).collect();
        // The damping's generalized force reaches the fast path (the engine's forward dynamics
        // of the actuator forces) as an extra force of the coordinate's cylinder, `Q_j/(dx/dθ_j)`
        // (its virtual power `F ẋ = F (dx/dθ_j) θ̇_j`); a damped coordinate without a cylinder,
        // or frozen coordinates, take the mass-matrix path.
        let mut damping_cylinder = vec![None; n];
        for (i, c) in cylinders.iter().enumerate().rev() {
            damping_cylinder[c.map.coordinate()] = Some(i);
        }
        for (i, pd) in options.passive_damping.iter().enumerate() {
            if matches!(cylinders[i].map, StrokeMap::Prismatic { .. }) && pd.iter().any(|&c| c != 0.0) {
                return Err(PlantError::Invalid {
                    what: "passive damping of a prismatic cylinder",
                    value: pd[0].max(pd[1]),
                    why: "a prismatic cylinder has no passive triangle joints",
                });
            }
        }
        let damped = options.damping.iter().any(|&c| c != 0.0)
            || options.passive_damping.iter().flatten().any(|&c| c != 0.0);
        let full = !options.frozen.is_empty()
            || options.damping.iter().enumerate().any(|(j, &c)| c != 0.0 && damping_cylinder[j].is_none());
        let drives = model.drives.len();
        let outputs = Outputs {
            stroke: vec![0.0; nc],
            stroke_rate: vec![0.0; nc],
            piston: vec![0.0; nc],
            friction: vec![0.0; nc],
            end_stop: vec![0.0; nc],
            force: vec![0.0; nc],
            flow: vec![[0.0; 2]; nc],
            held: vec![0.0; nc],
            theta_ddot: vec![0.0; n],
            damping: vec![0.0; n],
        };
        Ok(Plant {
            layout: Layout { coordinates: n, cylinders: nc },
            cylinders,
            supply: h.supply_pressure,
            ret: h.return_pressure,
            omega: std::f64::consts::TAU * h.valve_bandwidth,
            zeta: h.valve_damping,
            factor: DMatrix::zeros(free.len(), free.len()),
            rhs: vec![0.0; free.len()],
            zeros: vec![0.0; n],
            free,
            full,
            damped,
            damping_cylinder,
            jacobian: vec![0.0; nc],
            options,
            engine,
            actuators: vec![0.0; nc + drives],
            drives,
            drive_map: model.drives.iter().map(|d| (d.coordinate, d.sign)).collect(),
            command: vec![[0.0; 2]; nc],
            torque: vec![0.0; drives],
            friction_state: vec![[0.0; 2]; nc],
            outputs,
            dynamics_key: Vec::with_capacity(2 * n + nc + drives),
        })
    }

    /// The state layout.
    pub fn layout(&self) -> Layout {
        self.layout
    }

    /// The options.
    pub fn options(&self) -> &PlantOptions {
        &self.options
    }

    /// The engine (e.g. for energies or the end-effector position at a state).
    pub fn engine_mut(&mut self) -> &mut dyn Engine {
        self.engine.as_mut()
    }

    /// What the last [`Plant::rates`] computed.
    pub fn outputs(&self) -> &Outputs {
        &self.outputs
    }

    /// Supply and return pressure, Pa.
    pub fn supply_return(&self) -> (f64, f64) {
        (self.supply, self.ret)
    }

    /// The friction states `[z, w]` per cylinder.
    pub fn friction_state(&self) -> &[[f64; 2]] {
        &self.friction_state
    }

    /// The strokes and their derivatives `dx/dθ_coordinate(cylinder)` at `theta`, and the
    /// coordinate each cylinder moves.
    pub fn stroke_jacobian(&self, theta: &[f64], cylinder: usize) -> (usize, f64, f64) {
        let m = self.cylinders[cylinder].map;
        let (x, j) = m.at(theta);
        (m.coordinate(), x, j)
    }

    /// An initial continuous state: `theta` at rest, the given pressures, spools closed, energy
    /// integrals zero. Pressures outside `[pR, pS]` are an error.
    pub fn initial_state(&self, theta: &[f64], pa: &[f64], pb: &[f64]) -> Result<Vec<f64>, PlantError> {
        let l = self.layout;
        for (what, v, want) in
            [("theta", theta, l.coordinates), ("pa", pa, l.cylinders), ("pb", pb, l.cylinders)]
        {
            if v.len() != want {
                return Err(PlantError::Length { what, got: v.len(), expected: want });
            }
        }
        for &p in pa.iter().chain(pb) {
            if !(self.ret..=self.supply).contains(&p) {
                return Err(PlantError::Invalid {
                    what: "initial pressure",
                    value: p,
                    why: "it must lie between the return and supply pressures",
                });
            }
        }
        let mut x = vec![0.0; l.len()];
        x[l.theta()].copy_from_slice(theta);
        x[l.pa()].copy_from_slice(pa);
        x[l.pb()].copy_from_slice(pb);
        Ok(x)
    }

    /// Chamber pressures that hold `theta` at rest: for each cylinder `f_p` equal to the
    /// model's static force there (inverse dynamics at rest), split symmetrically about the mid
    /// pressure `pm = (pS + pR)/2`: `pa = pm + δ`, `pb = pm − δ` with
    /// `δ = (F − (Aa − Ab) pm)/(Aa + Ab)`, clamped to `[pR, pS]` (a choice: with the valves
    /// closed any split with the same `f_p` is at rest; the published crane starts from its own
    /// pressures, vdc-control.md §3.5).
    pub fn rest_pressures(&mut self, theta: &[f64]) -> Result<(Vec<f64>, Vec<f64>), PlantError> {
        let zeros = vec![0.0; theta.len()];
        self.engine
            .evaluate_forces(theta, &zeros, &zeros, &[0.0; 6])
            .map_err(|source| PlantError::Domain { time: 0.0, source })?;
        let pm = 0.5 * (self.supply + self.ret);
        let (mut pa, mut pb) = (Vec::new(), Vec::new());
        for (c, &f) in self.cylinders.iter().zip(self.engine.actuator_forces()) {
            let (aa, ab) = (c.chambers.piston_area, c.chambers.annulus_area);
            let d = (f - (aa - ab) * pm) / (aa + ab);
            pa.push((pm + d).clamp(self.ret, self.supply));
            pb.push((pm - d).clamp(self.ret, self.supply));
        }
        Ok((pa, pb))
    }

    /// A controller tick (vdc-control.md §3.1): the valve commands `u` (one per cylinder) are
    /// saturated to [−1, 1] and rate limited (`r[k] = r[k−1] + clamp(u − r[k−1], ±R T)`: the
    /// published continuous rate limiter's value at the tick for a linearly held input; NaN is
    /// taken as 0), then held over the next period by [`PlantOptions::hold`]; the drive torques
    /// are held (zero-order).
    pub fn command(&mut self, u: &[f64], torques: &[f64]) -> Result<(), PlantError> {
        let nc = self.layout.cylinders;
        for (what, v, want) in [("valve", u, nc), ("torque", torques, self.drives)] {
            if v.len() != want {
                return Err(PlantError::Length { what, got: v.len(), expected: want });
            }
        }
        let step = self.options.rate_limit * self.options.sample_time;
        for (c, &u) in self.command.iter_mut().zip(u) {
            let target = if u.is_nan() { 0.0 } else { u.clamp(-1.0, 1.0) };
            *c = [c[1], c[1] + (target - c[1]).clamp(-step, step)];
        }
        self.torque.copy_from_slice(torques);
        Ok(())
    }

    /// Sets the drive torques held from now on without a controller tick (the valves' held
    /// commands stay): [`super::Simulator::observe_with_torques`] evaluates the state with the
    /// torques a controller has just commanded.
    pub fn hold_torques(&mut self, torques: &[f64]) -> Result<(), PlantError> {
        if torques.len() != self.drives {
            return Err(PlantError::Length { what: "torque", got: torques.len(), expected: self.drives });
        }
        self.torque.copy_from_slice(torques);
        Ok(())
    }

    /// One forward-Euler step of the friction states over the sample time with the stroke rates
    /// `xdot` sampled at the start of the period (vdc-control.md §3.4: the states the regressor
    /// uses change only at ticks; the period just simulated used the states before the step).
    pub fn advance_friction(&mut self, xdot: &[f64]) {
        let t = self.options.sample_time;
        for ((s, c), &v) in self.friction_state.iter_mut().zip(&self.cylinders).zip(xdot) {
            if let Some((k, _)) = &c.friction {
                *s = friction_update(k, v, s[0], s[1], t);
            }
        }
    }

    /// The stroke rates `ẋ` at a state, into `out` (one per cylinder).
    pub fn stroke_rates(&self, x: &[f64], out: &mut [f64]) {
        let l = self.layout;
        let (theta, theta_dot) = (&x[l.theta()], &x[l.theta_dot()]);
        for (o, c) in out.iter_mut().zip(&self.cylinders) {
            *o = c.map.at(theta).1 * theta_dot[c.map.coordinate()];
        }
    }

    /// The valve command the spool follows at `tau` seconds into the current period.
    fn held(&self, i: usize, tau: f64) -> f64 {
        let [prev, cur] = self.command[i];
        let s = tau / self.options.sample_time;
        match self.options.hold {
            Hold::Zero => cur,
            Hold::FirstOrder => (cur + (cur - prev) * s).clamp(-1.0, 1.0),
            Hold::Interpolating => prev + (cur - prev) * s,
        }
    }

    /// The rate-limit fade of [`PressureLimit::Smooth`] for a pressure `p` with rate `rate`.
    fn limit_factor(&self, p: f64, rate: f64) -> f64 {
        match self.options.pressure_limit {
            PressureLimit::Clamp => 1.0,
            PressureLimit::Smooth { width } => {
                let room = if rate > 0.0 { self.supply - p } else { p - self.ret };
                let d = (room / width).clamp(0.0, 1.0);
                d * d * (3.0 - 2.0 * d)
            }
        }
    }

    /// The time derivative `dx` of the continuous state `x` at `tau` seconds into the current
    /// controller period (which fixes the held command), filling [`Plant::outputs`].
    pub fn rates(&mut self, tau: f64, x: &[f64], dx: &mut [f64]) -> Result<(), EngineError> {
        let l = self.layout;
        let (theta, theta_dot) = (&x[l.theta()], &x[l.theta_dot()]);
        let (pa_r, pb_r, sp_r, sr_r) = (l.pa(), l.pb(), l.spool(), l.spool_rate());
        let mut work = [0.0; WORK_COUNT];
        let stops = self.options.end_stops;
        for i in 0..l.cylinders {
            let held = self.held(i, tau);
            let c = &self.cylinders[i];
            let (s, jac) = c.map.at(theta);
            let v = jac * theta_dot[c.map.coordinate()];
            let (pa, pb, u_v) = (x[pa_r.start + i], x[pb_r.start + i], x[sp_r.start + i]);
            let p = Pressures { a: pa, b: pb, supply: self.supply, ret: self.ret };
            let q = orifice_flows(&c.valve, u_v, &p);
            let [ra, rb] = chamber_rates(&c.chambers, &c.oil, q, s, v, pa, pb);
            let fp = piston_force(&c.chambers, pa, pb);
            let ff = match &c.friction {
                Some((k, theta_f)) => {
                    let [z, w] = self.friction_state[i];
                    dot(&friction_regressor(k, v, z, w, fp), theta_f)
                }
                None => 0.0,
            };
            let fs = stops.force(s, v, c.chambers.stroke);
            let force = fp - ff + fs;
            dx[pa_r.start + i] = ra * self.limit_factor(pa, ra);
            dx[pb_r.start + i] = rb * self.limit_factor(pb, rb);
            // vdc-control.md §3.1 item 4: ü_v = ωn² (r − u_v) − 2ζωn u̇_v.
            let rate = x[sr_r.start + i];
            dx[sp_r.start + i] = rate;
            dx[sr_r.start + i] = self.omega * (self.omega * (held - u_v) - 2.0 * self.zeta * rate);
            // Energy bookkeeping (vdcgen's): supply delivers to the chamber its edge opens,
            // return takes from the other; each metering edge dissipates Δp Q.
            let [qa, qb] = q;
            let (from_supply, to_return) = if u_v > 0.0 { (qa, -qb) } else { (qb, -qa) };
            work[Work::HydraulicIn as usize] += self.supply * from_supply - self.ret * to_return;
            work[Work::Valve as usize] += if u_v > 0.0 {
                (self.supply - pa) * qa + (pb - self.ret) * (-qb)
            } else {
                (self.supply - pb) * qb + (pa - self.ret) * (-qa)
            };
            let leak = c.oil.leakage * (pa - pb);
            work[Work::Leakage as usize] += leak * (pa - pb);
            let va = c.chambers.hose_volumes[0] + c.chambers.piston_area * s;
            let vb = c.chambers.hose_volumes[1] + c.chambers.annulus_area * (c.chambers.stroke - s);
            let beta = c.oil.bulk_modulus;
            work[Work::Compression as usize] += (pa * va * ra + pb * vb * rb) / beta;
            work[Work::Limit as usize] += (dx[pa_r.start + i] - ra) * va + (dx[pb_r.start + i] - rb) * vb;
            work[Work::Piston as usize] += fp * v;
            work[Work::Friction as usize] += ff * v;
            work[Work::EndStop as usize] -= fs * v;
            work[Work::Delivered as usize] += force * v;
            work[Work::Volume as usize] += qa + qb;
            let o = &mut self.outputs;
            (o.stroke[i], o.stroke_rate[i], o.piston[i], o.friction[i]) = (s, v, fp, ff);
            (o.end_stop[i], o.force[i], o.flow[i], o.held[i]) = (fs, force, q, held);
            self.actuators[i] = force;
            self.jacobian[i] = jac;
        }
        let nc = l.cylinders;
        self.actuators[nc..].copy_from_slice(&self.torque);
        // A drive's torque acts about its joint, whose rate is `q̇ = sign θ̇`.
        for (&tau, &(j, sign)) in self.torque.iter().zip(&self.drive_map) {
            work[Work::Delivered as usize] += tau * sign * theta_dot[j];
        }
        let n = l.coordinates;
        dx[l.theta()].copy_from_slice(theta_dot);
        let wrench = [0.0; 6];
        if self.damped {
            self.damping_force(theta, theta_dot);
            let mut loss = 0.0;
            for (j, &q) in self.outputs.damping.iter().enumerate() {
                loss -= q * theta_dot[j];
                if let (false, Some(i)) = (self.full, self.damping_cylinder[j]) {
                    self.actuators[i] += q / self.jacobian[i];
                }
            }
            work[Work::Damping as usize] = loss;
        }
        if self.full {
            self.constrained_accelerations(theta, theta_dot, &wrench)?;
        } else if !self.same_dynamics_inputs(theta, theta_dot) {
            self.dynamics_key.clear();
            let a = self.engine.forward_dynamics(theta, theta_dot, &self.actuators, &wrench)?;
            self.outputs.theta_ddot.copy_from_slice(a);
            let bits = theta.iter().chain(theta_dot).chain(&self.actuators).map(|v| v.to_bits());
            self.dynamics_key.extend(bits);
        }
        dx[n..2 * n].copy_from_slice(&self.outputs.theta_ddot);
        let w0 = l.work(Work::HydraulicIn);
        dx[w0..w0 + WORK_COUNT].copy_from_slice(&work);
        Ok(())
    }

    /// Whether θ, θ̇ and the actuator forces are, bit for bit, those of the last successful
    /// `forward_dynamics` (a pure function of them: its θ̈ still holds).
    fn same_dynamics_inputs(&self, theta: &[f64], theta_dot: &[f64]) -> bool {
        let now = theta.iter().chain(theta_dot).chain(&self.actuators);
        self.dynamics_key.len() == theta.len() + theta_dot.len() + self.actuators.len()
            && now.zip(&self.dynamics_key).all(|(v, &k)| v.to_bits() == k)
    }

    /// The joint damping's generalized force into [`Outputs::damping`]: a damped joint with
    /// rate `q̇` and damping c takes the power `c q̇²`; every joint's rate is linear in θ̇, so
    /// the force on coordinate j is `Q_j = −Σ c q̇ ∂q̇/∂θ̇_j` (virtual power). Each joint moves
    /// with one coordinate (`q̇ = a θ̇_j`: a = ±1 for the coordinate's own joint,
    /// `dq1/dθ = sign Lt (L cos q + Lt)/|p|²` and `dq2/dθ = sign − dq1/dθ` for a triangle's passive
    /// ones, `p` the rod tip seen from the pivot), so `Q_j = −Σ c a² θ̇_j`.
    pub fn damping_force(&mut self, theta: &[f64], theta_dot: &[f64]) {
        let q = &mut self.outputs.damping;
        for (j, o) in q.iter_mut().enumerate() {
            *o = -self.options.damping.get(j).copied().unwrap_or(0.0) * theta_dot[j];
        }
        for (c, pd) in self.cylinders.iter().zip(&self.options.passive_damping) {
            let j = c.map.coordinate();
            let (a1, a2) = c.map.passive_rates(theta);
            q[j] -= (pd[0] * a1 * a1 + pd[1] * a2 * a2) * theta_dot[j];
        }
    }

    /// θ̈ with frozen coordinates: `M θ̈ = Jᵀ a − h + Q` (Q the damping) on the free
    /// coordinates (θ̈ = 0 on the frozen ones), from the engine's mass matrix, actuator Jacobian
    /// and bias (`Jᵀ a = M θ̈ + h`).
    fn constrained_accelerations(
        &mut self,
        theta: &[f64],
        theta_dot: &[f64],
        wrench: &[f64; 6],
    ) -> Result<(), EngineError> {
        let n = self.layout.coordinates;
        self.engine.evaluate_derivatives(theta, theta_dot, &self.zeros, wrench)?;
        let (m, jac, h) = (self.engine.mass_matrix(), self.engine.actuator_jacobian(), self.engine.bias());
        for (r, &j) in self.free.iter().enumerate() {
            let mut q = -h[j] + self.outputs.damping[j];
            for (i, &a) in self.actuators.iter().enumerate() {
                q += jac[i * n + j] * a;
            }
            self.rhs[r] = q;
            for (c, &k) in self.free.iter().enumerate() {
                self.factor[(r, c)] = m[j * n + k];
            }
        }
        cholesky_solve(&mut self.factor, &mut self.rhs);
        self.outputs.theta_ddot.fill(0.0);
        for (r, &j) in self.free.iter().enumerate() {
            self.outputs.theta_ddot[j] = self.rhs[r];
        }
        if let Some(k) = self.outputs.theta_ddot.iter().position(|v| !v.is_finite()) {
            let e = vdcgen_codegen::eval::DomainError::NonFiniteResult { what: "theta_ddot", index: k };
            return Err(EngineError::Generic(e.into()));
        }
        Ok(())
    }

    /// Clamps the integrated pressures to `[pR, pS]` (vdc-control.md §3.3), booking the oil
    /// energy the clamp removes in [`Work::Limit`], and zeroes the frozen coordinates' rates;
    /// called by the integrator after every step.
    pub fn project(&self, x: &mut [f64]) {
        let l = self.layout;
        let mut limit = 0.0;
        for (i, c) in self.cylinders.iter().enumerate() {
            let s = c.map.at(&x[l.theta()]).0;
            let ch = &c.chambers;
            let volumes = [
                ch.hose_volumes[0] + ch.piston_area * s,
                ch.hose_volumes[1] + ch.annulus_area * (ch.stroke - s),
            ];
            for (k, r) in [l.pa(), l.pb()].into_iter().enumerate() {
                let p = x[r.start + i];
                let clamped = clamp_pressure(p, self.ret, self.supply);
                // The clamp changes E_oil = −(p + β) V by −(clamped − p) V.
                limit += (clamped - p) * volumes[k];
                x[r.start + i] = clamped;
            }
        }
        x[l.work(Work::Limit)] += limit;
        for (j, &f) in self.options.frozen.iter().enumerate() {
            if f {
                x[l.theta_dot().start + j] = 0.0;
            }
        }
    }

    /// The closed-form energy of the compressed oil relative to the state `x0`, J: for the
    /// continuity model `V ṗ = β (Q − V̇)` of vdc-control.md §3.3, `E = −Σ (p + β) V` satisfies
    /// `dE/dt = −Σ f_p ẋ − β Σ (Qa + Qb)` exactly (leakage cancels between the chambers), so
    /// with the valves closed it changes only by the work the oil does on the pistons. Written
    /// as differences to keep its digits.
    pub fn compression_energy(&self, x: &[f64], x0: &[f64]) -> f64 {
        let l = self.layout;
        let (t, t0) = (&x[l.theta()], &x0[l.theta()]);
        let mut e = 0.0;
        for (i, c) in self.cylinders.iter().enumerate() {
            let (s, s0) = (c.map.at(t).0, c.map.at(t0).0);
            let ch = &c.chambers;
            let beta = c.oil.bulk_modulus;
            let vol = |k: usize, s: f64| {
                if k == 0 {
                    ch.hose_volumes[0] + ch.piston_area * s
                } else {
                    ch.hose_volumes[1] + ch.annulus_area * (ch.stroke - s)
                }
            };
            for (k, r) in [l.pa(), l.pb()].into_iter().enumerate() {
                let (p, p0) = (x[r.start + i], x0[r.start + i]);
                let (v, v0) = (vol(k, s), vol(k, s0));
                e -= (p - p0) * v + (p0 + beta) * (v - v0);
            }
        }
        e
    }

    /// The model's bulk modulus β, Pa (the `β Σ (Qa + Qb)` term of
    /// [`Plant::compression_energy`]'s rate, with [`Work::Volume`]).
    pub fn bulk_modulus(&self) -> f64 {
        self.cylinders.first().map_or(0.0, |c| c.oil.bulk_modulus)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The passive joints' rates per unit coordinate rate against central differences of the
    /// angles themselves (`q1 = atan2(Lt sin q, L + Lt cos q)`, `q2 = q − q1`) over a turn of
    /// q: measured worst 3.8e-11 (h = 1e-5, the difference's own error), tolerance 1e-8.
    /// Negative control: dq1/dθ without the `Lt²` term misses by 0.35 (checked > 0.1).
    #[test]
    fn passive_rates_are_the_derivatives_of_the_angles() {
        let map =
            StrokeMap::Triangle { coordinate: 0, offset: 0.3, sign: -1.0, l: 1.007, lt: 0.376, x0: 0.83 };
        let angles = |theta: f64| {
            let q = 0.3 - theta;
            let q1 = (0.376 * q.sin()).atan2(1.007 + 0.376 * q.cos());
            (q1, q - q1)
        };
        let (mut worst, mut control) = (0.0f64, 0.0f64);
        for k in 0..100 {
            let theta = -3.0 + 0.06 * k as f64;
            let (a1, a2) = map.passive_rates(&[theta]);
            let h = 1e-5;
            let ((p1, p2), (m1, m2)) = (angles(theta + h), angles(theta - h));
            worst = worst.max((a1 - (p1 - m1) / (2.0 * h)).abs()).max((a2 - (p2 - m2) / (2.0 * h)).abs());
            let q = 0.3 - theta;
            let d2 = 1.007f64.powi(2) + 0.376f64.powi(2) + 2.0 * 1.007 * 0.376 * q.cos();
            control = control.max((a1 - (-0.376 * 1.007 * q.cos() / d2)).abs());
        }
        eprintln!("passive rates: worst {worst:e}, control {control:e}");
        assert!(worst < 1e-8, "worst {worst:e}");
        assert!(control > 0.1, "negative control {control:e}");
    }

    /// A stop pushes the stroke back inside and never pulls: leaving the stop fast, the damper
    /// would pull, and the force is zero instead.
    #[test]
    fn end_stops_push_and_never_pull() {
        let s = EndStops::INSIDE;
        assert!(s.force(0.005, 0.0, 1.0) > 0.0);
        assert!(s.force(0.995, 0.0, 1.0) < 0.0);
        assert_eq!(s.force(0.5, 1.0, 1.0), 0.0);
        assert_eq!(s.force(0.009, 1.0, 1.0), 0.0);
        assert_eq!(s.force(0.991, -1.0, 1.0), 0.0);
        assert!((s.force(0.005, 0.0, 1.0) - 1e8 * 0.005).abs() < 1e-6);
    }
}
