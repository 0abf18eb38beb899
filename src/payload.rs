//! A weighed payload written into a model file (`vdcgen identify --weigh -o identified.yaml`):
//! the input file as the user wrote it, comments and layout kept, with one more body, a point
//! mass at the end effector, appended to its `bodies:` list, as
//! `docs/examples/iha_200kg_load.yaml` adds its load to model.yaml.
//!
//! The body is written into the text rather than through a YAML serializer, which would drop
//! every comment and reorder nothing useful; the result is then read back as a model and must
//! be the input model with exactly that body, or nothing is written.

use crate::codegen::model::{Body, Model, ModelErrors};

/// Why a payload cannot be written into a model file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PayloadFileError {
    /// The payload's mass or a determined component of its centre of mass is not finite.
    #[error("the weighed payload is not finite (mass {mass} kg, centre of mass {com:?} m)")]
    NotFinite {
        /// Mass, kg.
        mass: f64,
        /// Centre of mass, m.
        com: [f64; 3],
    },
    /// The file has no top-level block list `bodies:` to append to.
    #[error(
        "{file}: no top-level `bodies:` written as a block list (`bodies:` on a line of its own, \
         then `  - name: …` items): the payload is appended to it"
    )]
    NoBodies {
        /// The model file.
        file: String,
    },
    /// The written text does not read back as the input model with the payload.
    #[error("{file}: the model with the payload added does not read back as expected: {message}")]
    ReadBack {
        /// The model file.
        file: String,
        /// What differs.
        message: String,
    },
    /// The written text is not a valid model.
    #[error(transparent)]
    Model(#[from] ModelErrors),
}

/// The payload's body name: `weighed_payload`, or with a number if the model has that name.
fn body_name(model: &Model) -> String {
    let taken = |n: &str| model.bodies.iter().any(|b| b.name == n);
    let mut name = "weighed_payload".to_string();
    let mut k = 2;
    while taken(&name) {
        name = format!("weighed_payload_{k}");
        k += 1;
    }
    name
}

/// The text of the model file `text` (read as `model`, from `file`) with a point mass `mass`
/// at `com` (end-effector axes) on the end effector's frame appended to `bodies:`. A NaN
/// component of `com` (one the log does not determine) is written as 0 with a comment saying
/// so. Numbers are written in full precision (the shortest decimal that reads back to the same
/// `f64`).
pub fn with_payload(
    text: &str,
    model: &Model,
    file: &str,
    mass: f64,
    com: [f64; 3],
) -> Result<String, PayloadFileError> {
    if !mass.is_finite() || com.iter().any(|c| c.is_infinite()) {
        return Err(PayloadFileError::NotFinite { mass, com });
    }
    let lines: Vec<&str> = text.split_inclusive('\n').collect();
    let no_bodies = || PayloadFileError::NoBodies { file: file.to_string() };
    let start = lines
        .iter()
        .position(|l| {
            l.strip_prefix("bodies:").is_some_and(|rest| {
                let rest = rest.trim();
                rest.is_empty() || rest.starts_with('#')
            })
        })
        .ok_or_else(no_bodies)?;
    // The block runs while lines are indented, list items, blank or comments; it ends before
    // the last of its indented lines (a comment at column 0 after it is the next key's).
    let mut last = None;
    let mut indent = None;
    for (k, l) in lines.iter().enumerate().skip(start + 1) {
        let body = l.trim_end_matches(['\n', '\r']);
        let content = body.trim_start();
        if content.is_empty() || (content.starts_with('#') && !body.starts_with([' ', '-'])) {
            continue;
        }
        if !body.starts_with([' ', '-']) {
            break;
        }
        if indent.is_none() && content.starts_with("- ") {
            indent = Some(body.len() - content.len());
        }
        last = Some(k);
    }
    let (last, indent) = (last.ok_or_else(no_bodies)?, indent.ok_or_else(no_bodies)?);
    let name = body_name(model);
    let frame = &model.frames[model.end_effector.0].name;
    let (item, key) = (" ".repeat(indent), " ".repeat(indent + 2));
    let undetermined: Vec<&str> =
        ["x", "y", "z"].iter().zip(&com).filter(|(_, c)| c.is_nan()).map(|(n, _)| *n).collect();
    let known = com.map(|c| if c.is_nan() { 0.0 } else { c });
    let mut body = format!(
        "\n{item}# weighed by `vdcgen identify --weigh`: a point mass at the end effector\n\
         {item}- name: {name}\n{key}frame: {frame}\n{key}mass: {mass:?}\n{key}com: [{:?}, {:?}, {:?}]\n",
        known[0], known[1], known[2]
    );
    if !undetermined.is_empty() {
        body += &format!("{key}# com {}: not determined by the log, written as 0\n", undetermined.join(", "));
    }
    body += &format!("{key}inertia: [[0, 0, 0], [0, 0, 0], [0, 0, 0]]\n");
    let mut out: String = lines[..=last].concat();
    if !out.ends_with('\n') {
        out.push('\n');
    }
    out += &body;
    out += &lines[last + 1..].concat();
    check_read_back(&out, model, file, &name, mass, known)?;
    Ok(out)
}

/// The written text must be `model` and one body more, exactly as meant.
fn check_read_back(
    text: &str,
    model: &Model,
    file: &str,
    name: &str,
    mass: f64,
    com: [f64; 3],
) -> Result<(), PayloadFileError> {
    let mut back = Model::from_str_named(text, file)?;
    let differs = |message: String| PayloadFileError::ReadBack { file: file.to_string(), message };
    let added: Option<Body> = back.bodies.pop();
    let Some(b) = added else { return Err(differs("no bodies".into())) };
    if b.name != name
        || b.frame != model.end_effector
        || b.mass != mass
        || b.com != nalgebra::Vector3::from(com)
    {
        return Err(differs(format!("the last body is {b:?}")));
    }
    // The rest as it was: what the file describes (the fingerprint, the warnings' lines and
    // the controller's per-body data follow from the new body and are not compared).
    let m = model;
    let same = [
        ("name", back.name == m.name),
        ("gravity", back.gravity == m.gravity),
        ("frames", back.frames == m.frames),
        ("bodies", back.bodies == m.bodies),
        ("cylinders", back.cylinders == m.cylinders),
        ("drives", back.drives == m.drives),
        ("structures", back.structures == m.structures),
        ("coordinates", back.coordinates == m.coordinates),
        ("end_effector", back.end_effector == m.end_effector),
        ("hydraulics", back.hydraulics == m.hydraulics),
        ("reference_motion", back.reference_motion == m.reference_motion),
        ("cartesian_motion", back.cartesian_motion == m.cartesian_motion),
        ("joint_damping", back.joint_damping == m.joint_damping),
        ("warnings", back.warnings.len() == m.warnings.len()),
    ];
    if let Some((field, _)) = same.iter().find(|(_, ok)| !ok) {
        return Err(differs(format!("its `{field}` changed")));
    }
    Ok(())
}
