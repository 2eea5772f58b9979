//! The worm-gear FMU on the generic FMI layer (the `fmi` crate). The binary that exports it
//! is the `wormgear-fmu` crate (`fmu-binary/`): it registers [`slave::Slave`] with
//! `fmi::register_fmu!`, so that the standard's functions, and nothing else, are exported
//! there (this crate's own `cdylib` is the C library's, with the `wg_*` API alone).
//!
//! - [`config`]: what the FMU says of itself besides its variables (names, log categories,
//!   units, enumerations, the default experiment).
//! - [`variables`]: the one table of FMU variables.
//! - [`xml`]: modelDescription.xml generated from it by the generic layer's writer, and
//!   checked against it.
//! - [`slave`]: the worm-gear model as an [`fmi::FmuModel`] (values, step, state bytes); no
//!   FMI state machine, no C; [`model_exchange`]: which interface an instance serves, and
//!   Model Exchange's point (used by the slave, knowing nothing of it).

pub mod config;
pub mod model_exchange;
pub mod slave;
pub mod variables;
pub mod xml;
