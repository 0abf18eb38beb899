//! The parameter adaptation of vdc-control.md §2.4 (and §2.6 item 7): the published discrete
//! integrator with output limits, `θ̂[k] = clamp(θ̂[k−1] + ρ (T/2)(s[k] + s[k−1]), θ⁻, θ⁺)`.
//!
//! It is the discrete form of the VDC projection `θ̂̇ = ρ P(s, θ̂)`, where `P(s, θ̂) = 0` when the
//! estimate sits on a bound and the signal pushes outwards, and `s` otherwise: between the bounds
//! the trapezoid integrates the signal; on a bound an outward signal leaves the estimate there
//! and an inward one moves it off at once.

use crate::scalar::{clamp, Scalar};

/// `θ̂[k] = clamp(θ̂[k−1] + ρ (T/2)(s[k] + s[k−1]), θ⁻, θ⁺)`: vdc-control.md §2.4's clamped
/// trapezoid, for one parameter (`estimate` = `θ̂[k−1]`, `signal` = `s[k]`, `previous_signal` =
/// `s[k−1]`, `half_period` = T/2, `lower ≤ upper`).
///
/// The result is inside `[lower, upper]` whatever the signals are: a non-finite sum clamps to a
/// bound (libm `fmax` maps NaN to `lower`). A rate of zero freezes the estimate (for finite
/// signals).
pub fn update<S: Scalar>(
    estimate: S,
    signal: S,
    previous_signal: S,
    rate: S,
    half_period: S,
    lower: S,
    upper: S,
) -> S {
    clamp(estimate + rate * half_period * (signal + previous_signal), lower, upper)
}

#[cfg(test)]
mod tests {
    use super::*;

    const HALF: f64 = 0.5e-3;

    /// Uniform in [−1, 1).
    fn rnd(rng: &mut crate::rng::Rng) -> f64 {
        rng.symmetric(1.0)
    }

    /// The projection never leaves its bounds: random and extreme signals (huge, infinite, NaN),
    /// rates and bounds, 200 000 steps. Negative control: the unclamped trapezoid does leave them.
    #[test]
    fn stays_in_bounds_for_any_signal() {
        let mut seed = crate::rng::Rng::new(11);
        let extremes = [0.0, 1e300, -1e300, f64::INFINITY, f64::NEG_INFINITY, f64::NAN, f64::MIN_POSITIVE];
        let (mut escaped, mut steps) = (0, 0);
        for _ in 0..200 {
            let a = 10.0 * rnd(&mut seed);
            let (lower, upper) = (a - rnd(&mut seed).abs(), a + rnd(&mut seed).abs());
            let rate = 10f64.powf(3.0 * rnd(&mut seed));
            let mut estimate = 0.5 * (lower + upper);
            let mut unclamped = estimate;
            let mut previous = 0.0;
            for n in 0..1000 {
                let s = if n % 97 == 0 { extremes[n % extremes.len()] } else { 1e4 * rnd(&mut seed) };
                estimate = update(estimate, s, previous, rate, HALF, lower, upper);
                assert!(estimate >= lower && estimate <= upper, "{estimate} outside [{lower}, {upper}]");
                unclamped += rate * HALF * (s + previous);
                escaped += usize::from(!(unclamped >= lower && unclamped <= upper));
                previous = s;
                steps += 1;
            }
        }
        assert!(escaped > steps / 10, "negative control: {escaped} of {steps}");
    }

    /// Rate zero freezes the estimate bit for bit (finite signals). Negative control: a rate of
    /// 1e-12 does not.
    #[test]
    fn rate_zero_freezes() {
        let mut seed = crate::rng::Rng::new(5);
        let mut estimate = 0.3;
        let mut moved = 0.3;
        for _ in 0..1000 {
            let (s, p) = (1e6 * rnd(&mut seed), 1e6 * rnd(&mut seed));
            estimate = update(estimate, s, p, 0.0, HALF, -1.0, 1.0);
            moved = update(moved, s, p, 1e-12, HALF, -1.0, 1.0);
        }
        assert_eq!(estimate.to_bits(), 0.3f64.to_bits());
        assert_ne!(moved, 0.3);
    }

    /// Between the bounds the trapezoid integrates a constant signal and a ramp exactly (the
    /// continuous projection is `θ̂ = θ̂0 + ρ ∫ s dt` there): `θ̂0 + ρ c t` and `θ̂0 + ρ a t²/2`.
    /// Measured worst 5.4e-14 (constant, accumulated) and 6.7e-16 (ramp) absolute on values of
    /// order one over 2000 steps; tolerance 1e-12. Negative control: the forward-Euler rectangle rule
    /// misses the ramp's integral by ρ a T t/2 (≈ 1e-3 here).
    #[test]
    fn integrates_between_the_bounds() {
        let (rho, c, a, theta0) = (10.0, 0.04, 0.05, 0.25);
        let (mut constant, mut ramp, mut euler) = (theta0, theta0, theta0);
        let (mut worst_c, mut worst_r) = (0.0f64, 0.0f64);
        let mut previous_ramp = 0.0;
        for k in 1..=2000 {
            let t = k as f64 * 2.0 * HALF;
            constant = update(constant, c, c, rho, HALF, -10.0, 10.0);
            ramp = update(ramp, a * t, previous_ramp, rho, HALF, -10.0, 10.0);
            euler += rho * 2.0 * HALF * a * t;
            previous_ramp = a * t;
            worst_c = worst_c.max((constant - (theta0 + rho * c * t)).abs());
            worst_r = worst_r.max((ramp - (theta0 + rho * a * t * t / 2.0)).abs());
        }
        assert!(worst_c < 1e-12 && worst_r < 1e-12, "worst {worst_c:e}, {worst_r:e}");
        let t = 2000.0 * 2.0 * HALF;
        assert!((euler - (theta0 + rho * a * t * t / 2.0)).abs() > 1e-4);
    }

    /// On a bound, an outward signal keeps the estimate there (κ = 0) and an inward one moves
    /// it off in the same step by exactly the integral (κ = s). Negative control: a
    /// projection-free integrator (no clamp) would remember the outward excursion and come back
    /// later.
    #[test]
    fn the_bounds_act_as_the_projection() {
        let (rho, lower, upper) = (1.0, 0.0, 1.0);
        let mut estimate = upper;
        let mut unclamped = upper;
        for _ in 0..100 {
            estimate = update(estimate, 10.0, 10.0, rho, HALF, lower, upper);
            unclamped += rho * HALF * 20.0;
        }
        assert_eq!(estimate, upper);
        let inward = update(estimate, -10.0, -10.0, rho, HALF, lower, upper);
        assert_eq!(inward, upper - rho * HALF * 20.0);
        assert!(unclamped - rho * HALF * 20.0 > upper, "negative control");
        // The lower bound likewise.
        let at_lower = update(lower, -5.0, -5.0, rho, HALF, lower, upper);
        assert_eq!(at_lower, lower);
        assert_eq!(update(lower, 5.0, 5.0, rho, HALF, lower, upper), lower + rho * HALF * 10.0);
    }
}
