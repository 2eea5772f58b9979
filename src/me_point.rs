//! The model as FMI Model Exchange sees it: the importer's solver integrates the 16 states,
//! and this gives it their derivatives, the 14 switching functions as event indicators, and
//! the states' nominals; the contact modes switch only when the importer handles an event.
//!
//! - **Time.** The importer's t is in seconds, as the model description declares. The
//!   model's own time is τ = ω_n (t − t_start), so its derivatives are multiplied by ω_n:
//!   dx/dt = ω_n s ∘ f(τ, y) for the SI state x = s ∘ y.
//! - **States.** SI: x1, y1, z1, x2, y2, z2 (m), the vibratory rotations θ1, θ2 (rad), then
//!   their rates; `s` is the model's scale of each (b_c for a displacement, b_c ω_n for a
//!   velocity, b_c / R for a rotation in the Newton-consistent form), which is also the
//!   state's nominal: the dimensionless state is of order one near contact.
//! - **Excitation.** With a prescribed frequency the mesh phase is explicit in time. In
//!   shaft-angle mode it is z1 times the worm's angle, a state: the nominal rotation at the
//!   start speed, φ0 = ω0 τ, plus the vibratory θ1, which then carries every change of
//!   speed (Co-Simulation moves it into an exact rigid-body rotation at each communication
//!   point; here the importer's solver holds the whole angle).
//! - **Events.** Between events the dead zones keep the branch they were latched on
//!   (src/modes.rs), so the importer's solver sees a smooth field and its root finder
//!   locates each crossing of an indicator; [`Exchange::update_modes`] switches the
//!   branches in event mode. An indicator is never exactly 0: on a surface it takes the
//!   smallest magnitude with the sign of the latched branch, so the next sign change is the
//!   next crossing, not the one just handled.

use crate::error::Result;
use crate::model::{DOF, EVENT_COUNT, STATE_DIM, State, WormGearModel};
use crate::modes::{Contact, Modes};
use crate::ode::OdeSystem;
use crate::params::Params;

/// The continuous states.
pub const STATES: usize = STATE_DIM;
/// The event indicators: xn − b, xn + b, then q_j − bj, q_j + bj for each support j.
pub const INDICATORS: usize = EVENT_COUNT;

#[derive(Clone, Debug)]
pub struct Exchange {
    model: WormGearModel,
    t_start: f64,
    omega_n: f64,
    /// x = scale ∘ y.
    scale: [f64; STATES],
    modes: Modes,
}

impl Exchange {
    /// The model of `params` from `t_start`, latched on the branches of its static
    /// equilibrium (the initial state).
    pub fn new(params: &Params, t_start: f64) -> Result<Self> {
        let model = WormGearModel::new(params)?;
        let omega_n = model.groups().omega_n;
        let si = model.si_state(&State::repeat(1.0));
        let mut scale = [0.0; STATES];
        scale[..6].copy_from_slice(&si.displacements);
        scale[6..8].copy_from_slice(&si.rotations);
        scale[DOF..DOF + 6].copy_from_slice(&si.velocities);
        scale[DOF + 6..].copy_from_slice(&si.rotation_rates);
        let mut me = Exchange {
            model,
            t_start,
            omega_n,
            scale,
            modes: Modes([Contact::Separated; crate::modes::ZONES]),
        };
        let y = me.model.equilibrium_state();
        me.modes = me.regions(0.0, &y);
        Ok(me)
    }

    pub fn model(&self) -> &WormGearModel {
        &self.model
    }
    pub fn modes(&self) -> Modes {
        self.modes
    }
    pub fn start_time(&self) -> f64 {
        self.t_start
    }

    /// τ at `t`.
    pub fn tau(&self, t: f64) -> f64 {
        (t - self.t_start) * self.omega_n
    }

    /// The SI states of the dimensionless state `y`.
    pub fn states_of(&self, y: &State) -> [f64; STATES] {
        std::array::from_fn(|i| self.scale[i] * y[i])
    }

    /// The dimensionless state of the SI states `x`.
    pub fn scaled(&self, x: &[f64; STATES]) -> State {
        State::from_fn(|i, _| x[i] / self.scale[i])
    }

    /// The initial states: the static equilibrium.
    pub fn initial_states(&self) -> [f64; STATES] {
        self.states_of(&self.model.equilibrium_state())
    }

    /// The nominal of each state (its scale: b_c, b_c ω_n, b_c / R, ...).
    pub fn nominals(&self) -> [f64; STATES] {
        self.scale.map(f64::abs)
    }

    /// dx/dt at (t, x) on the latched branches.
    pub fn derivatives(&self, t: f64, x: &[f64; STATES], dx: &mut [f64; STATES]) {
        let y = self.scaled(x);
        let mut dy = State::zeros();
        self.model.rhs_in_modes(self.tau(t), &y, &self.modes, &mut dy);
        for i in 0..STATES {
            dx[i] = self.scale[i] * (self.omega_n * dy[i]);
        }
    }

    /// The event indicators at (t, x): the switching functions in units of b_c, never 0.
    pub fn event_indicators(&self, t: f64, x: &[f64; STATES], z: &mut [f64; INDICATORS]) {
        let y = self.scaled(x);
        self.model.event_functions(self.tau(t), &y, z);
        for zone in 0..crate::modes::ZONES {
            let (upper, lower) = (2 * zone, 2 * zone + 1);
            let mode = self.modes.0[zone];
            if z[upper] == 0.0 {
                // x − b: positive in drive-side contact.
                z[upper] = if mode == Contact::DriveSide {
                    f64::MIN_POSITIVE
                } else {
                    -f64::MIN_POSITIVE
                };
            }
            if z[lower] == 0.0 {
                // x + b: negative in back-side contact.
                z[lower] = if mode == Contact::BackSide {
                    -f64::MIN_POSITIVE
                } else {
                    f64::MIN_POSITIVE
                };
            }
        }
    }

    /// The branches of the regions the state is in (on a surface, where the motion goes).
    fn regions(&self, tau: f64, y: &State) -> Modes {
        let (x, v, b) = self.model.zones(tau, y);
        Modes::of(&x, &v, &b)
    }

    /// Event mode: latches every dead zone on the branch of its region at (t, x). True if
    /// any branch changed (the states themselves never change: the field is continuous).
    pub fn update_modes(&mut self, t: f64, x: &[f64; STATES]) -> bool {
        let next = self.regions(self.tau(t), &self.scaled(x));
        let changed = next != self.modes;
        self.modes = next;
        changed
    }

    /// New operating point (torques, speed, tunables) at `t`, the mesh phase continuous; the
    /// modes stay latched.
    pub fn set_params(&mut self, params: &Params, t: f64) -> Result<()> {
        self.model.set_operating_point(params, self.tau(t))
    }

    /// What a saved state needs beyond the parameters: the mesh phase's anchor (it moves
    /// when the operating point changes) and the latched modes.
    pub fn write(&self, w: &mut crate::codec::Writer) {
        let (phase0, tau0, omega0) = self.model.phase_anchor();
        w.f64(phase0);
        w.f64(tau0);
        w.f64(omega0);
        for m in self.modes.0 {
            w.i32(m.code());
        }
    }

    /// The model of `params` from `t_start` with what [`write`](Self::write) wrote.
    pub fn read(r: &mut crate::codec::Reader, params: &Params, t_start: f64) -> Result<Self> {
        let mut me = Exchange::new(params, t_start)?;
        let (phase0, tau0, omega0) = (r.finite()?, r.finite()?, r.finite()?);
        if me.model.excitation() == crate::params::Excitation::PrescribedFrequency && omega0 != me.model.omega() {
            return Err(crate::codec::invalid(
                "the serialized state's mesh frequency is not its parameters'",
            ));
        }
        me.model.set_phase_anchor(phase0, tau0, omega0);
        for k in 0..crate::modes::ZONES {
            me.modes.0[k] = match r.i32()? {
                -1 => Contact::BackSide,
                0 => Contact::Separated,
                1 => Contact::DriveSide,
                c => {
                    return Err(crate::codec::invalid(format!(
                        "invalid contact mode {c} in the serialized state"
                    )));
                }
            };
        }
        Ok(me)
    }

    /// Why the model cannot go on from (t, x), or `None`: a state beyond the divergence
    /// bound that Co-Simulation's solver applies (1e10 of its scale), or a state the model
    /// cannot resolve ([`OdeSystem::out_of_range`]: in shaft-angle mode, a worm speed that
    /// ran away). The importer's integrator holds the states here, so this is what Model
    /// Exchange reports at each completed integrator step, where Co-Simulation ends its step
    /// with a discard.
    pub fn out_of_range(&self, t: f64, x: &[f64; STATES]) -> Option<String> {
        let (tau, y) = self.point(t, x);
        let bound = crate::simulation::SimOptions::default().divergence_bound;
        if let Some(worst) = y.iter().map(|v| v.abs()).find(|v| v.is_nan() || *v > bound) {
            return Some(format!(
                "a state reached {worst:.3e} of its scale, beyond the divergence bound {bound:.1e}: the motion diverged"
            ));
        }
        self.model.out_of_range(tau, &y)
    }

    /// The outputs' source: the dimensionless (τ, y) of (t, x).
    pub fn point(&self, t: f64, x: &[f64; STATES]) -> (f64, State) {
        (self.tau(t), self.scaled(x))
    }
}
