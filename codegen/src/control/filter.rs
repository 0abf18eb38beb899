//! The controller's second-order low-pass filters (vdc-control.md §1 item 2, §2.4, §2.6 item 3):
//! `H(s) = ωc² / (s² + 2ζωc s + ωc²)` discretised by the Tustin (bilinear) rule
//! `s = (2/T)(z − 1)/(z + 1)` without frequency prewarping, as the published
//! `init2ndOrderLowPassFilter.m` does (its coefficients are printed in vdc-control.md §4 and
//! checked below).
//!
//! The coefficients are `f64` numbers computed once at configuration time; the filter step is
//! generic over [`Scalar`] so the generic controller and the generated code run the same
//! arithmetic.

use crate::scalar::Scalar;

/// Tustin 2nd-order low-pass coefficients `[b0, b1, b2, a1, a0]` of
/// `y = b0 x + b1 x1 + b2 x2 − a1 y1 − a0 y2`, for a cutoff (natural frequency) in Hz, a damping
/// ratio ζ and a sample period T in s.
///
/// With `K = 2/T` and `ω = 2π·cutoff` the bilinear map gives
/// `D = K² + 2ζωK + ω²`, `b0 = b2 = ω²/D`, `b1 = 2ω²/D`, `a1 = 2(ω² − K²)/D`,
/// `a0 = (K² − 2ζωK + ω²)/D`. The caller validates its numbers (positive cutoff, damping and
/// period); nonsense in gives non-finite coefficients out, never a panic.
pub fn low_pass(cutoff_hz: f64, damping: f64, period: f64) -> [f64; 5] {
    let k = 2.0 / period;
    let w = 2.0 * std::f64::consts::PI * cutoff_hz;
    let (k2, w2) = (k * k, w * w);
    let d = k2 + 2.0 * damping * w * k + w2;
    [w2 / d, 2.0 * w2 / d, w2 / d, 2.0 * (w2 - k2) / d, (k2 - 2.0 * damping * w * k + w2) / d]
}

/// The coefficients of no filter: the output is the input.
pub const PASSTHROUGH: [f64; 5] = [1.0, 0.0, 0.0, 0.0, 0.0];

/// One filter step; `state = [x1, x2, y1, y2]` (the last two inputs and outputs) is updated in
/// place; returns `y`.
///
/// With [`PASSTHROUGH`] coefficients `y` is `x` bit for bit (the zero terms add `±0`), except
/// that an input of `−0.0` comes out as `+0.0`, and for finite states.
pub fn step<S: Scalar>(coef: &[S; 5], state: &mut [S; 4], x: S) -> S {
    let [b0, b1, b2, a1, a0] = *coef;
    let [x1, x2, y1, y2] = *state;
    let y = b0 * x + b1 * x1 + b2 * x2 - a1 * y1 - a0 * y2;
    *state = [x, x1, y, y1];
    y
}

/// The state of a filter at rest at `x` (a fresh controller's filters start at their first
/// input, so there is no start-up transient).
pub fn rest<S: Scalar>(x: S) -> [S; 4] {
    [x, x, x, x]
}

#[cfg(test)]
mod tests {
    use super::*;

    const T: f64 = 1e-3;

    /// The relative size of `a − b` against `|b|`.
    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    /// vdc-control.md §4 prints the coefficients of the published filters (b2 b1 b0; a1 a0) for
    /// 24 Hz and 8 Hz, ζ = 1, T = 1 ms, to six significant digits (seven for a1 and a0). Each
    /// must agree to half a unit of its last printed digit. Negative control: prewarping the
    /// cutoff (ω → K tan(ωT/2)) moves b0 by 0.35 % at 24 Hz, far outside.
    #[test]
    fn coefficients_match_the_published_table() {
        // (cutoff, printed [b0, b1, b2, a1, a0], half a unit of the last printed digit of each)
        let table = [
            (
                24.0,
                [4.91568e-3, 9.83136e-3, 4.91568e-3, -1.7195524, 0.7392151],
                [5e-9, 5e-9, 5e-9, 5e-8, 5e-8],
            ),
            (
                8.0,
                [6.01062e-4, 1.20212e-3, 6.01062e-4, -1.9019337, 0.9043380],
                [5e-10, 5e-9, 5e-10, 5e-8, 5e-8],
            ),
        ];
        for (f, printed, half_digit) in table {
            let c = low_pass(f, 1.0, T);
            for i in 0..5 {
                assert!(
                    (c[i] - printed[i]).abs() <= half_digit[i],
                    "{f} Hz coefficient {i}: {} vs {}",
                    c[i],
                    printed[i]
                );
            }
            // Negative control: the prewarped design is a different filter.
            let k = 2.0 / T;
            let wp = k * (std::f64::consts::PI * f * T).tan();
            let prewarped_b0 = wp * wp / (k * k + 2.0 * wp * k + wp * wp);
            assert!((prewarped_b0 - printed[0]).abs() > 100.0 * half_digit[0]);
        }
    }

    /// DC gain `(b0 + b1 + b2)/(1 + a1 + a0)` is one (the two sums are formed independently of
    /// the design formulas), on the scale of their terms (the sums cancel to about (ωT)²). Measured
    /// worst 8.8e-17 over the cutoffs and dampings below; tolerance 1e-14. Negative control: a wrong numerator (`b1 = ω²/D`) is far from one.
    #[test]
    fn dc_gain_is_one() {
        let mut worst = 0.0f64;
        for f in [0.5, 2.0, 8.0, 24.0, 60.0, 200.0] {
            for zeta in [0.5, 0.707, 1.0, 2.0] {
                let [b0, b1, b2, a1, a0] = low_pass(f, zeta, T);
                // The sums cancel to about (ωT)², so compare on the scale of their terms.
                worst = worst.max((b0 + b1 + b2 - (1.0 + a1 + a0)).abs() / (1.0 + a1.abs() + a0.abs()));
                assert!(rel(b0 + 0.5 * b1 + b2, 1.0 + a1 + a0) > 0.1);
            }
        }
        assert!(worst < 1e-14, "worst {worst:e}");
    }

    /// The unit step response of a filter at rest at zero against its closed form. With ζ = 1
    /// the Tustin denominator is `((K + ω) − (K − ω) z⁻¹)²`, a double pole `p = (K − ω)/(K + ω)`,
    /// and `b0 = g = ω²/(K + ω)²`, so
    /// `Y(z) = g (1 + z⁻¹)² / ((1 − p z⁻¹)² (1 − z⁻¹))` and by partial fractions
    /// `y[k] = 1 + B p^k + C (k + 1) p^k` with `C = g (1 + p)²/(p (p − 1))` (the residue at the
    /// double pole) and `B = g − 1 − C` (from `y[0] = g`). Measured worst 1.8e-15 (24 Hz) and
    /// 1.0e-13 (8 Hz, the slower pole accumulates more) over 3000 samples; tolerance 1e-12.
    /// Negative control: the continuous step response `1 − (1 + ωt) e^{−ωt}` differs by 2.7e-2
    /// and 9.2e-3 (the discretisation; checked > 1e-4).
    #[test]
    fn step_response_matches_its_closed_form() {
        for f in [24.0, 8.0] {
            let coef = low_pass(f, 1.0, T);
            let (k, w) = (2.0 / T, 2.0 * std::f64::consts::PI * f);
            let p = (k - w) / (k + w);
            let g = w * w / ((k + w) * (k + w));
            let c = g * (1.0 + p) * (1.0 + p) / (p * (p - 1.0));
            let b = g - 1.0 - c;
            let mut state = rest(0.0);
            let (mut worst, mut continuous) = (0.0f64, 0.0f64);
            for n in 0..3000 {
                let y = step(&coef, &mut state, 1.0);
                let closed = 1.0 + b * p.powi(n) + c * (n as f64 + 1.0) * p.powi(n);
                worst = worst.max((y - closed).abs());
                let t = n as f64 * T;
                continuous = continuous.max((y - (1.0 - (1.0 + w * t) * (-w * t).exp())).abs());
            }
            assert!(worst < 1e-12, "{f} Hz: worst {worst:e}");
            assert!(continuous > 1e-4, "{f} Hz: negative control {continuous:e}");
        }
    }

    /// A filter at rest at `x` stays at `x` under the constant input `x`, to rounding: measured
    /// worst 1.2e-13 relative (8 Hz; 4e-15 at 24 Hz) over 10 000 steps, i.e. 2.9e-16 times
    /// `1 + a1 + a0`; tolerance 1e-14 on that scaled figure. Negative control: starting at rest
    /// at zero instead gives a transient.
    #[test]
    fn rest_is_a_fixed_point() {
        for f in [24.0, 8.0] {
            let coef = low_pass(f, 1.0, T);
            for x in [1.0, -3.5e7, 2.7e-9, 190e5] {
                let mut state = rest(x);
                let mut worst = 0.0f64;
                for _ in 0..10_000 {
                    worst = worst.max(rel(step(&coef, &mut state, x), x));
                }
                // The fixed point is x (b0 + b1 + b2)/(1 + a1 + a0) in rounded arithmetic: the
                // rounding of the sums is amplified by 1/(1 + a1 + a0) (400 at 8 Hz).
                let scaled = worst * (1.0 + coef[3] + coef[4]);
                assert!(scaled < 1e-14, "{f} Hz, x = {x}: worst {worst:e}");
                let mut fresh = rest(0.0);
                assert!(rel(step(&coef, &mut fresh, x), x) > 0.9);
            }
        }
    }

    /// PASSTHROUGH returns its input bit for bit, whatever the state holds. Negative control:
    /// the 24 Hz filter does not.
    #[test]
    fn passthrough_is_the_identity() {
        let mut state = [3.0, -7.0, 1e30, -2e-300];
        let mut rng = crate::rng::Rng::new(0x5eed);
        for _ in 0..1000 {
            // A random sign, mantissa and decimal exponent in [−300, 300).
            let mantissa = rng.symmetric(1.0);
            let x = mantissa * 10f64.powi((rng.next_u64() % 600) as i32 - 300);
            assert_eq!(step(&PASSTHROUGH, &mut state, x).to_bits(), x.to_bits(), "{x:e}");
        }
        let mut s = rest(0.0);
        assert_ne!(step(&low_pass(24.0, 1.0, T), &mut s, 1.0), 1.0);
    }
}
