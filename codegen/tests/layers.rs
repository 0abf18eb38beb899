//! The core's modules form layers that import only downward, so none of them can form a cycle:
//!
//! | layer | modules | holds |
//! | --- | --- | --- |
//! | 0 | `scalar`, `ident`, `domain_rule`, `inertial`, `source`, `rng` | leaves: the scalar trait, identifiers, the domain's tolerances and messages, a body's parameter lists, the bounded file reader, the seeded random generator |
//! | 1 | `dual`, `spatial`, `symbolic` | numbers and spatial algebra over [`Scalar`](vdcgen_codegen::scalar::Scalar) |
//! | 2 | `model` | the model file → the resolved model |
//! | 3 | `vdc`, `hydraulics`, `limits` | the recursion and the cylinder model over any scalar, the sizes of model the generator accepts |
//! | 4 | `control` | the VDC controller over any scalar |
//! | 5 | `eval`, `trace` | the recursion run in `f64` and on symbols |
//! | 6 | `emit` | the generated code |
//! | 7 | `harness` | text → model → code → graph vs evaluator (fuzz target, property tests) |
//!
//! A module may name (`use`, or a path in code) modules of lower layers only: not its own layer's
//! other modules, not a higher one. `#[cfg(test)]` items are not part of the layering: a unit
//! test may compare two layers (the traced graph with the `f64` evaluator, say). The check reads
//! every file of `src/` with `syn`, so comments and doc links do not count and grouped imports
//! (`use crate::{a::X, b::Y}`) and `super::` paths do. Negative controls plant upward imports of
//! each form into real files and check that each one is caught.

use proc_macro2::{TokenStream, TokenTree};
use quote::ToTokens;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// The layers, lowest first.
const LAYERS: [&[&str]; 8] = [
    &["scalar", "ident", "domain_rule", "inertial", "source", "rng"],
    &["dual", "spatial", "symbolic"],
    &["model"],
    &["vdc", "hydraulics", "limits"],
    &["control"],
    &["eval", "trace"],
    &["emit"],
    &["harness"],
];

fn layer(module: &str) -> Option<usize> {
    LAYERS.iter().position(|l| l.contains(&module))
}

/// An import of module `to` in the file `file`, whose top-level module is `from`.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
struct Import {
    file: String,
    from: String,
    to: String,
}

/// Every top-level module of the crate that the items of `source` name, `source` being the
/// file at `path` (relative to `src/`, e.g. `model/coordinates.rs`).
fn imports(path: &str, source: &str) -> Result<BTreeSet<Import>, String> {
    let file = syn::parse_file(source).map_err(|e| format!("{path}: {e}"))?;
    let mut module = module_path(path);
    let mut out = BTreeSet::new();
    walk_items(path, &mut module, &file.items, &mut out);
    Ok(out)
}

/// The module path of a file: `model/controller/read.rs` → `[model, controller, read]`,
/// `vdc/mod.rs` → `[vdc]`, `lib.rs` → `[]`.
fn module_path(path: &str) -> Vec<String> {
    let mut parts: Vec<String> = path.trim_end_matches(".rs").split('/').map(str::to_string).collect();
    if matches!(parts.last().map(String::as_str), Some("mod" | "lib")) {
        parts.pop();
    }
    parts
}

fn is_cfg_test(attrs: &[syn::Attribute]) -> bool {
    attrs.iter().any(|a| a.path().is_ident("cfg") && a.meta.to_token_stream().to_string().contains("test"))
}

fn walk_items(path: &str, module: &mut Vec<String>, items: &[syn::Item], out: &mut BTreeSet<Import>) {
    for item in items {
        let attrs: &[syn::Attribute] = match item {
            syn::Item::Const(i) => &i.attrs,
            syn::Item::Enum(i) => &i.attrs,
            syn::Item::Fn(i) => &i.attrs,
            syn::Item::Impl(i) => &i.attrs,
            syn::Item::Macro(i) => &i.attrs,
            syn::Item::Mod(i) => &i.attrs,
            syn::Item::Static(i) => &i.attrs,
            syn::Item::Struct(i) => &i.attrs,
            syn::Item::Trait(i) => &i.attrs,
            syn::Item::Type(i) => &i.attrs,
            syn::Item::Use(i) => &i.attrs,
            _ => &[],
        };
        if is_cfg_test(attrs) {
            continue;
        }
        if let syn::Item::Mod(m) = item {
            if let Some((_, inner)) = &m.content {
                module.push(m.ident.to_string());
                walk_items(path, module, inner, out);
                module.pop();
            }
            continue;
        }
        scan(path, module, item.to_token_stream(), out);
    }
}

/// Finds the paths `crate::a`, `crate::{a, b::…}`, `super::…::a` and `self::…` in `tokens`.
fn scan(path: &str, module: &[String], tokens: TokenStream, out: &mut BTreeSet<Import>) {
    let tokens: Vec<TokenTree> = tokens.into_iter().collect();
    let from = module.first().cloned().unwrap_or_default();
    // What this level names; inserted at the end, after the recursion into groups.
    let mut named: Vec<String> = Vec::new();
    let mut push = |to: String| named.push(to);
    let ident = |t: Option<&TokenTree>, name: &str| matches!(t, Some(TokenTree::Ident(i)) if i == name);
    let colons = |i: usize| {
        matches!(tokens.get(i), Some(TokenTree::Punct(p)) if p.as_char() == ':')
            && matches!(tokens.get(i + 1), Some(TokenTree::Punct(p)) if p.as_char() == ':')
    };
    let mut i = 0;
    while i < tokens.len() {
        if let TokenTree::Group(g) = &tokens[i] {
            scan(path, module, g.stream(), out);
            i += 1;
            continue;
        }
        // `crate::` or a chain of `super::`, preceded by no `::` (so `x::crate` is not one).
        let preceded = i >= 2 && colons(i - 2);
        let (depth, mut j) = if ident(tokens.get(i), "crate") && colons(i + 1) && !preceded {
            (Some(0), i + 3)
        } else if ident(tokens.get(i), "super") && colons(i + 1) && !preceded {
            let mut up = 1;
            let mut j = i + 3;
            while ident(tokens.get(j), "super") && colons(j + 1) {
                up += 1;
                j += 3;
            }
            (module.len().checked_sub(up), j)
        } else {
            (None, i + 1)
        };
        if let Some(depth) = depth {
            if depth > 0 {
                // Still inside a top-level module: `super::x` names a sibling of the same one.
                push(module[0].clone());
            } else {
                match tokens.get(j) {
                    Some(TokenTree::Ident(m)) => push(m.to_string()),
                    Some(TokenTree::Group(g)) => {
                        // `crate::{a::X, b}`: the first identifier of each comma-separated tree.
                        let mut first = true;
                        for t in g.stream() {
                            match &t {
                                TokenTree::Ident(m) if first => {
                                    push(m.to_string());
                                    first = false;
                                }
                                TokenTree::Punct(p) if p.as_char() == ',' => first = true,
                                _ => first = false,
                            }
                        }
                    }
                    _ => {}
                }
                j += 1;
            }
        }
        i = j.max(i + 1);
    }
    for to in named {
        if !to.is_empty() && to != from {
            out.insert(Import { file: path.to_string(), from: from.clone(), to });
        }
    }
}

/// The imports that break the layering: to a module of the same or a higher layer, or from or to
/// a module no layer lists.
fn violations(imports: &BTreeSet<Import>) -> Vec<String> {
    let mut bad = Vec::new();
    for imp in imports {
        match (layer(&imp.from), layer(&imp.to)) {
            (Some(a), Some(b)) if b < a => {}
            (Some(a), Some(b)) => bad.push(format!(
                "{}: `{}` (layer {a}) imports `{}` (layer {b}): only lower layers may be imported",
                imp.file, imp.from, imp.to
            )),
            (None, _) => bad.push(format!("{}: module `{}` is in no layer", imp.file, imp.from)),
            (_, None) => {
                bad.push(format!("{}: `{}` imports `{}`, which is in no layer", imp.file, imp.from, imp.to))
            }
        }
    }
    bad
}

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

/// Every `.rs` file under `src/`, as (path relative to `src/` with `/`, text).
fn sources() -> Vec<(String, String)> {
    fn walk(dir: &Path, root: &Path, out: &mut Vec<(String, String)>) {
        let mut entries: Vec<PathBuf> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
        entries.sort();
        for p in entries {
            if p.is_dir() {
                walk(&p, root, out);
            } else if p.extension().is_some_and(|e| e == "rs") {
                let rel = p.strip_prefix(root).unwrap().to_string_lossy().replace('\\', "/");
                out.push((rel, std::fs::read_to_string(&p).unwrap()));
            }
        }
    }
    let mut out = Vec::new();
    walk(&src(), &src(), &mut out);
    out
}

fn all_imports(files: &[(String, String)]) -> BTreeSet<Import> {
    files.iter().flat_map(|(p, s)| imports(p, s).unwrap()).collect()
}

#[test]
fn the_core_imports_only_downward() {
    let files = sources();
    assert!(files.len() > 50, "read only {} files", files.len());
    let imports = all_imports(&files);
    let bad = violations(&imports);
    assert!(bad.is_empty(), "{}", bad.join("\n"));
    // The scan sees imports at all: the recursion reads the model, the emitter the trace.
    let has = |from: &str, to: &str| imports.iter().any(|i| i.from == from && i.to == to);
    assert!(has("vdc", "model") && has("emit", "trace") && has("model", "domain_rule"));
}

#[test]
fn every_module_has_a_layer() {
    let lib = std::fs::read_to_string(src().join("lib.rs")).unwrap();
    let file = syn::parse_file(&lib).unwrap();
    let declared: BTreeSet<String> = file
        .items
        .iter()
        .filter_map(|i| match i {
            syn::Item::Mod(m) => Some(m.ident.to_string()),
            _ => None,
        })
        .collect();
    let listed: BTreeSet<String> = LAYERS.iter().flat_map(|l| l.iter().map(|m| m.to_string())).collect();
    assert_eq!(declared, listed, "lib.rs's modules and the layer table differ");
}

/// Negative controls: an upward import planted into a real file, in each form the scan reads,
/// is caught; the same text in a comment, a string or a test module is not an import.
#[test]
fn planted_upward_imports_are_caught() {
    let files = sources();
    let text = |p: &str| files.iter().find(|(q, _)| q == p).map(|(_, s)| s.clone()).unwrap();
    let planted = |p: &str, extra: &str| {
        let mut f = files.clone();
        let i = f.iter().position(|(q, _)| q == p).unwrap();
        f[i].1 = format!("{}\n{extra}\n", text(p));
        violations(&all_imports(&f))
    };
    // Each form: a plain `use`, a group, a path in code, `super::super::` to the root, and an
    // import within one layer.
    let cases = [
        ("model/coordinates.rs", "use crate::vdc::Mechanism;", "`model` (layer 2) imports `vdc`"),
        ("model/segments.rs", "use crate::{ident, emit::Config};", "`model` (layer 2) imports `emit`"),
        (
            "vdc/kinematics.rs",
            "fn f() { let _ = crate::eval::Evaluator::new; }",
            "`vdc` (layer 3) imports `eval`",
        ),
        ("model/controller/read.rs", "use super::super::super::control::Mode;", "imports `control`"),
        ("vdc/mod.rs", "use crate::hydraulics::Chambers;", "`vdc` (layer 3) imports `hydraulics`"),
        ("domain_rule.rs", "use crate::model::Model;", "`domain_rule` (layer 0) imports `model`"),
    ];
    for (file, extra, want) in cases {
        let bad = planted(file, extra);
        assert!(bad.iter().any(|b| b.contains(want) && b.starts_with(file)), "{file} + {extra}: {bad:?}");
    }
    // Not imports: a comment, a doc link, a string, a test module, and a sibling by `super::`.
    for extra in [
        "// use crate::emit::Config;",
        "/// See [`crate::emit::Config`].\nfn g() {}",
        "const S: &str = \"crate::emit::Config\";",
        "#[cfg(test)]\nmod more_tests { use crate::eval::Evaluator; }",
        "use super::error::ModelError as E2;",
    ] {
        assert_eq!(planted("model/segments.rs", extra), Vec::<String>::new(), "{extra}");
    }
    // A module nobody placed in a layer is reported.
    let mut f = files.clone();
    f.push(("fresh.rs".into(), "use crate::model::Model;".into()));
    assert!(violations(&all_imports(&f)).iter().any(|b| b.contains("`fresh` is in no layer")));
}
