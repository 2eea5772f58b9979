//! FMI 2.0 over the layer's instances: its names and masks ([`state_machine`]), its
//! description writer ([`description`]) and the check of a file read back ([`check`]), and its
//! 44 functions ([`ffi`], exported by [`register_fmu!`](crate::register_fmu)).

pub mod check;
pub mod description;
pub mod ffi;
pub mod state_machine;

pub use state_machine::{Fmi2, Fmi2Me, StatusKind};
