//! The model file as written: the serde mirror of `model.yaml`.
//!
//! Nothing here is checked beyond its YAML shape; the resolver (`resolve.rs`) turns it into a
//! [`super::Model`], evaluating expressions and checking references. Every struct rejects
//! unknown fields so that a misspelt key is an error, not a silently ignored value.
//! Fields added later (new segment kinds, options) must be optional, so existing files keep
//! working.
//!
//! Names of frames, bodies, cylinders, coordinates and structures become identifiers of
//! generated code: each must be accepted by [`crate::ident::check`] (an ASCII letter, then
//! ASCII letters, digits and `_`, not a Rust keyword) and be unique within its kind ignoring
//! ASCII case. The model's `name` appears in string literals and comments: at most 80
//! characters, no control characters, quotes or backslashes.

use serde::de::value::{MapAccessDeserializer, SeqAccessDeserializer};
use serde::de::{MapAccess, SeqAccess, Visitor};
use serde::{Deserialize, Deserializer};
use std::fmt;

/// A scalar as written: a YAML number or an expression string such as `"atan2(374.261, 935)"`.
///
/// Deserialized by hand rather than as an untagged enum, so that a wrong value (a list, a
/// boolean) is reported at its own field and line instead of as "data did not match any
/// variant" at the enclosing mapping.
#[derive(Debug, Clone, PartialEq)]
pub enum Num {
    /// A plain YAML number.
    Value(f64),
    /// An arithmetic expression over constants (see [`super::expr`]).
    Expr(String),
}

/// A 3-vector of scalars, `[x, y, z]`.
pub type Vec3 = [Num; 3];

impl<'de> Deserialize<'de> for Num {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Num;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number or an expression such as `45 * deg`")
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<Num, E> {
                Ok(Num::Value(v))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<Num, E> {
                Ok(Num::Value(v as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<Num, E> {
                Ok(Num::Value(v as f64))
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Num, E> {
                Ok(Num::Expr(v.to_string()))
            }
        }
        d.deserialize_any(V)
    }
}

/// A rotation: a 3×3 matrix given by rows, or one elementary rotation about an axis.
///
/// Deserialized by hand (a list is a matrix, a mapping an axis rotation) so that errors inside
/// either keep their field path and line.
#[derive(Debug, Clone, PartialEq)]
pub enum Rotation {
    /// Rows of the rotation matrix parent→child (columns are the child's axes in the parent).
    Matrix([Vec3; 3]),
    /// One elementary rotation, e.g. `{ z: alpha1 }`.
    Axis(AxisRotation),
}

impl<'de> Deserialize<'de> for Rotation {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Rotation;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a rotation: `{ z: angle }` (or x or y), or a 3×3 matrix given by rows")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Rotation, A::Error> {
                <[Vec3; 3]>::deserialize(SeqAccessDeserializer::new(seq)).map(Rotation::Matrix)
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Rotation, A::Error> {
                AxisRotation::deserialize(MapAccessDeserializer::new(map)).map(Rotation::Axis)
            }
        }
        d.deserialize_any(V)
    }
}

/// An elementary rotation about one coordinate axis of the parent frame, in radians.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisRotation {
    /// Rotation about x.
    pub x: Option<Num>,
    /// Rotation about y.
    pub y: Option<Num>,
    /// Rotation about z.
    pub z: Option<Num>,
}

/// The whole file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelFile {
    /// A short name of the manipulator (shown in outputs and generated headers).
    pub name: String,
    /// Free text describing the model and its sources.
    #[serde(default)]
    pub description: Option<String>,
    /// Named constants, evaluated in dependency order.
    #[serde(default)]
    pub constants: indexmap_like::OrderedMap,
    /// Gravitational acceleration in the world frame, m/s² (physical direction).
    pub gravity: Vec3,
    /// The fixed base: the first structure's base frame and its pose in the world.
    pub base: Base,
    /// Hydraulic cylinders, in the order their forces are reported.
    pub cylinders: Vec<Cylinder>,
    /// Directly driven revolute joints (a slewing base, a rotator): a motor or a slewing
    /// cylinder pair turns the joint, and its torque is an output like a cylinder force.
    #[serde(default)]
    pub drives: Vec<Drive>,
    /// Structures in series, from the base outwards.
    pub structures: Vec<Structure>,
    /// Frames with a constant transform from a parent frame.
    #[serde(default)]
    pub frames: Vec<Frame>,
    /// Rigid bodies attached to frames.
    #[serde(default)]
    pub bodies: Vec<Body>,
    /// The frame where the end-effector wrench acts.
    pub end_effector: String,
    /// Supply and oil data for actuator-level work (pressures from forces).
    #[serde(default)]
    pub hydraulics: Option<Hydraulics>,
    /// The demonstration motion: a sinusoid about home per coordinate.
    #[serde(default)]
    pub reference_motion: Vec<Sinusoid>,
    /// The end effector's demonstration path in world axes (see [`CartesianMotion`]).
    #[serde(default)]
    pub cartesian_motion: Option<CartesianMotion>,
    /// Model values that become inputs of the generated code instead of folded constants.
    #[serde(default)]
    pub runtime_parameters: Option<RuntimeParameters>,

    /// The VDC controller's gains, filters and adaptation (see [`Controller`]); defaults where
    /// absent.
    #[serde(default)]
    pub controller: Option<Controller>,

    /// Viscous joint damping of the plant that `vdcgen simulate --damping` simulates (see
    /// [`JointDamping`]); none where absent.
    #[serde(default)]
    pub joint_damping: Option<JointDamping>,
}

/// The `joint_damping:` section: viscous damping `τ = −c q̇` at the mechanism's joints, plant
/// data for simulation only (vdc-control.md §3.5); the generated code does not use it.
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct JointDamping {
    /// At every revolute joint (each triangle's coordinate joint and its two passive joints,
    /// each drive's joint), N·m·s/rad, ≥ 0 (default 0). Slides get none unless named.
    pub default: Option<Num>,
    /// Per coordinate (by name): the damping of that coordinate's own joint instead of
    /// `default`, N·m·s/rad, or N·s/m for a slide.
    pub coordinates: Named<Num>,
}

/// Which bodies' inertial parameters (mass, centre of mass, inertia) are runtime inputs of the
/// generated code, with the model's values as defaults. The geometry stays folded in.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RuntimeParameters {
    /// Names of the bodies (typically the payload).
    #[serde(default)]
    pub bodies: Vec<String>,
    /// Every body (adaptive control updating all inertial parameters online).
    #[serde(default)]
    pub all_bodies: bool,
}

/// Supply, return and oil properties, and the servo valves' dynamics.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Hydraulics {
    /// Supply pressure, Pa.
    pub supply_pressure: Num,
    /// Return (tank) pressure, Pa.
    pub return_pressure: Num,
    /// Effective bulk modulus of the oil, Pa.
    pub bulk_modulus: Num,
    /// Pressure drop at which valve nominal flows are given, Pa.
    pub valve_nominal_pressure_drop: Num,
    /// Valve spool bandwidth (2nd-order natural frequency), Hz.
    pub valve_bandwidth: Num,
    /// Valve spool damping ratio.
    pub valve_damping: Num,
}

/// One coordinate's sine `amplitude·sin(2π·frequency·t)`: its position about home
/// (`kind: position`, the default), or its rate, integrated from home (`kind: velocity`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sinusoid {
    /// Name of the coordinate.
    pub coordinate: String,
    /// Amplitude, rad or m (a velocity's: rad/s or m/s).
    pub amplitude: Num,
    /// Frequency, Hz.
    pub frequency: Num,
    /// `position` (the default) or `velocity`: what the sine prescribes.
    #[serde(default)]
    pub kind: Option<String>,
}

/// The end effector's path as written: from home through `points` (back to the first when
/// `closed`) to home, `segment_duration` s per leg, quintic legs at rest at both ends.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CartesianMotion {
    /// The points, one coordinate per axis (m), e.g. `[[2.5, 1.0], [3.0, 1.5]]`.
    pub points: Vec<Vec<Num>>,
    /// The world axes the points give, e.g. `[x, y]` (default `[x, y, z]`); the others stay
    /// at home's value.
    #[serde(default)]
    pub axes: Option<Vec<String>>,
    /// Whether the path returns to the first point before going home.
    #[serde(default)]
    pub closed: bool,
    /// Duration of every leg, s.
    pub segment_duration: Num,
}

/// The base frame, fixed in the world.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Base {
    /// Name of the base frame (the first structure's cylinder pivot, `Bc1` in the seed).
    pub frame: String,
    /// Origin of the base frame in the world, m.
    #[serde(default = "zero3")]
    pub translation: Vec3,
    /// Rotation world→base.
    #[serde(default)]
    pub rotation: Option<Rotation>,
}

/// A linear hydraulic cylinder.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Cylinder {
    /// Name used by segments to refer to it.
    pub name: String,
    /// Piston (bore) diameter, m.
    pub bore: Num,
    /// Rod diameter, m.
    pub rod: Num,
    /// Usable stroke, m: the stroke coordinate stays in `[0, stroke]`.
    pub stroke: Num,
    /// Pivot to rod-tip pivot distance at zero stroke, m (`x_i0` of the seed); only for a
    /// cylinder in a revolute segment's triangle.
    #[serde(default)]
    pub dead_length: Option<Num>,
    /// Cylinder pivot to the rod frame at zero stroke, m (`lc0i`); only in a triangle.
    #[serde(default)]
    pub rod_offset: Option<Num>,
    /// Hose volumes of the A (piston) and B (rod) side, m³.
    #[serde(default)]
    pub hose_volumes: Option<[Num; 2]>,
    /// Valve nominal flow at the nominal pressure drop, m³/s.
    #[serde(default)]
    pub valve_nominal_flow: Option<Num>,

    /// Internal leakage coefficient c_l, m³/(s·Pa) (plant data, vdc-control.md §3.3).
    #[serde(default)]
    pub leakage: Option<Num>,
    /// The cylinder's friction (plant data, vdc-control.md §3.4).
    #[serde(default)]
    pub friction: Option<CylinderFriction>,
}

/// One structure: a revolute segment and optionally a prismatic segment after it.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Structure {
    /// Optional display name.
    #[serde(default)]
    pub name: Option<String>,
    /// The link on a passive joint, turned by a cylinder (a closed triangle).
    pub revolute: Revolute,
    /// Telescopic members pushed by cylinders: one mapping, or a list of stages in series.
    #[serde(default)]
    pub prismatic: Stages,
}

/// One prismatic segment (a mapping) or several in series (a list); each stage is mounted on a
/// frame of the link or of an earlier stage.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Stages {
    /// The stages, in order.
    pub stages: Vec<Prismatic>,
    /// Whether they were written as a list (field paths then carry an index).
    pub listed: bool,
}

impl<'de> Deserialize<'de> for Stages {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Stages;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a prismatic segment (a mapping) or a list of them")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Stages, A::Error> {
                let stages = Vec::<Prismatic>::deserialize(SeqAccessDeserializer::new(seq))?;
                Ok(Stages { stages, listed: true })
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Stages, A::Error> {
                let one = Prismatic::deserialize(MapAccessDeserializer::new(map))?;
                Ok(Stages { stages: vec![one], listed: false })
            }
            fn visit_unit<E: serde::de::Error>(self) -> Result<Stages, E> {
                Ok(Stages::default())
            }
        }
        d.deserialize_any(V)
    }
}

/// A revolute segment: the cylinder triangle pivot (`Bci`) – joint (`Bi1`) – rod tip (`Tci`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Revolute {
    /// Name of the independent coordinate (the encoder angle θ, rad).
    pub coordinate: String,
    /// Model joint angle from the encoder angle: `q = offset + sign·θ`.
    pub joint_angle: JointAngle,
    /// θ at the home configuration, rad.
    pub home: Num,
    /// Optional allowed range `[min, max]` of θ, rad: must contain home, and keep the stroke
    /// inside the cylinder on one assembly branch over all of it.
    #[serde(default)]
    pub range: Option<[Num; 2]>,
    /// Cylinder pivot to link joint, m (`Li`, along x of the base frame).
    pub pivot_to_joint: Num,
    /// Link joint to rod-tip pivot, m (`Li1`, along x of the joint frame).
    pub joint_to_tip: Num,
    /// Name of the cylinder in `cylinders`.
    pub cylinder: String,
    /// Names of the segment's frames.
    pub frames: RevoluteFrames,
}

/// A directly driven revolute joint: a new frame on `mount`, rotated by `Rz(q)` about its z
/// axis, `q = offset + sign·θ`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Drive {
    /// Name of the drive (its torque is reported under it).
    pub name: String,
    /// Name of the independent coordinate (the joint angle θ, rad).
    pub coordinate: String,
    /// Joint angle from the coordinate: `q = offset + sign·θ` (default `q = θ`).
    #[serde(default)]
    pub joint_angle: Option<JointAngle>,
    /// θ at the home configuration, rad.
    pub home: Num,
    /// Optional allowed range `[min, max]` of θ, rad.
    #[serde(default)]
    pub range: Option<[Num; 2]>,
    /// Where the joint sits: parent frame, and translation and rotation to the joint frame at
    /// `q = 0`.
    pub mount: Mount,
    /// Name of the new joint frame.
    pub frame: String,
}

/// `q = offset + sign·θ`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointAngle {
    /// Offset, rad.
    pub offset: Num,
    /// +1 or −1.
    #[serde(default = "one")]
    pub sign: Num,
}

/// Frame names of a revolute segment.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RevoluteFrames {
    /// Existing frame at the cylinder pivot, x axis towards the joint (`Bci`).
    pub base: String,
    /// New frame at the link joint, rotated by q (`Bi1`).
    pub joint: String,
    /// New frame on the link at the rod-tip pivot (`Tci`).
    pub tip: String,
    /// New frame of the cylinder body at the pivot, rotated by `qi1` (`Bi3`).
    pub cylinder: String,
    /// New frame of the rod body, `rod_offset + xi` along the cylinder axis (`Bi4`).
    pub rod: String,
}

/// A prismatic segment: a cylinder fixed on the link pushing a rod along its x axis.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Prismatic {
    /// Name of the independent coordinate (the stroke, m).
    pub coordinate: String,
    /// Stroke at the home configuration, m.
    pub home: Num,
    /// Optional allowed range `[min, max]` of the stroke, m: inside `[0, stroke]`, containing
    /// home.
    #[serde(default)]
    pub range: Option<[Num; 2]>,
    /// Name of the cylinder in `cylinders`.
    pub cylinder: String,
    /// Cylinder frame to rod frame at zero stroke, m.
    #[serde(default = "zero")]
    pub stroke_offset: Num,
    /// Where the cylinder frame sits.
    pub mount: Mount,
    /// Names of the segment's frames.
    pub frames: PrismaticFrames,
}

/// A constant transform from an existing parent frame.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mount {
    /// Existing frame the new frame is fixed to.
    pub parent: String,
    /// Origin of the new frame in the parent frame, m.
    #[serde(default = "zero3")]
    pub translation: Vec3,
    /// Rotation parent→new frame.
    #[serde(default)]
    pub rotation: Option<Rotation>,
}

/// Frame names of a prismatic segment.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PrismaticFrames {
    /// New frame of the cylinder body (`Pi2`), placed by `mount`.
    pub cylinder: String,
    /// New frame of the rod body (`Bi5`), `stroke_offset + x` along the cylinder's x axis.
    pub rod: String,
}

/// A frame with a constant transform from its parent.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Frame {
    /// Name of the new frame.
    pub name: String,
    /// Existing frame it is fixed to.
    pub parent: String,
    /// Origin in the parent frame, m.
    #[serde(default = "zero3")]
    pub translation: Vec3,
    /// Rotation parent→frame.
    #[serde(default)]
    pub rotation: Option<Rotation>,
}

/// A rigid body attached to a frame.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Body {
    /// Name of the body.
    pub name: String,
    /// Frame the body is described in (`{A}` of the seed's eqs. 13–15).
    pub frame: String,
    /// Mass, kg.
    pub mass: Num,
    /// Centre of mass in the frame, m (`ᴬr_AB`).
    pub com: Vec3,
    /// Inertia tensor about the centre of mass, in the frame's axes, kg·m² (`[ᴬI]`).
    pub inertia: [Vec3; 3],
}

fn zero() -> Num {
    Num::Value(0.0)
}

fn one() -> Num {
    Num::Value(1.0)
}

fn zero3() -> Vec3 {
    [zero(), zero(), zero()]
}

/// An insertion-ordered map of constant definitions (YAML mapping order kept).
pub mod indexmap_like {
    use super::Num;
    use serde::de::{MapAccess, Visitor};
    use serde::{Deserialize, Deserializer};
    use std::fmt;

    /// Constant definitions in the order they are written.
    #[derive(Debug, Clone, PartialEq, Default)]
    pub struct OrderedMap(pub Vec<(String, Num)>);

    impl<'de> Deserialize<'de> for OrderedMap {
        fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
            struct V;
            impl<'de> Visitor<'de> for V {
                type Value = OrderedMap;
                fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                    f.write_str("a mapping of constant names to numbers or expressions")
                }
                fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<OrderedMap, A::Error> {
                    let mut out = Vec::new();
                    while let Some((k, v)) = map.next_entry::<String, Num>()? {
                        if out.iter().any(|(name, _): &(String, Num)| *name == k) {
                            return Err(serde::de::Error::custom(format!("constant `{k}` is defined twice")));
                        }
                        out.push((k, v));
                    }
                    Ok(OrderedMap(out))
                }
            }
            d.deserialize_map(V)
        }
    }
}

// ---- The VDC controller's section (`controller:`) and the cylinders' friction. ----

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

/// A number for every element, or a list with one per element (`gain: 5` or
/// `gain: [5, 5, 5, 1, 1, 1]`); the resolver checks the list's length.
#[derive(Debug, Clone, PartialEq)]
pub enum PerItem {
    /// One value for all.
    All(Num),
    /// One value per element.
    Each(Vec<Num>),
}

impl<'de> Deserialize<'de> for PerItem {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = PerItem;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number for all elements, or a list with one number per element")
            }
            visit_num!(PerItem, PerItem::All);
            visit_expr!(PerItem, PerItem::All);
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<PerItem, A::Error> {
                Vec::<Num>::deserialize(SeqAccessDeserializer::new(seq)).map(PerItem::Each)
            }
        }
        d.deserialize_any(V)
    }
}

/// A mapping from names (of bodies, cylinders, coordinates) to values, in file order.
#[derive(Debug, Clone, PartialEq)]
pub struct Named<T>(pub Vec<(String, T)>);

impl<T> Default for Named<T> {
    fn default() -> Self {
        Named(Vec::new())
    }
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Named<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<T>(std::marker::PhantomData<T>);
        impl<'de, T: Deserialize<'de>> Visitor<'de> for V<T> {
            type Value = Named<T>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a mapping from names to values")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Named<T>, A::Error> {
                let mut out = Vec::new();
                while let Some((k, v)) = map.next_entry::<String, T>()? {
                    out.push((k, v));
                }
                Ok(Named(out))
            }
            fn visit_unit<E: serde::de::Error>(self) -> Result<Named<T>, E> {
                Ok(Named(Vec::new()))
            }
        }
        d.deserialize_any(V(std::marker::PhantomData))
    }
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
