//! The rigid bodies: their frames, masses and inertia tensors, and which of them carry runtime
//! parameters.

use super::context::Ctx;
use super::error::ModelError;
use super::frames::Placed;
use super::names::NameSet;
use super::physics_checks::check_inertia;
use super::schema;
use super::show::shown;
use super::Body;

/// Reads and checks `bodies:`; a body is `None` when its frame is not placed (reported).
pub(super) fn read(file: &[schema::Body], frames: &Placed, ctx: &mut Ctx) -> Vec<Option<Body>> {
    let mut names = NameSet::new("body");
    let mut bodies = Vec::new();
    for (i, b) in file.iter().enumerate() {
        let p = format!("bodies[{i}]");
        names.add(ctx, &b.name, &format!("{p}.name"));
        let what = format!("body `{}` is attached to frame", shown(&b.name));
        let frame = frames.lookup(ctx, &b.frame, format!("{p}.frame"), &what);
        let mass = ctx.positive(&b.mass, &format!("{p}.mass"), "mass");
        let com = ctx.vec3(&b.com, &format!("{p}.com"));
        let names = super::BodyNames {
            mass: ctx.named_fields.get(&format!("{p}.mass")).cloned(),
            com: ctx.vec3_names(&format!("{p}.com")),
        };
        let inertia = ctx.mat3(&b.inertia, &format!("{p}.inertia"));
        check_inertia(&inertia, &format!("{p}.inertia"), ctx);
        bodies.push(frame.map(|frame| Body {
            name: b.name.clone(),
            frame,
            mass,
            com,
            inertia,
            names: names.clone(),
        }));
    }
    bodies
}

/// The bodies whose inertial parameters are runtime inputs (indices into `bodies`, in order).
pub(super) fn runtime(
    runtime: Option<&schema::RuntimeParameters>,
    bodies: &[schema::Body],
    ctx: &mut Ctx,
) -> Vec<usize> {
    let mut runtime_bodies = Vec::new();
    if let Some(rp) = runtime {
        if rp.all_bodies {
            runtime_bodies.extend(0..bodies.len());
        }
        for (i, name) in rp.bodies.iter().enumerate() {
            let path = format!("runtime_parameters.bodies[{i}]");
            match bodies.iter().position(|b| b.name == *name) {
                Some(k) if runtime_bodies.contains(&k) => ctx.error(
                    ModelError::at(path, format!("body `{}` is listed twice", shown(name)))
                        .expected("each body once (or `all_bodies: true` alone)"),
                ),
                Some(k) => runtime_bodies.push(k),
                None => {
                    let known: Vec<&str> = bodies.iter().map(|b| b.name.as_str()).collect();
                    ctx.error(
                        ModelError::at(path, format!("no body named `{}`", shown(name)))
                            .expected(format!("one of: {}", known.join(", "))),
                    );
                }
            }
        }
    }
    runtime_bodies
}
