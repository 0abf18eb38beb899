//! Full identification (`vdcgen identify --full`): the identifiable combinations of every
//! body's inertial parameters and each cylinder's Coulomb and viscous friction, from a log.
//!
//! The actuator outputs are linear in the bodies' standard parameters `π` (10 per body: `m`,
//! `m c`, the inertia about the body frame's origin; [`Engine::evaluate_regressor`]):
//! `a = Y(θ, θ̇, θ̈) π`. A closed chain does not feel every column of `Y` separately: the fixed
//! base's parameters not at all, a planar crane's out-of-plane moments not at all, and a link's
//! mass only together with its neighbours' first moments. The **base parameters** are the
//! combinations that the outputs do feel: `β = π_I + K π_D`, with `I` the independent columns
//! and `W_D = W_I K` the others. They are found once per model, on seeded random states over
//! the whole workspace (a structural property, not one of the log: a log that does not move
//! some joint shows up in the condition number instead), by Gram–Schmidt over the
//! unit-normalized columns in model order, so each combination is led by the first column of
//! its group in the model file.
//!
//! A cylinder's piston force `p_A A_A − p_B A_B` is its force on the mechanism plus its
//! friction (vdc-control.md §3.4), linear in `θ_f = [F_C+, F_C−, k0, b+, b−, F_S+, F_S−]` with
//! the model's bristle, standstill and softening constants and the states `z`, `w` integrated
//! along the logged stroke rates as the plant does; the Coulomb (`F_C±`) and viscous (`b±`)
//! terms are identified, the bristle stiffness and static terms taken from the model file.
//! Each sample's rows are then `y = [Y_I, R_f] (β, θ_f)` in one linear least squares, solved
//! with unit-normalized columns; the standard deviations are the weighing's Newey–West sandwich
//! ([`super::WeighOptions::correlation_time`]).

use super::{ForceSource, IdentifyError, Log};
use crate::codegen::hydraulics::{dot, friction_regressor, friction_update, FrictionConstants};
use crate::codegen::inertial::{STANDARD_PARAMETERS, STANDARD_PARAMETER_NAMES};
use crate::codegen::model::Model;
use crate::engine::Engine;
use crate::sampling::{self, Spread};
use nalgebra::{DMatrix, DVector};

/// The friction parameters identified per cylinder: indices into `θ_f` (F_C+, F_C−, b+, b−).
pub(super) const IDENTIFIED_FRICTION: [usize; 4] = [0, 1, 3, 4];

/// A column of the structural regressor counts as dependent on the ones before it when less
/// than this share of its unit norm is left after projecting them out. Measured on the IHA
/// crane: the dependent columns keep at most 3e-15, the independent ones at least 1.8e-3.
const DEPENDENT: f64 = 1e-9;

/// A dependency coefficient below this (relative to the columns' norms) is rounding, not a
/// regrouping: it is dropped from the printed and applied combination.
const NEGLIGIBLE: f64 = 1e-9;

/// The base parameters of a model: which standard parameters are independent and how the
/// others regroup into them.
#[derive(Debug, Clone, PartialEq)]
pub struct BaseParameters {
    /// Per base parameter, the standard parameter (column of `π`) that leads it.
    pub leading: Vec<usize>,
    /// Per base parameter, `(column, coefficient)` of the standard parameters regrouped into
    /// it, leading one first with coefficient 1: `β_j = Σ coefficient · π_column`.
    pub terms: Vec<Vec<(usize, f64)>>,
    /// Names of the standard parameters, `<body>.<m|m_cx|…|Izz>`, model order.
    pub standard_names: Vec<String>,
}

impl BaseParameters {
    /// Finds the base parameters of `model` with `engine` (of `model`), from random states
    /// over its workspace seeded with `seed`.
    pub fn of(model: &Model, engine: &mut dyn Engine, seed: u64) -> Result<Self, IdentifyError> {
        let p = STANDARD_PARAMETERS * model.bodies.len();
        let actuators = model.cylinders.len() + model.drives.len();
        // Three rows per column: random states make every structural dependency exact and
        // leave the independent columns well apart (see DEPENDENT).
        let count = (3 * p).div_ceil(actuators.max(1)).max(8);
        let spread = Spread { wrench: 0.0, ..Spread::default() };
        let states = sampling::states(model, count, seed, spread);
        let mut w = DMatrix::<f64>::zeros(count * actuators, p);
        for (s, (th, td, tdd, _)) in states.iter().enumerate() {
            engine
                .evaluate_regressor(th, td, tdd, &[0.0; 6])
                .map_err(|source| IdentifyError::State { time: f64::NAN, source })?;
            for (r, row) in engine.regressor().chunks(p).enumerate() {
                for (c, v) in row.iter().enumerate() {
                    w[(s * actuators + r, c)] = *v;
                }
            }
        }
        let norms: Vec<f64> = (0..p).map(|c| w.column(c).norm()).collect();
        let largest = norms.iter().copied().fold(0.0, f64::max);
        // Gram–Schmidt (twice, for orthogonality to rounding) over the unit columns in model
        // order: a column is independent when enough of it is left.
        let mut basis: Vec<DVector<f64>> = Vec::new();
        let (mut leading, mut dependent) = (Vec::new(), Vec::new());
        for (c, &norm) in norms.iter().enumerate() {
            if norm <= 1e-12 * largest {
                continue; // a parameter no actuator feels at all (the fixed base's, …)
            }
            let mut v = w.column(c) / norm;
            for _ in 0..2 {
                for q in &basis {
                    let d = q.dot(&v);
                    v.axpy(-d, q, 1.0);
                }
            }
            let left = v.norm();
            if left > DEPENDENT {
                basis.push(v / left);
                leading.push(c);
            } else {
                dependent.push(c);
            }
        }
        // W_D = W_I K, by least squares on the independent columns (full column rank).
        let wi = DMatrix::from_fn(w.nrows(), leading.len(), |r, k| w[(r, leading[k])]);
        let wd = DMatrix::from_fn(w.nrows(), dependent.len(), |r, k| w[(r, dependent[k])]);
        let k = wi
            .svd(true, true)
            .solve(&wd, 0.0)
            .map_err(|_| IdentifyError::Undetermined { condition: f64::INFINITY })?;
        let mut terms: Vec<Vec<(usize, f64)>> = leading.iter().map(|&c| vec![(c, 1.0)]).collect();
        for (d, &col) in dependent.iter().enumerate() {
            for (j, &lead) in leading.iter().enumerate() {
                let coefficient = k[(j, d)];
                if coefficient.abs() * norms[lead] > NEGLIGIBLE * norms[col] {
                    terms[j].push((col, coefficient));
                }
            }
        }
        let standard_names = model
            .bodies
            .iter()
            .flat_map(|b| STANDARD_PARAMETER_NAMES.iter().map(move |n| format!("{}.{n}", b.name)))
            .collect();
        Ok(BaseParameters { leading, terms, standard_names })
    }

    /// How many base parameters there are.
    pub fn len(&self) -> usize {
        self.leading.len()
    }

    /// Whether there are none (a model whose actuators feel no body).
    pub fn is_empty(&self) -> bool {
        self.leading.is_empty()
    }

    /// The base parameters' values of the standard parameters `pi` (10 per body).
    pub fn values(&self, pi: &[f64]) -> Vec<f64> {
        self.terms.iter().map(|t| t.iter().map(|&(c, k)| k * pi[c]).sum()).collect()
    }

    /// Each base parameter readably: `lift_rod.m_cx + 1.35·lift_link_2.m − 0.2·tilt_rod.m`.
    pub fn names(&self) -> Vec<String> {
        self.terms
            .iter()
            .map(|t| {
                let mut s = self.standard_names[t[0].0].clone();
                for &(c, k) in &t[1..] {
                    let sign = if k < 0.0 { '−' } else { '+' };
                    let name = &self.standard_names[c];
                    if (k.abs() - 1.0).abs() < 1e-12 {
                        s.push_str(&format!(" {sign} {name}"));
                    } else {
                        s.push_str(&format!(" {sign} {}·{name}", significant(k.abs())));
                    }
                }
                s
            })
            .collect()
    }
}

/// `x` to six significant digits, without trailing zeros.
fn significant(x: f64) -> String {
    let digits = (5 - x.abs().log10().floor() as i32).clamp(0, 15) as usize;
    let s = format!("{x:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// Options of [`identify`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FullOptions {
    /// How long the residuals stay correlated, s (the Newey–West lag of the sandwich).
    pub correlation_time: f64,
    /// Seed of the random states that find the base parameters.
    pub seed: u64,
    /// The largest condition number (unit columns) kept: directions of the log's least
    /// squares less excited than `1/max_condition²` of the best excited are left at the model
    /// file's values (a truncated eigen-decomposition).
    pub max_condition: f64,
}

impl Default for FullOptions {
    fn default() -> Self {
        FullOptions { correlation_time: 0.25, seed: 20261225, max_condition: 1e3 }
    }
}

/// One cylinder's identified friction.
#[derive(Debug, Clone, PartialEq)]
pub struct FrictionEstimate {
    /// Index of the cylinder in the model.
    pub cylinder: usize,
    /// Coulomb force extending and retracting, `F_C+`, `F_C−`, N.
    pub coulomb: [f64; 2],
    /// Their standard deviations, N.
    pub coulomb_sigma: [f64; 2],
    /// Viscous coefficients extending and retracting, `b+`, `b−` (the model file's
    /// `viscous`: the force is `b φ_v ẋ`), N·s/m.
    pub viscous: [f64; 2],
    /// Their standard deviations.
    pub viscous_sigma: [f64; 2],
}

/// A full identification's result.
#[derive(Debug, Clone, PartialEq)]
pub struct Identified {
    /// A physically consistent set of every body's ten standard parameters (model order)
    /// whose base parameters fit the log as the identified ones do, nearest the model file's
    /// along what the log does not tell ([`super::consistent`]).
    pub standard: Vec<f64>,
    /// The base parameters (their combinations of the standard parameters).
    pub base: BaseParameters,
    /// Their identified values (SI: kg, kg·m, kg·m²).
    pub values: Vec<f64>,
    /// Their standard deviations; NaN for one the log does not determine (it has a share in
    /// a direction the log does not excite, along which the model file's values are kept).
    pub sigmas: Vec<f64>,
    /// The friction of each cylinder whose force comes from its pressures and that has
    /// friction data in the model.
    pub friction: Vec<FrictionEstimate>,
    /// Condition number of the least squares with unit-norm columns (independent of units).
    pub condition_number: f64,
    /// RMS of the residual actuator outputs, N (N·m for drives), over every sample and
    /// actuator.
    pub residual_rms: f64,
    /// Samples used.
    pub samples: usize,
}

/// Which cylinders' friction is identified: those whose force is the piston force and that
/// have the model's friction constants.
fn identified_cylinders(model: &Model, log: &Log) -> Vec<usize> {
    (0..model.cylinders.len())
        .filter(|&j| log.sources[j] == ForceSource::Pressures && model.cylinders[j].friction.is_some())
        .collect()
}

/// Calls `f(sample, actuator, x, y)` for each actuator row of each sample of `log`: `y = x · (β, θ_f of
/// the identified cylinders)`, with the model's other friction terms already taken from `y`.
fn for_each_row(
    model: &Model,
    engine: &mut dyn Engine,
    log: &Log,
    base: &BaseParameters,
    mut f: impl FnMut(usize, usize, &[f64], f64),
) -> Result<(), IdentifyError> {
    let m = &log.motion;
    let p = STANDARD_PARAMETERS * model.bodies.len();
    let cylinders = identified_cylinders(model, log);
    let friction: Vec<(FrictionConstants<f64>, [f64; 7])> = cylinders
        .iter()
        .filter_map(|&j| model.cylinders[j].friction.map(|f| (FrictionConstants::of(&f), f.parameters)))
        .collect();
    let (nb, nf) = (base.len(), IDENTIFIED_FRICTION.len());
    let mut x = vec![0.0; nb + nf * cylinders.len()];
    let mut states = vec![[0.0f64; 2]; cylinders.len()];
    for i in 0..m.time.len() {
        let (th, td, tdd) = (&m.theta[i], &m.theta_dot[i], &m.theta_ddot[i]);
        let at = |source| IdentifyError::State { time: m.time[i], source };
        engine.evaluate(th, td, tdd, &[0.0; 6]).map_err(at)?;
        let rates = engine.stroke_rates().to_vec();
        engine.evaluate_regressor(th, td, tdd, &[0.0; 6]).map_err(at)?;
        let wrench_part = engine.regressor_wrench_part();
        for (r, row) in engine.regressor().chunks(p).enumerate() {
            x.iter_mut().for_each(|v| *v = 0.0);
            for (j, t) in base.leading.iter().enumerate() {
                x[j] = row[*t];
            }
            let mut y = log.actuators[i][r] - wrench_part[r];
            if let Some(k) = cylinders.iter().position(|&j| j == r) {
                let (constants, theta_f) = &friction[k];
                let [z, w] = states[k];
                let phi = friction_regressor(constants, rates[r], z, w, log.actuators[i][r]);
                // The known terms (bristle stiffness, static) leave the target; the Coulomb and
                // viscous columns join the unknowns.
                let mut known = *theta_f;
                for (q, &c) in IDENTIFIED_FRICTION.iter().enumerate() {
                    known[c] = 0.0;
                    x[nb + nf * k + q] = phi[c];
                }
                y -= dot(&phi, &known);
                let dt = m.time.get(i + 1).map_or(0.0, |t| t - m.time[i]);
                states[k] = friction_update(constants, rates[r], z, w, dt);
            }
            f(i, r, &x, y);
        }
    }
    Ok(())
}

/// Identifies the base parameters and the cylinders' friction of `model` from `log`, with
/// `engine` (of `model`).
pub fn identify(
    model: &Model,
    engine: &mut dyn Engine,
    log: &Log,
    options: FullOptions,
) -> Result<Identified, IdentifyError> {
    let base = BaseParameters::of(model, engine, options.seed)?;
    let cylinders = identified_cylinders(model, log);
    let q = base.len() + IDENTIFIED_FRICTION.len() * cylinders.len();
    // Only the normal equations are accumulated (30 s at 1 kHz has 90 000 rows); a second pass
    // over the log gives the residuals' scores for the covariance.
    let mut a = DMatrix::<f64>::zeros(q, q);
    let mut b = DVector::<f64>::zeros(q);
    let (mut yy, mut rows) = (0.0, 0usize);
    for_each_row(model, engine, log, &base, |_, _, x, y| {
        let x = DVector::from_column_slice(x);
        a.ger(1.0, &x, &x, 1.0);
        b.axpy(y, &x, 1.0);
        yy += y * y;
        rows += 1;
    })?;
    let d = unit_scaling(&a, base.len());
    let scaled = DMatrix::from_fn(q, q, |r, c| a[(r, c)] * d[r] * d[c]);
    // The prior: the model file's values, kept along the directions the log does not excite.
    let prior = DVector::from_iterator(
        q,
        base.values(engine.regressor_parameters()).into_iter().chain(cylinders.iter().flat_map(|&j| {
            let f = model.cylinders[j].friction.map_or([0.0; 7], |f| f.parameters);
            IDENTIFIED_FRICTION.map(|c| f[c])
        })),
    );
    let eig = scaled.clone().symmetric_eigen();
    let largest = eig.eigenvalues.max();
    if largest.is_nan() || largest <= 0.0 {
        return Err(IdentifyError::Unexcited { condition: f64::INFINITY, parameter: "anything".into() });
    }
    // In unit columns z = D⁻¹ θ: z = z₀ + Σ v vᵀ (D b − Â z₀)/λ over the excited directions.
    let z0 = DVector::from_fn(q, |k, _| if d[k] > 0.0 { prior[k] / d[k] } else { 0.0 });
    let residual = d.component_mul(&b) - &scaled * &z0;
    let (mut z, mut pinv) = (z0, DMatrix::<f64>::zeros(q, q));
    let mut dropped = vec![0.0f64; q];
    let mut smallest = f64::INFINITY;
    for (k, &l) in eig.eigenvalues.iter().enumerate() {
        let v = eig.eigenvectors.column(k);
        if l * options.max_condition * options.max_condition > largest {
            z.axpy(v.dot(&residual) / l, &v, 1.0);
            pinv.ger(1.0 / l, &v, &v, 1.0);
            smallest = smallest.min(l);
        } else {
            dropped.iter_mut().zip(v.iter()).for_each(|(s, x)| *s += x * x);
        }
    }
    let condition = (largest / smallest).sqrt();
    // A parameter counts as determined while less than 1 % of it (of its unit vector's square)
    // lies in the directions left at the model file's values.
    let determined: Vec<bool> = (0..q).map(|k| d[k] > 0.0 && dropped[k] < 1e-2).collect();
    let estimate = DVector::from_fn(q, |k, _| if d[k] > 0.0 { d[k] * z[k] } else { prior[k] });
    let inv = DMatrix::from_fn(q, q, |r, c| pinv[(r, c)] * d[r] * d[c]);
    let rss = (yy - 2.0 * estimate.dot(&b) + estimate.dot(&(&a * &estimate))).max(0.0);
    // Newey–West over the samples' scores g_t = Σ_rows x r (see the weighing).
    let samples = log.motion.time.len();
    let mut scores = vec![0.0; samples * q];
    for_each_row(model, engine, log, &base, |i, _, x, y| {
        let r = y - x.iter().zip(estimate.iter()).map(|(a, b)| a * b).sum::<f64>();
        scores[i * q..(i + 1) * q].iter_mut().zip(x).for_each(|(g, x)| *g += x * r);
    })?;
    let t = &log.motion.time;
    let dt = if samples > 1 { (t[samples - 1] - t[0]) / (samples - 1) as f64 } else { 1.0 };
    let lags = ((options.correlation_time / dt).round() as usize).min(samples.saturating_sub(1));
    let meat = super::covariance::newey_west(&scores, q, lags);
    let cov = &inv * meat * &inv;
    let sigma = |k: usize| if determined[k] { cov[(k, k)].max(0.0).sqrt() } else { f64::NAN };
    let nb = base.len();
    let friction = cylinders
        .iter()
        .enumerate()
        .map(|(k, &cylinder)| {
            let at = |q: usize| nb + IDENTIFIED_FRICTION.len() * k + q;
            FrictionEstimate {
                cylinder,
                coulomb: [estimate[at(0)], estimate[at(1)]],
                coulomb_sigma: [sigma(at(0)), sigma(at(1))],
                viscous: [estimate[at(2)], estimate[at(3)]],
                viscous_sigma: [sigma(at(2)), sigma(at(3))],
            }
        })
        .collect();
    // The base parameters' information: the inverse of their covariance (the sandwich, over
    // the directions the log determines; friction held at its estimate).
    // A noise-free log's covariance vanishes: each σ is taken at least 1e-6 of the largest
    // base parameter, so that the fit is honoured to that and the problem stays well posed.
    let information = {
        let e = cov.view((0, 0), (nb, nb)).into_owned().symmetric_eigen();
        let largest = e.eigenvalues.amax();
        let floor = (1e-6 * estimate.rows(0, nb).amax()).powi(2);
        let mut info = DMatrix::<f64>::zeros(nb, nb);
        for (k, &l) in e.eigenvalues.iter().enumerate() {
            if l > 1e-12 * largest || largest == 0.0 {
                let v = e.eigenvectors.column(k);
                info.ger(1.0 / l.max(floor), &v, &v, 1.0);
            }
        }
        info
    };
    let standard = consistent_set(model, engine, &base, &information, &estimate.rows(0, nb).into_owned())?;
    Ok(Identified {
        standard,
        values: estimate.iter().take(nb).copied().collect(),
        sigmas: (0..nb).map(sigma).collect(),
        base,
        friction,
        condition_number: condition,
        residual_rms: (rss / rows.max(1) as f64).sqrt(),
        samples,
    })
}

/// The scaling `D` that gives the normal matrix `a` (base parameters first, then per
/// cylinder its four friction columns) unit columns, `D a D`, but each friction pair (Coulomb
/// ±, viscous ±) scaled by the larger of its two columns: a direction the log hardly moves the
/// cylinder in must show as weakly excited, not be blown up to a unit column. A column that is
/// all zero gets 0.
pub(super) fn unit_scaling(a: &DMatrix<f64>, base: usize) -> DVector<f64> {
    let q = a.nrows();
    let mut d = DVector::from_iterator(q, (0..q).map(|k| a[(k, k)].max(0.0).sqrt()));
    for pair in (base..q).step_by(2) {
        let larger = d[pair].max(d[pair + 1]);
        (d[pair], d[pair + 1]) = (larger, larger);
    }
    d.map(|n| if n > 0.0 { 1.0 / n } else { 0.0 })
}

/// The condition number of the normal matrix `a` in [`unit_scaling`]'s columns:
/// `√(λ_max/λ_min)`, infinite where a direction is not excited at all.
pub(super) fn scaled_condition(a: &DMatrix<f64>, base: usize) -> f64 {
    let d = unit_scaling(a, base);
    let scaled = DMatrix::from_fn(a.nrows(), a.ncols(), |r, c| a[(r, c)] * d[r] * d[c]);
    let e = scaled.symmetric_eigenvalues();
    let (largest, smallest) = (e.max(), e.min());
    if smallest > 0.0 {
        (largest / smallest).sqrt()
    } else {
        f64::INFINITY
    }
}

/// The prior's standard deviation of every standard parameter, in its body's mass (kg; kg·m
/// and kg·m² as for a body of 1 m): weak, since an unknown load changes the bodies' share of
/// the base parameters by their own size. Measured on the 200 kg crane's noisy Cartesian log:
/// the consistent set predicts the joint demo to 3.6 % with 1, 2.4 % with 3, 1.46 % with 10
/// (the least squares' own 1.50 %), and 5.9 % with 100, where the data's weak directions are
/// left to their noise.
const PRIOR_SPREAD: f64 = 10.0;

/// [`super::consistent::consistent`] for an identification: `K` from the base parameters'
/// terms, `H` the inverse of their covariance, and the model file's parameters as a prior with
/// a standard deviation of [`PRIOR_SPREAD`].
fn consistent_set(
    model: &Model,
    engine: &mut dyn Engine,
    base: &BaseParameters,
    information: &DMatrix<f64>,
    estimate: &DVector<f64>,
) -> Result<Vec<f64>, IdentifyError> {
    let p = STANDARD_PARAMETERS * model.bodies.len();
    let mut k = DMatrix::<f64>::zeros(base.len(), p);
    for (j, terms) in base.terms.iter().enumerate() {
        for &(c, coefficient) in terms {
            k[(j, c)] = coefficient;
        }
    }
    let prior = DVector::from_column_slice(engine.regressor_parameters());
    // In kg, kg·m and kg·m², a body's mass times 1 m or 1 m² is numerically its mass.
    let weights = DVector::from_fn(p, |i, _| {
        let sigma = PRIOR_SPREAD * model.bodies[i / STANDARD_PARAMETERS].mass.max(1.0);
        1.0 / (sigma * sigma)
    });
    super::consistent::consistent(&k, information, estimate, &prior, &weights)
}

/// How well an identification predicts a log.
#[derive(Debug, Clone, PartialEq)]
pub struct Prediction {
    /// Per actuator, the RMS of the predicted minus the logged output, N (N·m).
    pub error_rms: Vec<f64>,
    /// Per actuator, the RMS of the logged output.
    pub output_rms: Vec<f64>,
}

impl Prediction {
    /// The error's RMS over every actuator relative to the outputs' RMS.
    pub fn relative(&self) -> f64 {
        let e: f64 = self.error_rms.iter().map(|e| e * e).sum();
        let o: f64 = self.output_rms.iter().map(|o| o * o).sum();
        (e / o).sqrt()
    }
}

/// Predicts the actuator outputs of `log` (piston forces from the pressures, as identified)
/// with `identified` and compares them with the logged ones.
pub fn predict(
    model: &Model,
    engine: &mut dyn Engine,
    log: &Log,
    identified: &Identified,
) -> Result<Prediction, IdentifyError> {
    let actuators = model.cylinders.len() + model.drives.len();
    let cylinders = identified_cylinders(model, log);
    let known: Vec<usize> = identified.friction.iter().map(|f| f.cylinder).collect();
    if known != cylinders {
        return Err(IdentifyError::Columns {
            file: "the validation log".into(),
            message: "its cylinders' forces are not read as the identification's log's were (pressures \
                      for the same cylinders)"
                .into(),
        });
    }
    let theta: Vec<f64> = identified
        .values
        .iter()
        .copied()
        .chain(
            identified.friction.iter().flat_map(|f| [f.coulomb[0], f.coulomb[1], f.viscous[0], f.viscous[1]]),
        )
        .collect();
    let (mut e2, mut o2, mut n) = (vec![0.0; actuators], vec![0.0; actuators], vec![0usize; actuators]);
    for_each_row(model, engine, log, &identified.base, |i, r, x, y| {
        let predicted: f64 = x.iter().zip(&theta).map(|(a, b)| a * b).sum();
        // y is the output less the model's known friction terms; the same on both sides.
        e2[r] += (predicted - y).powi(2);
        o2[r] += log.actuators[i][r].powi(2);
        n[r] += 1;
    })?;
    let rms = |s: &[f64]| s.iter().zip(&n).map(|(s, &n)| (s / n.max(1) as f64).sqrt()).collect();
    Ok(Prediction { error_rms: rms(&e2), output_rms: rms(&o2) })
}
