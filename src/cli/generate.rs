//! `vdcgen generate` and `vdcgen check`.

use super::{load_model, Failure};
use std::path::PathBuf;
use std::time::Instant;
use vdcgen::codegen::emit::{Config, Math, Precision};
use vdcgen::codegen::model::{CoordinateKind, Model};

/// Arguments of `vdcgen generate`.
#[derive(clap::Args)]
pub struct GenerateArgs {
    /// Model file (or `--model`; default: ./model.yaml, else the compiled-in model).
    #[arg(value_name = "MODEL", conflicts_with = "model")]
    file: Option<PathBuf>,
    /// Model file, as the other commands take it.
    #[arg(long)]
    model: Option<PathBuf>,
    /// Output file (default: standard output).
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Call std's f64 math instead of libm.
    #[arg(long)]
    std_math: bool,
    /// Single precision: f32 throughout (types, literals, libm's `sinf`, `sqrtf`, …), for
    /// single-precision FPUs; the constants are folded in f64 and rounded once.
    #[arg(long)]
    f32: bool,
    /// Leave the VDC controller out (only the model's functions).
    #[arg(long)]
    no_controller: bool,
    /// Leave the analysis functions out (`derivatives`, `forward_dynamics`, `regressor`).
    #[arg(long)]
    no_analysis: bool,
}

/// Arguments of `vdcgen check`.
#[derive(clap::Args)]
pub struct CheckArgs {
    /// Model file (or `--model`; default: ./model.yaml, else the compiled-in model).
    #[arg(value_name = "MODEL", conflicts_with = "model")]
    file: Option<PathBuf>,
    /// Model file, as the other commands take it.
    #[arg(long)]
    model: Option<PathBuf>,
}

/// The model's warnings (implausible magnitudes, no bodies) on standard error: the model is
/// used anyway.
fn print_warnings(model: &Model) {
    for w in &model.warnings {
        eprintln!("{w}");
    }
}

/// Runs `vdcgen generate`.
pub fn generate(a: GenerateArgs) -> Result<(), Failure> {
    let loaded = load_model(a.model.or(a.file).as_deref())?;
    if let Some(p) = &a.output {
        super::refuse_input(p, loaded.path.as_deref())?;
    }
    let model = loaded.model;
    print_warnings(&model);
    let mut cfg = Config::new();
    if a.std_math {
        cfg.math(Math::Std);
    }
    cfg.controller(!a.no_controller).analysis(!a.no_analysis);
    if a.f32 {
        cfg.precision(Precision::F32);
    }
    let g = cfg.generate(&model).map_err(Failure::usage)?;
    match a.output {
        Some(p) => super::write_file(&p, g.code.as_bytes()),
        None => {
            outp!("{}", g.code);
            Ok(())
        }
    }
}

/// Runs `vdcgen check`.
pub fn check(a: CheckArgs) -> Result<(), Failure> {
    let loaded = load_model(a.model.or(a.file).as_deref())?;
    let (model, origin) = (loaded.model, loaded.origin);
    print_warnings(&model);
    let start = Instant::now();
    let g = Config::new().generate(&model).map_err(Failure::usage)?;
    let took = start.elapsed();
    outln!("model `{}` ({}): fingerprint {:#018x}", model.name, origin, model.fingerprint);
    outln!(
        "  {} structures, {} frames, {} bodies, {} cylinders",
        model.structures.len(),
        model.frames.len(),
        model.bodies.len(),
        model.cylinders.len()
    );
    let mass: f64 = model.bodies.iter().map(|b| b.mass).sum();
    outln!("  total mass {mass:.3} kg");
    let ranges = model.coordinate_ranges();
    for (c, (lo, hi)) in model.coordinates.iter().zip(ranges) {
        match c.kind {
            CoordinateKind::Angle => outln!(
                "  coordinate {:<8} home {:>9.3}°, strokes inside their cylinders for [{:.3}°, {:.3}°]",
                c.name,
                c.home.to_degrees(),
                lo.to_degrees(),
                hi.to_degrees()
            ),
            CoordinateKind::Length => {
                outln!("  coordinate {:<8} home {:>9.4} m, stroke range [{lo:.4}, {hi:.4}] m", c.name, c.home)
            }
        }
    }
    for c in &model.cylinders {
        let (pair, areas) =
            if c.count > 1 { (format!("{} × ", c.count), " together") } else { (String::new(), "") };
        outln!(
            "  cylinder {:<10} {pair}bore {:.0} mm, rod {:.0} mm, stroke {:.0} mm, areas{areas} A {:.1} cm², B {:.1} cm²",
            c.name,
            c.bore * 1e3,
            c.rod * 1e3,
            c.stroke * 1e3,
            c.piston_area() * 1e4,
            c.annulus_area() * 1e4
        );
    }
    outln!(
        "generated code: {} bytes, {} lines, generated in {:.1} ms ({} graph nodes before pruning)",
        g.code.len(),
        g.code.lines().count(),
        took.as_secs_f64() * 1e3,
        g.graph_nodes
    );
    outln!("  cylinder_forces:  {}", g.forces_ops);
    outln!("  evaluate:         {}", g.evaluate_ops);
    outln!("  derivatives:      {}", g.derivatives_ops);
    outln!("  forward_dynamics: {}", g.forward_ops);
    outln!("  regressor:        {}", g.regressor_ops);
    if let (Some(joint), Some(cartesian)) = (g.control_joint_ops, g.control_cartesian_ops) {
        outln!("  control_step_joint:     {joint}");
        outln!("  control_step_cartesian: {cartesian}");
    }
    Ok(())
}
