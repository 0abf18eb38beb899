//! The `controller:` section of the model file as written (gains, filters, adaptation) and the
//! cylinders' `friction:`, their numbers one for all or one per element ([`PerItem`]).

use super::{Named, Num, PerItem};
use serde::de::value::MapAccessDeserializer;
use serde::de::{MapAccess, Visitor};
use serde::{Deserialize, Deserializer};
use std::fmt;

/// The visitor methods that read a YAML number as a [`Num`] wrapped by `$wrap`.
macro_rules! visit_num {
    ($value:ty, $wrap:path) => {
        fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<$value, E> {
            Ok($wrap(Num::Value(v)))
        }
        fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<$value, E> {
            Ok($wrap(Num::Value(v as f64)))
        }
        fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<$value, E> {
            Ok($wrap(Num::Value(v as f64)))
        }
    };
}

/// The visitor method that reads a YAML string as an expression [`Num`] wrapped by `$wrap`.
macro_rules! visit_expr {
    ($value:ty, $wrap:path) => {
        fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<$value, E> {
            Ok($wrap(Num::Expr(v.to_string())))
        }
    };
}

/// A cylinder's friction, Zhu & Piedboeuf's model (vdc-control.md §3.4); the parameters default
/// to 0 and the model constants to the published values.
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CylinderFriction {
    /// Coulomb force F_C+ (extending), F_C− (retracting), N, both ≥ 0.
    pub coulomb: Option<[Num; 2]>,
    /// The bristle term k0, N.
    pub stiffness: Option<Num>,
    /// Viscous coefficients b+, b−, N·s/m (the force is φ_v b ẋ), both ≥ 0.
    pub viscous: Option<[Num; 2]>,
    /// Static (standstill) forces F_S+, F_S−, N, both ≥ 0.
    #[serde(rename = "static")]
    pub static_: Option<[Num; 2]>,
    /// Bristle deflection at steady sliding z_ss, m (default 5e-4).
    pub bristle: Option<Num>,
    /// Standstill sharpness δ1, s/m (default 3e4).
    pub standstill: Option<Num>,
    /// Softening δ of φ_f(F) = F/(1 + δ|F|), 1/N (default 1).
    pub softening: Option<Num>,
    /// Viscous scale φ_v (default 5).
    pub viscous_scale: Option<Num>,
    /// Rate of the speed filter of the standstill switch, 1/s (default 10).
    pub standstill_filter: Option<Num>,
}

/// The `controller:` section: every field optional, defaults = the published values
/// (vdc-control.md §4).
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Controller {
    /// Sample time T, s.
    pub sample_time: Option<Num>,
    /// λ of the joint mode, 1/s: a number for every coordinate, or a mapping by coordinate name.
    pub joint_gain: Option<JointGain>,
    /// The Cartesian mode.
    pub cartesian: Option<Cartesian>,
    /// Cutoff of the θ and pressure low-pass, Hz, or `off`.
    pub input_filter: Option<Cutoff>,
    /// `analytic`, or `{ difference: cutoff_hz }` (the published two-sample difference).
    pub required_acceleration: Option<RequiredAcceleration>,
    /// Cutoff of the ḟ_p,r difference filter, Hz.
    pub force_rate_filter: Option<Num>,
    /// `false` freezes every estimate at its initial value.
    pub adapt: Option<bool>,
    /// The bodies' gains and adaptation.
    pub bodies: Option<BodiesControl>,
    /// Per cylinder (by name): actuator-level gains and adaptation.
    pub cylinders: Named<CylinderControl>,
}

/// λ: one number for all coordinates or a mapping by coordinate name.
#[derive(Debug, Clone, PartialEq)]
pub enum JointGain {
    /// Every coordinate.
    All(Num),
    /// The coordinates named (the others keep the default).
    Named(Named<Num>),
}

impl<'de> Deserialize<'de> for JointGain {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = JointGain;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a gain for every coordinate, or a mapping from coordinate names to gains")
            }
            visit_num!(JointGain, JointGain::All);
            visit_expr!(JointGain, JointGain::All);
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<JointGain, A::Error> {
                Named::<Num>::deserialize(MapAccessDeserializer::new(map)).map(JointGain::Named)
            }
        }
        d.deserialize_any(V)
    }
}

/// The Cartesian mode's gains, axes and damping.
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Cartesian {
    /// λ_X, λ_Y, λ_Z, 1/s: one number or `[x, y, z]`.
    pub gain: Option<PerItem>,
    /// The controlled world axes, from `x`, `y`, `z`.
    pub axes: Option<Vec<String>>,
    /// Damped-least-squares damping μ, m (0: the pseudo-inverse).
    pub damping: Option<Num>,
}

/// A filter cutoff in Hz, or `off`.
#[derive(Debug, Clone, PartialEq)]
pub enum Cutoff {
    /// The cutoff, Hz.
    Hz(Num),
    /// No filter.
    Off,
}

impl<'de> Deserialize<'de> for Cutoff {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Cutoff;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a cutoff frequency in Hz, or `off`")
            }
            visit_num!(Cutoff, Cutoff::Hz);
            fn visit_bool<E: serde::de::Error>(self, v: bool) -> Result<Cutoff, E> {
                if v {
                    Err(E::invalid_value(serde::de::Unexpected::Bool(v), &self))
                } else {
                    Ok(Cutoff::Off)
                }
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Cutoff, E> {
                Ok(if v.trim() == "off" { Cutoff::Off } else { Cutoff::Hz(Num::Expr(v.to_string())) })
            }
        }
        d.deserialize_any(V)
    }
}

/// How dV_r/dt is formed: `analytic` or `{ difference: cutoff_hz }`.
#[derive(Debug, Clone, PartialEq)]
pub enum RequiredAcceleration {
    /// Exactly, through the recursion.
    Analytic,
    /// The published two-sample difference, low-passed at this cutoff, Hz.
    Difference(Num),
}

/// The mapping form of [`RequiredAcceleration::Difference`].
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DifferenceForm {
    difference: Num,
}

impl<'de> Deserialize<'de> for RequiredAcceleration {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = RequiredAcceleration;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("`analytic`, or `{ difference: cutoff_hz }`")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<RequiredAcceleration, E> {
                if v.trim() == "analytic" {
                    Ok(RequiredAcceleration::Analytic)
                } else {
                    Err(E::invalid_value(serde::de::Unexpected::Str(v), &self))
                }
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<RequiredAcceleration, A::Error> {
                DifferenceForm::deserialize(MapAccessDeserializer::new(map))
                    .map(|f| RequiredAcceleration::Difference(f.difference))
            }
        }
        d.deserialize_any(V)
    }
}

/// The bodies' gains and adaptation, for all, with per-body overrides.
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BodiesControl {
    /// The diagonal of K_A: one number or six (f; m).
    pub gain: Option<PerItem>,
    /// ρ_A: one number or 13.
    pub rate: Option<PerItem>,
    /// `[lower, upper]` factors of θ_true (ends swapped where θ_true < 0), each one number or 13.
    pub bounds: Option<[PerItem; 2]>,
    /// θ̂(0) as a factor of θ_true: one number or 13.
    pub initial: Option<PerItem>,
    /// Per body (by name): the same fields, replacing the ones above for that body.
    pub overrides: Named<BodyOverride>,
}

/// One body's gains and adaptation (see [`BodiesControl`]).
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BodyOverride {
    /// The diagonal of K_A.
    pub gain: Option<PerItem>,
    /// ρ_A.
    pub rate: Option<PerItem>,
    /// `[lower, upper]` factors of θ_true.
    pub bounds: Option<[PerItem; 2]>,
    /// θ̂(0), a factor of θ_true.
    pub initial: Option<PerItem>,
}

/// One cylinder's actuator-level gains and adaptation (vdc-control.md §2.6).
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CylinderControl {
    /// k_x, m.
    pub position_gain: Option<Num>,
    /// k_f, m²/(s·N).
    pub force_gain: Option<Num>,
    /// θ_d = [1/β, Aa, Ab, c_l]: factors of the true values.
    pub hydraulic: Option<Adaptation>,
    /// θ_v = [cp1, cn1, cp2, cn2]: `initial` a factor of the true values, `bounds` factors of
    /// the initial estimate.
    pub valve: Option<Adaptation>,
    /// θ_f: `initial` a factor of the cylinder's friction, `lower` and `upper` absolute.
    pub friction: Option<FrictionAdaptation>,
    /// Whether the estimated friction is compensated (default: when the cylinder has friction).
    pub friction_compensation: Option<bool>,
}

/// An adaptive parameter vector given by factors.
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Adaptation {
    /// θ̂(0) as a factor: one number or one per parameter.
    pub initial: Option<PerItem>,
    /// `[lower, upper]` factors, each one number or one per parameter.
    pub bounds: Option<[PerItem; 2]>,
    /// ρ: one number or one per parameter.
    pub rate: Option<PerItem>,
}

/// The friction estimate: initial factor and absolute bounds.
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FrictionAdaptation {
    /// θ̂_f(0) as a factor of the cylinder's friction: one number or seven.
    pub initial: Option<PerItem>,
    /// θ_f⁻, absolute (N, N, N, N·s/m, N·s/m, N, N): one number or seven.
    pub lower: Option<PerItem>,
    /// θ_f⁺, absolute: one number or seven.
    pub upper: Option<PerItem>,
    /// ρ_f: one number or seven.
    pub rate: Option<PerItem>,
}
