//! The one definition of every FMU variable. Value-reference dispatch, the generated
//! `modelDescription.xml`, its checks and the FMU documentation all read this table.

use crate::params::{PARAMETERS, ParamSpec};
use crate::stepper::SiOutputs;
use std::sync::OnceLock;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Real,
    Integer,
    Boolean,
    /// An Integer with the declared type `Formulation`.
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
    /// The FMI get/set function family the kind is accessed through.
    pub fn api(self) -> Kind {
        match self {
            Kind::Enumeration => Kind::Integer,
            k => k,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    Input,
    Output,
}

impl Causality {
    pub fn as_str(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::Input => "input",
            Causality::Output => "output",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    Fixed,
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

/// Which value a variable reads or writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Binding {
    /// Row of [`PARAMETERS`].
    Param(usize),
    Formulation,
    RelativeTolerance,
    AbsoluteTolerance,
    /// Maximum internal step (s); 0 = a tenth of the forcing period.
    MaxStep,
    Output(Output),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Output {
    MeshDeflection,
    Xn,
    XnDot,
    MeshForce,
    DynamicFactor,
    StaticMeshForce,
    SupportForce(usize),
    Displacement(usize),
    Velocity(usize),
    Rotation(usize),
    RotationRate(usize),
    Omega,
    ContactState,
    ImpactCount,
    InContact,
}

impl Output {
    /// Real-valued outputs.
    pub fn real(self, o: &SiOutputs) -> Option<f64> {
        Some(match self {
            Output::MeshDeflection => o.mesh_deflection,
            Output::Xn => o.xn,
            Output::XnDot => o.xn_dot,
            Output::MeshForce => o.mesh_force,
            Output::DynamicFactor => o.dynamic_factor,
            Output::StaticMeshForce => o.static_mesh_force,
            Output::SupportForce(i) => o.support_forces[i],
            Output::Displacement(i) => o.displacements[i],
            Output::Velocity(i) => o.velocities[i],
            Output::Rotation(i) => o.rotations[i],
            Output::RotationRate(i) => o.rotation_rates[i],
            Output::Omega => o.omega,
            _ => return None,
        })
    }

    pub fn integer(self, o: &SiOutputs) -> Option<i32> {
        match self {
            Output::ContactState => Some(o.contact.code()),
            // Saturates rather than wraps: an FMI Integer is 32-bit.
            Output::ImpactCount => Some(o.impacts.min(i32::MAX as u64) as i32),
            _ => None,
        }
    }

    pub fn boolean(self, o: &SiOutputs) -> Option<bool> {
        match self {
            Output::InContact => Some(o.contact != crate::model::Contact::Separated),
            _ => None,
        }
    }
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
}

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

pub const VR_FORMULATION: u32 = 40;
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
    let mut v = Vec::new();
    for (i, spec) in PARAMETERS.iter().enumerate() {
        let input = INPUTS.contains(&spec.name);
        let unit = unit_of(spec);
        v.push(Variable {
            name: spec.name.to_string(),
            // Stable: parameter rows are only ever appended.
            value_reference: 1 + i as u32,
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
        });
    }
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
    };
    v.push(param(
        "formulation",
        VR_FORMULATION,
        Kind::Enumeration,
        Variability::Fixed,
        None,
        1.0,
        "Equations of motion: 1 = Newton-consistent, 2 = seed-literal (as printed, diverges); docs/model.md section 3",
        Binding::Formulation,
    ));
    v.push(param(
        "solver_relative_tolerance",
        VR_RELATIVE_TOLERANCE,
        Kind::Real,
        Variability::Tunable,
        None,
        DEFAULT_RELATIVE_TOLERANCE,
        "Relative tolerance of the Dormand-Prince solver (fmi2SetupExperiment's tolerance sets it too)",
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
    let mut out = |name: String, vr, kind, unit: Option<&'static str>, desc: String, o| {
        let variability = if kind == Kind::Real {
            Variability::Continuous
        } else {
            Variability::Discrete
        };
        v.push(Variable {
            name,
            value_reference: vr,
            kind,
            causality: Causality::Output,
            variability,
            unit,
            display_unit: display_unit_of(unit),
            start: None,
            description: desc,
            binding: Binding::Output(o),
        });
    };
    let r = Kind::Real;
    out(
        "mesh_deflection".into(),
        100,
        r,
        Some("m"),
        "Dynamic mesh deflection Xn along the line of action".into(),
        Output::MeshDeflection,
    );
    out(
        "xn".into(),
        101,
        r,
        None,
        "Dimensionless mesh deflection xn = Xn / b_c".into(),
        Output::Xn,
    );
    out(
        "xn_dot".into(),
        102,
        r,
        None,
        "Dimensionless mesh deflection rate dxn/dtau".into(),
        Output::XnDot,
    );
    out(
        "mesh_force".into(),
        103,
        r,
        Some("N"),
        "Dynamic mesh force Fm = Kn f(Xn) + Cn Xn'".into(),
        Output::MeshForce,
    );
    out(
        "dynamic_factor".into(),
        104,
        r,
        None,
        "Dynamic factor: mesh force over the static mesh force (0 when that is 0)".into(),
        Output::DynamicFactor,
    );
    out(
        "static_mesh_force".into(),
        105,
        r,
        Some("N"),
        "Static mesh force of the mean load path for the current torques".into(),
        Output::StaticMeshForce,
    );
    let axes = ["worm_x", "worm_y", "worm_z", "wheel_x", "wheel_y", "wheel_z"];
    for (i, a) in axes.iter().enumerate() {
        let i32_ = i as u32;
        out(
            format!("support_force_{a}"),
            110 + i32_,
            r,
            Some("N"),
            format!(
                "Support force on the {} (spring with clearance plus damper)",
                a.replace('_', " ")
            ),
            Output::SupportForce(i),
        );
        out(
            format!("displacement_{a}"),
            120 + i32_,
            r,
            Some("m"),
            format!("Translational displacement of the {}", a.replace('_', " ")),
            Output::Displacement(i),
        );
        out(
            format!("velocity_{a}"),
            130 + i32_,
            r,
            Some("m/s"),
            format!("Translational velocity of the {}", a.replace('_', " ")),
            Output::Velocity(i),
        );
    }
    for (i, body) in ["worm", "wheel"].iter().enumerate() {
        let i32_ = i as u32;
        out(
            format!("rotation_{body}"),
            140 + i32_,
            r,
            Some("rad"),
            format!("Vibratory rotation of the {body} about its nominal rotation"),
            Output::Rotation(i),
        );
        out(
            format!("rotation_rate_{body}"),
            142 + i32_,
            r,
            Some("rad/s"),
            format!("Vibratory rotation rate of the {body}"),
            Output::RotationRate(i),
        );
    }
    out(
        "omega".into(),
        150,
        r,
        None,
        "Dimensionless mesh frequency omega = z1 speed / omega_n".into(),
        Output::Omega,
    );
    out(
        "contact_state".into(),
        160,
        Kind::Integer,
        None,
        "Flank contact: 1 drive side, 0 separated, -1 back side".into(),
        Output::ContactState,
    );
    out(
        "impact_count".into(),
        161,
        Kind::Integer,
        None,
        "Impacts (entries into flank contact, both sides) since the start".into(),
        Output::ImpactCount,
    );
    out(
        "in_contact".into(),
        162,
        Kind::Boolean,
        None,
        "True while the flanks are in contact (either side)".into(),
        Output::InContact,
    );
    v
}

/// All variables, in modelDescription order.
pub fn variables() -> &'static [Variable] {
    static TABLE: OnceLock<Vec<Variable>> = OnceLock::new();
    TABLE.get_or_init(build)
}

/// Looks a variable up by the API family (Real, Integer, Boolean) and value reference.
pub fn find(api: Kind, vr: u32) -> Option<&'static Variable> {
    variables()
        .iter()
        .find(|v| v.value_reference == vr && v.kind.api() == api)
}

/// The 1-based index of a variable in ModelVariables.
pub fn index_of(var: &Variable) -> usize {
    variables()
        .iter()
        .position(|v| v == var)
        .expect("variable from the table")
        + 1
}
