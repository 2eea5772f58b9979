//! FMI 2.0's `modelDescription.xml`: the one writer for every FMU on this layer, from the
//! [`ModelDescription`] an FMU builds from its own variable table. The capabilities in the
//! `CoSimulation` element are the layer's own (it provides FMU states and variable
//! communication steps, and nothing asynchronous), so every FMU declares the same ones.

use crate::description::{Causality, Kind, ModelDescription, ScalarVariable, esc, num};
use std::fmt::Write;

impl ModelDescription<'_> {
    /// The complete file, with `guid` in the header (an FMU hashes the text written with the
    /// placeholder `{GUID}` for its GUID: [`crate::guid_of`]).
    pub fn xml(&self, guid: &str) -> String {
        let mut x = String::new();
        self.header(&mut x, guid);
        self.unit_definitions(&mut x);
        self.type_definitions(&mut x);
        self.log_categories(&mut x, |_, d| d);
        self.default_experiment(&mut x);
        x.push_str("  <ModelVariables>\n");
        for v in &self.variables {
            let derivative = v.derivative_of.map(|state| self.index_of(state));
            scalar_variable(&mut x, v, derivative);
        }
        x.push_str("  </ModelVariables>\n");
        self.model_structure(&mut x);
        x.push_str("</fmiModelDescription>\n");
        x
    }

    fn header(&self, x: &mut String, guid: &str) {
        let author = self
            .author
            .map(|a| format!(" author=\"{}\"", esc(a)))
            .unwrap_or_default();
        let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
        let _ = writeln!(
            x,
            r#"<fmiModelDescription fmiVersion="2.0" modelName="{}" guid="{guid}" description="{}"{author} version="{}" generationTool="{}" variableNamingConvention="flat" numberOfEventIndicators="{}">"#,
            esc(self.model_name),
            esc(self.description),
            esc(self.version),
            esc(&self.generation_tool),
            self.indicators.len()
        );
        if !self.states.is_empty() {
            let _ = writeln!(
                x,
                r#"  <ModelExchange modelIdentifier="{}" needsExecutionTool="false" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>"#,
                esc(self.model_identifier)
            );
        }
        let _ = writeln!(
            x,
            r#"  <CoSimulation modelIdentifier="{}" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>"#,
            esc(self.model_identifier)
        );
    }

    fn type_definitions(&self, x: &mut String) {
        let wrap = |name: &str| {
            let open = format!("    <SimpleType name=\"{}\">\n      <Enumeration>", esc(name));
            (open, "      </Enumeration>\n    </SimpleType>\n")
        };
        self.enumeration_types(x, wrap, "        ");
    }

    /// Every output with the inputs it depends on directly (none: the states alone, so that a
    /// feedback connection is no algebraic loop); the state derivatives in the order of the
    /// state vector (depending on every known, the default); and the initial unknowns: every
    /// output and every local derivative (all initial="calculated"), in index order, with
    /// no dependencies listed (in Initialization Mode they depend on the parameters too: the
    /// standard's default, all knowns).
    fn model_structure(&self, x: &mut String) {
        x.push_str("  <ModelStructure>\n    <Outputs>\n");
        for k in self.indices_of(Causality::Output) {
            let _ = writeln!(
                x,
                "      <Unknown index=\"{k}\" dependencies=\"{}\"/>",
                self.dependency_indices(&self.variables[k - 1])
            );
        }
        x.push_str("    </Outputs>\n");
        if !self.states.is_empty() {
            x.push_str("    <Derivatives>\n");
            for k in self.derivative_indices() {
                let _ = writeln!(x, "      <Unknown index=\"{k}\"/>");
            }
            x.push_str("    </Derivatives>\n");
        }
        x.push_str("    <InitialUnknowns>\n");
        for k in self.initial_unknown_indices() {
            let _ = writeln!(x, "      <Unknown index=\"{k}\"/>");
        }
        x.push_str("    </InitialUnknowns>\n  </ModelStructure>\n");
    }
}

fn scalar_variable(x: &mut String, v: &ScalarVariable, derivative: Option<usize>) {
    let initial = if v.causality == Causality::Parameter {
        " initial=\"exact\""
    } else {
        ""
    };
    let _ = writeln!(
        x,
        "    <ScalarVariable name=\"{}\" valueReference=\"{}\" description=\"{}\" causality=\"{}\" variability=\"{}\"{initial}>",
        esc(v.name),
        v.value_reference,
        esc(v.description),
        v.causality.as_str(),
        v.variability.as_str()
    );
    let mut attrs = String::new();
    if let Some(k) = derivative {
        let _ = write!(attrs, " derivative=\"{k}\"");
    }
    if let Some(t) = v.declared_type {
        let _ = write!(attrs, " declaredType=\"{}\"", esc(t));
    }
    if let Some(u) = v.unit {
        let _ = write!(attrs, " unit=\"{}\"", esc(u));
    }
    if let Some(d) = v.display_unit {
        let _ = write!(attrs, " displayUnit=\"{}\"", esc(d));
    }
    if let Some(s) = v.start {
        let s = if v.kind == Kind::Real {
            num(s)
        } else {
            format!("{}", s as i64)
        };
        let _ = write!(attrs, " start=\"{s}\"");
    }
    let _ = writeln!(x, "      <{}{attrs}/>\n    </ScalarVariable>", v.kind.xml_element());
}
