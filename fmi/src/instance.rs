//! The generic FMI 2.0 Co-Simulation wrapper: the state machine, with an allowed-state mask
//! per function, logging, and the status transitions the standard prescribes. It drives any
//! [`FmuModel`] and holds no C types; `ffi.rs` turns pointers into slices before calling it.
//!
//! Status rules:
//! - every fmi2Error from a bad call (wrong state, unknown value reference, bad value, bad
//!   step) moves the instance to the Error state. From there only getters, fmi2Reset,
//!   fmi2SetFMUstate (to a saved state), fmi2SetDebugLogging and fmi2FreeInstance are
//!   allowed: the standard's recovery paths;
//! - a refused call changes no value;
//! - a divergence in fmi2DoStep is fmi2Discard and moves to StepFailed;
//! - a panic caught at the C boundary is fmi2Fatal and moves to Fatal (only
//!   fmi2FreeInstance is then meaningful);
//! - optional functions this FMU declares it does not provide (directional and input/output
//!   derivatives, asynchronous stepping) return fmi2Error with a reason and change nothing.

pub use crate::fmi2::state_machine::{Fmi2, StatusKind};
pub use crate::logger::{LogSink, STATUS_LOG_CATEGORIES};
use crate::logger::{Logger, log_categories};
use crate::model::{EventUpdate, FmuModel, Kind, StepLog, StepOutcome};
use crate::saved_state::{Snapshot, deserialize, serialize};
use crate::state_machine::MeFunc;
pub use crate::state_machine::{Func, Standard, Status, saved_in, st};
use std::marker::PhantomData;

/// The first line of every call on an instance: checks the call sequence for `func` and
/// returns the refusal (fmi2Error, the Error state, a logged "illegal call sequence") from
/// the calling method if the function is not allowed in the current state.
macro_rules! enter {
    ($self:ident, $func:expr) => {
        if let Err(status) = $self.enter($func) {
            return status;
        }
    };
}

/// An instance of model `M` behind the API of standard `S` (FMI 2.0 unless said).
pub struct Instance<M: FmuModel, S: Standard = Fmi2> {
    name: String,
    logger: Logger,
    logging_on_at_instantiation: bool,
    state: u16,
    last_step_status: Status,
    model: M,
    standard: PhantomData<S>,
}

impl<M: FmuModel, S: Standard> Instance<M, S> {
    pub fn new(name: &str, sink: Option<LogSink>, logging_on: bool) -> Self {
        let names: Vec<&'static str> = log_categories::<M>().map(|c| c.0).collect();
        Self {
            name: name.to_string(),
            logger: Logger::new(sink, names, logging_on),
            logging_on_at_instantiation: logging_on,
            state: st::INSTANTIATED,
            last_step_status: Status::Ok,
            model: M::new(),
            standard: PhantomData,
        }
    }

    pub fn name(&self) -> &str {
        &self.name
    }
    pub fn state(&self) -> u16 {
        self.state
    }
    pub fn model(&self) -> &M {
        &self.model
    }

    /// Logs `message` under `category`. Errors and fatal messages are always passed on;
    /// everything else only with debug logging on and the category enabled.
    pub fn log(&self, status: Status, category: &str, message: &str) {
        self.logger.log(status, category, message);
    }

    /// Logs an error, moves to the Error state (Fatal stays Fatal) and returns fmi2Error.
    fn fail(&mut self, func: &str, message: &str) -> Status {
        self.log(Status::Error, "logStatusError", &format!("{func}: {message}"));
        if self.state != st::FATAL {
            self.state = st::ERROR;
        }
        Status::Error
    }

    /// An optional function this FMU does not provide: checked against its state mask like
    /// any call, then refused with fmi2Error (which, like every fmi2Error, ends in the Error
    /// state: the standard allows no further call but the recovery ones after an error).
    pub fn unsupported(&mut self, func: Func, why: &str) -> Status {
        enter!(self, func);
        self.fail(S::name(func), why)
    }

    /// The panic boundary reports here.
    pub fn fatal(&mut self, func: &str, message: &str) -> Status {
        self.log(
            Status::Fatal,
            "logStatusFatal",
            &format!("{func}: internal error: {message}"),
        );
        self.state = st::FATAL;
        Status::Fatal
    }

    /// Checks the call sequence before anything else of a call happens (the C layer calls it
    /// before it even looks at the call's arrays); on a violation logs "illegal call
    /// sequence" and fails.
    pub fn enter(&mut self, func: Func) -> Result<(), Status> {
        if self.state & S::allowed(func) != 0 {
            Ok(())
        } else {
            let mut msg = format!(
                "illegal call sequence: not allowed in state {}",
                S::state_name(self.state)
            );
            if func == Func::CancelStep {
                msg.push_str(" (fmi2DoStep is synchronous, so no step is ever in progress)");
            }
            Err(self.fail(S::name(func), &msg))
        }
    }

    /// A null or otherwise invalid argument.
    pub fn bad_argument(&mut self, func: &str, message: &str) -> Status {
        self.fail(func, message)
    }

    fn finish(&mut self, func: &str, r: Result<(), M::Error>) -> Status {
        match r {
            Ok(()) => Status::Ok,
            Err(e) => self.fail(func, &e.to_string()),
        }
    }

    /// fmi2SetDebugLogging. With `on` and no categories every category is enabled; with `on`
    /// and categories exactly those are; without `on` the categories given (all, if none is
    /// given) are switched off. `categories` yields the names one by one (the C layer reads
    /// them from the caller's array without copying it); a null or unknown name is an error
    /// and changes nothing.
    pub fn set_debug_logging<'a>(
        &mut self,
        on: bool,
        categories: impl Iterator<Item = Option<&'a str>> + Clone,
    ) -> Status {
        const F: Func = Func::SetDebugLogging;
        enter!(self, F);
        let mut any = false;
        for c in categories.clone() {
            any = true;
            match c {
                None => return self.fail(S::name(F), "a category name is a null pointer or not UTF-8"),
                Some(c) if !self.logger.names.contains(&c) => {
                    let valid = self.logger.names.join(", ");
                    return self.fail(S::name(F), &format!("unknown log category `{c}`; valid: {valid}"));
                }
                Some(_) => {}
            }
        }
        let logger = &mut self.logger;
        if !any {
            logger.enabled.iter_mut().for_each(|c| *c = on);
            return Status::Ok;
        }
        if on {
            logger.enabled.iter_mut().for_each(|c| *c = false);
        }
        for c in categories.flatten() {
            let i = logger.names.iter().position(|k| *k == c).expect("checked above");
            logger.enabled[i] = on;
        }
        Status::Ok
    }

    pub fn setup_experiment(&mut self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> Status {
        const F: Func = Func::SetupExperiment;
        enter!(self, F);
        match self.setup(F, tolerance, start, stop) {
            Ok(()) => Status::Ok,
            Err(s) => s,
        }
    }

    fn setup(&mut self, func: Func, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> Result<(), Status> {
        if let Some(stop) = stop
            && !(stop.is_finite() && stop >= start)
        {
            let msg = format!("stop time {stop} must be finite and >= the start time {start}");
            return Err(self.fail(S::name(func), &msg));
        }
        let r = self.model.setup_experiment(tolerance, start);
        match self.finish(S::name(func), r) {
            Status::Ok => Ok(()),
            s => Err(s),
        }
    }

    /// fmi3EnterInitializationMode: FMI 2.0's fmi2SetupExperiment and
    /// fmi2EnterInitializationMode in one call.
    pub fn enter_initialization_mode_with(&mut self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> Status {
        const F: Func = Func::EnterInitializationMode;
        enter!(self, F);
        if let Err(s) = self.setup(F, tolerance, start, stop) {
            return s;
        }
        self.initialize()
    }

    pub fn enter_initialization_mode(&mut self) -> Status {
        enter!(self, Func::EnterInitializationMode);
        self.initialize()
    }

    fn initialize(&mut self) -> Status {
        const F: Func = Func::EnterInitializationMode;
        let r = self.model.enter_initialization();
        let s = self.finish(S::name(F), r);
        if s == Status::Ok {
            self.state = st::INITIALIZATION_MODE;
        }
        s
    }

    pub fn exit_initialization_mode(&mut self) -> Status {
        const F: Func = Func::ExitInitializationMode;
        enter!(self, F);
        let r = self.model.exit_initialization();
        let s = self.finish(S::name(F), r);
        if s == Status::Ok {
            self.state = S::INITIALIZED;
        }
        s
    }

    pub fn terminate(&mut self) -> Status {
        enter!(self, Func::Terminate);
        self.state = st::TERMINATED;
        Status::Ok
    }

    pub fn reset(&mut self) -> Status {
        enter!(self, Func::Reset);
        self.model = M::new();
        if S::MODEL_EXCHANGE {
            // It was possible at instantiation, so it is now.
            let _ = self.model.model_exchange();
        }
        self.state = st::INSTANTIATED;
        let on = self.logging_on_at_instantiation;
        self.logger.enabled.iter_mut().for_each(|c| *c = on);
        self.last_step_status = Status::Ok;
        Status::Ok
    }

    /// Under an API with one getter per type (FMI 3.0), every value reference must be a
    /// variable of `kind` (the time, for Float64, too); FMI 2.0's Integer family serves
    /// Integers and Enumerations alike and the model checks its own value references.
    fn check_kinds(&mut self, func: Func, kind: Kind, vrs: &[u32]) -> Result<(), Status> {
        if !S::TYPED {
            return Ok(());
        }
        for &vr in vrs {
            let found = if S::DECLARES_TIME && vr == M::TIME_VALUE_REFERENCE {
                Some(Kind::Real)
            } else {
                M::kind_of(vr)
            };
            match found {
                Some(k) if k == kind => {}
                Some(k) => {
                    let msg = format!(
                        "value reference {vr} is a variable of type {}, not {}",
                        S::type_name(k),
                        S::type_name(kind)
                    );
                    return Err(self.fail(S::name(func), &msg));
                }
                None => return Err(self.fail(S::name(func), &format!("unknown value reference {vr}"))),
            }
        }
        Ok(())
    }

    /// Where `vrs` holds the independent variable (FMI 3.0's time): `Some(k)`, its index.
    fn time_index(vrs: &[u32]) -> Option<usize> {
        if S::DECLARES_TIME {
            vrs.iter().position(|&vr| vr == M::TIME_VALUE_REFERENCE)
        } else {
            None
        }
    }

    /// fmi2GetReal, fmi3GetFloat64. Never passes on a non-finite value with OK: one would
    /// mean the model left its range, which the parameter checks are there to prevent.
    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Status {
        const F: Func = Func::GetReal;
        enter!(self, F);
        if let Err(s) = self.check_kinds(F, Kind::Real, vrs) {
            return s;
        }
        let read = match Self::time_index(vrs) {
            None => self.model.get_real(vrs, out),
            // The time is the layer's: the model reads the others one by one (rare: an
            // importer reads the time from its own clock).
            Some(_) => vrs.iter().zip(out.iter_mut()).try_for_each(|(&vr, o)| {
                if vr == M::TIME_VALUE_REFERENCE {
                    *o = self.model.last_successful_time();
                    Ok(())
                } else {
                    self.model.get_real(&[vr], std::slice::from_mut(o))
                }
            }),
        };
        if let Err(e) = read {
            return self.fail(S::name(F), &e.to_string());
        }
        match vrs.iter().zip(out.iter()).find(|(_, v)| !v.is_finite()) {
            Some((vr, v)) => {
                let msg = format!("value reference {vr} is {v}: the model left its valid range");
                self.fail(S::name(F), &msg)
            }
            None => Status::Ok,
        }
    }

    /// fmi2GetInteger (Integers and Enumerations), fmi3GetInt32 (Integers).
    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Status {
        self.get_integer_as(Func::GetInteger, Kind::Integer, vrs, out)
    }

    /// fmi3GetInt64: Enumerations, read as the model's integers.
    pub fn get_enumeration(&mut self, vrs: &[u32], out: &mut [i32]) -> Status {
        self.get_integer_as(Func::GetInt64, Kind::Enumeration, vrs, out)
    }

    fn get_integer_as(&mut self, func: Func, kind: Kind, vrs: &[u32], out: &mut [i32]) -> Status {
        enter!(self, func);
        if let Err(s) = self.check_kinds(func, kind, vrs) {
            return s;
        }
        let r = self.model.get_integer(vrs, out);
        self.finish(S::name(func), r)
    }

    /// fmi2GetBoolean, fmi3GetBoolean: `write(k, value)` stores the k-th value (the C layer
    /// converts it).
    pub fn get_boolean(&mut self, vrs: &[u32], mut write: impl FnMut(usize, bool)) -> Status {
        const F: Func = Func::GetBoolean;
        enter!(self, F);
        if let Err(s) = self.check_kinds(F, Kind::Boolean, vrs) {
            return s;
        }
        let r = self.model.get_boolean(vrs, &mut write);
        self.finish(S::name(F), r)
    }

    /// This layer has no String variables: every value reference is unknown.
    pub fn get_string(&mut self, vrs: &[u32]) -> Status {
        self.no_variables(Func::GetString, "String", vrs)
    }

    /// A getter or setter of a type no variable of this layer has (Strings; FMI 3.0's
    /// Float32, the small integers, Binary, Clock): an empty list succeeds, any value
    /// reference is unknown.
    pub fn no_variables(&mut self, func: Func, type_name: &str, vrs: &[u32]) -> Status {
        enter!(self, func);
        match vrs.first() {
            None => Status::Ok,
            Some(vr) => self.fail(
                S::name(func),
                &format!("unknown {type_name} value reference {vr} (this FMU has no {type_name} variables)"),
            ),
        }
    }

    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Status {
        const F: Func = Func::SetReal;
        enter!(self, F);
        if let Err(s) = self.check_kinds(F, Kind::Real, vrs) {
            return s;
        }
        if Self::time_index(vrs).is_some() {
            let why = "the time is the independent variable: it is set by stepping, not by a setter";
            return self.fail(S::name(F), why);
        }
        let r = self.model.set_real(vrs, values);
        self.finish(S::name(F), r)
    }

    /// fmi2SetInteger (Integers and Enumerations), fmi3SetInt32 (Integers).
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Status {
        self.set_integer_as(Func::SetInteger, Kind::Integer, vrs, values)
    }

    /// fmi3SetInt64: Enumerations (the C layer has checked that each value fits an i32).
    pub fn set_enumeration(&mut self, vrs: &[u32], values: &[i32]) -> Status {
        self.set_integer_as(Func::SetInt64, Kind::Enumeration, vrs, values)
    }

    fn set_integer_as(&mut self, func: Func, kind: Kind, vrs: &[u32], values: &[i32]) -> Status {
        enter!(self, func);
        if let Err(s) = self.check_kinds(func, kind, vrs) {
            return s;
        }
        let r = self.model.set_integer(vrs, values);
        self.finish(S::name(func), r)
    }

    /// fmi2SetBoolean, fmi3SetBoolean: `value(k)` is the k-th value (the C layer converts it).
    pub fn set_boolean(&mut self, vrs: &[u32], value: impl Fn(usize) -> bool) -> Status {
        const F: Func = Func::SetBoolean;
        enter!(self, F);
        if let Err(s) = self.check_kinds(F, Kind::Boolean, vrs) {
            return s;
        }
        let r = self.model.set_boolean(vrs, &value);
        self.finish(S::name(F), r)
    }

    pub fn set_string(&mut self, vrs: &[u32]) -> Status {
        self.no_variables(Func::SetString, "String", vrs)
    }

    pub fn do_step(&mut self, t_c: f64, h: f64) -> Status {
        const F: Func = Func::DoStep;
        enter!(self, F);
        let logger = &self.logger;
        let enabled = |c: &str| logger.enabled(c);
        let log = |c: &str, m: &str| logger.log(Status::Ok, c, m);
        let status = match self.model.do_step(
            t_c,
            h,
            &StepLog {
                enabled: &enabled,
                log: &log,
            },
        ) {
            StepOutcome::Ok => Status::Ok,
            StepOutcome::Discard(m) => {
                self.log(Status::Discard, "logStatusDiscard", &format!("{}: {m}", S::name(F)));
                self.state = st::STEP_FAILED;
                Status::Discard
            }
            StepOutcome::Error(e) => self.fail(S::name(F), &e.to_string()),
        };
        self.last_step_status = status;
        status
    }

    /// A new Model Exchange instance (`Err`: the model has no Model Exchange interface).
    pub fn new_exchange(name: &str, sink: Option<LogSink>, logging_on: bool) -> Result<Self, (String, Self)> {
        let mut me = Self::new(name, sink, logging_on);
        match me.model.model_exchange() {
            Ok(()) => Ok(me),
            Err(e) => Err((e, me)),
        }
    }

    /// The checks every Model Exchange call makes after the state check: a Model Exchange
    /// instance, and an array of the model's length.
    fn exchange_call(&mut self, func: Func, len: usize, want: usize, what: &str) -> Result<(), Status> {
        self.enter(func)?;
        if !S::MODEL_EXCHANGE {
            let why = "not provided: this is a Co-Simulation instance (instantiate it for Model Exchange)";
            return Err(self.fail(S::name(func), why));
        }
        if len != want {
            let msg = format!("{len} {what} given; this model has {want}");
            return Err(self.fail(S::name(func), &msg));
        }
        Ok(())
    }

    fn model_result(&mut self, func: Func, r: Result<(), String>) -> Status {
        match r {
            Ok(()) => Status::Ok,
            Err(e) => self.fail(S::name(func), &e),
        }
    }

    /// Fails if any of `values` is not finite (one would mean the model left its range).
    fn all_finite(&mut self, func: Func, what: &str, values: &[f64]) -> Status {
        match values.iter().position(|v| !v.is_finite()) {
            Some(k) => {
                let msg = format!("{what}[{k}] is {}: the model left its valid range", values[k]);
                self.fail(S::name(func), &msg)
            }
            None => Status::Ok,
        }
    }

    pub fn set_time(&mut self, t: f64) -> Status {
        const F: Func = Func::ModelExchange(MeFunc::SetTime);
        if let Err(s) = self.exchange_call(F, 0, 0, "") {
            return s;
        }
        if !t.is_finite() {
            return self.fail(S::name(F), &format!("time {t} must be finite"));
        }
        let r = self.model.set_time(t);
        self.model_result(F, r)
    }

    pub fn set_continuous_states(&mut self, x: &[f64]) -> Status {
        const F: Func = Func::ModelExchange(MeFunc::SetContinuousStates);
        if let Err(s) = self.exchange_call(F, x.len(), M::CONTINUOUS_STATES, "states") {
            return s;
        }
        if let Some(k) = x.iter().position(|v| !v.is_finite()) {
            return self.fail(S::name(F), &format!("state {k} is {}: the states must be finite", x[k]));
        }
        let r = self.model.set_continuous_states(x);
        self.model_result(F, r)
    }

    /// fmi2GetDerivatives and the other getters of the continuous part: `which` names it.
    pub fn get_continuous(&mut self, which: MeFunc, out: &mut [f64]) -> Status {
        let func = Func::ModelExchange(which);
        let (want, what) = match which {
            MeFunc::GetEventIndicators => (M::EVENT_INDICATORS, "event indicators"),
            _ => (M::CONTINUOUS_STATES, "states"),
        };
        if let Err(s) = self.exchange_call(func, out.len(), want, what) {
            return s;
        }
        let r = match which {
            MeFunc::GetContinuousStateDerivatives => self.model.derivatives(out),
            MeFunc::GetEventIndicators => self.model.event_indicators(out),
            MeFunc::GetContinuousStates => self.model.continuous_states(out),
            MeFunc::GetNominalsOfContinuousStates => self.model.nominals(out),
            other => unreachable!("{other:?} is no getter"),
        };
        match self.model_result(func, r) {
            Status::Ok => self.all_finite(func, what, out),
            s => s,
        }
    }

    /// fmi3GetNumberOfContinuousStates and fmi3GetNumberOfEventIndicators.
    pub fn number_of(&mut self, which: MeFunc) -> Result<usize, Status> {
        self.exchange_call(Func::ModelExchange(which), 0, 0, "")?;
        Ok(match which {
            MeFunc::GetNumberOfEventIndicators => M::EVENT_INDICATORS,
            _ => M::CONTINUOUS_STATES,
        })
    }

    pub fn enter_event_mode(&mut self) -> Status {
        const F: Func = Func::EnterEventMode;
        if let Err(s) = self.exchange_call(F, 0, 0, "") {
            return s;
        }
        self.state = st::EVENT_MODE;
        Status::Ok
    }

    pub fn new_discrete_states(&mut self) -> Result<EventUpdate, Status> {
        const F: Func = Func::UpdateDiscreteStates;
        self.exchange_call(F, 0, 0, "")?;
        self.model
            .update_discrete_states()
            .map_err(|e| self.fail(S::name(F), &e))
    }

    pub fn enter_continuous_time_mode(&mut self) -> Status {
        const F: Func = Func::ModelExchange(MeFunc::EnterContinuousTimeMode);
        if let Err(s) = self.exchange_call(F, 0, 0, "") {
            return s;
        }
        self.state = st::CONTINUOUS_TIME_MODE;
        Status::Ok
    }

    /// `Ok((enter event mode, terminate simulation))`. A model that cannot go on from this
    /// point says why: logged as a warning (category logStatusWarning), the call itself
    /// succeeds and the importer is told to terminate.
    pub fn completed_integrator_step(&mut self) -> Result<(bool, bool), Status> {
        const F: Func = Func::ModelExchange(MeFunc::CompletedIntegratorStep);
        self.exchange_call(F, 0, 0, "")?;
        let step = self
            .model
            .completed_integrator_step()
            .map_err(|e| self.fail(S::name(F), &e))?;
        if let Some(why) = &step.terminate {
            self.log(
                Status::Warning,
                "logStatusWarning",
                &format!("{}: terminateSimulation: {why}", S::name(F)),
            );
        }
        Ok((step.enter_event_mode, step.terminate.is_some()))
    }

    /// An fmi2Get*Status query. A kind the getter cannot provide (no step is ever pending,
    /// there are no Integer statuses, a kind of another type) is fmi2Discard, with the
    /// instance unchanged, as the standard asks; an unknown kind code is an error.
    pub fn get_status(&mut self, func: Func, kind: i32) -> Result<StatusValue, Status> {
        self.enter(func)?;
        let Some(kind) = StatusKind::from_code(kind) else {
            return Err(self.fail(S::name(func), &format!("unknown fmi2StatusKind {kind}")));
        };
        let value = match kind {
            StatusKind::DoStepStatus => StatusValue::Status(self.last_step_status),
            StatusKind::PendingStatus => StatusValue::Text("no asynchronous step is pending"),
            StatusKind::LastSuccessfulTime => StatusValue::Real(self.model.last_successful_time()),
            StatusKind::Terminated => StatusValue::Boolean(self.model.terminated()),
        };
        let providable = matches!(
            (func, value),
            (Func::GetStatus, StatusValue::Status(_))
                | (Func::GetRealStatus, StatusValue::Real(_))
                | (Func::GetBooleanStatus, StatusValue::Boolean(_))
        );
        if providable {
            Ok(value)
        } else {
            let msg = format!("{}: {kind:?} is not provided by this getter", S::name(func));
            self.log(Status::Discard, "logStatusDiscard", &msg);
            Err(Status::Discard)
        }
    }

    pub fn get_fmu_state(&mut self) -> Result<Snapshot<M, S>, Status> {
        self.enter(Func::GetFmuState)?;
        Ok(Snapshot {
            fmi_state: self.state,
            model: self.model.clone(),
            standard: PhantomData,
        })
    }

    /// fmi2SetFMUstate. The state carries every parameter; if its fixed parameters differ
    /// from the instance's, they are restored with it and the call returns fmi2Warning with
    /// the list.
    pub fn set_fmu_state(&mut self, s: &Snapshot<M, S>) -> Status {
        enter!(self, Func::SetFmuState);
        if S::saved_in(s.fmi_state).is_none() {
            // Saved in Error: restoring it would only return to Error (and deserialization
            // refuses such a state too). A state saved before the error is the way back.
            let msg = format!(
                "the FMU state was saved in the Error state and cannot be restored; restore one saved before the error, or call {}",
                S::name(Func::Reset)
            );
            return self.fail(S::name(Func::SetFmuState), &msg);
        }
        let changed = self.model.fixed_parameter_changes(&s.model);
        self.model = s.model.clone();
        self.state = s.fmi_state;
        if changed.is_empty() {
            Status::Ok
        } else {
            let msg = format!(
                "{}: the state's fixed parameters differ from the instance's and are restored with it: {}",
                S::name(Func::SetFmuState),
                changed.join(", ")
            );
            self.log(Status::Warning, "logStatusWarning", &msg);
            Status::Warning
        }
    }

    pub fn serialize(s: &Snapshot<M, S>) -> Vec<u8> {
        serialize(s)
    }

    pub fn deserialize(&mut self, bytes: &[u8]) -> Result<Snapshot<M, S>, Status> {
        const F: Func = Func::DeSerializeFmuState;
        self.enter(F)?;
        deserialize(bytes).map_err(|e| self.fail(S::name(F), &e.to_string()))
    }
}

/// The value of an fmi2Get*Status query.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StatusValue {
    Status(Status),
    Real(f64),
    Boolean(bool),
    Text(&'static str),
}

/// A saved state of any model, as the C layer holds it.
pub trait SavedState: std::any::Any + Send {
    fn as_any(&self) -> &dyn std::any::Any;
    /// The bytes of fmi2SerializeFMUstate.
    fn serialize(&self) -> Vec<u8>;
}

impl<M: FmuModel, S: Standard> SavedState for Snapshot<M, S> {
    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
    fn serialize(&self) -> Vec<u8> {
        serialize(self)
    }
}

/// An instance of any model, as the C layer drives it: [`Instance`]'s calls, object-safe, so
/// that the exports exist once for every FMU built on this layer.
pub trait Component: Send {
    fn enter(&mut self, func: Func) -> Result<(), Status>;
    fn fatal(&mut self, func: &str, message: &str) -> Status;
    fn bad_argument(&mut self, func: &str, message: &str) -> Status;
    fn unsupported(&mut self, func: Func, why: &str) -> Status;
    /// `name(k)` is the k-th of `n` category names (None: a null pointer or not UTF-8).
    fn set_debug_logging<'a>(&mut self, on: bool, n: usize, name: &'a dyn Fn(usize) -> Option<&'a str>) -> Status;
    fn setup_experiment(&mut self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> Status;
    fn enter_initialization_mode(&mut self) -> Status;
    fn enter_initialization_mode_with(&mut self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> Status;
    fn exit_initialization_mode(&mut self) -> Status;
    fn terminate(&mut self) -> Status;
    fn reset(&mut self) -> Status;
    fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Status;
    fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Status;
    fn get_boolean(&mut self, vrs: &[u32], write: &mut dyn FnMut(usize, bool)) -> Status;
    fn get_string(&mut self, vrs: &[u32]) -> Status;
    fn get_enumeration(&mut self, vrs: &[u32], out: &mut [i32]) -> Status;
    fn set_enumeration(&mut self, vrs: &[u32], values: &[i32]) -> Status;
    fn no_variables(&mut self, func: Func, type_name: &str, vrs: &[u32]) -> Status;
    /// The model's time after the last step (FMI 3.0's fmi3DoStep reports it).
    fn last_successful_time(&self) -> f64;
    /// The model cannot continue (FMI 3.0's terminateSimulation).
    fn terminated(&self) -> bool;
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Status;
    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Status;
    fn set_boolean(&mut self, vrs: &[u32], value: &dyn Fn(usize) -> bool) -> Status;
    fn set_string(&mut self, vrs: &[u32]) -> Status;
    fn do_step(&mut self, t: f64, h: f64) -> Status;
    fn get_status(&mut self, func: Func, kind: i32) -> Result<StatusValue, Status>;
    fn get_fmu_state(&mut self) -> Result<Box<dyn SavedState>, Status>;
    fn set_time(&mut self, t: f64) -> Status;
    fn set_continuous_states(&mut self, x: &[f64]) -> Status;
    fn get_continuous(&mut self, which: MeFunc, out: &mut [f64]) -> Status;
    fn enter_event_mode(&mut self) -> Status;
    fn number_of(&mut self, which: MeFunc) -> Result<usize, Status>;
    fn new_discrete_states(&mut self) -> Result<EventUpdate, Status>;
    fn enter_continuous_time_mode(&mut self) -> Status;
    fn completed_integrator_step(&mut self) -> Result<(bool, bool), Status>;
    fn set_fmu_state(&mut self, state: &dyn SavedState) -> Status;
    fn deserialize(&mut self, bytes: &[u8]) -> Result<Box<dyn SavedState>, Status>;
}

impl<M: FmuModel, S: Standard> Component for Instance<M, S> {
    fn enter(&mut self, func: Func) -> Result<(), Status> {
        Instance::enter(self, func)
    }
    fn fatal(&mut self, func: &str, message: &str) -> Status {
        Instance::fatal(self, func, message)
    }
    fn bad_argument(&mut self, func: &str, message: &str) -> Status {
        Instance::bad_argument(self, func, message)
    }
    fn unsupported(&mut self, func: Func, why: &str) -> Status {
        Instance::unsupported(self, func, why)
    }
    fn set_debug_logging<'a>(&mut self, on: bool, n: usize, name: &'a dyn Fn(usize) -> Option<&'a str>) -> Status {
        Instance::set_debug_logging(self, on, (0..n).map(name))
    }
    fn setup_experiment(&mut self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> Status {
        Instance::setup_experiment(self, tolerance, start, stop)
    }
    fn enter_initialization_mode(&mut self) -> Status {
        Instance::enter_initialization_mode(self)
    }
    fn enter_initialization_mode_with(&mut self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> Status {
        Instance::enter_initialization_mode_with(self, tolerance, start, stop)
    }
    fn exit_initialization_mode(&mut self) -> Status {
        Instance::exit_initialization_mode(self)
    }
    fn terminate(&mut self) -> Status {
        Instance::terminate(self)
    }
    fn reset(&mut self) -> Status {
        Instance::reset(self)
    }
    fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Status {
        Instance::get_real(self, vrs, out)
    }
    fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Status {
        Instance::get_integer(self, vrs, out)
    }
    fn get_boolean(&mut self, vrs: &[u32], write: &mut dyn FnMut(usize, bool)) -> Status {
        Instance::get_boolean(self, vrs, write)
    }
    fn get_string(&mut self, vrs: &[u32]) -> Status {
        Instance::get_string(self, vrs)
    }
    fn get_enumeration(&mut self, vrs: &[u32], out: &mut [i32]) -> Status {
        Instance::get_enumeration(self, vrs, out)
    }
    fn set_enumeration(&mut self, vrs: &[u32], values: &[i32]) -> Status {
        Instance::set_enumeration(self, vrs, values)
    }
    fn no_variables(&mut self, func: Func, type_name: &str, vrs: &[u32]) -> Status {
        Instance::no_variables(self, func, type_name, vrs)
    }
    fn last_successful_time(&self) -> f64 {
        self.model.last_successful_time()
    }
    fn terminated(&self) -> bool {
        self.state == st::STEP_FAILED || self.model.terminated()
    }
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Status {
        Instance::set_real(self, vrs, values)
    }
    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Status {
        Instance::set_integer(self, vrs, values)
    }
    fn set_boolean(&mut self, vrs: &[u32], value: &dyn Fn(usize) -> bool) -> Status {
        Instance::set_boolean(self, vrs, value)
    }
    fn set_string(&mut self, vrs: &[u32]) -> Status {
        Instance::set_string(self, vrs)
    }
    fn do_step(&mut self, t: f64, h: f64) -> Status {
        Instance::do_step(self, t, h)
    }
    fn get_status(&mut self, func: Func, kind: i32) -> Result<StatusValue, Status> {
        Instance::get_status(self, func, kind)
    }
    fn get_fmu_state(&mut self) -> Result<Box<dyn SavedState>, Status> {
        Instance::get_fmu_state(self).map(|s| Box::new(s) as Box<dyn SavedState>)
    }
    fn set_time(&mut self, t: f64) -> Status {
        Instance::set_time(self, t)
    }
    fn set_continuous_states(&mut self, x: &[f64]) -> Status {
        Instance::set_continuous_states(self, x)
    }
    fn get_continuous(&mut self, which: MeFunc, out: &mut [f64]) -> Status {
        Instance::get_continuous(self, which, out)
    }
    fn enter_event_mode(&mut self) -> Status {
        Instance::enter_event_mode(self)
    }
    fn number_of(&mut self, which: MeFunc) -> Result<usize, Status> {
        Instance::number_of(self, which)
    }
    fn new_discrete_states(&mut self) -> Result<EventUpdate, Status> {
        Instance::new_discrete_states(self)
    }
    fn enter_continuous_time_mode(&mut self) -> Status {
        Instance::enter_continuous_time_mode(self)
    }
    fn completed_integrator_step(&mut self) -> Result<(bool, bool), Status> {
        Instance::completed_integrator_step(self)
    }
    fn set_fmu_state(&mut self, state: &dyn SavedState) -> Status {
        match state.as_any().downcast_ref::<Snapshot<M, S>>() {
            Some(s) => Instance::set_fmu_state(self, s),
            None => {
                let why = "the FMU state belongs to another model";
                Instance::bad_argument(self, S::name(Func::SetFmuState), why)
            }
        }
    }
    fn deserialize(&mut self, bytes: &[u8]) -> Result<Box<dyn SavedState>, Status> {
        Instance::deserialize(self, bytes).map(|s| Box::new(s) as Box<dyn SavedState>)
    }
}
