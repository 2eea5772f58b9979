//! The periodic-orbit problem of one branch: the unknowns (the section state y and the
//! continuation parameter λ), the residual G(y, λ) and its Jacobian.
//!
//! G = [Qᵀ (φ_kT(y; λ) − y); nᵀ y − c] ∈ R¹⁶: periodicity across the neutral direction n
//! of the rotations (Q an orthonormal basis of n⊥, [`super::shooting`]) and a gauge that
//! holds the orbit's position along n. ∂G/∂y = [Qᵀ (M − I); nᵀ] comes from the variational
//! equations; ∂G/∂λ from central differences of the flow (the flow's dependence on a
//! parameter has no variational equations here, and the differences need only the state).
//!
//! λ is handled in scaled form, μ = λ / scale (scale: the length of the continuation
//! interval), so that a step of the arclength moves y and the parameter alike.

use super::shooting::{Basis, complement_basis, multipliers};
use super::variational::{Flow, FlowOptions, Matrix, flow, flow_state};
use nalgebra::{Complex, SMatrix, SVector};
use wormgear::dof::{STATE_DIM, State};
use wormgear::error::{Error, Result};
use wormgear::model::WormGearModel;
use wormgear::params::Params;

/// Unknowns of the continuation: y (16), then μ.
pub const UNKNOWNS: usize = STATE_DIM + 1;
pub type Unknowns = SVector<f64, UNKNOWNS>;
/// ∂G/∂(y, μ): 16 × 17.
pub type Extended = SMatrix<f64, STATE_DIM, UNKNOWNS>;

/// What is continued: the dimensionless mesh frequency, or one SI parameter of
/// [`wormgear::params::PARAMETERS`] at a fixed ω.
#[derive(Clone, Debug, PartialEq)]
pub enum Parameter {
    Omega,
    Si {
        name: &'static str,
        unit: &'static str,
        omega: f64,
    },
}

impl Parameter {
    /// An SI parameter by name, at the fixed dimensionless frequency `omega`.
    pub fn si(name: &str, omega: f64) -> Result<Self> {
        let spec = Params::spec(name)?;
        if !(omega.is_finite() && omega > 0.0) {
            return Err(Error::InvalidArgument(format!(
                "omega = {omega} must be finite and > 0"
            )));
        }
        Ok(Self::Si {
            name: spec.name,
            unit: spec.unit,
            omega,
        })
    }

    /// The name in files and on the CLI.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Omega => "omega",
            Self::Si { name, .. } => name,
        }
    }

    /// Its unit (`1`: dimensionless).
    pub fn unit(&self) -> &'static str {
        match self {
            Self::Omega => "1",
            Self::Si { unit, .. } => unit,
        }
    }

    /// The parameters and the dimensionless ω at the value `lambda`.
    pub fn apply(&self, base: &Params, lambda: f64) -> Result<(Params, f64)> {
        let mut p = base.clone();
        let omega = match self {
            Self::Omega => lambda,
            Self::Si { name, omega, .. } => {
                p.set(name, lambda)?;
                *omega
            }
        };
        if !(omega.is_finite() && omega > 0.0) {
            return Err(Error::InvalidArgument(format!(
                "omega = {omega} must be finite and > 0"
            )));
        }
        p.set_omega(omega)?;
        p.validate()?;
        Ok((p, omega))
    }
}

/// One point's evaluation: the residual, its Jacobian and what the flow gave.
#[derive(Clone, Debug)]
pub struct Evaluation {
    pub residual: State,
    /// ∂G/∂(y, μ).
    pub jacobian: Extended,
    pub flow: Flow,
    pub neutral: State,
}

impl Evaluation {
    /// The 15 multipliers across the neutral direction, by decreasing modulus.
    pub fn multipliers(&self) -> Vec<Complex<f64>> {
        multipliers(&self.flow.jacobian, &self.neutral)
    }

    /// |G|∞.
    pub fn residual_norm(&self) -> f64 {
        self.residual.amax()
    }
}

/// The orbits of period `period` of `params` as `parameter` varies.
#[derive(Clone, Debug)]
pub struct Problem {
    pub params: Params,
    pub parameter: Parameter,
    pub period: u32,
    pub flow: FlowOptions,
    /// λ = scale · μ.
    pub scale: f64,
    /// The gauge: nᵀ y = gauge.
    pub gauge: f64,
}

impl Problem {
    pub fn lambda(&self, mu: f64) -> f64 {
        self.scale * mu
    }

    pub fn mu(&self, lambda: f64) -> f64 {
        lambda / self.scale
    }

    /// The model and the orbit's duration (k forcing periods) at `lambda`.
    pub fn model(&self, lambda: f64) -> Result<(WormGearModel, f64)> {
        let (p, omega) = self.parameter.apply(&self.params, lambda)?;
        let model = WormGearModel::new(&p)?;
        Ok((model, f64::from(self.period) * std::f64::consts::TAU / omega))
    }

    /// G at `u` from the state's flow alone (no Jacobian).
    pub fn residual(&self, u: &Unknowns) -> Result<State> {
        let y: State = u.fixed_rows::<STATE_DIM>(0).into_owned();
        self.residual_only(&y, self.lambda(u[STATE_DIM]))
    }

    /// G at (y, λ) from the state's flow alone.
    fn residual_only(&self, y: &State, lambda: f64) -> Result<State> {
        let (model, duration) = self.model(lambda)?;
        let end = flow_state(&model, 0.0, y, duration, &self.flow)?;
        let n = model.neutral_rotation();
        Ok(self.stack(&complement_basis(&n), &n, &(end - y), y))
    }

    fn stack(&self, q: &Basis, n: &State, r: &State, y: &State) -> State {
        let top = q.transpose() * r;
        State::from_fn(|i, _| {
            if i < STATE_DIM - 1 {
                top[i]
            } else {
                n.dot(y) - self.gauge
            }
        })
    }

    /// G and ∂G/∂(y, μ) at `u`.
    pub fn evaluate(&self, u: &Unknowns) -> Result<Evaluation> {
        let y: State = u.fixed_rows::<STATE_DIM>(0).into_owned();
        let lambda = self.lambda(u[STATE_DIM]);
        let (model, duration) = self.model(lambda)?;
        let f = flow(&model, 0.0, &y, duration, &self.flow)?;
        let n = model.neutral_rotation();
        let q = complement_basis(&n);
        let residual = self.stack(&q, &n, &(f.end - y), &y);
        let a = q.transpose() * (f.jacobian - Matrix::identity());
        // Central differences in λ: a step far above the flow's tolerance and far below the
        // branch's curvature.
        let h = 1e-5 * self.scale.abs();
        let dg = (self.residual_only(&y, lambda + h)? - self.residual_only(&y, lambda - h)?) * (self.scale / (2.0 * h));
        let jacobian = Extended::from_fn(|i, j| match (i < STATE_DIM - 1, j < STATE_DIM) {
            (true, true) => a[(i, j)],
            (false, true) => n[j],
            (_, false) => dg[i],
        });
        Ok(Evaluation {
            residual,
            jacobian,
            flow: f,
            neutral: n,
        })
    }
}
