//! # wormgear
//!
//! Nonlinear dynamics of a worm-gear transmission: an 8-DOF bending–torsional–axial
//! lumped-parameter model with backlash, support clearances, time-varying mesh stiffness and
//! transmission error (see docs/model.md), integrated by an adaptive
//! Dormand–Prince 5(4) solver with dense output and event location at every kink.
//!
//! - [`params`]: SI parameters, their table, validation, dimensionless groups.
//! - [`model`]: the right-hand side of both formulations, outputs, energy.
//! - [`ode`]: the integrators, generic over the right-hand side.
//! - [`sim`]: the simulation API used by the analysis tools and the FMU.

pub mod capi;
pub mod error;
pub mod fmi;
pub mod model;
pub mod ode;
pub mod params;
pub mod sim;
pub mod stepper;
pub mod study;
pub mod trig;

pub use error::{Error, Result};
pub use model::{Contact, Outputs, State, Surface, WormGearModel};
pub use params::{Formulation, Groups, PARAMETERS, Params};
pub use sim::{ContactEvent, ImpactCount, SimOptions, Simulation};
pub use study::{analysis, bifurcation};

/// The README's Rust example runs as a doctest, so that it cannot go stale.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
