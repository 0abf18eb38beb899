//! The controller traced on [`Sym`]: the whole tick of one mode ([`trace`], the oracle of the
//! tests), and the two pieces the generated code is made of — each mode's required rates
//! ([`trace_rates`]) and the tick both modes share after them ([`trace_tick`]), with the
//! commented blocks that name what the shared tick computes.
//!
//! A trace numbers its inputs group after group — Config, State, Measurement, then Reference
//! (a mode's rates) or the rates θ, θ̇, θ̇_r, θ̈_r (the shared tick) — each at its layout
//! offsets. Everything in the configuration stays an input (gains, bounds and initial
//! estimates change at run time without rebuilding); only the model's geometry folds.

use super::{INPUT_GROUPS, TICK_GROUPS};
use crate::control::layout::{ControlLayout, Group, Mode};
use crate::control::step::{self, ControlPlan, ControlScratch, StepInput, StepOutput};
use crate::emit::plan::{Block, Names, SPATIAL};
use crate::emit::GenerateError;
use crate::inertial::VDC_PARAMETERS;
use crate::model::Model;
use crate::symbolic::{self, Graph, Sym};

/// One mode's whole tick, traced.
#[derive(Debug, Clone)]
pub struct TracedControl {
    /// All operations.
    pub graph: Graph,
    /// The layout of its inputs and outputs.
    pub layout: ControlLayout,
    /// The mode traced.
    pub mode: Mode,
    /// The new state, in [`Group::State`] layout order.
    pub state: Vec<Sym>,
    /// The command, in [`Group::Command`] layout order.
    pub command: Vec<Sym>,
}

impl TracedControl {
    /// Flattens one tick's inputs in the trace's numbering (config, state, measurement,
    /// reference), for [`Graph::eval_into`].
    pub fn flatten(&self, config: &[f64], state: &[f64], measurement: &[f64], reference: &[f64]) -> Vec<f64> {
        config.iter().chain(state).chain(measurement).chain(reference).copied().collect()
    }
}

/// A value no tick writes (a NaN with a payload no operation produces): the state slots still
/// holding it after a trace are the ones the traced piece leaves to the other. Only meaningful
/// inside the trace.
fn unwritten() -> Sym {
    <Sym as crate::scalar::Scalar>::lit(f64::from_bits(0x7ff8_0000_dead_beef))
}

/// `len` inputs numbered from `*next` on.
fn inputs(next: &mut u32, len: usize) -> Vec<Sym> {
    (0..len)
        .map(|_| {
            *next += 1;
            Sym::input(*next - 1)
        })
        .collect()
}

/// Runs one whole controller tick of `model` in `mode` on symbols.
pub fn trace(model: &Model, mode: Mode) -> Result<TracedControl, GenerateError> {
    let layout = ControlLayout::new(model, mode);
    let lens = INPUT_GROUPS.map(|g| layout.len(g));
    let (nstate, ncommand) = (layout.len(Group::State), layout.len(Group::Command));
    let (graph, (state, command)) = symbolic::trace(|| {
        let plan = ControlPlan::<Sym>::new(model, mode);
        let mut scratch = ControlScratch::new(&plan);
        let mut next = 0u32;
        let inputs = lens.map(|len| inputs(&mut next, len));
        let zero = <Sym as num_traits::Zero>::zero();
        let (mut state, mut command) = (vec![zero; nstate], vec![zero; ncommand]);
        let input = StepInput {
            config: &inputs[0],
            state: &inputs[1],
            measurement: &inputs[2],
            reference: &inputs[3],
        };
        step::step(&plan, &mut scratch, &input, &mut StepOutput { state: &mut state, command: &mut command });
        (state, command)
    })?;
    Ok(TracedControl { graph, layout, mode, state, command })
}

/// One mode's required rates, traced ([`step::rates`]).
#[derive(Debug, Clone)]
pub struct TracedRates {
    /// All operations.
    pub graph: Graph,
    /// The layout of its inputs.
    pub layout: ControlLayout,
    /// The mode traced.
    pub mode: Mode,
    /// θ, θ̇, θ̇_r, θ̈_r, each per coordinate: the shared tick's rate inputs.
    pub rates: Vec<Sym>,
    /// The state values it writes (the coordinates' filters), `None` for the others.
    pub state: Vec<Option<Sym>>,
    /// The commented blocks.
    pub blocks: Vec<Block>,
}

/// The tick both modes share after their rates, traced ([`step::shared_tick`]).
#[derive(Debug, Clone)]
pub struct TracedTick {
    /// All operations.
    pub graph: Graph,
    /// The layout of its inputs and outputs (the joint mode's: the tick reads no reference).
    pub layout: ControlLayout,
    /// The state values it writes, `None` for the ones the rates wrote.
    pub state: Vec<Option<Sym>>,
    /// The command, in [`Group::Command`] layout order.
    pub command: Vec<Sym>,
    /// The commented blocks, in the order the recursion runs.
    pub blocks: Vec<Block>,
}

impl TracedTick {
    /// Flattens the shared tick's inputs (config, state, measurement, then θ, θ̇, θ̇_r, θ̈_r).
    pub fn flatten(&self, config: &[f64], state: &[f64], measurement: &[f64], rates: &[f64]) -> Vec<f64> {
        config.iter().chain(state).chain(measurement).chain(rates).copied().collect()
    }
}

/// The state values of a trace that wrote into `state` initialized with [`unwritten`] (called
/// inside the trace).
fn written(state: Vec<Sym>) -> Vec<Option<Sym>> {
    state.into_iter().map(|s| (s != unwritten()).then_some(s)).collect()
}

/// Runs `mode`'s required rates of `model` on symbols.
pub fn trace_rates(model: &Model, mode: Mode) -> Result<TracedRates, GenerateError> {
    let layout = ControlLayout::new(model, mode);
    let lens = INPUT_GROUPS.map(|g| layout.len(g));
    let (nstate, ncommand) = (layout.len(Group::State), layout.len(Group::Command));
    let n = layout.coordinates;
    let (graph, (rates, state)) = symbolic::trace(|| {
        let plan = ControlPlan::<Sym>::new(model, mode);
        let mut scratch = ControlScratch::new(&plan);
        let mut next = 0u32;
        let inputs = lens.map(|len| inputs(&mut next, len));
        let (mut state, mut command) = (vec![unwritten(); nstate], vec![unwritten(); ncommand]);
        let input = StepInput {
            config: &inputs[0],
            state: &inputs[1],
            measurement: &inputs[2],
            reference: &inputs[3],
        };
        step::rates(
            &plan,
            &mut scratch,
            &input,
            &mut StepOutput { state: &mut state, command: &mut command },
        );
        let s = &scratch;
        let rates: Vec<Sym> =
            s.theta.iter().chain(&s.theta_dot).chain(&s.theta_r).chain(&s.theta_r_dot).copied().collect();
        (rates, written(state))
    })?;
    let names = Names::new(model);
    let coordinate = |k: usize| names.coordinates[k].clone();
    let item = |what: &str, k: usize, s: Sym| (format!("{}{what}", coordinate(k)), s);
    let filtered = (0..n).flat_map(|k| [item("_filtered", k, rates[k]), item("_dot_used", k, rates[n + k])]);
    let required =
        (0..n).flat_map(|k| [item("_dot_r", k, rates[2 * n + k]), item("_ddot_r", k, rates[3 * n + k])]);
    let how = match mode {
        Mode::Joint => {
            "joint mode, vdc-control.md section 2.2: theta_dot_r = theta_dot_d + lambda (theta_d - theta), \
                        theta_ddot_r = theta_ddot_d + lambda (theta_dot_d - theta_dot)"
                .to_string()
        }
        Mode::Cartesian => {
            "Cartesian mode, vdc-control.md section 2.2: u = x_dot_d + Lambda (x_d - p) on the controlled \
                            axes, theta_dot_r = J^T (J J^T + mu^2 I)^-1 u, its derivative by dual numbers"
                .to_string()
        }
    };
    let blocks = vec![
        Block {
            title: "Input filters of the coordinates and their rates (measured, or the filtered theta \
                    differenced two samples apart), vdc-control.md sections 1 and 2.1"
                .into(),
            items: filtered.collect(),
        },
        Block { title: format!("Required rates, {how}"), items: required.collect() },
    ];
    Ok(TracedRates { graph, layout, mode, rates, state, blocks })
}

/// Runs the shared tick of `model` on symbols.
pub fn trace_tick(model: &Model) -> Result<TracedTick, GenerateError> {
    let layout = ControlLayout::new(model, Mode::Joint);
    let lens = TICK_GROUPS.map(|g| layout.len(g));
    let (nstate, ncommand) = (layout.len(Group::State), layout.len(Group::Command));
    let n = layout.coordinates;
    let names = Names::new(model);
    let (graph, (state, command, blocks)) = symbolic::trace(|| {
        let plan = ControlPlan::<Sym>::new(model, Mode::Joint);
        let mut scratch = ControlScratch::new(&plan);
        let mut next = 0u32;
        let inputs = lens.map(|len| inputs(&mut next, len));
        let rates = self::inputs(&mut next, 4 * n);
        scratch.theta.copy_from_slice(&rates[..n]);
        scratch.theta_dot.copy_from_slice(&rates[n..2 * n]);
        scratch.theta_r.copy_from_slice(&rates[2 * n..3 * n]);
        scratch.theta_r_dot.copy_from_slice(&rates[3 * n..]);
        let (mut state, mut command) = (vec![unwritten(); nstate], vec![unwritten(); ncommand]);
        let input =
            StepInput { config: &inputs[0], state: &inputs[1], measurement: &inputs[2], reference: &[] };
        step::shared_tick(
            &plan,
            &mut scratch,
            &input,
            &mut StepOutput { state: &mut state, command: &mut command },
        );
        let blocks = tick_blocks(model, &names, &plan, &scratch, &state, &command);
        let whole = !command.contains(&unwritten());
        (written(state), whole.then_some(command), blocks)
    })?;
    let Some(command) = command else {
        return Err(GenerateError::Parse(
            "the shared controller tick leaves a command value unwritten".into(),
        ));
    };
    Ok(TracedTick { graph, layout, state, command, blocks })
}

/// The commented blocks of the shared tick, in the order the recursion runs: the pressure
/// filters, the measured kinematics per frame, the required velocities per frame, each body's
/// adaptation and required net force, the force recursion with each actuator's required force,
/// each cylinder's actuator level and valve command.
fn tick_blocks(
    model: &Model,
    names: &Names,
    plan: &ControlPlan<Sym>,
    scratch: &ControlScratch<Sym>,
    state: &[Sym],
    command: &[Sym],
) -> Vec<Block> {
    let (ix, h) = (&plan.index, plan.layout.hydraulic);
    let (ws, req) = (&scratch.ws, &scratch.required);
    let mut blocks = Vec::new();
    let cylinder = |c: usize| &names.cylinders[c];
    if h > 0 {
        let p = &scratch.pressures;
        let mut items = Vec::new();
        for j in 0..h {
            items.push((format!("pa_{}", cylinder(j)), p[j]));
            items.push((format!("pb_{}", cylinder(j)), p[h + j]));
        }
        items.push(("p_supply".into(), p[2 * h]));
        items.push(("p_return".into(), p[2 * h + 1]));
        blocks
            .push(Block { title: "Input filters of the pressures (vdc-control.md section 1)".into(), items });
    }
    for (i, _) in model.frames.iter().enumerate() {
        let f = &names.frames[i];
        let mut items = Vec::new();
        for (a, s) in SPATIAL.iter().enumerate() {
            items.push((format!("v_{f}_{s}"), ws.vel[i].to_array()[a]));
        }
        for (a, s) in ["x", "y", "z"].iter().enumerate() {
            items.push((format!("g_{f}_{s}"), ws.gravity[i][a]));
        }
        blocks.push(Block {
            title: format!(
                "Frame {f}, measured (vdc-control.md section 2.1): velocity V and gravity in its axes"
            ),
            items,
        });
    }
    for (i, _) in model.frames.iter().enumerate() {
        let f = &names.frames[i];
        let v = req.vel[i].to_array();
        let mut items: Vec<(String, Sym)> =
            SPATIAL.iter().zip(&v).map(|(s, d)| (format!("vr_{f}_{s}"), d.re)).collect();
        items.extend(SPATIAL.iter().zip(&v).map(|(s, d)| (format!("vrd_{f}_{s}"), d.eps)));
        blocks.push(Block {
            title: format!(
                "Frame {f}, required velocity V_r and its derivative dV_r/dt (vdc-control.md section 2.3, the \
                 forward pass on dual numbers)"
            ),
            items,
        });
    }
    for (k, b) in model.bodies.iter().enumerate() {
        let n = &names.bodies[k];
        let mut items = Vec::new();
        for i in 0..VDC_PARAMETERS {
            let at = VDC_PARAMETERS * k + i;
            items.push((format!("s_{n}_{i}"), state[ix.body_signal + at]));
            items.push((format!("theta_hat_{n}_{i}"), state[ix.body_estimate + at]));
        }
        items.extend(
            SPATIAL.iter().zip(ws.body_net[k].to_array()).map(|(s, v)| (format!("fstar_r_{n}_{s}"), v)),
        );
        blocks.push(Block {
            title: format!(
                "Body {n} on frame {}: adaptation s = Y_A^T (V_r - V), theta_hat by the clamped trapezoid, and \
                 the required net force F*_r = Y_A theta_hat + K_A (V_r - V) (vdc-control.md section 2.4)",
                names.frames[b.frame.0]
            ),
            items,
        });
    }
    for i in (0..model.frames.len()).rev() {
        let f = &names.frames[i];
        let mut items: Vec<(String, Sym)> = Vec::new();
        // Each actuator's required force where the recursion first reaches it (as the model's
        // functions place it: emit/plan.rs).
        let mech = &plan.mech;
        for tr in &mech.triangles {
            if [tr.joint, tr.tip, tr.cylinder_frame, tr.rod_frame].into_iter().max() == Some(i) {
                items.push((format!("fc_r_{}", cylinder(tr.cylinder)), ws.actuator[tr.cylinder]));
            }
        }
        for sl in mech.slides.iter().filter(|sl| sl.rod_frame == i) {
            items.push((format!("fc_r_{}", cylinder(sl.cylinder)), ws.actuator[sl.cylinder]));
        }
        for (d, _) in mech.drives.iter().enumerate().filter(|(_, d)| d.frame == i) {
            items.push((format!("tau_r_{}", names.drives[d]), ws.torque[d]));
        }
        items.extend(SPATIAL.iter().zip(ws.force[i].to_array()).map(|(s, v)| (format!("f_r_{f}_{s}"), v)));
        blocks.push(Block {
            title: format!(
                "Required force recursion, tip to base (vdc-control.md section 2.5): force F_r at frame {f}{}",
                if items.len() > 6 {
                    ", and the actuator's required force where the recursion reaches it"
                } else {
                    ""
                }
            ),
            items,
        });
    }
    for j in 0..h.min(plan.cylinders.len()) {
        let c = cylinder(j);
        let mut items = Vec::new();
        for (slot, what, len) in [
            (ix.hydraulic_estimate, "hydraulic_hat", 4),
            (ix.valve_estimate, "valve_hat", 4),
            (ix.friction_estimate, "friction_hat", 7),
        ] {
            for i in 0..len {
                items.push((format!("{what}_{c}_{i}"), state[slot + len * j + i]));
            }
        }
        items.push((format!("u_{c}"), command[ix.c_valve + j]));
        blocks.push(Block {
            title: format!(
                "Cylinder {c}, actuator level (vdc-control.md section 2.6): hydraulic, valve and friction \
                 adaptation, then the valve command u"
            ),
            items,
        });
    }
    blocks
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model() -> Model {
        Model::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/../model.yaml")).unwrap()
    }

    /// The traced tick, interpreted, computes what the `f64` tick computes, bit for bit, over a
    /// few ticks carrying the state — both as one graph and as the generated code composes it
    /// (each mode's rates, then the shared tick on them): codegen bugs found without compiling
    /// anything. A changed gain changes the command (negative control).
    #[test]
    fn traced_tick_equals_the_f64_tick() {
        let model = model();
        let tick = trace_tick(&model).unwrap();
        for mode in [Mode::Joint, Mode::Cartesian] {
            let t = trace(&model, mode).unwrap();
            let rates = trace_rates(&model, mode).unwrap();
            let l = &t.layout;
            let plan = ControlPlan::<f64>::new(&model, mode);
            let mut scratch = ControlScratch::new(&plan);
            let config = l.config_values(&model);
            let mut state = l.initial_state(&model);
            let home = model.home();
            let (mut values, mut rate_values, mut tick_values) = (Vec::new(), Vec::new(), Vec::new());
            for k in 0..20 {
                let mut m = vec![0.0; l.len(Group::Measurement)];
                let mut r = vec![0.0; l.len(Group::Reference)];
                let x = 1e-3 * k as f64;
                for (i, h) in home.iter().enumerate() {
                    m[l.range(Group::Measurement, "theta").start + i] = h + x * (i as f64 + 1.0) * 0.1;
                    m[l.range(Group::Measurement, "theta_dot").start + i] = 0.05 * (i as f64 - 1.0);
                }
                m[l.range(Group::Measurement, "theta_dot_measured").start] = (k % 2) as f64;
                for (j, v) in m[l.range(Group::Measurement, "pressure_a")].iter_mut().enumerate() {
                    *v = 80e5 + 1e5 * j as f64 + 1e4 * k as f64;
                }
                for v in &mut m[l.range(Group::Measurement, "pressure_b")] {
                    *v = 60e5 - 2e4 * k as f64;
                }
                for (name, v) in [("supply_pressure", 190e5), ("return_pressure", 10e5)] {
                    if let Some(s) = l.slot(Group::Measurement, name) {
                        m[s.offset] = v;
                    }
                }
                for (i, v) in r.iter_mut().enumerate() {
                    *v = match mode {
                        Mode::Joint if i < home.len() => home[i] + 0.01,
                        _ => 0.1 * (i as f64 + 1.0) + x,
                    };
                }
                let (mut next, mut command) = (vec![0.0; state.len()], vec![0.0; l.len(Group::Command)]);
                let input = StepInput { config: &config, state: &state, measurement: &m, reference: &r };
                step::step(
                    &plan,
                    &mut scratch,
                    &input,
                    &mut StepOutput { state: &mut next, command: &mut command },
                );
                t.graph.eval_into(&t.flatten(&config, &state, &m, &r), &mut values);
                for (i, (s, v)) in t.command.iter().zip(&command).enumerate() {
                    assert_eq!(values[s.0 as usize].to_bits(), v.to_bits(), "{mode:?} tick {k}: command {i}");
                }
                for (i, (s, v)) in t.state.iter().zip(&next).enumerate() {
                    assert_eq!(values[s.0 as usize].to_bits(), v.to_bits(), "{mode:?} tick {k}: state {i}");
                }
                // The generated composition: the mode's rates, then the shared tick on them.
                rates.graph.eval_into(&t.flatten(&config, &state, &m, &r), &mut rate_values);
                let rv: Vec<f64> = rates.rates.iter().map(|s| rate_values[s.0 as usize]).collect();
                tick.graph.eval_into(&tick.flatten(&config, &state, &m, &rv), &mut tick_values);
                for (i, (s, v)) in tick.command.iter().zip(&command).enumerate() {
                    assert_eq!(
                        tick_values[s.0 as usize].to_bits(),
                        v.to_bits(),
                        "{mode:?} tick {k}: command {i}"
                    );
                }
                for (i, v) in next.iter().enumerate() {
                    let got = match (rates.state[i], tick.state[i]) {
                        (Some(s), None) => rate_values[s.0 as usize],
                        (None, Some(s)) => tick_values[s.0 as usize],
                        other => panic!("{mode:?}: state {i} written by {other:?}"),
                    };
                    assert_eq!(got.to_bits(), v.to_bits(), "{mode:?} tick {k}: composed state {i}");
                }
                // Negative control: another body gain, another command.
                let mut other = config.clone();
                // The last body's (the base's does not reach the cylinders).
                other[l.range(Group::Config, "body_gain").end - 5] *= 2.0;
                let mut changed = Vec::new();
                tick.graph.eval_into(&tick.flatten(&other, &state, &m, &rv), &mut changed);
                assert!(tick.command.iter().any(|s| changed[s.0 as usize] != tick_values[s.0 as usize]));
                state = next;
            }
        }
    }

    /// The file with the controller parses, names both step functions, the shared tick and the
    /// user's API, and reports their operations.
    #[test]
    fn the_controller_is_emitted() {
        let model = model();
        let g = crate::emit::Config::new().generate(&model).unwrap();
        for item in [
            "pub fn control_step_joint(",
            "pub fn control_step_cartesian(",
            "fn control_tick(",
            "pub struct Controller {",
            "pub struct ControllerConfig {",
            "pub enum Reference {",
            "fn safe_command(&self) -> Command",
            " = clamp(",
            "// Required rates, joint mode",
        ] {
            assert!(g.code.contains(item), "missing: {item}");
        }
        let (j, c) = (g.control_joint_ops.unwrap(), g.control_cartesian_ops.unwrap());
        assert!(j.total() > g.evaluate_ops.total() && c.total() > j.total() / 2, "{j} / {c}");
        assert!(j.choice > 0, "{j}");
        let without = crate::emit::Config::new().controller(false).generate(&model).unwrap();
        assert!(!without.code.contains("control_step_joint") && without.control_joint_ops.is_none());
    }
}
