//! Seeded pseudo-random states inside a model's workspace (for `bench`).

use vdcgen::codegen::model::Model;

/// SplitMix64: tiny, seedable, good enough to spread states over the workspace.
pub struct Rng(u64);

impl Rng {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        Rng(seed)
    }

    /// Uniform in [0, 1).
    pub fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [a, b).
    pub fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next_f64()
    }
}

/// One state: θ, θ̇, θ̈, wrench.
pub type State = (Vec<f64>, Vec<f64>, Vec<f64>, [f64; 6]);

/// `count` states with θ inside the stroke-feasible ranges (5 % margin), rates ±1, accelerations ±2.
pub fn states(model: &Model, count: usize, seed: u64) -> Vec<State> {
    let ranges = model.coordinate_ranges();
    let mut rng = Rng::new(seed);
    (0..count)
        .map(|_| {
            let theta = ranges.iter().map(|&(a, b)| rng.range(a + 0.05 * (b - a), b - 0.05 * (b - a))).collect();
            let theta_dot = ranges.iter().map(|_| rng.range(-1.0, 1.0)).collect();
            let theta_ddot = ranges.iter().map(|_| rng.range(-2.0, 2.0)).collect();
            let mut w = [0.0; 6];
            for v in &mut w {
                *v = rng.range(-100.0, 100.0);
            }
            (theta, theta_dot, theta_ddot, w)
        })
        .collect()
}
