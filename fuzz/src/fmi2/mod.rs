//! One random call sequence on one FMI 2.0 instance, Co-Simulation or Model Exchange, through
//! the real `extern "C"` entry points.
//!
//! The bytes of the input make every choice (which function, which arguments: valid ones,
//! NULLs, huge counts, NaN/Inf/denormal/huge values, unknown value references, wrong times
//! and steps, stale and foreign pointers, mutated serialized states). After each call the
//! driver checks:
//! - the status is one of the enum, and never fmi2Fatal (no fault is injected here, so a
//!   fatal status means a panic reached a boundary);
//! - the FMI state, read back from a serialized state's header, is what the state table
//!   (tests/data/fmi2_cs_state_table.toml) says, and valid arguments give the table's status;
//! - a refused call (fmi2Error) and every pure call (getters, state saving) change nothing:
//!   the serialized state is byte-identical before and after, but for its FMI-state field
//!   and checksum;
//! - no real comes back non-finite with fmi2OK;
//! - every fmi2Error on a live instance with a logger logs a message, and the logger's
//!   arguments pass the checks of `logger.rs`;
//! - the call's CPU time stays within the budget.

// FFI: this module calls the C entry points of the FMU binary (each block with its
// SAFETY line; clippy::undocumented_unsafe_blocks is denied workspace-wide).
#![allow(unsafe_code)]

use crate::input::{Edge, HUGE_N, Input, MAX_OMEGA, SPECIAL_REALS, edge_values, unusable_max_step};
use crate::logger::{self, Log};
use crate::report::{
    Config, DISCARD, ERROR, FATAL, MAX_HELD, OK, Outcome, Report, STATUS_NAMES, WARNING, thread_cpu_time,
};
use crate::snapshot::{changed, header_state};
use crate::table::{After, State, Table};
use fmi::saved_state::checksum;
use std::ffi::{CStr, CString, c_char, c_int, c_uint, c_void};
use std::time::Duration;
use wormgear::dof::DOF;
use wormgear::fmu::variables::{self, Causality, Kind, Variability, Variable};
use wormgear::me_point::{INDICATORS, STATES};
use wormgear_fmu::*;

mod calls;

/// The 34 functions of the FMI 2.0 Co-Simulation API, without the `fmi2` prefix.
pub const FUNCTIONS: [&str; 34] = [
    "GetTypesPlatform",
    "GetVersion",
    "Instantiate",
    "FreeInstance",
    "SetDebugLogging",
    "SetupExperiment",
    "EnterInitializationMode",
    "ExitInitializationMode",
    "Terminate",
    "Reset",
    "GetReal",
    "GetInteger",
    "GetBoolean",
    "GetString",
    "SetReal",
    "SetInteger",
    "SetBoolean",
    "SetString",
    "GetFMUstate",
    "SetFMUstate",
    "FreeFMUstate",
    "SerializedFMUstateSize",
    "SerializeFMUstate",
    "DeSerializeFMUstate",
    "GetDirectionalDerivative",
    "SetRealInputDerivatives",
    "GetRealOutputDerivatives",
    "DoStep",
    "CancelStep",
    "GetStatus",
    "GetRealStatus",
    "GetIntegerStatus",
    "GetBooleanStatus",
    "GetStringStatus",
];

/// The 10 functions Model Exchange adds; a Model Exchange sequence calls these too.
pub const ME_FUNCTIONS: [&str; 10] = [
    "EnterEventMode",
    "NewDiscreteStates",
    "EnterContinuousTimeMode",
    "CompletedIntegratorStep",
    "SetTime",
    "SetContinuousStates",
    "GetDerivatives",
    "GetEventIndicators",
    "GetContinuousStates",
    "GetNominalsOfContinuousStates",
];

/// The functions a sequence calls: Co-Simulation's 34, or those and Model Exchange's 10
/// (the indices of the first 34 are the same in both).
pub fn functions(model_exchange: bool) -> Vec<&'static str> {
    let extra: &[&str] = if model_exchange { &ME_FUNCTIONS } else { &[] };
    FUNCTIONS.iter().chain(extra).copied().collect()
}

/// Calls that change nothing when they succeed (the serialized state stays the same).
const PURE: [&str; 23] = [
    "GetDerivatives",
    "GetEventIndicators",
    "GetContinuousStates",
    "GetNominalsOfContinuousStates",
    "CompletedIntegratorStep",
    "GetTypesPlatform",
    "GetVersion",
    "SetDebugLogging",
    "GetReal",
    "GetInteger",
    "GetBoolean",
    "GetString",
    "GetFMUstate",
    "FreeFMUstate",
    "SerializedFMUstateSize",
    "SerializeFMUstate",
    "DeSerializeFMUstate",
    "GetStatus",
    "GetRealStatus",
    "GetIntegerStatus",
    "GetBooleanStatus",
    "GetStringStatus",
    "CancelStep",
];

/// An FMU state the sequence holds.
#[derive(Clone, Copy, Debug)]
struct Held {
    ptr: fmi2FMUstate,
    saved_in: State,
    /// The instance time and start time it was saved at, when the driver knows them.
    time: Option<f64>,
    start_time: Option<f64>,
    /// Saved by fmi2GetFMUstate or deserialized from an unmodified blob.
    clean: bool,
}

thread_local! {
    /// Components freed by earlier sequences: calls on them must be refused.
    static STALE_COMPONENTS: std::cell::RefCell<Vec<usize>> = const { std::cell::RefCell::new(Vec::new()) };
}

pub struct Sequence<'a> {
    input: Input<'a>,
    config: &'a Config,
    table: &'a Table,
    /// [`functions`] of this sequence's interface.
    functions: Vec<&'static str>,
    model_exchange: bool,
    c: fmi2Component,
    /// Must outlive the instance (FMI 2.0: the FMU keeps the pointer).
    _callbacks: Box<fmi2CallbackFunctions>,
    has_logger: bool,
    /// fmi2Instantiate's loggingOn.
    logging_on: bool,
    /// The call being made is on the happy path: its arguments are drawn valid.
    sane: bool,
    /// What the happy path sets first (again after each fmi2Reset: `drawn`).
    edge: Edge,
    drawn: Edge,
    state: State,
    /// The instance time, when the driver knows it.
    time: Option<f64>,
    /// The start time, when the driver knows it.
    start_time: Option<f64>,
    held: Vec<Held>,
    freed_states: Vec<usize>,
    blobs: Vec<Vec<u8>>,
    probe: fmi2FMUstate,
    reals: Vec<&'static Variable>,
    integers: Vec<&'static Variable>,
    booleans: Vec<&'static Variable>,
    report: Report,
}

/// An instance fmi2Instantiate made, and how: what a new sequence starts from.
struct Instantiated {
    c: fmi2Component,
    /// Must outlive the instance (FMI 2.0: the FMU keeps the pointer).
    callbacks: Box<fmi2CallbackFunctions>,
    has_logger: bool,
    logging_on: bool,
}

/// Runs one sequence from `data` on a Co-Simulation instance, or on a Model Exchange one
/// (`model_exchange`, with its table).
pub fn run(data: &[u8], config: &Config, table: &Table, model_exchange: bool) -> Report {
    let mut input = Input::new(data);
    let mut report = Report {
        statuses: vec![[0; 5]; functions(model_exchange).len()],
        ..Report::default()
    };
    let Some(mut seq) = Sequence::instantiate(&mut input, config, table, model_exchange, &mut report) else {
        return report;
    };
    seq.report = report;
    while seq.report.failure.is_none() && !seq.input.exhausted() && (seq.report.calls as usize) < config.max_calls {
        if !seq.step() {
            break;
        }
    }
    seq.free();
    seq.report
}

/// The logger of a new sequence: its environment, every category as loggingOn says.
fn install_logger(env: usize, null_name: bool, logging_on: bool) {
    let categories = logger::categories();
    logger::install(Log {
        env,
        // With a NULL instanceName the FMU names itself "" in its messages.
        instance_name: if null_name { String::new() } else { "fuzzed".into() },
        enabled: vec![logging_on; categories.len()],
        categories,
        ..Log::default()
    });
}

impl<'a> Sequence<'a> {
    /// fmi2Instantiate with these arguments, counted, traced and timed.
    fn call_instantiate(
        (name, fmu_type, guid, functions): (*const c_char, c_int, *const c_char, *const fmi2CallbackFunctions),
        logging_on: bool,
        what: &str,
        config: &Config,
        report: &mut Report,
    ) -> fmi2Component {
        let t0 = thread_cpu_time();
        // SAFETY: valid or NULL strings and a callback struct that outlives the instance
        // (the caller moves it into the sequence, dropped after fmi2FreeInstance).
        let c = unsafe {
            fmi2Instantiate(
                name,
                fmu_type,
                guid,
                c"".as_ptr(),
                functions,
                0,
                c_int::from(logging_on),
            )
        };
        report.calls += 1;
        report.statuses[2][if c.is_null() { ERROR } else { OK } as usize] += 1;
        let what = format!("{what} -> {c:p}");
        report.trace.push(what.clone());
        if config.trace {
            eprintln!("  {what}");
        }
        let dt = thread_cpu_time() - t0;
        if dt > config.call_budget {
            report.failure = Some(format!("{what}: took {dt:?} of CPU"));
        }
        c
    }

    fn instantiate(
        input: &mut Input<'a>,
        config: &'a Config,
        table: &'a Table,
        model_exchange: bool,
        report: &mut Report,
    ) -> Option<Sequence<'a>> {
        let variant = input.below(24);
        let logging_on = input.percent(50);
        let env = Box::into_raw(Box::new(0u8)) as usize;
        let name = c"fuzzed";
        let guid = CString::new(wormgear::fmu::xml::guid()).expect("GUID has no NUL");
        let callbacks = Box::new(fmi2CallbackFunctions {
            logger: if variant == 4 { None } else { Some(logger::fuzz_logger) },
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: env as *mut c_void,
        });
        install_logger(env, variant == 0, logging_on);
        // fmi2ModelExchange is 0, fmi2CoSimulation 1.
        let kind = c_int::from(!model_exchange);
        let (name_ptr, fmu_type, guid_ptr, functions): (*const c_char, c_int, *const c_char, *const _) = match variant {
            0 => (std::ptr::null(), kind, guid.as_ptr(), &*callbacks),
            1 => (name.as_ptr(), kind, c"{not-this-fmu}".as_ptr(), &*callbacks),
            // An fmuType that is neither Model Exchange (0) nor Co-Simulation (1).
            2 => (name.as_ptr(), 7, guid.as_ptr(), &*callbacks),
            3 => (name.as_ptr(), kind, guid.as_ptr(), std::ptr::null()),
            _ => (name.as_ptr(), kind, guid.as_ptr(), &*callbacks),
        };
        let what = format!("Instantiate(variant {variant}, loggingOn {logging_on})");
        let c = Self::call_instantiate(
            (name_ptr, fmu_type, guid_ptr, functions),
            logging_on,
            &what,
            config,
            report,
        );
        let should_fail = variant < 4;
        if c.is_null() != should_fail {
            report.failure = Some(format!(
                "{what} -> {c:p}: expected {}",
                if should_fail { "NULL" } else { "an instance" }
            ));
        }
        if let Some(v) = logger::with(|l| std::mem::take(&mut l.violations)).filter(|v| !v.is_empty()) {
            report.failure = Some(format!("{what} -> {c:p}: {}", v.join("; ")));
        }
        if c.is_null() {
            // SAFETY: `env` came from Box::into_raw above and nothing else holds it.
            drop(unsafe { Box::from_raw(env as *mut u8) });
            return None;
        }
        let edge = Edge::draw(input);
        let instance = Instantiated {
            c,
            callbacks,
            has_logger: variant != 4,
            logging_on,
        };
        Some(Sequence::new(
            input.rest(),
            (config, table),
            model_exchange,
            instance,
            edge,
        ))
    }

    /// A sequence on the instance just made, from `input` on.
    fn new(
        input: Input<'a>,
        (config, table): (&'a Config, &'a Table),
        model_exchange: bool,
        made: Instantiated,
        edge: Edge,
    ) -> Sequence<'a> {
        let of = |k: &[Kind]| {
            variables::variables()
                .iter()
                .filter(|v| k.contains(&v.kind))
                .collect::<Vec<_>>()
        };
        Sequence {
            edge,
            drawn: edge,
            input,
            config,
            table,
            functions: functions(model_exchange),
            model_exchange,
            c: made.c,
            _callbacks: made.callbacks,
            has_logger: made.has_logger,
            logging_on: made.logging_on,
            sane: false,
            state: State::Instantiated,
            time: Some(0.0),
            start_time: Some(0.0),
            held: Vec::new(),
            freed_states: Vec::new(),
            blobs: Vec::new(),
            probe: std::ptr::null_mut(),
            reals: of(&[Kind::Real]),
            integers: of(&[Kind::Integer, Kind::Enumeration]),
            booleans: of(&[Kind::Boolean]),
            report: Report::default(),
        }
    }

    fn fail(&mut self, msg: String) {
        if self.report.failure.is_none() {
            self.report.failure = Some(msg);
        }
    }

    /// The serialized current state (None in Fatal), through the probe FMU state.
    fn snapshot(&mut self) -> Option<Vec<u8>> {
        if self.state == State::Fatal {
            return None;
        }
        self.report.probe_calls += 3;
        // SAFETY: the probe slot is NULL or a state this instance made and still holds.
        let s = unsafe { fmi2GetFMUstate(self.c, &mut self.probe) };
        if s != OK {
            self.fail(format!("probe: fmi2GetFMUstate returned {s} in {:?}", self.state));
            return None;
        }
        let mut size = 0usize;
        // SAFETY: a held state and a writable size_t.
        let s = unsafe { fmi2SerializedFMUstateSize(self.c, self.probe, &mut size) };
        if s != OK || size == 0 || size > 1 << 24 {
            self.fail(format!("probe: fmi2SerializedFMUstateSize returned {s}, size {size}"));
            return None;
        }
        let mut buf = vec![0u8; size];
        // SAFETY: `buf` has `size` writable bytes.
        let s = unsafe { fmi2SerializeFMUstate(self.c, self.probe, buf.as_mut_ptr().cast(), size) };
        if s != OK {
            self.fail(format!("probe: fmi2SerializeFMUstate returned {s}"));
            return None;
        }
        Some(buf)
    }

    /// One random call and its checks; false ends the sequence.
    fn step(&mut self) -> bool {
        // Mostly calls the table allows in the current state (illegal ones end in Error,
        // where little else can be reached); Instantiate only starts a sequence and
        // FreeInstance ends one, rarely.
        let legal_only = self.input.percent(80);
        self.sane = self.input.percent(45);
        let index = if self.sane {
            let name = self.happy_path();
            self.functions
                .iter()
                .position(|f| *f == name)
                .expect("a function of the API")
        } else {
            self.random_function(legal_only)
        };
        self.step_with(index)
    }

    /// The next call of a well-behaved importer in the current state, so that sequences
    /// reach and stay in the running states rather than spend themselves in Error.
    fn happy_path(&mut self) -> &'static str {
        let r = self.input.below(100);
        let restorable = self.held.iter().any(|h| h.clean && h.saved_in != State::Error);
        match self.state {
            // Model Exchange: an integrator's calls between events, and the event iteration.
            State::ContinuousTimeMode if r < 20 => "SetTime",
            State::ContinuousTimeMode if r < 36 => "SetContinuousStates",
            State::ContinuousTimeMode if r < 56 => "GetDerivatives",
            State::ContinuousTimeMode if r < 66 => "GetEventIndicators",
            State::ContinuousTimeMode if r < 72 => "GetContinuousStates",
            State::ContinuousTimeMode if r < 75 => "GetNominalsOfContinuousStates",
            State::ContinuousTimeMode if r < 83 => "CompletedIntegratorStep",
            State::ContinuousTimeMode if r < 90 => "EnterEventMode",
            State::ContinuousTimeMode if r < 93 => "SetReal",
            State::ContinuousTimeMode if r < 96 => "GetFMUstate",
            State::ContinuousTimeMode if r < 98 => "SetFMUstate",
            State::EventMode if r < 40 => "NewDiscreteStates",
            State::EventMode if r < 75 => "EnterContinuousTimeMode",
            State::EventMode if r < 82 => "GetReal",
            State::EventMode if r < 88 => "SetReal",
            State::EventMode if r < 93 => "GetFMUstate",
            State::EventMode if r < 97 => "SetFMUstate",
            State::EventMode | State::ContinuousTimeMode => "Terminate",
            State::StepFailed | State::Error if r < 50 && restorable => "SetFMUstate",
            State::Instantiated | State::InitializationMode if self.edge.pending("", "").is_some() => {
                self.edge.pending("SetInteger", "SetReal").expect("pending")
            }
            State::Instantiated if r < 40 => "SetupExperiment",
            State::Instantiated if r < 55 => "SetReal",
            State::Instantiated => "EnterInitializationMode",
            State::InitializationMode if r < 25 => "SetReal",
            State::InitializationMode if r < 35 => "GetReal",
            State::InitializationMode => "ExitInitializationMode",
            State::StepComplete if r < 70 => "DoStep",
            State::StepComplete if r < 78 => "GetReal",
            State::StepComplete if r < 84 => "SetReal",
            State::StepComplete if r < 90 => "GetFMUstate",
            State::StepComplete if r < 96 => "SetFMUstate",
            State::StepComplete => "Terminate",
            State::StepFailed if r < 65 => "GetRealStatus",
            State::StepFailed if r < 80 => "Terminate",
            State::Terminated if r < 20 => "SerializeFMUstate",
            _ => "Reset",
        }
    }

    fn random_function(&mut self, legal_only: bool) -> usize {
        loop {
            let i = self.input.below(self.functions.len());
            let name = self.functions[i];
            let legal = i < 4 || self.table.row(name).states.contains(&self.state);
            if i != 2 && (i != 3 || self.input.percent(5)) && (legal || !legal_only) {
                break i;
            }
        }
    }

    fn step_with(&mut self, index: usize) -> bool {
        let name = self.functions[index];
        if name == "FreeInstance" {
            return false;
        }
        let before = self.snapshot();
        let errors_before = logger::with(|l| l.by_status[3]).unwrap_or(0);
        let state_before = self.state;
        let t0 = thread_cpu_time();
        let out = self.call(name);
        let dt = thread_cpu_time() - t0;
        let line = self.record_call(index, &out, state_before, dt);
        let status = out.status.unwrap_or(OK);
        let last_message = logger::with(|l| l.last.clone()).unwrap_or_default();
        if out.on_instance {
            self.expect_transition(name, &out, &line, &last_message);
            if self.time.is_none() {
                self.sync_time();
            }
            if status == ERROR && self.has_logger {
                let errors = logger::with(|l| l.by_status[3]).unwrap_or(0);
                if errors == errors_before {
                    self.fail(format!("{line}: fmi2Error without a logged message"));
                }
            }
        } else if self.state != state_before {
            self.fail(format!("{line}: a call on another component changed this instance"));
        }
        let must_not_change = status == ERROR || !out.on_instance || PURE.contains(&name);
        self.compare_snapshots(before.as_deref(), must_not_change, &line, &last_message);
        if name == "DoStep" && status == OK {
            self.check_outputs(&line);
        }
        true
    }

    /// Counts the call, traces it, and fails it where it broke a rule of every call: its CPU
    /// budget, its own problem, the logger's rules, a status that is no fmi2Status or Fatal.
    /// Returns its trace line.
    fn record_call(&mut self, index: usize, out: &Outcome, state_before: State, dt: Duration) -> String {
        self.report.calls += 1;
        let status = out.status.unwrap_or(OK);
        if (0..5).contains(&status) {
            self.report.statuses[index][status as usize] += 1;
        }
        let line = format!(
            "{} [{:?}] -> {}",
            out.what,
            state_before,
            out.status.map_or("void".to_string(), |s| STATUS_NAMES
                .get(s as usize)
                .unwrap_or(&"?")
                .to_string())
        );
        if self.config.trace {
            eprintln!("  {line}");
        }
        if self.report.trace.len() >= 400 {
            self.report.trace.remove(0);
        }
        self.report.trace.push(line.clone());
        if dt > self.report.slowest {
            self.report.slowest = dt;
            self.report.slowest_call = line.clone();
        }
        let budget = self.config.call_budget + self.config.per_period_budget.mul_f64(out.periods);
        if dt > budget {
            self.fail(format!(
                "{line}: took {dt:?} of CPU, over the budget of {budget:?} ({:.3e} periods)",
                out.periods
            ));
        }
        if let Some(p) = out.problem.clone() {
            self.fail(format!("{line}: {p}"));
        }
        if let Some(v) = logger::with(|l| std::mem::take(&mut l.violations)).filter(|v| !v.is_empty()) {
            self.fail(format!("{line}: {}", v.join("; ")));
        }
        let last_message = logger::with(|l| l.last.clone()).unwrap_or_default();
        if let Some(s) = out.status {
            if !(0..=4).contains(&s) {
                self.fail(format!("{line}: status {s} is not an fmi2Status"));
            } else if s == FATAL {
                self.fail(format!("{line}: fmi2Fatal ({last_message})"));
            }
        }
        line
    }

    /// The instance after the call against before it: in the state the table says, and
    /// byte-identical where the call must not change it.
    fn compare_snapshots(&mut self, before: Option<&[u8]>, must_not_change: bool, line: &str, last_message: &str) {
        let after = self.snapshot();
        let (Some(a), Some(b)) = (after.as_deref(), before) else {
            return;
        };
        if let Some(observed) = header_state(a)
            && observed != self.state
        {
            self.fail(format!(
                "{line}: the instance is in {observed:?}, the table says {:?} ({last_message})",
                self.state
            ));
        }
        if must_not_change && let Some(diff) = changed(b, a) {
            self.fail(format!(
                "{line}: the call changed the instance's state ({diff}; {last_message})"
            ));
        }
    }

    /// The state after the call, from the table; a failure where the status contradicts it.
    fn expect_transition(&mut self, name: &str, out: &Outcome, line: &str, last: &str) {
        let row = self.table.row(name).clone();
        let status = out.status.unwrap_or(OK);
        if self.state == State::Fatal {
            if status != ERROR {
                self.fail(format!("{line}: a call in Fatal must return fmi2Error"));
            }
            return;
        }
        if !row.states.contains(&self.state) {
            if status != ERROR {
                self.fail(format!(
                    "{line}: not allowed in {:?} by the table, but not refused",
                    self.state
                ));
            } else if !last.contains("illegal call sequence") && self.has_logger {
                self.fail(format!("{line}: refused, but the message does not say why: {last}"));
            }
            self.state = State::Error;
            return;
        }
        let status_getter = name.starts_with("Get") && name.ends_with("Status");
        let expected = if status_getter && !out.valid() {
            None
        } else if status_getter {
            Some(if row.provided_kinds.contains(&out.kind) {
                row.status
            } else {
                DISCARD
            })
        } else if out.valid() {
            Some(row.status)
        } else {
            None
        };
        let acceptable = |s: i32| match expected {
            Some(e) => s == e || (name == "DoStep" && s == DISCARD) || (name == "SetFMUstate" && s == WARNING),
            None => true,
        };
        if !acceptable(status) {
            self.fail(format!(
                "{line}: valid arguments in {:?}, expected {} ({last})",
                self.state,
                STATUS_NAMES[expected.unwrap_or(0) as usize]
            ));
        }
        match status {
            OK | WARNING => {
                if row.status == ERROR {
                    self.fail(format!("{line}: an unsupported function succeeded"));
                }
                if status == WARNING && name != "SetFMUstate" {
                    self.fail(format!(
                        "{line}: fmi2Warning from a call that has nothing to warn about"
                    ));
                }
                self.state = match row.after {
                    After::Unchanged => self.state,
                    After::To(s) => s,
                    After::Saved => out.restored.unwrap_or(self.state),
                };
            }
            DISCARD => {
                if name == "DoStep" {
                    self.state = State::StepFailed;
                    self.time = None;
                } else if !status_getter {
                    self.fail(format!("{line}: fmi2Discard from a function that cannot discard"));
                }
            }
            ERROR => self.state = State::Error,
            _ => {}
        }
    }

    /// Every real variable after a step: fmi2OK and finite.
    fn check_outputs(&mut self, line: &str) {
        let vrs: Vec<c_uint> = self.reals.iter().map(|v| v.value_reference).collect();
        let mut values = vec![0.0; vrs.len()];
        self.report.probe_calls += 1;
        // SAFETY: arrays of vrs.len() elements.
        let s = unsafe { fmi2GetReal(self.c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) };
        if s != OK {
            self.fail(format!("{line}: fmi2GetReal of every real after the step returned {s}"));
        } else if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            self.fail(format!("{line}: {} = {} after the step", self.reals[i].name, values[i]));
        } else if let Some(i) = self.reals.iter().position(|v| v.name == "omega")
            && values[i].abs() > MAX_OMEGA
        {
            self.fail(format!(
                "{line}: fmi2OK with omega = {:e}, beyond the {MAX_OMEGA:e} the model resolves (the step must end in fmi2Discard)",
                values[i]
            ));
        }
    }

    /// Ends the sequence: sometimes frees the held states first, sometimes leaves them to
    /// fmi2FreeInstance (which must free them: valgrind checks).
    fn free(&mut self) {
        if self.input.percent(50) {
            for h in std::mem::take(&mut self.held) {
                let mut p = h.ptr;
                self.report.probe_calls += 1;
                // SAFETY: a state this instance holds.
                unsafe { fmi2FreeFMUstate(self.c, &mut p) };
            }
        }
        self.report.calls += 1;
        self.report.statuses[3][OK as usize] += 1;
        // SAFETY: the live instance of this sequence, freed once.
        unsafe { fmi2FreeInstance(self.c) };
        let env = logger::with(|l| l.env).unwrap_or(0);
        if let Some(v) = logger::with(|l| std::mem::take(&mut l.violations)).filter(|v| !v.is_empty()) {
            self.fail(format!("FreeInstance: {}", v.join("; ")));
        }
        if env != 0 {
            // SAFETY: the environment token came from Box::into_raw in `instantiate`, and the
            // instance that could pass it on is gone.
            drop(unsafe { Box::from_raw(env as *mut u8) });
        }
        STALE_COMPONENTS.with(|s| {
            let mut s = s.borrow_mut();
            s.push(self.c as usize);
            if s.len() > 16 {
                s.remove(0);
            }
        });
    }
}
