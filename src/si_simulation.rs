//! A [`Simulation`] in SI time: what the FMU's `fmi2DoStep` and the native C API drive.
//!
//! Time is t (s); internally τ = ω_n (t - t_start), so the excitation phase is zero at the
//! start time. Inputs (torques, speed) are held constant over each step (zero-order hold).

use crate::codec::{Reader, Writer, invalid};
use crate::error::{Error, Result};
use crate::model::{DOF, State};
pub use crate::outputs::SiOutputs;
use crate::params::{Excitation, Params};
use crate::simulation::{ContactEvent, SimOptions, SimSnapshot, Simulation};
use std::f64::consts::TAU;

/// 2π as an unevaluated sum TAU + TAU_LO (to about 107 bits).
const TAU_LO: f64 = 2.449_293_598_294_706_4e-16;

/// a·b = p + e exactly.
fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    (p, crate::trig::fma(a, b, -p))
}

/// a + b = s + e exactly.
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// The worm's rigid-body rotation in shaft-angle mode, carried in SI apart from the small
/// vibratory coordinate u1 of the state (docs/model.md §8). At every communication point the
/// rotation the state accumulated is moved in here (`Simulation::rebase_rotation`), so u1
/// stays small, and the mesh phase is summed from SI time steps in double-double
/// arithmetic, reduced to whole mesh periods and a rest in [0, 2π): it does not drift
/// however long the run (the rounding of τ = ω_n t and of ω = z1 n / ω_n never accumulates).
#[derive(Clone, Debug, PartialEq)]
pub struct ShaftRotation {
    /// Nominal worm speed (rad/s): the shaft's speed at the last communication point.
    pub speed: f64,
    /// Whole mesh periods turned since the start.
    pub periods: i64,
    /// The rest of the mesh phase, hi + lo in [0, 2π).
    pub phase_hi: f64,
    pub phase_lo: f64,
}

/// Most mesh periods a run may turn (the count stays exact in a double).
const MAX_PERIODS: i64 = 1 << 52;

impl ShaftRotation {
    fn new(speed: f64) -> Self {
        Self {
            speed,
            periods: 0,
            phase_hi: 0.0,
            phase_lo: 0.0,
        }
    }

    /// The rest of the mesh phase as one double.
    pub fn phase(&self) -> f64 {
        self.phase_hi + self.phase_lo
    }

    /// The mesh phase turned since the start (rad; a double, so it resolves less as it grows).
    pub fn total_phase(&self) -> f64 {
        self.periods as f64 * TAU + self.phase()
    }

    /// Adds hi + lo to the phase and reduces it to [0, 2π).
    fn add(&mut self, hi: f64, lo: f64) {
        let (s, e) = two_sum(self.phase_hi, hi);
        let (mut h, mut l) = two_sum(s, self.phase_lo + lo + e);
        let k = (h / TAU).floor();
        if k != 0.0 {
            // h - k·TAU is exact in one fused operation (the result is below 2π).
            h = crate::trig::fma(-k, TAU, h);
            l = crate::trig::fma(-k, TAU_LO, l);
            self.periods = self.periods.saturating_add(k as i64);
        }
        (h, l) = two_sum(h, l);
        if h + l < 0.0 {
            (h, l) = two_sum(h + TAU, l + TAU_LO);
            self.periods -= 1;
        } else if h + l >= TAU {
            (h, l) = two_sum(h - TAU, l - TAU_LO);
            self.periods += 1;
        }
        self.phase_hi = h;
        self.phase_lo = l;
    }

    /// Advances by `z1 · speed · (t1 - t0)` and the mesh phase `extra` the state carried.
    fn advance(&mut self, z1: f64, t0: f64, t1: f64, extra: f64) {
        let (dt, dt_lo) = two_sum(t1, -t0);
        let (w, w_lo) = two_prod(z1, self.speed);
        let (a, a_lo) = two_prod(w, dt);
        self.add(a, a_lo + w_lo * dt + w * dt_lo);
        self.add(extra, 0.0);
    }

    fn write(&self, w: &mut Writer) {
        w.f64(self.speed);
        w.u64(self.periods as u64);
        w.f64(self.phase_hi);
        w.f64(self.phase_lo);
    }

    fn read(r: &mut Reader) -> Result<Self> {
        let rot = Self {
            speed: r.finite()?,
            periods: r.u64()? as i64,
            phase_hi: r.finite()?,
            phase_lo: r.finite()?,
        };
        let rest = rot.phase_hi + rot.phase_lo;
        if !(rot.periods.abs() <= MAX_PERIODS && (0.0..TAU).contains(&rest) && rot.phase_lo.abs() <= 1e-12) {
            return Err(invalid("the serialized state holds a shaft angle out of range"));
        }
        Ok(rot)
    }
}

/// The latest dimensionless time a stepper goes to: beyond it the mesh phase ω τ, a double,
/// resolves less than about 1e-4 rad (280 days at the defaults' ω_n).
pub const MAX_TAU: f64 = 1e12;

/// Continuation state of a [`Stepper`].
#[derive(Clone, Debug, PartialEq)]
pub struct StepperSnapshot {
    pub t_start: f64,
    pub t: f64,
    pub sim: SimSnapshot,
    /// Shaft-angle mode's rigid-body rotation.
    pub rotation: Option<ShaftRotation>,
}

#[derive(Clone, Debug)]
pub struct Stepper {
    params: Params,
    sim: Simulation,
    t_start: f64,
    t: f64,
    rotation: Option<ShaftRotation>,
}

impl Stepper {
    /// Starts at `t_start` from the static equilibrium.
    pub fn new(params: &Params, opts: &SimOptions, t_start: f64) -> Result<Self> {
        if !t_start.is_finite() {
            return Err(Error::InvalidArgument(format!("start time {t_start} is not finite")));
        }
        let sim = Simulation::new(params, opts)?;
        let rotation =
            (params.excitation == Excitation::ShaftAngle).then(|| ShaftRotation::new(params.initial_worm_speed));
        Ok(Self {
            params: params.clone(),
            sim,
            t_start,
            t: t_start,
            rotation,
        })
    }

    /// Shaft-angle mode's rigid-body rotation (`None` with a prescribed frequency).
    pub fn rotation(&self) -> Option<&ShaftRotation> {
        self.rotation.as_ref()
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
        if let Some(rot) = self.rotation.as_mut() {
            // Move the rotation the state accumulated into the SI rigid-body rotation.
            let g = self.sim.model().groups();
            let (u1, u1_dot) = (self.sim.state()[6], self.sim.state()[DOF + 6]);
            let kappa = self.sim.model().phase_per_arc();
            let mut next = rot.clone();
            next.advance(self.params.worm_threads, self.t, t1, kappa * u1);
            next.speed += u1_dot * g.bc / g.r1 * g.omega_n;
            let omega0 = self.params.worm_threads * next.speed / g.omega_n;
            self.sim.rebase_rotation(next.phase(), omega0)?;
            *rot = next;
        }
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
        if self.rotation.is_some() && params.worm_speed.to_bits() != self.params.worm_speed.to_bits() {
            return Err(Error::InvalidArgument(
                "in shaft-angle mode the worm's speed is a state, set by the torques on the shafts: worm_speed is the prescribed-frequency mode's input (initial_worm_speed sets the start)".into(),
            ));
        }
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
        // The nominal motion: the prescribed speed, or the shaft's rigid-body rotation.
        let tau = self.sim.tau();
        let nominal = match &self.rotation {
            Some(rot) => Nominal::Shaft {
                speed: rot.speed,
                phase: rot.total_phase(),
            },
            None => Nominal::Prescribed,
        };
        si_outputs(
            self.sim.model(),
            &self.params,
            (tau, self.sim.state()),
            self.reached_time(),
            self.sim.impacts().total(),
            nominal,
        )
    }

    /// The time derivative of the SI state (the accelerations among them) at the current
    /// point, on the branches of its regions.
    pub fn si_derivatives(&self) -> crate::model::SiState {
        let model = self.sim.model();
        let mut dy = State::zeros();
        crate::ode::OdeSystem::rhs(model, self.sim.tau(), self.sim.state(), &mut dy);
        model.si_state(&(dy * model.groups().omega_n))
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
        w.bool(snap.rotation.is_some());
        if let Some(rot) = &snap.rotation {
            rot.write(w);
        }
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
        let rotation = if r.bool()? { Some(ShaftRotation::read(r)?) } else { None };
        if rotation.is_some() != (params.excitation == Excitation::ShaftAngle) {
            return Err(invalid(
                "the serialized state's shaft rotation does not match its excitation mode",
            ));
        }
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
        stepper.restore(&StepperSnapshot {
            t_start,
            t,
            sim,
            rotation,
        })?;
        Ok(stepper)
    }

    pub fn snapshot(&self) -> StepperSnapshot {
        StepperSnapshot {
            t_start: self.t_start,
            t: self.t,
            sim: self.sim.snapshot(),
            rotation: self.rotation.clone(),
        }
    }

    pub fn restore(&mut self, snap: &StepperSnapshot) -> Result<()> {
        if !(snap.t_start.is_finite() && snap.t.is_finite()) {
            return Err(Error::InvalidArgument("non-finite time in snapshot".into()));
        }
        if snap.rotation.is_some() != self.rotation.is_some() {
            return Err(Error::InvalidArgument(
                "the snapshot's shaft rotation does not match the excitation mode".into(),
            ));
        }
        if let Some(rot) = &snap.rotation {
            // The model's nominal motion is the rotation's, anchored where the state was
            // rebased (every communication point).
            let w0 = self.params.worm_threads * rot.speed / self.omega_n();
            let (p0, _, sim_w0) = snap.sim.phase_anchor;
            if p0.to_bits() != rot.phase().to_bits() || sim_w0.to_bits() != w0.to_bits() {
                return Err(Error::InvalidSnapshot(
                    "the serialized state's mesh phase does not match its shaft rotation".into(),
                ));
            }
        }
        self.sim.restore(&snap.sim)?;
        self.t_start = snap.t_start;
        self.t = snap.t;
        self.rotation = snap.rotation.clone();
        Ok(())
    }
}

/// The nominal motion the outputs are measured from.
#[derive(Clone, Copy, Debug)]
pub enum Nominal {
    /// The prescribed worm speed, and the model's nominal phase.
    Prescribed,
    /// Shaft-angle mode: the nominal speed and the total nominal mesh phase.
    Shaft { speed: f64, phase: f64 },
}

/// Every output at the point (τ, y) of `model` (built from `params`), at SI `time`, with
/// `impacts` so far: what Co-Simulation's stepper and Model Exchange both report.
pub fn si_outputs(
    model: &crate::model::WormGearModel,
    params: &Params,
    (tau, y): (f64, &State),
    time: f64,
    impacts: u64,
    nominal: Nominal,
) -> SiOutputs {
    let g = model.groups();
    let o = model.outputs(tau, y);
    let si = model.si_state(y);
    let static_force = g.mean_mesh_force() * g.force_scale;
    let z1 = params.worm_threads;
    let (speed, nominal_phase, shaft) = match nominal {
        Nominal::Shaft { speed, phase } => (speed, phase, true),
        Nominal::Prescribed => (params.worm_speed, model.phase(tau), false),
    };
    let ratio = g.a1 * g.r1 / (g.a3 * g.r2);
    let worm_shaft_speed = speed + si.rotation_rates[0];
    let wheel_shaft_speed = ratio * speed - si.rotation_rates[1];
    let (f1, f2) = model.mesh_rotation_forces(tau, y);
    let mesh_phase = model.mesh_phase(tau, y);
    let energy_scale = g.force_scale * g.bc;
    let load = params.load_torque * (1.0 + g.eps_e * crate::trig::cos(mesh_phase));
    let mesh_frequency = if shaft { z1 * worm_shaft_speed } else { z1 * speed };
    SiOutputs {
        time,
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
        omega: mesh_frequency / g.omega_n,
        contact_state: o.contact.code(),
        impact_count: impacts,
        worm_shaft_speed,
        worm_shaft_angle: nominal_phase / z1 + si.rotations[0],
        wheel_shaft_speed,
        wheel_shaft_angle: ratio * nominal_phase / z1 - si.rotations[1],
        worm_mesh_torque: f1 * g.force_scale * g.r1,
        wheel_mesh_torque: -f2 * g.force_scale * g.r2,
        input_power: params.input_torque * worm_shaft_speed,
        output_power: load * wheel_shaft_speed,
        dissipated_power: model.dissipated_power(tau, y) * energy_scale * g.omega_n,
        stored_energy: model.stored_energy(tau, y) * energy_scale,
        mesh_frequency,
        mesh_phase: mesh_phase.rem_euclid(TAU),
    }
}
