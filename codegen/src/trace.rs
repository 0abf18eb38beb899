//! The recursion of [`crate::vdc`] run on symbolic scalars: the expression graph of one model.

use crate::inertial::{STANDARD_PARAMETERS, VDC_PARAMETERS};
use crate::model::Model;
use crate::spatial::Force;
use crate::symbolic::{self, Graph, NestedTrace, Sym};
use crate::vdc::derivatives::{self, Derivatives, DualWorkspace};
use crate::vdc::regressor;
use crate::vdc::{self, Input, Mechanism, Workspace};
use nalgebra::DMatrix;

/// Where each runtime input sits in the graph's input numbering.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct InputLayout {
    /// Number of coordinates `n`: θ are inputs `0..n`, θ̇ `n..2n`, θ̈ `2n..3n`, the wrench
    /// `3n..3n+6`, then the runtime parameters, then the actuator outputs given to forward
    /// dynamics.
    pub coordinates: usize,
    /// Number of runtime parameters (13 per runtime body).
    pub parameters: usize,
    /// Number of actuator outputs (cylinders, then drives).
    pub actuators: usize,
}

impl InputLayout {
    /// Total number of inputs.
    pub fn len(&self) -> usize {
        self.first_actuator() + self.actuators
    }

    /// Input index of the first actuator output.
    pub fn first_actuator(&self) -> usize {
        3 * self.coordinates + 6 + self.parameters
    }

    /// Whether there are no inputs (never: the wrench is always one).
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Flattens a state in this layout (`parameters`: the runtime parameters' values; the
    /// actuator inputs of forward dynamics are zero).
    pub fn flatten(
        &self,
        theta: &[f64],
        theta_dot: &[f64],
        theta_ddot: &[f64],
        wrench: &[f64; 6],
        parameters: &[f64],
    ) -> Vec<f64> {
        let state = theta.iter().chain(theta_dot).chain(theta_ddot).chain(wrench).chain(parameters);
        state.copied().chain(std::iter::repeat_n(0.0, self.actuators)).collect()
    }
}

/// The traced recursion: the graph and, in the workspace, the node of every quantity.
#[derive(Debug, Clone)]
pub struct Traced {
    /// All operations.
    pub graph: Graph,
    /// Inputs' numbering.
    pub inputs: InputLayout,
    /// Symbolic results, indexed like the generic evaluator's workspace.
    pub ws: Workspace<Sym>,
    /// The symbolic mechanism (model constants as graph literals).
    pub mech: Mechanism<Sym>,
    /// Base reaction in world coordinates, about the world origin.
    pub base_reaction: Force<Sym>,
    /// Derivatives, mass matrix, forward dynamics and regressor.
    pub analysis: TracedAnalysis,
}

/// The traced analyses of [`crate::vdc::derivatives`] and [`crate::vdc::regressor`], computed
/// exactly as the generic evaluator computes them (so the generated code gives the same bits).
#[derive(Debug, Clone)]
pub struct TracedAnalysis {
    /// `∂a/∂θ`, `∂a/∂θ̇`, `∂a/∂θ̈` and `J` at the state.
    pub derivatives: Derivatives<Sym>,
    /// `M = Jᵀ ∂a/∂θ̈`.
    pub mass_matrix: DMatrix<Sym>,
    /// `h = Jᵀ a − M θ̈`.
    pub bias: Vec<Sym>,
    /// θ̈ from θ, θ̇, the wrench and the actuator inputs (the state's θ̈ is not read).
    pub forward: Vec<Sym>,
    /// `Y`, `[actuators × 10·bodies]`.
    pub regressor: DMatrix<Sym>,
    /// `a_wrench`.
    pub regressor_wrench: Vec<Sym>,
    /// The VDC regressor `Y_A` of every body at the measured motion, column by column.
    pub vdc_regressor: Vec<[Force<Sym>; VDC_PARAMETERS]>,
}

/// Runs [`vdc::solve`] on symbolic inputs, with every model number a literal except the
/// runtime parameters of `model.runtime_bodies`, which are inputs. Refused inside another
/// trace on the same thread ([`NestedTrace`]).
pub fn trace(model: &Model) -> Result<Traced, NestedTrace> {
    let parameters = crate::model::PARAMETERS_PER_BODY * model.runtime_bodies.len();
    let actuators = model.cylinders.len() + model.drives.len();
    let inputs = InputLayout { coordinates: model.coordinates.len(), parameters, actuators };
    let n = inputs.coordinates;
    let (graph, (ws, mech, base_reaction, analysis)) = symbolic::trace(|| {
        let mut mech = Mechanism::new(model);
        // Runtime parameters are inputs, so they stay out of constant folding.
        let p: Vec<Sym> = (3 * n + 6..3 * n + 6 + parameters).map(|k| Sym::input(k as u32)).collect();
        mech.set_body_parameters(&model.runtime_bodies, &p);
        let mut ws = Workspace::new(&mech);
        let inp = |k: usize| Sym::input(k as u32);
        let theta: Vec<Sym> = (0..n).map(inp).collect();
        let theta_dot: Vec<Sym> = (n..2 * n).map(inp).collect();
        let theta_ddot: Vec<Sym> = (2 * n..3 * n).map(inp).collect();
        let w: Vec<Sym> = (3 * n..3 * n + 6).map(inp).collect();
        let wrench = Force::from_array([w[0], w[1], w[2], w[3], w[4], w[5]]);
        let input = Input { theta: &theta, theta_dot: &theta_dot, theta_ddot: &theta_ddot, wrench };
        vdc::solve(&mech, &input, &mut ws);
        let base = vdc::base_reaction(&mech, &ws);
        // The analyses after the plain recursion, so its nodes keep their ids.
        let actuator_inputs: Vec<Sym> = (0..actuators).map(|k| inp(inputs.first_actuator() + k)).collect();
        let analysis = trace_analysis(model, &mech, &input, &ws, &p, &actuator_inputs);
        (ws, mech, base, analysis)
    })?;
    Ok(Traced { graph, inputs, ws, mech, base_reaction, analysis })
}

/// The steps of [`crate::eval::Evaluator::evaluate_derivatives`], `forward_dynamics` and
/// `evaluate_regressor`, on symbols.
fn trace_analysis(
    model: &Model,
    mech: &Mechanism<Sym>,
    input: &Input<'_, Sym>,
    ws: &Workspace<Sym>,
    parameters: &[Sym],
    actuator_inputs: &[Sym],
) -> TracedAnalysis {
    let zero = <Sym as num_traits::Zero>::zero();
    let (n, na) = (mech.coordinate_count, actuator_inputs.len());
    let mut dw = DualWorkspace::<Sym>::new(model);
    dw.set_body_parameters(&model.runtime_bodies, parameters);
    let mut d = Derivatives::new(mech);
    derivatives::derivatives(&mut dw, input, &mut d);
    let mut mass_matrix = DMatrix::from_element(n, n, zero);
    derivatives::mass_matrix(&d.jacobian, &d.d_theta_ddot, &mut mass_matrix);
    let nc = mech.cylinder_count;
    let actuator = |k: usize| if k < nc { ws.actuator[k] } else { ws.torque[k - nc] };
    let mut bias = vec![zero; n];
    derivatives::bias(&d.jacobian, &mass_matrix, actuator, input.theta_ddot, &mut bias);

    let mut fd = Derivatives::new(mech);
    let mut factor = DMatrix::from_element(n, n, zero);
    let mut forward = vec![zero; n];
    derivatives::forward_dynamics(&mut dw, input, actuator_inputs, &mut fd, &mut factor, &mut forward);

    let mut rws = ws.clone();
    let mut y = DMatrix::from_element(na, STANDARD_PARAMETERS * mech.bodies.len(), zero);
    let mut regressor_wrench = vec![zero; na];
    regressor::regressor(mech, input.wrench, &mut rws, &mut y, &mut regressor_wrench);
    let mut vdc_regressor = vec![[Force::zero(); VDC_PARAMETERS]; mech.bodies.len()];
    regressor::vdc_body_regressors(mech, ws, &mut vdc_regressor);
    TracedAnalysis {
        derivatives: d,
        mass_matrix,
        bias,
        forward,
        regressor: y,
        regressor_wrench,
        vdc_regressor,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::Evaluator;

    /// The interpreted graph computes exactly what the generic evaluator computes (codegen bugs
    /// found without compiling anything).
    #[test]
    fn graph_interpreter_equals_generic_evaluator() {
        let model = Model::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/../model.yaml")).unwrap();
        let t = trace(&model).unwrap();
        let mut ev = Evaluator::new(model.clone());
        let mut values = Vec::new();
        let ranges = model.coordinate_ranges();
        for k in 0..50 {
            let f = (k as f64 + 0.5) / 50.0;
            let theta: Vec<f64> = ranges.iter().map(|(a, b)| a + (b - a) * (0.05 + 0.9 * f)).collect();
            let theta_dot: Vec<f64> = (0..theta.len()).map(|i| (i as f64 - 1.0) * f).collect();
            let theta_ddot: Vec<f64> = (0..theta.len()).map(|i| (1.5 - i as f64) * (1.0 - f)).collect();
            let wrench = [100.0 * f, -50.0, 20.0, 5.0, -3.0 * f, 1.0];
            ev.evaluate(&theta, &theta_dot, &theta_ddot, &wrench).unwrap();
            t.graph.eval_into(
                &t.inputs.flatten(&theta, &theta_dot, &theta_ddot, &wrench, &model.default_parameters()),
                &mut values,
            );
            // Every rewrite of the graph is exact: the same numbers, not merely close ones.
            let ws = ev.workspace();
            for (c, s) in ws.actuator.iter().zip(&t.ws.actuator) {
                assert_eq!(*c, values[s.0 as usize]);
            }
            for (fr, fs) in ws.force.iter().zip(&t.ws.force) {
                for (a, s) in fr.to_array().iter().zip(fs.to_array()) {
                    assert_eq!(*a, values[s.0 as usize]);
                }
            }
            for (b, s) in ws.balance.iter().zip(&t.ws.balance) {
                assert_eq!(
                    [b.m_cyl, b.m_link, b.fx, b.fy],
                    [s.m_cyl, s.m_link, s.fx, s.fy].map(|s| values[s.0 as usize])
                );
            }
        }
    }

    /// The lengths the model file writes as named constants are named literals of the graph,
    /// the others plain ones.
    #[test]
    fn named_lengths_keep_their_names() {
        let model = Model::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/../model.yaml")).unwrap();
        assert_eq!(model.named_fields.get("cylinders[1].dead_length").map(String::as_str), Some("x20"));
        let t = trace(&model).unwrap();
        let names: Vec<(&str, f64)> = t.graph.names().iter().map(|(n, v)| (n.as_str(), *v)).collect();
        let r = |k: usize| &model.structures[k].revolute;
        for (name, value) in [
            ("L1", r(0).pivot_to_joint),
            ("L11", r(0).joint_to_tip),
            ("x10", r(0).dead_length),
            ("lc01", r(0).rod_offset),
            ("L2", r(1).pivot_to_joint),
            ("L21", r(1).joint_to_tip),
            ("x20", r(1).dead_length),
            ("lc02", r(1).rod_offset),
        ] {
            assert!(names.contains(&(name, value)), "{name} = {value} missing from {names:?}");
        }
        // A free frame's translation written as a constant is named too.
        let lc3 = model.frames.iter().find(|f| f.translation_names[0].as_deref() == Some("lc3")).unwrap();
        assert!(names.contains(&("lc3", lc3.translation.x)), "{names:?}");
        assert_eq!(names.len(), 9, "{names:?}");
        // x10 and x20 are equal numbers but two named literals, each in its own triangle.
        let dead = |k: usize| t.graph.node(t.mech.triangles[k].dead_length);
        let x20 = r(1).dead_length.to_bits();
        assert!(
            matches!(dead(1), crate::symbolic::Node::Named(bits, k) if bits == x20 && names[k as usize].0 == "x20")
        );
        assert!(matches!(dead(0), crate::symbolic::Node::Named(_, k) if names[k as usize].0 == "x10"));
    }
}
