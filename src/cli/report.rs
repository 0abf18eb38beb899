//! The table and JSON outputs of `vdcgen eval`.

use serde_json::{json, Map, Value};
use std::fmt::Write;
use vdcgen::codegen::model::{CoordinateKind, Model};
use vdcgen::codegen::vdc::derivatives::Wrt;
use vdcgen::engine::Engine;

/// Which analyses were evaluated besides the recursion.
#[derive(Debug, Clone, Copy)]
pub struct Analyses {
    /// `evaluate_derivatives`.
    pub derivatives: bool,
    /// `evaluate_regressor`.
    pub regressor: bool,
}

/// A row-major matrix as a list of rows.
fn rows(v: &[f64], ncols: usize) -> Vec<Vec<f64>> {
    v.chunks(ncols.max(1)).map(<[f64]>::to_vec).collect()
}

/// The actuator names: cylinders, then drives.
fn actuator_names(m: &Model) -> Vec<String> {
    m.cylinders.iter().map(|c| c.name.clone()).chain(m.drives.iter().map(|d| d.name.clone())).collect()
}

/// The analyses' JSON keys (rows: actuators in the order of `actuator_forces` then
/// `actuator_torques`; columns: coordinates in state order).
fn analyses_json(m: &Model, e: &dyn Engine, a: Analyses, out: &mut Map<String, Value>) {
    let n = m.coordinates.len();
    if a.derivatives {
        out.insert("actuators".into(), json!(actuator_names(m)));
        for (key, wrt) in [
            ("d_actuators_d_theta", Wrt::Theta),
            ("d_actuators_d_theta_dot", Wrt::ThetaDot),
            ("d_actuators_d_theta_ddot", Wrt::ThetaDdot),
        ] {
            out.insert(key.into(), json!(rows(e.derivative(wrt), n)));
        }
        out.insert("actuator_jacobian".into(), json!(rows(e.actuator_jacobian(), n)));
        out.insert("mass_matrix".into(), json!(rows(e.mass_matrix(), n)));
        out.insert("bias".into(), json!(e.bias()));
    }
    if a.regressor {
        let cols = e.regressor_parameters().len();
        let names: Vec<String> = m
            .bodies
            .iter()
            .flat_map(|b| {
                vdcgen::codegen::inertial::STANDARD_PARAMETER_NAMES
                    .iter()
                    .map(move |k| format!("{}.{k}", b.name))
            })
            .collect();
        out.insert("regressor".into(), json!(rows(e.regressor(), cols)));
        out.insert("regressor_parameter_names".into(), json!(names));
        out.insert("regressor_parameters".into(), json!(e.regressor_parameters()));
        out.insert("regressor_wrench_part".into(), json!(e.regressor_wrench_part()));
        let vdc = e.vdc_regressor().chunks(6 * 13).map(|body| rows(body, 13)).collect::<Vec<_>>();
        out.insert("vdc_regressor".into(), json!(vdc));
        out.insert("vdc_parameters".into(), json!(rows(e.vdc_parameters(), 13)));
    }
}

/// One JSON object: cylinder forces, strokes, rates, and every frame's pose, velocity,
/// acceleration and force; the analyses asked for.
pub fn json(m: &Model, e: &dyn Engine, analyses: Analyses) -> Value {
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
    let mut out = json!({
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
    });
    if let Value::Object(map) = &mut out {
        analyses_json(m, e, analyses, map);
    }
    out
}

/// A readable table: coordinates, then per cylinder force (kN), stroke (mm) and rate (mm/s).
pub fn table(m: &Model, e: &dyn Engine, theta: &[f64], analyses: Analyses) -> String {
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
    analyses_table(m, e, analyses, &mut s);
    s
}

/// The analyses as matrices with named rows and columns.
fn analyses_table(m: &Model, e: &dyn Engine, a: Analyses, s: &mut String) {
    let coords: Vec<&str> = m.coordinates.iter().map(|c| c.name.as_str()).collect();
    let matrix = |s: &mut String, title: &str, rows: &[String], v: &[f64]| {
        let _ = writeln!(s, "\n{title}");
        let _ = writeln!(s, "{:<12}{}", "", coords.iter().map(|c| format!("{c:>14}")).collect::<String>());
        for (name, row) in rows.iter().zip(v.chunks(coords.len().max(1))) {
            let _ =
                writeln!(s, "{name:<12}{}", row.iter().map(|x| format!("{x:>14.6e}")).collect::<String>());
        }
    };
    if a.derivatives {
        let act = actuator_names(m);
        matrix(s, "∂(actuator outputs)/∂θ  [N or N·m per rad or m]", &act, e.derivative(Wrt::Theta));
        matrix(s, "∂(actuator outputs)/∂θ̇  [per rad/s or m/s]", &act, e.derivative(Wrt::ThetaDot));
        matrix(s, "∂(actuator outputs)/∂θ̈  [per rad/s² or m/s²]", &act, e.derivative(Wrt::ThetaDdot));
        let names: Vec<String> = coords.iter().map(|c| c.to_string()).collect();
        matrix(s, "mass matrix M(θ)  (Jᵀ a = M θ̈ + h)", &names, e.mass_matrix());
        matrix(s, "bias h", &["h".to_string()], e.bias());
    }
    if a.regressor {
        let _ = writeln!(
            s,
            "\nregressor: {} × {} (use --json for the matrix); wrench part {:?}",
            actuator_names(m).len(),
            e.regressor_parameters().len(),
            e.regressor_wrench_part()
        );
    }
}
