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

use crate::driver::{
    Config, Edge, HUGE_N, Input, MAX_HELD, MAX_OMEGA, Report, SPECIAL_REALS, header_state, model_bytes, thread_cpu_time,
};
use crate::logger::{self, Log};
use crate::table::{After, State, Table};
use std::ffi::{CString, c_char, c_void};
use wormgear::exchange::{INDICATORS, STATES};
use wormgear::fmu::variables::{self, Causality, Kind, Variability, Variable};
use wormgear_fmu::*;

const OK: i32 = 0;
const WARNING: i32 = 1;
const DISCARD: i32 = 2;
const ERROR: i32 = 3;
const FATAL: i32 = 4;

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

/// What the driver expects of a call.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Expect {
    /// Valid arguments: the table's outcome.
    Table,
    /// Bad arguments: fmi3Error and the Error state.
    Refused,
    /// The model judges (a random parameter value): the table's outcome or a refusal.
    Either,
}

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
    FUNCTIONS3.iter().map(|s| s.to_string()).chain(names).collect()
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
        if self.input.percent(10) {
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
                return;
            }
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
        let name = match name {
            "SerializedFMUStateSize" | "SerializeFMUState" if self.held.is_empty() => "GetFMUState",
            "GetFMUState" | "DeserializeFMUState" if self.held.len() >= MAX_HELD => "FreeFMUState",
            n => n,
        };
        let before = self.snapshot();
        let errors_before = logger::with(|l| l.by_status[3]).unwrap_or(0);
        let (target, on_instance) = self.target();
        let started = thread_cpu_time();
        let (status, expect, what) = self.call(name, target);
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
            && model_bytes(b) != model_bytes(a)
        {
            self.fail(format!("{line}: the call changed the model"));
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

    /// Value references of `kind` (valid), or unknown, or of another type.
    fn vrs(&mut self, kind: Kind, settable: bool) -> (Vec<u32>, bool) {
        let pool: Vec<&'static Variable> = variables::variables()
            .iter()
            .filter(|v| v.kind == kind && (!settable || self.settable(v)))
            .collect();
        let n = self.input.below(4);
        let mut valid = true;
        let mut out = Vec::new();
        for _ in 0..n {
            match self.input.below(12) {
                0 => {
                    out.push(9999);
                    valid = false;
                }
                1 => {
                    let other = if kind == Kind::Real {
                        Kind::Enumeration
                    } else {
                        Kind::Real
                    };
                    let v = variables::variables()
                        .iter()
                        .find(|v| v.kind == other)
                        .expect("a variable");
                    out.push(v.value_reference);
                    valid = false;
                }
                _ if !pool.is_empty() => out.push(pool[self.input.below(pool.len())].value_reference),
                _ => {
                    out.push(9999);
                    valid = false;
                }
            }
        }
        (out, valid)
    }

    fn settable(&self, v: &Variable) -> bool {
        match self.state {
            State::Instantiated | State::InitializationMode => v.causality != Causality::Output,
            State::StepComplete | State::EventMode | State::ContinuousTimeMode => {
                v.causality == Causality::Input || v.variability == Variability::Tunable
            }
            _ => false,
        }
    }

    /// (nValueReferences, nValues, NULL arrays, valid) for a list of `n`: mostly right;
    /// sometimes `nValues` off, NULL arrays with counts, or huge counts where the call must
    /// be refused before any array is read (NULL arrays, mismatched counts, an illegal call).
    fn counts(&mut self, name: &str, n: usize) -> (usize, usize, bool, bool) {
        let illegal = !self.table.row(name).states.contains(&self.state);
        match self.input.below(24) {
            0 => (n + 1, n, false, false),
            1 => (HUGE_N, n, false, false),
            2 => (HUGE_N, HUGE_N, true, false),
            3 if n > 0 => (n, n, true, false),
            4 if illegal => (HUGE_N, HUGE_N, false, false),
            _ => (n, n, false, true),
        }
    }

    fn call(&mut self, name: &'static str, c: fmi3Instance) -> (Option<i32>, Expect, String) {
        match name {
            "GetVersion" => {
                // SAFETY: no arguments.
                let v = unsafe { std::ffi::CStr::from_ptr(fmi3GetVersion()) };
                if v.to_bytes() != b"3.0" {
                    self.fail(format!("fmi3GetVersion is {v:?}"));
                }
                (None, Expect::Table, String::new())
            }
            "InstantiateCoSimulation" | "InstantiateModelExchange" | "InstantiateScheduledExecution" => {
                self.instance_free(name)
            }
            "EnterInitializationMode" => self.enter_initialization(c),
            "DoStep" => self.do_step(c),
            "GetFloat64" => self.get_float64(c),
            "SetFloat64" => self.set_float64(c),
            "GetInt64" | "GetInt32" | "GetBoolean" => self.get_typed(c, name),
            "SetInt64" => self.set_int64(c),
            "GetFMUState" | "SetFMUState" | "FreeFMUState" => self.fmu_state(c, name),
            "SerializedFMUStateSize" | "SerializeFMUState" | "DeserializeFMUState" => self.serialized(c, name),
            "SetDebugLogging" => self.debug_logging(c),
            "SetTime"
            | "SetContinuousStates"
            | "GetContinuousStateDerivatives"
            | "GetEventIndicators"
            | "GetContinuousStates"
            | "GetNominalsOfContinuousStates"
                if self.model_exchange =>
            {
                self.continuous(c, name)
            }
            "Reset" => {
                let s = fmi3Reset(c);
                if s == OK && c == self.inst {
                    self.time = None;
                    self.edge = self.drawn;
                    let on = self.logging_on;
                    logger::with(|l| l.enabled.iter_mut().for_each(|e| *e = on));
                }
                (Some(s), Expect::Table, String::new())
            }
            _ => self.plain(c, name),
        }
    }

    /// Instantiation with random arguments: NULL unless they are valid (then freed again).
    fn instance_free(&mut self, name: &str) -> (Option<i32>, Expect, String) {
        let token = token();
        let t = if self.input.percent(50) {
            token.as_ptr()
        } else {
            c"x".as_ptr()
        };
        let n: *const c_char = if self.input.percent(80) {
            c"other".as_ptr()
        } else {
            std::ptr::null()
        };
        // SAFETY: valid or NULL strings, no callbacks.
        let p = unsafe {
            match name {
                "InstantiateCoSimulation" => fmi3InstantiateCoSimulation(
                    n,
                    t,
                    std::ptr::null(),
                    false,
                    false,
                    self.input.percent(50),
                    false,
                    std::ptr::null(),
                    0,
                    std::ptr::null_mut(),
                    None,
                    None,
                ),
                "InstantiateModelExchange" => {
                    fmi3InstantiateModelExchange(n, t, std::ptr::null(), false, false, std::ptr::null_mut(), None)
                }
                _ => fmi3InstantiateScheduledExecution(
                    n,
                    t,
                    std::ptr::null(),
                    false,
                    false,
                    std::ptr::null_mut(),
                    None,
                    None,
                    None,
                    None,
                ),
            }
        };
        if !p.is_null() {
            // SAFETY: the instance just made.
            unsafe { fmi3FreeInstance(p) };
        }
        (
            None,
            Expect::Table,
            format!("-> {}", if p.is_null() { "NULL" } else { "an instance" }),
        )
    }

    fn enter_initialization(&mut self, c: fmi3Instance) -> (Option<i32>, Expect, String) {
        let start = if self.input.percent(90) {
            self.input.unit() * 10.0
        } else {
            self.input.pick(&SPECIAL_REALS)
        };
        let stop_defined = self.input.percent(50);
        let stop = if self.input.percent(80) {
            start + 1.0
        } else {
            start - 1.0
        };
        let tol_defined = self.input.percent(50);
        let valid = start.is_finite() && (!stop_defined || stop >= start);
        let s = fmi3EnterInitializationMode(c, tol_defined, 1e-6, start, stop_defined, stop);
        if s == OK {
            self.time = Some(start);
        }
        let expect = if valid { Expect::Table } else { Expect::Refused };
        (Some(s), expect, format!("start {start}, stop {stop_defined}:{stop}"))
    }

    fn do_step(&mut self, c: fmi3Instance) -> (Option<i32>, Expect, String) {
        let now = self.time.unwrap_or(0.0);
        let (t, mut valid) = if self.input.percent(90) {
            (now, self.time.is_some())
        } else {
            (now + 1.0, false)
        };
        let h = match self.input.below(20) {
            0 => self.input.pick(&SPECIAL_REALS),
            1 => -1e-4,
            _ => self.input.log_uniform(1e-7, 1e-3),
        };
        // A step that leaves the time where it is (t + h == t) is no step.
        valid &= h.is_finite() && h > 0.0 && h < 1e-2 && t + h > t;
        let (mut event, mut terminate, mut early, mut last) = (true, true, true, -1.0);
        let null_out = self.input.percent(3);
        let last_ptr: *mut f64 = if null_out { std::ptr::null_mut() } else { &mut last };
        valid &= !null_out;
        // SAFETY: any instance pointer; valid or NULL out-pointers.
        let s = unsafe { fmi3DoStep(c, t, h, false, &mut event, &mut terminate, &mut early, last_ptr) };
        if s == OK || s == DISCARD {
            if event || early || terminate != (s == DISCARD) {
                self.fail(format!("fmi3DoStep: eventHandlingNeeded {event}, earlyReturn {early}, terminateSimulation {terminate} with status {s}"));
            }
            self.time = Some(if s == OK { t + h } else { last });
            if s == OK && last != t + h {
                self.fail(format!("fmi3DoStep: lastSuccessfulTime {last}, expected {}", t + h));
            }
            if s == OK
                && c == self.inst
                && let Some(omega) = self.probe_omega()
                && omega.abs() > MAX_OMEGA
            {
                self.fail(format!(
                    "fmi3DoStep: fmi3OK with omega = {omega:e}, beyond the {MAX_OMEGA:e} the model resolves (the step must end in fmi3Discard)"
                ));
            }
        }
        // With the time unknown (a deserialized state restored), the FMU judges the point.
        let expect = if !valid && self.time.is_none() && h.is_finite() && h > 0.0 && !null_out {
            Expect::Either
        } else if valid {
            Expect::Table
        } else {
            Expect::Refused
        };
        (Some(s), expect, format!("{t}, {h}"))
    }

    fn get_float64(&mut self, c: fmi3Instance) -> (Option<i32>, Expect, String) {
        let (mut vrs, mut valid) = self.vrs(Kind::Real, false);
        if self.input.percent(10) {
            vrs.push(variables::VR_TIME);
        }
        let (nvr, nv, null, right) = self.counts("GetFloat64", vrs.len());
        valid &= right;
        let mut out = vec![0.0f64; vrs.len() + 1];
        let (vp, op) = if null {
            (std::ptr::null(), std::ptr::null_mut())
        } else {
            (vrs.as_ptr(), out.as_mut_ptr())
        };
        // SAFETY: arrays of at least min(nvr, nv) elements where the counts agree and the
        // call is legal; otherwise counts the FMU must refuse before it reads.
        let s = unsafe { fmi3GetFloat64(c, vp, nvr, op, nv) };
        if s == OK && out[..vrs.len()].iter().any(|v| !v.is_finite()) {
            self.fail(format!(
                "fmi3GetFloat64 returned a non-finite value with fmi3OK: {out:?}"
            ));
        }
        let expect = if valid { Expect::Table } else { Expect::Refused };
        (Some(s), expect, format!("{vrs:?}, n {nvr}/{nv}, null {null}"))
    }

    fn set_float64(&mut self, c: fmi3Instance) -> (Option<i32>, Expect, String) {
        if let Some((vr, value)) = self.edge.real.take() {
            // SAFETY: one value reference and one value.
            let s = unsafe { fmi3SetFloat64(c, &vr, 1, &value, 1) };
            if s == OK && crate::driver::unusable_max_step(vr, value) {
                self.fail(format!(
                    "fmi3SetFloat64: a largest step of {value:e} s, which no solver can use, was accepted"
                ));
            }
            return (Some(s), Expect::Either, format!("edge: [{vr}] = [{value:e}]"));
        }
        let (vrs, valid) = self.vrs(Kind::Real, true);
        let mut special = false;
        let values: Vec<f64> = vrs
            .iter()
            .map(|vr| {
                let start = variables::by_value_reference(*vr).and_then(|v| v.start).unwrap_or(1.0);
                match self.input.below(10) {
                    0 => {
                        special = true;
                        self.input.pick(&SPECIAL_REALS)
                    }
                    1 => start * (0.5 + self.input.unit()),
                    _ => start,
                }
            })
            .collect();
        let (nvr, nv, null, right) = self.counts("SetFloat64", vrs.len());
        let (vp, xp) = if null {
            (std::ptr::null(), std::ptr::null())
        } else {
            (vrs.as_ptr(), values.as_ptr())
        };
        // SAFETY: as in get_float64.
        let s = unsafe { fmi3SetFloat64(c, vp, nvr, xp, nv) };
        let nan = values.iter().any(|v| !v.is_finite());
        let _ = special;
        // Even start values are the model's to judge (the shaft-angle mode refuses a changed
        // speed, and earlier changes make a start value a change).
        let expect = if !valid || !right || nan {
            Expect::Refused
        } else {
            Expect::Either
        };
        (
            Some(s),
            expect,
            format!("{vrs:?} = {values:?}, n {nvr}/{nv}, null {null}"),
        )
    }

    fn get_typed(&mut self, c: fmi3Instance, name: &str) -> (Option<i32>, Expect, String) {
        let kind = match name {
            "GetInt64" => Kind::Enumeration,
            "GetInt32" => Kind::Integer,
            _ => Kind::Boolean,
        };
        let (vrs, valid) = self.vrs(kind, false);
        let n = vrs.len();
        // SAFETY: arrays of their counts (8 bytes per value is enough for every type).
        let s = unsafe {
            let mut out = vec![0i64; n + 1];
            match name {
                "GetInt64" => fmi3GetInt64(c, vrs.as_ptr(), n, out.as_mut_ptr(), n),
                "GetInt32" => fmi3GetInt32(c, vrs.as_ptr(), n, out.as_mut_ptr().cast(), n),
                _ => fmi3GetBoolean(c, vrs.as_ptr(), n, out.as_mut_ptr().cast(), n),
            }
        };
        (
            Some(s),
            if valid { Expect::Table } else { Expect::Refused },
            format!("{vrs:?}"),
        )
    }

    fn set_int64(&mut self, c: fmi3Instance) -> (Option<i32>, Expect, String) {
        if let Some((vr, value)) = self.edge.integer.take() {
            let value = i64::from(value);
            // SAFETY: one value reference and one value.
            let s = unsafe { fmi3SetInt64(c, &vr, 1, &value, 1) };
            return (Some(s), Expect::Either, format!("edge: [{vr}] = [{value}]"));
        }
        let (vrs, valid) = self.vrs(Kind::Enumeration, true);
        let values: Vec<i64> = vrs.iter().map(|_| self.input.pick(&[1, 1, 2, 0, 3, 1 << 40])).collect();
        // SAFETY: arrays of their counts.
        let s = unsafe { fmi3SetInt64(c, vrs.as_ptr(), vrs.len(), values.as_ptr(), vrs.len()) };
        let expect = if !valid || values.iter().any(|v| !(1..=2).contains(v)) {
            Expect::Refused
        } else {
            Expect::Either
        };
        (Some(s), expect, format!("{vrs:?} = {values:?}"))
    }

    fn fmu_state(&mut self, c: fmi3Instance, name: &str) -> (Option<i32>, Expect, String) {
        let pick = if self.held.is_empty() {
            None
        } else {
            Some(self.input.below(self.held.len()))
        };
        match name {
            "GetFMUState" => {
                let mut slot: fmi3FMUState = match pick {
                    Some(k) if self.input.percent(30) => self.held[k].ptr,
                    _ => std::ptr::null_mut(),
                };
                let fresh = slot.is_null();
                // SAFETY: a valid out-pointer holding NULL or a held state.
                let s = unsafe { fmi3GetFMUState(c, &mut slot) };
                if s == OK {
                    let h = Held {
                        ptr: slot,
                        saved_in: self.state,
                        time: self.time,
                    };
                    match pick.filter(|_| !fresh) {
                        Some(k) => self.held[k] = h,
                        None => self.held.push(h),
                    }
                }
                (Some(s), Expect::Table, format!("reuse {}", !fresh))
            }
            "SetFMUState" => {
                // A state saved in Error cannot be restored (the table's choice, cited there).
                let (ptr, valid) = match pick {
                    Some(k) if self.input.percent(85) => (self.held[k].ptr, self.held[k].saved_in != State::Error),
                    _ => (&self.blobs as *const _ as fmi3FMUState, false),
                };
                // SAFETY: any pointer (checked by the registry).
                let s = unsafe { fmi3SetFMUState(c, ptr) };
                self.restored = self.held.iter().find(|h| h.ptr == ptr).map(|h| (h.saved_in, h.time));
                (
                    Some(s),
                    if valid { Expect::Table } else { Expect::Refused },
                    String::new(),
                )
            }
            _ => {
                let (mut slot, k, valid) = match pick {
                    Some(k) if self.input.percent(80) => (self.held[k].ptr, Some(k), true),
                    _ if self.input.percent(50) => (std::ptr::null_mut(), None, true),
                    _ => (&self.stale as *const _ as fmi3FMUState, None, false),
                };
                // SAFETY: a valid out-pointer.
                let s = unsafe { fmi3FreeFMUState(c, &mut slot) };
                if s == OK
                    && let Some(k) = k
                {
                    self.held.remove(k);
                }
                (
                    Some(s),
                    if valid { Expect::Table } else { Expect::Refused },
                    String::new(),
                )
            }
        }
    }

    fn serialized(&mut self, c: fmi3Instance, name: &str) -> (Option<i32>, Expect, String) {
        if name == "DeserializeFMUState" {
            let mut blob = if self.blobs.is_empty() {
                vec![0u8; 40]
            } else {
                self.blobs[self.input.below(self.blobs.len())].clone()
            };
            let mutated = self.input.percent(30) && !blob.is_empty();
            if mutated {
                let at = self.input.below(blob.len());
                blob[at] ^= 1 << self.input.below(8);
            }
            let valid = !mutated && !self.blobs.is_empty() && header_state(&blob) != Some(State::Error);
            let mut slot: fmi3FMUState = std::ptr::null_mut();
            // SAFETY: `blob.len()` readable bytes, a valid out-pointer.
            let s = unsafe { fmi3DeserializeFMUState(c, blob.as_ptr(), blob.len(), &mut slot) };
            if s == OK {
                let saved_in = header_state(&blob).unwrap_or(State::Error);
                self.held.push(Held {
                    ptr: slot,
                    saved_in,
                    time: None,
                });
            }
            return (
                Some(s),
                if valid { Expect::Table } else { Expect::Refused },
                format!("mutated {mutated}"),
            );
        }
        let ptr = self.held[self.input.below(self.held.len())].ptr;
        let mut size = 0usize;
        if name == "SerializedFMUStateSize" {
            // SAFETY: a held state, a valid out-pointer.
            return (
                Some(unsafe { fmi3SerializedFMUStateSize(c, ptr, &mut size) }),
                Expect::Table,
                String::new(),
            );
        }
        // SAFETY: as above (a probe: the size is needed to serialize).
        unsafe { fmi3SerializedFMUStateSize(self.inst, ptr, &mut size) };
        let wrong = self.input.percent(10);
        let mut buf = vec![0u8; size + 1];
        // SAFETY: `size + 1` writable bytes.
        let s = unsafe { fmi3SerializeFMUState(c, ptr, buf.as_mut_ptr(), size + usize::from(wrong)) };
        if s == OK && self.blobs.len() < 4 {
            buf.truncate(size);
            self.blobs.push(buf);
        }
        (
            Some(s),
            if wrong { Expect::Refused } else { Expect::Table },
            format!("size off {wrong}"),
        )
    }

    fn debug_logging(&mut self, c: fmi3Instance) -> (Option<i32>, Expect, String) {
        let cats = logger::categories();
        let on = self.input.percent(50);
        let mut names: Vec<CString> = Vec::new();
        let mut valid = true;
        for _ in 0..self.input.below(3) {
            if self.input.percent(10) {
                names.push(CString::new("noSuchCategory").expect("no NUL"));
                valid = false;
            } else {
                names.push(CString::new(cats[self.input.below(cats.len())].clone()).expect("no NUL"));
            }
        }
        let ptrs: Vec<*const c_char> = names.iter().map(|n| n.as_ptr()).collect();
        // SAFETY: `ptrs.len()` valid strings.
        let s = unsafe { fmi3SetDebugLogging(c, on, ptrs.len(), ptrs.as_ptr()) };
        if s == OK && c == self.inst {
            logger::with(|l| {
                let chosen: Vec<&str> = names.iter().map(|n| n.to_str().unwrap_or("")).collect();
                for (k, cat) in l.categories.clone().iter().enumerate() {
                    if chosen.is_empty() || chosen.contains(&cat.as_str()) {
                        l.enabled[k] = on;
                    } else if on {
                        l.enabled[k] = false;
                    }
                }
            });
        }
        (
            Some(s),
            if valid { Expect::Table } else { Expect::Refused },
            format!("{on} {names:?}"),
        )
    }

    /// Model Exchange's continuous part with the model's lengths (sometimes a wrong one, a
    /// NULL array or a non-finite value: refused).
    fn continuous(&mut self, c: fmi3Instance, name: &str) -> (Option<i32>, Expect, String) {
        let n = if name == "GetEventIndicators" {
            INDICATORS
        } else {
            STATES
        };
        let (len, right) = match self.input.below(12) {
            0 => (n - 1, false),
            1 => (n + 1, false),
            _ => (n, true),
        };
        let null = self.input.percent(4);
        let mut buf = vec![0.0f64; n + 1];
        if name == "SetContinuousStates" {
            // The states the instance has (read where that is legal, so the probe changes
            // nothing), moved a little, or made non-finite.
            if !matches!(self.state, State::Instantiated | State::Fatal) {
                // SAFETY: a read of the states into a buffer one longer.
                let _ = unsafe { fmi3GetContinuousStates(self.inst, buf.as_mut_ptr(), STATES) };
                self.report.probe_calls += 1;
            }
            let runaway = self.edge.runaway && self.input.percent(30);
            let k = if runaway {
                wormgear::dof::DOF + 6
            } else {
                self.input.below(STATES)
            };
            buf[k] = if self.input.percent(8) {
                f64::NAN
            } else if (runaway || self.input.percent(5)) && !matches!(self.state, State::Instantiated | State::Fatal) {
                // Far beyond the state's scale (FMI 2.0's driver says why).
                let mut nominals = [0.0; STATES];
                self.report.probe_calls += 1;
                // SAFETY: a pure read of the nominals into STATES values.
                let _ = unsafe { fmi3GetNominalsOfContinuousStates(self.inst, nominals.as_mut_ptr(), STATES) };
                nominals[k] * 1e6
            } else {
                buf[k] * (1.0 + 1e-3 * self.input.unit())
            };
        }
        let finite = buf[..n].iter().all(|v| v.is_finite());
        let p = if null { std::ptr::null_mut() } else { buf.as_mut_ptr() };
        let t = if self.input.percent(5) {
            f64::INFINITY
        } else {
            self.time.unwrap_or(0.0) + 1e-7 * self.input.unit()
        };
        // SAFETY: arrays of at least `len` elements (n + 1), or NULL with a length to refuse.
        let s = unsafe {
            match name {
                "SetTime" => fmi3SetTime(c, t),
                "SetContinuousStates" => fmi3SetContinuousStates(c, p, len),
                "GetContinuousStateDerivatives" => fmi3GetContinuousStateDerivatives(c, p, len),
                "GetEventIndicators" => fmi3GetEventIndicators(c, p, len),
                "GetContinuousStates" => fmi3GetContinuousStates(c, p, len),
                _ => fmi3GetNominalsOfContinuousStates(c, p, len),
            }
        };
        if s == OK && name.starts_with("Get") && buf[..n].iter().any(|v| !v.is_finite()) {
            self.fail(format!("fmi3{name} returned a non-finite value with fmi3OK"));
        }
        let valid = if name == "SetTime" {
            t.is_finite()
        } else {
            right && !null && finite
        };
        if name == "SetTime" && s == OK {
            self.time = Some(t);
        }
        (
            Some(s),
            if valid { Expect::Table } else { Expect::Refused },
            format!("n {len}, null {null}"),
        )
    }

    /// A function whose outcome the table alone decides (with empty lists, zero counts and
    /// NULL optional outputs): the life cycle, the types without variables, and everything
    /// not provided.
    fn plain(&mut self, c: fmi3Instance, name: &str) -> (Option<i32>, Expect, String) {
        let none: *const u32 = std::ptr::null();
        let mut d = [0.0f64; 2];
        let mut z = [0usize; 2];
        let mut b = [false; 6];
        let mut u = [0u64; 2];
        let mut i = [0i32; 2];
        let dp = d.as_mut_ptr();
        let zp = z.as_mut_ptr();
        let bp = b.as_mut_ptr();
        let up = u.as_mut_ptr();
        let ip = i.as_mut_ptr();
        // SAFETY: empty lists with NULL arrays, valid out-pointers of at least two elements.
        let s = unsafe {
            match name {
                "ExitInitializationMode" => fmi3ExitInitializationMode(c),
                "EnterEventMode" => fmi3EnterEventMode(c),
                "Terminate" => fmi3Terminate(c),
                "GetFloat32" => fmi3GetFloat32(c, none, 0, dp.cast(), 0),
                "GetInt8" => fmi3GetInt8(c, none, 0, dp.cast(), 0),
                "GetUInt8" => fmi3GetUInt8(c, none, 0, dp.cast(), 0),
                "GetInt16" => fmi3GetInt16(c, none, 0, dp.cast(), 0),
                "GetUInt16" => fmi3GetUInt16(c, none, 0, dp.cast(), 0),
                "GetUInt32" => fmi3GetUInt32(c, none, 0, dp.cast(), 0),
                "GetUInt64" => fmi3GetUInt64(c, none, 0, up, 0),
                "GetString" => fmi3GetString(c, none, 0, dp.cast(), 0),
                "GetBinary" => fmi3GetBinary(c, none, 0, zp, dp.cast(), 0),
                "GetClock" => fmi3GetClock(c, none, 0, bp),
                "SetFloat32" => fmi3SetFloat32(c, none, 0, dp.cast(), 0),
                "SetInt8" => fmi3SetInt8(c, none, 0, dp.cast(), 0),
                "SetUInt8" => fmi3SetUInt8(c, none, 0, dp.cast(), 0),
                "SetInt16" => fmi3SetInt16(c, none, 0, dp.cast(), 0),
                "SetUInt16" => fmi3SetUInt16(c, none, 0, dp.cast(), 0),
                "SetInt32" => fmi3SetInt32(c, none, 0, ip, 0),
                "SetUInt32" => fmi3SetUInt32(c, none, 0, dp.cast(), 0),
                "SetUInt64" => fmi3SetUInt64(c, none, 0, up, 0),
                "SetBoolean" => fmi3SetBoolean(c, none, 0, bp, 0),
                "SetString" => fmi3SetString(c, none, 0, dp.cast(), 0),
                "SetBinary" => fmi3SetBinary(c, none, 0, zp, dp.cast(), 0),
                "SetClock" => fmi3SetClock(c, none, 0, bp),
                "GetNumberOfVariableDependencies" => fmi3GetNumberOfVariableDependencies(c, 1, zp),
                "GetVariableDependencies" => fmi3GetVariableDependencies(c, 1, zp, up.cast(), zp, ip, 0),
                "GetDirectionalDerivative" => fmi3GetDirectionalDerivative(c, none, 0, none, 0, dp, 0, dp, 0),
                "GetAdjointDerivative" => fmi3GetAdjointDerivative(c, none, 0, none, 0, dp, 0, dp, 0),
                "EnterConfigurationMode" => fmi3EnterConfigurationMode(c),
                "ExitConfigurationMode" => fmi3ExitConfigurationMode(c),
                "GetIntervalDecimal" => fmi3GetIntervalDecimal(c, none, 0, dp, ip),
                "GetIntervalFraction" => fmi3GetIntervalFraction(c, none, 0, up, up, ip),
                "GetShiftDecimal" => fmi3GetShiftDecimal(c, none, 0, dp),
                "GetShiftFraction" => fmi3GetShiftFraction(c, none, 0, up, up),
                "SetIntervalDecimal" => fmi3SetIntervalDecimal(c, none, 0, dp),
                "SetIntervalFraction" => fmi3SetIntervalFraction(c, none, 0, up, up),
                "SetShiftDecimal" => fmi3SetShiftDecimal(c, none, 0, dp),
                "SetShiftFraction" => fmi3SetShiftFraction(c, none, 0, up, up),
                "EvaluateDiscreteStates" => fmi3EvaluateDiscreteStates(c),
                "UpdateDiscreteStates" => {
                    fmi3UpdateDiscreteStates(c, bp, bp.add(1), bp.add(2), bp.add(3), bp.add(4), dp)
                }
                "EnterContinuousTimeMode" => fmi3EnterContinuousTimeMode(c),
                "CompletedIntegratorStep" => fmi3CompletedIntegratorStep(c, true, bp, bp.add(1)),
                "SetTime" => fmi3SetTime(c, 0.0),
                "SetContinuousStates" => fmi3SetContinuousStates(c, dp, 0),
                "GetContinuousStateDerivatives" => fmi3GetContinuousStateDerivatives(c, dp, 0),
                "GetEventIndicators" => fmi3GetEventIndicators(c, dp, 0),
                "GetContinuousStates" => fmi3GetContinuousStates(c, dp, 0),
                "GetNominalsOfContinuousStates" => fmi3GetNominalsOfContinuousStates(c, dp, 0),
                "GetNumberOfEventIndicators" => fmi3GetNumberOfEventIndicators(c, zp),
                "GetNumberOfContinuousStates" => fmi3GetNumberOfContinuousStates(c, zp),
                "EnterStepMode" => fmi3EnterStepMode(c),
                "GetOutputDerivatives" => fmi3GetOutputDerivatives(c, none, 0, ip, dp, 0),
                "ActivateModelPartition" => fmi3ActivateModelPartition(c, 0, 0.0),
                other => panic!("no call for fmi3{other}"),
            }
        };
        if name == "CompletedIntegratorStep"
            && s == OK
            && c == self.inst
            && !b[1]
            && let Some(omega) = self.probe_omega()
            && omega.abs() > MAX_OMEGA
        {
            self.fail(format!(
                "fmi3CompletedIntegratorStep: terminateSimulation false at omega = {omega:e}, beyond the {MAX_OMEGA:e} the model resolves"
            ));
        }
        (Some(s), Expect::Table, String::new())
    }

    /// The mesh frequency output, read as a pure call (`None`: refused).
    fn probe_omega(&mut self) -> Option<f64> {
        let vr = variables::variables()
            .iter()
            .find(|v| v.name == "omega")?
            .value_reference;
        let mut v = f64::NAN;
        self.report.probe_calls += 1;
        // SAFETY: one value reference and one writable value.
        (unsafe { fmi3GetFloat64(self.inst, &vr, 1, &mut v, 1) } == OK).then_some(v)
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
