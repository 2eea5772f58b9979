//! `modelDescription.xml`: generated from the variable table, and checked against it.
//!
//! The repository carries the generated file at its root. `check_model_description` parses
//! a file with serde_xml_rs and lists every difference from the table; the tests and
//! `fmu-pack` both run it.

use super::variables::{Causality, Kind, Variable, index_of, variables};
use serde::Deserialize;
use std::fmt::Write;
use std::sync::OnceLock;

pub const MODEL_NAME: &str = "WormGear";
pub const MODEL_IDENTIFIER: &str = "WormGear";

/// The log categories: the model's, then the FMI layer's status categories.
pub fn log_categories() -> impl Iterator<Item = &'static (&'static str, &'static str)> {
    fmi2::instance::log_categories::<super::slave::Slave>()
}

/// DefaultExperiment: about 390 forcing periods at the default ω = 1.2.
pub const DEFAULT_START_TIME: f64 = 0.0;
pub const DEFAULT_STOP_TIME: f64 = 0.05;
pub const DEFAULT_STEP_SIZE: f64 = 1e-5;
pub const DEFAULT_TOLERANCE: f64 = 1e-8;

/// A display unit: name and factor from the unit.
type DisplayUnit = Option<(&'static str, f64)>;

/// Unit definitions: name, SI base-unit exponents (kg, m, s, rad), display unit.
const UNITS: &[(&str, [i32; 4], DisplayUnit)] = &[
    ("m", [0, 1, 0, 0], None),
    ("m/s", [0, 1, -1, 0], None),
    ("s", [0, 0, 1, 0], None),
    ("kg", [1, 0, 0, 0], None),
    ("kg.m2", [1, 2, 0, 0], None),
    ("N", [1, 1, -2, 0], None),
    ("N/m", [1, 0, -2, 0], None),
    ("N.m", [1, 2, -2, 0], None),
    ("W", [1, 2, -3, 0], None),
    ("J", [1, 2, -2, 0], None),
    ("rad", [0, 0, 0, 1], Some(("deg", 57.29577951308232))),
    ("rad/s", [0, 0, -1, 1], Some(("rpm", 9.549296585513721))),
];

/// An enumeration item: name, value, description.
pub type Item = (&'static str, i32, &'static str);

/// Enumeration items of the `Formulation` type.
pub const FORMULATION_ITEMS: &[Item] = &[
    (
        "newton_consistent",
        1,
        "Newton-consistent equations (docs/model.md section 3), the default",
    ),
    (
        "seed_literal",
        2,
        "The seed's equations as printed (docs/model.md section 3); diverges for the defaults",
    ),
];

/// Enumeration items of the `ExcitationMode` type.
pub const EXCITATION_ITEMS: &[Item] = &[
    (
        "prescribed_frequency",
        1,
        "The mesh frequency is z1 times the prescribed worm_speed (docs/model.md section 8), the default",
    ),
    (
        "shaft_angle",
        2,
        "The mesh phase follows the worm's own angle; the rotations are states (docs/model.md section 8)",
    ),
];

/// The enumeration types: name and items.
pub const ENUMERATIONS: &[(&str, &[Item])] =
    &[("Formulation", FORMULATION_ITEMS), ("ExcitationMode", EXCITATION_ITEMS)];

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Shortest round-trip decimal form of a start value.
fn num(v: f64) -> String {
    format!("{v:?}")
}

fn body(guid: &str) -> String {
    let mut x = String::new();
    let version = env!("CARGO_PKG_VERSION");
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        x,
        r#"<fmiModelDescription fmiVersion="2.0" modelName="{MODEL_NAME}" guid="{guid}" description="8-DOF bending-torsional-axial worm-gear pair with backlash, support clearances, time-varying mesh stiffness and transmission error" author="wormgear" version="{version}" generationTool="wormgear {version}" variableNamingConvention="flat" numberOfEventIndicators="0">"#
    );
    let _ = writeln!(
        x,
        r#"  <CoSimulation modelIdentifier="{MODEL_IDENTIFIER}" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>"#
    );
    x.push_str("  <UnitDefinitions>\n");
    for (name, [kg, m, s, rad], display) in UNITS {
        let mut base = String::new();
        for (sym, e) in [("kg", kg), ("m", m), ("s", s), ("rad", rad)] {
            if *e != 0 {
                let _ = write!(base, r#" {sym}="{e}""#);
            }
        }
        let _ = write!(x, "    <Unit name=\"{}\">\n      <BaseUnit{base}/>\n", esc(name));
        if let Some((dn, factor)) = display {
            let _ = writeln!(x, "      <DisplayUnit name=\"{dn}\" factor=\"{}\"/>", num(*factor));
        }
        x.push_str("    </Unit>\n");
    }
    x.push_str("  </UnitDefinitions>\n  <TypeDefinitions>\n");
    for (type_name, items) in ENUMERATIONS {
        let _ = writeln!(x, "    <SimpleType name=\"{type_name}\">\n      <Enumeration>");
        for (name, value, desc) in *items {
            let _ = writeln!(
                x,
                "        <Item name=\"{name}\" value=\"{value}\" description=\"{}\"/>",
                esc(desc)
            );
        }
        x.push_str("      </Enumeration>\n    </SimpleType>\n");
    }
    x.push_str("  </TypeDefinitions>\n  <LogCategories>\n");
    for (name, desc) in log_categories() {
        let _ = writeln!(x, "    <Category name=\"{name}\" description=\"{}\"/>", esc(desc));
    }
    let _ = writeln!(
        x,
        "  </LogCategories>\n  <DefaultExperiment startTime=\"{}\" stopTime=\"{}\" tolerance=\"{}\" stepSize=\"{}\"/>",
        num(DEFAULT_START_TIME),
        num(DEFAULT_STOP_TIME),
        num(DEFAULT_TOLERANCE),
        num(DEFAULT_STEP_SIZE)
    );
    x.push_str("  <ModelVariables>\n");
    for v in variables() {
        x.push_str(&scalar_variable(v));
    }
    x.push_str("  </ModelVariables>\n  <ModelStructure>\n    <Outputs>\n");
    let outputs: Vec<usize> = variables()
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .map(index_of)
        .collect();
    // The inputs each output feeds through from (none: states only, so that a feedback
    // connection is no algebraic loop).
    for v in variables().iter().filter(|v| v.causality == Causality::Output) {
        let _ = writeln!(
            x,
            "      <Unknown index=\"{}\" dependencies=\"{}\"/>",
            index_of(v),
            dependency_indices(v)
        );
    }
    // Every output is initial="calculated", so every output is an initial unknown; in
    // Initialization Mode they depend on the parameters too, so no dependencies are listed
    // (the standard's default: all knowns).
    x.push_str("    </Outputs>\n    <InitialUnknowns>\n");
    for i in &outputs {
        let _ = writeln!(x, "      <Unknown index=\"{i}\"/>");
    }
    x.push_str("    </InitialUnknowns>\n  </ModelStructure>\n</fmiModelDescription>\n");
    x
}

/// The ModelVariables indices of the inputs `v` depends on, space-separated.
pub fn dependency_indices(v: &Variable) -> String {
    v.depends_on
        .iter()
        .map(|name| {
            let input = variables()
                .iter()
                .find(|i| i.name == *name && i.causality == Causality::Input)
                .unwrap_or_else(|| panic!("output {} depends on {name}, which is not an input", v.name));
            index_of(input).to_string()
        })
        .collect::<Vec<_>>()
        .join(" ")
}

fn scalar_variable(v: &Variable) -> String {
    let mut attrs = format!(
        "name=\"{}\" valueReference=\"{}\" description=\"{}\" causality=\"{}\" variability=\"{}\"",
        esc(&v.name),
        v.value_reference,
        esc(&v.description),
        v.causality.as_str(),
        v.variability.as_str()
    );
    if v.causality == Causality::Parameter {
        attrs.push_str(" initial=\"exact\"");
    }
    let mut ty = String::new();
    if let Some(t) = v.declared_type {
        let _ = write!(ty, " declaredType=\"{t}\"");
    }
    if let Some(u) = v.unit {
        let _ = write!(ty, " unit=\"{}\"", esc(u));
    }
    if let Some(d) = v.display_unit {
        let _ = write!(ty, " displayUnit=\"{d}\"");
    }
    if let Some(s) = v.start {
        let s = if v.kind == Kind::Real {
            num(s)
        } else {
            format!("{}", s as i64)
        };
        let _ = write!(ty, " start=\"{s}\"");
    }
    format!(
        "    <ScalarVariable {attrs}>\n      <{}{ty}/>\n    </ScalarVariable>\n",
        v.kind.xml_element()
    )
}

/// The GUID: a hash of the model description itself, so that any change to the variable
/// table gives a new GUID and stale binaries refuse a newer description.
pub fn guid() -> &'static str {
    static GUID: OnceLock<String> = OnceLock::new();
    GUID.get_or_init(|| fmi2::guid_of(&body("{GUID}")))
}

/// The complete modelDescription.xml.
pub fn model_description() -> String {
    body(guid())
}

// ---- checking a model description against the table, through serde_xml_rs ----

#[derive(Debug, Deserialize)]
struct Md {
    #[serde(rename = "@fmiVersion")]
    fmi_version: String,
    #[serde(rename = "@modelName")]
    model_name: String,
    #[serde(rename = "@guid")]
    guid: String,
    #[serde(rename = "@version")]
    version: Option<String>,
    #[serde(rename = "CoSimulation")]
    co_simulation: Cs,
    #[serde(rename = "LogCategories")]
    log_categories: LogCats,
    #[serde(rename = "DefaultExperiment")]
    default_experiment: DefExp,
    #[serde(rename = "ModelVariables")]
    model_variables: ModelVars,
    #[serde(rename = "ModelStructure")]
    model_structure: ModelStructure,
}

#[derive(Debug, Deserialize)]
struct Cs {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: String,
    #[serde(rename = "@canGetAndSetFMUstate")]
    can_get_and_set_fmu_state: Option<bool>,
    #[serde(rename = "@canSerializeFMUstate")]
    can_serialize_fmu_state: Option<bool>,
    #[serde(rename = "@canHandleVariableCommunicationStepSize")]
    variable_step: Option<bool>,
}

#[derive(Debug, Deserialize)]
struct LogCats {
    #[serde(rename = "Category", default)]
    categories: Vec<Named>,
}

#[derive(Debug, Deserialize)]
struct Named {
    #[serde(rename = "@name")]
    name: String,
}

#[derive(Debug, Deserialize)]
struct DefExp {
    #[serde(rename = "@startTime")]
    start_time: f64,
    #[serde(rename = "@stopTime")]
    stop_time: f64,
    #[serde(rename = "@stepSize")]
    step_size: f64,
    #[serde(rename = "@tolerance")]
    tolerance: f64,
}

#[derive(Debug, Deserialize)]
struct ModelVars {
    #[serde(rename = "ScalarVariable", default)]
    vars: Vec<Sv>,
}

#[derive(Debug, Deserialize)]
struct Sv {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@valueReference")]
    value_reference: u32,
    #[serde(rename = "@description")]
    description: Option<String>,
    #[serde(rename = "@causality")]
    causality: Option<String>,
    #[serde(rename = "@variability")]
    variability: Option<String>,
    #[serde(rename = "Real")]
    real: Option<TypeAttrs>,
    #[serde(rename = "Integer")]
    integer: Option<TypeAttrs>,
    #[serde(rename = "Boolean")]
    boolean: Option<TypeAttrs>,
    #[serde(rename = "Enumeration")]
    enumeration: Option<TypeAttrs>,
}

#[derive(Debug, Deserialize)]
struct TypeAttrs {
    #[serde(rename = "@unit")]
    unit: Option<String>,
    #[serde(rename = "@start")]
    start: Option<f64>,
}

#[derive(Debug, Deserialize)]
struct ModelStructure {
    #[serde(rename = "Outputs")]
    outputs: Option<Unknowns>,
    #[serde(rename = "InitialUnknowns")]
    initial_unknowns: Option<Unknowns>,
}

#[derive(Debug, Deserialize)]
struct Unknowns {
    #[serde(rename = "Unknown", default)]
    unknowns: Vec<Unknown>,
}

#[derive(Debug, Deserialize)]
struct Unknown {
    #[serde(rename = "@index")]
    index: usize,
    #[serde(rename = "@dependencies")]
    dependencies: Option<String>,
}

/// A variable as a model description declares it: name, type element, value reference.
pub type Declared = (String, &'static str, u32);

/// The model version of a model description and every variable it declares.
pub fn declared_variables(xml: &str) -> Result<(String, Vec<Declared>), String> {
    let md: Md = serde_xml_rs::from_str(xml).map_err(|e| format!("cannot parse the model description: {e}"))?;
    let vars = md
        .model_variables
        .vars
        .iter()
        .map(|sv| {
            let ty = match (&sv.real, &sv.integer, &sv.boolean, &sv.enumeration) {
                (Some(_), ..) => "Real",
                (_, Some(_), ..) => "Integer",
                (_, _, Some(_), _) => "Boolean",
                _ => "Enumeration",
            };
            (sv.name.clone(), ty, sv.value_reference)
        })
        .collect();
    Ok((md.version.unwrap_or_default(), vars))
}

/// Parses `xml` and lists every way it differs from the variable table (empty: identical).
pub fn check_model_description(xml: &str) -> Vec<String> {
    let md: Md = match serde_xml_rs::from_str(xml) {
        Ok(md) => md,
        Err(e) => return vec![format!("cannot parse the model description: {e}")],
    };
    let mut diffs = Vec::new();
    fn note(diffs: &mut Vec<String>, what: &str, ok: bool) {
        if !ok {
            diffs.push(what.to_string());
        }
    }
    macro_rules! expect {
        ($what:expr, $ok:expr $(,)?) => {
            note(&mut diffs, $what, $ok)
        };
    }
    expect!("fmiVersion must be 2.0", md.fmi_version == "2.0");
    expect!("modelName differs", md.model_name == MODEL_NAME);
    expect!(
        &format!("guid {} differs from the table's {}", md.guid, guid()),
        md.guid == guid()
    );
    expect!(
        "modelIdentifier differs",
        md.co_simulation.model_identifier == MODEL_IDENTIFIER
    );
    expect!(
        "canGetAndSetFMUstate must be true",
        md.co_simulation.can_get_and_set_fmu_state == Some(true)
    );
    expect!(
        "canSerializeFMUstate must be true",
        md.co_simulation.can_serialize_fmu_state == Some(true)
    );
    expect!(
        "canHandleVariableCommunicationStepSize must be true",
        md.co_simulation.variable_step == Some(true)
    );
    let cats: Vec<&str> = md.log_categories.categories.iter().map(|c| c.name.as_str()).collect();
    let want: Vec<&str> = log_categories().map(|c| c.0).collect();
    expect!(&format!("log categories {cats:?} differ from {want:?}"), cats == want);
    let de = &md.default_experiment;
    expect!(
        "DefaultExperiment differs",
        de.start_time == DEFAULT_START_TIME
            && de.stop_time == DEFAULT_STOP_TIME
            && de.step_size == DEFAULT_STEP_SIZE
            && de.tolerance == DEFAULT_TOLERANCE,
    );
    let table = variables();
    expect!(
        &format!(
            "{} variables in the file, {} in the table",
            md.model_variables.vars.len(),
            table.len()
        ),
        md.model_variables.vars.len() == table.len(),
    );
    for (sv, v) in md.model_variables.vars.iter().zip(table) {
        macro_rules! d {
            ($field:expr, $ok:expr) => {
                note(
                    &mut diffs,
                    &format!("variable `{}`: {} differs from the table", v.name, $field),
                    $ok,
                )
            };
        }
        d!("name", sv.name == v.name);
        d!("valueReference", sv.value_reference == v.value_reference);
        d!("description", sv.description.as_deref() == Some(v.description.as_str()));
        d!("causality", sv.causality.as_deref() == Some(v.causality.as_str()));
        d!("variability", sv.variability.as_deref() == Some(v.variability.as_str()));
        let ty = match v.kind {
            Kind::Real => &sv.real,
            Kind::Integer => &sv.integer,
            Kind::Boolean => &sv.boolean,
            Kind::Enumeration => &sv.enumeration,
        };
        match ty {
            None => d!("type element", false),
            Some(t) => {
                d!("unit", t.unit.as_deref() == v.unit);
                d!("start", t.start == v.start);
            }
        }
    }
    let outputs: Vec<usize> = table
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .map(index_of)
        .collect();
    let listed = |u: &Option<Unknowns>| {
        u.as_ref()
            .map(|u| u.unknowns.iter().map(|k| k.index).collect::<Vec<_>>())
    };
    expect!(
        "ModelStructure/Outputs differ",
        listed(&md.model_structure.outputs) == Some(outputs.clone())
    );
    if let Some(u) = &md.model_structure.outputs {
        for (k, v) in u
            .unknowns
            .iter()
            .zip(table.iter().filter(|v| v.causality == Causality::Output))
        {
            expect!(
                &format!(
                    "ModelStructure/Outputs: the dependencies of `{}` differ from the table",
                    v.name
                ),
                k.dependencies.as_deref() == Some(dependency_indices(v).as_str())
            );
        }
    }
    expect!(
        "ModelStructure/InitialUnknowns differ",
        listed(&md.model_structure.initial_unknowns) == Some(outputs)
    );
    diffs
}
