//! `modelDescription.xml` of an FMU (FMI 2.0, co-simulation only) and its GUID.

use super::{variables, Causality, Kind, Type};
use crate::codegen::model::Model;
use std::fmt::Write;

/// `text` with the five XML special characters as entities (`&amp;`, `&lt;`, `&gt;`,
/// `&quot;`, `&apos;`) and every control character but tab, newline and carriage return
/// dropped (XML 1.0 cannot hold them at all), for an attribute value.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for ch in text.chars() {
        match ch {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\t' | '\n' | '\r' => out.push(ch),
            c if c.is_control() => {}
            c => out.push(c),
        }
    }
    out
}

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
    // The FMU cannot save and restore its state (canGetAndSetFMUstate false: the plant's
    // engine and friction states are not serialisable here), keeps no history, and needs a
    // fixed step: a whole number of controller periods.
    let _ = writeln!(
        x,
        r#"  <CoSimulation modelIdentifier="{id}" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="false" canSerializeFMUstate="false" providesDirectionalDerivative="false"/>"#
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
