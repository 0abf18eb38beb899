//! The generated documentation that depends on the model: what each entry of `State::theta` is
//! (angle or stroke, what moves, what zero means), the end-effector frame of the wrench, the sign
//! of the cylinder forces and the errors of the functions, in the model's own names.
//!
//! Model text reaches these docs only as names that pass the identifier rule
//! ([`crate::ident::check`]: ASCII letters, digits and `_`, so nothing in them is markdown or
//! HTML), in backticks, inside string literals that `proc_macro2` escapes; a name that fails
//! (the validator refuses those, so only a bypassed model has one) is replaced by the
//! emitter's identifier for it. Numbers are the model's, printed with four decimals.

use super::plan::Names;
use crate::model::{CoordinateKind, Model};

/// The model's spelling of a name (`Bc1`) when it is an identifier, else `fallback` (the
/// emitter's name for it).
pub fn name<'a>(model_name: &'a str, fallback: &'a str) -> &'a str {
    match crate::ident::check(model_name) {
        Ok(()) => model_name,
        Err(_) => fallback,
    }
}

/// Width the doc lines are wrapped to (the generated file's own formatter leaves docs alone).
const WIDTH: usize = 92;

/// `text` as doc lines of at most [`WIDTH`] characters where its words allow, the first
/// starting with `first`, the others with `rest` (a list item's continuation indent).
fn wrap(text: &str, first: &str, rest: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut line = first.to_string();
    let mut empty = true;
    // Words, a code span (`q = θ - 2.0735`) kept as one.
    let mut words: Vec<String> = Vec::new();
    for w in text.split(' ').filter(|w| !w.is_empty()) {
        match words.last_mut() {
            Some(last) if last.matches('`').count() % 2 == 1 => {
                last.push(' ');
                last.push_str(w);
            }
            _ => words.push(w.to_string()),
        }
    }
    for word in &words {
        if !empty && line.chars().count() + 1 + word.chars().count() > WIDTH {
            out.push(std::mem::replace(&mut line, rest.to_string()));
            empty = true;
        }
        if !empty {
            line.push(' ');
        }
        line.push_str(word);
        empty = false;
    }
    out.push(line);
    out
}

/// `x` with four decimals.
fn num(x: f64) -> String {
    format!("{x:.4}")
}

/// `q = offset + sign·θ` in words: `q = θ - 2.0736`.
fn joint_angle(offset: f64, sign: f64) -> String {
    let theta = if sign < 0.0 { "-θ" } else { "θ" };
    if offset == 0.0 {
        format!("q = {theta}")
    } else if offset < 0.0 {
        format!("q = {theta} - {}", num(-offset))
    } else {
        format!("q = {theta} + {}", num(offset))
    }
}

/// The doc lines of `State::theta`: one list item per coordinate, in state order, saying whether
/// it is an angle (rad) or a stroke (m), what it moves and what zero means (the seed's frame
/// conventions: revolute joints turn about the local z axis, prismatic ones slide along the
/// local x axis).
pub fn theta(model: &Model, names: &Names) -> Vec<String> {
    let frame = |id: crate::model::FrameId| name(&model.frame(id).name, &names.frames[id.0]).to_string();
    let cylinder = |c: usize| name(&model.cylinders[c].name, &names.cylinders[c]).to_string();
    let mut items = vec![String::new(); model.coordinates.len()];
    for s in &model.structures {
        let r = &s.revolute;
        let (lo, hi) =
            r.stroke_range(model.cylinders[r.cylinder].stroke, model.coordinates[r.coordinate].home);
        items[r.coordinate] = format!(
            "angle, rad, turned by cylinder `{}`: the joint angle `{}` turns frame `{}` about the z axis \
             of `{}`, from `{}`'s x axis (pivot to joint) to `{}`'s (joint to rod tip), counterclockwise \
             positive; θ = 0 is q = {} rad. Home {}; the stroke fits for θ in [{}, {}] (`STROKE_RANGES`).",
            cylinder(r.cylinder),
            joint_angle(r.offset, r.sign),
            frame(r.joint),
            frame(r.base),
            frame(r.base),
            frame(r.joint),
            num(r.offset),
            num(model.coordinates[r.coordinate].home),
            num(lo),
            num(hi),
        );
        for p in &s.prismatic {
            let rod = &model.frame(p.rod_frame);
            let along = rod.parent.map(frame).unwrap_or_else(|| "the world".to_string());
            items[p.coordinate] = format!(
                "stroke, m, of cylinder `{}`: frame `{}` slides along the x axis of `{along}`; 0 is the \
                 rod fully retracted, {} fully extended (`STROKE_LIMITS`). Home {}.",
                cylinder(p.cylinder),
                frame(p.rod_frame),
                num(model.cylinders[p.cylinder].stroke),
                num(model.coordinates[p.coordinate].home),
            );
        }
    }
    for (k, d) in model.drives.iter().enumerate() {
        let f = model.frame(d.frame);
        let parent = f.parent.map(frame).unwrap_or_else(|| "the world".to_string());
        items[d.coordinate] = format!(
            "angle, rad, of drive `{}`: the joint angle `{}` turns frame `{}` relative to `{parent}` \
             about its own z axis (the joint axis), counterclockwise positive; q = 0 is its mounting \
             rotation in the model, θ = 0 is q = {} rad. Home {}.",
            name(&d.name, &names.drives[k]),
            joint_angle(d.offset, d.sign),
            frame(d.frame),
            num(d.offset),
            num(model.coordinates[d.coordinate].home),
        );
    }
    let mut out = vec![
        " Independent coordinates, in `COORDINATE_NAMES` order: angles in rad, strokes in m.".to_string(),
        String::new(),
    ];
    for (i, (c, item)) in model.coordinates.iter().zip(items).enumerate() {
        let unit = match c.kind {
            CoordinateKind::Angle => "an angle",
            CoordinateKind::Length => "a stroke",
        };
        let item = if item.is_empty() { format!("{unit}.") } else { item };
        let text = format!("`theta[{i}]`, `{}`: {item}", name(&c.name, &names.coordinates[i]));
        out.extend(wrap(&text, " - ", "   "));
    }
    out
}

/// The doc line of `State::wrench`: the end-effector frame by name, the moment point, the sign.
pub fn wrench(model: &Model, names: &Names) -> Vec<String> {
    let ee = name(&model.frame(model.end_effector).name, &names.frames[model.end_effector.0]);
    wrap(
        &format!(
            "Wrench `[fx, fy, fz, mx, my, mz]` (N, N·m) that the end effector exerts **on** its \
             environment, in the axes of frame `{ee}` (the end effector), the moment about `{ee}`'s \
             origin. Holding a payload of mass `m`, the end effector pushes it up: the force is `-m·g` \
             (against gravity) in those axes. Zero in free motion."
        ),
        " ",
        " ",
    )
}

/// The doc lines of `cylinder_forces`: what a force is, its sign, its errors.
pub fn cylinder_forces() -> Vec<String> {
    [
        " The cylinder forces alone, N, in `CYLINDER_NAMES` order: the axial force each cylinder",
        " exerts for `state`'s motion, against gravity, inertia and `state.wrench`.",
        "",
        " A force is positive when the cylinder pushes its rod out (extends; the piston side pushes:",
        " `f = p_A PISTON_AREAS[i] - p_B ANNULUS_AREAS[i]` with chamber pressures `p_A`, `p_B`) and",
        " negative when it pulls the rod in: `f·ẋ` is the power the cylinder delivers, `ẋ` the",
        " stroke rate.",
        "",
        " # Errors",
        " - [`DomainError::NonFinite`]: an input of `state` is NaN or infinite.",
        " - [`DomainError::CoordinateOutOfRange`]: a coordinate of `state.theta` is outside its",
        "   `COORDINATE_RANGES` (checked before anything is computed; the message names the likely",
        "   unit mistake: degrees for radians, millimetres for metres).",
        " - [`DomainError::StrokeOutOfRange`]: `state.theta` drives a cylinder outside its stroke",
        "   (its message names the coordinate and the range of it where the stroke fits,",
        "   `STROKE_RANGES`).",
        " - [`DomainError::Branch`]: a cylinder triangle is assembled the other way round than at",
        "   `HOME` (a coordinate beyond a flat triangle).",
        " - [`DomainError::Singular`]: a rod is aligned with its link (`|sin|` below `SINGULAR_SIN`).",
        " - [`DomainError::TooLarge`]: a force is not finite: a rate, acceleration, wrench or",
        "   parameter is too large for `f64` arithmetic (the error names the largest).",
    ]
    .map(String::from)
    .to_vec()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_keep_the_model_spelling_unless_they_are_not_identifiers() {
        assert_eq!(name("Bc1", "bc1"), "Bc1");
        for bad in ["a`b", "<b>x</b>", "a b", "fn", "*x*"] {
            assert_eq!(name(bad, "frame3"), "frame3", "{bad}");
        }
    }

    #[test]
    fn joint_angles_read_as_written() {
        assert_eq!(joint_angle(-2.0736, 1.0), "q = θ - 2.0736");
        assert_eq!(joint_angle(0.5, -1.0), "q = -θ + 0.5000");
        assert_eq!(joint_angle(0.0, 1.0), "q = θ");
    }

    #[test]
    fn wrapping_keeps_every_word_and_the_width() {
        let text = "word ".repeat(60);
        let lines = wrap(&text, " - ", "   ");
        assert!(lines.len() > 2 && lines.iter().all(|l| l.chars().count() <= WIDTH), "{lines:?}");
        assert!(lines[0].starts_with(" - word") && lines[1].starts_with("   word"));
        assert_eq!(lines.iter().map(|l| l.matches("word").count()).sum::<usize>(), 60);
        let lines = wrap(&format!("{}`a b c` d", "x ".repeat(44)), " ", " ");
        assert_eq!(lines[1], " `a b c` d", "{lines:?}");
    }

    /// The default model and every test model (drives, several prismatic stages, mirrored
    /// triangles): one item per coordinate, in order, with its kind.
    #[test]
    fn theta_names_every_coordinate_with_its_kind() {
        let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
        let mut paths = vec![format!("{root}/model.yaml")];
        let mut tests: Vec<String> = std::fs::read_dir(format!("{root}/tests/models"))
            .unwrap()
            .map(|e| e.unwrap().path().display().to_string())
            .filter(|p| p.ends_with(".yaml"))
            .collect();
        tests.sort();
        assert!(tests.len() >= 3, "{tests:?}");
        paths.extend(tests);
        for path in &paths {
            let model = Model::from_path(path).unwrap();
            let lines = theta(&model, &Names::new(&model));
            let items: Vec<&String> = lines.iter().filter(|l| l.starts_with(" - ")).collect();
            assert_eq!(items.len(), model.coordinates.len(), "{path}");
            for (i, c) in model.coordinates.iter().enumerate() {
                let kind = match c.kind {
                    CoordinateKind::Angle => "angle, rad",
                    CoordinateKind::Length => "stroke, m",
                };
                let want = format!(" - `theta[{i}]`, `{}`: {kind}", c.name);
                assert!(items[i].starts_with(&want), "{path}: {} vs {want}", items[i]);
            }
        }
        let model = Model::from_path(&paths[0]).unwrap();
        let lines = theta(&model, &Names::new(&model));
        let items: Vec<&String> = lines.iter().filter(|l| l.starts_with(" - ")).collect();
        assert_eq!(items.len(), model.coordinates.len());
        for (i, c) in model.coordinates.iter().enumerate() {
            let line = items[i];
            assert!(line.starts_with(&format!(" - `theta[{i}]`, `{}`: ", c.name)), "{line}");
            let kind = match c.kind {
                CoordinateKind::Angle => "angle, rad",
                CoordinateKind::Length => "stroke, m",
            };
            assert!(line.contains(kind), "{line}");
        }
        // The model's spelling of frames, not the identifiers'.
        assert!(lines.concat().contains("`B11` about the z axis of `Bc1`"), "{lines:?}");
        assert!(wrench(&model, &Names::new(&model)).concat().contains("frame `D22`"));
    }
}
