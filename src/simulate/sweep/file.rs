//! The sweep file: YAML, the shared settings at the top (`vdcgen simulate`'s options), then
//! `grid:` (lists whose Cartesian product are the runs, the first list varying slowest) or
//! `random:` (`runs`, `seed` and per quantity a list to pick from or `{ uniform: [lo, hi] }`).
//! Every value is checked here, with the file and field named, so that a run fails only
//! for what the run itself does.

use super::{apply, Quantity, Sweep, Value};
use crate::simulate::closed_loop::{ControllerKind, Gain, Motion, Settings};
use crate::trajectory::{read_csv_file, ReadOptions};
use serde_yaml::Value as Yaml;
use std::path::Path;
use vdcgen_codegen::model::Model;

/// Most runs a sweep may list (a grid's product grows fast; each row is kept until written).
pub const MAX_RUNS: usize = 1_000_000;

/// Why a sweep file cannot be used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SweepError {
    /// The file cannot be read.
    #[error("cannot read {file}: {source}")]
    Read {
        /// The file.
        file: String,
        /// Why.
        source: std::io::Error,
    },
    /// The file is not YAML.
    #[error("{file}: not YAML: {source}")]
    Yaml {
        /// The file.
        file: String,
        /// The parser's message (with line and column).
        source: serde_yaml::Error,
    },
    /// A field has a value it cannot have, or is unknown.
    #[error("{file}: field `{field}`: expected {expected}")]
    Invalid {
        /// The file.
        file: String,
        /// The field, as a path (`grid.payload_kg[2]`).
        field: String,
        /// What it must be (and what was found).
        expected: String,
    },
}

/// The shared settings a sweep file may set, besides the varied quantities' names.
const SETTINGS: [&str; 7] =
    ["smooth", "duration", "controller", "adaptation", "noise", "damping", "plant_step"];

/// What the quantities' names are, for messages.
const QUANTITIES: &str =
    "payload_kg, seed, uncertainty, motion, joint_gain_<coordinate>, cartesian_gain_<x|y|z>, \
                          position_gain_<cylinder> or force_gain_<cylinder>";

impl Sweep {
    /// The sweep in file `path` for `model` (motion files relative to the sweep file's folder).
    pub fn from_path(path: &Path, model: &Model) -> Result<Sweep, SweepError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|source| SweepError::Read { file: file.clone(), source })?;
        let dir = path.parent().unwrap_or(Path::new("."));
        Sweep::from_str_named(&text, &file, dir, model)
    }

    /// The sweep in `text`, named `file` in messages, its motion files relative to `dir`.
    pub fn from_str_named(text: &str, file: &str, dir: &Path, model: &Model) -> Result<Sweep, SweepError> {
        let root: Yaml =
            serde_yaml::from_str(text).map_err(|source| SweepError::Yaml { file: file.into(), source })?;
        Reader { file, dir, model, motions: Vec::new(), smooth: 9 }.sweep(&root)
    }
}

struct Reader<'a> {
    file: &'a str,
    dir: &'a Path,
    model: &'a Model,
    motions: Vec<(String, Motion)>,
    smooth: usize,
}

fn show(v: &Yaml) -> String {
    serde_yaml::to_string(v).map_or_else(|_| "?".into(), |s| s.trim().chars().take(60).collect())
}

impl Reader<'_> {
    fn bad(&self, field: &str, expected: impl std::fmt::Display) -> SweepError {
        SweepError::Invalid { file: self.file.into(), field: field.into(), expected: expected.to_string() }
    }

    fn map<'y>(&self, v: &'y Yaml, field: &str) -> Result<Vec<(String, &'y Yaml)>, SweepError> {
        let m = v
            .as_mapping()
            .ok_or_else(|| self.bad(field, format!("a mapping of names to values, found `{}`", show(v))))?;
        m.iter()
            .map(|(k, v)| match k.as_str() {
                Some(k) => Ok((k.to_string(), v)),
                None => Err(self.bad(field, format!("names as keys, found `{}`", show(k)))),
            })
            .collect()
    }

    fn number(&self, v: &Yaml, field: &str, what: &str, ok: fn(f64) -> bool) -> Result<f64, SweepError> {
        match v.as_f64() {
            Some(x) if ok(x) => Ok(x),
            _ => Err(self.bad(field, format!("{what}, found `{}`", show(v)))),
        }
    }

    fn bool(&self, v: &Yaml, field: &str) -> Result<bool, SweepError> {
        v.as_bool().ok_or_else(|| self.bad(field, format!("true or false, found `{}`", show(v))))
    }

    fn quantity(&self, name: &str, field: &str) -> Result<Quantity, SweepError> {
        Ok(match name {
            "payload_kg" => Quantity::Payload,
            "seed" => Quantity::Seed,
            "uncertainty" => Quantity::Uncertainty,
            "motion" => Quantity::Motion,
            _ => Quantity::Gain(Gain::parse(self.model, name).ok_or_else(|| {
                self.bad(
                    field,
                    format!(
                        "one of {}, {QUANTITIES} (the model's names), grid or random; found `{name}`",
                        SETTINGS.join(", ")
                    ),
                )
            })?),
        })
    }

    /// A quantity's value, checked (a motion file read once and kept).
    fn value(&mut self, q: Quantity, v: &Yaml, field: &str) -> Result<Value, SweepError> {
        let number = |r: &Self, what, ok| r.number(v, field, what, ok).map(Value::Number);
        match q {
            Quantity::Payload => number(self, "a mass ≥ 0 kg", |x| x >= 0.0 && x.is_finite()),
            Quantity::Gain(_) => number(self, "a positive gain", |x| x > 0.0 && x.is_finite()),
            Quantity::Seed => match v.as_u64() {
                Some(s) => Ok(Value::Integer(s)),
                None => Err(self.bad(field, format!("a seed, an integer ≥ 0, found `{}`", show(v)))),
            },
            Quantity::Uncertainty => match v.as_str() {
                Some(t @ ("published" | "none")) => Ok(Value::Text(t.into())),
                _ => {
                    number(self, "`published`, `none` or a factor ≥ 0 of the published uncertainty", |x| {
                        x >= 0.0 && x.is_finite()
                    })
                }
            },
            Quantity::Motion => {
                let t = v.as_str().ok_or_else(|| {
                    self.bad(field, format!("`joint`, `cartesian` or a motion CSV file, found `{}`", show(v)))
                })?;
                if !self.motions.iter().any(|(n, _)| n == t) {
                    let m = match t {
                        "joint" => Motion::Joint,
                        "cartesian" => Motion::Cartesian,
                        path => {
                            let p = self.dir.join(path);
                            if !p.is_file() {
                                return Err(self.bad(
                                    field,
                                    format!(
                                        "`joint`, `cartesian` or a motion CSV file (no file {})",
                                        p.display()
                                    ),
                                ));
                            }
                            let o = ReadOptions::window(self.smooth);
                            Motion::Samples(
                                read_csv_file(&p, self.model, &o)
                                    .map_err(|e| self.bad(field, format!("a motion: {e}")))?,
                            )
                        }
                    };
                    self.motions.push((t.to_string(), m));
                }
                Ok(Value::Text(t.into()))
            }
        }
    }

    fn setting(&self, s: &mut Settings, name: &str, v: &Yaml) -> Result<(), SweepError> {
        let positive = |x: f64| x > 0.0 && x.is_finite();
        match name {
            "duration" => {
                s.duration = Some(self.number(v, name, "a positive number of seconds", positive)?)
            }
            "plant_step" => {
                s.plant_step = Some(self.number(v, name, "a positive plant step, s", positive)?)
            }
            "adaptation" => s.adaptation = self.bool(v, name)?,
            "noise" => s.noise = self.bool(v, name)?,
            "damping" => s.damping = self.bool(v, name)?,
            "controller" => {
                s.controller = match v.as_str() {
                    Some("vdc") => ControllerKind::Vdc,
                    Some("feedforward") => ControllerKind::Feedforward,
                    Some("none") => ControllerKind::None,
                    _ => return Err(self.bad(name, format!("vdc, feedforward or none, found `{}`", show(v)))),
                }
            }
            _ => {}
        }
        Ok(())
    }

    fn sweep(mut self, root: &Yaml) -> Result<Sweep, SweepError> {
        let fields = self.map(root, "(top level)")?;
        let mut base = Settings::new(Motion::Cartesian);
        // The smoothing window first: the motion files are read with it.
        if let Some((_, v)) = fields.iter().find(|(k, _)| k == "smooth") {
            self.smooth = match v.as_u64() {
                Some(n) if n >= 3 && n % 2 == 1 => n as usize,
                _ => {
                    return Err(
                        self.bad("smooth", format!("an odd number of samples ≥ 3, found `{}`", show(v)))
                    )
                }
            };
        }
        let mut plan = None;
        let mut fixed = Vec::new();
        for (k, v) in &fields {
            match k.as_str() {
                "grid" | "random" => {
                    if plan.is_some() {
                        return Err(self.bad(k, "either `grid:` or `random:`, not both"));
                    }
                    plan = Some((k.clone(), *v));
                }
                name if SETTINGS.contains(&name) => self.setting(&mut base, name, v)?,
                name => {
                    let q = self.quantity(name, name)?;
                    let value = self.value(q, v, name)?;
                    fixed.push((q, value));
                }
            }
        }
        for (q, v) in &fixed {
            apply(&mut base, *q, v, &self.motions);
        }
        let (kind, spec) =
            plan.ok_or_else(|| self.bad("grid", "a `grid:` or a `random:` section: what the runs vary"))?;
        let (varied, runs) = if kind == "grid" { self.grid(spec)? } else { self.random(spec)? };
        Ok(Sweep { base, varied, runs, motions: self.motions })
    }

    fn list<'y>(&self, v: &'y Yaml, field: &str) -> Result<&'y Vec<Yaml>, SweepError> {
        match v.as_sequence() {
            Some(l) if !l.is_empty() => Ok(l),
            _ => Err(self.bad(field, format!("a non-empty list of values, found `{}`", show(v)))),
        }
    }

    #[allow(clippy::type_complexity)]
    fn grid(&mut self, spec: &Yaml) -> Result<(Vec<(String, Quantity)>, Vec<Vec<Value>>), SweepError> {
        let mut varied = Vec::new();
        let mut lists: Vec<Vec<Value>> = Vec::new();
        for (name, v) in self.map(spec, "grid")? {
            let field = format!("grid.{name}");
            let q = self.quantity(&name, &field)?;
            let mut values = Vec::new();
            for (i, x) in self.list(v, &field)?.iter().enumerate() {
                values.push(self.value(q, x, &format!("{field}[{i}]"))?);
            }
            varied.push((name, q));
            lists.push(values);
        }
        if varied.is_empty() {
            return Err(self.bad("grid", "at least one quantity and its list of values"));
        }
        let total = lists.iter().try_fold(1usize, |n, l| n.checked_mul(l.len()).filter(|&n| n <= MAX_RUNS));
        let total = total.ok_or_else(|| {
            self.bad("grid", format!("at most {MAX_RUNS} runs (the product of the lists' lengths)"))
        })?;
        // Run i's digits in the mixed radix of the lists' lengths, the first list the slowest.
        let runs = (0..total)
            .map(|mut i| {
                let mut r = vec![Value::Number(0.0); lists.len()];
                for (slot, l) in r.iter_mut().zip(&lists).rev() {
                    *slot = l[i % l.len()].clone();
                    i /= l.len();
                }
                r
            })
            .collect();
        Ok((varied, runs))
    }

    #[allow(clippy::type_complexity)]
    fn random(&mut self, spec: &Yaml) -> Result<(Vec<(String, Quantity)>, Vec<Vec<Value>>), SweepError> {
        let fields = self.map(spec, "random")?;
        let get = |k: &str| fields.iter().find(|(n, _)| n == k).map(|(_, v)| *v);
        if let Some((k, _)) = fields.iter().find(|(k, _)| !["runs", "seed", "vary"].contains(&k.as_str())) {
            return Err(self.bad(&format!("random.{k}"), "only `runs`, `seed` and `vary` in `random:`"));
        }
        let runs = match get("runs").map(|v| (v, v.as_u64())) {
            Some((_, Some(n))) if n >= 1 && n as usize <= MAX_RUNS => n as usize,
            found => {
                let found = found.map_or("nothing".into(), |(v, _)| format!("`{}`", show(v)));
                return Err(
                    self.bad("random.runs", format!("a number of runs, 1 to {MAX_RUNS}, found {found}"))
                );
            }
        };
        let seed = match get("seed") {
            None => 1,
            Some(v) => v
                .as_u64()
                .ok_or_else(|| self.bad("random.seed", format!("an integer ≥ 0, found `{}`", show(v))))?,
        };
        let vary = get("vary").ok_or_else(|| self.bad("random.vary", "the quantities to vary and how"))?;
        enum Draw {
            Pick(Vec<Value>),
            Uniform(f64, f64),
            Seed(u64, u64),
        }
        let mut varied = Vec::new();
        let mut draws = Vec::new();
        for (name, v) in self.map(vary, "random.vary")? {
            let field = format!("random.vary.{name}");
            let q = self.quantity(&name, &field)?;
            let draw = if v.as_sequence().is_some() {
                let mut values = Vec::new();
                for (i, x) in self.list(v, &field)?.iter().enumerate() {
                    values.push(self.value(q, x, &format!("{field}[{i}]"))?);
                }
                Draw::Pick(values)
            } else {
                let range = v.get("uniform").and_then(Yaml::as_sequence).filter(|r| r.len() == 2);
                let range = range.filter(|_| {
                    !matches!(q, Quantity::Motion) && v.as_mapping().is_some_and(|m| m.len() == 1)
                });
                let range = range.ok_or_else(|| {
                    self.bad(
                        &field,
                        format!(
                            "a list of values, or (numbers only) `{{ uniform: [lo, hi] }}`, found `{}`",
                            show(v)
                        ),
                    )
                })?;
                let (lo, hi) = (&range[0], &range[1]);
                let f = format!("{field}.uniform");
                let (a, b) = (self.value(q, lo, &f)?, self.value(q, hi, &f)?);
                match (a, b) {
                    (Value::Number(a), Value::Number(b)) if a <= b => Draw::Uniform(a, b),
                    (Value::Integer(a), Value::Integer(b)) if a <= b => Draw::Seed(a, b),
                    _ => return Err(self.bad(&f, "two numbers, the lower first")),
                }
            };
            varied.push((name, q));
            draws.push(draw);
        }
        if varied.is_empty() {
            return Err(self.bad("random.vary", "at least one quantity"));
        }
        // Drawn here, run by run and quantity by quantity: the same file gives the same runs.
        let mut rng = crate::sampling::Rng::new(seed);
        let runs = (0..runs)
            .map(|_| {
                draws
                    .iter()
                    .map(|d| match d {
                        Draw::Pick(l) => {
                            l[((rng.next_f64() * l.len() as f64) as usize).min(l.len() - 1)].clone()
                        }
                        Draw::Uniform(a, b) => Value::Number(rng.range(*a, *b)),
                        // Uniform over the integers lo..=hi.
                        Draw::Seed(a, b) => {
                            Value::Integer(a + rng.next_u64() % (b - a).saturating_add(1).max(1))
                        }
                    })
                    .collect()
            })
            .collect();
        Ok((varied, runs))
    }
}
