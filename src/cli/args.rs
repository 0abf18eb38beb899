//! Arguments several commands share, written once so that their names, defaults and help
//! texts cannot drift apart.

use super::{load_model, EngineKind, Failure, Loaded};
use std::path::PathBuf;

/// `--model FILE`: which model file a command reads.
#[derive(clap::Args)]
pub struct ModelArg {
    /// Model file (default: ./model.yaml, else the compiled-in model).
    #[arg(long)]
    pub model: Option<PathBuf>,
}

impl ModelArg {
    /// The model named, else `./model.yaml`, else the compiled-in one (see `load_model`).
    pub fn load(&self) -> Result<Loaded, Failure> {
        load_model(self.model.as_deref())
    }
}

/// `--engine generic|generated`: which engine evaluates the model.
#[derive(clap::Args)]
pub struct EngineArg {
    /// Engine (default: generated if it was built from this model, else generic).
    #[arg(long, value_enum)]
    pub engine: Option<EngineKind>,
}

/// One number of a comma-separated list (`--theta 0.785,-1.571,0.5`), spaces around it allowed
/// (`--theta "0.785, -1.571, 0.5"`, as people write lists).
pub fn number(s: &str) -> Result<f64, String> {
    let t = s.trim();
    t.parse::<f64>().map_err(|_| format!("`{t}` is not a number"))
}

/// The smoothing differentiator's window of `--smooth`: an odd number of samples, at least 3
/// (the local fit is centred on its sample).
pub fn smooth_window(n: usize) -> Result<usize, Failure> {
    if n < 3 || n.is_multiple_of(2) {
        return Err(Failure::usage("--smooth must be an odd number of samples, at least 3"));
    }
    Ok(n)
}
