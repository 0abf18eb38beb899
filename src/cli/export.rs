//! `vdcgen export …`: the model in another tool's format.

use super::{args, refuse_input, write_file, Failure};
use std::path::PathBuf;
use vdcgen::export::mjcf;

/// The formats `vdcgen export` writes.
#[derive(clap::Subcommand)]
pub enum Args {
    /// MuJoCo's MJCF: bodies, joints, loop closures, motors and the home keyframe
    /// (docs/mujoco.md).
    Mjcf(MjcfArgs),
}

/// Arguments of `vdcgen export mjcf`.
#[derive(clap::Args)]
pub struct MjcfArgs {
    #[command(flatten)]
    model: args::ModelArg,
    /// Output file (default: standard output).
    #[arg(long, short)]
    output: Option<PathBuf>,
    /// MuJoCo's time step, s.
    #[arg(long, value_parser = args::number)]
    timestep: Option<f64>,
}

/// Runs `vdcgen export`.
pub fn run(a: Args) -> Result<(), Failure> {
    match a {
        Args::Mjcf(a) => run_mjcf(a),
    }
}

fn run_mjcf(a: MjcfArgs) -> Result<(), Failure> {
    let loaded = a.model.load()?;
    let mut options = mjcf::Options::default();
    if let Some(t) = a.timestep {
        if !(t.is_finite() && t > 0.0) {
            return Err(Failure::usage(format!(
                "--timestep must be a positive number of seconds, found {t}"
            )));
        }
        options.timestep = t;
    }
    let text = mjcf::mjcf_with(&loaded.model, &options)
        .map_err(|e| Failure::usage(format!("{}: {e}", loaded.origin)))?;
    match &a.output {
        Some(path) => {
            refuse_input(path, loaded.path.as_deref())?;
            write_file(path, text.as_bytes())?;
            outln!("wrote {}", path.display());
        }
        None => outp!("{text}"),
    }
    Ok(())
}
