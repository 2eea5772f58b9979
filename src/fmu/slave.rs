//! The worm-gear co-simulation slave: values by value reference, the communication step and
//! the snapshot. It knows the variable table but not the FMI state machine or C types; the
//! generic wrapper in `instance.rs` enforces the call sequence.

use super::model_exchange::{ExchangeRun, Mode};
use super::variables::{
    Binding, Causality, DEFAULT_ABSOLUTE_TOLERANCE, DEFAULT_RELATIVE_TOLERANCE, Kind, Variability, Variable, find,
};
use crate::codec::{Reader, Writer, invalid};
use crate::ode::Direction;
use crate::outputs::{OUTPUTS, OutputValue, SiOutputs};
use crate::params::{Excitation, Formulation, PARAMETERS, Params};
use crate::si_simulation::Stepper;
use crate::simulation::{ContactEvent, SimOptions};
use fmi::model::{FmuModel, SavedIn, StepLog, StepOutcome};

/// Solver settings as the FMU exposes them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolverSettings {
    pub rtol: f64,
    pub atol: f64,
    /// Largest internal step (s); 0 = a tenth of the forcing period.
    pub max_step: f64,
}

impl Default for SolverSettings {
    fn default() -> Self {
        Self {
            rtol: DEFAULT_RELATIVE_TOLERANCE,
            atol: DEFAULT_ABSOLUTE_TOLERANCE,
            max_step: 0.0,
        }
    }
}

impl SolverSettings {
    pub fn write(&self, w: &mut Writer) {
        w.f64(self.rtol);
        w.f64(self.atol);
        w.f64(self.max_step);
    }

    /// Reads settings as `fmi2SetReal` would accept them.
    pub fn read(r: &mut Reader) -> crate::error::Result<Self> {
        let s = SolverSettings {
            rtol: r.finite()?,
            atol: r.finite()?,
            max_step: r.finite()?,
        };
        if !((MIN_TOLERANCE..1.0).contains(&s.rtol) && s.atol >= 1e-300 && s.max_step >= 0.0) {
            return Err(invalid("invalid solver settings in the state"));
        }
        Ok(s)
    }

    pub fn sim_options(&self, omega_n: f64) -> SimOptions {
        SimOptions {
            rtol: self.rtol,
            atol: self.atol,
            max_step: if self.max_step > 0.0 {
                self.max_step * omega_n
            } else {
                f64::INFINITY
            },
            max_logged_events: MAX_EVENTS_PER_STEP,
            ..SimOptions::default()
        }
    }
}

/// What a communication step did.
#[derive(Debug)]
pub enum StepResult {
    Ok(StepEvents),
    /// The trajectory diverged (or the step budget ran out) part-way; the crossings located
    /// before that.
    Discard(String, StepEvents),
    Error(SlaveError),
}

/// Where in its life the slave is, for the rules on which variables may be set.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// Before `fmi2ExitInitializationMode`: every parameter and input may be set.
    Configuring,
    /// After initialization: only inputs and tunable parameters.
    Running,
}

#[derive(Clone, Debug)]
pub struct Slave {
    pub(super) params: Params,
    pub(super) solver: SolverSettings,
    /// The running model; built on entering initialization.
    pub(super) stepper: Option<Stepper>,
    /// Values were set that the stepper has not taken up yet.
    pub(super) pending: bool,
    pub(super) start_time: f64,
    pub(super) terminated: bool,
    pub(super) last_successful_time: f64,
    /// fmi2ExitInitializationMode has succeeded (fixed parameters are frozen from then on).
    pub(super) initialized: bool,
    /// The interface: Co-Simulation, or Model Exchange with the importer's point.
    pub(super) mode: Mode,
}

/// Most contact events logged per communication step; more are counted, not listed (a long
/// step at high speed can hold millions).
pub const MAX_EVENTS_PER_STEP: usize = 10_000;

/// The events of one communication step.
#[derive(Debug, Default)]
pub struct StepEvents {
    pub events: Vec<ContactEvent>,
    /// Crossings beyond [`MAX_EVENTS_PER_STEP`].
    pub dropped: u64,
}

impl Default for Slave {
    fn default() -> Self {
        Self::new()
    }
}

/// The smallest relative tolerance accepted (about 50 ulp: the solver's own floor).
pub const MIN_TOLERANCE: f64 = 1e-14;

/// Why the slave refused a call (the FMI layer logs the message with fmi2Error).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SlaveError {
    #[error("unknown {kind} value reference {vr}")]
    UnknownValueReference { kind: &'static str, vr: u32 },
    #[error("`{name}` is calculated (an output or a state derivative) and cannot be set")]
    Output { name: String },
    #[error("`{name}` is a fixed parameter: it can only be set before fmi2ExitInitializationMode")]
    Fixed { name: String },
    #[error("`{name}` = {value}: {reason}")]
    BadValue { name: String, value: f64, reason: String },
    #[error("the model is not initialized: outputs and steps are available from initialization mode on")]
    NotInitialized,
    #[error("communication point {t_c} and step size {h} must be finite")]
    NonFiniteStep { t_c: f64, h: f64 },
    #[error("communication step size {h} must be > 0")]
    NonPositiveStep { h: f64 },
    #[error("communication point {t_c} does not match the instance time {t} (use fmi2SetFMUstate to go back)")]
    CommunicationPoint { t_c: f64, t: f64 },
    /// The model refused the values or the step (its own typed error).
    #[error(transparent)]
    Model(#[from] crate::error::Error),
}

type R<T> = Result<T, SlaveError>;

fn bad_value(name: &str, value: f64, reason: impl Into<String>) -> SlaveError {
    SlaveError::BadValue {
        name: name.to_string(),
        value,
        reason: reason.into(),
    }
}

fn finite(name: &str, v: f64) -> R<()> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(bad_value(name, v, "the value must be finite"))
    }
}

impl Slave {
    pub fn new() -> Self {
        Self {
            params: Params::default(),
            solver: SolverSettings::default(),
            stepper: None,
            pending: false,
            start_time: 0.0,
            terminated: false,
            last_successful_time: 0.0,
            initialized: false,
            mode: Mode::CoSimulation,
        }
    }

    /// Configuring until fmi2ExitInitializationMode succeeded, running after it.
    pub fn phase(&self) -> Phase {
        if self.initialized {
            Phase::Running
        } else {
            Phase::Configuring
        }
    }

    pub fn time(&self) -> f64 {
        if let Some(run) = self.mode.point() {
            return run.t;
        }
        self.stepper.as_ref().map_or(self.start_time, Stepper::time)
    }

    /// A stepper on the current values.
    fn fresh_stepper(&self) -> R<Stepper> {
        let opts = self.solver.sim_options(self.params.omega_n());
        Ok(Stepper::new(&self.params, &opts, self.start_time)?)
    }

    fn build(&mut self) -> R<()> {
        self.stepper = Some(self.fresh_stepper()?);
        self.pending = false;
        Ok(())
    }

    /// The outputs, reflecting every value set so far (an input feeds through at once where
    /// ModelStructure says it does). Before initialization ends they are computed on a
    /// fresh stepper, after it on a copy that has taken up the pending values, neither of
    /// them kept: a getter changes nothing.
    fn outputs(&self, phase: Phase) -> R<SiOutputs> {
        if let Some(o) = self.mode.outputs(&self.params) {
            return Ok(o);
        }
        match (&self.stepper, phase) {
            (Some(s), _) if !self.pending => Ok(s.outputs()),
            (Some(s), Phase::Running) => {
                let mut next = s.clone();
                next.set_params(&self.params)?;
                Ok(next.outputs())
            }
            (_, Phase::Configuring) => Ok(self.fresh_stepper()?.outputs()),
            (None, Phase::Running) => Err(SlaveError::NotInitialized),
        }
    }

    /// The event indicators at the current point: the importer's under Model Exchange (with
    /// the latched modes' signs on a surface), else the switching functions of the stepper's.
    fn indicators(&self, phase: Phase) -> R<[f64; crate::me_point::INDICATORS]> {
        if let Some(z) = self.mode.indicators() {
            return Ok(z);
        }
        let stepper = self.current_stepper(phase)?;
        let sim = stepper.simulation();
        let mut z = [0.0; crate::me_point::INDICATORS];
        crate::ode::OdeSystem::event_functions(sim.model(), sim.tau(), sim.state(), &mut z);
        Ok(z)
    }

    /// The stepper the getters read: the running one, with the pending values taken up (a
    /// copy), or before initialization a fresh one.
    fn current_stepper(&self, phase: Phase) -> R<Stepper> {
        Ok(match (&self.stepper, phase) {
            (Some(s), _) if !self.pending => s.clone(),
            (Some(s), Phase::Running) => {
                let mut next = s.clone();
                next.set_params(&self.params)?;
                next
            }
            (_, Phase::Configuring) => self.fresh_stepper()?,
            (None, Phase::Running) => return Err(SlaveError::NotInitialized),
        })
    }

    /// The accelerations (the derivatives of the rates) at the current point: of the
    /// importer's point under Model Exchange, else of the stepper (with the pending values).
    fn accelerations(&self, phase: Phase) -> R<[f64; 8]> {
        if let Some(a) = self.mode.accelerations() {
            return Ok(a);
        }
        let d = self.current_stepper(phase)?.si_derivatives();
        let mut a = [0.0; 8];
        a[..6].copy_from_slice(&d.velocities);
        a[6..].copy_from_slice(&d.rotation_rates);
        Ok(a)
    }

    fn lookup(api: Kind, vr: u32) -> R<&'static Variable> {
        find(api, vr).ok_or(SlaveError::UnknownValueReference {
            kind: api.xml_element(),
            vr,
        })
    }

    /// Checks every value reference of `vrs` (in the family `api`) before anything is read,
    /// without copying the list, and computes the outputs once if any of them is an output.
    fn resolve(&mut self, phase: Phase, api: Kind, vrs: &[u32]) -> R<Option<SiOutputs>> {
        let mut needs_outputs = false;
        for &vr in vrs {
            needs_outputs |= Self::lookup(api, vr)?.causality == Causality::Output;
        }
        if needs_outputs {
            Ok(Some(self.outputs(phase)?))
        } else {
            Ok(None)
        }
    }

    fn variable(api: Kind, vr: u32) -> &'static Variable {
        find(api, vr).expect("checked by resolve")
    }

    fn check_settable(v: &Variable, phase: Phase) -> R<()> {
        match (v.causality, v.variability, phase) {
            (Causality::Output | Causality::Local, _, _) => Err(SlaveError::Output { name: v.name.clone() }),
            (Causality::Parameter, Variability::Fixed, Phase::Running) => {
                Err(SlaveError::Fixed { name: v.name.clone() })
            }
            _ => Ok(()),
        }
    }

    /// Refuses values the model cannot run with, judged on the whole model they make (a
    /// value can be valid alone and unusable with the others): before initialization ends, a
    /// model must build from them (its groups, options and starting equilibrium); after, the
    /// running model must take them up, as the next fmi2DoStep will.
    fn check_usable(&self, phase: Phase, params: &Params, solver: &SolverSettings) -> R<()> {
        params.validate()?;
        let opts = solver.sim_options(params.omega_n());
        if solver.max_step > 0.0 {
            // Said in seconds here (SimOptions::validate says it in units of 1/omega_n).
            let smallest = opts.smallest_max_step() / params.omega_n();
            if solver.max_step < smallest {
                return Err(bad_value(
                    "solver_max_step",
                    solver.max_step,
                    format!(
                        "below the smallest usable value {smallest:.3e} s (one natural period 2 pi/omega_n = {:.3e} s over the step budget of {} internal steps): every long step would end in fmi2Discard. 0 lets the solver choose",
                        std::f64::consts::TAU / params.omega_n(),
                        opts.max_steps
                    ),
                ));
            }
        }
        opts.validate()?;
        match (&self.stepper, phase) {
            (Some(current), Phase::Running) => {
                let mut next = current.clone();
                next.set_params(params).and_then(|_| next.set_options(&opts))
            }
            _ => Stepper::new(params, &opts, self.start_time).map(|_| ()),
        }
        .map_err(SlaveError::from)
    }

    /// One communication step from `t_c` to `t_c + h`. A refused step (fmi2Error) changes
    /// nothing: values set since the last step are taken up on a copy of the model, which
    /// replaces it only when the step has run.
    fn communication_step(&mut self, t_c: f64, h: f64) -> StepResult {
        if !t_c.is_finite() || !h.is_finite() {
            return StepResult::Error(SlaveError::NonFiniteStep { t_c, h });
        }
        if h <= 0.0 {
            return StepResult::Error(SlaveError::NonPositiveStep { h });
        }
        let Some(current) = self.stepper.as_ref() else {
            return StepResult::Error(SlaveError::NotInitialized);
        };
        let t = current.time();
        // Rounding of the importer's time grid is tolerated, a different point is not.
        let tolerance = 1e-12 * t.abs().max(1.0) + 1e-9 * h;
        if (t_c - t).abs() > tolerance {
            return StepResult::Error(SlaveError::CommunicationPoint { t_c, t });
        }
        // Everything that can refuse the step is checked before anything changes.
        if let Err(e) = current.check_step(h) {
            return StepResult::Error(e.into());
        }
        if self.pending {
            // Values set since the last step: taken up on a copy, which replaces the model
            // only if they are accepted.
            let mut next = current.clone();
            let opts = self.solver.sim_options(self.params.omega_n());
            if let Err(e) = next.set_params(&self.params).and_then(|_| next.set_options(&opts)) {
                return StepResult::Error(e.into());
            }
            self.stepper = Some(next);
            self.pending = false;
        }
        let stepper = self.stepper.as_mut().expect("initialized");
        let result = stepper.step(h);
        // The log of the step, bounded; drained whatever happened, so that nothing piles up.
        let (events, dropped) = stepper.take_events();
        match result {
            Ok(()) => {
                self.last_successful_time = stepper.time();
                StepResult::Ok(StepEvents { events, dropped })
            }
            Err(e) if e.kind().info().fmi_discard => {
                self.terminated = true;
                self.last_successful_time = stepper.reached_time();
                StepResult::Discard(
                    format!(
                        "{e}; the last good time is t = {} s. The state stays there.",
                        self.last_successful_time
                    ),
                    StepEvents { events, dropped },
                )
            }
            Err(e) => StepResult::Error(e.into()),
        }
    }

    /// Model Exchange's point, or before initialization the equilibrium of the current values.
    fn me_run(&self) -> Result<std::borrow::Cow<'_, ExchangeRun>, String> {
        self.mode.run(&self.params, self.start_time)
    }

    /// The running model (from initialization mode on).
    pub fn stepper(&self) -> Option<&Stepper> {
        self.stepper.as_ref()
    }

    /// The Runge–Kutta pair in use (chosen by the tolerance) and its work counters.
    pub fn solver_stats(&self) -> Option<(crate::ode::Method, crate::ode::SolverStats)> {
        self.stepper.as_ref().map(|s| {
            let sim = s.simulation();
            (sim.options().resolved_method(), sim.stats())
        })
    }
}

/// Log categories of this model, before the FMI layer's status categories.
pub use super::config::MODEL_LOG_CATEGORIES;

impl FmuModel for Slave {
    type Error = SlaveError;
    const LOG_CATEGORIES: &'static [(&'static str, &'static str)] = MODEL_LOG_CATEGORIES;
    const STATE_MAGIC: [u8; 8] = *b"WRMGEAR\0";
    // 2: the excitation mode, the nominal mesh frequency and the shaft rotation; 3: Model
    // Exchange's point (the interface's flag, the phase anchor, the modes, t, x, impacts).
    const STATE_VERSION: u16 = 3;
    const TIME_VALUE_REFERENCE: u32 = super::variables::VR_TIME;

    fn guid() -> &'static str {
        super::xml::guid()
    }

    fn kind_of(vr: u32) -> Option<Kind> {
        super::variables::by_value_reference(vr).map(|v| v.kind)
    }

    fn new() -> Self {
        Slave::new()
    }

    fn setup_experiment(&mut self, tolerance: Option<f64>, start_time: f64) -> R<()> {
        finite("startTime", start_time)?;
        if let Some(tol) = tolerance {
            if !(tol.is_finite() && (MIN_TOLERANCE..1.0).contains(&tol)) {
                let why = format!("must be in [{MIN_TOLERANCE:e}, 1): below that no step can meet it");
                return Err(bad_value("tolerance", tol, why));
            }
            // The absolute tolerance follows at 1 % of it, in units of b_c.
            self.solver.rtol = tol;
            self.solver.atol = tol * 1e-2;
        }
        self.start_time = start_time;
        self.last_successful_time = start_time;
        Ok(())
    }

    fn enter_initialization(&mut self) -> R<()> {
        self.build()?;
        Ok(self.mode.build(&self.params, self.start_time)?)
    }

    fn exit_initialization(&mut self) -> R<()> {
        if self.pending || self.stepper.is_none() {
            self.build()?;
        }
        self.mode.build(&self.params, self.start_time)?;
        self.last_successful_time = self.time();
        self.initialized = true;
        Ok(())
    }

    /// Reads `vrs` into `out` (same length).
    fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> R<()> {
        let phase = self.phase();
        let o = self.resolve(phase, Kind::Real, vrs)?;
        let wants = |f: fn(Binding) -> bool| vrs.iter().any(|&vr| f(Self::variable(Kind::Real, vr).binding));
        let acc = match wants(|b| matches!(b, Binding::Acceleration(_))) {
            true => Some(self.accelerations(phase)?),
            false => None,
        };
        let ind = match wants(|b| matches!(b, Binding::Indicator(_))) {
            true => Some(self.indicators(phase)?),
            false => None,
        };
        for (slot, &vr) in out.iter_mut().zip(vrs) {
            *slot = match Self::variable(Kind::Real, vr).binding {
                Binding::Param(i) => (PARAMETERS[i].get)(&self.params),
                Binding::RelativeTolerance => self.solver.rtol,
                Binding::AbsoluteTolerance => self.solver.atol,
                Binding::MaxStep => self.solver.max_step,
                Binding::Output(k) => match (OUTPUTS[k].get)(o.as_ref().expect("outputs computed")) {
                    OutputValue::Real(v) => v,
                    other => unreachable!("a Real variable reads {other:?}"),
                },
                Binding::Acceleration(k) => acc.expect("computed")[k],
                Binding::Indicator(k) => ind.expect("computed")[k],
                Binding::Formulation | Binding::Excitation => unreachable!("enumerations are Integers"),
            };
        }
        Ok(())
    }

    fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> R<()> {
        let phase = self.phase();
        let o = self.resolve(phase, Kind::Integer, vrs)?;
        for (slot, &vr) in out.iter_mut().zip(vrs) {
            *slot = match Self::variable(Kind::Integer, vr).binding {
                Binding::Formulation => self.params.formulation.code(),
                Binding::Excitation => self.params.excitation.code(),
                Binding::Output(k) => match (OUTPUTS[k].get)(o.as_ref().expect("outputs computed")) {
                    OutputValue::Integer(v) => v,
                    other => unreachable!("an Integer variable reads {other:?}"),
                },
                _ => unreachable!("only integer bindings have Integer kinds"),
            };
        }
        Ok(())
    }

    /// Reads `vrs`, handing each value to `write(k, value)`.
    fn get_boolean(&mut self, vrs: &[u32], write: &mut dyn FnMut(usize, bool)) -> R<()> {
        let phase = self.phase();
        let o = self.resolve(phase, Kind::Boolean, vrs)?;
        for (k, &vr) in vrs.iter().enumerate() {
            let value = match Self::variable(Kind::Boolean, vr).binding {
                Binding::Output(k) => match (OUTPUTS[k].get)(o.as_ref().expect("outputs computed")) {
                    OutputValue::Boolean(v) => v,
                    other => unreachable!("a Boolean variable reads {other:?}"),
                },
                _ => unreachable!("only outputs are Boolean"),
            };
            write(k, value);
        }
        Ok(())
    }

    /// Sets Real values; all or nothing.
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> R<()> {
        let phase = self.phase();
        let mut params = self.params.clone();
        let mut solver = self.solver;
        for (&vr, &value) in vrs.iter().zip(values) {
            let v = Self::lookup(Kind::Real, vr)?;
            Self::check_settable(v, phase)?;
            finite(&v.name, value)?;
            match v.binding {
                Binding::Param(i) => params.set(PARAMETERS[i].name, value)?,
                Binding::RelativeTolerance if (MIN_TOLERANCE..1.0).contains(&value) => solver.rtol = value,
                Binding::AbsoluteTolerance if value >= 1e-300 => solver.atol = value,
                Binding::MaxStep if value >= 0.0 => solver.max_step = value,
                Binding::RelativeTolerance => {
                    return Err(bad_value(&v.name, value, format!("must be in [{MIN_TOLERANCE:e}, 1)")));
                }
                Binding::AbsoluteTolerance => return Err(bad_value(&v.name, value, "must be >= 1e-300")),
                Binding::MaxStep => return Err(bad_value(&v.name, value, "must be >= 0")),
                Binding::Formulation
                | Binding::Excitation
                | Binding::Output(_)
                | Binding::Acceleration(_)
                | Binding::Indicator(_) => unreachable!("not Real parameters"),
            }
        }
        self.check_usable(phase, &params, &solver)?;
        self.mode
            .set_params(&self.params, &params, phase == Phase::Configuring, self.start_time)?;
        self.params = params;
        self.solver = solver;
        self.pending = true;
        Ok(())
    }

    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> R<()> {
        let phase = self.phase();
        let mut params = self.params.clone();
        for (&vr, &value) in vrs.iter().zip(values) {
            let v = Self::lookup(Kind::Integer, vr)?;
            Self::check_settable(v, phase)?;
            match v.binding {
                Binding::Formulation => {
                    params.formulation = Formulation::from_code(value)
                        .ok_or_else(|| bad_value("formulation", f64::from(value), "valid values are 1 and 2"))?;
                }
                Binding::Excitation => {
                    params.excitation = Excitation::from_code(value).ok_or_else(|| {
                        bad_value(
                            "excitation_mode",
                            f64::from(value),
                            "valid values are 1 (prescribed frequency) and 2 (shaft angle)",
                        )
                    })?;
                }
                _ => unreachable!("only the enumerations are settable Integers"),
            }
        }
        self.check_usable(phase, &params, &self.solver)?;
        self.mode
            .set_params(&self.params, &params, phase == Phase::Configuring, self.start_time)?;
        self.params = params;
        self.pending = true;
        Ok(())
    }

    /// There is no settable Boolean: every value reference is checked and refused.
    fn set_boolean(&mut self, vrs: &[u32], _value: &dyn Fn(usize) -> bool) -> R<()> {
        let phase = self.phase();
        for &vr in vrs {
            Self::check_settable(Self::lookup(Kind::Boolean, vr)?, phase)?;
        }
        Ok(())
    }

    fn terminated(&self) -> bool {
        self.terminated
    }

    fn last_successful_time(&self) -> f64 {
        match self.mode.point() {
            Some(run) => run.t,
            None => self.last_successful_time,
        }
    }

    const CONTINUOUS_STATES: usize = crate::me_point::STATES;
    const EVENT_INDICATORS: usize = crate::me_point::INDICATORS;

    fn model_exchange(&mut self) -> Result<(), String> {
        self.mode = Mode::ModelExchange(None);
        Ok(())
    }
    fn set_time(&mut self, t: f64) -> Result<(), String> {
        self.mode.run_mut()?.t = t;
        Ok(())
    }
    fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), String> {
        self.mode.run_mut()?.x.copy_from_slice(x);
        Ok(())
    }
    fn continuous_states(&mut self, x: &mut [f64]) -> Result<(), String> {
        x.copy_from_slice(&self.me_run()?.x);
        Ok(())
    }
    fn derivatives(&mut self, dx: &mut [f64]) -> Result<(), String> {
        dx.copy_from_slice(&self.me_run()?.derivatives());
        Ok(())
    }
    fn event_indicators(&mut self, z: &mut [f64]) -> Result<(), String> {
        let run = self.me_run()?;
        let mut all = [0.0; crate::me_point::INDICATORS];
        run.me.event_indicators(run.t, &run.x, &mut all);
        z.copy_from_slice(&all);
        Ok(())
    }
    fn nominals(&mut self, n: &mut [f64]) -> Result<(), String> {
        n.copy_from_slice(&self.me_run()?.me.nominals());
        Ok(())
    }
    fn update_discrete_states(&mut self) -> Result<fmi::model::EventUpdate, String> {
        Ok(self.mode.run_mut()?.update())
    }
    fn completed_integrator_step(&mut self) -> Result<fmi::model::CompletedStep, String> {
        Ok(fmi::model::CompletedStep {
            enter_event_mode: false,
            // Why the importer's point cannot be continued from (Exchange::out_of_range).
            terminate: {
                let run = self.me_run()?;
                run.me.out_of_range(run.t, &run.x)
            },
        })
    }

    /// The fixed parameters (and the formulation) whose values differ in `other`, as
    /// `name: this -> other`.
    fn fixed_parameter_changes(&self, other: &Slave) -> Vec<String> {
        let mut out = Vec::new();
        for v in super::variables::variables() {
            if let (Causality::Parameter, Variability::Fixed, Binding::Param(i)) =
                (v.causality, v.variability, v.binding)
            {
                let (a, b) = ((PARAMETERS[i].get)(&self.params), (PARAMETERS[i].get)(&other.params));
                if a.to_bits() != b.to_bits() {
                    out.push(format!("{}: {a} -> {b}", v.name));
                }
            }
        }
        if self.params.excitation != other.params.excitation {
            out.push(format!(
                "excitation_mode: {} -> {}",
                self.params.excitation.name(),
                other.params.excitation.name()
            ));
        }
        if self.params.formulation != other.params.formulation {
            out.push(format!(
                "formulation: {} -> {}",
                self.params.formulation.name(),
                other.params.formulation.name()
            ));
        }
        out
    }

    /// The slave's state as bytes (the payload of a serialized FMU state, fmi/src/saved_state.rs):
    /// parameters, solver settings, start time, terminated, last successful time, pending,
    /// and the running model if there is one.
    fn do_step(&mut self, t: f64, h: f64, log: &StepLog) -> StepOutcome<SlaveError> {
        match self.communication_step(t, h) {
            StepResult::Ok(events) => {
                log_events(&events, log);
                if (log.enabled)("logSolver")
                    && let Some((method, stats)) = self.solver_stats()
                {
                    (log.log)(
                        "logSolver",
                        &format!("t = {}: {} {stats:?}", self.time(), method.name()),
                    );
                }
                StepOutcome::Ok
            }
            StepResult::Discard(m, events) => {
                log_events(&events, log);
                StepOutcome::Discard(m)
            }
            StepResult::Error(m) => StepOutcome::Error(m),
        }
    }

    fn write_state(&self, out: &mut Vec<u8>) {
        let mut w = Writer(std::mem::take(out));
        self.write(&mut w);
        *out = w.0;
    }

    fn read_state(payload: &[u8], saved_in: SavedIn) -> Result<Slave, String> {
        let mut r = Reader::new(payload);
        let slave = Slave::read(&mut r, saved_in).map_err(|e| e.to_string())?;
        if !r.at_end() {
            return Err("trailing bytes in the serialized state".into());
        }
        Ok(slave)
    }
}

impl Slave {
    fn write(&self, w: &mut Writer) {
        self.params.write(w);
        self.solver.write(w);
        w.f64(self.start_time);
        w.bool(self.terminated);
        w.f64(self.last_successful_time);
        w.bool(self.pending);
        w.bool(self.stepper.is_some());
        if let Some(st) = &self.stepper {
            st.write(w);
        }
        // 3: Model Exchange's point.
        self.mode.write(w);
    }

    /// Reads what `write_state` wrote, with every value checked as strictly as the setters
    /// and the stepper would check it: a running model must be there from initialization
    /// mode on and not before, a terminated run only in StepFailed or Terminated.
    fn read(r: &mut Reader, saved_in: SavedIn) -> crate::error::Result<Slave> {
        let initialized = saved_in.initialized();
        let has_model = saved_in != SavedIn::Instantiated;
        let params = Params::read(r)?;
        let solver = SolverSettings::read(r)?;
        let start_time = r.finite()?;
        let terminated = r.bool()?;
        let last_successful_time = r.finite()?;
        let pending = r.bool()?;
        let stepper = if r.bool()? {
            let base = solver.sim_options(params.omega_n());
            let st = Stepper::read(r, &base, terminated)?;
            // Values set but not yet taken up can only be tunable ones.
            if !pending && *st.params() != params {
                return Err(invalid(
                    "the serialized state's running model differs from its parameters",
                ));
            }
            Some(st)
        } else {
            None
        };
        if has_model != stepper.is_some() {
            return Err(invalid(format!(
                "the serialized state {} a running model in its FMI state",
                if has_model { "lacks" } else { "has" }
            )));
        }
        // The last successful time is the instance time, except after a discarded step,
        // where it lies between the start and where the model got to.
        let time = stepper.as_ref().map_or(start_time, Stepper::time);
        let lst_ok = if terminated {
            // Where the discarded step got to (the model stays there).
            let reached = stepper.as_ref().map_or(start_time, Stepper::reached_time);
            last_successful_time >= start_time && last_successful_time <= reached
        } else {
            last_successful_time == time
        };
        if !lst_ok {
            return Err(invalid("the serialized state's last successful time is out of range"));
        }
        let mode = Mode::read(r, &params, start_time, has_model)?;
        Ok(Slave {
            params,
            solver,
            stepper,
            pending,
            start_time,
            terminated,
            last_successful_time,
            initialized,
            mode,
        })
    }
}

/// The crossings of a step, under logEvents (the log is bounded: the rest are counted).
fn log_events(events: &StepEvents, log: &StepLog) {
    if !(log.enabled)("logEvents") {
        return;
    }
    for e in &events.events {
        let what = match (e.impact(), e.direction) {
            (Some(side), _) => format!("impact ({side:?})"),
            (None, Direction::Rising) => "rising crossing".to_string(),
            (None, Direction::Falling) => "falling crossing".to_string(),
        };
        (log.log)(
            "logEvents",
            &format!("tau = {:.9}: {} of {}", e.tau, what, e.surface.label()),
        );
    }
    if events.dropped > 0 {
        (log.log)(
            "logEvents",
            &format!("{} more crossings in this step are not listed", events.dropped),
        );
    }
}
