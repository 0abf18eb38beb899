//! The VDC controller's data in the model ([`Model::controller`]): gains, filters, the adaptive
//! parameters' initial estimates, bounds and rates, and the cylinders' plant friction
//! ([`Cylinder::friction`]) that the controller's friction estimate starts from.
//!
//! [`ControllerSpec::defaults`] gives the published values (vdc-control.md §2.4, §2.6 and §4)
//! derived from the model's bodies, cylinders and hydraulics; a `controller:` section of the
//! model file changes any of them (read and checked in `controller/read.rs`).

pub(super) mod read;

use super::{Body, Cylinder, Hydraulics, Model};
use crate::inertial::{vdc_parameters, VDC_PARAMETERS};

/// Number of hydraulic parameters per cylinder, `θ_d = [1/β, Aa, Ab, c_l]` (vdc-control.md §2.6.4).
pub const HYDRAULIC_PARAMETERS: usize = 4;
/// Number of valve parameters per cylinder, `θ_v = [cp1, cn1, cp2, cn2]` (vdc-control.md §2.6.5).
pub const VALVE_PARAMETERS: usize = 4;
/// Number of friction parameters per cylinder, `θ_f = [F_C+, F_C−, k0, b+, b−, F_S+, F_S−]`
/// (vdc-control.md §3.4).
pub const FRICTION_PARAMETERS: usize = 7;

/// The published default sample time T, s (vdc-control.md §4).
pub const SAMPLE_TIME: f64 = 1e-3;
/// The published joint-mode gain λ, 1/s (vdc-control.md §4).
pub const JOINT_GAIN: f64 = 3.0;
/// The published Cartesian gain λ_X = λ_Y, 1/s (vdc-control.md §4).
pub const CARTESIAN_GAIN: f64 = 6.0;
/// The published cutoff of the encoder and pressure filters, Hz (vdc-control.md §1 item 2, §4).
pub const INPUT_FILTER: f64 = 24.0;
/// The published cutoff of the dV_r/dt and ḟ_p,r difference filters, Hz (vdc-control.md §2.4, §2.6.3).
pub const DIFFERENCE_FILTER: f64 = 8.0;
/// The published body gain, the diagonal of `K_A` (vdc-control.md §2.4).
pub const BODY_GAIN: f64 = 5.0;
/// The published body adaptation rate ρ_A (vdc-control.md §2.4).
pub const BODY_RATE: f64 = 10.0;
/// The published body bounds, factors of θ_A,true (vdc-control.md §2.4).
pub const BODY_BOUNDS: [f64; 2] = [0.7, 1.3];
/// The published initial body estimate, a factor of θ_A,true (vdc-control.md §2.4).
pub const BODY_INITIAL: f64 = 0.9;
/// The default position gain k_x (vdc-control.md §4, lift and tilt).
pub const POSITION_GAIN: f64 = 5e-3;
/// The default force gain k_f (vdc-control.md §4, lift and tilt).
pub const FORCE_GAIN: f64 = 2e-8;
/// The published hydraulic bounds, factors of the true `θ_d = [1/β, Aa, Ab, c_l]`: lower, upper
/// (vdc-control.md §4: `[0.5/β, 1.5/β], [Aa, Aa], [Ab, Ab], [c_l/100, 100 c_l]`).
pub const HYDRAULIC_BOUNDS: [[f64; HYDRAULIC_PARAMETERS]; 2] =
    [[0.5, 1.0, 1.0, 0.01], [1.5, 1.0, 1.0, 100.0]];
/// The published hydraulic and valve adaptation rates ρ_d = ρ_v (vdc-control.md §2.6.7).
pub const HYDRAULIC_RATE: f64 = 1e-17;
/// The published valve bounds, factors of the initial estimate θ̂_v(0) (vdc-control.md §4).
// The published numbers are these four-digit ones, not 1/√2 and √2 exactly.
#[allow(clippy::approx_constant)]
pub const VALVE_BOUNDS: [f64; 2] = [0.7071, 1.4142];
/// The published friction bounds, absolute: lower (vdc-control.md §4).
pub const FRICTION_LOWER: [f64; FRICTION_PARAMETERS] = [0.0, 0.0, -2000.0, 0.0, 0.0, 0.0, 0.0];
/// The published friction bounds, absolute: upper (vdc-control.md §4).
pub const FRICTION_UPPER: [f64; FRICTION_PARAMETERS] =
    [6000.0, 6000.0, 1000.0, 6000.0, 6000.0, 1000.0, 1000.0];
/// The published friction adaptation rate ρ_f (vdc-control.md §2.6.7).
pub const FRICTION_RATE: f64 = 1e5;

/// A cylinder's friction (the plant's truth), Zhu & Piedboeuf's model of vdc-control.md §3.4:
/// `f_f = Y_f θ_f` with the standstill switch `L` and the bristle state `z`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Friction {
    /// `θ_f = [F_C+, F_C−, k0, b+, b−, F_S+, F_S−]`, in the order of §3.4: Coulomb force
    /// extending and retracting (N, both ≥ 0), bristle stiffness term k0 (N), viscous
    /// coefficients extending and retracting (N·s/m, ≥ 0), static forces (N, ≥ 0).
    pub parameters: [f64; FRICTION_PARAMETERS],
    /// Bristle deflection at steady sliding z_ss, m (published 5e-4).
    pub bristle: f64,
    /// Standstill sharpness δ1 of `L = 1/(1 + (δ1 w)³)`, s/m (published 3e4).
    pub standstill: f64,
    /// Softening δ of `φ_f(F) = F/(1 + δ|F|)`, 1/N (published 1).
    pub softening: f64,
    /// Viscous scale φ_v (published 5, hard-coded there).
    pub viscous_scale: f64,
    /// Rate of the speed filter `ẇ = a(|ẋ| − w)`, 1/s (published 10, hard-coded there).
    pub standstill_filter: f64,
}

impl Friction {
    /// Published bristle deflection z_ss, m (vdc-control.md §4).
    pub const BRISTLE: f64 = 5e-4;
    /// Published standstill sharpness δ1, s/m (vdc-control.md §4).
    pub const STANDSTILL: f64 = 3e4;
    /// Published softening δ, 1/N (vdc-control.md §4).
    pub const SOFTENING: f64 = 1.0;
    /// Published viscous scale φ_v (vdc-control.md §3.4).
    pub const VISCOUS_SCALE: f64 = 5.0;
    /// Published speed-filter rate, 1/s (vdc-control.md §3.4).
    pub const STANDSTILL_FILTER: f64 = 10.0;
}

/// An adaptive parameter vector: the initial estimate, the projection bounds and the rates of
/// vdc-control.md §2.4's clamped trapezoid `θ̂[k] = clamp(θ̂[k−1] + ρ (T/2)(s[k] + s[k−1]), θ⁻, θ⁺)`.
///
/// Always `lower ≤ initial ≤ upper` element by element; a parameter with `lower == upper` is
/// frozen at that value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Adaptive<const N: usize> {
    /// θ̂(0).
    pub initial: [f64; N],
    /// θ⁻.
    pub lower: [f64; N],
    /// θ⁺.
    pub upper: [f64; N],
    /// ρ (≥ 0; 0 freezes the parameter at its initial value).
    pub rate: [f64; N],
}

impl<const N: usize> Adaptive<N> {
    /// `initial` = `factor`·`truth`, bounds `[lo, hi]`·`truth` with the ends swapped where the
    /// true value is negative (so a zero true value is frozen at 0), the initial value clamped
    /// into the bounds (it only moves where a parameter is frozen), rate `rate`.
    pub fn around(
        truth: &[f64; N],
        factor: &[f64; N],
        lo: &[f64; N],
        hi: &[f64; N],
        rate: &[f64; N],
    ) -> Self {
        let mut a = Adaptive { initial: [0.0; N], lower: [0.0; N], upper: [0.0; N], rate: *rate };
        for k in 0..N {
            let (x, y) = (lo[k] * truth[k], hi[k] * truth[k]);
            (a.lower[k], a.upper[k]) = if x <= y { (x, y) } else { (y, x) };
            a.initial[k] = clamp(factor[k] * truth[k], a.lower[k], a.upper[k]);
        }
        a
    }

    /// The same bounds and rates with the initial estimate at `values`, clamped into the bounds.
    pub fn starting_at(&self, values: &[f64; N]) -> Self {
        let mut a = *self;
        for (k, v) in values.iter().enumerate() {
            a.initial[k] = clamp(*v, self.lower[k], self.upper[k]);
        }
        a
    }

    /// The uncertainty of `self`'s initial estimate scaled by `factor` about `truth`'s (the
    /// same estimate starting at the true values): `θ̂(0) = θ + factor (θ̂_self(0) − θ)`,
    /// clamped into `self`'s bounds (factor 1: `self`; 0: `truth`'s initial values).
    pub fn scaled_from(&self, truth: &Self, factor: f64) -> Self {
        let mut values = [0.0; N];
        for (k, v) in values.iter_mut().enumerate() {
            *v = truth.initial[k] + factor * (self.initial[k] - truth.initial[k]);
        }
        self.starting_at(&values)
    }
}

/// `x` limited to `[lo, hi]`, without `f64::clamp`'s panic on NaN or unordered bounds (the
/// bounds of a model with errors are placeholders).
fn clamp(x: f64, lo: f64, hi: f64) -> f64 {
    x.max(lo).min(hi)
}

/// The controller of the end-effector position (Cartesian mode, vdc-control.md §2.2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CartesianSpec {
    /// λ_X, λ_Y, λ_Z of `u = ẋ_d + Λ(x_d − p)`, 1/s (published 6).
    pub gain: [f64; 3],
    /// The controlled world axes x, y, z (published: x and y).
    pub axes: [bool; 3],
    /// Damped-least-squares damping μ of `θ̇_r = Jᵀ(JJᵀ + μ²I)⁻¹u`, m (0: the pseudo-inverse).
    pub damping: f64,
}

/// How the controller gets the required accelerations dV_r/dt.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RequiredAcceleration {
    /// Exactly, from `θ̈_r = θ̈_d + λ(θ̇_d − θ̇)` through the recursion (the default).
    Analytic,
    /// As published (vdc-control.md §2.4): `LPF[(V_r[k] − V_r[k−2])/(2T)]` with a 2nd-order
    /// ζ = 1 Tustin low-pass of this cutoff.
    Difference {
        /// The low-pass cutoff, Hz (published 8).
        cutoff: f64,
    },
}

/// One body's controller data (vdc-control.md §2.4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyControl {
    /// The diagonal of `K_A` in `F*_r = Y_A θ̂_A + K_A(V_r − V)`, rows (f; m) (published 5).
    pub gain: [f64; 6],
    /// θ̂_A, the 13 parameters of vdc-control.md §5 ([`vdc_parameters`]).
    pub parameters: Adaptive<VDC_PARAMETERS>,
}

/// One cylinder's actuator-level controller data (vdc-control.md §2.6).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CylinderControl {
    /// k_x of `y_r = k_x(ẋ_r − ẋ) + k_f(f_p,r − f_p) + Y_d θ̂_d`, m (y_r is a flow over an
    /// effective length, m²/s) (published 5e-3 lift and tilt, 1e-3 extension).
    pub position_gain: f64,
    /// k_f, m²/(s·N) (published 2e-8 lift and tilt, 8e-9 extension).
    pub force_gain: f64,
    /// θ̂_d = [1/β, Aa, Ab, c_l] (1/Pa, m², m², m³/(s·Pa)).
    pub hydraulic: Adaptive<HYDRAULIC_PARAMETERS>,
    /// θ̂_v = [cp1, cn1, cp2, cn2], m³/(s·√Pa).
    pub valve: Adaptive<VALVE_PARAMETERS>,
    /// θ̂_f = [F_C+, F_C−, k0, b+, b−, F_S+, F_S−].
    pub friction: Adaptive<FRICTION_PARAMETERS>,
    /// Whether the estimated friction `f_f,r = Y_f θ̂_f` is added to the required piston force
    /// (and θ̂_f adapts).
    pub friction_compensation: bool,
}

/// The VDC controller's data: gains, filters, adaptation.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerSpec {
    /// Sample time T, s (published 1e-3).
    pub sample_time: f64,
    /// λ per coordinate of `θ̇_r = θ̇_d + λ(θ_d − θ)`, 1/s (published 3), in coordinate order.
    pub joint_gain: Vec<f64>,
    /// The Cartesian mode.
    pub cartesian: CartesianSpec,
    /// Cutoff of the 2nd-order ζ = 1 Tustin low-pass on θ and the pressures, Hz (published 24);
    /// `None`: no filter.
    pub input_filter: Option<f64>,
    /// How dV_r/dt is formed.
    pub required_acceleration: RequiredAcceleration,
    /// Cutoff of the filter of `ḟ_p,r = LPF[(f[k] − f[k−2])/(2T)]`, Hz (published 8).
    pub force_rate_filter: f64,
    /// Whether the estimates adapt (`false`: every estimate stays at its initial value).
    pub adapt: bool,
    /// One per model body, in model order.
    pub bodies: Vec<BodyControl>,
    /// One per model cylinder when the model has complete hydraulic data (see
    /// [`hydraulic_data_complete`]), else empty.
    pub cylinders: Vec<CylinderControl>,
}

/// Whether the model's hydraulic data suffice for actuator-level control: `hydraulics:` and every
/// cylinder's `hose_volumes` and `valve_nominal_flow`.
pub fn hydraulic_data_complete(cylinders: &[Cylinder], hydraulics: Option<&Hydraulics>) -> bool {
    hydraulics.is_some()
        && cylinders.iter().all(|c| c.hose_volumes.is_some() && c.valve_nominal_flow.is_some())
}

/// A body's true 13 VDC parameters θ_A,true (vdc-control.md §5).
pub fn body_parameters(body: &Body) -> [f64; VDC_PARAMETERS] {
    vdc_parameters(body.mass, &body.com, &body.inertia)
}

/// A cylinder's true `θ_d = [1/β, Aa, Ab, c_l]` (vdc-control.md §2.6.4); `c_l` is 0 without a
/// given leakage.
pub fn hydraulic_parameters(cylinder: &Cylinder, hydraulics: &Hydraulics) -> [f64; HYDRAULIC_PARAMETERS] {
    [
        1.0 / hydraulics.bulk_modulus,
        cylinder.piston_area(),
        cylinder.annulus_area(),
        cylinder.leakage.unwrap_or(0.0),
    ]
}

/// A cylinder's true `θ_v = [cp1, cn1, cp2, cn2]`: all four `Q_N/√Δp_N` (vdc-control.md §4), 0
/// without a nominal flow.
pub fn valve_parameters(cylinder: &Cylinder, hydraulics: &Hydraulics) -> [f64; VALVE_PARAMETERS] {
    let c = cylinder.valve_nominal_flow.unwrap_or(0.0) / hydraulics.valve_nominal_pressure_drop.sqrt();
    [c; VALVE_PARAMETERS]
}

/// A cylinder's true `θ_f` (zeros without friction data).
pub fn friction_parameters(cylinder: &Cylinder) -> [f64; FRICTION_PARAMETERS] {
    cylinder.friction.map_or([0.0; FRICTION_PARAMETERS], |f| f.parameters)
}

impl BodyControl {
    /// The published body data (vdc-control.md §2.4): gain 5, rate 10, bounds [0.7, 1.3]·θ_true,
    /// initial 0.9·θ_true.
    pub fn defaults(body: &Body) -> BodyControl {
        BodyControl {
            gain: [BODY_GAIN; 6],
            parameters: Adaptive::around(
                &body_parameters(body),
                &[BODY_INITIAL; VDC_PARAMETERS],
                &[BODY_BOUNDS[0]; VDC_PARAMETERS],
                &[BODY_BOUNDS[1]; VDC_PARAMETERS],
                &[BODY_RATE; VDC_PARAMETERS],
            ),
        }
    }
}

impl CylinderControl {
    /// The default cylinder data (vdc-control.md §2.6, §4, with initial factors 1): k_x 5e-3,
    /// k_f 2e-8; θ̂_d(0) = θ_d true, bounds [[0.5, 1, 1, 0.01], [1.5, 1, 1, 100]]·θ_d, rate
    /// 1e-17; θ̂_v(0) = θ_v true, bounds [0.7071, 1.4142]·θ̂_v(0), rate 1e-17; θ̂_f(0) = the
    /// cylinder's friction (zeros, and compensation off, without one), the published absolute
    /// bounds, rate 1e5.
    pub fn defaults(cylinder: &Cylinder, hydraulics: &Hydraulics) -> CylinderControl {
        let d = hydraulic_parameters(cylinder, hydraulics);
        let v = valve_parameters(cylinder, hydraulics);
        let f = friction_parameters(cylinder);
        let mut friction = Adaptive {
            initial: f,
            lower: FRICTION_LOWER,
            upper: FRICTION_UPPER,
            rate: [FRICTION_RATE; FRICTION_PARAMETERS],
        };
        friction = friction.starting_at(&f);
        CylinderControl {
            position_gain: POSITION_GAIN,
            force_gain: FORCE_GAIN,
            hydraulic: Adaptive::around(
                &d,
                &[1.0; HYDRAULIC_PARAMETERS],
                &HYDRAULIC_BOUNDS[0],
                &HYDRAULIC_BOUNDS[1],
                &[HYDRAULIC_RATE; HYDRAULIC_PARAMETERS],
            ),
            valve: Adaptive::around(
                &v,
                &[1.0; VALVE_PARAMETERS],
                &[VALVE_BOUNDS[0]; VALVE_PARAMETERS],
                &[VALVE_BOUNDS[1]; VALVE_PARAMETERS],
                &[HYDRAULIC_RATE; VALVE_PARAMETERS],
            ),
            friction,
            friction_compensation: cylinder.friction.is_some(),
        }
    }
}

impl ControllerSpec {
    /// The defaults for a model: the published values of vdc-control.md §2.4, §2.6 and §4,
    /// derived from its bodies, cylinders and hydraulics (ignoring its own `controller`).
    pub fn defaults(model: &Model) -> ControllerSpec {
        Self::defaults_for(
            &model.bodies,
            &model.cylinders,
            model.hydraulics.as_ref(),
            model.coordinates.len(),
        )
    }

    /// [`ControllerSpec::defaults`] from the parts of a model.
    pub(super) fn defaults_for(
        bodies: &[Body],
        cylinders: &[Cylinder],
        hydraulics: Option<&Hydraulics>,
        coordinates: usize,
    ) -> ControllerSpec {
        let cylinders = match hydraulics {
            Some(h) if hydraulic_data_complete(cylinders, hydraulics) => {
                cylinders.iter().map(|c| CylinderControl::defaults(c, h)).collect()
            }
            _ => Vec::new(),
        };
        ControllerSpec {
            sample_time: SAMPLE_TIME,
            joint_gain: vec![JOINT_GAIN; coordinates],
            cartesian: CartesianSpec { gain: [CARTESIAN_GAIN; 3], axes: [true, true, false], damping: 0.0 },
            input_filter: Some(INPUT_FILTER),
            required_acceleration: RequiredAcceleration::Analytic,
            force_rate_filter: DIFFERENCE_FILTER,
            adapt: true,
            bodies: bodies.iter().map(BodyControl::defaults).collect(),
            cylinders,
        }
    }

    /// The same controller with every estimate starting at the model's true value (bodies,
    /// θ_d, θ_v; θ_f at the cylinder's friction) and friction compensation off: the controller
    /// of `vdcgen control --exact-parameters`. Estimates are clamped into
    /// their bounds.
    pub fn with_exact_parameters(&self, model: &Model) -> ControllerSpec {
        let mut s = self.clone();
        for (b, body) in s.bodies.iter_mut().zip(&model.bodies) {
            b.parameters = b.parameters.starting_at(&body_parameters(body));
        }
        if let Some(h) = &model.hydraulics {
            for (c, cyl) in s.cylinders.iter_mut().zip(&model.cylinders) {
                c.hydraulic = c.hydraulic.starting_at(&hydraulic_parameters(cyl, h));
                c.valve = c.valve.starting_at(&valve_parameters(cyl, h));
                c.friction = c.friction.starting_at(&friction_parameters(cyl));
                c.friction_compensation = false;
            }
        }
        s
    }
}

#[cfg(test)]
mod tests;
