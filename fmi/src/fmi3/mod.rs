//! FMI 3.0 over the same instances and models as FMI 2.0's, behind FMI 3.0's names, masks,
//! types and exports:
//! - [`state_machine`]: FMI 3.0 as a [`Standard`](crate::state_machine::Standard) (names and
//!   masks);
//! - [`description`]: the FMI 3.0 `modelDescription.xml`, written from the same
//!   [`ModelDescription`](crate::description::ModelDescription) as FMI 2.0's;
//! - [`ffi`]: every function of `fmi3Functions.h` (exported by
//!   [`register_fmu!`](crate::register_fmu)).

pub mod description;
/// cbindgen:ignore
pub mod ffi;
pub mod state_machine;

pub use state_machine::{Fmi3, Fmi3Me};
