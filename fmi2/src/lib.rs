//! A generic FMI 2.0 Co-Simulation layer, the Rust counterpart of Reference-FMUs'
//! `fmi2Functions.c` over `model.h`:
//! - [`model`]: the [`FmuModel`] trait, what a model provides (values by value reference,
//!   set-up, the step, its state as bytes); a model knows nothing of FMI;
//! - [`instance`]: the state machine with an allowed-state mask per function, logging and
//!   the status rules, generic over the model;
//! - [`state`]: the framing of serialized FMU states (magic, version, length, checksum);
//! - [`ffi`]: the 34 `fmi2*` exports, behind instance and FMU-state registries and the panic
//!   boundary of [`ffi_toolkit`], dispatching to the model an FMU crate registers with
//!   [`register_fmu!`]. `unsafe` lives only in `ffi` and `ffi_toolkit`.
//!
//! An FMU crate (a `cdylib`) implements [`FmuModel`] for its model and writes
//! `fmi2::register_fmu!(MyModel);` once: the exports come with this crate.

#![deny(unsafe_code)]
#![deny(clippy::undocumented_unsafe_blocks)]

pub mod ffi;
pub mod ffi_toolkit;
pub mod instance;
pub mod model;
pub mod simple;
pub mod state;

pub use instance::{Instance, LogSink, Status};
pub use model::{FmuModel, SavedIn, StepLog, StepOutcome};

/// FNV-1a, 64 bit, from `seed` ([`FNV_OFFSET`] is the standard basis): the checksum of
/// serialized states, and what FMUs may hash their model description with for a GUID.
pub fn fnv1a(seed: u64, bytes: &[u8]) -> u64 {
    bytes
        .iter()
        .fold(seed, |h, b| (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01B3))
}

/// The FNV-1a 64 offset basis.
pub const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;

/// A GUID derived from a model description written with the placeholder `{GUID}`: any change
/// of the description gives a new GUID, so a stale binary refuses a newer description.
pub fn guid_of(description: &str) -> String {
    let h1 = fnv1a(FNV_OFFSET, description.as_bytes());
    let h2 = fnv1a(0x8422_2325_cbf2_9ce4, description.as_bytes());
    format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        h1 >> 32,
        (h1 >> 16) & 0xffff,
        h1 & 0xffff,
        h2 >> 48,
        h2 & 0xffff_ffff_ffff
    )
}
