//! The whole continuation: a branch started from a settled simulation, followed across the
//! interval both ways from its start, and at every period doubling the branch of twice the
//! period, switched onto and followed in turn, up to the longest period asked for.
//!
//! Branch switching at a period doubling (u*, tangent t1, multiplier −1 with eigenvector
//! v): the orbit of the old branch is also an orbit of period 2k, and there the period-2k
//! problem has a two-dimensional null space, t1 and (v, 0). The new branch leaves along
//! (v, 0); the predictor steps along the part w of it orthogonal to t1, and the corrector
//! holds wᵀ (u − u_pred) = 0, a hyperplane the old branch does not meet nearby.

use super::branch::{Branch, ContinuationOptions, Ending, Start, follow, not_periodic};
use super::corrector::{BranchPoint, branch_point, correct, tangent};
use super::problem::{Parameter, Problem, Unknowns};
use super::special::{Kind, SpecialPoint};
use super::variational::{FlowOptions, flow_state};
use crate::bifurcation::{Branch as SweepBranch, Run, SweepPoint};
use crate::settings::SweepOptions;
use std::sync::atomic::AtomicBool;
use wormgear::dof::{STATE_DIM, State};
use wormgear::error::{Error, Result};
use wormgear::params::Params;
use wormgear::settle::{PointOptions, run_point};

/// What to continue.
#[derive(Clone, Debug)]
pub struct Spec {
    pub parameter: Parameter,
    /// The continuation interval of the parameter.
    pub range: (f64, f64),
    /// Where the first branch starts from a settled simulation (default: the interval's
    /// start).
    pub start: Option<f64>,
    pub flow: FlowOptions,
    pub options: ContinuationOptions,
    /// The settling of the starting simulation.
    pub settle: PointOptions,
}

impl Spec {
    pub fn validate(&self) -> Result<()> {
        let (lo, hi) = self.range;
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(Error::InvalidOption {
                field: "range",
                reason: format!("{lo}:{hi} must be finite with start < end"),
            });
        }
        if let Some(s) = self.start
            && !(lo..=hi).contains(&s)
        {
            return Err(Error::InvalidOption {
                field: "start",
                reason: format!("{s} lies outside the interval {lo}:{hi}"),
            });
        }
        let p = self.options.max_period;
        if !(1..=64).contains(&p) {
            return Err(Error::InvalidOption {
                field: "max_period",
                reason: format!("{p} must be in 1..=64"),
            });
        }
        self.settle.validate()
    }

    /// [`Spec::validate`], and the parameters valid at both ends of the interval (ω > 0).
    pub fn validate_for(&self, params: &Params) -> Result<()> {
        self.validate()?;
        for end in [self.range.0, self.range.1] {
            self.parameter.apply(params, end).map_err(|e| Error::InvalidOption {
                field: "range",
                reason: format!("{} = {end}: {e}", self.parameter.name()),
            })?;
        }
        Ok(())
    }
}

/// Every branch, in the order they were found.
#[derive(Clone, Debug, Default)]
pub struct Diagram {
    pub branches: Vec<Branch>,
    /// What could not be done (a branch switch that failed), for the run's record.
    pub notes: Vec<String>,
}

impl Diagram {
    /// Every special point with its branch, in branch order, then along the branch; a
    /// collapse is left out (it is its parent's period doubling, listed there).
    pub fn special_points(&self) -> impl Iterator<Item = (&Branch, &SpecialPoint)> {
        self.branches.iter().flat_map(|b| {
            b.special
                .iter()
                .filter(|(_, sp)| sp.kind != Kind::Collapse)
                .map(move |(_, sp)| (b, sp))
        })
    }

    /// Whether the progress callback stopped a branch (the diagram holds what was done).
    pub fn interrupted(&self) -> bool {
        self.branches
            .iter()
            .any(|b| b.ending == Ending::Interrupted || b.start_ending == Some(Ending::Interrupted))
    }

    /// The orbits on the branches.
    pub fn orbit_count(&self) -> usize {
        self.branches.iter().map(|b| b.points.len()).sum()
    }
}

/// Progress as it goes: (branch id, period, the point just added); returning false stops
/// the continuation (the diagram then holds what was done, the branch ending
/// `Interrupted`).
pub type Progress<'a> = dyn FnMut(usize, u32, &BranchPoint) -> bool + 'a;

fn unit(i: usize) -> Unknowns {
    let mut e = Unknowns::zeros();
    e[i] = 1.0;
    e
}

/// Continues the branch through the settled motion at the start, and the cascade of
/// period doublings from it.
pub fn run(params: &Params, spec: &Spec, progress: &mut Progress) -> Result<Diagram> {
    spec.validate_for(params)?;
    let (lo, hi) = spec.range;
    let start = spec.start.unwrap_or(lo);
    let (p, omega) = spec.parameter.apply(params, start)?;
    let settled = run_point(&p, omega, None, &spec.settle)?;
    if !matches!(settled.motion, wormgear::analysis::Motion::Periodic(_)) {
        return Err(not_periodic(start, &settled.motion.label()));
    }
    let problem = Problem {
        params: params.clone(),
        parameter: spec.parameter.clone(),
        period: settled.period.max(1),
        flow: spec.flow,
        scale: hi - lo,
        gauge: 0.0,
    };
    let mut problem = problem;
    let n = problem.model(start)?.0.neutral_rotation();
    problem.gauge = n.dot(&settled.end_state);
    let mut u0 = Unknowns::zeros();
    u0.fixed_rows_mut::<STATE_DIM>(0).copy_from(&settled.end_state);
    u0[STATE_DIM] = problem.mu(start);
    let first = start_point(&problem, &u0)?;
    let mut diagram = Diagram::default();
    let branch = two_way(&problem, first, spec, 0, progress)?;
    diagram.branches.push(branch);
    let mut next = 0;
    while next < diagram.branches.len() && !diagram.interrupted() {
        let parent = &diagram.branches[next];
        let doublings: Vec<SpecialPoint> = parent
            .special
            .iter()
            .filter(|(_, s)| s.kind == Kind::PeriodDoubling)
            .map(|(_, s)| s.clone())
            .collect();
        let parent_problem = problem_of(&problem, parent.period);
        let followable = parent.period * 2 <= spec.options.max_period;
        for sp in doublings.iter().filter(|_| followable) {
            // A branch followed from one doubling often ends at another.
            if known(&diagram, parent_problem.period * 2, sp) {
                continue;
            }
            if diagram.interrupted() {
                break;
            }
            let id = diagram.branches.len();
            match switch(&parent_problem, sp, &doublings, spec, (id, next), progress) {
                Ok(child) => diagram.branches.push(child),
                Err(e) => diagram.notes.push(format!("branch {next}: {e}")),
            }
        }
        next += 1;
    }
    Ok(diagram)
}

fn problem_of(base: &Problem, period: u32) -> Problem {
    Problem { period, ..base.clone() }
}

/// The orbit at `u0` with the parameter held, and its tangent (towards a larger parameter).
fn start_point(problem: &Problem, u0: &Unknowns) -> Result<BranchPoint> {
    let e = unit(STATE_DIM);
    let (u, ev, it) = correct(problem, u0, &e, &problem_options())?;
    let t = tangent(&ev, &e)?;
    branch_point(problem, u, ev, t, it)
}

fn problem_options() -> super::corrector::CorrectorOptions {
    super::corrector::CorrectorOptions {
        max_iterations: 25,
        ..Default::default()
    }
}

/// A branch followed from `first` both ways (one way when it starts at an end).
fn two_way(problem: &Problem, first: BranchPoint, spec: &Spec, id: usize, progress: &mut Progress) -> Result<Branch> {
    let bounds = spec.range;
    let period = problem.period;
    let mut on_point = |p: &BranchPoint| progress(id, period, p);
    let mut back = first.clone();
    back.tangent = -back.tangent;
    let (mut points, mut special, ending) = follow(problem, Start::at(first), bounds, &spec.options, &mut on_point)?;
    let mut start_ending = None;
    if back.lambda > bounds.0 && !matches!(ending, Ending::Closed | Ending::Interrupted) {
        let (b_points, b_special, b_ending) = follow(problem, Start::at(back), bounds, &spec.options, &mut on_point)?;
        start_ending = Some(b_ending);
        // The backward part reversed, then the forward part (which repeats the start).
        let offset = b_points.len() - 1;
        let mut all: Vec<BranchPoint> = b_points.into_iter().rev().collect();
        all.extend(points.into_iter().skip(1));
        // Found going backwards: what was after the point is before it now.
        let reversed = |(i, mut s): (usize, SpecialPoint)| {
            std::mem::swap(&mut s.stable_before, &mut s.stable_after);
            (offset - i - 1, s)
        };
        let mut sp: Vec<(usize, SpecialPoint)> = b_special.into_iter().map(reversed).rev().collect();
        sp.extend(special.into_iter().map(|(i, s)| (i + offset, s)));
        (points, special) = (all, sp);
    }
    Ok(Branch {
        id,
        period,
        points,
        special,
        ending,
        start_ending,
        parent: None,
    })
}

/// Whether a branch of `period` already starts or ends at the period doubling `sp`.
fn known(d: &Diagram, period: u32, sp: &SpecialPoint) -> bool {
    d.branches.iter().any(|o| {
        o.period == period
            && [o.points.first(), o.points.last()]
                .into_iter()
                .flatten()
                .any(|q| (q.lambda - sp.point.lambda).abs() < 1e-9 && (q.y() - sp.point.y()).amax() < 1e-9)
    })
}

/// The eigenvector of M for its multiplier nearest −1, across the neutral direction.
fn doubling_direction(sp: &SpecialPoint, problem: &Problem) -> Result<State> {
    let (model, _) = problem.model(sp.point.lambda)?;
    let m = sp.point.monodromy + super::variational::Matrix::identity();
    let svd = m.svd(false, true);
    let v_t = svd.v_t.expect("asked for");
    let i = svd.singular_values.imin();
    let mut v: State = v_t.row(i).transpose();
    model.remove_neutral_rotation(&mut v);
    Ok(v.normalize())
}

/// Switches from the period doubling `sp` of a branch of `problem` onto the branch of
/// twice the period, and follows that.
fn switch(
    problem: &Problem,
    sp: &SpecialPoint,
    doublings: &[SpecialPoint],
    spec: &Spec,
    (id, parent): (usize, usize),
    progress: &mut Progress,
) -> Result<Branch> {
    let v = doubling_direction(sp, problem)?;
    let doubled = problem_of(problem, problem.period * 2);
    let t1 = sp.point.tangent;
    let mut w = Unknowns::zeros();
    w.fixed_rows_mut::<STATE_DIM>(0).copy_from(&v);
    w -= t1 * t1.dot(&w);
    let w = w.normalize();
    let mut last_error = String::new();
    // The new branch's amplitude grows like the square root of the parameter's distance:
    // a first step of the usual size, then shorter and longer ones.
    for ds in [1.0, 0.3, 3.0, 0.1, 0.03].map(|f| f * spec.options.ds_initial) {
        let pred = sp.point.u + w * ds;
        match correct(&doubled, &pred, &w, &spec.options.corrector) {
            Ok((u, ev, it)) if !is_period(&doubled, &u, problem.period)? => {
                let t = tangent(&ev, &w)?;
                let first = branch_point(&doubled, u, ev, t, it)?;
                let period = doubled.period;
                let mut on_point = |p: &BranchPoint| progress(id, period, p);
                let start = Start {
                    point: first,
                    birth: Some(birth_point(&doubled, sp, w)?),
                    parent_doublings: doublings.to_vec(),
                };
                let (points, special, ending) = follow(&doubled, start, spec.range, &spec.options, &mut on_point)?;
                return Ok(Branch {
                    id,
                    period,
                    points,
                    special,
                    ending,
                    start_ending: None,
                    parent: Some(parent),
                });
            }
            Ok(_) => last_error = "the corrector fell back onto the branch of half the period".into(),
            Err(e) => last_error = e.to_string(),
        }
    }
    Err(Error::InvalidArgument(format!(
        "branch switching at the period doubling at {}: {last_error}",
        sp.point.lambda
    )))
}

/// The period doubling itself as the first point of the new branch.
fn birth_point(doubled: &Problem, sp: &SpecialPoint, w: Unknowns) -> Result<BranchPoint> {
    let ev = doubled.evaluate(&sp.point.u)?;
    branch_point(doubled, sp.point.u, ev, w, 0)
}

/// Whether the orbit at `u` of a problem of period 2k closes after k periods already.
fn is_period(doubled: &Problem, u: &Unknowns, k: u32) -> Result<bool> {
    let lambda = doubled.lambda(u[STATE_DIM]);
    let (model, duration) = doubled.model(lambda)?;
    let y: State = u.fixed_rows::<STATE_DIM>(0).into_owned();
    let half = flow_state(
        &model,
        0.0,
        &y,
        duration * f64::from(k) / f64::from(doubled.period),
        &doubled.flow,
    )?;
    let mut d = half - y;
    model.remove_neutral_rotation(&mut d);
    Ok(d.amax() < 1e-6 * y.amax().max(1.0))
}

/// The brute-force two-way sweep of `spec`'s interval with `points` points: up and down
/// (along ω, or along the SI parameter at its fixed ω, each point's `omega()` then holding
/// the parameter's value), each a continuation from its neighbour, every branch's points
/// in ascending order. Stops before the next point once `stop` is set.
pub fn two_way_sweep(
    params: &Params,
    spec: &Spec,
    points: usize,
    opts: &PointOptions,
    progress: &(dyn Fn(&SweepPoint) + Sync),
    stop: &AtomicBool,
) -> Result<Vec<SweepPoint>> {
    let (lo, hi) = spec.range;
    let grid = crate::bifurcation::linear_grid(lo, hi, points.max(2));
    match &spec.parameter {
        Parameter::Omega => {
            let sweep = SweepOptions {
                point: opts.clone(),
                chunks: 1,
            };
            crate::bifurcation::sweep(
                params,
                &grid,
                &[SweepBranch::Up, SweepBranch::Down],
                &sweep,
                progress,
                stop,
            )
        }
        Parameter::Si { name, omega, .. } => {
            let down: Vec<f64> = grid.iter().rev().copied().collect();
            let run = |branch, values: &[f64]| {
                Run::new(opts)
                    .progress(progress)
                    .stop(stop)
                    .along_parameter(params, (name, *omega), branch, values)
            };
            let (up_points, down_points) =
                rayon::join(|| run(SweepBranch::Up, &grid), || run(SweepBranch::Down, &down));
            // The points' abscissa: the parameter's value (each branch's points are a
            // prefix of its values, in sweep order).
            let along = |mut pts: Vec<SweepPoint>, values: &[f64]| {
                for (p, v) in pts.iter_mut().zip(values) {
                    p.result.omega = *v;
                }
                pts
            };
            let mut all = along(up_points?, &grid);
            all.extend(along(down_points?, &down).into_iter().rev());
            Ok(all)
        }
    }
}
