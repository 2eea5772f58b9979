//! # wormgear
//!
//! Nonlinear dynamics of a worm-gear transmission: an 8-DOF bending–torsional–axial
//! lumped-parameter model with backlash, support clearances, time-varying mesh stiffness and
//! transmission error (docs/model.md), integrated by adaptive Runge–Kutta pairs with dense
//! output and event location at every kink, and shipped as FMI 2.0 and 3.0 FMUs (Co-Simulation and Model Exchange) and a C library.
//!
//! This crate is what the FMU and the C library are made of, and no more: its dependencies
//! are the ones they need. The binaries are crates of their own, so that each exports its own
//! API alone: the FMU's is `wormgear-fmu` (`fmu-binary/`: [`fmu::slave::Slave`] registered
//! with the `fmi` crate, the standard's functions), the C library `wormgear-capi` (`capi/`:
//! `libwormgear.so`, the `wg_*` API). The studies (sweeps, maps, figures, saved files) are the
//! `wormgear-study` crate, the `wormgear` command the `wormgear-cli` crate.
//!
//! Every module uses only modules above it in this list:
//! - [`error`], [`codec`]: the typed error; the bytes of saved states (each layer below writes
//!   and checks its own part).
//! - [`trig`]: the mesh phase's sine and cosine.
//! - [`ode`]: the integrators (Dormand–Prince 5(4), DOP853, step control, dense output,
//!   event location), generic over the right-hand side; nothing of the gear.
//! - [`dof`]: the coordinates and the state's layout.
//! - [`params`]: the SI parameter table, validation, the dimensionless groups and their
//!   ranges; [`modes`]: the dead zones, their regions and branches (latched for Model
//!   Exchange); [`model`]: the right-hand side of both formulations, outputs, energy;
//!   [`me_point`]: the model as FMI Model Exchange integrates it at the importer's point (SI states, derivatives,
//!   event indicators, nominals, latched contact modes).
//! - [`simulation`]: the simulation API in dimensionless time (advance, sample, events, snapshots).
//! - [`analysis`]: sections, period and chaos classification; [`settle`]: one point of a
//!   bifurcation diagram run until its answer is known (the C API's `wg_bifurcation_point`,
//!   so it lives here rather than in the study crate, which re-exports both).
//! - [`outputs`]: every output declared once (the record, and the FMU's rows);
//!   [`si_simulation`]: the simulation in SI time (the `Stepper`), what the C interfaces drive.
//! - [`fmu`]: the worm-gear FMU (variable table, XML, the slave) on the generic layer of the
//!   `fmi` crate (state machines, FMU states, the `fmi2*` and `fmi3*` functions, the FFI
//!   toolkit). The native `wg_*` API is the `wormgear-capi` crate (`capi/`), on the same
//!   toolkit. No `unsafe` here: it lives in the FFI crates (`fmi`'s FFI modules, `capi/`,
//!   `fmu-binary/`).

#![forbid(unsafe_code)]
#![deny(clippy::undocumented_unsafe_blocks)]

pub mod analysis;
pub mod codec;
pub mod dof;
pub mod error;
pub mod fmu;
pub mod me_point;
pub mod model;
pub mod modes;
pub mod ode;
pub mod outputs;
pub mod params;
pub mod settle;
pub mod si_simulation;
pub mod simulation;
pub mod trig;

/// The library's version (every output says which produced it).
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

pub use error::{Error, Result};
pub use model::{Contact, Outputs, State, Surface, WormGearModel};
pub use params::{Formulation, Groups, PARAMETERS, Params};
pub use simulation::{ContactEvent, ImpactCount, SimOptions, Simulation};

/// The README's Rust example runs as a doctest, so that it cannot go stale.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;

/// So does the book's chapter on the library.
#[cfg(doctest)]
#[doc = include_str!("../docs/library.md")]
struct LibraryChapterDoctests;
