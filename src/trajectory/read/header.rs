//! A motion file's header: the column names a model's motion may have (time, each coordinate's
//! position, rate and acceleration, with or without their unit suffixes, and vdcgen's own output
//! columns, which are ignored) and the header read against them, every problem reported with a
//! "did you mean".

use super::Delimiter;
use crate::codegen::model::{suggest, CoordinateKind, Model};

/// What a header column holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Column {
    Time,
    /// Coordinate `k`'s position (`order` 0), rate (1) or acceleration (2).
    Coordinate {
        k: usize,
        order: usize,
    },
    /// A column of vdcgen's own output (strokes, forces, …): ignored, so an output file reads
    /// back as a motion.
    Output,
}

/// The unit suffix of a coordinate's column in vdcgen's output (`rad` of `theta1_rad`,
/// `rad_per_s` of `theta1_dot_rad_per_s`): of its position (`order` 0), rate (1) or
/// acceleration (2).
pub fn unit_suffix(kind: CoordinateKind, order: usize) -> &'static str {
    match (kind, order) {
        (CoordinateKind::Angle, 0) => "rad",
        (CoordinateKind::Angle, 1) => "rad_per_s",
        (CoordinateKind::Angle, _) => "rad_per_s2",
        (CoordinateKind::Length, 0) => "m",
        (CoordinateKind::Length, 1) => "m_per_s",
        (CoordinateKind::Length, _) => "m_per_s2",
    }
}

const SUFFIX: [&str; 3] = ["", "_dot", "_ddot"];

/// Every column name a motion file of `model` may have.
fn known_columns(model: &Model) -> Vec<(String, Column)> {
    let mut known: Vec<(String, Column)> =
        ["t", "time", "time_s"].into_iter().map(|n| (n.to_string(), Column::Time)).collect();
    for (order, suffix) in SUFFIX.iter().enumerate() {
        for (k, c) in model.coordinates.iter().enumerate() {
            let col = Column::Coordinate { k, order };
            known.push((format!("{}{suffix}", c.name), col));
            known.push((format!("{}{suffix}_{}", c.name, unit_suffix(c.kind, order)), col));
        }
    }
    for c in &model.coordinates {
        // `vdcgen simulate`'s measured and desired coordinates.
        for what in ["measured", "desired"] {
            known.push((format!("{}_{what}_{}", c.name, unit_suffix(c.kind, 0)), Column::Output));
        }
    }
    for c in &model.cylinders {
        for name in [
            format!("stroke_{}_m", c.name),
            format!("stroke_rate_{}_m_per_s", c.name),
            format!("force_{}_N", c.name),
            format!("force_{}_each_N", c.name),
            format!("pressure_a_{}_Pa", c.name),
            format!("pressure_b_{}_Pa", c.name),
            format!("valve_{}", c.name),
            format!("spool_{}", c.name),
        ] {
            known.push((name, Column::Output));
        }
    }
    for a in ["x", "y", "z"] {
        known.push((format!("tcp_{a}_m"), Column::Output));
        known.push((format!("tcp_desired_{a}_m"), Column::Output));
    }
    for d in &model.drives {
        known.push((format!("torque_{}_Nm", d.name), Column::Output));
    }
    for a in ["fx_N", "fy_N", "fz_N", "mx_Nm", "my_Nm", "mz_Nm"] {
        known.push((format!("base_{a}"), Column::Output));
    }
    // Every other column of `vdcgen simulate`'s CSV (measured rates and pressures, estimates).
    for name in crate::simulate::closed_loop::columns(model, true) {
        if !known.iter().any(|(n, _)| *n == name) {
            known.push((name, Column::Output));
        }
    }
    known
}

/// The header's meaning, or every problem with it.
pub(super) fn read_header(
    fields: &[&str],
    model: &Model,
    delimiter: Delimiter,
    other_columns: bool,
) -> Result<Vec<Column>, Vec<String>> {
    let known = known_columns(model);
    let names: Vec<&str> = known.iter().map(|(n, _)| n.as_str()).collect();
    let coordinates: Vec<&str> = model.coordinates.iter().map(|c| c.name.as_str()).collect();
    let mut problems = Vec::new();
    let mut unshown = 0usize;
    let mut columns = Vec::with_capacity(fields.len());
    // The first column of each meaning, for repeats.
    let mut first: Vec<(Column, usize)> = Vec::new();
    for (j, name) in fields.iter().enumerate() {
        let shown = || clip(name);
        match known.iter().find(|(n, _)| n == name) {
            Some(&(_, col)) => {
                if let Some(&(_, i)) = first.iter().find(|(c, _)| *c == col && col != Column::Output) {
                    problems.push(format!(
                        "column {} (`{}`) repeats column {} (`{}`)",
                        j + 1,
                        shown(),
                        i + 1,
                        clip(fields[i])
                    ));
                } else {
                    first.push((col, j));
                }
                columns.push(col);
            }
            // Past the problems shown, unknown columns are only counted (a header of 200 000
            // of them took minutes to describe).
            None if problems.len() >= MAX_PROBLEMS => {
                unshown += 1;
                columns.push(Column::Output);
            }
            // A log's other signals, when the reader ignores them.
            None if other_columns && !name.is_empty() => columns.push(Column::Output),
            None if name.is_empty() => {
                problems.push(format!("column {} has no name", j + 1));
                columns.push(Column::Output);
            }
            None => {
                let hint =
                    suggest(name, &names).map(|s| format!(" (did you mean `{s}`?)")).unwrap_or_default();
                problems.push(format!(
                    "column {} (`{}`): unknown column{hint}; a motion of model `{}` has `t` (or \
                     `time`, `time_s`), one column per coordinate ({}), optionally `<name>_dot` and \
                     `<name>_ddot`, and the columns of vdcgen's output",
                    j + 1,
                    shown(),
                    model.name,
                    coordinates.join(", ")
                ));
                columns.push(Column::Output);
            }
        }
    }
    if let [header] = fields {
        let other = Delimiter::detect(header);
        if other != delimiter {
            let n = header.split(other.byte() as char).count();
            return Err(vec![format!(
                "the header, split at {delimiter}, is one column, but {other} splits it into {n}: \
                 is the delimiter {other}?"
            )]);
        }
    }
    if !columns.contains(&Column::Time) {
        problems.push(format!(
            "no time column: expected a column named `t`, `time` or `time_s` (the header, split at \
             {delimiter}, has {} column{})",
            fields.len(),
            if fields.len() == 1 { "" } else { "s" }
        ));
    }
    for (k, n) in coordinates.iter().enumerate() {
        if !columns.contains(&Column::Coordinate { k, order: 0 }) {
            problems.push(format!(
                "no column `{n}`: a motion gives the positions of every coordinate ({})",
                coordinates.join(", ")
            ));
        }
    }
    if problems.len() > MAX_PROBLEMS || unshown > 0 {
        let more = problems.len().saturating_sub(MAX_PROBLEMS) + unshown;
        problems.truncate(MAX_PROBLEMS);
        problems
            .push(format!("… and {more} more problems in the header (the first {MAX_PROBLEMS} are shown)"));
    }
    if problems.is_empty() {
        Ok(columns)
    } else {
        Err(problems)
    }
}

/// Most header problems reported (a header of 200 000 unknown columns would otherwise print
/// megabytes).
const MAX_PROBLEMS: usize = 20;
/// Longest column name or field shown in a message, characters.
const MAX_SHOWN: usize = 60;

/// A name or field as a message shows it: escaped, and clipped to [`MAX_SHOWN`] characters.
pub(super) fn clip(text: &str) -> String {
    let shown: String = text.escape_debug().collect();
    match shown.char_indices().nth(MAX_SHOWN) {
        Some((i, _)) => format!("{}… ({} bytes)", &shown[..i], text.len()),
        None => shown,
    }
}
