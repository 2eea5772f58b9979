//! Step-size control: the PI controller of Hairer, Nørsett & Wanner (II.4), with its limits
//! named. After a step with scaled error `err` (≤ 1 accepted) of size h the next size is
//! `h / fac` with
//!
//! ```text
//! fac = err^α / err_prev^β / SAFETY,   α = 1/(q+1) − 0.75 β,
//! ```
//!
//! clamped so that h grows by at most [`MAX_GROWTH`] and shrinks by at most [`MAX_SHRINK`]
//! per step; q is the order of the error estimate. After a rejection h may not grow.

use crate::codec::{Reader, Writer, invalid};
use crate::error::Result;
use crate::trig::{exp, ln, pow};

/// Fraction of the optimal step actually proposed.
pub const SAFETY: f64 = 0.9;
/// Largest growth of h from one step to the next.
pub const MAX_GROWTH: f64 = 10.0;
/// Largest shrink of h from one step to the next (also after a rejection).
pub const MAX_SHRINK: f64 = 5.0;
/// The previous error enters no smaller than this (so that a tiny error does not let the
/// proportional term run away).
pub const ERR_PREV_FLOOR: f64 = 1e-4;

/// Controller memory: what must be saved to continue bit for bit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerState {
    /// The previous accepted step's error (at least [`ERR_PREV_FLOOR`]).
    pub err_prev: f64,
    /// The last attempt was rejected.
    pub last_rejected: bool,
}

impl Default for ControllerState {
    fn default() -> Self {
        Self {
            err_prev: ERR_PREV_FLOOR,
            last_rejected: false,
        }
    }
}

impl ControllerState {
    pub fn write(&self, w: &mut Writer) {
        w.f64(self.err_prev);
        w.bool(self.last_rejected);
    }

    /// Reads a state [`write`](Self::write) wrote; the error must lie where an accepted
    /// step leaves it, in [`ERR_PREV_FLOOR`, 1].
    pub fn read(r: &mut Reader) -> Result<Self> {
        let s = ControllerState {
            err_prev: r.finite()?,
            last_rejected: r.bool()?,
        };
        if !(ERR_PREV_FLOOR..=1.0).contains(&s.err_prev) {
            return Err(invalid(
                "the serialized state holds an invalid step-size controller state",
            ));
        }
        Ok(s)
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct StepController {
    /// α of the formula above.
    alpha: f64,
    /// β: the weight of the previous error (0 gives the classical I controller).
    beta: f64,
    state: ControllerState,
    /// ln(err_prev), so that an accepted step costs one logarithm and one exponential.
    ln_err_prev: f64,
}

impl StepController {
    /// A controller for an error estimate of order `q` with the integral weight `beta`
    /// (0.04 for Dormand–Prince 5(4), 0 for DOP853, as Hairer recommends).
    pub fn new(q: u32, beta: f64) -> Self {
        let mut c = Self {
            alpha: 1.0 / f64::from(q + 1) - 0.75 * beta,
            beta,
            state: ControllerState::default(),
            ln_err_prev: 0.0,
        };
        c.restore(ControllerState::default());
        c
    }

    pub fn state(&self) -> ControllerState {
        self.state
    }

    /// Continues from a saved state exactly as the controller that saved it would have.
    pub fn restore(&mut self, s: ControllerState) {
        self.state = ControllerState {
            err_prev: s.err_prev.max(ERR_PREV_FLOOR),
            last_rejected: s.last_rejected,
        };
        self.ln_err_prev = ln(self.state.err_prev);
    }

    /// The step after an accepted step of size `h` with error `err` (≤ 1).
    pub fn accepted(&mut self, h: f64, err: f64) -> f64 {
        let ln_err = ln(err.max(1e-300));
        let fac =
            (exp(self.alpha * ln_err - self.beta * self.ln_err_prev) / SAFETY).clamp(1.0 / MAX_GROWTH, MAX_SHRINK);
        let mut h_new = h / fac;
        if self.state.last_rejected {
            h_new = h_new.min(h);
        }
        if err > ERR_PREV_FLOOR {
            self.state.err_prev = err;
            self.ln_err_prev = ln_err;
        } else {
            self.state.err_prev = ERR_PREV_FLOOR;
            self.ln_err_prev = ln(ERR_PREV_FLOOR);
        }
        self.state.last_rejected = false;
        h_new
    }

    /// The retry after a rejected step of size `h` with error `err` (> 1, or NaN when the
    /// trial overflowed).
    pub fn rejected(&mut self, h: f64, err: f64) -> f64 {
        self.state.last_rejected = true;
        let shrink = if err.is_finite() {
            MAX_SHRINK.min(pow(err, self.alpha) / SAFETY)
        } else {
            MAX_SHRINK
        };
        h / shrink
    }
}
