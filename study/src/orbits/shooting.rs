//! Periodic orbits by shooting: y(kT) − y(0) = 0 for a period-k orbit of the forced pair
//! (T = 2π/ω), solved by Newton's method with the monodromy matrix as its Jacobian.
//!
//! One direction needs care. Shifting the two rotations along their neutral direction
//! (u1, u2) ∝ (g8, −g7) changes no force (the rotations have no stiffness), so every orbit
//! is one of a family along it, the monodromy maps that direction onto itself (a multiplier
//! exactly 1), and M − I is singular. The residual is taken modulo that direction (an
//! unbalanced pair drifts along it at a constant rate, and is periodic modulo the drift), and
//! the orbit's position along it is held where the guess put it. With Q an orthonormal basis
//! of n⊥ (16 × 15) the Newton system is square: [Qᵀ (M − I); nᵀ] δ = [−Qᵀ r; 0]. The 15
//! multipliers that say something about stability are the eigenvalues of Qᵀ M Q (M maps n
//! onto itself, so it is block-triangular in the basis (n, Q)).

use super::variational::{FlowOptions, Matrix, flow};
use nalgebra::{Complex, SMatrix};
use wormgear::dof::{STATE_DIM, State};
use wormgear::error::{Error, Result};
use wormgear::model::WormGearModel;
use wormgear::params::Params;

/// A periodic orbit of `period` forcing periods at the mesh frequency `omega`.
#[derive(Clone, Debug)]
pub struct Orbit {
    pub omega: f64,
    /// k: the orbit closes after k forcing periods.
    pub period: u32,
    /// The state at the section τ = 0 (mod kT).
    pub y0: State,
    /// The monodromy ∂y(kT)/∂y(0).
    pub monodromy: Matrix,
    /// The 15 Floquet multipliers across the neutral direction, by decreasing modulus.
    pub multipliers: Vec<Complex<f64>>,
    /// The residual |Qᵀ (y(kT) − y0)|∞ of the last iterate.
    pub residual: f64,
    pub newton_iterations: u32,
}

impl Orbit {
    /// Stable: every multiplier strictly inside the unit circle.
    pub fn stable(&self) -> bool {
        self.multipliers.iter().all(|m| m.norm() < 1.0)
    }

    /// Multipliers outside the unit circle.
    pub fn unstable_count(&self) -> usize {
        self.multipliers.iter().filter(|m| m.norm() > 1.0).count()
    }
}

/// Settings of the Newton iteration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShootingOptions {
    pub flow: FlowOptions,
    /// Converged when |Qᵀ r|∞ ≤ tolerance · max(1, |y0|∞).
    pub tolerance: f64,
    pub max_iterations: u32,
}

impl Default for ShootingOptions {
    fn default() -> Self {
        Self {
            flow: FlowOptions::default(),
            tolerance: 1e-9,
            max_iterations: 25,
        }
    }
}

/// 16 × 15: a basis of the complement of the neutral direction.
pub type Basis = SMatrix<f64, STATE_DIM, { STATE_DIM - 1 }>;

/// An orthonormal basis of n⊥ (16 × 15), from the Householder reflection that maps n onto
/// the first axis.
pub fn complement_basis(n: &State) -> Basis {
    let mut v = *n;
    let sign = if v[0] >= 0.0 { 1.0 } else { -1.0 };
    v[0] += sign;
    let h = Matrix::identity() - v * v.transpose() * (2.0 / v.norm_squared());
    // H n = −sign e1: the other columns of H span n⊥.
    Basis::from_fn(|i, j| h[(i, j + 1)])
}

/// The 15 nontrivial multipliers of a monodromy with the neutral direction `n`, by
/// decreasing modulus.
pub fn multipliers(monodromy: &Matrix, n: &State) -> Vec<Complex<f64>> {
    let q = complement_basis(n);
    let reduced = q.transpose() * monodromy * q;
    let mut m: Vec<Complex<f64>> = reduced.complex_eigenvalues().iter().copied().collect();
    m.sort_by(|a, b| {
        b.norm()
            .total_cmp(&a.norm())
            .then(b.re.total_cmp(&a.re))
            .then(b.im.total_cmp(&a.im))
    });
    m
}

/// The Newton matrix [Qᵀ A; nᵀ] (16 × 16) of a residual whose Jacobian is `a`.
pub fn bordered(q: &Basis, n: &State, a: &Matrix) -> Matrix {
    let top = q.transpose() * a;
    Matrix::from_fn(|i, j| if i < STATE_DIM - 1 { top[(i, j)] } else { n[j] })
}

/// The residual [Qᵀ r; 0] of the Newton system.
pub fn bordered_residual(q: &Basis, r: &State) -> State {
    let top = q.transpose() * r;
    State::from_fn(|i, _| if i < STATE_DIM - 1 { top[i] } else { 0.0 })
}

/// Solves `m δ = rhs` (LU with partial pivoting), or says that `m` is singular.
pub fn solve(m: &Matrix, rhs: &State) -> Result<State> {
    m.lu()
        .solve(rhs)
        .ok_or_else(|| Error::InvalidArgument("shooting: the Newton matrix is singular".into()))
}

/// The model of `params` at `omega` (prescribed-frequency mode).
pub fn model_at(params: &Params, omega: f64) -> Result<WormGearModel> {
    let mut p = params.clone();
    p.set_omega(omega)?;
    WormGearModel::new(&p)
}

/// Finds the period-`period` orbit at `omega` near `guess` by Newton's method.
pub fn shoot(params: &Params, omega: f64, period: u32, guess: &State, o: &ShootingOptions) -> Result<Orbit> {
    if period == 0 {
        return Err(Error::InvalidOption {
            field: "period",
            reason: "must be >= 1".into(),
        });
    }
    let model = model_at(params, omega)?;
    let duration = f64::from(period) * std::f64::consts::TAU / omega;
    let n = model.neutral_rotation();
    let q = complement_basis(&n);
    let mut y = *guess;
    let mut last = f64::INFINITY;
    for it in 0..=o.max_iterations {
        let f = flow(&model, 0.0, &y, duration, &o.flow)?;
        let r = f.end - y;
        let residual = (q.transpose() * r).amax();
        if residual <= o.tolerance * y.amax().max(1.0) {
            return Ok(Orbit {
                omega,
                period,
                y0: y,
                multipliers: multipliers(&f.jacobian, &n),
                monodromy: f.jacobian,
                residual,
                newton_iterations: it,
            });
        }
        if it == o.max_iterations || !residual.is_finite() || (it > 3 && residual > 10.0 * last) {
            break;
        }
        last = residual;
        let m = bordered(&q, &n, &(f.jacobian - Matrix::identity()));
        y -= solve(&m, &bordered_residual(&q, &r))?;
    }
    Err(Error::InvalidArgument(format!(
        "shooting: no period-{period} orbit found at omega = {omega} from this guess (residual {last:.3e} after {} iterations)",
        o.max_iterations
    )))
}
