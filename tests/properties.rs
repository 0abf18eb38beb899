//! Property tests over seeded random inputs (no dependency: the generator is
//! [`vdcgen::sampling::Rng`], SplitMix64, so every run sees the same cases).
//!
//! - **Random valid models** (`random_valid_models_0..3`, 200 seeds): 1–4 structures in series,
//!   each base a fixed frame (or a chain of two) on the previous link with random offsets and
//!   rotations (about z, x or y, or a general matrix), triangles that close with the home stroke
//!   at 30–70 % of the stroke and |sin q_tip| > 0.1 over the whole stroke, optional prismatic
//!   segments, random masses, centres of mass and SPD inertias `R·diag·Rᵀ` whose principal
//!   moments satisfy the triangle inequality, optional runtime parameters, numbers written as
//!   literals, constants or exact expressions, a random end effector. Every model must load,
//!   `Config::generate` must return `Ok` without panicking (libm, and std math for every 8th),
//!   the code must pass [`check_code`] (the root package cannot call `syn::parse_file`: `syn`
//!   is a dependency of `vdcgen-codegen` only, so this is a lexical stand-in: tokens, nesting,
//!   literals, expected items, unique `let` bindings), and the interpreted expression graph
//!   must equal the generic evaluator (1e-12 relative, floor 1) at 20 random states inside
//!   `coordinate_ranges()` shrunk 5 %, with the model's and with perturbed runtime parameters.
//! - **Hostile names** (`hostile_names_are_rejected_or_emitted_safely`, 40 seeds): the same
//!   models with some names replaced by identifiers of the generated code itself (`state`,
//!   `out`, `t7`, `len_c1`, `wrench_x`, …) or by non-identifiers; each either fails to load with
//!   an `error:` message or passes every check above.
//! - **Random broken inputs** (`broken_inputs_never_panic`): 800 mutations of valid YAML
//!   (deleted, duplicated, moved and swapped lines, random bytes, huge numbers, NaN spellings,
//!   bad expressions, nesting up to 5 000 levels, truncation) and 300 random byte strings;
//!   `Model::from_str_named` never panics and either loads or reports errors whose `Display`
//!   starts with `error:`; the first mutants that still load go through the fuzz pipeline.
//!   Inputs that overflow the stack (they abort the process, which `catch_unwind` cannot stop)
//!   are replayed in child processes instead, below.
//! - **Fuzz regressions** (`fuzz_regressions_replay`): every file in `tests/fuzz_regressions/`
//!   goes through the fuzz target's pipeline (fuzz/fuzz_targets/parse_validate_generate.rs) in
//!   a child process, so a stack overflow or an abort is reported per file.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use vdcgen::codegen::emit::{Config, Math};
use vdcgen::codegen::eval::Evaluator;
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

/// A lexical check of generated Rust, standing in for `syn::parse_file` (which the root
/// package cannot call: `syn` is a dependency of `vdcgen-codegen` only). It checks that the
/// text tokenizes as Rust (comments, string and char literals, lifetimes, numbers, identifiers,
/// punctuation, nothing else), that `()[]{}` nest, that every float literal is finite, that no
/// comment marker of the emitter is left, that the expected items are there, and that each
/// function binds every `let` name once and never rebinds its parameters (`state`, `out`) and
/// that `mod frame` / `mod cylinder` define each constant once. Returns a description of the
/// first problem.
fn check_code(code: &str, model: &Model) -> Result<(), String> {
    let b = code.as_bytes();
    let mut i = 0;
    let mut stack: Vec<(u8, usize)> = Vec::new();
    let mut idents: Vec<(usize, &str)> = Vec::new();
    let line_of = |at: usize| code[..at].matches('\n').count() + 1;
    while i < b.len() {
        let c = b[i];
        match c {
            b' ' | b'\n' | b'\t' | b'\r' => i += 1,
            b'/' if b.get(i + 1) == Some(&b'/') => {
                let end = code[i..].find('\n').map_or(b.len(), |k| i + k);
                if code[i..end].contains("__vdcgen_comment") {
                    return Err(format!("line {}: comment marker left in a comment", line_of(i)));
                }
                i = end;
            }
            b'/' if b.get(i + 1) == Some(&b'*') => {
                return Err(format!("line {}: block comment in generated code", line_of(i)));
            }
            b'"' => {
                i += 1;
                loop {
                    match b.get(i) {
                        None => return Err("unterminated string literal".into()),
                        Some(b'\\') => i += 2,
                        Some(b'"') => {
                            i += 1;
                            break;
                        }
                        Some(_) => i += 1,
                    }
                }
            }
            b'\'' => {
                // A char literal 'x' / '\n' or a lifetime 'a.
                let rest = &code[i + 1..];
                if let Some(stripped) = rest.strip_prefix('\\') {
                    let close = stripped.find('\'').ok_or("unterminated char literal")?;
                    i += 2 + close + 1;
                } else {
                    let ch = rest.chars().next().ok_or("stray quote at the end")?;
                    if rest[ch.len_utf8()..].starts_with('\'') {
                        i += 1 + ch.len_utf8() + 1;
                    } else {
                        let n = rest
                            .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
                            .unwrap_or(rest.len());
                        if n == 0 {
                            return Err(format!("line {}: stray `'`", line_of(i)));
                        }
                        i += 1 + n;
                    }
                }
            }
            b'0'..=b'9' => {
                let start = i;
                while i < b.len()
                    && (b[i].is_ascii_alphanumeric()
                        || b[i] == b'_'
                        || (b[i] == b'.' && b.get(i + 1).is_some_and(u8::is_ascii_digit))
                        || ((b[i] == b'-' || b[i] == b'+')
                            && matches!(b[i - 1], b'e' | b'E')
                            && !code[start..i].starts_with("0x")))
                {
                    i += 1;
                }
                // `1.` followed by a non-digit (e.g. `1.0` is handled above; `0.` alone is legal).
                if i < b.len()
                    && b[i] == b'.'
                    && !b.get(i + 1).is_some_and(|c| c.is_ascii_alphabetic() || *c == b'.')
                {
                    i += 1;
                }
                let tok = &code[start..i];
                let digits = tok.trim_end_matches("f64").trim_end_matches("usize").trim_end_matches("u64");
                let ok = if let Some(hex) = digits.strip_prefix("0x") {
                    u64::from_str_radix(&hex.replace('_', ""), 16).is_ok()
                } else {
                    digits.replace('_', "").parse::<f64>().is_ok_and(f64::is_finite)
                };
                if !ok {
                    return Err(format!("line {}: bad number literal `{tok}`", line_of(start)));
                }
            }
            c if c.is_ascii_alphabetic() || c == b'_' => {
                let start = i;
                while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                    i += 1;
                }
                // Raw identifiers and raw strings are never emitted.
                if i < b.len() && b[i] == b'#' && &code[start..i] == "r" {
                    return Err(format!("line {}: raw identifier or raw string", line_of(start)));
                }
                idents.push((start, &code[start..i]));
            }
            b'(' | b'[' | b'{' => {
                stack.push((c, i));
                i += 1;
            }
            b')' | b']' | b'}' => {
                let want = match c {
                    b')' => b'(',
                    b']' => b'[',
                    _ => b'{',
                };
                match stack.pop() {
                    Some((open, _)) if open == want => {}
                    Some((open, at)) => {
                        return Err(format!(
                            "line {}: `{}` closes `{}` of line {}",
                            line_of(i),
                            c as char,
                            open as char,
                            line_of(at)
                        ))
                    }
                    None => return Err(format!("line {}: unmatched `{}`", line_of(i), c as char)),
                }
                i += 1;
            }
            c if b"+-*/%=<>!&|^,;:.?#@$~".contains(&c) => i += 1,
            _ => {
                let ch = code[i..].chars().next().unwrap_or('?');
                return Err(format!(
                    "line {}: unexpected character {ch:?} outside comments and strings",
                    line_of(i)
                ));
            }
        }
    }
    if let Some((open, at)) = stack.pop() {
        return Err(format!("line {}: `{}` is never closed", line_of(at), open as char));
    }
    for item in [
        "pub fn cylinder_forces(state: &State) -> Result<[f64; ",
        "pub fn evaluate(state: &State) -> Result<Solution, DomainError>",
        "pub fn evaluate_into(state: &State, out: &mut Solution) -> Result<(), DomainError>",
        "pub struct State",
        "pub struct Solution",
        "pub mod frame",
        "pub mod cylinder",
    ] {
        if !code.contains(item) {
            return Err(format!("missing `{item}`"));
        }
    }
    let counts = [
        ("COORDINATES", model.coordinates.len()),
        ("CYLINDERS", model.cylinders.len()),
        ("FRAMES", model.frames.len()),
    ];
    for (name, n) in counts {
        if !code.contains(&format!("pub const {name}: usize = {n};")) {
            return Err(format!("`{name}` is not {n}"));
        }
    }
    if !code.contains(&format!("pub const MODEL_FINGERPRINT: u64 = {:#018x};", model.fingerprint)) {
        return Err("MODEL_FINGERPRINT differs from the model's".into());
    }
    // Bindings per function: the body of each `fn` item up to the next `fn`.
    let fns: Vec<usize> =
        idents.iter().enumerate().filter(|(_, (_, s))| *s == "fn").map(|(k, _)| k).collect();
    for (n, &k) in fns.iter().enumerate() {
        let end = fns.get(n + 1).copied().unwrap_or(idents.len());
        let fname = idents.get(k + 1).map_or("?", |x| x.1);
        let mut lets: std::collections::HashSet<&str> = std::collections::HashSet::new();
        for w in idents[k..end].windows(2) {
            if w[0].1 == "let" {
                let name = if w[1].1 == "mut" { "" } else { w[1].1 };
                if name.is_empty() {
                    continue;
                }
                if ["state", "out"].contains(&name) {
                    return Err(format!(
                        "line {}: `fn {fname}` rebinds its parameter `{name}`",
                        line_of(w[1].0)
                    ));
                }
                if !lets.insert(name) {
                    return Err(format!(
                        "line {}: `fn {fname}` binds `{name}` twice (a shadowed value is read from the wrong \
                         binding)",
                        line_of(w[1].0)
                    ));
                }
            }
        }
    }
    // Constants of `mod frame` and `mod cylinder`: each defined once.
    for m in ["pub mod frame {", "pub mod cylinder {"] {
        let at = code.find(m).unwrap_or(0) + m.len();
        let end = code[at..].find('}').map_or(code.len(), |k| at + k);
        let mut seen: Vec<&str> = Vec::new();
        for line in code[at..end].lines() {
            if let Some(rest) = line.trim().strip_prefix("pub const ") {
                let name = rest.split(':').next().unwrap_or("");
                if seen.contains(&name) {
                    return Err(format!("`{m}` defines `{name}` twice"));
                }
                seen.push(name);
            }
        }
    }
    Ok(())
}

/// `|a − b| ≤ 1e-12·max(|a|, |b|, 1)`.
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(1.0)
}

/// Interpreted expression graph against the generic evaluator at `states` random states inside
/// the coordinate ranges shrunk 5 %. Returns how many states were compared.
fn interpreter_equals_evaluator(model: &Model, states: usize, seed: u64, ctx: &str) -> usize {
    let t = trace::trace(model);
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

/// Load → generate → check code → interpreter vs evaluator, for one random model.
/// `Err` when the model was rejected (only allowed for hostile names).
/// Seconds spent per phase: load, generate (both maths), code check, interpreter vs evaluator.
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
    let model = match catch_unwind(|| Model::from_str_named(yaml, "random.yaml")) {
        Ok(Ok(m)) => m,
        Ok(Err(e)) => return Err(format!("{e}\n--- YAML ---\n{yaml}")),
        Err(p) => {
            panic!("{ctx}: Model::from_str_named panicked: {}\n--- YAML ---\n{yaml}", panic_message(&*p))
        }
    };
    assert_eq!(model.structures.len(), spec.structures, "{ctx}: structures\n{yaml}");
    assert_eq!(model.cylinders.len(), spec.cylinders, "{ctx}: cylinders\n{yaml}");
    assert_eq!(model.coordinates.len(), spec.structures + spec.prismatic, "{ctx}: coordinates\n{yaml}");
    assert_eq!(model.runtime_bodies.len(), spec.runtime, "{ctx}: runtime bodies\n{yaml}");
    lap(0);
    let generated = match catch_unwind(AssertUnwindSafe(|| Config::new().generate(&model))) {
        Ok(Ok(g)) => g,
        Ok(Err(e)) => panic!("{ctx}: generate failed on a valid model: {e}\n--- YAML ---\n{yaml}"),
        Err(p) => panic!("{ctx}: generate panicked: {}\n--- YAML ---\n{yaml}", panic_message(&*p)),
    };
    lap(1);
    if let Err(e) = check_code(&generated.code, &model) {
        panic!("{ctx}: generated code fails the check: {e}\n--- YAML ---\n{yaml}");
    }
    lap(2);
    if seed % 8 == 0 {
        match catch_unwind(AssertUnwindSafe(|| Config::new().math(Math::Std).generate(&model))) {
            Ok(Ok(g)) => {
                if let Err(e) = check_code(&g.code, &model) {
                    panic!("{ctx}: generated code (std math) fails the check: {e}\n--- YAML ---\n{yaml}");
                }
            }
            Ok(Err(e)) => {
                panic!("{ctx}: generate (std math) failed on a valid model: {e}\n--- YAML ---\n{yaml}")
            }
            Err(p) => {
                panic!("{ctx}: generate (std math) panicked: {}\n--- YAML ---\n{yaml}", panic_message(&*p))
            }
        }
    }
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
         {states} states compared, {:.1} s (load {:.1}, generate {:.1}, check {:.1}, compare {:.1})",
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

/// The stand-in for `syn::parse_file` rejects what it is meant to reject.
#[test]
fn code_check_catches_broken_code() {
    let spec = random_model(11, 0.0);
    let model = Model::from_str_named(&spec.yaml, "random.yaml").expect("a valid random model");
    let code = Config::new().generate(&model).expect("generate").code;
    check_code(&code, &model).expect("the real code passes");
    let at = code.find("pub fn evaluate_into").expect("evaluate_into");
    let body = at + code[at..].find("let ").expect("a let");
    let name_end = body + 4 + code[body + 4..].find(' ').expect("a name");
    let first_let = code[body..name_end].to_string();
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

/// The pipeline of the fuzz target `parse_validate_generate` (fuzz/fuzz_targets/): parse,
/// validate, generate, trace and interpret at home, and compare with the generic evaluator
/// where it accepts home. Must not panic on any input.
fn fuzz_pipeline(bytes: &[u8]) {
    let text = String::from_utf8_lossy(bytes);
    let Ok(model) = Model::from_str_named(&text, "fuzz.yaml") else {
        return;
    };
    if Config::new().generate(&model).is_err() {
        return;
    }
    let t = trace::trace(&model);
    let home = model.home();
    let zeros = vec![0.0; home.len()];
    let wrench = [0.0; 6];
    let mut values = Vec::new();
    t.graph.eval_into(
        &t.inputs.flatten(&home, &zeros, &zeros, &wrench, &model.default_parameters()),
        &mut values,
    );
    let mut ev = Evaluator::new(model);
    if ev.evaluate(&home, &zeros, &zeros, &wrench).is_ok() {
        for (c, s) in ev.actuator_forces().iter().zip(&t.ws.actuator) {
            let v = values[s.0 as usize];
            assert!(
                *c == v || close(*c, v) || (c.is_nan() && v.is_nan()),
                "generic evaluator {c} vs interpreted graph {v}"
            );
        }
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

#[test]
fn fuzz_regressions_replay() {
    if std::env::var_os("VDCGEN_FUZZ_REPLAY").is_some() {
        return;
    }
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz_regressions");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map(|d| d.filter_map(Result::ok).map(|e| e.path()).collect())
        .unwrap_or_default();
    files.retain(|p| p.is_file() && !matches!(p.extension(), Some(e) if e == "md"));
    files.sort();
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
