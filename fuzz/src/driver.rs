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

use crate::logger::{self, Log};
use crate::table::{After, State, Table};
use fmi::state::checksum;
use std::ffi::{CStr, CString, c_char, c_int, c_uint, c_void};
use std::time::Duration;
use wormgear::dof::DOF;
use wormgear::exchange::{INDICATORS, STATES};
use wormgear::fmu::variables::{self, Causality, Kind, Variability, Variable};
use wormgear_fmu::*;

const OK: i32 = 0;
const WARNING: i32 = 1;
const DISCARD: i32 = 2;
const ERROR: i32 = 3;
const FATAL: i32 = 4;
const STATUS_NAMES: [&str; 5] = ["OK", "Warning", "Discard", "Error", "Fatal"];

/// An n no caller could back with an array: must be refused before anything is read.
pub(crate) const HUGE_N: usize = 1 << 40;
/// At most this many FMU states held at once by a sequence.
pub(crate) const MAX_HELD: usize = 8;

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

#[derive(Clone, Debug)]
pub struct Config {
    /// Calls per sequence, at most (a sequence also ends when its bytes run out).
    pub max_calls: usize,
    /// CPU time one call may take; fmi2DoStep gets [`Config::per_period_budget`] more per
    /// period of the motion it is asked to simulate (a long interval is legal, and its work
    /// grows with it).
    pub call_budget: Duration,
    /// CPU time per forcing (or natural) period of a step's interval.
    pub per_period_budget: Duration,
    /// Print every call as it is made.
    pub trace: bool,
}

impl Default for Config {
    fn default() -> Config {
        Config {
            max_calls: 60,
            call_budget: Duration::from_secs(2),
            per_period_budget: Duration::from_micros(500),
            trace: false,
        }
    }
}

/// What one sequence did.
#[derive(Debug, Default)]
pub struct Report {
    pub calls: u64,
    /// Calls the driver made to observe the instance (state saving and serialization).
    pub probe_calls: u64,
    /// Per function of [`functions`], the number of calls per status (void functions: OK).
    pub statuses: Vec<[u64; 5]>,
    pub failure: Option<String>,
    /// The calls made, one line each (the last 400).
    pub trace: Vec<String>,
    pub slowest: Duration,
    pub slowest_call: String,
}

/// The bytes that make the choices; zeros once exhausted (the sequence then ends).
pub struct Input<'a> {
    data: &'a [u8],
    at: usize,
}

impl<'a> Input<'a> {
    pub fn new(data: &'a [u8]) -> Input<'a> {
        Input { data, at: 0 }
    }

    pub(crate) fn exhausted(&self) -> bool {
        self.at >= self.data.len()
    }

    pub(crate) fn byte(&mut self) -> u8 {
        let b = self.data.get(self.at).copied().unwrap_or(0);
        self.at += 1;
        b
    }

    pub(crate) fn u32(&mut self) -> u32 {
        u32::from_le_bytes([self.byte(), self.byte(), self.byte(), self.byte()])
    }

    pub(crate) fn below(&mut self, n: usize) -> usize {
        if n <= 1 { 0 } else { self.u32() as usize % n }
    }

    /// Uniform in [0, 1).
    pub(crate) fn unit(&mut self) -> f64 {
        f64::from(self.u32()) / 4_294_967_296.0
    }

    pub(crate) fn percent(&mut self, p: u8) -> bool {
        self.byte() % 100 < p
    }

    pub(crate) fn pick<T: Copy>(&mut self, xs: &[T]) -> T {
        xs[self.below(xs.len())]
    }

    /// Log-uniform in [lo, hi].
    pub(crate) fn log_uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let ln = wormgear::trig::ln;
        wormgear::trig::exp(ln(lo) + self.unit() * (ln(hi) - ln(lo)))
    }
}

pub(crate) const SPECIAL_REALS: [f64; 12] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    0.0,
    -0.0,
    5e-324,
    2.2e-308,
    1e308,
    -1e308,
    1e300,
    -1.0,
    1e-300,
];

/// Values that take the model to the edges of its range, by variable (issue 29): a torque
/// nothing balances (in shaft-angle mode the worm then runs away, and a step must end in
/// fmi2Discard once the speed leaves what the model resolves), and largest steps the solver
/// cannot use (refused when set, with the smallest usable value), or just can.
pub(crate) fn edge_values(name: &str) -> &'static [f64] {
    match name {
        "input_torque" | "load_torque" => &[1e6, -1e6, 1e8],
        "solver_max_step" => &[1e-12, 1e-310, 1.5e-9, 1e-6],
        _ => &[],
    }
}

/// The values a sequence sets first, on its happy path, to reach an edge of the model's range
/// (issue 29): shaft-angle mode with a torque nothing balances (the worm runs away, and the
/// step that takes it beyond the resolvable speed must end in a discard), or a largest step
/// the solver cannot use (refused where it is set). Random values reach neither often enough:
/// each needs two settings and steps after them.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Edge {
    /// An Integer (FMI 3.0: Int64 enumeration) to set: excitation_mode = 2.
    pub(crate) integer: Option<(c_uint, c_int)>,
    /// A Real to set.
    pub(crate) real: Option<(c_uint, f64)>,
    /// A runaway: in Model Exchange the importer's states carry it (the worm's rotation
    /// rate, state 14, set far beyond its scale now and then).
    pub(crate) runaway: bool,
}

impl Edge {
    /// One in eight sequences runs away, one in twenty-five sets a tiny largest step.
    pub(crate) fn draw(input: &mut Input) -> Edge {
        let vr = |name: &str| {
            variables::variables()
                .iter()
                .find(|v| v.name == name)
                .expect("a variable of the table")
                .value_reference
        };
        match input.below(100) {
            0..=11 => Edge {
                integer: Some((variables::VR_EXCITATION, 2)),
                real: Some((vr("input_torque"), input.pick(&[1e8, -1e8, 1e7]))),
                runaway: true,
            },
            12..=15 => Edge {
                integer: None,
                real: Some((vr("solver_max_step"), input.pick(edge_values("solver_max_step")))),
                runaway: false,
            },
            _ => Edge::default(),
        }
    }

    /// The setter still to call, if any.
    pub(crate) fn pending(&self, integer: &'static str, real: &'static str) -> Option<&'static str> {
        if self.integer.is_some() {
            Some(integer)
        } else if self.real.is_some() {
            Some(real)
        } else {
            None
        }
    }
}

/// A `solver_max_step` below the smallest any parameter set can use (2π / (ω_n 1e5) with
/// ω_n at most 1e8 rad/s): it must be refused when set.
pub(crate) fn unusable_max_step(vr: c_uint, value: f64) -> bool {
    let name = variables::variables()
        .iter()
        .find(|v| v.value_reference == vr)
        .map(|v| v.name.as_str());
    name == Some("solver_max_step") && value > 0.0 && value < 1e-300
}

/// The largest mesh frequency the model resolves (`fmi2SetReal` refuses a prescribed one
/// beyond it; a shaft-angle run that reaches it ends its step in fmi2Discard).
pub(crate) const MAX_OMEGA: f64 = wormgear::params::limits::MAX_OMEGA;

pub(crate) fn thread_cpu_time() -> Duration {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: clock_gettime writes one timespec to the pointer given.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    assert_eq!(rc, 0, "clock_gettime(CLOCK_THREAD_CPUTIME_ID)");
    Duration::new(ts.tv_sec as u64, ts.tv_nsec as u32)
}

/// A serialized state without its FMI-state field (bytes 10-11) and checksum (last 8).
pub(crate) fn model_bytes(raw: &[u8]) -> &[u8] {
    if raw.len() < 20 { raw } else { &raw[12..raw.len() - 8] }
}

pub(crate) fn header_state(raw: &[u8]) -> Option<State> {
    let bits = u16::from_le_bytes([*raw.get(10)?, *raw.get(11)?]);
    State::from_bit(bits)
}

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

/// The result of one call, as the driver judges it.
struct Outcome {
    /// None for the void functions and the instance-less ones.
    status: Option<i32>,
    /// The arguments were valid, so the table's status is expected.
    valid: bool,
    /// The call was made on the instance being fuzzed (not a null, stale or foreign one).
    on_instance: bool,
    what: String,
    /// For fmi2SetFMUstate: the state restored.
    restored: Option<Held>,
    /// A failure found while making the call (a non-finite output, a bad size...).
    problem: Option<String>,
    /// For the status getters: the fmi2StatusKind asked for.
    kind: i32,
    /// For fmi2DoStep: the periods of motion in the interval (forcing or natural, the faster).
    periods: f64,
}

impl Outcome {
    fn new(status: i32, valid: bool, what: String) -> Outcome {
        Outcome {
            status: Some(status),
            valid,
            on_instance: true,
            what,
            restored: None,
            problem: None,
            kind: -1,
            periods: 0.0,
        }
    }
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
        let of = |k: &[Kind]| {
            variables::variables()
                .iter()
                .filter(|v| k.contains(&v.kind))
                .collect::<Vec<_>>()
        };
        let edge = Edge::draw(input);
        Some(Sequence {
            edge,
            drawn: edge,
            input: Input {
                data: input.data,
                at: input.at,
            },
            config,
            table,
            functions: self::functions(model_exchange),
            model_exchange,
            c,
            _callbacks: callbacks,
            has_logger: variant != 4,
            logging_on,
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
        })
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
        if must_not_change && model_bytes(a) != model_bytes(b) {
            let (a, b) = (model_bytes(a), model_bytes(b));
            let at = a
                .iter()
                .zip(b)
                .position(|(x, y)| x != y)
                .unwrap_or(a.len().min(b.len()));
            self.fail(format!(
                "{line}: the call changed the instance's state (from byte {} of the payload, {} -> {} bytes; {last_message})",
                at,
                b.len(),
                a.len()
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
        let expected = if status_getter && !out.valid {
            None
        } else if status_getter {
            Some(if row.provided_kinds.contains(&out.kind) {
                row.status
            } else {
                DISCARD
            })
        } else if out.valid {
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
                    After::Saved => out.restored.map_or(self.state, |h| h.saved_in),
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

    /// A component for the call: this instance, or (rarely) NULL, a freed or a foreign one.
    fn component(&mut self, foreign: &u64) -> (fmi2Component, bool) {
        if !self.input.percent(4) {
            return (self.c, true);
        }
        let stale = STALE_COMPONENTS.with(|s| s.borrow().iter().copied().find(|&p| p != self.c as usize));
        match self.input.below(3) {
            0 => (std::ptr::null_mut(), false),
            1 if stale.is_some() => (stale.unwrap_or(0) as fmi2Component, false),
            _ => (std::ptr::from_ref(foreign) as fmi2Component, false),
        }
    }

    /// How many elements, and whether to pass NULL arrays: mostly small and valid; sometimes
    /// NULL with n > 0; a huge n with short arrays only where the call is illegal (it must be
    /// refused before any array is read) and with NULL arrays anywhere.
    fn count(&mut self, name: &str, typical: usize) -> (usize, bool) {
        let illegal = !self.table.row(name).states.contains(&self.state);
        if self.sane {
            return (1 + self.input.below(typical), false);
        }
        match self.input.below(20) {
            0 => (0, self.input.percent(50)),
            1 => (1 + self.input.below(4), true),
            2 => (HUGE_N, true),
            3 if illegal => (HUGE_N, false),
            _ => (1 + self.input.below(typical), false),
        }
    }

    fn real_vr(&mut self, pool: &[&'static Variable]) -> (c_uint, bool) {
        match if self.sane { 9 } else { self.input.below(10) } {
            0 => (self.input.u32(), false),
            1 => (self.input.pick(&self.integers).value_reference, false),
            _ if pool.is_empty() => (self.input.u32(), false),
            _ => (self.input.pick(pool).value_reference, true),
        }
    }

    fn real_value(&mut self, v: Option<&Variable>) -> f64 {
        let start = v.and_then(|v| v.start).unwrap_or(1.0);
        let scale = if start == 0.0 { 1.0 } else { start };
        let edges = v.map_or(&[][..], |v| edge_values(&v.name));
        match if self.sane {
            2 + self.input.below(5)
        } else {
            self.input.below(11)
        } {
            0 | 1 => start,
            6 | 10 if !edges.is_empty() => self.input.pick(edges),
            2..=6 => scale * (1.0 + (self.input.unit() - 0.5)),
            7 => scale * self.input.log_uniform(1e-3, 1e3),
            8 => -scale,
            _ => self.input.pick(&SPECIAL_REALS),
        }
    }

    fn call(&mut self, name: &'static str) -> Outcome {
        if name == "GetTypesPlatform" || name == "GetVersion" {
            return self.call_on(name, std::ptr::null_mut());
        }
        let foreign = 0u64;
        let (c, on_instance) = self.component(&foreign);
        let mut out = self.call_on(name, c);
        out.on_instance = on_instance;
        if !on_instance {
            out.what = format!(
                "{} on a {} component",
                out.what,
                if c.is_null() { "NULL" } else { "freed or foreign" }
            );
            if out.status.is_some_and(|s| s != ERROR) {
                out.problem = Some("a call on a component that is not a live instance was not refused".into());
            }
        }
        out
    }

    fn call_on(&mut self, name: &'static str, c: fmi2Component) -> Outcome {
        match name {
            "GetTypesPlatform" | "GetVersion" => {
                let (p, want) = if name == "GetVersion" {
                    (fmi2GetVersion(), "2.0")
                } else {
                    (fmi2GetTypesPlatform(), "default")
                };
                // SAFETY: both return static NUL-terminated strings.
                let got = unsafe { CStr::from_ptr(p) }.to_str().unwrap_or("");
                let mut o = Outcome::new(OK, true, format!("{name}() = {got:?}"));
                o.status = None;
                o.on_instance = false;
                if got != want {
                    o.problem = Some(format!("expected {want:?}"));
                }
                o
            }
            "SetDebugLogging" => self.set_debug_logging(c),
            "SetupExperiment" => self.setup_experiment(c),
            "EnterInitializationMode" | "ExitInitializationMode" | "Terminate" | "Reset" | "CancelStep" => {
                let s = match name {
                    "EnterInitializationMode" => fmi2EnterInitializationMode(c),
                    "ExitInitializationMode" => fmi2ExitInitializationMode(c),
                    "Terminate" => fmi2Terminate(c),
                    "Reset" => fmi2Reset(c),
                    _ => fmi2CancelStep(c),
                };
                if s == OK && c == self.c {
                    match name {
                        "ExitInitializationMode" => self.time = self.start_time,
                        "Reset" => {
                            self.start_time = Some(0.0);
                            self.time = Some(0.0);
                            self.edge = self.drawn;
                            // As after fmi2Instantiate: debug logging as loggingOn said.
                            let on = self.logging_on;
                            logger::with(|l| l.enabled.iter_mut().for_each(|e| *e = on));
                        }
                        _ => {}
                    }
                }
                Outcome::new(s, true, format!("{name}()"))
            }
            "GetReal" => self.get_real(c),
            "GetInteger" | "GetBoolean" => self.get_integer_or_boolean(c, name),
            "GetString" | "SetString" => self.strings(c, name),
            "SetReal" => self.set_real(c),
            "SetInteger" | "SetBoolean" => self.set_integer_or_boolean(c, name),
            "GetFMUstate" => self.get_fmu_state(c),
            "SetFMUstate" => self.set_fmu_state(c),
            "FreeFMUstate" => self.free_fmu_state(c),
            "SerializedFMUstateSize" | "SerializeFMUstate" => self.serialize(c, name),
            "DeSerializeFMUstate" => self.deserialize(c),
            "GetDirectionalDerivative" | "SetRealInputDerivatives" | "GetRealOutputDerivatives" => {
                self.derivatives(c, name)
            }
            "DoStep" => self.do_step(c),
            "EnterEventMode" | "EnterContinuousTimeMode" => {
                let s = if name == "EnterEventMode" {
                    fmi2EnterEventMode(c)
                } else {
                    fmi2EnterContinuousTimeMode(c)
                };
                Outcome::new(s, true, format!("{name}()"))
            }
            "NewDiscreteStates" | "CompletedIntegratorStep" => self.event_call(c, name),
            "SetTime"
            | "SetContinuousStates"
            | "GetDerivatives"
            | "GetEventIndicators"
            | "GetContinuousStates"
            | "GetNominalsOfContinuousStates" => self.continuous(c, name),
            _ => self.status_getter(c, name),
        }
    }

    /// fmi2NewDiscreteStates and fmi2CompletedIntegratorStep, with their out-pointers (NULL,
    /// sometimes: refused).
    fn event_call(&mut self, c: fmi2Component, name: &str) -> Outcome {
        let null = !self.sane && self.input.percent(8);
        // Not a boolean: an output left unwritten shows.
        let mut info = fmi2EventInfo {
            newDiscreteStatesNeeded: 7,
            terminateSimulation: 7,
            nominalsOfContinuousStatesChanged: 7,
            valuesOfContinuousStatesChanged: 7,
            nextEventTimeDefined: 7,
            nextEventTime: f64::NAN,
        };
        let mut flags: [fmi2Boolean; 2] = [7, 7];
        let s = if name == "NewDiscreteStates" {
            let p = if null { std::ptr::null_mut() } else { &mut info };
            // SAFETY: a writable event info, or NULL.
            unsafe { fmi2NewDiscreteStates(c, p) }
        } else {
            let p = if null { std::ptr::null_mut() } else { flags.as_mut_ptr() };
            let q = if null { std::ptr::null_mut() } else { p.wrapping_add(1) };
            let no_set_prior = c_int::from(self.input.percent(50));
            // SAFETY: two writable booleans, or NULL.
            unsafe { fmi2CompletedIntegratorStep(c, no_set_prior, p, q) }
        };
        let mut out = Outcome::new(s, !null, format!("{name}(null {null})"));
        if s == OK && !null {
            let booleans = if name == "NewDiscreteStates" {
                vec![
                    info.newDiscreteStatesNeeded,
                    info.terminateSimulation,
                    info.nominalsOfContinuousStatesChanged,
                    info.valuesOfContinuousStatesChanged,
                    info.nextEventTimeDefined,
                ]
            } else {
                flags.to_vec()
            };
            if booleans.iter().any(|&b| b != 0 && b != 1) {
                out.problem = Some(format!(
                    "fmi2OK with booleans {booleans:?} that are neither fmi2True nor fmi2False"
                ));
            } else if name == "NewDiscreteStates" && info.nextEventTimeDefined == 1 && !info.nextEventTime.is_finite() {
                out.problem = Some(format!("nextEventTime {} is not finite", info.nextEventTime));
            } else if name == "CompletedIntegratorStep" && c == self.c && flags[1] == 0 {
                // A point the model cannot resolve (a worm speed that ran away, issue 29)
                // must end the simulation.
                if let Some(omega) = self.probe_real("omega")
                    && omega.abs() > MAX_OMEGA
                {
                    out.problem = Some(format!(
                        "terminateSimulation false at omega = {omega:e}, beyond the {MAX_OMEGA:e} the model resolves"
                    ));
                }
            }
        }
        out
    }

    /// One real variable of this instance by name, read as a pure call (`None`: refused).
    fn probe_real(&mut self, name: &str) -> Option<f64> {
        let vr = self.reals.iter().find(|v| v.name == name)?.value_reference;
        let mut v = f64::NAN;
        self.report.probe_calls += 1;
        // SAFETY: one value reference and one writable value.
        (unsafe { fmi2GetReal(self.c, &vr, 1, &mut v) } == OK).then_some(v)
    }

    /// Model Exchange's continuous part with the model's lengths (sometimes a wrong one, a
    /// NULL array or a non-finite value: refused). The states are only moved a little, so
    /// that the derivatives stay finite and the table's status is expected.
    fn continuous(&mut self, c: fmi2Component, name: &str) -> Outcome {
        let n = if name == "GetEventIndicators" {
            INDICATORS
        } else {
            STATES
        };
        let (len, right) = match if self.sane { 9 } else { self.input.below(12) } {
            0 => (n - 1, false),
            1 => (n + 1, false),
            2 if !self.table.row(name).states.contains(&self.state) => (HUGE_N, false),
            _ => (n, true),
        };
        let null = !self.sane && self.input.percent(4);
        let mut buf = vec![0.0f64; n + 1];
        if name == "SetContinuousStates" {
            if self.table.row("GetContinuousStates").states.contains(&self.state) {
                self.report.probe_calls += 1;
                // SAFETY: a read of the states into a buffer one longer (a pure call).
                let _ = unsafe { fmi2GetContinuousStates(self.c, buf.as_mut_ptr(), STATES) };
            }
            let runaway = self.edge.runaway && self.input.percent(30);
            let k = if runaway { DOF + 6 } else { self.input.below(STATES) };
            buf[k] = if !self.sane && self.input.percent(8) {
                self.input.pick(&SPECIAL_REALS[..3])
            } else if (runaway || self.input.percent(5))
                && self
                    .table
                    .row("GetNominalsOfContinuousStates")
                    .states
                    .contains(&self.state)
            {
                // Far beyond the state's scale: in shaft-angle mode the worm's rotation rate
                // (state 14) makes a runaway speed, which must end the simulation.
                let mut nominals = [0.0; STATES];
                self.report.probe_calls += 1;
                // SAFETY: a pure read of the nominals into STATES values, in a state where it
                // is allowed.
                let _ = unsafe { fmi2GetNominalsOfContinuousStates(self.c, nominals.as_mut_ptr(), STATES) };
                nominals[k] * 1e6
            } else {
                buf[k] * (1.0 + 1e-3 * self.input.unit())
            };
        }
        let finite = buf[..n].iter().all(|v| v.is_finite());
        let p = if null { std::ptr::null_mut() } else { buf.as_mut_ptr() };
        let t = if !self.sane && self.input.percent(5) {
            self.input.pick(&SPECIAL_REALS[..3])
        } else {
            self.time.unwrap_or(0.0) + 1e-7 * self.input.unit()
        };
        // SAFETY: arrays of at least `len` elements (n + 1), or NULL, or a huge length on a
        // call that must be refused before it reads anything.
        let s = unsafe {
            match name {
                "SetTime" => fmi2SetTime(c, t),
                "SetContinuousStates" => fmi2SetContinuousStates(c, p, len),
                "GetDerivatives" => fmi2GetDerivatives(c, p, len),
                "GetEventIndicators" => fmi2GetEventIndicators(c, p, len),
                "GetContinuousStates" => fmi2GetContinuousStates(c, p, len),
                _ => fmi2GetNominalsOfContinuousStates(c, p, len),
            }
        };
        let valid = if name == "SetTime" {
            t.is_finite()
        } else {
            right && !null && finite
        };
        if name == "SetTime" && s == OK && c == self.c {
            self.time = Some(t);
        }
        let what = if name == "SetTime" {
            format!("{name}({t:e})")
        } else {
            format!("{name}(n {len}, null {null})")
        };
        let mut out = Outcome::new(s, valid, what);
        if s == OK && name.starts_with("Get") && buf[..n].iter().any(|v| !v.is_finite()) {
            out.problem = Some("a non-finite value with fmi2OK".into());
        }
        out
    }

    fn set_debug_logging(&mut self, c: fmi2Component) -> Outcome {
        let on = self.input.percent(60);
        let known = logger::categories();
        let mut names: Vec<CString> = Vec::new();
        let mut nulls = false;
        let mut valid = true;
        let (n, null_array) = self.count("SetDebugLogging", 3);
        let n_real = if n == HUGE_N { 1 } else { n };
        for _ in 0..n_real {
            match self.input.below(12) {
                0 => {
                    names.push(CString::new("logNothingLikeThis").expect("no NUL"));
                    valid = false;
                }
                1 => {
                    nulls = true;
                    valid = false;
                    names.push(CString::default());
                }
                _ => names.push(CString::new(known[self.input.below(known.len())].as_str()).expect("no NUL")),
            }
        }
        let mut ptrs: Vec<*const c_char> = names.iter().map(|s| s.as_ptr()).collect();
        if nulls {
            for (p, s) in ptrs.iter_mut().zip(&names) {
                if s.as_bytes().is_empty() {
                    *p = std::ptr::null();
                }
            }
        }
        let arr = if null_array { std::ptr::null() } else { ptrs.as_ptr() };
        valid &= !null_array || n == 0;
        valid &= n != HUGE_N;
        // SAFETY: `arr` is NULL or holds n pointers (NULL or strings), except for the huge n,
        // made only where the call is refused before the array is read.
        let s = unsafe { fmi2SetDebugLogging(c, c_int::from(on), n, arr) };
        if s == OK && c == self.c {
            let listed: Vec<usize> = names
                .iter()
                .filter_map(|s| s.to_str().ok())
                .filter_map(|s| known.iter().position(|k| k == s))
                .collect();
            logger::with(|l| {
                if n == 0 {
                    l.enabled.iter_mut().for_each(|e| *e = on);
                } else {
                    if on {
                        l.enabled.iter_mut().for_each(|e| *e = false);
                    }
                    for i in &listed {
                        l.enabled[*i] = on;
                    }
                }
            });
        }
        let shown: Vec<&str> = names.iter().map(|s| s.to_str().unwrap_or("?")).collect();
        Outcome::new(
            s,
            valid,
            format!(
                "SetDebugLogging({on}, n {n}{}, {shown:?})",
                if null_array { " NULL" } else { "" }
            ),
        )
    }

    fn setup_experiment(&mut self, c: fmi2Component) -> Outcome {
        let tol_defined = self.input.percent(50);
        let tol = if self.sane || self.input.percent(60) {
            self.input.log_uniform(1e-12, 1e-3)
        } else {
            self.input
                .pick(&[0.0, -1e-6, f64::NAN, f64::INFINITY, 5e-324, 1e-15, 1.0, 0.5, 1e-14])
        };
        let start = match if self.sane { 0 } else { self.input.below(10) } {
            0..=6 => 0.0,
            7 | 8 => self.input.log_uniform(1e-3, 1e4),
            _ => self.input.pick(&[f64::NAN, f64::INFINITY, -1.0, 1e17, 5e-324, -0.0]),
        };
        let stop_defined = !self.sane && self.input.percent(30);
        let stop = self.input.pick(&[start + 1.0, start - 1.0, f64::NAN, start]);
        let valid = (!tol_defined || (1e-12..=1e-3).contains(&tol))
            && (start == 0.0 || (1e-3..=1e4).contains(&start))
            && (!stop_defined || stop == start + 1.0);
        let s = fmi2SetupExperiment(c, c_int::from(tol_defined), tol, start, c_int::from(stop_defined), stop);
        if s == OK && c == self.c {
            self.start_time = Some(start);
            self.time = Some(start);
        }
        Outcome::new(
            s,
            valid,
            format!("SetupExperiment(tol {tol_defined} {tol:e}, start {start:e}, stop {stop_defined} {stop:e})"),
        )
    }

    fn get_real(&mut self, c: fmi2Component) -> Outcome {
        let (n, null) = self.count("GetReal", 8);
        let mut valid = !null && n != HUGE_N;
        let reals = self.reals.clone();
        let vrs: Vec<c_uint> = (0..n.min(64))
            .map(|_| {
                let (vr, ok) = self.real_vr(&reals);
                valid &= ok;
                vr
            })
            .collect();
        let mut values = vec![f64::NAN; vrs.len().max(1)];
        let (vp, op) = if null {
            (std::ptr::null(), std::ptr::null_mut())
        } else {
            (vrs.as_ptr(), values.as_mut_ptr())
        };
        // SAFETY: arrays of n elements, or NULL, or a huge n only where it is refused unread.
        let s = unsafe { fmi2GetReal(c, vp, n, op) };
        let mut o = Outcome::new(
            s,
            valid,
            format!("GetReal(n {n}{}, {vrs:?})", if null { " NULL" } else { "" }),
        );
        if s == OK
            && let Some(i) = values.iter().take(n.min(vrs.len())).position(|v| !v.is_finite())
        {
            o.problem = Some(format!("vr {} = {} with fmi2OK", vrs[i], values[i]));
        }
        o
    }

    fn get_integer_or_boolean(&mut self, c: fmi2Component, name: &str) -> Outcome {
        let (n, null) = self.count(name, 4);
        let pool = if name == "GetInteger" {
            self.integers.clone()
        } else {
            self.booleans.clone()
        };
        let mut valid = !null && n != HUGE_N && !pool.is_empty();
        let vrs: Vec<c_uint> = (0..n.min(64))
            .map(|_| {
                if pool.is_empty() || self.input.percent(10) {
                    valid = false;
                    self.input.u32()
                } else {
                    self.input.pick(&pool).value_reference
                }
            })
            .collect();
        let mut values = vec![i32::MIN; vrs.len().max(1)];
        let (vp, op) = if null {
            (std::ptr::null(), std::ptr::null_mut())
        } else {
            (vrs.as_ptr(), values.as_mut_ptr())
        };
        // SAFETY: as in get_real.
        let s = unsafe {
            if name == "GetInteger" {
                fmi2GetInteger(c, vp, n, op)
            } else {
                fmi2GetBoolean(c, vp, n, op)
            }
        };
        let mut o = Outcome::new(
            s,
            valid,
            format!("{name}(n {n}{}, {vrs:?})", if null { " NULL" } else { "" }),
        );
        if s == OK && name == "GetBoolean" && values.iter().take(n.min(vrs.len())).any(|b| *b != 0 && *b != 1) {
            o.problem = Some(format!("a boolean other than fmi2True/fmi2False: {values:?}"));
        }
        o
    }

    fn strings(&mut self, c: fmi2Component, name: &str) -> Outcome {
        let (n, null) = self.count(name, 2);
        let vrs: Vec<c_uint> = (0..n.min(8)).map(|_| self.input.below(200) as c_uint).collect();
        let text = c"text";
        let mut values: Vec<*const c_char> = vec![text.as_ptr(); vrs.len().max(1)];
        let vp = if null { std::ptr::null() } else { vrs.as_ptr() };
        let op = if null {
            std::ptr::null_mut()
        } else {
            values.as_mut_ptr()
        };
        // SAFETY: as in get_real; the strings set are static.
        let s = unsafe {
            if name == "GetString" {
                fmi2GetString(c, vp, n, op)
            } else {
                fmi2SetString(c, vp, n, op)
            }
        };
        // This FMU has no string variables: only n = 0 is valid.
        Outcome::new(
            s,
            n == 0,
            format!("{name}(n {n}{}, {vrs:?})", if null { " NULL" } else { "" }),
        )
    }

    fn settable_reals(&self) -> Vec<&'static Variable> {
        let running = self.state == State::StepComplete;
        self.reals
            .iter()
            .copied()
            .filter(|v| match v.causality {
                Causality::Input => true,
                Causality::Parameter => !running || v.variability == Variability::Tunable,
                _ => false,
            })
            .collect()
    }

    fn set_real(&mut self, c: fmi2Component) -> Outcome {
        if self.sane
            && let Some((vr, value)) = self.edge.real.take()
        {
            // SAFETY: one value reference and one value.
            let s = unsafe { fmi2SetReal(c, &vr, 1, &value) };
            let mut out = Outcome::new(s, false, format!("SetReal(edge: {vr}={value:e})"));
            if s == OK && unusable_max_step(vr, value) {
                out.problem = Some("a largest step no solver can use was accepted".into());
            }
            return out;
        }
        let (n, null) = self.count("SetReal", 3);
        let pool = self.settable_reals();
        let vrs: Vec<c_uint> = (0..n.min(64)).map(|_| self.real_vr(&pool).0).collect();
        let values: Vec<f64> = vrs
            .iter()
            .map(|vr| {
                let v = variables::find(Kind::Real, *vr);
                self.real_value(v)
            })
            .collect();
        let (vp, valp) = if null {
            (std::ptr::null(), std::ptr::null())
        } else {
            (vrs.as_ptr(), values.as_ptr())
        };
        // SAFETY: as in get_real.
        let s = unsafe { fmi2SetReal(c, vp, n, valp) };
        let shown: Vec<String> = vrs.iter().zip(&values).map(|(r, v)| format!("{r}={v:e}")).collect();
        // Whether a value is usable depends on the others: only n = 0 is known valid.
        Outcome::new(
            s,
            n == 0 && !null,
            format!("SetReal(n {n}{}, {shown:?})", if null { " NULL" } else { "" }),
        )
    }

    fn set_integer_or_boolean(&mut self, c: fmi2Component, name: &str) -> Outcome {
        if self.sane
            && name == "SetInteger"
            && let Some((vr, value)) = self.edge.integer.take()
        {
            // SAFETY: one value reference and one value.
            let s = unsafe { fmi2SetInteger(c, &vr, 1, &value) };
            return Outcome::new(s, false, format!("SetInteger(edge: {vr}={value})"));
        }
        let (n, null) = self.count(name, 2);
        let vrs: Vec<c_uint> = (0..n.min(8))
            .map(|_| match self.input.below(10) {
                0..=3 => variables::VR_FORMULATION,
                4..=6 => variables::VR_EXCITATION,
                _ => self.input.u32(),
            })
            .collect();
        let values: Vec<c_int> = vrs
            .iter()
            .map(|_| self.input.pick(&[1, 2, 1, 0, -1, 3, i32::MAX]))
            .collect();
        let (vp, valp) = if null {
            (std::ptr::null(), std::ptr::null())
        } else {
            (vrs.as_ptr(), values.as_ptr())
        };
        // SAFETY: as in get_real.
        let s = unsafe {
            if name == "SetInteger" {
                fmi2SetInteger(c, vp, n, valp)
            } else {
                fmi2SetBoolean(c, vp, n, valp)
            }
        };
        Outcome::new(
            s,
            n == 0 && !null,
            format!("{name}(n {n}{}, {vrs:?} = {values:?})", if null { " NULL" } else { "" }),
        )
    }

    fn garbage_state(&mut self) -> fmi2FMUstate {
        let p = match self.input.below(3) {
            0 => self.freed_states.first().copied().unwrap_or(8),
            1 => std::ptr::from_ref(&self.held) as usize,
            _ => 0x10 + (self.input.u32() as usize & !7),
        };
        let live = self.held.iter().any(|h| h.ptr as usize == p) || self.probe as usize == p;
        (if live { 8 } else { p }) as fmi2FMUstate
    }

    fn get_fmu_state(&mut self, c: fmi2Component) -> Outcome {
        let choice = self.input.below(10);
        let overwrite = (choice == 6 || choice == 7 || self.held.len() >= MAX_HELD) && !self.held.is_empty();
        let k = self.input.below(self.held.len());
        let mut slot: fmi2FMUstate = if overwrite {
            self.held[k].ptr
        } else {
            std::ptr::null_mut()
        };
        let (arg, valid, what): (*mut fmi2FMUstate, bool, &str) = match choice {
            8 => (std::ptr::null_mut(), false, "NULL"),
            9 => {
                slot = self.garbage_state();
                (&mut slot, false, "*garbage")
            }
            _ => (&mut slot, true, if overwrite { "overwrite" } else { "new" }),
        };
        // SAFETY: `arg` is NULL or points to `slot`, which is NULL, held, or refused unread.
        let s = unsafe { fmi2GetFMUstate(c, arg) };
        let mut o = Outcome::new(s, valid, format!("GetFMUstate({what}) = {slot:p}"));
        if s == OK && c == self.c && valid {
            let h = Held {
                ptr: slot,
                saved_in: self.state,
                time: self.time,
                start_time: self.start_time,
                clean: true,
            };
            if overwrite {
                if slot != self.held[k].ptr {
                    o.problem = Some("overwriting a state moved it".into());
                }
                self.held[k] = h;
            } else {
                self.freed_states.retain(|p| *p != slot as usize);
                self.held.push(h);
            }
        }
        o
    }

    fn set_fmu_state(&mut self, c: fmi2Component) -> Outcome {
        let restorable: Vec<Held> = self
            .held
            .iter()
            .copied()
            .filter(|h| h.clean && h.saved_in != State::Error)
            .collect();
        let (ptr, held) = if self.sane && !restorable.is_empty() {
            let h = restorable[self.input.below(restorable.len())];
            (h.ptr, Some(h))
        } else if !self.held.is_empty() && self.input.percent(75) {
            let h = self.held[self.input.below(self.held.len())];
            (h.ptr, Some(h))
        } else if self.input.percent(30) {
            (std::ptr::null_mut(), None)
        } else {
            (self.garbage_state(), None)
        };
        let restorable = held.is_some_and(|h| h.clean && h.saved_in != State::Error);
        // SAFETY: NULL, a held state, or a pointer the registry refuses unread.
        let s = unsafe { fmi2SetFMUstate(c, ptr) };
        let shown = held.map_or("not a state".into(), |h| format!("{:?} at {:p}", h.saved_in, h.ptr));
        let mut o = Outcome::new(s, restorable, format!("SetFMUstate({shown})"));
        if (s == OK || s == WARNING) && held.is_some_and(|h| h.saved_in == State::Error) {
            o.problem = Some("a state saved in Error was restored".into());
        }
        if (s == OK || s == WARNING) && c == self.c {
            o.restored = held;
            self.time = held.and_then(|h| h.time);
            self.start_time = held.and_then(|h| h.start_time);
        }
        o
    }

    /// The instance time, from fmi2LastSuccessfulTime where it may be asked (Co-Simulation:
    /// Model Exchange has no status getters, and its time is the importer's).
    fn sync_time(&mut self) {
        let mut t = f64::NAN;
        if !self.model_exchange && matches!(self.state, State::StepComplete | State::StepFailed | State::Terminated) {
            self.report.probe_calls += 1;
            // SAFETY: a writable double.
            let s = unsafe { fmi2GetRealStatus(self.c, 2, &mut t) };
            if s == OK {
                self.time = Some(t);
            }
        }
    }

    fn free_fmu_state(&mut self, c: fmi2Component) -> Outcome {
        let choice = self.input.below(10);
        let k = self.input.below(self.held.len());
        let mut slot: fmi2FMUstate = std::ptr::null_mut();
        let (arg, valid, what): (*mut fmi2FMUstate, bool, &str) = match choice {
            0..=5 if !self.held.is_empty() => {
                slot = self.held[k].ptr;
                (&mut slot, true, "held")
            }
            6 => (std::ptr::null_mut(), false, "NULL"),
            7 => {
                slot = self.garbage_state();
                (&mut slot, false, "*garbage")
            }
            _ => (&mut slot, true, "*NULL"),
        };
        let freeing = slot;
        // SAFETY: NULL, or a pointer to a slot that is NULL, held, or refused unread.
        let s = unsafe { fmi2FreeFMUstate(c, arg) };
        let mut o = Outcome::new(s, valid, format!("FreeFMUstate({what})"));
        if s == OK && c == self.c && what == "held" {
            if !slot.is_null() {
                o.problem = Some("fmi2FreeFMUstate did not set *FMUstate to NULL".into());
            }
            self.held.remove(k);
            self.freed_states.push(freeing as usize);
        }
        o
    }

    fn serialize(&mut self, c: fmi2Component, name: &str) -> Outcome {
        let held = (!self.held.is_empty() && (self.sane || self.input.percent(85)))
            .then(|| self.held[self.input.below(self.held.len())]);
        let ptr = held.map_or_else(|| self.garbage_state(), |h| h.ptr);
        let mut size = 0usize;
        if name == "SerializedFMUstateSize" {
            let null = self.input.percent(10);
            let arg: *mut usize = if null { std::ptr::null_mut() } else { &mut size };
            // SAFETY: a held state or one the registry refuses; `arg` NULL or writable.
            let s = unsafe { fmi2SerializedFMUstateSize(c, ptr, arg) };
            let mut o = Outcome::new(
                s,
                held.is_some() && !null,
                format!("SerializedFMUstateSize(held {})", held.is_some()),
            );
            if s == OK && !(20..1 << 24).contains(&size) {
                o.problem = Some(format!("implausible size {size}"));
            }
            return o;
        }
        let mut exact = 0usize;
        if held.is_some() {
            self.report.probe_calls += 1;
            // SAFETY: a held state and a writable size_t.
            unsafe { fmi2SerializedFMUstateSize(self.c, ptr, &mut exact) };
        }
        let (size, null) = match if self.sane { 9 } else { self.input.below(10) } {
            0 => (exact.saturating_sub(1), false),
            1 => (exact + 1, false),
            2 => (exact.max(1), true),
            _ => (exact, false),
        };
        let mut buf = vec![0u8; size.max(1)];
        let out = if null {
            std::ptr::null_mut()
        } else {
            buf.as_mut_ptr().cast::<c_char>()
        };
        // SAFETY: `out` is NULL or has `size` writable bytes.
        let s = unsafe { fmi2SerializeFMUstate(c, ptr, out, size) };
        let valid = held.is_some() && !null && size == exact && exact > 0;
        let mut o = Outcome::new(
            s,
            valid,
            format!("SerializeFMUstate(held {}, size {size} of {exact})", held.is_some()),
        );
        if s == OK && valid {
            buf.truncate(size);
            let body = buf.len() - 8;
            if buf[..8] != *b"WRMGEAR\0" || checksum(&buf[..body]).to_le_bytes() != buf[body..] {
                o.problem = Some("the serialized state has a bad magic or checksum".into());
            } else if header_state(&buf) != held.map(|h| h.saved_in) {
                o.problem = Some(format!(
                    "serialized FMI state {:?}, saved in {:?}",
                    header_state(&buf),
                    held.map(|h| h.saved_in)
                ));
            }
            if self.blobs.len() >= 4 {
                self.blobs.remove(0);
            }
            self.blobs.push(buf);
        }
        o
    }

    /// Mutates a serialized state as the input says; returns what was done.
    fn mutate(&mut self, bytes: &mut Vec<u8>) -> &'static str {
        match self.input.below(20) {
            0..=8 => "none",
            9..=15 if bytes.len() > 28 => {
                for _ in 0..1 + self.input.below(4) {
                    let i = 20 + self.input.below(bytes.len() - 28);
                    bytes[i] ^= 1 << self.input.below(8);
                }
                if self.input.percent(80) {
                    let body = bytes.len() - 8;
                    let sum = checksum(&bytes[..body]).to_le_bytes();
                    bytes[body..].copy_from_slice(&sum);
                    "bytes flipped, checksum recomputed"
                } else {
                    "bytes flipped"
                }
            }
            16 if !bytes.is_empty() => {
                bytes.truncate(self.input.below(bytes.len()));
                "truncated"
            }
            17 => {
                bytes.extend_from_slice(&[0; 9]);
                "extended"
            }
            18 if bytes.len() > 12 => {
                let bit: u16 = 1 << self.input.below(10);
                bytes[10..12].copy_from_slice(&bit.to_le_bytes());
                let body = bytes.len() - 8;
                let sum = checksum(&bytes[..body]).to_le_bytes();
                bytes[body..].copy_from_slice(&sum);
                "FMI state field changed, checksum recomputed"
            }
            _ => {
                bytes.iter_mut().for_each(|b| *b = self.input.byte());
                "random"
            }
        }
    }

    fn deserialize(&mut self, c: fmi2Component) -> Outcome {
        let mut bytes = if self.blobs.is_empty() {
            (0..self.input.below(64)).map(|_| self.input.byte()).collect()
        } else {
            self.blobs[self.input.below(self.blobs.len())].clone()
        };
        let mutation = self.mutate(&mut bytes);
        let from_blob = !self.blobs.is_empty();
        let null = self.input.percent(5);
        let overwrite = !self.held.is_empty() && (self.input.percent(20) || self.held.len() >= MAX_HELD);
        let k = self.input.below(self.held.len());
        let mut slot: fmi2FMUstate = if overwrite {
            self.held[k].ptr
        } else {
            std::ptr::null_mut()
        };
        let data = if null {
            std::ptr::null()
        } else {
            bytes.as_ptr().cast::<c_char>()
        };
        // SAFETY: `data` is NULL or has bytes.len() readable bytes; `slot` is NULL or held.
        let s = unsafe { fmi2DeSerializeFMUstate(c, data, bytes.len(), &mut slot) };
        let valid = from_blob && mutation == "none" && !null && header_state(&bytes) != Some(State::Error);
        let o = Outcome::new(
            s,
            valid,
            format!(
                "DeSerializeFMUstate({} bytes, mutation {mutation}{}) = {slot:p}",
                bytes.len(),
                if null { ", NULL" } else { "" }
            ),
        );
        if s == OK && c == self.c {
            let h = Held {
                ptr: slot,
                saved_in: header_state(&bytes).unwrap_or(State::Error),
                time: None,
                start_time: None,
                clean: mutation == "none",
            };
            if overwrite {
                self.held[k] = h;
            } else {
                self.freed_states.retain(|p| *p != slot as usize);
                self.held.push(h);
            }
        }
        o
    }

    fn derivatives(&mut self, c: fmi2Component, name: &str) -> Outcome {
        let (n, null) = self.count(name, 2);
        let vrs: Vec<c_uint> = (0..n.min(8)).map(|_| self.input.below(120) as c_uint).collect();
        let orders: Vec<c_int> = vrs.iter().map(|_| 1).collect();
        let mut values = vec![0.0; vrs.len().max(1)];
        let vp = if null { std::ptr::null() } else { vrs.as_ptr() };
        let s = match name {
            "GetDirectionalDerivative" => {
                fmi2GetDirectionalDerivative(c, vp, n, vp, n, values.as_ptr(), values.as_mut_ptr())
            }
            "SetRealInputDerivatives" => fmi2SetRealInputDerivatives(c, vp, n, orders.as_ptr(), values.as_ptr()),
            _ => fmi2GetRealOutputDerivatives(c, vp, n, orders.as_ptr(), values.as_mut_ptr()),
        };
        Outcome::new(s, true, format!("{name}(n {n})"))
    }

    fn do_step(&mut self, c: fmi2Component) -> Outcome {
        let now = self.time;
        let exact = now.is_some() && (self.sane || self.input.percent(85));
        let t = match (exact, now) {
            (true, Some(t)) => t,
            (_, known) => {
                let base = known.unwrap_or(0.0);
                self.input
                    .pick(&[base + 1e-3, base - 1e-3, f64::NAN, base * (1.0 + 1e-15), 0.0, 1e17])
            }
        };
        let h = match if self.sane {
            self.input.below(87)
        } else {
            self.input.below(100)
        } {
            0..=74 => self.input.log_uniform(1e-7, 2e-3),
            75..=84 => self.input.log_uniform(2e-3, 5e-2),
            85..=86 => self.input.log_uniform(5e-2, 0.5),
            _ => self.input.pick(&[
                0.0,
                -1e-5,
                f64::NAN,
                f64::INFINITY,
                f64::NEG_INFINITY,
                1e300,
                5e-324,
                1e-300,
            ]),
        };
        let no_set_prior = self.input.percent(50);
        let periods = if h.is_finite() && h > 0.0 {
            h * self.fastest_frequency() / std::f64::consts::TAU
        } else {
            0.0
        };
        let s = fmi2DoStep(c, t, h, c_int::from(no_set_prior));
        // Valid: from the instance time, a step the time grid can represent.
        let valid = exact && (1e-7..=0.5).contains(&h) && (t + h) - t >= 0.5 * h;
        if c == self.c && s == OK {
            self.time = Some(t + h);
        }
        let mut o = Outcome::new(s, valid, format!("DoStep({t:e}, {h:e})"));
        o.periods = periods.min(1e12);
        o
    }

    /// The faster of the mesh frequency z1·speed and the natural frequency ω_n (rad/s), from
    /// the parameters as they will be for the next step (ω_n as docs/model.md defines it:
    /// natural_frequency, or sqrt(Km / M1) when that is 0); 0 if they cannot be read.
    fn fastest_frequency(&mut self) -> f64 {
        let names = [
            "worm_threads",
            "worm_speed",
            "natural_frequency",
            "mesh_stiffness",
            "worm_mass",
        ];
        let vrs: Vec<c_uint> = names
            .iter()
            .filter_map(|n| self.reals.iter().find(|v| v.name == *n).map(|v| v.value_reference))
            .collect();
        let mut v = [0.0; 5];
        if vrs.len() != 5 || self.state != State::StepComplete {
            return 0.0;
        }
        self.report.probe_calls += 1;
        // SAFETY: arrays of five elements.
        if unsafe { fmi2GetReal(self.c, vrs.as_ptr(), 5, v.as_mut_ptr()) } != OK {
            return 0.0;
        }
        let omega_n = if v[2] > 0.0 { v[2] } else { (v[3] / v[4]).sqrt() };
        (v[0] * v[1]).abs().max(omega_n)
    }

    fn status_getter(&mut self, c: fmi2Component, name: &str) -> Outcome {
        let kind = if self.input.percent(90) {
            self.input.below(4) as c_int
        } else {
            self.input.pick(&[-1, 4, 1000])
        };
        let null = self.input.percent(8);
        let mut status_value: c_int = -7;
        let mut real = f64::NAN;
        let mut text: *const c_char = std::ptr::null();
        // SAFETY: each output is NULL or a writable value of the getter's type.
        let s = unsafe {
            match name {
                "GetStatus" => fmi2GetStatus(c, kind, if null { std::ptr::null_mut() } else { &mut status_value }),
                "GetRealStatus" => fmi2GetRealStatus(c, kind, if null { std::ptr::null_mut() } else { &mut real }),
                "GetIntegerStatus" => {
                    fmi2GetIntegerStatus(c, kind, if null { std::ptr::null_mut() } else { &mut status_value })
                }
                "GetBooleanStatus" => {
                    fmi2GetBooleanStatus(c, kind, if null { std::ptr::null_mut() } else { &mut status_value })
                }
                _ => fmi2GetStringStatus(c, kind, if null { std::ptr::null_mut() } else { &mut text }),
            }
        };
        let mut o = Outcome::new(
            s,
            (0..4).contains(&kind) && !null,
            format!("{name}(kind {kind}{})", if null { ", NULL" } else { "" }),
        );
        o.kind = kind;
        if s == OK {
            match name {
                "GetRealStatus" if !real.is_finite() => o.problem = Some(format!("last successful time {real}")),
                "GetRealStatus" => {
                    if self.state == State::StepComplete
                        && let Some(t) = self.time
                        && (real - t).abs() > 1e-9 * t.abs().max(1.0)
                    {
                        o.problem = Some(format!("last successful time {real}, the instance time is {t}"));
                    }
                    if c == self.c {
                        self.time = Some(real);
                    }
                }
                "GetBooleanStatus" if status_value != 0 && status_value != 1 => {
                    o.problem = Some(format!("a boolean of {status_value}"))
                }
                "GetStatus" if !(0..=4).contains(&status_value) => {
                    o.problem = Some(format!("a status of {status_value}"))
                }
                _ => {}
            }
        }
        o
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
