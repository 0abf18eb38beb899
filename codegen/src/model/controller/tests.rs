//! The controller data against the reference: the defaults of model.yaml's bodies against the
//! θ_true vectors printed in docs/vdc-control.md §4 (read from the document itself), and the
//! explicit `controller:` section of model.yaml against the published rules of §4, written out
//! here from the document's numbers (no code of the defaults shared).

// The published valve bounds are the four-digit numbers 0.7071 and 1.4142.
#![allow(clippy::approx_constant)]
// Parameters are indexed as in the document (θ1 … θ13) across several arrays.
#![allow(clippy::needless_range_loop)]

use super::*;
use crate::model::Model;

fn model_text() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../model.yaml")).expect("model.yaml")
}

fn model() -> Model {
    Model::from_str_named(&model_text(), "model.yaml").unwrap_or_else(|e| panic!("{e}"))
}

/// A number as printed, and half a unit of its last printed digit (`"−7.4253"` → (−7.4253,
/// 5e-5); `"5.02655e-3"` → (5.02655e-3, 5e-9)).
fn printed(s: &str) -> (f64, f64) {
    let s = s.trim().replace('−', "-");
    let (mantissa, exponent) = match s.split_once('e') {
        Some((m, e)) => (m.to_string(), e.parse::<i32>().expect("exponent")),
        None => (s.clone(), 0),
    };
    let decimals = mantissa.split_once('.').map_or(0, |(_, d)| d.len()) as i32;
    (s.parse().expect("a number"), 0.5 * 10f64.powi(exponent - decimals))
}

/// The θ_true example vector printed in vdc-control.md §4 for the body of frame `frame`.
fn doc_example(frame: &str) -> Vec<(f64, f64)> {
    let doc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/vdc-control.md"))
        .expect("docs/vdc-control.md");
    let start = format!("- {frame} = [");
    let line = doc.lines().find(|l| l.starts_with(&start)).unwrap_or_else(|| panic!("no `{start}` line"));
    let list = line[start.len()..].trim_end().trim_end_matches(']');
    list.split(',').map(printed).collect()
}

/// The body of `model` on frame `frame`.
fn body_on<'m>(model: &'m Model, frame: &str) -> (usize, &'m Body) {
    let f = model.frame_id(frame).expect("frame");
    model.bodies.iter().enumerate().find(|(_, b)| b.frame == f).expect("body")
}

/// Mismatches between θ and a printed vector, beyond one unit of the last printed digit (zeros
/// exactly); the worst |difference| / (one unit) is added to `worst`.
fn mismatches(theta: &[f64], doc: &[(f64, f64)], scale: f64, worst: &mut f64) -> Vec<String> {
    let mut out = Vec::new();
    assert_eq!(theta.len(), doc.len());
    for (k, (&x, &(d, half))) in theta.iter().zip(doc).enumerate() {
        let (d, unit) = (scale * d, 2.0 * scale.abs() * half);
        if d == 0.0 {
            if x != 0.0 {
                out.push(format!("θ{}: {x}, printed 0", k + 1));
            }
            continue;
        }
        *worst = worst.max((x - d).abs() / unit);
        if (x - d).abs() > unit {
            out.push(format!("θ{}: {x}, printed {d} ± {unit}", k + 1));
        }
    }
    out
}

#[test]
fn body_defaults_reproduce_the_printed_true_parameters() {
    let model = model();
    let defaults = ControllerSpec::defaults(&model);
    let mut worst: f64 = 0.0;
    for frame in ["B11", "P32", "B52"] {
        let doc = doc_example(frame);
        assert_eq!(doc.len(), 13, "{frame}: the document prints 13 parameters");
        let (k, body) = body_on(&model, frame);
        let p = &defaults.bodies[k].parameters;
        // θ_true itself, and the published rules on it (§2.4): initial 0.9·θ, bounds
        // [0.7, 1.3]·θ with the ends swapped where θ < 0, zeros frozen at 0.
        let lower: Vec<f64> = (0..13).map(|i| if doc[i].0 < 0.0 { p.upper[i] } else { p.lower[i] }).collect();
        let upper: Vec<f64> = (0..13).map(|i| if doc[i].0 < 0.0 { p.lower[i] } else { p.upper[i] }).collect();
        for (what, values, scale) in [
            ("θ_true", body_parameters(body).to_vec(), 1.0),
            ("θ̂(0)", p.initial.to_vec(), 0.9),
            ("θ⁻ (θ⁺ where θ < 0)", lower, 0.7),
            ("θ⁺ (θ⁻ where θ < 0)", upper, 1.3),
        ] {
            let bad = mismatches(&values, &doc, scale, &mut worst);
            assert!(bad.is_empty(), "{frame} {what}: {bad:?}");
        }
        for i in 0..13 {
            assert!(p.lower[i] <= p.initial[i] && p.initial[i] <= p.upper[i], "{frame} θ{}", i + 1);
            if doc[i].0 == 0.0 {
                assert_eq!((p.lower[i], p.upper[i]), (0.0, 0.0), "{frame} θ{} is frozen", i + 1);
            }
        }
        assert_eq!(defaults.bodies[k].gain, [5.0; 6]);
        assert_eq!(p.rate, [10.0; 13]);
    }
    // The document prints 5 significant digits, not always rounded once: B11's Iyy 0.54237481
    // is printed 0.54238. Measured: the worst difference is 0.55 units of the last printed
    // digit; the bound is one unit.
    assert!(worst <= 1.0, "worst {worst}");

    // Negative controls: the comparison catches a slip of one unit in the last printed digit of
    // any non-zero entry, and the inertia convention's sign (products of inertia added instead
    // of subtracted, the "SolidWorks convention" of the published tensors).
    let (_, b11) = body_on(&model, "B11");
    let theta = body_parameters(b11);
    let doc = doc_example("B11");
    for i in (0..13).filter(|&i| doc[i].0 != 0.0) {
        let mut slipped = doc.clone();
        slipped[i].0 += 4.0 * doc[i].1; // two units of the last digit
        assert!(!mismatches(&theta, &slipped, 1.0, &mut 0.0).is_empty(), "a slip in θ{} must show", i + 1);
    }
    let mut flipped = b11.clone();
    for (r, c) in [(0, 1), (1, 0), (0, 2), (2, 0), (1, 2), (2, 1)] {
        flipped.inertia[(r, c)] = -flipped.inertia[(r, c)];
    }
    assert!(!mismatches(&body_parameters(&flipped), &doc, 1.0, &mut 0.0).is_empty());
}

/// Every difference between a cylinder's controller data and the published one of §4, written
/// out from the document's printed numbers: `factors` = (θ̂_d(0), θ̂_v(0), θ̂_f(0)) factors,
/// `gains` = (k_x, k_f), `c` = the printed valve coefficient, `areas` = the printed Aa, Ab.
fn cylinder_mismatches(
    name: &str,
    got: &CylinderControl,
    factors: (f64, f64, f64),
    gains: (f64, f64),
    c: &str,
    areas: (&str, &str),
) -> Vec<String> {
    let mut out = Vec::new();
    let mut close = |what: String, x: f64, (want, tol): (f64, f64)| {
        if (x - want).abs() > tol {
            out.push(format!("{name} {what}: {x:e}, want {want:e} ± {tol:e}"));
        }
    };
    let exact = |v: f64| (v, 0.0);
    // Computed from exact numbers: equal to rounding.
    let rel = |v: f64| (v, 1e-12 * v.abs());
    close("k_x".into(), got.position_gain, exact(gains.0));
    close("k_f".into(), got.force_gain, exact(gains.1));
    // θ_d = [1/β, Aa, Ab, c_l], β = 800e6 Pa, c_l = 1e-16 (§4); the areas' bounds [Aa, Aa],
    // [Ab, Ab] freeze them at the true values whatever the factor (§7.4).
    let (aa, ab) = (printed(areas.0), printed(areas.1));
    let (fd, fv, ff) = factors;
    let beta = 1.0 / 800e6;
    let d = &got.hydraulic;
    let want_d = [(fd * beta, 0.5 * beta, 1.5 * beta), (aa.0, aa.0, aa.0), (ab.0, ab.0, ab.0)];
    let tol_d = [0.0, aa.1, ab.1];
    for (k, ((i, lo, hi), tol)) in want_d.iter().zip(tol_d).enumerate() {
        let t = |v: f64| if tol == 0.0 { rel(v) } else { (v, tol) };
        close(format!("θ̂_d(0)[{k}]"), d.initial[k], t(*i));
        close(format!("θ_d⁻[{k}]"), d.lower[k], t(*lo));
        close(format!("θ_d⁺[{k}]"), d.upper[k], t(*hi));
    }
    close("θ̂_d(0)[3]".into(), d.initial[3], rel(fd * 1e-16));
    close("θ_d⁻[3]".into(), d.lower[3], rel(1e-18));
    close("θ_d⁺[3]".into(), d.upper[3], rel(1e-14));
    for k in 0..4 {
        close(format!("ρ_d[{k}]"), d.rate[k], exact(1e-17));
    }
    // θ_v: all four Q_N/√Δp_N as printed, times the factor; bounds [0.7071, 1.4142]·θ̂_v(0).
    let (c, c_tol) = printed(c);
    for k in 0..4 {
        let v = &got.valve;
        close(format!("θ̂_v(0)[{k}]"), v.initial[k], (fv * c, fv * c_tol));
        close(format!("θ_v⁻[{k}]"), v.lower[k], (0.7071 * fv * c, 0.7071 * fv * c_tol));
        close(format!("θ_v⁺[{k}]"), v.upper[k], (1.4142 * fv * c, 1.4142 * fv * c_tol));
        close(format!("ρ_v[{k}]"), v.rate[k], exact(1e-17));
    }
    // θ_f: the factor times the nominal [4000, 4000, 0, 3000, 3000, 0, 0]; absolute bounds.
    let nominal = [4000.0, 4000.0, 0.0, 3000.0, 3000.0, 0.0, 0.0];
    let lb = [0.0, 0.0, -2000.0, 0.0, 0.0, 0.0, 0.0];
    let ub = [6000.0, 6000.0, 1000.0, 6000.0, 6000.0, 1000.0, 1000.0];
    for k in 0..7 {
        let f = &got.friction;
        close(format!("θ̂_f(0)[{k}]"), f.initial[k], rel(ff * nominal[k]));
        close(format!("θ_f⁻[{k}]"), f.lower[k], exact(lb[k]));
        close(format!("θ_f⁺[{k}]"), f.upper[k], exact(ub[k]));
        close(format!("ρ_f[{k}]"), f.rate[k], exact(1e5));
    }
    if !got.friction_compensation {
        out.push(format!("{name}: friction compensation off"));
    }
    out
}

/// The published cylinder data (§4), lift, tilt, extension.
type Published = (&'static str, (f64, f64, f64), (f64, f64), &'static str, (&'static str, &'static str));
const PUBLISHED: [Published; 3] = [
    ("lift", (0.95, 0.97, 0.9), (5e-3, 2e-8), "6.29941e-7", ("5.02655e-3", "3.43612e-3")),
    ("tilt", (1.05, 1.05, 1.1), (5e-3, 2e-8), "6.29941e-7", ("5.02655e-3", "3.43612e-3")),
    ("extension", (1.1, 1.0, 0.9), (1e-3, 8e-9), "2.51976e-7", ("1.96350e-3", "1.25664e-3")),
];

fn all_cylinder_mismatches(spec: &ControllerSpec) -> Vec<String> {
    assert_eq!(spec.cylinders.len(), 3);
    PUBLISHED
        .iter()
        .zip(&spec.cylinders)
        .flat_map(|((name, factors, gains, c, areas), got)| {
            cylinder_mismatches(name, got, *factors, *gains, c, *areas)
        })
        .collect()
}

#[test]
fn the_explicit_section_of_model_yaml_is_the_published_controller() {
    let model = model();
    let c = &model.controller;
    assert_eq!(c.sample_time, 1e-3);
    assert_eq!(c.joint_gain, [3.0; 3]);
    assert_eq!(c.cartesian.gain, [6.0; 3]);
    assert_eq!(c.cartesian.axes, [true, true, false]);
    assert_eq!(c.cartesian.damping, 0.0);
    assert_eq!(c.input_filter, Some(24.0));
    assert_eq!(c.required_acceleration, RequiredAcceleration::Analytic);
    assert_eq!(c.force_rate_filter, 8.0);
    assert!(c.adapt);
    // The bodies' section is the published rule, which the test above checks against the
    // document; the defaults are that rule too.
    assert_eq!(c.bodies, ControllerSpec::defaults(&model).bodies);
    assert_eq!(c.bodies.len(), 11);
    let bad = all_cylinder_mismatches(c);
    assert!(bad.is_empty(), "{}", bad.join("\n"));

    // The plant data: friction nominal and leakage of §4 on every cylinder.
    for cyl in &model.cylinders {
        assert_eq!(cyl.leakage, Some(1e-16), "{}", cyl.name);
        let f = cyl.friction.unwrap_or_else(|| panic!("{} has friction", cyl.name));
        assert_eq!(f.parameters, [4000.0, 4000.0, 0.0, 3000.0, 3000.0, 0.0, 0.0]);
        assert_eq!(
            (f.bristle, f.standstill, f.softening, f.viscous_scale, f.standstill_filter),
            (5e-4, 3e4, 1.0, 5.0, 10.0)
        );
    }

    // Negative control: the defaults (factors 1, one set of gains) are not the published
    // cylinder data, and the comparison says where.
    let defaults = all_cylinder_mismatches(&ControllerSpec::defaults(&model));
    for expected in ["lift θ̂_d(0)[0]", "tilt θ̂_v(0)[0]", "extension k_x", "extension θ̂_f(0)[0]"] {
        assert!(defaults.iter().any(|m| m.starts_with(expected)), "{expected} not caught: {defaults:?}");
    }
    assert!(defaults.iter().all(|m| !m.starts_with("extension θ̂_v")), "the extension's valve factor is 1");
}

/// model.yaml with its `controller:` section replaced by `section` (None: removed).
fn with_section(section: Option<&str>) -> Result<Model, crate::model::ModelErrors> {
    let text = model_text();
    let start = text.find("\ncontroller:\n").expect("a controller: section") + 1;
    // The section ends at a blank line, or at the end of the file.
    let end = text[start..].find("\n\n").map_or(text.len(), |k| start + k + 1);
    let replaced = format!("{}{}{}", &text[..start], section.unwrap_or(""), &text[end..]);
    Model::from_str_named(&replaced, "model.yaml")
}

#[test]
fn the_forms_of_the_section_mean_what_they_say() {
    let without = with_section(None).expect("loads without a section");
    assert_eq!(without.controller, ControllerSpec::defaults(&without));
    // Every number of the defaults, from the document (§4) again.
    assert_eq!(without.controller.input_filter, Some(24.0));
    assert_eq!(without.controller.cylinders[2].position_gain, 5e-3);
    assert_eq!(without.controller.cylinders[0].hydraulic.initial[1], without.cylinders[0].piston_area());

    let load = |s: &str| with_section(Some(s)).unwrap_or_else(|e| panic!("{s}: {e}")).controller;
    let named = load("controller:\n  joint_gain: { x3: 2, theta1: 4 }\n");
    assert_eq!(named.joint_gain, [4.0, 3.0, 2.0], "unnamed coordinates keep the default");
    assert_eq!(load("controller:\n  input_filter: off\n").input_filter, None);
    assert_eq!(
        load("controller:\n  required_acceleration: { difference: 8 }\n").required_acceleration,
        RequiredAcceleration::Difference { cutoff: 8.0 }
    );
    let c = load("controller:\n  cartesian: { gain: [1, 2, 3], axes: [z] }\n  adapt: false\n");
    assert_eq!((c.cartesian.gain, c.cartesian.axes, c.adapt), ([1.0, 2.0, 3.0], [false, false, true], false));
    let c = load(
        "controller:\n  bodies:\n    gain: [1, 2, 3, 4, 5, 6]\n    overrides:\n      end_object: { rate: 0, initial: 1 }\n",
    );
    let (k, body) = body_on(&without, "P32");
    assert_eq!(c.bodies[k].parameters.initial, body_parameters(body), "initial factor 1 is the truth");
    assert_eq!(c.bodies[k].parameters.rate, [0.0; 13]);
    assert_eq!(c.bodies[k].gain, [1.0, 2.0, 3.0, 4.0, 5.0, 6.0], "the override keeps the common gain");
    assert_eq!(c.bodies[0].parameters, without.controller.bodies[0].parameters);

    // Frozen parameters start at their bound whatever the factor: the published θ̂_d(0) factor
    // puts the areas outside [Aa, Aa], and the clamp restores them (§7.4).
    let c = load("controller:\n  cylinders:\n    lift: { hydraulic: { initial: 0.5 } }\n");
    let (aa, ab) = (without.cylinders[0].piston_area(), without.cylinders[0].annulus_area());
    assert_eq!(c.cylinders[0].hydraulic.initial[..3], [0.5 / 800e6, aa, ab]);
    let c = load(
        "controller:\n  cylinders:\n    tilt: { friction_compensation: false, friction: { initial: 0 } }\n",
    );
    assert!(!c.cylinders[1].friction_compensation && c.cylinders[1].friction.initial == [0.0; 7]);
}

#[test]
fn the_fingerprint_follows_the_controller_only_where_it_changes_the_numbers() {
    let without = with_section(None).expect("loads").fingerprint;
    assert_eq!(with_section(Some("controller:\n  adapt: true\n")).expect("loads").fingerprint, without);
    assert_ne!(with_section(Some("controller:\n  adapt: false\n")).expect("loads").fingerprint, without);
    assert_ne!(model().fingerprint, without, "model.yaml's section is not the defaults");
}

#[test]
fn exact_parameters_start_at_the_truth_without_friction_compensation() {
    let model = model();
    let exact = model.controller.with_exact_parameters(&model);
    for (b, body) in exact.bodies.iter().zip(&model.bodies) {
        assert_eq!(b.parameters.initial, body_parameters(body));
    }
    let h = model.hydraulics.as_ref().expect("hydraulics");
    for (c, cyl) in exact.cylinders.iter().zip(&model.cylinders) {
        assert_eq!(c.hydraulic.initial, hydraulic_parameters(cyl, h));
        assert_eq!(c.valve.initial, valve_parameters(cyl, h));
        assert!(!c.friction_compensation);
    }
}

#[test]
fn odd_values_anywhere_in_the_section_are_errors_not_panics() {
    let text = model_text();
    let start = text.find("\ncontroller:\n").expect("a controller: section") + 1;
    let end = text[start..].find("\n\n").map_or(text.len(), |k| start + k);
    let section = &text[start..end];
    // Every number of the section and of the cylinders' friction and leakage lines, in turn.
    let mut numbers: Vec<(usize, usize)> = Vec::new();
    let mut offset = 0;
    for line in text.split_inclusive('\n') {
        let code = line.split('#').next().unwrap_or_default();
        let in_scope =
            (start..end).contains(&offset) || code.contains("friction") || code.contains("leakage");
        let mut token: Option<usize> = None;
        for (k, c) in code.char_indices().chain([(code.len(), ' ')]) {
            let part = c.is_ascii_alphanumeric() || c == '.' || c == '-' || c == '_';
            match token {
                None if part => token = Some(k),
                Some(t) if !part => {
                    if in_scope
                        && code[t..k].trim_start_matches('-').starts_with(|c: char| c.is_ascii_digit())
                    {
                        numbers.push((offset + t, offset + k));
                    }
                    token = None;
                }
                _ => {}
            }
        }
        offset += line.len();
    }
    assert!(numbers.len() > 100, "{} numbers found", numbers.len());
    let mut refused = 0;
    for &(i, j) in &numbers {
        for odd in ["0", "-1", "1e300", "nan", "[1, 2]", "{}"] {
            let variant = format!("{}{odd}{}", &text[..i], &text[j..]);
            // No panic; errors are located.
            if let Err(e) = Model::from_str_named(&variant, "model.yaml") {
                refused += 1;
                assert!(e.0.iter().all(|e| e.line.is_some() || e.path.is_empty()), "{e}");
            }
        }
    }
    assert!(refused > numbers.len(), "most odd values are refused ({refused})");
    assert!(!section.is_empty());
}
