//! Nonlinear analysis tools: the features a gear section point is compared on, period
//! detection by recurrence, Poincaré sections and Benettin's Lyapunov exponent for any
//! [`OdeSystem`], and the classification of a response.

use crate::error::{Error, Result};
use crate::model::{DOF, State};
use crate::ode::{OdeSystem, Solver, SolverOptions, StepOutcome, Vector};

/// Features compared for recurrence: xn, xn' and the support coordinates. The rotations are
/// left out: they have no stiffness, so an unbalanced torque makes them drift.
pub fn features(model: &crate::model::WormGearModel, tau: f64, y: &State) -> [f64; 14] {
    let (_, xn, xn_dot) = model.mesh_force(tau, y);
    let mut f = [0.0; 14];
    f[0] = xn;
    f[1] = xn_dot;
    for i in 0..6 {
        f[2 + i] = y[i];
        f[8 + i] = y[DOF + i];
    }
    f
}

/// Smallest n in 1..=max_n with |p_{k+n} - p_k| <= tol · size for every k; 0 if none.
/// `size` is the attractor's extent: the largest range of any coordinate over the whole
/// orbit if `orbit_ranges` is given (the right scale: a period-1 section cloud has no
/// extent of its own), else over the section points themselves.
pub fn detect_period<const K: usize>(
    points: &[[f64; K]],
    max_n: u32,
    tol: f64,
    orbit_ranges: Option<&[f64; K]>,
) -> u32 {
    if points.len() < 2 {
        return 0;
    }
    let mut size = 0.0f64;
    let mut magnitude = 0.0f64;
    for j in 0..K {
        let (lo, hi) = points.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p[j]), hi.max(p[j]))
        });
        size = size.max(orbit_ranges.map_or(hi - lo, |r| r[j]));
        magnitude = magnitude.max(lo.abs()).max(hi.abs());
    }
    // A fixed point has size ~0: fall back to a scale of the values themselves.
    let scale = size.max(1e-6 * magnitude).max(1e-12);
    for n in 1..=max_n as usize {
        if n >= points.len() {
            break;
        }
        let recurs = (0..points.len() - n).all(|k| {
            let (a, b) = (&points[k], &points[k + n]);
            (0..K).all(|j| (a[j] - b[j]).abs() <= tol * scale)
        });
        if recurs {
            return n as u32;
        }
    }
    0
}

// ---------------------------------------------------------------- generic tools

/// Integrates `sys` to exactly `t_end` (the last step lands on it).
pub fn integrate_to<S: OdeSystem<N> + ?Sized, const N: usize>(
    sys: &S,
    solver: &mut Solver<N>,
    t_end: f64,
    max_steps: u64,
) -> Result<()> {
    integrate_observed(sys, solver, t_end, max_steps, |_, _| Ok(()))
}

/// [`integrate_to`] that hands `after_step` the solver and what each step did.
pub fn integrate_observed<S: OdeSystem<N> + ?Sized, const N: usize>(
    sys: &S,
    solver: &mut Solver<N>,
    t_end: f64,
    max_steps: u64,
    mut after_step: impl FnMut(&mut Solver<N>, &StepOutcome) -> Result<()>,
) -> Result<()> {
    let mut steps = 0u64;
    while solver.t() < t_end {
        if steps >= max_steps {
            return Err(Error::StepBudgetExhausted {
                t: solver.t(),
                target: t_end,
                budget: max_steps,
            });
        }
        let outcome = solver.step(sys, t_end)?;
        steps += 1;
        after_step(solver, &outcome)?;
    }
    Ok(())
}

/// Poincaré section of a periodically forced system: the state at t0 + k·period for
/// k = transient+1 ..= transient+record, read from the dense output.
pub fn poincare_section<S: OdeSystem<N> + ?Sized, const N: usize>(
    sys: &S,
    t0: f64,
    y0: Vector<N>,
    period: f64,
    transient: u32,
    record: u32,
    opts: SolverOptions<N>,
) -> Result<(Vec<Vector<N>>, Solver<N>)> {
    let mut s = Solver::new(sys, t0, y0, opts)?;
    integrate_to(sys, &mut s, t0 + f64::from(transient) * period, u64::MAX)?;
    let times: Vec<f64> = (1..=record).map(|k| t0 + f64::from(transient + k) * period).collect();
    let end = *times.last().unwrap_or(&s.t());
    let mut out = Vec::with_capacity(times.len());
    let mut next = 0;
    while next < times.len() {
        s.step(sys, end)?;
        s.emit_samples(sys, &times, &mut next, |_, y| out.push(*y));
    }
    Ok((out, s))
}

/// Largest Lyapunov exponent by Benettin's method with a nearby trajectory: both are
/// integrated by the same event-locating solver; once per `period` the separation is
/// measured and renormalised to `d0`. `project` removes directions that must not count
/// (symmetries with a neutral exponent); pass `|_| {}` for none. Returns the exponent per
/// unit time.
#[allow(clippy::too_many_arguments)]
pub fn lyapunov_exponent<S: OdeSystem<N> + ?Sized, const N: usize>(
    sys: &S,
    t0: f64,
    y0: Vector<N>,
    period: f64,
    periods: u32,
    d0: f64,
    project: impl Fn(&mut Vector<N>),
    opts: &SolverOptions<N>,
) -> Result<f64> {
    if !(d0.is_finite() && d0 > 0.0) || periods == 0 || period.is_nan() || period <= 0.0 {
        return Err(Error::InvalidArgument(
            "lyapunov: d0 > 0, periods >= 1 and period > 0 are required".into(),
        ));
    }
    let dir = twin_direction(&project)?;
    let mut a = Solver::new(sys, t0, y0, opts.clone())?;
    let mut b = Solver::new(sys, t0, y0 + dir * d0, opts.clone())?;
    let mut sum = 0.0;
    for k in 1..=periods {
        let t = t0 + f64::from(k) * period;
        integrate_to(sys, &mut a, t, u64::MAX)?;
        integrate_to(sys, &mut b, t, u64::MAX)?;
        let (ln, next) = renormalise(a.y(), b.y(), d0, &dir, &project);
        sum += ln;
        b.jump_to(sys, t, next);
    }
    Ok(sum / (f64::from(periods) * period))
}

/// The initial offset direction of a twin trajectory: all components, projected, unit length.
pub(crate) fn twin_direction<const N: usize>(project: impl Fn(&mut Vector<N>)) -> Result<Vector<N>> {
    let mut dir = Vector::<N>::repeat(1.0);
    project(&mut dir);
    let norm = dir.norm();
    if norm == 0.0 {
        return Err(Error::InvalidArgument(
            "lyapunov: the projection removes every direction".into(),
        ));
    }
    Ok(dir / norm)
}

/// One Benettin renormalisation of twin `b` against `a`: ln(d / d0) of their (projected)
/// separation d, and b's new state at distance d0 from a along it. Trajectories that merged
/// to rounding count as a strong contraction and restart along `dir`.
pub(crate) fn renormalise<const N: usize>(
    a: &Vector<N>,
    b: &Vector<N>,
    d0: f64,
    dir: &Vector<N>,
    project: impl Fn(&mut Vector<N>),
) -> (f64, Vector<N>) {
    let mut diff = b - a;
    project(&mut diff);
    let d = diff.norm();
    let next = if d > 0.0 { a + diff * (d0 / d) } else { a + dir * d0 };
    (crate::trig::ln(d.max(f64::MIN_POSITIVE) / d0), next)
}

/// Whether the section points `points` (one per forcing period, in order) fill a closed
/// curve, as a quasi-periodic motion's do: the invariant circle of a torus, which the
/// section map turns by an irrational rotation, so that its points come to fill it densely
/// and evenly, wherever it lies in the 14 features.
///
/// The features are scaled by their spreads, and the points joined by their minimum spanning
/// tree (Prim's, O(n²), at most the last [`CURVE_POINTS`] points). The curve is:
/// - **filled evenly**: no edge of the tree longer than 8 times its median edge (an
///   irrational rotation leaves gaps of at most three lengths along the curve; the
///   accumulation of a period-doubling cascade, a Cantor set, leaves gaps at every scale, and
///   a periodic orbit, a few points visited again and again, leaves wide ones);
/// - **one-dimensional**: for 90 % of the points, their 6 nearest neighbours lie along a line
///   through them (each off the line by at most half its distance; a cloud's are anywhere);
/// - **closed**: the two ends of the tree's longest path are within 8 median edges of each
///   other (an open arc's ends are its length apart).
///
/// A Lyapunov exponent consistent with 0 alone is no such evidence: a period beyond the
/// largest tested and the edge of chaos give it too, with points that fill no curve (issue
/// 29, defect 7). Fewer than 50 points: `false`.
pub fn fills_closed_curve<const K: usize>(points: &[[f64; K]]) -> bool {
    let points = &points[points.len().saturating_sub(CURVE_POINTS)..];
    if points.len() < 50 {
        return false;
    }
    let Some(z) = standardized(points) else {
        return false;
    };
    let tree = SpanningTree::of(&z);
    let mut sorted = tree.edges.clone();
    sorted.sort_by(f64::total_cmp);
    let median = sorted[sorted.len() / 2];
    let longest = sorted[sorted.len() - 1];
    if !(median > 0.0 && longest <= 8.0 * median && one_dimensional(&z)) {
        return false;
    }
    let (a, b) = tree.ends();
    distance(&z[a], &z[b]) <= 8.0 * median
}

/// The points centred and each feature scaled by its spread (a feature without spread
/// dropped); `None` if none has any.
fn standardized<const K: usize>(points: &[[f64; K]]) -> Option<Vec<[f64; K]>> {
    let n = points.len() as f64;
    let mut mean = [0.0; K];
    let mut spread = [0.0; K];
    for p in points {
        for k in 0..K {
            mean[k] += p[k] / n;
        }
    }
    for p in points {
        for k in 0..K {
            spread[k] += (p[k] - mean[k]).powi(2) / n;
        }
    }
    let largest = spread.iter().copied().fold(0.0, f64::max);
    if !(largest > 0.0 && largest.is_finite()) {
        return None;
    }
    let scale: [f64; K] = std::array::from_fn(|k| {
        if spread[k] > 1e-18 * largest {
            1.0 / spread[k].sqrt()
        } else {
            0.0
        }
    });
    Some(
        points
            .iter()
            .map(|p| std::array::from_fn(|k| (p[k] - mean[k]) * scale[k]))
            .collect(),
    )
}

fn distance<const K: usize>(a: &[f64; K], b: &[f64; K]) -> f64 {
    (0..K).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt()
}

/// A minimum spanning tree (Prim's, O(n²)): its edges' lengths and each point's neighbours.
struct SpanningTree {
    edges: Vec<f64>,
    adjacent: Vec<Vec<(usize, f64)>>,
}

impl SpanningTree {
    fn of<const K: usize>(z: &[[f64; K]]) -> Self {
        let n = z.len();
        let mut in_tree = vec![false; n];
        let mut best = vec![f64::INFINITY; n];
        let mut parent = vec![usize::MAX; n];
        let mut tree = SpanningTree {
            edges: Vec::with_capacity(n - 1),
            adjacent: vec![Vec::new(); n],
        };
        best[0] = 0.0;
        for _ in 0..n {
            let i = (0..n)
                .filter(|&i| !in_tree[i])
                .min_by(|&a, &b| best[a].total_cmp(&best[b]))
                .expect("a point left");
            in_tree[i] = true;
            if parent[i] != usize::MAX {
                tree.edges.push(best[i]);
                tree.adjacent[i].push((parent[i], best[i]));
                tree.adjacent[parent[i]].push((i, best[i]));
            }
            for j in (0..n).filter(|&j| !in_tree[j]) {
                let d = distance(&z[i], &z[j]);
                if d < best[j] {
                    best[j] = d;
                    parent[j] = i;
                }
            }
        }
        tree
    }

    /// The point farthest from `from` along the tree.
    fn farthest(&self, from: usize) -> usize {
        let mut reach = vec![f64::NAN; self.adjacent.len()];
        reach[from] = 0.0;
        let mut stack = vec![from];
        while let Some(x) = stack.pop() {
            for &(y, w) in &self.adjacent[x] {
                if reach[y].is_nan() {
                    reach[y] = reach[x] + w;
                    stack.push(y);
                }
            }
        }
        (0..reach.len())
            .max_by(|&a, &b| reach[a].total_cmp(&reach[b]))
            .expect("points")
    }

    /// The two ends of the tree's longest path.
    fn ends(&self) -> (usize, usize) {
        let a = self.farthest(0);
        (a, self.farthest(a))
    }
}

/// For 90 % of the points, their six nearest neighbours lie along one line through them:
/// each off it by at most half its distance.
fn one_dimensional<const K: usize>(z: &[[f64; K]]) -> bool {
    let n = z.len();
    let straight = (0..n)
        .filter(|&i| {
            let mut near: Vec<(f64, usize)> = (0..n)
                .filter(|&j| j != i)
                .map(|j| (distance(&z[i], &z[j]), j))
                .collect();
            near.select_nth_unstable_by(5, |a, b| a.0.total_cmp(&b.0));
            let near = &near[..6];
            let &(far_d, far) = near.iter().max_by(|a, b| a.0.total_cmp(&b.0)).expect("six");
            let u: [f64; K] = std::array::from_fn(|k| (z[far][k] - z[i][k]) / far_d);
            near.iter().all(|&(d, j)| {
                let v: [f64; K] = std::array::from_fn(|k| z[j][k] - z[i][k]);
                let along: f64 = (0..K).map(|k| v[k] * u[k]).sum();
                let off = (0..K).map(|k| (v[k] - along * u[k]).powi(2)).sum::<f64>().sqrt();
                off <= 0.5 * d
            })
        })
        .count();
    straight as f64 >= 0.9 * n as f64
}

/// The most section points [`fills_closed_curve`] looks at (the last ones): its tree costs
/// O(n²).
pub const CURVE_POINTS: usize = 1000;

/// How a response is classified.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Motion {
    /// Period-n (n forcing periods).
    Periodic(u32),
    /// No period up to the limit and a Lyapunov exponent at or below the threshold.
    QuasiPeriodic,
    /// No period up to the limit and a positive Lyapunov exponent.
    Chaotic,
    /// Neither established within the bounds of the run (a point that did not settle, or
    /// whose integration failed).
    Undetermined,
}

/// Exponents (per unit time) above this are chaos; numerical noise on periodic and
/// quasi-periodic motion stays well below it over 100 periods.
pub const CHAOS_THRESHOLD: f64 = 0.01;

pub fn classify(period: u32, lyapunov: Option<f64>) -> Motion {
    match (period, lyapunov) {
        (n, _) if n > 0 => Motion::Periodic(n),
        (_, Some(l)) if l > CHAOS_THRESHOLD => Motion::Chaotic,
        _ => Motion::QuasiPeriodic,
    }
}

impl Motion {
    pub fn label(&self) -> String {
        match self {
            Motion::Periodic(n) => format!("period-{n}"),
            Motion::QuasiPeriodic => "quasi-periodic".into(),
            Motion::Chaotic => "chaotic".into(),
            Motion::Undetermined => "undetermined".into(),
        }
    }

    /// The motion a [`Motion::label`] names.
    pub fn from_label(label: &str) -> Option<Self> {
        match label {
            "quasi-periodic" => Some(Motion::QuasiPeriodic),
            "chaotic" => Some(Motion::Chaotic),
            "undetermined" => Some(Motion::Undetermined),
            _ => label.strip_prefix("period-")?.parse().ok().map(Motion::Periodic),
        }
    }
}
