//! The dimensionless groups and derived geometry the SI parameters make (docs/model.md §4),
//! and the ranges of a model that can run ([`limits`]): each field of the table can be valid
//! while their combination is not.

use super::table::{Excitation, Formulation, Params};
use crate::error::{Error, Result};

impl Params {
    /// Checks every field, then the model they make together ([`Groups::new`]'s ranges):
    /// the error names the first offending field or quantity.
    pub fn validate(&self) -> Result<()> {
        Groups::new(self).map(|_| ())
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
