//! One controller tick (vdc-control.md §1), generic over [`Scalar`].
//!
//! The tick reads the flat groups of [`ControlLayout`] and writes the next state and the
//! command. It branches only on structure (the mode, the model's shape, Analytic or Difference
//! dV_r/dt), never on a value: every saturation and switch is a [`Scalar`] choice, so the same
//! code traced on the symbolic scalar is the generated `control_step_*`, bit-identical to the
//! generic controller. Nothing is allocated after [`ControlScratch::new`].

use super::actuator::{self, ActuatorInput, Adaptation, CylinderConstants, CylinderGains, CylinderState};
use super::filter;
use super::layout::{ControlLayout, Group, Mode};
use super::required::{self, CartesianScratch};
use crate::dual::Dual;
use crate::hydraulics::{Chambers, FrictionConstants, Pressures};
use crate::model::Model;
use crate::scalar::Scalar;
use crate::spatial::{Force, Motion};
use crate::vdc::{closure, dynamics, kinematics, Input, Mechanism, Workspace};

/// Defines [`Index`]: the offset of every slot the tick reads or writes, looked up once.
macro_rules! index {
    ($($field:ident: $group:ident $name:literal),* $(,)?) => {
        /// Offsets of the slots within their groups (0 for a slot the layout lacks; the tick
        /// reads such a slot only when its structure has it).
        #[derive(Debug, Clone, PartialEq, Eq)]
        pub struct Index { $(#[doc = $name] pub $field: usize,)* }
        impl Index {
            /// The offsets of `layout`.
            pub fn new(layout: &ControlLayout) -> Self {
                Index { $($field: layout.range(Group::$group, $name).start,)* }
            }
        }
    };
}

index! {
    sample_time: Config "sample_time",
    joint_gain: Config "joint_gain",
    cartesian_gain: Config "cartesian_gain",
    cartesian_axes: Config "cartesian_axes",
    cartesian_damping: Config "cartesian_damping",
    input_filter: Config "input_filter",
    acceleration_filter: Config "acceleration_filter",
    force_rate_filter: Config "force_rate_filter",
    adapt: Config "adapt",
    body_gain: Config "body_gain",
    body_rate: Config "body_rate",
    body_lower: Config "body_lower",
    body_upper: Config "body_upper",
    body_initial: Config "body_initial",
    started: State "started",
    theta_filter: State "theta_filter",
    pressure_filter: State "pressure_filter",
    theta_history: State "theta_history",
    body_estimate: State "body_estimate",
    body_signal: State "body_signal",
    velocity_history: State "required_velocity_history",
    acceleration_state: State "required_acceleration_filter",
    m_theta: Measurement "theta",
    m_theta_dot: Measurement "theta_dot",
    m_theta_dot_measured: Measurement "theta_dot_measured",
    m_pressure_a: Measurement "pressure_a",
    m_pressure_b: Measurement "pressure_b",
    m_supply: Measurement "supply_pressure",
    m_return: Measurement "return_pressure",
    r_theta: Reference "theta",
    r_theta_dot: Reference "theta_dot",
    r_theta_ddot: Reference "theta_ddot",
    r_position: Reference "position",
    r_velocity: Reference "velocity",
    r_acceleration: Reference "acceleration",
    c_valve: Command "valve",
    c_force: Command "cylinder_force",
    c_torque: Command "drive_torque",
    c_theta_dot: Command "theta_dot",
    position_gain: Config "position_gain",
    force_gain: Config "force_gain",
    friction_compensation: Config "friction_compensation",
    hydraulic_rate: Config "hydraulic_rate",
    hydraulic_lower: Config "hydraulic_lower",
    hydraulic_upper: Config "hydraulic_upper",
    hydraulic_initial: Config "hydraulic_initial",
    valve_rate: Config "valve_rate",
    valve_lower: Config "valve_lower",
    valve_upper: Config "valve_upper",
    valve_initial: Config "valve_initial",
    friction_rate: Config "friction_rate",
    friction_lower: Config "friction_lower",
    friction_upper: Config "friction_upper",
    friction_initial: Config "friction_initial",
    hydraulic_estimate: State "hydraulic_estimate",
    hydraulic_signal: State "hydraulic_signal",
    valve_estimate: State "valve_estimate",
    valve_signal: State "valve_signal",
    friction_estimate: State "friction_estimate",
    friction_signal: State "friction_signal",
    friction_state: State "friction_state",
    force_history: State "force_history",
    force_rate_state: State "force_rate_state",
}

/// What a tick needs of the model, in the scalar type, prepared once.
#[derive(Debug, Clone)]
pub struct ControlPlan<S: Scalar> {
    /// The flat layout of inputs and outputs.
    pub layout: ControlLayout,
    /// Slot offsets.
    pub index: Index,
    /// The model's numbers (measured kinematics, the required force recursion).
    pub mech: Mechanism<S>,
    /// The same numbers on dual numbers (V_r with dV_r/dt, the Cartesian Jacobian with J̇).
    pub dual: Mechanism<Dual<S>>,
    /// The constants of every cylinder with actuator-level control (chambers, friction model).
    pub cylinders: Vec<CylinderConstants<S>>,
}

impl<S: Scalar> ControlPlan<S> {
    /// The plan of `model`'s controller in `mode` (constants as [`Scalar::lit`] or named).
    pub fn new(model: &Model, mode: Mode) -> Self {
        let layout = ControlLayout::new(model, mode);
        // The friction model's constants: the cylinder's, or the published ones (its estimate
        // is then zero and compensation off).
        let p = FrictionConstants::PUBLISHED;
        let published = [p.bristle, p.standstill, p.softening, p.viscous_scale, p.standstill_filter];
        let cylinders = model.cylinders[..layout.hydraulic]
            .iter()
            .filter_map(|c| {
                let f = c.friction.map_or(published, |f| {
                    [f.bristle, f.standstill, f.softening, f.viscous_scale, f.standstill_filter]
                });
                let [bristle, standstill, softening, viscous_scale, standstill_filter] = f.map(S::lit);
                let friction =
                    FrictionConstants { bristle, standstill, softening, viscous_scale, standstill_filter };
                Some(CylinderConstants { chambers: Chambers::from_cylinder(c)?, friction })
            })
            .collect();
        ControlPlan {
            cylinders,
            index: Index::new(&layout),
            layout,
            mech: Mechanism::new(model),
            dual: Mechanism::new(model),
        }
    }
}

/// A tick's workspaces, sized once per plan.
#[derive(Debug, Clone)]
pub struct ControlScratch<S: Scalar> {
    /// The measured kinematics, then (its `body_net`, `force`, `actuator`, `torque`) the
    /// required force recursion on `F*_r`.
    pub ws: Workspace<S>,
    /// The required velocities: values `V_r`, tangents `dV_r/dt` (analytic).
    pub required: Workspace<Dual<S>>,
    /// The Cartesian mode's Jacobian passes.
    pub cartesian: CartesianScratch<S>,
    /// Filtered θ.
    pub theta: Vec<S>,
    /// θ̇ (measured, or the filtered θ differenced).
    pub theta_dot: Vec<S>,
    /// θ̇_r.
    pub theta_r: Vec<S>,
    /// θ̈_r.
    pub theta_r_dot: Vec<S>,
    /// `dV_r/dt` per body as used (the tangent, or the filtered difference).
    pub body_acc: Vec<Motion<S>>,
    /// Filtered pressures: pa per cylinder, pb per cylinder, pS, pR.
    pub pressures: Vec<S>,
    zeros: Vec<S>,
    dual_theta: Vec<Dual<S>>,
    dual_rate: Vec<Dual<S>>,
    dual_zeros: Vec<Dual<S>>,
}

impl<S: Scalar> ControlScratch<S> {
    /// Workspaces for `plan`.
    pub fn new(plan: &ControlPlan<S>) -> Self {
        let n = plan.layout.coordinates;
        let dz = vec![Dual::constant(S::zero()); n];
        let h = plan.layout.hydraulic;
        ControlScratch {
            ws: Workspace::new(&plan.mech),
            required: Workspace::new(&plan.dual),
            cartesian: CartesianScratch::new(&plan.dual),
            theta: vec![S::zero(); n],
            theta_dot: vec![S::zero(); n],
            theta_r: vec![S::zero(); n],
            theta_r_dot: vec![S::zero(); n],
            body_acc: vec![Motion::zero(); plan.mech.bodies.len()],
            pressures: vec![S::zero(); if h > 0 { 2 * h + 2 } else { 0 }],
            zeros: vec![S::zero(); n],
            dual_theta: dz.clone(),
            dual_rate: dz.clone(),
            dual_zeros: dz,
        }
    }
}

/// The groups a tick reads.
#[derive(Debug, Clone, Copy)]
pub struct StepInput<'a, S> {
    /// [`Group::Config`].
    pub config: &'a [S],
    /// [`Group::State`]: the state after the last tick.
    pub state: &'a [S],
    /// [`Group::Measurement`].
    pub measurement: &'a [S],
    /// [`Group::Reference`].
    pub reference: &'a [S],
}

/// The groups a tick writes.
#[derive(Debug)]
pub struct StepOutput<'a, S> {
    /// [`Group::State`]: the state after this tick (every value written).
    pub state: &'a mut [S],
    /// [`Group::Command`].
    pub command: &'a mut [S],
}

/// `N` consecutive values from `at`.
pub(crate) fn array<S: Scalar, const N: usize>(v: &[S], at: usize) -> [S; N] {
    std::array::from_fn(|i| v[at + i])
}

/// A filter's state at `at`: the stored one once started, else at rest at `x` (§3.6: every
/// filter starts at its first input).
pub(crate) fn filter_state<S: Scalar>(started: S, v: &[S], at: usize, x: S) -> [S; 4] {
    let rest = filter::rest(x);
    std::array::from_fn(|i| S::select(started, v[at + i], rest[i]))
}

/// One controller tick (vdc-control.md §1): filters, measured kinematics, required rates (§2.2),
/// V_r and dV_r/dt (§2.3), F*_r and adaptation (§2.4), the force recursion on F*_r (§2.5),
/// actuator level (§2.6).
///
/// The inputs' validity (finite, pressures and coordinates in range) is the caller's to check
/// first ([`super::checks`]); every state value is written.
pub fn step<S: Scalar>(
    plan: &ControlPlan<S>,
    scratch: &mut ControlScratch<S>,
    input: &StepInput<'_, S>,
    output: &mut StepOutput<'_, S>,
) {
    let (ix, l) = (&plan.index, &plan.layout);
    let (cfg, st, m) = (input.config, input.state, input.measurement);
    let started = st[ix.started];
    let t = cfg[ix.sample_time];
    let two_t = t + t;
    output.state[ix.started] = S::one();

    // Input filters (§1 item 2) and θ̇ (§2.1: measured, or the two-sample difference).
    let coef: [S; 5] = array(cfg, ix.input_filter);
    for k in 0..l.coordinates {
        let x = m[ix.m_theta + k];
        let mut fs = filter_state(started, st, ix.theta_filter + 4 * k, x);
        let y = filter::step(&coef, &mut fs, x);
        output.state[ix.theta_filter + 4 * k..][..4].copy_from_slice(&fs);
        let h = ix.theta_history + 2 * k;
        let (back1, back2) = (S::select(started, st[h], y), S::select(started, st[h + 1], y));
        output.state[h] = y;
        output.state[h + 1] = back1;
        scratch.theta[k] = y;
        let difference = (y - back2) / two_t;
        scratch.theta_dot[k] = S::select(m[ix.m_theta_dot_measured], m[ix.m_theta_dot + k], difference);
    }
    let h = l.hydraulic;
    for j in 0..scratch.pressures.len() {
        let x = match j {
            j if j < h => m[ix.m_pressure_a + j],
            j if j < 2 * h => m[ix.m_pressure_b + j - h],
            j if j == 2 * h => m[ix.m_supply],
            _ => m[ix.m_return],
        };
        let mut fs = filter_state(started, st, ix.pressure_filter + 4 * j, x);
        scratch.pressures[j] = filter::step(&coef, &mut fs, x);
        output.state[ix.pressure_filter + 4 * j..][..4].copy_from_slice(&fs);
    }

    // Measured kinematics at (θ, θ̇, 0) (§2.1).
    let measured = Input {
        theta: &scratch.theta,
        theta_dot: &scratch.theta_dot,
        theta_ddot: &scratch.zeros,
        wrench: Force::zero(),
    };
    closure::close_loops(&plan.mech, &measured, &mut scratch.ws);
    kinematics::forward(&plan.mech, &mut scratch.ws);

    required::required_rates(plan, scratch, input);

    // V_r and dV_r/dt (§2.3): the recursion on duals, θ = (θ, θ̇), θ̇ = (θ̇_r, θ̈_r).
    for k in 0..l.coordinates {
        scratch.dual_theta[k] = Dual::new(scratch.theta[k], scratch.theta_dot[k]);
        scratch.dual_rate[k] = Dual::new(scratch.theta_r[k], scratch.theta_r_dot[k]);
    }
    let dual_input = Input {
        theta: &scratch.dual_theta,
        theta_dot: &scratch.dual_rate,
        theta_ddot: &scratch.dual_zeros,
        wrench: Force::zero(),
    };
    closure::close_loops(&plan.dual, &dual_input, &mut scratch.required);
    kinematics::forward(&plan.dual, &mut scratch.required);

    required::bodies(plan, scratch, input, output);
    // The required force recursion (§2.5) on F*_r, free motion (ᴰF_r = 0).
    dynamics::backward(&plan.mech, Force::zero(), &mut scratch.ws);

    let cmd = &mut *output.command;
    cmd[ix.c_force..][..l.cylinders].copy_from_slice(&scratch.ws.actuator);
    cmd[ix.c_torque..][..l.drives].copy_from_slice(&scratch.ws.torque);
    cmd[ix.c_theta_dot..][..l.coordinates].copy_from_slice(&scratch.theta_r);
    actuators(plan, scratch, input, output);
}

/// The actuator level (§2.6) of every cylinder with hydraulic control: [`actuator::tick`] on
/// the state slots (a fresh controller's estimates from the config's initial values, its
/// signals and friction states zero), the valve command into the command.
fn actuators<S: Scalar>(
    plan: &ControlPlan<S>,
    scratch: &ControlScratch<S>,
    input: &StepInput<'_, S>,
    output: &mut StepOutput<'_, S>,
) {
    let (ix, h) = (&plan.index, plan.layout.hydraulic);
    let (cfg, st) = (input.config, input.state);
    let started = st[ix.started];
    let fresh = |at: usize, initial: S| S::select(started, st[at], initial);
    let estimate = |est: usize, init: usize, k: usize| fresh(est + k, cfg[init + k]);
    let signal = |at: usize, k: usize| fresh(at + k, S::zero());
    let p = &scratch.pressures;
    for j in 0..h.min(plan.cylinders.len()) {
        let gains = CylinderGains {
            position_gain: cfg[ix.position_gain + j],
            force_gain: cfg[ix.force_gain + j],
            hydraulic: adaptation(cfg, [ix.hydraulic_rate, ix.hydraulic_lower, ix.hydraulic_upper], j),
            valve: adaptation(cfg, [ix.valve_rate, ix.valve_lower, ix.valve_upper], j),
            friction: adaptation(cfg, [ix.friction_rate, ix.friction_lower, ix.friction_upper], j),
            friction_compensation: cfg[ix.friction_compensation + j],
            force_rate_filter: array(cfg, ix.force_rate_filter),
            half_period: cfg[ix.sample_time] * S::lit(0.5),
            adapt: cfg[ix.adapt],
        };
        let mut state = CylinderState {
            hydraulic: std::array::from_fn(|k| {
                estimate(ix.hydraulic_estimate + 4 * j, ix.hydraulic_initial + 4 * j, k)
            }),
            hydraulic_signal: std::array::from_fn(|k| signal(ix.hydraulic_signal + 4 * j, k)),
            valve: std::array::from_fn(|k| estimate(ix.valve_estimate + 4 * j, ix.valve_initial + 4 * j, k)),
            valve_signal: std::array::from_fn(|k| signal(ix.valve_signal + 4 * j, k)),
            friction: std::array::from_fn(|k| {
                estimate(ix.friction_estimate + 7 * j, ix.friction_initial + 7 * j, k)
            }),
            friction_signal: std::array::from_fn(|k| signal(ix.friction_signal + 7 * j, k)),
            friction_state: std::array::from_fn(|k| signal(ix.friction_state + 2 * j, k)),
            // The tick starts these at rest itself when `started` = 0.
            force_history: array(st, ix.force_history + 2 * j),
            force_rate_filter: array(st, ix.force_rate_state + 4 * j),
        };
        let stroke = scratch.ws.stroke[j];
        let tick_input = ActuatorInput {
            required_force: scratch.ws.actuator[j],
            required_rate: scratch.required.stroke[j].vel.re,
            stroke: stroke.pos,
            rate: stroke.vel,
            pressures: Pressures { a: p[j], b: p[h + j], supply: p[2 * h], ret: p[2 * h + 1] },
            started,
        };
        let (u, _) = actuator::tick(&plan.cylinders[j], &gains, &tick_input, &mut state);
        output.command[ix.c_valve + j] = u;
        let out = &mut *output.state;
        out[ix.hydraulic_estimate + 4 * j..][..4].copy_from_slice(&state.hydraulic);
        out[ix.hydraulic_signal + 4 * j..][..4].copy_from_slice(&state.hydraulic_signal);
        out[ix.valve_estimate + 4 * j..][..4].copy_from_slice(&state.valve);
        out[ix.valve_signal + 4 * j..][..4].copy_from_slice(&state.valve_signal);
        out[ix.friction_estimate + 7 * j..][..7].copy_from_slice(&state.friction);
        out[ix.friction_signal + 7 * j..][..7].copy_from_slice(&state.friction_signal);
        out[ix.friction_state + 2 * j..][..2].copy_from_slice(&state.friction_state);
        out[ix.force_history + 2 * j..][..2].copy_from_slice(&state.force_history);
        out[ix.force_rate_state + 4 * j..][..4].copy_from_slice(&state.force_rate_filter);
    }
}

/// Row `j` of the rate, lower and upper config slots at `at`.
fn adaptation<S: Scalar, const N: usize>(cfg: &[S], at: [usize; 3], j: usize) -> Adaptation<S, N> {
    Adaptation {
        rate: array(cfg, at[0] + N * j),
        lower: array(cfg, at[1] + N * j),
        upper: array(cfg, at[2] + N * j),
    }
}
