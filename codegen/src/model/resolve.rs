//! From the file as written ([`schema`]) to a checked [`Model`]: constants evaluated, frame
//! names resolved to ids and sorted parents-first, segments expanded into their frames.
//!
//! Every problem is collected (not only the first) and reported with its field path; the
//! locator turns paths into line and column.

use super::error::{ModelError, ModelErrors};
use super::expr::{self, Expr};
use super::schema::{self, ModelFile, Num, Rotation};
use super::*;
use std::collections::HashMap;

/// A frame as declared, before sorting.
struct Decl {
    name: String,
    parent: Option<String>,
    translation: Vector3<f64>,
    rotation: Matrix3<f64>,
    joint: Joint,
    /// Where it was declared, for errors.
    path: String,
}

struct Ctx {
    constants: HashMap<String, f64>,
    errors: Vec<ModelError>,
}

impl Ctx {
    fn error(&mut self, e: ModelError) {
        self.errors.push(e);
    }

    /// Evaluates a scalar; on error records it and returns NaN so resolution can go on.
    fn num(&mut self, n: &Num, path: &str) -> f64 {
        let value = match n {
            Num::Value(v) => Ok(*v),
            Num::Expr(src) => Expr::parse(src).and_then(|e| e.eval(&|k| self.constants.get(k).copied())),
        };
        match value {
            Ok(v) if v.is_finite() => v,
            Ok(v) => {
                self.error(ModelError::at(path, format!("value is {v}")).expected("a finite number"));
                f64::NAN
            }
            Err(e) => {
                self.error(
                    ModelError::at(path, e.to_string())
                        .expected("a number or an expression such as `atan2(374.261, 935)`"),
                );
                f64::NAN
            }
        }
    }

    fn positive(&mut self, n: &Num, path: &str, what: &str) -> f64 {
        let v = self.num(n, path);
        if v.is_finite() && v <= 0.0 {
            self.error(
                ModelError::at(path, format!("{what} must be positive, found {v}"))
                    .expected(format!("a {what} > 0")),
            );
        }
        v
    }

    fn vec3(&mut self, v: &schema::Vec3, path: &str) -> Vector3<f64> {
        Vector3::new(
            self.num(&v[0], &format!("{path}[0]")),
            self.num(&v[1], &format!("{path}[1]")),
            self.num(&v[2], &format!("{path}[2]")),
        )
    }

    fn mat3(&mut self, m: &[schema::Vec3; 3], path: &str) -> Matrix3<f64> {
        let rows: Vec<Vector3<f64>> = (0..3).map(|i| self.vec3(&m[i], &format!("{path}[{i}]"))).collect();
        Matrix3::from_rows(&[rows[0].transpose(), rows[1].transpose(), rows[2].transpose()])
    }

    fn rotation(&mut self, r: &Option<Rotation>, path: &str) -> Matrix3<f64> {
        match r {
            None => Matrix3::identity(),
            Some(Rotation::Matrix(m)) => {
                let m = self.mat3(m, path);
                if m.iter().all(|v| v.is_finite()) {
                    let err = (m.transpose() * m - Matrix3::identity()).abs().max();
                    if err > 1e-6 {
                        self.error(
                            ModelError::at(
                                path,
                                format!("rotation matrix is not orthonormal (|RᵀR − I| = {err:.2e})"),
                            )
                            .expected("rows of a rotation matrix, orthonormal within 1e-6"),
                        );
                    } else if m.determinant() < 0.0 {
                        self.error(
                            ModelError::at(path, "rotation matrix has determinant −1 (a reflection)")
                                .expected("a proper rotation, determinant +1"),
                        );
                    }
                }
                m
            }
            Some(Rotation::Axis(a)) => {
                let given = [(&a.x, 'x'), (&a.y, 'y'), (&a.z, 'z')];
                let set: Vec<_> = given.iter().filter(|(v, _)| v.is_some()).collect();
                if set.len() != 1 {
                    self.error(
                        ModelError::at(path, "an axis rotation names exactly one axis")
                            .expected("`{ z: angle }` (or x or y), or a 3×3 matrix"),
                    );
                    return Matrix3::identity();
                }
                let (value, axis) = set[0];
                let angle = match value {
                    Some(v) => self.num(v, &format!("{path}.{axis}")),
                    None => 0.0,
                };
                let unit = match axis {
                    'x' => Vector3::x_axis(),
                    'y' => Vector3::y_axis(),
                    _ => Vector3::z_axis(),
                };
                *nalgebra::Rotation3::from_axis_angle(&unit, angle).matrix()
            }
        }
    }
}

fn serde_error(e: serde_yaml::Error, file: &str) -> ModelError {
    let mut message = e.to_string();
    // serde_yaml appends " at line L column C"; the location goes in its own field.
    if let Some(i) = message.find(" at line ") {
        message.truncate(i);
    }
    let (path, message) = match message.split_once(": ") {
        Some((p, m)) if !p.contains(' ') => (p.to_string(), m.to_string()),
        _ => (String::new(), message),
    };
    ModelError {
        file: file.to_string(),
        line: e.location().map(|l| l.line()),
        column: e.location().map(|l| l.column()),
        path,
        message,
        expected: None,
    }
}

/// Evaluates `constants:` in dependency order, so a constant may use any other.
fn constants(file: &ModelFile, ctx: &mut Ctx) {
    let mut parsed: Vec<(String, String, Result<Expr, expr::ExprError>)> = Vec::new();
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
                ctx.constants.insert(name.clone(), *v);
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
                Err(err) => ctx.error(
                    ModelError::at(&path, err.to_string())
                        .expected("an expression such as `atan2(374.261, 935)`"),
                ),
                Ok(x) if x.identifiers().iter().all(|k| ctx.constants.contains_key(*k)) => {
                    match x.eval(&|k| ctx.constants.get(k).copied()) {
                        Ok(v) if v.is_finite() => {
                            ctx.constants.insert(name, v);
                        }
                        Ok(v) => ctx.error(
                            ModelError::at(&path, format!("value is {v}")).expected("a finite number"),
                        ),
                        Err(err) => ctx.error(ModelError::at(&path, err.to_string())),
                    }
                }
                Ok(_) => rest.push((name, path, e)),
            }
        }
        if rest.is_empty() || rest.len() == before {
            for (name, path, e) in rest {
                if let Ok(x) = e {
                    let missing: Vec<&str> =
                        x.identifiers().into_iter().filter(|k| !ctx.constants.contains_key(*k)).collect();
                    let defined = file.constants.0.iter().any(|(n, _)| missing.contains(&n.as_str()));
                    let why = if defined {
                        format!("constant `{name}` depends on itself through {}", missing.join(", "))
                    } else {
                        format!("undefined constant `{}`", missing.join("`, `"))
                    };
                    ctx.error(ModelError::at(path, why).expected("constants defined without cycles"));
                }
            }
            break;
        }
        pending = rest;
    }
}

pub(super) fn resolve(text: &str, file_name: &str) -> Result<Model, ModelErrors> {
    let file: ModelFile =
        serde_yaml::from_str(text).map_err(|e| ModelErrors::single(serde_error(e, file_name)))?;
    let mut ctx = Ctx { constants: HashMap::new(), errors: Vec::new() };
    constants(&file, &mut ctx);

    let gravity = ctx.vec3(&file.gravity, "gravity");

    // Cylinders.
    let mut cylinders = Vec::new();
    for (i, c) in file.cylinders.iter().enumerate() {
        let p = format!("cylinders[{i}]");
        let bore = ctx.positive(&c.bore, &format!("{p}.bore"), "bore");
        let rod = ctx.positive(&c.rod, &format!("{p}.rod"), "rod diameter");
        let stroke = ctx.positive(&c.stroke, &format!("{p}.stroke"), "stroke");
        if rod >= bore {
            ctx.error(
                ModelError::at(
                    format!("{p}.rod"),
                    format!("rod diameter {rod} is not smaller than the bore {bore}"),
                )
                .expected("rod < bore"),
            );
        }
        if cylinders.iter().any(|x: &Cylinder| x.name == c.name) {
            ctx.error(ModelError::at(format!("{p}.name"), format!("cylinder `{}` is defined twice", c.name)));
        }
        let hose_volumes = c.hose_volumes.as_ref().map(|[a, b]| {
            [
                ctx.positive(a, &format!("{p}.hose_volumes[0]"), "volume"),
                ctx.positive(b, &format!("{p}.hose_volumes[1]"), "volume"),
            ]
        });
        let valve_nominal_flow = c
            .valve_nominal_flow
            .as_ref()
            .map(|q| ctx.positive(q, &format!("{p}.valve_nominal_flow"), "flow"));
        cylinders.push(Cylinder {
            name: c.name.clone(),
            bore,
            rod,
            stroke,
            hose_volumes,
            valve_nominal_flow,
        });
    }
    let cylinder_index = |ctx: &mut Ctx, name: &str, path: String| -> usize {
        match file.cylinders.iter().position(|c| c.name == name) {
            Some(i) => i,
            None => {
                let known: Vec<&str> = file.cylinders.iter().map(|c| c.name.as_str()).collect();
                ctx.error(
                    ModelError::at(path, format!("no cylinder named `{name}`"))
                        .expected(format!("one of: {}", known.join(", "))),
                );
                usize::MAX
            }
        }
    };

    // Frames as declared: base, segment frames, then free frames.
    let mut decls = vec![Decl {
        name: file.base.frame.clone(),
        parent: None,
        translation: ctx.vec3(&file.base.translation, "base.translation"),
        rotation: ctx.rotation(&file.base.rotation, "base.rotation"),
        joint: Joint::Fixed,
        path: "base.frame".into(),
    }];
    let mut coordinates = Vec::new();
    let mut var_count = 0;
    let mut next_var = || {
        var_count += 1;
        VarId(var_count - 1)
    };
    struct Pending {
        name: String,
        rev: (schema::Revolute, RevoluteSegment),
        pri: Option<(schema::Prismatic, PrismaticSegment)>,
    }
    let mut pending = Vec::new();
    for (i, s) in file.structures.iter().enumerate() {
        let p = format!("structures[{i}].revolute");
        let r = &s.revolute;
        let cyl = cylinder_index(&mut ctx, &r.cylinder, format!("{p}.cylinder"));
        let (dead_length, rod_offset) = match file.cylinders.get(cyl) {
            Some(c) => {
                let cp = format!("cylinders[{cyl}]");
                let dl = match &c.dead_length {
                    Some(v) => ctx.positive(v, &format!("{cp}.dead_length"), "dead length"),
                    None => {
                        ctx.error(
                            ModelError::at(
                                format!("{cp}.dead_length"),
                                format!(
                                    "cylinder `{}` drives a revolute segment but has no dead length",
                                    c.name
                                ),
                            )
                            .expected("`dead_length`: pivot to rod-tip pivot at zero stroke, m"),
                        );
                        f64::NAN
                    }
                };
                let ro = match &c.rod_offset {
                    Some(v) => ctx.num(v, &format!("{cp}.rod_offset")),
                    None => 0.0,
                };
                (dl, ro)
            }
            None => (f64::NAN, f64::NAN),
        };
        let sign = ctx.num(&r.joint_angle.sign, &format!("{p}.joint_angle.sign"));
        if sign.is_finite() && sign != 1.0 && sign != -1.0 {
            ctx.error(
                ModelError::at(format!("{p}.joint_angle.sign"), format!("sign is {sign}"))
                    .expected("1 or -1"),
            );
        }
        let coordinate = coordinates.len();
        coordinates.push(Coordinate {
            name: r.coordinate.clone(),
            kind: CoordinateKind::Angle,
            home: ctx.num(&r.home, &format!("{p}.home")),
        });
        let seg = RevoluteSegment {
            coordinate,
            offset: ctx.num(&r.joint_angle.offset, &format!("{p}.joint_angle.offset")),
            sign,
            pivot_to_joint: ctx.positive(&r.pivot_to_joint, &format!("{p}.pivot_to_joint"), "length"),
            joint_to_tip: ctx.positive(&r.joint_to_tip, &format!("{p}.joint_to_tip"), "length"),
            dead_length,
            rod_offset,
            cylinder: cyl,
            base: FrameId(usize::MAX),
            joint: FrameId(usize::MAX),
            tip: FrameId(usize::MAX),
            cylinder_frame: FrameId(usize::MAX),
            rod_frame: FrameId(usize::MAX),
            q: next_var(),
            q_cylinder: next_var(),
            q_tip: next_var(),
            stroke: next_var(),
        };
        let fr = &r.frames;
        let fp = format!("{p}.frames");
        let zero = Vector3::zeros();
        let id = Matrix3::identity();
        decls.push(Decl {
            name: fr.joint.clone(),
            parent: Some(fr.base.clone()),
            translation: Vector3::new(seg.pivot_to_joint, 0.0, 0.0),
            rotation: id,
            joint: Joint::Revolute(seg.q),
            path: format!("{fp}.joint"),
        });
        decls.push(Decl {
            name: fr.tip.clone(),
            parent: Some(fr.joint.clone()),
            translation: Vector3::new(seg.joint_to_tip, 0.0, 0.0),
            rotation: id,
            joint: Joint::Fixed,
            path: format!("{fp}.tip"),
        });
        decls.push(Decl {
            name: fr.cylinder.clone(),
            parent: Some(fr.base.clone()),
            translation: zero,
            rotation: id,
            joint: Joint::Revolute(seg.q_cylinder),
            path: format!("{fp}.cylinder"),
        });
        decls.push(Decl {
            name: fr.rod.clone(),
            parent: Some(fr.cylinder.clone()),
            translation: Vector3::new(rod_offset, 0.0, 0.0),
            rotation: id,
            joint: Joint::Prismatic(seg.stroke),
            path: format!("{fp}.rod"),
        });

        let pri = s.prismatic.as_ref().map(|m| {
            let p = format!("structures[{i}].prismatic");
            let cyl = cylinder_index(&mut ctx, &m.cylinder, format!("{p}.cylinder"));
            let coordinate = coordinates.len();
            coordinates.push(Coordinate {
                name: m.coordinate.clone(),
                kind: CoordinateKind::Length,
                home: ctx.num(&m.home, &format!("{p}.home")),
            });
            let seg = PrismaticSegment {
                coordinate,
                cylinder: cyl,
                cylinder_frame: FrameId(usize::MAX),
                rod_frame: FrameId(usize::MAX),
                stroke: next_var(),
            };
            let fp = format!("{p}.frames");
            decls.push(Decl {
                name: m.frames.cylinder.clone(),
                parent: Some(m.mount.parent.clone()),
                translation: ctx.vec3(&m.mount.translation, &format!("{p}.mount.translation")),
                rotation: ctx.rotation(&m.mount.rotation, &format!("{p}.mount.rotation")),
                joint: Joint::Fixed,
                path: format!("{fp}.cylinder"),
            });
            let offset = ctx.num(&m.stroke_offset, &format!("{p}.stroke_offset"));
            decls.push(Decl {
                name: m.frames.rod.clone(),
                parent: Some(m.frames.cylinder.clone()),
                translation: Vector3::new(offset, 0.0, 0.0),
                rotation: Matrix3::identity(),
                joint: Joint::Prismatic(seg.stroke),
                path: format!("{fp}.rod"),
            });
            (m.clone(), seg)
        });
        pending.push(Pending {
            name: s.name.clone().unwrap_or_else(|| format!("structure {}", i + 1)),
            rev: (r.clone(), seg),
            pri,
        });
    }
    for (i, f) in file.frames.iter().enumerate() {
        let p = format!("frames[{i}]");
        decls.push(Decl {
            name: f.name.clone(),
            parent: Some(f.parent.clone()),
            translation: ctx.vec3(&f.translation, &format!("{p}.translation")),
            rotation: ctx.rotation(&f.rotation, &format!("{p}.rotation")),
            joint: Joint::Fixed,
            path: format!("{p}.name"),
        });
    }
    let frames = sort_frames(decls, &mut ctx);
    let lookup = |ctx: &mut Ctx, name: &str, path: String| -> FrameId {
        match frames.iter().position(|f| f.name == name) {
            Some(i) => FrameId(i),
            None => {
                ctx.error(
                    ModelError::at(path, format!("no frame named `{name}`"))
                        .expected("the name of a frame declared in the model"),
                );
                FrameId(usize::MAX)
            }
        }
    };

    let mut structures = Vec::new();
    for (i, Pending { name, rev: (r, mut seg), pri }) in pending.into_iter().enumerate() {
        let fp = format!("structures[{i}].revolute.frames");
        seg.base = lookup(&mut ctx, &r.frames.base, format!("{fp}.base"));
        seg.joint = lookup(&mut ctx, &r.frames.joint, format!("{fp}.joint"));
        seg.tip = lookup(&mut ctx, &r.frames.tip, format!("{fp}.tip"));
        seg.cylinder_frame = lookup(&mut ctx, &r.frames.cylinder, format!("{fp}.cylinder"));
        seg.rod_frame = lookup(&mut ctx, &r.frames.rod, format!("{fp}.rod"));
        let prismatic = pri.map(|(m, mut ps)| {
            let fp = format!("structures[{i}].prismatic.frames");
            ps.cylinder_frame = lookup(&mut ctx, &m.frames.cylinder, format!("{fp}.cylinder"));
            ps.rod_frame = lookup(&mut ctx, &m.frames.rod, format!("{fp}.rod"));
            ps
        });
        structures.push(Structure { name, revolute: seg, prismatic });
    }

    let mut bodies = Vec::new();
    for (i, b) in file.bodies.iter().enumerate() {
        let p = format!("bodies[{i}]");
        let frame = lookup(&mut ctx, &b.frame, format!("{p}.frame"));
        let mass = ctx.positive(&b.mass, &format!("{p}.mass"), "mass");
        let com = ctx.vec3(&b.com, &format!("{p}.com"));
        let inertia = ctx.mat3(&b.inertia, &format!("{p}.inertia"));
        check_inertia(&inertia, &format!("{p}.inertia"), &mut ctx);
        bodies.push(Body { name: b.name.clone(), frame, mass, com, inertia });
    }
    let end_effector = lookup(&mut ctx, &file.end_effector, "end_effector".into());
    if file.structures.is_empty() {
        ctx.error(
            ModelError::at("structures", "the model has no structure").expected("at least one structure"),
        );
    }

    let hydraulics = file.hydraulics.as_ref().map(|h| Hydraulics {
        supply_pressure: ctx.positive(&h.supply_pressure, "hydraulics.supply_pressure", "pressure"),
        return_pressure: ctx.num(&h.return_pressure, "hydraulics.return_pressure"),
        bulk_modulus: ctx.positive(&h.bulk_modulus, "hydraulics.bulk_modulus", "bulk modulus"),
        valve_nominal_pressure_drop: ctx.positive(
            &h.valve_nominal_pressure_drop,
            "hydraulics.valve_nominal_pressure_drop",
            "pressure drop",
        ),
        valve_bandwidth: ctx.positive(&h.valve_bandwidth, "hydraulics.valve_bandwidth", "bandwidth"),
        valve_damping: ctx.positive(&h.valve_damping, "hydraulics.valve_damping", "damping ratio"),
    });
    let mut reference_motion = Vec::new();
    for (i, m) in file.reference_motion.iter().enumerate() {
        let p = format!("reference_motion[{i}]");
        let amplitude = ctx.num(&m.amplitude, &format!("{p}.amplitude"));
        let frequency = ctx.num(&m.frequency, &format!("{p}.frequency"));
        match coordinates.iter().position(|c| c.name == m.coordinate) {
            Some(coordinate) => reference_motion.push(Sinusoid { coordinate, amplitude, frequency }),
            None => {
                let known: Vec<&str> = coordinates.iter().map(|c| c.name.as_str()).collect();
                ctx.error(
                    ModelError::at(
                        format!("{p}.coordinate"),
                        format!("no coordinate named `{}`", m.coordinate),
                    )
                    .expected(format!("one of: {}", known.join(", "))),
                );
            }
        }
    }

    if !ctx.errors.is_empty() {
        let mut errors = ctx.errors;
        let locator = super::locate::Locator::new(text);
        for e in &mut errors {
            e.file = file_name.to_string();
            if let Some((line, col)) = locator.find(&e.path) {
                e.line = Some(line);
                e.column = Some(col);
            }
        }
        return Err(ModelErrors(errors));
    }
    let mut model = Model {
        name: file.name,
        fingerprint: 0,
        gravity,
        frames,
        bodies,
        cylinders,
        structures,
        coordinates,
        var_count,
        end_effector,
        hydraulics,
        reference_motion,
    };
    model.fingerprint = fingerprint(&model);
    Ok(model)
}

/// Checks symmetry, positive definiteness and the triangle inequality of principal moments.
fn check_inertia(m: &Matrix3<f64>, path: &str, ctx: &mut Ctx) {
    if !m.iter().all(|v| v.is_finite()) {
        return;
    }
    let asym = (m - m.transpose()).abs().max();
    if asym > 1e-9 * m.abs().max().max(1.0) {
        ctx.error(
            ModelError::at(path, format!("inertia tensor is not symmetric (largest difference {asym:.3e})"))
                .expected("a symmetric 3×3 tensor"),
        );
        return;
    }
    let eig = m.symmetric_eigenvalues();
    let (a, b, c) = (eig[0], eig[1], eig[2]);
    if a <= 0.0 || b <= 0.0 || c <= 0.0 {
        ctx.error(
            ModelError::at(
                path,
                format!("inertia tensor is not positive definite (principal moments {a:.6}, {b:.6}, {c:.6})"),
            )
            .expected("positive principal moments"),
        );
    } else {
        let tol = 1e-9 * (a + b + c);
        if a > b + c + tol || b > a + c + tol || c > a + b + tol {
            ctx.error(
                ModelError::at(
                    path,
                    format!("principal moments {a:.6}, {b:.6}, {c:.6} violate the triangle inequality"),
                )
                .expected("each principal moment at most the sum of the other two"),
            );
        }
    }
}

/// Sorts declared frames parents-first (stable in declaration order) and reports duplicate,
/// undefined and cyclic parents.
fn sort_frames(decls: Vec<Decl>, ctx: &mut Ctx) -> Vec<Frame> {
    let mut seen = HashMap::new();
    let mut unique = Vec::new();
    for d in decls {
        if d.name == "W" || d.name == "world" {
            ctx.error(
                ModelError::at(&d.path, format!("`{}` is the world frame's name", d.name))
                    .expected("another frame name"),
            );
            continue;
        }
        if seen.insert(d.name.clone(), d.path.clone()).is_some() {
            ctx.error(
                ModelError::at(
                    &d.path,
                    format!("frame `{}` is declared twice (first at {})", d.name, seen[&d.name]),
                )
                .expected("unique frame names"),
            );
            continue;
        }
        unique.push(d);
    }
    let mut out: Vec<Frame> = Vec::new();
    let mut placed: HashMap<String, usize> = HashMap::new();
    let mut remaining = unique;
    loop {
        let before = remaining.len();
        let mut rest = Vec::new();
        for d in remaining {
            let parent = match &d.parent {
                None => Some(None),
                Some(p) => placed.get(p).map(|&i| Some(FrameId(i))),
            };
            match parent {
                Some(parent) => {
                    placed.insert(d.name.clone(), out.len());
                    out.push(Frame {
                        name: d.name,
                        parent,
                        translation: d.translation,
                        rotation: d.rotation,
                        joint: d.joint,
                    });
                }
                None => rest.push(d),
            }
        }
        if rest.is_empty() {
            break;
        }
        if rest.len() == before {
            let names: Vec<String> = rest.iter().map(|d| d.name.clone()).collect();
            for d in rest {
                let parent = d.parent.clone().unwrap_or_default();
                let msg = if names.contains(&parent) {
                    format!("frame `{}` is part of a cycle of parents ({})", d.name, names.join(" → "))
                } else {
                    format!("frame `{}` has an undefined parent `{parent}`", d.name)
                };
                ctx.error(
                    ModelError::at(&d.path, msg)
                        .expected("a parent frame declared in the model, without cycles"),
                );
            }
            break;
        }
        remaining = rest;
    }
    out
}

/// FNV-1a over everything numeric and every name: equal for files that differ only in
/// comments, layout or how a number is written.
fn fingerprint(m: &Model) -> u64 {
    struct H(u64);
    impl H {
        fn bytes(&mut self, b: &[u8]) {
            for &x in b {
                self.0 ^= u64::from(x);
                self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
            }
        }
        fn f(&mut self, v: f64) {
            self.bytes(&v.to_bits().to_le_bytes());
        }
        fn s(&mut self, s: &str) {
            self.bytes(&(s.len() as u64).to_le_bytes());
            self.bytes(s.as_bytes());
        }
        fn n(&mut self, v: usize) {
            self.bytes(&(v as u64).to_le_bytes());
        }
    }
    let mut h = H(0xcbf2_9ce4_8422_2325);
    h.s(&m.name);
    m.gravity.iter().for_each(|&v| h.f(v));
    for f in &m.frames {
        h.s(&f.name);
        h.n(f.parent.map_or(usize::MAX, |p| p.0));
        f.translation.iter().chain(f.rotation.iter()).for_each(|&v| h.f(v));
        match f.joint {
            Joint::Fixed => h.n(0),
            Joint::Revolute(v) => h.n(1 + 2 * v.0),
            Joint::Prismatic(v) => h.n(2 + 2 * v.0),
        }
    }
    for b in &m.bodies {
        h.s(&b.name);
        h.n(b.frame.0);
        h.f(b.mass);
        b.com.iter().chain(b.inertia.iter()).for_each(|&v| h.f(v));
    }
    for c in &m.cylinders {
        h.s(&c.name);
        [c.bore, c.rod, c.stroke].iter().for_each(|&v| h.f(v));
    }
    for s in &m.structures {
        let r = &s.revolute;
        h.n(r.coordinate);
        h.n(r.cylinder);
        [r.offset, r.sign, r.pivot_to_joint, r.joint_to_tip, r.dead_length, r.rod_offset]
            .iter()
            .for_each(|&v| h.f(v));
        if let Some(p) = &s.prismatic {
            h.n(p.coordinate);
            h.n(p.cylinder);
        }
    }
    for c in &m.coordinates {
        h.s(&c.name);
        h.f(c.home);
    }
    h.n(m.end_effector.0);
    h.0
}
