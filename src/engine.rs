//! One interface over the two ways vdcgen evaluates a model: the generic evaluator (reads the
//! model at run time) and the generated code (compiled for one model).
//!
//! Callers and tests hold a `dyn Engine` and switch with `--engine`.
//!
//! ```
//! use vdcgen::codegen::model::Model;
//! use vdcgen::engine::{Engine, GeneratedEngine, GenericEngine};
//!
//! let model = Model::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/model.yaml")).unwrap();
//! let mut engines: Vec<Box<dyn Engine>> = vec![
//!     Box::new(GenericEngine::new(model.clone())),
//!     Box::new(GeneratedEngine::for_model(&model).unwrap()),
//! ];
//! let (theta, rates) = (model.home(), [0.1, -0.2, 0.05]);
//! for e in &mut engines {
//!     e.evaluate(&theta, &rates, &[0.0; 3], &[0.0; 6]).unwrap();
//! }
//! // Same recursion, same libm: the two engines agree to the bit.
//! assert_eq!(engines[0].actuator_forces(), engines[1].actuator_forces());
//! ```

pub mod control;

use vdcgen_codegen::eval::{EvalError, Evaluator};
use vdcgen_codegen::model::Model;
use vdcgen_codegen::vdc::derivatives::Wrt;

/// The generated code's error, for every generated model: the runtime's type, whose words
/// are the generic evaluator's (both write [`vdcgen_runtime::domain`]'s messages).
pub use vdcgen_runtime::DomainError;

/// Why an evaluation failed, whichever engine ran it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum EngineError {
    /// The state is outside the model's domain (or malformed), reported by the generic evaluator.
    #[error(transparent)]
    Generic(#[from] EvalError),
    /// The state is outside the model's domain, reported by generated code.
    #[error(transparent)]
    Generated(#[from] DomainError),
    /// The model given is not the one the generated code was built from.
    #[error(
        "model `{given}` (fingerprint {given_fp:#018x}) is not the model compiled into the generated \
         engine (`{compiled}`, {compiled_fp:#018x}); rebuild with VDCGEN_MODEL set to its absolute path (a relative one is read from the \
         generated crate's directory), or use --engine generic"
    )]
    ModelMismatch {
        /// Name of the model given.
        given: String,
        /// Its fingerprint.
        given_fp: u64,
        /// Name of the compiled model.
        compiled: String,
        /// Its fingerprint.
        compiled_fp: u64,
    },
    /// An input has the wrong number of values.
    #[error("{what} has {got} values, expected {expected}")]
    Length {
        /// Which input.
        what: &'static str,
        /// How many were given.
        got: usize,
        /// How many the model has.
        expected: usize,
    },
}

/// An evaluator of one model's VDC recursion.
pub trait Engine {
    /// `"generic"` or `"generated"`.
    fn name(&self) -> &'static str;
    /// Evaluates everything at a state (coordinates, rates, accelerations in model order; the
    /// wrench the end effector exerts on its environment, in its frame).
    fn evaluate(
        &mut self,
        theta: &[f64],
        theta_dot: &[f64],
        theta_ddot: &[f64],
        wrench: &[f64; 6],
    ) -> Result<(), EngineError>;
    /// Evaluates only what the cylinder forces need (other outputs are then stale).
    fn evaluate_forces(
        &mut self,
        theta: &[f64],
        theta_dot: &[f64],
        theta_ddot: &[f64],
        wrench: &[f64; 6],
    ) -> Result<(), EngineError>;
    /// Sets the runtime parameters (the model's `runtime_parameters`, 13 per body: mass, centre
    /// of mass, inertia by rows, in `Model::parameter_names` order); the model's values until
    /// then.
    fn set_parameters(&mut self, values: &[f64]) -> Result<(), EngineError>;
    /// Cylinder forces, N, model order.
    fn actuator_forces(&self) -> &[f64];
    /// Drive torques (directly driven joints), N·m, model order.
    fn actuator_torques(&self) -> &[f64];
    /// Cylinder strokes, m.
    fn strokes(&self) -> &[f64];
    /// Stroke rates, m/s.
    fn stroke_rates(&self) -> &[f64];
    /// Velocity `[v; ω]` of a frame in its coordinates.
    fn velocity(&self, frame: usize) -> [f64; 6];
    /// Time derivative of a frame's velocity coordinates.
    fn acceleration(&self, frame: usize) -> [f64; 6];
    /// Force `[f; m]` the parent side exerts on a frame, in its coordinates.
    fn force(&self, frame: usize) -> [f64; 6];
    /// World position of a frame's origin.
    fn position(&self, frame: usize) -> [f64; 3];
    /// World rotation of a frame (frame to world), by rows.
    fn rotation(&self, frame: usize) -> [[f64; 3]; 3];
    /// The ground's reaction on the base, world coordinates, about the world origin.
    fn base_reaction(&self) -> [f64; 6];

    /// Evaluates the derivatives of the actuator outputs, the actuator Jacobian, the mass
    /// matrix and the bias at a state (the other outputs are then stale).
    fn evaluate_derivatives(
        &mut self,
        theta: &[f64],
        theta_dot: &[f64],
        theta_ddot: &[f64],
        wrench: &[f64; 6],
    ) -> Result<(), EngineError>;
    /// `∂a/∂θ`, `∂a/∂θ̇` or `∂a/∂θ̈` of the last [`Engine::evaluate_derivatives`], row-major
    /// `[actuators × coordinates]` (actuators: cylinders, then drives).
    fn derivative(&self, wrt: Wrt) -> &[f64];
    /// `J = ∂(strokes, drive angles)/∂θ` of the last [`Engine::evaluate_derivatives`],
    /// row-major `[actuators × coordinates]`.
    fn actuator_jacobian(&self) -> &[f64];
    /// The mass matrix `M(θ)` of the last [`Engine::evaluate_derivatives`], row-major `[n × n]`.
    fn mass_matrix(&self) -> &[f64];
    /// The bias `h` of the last [`Engine::evaluate_derivatives`]: `Jᵀ a = M θ̈ + h`.
    fn bias(&self) -> &[f64];
    /// Forward dynamics: θ̈ from θ, θ̇, the actuator outputs (cylinder forces, then drive
    /// torques) and the wrench.
    fn forward_dynamics(
        &mut self,
        theta: &[f64],
        theta_dot: &[f64],
        actuators: &[f64],
        wrench: &[f64; 6],
    ) -> Result<&[f64], EngineError>;
    /// Evaluates the identification regressor at a state: `a = Y π + a_wrench`.
    fn evaluate_regressor(
        &mut self,
        theta: &[f64],
        theta_dot: &[f64],
        theta_ddot: &[f64],
        wrench: &[f64; 6],
    ) -> Result<(), EngineError>;
    /// `Y` of the last [`Engine::evaluate_regressor`], row-major `[actuators × 10·bodies]`.
    fn regressor(&self) -> &[f64];
    /// `a_wrench` of the last [`Engine::evaluate_regressor`].
    fn regressor_wrench_part(&self) -> &[f64];
    /// The VDC regressor `Y_A` of every body at the measured motion of the last
    /// [`Engine::evaluate_regressor`], `[bodies × 6 × 13]` (rows `[f; m]`, columns the 13 VDC
    /// parameters).
    fn vdc_regressor(&self) -> &[f64];
    /// The model's 13 VDC parameters of every body, `[bodies × 13]`.
    fn vdc_parameters(&self) -> &[f64];
    /// The model's standard parameters `π` (10 per body, model order: m, m·c, inertia about
    /// the body frame's origin Ixx, Ixy, Iyy, Ixz, Iyz, Izz), at the model file's values.
    fn regressor_parameters(&self) -> &[f64];
}

/// Row-major copies of the generic evaluator's analysis matrices (nalgebra's are
/// column-major), sized once.
#[derive(Debug, Clone)]
struct RowMajor {
    derivative: [Vec<f64>; 3],
    jacobian: Vec<f64>,
    mass: Vec<f64>,
    regressor: Vec<f64>,
    vdc: Vec<f64>,
}

fn copy_row_major(m: &nalgebra::DMatrix<f64>, out: &mut [f64]) {
    for (k, v) in out.iter_mut().enumerate() {
        *v = m[(k / m.ncols(), k % m.ncols())];
    }
}

/// The generic evaluator behind [`Engine`].
#[derive(Debug, Clone)]
pub struct GenericEngine {
    ev: Evaluator,
    strokes: Vec<f64>,
    rates: Vec<f64>,
    rows: RowMajor,
}

impl GenericEngine {
    /// An engine for `model`.
    pub fn new(model: Model) -> Self {
        let (nc, n) = (model.cylinders.len(), model.coordinates.len());
        let na = nc + model.drives.len();
        let nr = na * vdcgen_codegen::inertial::STANDARD_PARAMETERS * model.bodies.len();
        let rows = RowMajor {
            derivative: [vec![0.0; na * n], vec![0.0; na * n], vec![0.0; na * n]],
            jacobian: vec![0.0; na * n],
            mass: vec![0.0; n * n],
            regressor: vec![0.0; nr],
            vdc: vec![0.0; model.bodies.len() * 6 * vdcgen_codegen::inertial::VDC_PARAMETERS],
        };
        GenericEngine { ev: Evaluator::new(model), strokes: vec![0.0; nc], rates: vec![0.0; nc], rows }
    }

    /// The underlying evaluator.
    pub fn evaluator(&self) -> &Evaluator {
        &self.ev
    }
}

impl Engine for GenericEngine {
    fn name(&self) -> &'static str {
        "generic"
    }

    fn evaluate(&mut self, t: &[f64], td: &[f64], tdd: &[f64], w: &[f64; 6]) -> Result<(), EngineError> {
        self.ev.evaluate(t, td, tdd, w)?;
        for (i, s) in self.ev.workspace().stroke.iter().enumerate() {
            self.strokes[i] = s.pos;
            self.rates[i] = s.vel;
        }
        Ok(())
    }

    fn evaluate_forces(
        &mut self,
        t: &[f64],
        td: &[f64],
        tdd: &[f64],
        w: &[f64; 6],
    ) -> Result<(), EngineError> {
        // The generic evaluator has no cheaper path: it always runs the whole recursion.
        self.evaluate(t, td, tdd, w)
    }

    fn set_parameters(&mut self, values: &[f64]) -> Result<(), EngineError> {
        Ok(self.ev.set_parameters(values)?)
    }

    fn actuator_forces(&self) -> &[f64] {
        self.ev.actuator_forces()
    }

    fn actuator_torques(&self) -> &[f64] {
        self.ev.actuator_torques()
    }

    fn strokes(&self) -> &[f64] {
        &self.strokes
    }

    fn stroke_rates(&self) -> &[f64] {
        &self.rates
    }

    fn velocity(&self, frame: usize) -> [f64; 6] {
        self.ev.workspace().vel[frame].to_array()
    }

    fn acceleration(&self, frame: usize) -> [f64; 6] {
        self.ev.workspace().acc[frame].to_array()
    }

    fn force(&self, frame: usize) -> [f64; 6] {
        self.ev.workspace().force[frame].to_array()
    }

    fn position(&self, frame: usize) -> [f64; 3] {
        self.ev.workspace().world_pos[frame].into()
    }

    fn rotation(&self, frame: usize) -> [[f64; 3]; 3] {
        let r = self.ev.workspace().world_rot[frame];
        [
            [r[(0, 0)], r[(0, 1)], r[(0, 2)]],
            [r[(1, 0)], r[(1, 1)], r[(1, 2)]],
            [r[(2, 0)], r[(2, 1)], r[(2, 2)]],
        ]
    }

    fn base_reaction(&self) -> [f64; 6] {
        vdcgen_codegen::vdc::base_reaction(self.ev.mechanism(), self.ev.workspace()).to_array()
    }

    fn evaluate_derivatives(
        &mut self,
        t: &[f64],
        td: &[f64],
        tdd: &[f64],
        w: &[f64; 6],
    ) -> Result<(), EngineError> {
        self.ev.evaluate_derivatives(t, td, tdd, w)?;
        let d = self.ev.derivatives();
        for (m, out) in
            [&d.d_theta, &d.d_theta_dot, &d.d_theta_ddot].into_iter().zip(&mut self.rows.derivative)
        {
            copy_row_major(m, out);
        }
        copy_row_major(&d.jacobian, &mut self.rows.jacobian);
        copy_row_major(self.ev.mass_matrix(), &mut self.rows.mass);
        Ok(())
    }

    fn derivative(&self, wrt: Wrt) -> &[f64] {
        &self.rows.derivative[wrt as usize]
    }

    fn actuator_jacobian(&self) -> &[f64] {
        &self.rows.jacobian
    }

    fn mass_matrix(&self) -> &[f64] {
        &self.rows.mass
    }

    fn bias(&self) -> &[f64] {
        self.ev.bias()
    }

    fn forward_dynamics(
        &mut self,
        t: &[f64],
        td: &[f64],
        a: &[f64],
        w: &[f64; 6],
    ) -> Result<&[f64], EngineError> {
        Ok(self.ev.forward_dynamics(t, td, a, w)?)
    }

    fn evaluate_regressor(
        &mut self,
        t: &[f64],
        td: &[f64],
        tdd: &[f64],
        w: &[f64; 6],
    ) -> Result<(), EngineError> {
        self.ev.evaluate_regressor(t, td, tdd, w)?;
        copy_row_major(self.ev.regressor(), &mut self.rows.regressor);
        // Body, row, column: the generated `[[[f64; 13]; 6]; bodies]`.
        let cols = vdcgen_codegen::inertial::VDC_PARAMETERS;
        for (b, body) in self.ev.vdc_regressor().iter().enumerate() {
            for (k, c) in body.iter().enumerate() {
                for (i, v) in c.to_array().into_iter().enumerate() {
                    self.rows.vdc[(b * 6 + i) * cols + k] = v;
                }
            }
        }
        Ok(())
    }

    fn vdc_regressor(&self) -> &[f64] {
        &self.rows.vdc
    }

    fn vdc_parameters(&self) -> &[f64] {
        self.ev.vdc_parameters()
    }

    fn regressor(&self) -> &[f64] {
        &self.rows.regressor
    }

    fn regressor_wrench_part(&self) -> &[f64] {
        self.ev.regressor_wrench_part()
    }

    fn regressor_parameters(&self) -> &[f64] {
        self.ev.regressor_parameters()
    }
}

/// Implements [`Engine`] for the code generated from one model.
///
/// `generated_engine!(Name, module)` defines `pub struct Name` over the generated items in
/// `module` (the `vdcgen_generated` crate, or a module that `include!`s generated code).
#[macro_export]
macro_rules! generated_engine {
    ($name:ident, $m:ident) => {
        /// The generated code of one model behind [`Engine`]($crate::engine::Engine).
        #[derive(Debug, Clone)]
        pub struct $name {
            state: $m::State,
            solution: $m::Solution,
            derivatives: $m::Derivatives,
            regressor: $m::Regressor,
            accelerations: [f64; $m::COORDINATES],
        }

        impl $name {
            /// An engine for the compiled model.
            pub fn new() -> Self {
                const N: usize = $m::COORDINATES;
                const A: usize = $m::ACTUATORS;
                const P: usize = $m::REGRESSOR_PARAMETERS.len();
                $name {
                    state: $m::State::default(),
                    solution: $m::Solution::ZERO,
                    derivatives: $m::Derivatives {
                        d_theta: [[0.0; N]; A],
                        d_theta_dot: [[0.0; N]; A],
                        d_theta_ddot: [[0.0; N]; A],
                        actuator_jacobian: [[0.0; N]; A],
                        mass_matrix: [[0.0; N]; N],
                        bias: [0.0; N],
                    },
                    regressor: $m::Regressor {
                        matrix: [[0.0; P]; A],
                        wrench_part: [0.0; A],
                        vdc: [[[0.0; 13]; 6]; $m::VDC_PARAMETERS.len()],
                    },
                    accelerations: [0.0; N],
                }
            }

            /// Checks that `model` is the compiled one.
            pub fn for_model(
                model: &$crate::codegen::model::Model,
            ) -> Result<Self, $crate::engine::EngineError> {
                if model.fingerprint != $m::MODEL_FINGERPRINT {
                    return Err($crate::engine::EngineError::ModelMismatch {
                        given: model.name.clone(),
                        given_fp: model.fingerprint,
                        compiled: $m::MODEL_NAME.to_string(),
                        compiled_fp: $m::MODEL_FINGERPRINT,
                    });
                }
                Ok(Self::new())
            }

            /// The generated module's error (the runtime's [`DomainError`]($crate::engine::DomainError)) as an engine error.
            fn domain_error(e: $m::DomainError) -> $crate::engine::EngineError {
                $crate::engine::EngineError::Generated(e)
            }

            fn load(
                &mut self,
                t: &[f64],
                td: &[f64],
                tdd: &[f64],
                w: &[f64; 6],
            ) -> Result<(), $crate::engine::EngineError> {
                for (what, v) in [("theta", t), ("theta_dot", td), ("theta_ddot", tdd)] {
                    if v.len() != $m::COORDINATES {
                        return Err($crate::engine::EngineError::Length {
                            what,
                            got: v.len(),
                            expected: $m::COORDINATES,
                        });
                    }
                }
                self.state.theta.copy_from_slice(t);
                self.state.theta_dot.copy_from_slice(td);
                self.state.theta_ddot.copy_from_slice(tdd);
                self.state.wrench = *w;
                Ok(())
            }
        }

        impl Default for $name {
            fn default() -> Self {
                Self::new()
            }
        }

        impl $crate::engine::Engine for $name {
            fn name(&self) -> &'static str {
                "generated"
            }

            fn evaluate(
                &mut self,
                t: &[f64],
                td: &[f64],
                tdd: &[f64],
                w: &[f64; 6],
            ) -> Result<(), $crate::engine::EngineError> {
                self.load(t, td, tdd, w)?;
                $m::evaluate_into(&self.state, &mut self.solution).map_err(Self::domain_error)
            }

            fn evaluate_forces(
                &mut self,
                t: &[f64],
                td: &[f64],
                tdd: &[f64],
                w: &[f64; 6],
            ) -> Result<(), $crate::engine::EngineError> {
                self.load(t, td, tdd, w)?;
                self.solution.actuator_forces =
                    $m::cylinder_forces(&self.state).map_err(Self::domain_error)?;
                if $m::DRIVES > 0 {
                    self.solution.actuator_torques =
                        $m::drive_torques(&self.state).map_err(Self::domain_error)?;
                }
                Ok(())
            }

            fn set_parameters(&mut self, values: &[f64]) -> Result<(), $crate::engine::EngineError> {
                if values.len() != $m::PARAMETERS {
                    return Err($crate::engine::EngineError::Length {
                        what: "parameters",
                        got: values.len(),
                        expected: $m::PARAMETERS,
                    });
                }
                self.state.parameters.copy_from_slice(values);
                Ok(())
            }

            fn actuator_forces(&self) -> &[f64] {
                &self.solution.actuator_forces
            }

            fn actuator_torques(&self) -> &[f64] {
                &self.solution.actuator_torques
            }

            fn strokes(&self) -> &[f64] {
                &self.solution.strokes
            }

            fn stroke_rates(&self) -> &[f64] {
                &self.solution.stroke_rates
            }

            fn velocity(&self, frame: usize) -> [f64; 6] {
                self.solution.velocity[frame]
            }

            fn acceleration(&self, frame: usize) -> [f64; 6] {
                self.solution.acceleration[frame]
            }

            fn force(&self, frame: usize) -> [f64; 6] {
                self.solution.force[frame]
            }

            fn position(&self, frame: usize) -> [f64; 3] {
                self.solution.position[frame]
            }

            fn rotation(&self, frame: usize) -> [[f64; 3]; 3] {
                self.solution.rotation[frame]
            }

            fn base_reaction(&self) -> [f64; 6] {
                self.solution.base_reaction
            }

            fn evaluate_derivatives(
                &mut self,
                t: &[f64],
                td: &[f64],
                tdd: &[f64],
                w: &[f64; 6],
            ) -> Result<(), $crate::engine::EngineError> {
                self.load(t, td, tdd, w)?;
                self.derivatives = $m::derivatives(&self.state).map_err(Self::domain_error)?;
                Ok(())
            }

            fn derivative(&self, wrt: $crate::codegen::vdc::derivatives::Wrt) -> &[f64] {
                use $crate::codegen::vdc::derivatives::Wrt;
                let d = &self.derivatives;
                match wrt {
                    Wrt::Theta => d.d_theta.as_flattened(),
                    Wrt::ThetaDot => d.d_theta_dot.as_flattened(),
                    Wrt::ThetaDdot => d.d_theta_ddot.as_flattened(),
                }
            }

            fn actuator_jacobian(&self) -> &[f64] {
                self.derivatives.actuator_jacobian.as_flattened()
            }

            fn mass_matrix(&self) -> &[f64] {
                self.derivatives.mass_matrix.as_flattened()
            }

            fn bias(&self) -> &[f64] {
                &self.derivatives.bias
            }

            fn forward_dynamics(
                &mut self,
                t: &[f64],
                td: &[f64],
                a: &[f64],
                w: &[f64; 6],
            ) -> Result<&[f64], $crate::engine::EngineError> {
                self.load(t, td, &[0.0; $m::COORDINATES], w)?;
                let a: &[f64; $m::ACTUATORS] =
                    a.try_into().map_err(|_| $crate::engine::EngineError::Length {
                        what: "actuators",
                        got: a.len(),
                        expected: $m::ACTUATORS,
                    })?;
                self.accelerations = $m::forward_dynamics(&self.state, a).map_err(Self::domain_error)?;
                Ok(&self.accelerations)
            }

            fn evaluate_regressor(
                &mut self,
                t: &[f64],
                td: &[f64],
                tdd: &[f64],
                w: &[f64; 6],
            ) -> Result<(), $crate::engine::EngineError> {
                self.load(t, td, tdd, w)?;
                self.regressor = $m::regressor(&self.state).map_err(Self::domain_error)?;
                Ok(())
            }

            fn regressor(&self) -> &[f64] {
                self.regressor.matrix.as_flattened()
            }

            fn regressor_wrench_part(&self) -> &[f64] {
                &self.regressor.wrench_part
            }

            fn regressor_parameters(&self) -> &[f64] {
                &$m::REGRESSOR_PARAMETERS
            }

            fn vdc_regressor(&self) -> &[f64] {
                self.regressor.vdc.as_flattened().as_flattened()
            }

            fn vdc_parameters(&self) -> &[f64] {
                $m::VDC_PARAMETERS.as_flattened()
            }
        }
    };
}

generated_engine!(GeneratedEngine, vdcgen_generated);
