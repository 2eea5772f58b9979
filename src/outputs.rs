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
    /// Absolute shaft speeds (rad/s) and angles (rad) in each shaft's driving sense: the
    /// nominal motion plus the vibration. The wheel turns at the kinematic ratio z1/z2.
    pub worm_shaft_speed: f64,
    pub worm_shaft_angle: f64,
    pub wheel_shaft_speed: f64,
    pub wheel_shaft_angle: f64,
    /// Torque the mesh puts on each shaft (N·m), positive in the shaft's driving sense: on
    /// the worm it resists (about -a1 R1 Fm), on the wheel it drives (a3 R2 Fm).
    pub worm_mesh_torque: f64,
    pub wheel_mesh_torque: f64,
    /// Power (W) of the input torque on the worm shaft, delivered to the load torque on the
    /// wheel shaft, and dissipated by the dampers.
    pub input_power: f64,
    pub output_power: f64,
    pub dissipated_power: f64,
    /// Energy stored in the pair (J): kinetic (absolute speeds) and elastic.
    pub stored_energy: f64,
    /// Mesh frequency Omega (rad/s): z1 times the prescribed speed, or the shaft's.
    pub mesh_frequency: f64,
    /// Mesh phase (rad) reduced to [0, 2pi).
    pub mesh_phase: f64,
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
    /// The inputs it depends on directly (feedthrough within a communication point), in
    /// either excitation mode: ModelStructure's `dependencies`. Empty: states only.
    pub depends_on: &'static [&'static str],
    pub get: fn(&SiOutputs) -> OutputValue,
}

macro_rules! output_rows {
    ($( $vr:literal $name:literal $ty:ident $unit:expr, [$($dep:ident)*] $desc:literal => $field:ident $(. $index:literal)? $(| $o:ident | $expr:expr)?; )*) => {
        /// The FMU's outputs, in modelDescription.xml's order.
        pub const OUTPUTS: &[OutputSpec] = &[
            $( OutputSpec {
                value_reference: $vr,
                name: $name,
                output_type: OutputType::$ty,
                unit: $unit,
                description: $desc,
                field: stringify!($field),
                depends_on: &[$(stringify!($dep)),*],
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
const NM: Option<&str> = Some("N.m");
const W: Option<&str> = Some("W");
const J: Option<&str> = Some("J");

output_rows! {
    100 "mesh_deflection" Real M, [] "Dynamic mesh deflection Xn along the line of action" => mesh_deflection;
    101 "xn" Real ONE, [] "Dimensionless mesh deflection xn = Xn / b_c" => xn;
    102 "xn_dot" Real ONE, [worm_speed] "Dimensionless mesh deflection rate dxn/dtau" => xn_dot;
    103 "mesh_force" Real N, [worm_speed] "Dynamic mesh force Fm = Kn f(Xn) + Cn Xn'" => mesh_force;
    104 "dynamic_factor" Real ONE, [input_torque load_torque worm_speed] "Dynamic factor: mesh force over the static mesh force (0 when that is 0 or too small to divide by)" => dynamic_factor;
    105 "static_mesh_force" Real N, [input_torque load_torque] "Static mesh force of the mean load path for the current torques" => static_mesh_force;
    110 "support_force_worm_x" Real N, [] "Support force on the worm x (spring with clearance plus damper)" => support_forces.0;
    120 "displacement_worm_x" Real M, [] "Translational displacement of the worm x" => displacements.0;
    130 "velocity_worm_x" Real MS, [] "Translational velocity of the worm x" => velocities.0;
    111 "support_force_worm_y" Real N, [] "Support force on the worm y (spring with clearance plus damper)" => support_forces.1;
    121 "displacement_worm_y" Real M, [] "Translational displacement of the worm y" => displacements.1;
    131 "velocity_worm_y" Real MS, [] "Translational velocity of the worm y" => velocities.1;
    112 "support_force_worm_z" Real N, [] "Support force on the worm z (spring with clearance plus damper)" => support_forces.2;
    122 "displacement_worm_z" Real M, [] "Translational displacement of the worm z" => displacements.2;
    132 "velocity_worm_z" Real MS, [] "Translational velocity of the worm z" => velocities.2;
    113 "support_force_wheel_x" Real N, [] "Support force on the wheel x (spring with clearance plus damper)" => support_forces.3;
    123 "displacement_wheel_x" Real M, [] "Translational displacement of the wheel x" => displacements.3;
    133 "velocity_wheel_x" Real MS, [] "Translational velocity of the wheel x" => velocities.3;
    114 "support_force_wheel_y" Real N, [] "Support force on the wheel y (spring with clearance plus damper)" => support_forces.4;
    124 "displacement_wheel_y" Real M, [] "Translational displacement of the wheel y" => displacements.4;
    134 "velocity_wheel_y" Real MS, [] "Translational velocity of the wheel y" => velocities.4;
    115 "support_force_wheel_z" Real N, [] "Support force on the wheel z (spring with clearance plus damper)" => support_forces.5;
    125 "displacement_wheel_z" Real M, [] "Translational displacement of the wheel z" => displacements.5;
    135 "velocity_wheel_z" Real MS, [] "Translational velocity of the wheel z" => velocities.5;
    140 "rotation_worm" Real RAD, [] "Vibratory rotation of the worm about its nominal rotation" => rotations.0;
    142 "rotation_rate_worm" Real RADS, [] "Vibratory rotation rate of the worm" => rotation_rates.0;
    141 "rotation_wheel" Real RAD, [] "Vibratory rotation of the wheel about its nominal rotation" => rotations.1;
    143 "rotation_rate_wheel" Real RADS, [] "Vibratory rotation rate of the wheel" => rotation_rates.1;
    150 "omega" Real ONE, [worm_speed] "Dimensionless mesh frequency omega = z1 speed / omega_n" => omega;
    160 "contact_state" Integer ONE, [] "Flank contact: 1 drive side, 0 separated, -1 back side" => contact_state |o| o.contact_state;
    // Saturates rather than wraps: an FMI Integer is 32-bit.
    161 "impact_count" Integer ONE, [] "Impacts (entries into flank contact, both sides) since the start" => impact_count |o| o.impact_count.min(i32::MAX as u64) as i32;
    162 "in_contact" Boolean ONE, [] "True while the flanks are in contact (either side)" => contact_state |o| o.contact_state != 0;
    170 "worm_shaft_speed" Real RADS, [worm_speed] "Absolute worm shaft speed (the worm port's speed output)" => worm_shaft_speed;
    171 "worm_shaft_angle" Real RAD, [] "Absolute worm shaft angle since the start" => worm_shaft_angle;
    172 "wheel_shaft_speed" Real RADS, [worm_speed] "Absolute wheel shaft speed in its driven sense (the wheel port's speed output)" => wheel_shaft_speed;
    173 "wheel_shaft_angle" Real RAD, [] "Absolute wheel shaft angle since the start, in its driven sense" => wheel_shaft_angle;
    174 "worm_mesh_torque" Real NM, [worm_speed] "Torque the mesh puts on the worm shaft, positive in its driving sense (resists: about -a1 R1 Fm)" => worm_mesh_torque;
    175 "wheel_mesh_torque" Real NM, [worm_speed] "Torque the mesh puts on the wheel shaft, positive in its driven sense (a3 R2 Fm)" => wheel_mesh_torque;
    176 "input_power" Real W, [input_torque worm_speed] "Power of the input torque on the worm shaft" => input_power;
    177 "output_power" Real W, [load_torque worm_speed] "Power delivered to the load torque on the wheel shaft" => output_power;
    178 "dissipated_power" Real W, [worm_speed] "Power dissipated by the mesh, support and (prescribed-frequency mode) torsional dampers" => dissipated_power;
    179 "stored_energy" Real J, [worm_speed] "Energy stored in the pair: kinetic (absolute speeds) and elastic (supports, mesh)" => stored_energy;
    180 "mesh_frequency" Real RADS, [worm_speed] "Mesh frequency Omega: z1 times the prescribed speed, or in shaft-angle mode the worm shaft's" => mesh_frequency;
    181 "mesh_phase" Real RAD, [] "Mesh phase of the excitation, reduced to [0, 2 pi)" => mesh_phase;
}
