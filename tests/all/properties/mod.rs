//! Property tests over random inputs, run by proptest from fixed seeds (so every run sees the
//! same cases) and shrunk when one fails: every random draw of a case (the model generator's,
//! the mutator's, the states') is a number proptest chose, so a failing case is reported
//! reduced towards fewer structures, the first choices and the low ends of ranges, with its YAML.
//!
//! - **Random valid models** (`random_valid_models_0..3`, `VDCGEN_PROPERTY_CASES` models, 40
//!   by default, 200 in `.ci/run`): 1–4 structures in series,
//!   each base a fixed frame (or a chain of two) on the previous link with random offsets and
//!   rotations (about z, x or y, or a general matrix), triangles that close with the home stroke
//!   at 30–70 % of the stroke and |sin q_tip| > 0.1 over the whole stroke, optional prismatic
//!   segments, random masses, centres of mass and SPD inertias `R·diag·Rᵀ` whose principal
//!   moments satisfy the triangle inequality, optional runtime parameters, numbers written as
//!   literals, constants or exact expressions, a random end effector. Every model must go
//!   through the shared pipeline ([`harness::check_text`], the fuzz target's: load, generate,
//!   interpreter equal to the evaluator at home) without panicking, generate with std math too
//!   (one in 8), pass [`check_code`] (`syn` parses the code; finite literals, the API items,
//!   no shadowed `let` bindings), and the interpreted expression graph must equal the generic
//!   evaluator (1e-12 relative, floor 1) at 20 random states inside `coordinate_ranges()`
//!   shrunk 5 %, with the model's and with perturbed runtime parameters.
//! - **Hostile names** (`hostile_names_are_rejected_or_emitted_safely`, 40 cases): the same
//!   models with some names replaced by identifiers of the generated code itself (`state`,
//!   `out`, `t7`, `len_c1`, `wrench_x`, …) or by non-identifiers; each either fails to load with
//!   an `error:` message or passes every check above.
//! - **Random broken inputs** (`broken_inputs_never_panic`): 800 mutations of valid YAML
//!   (deleted, duplicated, moved and swapped lines, random bytes, huge numbers, NaN spellings,
//!   bad expressions, nesting up to 5 000 levels, truncation) and 300 random byte strings;
//!   `Model::from_str_named` never panics and either loads or reports errors whose `Display`
//!   starts with `error:`; the first mutants that still load go through the shared pipeline.
//!   Inputs that overflow the stack (they abort the process, which `catch_unwind` cannot stop)
//!   are replayed in child processes instead, below.
//! - **Fuzz regressions** (`fuzz_regressions_replay`): every file in `tests/fuzz_regressions/`
//!   goes through the shared pipeline (as fuzz/fuzz_targets/parse_validate_generate.rs does) in
//!   a child process, so a stack overflow or an abort is reported per file; a missing or empty
//!   folder fails the test.

use proptest::collection::vec;
use proptest::prelude::any;
use proptest::test_runner::{Config as ProptestConfig, RngAlgorithm, TestCaseError, TestRng, TestRunner};
use quote::ToTokens;
use std::collections::HashSet;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use syn::visit::Visit;
use vdcgen::codegen::emit::{Config, Math};
use vdcgen::codegen::eval::Evaluator;
use vdcgen::codegen::harness::{self, Checked, HarnessError};
use vdcgen::codegen::model::Model;
use vdcgen::codegen::trace;
use vdcgen::codegen::vdc;
use vdcgen::sampling::{self, Rng, Spread};

mod broken;
mod code_check;
mod generator;

use code_check::check_code;
#[allow(unused_imports)] // used by the submodules through `use super::*`
use generator::{random_model, seeded_model, Draw, Spec};

// ---------------------------------------------------------------------------------------------
// Checks
// ---------------------------------------------------------------------------------------------

pub(super) fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "(non-string panic payload)".into())
}

/// `|a − b| ≤ 1e-12·max(|a|, |b|, 1)`.
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(1.0)
}

/// Interpreted expression graph against the generic evaluator at `states` random states inside
/// the coordinate ranges shrunk 5 %. Returns how many states were compared.
fn interpreter_equals_evaluator(model: &Model, states: usize, d: &mut Draw, ctx: &str) -> usize {
    let t = trace::trace(model).expect("not inside another trace");
    let mut ev = Evaluator::new(model.clone());
    let mut values = Vec::new();
    let ranges = model.coordinate_ranges();
    for (k, (&(a, b), c)) in ranges.iter().zip(&model.coordinates).enumerate() {
        assert!(
            a < b && a <= c.home && c.home <= b,
            "{ctx}: coordinate {k} range [{a}, {b}] is empty or misses home {}",
            c.home
        );
    }
    let spread = Spread { margin: 0.05, rate: 1.0, acceleration: 2.0, wrench: 100.0 };
    let mut compared = 0;
    let seed = d.seed();
    for (k, (theta, td, tdd, w)) in sampling::states(model, states, seed, spread).into_iter().enumerate() {
        // Runtime parameters: the model's values first, then perturbed ones (any finite values
        // must give the same numbers in both).
        let mut params = model.default_parameters();
        if k > 0 {
            params.iter_mut().for_each(|p| *p *= d.range(0.8, 1.25));
        }
        if let Err(e) = ev.set_parameters(&params) {
            panic!("{ctx}: the evaluator refuses {} runtime parameters: {e}", params.len());
        }
        if let Err(e) = ev.evaluate(&theta, &td, &tdd, &w) {
            panic!("{ctx}: the evaluator refuses a state inside coordinate_ranges() shrunk 5 % ({e}) at {theta:?}");
        }
        t.graph.eval_into(&t.inputs.flatten(&theta, &td, &tdd, &w, &params), &mut values);
        let ws = ev.workspace();
        let v = |s: vdcgen::codegen::symbolic::Sym| values[s.0 as usize];
        let check = |what: &str, x: f64, y: f64| {
            assert!(close(x, y), "{ctx}: {what}: evaluator {x} vs interpreter {y} at θ = {theta:?}");
        };
        for (k, (c, s)) in ws.actuator.iter().zip(&t.ws.actuator).enumerate() {
            check(&format!("actuator[{k}]"), *c, v(*s));
        }
        for (k, (c, s)) in ws.stroke.iter().zip(&t.ws.stroke).enumerate() {
            check(&format!("stroke[{k}]"), c.pos, v(s.pos));
            check(&format!("stroke rate[{k}]"), c.vel, v(s.vel));
            check(&format!("stroke acceleration[{k}]"), c.acc, v(s.acc));
        }
        for i in 0..model.frames.len() {
            let name = &model.frames[i].name;
            for (x, s) in ws.force[i].to_array().iter().zip(t.ws.force[i].to_array()) {
                check(&format!("force {name}"), *x, v(s));
            }
            for (x, s) in ws.vel[i].to_array().iter().zip(t.ws.vel[i].to_array()) {
                check(&format!("velocity {name}"), *x, v(s));
            }
            for (x, s) in ws.acc[i].to_array().iter().zip(t.ws.acc[i].to_array()) {
                check(&format!("acceleration {name}"), *x, v(s));
            }
            for (x, s) in ws.world_pos[i].iter().zip(t.ws.world_pos[i].iter()) {
                check(&format!("position {name}"), *x, v(*s));
            }
            for (x, s) in ws.world_rot[i].iter().zip(t.ws.world_rot[i].iter()) {
                check(&format!("rotation {name}"), *x, v(*s));
            }
        }
        let base = vdc::base_reaction(ev.mechanism(), ws);
        for (x, s) in base.to_array().iter().zip(t.base_reaction.to_array()) {
            check("base reaction", *x, v(s));
        }
        compared += 1;
    }
    compared
}

/// The shared pipeline (load → generate → interpreter vs evaluator at home) → check code →
/// interpreter vs evaluator at random states, for one random model.
/// `Err` when the model was rejected (only allowed for hostile names).
/// Seconds spent per phase: pipeline, std-math generation, code check, interpreter vs evaluator.
type Phases = [f64; 4];

fn run_model(d: &mut Draw, hostile: f64) -> Result<(Spec, usize, Phases), String> {
    let mut clock = std::time::Instant::now();
    let mut phases = [0.0; 4];
    let mut lap = |k: usize| {
        phases[k] += clock.elapsed().as_secs_f64();
        clock = std::time::Instant::now();
    };
    let spec = random_model(d, hostile);
    let yaml = &spec.yaml;
    let ctx = "a random model";
    let Checked { model, generated, compared_at_home } =
        match catch_unwind(|| harness::check_text(yaml, "random.yaml")) {
            Ok(Ok(c)) => c,
            Ok(Err(HarnessError::Model(e))) => return Err(format!("{e}\n--- YAML ---\n{yaml}")),
            Ok(Err(e)) => panic!("{ctx}: a valid model fails the pipeline: {e}\n--- YAML ---\n{yaml}"),
            Err(p) => panic!("{ctx}: the pipeline panicked: {}\n--- YAML ---\n{yaml}", panic_message(&*p)),
        };
    assert!(compared_at_home, "{ctx}: the evaluator refuses the home state\n{yaml}");
    assert_eq!(model.structures.len(), spec.structures, "{ctx}: structures\n{yaml}");
    assert_eq!(model.cylinders.len(), spec.cylinders, "{ctx}: cylinders\n{yaml}");
    assert_eq!(model.coordinates.len(), spec.structures + spec.prismatic, "{ctx}: coordinates\n{yaml}");
    assert_eq!(model.runtime_bodies.len(), spec.runtime, "{ctx}: runtime bodies\n{yaml}");
    lap(0);
    let std_math = d.chance(1.0 / 8.0).then(|| {
        match catch_unwind(AssertUnwindSafe(|| Config::new().math(Math::Std).generate(&model))) {
            Ok(Ok(g)) => g,
            Ok(Err(e)) => {
                panic!("{ctx}: generate (std math) failed on a valid model: {e}\n--- YAML ---\n{yaml}")
            }
            Err(p) => {
                panic!("{ctx}: generate (std math) panicked: {}\n--- YAML ---\n{yaml}", panic_message(&*p))
            }
        }
    });
    lap(1);
    if let Err(e) = check_code(&generated.code, &model) {
        panic!("{ctx}: generated code fails the check: {e}\n--- YAML ---\n{yaml}");
    }
    if let Some(Err(e)) = std_math.map(|g| check_code(&g.code, &model)) {
        panic!("{ctx}: generated code (std math) fails the check: {e}\n--- YAML ---\n{yaml}");
    }
    lap(2);
    let compared = match catch_unwind(AssertUnwindSafe(|| interpreter_equals_evaluator(&model, 20, d, ctx))) {
        Ok(n) => n,
        Err(p) => panic!("{}\n--- YAML ---\n{yaml}", panic_message(&*p)),
    };
    lap(3);
    Ok((spec, compared, phases))
}

/// How many random valid models the sweep checks: `VDCGEN_PROPERTY_CASES`, else
/// [`DEFAULT_PROPERTY_CASES`]. `.ci/run` runs the full [`CI_PROPERTY_CASES`].
fn property_cases() -> u32 {
    match std::env::var("VDCGEN_PROPERTY_CASES") {
        Ok(v) => v
            .trim()
            .parse()
            .unwrap_or_else(|_| panic!("VDCGEN_PROPERTY_CASES={v:?} is not a number of cases")),
        Err(_) => DEFAULT_PROPERTY_CASES,
    }
}

/// The sweep's size by default: a quick `cargo test` (each model is loaded, generated with its
/// controller, parsed and interpreted at 20 states).
const DEFAULT_PROPERTY_CASES: u32 = 40;

/// The sweep's size in CI (`.ci/run` sets `VDCGEN_PROPERTY_CASES` to it).
#[allow(dead_code)] // documentation: .ci/run holds the number
const CI_PROPERTY_CASES: u32 = 200;

/// The most numbers proptest chooses for one case (past them the case's own seeded stream
/// continues): [`generator_builds_what_it_promises`] checks that a model uses fewer (the draws
/// of its 20 states and their runtime parameters may reach the stream).
const CHOICES: usize = 2048;

/// Runs `cases` proptest cases of `check`, each on a [`Draw`] of proptest's choosing, from a
/// fixed seed per `(name, shard)`, so that every run sees the same cases. A failing case is
/// shrunk (for at most two minutes) and reported with its panic message, which holds its YAML.
fn sweep(name: &str, shard: u8, cases: u32, check: impl Fn(&mut Draw) -> Result<(), TestCaseError>) {
    if cases == 0 {
        return;
    }
    let config = ProptestConfig {
        cases,
        failure_persistence: None,
        max_shrink_time: 120_000,
        ..ProptestConfig::default()
    };
    let mut seed = [0u8; 32];
    seed[0] = shard;
    for (s, b) in seed[1..].iter_mut().zip(name.bytes()) {
        *s = b;
    }
    let mut runner = TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &seed));
    let strategy = (any::<u64>(), vec(any::<u64>(), 0..=CHOICES));
    if let Err(e) = runner.run(&strategy, |(seed, chosen)| check(&mut Draw::replay(chosen, seed))) {
        panic!("{name} (shard {shard}): {e}");
    }
}

/// Random valid models, shard `shard` of four: a quarter of [`property_cases`].
fn valid_models(shard: u8) {
    let cases = property_cases().div_ceil(4);
    let start = std::time::Instant::now();
    let stats = std::cell::RefCell::new((0usize, 0usize, 0usize, [0usize; 5], [0.0f64; 4]));
    sweep("random valid models", shard, cases, |d| {
        match run_model(d, 0.0) {
            Ok((spec, compared, phases)) => {
                let mut s = stats.borrow_mut();
                s.4.iter_mut().zip(phases).for_each(|(t, p)| *t += p);
                s.0 += 1;
                s.1 += compared;
                s.2 += spec.prismatic;
                s.3[spec.structures] += 1;
            }
            Err(e) => panic!(
                "a generated VALID model does not load. If the YAML breaks a rule of the format, \
                 the generator is wrong; otherwise validation rejects a valid model:\n{e}"
            ),
        }
        Ok(())
    });
    let (models, states, prismatic, by_n, time) = stats.into_inner();
    eprintln!(
        "shard {shard}: {models} models (1/2/3/4 structures: {:?}, {prismatic} prismatic segments), \
         {states} states compared, {:.1} s (pipeline {:.1}, std-math generate {:.1}, check {:.1}, compare {:.1})",
        &by_n[1..],
        start.elapsed().as_secs_f64(),
        time[0],
        time[1],
        time[2],
        time[3]
    );
}

// Four tests of a quarter of the cases each, so the harness runs them on every core.
#[test]
fn random_valid_models_0() {
    valid_models(0);
}

#[test]
fn random_valid_models_1() {
    valid_models(1);
}

#[test]
fn random_valid_models_2() {
    valid_models(2);
}

#[test]
fn random_valid_models_3() {
    valid_models(3);
}

#[test]
fn hostile_names_are_rejected_or_emitted_safely() {
    let start = std::time::Instant::now();
    let reasons = std::cell::RefCell::new(Vec::<String>::new());
    let counts = std::cell::Cell::new((0, 0));
    sweep("hostile names", 0, 40, |d| {
        match run_model(d, 0.12) {
            Ok(_) => counts.set((counts.get().0 + 1, counts.get().1)),
            Err(e) => {
                assert!(e.starts_with("error:"), "rejection does not start with `error:`:\n{e}");
                reasons.borrow_mut().push(e.lines().next().unwrap_or("").to_string());
                counts.set((counts.get().0, counts.get().1 + 1));
            }
        }
        Ok(())
    });
    let (loaded, rejected) = counts.get();
    eprintln!(
        "hostile names: {loaded} loaded and passed, {rejected} rejected, {:.1} s",
        start.elapsed().as_secs_f64()
    );
    if std::env::var_os("VDCGEN_SHOW_REJECTIONS").is_some() {
        reasons.borrow().iter().for_each(|r| eprintln!("  rejected: {r}"));
    }
}
