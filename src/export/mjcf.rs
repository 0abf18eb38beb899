//! MuJoCo's MJCF: the model as a multibody for an independent physics engine and its viewer.
//!
//! The model's frame tree is already a spanning tree of the mechanism (every cylinder triangle
//! and four-bar is cut at its rod tip and its output pin), so it maps one to one:
//!
//! - vdcgen's world frame W is the jointless body `vdcgen.world`, turned so that gravity points
//!   along MuJoCo's −z (MuJoCo's viewer takes z as up);
//! - every frame becomes a `<body>` placed at its **home** pose relative to its parent (from
//!   the generic evaluator's kinematics at home, not a second copy of them), with a `<site>` of
//!   the same name at its origin;
//! - a revolute frame gets a `hinge` about its z axis, a prismatic frame a `slide` along its
//!   parent's x axis (both with `ref` = the home value, so that MuJoCo's `qpos0` is home): the
//!   coordinate's joint is named after the coordinate and its `qpos` *is* the coordinate (axis
//!   `sign·z`, so `q = offset + sign·θ`); a cylinder triangle's pivot hinge and stroke slide,
//!   and a four-bar's rocker and coupler hinges, are passive (`{frame}.pivot`, `{frame}.stroke`,
//!   `{frame}.hinge`), the stroke's `qpos` being the stroke;
//! - every body of the model becomes a jointless child `<body name="{body}.inertia">` of its
//!   frame's body, with the model's mass, centre of mass and full inertia tensor in the frame's
//!   axes (`fullinertia`), so MuJoCo sums the bodies of one link itself;
//! - every loop is closed by a `connect` equality: the rod's tip (the tip frame's origin, in the
//!   rod frame at home) to the link's tip frame, and a four-bar's coupler end to the output
//!   link's pin;
//! - one `<motor>` per cylinder on its stroke slide, in model order, then one per drive on its
//!   hinge (gear `sign`, the drive torque acting about `q`'s axis): the order of vdcgen's
//!   actuator forces. A group of `count` cylinders on one pin pair is one actuator whose force
//!   is the group's total, as in vdcgen's recursion;
//! - capsules along links, cylinders as barrel and rod, no collisions, no geometry mass;
//! - coordinate ranges as joint ranges, strokes limited to `[0, stroke]`; the home
//!   configuration at rest is the first `<keyframe>`.
//!
//! What cannot be exported faithfully is refused with an [`ExportError`]: a moving frame the
//! exporter cannot place in a structure, and a moving link without mass (MuJoCo cannot integrate
//! a massless free body). Joint damping and the hydraulics are not exported: the MJCF is the
//! rigid-body mechanism that vdcgen's inverse dynamics describes, driven by forces.

use super::xml::{attr, name, nums};
use crate::engine::{Engine, EngineError, GenericEngine};
use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use std::fmt::Write as _;
use vdcgen_codegen::model::{Joint, Model};

/// MuJoCo's numerical integrator (`<option integrator>`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Integrator {
    /// Semi-implicit Euler.
    Euler,
    /// Fourth-order Runge–Kutta.
    Rk4,
    /// Implicit in the velocity, with the full derivatives.
    Implicit,
    /// Implicit in the velocity, without the Coriolis derivatives.
    ImplicitFast,
}

impl Integrator {
    fn mjcf(self) -> &'static str {
        match self {
            Integrator::Euler => "Euler",
            Integrator::Rk4 => "RK4",
            Integrator::Implicit => "implicit",
            Integrator::ImplicitFast => "implicitfast",
        }
    }
}

/// The simulation settings written into the MJCF.
///
/// The defaults are those the MuJoCo tests of this repository measured (see docs/mujoco.md):
/// MuJoCo's constraints are soft, and the loop closures need a stiff, critically damped
/// reference at a short step to follow vdcgen's rigid loops within a fraction of a millimetre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Time step, s.
    pub timestep: f64,
    /// Integrator.
    pub integrator: Integrator,
    /// The loop closures' `solref`: time constant, s, and damping ratio.
    pub solref: [f64; 2],
    /// The loop closures' `solimp`: d0, d_width, width (m), midpoint, power.
    pub solimp: [f64; 5],
}

impl Default for Options {
    fn default() -> Self {
        Options {
            timestep: 2e-4,
            integrator: Integrator::Rk4,
            solref: [4e-4, 1.0],
            solimp: [0.9999, 0.9999, 1e-3, 0.5, 2.0],
        }
    }
}

/// Why a model cannot be exported.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ExportError {
    /// A name that is not an identifier (only a hand-built model can have one: the model
    /// validator refuses such names).
    #[error("{kind} name `{name}` cannot become an MJCF name: it {reason}")]
    Name {
        /// Which kind of name.
        kind: &'static str,
        /// The name, escaped.
        name: String,
        /// Why not.
        reason: String,
    },
    /// A construct the MJCF would not reproduce faithfully.
    #[error("cannot export to MJCF: {0}")]
    Unsupported(String),
    /// The home configuration does not evaluate.
    #[error("cannot export to MJCF: the home configuration does not evaluate: {0}")]
    Home(#[source] EngineError),
}

/// What a moving frame's joint is in the MJCF.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Role {
    /// The joint of coordinate `coordinate`: a hinge about `sign·z`, `qpos` = θ.
    Coordinate { coordinate: usize, sign: f64 },
    /// A passive hinge (cylinder pivot, four-bar rocker or coupler), `qpos` 0 at home.
    Passive { suffix: &'static str },
    /// A cylinder triangle's stroke: a slide, `qpos` = the stroke.
    Stroke,
    /// A telescope's stroke, which is the coordinate `coordinate`: a slide, `qpos` = x.
    Telescope { coordinate: usize },
}

/// One joint as written: its value at home.
struct JointOut {
    home: f64,
}

/// The MJCF of `model` with the default [`Options`].
pub fn mjcf(model: &Model) -> Result<String, ExportError> {
    mjcf_with(model, &Options::default())
}

/// The MJCF of `model`, with the simulation settings `options`.
pub fn mjcf_with(model: &Model, options: &Options) -> Result<String, ExportError> {
    Writer::new(model, options)?.write()
}

/// The model, its home poses and the roles of its joints, while the XML is written.
struct Writer<'a> {
    model: &'a Model,
    options: &'a Options,
    /// Per frame: the home pose relative to its parent (the world for the base).
    rel_pos: Vec<Vector3<f64>>,
    rel_rot: Vec<Matrix3<f64>>,
    /// Per frame: world pose at home.
    world_pos: Vec<Vector3<f64>>,
    world_rot: Vec<Matrix3<f64>>,
    /// Per frame: its children, in frame order.
    children: Vec<Vec<usize>>,
    /// Per frame: the role of its joint (`None` for a fixed frame).
    roles: Vec<Option<Role>>,
    /// Per frame: the geometry it carries (already XML).
    geoms: Vec<String>,
    /// Per cylinder: the name of the slide its force acts on.
    cylinder_joint: Vec<Option<String>>,
    /// Joints in the order written (MuJoCo's `qpos` order).
    joints: Vec<JointOut>,
    /// The rotation from vdcgen's world frame W to MuJoCo's world ([`up_rotation`]).
    up: Matrix3<f64>,
}

impl<'a> Writer<'a> {
    fn new(model: &'a Model, options: &'a Options) -> Result<Self, ExportError> {
        let n = model.frames.len();
        let home = model.home();
        let zeros = vec![0.0; home.len()];
        let mut engine = GenericEngine::new(model.clone());
        engine.evaluate(&home, &zeros, &zeros, &[0.0; 6]).map_err(ExportError::Home)?;
        let world_pos: Vec<Vector3<f64>> = (0..n).map(|f| Vector3::from(engine.position(f))).collect();
        let world_rot: Vec<Matrix3<f64>> =
            (0..n).map(|f| Matrix3::from_fn(|r, c| engine.rotation(f)[r][c])).collect();
        let mut children = vec![Vec::new(); n];
        let (mut rel_pos, mut rel_rot) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for (i, f) in model.frames.iter().enumerate() {
            match f.parent {
                Some(p) => {
                    children[p.0].push(i);
                    let rt = world_rot[p.0].transpose();
                    rel_pos.push(rt * (world_pos[i] - world_pos[p.0]));
                    rel_rot.push(rt * world_rot[i]);
                }
                None => {
                    rel_pos.push(world_pos[i]);
                    rel_rot.push(world_rot[i]);
                }
            }
        }
        let mut w = Writer {
            model,
            options,
            rel_pos,
            rel_rot,
            world_pos,
            world_rot,
            children,
            roles: vec![None; n],
            geoms: vec![String::new(); n],
            cylinder_joint: vec![None; model.cylinders.len()],
            joints: Vec::new(),
            up: up_rotation(&model.gravity),
        };
        w.assign_roles()?;
        w.check_masses()?;
        w.collect_geometry();
        Ok(w)
    }

    /// The role of every moving frame, from the structures and drives; a moving frame none of
    /// them claims is refused.
    fn assign_roles(&mut self) -> Result<(), ExportError> {
        let m = self.model;
        let mut set = |f: usize, role: Role| self.roles[f] = Some(role);
        for d in &m.drives {
            set(d.frame.0, Role::Coordinate { coordinate: d.coordinate, sign: d.sign });
        }
        for s in &m.structures {
            let r = &s.revolute;
            set(r.cylinder_frame.0, Role::Passive { suffix: "pivot" });
            set(r.rod_frame.0, Role::Stroke);
            match &r.four_bar {
                None => set(r.joint.0, Role::Coordinate { coordinate: r.coordinate, sign: r.sign }),
                Some(fb) => {
                    set(r.joint.0, Role::Passive { suffix: "hinge" });
                    set(fb.coupler_frame.0, Role::Passive { suffix: "hinge" });
                    set(fb.output_frame.0, Role::Coordinate { coordinate: r.coordinate, sign: r.sign });
                }
            }
            for p in &s.prismatic {
                set(p.rod_frame.0, Role::Telescope { coordinate: p.coordinate });
            }
        }
        for s in &m.structures {
            self.cylinder_joint[s.revolute.cylinder] =
                Some(format!("{}.stroke", name("frame", &m.frames[s.revolute.rod_frame.0].name)?));
            for p in &s.prismatic {
                self.cylinder_joint[p.cylinder] =
                    Some(name("coordinate", &m.coordinates[p.coordinate].name)?);
            }
        }
        for (i, f) in m.frames.iter().enumerate() {
            let role = self.roles[i];
            let fits = matches!(
                (f.joint, role),
                (Joint::Fixed, None)
                    | (Joint::Revolute(_), Some(Role::Coordinate { .. } | Role::Passive { .. }))
                    | (Joint::Prismatic(_), Some(Role::Stroke | Role::Telescope { .. }))
            );
            if !fits {
                return Err(ExportError::Unsupported(format!(
                    "frame `{}` has a {} joint that is not a drive's, a cylinder triangle's, a four-bar's \
                     or a telescope's",
                    f.name.escape_debug(),
                    match f.joint {
                        Joint::Fixed => "fixed",
                        Joint::Revolute(_) => "revolute",
                        Joint::Prismatic(_) => "prismatic",
                    }
                )));
            }
        }
        if let Some(c) = self.cylinder_joint.iter().position(Option::is_none) {
            return Err(ExportError::Unsupported(format!(
                "cylinder `{}` drives no segment",
                m.cylinders[c].name.escape_debug()
            )));
        }
        Ok(())
    }

    /// Every moving frame, with the frames fixed to it, must carry a body with a positive
    /// definite inertia tensor: MuJoCo refuses a moving body without mass or inertia (a link
    /// of point masses only), and a massless link would make its mass matrix singular.
    fn check_masses(&self) -> Result<(), ExportError> {
        let m = self.model;
        let mut solid = vec![false; m.frames.len()];
        for b in &m.bodies {
            let eig = nalgebra::SymmetricEigen::new(b.inertia).eigenvalues;
            solid[b.frame.0] |= b.mass > 0.0 && eig.min() > 0.0;
        }
        // Fixed frames belong to their parent's link: children come after parents.
        for i in (0..m.frames.len()).rev() {
            if let (Joint::Fixed, Some(p)) = (m.frames[i].joint, m.frames[i].parent) {
                solid[p.0] |= solid[i];
            }
        }
        for (i, f) in m.frames.iter().enumerate() {
            if !matches!(f.joint, Joint::Fixed) && !solid[i] {
                return Err(ExportError::Unsupported(format!(
                    "frame `{}` moves, but no body on it or on a frame fixed to it has a mass and an inertia \
                     tensor with three positive principal moments (point masses only, or no body): MuJoCo \
                     refuses a moving body without mass and inertia",
                    f.name.escape_debug()
                )));
            }
        }
        Ok(())
    }

    /// Capsules along the links, barrels and rods as cylinders (all without mass or contact).
    fn collect_geometry(&mut self) {
        let m = self.model;
        let mut rod = vec![false; m.frames.len()];
        let mut swinging = vec![false; m.frames.len()];
        let push =
            |geoms: &mut Vec<String>, f: usize, kind: &str, to: Vector3<f64>, radius: f64, class: &str| {
                if to.norm() > 1e-6 {
                    let _ = write!(
                        geoms[f],
                        "<geom type=\"{kind}\" class=\"{class}\" fromto=\"0 0 0 {}\" size=\"{}\"/>",
                        nums(to.as_slice()),
                        nums(&[radius])
                    );
                }
            };
        let along_x = |x: f64| Vector3::new(x, 0.0, 0.0);
        for s in &m.structures {
            let r = &s.revolute;
            let c = &m.cylinders[r.cylinder];
            rod[r.rod_frame.0] = true;
            swinging[r.cylinder_frame.0] = true;
            push(
                &mut self.geoms,
                r.cylinder_frame.0,
                "cylinder",
                along_x(r.rod_offset + c.stroke),
                c.bore / 2.0,
                "barrel",
            );
            let tip = self.in_frame(r.rod_frame.0, self.world_pos[r.tip.0]);
            push(&mut self.geoms, r.rod_frame.0, "cylinder", tip, c.rod / 2.0, "rod");
            if let Some(fb) = &r.four_bar {
                push(
                    &mut self.geoms,
                    fb.coupler_frame.0,
                    "capsule",
                    along_x(fb.coupler_length),
                    LINK_RADIUS,
                    "link",
                );
                let pin = Vector3::new(fb.output_pin[0], fb.output_pin[1], 0.0);
                push(&mut self.geoms, fb.output_frame.0, "capsule", pin, LINK_RADIUS, "link");
            }
            for p in &s.prismatic {
                let c = &m.cylinders[p.cylinder];
                rod[p.rod_frame.0] = true;
                let offset = m.frames[p.rod_frame.0].translation.x.max(0.0);
                push(
                    &mut self.geoms,
                    p.cylinder_frame.0,
                    "cylinder",
                    along_x(offset + c.stroke),
                    c.bore / 2.0,
                    "barrel",
                );
                let carried = self.children[p.rod_frame.0].first().map(|&k| self.rel_pos[k]);
                push(
                    &mut self.geoms,
                    p.rod_frame.0,
                    "cylinder",
                    carried.unwrap_or(along_x(c.stroke)),
                    c.rod / 2.0,
                    "rod",
                );
            }
        }
        for (i, f) in m.frames.iter().enumerate() {
            if let Some(p) = f.parent {
                if !rod[i] && !swinging[i] && !rod[p.0] {
                    push(&mut self.geoms, p.0, "capsule", self.rel_pos[i], LINK_RADIUS, "link");
                }
            }
        }
    }

    /// A world point in frame `f`'s axes, relative to its origin, at home.
    fn in_frame(&self, f: usize, p: Vector3<f64>) -> Vector3<f64> {
        self.world_rot[f].transpose() * (p - self.world_pos[f])
    }

    fn write(mut self) -> Result<String, ExportError> {
        let m = self.model;
        let o = self.options;
        let mut x = String::new();
        let _ = writeln!(x, "<mujoco model=\"{}\">", attr(&m.name));
        x.push_str("  <!-- Written by vdcgen export mjcf. Bodies at the home configuration; SI units. -->\n");
        x.push_str("  <compiler angle=\"radian\" inertiafromgeom=\"false\" autolimits=\"true\"/>\n");
        let _ = writeln!(
            x,
            "  <option timestep=\"{}\" integrator=\"{}\" gravity=\"{}\"/>",
            nums(&[o.timestep]),
            o.integrator.mjcf(),
            nums((self.up * m.gravity).as_slice())
        );
        x.push_str("  <default>\n    <joint damping=\"0\" armature=\"0\" frictionloss=\"0\"/>\n");
        x.push_str("    <geom contype=\"0\" conaffinity=\"0\" group=\"1\"/>\n");
        x.push_str("    <site size=\"0.012\" rgba=\"0.9 0.2 0.2 1\" group=\"3\"/>\n");
        x.push_str("    <default class=\"link\"><geom rgba=\"0.95 0.65 0.1 1\"/></default>\n");
        x.push_str("    <default class=\"barrel\"><geom rgba=\"0.3 0.3 0.35 1\"/></default>\n");
        x.push_str("    <default class=\"rod\"><geom rgba=\"0.8 0.8 0.85 1\"/></default>\n");
        x.push_str("  </default>\n");
        x.push_str("  <worldbody>\n");
        x.push_str("    <light pos=\"0 0 10\" dir=\"0 0 -1\" directional=\"true\"/>\n");
        // A floor under the lowest frame at home, for the viewer only.
        let floor = self.world_pos.iter().map(|p| (self.up * p).z).fold(0.0, f64::min);
        let _ = writeln!(
            x,
            "    <geom name=\"vdcgen.floor\" type=\"plane\" pos=\"0 0 {}\" size=\"10 10 0.1\" rgba=\"0.55 0.6 0.55 1\"/>",
            nums(&[floor])
        );
        // vdcgen's world frame W, turned so that gravity points along MuJoCo's −z (the
        // viewer's up is z): every frame's body is inside it.
        let _ = writeln!(x, "    <body name=\"vdcgen.world\" quat=\"{}\">", nums(&quaternion(&self.up)));
        let roots: Vec<usize> = (0..m.frames.len()).filter(|&i| m.frames[i].parent.is_none()).collect();
        for r in roots {
            self.body(&mut x, r, 3)?;
        }
        x.push_str("    </body>\n  </worldbody>\n");
        self.equalities(&mut x)?;
        self.actuators(&mut x)?;
        let homes: Vec<f64> = self.joints.iter().map(|j| j.home).collect();
        let _ = writeln!(
            x,
            "  <keyframe>\n    <key name=\"home\" time=\"0\" qpos=\"{}\" qvel=\"{}\"/>\n  </keyframe>",
            nums(&homes),
            nums(&vec![0.0; homes.len()])
        );
        let coords: Result<Vec<String>, _> =
            m.coordinates.iter().map(|c| name("coordinate", &c.name)).collect();
        let _ = writeln!(
            x,
            "  <custom>\n    <text name=\"vdcgen.coordinates\" data=\"{}\"/>\n    <text name=\"vdcgen.end_effector\" data=\"{}\"/>\n  </custom>",
            coords?.join(" "),
            name("frame", &m.frames[m.end_effector.0].name)?
        );
        x.push_str("</mujoco>\n");
        Ok(x)
    }

    /// Frame `f`'s body, its joint, site, inertias, geometry and children, recursively.
    fn body(&mut self, x: &mut String, f: usize, depth: usize) -> Result<(), ExportError> {
        let m = self.model;
        let frame = &m.frames[f];
        let fname = name("frame", &frame.name)?;
        let pad = "  ".repeat(depth);
        let _ = writeln!(
            x,
            "{pad}<body name=\"{fname}\" pos=\"{}\" quat=\"{}\">",
            nums(self.rel_pos[f].as_slice()),
            nums(&quaternion(&self.rel_rot[f]))
        );
        if let Some(role) = self.roles[f] {
            self.joint(x, f, role, &fname, &pad)?;
        }
        let _ = writeln!(x, "{pad}  <site name=\"{fname}\"/>");
        for b in m.bodies.iter().filter(|b| b.frame.0 == f) {
            let _ = writeln!(
                x,
                "{pad}  <body name=\"{}.inertia\"><inertial pos=\"{}\" mass=\"{}\" {}/></body>",
                name("body", &b.name)?,
                nums(b.com.as_slice()),
                nums(&[b.mass]),
                inertia(&b.inertia)
            );
        }
        if !self.geoms[f].is_empty() {
            let _ = writeln!(x, "{pad}  {}", self.geoms[f]);
        }
        for k in self.children[f].clone() {
            self.body(x, k, depth + 1)?;
        }
        let _ = writeln!(x, "{pad}</body>");
        Ok(())
    }

    /// The joint of frame `f` in the role `role`, with `ref` = its home value.
    fn joint(
        &mut self,
        x: &mut String,
        f: usize,
        role: Role,
        fname: &str,
        pad: &str,
    ) -> Result<(), ExportError> {
        let m = self.model;
        let frame = &m.frames[f];
        let ranges = m.coordinate_ranges();
        // A prismatic frame moves along its parent's x axis: in its own axes, R^T e_x.
        let slide_axis = frame.rotation.transpose() * Vector3::x();
        let slide_home = (self.rel_pos[f] - frame.translation).dot(&Vector3::x());
        let (jname, kind, axis, home, range) = match role {
            Role::Coordinate { coordinate, sign } => {
                let c = &m.coordinates[coordinate];
                (
                    name("coordinate", &c.name)?,
                    "hinge",
                    Vector3::new(0.0, 0.0, sign),
                    c.home,
                    Some(ranges[coordinate]),
                )
            }
            Role::Passive { suffix } => (format!("{fname}.{suffix}"), "hinge", Vector3::z(), 0.0, None),
            Role::Stroke => {
                let c = self.cylinder_of_rod(f);
                (
                    format!("{fname}.stroke"),
                    "slide",
                    slide_axis,
                    slide_home,
                    Some((0.0, m.cylinders[c].stroke)),
                )
            }
            Role::Telescope { coordinate } => {
                // The stroke is the coordinate: its home exactly, not as recomputed from poses.
                let c = &m.coordinates[coordinate];
                (name("coordinate", &c.name)?, "slide", slide_axis, c.home, Some(ranges[coordinate]))
            }
        };
        let range = range
            .filter(|(lo, hi)| lo.is_finite() && hi.is_finite())
            .map(|(lo, hi)| format!(" range=\"{}\"", nums(&[lo, hi])))
            .unwrap_or_default();
        let _ = writeln!(
            x,
            "{pad}  <joint name=\"{jname}\" type=\"{kind}\" axis=\"{}\" ref=\"{}\"{range}/>",
            nums(axis.as_slice()),
            nums(&[home])
        );
        self.joints.push(JointOut { home });
        Ok(())
    }

    /// The cylinder whose triangle has the rod frame `f`.
    fn cylinder_of_rod(&self, f: usize) -> usize {
        let s = self.model.structures.iter().find(|s| s.revolute.rod_frame.0 == f);
        s.map_or(0, |s| s.revolute.cylinder)
    }

    /// The loop closures: each rod tip to its link, each four-bar coupler to its output link.
    fn equalities(&self, x: &mut String) -> Result<(), ExportError> {
        let m = self.model;
        let o = self.options;
        let soft = format!("solref=\"{}\" solimp=\"{}\"", nums(&o.solref), nums(&o.solimp));
        x.push_str("  <equality>\n");
        for s in &m.structures {
            let r = &s.revolute;
            let rod = name("frame", &m.frames[r.rod_frame.0].name)?;
            let tip = name("frame", &m.frames[r.tip.0].name)?;
            let anchor = self.in_frame(r.rod_frame.0, self.world_pos[r.tip.0]);
            let _ = writeln!(
                x,
                "    <connect name=\"{rod}.tip\" body1=\"{rod}\" body2=\"{tip}\" anchor=\"{}\" {soft}/>",
                nums(anchor.as_slice())
            );
            if let Some(fb) = &r.four_bar {
                let coupler = name("frame", &m.frames[fb.coupler_frame.0].name)?;
                let output = name("frame", &m.frames[fb.output_frame.0].name)?;
                let _ = writeln!(
                    x,
                    "    <connect name=\"{coupler}.pin\" body1=\"{coupler}\" body2=\"{output}\" anchor=\"{}\" {soft}/>",
                    nums(&[fb.coupler_length, 0.0, 0.0])
                );
            }
        }
        x.push_str("  </equality>\n");
        Ok(())
    }

    /// The motors in the order of vdcgen's actuator outputs: cylinders, then drives.
    fn actuators(&self, x: &mut String) -> Result<(), ExportError> {
        let m = self.model;
        x.push_str("  <actuator>\n");
        let mut names = std::collections::BTreeSet::new();
        for (c, joint) in m.cylinders.iter().zip(&self.cylinder_joint) {
            let n = name("cylinder", &c.name)?;
            names.insert(n.to_ascii_lowercase());
            let joint = joint.as_deref().unwrap_or_default();
            let _ = writeln!(x, "    <motor name=\"{n}\" joint=\"{joint}\" gear=\"1\"/>");
        }
        for d in &m.drives {
            let mut n = name("drive", &d.name)?;
            // Cylinder and drive names are unique per kind only; MuJoCo's actuator names must
            // be unique together.
            if !names.insert(n.to_ascii_lowercase()) {
                n.push_str(".drive");
            }
            let joint = name("coordinate", &m.coordinates[d.coordinate].name)?;
            let _ = writeln!(x, "    <motor name=\"{n}\" joint=\"{joint}\" gear=\"{}\"/>", nums(&[d.sign]));
        }
        x.push_str("  </actuator>\n");
        Ok(())
    }
}

/// The inertia tensor as MJCF attributes: `fullinertia` when it is positive definite; else (a
/// point mass, a thin rod: the model allows semidefinite tensors, MuJoCo's `fullinertia` does
/// not) its principal moments as `diaginertia` and the principal axes as the inertial frame's
/// `quat`.
fn inertia(i: &Matrix3<f64>) -> String {
    let full = [i[(0, 0)], i[(1, 1)], i[(2, 2)], i[(0, 1)], i[(0, 2)], i[(1, 2)]];
    let eig = nalgebra::SymmetricEigen::new(*i);
    let scale = i.abs().max().max(f64::MIN_POSITIVE);
    if eig.eigenvalues.min() > 1e-9 * scale {
        return format!("fullinertia=\"{}\"", nums(&full));
    }
    if full[3..].iter().all(|&v| v == 0.0) {
        return format!("diaginertia=\"{}\"", nums(&full[..3]));
    }
    let mut axes = eig.eigenvectors;
    if axes.determinant() < 0.0 {
        axes.column_mut(2).neg_mut();
    }
    let moments: Vec<f64> = eig.eigenvalues.iter().map(|&v| v.max(0.0)).collect();
    format!("quat=\"{}\" diaginertia=\"{}\"", nums(&quaternion(&axes)), nums(&moments))
}

/// The smallest rotation that turns the direction of `gravity` (in W) into MuJoCo's −z, whose
/// viewer and conventions take z as up (the identity without gravity).
fn up_rotation(gravity: &Vector3<f64>) -> Matrix3<f64> {
    let down = -Vector3::z();
    let Some(g) = gravity.try_normalize(0.0) else {
        return Matrix3::identity();
    };
    match Rotation3::rotation_between(&g, &down) {
        Some(r) => r.into_inner(),
        // Gravity along +z: half a turn about x.
        None => Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI).into_inner(),
    }
}

/// Radius of the links' capsules, m.
const LINK_RADIUS: f64 = 0.03;

/// A rotation matrix as MuJoCo's quaternion `w x y z` (the nearest rotation first: published
/// rotations are orthonormal to about 1e-9 only).
fn quaternion(r: &Matrix3<f64>) -> [f64; 4] {
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix(r));
    [q.w, q.i, q.j, q.k]
}
