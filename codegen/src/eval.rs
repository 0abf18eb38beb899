//! The generic evaluator: the recursion of [`crate::vdc`] in `f64`, reading the model at run time.
//!
//! The model's numbers are converted once in [`Evaluator::new`]; [`Evaluator::evaluate`] then
//! allocates nothing. This is the baseline the generated code is measured against.

mod analysis;
pub mod control;

use crate::domain_rule::{self, CoordinateTest, Test};
use crate::model::Model;
use crate::spatial::Force;
use crate::vdc::domain::{self, Check, StrokeCoordinate};
use crate::vdc::{self, Input, Mechanism, Workspace};
use std::fmt;

/// The generic evaluator's refusal of a state outside the model's domain: the runtime's
/// [`vdcgen_runtime::DomainError`], which the generated code returns, from the one list of
/// [`crate::vdc::domain`] and in the same words, with the model's names as `String`s (the
/// evaluator reads its model at run time, so its names are not `&'static`).
pub type DomainError = vdcgen_runtime::DomainError<f64, String>;

/// Why a state cannot be evaluated.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum EvalError {
    /// An input slice has the wrong length.
    Length {
        /// Which input.
        what: &'static str,
        /// Its length.
        got: usize,
        /// The number of coordinates.
        expected: usize,
    },
    /// The state is outside the model's domain, or an output overflowed: exactly what the
    /// generated function returns for the same state (boxed: the names make it large, and
    /// every `Result` of the evaluator would carry its size).
    Domain(Box<DomainError>),
}

impl From<DomainError> for EvalError {
    fn from(e: DomainError) -> Self {
        EvalError::Domain(Box::new(e))
    }
}

impl EvalError {
    /// The error of a failed domain check on the cylinder named `name`, at coordinates `theta`.
    fn domain(check: &Check<f64>, model: &Model, strokes: &[StrokeCoordinate], theta: &[f64]) -> Self {
        let (cylinder, value) = (check.cylinder, check.value);
        let name = model.cylinders[cylinder].name.clone();
        EvalError::from(match check.test {
            Test::Stroke { max } => {
                let s = strokes[cylinder];
                DomainError::StrokeOutOfRange {
                    cylinder,
                    name,
                    stroke: value,
                    max,
                    coordinate: s.coordinate,
                    coordinate_name: model.coordinates[s.coordinate].name.clone(),
                    theta: theta[s.coordinate],
                    range: [s.range.0, s.range.1],
                    unit: s.unit,
                }
            }
            Test::Branch { .. } => DomainError::Branch { cylinder, name, sin: value },
            Test::Singular => DomainError::Singular { cylinder, name, sin: value },
        })
    }
}

impl fmt::Display for EvalError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            EvalError::Length { what, got, expected } => {
                write!(f, "{what} has {got} values, the model has {expected}")
            }
            EvalError::Domain(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for EvalError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            EvalError::Domain(e) => Some(e.as_ref()),
            EvalError::Length { .. } => None,
        }
    }
}

/// The generic evaluator of one model.
#[derive(Debug, Clone)]
pub struct Evaluator {
    model: Model,
    mech: Mechanism<f64>,
    ws: Workspace<f64>,
    analysis: analysis::Analysis,
    /// The runtime parameters in force (the model's until [`Evaluator::set_parameters`]), read
    /// when an overflowing output is blamed on an input.
    parameters: Vec<f64>,
    /// Per cylinder, the coordinate its stroke follows, named by a stroke error.
    strokes: Vec<StrokeCoordinate>,
    /// Per coordinate, the test of its range ([`domain::coordinate_tests`]).
    coordinates: Vec<CoordinateTest>,
}

impl Evaluator {
    /// Prepares the evaluator: model constants converted and the workspace sized once.
    pub fn new(model: Model) -> Self {
        let mech = Mechanism::new(&model);
        let ws = Workspace::new(&mech);
        let analysis = analysis::Analysis::new(&model, &mech);
        let parameters = model.default_parameters();
        let strokes = domain::stroke_coordinates(&model);
        let coordinates = domain::coordinate_tests(&model);
        Evaluator { model, mech, ws, analysis, parameters, strokes, coordinates }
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
        self.analysis.set_parameters(&self.model.runtime_bodies, values);
        self.parameters.clear();
        self.parameters.extend_from_slice(values);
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
    ///
    /// Cylinder forces and drive torques that are not finite are an error
    /// ([`vdcgen_runtime::DomainError::TooLarge`]), as in the generated code. The frame quantities of the
    /// workspace are not checked: every frame force feeds the actuator forces through the
    /// backward recursion, so an overflow there shows in them; what does not (the base
    /// reaction, the velocities of frames past the last actuator) is left as computed.
    pub fn evaluate(
        &mut self,
        theta: &[f64],
        theta_dot: &[f64],
        theta_ddot: &[f64],
        wrench: &[f64; 6],
    ) -> Result<(), EvalError> {
        self.run(theta, theta_dot, theta_ddot, wrench)?;
        for (result, values) in
            [("actuator_forces", &self.ws.actuator), ("actuator_torques", &self.ws.torque)]
        {
            if let Some(index) = values.iter().position(|v| !v.is_finite()) {
                let inputs = [theta_dot, theta_ddot, &wrench[..], &self.parameters];
                let blamed = domain_rule::largest_input(domain_rule::BLAMED_INPUTS.into_iter().zip(inputs));
                return Err(EvalError::from(match blamed {
                    Some((what, index, value)) => DomainError::TooLarge { what, index, value, result },
                    None => DomainError::NonFiniteResult { what: result, index },
                }));
            }
        }
        Ok(())
    }

    /// The recursion of [`Evaluator::evaluate`] without the check of its outputs (the analyses
    /// check their own results, as the generated ones do).
    fn run(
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
        // Before the loop closure: nothing is computed for a coordinate outside its range.
        self.check_coordinates(theta)?;
        let input = Input { theta, theta_dot, theta_ddot, wrench: Force::from_array(*wrench) };
        vdc::closure::close_loops(&self.mech, &input, &mut self.ws);
        self.check_domain(theta)?;
        vdc::kinematics::forward(&self.mech, &mut self.ws);
        vdc::dynamics::net_forces(&self.mech, &mut self.ws, None);
        vdc::dynamics::backward(&self.mech, input.wrench, &mut self.ws);
        Ok(())
    }

    /// The coordinate tests of [`domain::coordinate_tests`], first failure first.
    fn check_coordinates(&self, theta: &[f64]) -> Result<(), EvalError> {
        match self.coordinates.iter().zip(theta).position(|(t, &v)| t.fails(v)) {
            Some(k) => {
                let (c, t) = (&self.model.coordinates[k], self.coordinates[k]);
                Err(EvalError::from(DomainError::CoordinateOutOfRange {
                    coordinate: k,
                    name: c.name.clone(),
                    value: theta[k],
                    range: [t.min, t.max],
                    unit: domain::unit(c.kind),
                }))
            }
            None => Ok(()),
        }
    }

    /// The checks of [`domain::checks`] at coordinates `theta`, first failure first.
    fn check_domain(&self, theta: &[f64]) -> Result<(), EvalError> {
        match domain::checks(&self.mech, &self.ws).find(|c| c.test.fails(c.value)) {
            Some(c) => Err(EvalError::domain(&c, &self.model, &self.strokes, theta)),
            None => Ok(()),
        }
    }
}

fn check_finite(what: &'static str, v: &[f64]) -> Result<(), EvalError> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(EvalError::from(DomainError::NonFinite { what, index, value: v[index] })),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn evaluator() -> Evaluator {
        Evaluator::new(Model::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/../model.yaml")).unwrap())
    }

    /// The checks come in the documented order: three strokes, then two branches, then two
    /// rod-tip alignments, reading the stroke and sine the workspace holds.
    #[test]
    fn domain_checks_are_listed_in_order() {
        let mut ev = evaluator();
        let home = ev.model().home();
        ev.evaluate(&home, &[0.0; 3], &[0.0; 3], &[0.0; 6]).unwrap();
        let checks: Vec<Check<f64>> = domain::checks(ev.mechanism(), ev.workspace()).collect();
        let kinds: Vec<(domain_rule::Kind, usize)> =
            checks.iter().map(|c| (c.test.kind(), c.cylinder)).collect();
        use domain_rule::Kind::*;
        assert_eq!(
            kinds,
            [(Stroke, 0), (Stroke, 1), (Stroke, 2), (Branch, 0), (Branch, 1), (Singular, 0), (Singular, 1)]
        );
        assert_eq!(checks[2].value, 0.5);
        assert_eq!(checks[2].test, Test::Stroke { max: 1.1 });
        let t = &ev.mechanism().triangles[1];
        assert_eq!(checks[4].value, ev.workspace().vars[t.q.0].sin);
        assert_eq!(checks[6].value, ev.workspace().vars[t.q_tip.0].sin);
        assert!(checks.iter().all(|c| !c.test.fails(c.value)));
    }

    /// A state outside the domain is refused by the first failing check, with its message.
    #[test]
    fn the_first_failing_check_is_reported() {
        let mut ev = evaluator();
        let mut theta = ev.model().home();
        theta[2] = 5.0;
        let err = ev.evaluate(&theta, &[0.0; 3], &[0.0; 3], &[0.0; 6]).unwrap_err();
        let want = EvalError::from(DomainError::CoordinateOutOfRange {
            coordinate: 2,
            name: "x3".into(),
            value: 5.0,
            range: [0.0, 1.1],
            unit: "m",
        });
        assert_eq!(err, want);
        assert_eq!(err.to_string(), "coordinate `x3` = 5 m is outside its range [0.0000, 1.1000] m");
        // The check before the loop closure: the workspace keeps the last state evaluated.
        let home = ev.model().home();
        ev.evaluate(&home, &[0.0; 3], &[0.0; 3], &[0.0; 6]).unwrap();
        let strokes = ev.workspace().stroke.iter().map(|s| s.pos).collect::<Vec<_>>();
        let err = ev.evaluate(&theta, &[0.0; 3], &[0.0; 3], &[0.0; 6]).unwrap_err();
        assert_eq!(err, want);
        assert_eq!(ev.workspace().stroke.iter().map(|s| s.pos).collect::<Vec<_>>(), strokes);
        // 10 m given in millimetres is outside too: no hint.
        theta[2] = 1e4;
        let err = ev.evaluate(&theta, &[0.0; 3], &[0.0; 3], &[0.0; 6]).unwrap_err();
        assert!(!err.to_string().contains("did you"), "{err}");
        let err = ev.evaluate(&theta, &[f64::NAN; 3], &[0.0; 3], &[0.0; 6]).unwrap_err();
        assert_eq!(err.to_string(), "theta_dot[0] is not finite (NaN)");
    }
}
