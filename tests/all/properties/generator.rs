//! The random inputs: [`Draw`] (the numbers of one case) and the random valid model of 1–4
//! structures, as YAML, with what it promises ([`Spec`]).

use super::*;

/// The draws the model generator and the mutator need, all made from [`Draw::unit`]: first the
/// numbers proptest chose for the case (so that proptest can shrink a failing case: a choice
/// shrunk towards 0 draws the smallest count, the first item, the low end of a range), then,
/// past them, a seeded stream.
pub(super) struct Draw {
    pub(super) chosen: Vec<u64>,
    pub(super) at: usize,
    pub(super) rest: Rng,
}

impl Draw {
    /// A seeded generator with no chosen numbers (the deterministic tests).
    pub(super) fn new(seed: u64) -> Self {
        Self::replay(Vec::new(), seed)
    }
    /// The numbers proptest chose, then the stream of `seed`.
    pub(super) fn replay(chosen: Vec<u64>, seed: u64) -> Self {
        // Spread nearby seeds apart (SplitMix64 seeds 0, 1, 2 … start close).
        let rest = Rng::new(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ 0x5851_f42d_4c95_7f2d);
        Draw { chosen, at: 0, rest }
    }
    /// Uniform in [0, 1): the next chosen number's top 53 bits, or the stream's next.
    pub(super) fn unit(&mut self) -> f64 {
        match self.chosen.get(self.at) {
            Some(&x) => {
                self.at += 1;
                (x >> 11) as f64 / (1u64 << 53) as f64
            }
            None => self.rest.next_f64(),
        }
    }
    pub(super) fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.unit()
    }
    /// A seed for a generator of its own (`sampling::states`).
    pub(super) fn seed(&mut self) -> u64 {
        (self.unit() * (1u64 << 53) as f64) as u64
    }
    pub(super) fn log_range(&mut self, a: f64, b: f64) -> f64 {
        self.range(a.ln(), b.ln()).exp()
    }
    pub(super) fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }
    pub(super) fn below(&mut self, n: usize) -> usize {
        ((self.unit() * n as f64) as usize).min(n.saturating_sub(1))
    }
    pub(super) fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
    pub(super) fn sign(&mut self) -> f64 {
        if self.chance(0.5) {
            1.0
        } else {
            -1.0
        }
    }
    /// A uniformly random rotation (Shoemake's quaternion method), rows.
    pub(super) fn rotation(&mut self) -> [[f64; 3]; 3] {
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
    pub(super) fn shuffle<T>(&mut self, v: &mut [T]) {
        for i in (1..v.len()).rev() {
            let j = self.below(i + 1);
            v.swap(i, j);
        }
    }
}

/// Shortest round-trip decimal of `v` (what `{:?}` prints), always with a digit before `e`.
pub(super) fn lit(v: f64) -> String {
    format!("{v:?}")
}

/// A YAML double-quoted string.
pub(super) fn quoted(s: &str) -> String {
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
pub(super) enum Kind {
    Frame,
    Cylinder,
    Coordinate,
    Body,
    Model,
}

/// Identifier-like names that collide with the generated code's own identifiers: parameters
/// (`state`, `out`), inputs (`wrench_x`, `theta1_dot`), temporaries (`t7`), labels (`q_b11`),
/// fallback names (`frame3`), module constants (`HOME`), or each other after case folding.
pub(super) const HOSTILE_IDENTS: &[&str] = &[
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
pub(super) const HOSTILE_TEXT: &[&str] = &[
    "a-b", "x\"y", "*/", "/*", "// x", "a\nb", "é", "ü1", "fn", "self", "Self", "r#type", "type", "", " ",
    "_", "__", "1abc", "x{y}", "a;b", "'", "\\", "\u{2028}",
];

/// How names are chosen: plain identifiers, or sometimes a hostile one.
pub(super) struct Names {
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
pub(super) struct Writer<'a> {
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
pub(super) fn body(w: &mut Writer, names: &mut Names, frame: &str, k: usize) -> String {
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
pub(super) struct Spec {
    pub(super) yaml: String,
    pub(super) structures: usize,
    pub(super) prismatic: usize,
    pub(super) cylinders: usize,
    /// Bodies whose inertial parameters are runtime inputs.
    pub(super) runtime: usize,
}

/// The triangle of one revolute segment: lengths, stroke, dead length, home joint angle.
pub(super) struct Triangle {
    pub(super) l: f64,
    pub(super) lt: f64,
    pub(super) stroke: f64,
    pub(super) dead_length: f64,
    pub(super) home_q: f64,
}

/// Picks `L`, `Lt`, the home joint angle `q` (either assembly branch), then a stroke and a home
/// fraction `u ∈ (0.3, 0.7)`, and sets the dead length so that the home length
/// `d = √(L² + Lt² + 2 L Lt cos q)` sits at `dead_length + u·stroke`; the stroke is kept small
/// enough that both end stops stay at `|q| ∈ [0.35, π − 0.35]`, so `|sin q_tip| = L |sin q| / d`
/// stays well away from 0 over the whole range.
pub(super) fn triangle(d: &mut Draw) -> Triangle {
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
/// The random model of a seed (the deterministic tests and the mutator's starting texts).
pub(super) fn seeded_model(seed: u64, hostile: f64) -> Spec {
    random_model(&mut Draw::new(seed), hostile)
}

pub(super) fn random_model(d: &mut Draw, hostile: f64) -> Spec {
    let mut names = Names { hostile, used: Vec::new() };
    let n = 1 + d.below(4);
    let mut w = Writer { d, constants: Vec::new(), bodies: Vec::new() };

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
    let mname = names.name(w.d, Kind::Model, format!("random-{n}"));
    let mut yaml = format!("# random model of the property tests\nname: {}\n", quoted(&mname));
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
    // Every draw of a model is one proptest chose (so that shrinking reaches all of it), and
    // the chosen numbers are what the model is made of.
    let mut most = 0;
    for seed in 0..40 {
        let mut source = Draw::new(seed);
        let chosen: Vec<u64> = (0..CHOICES).map(|_| source.seed() << 11).collect();
        let mut d = Draw::replay(chosen.clone(), 1);
        let spec = random_model(&mut d, 0.12);
        most = most.max(d.at);
        assert_eq!(
            spec.yaml,
            random_model(&mut Draw::replay(chosen, 2), 0.12).yaml,
            "the stream was reached"
        );
    }
    assert!(most < CHOICES, "a model used {most} of {CHOICES} chosen numbers");
    let a = seeded_model(3, 0.0).yaml;
    assert_eq!(a, seeded_model(3, 0.0).yaml, "the generator is deterministic");
    // `VDCGEN_DUMP_MODELS=dir` writes a few random models there (seeds for the fuzzer's corpus).
    if let Some(dir) = std::env::var_os("VDCGEN_DUMP_MODELS") {
        for seed in [5, 17, 42, 77, 123, 199] {
            let path = Path::new(&dir).join(format!("random_{seed}.yaml"));
            std::fs::write(&path, seeded_model(seed, 0.0).yaml).expect("write a random model");
        }
    }
}
