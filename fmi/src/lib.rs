//! A generic FMI 2.0 Co-Simulation layer, the Rust counterpart of Reference-FMUs'
//! `fmi2Functions.c` over `model.h`. Every module uses only modules above it:
//! - [`hash`]: FNV-1a, the checksum of saved states and the GUIDs of model descriptions;
//! - [`states`]: the state machine as data: statuses, states as bits, an allowed-state mask
//!   per function, the states a saved state may restore;
//! - [`model`]: the [`FmuModel`] trait, what a model provides (values by value reference,
//!   set-up, the step, its state as bytes); a model knows nothing of FMI;
//! - [`logger`]: where messages go, and which log categories are on;
//! - [`state`]: the framing of serialized FMU states (magic, version, length, checksum);
//! - [`instance`]: the wrapper that drives a model through the state machine with the
//!   standard's status rules;
//! - [`ffi_toolkit`], [`ffi`]: the panic boundary and pointer guards, and the 34 `fmi2*`
//!   exports behind instance and FMU-state registries, dispatching to the model an FMU crate
//!   registers with [`register_fmu!`]. `unsafe` lives only in these two;
//! - [`description`]: the one writer of `modelDescription.xml`; [`check`]: a file read back
//!   and compared with what the writer would write;
//! - [`simple`]: small FMUs of real variables, one table each.
//!
//! An FMU crate (a `cdylib`) implements [`FmuModel`] for its model and writes
//! `fmi::register_fmu!(MyModel);` once: the exports come with this crate.

#![deny(unsafe_code)]
#![deny(clippy::undocumented_unsafe_blocks)]

pub mod check;
pub mod description;
pub mod ffi;
pub mod ffi_toolkit;
pub mod hash;
pub mod instance;
pub mod logger;
pub mod model;
pub mod simple;
pub mod state;
pub mod states;

pub use instance::{Instance, LogSink, Status};
pub use model::{FmuModel, SavedIn, StepLog, StepOutcome};

pub use hash::{FNV_OFFSET, fnv1a, guid_of};
