//! An SVG sketch of a manipulator at one configuration: links, cylinders, frames, centres of
//! mass and the end effector, projected onto the world x–y plane.
//!
//! The drawing reads only the resolved [`Model`] and an [`Engine`]'s world positions,
//! rotations and strokes, so it works for any model and either engine. Output is
//! deterministic: elements follow the model's order and every coordinate is printed with two
//! decimals.
//!
//! `geometry.rs` computes where everything goes (pure, tested on its own); `svg.rs` writes it.

mod geometry;
mod svg;

use crate::codegen::model::Model;
use crate::engine::Engine;

/// An SVG drawing of `model` at the configuration `engine` was last evaluated at.
///
/// The view is the world x–y plane (x right, y up); out-of-plane parts are projected onto it.
/// The drawing shows
/// - the base as a grounded plate over a hatched ground line at the base frame;
/// - each rigid link as a rounded plate through its frames (each structure's base → joint →
///   tip, and the chains of fixed frames such as `Tc1 → Bc2` and `Tc2 → P22`);
/// - each cylinder's barrel from its cylinder frame along its x axis (revolute segment: rod
///   offset + stroke long; prismatic segment: stroke offset + stroke) and its rod from the rod
///   frame to the frame it pushes (the tip frame, or the frame the telescope carries), both
///   drawn twice as wide as the real bore and rod diameters, with the piston marked;
/// - every frame's x (red) and y (green) axes at a fixed length with its name, every body's
///   centre of mass (body name and mass on hover), joint pins, and the end effector ringed;
/// - `title` on top, the model name and cylinder strokes below it, a scale bar and a legend.
///
/// Every text taken from the model or `title` is XML-escaped. Call [`Engine::evaluate`]
/// first: the output depends only on the model, the engine's last positions, rotations and
/// strokes, and `title`, and is the same string for the same inputs.
pub fn svg(model: &Model, engine: &dyn Engine, title: &str) -> String {
    let n = model.frames.len();
    let pos: Vec<[f64; 3]> = (0..n).map(|i| engine.position(i)).collect();
    let rot: Vec<[[f64; 3]; 3]> = (0..n).map(|i| engine.rotation(i)).collect();
    let geo = geometry::Geometry::collect(model, &pos, &rot);
    svg::document(model, &geo, engine.strokes(), title)
}
