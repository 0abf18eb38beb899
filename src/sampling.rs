//! Seeded pseudo-random states inside a model's workspace, for benchmarks and tests.

use crate::codegen::model::Model;

pub use crate::codegen::rng::Rng;

/// One state: θ, θ̇, θ̈, wrench.
pub type State = (Vec<f64>, Vec<f64>, Vec<f64>, [f64; 6]);

/// How widely [`states`] spreads.
#[derive(Debug, Clone, Copy)]
pub struct Spread {
    /// Fraction of each coordinate's feasible range left out at each end.
    pub margin: f64,
    /// Rates uniform in ±this (rad/s or m/s).
    pub rate: f64,
    /// Accelerations uniform in ±this.
    pub acceleration: f64,
    /// Wrench components uniform in ±this (N, N·m).
    pub wrench: f64,
}

impl Default for Spread {
    /// 5 % margin, rates ±1, accelerations ±2, wrench ±100.
    fn default() -> Self {
        Spread { margin: 0.05, rate: 1.0, acceleration: 2.0, wrench: 100.0 }
    }
}

/// `count` seeded states with θ inside the stroke-feasible ranges of the model.
pub fn states(model: &Model, count: usize, seed: u64, spread: Spread) -> Vec<State> {
    let ranges = model.coordinate_ranges();
    let mut rng = Rng::new(seed);
    (0..count)
        .map(|_| {
            let m = spread.margin;
            let theta = ranges.iter().map(|&(a, b)| rng.range(a + m * (b - a), b - m * (b - a))).collect();
            let theta_dot = ranges.iter().map(|_| rng.range(-spread.rate, spread.rate)).collect();
            let theta_ddot =
                ranges.iter().map(|_| rng.range(-spread.acceleration, spread.acceleration)).collect();
            let mut w = [0.0; 6];
            for v in &mut w {
                *v = rng.range(-spread.wrench, spread.wrench);
            }
            (theta, theta_dot, theta_ddot, w)
        })
        .collect()
}
