//! What the generated code computes, in which commented block, under which names.
//!
//! The plan walks the traced workspace in the recursion's order (loop closure, forward pass per
//! frame, net force per body, force recursion tip to base with each actuator's force where the
//! recursion reaches it) and labels each quantity with a name after the seed's frame notation
//! (`v_b31_x`, `fstar_p32_rz`, `f_b41_x`, transforms with both frames `pos_b31_b41_x`) or after
//! its actuator (`m_cyl_lift`, `fc_lift`, `tau_slew`). The emitter gives a node the first label
//! it gets; the rest are temporaries.

use super::sanitize;
use crate::model::{Joint, Model};
use crate::symbolic::Sym;
use crate::trace::Traced;

/// Component suffixes of a spatial vector: linear part first, as in the seed.
pub const SPATIAL: [&str; 6] = ["x", "y", "z", "rx", "ry", "rz"];
const VEC: [&str; 3] = ["x", "y", "z"];

/// One commented block of statements.
#[derive(Debug, Clone)]
pub struct Block {
    /// The comment heading the block.
    pub title: String,
    /// Named quantities, in emission order.
    pub items: Vec<(String, Sym)>,
}

/// Identifiers for the model's names: sanitized, unique, with numbered fallbacks.
pub struct Names {
    /// Per frame.
    pub frames: Vec<String>,
    /// Per body.
    pub bodies: Vec<String>,
    /// Per cylinder.
    pub cylinders: Vec<String>,
    /// Per coordinate.
    pub coordinates: Vec<String>,
    /// Per drive.
    pub drives: Vec<String>,
}

fn unique(raw: impl Iterator<Item = String>, fallback: &str) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for (i, name) in raw.enumerate() {
        let mut n = sanitize::ident(&name).unwrap_or_else(|| format!("{fallback}{i}"));
        if out.contains(&n) {
            n = format!("{n}_{i}");
        }
        out.push(n);
    }
    out
}

impl Names {
    /// The name of frame `i`'s index in the generated `frame` module (`frame::B11`).
    pub fn frame_index(&self, i: usize) -> String {
        self.frames[i].to_ascii_uppercase()
    }

    /// The name of cylinder `c`'s index in the generated `cylinder` module (`cylinder::LIFT`).
    pub fn cylinder_index(&self, c: usize) -> String {
        self.cylinders[c].to_ascii_uppercase()
    }

    /// Names for `model`.
    pub fn new(model: &Model) -> Names {
        Names {
            frames: unique(model.frames.iter().map(|f| f.name.clone()), "frame"),
            bodies: unique(model.bodies.iter().map(|b| b.name.clone()), "body"),
            cylinders: unique(model.cylinders.iter().map(|c| c.name.clone()), "cylinder"),
            coordinates: unique(model.coordinates.iter().map(|c| c.name.clone()), "coordinate"),
            drives: unique(model.drives.iter().map(|d| d.name.clone()), "drive"),
        }
    }
}

/// The items of the generated file's API whose names a model constant's `const` must not take.
pub const API_CONSTANTS: [&str; 25] = [
    "MODEL_NAME",
    "MODEL_FINGERPRINT",
    "COORDINATES",
    "CYLINDERS",
    "DRIVES",
    "DRIVE_NAMES",
    "FRAMES",
    "COORDINATE_NAMES",
    "CYLINDER_NAMES",
    "FRAME_NAMES",
    "STROKE_LIMITS",
    "PISTON_AREAS",
    "ANNULUS_AREAS",
    "HOME",
    "COORDINATE_RANGES",
    "PARAMETERS",
    "PARAMETER_NAMES",
    "DEFAULT_PARAMETERS",
    "COORDINATE_TOLERANCE",
    "STROKE_TOLERANCE",
    "SINGULAR_SIN",
    "STROKE_COORDINATES",
    "STROKE_RANGES",
    "COORDINATE_UNITS",
    "WORDS",
];

/// The `const` names of the model constants the graph names ([`crate::symbolic::Graph::names`]): the model's name in upper case (`x10` is `X10`), unique and clear of the API's
/// items (a clash gets a numbered suffix); `None` for a name that is no identifier.
pub fn constant_names(names: &[&str]) -> Vec<Option<String>> {
    let mut taken: Vec<String> = API_CONSTANTS.iter().map(|s| s.to_string()).collect();
    names
        .iter()
        .map(|n| {
            let base = sanitize::ident(n)?.to_ascii_uppercase();
            let mut name = base.clone();
            let mut i = 1;
            while taken.contains(&name) {
                name = format!("{base}_{i}");
                i += 1;
            }
            taken.push(name.clone());
            Some(name)
        })
        .collect()
}

/// The closure blocks (one per structure), then the rest; `closure_blocks` tells where the
/// domain checks go.
pub struct Plan {
    /// All blocks in order.
    pub blocks: Vec<Block>,
    /// How many leading blocks are loop closure (domain checks follow them).
    pub closure_blocks: usize,
}

/// Builds the plan of `t`.
pub fn plan(model: &Model, t: &Traced, names: &Names) -> Plan {
    let ws = &t.ws;
    let fname = |i: usize| &names.frames[i];
    let mut blocks = Vec::new();

    for (k, s) in model.structures.iter().enumerate() {
        let r = &s.revolute;
        let c = &names.cylinders[r.cylinder];
        let mut items = Vec::new();
        let angle = |frame: usize, var: usize, items: &mut Vec<(String, Sym)>| {
            let j = ws.vars[var];
            let f = fname(frame);
            items.extend([
                (format!("q_{f}"), j.pos),
                (format!("qd_{f}"), j.vel),
                (format!("qdd_{f}"), j.acc),
                (format!("c_{f}"), j.cos),
                (format!("s_{f}"), j.sin),
            ]);
        };
        angle(r.joint.0, r.q.0, &mut items);
        let st = ws.vars[r.stroke.0];
        items.extend([
            (format!("len_{c}"), ws.length[r.cylinder]),
            (format!("x_{c}"), st.pos),
            (format!("xd_{c}"), st.vel),
            (format!("xdd_{c}"), st.acc),
        ]);
        angle(r.cylinder_frame.0, r.q_cylinder.0, &mut items);
        angle(r.tip.0, r.q_tip.0, &mut items);
        blocks.push(Block {
            title: format!(
                "Structure {} ({}), revolute segment: loop closure of cylinder {c}, seed eqs. 1-7 and their derivatives",
                k + 1,
                sanitize::comment_text(&names.cylinders[r.cylinder]),
            ),
            items,
        });
    }
    for (k, d) in model.drives.iter().enumerate() {
        let j = ws.vars[d.var.0];
        let f = fname(d.frame.0);
        blocks.push(Block {
            title: format!("Drive {} (frame {f}): joint angle q = offset + sign theta", names.drives[k]),
            items: vec![
                (format!("q_{f}"), j.pos),
                (format!("qd_{f}"), j.vel),
                (format!("qdd_{f}"), j.acc),
                (format!("c_{f}"), j.cos),
                (format!("s_{f}"), j.sin),
            ],
        });
    }
    let closure_blocks = blocks.len();

    for (i, f) in model.frames.iter().enumerate() {
        let n = fname(i);
        // A transform is named with both its frames, `rot_<parent>_<frame>_<row><column>`,
        // `pos_<parent>_<frame>_<axis>` (`w` the world, the base's parent and every world pose's).
        let p = f.parent.map_or("w", |p| fname(p.0).as_str());
        let mut items = Vec::new();
        let rot = ws.rot[i];
        for a in 0..3 {
            for b in 0..3 {
                items.push((format!("rot_{p}_{n}_{a}{b}"), rot[(a, b)]));
            }
        }
        for (a, s) in VEC.iter().enumerate() {
            items.push((format!("pos_{p}_{n}_{s}"), ws.trans[i][a]));
        }
        for (a, s) in VEC.iter().enumerate() {
            items.push((format!("g_{n}_{s}"), ws.gravity[i][a]));
        }
        for (a, s) in SPATIAL.iter().enumerate() {
            items.push((format!("v_{n}_{s}"), ws.vel[i].to_array()[a]));
        }
        for (a, s) in SPATIAL.iter().enumerate() {
            items.push((format!("vd_{n}_{s}"), ws.acc[i].to_array()[a]));
        }
        for a in 0..3 {
            for b in 0..3 {
                items.push((format!("rot_w_{n}_{a}{b}"), ws.world_rot[i][(a, b)]));
            }
        }
        for (a, s) in VEC.iter().enumerate() {
            items.push((format!("pos_w_{n}_{s}"), ws.world_pos[i][a]));
        }
        let how = match (f.parent, f.joint) {
            (None, _) => "the base, fixed in the world".to_string(),
            (Some(p), Joint::Fixed) => format!("fixed on {}", fname(p.0)),
            (Some(p), Joint::Revolute(_)) => format!("revolute joint on {}", fname(p.0)),
            (Some(p), Joint::Prismatic(_)) => format!("prismatic joint on {}", fname(p.0)),
        };
        blocks.push(Block { title: format!("Frame {n} ({how}): transform, velocity V and dV/dt"), items });
    }

    for (k, b) in model.bodies.iter().enumerate() {
        let n = &names.bodies[k];
        let items = SPATIAL
            .iter()
            .zip(ws.body_net[k].to_array())
            .map(|(s, v)| (format!("fstar_{n}_{s}"), v))
            .collect();
        blocks.push(Block {
            title: format!("Body {n} on frame {}: net force F*, seed eqs. 13-15", fname(b.frame.0)),
            items,
        });
    }

    // The force recursion, tip to base. Each actuator's force heads the force block of its first
    // frame in this order, after what its balance reads and before what its push changes.
    let first = |frames: &[usize]| frames.iter().copied().max();
    for i in (0..model.frames.len()).rev() {
        for (k, tr) in t.mech.triangles.iter().enumerate() {
            if first(&[tr.joint, tr.tip, tr.cylinder_frame, tr.rod_frame]) != Some(i) {
                continue;
            }
            let c = &names.cylinders[tr.cylinder];
            let b = ws.balance[k];
            blocks.push(Block {
                title: format!(
                    "Cylinder forces, {c}: the rod's push (fx, fy) on the link, in rod axes, from\n\
                     two moment balances about z of the tree sums (the seed's closed form):\n\
                     - cylinder and rod about the pivot: M_cyl + d fy = 0,\n\
                     - the link about its joint: M_link = Li1 (cos qi2 fy - sin qi2 fx);\n\
                     then the rod's axial balance: f_c = F_{},x + fx.",
                    fname(tr.rod_frame)
                ),
                items: vec![
                    (format!("m_cyl_{c}"), b.m_cyl),
                    (format!("m_link_{c}"), b.m_link),
                    (format!("fy_{c}"), b.fy),
                    (format!("fx_{c}"), b.fx),
                    (format!("fc_{c}"), ws.actuator[tr.cylinder]),
                ],
            });
        }
        for sl in t.mech.slides.iter().filter(|sl| sl.rod_frame == i) {
            let c = &names.cylinders[sl.cylinder];
            blocks.push(Block {
                title: format!("Cylinder forces, {c}: the rod's axial force f_c = F_{},x", fname(i)),
                items: vec![(format!("fc_{c}"), ws.actuator[sl.cylinder])],
            });
        }
        for (k, _) in t.mech.drives.iter().enumerate().filter(|(_, d)| d.frame == i) {
            blocks.push(Block {
                title: format!(
                    "Drive torques, {}: the moment about its joint axis, tau = F_{},rz",
                    names.drives[k],
                    fname(i)
                ),
                items: vec![(format!("tau_{}", names.drives[k]), ws.torque[k])],
            });
        }
        let n = fname(i);
        let items =
            SPATIAL.iter().zip(ws.force[i].to_array()).map(|(s, v)| (format!("f_{n}_{s}"), v)).collect();
        blocks.push(Block { title: format!("Force recursion, tip to base: force F at frame {n}"), items });
    }

    let items = SPATIAL
        .iter()
        .zip(t.base_reaction.to_array())
        .map(|(s, v)| (format!("base_reaction_{s}"), v))
        .collect();
    blocks.push(Block { title: "Base reaction in world coordinates, about the world origin".into(), items });
    Plan { blocks, closure_blocks }
}
