//! Motions to evaluate a model along: the published reference motion, sinusoids, or samples
//! read from a CSV file, with their time derivatives.
//!
//! Sinusoids (of positions, or of velocities integrated exactly: [`crate::reference::sine`])
//! carry analytic derivatives. Sampled motions without given derivatives get them
//! from a smoothing differentiator: at every sample a quadratic is fitted by least squares to
//! the `window` nearest samples (Savitzky–Golay when the spacing is uniform; the window slides
//! inwards at the ends) and differentiated there. Reading the CSV is [`read_csv`]; the check of
//! differentiated accelerations for spikes, [`Sampled::spikes`].

mod read;
mod spikes;

pub(crate) use read::show;
pub use read::{
    read_csv, read_csv_file, read_csv_file_keeping, unit_suffix, Delimiter, Kept, MotionError, ReadOptions,
    MAX_ANGLE_ACCELERATION, MAX_LENGTH_ACCELERATION, MAX_MOTION_BYTES, MAX_SAMPLES, MAX_TIME,
    MIN_RELATIVE_TIME_STEP, MIN_TIME_STEP,
};
pub use spikes::{Spike, SPIKE_FACTOR, SPIKE_FLOOR};

use crate::codegen::model::{Model, MotionKind};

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

/// Where one coordinate's rate or acceleration in a motion file comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// Read from the file.
    Given,
    /// Differentiated from the coordinate's positions.
    FromPosition,
    /// Differentiated from the rates given in the file (accelerations only).
    FromRate,
}

/// Where one coordinate's rate and acceleration come from ([`Derivatives::Mixed`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CoordinateSources {
    /// The coordinate's name.
    pub name: String,
    /// The rate: [`Source::Given`] or [`Source::FromPosition`].
    pub rate: Source,
    /// The acceleration: given, from the given rate, or from the positions.
    pub acceleration: Source,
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
    /// Some given in the input file, the others by the local quadratic least-squares fit.
    Mixed {
        /// Samples in the fitting window.
        window: usize,
        /// Per coordinate (model order), where its rate and acceleration come from.
        coordinates: Vec<CoordinateSources>,
    },
}

impl Derivatives {
    /// The differentiator's window, when some derivative was differentiated.
    pub fn window(&self) -> Option<usize> {
        match self {
            Derivatives::Smoothed { window } | Derivatives::Mixed { window, .. } => Some(*window),
            Derivatives::Analytic | Derivatives::Given => None,
        }
    }

    /// Whether coordinate `k`'s acceleration was differentiated (from its rates or positions).
    pub fn acceleration_differentiated(&self, k: usize) -> bool {
        match self {
            Derivatives::Smoothed { .. } => true,
            Derivatives::Mixed { coordinates, .. } => {
                coordinates.get(k).is_some_and(|c| c.acceleration != Source::Given)
            }
            Derivatives::Analytic | Derivatives::Given => false,
        }
    }
}

impl std::fmt::Display for Derivatives {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let fit = |window: &usize| format!("local quadratic least-squares fit over {window} samples");
        match self {
            Derivatives::Analytic => write!(f, "analytic derivatives of the sinusoids"),
            Derivatives::Given => write!(f, "rates and accelerations as given in the input"),
            Derivatives::Smoothed { window } => {
                write!(f, "rates and accelerations by a smoothing differentiator ({})", fit(window))
            }
            Derivatives::Mixed { window, coordinates } => {
                let each: Vec<String> = coordinates
                    .iter()
                    .map(|c| {
                        let how = match (c.rate, c.acceleration) {
                            (Source::Given, Source::Given) => "given",
                            (Source::Given, _) => "rate given, acceleration differentiated from it",
                            (_, Source::Given) => "acceleration given, rate differentiated",
                            _ => "both differentiated",
                        };
                        format!("{} {how}", c.name)
                    })
                    .collect();
                write!(
                    f,
                    "rates and accelerations: {} (smoothing differentiator: {})",
                    each.join("; "),
                    fit(window)
                )
            }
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

#[cfg(test)]
mod tests {
    use super::*;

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
