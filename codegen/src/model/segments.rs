//! The segments: the directly driven joints (drives) and the structures, each a revolute segment
//! turned by a cylinder and its prismatic (telescopic) stages.
//!
//! Reading a segment checks its numbers, declares its coordinate, joint variables and frames,
//! and leaves a plan that names its frames. Once every frame is declared and placed, a plan's
//! names are resolved to frame ids and the segment is built: no segment exists with a frame or
//! cylinder still unknown.

use super::context::Ctx;
use super::coordinates::Coordinates;
use super::cylinders::Cylinders;
use super::error::ModelError;
use super::four_bar::FourBarGeometry;
use super::frames::{Decl, Declarations, Parent, Placed};
use super::names::NameSet;
use super::physics_checks::{check_four_bar, check_stroke, check_triangle, SegmentCheck};
use super::schema;
use super::show::shown;
use super::triangle::Triangle;
use super::{
    Coordinate, CoordinateKind, DriveSegment, FourBarLinkage, FrameId, Joint, PrismaticSegment,
    RevoluteSegment, Structure, VarId,
};
use crate::domain_rule::COORDINATE_TOLERANCE;
use nalgebra::{Matrix3, Vector3};

/// A drive as read; its frame is resolved by [`DrivePlan::link`].
pub(super) struct DrivePlan {
    name: String,
    coordinate: usize,
    offset: f64,
    sign: f64,
    var: VarId,
    /// The frame's name and the field that gives it.
    frame: (String, String),
}

/// A structure as read; its frames are resolved by [`StructurePlan::link`].
pub(super) struct StructurePlan {
    /// The name, or "structure N" when the file gives none.
    name: String,
    revolute: RevolutePlan,
    prismatic: Vec<PrismaticPlan>,
}

/// A revolute segment as read.
struct RevolutePlan {
    coordinate: usize,
    triangle: Triangle,
    rod_offset: f64,
    /// `None` when the cylinder is unknown or another segment's (reported).
    cylinder: Option<usize>,
    frames: schema::RevoluteFrames,
    /// `structures[i].revolute.frames`.
    path: String,
    q: VarId,
    q_cylinder: VarId,
    q_tip: VarId,
    stroke: VarId,
    four_bar: Option<FourBarPlan>,
}

/// A four-bar linkage as read.
struct FourBarPlan {
    output_joint: [f64; 2],
    output_pin: [f64; 2],
    coupler_length: f64,
    branch: f64,
    frames: schema::FourBarFrames,
    /// `structures[i].revolute.four_bar.frames`.
    path: String,
    q_output: VarId,
    q_coupler: VarId,
}

/// A prismatic segment as read.
struct PrismaticPlan {
    coordinate: usize,
    /// `None` when the cylinder is unknown or another segment's (reported).
    cylinder: Option<usize>,
    frames: schema::PrismaticFrames,
    /// `structures[i].prismatic[j].frames`.
    path: String,
    stroke: VarId,
}

/// The parts a segment is read with: the errors, the cylinders it claims, the coordinates and
/// variables it adds, the frames it declares.
pub(super) struct SegmentReader<'a> {
    /// The resolution's state.
    pub(super) ctx: &'a mut Ctx,
    /// The cylinders, claimed by the segments that name them.
    pub(super) cylinders: &'a mut Cylinders,
    /// The coordinates and joint variables.
    pub(super) coordinates: &'a mut Coordinates,
    /// The frames declared.
    pub(super) frames: &'a mut Declarations,
}

/// Reports a joint-angle sign other than ±1 (NaN was reported where it was read).
fn check_sign(ctx: &mut Ctx, sign: f64, path: String) {
    if sign.is_finite() && sign != 1.0 && sign != -1.0 {
        ctx.error(ModelError::at(path, format!("sign is {sign}")).expected("1 or -1"));
    }
}

/// Where a segment's first frame hangs: on `parent`, unless that is one of the frames the
/// segment creates (reported as `message`, and then not placed).
fn mount(
    ctx: &mut Ctx,
    parent: &str,
    own: &[&String],
    path: String,
    what: String,
    refused: ModelError,
) -> Parent {
    if own.iter().any(|f| *f == parent) {
        ctx.error(refused);
        Parent::Broken
    } else {
        Parent::Frame { name: parent.to_string(), path, what }
    }
}

impl SegmentReader<'_> {
    /// Reads `drives:`; their coordinates lead the state vector.
    pub(super) fn drives(&mut self, file: &[schema::Drive]) -> Vec<DrivePlan> {
        let ctx = &mut *self.ctx;
        let mut names = NameSet::new("drive");
        let mut plans = Vec::new();
        for (i, d) in file.iter().enumerate() {
            let p = format!("drives[{i}]");
            names.add(ctx, &d.name, &format!("{p}.name"));
            self.coordinates.name(ctx, &d.coordinate, &format!("{p}.coordinate"));
            let (offset, sign) = match &d.joint_angle {
                Some(j) => (
                    ctx.num(&j.offset, &format!("{p}.joint_angle.offset")),
                    ctx.num(&j.sign, &format!("{p}.joint_angle.sign")),
                ),
                None => (0.0, 1.0),
            };
            check_sign(ctx, sign, format!("{p}.joint_angle.sign"));
            let home = ctx.num(&d.home, &format!("{p}.home"));
            let range = ctx.range(&d.range, &format!("{p}.range"), "rad");
            if let (Some((lo, hi)), true) = (range, home.is_finite()) {
                if !(lo - COORDINATE_TOLERANCE..=hi + COORDINATE_TOLERANCE).contains(&home) {
                    ctx.error(
                        ModelError::at(
                            format!("{p}.range"),
                            format!("home θ {home} rad is outside the declared range [{lo}, {hi}] rad"),
                        )
                        .expected("a range that contains home"),
                    );
                }
            }
            let coordinate = self.coordinates.push(
                Coordinate { name: d.coordinate.clone(), kind: CoordinateKind::Angle, home, range },
                Some(range.unwrap_or((f64::NEG_INFINITY, f64::INFINITY))),
            );
            let var = self.coordinates.next_var();
            let parent = mount(
                ctx,
                &d.mount.parent,
                &[&d.frame],
                format!("{p}.mount.parent"),
                format!("drive `{}` is mounted on frame", shown(&d.name)),
                ModelError::at(
                    format!("{p}.mount.parent"),
                    format!("drive `{}` is mounted on its own frame", shown(&d.name)),
                )
                .expected("an existing frame"),
            );
            self.frames.push(Decl {
                name: d.frame.clone(),
                parent,
                translation: ctx.vec3(&d.mount.translation, &format!("{p}.mount.translation")),
                rotation: ctx.rotation(&d.mount.rotation, &format!("{p}.mount.rotation")),
                joint: Joint::Revolute(var),
                path: format!("{p}.frame"),
                translation_names: ctx.vec3_names(&format!("{p}.mount.translation")),
            });
            plans.push(DrivePlan {
                name: d.name.clone(),
                coordinate,
                offset,
                sign,
                var,
                frame: (d.frame.clone(), format!("{p}.frame")),
            });
        }
        plans
    }

    /// Reads `structures:`, each revolute segment before its stages.
    pub(super) fn structures(&mut self, file: &[schema::Structure]) -> Vec<StructurePlan> {
        let mut names = NameSet::new("structure");
        let mut plans = Vec::new();
        for (i, s) in file.iter().enumerate() {
            if let Some(name) = &s.name {
                names.add(self.ctx, name, &format!("structures[{i}].name"));
            }
            let name = s.name.clone().unwrap_or_else(|| format!("structure {}", i + 1));
            let revolute = self.revolute(&s.revolute, &format!("structures[{i}].revolute"), &name);
            let mut prismatic = Vec::new();
            let stages = s.prismatic.as_ref().map_or(&[][..], schema::OneOrMany::as_slice);
            for (j, m) in stages.iter().enumerate() {
                let p = if s.prismatic.as_ref().is_some_and(schema::OneOrMany::is_list) {
                    format!("structures[{i}].prismatic[{j}]")
                } else {
                    format!("structures[{i}].prismatic")
                };
                prismatic.push(self.prismatic(m, &p));
            }
            plans.push(StructurePlan { name, revolute, prismatic });
        }
        plans
    }

    /// Reads a revolute segment at `p` of the structure called `structure`: its triangle checked,
    /// its four frames declared (joint and tip on the link, cylinder and rod at the pivot).
    fn revolute(&mut self, r: &schema::Revolute, p: &str, structure: &str) -> RevolutePlan {
        let ctx = &mut *self.ctx;
        let cylinder = self.cylinders.claim(ctx, &r.cylinder, format!("{p}.cylinder"));
        let (dead_length, rod_offset) = match cylinder {
            Some(c) => self.cylinders.triangle_lengths(ctx, c),
            None => (f64::NAN, f64::NAN),
        };
        let sign = ctx.num(&r.joint_angle.sign, &format!("{p}.joint_angle.sign"));
        check_sign(ctx, sign, format!("{p}.joint_angle.sign"));
        self.coordinates.name(ctx, &r.coordinate, &format!("{p}.coordinate"));
        let home = ctx.num(&r.home, &format!("{p}.home"));
        let range = ctx.range(&r.range, &format!("{p}.range"), "rad");
        let triangle = Triangle {
            offset: ctx.num(&r.joint_angle.offset, &format!("{p}.joint_angle.offset")),
            sign,
            pivot_to_joint: ctx.positive(&r.pivot_to_joint, &format!("{p}.pivot_to_joint"), "length"),
            joint_to_tip: ctx.positive(&r.joint_to_tip, &format!("{p}.joint_to_tip"), "length"),
            dead_length,
        };
        let (q, q_cylinder, q_tip, stroke) = (
            self.coordinates.next_var(),
            self.coordinates.next_var(),
            self.coordinates.next_var(),
            self.coordinates.next_var(),
        );
        let four_bar = r.four_bar.as_ref().map(|fb| {
            let fp = format!("{p}.four_bar");
            let pair = |ctx: &mut Ctx, v: &[schema::Num; 2], field: &str| {
                [ctx.num(&v[0], &format!("{fp}.{field}[0]")), ctx.num(&v[1], &format!("{fp}.{field}[1]"))]
            };
            let output_joint = pair(ctx, &fb.output_joint, "output_joint");
            let output_pin = pair(ctx, &fb.output_pin, "output_pin");
            let coupler_length = ctx.positive(&fb.coupler_length, &format!("{fp}.coupler_length"), "length");
            let branch = ctx.num(&fb.branch, &format!("{fp}.branch"));
            if branch.is_finite() && branch != 1.0 && branch != -1.0 {
                ctx.error(ModelError::at(format!("{fp}.branch"), format!("branch is {branch}")).expected(
                    "1 (the shared pin left of the line from the rocker hinge to the output pin) or -1",
                ));
            }
            FourBarPlan {
                output_joint,
                output_pin,
                coupler_length,
                branch,
                frames: fb.frames.clone(),
                path: format!("{fp}.frames"),
                q_output: self.coordinates.next_var(),
                q_coupler: self.coordinates.next_var(),
            }
        });
        let t = &triangle;
        let numbers_ok = [t.offset, t.pivot_to_joint, t.joint_to_tip, dead_length, rod_offset, home]
            .iter()
            .all(|v| v.is_finite())
            && t.pivot_to_joint > 0.0
            && t.joint_to_tip > 0.0
            && dead_length > 0.0
            && (sign == 1.0 || sign == -1.0);
        let four_bar_ok = four_bar.as_ref().is_none_or(|fb| {
            fb.output_joint.iter().chain(&fb.output_pin).all(|v| v.is_finite())
                && fb.coupler_length > 0.0
                && (fb.branch == 1.0 || fb.branch == -1.0)
        });
        let feasible = match cylinder.map(|c| &self.cylinders.list[c]) {
            Some(c) if numbers_ok && four_bar_ok && c.stroke > 0.0 => {
                let check = SegmentCheck { path: p, cylinder: &c.name, stroke: c.stroke, home, range };
                match &four_bar {
                    None => check_triangle(ctx, t, &check),
                    Some(fb) => {
                        let geometry = FourBarGeometry {
                            pivot_to_hinge: t.pivot_to_joint,
                            rocker_length: t.joint_to_tip,
                            output_joint: fb.output_joint,
                            output_pin: fb.output_pin,
                            coupler_length: fb.coupler_length,
                            branch: fb.branch,
                        };
                        check_four_bar(ctx, t, &geometry, &check)
                    }
                }
            }
            _ => None,
        };
        let coordinate = self.coordinates.push(
            Coordinate { name: r.coordinate.clone(), kind: CoordinateKind::Angle, home, range },
            feasible,
        );

        let fr = &r.frames;
        let fp = format!("{p}.frames");
        let mut own = vec![&fr.joint, &fr.tip, &fr.cylinder, &fr.rod];
        if let Some(fb) = &four_bar {
            own.extend([&fb.frames.coupler, &fb.frames.output]);
        }
        let on_base = mount(
            ctx,
            &fr.base,
            &own,
            format!("{fp}.base"),
            format!("structure `{}` is mounted on frame", shown(structure)),
            ModelError::at(
                format!("{fp}.base"),
                format!(
                    "structure `{}` is mounted on frame `{}`, one of the frames it creates",
                    shown(structure),
                    shown(&fr.base)
                ),
            )
            .expected("an existing frame: the base frame or a frame of an earlier structure"),
        );
        let internal = |name: &String, child: &str| Parent::Frame {
            name: name.clone(),
            path: format!("{fp}.{child}"),
            what: "the segment frame".into(),
        };
        let along_x = |x: f64| Vector3::new(x, 0.0, 0.0);
        let id = Matrix3::identity();
        let mut decls = vec![
            (
                &fr.joint,
                on_base.clone(),
                along_x(t.pivot_to_joint),
                Joint::Revolute(q),
                format!("{fp}.joint"),
            ),
            (&fr.tip, internal(&fr.joint, "tip"), along_x(t.joint_to_tip), Joint::Fixed, format!("{fp}.tip")),
            (
                &fr.cylinder,
                on_base.clone(),
                Vector3::zeros(),
                Joint::Revolute(q_cylinder),
                format!("{fp}.cylinder"),
            ),
            (
                &fr.rod,
                internal(&fr.cylinder, "rod"),
                along_x(rod_offset),
                Joint::Prismatic(stroke),
                format!("{fp}.rod"),
            ),
        ];
        // The triangle's and the coupler's lengths keep their names through `vdc::Mechanism`
        // (TrianglePaths); the output joint's are named here.
        let mut names: Vec<[Option<String>; 3]> = vec![Default::default(); decls.len()];
        // The linkage's frames: the output joint on the base frame, the coupler on the rocker at
        // the shared pin (both with the identity as constant rotation, like the triangle's).
        if let Some(fb) = &four_bar {
            let [jx, jy] = fb.output_joint;
            decls.push((
                &fb.frames.output,
                on_base,
                Vector3::new(jx, jy, 0.0),
                Joint::Revolute(fb.q_output),
                format!("{}.output", fb.path),
            ));
            let joint_names =
                |i: usize| ctx.named_fields.get(&format!("{p}.four_bar.output_joint[{i}]")).cloned();
            names.push([joint_names(0), joint_names(1), None]);
            names.push(Default::default());
            decls.push((
                &fb.frames.coupler,
                internal(&fr.joint, "joint"),
                along_x(t.joint_to_tip),
                Joint::Revolute(fb.q_coupler),
                format!("{}.coupler", fb.path),
            ));
        }
        for ((name, parent, translation, joint, path), translation_names) in decls.into_iter().zip(names) {
            self.frames.push(Decl {
                name: name.clone(),
                parent,
                translation,
                rotation: id,
                joint,
                path,
                translation_names,
            });
        }
        RevolutePlan {
            coordinate,
            triangle,
            rod_offset,
            cylinder,
            frames: r.frames.clone(),
            path: fp,
            q,
            q_cylinder,
            q_tip,
            stroke,
            four_bar,
        }
    }

    /// Reads a prismatic stage at `p`: its stroke checked, its two frames declared.
    fn prismatic(&mut self, m: &schema::Prismatic, p: &str) -> PrismaticPlan {
        let ctx = &mut *self.ctx;
        let cylinder = self.cylinders.claim(ctx, &m.cylinder, format!("{p}.cylinder"));
        if let Some(c) = cylinder {
            self.cylinders.refuse_triangle_lengths(ctx, c);
        }
        self.coordinates.name(ctx, &m.coordinate, &format!("{p}.coordinate"));
        let home = ctx.num(&m.home, &format!("{p}.home"));
        let range = ctx.range(&m.range, &format!("{p}.range"), "m");
        let stroke = cylinder.map_or(f64::NAN, |c| self.cylinders.list[c].stroke);
        let allowed =
            check_stroke(ctx, &SegmentCheck { path: p, cylinder: &m.cylinder, stroke, home, range });
        let coordinate = self.coordinates.push(
            Coordinate { name: m.coordinate.clone(), kind: CoordinateKind::Length, home, range },
            allowed,
        );
        let stroke = self.coordinates.next_var();
        let fp = format!("{p}.frames");
        let parent = mount(
            ctx,
            &m.mount.parent,
            &[&m.frames.cylinder, &m.frames.rod],
            format!("{p}.mount.parent"),
            "the prismatic segment is mounted on frame".into(),
            ModelError::at(
                format!("{p}.mount.parent"),
                format!(
                    "the prismatic segment is mounted on frame `{}`, one of the frames it creates",
                    shown(&m.mount.parent)
                ),
            )
            .expected("an existing frame, usually one on the revolute segment's link"),
        );
        self.frames.push(Decl {
            name: m.frames.cylinder.clone(),
            parent,
            translation: ctx.vec3(&m.mount.translation, &format!("{p}.mount.translation")),
            rotation: ctx.rotation(&m.mount.rotation, &format!("{p}.mount.rotation")),
            joint: Joint::Fixed,
            path: format!("{fp}.cylinder"),
            translation_names: ctx.vec3_names(&format!("{p}.mount.translation")),
        });
        let offset = ctx.num(&m.stroke_offset, &format!("{p}.stroke_offset"));
        self.frames.push(Decl {
            name: m.frames.rod.clone(),
            parent: Parent::Frame {
                name: m.frames.cylinder.clone(),
                path: format!("{fp}.rod"),
                what: "the segment frame".into(),
            },
            translation: Vector3::new(offset, 0.0, 0.0),
            rotation: Matrix3::identity(),
            joint: Joint::Prismatic(stroke),
            path: format!("{fp}.rod"),
            translation_names: [ctx.named_fields.get(&format!("{p}.stroke_offset")).cloned(), None, None],
        });
        PrismaticPlan { coordinate, cylinder, frames: m.frames.clone(), path: fp, stroke }
    }
}

/// A segment frame by name (reported at the plan's `path.field` when not declared).
fn segment_frame(ctx: &mut Ctx, frames: &Placed, name: &str, path: &str, field: &str) -> Option<FrameId> {
    frames.lookup(ctx, name, format!("{path}.{field}"), "the segment frame")
}

impl DrivePlan {
    /// The drive, once its frame is placed; `None` (reported) when it is not.
    pub(super) fn link(self, ctx: &mut Ctx, frames: &Placed) -> Option<DriveSegment> {
        let (frame, path) = self.frame;
        let frame = frames.lookup(ctx, &frame, path, "the drive frame")?;
        let DrivePlan { name, coordinate, offset, sign, var, .. } = self;
        Some(DriveSegment { name, coordinate, offset, sign, frame, var })
    }
}

impl StructurePlan {
    /// The structure, once all its frames are placed; `None` when one is not or a segment has no
    /// cylinder (each reported). Every frame name is looked up, so each wrong one is reported.
    pub(super) fn link(self, ctx: &mut Ctx, frames: &Placed) -> Option<Structure> {
        let r = self.revolute;
        let (fr, fp) = (&r.frames, r.path.as_str());
        let what = format!("structure `{}` is mounted on frame", shown(&self.name));
        let base = frames.lookup(ctx, &fr.base, format!("{fp}.base"), &what);
        let joint = segment_frame(ctx, frames, &fr.joint, fp, "joint");
        let tip = segment_frame(ctx, frames, &fr.tip, fp, "tip");
        let cylinder_frame = segment_frame(ctx, frames, &fr.cylinder, fp, "cylinder");
        let rod_frame = segment_frame(ctx, frames, &fr.rod, fp, "rod");
        let prismatic: Vec<Option<PrismaticSegment>> =
            self.prismatic.into_iter().map(|m| m.link(ctx, frames)).collect();
        let four_bar = match r.four_bar {
            None => None,
            Some(fb) => {
                let output = segment_frame(ctx, frames, &fb.frames.output, &fb.path, "output");
                let coupler = segment_frame(ctx, frames, &fb.frames.coupler, &fb.path, "coupler");
                Some(FourBarLinkage {
                    output_joint: fb.output_joint,
                    output_pin: fb.output_pin,
                    coupler_length: fb.coupler_length,
                    branch: fb.branch,
                    output_frame: output?,
                    coupler_frame: coupler?,
                    q_output: fb.q_output,
                    q_coupler: fb.q_coupler,
                })
            }
        };
        let t = r.triangle;
        let revolute = RevoluteSegment {
            coordinate: r.coordinate,
            offset: t.offset,
            sign: t.sign,
            pivot_to_joint: t.pivot_to_joint,
            joint_to_tip: t.joint_to_tip,
            dead_length: t.dead_length,
            rod_offset: r.rod_offset,
            cylinder: r.cylinder?,
            base: base?,
            joint: joint?,
            tip: tip?,
            cylinder_frame: cylinder_frame?,
            rod_frame: rod_frame?,
            q: r.q,
            q_cylinder: r.q_cylinder,
            q_tip: r.q_tip,
            stroke: r.stroke,
            four_bar,
        };
        Some(Structure {
            name: self.name,
            revolute,
            prismatic: prismatic.into_iter().collect::<Option<_>>()?,
        })
    }
}

impl PrismaticPlan {
    /// The stage, once its frames are placed.
    fn link(self, ctx: &mut Ctx, frames: &Placed) -> Option<PrismaticSegment> {
        let cylinder_frame = segment_frame(ctx, frames, &self.frames.cylinder, &self.path, "cylinder");
        let rod_frame = segment_frame(ctx, frames, &self.frames.rod, &self.path, "rod");
        Some(PrismaticSegment {
            coordinate: self.coordinate,
            cylinder: self.cylinder?,
            cylinder_frame: cylinder_frame?,
            rod_frame: rod_frame?,
            stroke: self.stroke,
        })
    }
}
