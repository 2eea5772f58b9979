//! The worm-gear co-simulation slave: values by value reference, the communication step and
//! the snapshot. It knows the variable table but not the FMI state machine or C types; the
//! generic wrapper in `instance.rs` enforces the call sequence.

use super::variables::{
    Binding, Causality, DEFAULT_ABSOLUTE_TOLERANCE, DEFAULT_RELATIVE_TOLERANCE, Kind, Variability, Variable, find,
};
use crate::outputs::{OUTPUTS, OutputValue, SiOutputs};
use crate::params::{Formulation, PARAMETERS, Params};
use crate::sim::{ContactEvent, SimOptions};
use crate::stepper::Stepper;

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
    Error(String),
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

fn finite(name: &str, v: f64) -> Result<(), String> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(format!("`{name}` = {v}: the value must be finite"))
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

    /// The fixed parameters (and the formulation) whose values differ in `other`, as
    /// `name: this -> other`.
    pub fn fixed_parameter_changes(&self, other: &Slave) -> Vec<String> {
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
        if self.params.formulation != other.params.formulation {
            out.push(format!(
                "formulation: {} -> {}",
                self.params.formulation.name(),
                other.params.formulation.name()
            ));
        }
        out
    }

    pub fn time(&self) -> f64 {
        self.stepper.as_ref().map_or(self.start_time, |s| s.time())
    }

    pub fn terminated(&self) -> bool {
        self.terminated
    }

    pub fn last_successful_time(&self) -> f64 {
        self.last_successful_time
    }

    pub fn setup_experiment(&mut self, tolerance: Option<f64>, start_time: f64) -> Result<(), String> {
        finite("startTime", start_time)?;
        if let Some(tol) = tolerance {
            if !(tol.is_finite() && (MIN_TOLERANCE..1.0).contains(&tol)) {
                return Err(format!(
                    "tolerance {tol} must be in [{MIN_TOLERANCE:e}, 1): below that no step can meet it"
                ));
            }
            // The absolute tolerance follows at 1 % of it, in units of b_c.
            self.solver.rtol = tol;
            self.solver.atol = tol * 1e-2;
        }
        self.start_time = start_time;
        self.last_successful_time = start_time;
        Ok(())
    }

    /// A stepper on the current values.
    fn fresh_stepper(&self) -> Result<Stepper, String> {
        let opts = self.solver.sim_options(self.params.omega_n());
        Stepper::new(&self.params, &opts, self.start_time).map_err(|e| e.to_string())
    }

    fn build(&mut self) -> Result<(), String> {
        self.stepper = Some(self.fresh_stepper()?);
        self.pending = false;
        Ok(())
    }

    pub fn enter_initialization(&mut self) -> Result<(), String> {
        self.build()
    }

    pub fn exit_initialization(&mut self) -> Result<(), String> {
        if self.pending || self.stepper.is_none() {
            self.build()?;
        }
        self.last_successful_time = self.time();
        self.initialized = true;
        Ok(())
    }

    /// The outputs. Before initialization ends they reflect the values set since the last
    /// build, computed on a stepper that is not kept: a getter changes nothing.
    fn outputs(&self, phase: Phase) -> Result<SiOutputs, String> {
        match &self.stepper {
            Some(s) if !(phase == Phase::Configuring && self.pending) => Ok(s.outputs()),
            _ if phase == Phase::Configuring => Ok(self.fresh_stepper()?.outputs()),
            _ => Err("outputs are available from initialization mode on".to_string()),
        }
    }

    fn lookup(api: Kind, vr: u32) -> Result<&'static Variable, String> {
        find(api, vr).ok_or_else(|| format!("unknown {} value reference {vr}", api.xml_element()))
    }

    /// Checks every value reference of `vrs` (in the family `api`) before anything is read,
    /// without copying the list, and computes the outputs once if any of them is an output.
    fn resolve(&mut self, phase: Phase, api: Kind, vrs: &[u32]) -> Result<Option<SiOutputs>, String> {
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

    /// Reads `vrs` into `out` (same length).
    pub fn get_real(&mut self, phase: Phase, vrs: &[u32], out: &mut [f64]) -> Result<(), String> {
        let o = self.resolve(phase, Kind::Real, vrs)?;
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
                Binding::Formulation => unreachable!("formulation is an Integer"),
            };
        }
        Ok(())
    }

    pub fn get_integer(&mut self, phase: Phase, vrs: &[u32], out: &mut [i32]) -> Result<(), String> {
        let o = self.resolve(phase, Kind::Integer, vrs)?;
        for (slot, &vr) in out.iter_mut().zip(vrs) {
            *slot = match Self::variable(Kind::Integer, vr).binding {
                Binding::Formulation => self.params.formulation.code(),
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
    pub fn get_boolean(&mut self, phase: Phase, vrs: &[u32], mut write: impl FnMut(usize, bool)) -> Result<(), String> {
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

    fn check_settable(v: &Variable, phase: Phase) -> Result<(), String> {
        match (v.causality, v.variability, phase) {
            (Causality::Output, _, _) => Err(format!("`{}` is an output and cannot be set", v.name)),
            (Causality::Parameter, Variability::Fixed, Phase::Running) => Err(format!(
                "`{}` is a fixed parameter: it can only be set before fmi2ExitInitializationMode",
                v.name
            )),
            _ => Ok(()),
        }
    }

    /// Sets Real values; all or nothing.
    pub fn set_real(&mut self, phase: Phase, vrs: &[u32], values: &[f64]) -> Result<(), String> {
        let mut params = self.params.clone();
        let mut solver = self.solver;
        for (&vr, &value) in vrs.iter().zip(values) {
            let v = Self::lookup(Kind::Real, vr)?;
            Self::check_settable(v, phase)?;
            finite(&v.name, value)?;
            match v.binding {
                Binding::Param(i) => params.set(PARAMETERS[i].name, value).map_err(|e| e.to_string())?,
                Binding::RelativeTolerance if (MIN_TOLERANCE..1.0).contains(&value) => solver.rtol = value,
                Binding::AbsoluteTolerance if value >= 1e-300 => solver.atol = value,
                Binding::MaxStep if value >= 0.0 => solver.max_step = value,
                Binding::RelativeTolerance => {
                    return Err(format!("`{}` = {value} must be in [{MIN_TOLERANCE:e}, 1)", v.name));
                }
                Binding::AbsoluteTolerance => return Err(format!("`{}` = {value} must be >= 1e-300", v.name)),
                Binding::MaxStep => return Err(format!("`{}` = {value} must be >= 0", v.name)),
                Binding::Formulation | Binding::Output(_) => unreachable!("not Real parameters"),
            }
        }
        self.check_usable(phase, &params, &solver)?;
        self.params = params;
        self.solver = solver;
        self.pending = true;
        Ok(())
    }

    pub fn set_integer(&mut self, phase: Phase, vrs: &[u32], values: &[i32]) -> Result<(), String> {
        let mut params = self.params.clone();
        for (&vr, &value) in vrs.iter().zip(values) {
            let v = Self::lookup(Kind::Integer, vr)?;
            Self::check_settable(v, phase)?;
            match v.binding {
                Binding::Formulation => {
                    params.formulation = Formulation::from_code(value)
                        .ok_or_else(|| format!("`formulation` = {value}: valid values are 1 and 2"))?;
                }
                _ => unreachable!("only the formulation is a settable Integer"),
            }
        }
        self.check_usable(phase, &params, &self.solver)?;
        self.params = params;
        self.pending = true;
        Ok(())
    }

    /// Refuses values the model cannot run with, judged on the whole model they make (a
    /// value can be valid alone and unusable with the others): before initialization ends, a
    /// model must build from them (its groups, options and starting equilibrium); after, the
    /// running model must take them up, as the next fmi2DoStep will.
    fn check_usable(&self, phase: Phase, params: &Params, solver: &SolverSettings) -> Result<(), String> {
        params.validate().map_err(|e| e.to_string())?;
        let opts = solver.sim_options(params.omega_n());
        opts.validate().map_err(|e| e.to_string())?;
        match (&self.stepper, phase) {
            (Some(current), Phase::Running) => {
                let mut next = current.clone();
                next.set_params(params).and_then(|_| next.set_options(&opts))
            }
            _ => Stepper::new(params, &opts, self.start_time).map(|_| ()),
        }
        .map_err(|e| e.to_string())
    }

    /// There is no settable Boolean: every value reference is checked and refused.
    pub fn set_boolean(&mut self, phase: Phase, vrs: &[u32]) -> Result<(), String> {
        for &vr in vrs {
            Self::check_settable(Self::lookup(Kind::Boolean, vr)?, phase)?;
        }
        Ok(())
    }

    /// One communication step from `t_c` to `t_c + h`. A refused step (fmi2Error) changes
    /// nothing: values set since the last step are taken up on a copy of the model, which
    /// replaces it only when the step has run.
    pub fn do_step(&mut self, t_c: f64, h: f64) -> StepResult {
        if !t_c.is_finite() || !h.is_finite() {
            return StepResult::Error(format!("communication point {t_c} and step size {h} must be finite"));
        }
        if h <= 0.0 {
            return StepResult::Error(format!("communication step size {h} must be > 0"));
        }
        let Some(current) = self.stepper.as_ref() else {
            return StepResult::Error("the model is not initialized".into());
        };
        let t = current.time();
        // Rounding of the importer's time grid is tolerated, a different point is not.
        let tolerance = 1e-12 * t.abs().max(1.0) + 1e-9 * h;
        if (t_c - t).abs() > tolerance {
            return StepResult::Error(format!(
                "communication point {t_c} does not match the instance time {t} (use fmi2SetFMUstate to go back)"
            ));
        }
        // Everything that can refuse the step is checked before anything changes.
        if let Err(e) = current.check_step(h) {
            return StepResult::Error(e.to_string());
        }
        if self.pending {
            // Values set since the last step: taken up on a copy, which replaces the model
            // only if they are accepted.
            let mut next = current.clone();
            let opts = self.solver.sim_options(self.params.omega_n());
            if let Err(e) = next.set_params(&self.params).and_then(|_| next.set_options(&opts)) {
                return StepResult::Error(e.to_string());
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
            Err(e) if e.is_divergence() || matches!(e, crate::Error::StepBudgetExhausted { .. }) => {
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
            Err(e) => StepResult::Error(e.to_string()),
        }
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
