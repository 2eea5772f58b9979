//! The simulation API shared by the analysis tools, the CLI and the FMU: advance to a time,
//! sample through the dense output, and read events and derived outputs.
//!
//! Time here is dimensionless, τ = ω_n t; [`Simulation::tau_of_seconds`] converts.

use crate::codec::{Reader, Writer, invalid};
use crate::error::{Error, Result};
use crate::model::{Contact, Outputs, STATE_DIM, SiState, State, Surface, WormGearModel};
use crate::ode::controller::MAX_GROWTH;
use crate::ode::{Direction, EventSet, Method, Solver, SolverOptions, SolverSnapshot, SolverStats};
use crate::params::{Excitation, Params};
use std::f64::consts::TAU;

/// Solver settings of a simulation.
#[derive(Clone, Debug, PartialEq)]
pub struct SimOptions {
    /// Relative tolerance, every component.
    pub rtol: f64,
    /// Absolute tolerance, every component (dimensionless units of b_c).
    pub atol: f64,
    /// Largest step as a fraction of the forcing period 2π/ω.
    pub max_step_fraction: f64,
    /// Largest step in τ, on top of `max_step_fraction` (infinite: no extra limit).
    pub max_step: f64,
    /// The step budget, per forcing period of the interval asked for: one
    /// `advance_to`/`sample` call over Δτ may take `max_steps · (Δτ / T + 1)` steps, with T
    /// the forcing period (at most 2π, the natural period's scale). A healthy run needs tens
    /// to a few thousand; a long interval is legal and simply gets a larger budget.
    pub max_steps: u64,
    /// Most contact events kept in the log between two `take_events` (the impact counters
    /// count every one); further events are counted in `dropped_events` only.
    pub max_logged_events: usize,
    /// Any |state| beyond this (in units of b_c) is divergence.
    pub divergence_bound: f64,
    /// Keep a log of contact events (impact counters are kept either way).
    pub record_events: bool,
    /// The Runge–Kutta pair; `None` chooses by the tolerance: DOP853 when
    /// `rtol <` [`DOP853_BELOW_RTOL`], Dormand–Prince 5(4) otherwise.
    pub method: Option<Method>,
}

/// Below this relative tolerance DOP853 costs less than Dormand–Prince 5(4) on the gear's
/// sweeps. Measured in instructions (callgrind) since both pairs land their steps on
/// predicted crossings (2026-12-22): the fixed-work sweep of the defaults (20 points,
/// 300 + 100 periods) costs DOP853 4 %, 17 % and 31 % less at rtol 1e-7, 1e-8 and 1e-9; the
/// seed preset's adaptive two-way sweep (200 points) 20 % more at 1e-7, 2 % more at 1e-8 and
/// 18 % less at 1e-9. Not at 1e-8, though it is cheaper on balance: DOP853's order-8 error
/// estimate (err5²/err3) runs low in contact, and near a period doubling (ω = 0.867 on the
/// seed preset, a multiplier at −0.97) its sections at 1e-8 were 1.5e-6 of the xn range off
/// the shooting orbit, where Dormand–Prince's are within 1e-6 (study/tests/orbits.rs). 1e-8
/// is the library's, `simulate`'s and the FMU's default. Before the landing the split was at
/// 3e-10.
pub const DOP853_BELOW_RTOL: f64 = 3e-9;

/// The tolerances a user asked for, after defaults: `atol` defaults to `rtol / 100` (units of
/// b_c). `rtol` must be in (0, 1) and `atol` finite and > 0.
pub fn tolerances(rtol: Option<f64>, atol: Option<f64>, default_rtol: f64) -> Result<(f64, f64)> {
    let rtol = rtol.unwrap_or(default_rtol);
    let atol = atol.unwrap_or(rtol * 1e-2);
    if !(rtol > 0.0 && rtol < 1.0) {
        return Err(Error::InvalidOption {
            field: "rtol",
            reason: format!("{rtol} must be in (0, 1)"),
        });
    }
    if !(atol > 0.0 && atol.is_finite()) {
        return Err(Error::InvalidOption {
            field: "atol",
            reason: format!("{atol} must be finite and > 0"),
        });
    }
    Ok((rtol, atol))
}

impl Default for SimOptions {
    fn default() -> Self {
        Self {
            rtol: 1e-8,
            atol: 1e-10,
            max_step_fraction: 0.1,
            max_step: f64::INFINITY,
            max_steps: 100_000,
            max_logged_events: usize::MAX,
            divergence_bound: 1e10,
            record_events: true,
            method: None,
        }
    }
}

impl SimOptions {
    pub fn validate(&self) -> Result<()> {
        let bad = |field: &'static str, reason: &str| {
            Err(Error::InvalidOption {
                field,
                reason: reason.into(),
            })
        };
        if !(self.max_step_fraction.is_finite() && self.max_step_fraction > 0.0) {
            return bad("max_step_fraction", "must be finite and > 0");
        }
        if self.max_step.is_nan() || self.max_step <= 0.0 {
            return bad("max_step", "must be > 0");
        }
        if self.max_steps == 0 {
            return bad("max_steps", "must be >= 1");
        }
        if self.max_step < self.smallest_max_step() {
            return Err(Error::InvalidOption {
                field: "max_step",
                reason: format!(
                    "{:e} is below the smallest usable value {:e} (2 pi over max_steps = {}): a step across one natural period would run out of its step budget from the largest step alone",
                    self.max_step,
                    self.smallest_max_step(),
                    self.max_steps
                ),
            });
        }
        self.solver_options(1.0).validate()
    }

    /// The pair that integrates: the chosen one, or the cheaper one at this tolerance.
    pub fn resolved_method(&self) -> Method {
        self.method.unwrap_or(if self.rtol < DOP853_BELOW_RTOL {
            Method::Dop853
        } else {
            Method::Dopri5
        })
    }

    fn solver_options(&self, omega: f64) -> SolverOptions<STATE_DIM> {
        let mut o = SolverOptions::uniform(self.rtol, self.atol).with_method(self.resolved_method());
        o.h_max = self.h_max(omega);
        o.divergence_bound = self.divergence_bound;
        o
    }
}

impl SimOptions {
    /// The smallest `max_step` (in τ) a run can use: the step budget is counted per forcing
    /// period of at most 2π ([`SimOptions::max_steps`]), so a largest step below 2π /
    /// `max_steps` would exhaust the budget of a long interval by itself, and every long
    /// step would end in a discarded step.
    pub fn smallest_max_step(&self) -> f64 {
        TAU / self.max_steps as f64
    }

    /// The maximum step in τ at mesh frequency `omega`.
    pub fn h_max(&self, omega: f64) -> f64 {
        let by_period = if omega == 0.0 {
            f64::INFINITY
        } else {
            self.max_step_fraction * TAU / omega.abs()
        };
        by_period.min(self.max_step)
    }
}

/// One located crossing of a switching surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactEvent {
    pub tau: f64,
    pub surface: Surface,
    pub direction: Direction,
}

impl ContactEvent {
    /// An impact is an entry into flank contact: xn rising through +b (drive side) or
    /// falling through -b (back side).
    pub fn impact(&self) -> Option<Contact> {
        match (self.surface, self.direction) {
            (Surface::MeshDrive, Direction::Rising) => Some(Contact::DriveSide),
            (Surface::MeshBack, Direction::Falling) => Some(Contact::BackSide),
            _ => None,
        }
    }

    /// `impact-drive`, `impact-back`, `separation` (leaving flank contact) or `support` (a
    /// bearing clearance's kink): the events.csv `kind` column.
    pub fn kind(&self) -> &'static str {
        match self.impact() {
            Some(Contact::DriveSide) => "impact-drive",
            Some(Contact::BackSide) => "impact-back",
            _ if self.surface.index() < 2 => "separation",
            _ => "support",
        }
    }

    /// `rising` or `falling`.
    pub fn direction_name(&self) -> &'static str {
        match self.direction {
            Direction::Rising => "rising",
            Direction::Falling => "falling",
        }
    }
}

/// How far [`Simulation::run_record`] got.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RecordEnd {
    /// Transient periods run (all of them unless stopped).
    pub transient: u32,
    /// Recorded periods (all of them unless stopped).
    pub recorded: u32,
    /// Impacts during the transient (the counters are reset for the record).
    pub transient_impacts: ImpactCount,
}

/// Impact counters since the start (or the last reset).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ImpactCount {
    pub drive_side: u64,
    pub back_side: u64,
}

impl ImpactCount {
    pub fn total(&self) -> u64 {
        self.drive_side.saturating_add(self.back_side)
    }
}

fn check_point(tau: f64, y: &State) -> Result<()> {
    if !tau.is_finite() || y.iter().any(|v| !v.is_finite()) {
        return Err(Error::InvalidArgument("state and time must be finite".into()));
    }
    Ok(())
}

/// Continuation state of a [`Simulation`] (see [`Simulation::snapshot`]).
#[derive(Clone, Debug, PartialEq)]
pub struct SimSnapshot {
    pub solver: SolverSnapshot<STATE_DIM>,
    pub impacts: ImpactCount,
    /// (phase0, tau0, ω0) of the model's nominal phase.
    pub phase_anchor: (f64, f64, f64),
}

/// Largest impact count a snapshot may hold (counts are exact in a double up to here).
const MAX_IMPACTS: u64 = 1 << 53;

impl SimSnapshot {
    fn clamp_h(mut s: SolverSnapshot<STATE_DIM>, h_max: f64) -> SolverSnapshot<STATE_DIM> {
        s.h = s.h.min(h_max);
        s
    }

    /// The solver's snapshot, the impact counters, the phase anchor (phase, τ, ω0).
    pub fn write(&self, w: &mut Writer) {
        self.solver.write(w);
        w.u64(self.impacts.drive_side);
        w.u64(self.impacts.back_side);
        w.f64(self.phase_anchor.0);
        w.f64(self.phase_anchor.1);
        w.f64(self.phase_anchor.2);
    }

    pub fn read(r: &mut Reader) -> Result<Self> {
        let solver = SolverSnapshot::read(r, crate::model::EVENT_COUNT)?;
        let impacts = ImpactCount {
            drive_side: r.u64()?,
            back_side: r.u64()?,
        };
        let phase_anchor = (r.finite()?, r.finite()?, r.finite()?);
        if impacts.drive_side > MAX_IMPACTS || impacts.back_side > MAX_IMPACTS {
            return Err(invalid("the serialized state holds an impact counter beyond 2^53"));
        }
        if phase_anchor.0.abs() > 1e15 {
            return Err(invalid("the serialized state holds a mesh phase out of range"));
        }
        if phase_anchor.2.abs() > crate::params::limits::MAX_OMEGA {
            return Err(invalid("the serialized state holds a mesh frequency out of range"));
        }
        Ok(SimSnapshot {
            solver,
            impacts,
            phase_anchor,
        })
    }
}

/// A running simulation of the worm-gear pair.
#[derive(Clone, Debug)]
pub struct Simulation {
    model: WormGearModel,
    solver: Solver<STATE_DIM>,
    opts: SimOptions,
    events: Vec<ContactEvent>,
    /// Events not logged because the log was full.
    dropped_events: u64,
    impacts: ImpactCount,
    /// Steps still allowed in total (`None`: no limit beyond the per-call budget).
    total_budget: Option<u64>,
    /// The total limit as it was set (what an error reports).
    total_limit: Option<u64>,
}

impl Simulation {
    /// Starts at τ = 0 from the static equilibrium (Newton-consistent) or from rest
    /// (seed-literal).
    pub fn new(params: &Params, opts: &SimOptions) -> Result<Self> {
        let model = WormGearModel::new(params)?;
        let y0 = model.equilibrium_state();
        Self::from_model(model, opts, 0.0, y0)
    }

    /// Starts from a given point.
    pub fn with_state(params: &Params, opts: &SimOptions, tau0: f64, y0: State) -> Result<Self> {
        Self::from_model(WormGearModel::new(params)?, opts, tau0, y0)
    }

    pub fn from_model(model: WormGearModel, opts: &SimOptions, tau0: f64, y0: State) -> Result<Self> {
        opts.validate()?;
        let solver = Solver::new(&model, tau0, y0, opts.solver_options(model.omega()))?;
        Ok(Self {
            model,
            solver,
            opts: opts.clone(),
            events: Vec::new(),
            dropped_events: 0,
            impacts: ImpactCount::default(),
            total_budget: None,
            total_limit: None,
        })
    }

    pub fn model(&self) -> &WormGearModel {
        &self.model
    }
    pub fn options(&self) -> &SimOptions {
        &self.opts
    }
    pub fn tau(&self) -> f64 {
        self.solver.t()
    }
    pub fn state(&self) -> &State {
        self.solver.y()
    }
    pub fn stats(&self) -> SolverStats {
        self.solver.stats()
    }
    /// Events recorded so far (if `record_events`).
    pub fn events(&self) -> &[ContactEvent] {
        &self.events
    }
    /// Removes and returns the recorded events, and how many were not logged since the last
    /// call (the log was full).
    pub fn take_events(&mut self) -> (Vec<ContactEvent>, u64) {
        (
            std::mem::take(&mut self.events),
            std::mem::take(&mut self.dropped_events),
        )
    }

    /// Limits the steps of every later call together (for a study point that must not run
    /// away); `None` lifts the limit.
    pub fn limit_total_steps(&mut self, steps: Option<u64>) {
        self.total_budget = steps;
        self.total_limit = steps;
    }
    pub fn impacts(&self) -> ImpactCount {
        self.impacts
    }
    /// Forcing period 2π/|ω0| in τ (infinite at standstill).
    pub fn forcing_period(&self) -> f64 {
        TAU / self.model.omega().abs()
    }
    pub fn tau_of_seconds(&self, t: f64) -> f64 {
        t * self.model.groups().omega_n
    }
    pub fn seconds_of_tau(&self, tau: f64) -> f64 {
        tau / self.model.groups().omega_n
    }

    /// Derived outputs at the current point.
    pub fn outputs(&self) -> Outputs {
        self.model.outputs(self.tau(), self.state())
    }
    pub fn si_state(&self) -> SiState {
        self.model.si_state(self.state())
    }

    /// Moves to a new point (restored snapshot, new initial condition).
    pub fn set_state(&mut self, tau: f64, y: State) -> Result<()> {
        check_point(tau, &y)?;
        self.solver.reset(&self.model, tau, y);
        Ok(())
    }

    /// Moves to a nearby point keeping the solver's step size (for a renormalised twin).
    pub fn nudge_state(&mut self, tau: f64, y: State) -> Result<()> {
        check_point(tau, &y)?;
        self.solver.jump_to(&self.model, tau, y);
        Ok(())
    }

    pub fn reset_impacts(&mut self) {
        self.impacts = ImpactCount::default();
    }

    /// Changes the operating point (torques, speed, damping, excitation) at the current time,
    /// keeping the mesh phase continuous. What gives the state its meaning must stay: the
    /// scales ω_n and b_c, the geometry (R1, R2, the direction cosines) and the formulation.
    pub fn set_params(&mut self, params: &Params) -> Result<()> {
        let (before, after) = (self.model.groups(), params.groups()?);
        let same = |a: f64, b: f64| (a - b).abs() <= 1e-12 * a.abs().max(b.abs());
        let kept = same(before.omega_n, after.omega_n)
            && same(before.bc, after.bc)
            && same(before.r1, after.r1)
            && same(before.r2, after.r2)
            && same(before.a1, after.a1)
            && same(before.a2, after.a2)
            && params.formulation == self.model.formulation()
            && params.excitation == self.model.excitation();
        if !kept {
            return Err(Error::InvalidArgument(
                "omega_n, the characteristic length, the geometry, the formulation and the excitation mode cannot change during a run"
                    .into(),
            ));
        }
        let mut model = self.model.clone();
        model.set_operating_point(params, self.tau())?;
        self.solver.set_h_max(self.opts.h_max(model.omega()))?;
        self.model = model;
        self.solver.restart(&self.model);
        Ok(())
    }

    /// Changes the solver settings mid-run (tolerances, maximum step).
    pub fn set_options(&mut self, opts: &SimOptions) -> Result<()> {
        opts.validate()?;
        let snap = self.solver.snapshot();
        let mut solver = Solver::new(&self.model, snap.t, snap.y, opts.solver_options(self.model.omega()))?;
        solver.restore(&self.model, &SimSnapshot::clamp_h(snap, opts.h_max(self.model.omega())))?;
        self.solver = solver;
        self.opts = opts.clone();
        Ok(())
    }

    /// Shaft-angle mode: re-anchors the nominal rotation at the current point with the
    /// nominal phase `phase0` and frequency `omega0` ([`WormGearModel::rebase_rotation`]),
    /// keeping the solver's step size. Returns the arc and arc rate of u1 moved out.
    pub fn rebase_rotation(&mut self, phase0: f64, omega0: f64) -> Result<(f64, f64)> {
        if self.model.excitation() != Excitation::ShaftAngle {
            return Err(Error::InvalidArgument(
                "only the shaft-angle mode has a rigid-body rotation to re-anchor".into(),
            ));
        }
        let tau = self.tau();
        let mut y = *self.state();
        let mut model = self.model.clone();
        let moved = model.rebase_rotation(tau, &mut y, phase0, omega0);
        self.solver.set_h_max(self.opts.h_max(omega0))?;
        self.model = model;
        self.solver.jump_to(&self.model, tau, y);
        Ok(moved)
    }

    /// The complete continuation state (without the event log).
    pub fn snapshot(&self) -> SimSnapshot {
        SimSnapshot {
            solver: self.solver.snapshot(),
            impacts: self.impacts,
            phase_anchor: self.model.phase_anchor(),
        }
    }

    /// Continues from a snapshot taken on a simulation with the same parameters and options.
    /// A snapshot this simulation could not have taken is refused: a state beyond the
    /// divergence bound, or a step size beyond what the controller can propose (h_max times
    /// its growth limit: the proposed step is clamped to h_max only when it is taken).
    pub fn restore(&mut self, snap: &SimSnapshot) -> Result<()> {
        if !snap.solver.y.iter().all(|v| v.abs() <= self.opts.divergence_bound) {
            return Err(invalid(
                "the serialized state holds a state beyond the divergence bound",
            ));
        }
        let (p0, t0, w0) = snap.phase_anchor;
        if !(p0.is_finite() && t0.is_finite() && w0.is_finite()) {
            return Err(Error::InvalidArgument("non-finite phase anchor in snapshot".into()));
        }
        // A prescribed frequency is the parameters' (a shaft's is the state's).
        if self.model.excitation() == Excitation::PrescribedFrequency && w0.to_bits() != self.model.omega().to_bits() {
            return Err(invalid(
                "the serialized state's mesh frequency differs from the prescribed one",
            ));
        }
        // The largest step follows the mesh frequency the snapshot was taken at.
        let h_max = self.opts.h_max(w0);
        if !(snap.solver.h > 0.0 && snap.solver.h <= h_max * MAX_GROWTH * (1.0 + 1e-12)) {
            return Err(invalid(
                "the serialized state holds an invalid step-size controller state",
            ));
        }
        let mut model = self.model.clone();
        model.set_phase_anchor(p0, t0, w0);
        let mut solver = self.solver.clone();
        solver.set_h_max(h_max)?;
        solver.restore(&model, &snap.solver)?;
        self.model = model;
        self.solver = solver;
        self.impacts = snap.impacts;
        self.events.clear();
        self.dropped_events = 0;
        Ok(())
    }

    fn record(&mut self, set: &EventSet) {
        for ev in set.hits() {
            let e = ContactEvent {
                tau: ev.t,
                surface: Surface::from_index(ev.index),
                direction: ev.direction,
            };
            match e.impact() {
                Some(Contact::DriveSide) => self.impacts.drive_side = self.impacts.drive_side.saturating_add(1),
                Some(Contact::BackSide) => self.impacts.back_side = self.impacts.back_side.saturating_add(1),
                _ => {}
            }
            if self.opts.record_events {
                if self.events.len() < self.opts.max_logged_events {
                    self.events.push(e);
                } else {
                    self.dropped_events += 1;
                }
            }
        }
    }

    /// Integrates to exactly `tau_end` (the last step lands on it).
    pub fn advance_to(&mut self, tau_end: f64) -> Result<()> {
        self.sample_with(&[], tau_end, |_, _| {})
    }

    /// Integrates to `tau_end`, calling `f(τ_k, y(τ_k))` at every requested time on the
    /// dense output, without shortening steps to hit them. `times` must be ascending and
    /// within [τ, tau_end].
    pub fn sample_with(&mut self, times: &[f64], tau_end: f64, mut f: impl FnMut(f64, &State)) -> Result<()> {
        let t_now = self.tau();
        if !tau_end.is_finite() || tau_end < t_now {
            return Err(Error::InvalidArgument(format!(
                "target time {tau_end} is not finite or is before the current time {t_now}"
            )));
        }
        if times.iter().any(|t| t.is_nan()) || times.windows(2).any(|w| w[0] > w[1]) {
            return Err(Error::InvalidArgument("sample times must be ascending".into()));
        }
        if let (Some(&first), Some(&last)) = (times.first(), times.last())
            && (first < t_now || last > tau_end)
        {
            return Err(Error::InvalidArgument(format!(
                "sample times must lie within [{t_now}, {tau_end}]"
            )));
        }
        let mut next = 0;
        while next < times.len() && times[next] == t_now {
            f(times[next], self.solver.y());
            next += 1;
        }
        // The budget grows with the interval (see `SimOptions::max_steps`).
        let reference = self.forcing_period().min(TAU);
        let periods = ((tau_end - t_now) / reference).min(1e15) as u64;
        let mut budget = self.opts.max_steps.saturating_mul(periods.saturating_add(1));
        // The budget that runs out is reported: this call's, or the whole limit when the
        // steps left of that are fewer.
        let mut reported = budget;
        if let (Some(left), Some(limit)) = (self.total_budget, self.total_limit)
            && left < budget
        {
            budget = left;
            reported = limit;
        }
        let mut steps = 0u64;
        while self.solver.t() < tau_end {
            if steps >= budget {
                if let Some(total) = self.total_budget.as_mut() {
                    *total -= steps.min(*total);
                }
                return Err(Error::StepBudgetExhausted {
                    t: self.solver.t(),
                    target: tau_end,
                    budget: reported,
                });
            }
            let out = self.solver.step(&self.model, tau_end)?;
            steps += 1;
            if let Some(set) = &out.events {
                self.record(set);
            }
            debug_assert_eq!(out.t_end, self.solver.t());
            self.solver.emit_samples(&self.model, times, &mut next, &mut f);
        }
        if let Some(total) = self.total_budget.as_mut() {
            *total -= steps.min(*total);
        }
        Ok(())
    }

    /// Samples the state at `times` (ascending), ending at the last of them.
    /// A simulation run as `wormgear simulate` and the Python `simulate` run it: `transient`
    /// forcing periods from the current state, then `periods` x `samples` samples at
    /// τ = τ_transient + i T / samples (i = 0 ..= periods x samples) passed to `on_sample`.
    /// It advances in blocks of about 1 % of the run, so that `progress` (periods done) and
    /// `stop` (checked between blocks) work; the blocks are part of the numbers (each ends a
    /// step), so both callers use this one loop.
    pub fn run_record(
        &mut self,
        (transient, periods, samples): (u32, u32, u32),
        stop: &dyn Fn() -> bool,
        progress: &mut dyn FnMut(u64),
        on_sample: &mut dyn FnMut(f64, &State),
    ) -> Result<RecordEnd> {
        if samples == 0 {
            return Err(Error::InvalidOption {
                field: "samples",
                reason: "must be >= 1".into(),
            });
        }
        let period = self.forcing_period();
        let tau0 = self.tau();
        let t0 = tau0 + f64::from(transient) * period;
        let total = u64::from(transient) + u64::from(periods);
        let block = total.div_ceil(100).max(1);
        let mut done = 0u64;
        while done < u64::from(transient) && !stop() {
            let next = (done + block).min(u64::from(transient));
            self.advance_to(tau0 + next as f64 * period)?;
            progress(next - done);
            done = next;
        }
        let transient_impacts = self.impacts();
        self.reset_impacts();
        let m = samples as usize;
        let n = periods as usize;
        let time_at = |i: usize| t0 + i as f64 * period / m as f64;
        let mut recorded = 0usize;
        let mut next_sample = 0usize;
        while recorded < n && !stop() && done >= u64::from(transient) {
            let upto = (recorded + block as usize).min(n);
            let last = upto * m;
            let slice: Vec<f64> = (next_sample..=last).map(time_at).collect();
            self.sample_with(&slice, time_at(last), &mut *on_sample)?;
            progress((upto - recorded) as u64);
            recorded = upto;
            next_sample = last + 1;
        }
        Ok(RecordEnd {
            transient: done.min(u64::from(transient)) as u32,
            recorded: recorded as u32,
            transient_impacts,
        })
    }

    pub fn sample(&mut self, times: &[f64]) -> Result<Vec<State>> {
        let mut out = Vec::with_capacity(times.len());
        let Some(&end) = times.last() else {
            return Ok(out);
        };
        self.sample_with(times, end, |_, y| out.push(*y))?;
        Ok(out)
    }
}
