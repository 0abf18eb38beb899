//! The `vdcgen` command line.

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;
use vdcgen_codegen::eval::Evaluator;
use vdcgen_codegen::model::Model;

#[derive(Parser)]
#[command(name = "vdcgen", version, about = "VDC models of parallel–serial hydraulic manipulators")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Evaluate one state: strokes, velocities, forces at every frame, cylinder forces.
    Eval(EvalArgs),
}

#[derive(clap::Args)]
struct EvalArgs {
    /// Model file.
    #[arg(long, default_value = "model.yaml")]
    model: PathBuf,
    /// Coordinates θ1,θ2,… (rad for angles, m for strokes).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, required = true)]
    theta: Vec<f64>,
    /// Coordinate rates (default zeros).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    theta_dot: Option<Vec<f64>>,
    /// Coordinate accelerations (default zeros).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    theta_ddot: Option<Vec<f64>>,
    /// Wrench the end effector exerts on its environment, fx,fy,fz,mx,my,mz in its frame.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    wrench: Option<Vec<f64>>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
}

/// Exit codes: 0 success, 1 evaluation (domain) error, 2 usage or model error.
enum Failure {
    Domain(String),
    Usage(String),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Eval(a) => eval(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Domain(m)) => {
            eprintln!("error: {m}");
            ExitCode::from(1)
        }
        Err(Failure::Usage(m)) => {
            eprintln!("{m}");
            ExitCode::from(2)
        }
    }
}

fn load(path: &PathBuf) -> Result<Model, Failure> {
    Model::from_path(path).map_err(|e| Failure::Usage(e.to_string()))
}

fn coords(name: &str, v: Option<Vec<f64>>, n: usize) -> Result<Vec<f64>, Failure> {
    let v = v.unwrap_or_else(|| vec![0.0; n]);
    if v.len() != n {
        return Err(Failure::Usage(format!(
            "error: --{name} has {} values, the model has {n} coordinates",
            v.len()
        )));
    }
    Ok(v)
}

fn eval(a: EvalArgs) -> Result<(), Failure> {
    let model = load(&a.model)?;
    let n = model.coordinates.len();
    let theta = coords("theta", Some(a.theta), n)?;
    let theta_dot = coords("theta-dot", a.theta_dot, n)?;
    let theta_ddot = coords("theta-ddot", a.theta_ddot, n)?;
    let w = coords("wrench", a.wrench, 6)?;
    let wrench = [w[0], w[1], w[2], w[3], w[4], w[5]];
    let mut ev = Evaluator::new(model);
    ev.evaluate(&theta, &theta_dot, &theta_ddot, &wrench).map_err(|e| Failure::Domain(e.to_string()))?;
    if a.json {
        println!("{}", report::json(&ev));
    } else {
        print!("{}", report::table(&ev, &theta));
    }
    Ok(())
}

mod report {
    use serde_json::{json, Map, Value};
    use std::fmt::Write;
    use vdcgen_codegen::eval::Evaluator;
    use vdcgen_codegen::model::CoordinateKind;

    pub fn json(ev: &Evaluator) -> Value {
        let (m, ws) = (ev.model(), ev.workspace());
        let mut frames = Map::new();
        for (i, f) in m.frames.iter().enumerate() {
            let r = ws.world_rot[i];
            frames.insert(
                f.name.clone(),
                json!({
                    "position": ws.world_pos[i].as_slice(),
                    "rotation": (0..3).map(|k| [r[(k, 0)], r[(k, 1)], r[(k, 2)]]).collect::<Vec<_>>(),
                    "velocity": ws.vel[i].to_array(),
                    "acceleration": ws.acc[i].to_array(),
                    "force": ws.force[i].to_array(),
                }),
            );
        }
        json!({
            "model": m.name,
            "cylinders": m.cylinders.iter().map(|c| c.name.clone()).collect::<Vec<_>>(),
            "actuator_forces": ws.actuator,
            "strokes": ws.stroke.iter().map(|s| s.pos).collect::<Vec<_>>(),
            "stroke_rates": ws.stroke.iter().map(|s| s.vel).collect::<Vec<_>>(),
            "stroke_accelerations": ws.stroke.iter().map(|s| s.acc).collect::<Vec<_>>(),
            "frames": frames,
        })
    }

    pub fn table(ev: &Evaluator, theta: &[f64]) -> String {
        let (m, ws) = (ev.model(), ev.workspace());
        let mut s = String::new();
        let _ = writeln!(s, "model {}", m.name);
        for (c, v) in m.coordinates.iter().zip(theta) {
            match c.kind {
                CoordinateKind::Angle => {
                    writeln!(s, "  {:<10} {:>10.4} rad  ({:.3}°)", c.name, v, v.to_degrees())
                }
                CoordinateKind::Length => writeln!(s, "  {:<10} {:>10.4} m", c.name, v),
            }
            .ok();
        }
        let _ = writeln!(
            s,
            "\n{:<12} {:>12} {:>12} {:>12}",
            "cylinder", "force [kN]", "stroke [mm]", "rate [mm/s]"
        );
        for (i, c) in m.cylinders.iter().enumerate() {
            let _ = writeln!(
                s,
                "{:<12} {:>12.4} {:>12.3} {:>12.3}",
                c.name,
                ws.actuator[i] / 1e3,
                ws.stroke[i].pos * 1e3,
                ws.stroke[i].vel * 1e3
            );
        }
        let b = ws.force[0];
        let _ = writeln!(
            s,
            "\nbase reaction at {} (its axes): force [{:.1}, {:.1}, {:.1}] N, moment [{:.1}, {:.1}, {:.1}] N·m",
            m.frames[0].name, b.lin.x, b.lin.y, b.lin.z, b.ang.x, b.ang.y, b.ang.z
        );
        s
    }
}
