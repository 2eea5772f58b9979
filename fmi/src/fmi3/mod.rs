//! The FMI 3.0 Co-Simulation front end: the same instances and models as FMI 2.0's, behind
//! FMI 3.0's names, masks, types and exports.
//! - [`states`]: FMI 3.0 as a [`Standard`](crate::states::Standard) (names and masks);
//! - [`description`]: the FMI 3.0 `modelDescription.xml`, written from the same
//!   [`ModelDescription`](crate::description::ModelDescription) as FMI 2.0's;
//! - [`ffi`]: every export of `fmi3Functions.h` (cbindgen:ignore).

pub mod description;
/// cbindgen:ignore
pub mod ffi;
pub mod states;

pub use states::{Fmi3, Fmi3Me};
