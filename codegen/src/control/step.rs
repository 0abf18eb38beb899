//! One controller tick (vdc-control.md §1), generic over [`Scalar`].
//!
//! The tick reads the flat groups of [`super::layout::ControlLayout`] and writes the next state and the
//! command. It branches only on structure (the mode, the model's shape, Analytic or Difference
//! dV_r/dt), never on a value: every saturation and switch is a [`Scalar`] choice, so the same
//! code traced on the symbolic scalar is the generated `control_step_*`, bit-identical to the
//! generic controller. Nothing is allocated after [`ControlScratch::new`].

use super::actuator::{self, ActuatorInput, Adaptation, CylinderGains, CylinderState};
use super::filter;
use super::layout::Mode;
pub(crate) use super::plan::{array, filter_state};
pub use super::plan::{ControlPlan, ControlScratch, Index, StepInput, StepOutput};
use super::required;
use crate::dual::Dual;
use crate::hydraulics::Pressures;
use crate::scalar::Scalar;
use crate::spatial::Force;
use crate::vdc::{closure, dynamics, kinematics, Input};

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
    coordinate_filters(plan, scratch, input, output);
    pressure_filters(plan, scratch, input, output);
    measured_kinematics(plan, scratch);
    required::required_rates(plan, scratch, input);
    tick(plan, scratch, input, output);
}

/// The mode's part of a tick, up to the required rates: the coordinates' input filters and θ̇,
/// the measured kinematics when the mode needs them (Cartesian: the end effector's position),
/// θ̇_r and θ̈_r into the scratch. [`step`] is this, the pressure filters and the rest of the tick (the
/// generated code runs [`shared_tick`] after it, shared by both modes).
pub fn rates<S: Scalar>(
    plan: &ControlPlan<S>,
    scratch: &mut ControlScratch<S>,
    input: &StepInput<'_, S>,
    output: &mut StepOutput<'_, S>,
) {
    coordinate_filters(plan, scratch, input, output);
    if plan.layout.mode == Mode::Cartesian {
        measured_kinematics(plan, scratch);
    }
    required::required_rates(plan, scratch, input);
}

/// What both modes share after their required rates, from θ, θ̇, θ̇_r and θ̈_r in the scratch
/// (set by [`rates`]): the pressure filters, the measured kinematics and the rest of the tick. The same
/// operations as [`step`]'s, in the same order for each value, so the same bits.
pub fn shared_tick<S: Scalar>(
    plan: &ControlPlan<S>,
    scratch: &mut ControlScratch<S>,
    input: &StepInput<'_, S>,
    output: &mut StepOutput<'_, S>,
) {
    pressure_filters(plan, scratch, input, output);
    measured_kinematics(plan, scratch);
    tick(plan, scratch, input, output);
}

/// Input filters of the coordinates (§1 item 2) and θ̇ (§2.1: measured, or the two-sample
/// difference of the filtered θ).
fn coordinate_filters<S: Scalar>(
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
}

/// Input filters of the pressures (§1 item 2): pa per cylinder, pb per cylinder, pS, pR.
fn pressure_filters<S: Scalar>(
    plan: &ControlPlan<S>,
    scratch: &mut ControlScratch<S>,
    input: &StepInput<'_, S>,
    output: &mut StepOutput<'_, S>,
) {
    let ix = &plan.index;
    let (cfg, st, m) = (input.config, input.state, input.measurement);
    let started = st[ix.started];
    let coef: [S; 5] = array(cfg, ix.input_filter);
    let h = plan.layout.hydraulic;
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
}

/// Measured kinematics at (θ, θ̇, 0) (§2.1) into `scratch.ws`.
fn measured_kinematics<S: Scalar>(plan: &ControlPlan<S>, scratch: &mut ControlScratch<S>) {
    let measured = Input {
        theta: &scratch.theta,
        theta_dot: &scratch.theta_dot,
        theta_ddot: &scratch.zeros,
        wrench: Force::zero(),
    };
    closure::close_loops(&plan.mech, &measured, &mut scratch.ws);
    kinematics::forward(&plan.mech, &mut scratch.ws);
}

/// The tick after the required rates: V_r and dV_r/dt (§2.3), F*_r and adaptation (§2.4), the
/// force recursion on F*_r (§2.5), the command and the actuator level (§2.6).
fn tick<S: Scalar>(
    plan: &ControlPlan<S>,
    scratch: &mut ControlScratch<S>,
    input: &StepInput<'_, S>,
    output: &mut StepOutput<'_, S>,
) {
    let (ix, l) = (&plan.index, &plan.layout);
    output.state[ix.started] = S::one();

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
