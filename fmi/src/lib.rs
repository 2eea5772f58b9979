//! A generic FMI layer, FMI 2.0 and FMI 3.0 (Co-Simulation and Model Exchange) from one model
//! (the Rust counterpart of Reference-FMUs' `fmi2Functions.c` and `fmi3Functions.c` over
//! `model.h`). Every module uses only modules above it:
//! - [`hash`]: FNV-1a, the checksum of saved states and the GUIDs of model descriptions;
//! - [`description`]: the model description as data, and the parts both standards' writers
//!   share;
//! - [`state_machine`]: the state machine as data: statuses, states as bits, one operation
//!   per function shared by both versions, and the [`Standard`](state_machine::Standard)
//!   trait a version implements to name each and give its allowed-state mask;
//! - [`model`]: the [`FmuModel`] trait, what a model provides (values by value reference,
//!   set-up, the step, its state as bytes); a model knows nothing of FMI;
//! - [`logger`]: where messages go, and which log categories are on;
//! - [`saved_state`]: the framing of serialized FMU states (magic, version and API tag,
//!   length, checksum);
//! - [`instance`]: the wrapper that drives a model through a standard's state machine with
//!   its status rules;
//! - [`ffi_toolkit`], [`registry`]: the panic boundary and pointer guards, the registries of
//!   live instances and FMU states;
//! - [`fmi2`] and [`fmi3`], side by side: each version's names and masks, its description
//!   writer and its functions (44 and 75);
//! - [`exports`]: [`register_fmu!`], which exports both versions' functions from the crate
//!   that builds an FMU's binary, over its model;
//! - [`simple`]: small FMUs of real variables, one table each.
//!
//! `unsafe` lives only in `ffi_toolkit`, `registry`, `exports` and the two `ffi` modules.
//! An FMU crate (a `cdylib`) implements [`FmuModel`] for its model and writes
//! `fmi::register_fmu!(MyModel);` once: both versions' exports come with this crate.

#![deny(unsafe_code)]
#![deny(clippy::undocumented_unsafe_blocks)]

pub mod description;
pub mod exports;
pub mod ffi_toolkit;
pub mod fmi2;
pub mod fmi3;
pub mod hash;
pub mod instance;
pub mod logger;
pub mod model;
pub mod registry;
pub mod saved_state;
pub mod simple;
pub mod state_machine;

pub use instance::{Instance, LogSink, Status};
pub use model::{FmuModel, SavedIn, StepLog, StepOutcome};

pub use hash::{FNV_OFFSET, fnv1a, guid_of};
