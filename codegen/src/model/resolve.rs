//! From the file as written ([`schema`]) to a checked [`Model`]: constants evaluated, names
//! checked, frame names resolved to ids and sorted parents-first, segments expanded into their
//! frames, and every number checked for what it means physically (a triangle that closes, a
//! home inside the stroke, a reference motion inside the ranges).
//!
//! Every problem is collected (not only the first) and reported with its field path; the
//! locator turns paths into line and column. Only a YAML error (syntax, or a field of the wrong
//! shape) stops the read at once: nothing after it can be trusted.

use super::error::{ModelError, ModelErrors};
use super::expr::{self, Expr};
use super::locate::Locator;
use super::schema::{self, ModelFile, Num, Rotation};
use super::*;
use crate::emit::sanitize;
use std::collections::{HashMap, HashSet};
use std::f64::consts::PI;

use crate::vdc::domain::{COORDINATE_TOLERANCE as COORD_TOL, FLAT_SIN, STROKE_TOLERANCE as LENGTH_TOL};

/// Longest model name, characters.
const MAX_MODEL_NAME: usize = 80;

/// What the names of frames, bodies, cylinders, coordinates and structures may be.
const IDENT_RULE: &str = "an ASCII letter, then ASCII letters, digits or `_`, not a Rust keyword \
                          (e.g. `B11`, `lift_rod`)";

/// Where a declared frame hangs.
#[derive(Clone)]
enum Parent {
    /// The world: only the base frame.
    World,
    /// A frame named in the file; `path` is the field that names it and `what` starts the
    /// message when it does not exist ("frame `D1` is fixed to").
    Frame { name: String, path: String, what: String },
    /// Already reported as wrong: the frame is not placed and nothing more is said about it.
    Broken,
}

/// A frame as declared, before sorting.
struct Decl {
    name: String,
    parent: Parent,
    translation: Vector3<f64>,
    rotation: Matrix3<f64>,
    joint: Joint,
    /// Where it was declared, for errors.
    path: String,
}

struct Ctx {
    constants: HashMap<String, f64>,
    /// Constants whose definition was reported as wrong: expressions using them are not
    /// reported again.
    failed: HashSet<String>,
    errors: Vec<ModelError>,
    locator: Locator,
    /// [`Model::named_fields`], as the fields are read.
    named_fields: std::collections::BTreeMap<String, String>,
}

impl Ctx {
    fn error(&mut self, e: ModelError) {
        self.errors.push(e);
    }

    /// "line N" for a field path, to point from one error at another field.
    fn line_of(&self, path: &str) -> String {
        match self.locator.find(path) {
            Some((line, _)) => format!("line {line}"),
            None => path.to_string(),
        }
    }

    /// Evaluates a scalar; on error records it and returns NaN so resolution can go on.
    fn num(&mut self, n: &Num, path: &str) -> f64 {
        if let Num::Expr(src) = n {
            if self.constants.contains_key(src.trim()) {
                self.named_fields.insert(path.to_string(), src.trim().to_string());
            }
        }
        let (value, src) = match n {
            Num::Value(v) => (Ok(*v), None),
            Num::Expr(src) => match Expr::parse(src) {
                Ok(e) if e.identifiers().iter().any(|k| self.failed.contains(*k)) => return f64::NAN,
                parsed => (parsed.and_then(|e| e.eval(&|k| self.constants.get(k).copied())), Some(src)),
            },
        };
        match value {
            Ok(v) if v.is_finite() => v,
            Ok(v) => {
                self.error(ModelError::at(path, format!("value is {v}")).expected("a finite number"));
                f64::NAN
            }
            Err(e) => {
                let expected = match &e {
                    expr::ExprError::UndefinedConstant { name, .. } => {
                        let mut known: Vec<&str> = self.constants.keys().map(String::as_str).collect();
                        known.sort_unstable();
                        format!("a constant defined under `constants:`: {}", one_of(name, &known))
                    }
                    _ => "a number or an expression such as `atan2(374.261, 935)`".into(),
                };
                self.error(
                    ModelError::at(path, expr_message(&e, src.map_or("", String::as_str))).expected(expected),
                );
                f64::NAN
            }
        }
    }

    /// A scalar that must be > 0; `what` names it in the message ("bore").
    fn positive(&mut self, n: &Num, path: &str, what: &str) -> f64 {
        let v = self.num(n, path);
        if v.is_finite() && v <= 0.0 {
            self.error(
                ModelError::at(path, format!("{what} must be positive, found {v}"))
                    .expected(format!("a {what} > 0")),
            );
        } else if what == "length" && v.is_finite() && v < MIN_LENGTH {
            // A sub-micrometre lever arm would divide forces by almost nothing.
            self.error(
                ModelError::at(path, format!("length {v} m is too small to be a lever arm"))
                    .expected("a length of at least 1 µm"),
            );
        }
        v
    }

    fn vec3(&mut self, v: &schema::Vec3, path: &str) -> Vector3<f64> {
        Vector3::new(
            self.num(&v[0], &format!("{path}[0]")),
            self.num(&v[1], &format!("{path}[1]")),
            self.num(&v[2], &format!("{path}[2]")),
        )
    }

    fn mat3(&mut self, m: &[schema::Vec3; 3], path: &str) -> Matrix3<f64> {
        let rows: Vec<Vector3<f64>> = (0..3).map(|i| self.vec3(&m[i], &format!("{path}[{i}]"))).collect();
        Matrix3::from_rows(&[rows[0].transpose(), rows[1].transpose(), rows[2].transpose()])
    }

    /// An optional `[min, max]`: both finite and `min < max`, else `None` (reported).
    fn range(&mut self, r: &Option<[Num; 2]>, path: &str, unit: &str) -> Option<(f64, f64)> {
        let [a, b] = r.as_ref()?;
        let (lo, hi) = (self.num(a, &format!("{path}[0]")), self.num(b, &format!("{path}[1]")));
        if !(lo.is_finite() && hi.is_finite()) {
            return None;
        }
        if lo >= hi {
            self.error(
                ModelError::at(
                    path,
                    format!("range [{lo}, {hi}] {unit} is empty: its minimum is not below its maximum"),
                )
                .expected("`[min, max]` with min < max"),
            );
            return None;
        }
        Some((lo, hi))
    }

    fn rotation(&mut self, r: &Option<Rotation>, path: &str) -> Matrix3<f64> {
        match r {
            None => Matrix3::identity(),
            Some(Rotation::Matrix(m)) => {
                let m = self.mat3(m, path);
                if m.iter().all(|v| v.is_finite()) {
                    let err = (m.transpose() * m - Matrix3::identity()).abs().max();
                    if err > 1e-6 {
                        self.error(
                            ModelError::at(
                                path,
                                format!("rotation matrix is not orthonormal (largest |RᵀR − I| = {err:.2e})"),
                            )
                            .expected("rows of a rotation matrix, orthonormal within 1e-6"),
                        );
                    } else if m.determinant() < 0.0 {
                        self.error(
                            ModelError::at(
                                path,
                                format!(
                                    "rotation matrix has determinant {:.6}: a reflection, not a rotation",
                                    m.determinant()
                                ),
                            )
                            .expected("a proper rotation, determinant +1 (flip the sign of one row)"),
                        );
                    }
                }
                m
            }
            Some(Rotation::Axis(a)) => {
                let given = [(&a.x, 'x'), (&a.y, 'y'), (&a.z, 'z')];
                let set: Vec<_> = given.iter().filter(|(v, _)| v.is_some()).collect();
                if set.len() != 1 {
                    self.error(
                        ModelError::at(
                            path,
                            format!("an axis rotation names exactly one axis, this one names {}", set.len()),
                        )
                        .expected("`{ z: angle }` (or x or y), or a 3×3 matrix"),
                    );
                    return Matrix3::identity();
                }
                let (value, axis) = set[0];
                let angle = match value {
                    Some(v) => self.num(v, &format!("{path}.{axis}")),
                    None => 0.0,
                };
                let unit = match axis {
                    'x' => Vector3::x_axis(),
                    'y' => Vector3::y_axis(),
                    _ => Vector3::z_axis(),
                };
                *nalgebra::Rotation3::from_axis_angle(&unit, angle).matrix()
            }
        }
    }
}

/// A name as it may be shown in a one-line message (control characters escaped).
fn shown(name: &str) -> String {
    name.escape_debug().to_string()
}

/// The reason `sanitize::ident` refuses `name` (it must refuse it).
fn ident_refusal(name: &str) -> String {
    let Some(first) = name.chars().next() else {
        return "is empty".into();
    };
    if !first.is_ascii_alphabetic() {
        return format!("starts with `{}`", first.escape_debug());
    }
    if let Some(c) = name.chars().find(|c| !(c.is_ascii_alphanumeric() || *c == '_')) {
        return format!("contains `{}`", c.escape_debug());
    }
    "is a Rust keyword".into()
}

/// Names of one kind (frames, bodies, …): each an identifier, unique after ASCII case folding
/// (generated code folds case, so `B11` and `b11` would be one name).
struct NameSet {
    kind: &'static str,
    /// Folded name → (name as written, its field path).
    seen: HashMap<String, (String, String)>,
}

impl NameSet {
    fn new(kind: &'static str) -> NameSet {
        NameSet { kind, seen: HashMap::new() }
    }

    /// Checks and records `name` at `path`; false when it repeats an earlier name.
    fn add(&mut self, ctx: &mut Ctx, name: &str, path: &str) -> bool {
        let kind = self.kind;
        if sanitize::ident(name).is_none() {
            ctx.error(
                ModelError::at(
                    path,
                    format!(
                        "{kind} name `{}` is not usable as an identifier: it {}",
                        shown(name),
                        ident_refusal(name)
                    ),
                )
                .expected(IDENT_RULE),
            );
        }
        let folded = name.to_ascii_lowercase();
        if let Some((first, first_path)) = self.seen.get(&folded) {
            let at = format!("{}, {first_path}", ctx.line_of(first_path));
            let msg = if first == name {
                format!("{kind} `{}` is declared twice (first at {at})", shown(name))
            } else {
                format!(
                    "{kind} `{}` collides with {kind} `{}` (at {at}): names must differ in more than letter case",
                    shown(name),
                    shown(first)
                )
            };
            ctx.error(
                ModelError::at(path, msg)
                    .expected(format!("unique {kind} names, compared ignoring ASCII case")),
            );
            return false;
        }
        self.seen.insert(folded, (name.to_string(), path.to_string()));
        true
    }
}

/// The closest of `known` to `name` (ignoring case), when it is close enough to be a typo.
fn suggest<'a>(name: &str, known: &[&'a str]) -> Option<&'a str> {
    /// Edit distance with adjacent transpositions (optimal string alignment).
    fn distance(a: &str, b: &str) -> usize {
        let a: Vec<char> = a.to_lowercase().chars().collect();
        let b: Vec<char> = b.to_lowercase().chars().collect();
        let mut d = vec![vec![0usize; b.len() + 1]; a.len() + 1];
        for (i, row) in d.iter_mut().enumerate() {
            row[0] = i;
        }
        for (j, cell) in d[0].iter_mut().enumerate() {
            *cell = j;
        }
        for i in 1..=a.len() {
            for j in 1..=b.len() {
                let cost = usize::from(a[i - 1] != b[j - 1]);
                let mut v = (d[i - 1][j] + 1).min(d[i][j - 1] + 1).min(d[i - 1][j - 1] + cost);
                if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                    v = v.min(d[i - 2][j - 2] + 1);
                }
                d[i][j] = v;
            }
        }
        d[a.len()][b.len()]
    }
    let limit = (name.chars().count() / 3).max(1);
    known
        .iter()
        .map(|k| (distance(name, k), *k))
        .filter(|&(d, k)| d <= limit && k != name)
        .min_by_key(|&(d, _)| d)
        .map(|(_, k)| k)
}

/// "one of: a, b, c (did you mean `b`?)" for an unknown name.
fn one_of(name: &str, known: &[&str]) -> String {
    const SHOWN: usize = 20;
    let mut list: Vec<String> = known.iter().take(SHOWN).map(|k| format!("`{}`", shown(k))).collect();
    if known.len() > SHOWN {
        list.push(format!("… ({} in all)", known.len()));
    }
    let mut s =
        if known.is_empty() { "none is declared".to_string() } else { format!("one of {}", list.join(", ")) };
    if let Some(k) = suggest(name, known) {
        s.push_str(&format!(" (did you mean `{}`?)", shown(k)));
    }
    s
}

/// An angle for messages: radians and degrees.
fn angle(v: f64) -> String {
    format!("{v:.4} rad ({:.2}°)", v.to_degrees())
}

/// A coordinate value for messages, by kind.
fn coord(kind: CoordinateKind, v: f64) -> String {
    match kind {
        CoordinateKind::Angle => angle(v),
        CoordinateKind::Length => format!("{v:.4} m"),
    }
}

/// A coordinate interval for messages, by kind.
fn interval(kind: CoordinateKind, (lo, hi): (f64, f64)) -> String {
    match kind {
        CoordinateKind::Angle => {
            format!("[{lo:.4}, {hi:.4}] rad ([{:.2}°, {:.2}°])", lo.to_degrees(), hi.to_degrees())
        }
        CoordinateKind::Length => format!("[{lo:.4}, {hi:.4}] m"),
    }
}

/// A serde_yaml error in our format: the path and the location in their own fields, the
/// message split into what is wrong and what was expected.
///
/// `syntax` says the text is not even YAML (it failed to parse as a plain YAML value).
fn yaml_error(e: serde_yaml::Error, file: &str, locator: &Locator, syntax: bool) -> ModelError {
    let mut line = e.location().map(|l| l.line());
    let mut column = e.location().map(|l| l.column());
    let mut text = e.to_string();
    // serde_yaml appends " at line L column C" (and for syntax errors ", while parsing … at
    // line L column C"); the location goes in its own fields.
    let mut context = String::new();
    if let Some(i) = text.find(" at line ") {
        let tail = text[i..].to_string();
        text.truncate(i);
        if let Some(j) = tail.find(", while ") {
            let what =
                tail[j + 2..].replace(" at line ", " that starts at line ").replace(" column ", ", column ");
            context = format!(" ({what})");
        }
    }
    let (mut path, message) = match text.split_once(": ") {
        Some((p, m)) if !p.contains(' ') && !p.is_empty() => (p.to_string(), m.to_string()),
        _ => (String::new(), text.clone()),
    };
    if path == "." {
        path.clear();
    }
    let join =
        |path: &str, field: &str| if path.is_empty() { field.to_string() } else { format!("{path}.{field}") };
    let quoted = |m: &str, start: &str| -> Option<String> {
        let rest = m.strip_prefix(start)?;
        let end = rest.find(['`', '"'])?;
        Some(rest[..end].to_string())
    };
    let (message, expected) = if let Some(key) = quoted(&message, "duplicate entry with key \"") {
        // A repeated key: point at the repetition (the locator keeps the last occurrence).
        path = join(&path, &key);
        if let Some((l, c)) = locator.find(&path) {
            (line, column) = (Some(l), Some(c));
        }
        (format!("`{key}` is given twice in the same mapping"), Some("each key once".to_string()))
    } else if syntax {
        (
            format!("YAML syntax error: {message}{context}"),
            Some(
                "well-formed YAML: consistent space indentation (no tabs), closed brackets and quotes".into(),
            ),
        )
    } else if let Some(field) = quoted(&message, "unknown field `") {
        path = join(&path, &field);
        let expected = match message.split_once(", expected ") {
            Some((_, list)) => {
                let known: Vec<&str> =
                    list.trim_start_matches("one of ").split(", ").map(|k| k.trim_matches('`')).collect();
                let hint =
                    suggest(&field, &known).map(|k| format!(" (did you mean `{k}`?)")).unwrap_or_default();
                format!("{}{list}{hint}", if list.starts_with("one of") { "" } else { "one of " })
            }
            None => "no fields here".to_string(),
        };
        (format!("unknown field `{field}`"), Some(expected))
    } else if let Some(field) = quoted(&message, "missing field `") {
        path = join(&path, &field);
        (format!("missing field `{field}`"), Some(format!("a `{field}:` entry in this mapping")))
    } else if let Some(field) = quoted(&message, "duplicate field `") {
        path = join(&path, &field);
        if let Some((l, c)) = locator.find(&path) {
            (line, column) = (Some(l), Some(c));
        }
        (format!("field `{field}` is given twice"), Some("each field once".to_string()))
    } else if let Some((found, expected)) = message.split_once(", expected ") {
        let found = found
            .replacen("invalid type: ", "wrong type: found ", 1)
            .replacen("invalid length ", "wrong number of elements: found ", 1)
            .replacen("invalid value: ", "invalid value: found ", 1)
            .replace("unit value", "an empty value");
        (found, Some(expected_text(expected)))
    } else {
        (message, None)
    };
    ModelError { file: file.to_string(), line, column, path, message, expected }
}

/// serde's "expected …" in the model file's words.
fn expected_text(e: &str) -> String {
    if e == "struct ModelFile" {
        return "a mapping with the model's fields (`name`, `gravity`, `base`, `cylinders`, `structures`, …)"
            .into();
    }
    if let Some(name) = e.strip_prefix("struct ") {
        let mut words = String::new();
        for (i, c) in name.chars().enumerate() {
            if c.is_uppercase() && i > 0 {
                words.push(' ');
            }
            words.push(c.to_ascii_lowercase());
        }
        return format!("a mapping ({words})");
    }
    match e {
        "a sequence" => "a list `[…]`".into(),
        "a string" => "a name (a string)".into(),
        e => e.replace("an array of length", "a list of length"),
    }
}

/// Evaluates `constants:` in dependency order, so a constant may use any other.
fn constants(file: &ModelFile, ctx: &mut Ctx) {
    let mut parsed: Vec<(String, String, Result<Expr, expr::ExprError>)> = Vec::new();
    for (name, value) in &file.constants.0 {
        let path = format!("constants.{name}");
        if expr::is_builtin(name) {
            ctx.error(
                ModelError::at(&path, format!("`{name}` is a built-in name"))
                    .expected("a constant name other than pi, tau, e, deg and the function names"),
            );
            continue;
        }
        let src = match value {
            Num::Value(v) => {
                if v.is_finite() {
                    ctx.constants.insert(name.clone(), *v);
                } else {
                    ctx.error(ModelError::at(&path, format!("value is {v}")).expected("a finite number"));
                    ctx.failed.insert(name.clone());
                }
                continue;
            }
            Num::Expr(s) => s.clone(),
        };
        parsed.push((name.clone(), path, Expr::parse(&src)));
    }
    // Repeatedly evaluate whatever has all its inputs; what is left is undefined or cyclic.
    let mut pending = parsed;
    loop {
        let before = pending.len();
        let mut rest = Vec::new();
        for (name, path, e) in pending {
            match &e {
                Err(err) => {
                    let src = match file.constants.0.iter().find(|(n, _)| *n == name) {
                        Some((_, Num::Expr(s))) => s.as_str(),
                        _ => "",
                    };
                    ctx.error(
                        ModelError::at(&path, expr_message(err, src))
                            .expected("an expression such as `atan2(374.261, 935)`"),
                    );
                    ctx.failed.insert(name);
                }
                Ok(x) if x.identifiers().iter().all(|k| ctx.constants.contains_key(*k)) => {
                    match x.eval(&|k| ctx.constants.get(k).copied()) {
                        Ok(v) if v.is_finite() => {
                            ctx.constants.insert(name, v);
                        }
                        Ok(v) => {
                            ctx.error(
                                ModelError::at(&path, format!("value is {v}")).expected("a finite number"),
                            );
                            ctx.failed.insert(name);
                        }
                        Err(err) => {
                            let src = match file.constants.0.iter().find(|(n, _)| *n == name) {
                                Some((_, Num::Expr(s))) => s.as_str(),
                                _ => "",
                            };
                            ctx.error(ModelError::at(&path, expr_message(&err, src)));
                            ctx.failed.insert(name);
                        }
                    }
                }
                Ok(_) => rest.push((name, path, e)),
            }
        }
        if rest.is_empty() || rest.len() == before {
            leftover_constants(file, rest, ctx);
            break;
        }
        pending = rest;
    }
}

/// Reports the constants that could not be evaluated: each undefined name where it is used,
/// each cycle once; constants that only depend on those are not reported again.
fn leftover_constants(
    file: &ModelFile,
    rest: Vec<(String, String, Result<Expr, expr::ExprError>)>,
    ctx: &mut Ctx,
) {
    let declared: HashSet<&str> = file.constants.0.iter().map(|(n, _)| n.as_str()).collect();
    let mut known: Vec<&str> = ctx.constants.keys().map(String::as_str).collect();
    known.sort_unstable();
    let mut deps: HashMap<String, Vec<String>> = HashMap::new();
    let mut failed = Vec::new();
    let mut errors = Vec::new();
    for (name, path, e) in &rest {
        let Ok(x) = e else { continue };
        let missing: Vec<String> = x
            .identifiers()
            .into_iter()
            .filter(|k| !ctx.constants.contains_key(*k))
            .map(String::from)
            .collect();
        let undefined: Vec<&String> =
            missing.iter().filter(|k| !declared.contains(k.as_str()) && !ctx.failed.contains(*k)).collect();
        if let Some(u) = undefined.first() {
            errors.push(
                ModelError::at(path, format!("constant `{name}` uses the undefined constant `{u}`"))
                    .expected(format!("a constant defined under `constants:`: {}", one_of(u, &known))),
            );
            failed.push(name.clone());
        }
        deps.insert(name.clone(), missing);
    }
    // A cycle through `start`, following unevaluated dependencies, if there is one.
    let cycle_through = |start: &str| -> Option<Vec<String>> {
        let mut stack = vec![(start.to_string(), vec![start.to_string()])];
        let mut seen = HashSet::new();
        while let Some((at, path)) = stack.pop() {
            for d in deps.get(&at).into_iter().flatten() {
                if d == start {
                    let mut p = path.clone();
                    p.push(d.clone());
                    return Some(p);
                }
                if deps.contains_key(d) && seen.insert(d.clone()) {
                    let mut p = path.clone();
                    p.push(d.clone());
                    stack.push((d.clone(), p));
                }
            }
        }
        None
    };
    for (name, path, _) in &rest {
        if failed.contains(name) {
            continue;
        }
        if let Some(cycle) = cycle_through(name) {
            errors.push(
                ModelError::at(
                    path,
                    format!("constant `{name}` is defined through itself: {}", cycle.join(" → ")),
                )
                .expected("constants defined without cycles"),
            );
        }
    }
    for e in errors {
        ctx.error(e);
    }
    // Every constant left over is now reported or depends on one that is.
    ctx.failed.extend(rest.into_iter().map(|(name, ..)| name));
}

/// An expression error with a 1-based character position into the expression's text instead of
/// the parser's 0-based byte column.
fn expr_message(e: &expr::ExprError, src: &str) -> String {
    let text = e.to_string();
    match e.column() {
        Some(c) => {
            let at = format!(" at column {c}");
            let chars = src.get(..c).map_or(c, |s| s.chars().count());
            text.replacen(&at, &format!(" at character {} of `{src}`", chars + 1), 1)
        }
        None => text,
    }
}

/// The model's `name:` appears in string literals and comments of generated code.
fn check_model_name(name: &str, ctx: &mut Ctx) {
    // Invisible formatting characters that could make the text read differently than it is
    // (bidirectional overrides, zero-width characters).
    let invisible = |c: char| {
        matches!(c, '\u{00ad}' | '\u{061c}' | '\u{200b}'..='\u{200f}' | '\u{202a}'..='\u{202e}'
            | '\u{2060}'..='\u{206f}' | '\u{feff}')
    };
    let problem = if name.trim().is_empty() {
        Some("the model name is empty".to_string())
    } else if let Some(c) = name.chars().find(|&c| c.is_control() || invisible(c)) {
        Some(format!("the model name contains the control character `{}`", c.escape_unicode()))
    } else if let Some(c) = name.chars().find(|c| matches!(c, '"' | '\'' | '`' | '\\')) {
        Some(format!("the model name contains `{c}`"))
    } else if name.chars().count() > MAX_MODEL_NAME {
        Some(format!("the model name is {} characters long", name.chars().count()))
    } else {
        None
    };
    if let Some(msg) = problem {
        ctx.error(ModelError::at("name", msg).expected(format!(
            "a name of 1 to {MAX_MODEL_NAME} characters: letters, digits, spaces, `-` and punctuation \
             other than quotes and backslashes, no control characters"
        )));
    }
}

/// The numbers of a revolute segment's triangle, once they are all known and valid.
struct TriangleCheck<'a> {
    /// `structures[i].revolute`.
    path: &'a str,
    seg: &'a RevoluteSegment,
    cylinder: &'a str,
    stroke: f64,
    home: f64,
    range: Option<(f64, f64)>,
}

/// Checks that the triangle closes within the stroke, that home and the declared range keep the
/// stroke inside `[0, stroke]` on one assembly branch; returns the coordinate's range (the
/// stroke-feasible one ∩ the declared one) when everything holds.
fn check_triangle(ctx: &mut Ctx, t: &TriangleCheck) -> Option<(f64, f64)> {
    let TriangleCheck { path: p, seg, cylinder, stroke: s, home, range } = *t;
    let (l, lt, x0) = (seg.pivot_to_joint, seg.joint_to_tip, seg.dead_length);
    // The pin-to-pin length d = x0 + x must reach [|L − Lt|, L + Lt] for some x in [0, s].
    let (dmin, dmax) = ((l - lt).abs(), l + lt);
    if x0.max(dmin) > (x0 + s).min(dmax) + LENGTH_TOL {
        ctx.error(
            ModelError::at(
                format!("{p}.cylinder"),
                format!(
                    "the triangle of cylinder `{cylinder}` cannot close anywhere in its stroke: its pin-to-pin \
                     length dead_length + [0, stroke] = [{x0:.4}, {:.4}] m never meets the lengths the triangle \
                     allows, [|L − Lt|, L + Lt] = [{dmin:.4}, {dmax:.4}] m",
                    x0 + s
                ),
            )
            .expected("pivot_to_joint, joint_to_tip, dead_length and stroke of a triangle that can be assembled"),
        );
        return None;
    }
    let stroke_ok = |x: f64| (-LENGTH_TOL..=s + LENGTH_TOL).contains(&x);
    let feasible = seg.stroke_range(s, home);
    let x_home = seg.stroke_at(home);
    if !stroke_ok(x_home) {
        ctx.error(
            ModelError::at(
                format!("{p}.home"),
                format!(
                    "at home θ = {} cylinder `{cylinder}` would be at stroke {x_home:.4} m, outside its stroke \
                     [0, {s}] m",
                    angle(home)
                ),
            )
            .expected(format!(
                "a home angle in {} (this assembly branch), where the stroke is inside [0, {s}] m",
                interval(CoordinateKind::Angle, feasible)
            )),
        );
        return None;
    }
    let q_home = seg.joint_angle(home);
    if q_home.sin().abs() < FLAT_SIN {
        ctx.error(
            ModelError::at(
                format!("{p}.home"),
                format!(
                    "at home θ = {} the triangle of cylinder `{cylinder}` is flat (q = {}): the cylinder has no \
                     lever arm",
                    angle(home),
                    angle(q_home)
                ),
            )
            .expected("a home angle where sin q ≠ 0 (q = offset + sign·θ)"),
        );
        return None;
    }
    let Some((lo, hi)) = range else {
        return Some(feasible);
    };
    let mut ok = true;
    if !(lo - COORD_TOL..=hi + COORD_TOL).contains(&home) {
        ctx.error(
            ModelError::at(
                format!("{p}.range"),
                format!(
                    "home θ = {} is outside the declared range {}",
                    angle(home),
                    interval(CoordinateKind::Angle, (lo, hi))
                ),
            )
            .expected("a range that contains home"),
        );
        ok = false;
    }
    for (k, end, which) in [(0, lo, "minimum"), (1, hi, "maximum")] {
        let x = seg.stroke_at(end);
        if !stroke_ok(x) {
            ctx.error(
                ModelError::at(
                    format!("{p}.range[{k}]"),
                    format!(
                        "at the range's {which} θ = {} cylinder `{cylinder}` would be at stroke {x:.4} m, outside \
                         its stroke [0, {s}] m",
                        angle(end)
                    ),
                )
                .expected(format!(
                    "a range inside {}, where the stroke stays inside the cylinder",
                    interval(CoordinateKind::Angle, feasible)
                )),
            );
            ok = false;
        }
    }
    // On one branch (sin q of one sign) the stroke is monotonic in q, so both ends inside the
    // stroke mean all of the range is; q must not pass a multiple of π in between.
    let (qa, qb) = (seg.joint_angle(lo), seg.joint_angle(hi));
    let (q1, q2) = (qa.min(qb), qa.max(qb));
    let k = (q1 / PI).floor() + 1.0;
    if k * PI < q2 {
        ctx.error(
            ModelError::at(
                format!("{p}.range"),
                format!(
                    "over the range {} the joint angle q = offset + sign·θ passes {}: the triangle of cylinder \
                     `{cylinder}` goes flat and changes assembly branch",
                    interval(CoordinateKind::Angle, (lo, hi)),
                    angle(k * PI)
                ),
            )
            .expected("a range over which sin q keeps one sign"),
        );
        ok = false;
    }
    ok.then(|| intersect(feasible, range))
}

/// Smallest segment length accepted, m.
const MIN_LENGTH: f64 = 1e-6;
/// Largest model file accepted, bytes (real models are a few kB).
const MAX_FILE_BYTES: usize = 1 << 20;
/// Deepest nesting accepted (real models nest about 6 levels).
const MAX_NESTING: usize = 64;

/// Refuses inputs whose size or nesting would make the YAML parsers recurse too deep (a stack
/// overflow cannot be caught) or take quadratic time, before any parser sees them.
fn refuse_pathological(text: &str, file_name: &str) -> Result<(), ModelErrors> {
    let at = |line: usize, msg: String, expected: &str| {
        let mut e = ModelError::at("", msg).expected(expected);
        (e.file, e.line, e.column) = (file_name.to_string(), Some(line), Some(1));
        Err(ModelErrors::single(e))
    };
    if text.len() > MAX_FILE_BYTES {
        return at(1, format!("the model file is {} bytes long", text.len()), "a model file under 1 MiB");
    }
    let mut flow = 0usize;
    for (i, line) in text.lines().enumerate() {
        let body = line.trim_start_matches(' ');
        let indent = line.len() - body.len();
        let mut dashes = 0;
        let mut rest = body;
        while let Some(r) = rest.strip_prefix("- ") {
            dashes += 1;
            rest = r.trim_start_matches(' ');
        }
        if indent / 2 + dashes > MAX_NESTING || dashes > MAX_NESTING {
            return at(i + 1, "the YAML nests too deeply".into(), "at most 64 levels of nesting");
        }
        // Flow collections: count brackets outside quotes and comments.
        let mut quote: Option<char> = None;
        for c in body.chars() {
            match (quote, c) {
                (Some(q), c) if c == q => quote = None,
                (Some(_), _) => {}
                (None, '\'' | '"') => quote = Some(c),
                (None, '#') => break,
                (None, '[' | '{') => flow += 1,
                (None, ']' | '}') => flow = flow.saturating_sub(1),
                _ => {}
            }
            if flow > MAX_NESTING {
                return at(i + 1, "the YAML nests too deeply".into(), "at most 64 levels of nesting");
            }
        }
    }
    Ok(())
}

pub(super) fn resolve(text: &str, file_name: &str) -> Result<Model, ModelErrors> {
    refuse_pathological(text, file_name)?;
    let locator = Locator::new(text);
    // Plain YAML first: a syntax error or a repeated key is reported as such, not as a
    // mismatch with the model's fields.
    match serde_yaml::from_str::<serde_yaml::Value>(text) {
        Err(e) => return Err(ModelErrors::single(yaml_error(e, file_name, &locator, true))),
        Ok(serde_yaml::Value::Null) => {
            let mut e = ModelError::at("", "the model file is empty").expected(
                "a mapping with the model's fields (`name`, `gravity`, `base`, `cylinders`, `structures`, …)",
            );
            (e.file, e.line, e.column) = (file_name.to_string(), Some(1), Some(1));
            return Err(ModelErrors::single(e));
        }
        Ok(_) => {}
    }
    let file: ModelFile = serde_yaml::from_str(text)
        .map_err(|e| ModelErrors::single(yaml_error(e, file_name, &locator, false)))?;
    let mut ctx = Ctx {
        constants: HashMap::new(),
        failed: HashSet::new(),
        errors: Vec::new(),
        locator,
        named_fields: Default::default(),
    };
    check_model_name(&file.name, &mut ctx);
    constants(&file, &mut ctx);

    let gravity = ctx.vec3(&file.gravity, "gravity");

    // Cylinders, with their triangle data (only meaningful for a revolute segment's cylinder).
    let mut cylinder_names = NameSet::new("cylinder");
    let mut cylinders = Vec::new();
    let mut dead_lengths = Vec::new();
    let mut rod_offsets = Vec::new();
    for (i, c) in file.cylinders.iter().enumerate() {
        let p = format!("cylinders[{i}]");
        cylinder_names.add(&mut ctx, &c.name, &format!("{p}.name"));
        let bore = ctx.positive(&c.bore, &format!("{p}.bore"), "bore");
        let rod = ctx.positive(&c.rod, &format!("{p}.rod"), "rod diameter");
        let stroke = ctx.positive(&c.stroke, &format!("{p}.stroke"), "stroke");
        if rod >= bore && rod > 0.0 && bore > 0.0 {
            ctx.error(
                ModelError::at(
                    format!("{p}.rod"),
                    format!("rod diameter {rod} m is not smaller than the bore {bore} m"),
                )
                .expected("rod < bore (the annulus area would be zero or negative)"),
            );
        }
        let dead_length =
            c.dead_length.as_ref().map(|v| ctx.positive(v, &format!("{p}.dead_length"), "dead length"));
        let rod_offset = c.rod_offset.as_ref().map(|v| ctx.num(v, &format!("{p}.rod_offset")));
        if let Some(ro) = rod_offset.filter(|v| v.is_finite()) {
            let dl = dead_length.unwrap_or(f64::NAN);
            if ro < 0.0 || (dl > 0.0 && ro >= dl) {
                let upper = if dl > 0.0 { format!("{dl}") } else { "dead_length".into() };
                ctx.error(
                    ModelError::at(
                        format!("{p}.rod_offset"),
                        format!("rod offset {ro} m is not inside [0, {upper}) m"),
                    )
                    .expected(
                        "0 ≤ rod_offset < dead_length: the rod frame lies between the cylinder pivot and the \
                         rod tip at zero stroke",
                    ),
                );
            }
        }
        dead_lengths.push(dead_length);
        rod_offsets.push(rod_offset);
        let hose_volumes = c.hose_volumes.as_ref().map(|[a, b]| {
            [
                ctx.positive(a, &format!("{p}.hose_volumes[0]"), "volume"),
                ctx.positive(b, &format!("{p}.hose_volumes[1]"), "volume"),
            ]
        });
        let valve_nominal_flow = c
            .valve_nominal_flow
            .as_ref()
            .map(|q| ctx.positive(q, &format!("{p}.valve_nominal_flow"), "flow"));
        cylinders.push(Cylinder {
            name: c.name.clone(),
            bore,
            rod,
            stroke,
            hose_volumes,
            valve_nominal_flow,
        });
    }
    // Which segment fields name each cylinder.
    let mut cylinder_uses: Vec<Vec<String>> = vec![Vec::new(); file.cylinders.len()];
    let known_cylinders: Vec<&str> = file.cylinders.iter().map(|c| c.name.as_str()).collect();
    let mut unknown_cylinder = false;
    let mut cylinder_index = |ctx: &mut Ctx, name: &str, path: String| -> Option<usize> {
        match file.cylinders.iter().position(|c| c.name == name) {
            Some(i) => {
                if let Some(first) = cylinder_uses[i].first().cloned() {
                    ctx.error(
                        ModelError::at(
                            &path,
                            format!(
                                "cylinder `{}` already drives the segment at {} ({first})",
                                shown(name),
                                ctx.line_of(&first)
                            ),
                        )
                        .expected("a cylinder of its own for every segment"),
                    );
                }
                let again = !cylinder_uses[i].is_empty();
                cylinder_uses[i].push(path);
                // A second user gets no cylinder: its checks would only repeat the error.
                (!again).then_some(i)
            }
            None => {
                unknown_cylinder = true;
                ctx.error(
                    ModelError::at(path, format!("no cylinder named `{}`", shown(name)))
                        .expected(one_of(name, &known_cylinders)),
                );
                None
            }
        }
    };

    // Frames as declared: base, segment frames, then free frames.
    let mut decls = vec![Decl {
        name: file.base.frame.clone(),
        parent: Parent::World,
        translation: ctx.vec3(&file.base.translation, "base.translation"),
        rotation: ctx.rotation(&file.base.rotation, "base.rotation"),
        joint: Joint::Fixed,
        path: "base.frame".into(),
    }];
    let mut coordinate_names = NameSet::new("coordinate");
    let mut structure_names = NameSet::new("structure");
    let mut coordinates = Vec::new();
    // Per coordinate: the range the reference motion must stay in, when it could be computed.
    let mut allowed: Vec<Option<(f64, f64)>> = Vec::new();
    let mut var_count = 0;
    let mut next_var = || {
        var_count += 1;
        VarId(var_count - 1)
    };
    struct Pending {
        name: String,
        rev: (schema::Revolute, RevoluteSegment),
        /// The stages with their field-path prefixes.
        pri: Vec<(schema::Prismatic, PrismaticSegment, String)>,
    }
    // Drives first: their coordinates lead the state vector.
    let mut drives = Vec::new();
    let mut drive_names = NameSet::new("drive");
    for (i, d) in file.drives.iter().enumerate() {
        let p = format!("drives[{i}]");
        drive_names.add(&mut ctx, &d.name, &format!("{p}.name"));
        coordinate_names.add(&mut ctx, &d.coordinate, &format!("{p}.coordinate"));
        let (offset, sign) = match &d.joint_angle {
            Some(j) => (
                ctx.num(&j.offset, &format!("{p}.joint_angle.offset")),
                ctx.num(&j.sign, &format!("{p}.joint_angle.sign")),
            ),
            None => (0.0, 1.0),
        };
        if sign.is_finite() && sign != 1.0 && sign != -1.0 {
            ctx.error(
                ModelError::at(format!("{p}.joint_angle.sign"), format!("sign is {sign}"))
                    .expected("1 or -1"),
            );
        }
        let home = ctx.num(&d.home, &format!("{p}.home"));
        let range = ctx.range(&d.range, &format!("{p}.range"), "rad");
        if let (Some((lo, hi)), true) = (range, home.is_finite()) {
            if !(lo - COORD_TOL..=hi + COORD_TOL).contains(&home) {
                ctx.error(
                    ModelError::at(
                        format!("{p}.range"),
                        format!("home θ {home} rad is outside the declared range [{lo}, {hi}] rad"),
                    )
                    .expected("a range that contains home"),
                );
            }
        }
        let coordinate = coordinates.len();
        coordinates.push(Coordinate { name: d.coordinate.clone(), kind: CoordinateKind::Angle, home, range });
        allowed.push(Some(range.unwrap_or((f64::NEG_INFINITY, f64::INFINITY))));
        let var = next_var();
        let parent = if d.mount.parent == d.frame {
            ctx.error(
                ModelError::at(
                    format!("{p}.mount.parent"),
                    format!("drive `{}` is mounted on its own frame", shown(&d.name)),
                )
                .expected("an existing frame"),
            );
            Parent::Broken
        } else {
            Parent::Frame {
                name: d.mount.parent.clone(),
                path: format!("{p}.mount.parent"),
                what: format!("drive `{}` is mounted on frame", shown(&d.name)),
            }
        };
        decls.push(Decl {
            name: d.frame.clone(),
            parent,
            translation: ctx.vec3(&d.mount.translation, &format!("{p}.mount.translation")),
            rotation: ctx.rotation(&d.mount.rotation, &format!("{p}.mount.rotation")),
            joint: Joint::Revolute(var),
            path: format!("{p}.frame"),
        });
        drives.push((
            d.frame.clone(),
            format!("{p}.frame"),
            DriveSegment { name: d.name.clone(), coordinate, offset, sign, frame: FrameId(usize::MAX), var },
        ));
    }
    let mut pending = Vec::new();
    for (i, s) in file.structures.iter().enumerate() {
        if let Some(name) = &s.name {
            structure_names.add(&mut ctx, name, &format!("structures[{i}].name"));
        }
        let display = s.name.clone().unwrap_or_else(|| format!("structure {}", i + 1));
        let p = format!("structures[{i}].revolute");
        let r = &s.revolute;
        let cyl = cylinder_index(&mut ctx, &r.cylinder, format!("{p}.cylinder"));
        let (dead_length, rod_offset) = match cyl {
            Some(c) => {
                let dl = match dead_lengths[c] {
                    Some(v) => v,
                    None => {
                        ctx.error(
                            ModelError::at(
                                format!("cylinders[{c}].dead_length"),
                                format!(
                                    "cylinder `{}` drives a revolute segment but has no dead length",
                                    shown(&file.cylinders[c].name)
                                ),
                            )
                            .expected("`dead_length`: pivot to rod-tip pivot at zero stroke, m"),
                        );
                        f64::NAN
                    }
                };
                (dl, rod_offsets[c].unwrap_or(0.0))
            }
            None => (f64::NAN, f64::NAN),
        };
        let sign = ctx.num(&r.joint_angle.sign, &format!("{p}.joint_angle.sign"));
        if sign.is_finite() && sign != 1.0 && sign != -1.0 {
            ctx.error(
                ModelError::at(format!("{p}.joint_angle.sign"), format!("sign is {sign}"))
                    .expected("1 or -1"),
            );
        }
        coordinate_names.add(&mut ctx, &r.coordinate, &format!("{p}.coordinate"));
        let coordinate = coordinates.len();
        let home = ctx.num(&r.home, &format!("{p}.home"));
        let range = ctx.range(&r.range, &format!("{p}.range"), "rad");
        coordinates.push(Coordinate { name: r.coordinate.clone(), kind: CoordinateKind::Angle, home, range });
        let seg = RevoluteSegment {
            coordinate,
            offset: ctx.num(&r.joint_angle.offset, &format!("{p}.joint_angle.offset")),
            sign,
            pivot_to_joint: ctx.positive(&r.pivot_to_joint, &format!("{p}.pivot_to_joint"), "length"),
            joint_to_tip: ctx.positive(&r.joint_to_tip, &format!("{p}.joint_to_tip"), "length"),
            dead_length,
            rod_offset,
            cylinder: cyl.unwrap_or(usize::MAX),
            base: FrameId(usize::MAX),
            joint: FrameId(usize::MAX),
            tip: FrameId(usize::MAX),
            cylinder_frame: FrameId(usize::MAX),
            rod_frame: FrameId(usize::MAX),
            q: next_var(),
            q_cylinder: next_var(),
            q_tip: next_var(),
            stroke: next_var(),
        };
        let numbers_ok = [seg.offset, seg.pivot_to_joint, seg.joint_to_tip, dead_length, rod_offset, home]
            .iter()
            .all(|v| v.is_finite())
            && seg.pivot_to_joint > 0.0
            && seg.joint_to_tip > 0.0
            && dead_length > 0.0
            && (sign == 1.0 || sign == -1.0);
        let feasible = match cyl {
            Some(c) if numbers_ok && cylinders[c].stroke > 0.0 => check_triangle(
                &mut ctx,
                &TriangleCheck {
                    path: &p,
                    seg: &seg,
                    cylinder: &file.cylinders[c].name,
                    stroke: cylinders[c].stroke,
                    home,
                    range,
                },
            ),
            _ => None,
        };
        allowed.push(feasible);

        let fr = &r.frames;
        let fp = format!("{p}.frames");
        let own = [&fr.joint, &fr.tip, &fr.cylinder, &fr.rod];
        let on_base = if own.contains(&&fr.base) {
            ctx.error(
                ModelError::at(
                    format!("{fp}.base"),
                    format!(
                        "structure `{}` is mounted on frame `{}`, one of the frames it creates",
                        shown(&display),
                        shown(&fr.base)
                    ),
                )
                .expected("an existing frame: the base frame or a frame of an earlier structure"),
            );
            Parent::Broken
        } else {
            Parent::Frame {
                name: fr.base.clone(),
                path: format!("{fp}.base"),
                what: format!("structure `{}` is mounted on frame", shown(&display)),
            }
        };
        let internal = |name: &String, child: &str| Parent::Frame {
            name: name.clone(),
            path: format!("{fp}.{child}"),
            what: "the segment frame".into(),
        };
        let zero = Vector3::zeros();
        let id = Matrix3::identity();
        decls.push(Decl {
            name: fr.joint.clone(),
            parent: on_base.clone(),
            translation: Vector3::new(seg.pivot_to_joint, 0.0, 0.0),
            rotation: id,
            joint: Joint::Revolute(seg.q),
            path: format!("{fp}.joint"),
        });
        decls.push(Decl {
            name: fr.tip.clone(),
            parent: internal(&fr.joint, "tip"),
            translation: Vector3::new(seg.joint_to_tip, 0.0, 0.0),
            rotation: id,
            joint: Joint::Fixed,
            path: format!("{fp}.tip"),
        });
        decls.push(Decl {
            name: fr.cylinder.clone(),
            parent: on_base,
            translation: zero,
            rotation: id,
            joint: Joint::Revolute(seg.q_cylinder),
            path: format!("{fp}.cylinder"),
        });
        decls.push(Decl {
            name: fr.rod.clone(),
            parent: internal(&fr.cylinder, "rod"),
            translation: Vector3::new(rod_offset, 0.0, 0.0),
            rotation: id,
            joint: Joint::Prismatic(seg.stroke),
            path: format!("{fp}.rod"),
        });

        let listed = s.prismatic.listed;
        let mut pri = Vec::new();
        for (j, m) in s.prismatic.stages.iter().enumerate() {
            let p = if listed {
                format!("structures[{i}].prismatic[{j}]")
            } else {
                format!("structures[{i}].prismatic")
            };
            let cyl = cylinder_index(&mut ctx, &m.cylinder, format!("{p}.cylinder"));
            if let Some(c) = cyl {
                for (given, field) in
                    [(dead_lengths[c].is_some(), "dead_length"), (rod_offsets[c].is_some(), "rod_offset")]
                {
                    if given {
                        ctx.error(
                            ModelError::at(
                                format!("cylinders[{c}].{field}"),
                                format!(
                                    "cylinder `{}` drives a prismatic segment, which has no triangle: its `{field}` \
                                     would be ignored",
                                    shown(&file.cylinders[c].name)
                                ),
                            )
                            .expected("`dead_length` and `rod_offset` only on a revolute segment's cylinder"),
                        );
                    }
                }
            }
            coordinate_names.add(&mut ctx, &m.coordinate, &format!("{p}.coordinate"));
            let coordinate = coordinates.len();
            let home = ctx.num(&m.home, &format!("{p}.home"));
            let range = ctx.range(&m.range, &format!("{p}.range"), "m");
            coordinates.push(Coordinate {
                name: m.coordinate.clone(),
                kind: CoordinateKind::Length,
                home,
                range,
            });
            let stroke = cyl.map_or(f64::NAN, |c| cylinders[c].stroke);
            let mut ok = home.is_finite() && stroke > 0.0;
            if ok && !(-COORD_TOL..=stroke + COORD_TOL).contains(&home) {
                ctx.error(
                    ModelError::at(
                        format!("{p}.home"),
                        format!(
                            "home stroke {home} m is outside the stroke of cylinder `{}`, [0, {stroke}] m",
                            shown(&m.cylinder)
                        ),
                    )
                    .expected(format!("a home stroke in [0, {stroke}] m")),
                );
                ok = false;
            }
            if let (Some((lo, hi)), true) = (range, ok) {
                if !(lo - COORD_TOL..=hi + COORD_TOL).contains(&home) {
                    ctx.error(
                        ModelError::at(
                            format!("{p}.range"),
                            format!("home stroke {home} m is outside the declared range [{lo}, {hi}] m"),
                        )
                        .expected("a range that contains home"),
                    );
                    ok = false;
                }
                for (k, end, bad) in [(0, lo, lo < -COORD_TOL), (1, hi, hi > stroke + COORD_TOL)] {
                    if bad {
                        ctx.error(
                            ModelError::at(
                                format!("{p}.range[{k}]"),
                                format!(
                                    "range end {end} m is outside the stroke of cylinder `{}`, [0, {stroke}] m",
                                    shown(&m.cylinder)
                                ),
                            )
                            .expected(format!("a range inside [0, {stroke}] m")),
                        );
                        ok = false;
                    }
                }
            }
            allowed.push(ok.then(|| intersect((0.0, stroke), range)));
            let seg = PrismaticSegment {
                coordinate,
                cylinder: cyl.unwrap_or(usize::MAX),
                cylinder_frame: FrameId(usize::MAX),
                rod_frame: FrameId(usize::MAX),
                stroke: next_var(),
            };
            let fp = format!("{p}.frames");
            let mount = if m.mount.parent == m.frames.cylinder || m.mount.parent == m.frames.rod {
                ctx.error(
                    ModelError::at(
                        format!("{p}.mount.parent"),
                        format!(
                            "the prismatic segment is mounted on frame `{}`, one of the frames it creates",
                            shown(&m.mount.parent)
                        ),
                    )
                    .expected("an existing frame, usually one on the revolute segment's link"),
                );
                Parent::Broken
            } else {
                Parent::Frame {
                    name: m.mount.parent.clone(),
                    path: format!("{p}.mount.parent"),
                    what: "the prismatic segment is mounted on frame".into(),
                }
            };
            decls.push(Decl {
                name: m.frames.cylinder.clone(),
                parent: mount,
                translation: ctx.vec3(&m.mount.translation, &format!("{p}.mount.translation")),
                rotation: ctx.rotation(&m.mount.rotation, &format!("{p}.mount.rotation")),
                joint: Joint::Fixed,
                path: format!("{fp}.cylinder"),
            });
            let offset = ctx.num(&m.stroke_offset, &format!("{p}.stroke_offset"));
            decls.push(Decl {
                name: m.frames.rod.clone(),
                parent: Parent::Frame {
                    name: m.frames.cylinder.clone(),
                    path: format!("{fp}.rod"),
                    what: "the segment frame".into(),
                },
                translation: Vector3::new(offset, 0.0, 0.0),
                rotation: Matrix3::identity(),
                joint: Joint::Prismatic(seg.stroke),
                path: format!("{fp}.rod"),
            });
            pri.push((m.clone(), seg, p));
        }
        pending.push(Pending { name: display, rev: (r.clone(), seg), pri });
    }
    // (After a misspelt cylinder name the cylinder meant would only be reported as unused.)
    for (i, uses) in cylinder_uses.iter().enumerate() {
        if uses.is_empty() && !unknown_cylinder {
            ctx.error(
                ModelError::at(
                    format!("cylinders[{i}].name"),
                    format!("cylinder `{}` drives no segment", shown(&file.cylinders[i].name)),
                )
                .expected(
                    "every cylinder named by one segment's `cylinder:` (its force would be reported as 0)",
                ),
            );
        }
    }
    for (i, f) in file.frames.iter().enumerate() {
        let p = format!("frames[{i}]");
        decls.push(Decl {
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
        });
    }
    let (frames, declared) = sort_frames(decls, &mut ctx);
    let known_frames: Vec<&str> = frames.iter().map(|f| f.name.as_str()).collect();
    // A frame by name; one declared but not placed (its parent is wrong) was reported already.
    let lookup = |ctx: &mut Ctx, name: &str, path: String, what: &str| -> FrameId {
        match frames.iter().position(|f| f.name == name) {
            Some(i) => FrameId(i),
            None => {
                if !declared.contains(name) {
                    ctx.error(
                        ModelError::at(path, format!("{what} `{}`, which is not declared", shown(name)))
                            .expected(one_of(name, &known_frames)),
                    );
                }
                FrameId(usize::MAX)
            }
        }
    };

    let mut structures = Vec::new();
    for (i, Pending { name, rev: (r, mut seg), pri }) in pending.into_iter().enumerate() {
        let fp = format!("structures[{i}].revolute.frames");
        let what = format!("structure `{}` is mounted on frame", shown(&name));
        seg.base = lookup(&mut ctx, &r.frames.base, format!("{fp}.base"), &what);
        seg.joint = lookup(&mut ctx, &r.frames.joint, format!("{fp}.joint"), "the segment frame");
        seg.tip = lookup(&mut ctx, &r.frames.tip, format!("{fp}.tip"), "the segment frame");
        seg.cylinder_frame =
            lookup(&mut ctx, &r.frames.cylinder, format!("{fp}.cylinder"), "the segment frame");
        seg.rod_frame = lookup(&mut ctx, &r.frames.rod, format!("{fp}.rod"), "the segment frame");
        let mut prismatic = Vec::new();
        for (m, mut ps, p) in pri {
            let fp = format!("{p}.frames");
            ps.cylinder_frame =
                lookup(&mut ctx, &m.frames.cylinder, format!("{fp}.cylinder"), "the segment frame");
            ps.rod_frame = lookup(&mut ctx, &m.frames.rod, format!("{fp}.rod"), "the segment frame");
            prismatic.push(ps);
        }
        structures.push(Structure { name, revolute: seg, prismatic });
    }

    let drives: Vec<DriveSegment> = drives
        .into_iter()
        .map(|(frame, path, mut d)| {
            d.frame = lookup(&mut ctx, &frame, path, "the drive frame");
            d
        })
        .collect();

    let mut body_names = NameSet::new("body");
    let mut bodies = Vec::new();
    for (i, b) in file.bodies.iter().enumerate() {
        let p = format!("bodies[{i}]");
        body_names.add(&mut ctx, &b.name, &format!("{p}.name"));
        let what = format!("body `{}` is attached to frame", shown(&b.name));
        let frame = lookup(&mut ctx, &b.frame, format!("{p}.frame"), &what);
        let mass = ctx.positive(&b.mass, &format!("{p}.mass"), "mass");
        let com = ctx.vec3(&b.com, &format!("{p}.com"));
        let inertia = ctx.mat3(&b.inertia, &format!("{p}.inertia"));
        check_inertia(&inertia, &format!("{p}.inertia"), &mut ctx);
        bodies.push(Body { name: b.name.clone(), frame, mass, com, inertia });
    }
    let end_effector =
        lookup(&mut ctx, &file.end_effector, "end_effector".into(), "the end effector is frame");
    if file.structures.is_empty() {
        ctx.error(
            ModelError::at("structures", "the model has no structure").expected("at least one structure"),
        );
    }

    let hydraulics = file.hydraulics.as_ref().map(|h| {
        let supply_pressure = ctx.positive(&h.supply_pressure, "hydraulics.supply_pressure", "pressure");
        let return_pressure = ctx.num(&h.return_pressure, "hydraulics.return_pressure");
        if return_pressure < 0.0 || return_pressure >= supply_pressure {
            ctx.error(
                ModelError::at(
                    "hydraulics.return_pressure",
                    format!(
                        "return pressure {return_pressure} Pa is not inside [0, supply pressure {supply_pressure} Pa)"
                    ),
                )
                .expected("0 ≤ return_pressure < supply_pressure"),
            );
        }
        Hydraulics {
            supply_pressure,
            return_pressure,
            bulk_modulus: ctx.positive(&h.bulk_modulus, "hydraulics.bulk_modulus", "bulk modulus"),
            valve_nominal_pressure_drop: ctx.positive(
                &h.valve_nominal_pressure_drop,
                "hydraulics.valve_nominal_pressure_drop",
                "pressure drop",
            ),
            valve_bandwidth: ctx.positive(&h.valve_bandwidth, "hydraulics.valve_bandwidth", "bandwidth"),
            valve_damping: ctx.positive(&h.valve_damping, "hydraulics.valve_damping", "damping ratio"),
        }
    });
    let mut reference_motion = Vec::new();
    let mut moved: HashMap<usize, String> = HashMap::new();
    for (i, m) in file.reference_motion.iter().enumerate() {
        let p = format!("reference_motion[{i}]");
        let amplitude = ctx.num(&m.amplitude, &format!("{p}.amplitude"));
        let frequency = ctx.num(&m.frequency, &format!("{p}.frequency"));
        if frequency < 0.0 {
            ctx.error(
                ModelError::at(format!("{p}.frequency"), format!("frequency is negative, {frequency} Hz"))
                    .expected("a frequency ≥ 0 Hz (a negative one is the same motion with the amplitude's sign flipped)"),
            );
        }
        let Some(k) = coordinates.iter().position(|c| c.name == m.coordinate) else {
            let known: Vec<&str> = coordinates.iter().map(|c| c.name.as_str()).collect();
            ctx.error(
                ModelError::at(
                    format!("{p}.coordinate"),
                    format!("no coordinate named `{}`", shown(&m.coordinate)),
                )
                .expected(one_of(&m.coordinate, &known)),
            );
            continue;
        };
        if let Some(first) = moved.get(&k) {
            let at = format!("{}, {first}", ctx.line_of(first));
            ctx.error(
                ModelError::at(
                    format!("{p}.coordinate"),
                    format!("coordinate `{}` already has a reference motion (at {at})", shown(&m.coordinate)),
                )
                .expected("at most one reference motion per coordinate"),
            );
        } else {
            moved.insert(k, format!("{p}.coordinate"));
        }
        let c = &coordinates[k];
        if let (Some((lo, hi)), true) = (allowed[k], amplitude.is_finite() && c.home.is_finite()) {
            let (a, b) = (c.home - amplitude.abs(), c.home + amplitude.abs());
            if a < lo - COORD_TOL || b > hi + COORD_TOL {
                let what = if c.range.is_some() {
                    "its declared range, inside which every stroke stays in its cylinder"
                } else {
                    "the range where every stroke stays inside its cylinder"
                };
                ctx.error(
                    ModelError::at(
                        format!("{p}.amplitude"),
                        format!(
                            "the reference motion of `{}` swings over {} (home ± amplitude), leaving {what}, {}",
                            shown(&c.name),
                            interval(c.kind, (a, b)),
                            interval(c.kind, (lo, hi))
                        ),
                    )
                    .expected(format!(
                        "an amplitude of at most {}",
                        coord(c.kind, (c.home - lo).min(hi - c.home).max(0.0))
                    )),
                );
            }
        }
        reference_motion.push(Sinusoid { coordinate: k, amplitude, frequency });
    }

    let mut runtime_bodies = Vec::new();
    if let Some(rp) = &file.runtime_parameters {
        if rp.all_bodies {
            runtime_bodies.extend(0..bodies.len());
        }
        for (i, name) in rp.bodies.iter().enumerate() {
            let path = format!("runtime_parameters.bodies[{i}]");
            match file.bodies.iter().position(|b| b.name == *name) {
                Some(k) if runtime_bodies.contains(&k) => ctx.error(
                    ModelError::at(path, format!("body `{}` is listed twice", shown(name)))
                        .expected("each body once (or `all_bodies: true` alone)"),
                ),
                Some(k) => runtime_bodies.push(k),
                None => {
                    let known: Vec<&str> = file.bodies.iter().map(|b| b.name.as_str()).collect();
                    ctx.error(
                        ModelError::at(path, format!("no body named `{}`", shown(name)))
                            .expected(format!("one of: {}", known.join(", "))),
                    );
                }
            }
        }
    }

    if !ctx.errors.is_empty() {
        return Err(finish(ctx, file_name));
    }
    let mut model = Model {
        name: file.name,
        fingerprint: 0,
        gravity,
        frames,
        bodies,
        cylinders,
        drives,
        structures,
        coordinates,
        var_count,
        end_effector,
        hydraulics,
        reference_motion,
        runtime_bodies,
        named_fields: ctx.named_fields,
    };
    model.fingerprint = fingerprint(&model);
    Ok(model)
}

/// The collected errors with file and position, each once, in the order of the file.
fn finish(ctx: Ctx, file_name: &str) -> ModelErrors {
    let mut seen = HashSet::new();
    let mut errors: Vec<ModelError> = Vec::new();
    for mut e in ctx.errors {
        if !seen.insert((e.path.clone(), e.message.clone())) {
            continue;
        }
        e.file = file_name.to_string();
        if let Some((line, col)) = ctx.locator.find(&e.path) {
            e.line = Some(line);
            e.column = Some(col);
        }
        errors.push(e);
    }
    errors.sort_by_key(|e| (e.line.unwrap_or(usize::MAX), e.column.unwrap_or(0)));
    ModelErrors(errors)
}

/// Checks symmetry, positive definiteness and the triangle inequality of principal moments.
fn check_inertia(m: &Matrix3<f64>, path: &str, ctx: &mut Ctx) {
    if !m.iter().all(|v| v.is_finite()) {
        return;
    }
    let tol = 1e-9 * m.abs().max().max(1.0);
    for (i, j) in [(0, 1), (0, 2), (1, 2)] {
        if (m[(i, j)] - m[(j, i)]).abs() > tol {
            ctx.error(
                ModelError::at(
                    format!("{path}[{j}][{i}]"),
                    format!(
                        "inertia tensor is not symmetric: row {i} column {j} is {}, row {j} column {i} is {}",
                        m[(i, j)],
                        m[(j, i)]
                    ),
                )
                .expected("a symmetric 3×3 tensor (I_ij = I_ji)"),
            );
            return;
        }
    }
    let eig = m.symmetric_eigenvalues();
    let mut e = [eig[0], eig[1], eig[2]];
    e.sort_by(f64::total_cmp);
    let [a, b, c] = e;
    if a <= 0.0 {
        ctx.error(
            ModelError::at(
                path,
                format!("inertia tensor is not positive definite (principal moments {a:.6}, {b:.6}, {c:.6})"),
            )
            .expected("positive principal moments (a symmetric positive definite tensor, kg·m²)"),
        );
    } else {
        let tol = 1e-9 * (a + b + c);
        if c > a + b + tol {
            ctx.error(
                ModelError::at(
                    path,
                    format!(
                        "principal moments {a:.6}, {b:.6}, {c:.6} violate the triangle inequality: {c:.6} > {a:.6} + {b:.6}"
                    ),
                )
                .expected("each principal moment at most the sum of the other two (no real body has these)"),
            );
        }
    }
}

/// Sorts declared frames parents-first (stable in declaration order) and reports invalid,
/// duplicate, undefined and cyclic frame names. Also returns every declared name, placed or not.
fn sort_frames(decls: Vec<Decl>, ctx: &mut Ctx) -> (Vec<Frame>, HashSet<String>) {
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
            }
        })
        .collect();
    (frames, declared)
}

/// FNV-1a over everything numeric and every name: equal for files that differ only in
/// comments, layout or how a number is written.
fn fingerprint(m: &Model) -> u64 {
    struct H(u64);
    impl H {
        fn bytes(&mut self, b: &[u8]) {
            for &x in b {
                self.0 ^= u64::from(x);
                self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
            }
        }
        fn f(&mut self, v: f64) {
            self.bytes(&v.to_bits().to_le_bytes());
        }
        fn s(&mut self, s: &str) {
            self.bytes(&(s.len() as u64).to_le_bytes());
            self.bytes(s.as_bytes());
        }
        fn n(&mut self, v: usize) {
            self.bytes(&(v as u64).to_le_bytes());
        }
    }
    let mut h = H(0xcbf2_9ce4_8422_2325);
    h.s(&m.name);
    m.gravity.iter().for_each(|&v| h.f(v));
    for f in &m.frames {
        h.s(&f.name);
        h.n(f.parent.map_or(usize::MAX, |p| p.0));
        f.translation.iter().chain(f.rotation.iter()).for_each(|&v| h.f(v));
        match f.joint {
            Joint::Fixed => h.n(0),
            Joint::Revolute(v) => h.n(1 + 2 * v.0),
            Joint::Prismatic(v) => h.n(2 + 2 * v.0),
        }
    }
    for b in &m.bodies {
        h.s(&b.name);
        h.n(b.frame.0);
        h.f(b.mass);
        b.com.iter().chain(b.inertia.iter()).for_each(|&v| h.f(v));
    }
    for c in &m.cylinders {
        h.s(&c.name);
        [c.bore, c.rod, c.stroke].iter().for_each(|&v| h.f(v));
    }
    for s in &m.structures {
        let r = &s.revolute;
        h.n(r.coordinate);
        h.n(r.cylinder);
        [r.offset, r.sign, r.pivot_to_joint, r.joint_to_tip, r.dead_length, r.rod_offset]
            .iter()
            .for_each(|&v| h.f(v));
        for p in &s.prismatic {
            h.n(p.coordinate);
            h.n(p.cylinder);
        }
    }
    for c in &m.coordinates {
        h.s(&c.name);
        h.f(c.home);
        // Only when declared, so that models without ranges keep their fingerprints.
        if let Some((lo, hi)) = c.range {
            h.n(1);
            h.f(lo);
            h.f(hi);
        }
    }
    h.n(m.end_effector.0);
    // Only when declared, so that models without drives keep their fingerprints.
    for d in &m.drives {
        h.bytes(b"drive");
        h.s(&d.name);
        h.n(d.coordinate);
        h.n(d.frame.0);
        h.f(d.offset);
        h.f(d.sign);
    }
    // Only when declared, so that models without runtime parameters keep their fingerprints.
    if !m.runtime_bodies.is_empty() {
        h.bytes(b"runtime");
        m.runtime_bodies.iter().for_each(|&k| h.n(k));
    }
    h.0
}
