//! The VDC recursion of the seed notes, written once over any [`Scalar`].
//!
//! [`solve`] runs, in order:
//! 1. [`closure`]: the loop closure of every cylinder triangle (seed eqs. 1–7, 27–33 and their
//!    second derivatives), giving strokes and passive joint angles;
//! 2. [`kinematics`]: the velocity `V` of every frame and its time derivative, forward from the
//!    base (eqs. 18–21, 24, 34–35, 38–39, 41–42, 45), with gravity carried into every frame;
//! 3. [`dynamics`]: the net force `F*` of every body (eqs. 13–17, 22–23, 25–26, 36–37, 40, 43–44,
//!    46), the force recursion from the end effector to the base, the cylinder forces.
//!
//! [`Mechanism`] holds the model's numbers in the scalar type (literals for the generator,
//! precomputed `f64` for the evaluator); [`Workspace`] holds every intermediate and result, sized
//! once per model so an evaluation allocates nothing.

pub mod closure;
pub mod derivatives;
pub mod domain;
pub mod dynamics;
pub mod kinematics;
pub mod regressor;

use crate::model::four_bar::{Closed, FourBarGeometry};
use crate::model::{Joint, Model, RevoluteSegment, VarId};
use crate::scalar::Scalar;
use crate::spatial::{Force, Motion};
use nalgebra::{Matrix3, Vector3};

/// A frame's constant data in the scalar type.
#[derive(Debug, Clone)]
pub struct FrameData<S: Scalar> {
    /// Parent index; `None` for the base (parent: the world).
    pub parent: Option<usize>,
    /// Constant translation in the parent.
    pub translation: Vector3<S>,
    /// Constant rotation parent→frame.
    pub rotation: Matrix3<S>,
    /// How it moves.
    pub joint: Joint,
    /// Whether `rotation` is exactly the identity (a revolute frame then skips `R0·Rz(q)`).
    pub identity: bool,
}

/// A body's inertial data in the scalar type.
#[derive(Debug, Clone)]
pub struct BodyData<S: Scalar> {
    /// Frame index.
    pub frame: usize,
    /// Mass.
    pub mass: S,
    /// Centre of mass in the frame.
    pub com: Vector3<S>,
    /// Inertia about the centre of mass, frame axes.
    pub inertia: Matrix3<S>,
}

/// A cylinder triangle's constants in the scalar type.
#[derive(Debug, Clone)]
pub struct TriangleData<S: Scalar> {
    /// Coordinate index of θ.
    pub coordinate: usize,
    /// `q = offset + sign·θ`.
    pub offset: S,
    /// +1 or −1.
    pub sign: S,
    /// `Li`.
    pub pivot_to_joint: S,
    /// `Li1`.
    pub joint_to_tip: S,
    /// `xi0`.
    pub dead_length: S,
    /// Cylinder index (of the reported force).
    pub cylinder: usize,
    /// `Bi1`, `Tci`, `Bi3`, `Bi4` frame indices.
    pub joint: usize,
    /// `Tci`.
    pub tip: usize,
    /// `Bi3`.
    pub cylinder_frame: usize,
    /// `Bi4`.
    pub rod_frame: usize,
    /// `qi`, the link's joint angle.
    pub q: VarId,
    /// `qi1`, the cylinder's angle at the pivot.
    pub q_cylinder: VarId,
    /// `qi2`, the rod's angle to the link at the tip.
    pub q_tip: VarId,
    /// `xi`, the cylinder stroke.
    pub stroke: VarId,
    /// The assembly branch of home, the sign of `sin qi` (a domain check, not arithmetic).
    pub branch: f64,
    /// The four-bar linkage the triangle turns, if any: then `offset` and `sign` give the output
    /// joint's angle, `joint` is the rocker's frame and `q` the rocker angle.
    pub four_bar: Option<FourBarData<S>>,
}

/// A four-bar linkage's constants in the scalar type ([`crate::model::four_bar`]).
#[derive(Debug, Clone)]
pub struct FourBarData<S: Scalar> {
    /// The linkage's lengths in the triangle's base frame.
    pub geometry: FourBarGeometry<S>,
    /// The output joint's frame.
    pub output_frame: usize,
    /// The coupler's frame (a child of the rocker's, at the shared pin).
    pub coupler_frame: usize,
    /// The output joint's angle.
    pub q_output: VarId,
    /// The coupler's angle to the rocker.
    pub q_coupler: VarId,
}

/// A prismatic segment's indices.
#[derive(Debug, Clone)]
pub struct SlideData {
    /// Coordinate index of the stroke.
    pub coordinate: usize,
    /// Cylinder index.
    pub cylinder: usize,
    /// `Bi5` frame index.
    pub rod_frame: usize,
    /// Stroke variable.
    pub var: VarId,
}

/// A directly driven joint's constants in the scalar type.
#[derive(Debug, Clone)]
pub struct DriveData<S: Scalar> {
    /// Coordinate index of θ.
    pub coordinate: usize,
    /// `q = offset + sign·θ`.
    pub offset: S,
    /// +1 or −1.
    pub sign: S,
    /// Joint frame index.
    pub frame: usize,
    /// Joint variable.
    pub var: VarId,
}

/// The model's numbers in the scalar `S`, in the order the recursion visits them.
#[derive(Debug, Clone)]
pub struct Mechanism<S: Scalar> {
    /// Frames, parents first.
    pub frames: Vec<FrameData<S>>,
    /// Bodies.
    pub bodies: Vec<BodyData<S>>,
    /// Cylinder triangles, base outwards.
    pub triangles: Vec<TriangleData<S>>,
    /// Prismatic segments.
    pub slides: Vec<SlideData>,
    /// Directly driven joints.
    pub drives: Vec<DriveData<S>>,
    /// The seed's `ᵂg` (eq. 16): minus the physical gravity, on the forcing side.
    pub gravity_w: Vector3<S>,
    /// End-effector frame index.
    pub end_effector: usize,
    /// Base frame index (the one frame whose parent is the world).
    pub base: usize,
    /// Number of joint variables.
    pub var_count: usize,
    /// Number of coordinates.
    pub coordinate_count: usize,
    /// Number of cylinders.
    pub cylinder_count: usize,
    /// Stroke of every cylinder in model order, m (a domain bound, not arithmetic).
    pub stroke_limits: Vec<f64>,
}

impl<S: Scalar> Mechanism<S> {
    /// The model's numbers as `S`: [`Scalar::named`] for those the model file writes as a named
    /// constant (see [`Model::named_fields`]), [`Scalar::lit`] for the others.
    pub fn new(model: &Model) -> Self {
        let lit = S::lit;
        let v3 = |v: &Vector3<f64>| Vector3::new(lit(v.x), lit(v.y), lit(v.z));
        let m3 = |m: &Matrix3<f64>| Matrix3::from_fn(|i, j| lit(m[(i, j)]));
        let named = |path: &str, v: f64| match model.named_fields.get(path) {
            Some(name) => S::named(v, name),
            None => S::lit(v),
        };
        let paths: Vec<TrianglePaths> =
            model.structures.iter().enumerate().map(|(k, s)| TrianglePaths::new(k, &s.revolute)).collect();
        // The segment's frames carry its lengths: `Bi1` at `Li`, `Tci` at `Li1`, `Bi4` at `lc0i`.
        let mut translation_x: Vec<Option<&str>> = vec![None; model.frames.len()];
        for (s, p) in model.structures.iter().zip(&paths) {
            let r = &s.revolute;
            translation_x[r.joint.0] = Some(&p.pivot_to_joint);
            translation_x[r.tip.0] = Some(&p.joint_to_tip);
            translation_x[r.rod_frame.0] = Some(&p.rod_offset);
            if let Some(fb) = &r.four_bar {
                translation_x[fb.coupler_frame.0] = Some(&p.joint_to_tip);
            }
        }
        let frames = model
            .frames
            .iter()
            .zip(translation_x)
            .map(|(f, x_path)| {
                let t = &f.translation;
                let mut translation = Vector3::from_fn(|i, _| match &f.translation_names[i] {
                    Some(name) => S::named(t[i], name),
                    None => lit(t[i]),
                });
                if let Some(path) = x_path {
                    translation.x = named(path, f.translation.x);
                }
                FrameData {
                    parent: f.parent.map(|p| p.0),
                    translation,
                    rotation: m3(&f.rotation),
                    joint: f.joint,
                    identity: f.rotation == Matrix3::identity(),
                }
            })
            .collect();
        let bodies = model
            .bodies
            .iter()
            .map(|b| BodyData {
                frame: b.frame.0,
                mass: b.names.mass.as_ref().map_or_else(|| lit(b.mass), |n| S::named(b.mass, n)),
                com: Vector3::from_fn(|i, _| match &b.names.com[i] {
                    Some(name) => S::named(b.com[i], name),
                    None => lit(b.com[i]),
                }),
                inertia: m3(&b.inertia),
            })
            .collect();
        let triangles = model
            .structures
            .iter()
            .zip(&paths)
            .map(|(s, p)| {
                let r = &s.revolute;
                TriangleData {
                    coordinate: r.coordinate,
                    offset: lit(r.offset),
                    sign: lit(r.sign),
                    pivot_to_joint: named(&p.pivot_to_joint, r.pivot_to_joint),
                    joint_to_tip: named(&p.joint_to_tip, r.joint_to_tip),
                    dead_length: named(&p.dead_length, r.dead_length),
                    cylinder: r.cylinder,
                    joint: r.joint.0,
                    tip: r.tip.0,
                    cylinder_frame: r.cylinder_frame.0,
                    rod_frame: r.rod_frame.0,
                    q: r.q,
                    q_cylinder: r.q_cylinder,
                    q_tip: r.q_tip,
                    stroke: r.stroke,
                    branch: r.branch(model.coordinates[r.coordinate].home),
                    four_bar: r.four_bar.as_ref().map(|fb| {
                        let pair = |field: &str, v: [f64; 2]| {
                            [0, 1].map(|i| named(&format!("{}.four_bar.{field}[{i}]", p.segment), v[i]))
                        };
                        FourBarData {
                            geometry: FourBarGeometry {
                                pivot_to_hinge: named(&p.pivot_to_joint, r.pivot_to_joint),
                                rocker_length: named(&p.joint_to_tip, r.joint_to_tip),
                                output_joint: pair("output_joint", fb.output_joint),
                                output_pin: pair("output_pin", fb.output_pin),
                                coupler_length: named(
                                    &format!("{}.four_bar.coupler_length", p.segment),
                                    fb.coupler_length,
                                ),
                                branch: lit(fb.branch),
                            },
                            output_frame: fb.output_frame.0,
                            coupler_frame: fb.coupler_frame.0,
                            q_output: fb.q_output,
                            q_coupler: fb.q_coupler,
                        }
                    }),
                }
            })
            .collect();
        let slides = model
            .structures
            .iter()
            .flat_map(|s| &s.prismatic)
            .map(|p| SlideData {
                coordinate: p.coordinate,
                cylinder: p.cylinder,
                rod_frame: p.rod_frame.0,
                var: p.stroke,
            })
            .collect();
        let drives = model
            .drives
            .iter()
            .map(|d| DriveData {
                coordinate: d.coordinate,
                offset: lit(d.offset),
                sign: lit(d.sign),
                frame: d.frame.0,
                var: d.var,
            })
            .collect();
        let g = -model.gravity;
        Mechanism {
            drives,
            frames,
            bodies,
            triangles,
            slides,
            gravity_w: v3(&g),
            end_effector: model.end_effector.0,
            base: model.frames.iter().position(|f| f.parent.is_none()).unwrap_or(0),
            var_count: model.var_count,
            coordinate_count: model.coordinates.len(),
            cylinder_count: model.cylinders.len(),
            stroke_limits: model.cylinders.iter().map(|c| c.stroke).collect(),
        }
    }
}

/// Where a triangle's lengths are written in the model file (the field paths of
/// [`Model::named_fields`]): the numbers the generated code names after the model's constants.
struct TrianglePaths {
    /// `structures[k].revolute`.
    segment: String,
    pivot_to_joint: String,
    joint_to_tip: String,
    dead_length: String,
    rod_offset: String,
}

impl TrianglePaths {
    /// The paths of structure `k`'s revolute segment `r`.
    fn new(k: usize, r: &RevoluteSegment) -> Self {
        let (p, c) = (format!("structures[{k}].revolute"), format!("cylinders[{}]", r.cylinder));
        TrianglePaths {
            segment: p.clone(),
            pivot_to_joint: format!("{p}.pivot_to_joint"),
            joint_to_tip: format!("{p}.joint_to_tip"),
            dead_length: format!("{c}.dead_length"),
            rod_offset: format!("{c}.rod_offset"),
        }
    }
}

impl<S: Scalar> Mechanism<S> {
    /// Replaces the inertial parameters of the model's runtime bodies (`bodies`, indices into
    /// [`Mechanism::bodies`]) with `values`: [`crate::model::PARAMETERS_PER_BODY`] per body —
    /// mass, centre of mass, inertia by rows.
    pub fn set_body_parameters(&mut self, bodies: &[usize], values: &[S]) {
        self.set_body_parameters_with(bodies, values, |v| v);
    }

    /// [`Mechanism::set_body_parameters`] from values of another scalar, each through `f` (the
    /// dual mechanism of the derivatives takes `f64` parameters as constants).
    pub fn set_body_parameters_with<T: Copy>(&mut self, bodies: &[usize], values: &[T], f: impl Fn(T) -> S) {
        for (&k, p) in bodies.iter().zip(values.chunks_exact(crate::model::PARAMETERS_PER_BODY)) {
            let p: [S; crate::model::PARAMETERS_PER_BODY] = std::array::from_fn(|i| f(p[i]));
            let b = &mut self.bodies[k];
            b.mass = p[0];
            b.com = Vector3::new(p[1], p[2], p[3]);
            b.inertia = Matrix3::new(p[4], p[5], p[6], p[7], p[8], p[9], p[10], p[11], p[12]);
        }
    }
}

/// Position, rate and acceleration of one joint variable, with the cosine and sine of an angle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointState<S: Scalar> {
    /// Value (rad or m).
    pub pos: S,
    /// First time derivative.
    pub vel: S,
    /// Second time derivative.
    pub acc: S,
    /// `cos(pos)` for angles (one for strokes).
    pub cos: S,
    /// `sin(pos)` for angles (zero for strokes).
    pub sin: S,
}

impl<S: Scalar> JointState<S> {
    fn zero() -> Self {
        JointState { pos: S::zero(), vel: S::zero(), acc: S::zero(), cos: S::one(), sin: S::zero() }
    }
}

/// The moment balances of one cylinder triangle (see [`dynamics::backward`]), in rod axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Balance<S: Scalar> {
    /// `M_cyl`: the moment of cylinder and rod about the pivot's z axis (tree sum).
    pub m_cyl: S,
    /// `M_link`: the moment of the link about its joint's z axis (tree sum).
    pub m_link: S,
    /// `fx`: the rod's push on the link along the rod.
    pub fx: S,
    /// `fy`: the rod's push on the link across the rod.
    pub fy: S,
}

impl<S: Scalar> Balance<S> {
    fn zero() -> Self {
        Balance { m_cyl: S::zero(), m_link: S::zero(), fx: S::zero(), fy: S::zero() }
    }
}

/// The inputs of one evaluation.
#[derive(Debug, Clone, Copy)]
pub struct Input<'a, S: Scalar> {
    /// Independent coordinates θ (rad, m), in model order.
    pub theta: &'a [S],
    /// Their rates.
    pub theta_dot: &'a [S],
    /// Their accelerations.
    pub theta_ddot: &'a [S],
    /// Wrench the end effector exerts on its environment, at and in the end-effector frame.
    pub wrench: Force<S>,
}

/// Every intermediate and result of [`solve`], indexed like the model.
#[derive(Debug, Clone)]
pub struct Workspace<S: Scalar> {
    /// Joint variables.
    pub vars: Vec<JointState<S>>,
    /// `ᴾR_F` of every frame at this configuration.
    pub rot: Vec<Matrix3<S>>,
    /// `ᴾr_PF` of every frame at this configuration.
    pub trans: Vec<Vector3<S>>,
    /// `ᴬR_W ᵂg` of every frame (eq. 15's gravity term before the mass).
    pub gravity: Vec<Vector3<S>>,
    /// `ᴬV` of every frame.
    pub vel: Vec<Motion<S>>,
    /// `d/dt ᴬV` of every frame.
    pub acc: Vec<Motion<S>>,
    /// World rotation `ᵂR_A` of every frame.
    pub world_rot: Vec<Matrix3<S>>,
    /// World position of every frame's origin.
    pub world_pos: Vec<Vector3<S>>,
    /// `ᴬF*` of every body.
    pub body_net: Vec<Force<S>>,
    /// `ᴬF` of every frame: the force its parent side exerts on it (the base's is the reaction).
    pub force: Vec<Force<S>>,
    /// Cylinder forces in model order, N (positive pushes the rod out).
    pub actuator: Vec<S>,
    /// Drive torques in model order, N·m (about the joint's z axis, what the drive exerts on
    /// the frame it turns).
    pub torque: Vec<S>,
    /// Cylinder strokes in model order: value, rate, acceleration.
    pub stroke: Vec<JointState<S>>,
    /// Pivot-to-tip length `xi + xi0` of triangle cylinders, in model order (zero for others).
    pub length: Vec<S>,
    /// The moment balances of every triangle, in [`Mechanism::triangles`] order.
    pub balance: Vec<Balance<S>>,
    /// The closed four-bar of every triangle that turns one (unused for the others), in
    /// [`Mechanism::triangles`] order.
    pub four_bar: Vec<Closed<S>>,
    /// The force `(gx, gy)` the output link exerts on the coupler at the output pin, in coupler
    /// axes, of every triangle that turns a four-bar (zero for the others).
    pub coupler: Vec<[S; 2]>,
}

impl<S: Scalar> Workspace<S> {
    /// A workspace sized for `mech`.
    pub fn new(mech: &Mechanism<S>) -> Self {
        let n = mech.frames.len();
        Workspace {
            vars: vec![JointState::zero(); mech.var_count],
            rot: vec![Matrix3::identity(); n],
            trans: vec![Vector3::zeros(); n],
            gravity: vec![Vector3::zeros(); n],
            vel: vec![Motion::zero(); n],
            acc: vec![Motion::zero(); n],
            world_rot: vec![Matrix3::identity(); n],
            world_pos: vec![Vector3::zeros(); n],
            body_net: vec![Force::zero(); mech.bodies.len()],
            force: vec![Force::zero(); n],
            actuator: vec![S::zero(); mech.cylinder_count],
            torque: vec![S::zero(); mech.drives.len()],
            stroke: vec![JointState::zero(); mech.cylinder_count],
            length: vec![S::zero(); mech.cylinder_count],
            balance: vec![Balance::zero(); mech.triangles.len()],
            four_bar: vec![closed_zero(); mech.triangles.len()],
            coupler: vec![[S::zero(); 2]; mech.triangles.len()],
        }
    }
}

/// A placeholder [`Closed`] (a four-bar at rest with every number zero).
fn closed_zero<S: Scalar>() -> Closed<S> {
    let z = S::zero();
    let angle = crate::model::four_bar::Angle { pos: z, vel: z, acc: z, cos: S::one(), sin: z };
    Closed { rocker: angle, coupler: angle, crank: [z; 2], crank_lever: z, chord2: z }
}

/// Runs the whole recursion: closure, kinematics, net forces, force recursion.
///
/// The required velocity of VDC equals the measured one here; [`dynamics::net_forces`] takes
/// them separately for control laws that need `M V̇_r + C(ω) V_r + G`.
pub fn solve<S: Scalar>(mech: &Mechanism<S>, input: &Input<'_, S>, ws: &mut Workspace<S>) {
    closure::close_loops(mech, input, ws);
    kinematics::forward(mech, ws);
    dynamics::net_forces(mech, ws, None);
    dynamics::backward(mech, input.wrench, ws);
}

/// The ground's reaction on the base, in world coordinates about the world origin
/// (`ᵂU_Bc ᴮᶜF` of the base frame's force).
pub fn base_reaction<S: Scalar>(mech: &Mechanism<S>, ws: &Workspace<S>) -> Force<S> {
    let b = mech.base;
    ws.force[b].to_parent(&ws.rot[b], &ws.trans[b])
}
