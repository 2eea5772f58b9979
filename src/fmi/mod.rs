//! The worm-gear FMU on the generic FMI 2.0 layer (the `fmi` crate).
//!
//! - [`config`]: what the FMU says of itself besides its variables (names, log categories,
//!   units, enumerations, the default experiment).
//! - [`variables`]: the one table of FMU variables.
//! - [`xml`]: modelDescription.xml generated from it by the generic layer's writer, and
//!   checked against it.
//! - [`slave`]: the worm-gear model as an [`fmi::FmuModel`] (values, step, state bytes); no
//!   FMI state machine, no C.
//! - [`instance`], [`model`], [`state`], [`ffi`]: the generic layer, re-exported: the state
//!   machine with an allowed-state mask per function, the model trait, the framing of
//!   serialized FMU states, and the 34 `fmi2*` exports (this crate registers the slave
//!   below, so they drive it).

pub use fmi::{ffi, fmi3, instance, model, state};

pub mod config;
pub mod exchange;
pub mod slave;
pub mod variables;
pub mod xml;

fmi::register_fmu!(slave::Slave);
