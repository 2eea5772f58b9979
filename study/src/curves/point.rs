//! One point of a curve: the corrector (the defining system and one more equation that fixes
//! where along the curve the point lies), the curve's tangent there, and what the files and
//! the codimension-two tests need of the orbit.
//!
//! The corrector is a chord method first, with the last point's Jacobian held: each
//! iteration costs one flow with its monodromy (a fold's σ needs M), where the full
//! Jacobian costs seven. One full evaluation at its solution must be converged as well;
//! where it is not, or the chord does not contract (a kink: the orbit starts or stops
//! touching a surface), Newton's method takes over on the same hyperplane.

use super::system::{Border, EQUATIONS, Evaluation, Jacobian, System, UNKNOWNS, Unknowns};
use crate::orbits::corrector::CorrectorOptions;
use crate::orbits::profile::Profile;
use crate::orbits::shooting::multipliers;
use crate::orbits::variational::Matrix;
use nalgebra::{Complex, SMatrix};
use wormgear::dof::{STATE_DIM, State};
use wormgear::error::{Error, Result};

type Square = SMatrix<f64, UNKNOWNS, UNKNOWNS>;

/// A converged point of a curve.
#[derive(Clone, Debug)]
pub struct CurvePoint {
    /// (y, x / s_x, p / s_y).
    pub z: Unknowns,
    /// The two axes' values.
    pub x: f64,
    pub y: f64,
    /// The unit tangent of the curve in z, oriented along the continuation.
    pub tangent: Unknowns,
    /// ∂F/∂z here: the chord iterations of the next point hold it.
    pub jacobian: Jacobian,
    /// The border the point was solved with, and the one the next point is solved with.
    pub border: Option<Border>,
    pub next_border: Option<Border>,
    pub monodromy: Matrix,
    /// The 15 multipliers across the neutral direction, by decreasing modulus.
    pub multipliers: Vec<Complex<f64>>,
    pub profile: Profile,
    /// |G|∞ and |ψ| at the solution.
    pub residual: f64,
    pub test_residual: f64,
    pub newton_iterations: u32,
}

impl CurvePoint {
    pub fn state(&self) -> State {
        self.z.fixed_rows::<STATE_DIM>(0).into_owned()
    }
}

fn with_row(j: &Jacobian, c: &Unknowns) -> Square {
    Square::from_fn(|i, k| if i < EQUATIONS { j[(i, k)] } else { c[k] })
}

/// The unit vector t with J t = 0, oriented so that tᵀ t_prev > 0.
pub fn tangent(j: &Jacobian, previous: &Unknowns) -> Result<Unknowns> {
    let mut e = Unknowns::zeros();
    e[EQUATIONS] = 1.0;
    let t = with_row(j, previous)
        .lu()
        .solve(&e)
        .ok_or_else(|| Error::InvalidArgument("curves: the tangent system is singular".into()))?
        .normalize();
    Ok(if t.dot(previous) < 0.0 { -t } else { t })
}

fn converged(o: &CorrectorOptions, r: f64, z: &Unknowns) -> bool {
    r <= o.tolerance * z.fixed_rows::<STATE_DIM>(0).amax().max(1.0)
}

/// The right-hand side of the bordered Newton system: F, then the hyperplane's residual.
fn bordered_rhs(f: &nalgebra::SVector<f64, EQUATIONS>, c: &Unknowns, z: &Unknowns, z_pred: &Unknowns) -> Unknowns {
    Unknowns::from_fn(|i, _| if i < EQUATIONS { f[i] } else { c.dot(&(z - z_pred)) })
}

/// Chord iterations at the most before Newton's method takes over.
const CHORD_ITERATIONS: u32 = 10;

/// The corrector from `z_pred` on the hyperplane cᵀ (z − z_pred) = 0, near the point
/// `near` (whose Jacobian the chord holds, and whose next border it solves with). Returns
/// the solution, its full evaluation and the iterations.
pub fn correct_near(
    system: &System,
    z_pred: &Unknowns,
    c: &Unknowns,
    near: &CurvePoint,
    o: &CorrectorOptions,
) -> Result<(Unknowns, Evaluation, u32)> {
    let border = near.next_border.as_ref();
    let lu = with_row(&near.jacobian, c).lu();
    let mut z = *z_pred;
    let mut last = f64::INFINITY;
    let mut chord = 0;
    while chord <= CHORD_ITERATIONS {
        let Ok(f) = system.residual(&z, border) else {
            z = *z_pred;
            break;
        };
        let r = f.amax();
        if converged(o, r, &z) {
            if let Ok(ev) = system.evaluate(&z, border)
                && converged(o, ev.f.amax(), &z)
            {
                return Ok((z, ev, chord));
            }
            break;
        }
        if !r.is_finite() || r > 0.5 * last {
            break;
        }
        last = r;
        let Some(delta) = lu.solve(&bordered_rhs(&f, c, &z, z_pred)) else {
            break;
        };
        z -= delta;
        chord += 1;
    }
    let (z, ev, it) = correct(system, &z, z_pred, c, border, o)?;
    Ok((z, ev, chord + it))
}

/// Newton's method on [F(z); cᵀ (z − z_pred)] = 0 from `z0`.
pub fn correct(
    system: &System,
    z0: &Unknowns,
    z_pred: &Unknowns,
    c: &Unknowns,
    border: Option<&Border>,
    o: &CorrectorOptions,
) -> Result<(Unknowns, Evaluation, u32)> {
    let mut z = *z0;
    let mut last = f64::INFINITY;
    for it in 0..=o.max_iterations {
        let ev = system.evaluate(&z, border)?;
        let r = ev.f.amax();
        if converged(o, r, &z) {
            return Ok((z, ev, it));
        }
        if it == o.max_iterations || !r.is_finite() || (it >= 2 && r > 2.0 * last) {
            break;
        }
        last = r;
        let delta = with_row(&ev.jacobian, c)
            .lu()
            .solve(&bordered_rhs(&ev.f, c, &z, z_pred))
            .ok_or_else(|| Error::InvalidArgument("curves: the Newton system is singular".into()))?;
        z -= delta;
    }
    Err(Error::InvalidArgument(format!(
        "curves: Newton's method did not converge (residual {last:.3e})"
    )))
}

/// The curve's point at the solution `z` with its evaluation `ev` (solved with `border`).
pub fn curve_point(
    system: &System,
    z: Unknowns,
    ev: Evaluation,
    tangent: Unknowns,
    (border, iterations): (Option<Border>, u32),
) -> Result<CurvePoint> {
    let (_, x, y) = system.split(&z);
    let profile = super::system::profile_at(system, &z)?;
    // The next point is solved with this one's null vectors as its border. σ's gradient
    // with that border is this one's over |v| |w| (v and w are the null vectors scaled by
    // the old border's products with them), so the chord's held Jacobian is rescaled to
    // the function it will solve.
    let mut jacobian = ev.jacobian;
    let next_border = match &ev.null {
        Some((v, w)) => match Border::from_null(v, w) {
            Some(b) => {
                let scale = 1.0 / (v.norm() * w.norm());
                for j in 0..UNKNOWNS {
                    jacobian[(STATE_DIM, j)] *= scale;
                }
                Some(b)
            }
            None => border.clone(),
        },
        None => None,
    };
    let g: State = ev.f.fixed_rows::<STATE_DIM>(0).into_owned();
    Ok(CurvePoint {
        z,
        x,
        y,
        tangent,
        multipliers: multipliers(&ev.monodromy, &ev.neutral),
        monodromy: ev.monodromy,
        jacobian,
        border,
        next_border,
        profile,
        residual: g.amax(),
        test_residual: ev.f[STATE_DIM].abs(),
        newton_iterations: iterations,
    })
}
