//! SI parameters (docs/model.md §5) and their dimensionless groups (§4).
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

    /// Checks every field, then the model they make together ([`Groups::new`]'s ranges):
    /// the error names the first offending field or quantity.
    pub fn validate(&self) -> Result<()> {
        Groups::new(self).map(|_| ())
    }

    /// Checks every field against its rule alone.
    fn validate_fields(&self) -> Result<()> {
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

    /// The dimensionless mesh frequency `omega` in engineers' units: (worm speed [rpm], mesh
    /// frequency z1 * speed [Hz]).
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

    /// The dimensionless groups of docs/model.md §4 (validates first).
    pub fn groups(&self) -> Result<Groups> {
        Groups::new(self)
    }
}

/// A combination of parameters that cannot run.
fn bad(quantity: &'static str, value: f64, reason: String) -> Result<()> {
    Err(Error::InvalidCombination {
        quantity,
        value,
        reason,
    })
}

/// Dimensionless groups and derived geometry (docs/model.md §4). Index `i` runs over the
/// generalised coordinates x1, y1, z1, x2, y2, z2, u1, u2 (u_i = R_i θ_i / b_c).
#[derive(Clone, Debug, PartialEq)]
pub struct Groups {
    /// Reference frequency (rad/s).
    pub omega_n: f64,
    /// Lead angle β (rad).
    pub lead_angle: f64,
    /// Worm pitch radius R1 = d1/2 (m).
    pub r1: f64,
    /// Wheel pitch radius R2 = m z2 / 2 (m).
    pub r2: f64,
    /// Direction cosines a1 = cos αn sin β, a2 = sin αn, a3 = cos αn cos β.
    pub a1: f64,
    pub a2: f64,
    pub a3: f64,
    /// Mass of every coordinate (kg); the rotations use m_θi = I_i / R_i².
    pub mass: [f64; 8],
    /// μ_i = M1 / m_i.
    pub mu: [f64; 8],
    /// ξ_i = C_i / (2 m_i ω_n).
    pub xi: [f64; 8],
    /// k_i = K_i / (m_i ω_n²) for the six supports.
    pub k: [f64; 6],
    /// Mean mesh stiffness km = Km / (M1 ω_n²) (1 when ω_n is left automatic).
    pub km: f64,
    pub ka: f64,
    pub phi1: f64,
    pub xi_p: f64,
    /// Transmission error em = Em / b_c and its phase.
    pub em: f64,
    pub psi1: f64,
    /// Backlash b = B / b_c and support clearance bj = Bj / b_c.
    pub b: f64,
    pub bj: f64,
    /// fg = Tg / (M1 R1 b_c ω_n²).
    pub fg: f64,
    /// fe = Te / (M1 R2 b_c ω_n²) (Newton-consistent normalisation).
    pub fe: f64,
    /// The seed's fe = Te / (M2 R2 b_c ω_n²), used only by the seed-literal rows.
    pub fe_seed: f64,
    pub eps_e: f64,
    /// Dimensionless mesh frequency ω = z1 · speed / ω_n: the prescribed speed, or in
    /// shaft-angle mode the initial one.
    pub omega: f64,
    /// What sets the mesh phase. In shaft-angle mode ξ7 = ξ8 = 0: the rotations are free.
    pub excitation: Excitation,
    /// R1 / b_c and R2 / b_c: the seed-literal rows use R_i θ_i with R in units of b_c.
    pub r1_bc: f64,
    pub r2_bc: f64,
    /// Characteristic length b_c (m).
    pub bc: f64,
    /// Force scale M1 ω_n² b_c (N): Fm = P · force_scale.
    pub force_scale: f64,
}

impl Groups {
    pub fn new(p: &Params) -> Result<Self> {
        p.validate_fields()?;
        if p.excitation == Excitation::ShaftAngle && p.formulation == Formulation::SeedLiteral {
            return Err(Error::InvalidCombination {
                quantity: "excitation",
                value: f64::from(Excitation::ShaftAngle.code()),
                reason: "the shaft-angle mode needs the Newton-consistent formulation: the seed's printed rows have no rigid-body rotation to follow".into(),
            });
        }
        let wn = p.omega_n();
        let bc = p.characteristic_length;
        let beta = crate::trig::atan(p.worm_threads * p.normal_module / p.worm_pitch_diameter);
        let r1 = p.worm_pitch_diameter / 2.0;
        let r2 = p.normal_module * p.wheel_teeth / 2.0;
        let (sa, ca) = crate::trig::sin_cos_any(p.normal_pressure_angle);
        let (sb, cb) = crate::trig::sin_cos_any(beta);
        let m1 = p.worm_mass;
        let m2 = p.wheel_mass;
        let (mass, k, xi) = Self::inertia_and_springs(p, wn, r1, r2);
        let mu = mass.map(|m| m1 / m);
        let shaft = p.excitation == Excitation::ShaftAngle;
        let speed = if shaft { p.initial_worm_speed } else { p.worm_speed };
        let w2 = wn * wn;
        Self {
            omega_n: wn,
            lead_angle: beta,
            r1,
            r2,
            a1: ca * sb,
            a2: sa,
            a3: ca * cb,
            mass,
            mu,
            xi,
            k,
            km: p.mesh_stiffness / (m1 * w2),
            ka: p.mesh_stiffness_fluctuation,
            phi1: p.mesh_stiffness_phase,
            xi_p: p.mesh_damping_ratio,
            em: p.transmission_error_amplitude / bc,
            psi1: p.transmission_error_phase,
            b: p.backlash / bc,
            bj: p.support_clearance / bc,
            fg: p.input_torque / (m1 * r1 * bc * w2),
            fe: p.load_torque / (m1 * r2 * bc * w2),
            fe_seed: p.load_torque / (m2 * r2 * bc * w2),
            eps_e: p.load_torque_fluctuation,
            omega: p.worm_threads * speed / wn,
            excitation: p.excitation,
            r1_bc: r1 / bc,
            r2_bc: r2 / bc,
            bc,
            force_scale: m1 * w2 * bc,
        }
        .checked()
    }

    /// The coordinates' masses (the rotations' as R² / I), the supports' stiffnesses over
    /// m ω_n² and every coordinate's damping ratio.
    fn inertia_and_springs(p: &Params, wn: f64, r1: f64, r2: f64) -> ([f64; 8], [f64; 6], [f64; 8]) {
        let (m1, m2) = (p.worm_mass, p.wheel_mass);
        let mass = [
            m1,
            m1,
            m1,
            m2,
            m2,
            m2,
            p.worm_inertia / (r1 * r1),
            p.wheel_inertia / (r2 * r2),
        ];
        let kk = [
            p.worm_support_stiffness_x,
            p.worm_support_stiffness_y,
            p.worm_support_stiffness_z,
            p.wheel_support_stiffness_x,
            p.wheel_support_stiffness_y,
            p.wheel_support_stiffness_z,
        ];
        let k: [f64; 6] = std::array::from_fn(|i| kk[i] / (mass[i] * wn * wn));
        // C = 2 ζ sqrt(K m)  =>  ξ = C / (2 m ωn) = ζ sqrt(K / m) / ωn.
        let mut xi = [0.0; 8];
        for i in 0..6 {
            xi[i] = p.support_damping_ratio * (kk[i] / mass[i]).sqrt() / wn;
        }
        // The torsional dampers act on the vibration about the prescribed motion; with the
        // shaft angle there is no prescribed motion, and the drivetrain holds the speed.
        if p.excitation != Excitation::ShaftAngle {
            xi[6] = p.worm_torsional_damping_ratio;
            xi[7] = p.wheel_torsional_damping_ratio;
        }
        (mass, k, xi)
    }

    /// Refuses combinations that no explicit integrator can follow: every group must be
    /// finite, and the model's rates and scales within the ranges of [`limits`]. Each field of
    /// the table can be valid while their combination is not (a huge `characteristic_length`
    /// makes the backlash numerically zero, a denormal mass an infinite mass ratio).
    fn checked(self) -> Result<Self> {
        self.check_finite()?;
        self.check_masses_and_time_scale()?;
        self.check_rates()?;
        self.check_scales()?;
        self.check_loads()?;
        Ok(self)
    }

    /// The coordinates' couplings to the mesh, g_i = ∂x_n/∂q_i in magnitude.
    fn couplings(&self) -> [f64; 8] {
        [self.a1, self.a2, self.a3, self.a1, self.a2, self.a3, self.a1, self.a3]
    }

    fn check_finite(&self) -> Result<()> {
        let all = [
            ("omega_n", self.omega_n),
            ("the force scale M1 omega_n^2 b_c", self.force_scale),
            ("km", self.km),
            ("em", self.em),
            ("b", self.b),
            ("bj", self.bj),
            ("fg", self.fg),
            ("fe", self.fe),
            ("omega", self.omega),
            ("R1 / b_c", self.r1_bc),
            ("R2 / b_c", self.r2_bc),
        ];
        let mu = self.mu.map(|m| ("a mass ratio mu", m));
        for (name, v) in all.iter().chain(mu.iter()) {
            if !v.is_finite() {
                return bad(
                    name,
                    *v,
                    "not a finite number (a parameter is too large or too small)".into(),
                );
            }
        }
        Ok(())
    }

    fn check_masses_and_time_scale(&self) -> Result<()> {
        use limits::*;
        for (i, mu) in self.mu.iter().enumerate() {
            if !(MIN_MASS_RATIO..=MAX_MASS_RATIO).contains(mu) {
                return bad(
                    "a mass ratio mu = M1 / m",
                    *mu,
                    format!(
                        "coordinate {} has a mass ratio to the worm outside [{MIN_MASS_RATIO:e}, {MAX_MASS_RATIO:e}] (check its mass or inertia): no pair is that unbalanced, and its energy would not be representable",
                        crate::dof::COORDINATES[i]
                    ),
                );
            }
        }
        if !(self.force_scale > 0.0 && self.omega_n > 0.0) {
            return bad("omega_n", self.omega_n, "must be > 0".into());
        }
        if !(MIN_OMEGA_N..=MAX_OMEGA_N).contains(&self.omega_n) {
            return bad(
                "omega_n [rad/s]",
                self.omega_n,
                format!(
                    "outside [{MIN_OMEGA_N:e}, {MAX_OMEGA_N:e}] rad/s: no worm-gear pair has such a time scale (check the mesh stiffness, the worm mass and natural_frequency)"
                ),
            );
        }
        Ok(())
    }

    /// The fastest linear rate of any coordinate, relative to omega_n: its support spring,
    /// its share of the mesh spring and the two dampers.
    fn check_rates(&self) -> Result<()> {
        use limits::*;
        for (i, g) in self.couplings().iter().enumerate() {
            let k_support = if i < 6 { self.k[i] } else { 0.0 };
            let stiffness = k_support.max(self.mu[i] * self.km * (1.0 + self.ka) * g * g);
            let rate = 2.0 * self.xi[i] + 2.0 * self.xi_p * self.mu[i] * g * g;
            let name = crate::dof::COORDINATES[i];
            // The groups are finite here; an overflow to infinity fails these comparisons too.
            if stiffness.sqrt() > MAX_FREQUENCY_RATIO {
                return bad(
                    "the highest natural frequency / omega_n",
                    stiffness.sqrt(),
                    format!(
                        "coordinate {name} oscillates more than {MAX_FREQUENCY_RATIO:e} times faster than omega_n (check its mass or inertia, its stiffness and the mesh stiffness): too stiff to integrate"
                    ),
                );
            }
            if rate > MAX_DAMPING_RATE || !self.xi[i].is_finite() {
                return bad(
                    "a damping rate / omega_n",
                    rate,
                    format!(
                        "coordinate {name} is damped at more than {MAX_DAMPING_RATE:e} omega_n (check the damping ratios and masses): too stiff to integrate"
                    ),
                );
            }
        }
        if self.omega.abs() > MAX_OMEGA {
            return bad(
                "the mesh frequency omega = z1 speed / omega_n",
                self.omega,
                format!("beyond {MAX_OMEGA:e}: the mesh excitation would be unresolvable (check worm_speed)"),
            );
        }
        Ok(())
    }

    fn check_scales(&self) -> Result<()> {
        use limits::*;
        for (name, v) in [
            ("b = B / b_c", self.b),
            ("bj = Bj / b_c", self.bj),
            ("em = Em / b_c", self.em),
        ] {
            if v > MAX_SCALE || (v > 0.0 && v < MIN_SCALE) {
                return bad(
                    name,
                    v,
                    format!(
                        "outside [{MIN_SCALE:e}, {MAX_SCALE:e}] (or 0): choose characteristic_length on the scale of the clearances"
                    ),
                );
            }
        }
        Ok(())
    }

    /// The starting equilibrium: each support carries its share of the mean mesh force, and
    /// the torques deflect the mesh by a representable number of clearances.
    fn check_loads(&self) -> Result<()> {
        use limits::*;
        let p = self.mean_mesh_force();
        for (i, g) in self.couplings().iter().take(6).enumerate() {
            let load = self.mu[i] * g * p;
            let deflection = (load / self.k[i]).abs();
            if load != 0.0 && (deflection.is_nan() || deflection > MAX_SCALE) {
                return bad(
                    "the static deflection of a support (units of b_c)",
                    load / self.k[i],
                    format!(
                        "support {} is too soft for its share of the mean mesh force (check its stiffness)",
                        crate::dof::COORDINATES[i]
                    ),
                );
            }
        }
        for (name, v) in [
            ("the static mesh deflection fg / a1 (units of b_c)", self.fg / self.a1),
            ("the load's mesh deflection fe / a3 (units of b_c)", self.fe / self.a3),
            (
                "the fluctuating load's mesh deflection fe (1 + |eps_e|) / a3 (units of b_c)",
                self.fe * (1.0 + self.eps_e.abs()) / self.a3,
            ),
        ] {
            if v.abs() > MAX_SCALE || v.is_nan() {
                return bad(
                    name,
                    v,
                    format!("beyond {MAX_SCALE:e} clearances: the torque is out of any range for this gear"),
                );
            }
        }
        Ok(())
    }

    /// Mean dimensionless mesh force in a periodic steady state (docs/model.md §6, "The mean load
    /// path"): the torsional dampers share any torque imbalance. In shaft-angle mode there are
    /// none: an imbalance accelerates the pair, and the mesh carries the force that gives both
    /// bodies the same kinematic acceleration (the inertias share the imbalance).
    pub fn mean_mesh_force(&self) -> f64 {
        let (a1, a3) = (self.a1, self.a3);
        let (mu7, mu8) = (self.mu[6], self.mu[7]);
        if self.excitation == Excitation::ShaftAngle {
            return (a1 * mu7 * self.fg + a3 * mu8 * self.fe) / (a1 * a1 * mu7 + a3 * a3 * mu8);
        }
        let (x7, x8) = (self.xi[6], self.xi[7]);
        if x7 == 0.0 || x8 == 0.0 {
            // Without torsional damping only a balanced pair has a steady state: P = fg / a1.
            return self.fg / a1;
        }
        let p = (a1 * mu7 * self.fg / x7 + a3 * mu8 * self.fe / x8) / (a1 * a1 * mu7 / x7 + a3 * a3 * mu8 / x8);
        if p.is_finite() {
            return p;
        }
        // A damping ratio so small (a subnormal one, or 1e-300 against a large torque) that
        // a quotient above overflows: the same weighted mean with both weights divided by
        // the larger ratio, whose quotients stay finite (and tend to fg / a1 as x7 → 0).
        // The form above is kept wherever it is finite, so that no other result moves.
        let m = x7.max(x8);
        let (w7, w8) = (x8 / m, x7 / m);
        (a1 * mu7 * self.fg * w7 + a3 * mu8 * self.fe * w8) / (a1 * a1 * mu7 * w7 + a3 * a3 * mu8 * w8)
    }
}

/// The ranges [`Groups::new`] enforces on the model the parameters make.
pub mod limits {
    /// The fastest natural frequency, relative to omega_n.
    pub const MAX_FREQUENCY_RATIO: f64 = 1e3;
    /// The fastest damping rate (per unit τ).
    pub const MAX_DAMPING_RATE: f64 = 1e4;
    /// The range of the reference frequency omega_n [rad/s]: a time scale between 10 ns and
    /// 100 s (mesh natural frequencies of real pairs lie near 1e3-1e5 rad/s). Above it even
    /// a microsecond step would take the dimensionless time beyond what the mesh phase
    /// resolves (`stepper::MAX_TAU`).
    pub const MIN_OMEGA_N: f64 = 1e-2;
    pub const MAX_OMEGA_N: f64 = 1e8;
    /// The range of the mass ratios mu_i = M1 / m_i (real pairs: about 0.1 to 10).
    pub const MIN_MASS_RATIO: f64 = 1e-9;
    pub const MAX_MASS_RATIO: f64 = 1e9;
    /// The largest dimensionless mesh frequency.
    pub const MAX_OMEGA: f64 = 1e3;
    /// Clearances, transmission error and static deflections, in units of b_c.
    pub const MAX_SCALE: f64 = 1e6;
    pub const MIN_SCALE: f64 = 1e-9;
}

/// The parameter table as Markdown, as the README shows it.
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
