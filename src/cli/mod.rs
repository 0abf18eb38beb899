//! Command-line arguments and their dispatch.

/// `println!` that ends quietly on a closed pipe (see [`out`]).
macro_rules! outln {
    ($($t:tt)*) => { $crate::cli::out(format_args!("{}\n", format_args!($($t)*))) };
}

/// `print!` that ends quietly on a closed pipe (see [`out`]).
macro_rules! outp {
    ($($t:tt)*) => { $crate::cli::out(format_args!($($t)*)) };
}

mod bench;
mod eval;
mod generate;
mod report;

use clap::{Parser, Subcommand, ValueEnum};
use std::fmt;
use std::path::{Path, PathBuf};
use vdcgen::codegen::model::Model;
use vdcgen::engine::{Engine, GeneratedEngine, GenericEngine};

/// VDC models of parallel–serial hydraulic manipulators: evaluate, generate, check, benchmark.
#[derive(Parser)]
#[command(name = "vdcgen", version)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Evaluate one state: strokes, frame velocities and forces, cylinder forces.
    Eval(eval::Args),
    /// Write the generated Rust code of a model.
    Generate(generate::GenerateArgs),
    /// Check a model: a summary and the generated code's operation counts and size.
    Check(generate::CheckArgs),
    /// Time the generic and the generated engine on the same pseudo-random states.
    Bench(bench::Args),
}

/// Which engine evaluates.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum EngineKind {
    /// The code generated at build time (only for the model it was built from).
    Generated,
    /// The generic evaluator, reading the model at run time.
    Generic,
}

/// A failure, with the exit code it maps to.
pub enum Failure {
    /// The state is outside the model's domain: exit 1.
    Domain(String),
    /// Bad arguments or a bad model file: exit 2 (the text is already formatted).
    Usage(String),
}

impl Failure {
    pub fn code(&self) -> u8 {
        match self {
            Failure::Domain(_) => 1,
            Failure::Usage(_) => 2,
        }
    }
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Failure::Domain(m) => write!(f, "error: {m}"),
            Failure::Usage(m) => write!(f, "{m}"),
        }
    }
}

impl Failure {
    fn usage(m: impl fmt::Display) -> Self {
        Failure::Usage(format!("error: {m}"))
    }
}

/// Runs the command.
pub fn run(cli: Cli) -> Result<(), Failure> {
    match cli.command {
        Command::Eval(a) => eval::run(a),
        Command::Generate(a) => generate::generate(a),
        Command::Check(a) => generate::check(a),
        Command::Bench(a) => bench::run(a),
    }
}

fn load(path: &Path) -> Result<Model, Failure> {
    Model::from_path(path).map_err(|e| Failure::Usage(e.to_string()))
}

/// Writes to standard output; a closed pipe (`vdcgen … | head`) ends the output quietly
/// instead of panicking as `println!` would.
pub fn out(text: impl fmt::Display) {
    use std::io::Write;
    let _ = write!(std::io::stdout().lock(), "{text}");
}

/// The default model file: `model.yaml` in the working directory.
fn default_model() -> PathBuf {
    PathBuf::from("model.yaml")
}

/// The engine asked for; without `--engine`, the generated one when it was built from this model.
fn engine(model: &Model, kind: Option<EngineKind>) -> Result<Box<dyn Engine>, Failure> {
    match kind {
        Some(EngineKind::Generic) => Ok(Box::new(GenericEngine::new(model.clone()))),
        Some(EngineKind::Generated) => {
            GeneratedEngine::for_model(model).map(|e| Box::new(e) as Box<dyn Engine>).map_err(Failure::usage)
        }
        None => match GeneratedEngine::for_model(model) {
            Ok(e) => Ok(Box::new(e)),
            Err(_) => Ok(Box::new(GenericEngine::new(model.clone()))),
        },
    }
}
