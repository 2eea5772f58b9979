//! A generic FMI layer for Co-Simulation FMUs, FMI 2.0 and FMI 3.0 from one model (the
//! Rust counterpart of Reference-FMUs' `fmi2Functions.c` and `fmi3Functions.c` over
//! `model.h`). Every module uses only modules above it:
//! - [`hash`]: FNV-1a, the checksum of saved states and the GUIDs of model descriptions;
//! - [`description`]: the model description as data, and the one writer of FMI 2.0's
//!   `modelDescription.xml`; [`check`]: a file read back and compared with it;
//! - [`states`]: the state machine as data: statuses, states as bits, one operation per
//!   function shared by both versions, and a [`Standard`](states::Standard) per version
//!   naming each and giving its allowed-state mask (FMI 2.0's here);
//! - [`model`]: the [`FmuModel`] trait, what a model provides (values by value reference,
//!   set-up, the step, its state as bytes); a model knows nothing of FMI;
//! - [`logger`]: where messages go, and which log categories are on;
//! - [`state`]: the framing of serialized FMU states (magic, version and API tag, length,
//!   checksum);
//! - [`instance`]: the wrapper that drives a model through a standard's state machine with
//!   its status rules;
//! - [`ffi_toolkit`], [`registry`], [`ffi`]: the panic boundary and pointer guards, the
//!   registries of live instances and FMU states, and the 34 `fmi2*` exports, dispatching to
//!   the model an FMU crate registers with [`register_fmu!`];
//! - [`fmi3`]: FMI 3.0 over the same instances: its names and masks, its description
//!   writer, its 75 exports;
//! - [`simple`]: small FMUs of real variables, one table each.
//!
//! `unsafe` lives only in `ffi_toolkit`, `registry` and the two `ffi` modules. An FMU crate
//! (a `cdylib`) implements [`FmuModel`] for its model and writes
//! `fmi::register_fmu!(MyModel);` once: both versions' exports come with this crate.

#![deny(unsafe_code)]
#![deny(clippy::undocumented_unsafe_blocks)]

pub mod check;
pub mod description;
pub mod exports;
pub mod ffi;
pub mod ffi_toolkit;
pub mod fmi3;
pub mod hash;
pub mod instance;
pub mod logger;
pub mod model;
pub mod registry;
pub mod simple;
pub mod state;
pub mod states;

pub use instance::{Instance, LogSink, Status};
pub use model::{FmuModel, SavedIn, StepLog, StepOutcome};

pub use hash::{FNV_OFFSET, fnv1a, guid_of};
