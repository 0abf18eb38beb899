//! The generated analyses: `derivatives` (∂a/∂θ, ∂a/∂θ̇, ∂a/∂θ̈, `J`, `M`, `h`),
//! `forward_dynamics` and `regressor`, with their result types and the regressor's parameters —
//! the traced [`crate::trace::TracedAnalysis`] emitted like the other functions.

use super::function::{Context, Function};
use super::template::{allow, Functions};
use super::tokens::literal;
use super::GenerateError;
use crate::inertial::{self, STANDARD_PARAMETERS, STANDARD_PARAMETER_NAMES, VDC_PARAMETERS};
use crate::symbolic::Sym;
use crate::trace::TracedAnalysis;
use nalgebra::DMatrix;
use proc_macro2::{Literal, TokenStream};
use quote::quote;

/// The roots of `derivatives`: the three derivative matrices, `J`, `M`, `h`.
pub fn derivative_roots(a: &TracedAnalysis) -> Vec<Sym> {
    let d = &a.derivatives;
    let matrices = [&d.d_theta, &d.d_theta_dot, &d.d_theta_ddot, &d.jacobian, &a.mass_matrix];
    matrices.into_iter().flat_map(|m| m.iter().copied()).chain(a.bias.iter().copied()).collect()
}

/// The roots of `regressor`: `Y`, `a_wrench` and every body's `Y_A`.
pub fn regressor_roots(a: &TracedAnalysis) -> Vec<Sym> {
    let vdc = a.vdc_regressor.iter().flat_map(|cols| cols.iter().flat_map(|c| c.to_array()));
    a.regressor.iter().chain(&a.regressor_wrench).copied().chain(vdc).collect()
}

/// `[[[f64; 13]; 6]; bodies]` of the traced `Y_A`: per body its six rows (f; m), each the 13
/// columns.
fn vdc_tokens(f: &Function<'_>, a: &TracedAnalysis) -> Result<TokenStream, GenerateError> {
    let bodies = a
        .vdc_regressor
        .iter()
        .map(|cols| {
            let rows = (0..6)
                .map(|i| {
                    let row =
                        cols.iter().map(|c| f.value(&c.to_array()[i])).collect::<Result<Vec<_>, _>>()?;
                    Ok(quote!([#(#row),*]))
                })
                .collect::<Result<Vec<_>, GenerateError>>()?;
            Ok(quote!([#(#rows),*]))
        })
        .collect::<Result<Vec<_>, GenerateError>>()?;
    Ok(quote!([#(#bodies),*]))
}

/// `[[row 0], [row 1], …]` of a matrix of traced values.
fn rows(f: &Function<'_>, m: &DMatrix<Sym>) -> Result<TokenStream, GenerateError> {
    let rows = (0..m.nrows())
        .map(|i| {
            let row = (0..m.ncols()).map(|j| f.value(&m[(i, j)])).collect::<Result<Vec<_>, _>>()?;
            Ok(quote!([#(#row),*]))
        })
        .collect::<Result<Vec<_>, GenerateError>>()?;
    Ok(quote!([#(#rows),*]))
}

/// `[a, b, …]` of traced values.
fn list(f: &Function<'_>, v: &[Sym]) -> Result<TokenStream, GenerateError> {
    let v = v.iter().map(|s| f.value(s)).collect::<Result<Vec<_>, _>>()?;
    Ok(quote!([#(#v),*]))
}

/// The items of the analyses.
pub fn items(cx: &Context<'_>, functions: &Functions<'_>) -> Result<TokenStream, GenerateError> {
    let m = cx.model;
    let a = &cx.traced.analysis;
    let (n, na) = (m.coordinates.len(), cx.traced.inputs.actuators);
    let np = STANDARD_PARAMETERS * m.bodies.len();
    let (n_l, na_l, np_l) =
        (Literal::usize_unsuffixed(n), Literal::usize_unsuffixed(na), Literal::usize_unsuffixed(np));
    let ppb = Literal::usize_unsuffixed(STANDARD_PARAMETERS);
    let allow = allow();

    let actuator_names = m.cylinders.iter().map(|c| &c.name).chain(m.drives.iter().map(|d| &d.name));
    let actuator_names = actuator_names.map(|s| Literal::string(s));
    let mut names = Vec::with_capacity(np);
    let mut values = Vec::with_capacity(np);
    let mut vdc_values = Vec::with_capacity(m.bodies.len());
    for b in &m.bodies {
        let v = inertial::vdc_parameters(b.mass, &b.com, &b.inertia).map(literal);
        let v = v.into_iter().collect::<Result<Vec<_>, _>>()?;
        vdc_values.push(quote!([#(#v),*]));
    }
    let (nb_l, nv_l) = (Literal::usize_unsuffixed(m.bodies.len()), Literal::usize_unsuffixed(VDC_PARAMETERS));
    for b in &m.bodies {
        for k in STANDARD_PARAMETER_NAMES {
            names.push(Literal::string(&format!("{}.{k}", b.name)));
        }
        for v in inertial::standard_parameters(b.mass, &b.com, &b.inertia) {
            values.push(literal(v)?);
        }
    }

    let d = &functions.derivatives;
    let dbody = d.statements();
    let (dt, dtd, dtdd) = (
        rows(d, &a.derivatives.d_theta)?,
        rows(d, &a.derivatives.d_theta_dot)?,
        rows(d, &a.derivatives.d_theta_ddot)?,
    );
    let (jac, mass, bias) = (rows(d, &a.derivatives.jacobian)?, rows(d, &a.mass_matrix)?, list(d, &a.bias)?);
    let f = &functions.forward;
    let (fbody, fout) = (f.statements(), list(f, &a.forward)?);
    let r = &functions.regressor;
    let (rbody, y, yw) = (r.statements(), rows(r, &a.regressor)?, list(r, &a.regressor_wrench)?);
    let vdc = vdc_tokens(r, a)?;

    Ok(quote! {
        /// Number of actuator outputs: the cylinders, then the drives.
        pub const ACTUATORS: usize = #na_l;
        /// Actuator names, in the order of the rows of [`Derivatives`] and [`Regressor`]: the
        /// cylinders, then the drives.
        pub const ACTUATOR_NAMES: [&str; #na_l] = [#(#actuator_names),*];
        /// Standard inertial parameters per body in [`Regressor`]: mass, mass × centre of mass
        /// (x, y, z), the inertia about the body frame's origin in its axes (Ixx, Ixy, Iyy, Ixz,
        /// Iyz, Izz).
        pub const REGRESSOR_PARAMETERS_PER_BODY: usize = #ppb;
        /// Names of the regressor's parameters (`body.m`, `body.m_cx`, …), bodies in model order.
        pub const REGRESSOR_PARAMETER_NAMES: [&str; #np_l] = [#(#names),*];
        /// The model's values of the regressor's parameters: `actuators = Y π + wrench_part`.
        #allow
        pub const REGRESSOR_PARAMETERS: [f64; #np_l] = [#(#values),*];

        /// Derivatives of the actuator outputs (rows, [`ACTUATOR_NAMES`] order) with respect to
        /// the coordinates (columns, `COORDINATE_NAMES` order), and the equations of motion in the
        /// coordinates, `Jᵀ a = M θ̈ + h`.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct Derivatives {
            /// `∂a/∂θ`.
            pub d_theta: [[f64; #n_l]; #na_l],
            /// `∂a/∂θ̇`.
            pub d_theta_dot: [[f64; #n_l]; #na_l],
            /// `∂a/∂θ̈` (the forces are affine in θ̈: this does not depend on θ̈).
            pub d_theta_ddot: [[f64; #n_l]; #na_l],
            /// `J = ∂(strokes, drive angles)/∂θ`: the generalized forces are `Q = Jᵀ a`.
            pub actuator_jacobian: [[f64; #n_l]; #na_l],
            /// The mass matrix `M(θ) = Jᵀ ∂a/∂θ̈`, symmetric positive definite.
            pub mass_matrix: [[f64; #n_l]; #n_l],
            /// The bias `h(θ, θ̇, wrench) = Jᵀ a − M θ̈`.
            pub bias: [f64; #n_l],
        }

        /// The derivatives of the actuator outputs, the actuator Jacobian, the mass matrix and
        /// the bias at `state` (exact: forward-mode dual numbers through the recursion).
        ///
        /// # Errors
        /// A state outside the domain, as [`cylinder_forces`]; a result that is not finite.
        #allow
        pub fn derivatives(state: &State) -> Result<Derivatives, DomainError> {
            check_finite(state)?;
            check_coordinates(state)?;
            #dbody
            let out = Derivatives {
                d_theta: #dt,
                d_theta_dot: #dtd,
                d_theta_ddot: #dtdd,
                actuator_jacobian: #jac,
                mass_matrix: #mass,
                bias: #bias,
            };
            check_results("d_theta", out.d_theta.as_flattened())?;
            check_results("d_theta_dot", out.d_theta_dot.as_flattened())?;
            check_results("d_theta_ddot", out.d_theta_ddot.as_flattened())?;
            check_results("mass_matrix", out.mass_matrix.as_flattened())?;
            check_results("bias", &out.bias)?;
            Ok(out)
        }

        /// Forward dynamics: the accelerations θ̈ that the actuator outputs `actuators`
        /// ([`ACTUATOR_NAMES`] order: cylinder forces in N, then drive torques in N·m) and the
        /// wrench produce at `state`'s θ and θ̇ (its θ̈ is not read): `M θ̈ = Jᵀ (a − a₀)`,
        /// solved by an unrolled Cholesky factorization.
        ///
        /// # Errors
        /// A state outside the domain, as [`cylinder_forces`]; an actuator output or a result
        /// that is not finite.
        #allow
        pub fn forward_dynamics(state: &State, actuators: &[f64; #na_l]) -> Result<[f64; #n_l], DomainError> {
            // θ̈ is not an input here: the caller's is neither read nor checked.
            check_finite(&State { theta_ddot: [0.0; #n_l], ..*state })?;
            if let Some(index) = actuators.iter().position(|v| !v.is_finite()) {
                return Err(DomainError::NonFinite { what: "actuators", index, value: actuators[index] });
            }
            check_coordinates(state)?;
            #fbody
            let out = #fout;
            check_results("theta_ddot", &out)?;
            Ok(out)
        }

        /// The 13 VDC parameters of every body (model order; vdc-control.md §5): `m, m rx, m ry,
        /// m rz, m rx², m ry², m rz², m rx ry − Ixy, m rx rz − Ixz, m ry rz − Iyz, Ixx, Iyy, Izz`
        /// with `r` the centre of mass and `I` the inertia about it, in the body frame.
        #allow
        pub const VDC_PARAMETERS: [[f64; #nv_l]; #nb_l] = [#(#vdc_values),*];

        /// The identification regressor: `actuators = Y π + wrench_part`, linear in the standard
        /// parameters `π` ([`REGRESSOR_PARAMETER_NAMES`]; the model's are
        /// [`REGRESSOR_PARAMETERS`]).
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct Regressor {
            /// `Y`, rows in [`ACTUATOR_NAMES`] order, columns in [`REGRESSOR_PARAMETER_NAMES`] order.
            pub matrix: [[f64; #np_l]; #na_l],
            /// The actuator outputs of the massless mechanism under the wrench.
            pub wrench_part: [f64; #na_l],
            /// The VDC regressor `Y_A` of every body at the measured motion (`V_r = V`): rows
            /// `[f; m]` in the body frame, columns the [`VDC_PARAMETERS`]; `Y_A θ_A` is the body's
            /// net force `F*`.
            pub vdc: [[[f64; #nv_l]; 6]; #nb_l],
        }

        /// The identification regressor at `state`.
        ///
        /// # Errors
        /// A state outside the domain, as [`cylinder_forces`]; a result that is not finite.
        #allow
        pub fn regressor(state: &State) -> Result<Regressor, DomainError> {
            check_finite(state)?;
            check_coordinates(state)?;
            #rbody
            let out = Regressor { matrix: #y, wrench_part: #yw, vdc: #vdc };
            check_results("regressor", out.matrix.as_flattened())?;
            check_results("regressor_wrench_part", &out.wrench_part)?;
            check_results("vdc_regressor", out.vdc.as_flattened().as_flattened())?;
            Ok(out)
        }
    })
}
