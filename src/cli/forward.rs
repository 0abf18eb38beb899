//! `vdcgen forward`: forward dynamics at one state through one engine.

use super::eval::values;
use super::{engine, Failure};
use serde_json::json;
use vdcgen::codegen::model::CoordinateKind;

/// Arguments of `vdcgen forward`.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    model: super::args::ModelArg,
    /// Coordinates θ1,θ2,… (rad for angles, m for strokes).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, value_parser = super::args::number, required = true)]
    theta: Vec<f64>,
    /// Coordinate rates (default zeros).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, value_parser = super::args::number)]
    theta_dot: Option<Vec<f64>>,
    /// Cylinder forces, N, in model order (positive pushes the rod out).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, value_parser = super::args::number, required = true)]
    forces: Vec<f64>,
    /// Drive torques, N·m, in model order (required when the model has drives).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, value_parser = super::args::number)]
    torques: Option<Vec<f64>>,
    /// Wrench the end effector exerts on its environment: fx,fy,fz,mx,my,mz in its frame.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, value_parser = super::args::number)]
    wrench: Option<Vec<f64>>,
    #[command(flatten)]
    engine: super::args::EngineArg,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
}

/// Runs `vdcgen forward`.
pub fn run(a: Args) -> Result<(), Failure> {
    let model = a.model.load()?.model;
    let n = model.coordinates.len();
    let theta = values("theta", Some(a.theta), n)?;
    let theta_dot = values("theta-dot", a.theta_dot, n)?;
    let forces = values("forces", Some(a.forces), model.cylinders.len())?;
    if a.torques.is_none() && !model.drives.is_empty() {
        return Err(Failure::usage(format!(
            "the model has {} drives: give their torques with --torques",
            model.drives.len()
        )));
    }
    let torques = values("torques", a.torques, model.drives.len())?;
    let w = values("wrench", a.wrench, 6)?;
    let wrench = [w[0], w[1], w[2], w[3], w[4], w[5]];
    let actuators: Vec<f64> = forces.iter().chain(&torques).copied().collect();
    let mut e = engine(&model, a.engine.engine)?;
    super::plausible::warn(&model, &theta_dot, &[]);
    let theta_ddot = e
        .forward_dynamics(&theta, &theta_dot, &actuators, &wrench)
        .map_err(|e| Failure::Domain(e.to_string()))?
        .to_vec();
    if a.json {
        outln!(
            "{}",
            json!({
                "model": model.name,
                "engine": e.name(),
                "coordinates": model.coordinates.iter().map(|c| c.name.clone()).collect::<Vec<_>>(),
                "theta_ddot": theta_ddot,
            })
        );
        return Ok(());
    }
    outln!("model {} ({} engine): forward dynamics", model.name, e.name());
    for (c, v) in model.coordinates.iter().zip(&theta_ddot) {
        let unit = match c.kind {
            CoordinateKind::Angle => "rad/s²",
            CoordinateKind::Length => "m/s²",
        };
        // Fixed notation for everyday magnitudes, scientific beyond them.
        if v.abs() < 1e6 {
            outln!("  {:<10} θ̈ = {v:>14.6} {unit}", c.name);
        } else {
            outln!("  {:<10} θ̈ = {v:>14.6e} {unit}", c.name);
        }
    }
    Ok(())
}
