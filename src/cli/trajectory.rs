//! `vdcgen trajectory` and the default run: a motion through an engine, to CSV, PNG and SVG;
//! with `--cartesian`, the model's Cartesian path (the end effector's desired position) to CSV.

use super::{engine, Failure};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;
use vdcgen::codegen::model::{Cylinder, Model, MotionKind};
use vdcgen::engine::Engine;
use vdcgen::output::AtomicFile;
use vdcgen::reference::CartesianPath;
use vdcgen::trajectory::{self, unit_suffix, Delimiter, Derivatives, ReadOptions, Sampled, Sine};

/// Arguments of `vdcgen trajectory`.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    model: super::args::ModelArg,
    #[command(flatten)]
    engine: super::args::EngineArg,
    /// Sample rate of sinusoidal motions, Hz.
    #[arg(long, default_value_t = 1000.0)]
    rate: f64,
    /// Duration of sinusoidal motions, s [default: 10; with --cartesian the path's duration].
    #[arg(long)]
    duration: Option<f64>,
    /// A sinusoid for one coordinate, `name:amplitude:frequency[:kind]` (rad or m, Hz; kind
    /// `position`, the default: about home, or `velocity`: the rate, integrated from home);
    /// repeat for several. Without --sine and --input: the model's reference motion.
    #[arg(long, value_name = "NAME:AMPLITUDE:HZ[:KIND]")]
    sine: Vec<String>,
    /// A CSV motion: columns `t` and one per coordinate, optionally `<name>_dot`, `<name>_ddot`
    /// for any of them (the others are differentiated).
    #[arg(long)]
    input: Option<PathBuf>,
    /// Field separator of --input: `,`, `;` or `tab` [default: the one that splits the header
    /// into the most fields].
    #[arg(long, requires = "input", value_name = "SEP")]
    delimiter: Option<Delimiter>,
    /// Write the model's `cartesian_motion` instead: the end effector's desired world position,
    /// velocity and acceleration over time (CSV only, no engine, no plot).
    #[arg(long, conflicts_with_all = ["sine", "input", "wrench", "plot"])]
    cartesian: bool,
    /// Samples in the smoothing differentiator's window (CSV input without some derivatives).
    #[arg(long, default_value_t = 11)]
    smooth: usize,
    /// Wrench the end effector exerts on its environment: fx,fy,fz,mx,my,mz in its frame.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, value_parser = super::args::number)]
    wrench: Option<Vec<f64>>,
    /// Output CSV file [default: vdcgen-out/forces.csv; with --cartesian
    /// vdcgen-out/cartesian.csv].
    #[arg(long, short)]
    output: Option<PathBuf>,
    /// Output plot (PNG) [default: without --output, vdcgen-out/forces.png; with --output,
    /// none unless asked for].
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Write no plot.
    #[arg(long)]
    no_plot: bool,
}

impl Args {
    /// The arguments of the default run (`vdcgen` alone).
    pub fn default_run() -> Self {
        Args {
            model: super::args::ModelArg { model: None },
            engine: super::args::EngineArg { engine: None },
            rate: 1000.0,
            duration: None,
            sine: Vec::new(),
            input: None,
            delimiter: None,
            cartesian: false,
            smooth: 11,
            wrench: None,
            output: None,
            plot: None,
            no_plot: false,
        }
    }
}

/// The evaluated motion; per-cylinder quantities flattened sample-major (`[i * nc + c]`).
struct Results {
    motion: Sampled,
    cylinders: usize,
    strokes: Vec<f64>,
    rates: Vec<f64>,
    forces: Vec<f64>,
    /// Drive torques, flattened sample-major (`[i * drives + d]`).
    torques: Vec<f64>,
    base: Vec<[f64; 6]>,
    seconds: f64,
}

impl Results {
    fn row<'a>(&self, v: &'a [f64], i: usize) -> &'a [f64] {
        &v[i * self.cylinders..(i + 1) * self.cylinders]
    }

    fn column(&self, v: &[f64], c: usize) -> Vec<f64> {
        v.iter().skip(c).step_by(self.cylinders).copied().collect()
    }
}

fn motion(model: &Model, a: &Args) -> Result<Sampled, Failure> {
    if let Some(p) = &a.input {
        let options = ReadOptions { window: super::args::smooth_window(a.smooth)?, delimiter: a.delimiter };
        let m = trajectory::read_csv_file(p, model, &options).map_err(Failure::usage)?;
        warn_spikes(model, &m, &p.display().to_string());
        return Ok(m);
    }
    let duration = a.duration.unwrap_or(10.0);
    samples(a.rate, duration)?;
    let mut sines = trajectory::reference(model);
    if !a.sine.is_empty() {
        for s in sines.iter_mut() {
            s.amplitude = 0.0;
        }
        for spec in &a.sine {
            let parts: Vec<&str> = spec.split(':').collect();
            let bad = || {
                Failure::usage(format!(
                    "--sine {spec}: expected NAME:AMPLITUDE:HZ[:KIND], e.g. theta1:0.1745:0.15 or \
                     theta1:0.1745:0.15:velocity"
                ))
            };
            let (name, amp, freq, kind) = match parts[..] {
                [name, amp, freq] => (name, amp, freq, MotionKind::Position),
                [name, amp, freq, "position"] => (name, amp, freq, MotionKind::Position),
                [name, amp, freq, "velocity"] => (name, amp, freq, MotionKind::Velocity),
                _ => return Err(bad()),
            };
            let k = model.coordinates.iter().position(|c| c.name == name).ok_or_else(|| {
                let names: Vec<&str> = model.coordinates.iter().map(|c| c.name.as_str()).collect();
                Failure::usage(format!(
                    "--sine {spec}: no coordinate `{name}` (the model has {})",
                    names.join(", ")
                ))
            })?;
            let (amplitude, frequency) = (amp.parse().map_err(|_| bad())?, freq.parse().map_err(|_| bad())?);
            sines[k] = Sine { centre: sines[k].centre, amplitude, frequency, kind };
        }
    }
    Ok(trajectory::sample_sines(&sines, a.rate, duration))
}

/// The number of samples of `duration` s at `rate` Hz, checked before anything is allocated or
/// written: both positive and finite, and at most [`trajectory::MAX_SAMPLES`] samples.
fn samples(rate: f64, duration: f64) -> Result<usize, Failure> {
    if !(rate > 0.0 && rate.is_finite()) {
        return Err(Failure::usage(format!(
            "--rate {rate}: expected a positive number of samples per second"
        )));
    }
    if !(duration > 0.0 && duration.is_finite()) {
        return Err(Failure::usage(format!("--duration {duration}: expected a positive number of seconds")));
    }
    let n = (duration * rate).round() + 1.0;
    if n > trajectory::MAX_SAMPLES as f64 {
        return Err(Failure::usage(format!(
            "--duration {duration} s at --rate {rate} Hz is {n:.0} samples, more than the {} a motion may \
             have (every sample is kept for the plot and the summary): shorten the duration or lower the rate",
            trajectory::MAX_SAMPLES
        )));
    }
    Ok(n as usize)
}

/// At most this many spikes are shown per coordinate, then how many more.
const SPIKES_SHOWN: usize = 3;

/// Warns, on standard error, of the spikes in the accelerations differentiated from a motion
/// file ([`Sampled::spikes`]), with the window that would flatten them.
fn warn_spikes(model: &Model, m: &Sampled, file: &str) {
    let Some(window) = m.derivatives.window() else {
        return;
    };
    let spikes = m.spikes();
    // Five times the window lowers a corner's peak five times; no more than the samples.
    let n = m.time.len();
    let wider = (5 * window).min(if n % 2 == 1 { n } else { n - 1 });
    let remedy = if wider > window {
        format!("smooth over more samples (`--smooth {wider}`; now {window}) or give")
    } else {
        format!("the file is too short for a wider window than {window} samples: give")
    };
    for (k, c) in model.coordinates.iter().enumerate() {
        let own: Vec<_> = spikes.iter().filter(|s| s.coordinate == k).collect();
        let u = unit_suffix(c.kind, 2).replace("_per_", "/").replace("s2", "s²");
        for s in own.iter().take(SPIKES_SHOWN) {
            // A median of rounding noise shows as 0, not −0.0000.
            let median = if s.median.abs() < 5e-5 { 0.0 } else { s.median };
            eprintln!(
                "warning: {file}: the differentiated acceleration of `{}` jumps to {:.4} {u} at t = {} s \
                 (the median is {:.4} {u}, the median deviation {:.2e} {u}): the motion has a corner \
                 there (a hold–ramp–hold, a step in the rate?) with no finite acceleration, and the \
                 forces near it are artefacts of the {window}-sample window; {remedy} `{}_ddot`",
                c.name, s.acceleration, s.time, median, s.mad, c.name
            );
        }
        if own.len() > SPIKES_SHOWN {
            eprintln!("warning: {file}: … and {} more spikes in `{}`", own.len() - SPIKES_SHOWN, c.name);
        }
    }
}

fn evaluate(
    model: &Model,
    e: &mut dyn Engine,
    motion: Sampled,
    wrench: [f64; 6],
) -> Result<Results, Failure> {
    let n = motion.time.len();
    let nc = model.cylinders.len();
    // Buffers sized up front: the timed loop below allocates nothing.
    let mut r = Results {
        cylinders: nc,
        strokes: Vec::with_capacity(n * nc),
        rates: Vec::with_capacity(n * nc),
        forces: Vec::with_capacity(n * nc),
        torques: Vec::with_capacity(n * model.drives.len()),
        base: Vec::with_capacity(n),
        seconds: 0.0,
        motion,
    };
    let progress = n >= 200_000;
    let start = Instant::now();
    for i in 0..n {
        let m = &r.motion;
        e.evaluate(&m.theta[i], &m.theta_dot[i], &m.theta_ddot[i], &wrench)
            .map_err(|err| Failure::Domain(format!("at t = {} s: {err}", m.time[i])))?;
        r.strokes.extend_from_slice(&e.strokes()[..nc]);
        r.rates.extend_from_slice(&e.stroke_rates()[..nc]);
        r.forces.extend_from_slice(&e.actuator_forces()[..nc]);
        r.torques.extend_from_slice(e.actuator_torques());
        r.base.push(e.base_reaction());
        if progress && i % (n / 10) == 0 && i > 0 {
            eprintln!("  {:>3} % ({i} of {n} samples)", 100 * i / n);
        }
    }
    r.seconds = start.elapsed().as_secs_f64();
    Ok(r)
}

fn write_csv(path: &Path, model: &Model, r: &Results, engine: &str) -> std::io::Result<()> {
    vdcgen::output::create_parent(path)?;
    let mut w = AtomicFile::create(path)?;
    writeln!(w, "# vdcgen trajectory: model {}, {} engine, {}", model.name, engine, r.motion.derivatives)?;
    let mut head = vec!["time_s".to_string()];
    for (order, suffix) in [(0, ""), (1, "_dot"), (2, "_ddot")] {
        for c in &model.coordinates {
            head.push(format!("{}{suffix}_{}", c.name, unit_suffix(c.kind, order)));
        }
    }
    for c in &model.cylinders {
        head.push(format!("stroke_{}_m", c.name));
    }
    for c in &model.cylinders {
        head.push(format!("stroke_rate_{}_m_per_s", c.name));
    }
    for c in &model.cylinders {
        head.push(format!("force_{}_N", c.name));
    }
    // A group of identical cylinders: the force of each, beside the group's.
    let groups: Vec<(usize, &Cylinder)> =
        model.cylinders.iter().enumerate().filter(|(_, c)| c.count > 1).collect();
    for (_, c) in &groups {
        head.push(format!("force_{}_each_N", c.name));
    }
    for d in &model.drives {
        head.push(format!("torque_{}_Nm", d.name));
    }
    head.extend(
        ["base_fx_N", "base_fy_N", "base_fz_N", "base_mx_Nm", "base_my_Nm", "base_mz_Nm"].map(String::from),
    );
    writeln!(w, "{}", head.join(","))?;
    let m = &r.motion;
    for i in 0..m.time.len() {
        let row = std::iter::once(m.time[i])
            .chain(m.theta[i].iter().copied())
            .chain(m.theta_dot[i].iter().copied())
            .chain(m.theta_ddot[i].iter().copied())
            .chain(r.row(&r.strokes, i).iter().copied())
            .chain(r.row(&r.rates, i).iter().copied())
            .chain(r.row(&r.forces, i).iter().copied())
            .chain(groups.iter().map(|(k, c)| c.force_of_each(r.row(&r.forces, i)[*k])))
            .chain(r.torques[i * model.drives.len()..(i + 1) * model.drives.len()].iter().copied())
            .chain(r.base[i].iter().copied())
            .map(|v| format!("{}", if v == 0.0 { 0.0 } else { v }))
            .collect::<Vec<_>>();
        writeln!(w, "{}", row.join(","))?;
    }
    w.commit()
}

fn plot(path: &Path, model: &Model, r: &Results) -> Result<(), Failure> {
    let series: Vec<vdcgen::plot::Series> = model
        .cylinders
        .iter()
        .enumerate()
        .map(|(k, c)| vdcgen::plot::Series {
            name: c.name.clone(),
            force_n: r.column(&r.forces, k),
            stroke_m: r.column(&r.strokes, k),
            limits: model.hydraulics.map(|h| {
                let (a, b) = (c.piston_area(), c.annulus_area());
                vdcgen::plot::Limits::new(a, b, c.stroke, h.supply_pressure, h.return_pressure)
            }),
        })
        .collect();
    // The per-coordinate account of a mixed motion is in the CSV and the summary; the title
    // keeps to one line.
    let how = match &r.motion.derivatives {
        Derivatives::Mixed { window, .. } => format!(
            "rates and accelerations partly given, partly by a smoothing differentiator over {window} samples"
        ),
        d => d.to_string(),
    };
    let title = format!("{}: cylinder forces and strokes ({how})", model.name);
    vdcgen::plot::forces_png(path, &title, &r.motion.time, &series).map_err(Failure::usage)
}

/// Runs `vdcgen trajectory`; with `draw`, also the SVG of the model at home (the default run).
pub fn run(a: Args, draw: bool) -> Result<(), Failure> {
    let loaded = a.model.load()?;
    let default = if a.cartesian { "vdcgen-out/cartesian.csv" } else { "vdcgen-out/forces.csv" };
    let output = a.output.clone().unwrap_or_else(|| PathBuf::from(default));
    // The plot: asked for by --plot, or the default run's beside the default CSV; an explicit
    // --output alone writes only that file.
    let png = match (&a.plot, &a.output) {
        _ if a.no_plot || a.cartesian => None,
        (Some(p), _) => Some(p.clone()),
        (None, None) => Some(output.with_extension("png")),
        (None, Some(_)) => None,
    };
    let svg = draw.then(|| output.with_file_name("manipulator.svg"));
    let inputs: Vec<&Path> = loaded.path.iter().chain(&a.input).map(PathBuf::as_path).collect();
    for out in std::iter::once(&output).chain(&png).chain(&svg) {
        super::refuse_input(out, inputs.iter().copied())?;
    }
    let model = loaded.model;
    if a.cartesian {
        return cartesian(&model, &a, &output);
    }
    let w = match &a.wrench {
        None => [0.0; 6],
        Some(w) if w.len() == 6 => [w[0], w[1], w[2], w[3], w[4], w[5]],
        Some(w) => return Err(Failure::usage(format!("--wrench has {} values, expected 6", w.len()))),
    };
    let mut e = engine(&model, a.engine.engine)?;
    let m = motion(&model, &a)?;
    super::plausible::warn_peaks(&model, &m.theta_dot, &m.theta_ddot);
    let r = evaluate(&model, e.as_mut(), m, w)?;
    write_csv(&output, &model, &r, e.name())
        .map_err(|err| Failure::usage(format!("cannot write {}: {err}", output.display())))?;
    if let Some(p) = &png {
        plot(p, &model, &r)?;
    }
    let svg = if let Some(p) = svg {
        let home = model.home();
        let zeros = vec![0.0; home.len()];
        e.evaluate(&home, &zeros, &zeros, &[0.0; 6])
            .map_err(|err| Failure::Domain(format!("at home: {err}")))?;
        let text = vdcgen::draw::svg(&model, e.as_ref(), &format!("{} at home", model.name));
        super::write_file(&p, text.as_bytes())?;
        Some(p)
    } else {
        None
    };
    summary(&model, &r, e.name(), &output, png.as_deref(), svg.as_deref());
    Ok(())
}

/// `vdcgen trajectory --cartesian`: the model's Cartesian path sampled at `--rate` over its
/// duration (or `--duration`), to CSV.
fn cartesian(model: &Model, a: &Args, output: &Path) -> Result<(), Failure> {
    let path = CartesianPath::of_model(model)
        .map_err(|e| Failure::Domain(e.to_string()))?
        .ok_or_else(|| Failure::usage(format!("model `{}` has no `cartesian_motion`", model.name)))?;
    let duration = a.duration.unwrap_or(path.duration());
    let n = samples(a.rate, duration)?;
    let write = || -> std::io::Result<(f64, f64)> {
        vdcgen::output::create_parent(output)?;
        let mut w = AtomicFile::create(output)?;
        writeln!(
            w,
            "# vdcgen trajectory --cartesian: model {}, end-effector frame origin in world axes",
            model.name
        )?;
        writeln!(
            w,
            "time_s,x_m,y_m,z_m,x_dot_m_per_s,y_dot_m_per_s,z_dot_m_per_s,x_ddot_m_per_s2,y_ddot_m_per_s2,z_ddot_m_per_s2"
        )?;
        let (mut speed, mut accel) = (0.0f64, 0.0f64);
        for k in 0..n {
            let t = k as f64 / a.rate;
            let (p, v, acc) = path.at(t);
            speed = speed.max(v.iter().map(|x| x * x).sum::<f64>().sqrt());
            accel = accel.max(acc.iter().map(|x| x * x).sum::<f64>().sqrt());
            let row: Vec<String> = std::iter::once(t)
                .chain(p)
                .chain(v)
                .chain(acc)
                .map(|x| format!("{}", if x == 0.0 { 0.0 } else { x }))
                .collect();
            writeln!(w, "{}", row.join(","))?;
        }
        w.commit()?;
        Ok((speed, accel))
    };
    let (speed, accel) =
        write().map_err(|err| Failure::usage(format!("cannot write {}: {err}", output.display())))?;
    let axes: Vec<&str> =
        ["x", "y", "z"].into_iter().zip(path.controlled()).filter(|(_, c)| *c).map(|(a, _)| a).collect();
    let corners: Vec<String> =
        path.waypoints().iter().map(|p| format!("({:.4}, {:.4}, {:.4})", p[0], p[1], p[2])).collect();
    outln!(
        "model `{}`: Cartesian path over {} (of {:.3} s), {} samples",
        model.name,
        axes.join(", "),
        path.duration(),
        n
    );
    outln!("  corners (m, home first and last): {}", corners.join(" → "));
    outln!(
        "  {} legs of {:.3} s, quintic, at rest at every corner",
        path.waypoints().len() - 1,
        path.segment_duration()
    );
    outln!("  peak speed {speed:.4} m/s, peak acceleration {accel:.4} m/s²");
    outln!("  wrote {}", output.display());
    Ok(())
}

fn summary(model: &Model, r: &Results, engine: &str, csv: &Path, png: Option<&Path>, svg: Option<&Path>) {
    let n = r.motion.time.len();
    let span = r.motion.time.last().copied().unwrap_or(0.0) - r.motion.time.first().copied().unwrap_or(0.0);
    outln!("model `{}`: {} samples over {:.3} s, {} engine", model.name, n, span, engine);
    outln!("  motion: {}", r.motion.derivatives);
    outln!(
        "  evaluation: {:.1} ns per sample (engine call and copying its results), {:.0} samples/s",
        r.seconds * 1e9 / n as f64,
        n as f64 / r.seconds.max(1e-12)
    );
    outln!("  peak cylinder forces:");
    for (k, c) in model.cylinders.iter().enumerate() {
        let f = r.column(&r.forces, k);
        let (i, peak) =
            f.iter().copied().enumerate().max_by(|a, b| a.1.abs().total_cmp(&b.1.abs())).unwrap_or((0, 0.0));
        let (lo, hi) = f.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| (l.min(v), h.max(v)));
        let each = if c.count > 1 {
            format!(", {:.2} kN in each of {}", c.force_of_each(peak) / 1e3, c.count)
        } else {
            String::new()
        };
        outln!(
            "    {:<10} {:>9.2} kN at t = {:.3} s   (range {:.2} … {:.2} kN{each})",
            c.name,
            peak / 1e3,
            r.motion.time[i],
            lo / 1e3,
            hi / 1e3
        );
    }
    let nd = model.drives.len();
    if nd > 0 {
        outln!("  peak drive torques:");
    }
    for (k, d) in model.drives.iter().enumerate() {
        let (i, peak) = r
            .torques
            .iter()
            .skip(k)
            .step_by(nd)
            .copied()
            .enumerate()
            .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
            .unwrap_or((0, 0.0));
        outln!("    {:<10} {:>9.3} kN·m at t = {:.3} s", d.name, peak / 1e3, r.motion.time[i]);
    }
    outln!("  wrote {}", csv.display());
    if let Some(p) = png {
        outln!("  wrote {}", p.display());
    }
    if let Some(p) = svg {
        outln!("  wrote {}", p.display());
    }
}
