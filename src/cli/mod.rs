//! Command-line arguments and their dispatch.

/// `println!` that ends quietly on a closed pipe (see [`out`]).
macro_rules! outln {
    ($($t:tt)*) => { $crate::cli::out(format_args!("{}\n", format_args!($($t)*))) };
}

/// `print!` that ends quietly on a closed pipe (see [`out`]).
macro_rules! outp {
    ($($t:tt)*) => { $crate::cli::out(format_args!($($t)*)) };
}

mod args;
mod bench;
mod control;
mod eval;
mod excite;
mod export;
mod forward;
mod generate;
mod identify;
mod plausible;
mod report;
mod simulate;
mod sweep;
mod trajectory;

use clap::{Parser, Subcommand, ValueEnum};
use std::fmt;
use std::path::{Path, PathBuf};
use vdcgen::codegen::model::Model;
use vdcgen::engine::{Engine, GeneratedEngine, GenericEngine};

/// VDC models of parallel–serial hydraulic manipulators: evaluate, generate, check, benchmark.
///
/// Without a command: the default model (model.yaml) along its reference motion, 10 s at 1 kHz,
/// written to vdcgen-out/forces.csv, forces.png and manipulator.svg, with a summary.
#[derive(Parser)]
#[command(name = "vdcgen", version)]
pub struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Evaluate one state: strokes, frame velocities and forces, cylinder forces.
    Eval(eval::Args),
    /// Forward dynamics: the accelerations that given cylinder forces (and drive torques)
    /// produce at a state.
    Forward(forward::Args),
    /// One tick of a fresh VDC controller (joint mode): required rates, cylinder forces, drive
    /// torques and valve commands.
    Control(control::Args),
    /// Write the generated Rust code of a model.
    Generate(generate::GenerateArgs),
    /// Check a model: a summary and the generated code's operation counts and size.
    Check(generate::CheckArgs),
    /// Time the generic and the generated engine on the same pseudo-random states.
    Bench(bench::Args),
    /// Evaluate a motion: CSV of strokes and cylinder forces, and a plot.
    Trajectory(trajectory::Args),
    /// Draw the manipulator at a configuration (SVG, world x-y plane).
    Draw(DrawArgs),
    /// Closed-loop simulation: the hydraulic plant under a controller along a motion.
    Simulate(simulate::Args),
    /// Many closed-loop simulations of one model across the cores: a grid or a random sample
    /// of payloads, noise seeds, uncertainties, gains and motions, one summary row per run.
    Sweep(sweep::Args),
    /// Identify from a log of encoders and pressures: `--weigh` the payload at the end
    /// effector, or `--full`: every body's base parameters and the cylinders' friction.
    Identify(identify::Args),
    /// An excitation motion for identification: a Fourier series per coordinate that
    /// minimizes the condition number of the identification's regressor.
    Excite(excite::Args),
    /// Export the model to another tool's format: `mjcf` (MuJoCo), `fmu` (an FMI 2.0
    /// co-simulation FMU).
    Export(export::Args),
}

/// Arguments of `vdcgen draw`.
#[derive(clap::Args)]
struct DrawArgs {
    #[command(flatten)]
    model: args::ModelArg,
    /// Coordinates θ1,θ2,… (rad, m); default: home.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, value_parser = args::number)]
    theta: Option<Vec<f64>>,
    /// Output SVG file.
    #[arg(long, short, default_value = "vdcgen-out/manipulator.svg")]
    output: PathBuf,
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
        None => trajectory::run(trajectory::Args::default_run(), true),
        Some(Command::Eval(a)) => eval::run(a),
        Some(Command::Forward(a)) => forward::run(a),
        Some(Command::Control(a)) => control::run(a),
        Some(Command::Generate(a)) => generate::generate(a),
        Some(Command::Check(a)) => generate::check(a),
        Some(Command::Bench(a)) => bench::run(a),
        Some(Command::Trajectory(a)) => trajectory::run(a, false),
        Some(Command::Draw(a)) => draw(a),
        Some(Command::Simulate(a)) => simulate::run(a),
        Some(Command::Sweep(a)) => sweep::run(a),
        Some(Command::Identify(a)) => identify::run(a),
        Some(Command::Excite(a)) => excite::run(a),
        Some(Command::Export(a)) => export::run(a),
    }
}

fn draw(a: DrawArgs) -> Result<(), Failure> {
    let loaded = a.model.load()?;
    refuse_input(&a.output, loaded.path.as_deref())?;
    let model = loaded.model;
    let theta = a.theta.unwrap_or_else(|| model.home());
    if theta.len() != model.coordinates.len() {
        return Err(Failure::usage(format!(
            "--theta has {} values, expected {}",
            theta.len(),
            model.coordinates.len()
        )));
    }
    let zeros = vec![0.0; theta.len()];
    let mut e = GenericEngine::new(model.clone());
    e.evaluate(&theta, &zeros, &zeros, &[0.0; 6]).map_err(|err| Failure::Domain(err.to_string()))?;
    let values: Vec<String> = theta.iter().map(|v| format!("{v:.4}")).collect();
    let text = vdcgen::draw::svg(&model, &e, &format!("{} at θ = ({})", model.name, values.join(", ")));
    write_file(&a.output, text.as_bytes())?;
    outln!("wrote {}", a.output.display());
    Ok(())
}

fn load(path: &Path) -> Result<Model, Failure> {
    Model::from_path(path).map_err(|e| Failure::Usage(e.to_string()))
}

/// The first failed write to standard output other than a closed pipe (a full disk,
/// `> /dev/full`), reported by [`finish_stdout`].
static STDOUT_ERROR: std::sync::Mutex<Option<std::io::Error>> = std::sync::Mutex::new(None);

/// Writes to standard output; a closed pipe (`vdcgen … | head`) ends the output quietly
/// instead of panicking as `println!` would. Any other failure is kept for [`finish_stdout`]:
/// lost output is never a success.
pub fn out(text: impl fmt::Display) {
    use std::io::Write;
    if let Err(e) = write!(std::io::stdout().lock(), "{text}") {
        keep_stdout_error(e);
    }
}

fn keep_stdout_error(e: std::io::Error) {
    if e.kind() == std::io::ErrorKind::BrokenPipe {
        return;
    }
    let mut first = STDOUT_ERROR.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
    first.get_or_insert(e);
}

/// Flushes standard output; a write that failed on the way (or this flush) is an error (exit 2),
/// so `vdcgen generate model.yaml > /dev/full` does not exit 0.
pub fn finish_stdout() -> Result<(), Failure> {
    use std::io::Write;
    if let Err(e) = std::io::stdout().lock().flush() {
        keep_stdout_error(e);
    }
    match STDOUT_ERROR.lock().unwrap_or_else(std::sync::PoisonError::into_inner).take() {
        Some(e) => Err(Failure::usage(format!("cannot write to standard output: {e}"))),
        None => Ok(()),
    }
}

/// Writes a whole output file (a temporary beside it, then renamed: [`vdcgen::output`]).
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<(), Failure> {
    vdcgen::output::create_parent(path)
        .and_then(|()| vdcgen::output::write_atomic(path, bytes))
        .map_err(|e| Failure::usage(format!("cannot write {}: {e}", path.display())))
}

/// Refuses an output path that is one of the inputs (`vdcgen generate m.yaml -o m.yaml`).
pub fn refuse_input<'a>(output: &Path, inputs: impl IntoIterator<Item = &'a Path>) -> Result<(), Failure> {
    vdcgen::output::refuse_input(output, inputs).map_err(Failure::usage)
}

/// The default model file: `model.yaml` in the working directory.
const DEFAULT_MODEL: &str = "model.yaml";

/// A model and where it came from, as messages name it.
pub struct Loaded {
    /// The model.
    pub model: Model,
    /// The file, or `compiled-in model.yaml`.
    pub origin: String,
    /// The file's path, when read from one.
    pub path: Option<PathBuf>,
}

/// The model of `--model` when given; else `model.yaml` in the working directory; else the
/// model compiled into the program (the text the generated engine was built from), which is
/// said on standard error.
fn load_model(path: Option<&Path>) -> Result<Loaded, Failure> {
    let path = path.map(Path::to_path_buf).or_else(|| {
        let here = PathBuf::from(DEFAULT_MODEL);
        here.is_file().then_some(here)
    });
    match path {
        Some(p) => Ok(Loaded { model: load(&p)?, origin: p.display().to_string(), path: Some(p) }),
        None => {
            let origin = format!("compiled-in {DEFAULT_MODEL}");
            let model = Model::from_str_named(vdcgen_generated::MODEL_SOURCE, &origin)
                .map_err(|e| Failure::Usage(e.to_string()))?;
            eprintln!(
                "note: no --model given and no {DEFAULT_MODEL} here: using the compiled-in model `{}`",
                model.name
            );
            Ok(Loaded { model, origin, path: None })
        }
    }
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
