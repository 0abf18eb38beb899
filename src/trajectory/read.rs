//! Reading a sampled motion from a CSV file ([`read_csv`]): the delimiter detected from the
//! header (or given), `#` comment lines skipped, every column known (a misspelt one is an error
//! with a "did you mean"), and any subset of rate and acceleration columns, the rest
//! differentiated.

mod header;

pub use header::unit_suffix;
use header::{clip, read_header, Column};

use super::{smooth_derivatives, CoordinateSources, Derivatives, Sampled, Source};
use crate::codegen::model::{CoordinateKind, Model};
use std::io::{BufRead as _, Read as _};
use std::path::Path;

/// Largest motion file read, bytes ([`read_csv_file`]: the read itself stops one byte past it,
/// whatever size the file system reports).
pub const MAX_MOTION_BYTES: u64 = 256 << 20;
/// Longest line of a motion file, bytes (a header of 200 000 columns is 2 MB): a file without
/// line breaks (`/dev/zero`) is refused after this many bytes, not after [`MAX_MOTION_BYTES`].
pub const MAX_LINE_BYTES: usize = 16 << 20;
/// Most samples in a motion (a file's rows, or a sinusoid's `rate × duration + 1`): 1000 s at
/// 1 kHz. Every sample is held with its results (about 300 bytes for three coordinates), so the
/// memory stays near 300 MB.
pub const MAX_SAMPLES: usize = 1_000_000;
/// Largest time in a motion, s (about 32 years): larger numbers are not times in seconds, and
/// a span of `1e300` s would take the plot and the simulation forever.
pub const MAX_TIME: f64 = 1e9;
/// Smallest time step, s: below it the differences `t_k − t_i` and their squares, fourth
/// powers in the least-squares fit, lose their meaning (`1e-300²` underflows to zero).
pub const MIN_TIME_STEP: f64 = 1e-9;
/// Smallest time step relative to the time: 1e-9 keeps seven significant digits in every
/// difference of two times (`f64` has sixteen).
pub const MIN_RELATIVE_TIME_STEP: f64 = 1e-9;
/// Largest acceleration of an angle a motion may have, rad/s²: 1000 times the plausibility
/// warning's 100 rad/s². Beyond it a motion is a jump, or its times are not in seconds.
pub const MAX_ANGLE_ACCELERATION: f64 = 1e5;
/// Largest acceleration of a length, m/s² (1000 times the warning's 20 m/s²).
pub const MAX_LENGTH_ACCELERATION: f64 = 2e4;

/// The field separator of a motion file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Delimiter {
    /// `,`
    Comma,
    /// `;` (common in European spreadsheet exports, whose decimal separator is the comma)
    Semicolon,
    /// A tab.
    Tab,
}

impl Delimiter {
    /// In order of preference when two split a header equally.
    const ALL: [Delimiter; 3] = [Delimiter::Comma, Delimiter::Semicolon, Delimiter::Tab];

    /// The delimiter's byte.
    pub fn byte(self) -> u8 {
        match self {
            Delimiter::Comma => b',',
            Delimiter::Semicolon => b';',
            Delimiter::Tab => b'\t',
        }
    }

    /// The delimiter that splits `header` into the most fields; on a tie the first of `,`, `;`,
    /// tab.
    ///
    /// ```
    /// use vdcgen::trajectory::Delimiter;
    /// assert_eq!(Delimiter::detect("t;theta1;theta2"), Delimiter::Semicolon);
    /// assert_eq!(Delimiter::detect("t\ttheta1"), Delimiter::Tab);
    /// assert_eq!(Delimiter::detect("t"), Delimiter::Comma);
    /// ```
    pub fn detect(header: &str) -> Delimiter {
        let fields = |d: Delimiter| header.bytes().filter(|&b| b == d.byte()).count();
        // `max_by_key` keeps the last of equal maxima: search the reversed preference order.
        Self::ALL.into_iter().rev().max_by_key(|&d| fields(d)).unwrap_or(Delimiter::Comma)
    }
}

impl std::fmt::Display for Delimiter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Delimiter::Comma => "`,`",
            Delimiter::Semicolon => "`;`",
            Delimiter::Tab => "tab",
        })
    }
}

impl std::str::FromStr for Delimiter {
    type Err = String;

    /// `,` or `comma`, `;` or `semicolon`, `tab` or a tab character.
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "," | "comma" => Ok(Delimiter::Comma),
            ";" | "semicolon" => Ok(Delimiter::Semicolon),
            "\t" | "tab" | "\\t" => Ok(Delimiter::Tab),
            _ => Err(format!("`{}`: expected `,`, `;` or `tab`", s.escape_debug())),
        }
    }
}

/// How [`read_csv`] reads a file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ReadOptions {
    /// Samples in the smoothing differentiator's window ([`smooth_derivatives`]).
    pub window: usize,
    /// The field separator; `None`: [`Delimiter::detect`] on the header line.
    pub delimiter: Option<Delimiter>,
}

impl ReadOptions {
    /// A window of `window` samples, the delimiter detected.
    pub fn window(window: usize) -> Self {
        ReadOptions { window, delimiter: None }
    }
}

/// Why a motion file cannot be used.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum MotionError {
    /// A line of the file is malformed.
    #[error("{file}:{line}: {message}")]
    Line {
        /// The file.
        file: String,
        /// 1-based line.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// The file cannot be read (missing, not UTF-8, larger than [`MAX_MOTION_BYTES`]).
    #[error("{0}")]
    Read(String),
    /// The header names unknown or repeated columns, or lacks some: every problem, in column
    /// order.
    #[error("{}", problems.iter().map(|p| format!("{file}:{line}: {p}")).collect::<Vec<_>>().join("\n"))]
    Header {
        /// The file.
        file: String,
        /// 1-based line of the header.
        line: usize,
        /// What is wrong, one entry per problem.
        problems: Vec<String>,
    },
}

/// A number; in a file not separated by commas, a decimal comma (`1,5`) too.
fn number(field: &str, delimiter: Delimiter) -> Option<f64> {
    field.parse().ok().or_else(|| {
        let comma = delimiter != Delimiter::Comma && field.matches(',').count() == 1 && !field.contains('.');
        comma.then(|| field.replace(',', ".").parse().ok()).flatten()
    })
}

/// Reads a CSV motion file ([`read_csv`]) through a bounded read: at most [`MAX_MOTION_BYTES`]
/// are read, whatever the file is (a FIFO, `/dev/zero`).
///
/// The file is streamed: only the samples are kept (memory proportional to them, not to the
/// file, and bounded by [`MAX_SAMPLES`]); comment and blank lines are dropped as they are read.
pub fn read_csv_file(path: &Path, model: &Model, options: &ReadOptions) -> Result<Sampled, MotionError> {
    read_csv_file_keeping(path, model, options, &[], false).map(|(m, _)| m)
}

/// The columns of a motion file other than time and the coordinates that a reader asked
/// [`read_csv_file_keeping`] for: per sample, one value per name asked (NaN where the file has
/// no such column), and which names the file has.
#[derive(Debug, Clone, PartialEq)]
pub struct Kept {
    /// Per name asked, whether the header has it.
    pub present: Vec<bool>,
    /// Per sample, per name asked.
    pub values: Vec<Vec<f64>>,
}

/// [`read_csv_file`], keeping also the columns named in `keep` (each must be a column a motion
/// file may have besides time and the coordinates, such as `pressure_a_lift_Pa`; one the file
/// lacks reads as NaN). With `other_columns`, columns the model does not know are ignored (a
/// log carries more signals than vdcgen reads) instead of refused.
pub fn read_csv_file_keeping(
    path: &Path,
    model: &Model,
    options: &ReadOptions,
    keep: &[String],
    other_columns: bool,
) -> Result<(Sampled, Kept), MotionError> {
    let file = crate::codegen::source::BoundedReader::open(path, MAX_MOTION_BYTES)
        .map_err(|e| MotionError::Read(e.to_string()))?;
    let name = path.display().to_string();
    let input = std::io::BufReader::with_capacity(1 << 16, file);
    parse(input, &name, model, options, keep, other_columns).map_err(|e| match e {
        // A read error (past the limit, not UTF-8, an I/O error) names the file.
        MotionError::Read(reason) => MotionError::Read(format!("{name}: {reason}")),
        other => other,
    })
}

/// The lines of a motion file that hold data (comment lines, `#…`, and blank ones dropped), as
/// a byte stream for the CSV parser, with the file's line number of each line passed on
/// (`lines[k]` is the 1-based line of the parser's line `k + 1`): the parser's own count would
/// leave out the dropped lines. A UTF-8 byte-order mark at the start is dropped too.
struct DataLines<R> {
    inner: R,
    /// The file's line numbers of the lines passed on.
    lines: std::rc::Rc<std::cell::RefCell<Vec<u32>>>,
    /// Lines read from the file so far.
    read: u32,
    line: Vec<u8>,
    pos: usize,
}

impl<R: std::io::BufRead> DataLines<R> {
    fn new(inner: R) -> Self {
        DataLines { inner, lines: Default::default(), read: 0, line: Vec::new(), pos: 0 }
    }

    /// The next data line (with its `\n`), or `None` at the end.
    fn next_line(&mut self) -> std::io::Result<Option<&[u8]>> {
        loop {
            self.line.clear();
            self.pos = 0;
            let limit = MAX_LINE_BYTES as u64 + 1;
            if (&mut self.inner).take(limit).read_until(b'\n', &mut self.line)? == 0 {
                return Ok(None);
            }
            self.read += 1;
            if self.line.len() > MAX_LINE_BYTES {
                return Err(std::io::Error::new(
                    std::io::ErrorKind::InvalidData,
                    format!(
                        "line {} is longer than {} MiB (read up to the limit and stopped)",
                        self.read,
                        MAX_LINE_BYTES >> 20
                    ),
                ));
            }
            if self.read == 1 && self.line.starts_with("\u{feff}".as_bytes()) {
                self.line.drain(..3);
            }
            let blank = self.line.iter().all(u8::is_ascii_whitespace);
            if !blank && !self.line.starts_with(b"#") {
                if !self.line.ends_with(b"\n") {
                    self.line.push(b'\n');
                }
                self.lines.borrow_mut().push(self.read);
                return Ok(Some(&self.line));
            }
        }
    }
}

impl<R: std::io::BufRead> std::io::Read for DataLines<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        if self.pos == self.line.len() && self.next_line()?.is_none() {
            return Ok(0);
        }
        let n = buf.len().min(self.line.len() - self.pos);
        buf[..n].copy_from_slice(&self.line[self.pos..self.pos + n]);
        self.pos += n;
        Ok(n)
    }
}

/// A number as a message shows it: plain when it reads well, else in exponent form (`1e300`,
/// not three hundred digits).
pub(crate) fn show(v: f64) -> String {
    if v == 0.0 || (1e-4..1e7).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Refuses accelerations no hydraulic manipulator reaches ([`MAX_ANGLE_ACCELERATION`],
/// [`MAX_LENGTH_ACCELERATION`]), given or differentiated, at the line of the first sample.
fn check_accelerations(
    model: &Model,
    file: &str,
    time: &[f64],
    lines: &[u32],
    theta_ddot: &[Vec<f64>],
    sources: &[CoordinateSources],
) -> Result<(), MotionError> {
    for (i, row) in theta_ddot.iter().enumerate() {
        for (k, (c, &a)) in model.coordinates.iter().zip(row).enumerate() {
            let (limit, unit) = match c.kind {
                CoordinateKind::Angle => (MAX_ANGLE_ACCELERATION, "rad/s²"),
                CoordinateKind::Length => (MAX_LENGTH_ACCELERATION, "m/s²"),
            };
            if a.is_nan() || a.abs() > limit {
                let how = if sources[k].acceleration == Source::Given {
                    "given"
                } else {
                    "differentiated from the samples"
                };
                return Err(MotionError::Line {
                    file: file.into(),
                    line: lines[i] as usize,
                    message: format!(
                        "the acceleration of `{}` at t = {} s is {a:e} {unit} ({how}), beyond the \
                         {limit:e} {unit} any hydraulic manipulator reaches: does the motion jump, \
                         or are the times not in seconds?",
                        c.name,
                        show(time[i])
                    ),
                });
            }
        }
    }
    Ok(())
}

/// Reads a CSV motion: after any `#` comment lines, a header naming `t` (or `time`, `time_s`,
/// s) and every coordinate of the model, optionally `<name>_dot` and `<name>_ddot` for any of
/// them (vdcgen's unit-suffixed output names, `theta1_rad`, `theta1_dot_rad_per_s`, work too,
/// and its other output columns are ignored), then one row per sample with increasing time.
///
/// Fields are separated by `options.delimiter`, else by the one of `,`, `;`, tab that splits
/// the header into the most fields; in a `;`- or tab-separated file a number may have a
/// decimal comma (`1,5`). Blank lines are skipped, fields may be quoted and are trimmed.
///
/// Per coordinate, a rate not given is differentiated from the positions, an acceleration not
/// given from the given rate if there is one, else from the positions, by
/// [`smooth_derivatives`] over `options.window` samples; [`Sampled::derivatives`] says which.
pub fn read_csv(
    text: &str,
    file: &str,
    model: &Model,
    options: &ReadOptions,
) -> Result<Sampled, MotionError> {
    parse(text.as_bytes(), file, model, options, &[], false).map(|(m, _)| m)
}

/// [`read_csv`] of a stream ([`read_csv_file`] streams a file through it).
fn parse<R: std::io::BufRead>(
    input: R,
    file: &str,
    model: &Model,
    options: &ReadOptions,
    keep: &[String],
    other_columns: bool,
) -> Result<(Sampled, Kept), MotionError> {
    let line_err =
        |line: u64, message: String| MotionError::Line { file: file.into(), line: line as usize, message };
    let read_err = |e: std::io::Error| MotionError::Read(e.to_string());
    let mut data = DataLines::new(input);
    let lines_of = data.lines.clone();
    // The header line, read first: the delimiter is the one that splits it into most fields.
    let header_text = match data.next_line().map_err(read_err)? {
        Some(l) => String::from_utf8_lossy(l).into_owned(),
        None => return Err(line_err(1, "the file has no header: it is empty or only comments".into())),
    };
    data.pos = data.line.len();
    let delimiter = options.delimiter.unwrap_or_else(|| Delimiter::detect(header_text.trim_end()));
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .delimiter(delimiter.byte())
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(std::io::Read::chain(header_text.as_bytes(), data));
    let mut records = reader.records().filter(|r| {
        // A line of only delimiters and blanks reads as empty fields: skip it like a blank line.
        !r.as_ref().is_ok_and(|r| r.iter().all(str::is_empty))
    });
    // The file's line of a record: the parser's line among the data lines, mapped back.
    let line_at = |p: Option<&csv::Position>| {
        let k = p.map_or(1, |p| p.line().max(1)) as usize;
        let lines = lines_of.borrow();
        lines.get(k - 1).or(lines.last()).map_or(1, |&l| u64::from(l))
    };
    let line_of = |r: &csv::StringRecord| line_at(r.position());
    let csv_err = |e: csv::Error| match e.kind() {
        csv::ErrorKind::Io(_) => MotionError::Read(e.to_string()),
        _ => line_err(line_at(e.position()), e.to_string()),
    };
    let header = match records.next() {
        Some(r) => r.map_err(csv_err)?,
        None => return Err(line_err(1, "the file has no header".into())),
    };
    let fields: Vec<&str> = header.iter().collect();
    let hline = line_of(&header);
    let columns = read_header(&fields, model, delimiter, other_columns)
        .map_err(|problems| MotionError::Header { file: file.into(), line: hline as usize, problems })?;
    // Per header field, the index of the kept name it is.
    let kept_at: Vec<Option<usize>> = fields.iter().map(|f| keep.iter().position(|k| k == f)).collect();
    let present: Vec<bool> = (0..keep.len()).map(|k| kept_at.contains(&Some(k))).collect();
    let mut kept = Vec::new();
    let nq = model.coordinates.len();
    let has = |order: usize| -> Vec<bool> {
        (0..nq).map(|k| columns.contains(&Column::Coordinate { k, order })).collect()
    };
    let (rate_given, accel_given) = (has(1), has(2));
    let mut time = Vec::new();
    // Per order, per sample, per coordinate (zero where not given).
    let mut values: [Vec<Vec<f64>>; 3] = Default::default();
    let mut last_line = hline;
    // Each sample's line, for the located error of an implausible acceleration.
    let mut lines: Vec<u32> = Vec::new();
    for r in records {
        let r = r.map_err(csv_err)?;
        let line = line_of(&r);
        last_line = line;
        if r.len() != columns.len() {
            let hint = if delimiter == Delimiter::Comma && r.len() > columns.len() {
                " (decimal commas? a file whose numbers have decimal commas must separate its \
                 fields with `;` or tabs)"
            } else {
                ""
            };
            return Err(line_err(
                line,
                format!("{} values, the header has {} columns{hint}", r.len(), columns.len()),
            ));
        }
        let mut t = f64::NAN;
        let mut row = [vec![0.0; nq], vec![0.0; nq], vec![0.0; nq]];
        let mut kept_row = vec![f64::NAN; keep.len()];
        for (j, (field, col)) in r.iter().zip(&columns).enumerate() {
            let target = match (*col, kept_at[j]) {
                (Column::Time, _) => &mut t,
                (Column::Coordinate { k, order }, _) => &mut row[order][k],
                (Column::Output, Some(k)) => &mut kept_row[k],
                (Column::Output, None) => continue,
            };
            let name = clip(fields[j]);
            let v = number(field, delimiter).ok_or_else(|| {
                line_err(line, format!("column {} (`{name}`): `{}` is not a number", j + 1, clip(field)))
            })?;
            if !v.is_finite() {
                return Err(line_err(line, format!("column {} (`{name}`): {v} is not finite", j + 1)));
            }
            *target = v;
        }
        if t.abs() > MAX_TIME {
            return Err(line_err(
                line,
                format!(
                    "time {} s is beyond {MAX_TIME:e} s (about 32 years): are the times in seconds?",
                    show(t)
                ),
            ));
        }
        if let Some(&last) = time.last() {
            if t <= last {
                return Err(line_err(line, format!("time {t} does not increase")));
            }
            let least = MIN_TIME_STEP.max(MIN_RELATIVE_TIME_STEP * t.abs().max(last.abs()));
            if t - last < least {
                return Err(line_err(
                    line,
                    format!(
                        "time step {:e} s (from t = {} s to {} s) is below {least:e} s, the \
                         smallest step whose differences f64 resolves here (at least {MIN_TIME_STEP:e} s \
                         and {MIN_RELATIVE_TIME_STEP:e} of the time): are the times in seconds?",
                        t - last,
                        show(last),
                        show(t)
                    ),
                ));
            }
        }
        if time.len() == MAX_SAMPLES {
            return Err(line_err(
                line,
                format!("more than {MAX_SAMPLES} samples, the most a motion may have: split the file"),
            ));
        }
        time.push(t);
        lines.push(line as u32);
        if !keep.is_empty() {
            kept.push(kept_row);
        }
        for (v, r) in values.iter_mut().zip(row) {
            v.push(r);
        }
    }
    if time.len() < 3 {
        return Err(line_err(
            last_line.max(hline + 1),
            format!("{} samples: at least 3 are needed", time.len()),
        ));
    }
    let [theta, mut theta_dot, mut theta_ddot] = values;
    let column = |v: &[Vec<f64>], k: usize| -> Vec<f64> { v.iter().map(|row| row[k]).collect() };
    let mut sources = Vec::with_capacity(nq);
    for (k, c) in model.coordinates.iter().enumerate() {
        let rate = if rate_given[k] { Source::Given } else { Source::FromPosition };
        let acceleration = match (accel_given[k], rate_given[k]) {
            (true, _) => Source::Given,
            (false, true) => Source::FromRate,
            (false, false) => Source::FromPosition,
        };
        if rate != Source::Given || acceleration != Source::Given {
            let (d1, d2) = smooth_derivatives(&time, &column(&theta, k), options.window);
            // The acceleration from the given rate is the rate's first derivative.
            let d2 = if acceleration == Source::FromRate {
                smooth_derivatives(&time, &column(&theta_dot, k), options.window).0
            } else {
                d2
            };
            for i in 0..time.len() {
                if rate != Source::Given {
                    theta_dot[i][k] = d1[i];
                }
                if acceleration != Source::Given {
                    theta_ddot[i][k] = d2[i];
                }
            }
        }
        sources.push(CoordinateSources { name: c.name.clone(), rate, acceleration });
    }
    check_accelerations(model, file, &time, &lines, &theta_ddot, &sources)?;
    let derivatives = if sources.iter().all(|s| s.rate == Source::Given && s.acceleration == Source::Given) {
        Derivatives::Given
    } else if sources.iter().all(|s| s.rate == Source::FromPosition && s.acceleration == Source::FromPosition)
    {
        Derivatives::Smoothed { window: options.window }
    } else {
        Derivatives::Mixed { window: options.window, coordinates: sources }
    };
    Ok((Sampled { time, theta, theta_dot, theta_ddot, derivatives }, Kept { present, values: kept }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::codegen::model::MotionKind;
    use crate::trajectory::{reference, sample_sines, Sine};

    fn model() -> Model {
        Model::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/model.yaml")).unwrap()
    }

    /// `header` then one row per sample of `m`: time, then the columns `pick` chooses of
    /// θ, θ̇, θ̈ (in that order), joined by `sep`, each number printed to round-trip.
    fn csv_text(m: &Sampled, header: &str, sep: &str, pick: &dyn Fn(usize, usize) -> bool) -> String {
        let mut s = format!("{header}\n");
        for i in 0..m.time.len() {
            let mut row = vec![m.time[i].to_string()];
            for (order, v) in [&m.theta, &m.theta_dot, &m.theta_ddot].into_iter().enumerate() {
                for (k, x) in v[i].iter().enumerate() {
                    if pick(order, k) {
                        row.push(x.to_string());
                    }
                }
            }
            s += &(row.join(sep) + "\n");
        }
        s
    }

    fn read(text: &str, window: usize) -> Result<Sampled, MotionError> {
        read_csv(text, "x.csv", &model(), &ReadOptions::window(window))
    }

    /// A CSV in vdcgen's own output format reads back as the same motion (its force, stroke
    /// and base columns ignored); without derivative columns the smoothing differentiator
    /// recovers them closely.
    #[test]
    fn reads_its_own_output_format_back() {
        let model = model();
        let m = sample_sines(&reference(&model), 100.0, 5.0);
        let head = "time_s,theta1_rad,theta2_rad,x3_m,theta1_dot_rad_per_s,theta2_dot_rad_per_s,\
                    x3_dot_m_per_s,theta1_ddot_rad_per_s2,theta2_ddot_rad_per_s2,x3_ddot_m_per_s2";
        let mut full = String::from("# vdcgen trajectory: comment\n");
        for line in csv_text(&m, head, ",", &|_, _| true).lines() {
            // vdcgen's other output columns, with values that would not do as a motion.
            let extra =
                if line.starts_with("time_s") { ",force_lift_N,stroke_tilt_m,base_mz_Nm" } else { ",x,,-" };
            full += &format!("{line}{extra}\n");
        }
        let back = read(&full, 11).unwrap();
        assert_eq!(back.derivatives, Derivatives::Given);
        assert_eq!(
            (&back.time, &back.theta, &back.theta_dot, &back.theta_ddot),
            (&m.time, &m.theta, &m.theta_dot, &m.theta_ddot)
        );
        let bare = csv_text(&m, "t,theta1,theta2,x3", ",", &|order, _| order == 0);
        let smooth = read(&bare, 11).unwrap();
        assert_eq!(smooth.derivatives, Derivatives::Smoothed { window: 11 });
        for i in 10..m.time.len() - 10 {
            for k in 0..3 {
                assert!((smooth.theta_dot[i][k] - m.theta_dot[i][k]).abs() < 1e-3, "{i} {k}");
            }
        }
    }

    /// `;`- and tab-separated files, detected or forced, read as the comma-separated one: the
    /// same numbers, bit for bit; in a `;` or tab file, decimal commas too.
    #[test]
    fn semicolons_tabs_and_decimal_commas_read_like_commas() {
        let m = sample_sines(&reference(&model()), 50.0, 2.0);
        let all = |_: usize, _: usize| true;
        let head = "t,theta1,theta2,x3,theta1_dot,theta2_dot,x3_dot,theta1_ddot,theta2_ddot,x3_ddot";
        let comma = read(&csv_text(&m, head, ",", &all), 11).unwrap();
        assert_eq!(comma.theta, m.theta);
        for sep in [";", "\t"] {
            let text = csv_text(&m, &head.replace(',', sep), sep, &all);
            assert_eq!(read(&text, 11).unwrap(), comma, "{sep:?} detected");
            let d = sep.parse().unwrap();
            let forced = read_csv(&text, "x.csv", &model(), &ReadOptions { window: 11, delimiter: Some(d) });
            assert_eq!(forced.unwrap(), comma, "{sep:?} forced");
            let european = text.replace('.', ",");
            assert!(european.contains("0,5"));
            assert_eq!(read(&european, 11).unwrap(), comma, "{sep:?} with decimal commas");
        }
        // The byte-order mark of a spreadsheet's UTF-8 export is no part of the first name.
        let bom = format!("\u{feff}# c\n{}", csv_text(&m, &head.replace(',', ";"), ";", &all));
        assert_eq!(read(&bom, 11).unwrap(), comma, "after a byte-order mark");
        // Spaces around fields and quoted fields are fine.
        let spaced = csv_text(&m, "t,\"theta1\",theta2 , x3", " , ", &|order, _| order == 0);
        assert_eq!(read(&spaced, 11).unwrap().theta, m.theta);
        // Forcing the wrong delimiter says which one it is.
        let text = csv_text(&m, &head.replace(',', ";"), ";", &all);
        let forced = ReadOptions { window: 11, delimiter: Some(Delimiter::Comma) };
        let err = read_csv(&text, "x.csv", &model(), &forced).unwrap_err().to_string();
        assert_eq!(err, "x.csv:1: the header, split at `,`, is one column, but `;` splits it into 10: is the delimiter `;`?");
    }

    #[test]
    fn delimiters_are_detected_from_the_header_and_parsed_by_name() {
        assert_eq!(Delimiter::detect("t,a;b;c"), Delimiter::Semicolon);
        assert_eq!(Delimiter::detect("t,a,b;c\td"), Delimiter::Comma);
        assert_eq!(Delimiter::detect("t;a\tb"), Delimiter::Semicolon, "a tie goes to `;` before tab");
        assert_eq!(Delimiter::detect("t,a;b\tc"), Delimiter::Comma, "and to `,` before both");
        for (s, d) in [
            (",", Delimiter::Comma),
            ("semicolon", Delimiter::Semicolon),
            ("tab", Delimiter::Tab),
            ("\t", Delimiter::Tab),
        ] {
            assert_eq!(s.parse::<Delimiter>(), Ok(d));
        }
        assert!("|".parse::<Delimiter>().unwrap_err().contains("expected `,`, `;` or `tab`"));
    }

    /// A misspelt column is an error at its line and column, with the likely name; so are a
    /// repeated column, an unnamed one and missing ones, all reported at once.
    #[test]
    fn unknown_repeated_and_missing_columns_are_located_errors() {
        let rows = "0,1,2,3\n1,1,2,3\n2,1,2,3\n";
        let err = read(&format!("# comment\nt,theta1,theta_2,x3\n{rows}"), 11).unwrap_err();
        let MotionError::Header { line, problems, .. } = &err else { panic!("{err}") };
        assert_eq!(*line, 2);
        assert!(problems[0].starts_with("column 3 (`theta_2`): unknown column (did you mean `theta2`?); a motion of model `iha-manipulator` has `t`"), "{}", problems[0]);
        assert!(problems[0].contains("(theta1, theta2, x3)"), "{}", problems[0]);
        assert_eq!(
            problems[1],
            "no column `theta2`: a motion gives the positions of every coordinate (theta1, theta2, x3)"
        );
        assert_eq!(problems.len(), 2);
        assert!(err.to_string().starts_with("x.csv:2: column 3 (`theta_2`)"), "{err}");
        assert!(err.to_string().contains("\nx.csv:2: no column `theta2`"), "{err}");
        let err =
            read(&format!("t,theta1,theta2,x3,theta1_rad,theta2_dt,\n{rows}"), 11).unwrap_err().to_string();
        let lines: Vec<&str> = err.lines().collect();
        assert_eq!(lines[0], "x.csv:1: column 5 (`theta1_rad`) repeats column 2 (`theta1`)");
        assert!(
            lines[1]
                .starts_with("x.csv:1: column 6 (`theta2_dt`): unknown column (did you mean `theta2_dot`?)"),
            "{err}"
        );
        assert_eq!(lines[2], "x.csv:1: column 7 has no name");
        let err = read("time,theta1\n0,1\n", 11).unwrap_err().to_string();
        assert!(
            err.contains("x.csv:1: no column `theta2`") && err.contains("x.csv:1: no column `x3`"),
            "{err}"
        );
        let err = read("theta1,theta2,x3\n0,1,2\n", 11).unwrap_err().to_string();
        assert!(
            err.starts_with("x.csv:1: no time column: expected a column named `t`, `time` or `time_s`"),
            "{err}"
        );
        // A column far from every name gets no suggestion.
        let err =
            read(&format!("t,theta1,theta2,x3,pressure\n{}", "0,1,2,3,4\n"), 11).unwrap_err().to_string();
        assert!(err.contains("(`pressure`): unknown column; "), "{err}");
    }

    /// Bad rows are errors at their line (comments and blank lines counted).
    #[test]
    fn bad_rows_are_errors_at_their_line() {
        let head = "# comment\n\nt,theta1,theta2,x3\n";
        let cases = [
            ("0,1,2,3\n# mid\n\n0.1,1,x,3\n", "x.csv:7: column 3 (`theta2`): `x` is not a number"),
            ("0,1,2,3\n0,1,2,3\n", "x.csv:5: time 0 does not increase"),
            ("0,1,2,3\n0.1,1,2\n", "x.csv:5: 3 values, the header has 4 columns"),
            ("0,1,2,3\n0.1,1,inf,3\n", "x.csv:5: column 3 (`theta2`): inf is not finite"),
            ("0,1,2,3\n0.1,1,2,3\n", "x.csv:5: 2 samples: at least 3 are needed"),
            ("", "x.csv:4: 0 samples: at least 3 are needed"),
        ];
        for (rows, expected) in cases {
            assert_eq!(read(&format!("{head}{rows}"), 11).unwrap_err().to_string(), expected);
        }
        // Decimal commas in a comma-separated file: the hint.
        let err = read(&format!("{head}0,1,2,3\n0,1,1,2,2,3\n"), 11).unwrap_err().to_string();
        assert!(err.starts_with("x.csv:5: 6 values, the header has 4 columns (decimal commas? a file whose numbers have decimal commas must separate its fields with `;` or tabs)"), "{err}");
        // … and a decimal comma where the fields are separated by commas anyway is no number.
        let err = read("t;theta1;theta2;x3\n0;1;2;3\n0.1;1,5.0;2;3\n", 11).unwrap_err().to_string();
        assert_eq!(err, "x.csv:3: column 2 (`theta1`): `1,5.0` is not a number");
        assert_eq!(
            read("# only a comment\n", 11).unwrap_err().to_string(),
            "x.csv:1: the file has no header: it is empty or only comments"
        );
    }

    /// Any subset of rate and acceleration columns: the given ones are kept exactly, an
    /// acceleration without its column comes from the given rate if there is one (checked
    /// against the analytic derivative of a sine), else from the positions.
    #[test]
    fn any_subset_of_derivative_columns_is_accepted() {
        let model = model();
        let mut sines = reference(&model);
        sines[0] = Sine { centre: 0.8, amplitude: 0.1, frequency: 0.5, kind: MotionKind::Position };
        sines[1] = Sine { centre: -1.5, amplitude: 0.2, frequency: 0.3, kind: MotionKind::Position };
        let m = sample_sines(&sines, 100.0, 4.0);
        // theta1: rate only; theta2: acceleration only; x3: both.
        let pick = |order: usize, k: usize| order == 0 || (order == 1 && k != 1) || (order == 2 && k != 0);
        let text = csv_text(&m, "t,theta1,theta2,x3,theta1_dot,x3_dot,theta2_ddot,x3_ddot", ",", &pick);
        let r = read(&text, 11).unwrap();
        let Derivatives::Mixed { window: 11, coordinates } = &r.derivatives else {
            panic!("{:?}", r.derivatives)
        };
        let sources: Vec<(Source, Source)> = coordinates.iter().map(|c| (c.rate, c.acceleration)).collect();
        assert_eq!(
            sources,
            [
                (Source::Given, Source::FromRate),
                (Source::FromPosition, Source::Given),
                (Source::Given, Source::Given)
            ]
        );
        let shown = r.derivatives.to_string();
        assert_eq!(shown, "rates and accelerations: theta1 rate given, acceleration differentiated from it; theta2 acceleration given, rate differentiated; x3 given (smoothing differentiator: local quadratic least-squares fit over 11 samples)");
        let n = m.time.len();
        let mut worst = [0.0f64; 2];
        for i in 0..n {
            assert_eq!((r.theta_dot[i][0], r.theta_ddot[i][1]), (m.theta_dot[i][0], m.theta_ddot[i][1]));
            assert_eq!((r.theta_dot[i][2], r.theta_ddot[i][2]), (m.theta_dot[i][2], m.theta_ddot[i][2]));
            // θ̈1 from θ̇1 = Aω cos ωt; the analytic θ̈1 = −Aω² sin ωt (Sine::at, closed form).
            let (_, _, a) = sines[0].at(m.time[i]);
            let interior = usize::from((5..n - 5).contains(&i));
            worst[interior] = worst[interior].max((r.theta_ddot[i][0] - a).abs());
        }
        // Measured: 2.89e-3 rad/s² inside (the fit's bias y‴·(Σi⁴/Σi²)·h²/6 = 2.9e-3 with
        // y = θ̇1), 1.13e-3 in the first and last 5 samples, where the window is one-sided but
        // y‴ ∝ sin ωt nearly vanishes; |θ̈1| ≤ 0.99 rad/s².
        assert!(worst[1] < 6e-3 && worst[0] < 3e-3, "{worst:?}");
        // The negative control: θ̈1 differentiated from the positions of a sine of the
        // wrong frequency misses by more than the tolerance.
        let off = Sine { frequency: 0.55, ..sines[0] };
        let miss = (5..n - 5).map(|i| (r.theta_ddot[i][0] - off.at(m.time[i]).2).abs()).fold(0.0, f64::max);
        assert!(miss > 6e-3, "{miss}");
        // Both differentiated for every coordinate is the plain smoothed motion.
        let bare = read(&csv_text(&m, "t,theta1,theta2,x3", ",", &|o, _| o == 0), 11).unwrap();
        assert_eq!(bare.derivatives, Derivatives::Smoothed { window: 11 });
        assert!(!bare.derivatives.to_string().contains(';'));
    }
}
