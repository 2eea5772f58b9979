//! The FMI 3.0 `modelDescription.xml`, written from the same [`ModelDescription`] as FMI
//! 2.0's (so both come from an FMU's one variable table): typed variables (Float64, Int32,
//! Boolean, Enumeration), the time as the one independent variable, and a ModelStructure by
//! value reference. The `CoSimulation` capabilities are this layer's, as in FMI 2.0: FMU
//! states and their serialization, variable communication steps, nothing else.

use super::Fmi3;
use crate::description::{Causality, Kind, ModelDescription, ScalarVariable, esc, num};
use crate::state_machine::Standard;
use std::fmt::Write;

impl ModelDescription<'_> {
    /// The complete FMI 3.0 file, with `token` as its instantiationToken and the time's value
    /// reference `time_vr`.
    pub fn xml3(&self, token: &str, time_vr: u32) -> String {
        let mut x = String::new();
        self.header3(&mut x, token);
        self.unit_definitions(&mut x);
        self.type_definitions3(&mut x);
        self.log_categories(&mut x, crate::logger::description3);
        self.default_experiment(&mut x);
        x.push_str("  <ModelVariables>\n");
        let _ = writeln!(
            x,
            r#"    <Float64 name="time" valueReference="{time_vr}" causality="independent" variability="continuous" unit="s" description="Simulation time"/>"#
        );
        for v in &self.variables {
            let derivative = v
                .derivative_of
                .map(|state| self.variables[self.index_of(state) - 1].value_reference);
            variable3(&mut x, v, derivative);
        }
        x.push_str("  </ModelVariables>\n");
        self.model_structure3(&mut x);
        x.push_str("</fmiModelDescription>\n");
        x
    }

    fn header3(&self, x: &mut String, token: &str) {
        let author = self
            .author
            .map(|a| format!(" author=\"{}\"", esc(a)))
            .unwrap_or_default();
        let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
        let _ = writeln!(
            x,
            r#"<fmiModelDescription fmiVersion="3.0" modelName="{}" instantiationToken="{token}" description="{}"{author} version="{}" generationTool="{}" variableNamingConvention="flat">"#,
            esc(self.model_name),
            esc(self.description),
            esc(self.version),
            esc(&self.generation_tool)
        );
        if !self.states.is_empty() {
            let _ = writeln!(
                x,
                r#"  <ModelExchange modelIdentifier="{}" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" needsCompletedIntegratorStep="false" providesEvaluateDiscreteStates="false"/>"#,
                esc(self.model_identifier)
            );
        }
        let _ = writeln!(
            x,
            r#"  <CoSimulation modelIdentifier="{}" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>"#,
            esc(self.model_identifier)
        );
    }

    fn type_definitions3(&self, x: &mut String) {
        let wrap = |name: &str| {
            (
                format!("    <EnumerationType name=\"{}\">", esc(name)),
                "    </EnumerationType>\n",
            )
        };
        self.enumeration_types(x, wrap, "      ");
    }

    /// Every output with the inputs it depends on directly (by value reference; empty: none,
    /// the states alone), and every output as an initial unknown (depending on every known,
    /// the standard's default, as the outputs depend on the parameters at initialization).
    fn model_structure3(&self, x: &mut String) {
        x.push_str("  <ModelStructure>\n");
        let outputs = || self.variables.iter().filter(|v| v.causality == Causality::Output);
        for v in outputs() {
            let deps: Vec<String> = v
                .depends_on
                .iter()
                .map(|name| {
                    let input = self
                        .variables
                        .iter()
                        .find(|i| i.name == *name && i.causality == Causality::Input)
                        .unwrap_or_else(|| panic!("output {} depends on {name}, which is not an input", v.name));
                    input.value_reference.to_string()
                })
                .collect();
            let _ = writeln!(
                x,
                "    <Output valueReference=\"{}\" dependencies=\"{}\"/>",
                v.value_reference,
                deps.join(" ")
            );
        }
        let vr = |k: usize| self.variables[k - 1].value_reference;
        for k in self.derivative_indices() {
            let _ = writeln!(x, "    <ContinuousStateDerivative valueReference=\"{}\"/>", vr(k));
        }
        for k in self.initial_unknown_indices() {
            let _ = writeln!(x, "    <InitialUnknown valueReference=\"{}\"/>", vr(k));
        }
        for name in &self.indicators {
            let _ = writeln!(
                x,
                "    <EventIndicator valueReference=\"{}\"/>",
                vr(self.index_of(name))
            );
        }
        x.push_str("  </ModelStructure>\n");
    }
}

fn variable3(x: &mut String, v: &ScalarVariable, derivative: Option<u32>) {
    let mut attrs = format!(
        " name=\"{}\" valueReference=\"{}\" description=\"{}\" causality=\"{}\" variability=\"{}\"",
        esc(v.name),
        v.value_reference,
        esc(v.description),
        v.causality.as_str(),
        v.variability.as_str()
    );
    if v.causality == Causality::Parameter {
        attrs.push_str(" initial=\"exact\"");
    }
    if let Some(vr) = derivative {
        let _ = write!(attrs, " derivative=\"{vr}\"");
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
        let s = match v.kind {
            Kind::Real => num(s),
            Kind::Boolean => (s != 0.0).to_string(),
            Kind::Integer | Kind::Enumeration => format!("{}", s as i64),
        };
        let _ = write!(attrs, " start=\"{s}\"");
    }
    let _ = writeln!(x, "    <{}{attrs}/>", Fmi3::type_name(v.kind));
}
