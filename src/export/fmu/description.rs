//! `modelDescription.xml` of an FMU (FMI 2.0, co-simulation only) and its GUID.

use super::{variables, Causality, Kind, Type};
use crate::codegen::model::Model;
use std::fmt::Write;

use crate::export::xml::attr as escape;

/// The FMU's GUID: the model's fingerprint (which changes with every number of the model) and
/// the kind, in the 8-4-4-4-12 hex form. The binary of `vdcgen export fmu` holds all three
/// kinds and `fmi2Instantiate` chooses by it, so a binary of another model, or a description
/// edited to another kind, is refused.
pub fn guid(model: &Model, kind: Kind) -> String {
    let f = model.fingerprint;
    let k = Kind::ALL.iter().position(|&x| x == kind).unwrap_or(0);
    format!(
        "{{{:08x}-{:04x}-{:04x}-8{:03x}-{:012x}}}",
        f >> 32,
        (f >> 16) & 0xffff,
        f & 0xffff,
        k,
        0x7664_6367_656e_u64 // "vdcgen"
    )
}

/// The `modelDescription.xml` of `model`'s FMU of `kind`: co-simulation, one binary named
/// after [`Kind::model_identifier`], the variables of [`super::variables`] with their units,
/// every output in `ModelStructure`.
pub fn model_description(model: &Model, kind: Kind) -> String {
    let vars = variables(model, kind);
    let mut units: Vec<&str> = vars.all().filter_map(|v| v.unit).collect();
    units.sort_unstable();
    units.dedup();
    let mut x = String::new();
    let id = kind.model_identifier();
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        x,
        r#"<fmiModelDescription fmiVersion="2.0" modelName="{}" guid="{}" description="{}" generationTool="vdcgen {}" variableNamingConvention="flat" numberOfEventIndicators="0">"#,
        escape(&format!("{} {}", model.name, kind.name())),
        guid(model, kind),
        escape(&format!("{} of model `{}` (vdcgen, virtual decomposition control)", kind.name(), model.name)),
        env!("CARGO_PKG_VERSION"),
    );
    // The FMU saves and restores its whole state (fmi2GetFMUstate), also as bytes
    // (fmi2SerializeFMUstate), keeps no history, and needs a fixed step: a whole number of controller
    // periods.
    let _ = writeln!(
        x,
        r#"  <CoSimulation modelIdentifier="{id}" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>"#
    );
    if !units.is_empty() {
        let _ = writeln!(x, "  <UnitDefinitions>");
        for u in &units {
            let _ = writeln!(x, r#"    <Unit name="{}"/>"#, escape(u));
        }
        let _ = writeln!(x, "  </UnitDefinitions>");
    }
    let _ = writeln!(
        x,
        r#"  <DefaultExperiment startTime="0" stopTime="{}" stepSize="{}"/>"#,
        fmt_real(default_duration(model)),
        fmt_real(model.controller.sample_time)
    );
    let _ = writeln!(x, "  <ModelVariables>");
    for (vr, v) in vars.all().enumerate() {
        let (causality, variability, initial) = match (v.causality, v.ty) {
            (Causality::Parameter, _) => ("parameter", "fixed", Some("exact")),
            (Causality::Input, Type::Real) => ("input", "continuous", None),
            (Causality::Input, Type::Boolean) => ("input", "discrete", None),
            (Causality::Output, Type::Real) => ("output", "continuous", None),
            (Causality::Output, Type::Boolean) => ("output", "discrete", None),
        };
        let _ = write!(
            x,
            r#"    <ScalarVariable name="{}" valueReference="{vr}" description="{}" causality="{causality}" variability="{variability}""#,
            escape(&v.name),
            escape(&v.description)
        );
        if let Some(i) = initial {
            let _ = write!(x, r#" initial="{i}""#);
        }
        let _ = write!(x, ">\n      ");
        let start = v.causality != Causality::Output;
        match v.ty {
            Type::Real => {
                let _ = write!(x, "<Real");
                if let Some(u) = v.unit {
                    let _ = write!(x, r#" unit="{}""#, escape(u));
                }
                if start {
                    let _ = write!(x, r#" start="{}""#, fmt_real(v.start));
                }
            }
            Type::Boolean => {
                let _ = write!(x, "<Boolean");
                if start {
                    let _ = write!(x, r#" start="{}""#, v.start != 0.0);
                }
            }
        }
        let _ = writeln!(x, "/>\n    </ScalarVariable>");
    }
    let _ = writeln!(x, "  </ModelVariables>");
    let _ = writeln!(x, "  <ModelStructure>");
    let first = vars.parameters.len() + vars.inputs.len();
    if !vars.outputs.is_empty() {
        let _ = writeln!(x, "    <Outputs>");
        for k in 0..vars.outputs.len() {
            let _ = writeln!(x, r#"      <Unknown index="{}"/>"#, first + k + 1);
        }
        let _ = writeln!(x, "    </Outputs>");
        // Every output is computed at initialization (initial="calculated", the default).
        let _ = writeln!(x, "    <InitialUnknowns>");
        for k in 0..vars.outputs.len() {
            let _ = writeln!(x, r#"      <Unknown index="{}"/>"#, first + k + 1);
        }
        let _ = writeln!(x, "    </InitialUnknowns>");
    }
    let _ = writeln!(x, "  </ModelStructure>");
    let _ = writeln!(x, "</fmiModelDescription>");
    x
}

/// `vdcgen simulate`'s default duration: the Cartesian path's, else 30 s.
fn default_duration(model: &Model) -> f64 {
    crate::reference::CartesianPath::of_model(model).ok().flatten().map_or(30.0, |p| p.duration())
}

/// A real in XML: shortest round-trip digits (`Display`), never `NaN` or `inf` (which XML
/// Schema's `xs:double` spells otherwise): those become 0.
fn fmt_real(v: f64) -> String {
    if v.is_finite() {
        format!("{v:?}")
    } else {
        "0".into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::fmu::unit_of;

    fn model() -> Model {
        Model::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/model.yaml")).expect("model.yaml")
    }

    #[test]
    fn every_variable_is_declared_once_with_its_value_reference() {
        let m = model();
        for kind in Kind::ALL {
            let xml = model_description(&m, kind);
            let vars = variables(&m, kind);
            assert_eq!(xml.matches("<ScalarVariable ").count(), vars.len());
            for (vr, v) in vars.all().enumerate() {
                let decl = format!(r#"<ScalarVariable name="{}" valueReference="{vr}""#, v.name);
                assert_eq!(xml.matches(&decl).count(), 1, "{}: {decl}", kind.name());
            }
            // Every output in ModelStructure, by its 1-based index.
            let first = vars.parameters.len() + vars.inputs.len();
            let last = format!(r#"<Unknown index="{}"/>"#, first + vars.outputs.len());
            assert_eq!(xml.matches(&last).count(), 2, "Outputs and InitialUnknowns");
            assert!(!xml.contains(&format!(r#"<Unknown index="{}"/>"#, first + vars.outputs.len() + 1)));
        }
        // The closed loop's outputs are the CSV's columns but time and the desired positions,
        // which are its inputs with the controller's reference inputs' names.
        let columns = crate::simulate::closed_loop::columns(&m, false);
        let closed = variables(&m, Kind::ClosedLoop);
        let names: Vec<&str> = closed.outputs.iter().map(|v| v.name.as_str()).collect();
        let desired = ["theta1_desired_rad", "theta2_desired_rad", "x3_desired_m"];
        let tcp = ["tcp_desired_x_m", "tcp_desired_y_m", "tcp_desired_z_m"];
        let expected: Vec<&str> = columns[1..]
            .iter()
            .map(String::as_str)
            .filter(|c| !desired.contains(c) && !tcp.contains(c))
            .collect();
        assert_eq!(names, expected);
        assert_eq!(names.len() + 6, columns.len() - 1, "the six desired positions are left out");
        let controller = variables(&m, Kind::Controller);
        let reference = &controller.inputs[controller.inputs.len() - closed.inputs.len()..];
        assert_eq!(closed.inputs, reference);
        assert!(desired.iter().chain(&tcp).all(|d| closed.inputs.iter().any(|v| v.name == *d)));
        // No name twice in any FMU.
        for kind in Kind::ALL {
            let mut all: Vec<String> = variables(&m, kind).all().map(|v| v.name.clone()).collect();
            let n = all.len();
            all.sort();
            all.dedup();
            assert_eq!(all.len(), n, "{}", kind.name());
        }
    }

    #[test]
    fn every_column_has_its_unit() {
        let m = model();
        for c in crate::simulate::closed_loop::columns(&m, true) {
            let dimensionless = m
                .cylinders
                .iter()
                .any(|k| c == format!("valve_{}", k.name) || c == format!("spool_{}", k.name));
            assert_eq!(unit_of(&m, &c).is_none(), dimensionless, "{c}");
        }
        assert_eq!(unit_of(&m, "valve_cp1_estimate_lift_m3_per_s_sqrt_Pa"), Some("m3/(s.Pa0.5)"));
        assert_eq!(unit_of(&m, "inverse_bulk_modulus_estimate_lift_per_Pa"), Some("1/Pa"));
        assert_eq!(unit_of(&m, "viscous_pos_estimate_lift_N_s_per_m"), Some("N.s/m"));
    }

    #[test]
    fn the_guids_differ_by_kind_and_model() {
        let m = model();
        let g: Vec<String> = Kind::ALL.iter().map(|&k| guid(&m, k)).collect();
        assert!(g[0] != g[1] && g[1] != g[2] && g[0] != g[2]);
        let mut other = m.clone();
        other.fingerprint ^= 1;
        assert_ne!(guid(&other, Kind::Plant), g[0]);
    }
}
