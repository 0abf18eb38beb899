//! The table and JSON outputs of `vdcgen eval`.

use serde_json::{json, Map, Value};
use std::fmt::Write;
use vdcgen::codegen::model::{CoordinateKind, Model};
use vdcgen::engine::Engine;

/// One JSON object: cylinder forces, strokes, rates, and every frame's pose, velocity,
/// acceleration and force.
pub fn json(m: &Model, e: &dyn Engine) -> Value {
    let mut frames = Map::new();
    for (i, f) in m.frames.iter().enumerate() {
        frames.insert(
            f.name.clone(),
            json!({
                "position": e.position(i),
                "rotation": e.rotation(i),
                "velocity": e.velocity(i),
                "acceleration": e.acceleration(i),
                "force": e.force(i),
            }),
        );
    }
    json!({
        "model": m.name,
        "engine": e.name(),
        "cylinders": m.cylinders.iter().map(|c| c.name.clone()).collect::<Vec<_>>(),
        "actuator_forces": e.actuator_forces(),
        "drives": m.drives.iter().map(|d| d.name.clone()).collect::<Vec<_>>(),
        "actuator_torques": e.actuator_torques(),
        "strokes": e.strokes(),
        "stroke_rates": e.stroke_rates(),
        "base_reaction": e.base_reaction(),
        "frames": frames,
    })
}

/// A readable table: coordinates, then per cylinder force (kN), stroke (mm) and rate (mm/s).
pub fn table(m: &Model, e: &dyn Engine, theta: &[f64]) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "model {} ({} engine)", m.name, e.name());
    for (c, v) in m.coordinates.iter().zip(theta) {
        let _ = match c.kind {
            CoordinateKind::Angle => {
                writeln!(s, "  {:<10} {:>10.4} rad  ({:.3}°)", c.name, v, v.to_degrees())
            }
            CoordinateKind::Length => writeln!(s, "  {:<10} {:>10.4} m", c.name, v),
        };
    }
    let _ =
        writeln!(s, "\n{:<12} {:>12} {:>12} {:>12}", "cylinder", "force [kN]", "stroke [mm]", "rate [mm/s]");
    for (i, c) in m.cylinders.iter().enumerate() {
        let _ = writeln!(
            s,
            "{:<12} {:>12.4} {:>12.3} {:>12.3}",
            c.name,
            e.actuator_forces()[i] / 1e3,
            e.strokes()[i] * 1e3,
            e.stroke_rates()[i] * 1e3
        );
    }
    if !m.drives.is_empty() {
        let _ = writeln!(s, "\n{:<12} {:>13}", "drive", "torque [kN·m]");
        for (i, d) in m.drives.iter().enumerate() {
            let _ = writeln!(s, "{:<12} {:>13.4}", d.name, e.actuator_torques()[i] / 1e3);
        }
    }
    let b = e.base_reaction();
    let _ = writeln!(
        s,
        "\nbase reaction (world axes, about the world origin): force [{:.1}, {:.1}, {:.1}] N, moment [{:.1}, {:.1}, {:.1}] N·m",
        b[0], b[1], b[2], b[3], b[4], b[5]
    );
    s
}
