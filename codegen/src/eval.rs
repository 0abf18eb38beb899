//! The generic evaluator: the recursion of [`crate::vdc`] in `f64`, reading the model at run time.
//!
//! The model's numbers are converted once in [`Evaluator::new`]; [`Evaluator::evaluate`] then
//! allocates nothing. This is the baseline the generated code is measured against.

use crate::model::Model;
use crate::spatial::Force;
use crate::vdc::{self, Input, Mechanism, Workspace};

/// Why a state cannot be evaluated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum EvalError {
    /// An input slice has the wrong length.
    #[error("{what} has {got} values, the model has {expected}")]
    Length {
        /// Which input.
        what: &'static str,
        /// Its length.
        got: usize,
        /// The number of coordinates.
        expected: usize,
    },
    /// An input is NaN or infinite.
    #[error("{what}[{index}] is not finite ({value})")]
    NonFinite {
        /// Which input.
        what: &'static str,
        /// Index in it.
        index: usize,
        /// The value.
        value: f64,
    },
    /// The configuration drives a cylinder outside its stroke.
    #[error("cylinder `{cylinder}` stroke {stroke:.6} m is outside [0, {max}] m")]
    StrokeOutOfRange {
        /// Cylinder name.
        cylinder: String,
        /// The stroke the configuration needs.
        stroke: f64,
        /// The cylinder's stroke.
        max: f64,
    },
    /// The link has crossed the line from the cylinder pivot to its joint: the triangle is
    /// assembled the other way round than at home (a configuration the machine cannot reach
    /// without passing through a singular one).
    #[error("cylinder `{cylinder}`: the configuration is on the other assembly branch of its triangle (sin q = {sin:.3e}, home has the opposite sign)")]
    Branch {
        /// Cylinder name.
        cylinder: String,
        /// Sine of the joint angle.
        sin: f64,
    },
    /// The rod is aligned with the link: the cylinder cannot turn it.
    #[error("cylinder `{cylinder}` is singular: its rod is aligned with the link (sin q = {sin:.2e})")]
    Singular {
        /// Cylinder name.
        cylinder: String,
        /// Sine of the rod-tip angle.
        sin: f64,
    },
}

use crate::vdc::domain::{SINGULAR_SIN, STROKE_TOLERANCE};

/// The generic evaluator of one model.
#[derive(Debug, Clone)]
pub struct Evaluator {
    model: Model,
    mech: Mechanism<f64>,
    ws: Workspace<f64>,
}

impl Evaluator {
    /// Prepares the evaluator: model constants converted and the workspace sized once.
    pub fn new(model: Model) -> Self {
        let mech = Mechanism::new(&model, &mut |v| v);
        let ws = Workspace::new(&mech);
        Evaluator { model, mech, ws }
    }

    /// The model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The model's numbers as the recursion reads them.
    pub fn mechanism(&self) -> &Mechanism<f64> {
        &self.mech
    }

    /// Sets the runtime parameters ([`Model::parameter_names`] order: per runtime body its mass,
    /// centre of mass and inertia by rows); the model's values until then.
    pub fn set_parameters(&mut self, values: &[f64]) -> Result<(), EvalError> {
        let expected = crate::model::PARAMETERS_PER_BODY * self.model.runtime_bodies.len();
        if values.len() != expected {
            return Err(EvalError::Length { what: "parameters", got: values.len(), expected });
        }
        check_finite("parameters", values)?;
        self.mech.set_body_parameters(&self.model.runtime_bodies, values);
        Ok(())
    }

    /// Every intermediate and result of the last evaluation.
    pub fn workspace(&self) -> &Workspace<f64> {
        &self.ws
    }

    /// Cylinder forces of the last evaluation, N, in model order.
    pub fn actuator_forces(&self) -> &[f64] {
        &self.ws.actuator
    }

    /// Drive torques of the last evaluation, N·m, in model order.
    pub fn actuator_torques(&self) -> &[f64] {
        &self.ws.torque
    }

    /// Evaluates a state: coordinates, rates, accelerations (model order, rad and m) and the
    /// wrench `[fx, fy, fz, mx, my, mz]` the end effector exerts on its environment, in the
    /// end-effector frame.
    pub fn evaluate(
        &mut self,
        theta: &[f64],
        theta_dot: &[f64],
        theta_ddot: &[f64],
        wrench: &[f64; 6],
    ) -> Result<(), EvalError> {
        let n = self.model.coordinates.len();
        for (what, v) in [("theta", theta), ("theta_dot", theta_dot), ("theta_ddot", theta_ddot)] {
            if v.len() != n {
                return Err(EvalError::Length { what, got: v.len(), expected: n });
            }
            check_finite(what, v)?;
        }
        check_finite("wrench", wrench)?;
        let input = Input { theta, theta_dot, theta_ddot, wrench: Force::from_array(*wrench) };
        vdc::closure::close_loops(&self.mech, &input, &mut self.ws);
        self.check_domain()?;
        vdc::kinematics::forward(&self.mech, &mut self.ws);
        vdc::dynamics::net_forces(&self.mech, &mut self.ws, None);
        vdc::dynamics::backward(&self.mech, input.wrench, &mut self.ws);
        Ok(())
    }

    fn check_domain(&self) -> Result<(), EvalError> {
        for (c, s) in self.model.cylinders.iter().zip(&self.ws.stroke) {
            if !(s.pos >= -STROKE_TOLERANCE && s.pos <= c.stroke + STROKE_TOLERANCE) {
                return Err(EvalError::StrokeOutOfRange {
                    cylinder: c.name.clone(),
                    stroke: s.pos,
                    max: c.stroke,
                });
            }
        }
        for t in &self.mech.triangles {
            let sin = self.ws.vars[t.vars[0].0].sin;
            if sin * t.branch <= 0.0 {
                return Err(EvalError::Branch {
                    cylinder: self.model.cylinders[t.cylinder].name.clone(),
                    sin,
                });
            }
        }
        for t in &self.mech.triangles {
            let sin = self.ws.vars[t.vars[2].0].sin;
            if sin.abs() < SINGULAR_SIN {
                return Err(EvalError::Singular {
                    cylinder: self.model.cylinders[t.cylinder].name.clone(),
                    sin,
                });
            }
        }
        Ok(())
    }
}

fn check_finite(what: &'static str, v: &[f64]) -> Result<(), EvalError> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(EvalError::NonFinite { what, index, value: v[index] }),
        None => Ok(()),
    }
}
