//! Following one branch of periodic orbits by pseudo-arclength continuation: predict along
//! the tangent, correct on the hyperplane through the prediction orthogonal to it, adapt the
//! step to how hard the corrector worked. Folds are passed like any other point (the
//! arclength, not the parameter, moves on). Between every two points the test functions of
//! [`super::special`] are compared, and each sign change is refined.

use super::corrector::{BranchPoint, CorrectorOptions, branch_point, correct, correct_near, tangent};
use super::problem::{Problem, Unknowns};
use super::special::{Kind, SpecialPoint, Tests, crossed, refine, tests};
use nalgebra::Complex;
use wormgear::dof::STATE_DIM;
use wormgear::error::{Error, Result};

/// Settings of the continuation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContinuationOptions {
    pub corrector: CorrectorOptions,
    /// Arclength steps in the scaled unknowns (y, λ / scale).
    pub ds_initial: f64,
    pub ds_min: f64,
    pub ds_max: f64,
    /// Points per branch at the most.
    pub max_points: usize,
    /// Special points are refined until the parameter is bracketed to this, relative to the
    /// continuation interval's length.
    pub refine_tolerance: f64,
    /// Period doublings are followed onto the branch of twice the period up to this period.
    pub max_period: u32,
}

impl Default for ContinuationOptions {
    fn default() -> Self {
        Self {
            corrector: CorrectorOptions::default(),
            ds_initial: 0.01,
            ds_min: 1e-6,
            ds_max: 0.03,
            max_points: 4000,
            refine_tolerance: 1e-7,
            max_period: 8,
        }
    }
}

/// Why a branch ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Ending {
    /// It reached this end of the continuation interval.
    Bound(f64),
    /// It returned to the branch of half its period (the period doubling undone).
    Collapsed,
    /// It came back to its first point: a closed branch.
    Closed,
    /// The corrector failed even with the smallest step.
    Lost(String),
    MaxPoints,
    Interrupted,
}

impl Ending {
    pub fn describe(&self) -> String {
        match self {
            Ending::Bound(l) => format!("reached the end of the interval at {l}"),
            Ending::Collapsed => "returned to the branch of half its period".into(),
            Ending::Closed => "closed on its first point".into(),
            Ending::Lost(why) => format!("lost: {why}"),
            Ending::MaxPoints => "stopped at the point budget".into(),
            Ending::Interrupted => "interrupted".into(),
        }
    }
}

/// One continued branch.
#[derive(Clone, Debug)]
pub struct Branch {
    pub id: usize,
    pub period: u32,
    pub points: Vec<BranchPoint>,
    /// The special points, each after the point of `points` it was found after.
    pub special: Vec<(usize, SpecialPoint)>,
    /// How the branch ended in the direction it was followed, and (for a branch followed
    /// both ways from its start) how it ended in the other.
    pub ending: Ending,
    pub start_ending: Option<Ending>,
    /// The branch and period doubling it was born at (None for a branch started from a
    /// settled simulation).
    pub parent: Option<usize>,
}

impl Branch {
    /// The special points found after point `i` (in the files and figures they follow it);
    /// a collapse is left out: it is the branch's last point.
    pub fn special_after(&self, i: usize) -> impl Iterator<Item = &SpecialPoint> {
        self.special
            .iter()
            .filter(move |(at, s)| *at == i && s.kind != Kind::Collapse)
            .map(|(_, s)| s)
    }
}

/// A followed branch: its points, its special points (each after the point it was found
/// after) and how it ended.
pub type Followed = (Vec<BranchPoint>, Vec<(usize, SpecialPoint)>, Ending);

/// What [`follow`] reports after every point; returning false stops the branch.
pub type OnPoint<'a> = dyn FnMut(&BranchPoint) -> bool + 'a;

/// One branch's continuation state.
struct Follower<'a> {
    problem: &'a Problem,
    o: &'a ContinuationOptions,
    bounds: (f64, f64),
    points: Vec<BranchPoint>,
    tests: Tests,
    special: Vec<(usize, SpecialPoint)>,
    ds: f64,
    parent_doublings: Vec<SpecialPoint>,
    /// The point (by count) the last leap was tried from, and the leap being tried.
    leapt_from: Option<usize>,
    leaping: Option<usize>,
    /// A step failed: Newton's method, not the chord, until one succeeds.
    retrying: bool,
}

/// Where a branch starts.
#[derive(Clone, Debug)]
pub struct Start {
    /// The first point to continue from (its tangent gives the direction).
    pub point: BranchPoint,
    /// For a branch born at a period doubling: that point of the branch of half the
    /// period, as an orbit of this one. It comes first, and the interval from it to `point`
    /// is tested too.
    pub birth: Option<BranchPoint>,
    /// The period doublings of the branch of half the period: a collapse ends at the one it
    /// finds, which is known exactly already.
    pub parent_doublings: Vec<SpecialPoint>,
}

impl Start {
    pub fn at(point: BranchPoint) -> Self {
        Self {
            point,
            birth: None,
            parent_doublings: Vec::new(),
        }
    }
}

/// Follows the branch of `problem` from `start` (its tangent gives the direction) until it
/// leaves `bounds` (the parameter's interval) or ends otherwise.
pub fn follow(
    problem: &Problem,
    start: Start,
    bounds: (f64, f64),
    o: &ContinuationOptions,
    on_point: &mut OnPoint,
) -> Result<Followed> {
    let first = start.birth.as_ref().unwrap_or(&start.point);
    let tests = tests(problem, first)?;
    let mut f = Follower {
        problem,
        o,
        bounds,
        points: vec![first.clone()],
        tests,
        special: Vec::new(),
        ds: o.ds_initial,
        parent_doublings: start.parent_doublings,
        leapt_from: None,
        leaping: None,
        retrying: false,
    };
    if let Some(birth) = &start.birth {
        // At the birth the tangent has no parameter component and the half-period shift
        // is zero: neither the fold's nor the collapse's test means anything there.
        if let Some(ending) = f.accept(birth, start.point, &[Kind::Fold, Kind::Collapse])? {
            return Ok((f.points, f.special, ending));
        }
    }
    let ending = loop {
        if f.points.len() >= o.max_points {
            break Ending::MaxPoints;
        }
        let before = f.points.len();
        match f.advance()? {
            Some(ending) => break ending,
            // Once per new orbit (a failed step adds none).
            None if f.points.len() > before && !on_point(f.last()) => break Ending::Interrupted,
            None => {}
        }
    };
    Ok((f.points, f.special, ending))
}

impl Follower<'_> {
    fn last(&self) -> &BranchPoint {
        self.points.last().expect("a branch has its start")
    }

    /// One step: a new point, or the branch's end.
    fn advance(&mut self) -> Result<Option<Ending>> {
        let a = self.last().clone();
        let pred = a.u + a.tangent * self.ds;
        // After a failed step, Newton's method until a step succeeds: the chord's held
        // Jacobian is the first to fail where the branch is not smooth.
        let attempt = if self.retrying {
            correct(self.problem, &pred, &a.tangent, &self.o.corrector)
        } else {
            correct_near(self.problem, &pred, &a.tangent, &a, &self.o.corrector)
        }
        .and_then(|(u, ev, it)| Ok((u, tangent(&ev, &a.tangent)?, ev, it)));
        let (u, t, ev, it) = match attempt {
            Ok(found) => found,
            Err(e) => return Ok(self.shrink(&e.to_string())),
        };
        // A corrector that went far, or a tangent that turned sharply, may have jumped to
        // another branch: retry shorter.
        if ((u - a.u).norm() > 2.0 * self.ds || t.dot(&a.tangent) < 0.8) && self.ds > 16.0 * self.o.ds_min {
            return Ok(self.shrink("the step left the branch"));
        }
        let p = branch_point(self.problem, u, ev, t, it)?;
        // On a branch of doubled period the same orbit shifted by half its period is
        // another solution; a long step (a leap) can land on it.
        if let Some(d) = self.tests.half_shift() {
            let (ya, yp) = (a.y(), p.y());
            if (yp - ya - d).amax() < (yp - ya).amax() {
                return Ok(self.shrink("the step landed on the orbit shifted by half its period"));
            }
        }
        // Multipliers that moved far may have crossed the unit circle twice (a narrow
        // window between two period doublings), which no sign change shows: shorter.
        if multiplier_change(&a.multipliers, &p.multipliers) > MAX_MULTIPLIER_CHANGE
            && self.ds > 16.0 * self.o.ds_min
            && self.leaping.is_none()
        {
            return Ok(self.shrink("the multipliers moved too far"));
        }
        let (lo, hi) = self.bounds;
        if !(lo..=hi).contains(&p.lambda) {
            let bound = if p.lambda > hi { hi } else { lo };
            let end = self.land(&a, &p, bound)?;
            if let Some(ending) = self.accept(&a, end, &[])? {
                return Ok(Some(ending));
            }
            return Ok(Some(Ending::Bound(bound)));
        }
        self.leaping = None;
        self.retrying = false;
        if let Some(ending) = self.accept(&a, p, &[])? {
            return Ok(Some(ending));
        }
        self.ds = next_step(self.ds, it, self.o.ds_max);
        let first = &self.points[0];
        if self.points.len() > 10 && (self.last().u - first.u).norm() < 0.5 * self.ds {
            return Ok(Some(Ending::Closed));
        }
        Ok(None)
    }

    /// A failed step: the next is half as long. Below the smallest step, one leap from
    /// each point: steps of the sizes of [`LEAPS`] (in first steps), each with the checks of
    /// a jump to another branch. The corrector can stall for the smallest steps at a point
    /// where the period map is not smooth (an orbit that touches a contact surface at an
    /// extreme inside the period, where the multipliers jump, or where a contact too short
    /// for the event locator to resolve every time comes or goes), and a longer step lands
    /// beyond it.
    fn shrink(&mut self, why: &str) -> Option<Ending> {
        self.retrying = true;
        let lost = |ds: f64| Some(Ending::Lost(format!("{why} (step {ds:.1e})")));
        if let Some(k) = self.leaping {
            let Some(next) = LEAPS.get(k + 1) else {
                self.leaping = None;
                return lost(self.ds);
            };
            self.leaping = Some(k + 1);
            self.ds = next * self.o.ds_initial;
            return None;
        }
        self.ds /= 2.0;
        if self.ds >= self.o.ds_min {
            return None;
        }
        if self.leapt_from == Some(self.points.len()) {
            return lost(self.ds);
        }
        self.leapt_from = Some(self.points.len());
        self.leaping = Some(0);
        self.ds = LEAPS[0] * self.o.ds_initial;
        None
    }

    /// A collapse is the period doubling of the branch of half the period, which that
    /// branch has refined already (a collapse's own test function is flat there: the
    /// shift shrinks like the square root of the parameter's distance). The collapse takes
    /// that point, as an orbit of this branch, when it is near.
    fn snap_to_parent(&self, mut sp: SpecialPoint) -> Result<SpecialPoint> {
        let y = sp.point.y();
        let near = |q: &&SpecialPoint| {
            (q.point.lambda - sp.point.lambda).abs() <= 1e-3 * self.problem.scale.abs()
                && (q.point.y() - y).amax() <= 1e-2 * y.amax().max(1.0)
        };
        let Some(q) = self.parent_doublings.iter().find(near) else {
            return Ok(sp);
        };
        let ev = self.problem.evaluate(&q.point.u)?;
        sp.point = branch_point(self.problem, q.point.u, ev, sp.point.tangent, 0)?;
        sp.refined_to = q.refined_to;
        sp.multiplier = q.multiplier.map(|m| m * m);
        Ok(sp)
    }

    /// The point where the branch leaves the interval at `bound`, between `a` (inside) and
    /// `p` (outside): the corrector with the parameter held at the bound.
    fn land(&self, a: &BranchPoint, p: &BranchPoint, bound: f64) -> Result<BranchPoint> {
        let frac = (bound - a.lambda) / (p.lambda - a.lambda);
        let mut pred = a.u + (p.u - a.u) * frac;
        pred[STATE_DIM] = self.problem.mu(bound);
        let mut c = Unknowns::zeros();
        c[STATE_DIM] = 1.0;
        let (u, ev, it) = correct_near(self.problem, &pred, &c, a, &self.o.corrector)?;
        let t = tangent(&ev, &a.tangent)?;
        branch_point(self.problem, u, ev, t, it)
    }

    /// Adds `p` after `a`, with the special points between them; a branch of doubled period
    /// that meets the branch of half its period ends there.
    fn accept(&mut self, a: &BranchPoint, p: BranchPoint, skip: &[Kind]) -> Result<Option<Ending>> {
        let tp = tests(self.problem, &p)?;
        let s_b = a.tangent.dot(&(p.u - a.u));
        let tolerance = self.o.refine_tolerance * self.problem.scale.abs();
        let mut found = Vec::new();
        for kind in crossed(&self.tests, &tp).into_iter().filter(|k| !skip.contains(k)) {
            let sp = refine(
                self.problem,
                kind,
                (a, &self.tests),
                (&p, &tp),
                s_b,
                &self.o.corrector,
                tolerance,
            )?;
            found.push((a.tangent.dot(&(sp.point.u - a.u)), sp));
        }
        found.sort_by(|x, y| x.0.total_cmp(&y.0));
        let at = self.points.len() - 1;
        for (_, sp) in found {
            if sp.kind == Kind::Collapse {
                let sp = self.snap_to_parent(sp)?;
                // The parameter turns where the branch meets the branch of half its period
                // (the orbits come in pairs on either side of it), and the fold test shows
                // that turn, a step before the collapse's own test when the step is short:
                // it is not a fold.
                let near = 1e-4 * self.problem.scale.abs();
                self.special
                    .retain(|(_, s)| !(s.kind == Kind::Fold && (s.point.lambda - sp.point.lambda).abs() <= near));
                self.points.push(sp.point.clone());
                self.special.push((at, sp));
                return Ok(Some(Ending::Collapsed));
            }
            self.special.push((at, sp));
        }
        self.points.push(p);
        self.tests = tp;
        Ok(None)
    }
}

/// The sizes of a leap past a point where the corrector stalls, in first steps.
const LEAPS: [f64; 4] = [1.0, 3.0, 0.3, 10.0];

/// The largest distance a multiplier may move in one step.
const MAX_MULTIPLIER_CHANGE: f64 = 0.1;

/// How far the multipliers moved from `a` to `b`: the largest distance from one of `b`'s to
/// the nearest of `a`'s.
/// The next arclength step after a point the chord corrector took `it` iterations for:
/// three for a predictor close to the curve (it contracts linearly), more where the
/// Jacobian changes fast. Branches and curves of special points adapt the same way.
pub(crate) fn next_step(ds: f64, it: u32, ds_max: f64) -> f64 {
    if it <= 3 {
        (ds * 1.5).min(ds_max)
    } else if it >= 7 {
        ds * 0.7
    } else {
        ds
    }
}

pub(crate) fn multiplier_change(a: &[Complex<f64>], b: &[Complex<f64>]) -> f64 {
    b.iter()
        .map(|m| a.iter().map(|n| (m - n).norm()).fold(f64::INFINITY, f64::min))
        .fold(0.0, f64::max)
}

/// The error of a start that is not a periodic orbit.
pub fn not_periodic(lambda: f64, motion: &str) -> Error {
    Error::InvalidArgument(format!(
        "the settled motion at {lambda} is {motion}, not periodic: start the continuation where it is (--start)"
    ))
}
