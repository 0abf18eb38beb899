//! Partial derivatives of the actuator outputs, the mass matrix and bias in the independent
//! coordinates, and forward dynamics — all from the one recursion run on [`Dual`] numbers.
//!
//! The actuator outputs `a` (cylinder forces in model order, then drive torques) are functions
//! of the state, `a = a(θ, θ̇, θ̈, wrench)`. Seeding the tangent of one input of [`super::solve`]
//! on `Dual<S>` gives one column of `∂a/∂θ`, `∂a/∂θ̇` or `∂a/∂θ̈`, exactly. In the same passes
//! the strokes and drive angles carry their own derivatives, which give the actuator Jacobian
//! `J = ∂(strokes, drive angles)/∂θ`: with a unit `θ̈_j` (and nothing else seeded) the tangent
//! of a stroke acceleration `ẍ = J θ̈ + J̇ θ̇` is `J[:, j]`.
//!
//! By virtual power the actuators' generalized forces are `Q = Jᵀ a`, and the equations of
//! motion in the independent coordinates read `Q = M(θ) θ̈ + h(θ, θ̇, wrench)`. Forces are
//! affine in `θ̈` (`a = A θ̈ + a₀` with `A = ∂a/∂θ̈`), so `M = Jᵀ A` and `h = Jᵀ a₀`; forward
//! dynamics solves `M θ̈ = Jᵀ (a − a₀)` by an unrolled Cholesky factorization.
//!
//! Every function is generic over the scalar: with `f64` it serves the generic evaluator, with
//! the symbolic scalar the generated code (the sums start from zero and add in a fixed order, so
//! the two engines compute the same bits).

use super::{solve, Input, Mechanism, Workspace};
use crate::dual::Dual;
use crate::scalar::Scalar;
use crate::spatial::Force;
use nalgebra::DMatrix;

/// Which input a derivative is taken along.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wrt {
    /// The coordinates θ.
    Theta,
    /// Their rates θ̇.
    ThetaDot,
    /// Their accelerations θ̈.
    ThetaDdot,
}

/// The three derivative matrices of the actuator outputs and the actuator Jacobian, each
/// `[actuators × coordinates]` (actuators: cylinders in model order, then drives).
#[derive(Debug, Clone)]
pub struct Derivatives<S: Scalar> {
    /// `∂a/∂θ`.
    pub d_theta: DMatrix<S>,
    /// `∂a/∂θ̇`.
    pub d_theta_dot: DMatrix<S>,
    /// `∂a/∂θ̈`: the matrix `A` of `a = A θ̈ + a₀`.
    pub d_theta_ddot: DMatrix<S>,
    /// `J = ∂(strokes, drive angles)/∂θ`.
    pub jacobian: DMatrix<S>,
}

impl<S: Scalar> Derivatives<S> {
    /// Zero matrices sized for `mech`.
    pub fn new<T: Scalar>(mech: &Mechanism<T>) -> Self {
        let (na, n) = (actuator_count(mech), mech.coordinate_count);
        let z = || DMatrix::from_element(na, n, S::zero());
        Derivatives { d_theta: z(), d_theta_dot: z(), d_theta_ddot: z(), jacobian: z() }
    }
}

/// Number of actuator outputs: cylinders, then drives.
pub fn actuator_count<S: Scalar>(mech: &Mechanism<S>) -> usize {
    mech.cylinder_count + mech.drives.len()
}

/// The recursion's workspace on dual numbers, with the seeded inputs: sized once, so the
/// derivative passes allocate nothing.
#[derive(Debug, Clone)]
pub struct DualWorkspace<S: Scalar> {
    /// The model's numbers as constants of the dual type.
    pub mech: Mechanism<Dual<S>>,
    /// Intermediates of the last pass.
    pub ws: Workspace<Dual<S>>,
    theta: Vec<Dual<S>>,
    theta_dot: Vec<Dual<S>>,
    theta_ddot: Vec<Dual<S>>,
    /// `θ̈ = 0` for forward dynamics.
    zeros: Vec<S>,
}

impl<S: Scalar> DualWorkspace<S> {
    /// The dual mechanism of `model`: every number a constant (zero tangent), the same literal
    /// or named constant as in the plain mechanism.
    pub fn new(model: &crate::model::Model) -> Self {
        let mech = Mechanism::<Dual<S>>::new(model);
        let ws = Workspace::new(&mech);
        let z = vec![Dual::constant(S::zero()); mech.coordinate_count];
        let zeros = vec![S::zero(); mech.coordinate_count];
        DualWorkspace { mech, ws, theta: z.clone(), theta_dot: z.clone(), theta_ddot: z, zeros }
    }

    /// Replaces the inertial parameters as [`Mechanism::set_body_parameters`] does.
    pub fn set_body_parameters(&mut self, bodies: &[usize], values: &[S]) {
        self.mech.set_body_parameters_with(bodies, values, Dual::constant);
    }

    /// Runs the recursion at `input` with the tangent of input `wrt[j]` set to one.
    pub fn pass(&mut self, input: &Input<'_, S>, wrt: Wrt, j: usize) {
        let seed = |v: &mut [Dual<S>], x: &[S], on: bool| {
            for (k, (d, &x)) in v.iter_mut().zip(x).enumerate() {
                *d = Dual::new(x, if on && k == j { S::one() } else { S::zero() });
            }
        };
        seed(&mut self.theta, input.theta, wrt == Wrt::Theta);
        seed(&mut self.theta_dot, input.theta_dot, wrt == Wrt::ThetaDot);
        seed(&mut self.theta_ddot, input.theta_ddot, wrt == Wrt::ThetaDdot);
        let w = input.wrench.to_array().map(Dual::constant);
        let dual_input = Input {
            theta: &self.theta,
            theta_dot: &self.theta_dot,
            theta_ddot: &self.theta_ddot,
            wrench: Force::from_array(w),
        };
        solve(&self.mech, &dual_input, &mut self.ws);
    }

    /// Actuator output `i` of the last pass (cylinders, then drives).
    pub fn actuator(&self, i: usize) -> Dual<S> {
        let nc = self.mech.cylinder_count;
        if i < nc {
            self.ws.actuator[i]
        } else {
            self.ws.torque[i - nc]
        }
    }

    /// Acceleration of actuator displacement `i` (stroke or drive angle) of the last pass.
    pub fn displacement_acc(&self, i: usize) -> Dual<S> {
        let nc = self.mech.cylinder_count;
        if i < nc {
            self.ws.stroke[i].acc
        } else {
            self.ws.vars[self.mech.drives[i - nc].var.0].acc
        }
    }
}

/// Fills `out` at `input`: `3n` passes of the recursion, one per input direction. The domain of
/// `input` is the caller's to check (on the plain evaluation) before.
pub fn derivatives<S: Scalar>(dw: &mut DualWorkspace<S>, input: &Input<'_, S>, out: &mut Derivatives<S>) {
    let (na, n) = (actuator_count(&dw.mech), dw.mech.coordinate_count);
    for (wrt, m) in [
        (Wrt::Theta, &mut out.d_theta),
        (Wrt::ThetaDot, &mut out.d_theta_dot),
        (Wrt::ThetaDdot, &mut out.d_theta_ddot),
    ] {
        for j in 0..n {
            dw.pass(input, wrt, j);
            for i in 0..na {
                m[(i, j)] = dw.actuator(i).eps;
                if wrt == Wrt::ThetaDdot {
                    out.jacobian[(i, j)] = dw.displacement_acc(i).eps;
                }
            }
        }
    }
}

/// `M = Jᵀ A` (`A = ∂a/∂θ̈`), `[n × n]`, symmetric positive definite for a physical model.
pub fn mass_matrix<S: Scalar>(jacobian: &DMatrix<S>, d_theta_ddot: &DMatrix<S>, m: &mut DMatrix<S>) {
    transpose_mul(jacobian, d_theta_ddot, m);
}

/// `out = Jᵀ B`, summed from zero in actuator order (so every engine adds in the same order).
fn transpose_mul<S: Scalar>(j: &DMatrix<S>, b: &DMatrix<S>, out: &mut DMatrix<S>) {
    for r in 0..j.ncols() {
        for c in 0..b.ncols() {
            let mut s = S::zero();
            for k in 0..j.nrows() {
                s += j[(k, r)] * b[(k, c)];
            }
            out[(r, c)] = s;
        }
    }
}

/// `y = Jᵀ v` for a vector `v` of actuator outputs, summed from zero in actuator order.
pub fn generalized_forces<S: Scalar>(jacobian: &DMatrix<S>, v: impl Fn(usize) -> S, y: &mut [S]) {
    for (r, y) in y.iter_mut().enumerate() {
        let mut s = S::zero();
        for k in 0..jacobian.nrows() {
            s += jacobian[(k, r)] * v(k);
        }
        *y = s;
    }
}

/// Forward dynamics: the accelerations `θ̈` that actuator outputs `a` (cylinders, then drives)
/// and the input's wrench produce at the input's `θ`, `θ̇` (its `θ̈` is ignored).
///
/// `n` passes with unit `θ̈_j` at `θ̈ = 0` give `A = ∂a/∂θ̈`, `J` and `a₀ = a(θ, θ̇, 0)` (the
/// value part of every pass); then `M θ̈ = Jᵀ (a − a₀)` is solved by Cholesky. `scratch` holds
/// `M`'s factor (`[n × n]`); `theta_ddot` (length `n`) is the result. A model whose `M` is not
/// positive definite gives non-finite results, which the caller reports.
pub fn forward_dynamics<S: Scalar>(
    dw: &mut DualWorkspace<S>,
    input: &Input<'_, S>,
    actuators: &[S],
    d: &mut Derivatives<S>,
    factor: &mut DMatrix<S>,
    theta_ddot: &mut [S],
) {
    let (na, n) = (actuator_count(&dw.mech), dw.mech.coordinate_count);
    let zeros = std::mem::take(&mut dw.zeros);
    let at_rest = Input { theta_ddot: &zeros, ..*input };
    for j in 0..n {
        dw.pass(&at_rest, Wrt::ThetaDdot, j);
        for i in 0..na {
            d.d_theta_ddot[(i, j)] = dw.actuator(i).eps;
            d.jacobian[(i, j)] = dw.displacement_acc(i).eps;
        }
    }
    // a − a₀ with a₀ the value part of the last pass (every pass has the same value part).
    let delta = |k: usize| actuators[k] - dw.actuator(k).re;
    generalized_forces(&d.jacobian, delta, theta_ddot);
    mass_matrix(&d.jacobian, &d.d_theta_ddot, factor);
    cholesky_solve(factor, theta_ddot);
    dw.zeros = zeros;
}

/// `h = Jᵀ a − M θ̈` from the outputs `a` (by actuator index) at `θ̈` (`Q = M θ̈ + h`).
pub fn bias<S: Scalar>(
    jacobian: &DMatrix<S>,
    m: &DMatrix<S>,
    actuator: impl Fn(usize) -> S,
    theta_ddot: &[S],
    h: &mut [S],
) {
    generalized_forces(jacobian, actuator, h);
    for (r, h) in h.iter_mut().enumerate() {
        for (c, &a) in theta_ddot.iter().enumerate() {
            *h -= m[(r, c)] * a;
        }
    }
}

/// Solves `M x = b` in place (`b` in, `x` out) for symmetric positive definite `M`, factoring
/// `M = L Lᵀ` into the lower triangle of `m` (its upper triangle is left as it was). Unrolled
/// by the tracer into straight-line code; no pivoting (none is needed for a definite matrix).
pub fn cholesky_solve<S: Scalar>(m: &mut DMatrix<S>, b: &mut [S]) {
    let n = b.len();
    for j in 0..n {
        let mut d = m[(j, j)];
        for k in 0..j {
            d -= m[(j, k)] * m[(j, k)];
        }
        let d = d.sqrt();
        m[(j, j)] = d;
        for i in j + 1..n {
            let mut s = m[(i, j)];
            for k in 0..j {
                s -= m[(i, k)] * m[(j, k)];
            }
            m[(i, j)] = s / d;
        }
    }
    // L y = b, then Lᵀ x = y.
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= m[(i, k)] * b[k];
        }
        b[i] = s / m[(i, i)];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= m[(k, i)] * b[k];
        }
        b[i] = s / m[(i, i)];
    }
}
