//! The defining system of a curve of special points in a plane: the periodic orbit and one
//! more equation that holds it at its special point, solved for the section state y and
//! both axes of the plane.
//!
//! Unknowns z = (y, x / s_x, p / s_y) ∈ R¹⁸ (each axis scaled by its range, [`super::plane`]);
//! equations F = [G(y; x, p); ψ(y; x, p)] ∈ R¹⁷, with G the periodicity residual of
//! [`crate::orbits::problem`] (across the neutral rotation, and its gauge) and ψ the test
//! function of the special point. Pseudo-arclength in z adds the eighteenth.
//!
//! - **Fold (LP) and period doubling (PD)**: minimally augmented. With Q a basis of n⊥ and
//!   B = QᵀMQ ∓ I (the 15 × 15 monodromy across the neutral direction, less 1 for a fold,
//!   plus 1 for a doubling), σ solves [B b; cᵀ 0] [v; σ] = [0; 1] and vanishes exactly where
//!   B is singular (a multiplier at +1 or −1), with a bordered matrix that stays regular
//!   there. The bordering vectors b and c are the last point's left and right null
//!   vectors (BifurcationKit's and MatCont's choice). Its gradient is σ_z = −wᵀ B_z v, w
//!   from the transposed system; in y that is −(Qw)ᵀ ∂(M Qv)/∂y, and since the flow's
//!   second derivative is symmetric, ∂(M ṽ)/∂y_j is column j of the derivative of M along
//!   ṽ = Qv: two monodromies, at y ± εṽ, give all sixteen (a flow is smooth in y wherever
//!   its sequence of contacts is the same, the field being continuous across every
//!   surface). In the two axes: central differences.
//! - **Grazing (GR)**: ψ is the extreme of the switching function over the orbit (its
//!   minimum or maximum, [`crate::orbits::profile`]), which is zero where the orbit touches
//!   the surface. Its gradient in y is Φ(τ*)ᵀ ∇g at the extreme's τ* (the envelope
//!   theorem: the extreme's own shift adds nothing to first order), Φ(τ*) from the
//!   variational equations up to τ*; in the two axes central differences of the profile.
//!
//! - **Torus (NS)**: ψ = |μ|² − 1 for the complex multiplier μ of B = QᵀMQ nearest the unit
//!   circle (its pair's upper one). Its gradient is 2 Re(μ̄ ∂μ), ∂μ = aᵀ ∂B v / aᵀv with v
//!   and a the right and left eigenvectors (inverse iteration); in y the same symmetric
//!   trick as a fold's, along the real and the imaginary part of Qv: four monodromies.

use super::plane::{Plane, Side};
use crate::orbits::profile::{Profile, profile};
use crate::orbits::shooting::{Basis, complement_basis};
use crate::orbits::special::Kind;
use crate::orbits::variational::{Flow, FlowOptions, Matrix, flow};
use nalgebra::{Complex, SMatrix, SVector};
use wormgear::dof::{STATE_DIM, State};
use wormgear::error::{Error, Result};
use wormgear::model::{EVENT_COUNT, WormGearModel};
use wormgear::ode::OdeSystem;
use wormgear::params::Params;

/// Unknowns: y (16), then x and y of the plane, scaled.
pub const UNKNOWNS: usize = STATE_DIM + 2;
pub type Unknowns = SVector<f64, UNKNOWNS>;
/// Equations: G (16), then ψ.
pub const EQUATIONS: usize = STATE_DIM + 1;
pub type Equations = SVector<f64, EQUATIONS>;
/// ∂F/∂z: 17 × 18.
pub type Jacobian = SMatrix<f64, EQUATIONS, UNKNOWNS>;

/// The monodromy across the neutral direction: 15 × 15.
const REDUCED: usize = STATE_DIM - 1;
pub type ReducedVector = SVector<f64, REDUCED>;
type Reduced = SMatrix<f64, REDUCED, REDUCED>;

/// The index of an axis in the unknowns.
pub fn index(side: Side) -> usize {
    STATE_DIM + side.index()
}

/// The bordering vectors of a fold's or a doubling's σ.
#[derive(Clone, Debug, PartialEq)]
pub struct Border {
    pub b: ReducedVector,
    pub c: ReducedVector,
}

impl Border {
    /// The left and right singular vectors of the smallest singular value of B: the
    /// null vectors where B is singular, and the best start near it.
    fn of(b: &Reduced) -> Result<Self> {
        let svd = b.svd(true, true);
        let (Some(u), Some(v_t)) = (svd.u, svd.v_t) else {
            return Err(Error::InvalidArgument("curves: the SVD of the monodromy failed".into()));
        };
        let i = svd.singular_values.imin();
        Ok(Self {
            b: u.column(i).into_owned(),
            c: v_t.row(i).transpose(),
        })
    }

    /// The next point's border: this one's null vectors, normalised.
    pub fn from_null(v: &ReducedVector, w: &ReducedVector) -> Option<Self> {
        let (nv, nw) = (v.norm(), w.norm());
        (nv > 0.0 && nw > 0.0 && nv.is_finite() && nw.is_finite()).then(|| Self { b: w / nw, c: v / nv })
    }
}

/// A curve's defining system: `kind` of the orbits of `period` forcing periods of
/// `params`, over `plane`.
#[derive(Clone, Debug)]
pub struct System {
    pub params: Params,
    pub plane: Plane,
    pub kind: Kind,
    pub period: u32,
    pub flow: FlowOptions,
    /// The gauge along the neutral rotation: nᵀ y = gauge.
    pub gauge: f64,
}

/// What one evaluation of the system gives.
#[derive(Clone, Debug)]
pub struct Evaluation {
    pub f: Equations,
    pub jacobian: Jacobian,
    pub monodromy: Matrix,
    pub neutral: State,
    /// σ's null vectors (v, w) for a fold or a doubling: the next border.
    pub null: Option<(ReducedVector, ReducedVector)>,
}

/// The system at one (y, x, p): G, ψ, and what the gradients need.
struct Local {
    g: State,
    psi: f64,
    flow: Option<Flow>,
    model: WormGearModel,
    null: Option<(ReducedVector, ReducedVector)>,
    /// A grazing's τ* (where the extreme is).
    extreme_at: f64,
    /// A torus's critical multiplier μ, its right eigenvector v and its left one a (aᵀB = μaᵀ).
    torus: Option<Torus>,
}

/// The critical pair's data of a torus (NS) point's test function.
#[derive(Clone, Debug)]
struct Torus {
    mu: Complex<f64>,
    v: SVector<Complex<f64>, REDUCED>,
    a: SVector<Complex<f64>, REDUCED>,
}

/// A step of the central differences in the axes, in scaled units: far above the flow's
/// tolerance and far below a curve's curvature.
const AXIS_STEP: f64 = 1e-5;

/// The step along ṽ of σ's second derivative, relative to the state's size.
const STATE_STEP: f64 = 1e-5;

impl System {
    /// The system of `kind` at `period`, checked (a collapse is followed as its parent's doubling).
    pub fn new(params: Params, plane: Plane, kind: Kind, period: u32, flow: FlowOptions) -> Result<Self> {
        match kind {
            Kind::Fold | Kind::PeriodDoubling | Kind::Grazing { .. } | Kind::NeimarkSacker => {}
            Kind::Collapse => {
                return Err(Error::InvalidArgument(
                    "curves: a collapse is its parent's period doubling, followed as that".into(),
                ));
            }
        }
        if period == 0 {
            return Err(Error::InvalidOption {
                field: "period",
                reason: "must be >= 1".into(),
            });
        }
        Ok(Self {
            params,
            plane,
            kind,
            period,
            flow,
            gauge: 0.0,
        })
    }

    /// The state and the two axes' values (unscaled) of `z`.
    pub fn split(&self, z: &Unknowns) -> (State, f64, f64) {
        let y: State = z.fixed_rows::<STATE_DIM>(0).into_owned();
        (
            y,
            z[index(Side::X)] * self.plane.scale(Side::X),
            z[index(Side::Y)] * self.plane.scale(Side::Y),
        )
    }

    /// The unknowns of (y, x, p).
    pub fn join(&self, y: &State, x: f64, p: f64) -> Unknowns {
        let mut z = Unknowns::zeros();
        z.fixed_rows_mut::<STATE_DIM>(0).copy_from(y);
        z[index(Side::X)] = x / self.plane.scale(Side::X);
        z[index(Side::Y)] = p / self.plane.scale(Side::Y);
        z
    }

    /// The model and the orbit's duration at (x, p).
    pub fn model(&self, x: f64, p: f64) -> Result<(WormGearModel, f64)> {
        let (params, omega) = self.plane.apply(&self.params, x, p)?;
        let model = WormGearModel::new(&params)?;
        Ok((model, f64::from(self.period) * std::f64::consts::TAU / omega))
    }

    /// G from the end of the orbit's flow.
    fn periodicity(&self, q: &Basis, n: &State, end: &State, y: &State) -> State {
        let top = q.transpose() * (end - y);
        State::from_fn(|i, _| if i < REDUCED { top[i] } else { n.dot(y) - self.gauge })
    }

    /// B = QᵀMQ ∓ I of a fold (−) or a doubling (+).
    fn reduced(&self, q: &Basis, m: &Matrix) -> Reduced {
        let shift = if self.kind == Kind::Fold { -1.0 } else { 1.0 };
        q.transpose() * m * q + Reduced::identity() * shift
    }

    /// The initial border at the monodromy `m` (neutral direction `n`), for a fold or a
    /// doubling.
    pub fn border_at(&self, m: &Matrix, n: &State) -> Result<Option<Border>> {
        match self.kind {
            Kind::Fold | Kind::PeriodDoubling => Ok(Some(Border::of(&self.reduced(&complement_basis(n), m))?)),
            _ => Ok(None),
        }
    }

    fn local(&self, y: &State, x: f64, p: f64, border: Option<&Border>) -> Result<Local> {
        let (model, duration) = self.model(x, p)?;
        let n = model.neutral_rotation();
        let q = complement_basis(&n);
        match self.kind {
            Kind::Grazing { surface, max } => {
                let pr = profile(&model, y, duration, self.period, &self.flow)?;
                let e = if max { pr.g_max[surface] } else { pr.g_min[surface] };
                Ok(Local {
                    g: self.periodicity(&q, &n, &pr.end, y),
                    psi: e.value,
                    flow: None,
                    model,
                    null: None,
                    extreme_at: e.tau,
                    torus: None,
                })
            }
            Kind::NeimarkSacker => {
                let f = flow(&model, 0.0, y, duration, &self.flow)?;
                let t = critical_pair(&(q.transpose() * f.jacobian * q))?;
                Ok(Local {
                    g: self.periodicity(&q, &n, &f.end, y),
                    psi: t.mu.norm_sqr() - 1.0,
                    flow: Some(f),
                    model,
                    null: None,
                    extreme_at: 0.0,
                    torus: Some(t),
                })
            }
            _ => {
                let border = border.ok_or_else(|| Error::InvalidArgument("curves: a fold needs its border".into()))?;
                let f = flow(&model, 0.0, y, duration, &self.flow)?;
                let (psi, v, w) = sigma(&self.reduced(&q, &f.jacobian), border)?;
                Ok(Local {
                    g: self.periodicity(&q, &n, &f.end, y),
                    psi,
                    flow: Some(f),
                    model,
                    null: Some((v, w)),
                    extreme_at: 0.0,
                    torus: None,
                })
            }
        }
    }

    fn stack(g: &State, psi: f64) -> Equations {
        Equations::from_fn(|i, _| if i < STATE_DIM { g[i] } else { psi })
    }

    /// F at `z` alone (for the chord iterations).
    pub fn residual(&self, z: &Unknowns, border: Option<&Border>) -> Result<Equations> {
        let (y, x, p) = self.split(z);
        let l = self.local(&y, x, p, border)?;
        Ok(Self::stack(&l.g, l.psi))
    }

    /// F and ∂F/∂z at `z`.
    pub fn evaluate(&self, z: &Unknowns, border: Option<&Border>) -> Result<Evaluation> {
        let (y, x, p) = self.split(z);
        let base = self.local(&y, x, p, border)?;
        let n = base.model.neutral_rotation();
        let q = complement_basis(&n);
        let (model, duration) = self.model(x, p)?;
        let monodromy = match &base.flow {
            Some(f) => f.jacobian,
            None => flow(&model, 0.0, &y, duration, &self.flow)?.jacobian,
        };
        // The gradient's flows and the axes' differences are independent: side by side
        // (the same numbers on any number of threads).
        let axis = |side: Side| -> Result<Equations> {
            let h = AXIS_STEP * self.plane.scale(side);
            let at = |d: f64| match side {
                Side::X => self.local(&y, x + d, p, border),
                Side::Y => self.local(&y, x, p + d, border),
            };
            let (plus, minus) = rayon::join(|| at(h), || at(-h));
            let (plus, minus) = (plus?, minus?);
            Ok((Self::stack(&plus.g, plus.psi) - Self::stack(&minus.g, minus.psi)) / (2.0 * AXIS_STEP))
        };
        // What the gradient needs of the point (the model, which is not Sync, stays here).
        let critical = (base.extreme_at, base.null, base.torus.clone());
        let (psi_y, (dx, dy)) = rayon::join(
            || self.test_gradient(&y, (x, p), &critical, &q),
            || rayon::join(|| axis(Side::X), || axis(Side::Y)),
        );
        let psi_y = psi_y?;
        let mut jacobian = Jacobian::zeros();
        let a = q.transpose() * (monodromy - Matrix::identity());
        for j in 0..STATE_DIM {
            for i in 0..REDUCED {
                jacobian[(i, j)] = a[(i, j)];
            }
            jacobian[(REDUCED, j)] = n[j];
            jacobian[(STATE_DIM, j)] = psi_y[j];
        }
        jacobian.set_column(index(Side::X), &dx?);
        jacobian.set_column(index(Side::Y), &dy?);
        Ok(Evaluation {
            f: Self::stack(&base.g, base.psi),
            jacobian,
            monodromy,
            neutral: n,
            null: base.null,
        })
    }

    /// ∂ψ/∂y at the point whose local evaluation gave `critical`: a grazing's τ*, a fold's
    /// or a doubling's null vectors, a torus's critical pair.
    fn test_gradient(
        &self,
        y: &State,
        (x, p): (f64, f64),
        critical: &(f64, Option<(ReducedVector, ReducedVector)>, Option<Torus>),
        q: &Basis,
    ) -> Result<State> {
        let (model, duration) = self.model(x, p)?;
        match self.kind {
            Kind::Grazing { surface, .. } => {
                let tau = critical.0;
                let at = flow(&model, 0.0, y, tau, &self.flow)?;
                let grad = event_gradient(&model, surface, tau, &at.end);
                Ok(at.jacobian.transpose() * grad)
            }
            Kind::NeimarkSacker => {
                // ψ = |μ|² − 1, ∂μ = aᵀ ∂B v / aᵀv with ∂B = Qᵀ ∂M Q; ∂(M ṽ)/∂y_j for the
                // complex ṽ = Qv is column j of the derivative of M along Re ṽ, plus i times
                // along Im ṽ: four monodromies.
                let t = critical.2.as_ref().expect("a torus's local evaluation has its pair");
                let (vt, at) = (q.map(Complex::from) * t.v, q.map(Complex::from) * t.a);
                let along = |dir: &State| -> Result<Matrix> {
                    let eps = STATE_STEP * y.amax().max(1.0) / dir.amax().max(f64::MIN_POSITIVE);
                    let m_at = |d: f64| flow(&model, 0.0, &(y + dir * d), duration, &self.flow).map(|f| f.jacobian);
                    Ok((m_at(eps)? - m_at(-eps)?) / (2.0 * eps))
                };
                let (re, im) = (vt.map(|c| c.re), vt.map(|c| c.im));
                let (d_re, d_im) = (along(&re)?, along(&im)?);
                let scale = t.a.dot(&t.v);
                Ok(State::from_fn(|j, _| {
                    let column =
                        SVector::<Complex<f64>, STATE_DIM>::from_fn(|i, _| Complex::new(d_re[(i, j)], d_im[(i, j)]));
                    let dmu = at.dot(&column) / scale;
                    2.0 * (t.mu.conj() * dmu).re
                }))
            }
            _ => {
                let (v, w) = critical.1.expect("a fold's local evaluation has its null vectors");
                let (vt, wt) = (q * v, q * w);
                let eps = STATE_STEP * y.amax().max(1.0) / vt.amax().max(f64::MIN_POSITIVE);
                let m_at = |d: f64| flow(&model, 0.0, &(y + vt * d), duration, &self.flow).map(|f| f.jacobian);
                let dm = (m_at(eps)? - m_at(-eps)?) / (2.0 * eps);
                Ok(-(dm.transpose() * wt))
            }
        }
    }
}

/// The complex multiplier of `b` nearest the unit circle (the upper one of its pair), with
/// its right and left eigenvectors by inverse iteration.
fn critical_pair(b: &Reduced) -> Result<Torus> {
    let none = || Error::InvalidArgument("curves: no complex pair of multipliers (a torus curve needs one)".into());
    let mu = b
        .complex_eigenvalues()
        .iter()
        .filter(|m| m.im > 1e-9 * m.norm().max(1.0))
        .min_by(|x, y| (x.norm() - 1.0).abs().total_cmp(&(y.norm() - 1.0).abs()))
        .copied()
        .ok_or_else(none)?;
    let c = b.map(Complex::from);
    let shifted = |m: &SMatrix<Complex<f64>, REDUCED, REDUCED>| {
        // A shift just off μ keeps the solve regular; two steps converge to the eigenvector.
        let lu = (m - SMatrix::<Complex<f64>, REDUCED, REDUCED>::identity() * (mu * (1.0 + 1e-10))).lu();
        let mut x = SVector::<Complex<f64>, REDUCED>::from_fn(|i, _| Complex::new(1.0 + 0.1 * i as f64, 0.3));
        for _ in 0..2 {
            x = lu.solve(&x).ok_or_else(none)?;
            x /= Complex::from(x.norm());
        }
        Ok::<_, Error>(x)
    };
    Ok(Torus {
        mu,
        v: shifted(&c)?,
        a: shifted(&c.transpose())?,
    })
}

/// σ, v and w of the bordered system of `b` with `border`.
fn sigma(b: &Reduced, border: &Border) -> Result<(f64, ReducedVector, ReducedVector)> {
    let m = Matrix::from_fn(|i, j| match (i < REDUCED, j < REDUCED) {
        (true, true) => b[(i, j)],
        (true, false) => border.b[i],
        (false, true) => border.c[j],
        (false, false) => 0.0,
    });
    let mut e = State::zeros();
    e[REDUCED] = 1.0;
    let singular = || Error::InvalidArgument("curves: the bordered system of the test function is singular".into());
    let right = m.lu().solve(&e).ok_or_else(singular)?;
    let left = m.transpose().lu().solve(&e).ok_or_else(singular)?;
    Ok((
        right[REDUCED],
        right.fixed_rows::<REDUCED>(0).into_owned(),
        left.fixed_rows::<REDUCED>(0).into_owned(),
    ))
}

/// ∇ of switching function `k` at (τ, y): central differences (each function is linear in
/// the state but for the mesh's eccentricity phase, smooth).
fn event_gradient(model: &WormGearModel, k: usize, tau: f64, y: &State) -> State {
    let mut scratch = [0.0; EVENT_COUNT];
    let h = 1e-7 * y.amax().max(1.0);
    State::from_fn(|j, _| {
        let mut up = *y;
        let mut down = *y;
        up[j] += h;
        down[j] -= h;
        (model.event_function(k, tau, &up, &mut scratch) - model.event_function(k, tau, &down, &mut scratch))
            / (2.0 * h)
    })
}

/// The profile of the orbit at `z` (its extremes and impacts, for the tests along a curve).
pub fn profile_at(system: &System, z: &Unknowns) -> Result<Profile> {
    let (y, x, p) = system.split(z);
    let (model, duration) = system.model(x, p)?;
    profile(&model, &y, duration, system.period, &system.flow)
}
