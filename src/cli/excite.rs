//! `vdcgen excite`: an excitation motion for identification, as a motion CSV that `vdcgen
//! simulate --motion` runs ([`vdcgen::identify::excite`]).

use super::{engine, Failure};
use std::fmt::Write as _;
use std::path::PathBuf;
use vdcgen::identify::excite::{self, ExciteOptions};
use vdcgen::trajectory::unit_suffix;

/// Arguments of `vdcgen excite`.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    model: super::args::ModelArg,
    #[command(flatten)]
    engine: super::args::EngineArg,
    /// The motion's length, s, with its rise from home and its return.
    #[arg(long, default_value_t = 40.0, value_parser = super::args::number)]
    duration: f64,
    /// Period of the Fourier series, s.
    #[arg(long, default_value_t = 10.0, value_parser = super::args::number)]
    period: f64,
    /// Harmonics per coordinate.
    #[arg(long, default_value_t = 4)]
    harmonics: usize,
    /// The rise from home and the return to it, s each.
    #[arg(long, default_value_t = 2.0, value_parser = super::args::number)]
    ramp: f64,
    /// Largest coordinate acceleration, rad/s² or m/s².
    #[arg(long, default_value_t = 1.0, value_parser = super::args::number)]
    max_acceleration: f64,
    /// Share of each cylinder's valve-limited speed (nominal flow over piston area).
    #[arg(long, default_value_t = 0.5, value_parser = super::args::number)]
    speed_share: f64,
    /// Candidate motions tried.
    #[arg(long, default_value_t = 600)]
    iterations: usize,
    /// Seed of the search.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// The motion CSV: `t`, per coordinate its value, rate and acceleration.
    #[arg(long, short)]
    output: PathBuf,
    /// Print the summary as one JSON object.
    #[arg(long)]
    json: bool,
}

/// Runs `vdcgen excite`.
pub fn run(a: Args) -> Result<(), Failure> {
    let loaded = a.model.load()?;
    super::refuse_input(&a.output, loaded.path.iter().map(PathBuf::as_path))?;
    let model = loaded.model;
    let mut e = engine(&model, a.engine.engine)?;
    let o = ExciteOptions {
        duration: a.duration,
        period: a.period,
        harmonics: a.harmonics,
        ramp: a.ramp,
        max_acceleration: a.max_acceleration,
        speed_share: a.speed_share,
        iterations: a.iterations,
        seed: a.seed,
        ..ExciteOptions::of(&model)
    };
    let start = std::time::Instant::now();
    let x = excite::excite(&model, e.as_mut(), o).map_err(|err| Failure::usage(err.to_string()))?;
    let seconds = start.elapsed().as_secs_f64();
    let m = &x.motion;
    let mut header = vec!["t".to_string()];
    for c in &model.coordinates {
        for (k, d) in ["", "_dot", "_ddot"].iter().enumerate() {
            header.push(format!("{}{d}_{}", c.name, unit_suffix(c.kind, k)));
        }
    }
    let mut text = header.join(",") + "\n";
    for i in 0..m.time.len() {
        text.push_str(&m.time[i].to_string());
        for j in 0..model.coordinates.len() {
            let _ = write!(text, ",{},{},{}", m.theta[i][j], m.theta_dot[i][j], m.theta_ddot[i][j]);
        }
        text.push('\n');
    }
    super::write_file(&a.output, text.as_bytes())?;
    if a.json {
        let v = serde_json::json!({
            "model": model.name,
            "output": a.output.display().to_string(),
            "duration_s": a.duration,
            "samples": m.time.len(),
            "condition_number": x.condition_number,
            "reference_condition_number": x.reference_condition_number,
            "rate_limits": x.rate_limits,
            "seconds": seconds,
        });
        outln!("{v}");
        return Ok(());
    }
    outln!(
        "wrote {} ({} samples, {} s): condition number {:.3e} (the model's reference motion: {:.3e}), found in {:.1} s",
        a.output.display(),
        m.time.len(),
        a.duration,
        x.condition_number,
        x.reference_condition_number,
        seconds
    );
    Ok(())
}
