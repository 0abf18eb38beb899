//! Many closed-loop runs of one model: a grid (the Cartesian product of listed values) or a
//! random sample over the payload, the noise seed, the controller's initial uncertainty, its
//! gains and the motion, run across threads (`vdcgen sweep`, Python's `vdcgen.sweep`).
//!
//! A sweep is read from a small YAML file ([`Sweep::from_path`], the format of docs/sweep.md):
//! the settings every run shares (`vdcgen simulate`'s), then `grid:` or `random:`. Run `i` is
//! [`Sweep::settings`]`(i)` prepared by [`Settings::prepare`] and run by
//! [`closed_loop::run_plant`]: exactly the run `vdcgen simulate` makes with those settings.
//! The runs are drawn and listed before any starts, so the rows do not depend on how many
//! threads run them, nor on the order in which they finish.
//!
//! ```
//! use vdcgen::codegen::model::Model;
//! use vdcgen::simulate::sweep::Sweep;
//!
//! let model = Model::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/model.yaml")).unwrap();
//! let text = "motion: joint\nduration: 0.05\ngrid:\n  payload_kg: [0, 100]\n";
//! let sweep = Sweep::from_str_named(text, "sweep.yaml", ".".as_ref(), &model).unwrap();
//! let mut rows = Vec::new();
//! sweep.run(&model, 2, &mut |row| { rows.push(row); Ok(()) }).unwrap();
//! assert_eq!(rows.len(), 2);
//! assert!(rows.iter().all(|r| r.outcome.is_ok()));
//! ```

mod file;
mod row;

pub use file::SweepError;
pub use row::{Cell, Row};

use crate::simulate::closed_loop::{self, Engines, Gain, Motion, Settings, Uncertainty};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use vdcgen_codegen::model::Model;

/// What a sweep varies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// `payload_kg`: a point mass at the end effector in the plant only, kg.
    Payload,
    /// `seed`: the sensor noise's seed.
    Seed,
    /// `uncertainty`: `published`, `none` or a factor of the published uncertainty.
    Uncertainty,
    /// `motion`: `joint`, `cartesian` or a motion CSV file.
    Motion,
    /// A controller gain (`joint_gain_<c>`, `cartesian_gain_<axis>`, `position_gain_<cyl>`,
    /// `force_gain_<cyl>`).
    Gain(Gain),
}

/// A varied quantity's value in one run.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A number (a mass, a gain, an uncertainty factor).
    Number(f64),
    /// A noise seed.
    Integer(u64),
    /// A word or a file name (`published`, `none`, `joint`, `cartesian`, `path.csv`).
    Text(String),
}

/// A sweep: the shared settings and every run's values of the varied quantities.
#[derive(Debug, Clone)]
pub struct Sweep {
    base: Settings,
    varied: Vec<(String, Quantity)>,
    runs: Vec<Vec<Value>>,
    /// The motions the runs name, read once: the value as written and the motion.
    motions: Vec<(String, Motion)>,
}

impl Sweep {
    /// The number of runs.
    pub fn len(&self) -> usize {
        self.runs.len()
    }

    /// Whether the sweep has no runs (never, for a sweep read from a file).
    pub fn is_empty(&self) -> bool {
        self.runs.is_empty()
    }

    /// The varied quantities' names, in the file's order (the CSV's columns after `run`).
    pub fn varied(&self) -> impl Iterator<Item = &str> {
        self.varied.iter().map(|(n, _)| n.as_str())
    }

    /// Run `index`'s values of the varied quantities (`None` past the last run).
    pub fn values(&self, index: usize) -> Option<&[Value]> {
        self.runs.get(index).map(Vec::as_slice)
    }

    /// Run `index`'s settings: the shared ones with its values applied (`None` past the last
    /// run).
    pub fn settings(&self, index: usize) -> Option<Settings> {
        let mut s = self.base.clone();
        for ((_, q), v) in self.varied.iter().zip(self.runs.get(index)?) {
            apply(&mut s, *q, v, &self.motions);
        }
        Some(s)
    }

    /// Runs run `index` on the engines compiled into this library ([`Engines::COMPILED_IN`]:
    /// the generated code where it matches the run's model, the generic evaluator for a plant
    /// with a payload). A run that fails, or panics, is a row with the reason.
    pub fn run_one(&self, model: &Model, index: usize) -> Row {
        let run = || -> Result<closed_loop::Summary, String> {
            let settings = self
                .settings(index)
                .ok_or_else(|| format!("run {index}: the sweep has {} runs", self.len()))?;
            let p = settings.prepare(model).map_err(|e| e.to_string())?;
            closed_loop::run_plant(&p.model, &p.plant, &p.options, Engines::COMPILED_IN, &mut |_, _| Ok(()))
                .map_err(|e| e.to_string())
        };
        // A bug in one run must not lose the sweep: its row says so.
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(run))
            .unwrap_or_else(|_| Err("internal error: the run panicked".to_string()));
        Row { index, values: self.values(index).unwrap_or_default().to_vec(), outcome }
    }

    /// Runs every run on `jobs` threads (at least 1) and hands the rows to `on_row` on the
    /// calling thread in index order, each as soon as it and every earlier run have finished.
    /// The threads take the runs in index order, so the rows stream out as they finish. An
    /// error of `on_row` stops the sweep (the runs under way finish, no new one starts) and is
    /// returned.
    pub fn run(
        &self,
        model: &Model,
        jobs: usize,
        on_row: &mut dyn FnMut(Row) -> std::io::Result<()>,
    ) -> std::io::Result<()> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(jobs.max(1))
            .build()
            .map_err(|e| std::io::Error::other(format!("cannot start the sweep's threads: {e}")))?;
        let (next, stop) = (AtomicUsize::new(0), AtomicBool::new(false));
        let (tx, rx) = std::sync::mpsc::channel::<Row>();
        std::thread::scope(|s| {
            let (next, stop) = (&next, &stop);
            s.spawn(move || {
                pool.scope(|scope| {
                    for _ in 0..jobs.max(1) {
                        let tx = tx.clone();
                        scope.spawn(move |_| loop {
                            let i = next.fetch_add(1, Ordering::Relaxed);
                            if i >= self.len() || stop.load(Ordering::Relaxed) {
                                break;
                            }
                            if tx.send(self.run_one(model, i)).is_err() {
                                break;
                            }
                        });
                    }
                });
            });
            // Rows that finished before an earlier one wait here (a few small rows).
            let mut pending = std::collections::BTreeMap::new();
            let (mut written, mut result) = (0, Ok(()));
            for row in rx {
                pending.insert(row.index, row);
                while let Some(r) = pending.remove(&written) {
                    written += 1;
                    if result.is_ok() {
                        result = on_row(r);
                        if result.is_err() {
                            stop.store(true, Ordering::Relaxed);
                        }
                    }
                }
            }
            result
        })
    }
}

/// Sets quantity `q` to `v` in `s` (values checked when the sweep was read).
fn apply(s: &mut Settings, q: Quantity, v: &Value, motions: &[(String, Motion)]) {
    match (q, v) {
        (Quantity::Payload, Value::Number(x)) => s.payload_kg = *x,
        (Quantity::Seed, Value::Integer(x)) => s.seed = *x,
        (Quantity::Uncertainty, Value::Number(x)) => s.uncertainty = Uncertainty::Scaled(*x),
        (Quantity::Uncertainty, Value::Text(t)) => {
            s.uncertainty = if t == "none" { Uncertainty::None } else { Uncertainty::Published }
        }
        (Quantity::Motion, Value::Text(t)) => {
            if let Some((_, m)) = motions.iter().find(|(name, _)| name == t) {
                s.motion = m.clone();
            }
        }
        (Quantity::Gain(g), Value::Number(x)) => {
            s.gains.retain(|(h, _)| *h != g);
            s.gains.push((g, *x));
        }
        _ => {}
    }
}
