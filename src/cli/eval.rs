//! `vdcgen eval`: one state through one engine.

use super::{engine, report, Failure};

/// Arguments of `vdcgen eval`.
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
    /// Coordinate accelerations (default zeros).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, value_parser = super::args::number)]
    theta_ddot: Option<Vec<f64>>,
    /// Wrench the end effector exerts on its environment: fx,fy,fz,mx,my,mz in its frame.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, value_parser = super::args::number)]
    wrench: Option<Vec<f64>>,
    #[command(flatten)]
    engine: super::args::EngineArg,
    /// Also the derivatives of the actuator outputs with respect to θ, θ̇ and θ̈, the mass
    /// matrix and the bias.
    #[arg(long)]
    derivatives: bool,
    /// Also the identification regressor, its wrench part and the model's parameters.
    #[arg(long)]
    regressor: bool,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
}

/// The values of `--name`, zeros when absent; exactly `n` of them.
pub(super) fn values(name: &str, v: Option<Vec<f64>>, n: usize) -> Result<Vec<f64>, Failure> {
    let v = v.unwrap_or_else(|| vec![0.0; n]);
    if v.len() != n {
        return Err(Failure::usage(format!("--{name} has {} values, expected {n}", v.len())));
    }
    Ok(v)
}

/// Runs `vdcgen eval`.
pub fn run(a: Args) -> Result<(), Failure> {
    let model = a.model.load()?.model;
    let n = model.coordinates.len();
    let theta = values("theta", Some(a.theta), n)?;
    let theta_dot = values("theta-dot", a.theta_dot, n)?;
    let theta_ddot = values("theta-ddot", a.theta_ddot, n)?;
    let w = values("wrench", a.wrench, 6)?;
    let wrench = [w[0], w[1], w[2], w[3], w[4], w[5]];
    let mut e = engine(&model, a.engine.engine)?;
    super::plausible::warn(&model, &theta_dot, &theta_ddot);
    let domain = |e: vdcgen::engine::EngineError| Failure::Domain(e.to_string());
    e.evaluate(&theta, &theta_dot, &theta_ddot, &wrench).map_err(domain)?;
    if a.derivatives {
        e.evaluate_derivatives(&theta, &theta_dot, &theta_ddot, &wrench).map_err(domain)?;
    }
    if a.regressor {
        e.evaluate_regressor(&theta, &theta_dot, &theta_ddot, &wrench).map_err(domain)?;
    }
    let analyses = report::Analyses { derivatives: a.derivatives, regressor: a.regressor };
    if a.json {
        outln!("{}", report::json(&model, e.as_ref(), analyses));
    } else {
        outp!("{}", report::table(&model, e.as_ref(), &theta, analyses));
    }
    Ok(())
}
