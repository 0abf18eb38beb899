//! The manipulator model: the file format ([`schema`]), its constant expressions ([`expr`]),
//! and the resolved, checked [`Model`] that the recursion reads.
//!
//! A [`Model`] is immutable after loading. Frames are stored in topological order (every
//! parent before its children) so the forward (velocity) pass is a plain loop and the backward
//! (force) pass the same loop reversed.

mod bodies;
mod constants;
mod context;
pub mod controller;
mod coordinates;
mod cylinders;
pub mod error;
pub mod expr;
mod fingerprint;
pub mod four_bar;
mod frames;
mod joint_damping;
mod locate;
mod motion;
mod names;
mod physics_checks;
mod resolve;
pub mod schema;
mod segments;
mod show;
mod suggest;
mod triangle;
mod values;
pub mod warning;
mod yaml;

pub use controller::{
    Adaptive, BodyControl, CartesianSpec, ControllerSpec, CylinderControl, Friction, RequiredAcceleration,
};
pub use error::{ModelError, ModelErrors};
pub use joint_damping::JointDamping;
pub use suggest::suggest;
pub use warning::ModelWarning;

pub use motion::{Axis, CartesianMotion, MotionKind};

use nalgebra::{Matrix3, Vector3};
use std::f64::consts::PI;
use std::path::Path;

/// Index of a frame in [`Model::frames`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FrameId(pub usize);

/// Index of a joint variable (an angle or a stroke that changes with the configuration).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct VarId(pub usize);

/// How a frame moves relative to its parent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Joint {
    /// Constant translation and rotation.
    Fixed,
    /// Constant translation and rotation, then `Rz(q)` about the new frame's z axis:
    /// `ᴾR_F = rotation·Rz(q)` (the constant rotation is the identity in cylinder triangles).
    Revolute(VarId),
    /// Translation `translation + x·e_x` along the parent's x axis, no rotation.
    Prismatic(VarId),
}

/// A coordinate frame of the model.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Name as written in the model file.
    pub name: String,
    /// Parent frame; `None` for the base, whose parent is the world frame `W`.
    pub parent: Option<FrameId>,
    /// Constant part of `ᴾr_PF`, the origin in the parent frame.
    pub translation: Vector3<f64>,
    /// Constant rotation parent→frame `ᴾR_F` (identity for moving joints).
    pub rotation: Matrix3<f64>,
    /// How the frame moves.
    pub joint: Joint,
    /// The named constant each component of `translation` is written as in the model file, if
    /// it is written as just a constant's name (`translation: [lc3, 0, 0]`): the generated code
    /// prints those by name.
    pub translation_names: [Option<String>; 3],
}

/// A rigid body attached to a frame `{A}`.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Name of the body.
    pub name: String,
    /// Frame `{A}` the inertial data are expressed in.
    pub frame: FrameId,
    /// Mass, kg.
    pub mass: f64,
    /// Centre of mass in `{A}`, m.
    pub com: Vector3<f64>,
    /// Inertia tensor about the centre of mass, in `{A}`'s axes, kg·m².
    pub inertia: Matrix3<f64>,
    /// The named constants `mass` and the components of `com` are written as, if any (see
    /// [`Frame::translation_names`]).
    pub names: BodyNames,
}

/// The named constants a body's numbers are written as in the model file.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BodyNames {
    /// Of the mass.
    pub mass: Option<String>,
    /// Of each component of the centre of mass.
    pub com: [Option<String>; 3],
}

/// A linear hydraulic cylinder, or [`Cylinder::count`] identical ones acting together.
///
/// A pair (or more) sits side by side on the same pin axes, on one valve, its A chambers
/// connected and its B chambers connected: equal pressures, so equal forces, and the recursion
/// sees one actuator whose force is their sum. `bore`, `rod` and `stroke` are one cylinder's;
/// the areas and the plant data (`hose_volumes`, `leakage`, `friction`) are the group's
/// (converted from the model file's per-cylinder values by `Cylinder::grouped`), so that every
/// hydraulic equation of the plant and the controller reads the group as one cylinder.
#[derive(Debug, Clone, PartialEq)]
pub struct Cylinder {
    /// Name of the cylinder.
    pub name: String,
    /// How many identical cylinders act together (1 for a single cylinder).
    pub count: u32,
    /// Piston diameter, m.
    pub bore: f64,
    /// Rod diameter, m.
    pub rod: f64,
    /// Stroke, m.
    pub stroke: f64,
    /// Hose volumes of the A and B sides, m³, when given (of all `count` cylinders).
    pub hose_volumes: Option<[f64; 2]>,
    /// Valve nominal flow, m³/s, when given (the one valve's).
    pub valve_nominal_flow: Option<f64>,
    /// Internal leakage coefficient c_l, m³/(s·Pa), when given (vdc-control.md §3.3; of all
    /// `count` cylinders).
    pub leakage: Option<f64>,
    /// The friction (plant data, vdc-control.md §3.4), when given: of all `count` cylinders,
    /// as a function of their summed force.
    pub friction: Option<Friction>,
}

/// Supply and oil data (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hydraulics {
    /// Supply pressure, Pa.
    pub supply_pressure: f64,
    /// Return pressure, Pa.
    pub return_pressure: f64,
    /// Oil bulk modulus, Pa.
    pub bulk_modulus: f64,
    /// Pressure drop of the valves' nominal flows, Pa.
    pub valve_nominal_pressure_drop: f64,
    /// Valve spool natural frequency, Hz.
    pub valve_bandwidth: f64,
    /// Valve spool damping ratio.
    pub valve_damping: f64,
}

/// One coordinate's part of the reference motion: `home + amplitude·sin(2π f t)` for a
/// [`MotionKind::Position`], the rate `amplitude·sin(2π f t)` integrated from home for a
/// [`MotionKind::Velocity`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sinusoid {
    /// Index into [`Model::coordinates`].
    pub coordinate: usize,
    /// Amplitude, rad or m (a velocity's: rad/s or m/s).
    pub amplitude: f64,
    /// Frequency, Hz.
    pub frequency: f64,
    /// Whether the sine is the coordinate or its rate.
    pub kind: MotionKind,
}

impl Cylinder {
    /// Piston-side (A chamber) area, m², of all `count` cylinders.
    pub fn piston_area(&self) -> f64 {
        f64::from(self.count) * std::f64::consts::FRAC_PI_4 * self.bore * self.bore
    }

    /// Rod-side (B chamber, annulus) area, m², of all `count` cylinders.
    pub fn annulus_area(&self) -> f64 {
        f64::from(self.count) * std::f64::consts::FRAC_PI_4 * (self.bore * self.bore - self.rod * self.rod)
    }

    /// The force of each of the `count` cylinders, N, given the force of all of them (the
    /// recursion's actuator force): equal pressures in connected chambers give equal forces.
    pub fn force_of_each(&self, total: f64) -> f64 {
        total / f64::from(self.count)
    }

    /// `count` identical cylinders as one, from one cylinder's plant data: hose volumes and
    /// leakage add up; of the friction (vdc-control.md §3.4) the Coulomb, bristle and viscous
    /// terms add up (each cylinder slides at the same speed with the same bristle state), and
    /// the static term `F_S·φ_f(F)`, `φ_f(F) = F/(1 + δ|F|)`, of each cylinder's force `F/n`
    /// sums to `n F_S (F/n)/(1 + δ|F|/n) = F_S·F/(1 + (δ/n)|F|)`: `F_S` stays, `δ` becomes `δ/n`.
    pub(crate) fn grouped(mut self) -> Cylinder {
        let n = f64::from(self.count);
        self.hose_volumes = self.hose_volumes.map(|v| v.map(|x| n * x));
        self.leakage = self.leakage.map(|c| n * c);
        if let Some(f) = &mut self.friction {
            // θ_f = [F_C+, F_C−, k0, b+, b−, F_S+, F_S−].
            for p in &mut f.parameters[..5] {
                *p *= n;
            }
            f.softening /= n;
        }
        self
    }
}

/// Whether an independent coordinate is an angle or a length.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CoordinateKind {
    /// An encoder angle θ, rad.
    Angle,
    /// A stroke, m.
    Length,
}

/// An independent (generalized) coordinate.
#[derive(Debug, Clone, PartialEq)]
pub struct Coordinate {
    /// Name as written in the model file.
    pub name: String,
    /// Angle or length.
    pub kind: CoordinateKind,
    /// Value at the home configuration.
    pub home: f64,
    /// The declared allowed range `(min, max)`, when the model file gives one (checked to
    /// contain home and to keep the stroke inside the cylinder).
    pub range: Option<(f64, f64)>,
}

/// A revolute segment: link on a passive joint turned by a cylinder, the triangle
/// pivot `Bci` – joint `Bi1` – rod tip `Tci` (seed, "Manipulator structure 1").
#[derive(Debug, Clone, PartialEq)]
pub struct RevoluteSegment {
    /// Index into [`Model::coordinates`] of θ.
    pub coordinate: usize,
    /// `q = offset + sign·θ`.
    pub offset: f64,
    /// +1 or −1.
    pub sign: f64,
    /// Pivot to joint, `Li`.
    pub pivot_to_joint: f64,
    /// Joint to rod tip, `Li1`.
    pub joint_to_tip: f64,
    /// Pivot to rod tip at zero stroke, `xi0`.
    pub dead_length: f64,
    /// Pivot to rod frame at zero stroke, `lc0i`.
    pub rod_offset: f64,
    /// Index into [`Model::cylinders`].
    pub cylinder: usize,
    /// `Bci`, at the pivot.
    pub base: FrameId,
    /// `Bi1`, the link joint.
    pub joint: FrameId,
    /// `Tci`, the rod-tip pivot on the link.
    pub tip: FrameId,
    /// `Bi3`, the cylinder body.
    pub cylinder_frame: FrameId,
    /// `Bi4`, the rod body.
    pub rod_frame: FrameId,
    /// Joint variables `qi`, `qi1`, `qi2`, `xi`.
    pub q: VarId,
    /// `qi1`, the cylinder's angle at the pivot.
    pub q_cylinder: VarId,
    /// `qi2`, the rod's angle to the link at the tip.
    pub q_tip: VarId,
    /// `xi`, the cylinder stroke.
    pub stroke: VarId,
    /// The four-bar linkage the triangle turns, when it turns a rocker rather than the link
    /// whose angle is the coordinate. Then `offset` and `sign` give the output joint's angle,
    /// `joint` is the rocker's frame and `q` the rocker angle.
    pub four_bar: Option<FourBarLinkage>,
}

/// A four-bar linkage after a revolute segment's triangle ([`four_bar`]): the numbers in the
/// base frame `Bc`'s axes and the linkage's frames and variables.
#[derive(Debug, Clone, PartialEq)]
pub struct FourBarLinkage {
    /// The output joint `J` in `Bc` axes, m.
    pub output_joint: [f64; 2],
    /// The output pin `C` in the output frame's axes, m.
    pub output_pin: [f64; 2],
    /// Shared pin to output pin, m.
    pub coupler_length: f64,
    /// +1 or −1 ([`four_bar::FourBarGeometry::branch`]).
    pub branch: f64,
    /// The output joint frame, child of `Bc`, turned by `q = offset + sign·θ`.
    pub output_frame: FrameId,
    /// The coupler's frame at the shared pin, child of the rocker, turned by `ψ`.
    pub coupler_frame: FrameId,
    /// The output joint's angle `q`.
    pub q_output: VarId,
    /// `ψ`, the coupler's angle to the rocker.
    pub q_coupler: VarId,
}

impl RevoluteSegment {
    /// The triangle's joint angle at the encoder angle θ: `q = offset + sign·θ`, or for a
    /// four-bar the rocker angle the linkage closes at (NaN where it cannot close).
    pub fn joint_angle(&self, theta: f64) -> f64 {
        match &self.four_bar {
            None => self.triangle().joint_angle(theta),
            Some(_) => self.close_four_bar(theta).map_or(f64::NAN, |c| c.rocker.pos),
        }
    }

    /// The cylinder's stroke at the encoder angle θ, from the triangle's law of cosines
    /// (seed eq. 1): `x = √(L² + Lt² + 2 L Lt cos q) − x0`, `q` the [`Self::joint_angle`].
    pub fn stroke_at(&self, theta: f64) -> f64 {
        self.rocker_triangle().stroke_at(self.joint_angle(theta))
    }

    /// The assembly branch at the encoder angle θ: the sign of `sin q` (+1 or −1), `q` the
    /// [`Self::joint_angle`]. A valid configuration is on the branch of home; crossing it passes
    /// a flat, singular triangle.
    pub fn branch(&self, theta: f64) -> f64 {
        self.rocker_triangle().branch(self.joint_angle(theta))
    }

    /// The encoder angles over which the stroke stays inside `[0, stroke]`, on the assembly
    /// branch (the sign of `sin q`) and the turn of `q` of the angle `near` (usually home).
    ///
    /// Where the triangle cannot reach a stroke end, that end of the range is the flat
    /// triangle (`q` a multiple of π) instead. For a four-bar, the interval around `near` over
    /// which, besides, the linkage closes away from both dead centres
    /// ([`four_bar::valid_interval`]).
    pub fn stroke_range(&self, stroke: f64, near: f64) -> (f64, f64) {
        let Some(fb) = &self.four_bar else {
            return self.triangle().stroke_range(stroke, near);
        };
        four_bar::stroke_range(&fb.geometry(self), &self.triangle(), stroke, near)
    }

    /// The four-bar closed at θ (at rest), when the segment has one and it closes.
    pub fn close_four_bar(&self, theta: f64) -> Option<four_bar::Closed<f64>> {
        let fb = self.four_bar.as_ref()?;
        let c = four_bar::close(&fb.geometry(self), self.offset + self.sign * theta, 0.0, 0.0);
        (c.chord2 >= 0.0).then_some(c)
    }

    /// The segment's triangle as numbers (what the validator checked).
    fn triangle(&self) -> triangle::Triangle {
        triangle::Triangle {
            offset: self.offset,
            sign: self.sign,
            pivot_to_joint: self.pivot_to_joint,
            joint_to_tip: self.joint_to_tip,
            dead_length: self.dead_length,
        }
    }

    /// The triangle as a function of its own joint angle (`offset` 0, `sign` 1): the segment's
    /// triangle without a four-bar, the rocker's with one.
    fn rocker_triangle(&self) -> triangle::Triangle {
        triangle::Triangle { offset: 0.0, sign: 1.0, ..self.triangle() }
    }
}

impl FourBarLinkage {
    /// The linkage's numbers, with the rocker of segment `r`.
    pub fn geometry(&self, r: &RevoluteSegment) -> four_bar::FourBarGeometry<f64> {
        four_bar::FourBarGeometry {
            pivot_to_hinge: r.pivot_to_joint,
            rocker_length: r.joint_to_tip,
            output_joint: self.output_joint,
            output_pin: self.output_pin,
            coupler_length: self.coupler_length,
            branch: self.branch,
        }
    }
}

/// `a ∩ b` (just `a` without `b`).
fn intersect(a: (f64, f64), b: Option<(f64, f64)>) -> (f64, f64) {
    match b {
        Some((lo, hi)) => (a.0.max(lo), a.1.min(hi)),
        None => a,
    }
}

/// A prismatic segment: telescopic member pushed by a cylinder.
#[derive(Debug, Clone, PartialEq)]
pub struct PrismaticSegment {
    /// Index into [`Model::coordinates`] of the stroke.
    pub coordinate: usize,
    /// Index into [`Model::cylinders`].
    pub cylinder: usize,
    /// `Pi2`, the cylinder body.
    pub cylinder_frame: FrameId,
    /// `Bi5`, the rod body.
    pub rod_frame: FrameId,
    /// The stroke variable.
    pub stroke: VarId,
}

/// A directly driven revolute joint (slewing base, rotator).
#[derive(Debug, Clone, PartialEq)]
pub struct DriveSegment {
    /// Name of the drive.
    pub name: String,
    /// Index into [`Model::coordinates`].
    pub coordinate: usize,
    /// `q = offset + sign·θ`.
    pub offset: f64,
    /// +1 or −1.
    pub sign: f64,
    /// The joint frame (turned by `Rz(q)`).
    pub frame: FrameId,
    /// The joint variable q.
    pub var: VarId,
}

/// One structure of the series.
#[derive(Debug, Clone, PartialEq)]
pub struct Structure {
    /// Display name.
    pub name: String,
    /// The revolute segment.
    pub revolute: RevoluteSegment,
    /// The prismatic segments (telescopic stages), in series; often none or one.
    pub prismatic: Vec<PrismaticSegment>,
}

/// A resolved, checked model.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// Name of the manipulator.
    pub name: String,
    /// Stable 64-bit hash of everything that affects the numbers (not comments or layout).
    pub fingerprint: u64,
    /// Physical gravitational acceleration in the world frame, m/s².
    pub gravity: Vector3<f64>,
    /// Frames, parents first.
    pub frames: Vec<Frame>,
    /// Bodies.
    pub bodies: Vec<Body>,
    /// Cylinders in model order (the order of the reported forces).
    pub cylinders: Vec<Cylinder>,
    /// Directly driven joints (torques reported in this order, after the cylinder forces).
    pub drives: Vec<DriveSegment>,
    /// Structures, base outwards.
    pub structures: Vec<Structure>,
    /// Independent coordinates in state-vector order.
    pub coordinates: Vec<Coordinate>,
    /// Number of joint variables ([`VarId`] range).
    pub var_count: usize,
    /// Frame of the end-effector wrench.
    pub end_effector: FrameId,
    /// Supply and oil data, when given.
    pub hydraulics: Option<Hydraulics>,
    /// The reference motion (coordinates not listed stay at home).
    pub reference_motion: Vec<Sinusoid>,
    /// The end effector's demonstration path, when the file gives one.
    pub cartesian_motion: Option<CartesianMotion>,
    /// Bodies whose inertial parameters are runtime inputs (indices into `bodies`, in order).
    pub runtime_bodies: Vec<usize>,
    /// The fields written as just a named constant (`pivot_to_joint: L1`): field path, as in
    /// error messages (`structures[0].revolute.pivot_to_joint`), to the constant's name. Not
    /// part of the fingerprint: names do not change the numbers.
    pub named_fields: std::collections::BTreeMap<String, String>,
    /// What is valid but implausible (a bore over 1 m, an angle beyond ±2π, no bodies), in the
    /// order of the file. Not part of the fingerprint: warnings do not change the numbers.
    pub warnings: Vec<ModelWarning>,
    /// The VDC controller's gains, filters and adaptation: the `controller:` section, or
    /// [`ControllerSpec::defaults`] where it says nothing.
    pub controller: ControllerSpec,
    /// The plant's viscous joint damping, the `joint_damping:` section, when given (what
    /// `vdcgen simulate --damping` simulates; the generated code does not use it).
    pub joint_damping: Option<JointDamping>,
}

/// Runtime parameters per runtime body: mass, centre of mass (3), inertia by rows (9).
pub const PARAMETERS_PER_BODY: usize = 13;

impl Model {
    /// The model's values of the runtime parameters, [`PARAMETERS_PER_BODY`] per runtime body:
    /// mass, centre of mass x, y, z, inertia by rows.
    pub fn default_parameters(&self) -> Vec<f64> {
        let mut v = Vec::with_capacity(PARAMETERS_PER_BODY * self.runtime_bodies.len());
        for &k in &self.runtime_bodies {
            let b = &self.bodies[k];
            v.push(b.mass);
            v.extend(b.com.iter());
            v.extend(b.inertia.transpose().iter());
        }
        v
    }

    /// The inverse of [`Model::default_parameters`]: the model with `values` (13 per runtime
    /// body, in [`Model::parameter_names`] order) written into its runtime bodies' mass, centre
    /// of mass and inertia, for what reads the bodies' data rather than an engine (the closed
    /// loop's potential energy of a plant run with other parameters). The fingerprint is kept:
    /// runtime parameters are inputs of the generated code, not part of it. `None` when
    /// `values` does not hold 13 per runtime body.
    pub fn with_parameters(&self, values: &[f64]) -> Option<Model> {
        if values.len() != PARAMETERS_PER_BODY * self.runtime_bodies.len() {
            return None;
        }
        let mut m = self.clone();
        for (&k, p) in self.runtime_bodies.iter().zip(values.chunks_exact(PARAMETERS_PER_BODY)) {
            let b = &mut m.bodies[k];
            b.mass = p[0];
            b.com = Vector3::new(p[1], p[2], p[3]);
            // By rows, as `default_parameters` writes them (the transpose's column order).
            b.inertia = Matrix3::new(p[4], p[5], p[6], p[7], p[8], p[9], p[10], p[11], p[12]);
        }
        Some(m)
    }

    /// Names of the runtime parameters, in [`Model::default_parameters`] order.
    pub fn parameter_names(&self) -> Vec<String> {
        let mut v = Vec::new();
        for &k in &self.runtime_bodies {
            let n = &self.bodies[k].name;
            v.push(format!("{n}.mass"));
            v.extend(["x", "y", "z"].map(|a| format!("{n}.com.{a}")));
            for r in ["x", "y", "z"] {
                v.extend(["x", "y", "z"].map(|c| format!("{n}.inertia.{r}{c}")));
            }
        }
        v
    }
}

impl Model {
    /// Reads and resolves a model file.
    pub fn from_path(path: impl AsRef<Path>) -> Result<Model, ModelErrors> {
        let path = path.as_ref();
        let text = crate::source::read_to_string(path, crate::source::MAX_MODEL_BYTES)
            .map_err(|e| ModelErrors::single(ModelError::io(path.display().to_string(), e.reason())))?;
        Model::from_str_named(&text, &path.display().to_string())
    }

    /// Resolves model text; `file` names it in error messages.
    ///
    /// Every problem found is reported, with line, column, field and what was expected:
    ///
    /// ```
    /// use vdcgen_codegen::model::Model;
    /// let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../model.yaml")).unwrap();
    /// // Make the second body's mass negative, as written in the file.
    /// let mass = Model::from_str_named(&text, "model.yaml").unwrap().bodies[1].mass;
    /// let (good, bad) = (format!("mass: {mass}"), format!("mass: {}", -mass));
    /// let line = 1 + text.lines().position(|l| l.trim() == good).unwrap();
    /// let err = Model::from_str_named(&text.replacen(&good, &bad, 1), "model.yaml").unwrap_err();
    /// assert_eq!(err.0.len(), 1);
    /// let e = &err.0[0];
    /// assert_eq!((e.path.as_str(), e.line), ("bodies[1].mass", Some(line)));
    /// let col = e.column.unwrap();
    /// let found = format!("mass must be positive, found {}", -mass);
    /// assert_eq!(
    ///     err.to_string(),
    ///     format!("error: {found}\n  --> model.yaml:{line}:{col}\n   = field: bodies[1].mass\n   = expected: a mass > 0")
    /// );
    /// ```
    pub fn from_str_named(text: &str, file: &str) -> Result<Model, ModelErrors> {
        resolve::resolve(text, file)
    }

    /// Looks a frame up by name.
    pub fn frame_id(&self, name: &str) -> Option<FrameId> {
        self.frames.iter().position(|f| f.name == name).map(FrameId)
    }

    /// The frame with this id.
    pub fn frame(&self, id: FrameId) -> &Frame {
        &self.frames[id.0]
    }

    /// The same model with a point mass of `mass` kg at the origin of frame `frame` (a
    /// payload held at the end effector, say): one more body, of no inertia about its centre,
    /// and a new fingerprint, so no generated code of the model matches it (the generic
    /// evaluator computes it). The controller's data are left as they were.
    pub fn with_point_mass(&self, name: &str, frame: FrameId, mass: f64) -> Model {
        let mut m = self.clone();
        m.bodies.push(Body {
            name: name.to_string(),
            frame,
            mass,
            com: Vector3::zeros(),
            inertia: Matrix3::zeros(),
            names: BodyNames::default(),
        });
        m.fingerprint = fingerprint::fingerprint(&m);
        m
    }

    /// Home configuration, one value per coordinate.
    pub fn home(&self) -> Vec<f64> {
        self.coordinates.iter().map(|c| c.home).collect()
    }

    /// The cylinder driving each coordinate, in coordinate order (index into `cylinders`);
    /// `None` for a drive's coordinate.
    pub fn coordinate_cylinders(&self) -> Vec<Option<usize>> {
        let mut out = vec![None; self.coordinates.len()];
        for s in &self.structures {
            out[s.revolute.coordinate] = Some(s.revolute.cylinder);
            for p in &s.prismatic {
                out[p.coordinate] = Some(p.cylinder);
            }
        }
        out
    }

    /// The range of each coordinate over which every cylinder stays inside its stroke, on the
    /// assembly branch of the home configuration, intersected with the coordinate's declared
    /// `range` when the model gives one (loading checks that the declared range lies inside
    /// the stroke-feasible one, so then it is exactly the declared range).
    ///
    /// A drive's coordinate has no stroke: its declared range, or a full turn `[−π, π]`.
    pub fn coordinate_ranges(&self) -> Vec<(f64, f64)> {
        let mut out = vec![(0.0, 0.0); self.coordinates.len()];
        for d in &self.drives {
            out[d.coordinate] = self.coordinates[d.coordinate].range.unwrap_or((-PI, PI));
        }
        for s in &self.structures {
            let r = &s.revolute;
            let c = &self.coordinates[r.coordinate];
            let feasible = r.stroke_range(self.cylinders[r.cylinder].stroke, c.home);
            out[r.coordinate] = intersect(feasible, c.range);
            for p in &s.prismatic {
                let c = &self.coordinates[p.coordinate];
                out[p.coordinate] = intersect((0.0, self.cylinders[p.cylinder].stroke), c.range);
            }
        }
        out
    }
}
