//! The plant's options: pressure limit, valve hold, end stops, damping, frozen coordinates
//! (vdc-control.md §3), and the published set.

use super::PlantError;
use vdcgen_codegen::model::Model;

/// How the chamber pressures are kept in `[pR, pS]` (vdc-control.md §3.3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PressureLimit {
    /// As published: the integrated pressure is clamped to `[pR, pS]` after every step.
    Clamp,
    /// The rate `ṗ` pushing towards a limit fades to zero over the last `width` Pa before it,
    /// by the C¹ factor `s(d) = 3d² − 2d³` of `d = clamp(distance/width, 0, 1)`, so the
    /// right-hand side the integrator sees stays continuous (the clamp's kink costs RK4 its
    /// order where a pressure saturates); the clamp after each step is kept as a backstop.
    Smooth {
        /// Width of the fade, Pa (> 0).
        width: f64,
    },
}

/// How the 1 kHz valve command is held between controller ticks (vdc-control.md §3.1, §8).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Hold {
    /// First-order hold as Simulink's First-Order Hold block: extrapolated from the last two
    /// samples, `r[k] + (r[k] − r[k−1]) τ/T`, then saturated to [−1, 1].
    FirstOrder,
    /// Linear interpolation from the previous sample to the current one, one sample late.
    Interpolating,
    /// Zero-order hold.
    Zero,
}

/// Stroke end stops (vdc-control.md §3.5): a spring and damper that push (never pull) while a
/// stroke is outside `[margin, stroke − margin]`: below the lower stop `F = max(0, k δ − c ẋ)`,
/// above the upper one `F = min(0, −k δ − c ẋ)`, δ the penetration.
///
/// The model's domain ends at `[0, stroke]` (the engines report a stroke beyond it, to 1e-9 m,
/// as leaving the domain). The published stops sit at the stroke ends with 1e6 N/m, so a run
/// that reaches one leaves the domain at once (and under the largest cylinder force, 92 kN for
/// the published lift, the published stop would let the piston 92 mm past its end).
/// [`EndStops::INSIDE`], the plant's default, keeps the stops inside the domain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EndStops {
    /// Stiffness k, N/m (published 1e6).
    pub stiffness: f64,
    /// Damping c, N·s/m (published 1e3).
    pub damping: f64,
    /// Distance of each stop inside the stroke ends, m (published 0).
    pub margin: f64,
}

impl EndStops {
    /// The published stops: 1e6 N/m, 1e3 N·s/m at `[0, stroke]`.
    pub const PUBLISHED: Self = EndStops { stiffness: 1e6, damping: 1e3, margin: 0.0 };

    /// Stops that act inside the domain: 1e8 N/m, 2e5 N·s/m, 10 mm inside each stroke end
    /// (vdcgen's choice). Under the largest force a cylinder of the published crane can make
    /// (`pS Aa − pR Ab` = 92.1 kN, lift and tilt) the stop yields 0.92 mm; a lift arriving at
    /// 0.35 m/s (the valve wide open against the arm's load) adds `v √(m_eff/k)` ≈ 7.9 mm with
    /// its m_eff ≈ 5.1e4 kg, 8.8 mm in all, inside the 10 mm. For the extension (m_eff ≈
    /// 600 kg) the stop rings at `√(k/m_eff)` ≈ 410 rad/s, ω h = 0.41 at the 1 ms plant step
    /// (RK4 is stable to 2.8), damped at ζ = c/(2√(k m_eff)) ≈ 0.4. A steel end cap would be
    /// stiffer still; 1e8 N/m keeps the stop resolved by the plant step.
    /// [`EndStops::check`] checks the static part for a model.
    pub const INSIDE: Self = EndStops { stiffness: 1e8, damping: 2e5, margin: 0.01 };

    /// The largest static penetration of these stops over `model`'s cylinders under their
    /// largest piston force (`pS Aa − pR Ab` extending, `pS Ab − pR Aa` retracting), m, and
    /// whether it stays inside the margin (so a stop holding a cylinder at full pressure keeps
    /// the stroke inside the domain).
    pub fn check(&self, model: &Model) -> Option<(f64, bool)> {
        let h = model.hydraulics?;
        let (ps, pr) = (h.supply_pressure, h.return_pressure);
        let worst = model
            .cylinders
            .iter()
            .map(|c| {
                let (aa, ab) = (c.piston_area(), c.annulus_area());
                (ps * aa - pr * ab).max(ps * ab - pr * aa) / self.stiffness
            })
            .fold(0.0, f64::max);
        Some((worst, worst < self.margin))
    }

    /// The stop force at stroke `s` (of `stroke`) and stroke rate `v`, N.
    pub(super) fn force(&self, s: f64, v: f64, stroke: f64) -> f64 {
        let (lo, hi) = (self.margin, stroke - self.margin);
        if s < lo {
            (self.stiffness * (lo - s) - self.damping * v).max(0.0)
        } else if s > hi {
            (-self.stiffness * (s - hi) - self.damping * v).min(0.0)
        } else {
            0.0
        }
    }
}

/// What the plant simulates, beyond the model file.
#[derive(Debug, Clone, PartialEq)]
pub struct PlantOptions {
    /// The controller's sample time T, s: the valve command and the friction states change at
    /// its ticks (the model's `controller.sample_time`, 1e-3 s published).
    pub sample_time: f64,
    /// The model file's cylinder friction (`friction:`); false = none.
    pub friction: bool,
    /// Viscous damping of each coordinate's own joint, N·m·s/rad or N·s/m (the joint
    /// `q = offset + sign θ` of a triangle or drive, or the slide); empty = none (the default).
    pub damping: Vec<f64>,
    /// Viscous damping of each cylinder's passive triangle joints `[q_cylinder, q_tip]` (the
    /// cylinder's angle at its pivot and the rod's angle at the tip, `qi1`, `qi2`),
    /// N·m·s/rad; empty = none. A prismatic cylinder has no passive joints: its entry must be 0.
    /// [`PlantOptions::model_damping`] sets the model file's values.
    pub passive_damping: Vec<[f64; 2]>,
    /// Stroke end stops.
    pub end_stops: EndStops,
    /// The chamber pressure limit.
    pub pressure_limit: PressureLimit,
    /// The valve command's hold.
    pub hold: Hold,
    /// Rate limit of the valve command, 1/s (published 100).
    pub rate_limit: f64,
    /// Coordinates held fixed (θ̇ = θ̈ = 0), e.g. to study one degree of freedom; empty = none.
    /// Any non-empty list (even all false) takes the mass-matrix path `M θ̈ = Jᵀ a − h + Q`
    /// instead of the engine's forward dynamics.
    pub frozen: Vec<bool>,
}

impl PlantOptions {
    /// The published plant for `model`: its sample time, friction on, no joint damping, end
    /// stops inside the domain ([`EndStops::INSIDE`]), pressures clamped, first-order hold,
    /// rate limit 100 s⁻¹.
    pub fn published(model: &Model) -> Self {
        PlantOptions {
            sample_time: model.controller.sample_time,
            friction: true,
            damping: Vec::new(),
            passive_damping: Vec::new(),
            end_stops: EndStops::INSIDE,
            pressure_limit: PressureLimit::Clamp,
            hold: Hold::FirstOrder,
            rate_limit: 100.0,
            frozen: Vec::new(),
        }
    }

    /// Sets the model file's joint damping, its `joint_damping:` section (what `vdcgen
    /// simulate --damping` does): [`Model::joint_damping`]'s value at each coordinate's own
    /// joint and at each triangle's passive joints. model.yaml gives vdc-control.md §3.5's:
    /// 0.1 N·m·s/rad at θ1, q11, q12, q21, q22 and 0.1 N·m/(deg/s) = 5.73 N·m·s/rad at θ2.
    ///
    /// A model without the section is [`PlantError::NoJointDamping`], and the options are left
    /// as they were: vdcgen does not invent damping the model does not state.
    pub fn model_damping(&mut self, model: &Model) -> Result<(), PlantError> {
        let d = model.joint_damping.as_ref().ok_or_else(|| PlantError::NoJointDamping(model.name.clone()))?;
        self.damping = d.coordinates.clone();
        self.passive_damping = d.passive.clone();
        Ok(())
    }
}
