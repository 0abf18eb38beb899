//! A physically consistent set of every body's ten standard parameters that reproduces the
//! identified base parameters (`vdcgen identify --full`).
//!
//! A body's parameters `π = (m, h, I_o)` (mass, first moment, inertia tensor about its frame's
//! origin) are physically consistent — positive mass, a positive semidefinite inertia about the
//! centre of mass whose principal moments satisfy the triangle inequalities — exactly when its
//! pseudo-inertia `J = [[½ tr(I_o) E − I_o, h], [hᵀ, m]]` is positive semidefinite (Wensing,
//! Kim and Slotine, 2017). `J` is a linear, invertible map of `π` (ten numbers each).
//!
//! Among the consistent sets, the one sought minimizes
//! `½ (Kπ − β̂)ᵀ H (Kπ − β̂) + ½ Σ_k w_k (π_k − π⁰_k)²`: the identification's fit (its base
//! parameters `β = Kπ`, `β̂` and their information `H` from the least squares, friction held
//! at its estimate) and a weak pull towards the model file's `π⁰`, which decides the
//! directions no log can tell (the fixed base, a planar crane's out-of-plane moments). The
//! problem is convex (a quadratic over PSD cones); it is solved by a log-determinant barrier
//! and Newton's method (Boyd and Vandenberghe, *Convex Optimization*, §11.3): minimize
//! `f(π) − μ Σ_b log det J_b(π)` from a strictly feasible start for a falling μ, each Newton
//! step backtracked to stay inside every cone, so every iterate is consistent. Newton is
//! affine-invariant: the fit's information spans many decades (the log's well excited
//! directions against the prior's), where a first-order method (ADMM, tried first) needed
//! tens of thousands of iterations.
//!
//! A conic solver with PSD cones (Clarabel) was the first choice; its semidefinite cones need
//! a system BLAS and LAPACK, which a fresh machine with only the Rust toolchain lacks, and
//! these cones are 4×4 with 10 variables per body: each Newton system is 10·bodies wide.

use super::IdentifyError;
use crate::codegen::inertial::STANDARD_PARAMETERS;
use nalgebra::{DMatrix, DVector, Matrix4};

/// `J` of a body's standard parameters `[m, hx, hy, hz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz]`.
pub fn pseudo_inertia(p: &[f64]) -> Matrix4<f64> {
    let [m, hx, hy, hz, xx, xy, yy, xz, yz, zz] = std::array::from_fn(|k| p[k]);
    let half = 0.5 * (xx + yy + zz);
    Matrix4::new(
        half - xx,
        -xy,
        -xz,
        hx, //
        -xy,
        half - yy,
        -yz,
        hy, //
        -xz,
        -yz,
        half - zz,
        hz, //
        hx,
        hy,
        hz,
        m,
    )
}

/// The standard parameters of a pseudo-inertia (the inverse of [`pseudo_inertia`]): `I_o =
/// tr(Σ) E − Σ`.
pub fn of_pseudo_inertia(j: &Matrix4<f64>) -> [f64; STANDARD_PARAMETERS] {
    let trace = j[(0, 0)] + j[(1, 1)] + j[(2, 2)];
    [
        j[(3, 3)],
        j[(0, 3)],
        j[(1, 3)],
        j[(2, 3)],
        trace - j[(0, 0)],
        -j[(0, 1)],
        trace - j[(1, 1)],
        -j[(0, 2)],
        -j[(1, 2)],
        trace - j[(2, 2)],
    ]
}

/// Barrier stages (μ divided by 10 each) and Newton steps per stage at most; a stage ends when
/// the Newton decrement is below 1e-3 μ (or rounding's share of the objective).
const STAGES: usize = 20;
const NEWTON_STEPS: usize = 60;

/// The consistent standard parameters (10 per body, model order) nearest to the fit: `k` maps
/// them to the base parameters (`[base × 10·bodies]`), `information` is `H` and `estimate`
/// `β̂`, `prior` the model file's `π⁰`, `weights` the `w_k`.
pub fn consistent(
    k: &DMatrix<f64>,
    information: &DMatrix<f64>,
    estimate: &DVector<f64>,
    prior: &DVector<f64>,
    weights: &DVector<f64>,
) -> Result<Vec<f64>, IdentifyError> {
    let p = prior.len();
    let bodies = p / STANDARD_PARAMETERS;
    // The quadratic ½ πᵀ P π − cᵀ π.
    let kh = k.transpose() * information;
    let mut quadratic = &kh * k;
    for i in 0..p {
        quadratic[(i, i)] += weights[i];
    }
    let linear = &kh * estimate + weights.component_mul(prior);
    let objective = |pi: &DVector<f64>| 0.5 * pi.dot(&(&quadratic * pi)) - linear.dot(pi);
    // ∂J/∂π_k, the same for every body.
    let basis: [Matrix4<f64>; STANDARD_PARAMETERS] = std::array::from_fn(|k| {
        let mut e = [0.0; STANDARD_PARAMETERS];
        e[k] = 1.0;
        pseudo_inertia(&e)
    });
    let body = |pi: &DVector<f64>, b: usize| pseudo_inertia(&pi.as_slice()[b * 10..b * 10 + 10]);
    let interior = |pi: &DVector<f64>| (0..bodies).all(|b| body(pi, b).cholesky().is_some());
    // A strictly feasible start: the model file's parameters, each pseudo-inertia lifted by
    // 1e-6 of its trace (a planar link's is singular: no extent across its plane).
    let mut pi = prior.clone();
    for b in 0..bodies {
        let j = body(&pi, b);
        let lifted = j + Matrix4::identity() * (1e-6 * j.trace().abs()).max(1e-12);
        pi.as_mut_slice()[b * 10..b * 10 + 10].copy_from_slice(&of_pseudo_inertia(&lifted));
    }
    if !interior(&pi) {
        return Err(IdentifyError::Undetermined { condition: f64::INFINITY });
    }
    // The barrier's weight starts at the quadratic's scale and falls tenfold per stage: the
    // gap to the optimum is at most 4 μ per body.
    let mut mu = (objective(&pi) - objective(&DVector::zeros(p))).abs().max(1.0) / (4 * bodies) as f64;
    // Every iterate is strictly inside every cone: where rounding stops Newton (a cone's
    // matrix too near singular to invert, a Hessian no shift makes positive), the iterate
    // reached is the answer.
    'stages: for _ in 0..STAGES {
        for _ in 0..NEWTON_STEPS {
            let mut gradient = &quadratic * &pi - &linear;
            let mut hessian = quadratic.clone();
            for b in 0..bodies {
                let Some(inv) = body(&pi, b).cholesky().map(|c| c.inverse()) else {
                    break 'stages;
                };
                let a: [Matrix4<f64>; 10] = std::array::from_fn(|k| inv * basis[k]);
                for r in 0..10 {
                    gradient[b * 10 + r] -= mu * a[r].trace();
                    for c in 0..10 {
                        hessian[(b * 10 + r, b * 10 + c)] += mu * (a[r] * a[c]).trace();
                    }
                }
            }
            // The fit's information spans ~20 decades over the prior's: where rounding leaves the
            // Hessian not quite positive, a tiny multiple of its diagonal's largest is added.
            let largest = (0..p).map(|i| hessian[(i, i)]).fold(0.0f64, f64::max);
            let mut shift = 0.0;
            let step = loop {
                let mut h = hessian.clone();
                for i in 0..p {
                    h[(i, i)] += shift * largest;
                }
                if let Some(c) = h.cholesky() {
                    break -c.solve(&gradient);
                }
                shift = if shift == 0.0 { 1e-15 } else { shift * 100.0 };
                if shift > 1e-3 {
                    break 'stages;
                }
            };
            let decrement = -gradient.dot(&step);
            // Solved to well within the stage's gap (4 μ per body), or to rounding.
            if decrement < (1e-3 * mu).max(1e-15 * objective(&pi).abs()) {
                break;
            }
            // Backtracking: inside every cone, and an Armijo decrease of the barrier objective.
            let barrier = |x: &DVector<f64>| {
                objective(x) - mu * (0..bodies).map(|b| body(x, b).determinant().ln()).sum::<f64>()
            };
            let here = barrier(&pi);
            let mut t = 1.0;
            loop {
                let next = &pi + &step * t;
                if interior(&next) && barrier(&next) <= here - 0.25 * t * decrement {
                    pi = next;
                    break;
                }
                t *= 0.5;
                if t < 1e-12 {
                    break;
                }
            }
            if t < 1e-12 {
                break;
            }
        }
        mu *= 0.1;
    }
    Ok(pi.as_slice().to_vec())
}

/// A body's mass, centre of mass and inertia about the centre of mass (the model file's form)
/// from its standard parameters (the inverse of
/// [`crate::codegen::inertial::standard_parameters`]); the centre of mass of no mass (below 1e-12 of
/// the largest parameter) is taken at the origin.
pub fn body_of(p: &[f64]) -> (f64, [f64; 3], [[f64; 3]; 3]) {
    let m = p[0];
    // A mass at rounding's level of the moments has no centre worth the name.
    let tiny = 1e-12 * p.iter().fold(0.0f64, |s, v| s.max(v.abs()));
    let c = if m > tiny { [p[1] / m, p[2] / m, p[3] / m] } else { [0.0; 3] };
    let io = [[p[4], p[5], p[7]], [p[5], p[6], p[8]], [p[7], p[8], p[9]]];
    let c2 = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
    let inertia = std::array::from_fn(|r| {
        std::array::from_fn(|s| io[r][s] - m * (if r == s { c2 } else { 0.0 } - c[r] * c[s]))
    });
    (m, c, inertia)
}
