//! Property tests over seeded random inputs (the generator is [`vdcgen::sampling::Rng`],
//! SplitMix64, so every run sees the same cases).
//!
//! - **Random valid models** (`random_valid_models_0..3`, 200 seeds): 1–4 structures in series,
//!   each base a fixed frame (or a chain of two) on the previous link with random offsets and
//!   rotations (about z, x or y, or a general matrix), triangles that close with the home stroke
//!   at 30–70 % of the stroke and |sin q_tip| > 0.1 over the whole stroke, optional prismatic
//!   segments, random masses, centres of mass and SPD inertias `R·diag·Rᵀ` whose principal
//!   moments satisfy the triangle inequality, optional runtime parameters, numbers written as
//!   literals, constants or exact expressions, a random end effector. Every model must go
//!   through the shared pipeline ([`harness::check_text`], the fuzz target's: load, generate,
//!   interpreter equal to the evaluator at home) without panicking, generate with std math too
//!   (every 8th), pass [`check_code`] (`syn` parses the code; finite literals, the API items,
//!   no shadowed `let` bindings), and the interpreted expression graph must equal the generic
//!   evaluator (1e-12 relative, floor 1) at 20 random states inside `coordinate_ranges()`
//!   shrunk 5 %, with the model's and with perturbed runtime parameters.
//! - **Hostile names** (`hostile_names_are_rejected_or_emitted_safely`, 40 seeds): the same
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

// ---------------------------------------------------------------------------------------------
// Random numbers and YAML pieces
// ---------------------------------------------------------------------------------------------

/// The seeded generator with the few draws the model generator needs.
struct Draw(Rng);

impl Draw {
    fn new(seed: u64) -> Self {
        // Spread nearby seeds apart (SplitMix64 seeds 0, 1, 2 … start close).
        Draw(Rng::new(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ 0x5851_f42d_4c95_7f2d))
    }
    fn unit(&mut self) -> f64 {
        self.0.next_f64()
    }
    fn range(&mut self, a: f64, b: f64) -> f64 {
        self.0.range(a, b)
    }
    fn log_range(&mut self, a: f64, b: f64) -> f64 {
        self.range(a.ln(), b.ln()).exp()
    }
    fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }
    fn below(&mut self, n: usize) -> usize {
        ((self.unit() * n as f64) as usize).min(n.saturating_sub(1))
    }
    fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
    fn sign(&mut self) -> f64 {
        if self.chance(0.5) {
            1.0
        } else {
            -1.0
        }
    }
    /// A uniformly random rotation (Shoemake's quaternion method), rows.
    fn rotation(&mut self) -> [[f64; 3]; 3] {
        let (u1, u2, u3) = (self.unit(), self.unit(), self.unit());
        let tau = std::f64::consts::TAU;
        let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
        let (x, y, z, w) =
            (a * (tau * u2).sin(), a * (tau * u2).cos(), b * (tau * u3).sin(), b * (tau * u3).cos());
        [
            [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - z * w), 2.0 * (x * z + y * w)],
            [2.0 * (x * y + z * w), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - x * w)],
            [2.0 * (x * z - y * w), 2.0 * (y * z + x * w), 1.0 - 2.0 * (x * x + y * y)],
        ]
    }
    fn shuffle<T>(&mut self, v: &mut [T]) {
        for i in (1..v.len()).rev() {
            let j = self.below(i + 1);
            v.swap(i, j);
        }
    }
}

/// Shortest round-trip decimal of `v` (what `{:?}` prints), always with a digit before `e`.
fn lit(v: f64) -> String {
    format!("{v:?}")
}

/// A YAML double-quoted string.
fn quoted(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if (c as u32) < 0x20 || c == '\u{7f}' => out.push_str(&format!("\\x{:02x}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// Which kind of name a [`Names`] policy is asked for.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Kind {
    Frame,
    Cylinder,
    Coordinate,
    Body,
    Model,
}

/// Identifier-like names that collide with the generated code's own identifiers: parameters
/// (`state`, `out`), inputs (`wrench_x`, `theta1_dot`), temporaries (`t7`), labels (`q_b11`),
/// fallback names (`frame3`), module constants (`HOME`), or each other after case folding.
const HOSTILE_IDENTS: &[&str] = &[
    "state",
    "out",
    "t1",
    "t7",
    "t12",
    "t40",
    "t150",
    "wrench_x",
    "wrench_rz",
    "theta1_dot",
    "theta2_ddot",
    "x1_ddot",
    "home",
    "HOME",
    "frames",
    "FRAMES",
    "cylinders",
    "model_name",
    "coordinate_ranges",
    "coordinate_tolerance",
    "check_coordinates",
    "frame0",
    "frame3",
    "cylinder0",
    "cylinder1",
    "coordinate0",
    "coordinate1",
    "body2",
    "q_b11",
    "qd_b11",
    "x_c1",
    "fc_c1",
    "len_c1",
    "v_b11_x",
    "f_b14_rz",
    "a_b",
    "A_B",
    "Bc1",
    "bc1",
    "BC1",
    "f64",
    "libm",
    "core",
    "ok",
    "err",
    "solution",
    "check_finite",
    "evaluate",
    "domain_error",
    "theta1",
    "theta2",
    "x1",
    "x2",
    "c1",
    "p1",
    "b11",
    "tc1",
    "ee",
    "EE",
    "m2",
    "p_body_0_mass",
    "p_body_1_ixx",
    "p_body_2_com_z",
    "parameters",
    "default_parameters",
    "PARAMETER_NAMES",
];

/// Names that are not identifiers at all: quotes, comment openers, newlines, non-ASCII, keywords.
const HOSTILE_TEXT: &[&str] = &[
    "a-b", "x\"y", "*/", "/*", "// x", "a\nb", "é", "ü1", "fn", "self", "Self", "r#type", "type", "", " ",
    "_", "__", "1abc", "x{y}", "a;b", "'", "\\", "\u{2028}",
];

/// How names are chosen: plain identifiers, or sometimes a hostile one.
struct Names {
    hostile: f64,
    used: Vec<(Kind, String)>,
}

impl Names {
    /// Whether `name` repeats a name of the same kind, ignoring ASCII case (the loader's rule).
    fn taken(&self, kind: Kind, name: &str) -> bool {
        self.used.iter().any(|(k, n)| *k == kind && n.eq_ignore_ascii_case(name))
    }

    fn name(&mut self, d: &mut Draw, kind: Kind, plain: String) -> String {
        if d.chance(self.hostile) {
            let h = if d.chance(0.85) { d.pick(HOSTILE_IDENTS) } else { d.pick(HOSTILE_TEXT) }.to_string();
            // Unique within its kind, or the model is invalid for a reason unrelated to names.
            if kind == Kind::Model || !self.taken(kind, &h) {
                self.used.push((kind, h.clone()));
                return h;
            }
        }
        let mut name = plain;
        while kind != Kind::Model && self.taken(kind, &name) {
            name.push_str("_u");
        }
        self.used.push((kind, name.clone()));
        name
    }
}

// ---------------------------------------------------------------------------------------------
// The random valid model
// ---------------------------------------------------------------------------------------------

/// Writes numbers as literals, constants or exact expressions.
struct Writer<'a> {
    d: &'a mut Draw,
    constants: Vec<String>,
    /// Names of the bodies written so far.
    bodies: Vec<String>,
}

impl Writer<'_> {
    /// `v` as a YAML value: a literal, a named constant, or an expression with exactly `v`'s
    /// value (`2 * (v/2)` is exact).
    fn num(&mut self, v: f64) -> String {
        match self.d.below(12) {
            0 => {
                let name = format!("k{}", self.constants.len());
                self.constants.push(format!("  {name}: {}\n", lit(v)));
                name
            }
            1 => format!("\"2 * ({})\"", lit(v / 2.0)),
            2 => {
                // A constant defined through another one, out of order (resolution must sort).
                let (a, b) = (format!("k{}", self.constants.len()), format!("k{}", self.constants.len() + 1));
                self.constants.push(format!("  {a}: \"{b} * 2\"\n"));
                self.constants.push(format!("  {b}: {}\n", lit(v / 2.0)));
                a
            }
            _ => lit(v),
        }
    }

    fn vec3(&mut self, v: [f64; 3]) -> String {
        format!("[{}, {}, {}]", self.num(v[0]), self.num(v[1]), self.num(v[2]))
    }

    /// A random rotation in one of the accepted spellings (or none).
    fn rotation(&mut self, indent: &str) -> String {
        match self.d.below(6) {
            0 => String::new(),
            1 | 2 => {
                let a = self.d.range(-3.1, 3.1);
                let axis = if self.d.chance(0.5) { "z" } else { *self.d.pick(&["x", "y"]) };
                let a = if self.d.chance(0.3) {
                    format!("\"{} * deg\"", lit(a.to_degrees()))
                } else {
                    self.num(a)
                };
                format!("{indent}rotation: {{ {axis}: {a} }}\n")
            }
            _ => {
                let r = self.d.rotation();
                let mut s = format!("{indent}rotation:\n");
                for row in r {
                    s.push_str(&format!("{indent}  - [{}, {}, {}]\n", lit(row[0]), lit(row[1]), lit(row[2])));
                }
                s
            }
        }
    }

    fn offset(&mut self, scale: f64) -> [f64; 3] {
        let mut v = [0.0; 3];
        for x in &mut v {
            if self.d.chance(0.8) {
                *x = self.d.range(-scale, scale);
            }
        }
        v
    }
}

/// A body on `frame`: random mass and centre of mass, inertia `R·diag(a, b, c)·Rᵀ` with
/// principal moments from a triangle (each at most the sum of the other two, with a margin).
fn body(w: &mut Writer, names: &mut Names, frame: &str, k: usize) -> String {
    let d = &mut *w.d;
    let mass = d.log_range(0.5, 600.0);
    let size = d.log_range(0.05, 1.5);
    let (a, b) = (mass * size * size * d.range(0.02, 0.3), mass * size * size * d.range(0.02, 0.3));
    let (lo, hi) = ((a - b).abs(), a + b);
    let c = lo + (hi - lo) * d.range(0.1, 0.9);
    let r = if d.chance(0.3) { [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]] } else { d.rotation() };
    let diag = [a, b, c];
    // Exactly symmetric as written: the lower triangle is computed as the upper one.
    let entry = |i: usize, j: usize| -> f64 {
        let (i, j) = (i.min(j), i.max(j));
        (0..3).map(|k| r[i][k] * diag[k] * r[j][k]).sum()
    };
    let m: [[f64; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|j| entry(i, j)));
    let com =
        if d.chance(0.15) { [0.0; 3] } else { [d.range(-0.6, 0.6), d.range(-0.4, 0.4), d.range(-0.2, 0.2)] };
    let name = names.name(w.d, Kind::Body, format!("body_{k}"));
    w.bodies.push(name.clone());
    let mut s = format!("  - name: {}\n    frame: {}\n", quoted(&name), quoted(frame));
    s.push_str(&format!("    mass: {}\n    com: {}\n    inertia:\n", w.num(mass), w.vec3(com)));
    for row in m {
        s.push_str(&format!("      - [{}, {}, {}]\n", lit(row[0]), lit(row[1]), lit(row[2])));
    }
    s
}

/// What the generator built, for the checks.
struct Spec {
    yaml: String,
    structures: usize,
    prismatic: usize,
    cylinders: usize,
    /// Bodies whose inertial parameters are runtime inputs.
    runtime: usize,
}

/// The triangle of one revolute segment: lengths, stroke, dead length, home joint angle.
struct Triangle {
    l: f64,
    lt: f64,
    stroke: f64,
    dead_length: f64,
    home_q: f64,
}

/// Picks `L`, `Lt`, the home joint angle `q` (either assembly branch), then a stroke and a home
/// fraction `u ∈ (0.3, 0.7)`, and sets the dead length so that the home length
/// `d = √(L² + Lt² + 2 L Lt cos q)` sits at `dead_length + u·stroke`; the stroke is kept small
/// enough that both end stops stay at `|q| ∈ [0.35, π − 0.35]`, so `|sin q_tip| = L |sin q| / d`
/// stays well away from 0 over the whole range.
fn triangle(d: &mut Draw) -> Triangle {
    loop {
        let l = d.range(0.25, 1.5);
        let lt = l * d.range(0.3, 1.3);
        let branch = d.sign();
        let qm = d.range(0.8, std::f64::consts::PI - 0.8);
        let len = |q: f64| (l * l + lt * lt + 2.0 * l * lt * q.cos()).sqrt();
        let d_home = len(qm);
        let (d_min, d_max) = (len(std::f64::consts::PI - 0.35), len(0.35));
        let u = d.range(0.3, 0.7);
        let most = ((d_home - d_min) / u).min((d_max - d_home) / (1.0 - u));
        let stroke = most * d.range(0.2, 0.95);
        let dead_length = d_home - u * stroke;
        let ends_ok = [dead_length, dead_length + stroke].iter().all(|&dd| {
            let c = (dd * dd - l * l - lt * lt) / (2.0 * l * lt);
            c.abs() < 1.0 && l * (1.0 - c * c).sqrt() / dd > 0.1
        });
        let sin_tip = l * qm.sin() / d_home;
        if stroke > 0.02 && dead_length > 0.05 && ends_ok && sin_tip > 0.1 {
            return Triangle { l, lt, stroke, dead_length, home_q: branch * qm };
        }
    }
}

/// A random valid model as YAML text (`hostile` is the chance that a name is a hostile one).
fn random_model(seed: u64, hostile: f64) -> Spec {
    let mut d = Draw::new(seed);
    let mut names = Names { hostile, used: Vec::new() };
    let n = 1 + d.below(4);
    let mut w = Writer { d: &mut d, constants: Vec::new(), bodies: Vec::new() };

    let mut cylinders: Vec<String> = Vec::new();
    let mut structures = String::new();
    let mut frames: Vec<String> = Vec::new();
    let mut bodies = String::new();
    // Name, then the room from home to the nearer end of its range (for the reference motion).
    let mut coordinates: Vec<(String, f64)> = Vec::new();
    let mut prismatic = 0;
    let mut nbody = 0;

    let fname = |w: &mut Writer, names: &mut Names, plain: String| names.name(w.d, Kind::Frame, plain);

    let base = fname(&mut w, &mut names, "Bc1".into());
    let mut head = format!("base:\n  frame: {}\n", quoted(&base));
    if w.d.chance(0.8) {
        let t = w.offset(1.0);
        head.push_str(&format!("  translation: {}\n", w.vec3(t)));
    }
    head.push_str(&w.rotation("  "));
    if w.d.chance(0.5) {
        bodies.push_str(&body(&mut w, &mut names, &base, nbody));
        nbody += 1;
    }

    // Frames on the current last link where the next structure (or the tool) may hang.
    let mut link: Vec<String> = Vec::new();
    for i in 1..=n {
        let base_i = if i == 1 {
            base.clone()
        } else {
            // A chain of one or two fixed frames from a frame of the previous link.
            let mut parent = w.d.pick(&link).clone();
            let hops = 1 + w.d.below(2);
            let mut last = String::new();
            for h in 0..hops {
                let plain = if h + 1 == hops { format!("Bc{i}") } else { format!("M{i}") };
                last = fname(&mut w, &mut names, plain);
                let t = w.offset(0.8);
                let mut f = format!("  - name: {}\n    parent: {}\n", quoted(&last), quoted(&parent));
                if t != [0.0; 3] || w.d.chance(0.5) {
                    f.push_str(&format!("    translation: {}\n", w.vec3(t)));
                }
                f.push_str(&w.rotation("    "));
                frames.push(f);
                parent = last.clone();
            }
            if w.d.chance(0.5) {
                bodies.push_str(&body(&mut w, &mut names, &last, nbody));
                nbody += 1;
            }
            last
        };

        let tri = triangle(w.d);
        let sign = w.d.sign();
        let offset = w.d.range(-3.0, 3.0);
        let home = sign * (tri.home_q - offset);
        let cyl = names.name(w.d, Kind::Cylinder, format!("c{i}"));
        let bore = w.d.range(0.04, 0.2);
        let rod = bore * w.d.range(0.3, 0.9);
        let rod_offset = tri.dead_length * w.d.range(0.05, 0.6);
        let mut c = format!(
            "  - name: {}\n    bore: {}\n    rod: {}\n    stroke: {}\n    dead_length: {}\n",
            quoted(&cyl),
            w.num(bore),
            w.num(rod),
            w.num(tri.stroke),
            w.num(tri.dead_length)
        );
        if w.d.chance(0.8) {
            c.push_str(&format!("    rod_offset: {}\n", w.num(rod_offset)));
        }
        if w.d.chance(0.5) {
            let (a, b) = (w.d.range(1e-4, 5e-3), w.d.range(1e-4, 5e-3));
            let q = w.d.range(1e-4, 3e-3);
            c.push_str(&format!(
                "    hose_volumes: [{}, {}]\n    valve_nominal_flow: {}\n",
                lit(a),
                lit(b),
                lit(q)
            ));
        }
        cylinders.push(c);

        let coord = names.name(w.d, Kind::Coordinate, format!("theta{i}"));
        let theta_at = |stroke: f64| {
            let dd = tri.dead_length + stroke;
            let c = (dd * dd - tri.l * tri.l - tri.lt * tri.lt) / (2.0 * tri.l * tri.lt);
            sign * (tri.home_q.signum() * c.acos() - offset)
        };
        let room = (theta_at(0.0) - home).abs().min((theta_at(tri.stroke) - home).abs());
        coordinates.push((coord.clone(), room));
        let f = [
            fname(&mut w, &mut names, format!("B{i}1")),
            fname(&mut w, &mut names, format!("Tc{i}")),
            fname(&mut w, &mut names, format!("B{i}3")),
            fname(&mut w, &mut names, format!("B{i}4")),
        ];
        let sname = names.name(w.d, Kind::Model, format!("s{i}"));
        let mut s = String::new();
        s.push_str(&format!(
            "  - name: {}\n    revolute:\n      coordinate: {}\n",
            quoted(&sname),
            quoted(&coord)
        ));
        s.push_str(&format!("      joint_angle:\n        offset: {}\n", w.num(offset)));
        if sign < 0.0 || w.d.chance(0.5) {
            s.push_str(&format!("        sign: {}\n", if sign < 0.0 { "-1" } else { "1" }));
        }
        s.push_str(&format!(
            "      home: {}\n      pivot_to_joint: {}\n      joint_to_tip: {}\n      cylinder: {}\n",
            w.num(home),
            w.num(tri.l),
            w.num(tri.lt),
            quoted(&cyl)
        ));
        s.push_str(&format!(
            "      frames: {{ base: {}, joint: {}, tip: {}, cylinder: {}, rod: {} }}\n",
            quoted(&base_i),
            quoted(&f[0]),
            quoted(&f[1]),
            quoted(&f[2]),
            quoted(&f[3])
        ));
        for (k, frame) in [&f[0], &f[2], &f[3]].into_iter().enumerate() {
            if k == 0 || w.d.chance(0.85) {
                bodies.push_str(&body(&mut w, &mut names, frame, nbody));
                nbody += 1;
            }
        }
        link = vec![f[0].clone(), f[1].clone()];

        if w.d.chance(0.4) {
            prismatic += 1;
            let pc = names.name(w.d, Kind::Cylinder, format!("p{i}"));
            let bore = w.d.range(0.03, 0.12);
            let rod = bore * w.d.range(0.3, 0.9);
            let stroke = w.d.range(0.1, 1.5);
            cylinders.push(format!(
                "  - name: {}\n    bore: {}\n    rod: {}\n    stroke: {}\n",
                quoted(&pc),
                w.num(bore),
                w.num(rod),
                w.num(stroke)
            ));
            let pcoord = names.name(w.d, Kind::Coordinate, format!("x{i}"));
            let home = stroke * w.d.range(0.2, 0.8);
            coordinates.push((pcoord.clone(), home.min(stroke - home)));
            let pf =
                [fname(&mut w, &mut names, format!("P{i}2")), fname(&mut w, &mut names, format!("B{i}5"))];
            let mount = w.d.pick(&link).clone();
            let t = w.offset(0.5);
            s.push_str(&format!(
                "    prismatic:\n      coordinate: {}\n      home: {}\n      cylinder: {}\n",
                quoted(&pcoord),
                w.num(home),
                quoted(&pc)
            ));
            if w.d.chance(0.7) {
                let so = w.d.range(0.0, 0.3);
                s.push_str(&format!("      stroke_offset: {}\n", w.num(so)));
            }
            s.push_str(&format!("      mount:\n        parent: {}\n", quoted(&mount)));
            if w.d.chance(0.8) {
                s.push_str(&format!("        translation: {}\n", w.vec3(t)));
            }
            s.push_str(&w.rotation("        "));
            s.push_str(&format!(
                "      frames: {{ cylinder: {}, rod: {} }}\n",
                quoted(&pf[0]),
                quoted(&pf[1])
            ));
            for frame in &pf {
                if w.d.chance(0.85) {
                    bodies.push_str(&body(&mut w, &mut names, frame, nbody));
                    nbody += 1;
                }
            }
            link = vec![pf[1].clone()];
        }
        structures.push_str(&s);
    }

    // The end effector: a segment frame of the last link, or a fixed frame (chain) on it.
    let ee = if w.d.chance(0.2) {
        w.d.pick(&link).clone()
    } else {
        let ee = fname(&mut w, &mut names, "EE".into());
        let parent = w.d.pick(&link).clone();
        let t = w.offset(1.0);
        let mut f = format!(
            "  - name: {}\n    parent: {}\n    translation: {}\n",
            quoted(&ee),
            quoted(&parent),
            w.vec3(t)
        );
        f.push_str(&w.rotation("    "));
        frames.push(f);
        if w.d.chance(0.5) {
            bodies.push_str(&body(&mut w, &mut names, &ee, nbody));
        }
        ee
    };

    // Model order of cylinders and of the free frames need not follow the structures.
    let ncyl = cylinders.len();
    if w.d.chance(0.5) {
        w.d.shuffle(&mut cylinders);
    }
    w.d.shuffle(&mut frames);

    let gravity = match w.d.below(4) {
        0 => [0.0, 0.0, -9.81],
        1 => [w.d.range(-10.0, 10.0), w.d.range(-10.0, 10.0), w.d.range(-10.0, 10.0)],
        _ => [0.0, -9.8066, 0.0],
    };
    let mname = names.name(w.d, Kind::Model, format!("random-{seed}"));
    let mut yaml = format!("# random model, seed {seed}\nname: {}\n", quoted(&mname));
    if w.d.chance(0.5) {
        yaml.push_str("description: >\n  A random model of the property tests.\n");
    }
    let g = w.vec3(gravity);
    let mut body_text = format!("gravity: {g}\n{head}cylinders:\n");
    body_text.extend(cylinders);
    body_text.push_str("structures:\n");
    body_text.push_str(&structures);
    if !frames.is_empty() {
        body_text.push_str("frames:\n");
        body_text.extend(frames);
    }
    let mut runtime = 0;
    if !bodies.is_empty() && w.d.chance(0.97) {
        body_text.push_str("bodies:\n");
        body_text.push_str(&bodies);
        // Runtime inertial parameters: some bodies, or all of them.
        if w.d.chance(0.1) {
            body_text.push_str("runtime_parameters: { all_bodies: true }\n");
            runtime = w.bodies.len();
        } else if w.d.chance(0.25) {
            let mut chosen: Vec<String> = w.bodies.clone();
            w.d.shuffle(&mut chosen);
            chosen.truncate(1 + w.d.below(3.min(chosen.len())));
            runtime = chosen.len();
            let list: Vec<String> = chosen.iter().map(|b| quoted(b)).collect();
            body_text.push_str(&format!("runtime_parameters:\n  bodies: [{}]\n", list.join(", ")));
        }
    }
    body_text.push_str(&format!("end_effector: {}\n", quoted(&ee)));
    if w.d.chance(0.5) {
        body_text.push_str(
            "hydraulics:\n  supply_pressure: 190e5\n  return_pressure: 10e5\n  bulk_modulus: 800e6\n  \
             valve_nominal_pressure_drop: 70e5\n  valve_bandwidth: 30\n  valve_damping: 0.707\n",
        );
    }
    if w.d.chance(0.5) {
        body_text.push_str("reference_motion:\n");
        for (c, room) in &coordinates {
            if w.d.chance(0.7) {
                let (a, f) = (room * w.d.range(0.05, 0.8), w.d.range(0.05, 0.5));
                body_text.push_str(&format!(
                    "  - {{ coordinate: {}, amplitude: {}, frequency: {} }}\n",
                    quoted(c),
                    lit(a),
                    lit(f)
                ));
            }
        }
    }
    if !w.constants.is_empty() {
        yaml.push_str("constants:\n");
        yaml.extend(w.constants.drain(..));
    }
    yaml.push_str(&body_text);
    Spec { yaml, structures: n, prismatic, cylinders: ncyl, runtime }
}

// ---------------------------------------------------------------------------------------------
// Checks
// ---------------------------------------------------------------------------------------------

fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "(non-string panic payload)".into())
}

/// Generated Rust checked with `syn`: it parses as a file; every float literal is finite and no
/// raw identifier or raw string is emitted; outside string literals, no comment marker of the
/// emitter is left and no block comment opens (comments are not tokens, so these two look at
/// the text); the API items are there with their signatures, the model's counts and its
/// fingerprint; `mod frame` and `mod cylinder` define each constant once; and no `let` rebinds
/// a function's parameter or a name bound before it in the same or an enclosing block (a
/// shadowed value is read from the wrong binding). Returns a description of the first problem.
fn check_code(code: &str, model: &Model) -> Result<(), String> {
    let file = syn::parse_file(code).map_err(|e| format!("does not parse as Rust: {e}"))?;
    let mut lits = Literals::default();
    lits.visit_file(&file);
    if let Some(problem) = lits.problem {
        return Err(problem);
    }
    let mut outside = code.to_string();
    lits.strings.sort_by_key(|s| std::cmp::Reverse(s.len()));
    for s in &lits.strings {
        outside = outside.replace(s.as_str(), "\"\"");
    }
    if outside.contains("__vdcgen_comment") {
        return Err("a comment marker of the emitter is left".into());
    }
    if outside.contains("/*") {
        return Err("a block comment in generated code".into());
    }

    let sig = |text: String| syn::parse_str::<syn::Signature>(&text).map(|s| s.to_token_stream().to_string());
    let (nc, nd) = (model.cylinders.len(), model.drives.len());
    for expected in [
        format!("fn cylinder_forces(state: &State) -> Result<[f64; {nc}], DomainError>"),
        format!("fn drive_torques(state: &State) -> Result<[f64; {nd}], DomainError>"),
        "fn evaluate(state: &State) -> Result<Solution, DomainError>".to_string(),
        "fn evaluate_into(state: &State, out: &mut Solution) -> Result<(), DomainError>".to_string(),
    ] {
        let want = sig(expected.clone()).map_err(|e| format!("bad expectation {expected}: {e}"))?;
        let found = file.items.iter().any(|item| {
            matches!(item, syn::Item::Fn(f) if matches!(f.vis, syn::Visibility::Public(_))
                && f.sig.to_token_stream().to_string() == want)
        });
        if !found {
            return Err(format!("missing `pub {expected}`"));
        }
    }
    let public = |vis: &syn::Visibility| matches!(vis, syn::Visibility::Public(_));
    for name in ["State", "Solution"] {
        if !file.items.iter().any(|i| matches!(i, syn::Item::Struct(s) if public(&s.vis) && s.ident == name))
        {
            return Err(format!("missing `pub struct {name}`"));
        }
    }
    let consts = |items: &[syn::Item]| -> Vec<(String, String)> {
        items
            .iter()
            .filter_map(|i| match i {
                syn::Item::Const(c) => Some((c.ident.to_string(), c.expr.to_token_stream().to_string())),
                _ => None,
            })
            .collect()
    };
    let top = consts(&file.items);
    let value = |name: &str| top.iter().find(|(n, _)| n == name).map(|(_, v)| v.replace('_', ""));
    let counts = [
        ("COORDINATES", model.coordinates.len().to_string()),
        ("CYLINDERS", nc.to_string()),
        ("FRAMES", model.frames.len().to_string()),
        ("MODEL_FINGERPRINT", format!("{:#018x}", model.fingerprint)),
    ];
    for (name, n) in counts {
        let got = value(name);
        if got.as_deref().map(|v| v.trim_end_matches("usize").trim_end_matches("u64")) != Some(n.as_str()) {
            return Err(format!("`{name}` is {got:?}, not {n}"));
        }
    }
    for m in ["frame", "cylinder"] {
        let items = file.items.iter().find_map(|i| match i {
            syn::Item::Mod(md) if public(&md.vis) && md.ident == m => md.content.as_ref().map(|c| &c.1),
            _ => None,
        });
        let items = items.ok_or(format!("missing `pub mod {m}`"))?;
        let mut names: Vec<String> = consts(items).into_iter().map(|c| c.0).collect();
        names.sort();
        if let Some(w) = names.windows(2).find(|w| w[0] == w[1]) {
            return Err(format!("`mod {m}` defines `{}` twice", w[0]));
        }
    }
    let mut bindings = Bindings::default();
    bindings.visit_file(&file);
    bindings.problem.map_or(Ok(()), Err)
}

/// Every string literal's source text (for the text-level checks), and the first float literal
/// that is not finite, raw identifier or raw string.
#[derive(Default)]
struct Literals {
    strings: Vec<String>,
    problem: Option<String>,
}

impl Literals {
    fn literal(&mut self, text: String) {
        if text.starts_with('r') || text.starts_with("br") {
            self.problem.get_or_insert(format!("raw string {text}"));
        }
        if text.starts_with('"') || text.starts_with('\'') {
            self.strings.push(text);
        }
    }

    /// Macro arguments are tokens, not syntax: their literals are looked at one by one.
    fn tokens(&mut self, tokens: proc_macro2::TokenStream) {
        for t in tokens {
            match t {
                proc_macro2::TokenTree::Literal(l) => self.literal(l.to_string()),
                proc_macro2::TokenTree::Group(g) => self.tokens(g.stream()),
                proc_macro2::TokenTree::Ident(i) => self.visit_ident(&i),
                proc_macro2::TokenTree::Punct(_) => {}
            }
        }
    }
}

impl<'ast> Visit<'ast> for Literals {
    fn visit_lit_str(&mut self, l: &'ast syn::LitStr) {
        self.literal(l.token().to_string());
    }

    fn visit_lit_char(&mut self, l: &'ast syn::LitChar) {
        self.literal(l.token().to_string());
    }

    fn visit_lit_float(&mut self, l: &'ast syn::LitFloat) {
        if !l.base10_parse::<f64>().is_ok_and(f64::is_finite) {
            self.problem.get_or_insert(format!("float literal `{l}` is not finite"));
        }
    }

    fn visit_ident(&mut self, i: &'ast proc_macro2::Ident) {
        if i.to_string().starts_with("r#") {
            self.problem.get_or_insert(format!("raw identifier `{i}`"));
        }
    }

    fn visit_macro(&mut self, m: &'ast syn::Macro) {
        syn::visit::visit_macro(self, m);
        self.tokens(m.tokens.clone());
    }
}

/// Per function, the names bound so far in each enclosing block (the outermost: parameters).
#[derive(Default)]
struct Bindings {
    function: String,
    scopes: Vec<HashSet<String>>,
    problem: Option<String>,
}

impl Bindings {
    fn function(&mut self, sig: &syn::Signature, block: &syn::Block) {
        self.function = sig.ident.to_string();
        let mut params = PatNames::default();
        for arg in &sig.inputs {
            if let syn::FnArg::Typed(t) = arg {
                params.visit_pat(&t.pat);
            }
        }
        self.scopes = vec![params.0.into_iter().collect()];
        self.visit_block(block);
        self.scopes.clear();
    }
}

impl<'ast> Visit<'ast> for Bindings {
    fn visit_item_fn(&mut self, f: &'ast syn::ItemFn) {
        self.function(&f.sig, &f.block);
    }

    fn visit_impl_item_fn(&mut self, f: &'ast syn::ImplItemFn) {
        self.function(&f.sig, &f.block);
    }

    fn visit_block(&mut self, b: &'ast syn::Block) {
        self.scopes.push(HashSet::new());
        syn::visit::visit_block(self, b);
        self.scopes.pop();
    }

    fn visit_local(&mut self, l: &'ast syn::Local) {
        // The initializer is evaluated before the pattern binds.
        if let Some(init) = &l.init {
            self.visit_local_init(init);
        }
        let mut names = PatNames::default();
        names.visit_pat(&l.pat);
        for name in names.0 {
            if self.scopes.iter().any(|s| s.contains(&name)) {
                let what =
                    if self.scopes[0].contains(&name) { "rebinds its parameter" } else { "binds again" };
                self.problem.get_or_insert(format!(
                    "`fn {}` {what} `{name}` (a shadowed value is read from the wrong binding)",
                    self.function
                ));
            }
            if let Some(s) = self.scopes.last_mut() {
                s.insert(name);
            }
        }
    }
}

/// The names a pattern binds.
#[derive(Default)]
struct PatNames(Vec<String>);

impl<'ast> Visit<'ast> for PatNames {
    fn visit_pat_ident(&mut self, p: &'ast syn::PatIdent) {
        self.0.push(p.ident.to_string());
        syn::visit::visit_pat_ident(self, p);
    }
}

/// `|a − b| ≤ 1e-12·max(|a|, |b|, 1)`.
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(1.0)
}

/// Interpreted expression graph against the generic evaluator at `states` random states inside
/// the coordinate ranges shrunk 5 %. Returns how many states were compared.
fn interpreter_equals_evaluator(model: &Model, states: usize, seed: u64, ctx: &str) -> usize {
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
    let mut d = Draw::new(seed ^ 0x7061_7261);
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

fn run_model(seed: u64, hostile: f64) -> Result<(Spec, usize, Phases), String> {
    let mut clock = std::time::Instant::now();
    let mut phases = [0.0; 4];
    let mut lap = |k: usize| {
        phases[k] += clock.elapsed().as_secs_f64();
        clock = std::time::Instant::now();
    };
    let spec = random_model(seed, hostile);
    let yaml = &spec.yaml;
    let ctx = format!("seed {seed}");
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
    let std_math = (seed % 8 == 0).then(|| {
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
    let compared =
        match catch_unwind(AssertUnwindSafe(|| interpreter_equals_evaluator(&model, 20, seed, &ctx))) {
            Ok(n) => n,
            Err(p) => panic!("{}\n--- YAML ---\n{yaml}", panic_message(&*p)),
        };
    lap(3);
    Ok((spec, compared, phases))
}

/// Random valid models, seeds `from..to`.
fn valid_models(from: u64, to: u64) {
    let start = std::time::Instant::now();
    let (mut models, mut states, mut prismatic, mut by_n) = (0, 0, 0, [0usize; 5]);
    let mut time = [0.0; 4];
    for seed in from..to {
        match run_model(seed, 0.0) {
            Ok((spec, compared, phases)) => {
                time.iter_mut().zip(phases).for_each(|(t, p)| *t += p);
                models += 1;
                states += compared;
                prismatic += spec.prismatic;
                by_n[spec.structures] += 1;
            }
            Err(e) => panic!(
                "seed {seed}: a generated VALID model does not load. If the YAML breaks a rule of the \
                 format, the generator is wrong; otherwise validation rejects a valid model:\n{e}"
            ),
        }
    }
    eprintln!(
        "seeds {from}..{to}: {models} models (1/2/3/4 structures: {:?}, {prismatic} prismatic segments), \
         {states} states compared, {:.1} s (pipeline {:.1}, std-math generate {:.1}, check {:.1}, compare {:.1})",
        &by_n[1..],
        start.elapsed().as_secs_f64(),
        time[0],
        time[1],
        time[2],
        time[3]
    );
}

// Four tests of 50 models each, so the harness runs them on every core.
#[test]
fn random_valid_models_0() {
    valid_models(0, 50);
}

#[test]
fn random_valid_models_1() {
    valid_models(50, 100);
}

#[test]
fn random_valid_models_2() {
    valid_models(100, 150);
}

#[test]
fn random_valid_models_3() {
    valid_models(150, 200);
}

/// The generator itself: the triangles it builds close with the home stroke inside the stroke,
/// and its inertias pass the loader's checks (a generator bug shows here first).
#[test]
fn generator_builds_what_it_promises() {
    let mut d = Draw::new(7);
    for _ in 0..1000 {
        let t = triangle(&mut d);
        let len = (t.l * t.l + t.lt * t.lt + 2.0 * t.l * t.lt * t.home_q.cos()).sqrt();
        let u = (len - t.dead_length) / t.stroke;
        assert!((0.299..=0.701).contains(&u), "home stroke fraction {u}");
        assert!((t.l * t.home_q.sin() / len).abs() > 0.1);
    }
    let a = random_model(3, 0.0).yaml;
    assert_eq!(a, random_model(3, 0.0).yaml, "the generator is deterministic");
    // `VDCGEN_DUMP_MODELS=dir` writes a few random models there (seeds for the fuzzer's corpus).
    if let Some(dir) = std::env::var_os("VDCGEN_DUMP_MODELS") {
        for seed in [5, 17, 42, 77, 123, 199] {
            let path = Path::new(&dir).join(format!("random_{seed}.yaml"));
            std::fs::write(&path, random_model(seed, 0.0).yaml).expect("write a random model");
        }
    }
}

/// The code check rejects what it is meant to reject.
#[test]
fn code_check_catches_broken_code() {
    let spec = random_model(11, 0.0);
    let model = Model::from_str_named(&spec.yaml, "random.yaml").expect("a valid random model");
    let code = Config::new().generate(&model).expect("generate").code;
    check_code(&code, &model).expect("the real code passes");
    // Comment openers inside string literals are text, not comments.
    let names = code.replacen("pub const MODEL_NAME: &str = \"", "pub const MODEL_NAME: &str = \"/* // ", 1);
    check_code(&names, &model).expect("comment openers inside a string literal pass");
    let at = code.find("pub fn evaluate_into").expect("evaluate_into");
    let body = at + code[at..].find("let ").expect("a let");
    let name_end = body + 4 + code[body + 4..].find(' ').expect("a name");
    let first_let = code[body..name_end].to_string();
    let after = body + code[body..].find(";\n").expect("the first let ends") + 2;
    let broken = [
        ("a brace removed", code.replacen('}', "", 1)),
        ("a bracket added", code.replacen('[', "[[", 1)),
        ("a comment marker left", code.replacen("// ", "// __vdcgen_comment!(\"x\"); ", 1)),
        ("an open string", code.replacen("\"", "", 1)),
        ("a non-finite literal", code.replacen(" 0.0", " 1e999", 1)),
        ("a stray character", code.replacen(';', ";\u{20ac}", 1)),
        ("a shadowed binding", format!("{}{first_let} = 0.0; {}", &code[..body], &code[body..])),
        ("a rebound parameter", format!("{}let state = 0.0; {}", &code[..body], &code[body..])),
        ("a missing item", code.replace("pub fn cylinder_forces", "pub fn forces")),
        ("a block comment", code.replacen(";\n", "; /* x */\n", 1)),
        ("a raw identifier", format!("{}let r#type = 0.0; {}", &code[..body], &code[body..])),
        ("a wrong count", code.replace("pub const FRAMES: usize = ", "pub const FRAMES: usize = 1 + ")),
        (
            "a shadowing in a nested block",
            format!("{}{{ {first_let} = 0.0; }} {}", &code[..after], &code[after..]),
        ),
    ];
    for (what, text) in broken {
        assert!(check_code(&text, &model).is_err(), "the check misses {what}");
    }
}

#[test]
fn hostile_names_are_rejected_or_emitted_safely() {
    let start = std::time::Instant::now();
    let (mut loaded, mut rejected) = (0, 0);
    let mut failures = Vec::new();
    let mut reasons: Vec<String> = Vec::new();
    for seed in 1000..1040 {
        let r = catch_unwind(|| run_model(seed, 0.12));
        match r {
            Ok(Ok(_)) => loaded += 1,
            Ok(Err(e)) => {
                assert!(e.starts_with("error:"), "seed {seed}: rejection does not start with `error:`:\n{e}");
                reasons.push(e.lines().next().unwrap_or("").to_string());
                rejected += 1;
            }
            Err(p) => failures.push(format!("seed {seed}: {}", panic_message(&*p))),
        }
    }
    eprintln!(
        "hostile names: {loaded} loaded and passed, {rejected} rejected, {} failed, {:.1} s",
        failures.len(),
        start.elapsed().as_secs_f64()
    );
    if std::env::var_os("VDCGEN_SHOW_REJECTIONS").is_some() {
        reasons.iter().for_each(|r| eprintln!("  rejected: {r}"));
    }
    if !failures.is_empty() {
        panic!("{} of 40 models with hostile names fail:\n\n{}", failures.len(), failures.join("\n\n"));
    }
}

// ---------------------------------------------------------------------------------------------
// Broken inputs
// ---------------------------------------------------------------------------------------------

/// The valid texts mutations start from: the shipped models and a few random ones.
fn seeds_for_mutation() -> Vec<String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut out = vec![std::fs::read_to_string(root.join("model.yaml")).expect("model.yaml")];
    let mut files: Vec<PathBuf> = std::fs::read_dir(root.join("tests/models"))
        .map(|d| d.filter_map(Result::ok).map(|e| e.path()).collect())
        .unwrap_or_default();
    files.sort();
    for p in files.iter().filter(|p| p.extension().is_some_and(|e| e == "yaml")) {
        out.push(std::fs::read_to_string(p).expect("test model"));
    }
    for seed in 0..6 {
        out.push(random_model(500 + seed, 0.0).yaml);
    }
    out
}

const NASTY_VALUES: &[&str] = &[
    "1e308",
    "-1e308",
    "1e309",
    "-1e400",
    "1.7976931348623157e308",
    "4.9e-324",
    "1e-320",
    "0",
    "-0",
    "-1",
    ".nan",
    ".NaN",
    "NaN",
    "nan",
    "\"nan\"",
    ".inf",
    "-.inf",
    "inf",
    "\"inf\"",
    "\"1/0\"",
    "\"0/0\"",
    "\"sqrt(-1)\"",
    "\"acos(2)\"",
    "\"1e308 * 10\"",
    "\"-(-(-(-1)))\"",
    "\"2 ^ 2000\"",
    "\"pi ^ pi ^ pi ^ pi\"",
    "\"atan2(0, 0)\"",
    "\"x\"",
    "\"undefined_constant\"",
    "\"deg deg\"",
    "\"(\"",
    "\")\"",
    "\"1 +\"",
    "\"sin()\"",
    "\"sin(1, 2, 3)\"",
    "\"€\"",
    "~",
    "null",
    "true",
    "[]",
    "{}",
    "[1, 2]",
    "[1, 2, 3, 4]",
    "[[1, 2, 3], [4, 5, 6]]",
    "\"\"",
    "''",
    "!!binary aGVsbG8=",
    "&a 1",
    "*a",
    "99999999999999999999999999999999",
    "0x10",
    "0o17",
    "1_000",
    "+.5",
    "1e",
    "--1",
];

/// One random mutation of `text`.
fn mutate(d: &mut Draw, text: &str) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    if lines.is_empty() {
        lines.push(String::new());
    }
    let n = lines.len();
    match d.below(11) {
        0 => {
            let k = d.below(n);
            lines.remove(k);
        }
        1 => {
            let k = d.below(n);
            let l = lines[k].clone();
            lines.insert(k, l);
        }
        2 => {
            // Swap the values of two `key: value` lines.
            let (a, b) = (d.below(n), d.below(n));
            let split = |l: &str| l.find(": ").map(|i| (l[..i + 2].to_string(), l[i + 2..].to_string()));
            if let (Some((ka, va)), Some((kb, vb))) = (split(&lines[a]), split(&lines[b])) {
                lines[a] = ka + &vb;
                lines[b] = kb + &va;
            }
        }
        3 => {
            // Replace a value by a nasty one.
            let k = d.below(n);
            let v = *d.pick(NASTY_VALUES);
            if let Some(i) = lines[k].find(": ") {
                lines[k] = format!("{}{v}", &lines[k][..i + 2]);
            } else if let Some(i) = lines[k].find('[') {
                lines[k] = format!("{}[{v}, {v}, {v}]", &lines[k][..i]);
            } else {
                lines[k] = format!("{}{v}", lines[k]);
            }
        }
        4 => {
            // Replace one number inside a line by a nasty value.
            let k = d.below(n);
            let l = &lines[k];
            if let Some(i) = l.find(|c: char| c.is_ascii_digit()) {
                let j = l[i..]
                    .find(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e'))
                    .map_or(l.len(), |j| i + j);
                let v = *d.pick(NASTY_VALUES);
                lines[k] = format!("{}{v}{}", &l[..i], &l[j..]);
            }
        }
        5 => {
            // Random bytes (as chars) at a random place.
            let k = d.below(n);
            let count = 1 + d.below(8);
            let mut s: String = lines[k].clone();
            for _ in 0..count {
                let c = match d.below(4) {
                    0 => char::from(d.below(128) as u8),
                    1 => *d.pick(&[
                        ':', '-', '[', ']', '{', '}', '"', '\'', '#', '&', '*', '!', '|', '>', '%', '@', '`',
                        '\t',
                    ]),
                    2 => char::from_u32(0x80 + d.below(0x2_0000) as u32).unwrap_or('\u{fffd}'),
                    _ => *d.pick(&['\u{0}', '\u{feff}', '\u{2028}', '\u{202e}', '\r']),
                };
                let at =
                    s.char_indices().map(|(i, _)| i).nth(d.below(s.chars().count() + 1)).unwrap_or(s.len());
                s.insert(at, c);
            }
            lines[k] = s;
        }
        6 => {
            // Deep nesting in a value: flow sequences, flow mappings or block mappings.
            let k = d.below(n);
            let depth = [10, 100, 127, 128, 129, 200, 1000, 5000][d.below(8)];
            let nest = match d.below(4) {
                0 => "[".repeat(depth) + &"]".repeat(depth),
                1 => "{a: ".repeat(depth) + "1" + &"}".repeat(depth),
                2 => format!("\"{}1{}\"", "(".repeat(depth), ")".repeat(depth)),
                _ => format!("\"{}1\"", "-".repeat(depth)),
            };
            if let Some(i) = lines[k].find(": ") {
                lines[k] = format!("{}{nest}", &lines[k][..i + 2]);
            } else {
                let indent: String = lines[k].chars().take_while(|c| *c == ' ').collect();
                let mut block = String::new();
                for level in 0..depth.min(300) {
                    block.push_str(&format!("{}{}k{level}:\n", indent, " ".repeat(level)));
                }
                lines[k] = block;
            }
        }
        7 => {
            // Shift the indentation of a line.
            let k = d.below(n);
            lines[k] =
                if d.chance(0.5) { format!("  {}", lines[k]) } else { lines[k].trim_start().to_string() };
        }
        8 => {
            // Truncate the text.
            let k = d.below(n);
            lines.truncate(k);
        }
        9 => {
            // Move a block of lines.
            let (a, len) = (d.below(n), 1 + d.below(6));
            let block: Vec<String> = lines.drain(a..(a + len).min(n)).collect();
            let at = d.below(lines.len() + 1);
            for (o, l) in block.into_iter().enumerate() {
                lines.insert(at + o, l);
            }
        }
        _ => {
            // A long value.
            let k = d.below(n);
            let v = "9".repeat(1 + d.below(5000));
            if let Some(i) = lines[k].find(": ") {
                lines[k] = format!("{}{v}", &lines[k][..i + 2]);
            }
        }
    }
    lines.join("\n")
}

#[test]
fn broken_inputs_never_panic() {
    let start = std::time::Instant::now();
    let seeds = seeds_for_mutation();
    let mut d = Draw::new(0xbad);
    let (mut cases, mut loaded, mut rejected) = (0, 0, 0);
    for round in 0..800 {
        let base = &seeds[round % seeds.len()];
        let mut text = base.clone();
        for _ in 0..1 + d.below(3) {
            text = mutate(&mut d, &text);
        }
        cases += 1;
        match catch_unwind(|| Model::from_str_named(&text, "broken.yaml")) {
            Ok(Ok(_)) => {
                loaded += 1;
                // The first mutants that still load go through the whole fuzz pipeline too.
                if loaded <= 25 {
                    if let Err(p) = catch_unwind(|| fuzz_pipeline(text.as_bytes())) {
                        panic!(
                            "case {round}: a mutated model loads, then the pipeline panics: {}\n--- input ---\n{text}",
                            panic_message(&*p)
                        );
                    }
                }
            }
            Ok(Err(e)) => {
                let msg = e.to_string();
                assert!(
                    msg.starts_with("error:"),
                    "case {round}: message does not start with `error:`:\n{msg}\n--- input ---\n{text}"
                );
                for err in &e.0 {
                    assert!(
                        !err.message.is_empty(),
                        "case {round}: empty error message\n--- input ---\n{text}"
                    );
                }
                rejected += 1;
            }
            Err(p) => panic!(
                "case {round}: Model::from_str_named panicked: {}\n--- input ---\n{text}",
                panic_message(&*p)
            ),
        }
    }
    // Raw random bytes, lossily decoded, too.
    for k in 0..300 {
        let len = d.below(400);
        let bytes: Vec<u8> = (0..len).map(|_| d.below(256) as u8).collect();
        let text = String::from_utf8_lossy(&bytes).into_owned();
        cases += 1;
        match catch_unwind(|| Model::from_str_named(&text, "bytes.yaml")) {
            Ok(Ok(_)) => loaded += 1,
            Ok(Err(e)) => {
                assert!(e.to_string().starts_with("error:"), "bytes {k}: {e}");
                rejected += 1;
            }
            Err(p) => panic!("bytes {k}: Model::from_str_named panicked: {}\n{bytes:?}", panic_message(&*p)),
        }
    }
    eprintln!(
        "broken inputs: {cases} cases, {loaded} still loaded, {rejected} rejected, {:.1} s",
        start.elapsed().as_secs_f64()
    );
}

// ---------------------------------------------------------------------------------------------
// Fuzz regressions
// ---------------------------------------------------------------------------------------------

/// What the fuzz target `parse_validate_generate` (fuzz/fuzz_targets/) runs:
/// [`pipeline::check_bytes`]. Panics on a finding, as the fuzz target does.
fn fuzz_pipeline(bytes: &[u8]) {
    if let Err(e) = harness::check_bytes(bytes, "fuzz.yaml") {
        assert!(!e.is_finding(), "{e}");
    }
}

/// The child side of [`fuzz_regressions_replay`]: runs one file when `VDCGEN_FUZZ_REPLAY`
/// names it, and does nothing otherwise.
#[test]
fn fuzz_regression_child() {
    if let Ok(path) = std::env::var("VDCGEN_FUZZ_REPLAY") {
        let bytes = std::fs::read(&path).expect("regression file");
        fuzz_pipeline(&bytes);
    }
}

/// The inputs in `dir` (every file but `*.md`), sorted; an error when the folder cannot be read
/// or holds none, so that a moved or emptied corpus fails the replay instead of passing it.
fn regression_files(dir: &Path) -> Result<Vec<PathBuf>, String> {
    let entries = std::fs::read_dir(dir).map_err(|e| format!("cannot read {}: {e}", dir.display()))?;
    let mut files = Vec::new();
    for entry in entries {
        let path = entry.map_err(|e| format!("cannot read {}: {e}", dir.display()))?.path();
        if path.is_file() && !path.extension().is_some_and(|e| e == "md") {
            files.push(path);
        }
    }
    files.sort();
    if files.is_empty() {
        return Err(format!("{} holds no fuzz regression input", dir.display()));
    }
    Ok(files)
}

#[test]
fn regression_files_refuse_a_missing_or_empty_folder() {
    let scratch = std::env::temp_dir().join(format!("vdcgen-fuzz-regressions-{}", std::process::id()));
    let missing = scratch.join("missing");
    assert!(regression_files(&missing).unwrap_err().starts_with("cannot read"));
    std::fs::create_dir_all(&scratch).expect("a scratch folder");
    std::fs::write(scratch.join("README.md"), "not an input").expect("write");
    assert!(regression_files(&scratch).unwrap_err().ends_with("holds no fuzz regression input"));
    std::fs::write(scratch.join("case.yaml"), "x: 1").expect("write");
    assert_eq!(regression_files(&scratch), Ok(vec![scratch.join("case.yaml")]));
    std::fs::remove_dir_all(&scratch).ok();
}

#[test]
fn fuzz_regressions_replay() {
    if std::env::var_os("VDCGEN_FUZZ_REPLAY").is_some() {
        return;
    }
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz_regressions");
    let files = regression_files(&dir).unwrap_or_else(|e| panic!("{e}"));
    let exe = std::env::current_exe().expect("test binary");
    let mut failed = Vec::new();
    for f in &files {
        let out = std::process::Command::new(&exe)
            .args(["--exact", "fuzz_regression_child", "--nocapture", "--test-threads=1"])
            .env("VDCGEN_FUZZ_REPLAY", f)
            .output()
            .expect("run the test binary");
        if !out.status.success() {
            let stderr = String::from_utf8_lossy(&out.stderr);
            let why: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).take(6).collect();
            failed.push(format!("{} ({}):\n    {}", f.display(), out.status, why.join("\n    ")));
        }
    }
    eprintln!("fuzz regressions: {} replayed, {} failed", files.len(), failed.len());
    assert!(failed.is_empty(), "fuzz regressions that still crash:\n{}", failed.join("\n"));
}
