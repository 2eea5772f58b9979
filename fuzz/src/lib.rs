//! Random FMI 2.0 and 3.0 call sequences (Co-Simulation or Model Exchange instances) through wormgear's `extern "C"` entry points,
//! each call checked against the standard (see `driver`). Two front ends share the driver:
//! the stable runner `fmi-fuzz` (a fixed seed and count in CI, or a time limit) and the
//! coverage-guided cargo-fuzz target `fmi_sequence` (nightly).

pub mod fmi2;
pub mod fmi3;
pub mod input;
pub mod logger;
pub mod report;
pub mod snapshot;
pub mod table;

pub use fmi2::{FUNCTIONS, ME_FUNCTIONS, functions, run};
pub use fmi3::{function_names3, run3};
pub use report::{Config, Report};
pub use table::Table;

/// SplitMix64: the stable runner's bytes for sequence `index` of `seed` (the same bytes on
/// every machine, so that a failure replays with `--replay`).
pub fn sequence_bytes(seed: u64, index: u64, len: usize) -> Vec<u8> {
    let mut x = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ index.wrapping_mul(0xd1b5_4a32_d192_ed03);
    let mut next = || {
        x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = x;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    };
    let mut out = Vec::with_capacity(len + 8);
    while out.len() < len {
        out.extend_from_slice(&next().to_le_bytes());
    }
    out.truncate(len);
    out
}
