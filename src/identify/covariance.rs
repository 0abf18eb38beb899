//! The estimates' covariance for residuals correlated in time: Newey–West's sandwich.

use nalgebra::DMatrix;

/// Newey–West's `S = Σ_t Σ_s w(|t − s|) g_t g_sᵀ` of the samples' scores `g_t` (`scores`, row
/// `t` of `q` values), with Bartlett's weights `w(l) = 1 − l/(L + 1)` up to `lags` = L; at
/// L = 0 it is White's `Σ g_t g_tᵀ`. The covariance of a least squares with normal matrix `A`
/// is then `A⁻¹ S A⁻¹`.
///
/// Bartlett's triangle is two boxes of L + 1 samples convolved, `(L + 1) w = □ ∗ □`, so
/// `h_t = Σ_s w(|t − s|) g_s` is two running sums and `S = Σ_t g_t h_tᵀ`: O(n q²) instead of
/// the lag-by-lag O(n L q²) (for 30 s at 1 kHz and a lag of 0.25 s, 250 times fewer operations).
pub fn newey_west(scores: &[f64], q: usize, lags: usize) -> DMatrix<f64> {
    let n = scores.len().checked_div(q).unwrap_or(0);
    // c_u = Σ_{s = u − L}^{u} g_s for u up to n − 1 + L (past the last sample too, so that
    // the pairs near the end keep their count), then h_t = Σ_{u = t}^{t + L} c_u: each (t, s)
    // pair with |t − s| ≤ L counted L + 1 − |t − s| times.
    let m = n + lags;
    let mut c = vec![0.0; m * q];
    let mut run = vec![0.0; q];
    for u in 0..m {
        for k in 0..q {
            if u < n {
                run[k] += scores[u * q + k];
            }
            if u > lags {
                run[k] -= scores[(u - lags - 1) * q + k];
            }
            c[u * q + k] = run[k];
        }
    }
    let mut h = vec![0.0; n * q];
    run.iter_mut().for_each(|r| *r = 0.0);
    for u in (0..m).rev() {
        for k in 0..q {
            run[k] += c[u * q + k];
            if u + lags + 1 < m {
                run[k] -= c[(u + lags + 1) * q + k];
            }
            if u < n {
                h[u * q + k] = run[k];
            }
        }
    }
    let scale = 1.0 / (lags + 1) as f64;
    let mut s = DMatrix::<f64>::zeros(q, q);
    for t in 0..n {
        let (g, ht) = (&scores[t * q..(t + 1) * q], &h[t * q..(t + 1) * q]);
        for i in 0..q {
            for j in 0..q {
                s[(i, j)] += g[i] * ht[j] * scale;
            }
        }
    }
    // Symmetric in exact arithmetic; made so to the last bit.
    (&s + s.transpose()) * 0.5
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Rng;

    /// The running sums against the lag-by-lag definition, on random scores, lags beyond the
    /// samples too: equal to 1e-13 relative (measured 7e-16 at L = 1 to 1.9e-14 at L = 200, the
    /// running sums' cancellation); a wrong weight (1 − l/L) is caught.
    #[test]
    fn equals_the_lag_by_lag_sum() {
        let (n, q) = (97, 3);
        let mut rng = Rng::new(7);
        let g: Vec<f64> = (0..n * q).map(|_| rng.range(-1.0, 1.0)).collect();
        let direct = |lags: usize, denominator: f64| {
            let mut s = DMatrix::<f64>::zeros(q, q);
            for l in 0..=lags {
                let w = 1.0 - l as f64 / denominator;
                for t in l..n {
                    for i in 0..q {
                        for j in 0..q {
                            let v = g[t * q + i] * g[(t - l) * q + j];
                            s[(i, j)] += if l == 0 { v } else { w * v };
                            if l > 0 {
                                s[(j, i)] += w * v;
                            }
                        }
                    }
                }
            }
            s
        };
        for lags in [0, 1, 5, 40, 96, 200] {
            let fast = newey_west(&g, q, lags);
            let slow = direct(lags.min(n - 1), (lags + 1) as f64);
            let scale = slow.norm();
            assert!(
                (&fast - &slow).norm() < 1e-13 * scale,
                "L = {lags}: {:e} of {scale}",
                (&fast - &slow).norm()
            );
            if (2..n - 1).contains(&lags) {
                let wrong = direct(lags, lags as f64);
                assert!((&fast - &wrong).norm() > 1e-6 * scale, "negative control at L = {lags}");
            }
        }
    }
}
