//! The 8-DOF worm-gear pair as an ODE in dimensionless time τ = ω_n t.
//!
//! State layout: `y[0..8]` = (x1, y1, z1, x2, y2, z2, r1, r2) and `y[8..16]` their τ-derivatives.
//! For the Newton-consistent form the rotational coordinates are arcs u_i = R_i θ_i / b_c;
//! for the seed-literal form they are the printed θ_i in rad (the printed x_n then needs
//! R_i in units of b_c).
//!
//! Both formulations share one right-hand-side kernel. Row i reads
//!
//! ```text
//! q_i'' = -2 ξ_i q_i' - k_i f(q_i; bj) - c_i kp(τ) f(xn; b) - d_i xn' + F_i(τ)
//! ```
//!
//! and the formulations differ only in the couplings `c` and `d`, the direction vector
//! `g = ∂xn/∂q` and the forcing `F`. Newton-consistent: c_i = μ_i g_i, d_i = 2 ξp μ_i g_i.
//! Seed-literal: the printed translation rows have c_i = g_i, d_i = ξp g_i, and the printed
//! rotation rows carry ±(a1 + a3) kp f(xn) with no mesh damping at all.

use crate::error::Result;
use crate::modes::{Actual, Branches, Modes, ZONES};
use crate::ode::OdeSystem;
use crate::params::{Excitation, Formulation, Groups, Params};
use std::cell::Cell;

pub use crate::dof::{COORDINATES, DOF, STATE_DIM, State};

pub use crate::modes::{Contact, dead_zone, dead_zone_potential};

/// A switching surface: a kink of a dead zone.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Surface {
    /// xn = +b.
    MeshDrive,
    /// xn = -b.
    MeshBack,
    /// q_coord = +bj (`upper`) or -bj, for the support coordinates 0..6.
    Support { coord: usize, upper: bool },
}

/// Number of switching functions: two for the mesh, two per support.
pub const EVENT_COUNT: usize = 2 + 2 * 6;

impl Surface {
    pub fn from_index(i: usize) -> Self {
        match i {
            0 => Surface::MeshDrive,
            1 => Surface::MeshBack,
            _ => Surface::Support {
                coord: (i - 2) / 2,
                upper: (i - 2).is_multiple_of(2),
            },
        }
    }

    pub fn index(self) -> usize {
        match self {
            Surface::MeshDrive => 0,
            Surface::MeshBack => 1,
            Surface::Support { coord, upper } => 2 + 2 * coord + usize::from(!upper),
        }
    }

    /// A short stable label, used in CSV files ("mesh+b", "mesh-b", "x1+bj", ...).
    pub fn label(self) -> String {
        match self {
            Surface::MeshDrive => "mesh+b".into(),
            Surface::MeshBack => "mesh-b".into(),
            Surface::Support { coord, upper } => format!("{}{}bj", COORDINATES[coord], if upper { '+' } else { '-' }),
        }
    }
}

/// ∂f/∂y, 16 × 16.
pub type Jacobian = nalgebra::SMatrix<f64, STATE_DIM, STATE_DIM>;

/// Which side of each switching surface a point is on: the mesh in contact (|xn| > b),
/// and each support outside its clearance (|q_i| > bj). The slope of every dead zone, so
/// the Jacobian, follows from it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Sides {
    pub mesh: bool,
    pub supports: [bool; 6],
}

impl Sides {
    /// From the signs of the switching functions in the order of `event_functions`
    /// (xn − b, xn + b, then q_j − bj, q_j + bj for each support).
    pub fn from_signs(g: &[f64]) -> Self {
        let outside = |k: usize| g[k] > 0.0 || g[k + 1] < 0.0;
        Self {
            mesh: outside(0),
            supports: std::array::from_fn(|j| outside(2 + 2 * j)),
        }
    }
}

/// Derived outputs at one point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outputs {
    pub tau: f64,
    /// Dimensionless mesh deflection xn and its τ-derivative.
    pub xn: f64,
    pub xn_dot: f64,
    /// Dimensionless mesh force P.
    pub p: f64,
    /// Mesh force Fm (N).
    pub mesh_force: f64,
    /// Support forces (N) on x1, y1, z1, x2, y2, z2: K f(X; Bj) + C X'.
    pub support_forces: [f64; 6],
    pub contact: Contact,
}

/// The state in SI units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SiState {
    /// x1, y1, z1, x2, y2, z2 (m).
    pub displacements: [f64; 6],
    /// Their velocities (m/s).
    pub velocities: [f64; 6],
    /// Vibratory rotations θ1, θ2 (rad).
    pub rotations: [f64; 2],
    /// Their rates (rad/s).
    pub rotation_rates: [f64; 2],
}

/// The worm-gear pair, ready to integrate.
#[derive(Clone, Debug)]
pub struct WormGearModel {
    groups: Groups,
    formulation: Formulation,
    /// ∂xn/∂q in state coordinates.
    g: [f64; DOF],
    /// Row i receives `-coupling_k[i] kp f(xn) - coupling_c[i] xn'`.
    coupling_k: [f64; DOF],
    coupling_c: [f64; DOF],
    /// 2 ξ_i.
    damping: [f64; DOF],
    /// Coefficient of xn' in P: 2 ξp (consistent) or ξp (as printed).
    mesh_damping: f64,
    /// Forcing of the rotation rows: F = constant + cos_amp · cos(phase).
    force_const: [f64; 2],
    force_cos: [f64; 2],
    cos_phi1: f64,
    sin_phi1: f64,
    cos_psi1: f64,
    sin_psi1: f64,
    /// Nominal mesh phase φ0(τ) = phase0 + ω0 (τ - tau0), with ω0 = `nominal_omega`;
    /// re-anchored when ω0 changes so that the excitation stays continuous.
    phase0: f64,
    tau0: f64,
    /// The nominal mesh frequency ω0: the prescribed ω, or in shaft-angle mode the speed the
    /// rigid-body rotation had at the last re-anchoring (`Simulation::rebase_rotation`).
    nominal_omega: f64,
    /// Shaft-angle mode: the mesh phase is φ = φ0(τ) + κ u1, κ = z1 b_c / R1 (the worm's
    /// own vibratory angle counts), and the rotations have no dampers to ground.
    shaft: bool,
    kappa: f64,
    /// (key, cos φ, sin φ) of the last phase asked for (the key: τ, or φ in shaft-angle
    /// mode). Dormand–Prince's last two stages and the step-end event sample share one point,
    /// so this saves two of every nine phase evaluations. It holds exactly what recomputation
    /// gives, so no result depends on it.
    phase_memo: Cell<(f64, f64, f64)>,
}

impl WormGearModel {
    pub fn new(params: &Params) -> Result<Self> {
        let gr = Groups::new(params)?;
        let (a1, a2, a3) = (gr.a1, gr.a2, gr.a3);
        let translations = [a1, a2, -a3, -a1, -a2, a3];
        let mut g = [0.0; DOF];
        let mut coupling_k = [0.0; DOF];
        let mut coupling_c = [0.0; DOF];
        g[..6].copy_from_slice(&translations);
        let (mesh_damping, force_const, force_cos);
        match params.formulation {
            Formulation::NewtonConsistent => {
                g[6] = a1;
                g[7] = a3;
                mesh_damping = 2.0 * gr.xi_p;
                for i in 0..DOF {
                    coupling_k[i] = gr.mu[i] * g[i];
                    coupling_c[i] = mesh_damping * coupling_k[i];
                }
                force_const = [gr.mu[6] * gr.fg, gr.mu[7] * gr.fe];
                force_cos = [0.0, gr.mu[7] * gr.fe * gr.eps_e];
            }
            Formulation::SeedLiteral => {
                // x_n = a1 (... + R1 θ1) - a3 (... - R2 θ2), R in units of b_c.
                g[6] = a1 * gr.r1_bc;
                g[7] = a3 * gr.r2_bc;
                mesh_damping = gr.xi_p;
                coupling_k[..6].copy_from_slice(&translations);
                for i in 0..6 {
                    coupling_c[i] = mesh_damping * translations[i];
                }
                // θ1'' + ... + a1 kp f + a3 kp f = fg - fe cos ;  θ2'' - a1 kp f - a3 kp f = -fe cos.
                coupling_k[6] = a1 + a3;
                coupling_k[7] = -(a1 + a3);
                force_const = [gr.fg, 0.0];
                force_cos = [-gr.fe_seed, -gr.fe_seed];
            }
        }
        let damping = gr.xi.map(|x| 2.0 * x);
        let (sin_phi1, cos_phi1) = crate::trig::sin_cos_any(gr.phi1);
        let (sin_psi1, cos_psi1) = crate::trig::sin_cos_any(gr.psi1);
        let shaft = gr.excitation == Excitation::ShaftAngle;
        let kappa = params.worm_threads * gr.bc / gr.r1;
        let nominal_omega = gr.omega;
        Ok(Self {
            groups: gr,
            formulation: params.formulation,
            g,
            coupling_k,
            coupling_c,
            damping,
            mesh_damping,
            force_const,
            force_cos,
            cos_phi1,
            sin_phi1,
            cos_psi1,
            sin_psi1,
            phase0: 0.0,
            tau0: 0.0,
            nominal_omega,
            shaft,
            kappa,
            phase_memo: Cell::new((f64::NAN, 1.0, 0.0)),
        })
    }

    pub fn groups(&self) -> &Groups {
        &self.groups
    }
    pub fn formulation(&self) -> Formulation {
        self.formulation
    }
    /// ∂xn/∂q in state coordinates.
    pub fn mesh_direction(&self) -> &[f64; DOF] {
        &self.g
    }
    /// The nominal mesh frequency ω0 (the prescribed ω, or the shaft's at the last
    /// re-anchoring).
    pub fn omega(&self) -> f64 {
        self.nominal_omega
    }

    pub fn excitation(&self) -> Excitation {
        self.groups.excitation
    }

    /// dφ/du1: z1 b_c / R1 (the mesh phase per unit of the worm's arc coordinate).
    pub fn phase_per_arc(&self) -> f64 {
        self.kappa
    }

    /// Nominal mesh phase φ0(τ) = phase0 + ω0 (τ - tau0).
    #[inline]
    pub fn phase(&self, tau: f64) -> f64 {
        self.phase0 + self.nominal_omega * (tau - self.tau0)
    }

    /// The mesh phase at (τ, y): the nominal one, plus in shaft-angle mode z1 times the
    /// worm's vibratory angle.
    #[inline]
    pub fn mesh_phase(&self, tau: f64, y: &State) -> f64 {
        if self.shaft {
            self.phase(tau) + self.kappa * y[6]
        } else {
            self.phase(tau)
        }
    }

    /// The mesh phase anchor (phase0, tau0, ω0): φ0(τ) = phase0 + ω0 (τ - tau0).
    pub fn phase_anchor(&self) -> (f64, f64, f64) {
        (self.phase0, self.tau0, self.nominal_omega)
    }

    /// Sets the anchor. In prescribed-frequency mode ω0 is the prescribed ω and must be
    /// passed unchanged.
    pub fn set_phase_anchor(&mut self, phase0: f64, tau0: f64, nominal_omega: f64) {
        self.phase0 = phase0;
        self.tau0 = tau0;
        self.nominal_omega = nominal_omega;
        self.phase_memo.set((f64::NAN, 1.0, 0.0));
    }

    /// Replaces the operating point (torques, speed) at time `tau`, keeping the mesh phase
    /// continuous (and in shaft-angle mode the nominal speed, which is the shaft's).
    /// Every other parameter must be unchanged; `params` is validated.
    pub fn set_operating_point(&mut self, params: &Params, tau: f64) -> Result<()> {
        let phase_now = self.phase(tau);
        let mut next = WormGearModel::new(params)?;
        next.phase0 = phase_now;
        next.tau0 = tau;
        if next.shaft {
            next.nominal_omega = self.nominal_omega;
        }
        *self = next;
        Ok(())
    }

    /// Mesh deflection xn and its τ-derivative; `cs` = (cos, sin) of the phase.
    #[inline]
    fn mesh(&self, y: &State, cs: (f64, f64)) -> (f64, f64) {
        if self.shaft {
            self.mesh_k::<true>(y, cs)
        } else {
            self.mesh_k::<false>(y, cs)
        }
    }

    /// [`mesh`](Self::mesh) for one excitation mode (`SHAFT`), resolved at compile time so
    /// that the prescribed-frequency kernel carries no trace of the other mode.
    #[inline(always)]
    fn mesh_k<const SHAFT: bool>(&self, y: &State, (c, s): (f64, f64)) -> (f64, f64) {
        let gr = &self.groups;
        // cos(φ + ψ1) and sin(φ + ψ1) by the addition theorem: one sin_cos per evaluation.
        let cp = c * self.cos_psi1 - s * self.sin_psi1;
        let sp = s * self.cos_psi1 + c * self.sin_psi1;
        let mut xn = -gr.em * cp;
        let rate = if SHAFT {
            self.nominal_omega + self.kappa * y[DOF + 6]
        } else {
            self.nominal_omega
        };
        let mut xn_dot = gr.em * rate * sp;
        for i in 0..DOF {
            xn += self.g[i] * y[i];
            xn_dot += self.g[i] * y[DOF + i];
        }
        (xn, xn_dot)
    }

    #[inline]
    fn stiffness_factor(&self, (c, s): (f64, f64)) -> f64 {
        let gr = &self.groups;
        gr.km * (1.0 + gr.ka * (c * self.cos_phi1 - s * self.sin_phi1))
    }

    /// dkp/dφ.
    #[inline]
    fn stiffness_slope(&self, (c, s): (f64, f64)) -> f64 {
        let gr = &self.groups;
        -gr.km * gr.ka * (s * self.cos_phi1 + c * self.sin_phi1)
    }

    #[inline(always)]
    fn cos_sin(&self, tau: f64, y: &State) -> (f64, f64) {
        if self.shaft {
            self.cos_sin_k::<true>(tau, y)
        } else {
            self.cos_sin_k::<false>(tau, y)
        }
    }

    #[inline(always)]
    fn cos_sin_k<const SHAFT: bool>(&self, tau: f64, y: &State) -> (f64, f64) {
        // The memo's key: τ with a prescribed frequency (the phase is a function of τ alone,
        // and a hit then costs no phase evaluation), the phase itself with the shaft angle.
        let key = if SHAFT {
            self.phase(tau) + self.kappa * y[6]
        } else {
            tau
        };
        let (k, c, s) = self.phase_memo.get();
        if k == key {
            return (c, s);
        }
        let phase = if SHAFT { key } else { self.phase(tau) };
        let (s, c) = crate::trig::sin_cos(phase);
        self.phase_memo.set((key, c, s));
        (c, s)
    }

    /// Shaft-angle mode: the extra generalized force on u1 (per μ7) that the mesh exerts
    /// because its phase follows u1: -(em sin(φ+ψ1) P + dkp/dφ V(xn)) κ, where P is the mesh
    /// force and V the mesh spring's potential. With it the force on u1 is -∂W/∂u1 - ∂D/∂u1'
    /// for the mesh potential W = kp(φ) V(xn) and dissipation D = ξp xn'², so the motor
    /// pays for the parametric excitation and energy balances (docs/model.md §8).
    #[inline]
    fn phase_reaction(&self, cs: (f64, f64), p: f64, xn: f64, zones: &impl Branches) -> f64 {
        let sp = cs.1 * self.cos_psi1 + cs.0 * self.sin_psi1;
        -self.kappa * (self.groups.em * sp * p + self.stiffness_slope(cs) * zones.potential(0, xn, self.groups.b))
    }

    /// The mesh's generalized forces on u1 and u2 (dimensionless, before the μ factor):
    /// -g P, plus in shaft-angle mode the phase reaction on u1.
    pub fn mesh_rotation_forces(&self, tau: f64, y: &State) -> (f64, f64) {
        let cs = self.cos_sin(tau, y);
        let (p, xn, _) = self.mesh_force(tau, y);
        let mut f1 = -self.g[6] * p;
        if self.shaft {
            f1 += self.phase_reaction(cs, p, xn, &Actual);
        }
        (f1, -self.g[7] * p)
    }

    /// Dimensionless mesh force P = kp f(xn; b) + d_p xn' and (xn, xn').
    pub fn mesh_force(&self, tau: f64, y: &State) -> (f64, f64, f64) {
        let cs = self.cos_sin(tau, y);
        let (xn, xn_dot) = self.mesh(y, cs);
        let p = self.stiffness_factor(cs) * dead_zone(xn, self.groups.b) + self.mesh_damping * xn_dot;
        (p, xn, xn_dot)
    }

    /// Derived outputs at (τ, y).
    pub fn outputs(&self, tau: f64, y: &State) -> Outputs {
        let gr = &self.groups;
        let (p, xn, xn_dot) = self.mesh_force(tau, y);
        let (wn, bc) = (gr.omega_n, gr.bc);
        let support_forces = std::array::from_fn(|i| {
            gr.mass[i] * wn * wn * bc * (gr.k[i] * dead_zone(y[i], gr.bj) + self.damping[i] * y[DOF + i])
        });
        Outputs {
            tau,
            xn,
            xn_dot,
            p,
            mesh_force: p * gr.force_scale,
            support_forces,
            contact: Contact::of(xn, gr.b),
        }
    }

    /// The state in SI units.
    pub fn si_state(&self, y: &State) -> SiState {
        let gr = &self.groups;
        let bc = gr.bc;
        let v = bc * gr.omega_n;
        let rot_scale = match self.formulation {
            Formulation::NewtonConsistent => [bc / gr.r1, bc / gr.r2],
            Formulation::SeedLiteral => [1.0, 1.0],
        };
        SiState {
            displacements: std::array::from_fn(|i| y[i] * bc),
            velocities: std::array::from_fn(|i| y[DOF + i] * v),
            rotations: [y[6] * rot_scale[0], y[7] * rot_scale[1]],
            rotation_rates: [
                y[DOF + 6] * rot_scale[0] * gr.omega_n,
                y[DOF + 7] * rot_scale[1] * gr.omega_n,
            ],
        }
    }

    /// Energy H of docs/model.md §7 (conserved by the consistent form without damping, forcing,
    /// stiffness fluctuation and transmission error). In shaft-angle mode it is the stored
    /// energy ([`stored_energy`](Self::stored_energy)), conserved without damping and loads
    /// even with the excitation (the system is autonomous).
    pub fn energy(&self, tau: f64, y: &State) -> f64 {
        if self.shaft {
            return self.stored_energy(tau, y);
        }
        let gr = &self.groups;
        let (_, xn, _) = self.mesh_force(tau, y);
        let mut h = gr.km * dead_zone_potential(xn, gr.b);
        for i in 0..DOF {
            h += y[DOF + i] * y[DOF + i] / (2.0 * gr.mu[i]);
        }
        for i in 0..6 {
            h += gr.k[i] / gr.mu[i] * dead_zone_potential(y[i], gr.bj);
        }
        h
    }

    /// The nominal (rigid-body) velocities of u1 and u2: the worm at the nominal speed, the
    /// wheel at the kinematic ratio (a1 u1' + a3 u2' = 0).
    pub fn nominal_rotation_rates(&self) -> (f64, f64) {
        let v1 = self.nominal_omega / self.kappa;
        (v1, -self.g[6] / self.g[7] * v1)
    }

    /// Everything the pair stores (dimensionless, units of M1 b_c² ω_n²): the kinetic energy
    /// with the absolute rotation rates, the support springs and the mesh spring kp(φ) V(xn).
    pub fn stored_energy(&self, tau: f64, y: &State) -> f64 {
        let gr = &self.groups;
        let cs = self.cos_sin(tau, y);
        let (_, xn, _) = self.mesh_force(tau, y);
        let (v1, v2) = self.nominal_rotation_rates();
        let mut v = [0.0; DOF];
        v[6] = v1;
        v[7] = v2;
        let mut h = self.stiffness_factor(cs) * dead_zone_potential(xn, gr.b);
        for i in 0..DOF {
            let q = y[DOF + i] + v[i];
            h += q * q / (2.0 * gr.mu[i]);
        }
        for i in 0..6 {
            h += gr.k[i] / gr.mu[i] * dead_zone_potential(y[i], gr.bj);
        }
        h
    }

    /// Power the dampers dissipate (dimensionless, units of M1 b_c² ω_n³): mesh, supports
    /// and (prescribed-frequency mode) the torsional dampers.
    pub fn dissipated_power(&self, tau: f64, y: &State) -> f64 {
        let (_, _, xn_dot) = self.mesh_force(tau, y);
        let mut d = self.mesh_damping * xn_dot * xn_dot;
        for i in 0..DOF {
            d += self.damping[i] * y[DOF + i] * y[DOF + i] / self.groups.mu[i];
        }
        d
    }

    /// Shaft-angle mode: moves the rigid-body part of the rotations out of `y` (u1 → 0,
    /// u1' → 0, u2 and u2' along the neutral direction a1 δu1 + a3 δu2 = 0) into the nominal
    /// motion, anchored at `tau` with the nominal phase `phase0` and frequency `omega0`.
    /// Nothing physical changes: xn, the phase and every force are the same functions of time
    /// (the rotations have no stiffness and, in this mode, no dampers to ground).
    /// Returns the arc (u1) and arc rate (u1') removed.
    pub fn rebase_rotation(&mut self, tau: f64, y: &mut State, phase0: f64, omega0: f64) -> (f64, f64) {
        debug_assert!(self.shaft);
        let ratio = self.g[6] / self.g[7];
        let (c0, c1) = (y[6], y[DOF + 6]);
        y[6] = 0.0;
        y[7] += ratio * c0;
        y[DOF + 6] = 0.0;
        y[DOF + 7] += ratio * c1;
        self.set_phase_anchor(phase0, tau, omega0);
        (c0, c1)
    }

    /// The neutral direction of the rotations as a unit state (positions u1, u2 along
    /// (g8, −g7), everything else zero): moving along it changes no force, so the flow
    /// carries it unchanged ([`WormGearModel::remove_neutral_rotation`]).
    pub fn neutral_rotation(&self) -> State {
        let (g7, g8) = (self.g[6], self.g[7]);
        let norm = (g7 * g7 + g8 * g8).sqrt();
        let mut n = State::zeros();
        n[6] = g8 / norm;
        n[7] = -g7 / norm;
        n
    }

    /// The sides of the switching surfaces at `(tau, y)`, read from the state.
    pub fn sides(&self, tau: f64, y: &State) -> Sides {
        let mut g = [0.0; EVENT_COUNT];
        self.event_functions(tau, y, &mut g);
        Sides::from_signs(&g)
    }

    /// The Jacobian ∂f/∂y at `tau` on the sides `sides` of the switching surfaces: the
    /// matrix of the variational equations. Each dead zone contributes its slope there (1
    /// outside the clearance, 0 inside). The field is continuous across every switching
    /// surface, so a crossing adds no jump (the saltation matrix is the identity); only the
    /// slope changes, which is why the sides are an argument: on a surface the state alone
    /// cannot say which slope the step ahead needs. Prescribed-frequency mode only (in
    /// shaft-angle mode the phase depends on the state): `None` there.
    pub fn jacobian(&self, tau: f64, sides: Sides) -> Option<Jacobian> {
        let mesh_slope = self.mesh_slope(tau, sides)?;
        let gr = &self.groups;
        let mut j = Jacobian::zeros();
        for i in 0..DOF {
            j[(i, DOF + i)] = 1.0;
            j[(DOF + i, DOF + i)] = -self.damping[i];
            for c in 0..DOF {
                j[(DOF + i, c)] -= self.coupling_k[i] * mesh_slope * self.g[c];
                j[(DOF + i, DOF + c)] -= self.coupling_c[i] * self.g[c];
            }
        }
        for i in 0..6 {
            if sides.supports[i] {
                j[(DOF + i, i)] -= gr.k[i];
            }
        }
        Some(j)
    }

    /// The mesh spring's slope kp(τ) on the contact side, 0 in the backlash; `None` in
    /// shaft-angle mode (there the phase, and so the slope, depends on the state).
    fn mesh_slope(&self, tau: f64, sides: Sides) -> Option<f64> {
        if self.shaft {
            return None;
        }
        // With a prescribed frequency the phase is τ's alone (the state is not read).
        let cs = self.cos_sin_k::<false>(tau, &State::zeros());
        Some(if sides.mesh { self.stiffness_factor(cs) } else { 0.0 })
    }

    /// `out = J Φ` for `J = jacobian(tau, sides)` and a 16 × 16 `phi`, both column-major
    /// slices of 256, from J's structure: [[0, I], [K, C]] with K and C diagonal plus the
    /// mesh's rank one (coupling ⊗ g). 8× fewer operations than the product of the full
    /// matrices, which the variational equations would take at every stage. None in
    /// shaft-angle mode, as [`WormGearModel::jacobian`].
    pub fn jacobian_product(&self, tau: f64, sides: Sides, phi: &[f64], out: &mut [f64]) -> Option<()> {
        if phi.len() != STATE_DIM * STATE_DIM || out.len() != phi.len() {
            return None;
        }
        let mesh_slope = self.mesh_slope(tau, sides)?;
        let k = &self.groups.k;
        for (col, o) in phi.chunks_exact(STATE_DIM).zip(out.chunks_exact_mut(STATE_DIM)) {
            let (q, v) = col.split_at(DOF);
            let (gq, gv) = (0..DOF).fold((0.0, 0.0), |(a, b), j| (a + self.g[j] * q[j], b + self.g[j] * v[j]));
            let (o_q, o_v) = o.split_at_mut(DOF);
            o_q.copy_from_slice(v);
            for i in 0..DOF {
                let support = if i < 6 && sides.supports[i] { k[i] * q[i] } else { 0.0 };
                o_v[i] =
                    -self.damping[i] * v[i] - self.coupling_k[i] * mesh_slope * gq - self.coupling_c[i] * gv - support;
            }
        }
        Some(())
    }

    /// The trace of ∂f/∂y: the same everywhere (the dampers act in and out of contact), so
    /// the Floquet multipliers of an orbit of period T multiply to exp(T · trace)
    /// (Liouville).
    pub fn jacobian_trace(&self) -> f64 {
        (0..DOF)
            .map(|i| -self.damping[i] - self.coupling_c[i] * self.g[i])
            .sum()
    }

    /// Removes from a state difference its component along the neutral direction of the
    /// rotations: shifting u1, u2 along (g8, -g7) leaves xn, and so every force, unchanged
    /// (the rotations have no stiffness). That symmetry has exponent zero and would hide a
    /// negative largest exponent; its velocity counterpart is kept (it is measured).
    pub fn remove_neutral_rotation(&self, d: &mut State) {
        let n = self.neutral_rotation();
        let (m7, m8) = (n[6], n[7]);
        let along = d[6] * m7 + d[7] * m8;
        d[6] -= along * m7;
        d[7] -= along * m8;
    }

    /// Static equilibrium under the mean mesh force (a good start that shortens transients):
    /// every support carries its share of P̄, and the rotations put xn at b + P̄ / km.
    /// The seed-literal form has no such equilibrium; it starts from rest at zero.
    pub fn equilibrium_state(&self) -> State {
        let mut y = State::zeros();
        if self.formulation == Formulation::SeedLiteral {
            return y;
        }
        let gr = &self.groups;
        let p = gr.mean_mesh_force();
        for i in 0..6 {
            // k_i f(q_i) = -μ_i g_i P  =>  invert the dead zone.
            let f = -gr.mu[i] * self.g[i] * p / gr.k[i];
            y[i] = if f > 0.0 {
                f + gr.bj
            } else if f < 0.0 {
                f - gr.bj
            } else {
                0.0
            };
        }
        // An unloaded pair in shaft-angle mode starts with the teeth centred in the backlash
        // (free rotation); otherwise in contact under the mean force.
        let target = if self.shaft && p == 0.0 { 0.0 } else { gr.b + p / gr.km };
        let (xn0, _) = self.mesh(&y, self.cos_sin(0.0, &y));
        y[7] = (target - xn0) / self.g[7];
        y
    }
}

impl WormGearModel {
    /// The right-hand side for one excitation mode (`SHAFT`), resolved at compile time.
    #[inline(always)]
    fn rhs_k<const SHAFT: bool>(&self, tau: f64, y: &State, dy: &mut State, zones: &impl Branches) {
        let gr = &self.groups;
        let cs = self.cos_sin_k::<SHAFT>(tau, y);
        let (xn, xn_dot) = self.mesh_k::<SHAFT>(y, cs);
        let spring = self.stiffness_factor(cs) * zones.force(0, xn, gr.b);
        for i in 0..DOF {
            dy[i] = y[DOF + i];
            dy[DOF + i] = -self.damping[i] * y[DOF + i] - self.coupling_k[i] * spring - self.coupling_c[i] * xn_dot;
        }
        if SHAFT {
            let p = spring + self.mesh_damping * xn_dot;
            dy[DOF + 6] += gr.mu[6] * self.phase_reaction(cs, p, xn, zones);
        }
        for i in 0..6 {
            dy[DOF + i] -= gr.k[i] * zones.force(1 + i, y[i], gr.bj);
        }
        for r in 0..2 {
            dy[DOF + 6 + r] += self.force_const[r] + self.force_cos[r] * cs.0;
        }
    }
}

impl WormGearModel {
    /// The right-hand side with latched dead-zone branches (Model Exchange, between events:
    /// src/modes.rs); on the branches of the state's own regions it is [`OdeSystem::rhs`] to
    /// the bit.
    pub fn rhs_in_modes(&self, tau: f64, y: &State, modes: &Modes, dy: &mut State) {
        if self.shaft {
            self.rhs_k::<true>(tau, y, dy, modes);
        } else {
            self.rhs_k::<false>(tau, y, dy, modes);
        }
    }

    /// The arguments of the seven dead zones at (τ, y), their rates and half-widths: xn, ẋn,
    /// b for the mesh, then q_j, q̇_j, bj for each support (the order of src/modes.rs).
    pub fn zones(&self, tau: f64, y: &State) -> ([f64; ZONES], [f64; ZONES], [f64; ZONES]) {
        let (xn, xn_dot) = self.mesh(y, self.cos_sin(tau, y));
        let gr = &self.groups;
        let x = std::array::from_fn(|k| if k == 0 { xn } else { y[k - 1] });
        let v = std::array::from_fn(|k| if k == 0 { xn_dot } else { y[DOF + k - 1] });
        let b = std::array::from_fn(|k| if k == 0 { gr.b } else { gr.bj });
        (x, v, b)
    }
}

impl OdeSystem<STATE_DIM> for WormGearModel {
    #[inline]
    fn rhs(&self, tau: f64, y: &State, dy: &mut State) {
        if self.shaft {
            self.rhs_k::<true>(tau, y, dy, &Actual);
        } else {
            self.rhs_k::<false>(tau, y, dy, &Actual);
        }
    }

    fn event_count(&self) -> usize {
        EVENT_COUNT
    }

    #[inline]
    fn event_function(&self, k: usize, tau: f64, y: &State, _scratch: &mut [f64]) -> f64 {
        // Only the mesh surfaces need the excitation phase.
        match k {
            0 | 1 => {
                let (xn, _) = self.mesh(y, self.cos_sin(tau, y));
                if k == 0 { xn - self.groups.b } else { xn + self.groups.b }
            }
            _ => {
                let j = (k - 2) / 2;
                if k.is_multiple_of(2) {
                    y[j] - self.groups.bj
                } else {
                    y[j] + self.groups.bj
                }
            }
        }
    }

    /// The supports' functions move as their coordinates do; the mesh's as Σ g_i y_i plus
    /// the eccentricity term, which moves by at most em times the phase's travel.
    #[inline]
    fn event_travel(&self, dense: &crate::ode::DenseStep<STATE_DIM>, travel: &mut [f64]) -> bool {
        let moved = dense.travels();
        for j in 0..6 {
            travel[2 + 2 * j] = moved[j];
            travel[3 + 2 * j] = moved[j];
        }
        let mut phase = self.nominal_omega.abs() * dense.h.abs();
        if self.shaft {
            phase += self.kappa.abs() * moved[6];
        }
        let linear: f64 = self.g.iter().zip(&moved).map(|(g, m)| g.abs() * m).sum();
        let mesh = linear + self.groups.em.abs() * phase.min(2.0);
        travel[0] = mesh;
        travel[1] = mesh;
        true
    }

    /// In shaft-angle mode the mesh frequency is a state, ω = ω0 + κ u1′: beyond
    /// [`MAX_OMEGA`](crate::params::limits::MAX_OMEGA), the bound `fmi2SetReal` puts on a
    /// prescribed ω, the mesh excitation is unresolvable (each period takes more steps, and a
    /// runaway under a torque nothing balances would go on until the step budget ran out,
    /// ever slower). A prescribed frequency is checked when it is set.
    #[inline]
    fn out_of_range(&self, _tau: f64, y: &State) -> Option<String> {
        if !self.shaft {
            return None;
        }
        let omega = self.nominal_omega + self.kappa * y[DOF + 6];
        let limit = crate::params::limits::MAX_OMEGA;
        (omega.abs() > limit).then(|| {
            format!(
                "the worm's speed ran away: the mesh frequency reached omega = {omega:.6e} (z1 times the shaft speed over omega_n), beyond {limit:e}, where the mesh excitation is unresolvable (check the torques on the shafts: nothing balances them)"
            )
        })
    }

    #[inline]
    fn event_functions(&self, tau: f64, y: &State, g: &mut [f64]) {
        let (xn, _) = self.mesh(y, self.cos_sin(tau, y));
        let b = self.groups.b;
        let bj = self.groups.bj;
        g[0] = xn - b;
        g[1] = xn + b;
        for j in 0..6 {
            g[2 + 2 * j] = y[j] - bj;
            g[3 + 2 * j] = y[j] + bj;
        }
    }
}
