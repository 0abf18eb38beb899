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

mod controller;
pub use controller::{
    Adaptation, BodiesControl, BodyOverride, Cartesian, Controller, Cutoff, CylinderControl,
    CylinderFriction, FrictionAdaptation, JointGain, RequiredAcceleration,
};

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
    /// Identical cylinders side by side on the same pins' axis, on one valve with their
    /// chambers connected (an excavator's twin boom cylinders): 1 (default) to 8. Every other
    /// field describes one of them.
    #[serde(default)]
    pub count: Option<u32>,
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
    /// Telescopic members pushed by cylinders: one mapping, or a list of stages in series, each
    /// mounted on a frame of the link or of an earlier stage (field paths carry an index only
    /// for the list).
    #[serde(default)]
    pub prismatic: Option<OneOrMany<Prismatic>>,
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
    /// Optional: the triangle turns a passive rocker (its `joint` frame, `joint_to_tip` long)
    /// and a coupler carries the rocker's pin to the output link, whose joint angle is then the
    /// coordinate (`joint_angle`, `home` and `range` are the output link's).
    #[serde(default)]
    pub four_bar: Option<FourBar>,
}

/// A four-bar linkage after a cylinder triangle: pivot `Bc` – rocker hinge – shared pin (the
/// rod tip, the rocker's end and the coupler's start) – output pin – output joint.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FourBar {
    /// The output link's joint `J` in the base frame's axes `[x, y]`, m (the base frame's x axis
    /// points at the rocker hinge).
    pub output_joint: [Num; 2],
    /// The coupler's pin `C` on the output link, in the output joint frame's axes `[x, y]`, m.
    pub output_pin: [Num; 2],
    /// Shared pin to output pin, m.
    pub coupler_length: Num,
    /// The assembly branch: +1 when the shared pin lies to the left of the line from the rocker
    /// hinge to the output pin (counter-clockwise about z), −1 to the right.
    pub branch: Num,
    /// Names of the linkage's new frames.
    pub frames: FourBarFrames,
}

/// Frame names of a four-bar linkage.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FourBarFrames {
    /// New frame of the coupler at the shared pin, x axis towards the output pin.
    pub coupler: String,
    /// New frame at the output joint, rotated by `q = offset + sign·θ` from the base frame's
    /// axes.
    pub output: String,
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

/// One value written alone, or a list of them: `gain: 5` or `gain: [5, 5, 5, 1, 1, 1]`
/// ([`PerItem`]); one prismatic segment's mapping or a list of stages in series.
#[derive(Debug, Clone, PartialEq)]
pub enum OneOrMany<T> {
    /// Written alone.
    One(T),
    /// Written as a list.
    Many(Vec<T>),
}

impl<T> OneOrMany<T> {
    /// The values, one or many.
    pub fn as_slice(&self) -> &[T] {
        match self {
            OneOrMany::One(one) => std::slice::from_ref(one),
            OneOrMany::Many(many) => many,
        }
    }

    /// Whether the values were written as a list (their field paths then carry an index).
    pub fn is_list(&self) -> bool {
        matches!(self, OneOrMany::Many(_))
    }
}

/// How the single value of a [`OneOrMany`] is written.
pub trait Single {
    /// What a value of neither form is reported against: serde's `expected …`.
    const EXPECTING: &'static str;
    /// A mapping (a prismatic segment), rather than a number or an expression string.
    const MAPPING: bool;
}

/// A number for every element, or a list with one per element; the resolver checks the list's
/// length.
pub type PerItem = OneOrMany<Num>;

impl Single for Num {
    const EXPECTING: &'static str = "a number for all elements, or a list with one number per element";
    const MAPPING: bool = false;
}

impl Single for Prismatic {
    const EXPECTING: &'static str = "a prismatic segment (a mapping) or a list of them";
    const MAPPING: bool = true;
}

/// Reads either form. A value of the other shape (a list for a mapping, a boolean, …) is refused
/// with serde's own `invalid type` error against [`Single::EXPECTING`], as a visitor without
/// that method refuses it, so the messages name this field and its line.
impl<'de, T: Single + Deserialize<'de>> Deserialize<'de> for OneOrMany<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::{Error, IntoDeserializer, Unexpected};
        struct V<T>(std::marker::PhantomData<T>);
        impl<T> V<T> {
            /// The one scalar `v` as a `T`, or the refusal of `unexpected` where `T` is a mapping.
            fn scalar<'de, E: Error, X: IntoDeserializer<'de, E>>(
                &self,
                v: X,
                unexpected: Unexpected<'_>,
            ) -> Result<OneOrMany<T>, E>
            where
                T: Single + Deserialize<'de>,
            {
                if T::MAPPING {
                    Err(E::invalid_type(unexpected, self))
                } else {
                    T::deserialize(v.into_deserializer()).map(OneOrMany::One)
                }
            }
        }
        impl<'de, T: Single + Deserialize<'de>> Visitor<'de> for V<T> {
            type Value = OneOrMany<T>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(T::EXPECTING)
            }
            fn visit_f64<E: Error>(self, v: f64) -> Result<OneOrMany<T>, E> {
                self.scalar(v, Unexpected::Float(v))
            }
            fn visit_i64<E: Error>(self, v: i64) -> Result<OneOrMany<T>, E> {
                self.scalar(v, Unexpected::Signed(v))
            }
            fn visit_u64<E: Error>(self, v: u64) -> Result<OneOrMany<T>, E> {
                self.scalar(v, Unexpected::Unsigned(v))
            }
            fn visit_str<E: Error>(self, v: &str) -> Result<OneOrMany<T>, E> {
                self.scalar(v, Unexpected::Str(v))
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<OneOrMany<T>, A::Error> {
                if T::MAPPING {
                    T::deserialize(MapAccessDeserializer::new(map)).map(OneOrMany::One)
                } else {
                    Err(A::Error::invalid_type(Unexpected::Map, &self))
                }
            }
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<OneOrMany<T>, A::Error> {
                Vec::<T>::deserialize(SeqAccessDeserializer::new(seq)).map(OneOrMany::Many)
            }
        }
        d.deserialize_any(V(std::marker::PhantomData))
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

#[cfg(test)]
mod tests {
    use super::*;

    fn read<T: serde::de::DeserializeOwned>(yaml: &str) -> Result<T, String> {
        serde_yaml::from_str(yaml).map_err(|e| e.to_string())
    }

    /// Both forms of each one-or-many field, and serde's own refusal of every other shape,
    /// against the field's own expectation (so a wrong value is reported where it is written).
    #[test]
    fn one_or_many_reads_either_form_and_refuses_the_rest() {
        assert_eq!(read::<PerItem>("5"), Ok(OneOrMany::One(Num::Value(5.0))));
        assert_eq!(read::<PerItem>("-2"), Ok(OneOrMany::One(Num::Value(-2.0))));
        assert_eq!(read::<PerItem>("0.5"), Ok(OneOrMany::One(Num::Value(0.5))));
        assert_eq!(read::<PerItem>("2 * deg"), Ok(OneOrMany::One(Num::Expr("2 * deg".into()))));
        let list = read::<PerItem>("[1, x]").unwrap();
        assert_eq!(list, OneOrMany::Many(vec![Num::Value(1.0), Num::Expr("x".into())]));
        assert!(list.is_list() && list.as_slice().len() == 2);
        let numbers = "a number for all elements, or a list with one number per element";
        assert_eq!(read::<PerItem>("true"), Err(format!("invalid type: boolean `true`, expected {numbers}")));
        assert_eq!(read::<PerItem>("{a: 1}"), Err(format!("invalid type: map, expected {numbers}")));

        let stage =
            "coordinate: x\nhome: 0.3\ncylinder: c\nmount: { parent: F }\nframes: { cylinder: A, rod: B }";
        let one = read::<OneOrMany<Prismatic>>(stage).unwrap();
        assert!(!one.is_list() && one.as_slice().len() == 1, "{one:?}");
        let many = read::<OneOrMany<Prismatic>>(&format!("- {}", stage.replace('\n', "\n  "))).unwrap();
        assert!(many.is_list() && many.as_slice() == one.as_slice(), "{many:?}");
        let stages = "a prismatic segment (a mapping) or a list of them";
        assert_eq!(
            read::<OneOrMany<Prismatic>>("5"),
            Err(format!("invalid type: integer `5`, expected {stages}"))
        );
        assert_eq!(
            read::<OneOrMany<Prismatic>>("slide"),
            Err(format!("invalid type: string \"slide\", expected {stages}"))
        );
    }
}
