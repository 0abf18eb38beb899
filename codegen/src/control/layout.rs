//! The flat layout of the controller's inputs and outputs: the one contract between the generic
//! controller ([`crate::eval::control`]) and the emitter.
//!
//! A tick reads four groups of numbers (config, state, measurement, reference) and writes two
//! (the next state, the command). Each group is a flat array; a [`Slot`] names a run of it,
//! with its shape (`[]` a scalar, `[n]`, `[n, m]` row-major) and a doc line with the unit. The
//! generated code makes one struct per group with one field per slot; the generic controller
//! keeps one `Vec<f64>` per group. Counts: `n` coordinates, `b` bodies, `c` cylinders, `h`
//! cylinders with actuator-level control (`c`, or 0 when the model lacks complete hydraulic
//! data), `d` drives.

use super::filter;
use crate::inertial::VDC_PARAMETERS;
use crate::model::{Adaptive, ControllerSpec, Model, RequiredAcceleration};

/// The groups of numbers a tick reads and writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Group {
    /// Gains, filter coefficients, bounds, rates, initial estimates (from the model's
    /// `controller:`): read only.
    Config,
    /// What a tick carries to the next: filters, histories, estimates, signals.
    State,
    /// Sensor values of this tick.
    Measurement,
    /// The desired motion of this tick.
    Reference,
    /// The tick's outputs to the actuators.
    Command,
}

impl Group {
    /// Every group, in the order of the traced inputs (config, state, measurement, reference)
    /// and then the command.
    pub const ALL: [Group; 5] =
        [Group::Config, Group::State, Group::Measurement, Group::Reference, Group::Command];

    fn index(self) -> usize {
        self as usize
    }
}

/// What the controller tracks (vdc-control.md §2.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Mode {
    /// Desired coordinates θ_d, θ̇_d, θ̈_d.
    Joint,
    /// Desired end-effector origin position, velocity and acceleration in world axes.
    Cartesian,
}

/// A named run of numbers in one group.
#[derive(Debug, Clone, PartialEq)]
pub struct Slot {
    /// The group it belongs to.
    pub group: Group,
    /// Its name: a Rust field name.
    pub name: &'static str,
    /// Its shape: `[]` a scalar, `[n]` a vector, `[n, m]` (or more) row-major.
    pub dims: Vec<usize>,
    /// Its first index within the group.
    pub offset: usize,
    /// One line saying what it holds, with the unit.
    pub doc: String,
}

impl Slot {
    /// Number of values.
    pub fn len(&self) -> usize {
        self.dims.iter().product()
    }

    /// Whether it holds no value (a per-cylinder slot of a model without actuator control).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The index range within the group.
    pub fn range(&self) -> std::ops::Range<usize> {
        self.offset..self.offset + self.len()
    }
}

/// The slots of every group for one model and mode.
#[derive(Debug, Clone, PartialEq)]
pub struct ControlLayout {
    /// The mode.
    pub mode: Mode,
    /// Whether dV_r/dt is the published filtered difference (state has its histories).
    pub difference: bool,
    /// Coordinates `n`.
    pub coordinates: usize,
    /// Bodies `b`.
    pub bodies: usize,
    /// Cylinders `c`.
    pub cylinders: usize,
    /// Cylinders with actuator-level control `h` (`c` or 0).
    pub hydraulic: usize,
    /// Drives `d`.
    pub drives: usize,
    slots: Vec<Slot>,
    lens: [usize; 5],
}

impl ControlLayout {
    /// The layout of `model`'s controller in `mode`.
    pub fn new(model: &Model, mode: Mode) -> Self {
        let spec = &model.controller;
        let (n, b, c, h, d) = (
            model.coordinates.len(),
            model.bodies.len(),
            model.cylinders.len(),
            spec.cylinders.len(),
            model.drives.len(),
        );
        let difference = matches!(spec.required_acceleration, RequiredAcceleration::Difference { .. });
        let mut l = ControlLayout {
            mode,
            difference,
            coordinates: n,
            bodies: b,
            cylinders: c,
            hydraulic: h,
            drives: d,
            slots: Vec::new(),
            lens: [0; 5],
        };
        let p = VDC_PARAMETERS;
        use Group::*;
        l.add(Config, "sample_time", &[], "sample time T, s");
        l.add(Config, "joint_gain", &[n], "λ of θ̇_r = θ̇_d + λ(θ_d − θ) per coordinate, 1/s");
        l.add(Config, "cartesian_gain", &[3], "Λ of u = ẋ_d + Λ(x_d − p) per world axis, 1/s");
        l.add(Config, "cartesian_axes", &[3], "controlled world axes x, y, z: 1 or 0");
        l.add(Config, "cartesian_damping", &[], "damped-least-squares μ of Jᵀ(JJᵀ + μ²I)⁻¹, m");
        let lpf = "Tustin low-pass [b0, b1, b2, a1, a0]";
        l.add(Config, "input_filter", &[5], format!("{lpf} on θ and the pressures"));
        l.add(Config, "acceleration_filter", &[5], format!("{lpf} on the differenced V_r (Difference mode)"));
        l.add(Config, "force_rate_filter", &[5], format!("{lpf} on the differenced f_p,r"));
        l.add(Config, "adapt", &[], "1: the estimates adapt, 0: they stay at their initial values");
        l.add(Config, "body_gain", &[b, 6], "K_A diagonal per body, rows (f; m)");
        for (name, what) in adaptive_names("body") {
            l.add(Config, name, &[b, p], format!("{what} of θ̂_A per body (vdc-control.md §5 order)"));
        }
        l.add(Config, "position_gain", &[h], "k_x per cylinder, m");
        l.add(Config, "force_gain", &[h], "k_f per cylinder, m²/(s·N)");
        l.add(Config, "friction_compensation", &[h], "1: f_f,r = Y_f θ̂_f is compensated, 0: not");
        for (group, k, what) in [
            ("hydraulic", 4, "θ̂_d = [1/β, Aa, Ab, c_l]"),
            ("valve", 4, "θ̂_v = [cp1, cn1, cp2, cn2]"),
            ("friction", 7, "θ̂_f = [F_C+, F_C−, k0, b+, b−, F_S+, F_S−]"),
        ] {
            for (name, part) in adaptive_names(group) {
                l.add(Config, name, &[h, k], format!("{part} of {what} per cylinder"));
            }
        }

        l.add(State, "started", &[], "0 for a fresh controller (filters start at their input), then 1");
        l.add(State, "theta_filter", &[n, 4], "input filter state [x1, x2, y1, y2] per coordinate");
        let pressures = if h > 0 { 2 * h + 2 } else { 0 };
        l.add(State, "pressure_filter", &[pressures, 4], "input filter state of pa, pb per cylinder, pS, pR");
        l.add(State, "theta_history", &[n, 2], "filtered θ one and two ticks back, rad or m");
        l.add(State, "body_estimate", &[b, p], "θ̂_A per body");
        l.add(State, "body_signal", &[b, p], "adaptation signal s = Y_Aᵀ(V_r − V) of the last tick");
        if difference {
            l.add(State, "required_velocity_history", &[b, 6, 2], "V_r one and two ticks back per body");
            l.add(State, "required_acceleration_filter", &[b, 6, 4], "dV_r/dt filter state per body");
        }
        for (est, sig, k, what) in [
            ("hydraulic_estimate", "hydraulic_signal", 4, "θ̂_d"),
            ("valve_estimate", "valve_signal", 4, "θ̂_v"),
            ("friction_estimate", "friction_signal", 7, "θ̂_f"),
        ] {
            l.add(State, est, &[h, k], format!("{what} per cylinder"));
            l.add(State, sig, &[h, k], format!("adaptation signal of {what} of the last tick"));
        }
        l.add(State, "friction_state", &[h, 2], "friction model states z (m) and w (m/s) per cylinder");
        l.add(State, "force_history", &[h, 2], "f_p,r one and two ticks back, N");
        l.add(State, "force_rate_state", &[h, 4], "filter state of ḟ_p,r per cylinder");

        l.add(Measurement, "theta", &[n], "coordinates θ, rad or m");
        l.add(
            Measurement,
            "theta_dot",
            &[n],
            "coordinate rates θ̇, rad/s or m/s (read when theta_dot_measured = 1; finite always)",
        );
        l.add(Measurement, "theta_dot_measured", &[], "1: θ̇ given, 0: the filtered θ is differenced");
        l.add(Measurement, "pressure_a", &[h], "chamber A pressure per cylinder, Pa");
        l.add(Measurement, "pressure_b", &[h], "chamber B pressure per cylinder, Pa");
        if h > 0 {
            l.add(Measurement, "supply_pressure", &[], "supply pressure pS, Pa");
            l.add(Measurement, "return_pressure", &[], "return pressure pR, Pa");
        }

        match mode {
            Mode::Joint => {
                l.add(Reference, "theta", &[n], "desired θ_d, rad or m");
                l.add(Reference, "theta_dot", &[n], "desired θ̇_d, rad/s or m/s");
                l.add(Reference, "theta_ddot", &[n], "desired θ̈_d, rad/s² or m/s²");
            }
            Mode::Cartesian => {
                l.add(Reference, "position", &[3], "desired end-effector origin in world axes, m");
                l.add(Reference, "velocity", &[3], "its desired velocity, m/s");
                l.add(Reference, "acceleration", &[3], "its desired acceleration, m/s²");
            }
        }

        l.add(Command, "valve", &[h], "valve command u ∈ [−1, 1] per cylinder");
        l.add(Command, "cylinder_force", &[c], "required cylinder force f_c,r, N");
        l.add(Command, "drive_torque", &[d], "required drive torque, N·m");
        l.add(Command, "theta_dot", &[n], "required coordinate rates θ̇_r, rad/s or m/s");
        l
    }

    fn add(&mut self, group: Group, name: &'static str, dims: &[usize], doc: impl Into<String>) {
        let offset = self.lens[group.index()];
        let slot = Slot { group, name, dims: dims.to_vec(), offset, doc: doc.into() };
        self.lens[group.index()] += slot.len();
        self.slots.push(slot);
    }

    /// The slots of group `g`, in order.
    pub fn slots(&self, g: Group) -> impl Iterator<Item = &Slot> {
        self.slots.iter().filter(move |s| s.group == g)
    }

    /// Number of values of group `g`.
    pub fn len(&self, g: Group) -> usize {
        self.lens[g.index()]
    }

    /// Whether group `g` holds no value.
    pub fn is_empty(&self, g: Group) -> bool {
        self.len(g) == 0
    }

    /// The slot `name` of group `g`.
    pub fn slot(&self, g: Group, name: &str) -> Option<&Slot> {
        self.slots(g).find(|s| s.name == name)
    }

    /// The index range of slot `name` of group `g` (empty when there is no such slot).
    pub fn range(&self, g: Group, name: &str) -> std::ops::Range<usize> {
        self.slot(g, name).map_or(0..0, Slot::range)
    }

    /// The config values of `model.controller`.
    pub fn config_values(&self, model: &Model) -> Vec<f64> {
        self.config_values_of(&model.controller)
    }

    /// The config values of `spec` (a controller of this layout's model, e.g.
    /// [`ControllerSpec::with_exact_parameters`]).
    pub fn config_values_of(&self, spec: &ControllerSpec) -> Vec<f64> {
        let mut v = vec![0.0; self.len(Group::Config)];
        let mut put = |name: &str, values: &mut dyn Iterator<Item = f64>| {
            for (slot, x) in v[self.range(Group::Config, name)].iter_mut().zip(values) {
                // `+ 0.0` turns a −0 (a frozen product of inertia, −m·rx·rz of a zero) into +0:
                // the traced graph keeps one zero, so a signed zero input would be the only
                // place where the generated and the generic controller could differ.
                *slot = x + 0.0;
            }
        };
        let t = spec.sample_time;
        let one = |b: bool| if b { 1.0 } else { 0.0 };
        put("sample_time", &mut std::iter::once(t));
        put("joint_gain", &mut spec.joint_gain.iter().copied());
        put("cartesian_gain", &mut spec.cartesian.gain.into_iter());
        put("cartesian_axes", &mut spec.cartesian.axes.into_iter().map(one));
        put("cartesian_damping", &mut std::iter::once(spec.cartesian.damping));
        // Both filters are the published 2nd-order ζ = 1 Tustin low-pass (vdc-control.md §4).
        let lpf = |cutoff: Option<f64>| cutoff.map_or(filter::PASSTHROUGH, |f| filter::low_pass(f, 1.0, t));
        put("input_filter", &mut lpf(spec.input_filter).into_iter());
        let acceleration = match spec.required_acceleration {
            RequiredAcceleration::Analytic => None,
            RequiredAcceleration::Difference { cutoff } => Some(cutoff),
        };
        put("acceleration_filter", &mut lpf(acceleration).into_iter());
        put("force_rate_filter", &mut lpf(Some(spec.force_rate_filter)).into_iter());
        put("adapt", &mut std::iter::once(one(spec.adapt)));
        put("body_gain", &mut spec.bodies.iter().flat_map(|b| b.gain));
        put_adaptive(&mut put, "body", spec.bodies.iter().map(|b| &b.parameters));
        put("position_gain", &mut spec.cylinders.iter().map(|c| c.position_gain));
        put("force_gain", &mut spec.cylinders.iter().map(|c| c.force_gain));
        put("friction_compensation", &mut spec.cylinders.iter().map(|c| one(c.friction_compensation)));
        put_adaptive(&mut put, "hydraulic", spec.cylinders.iter().map(|c| &c.hydraulic));
        put_adaptive(&mut put, "valve", spec.cylinders.iter().map(|c| &c.valve));
        put_adaptive(&mut put, "friction", spec.cylinders.iter().map(|c| &c.friction));
        v
    }

    /// The state of a fresh controller of `model.controller`: `started` = 0 (every filter and
    /// history then starts at its first input), the estimates at their initial values, every
    /// signal and friction state 0.
    pub fn initial_state(&self, model: &Model) -> Vec<f64> {
        self.initial_state_of(&self.config_values(model))
    }

    /// The fresh state of a controller with config values `config` (the estimates copied from
    /// its `*_initial` slots).
    pub fn initial_state_of(&self, config: &[f64]) -> Vec<f64> {
        let mut s = vec![0.0; self.len(Group::State)];
        for part in ["body", "hydraulic", "valve", "friction"] {
            let from = self.range(Group::Config, &format!("{part}_initial"));
            let to = self.range(Group::State, &format!("{part}_estimate"));
            s[to].copy_from_slice(&config[from]);
        }
        s
    }
}

/// The config slots of each adaptive parameter vector: rate, lower, upper, initial.
const ADAPTIVE: [(&str, [&str; 4]); 4] = [
    ("body", ["body_rate", "body_lower", "body_upper", "body_initial"]),
    ("hydraulic", ["hydraulic_rate", "hydraulic_lower", "hydraulic_upper", "hydraulic_initial"]),
    ("valve", ["valve_rate", "valve_lower", "valve_upper", "valve_initial"]),
    ("friction", ["friction_rate", "friction_lower", "friction_upper", "friction_initial"]),
];

/// The four config slots of the adaptive parameter vector `part` ([`ADAPTIVE`]) with what
/// each holds.
fn adaptive_names(part: &str) -> [(&'static str, &'static str); 4] {
    let names = ADAPTIVE.iter().find(|(p, _)| *p == part).map_or(ADAPTIVE[0].1, |(_, n)| *n);
    let what = ["adaptation rate ρ", "lower bound θ⁻", "upper bound θ⁺", "initial estimate θ̂(0)"];
    std::array::from_fn(|i| (names[i], what[i]))
}

/// Writes the four slots of [`adaptive_names`]`(part)` from one [`Adaptive`] per row.
fn put_adaptive<'a, const N: usize>(
    put: &mut dyn FnMut(&str, &mut dyn Iterator<Item = f64>),
    part: &str,
    rows: impl Iterator<Item = &'a Adaptive<N>> + Clone,
) {
    let [rate, lower, upper, initial] = adaptive_names(part).map(|(name, _)| name);
    put(rate, &mut rows.clone().flat_map(|a| a.rate));
    put(lower, &mut rows.clone().flat_map(|a| a.lower));
    put(upper, &mut rows.clone().flat_map(|a| a.upper));
    put(initial, &mut rows.flat_map(|a| a.initial));
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every group's slots tile it without gaps, names are unique per group, the default
    /// model's config values are finite and its fresh state starts at the initial estimates.
    #[test]
    fn slots_tile_their_groups() {
        let model = Model::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/../model.yaml")).unwrap();
        for mode in [Mode::Joint, Mode::Cartesian] {
            let l = ControlLayout::new(&model, mode);
            for g in Group::ALL {
                let mut end = 0;
                for (k, s) in l.slots(g).enumerate() {
                    assert_eq!(s.offset, end, "{g:?} {}", s.name);
                    end += s.len();
                    assert!(l.slots(g).skip(k + 1).all(|t| t.name != s.name), "{g:?} {} twice", s.name);
                }
                assert_eq!(end, l.len(g));
            }
            let config = l.config_values(&model);
            assert!(config.iter().all(|x| x.is_finite()));
            assert_eq!(config[l.range(Group::Config, "sample_time")], [model.controller.sample_time]);
            let state = l.initial_state(&model);
            assert_eq!(state[l.range(Group::State, "started")], [0.0]);
            let b = &model.controller.bodies[1].parameters.initial;
            assert_eq!(&state[l.range(Group::State, "body_estimate")][13..26], b);
            assert_eq!(l.hydraulic, model.cylinders.len());
            assert!(l.slot(Group::State, "required_velocity_history").is_none());
        }
    }
}
