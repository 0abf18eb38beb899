//! The independent world-frame formulation.
//!
//! * **Configuration.** Every frame's world pose is composed from the model's frame chain
//!   (`p_child = p_parent + R_parent t`, `R_child = R_parent R_local`, a revolute frame's
//!   `R_local = R0·Rz(q)` with its constant rotation `R0`: the identity in a triangle, the mount
//!   rotation of a drive). A drive's joint variable is `q = offset + sign·θ` of its own
//!   coordinate, a prismatic stage's the stroke coordinate itself. Each triangle's loop is
//!   closed *numerically*: Gauss–Newton on the mismatch between the two paths from the triangle
//!   base to the rod tip (link path `base → joint → tip`, cylinder path
//!   `base → cylinder → rod → [x0 − lc0, 0, 0]`), unknowns the cylinder angle and the stroke. No
//!   law of cosines, no closed-form angle. The rod-to-tip angle comes from the rotation closure
//!   `Rz(q_tip) = R_rodᵀ R_tip`.
//! * **Four-bar.** Where a triangle turns a rocker ([`RevoluteSegment::four_bar`]), the
//!   coordinate gives the output joint's angle `q_output = offset + sign·θ` instead, and the
//!   second loop is closed first, as numerically: Gauss–Newton on the mismatch between the two
//!   paths from the triangle base to the output pin (`base → rocker → coupler → [lc, 0, 0]` and
//!   `base → output → [cx, cy, 0]`), unknowns the rocker angle and the coupler angle, started
//!   from a scan over the rocker angle on the model's branch. No circle intersection, nothing of
//!   `model::four_bar`. The triangle then closes on that rocker angle as above.
//! * **Motion.** Everything is evaluated on [`Jet`]s in time, the coordinates following
//!   `θ(t) = θ0 + θ̇ t + ½ θ̈ t²` through `t = 0`, and the Newton iteration runs on jets until the
//!   value and both derivative parts have converged. Velocities and accelerations are then
//!   read off the jets of positions and rotation matrices: `v = ṗ`, `a = p̈`,
//!   `[ω] = Ṙ R⁻¹`, `[ω̇] = R̈ R⁻¹ − [ω]²` — exact to rounding, with no velocity recursion.
//! * **Dynamics.** Newton–Euler of every body in the world about its centre of mass, projected
//!   on the independent coordinates by virtual power; partial velocities are the jets' rates
//!   for a unit rate of one coordinate (velocities are linear in `θ̇`). Each coordinate is
//!   moved by exactly one actuator ([`Actuator`]): a cylinder's force is `Q_j / (∂x/∂θ_j)`, a
//!   drive's torque `Q_j / (∂q/∂θ_j) = Q_j·sign`.

use super::jet::{Jet, M3, V3};
use nalgebra::{Matrix2, Matrix3, Vector2, Vector3};
use std::f64::consts::{FRAC_PI_2, PI};
use vdcgen_codegen::model::{FrameId, Joint, Model, RevoluteSegment};

/// What moves one coordinate: every coordinate of the model class has exactly one actuator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Actuator {
    /// A cylinder (index into `Model::cylinders`): a triangle's angle or a prismatic stroke.
    Cylinder(usize),
    /// A directly driven joint (index into `Model::drives`).
    Drive(usize),
}

/// The actuator of every coordinate, in coordinate order, read from the structures and drives
/// themselves (not from `Model::coordinate_cylinders`, which has no entry for a drive).
/// Panics unless every coordinate has exactly one.
pub fn coordinate_actuators(model: &Model) -> Vec<Actuator> {
    let mut out: Vec<Option<Actuator>> = vec![None; model.coordinates.len()];
    let mut set = |j: usize, a: Actuator| {
        assert!(out[j].is_none(), "coordinate {j} has two actuators: {:?} and {a:?}", out[j]);
        out[j] = Some(a);
    };
    for s in &model.structures {
        set(s.revolute.coordinate, Actuator::Cylinder(s.revolute.cylinder));
        for p in &s.prismatic {
            set(p.coordinate, Actuator::Cylinder(p.cylinder));
        }
    }
    for (k, d) in model.drives.iter().enumerate() {
        set(d.coordinate, Actuator::Drive(k));
    }
    out.into_iter()
        .enumerate()
        .map(|(j, a)| a.unwrap_or_else(|| panic!("coordinate {j} has no actuator")))
        .collect()
}

/// Largest accepted loop-closure residual (tip-position mismatch), m.
pub const CLOSURE_TOLERANCE: f64 = 1e-12;
/// Largest Newton iteration count per start before the start is abandoned.
const MAX_ITERATIONS: usize = 80;

/// Jets of the coordinates at `t = 0` along `θ(t) = θ0 + θ̇ t + ½ θ̈ t²`.
pub fn coordinate_jets(theta: &[f64], theta_dot: &[f64], theta_ddot: &[f64]) -> Vec<Jet> {
    assert!(theta.len() == theta_dot.len() && theta.len() == theta_ddot.len());
    (0..theta.len()).map(|i| Jet::new(theta[i], theta_dot[i], theta_ddot[i])).collect()
}

/// How one triangle's loop closed.
#[derive(Debug, Clone, Copy)]
pub struct Closure {
    /// Index into `Model::structures` (read through `Debug`, in failure messages).
    #[allow(dead_code)]
    pub structure: usize,
    /// Newton iterations of the start that was accepted (read through `Debug`).
    #[allow(dead_code)]
    pub iterations: usize,
    /// `|tip mismatch|`, m.
    pub residual: f64,
    /// `|d/dt tip mismatch|`, m/s.
    pub residual_rate: f64,
    /// `|d²/dt² tip mismatch|`, m/s².
    pub residual_accel: f64,
    /// `‖R_rodᵀ R_tip − Rz(q_tip)‖` (Frobenius, value part).
    pub rotation_residual: f64,
    /// Pivot-to-tip cylinder length `x0 + x`, m.
    pub length: f64,
    /// For a four-bar, `|output-pin mismatch|` with its rate and acceleration norms (m, m/s,
    /// m/s²), the linkage closed before the triangle.
    pub linkage: Option<[f64; 3]>,
}

/// A solved configuration: every joint variable and every frame's world pose, as jets.
#[derive(Debug, Clone)]
pub struct Configuration {
    /// Joint variables, indexed by `VarId`.
    pub vars: Vec<Jet>,
    /// World rotation (frame → world) of every frame.
    pub rot: Vec<M3>,
    /// World position of every frame's origin.
    pub pos: Vec<V3>,
    /// One entry per structure.
    pub closures: Vec<Closure>,
}

/// A frame's world motion at `t = 0`.
#[derive(Debug, Clone, Copy)]
pub struct FrameMotion {
    /// Origin position, m.
    pub pos: Vector3<f64>,
    /// Rotation frame → world.
    pub rot: Matrix3<f64>,
    /// Origin velocity `ṗ`, m/s.
    pub vel: Vector3<f64>,
    /// Origin acceleration `p̈`, m/s².
    pub acc: Vector3<f64>,
    /// Angular velocity, rad/s.
    pub omega: Vector3<f64>,
    /// Angular acceleration, rad/s².
    pub alpha: Vector3<f64>,
}

/// A body's world motion at `t = 0`.
#[derive(Debug, Clone, Copy)]
pub struct BodyMotion {
    /// Centre of mass, m.
    pub com: Vector3<f64>,
    /// Centre-of-mass velocity, m/s.
    pub vel: Vector3<f64>,
    /// Centre-of-mass acceleration, m/s².
    pub acc: Vector3<f64>,
    /// Angular velocity, rad/s.
    pub omega: Vector3<f64>,
    /// Angular acceleration, rad/s².
    pub alpha: Vector3<f64>,
    /// Inertia about the centre of mass in world axes, `R I Rᵀ`.
    pub inertia: Matrix3<f64>,
}

/// The Newton–Euler wrench of one body: what must act on it for its motion.
#[derive(Debug, Clone, Copy)]
pub struct BodyWrench {
    /// `m (a_com − g)`, N (the rate of momentum less gravity).
    pub force: Vector3<f64>,
    /// `I_w α + ω × I_w ω` about the centre of mass, N·m.
    pub moment: Vector3<f64>,
    /// Where the centre of mass is, m.
    pub com: Vector3<f64>,
}

/// `vee` of the skew-symmetric part: for `[w]` returns `w`.
fn vee(m: &Matrix3<f64>) -> Vector3<f64> {
    0.5 * Vector3::new(m[(2, 1)] - m[(1, 2)], m[(0, 2)] - m[(2, 0)], m[(1, 0)] - m[(0, 1)])
}

/// Looks a joint variable up; during the solve, a `None` means "not known yet", which would be
/// a bug in the solve order, not a property of the model.
fn var(vars: &[Option<Jet>], id: usize, frame: &str) -> Jet {
    vars[id].unwrap_or_else(|| panic!("frame `{frame}` needs joint variable {id} before it is known"))
}

/// The pose of frame `i` in its parent: `(R_local, t_local)`.
fn local(model: &Model, vars: &[Option<Jet>], i: usize) -> (M3, V3) {
    let f = &model.frames[i];
    let c = M3::constant(&f.rotation);
    let t = V3::constant(&f.translation);
    match f.joint {
        Joint::Fixed => (c, t),
        // Translation, then the constant rotation R0, then Rz(q) about the new z axis:
        // R0·Rz(q) (R0 is the identity in a triangle, a drive's mount rotation otherwise).
        Joint::Revolute(v) => (c * M3::rz(var(vars, v.0, &f.name)), t),
        // Translation along the parent's x axis, no rotation.
        Joint::Prismatic(v) => (c, t + V3::along_x(var(vars, v.0, &f.name))),
    }
}

/// The pose of `frame` in `ancestor`'s coordinates, composed down the chain.
fn pose_in(model: &Model, vars: &[Option<Jet>], ancestor: FrameId, frame: FrameId) -> (M3, V3) {
    let mut chain = Vec::new();
    let mut at = frame.0;
    while at != ancestor.0 {
        chain.push(at);
        at = model.frames[at]
            .parent
            .unwrap_or_else(|| {
                panic!("`{}` is not below `{}`", model.frames[frame.0].name, model.frames[ancestor.0].name)
            })
            .0;
    }
    let (mut r, mut p) = (M3::identity(), V3::default());
    for &i in chain.iter().rev() {
        let (rl, tl) = local(model, vars, i);
        p = p + r * tl;
        r = r * rl;
    }
    (r, p)
}

/// Tip mismatch between the two paths, in the triangle base's coordinates:
/// `p_tip(link path) − (p_rod + R_rod [x0 − lc0, 0, 0])`.
fn closure_residual(model: &Model, seg: &RevoluteSegment, vars: &[Option<Jet>]) -> V3 {
    let (_, p_tip) = pose_in(model, vars, seg.base, seg.tip);
    let (r_rod, p_rod) = pose_in(model, vars, seg.base, seg.rod_frame);
    let rod_to_tip = V3::along_x(Jet::constant(seg.dead_length - seg.rod_offset));
    p_tip - (p_rod + r_rod * rod_to_tip)
}

/// Wraps an angle into `(−π, π]` (the value only; a constant shift leaves the derivatives).
fn wrap(a: f64) -> f64 {
    let w = a.rem_euclid(2.0 * PI);
    if w > PI {
        w - 2.0 * PI
    } else {
        w
    }
}

/// Gauss–Newton on jets for the two unknowns `ids` from `start`, on the 3-vector mismatch
/// `residual` (zero where the loop closes).
///
/// The Jacobian (3×2) is taken at the current value by seeding unit derivatives on the two
/// unknowns with every other variable held constant; the update `δ = (JᵀJ)⁻¹Jᵀ r` is applied to
/// each jet part separately. Once the value has converged the rate and acceleration parts are
/// linear in their own updates, so they converge in one or two further steps; the loop ends only
/// when every part's step is at rounding level. Returns the unknowns and the iteration count
/// (the unknowns are left set in `vars`), or why it failed.
fn gauss_newton(
    vars: &mut [Option<Jet>],
    ids: [usize; 2],
    start: [Jet; 2],
    residual: &dyn Fn(&[Option<Jet>]) -> V3,
) -> Result<([Jet; 2], usize), String> {
    let mut u = start;
    for iteration in 1..=MAX_ITERATIONS {
        vars[ids[0]] = Some(u[0]);
        vars[ids[1]] = Some(u[1]);
        let r = residual(vars);
        // Jacobian columns at the current value.
        let mut cols = [Vector3::zeros(); 2];
        for (k, col) in cols.iter_mut().enumerate() {
            let mut seeded: Vec<Option<Jet>> = vars.iter().map(|v| v.map(Jet::value_only)).collect();
            seeded[ids[k]] = Some(Jet::new(u[k].v, 1.0, 0.0));
            *col = residual(&seeded).rate();
        }
        let jtj = Matrix2::new(
            cols[0].dot(&cols[0]),
            cols[0].dot(&cols[1]),
            cols[1].dot(&cols[0]),
            cols[1].dot(&cols[1]),
        );
        let Some(inv) = jtj.try_inverse() else {
            return Err("singular closure Jacobian".to_string());
        };
        let mut converged = true;
        for part in 0..3 {
            let rk = r.part(part);
            let step = inv * Vector2::new(cols[0].dot(&rk), cols[1].dot(&rk));
            for k in 0..2 {
                let old = u[k].part(part);
                let new = old - step[k];
                if !new.is_finite() {
                    return Err("Newton diverged".to_string());
                }
                if step[k].abs() > 1e-14 * (1.0 + old.abs()) {
                    converged = false;
                }
                u[k].set_part(part, new);
            }
        }
        if converged {
            vars[ids[0]] = Some(u[0]);
            vars[ids[1]] = Some(u[1]);
            return Ok((u, iteration));
        }
    }
    Err(format!("no convergence in {MAX_ITERATIONS} iterations"))
}

/// Closes one triangle: Gauss–Newton on jets ([`gauss_newton`]) for `(q_cylinder, x)`, then
/// `q_tip`.
///
/// Starting angles are tried in turn: the polar description of the tip has a mirror solution
/// `(q + π, −length)`, and only a positive cylinder length is physical.
fn close_triangle(
    model: &Model,
    structure: usize,
    vars: &mut [Option<Jet>],
    linkage: Option<[f64; 3]>,
) -> Result<Closure, String> {
    let seg = &model.structures[structure].revolute;
    let cyl = &model.cylinders[seg.cylinder];
    let (iq, ix) = (seg.q_cylinder.0, seg.stroke.0);
    let residual = |v: &[Option<Jet>]| closure_residual(model, seg, v);
    let mut last_err = String::new();
    for start in [0.0, FRAC_PI_2, PI, -FRAC_PI_2] {
        let begin = [Jet::constant(start), Jet::constant(0.5 * cyl.stroke)];
        let (mut u, iterations) = match gauss_newton(vars, [iq, ix], begin, &residual) {
            Ok(found) => found,
            Err(e) => {
                last_err = format!("{e} from start {start}");
                continue;
            }
        };
        u[0].v = wrap(u[0].v);
        vars[iq] = Some(u[0]);
        vars[ix] = Some(u[1]);
        let r = closure_residual(model, seg, vars);
        let length = seg.dead_length + u[1].v;
        if r.value().norm() >= CLOSURE_TOLERANCE {
            last_err = format!("residual {:.3e} m from start {start}", r.value().norm());
            continue;
        }
        if length <= 0.0 {
            last_err = format!("mirror solution (length {length:.6} m) from start {start}");
            continue;
        }
        // Rotation closure: the tip frame seen from the rod frame is Rz(q_tip).
        let (r_rod, _) = pose_in(model, vars, seg.base, seg.rod_frame);
        let (r_tip, _) = pose_in(model, vars, seg.base, seg.tip);
        let rel = r_rod.transpose() * r_tip;
        let q_tip = Jet::atan2(rel.0[1][0], rel.0[0][0]);
        let rotation_residual = (rel.value() - M3::rz(q_tip).value()).norm();
        vars[seg.q_tip.0] = Some(q_tip);
        return Ok(Closure {
            structure,
            iterations,
            residual: r.value().norm(),
            residual_rate: r.rate().norm(),
            residual_accel: r.accel().norm(),
            rotation_residual,
            length,
            linkage,
        });
    }
    vars[iq] = None;
    vars[ix] = None;
    Err(format!("structure `{}`: loop does not close: {last_err}", model.structures[structure].name))
}

/// Output-pin mismatch of a four-bar between its two paths from the triangle base `Bc`: the
/// coupler's end `p_coupler + R_coupler [lc, 0, 0]` (path `Bc → rocker → coupler`) less the
/// output pin `p_output + R_output [cx, cy, 0]` (path `Bc → output`).
fn linkage_residual(model: &Model, seg: &RevoluteSegment, vars: &[Option<Jet>]) -> V3 {
    let fb = seg.four_bar.as_ref().expect("a four-bar segment");
    let (r_k, p_k) = pose_in(model, vars, seg.base, fb.coupler_frame);
    let (r_o, p_o) = pose_in(model, vars, seg.base, fb.output_frame);
    let end = V3::along_x(Jet::constant(fb.coupler_length));
    let pin = V3::constant(&Vector3::new(fb.output_pin[0], fb.output_pin[1], 0.0));
    (p_k + r_k * end) - (p_o + r_o * pin)
}

/// Number of rocker angles the four-bar's starting scan tries over one turn.
const LINKAGE_SCAN: usize = 720;

/// Closes a four-bar on its output joint angle (already in `vars`): Gauss–Newton on jets
/// ([`gauss_newton`]) on [`linkage_residual`] for the rocker angle `q` and the coupler angle
/// `ψ`. Returns the closed residual's value, rate and acceleration norms.
///
/// The start: the rocker angle is scanned over a turn for where the shared pin `P` (the coupler
/// frame's origin, from the frame chain) is at the coupler's length from the output pin `C`; of
/// the two such angles (the circles about the rocker hinge `R` and about `C` meet twice) the
/// one whose `P` lies on the model's side of `R → C` (left for branch +1, right for −1) is
/// refined, with `ψ` started at the direction of `C` seen from `P` in the coupler's axes at
/// `ψ = 0`. Both intersections are always on opposite sides of `R → C`, so the scan needs no
/// earlier state. The solution's side is checked again after the solve.
fn close_linkage(model: &Model, structure: usize, vars: &mut [Option<Jet>]) -> Result<[f64; 3], String> {
    let seg = &model.structures[structure].revolute;
    let fb = seg.four_bar.as_ref().expect("a four-bar segment");
    let name = &model.structures[structure].name;
    let (iq, ik) = (seg.q.0, fb.q_coupler.0);
    let consts: Vec<Option<Jet>> = vars.iter().map(|v| v.map(Jet::value_only)).collect();
    // The output pin C and the rocker hinge R in Bc, values only.
    let pin_c = {
        let (r_o, p_o) = pose_in(model, &consts, seg.base, fb.output_frame);
        (p_o + r_o * V3::constant(&Vector3::new(fb.output_pin[0], fb.output_pin[1], 0.0))).value()
    };
    let mut probe = consts.clone();
    probe[iq] = Some(Jet::constant(0.0));
    probe[ik] = Some(Jet::constant(0.0));
    let hinge = pose_in(model, &probe, seg.base, seg.joint).1.value();
    // (side of R → C, |C − P| − lc) at rocker angle φ, ψ = 0.
    let at = |phi: f64| {
        let mut v = probe.clone();
        v[iq] = Some(Jet::constant(phi));
        let p = pose_in(model, &v, seg.base, fb.coupler_frame).1.value();
        let side = (pin_c - hinge).cross(&(p - hinge)).z;
        (side, (pin_c - p).norm() - fb.coupler_length)
    };
    let step = 2.0 * PI / LINKAGE_SCAN as f64;
    let mut start = None;
    let mut prev = at(-PI);
    for k in 1..=LINKAGE_SCAN {
        let phi = -PI + step * k as f64;
        let here = at(phi);
        if prev.1 * here.1 <= 0.0 && prev.1 != here.1 {
            // Linear interpolation inside the bracket.
            let guess = phi - step * here.1 / (here.1 - prev.1);
            if at(guess).0 * fb.branch > 0.0 {
                start = Some(guess);
                break;
            }
        }
        prev = here;
    }
    let Some(phi0) = start else {
        return Err(format!(
            "structure `{name}`: four-bar does not close (no rocker angle on branch {})",
            fb.branch
        ));
    };
    let psi0 = {
        let mut v = probe.clone();
        v[iq] = Some(Jet::constant(phi0));
        let (r_k, p_k) = pose_in(model, &v, seg.base, fb.coupler_frame);
        let local = r_k.value().transpose() * (pin_c - p_k.value());
        local.y.atan2(local.x)
    };
    let residual = |v: &[Option<Jet>]| linkage_residual(model, seg, v);
    let (mut u, _) = gauss_newton(vars, [iq, ik], [Jet::constant(phi0), Jet::constant(psi0)], &residual)
        .map_err(|e| format!("structure `{name}`: four-bar does not close: {e}"))?;
    u[0].v = wrap(u[0].v);
    u[1].v = wrap(u[1].v);
    vars[iq] = Some(u[0]);
    vars[ik] = Some(u[1]);
    let r = linkage_residual(model, seg, vars);
    if r.value().norm() >= CLOSURE_TOLERANCE {
        return Err(format!("structure `{name}`: four-bar residual {:.3e} m", r.value().norm()));
    }
    let side = at(u[0].v).0;
    if side * fb.branch <= 0.0 {
        return Err(format!("structure `{name}`: four-bar closed on the wrong branch (side {side:e})"));
    }
    Ok([r.value().norm(), r.rate().norm(), r.accel().norm()])
}

/// Solves the configuration for coordinate jets `theta` (one per model coordinate).
pub fn solve(model: &Model, theta: &[Jet]) -> Result<Configuration, String> {
    assert_eq!(theta.len(), model.coordinates.len(), "one jet per coordinate");
    let mut vars: Vec<Option<Jet>> = vec![None; model.var_count];
    for d in &model.drives {
        vars[d.var.0] = Some(Jet::constant(d.offset) + theta[d.coordinate] * d.sign);
    }
    for s in &model.structures {
        let r = &s.revolute;
        // The link angle the coordinate gives: the triangle's own, or a four-bar's output joint.
        let q = Jet::constant(r.offset) + theta[r.coordinate] * r.sign;
        match &r.four_bar {
            None => vars[r.q.0] = Some(q),
            Some(fb) => vars[fb.q_output.0] = Some(q),
        }
        for p in &s.prismatic {
            // The stroke variable is the coordinate itself.
            vars[p.stroke.0] = Some(theta[p.coordinate]);
        }
    }
    let mut closures = Vec::with_capacity(model.structures.len());
    for i in 0..model.structures.len() {
        let linkage = match model.structures[i].revolute.four_bar {
            None => None,
            Some(_) => Some(close_linkage(model, i, &mut vars)?),
        };
        closures.push(close_triangle(model, i, &mut vars, linkage)?);
    }
    let n = model.frames.len();
    let (mut rot, mut pos) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for i in 0..n {
        let (rl, tl) = local(model, &vars, i);
        match model.frames[i].parent {
            None => {
                rot.push(rl);
                pos.push(tl);
            }
            Some(p) => {
                assert!(p.0 < i, "frames are stored parents first");
                let (rp, pp): (M3, V3) = (rot[p.0], pos[p.0]);
                pos.push(pp + rp * tl);
                rot.push(rp * rl);
            }
        }
    }
    let vars = vars
        .iter()
        .enumerate()
        .map(|(i, v)| v.unwrap_or_else(|| panic!("joint variable {i} is not set by any structure")))
        .collect();
    Ok(Configuration { vars, rot, pos, closures })
}

/// Solves for `θ(t) = θ0 + θ̇ t + ½θ̈ t²` at `t = 0`.
pub fn solve_state(
    model: &Model,
    theta: &[f64],
    theta_dot: &[f64],
    theta_ddot: &[f64],
) -> Result<Configuration, String> {
    solve(model, &coordinate_jets(theta, theta_dot, theta_ddot))
}

impl Configuration {
    /// The world motion of frame `i`, read off the jets of its pose.
    pub fn frame_motion(&self, i: usize) -> FrameMotion {
        let r = &self.rot[i];
        let r0 = r.value();
        // R⁻¹, not Rᵀ: some published constant rotations are orthonormal only to ~1e-9, and
        // `R = R_orth(t)·K` gives `Ṙ R⁻¹ = [ω]` exactly whatever the constant K.
        let inv = r0.try_inverse().expect("rotation is invertible");
        let w = r.part(1) * inv;
        // R̈ R⁻¹ = [ω̇] + [ω]²; [ω]² is symmetric, so `vee` would drop it anyway — subtracted
        // to keep the identity visible.
        let a = r.part(2) * inv - w * w;
        FrameMotion {
            pos: self.pos[i].value(),
            rot: r0,
            vel: self.pos[i].rate(),
            acc: self.pos[i].accel(),
            omega: vee(&w),
            alpha: vee(&a),
        }
    }

    /// The centre of mass of body `b` as a jet.
    pub fn com(&self, model: &Model, b: usize) -> V3 {
        let body = &model.bodies[b];
        let f = body.frame.0;
        self.pos[f] + self.rot[f] * V3::constant(&body.com)
    }

    /// The world motion of body `b` (its centre of mass and rotation).
    pub fn body_motion(&self, model: &Model, b: usize) -> BodyMotion {
        let body = &model.bodies[b];
        let com = self.com(model, b);
        let fm = self.frame_motion(body.frame.0);
        BodyMotion {
            com: com.value(),
            vel: com.rate(),
            acc: com.accel(),
            omega: fm.omega,
            alpha: fm.alpha,
            inertia: fm.rot * body.inertia * fm.rot.transpose(),
        }
    }

    /// The stroke of cylinder `c` as a jet: the triangle's `x` or the prismatic coordinate.
    pub fn stroke(&self, model: &Model, c: usize) -> Jet {
        for s in &model.structures {
            if s.revolute.cylinder == c {
                return self.vars[s.revolute.stroke.0];
            }
            if let Some(p) = s.prismatic.iter().find(|p| p.cylinder == c) {
                return self.vars[p.stroke.0];
            }
        }
        panic!("cylinder {c} drives no segment")
    }

    /// The joint angle `q` of drive `k` as a jet.
    pub fn drive_angle(&self, model: &Model, k: usize) -> Jet {
        self.vars[model.drives[k].var.0]
    }

    /// The displacement of an actuator as a jet: a cylinder's stroke (m) or a drive's angle
    /// (rad), the quantity whose rate times the force or torque is the actuator's power.
    pub fn actuator_displacement(&self, model: &Model, a: Actuator) -> Jet {
        match a {
            Actuator::Cylinder(c) => self.stroke(model, c),
            Actuator::Drive(k) => self.drive_angle(model, k),
        }
    }

    /// Kinetic energy `Σ ½ m v_com² + ½ ωᵀ I_w ω`, J.
    pub fn kinetic_energy(&self, model: &Model) -> f64 {
        (0..model.bodies.len())
            .map(|b| {
                let m = self.body_motion(model, b);
                0.5 * model.bodies[b].mass * m.vel.norm_squared() + 0.5 * m.omega.dot(&(m.inertia * m.omega))
            })
            .sum()
    }

    /// Potential energy `−Σ m g·p_com` (zero at the world origin), J.
    pub fn potential_energy(&self, model: &Model) -> f64 {
        (0..model.bodies.len())
            .map(|b| -model.bodies[b].mass * model.gravity.dot(&self.com(model, b).value()))
            .sum()
    }

    /// Newton–Euler wrench of every body, in the world about its centre of mass.
    pub fn newton_euler(&self, model: &Model) -> Vec<BodyWrench> {
        (0..model.bodies.len())
            .map(|b| {
                let m = self.body_motion(model, b);
                let iw = m.inertia * m.omega;
                BodyWrench {
                    force: model.bodies[b].mass * (m.acc - model.gravity),
                    moment: m.inertia * m.alpha + m.omega.cross(&iw),
                    com: m.com,
                }
            })
            .collect()
    }

    /// The end-effector wrench `[f; m]` (given in end-effector coordinates) in world axes.
    pub fn wrench_in_world(&self, model: &Model, wrench: &[f64; 6]) -> (Vector3<f64>, Vector3<f64>) {
        let r = self.rot[model.end_effector.0].value();
        (r * Vector3::new(wrench[0], wrench[1], wrench[2]), r * Vector3::new(wrench[3], wrench[4], wrench[5]))
    }
}

/// The cylinder forces and drive torques by virtual power, with the pieces they came from.
#[derive(Debug, Clone)]
pub struct VirtualPower {
    /// Force per cylinder (model order), N, positive pushing the rod out.
    pub forces: Vec<f64>,
    /// Torque per drive (model order), N·m, about the drive frame's z axis, positive in the
    /// sense of increasing `q`.
    pub torques: Vec<f64>,
    /// Generalized force per coordinate, `Q_j`.
    pub generalized: Vec<f64>,
    /// `∂x_c/∂θ_j`, indexed `[j][c]`.
    pub stroke_gain: Vec<Vec<f64>>,
    /// `∂q_d/∂θ_j` of every drive angle, indexed `[j][d]`.
    pub drive_gain: Vec<Vec<f64>>,
    /// The solved state (read through `Debug`, in failure messages).
    #[allow(dead_code)]
    pub config: Configuration,
}

/// Cylinder forces and drive torques of a state by virtual power:
/// `Q_j = Σ_b (f_b·∂v_com/∂θ̇_j + n_b·∂ω/∂θ̇_j) + w·∂V_ee/∂θ̇_j`, then `f = Q_j / (∂x/∂θ_j)` for
/// the cylinder moved by coordinate `j`, or `τ = Q_j / (∂q/∂θ_j)` (`= Q_j·sign`) for its drive.
/// Either division needs coordinate `j` to move its own actuator and no other, which is
/// checked on the partial velocities.
pub fn virtual_power_forces(
    model: &Model,
    theta: &[f64],
    theta_dot: &[f64],
    theta_ddot: &[f64],
    wrench: &[f64; 6],
) -> Result<VirtualPower, String> {
    let n = model.coordinates.len();
    let config = solve_state(model, theta, theta_dot, theta_ddot)?;
    let wrenches = config.newton_euler(model);
    let (wf, wm) = config.wrench_in_world(model, wrench);
    let actuators = coordinate_actuators(model);
    let mut forces = vec![f64::NAN; model.cylinders.len()];
    let mut torques = vec![f64::NAN; model.drives.len()];
    let mut generalized = vec![0.0; n];
    let mut stroke_gain = vec![vec![0.0; model.cylinders.len()]; n];
    let mut drive_gain = vec![vec![0.0; model.drives.len()]; n];
    for j in 0..n {
        // Partial velocities: the state's rates for θ̇ = e_j (velocities are linear in θ̇).
        let mut unit = vec![0.0; n];
        unit[j] = 1.0;
        let partial = solve_state(model, theta, &unit, &vec![0.0; n])?;
        let mut q = 0.0;
        for (b, w) in wrenches.iter().enumerate() {
            let m = partial.body_motion(model, b);
            q += w.force.dot(&m.vel) + w.moment.dot(&m.omega);
        }
        let ee = partial.frame_motion(model.end_effector.0);
        q += wf.dot(&ee.vel) + wm.dot(&ee.omega);
        generalized[j] = q;
        for (c, g) in stroke_gain[j].iter_mut().enumerate() {
            *g = partial.stroke(model, c).d;
        }
        for (k, g) in drive_gain[j].iter_mut().enumerate() {
            *g = partial.drive_angle(model, k).d;
        }
        let own = actuators[j];
        let gain = partial.actuator_displacement(model, own).d;
        // The projection divides by the own gain, so no other actuator may move with θ_j.
        let others = (0..model.cylinders.len())
            .map(|c| (Actuator::Cylinder(c), stroke_gain[j][c]))
            .chain((0..model.drives.len()).map(|k| (Actuator::Drive(k), drive_gain[j][k])));
        for (other, g) in others {
            if other != own && g.abs() > 1e-12 * gain.abs() {
                return Err(format!("coordinate {j} moves {other:?} too (gain {g:e}, own {own:?} {gain:e})"));
            }
        }
        match own {
            Actuator::Cylinder(c) => forces[c] = q / gain,
            Actuator::Drive(k) => torques[k] = q / gain,
        }
    }
    Ok(VirtualPower { forces, torques, generalized, stroke_gain, drive_gain, config })
}

/// The ground reaction on the base (force, moment about the base origin, both in base
/// coordinates) from the sum of every body's momentum rate, no projection:
/// `F = Σ f_b + w_f`, `M = Σ (n_b + (p_com − p_0) × f_b) + (p_ee − p_0) × w_f + w_m`.
pub fn ground_reaction(
    model: &Model,
    config: &Configuration,
    wrench: &[f64; 6],
) -> (Vector3<f64>, Vector3<f64>) {
    let base = model.frames.iter().position(|f| f.parent.is_none()).expect("a base frame");
    let (r0, p0) = (config.rot[base].value(), config.pos[base].value());
    let (mut f, mut m) = (Vector3::zeros(), Vector3::zeros());
    for w in config.newton_euler(model) {
        f += w.force;
        m += w.moment + (w.com - p0).cross(&w.force);
    }
    let (wf, wm) = config.wrench_in_world(model, wrench);
    let p_ee = config.pos[model.end_effector.0].value();
    f += wf;
    m += (p_ee - p0).cross(&wf) + wm;
    (r0.transpose() * f, r0.transpose() * m)
}
