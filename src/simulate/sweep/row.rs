//! A run's summary row: its index, its varied values, `status` and the keys of
//! `vdcgen simulate --json` (without the real-time factor, which measures the machine, not the
//! run), or the error that stopped it. One list of columns for the CLI's CSV and Python's
//! dicts.

use super::{Sweep, Value};
use crate::simulate::closed_loop::Summary;
use vdcgen_codegen::model::Model;

/// One finished run.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The run's index, from 0, in the sweep's order.
    pub index: usize,
    /// Its values of the varied quantities ([`Sweep::varied`] order).
    pub values: Vec<Value>,
    /// Its summary, or why it failed (the message `vdcgen simulate` prints).
    pub outcome: Result<Summary, String>,
}

/// One cell of a row.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    /// A count or an index.
    Integer(u64),
    /// A number (NaN where the summary has none: a Cartesian motion's coordinate errors).
    Number(f64),
    /// A yes/no.
    Bool(bool),
    /// Text.
    Text(String),
    /// Nothing (a failed run's summary, a successful run's error).
    Empty,
}

/// The summary's columns after `status`: `vdcgen simulate --json`'s keys, the per-coordinate
/// objects flattened to `coordinate_error_rms_<coordinate>`.
fn summary_columns(model: &Model) -> Vec<String> {
    let mut c: Vec<String> =
        ["duration_s", "ticks", "tcp_error_rms_mm", "tcp_error_max_mm"].map(String::from).into();
    for key in ["coordinate_error_rms", "coordinate_error_max"] {
        c.extend(model.coordinates.iter().map(|k| format!("{key}_{}", k.name)));
    }
    c.extend(
        ["valve_saturated_fraction", "estimates_within_bounds", "power_balance_error"].map(String::from),
    );
    c
}

impl Sweep {
    /// The rows' columns: `run`, the varied quantities, `status` (`ok` or `failed`), the
    /// summary ([`Summary`]'s fields as `vdcgen simulate --json` names them, per coordinate
    /// `coordinate_error_rms_<c>` and `coordinate_error_max_<c>`) and `error`.
    pub fn columns(&self, model: &Model) -> Vec<String> {
        let mut c = vec!["run".to_string()];
        c.extend(self.varied().map(String::from));
        c.push("status".into());
        c.extend(summary_columns(model));
        c.push("error".into());
        c
    }
}

impl Row {
    /// The row's cells in [`Sweep::columns`] order (`model`: the sweep's).
    pub fn cells(&self, model: &Model) -> Vec<Cell> {
        let mut c = vec![Cell::Integer(self.index as u64)];
        c.extend(self.values.iter().map(|v| match v {
            Value::Number(x) => Cell::Number(*x),
            Value::Integer(n) => Cell::Integer(*n),
            Value::Text(t) => Cell::Text(t.clone()),
        }));
        match &self.outcome {
            Ok(s) => {
                c.push(Cell::Text("ok".into()));
                c.extend([
                    Cell::Number(s.duration),
                    Cell::Integer(s.ticks as u64),
                    Cell::Number(s.tcp_error_rms_mm),
                    Cell::Number(s.tcp_error_max_mm),
                ]);
                c.extend(
                    s.coordinate_error_rms.iter().chain(&s.coordinate_error_max).map(|&x| Cell::Number(x)),
                );
                c.extend([
                    Cell::Number(s.valve_saturated_fraction),
                    Cell::Bool(s.estimates_within_bounds),
                    Cell::Number(s.power_balance_error),
                    Cell::Empty,
                ]);
            }
            Err(e) => {
                c.push(Cell::Text("failed".into()));
                c.extend(std::iter::repeat_n(Cell::Empty, summary_columns(model).len()));
                c.push(Cell::Text(e.clone()));
            }
        }
        c
    }
}
