//! The generic FMI 2.0 Co-Simulation wrapper: the state machine, with an allowed-state mask
//! per function, logging, and the status transitions the standard prescribes. It drives a
//! [`Slave`] and holds no C types; `ffi.rs` turns pointers into slices before calling it.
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

use super::slave::{Phase, Slave, StepResult};
use super::state::{Snapshot, deserialize, serialize};
use super::xml::LOG_CATEGORIES;
use crate::ode::Direction;

/// fmi2Status.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
#[repr(i32)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
    Pending = 5,
}

/// FMI 2.0 Co-Simulation states, as bits so that a set of states is a mask.
pub mod st {
    pub const INSTANTIATED: u16 = 1 << 0;
    pub const INITIALIZATION_MODE: u16 = 1 << 1;
    pub const STEP_COMPLETE: u16 = 1 << 2;
    pub const STEP_IN_PROGRESS: u16 = 1 << 3;
    pub const STEP_FAILED: u16 = 1 << 4;
    pub const STEP_CANCELED: u16 = 1 << 5;
    pub const TERMINATED: u16 = 1 << 6;
    pub const ERROR: u16 = 1 << 7;
    pub const FATAL: u16 = 1 << 8;

    pub fn name(s: u16) -> &'static str {
        match s {
            INSTANTIATED => "Instantiated",
            INITIALIZATION_MODE => "InitializationMode",
            STEP_COMPLETE => "StepComplete",
            STEP_IN_PROGRESS => "StepInProgress",
            STEP_FAILED => "StepFailed",
            STEP_CANCELED => "StepCanceled",
            TERMINATED => "Terminated",
            ERROR => "Error",
            FATAL => "Fatal",
            _ => "invalid",
        }
    }

    /// True for exactly one state bit.
    pub fn is_state(s: u16) -> bool {
        s.count_ones() == 1 && s <= FATAL
    }
}

/// Allowed states per function (FMI 2.0 standard, section 4.2.4, Co-Simulation).
pub mod mask {
    use super::st::*;
    const LIVE: u16 = INSTANTIATED
        | INITIALIZATION_MODE
        | STEP_COMPLETE
        | STEP_IN_PROGRESS
        | STEP_FAILED
        | STEP_CANCELED
        | TERMINATED
        | ERROR;
    const AFTER_INSTANTIATION: u16 =
        INITIALIZATION_MODE | STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR;
    pub const SET_DEBUG_LOGGING: u16 = LIVE;
    pub const SETUP_EXPERIMENT: u16 = INSTANTIATED;
    pub const ENTER_INITIALIZATION_MODE: u16 = INSTANTIATED;
    pub const EXIT_INITIALIZATION_MODE: u16 = INITIALIZATION_MODE;
    pub const TERMINATE: u16 = STEP_COMPLETE | STEP_FAILED | STEP_CANCELED;
    pub const RESET: u16 = LIVE & !STEP_IN_PROGRESS;
    pub const GET: u16 = AFTER_INSTANTIATION;
    pub const SET: u16 = INSTANTIATED | INITIALIZATION_MODE | STEP_COMPLETE;
    pub const FMU_STATE: u16 = LIVE & !STEP_IN_PROGRESS;
    pub const DIRECTIONAL_DERIVATIVE: u16 = AFTER_INSTANTIATION;
    pub const SET_INPUT_DERIVATIVES: u16 = INSTANTIATED | INITIALIZATION_MODE | STEP_COMPLETE;
    pub const GET_OUTPUT_DERIVATIVES: u16 = STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR;
    pub const DO_STEP: u16 = STEP_COMPLETE;
    pub const CANCEL_STEP: u16 = STEP_IN_PROGRESS;
    pub const GET_STATUS: u16 = STEP_COMPLETE | STEP_IN_PROGRESS | STEP_FAILED | TERMINATED;
}

/// fmi2StatusKind.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StatusKind {
    DoStepStatus,
    PendingStatus,
    LastSuccessfulTime,
    Terminated,
}

impl StatusKind {
    pub fn from_code(c: i32) -> Option<Self> {
        match c {
            0 => Some(StatusKind::DoStepStatus),
            1 => Some(StatusKind::PendingStatus),
            2 => Some(StatusKind::LastSuccessfulTime),
            3 => Some(StatusKind::Terminated),
            _ => None,
        }
    }
}

/// A message sink: (status, category, message). Built by the C layer around the
/// importer's logger callback.
pub type LogSink = Box<dyn Fn(Status, &str, &str) + Send>;

pub struct Instance {
    name: String,
    sink: Option<LogSink>,
    logging_on_at_instantiation: bool,
    logging_on: bool,
    /// Enabled flag per entry of `LOG_CATEGORIES`.
    categories: Vec<bool>,
    state: u16,
    last_step_status: Status,
    slave: Slave,
}

impl Instance {
    pub fn new(name: &str, sink: Option<LogSink>, logging_on: bool) -> Self {
        Self {
            name: name.to_string(),
            sink,
            logging_on_at_instantiation: logging_on,
            logging_on,
            categories: vec![true; LOG_CATEGORIES.len()],
            state: st::INSTANTIATED,
            last_step_status: Status::Ok,
            slave: Slave::new(),
        }
    }

    pub fn name(&self) -> &str {
        &self.name
    }
    pub fn state(&self) -> u16 {
        self.state
    }
    pub fn slave(&self) -> &Slave {
        &self.slave
    }

    fn category_enabled(&self, category: &str) -> bool {
        self.logging_on
            && LOG_CATEGORIES
                .iter()
                .position(|c| c.0 == category)
                .is_some_and(|i| self.categories[i])
    }

    /// Logs `message` under `category`. Errors and fatal messages are always passed on;
    /// everything else only with debug logging on and the category enabled.
    pub fn log(&self, status: Status, category: &str, message: &str) {
        let always = status >= Status::Error;
        if let Some(sink) = &self.sink
            && (always || self.category_enabled(category))
        {
            sink(status, category, message);
        }
    }

    /// Logs an error, moves to the Error state (Fatal stays Fatal) and returns fmi2Error.
    fn fail(&mut self, func: &str, message: &str) -> Status {
        self.log(Status::Error, "logStatusError", &format!("{func}: {message}"));
        if self.state != st::FATAL {
            self.state = st::ERROR;
        }
        Status::Error
    }

    /// Refuses an optional function this FMU does not provide; changes nothing.
    pub fn unsupported(&self, func: &str, why: &str) -> Status {
        self.log(Status::Error, "logStatusError", &format!("{func}: {why}"));
        Status::Error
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

    /// Checks the call sequence; on a violation logs "illegal call sequence" and fails.
    pub fn allowed(&mut self, func: &str, allowed: u16) -> Result<(), Status> {
        if self.state & allowed != 0 {
            Ok(())
        } else {
            let msg = format!("illegal call sequence: not allowed in state {}", st::name(self.state));
            Err(self.fail(func, &msg))
        }
    }

    /// A null or otherwise invalid argument.
    pub fn bad_argument(&mut self, func: &str, message: &str) -> Status {
        self.fail(func, message)
    }

    fn phase(&self) -> Phase {
        if self.state & (st::INSTANTIATED | st::INITIALIZATION_MODE) != 0 {
            Phase::Configuring
        } else {
            Phase::Running
        }
    }

    fn finish(&mut self, func: &str, r: Result<(), String>) -> Status {
        match r {
            Ok(()) => Status::Ok,
            Err(m) => self.fail(func, &m),
        }
    }

    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Status {
        const F: &str = "fmi2SetDebugLogging";
        if let Err(s) = self.allowed(F, mask::SET_DEBUG_LOGGING) {
            return s;
        }
        let mut idx = Vec::with_capacity(categories.len());
        for c in categories {
            match LOG_CATEGORIES.iter().position(|k| k.0 == *c) {
                Some(i) => idx.push(i),
                None => {
                    let valid: Vec<&str> = LOG_CATEGORIES.iter().map(|k| k.0).collect();
                    return self.fail(F, &format!("unknown log category `{c}`; valid: {}", valid.join(", ")));
                }
            }
        }
        self.logging_on = on;
        if idx.is_empty() {
            self.categories.iter_mut().for_each(|c| *c = on);
        } else {
            for i in idx {
                self.categories[i] = on;
            }
        }
        Status::Ok
    }

    pub fn setup_experiment(&mut self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> Status {
        const F: &str = "fmi2SetupExperiment";
        if let Err(s) = self.allowed(F, mask::SETUP_EXPERIMENT) {
            return s;
        }
        if let Some(stop) = stop
            && !(stop.is_finite() && stop >= start)
        {
            return self.fail(
                F,
                &format!("stop time {stop} must be finite and >= the start time {start}"),
            );
        }
        let r = self.slave.setup_experiment(tolerance, start);
        self.finish(F, r)
    }

    pub fn enter_initialization_mode(&mut self) -> Status {
        const F: &str = "fmi2EnterInitializationMode";
        if let Err(s) = self.allowed(F, mask::ENTER_INITIALIZATION_MODE) {
            return s;
        }
        let r = self.slave.enter_initialization();
        let s = self.finish(F, r);
        if s == Status::Ok {
            self.state = st::INITIALIZATION_MODE;
        }
        s
    }

    pub fn exit_initialization_mode(&mut self) -> Status {
        const F: &str = "fmi2ExitInitializationMode";
        if let Err(s) = self.allowed(F, mask::EXIT_INITIALIZATION_MODE) {
            return s;
        }
        let r = self.slave.exit_initialization();
        let s = self.finish(F, r);
        if s == Status::Ok {
            self.state = st::STEP_COMPLETE;
        }
        s
    }

    pub fn terminate(&mut self) -> Status {
        if let Err(s) = self.allowed("fmi2Terminate", mask::TERMINATE) {
            return s;
        }
        self.state = st::TERMINATED;
        Status::Ok
    }

    pub fn reset(&mut self) -> Status {
        if let Err(s) = self.allowed("fmi2Reset", mask::RESET) {
            return s;
        }
        self.slave = Slave::new();
        self.state = st::INSTANTIATED;
        self.logging_on = self.logging_on_at_instantiation;
        self.categories.iter_mut().for_each(|c| *c = true);
        self.last_step_status = Status::Ok;
        Status::Ok
    }

    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Status {
        const F: &str = "fmi2GetReal";
        if let Err(s) = self.allowed(F, mask::GET) {
            return s;
        }
        let phase = self.phase();
        let r = self.slave.get_real(phase, vrs, out);
        self.finish(F, r)
    }

    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Status {
        const F: &str = "fmi2GetInteger";
        if let Err(s) = self.allowed(F, mask::GET) {
            return s;
        }
        let phase = self.phase();
        let r = self.slave.get_integer(phase, vrs, out);
        self.finish(F, r)
    }

    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> Status {
        const F: &str = "fmi2GetBoolean";
        if let Err(s) = self.allowed(F, mask::GET) {
            return s;
        }
        let phase = self.phase();
        let r = self.slave.get_boolean(phase, vrs, out);
        self.finish(F, r)
    }

    /// This FMU has no String variables: every value reference is unknown.
    pub fn get_string(&mut self, vrs: &[u32]) -> Status {
        const F: &str = "fmi2GetString";
        if let Err(s) = self.allowed(F, mask::GET) {
            return s;
        }
        match vrs.first() {
            None => Status::Ok,
            Some(vr) => self.fail(
                F,
                &format!("unknown String value reference {vr} (this FMU has no String variables)"),
            ),
        }
    }

    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Status {
        const F: &str = "fmi2SetReal";
        if let Err(s) = self.allowed(F, mask::SET) {
            return s;
        }
        let phase = self.phase();
        let r = self.slave.set_real(phase, vrs, values);
        self.finish(F, r)
    }

    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Status {
        const F: &str = "fmi2SetInteger";
        if let Err(s) = self.allowed(F, mask::SET) {
            return s;
        }
        let phase = self.phase();
        let r = self.slave.set_integer(phase, vrs, values);
        self.finish(F, r)
    }

    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Status {
        const F: &str = "fmi2SetBoolean";
        if let Err(s) = self.allowed(F, mask::SET) {
            return s;
        }
        let phase = self.phase();
        let r = self.slave.set_boolean(phase, vrs, values);
        self.finish(F, r)
    }

    pub fn set_string(&mut self, vrs: &[u32]) -> Status {
        const F: &str = "fmi2SetString";
        if let Err(s) = self.allowed(F, mask::SET) {
            return s;
        }
        match vrs.first() {
            None => Status::Ok,
            Some(vr) => self.fail(
                F,
                &format!("unknown String value reference {vr} (this FMU has no String variables)"),
            ),
        }
    }

    pub fn do_step(&mut self, t_c: f64, h: f64) -> Status {
        const F: &str = "fmi2DoStep";
        if let Err(s) = self.allowed(F, mask::DO_STEP) {
            return s;
        }
        let status = match self.slave.do_step(t_c, h) {
            StepResult::Ok(events) => {
                if self.category_enabled("logEvents") {
                    for e in &events {
                        let what = match (e.impact(), e.direction) {
                            (Some(side), _) => format!("impact ({side:?})"),
                            (None, Direction::Rising) => "rising crossing".to_string(),
                            (None, Direction::Falling) => "falling crossing".to_string(),
                        };
                        let msg = format!("tau = {:.9}: {} of {}", e.tau, what, e.surface.label());
                        self.log(Status::Ok, "logEvents", &msg);
                    }
                }
                if self.category_enabled("logSolver")
                    && let Some((method, stats)) = self.slave.solver_stats()
                {
                    self.log(
                        Status::Ok,
                        "logSolver",
                        &format!("t = {}: {} {stats:?}", self.slave.time(), method.name()),
                    );
                }
                Status::Ok
            }
            StepResult::Discard(m) => {
                self.log(Status::Discard, "logStatusDiscard", &format!("{F}: {m}"));
                self.state = st::STEP_FAILED;
                Status::Discard
            }
            StepResult::Error(m) => self.fail(F, &m),
        };
        self.last_step_status = status;
        status
    }

    pub fn get_status(&mut self, func: &str, kind: StatusKind) -> Result<StatusValue, Status> {
        self.allowed(func, mask::GET_STATUS)?;
        Ok(match kind {
            StatusKind::DoStepStatus => StatusValue::Status(self.last_step_status),
            StatusKind::PendingStatus => {
                return Err(self.fail(func, "fmi2PendingStatus: there is no asynchronous step pending"));
            }
            StatusKind::LastSuccessfulTime => StatusValue::Real(self.slave.last_successful_time()),
            StatusKind::Terminated => StatusValue::Boolean(self.slave.terminated()),
        })
    }

    pub fn get_fmu_state(&mut self) -> Result<Box<Snapshot>, Status> {
        self.allowed("fmi2GetFMUstate", mask::FMU_STATE)?;
        Ok(Box::new(Snapshot {
            fmi_state: self.state,
            slave: self.slave.clone(),
        }))
    }

    pub fn set_fmu_state(&mut self, s: &Snapshot) -> Status {
        if let Err(e) = self.allowed("fmi2SetFMUstate", mask::FMU_STATE) {
            // Restoring is the standard's way out of Error; `allowed` admits it there.
            return e;
        }
        self.slave = s.slave.clone();
        self.state = s.fmi_state;
        Status::Ok
    }

    pub fn check_fmu_state_call(&mut self, func: &str) -> Result<(), Status> {
        self.allowed(func, mask::FMU_STATE)
    }

    pub fn serialize(s: &Snapshot) -> Vec<u8> {
        serialize(s)
    }

    pub fn deserialize(&mut self, bytes: &[u8]) -> Result<Box<Snapshot>, Status> {
        const F: &str = "fmi2DeSerializeFMUstate";
        self.allowed(F, mask::FMU_STATE)?;
        // A state is only meaningful if it is a live state (not Error or Fatal).
        let valid = |s: u16| st::is_state(s) && s & (st::ERROR | st::FATAL | st::STEP_IN_PROGRESS) == 0;
        deserialize(bytes, valid).map(Box::new).map_err(|m| self.fail(F, &m))
    }
}

/// The value of an fmi2Get*Status query.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StatusValue {
    Status(Status),
    Real(f64),
    Boolean(bool),
}
