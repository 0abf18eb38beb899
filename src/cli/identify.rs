//! `vdcgen identify --weigh`: the payload at the end effector from a log of encoders and
//! chamber pressures ([`vdcgen::identify`]).

use super::{engine, Failure};
use std::path::PathBuf;
use vdcgen::identify::{self, full, ForceSource, WeighOptions, Weighed};
use vdcgen::simulate::figure::Panel;
use vdcgen::trajectory::{Delimiter, ReadOptions};
use vdcgen_runtime::weigh::{Estimate, WeigherOptions};

/// Arguments of `vdcgen identify`.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    model: super::args::ModelArg,
    #[command(flatten)]
    engine: super::args::EngineArg,
    /// The log: a CSV with `t`, every coordinate (rates and accelerations optional), per
    /// cylinder `pressure_a_<c>_Pa` and `pressure_b_<c>_Pa` (or `force_<c>_N`), per drive
    /// `torque_<d>_Nm`; `vdcgen simulate -o`'s CSV is one.
    #[arg(long)]
    log: PathBuf,
    /// Field separator of the log: `,`, `;` or `tab` [default: detected].
    #[arg(long, value_name = "SEP")]
    delimiter: Option<Delimiter>,
    /// Samples in the smoothing differentiator's window (for rates and accelerations the log
    /// does not give): 161 at 1 kHz, 0.16 s, keeps the published encoders' noise (σ 1e-4 rad)
    /// out of the accelerations.
    #[arg(long, default_value_t = 161)]
    smooth: usize,
    /// Weigh the payload at the end effector: its mass and centre of mass (in the end
    /// effector's frame), everything else from the model file.
    #[arg(long, required_unless_present = "full", conflicts_with = "full")]
    weigh: bool,
    /// Identify the base parameters of every body's inertia (the combinations the actuators
    /// feel) and each cylinder's Coulomb and viscous friction in both directions.
    #[arg(long)]
    full: bool,
    /// With `--full`: a second log, not used in the fit, whose actuator outputs the identified
    /// parameters predict (the error's RMS is printed).
    #[arg(long, requires = "full", value_name = "LOG")]
    validate: Option<PathBuf>,
    /// With `--full`: the largest condition number kept; directions the log excites less are
    /// left at the model file's values (their parameters' σ print as NaN).
    #[arg(long, default_value_t = 1e3, value_parser = super::args::number, requires = "full")]
    max_condition: f64,
    /// Read `vdcgen simulate --noise`'s CSV as the sensors saw it: its `_measured` encoders
    /// (differentiated) and pressures.
    #[arg(long)]
    measured: bool,
    /// Take the piston forces as they are (without the model's cylinder friction).
    #[arg(long)]
    no_friction: bool,
    /// How long the residuals stay correlated, s (the standard deviations' Newey–West lag).
    #[arg(long, default_value_t = 0.25, value_parser = super::args::number)]
    correlation_time: f64,
    /// Write the model file with the weighed payload added (a point mass on the end effector's
    /// frame, appended to `bodies:`; the rest of the file as it is, comments included). With
    /// `--weigh` only: `--full`'s consistent set is printed by `--json`.
    #[arg(short, long, value_name = "FILE", conflicts_with = "full")]
    output: Option<PathBuf>,
    /// Draw the online weigher's estimate with its ±2σ band against time, beside the batch
    /// estimate, as a PNG (with `--weigh`).
    #[arg(long, value_name = "PNG", conflicts_with = "full")]
    plot: Option<PathBuf>,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
}

/// Runs `vdcgen identify`.
pub fn run(a: Args) -> Result<(), Failure> {
    let loaded = a.model.load()?;
    let model = loaded.model;
    if !(a.correlation_time.is_finite() && a.correlation_time >= 0.0) {
        return Err(Failure::usage(format!(
            "--correlation-time {} is not a duration: expected seconds ≥ 0",
            a.correlation_time
        )));
    }
    let options = ReadOptions { window: super::args::smooth_window(a.smooth)?, delimiter: a.delimiter };
    let log = identify::read_log(&a.log, &model, &options, a.measured).map_err(Failure::usage)?;
    let mut e = engine(&model, a.engine.engine)?;
    if a.full {
        return full(&a, &model, e.as_mut(), &log, &options);
    }
    let start = std::time::Instant::now();
    let w = identify::weigh(
        &model,
        e.as_mut(),
        &log,
        WeighOptions { friction: !a.no_friction, correlation_time: a.correlation_time },
    )
    .map_err(|err| Failure::Domain(err.to_string()))?;
    let seconds = start.elapsed().as_secs_f64();
    if let Some(out) = &a.output {
        let text = match &loaded.path {
            Some(p) => std::fs::read_to_string(p)
                .map_err(|err| Failure::usage(format!("cannot read {}: {err}", p.display())))?,
            None => vdcgen::generated::MODEL_SOURCE.to_string(),
        };
        let written = vdcgen::payload::with_payload(&text, &model, &loaded.origin, w.mass, w.com)
            .map_err(|err| Failure::Domain(err.to_string()))?;
        vdcgen::output::write_atomic(out, written.as_bytes())
            .map_err(|err| Failure::usage(format!("cannot write {}: {err}", out.display())))?;
    }
    if let Some(png) = &a.plot {
        let options = WeighOptions { friction: !a.no_friction, correlation_time: a.correlation_time };
        let online = identify::weigh_online(&model, e.as_mut(), &log, options, WeigherOptions::default())
            .map_err(|err| Failure::Domain(err.to_string()))?;
        let title = format!("{}: weighing {}", model.name, a.log.display());
        vdcgen::simulate::figure::write_png(png, &title, &online_time(&online), &online_panels(&online, &w))
            .map_err(Failure::usage)?;
    }
    if a.json {
        let v = serde_json::json!({
            "model": model.name,
            "engine": e.name(),
            "samples": w.samples,
            "payload_mass_kg": w.mass,
            "payload_mass_sigma_kg": w.mass_sigma,
            "payload_com_m": w.com,
            "payload_com_sigma_m": w.com_sigma,
            "residual_rms_N": w.residual_rms,
            "condition_number": w.condition_number,
            "seconds": seconds,
        });
        outln!("{v}");
        return Ok(());
    }
    let ee = &model.frames[model.end_effector.0].name;
    outln!("model `{}`: {} samples of {}, {} engine", model.name, w.samples, a.log.display(), e.name());
    let how: Vec<String> = model
        .cylinders
        .iter()
        .zip(&log.sources)
        .map(|(c, s)| {
            let s = match s {
                ForceSource::Pressures if a.no_friction => "pressures, friction not subtracted",
                ForceSource::Pressures => "pressures less the model's friction",
                ForceSource::PressuresNoFriction => "pressures (the model has no friction)",
                ForceSource::Logged => "the logged force",
            };
            format!("{} from {s}", c.name)
        })
        .collect();
    outln!("  forces: {}", how.join("; "));
    outln!("  payload mass {:.2} kg ± {:.2} kg (1σ)", w.mass, w.mass_sigma);
    let mm = |k: usize| match w.com[k].is_nan() {
        true => "not determined by this log".to_string(),
        false => format!("{:.1} ± {:.1} mm", w.com[k] * 1e3, w.com_sigma[k] * 1e3),
    };
    outln!("  centre of mass in `{ee}` axes: x {}, y {}, z {}", mm(0), mm(1), mm(2));
    outln!(
        "  residual RMS {:.1} N, condition number {:.3e}, weighed in {:.1} ms",
        w.residual_rms,
        w.condition_number,
        seconds * 1e3
    );
    Ok(())
}

/// `vdcgen identify --full`.
fn full(
    a: &Args,
    model: &vdcgen::codegen::model::Model,
    e: &mut dyn vdcgen::engine::Engine,
    log: &identify::Log,
    options: &ReadOptions,
) -> Result<(), Failure> {
    let start = std::time::Instant::now();
    if !(a.max_condition.is_finite() && a.max_condition >= 1.0) {
        return Err(Failure::usage(format!("--max-condition {}: expected a number ≥ 1", a.max_condition)));
    }
    let o = full::FullOptions {
        correlation_time: a.correlation_time,
        max_condition: a.max_condition,
        ..full::FullOptions::default()
    };
    let id = full::identify(model, e, log, o).map_err(|err| Failure::Domain(err.to_string()))?;
    let seconds = start.elapsed().as_secs_f64();
    let validation = match &a.validate {
        Some(path) => {
            let other = identify::read_log(path, model, options, a.measured).map_err(Failure::usage)?;
            Some(full::predict(model, e, &other, &id).map_err(|err| Failure::Domain(err.to_string()))?)
        }
        None => None,
    };
    let names = id.base.names();
    let cylinder = |k: usize| model.cylinders[k].name.as_str();
    if a.json {
        let friction: Vec<serde_json::Value> = id
            .friction
            .iter()
            .map(|f| {
                serde_json::json!({
                    "cylinder": cylinder(f.cylinder),
                    "coulomb_N": f.coulomb,
                    "coulomb_sigma_N": f.coulomb_sigma,
                    "viscous_N_s_per_m": f.viscous,
                    "viscous_sigma_N_s_per_m": f.viscous_sigma,
                })
            })
            .collect();
        let bodies: Vec<serde_json::Value> = model
            .bodies
            .iter()
            .zip(id.standard.chunks(10))
            .map(|(b, p)| {
                let (mass, com, inertia) = vdcgen::identify::consistent::body_of(p);
                serde_json::json!({ "body": b.name, "mass_kg": mass, "com_m": com, "inertia_kg_m2": inertia })
            })
            .collect();
        let mut v = serde_json::json!({
            "model": model.name,
            "engine": e.name(),
            "samples": id.samples,
            "base_parameter_names": names,
            "base_parameters": id.values,
            "base_parameter_sigmas": id.sigmas,
            "base_parameters_of_the_model": id.base.values(e.regressor_parameters()),
            "friction": friction,
            "consistent_bodies": bodies,
            "condition_number": id.condition_number,
            "residual_rms_N": id.residual_rms,
            "seconds": seconds,
        });
        if let Some(p) = &validation {
            v["validation_error_rms_N"] = serde_json::json!(p.error_rms);
            v["validation_output_rms_N"] = serde_json::json!(p.output_rms);
            v["validation_relative_error"] = serde_json::json!(p.relative());
        }
        outln!("{v}");
        return Ok(());
    }
    outln!("model `{}`: {} samples of {}, {} engine", model.name, id.samples, a.log.display(), e.name());
    let nominal = id.base.values(e.regressor_parameters());
    outln!("  {} base parameters (identified ± 1σ; the model file's value):", names.len());
    for (k, n) in names.iter().enumerate() {
        outln!("    {:>14.6} ± {:<12.3e} (model {:>12.6})  {n}", id.values[k], id.sigmas[k], nominal[k]);
    }
    for f in &id.friction {
        outln!(
            "  friction of `{}`: Coulomb {:.1} ± {:.1} N extending, {:.1} ± {:.1} N retracting; viscous {:.1} ± {:.1}, {:.1} ± {:.1} N·s/m",
            cylinder(f.cylinder),
            f.coulomb[0],
            f.coulomb_sigma[0],
            f.coulomb[1],
            f.coulomb_sigma[1],
            f.viscous[0],
            f.viscous_sigma[0],
            f.viscous[1],
            f.viscous_sigma[1]
        );
    }
    outln!(
        "  residual RMS {:.1} N, condition number {:.3e} (unit columns), identified in {:.1} ms",
        id.residual_rms,
        id.condition_number,
        seconds * 1e3
    );
    if let (Some(p), Some(path)) = (&validation, &a.validate) {
        outln!(
            "  predicting {}: error RMS {:.2} % of the outputs' RMS",
            path.display(),
            100.0 * p.relative()
        );
    }
    Ok(())
}

/// Every how many samples the figure takes a point: at most about 3000 per series.
fn plot_step(n: usize) -> usize {
    n.div_ceil(3000).max(1)
}

fn online_time(online: &[(f64, Estimate)]) -> Vec<f64> {
    online.iter().step_by(plot_step(online.len())).map(|(t, _)| *t).collect()
}

/// The mass and the determined components of the centre of mass: the online estimate, its ±2σ
/// band and the batch estimate. The first instants, while the band is wider than the batch
/// value's size (the weigher has seen too little), are left out so that the scale shows the
/// rest.
fn online_panels(online: &[(f64, Estimate)], batch: &Weighed) -> Vec<Panel> {
    let step = plot_step(online.len());
    let pick = |f: &dyn Fn(&Estimate) -> (f64, f64), scale: f64, size: f64| {
        let (mut v, mut lo, mut hi) = (Vec::new(), Vec::new(), Vec::new());
        for (_, e) in online.iter().step_by(step) {
            let (x, s) = f(e);
            let shown = 2.0 * s < size;
            let nan = f64::NAN;
            v.push(if shown { x * scale } else { nan });
            lo.push(if shown { (x - 2.0 * s) * scale } else { nan });
            hi.push(if shown { (x + 2.0 * s) * scale } else { nan });
        }
        (v, lo, hi)
    };
    let n = online.len().div_ceil(step);
    let mut panels = Vec::new();
    let (v, lo, hi) = pick(&|e| (e.mass, e.mass_sigma), 1.0, batch.mass.abs());
    panels.push(Panel {
        caption: "payload mass".into(),
        y_label: "Mass [kg]".into(),
        series: vec![
            ("online".into(), v),
            ("online − 2σ".into(), lo),
            ("online + 2σ".into(), hi),
            ("batch".into(), vec![batch.mass; n]),
        ],
    });
    for (k, axis) in ["x", "y", "z"].iter().enumerate() {
        if batch.com[k].is_nan() {
            continue;
        }
        let (v, lo, hi) = pick(&|e| (e.com[k], e.com_sigma[k]), 1e3, 0.5);
        panels.push(Panel {
            caption: format!("centre of mass, {axis}"),
            y_label: format!("c_{axis} [mm]"),
            series: vec![
                ("online".into(), v),
                ("online − 2σ".into(), lo),
                ("online + 2σ".into(), hi),
                ("batch".into(), vec![batch.com[k] * 1e3; n]),
            ],
        });
    }
    panels
}
