//! The FMI 2.0 co-simulation FMU of a model (`vdcgen export fmu`): its three kinds, their
//! variables and the `modelDescription.xml` that declares them.
//!
//! One list of variables per kind, here, serves both sides: the `vdcgen` program writes it into
//! `modelDescription.xml` and the FMU's binary (the `vdcgen-fmu` crate) reads and writes its
//! values by the same value references, so the two cannot disagree. Value references number
//! the parameters, then the inputs, then the outputs, from 0, in the orders documented on
//! [`variables`]. The names are the CSV columns of `vdcgen simulate -o`; the model's names in
//! them are identifiers by the model file's name rule, and every text put into the XML is
//! escaped all the same ([`attr`](crate::export::xml::attr)).
//!
//! ```
//! use vdcgen::codegen::model::Model;
//! use vdcgen::export::fmu::{model_description, variables, Kind};
//!
//! let model = Model::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/model.yaml")).unwrap();
//! let v = variables(&model, Kind::Plant);
//! assert_eq!(v.inputs[0].name, "valve_lift");
//! assert!(model_description(&model, Kind::Plant).contains(r#"name="pressure_a_lift_Pa""#));
//! ```

mod description;
mod settings;

pub use description::{guid, model_description};
pub use settings::{configure, Settings};

use crate::codegen::model::Model;
use crate::simulate::closed_loop::Gain;
use crate::trajectory::unit_suffix;

/// What an FMU simulates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// The hydraulic plant: valve commands (and drive torques) in; state, pressures, forces,
    /// spools and TCP out.
    Plant,
    /// The VDC controller: measurements (and references) in; valve commands (and drive
    /// torques) and its estimates out.
    Controller,
    /// Plant and controller in the loop of `vdcgen simulate` along the model's demonstration
    /// motion: every CSV column out.
    ClosedLoop,
}

impl Kind {
    /// The three kinds.
    pub const ALL: [Kind; 3] = [Kind::Plant, Kind::Controller, Kind::ClosedLoop];

    /// `plant`, `controller` or `closed-loop` (the `--kind` of `vdcgen export fmu`).
    pub fn name(self) -> &'static str {
        match self {
            Kind::Plant => "plant",
            Kind::Controller => "controller",
            Kind::ClosedLoop => "closed-loop",
        }
    }

    /// The FMU's `modelIdentifier`: the name of its binary (a C identifier, the same for every
    /// model, so no text of the model file is in it).
    pub fn model_identifier(self) -> &'static str {
        match self {
            Kind::Plant => "vdcgen_plant",
            Kind::Controller => "vdcgen_controller",
            Kind::ClosedLoop => "vdcgen_closed_loop",
        }
    }
}

/// A variable's role (FMI `causality`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// Set before initialization, fixed for the run (`variability="fixed"`).
    Parameter,
    /// Set by the master at every communication point.
    Input,
    /// Computed by the FMU.
    Output,
}

/// A variable's FMI type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Type {
    /// `fmi2Real`.
    Real,
    /// `fmi2Boolean` (start 0 or 1).
    Boolean,
}

/// One variable of an FMU.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// Its name (a CSV column name of `vdcgen simulate -o`, or a parameter's).
    pub name: String,
    /// Parameter, input or output.
    pub causality: Causality,
    /// Real or Boolean.
    pub ty: Type,
    /// Its unit, if it has one (declared in the XML's `UnitDefinitions`).
    pub unit: Option<&'static str>,
    /// Its start value (parameters and inputs; a Boolean's is 0 or 1).
    pub start: f64,
    /// A sentence for the XML's `description`.
    pub description: String,
}

/// An FMU's variables by causality; value references number `parameters`, `inputs`, then
/// `outputs` from 0 ([`Variables::all`] order).
#[derive(Debug, Clone, PartialEq)]
pub struct Variables {
    /// The parameters.
    pub parameters: Vec<Variable>,
    /// The inputs.
    pub inputs: Vec<Variable>,
    /// The outputs.
    pub outputs: Vec<Variable>,
}

impl Variables {
    /// Every variable in value-reference order.
    pub fn all(&self) -> impl Iterator<Item = &Variable> {
        self.parameters.iter().chain(&self.inputs).chain(&self.outputs)
    }

    /// Number of variables.
    pub fn len(&self) -> usize {
        self.parameters.len() + self.inputs.len() + self.outputs.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// The unit of a CSV column of `vdcgen simulate -o`, from its suffix (`_rad`, `_Pa`, …); the
/// valve commands and spool positions (`valve_<cylinder>`, `spool_<cylinder>`) are
/// dimensionless.
pub fn unit_of(model: &Model, column: &str) -> Option<&'static str> {
    if model.cylinders.iter().any(|c| {
        column.strip_prefix("valve_").or_else(|| column.strip_prefix("spool_")) == Some(c.name.as_str())
    }) {
        return None;
    }
    // Longest first: `_per_Pa` before `_Pa`, `_N_s_per_m` before `_m` and `_N`.
    const UNITS: [(&str, &str); 16] = [
        ("_kg_m2", "kg.m2"),
        ("_m3_per_s_sqrt_Pa", "m3/(s.Pa0.5)"),
        ("_m3_per_s_Pa", "m3/(s.Pa)"),
        ("_N_s_per_m", "N.s/m"),
        ("_rad_per_s2", "rad/s2"),
        ("_rad_per_s", "rad/s"),
        ("_m_per_s2", "m/s2"),
        ("_m_per_s", "m/s"),
        ("_per_Pa", "1/Pa"),
        ("_rad", "rad"),
        ("_Pa", "Pa"),
        ("_Nm", "N.m"),
        ("_kg", "kg"),
        ("_N", "N"),
        ("_m", "m"),
        ("_s", "s"),
    ];
    UNITS.iter().find(|(suffix, _)| column.ends_with(suffix)).map(|&(_, u)| u)
}

/// Builds variables with units from the column names.
struct List<'a> {
    model: &'a Model,
    causality: Causality,
    out: Vec<Variable>,
}

impl List<'_> {
    fn real(&mut self, name: String, start: f64, description: impl Into<String>) {
        let unit = unit_of(self.model, &name);
        let (causality, description) = (self.causality, description.into());
        self.out.push(Variable { name, causality, ty: Type::Real, unit, start, description });
    }

    fn boolean(&mut self, name: &str, start: bool, description: &str) {
        self.out.push(Variable {
            name: name.into(),
            causality: self.causality,
            ty: Type::Boolean,
            unit: None,
            start: f64::from(u8::from(start)),
            description: description.into(),
        });
    }
}

/// The variables of `kind` for `model`, in these orders (n coordinates, c cylinders, d drives;
/// names as in `vdcgen simulate -o`'s CSV):
///
/// - Parameters. Plant and closed loop: `supply_pressure_Pa`, then per runtime body of the
///   model its inertial parameters ([`body_parameters`]). Controller and closed loop:
///   `cartesian` (Boolean: the Cartesian mode and, in the closed loop, the model's Cartesian
///   demo, as `vdcgen simulate`'s default; false: joint mode and the model's joint motion),
///   `adaptation` (Boolean), `joint_gain_<c>` ×n (λ, 1/s), `cartesian_gain_{x,y,z}` (λ_X…, 1/s),
///   `position_gain_<cyl>` ×c (k_x), `force_gain_<cyl>` ×c (k_f), `demo_reference` (Boolean:
///   the model's demonstration motion as the reference; false: the reference inputs).
/// - Inputs. Plant: `valve_<cyl>` ×c, `torque_<drive>_Nm` ×d. Controller: `<c>_rad` ×n,
///   `<c>_dot_rad_per_s` ×n, `pressure_a_<cyl>_Pa` ×c, `pressure_b_<cyl>_Pa` ×c,
///   `supply_pressure_Pa`, `return_pressure_Pa`, the joint reference `<c>_desired_rad`,
///   `<c>_desired_dot_rad_per_s`, `<c>_desired_ddot_rad_per_s2` (×n each), the Cartesian one
///   `tcp_desired_{x,y,z}_m`, `tcp_desired_dot_{x,y,z}_m_per_s`,
///   `tcp_desired_ddot_{x,y,z}_m_per_s2`. Closed loop: the same reference inputs.
/// - Outputs. Plant: per coordinate `<c>_rad`, `<c>_dot_rad_per_s`, `<c>_ddot_rad_per_s2`; per
///   cylinder `force_<cyl>_N`, `pressure_a_<cyl>_Pa`, `pressure_b_<cyl>_Pa`, `spool_<cyl>`;
///   `tcp_{x,y,z}_m`. Controller: `valve_<cyl>` ×c, `torque_<drive>_Nm` ×d, then the estimates
///   of the CSV (`mass_estimate_<body>_kg`, …). Closed loop: every column of the CSV but
///   `time_s` and the desired positions (its inputs), in its order ([`closed_loop_outputs`]).
pub fn variables(model: &Model, kind: Kind) -> Variables {
    let mut p = List { model, causality: Causality::Parameter, out: Vec::new() };
    let hydraulics = model.hydraulics;
    if kind != Kind::Controller {
        let ps = hydraulics.map_or(0.0, |h| h.supply_pressure);
        p.real("supply_pressure_Pa".into(), ps, "supply pressure of the plant's valves");
        for (name, start, what) in body_parameters(model) {
            p.real(name, start, what);
        }
    }
    if kind != Kind::Plant {
        let c = &model.controller;
        // On when the model has a Cartesian demo, as `vdcgen simulate --motion cartesian`.
        let path = crate::reference::CartesianPath::of_model(model).ok().flatten().is_some();
        p.boolean("cartesian", path, "Cartesian mode (the model's Cartesian demo); false: joint mode");
        p.boolean("adaptation", c.adapt, "the controller's parameter adaptation on");
        for g in Gain::all(model) {
            p.real(g.name(model), g.value(model), g.description());
        }
    }
    if kind != Kind::Plant {
        p.boolean(
            "demo_reference",
            true,
            "the model's demonstration motion as the reference; false: the inputs",
        );
    }
    let mut i = List { model, causality: Causality::Input, out: Vec::new() };
    let mut o = List { model, causality: Causality::Output, out: Vec::new() };
    let unit = |k: &crate::codegen::model::Coordinate, order| unit_suffix(k.kind, order);
    match kind {
        Kind::Plant => {
            for c in &model.cylinders {
                i.real(format!("valve_{}", c.name), 0.0, "valve command, −1 … 1");
            }
            for d in &model.drives {
                i.real(format!("torque_{}_Nm", d.name), 0.0, "drive torque");
            }
            for k in &model.coordinates {
                o.real(format!("{}_{}", k.name, unit(k, 0)), 0.0, "coordinate");
                o.real(format!("{}_dot_{}", k.name, unit(k, 1)), 0.0, "its rate");
                o.real(format!("{}_ddot_{}", k.name, unit(k, 2)), 0.0, "its acceleration");
            }
            for c in &model.cylinders {
                let n = &c.name;
                o.real(format!("force_{n}_N"), 0.0, "cylinder force");
                o.real(format!("pressure_a_{n}_Pa"), 0.0, "piston-side chamber pressure");
                o.real(format!("pressure_b_{n}_Pa"), 0.0, "rod-side chamber pressure");
                o.real(format!("spool_{n}"), 0.0, "valve spool position, −1 … 1");
            }
            for a in ["x", "y", "z"] {
                o.real(format!("tcp_{a}_m"), 0.0, "end-effector origin in world axes");
            }
        }
        Kind::Controller => {
            let home = model.home();
            for (k, h) in model.coordinates.iter().zip(&home) {
                i.real(format!("{}_{}", k.name, unit(k, 0)), *h, "measured coordinate");
            }
            for k in &model.coordinates {
                i.real(format!("{}_dot_{}", k.name, unit(k, 1)), 0.0, "measured rate");
            }
            let (ps, pr) = hydraulics.map_or((0.0, 0.0), |h| (h.supply_pressure, h.return_pressure));
            for side in ["a", "b"] {
                for c in &model.cylinders {
                    i.real(format!("pressure_{side}_{}_Pa", c.name), pr, "measured chamber pressure");
                }
            }
            i.real("supply_pressure_Pa".into(), ps, "measured supply pressure");
            i.real("return_pressure_Pa".into(), pr, "measured return pressure");
            reference_inputs(model, &mut i);
            for c in &model.cylinders {
                o.real(format!("valve_{}", c.name), 0.0, "valve command, −1 … 1");
            }
            for d in &model.drives {
                o.real(format!("torque_{}_Nm", d.name), 0.0, "drive torque");
            }
            let columns = crate::simulate::closed_loop::columns(model, false);
            let first = columns.iter().position(|c| c.starts_with("mass_estimate_")).unwrap_or(columns.len());
            for c in &columns[first..] {
                o.real(c.clone(), 0.0, "the controller's estimate after the tick");
            }
        }
        Kind::ClosedLoop => {
            reference_inputs(model, &mut i);
            let columns = crate::simulate::closed_loop::columns(model, false);
            for k in closed_loop_outputs(model) {
                o.real(columns[k].clone(), 0.0, "as the CSV column of vdcgen simulate -o");
            }
        }
    }
    Variables { parameters: p.out, inputs: i.out, outputs: o.out }
}

/// The reference inputs of the controller and the closed loop, read when `demo_reference` is
/// false: the joint reference `<c>_desired_rad`, `<c>_desired_dot_rad_per_s`,
/// `<c>_desired_ddot_rad_per_s2` (×n each; joint mode), then the Cartesian one
/// `tcp_desired_{x,y,z}_m`, `tcp_desired_dot_{x,y,z}_m_per_s`, `tcp_desired_ddot_{x,y,z}_m_per_s2`
/// (Cartesian mode); positions start at home, rates and accelerations at 0.
fn reference_inputs(model: &Model, i: &mut List<'_>) {
    let home = model.home();
    for (order, what) in [(0, ""), (1, "_dot"), (2, "_ddot")] {
        for (k, h) in model.coordinates.iter().zip(&home) {
            let start = if order == 0 { *h } else { 0.0 };
            let name = format!("{}_desired{what}_{}", k.name, unit_suffix(k.kind, order));
            i.real(name, start, "joint reference (when demo_reference is false, joint mode)");
        }
    }
    let tcp = home_tcp(model);
    for (what, u) in [("", "m"), ("_dot", "m_per_s"), ("_ddot", "m_per_s2")] {
        for (j, a) in AXES.iter().enumerate() {
            let start = if what.is_empty() { tcp[j] } else { 0.0 };
            let name = format!("tcp_desired{what}_{a}_{u}");
            i.real(name, start, "Cartesian reference (when demo_reference is false, Cartesian mode)");
        }
    }
}

/// The closed-loop FMU's outputs, as indices into a row of `vdcgen simulate -o`'s CSV
/// ([`crate::simulate::closed_loop::columns`] without noise): every column but `time_s` and the
/// desired positions `<c>_desired_rad` and `tcp_desired_{x,y,z}_m`, which are the FMU's
/// reference inputs of the same names (an FMU's names are unique).
pub fn closed_loop_outputs(model: &Model) -> Vec<usize> {
    let columns = crate::simulate::closed_loop::columns(model, false);
    let desired: Vec<String> = model
        .coordinates
        .iter()
        .map(|k| format!("{}_desired_{}", k.name, unit_suffix(k.kind, 0)))
        .chain(AXES.iter().map(|a| format!("tcp_desired_{a}_m")))
        .collect();
    (1..columns.len()).filter(|&k| !desired.contains(&columns[k])).collect()
}

/// The plant's inertial parameters of every runtime body of the model (its
/// `runtime_parameters:`), as FMU parameters: name, start value (the model file's) and
/// description. Per body `mass_<body>_kg`, `com_<body>_{x,y,z}_m` (the centre of mass in the
/// body's frame) and `inertia_<body>_{xx,yy,zz,xy,xz,yz}_kg_m2` (about the centre of mass, in
/// the body's axes; symmetric). [`configure`] maps them back onto
/// [`crate::simulate::closed_loop::LoopOptions::plant_parameters`].
pub fn body_parameters(model: &Model) -> Vec<(String, f64, &'static str)> {
    let mut v = Vec::new();
    for &k in &model.runtime_bodies {
        let b = &model.bodies[k];
        let n = &b.name;
        v.push((format!("mass_{n}_kg"), b.mass, "the plant's mass of this runtime body (the payload)"));
        for (i, a) in AXES.iter().enumerate() {
            v.push((
                format!("com_{n}_{a}_m"),
                b.com[i],
                "the plant's centre of mass of this body, in its frame",
            ));
        }
        for (r, c) in INERTIA_ENTRIES {
            let name = format!("inertia_{n}_{}{}_kg_m2", AXES[r], AXES[c]);
            v.push((
                name,
                b.inertia[(r, c)],
                "the plant's inertia of this body about its centre of mass (symmetric)",
            ));
        }
    }
    v
}

/// The axes of a body's frame, in the runtime parameters' order.
const AXES: [&str; 3] = ["x", "y", "z"];

/// The inertia entries an FMU parameter sets, `(row, column)`: the diagonal, then the upper
/// triangle (each also sets its mirror).
const INERTIA_ENTRIES: [(usize, usize); 6] = [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)];

/// The end effector's position at home (the Cartesian reference inputs' start).
fn home_tcp(model: &Model) -> [f64; 3] {
    let mut engine = crate::engine::GenericEngine::new(model.clone());
    let (home, zeros) = (model.home(), vec![0.0; model.coordinates.len()]);
    use crate::engine::Engine;
    match engine.evaluate(&home, &zeros, &zeros, &[0.0; 6]) {
        Ok(()) => engine.position(model.end_effector.0),
        Err(_) => [0.0; 3],
    }
}
