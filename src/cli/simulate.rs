//! `vdcgen simulate`: the closed loop of the hydraulic manipulator under a controller (issue 12
//! item 3): a CSV streamed tick by tick and a summary.

use super::{load_model, Failure};
use clap::ValueEnum;
use serde_json::json;
use std::io::Write;
use std::path::PathBuf;
use vdcgen::simulate::closed_loop::{self, ControllerKind, LoopOptions, Motion, Uncertainty};
use vdcgen::simulate::plant::PUBLISHED_DAMPING;

/// The controller closing the loop.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum ControllerArg {
    /// The VDC controller with the model's gains.
    Vdc,
    /// The required forces of the desired motion with exact parameters, no feedback.
    Feedforward,
    /// Valves closed.
    None,
}

/// Where the controller's estimates start.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum UncertaintyArg {
    /// The model's initial estimates (the published uncertainty factors).
    Published,
    /// The model's true values.
    None,
}

/// Arguments of `vdcgen simulate`.
#[derive(clap::Args)]
pub struct Args {
    /// Model file (default: ./model.yaml, else the compiled-in model).
    #[arg(long)]
    model: Option<PathBuf>,
    /// The motion: `joint` (the model's reference_motion), `cartesian` (its cartesian_motion)
    /// or a CSV file of a joint motion (as `vdcgen trajectory --input` reads it).
    #[arg(long, default_value = "cartesian")]
    motion: String,
    /// Samples in the smoothing differentiator's window, for a motion file without some
    /// derivatives (odd, at least 3).
    #[arg(long, default_value_t = 9)]
    smooth: usize,
    /// Simulated time, s (default: the Cartesian path's duration, or 30 s).
    #[arg(long)]
    duration: Option<f64>,
    /// The controller.
    #[arg(long, value_enum, default_value = "vdc")]
    controller: ControllerArg,
    /// Freeze every estimate at its initial value.
    #[arg(long)]
    no_adaptation: bool,
    /// Published sensor noise (σ 1e-4 rad or m, 0.22 bar), the model's input filter and θ̇ by
    /// differencing, as published.
    #[arg(long)]
    noise: bool,
    /// Published joint damping (0.1 N·m·s/rad at θ1, 5.73 at θ2; the default model's
    /// coordinates only).
    #[arg(long)]
    damping: bool,
    /// Where the controller's estimates start.
    #[arg(long, value_enum, default_value = "published")]
    uncertainty: UncertaintyArg,
    /// Plant step, s; must divide the controller's sample time (default: the sample time, the
    /// step-size study's choice).
    #[arg(long)]
    plant_step: Option<f64>,
    /// CSV output, streamed tick by tick (kept up to the failing tick if the run stops).
    #[arg(long, short)]
    output: Option<PathBuf>,
    /// Print the summary as one JSON object.
    #[arg(long)]
    json: bool,
}

/// Runs `vdcgen simulate`.
pub fn run(a: Args) -> Result<(), Failure> {
    let model = load_model(a.model.as_deref())?.model;
    let motion = match a.motion.as_str() {
        "joint" => Motion::Joint,
        "cartesian" => Motion::Cartesian,
        file => {
            let text = std::fs::read_to_string(file).map_err(|e| {
                Failure::usage(format!("--motion {file}: expected `joint`, `cartesian` or a CSV file ({e})"))
            })?;
            if a.smooth < 3 || a.smooth % 2 == 0 {
                return Err(Failure::usage("--smooth must be an odd number of samples, at least 3"));
            }
            let options = vdcgen::trajectory::ReadOptions::window(a.smooth);
            Motion::Samples(
                vdcgen::trajectory::read_csv(&text, file, &model, &options).map_err(Failure::usage)?,
            )
        }
    };
    let mut o = LoopOptions::published(&model, motion);
    o.duration = match a.duration {
        Some(d) if d > 0.0 && d.is_finite() => d,
        Some(d) => {
            return Err(Failure::usage(format!("--duration {d}: expected a positive number of seconds")))
        }
        None => match &o.motion {
            Motion::Cartesian => vdcgen::reference::CartesianPath::of_model(&model)
                .ok()
                .flatten()
                .map_or(30.0, |p| p.duration()),
            Motion::Samples(m) => m.time.last().copied().unwrap_or(0.0).max(model.controller.sample_time),
            Motion::Joint => 30.0,
        },
    };
    o.controller = match a.controller {
        ControllerArg::Vdc => ControllerKind::Vdc,
        ControllerArg::Feedforward => ControllerKind::Feedforward,
        ControllerArg::None => ControllerKind::None,
    };
    o.adaptation = !a.no_adaptation;
    o.noise = a.noise;
    o.uncertainty = match a.uncertainty {
        UncertaintyArg::Published => Uncertainty::Published,
        UncertaintyArg::None => Uncertainty::None,
    };
    if a.damping {
        if model.coordinates.len() != PUBLISHED_DAMPING.len() {
            return Err(Failure::usage("--damping: the published damping is for a model of 3 coordinates"));
        }
        o.plant.damping = PUBLISHED_DAMPING.to_vec();
    }
    if let Some(h) = a.plant_step {
        o.plant_step = h;
    }
    let columns = closed_loop::columns(&model, o.noise);
    let mut file = match &a.output {
        Some(p) => {
            if let Some(dir) = p.parent().filter(|d| !d.as_os_str().is_empty()) {
                std::fs::create_dir_all(dir)
                    .map_err(|e| Failure::usage(format!("cannot create {}: {e}", dir.display())))?;
            }
            let f = std::fs::File::create(p)
                .map_err(|e| Failure::usage(format!("cannot write {}: {e}", p.display())))?;
            let mut w = std::io::BufWriter::new(f);
            writeln!(w, "{}", columns.join(",")).map_err(|e| Failure::usage(e.to_string()))?;
            Some(w)
        }
        None => None,
    };
    let mut sink = |row: &[f64]| -> std::io::Result<()> {
        if let Some(w) = file.as_mut() {
            for (i, v) in row.iter().enumerate() {
                if i > 0 {
                    w.write_all(b",")?;
                }
                write!(w, "{v}")?;
            }
            w.write_all(b"\n")?;
        }
        Ok(())
    };
    let result = closed_loop::run(&model, &o, &mut sink);
    if let Some(w) = file.as_mut() {
        w.flush().map_err(|e| Failure::usage(e.to_string()))?;
    }
    let s = result.map_err(|e| {
        let kept =
            a.output.as_ref().map_or(String::new(), |p| format!(" (the CSV so far is in {})", p.display()));
        Failure::Domain(format!("{e}{kept}"))
    })?;
    let finite = |v: f64| if v.is_finite() { json!(v) } else { serde_json::Value::Null };
    let per = |v: &[f64]| -> serde_json::Value {
        model
            .coordinates
            .iter()
            .zip(v)
            .map(|(c, &e)| (c.name.clone(), finite(e)))
            .collect::<serde_json::Map<_, _>>()
            .into()
    };
    if a.json {
        outln!(
            "{}",
            json!({
                "model": model.name,
                "motion": a.motion,
                "duration_s": s.duration,
                "tcp_error_rms_mm": s.tcp_error_rms_mm,
                "tcp_error_max_mm": s.tcp_error_max_mm,
                "coordinate_error_rms": per(&s.coordinate_error_rms),
                "coordinate_error_max": per(&s.coordinate_error_max),
                "valve_saturated_fraction": s.valve_saturated_fraction,
                "estimates_within_bounds": s.estimates_within_bounds,
                "power_balance_error": s.power_balance_error,
                "real_time_factor": s.real_time_factor,
            })
        );
        return Ok(());
    }
    outln!("model `{}`, {} motion, {:.3} s simulated ({} ticks)", model.name, a.motion, s.duration, s.ticks);
    outln!("  TCP error          RMS {:.3} mm, max {:.3} mm", s.tcp_error_rms_mm, s.tcp_error_max_mm);
    for (j, c) in model.coordinates.iter().enumerate() {
        outln!(
            "  {:<12} error RMS {:.4e}, max {:.4e}",
            c.name,
            s.coordinate_error_rms[j],
            s.coordinate_error_max[j]
        );
    }
    outln!("  valves saturated   {:.2} % of ticks", 100.0 * s.valve_saturated_fraction);
    outln!("  estimates in bounds {}", s.estimates_within_bounds);
    outln!("  power balance error {:.2e} (relative)", s.power_balance_error);
    outln!("  real-time factor    {:.0}", s.real_time_factor);
    if let Some(p) = &a.output {
        outln!("wrote {}", p.display());
    }
    Ok(())
}
