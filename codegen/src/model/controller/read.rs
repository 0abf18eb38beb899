//! Reading and checking the `controller:` section and the cylinders' `leakage` and `friction`:
//! positive gains and sample time, filter cutoffs below the Nyquist frequency, bounds in order
//! with the initial estimate inside them, names of bodies, cylinders and coordinates that exist.
//!
//! Like the rest of the model, every problem is reported at its field path and resolution goes
//! on; the values returned then are only placeholders (the model is not built).

use super::{
    body_parameters, friction_parameters, hydraulic_data_complete, hydraulic_parameters, valve_parameters,
    Adaptive, BodyControl, ControllerSpec, Friction, RequiredAcceleration, FRICTION_LOWER,
    FRICTION_PARAMETERS, FRICTION_RATE, FRICTION_UPPER, HYDRAULIC_BOUNDS, HYDRAULIC_PARAMETERS,
    HYDRAULIC_RATE, VALVE_BOUNDS, VALVE_PARAMETERS,
};
use crate::inertial::VDC_PARAMETERS;
use crate::model::context::Ctx;
use crate::model::error::ModelError;
use crate::model::schema::{self, Cutoff, JointGain, Num, PerItem};
use crate::model::show::shown;
use crate::model::suggest::one_of;
use crate::model::{Body, Coordinate, Cylinder, Hydraulics};

/// The parts of the model the controller's data are derived from and refer to.
pub(in crate::model) struct Parts<'a> {
    /// The bodies as resolved (`None`: reported).
    pub(in crate::model) bodies: &'a [Option<Body>],
    /// The bodies' names, as written.
    pub(in crate::model) body_names: Vec<&'a str>,
    /// The cylinders.
    pub(in crate::model) cylinders: &'a [Cylinder],
    /// The supply and oil data.
    pub(in crate::model) hydraulics: Option<&'a Hydraulics>,
    /// The coordinates.
    pub(in crate::model) coordinates: &'a [Coordinate],
}

/// A cylinder's `leakage`: c_l ≥ 0, m³/(s·Pa).
pub(in crate::model) fn leakage(ctx: &mut Ctx, n: &Num, path: &str) -> f64 {
    let v = ctx.num(n, path);
    non_negative(ctx, v, path, "leakage coefficient", "a leakage coefficient c_l ≥ 0, m³/(s·Pa)");
    v
}

/// A cylinder's `friction` (vdc-control.md §3.4): forces and coefficients ≥ 0 (the signs are in
/// the regressor), positive model constants.
pub(in crate::model) fn friction(ctx: &mut Ctx, f: &schema::CylinderFriction, path: &str) -> Friction {
    let pair = |ctx: &mut Ctx, v: &Option<[Num; 2]>, field: &str, what: &str| -> [f64; 2] {
        let Some([a, b]) = v else { return [0.0; 2] };
        let mut out = [0.0; 2];
        for (k, (n, side)) in [(a, "extending"), (b, "retracting")].into_iter().enumerate() {
            let p = format!("{path}.{field}[{k}]");
            out[k] = ctx.num(n, &p);
            non_negative(
                ctx,
                out[k],
                &p,
                &format!("{what} ({side})"),
                &format!("a {what} ≥ 0 (its sign is in the regressor)"),
            );
        }
        out
    };
    let coulomb = pair(ctx, &f.coulomb, "coulomb", "Coulomb force");
    let viscous = pair(ctx, &f.viscous, "viscous", "viscous coefficient");
    let stat = pair(ctx, &f.static_, "static", "static force");
    let stiffness = f.stiffness.as_ref().map_or(0.0, |n| ctx.num(n, &format!("{path}.stiffness")));
    let constant = |ctx: &mut Ctx, v: &Option<Num>, field: &str, what: &str, default: f64| {
        v.as_ref().map_or(default, |n| ctx.positive(n, &format!("{path}.{field}"), what))
    };
    Friction {
        parameters: [coulomb[0], coulomb[1], stiffness, viscous[0], viscous[1], stat[0], stat[1]],
        bristle: constant(ctx, &f.bristle, "bristle", "bristle deflection", Friction::BRISTLE),
        standstill: constant(ctx, &f.standstill, "standstill", "standstill sharpness", Friction::STANDSTILL),
        softening: f.softening.as_ref().map_or(Friction::SOFTENING, |n| {
            let p = format!("{path}.softening");
            let v = ctx.num(n, &p);
            non_negative(ctx, v, &p, "softening", "a softening δ ≥ 0, 1/N");
            v
        }),
        viscous_scale: constant(
            ctx,
            &f.viscous_scale,
            "viscous_scale",
            "viscous scale",
            Friction::VISCOUS_SCALE,
        ),
        standstill_filter: constant(
            ctx,
            &f.standstill_filter,
            "standstill_filter",
            "filter rate",
            Friction::STANDSTILL_FILTER,
        ),
    }
}

/// A number as messages show it: plain, or in exponent form when very small or large.
fn text(v: f64) -> String {
    if v != 0.0 && !(1e-4..1e9).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// Reports a finite `v < 0`.
fn non_negative(ctx: &mut Ctx, v: f64, path: &str, what: &str, expected: &str) {
    if v.is_finite() && v < 0.0 {
        ctx.error(
            ModelError::at(path, format!("{what} must not be negative, found {}", text(v)))
                .expected(expected),
        );
    }
}

/// Reports a finite `v ≤ 0`.
fn positive(ctx: &mut Ctx, v: f64, path: &str, what: &str) {
    if v.is_finite() && v <= 0.0 {
        ctx.error(
            ModelError::at(path, format!("{what} must be positive, found {}", text(v)))
                .expected(format!("a {what} > 0")),
        );
    }
}

/// One number for all `N` elements, or a list of `N` (elements at `path[k]`).
fn per_item<const N: usize>(ctx: &mut Ctx, item: &PerItem, path: &str) -> [f64; N] {
    match item {
        PerItem::One(n) => [ctx.num(n, path); N],
        PerItem::Many(list) if list.len() == N => {
            std::array::from_fn(|k| ctx.num(&list[k], &format!("{path}[{k}]")))
        }
        PerItem::Many(list) => {
            ctx.error(
                ModelError::at(path, format!("wrong number of elements: found {}", list.len()))
                    .expected(format!("one number for all, or a list of {N}")),
            );
            [f64::NAN; N]
        }
    }
}

/// Where element `k` of a value read by [`per_item`] is (the whole field for one number).
fn element(item: Option<&PerItem>, path: &str, k: usize) -> String {
    match item {
        Some(PerItem::Many(_)) => format!("{path}[{k}]"),
        _ => path.to_string(),
    }
}

/// The factors `[lower, upper]` of a `bounds:` field (elements at `path[0]`, `path[1]`),
/// reported where some lower is above its upper.
fn bounds<const N: usize>(ctx: &mut Ctx, b: &[PerItem; 2], path: &str) -> [[f64; N]; 2] {
    let lo = per_item::<N>(ctx, &b[0], &format!("{path}[0]"));
    let hi = per_item::<N>(ctx, &b[1], &format!("{path}[1]"));
    if let Some(k) = (0..N).find(|&k| lo[k] > hi[k]) {
        let at = if matches!(b[0], PerItem::Many(_)) || matches!(b[1], PerItem::Many(_)) {
            format!(" (element {k})")
        } else {
            String::new()
        };
        ctx.error(
            ModelError::at(path, format!("bounds [{}, {}]{at} are in the wrong order", lo[k], hi[k]))
                .expected("`[lower, upper]` with lower ≤ upper"),
        );
    }
    [lo, hi]
}

/// Reports the first element of `initial` outside `[lo, hi]` that is not frozen (`frozen[k]`:
/// equal bounds or a true value of 0, where the estimate is its bound whatever `initial` says).
#[allow(clippy::too_many_arguments)]
fn check_inside<const N: usize>(
    ctx: &mut Ctx,
    initial: &[f64; N],
    lo: &[f64; N],
    hi: &[f64; N],
    frozen: impl Fn(usize) -> bool,
    path: &str,
    what: &str,
    names: &[&str; N],
    expected: &str,
) {
    let outside =
        (0..N).find(|&k| !frozen(k) && lo[k] <= hi[k] && !(lo[k] <= initial[k] && initial[k] <= hi[k]));
    if let Some(k) = outside {
        ctx.error(
            ModelError::at(
                path,
                format!(
                    "the initial {what} {} of `{}` is outside its bounds [{}, {}]",
                    text(initial[k]),
                    names[k],
                    text(lo[k]),
                    text(hi[k])
                ),
            )
            .expected(expected),
        );
    }
}

/// What an initial factor outside its bounds should be instead.
const FACTOR_INSIDE: &str =
    "an initial factor inside `bounds` (a frozen parameter, with equal bounds or a true \
                             value of 0, is clamped to its bound)";

/// Names of the 13 body parameters (vdc-control.md §5).
const BODY_NAMES: [&str; VDC_PARAMETERS] =
    ["m", "m·rx", "m·ry", "m·rz", "m·rx²", "m·ry²", "m·rz²", "θ8", "θ9", "θ10", "Ixx", "Iyy", "Izz"];
/// Names of θ_d.
const HYDRAULIC_NAMES: [&str; HYDRAULIC_PARAMETERS] = ["1/β", "Aa", "Ab", "c_l"];
/// Names of θ_v.
const VALVE_NAMES: [&str; VALVE_PARAMETERS] = ["cp1", "cn1", "cp2", "cn2"];
/// Names of θ_f.
const FRICTION_NAMES: [&str; FRICTION_PARAMETERS] = ["F_C+", "F_C−", "k0", "b+", "b−", "F_S+", "F_S−"];

/// A filter cutoff: positive and below the Nyquist frequency `1/(2T)`.
fn cutoff(ctx: &mut Ctx, n: &Num, path: &str, sample_time: f64) -> f64 {
    let f = ctx.positive(n, path, "cutoff frequency");
    let nyquist = 0.5 / sample_time;
    if f.is_finite() && nyquist.is_finite() && f > 0.0 && f >= nyquist {
        ctx.error(
            ModelError::at(
                path,
                format!("cutoff {f} Hz is not below the Nyquist frequency 1/(2T) = {nyquist} Hz"),
            )
            .expected(format!("0 < cutoff < {nyquist} Hz (a Tustin filter cannot pass more)")),
        );
    }
    f
}

/// The bodies' common fields, as read and checked once.
struct BodyFields {
    gain: [f64; 6],
    rate: [f64; VDC_PARAMETERS],
    bounds: [[f64; VDC_PARAMETERS]; 2],
    initial: [f64; VDC_PARAMETERS],
}

/// A body mapping's `gain`, `rate`, `bounds` and `initial` as written.
type BodyFieldsFile<'a> =
    (&'a Option<PerItem>, &'a Option<PerItem>, &'a Option<[PerItem; 2]>, &'a Option<PerItem>);

/// Reads gain, rate, bounds and initial where given (`path`: the mapping), else `base`.
fn body_fields(ctx: &mut Ctx, base: &BodyFields, f: BodyFieldsFile<'_>, path: &str) -> BodyFields {
    let (gain, rate, b, initial) = f;
    let gain = gain.as_ref().map_or(base.gain, |g| {
        let p = format!("{path}.gain");
        let v = per_item::<6>(ctx, g, &p);
        if let Some(k) = (0..6).find(|&k| v[k].is_finite() && v[k] <= 0.0) {
            positive(ctx, v[k], &element(Some(g), &p, k), "gain");
        }
        v
    });
    let rate = rate.as_ref().map_or(base.rate, |r| {
        let p = format!("{path}.rate");
        let v = per_item::<VDC_PARAMETERS>(ctx, r, &p);
        if let Some(k) = (0..VDC_PARAMETERS).find(|&k| v[k] < 0.0) {
            non_negative(
                ctx,
                v[k],
                &element(Some(r), &p, k),
                "adaptation rate",
                "a rate ≥ 0 (0 freezes the estimate)",
            );
        }
        v
    });
    let bounds =
        b.as_ref().map_or(base.bounds, |b| bounds::<VDC_PARAMETERS>(ctx, b, &format!("{path}.bounds")));
    let initial = initial
        .as_ref()
        .map_or(base.initial, |i| per_item::<VDC_PARAMETERS>(ctx, i, &format!("{path}.initial")));
    BodyFields { gain, rate, bounds, initial }
}

/// The path to blame for an initial value outside bounds: the initial value if given here,
/// else the bounds if given here, else the initial value's default place.
fn blame(given: &[(bool, String)], fallback: &str) -> String {
    given.iter().find(|(g, _)| *g).map_or(fallback.to_string(), |(_, p)| p.clone())
}

/// Reads and checks the `controller:` section over the model's defaults.
pub(in crate::model) fn controller(
    file: Option<&schema::Controller>,
    parts: &Parts,
    ctx: &mut Ctx,
) -> ControllerSpec {
    let bodies: Vec<Body> = parts.bodies.iter().flatten().cloned().collect();
    let mut spec =
        ControllerSpec::defaults_for(&bodies, parts.cylinders, parts.hydraulics, parts.coordinates.len());
    let Some(c) = file else { return spec };
    const P: &str = "controller";
    if let Some(t) = &c.sample_time {
        spec.sample_time = ctx.positive(t, &format!("{P}.sample_time"), "sample time");
    }
    let t = if spec.sample_time > 0.0 { spec.sample_time } else { f64::NAN };

    match &c.joint_gain {
        None => {}
        Some(JointGain::All(n)) => {
            let g = ctx.positive(n, &format!("{P}.joint_gain"), "gain");
            spec.joint_gain.iter_mut().for_each(|v| *v = g);
        }
        Some(JointGain::Named(map)) => {
            let known: Vec<&str> = parts.coordinates.iter().map(|c| c.name.as_str()).collect();
            for (name, n) in &map.0 {
                let p = format!("{P}.joint_gain.{name}");
                let g = ctx.positive(n, &p, "gain");
                match known.iter().position(|k| k == name) {
                    Some(i) => spec.joint_gain[i] = g,
                    None => ctx.error(
                        ModelError::at(&p, format!("no coordinate named `{}`", shown(name)))
                            .expected(one_of(name, &known)),
                    ),
                }
            }
        }
    }

    if let Some(cart) = &c.cartesian {
        if let Some(g) = &cart.gain {
            let p = format!("{P}.cartesian.gain");
            let v = per_item::<3>(ctx, g, &p);
            if let Some(k) = (0..3).find(|&k| v[k] <= 0.0) {
                positive(ctx, v[k], &element(Some(g), &p, k), "gain");
            }
            spec.cartesian.gain = v;
        }
        if let Some(axes) = &cart.axes {
            let p = format!("{P}.cartesian.axes");
            let mut set = [false; 3];
            for (k, a) in axes.iter().enumerate() {
                let pk = format!("{p}[{k}]");
                match ["x", "y", "z"].iter().position(|x| x == a) {
                    Some(i) if set[i] => ctx.error(
                        ModelError::at(&pk, format!("axis `{a}` is listed twice")).expected("each axis once"),
                    ),
                    Some(i) => set[i] = true,
                    None => ctx.error(
                        ModelError::at(&pk, format!("no world axis named `{}`", shown(a)))
                            .expected("one of `x`, `y`, `z` (the world axes)"),
                    ),
                }
            }
            if axes.is_empty() {
                ctx.error(
                    ModelError::at(&p, "no axis is controlled")
                        .expected("at least one of `x`, `y`, `z` (e.g. `[x, y]`)"),
                );
            }
            spec.cartesian.axes = set;
        }
        if let Some(d) = &cart.damping {
            let p = format!("{P}.cartesian.damping");
            let v = ctx.num(d, &p);
            non_negative(ctx, v, &p, "damping", "a damping μ ≥ 0, m (0: the pseudo-inverse)");
            spec.cartesian.damping = v;
        }
    }

    match &c.input_filter {
        None => {}
        Some(Cutoff::Off) => spec.input_filter = None,
        Some(Cutoff::Hz(n)) => spec.input_filter = Some(cutoff(ctx, n, &format!("{P}.input_filter"), t)),
    }
    match &c.required_acceleration {
        None => {}
        Some(schema::RequiredAcceleration::Analytic) => {
            spec.required_acceleration = RequiredAcceleration::Analytic
        }
        Some(schema::RequiredAcceleration::Difference(n)) => {
            spec.required_acceleration = RequiredAcceleration::Difference {
                cutoff: cutoff(ctx, n, &format!("{P}.required_acceleration.difference"), t),
            }
        }
    }
    if let Some(n) = &c.force_rate_filter {
        spec.force_rate_filter = cutoff(ctx, n, &format!("{P}.force_rate_filter"), t);
    }
    if let Some(a) = c.adapt {
        spec.adapt = a;
    }
    if let Some(b) = &c.bodies {
        read_bodies(ctx, b, parts, &mut spec);
    }
    if !c.cylinders.0.is_empty() {
        read_cylinders(ctx, &c.cylinders, parts, &mut spec);
    }
    spec
}

/// `controller.bodies`: the common fields and the overrides.
fn read_bodies(ctx: &mut Ctx, b: &schema::BodiesControl, parts: &Parts, spec: &mut ControllerSpec) {
    const P: &str = "controller.bodies";
    let published = BodyFields {
        gain: [super::BODY_GAIN; 6],
        rate: [super::BODY_RATE; VDC_PARAMETERS],
        bounds: [[super::BODY_BOUNDS[0]; VDC_PARAMETERS], [super::BODY_BOUNDS[1]; VDC_PARAMETERS]],
        initial: [super::BODY_INITIAL; VDC_PARAMETERS],
    };
    let common = body_fields(ctx, &published, (&b.gain, &b.rate, &b.bounds, &b.initial), P);
    let mut chosen: Vec<Option<(BodyFields, String)>> = (0..parts.body_names.len()).map(|_| None).collect();
    for (name, o) in &b.overrides.0 {
        let p = format!("{P}.overrides.{name}");
        let fields = body_fields(ctx, &common, (&o.gain, &o.rate, &o.bounds, &o.initial), &p);
        match parts.body_names.iter().position(|k| k == name) {
            Some(i) => {
                let at = blame(
                    &[
                        (o.initial.is_some(), format!("{p}.initial")),
                        (o.bounds.is_some(), format!("{p}.bounds")),
                    ],
                    &blame(&[(b.initial.is_some(), format!("{P}.initial"))], &format!("{P}.bounds")),
                );
                chosen[i] = Some((fields, at));
            }
            None => ctx.error(
                ModelError::at(&p, format!("no body named `{}`", shown(name)))
                    .expected(one_of(name, &parts.body_names)),
            ),
        }
    }
    let common_at = blame(&[(b.initial.is_some(), format!("{P}.initial"))], &format!("{P}.bounds"));
    // Bodies that failed to resolve have no control data: the model is not built then.
    let mut out = Vec::with_capacity(spec.bodies.len());
    for (i, body) in parts.bodies.iter().enumerate() {
        let Some(body) = body else { continue };
        let (f, at) = match &chosen[i] {
            Some((f, at)) => (f, at.as_str()),
            None => (&common, common_at.as_str()),
        };
        let truth = body_parameters(body);
        let [lo, hi] = &f.bounds;
        check_inside(
            ctx,
            &f.initial,
            lo,
            hi,
            |k| truth[k] == 0.0 || lo[k] == hi[k],
            at,
            "factor",
            &BODY_NAMES,
            FACTOR_INSIDE,
        );
        out.push(BodyControl {
            gain: f.gain,
            parameters: Adaptive::around(&truth, &f.initial, lo, hi, &f.rate),
        });
    }
    spec.bodies = out;
}

/// An `Adaptation` (`hydraulic:` or `valve:`) over its defaults: initial factor, bound factors
/// and rates, each checked.
fn adaptation<const N: usize>(
    ctx: &mut Ctx,
    a: Option<&schema::Adaptation>,
    path: &str,
    defaults: ([f64; N], [[f64; N]; 2], [f64; N]),
) -> ([f64; N], [[f64; N]; 2], [f64; N]) {
    let Some(a) = a else { return defaults };
    let initial = a.initial.as_ref().map_or(defaults.0, |i| {
        let p = format!("{path}.initial");
        let v = per_item::<N>(ctx, i, &p);
        if let Some(k) = (0..N).find(|&k| v[k] <= 0.0) {
            positive(ctx, v[k], &element(Some(i), &p, k), "initial factor");
        }
        v
    });
    let b = a.bounds.as_ref().map_or(defaults.1, |b| bounds::<N>(ctx, b, &format!("{path}.bounds")));
    let rate = rate::<N>(ctx, a.rate.as_ref(), &format!("{path}.rate"), defaults.2);
    (initial, b, rate)
}

/// Rates ≥ 0 where given.
fn rate<const N: usize>(ctx: &mut Ctx, r: Option<&PerItem>, path: &str, default: [f64; N]) -> [f64; N] {
    r.map_or(default, |r| {
        let v = per_item::<N>(ctx, r, path);
        if let Some(k) = (0..N).find(|&k| v[k] < 0.0) {
            non_negative(
                ctx,
                v[k],
                &element(Some(r), path, k),
                "adaptation rate",
                "a rate ≥ 0 (0 freezes the estimate)",
            );
        }
        v
    })
}

/// `controller.cylinders`: per cylinder by name; requires the model's hydraulic data.
fn read_cylinders(
    ctx: &mut Ctx,
    map: &schema::Named<schema::CylinderControl>,
    parts: &Parts,
    spec: &mut ControllerSpec,
) {
    const P: &str = "controller.cylinders";
    let hydraulics = match parts.hydraulics {
        Some(h) if hydraulic_data_complete(parts.cylinders, parts.hydraulics) => h,
        _ => {
            let mut missing = Vec::new();
            if parts.hydraulics.is_none() {
                missing.push("`hydraulics:`".to_string());
            }
            for c in parts.cylinders {
                for (absent, field) in [
                    (c.hose_volumes.is_none(), "hose_volumes"),
                    (c.valve_nominal_flow.is_none(), "valve_nominal_flow"),
                ] {
                    if absent {
                        missing.push(format!("`{field}` of cylinder `{}`", shown(&c.name)));
                    }
                }
            }
            ctx.error(
                ModelError::at(
                    P,
                    format!(
                        "actuator-level controller data need the model's hydraulic data, which lacks {}",
                        missing.join(", ")
                    ),
                )
                .expected(
                    "`hydraulics:` and every cylinder's `hose_volumes` and `valve_nominal_flow` (or no \
                     `controller.cylinders`)",
                ),
            );
            return;
        }
    };
    let known: Vec<&str> = parts.cylinders.iter().map(|c| c.name.as_str()).collect();
    for (name, cc) in &map.0 {
        let p = format!("{P}.{name}");
        let Some(i) = known.iter().position(|k| k == name) else {
            ctx.error(
                ModelError::at(&p, format!("no cylinder named `{}`", shown(name)))
                    .expected(one_of(name, &known)),
            );
            continue;
        };
        let cyl = &parts.cylinders[i];
        let Some(out) = spec.cylinders.get_mut(i) else { continue };
        if let Some(n) = &cc.position_gain {
            out.position_gain = ctx.positive(n, &format!("{p}.position_gain"), "position gain");
        }
        if let Some(n) = &cc.force_gain {
            out.force_gain = ctx.positive(n, &format!("{p}.force_gain"), "force gain");
        }

        // θ_d: factors of the true values (vdc-control.md §4).
        let hp = format!("{p}.hydraulic");
        let truth = hydraulic_parameters(cyl, hydraulics);
        let (initial, [lo, hi], r) = adaptation::<HYDRAULIC_PARAMETERS>(
            ctx,
            cc.hydraulic.as_ref(),
            &hp,
            ([1.0; HYDRAULIC_PARAMETERS], HYDRAULIC_BOUNDS, [HYDRAULIC_RATE; HYDRAULIC_PARAMETERS]),
        );
        let at = cc.hydraulic.as_ref().map_or(hp.clone(), |a| {
            blame(
                &[
                    (a.initial.is_some(), format!("{hp}.initial")),
                    (a.bounds.is_some(), format!("{hp}.bounds")),
                ],
                &hp,
            )
        });
        check_inside(
            ctx,
            &initial,
            &lo,
            &hi,
            |k| truth[k] == 0.0 || lo[k] == hi[k],
            &at,
            "factor",
            &HYDRAULIC_NAMES,
            FACTOR_INSIDE,
        );
        out.hydraulic = Adaptive::around(&truth, &initial, &lo, &hi, &r);

        // θ_v: the initial a factor of the true values, the bounds factors of the initial.
        let vp = format!("{p}.valve");
        let truth = valve_parameters(cyl, hydraulics);
        let (initial, [lo, hi], r) = adaptation::<VALVE_PARAMETERS>(
            ctx,
            cc.valve.as_ref(),
            &vp,
            (
                [1.0; VALVE_PARAMETERS],
                [[VALVE_BOUNDS[0]; VALVE_PARAMETERS], [VALVE_BOUNDS[1]; VALVE_PARAMETERS]],
                [HYDRAULIC_RATE; VALVE_PARAMETERS],
            ),
        );
        let start: [f64; VALVE_PARAMETERS] = std::array::from_fn(|k| initial[k] * truth[k]);
        let at = cc
            .valve
            .as_ref()
            .map_or(vp.clone(), |a| blame(&[(a.bounds.is_some(), format!("{vp}.bounds"))], &vp));
        let one = [1.0; VALVE_PARAMETERS];
        check_inside(
            ctx,
            &one,
            &lo,
            &hi,
            |k| lo[k] == hi[k],
            &at,
            "factor",
            &VALVE_NAMES,
            "valve bounds are factors of the initial estimate: `[lower, upper]` with lower ≤ 1 ≤ upper",
        );
        out.valve = Adaptive::around(&start, &one, &lo, &hi, &r);

        // θ_f: the initial a factor of the cylinder's friction, the bounds absolute.
        let fp = format!("{p}.friction");
        let plant = friction_parameters(cyl);
        let fa = cc.friction.as_ref();
        let factor = fa.and_then(|f| f.initial.as_ref()).map_or([1.0; FRICTION_PARAMETERS], |i| {
            let p = format!("{fp}.initial");
            let v = per_item::<FRICTION_PARAMETERS>(ctx, i, &p);
            if let Some(k) = (0..FRICTION_PARAMETERS).find(|&k| v[k] < 0.0) {
                non_negative(ctx, v[k], &element(Some(i), &p, k), "initial factor", "a factor ≥ 0");
            }
            v
        });
        let lo = fa
            .and_then(|f| f.lower.as_ref())
            .map_or(FRICTION_LOWER, |l| per_item(ctx, l, &format!("{fp}.lower")));
        let hi = fa
            .and_then(|f| f.upper.as_ref())
            .map_or(FRICTION_UPPER, |u| per_item(ctx, u, &format!("{fp}.upper")));
        if let Some(k) = (0..FRICTION_PARAMETERS).find(|&k| lo[k] > hi[k]) {
            let at = blame(
                &[
                    (fa.is_some_and(|f| f.upper.is_some()), format!("{fp}.upper")),
                    (fa.is_some_and(|f| f.lower.is_some()), format!("{fp}.lower")),
                ],
                &fp,
            );
            ctx.error(
                ModelError::at(
                    at,
                    format!(
                        "friction bounds of {} are in the wrong order: lower {} > upper {}",
                        FRICTION_NAMES[k], lo[k], hi[k]
                    ),
                )
                .expected("lower ≤ upper for every parameter"),
            );
        }
        let r = rate::<FRICTION_PARAMETERS>(
            ctx,
            fa.and_then(|f| f.rate.as_ref()),
            &format!("{fp}.rate"),
            [FRICTION_RATE; FRICTION_PARAMETERS],
        );
        let start: [f64; FRICTION_PARAMETERS] = std::array::from_fn(|k| factor[k] * plant[k]);
        let at = fa.map_or(format!("cylinders[{i}].friction"), |f| {
            blame(
                &[
                    (f.initial.is_some(), format!("{fp}.initial")),
                    (f.upper.is_some(), format!("{fp}.upper")),
                    (f.lower.is_some(), format!("{fp}.lower")),
                ],
                &fp,
            )
        });
        check_inside(
            ctx,
            &start,
            &lo,
            &hi,
            |k| lo[k] == hi[k],
            &at,
            "estimate",
            &FRICTION_NAMES,
            "an initial estimate (`initial` × the cylinder's friction) inside [`lower`, `upper`] (equal bounds \
             freeze a parameter at them)",
        );
        out.friction = Adaptive { initial: start, lower: lo, upper: hi, rate: r }.starting_at(&start);
        if let Some(fc) = cc.friction_compensation {
            out.friction_compensation = fc;
        }
    }
}
