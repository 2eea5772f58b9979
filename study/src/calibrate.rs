//! Calibration: free parameters fitted so that refined special points of the period-1
//! branches land on targets ("the grazing at 0.5089, the first period doubling at 0.8736").
//!
//! Each evaluation is the one-parameter continuation along ω over the interval
//! ([`crate::curves::run::seed_diagrams`]: from its lower end, and from its upper end when
//! the first branch folds back), its special points refined to `refine_tolerance` of the
//! interval. A target names a kind and an order: the n-th special point of that kind on the
//! period-1 branches, by ascending ω. The residuals are relative, (found − target) /
//! target. Levenberg–Marquardt in the free parameters scaled to their bounds (u = (x − lo) /
//! (hi − lo) ∈ [0, 1], each step projected onto the box), the sensitivities by forward
//! differences of refined points, every evaluation of a Jacobian in parallel (each is
//! independent: the same bytes on any core count).

use crate::curves::run::seed_diagrams;
use crate::orbits::branch::ContinuationOptions;
use crate::orbits::diagram::{Diagram, Spec};
use crate::orbits::problem::Parameter;
use crate::orbits::special::Kind;
use crate::orbits::variational::FlowOptions;
use nalgebra::{DMatrix, DVector};
use std::sync::atomic::{AtomicBool, Ordering};
use wormgear::error::{Error, Result};
use wormgear::params::Params;
use wormgear::settle::PointOptions;

/// What a target matches.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TargetKind {
    Grazing,
    Fold,
    PeriodDoubling,
    Torus,
}

impl TargetKind {
    /// By name: grazing (gr), fold (lp, jump), pd (period_doubling), torus (ns).
    pub fn parse(name: &str) -> Result<Self> {
        match name.trim().to_ascii_lowercase().as_str() {
            "grazing" | "gr" => Ok(Self::Grazing),
            "fold" | "lp" | "jump" => Ok(Self::Fold),
            "pd" | "period_doubling" => Ok(Self::PeriodDoubling),
            "torus" | "ns" => Ok(Self::Torus),
            other => Err(Error::InvalidOption {
                field: "target",
                reason: format!("unknown kind `{other}`; the kinds are grazing (gr), fold (lp, jump), pd, torus (ns)"),
            }),
        }
    }

    pub fn label(self) -> &'static str {
        match self {
            Self::Grazing => "grazing",
            Self::Fold => "fold",
            Self::PeriodDoubling => "pd",
            Self::Torus => "torus",
        }
    }

    fn matches(self, k: Kind) -> bool {
        matches!(
            (self, k),
            (Self::Grazing, Kind::Grazing { .. })
                | (Self::Fold, Kind::Fold)
                | (Self::PeriodDoubling, Kind::PeriodDoubling)
                | (Self::Torus, Kind::NeimarkSacker)
        )
    }
}

/// One target: the `order`-th (from 1) special point of `kind` should lie at ω = `value`.
#[derive(Clone, Debug, PartialEq)]
pub struct Target {
    pub kind: TargetKind,
    pub order: usize,
    pub value: f64,
}

/// A free parameter and its bounds.
#[derive(Clone, Debug, PartialEq)]
pub struct FreeParameter {
    pub name: &'static str,
    pub lo: f64,
    pub hi: f64,
}

/// What to fit.
#[derive(Clone, Debug)]
pub struct CalibrationSpec {
    pub targets: Vec<Target>,
    pub free: Vec<FreeParameter>,
    /// Parameters set first and kept.
    pub hold: Vec<(String, f64)>,
    /// The ω interval of the continuation.
    pub omega: (f64, f64),
    pub flow: FlowOptions,
    pub options: ContinuationOptions,
    pub settle: PointOptions,
    pub max_iterations: usize,
    /// Converged when the largest relative residual is below this, or the step in the
    /// scaled parameters is.
    pub tolerance: f64,
}

/// The parameters with the holds applied, checked against the spec before any work.
pub fn start_params(base: &Params, spec: &CalibrationSpec) -> Result<Params> {
    let mut p = base.clone();
    for (name, v) in &spec.hold {
        if spec.free.iter().any(|f| f.name == name) {
            return Err(Error::InvalidOption {
                field: "hold",
                reason: format!("{name} is both free and held"),
            });
        }
        p.set(name, *v)?;
    }
    if spec.free.is_empty() {
        return Err(Error::InvalidOption {
            field: "free",
            reason: "no free parameter".into(),
        });
    }
    if spec.targets.is_empty() {
        return Err(Error::InvalidOption {
            field: "target",
            reason: "no target".into(),
        });
    }
    for (i, f) in spec.free.iter().enumerate() {
        if spec.free[..i].iter().any(|g| g.name == f.name) {
            return Err(Error::InvalidOption {
                field: "free",
                reason: format!("{} is free twice", f.name),
            });
        }
        let v = p.get(f.name)?;
        if !(f.lo.is_finite() && f.hi.is_finite() && f.lo < f.hi) {
            return Err(Error::InvalidOption {
                field: "free",
                reason: format!("{}: the bounds {}:{} must be finite with MIN < MAX", f.name, f.lo, f.hi),
            });
        }
        if !(f.lo..=f.hi).contains(&v) {
            return Err(Error::InvalidOption {
                field: "free",
                reason: format!("{} = {v}: the bounds {}:{} exclude the start", f.name, f.lo, f.hi),
            });
        }
        for b in [f.lo, f.hi] {
            let mut q = p.clone();
            q.set(f.name, b)
                .and_then(|()| q.validate())
                .map_err(|e| Error::InvalidOption {
                    field: "free",
                    reason: format!("{} = {b} (a bound): {e}", f.name),
                })?;
        }
    }
    for t in &spec.targets {
        if !(t.value.is_finite() && t.value > spec.omega.0 && t.value < spec.omega.1) || t.order == 0 {
            return Err(Error::InvalidOption {
                field: "target",
                reason: format!(
                    "{}#{} = {}: the order counts from 1, the value must lie inside omega {}:{}",
                    t.kind.label(),
                    t.order,
                    t.value,
                    spec.omega.0,
                    spec.omega.1
                ),
            });
        }
    }
    if spec.max_iterations == 0 || !(spec.tolerance.is_finite() && spec.tolerance > 0.0) {
        return Err(Error::InvalidOption {
            field: "max_iterations",
            reason: "max_iterations must be >= 1 and the tolerance finite and > 0".into(),
        });
    }
    spec_at(spec).validate_for(&p)?;
    Ok(p)
}

fn spec_at(spec: &CalibrationSpec) -> Spec {
    Spec {
        parameter: Parameter::Omega,
        range: spec.omega,
        start: None,
        flow: spec.flow,
        options: spec.options,
        settle: spec.settle.clone(),
    }
}

/// The special points of the period-1 branches of `ds` of each target's kind, ascending,
/// duplicates across the two seeds removed.
fn points_of(ds: &[Diagram], kind: TargetKind) -> Vec<f64> {
    let mut v: Vec<f64> = ds
        .iter()
        .flat_map(Diagram::special_points)
        .filter(|(b, sp)| b.period == 1 && kind.matches(sp.kind))
        .map(|(_, sp)| sp.point.lambda)
        .collect();
    v.sort_by(f64::total_cmp);
    v.dedup_by(|a, b| (*a - *b).abs() <= 1e-6);
    v
}

/// The found value of each target at `p`; an error names a target with no matching point.
pub fn found(p: &Params, spec: &CalibrationSpec, stop: &AtomicBool) -> Result<Vec<f64>> {
    let ds = seed_diagrams(p, &spec_at(spec), &mut |_, _, _| !stop.load(Ordering::Relaxed))?;
    spec.targets
        .iter()
        .map(|t| {
            let pts = points_of(&ds, t.kind);
            pts.get(t.order - 1).copied().ok_or_else(|| {
                Error::InvalidArgument(format!(
                    "target {}#{} = {}: the period-1 branches have {} {} point(s) on omega {}:{} ({:?})",
                    t.kind.label(),
                    t.order,
                    t.value,
                    pts.len(),
                    t.kind.label(),
                    spec.omega.0,
                    spec.omega.1,
                    pts
                ))
            })
        })
        .collect()
}

/// One iteration's state.
#[derive(Clone, Debug)]
pub struct Iteration {
    pub values: Vec<f64>,
    pub cost: f64,
    pub max_residual: f64,
    pub damping: f64,
}

/// The fit.
#[derive(Clone, Debug)]
pub struct Calibration {
    pub params: Params,
    /// The free parameters' fitted values, in spec order.
    pub values: Vec<f64>,
    pub start: Vec<f64>,
    pub achieved: Vec<f64>,
    /// (found − target) / target.
    pub residuals: Vec<f64>,
    /// ∂found_i/∂x_j at the fit, in ω per the parameter's SI unit.
    pub sensitivity: DMatrix<f64>,
    /// The condition number of the sensitivities scaled by the bounds and the targets.
    pub condition: f64,
    /// Which free parameters end on a bound: (lower, upper).
    pub active: Vec<(bool, bool)>,
    pub iterations: Vec<Iteration>,
    pub converged: bool,
    /// Why it stopped.
    pub reason: String,
}

struct Problem<'a> {
    base: &'a Params,
    spec: &'a CalibrationSpec,
    stop: &'a AtomicBool,
}

/// The relative forward-difference step in the scaled parameters.
const STEP: f64 = 1e-5;

impl Problem<'_> {
    fn x_of(&self, u: &DVector<f64>) -> Vec<f64> {
        self.spec
            .free
            .iter()
            .zip(u.iter())
            .map(|(f, u)| f.lo + (f.hi - f.lo) * u)
            .collect()
    }

    fn params(&self, x: &[f64]) -> Result<Params> {
        let mut p = self.base.clone();
        for (f, v) in self.spec.free.iter().zip(x) {
            p.set(f.name, *v)?;
        }
        p.validate()?;
        Ok(p)
    }

    fn residuals(&self, u: &DVector<f64>) -> Result<(DVector<f64>, Vec<f64>)> {
        let f = found(&self.params(&self.x_of(u))?, self.spec, self.stop)?;
        let r = DVector::from_iterator(
            f.len(),
            f.iter().zip(&self.spec.targets).map(|(v, t)| (v - t.value) / t.value),
        );
        Ok((r, f))
    }

    /// The residuals at u and their Jacobian in u, its columns in parallel.
    fn jacobian(&self, u: &DVector<f64>, r: &DVector<f64>) -> Result<DMatrix<f64>> {
        use rayon::prelude::*;
        let n = u.len();
        let columns: Vec<Result<DVector<f64>>> = (0..n)
            .into_par_iter()
            .map(|j| {
                let h = if u[j] + STEP <= 1.0 { STEP } else { -STEP };
                let mut v = u.clone();
                v[j] += h;
                Ok((self.residuals(&v)?.0 - r) / h)
            })
            .collect();
        let mut jac = DMatrix::zeros(r.len(), n);
        for (j, c) in columns.into_iter().enumerate() {
            jac.set_column(j, &c?);
        }
        Ok(jac)
    }
}

fn condition(j: &DMatrix<f64>) -> f64 {
    let s = j.clone().svd(false, false).singular_values;
    let (mx, mn) = s
        .iter()
        .fold((0.0f64, f64::INFINITY), |(a, b), v| (a.max(*v), b.min(*v)));
    if s.len() < j.ncols() || mn == 0.0 {
        f64::INFINITY
    } else {
        mx / mn
    }
}

/// Fits `spec`'s free parameters of `base` (holds applied by [`start_params`]); `on_iteration`
/// sees every accepted iteration. Once `stop` is set the fit ends with what it has.
pub fn calibrate(
    base: &Params,
    spec: &CalibrationSpec,
    on_iteration: &mut dyn FnMut(&Iteration),
    stop: &AtomicBool,
) -> Result<Calibration> {
    let p0 = start_params(base, spec)?;
    let pb = Problem { base: &p0, spec, stop };
    let start: Vec<f64> = spec.free.iter().map(|f| p0.get(f.name)).collect::<Result<_>>()?;
    let mut u = DVector::from_iterator(
        start.len(),
        spec.free.iter().zip(&start).map(|(f, v)| (v - f.lo) / (f.hi - f.lo)),
    );
    let (mut r, _) = pb.residuals(&u)?;
    let mut lambda = 1e-3;
    let mut iterations = vec![Iteration {
        values: start.clone(),
        cost: r.norm_squared(),
        max_residual: r.amax(),
        damping: lambda,
    }];
    on_iteration(&iterations[0]);
    let mut reason = format!("{} iterations without converging", spec.max_iterations);
    let mut converged = false;
    'outer: for _ in 0..spec.max_iterations {
        if r.amax() <= spec.tolerance {
            reason = format!("every residual below {:e}", spec.tolerance);
            converged = true;
            break;
        }
        if stop.load(Ordering::Relaxed) {
            reason = "interrupted".into();
            break;
        }
        let j = pb.jacobian(&u, &r)?;
        let jtj = j.transpose() * &j;
        let g = j.transpose() * &r;
        loop {
            let mut a = jtj.clone();
            for k in 0..a.nrows() {
                a[(k, k)] += lambda * jtj[(k, k)].max(1e-12);
            }
            let Some(delta) = a.lu().solve(&(-&g)) else {
                lambda *= 10.0;
                if lambda > 1e12 {
                    reason = "the normal equations are singular (a free parameter moves no target)".into();
                    break 'outer;
                }
                continue;
            };
            let trial = (&u + &delta).map(|v| v.clamp(0.0, 1.0));
            let step = (&trial - &u).amax();
            match pb.residuals(&trial) {
                Ok((rt, _)) if rt.norm_squared() < r.norm_squared() => {
                    u = trial;
                    r = rt;
                    lambda = (lambda / 3.0).max(1e-12);
                    let it = Iteration {
                        values: pb.x_of(&u),
                        cost: r.norm_squared(),
                        max_residual: r.amax(),
                        damping: lambda,
                    };
                    on_iteration(&it);
                    iterations.push(it);
                    if step <= 1e-12 {
                        reason = "the step vanished".into();
                        converged = r.amax() <= spec.tolerance;
                        break 'outer;
                    }
                    break;
                }
                // A worse fit, or a trial where a target has no point: a shorter step.
                _ => {
                    lambda *= 4.0;
                    if lambda > 1e12 || step <= 1e-14 {
                        reason = "no step decreases the residuals (a local minimum, or bounds)".into();
                        break 'outer;
                    }
                }
            }
        }
    }
    if !converged && r.amax() <= spec.tolerance {
        converged = true;
        reason = format!("every residual below {:e}", spec.tolerance);
    }
    let values = pb.x_of(&u);
    let params = pb.params(&values)?;
    let (r, achieved) = pb.residuals(&u)?;
    let ju = pb.jacobian(&u, &r)?;
    let sensitivity = DMatrix::from_fn(ju.nrows(), ju.ncols(), |i, j| {
        ju[(i, j)] * spec.targets[i].value / (spec.free[j].hi - spec.free[j].lo)
    });
    let active = u.iter().map(|v| (*v <= 0.0, *v >= 1.0)).collect();
    Ok(Calibration {
        params,
        values,
        start,
        achieved,
        residuals: r.iter().copied().collect(),
        condition: condition(&ju),
        sensitivity,
        active,
        iterations,
        converged,
        reason,
    })
}
