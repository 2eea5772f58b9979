//! One point of a branch: the pseudo-arclength corrector (Newton's method on G = 0 and one
//! more equation that fixes where along the branch the point lies), the tangent there, and
//! everything the branch files report about the orbit.

use super::problem::{Evaluation, Extended, Problem, UNKNOWNS, Unknowns};
use super::profile::{Profile, profile};
use super::variational::Matrix;
use nalgebra::{Complex, SMatrix};
use wormgear::dof::{STATE_DIM, State};
use wormgear::error::{Error, Result};

type Square = SMatrix<f64, UNKNOWNS, UNKNOWNS>;

/// Settings of the Newton corrector.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CorrectorOptions {
    /// Converged when |G|∞ ≤ tolerance · max(1, |y|∞).
    pub tolerance: f64,
    pub max_iterations: u32,
}

impl Default for CorrectorOptions {
    fn default() -> Self {
        Self {
            tolerance: 1e-9,
            max_iterations: 8,
        }
    }
}

/// A converged orbit on a branch.
#[derive(Clone, Debug)]
pub struct BranchPoint {
    /// The parameter's value.
    pub lambda: f64,
    /// (y, μ).
    pub u: Unknowns,
    /// The unit tangent of the branch here, oriented along the continuation.
    pub tangent: Unknowns,
    pub monodromy: Matrix,
    /// ∂G/∂(y, μ) here: the chord corrector of the next points holds it.
    pub jacobian: Extended,
    /// The 15 multipliers across the neutral direction, by decreasing modulus.
    pub multipliers: Vec<Complex<f64>>,
    pub profile: Profile,
    /// |G|∞ at the solution and the Newton iterations it took.
    pub residual: f64,
    pub newton_iterations: u32,
    /// |ln |Π μ| − kT · trace J|: how far the multipliers are from Liouville's formula.
    pub liouville_error: f64,
}

impl BranchPoint {
    pub fn y(&self) -> State {
        self.u.fixed_rows::<STATE_DIM>(0).into_owned()
    }

    /// Every multiplier strictly inside the unit circle.
    pub fn stable(&self) -> bool {
        self.multipliers.iter().all(|m| m.norm() < 1.0)
    }

    pub fn unstable_count(&self) -> usize {
        self.multipliers.iter().filter(|m| m.norm() > 1.0).count()
    }
}

/// The unit vector t with J t = 0 (the branch's direction), oriented so that tᵀ t_prev > 0.
pub fn tangent(ev: &Evaluation, previous: &Unknowns) -> Result<Unknowns> {
    let m = bordered(ev, previous);
    let mut e = Unknowns::zeros();
    e[STATE_DIM] = 1.0;
    let t = m
        .lu()
        .solve(&e)
        .ok_or_else(|| Error::InvalidArgument("continuation: the tangent system is singular".into()))?;
    let t = t.normalize();
    Ok(if t.dot(previous) < 0.0 { -t } else { t })
}

/// [J; cᵀ]: the Jacobian with one more row.
fn bordered(ev: &Evaluation, c: &Unknowns) -> Square {
    with_row(&ev.jacobian, c)
}

fn with_row(jacobian: &Extended, c: &Unknowns) -> Square {
    Square::from_fn(|i, j| if i < STATE_DIM { jacobian[(i, j)] } else { c[j] })
}

/// Chord iterations at the most before Newton's method takes over.
const CHORD_ITERATIONS: u32 = 12;

/// The corrector from a predictor near the branch point `near`: a chord method first, with
/// `near`'s Jacobian held (each iteration one flow of the state alone, without the
/// variational equations, which cost about ten times as much), then one full evaluation
/// at its solution, which must be converged as well. Where the chord does not contract
/// (the Jacobian changed too much: a kink of the branch), or that evaluation is not
/// converged, Newton's method takes over on the same hyperplane. Returns the chord's
/// iterations plus Newton's.
pub fn correct_near(
    problem: &Problem,
    u_pred: &Unknowns,
    c: &Unknowns,
    near: &BranchPoint,
    o: &CorrectorOptions,
) -> Result<(Unknowns, Evaluation, u32)> {
    let (u, chord_iterations, ev) = chord(problem, u_pred, c, &near.jacobian, o);
    if let Some(ev) = ev {
        return Ok((u, ev, chord_iterations));
    }
    // The chord keeps cᵀ(u − u_pred) = 0 exactly (a linear row): the same hyperplane.
    let (u, ev, it) = correct(problem, &u, c, o)?;
    Ok((u, ev, chord_iterations + it))
}

/// The chord iterations from `u_pred`: where they ended, how many, and the full evaluation
/// there when it is converged.
fn chord(
    problem: &Problem,
    u_pred: &Unknowns,
    c: &Unknowns,
    jacobian: &Extended,
    o: &CorrectorOptions,
) -> (Unknowns, u32, Option<Evaluation>) {
    let lu = with_row(jacobian, c).lu();
    let mut u = *u_pred;
    let mut last = f64::INFINITY;
    for it in 0..=CHORD_ITERATIONS {
        let converged = |r: f64, u: &Unknowns| r <= o.tolerance * u.fixed_rows::<STATE_DIM>(0).amax().max(1.0);
        let Ok(g) = problem.residual(&u) else {
            return (*u_pred, it, None);
        };
        let r = g.amax();
        if converged(r, &u) {
            let ev = problem.evaluate(&u).ok().filter(|ev| converged(ev.residual_norm(), &u));
            return (u, it, ev);
        }
        if !r.is_finite() || r > 0.5 * last || it == CHORD_ITERATIONS {
            return (if r.is_finite() && r <= last { u } else { *u_pred }, it, None);
        }
        last = r;
        let mut rhs = Unknowns::zeros();
        rhs.fixed_rows_mut::<STATE_DIM>(0).copy_from(&g);
        rhs[STATE_DIM] = c.dot(&(u - u_pred));
        let Some(delta) = lu.solve(&rhs) else {
            return (*u_pred, it, None);
        };
        u -= delta;
    }
    (*u_pred, CHORD_ITERATIONS, None)
}

/// Newton's method on [G(u); cᵀ (u − u_pred)] = 0 from `u_pred`. Returns the solution, its
/// evaluation and the iterations.
pub fn correct(
    problem: &Problem,
    u_pred: &Unknowns,
    c: &Unknowns,
    o: &CorrectorOptions,
) -> Result<(Unknowns, Evaluation, u32)> {
    let mut u = *u_pred;
    let mut last = f64::INFINITY;
    for it in 0..=o.max_iterations {
        let ev = problem.evaluate(&u)?;
        let r = ev.residual_norm();
        let y_size = u.fixed_rows::<STATE_DIM>(0).amax().max(1.0);
        if r <= o.tolerance * y_size {
            return Ok((u, ev, it));
        }
        if it == o.max_iterations || !r.is_finite() || (it >= 2 && r > 2.0 * last) {
            break;
        }
        last = r;
        let mut rhs = Unknowns::zeros();
        rhs.fixed_rows_mut::<STATE_DIM>(0).copy_from(&ev.residual);
        rhs[STATE_DIM] = c.dot(&(u - u_pred));
        let delta = bordered(&ev, c)
            .lu()
            .solve(&rhs)
            .ok_or_else(|| Error::InvalidArgument("continuation: the Newton system is singular".into()))?;
        u -= delta;
    }
    Err(Error::InvalidArgument(format!(
        "continuation: Newton's method did not converge (residual {last:.3e})"
    )))
}

/// The branch point at the solution `u` with its evaluation `ev`.
pub fn branch_point(
    problem: &Problem,
    u: Unknowns,
    ev: Evaluation,
    tangent: Unknowns,
    iterations: u32,
) -> Result<BranchPoint> {
    let lambda = problem.lambda(u[STATE_DIM]);
    let (model, duration) = problem.model(lambda)?;
    let y: State = u.fixed_rows::<STATE_DIM>(0).into_owned();
    let profile = profile(&model, &y, duration, problem.period, &problem.flow)?;
    let multipliers = ev.multipliers();
    // The neutral multiplier is exactly 1, so the product of the other 15 is det M.
    let log_product: f64 = multipliers.iter().map(|m| wormgear::trig::ln(m.norm())).sum();
    let liouville_error = (log_product - duration * model.jacobian_trace()).abs();
    Ok(BranchPoint {
        lambda,
        u,
        tangent,
        monodromy: ev.flow.jacobian,
        jacobian: ev.jacobian,
        multipliers,
        profile,
        residual: ev.residual_norm(),
        newton_iterations: iterations,
        liouville_error,
    })
}
