//! Explicit Runge–Kutta integrators, generic over the right-hand side; nothing here knows
//! the gear.
//!
//! - [`Solver`]: adaptive Dormand–Prince 5(4) or DOP853 ([`Method`]) with per-component
//!   tolerances, dense output and event location on switching functions. A step never
//!   straddles a root of a switching function: the crossing is located on the dense output,
//!   the step is retaken to end there, and integration restarts.
//! - The pieces, one concern each: [`controller`] (step-size control, named limits),
//!   [`events`] (sides of the surfaces, the Illinois iteration, simultaneous crossings,
//!   chattering), [`dense`] (the interpolants), `dopri5` and `dop853` (the tableaux).
//! - [`rk4_fixed`] / [`dp5_fixed`] / [`dop853_fixed`]: fixed-step integrators, kept for
//!   comparison (benchmarks) and for convergence-order tests.
//!
//! The state is a `nalgebra::SVector<f64, N>` so that every buffer lives on the stack and the
//! dimension is known at compile time.

pub mod controller;
pub mod dense;
mod dop853;
mod dopri5;
pub mod events;
mod fixed;
mod solver;

pub use dense::DenseStep;
pub use events::{Direction, EventHit, EventSet, illinois};
pub use fixed::{dop853_fixed, dp5_fixed, rk4_fixed};
pub use solver::{Method, Solver, SolverOptions, SolverSnapshot, SolverStats, StepOutcome};

/// The tableaux, for tests of their order conditions.
pub mod tableaux {
    pub use super::dop853::tableau as dop853;
    pub use super::dopri5::tableau as dopri5;
}

use nalgebra::SVector;

/// A state vector of dimension `N`.
pub type Vector<const N: usize> = SVector<f64, N>;

/// An ODE `y' = f(t, y)` with optional switching functions `g_k(t, y)`.
///
/// Switching functions mark the kinks of a piecewise-smooth right-hand side (here: the
/// dead-zone corners). The integrator locates every sign change of every `g_k` and ends a
/// step exactly there.
pub trait OdeSystem<const N: usize> {
    /// Writes `f(t, y)` into `dy`.
    fn rhs(&self, t: f64, y: &Vector<N>, dy: &mut Vector<N>);

    /// Number of switching functions.
    fn event_count(&self) -> usize {
        0
    }

    /// Writes `g_k(t, y)` for `k in 0..event_count()` into `g`.
    fn event_functions(&self, _t: f64, _y: &Vector<N>, _g: &mut [f64]) {}

    /// `g_k(t, y)` alone, for the root finder. The default evaluates every function into
    /// `scratch` (length `event_count()`); override it where one is much cheaper.
    fn event_function(&self, k: usize, t: f64, y: &Vector<N>, scratch: &mut [f64]) -> f64 {
        self.event_functions(t, y, scratch);
        scratch[k]
    }

    /// Bounds on how far each switching function can move along the step `dense`:
    /// `travel[k]` ≥ |g_k(t, y(t)) − g_k(t0, y(t0))| for every t of the step. `false`: no
    /// bounds (the default), so the locator samples every step.
    fn event_travel(&self, _dense: &DenseStep<N>, _travel: &mut [f64]) -> bool {
        false
    }

    /// Why the system cannot be resolved at `(t, y)` (a state the model leaves its range at,
    /// though every component is finite and within the divergence bound), or `None`. The
    /// solver checks it at every accepted step end, as it checks the divergence bound, and
    /// ends the run there with [`Error::Diverged`](crate::error::Error::Diverged) at the last
    /// good point. The default: always resolvable.
    fn out_of_range(&self, _t: f64, _y: &Vector<N>) -> Option<String> {
        None
    }
}
