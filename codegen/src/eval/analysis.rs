//! The generic evaluator's derivatives, mass matrix, bias, forward dynamics and regressor:
//! [`crate::vdc::derivatives`] and [`crate::vdc::regressor`] in `f64`, every buffer sized once.

use super::{check_finite, EvalError, Evaluator};
use crate::inertial::{self, STANDARD_PARAMETERS, VDC_PARAMETERS};
use crate::spatial::Force;
use crate::vdc::derivatives::{self, Derivatives, DualWorkspace};
use crate::vdc::regressor;
use crate::vdc::{Input, Mechanism};
use nalgebra::DMatrix;

/// Buffers of the analyses, sized for one model.
#[derive(Debug, Clone)]
pub(super) struct Analysis {
    dual: DualWorkspace<f64>,
    derivatives: Derivatives<f64>,
    mass: DMatrix<f64>,
    factor: DMatrix<f64>,
    bias: Vec<f64>,
    theta_ddot: Vec<f64>,
    acceleration: Vec<f64>,
    regressor: DMatrix<f64>,
    vdc: Vec<[Force<f64>; VDC_PARAMETERS]>,
    vdc_parameters: Vec<f64>,
    wrench_part: Vec<f64>,
    parameters: Vec<f64>,
}

impl Analysis {
    pub(super) fn new(model: &crate::model::Model, mech: &Mechanism<f64>) -> Self {
        let n = mech.coordinate_count;
        let na = derivatives::actuator_count(mech);
        let cols = STANDARD_PARAMETERS * mech.bodies.len();
        let mut a = Analysis {
            dual: DualWorkspace::new(model),
            derivatives: Derivatives::new(mech),
            mass: DMatrix::zeros(n, n),
            factor: DMatrix::zeros(n, n),
            bias: vec![0.0; n],
            theta_ddot: vec![0.0; n],
            acceleration: vec![0.0; n],
            regressor: DMatrix::zeros(na, cols),
            vdc: vec![[Force::zero(); VDC_PARAMETERS]; mech.bodies.len()],
            vdc_parameters: mech
                .bodies
                .iter()
                .flat_map(|b| inertial::vdc_parameters(b.mass, &b.com, &b.inertia))
                .collect(),
            wrench_part: vec![0.0; na],
            parameters: vec![0.0; cols],
        };
        a.refresh_parameters(mech);
        a
    }

    /// Takes the evaluator's new runtime parameters (`values`, in
    /// [`crate::model::Model::parameter_names`] order) into the dual mechanism.
    pub(super) fn set_parameters(&mut self, bodies: &[usize], values: &[f64]) {
        self.dual.set_body_parameters(bodies, values);
    }

    /// `π` of the model's values.
    fn refresh_parameters(&mut self, mech: &Mechanism<f64>) {
        for (b, p) in mech.bodies.iter().zip(self.parameters.chunks_exact_mut(STANDARD_PARAMETERS)) {
            p.copy_from_slice(&inertial::standard_parameters(b.mass, &b.com, &b.inertia));
        }
    }
}

impl Evaluator {
    /// Evaluates a state (as [`Evaluator::evaluate`]) and the partial derivatives of the actuator
    /// outputs with respect to θ, θ̇ and θ̈, the actuator Jacobian `J`, the mass matrix
    /// `M = Jᵀ ∂a/∂θ̈` and the bias `h = Jᵀ a − M θ̈` (so `Jᵀ a = M θ̈ + h`).
    ///
    /// `3n` passes of the recursion on dual numbers; allocates nothing.
    pub fn evaluate_derivatives(
        &mut self,
        theta: &[f64],
        theta_dot: &[f64],
        theta_ddot: &[f64],
        wrench: &[f64; 6],
    ) -> Result<(), EvalError> {
        self.run(theta, theta_dot, theta_ddot, wrench)?;
        let input = Input { theta, theta_dot, theta_ddot, wrench: Force::from_array(*wrench) };
        let a = &mut self.analysis;
        derivatives::derivatives(&mut a.dual, &input, &mut a.derivatives);
        derivatives::mass_matrix(&a.derivatives.jacobian, &a.derivatives.d_theta_ddot, &mut a.mass);
        let nc = self.ws.actuator.len();
        let ws = &self.ws;
        let actuator = |k: usize| if k < nc { ws.actuator[k] } else { ws.torque[k - nc] };
        derivatives::bias(&a.derivatives.jacobian, &a.mass, actuator, theta_ddot, &mut a.bias);
        let d = &a.derivatives;
        for (what, m) in [
            ("d_actuators_d_theta", &d.d_theta),
            ("d_actuators_d_theta_dot", &d.d_theta_dot),
            ("d_actuators_d_theta_ddot", &d.d_theta_ddot),
            ("mass_matrix", &a.mass),
        ] {
            check_matrix(what, m)?;
        }
        check_result("bias", &a.bias)
    }

    /// The derivatives of the last [`Evaluator::evaluate_derivatives`].
    pub fn derivatives(&self) -> &Derivatives<f64> {
        &self.analysis.derivatives
    }

    /// The mass matrix `M(θ)` of the last [`Evaluator::evaluate_derivatives`], `[n × n]`.
    pub fn mass_matrix(&self) -> &DMatrix<f64> {
        &self.analysis.mass
    }

    /// The bias `h(θ, θ̇, wrench)` of the last [`Evaluator::evaluate_derivatives`].
    pub fn bias(&self) -> &[f64] {
        &self.analysis.bias
    }

    /// Forward dynamics: the accelerations θ̈ that the actuator outputs (cylinder forces in model
    /// order, then drive torques) and the end-effector wrench produce at θ, θ̇.
    ///
    /// The state's domain is checked on the way (the recursion is evaluated at θ̈ = 0, which
    /// leaves the workspace at that state; [`Evaluator::derivatives`] then holds `∂a/∂θ̈` and
    /// `J`, which do not depend on θ̈). A result that is not finite is an error.
    pub fn forward_dynamics(
        &mut self,
        theta: &[f64],
        theta_dot: &[f64],
        actuators: &[f64],
        wrench: &[f64; 6],
    ) -> Result<&[f64], EvalError> {
        let na = self.analysis.wrench_part.len();
        if actuators.len() != na {
            return Err(EvalError::Length { what: "actuators", got: actuators.len(), expected: na });
        }
        check_finite("actuators", actuators)?;
        let zeros = std::mem::take(&mut self.analysis.theta_ddot);
        let checked = self.run(theta, theta_dot, &zeros, wrench);
        let input = Input { theta, theta_dot, theta_ddot: &zeros, wrench: Force::from_array(*wrench) };
        let a = &mut self.analysis;
        if checked.is_ok() {
            let (d, f, out) = (&mut a.derivatives, &mut a.factor, &mut a.acceleration);
            derivatives::forward_dynamics(&mut a.dual, &input, actuators, d, f, out);
        }
        a.theta_ddot = zeros;
        checked?;
        check_result("theta_ddot", &a.acceleration)?;
        Ok(&self.analysis.acceleration)
    }

    /// Evaluates a state and the identification regressor: `a = Y π + a_wrench` with `π` the
    /// [`crate::inertial::STANDARD_PARAMETERS`] standard parameters of every body (model
    /// order).
    pub fn evaluate_regressor(
        &mut self,
        theta: &[f64],
        theta_dot: &[f64],
        theta_ddot: &[f64],
        wrench: &[f64; 6],
    ) -> Result<(), EvalError> {
        self.run(theta, theta_dot, theta_ddot, wrench)?;
        let a = &mut self.analysis;
        regressor::regressor(
            &self.mech,
            Force::from_array(*wrench),
            &mut self.ws,
            &mut a.regressor,
            &mut a.wrench_part,
        );
        regressor::vdc_body_regressors(&self.mech, &self.ws, &mut a.vdc);
        check_matrix("regressor", &a.regressor)?;
        for (b, cols) in a.vdc.iter().enumerate() {
            for (k, c) in cols.iter().enumerate() {
                let at = |i: usize| (b * 6 + i) * VDC_PARAMETERS + k;
                if let Some(i) = c.to_array().iter().position(|v| !v.is_finite()) {
                    return Err(EvalError::from(super::DomainError::NonFiniteResult {
                        what: "vdc_regressor",
                        index: at(i),
                    }));
                }
            }
        }
        check_result("regressor_wrench_part", &a.wrench_part)
    }

    /// The VDC regressor `Y_A` of every body (model order) at the measured motion of the last
    /// [`Evaluator::evaluate_regressor`] (`V_r = V`), column by column
    /// ([`crate::vdc::regressor::vdc_columns`]).
    pub fn vdc_regressor(&self) -> &[[Force<f64>; VDC_PARAMETERS]] {
        &self.analysis.vdc
    }

    /// The model's 13 VDC parameters `θ_A` of every body (model order, concatenated).
    pub fn vdc_parameters(&self) -> &[f64] {
        &self.analysis.vdc_parameters
    }

    /// `Y` of the last [`Evaluator::evaluate_regressor`], `[actuators × 10·bodies]`.
    pub fn regressor(&self) -> &DMatrix<f64> {
        &self.analysis.regressor
    }

    /// `a_wrench` of the last [`Evaluator::evaluate_regressor`]: the outputs of the massless
    /// mechanism under the wrench.
    pub fn regressor_wrench_part(&self) -> &[f64] {
        &self.analysis.wrench_part
    }

    /// The model's standard parameters `π` (10 per body, model order), at the model file's values
    /// (runtime parameters set later are not applied, as in the generated
    /// `REGRESSOR_PARAMETERS`).
    pub fn regressor_parameters(&self) -> &[f64] {
        &self.analysis.parameters
    }
}

/// A result that is not a number is an error, never an answer.
fn check_result(what: &'static str, v: &[f64]) -> Result<(), EvalError> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(EvalError::from(super::DomainError::NonFiniteResult { what, index })),
        None => Ok(()),
    }
}

/// [`check_result`] of a matrix, the index row-major (as the generated code's nested arrays).
fn check_matrix(what: &'static str, m: &DMatrix<f64>) -> Result<(), EvalError> {
    match m.as_slice().iter().position(|x| !x.is_finite()) {
        Some(p) => Err(EvalError::from(super::DomainError::NonFiniteResult {
            what,
            index: (p % m.nrows()) * m.ncols() + p / m.nrows(),
        })),
        None => Ok(()),
    }
}
