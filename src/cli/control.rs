//! `vdcgen control`: one tick of a fresh VDC controller in joint mode.

use super::eval::values;
use super::{EngineKind, Failure};
use serde_json::json;
use vdcgen::codegen::control::layout::{ControlLayout, Group, Mode};
use vdcgen::engine::control::{self, ControlEngine, GeneratedControlEngine, GenericControlEngine};

/// Arguments of `vdcgen control`.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    model: super::args::ModelArg,
    /// Measured coordinates θ1,θ2,… (rad for angles, m for strokes).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, value_parser = super::args::number, required = true)]
    theta: Vec<f64>,
    /// Measured coordinate rates (default: not measured; a fresh controller then differences
    /// its filtered θ, which gives zero).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, value_parser = super::args::number)]
    theta_dot: Option<Vec<f64>>,
    /// Desired coordinates (default: the measured ones).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, value_parser = super::args::number)]
    desired_theta: Option<Vec<f64>>,
    /// Desired rates (default zeros).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, value_parser = super::args::number)]
    desired_theta_dot: Option<Vec<f64>>,
    /// Desired accelerations (default zeros).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, value_parser = super::args::number)]
    desired_theta_ddot: Option<Vec<f64>>,
    /// Chamber pressures pa1,pb1,pa2,pb2,… in Pa, cylinder order (default: the pressures that
    /// hold the model's static cylinder forces at θ, symmetric about the middle of the supply
    /// range: `Aa pa − Ab pb = f`, `pa + pb = pS + pR`).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, value_parser = super::args::number)]
    pressures: Option<Vec<f64>>,
    /// Start every estimate at the model's true value and switch friction compensation off:
    /// then, with desired = measured, the required forces are `vdcgen eval`'s at θ̈ = desired θ̈.
    #[arg(long)]
    exact_parameters: bool,
    #[command(flatten)]
    engine: super::args::EngineArg,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
}

/// Runs `vdcgen control`.
pub fn run(a: Args) -> Result<(), Failure> {
    let model = a.model.load()?.model;
    let n = model.coordinates.len();
    let theta = values("theta", Some(a.theta), n)?;
    let theta_dot = a.theta_dot.map(|v| values("theta-dot", Some(v), n)).transpose()?;
    let desired = values("desired-theta", Some(a.desired_theta.unwrap_or_else(|| theta.clone())), n)?;
    let desired_dot = values("desired-theta-dot", a.desired_theta_dot, n)?;
    let desired_ddot = values("desired-theta-ddot", a.desired_theta_ddot, n)?;
    let layout = ControlLayout::new(&model, Mode::Joint);
    let mut measurement = control::resting_measurement(&model, &layout, &theta);
    let put = |group: Group, name: &str, v: &[f64], out: &mut Vec<f64>| {
        if let Some(s) = layout.slot(group, name) {
            out[s.offset..s.offset + v.len()].copy_from_slice(v);
        }
    };
    match &theta_dot {
        Some(v) => put(Group::Measurement, "theta_dot", v, &mut measurement),
        None => put(Group::Measurement, "theta_dot_measured", &[0.0], &mut measurement),
    }
    if let Some(p) = a.pressures {
        let h = layout.slot(Group::Measurement, "pressure_a").map_or(0, |s| s.dims.iter().product());
        if p.len() != 2 * h {
            return Err(Failure::usage(format!(
                "--pressures has {} values, expected {} (pa, pb of every cylinder with hydraulic data)",
                p.len(),
                2 * h
            )));
        }
        let pa: Vec<f64> = p.iter().step_by(2).copied().collect();
        let pb: Vec<f64> = p.iter().skip(1).step_by(2).copied().collect();
        put(Group::Measurement, "pressure_a", &pa, &mut measurement);
        put(Group::Measurement, "pressure_b", &pb, &mut measurement);
    }
    let mut reference = vec![0.0; layout.len(Group::Reference)];
    put(Group::Reference, "theta", &desired, &mut reference);
    put(Group::Reference, "theta_dot", &desired_dot, &mut reference);
    put(Group::Reference, "theta_ddot", &desired_ddot, &mut reference);

    let mut engine: Box<dyn ControlEngine> = match a.engine.engine {
        Some(EngineKind::Generic) => Box::new(GenericControlEngine::new(&model, Mode::Joint)),
        Some(EngineKind::Generated) => {
            Box::new(GeneratedControlEngine::for_model(&model, Mode::Joint).map_err(Failure::usage)?)
        }
        None => match GeneratedControlEngine::for_model(&model, Mode::Joint) {
            Ok(e) => Box::new(e),
            Err(_) => Box::new(GenericControlEngine::new(&model, Mode::Joint)),
        },
    };
    if a.exact_parameters {
        engine
            .set_config(&layout.config_values_of(&model.controller.with_exact_parameters(&model)))
            .map_err(Failure::usage)?;
    }
    let inputs: Vec<(&str, &[f64])> = [
        ("--theta", Some(theta.as_slice())),
        ("--theta-dot", theta_dot.as_deref()),
        ("--desired-theta", Some(desired.as_slice())),
        ("--desired-theta-dot", Some(desired_dot.as_slice())),
        ("--desired-theta-ddot", Some(desired_ddot.as_slice())),
    ]
    .into_iter()
    .filter_map(|(n, v)| v.map(|v| (n, v)))
    .collect();
    let command = engine
        .step(&measurement, &reference)
        .map_err(|e| Failure::Domain(overflow_hint(e, &inputs)))?
        .to_vec();
    let part = |name: &str| -> Vec<f64> {
        layout
            .slot(Group::Command, name)
            .map_or(Vec::new(), |s| command[s.offset..s.offset + s.dims.iter().product::<usize>()].to_vec())
    };
    let (rates, forces, torques, valves) =
        (part("theta_dot"), part("cylinder_force"), part("drive_torque"), part("valve"));
    if a.json {
        outln!(
            "{}",
            json!({
                "model": model.name,
                "engine": engine.name(),
                "required_theta_dot": rates,
                "required_actuator_forces": forces,
                "required_actuator_torques": torques,
                "valve_commands": valves,
            })
        );
        return Ok(());
    }
    outln!(
        "model `{}`, {} controller, one tick of a fresh controller (joint mode)",
        model.name,
        engine.name()
    );
    for (c, v) in model.coordinates.iter().zip(&rates) {
        outln!("  required rate   {:<12} {v:>14.6}", c.name);
    }
    for (c, f) in model.cylinders.iter().zip(&forces) {
        outln!("  required force  {:<12} {:>14.3} kN", c.name, f / 1e3);
    }
    for (d, t) in model.drives.iter().zip(&torques) {
        outln!("  required torque {:<12} {:>14.3} kN·m", d.name, t / 1e3);
    }
    for (c, u) in model.cylinders.iter().zip(&valves) {
        outln!("  valve command   {:<12} {u:>14.6}", c.name);
    }
    Ok(())
}

/// The message of a refused tick. A result that overflowed (a command or next-state value not
/// finite) names the controller's internal signal; the user gave inputs, so the message leads
/// with the largest of them, the likely cause.
fn overflow_hint(e: control::ControlEngineError, inputs: &[(&str, &[f64])]) -> String {
    use vdcgen::codegen::control::checks::{ControlError, Refusal};
    let overflowed = matches!(
        e,
        control::ControlEngineError::Control(ControlError::Refused(
            Refusal::NonFiniteCommand { .. } | Refusal::NonFiniteState { .. }
        ))
    );
    let largest = inputs
        .iter()
        .flat_map(|(name, v)| v.iter().enumerate().map(move |(i, x)| (*name, i, *x)))
        .max_by(|a, b| a.2.abs().total_cmp(&b.2.abs()));
    match largest {
        Some((name, i, x)) if overflowed => {
            format!("the input {name}[{i}] = {x:e} is too large: the controller's arithmetic overflows ({e})")
        }
        _ => e.to_string(),
    }
}
