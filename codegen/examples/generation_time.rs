//! How long code generation takes, and how much memory it holds, per model file: the trace of
//! the recursion into the expression graph (`trace::trace`) and the whole generator
//! (`Config::generate`, refused past `limits::MAX_GENERATED_STRUCTURES`), each timed once, with
//! the process's peak resident memory after each (Linux `/proc/self/status`, `VmHWM`).
//!
//! ```sh
//! cargo run --release -p vdcgen-codegen --example generation_time -- chain10.yaml chain30.yaml
//! ```

use std::time::Instant;
use vdcgen_codegen::emit::Config;
use vdcgen_codegen::model::Model;

/// Peak resident memory so far, MB (0 where `/proc` has none).
fn peak_mb() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
        .map_or(0.0, |kb| kb / 1024.0)
}

fn main() {
    for path in std::env::args().skip(1) {
        let model = match Model::from_path(&path) {
            Ok(m) => m,
            Err(e) => {
                eprintln!("{e}");
                std::process::exit(2);
            }
        };
        let n = model.structures.len();
        let start = Instant::now();
        let traced = match vdcgen_codegen::trace::trace(&model) {
            Ok(t) => t,
            Err(e) => {
                eprintln!("{e}");
                std::process::exit(1);
            }
        };
        let trace_s = start.elapsed().as_secs_f64();
        let nodes = traced.graph.nodes().len();
        drop(traced);
        let trace_mb = peak_mb();
        let start = Instant::now();
        match Config::new().generate(&model) {
            Ok(g) => println!(
                "{n:>4} structures: trace {trace_s:.2} s ({nodes} nodes, peak {trace_mb:.0} MB); generate {:.2} s, \
                 {} bytes of code, peak {:.0} MB",
                start.elapsed().as_secs_f64(),
                g.code.len(),
                peak_mb()
            ),
            Err(e) => println!("{n:>4} structures: trace {trace_s:.2} s ({nodes} nodes, peak {trace_mb:.0} MB); {e}"),
        }
    }
}
