//! Payload weighing, online: the regressor rows of a payload at the end effector and a
//! recursive least-squares estimator of its `(m, h = m c)` that a controller updates every tick.
//!
//! The payload is a point mass `m` at `c` in the end-effector frame's axes. It acts on the
//! mechanism only through the wrench the end effector exerts on it,
//!
//! `F = m (a_o − g) + α × h + ω × (ω × h)`, `M = h × (a_o − g) + I_o α + ω × (I_o ω)`,
//!
//! with `a_o` the frame origin's acceleration, `ω`, `α` its angular velocity and acceleration,
//! `g` gravity, all in its axes, and `I_o = m (|c|² E − c cᵀ)` (Newton–Euler of the point mass
//! about the origin). The actuator outputs are affine in the wrench, `a = a₀ + B w`, so each
//! actuator gives one equation `y = f − a₀ = xᵀ (m, h) + b_mᵀ (I_o α + ω × (I_o ω))`, linear in
//! `(m, h)` but for `I_o`, which is taken from the previous estimate. [`PayloadMotion::row`]
//! builds `x` and the target; `vdcgen identify --weigh` (batch least squares over a log) and
//! [`Weigher`] (recursive, per tick) both use it.
//!
//! ```
//! use vdcgen_runtime::weigh::{EndEffector, Weigher, WeigherOptions};
//! let mut w = Weigher::new(WeigherOptions::default()).unwrap();
//! // At rest, gravity −z in the end effector's axes; one actuator that carries the wrench's z
//! // force and its moment about y: a 50 kg load 0.2 m along x.
//! let identity = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
//! let ee = EndEffector { rotation: identity, gravity: [0.0, 0.0, -9.81], ..EndEffector::default() };
//! let b = [[0.0, 0.0, 1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0, 1.0, 0.0]];
//! let y = [50.0 * 9.81, -50.0 * 0.2 * 9.81];
//! for _ in 0..100 {
//!     w.update(&ee, &b, &y).unwrap();
//! }
//! let e = w.estimate();
//! // The weak prior at zero pulls by about 1e-6 of the values after so few updates.
//! assert!((e.mass - 50.0).abs() < 1e-3, "{e:?}");
//! assert!((e.com[0] - 0.2).abs() < 1e-5, "{e:?}");
//! // No row feels h along y or z: not determined.
//! assert!(e.com[1].is_nan() && e.com[2].is_nan());
//! ```

use crate::math::Math;
use core::fmt;

/// What went wrong in the weigher.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum WeighError {
    /// An option is outside its range.
    Option {
        /// The option's name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What was expected.
        expected: &'static str,
    },
    /// An input is NaN or infinite (the estimator's state is left as it was).
    NonFinite {
        /// Which input.
        what: &'static str,
        /// Its index.
        index: usize,
    },
    /// `b` and `y` have different lengths.
    Length {
        /// Rows of `b`.
        rows: usize,
        /// Entries of `y`.
        targets: usize,
    },
}

impl fmt::Display for WeighError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            WeighError::Option { name, value, expected } => {
                write!(f, "weigher option `{name}` = {value}: expected {expected}")
            }
            WeighError::NonFinite { what, index } => write!(f, "weigher input {what}[{index}] is not finite"),
            WeighError::Length { rows, targets } => write!(
                f,
                "weigher inputs: {rows} rows of the wrench map but {targets} actuator residuals (expected one per row)"
            ),
        }
    }
}

impl core::error::Error for WeighError {}

type V3 = [f64; 3];
type M3 = [[f64; 3]; 3];

fn cross(a: &V3, b: &V3) -> V3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

fn mat_vec(m: &M3, v: &V3) -> V3 {
    core::array::from_fn(|r| m[r][0] * v[0] + m[r][1] * v[1] + m[r][2] * v[2])
}

fn dot3(a: &V3, b: &V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The end effector's motion as a generated or generic evaluation gives it: the frame's
/// velocity `[v; ω]` and its time derivative in its own axes, its rotation (frame to world, by
/// rows) and gravity in world axes.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EndEffector {
    /// `[v; ω]` in the frame's axes.
    pub velocity: [f64; 6],
    /// The time derivative of `velocity`'s coordinates.
    pub acceleration: [f64; 6],
    /// Frame to world, by rows.
    pub rotation: M3,
    /// Gravity, world axes, m/s².
    pub gravity: V3,
}

impl EndEffector {
    /// `(a_o − g, ω, α)` in the frame's axes. The velocity coordinates are in the frame's own
    /// axes, so the origin's acceleration is their derivative plus `ω × v` (`Rᵀ a = v̇ + ω × v`).
    pub fn kinematics(&self) -> (V3, V3, V3) {
        let (v, dv) = (&self.velocity, &self.acceleration);
        let lin = [v[0], v[1], v[2]];
        let omega = [v[3], v[4], v[5]];
        let wv = cross(&omega, &lin);
        let r = &self.rotation;
        let g = &self.gravity;
        let rtg: V3 = core::array::from_fn(|k| r[0][k] * g[0] + r[1][k] * g[1] + r[2][k] * g[2]);
        let accel = core::array::from_fn(|k| dv[k] + wv[k] - rtg[k]);
        (accel, omega, [dv[3], dv[4], dv[5]])
    }
}

/// `I_o = m (|c|² E − c cᵀ) = (|h|² E − h hᵀ)/m`, the point mass's inertia about the end
/// effector's origin, of an estimate `(m, h)`; zero for `m ≤ 0` (no mass, no inertia).
pub fn point_inertia(estimate: &[f64; 4]) -> M3 {
    let m = estimate[0];
    // NaN counts as no mass too.
    if m.partial_cmp(&0.0) != Some(core::cmp::Ordering::Greater) {
        return [[0.0; 3]; 3];
    }
    let h = [estimate[1], estimate[2], estimate[3]];
    let hh = dot3(&h, &h);
    core::array::from_fn(|r| core::array::from_fn(|c| (if r == c { hh } else { 0.0 } - h[r] * h[c]) / m))
}

/// One sample's motion as the payload's regressor rows need it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PayloadMotion {
    accel: V3,
    /// `h ↦ α × h + ω × (ω × h)`, by rows.
    force_h: M3,
    /// `h ↦ h × (a_o − g)`, by rows.
    moment_h: M3,
    /// `I_o α + ω × (I_o ω)`.
    rotational: V3,
}

impl PayloadMotion {
    /// From `(a_o − g, ω, α)` ([`EndEffector::kinematics`]) and the current `I_o`.
    pub fn new(accel: V3, omega: V3, alpha: V3, io: &M3) -> Self {
        let skew = |v: &V3| [[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]];
        let (sa, sw) = (skew(&alpha), skew(&omega));
        let force_h = core::array::from_fn(|r| {
            core::array::from_fn(|c| sa[r][c] + (0..3).map(|k| sw[r][k] * sw[k][c]).sum::<f64>())
        });
        let moment_h = skew(&accel).map(|row| row.map(|x| -x));
        let iw = mat_vec(io, &omega);
        let ia = mat_vec(io, &alpha);
        let wiw = cross(&omega, &iw);
        PayloadMotion { accel, force_h, moment_h, rotational: core::array::from_fn(|k| ia[k] + wiw[k]) }
    }

    /// The regressor row of one actuator: `b` its row of the wrench-to-actuator map `B`
    /// (`[f; m]` columns), `y = f − a₀` the output the payload must explain. Returns `(x,
    /// target)` with `target = y − b_mᵀ (I_o α + ω × (I_o ω)) = xᵀ (m, h)`.
    pub fn row(&self, b: &[f64; 6], y: f64) -> ([f64; 4], f64) {
        let bf = [b[0], b[1], b[2]];
        let bm = [b[3], b[4], b[5]];
        // xh = force_hᵀ bf + moment_hᵀ bm.
        let xh: V3 = core::array::from_fn(|c| {
            (0..3).map(|r| self.force_h[r][c] * bf[r] + self.moment_h[r][c] * bm[r]).sum::<f64>()
        });
        ([dot3(&bf, &self.accel), xh[0], xh[1], xh[2]], y - dot3(&bm, &self.rotational))
    }
}

/// Options of [`Weigher`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WeigherOptions {
    /// The forgetting factor λ per update, in (0, 1]: the memory is `1/(1 − λ)` updates. The
    /// default, `1 − 1/10000`, is 10 s at 1 kHz: long enough that the published sensor noise
    /// averages out to a fraction of a percent of a 200 kg load, short enough that a new load
    /// is weighed within a few memory times.
    pub forgetting: f64,
    /// How many updates the residuals stay correlated over: the white-noise covariance is
    /// multiplied by it. Differentiated encoders and the model's errors along the motion make
    /// neighbouring residuals alike; the default, 250, is the batch weighing's 0.25 s at 1 kHz.
    pub correlation: f64,
    /// The prior's standard deviation of `m` and of each component of `h`, kg and kg·m, around
    /// zero: it keeps what no actuator feels (a planar machine's `h` across its plane) at zero
    /// instead of undefined, and weighs about nothing against a second of data.
    pub prior_sigma: f64,
    /// The prior's residual scale, N: the prior's weight is `(noise / prior_sigma)²` in the
    /// units of the rows.
    pub prior_noise: f64,
}

impl Default for WeigherOptions {
    fn default() -> Self {
        WeigherOptions { forgetting: 1.0 - 1e-4, correlation: 250.0, prior_sigma: 1e4, prior_noise: 1e3 }
    }
}

/// The weigher's estimate.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Estimate {
    /// Mass, kg.
    pub mass: f64,
    /// Its standard deviation, kg.
    pub mass_sigma: f64,
    /// Centre of mass in the end effector's axes, m; NaN for a component no update has felt
    /// (a planar machine's across its plane) or while the mass is not positive.
    pub com: [f64; 3],
    /// Their standard deviations, m (first order in the covariance).
    pub com_sigma: [f64; 3],
    /// `(m, h)`.
    pub parameters: [f64; 4],
    /// The residual standard deviation, N (N·m for drives), over the memory.
    pub residual_sigma: f64,
    /// Updates so far.
    pub updates: u64,
}

/// Recursive least squares of the payload's `(m, h)` with exponential forgetting, in
/// information form: `A ← λ A + Σ x xᵀ`, `b ← λ b + Σ x t` per update, the estimate the solution
/// of `(A + A₀) p = b` with the prior's `A₀`. It is the covariance-form RLS's estimate, written
/// so that a direction no row excites keeps the prior's weight instead of its covariance
/// growing by `1/λ` every tick without bound (covariance wind-up); and a 4 × 4 `L D Lᵀ` solve per
/// tick is as cheap as the covariance form's rank-one updates. The covariance is `s² (A + A₀)⁻¹
/// · correlation`, `s²` the forgotten mean square residual. Fixed size, no allocation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Weigher {
    options: WeigherOptions,
    info: [[f64; 4]; 4],
    rhs: [f64; 4],
    yy: f64,
    /// Forgotten count of rows.
    rows: f64,
    prior: f64,
    /// `(m, h)`, solved at every update.
    parameters: [f64; 4],
    updates: u64,
    /// Whether the estimate was determined enough for its `I_o` at the last check.
    determined: bool,
}

/// Every how many updates the weigher checks whether its estimate is determined enough to use
/// its `I_o` ([`Weigher::inertia`]): the check needs the covariance, a 4 × 4 inverse, which
/// would be most of an update's time if done every tick; 0.064 s at 1 kHz is far quicker than
/// the estimate settles.
const CHECK_EVERY: u64 = 64;

impl Weigher {
    /// A weigher that knows nothing yet.
    pub fn new(options: WeigherOptions) -> Result<Self, WeighError> {
        let check = |name, value: f64, ok: bool, expected| match ok {
            true => Ok(()),
            false => Err(WeighError::Option { name, value, expected }),
        };
        let o = options;
        check("forgetting", o.forgetting, o.forgetting > 0.0 && o.forgetting <= 1.0, "a factor in (0, 1]")?;
        check(
            "correlation",
            o.correlation,
            o.correlation >= 1.0 && o.correlation.is_finite(),
            "a count ≥ 1",
        )?;
        let positive = "a finite number > 0";
        check("prior_sigma", o.prior_sigma, o.prior_sigma > 0.0 && o.prior_sigma.is_finite(), positive)?;
        check("prior_noise", o.prior_noise, o.prior_noise > 0.0 && o.prior_noise.is_finite(), positive)?;
        let prior = (o.prior_noise / o.prior_sigma) * (o.prior_noise / o.prior_sigma);
        Ok(Weigher {
            options,
            info: [[0.0; 4]; 4],
            rhs: [0.0; 4],
            yy: 0.0,
            rows: 0.0,
            prior,
            parameters: [0.0; 4],
            updates: 0,
            determined: false,
        })
    }

    /// Starts over (a new load).
    pub fn reset(&mut self) {
        if let Ok(w) = Weigher::new(self.options) {
            *self = w;
        }
    }

    /// One tick: the end effector's motion, the wrench-to-actuator map `B` (one row per
    /// actuator, `[f; m]` columns) and per actuator `y = f − a₀`, the measured output less the
    /// model's at the same motion without the payload. A non-finite input is refused and
    /// leaves the weigher as it was. Returns `(m, h)`; [`Weigher::estimate`] gives them with
    /// their standard deviations.
    pub fn update(&mut self, ee: &EndEffector, b: &[[f64; 6]], y: &[f64]) -> Result<[f64; 4], WeighError> {
        if b.len() != y.len() {
            return Err(WeighError::Length { rows: b.len(), targets: y.len() });
        }
        let finite = |what, values: &[f64]| match values.iter().position(|x| !x.is_finite()) {
            Some(index) => Err(WeighError::NonFinite { what, index }),
            None => Ok(()),
        };
        finite("velocity", &ee.velocity)?;
        finite("acceleration", &ee.acceleration)?;
        finite("rotation", ee.rotation.as_flattened())?;
        finite("gravity", &ee.gravity)?;
        let (accel, omega, alpha) = ee.kinematics();
        self.update_motion(accel, omega, alpha, b, y)
    }

    /// [`Weigher::update`] from the end effector's `(a_o − g, ω, α)` in its axes
    /// ([`EndEffector::kinematics`]).
    pub fn update_motion(
        &mut self,
        accel: [f64; 3],
        omega: [f64; 3],
        alpha: [f64; 3],
        b: &[[f64; 6]],
        y: &[f64],
    ) -> Result<[f64; 4], WeighError> {
        if b.len() != y.len() {
            return Err(WeighError::Length { rows: b.len(), targets: y.len() });
        }
        for (what, v) in
            [("acceleration", &accel), ("angular velocity", &omega), ("angular acceleration", &alpha)]
        {
            if let Some(index) = v.iter().position(|x| !x.is_finite()) {
                return Err(WeighError::NonFinite { what, index });
            }
        }
        for (what, values) in [("b", b.as_flattened()), ("y", y)] {
            if let Some(index) = values.iter().position(|x| !x.is_finite()) {
                return Err(WeighError::NonFinite { what, index });
            }
        }
        let motion = PayloadMotion::new(accel, omega, alpha, &self.inertia());
        let l = self.options.forgetting;
        for row in self.info.iter_mut() {
            row.iter_mut().for_each(|x| *x *= l);
        }
        self.rhs.iter_mut().for_each(|x| *x *= l);
        self.yy *= l;
        self.rows *= l;
        for (row, &target) in b.iter().zip(y) {
            let (x, t) = motion.row(row, target);
            for r in 0..4 {
                for c in 0..=r {
                    self.info[r][c] += x[r] * x[c];
                }
                self.rhs[r] += x[r] * t;
            }
            self.yy += t * t;
            self.rows += 1.0;
        }
        self.updates += 1;
        self.parameters = self.solve();
        if self.updates.is_multiple_of(CHECK_EVERY) {
            let e = self.estimate();
            let com_known = e.com_sigma.iter().all(|s| s.is_nan() || *s < 0.05);
            self.determined = e.mass > 0.0 && e.mass_sigma < 0.05 * e.mass && com_known;
        }
        Ok(self.parameters)
    }

    /// `I_o` of the current estimate once it is determined (mass within 5 % and the centre of
    /// mass within 5 cm, 1σ), zero before: the rows' targets carry `I_o`, so the `I_o` of a
    /// wild early estimate (a still crane determines `h` along gravity poorly) would feed back
    /// into the estimate and diverge (measured: within 0.3 s on the 200 kg Cartesian log).
    fn inertia(&self) -> [[f64; 3]; 3] {
        if self.determined {
            point_inertia(&self.parameters)
        } else {
            [[0.0; 3]; 3]
        }
    }

    /// `A + A₀ = L D Lᵀ` (the lower triangle of `info` is kept): `L` unit lower triangular and
    /// `1/D`. No square root, unlike Cholesky's (libm's is a software one in `no_std` builds):
    /// an update took 396 ns with Cholesky, 254 ns with this (criterion, 2026-12-25, the same
    /// loaded 2-core VM, one `cylinder_forces` 267 and 264 ns beside them).
    fn factor(&self) -> ([[f64; 4]; 4], [f64; 4]) {
        let mut l = [[0.0f64; 4]; 4];
        let mut d = [0.0f64; 4];
        let mut inv_d = [0.0f64; 4];
        for r in 0..4 {
            for c in 0..r {
                let mut s = self.info[r][c];
                for k in 0..c {
                    s -= l[r][k] * l[c][k] * d[k];
                }
                l[r][c] = s * inv_d[c];
            }
            let mut s = self.info[r][r] + self.prior;
            for k in 0..r {
                s -= l[r][k] * l[r][k] * d[k];
            }
            // The prior keeps every pivot positive but for rounding in a nearly dependent row.
            d[r] = s.max(f64::MIN_POSITIVE);
            inv_d[r] = 1.0 / d[r];
            l[r][r] = 1.0;
        }
        (l, inv_d)
    }

    /// `(A + A₀)⁻¹ b` by forward and back substitution.
    fn solve(&self) -> [f64; 4] {
        let (l, inv_d) = self.factor();
        let mut z = [0.0f64; 4];
        for r in 0..4 {
            let s: f64 = (0..r).map(|k| l[r][k] * z[k]).sum();
            z[r] = self.rhs[r] - s;
        }
        let mut p = [0.0f64; 4];
        for r in (0..4).rev() {
            let s: f64 = (r + 1..4).map(|k| l[k][r] * p[k]).sum();
            p[r] = z[r] * inv_d[r] - s;
        }
        p
    }

    /// The estimate after the last update with its standard deviations (a 4 × 4 inverse: call
    /// it when the numbers are wanted, not necessarily every tick).
    pub fn estimate(&self) -> Estimate {
        let (l, inv_d) = self.factor();
        // L⁻¹ (unit lower triangular), then (A + A₀)⁻¹ = L⁻ᵀ D⁻¹ L⁻¹.
        let mut li = [[0.0f64; 4]; 4];
        for r in 0..4 {
            li[r][r] = 1.0;
            // Row r of L⁻¹ from the rows above it (index loops: two rows of one array).
            #[allow(clippy::needless_range_loop)]
            for c in 0..r {
                li[r][c] = -(c..r).map(|k| l[r][k] * li[k][c]).sum::<f64>();
            }
        }
        let inv: [[f64; 4]; 4] = core::array::from_fn(|r| {
            core::array::from_fn(|c| (r.max(c)..4).map(|k| li[k][r] * li[k][c] * inv_d[k]).sum())
        });
        let p = self.parameters;
        // Residual sum of squares of the data (the prior's term left out): yᵀy − 2 pᵀb + pᵀ A p.
        let mut pap = 0.0;
        for r in 0..4 {
            for c in 0..4 {
                pap += p[r] * self.info[r.max(c)][r.min(c)] * p[c];
            }
        }
        let rss = (self.yy - 2.0 * (0..4).map(|k| p[k] * self.rhs[k]).sum::<f64>() + pap).max(0.0);
        let dof = self.rows - 4.0;
        let s2 = if dof > 0.0 { rss / dof } else { f64::NAN };
        let scale = s2 * self.options.correlation;
        let mut e = Estimate { updates: self.updates, parameters: p, ..Estimate::default() };
        e.mass = p[0];
        e.mass_sigma = Math::sqrt((scale * inv[0][0]).max(0.0));
        e.residual_sigma = Math::sqrt(s2);
        let largest = (0..4).map(|k| self.info[k][k]).fold(0.0, f64::max);
        for k in 0..3 {
            // A component no row has excited (its information a rounding's share of the
            // largest) is not determined by the data: the prior's zero, reported as NaN.
            let felt = self.info[k + 1][k + 1] > 1e-12 * largest;
            let c = p[k + 1] / p[0];
            let var = inv[k + 1][k + 1] - 2.0 * c * inv[0][k + 1] + c * c * inv[0][0];
            (e.com[k], e.com_sigma[k]) = if felt && p[0] > 0.0 {
                (c, Math::sqrt((scale * var).max(0.0)) / p[0])
            } else {
                (f64::NAN, f64::NAN)
            };
        }
        e
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A load at rest under gravity along a tilted axis, felt by four actuators each with an
    /// arbitrary row of `B`: the exact targets give the load back, and a target off by 1 %
    /// gives another mass (negative control).
    #[test]
    fn exact_rows_give_the_load_back() {
        let (m, c) = (120.0, [0.3, -0.1, 0.05]);
        let h = c.map(|x| x * m);
        let ee = EndEffector {
            velocity: [0.1, 0.0, 0.2, 0.3, -0.2, 0.5],
            acceleration: [0.5, 1.0, -0.3, 0.7, 0.1, -0.4],
            rotation: [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]],
            gravity: [0.0, 0.0, -9.81],
        };
        let (a, w, al) = ee.kinematics();
        // The wrench of the load by Newton–Euler written out here, not through the rows.
        let io = point_inertia(&[m, h[0], h[1], h[2]]);
        let f: V3 = core::array::from_fn(|k| m * a[k] + cross(&al, &h)[k] + cross(&w, &cross(&w, &h))[k]);
        let mo: V3 = core::array::from_fn(|k| {
            cross(&h, &a)[k] + mat_vec(&io, &al)[k] + cross(&w, &mat_vec(&io, &w))[k]
        });
        let b = [
            [1.0, 0.2, -0.3, 0.5, 0.1, 0.0],
            [0.0, 1.5, 0.1, -0.2, 0.8, 0.3],
            [0.4, -0.1, 2.0, 0.0, -0.5, 1.1],
            [0.3, 0.3, 0.3, 1.0, 1.0, -1.0],
        ];
        let y: [f64; 4] = b.map(|r| (0..3).map(|k| r[k] * f[k] + r[k + 3] * mo[k]).sum());
        // The first updates' targets carry I_o of a poor estimate: a short memory forgets them;
        // ten updates of memory weigh little against the default prior, so a weaker one.
        let short = WeigherOptions { forgetting: 0.9, prior_sigma: 1e8, ..WeigherOptions::default() };
        let mut wg = Weigher::new(short).unwrap();
        for _ in 0..400 {
            wg.update(&ee, &b, &y).unwrap();
        }
        let e = wg.estimate();
        assert!((e.mass - m).abs() < 1e-6 * m, "{e:?}");
        for (k, ck) in c.iter().enumerate() {
            assert!((e.com[k] - ck).abs() < 1e-6, "{e:?}");
        }
        let mut off = Weigher::new(short).unwrap();
        let y_off = y.map(|v| v * 1.01);
        for _ in 0..400 {
            off.update(&ee, &b, &y_off).unwrap();
        }
        assert!((off.estimate().mass - m).abs() > 1e-3 * m, "negative control: {:?}", off.estimate());
    }

    #[test]
    fn bad_input_is_refused_and_leaves_the_state() {
        let mut w = Weigher::new(WeigherOptions::default()).unwrap();
        let ee = EndEffector { gravity: [0.0, 0.0, -9.81], ..EndEffector::default() };
        let before = w;
        let e = w.update(&ee, &[[0.0, 0.0, 1.0, 0.0, 0.0, 0.0]], &[f64::NAN]).unwrap_err();
        assert_eq!(e, WeighError::NonFinite { what: "y", index: 0 });
        assert_eq!(w.update(&ee, &[[0.0; 6]], &[]).unwrap_err(), WeighError::Length { rows: 1, targets: 0 });
        assert!(before == w);
        let o = WeigherOptions { forgetting: 1.5, ..WeigherOptions::default() };
        assert!(Weigher::new(o).unwrap_err().to_string().contains("forgetting"));
    }
}
