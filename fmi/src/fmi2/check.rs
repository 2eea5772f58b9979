//! Reads a `modelDescription.xml` (serde_xml_rs) and lists every way it differs from the
//! [`ModelDescription`] an FMU builds from its variable table: what a packer checks before
//! it ships a file, and what the tests check the committed files with.

use crate::description::{Causality, Kind, ModelDescription, ScalarVariable};
use serde::Deserialize;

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
    #[serde(rename = "LogCategories", default)]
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

#[derive(Debug, Default, Deserialize)]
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
    tolerance: Option<f64>,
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

impl Sv {
    /// The type element's name and attributes.
    fn typed(&self) -> (&'static str, Option<&TypeAttrs>) {
        match (&self.real, &self.integer, &self.boolean, &self.enumeration) {
            (Some(t), ..) => ("Real", Some(t)),
            (_, Some(t), ..) => ("Integer", Some(t)),
            (_, _, Some(t), _) => ("Boolean", Some(t)),
            (_, _, _, Some(t)) => ("Enumeration", Some(t)),
            _ => ("none", None),
        }
    }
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
    #[serde(rename = "Derivatives")]
    derivatives: Option<Unknowns>,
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

fn parse(xml: &str) -> Result<Md, String> {
    serde_xml_rs::from_str(xml).map_err(|e| format!("cannot parse the model description: {e}"))
}

/// A variable as a model description declares it: name, type element, value reference.
pub type Declared = (String, &'static str, u32);

/// The model version of a model description and every variable it declares.
pub fn declared_variables(xml: &str) -> Result<(String, Vec<Declared>), String> {
    let md = parse(xml)?;
    let vars = md
        .model_variables
        .vars
        .iter()
        .map(|sv| (sv.name.clone(), sv.typed().0, sv.value_reference))
        .collect();
    Ok((md.version.unwrap_or_default(), vars))
}

/// Parses `xml` and lists every way it differs from `want` with `guid` (empty: identical).
pub fn differences(xml: &str, want: &ModelDescription, guid: &str) -> Vec<String> {
    let md = match parse(xml) {
        Ok(md) => md,
        Err(e) => return vec![e],
    };
    let mut diffs = Vec::new();
    let mut expect = |what: String, ok: bool| {
        if !ok {
            diffs.push(what);
        }
    };
    header(&md, want, guid, &mut expect);
    for (sv, v) in md.model_variables.vars.iter().zip(&want.variables) {
        variable(sv, v, &mut expect);
    }
    structure(&md.model_structure, want, &mut expect);
    diffs
}

fn header(md: &Md, want: &ModelDescription, guid: &str, expect: &mut impl FnMut(String, bool)) {
    expect("fmiVersion must be 2.0".into(), md.fmi_version == "2.0");
    expect("modelName differs".into(), md.model_name == want.model_name);
    expect(
        format!("guid {} differs from the table's {guid}", md.guid),
        md.guid == guid,
    );
    let cs = &md.co_simulation;
    expect(
        "modelIdentifier differs".into(),
        cs.model_identifier == want.model_identifier,
    );
    for (name, value) in [
        ("canGetAndSetFMUstate", cs.can_get_and_set_fmu_state),
        ("canSerializeFMUstate", cs.can_serialize_fmu_state),
        ("canHandleVariableCommunicationStepSize", cs.variable_step),
    ] {
        expect(format!("{name} must be true"), value == Some(true));
    }
    let cats: Vec<&str> = md.log_categories.categories.iter().map(|c| c.name.as_str()).collect();
    let wanted: Vec<&str> = want.log_categories.iter().map(|c| c.0).collect();
    expect(
        format!("log categories {cats:?} differ from {wanted:?}"),
        cats == wanted,
    );
    let (de, d) = (&md.default_experiment, want.default_experiment);
    expect(
        "DefaultExperiment differs".into(),
        de.start_time == d.start && de.stop_time == d.stop && de.step_size == d.step && de.tolerance == d.tolerance,
    );
    let (n, m) = (md.model_variables.vars.len(), want.variables.len());
    expect(format!("{n} variables in the file, {m} in the table"), n == m);
}

fn variable(sv: &Sv, v: &ScalarVariable, expect: &mut impl FnMut(String, bool)) {
    let mut d = |field: &str, ok: bool| expect(format!("variable `{}`: {field} differs from the table", v.name), ok);
    d("name", sv.name == v.name);
    d("valueReference", sv.value_reference == v.value_reference);
    d("description", sv.description.as_deref() == Some(v.description));
    d("causality", sv.causality.as_deref() == Some(v.causality.as_str()));
    d("variability", sv.variability.as_deref() == Some(v.variability.as_str()));
    let (element, attrs) = sv.typed();
    d("type element", element == v.kind.xml_element());
    if let Some(t) = attrs {
        d("unit", t.unit.as_deref() == v.unit);
        let start = match v.kind {
            Kind::Real => v.start,
            // Integer starts are written as integers and read back as the same number.
            _ => v.start.map(|s| s as i64 as f64),
        };
        d("start", t.start == start);
    }
}

fn structure(ms: &ModelStructure, want: &ModelDescription, expect: &mut impl FnMut(String, bool)) {
    let outputs: Vec<(usize, &ScalarVariable)> = want
        .variables
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(k, v)| (k + 1, v))
        .collect();
    let indices: Vec<usize> = outputs.iter().map(|o| o.0).collect();
    let listed = |u: &Option<Unknowns>| {
        u.as_ref()
            .map(|u| u.unknowns.iter().map(|k| k.index).collect::<Vec<_>>())
    };
    expect(
        "ModelStructure/Outputs differ".into(),
        listed(&ms.outputs) == Some(indices.clone()),
    );
    if let Some(u) = &ms.outputs {
        for (k, (_, v)) in u.unknowns.iter().zip(&outputs) {
            expect(
                format!(
                    "ModelStructure/Outputs: the dependencies of `{}` differ from the table",
                    v.name
                ),
                k.dependencies.as_deref() == Some(want.dependency_indices(v).as_str()),
            );
        }
    }
    let _ = indices;
    expect(
        "ModelStructure/Derivatives differ".into(),
        listed(&ms.derivatives).unwrap_or_default() == want.derivative_indices(),
    );
    expect(
        "ModelStructure/InitialUnknowns differ".into(),
        listed(&ms.initial_unknowns) == Some(want.initial_unknown_indices()),
    );
}
