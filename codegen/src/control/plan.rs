//! What a controller tick works on: the plan of a model's controller (slot offsets, the
//! mechanism in the scalar type, the cylinders' constants), the scratch workspaces, the flat
//! input and output groups, and the two small readers every piece of the tick uses. Below
//! [`super::step`] and [`super::required`], which both build on it.

use super::actuator::CylinderConstants;
use super::filter;
use super::layout::{ControlLayout, Group, Mode};
use super::required::CartesianScratch;
use crate::dual::Dual;
use crate::hydraulics::{Chambers, FrictionConstants};
use crate::model::Model;
use crate::scalar::Scalar;
use crate::spatial::Motion;
use crate::vdc::{Mechanism, Workspace};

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
        let cylinders = model.cylinders[..layout.hydraulic]
            .iter()
            .filter_map(|c| {
                let friction = c
                    .friction
                    .map_or(FrictionConstants::PUBLISHED, |f| FrictionConstants::of(&f))
                    .map(S::lit);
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
    pub(crate) zeros: Vec<S>,
    pub(crate) dual_theta: Vec<Dual<S>>,
    pub(crate) dual_rate: Vec<Dual<S>>,
    pub(crate) dual_zeros: Vec<Dual<S>>,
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
