//! The SI parameter table (docs/model.md §5).
//!
//! Every parameter is defined once, in [`PARAMETERS`]: its name, symbol, unit, default,
//! validity rule and description. The struct, the defaults, validation, the CLI's
//! `--set name=value` and the FMU's variable table all come from that one table.
//!
//! Damping is given as ratios, as docs/model.md §5 gives it: the mesh damping ratio ξp (the
//! study's parameter), one ratio ζ for each support mode (C = 2 ζ sqrt(K M)) and the two
//! torsional ratios ξ7 = Cθ1 / (2 I1 ωn), ξ8 = Cθ2 / (2 I2 ωn).

use crate::error::{Error, Result};
use std::f64::consts::FRAC_PI_2;

/// Which equations of motion to integrate.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Formulation {
    /// docs/model.md §3: derived from Newton's second law; conserves energy without damping.
    #[default]
    NewtonConsistent,
    /// docs/model.md §3: the seed's rows exactly as printed. Kept for comparison: its in-contact
    /// stiffness matrix has a negative eigenvalue, so it diverges for the defaults.
    SeedLiteral,
}

impl Formulation {
    pub const ALL: [Formulation; 2] = [Formulation::NewtonConsistent, Formulation::SeedLiteral];

    pub fn name(self) -> &'static str {
        match self {
            Formulation::NewtonConsistent => "newton-consistent",
            Formulation::SeedLiteral => "seed-literal",
        }
    }

    /// The integer code used by the FMU's enumeration (1-based, as FMI enumerations usually are).
    pub fn code(self) -> i32 {
        match self {
            Formulation::NewtonConsistent => 1,
            Formulation::SeedLiteral => 2,
        }
    }

    pub fn from_code(code: i32) -> Option<Self> {
        Self::ALL.into_iter().find(|f| f.code() == code)
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|f| f.name() == name)
    }
}

/// What sets the mesh phase (docs/model.md §8).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Excitation {
    /// The seed's assumption: the mesh frequency is z1 times the prescribed `worm_speed`, and
    /// the torsional dampers act on the vibration about that nominal motion. The default, and
    /// the bifurcation study's mode.
    #[default]
    PrescribedFrequency,
    /// The mesh phase is z1 times the worm's own angle: the rigid-body rotations are states,
    /// started at `initial_worm_speed` with the wheel at the kinematic ratio, and a speed the
    /// drivetrain imposes changes the excitation. For the FMU inside a drivetrain.
    ShaftAngle,
}

impl Excitation {
    pub const ALL: [Excitation; 2] = [Excitation::PrescribedFrequency, Excitation::ShaftAngle];

    pub fn name(self) -> &'static str {
        match self {
            Excitation::PrescribedFrequency => "prescribed-frequency",
            Excitation::ShaftAngle => "shaft-angle",
        }
    }

    /// The integer code of the FMU's enumeration (1-based).
    pub fn code(self) -> i32 {
        match self {
            Excitation::PrescribedFrequency => 1,
            Excitation::ShaftAngle => 2,
        }
    }

    pub fn from_code(code: i32) -> Option<Self> {
        Self::ALL.into_iter().find(|e| e.code() == code)
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|e| e.name() == name)
    }
}

/// How a parameter value is checked.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rule {
    /// Any finite value.
    Finite,
    /// Finite and > 0 (masses, stiffnesses, lengths).
    Positive,
    /// Finite and >= 0 (clearances, damping ratios, amplitudes).
    NonNegative,
    /// 0 <= v < 1 (a fluctuation that keeps the stiffness positive).
    UnitFraction,
    /// 0 < v < π/2 (the pressure angle).
    AcuteAngle,
    /// An integer >= 1 (tooth and thread counts).
    Count,
}

impl Rule {
    fn check(self, v: f64) -> std::result::Result<(), &'static str> {
        if !v.is_finite() {
            return Err("must be a finite number");
        }
        let ok = match self {
            Rule::Finite => true,
            Rule::Positive => v > 0.0,
            Rule::NonNegative => v >= 0.0,
            Rule::UnitFraction => (0.0..1.0).contains(&v),
            Rule::AcuteAngle => v > 0.0 && v < FRAC_PI_2,
            Rule::Count => v >= 1.0 && v.fract() == 0.0,
        };
        if ok { Ok(()) } else { Err(self.requirement()) }
    }

    pub fn requirement(self) -> &'static str {
        match self {
            Rule::Finite => "must be a finite number",
            Rule::Positive => "must be > 0",
            Rule::NonNegative => "must be >= 0",
            Rule::UnitFraction => "must be in [0, 1)",
            Rule::AcuteAngle => "must be in (0, pi/2) rad",
            Rule::Count => "must be an integer >= 1",
        }
    }
}

/// One row of the parameter table.
#[derive(Clone, Copy, Debug)]
pub struct ParamSpec {
    /// Stable identifier: never reused or renumbered (the FMU's value reference).
    pub id: u32,
    /// Name used by the API, the CLI and the FMU.
    pub name: &'static str,
    /// Symbol in docs/model.md.
    pub symbol: &'static str,
    /// SI unit, spelled as in modelDescription.xml (`1` for dimensionless).
    pub unit: &'static str,
    pub default: f64,
    pub rule: Rule,
    pub description: &'static str,
    pub get: fn(&Params) -> f64,
    pub set: fn(&mut Params, f64),
}

macro_rules! parameter_table {
    ($( $id:literal $field:ident, $sym:literal, $unit:literal, $default:expr, $rule:ident, $desc:literal; )*) => {
        /// SI parameters of the worm-gear pair. Build with `Params::default()` and change
        /// fields, or use [`Params::set`] by name; [`Params::validate`] checks every field.
        #[derive(Clone, Debug, PartialEq)]
        pub struct Params {
            $( #[doc = $desc] pub $field: f64, )*
            /// Which equations to integrate.
            pub formulation: Formulation,
            /// What sets the mesh phase.
            pub excitation: Excitation,
        }

        impl Default for Params {
            fn default() -> Self {
                Self { $( $field: $default, )* formulation: Formulation::default(), excitation: Excitation::default() }
            }
        }

        /// The parameter table: one row per SI parameter, in a stable order.
        pub static PARAMETERS: &[ParamSpec] = &[
            $( ParamSpec {
                id: $id,
                name: stringify!($field),
                symbol: $sym,
                unit: $unit,
                default: $default,
                rule: Rule::$rule,
                description: $desc,
                get: |p| p.$field,
                set: |p, v| p.$field = v,
            }, )*
        ];
    };
}

// Each row: the stable id (the FMU's value reference: append new rows with new ids, never
// renumber), the field, its symbol in docs/model.md, the SI unit, the default, the rule and
// the description.

/// Default worm speed: the one that puts the seed's ω = 1.2 on the defaults,
/// Ω = z1 · speed = 1.2 · sqrt(Km / M1).
pub const DEFAULT_WORM_SPEED: f64 = 16329.93161855452;

parameter_table! {
    1 characteristic_length, "b_c", "m", 1e-4, Positive, "Characteristic length b_c that makes displacements dimensionless";
    2 backlash, "B", "m", 1e-4, NonNegative, "Half-width B of the mesh backlash (dead zone of the mesh spring)";
    3 support_clearance, "Bj", "m", 1e-4, NonNegative, "Half-width Bj of the radial/axial clearance of every support";
    4 input_torque, "Tg", "N.m", 300.0, Finite, "Input torque Tg on the worm";
    5 load_torque, "Te", "N.m", 3700.0, Finite, "Load torque Te on the wheel, positive when it resists; static balance is Tg z2/z1 = 3700 N.m";
    6 load_torque_fluctuation, "eps_e", "1", 0.0, Finite, "Relative fluctuation eps_e of the load torque, Te (1 + eps_e cos(omega tau))";
    7 transmission_error_amplitude, "Em", "m", 2e-5, NonNegative, "Amplitude Em of the comprehensive transmission error";
    8 transmission_error_phase, "psi1", "rad", 0.0, Finite, "Phase psi1 of the transmission error";
    9 mesh_stiffness, "Km", "N/m", 2e9, Positive, "Mean mesh stiffness Km";
    10 mesh_stiffness_fluctuation, "ka", "1", 0.2, UnitFraction, "Relative fluctuation ka of the mesh stiffness, Km (1 + ka cos(Omega t + phi1))";
    11 mesh_stiffness_phase, "phi1", "rad", 0.0, Finite, "Phase phi1 of the mesh stiffness fluctuation";
    12 mesh_damping_ratio, "xi_p", "1", 0.08, NonNegative, "Mesh damping ratio xi_p = Cn / (2 M1 omega_n)";
    13 normal_module, "m_n", "m", 0.004, Positive, "Normal module of the gear pair";
    14 worm_threads, "z1", "1", 3.0, Count, "Number of worm threads (starts) z1";
    15 wheel_teeth, "z2", "1", 37.0, Count, "Number of wheel teeth z2";
    16 worm_pitch_diameter, "d1", "m", 0.044, Positive, "Worm pitch diameter d1 (R1 = d1/2, lead angle beta = atan(z1 m / d1))";
    17 normal_pressure_angle, "alpha_n", "rad", 0.3490658503988659, AcuteAngle, "Normal pressure angle alpha_n (20 deg)";
    18 worm_mass, "M1", "kg", 1.2, Positive, "Worm mass M1";
    19 worm_inertia, "I1", "kg.m2", 2.9e-4, Positive, "Worm polar moment of inertia I1";
    20 wheel_mass, "M2", "kg", 5.9, Positive, "Wheel mass M2";
    21 wheel_inertia, "I2", "kg.m2", 0.016, Positive, "Wheel polar moment of inertia I2";
    22 worm_support_stiffness_x, "Kx1", "N/m", 1e8, Positive, "Worm support stiffness along x";
    23 worm_support_stiffness_y, "Ky1", "N/m", 1e8, Positive, "Worm support stiffness along y";
    24 worm_support_stiffness_z, "Kz1", "N/m", 1e8, Positive, "Worm support stiffness along z (axial)";
    25 wheel_support_stiffness_x, "Kx2", "N/m", 1e8, Positive, "Wheel support stiffness along x (axial)";
    26 wheel_support_stiffness_y, "Ky2", "N/m", 1e8, Positive, "Wheel support stiffness along y";
    27 wheel_support_stiffness_z, "Kz2", "N/m", 1e8, Positive, "Wheel support stiffness along z";
    28 support_damping_ratio, "zeta", "1", 0.05, NonNegative, "Damping ratio zeta of every support mode, C = 2 zeta sqrt(K M)";
    29 worm_torsional_damping_ratio, "xi_7", "1", 0.05, NonNegative, "Worm torsional damping ratio xi_7 = C_theta1 / (2 I1 omega_n), on the vibration about the prescribed motion (prescribed-frequency mode only: in shaft-angle mode the rotations are free)";
    30 wheel_torsional_damping_ratio, "xi_8", "1", 0.05, NonNegative, "Wheel torsional damping ratio xi_8 = C_theta2 / (2 I2 omega_n), on the vibration about the prescribed motion (prescribed-frequency mode only)";
    31 natural_frequency, "omega_n", "rad/s", 0.0, NonNegative, "Reference frequency omega_n of the time scale; 0 means sqrt(Km / M1)";
    32 worm_speed, "n1", "rad/s", DEFAULT_WORM_SPEED, Finite, "Prescribed worm shaft speed; the mesh frequency is Omega = z1 * speed (prescribed-frequency mode; unused in shaft-angle mode)";
    33 initial_worm_speed, "n1(0)", "rad/s", DEFAULT_WORM_SPEED, Finite, "Worm shaft speed at the start in shaft-angle mode, the wheel at the kinematic ratio z1/z2 (unused in prescribed-frequency mode)";
}

impl Params {
    /// Every field of the table in order (with their count, so that a state from a table
    /// of another length is refused), then the codes of the formulation and the excitation.
    pub fn write(&self, w: &mut crate::codec::Writer) {
        w.u32(PARAMETERS.len() as u32);
        for spec in PARAMETERS {
            w.f64((spec.get)(self));
        }
        w.i32(self.formulation.code());
        w.i32(self.excitation.code());
    }

    /// Reads what [`write`](Self::write) wrote and validates it as [`Params::validate`] does.
    pub fn read(r: &mut crate::codec::Reader) -> Result<Self> {
        use crate::codec::invalid;
        let n = r.u32()? as usize;
        if n != PARAMETERS.len() {
            return Err(invalid(format!(
                "{n} parameters in the state, {} expected",
                PARAMETERS.len()
            )));
        }
        let mut p = Params::default();
        for spec in PARAMETERS {
            (spec.set)(&mut p, r.f64()?);
        }
        let code = r.i32()?;
        p.formulation =
            Formulation::from_code(code).ok_or_else(|| invalid(format!("invalid formulation code {code}")))?;
        let code = r.i32()?;
        p.excitation =
            Excitation::from_code(code).ok_or_else(|| invalid(format!("invalid excitation mode code {code}")))?;
        p.validate()?;
        Ok(p)
    }

    /// Looks a parameter up by name.
    pub fn spec(name: &str) -> Result<&'static ParamSpec> {
        PARAMETERS
            .iter()
            .find(|s| s.name == name)
            .ok_or_else(|| Error::UnknownParameter {
                name: name.to_string(),
                valid: PARAMETERS.iter().map(|s| s.name).collect::<Vec<_>>().join(", "),
            })
    }

    pub fn get(&self, name: &str) -> Result<f64> {
        Ok((Self::spec(name)?.get)(self))
    }

    /// Sets one parameter by name, checking the value against its rule first (the
    /// parameter is left unchanged when the value is refused).
    pub fn set(&mut self, name: &str, value: f64) -> Result<()> {
        let spec = Self::spec(name)?;
        spec.rule.check(value).map_err(|reason| Error::InvalidParameter {
            field: spec.name,
            value,
            reason,
        })?;
        (spec.set)(self, value);
        Ok(())
    }

    /// Checks every field against its rule alone (`Params::validate`, in `groups.rs`, checks
    /// the model they make together too).
    pub(super) fn validate_fields(&self) -> Result<()> {
        for spec in PARAMETERS {
            let v = (spec.get)(self);
            spec.rule.check(v).map_err(|reason| Error::InvalidParameter {
                field: spec.name,
                value: v,
                reason,
            })?;
        }
        Ok(())
    }

    /// Sets a parameter from text: a number, or for `formulation` its name or code.
    pub fn set_by_name(&mut self, name: &str, value: &str) -> Result<()> {
        if name == "formulation" {
            self.formulation = Formulation::from_name(value)
                .or_else(|| value.parse::<i32>().ok().and_then(Formulation::from_code))
                .ok_or_else(|| {
                    Error::InvalidArgument(format!(
                        "formulation `{value}` must be newton-consistent (1) or seed-literal (2)"
                    ))
                })?;
            return Ok(());
        }
        Self::spec(name)?;
        let v: f64 = value
            .trim()
            .parse()
            .map_err(|_| Error::InvalidArgument(format!("`{name}` = `{value}` is not a number")))?;
        self.set(name, v)
    }

    /// Every parameter as `name = value` TOML that `wormgear_study::params_file` (and the
    /// CLI's `--params`) loads back to the same bits, with a comment line per parameter (unit and
    /// description).
    pub fn to_toml(&self) -> String {
        let mut s = String::new();
        for spec in PARAMETERS {
            let unit = if spec.unit == "1" { "dimensionless" } else { spec.unit };
            s.push_str(&format!(
                "# [{unit}] {}\n{} = {:?}\n",
                spec.description,
                spec.name,
                (spec.get)(self)
            ));
        }
        s.push_str(&format!(
            "# equations: newton-consistent or seed-literal (docs/model.md section 3)\nformulation = \"{}\"\n",
            self.formulation.name()
        ));
        s
    }

    /// The reference frequency ω_n (rad/s).
    pub fn omega_n(&self) -> f64 {
        if self.natural_frequency > 0.0 {
            self.natural_frequency
        } else {
            (self.mesh_stiffness / self.worm_mass).sqrt()
        }
    }

    /// The dimensionless mesh frequency `omega` in engineers' units: (worm speed \[rpm\], mesh
    /// frequency z1 * speed \[Hz\]).
    pub fn engineering_units(&self, omega: f64) -> (f64, f64) {
        use std::f64::consts::TAU;
        let mesh = omega * self.omega_n();
        (mesh / self.worm_threads * 60.0 / TAU, mesh / TAU)
    }

    /// Sets the worm speed that gives the dimensionless mesh frequency `omega`.
    pub fn set_omega(&mut self, omega: f64) -> Result<()> {
        if !omega.is_finite() {
            return Err(Error::InvalidParameter {
                field: "omega",
                value: omega,
                reason: "must be a finite number",
            });
        }
        self.worm_speed = omega * self.omega_n() / self.worm_threads;
        Ok(())
    }

    /// Static torque balance (frictionless): the load torque that balances `input_torque`.
    /// Tg a3 R2 / (a1 R1), which this geometry makes exactly Tg z2 / z1 (a3/a1 = cot β =
    /// d1/(z1 m), R2/R1 = m z2/d1); computed in that form, so that 50 N.m gives 1850/3.
    pub fn balanced_load_torque(&self) -> Result<f64> {
        self.validate()?;
        Ok(self.input_torque * self.wheel_teeth / self.worm_threads)
    }
}

/// The parameter table as Markdown, as docs/parameters.md shows it.
pub fn markdown_table() -> String {
    let mut s = String::from("| name | symbol | unit | default | description |\n|---|---|---|---|---|\n");
    for p in PARAMETERS {
        s.push_str(&format!(
            "| `{}` | {} | {} | {} | {} |\n",
            p.name, p.symbol, p.unit, p.default, p.description
        ));
    }
    s
}

/// A value in six significant digits, without trailing zeros (616.666667, 5e-5, 2e9).
pub fn short(v: f64) -> String {
    let s = format!("{v:.5e}");
    let (mantissa, exp) = s.split_once('e').expect("exponent form");
    let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
    let exp: i32 = exp.parse().expect("an integer exponent");
    if (-4..6).contains(&exp) {
        let digits = (5 - exp).max(0) as usize;
        let f = format!("{v:.digits$}");
        if f.contains('.') {
            f.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            f
        }
    } else {
        format!("{mantissa}e{exp}")
    }
}

/// The parameters that differ from the defaults, as `symbol = value` (for figure titles).
pub fn changed_parameters(p: &Params) -> String {
    let d = Params::default();
    let mut v: Vec<String> = PARAMETERS
        .iter()
        .filter(|s| (s.get)(p).to_bits() != (s.get)(&d).to_bits() && s.name != "worm_speed")
        .map(|s| format!("{} = {}", s.symbol, short((s.get)(p))))
        .collect();
    if p.formulation != d.formulation {
        v.push(p.formulation.name().to_string());
    }
    if v.is_empty() { "defaults".into() } else { v.join(", ") }
}
