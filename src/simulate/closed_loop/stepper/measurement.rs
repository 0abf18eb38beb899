//! The controller's measurement vector filled from a state: the one place that knows its slots
//! by name, for the closed loop ([`super::ClosedLoop::observe`], with or without noise) and the
//! FMU's controller (a measured state given as inputs, noise-free).

use std::ops::Range;
use vdcgen_codegen::control::layout::{ControlLayout, Group};

/// The measurement slots of a controller layout ([`Group::Measurement`]), looked up once (by
/// name they cost a search per tick).
#[derive(Debug, Clone)]
pub struct MeasurementSlots {
    theta: Range<usize>,
    theta_dot: Range<usize>,
    rate_measured: Range<usize>,
    pa: Range<usize>,
    pb: Range<usize>,
    supply: Range<usize>,
    ret: Range<usize>,
    len: usize,
}

impl MeasurementSlots {
    /// The slots of `layout`.
    pub fn new(layout: &ControlLayout) -> Self {
        let r = |name: &str| layout.range(Group::Measurement, name);
        MeasurementSlots {
            theta: r("theta"),
            theta_dot: r("theta_dot"),
            rate_measured: r("theta_dot_measured"),
            pa: r("pressure_a"),
            pb: r("pressure_b"),
            supply: r("supply_pressure"),
            ret: r("return_pressure"),
            len: layout.len(Group::Measurement),
        }
    }

    /// The measurement's length.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether the measurement has no slots.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Whether the layout measures the supply and return pressures.
    pub fn has_supply(&self) -> bool {
        !self.supply.is_empty()
    }

    /// Writes a measurement into `m` ([`MeasurementSlots::len`] values): θ and θ̇ as given, the
    /// chamber pressures `pa`, `pb` of the controlled cylinders (the first of each), supply and
    /// return pressure, and the flag that says θ̇ is measured (`rate_measured`: the controller
    /// takes θ̇ as given; false: it differences its filtered θ, as under the published noise).
    /// A noise-free measurement of a state is this with the state's values and the flag on.
    #[allow(clippy::too_many_arguments)]
    pub fn write(
        &self,
        m: &mut [f64],
        theta: &[f64],
        theta_dot: &[f64],
        pa: &[f64],
        pb: &[f64],
        supply_return: (f64, f64),
        rate_measured: bool,
    ) {
        m[self.theta.clone()].copy_from_slice(theta);
        m[self.theta_dot.clone()].copy_from_slice(theta_dot);
        m[self.pa.clone()].copy_from_slice(&pa[..self.pa.len()]);
        m[self.pb.clone()].copy_from_slice(&pb[..self.pb.len()]);
        if self.has_supply() {
            m[self.supply.start] = supply_return.0;
            m[self.ret.start] = supply_return.1;
        }
        if !self.rate_measured.is_empty() {
            m[self.rate_measured.start] = if rate_measured { 1.0 } else { 0.0 };
        }
    }
}
