//! The FMI 2.0 Co-Simulation layer.
//!
//! - [`variables`]: the one table of FMU variables.
//! - [`xml`]: modelDescription.xml generated from it, and checked against it.
//! - [`slave`]: the worm-gear slave (values, step, snapshot); no FMI state machine, no C.
//! - [`instance`]: the generic state machine with an allowed-state mask per function.
//! - [`state`]: the versioned byte format of serialized FMU states.
//! - `ffi`: the 34 `extern "C"` exports (the only `unsafe` besides `capi`).

pub mod ffi;
pub mod instance;
pub mod model;
pub mod slave;
pub mod state;
pub mod variables;
pub mod xml;
