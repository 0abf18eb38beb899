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
