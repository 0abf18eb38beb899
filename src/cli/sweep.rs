//! `vdcgen sweep`: many closed-loop runs of one model across threads, one summary row per run
//! streamed to a CSV in run order.

use super::{load_model, Failure};
use serde_json::json;
use std::io::IsTerminal;
use std::path::PathBuf;
use vdcgen::simulate::sweep::{Cell, Row, Sweep};

/// Arguments of `vdcgen sweep`.
#[derive(clap::Args)]
pub struct Args {
    /// The sweep file (YAML): the settings every run shares and a `grid:` or `random:` of what
    /// varies (docs/sweep.md).
    sweep: PathBuf,
    /// Model file (default: ./model.yaml, else the compiled-in model).
    #[arg(long)]
    model: Option<PathBuf>,
    /// Runs at a time (default: the cores available).
    #[arg(long, short)]
    jobs: Option<usize>,
    /// CSV of the runs' summaries, one row per run in run order, written as they finish.
    #[arg(long, short)]
    output: Option<PathBuf>,
    /// Print the sweep's summary and every row as one JSON object.
    #[arg(long)]
    json: bool,
}

/// A cell as the CSV writes it: numbers in their shortest round-trip digits (as `vdcgen
/// simulate -o`), NaN as `NaN`, nothing as an empty field.
fn text(c: &Cell, digits: &mut ryu::Buffer) -> String {
    match c {
        Cell::Integer(n) => n.to_string(),
        Cell::Number(x) if x.is_finite() => digits.format_finite(*x).to_string(),
        Cell::Number(x) if x.is_nan() => "NaN".into(),
        Cell::Number(x) => if *x > 0.0 { "inf" } else { "-inf" }.into(),
        Cell::Bool(b) => b.to_string(),
        Cell::Text(t) => t.clone(),
        Cell::Empty => String::new(),
    }
}

fn json_of(c: &Cell) -> serde_json::Value {
    match c {
        Cell::Integer(n) => json!(n),
        Cell::Number(x) if x.is_finite() => json!(x),
        Cell::Bool(b) => json!(b),
        Cell::Text(t) => json!(t),
        Cell::Number(_) | Cell::Empty => serde_json::Value::Null,
    }
}

/// Runs `vdcgen sweep`.
pub fn run(a: Args) -> Result<(), Failure> {
    let loaded = load_model(a.model.as_deref())?;
    if let Some(out) = &a.output {
        super::refuse_input(out, loaded.path.iter().map(PathBuf::as_path).chain([a.sweep.as_path()]))?;
    }
    let model = loaded.model;
    let sweep = Sweep::from_path(&a.sweep, &model).map_err(Failure::usage)?;
    let jobs = match a.jobs {
        Some(0) => return Err(Failure::usage("--jobs 0: expected at least 1")),
        Some(j) => j,
        None => std::thread::available_parallelism().map_or(1, usize::from),
    };
    let columns = sweep.columns(&model);
    let cannot =
        |p: &PathBuf, e: &dyn std::fmt::Display| Failure::usage(format!("cannot write {}: {e}", p.display()));
    let mut csv = match &a.output {
        Some(p) => {
            vdcgen::output::create_parent(p).map_err(|e| cannot(p, &e))?;
            let file = std::fs::File::create(p).map_err(|e| cannot(p, &e))?;
            let mut w = csv::Writer::from_writer(file);
            w.write_record(&columns)
                .and_then(|()| w.flush().map_err(Into::into))
                .map_err(|e| cannot(p, &e))?;
            Some(w)
        }
        None => None,
    };
    let progress = std::io::stderr().is_terminal();
    let (n, start) = (sweep.len(), std::time::Instant::now());
    let (mut done, mut failed) = (0usize, Vec::<(usize, String)>::new());
    let mut rows = Vec::new();
    let mut digits = ryu::Buffer::new();
    let mut on_row = |row: Row| -> std::io::Result<()> {
        let cells = row.cells(&model);
        if let Some(w) = csv.as_mut() {
            w.write_record(cells.iter().map(|c| text(c, &mut digits)))?;
            // Each row on disk as it comes: a long sweep's CSV can be read while it runs.
            w.flush()?;
        }
        if a.json {
            rows.push(
                columns.iter().cloned().zip(cells.iter().map(json_of)).collect::<serde_json::Map<_, _>>(),
            );
        }
        if let Err(e) = &row.outcome {
            failed.push((row.index, e.clone()));
        }
        done += 1;
        if progress {
            let f = if failed.is_empty() { String::new() } else { format!(", {} failed", failed.len()) };
            eprint!("\r  {done}/{n} runs{f}, {:.0} s ", start.elapsed().as_secs_f64());
        }
        Ok(())
    };
    let result = sweep.run(&model, jobs, &mut on_row);
    if progress {
        eprintln!();
    }
    let out_name = a.output.as_ref().map_or("the CSV".into(), |p| p.display().to_string());
    result.map_err(|e| Failure::usage(format!("cannot write {out_name}: {e}")))?;
    let wall = start.elapsed().as_secs_f64();
    if a.json {
        outln!(
            "{}",
            json!({
                "model": model.name,
                "runs": n,
                "failed": failed.len(),
                "jobs": jobs,
                "wall_time_s": wall,
                "rows": rows,
            })
        );
    } else {
        outln!("model `{}`: {n} runs on {jobs} threads in {wall:.1} s, {} failed", model.name, failed.len());
        for (i, e) in failed.iter().take(10) {
            outln!("  run {i} failed: {e}");
        }
        if failed.len() > 10 {
            outln!("  … and {} more (the CSV's `error` column)", failed.len() - 10);
        }
        if let Some(p) = &a.output {
            outln!("wrote {}", p.display());
        }
    }
    if failed.is_empty() {
        Ok(())
    } else {
        Err(Failure::Domain(format!("{} of {n} runs failed (their rows say why)", failed.len())))
    }
}
