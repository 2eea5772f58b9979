//! Periodic orbits of the forced pair and their stability: shooting with the monodromy
//! matrix from the variational equations, Floquet multipliers, and pseudo-arclength
//! continuation in ω or any SI parameter, with its special points (folds, period doublings,
//! Neimark–Sacker points and grazings) refined.
//!
//! - [`variational`]: the flow map and its Jacobian through every kink.
//! - [`shooting`]: Newton's method on y(kT) − y(0) = 0, and the multipliers.
//! - [`profile`]: the extremes of the switching functions over an orbit, and its impacts.
//! - [`problem`]: one branch's unknowns (y, λ), residual and Jacobian.
//! - [`corrector`]: Newton's method for one point of a branch, and its tangent.
//! - [`special`]: the test functions of folds, period doublings, Neimark–Sacker points and
//!   grazings, and their refinement.
//! - [`branch`]: pseudo-arclength continuation of one branch with step control.
//! - [`diagram`]: the branch from a settled start and the cascade of period doublings.
//! - [`settings`]: the settings, declared once for the CLI, Python and run.toml.

pub mod branch;
pub mod corrector;
pub mod diagram;
pub mod problem;
pub mod profile;
pub mod settings;
pub mod shooting;
pub mod special;
pub mod variational;
