//! Motions to evaluate a model along: the published reference motion, sinusoids, or samples
//! read from a CSV file, with their time derivatives.
//!
//! Sinusoids (of positions, or of velocities integrated exactly: [`crate::reference::sine`])
//! carry analytic derivatives. Sampled motions without given derivatives get them
//! from a smoothing differentiator: at every sample a quadratic is fitted by least squares to
//! the `window` nearest samples (Savitzky–Golay when the spacing is uniform; the window slides
//! inwards at the ends) and differentiated there.

use crate::codegen::model::{CoordinateKind, Model, MotionKind};

/// One coordinate's sine: `centre + amplitude·sin(2π·frequency·t)` for a
/// [`MotionKind::Position`], or the rate `amplitude·sin(2π·frequency·t)` integrated from
/// `centre` for a [`MotionKind::Velocity`] ([`crate::reference::sine`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sine {
    /// Value at t = 0: the centre of a position sine, the start of a velocity sine.
    pub centre: f64,
    /// Amplitude (rad or m; a velocity's rad/s or m/s).
    pub amplitude: f64,
    /// Frequency, Hz.
    pub frequency: f64,
    /// Whether the sine is the coordinate or its rate.
    pub kind: MotionKind,
}

impl Sine {
    /// Value, rate and acceleration at `t`.
    ///
    /// ```
    /// use vdcgen::codegen::model::MotionKind;
    /// let s = vdcgen::trajectory::Sine { centre: 0.5, amplitude: 0.1, frequency: 0.2, kind: MotionKind::Position };
    /// let (x, v, a) = s.at(0.0);
    /// assert_eq!((x, a), (0.5, 0.0));
    /// assert!((v - 0.1 * std::f64::consts::TAU * 0.2).abs() < 1e-15);
    /// ```
    pub fn at(&self, t: f64) -> (f64, f64, f64) {
        let (x, v, a) = crate::reference::sine(self.kind, self.amplitude, self.frequency, t);
        (self.centre + x, v, a)
    }
}

/// How a motion's derivatives were obtained (reported with the results).
#[derive(Debug, Clone, PartialEq)]
pub enum Derivatives {
    /// Analytic (sinusoids).
    Analytic,
    /// Given in the input file.
    Given,
    /// Local quadratic least-squares fit over this many samples.
    Smoothed {
        /// Samples in the fitting window.
        window: usize,
    },
}

impl std::fmt::Display for Derivatives {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Derivatives::Analytic => write!(f, "analytic derivatives of the sinusoids"),
            Derivatives::Given => write!(f, "rates and accelerations as given in the input"),
            Derivatives::Smoothed { window } => write!(
                f,
                "rates and accelerations by a smoothing differentiator \
                 (local quadratic least-squares fit over {window} samples)"
            ),
        }
    }
}

/// A motion sampled at known times: coordinates, rates, accelerations per sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Sampled {
    /// Sample times, s, increasing.
    pub time: Vec<f64>,
    /// θ per sample (model coordinate order).
    pub theta: Vec<Vec<f64>>,
    /// θ̇ per sample.
    pub theta_dot: Vec<Vec<f64>>,
    /// θ̈ per sample.
    pub theta_ddot: Vec<Vec<f64>>,
    /// Where the derivatives come from.
    pub derivatives: Derivatives,
}

/// The model's reference motion: its `reference_motion` sinusoids from home, of their kind
/// (positions about home, or velocities integrated from it); coordinates it does not list stay
/// at home.
pub fn reference(model: &Model) -> Vec<Sine> {
    let still = |c| Sine { centre: c, amplitude: 0.0, frequency: 0.0, kind: MotionKind::Position };
    let mut s: Vec<Sine> = model.home().into_iter().map(still).collect();
    for m in &model.reference_motion {
        s[m.coordinate].amplitude = m.amplitude;
        s[m.coordinate].frequency = m.frequency;
        s[m.coordinate].kind = m.kind;
    }
    s
}

/// Samples sinusoids at `rate` Hz for `duration` s (both ends included).
pub fn sample_sines(sines: &[Sine], rate: f64, duration: f64) -> Sampled {
    let n = (duration * rate).round() as usize + 1;
    let mut out = Sampled {
        time: Vec::with_capacity(n),
        theta: Vec::with_capacity(n),
        theta_dot: Vec::with_capacity(n),
        theta_ddot: Vec::with_capacity(n),
        derivatives: Derivatives::Analytic,
    };
    for k in 0..n {
        let t = k as f64 / rate;
        let (mut a, mut b, mut c) = (Vec::new(), Vec::new(), Vec::new());
        for s in sines {
            let (p, v, acc) = s.at(t);
            a.push(p);
            b.push(v);
            c.push(acc);
        }
        out.time.push(t);
        out.theta.push(a);
        out.theta_dot.push(b);
        out.theta_ddot.push(c);
    }
    out
}

/// First and second derivatives of `y(t)` at every sample by a local quadratic least-squares
/// fit over `window` samples (odd, ≥ 3; clamped to the data length).
pub fn smooth_derivatives(t: &[f64], y: &[f64], window: usize) -> (Vec<f64>, Vec<f64>) {
    let n = t.len();
    let w = window.max(3).min(n);
    let half = w / 2;
    let mut d1 = vec![0.0; n];
    let mut d2 = vec![0.0; n];
    if n < 3 {
        return (d1, d2);
    }
    for i in 0..n {
        let start = i.saturating_sub(half).min(n - w);
        // Fit y = a + b·u + c·u² with u = t − t_i (so b and 2c are the derivatives at t_i).
        let mut s = [0.0f64; 5];
        let mut r = [0.0f64; 3];
        for k in start..start + w {
            let u = t[k] - t[i];
            let mut p = 1.0;
            for (j, sj) in s.iter_mut().enumerate() {
                *sj += p;
                if j < 3 {
                    r[j] += p * y[k];
                }
                p *= u;
            }
        }
        let m = nalgebra::Matrix3::new(s[0], s[1], s[2], s[1], s[2], s[3], s[2], s[3], s[4]);
        if let Some(x) = m.lu().solve(&nalgebra::Vector3::new(r[0], r[1], r[2])) {
            d1[i] = x[1];
            d2[i] = 2.0 * x[2];
        }
    }
    (d1, d2)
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
    /// The header lacks columns.
    #[error("{file}:1: {message}")]
    Header {
        /// The file.
        file: String,
        /// What is wrong.
        message: String,
    },
}

/// Reads a CSV motion: a header naming `t` (or `time`, s) and every coordinate of the model
/// (optionally `<name>_dot` and `<name>_ddot`), then one row per sample with increasing time.
/// Without rate and acceleration columns they are computed by [`smooth_derivatives`].
pub fn read_csv(text: &str, file: &str, model: &Model, window: usize) -> Result<Sampled, MotionError> {
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty() && !l.starts_with('#'));
    let (_, header) = lines
        .next()
        .ok_or_else(|| MotionError::Header { file: file.into(), message: "the file is empty".into() })?;
    let cols: Vec<&str> = header.split(',').map(str::trim).collect();
    let find = |name: &str| cols.iter().position(|c| *c == name);
    let tcol =
        find("t").or_else(|| find("time")).or_else(|| find("time_s")).ok_or_else(|| MotionError::Header {
            file: file.into(),
            message: "no time column: expected a column named `t`, `time` or `time_s`".into(),
        })?;
    let names: Vec<&str> = model.coordinates.iter().map(|c| c.name.as_str()).collect();
    // A column is named `<name>` (`<name>_dot`, `<name>_ddot`), or with the unit suffix that
    // vdcgen's own CSV output carries (`theta1_rad`, `theta1_dot_rad_per_s`), so an output file
    // can be read back as a motion.
    let column = |k: usize, suffix: &str, units: [&str; 2]| {
        let n = names[k];
        let unit = if model.coordinates[k].kind == CoordinateKind::Angle { units[0] } else { units[1] };
        find(&format!("{n}{suffix}")).or_else(|| find(&format!("{n}{suffix}_{unit}")))
    };
    let mut pos = Vec::new();
    for (k, n) in names.iter().enumerate() {
        pos.push(column(k, "", ["rad", "m"]).ok_or_else(|| MotionError::Header {
            file: file.into(),
            message: format!("no column `{n}`: expected one column per coordinate ({})", names.join(", ")),
        })?);
    }
    let dots: Option<Vec<usize>> =
        (0..names.len()).map(|k| column(k, "_dot", ["rad_per_s", "m_per_s"])).collect();
    let ddots: Option<Vec<usize>> =
        (0..names.len()).map(|k| column(k, "_ddot", ["rad_per_s2", "m_per_s2"])).collect();
    let given = match (&dots, &ddots) {
        (Some(_), Some(_)) => true,
        (None, None) => false,
        _ => {
            return Err(MotionError::Header {
                file: file.into(),
                message: "give both `<name>_dot` and `<name>_ddot` for every coordinate, or neither".into(),
            })
        }
    };
    let mut out = Sampled {
        time: Vec::new(),
        theta: Vec::new(),
        theta_dot: Vec::new(),
        theta_ddot: Vec::new(),
        derivatives: if given { Derivatives::Given } else { Derivatives::Smoothed { window } },
    };
    for (i, line) in lines {
        let err = |message: String| MotionError::Line { file: file.into(), line: i + 1, message };
        let v: Vec<f64> = line
            .split(',')
            .map(|c| c.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|e| err(format!("not a number ({e})")))?;
        if v.len() != cols.len() {
            return Err(err(format!("{} values, the header has {} columns", v.len(), cols.len())));
        }
        if let Some(bad) = v.iter().position(|x| !x.is_finite()) {
            return Err(err(format!("column `{}` is not finite", cols[bad])));
        }
        let t = v[tcol];
        if out.time.last().is_some_and(|&last| t <= last) {
            return Err(err(format!("time {t} does not increase")));
        }
        out.time.push(t);
        out.theta.push(pos.iter().map(|&c| v[c]).collect());
        if let (Some(d), Some(dd)) = (&dots, &ddots) {
            out.theta_dot.push(d.iter().map(|&c| v[c]).collect());
            out.theta_ddot.push(dd.iter().map(|&c| v[c]).collect());
        }
    }
    if out.time.len() < 3 {
        return Err(MotionError::Line {
            file: file.into(),
            line: 2,
            message: "at least 3 samples are needed".into(),
        });
    }
    if !given {
        let n = out.time.len();
        out.theta_dot = vec![vec![0.0; names.len()]; n];
        out.theta_ddot = vec![vec![0.0; names.len()]; n];
        for k in 0..names.len() {
            let y: Vec<f64> = out.theta.iter().map(|row| row[k]).collect();
            let (d1, d2) = smooth_derivatives(&out.time, &y, window);
            for i in 0..n {
                out.theta_dot[i][k] = d1[i];
                out.theta_ddot[i][k] = d2[i];
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A CSV in vdcgen's own output format reads back as the same motion; without derivative
    /// columns the smoothing differentiator recovers them closely.
    #[test]
    fn reads_its_own_output_format_back() {
        let model = Model::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/model.yaml")).unwrap();
        let m = sample_sines(&reference(&model), 100.0, 5.0);
        let mut full = String::from("# comment\ntime_s,theta1_rad,theta2_rad,x3_m,theta1_dot_rad_per_s,theta2_dot_rad_per_s,x3_dot_m_per_s,theta1_ddot_rad_per_s2,theta2_ddot_rad_per_s2,x3_ddot_m_per_s2\n");
        let mut bare = String::from("t,theta1,theta2,x3\n");
        for i in 0..m.time.len() {
            let row: Vec<String> = std::iter::once(m.time[i])
                .chain(m.theta[i].iter().copied())
                .chain(m.theta_dot[i].iter().copied())
                .chain(m.theta_ddot[i].iter().copied())
                .map(|v| v.to_string())
                .collect();
            full.push_str(&(row.join(",") + "\n"));
            bare.push_str(&(row[..4].join(",") + "\n"));
        }
        let back = read_csv(&full, "full.csv", &model, 11).unwrap();
        assert_eq!(back.derivatives, Derivatives::Given);
        assert_eq!(
            (back.theta.clone(), back.theta_dot.clone(), back.theta_ddot.clone()),
            (m.theta.clone(), m.theta_dot.clone(), m.theta_ddot.clone())
        );
        let smooth = read_csv(&bare, "bare.csv", &model, 11).unwrap();
        assert_eq!(smooth.derivatives, Derivatives::Smoothed { window: 11 });
        for i in 10..m.time.len() - 10 {
            for k in 0..3 {
                assert!((smooth.theta_dot[i][k] - m.theta_dot[i][k]).abs() < 1e-3, "{i} {k}");
            }
        }
        let err = read_csv("t,theta1\n0,1\n", "x.csv", &model, 11).unwrap_err().to_string();
        assert!(err.starts_with("x.csv:1:") && err.contains("no column `theta2`"), "{err}");
    }

    #[test]
    fn sine_derivatives_are_analytic() {
        for kind in [MotionKind::Position, MotionKind::Velocity] {
            let s = Sine { centre: 1.0, amplitude: 0.5, frequency: 0.25, kind };
            let h = 1e-5;
            let (p, v, a) = s.at(0.7);
            let (pm, vm, _) = s.at(0.7 - h);
            let (pp, vp, _) = s.at(0.7 + h);
            assert!((v - (pp - pm) / (2.0 * h)).abs() < 1e-9, "{kind:?}");
            assert!((a - (pp - 2.0 * p + pm) / (h * h)).abs() < 1e-4, "{kind:?}");
            assert!((a - (vp - vm) / (2.0 * h)).abs() < 1e-9, "{kind:?}");
        }
        // A velocity sine starts at its centre and moves to one side only.
        let s = Sine { centre: 1.0, amplitude: 0.5, frequency: 0.25, kind: MotionKind::Velocity };
        assert_eq!(s.at(0.0).0, 1.0);
        assert!((0..400).all(|k| s.at(k as f64 * 0.01).0 >= 1.0));
    }

    #[test]
    fn smoothing_differentiator_is_exact_on_quadratics_and_close_on_sines() {
        let t: Vec<f64> = (0..200).map(|k| k as f64 * 0.01).collect();
        let y: Vec<f64> = t.iter().map(|t| 3.0 - 2.0 * t + 0.5 * t * t).collect();
        let (d1, d2) = smooth_derivatives(&t, &y, 9);
        for (i, t) in t.iter().enumerate() {
            assert!((d1[i] - (-2.0 + t)).abs() < 1e-9, "{i}");
            assert!((d2[i] - 1.0).abs() < 1e-7, "{i}");
        }
        let s = Sine { centre: 0.0, amplitude: 1.0, frequency: 0.2, kind: MotionKind::Position };
        let y: Vec<f64> = t.iter().map(|&t| s.at(t).0).collect();
        let (d1, d2) = smooth_derivatives(&t, &y, 11);
        // A quadratic fit over ±5 samples has a bias of about y‴·(Σi⁴/Σi²)·h²/6 ≈ 6e-4 here.
        for (i, &t) in t.iter().enumerate().skip(5).take(190) {
            let (_, v, a) = s.at(t);
            assert!((d1[i] - v).abs() < 1e-3 && (d2[i] - a).abs() < 2e-2, "{i}: {} {v} {} {a}", d1[i], d2[i]);
        }
    }
}
