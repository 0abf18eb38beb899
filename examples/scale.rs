//! How vdcgen scales with the number of structures in series.
//!
//! For n = 1 … `--max` (default 10) the program builds a knuckle-boom chain of n nearly
//! identical revolute structures as model-file text (each a 1.5 m link of 90 … 54 kg turned by
//! its own cylinder in a closed triangle whose home stroke is mid-range; the joint angles
//! alternate so the chain zig-zags forward like a folding knuckle boom: 30°, −60°, +60°, −60°, …,
//! links at ±30° to the horizontal; structure i + 1's base is a fixed frame on link i, the end
//! effector and an 80 kg grapple on the last link), loads and validates it, and measures
//!
//! 1. code generation: the median of 5 [`Config::generate`] calls (see 3. for the rounds), the
//!    code's size and lines, the operation counts and longest dependent chains of
//!    `cylinder_forces` and `evaluate`;
//! 2. compilation: the code is `include!`d by a tiny standalone crate (`libm` only, release
//!    profile) in `$TMP/vdcgen-scale/`, built with `cargo build --release --offline -q` (online
//!    if offline fails), the fastest of 3 builds (the source is rewritten before each). All
//!    these crates share one target directory, and a warm-up crate builds `libm` there once up
//!    front, so each timed build compiles only the generated code and `main` (plus cargo's
//!    start-up and the link, measured as a rebuild of the warm-up crate). Wall time and CPU
//!    time (user + system of cargo and its children, from `/proc`) are both reported: on a
//!    shared machine the CPU time is the steadier of the two;
//! 3. run time: that binary times `cylinder_forces` and `evaluate_into` over 1000 seeded states
//!    inside the coordinate ranges (median of 21 batches of all 1000, after one warm-up batch),
//!    and the generic [`Evaluator`] is timed the same way in this process on the same states
//!    (same SplitMix64 seed and draws as `vdcgen::sampling::states`); the forces of the first
//!    state from both engines are compared as a check. Builds, generation and run times are
//!    measured in 3 rounds over all n, and each row keeps its fastest round (on a shared
//!    machine a burst of load from elsewhere then spoils a round, not a row);
//!
//! then prints a Markdown table and, for every column, a least-squares line against n (the
//! slope is the cost per added structure, R² how straight it is) and the exponent k of a fit
//! `y ∝ nᵏ` over the upper half of n, where a constant part weighs least (1 for linear growth,
//! 2 for quadratic).
//!
//! ```sh
//! cargo run --release --example scale               # n = 1 … 10
//! cargo run --release --example scale -- --max 4    # a quick run
//! cargo run --release --example scale -- --keep     # keep $TMP/vdcgen-scale/ (crates, sources)
//! ```
//!
//! The builds take most of the time (the whole run is about 40 s for n = 1 … 10 on two
//! cores); progress goes to stderr, the tables to stdout. Results of one run are in
//! `docs/scale.md`.

use std::f64::consts::PI;
use std::fmt::Write as _;
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use std::time::Instant;
use vdcgen::codegen::emit::Config;
use vdcgen::codegen::eval::Evaluator;
use vdcgen::codegen::model::Model;
use vdcgen::sampling::{self, Spread};

/// Degrees to radians.
const DEG: f64 = PI / 180.0;
/// Link length, joint to joint, m.
const LINK: f64 = 1.5;
/// Cylinder pivot to link joint, m (every triangle is the same).
const PIVOT_TO_JOINT: f64 = 0.75;
/// Link joint to rod eye, m.
const JOINT_TO_TIP: f64 = 0.45;
/// Cylinder pin to pin at zero stroke, m.
const DEAD_LENGTH: f64 = 0.66;
/// Cylinder stroke, m.
const STROKE: f64 = 0.45;
/// Angle of the rod eye from the link axis, rad (below the link on the downward-folding
/// structures, above it on the upward-folding ones).
const EYE_ANGLE: f64 = 20.0 * DEG;
/// States per timed batch.
const STATES: usize = 1000;
/// Timed batches; the median is reported.
const BATCHES: usize = 21;
/// Generator calls timed per model; the median is reported.
const GENERATIONS: usize = 5;
/// Build and timing rounds over all n; each row keeps its fastest round.
const ROUNDS: usize = 3;
/// Seed of the states (the one `vdcgen bench` uses).
const SEED: u64 = 0x5eed;

/// Appends one formatted line to a `String` (writing to a `String` cannot fail).
macro_rules! line {
    ($s:expr, $($arg:tt)*) => {
        writeln!($s, $($arg)*).expect("writing to a String")
    };
}

/// One structure's triangle, laid out in its parent's axes (the world for the first one, the
/// previous link's axes otherwise; a link's axes have x along the link from its joint).
struct Segment {
    /// Home encoder angle θ, whole degrees (the link's angle to its parent's x axis).
    home_deg: i32,
    /// Rod eye angle from the link axis, rad (the joint frame Bi1's x axis, towards the eye).
    eye: f64,
    /// Direction of the pivot frame Bci's x axis (pivot → joint) in the parent axes, rad.
    beta: f64,
    /// The pivot, in the parent axes.
    pivot: [f64; 2],
}

impl Segment {
    /// Joint angle offset: `q = θ + eye − beta`.
    fn offset(&self) -> f64 {
        self.eye - self.beta
    }
}

/// Rotates a planar vector by `a`.
fn rot(a: f64, v: [f64; 2]) -> [f64; 2] {
    let (s, c) = a.sin_cos();
    [c * v[0] - s * v[1], s * v[0] + c * v[1]]
}

/// A planar inertia `diag(a, b)` (plus `izz`) given in axes A, seen from axes B turned by `phi`
/// from A: `Rᵀ I R` with `R = Rz(phi)`. Returns `[ixx, ixy, iyy]`.
fn turned_inertia(a: f64, b: f64, phi: f64) -> [f64; 3] {
    let (s, c) = phi.sin_cos();
    [c * c * a + s * s * b, c * s * (b - a), s * s * a + c * c * b]
}

/// The n triangles: home strokes exactly mid-range, joint angles alternating so the chain folds.
fn segments(n: usize) -> Vec<Segment> {
    // Law of cosines at mid stroke: d² = L² + Lt² + 2 L Lt cos q.
    let d = DEAD_LENGTH + STROKE / 2.0;
    let lt = JOINT_TO_TIP;
    let q_mid = ((d * d - PIVOT_TO_JOINT.powi(2) - lt * lt) / (2.0 * PIVOT_TO_JOINT * lt)).acos();
    (1..=n)
        .map(|i| {
            // The boom rises 30° from the column; then the links fold down 60°, up 60°, … (links at
            // ±30° to the horizontal, joints between 1.2 and 1.95 m high).
            let home_deg = if i == 1 {
                30
            } else if i % 2 == 0 {
                -60
            } else {
                60
            };
            // Downward-folding links (and the boom) have the eye under the link and the triangle on
            // the negative assembly branch; upward-folding ones are their mirror image.
            let side = if i == 1 || i % 2 == 0 { -1.0 } else { 1.0 };
            let eye = side * EYE_ANGLE;
            let beta = f64::from(home_deg) * DEG + eye - side * q_mid;
            let joint = if i == 1 { [0.0, 1.2] } else { [LINK, 0.0] };
            let pivot = [joint[0] - PIVOT_TO_JOINT * beta.cos(), joint[1] - PIVOT_TO_JOINT * beta.sin()];
            Segment { home_deg, eye, beta, pivot }
        })
        .collect()
}

/// The model file of a chain of `n` structures.
fn chain_yaml(n: usize) -> String {
    let seg = segments(n);
    let mut y = String::new();
    line!(y, "# Generated by examples/scale.rs: a knuckle-boom chain of {n} revolute structures.");
    line!(y, "# Every link is {LINK} m long; every triangle has pivot-to-joint {PIVOT_TO_JOINT} m,");
    line!(y, "# joint-to-eye {JOINT_TO_TIP} m and a {STROKE} m stroke that is mid-range at home.");
    line!(y, "name: knuckle-chain-{n}");
    line!(y, "description: >");
    line!(y, "  Scaling test: {n} revolute structures in series, each turned by its own cylinder.");
    line!(y, "gravity: [0, -9.8066, 0]");
    line!(y, "base:");
    line!(y, "  frame: Bc1");
    line!(y, "  translation: [{:?}, {:?}, 0]", seg[0].pivot[0], seg[0].pivot[1]);
    line!(y, "  rotation: {{ z: {:?} }}", seg[0].beta);
    line!(y, "cylinders:");
    for i in 1..=n {
        // Slightly smaller cylinders further out.
        let bore = 0.100 - 0.004 * (i - 1) as f64;
        line!(y, "  - name: cyl{i}");
        line!(y, "    bore: {bore:.3}");
        line!(y, "    rod: {:.3}", 0.6 * bore);
        line!(y, "    stroke: {STROKE}");
        line!(y, "    dead_length: {DEAD_LENGTH}");
        line!(y, "    rod_offset: 0.08");
        line!(y, "    hose_volumes: [2.5e-3, 2.5e-3]");
        line!(y, "    valve_nominal_flow: 60e-3 / 60");
    }
    line!(y, "structures:");
    for (k, s) in seg.iter().enumerate() {
        let i = k + 1;
        line!(y, "  - name: link{i}");
        line!(y, "    revolute:");
        line!(y, "      coordinate: theta{i}");
        line!(y, "      joint_angle: {{ offset: {:?}, sign: 1 }}", s.offset());
        line!(y, "      home: {} * deg", s.home_deg);
        line!(y, "      pivot_to_joint: {PIVOT_TO_JOINT}");
        line!(y, "      joint_to_tip: {JOINT_TO_TIP}");
        line!(y, "      cylinder: cyl{i}");
        line!(y, "      frames: {{ base: Bc{i}, joint: B1{i}, tip: Tc{i}, cylinder: B3{i}, rod: B4{i} }}");
    }
    line!(y, "frames:");
    for k in 1..n {
        // Bc(k+1): the next pivot, a virtual cut of link k, written in Tc(k) (at link k's rod eye,
        // axes turned by the eye angle from link k's axes).
        let (prev, s) = (&seg[k - 1], &seg[k]);
        let eye = rot(prev.eye, [JOINT_TO_TIP, 0.0]);
        let t = rot(-prev.eye, [s.pivot[0] - eye[0], s.pivot[1] - eye[1]]);
        line!(y, "  - name: Bc{}", k + 1);
        line!(y, "    parent: Tc{k}");
        line!(y, "    translation: [{:?}, {:?}, 0]", t[0], t[1]);
        line!(y, "    rotation: {{ z: {:?} }}", s.beta - prev.eye);
    }
    // Tool point at the last link's tip, x along the link.
    let last = &seg[n - 1];
    let tip = rot(-last.eye, [LINK, 0.0]);
    line!(y, "  - name: D{n}");
    line!(y, "    parent: B1{n}");
    line!(y, "    translation: [{:?}, {:?}, 0]", tip[0], tip[1]);
    line!(y, "    rotation: {{ z: {:?} }}", -last.eye);
    line!(y, "bodies:");
    // Column: 0.4 × 1.2 × 0.4 m box centred at (0, 0.6) in W, written in Bc1.
    let (m, [w, h, dz]) = (220.0, [0.4, 1.2, 0.4]);
    let com = rot(-seg[0].beta, [-seg[0].pivot[0], 0.6 - seg[0].pivot[1]]);
    let i = turned_inertia(m / 12.0 * (h * h + dz * dz), m / 12.0 * (w * w + dz * dz), seg[0].beta);
    body(&mut y, "column", "Bc1", m, com, i, m / 12.0 * (w * w + h * h));
    for (k, s) in seg.iter().enumerate() {
        let n_ = k + 1;
        // Link: 1.5 × 0.2 × 0.15 m box centred at mid-link, written in the joint frame B1i.
        let m = 90.0 - 4.0 * k as f64;
        let (l, h, dz) = (LINK, 0.2, 0.15);
        let com = rot(-s.eye, [LINK / 2.0, 0.0]);
        let i = turned_inertia(m / 12.0 * (h * h + dz * dz), m / 12.0 * (l * l + dz * dz), s.eye);
        body(&mut y, &format!("link{n_}"), &format!("B1{n_}"), m, com, i, m / 12.0 * (l * l + h * h));
        line!(y, "  - name: cyl{n_}_barrel");
        line!(y, "    frame: B3{n_}");
        line!(y, "    mass: 16");
        line!(y, "    com: [0.33, 0, 0]");
        line!(y, "    inertia: [[0.04, 0, 0], [0, 0.67333333, 0], [0, 0, 0.67333333]]");
        line!(y, "  - name: cyl{n_}_rod");
        line!(y, "    frame: B4{n_}");
        line!(y, "    mass: 8");
        line!(y, "    com: [0.27, 0, 0]");
        line!(y, "    inertia: [[0.002025, 0, 0], [0, 0.22527917, 0], [0, 0, 0.22527917]]");
    }
    line!(y, "  - name: grapple");
    line!(y, "    frame: D{n}");
    line!(y, "    mass: 80");
    line!(y, "    com: [0, -0.25, 0]");
    line!(y, "    inertia: [[2.7333333, 0, 0], [0, 2.1333333, 0], [0, 0, 2.7333333]]");
    line!(y, "end_effector: D{n}");
    line!(y, "hydraulics:");
    line!(y, "  supply_pressure: 200e5");
    line!(y, "  return_pressure: 5e5");
    line!(y, "  bulk_modulus: 1000e6");
    line!(y, "  valve_nominal_pressure_drop: 70e5");
    line!(y, "  valve_bandwidth: 25");
    line!(y, "  valve_damping: 0.7");
    line!(y, "reference_motion:");
    for i in 1..=n {
        line!(
            y,
            "  - {{ coordinate: theta{i}, amplitude: 10 * deg, frequency: {:.2} }}",
            0.1 + 0.02 * i as f64
        );
    }
    y
}

/// One body line group; `i` is `[ixx, ixy, iyy]`.
fn body(y: &mut String, name: &str, frame: &str, mass: f64, com: [f64; 2], i: [f64; 3], izz: f64) {
    line!(y, "  - name: {name}");
    line!(y, "    frame: {frame}");
    line!(y, "    mass: {mass:?}");
    line!(y, "    com: [{:?}, {:?}, 0]", com[0], com[1]);
    line!(y, "    inertia: [[{:?}, {:?}, 0], [{:?}, {:?}, 0], [0, 0, {izz:?}]]", i[0], i[1], i[1], i[2]);
}

/// The tiny crate's `src/main.rs`: the same states as `vdcgen::sampling::states` (same seed,
/// same draws), both generated functions timed like `vdcgen bench` times its engines.
const MAIN_RS: &str = r#"//! Times the generated code of one model (written by vdcgen's examples/scale.rs).
use std::hint::black_box;
use std::time::Instant;

#[allow(dead_code, unused_imports, clippy::all)]
mod model {
    include!("model.rs");
}

struct Rng(u64);

impl Rng {
    fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next_f64()
    }
}

fn median_ns(states: &[model::State], batches: usize, mut f: impl FnMut(&model::State)) -> f64 {
    let mut per = Vec::with_capacity(batches);
    for b in 0..=batches {
        let start = Instant::now();
        for s in states {
            f(black_box(s));
        }
        if b > 0 {
            per.push(start.elapsed().as_nanos() as f64 / states.len() as f64);
        }
    }
    per.sort_by(f64::total_cmp);
    per[per.len() / 2]
}

fn main() {
    let mut args = std::env::args().skip(1).map(|a| a.parse::<u64>().expect("numeric argument"));
    let (count, batches, seed) = (args.next().unwrap_or(1000), args.next().unwrap_or(21), args.next().unwrap_or(0x5eed));
    let mut rng = Rng(seed);
    let m = 0.05;
    let states: Vec<model::State> = (0..count)
        .map(|_| {
            let mut s = model::State::default();
            for (t, r) in s.theta.iter_mut().zip(model::COORDINATE_RANGES) {
                let (a, b) = (r[0], r[1]);
                *t = rng.range(a + m * (b - a), b - m * (b - a));
            }
            for v in &mut s.theta_dot {
                *v = rng.range(-1.0, 1.0);
            }
            for v in &mut s.theta_ddot {
                *v = rng.range(-2.0, 2.0);
            }
            for v in &mut s.wrench {
                *v = rng.range(-100.0, 100.0);
            }
            s
        })
        .collect();
    let batches = batches as usize;
    let forces = median_ns(&states, batches, |s| {
        black_box(model::cylinder_forces(s).expect("state inside the domain"));
    });
    let mut out = model::Solution::ZERO;
    let evaluate = median_ns(&states, batches, |s| {
        model::evaluate_into(s, &mut out).expect("state inside the domain");
        black_box(&out);
    });
    println!("forces_ns {forces}");
    println!("evaluate_ns {evaluate}");
    let f0 = model::cylinder_forces(&states[0]).expect("state inside the domain");
    println!("forces_state0 {}", f0.iter().map(|f| format!("{f:?}")).collect::<Vec<_>>().join(" "));
}
"#;

/// The warm-up crate's `src/main.rs`.
const WARMUP_RS: &str = "fn main() {\n    println!(\"{}\", libm::sqrt(2.0));\n}\n";

/// The tiny crate's manifest (libm, and vdcgen-runtime for the choice helpers the code calls).
fn manifest(name: &str) -> String {
    let runtime = concat!(env!("CARGO_MANIFEST_DIR"), "/runtime");
    format!(
        "[package]\nname = \"{name}\"\nversion = \"0.0.0\"\nedition = \"2021\"\npublish = false\n\n\
         [dependencies]\nlibm = \"0.2\"\nvdcgen-runtime = {{ path = {runtime:?} }}\n\n\
         # Standalone: not part of any enclosing workspace.\n[workspace]\n\n\
         [profile.release]\ndebug = false\n"
    )
}

/// CPU time (user + system) of this process's waited-for children so far, s: cargo, and
/// through it rustc and the linker (Linux `/proc`; `None` elsewhere).
fn children_cpu_s(clock_ticks: f64) -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the command name in parentheses: state is field 3, cutime 16, cstime 17.
    let fields: Vec<&str> = stat.rsplit_once(')')?.1.split_whitespace().collect();
    let tick = |i: usize| fields.get(i)?.parse::<f64>().ok();
    Some((tick(13)? + tick(14)?) / clock_ticks)
}

/// Clock ticks per second of `/proc` times (`getconf CLK_TCK`, 100 if it cannot be asked).
fn clock_ticks() -> f64 {
    Command::new("getconf")
        .arg("CLK_TCK")
        .output()
        .ok()
        .and_then(|o| String::from_utf8_lossy(&o.stdout).trim().parse().ok())
        .unwrap_or(100.0)
}

/// Wall and CPU time of one build, s.
#[derive(Clone, Copy)]
struct BuildTime {
    wall: f64,
    cpu: f64,
}

/// Builds the crate in `dir` (release, into the shared `target`), offline first; returns the
/// wall time and the CPU time (NaN without `/proc`) of the successful build.
fn cargo_build(dir: &Path, target: &Path) -> Result<BuildTime, String> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut last = String::new();
    for offline in [true, false] {
        let mut cmd = Command::new(&cargo);
        cmd.args(["build", "--release", "-q"]).current_dir(dir).env("CARGO_TARGET_DIR", target);
        if offline {
            cmd.arg("--offline");
        }
        let ticks = clock_ticks();
        let cpu_before = children_cpu_s(ticks);
        let start = Instant::now();
        let out = cmd.output().map_err(|e| format!("cannot run cargo: {e}"))?;
        let wall = start.elapsed().as_secs_f64();
        let cpu = match (cpu_before, children_cpu_s(ticks)) {
            (Some(a), Some(b)) => b - a,
            _ => f64::NAN,
        };
        if out.status.success() {
            return Ok(BuildTime { wall, cpu });
        }
        last = String::from_utf8_lossy(&out.stderr).into_owned();
        if offline {
            eprintln!("  offline build failed, retrying online:\n{last}");
        }
    }
    Err(format!("cargo build failed in {}:\n{last}", dir.display()))
}

/// Writes a tiny crate `name` with `main_rs` (and `model_rs` beside it when given).
fn write_crate(dir: &Path, name: &str, main_rs: &str, model_rs: Option<&str>) -> std::io::Result<()> {
    std::fs::create_dir_all(dir.join("src"))?;
    std::fs::write(dir.join("Cargo.toml"), manifest(name))?;
    std::fs::write(dir.join("src/main.rs"), main_rs)?;
    if let Some(code) = model_rs {
        std::fs::write(dir.join("src/model.rs"), code)?;
    }
    Ok(())
}

/// What the generated binary reported.
struct Timed {
    forces_ns: f64,
    evaluate_ns: f64,
    forces_state0: Vec<f64>,
}

fn run_binary(path: &Path) -> Result<Timed, String> {
    let out = Command::new(path)
        .args([STATES.to_string(), BATCHES.to_string(), SEED.to_string()])
        .output()
        .map_err(|e| format!("cannot run {}: {e}", path.display()))?;
    if !out.status.success() {
        return Err(format!("{} failed: {}", path.display(), String::from_utf8_lossy(&out.stderr)));
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let field = |key: &str| -> Result<Vec<f64>, String> {
        let line = text
            .lines()
            .find_map(|l| l.strip_prefix(key).filter(|r| r.starts_with(' ')))
            .ok_or_else(|| format!("no `{key}` in the output:\n{text}"))?;
        line.split_whitespace().map(|v| v.parse().map_err(|e| format!("`{key}`: {v}: {e}"))).collect()
    };
    Ok(Timed {
        forces_ns: field("forces_ns")?[0],
        evaluate_ns: field("evaluate_ns")?[0],
        forces_state0: field("forces_state0")?,
    })
}

/// Median ns per evaluation of the generic evaluator, and the forces of the first state.
fn time_generic(model: &Model) -> Result<(f64, Vec<f64>), String> {
    let states = sampling::states(model, STATES, SEED, Spread::default());
    let mut ev = Evaluator::new(model.clone());
    let mut per = Vec::with_capacity(BATCHES);
    for b in 0..=BATCHES {
        let start = Instant::now();
        for (t, td, tdd, w) in &states {
            ev.evaluate(t, td, tdd, w).map_err(|e| e.to_string())?;
            black_box(ev.actuator_forces());
        }
        if b > 0 {
            per.push(start.elapsed().as_nanos() as f64 / STATES as f64);
        }
    }
    per.sort_by(f64::total_cmp);
    let (t, td, tdd, w) = &states[0];
    ev.evaluate(t, td, tdd, w).map_err(|e| e.to_string())?;
    Ok((per[per.len() / 2], ev.actuator_forces().to_vec()))
}

/// One line of the table.
struct Row {
    n: usize,
    frames: usize,
    generate_ms: f64,
    code_bytes: usize,
    lines: usize,
    forces_ops: usize,
    evaluate_ops: usize,
    forces_path: usize,
    evaluate_path: usize,
    compile_s: f64,
    compile_cpu_s: f64,
    forces_ns: f64,
    evaluate_ns: f64,
    generic_ns: f64,
    check: f64,
}

/// One chain: its model, its row of the table and its built binary.
struct Case {
    model: Model,
    row: Row,
    /// The crate.
    dir: PathBuf,
    /// The generated code.
    code: String,
    /// The built binary.
    binary: PathBuf,
}

/// Loads the chain of `n`, generates its code and writes its crate. The timings are left at
/// infinity for [`build_round`] and [`time_round`].
fn prepare(n: usize, root: &Path, target: &Path) -> Result<Case, String> {
    let yaml = chain_yaml(n);
    let file = format!("knuckle-chain-{n}.yaml");
    let model = Model::from_str_named(&yaml, &file).map_err(|e| format!("{e}\n--- {file} ---\n{yaml}"))?;
    let g = Config::new().generate(&model).map_err(|e| e.to_string())?;
    eprintln!("n = {n}: {} frames, {} bytes of code", model.frames.len(), g.code.len());
    let name = format!("vdcgen-scale-n{n:02}");
    let dir = root.join(&name);
    std::fs::write(root.join(&file), &yaml).map_err(|e| e.to_string())?;
    write_crate(&dir, &name, MAIN_RS, Some(&g.code)).map_err(|e| e.to_string())?;
    let row = Row {
        n,
        frames: model.frames.len(),
        generate_ms: f64::INFINITY,
        code_bytes: g.code.len(),
        lines: g.code.lines().count(),
        forces_ops: g.forces_ops.total(),
        evaluate_ops: g.evaluate_ops.total(),
        forces_path: g.forces_ops.critical_path,
        evaluate_path: g.evaluate_ops.critical_path,
        compile_s: f64::INFINITY,
        compile_cpu_s: f64::INFINITY,
        forces_ns: f64::INFINITY,
        evaluate_ns: f64::INFINITY,
        generic_ns: f64::INFINITY,
        check: 0.0,
    };
    Ok(Case { model, row, dir, code: g.code, binary: target.join("release").join(&name) })
}

/// One build of a case's crate (rewriting the source first makes cargo rebuild it); the row
/// keeps the fastest build.
fn build_round(case: &mut Case, target: &Path) -> Result<(), String> {
    std::fs::write(case.dir.join("src/model.rs"), &case.code).map_err(|e| e.to_string())?;
    let t = cargo_build(&case.dir, target)?;
    eprintln!("  n = {}: built in {:.2} s ({:.2} s CPU)", case.row.n, t.wall, t.cpu);
    case.row.compile_s = case.row.compile_s.min(t.wall);
    case.row.compile_cpu_s = case.row.compile_cpu_s.min(t.cpu);
    Ok(())
}

/// One round of timings of a case: generation (median of [`GENERATIONS`] calls), the generated
/// binary and the generic evaluator (medians of [`BATCHES`] batches); each row keeps the fastest
/// round, and the engines' forces at the first state are checked against each other.
fn time_round(case: &mut Case) -> Result<(), String> {
    let (model, r) = (&case.model, &mut case.row);
    let config = Config::new();
    let mut times = Vec::with_capacity(GENERATIONS);
    for _ in 0..GENERATIONS {
        let start = Instant::now();
        let g = config.generate(model).map_err(|e| e.to_string())?;
        times.push(start.elapsed().as_secs_f64() * 1e3);
        black_box(g);
    }
    times.sort_by(f64::total_cmp);
    let generate_ms = times[times.len() / 2];
    let timed = run_binary(&case.binary)?;
    let (generic_ns, generic_f0) = time_generic(model)?;
    // Largest force difference between the engines at the first state, relative to the largest force.
    let scale = generic_f0.iter().fold(0.0f64, |m, f| m.max(f.abs()));
    let check =
        generic_f0.iter().zip(&timed.forces_state0).fold(0.0f64, |m, (a, b)| m.max((a - b).abs())) / scale;
    if timed.forces_state0.len() != generic_f0.len() || check.is_nan() || check > 1e-9 {
        return Err(format!(
            "n = {}: the engines disagree: generic {generic_f0:?}, generated {:?}",
            r.n, timed.forces_state0
        ));
    }
    eprintln!(
        "  n = {}: generation {generate_ms:.1} ms; generated {:.1} / {:.1} ns, generic {generic_ns:.1} ns \
         (forces agree to {check:.1e})",
        r.n, timed.forces_ns, timed.evaluate_ns
    );
    r.generate_ms = r.generate_ms.min(generate_ms);
    r.forces_ns = r.forces_ns.min(timed.forces_ns);
    r.evaluate_ns = r.evaluate_ns.min(timed.evaluate_ns);
    r.generic_ns = r.generic_ns.min(generic_ns);
    r.check = r.check.max(check);
    Ok(())
}

/// Least-squares line `y = a + b n`: `(b, R²)`, and the exponent `k` of `y ∝ nᵏ` (a line
/// through the logarithms of the upper half of the points).
fn fit(xs: &[f64], ys: &[f64]) -> (f64, f64, f64) {
    let line = |xs: &[f64], ys: &[f64]| {
        let k = xs.len() as f64;
        let (mx, my) = (xs.iter().sum::<f64>() / k, ys.iter().sum::<f64>() / k);
        let sxy: f64 = xs.iter().zip(ys).map(|(x, y)| (x - mx) * (y - my)).sum();
        let sxx: f64 = xs.iter().map(|x| (x - mx).powi(2)).sum();
        let b = sxy / sxx;
        let a = my - b * mx;
        let ss_res: f64 = xs.iter().zip(ys).map(|(x, y)| (y - a - b * x).powi(2)).sum();
        let ss_tot: f64 = ys.iter().map(|y| (y - my).powi(2)).sum();
        (b, 1.0 - ss_res / ss_tot)
    };
    let (b, r2) = line(xs, ys);
    // The exponent from the upper half of n only, where a constant part matters least.
    let half = xs.len() / 2;
    let lx: Vec<f64> = xs[half..].iter().map(|x| x.ln()).collect();
    let ly: Vec<f64> = ys[half..].iter().map(|y| y.max(f64::MIN_POSITIVE).ln()).collect();
    (b, r2, line(&lx, &ly).0)
}

fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|m| m.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let cores = std::thread::available_parallelism().map_or(0, |c| c.get());
    let rustc = Command::new(std::env::var_os("RUSTC").unwrap_or_else(|| "rustc".into()))
        .arg("-V")
        .output()
        .ok()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_else(|| "rustc ?".into());
    let load = std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|l| l.split_whitespace().next().map(|v| format!(", load average {v} at start")))
        .unwrap_or_default();
    format!(
        "{cpu}, {cores} cores available{load}, {rustc}, {} {}",
        std::env::consts::OS,
        std::env::consts::ARCH
    )
}

fn main() -> ExitCode {
    let mut max = 10;
    let mut keep = false;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--max" => match args.next().and_then(|v| v.parse::<usize>().ok()).filter(|&v| v >= 1) {
                Some(v) => max = v,
                None => {
                    eprintln!("--max needs a number of structures ≥ 1");
                    return ExitCode::from(2);
                }
            },
            "--keep" => keep = true,
            "-h" | "--help" => {
                println!("usage: cargo run --release --example scale [-- --max N] [--keep]");
                return ExitCode::SUCCESS;
            }
            other => {
                eprintln!("unknown argument `{other}` (try --help)");
                return ExitCode::from(2);
            }
        }
    }
    match run(max, keep) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run(max: usize, keep: bool) -> Result<(), String> {
    let root: PathBuf = std::env::temp_dir().join("vdcgen-scale");
    if root.exists() {
        std::fs::remove_dir_all(&root).map_err(|e| format!("cannot clear {}: {e}", root.display()))?;
    }
    let target = root.join("target");
    let started = Instant::now();
    let machine = machine();
    eprintln!("machine: {machine}");
    eprintln!("warm-up: building libm into {} …", target.display());
    let warmup = root.join("warmup");
    write_crate(&warmup, "vdcgen-scale-warmup", WARMUP_RS, None).map_err(|e| e.to_string())?;
    let warmup_s = cargo_build(&warmup, &target)?.wall;
    eprintln!("  libm + warm-up crate: {warmup_s:.2} s (not counted below)");

    let mut cases = Vec::with_capacity(max);
    for n in 1..=max {
        cases.push(prepare(n, &root, &target)?);
    }
    // Builds and timings in rounds over all n, so that a burst of load from elsewhere spoils one round of
    // a few rows rather than the only measurement of one row.
    let main_rs = warmup.join("src/main.rs");
    let (mut baseline_s, mut baseline_cpu_s) = (f64::INFINITY, f64::INFINITY);
    for round in 1..=ROUNDS {
        eprintln!("build round {round} of {ROUNDS}:");
        // The warm-up crate again: what cargo, rustc and the linker cost without generated code.
        std::fs::write(&main_rs, WARMUP_RS).map_err(|e| e.to_string())?;
        let t = cargo_build(&warmup, &target)?;
        baseline_s = baseline_s.min(t.wall);
        baseline_cpu_s = baseline_cpu_s.min(t.cpu);
        for case in &mut cases {
            build_round(case, &target)?;
        }
    }
    eprintln!("  rebuild of the trivial crate: {baseline_s:.2} s ({baseline_cpu_s:.2} s CPU)");
    for round in 1..=ROUNDS {
        eprintln!("timing round {round} of {ROUNDS}:");
        for case in &mut cases {
            time_round(case)?;
        }
    }
    let rows: Vec<Row> = cases.into_iter().map(|c| c.row).collect();

    println!("machine: {machine}");
    println!(
        "libm and a trivial crate built once up front in {warmup_s:.2} s and shared (not in `compile s`; a \
         rebuild of that trivial crate alone takes {baseline_s:.2} s, {baseline_cpu_s:.2} s CPU); {STATES} states, median of {BATCHES} \
         batches; generation median of {GENERATIONS} calls; builds and timings fastest of {ROUNDS} rounds; \
         whole run {:.0} s.\n",
        started.elapsed().as_secs_f64()
    );
    println!(
        "| n | frames | generation ms | code KB | lines | forces ops | evaluate ops | critical path (forces / evaluate) \
         | compile s (CPU s) | generated forces ns | generated evaluate ns | generic ns | speed-up |"
    );
    println!("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for r in &rows {
        println!(
            "| {} | {} | {:.1} | {:.1} | {} | {} | {} | {} / {} | {:.2} ({:.2}) | {:.1} | {:.1} | {:.1} | {:.1}× |",
            r.n,
            r.frames,
            r.generate_ms,
            r.code_bytes as f64 / 1024.0,
            r.lines,
            r.forces_ops,
            r.evaluate_ops,
            r.forces_path,
            r.evaluate_path,
            r.compile_s,
            r.compile_cpu_s,
            r.forces_ns,
            r.evaluate_ns,
            r.generic_ns,
            r.generic_ns / r.evaluate_ns
        );
    }
    let worst = rows.iter().fold(0.0f64, |m, r| m.max(r.check));
    println!("\nForces of the first state, generated vs generic: largest difference {worst:.1e} of the largest force.");

    if rows.len() >= 3 {
        let xs: Vec<f64> = rows.iter().map(|r| r.n as f64).collect();
        type Column = (&'static str, fn(&Row) -> f64);
        let columns: [Column; 14] = [
            ("frames", |r| r.frames as f64),
            ("generation ms", |r| r.generate_ms),
            ("code KB", |r| r.code_bytes as f64 / 1024.0),
            ("lines", |r| r.lines as f64),
            ("forces ops", |r| r.forces_ops as f64),
            ("evaluate ops", |r| r.evaluate_ops as f64),
            ("critical path, forces", |r| r.forces_path as f64),
            ("critical path, evaluate", |r| r.evaluate_path as f64),
            ("compile s", |r| r.compile_s),
            ("compile CPU s", |r| r.compile_cpu_s),
            ("generated forces ns", |r| r.forces_ns),
            ("generated evaluate ns", |r| r.evaluate_ns),
            ("generic ns", |r| r.generic_ns),
            ("speed-up", |r| r.generic_ns / r.evaluate_ns),
        ];
        println!(
            "\nGrowth with n (least-squares line y = a + b·n over all n; exponent k of y ∝ nᵏ over n = {} … {}, \
             1 = linear, 2 = quadratic):\n",
            rows[rows.len() / 2].n,
            rows.len()
        );
        println!("| column | per structure (b) | R² of the line | k | n = {} / n = 1 |", rows.len());
        println!("|---|---:|---:|---:|---:|");
        for (name, get) in columns {
            let ys: Vec<f64> = rows.iter().map(get).collect();
            let (b, r2, k) = fit(&xs, &ys);
            println!("| {name} | {b:.4} | {r2:.4} | {k:.2} | {:.1} |", ys[ys.len() - 1] / ys[0]);
        }
    }
    if keep {
        eprintln!("kept {}", root.display());
    } else if let Err(e) = std::fs::remove_dir_all(&root) {
        eprintln!("cannot remove {}: {e}", root.display());
    }
    Ok(())
}
