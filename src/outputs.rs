//! Every output, declared once.
//!
//! [`SiOutputs`] is the output record in SI units: what `Stepper::outputs` computes, what the
//! native API hands out (it is `WgOutputs` in include/wormgear.h: cbindgen.toml renames it, so
//! the C struct is this struct and cannot drift from it), and what the FMU's outputs read.
//! [`OUTPUTS`] is the FMU's table of them: one row per scalar output with its value
//! reference (explicit and stable), name, type, unit and description, and the function that
//! reads it. `fmi/variables.rs` turns the rows into ScalarVariables (and so into
//! modelDescription.xml and documentation/index.html); the FMU's getters dispatch on them.
//!
//! Adding an output: a field here and its row below, and its value in `Stepper::outputs`.
//! Nothing else. The tests check that every field has its rows and that no value reference
//! is used twice or changed without a new model version.

use crate::model::Contact;

/// Outputs in SI units at the model's current time.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SiOutputs {
    /// Time (s).
    pub time: f64,
    /// Dynamic mesh deflection Xn (m) and its dimensionless value xn = Xn / b_c.
    pub mesh_deflection: f64,
    pub xn: f64,
    /// dxn/dτ (dimensionless).
    pub xn_dot: f64,
    /// Dynamic mesh force Fm (N).
    pub mesh_force: f64,
    /// Fm over the static (mean load path) mesh force; 0 when that is 0 or too small to
    /// divide by.
    pub dynamic_factor: f64,
    /// Static mesh force of the mean load path (N).
    pub static_mesh_force: f64,
    /// Support forces (N): worm x, y, z, wheel x, y, z.
    pub support_forces: [f64; 6],
    /// Translational displacements (m) and velocities (m/s), same order.
    pub displacements: [f64; 6],
    pub velocities: [f64; 6],
    /// Vibratory rotations (rad) and their rates (rad/s): worm, wheel.
    pub rotations: [f64; 2],
    pub rotation_rates: [f64; 2],
    /// Dimensionless mesh frequency ω.
    pub omega: f64,
    /// Flank contact: 1 drive side, 0 separated, -1 back side.
    pub contact_state: i32,
    /// Impacts (entries into flank contact, both sides) since the start.
    pub impact_count: u64,
}

impl SiOutputs {
    pub fn contact(&self) -> Contact {
        match self.contact_state {
            1 => Contact::DriveSide,
            -1 => Contact::BackSide,
            _ => Contact::Separated,
        }
    }
}

/// The FMI type of an output.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputType {
    Real,
    Integer,
    Boolean,
}

/// An output's value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum OutputValue {
    Real(f64),
    Integer(i32),
    Boolean(bool),
}

impl OutputValue {
    pub fn output_type(self) -> OutputType {
        match self {
            OutputValue::Real(_) => OutputType::Real,
            OutputValue::Integer(_) => OutputType::Integer,
            OutputValue::Boolean(_) => OutputType::Boolean,
        }
    }
}

/// One scalar output of the FMU.
#[derive(Clone, Copy, Debug)]
pub struct OutputSpec {
    pub value_reference: u32,
    pub name: &'static str,
    pub output_type: OutputType,
    /// Unit of modelDescription.xml's unit definitions; `None` for dimensionless.
    pub unit: Option<&'static str>,
    pub description: &'static str,
    /// The record's fields this output reads (for the test that every field is read).
    pub field: &'static str,
    pub get: fn(&SiOutputs) -> OutputValue,
}

macro_rules! output_rows {
    ($( $vr:literal $name:literal $ty:ident $unit:expr, $desc:literal => $field:ident $(. $index:literal)? $(| $o:ident | $expr:expr)?; )*) => {
        /// The FMU's outputs, in modelDescription.xml's order.
        pub const OUTPUTS: &[OutputSpec] = &[
            $( OutputSpec {
                value_reference: $vr,
                name: $name,
                output_type: OutputType::$ty,
                unit: $unit,
                description: $desc,
                field: stringify!($field),
                get: output_rows!(@get $ty $field $(. $index)? $(| $o | $expr)?),
            }, )*
        ];
    };
    (@get $ty:ident $field:ident | $o:ident | $expr:expr) => { |$o: &SiOutputs| OutputValue::$ty($expr) };
    (@get Real $field:ident . $index:literal) => { |o: &SiOutputs| OutputValue::Real(o.$field[$index]) };
    (@get Real $field:ident) => { |o: &SiOutputs| OutputValue::Real(o.$field) };
}

const M: Option<&str> = Some("m");
const MS: Option<&str> = Some("m/s");
const N: Option<&str> = Some("N");
const RAD: Option<&str> = Some("rad");
const RADS: Option<&str> = Some("rad/s");
const ONE: Option<&str> = None;

output_rows! {
    100 "mesh_deflection" Real M, "Dynamic mesh deflection Xn along the line of action" => mesh_deflection;
    101 "xn" Real ONE, "Dimensionless mesh deflection xn = Xn / b_c" => xn;
    102 "xn_dot" Real ONE, "Dimensionless mesh deflection rate dxn/dtau" => xn_dot;
    103 "mesh_force" Real N, "Dynamic mesh force Fm = Kn f(Xn) + Cn Xn'" => mesh_force;
    104 "dynamic_factor" Real ONE, "Dynamic factor: mesh force over the static mesh force (0 when that is 0 or too small to divide by)" => dynamic_factor;
    105 "static_mesh_force" Real N, "Static mesh force of the mean load path for the current torques" => static_mesh_force;
    110 "support_force_worm_x" Real N, "Support force on the worm x (spring with clearance plus damper)" => support_forces.0;
    120 "displacement_worm_x" Real M, "Translational displacement of the worm x" => displacements.0;
    130 "velocity_worm_x" Real MS, "Translational velocity of the worm x" => velocities.0;
    111 "support_force_worm_y" Real N, "Support force on the worm y (spring with clearance plus damper)" => support_forces.1;
    121 "displacement_worm_y" Real M, "Translational displacement of the worm y" => displacements.1;
    131 "velocity_worm_y" Real MS, "Translational velocity of the worm y" => velocities.1;
    112 "support_force_worm_z" Real N, "Support force on the worm z (spring with clearance plus damper)" => support_forces.2;
    122 "displacement_worm_z" Real M, "Translational displacement of the worm z" => displacements.2;
    132 "velocity_worm_z" Real MS, "Translational velocity of the worm z" => velocities.2;
    113 "support_force_wheel_x" Real N, "Support force on the wheel x (spring with clearance plus damper)" => support_forces.3;
    123 "displacement_wheel_x" Real M, "Translational displacement of the wheel x" => displacements.3;
    133 "velocity_wheel_x" Real MS, "Translational velocity of the wheel x" => velocities.3;
    114 "support_force_wheel_y" Real N, "Support force on the wheel y (spring with clearance plus damper)" => support_forces.4;
    124 "displacement_wheel_y" Real M, "Translational displacement of the wheel y" => displacements.4;
    134 "velocity_wheel_y" Real MS, "Translational velocity of the wheel y" => velocities.4;
    115 "support_force_wheel_z" Real N, "Support force on the wheel z (spring with clearance plus damper)" => support_forces.5;
    125 "displacement_wheel_z" Real M, "Translational displacement of the wheel z" => displacements.5;
    135 "velocity_wheel_z" Real MS, "Translational velocity of the wheel z" => velocities.5;
    140 "rotation_worm" Real RAD, "Vibratory rotation of the worm about its nominal rotation" => rotations.0;
    142 "rotation_rate_worm" Real RADS, "Vibratory rotation rate of the worm" => rotation_rates.0;
    141 "rotation_wheel" Real RAD, "Vibratory rotation of the wheel about its nominal rotation" => rotations.1;
    143 "rotation_rate_wheel" Real RADS, "Vibratory rotation rate of the wheel" => rotation_rates.1;
    150 "omega" Real ONE, "Dimensionless mesh frequency omega = z1 speed / omega_n" => omega;
    160 "contact_state" Integer ONE, "Flank contact: 1 drive side, 0 separated, -1 back side" => contact_state |o| o.contact_state;
    // Saturates rather than wraps: an FMI Integer is 32-bit.
    161 "impact_count" Integer ONE, "Impacts (entries into flank contact, both sides) since the start" => impact_count |o| o.impact_count.min(i32::MAX as u64) as i32;
    162 "in_contact" Boolean ONE, "True while the flanks are in contact (either side)" => contact_state |o| o.contact_state != 0;
}
