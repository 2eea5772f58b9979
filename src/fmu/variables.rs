//! The one definition of every FMU variable. Value-reference dispatch, the generated
//! `modelDescription.xml`, its checks and the FMU documentation all read this table.

use crate::outputs::{OUTPUTS, OutputType};
use crate::params::{PARAMETERS, ParamSpec};
pub use fmi::description::{Causality, Kind, Variability};
use std::collections::HashMap;
use std::sync::OnceLock;

/// Which value a variable reads or writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Binding {
    /// Row of [`PARAMETERS`].
    Param(usize),
    Formulation,
    Excitation,
    RelativeTolerance,
    AbsoluteTolerance,
    /// Maximum internal step (s); 0 = a tenth of the forcing period.
    MaxStep,
    /// Row of [`OUTPUTS`].
    Output(usize),
    /// The time derivative of the k-th velocity of the state vector (an acceleration).
    Acceleration(usize),
    /// The k-th event indicator (src/exchange.rs's order).
    Indicator(usize),
}

#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    pub name: String,
    pub value_reference: u32,
    pub kind: Kind,
    pub causality: Causality,
    pub variability: Variability,
    /// Unit name from the unit definitions; `None` for dimensionless.
    pub unit: Option<&'static str>,
    pub display_unit: Option<&'static str>,
    /// Start value (parameters and inputs); outputs are calculated.
    pub start: Option<f64>,
    pub description: String,
    pub binding: Binding,
    /// The enumeration type of an Enumeration (a name of `config::ENUMERATIONS`).
    pub declared_type: Option<&'static str>,
    /// Outputs: the inputs it depends on directly (ModelStructure's `dependencies`).
    pub depends_on: &'static [&'static str],
    /// A state derivative (Model Exchange): the state it is the derivative of.
    pub derivative_of: Option<&'static str>,
}

/// The continuous states of Model Exchange, in the order of the model's state vector
/// (src/exchange.rs): the displacements and rotations, then their rates. Each is an output,
/// and each rate is the derivative of the state before it.
pub const STATES: [&str; 16] = [
    "displacement_worm_x",
    "displacement_worm_y",
    "displacement_worm_z",
    "displacement_wheel_x",
    "displacement_wheel_y",
    "displacement_wheel_z",
    "rotation_worm",
    "rotation_wheel",
    "velocity_worm_x",
    "velocity_worm_y",
    "velocity_worm_z",
    "velocity_wheel_x",
    "velocity_wheel_y",
    "velocity_wheel_z",
    "rotation_rate_worm",
    "rotation_rate_wheel",
];

/// The derivatives of the rates: local variables (name, value reference, unit).
const ACCELERATIONS: [(&str, u32, &str); 8] = [
    ("acceleration_worm_x", 190, "m/s2"),
    ("acceleration_worm_y", 191, "m/s2"),
    ("acceleration_worm_z", 192, "m/s2"),
    ("acceleration_wheel_x", 193, "m/s2"),
    ("acceleration_wheel_y", 194, "m/s2"),
    ("acceleration_wheel_z", 195, "m/s2"),
    ("rotation_acceleration_worm", 196, "rad/s2"),
    ("rotation_acceleration_wheel", 197, "rad/s2"),
];

/// Parameters that may change between communication steps: they leave the time and length
/// scales (ω_n, b_c, geometry) alone, so the running state keeps its meaning.
const TUNABLE: &[&str] = &[
    "mesh_damping_ratio",
    "support_damping_ratio",
    "worm_torsional_damping_ratio",
    "wheel_torsional_damping_ratio",
    "mesh_stiffness_fluctuation",
    "mesh_stiffness_phase",
    "transmission_error_amplitude",
    "transmission_error_phase",
    "load_torque_fluctuation",
];

/// The FMU's inputs, held constant over a communication step.
pub const INPUTS: &[&str] = &["input_torque", "load_torque", "worm_speed"];

/// The independent variable (time) of the FMI 3.0 description: no row of the table, the
/// layer answers for it.
pub const VR_TIME: u32 = 0;
pub const VR_FORMULATION: u32 = 40;
pub const VR_EXCITATION: u32 = 44;
pub const VR_RELATIVE_TOLERANCE: u32 = 41;
pub const VR_ABSOLUTE_TOLERANCE: u32 = 42;
pub const VR_MAX_STEP: u32 = 43;

/// Default solver settings of the FMU.
pub const DEFAULT_RELATIVE_TOLERANCE: f64 = 1e-8;
pub const DEFAULT_ABSOLUTE_TOLERANCE: f64 = 1e-10;

fn unit_of(spec: &ParamSpec) -> Option<&'static str> {
    if spec.unit == "1" { None } else { Some(spec.unit) }
}

fn display_unit_of(unit: Option<&str>) -> Option<&'static str> {
    match unit {
        Some("rad") => Some("deg"),
        Some("rad/s") => Some("rpm"),
        _ => None,
    }
}

fn build() -> Vec<Variable> {
    let mut v = parameter_variables();
    v.extend(setting_variables());
    v.extend(output_variables());
    v.extend(acceleration_variables());
    v.extend(indicator_variables());
    v
}

/// The first value reference of the event indicators.
pub const VR_INDICATORS: u32 = 200;

/// The event indicators as variables (FMI 3.0 declares each in ModelStructure): the mesh's
/// xn ∓ b, then each support's q ∓ bj, in units of b_c.
fn indicator_variables() -> Vec<Variable> {
    const SUPPORTS: [&str; 6] = ["worm_x", "worm_y", "worm_z", "wheel_x", "wheel_y", "wheel_z"];
    (0..crate::me_point::INDICATORS)
        .map(|k| {
            let (name, what) = match k {
                0 => ("indicator_mesh_drive".to_string(), "xn - b: positive in drive-side flank contact".to_string()),
                1 => ("indicator_mesh_back".to_string(), "xn + b: negative in back-side flank contact".to_string()),
                _ => {
                    let (support, upper) = (SUPPORTS[(k - 2) / 2], k % 2 == 0);
                    let name = format!("indicator_{support}_{}", if upper { "upper" } else { "lower" });
                    let what = if upper { "q - bj: positive beyond the upper clearance" } else { "q + bj: negative beyond the lower clearance" };
                    (name, format!("{what} of the {support} support"))
                }
            };
            Variable {
                name,
                value_reference: VR_INDICATORS + k as u32,
                kind: Kind::Real,
                causality: Causality::Local,
                variability: Variability::Continuous,
                unit: None,
                display_unit: None,
                start: None,
                description: format!("Event indicator {k}, in units of b_c: {what} (a continuous residual, never exactly 0 under Model Exchange)"),
                binding: Binding::Indicator(k),
                declared_type: None,
                depends_on: &[],
                derivative_of: None,
            }
        })
        .collect()
}

/// The state derivatives no output is: the accelerations.
fn acceleration_variables() -> Vec<Variable> {
    ACCELERATIONS
        .iter()
        .enumerate()
        .map(|(k, (name, vr, unit))| Variable {
            name: name.to_string(),
            value_reference: *vr,
            kind: Kind::Real,
            causality: Causality::Local,
            variability: Variability::Continuous,
            unit: Some(unit),
            display_unit: None,
            start: None,
            description: format!(
                "Time derivative of {} (the state derivative of Model Exchange)",
                STATES[8 + k]
            ),
            binding: Binding::Acceleration(k),
            declared_type: None,
            depends_on: &[],
            derivative_of: Some(STATES[8 + k]),
        })
        .collect()
}

/// Every model parameter: an input if it is one of [`INPUTS`], else a fixed or tunable
/// parameter.
fn parameter_variables() -> Vec<Variable> {
    let mut v = Vec::new();
    for (i, spec) in PARAMETERS.iter().enumerate() {
        let input = INPUTS.contains(&spec.name);
        let unit = unit_of(spec);
        v.push(Variable {
            name: spec.name.to_string(),
            value_reference: spec.id,
            kind: Kind::Real,
            causality: if input { Causality::Input } else { Causality::Parameter },
            variability: if input {
                Variability::Continuous
            } else if TUNABLE.contains(&spec.name) {
                Variability::Tunable
            } else {
                Variability::Fixed
            },
            unit,
            display_unit: display_unit_of(unit),
            start: Some(spec.default),
            description: spec.description.to_string(),
            binding: Binding::Param(i),
            declared_type: None,
            depends_on: &[],
            derivative_of: None,
        });
    }
    v
}

/// The equations, the excitation and the solver settings.
fn setting_variables() -> Vec<Variable> {
    let mut v = Vec::new();
    let param = |name: &str, vr, kind, variability, unit, start, desc: &str, binding| Variable {
        name: name.to_string(),
        value_reference: vr,
        kind,
        causality: Causality::Parameter,
        variability,
        unit,
        display_unit: None,
        start: Some(start),
        description: desc.to_string(),
        binding,
        declared_type: None,
        depends_on: &[],
        derivative_of: None,
    };
    v.push(Variable {
        declared_type: Some("Formulation"),
        ..param(
            "formulation",
            VR_FORMULATION,
            Kind::Enumeration,
            Variability::Fixed,
            None,
            1.0,
            "Equations of motion: 1 = Newton-consistent, 2 = seed-literal (as printed, diverges); docs/model.md section 3",
            Binding::Formulation,
        )
    });
    v.push(param(
        "solver_relative_tolerance",
        VR_RELATIVE_TOLERANCE,
        Kind::Real,
        Variability::Tunable,
        None,
        DEFAULT_RELATIVE_TOLERANCE,
        "Relative tolerance of the Dormand-Prince solver (the experiment's tolerance sets it too: fmi2SetupExperiment, fmi3EnterInitializationMode)",
        Binding::RelativeTolerance,
    ));
    v.push(param(
        "solver_absolute_tolerance",
        VR_ABSOLUTE_TOLERANCE,
        Kind::Real,
        Variability::Tunable,
        None,
        DEFAULT_ABSOLUTE_TOLERANCE,
        "Absolute tolerance of the solver, in units of the characteristic length b_c",
        Binding::AbsoluteTolerance,
    ));
    v.push(param(
        "solver_max_step",
        VR_MAX_STEP,
        Kind::Real,
        Variability::Tunable,
        Some("s"),
        0.0,
        "Largest internal step; 0 means a tenth of the forcing period",
        Binding::MaxStep,
    ));
    v.push(Variable {
        declared_type: Some("ExcitationMode"),
        ..param(
            "excitation_mode",
            VR_EXCITATION,
            Kind::Enumeration,
            Variability::Fixed,
            None,
            1.0,
            "What sets the mesh phase: 1 = prescribed frequency (worm_speed, the bifurcation study's mode), 2 = shaft angle (the worm's own angle: for a drivetrain); docs/model.md section 8",
            Binding::Excitation,
        )
    });
    v
}

/// Every output of [`OUTPUTS`].
fn output_variables() -> Vec<Variable> {
    let mut v = Vec::new();
    for (i, o) in OUTPUTS.iter().enumerate() {
        let (kind, variability) = match o.output_type {
            OutputType::Real => (Kind::Real, Variability::Continuous),
            OutputType::Integer => (Kind::Integer, Variability::Discrete),
            OutputType::Boolean => (Kind::Boolean, Variability::Discrete),
        };
        v.push(Variable {
            name: o.name.to_string(),
            value_reference: o.value_reference,
            kind,
            causality: Causality::Output,
            variability,
            unit: o.unit,
            display_unit: display_unit_of(o.unit),
            start: None,
            description: o.description.to_string(),
            binding: Binding::Output(i),
            declared_type: None,
            depends_on: o.depends_on,
            // A rate is the derivative of the state eight places before it.
            derivative_of: STATES
                .iter()
                .position(|s| *s == o.name)
                .filter(|&k| k >= 8)
                .map(|k| STATES[k - 8]),
        });
    }
    v
}

/// All variables, in modelDescription order.
pub fn variables() -> &'static [Variable] {
    static TABLE: OnceLock<Vec<Variable>> = OnceLock::new();
    TABLE.get_or_init(build)
}

/// Looks a variable up by the API family (Real, Integer, Boolean) and value reference.
pub fn find(api: Kind, vr: u32) -> Option<&'static Variable> {
    static INDEX: OnceLock<HashMap<(Kind, u32), usize>> = OnceLock::new();
    let index = INDEX.get_or_init(|| {
        let all = variables();
        let index: HashMap<_, _> = all
            .iter()
            .enumerate()
            .map(|(i, v)| ((v.kind.api(), v.value_reference), i))
            .collect();
        assert_eq!(index.len(), all.len(), "a (type, value reference) pair is used twice");
        index
    });
    index.get(&(api, vr)).map(|&i| &variables()[i])
}

/// Looks a variable up by value reference alone (FMI 3.0: unique across the types).
pub fn by_value_reference(vr: u32) -> Option<&'static Variable> {
    static INDEX: OnceLock<HashMap<u32, usize>> = OnceLock::new();
    let index = INDEX.get_or_init(|| {
        let all = variables();
        let index: HashMap<_, _> = all.iter().enumerate().map(|(i, v)| (v.value_reference, i)).collect();
        assert_eq!(index.len(), all.len(), "a value reference is used twice");
        assert!(
            !index.contains_key(&VR_TIME),
            "the time's value reference is a variable's"
        );
        index
    });
    index.get(&vr).map(|&i| &variables()[i])
}

/// The 1-based index of a variable in ModelVariables.
pub fn index_of(var: &Variable) -> usize {
    variables()
        .iter()
        .position(|v| v == var)
        .expect("variable from the table")
        + 1
}
