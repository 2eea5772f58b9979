//! cargo-fuzz target (nightly): `cargo +nightly fuzz run fmi_sequence` from the repository
//! root. libFuzzer's input bytes drive one call sequence (the first byte's low bit picks a
//! Co-Simulation or a Model Exchange instance); a failed check is a crash.
#![no_main]

use std::sync::OnceLock;
use wormgear_fuzz::{Config, Table, run};

static TABLE: OnceLock<Table> = OnceLock::new();
static TABLE_ME: OnceLock<Table> = OnceLock::new();

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Some((&first, data)) = data.split_first() else {
        return;
    };
    let me = first & 1 == 1;
    let table = if me {
        TABLE_ME.get_or_init(Table::fmi2_me)
    } else {
        TABLE.get_or_init(Table::load)
    };
    // Sanitizers and coverage counters slow every call down several times: a budget ten
    // times the stable runner's.
    let base = Config::default();
    let config = Config {
        call_budget: base.call_budget * 10,
        per_period_budget: base.per_period_budget * 10,
        ..base
    };
    let report = run(data, &config, table, me);
    if let Some(failure) = report.failure {
        panic!("{failure}\ncalls:\n{}", report.trace.join("\n"));
    }
});
