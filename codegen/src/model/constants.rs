//! The model's named constants (`constants:`), evaluated in dependency order so that a constant
//! may use any other; undefined names and cycles are reported once each.

use super::context::Ctx;
use super::error::ModelError;
use super::expr::{self, Expr, ExprError};
use super::schema::{ModelFile, Num};
use super::show::expr_message;
use super::suggest::one_of;
use std::collections::{HashMap, HashSet};

/// Evaluates `constants:` in dependency order, so a constant may use any other.
pub(super) fn evaluate(file: &ModelFile, ctx: &mut Ctx) {
    let mut parsed: Vec<(String, String, Result<Expr, ExprError>)> = Vec::new();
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
fn leftover_constants(file: &ModelFile, rest: Vec<(String, String, Result<Expr, ExprError>)>, ctx: &mut Ctx) {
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
