//! cargo-fuzz target (nightly): `cargo +nightly fuzz run fmi_sequence` from the repository
//! root. libFuzzer's input bytes drive one call sequence; a failed check is a crash.
#![no_main]

use std::sync::OnceLock;
use wormgear_fuzz::{Config, Table, run};

static TABLE: OnceLock<Table> = OnceLock::new();

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let table = TABLE.get_or_init(Table::load);
    let report = run(data, &Config::default(), table);
    if let Some(failure) = report.failure {
        panic!("{failure}\ncalls:\n{}", report.trace.join("\n"));
    }
});
