//! One random FMI 3.0 call sequence on one Co-Simulation or Model Exchange instance, through the real
//! `extern "C"` entry points of `fmi3Functions.h` (all 75), checked after every call:
//! - the status is one of the enum and never fmi3Fatal (no fault is injected here);
//! - the FMI state, read back from a serialized state's header, is what the FMI 3.0 state
//!   table (tests/data/fmi3_cs_state_table.toml) says: the table's status and state for valid
//!   arguments where the function is allowed, fmi3Error and the Error state for an illegal
//!   call or bad arguments (NULL arrays with counts, huge counts, `nValues` other than
//!   `nValueReferences`, unknown or wrongly typed value references, NaN/Inf, wrong times and
//!   steps, stale and foreign instance and state pointers, mutated serialized states);
//! - a refused call and every pure call (getters, state saving) leave the model's serialized
//!   bytes as they were;
//! - no Float64 comes back non-finite with fmi3OK;
//! - every fmi3Error on the instance is logged, and the logger's arguments pass `logger.rs`.
//!
//! Where an outcome depends on the model's own judgement (a random value for a parameter),
//! either the table's outcome or a logged refusal is accepted, and the state must match
//! whichever came.

// FFI: this module calls the C entry points of the FMU binary (each block with its
// SAFETY line; clippy::undocumented_unsafe_blocks is denied workspace-wide).
#![allow(unsafe_code)]

use crate::input::{Edge, HUGE_N, Input, MAX_OMEGA, SPECIAL_REALS, unusable_max_step};
use crate::logger::{self, Log};
use crate::report::{Config, DISCARD, ERROR, Expect, FATAL, MAX_HELD, OK, Outcome, Report, WARNING, thread_cpu_time};
use crate::snapshot::{changed, header_state};
use crate::table::{After, State, Table};
use std::ffi::{CString, c_char, c_void};
use wormgear::fmu::variables::{self, Causality, Kind, Variability, Variable};
use wormgear::me_point::{INDICATORS, STATES};
use wormgear_fmu::*;

mod calls;

/// The functions of FMI 3.0 (fmi3Functions.h), without the `fmi3` prefix: the five that take
/// no instance in a state, then the table's.
pub const FUNCTIONS3: [&str; 5] = [
    "GetVersion",
    "InstantiateCoSimulation",
    "InstantiateModelExchange",
    "InstantiateScheduledExecution",
    "FreeInstance",
];

/// Calls that change nothing of the model when they succeed.
fn is_pure(name: &str) -> bool {
    name.starts_with("Get")
        || matches!(
            name,
            "SetDebugLogging" | "FreeFMUState" | "SerializedFMUStateSize" | "SerializeFMUState" | "DeserializeFMUState"
        )
}

/// An FMU state the sequence holds.
struct Held {
    ptr: fmi3FMUState,
    saved_in: State,
    time: Option<f64>,
}

pub struct Sequence3<'a> {
    input: Input<'a>,
    table: &'a Table,
    config: &'a Config,
    inst: fmi3Instance,
    state: State,
    time: Option<f64>,
    held: Vec<Held>,
    blobs: Vec<Vec<u8>>,
    stale: Vec<usize>,
    names: Vec<&'static str>,
    /// fmi3SetFMUState's table outcome "saved": the state the restored state was saved in.
    restored: Option<(State, Option<f64>)>,
    /// loggingOn at instantiation, which fmi3Reset restores.
    logging_on: bool,
    /// The instance is a Model Exchange one (`--interface me`).
    model_exchange: bool,
    /// What the sequence sets first (again after each fmi3Reset: `drawn`), as FMI 2.0's.
    edge: Edge,
    drawn: Edge,
    report: Report,
}

/// Runs one FMI 3.0 sequence from `data` on a Co-Simulation instance (`table`: FMI 3.0
/// Co-Simulation's), or on a Model Exchange one (`model_exchange`, with its table).
pub fn run3(data: &[u8], config: &Config, table: &Table, model_exchange: bool) -> Report {
    static NAMES: std::sync::OnceLock<Vec<String>> = std::sync::OnceLock::new();
    let names: Vec<&'static str> = NAMES
        .get_or_init(|| {
            let mut n: Vec<String> = table.functions().map(str::to_owned).collect();
            n.sort_unstable();
            n
        })
        .iter()
        .map(String::as_str)
        .collect();
    let mut seq = Sequence3 {
        input: Input::new(data),
        table,
        config,
        inst: std::ptr::null_mut(),
        state: State::Instantiated,
        time: None,
        held: Vec::new(),
        blobs: Vec::new(),
        stale: Vec::new(),
        names,
        restored: None,
        logging_on: false,
        model_exchange,
        edge: Edge::default(),
        drawn: Edge::default(),
        report: Report {
            statuses: vec![[0; 5]; FUNCTIONS3.len() + table.functions().count()],
            ..Report::default()
        },
    };
    seq.instantiate();
    seq.drawn = Edge::draw(&mut seq.input);
    seq.edge = seq.drawn;
    while seq.report.failure.is_none() && !seq.input.exhausted() && (seq.report.calls as usize) < config.max_calls {
        seq.step();
    }
    seq.free();
    seq.report
}

/// The names of every function, in the order of [`Report::statuses`] for FMI 3.0.
pub fn function_names3(table: &Table) -> Vec<String> {
    let mut names: Vec<String> = table.functions().map(str::to_owned).collect();
    names.sort_unstable();
    FUNCTIONS3.iter().map(ToString::to_string).chain(names).collect()
}

fn token() -> CString {
    CString::new(wormgear::fmu::xml::guid()).expect("no NUL")
}

impl Sequence3<'_> {
    fn fail(&mut self, msg: String) {
        if self.report.failure.is_none() {
            self.report.failure = Some(msg);
        }
    }

    fn instantiate(&mut self) {
        let logging_on = self.input.percent(50);
        self.logging_on = logging_on;
        let env = 0x5eed_0003usize;
        logger::install(Log {
            env,
            instance_name: String::new(),
            enabled: vec![logging_on; logger::categories().len()],
            categories: logger::categories(),
            ..Log::default()
        });
        let name = c"fuzzed3";
        let token = token();
        let log: fmi3LogMessageCallback = Some(logger::fuzz_log3);
        // Refused first, sometimes: event mode, a wrong token, a NULL name.
        if self.input.percent(10) && !self.refused_instantiation(env, log, logging_on) {
            return;
        }
        if self.model_exchange {
            // SAFETY: valid strings, a callback of the FMI type.
            self.inst = unsafe {
                fmi3InstantiateModelExchange(
                    name.as_ptr(),
                    token.as_ptr(),
                    std::ptr::null(),
                    false,
                    logging_on,
                    env as *mut c_void,
                    log,
                )
            };
            if self.inst.is_null() {
                self.fail("fmi3InstantiateModelExchange returned NULL for valid arguments".into());
            }
            return;
        }
        // SAFETY: as above.
        self.inst = unsafe {
            fmi3InstantiateCoSimulation(
                name.as_ptr(),
                token.as_ptr(),
                std::ptr::null(),
                false,
                logging_on,
                false,
                self.input.percent(50),
                std::ptr::null(),
                0,
                env as *mut c_void,
                log,
                None,
            )
        };
        if self.inst.is_null() {
            self.fail("fmi3InstantiateCoSimulation returned NULL for valid arguments".into());
        }
    }

    /// An instantiation the FMU must refuse (event mode, a wrong token, a NULL name): false
    /// if it did not (the sequence then fails).
    fn refused_instantiation(&mut self, env: usize, log: fmi3LogMessageCallback, logging_on: bool) -> bool {
        let (name, token) = (c"fuzzed3", token());
        let bad_token = c"{not-the-token}";
        let (n, t, ev) = match self.input.below(3) {
            0 => (name.as_ptr(), token.as_ptr(), true),
            1 => (name.as_ptr(), bad_token.as_ptr(), false),
            _ => (std::ptr::null(), token.as_ptr(), false),
        };
        // SAFETY: valid strings or NULL, a callback of the FMI type.
        let p = unsafe {
            fmi3InstantiateCoSimulation(
                n,
                t,
                std::ptr::null(),
                false,
                logging_on,
                ev,
                false,
                std::ptr::null(),
                0,
                env as *mut c_void,
                log,
                None,
            )
        };
        if !p.is_null() {
            self.fail("fmi3InstantiateCoSimulation accepted eventModeUsed, a wrong token or a NULL name".into());
            // SAFETY: the instance just made.
            unsafe { fmi3FreeInstance(p) };
            return false;
        }
        true
    }

    fn free(&mut self) {
        for h in std::mem::take(&mut self.held) {
            let mut p = h.ptr;
            // SAFETY: a state of this instance.
            unsafe { fmi3FreeFMUState(self.inst, &mut p) };
        }
        if !self.inst.is_null() {
            // SAFETY: the live instance; no other call runs on it.
            unsafe { fmi3FreeInstance(self.inst) };
            self.stale.push(self.inst as usize);
            self.inst = std::ptr::null_mut();
        }
        logger::with(|l| {
            if let Some(v) = l.violations.first() {
                self.report.failure.get_or_insert_with(|| v.clone());
            }
        });
    }

    /// The instance's serialized state (None in Fatal, or if saving fails).
    fn snapshot(&mut self) -> Option<Vec<u8>> {
        let mut s: fmi3FMUState = std::ptr::null_mut();
        self.report.probe_calls += 4;
        // SAFETY: the live instance and valid out-pointers throughout.
        unsafe {
            if fmi3GetFMUState(self.inst, &mut s) != OK {
                return None;
            }
            let mut n = 0usize;
            let mut out = None;
            if fmi3SerializedFMUStateSize(self.inst, s, &mut n) == OK {
                let mut buf = vec![0u8; n];
                if fmi3SerializeFMUState(self.inst, s, buf.as_mut_ptr(), n) == OK {
                    out = Some(buf);
                }
            }
            fmi3FreeFMUState(self.inst, &mut s);
            out
        }
    }

    fn step(&mut self) {
        if self.inst.is_null() {
            self.report.calls = self.config.max_calls as u64;
            return;
        }
        let name = self.next_function();
        let before = self.snapshot();
        let errors_before = logger::with(|l| l.by_status[3]).unwrap_or(0);
        let (target, on_instance) = self.target();
        let started = thread_cpu_time();
        let Outcome {
            status, expect, what, ..
        } = self.call(name, target);
        let dt = thread_cpu_time() - started;
        self.report.calls += 1;
        let shown = status.map_or("-".to_string(), |s| s.to_string());
        let line = format!("fmi3{name}({what}) = {shown} in {}", state_name(self.state));
        if self.config.trace {
            println!("  {line}");
        }
        self.report.trace.push(line.clone());
        if dt > self.report.slowest {
            self.report.slowest = dt;
            self.report.slowest_call = line.clone();
        }
        if dt > self.config.call_budget {
            self.fail(format!("{line}: {:.3} s CPU, over the budget", dt.as_secs_f64()));
        }
        // The instance-free functions count as OK (void, or checked by the driver).
        // Report::statuses is in function_names3's order: FUNCTIONS3, then the sorted table.
        let row = FUNCTIONS3
            .iter()
            .position(|n| *n == name)
            .or_else(|| self.names.iter().position(|n| *n == name).map(|k| FUNCTIONS3.len() + k));
        if let Some(k) = row
            && (0..5).contains(&status.unwrap_or(OK))
        {
            self.report.statuses[k][status.unwrap_or(OK) as usize] += 1;
        }
        let Some(status) = status else { return };
        if !(0..=4).contains(&status) || status == FATAL {
            return self.fail(format!("{line}: status {status}"));
        }
        if !on_instance {
            // A NULL, stale or foreign instance: refused, the instance untouched.
            if status != ERROR {
                self.fail(format!("{line}: a call on an unknown instance was not refused"));
            }
            return self.compare(before.as_deref(), true, &line);
        }
        self.judge(name, status, expect, &line, before.as_deref(), errors_before);
    }

    /// The function of the next call: mostly one the state allows (a well-behaved importer's
    /// next call), sometimes any.
    fn next_function(&mut self) -> &'static str {
        // In Error, mostly recover, so that sequences go deep.
        let name: &'static str = if let Some(setter) = self
            .edge
            .pending("SetInt64", "SetFloat64")
            .filter(|_| matches!(self.state, State::Instantiated | State::InitializationMode))
        {
            setter
        } else if self.state == State::Error && self.input.percent(40) {
            "Reset"
        } else if self.state == State::Instantiated && self.input.percent(30) {
            "EnterInitializationMode"
        } else if self.state == State::InitializationMode && self.input.percent(40) {
            "ExitInitializationMode"
        } else if self.state == State::StepComplete && self.input.percent(35) {
            "DoStep"
        } else if self.state == State::EventMode && self.input.percent(30) {
            if self.input.percent(50) {
                "UpdateDiscreteStates"
            } else {
                "EnterContinuousTimeMode"
            }
        } else if self.state == State::ContinuousTimeMode && self.input.percent(40) {
            self.input.pick(&[
                "SetTime",
                "SetContinuousStates",
                "GetContinuousStateDerivatives",
                "CompletedIntegratorStep",
                "EnterEventMode",
            ])
        } else if self.input.percent(3) {
            FUNCTIONS3[self.input.below(4)]
        } else {
            self.names[self.input.below(self.names.len())]
        };
        // The state functions need a held state, or room for one.
        match name {
            "SerializedFMUStateSize" | "SerializeFMUState" if self.held.is_empty() => "GetFMUState",
            "GetFMUState" | "DeserializeFMUState" if self.held.len() >= MAX_HELD => "FreeFMUState",
            n => n,
        }
    }

    fn judge(
        &mut self,
        name: &str,
        status: i32,
        expect: Expect,
        line: &str,
        before: Option<&[u8]>,
        errors_before: u64,
    ) {
        let row = self.table.row(name).clone();
        let allowed = row.states.contains(&self.state);
        let refused = status == ERROR;
        let ok = match (allowed, expect) {
            (false, _) | (true, Expect::Refused) => status == ERROR,
            // fmi3SetFMUState warns when the state holds other fixed parameters and restores
            // them (as the FMI 2.0 driver accepts; seed 7, sequence 5797 found it missing here).
            (true, Expect::Table) => {
                status == row.status
                    || (name == "DoStep" && status == DISCARD)
                    || (name == "SetFMUState" && status == WARNING)
            }
            (true, Expect::Either) => status == row.status || status == ERROR,
            (true, Expect::Any) => true,
        };
        if !ok {
            return self.fail(format!(
                "{line}: expected {} (allowed: {allowed}, {expect:?})",
                row.status
            ));
        }
        let new_state = if status == ERROR {
            State::Error
        } else if status == DISCARD {
            State::StepFailed
        } else {
            match row.after {
                After::Unchanged => self.state,
                After::To(s) => s,
                After::Saved => match self.restored.take() {
                    Some((saved_in, time)) => {
                        self.time = time;
                        saved_in
                    }
                    None => return self.fail(format!("{line}: restored a state the driver does not hold")),
                },
            }
        };
        self.state = new_state;
        if status == ERROR && logger::with(|l| l.by_status[3]).unwrap_or(0) == errors_before {
            self.fail(format!("{line}: fmi3Error without a logged message"));
        }
        let observed = self.snapshot().as_deref().and_then(header_state);
        if observed != Some(self.state) {
            return self.fail(format!("{line}: now in {observed:?}, expected {:?}", self.state));
        }
        if refused || (status == OK && is_pure(name)) {
            self.compare(before, true, line);
        }
    }

    fn compare(&mut self, before: Option<&[u8]>, must_not_change: bool, line: &str) {
        let after = self.snapshot();
        if must_not_change
            && let (Some(b), Some(a)) = (before, after.as_deref())
            && let Some(diff) = changed(b, a)
        {
            self.fail(format!("{line}: the call changed the model ({diff})"));
        }
    }

    /// The instance to call: mostly the live one; sometimes NULL, a freed one or garbage.
    fn target(&mut self) -> (fmi3Instance, bool) {
        match self.input.below(40) {
            0 => (std::ptr::null_mut(), false),
            1 if !self.stale.is_empty() => (self.stale[self.input.below(self.stale.len())] as fmi3Instance, false),
            2 => (&self.report as *const Report as fmi3Instance, false),
            _ => (self.inst, true),
        }
    }
}

fn state_name(s: State) -> &'static str {
    match s {
        State::StepComplete => "StepMode",
        State::StepFailed => "StepDiscarded",
        State::Instantiated => "Instantiated",
        State::InitializationMode => "InitializationMode",
        State::Terminated => "Terminated",
        State::Error => "Error",
        State::Fatal => "Fatal",
        State::EventMode => "EventMode",
        State::ContinuousTimeMode => "ContinuousTimeMode",
    }
}
