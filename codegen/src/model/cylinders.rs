//! The hydraulic data: cylinders (with the triangle lengths of a revolute segment's cylinder),
//! which segment each one drives, and the supply.

use super::context::Ctx;
use super::error::ModelError;
use super::names::NameSet;
use super::schema;
use super::show::shown;
use super::suggest::one_of;
use super::{Cylinder, Hydraulics};

/// Most identical cylinders one entry may group: excavators and loaders pair two, the largest
/// mining shovels three; beyond eight a number is more likely a slip than a machine.
const MAX_COUNT: u32 = 8;

/// The cylinders as read, and the segments that claimed them so far.
pub(super) struct Cylinders {
    /// The cylinders in model order.
    pub(super) list: Vec<Cylinder>,
    /// Per cylinder, `dead_length` when given (only a revolute segment's cylinder has one).
    dead_lengths: Vec<Option<f64>>,
    /// Per cylinder, `rod_offset` when given (only a revolute segment's cylinder has one).
    rod_offsets: Vec<Option<f64>>,
    /// Per cylinder, the segment fields that name it, in order.
    uses: Vec<Vec<String>>,
    /// A segment named a cylinder that does not exist.
    unknown: bool,
}

impl Cylinders {
    /// Reads and checks `cylinders:`.
    pub(super) fn read(file: &[schema::Cylinder], ctx: &mut Ctx) -> Cylinders {
        let mut names = NameSet::new("cylinder");
        let mut list = Vec::new();
        let mut dead_lengths = Vec::new();
        let mut rod_offsets = Vec::new();
        for (i, c) in file.iter().enumerate() {
            let p = format!("cylinders[{i}]");
            names.add(ctx, &c.name, &format!("{p}.name"));
            let bore = ctx.positive(&c.bore, &format!("{p}.bore"), "bore");
            let rod = ctx.positive(&c.rod, &format!("{p}.rod"), "rod diameter");
            let stroke = ctx.positive(&c.stroke, &format!("{p}.stroke"), "stroke");
            if rod >= bore && rod > 0.0 && bore > 0.0 {
                ctx.error(
                    ModelError::at(
                        format!("{p}.rod"),
                        format!("rod diameter {rod} m is not smaller than the bore {bore} m"),
                    )
                    .expected("rod < bore (the annulus area would be zero or negative)"),
                );
            }
            let dead_length =
                c.dead_length.as_ref().map(|v| ctx.positive(v, &format!("{p}.dead_length"), "dead length"));
            let rod_offset = c.rod_offset.as_ref().map(|v| ctx.num(v, &format!("{p}.rod_offset")));
            if let Some(ro) = rod_offset.filter(|v| v.is_finite()) {
                let dl = dead_length.unwrap_or(f64::NAN);
                if ro < 0.0 || (dl > 0.0 && ro >= dl) {
                    let upper = if dl > 0.0 { format!("{dl}") } else { "dead_length".into() };
                    ctx.error(
                        ModelError::at(
                            format!("{p}.rod_offset"),
                            format!("rod offset {ro} m is not inside [0, {upper}) m"),
                        )
                        .expected(
                            "0 ≤ rod_offset < dead_length: the rod frame lies between the cylinder pivot and the \
                             rod tip at zero stroke",
                        ),
                    );
                }
            }
            dead_lengths.push(dead_length);
            rod_offsets.push(rod_offset);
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
            // Plant data for the controller and the closed-loop simulation (vdc-control.md §3.3, §3.4).
            let leakage =
                c.leakage.as_ref().map(|v| super::controller::read::leakage(ctx, v, &format!("{p}.leakage")));
            let friction = c
                .friction
                .as_ref()
                .map(|f| super::controller::read::friction(ctx, f, &format!("{p}.friction")));
            let count = match c.count {
                None => 1,
                Some(n @ 1..=MAX_COUNT) => n,
                Some(n) => {
                    ctx.error(
                        ModelError::at(
                            format!("{p}.count"),
                            format!("count {n} is outside 1 to {MAX_COUNT}"),
                        )
                        .expected(format!("1 to {MAX_COUNT} identical cylinders on one valve")),
                    );
                    1
                }
            };
            list.push(
                Cylinder {
                    name: c.name.clone(),
                    count,
                    bore,
                    rod,
                    stroke,
                    hose_volumes,
                    valve_nominal_flow,
                    leakage,
                    friction,
                }
                .grouped(),
            );
        }
        Cylinders { list, dead_lengths, rod_offsets, uses: vec![Vec::new(); file.len()], unknown: false }
    }

    /// The cylinder the segment field `path` names, claimed for that segment; `None` (reported)
    /// when there is no such cylinder or another segment claimed it first (the second user gets
    /// no cylinder: its checks would only repeat the error).
    pub(super) fn claim(&mut self, ctx: &mut Ctx, name: &str, path: String) -> Option<usize> {
        let Some(i) = self.list.iter().position(|c| c.name == name) else {
            self.unknown = true;
            let known: Vec<&str> = self.list.iter().map(|c| c.name.as_str()).collect();
            ctx.error(
                ModelError::at(path, format!("no cylinder named `{}`", shown(name)))
                    .expected(one_of(name, &known)),
            );
            return None;
        };
        if let Some(first) = self.uses[i].first().cloned() {
            ctx.error(
                ModelError::at(
                    &path,
                    format!(
                        "cylinder `{}` already drives the segment at {} ({first})",
                        shown(name),
                        ctx.line_of(&first)
                    ),
                )
                .expected("a cylinder of its own for every segment"),
            );
        }
        let again = !self.uses[i].is_empty();
        self.uses[i].push(path);
        (!again).then_some(i)
    }

    /// Dead length and rod offset of cylinder `c`, which drives a revolute segment: the dead
    /// length is required (NaN, reported, when missing), the rod offset defaults to 0.
    pub(super) fn triangle_lengths(&self, ctx: &mut Ctx, c: usize) -> (f64, f64) {
        let dl = match self.dead_lengths[c] {
            Some(v) => v,
            None => {
                ctx.error(
                    ModelError::at(
                        format!("cylinders[{c}].dead_length"),
                        format!(
                            "cylinder `{}` drives a revolute segment but has no dead length",
                            shown(&self.list[c].name)
                        ),
                    )
                    .expected("`dead_length`: pivot to rod-tip pivot at zero stroke, m"),
                );
                f64::NAN
            }
        };
        (dl, self.rod_offsets[c].unwrap_or(0.0))
    }

    /// Reports triangle lengths given to cylinder `c`, which drives a prismatic segment.
    pub(super) fn refuse_triangle_lengths(&self, ctx: &mut Ctx, c: usize) {
        for (given, field) in
            [(self.dead_lengths[c].is_some(), "dead_length"), (self.rod_offsets[c].is_some(), "rod_offset")]
        {
            if given {
                ctx.error(
                    ModelError::at(
                        format!("cylinders[{c}].{field}"),
                        format!(
                            "cylinder `{}` drives a prismatic segment, which has no triangle: its `{field}` \
                             would be ignored",
                            shown(&self.list[c].name)
                        ),
                    )
                    .expected("`dead_length` and `rod_offset` only on a revolute segment's cylinder"),
                );
            }
        }
    }

    /// Reports every cylinder no segment named (unless a segment named an unknown one: the
    /// cylinder it meant would only be reported as unused).
    pub(super) fn report_unused(&self, ctx: &mut Ctx) {
        for (i, uses) in self.uses.iter().enumerate() {
            if uses.is_empty() && !self.unknown {
                ctx.error(
                    ModelError::at(
                        format!("cylinders[{i}].name"),
                        format!("cylinder `{}` drives no segment", shown(&self.list[i].name)),
                    )
                    .expected(
                        "every cylinder named by one segment's `cylinder:` (its force would be reported as 0)",
                    ),
                );
            }
        }
    }
}

/// Reads and checks `hydraulics:`, when given.
pub(super) fn hydraulics(h: &Option<schema::Hydraulics>, ctx: &mut Ctx) -> Option<Hydraulics> {
    h.as_ref().map(|h| {
        let supply_pressure = ctx.positive(&h.supply_pressure, "hydraulics.supply_pressure", "pressure");
        let return_pressure = ctx.num(&h.return_pressure, "hydraulics.return_pressure");
        if return_pressure < 0.0 || return_pressure >= supply_pressure {
            ctx.error(
                ModelError::at(
                    "hydraulics.return_pressure",
                    format!(
                        "return pressure {return_pressure} Pa is not inside [0, supply pressure {supply_pressure} Pa)"
                    ),
                )
                .expected("0 ≤ return_pressure < supply_pressure"),
            );
        }
        Hydraulics {
            supply_pressure,
            return_pressure,
            bulk_modulus: ctx.positive(&h.bulk_modulus, "hydraulics.bulk_modulus", "bulk modulus"),
            valve_nominal_pressure_drop: ctx.positive(
                &h.valve_nominal_pressure_drop,
                "hydraulics.valve_nominal_pressure_drop",
                "pressure drop",
            ),
            valve_bandwidth: ctx.positive(&h.valve_bandwidth, "hydraulics.valve_bandwidth", "bandwidth"),
            valve_damping: ctx.positive(&h.valve_damping, "hydraulics.valve_damping", "damping ratio"),
        }
    })
}
