//! `modelDescription.xml`: the variable table as the generic layer's
//! [`ModelDescription`], written by its one writer and checked by its checker.
//!
//! The repository carries the generated file at its root; the tests and `fmu-pack` check it
//! against the table with [`check_model_description`].

use super::config::{self, ENUMERATIONS, MODEL_IDENTIFIER, MODEL_NAME, UNITS};
use super::variables::variables;
use fmi::description::{ModelDescription, ScalarVariable};
use std::sync::OnceLock;

pub use fmi::fmi2::check::{Declared, declared_variables};

/// The model description of the table.
pub fn description() -> ModelDescription<'static> {
    let version = env!("CARGO_PKG_VERSION");
    ModelDescription {
        model_name: MODEL_NAME,
        model_identifier: MODEL_IDENTIFIER,
        description: config::DESCRIPTION,
        author: Some(config::AUTHOR),
        version,
        generation_tool: format!("wormgear {version}"),
        units: UNITS.to_vec(),
        enumerations: ENUMERATIONS,
        log_categories: config::log_categories().copied().collect(),
        default_experiment: config::DEFAULT_EXPERIMENT,
        variables: variables()
            .iter()
            .map(|v| ScalarVariable {
                name: &v.name,
                value_reference: v.value_reference,
                description: &v.description,
                causality: v.causality,
                variability: v.variability,
                kind: v.kind,
                declared_type: v.declared_type,
                unit: v.unit,
                display_unit: v.display_unit,
                start: v.start,
                depends_on: v.depends_on,
                derivative_of: v.derivative_of,
            })
            .collect(),
        states: super::variables::STATES.to_vec(),
        indicators: variables()
            .iter()
            .filter(|v| matches!(v.binding, super::variables::Binding::Indicator(_)))
            .map(|v| v.name.as_str())
            .collect(),
    }
}

/// The GUID: a hash of the model description itself, so that any change to the variable
/// table gives a new GUID and stale binaries refuse a newer description.
pub fn guid() -> &'static str {
    static GUID: OnceLock<String> = OnceLock::new();
    GUID.get_or_init(|| fmi::guid_of(&description().xml("{GUID}")))
}

/// The complete modelDescription.xml.
pub fn model_description() -> String {
    description().xml(guid())
}

/// The complete FMI 3.0 modelDescription.xml (of WormGear-fmi3.fmu): the same table, the
/// same GUID as its instantiationToken.
pub fn model_description3() -> String {
    description().xml3(guid(), super::variables::VR_TIME)
}

/// Parses `xml` and lists every way it differs from the variable table (empty: identical).
pub fn check_model_description(xml: &str) -> Vec<String> {
    fmi::fmi2::check::differences(xml, &description(), guid())
}
