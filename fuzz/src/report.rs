//! What a sequence reports, and how one call is judged: the run's [`Config`] (its CPU
//! budgets), the [`Report`] of a sequence, the `Outcome` of one call (the one type both
//! APIs' drivers judge), the statuses by name, and the calling thread's CPU time.

// FFI: this module calls the C entry points of the FMU binary (each block with its
// SAFETY line; clippy::undocumented_unsafe_blocks is denied workspace-wide).
#![allow(unsafe_code)]

use crate::table::State;
use std::time::Duration;

pub(crate) const OK: i32 = 0;
pub(crate) const WARNING: i32 = 1;
pub(crate) const DISCARD: i32 = 2;
pub(crate) const ERROR: i32 = 3;
pub(crate) const FATAL: i32 = 4;
pub(crate) const STATUS_NAMES: [&str; 5] = ["OK", "Warning", "Discard", "Error", "Fatal"];

/// Most FMU states a sequence holds at once.
pub(crate) const MAX_HELD: usize = 8;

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
    /// Per function of `functions`, the number of calls per status (void functions: OK).
    pub statuses: Vec<[u64; 5]>,
    pub failure: Option<String>,
    /// The calls made, one line each (the last 400).
    pub trace: Vec<String>,
    pub slowest: Duration,
    pub slowest_call: String,
}

/// What the driver expects of a call with the arguments it made.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Expect {
    /// Valid arguments: the table's outcome.
    Table,
    /// Bad arguments: a refusal (fmiXError) and the Error state.
    Refused,
    /// The model judges (a random parameter value): the table's outcome or a refusal.
    Either,
    /// Arguments the driver does not judge (FMI 2.0's driver: a bad one among several): any
    /// status, held to the rules of every call only.
    Any,
}

/// The result of one call, as the driver judges it (both APIs).
pub(crate) struct Outcome {
    /// None for the void functions and the instance-less ones.
    pub(crate) status: Option<i32>,
    /// What the arguments let the driver expect.
    pub(crate) expect: Expect,
    /// The call was made on the instance being fuzzed (not a null, stale or foreign one).
    pub(crate) on_instance: bool,
    pub(crate) what: String,
    /// For fmi2SetFMUstate: the FMI state the restored state was saved in.
    pub(crate) restored: Option<State>,
    /// A failure found while making the call (a non-finite output, a bad size...).
    pub(crate) problem: Option<String>,
    /// For the status getters: the fmi2StatusKind asked for.
    pub(crate) kind: i32,
    /// For fmi2DoStep: the periods of motion in the interval (forcing or natural, the faster).
    pub(crate) periods: f64,
}

impl Outcome {
    /// A call that returned `status`, expected as `expect` says.
    pub(crate) fn judged(status: Option<i32>, expect: Expect, what: String) -> Outcome {
        Outcome {
            status,
            expect,
            on_instance: true,
            what,
            restored: None,
            problem: None,
            kind: -1,
            periods: 0.0,
        }
    }

    /// FMI 2.0's driver: valid arguments expect the table's outcome, others any.
    pub(crate) fn new(status: i32, valid: bool, what: String) -> Outcome {
        Outcome::judged(Some(status), if valid { Expect::Table } else { Expect::Any }, what)
    }

    /// The arguments were valid: the table's status is expected.
    pub(crate) fn valid(&self) -> bool {
        self.expect == Expect::Table
    }
}

pub(crate) fn thread_cpu_time() -> Duration {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: clock_gettime writes one timespec to the pointer given.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    assert_eq!(rc, 0, "clock_gettime(CLOCK_THREAD_CPUTIME_ID)");
    Duration::new(ts.tv_sec as u64, ts.tv_nsec as u32)
}
