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
use crate::ode::{OdeSystem, Vector};
use crate::params::{Formulation, Groups, Params};
use std::cell::Cell;

pub const DOF: usize = 8;
pub const STATE_DIM: usize = 16;
pub type State = Vector<STATE_DIM>;

/// Names of the generalised coordinates, in state order.
pub const COORDINATES: [&str; DOF] = ["x1", "y1", "z1", "x2", "y2", "z2", "u1", "u2"];

/// Dead zone f(X; B) (docs/model.md §2): the spring force of a clearance of half-width B.
#[inline]
pub fn dead_zone(x: f64, b: f64) -> f64 {
    if x > b {
        x - b
    } else if x < -b {
        x + b
    } else {
        0.0
    }
}

/// Potential of the dead-zone spring, V(X; B) = (|X| - B)² / 2 outside the clearance.
#[inline]
pub fn dead_zone_potential(x: f64, b: f64) -> f64 {
    let d = x.abs() - b;
    if d > 0.0 { 0.5 * d * d } else { 0.0 }
}

/// Which side of the backlash the teeth are on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Contact {
    /// xn < -b: back-side flank contact.
    BackSide = -1,
    /// |xn| <= b: teeth separated.
    Separated = 0,
    /// xn > b: drive-side flank contact.
    DriveSide = 1,
}

impl Contact {
    pub fn of(xn: f64, b: f64) -> Self {
        if xn > b {
            Contact::DriveSide
        } else if xn < -b {
            Contact::BackSide
        } else {
            Contact::Separated
        }
    }
    pub fn code(self) -> i32 {
        self as i32
    }
}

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
    /// Mesh phase φ(τ) = phase0 + ω (τ - tau0); re-anchored when ω changes so that the
    /// excitation stays continuous.
    phase0: f64,
    tau0: f64,
    /// (τ, cos, sin) of the phase at the last τ asked for. Dormand–Prince's last two stages
    /// and the step-end event sample share one τ, so this saves two of every nine phase
    /// evaluations. It holds exactly what recomputation gives, so no result depends on it.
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
        let (sin_phi1, cos_phi1) = gr.phi1.sin_cos();
        let (sin_psi1, cos_psi1) = gr.psi1.sin_cos();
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
    pub fn omega(&self) -> f64 {
        self.groups.omega
    }

    /// Mesh phase ω τ (plus any re-anchoring offset).
    #[inline]
    pub fn phase(&self, tau: f64) -> f64 {
        self.phase0 + self.groups.omega * (tau - self.tau0)
    }

    /// The mesh phase anchor (phase0, tau0): φ(τ) = phase0 + ω (τ - tau0).
    pub fn phase_anchor(&self) -> (f64, f64) {
        (self.phase0, self.tau0)
    }

    pub fn set_phase_anchor(&mut self, phase0: f64, tau0: f64) {
        self.phase0 = phase0;
        self.tau0 = tau0;
        self.phase_memo.set((f64::NAN, 1.0, 0.0));
    }

    /// Replaces the operating point (torques, speed) at time `tau`, keeping the mesh phase
    /// continuous. Every other parameter must be unchanged; `params` is validated.
    pub fn set_operating_point(&mut self, params: &Params, tau: f64) -> Result<()> {
        let phase_now = self.phase(tau);
        let mut next = WormGearModel::new(params)?;
        next.phase0 = phase_now;
        next.tau0 = tau;
        *self = next;
        Ok(())
    }

    /// Mesh deflection xn and its τ-derivative; `cs` = (cos, sin) of the phase.
    #[inline]
    fn mesh(&self, y: &State, (c, s): (f64, f64)) -> (f64, f64) {
        let gr = &self.groups;
        // cos(φ + ψ1) and sin(φ + ψ1) by the addition theorem: one sin_cos per evaluation.
        let cp = c * self.cos_psi1 - s * self.sin_psi1;
        let sp = s * self.cos_psi1 + c * self.sin_psi1;
        let mut xn = -gr.em * cp;
        let mut xn_dot = gr.em * gr.omega * sp;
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

    #[inline(always)]
    fn cos_sin(&self, tau: f64) -> (f64, f64) {
        let (t, c, s) = self.phase_memo.get();
        if t == tau {
            return (c, s);
        }
        let (s, c) = crate::trig::sin_cos(self.phase(tau));
        self.phase_memo.set((tau, c, s));
        (c, s)
    }

    /// Dimensionless mesh force P = kp f(xn; b) + d_p xn' and (xn, xn').
    pub fn mesh_force(&self, tau: f64, y: &State) -> (f64, f64, f64) {
        let cs = self.cos_sin(tau);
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
    /// stiffness fluctuation and transmission error).
    pub fn energy(&self, tau: f64, y: &State) -> f64 {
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

    /// Removes from a state difference its component along the neutral direction of the
    /// rotations: shifting u1, u2 along (g8, -g7) leaves xn, and so every force, unchanged
    /// (the rotations have no stiffness). That symmetry has exponent zero and would hide a
    /// negative largest exponent; its velocity counterpart is kept (it is measured).
    pub fn remove_neutral_rotation(&self, d: &mut State) {
        let (g7, g8) = (self.g[6], self.g[7]);
        let norm = (g7 * g7 + g8 * g8).sqrt();
        let (m7, m8) = (g8 / norm, -g7 / norm);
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
        let target = gr.b + p / gr.km;
        let (xn0, _) = self.mesh(&y, self.cos_sin(0.0));
        y[7] = (target - xn0) / self.g[7];
        y
    }
}

impl OdeSystem<STATE_DIM> for WormGearModel {
    #[inline]
    fn rhs(&self, tau: f64, y: &State, dy: &mut State) {
        let gr = &self.groups;
        let cs = self.cos_sin(tau);
        let (xn, xn_dot) = self.mesh(y, cs);
        let spring = self.stiffness_factor(cs) * dead_zone(xn, gr.b);
        for i in 0..DOF {
            dy[i] = y[DOF + i];
            dy[DOF + i] = -self.damping[i] * y[DOF + i] - self.coupling_k[i] * spring - self.coupling_c[i] * xn_dot;
        }
        for i in 0..6 {
            dy[DOF + i] -= gr.k[i] * dead_zone(y[i], gr.bj);
        }
        for r in 0..2 {
            dy[DOF + 6 + r] += self.force_const[r] + self.force_cos[r] * cs.0;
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
                let (xn, _) = self.mesh(y, self.cos_sin(tau));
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

    #[inline]
    fn event_functions(&self, tau: f64, y: &State, g: &mut [f64]) {
        let (xn, _) = self.mesh(y, self.cos_sin(tau));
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
