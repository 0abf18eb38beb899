//! Spikes in differentiated accelerations: a corner in the positions (a hold–ramp–hold) or a
//! step in the rates has no finite acceleration, and the differentiator turns it into a narrow
//! peak whose height grows as its window shrinks (the rate's step over the window's span), with
//! forces to match. [`Sampled::spikes`] finds them so that the program can say so.
//!
//! The test is robust and local in time: per coordinate, a sample is beyond the rest when its
//! deviation from the median exceeds [`SPIKE_FACTOR`] median absolute deviations (MAD) and
//! [`SPIKE_FLOOR`]; a run of such samples is a spike only when it is at most two windows long.
//! A smooth sine never comes near (its largest deviation is √2 MADs); a trapezoidal velocity
//! profile, whose accelerations are steps, has runs as long as its acceleration phases, which are
//! resolved and are not spikes.

use super::Sampled;

/// Deviations from the median beyond this many MADs are outliers. Differentiated noise (about
/// Gaussian) reaches 7 MADs in 10⁵ samples; a corner's peak is many thousands.
pub const SPIKE_FACTOR: f64 = 20.0;

/// Deviations below this (rad/s² or m/s²) are never spikes: when most samples have one
/// acceleration (holds, ramps), the MAD is rounding noise, and a thousandth of a unit is
/// negligible for any manipulator.
pub const SPIKE_FLOOR: f64 = 1e-3;

/// A narrow peak in a differentiated acceleration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spike {
    /// The coordinate (model order).
    pub coordinate: usize,
    /// The sample of the peak.
    pub index: usize,
    /// Its time, s.
    pub time: f64,
    /// The acceleration there (rad/s² or m/s²).
    pub acceleration: f64,
    /// The median of the coordinate's accelerations.
    pub median: f64,
    /// Their median absolute deviation from it.
    pub mad: f64,
    /// Samples in the run beyond the threshold.
    pub width: usize,
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    match n {
        0 => 0.0,
        _ if n % 2 == 1 => v[n / 2],
        _ => 0.5 * (v[n / 2 - 1] + v[n / 2]),
    }
}

/// The spikes of one series `a` differentiated over `window` samples: per run of outliers, the
/// sample of largest deviation, as `(index, median, mad, width)`.
fn spikes_of(a: &[f64], window: usize) -> Vec<(usize, f64, f64, usize)> {
    let mut sorted = a.to_vec();
    let med = median(&mut sorted);
    let mut dev: Vec<f64> = a.iter().map(|x| (x - med).abs()).collect();
    let mad = median(&mut dev);
    let threshold = (SPIKE_FACTOR * mad).max(SPIKE_FLOOR);
    let mut out = Vec::new();
    let mut i = 0;
    while i < a.len() {
        if (a[i] - med).abs() <= threshold {
            i += 1;
            continue;
        }
        let start = i;
        while i < a.len() && (a[i] - med).abs() > threshold {
            i += 1;
        }
        if i - start <= 2 * window {
            let peak = (start..i).max_by(|&p, &q| (a[p] - med).abs().total_cmp(&(a[q] - med).abs()));
            out.extend(peak.map(|p| (p, med, mad, i - start)));
        }
    }
    out
}

impl Sampled {
    /// The spikes of the accelerations that were differentiated (none for given or analytic
    /// ones), by coordinate, then time.
    pub fn spikes(&self) -> Vec<Spike> {
        let Some(window) = self.derivatives.window() else {
            return Vec::new();
        };
        let nq = self.theta.first().map_or(0, Vec::len);
        let mut out = Vec::new();
        for k in (0..nq).filter(|&k| self.derivatives.acceleration_differentiated(k)) {
            let a: Vec<f64> = self.theta_ddot.iter().map(|row| row[k]).collect();
            for (index, median, mad, width) in spikes_of(&a, window) {
                out.push(Spike {
                    coordinate: k,
                    index,
                    time: self.time[index],
                    acceleration: a[index],
                    median,
                    mad,
                    width,
                });
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trajectory::{read_csv, Derivatives, ReadOptions};

    fn model() -> crate::codegen::model::Model {
        crate::codegen::model::Model::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/model.yaml")).unwrap()
    }

    /// A positions-only file at `rate` Hz over `duration` s, theta1 = home + `f(t)`, the other
    /// coordinates at home.
    fn motion(f: &dyn Fn(f64) -> f64, rate: f64, duration: f64, window: usize) -> Sampled {
        let home = model().home();
        let mut text = String::from("t,theta1,theta2,x3\n");
        for i in 0..=(rate * duration) as usize {
            let t = i as f64 / rate;
            text += &format!("{t},{},{},{}\n", home[0] + f(t), home[1], home[2]);
        }
        read_csv(&text, "m.csv", &model(), &ReadOptions::window(window)).unwrap()
    }

    /// The peak of a quadratic least-squares second derivative over `w = 2m + 1` samples
    /// spaced `h` at a rate step `dv` in the window's middle, in closed form: the fit's
    /// curvature of `y_i = dv·h·max(i, 0)` is `c = Σ(i² − M)·y_i / Σ(i² − M)²` with
    /// `M = m(m+1)/3` (the mean of i², which makes `i² − M` orthogonal to 1 and i), and
    /// θ̈ = 2c/h².
    fn corner_peak(dv: f64, h: f64, w: usize) -> f64 {
        let m = (w / 2) as f64;
        let mean = m * (m + 1.0) / 3.0;
        let i = |k: usize| k as f64 - m;
        let num: f64 = (0..w).map(|k| (i(k) * i(k) - mean) * i(k).max(0.0)).sum();
        let den: f64 = (0..w).map(|k| (i(k) * i(k) - mean).powi(2)).sum();
        2.0 * dv * num / (h * den)
    }

    /// Hold 1 s, ramp 0.2 rad in 1 s, hold 1 s: the rate steps by ±0.2 rad/s at t = 1 s and
    /// 2 s, and the differentiated acceleration has a spike at each, as high as
    /// [`corner_peak`] says (34.97 rad/s² for 11 samples at 1 kHz: the 615 kN of the issue);
    /// the flat coordinates have none.
    #[test]
    fn a_hold_ramp_hold_has_a_spike_at_each_corner() {
        let ramp = |t: f64| 0.2 * (t - 1.0).clamp(0.0, 1.0);
        for (rate, window) in [(1000.0, 11), (1000.0, 55), (100.0, 11)] {
            let spikes = motion(&ramp, rate, 3.0, window).spikes();
            let at: Vec<(usize, f64)> = spikes.iter().map(|s| (s.coordinate, s.time)).collect();
            assert_eq!(at, [(0, 1.0), (0, 2.0)], "{rate} Hz, {window}: {spikes:?}");
            let peak = corner_peak(0.2, 1.0 / rate, window);
            // Measured: agreement to 6.4e-13 relative; the holds and the ramp differentiate to
            // a MAD of 1.2e-11 rad/s² at most.
            for (s, sign) in spikes.iter().zip([1.0, -1.0]) {
                assert!((s.acceleration / (sign * peak) - 1.0).abs() < 1e-11, "{peak}: {s:?}");
                assert!(s.width <= window && s.mad < 1e-9, "{s:?}");
            }
        }
        // Five times the window, a fifth of the peak: the window sets it, not the motion.
        let ratio = corner_peak(0.2, 1e-3, 11) / corner_peak(0.2, 1e-3, 55);
        assert!((ratio - 5.0).abs() < 0.3 && (corner_peak(0.2, 1e-3, 11) - 34.965).abs() < 1e-3, "{ratio}");
    }

    /// The negative controls: a sine (of the same amplitude), and a trapezoidal velocity
    /// profile, whose accelerations step but last longer than the window (resolved, the
    /// same for any window), have no spikes; given accelerations are never checked.
    #[test]
    fn a_sine_and_a_trapezoidal_profile_have_none() {
        let sine = |t: f64| 0.2 * (std::f64::consts::TAU * 0.5 * t).sin();
        assert_eq!(motion(&sine, 1000.0, 3.0, 11).spikes(), []);
        assert_eq!(motion(&sine, 100.0, 3.0, 11).spikes(), []);
        // Accelerate at 1 rad/s² for 0.2 s, coast 2.6 s, brake for 0.2 s.
        let trapezoid = |t: f64| {
            let (a, ta, total) = (1.0, 0.2, 3.0);
            let v = a * ta;
            if t < ta {
                0.5 * a * t * t
            } else if t < total - ta {
                0.5 * v * ta + v * (t - ta)
            } else {
                let r = total - t;
                v * (total - ta) - 0.5 * a * r * r
            }
        };
        let m = motion(&trapezoid, 1000.0, 3.0, 11);
        assert_eq!(m.spikes(), []);
        // It is the runs' length that tells: the same profile's acceleration phases are
        // outliers by the MAD (the coast is most of the samples).
        let a: Vec<f64> = m.theta_ddot.iter().map(|r| r[0]).collect();
        assert!(a.iter().filter(|a| a.abs() > 0.5).count() > 300);
        let mut given = motion(&|t| 0.2 * (t - 1.0).clamp(0.0, 1.0), 1000.0, 3.0, 11);
        given.derivatives = Derivatives::Given;
        assert_eq!(given.spikes(), []);
    }
}
