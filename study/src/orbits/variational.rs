//! The flow map of the forced pair with its Jacobian, the monodromy matrix, from the
//! variational equations integrated with the state: Φ' = J(τ) Φ, Φ(0) = I, through every
//! kink with the state's own event location (the switching functions are the state's).
//!
//! The field is continuous across every switching surface (the dead zones are continuous,
//! only their slope jumps), so the saltation matrix of a crossing is the identity: Φ needs no
//! correction at an event (docs/model.md, section 9). What it needs is the right slope on
//! each side: every step is taken with the sides the event locator holds at its start (a
//! step never spans a crossing: the solver retakes it to end there), and after a crossing
//! the first stage of the next step is recomputed on the side just entered.

use nalgebra::SMatrix;
use std::cell::Cell;
use wormgear::analysis::{integrate_observed, integrate_to};
use wormgear::dof::{STATE_DIM, State};
use wormgear::error::{Error, Result};
use wormgear::model::{Jacobian, Sides, WormGearModel};
use wormgear::ode::{Method, OdeSystem, Solver, SolverOptions, Vector};
use wormgear::params::Excitation;

/// The state and the 16 columns of Φ.
pub const AUGMENTED: usize = STATE_DIM + STATE_DIM * STATE_DIM;

/// A 16 × 16 matrix: the monodromy and its kin.
pub type Matrix = SMatrix<f64, STATE_DIM, STATE_DIM>;

/// Where the variational equations take ∂f/∂y from: the model's own Jacobian, or (in the
/// tests that check that a wrong one is caught) a modified one.
pub trait JacobianSource {
    fn jacobian(&self, model: &WormGearModel, tau: f64, sides: Sides) -> Jacobian;

    /// `out = J Φ` (column-major 16 × 16 slices): by default the full product.
    fn product(&self, model: &WormGearModel, tau: f64, sides: Sides, phi: &[f64], out: &mut [f64]) {
        let p = self.jacobian(model, tau, sides) * Matrix::from_column_slice(phi);
        out.copy_from_slice(p.as_slice());
    }
}

/// The model's Jacobian.
pub struct ModelJacobian;

impl JacobianSource for ModelJacobian {
    fn jacobian(&self, model: &WormGearModel, tau: f64, sides: Sides) -> Jacobian {
        model
            .jacobian(tau, sides)
            .expect("checked by flow(): the prescribed-frequency mode")
    }

    fn product(&self, model: &WormGearModel, tau: f64, sides: Sides, phi: &[f64], out: &mut [f64]) {
        model
            .jacobian_product(tau, sides, phi, out)
            .expect("checked by flow(): the prescribed-frequency mode");
    }
}

/// The state with its variational equations, on the sides `sides`.
struct Variational<'a, J: JacobianSource> {
    model: &'a WormGearModel,
    jacobian: &'a J,
    sides: Cell<Sides>,
}

fn state_of(x: &Vector<AUGMENTED>) -> State {
    x.fixed_rows::<STATE_DIM>(0).into_owned()
}

fn phi_of(x: &Vector<AUGMENTED>) -> Matrix {
    Matrix::from_fn(|i, c| x[STATE_DIM * (c + 1) + i])
}

impl<J: JacobianSource> OdeSystem<AUGMENTED> for Variational<'_, J> {
    fn rhs(&self, t: f64, x: &Vector<AUGMENTED>, dx: &mut Vector<AUGMENTED>) {
        let y = state_of(x);
        let mut f = State::zeros();
        self.model.rhs(t, &y, &mut f);
        dx.fixed_rows_mut::<STATE_DIM>(0).copy_from(&f);
        // Φ is stored column by column after the state: the slices are the matrices.
        let (_, phi) = x.as_slice().split_at(STATE_DIM);
        let (_, d_phi) = dx.as_mut_slice().split_at_mut(STATE_DIM);
        self.jacobian.product(self.model, t, self.sides.get(), phi, d_phi);
    }

    fn event_count(&self) -> usize {
        self.model.event_count()
    }

    fn event_functions(&self, t: f64, x: &Vector<AUGMENTED>, g: &mut [f64]) {
        self.model.event_functions(t, &state_of(x), g);
    }

    fn event_function(&self, k: usize, t: f64, x: &Vector<AUGMENTED>, scratch: &mut [f64]) -> f64 {
        self.model.event_function(k, t, &state_of(x), scratch)
    }
}

/// The flow over one interval: where it ends and its Jacobian.
#[derive(Clone, Debug)]
pub struct Flow {
    pub end: State,
    /// ∂y(t0 + duration)/∂y(t0).
    pub jacobian: Matrix,
}

/// Tolerances of the flow (Φ's with the state's, so that Φ is as accurate as the
/// trajectory), the method and the step budget.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlowOptions {
    pub rtol: f64,
    pub atol: f64,
    pub method: Method,
    pub max_steps: u64,
}

impl Default for FlowOptions {
    fn default() -> Self {
        Self {
            rtol: 1e-10,
            atol: 1e-12,
            method: Method::Dop853,
            max_steps: 2_000_000,
        }
    }
}

fn options<const N: usize>(o: &FlowOptions) -> SolverOptions<N> {
    SolverOptions::<N>::uniform(o.rtol, o.atol).with_method(o.method)
}

/// Integrates the state and Φ from `(t0, y0)` over `duration` with the model's Jacobian.
pub fn flow(model: &WormGearModel, t0: f64, y0: &State, duration: f64, o: &FlowOptions) -> Result<Flow> {
    flow_with(model, &ModelJacobian, t0, y0, duration, o)
}

/// [`flow`] with the Jacobian taken from `jacobian`.
pub fn flow_with<J: JacobianSource>(
    model: &WormGearModel,
    jacobian: &J,
    t0: f64,
    y0: &State,
    duration: f64,
    o: &FlowOptions,
) -> Result<Flow> {
    if model.excitation() != Excitation::PrescribedFrequency {
        return Err(Error::InvalidOption {
            field: "excitation",
            reason: "periodic orbits are computed in the prescribed-frequency mode".into(),
        });
    }
    let mut x0 = Vector::<AUGMENTED>::zeros();
    x0.fixed_rows_mut::<STATE_DIM>(0).copy_from(y0);
    for c in 0..STATE_DIM {
        x0[STATE_DIM * (c + 1) + c] = 1.0;
    }
    let sys = Variational {
        model,
        jacobian,
        sides: Cell::new(model.sides(t0, y0)),
    };
    let mut solver = Solver::new(&sys, t0, x0, options(o))?;
    // The sides the locator read at the start, and from then on the ones it switched to.
    sys.sides.set(Sides::from_signs(solver.event_signs()));
    solver.evaluate_point(&sys);
    integrate_observed(&sys, &mut solver, t0 + duration, o.max_steps, |solver, outcome| {
        if outcome.events.is_some() {
            sys.sides.set(Sides::from_signs(solver.event_signs()));
            solver.evaluate_point(&sys);
        }
        Ok(())
    })?;
    let x = solver.y();
    Ok(Flow {
        end: state_of(x),
        jacobian: phi_of(x),
    })
}

/// The state alone from `(t0, y0)` over `duration`, with the same method and tolerances.
pub fn flow_state(model: &WormGearModel, t0: f64, y0: &State, duration: f64, o: &FlowOptions) -> Result<State> {
    let mut solver = Solver::new(model, t0, *y0, options(o))?;
    integrate_to(model, &mut solver, t0 + duration, o.max_steps)?;
    Ok(*solver.y())
}
