//! From text to the file's schema: size and nesting limits checked before any parser runs, the
//! YAML parse, and serde_yaml's errors translated into the model's words.
//!
//! A YAML error (syntax, or a field of the wrong shape) stops the read at once: nothing after it
//! can be trusted, so it is reported alone. Unknown fields are the exception: every one is
//! reported in one run (with the first other error after them, if any).

use super::error::{ModelError, ModelErrors};
use super::locate::Locator;
use super::schema::ModelFile;
use super::suggest::suggest;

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

/// The model file's fields, and the locator of its text; or the one error that stops the read.
pub(super) fn parse(text: &str, file_name: &str) -> Result<(ModelFile, Locator), ModelErrors> {
    refuse_pathological(text, file_name)?;
    let locator = Locator::new(text);
    // Plain YAML first: a syntax error or a repeated key is reported as such, not as a
    // mismatch with the model's fields.
    let mut value = match serde_yaml::from_str::<serde_yaml::Value>(text) {
        Err(e) => return Err(ModelErrors::single(yaml_error(e, file_name, &locator, true))),
        Ok(serde_yaml::Value::Null) => {
            let mut e = ModelError::at("", "the model file is empty").expected(
                "a mapping with the model's fields (`name`, `gravity`, `base`, `cylinders`, `structures`, …)",
            );
            (e.file, e.line, e.column) = (file_name.to_string(), Some(1), Some(1));
            return Err(ModelErrors::single(e));
        }
        Ok(v) => v,
    };
    // serde stops at the first unknown field; a typo must not hide a second one. Each unknown
    // field is taken out of the YAML value and the rest read again, until the read succeeds or
    // fails for another reason; every unknown field is then reported, in file order. A field
    // then missing beside an unknown one is most likely the misspelt one: it gets the unknown
    // field's value (not reported twice), so the read goes on past it.
    let mut unknown: Vec<ModelError> = Vec::new();
    // Each unknown field's value, until a missing field of its mapping takes it.
    let mut taken: Vec<Option<serde_yaml::Value>> = Vec::new();
    for _ in 0..2 * MAX_UNKNOWN_FIELDS {
        let attempt = if unknown.is_empty() {
            serde_yaml::from_str::<ModelFile>(text)
        } else {
            // The re-serialized text has other lines: its errors are located by their path.
            serde_yaml::to_string(&value).and_then(|t| serde_yaml::from_str::<ModelFile>(&t))
        };
        let mut e = match attempt {
            Ok(file) if unknown.is_empty() => return Ok((file, locator)),
            Ok(_) => break,
            Err(e) => yaml_error(e, file_name, &locator, false),
        };
        if !unknown.is_empty() {
            (e.line, e.column) = locator.find(&e.path).map_or((None, None), |(l, c)| (Some(l), Some(c)));
        }
        if let Some(field) = quoted_field(&e.message, "unknown field `") {
            if !unknown.is_empty() {
                // The locator has the value's column; serde points at the key, so do we.
                if let (Some(l), Some(c)) = (e.line, e.column) {
                    let line = text.lines().nth(l.saturating_sub(1));
                    let before = line.and_then(|t| t.get(..c.saturating_sub(1))).unwrap_or_default();
                    if let Some(k) = before.rfind(field) {
                        e.column = Some(k + 1);
                    }
                }
            }
            if unknown.len() == MAX_UNKNOWN_FIELDS {
                break;
            }
            if let Some(v) = mapping_at(&mut value, parent(&e.path)).and_then(|m| m.remove(field)) {
                unknown.push(e);
                taken.push(Some(v));
                continue;
            }
        } else if let Some(field) = quoted_field(&e.message, "missing field `") {
            // The unknown field of the same mapping that suggests this one, else the first.
            let here = |u: &ModelError| parent(&u.path) == parent(&e.path);
            let hint = format!("(did you mean `{field}`?)");
            let pick = (0..unknown.len())
                .filter(|&i| taken[i].is_some() && here(&unknown[i]))
                .min_by_key(|&i| !unknown[i].expected.as_deref().is_some_and(|x| x.ends_with(&hint)));
            if let Some(i) = pick {
                let field = field.to_string();
                if let (Some(m), Some(v)) = (mapping_at(&mut value, parent(&e.path)), taken[i].take()) {
                    m.insert(serde_yaml::Value::String(field), v);
                    continue;
                }
            }
        }
        if unknown.is_empty() {
            return Err(ModelErrors::single(e));
        }
        // Independent of the unknown fields: reported with them.
        unknown.push(e);
        break;
    }
    unknown.sort_by_key(|e| (e.line.unwrap_or(usize::MAX), e.column.unwrap_or(usize::MAX)));
    Err(ModelErrors(unknown))
}

/// Most unknown fields reported from one file (each costs a re-read of the rest).
const MAX_UNKNOWN_FIELDS: usize = 50;

/// The field path of the mapping that holds `path`'s last field (`""` at the top level).
fn parent(path: &str) -> &str {
    path.rfind('.').map_or("", |i| &path[..i])
}

/// The field name quoted after `start` in one of serde's messages (`unknown field `x``).
fn quoted_field<'a>(message: &'a str, start: &str) -> Option<&'a str> {
    message.strip_prefix(start)?.split('`').next()
}

/// The mapping at field path `path` (`structures[0].revolute`; `""`: the whole file), if the
/// path leads to one. Its keys are the schema's own field names, which have no dots or brackets.
fn mapping_at<'v>(value: &'v mut serde_yaml::Value, path: &str) -> Option<&'v mut serde_yaml::Mapping> {
    let mut v = value;
    for part in path.split('.').filter(|p| !p.is_empty()) {
        let mut pieces = part.split('[');
        let key = pieces.next().unwrap_or_default();
        if !key.is_empty() {
            v = v.get_mut(key)?;
        }
        for index in pieces {
            v = v.get_mut(index.strip_suffix(']')?.parse::<usize>().ok()?)?;
        }
    }
    v.as_mapping_mut()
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
