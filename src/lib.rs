//! # wormgear
//!
//! Nonlinear dynamics of a worm-gear transmission: an 8-DOF bending–torsional–axial
//! lumped-parameter model with backlash, support clearances, time-varying mesh stiffness and
//! transmission error (docs/model.md), integrated by adaptive Runge–Kutta pairs with dense
//! output and event location at every kink, and shipped as an FMI 2.0 Co-Simulation FMU.
//!
//! Every arrow points down this list:
//! - [`error`], [`codec`]: the typed error; the bytes of saved states (each layer below writes
//!   and checks its own part).
//! - [`ode`]: the integrators (Dormand–Prince 5(4), DOP853, step control, dense output,
//!   event location), generic over the right-hand side; nothing of the gear.
//! - [`params`]: the SI parameter table, validation, the dimensionless groups and their
//!   ranges; [`model`]: the right-hand side of both formulations, outputs, energy;
//!   [`trig`]: the mesh phase's sine and cosine.
//! - [`sim`]: the simulation API in dimensionless time (advance, sample, events, snapshots).
//! - [`study`]: sections, period and chaos classification, adaptive settling, bifurcation
//!   sweeps (re-exported as [`analysis`] and [`bifurcation`]).
//! - [`stepper`]: the simulation in SI time, what the C interfaces drive; [`outputs`]: every
//!   output declared once (the record, and the FMU's rows).
//! - [`plot`]: the figures (PNG and SVG from one drawing function), shared by the CLI and
//!   the Python package.
//! - [`fmi`]: the worm-gear FMU (variable table, XML, the slave) on the generic layer of the
//!   `fmi2` crate (state machine, states, the `fmi2*` exports, the FFI toolkit);
//!   [`capi`]: the native `wg_*` API on the same toolkit. `unsafe` is allowed only in `capi`
//!   here (and in `fmi2`'s `ffi` and `ffi_toolkit`).

#![deny(unsafe_code)]
#![deny(clippy::undocumented_unsafe_blocks)]

pub mod capi;
pub mod codec;
pub mod error;
pub mod fmi;
pub mod model;
pub mod ode;
pub mod outputs;
pub mod params;
pub mod plot;
pub mod sim;
pub mod stepper;
pub mod study;
pub mod trig;

/// The library's version (every output says which produced it).
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

pub use error::{Error, Result};
pub use model::{Contact, Outputs, State, Surface, WormGearModel};
pub use params::{Formulation, Groups, PARAMETERS, Params};
pub use sim::{ContactEvent, ImpactCount, SimOptions, Simulation};
pub use study::{analysis, bifurcation};

/// The README's Rust example runs as a doctest, so that it cannot go stale.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
