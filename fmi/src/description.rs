//! The one writer of `modelDescription.xml` (FMI 2.0 Co-Simulation) for every FMU on this
//! layer: an FMU describes itself as a [`ModelDescription`] built from its own variable
//! table, and [`ModelDescription::xml`] writes it. The capabilities in the `CoSimulation`
//! element are the layer's own (it provides FMU states and variable communication steps,
//! and nothing asynchronous), so every FMU declares the same ones.

use std::fmt::Write;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Causality {
    Parameter,
    Input,
    Output,
    /// Neither set nor connected: here, the state derivatives no output is.
    Local,
}

impl Causality {
    pub fn as_str(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Variability {
    /// Set before fmi2ExitInitializationMode only.
    Fixed,
    /// May change between communication steps.
    Tunable,
    Discrete,
    Continuous,
}

impl Variability {
    pub fn as_str(self) -> &'static str {
        match self {
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }
}

/// The type of a scalar variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Kind {
    Real,
    Integer,
    Boolean,
    /// An Integer with a declared enumeration type.
    Enumeration,
}

impl Kind {
    pub fn xml_element(self) -> &'static str {
        match self {
            Kind::Real => "Real",
            Kind::Integer => "Integer",
            Kind::Boolean => "Boolean",
            Kind::Enumeration => "Enumeration",
        }
    }

    /// The fmi2Get/fmi2Set family the kind is accessed through.
    pub fn api(self) -> Kind {
        match self {
            Kind::Enumeration => Kind::Integer,
            k => k,
        }
    }
}

/// A unit definition: its name, its SI base-unit exponents in the standard's order (kg, m,
/// s, A, K, mol, cd, rad; only the nonzero ones are written), and a display unit (name, factor
/// from the unit).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Unit {
    pub name: &'static str,
    pub base: &'static [(&'static str, i32)],
    pub display: Option<(&'static str, f64)>,
}

/// An enumeration type: its name and items (name, value, description).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Enumeration {
    pub name: &'static str,
    pub items: &'static [(&'static str, i32, &'static str)],
}

/// One `ScalarVariable`.
#[derive(Clone, Debug, PartialEq)]
pub struct ScalarVariable<'a> {
    pub name: &'a str,
    pub value_reference: u32,
    pub description: &'a str,
    pub causality: Causality,
    pub variability: Variability,
    pub kind: Kind,
    /// The enumeration type of an [`Kind::Enumeration`].
    pub declared_type: Option<&'a str>,
    /// A unit of [`ModelDescription::units`]; `None` for dimensionless.
    pub unit: Option<&'a str>,
    pub display_unit: Option<&'a str>,
    /// Parameters and inputs; outputs are calculated.
    pub start: Option<f64>,
    /// Outputs: the inputs they depend on directly, by name (ModelStructure's
    /// `dependencies`; none: the states alone).
    pub depends_on: &'a [&'a str],
    /// A state derivative: the state it is the derivative of, by name.
    pub derivative_of: Option<&'a str>,
}

/// `DefaultExperiment`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DefaultExperiment {
    pub start: f64,
    pub stop: f64,
    pub tolerance: Option<f64>,
    pub step: f64,
}

/// Everything a `modelDescription.xml` says, in the order it says it.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelDescription<'a> {
    pub model_name: &'a str,
    /// The `CoSimulation` element's modelIdentifier: the binary's name.
    pub model_identifier: &'a str,
    pub description: &'a str,
    pub author: Option<&'a str>,
    pub version: &'a str,
    pub generation_tool: String,
    pub units: Vec<Unit>,
    pub enumerations: &'a [Enumeration],
    /// (name, description), as fmi2SetDebugLogging accepts them.
    pub log_categories: Vec<(&'a str, &'a str)>,
    pub default_experiment: DefaultExperiment,
    pub variables: Vec<ScalarVariable<'a>>,
    /// Model Exchange: the continuous states by name, in the order of the state vector
    /// (empty: Co-Simulation only), and the event indicators' variables, in their order.
    pub states: Vec<&'a str>,
    pub indicators: Vec<&'a str>,
}

/// Escapes text for an XML attribute.
pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A number in its shortest round-trip form (what a reader parses back to the same bits).
pub(crate) fn num(v: f64) -> String {
    format!("{v:?}")
}

impl<'a> ModelDescription<'a> {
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

    pub(crate) fn default_experiment(&self, x: &mut String) {
        let d = self.default_experiment;
        let tolerance = d
            .tolerance
            .map(|t| format!(" tolerance=\"{}\"", num(t)))
            .unwrap_or_default();
        let _ = writeln!(
            x,
            "  <DefaultExperiment startTime=\"{}\" stopTime=\"{}\"{tolerance} stepSize=\"{}\"/>",
            num(d.start),
            num(d.stop),
            num(d.step)
        );
    }

    pub(crate) fn unit_definitions(&self, x: &mut String) {
        x.push_str("  <UnitDefinitions>\n");
        for u in &self.units {
            let mut base = String::new();
            for (symbol, e) in u.base.iter().filter(|(_, e)| *e != 0) {
                let _ = write!(base, r#" {symbol}="{e}""#);
            }
            let _ = write!(x, "    <Unit name=\"{}\">\n      <BaseUnit{base}/>\n", esc(u.name));
            if let Some((name, factor)) = u.display {
                let _ = writeln!(
                    x,
                    "      <DisplayUnit name=\"{}\" factor=\"{}\"/>",
                    esc(name),
                    num(factor)
                );
            }
            x.push_str("    </Unit>\n");
        }
        x.push_str("  </UnitDefinitions>\n");
    }

    fn type_definitions(&self, x: &mut String) {
        let wrap = |name: &str| {
            let open = format!("    <SimpleType name=\"{}\">\n      <Enumeration>", esc(name));
            (open, "      </Enumeration>\n    </SimpleType>\n")
        };
        self.enumeration_types(x, wrap, "        ");
    }

    /// TypeDefinitions of the enumerations (none: no element): each type between the lines
    /// `wrap(name)` gives, its items indented by `indent`. FMI 2.0 and 3.0 differ only there.
    pub(crate) fn enumeration_types(
        &self,
        x: &mut String,
        wrap: impl Fn(&str) -> (String, &'static str),
        indent: &str,
    ) {
        if self.enumerations.is_empty() {
            return;
        }
        x.push_str("  <TypeDefinitions>\n");
        for t in self.enumerations {
            let (open, close) = wrap(t.name);
            let _ = writeln!(x, "{open}");
            for (name, value, desc) in t.items {
                let _ = writeln!(
                    x,
                    "{indent}<Item name=\"{}\" value=\"{value}\" description=\"{}\"/>",
                    esc(name),
                    esc(desc)
                );
            }
            x.push_str(close);
        }
        x.push_str("  </TypeDefinitions>\n");
    }

    /// The LogCategories element; `describe` says how each category is described (FMI 3.0
    /// names the statuses its own way).
    pub(crate) fn log_categories(&self, x: &mut String, describe: fn(&str, &'a str) -> &'a str) {
        if self.log_categories.is_empty() {
            return;
        }
        x.push_str("  <LogCategories>\n");
        for &(name, desc) in &self.log_categories {
            let desc = describe(name, desc);
            let _ = writeln!(
                x,
                "    <Category name=\"{}\" description=\"{}\"/>",
                esc(name),
                esc(desc)
            );
        }
        x.push_str("  </LogCategories>\n");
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

    /// The 1-based index of the variable `name`.
    pub fn index_of(&self, name: &str) -> usize {
        self.variables
            .iter()
            .position(|v| v.name == name)
            .unwrap_or_else(|| panic!("no variable `{name}`"))
            + 1
    }

    /// The 1-based indices of the variables of `causality`, in order.
    pub fn indices_of(&self, causality: Causality) -> Vec<usize> {
        (1..=self.variables.len())
            .filter(|&k| self.variables[k - 1].causality == causality)
            .collect()
    }

    /// The 1-based indices of the state derivatives, in the order of the state vector.
    pub fn derivative_indices(&self) -> Vec<usize> {
        self.states
            .iter()
            .map(|state| {
                let k = self
                    .variables
                    .iter()
                    .position(|v| v.derivative_of == Some(*state))
                    .unwrap_or_else(|| panic!("the state `{state}` has no derivative"));
                k + 1
            })
            .collect()
    }

    /// ModelStructure's InitialUnknowns: the outputs, the states and the derivatives (all
    /// calculated at the start), in order.
    pub fn initial_unknown_indices(&self) -> Vec<usize> {
        (1..=self.variables.len())
            .filter(|&k| {
                let v = &self.variables[k - 1];
                v.causality == Causality::Output
                    || (v.causality == Causality::Local && (v.derivative_of.is_some() || self.states.contains(&v.name)))
            })
            .collect()
    }

    /// The 1-based ModelVariables indices of the inputs `v` depends on, space-separated.
    pub fn dependency_indices(&self, v: &ScalarVariable) -> String {
        v.depends_on
            .iter()
            .map(|name| {
                let k = self
                    .variables
                    .iter()
                    .position(|i| i.name == *name && i.causality == Causality::Input)
                    .unwrap_or_else(|| panic!("output {} depends on {name}, which is not an input", v.name));
                (k + 1).to_string()
            })
            .collect::<Vec<_>>()
            .join(" ")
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
