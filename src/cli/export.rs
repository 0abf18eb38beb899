//! `vdcgen export`: the model in another tool's format. `vdcgen export mjcf`: a MuJoCo model
//! (docs/mujoco.md); `vdcgen export fmu`: an FMI 2.0 co-simulation FMU of the plant, the
//! controller or the closed loop (docs/fmu.md).

use super::{args, load_model, refuse_input, write_file, Failure};
use clap::{Subcommand, ValueEnum};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;
use vdcgen::codegen::model::Model;
use vdcgen::export::fmu::Kind;
use vdcgen::export::mjcf;
use vdcgen::simulate::closed_loop::{ClosedLoop, LoopOptions, Motion};

/// Arguments of `vdcgen export`.
#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    what: What,
}

/// What `vdcgen export` writes.
#[derive(Subcommand)]
enum What {
    /// MuJoCo's MJCF: bodies, joints, loop closures, motors and the home keyframe
    /// (docs/mujoco.md).
    Mjcf(MjcfArgs),
    /// An FMI 2.0 co-simulation FMU (linux64): the plant, the VDC controller or the closed loop
    /// of `vdcgen simulate`, its binary built with cargo from vdcgen's source tree.
    Fmu(FmuArgs),
}

/// Arguments of `vdcgen export mjcf`.
#[derive(clap::Args)]
struct MjcfArgs {
    #[command(flatten)]
    model: args::ModelArg,
    /// Output file (default: standard output).
    #[arg(long, short)]
    output: Option<PathBuf>,
    /// MuJoCo's time step, s.
    #[arg(long, value_parser = args::number)]
    timestep: Option<f64>,
}

/// The FMU's kind.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum KindArg {
    /// The hydraulic plant: valve commands in, state, pressures, forces and TCP out.
    Plant,
    /// The VDC controller: measurements and references in, valve commands out.
    Controller,
    /// Plant and controller along the model's demonstration motion: every CSV column out.
    ClosedLoop,
}

/// Arguments of `vdcgen export fmu`.
#[derive(clap::Args)]
struct FmuArgs {
    /// Model file (default: ./model.yaml, else the compiled-in model).
    #[arg(long)]
    model: Option<PathBuf>,
    /// What the FMU simulates.
    #[arg(long, value_enum, default_value = "closed-loop")]
    kind: KindArg,
    /// The FMU file to write (e.g. crane.fmu).
    #[arg(long, short)]
    output: PathBuf,
    /// vdcgen's source tree (the workspace with `fmu/`); default: the one this program was
    /// built from.
    #[arg(long)]
    source: Option<PathBuf>,
    /// cargo's target directory for the FMU's binary (default: SOURCE/target/fmu).
    #[arg(long)]
    target_dir: Option<PathBuf>,
}

/// Runs `vdcgen export`.
pub fn run(a: Args) -> Result<(), Failure> {
    match a.what {
        What::Mjcf(m) => run_mjcf(m),
        What::Fmu(f) => fmu(f),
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

/// The source tree this program was built from (its package's manifest directory).
const BUILT_FROM: &str = env!("CARGO_MANIFEST_DIR");

fn fmu(a: FmuArgs) -> Result<(), Failure> {
    if !cfg!(all(target_os = "linux", target_arch = "x86_64")) {
        return Err(Failure::usage(
            "vdcgen export fmu builds a linux64 binary (x86_64 Linux) with the host's cargo: this host is not one",
        ));
    }
    let kind = match a.kind {
        KindArg::Plant => Kind::Plant,
        KindArg::Controller => Kind::Controller,
        KindArg::ClosedLoop => Kind::ClosedLoop,
    };
    let loaded = load_model(a.model.as_deref())?;
    refuse_input(&a.output, loaded.path.as_deref())?;
    let model = loaded.model;
    // The closed loop of `vdcgen simulate` must be possible: hydraulics and controller data.
    let motion = if vdcgen::reference::CartesianPath::of_model(&model).ok().flatten().is_some() {
        Motion::Cartesian
    } else {
        Motion::Joint
    };
    let mut options = LoopOptions::published(&model, motion);
    options.duration = model.controller.sample_time;
    ClosedLoop::new(&model, &options)
        .map_err(|e| Failure::usage(format!("{}: no FMU of this model: {e}", loaded.origin)))?;
    let source = a.source.unwrap_or_else(|| PathBuf::from(BUILT_FROM));
    if !source.join("fmu").join("Cargo.toml").is_file() {
        return Err(Failure::usage(format!(
            "no vdcgen source tree at {} (expected its fmu/Cargo.toml): vdcgen export fmu builds the FMU's binary \
             from the source tree this program was built from; give another with --source",
            source.display()
        )));
    }
    let target = a.target_dir.unwrap_or_else(|| source.join("target").join("fmu"));
    let binary = build(&source, &target, &model, loaded.path.as_deref())?;
    let so = std::fs::read(&binary)
        .map_err(|e| Failure::usage(format!("cannot read {}: {e}", binary.display())))?;
    let text = match &loaded.path {
        Some(p) => {
            std::fs::read(p).map_err(|e| Failure::usage(format!("cannot read {}: {e}", p.display())))?
        }
        None => vdcgen::generated::MODEL_SOURCE.as_bytes().to_vec(),
    };
    let zip = archive(&model, kind, &so, &text)
        .map_err(|e| Failure::usage(format!("cannot write {}: {e}", a.output.display())))?;
    super::write_file(&a.output, &zip)?;
    outln!(
        "wrote {} ({} FMU of model `{}`, FMI 2.0 co-simulation, linux64, {} variables)",
        a.output.display(),
        kind.name(),
        model.name,
        vdcgen::export::fmu::variables(&model, kind).len()
    );
    Ok(())
}

/// Builds `vdcgen-fmu` for `model` with cargo and returns the shared library.
///
/// The library is built together with the `vdcgen` library (`-p vdcgen -p vdcgen-fmu --lib`),
/// so that cargo unifies their features as for the program's own release build: in the same
/// target directory the dependencies compiled for `cargo build --release` are reused. The
/// model is the generated crate's default (no `VDCGEN_MODEL`) when its text is the source
/// tree's `generated/model.yaml`, so that build's generated code is reused too.
fn build(source: &Path, target: &Path, model: &Model, path: Option<&Path>) -> Result<PathBuf, Failure> {
    let fail = |what: String| Failure::usage(what);
    let text = match path {
        Some(p) => {
            std::fs::read_to_string(p).map_err(|e| fail(format!("cannot read {}: {e}", p.display())))?
        }
        None => vdcgen::generated::MODEL_SOURCE.to_string(),
    };
    let default = std::fs::read_to_string(source.join("generated").join("model.yaml")).ok();
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut cmd = Command::new(&cargo);
    cmd.args(["build", "--release", "--lib", "-p", "vdcgen", "-p", "vdcgen-fmu", "--manifest-path"])
        .arg(source.join("Cargo.toml"))
        .env("CARGO_TARGET_DIR", target)
        .env_remove("VDCGEN_PRECISION")
        .stdout(std::process::Stdio::null());
    if default.as_deref() == Some(text.as_str()) {
        cmd.env_remove("VDCGEN_MODEL");
    } else {
        let file = match path {
            Some(p) => {
                std::fs::canonicalize(p).map_err(|e| fail(format!("cannot read {}: {e}", p.display())))?
            }
            None => {
                // The compiled-in model, differing from the source tree's: its text to a file.
                let f = target.join("compiled-in-model.yaml");
                vdcgen::output::create_parent(&f)
                    .and_then(|()| vdcgen::output::write_atomic(&f, text.as_bytes()))
                    .map_err(|e| fail(format!("cannot write {}: {e}", f.display())))?;
                f
            }
        };
        cmd.env("VDCGEN_MODEL", file);
    }
    eprintln!(
        "building the FMU's binary for model `{}`: cargo build --release --lib -p vdcgen -p vdcgen-fmu in {} (a \
         release build of the generated code: minutes the first time)",
        model.name,
        target.display()
    );
    let status = cmd.status().map_err(|e| {
        fail(format!("cannot run {}: {e} (cargo builds the FMU's binary)", Path::new(&cargo).display()))
    })?;
    if !status.success() {
        return Err(fail(format!(
            "cargo build of the FMU's binary failed ({status}); its messages are above"
        )));
    }
    let so = target.join("release").join("libvdcgen_fmu.so");
    if !so.is_file() {
        return Err(fail(format!("cargo built no {}", so.display())));
    }
    Ok(so)
}

/// The FMU archive: `modelDescription.xml`, `binaries/linux64/<modelIdentifier>.so` and the
/// model file as `resources/model.yaml`.
fn archive(model: &Model, kind: Kind, so: &[u8], text: &[u8]) -> zip::result::ZipResult<Vec<u8>> {
    use zip::write::SimpleFileOptions;
    let mut w = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let deflated = SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    w.start_file("modelDescription.xml", deflated)?;
    w.write_all(vdcgen::export::fmu::model_description(model, kind).as_bytes())?;
    w.add_directory("binaries/", deflated)?;
    w.add_directory("binaries/linux64/", deflated)?;
    let executable = deflated.unix_permissions(0o755);
    w.start_file(format!("binaries/linux64/{}.so", kind.model_identifier()), executable)?;
    w.write_all(so)?;
    w.add_directory("resources/", deflated)?;
    w.start_file("resources/model.yaml", deflated)?;
    w.write_all(text)?;
    Ok(w.finish()?.into_inner())
}
