//! Frames: declared by the base, the drives, the segments and the free `frames:` list, then
//! placed parents-first, and looked up by name once placed.

use super::context::Ctx;
use super::error::ModelError;
use super::names::NameSet;
use super::schema;
use super::show::shown;
use super::suggest::one_of;
use super::{Frame, FrameId, Joint};
use nalgebra::{Matrix3, Vector3};
use std::collections::{HashMap, HashSet};

/// Where a declared frame hangs.
#[derive(Clone)]
pub(super) enum Parent {
    /// The world: only the base frame.
    World,
    /// A frame named in the file; `path` is the field that names it and `what` starts the
    /// message when it does not exist ("frame `D1` is fixed to").
    Frame { name: String, path: String, what: String },
    /// Already reported as wrong: the frame is not placed and nothing more is said about it.
    Broken,
}

/// A frame as declared, before sorting.
pub(super) struct Decl {
    pub(super) name: String,
    pub(super) parent: Parent,
    pub(super) translation: Vector3<f64>,
    pub(super) rotation: Matrix3<f64>,
    pub(super) joint: Joint,
    /// Where it was declared, for errors.
    pub(super) path: String,
    /// [`super::Frame::translation_names`].
    pub(super) translation_names: [Option<String>; 3],
}

/// The frames declared so far, in declaration order: the base, the drives' frames, the
/// segments' frames, then the free frames.
pub(super) struct Declarations(Vec<Decl>);

impl Declarations {
    /// The base frame, placed in the world.
    pub(super) fn new(base: &schema::Base, ctx: &mut Ctx) -> Declarations {
        Declarations(vec![Decl {
            name: base.frame.clone(),
            parent: Parent::World,
            translation: ctx.vec3(&base.translation, "base.translation"),
            rotation: ctx.rotation(&base.rotation, "base.rotation"),
            joint: Joint::Fixed,
            path: "base.frame".into(),
            translation_names: ctx.vec3_names("base.translation"),
        }])
    }

    /// Declares a frame.
    pub(super) fn push(&mut self, d: Decl) {
        self.0.push(d);
    }

    /// Declares the free frames (`frames:`), each fixed to its parent.
    pub(super) fn free_frames(&mut self, frames: &[schema::Frame], ctx: &mut Ctx) {
        for (i, f) in frames.iter().enumerate() {
            let p = format!("frames[{i}]");
            self.push(Decl {
                name: f.name.clone(),
                parent: Parent::Frame {
                    name: f.parent.clone(),
                    path: format!("{p}.parent"),
                    what: format!("frame `{}` is fixed to frame", shown(&f.name)),
                },
                translation: ctx.vec3(&f.translation, &format!("{p}.translation")),
                rotation: ctx.rotation(&f.rotation, &format!("{p}.rotation")),
                joint: Joint::Fixed,
                path: format!("{p}.name"),
                translation_names: ctx.vec3_names(&format!("{p}.translation")),
            });
        }
    }

    /// Every frame that can be placed, parents first; what cannot is reported.
    pub(super) fn place(self, ctx: &mut Ctx) -> Placed {
        place(self.0, ctx)
    }
}

/// The placed frames, parents first, and every name declared (placed or not).
pub(super) struct Placed {
    frames: Vec<Frame>,
    /// Every name declared, also those refused as duplicates or left unplaced: looking one up is
    /// no new error.
    declared: HashSet<String>,
}

impl Placed {
    /// A frame by name; `None` when it is not placed. An undeclared name is reported at `path`
    /// ("{what} `D1`, which is not declared"); a declared one that could not be placed (its
    /// parent is wrong) was reported already.
    pub(super) fn lookup(&self, ctx: &mut Ctx, name: &str, path: String, what: &str) -> Option<FrameId> {
        if let Some(i) = self.frames.iter().position(|f| f.name == name) {
            return Some(FrameId(i));
        }
        if !self.declared.contains(name) {
            let known: Vec<&str> = self.frames.iter().map(|f| f.name.as_str()).collect();
            ctx.error(
                ModelError::at(path, format!("{what} `{}`, which is not declared", shown(name)))
                    .expected(one_of(name, &known)),
            );
        }
        None
    }

    /// The frames, parents first.
    pub(super) fn into_frames(self) -> Vec<Frame> {
        self.frames
    }
}

/// Sorts declared frames parents-first (stable in declaration order) and reports invalid,
/// duplicate, undefined and cyclic frame names.
fn place(decls: Vec<Decl>, ctx: &mut Ctx) -> Placed {
    let mut names = NameSet::new("frame");
    let mut unique = Vec::new();
    // Every name declared, also those refused as duplicates: looking one up is no new error.
    let mut declared = HashSet::new();
    for d in decls {
        let folded = d.name.to_ascii_lowercase();
        if folded == "w" || folded == "world" {
            ctx.error(
                ModelError::at(&d.path, format!("`{}` is the name of the world frame", shown(&d.name)))
                    .expected("another frame name (the world frame is implicit)"),
            );
        }
        declared.insert(d.name.clone());
        if names.add(ctx, &d.name, &d.path) {
            unique.push(d);
        }
    }
    let index: HashMap<String, usize> = unique.iter().enumerate().map(|(i, d)| (d.name.clone(), i)).collect();
    let known: Vec<String> = unique.iter().map(|d| d.name.clone()).collect();
    let known: Vec<&str> = known.iter().map(String::as_str).collect();
    let base = unique.first().map(|d| d.name.clone()).unwrap_or_default();
    for d in &mut unique {
        if let Parent::Frame { name, path, what } = &d.parent {
            if !index.contains_key(name) {
                let folded = name.to_ascii_lowercase();
                let expected = if folded == "w" || folded == "world" {
                    format!(
                        "a frame of the model: only the base frame `{}` is placed in the world",
                        shown(&base)
                    )
                } else {
                    one_of(name, &known)
                };
                ctx.error(
                    ModelError::at(path, format!("{what} `{}`, which is not declared", shown(name)))
                        .expected(expected),
                );
                d.parent = Parent::Broken;
            }
        }
    }
    // Place every frame whose parent is placed, until nothing changes.
    let mut placed: Vec<Option<usize>> = vec![None; unique.len()];
    let mut order: Vec<usize> = Vec::new();
    loop {
        let before = order.len();
        for (i, d) in unique.iter().enumerate() {
            if placed[i].is_some() {
                continue;
            }
            let ready = match &d.parent {
                Parent::World => Some(None),
                Parent::Frame { name, .. } => placed[index[name]].map(|p| Some(FrameId(p))),
                Parent::Broken => None,
            };
            if ready.is_some() {
                placed[i] = Some(order.len());
                order.push(i);
            }
        }
        if order.len() == before {
            break;
        }
    }
    // What is left hangs below a broken frame (already reported) or on a cycle: report each
    // cycle once.
    let parent_of = |i: usize| match &unique[i].parent {
        Parent::Frame { name, .. } => Some(index[name]),
        _ => None,
    };
    let mut visited = vec![false; unique.len()];
    for start in 0..unique.len() {
        if placed[start].is_some() || visited[start] {
            continue;
        }
        let mut walk = Vec::new();
        let mut cur = Some(start);
        while let Some(i) = cur {
            if placed[i].is_some() {
                break;
            }
            if let Some(pos) = walk.iter().position(|&w| w == i) {
                let cycle: &[usize] = &walk[pos..];
                let first = *cycle.iter().min().unwrap_or(&i);
                let at = cycle.iter().position(|&c| c == first).unwrap_or(0);
                let mut chain: Vec<String> = cycle[at..]
                    .iter()
                    .chain(&cycle[..at])
                    .map(|&c| format!("`{}`", shown(&unique[c].name)))
                    .collect();
                chain.push(chain[0].clone());
                let path = match &unique[first].parent {
                    Parent::Frame { path, .. } => path.clone(),
                    _ => unique[first].path.clone(),
                };
                ctx.error(
                    ModelError::at(
                        path,
                        format!(
                            "frames form a cycle of parents: {} (each fixed to the next)",
                            chain.join(" → ")
                        ),
                    )
                    .expected(format!("every chain of parents to end at the base frame `{}`", shown(&base))),
                );
                break;
            }
            if visited[i] {
                break;
            }
            visited[i] = true;
            walk.push(i);
            cur = parent_of(i);
        }
    }
    let frames = order
        .iter()
        .map(|&i| {
            let d = &unique[i];
            Frame {
                name: d.name.clone(),
                parent: match &d.parent {
                    Parent::Frame { name, .. } => placed[index[name]].map(FrameId),
                    _ => None,
                },
                translation: d.translation,
                rotation: d.rotation,
                joint: d.joint,
                translation_names: d.translation_names.clone(),
            }
        })
        .collect();
    Placed { frames, declared }
}
