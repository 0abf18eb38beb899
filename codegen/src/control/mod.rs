//! The VDC controller (vdc-control.md §1–§2.6), written once over any [`Scalar`]:
//! in `f64` it is the generic controller ([`crate::eval::control`]), traced on the symbolic
//! scalar it is the generated `control_step_*`, bit-identically.
//!
//! - [`layout`]: the flat inputs and outputs of one tick (config, state, measurement, reference,
//!   command), the one contract between the generic controller and the emitter;
//! - [`plan`]: what a tick works on (the model's plan, scratch workspaces, input and output
//!   groups);
//! - [`step`]: one tick: filters, measured kinematics, required rates (§2.2), `V_r` and
//!   `dV_r/dt` (§2.3), `F*_r` and adaptation (§2.4), the force recursion on `F*_r` (§2.5), the
//!   actuator level (§2.6);
//! - [`required`]: the required joint rates of both modes (§2.2) and the Cartesian Jacobian;
//! - [`checks`]: the fail-safe rule and the typed [`checks::ControlError`];
//! - [`power`]: the virtual power flows `p = (V_r − V)ᵀ(F_r − F)` (§2.4);
//! - [`filter`], [`adapt`], [`actuator`]: the filters, the clamped trapezoidal adaptation and
//!   one cylinder's actuator-level tick.
//!
//! [`Scalar`]: crate::scalar::Scalar

pub mod actuator;
pub mod adapt;
pub mod checks;
pub mod filter;
pub mod layout;
pub mod plan;
pub mod power;
pub mod required;
pub mod step;
