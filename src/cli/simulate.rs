//! `vdcgen simulate`: the closed loop of the hydraulic manipulator under a controller: a CSV streamed tick by tick and a summary.

use super::{load_model, Failure};
use clap::ValueEnum;
use serde_json::json;
use std::io::Write;
use std::path::PathBuf;
use vdcgen::codegen::model::Model;
use vdcgen::output::AtomicFile;
use vdcgen::simulate::closed_loop::{
    self, ControllerKind, Engines, LoopOptions, Motion, Prepared, Settings, Uncertainty,
};
use vdcgen::simulate::figure::{self, Panel};

/// The controller closing the loop.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum ControllerArg {
    /// The VDC controller with the model's gains.
    Vdc,
    /// The required forces and flows of the desired motion with exact parameters, no feedback
    /// (the VDC controller with zero gains, fed the desired motion).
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
    /// The model file's joint damping (`joint_damping:`), passive triangle joints included
    /// (model.yaml: vdc-control.md §3.5's 0.1 N·m·s/rad at θ1, q11, q12, q21, q22, 5.73 at θ2);
    /// an error for a model without the section.
    #[arg(long)]
    damping: bool,
    /// Where the controller's estimates start.
    #[arg(long, value_enum, default_value = "published")]
    uncertainty: UncertaintyArg,
    /// Seed of the sensor noise (with --noise).
    #[arg(long, default_value_t = 23341)]
    seed: u64,
    /// A payload at the end effector, kg: a point mass in the plant only (the controller keeps
    /// the model's masses).
    #[arg(long, default_value_t = 0.0, value_parser = super::args::number)]
    payload: f64,
    /// Plant step, s; must divide the controller's sample time (default: the sample time, the
    /// step-size study's choice).
    #[arg(long)]
    plant_step: Option<f64>,
    /// CSV output, streamed tick by tick (kept up to the failing tick if the run stops).
    #[arg(long, short)]
    output: Option<PathBuf>,
    /// PNG figure: tracking errors, chamber pressures, valve commands and a few estimates
    /// (written also when the run stops early).
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Print the summary as one JSON object.
    #[arg(long)]
    json: bool,
}

/// Runs of at least this many ticks (100 s at 1 kHz) print their progress.
const PROGRESS_TICKS: usize = 100_000;

/// Runs `vdcgen simulate`.
pub fn run(a: Args) -> Result<(), Failure> {
    let loaded = load_model(a.model.as_deref())?;
    let motion_file = (!matches!(a.motion.as_str(), "joint" | "cartesian")).then(|| PathBuf::from(&a.motion));
    for out in a.output.iter().chain(&a.plot) {
        super::refuse_input(out, loaded.path.iter().chain(&motion_file).map(PathBuf::as_path))?;
    }
    let model = loaded.model;
    let motion = match a.motion.as_str() {
        "joint" => Motion::Joint,
        "cartesian" => Motion::Cartesian,
        file => {
            let path = std::path::Path::new(file);
            if !path.exists() {
                return Err(Failure::usage(format!(
                    "--motion {file}: expected `joint`, `cartesian` or a CSV file (no file {file})"
                )));
            }
            let options = vdcgen::trajectory::ReadOptions::window(super::args::smooth_window(a.smooth)?);
            Motion::Samples(
                vdcgen::trajectory::read_csv_file(path, &model, &options).map_err(Failure::usage)?,
            )
        }
    };
    let mut settings = Settings::new(motion);
    settings.duration = match a.duration {
        Some(d) if d > 0.0 && d.is_finite() => Some(d),
        Some(d) => {
            return Err(Failure::usage(format!("--duration {d}: expected a positive number of seconds")))
        }
        None => None,
    };
    settings.controller = match a.controller {
        ControllerArg::Vdc => ControllerKind::Vdc,
        ControllerArg::Feedforward => ControllerKind::Feedforward,
        ControllerArg::None => ControllerKind::None,
    };
    settings.adaptation = !a.no_adaptation;
    settings.noise = a.noise;
    settings.seed = a.seed;
    settings.uncertainty = match a.uncertainty {
        UncertaintyArg::Published => Uncertainty::Published,
        UncertaintyArg::None => Uncertainty::None,
    };
    settings.damping = a.damping;
    settings.plant_step = a.plant_step;
    settings.payload_kg = a.payload;
    // Checked before any output is opened: a usage error (exit 2), not a stopped run.
    let Prepared { model, plant, options: o } = settings.prepare(&model).map_err(Failure::usage)?;
    let ticks = closed_loop::check(&model, &o).map_err(Failure::usage)?;
    let columns = closed_loop::columns(&model, o.noise);
    let start = std::time::Instant::now();
    let mut file = match &a.output {
        Some(p) => {
            let cannot = |e: std::io::Error| Failure::usage(format!("cannot write {}: {e}", p.display()));
            vdcgen::output::create_parent(p).map_err(cannot)?;
            let mut w = AtomicFile::create(p).map_err(cannot)?;
            writeln!(w, "{}", columns.join(",")).map_err(cannot)?;
            Some(CsvWriter::new(w, columns.len()))
        }
        None => None,
    };
    let mut figure = a.plot.as_ref().map(|_| Figure::new(&model, &o, &columns, ticks));
    // A long run says how far it is, every tenth, on standard error.
    let (progress, mut done) = (ticks >= PROGRESS_TICKS, 0usize);
    let mut sink = |row: &[f64], _state: &[f64]| -> std::io::Result<()> {
        done += 1;
        if progress && done % (ticks / 10) == 0 && done < ticks {
            eprintln!("  {:>3} % ({done} of {ticks} ticks)", 100 * done / ticks);
        }
        if let Some(f) = figure.as_mut() {
            f.push(row);
        }
        match file.as_mut() {
            Some(w) => w.push(row),
            None => Ok(()),
        }
    };
    let result = closed_loop::run_plant(&model, &plant, &o, Engines::COMPILED_IN, &mut sink);
    if let Some(w) = file.take() {
        let p = a.output.as_deref().unwrap_or(std::path::Path::new("the CSV"));
        w.finish().map_err(|e| Failure::usage(format!("cannot write {}: {e}", p.display())))?;
    }
    // The real-time factor over the whole run, the CSV's last rows written.
    let result = result.map(|mut s| {
        s.real_time_factor = s.duration / start.elapsed().as_secs_f64();
        s
    });
    if let (Some(f), Some(p)) = (&figure, &a.plot) {
        f.write(&model, p).map_err(Failure::usage)?;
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
        let (rms, max) = (s.coordinate_error_rms[j], s.coordinate_error_max[j]);
        if rms.is_finite() && max.is_finite() {
            outln!("  {:<12} error RMS {rms:.4e}, max {max:.4e}", c.name);
        } else {
            // A Cartesian motion gives no desired coordinates to compare with (JSON: null).
            outln!("  {:<12} error —  (no desired coordinates: the motion is Cartesian)", c.name);
        }
    }
    outln!("  valves saturated   {:.2} % of ticks", 100.0 * s.valve_saturated_fraction);
    outln!("  estimates in bounds {}", s.estimates_within_bounds);
    outln!("  power balance error {:.2e} (relative)", s.power_balance_error);
    outln!("  real-time factor    {:.0}", s.real_time_factor);
    for p in a.output.iter().chain(&a.plot) {
        outln!("wrote {}", p.display());
    }
    Ok(())
}

/// The plot's data, every `every`-th tick (at most about 3000 points per series, so memory stays
/// flat in the duration).
struct Figure {
    every: usize,
    count: usize,
    time: Vec<f64>,
    panels: Vec<Panel>,
    /// Per panel, per series: how to get its value from a row and the controller state.
    sources: Vec<Vec<Source>>,
}

/// Where a plotted value comes from.
enum Source {
    /// `scale · (row[a] − row[b])`.
    Difference(usize, usize, f64),
    /// The end effector's distance from its desired position, mm.
    Tcp(usize, usize),
    /// `scale · row[a]`.
    Column(usize, f64),
}

impl Figure {
    fn new(model: &Model, o: &LoopOptions, columns: &[String], ticks: usize) -> Self {
        let col = |name: &str| columns.iter().position(|c| c == name).unwrap_or(0);
        let mut panels = Vec::new();
        let mut sources = Vec::new();
        let mut add = |caption: &str, y: &str, series: Vec<(String, Source)>| {
            let (names, src): (Vec<String>, Vec<Source>) = series.into_iter().unzip();
            panels.push(Panel {
                caption: caption.into(),
                y_label: y.into(),
                series: names.into_iter().map(|n| (n, Vec::new())).collect(),
            });
            sources.push(src);
        };
        add(
            "TCP tracking error",
            "|p − p_d| [mm]",
            vec![("TCP".into(), Source::Tcp(col("tcp_x_m"), col("tcp_desired_x_m")))],
        );
        if !matches!(o.motion, Motion::Cartesian) {
            let series = model
                .coordinates
                .iter()
                .map(|c| {
                    let u = vdcgen::trajectory::unit_suffix(c.kind, 0);
                    let (a, b) = (col(&format!("{}_{u}", c.name)), col(&format!("{}_desired_{u}", c.name)));
                    (c.name.clone(), Source::Difference(a, b, 1e3))
                })
                .collect();
            add("Coordinate tracking errors", "θ − θ_d [mrad or mm]", series);
        }
        let mut p = Vec::new();
        for c in &model.cylinders {
            p.push((
                format!("{} pa", c.name),
                Source::Column(col(&format!("pressure_a_{}_Pa", c.name)), 1e-5),
            ));
            p.push((
                format!("{} pb", c.name),
                Source::Column(col(&format!("pressure_b_{}_Pa", c.name)), 1e-5),
            ));
        }
        add("Chamber pressures", "Pressure [bar]", p);
        let v = model
            .cylinders
            .iter()
            .map(|c| (c.name.clone(), Source::Column(col(&format!("valve_{}", c.name)), 1.0)))
            .collect();
        add("Valve commands", "u", v);
        if o.controller != ControllerKind::None {
            // A few of the CSV's estimate columns over their true values: the heaviest moving
            // body's mass, and per cylinder the Coulomb friction F_C+ and 1/β.
            let mut e = Vec::new();
            let heavy = model.bodies.iter().skip(1).max_by(|a, b| a.mass.total_cmp(&b.mass));
            if let Some(b) = heavy.filter(|b| b.mass > 0.0) {
                e.push((
                    format!("mass {}", b.name),
                    Source::Column(col(&format!("mass_estimate_{}_kg", b.name)), 1.0 / b.mass),
                ));
            }
            let beta = model.hydraulics.map_or(0.0, |h| h.bulk_modulus);
            for c in model.cylinders.iter().take(model.controller.cylinders.len()) {
                if let Some(f) = c.friction.filter(|f| f.parameters[0] > 0.0) {
                    e.push((
                        format!("F_C+ {}", c.name),
                        Source::Column(
                            col(&format!("coulomb_pos_estimate_{}_N", c.name)),
                            1.0 / f.parameters[0],
                        ),
                    ));
                }
                e.push((
                    format!("1/β {}", c.name),
                    Source::Column(col(&format!("inverse_bulk_modulus_estimate_{}_per_Pa", c.name)), beta),
                ));
            }
            add("Estimates / true values", "estimate / true", e);
        }
        Figure { every: ticks.div_ceil(3000).max(1), count: 0, time: Vec::new(), panels, sources }
    }

    fn push(&mut self, row: &[f64]) {
        self.count += 1;
        if !(self.count - 1).is_multiple_of(self.every) {
            return;
        }
        self.time.push(row[0]);
        for (panel, sources) in self.panels.iter_mut().zip(&self.sources) {
            for ((_, values), s) in panel.series.iter_mut().zip(sources) {
                values.push(match *s {
                    Source::Difference(a, b, k) => k * (row[a] - row[b]),
                    Source::Tcp(a, b) => {
                        1e3 * (0..3).map(|i| (row[a + i] - row[b + i]).powi(2)).sum::<f64>().sqrt()
                    }
                    Source::Column(a, k) => k * row[a],
                });
            }
        }
    }

    fn write(&self, model: &Model, path: &std::path::Path) -> Result<(), String> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
        }
        figure::write_png(path, &format!("{}: closed-loop simulation", model.name), &self.time, &self.panels)
    }
}

/// The CSV's rows, formatted and written on a second thread while the simulation runs.
///
/// Rows are gathered in batches of [`CsvWriter::BATCH`]; a full batch goes over a bounded
/// channel to the writer thread, which formats it (`ryu`: shortest round-trip digits, as
/// `Display` gives them, about three times faster) into one reused text buffer, sends the
/// emptied batch back for reuse and writes the text: after the first few batches nothing
/// allocates, and at most `DEPTH + 2` batches exist, so memory stays flat in the duration
/// (about 5 MB at the model's 75 columns).
struct CsvWriter {
    batch: Vec<f64>,
    width: usize,
    full: std::sync::mpsc::SyncSender<Vec<f64>>,
    empty: std::sync::mpsc::Receiver<Vec<f64>>,
    thread: std::thread::JoinHandle<std::io::Result<AtomicFile>>,
}

impl CsvWriter {
    /// Rows per batch.
    const BATCH: usize = 256;
    /// Full batches in flight: enough for the simulation to run on while the writer waits
    /// for the disk (a sync of [`CsvWriter::SYNC_BYTES`]).
    const DEPTH: usize = 32;
    /// Bytes written between syncs.
    const SYNC_BYTES: usize = 8 << 20;

    fn new(mut out: AtomicFile, width: usize) -> Self {
        let (full, rows) = std::sync::mpsc::sync_channel::<Vec<f64>>(Self::DEPTH);
        let (recycle, empty) = std::sync::mpsc::channel::<Vec<f64>>();
        let thread = std::thread::spawn(move || -> std::io::Result<AtomicFile> {
            let mut digits = ryu::Buffer::new();
            // A batch's text, formatted whole and written in one call (not line by line
            // through the file's buffer: one copy of 40 MB less in a 30 s run).
            let mut text = Vec::with_capacity(Self::BATCH * 24 * width);
            let mut unsynced = 0usize;
            for mut batch in rows {
                text.clear();
                for row in batch.chunks(width.max(1)) {
                    for (i, &v) in row.iter().enumerate() {
                        if i > 0 {
                            text.push(b',');
                        }
                        text.extend_from_slice(if v.is_finite() {
                            digits.format_finite(v).as_bytes()
                        } else if v.is_nan() {
                            b"NaN"
                        } else if v > 0.0 {
                            b"inf"
                        } else {
                            b"-inf"
                        });
                    }
                    text.push(b'\n');
                }
                batch.clear();
                // The simulation may have finished and dropped its end: then nobody reuses it.
                let _ = recycle.send(batch);
                out.write_all(&text)?;
                unsynced += text.len();
                if unsynced >= Self::SYNC_BYTES {
                    // To disk while the simulation runs: the sync before the rename then has
                    // only the tail to write (it was a third of a 30 s run's wall time).
                    out.sync_data()?;
                    unsynced = 0;
                }
            }
            out.flush()?;
            Ok(out)
        });
        CsvWriter { batch: Vec::with_capacity(Self::BATCH * width), width, full, empty, thread }
    }

    /// Queues one row.
    fn push(&mut self, row: &[f64]) -> std::io::Result<()> {
        self.batch.extend_from_slice(row);
        if self.batch.len() >= Self::BATCH * self.width {
            let next = self.empty.try_recv().unwrap_or_else(|_| Vec::with_capacity(Self::BATCH * self.width));
            let batch = std::mem::replace(&mut self.batch, next);
            if self.full.send(batch).is_err() {
                // The writer stopped on an error; `finish` reports it.
                return Err(std::io::Error::other("the CSV writer stopped"));
            }
        }
        Ok(())
    }

    /// Writes the last rows, waits for the writer and renames the file into place (only when
    /// every row was written: a failed write leaves any old file as it was).
    fn finish(self) -> std::io::Result<()> {
        let CsvWriter { batch, full, thread, .. } = self;
        if !batch.is_empty() {
            let _ = full.send(batch);
        }
        drop(full);
        thread.join().unwrap_or_else(|_| Err(std::io::Error::other("the CSV writer panicked")))?.commit()
    }
}
