//! A [`Simulation`] in SI time: what the FMU's `fmi2DoStep` and the native C API drive.
//!
//! Time is t (s); internally τ = ω_n (t - t_start), so the excitation phase is zero at the
//! start time. Inputs (torques, speed) are held constant over each step (zero-order hold).

use crate::codec::{Reader, Writer, invalid};
use crate::error::{Error, Result};
use crate::model::State;
pub use crate::outputs::SiOutputs;
use crate::params::Params;
use crate::sim::{ContactEvent, SimOptions, SimSnapshot, Simulation};

/// The latest dimensionless time a stepper goes to: beyond it the mesh phase ω τ, a double,
/// resolves less than about 1e-4 rad (280 days at the defaults' ω_n).
pub const MAX_TAU: f64 = 1e12;

/// Continuation state of a [`Stepper`].
#[derive(Clone, Debug, PartialEq)]
pub struct StepperSnapshot {
    pub t_start: f64,
    pub t: f64,
    pub sim: SimSnapshot,
}

#[derive(Clone, Debug)]
pub struct Stepper {
    params: Params,
    sim: Simulation,
    t_start: f64,
    t: f64,
}

impl Stepper {
    /// Starts at `t_start` from the static equilibrium.
    pub fn new(params: &Params, opts: &SimOptions, t_start: f64) -> Result<Self> {
        if !t_start.is_finite() {
            return Err(Error::InvalidArgument(format!("start time {t_start} is not finite")));
        }
        Ok(Self {
            params: params.clone(),
            sim: Simulation::new(params, opts)?,
            t_start,
            t: t_start,
        })
    }

    pub fn time(&self) -> f64 {
        self.t
    }
    pub fn start_time(&self) -> f64 {
        self.t_start
    }
    pub fn params(&self) -> &Params {
        &self.params
    }
    pub fn simulation(&self) -> &Simulation {
        &self.sim
    }
    pub fn state(&self) -> &State {
        self.sim.state()
    }

    fn omega_n(&self) -> f64 {
        self.sim.model().groups().omega_n
    }

    /// The SI time the integration actually reached (after a failed step: the last good point).
    pub fn reached_time(&self) -> f64 {
        self.t_start + self.sim.tau() / self.omega_n()
    }

    /// Advances by `dt` seconds, landing exactly on `time() + dt`. On failure the stepper
    /// keeps the last good point ([`Stepper::reached_time`]) and `time()` is unchanged.
    pub fn step(&mut self, dt: f64) -> Result<()> {
        let tau1 = self.check_step(dt)?;
        let t1 = self.t + dt;
        self.sim.advance_to(tau1)?;
        self.t = t1;
        Ok(())
    }

    /// Whether a step of `dt` seconds can be taken (without taking it): the dimensionless end
    /// time if so.
    pub fn check_step(&self, dt: f64) -> Result<f64> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(Error::InvalidArgument(format!("step size {dt} must be finite and > 0")));
        }
        let t1 = self.t + dt;
        if t1 == self.t {
            return Err(Error::InvalidArgument(format!(
                "step size {dt} s is below the resolution of the time {} s (t + h == t)",
                self.t
            )));
        }
        let tau1 = (t1 - self.t_start) * self.omega_n();
        if tau1.is_nan() || tau1.abs() > MAX_TAU {
            return Err(Error::InvalidArgument(format!(
                "the step would end at {t1} s, {tau1:e} in units of 1/omega_n: beyond {MAX_TAU:e}, where the mesh phase keeps no precision"
            )));
        }
        Ok(tau1)
    }

    /// New parameters from the current time on (see [`Simulation::set_params`] for what
    /// may change).
    pub fn set_params(&mut self, params: &Params) -> Result<()> {
        self.sim.set_params(params)?;
        self.params = params.clone();
        Ok(())
    }

    pub fn set_options(&mut self, opts: &SimOptions) -> Result<()> {
        self.sim.set_options(opts)
    }

    /// Removes and returns the contact events located since the last call, and how many
    /// more were not logged (the log is bounded; see `SimOptions::max_logged_events`).
    pub fn take_events(&mut self) -> (Vec<ContactEvent>, u64) {
        self.sim.take_events()
    }

    pub fn outputs(&self) -> SiOutputs {
        let model = self.sim.model();
        let g = model.groups();
        let tau = self.sim.tau();
        let y = self.sim.state();
        let o = model.outputs(tau, y);
        let si = model.si_state(y);
        let static_force = g.mean_mesh_force() * g.force_scale;
        SiOutputs {
            time: self.reached_time(),
            mesh_deflection: o.xn * g.bc,
            xn: o.xn,
            xn_dot: o.xn_dot,
            mesh_force: o.mesh_force,
            // 0 where the static force is 0 or too small to divide by (the ratio would not be
            // a finite number: found by the fuzzer with a denormal input torque).
            dynamic_factor: Some(o.mesh_force / static_force)
                .filter(|f| f.is_finite())
                .unwrap_or(0.0),
            static_mesh_force: static_force,
            support_forces: o.support_forces,
            displacements: si.displacements,
            velocities: si.velocities,
            rotations: si.rotations,
            rotation_rates: si.rotation_rates,
            omega: g.omega,
            contact_state: o.contact.code(),
            impact_count: self.sim.impacts().total(),
        }
    }

    /// Everything to continue this stepper: its parameters (they may lag the FMU's while a
    /// change is pending), its solver settings, its times and the simulation's snapshot.
    pub fn write(&self, w: &mut Writer) {
        self.params.write(w);
        let opts = self.sim.options();
        w.f64(opts.rtol);
        w.f64(opts.atol);
        w.f64(opts.max_step);
        let snap = self.snapshot();
        w.f64(snap.t_start);
        w.f64(snap.t);
        snap.sim.write(w);
    }

    /// Reads what [`write`](Self::write) wrote into a stepper with the options `base` (whose
    /// tolerances and largest step are replaced by the saved ones). The dimensionless time
    /// must match the SI time, except that after a discarded step (`ahead_allowed`) the
    /// model may have got past the instance time.
    pub fn read(r: &mut Reader, base: &SimOptions, ahead_allowed: bool) -> Result<Self> {
        let params = Params::read(r)?;
        let mut opts = base.clone();
        opts.rtol = r.finite()?;
        opts.atol = r.finite()?;
        opts.max_step = r.f64()?;
        opts.validate()?;
        let t_start = r.finite()?;
        let t = r.finite()?;
        let sim = SimSnapshot::read(r)?;
        let tau = sim.solver.t;
        if !(t_start <= t && tau.abs() <= MAX_TAU && sim.phase_anchor.1.abs() <= MAX_TAU) {
            return Err(invalid("the serialized state holds times out of order or out of range"));
        }
        let tau_expected = (t - t_start) * params.omega_n();
        let slack = 1e-9 * tau_expected.abs().max(1.0);
        let tau_ok = if ahead_allowed {
            tau >= tau_expected - slack
        } else {
            (tau - tau_expected).abs() <= slack
        };
        if !tau_ok {
            return Err(invalid(
                "the serialized state holds a dimensionless time that does not match the SI time",
            ));
        }
        let mut stepper = Stepper::new(&params, &opts, t_start)?;
        stepper.restore(&StepperSnapshot { t_start, t, sim })?;
        Ok(stepper)
    }

    pub fn snapshot(&self) -> StepperSnapshot {
        StepperSnapshot {
            t_start: self.t_start,
            t: self.t,
            sim: self.sim.snapshot(),
        }
    }

    pub fn restore(&mut self, snap: &StepperSnapshot) -> Result<()> {
        if !(snap.t_start.is_finite() && snap.t.is_finite()) {
            return Err(Error::InvalidArgument("non-finite time in snapshot".into()));
        }
        self.sim.restore(&snap.sim)?;
        self.t_start = snap.t_start;
        self.t = snap.t;
        Ok(())
    }
}
