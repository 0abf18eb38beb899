//! One controller tick (vdc-control.md §1), generic over [`Scalar`].
//!
//! The tick reads the flat groups of [`ControlLayout`] and writes the next state and the
//! command. It branches only on structure (the mode, the model's shape, Analytic or Difference
//! dV_r/dt), never on a value: every saturation and switch is a [`Scalar`] choice, so the same
//! code traced on the symbolic scalar is the generated `control_step_*`, bit-identical to the
//! generic controller. Nothing is allocated after [`ControlScratch::new`].

use super::layout::{ControlLayout, Group, Mode};
use super::required::{self, CartesianScratch, CartesianTarget};
use super::{adapt, filter};
use crate::dual::Dual;
use crate::model::Model;
use crate::scalar::Scalar;
use crate::spatial::{Force, Motion};
use crate::vdc::regressor::{vdc_columns, VDC_PARAMETERS};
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
}

impl<S: Scalar> ControlPlan<S> {
    /// The plan of `model`'s controller in `mode` (constants as [`Scalar::lit`] or named).
    pub fn new(model: &Model, mode: Mode) -> Self {
        let layout = ControlLayout::new(model, mode);
        ControlPlan {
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
fn filter_state<S: Scalar>(started: S, v: &[S], at: usize, x: S) -> [S; 4] {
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

    required_rates(plan, scratch, input);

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

    required_accelerations(plan, scratch, input, output);
    bodies(plan, scratch, input, output);
    // The required force recursion (§2.5) on F*_r, free motion (ᴰF_r = 0).
    dynamics::backward(&plan.mech, Force::zero(), &mut scratch.ws);

    let cmd = &mut *output.command;
    cmd[ix.c_force..][..l.cylinders].copy_from_slice(&scratch.ws.actuator);
    cmd[ix.c_torque..][..l.drives].copy_from_slice(&scratch.ws.torque);
    cmd[ix.c_theta_dot..][..l.coordinates].copy_from_slice(&scratch.theta_r);
    actuators(plan, input, output);
}

/// The actuator level (§2.6), per cylinder with hydraulic control: valve command and the
/// actuator estimates. (Until the per-cylinder tick lands: valves 0, the actuator state kept.)
fn actuators<S: Scalar>(plan: &ControlPlan<S>, input: &StepInput<'_, S>, output: &mut StepOutput<'_, S>) {
    let (ix, l) = (&plan.index, &plan.layout);
    for slot in l.slots(Group::State).skip_while(|s| s.name != "hydraulic_estimate") {
        output.state[slot.range()].copy_from_slice(&input.state[slot.range()]);
    }
    for u in &mut output.command[ix.c_valve..][..l.hydraulic] {
        *u = S::zero();
    }
}

/// θ̇_r and θ̈_r of the mode (§2.2) into the scratch.
fn required_rates<S: Scalar>(
    plan: &ControlPlan<S>,
    scratch: &mut ControlScratch<S>,
    input: &StepInput<'_, S>,
) {
    let (ix, n) = (&plan.index, plan.layout.coordinates);
    let (cfg, r) = (input.config, input.reference);
    match plan.layout.mode {
        Mode::Joint => required::joint(
            &cfg[ix.joint_gain..][..n],
            &scratch.theta,
            &scratch.theta_dot,
            &r[ix.r_theta..][..n],
            &r[ix.r_theta_dot..][..n],
            &r[ix.r_theta_ddot..][..n],
            &mut scratch.theta_r,
            &mut scratch.theta_r_dot,
        ),
        Mode::Cartesian => {
            let target = CartesianTarget {
                position: array(r, ix.r_position),
                velocity: array(r, ix.r_velocity),
                acceleration: array(r, ix.r_acceleration),
                gain: array(cfg, ix.cartesian_gain),
                axes: array(cfg, ix.cartesian_axes),
                damping: cfg[ix.cartesian_damping],
            };
            required::jacobian(&plan.dual, &mut scratch.cartesian, &scratch.theta, &scratch.theta_dot);
            let p = scratch.ws.world_pos[plan.mech.end_effector];
            required::cartesian(
                &mut scratch.cartesian,
                &target,
                &p,
                &scratch.theta_dot,
                &mut scratch.theta_r,
                &mut scratch.theta_r_dot,
            );
        }
    }
}

/// `dV_r/dt` per body into `scratch.body_acc`: the duals' tangent (Analytic), or the published
/// `LPF[(V_r[k] − V_r[k−2])/(2T)]` (Difference, §2.4).
fn required_accelerations<S: Scalar>(
    plan: &ControlPlan<S>,
    scratch: &mut ControlScratch<S>,
    input: &StepInput<'_, S>,
    output: &mut StepOutput<'_, S>,
) {
    let ix = &plan.index;
    let (cfg, st) = (input.config, input.state);
    let started = st[ix.started];
    let two_t = cfg[ix.sample_time] + cfg[ix.sample_time];
    let coef: [S; 5] = array(cfg, ix.acceleration_filter);
    for (k, b) in plan.mech.bodies.iter().enumerate() {
        let v = scratch.required.vel[b.frame];
        let tangent = Motion { lin: v.lin.map(|x| x.eps), ang: v.ang.map(|x| x.eps) };
        if !plan.layout.difference {
            scratch.body_acc[k] = tangent;
            continue;
        }
        let value = [v.lin.x.re, v.lin.y.re, v.lin.z.re, v.ang.x.re, v.ang.y.re, v.ang.z.re];
        let mut acc = [S::zero(); 6];
        for (i, &x) in value.iter().enumerate() {
            let h = ix.velocity_history + 2 * (6 * k + i);
            let (back1, back2) = (S::select(started, st[h], x), S::select(started, st[h + 1], x));
            output.state[h] = x;
            output.state[h + 1] = back1;
            let d = (x - back2) / two_t;
            let f = ix.acceleration_state + 4 * (6 * k + i);
            let mut fs = filter_state(started, st, f, d);
            acc[i] = filter::step(&coef, &mut fs, d);
            output.state[f..][..4].copy_from_slice(&fs);
        }
        scratch.body_acc[k] = Motion {
            lin: nalgebra::Vector3::new(acc[0], acc[1], acc[2]),
            ang: nalgebra::Vector3::new(acc[3], acc[4], acc[5]),
        };
    }
}

/// Per body (§2.4): `Y_A`, `s = Y_Aᵀ(V_r − V)`, θ̂ by the clamped trapezoid (rate × adapt; θ̂[k]
/// uses s[k], as published), `F*_r = Y_A θ̂ + K_A(V_r − V)` into `scratch.ws.body_net`.
fn bodies<S: Scalar>(
    plan: &ControlPlan<S>,
    scratch: &mut ControlScratch<S>,
    input: &StepInput<'_, S>,
    output: &mut StepOutput<'_, S>,
) {
    let ix = &plan.index;
    let (cfg, st) = (input.config, input.state);
    let started = st[ix.started];
    let half_t = cfg[ix.sample_time] * S::lit(0.5);
    let adapt_on = cfg[ix.adapt];
    const P: usize = VDC_PARAMETERS;
    for (k, b) in plan.mech.bodies.iter().enumerate() {
        let f = b.frame;
        let dv = scratch.required.vel[f];
        let vr = Motion { lin: dv.lin.map(|x| x.re), ang: dv.ang.map(|x| x.re) };
        let v = scratch.ws.vel[f];
        let cols = vdc_columns(&v.ang, &vr, &scratch.body_acc[k], &scratch.ws.gravity[f]);
        let e = Motion { lin: vr.lin - v.lin, ang: vr.ang - v.ang }.to_array();
        let gain: [S; 6] = array(cfg, ix.body_gain + 6 * k);
        let mut net = [S::zero(); 6];
        for (i, col) in cols.iter().enumerate() {
            let y = col.to_array();
            let mut s = S::zero();
            for r in 0..6 {
                s += y[r] * e[r];
            }
            let at = P * k + i;
            let previous = S::select(started, st[ix.body_estimate + at], cfg[ix.body_initial + at]);
            let previous_signal = S::select(started, st[ix.body_signal + at], S::zero());
            let estimate = adapt::update(
                previous,
                s,
                previous_signal,
                cfg[ix.body_rate + at] * adapt_on,
                half_t,
                cfg[ix.body_lower + at],
                cfg[ix.body_upper + at],
            );
            output.state[ix.body_estimate + at] = estimate;
            output.state[ix.body_signal + at] = s;
            for r in 0..6 {
                net[r] += y[r] * estimate;
            }
        }
        for r in 0..6 {
            net[r] += gain[r] * e[r];
        }
        scratch.ws.body_net[k] = Force::from_array(net);
    }
}
