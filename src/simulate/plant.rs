//! The hydraulic manipulator as a plant (issue 12 item 1, vdc-control.md §3): the mechanism's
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

use crate::engine::{Engine, EngineError};
use nalgebra::DMatrix;
use vdcgen_codegen::hydraulics::{
    self, chamber_rates, clamp_pressure, dot, friction_regressor, friction_update, orifice_flows,
    piston_force, Chambers, FrictionConstants, Oil, Pressures,
};
use vdcgen_codegen::model::Model;
use vdcgen_codegen::vdc::derivatives::cholesky_solve;

/// Why a plant cannot be built or stepped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PlantError {
    /// The model has no `hydraulics:` section.
    #[error("model `{0}` has no `hydraulics:` section: the plant needs supply, return, bulk modulus and the valve data")]
    NoHydraulics(String),
    /// Joint damping was asked for ([`PlantOptions::model_damping`], `vdcgen simulate
    /// --damping`) but the model gives none.
    #[error(
        "model `{0}` has no `joint_damping:` section: --damping simulates the joint damping the model file \
         gives (e.g. `joint_damping: {{ default: 0.1 }}`, N·m·s/rad at every revolute joint)"
    )]
    NoJointDamping(String),
    /// A cylinder lacks the data its chambers or valve need.
    #[error("cylinder `{name}` has no `{field}`: the plant needs it for the chambers and the valve")]
    Incomplete {
        /// The cylinder.
        name: String,
        /// The missing field.
        field: &'static str,
    },
    /// An option has the wrong number of values.
    #[error("{what} has {got} values, the model has {expected}")]
    Length {
        /// Which option or input.
        what: &'static str,
        /// How many were given.
        got: usize,
        /// How many the model has.
        expected: usize,
    },
    /// An option is out of its range.
    #[error("{what} = {} is invalid: {why}", crate::trajectory::show(*value))]
    Invalid {
        /// Which option.
        what: &'static str,
        /// Its value.
        value: f64,
        /// What it must be.
        why: &'static str,
    },
    /// The state left the model's domain (or the arithmetic overflowed).
    #[error("at t = {time:.4} s the plant left the model's domain: {source}")]
    Domain {
        /// Simulated time, s.
        time: f64,
        /// What the engine reported.
        source: EngineError,
    },
}

/// How the chamber pressures are kept in `[pR, pS]` (vdc-control.md §3.3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PressureLimit {
    /// As published: the integrated pressure is clamped to `[pR, pS]` after every step.
    Clamp,
    /// The rate `ṗ` pushing towards a limit fades to zero over the last `width` Pa before it,
    /// by the C¹ factor `s(d) = 3d² − 2d³` of `d = clamp(distance/width, 0, 1)`, so the
    /// right-hand side the integrator sees stays continuous (the clamp's kink costs RK4 its
    /// order where a pressure saturates); the clamp after each step is kept as a backstop.
    Smooth {
        /// Width of the fade, Pa (> 0).
        width: f64,
    },
}

/// How the 1 kHz valve command is held between controller ticks (vdc-control.md §3.1, §8).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Hold {
    /// First-order hold as Simulink's First-Order Hold block: extrapolated from the last two
    /// samples, `r[k] + (r[k] − r[k−1]) τ/T`, then saturated to [−1, 1].
    FirstOrder,
    /// Linear interpolation from the previous sample to the current one, one sample late.
    Interpolating,
    /// Zero-order hold.
    Zero,
}

/// Stroke end stops (vdc-control.md §3.5): a spring and damper that push (never pull) while a
/// stroke is outside `[margin, stroke − margin]`: below the lower stop `F = max(0, k δ − c ẋ)`,
/// above the upper one `F = min(0, −k δ − c ẋ)`, δ the penetration.
///
/// The model's domain ends at `[0, stroke]` (the engines report a stroke beyond it, to 1e-9 m,
/// as leaving the domain). The published stops sit at the stroke ends with 1e6 N/m, so a run
/// that reaches one leaves the domain at once (and under the largest cylinder force, 92 kN for
/// the published lift, the published stop would let the piston 92 mm past its end).
/// [`EndStops::INSIDE`], the plant's default, keeps the stops inside the domain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EndStops {
    /// Stiffness k, N/m (published 1e6).
    pub stiffness: f64,
    /// Damping c, N·s/m (published 1e3).
    pub damping: f64,
    /// Distance of each stop inside the stroke ends, m (published 0).
    pub margin: f64,
}

impl EndStops {
    /// The published stops: 1e6 N/m, 1e3 N·s/m at `[0, stroke]`.
    pub const PUBLISHED: Self = EndStops { stiffness: 1e6, damping: 1e3, margin: 0.0 };

    /// Stops that act inside the domain: 1e8 N/m, 2e5 N·s/m, 10 mm inside each stroke end
    /// (vdcgen's choice). Under the largest force a cylinder of the published crane can make
    /// (`pS Aa − pR Ab` = 92.1 kN, lift and tilt) the stop yields 0.92 mm; a lift arriving at
    /// 0.35 m/s (the valve wide open against the arm's load) adds `v √(m_eff/k)` ≈ 7.9 mm with
    /// its m_eff ≈ 5.1e4 kg, 8.8 mm in all, inside the 10 mm. For the extension (m_eff ≈
    /// 600 kg) the stop rings at `√(k/m_eff)` ≈ 410 rad/s, ω h = 0.41 at the 1 ms plant step
    /// (RK4 is stable to 2.8), damped at ζ = c/(2√(k m_eff)) ≈ 0.4. A steel end cap would be
    /// stiffer still; 1e8 N/m keeps the stop resolved by the plant step.
    /// [`EndStops::check`] checks the static part for a model.
    pub const INSIDE: Self = EndStops { stiffness: 1e8, damping: 2e5, margin: 0.01 };

    /// The largest static penetration of these stops over `model`'s cylinders under their
    /// largest piston force (`pS Aa − pR Ab` extending, `pS Ab − pR Aa` retracting), m, and
    /// whether it stays inside the margin (so a stop holding a cylinder at full pressure keeps
    /// the stroke inside the domain).
    pub fn check(&self, model: &Model) -> Option<(f64, bool)> {
        let h = model.hydraulics?;
        let (ps, pr) = (h.supply_pressure, h.return_pressure);
        let worst = model
            .cylinders
            .iter()
            .map(|c| {
                let (aa, ab) = (c.piston_area(), c.annulus_area());
                (ps * aa - pr * ab).max(ps * ab - pr * aa) / self.stiffness
            })
            .fold(0.0, f64::max);
        Some((worst, worst < self.margin))
    }

    /// The stop force at stroke `s` (of `stroke`) and stroke rate `v`, N.
    fn force(&self, s: f64, v: f64, stroke: f64) -> f64 {
        let (lo, hi) = (self.margin, stroke - self.margin);
        if s < lo {
            (self.stiffness * (lo - s) - self.damping * v).max(0.0)
        } else if s > hi {
            (-self.stiffness * (s - hi) - self.damping * v).min(0.0)
        } else {
            0.0
        }
    }
}

/// What the plant simulates, beyond the model file.
#[derive(Debug, Clone, PartialEq)]
pub struct PlantOptions {
    /// The controller's sample time T, s: the valve command and the friction states change at
    /// its ticks (the model's `controller.sample_time`, 1e-3 s published).
    pub sample_time: f64,
    /// The model file's cylinder friction (`friction:`); false = none.
    pub friction: bool,
    /// Viscous damping of each coordinate's own joint, N·m·s/rad or N·s/m (the joint
    /// `q = offset + sign θ` of a triangle or drive, or the slide); empty = none (the default).
    pub damping: Vec<f64>,
    /// Viscous damping of each cylinder's passive triangle joints `[q_cylinder, q_tip]` (the
    /// cylinder's angle at its pivot and the rod's angle at the tip, `qi1`, `qi2`),
    /// N·m·s/rad; empty = none. A prismatic cylinder has no passive joints: its entry must be 0.
    /// [`PlantOptions::model_damping`] sets the model file's values.
    pub passive_damping: Vec<[f64; 2]>,
    /// Stroke end stops.
    pub end_stops: EndStops,
    /// The chamber pressure limit.
    pub pressure_limit: PressureLimit,
    /// The valve command's hold.
    pub hold: Hold,
    /// Rate limit of the valve command, 1/s (published 100).
    pub rate_limit: f64,
    /// Coordinates held fixed (θ̇ = θ̈ = 0), e.g. to study one degree of freedom; empty = none.
    /// Any non-empty list (even all false) takes the mass-matrix path `M θ̈ = Jᵀ a − h + Q`
    /// instead of the engine's forward dynamics.
    pub frozen: Vec<bool>,
}

impl PlantOptions {
    /// The published plant for `model`: its sample time, friction on, no joint damping, end
    /// stops inside the domain ([`EndStops::INSIDE`]), pressures clamped, first-order hold,
    /// rate limit 100 s⁻¹.
    pub fn published(model: &Model) -> Self {
        PlantOptions {
            sample_time: model.controller.sample_time,
            friction: true,
            damping: Vec::new(),
            passive_damping: Vec::new(),
            end_stops: EndStops::INSIDE,
            pressure_limit: PressureLimit::Clamp,
            hold: Hold::FirstOrder,
            rate_limit: 100.0,
            frozen: Vec::new(),
        }
    }

    /// Sets the model file's joint damping, its `joint_damping:` section (what `vdcgen
    /// simulate --damping` does): [`Model::joint_damping`]'s value at each coordinate's own
    /// joint and at each triangle's passive joints. model.yaml gives vdc-control.md §3.5's:
    /// 0.1 N·m·s/rad at θ1, q11, q12, q21, q22 and 0.1 N·m/(deg/s) = 5.73 N·m·s/rad at θ2.
    ///
    /// A model without the section is [`PlantError::NoJointDamping`], and the options are left
    /// as they were: vdcgen does not invent damping the model does not state.
    pub fn model_damping(&mut self, model: &Model) -> Result<(), PlantError> {
        let d = model.joint_damping.as_ref().ok_or_else(|| PlantError::NoJointDamping(model.name.clone()))?;
        self.damping = d.coordinates.clone();
        self.passive_damping = d.passive.clone();
        Ok(())
    }
}

/// Indices of the energy integrals in the continuous state, after the physical states; each is
/// `∫ power dt`, J, integrated by the same steps as the state (so their sum is exact to the
/// integrator's order, vdc-control.md §3 has no such bookkeeping: this is vdcgen's).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(usize)]
pub enum Work {
    /// Hydraulic energy in: `Σ pS Q_supply − pR Q_return` over the valves.
    HydraulicIn,
    /// Orifice (valve) losses: `Σ Δp Q` over the metering edges.
    Valve,
    /// Internal leakage loss `Σ c_l (pa − pb)²`.
    Leakage,
    /// Energy put into compressing the oil, `Σ p V ṗ / β` over the chambers (ṗ of the
    /// continuity equations, before any pressure limit).
    Compression,
    /// Work of the piston forces on the pistons, `Σ f_p ẋ`.
    Piston,
    /// Friction loss `Σ f_f ẋ`.
    Friction,
    /// Work absorbed by the end stops, `−Σ f_stop ẋ`.
    EndStop,
    /// Joint damping loss `Σ c q̇²` over the damped joints (`= −Q·θ̇`, [`Plant::damping_force`]).
    Damping,
    /// Mechanical work delivered to the mechanism, `Σ F ẋ` with `F = f_p − f_f + f_stop`,
    /// plus the drives' `Σ τ q̇`.
    Delivered,
    /// What the pressure limit (a stand-in for relief and cavitation, vdc-control.md §3.3) did
    /// to the oil's energy of [`Plant::compression_energy`], with the opposite sign: `Σ Δp V`
    /// over the clamps (`Δp` = clamped minus integrated pressure), and for
    /// [`PressureLimit::Smooth`] `Σ (ṗ_limited − ṗ) V` over time.
    Limit,
    /// Net oil volume pumped into the chambers, `Σ (Qa + Qb)`, m³ (not J): the closed-form
    /// compression energy of [`Plant::compression_energy`] needs it.
    Volume,
}

/// Number of [`Work`] integrals.
pub const WORK_COUNT: usize = 11;

/// Where each part of the continuous state lives in the flat vector.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layout {
    /// Coordinates n.
    pub coordinates: usize,
    /// Cylinders c.
    pub cylinders: usize,
}

impl Layout {
    /// θ.
    pub fn theta(&self) -> std::ops::Range<usize> {
        0..self.coordinates
    }
    /// θ̇.
    pub fn theta_dot(&self) -> std::ops::Range<usize> {
        self.coordinates..2 * self.coordinates
    }
    /// Start of cylinder block `k` (0 pa, 1 pb, 2 spool, 3 spool rate).
    fn block(&self, k: usize) -> usize {
        2 * self.coordinates + k * self.cylinders
    }
    /// pa per cylinder.
    pub fn pa(&self) -> std::ops::Range<usize> {
        self.block(0)..self.block(1)
    }
    /// pb per cylinder.
    pub fn pb(&self) -> std::ops::Range<usize> {
        self.block(1)..self.block(2)
    }
    /// Spool position u_v per cylinder.
    pub fn spool(&self) -> std::ops::Range<usize> {
        self.block(2)..self.block(3)
    }
    /// Spool rate per cylinder.
    pub fn spool_rate(&self) -> std::ops::Range<usize> {
        self.block(3)..self.block(4)
    }
    /// Index of an energy integral.
    pub fn work(&self, w: Work) -> usize {
        self.block(4) + w as usize
    }
    /// Length of the physical state (without the energy integrals).
    pub fn physical(&self) -> usize {
        self.block(4)
    }
    /// Length of the whole continuous state.
    pub fn len(&self) -> usize {
        self.block(4) + WORK_COUNT
    }
    /// Never empty (the energy integrals are always there).
    pub fn is_empty(&self) -> bool {
        false
    }
}

/// How a cylinder's stroke follows the coordinates: the triangle's law of cosines (seed eq. 1)
/// or a prismatic stroke equal to its coordinate.
#[derive(Debug, Clone, Copy, PartialEq)]
enum StrokeMap {
    Triangle { coordinate: usize, offset: f64, sign: f64, l: f64, lt: f64, x0: f64 },
    Prismatic { coordinate: usize },
}

impl StrokeMap {
    /// `(x, dx/dθ_coordinate)`: `x = √(L² + Lt² + 2 L Lt cos q) − x0` with `q = offset + sign θ`,
    /// `dx/dθ = −sign L Lt sin q/(x + x0)` (seed eqs. 1, 5).
    fn at(&self, theta: &[f64]) -> (f64, f64) {
        match *self {
            StrokeMap::Triangle { coordinate, offset, sign, l, lt, x0 } => {
                let (s, c) = (offset + sign * theta[coordinate]).sin_cos();
                let len = (l * l + lt * lt + 2.0 * l * lt * c).sqrt();
                (len - x0, -sign * l * lt * s / len)
            }
            StrokeMap::Prismatic { coordinate } => (theta[coordinate], 1.0),
        }
    }

    /// The passive joints' rates per unit coordinate rate, `(dq1/dθ, dq2/dθ)`, of a triangle
    /// (zero for a prismatic stroke). The cylinder's angle at its pivot is the direction of the
    /// tip `p = (L + Lt cos q, Lt sin q)`, `q1 = atan2(py, px)`, so `dq1/dq = Lt (L cos q + Lt)/|p|²`;
    /// the rod's angle at the tip closes the triangle, `q2 = q − q1` (seed eqs. 2, 3, 6, 7), and
    /// `dq/dθ = sign`.
    fn passive_rates(&self, theta: &[f64]) -> (f64, f64) {
        match *self {
            StrokeMap::Triangle { coordinate, offset, sign, l, lt, .. } => {
                let c = (offset + sign * theta[coordinate]).cos();
                let d2 = l * l + lt * lt + 2.0 * l * lt * c;
                let a1 = sign * lt * (l * c + lt) / d2;
                (a1, sign - a1)
            }
            StrokeMap::Prismatic { .. } => (0.0, 0.0),
        }
    }

    fn coordinate(&self) -> usize {
        match *self {
            StrokeMap::Triangle { coordinate, .. } | StrokeMap::Prismatic { coordinate } => coordinate,
        }
    }
}

/// One cylinder's data, from the model file.
#[derive(Debug, Clone)]
struct CylinderData {
    chambers: Chambers<f64>,
    valve: [f64; 4],
    oil: Oil<f64>,
    friction: Option<(FrictionConstants<f64>, [f64; 7])>,
    map: StrokeMap,
}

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
            maps[r.cylinder] = Some(StrokeMap::Triangle {
                coordinate: r.coordinate,
                offset: r.offset,
                sign: r.sign,
                l: r.pivot_to_joint,
                lt: r.joint_to_tip,
                x0: r.dead_length,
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
            let friction = c.friction.filter(|_| options.friction).map(|f| {
                let k = FrictionConstants {
                    bristle: f.bristle,
                    standstill: f.standstill,
                    softening: f.softening,
                    viscous_scale: f.viscous_scale,
                    standstill_filter: f.standstill_filter,
                };
                (k, f.parameters)
            });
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
        } else {
            let a = self.engine.forward_dynamics(theta, theta_dot, &self.actuators, &wrench)?;
            self.outputs.theta_ddot.copy_from_slice(a);
        }
        dx[n..2 * n].copy_from_slice(&self.outputs.theta_ddot);
        let w0 = l.work(Work::HydraulicIn);
        dx[w0..w0 + WORK_COUNT].copy_from_slice(&work);
        Ok(())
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
            return Err(EngineError::Generic(vdcgen_codegen::eval::EvalError::NonFiniteResult {
                what: "theta_ddot",
                index: k,
            }));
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
