//! From the file as written ([`schema`](super::schema)) to a checked [`Model`]: constants
//! evaluated, names checked, segments read into their coordinates and frames, frames placed
//! parents-first, names resolved to ids, and every number checked for what it means physically
//! (a triangle that closes, a home inside the stroke, a reference motion inside the ranges).
//!
//! Every problem is collected (not only the first) and reported with its field path; the
//! locator turns paths into line and column. Only a YAML error (syntax, or a field of the wrong
//! shape) stops the read at once: nothing after it can be trusted.
//!
//! Each step lives in the module named after what it reads; the order of the steps is the order
//! in which problems at one position are reported.

use super::bodies;
use super::constants;
use super::context::Ctx;
use super::controller;
use super::coordinates::Coordinates;
use super::cylinders::{self, Cylinders};
use super::error::{ModelError, ModelErrors};
use super::fingerprint::fingerprint;
use super::frames::Declarations;
use super::joint_damping;
use super::names::check_model_name;
use super::segments::SegmentReader;
use super::warning;
use super::yaml;
use super::Model;

/// Resolves model text; `file_name` names it in error messages.
pub(super) fn resolve(text: &str, file_name: &str) -> Result<Model, ModelErrors> {
    let (file, locator) = yaml::parse(text, file_name)?;
    let mut ctx = Ctx::new(locator);
    check_model_name(&file.name, &mut ctx);
    constants::evaluate(&file, &mut ctx);
    let gravity = ctx.vec3(&file.gravity, "gravity");
    let mut cylinders = Cylinders::read(&file.cylinders, &mut ctx);

    // Segments declare their coordinates (drives first: they lead the state vector) and frames.
    let mut declared = Declarations::new(&file.base, &mut ctx);
    let mut coordinates = Coordinates::new();
    let mut reader = SegmentReader {
        ctx: &mut ctx,
        cylinders: &mut cylinders,
        coordinates: &mut coordinates,
        frames: &mut declared,
    };
    let drives = reader.drives(&file.drives);
    let structures = reader.structures(&file.structures);
    cylinders.report_unused(&mut ctx);
    declared.free_frames(&file.frames, &mut ctx);
    let frames = declared.place(&mut ctx);

    // Frame names to ids, in the order the file gives them.
    let structures: Vec<_> = structures.into_iter().map(|s| s.link(&mut ctx, &frames)).collect();
    let drives: Vec<_> = drives.into_iter().map(|d| d.link(&mut ctx, &frames)).collect();
    let bodies = bodies::read(&file.bodies, &frames, &mut ctx);
    let end_effector =
        frames.lookup(&mut ctx, &file.end_effector, "end_effector".into(), "the end effector is frame");
    if file.structures.is_empty() {
        ctx.error(
            ModelError::at("structures", "the model has no structure").expected("at least one structure"),
        );
    }

    let hydraulics = cylinders::hydraulics(&file.hydraulics, &mut ctx);
    let reference_motion = coordinates.reference_motion(&file.reference_motion, &mut ctx);
    let cartesian_motion = ctx.cartesian_motion(&file.cartesian_motion);
    let runtime_bodies = bodies::runtime(file.runtime_parameters.as_ref(), &file.bodies, &mut ctx);

    if file.bodies.is_empty() {
        ctx.warn(warning::no_bodies());
    }
    let controller = controller::read::controller(
        file.controller.as_ref(),
        &controller::read::Parts {
            bodies: &bodies,
            body_names: file.bodies.iter().map(|b| b.name.as_str()).collect(),
            cylinders: &cylinders.list,
            hydraulics: hydraulics.as_ref(),
            coordinates: &coordinates.list,
        },
        &mut ctx,
    );
    let joint_damping = joint_damping::read(
        file.joint_damping.as_ref(),
        &coordinates.list,
        &structures,
        cylinders.list.len(),
        &mut ctx,
    );
    let named_fields = std::mem::take(&mut ctx.named_fields);
    let warnings = ctx.take_warnings(file_name);
    let linked = || Some((all(structures)?, all(drives)?, all(bodies)?, end_effector?));
    let (structures, drives, bodies, end_effector) = ctx.finish(linked(), file_name)?;
    let mut model = Model {
        name: file.name,
        fingerprint: 0,
        gravity,
        frames: frames.into_frames(),
        bodies,
        cylinders: cylinders.list,
        drives,
        structures,
        coordinates: coordinates.list,
        var_count: coordinates.var_count,
        end_effector,
        hydraulics,
        reference_motion,
        cartesian_motion,
        runtime_bodies,
        named_fields,
        warnings,
        controller,
        joint_damping,
    };
    model.fingerprint = fingerprint(&model);
    Ok(model)
}

/// Every part, when each was resolved (after collecting them all, so each failure was reported).
fn all<T>(parts: Vec<Option<T>>) -> Option<Vec<T>> {
    parts.into_iter().collect()
}
