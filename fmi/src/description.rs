//! The model description as data, for every FMU on this layer: an FMU describes itself as a
//! [`ModelDescription`] built from its own variable table, and the writers of each standard
//! write it (FMI 2.0's `modelDescription.xml` in `fmi2/description.rs`, FMI 3.0's in
//! `fmi3/description.rs`), with the parts both share here (units, enumerations, log
//! categories, the default experiment, the dependencies). The capabilities are the layer's
//! own, so every FMU declares the same ones.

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
pub fn num(v: f64) -> String {
    format!("{v:?}")
}

impl<'a> ModelDescription<'a> {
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
