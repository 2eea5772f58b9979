//! Bifurcation diagrams over the mesh frequency: sweeps with continuation, and the detection
//! of grazing, jumps, period doubling and chaos from the swept points.
//!
//! Continuation: along a branch each ω starts from its neighbour's end state, so that the
//! up and down sweeps follow coexisting attractors and hysteresis shows. By default each
//! branch is one seamless continuation, so the result does not depend on the machine: the
//! parallelism comes from independent sequences (the two branches here; the damping values
//! of a damping study, the other parameter of a map). [`SweepOptions::chunks`] > 1 splits
//! each branch into contiguous chunks that run in parallel, each starting from the static
//! equilibrium: faster on many cores, but a chunk's seam is a place where the branch may
//! switch attractor, so results change with the number of chunks.
//!
//! A point whose integration fails does not end the sweep: it is kept with
//! [`Status::Failed`], and its branch continues from the static equilibrium.

use crate::settings::SweepOptions;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use wormgear::analysis::Motion;
use wormgear::error::{Error, Result};
use wormgear::model::State;
use wormgear::params::Params;
use wormgear::settle::{PointOptions, PointResult, Status, run_point};

/// Sweep direction.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Branch {
    Up,
    Down,
}

impl Branch {
    pub fn name(self) -> &'static str {
        match self {
            Branch::Up => "up",
            Branch::Down => "down",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        [Branch::Up, Branch::Down].into_iter().find(|b| b.name() == name)
    }
}

/// Where a swept point started.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Start {
    /// From the previous point's end state.
    Continued,
    /// From the static equilibrium: the first point of a chunk, or after a failed point.
    Equilibrium,
}

impl Start {
    pub fn name(self) -> &'static str {
        match self {
            Start::Continued => "continued",
            Start::Equilibrium => "equilibrium",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        [Start::Continued, Start::Equilibrium]
            .into_iter()
            .find(|s| s.name() == name)
    }
}

/// One swept point.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepPoint {
    pub branch: Branch,
    pub start: Start,
    pub result: PointResult,
}

impl SweepPoint {
    pub fn omega(&self) -> f64 {
        self.result.omega
    }
    pub fn motion(&self) -> Motion {
        self.result.motion()
    }
    pub fn is_ok(&self) -> bool {
        self.result.status == Status::Ok
    }
}

/// `points` values from `min` to `max` inclusive.
pub fn omega_grid(min: f64, max: f64, points: usize) -> Result<Vec<f64>> {
    if !(min.is_finite() && max.is_finite() && min > 0.0 && max > min) {
        return Err(Error::InvalidArgument(format!(
            "omega range {min}:{max} must satisfy 0 < min < max, both finite"
        )));
    }
    if points < 2 {
        return Err(Error::InvalidArgument(format!(
            "{points} omega points: at least 2 are needed"
        )));
    }
    Ok(linear_grid(min, max, points))
}

/// `points` (>= 2) values from `min` to `max` inclusive, evenly spaced: the grid of every
/// range the CLI and the Python package take (`MIN:MAX:POINTS`), computed one way.
pub fn linear_grid(min: f64, max: f64, points: usize) -> Vec<f64> {
    let last = points.saturating_sub(1).max(1) as f64;
    (0..points).map(|i| min + (max - min) * i as f64 / last).collect()
}

/// How a continuation runs: its point options, who sees each point as it finishes, when it
/// stops, and where its first point starts. One context for every way a continuation is
/// run (along ω or a parameter; stoppable by Ctrl-C; resumed from a saved end state):
///
/// ```ignore
/// let pts = Run::new(&opts.point).progress(&on_point).stop(&STOP).along_omega(&p, Branch::Up, &omegas);
/// ```
#[derive(Clone, Copy)]
pub struct Run<'a> {
    opts: &'a PointOptions,
    progress: &'a (dyn Fn(&SweepPoint) + Sync),
    stop: &'a AtomicBool,
    initial: Option<&'a State>,
}

/// A stop flag that is never set.
static NEVER: AtomicBool = AtomicBool::new(false);

impl<'a> Run<'a> {
    /// With `opts`, seen by no one, never stopped, from the static equilibrium.
    pub fn new(opts: &'a PointOptions) -> Self {
        Run {
            opts,
            progress: &|_| {},
            stop: &NEVER,
            initial: None,
        }
    }

    /// `progress` sees every point as it finishes.
    pub fn progress(self, progress: &'a (dyn Fn(&SweepPoint) + Sync)) -> Self {
        Run { progress, ..self }
    }

    /// Stops before the next point once `stop` is set (the points in flight finish; the
    /// result holds the points that ran, in sweep order).
    pub fn stop(self, stop: &'a AtomicBool) -> Self {
        Run { stop, ..self }
    }

    /// The first point starts from `initial` (the end state of the point before it, as a
    /// resumed sweep has it) instead of the static equilibrium: with the end state of an
    /// interrupted continuation's last point, the points that follow are those the
    /// uninterrupted continuation would have computed, bit for bit.
    pub fn from(self, initial: Option<&'a State>) -> Self {
        Run { initial, ..self }
    }

    /// Runs `omegas` in order as one continuation. A failed point is kept (status failed)
    /// and the next one starts from the static equilibrium, with the transient bound doubled
    /// as for any start from equilibrium.
    pub fn along_omega(&self, params: &Params, branch: Branch, omegas: &[f64]) -> Vec<SweepPoint> {
        self.along(omegas.iter().map(|&w| (params.clone(), w)), branch)
    }

    /// One continuation along `values` of the parameter `name` at the fixed mesh frequency
    /// `omega`: each point starts from the previous one's end state, as along ω. A value
    /// the parameter refuses is an error before anything runs.
    pub fn along_parameter(
        &self,
        params: &Params,
        (name, omega): (&str, f64),
        branch: Branch,
        values: &[f64],
    ) -> Result<Vec<SweepPoint>> {
        let mut steps = Vec::with_capacity(values.len());
        for &v in values {
            let mut p = params.clone();
            p.set(name, v)?;
            p.validate()?;
            steps.push((p, omega));
        }
        Ok(self.along(steps.into_iter(), branch))
    }

    fn along(&self, steps: impl Iterator<Item = (Params, f64)>, branch: Branch) -> Vec<SweepPoint> {
        continue_along(
            steps,
            branch,
            self.opts,
            self.progress,
            self.stop,
            self.initial.copied(),
        )
    }
}

/// The continuation loop: runs `(parameters, ω)` in order, each from the previous end state.
/// A failed point is kept (status failed) and the next one starts from the static
/// equilibrium, with the transient bound doubled as for any start from equilibrium.
fn continue_along(
    steps: impl Iterator<Item = (Params, f64)>,
    branch: Branch,
    opts: &PointOptions,
    progress: &(dyn Fn(&SweepPoint) + Sync),
    stop: &AtomicBool,
    initial: Option<State>,
) -> Vec<SweepPoint> {
    let mut out = Vec::new();
    let mut state = initial;
    for step in steps {
        if stop.load(Ordering::Relaxed) {
            break;
        }
        let (params, omega) = step;
        let start = if state.is_some() {
            Start::Continued
        } else {
            Start::Equilibrium
        };
        let mut o = opts.clone();
        if start == Start::Equilibrium {
            o.transient_max = o.transient_max.saturating_mul(2);
            o.transient_min = o.transient_min.saturating_mul(2);
            o.transient_converging_max = o.transient_converging_max.max(o.transient_max);
            o.chaotic_transient = o.chaotic_transient.saturating_mul(2);
        }
        let result = match run_point(&params, omega, state.as_ref(), &o) {
            Ok(r) => {
                state = Some(r.end_state);
                r
            }
            Err(e) => {
                state = None;
                PointResult::failed(omega, e)
            }
        };
        let p = SweepPoint { branch, start, result };
        progress(&p);
        out.push(p);
    }
    out
}

/// Sweeps `grid` (ascending) along each of `branches`; `progress` sees every point as it
/// finishes, and every continuation stops before its next point once `stop` is set (the
/// result then holds the points that ran, each branch a prefix of its sweep order). The
/// result holds every branch's points in ascending ω, branches in the order asked for. Only
/// invalid options or grids are errors; failed points are in the result.
pub fn sweep(
    params: &Params,
    grid: &[f64],
    branches: &[Branch],
    opts: &SweepOptions,
    progress: &(dyn Fn(&SweepPoint) + Sync),
    stop: &AtomicBool,
) -> Result<Vec<SweepPoint>> {
    opts.point.validate()?;
    params.validate()?;
    if grid.is_empty() || grid.iter().any(|w| !(w.is_finite() && *w > 0.0)) {
        return Err(Error::InvalidArgument(
            "the omega grid must be non-empty, finite and > 0".into(),
        ));
    }
    if grid.windows(2).any(|w| w[0] >= w[1]) {
        return Err(Error::InvalidArgument(
            "the omega grid must be strictly ascending".into(),
        ));
    }
    if opts.chunks == 0 {
        return Err(Error::InvalidOption {
            field: "chunks",
            reason: "must be >= 1 (1: one seamless continuation per branch)".into(),
        });
    }
    let per_chunk = grid.len().div_ceil(opts.chunks).max(1);
    // Tasks: (branch, the chunk's ω values in sweep order).
    let mut tasks: Vec<(Branch, Vec<f64>)> = Vec::new();
    for &b in branches {
        for chunk in grid.chunks(per_chunk) {
            let mut c = chunk.to_vec();
            if b == Branch::Down {
                c.reverse();
            }
            tasks.push((b, c));
        }
    }
    let results: Vec<Vec<SweepPoint>> = tasks
        .par_iter()
        .map(|(branch, omegas)| {
            Run::new(&opts.point)
                .progress(progress)
                .stop(stop)
                .along_omega(params, *branch, omegas)
        })
        .collect();
    let mut ordered = Vec::with_capacity(grid.len() * branches.len());
    for &b in branches {
        let mut pts: Vec<SweepPoint> = results.iter().flatten().filter(|p| p.branch == b).cloned().collect();
        pts.sort_by(|x, y| x.omega().total_cmp(&y.omega()));
        ordered.extend(pts);
    }
    Ok(ordered)
}

/// A detected bifurcation.
#[derive(Clone, Debug, PartialEq)]
pub struct Bifurcation {
    pub kind: Kind,
    /// Location: the first point after the change (interpolated for grazing).
    pub omega: f64,
    pub branch: Branch,
    pub detail: String,
    /// The spacing of the classified points that bracket it: the location is known to ±
    /// this (wider where unsettled or failed points lie between).
    pub resolution: f64,
    /// Fewer than 3 classified points on one side of it along its branch: a detection that
    /// rests on little evidence.
    pub coarse: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Kind {
    /// min xn over a period reaches +b: the teeth start to separate.
    Grazing,
    /// The response changes discontinuously with the same period, or the branches differ.
    Jump,
    PeriodDoubling,
    InversePeriodDoubling,
    ChaosOnset,
    ChaosEnd,
}

impl Kind {
    pub fn name(self) -> &'static str {
        match self {
            Kind::Grazing => "grazing",
            Kind::Jump => "jump",
            Kind::PeriodDoubling => "period doubling",
            Kind::InversePeriodDoubling => "inverse period doubling",
            Kind::ChaosOnset => "chaos onset",
            Kind::ChaosEnd => "chaos end",
        }
    }
}

/// The seed's reported bifurcations for ξp = 0.08 (the seed's text; docs/reproduction.md).
pub const SEED_BIFURCATIONS: &[(Kind, f64)] = &[
    (Kind::Grazing, 0.5089),
    (Kind::Jump, 0.5673),
    (Kind::PeriodDoubling, 0.8736),
    (Kind::ChaosOnset, 1.3),
    (Kind::ChaosEnd, 1.7195),
];

/// Mean section value of xn, the quantity whose discontinuities are jumps.
fn section_mean(p: &PointResult) -> f64 {
    p.section.iter().map(|s| s[0]).sum::<f64>() / p.section.len().max(1) as f64
}

/// Detects bifurcations along each branch and where the branches disagree, from the
/// classified points only (status ok; unsettled and failed points are gaps). `b` is the
/// dimensionless backlash; `jump_threshold` is the change in the mean section xn (units of
/// b_c) that counts as a jump between neighbours.
pub fn detect(points: &[SweepPoint], b: f64, jump_threshold: f64) -> Vec<Bifurcation> {
    let mut found = Vec::new();
    for branch in [Branch::Up, Branch::Down] {
        let pts: Vec<&SweepPoint> = points.iter().filter(|p| p.branch == branch && p.is_ok()).collect();
        let means: Vec<f64> = pts.iter().map(|p| section_mean(&p.result)).collect();
        // A jump is a change that stands out from the changes on both sides (a steep but
        // smooth slope changes by similar amounts at neighbouring steps).
        let step = |i: usize| {
            if i + 1 < means.len() {
                (means[i + 1] - means[i]).abs()
            } else {
                0.0
            }
        };
        let stands_out = |i: usize| {
            let d = step(i);
            let left = if i > 0 { step(i - 1) } else { 0.0 };
            d > jump_threshold && d > 3.0 * left && d > 3.0 * step(i + 1)
        };
        for (i, w) in pts.windows(2).enumerate() {
            let (a, c) = (&w[0].result, &w[1].result);
            let (ma, mc) = (w[0].motion(), w[1].motion());
            // i + 1 points up to a, pts.len() - i - 1 from c on.
            let coarse = i + 1 < 3 || pts.len() - i - 1 < 3;
            let resolution = c.omega - a.omega;
            let push = |found: &mut Vec<Bifurcation>, kind, omega, detail: String| {
                found.push(Bifurcation {
                    kind,
                    omega,
                    branch,
                    detail,
                    resolution,
                    coarse,
                });
            };
            // Grazing: min xn crosses +b (either way), located by linear interpolation.
            let (ga, gc) = (a.xn_min - b, c.xn_min - b);
            if ga > 0.0 && gc <= 0.0 || ga <= 0.0 && gc > 0.0 {
                let omega = a.omega + (c.omega - a.omega) * ga / (ga - gc);
                let dir = if ga > 0.0 {
                    "teeth start to separate"
                } else {
                    "teeth stop separating"
                };
                push(&mut found, Kind::Grazing, omega, format!("min xn reaches b: {dir}"));
            }
            match (ma, mc) {
                (Motion::Periodic(p), Motion::Periodic(q)) if q == 2 * p => {
                    push(&mut found, Kind::PeriodDoubling, c.omega, format!("period {p} -> {q}"));
                }
                (Motion::Periodic(p), Motion::Periodic(q)) if p == 2 * q => push(
                    &mut found,
                    Kind::InversePeriodDoubling,
                    c.omega,
                    format!("period {p} -> {q}"),
                ),
                (Motion::Periodic(p), Motion::Periodic(q)) if p == q && stands_out(i) => {
                    let detail = format!(
                        "period {p}: section xn {:.3} -> {:.3}",
                        section_mean(a),
                        section_mean(c)
                    );
                    push(&mut found, Kind::Jump, c.omega, detail);
                }
                _ => {}
            }
        }
        found.extend(chaos_transitions(points, branch));
    }
    found.extend(hysteresis(points, jump_threshold));
    found.sort_by(|a, b| a.omega.total_cmp(&b.omega));
    found
}

/// Where chaos begins and ends along `branch`: a run of chaotic points and the classified
/// motion on each side of it, however many points between them did not settle (the
/// accumulation of a period-doubling cascade, where λ → 0 and no period up to the largest
/// tested recurs, is such a gap: issue 29, defect 6). Unsettled and failed points inside a
/// run do not end it. Each transition is located at its first point past the change, to ±
/// the distance from the last classified point before it.
fn chaos_transitions(points: &[SweepPoint], branch: Branch) -> Vec<Bifurcation> {
    let pts: Vec<&SweepPoint> = points.iter().filter(|p| p.branch == branch).collect();
    // The classified points (index into pts), chaotic or not.
    let classified: Vec<usize> = (0..pts.len()).filter(|&i| pts[i].is_ok()).collect();
    let chaotic = |i: usize| pts[i].motion() == Motion::Chaotic;
    let mut found = Vec::new();
    for (k, w) in classified.windows(2).enumerate() {
        let (a, c) = (w[0], w[1]);
        if chaotic(a) == chaotic(c) {
            continue;
        }
        let between = c - a - 1;
        let gap = if between > 0 {
            format!(
                " ({between} unsettled point{} between)",
                if between == 1 { "" } else { "s" }
            )
        } else {
            String::new()
        };
        let name = |m: Motion| match m {
            Motion::Periodic(n) => format!("period {n}"),
            other => other.label(),
        };
        let (kind, detail) = if chaotic(c) {
            (Kind::ChaosOnset, format!("{} -> chaos{gap}", name(pts[a].motion())))
        } else {
            (Kind::ChaosEnd, format!("chaos -> {}{gap}", name(pts[c].motion())))
        };
        found.push(Bifurcation {
            kind,
            omega: pts[c].omega(),
            branch,
            detail,
            resolution: pts[c].omega() - pts[a].omega(),
            coarse: k + 1 < 3 || classified.len() - k - 1 < 3,
        });
    }
    found
}

/// Where the up and down branches disagree at the same ω (different motion or section),
/// on the ω where both are classified: one jump at each end of every such interval.
fn hysteresis(points: &[SweepPoint], jump_threshold: f64) -> Vec<Bifurcation> {
    let up: Vec<&SweepPoint> = points.iter().filter(|p| p.branch == Branch::Up).collect();
    let down: Vec<&SweepPoint> = points.iter().filter(|p| p.branch == Branch::Down).collect();
    let mut found = Vec::new();
    if up.is_empty() || up.len() != down.len() {
        return found;
    }
    let pairs: Vec<(&SweepPoint, &SweepPoint)> = up
        .iter()
        .zip(&down)
        .filter(|(u, d)| u.is_ok() && d.is_ok())
        .map(|(u, d)| (*u, *d))
        .collect();
    let differs: Vec<bool> = pairs
        .iter()
        .map(|(u, d)| {
            u.motion() != d.motion() || (section_mean(&u.result) - section_mean(&d.result)).abs() > jump_threshold
        })
        .collect();
    let spacing = |i: usize| {
        let next = pairs.get(i + 1).map(|p| p.0.omega());
        let prev = i.checked_sub(1).map(|j| pairs[j].0.omega());
        let w = pairs[i].0.omega();
        next.map(|n| n - w).or(prev.map(|p| w - p)).unwrap_or(0.0)
    };
    let mut i = 0;
    while i < differs.len() {
        if differs[i] {
            let start = i;
            while i + 1 < differs.len() && differs[i + 1] {
                i += 1;
            }
            let (lo, hi) = (pairs[start].0.omega(), pairs[i].0.omega());
            let detail = format!("hysteresis: up and down branches differ on [{lo:.4}, {hi:.4}]");
            let coarse = start < 3 || differs.len() - i - 1 < 3;
            found.push(Bifurcation {
                kind: Kind::Jump,
                omega: lo,
                branch: Branch::Down,
                detail: detail.clone(),
                resolution: spacing(start),
                coarse,
            });
            if hi > lo {
                found.push(Bifurcation {
                    kind: Kind::Jump,
                    omega: hi,
                    branch: Branch::Up,
                    detail,
                    resolution: spacing(i),
                    coarse,
                });
            }
        }
        i += 1;
    }
    found
}

/// A seed value next to what this sweep found.
#[derive(Clone, Debug, PartialEq)]
pub struct SeedMatch {
    pub kind: Kind,
    pub seed: f64,
    /// The seed's value lies within the sweep's ω range.
    pub in_range: bool,
    /// The detection of the same kind nearest to the seed's value (none when out of range).
    pub found: Option<Bifurcation>,
}

/// Pairs each seed value inside `[min, max]` with the nearest detection of its kind; seed
/// values outside the range are reported as such, never matched.
pub fn compare_with_seed(found: &[Bifurcation], min: f64, max: f64) -> Vec<SeedMatch> {
    SEED_BIFURCATIONS
        .iter()
        .map(|&(kind, seed)| {
            let in_range = (min..=max).contains(&seed);
            let nearest = found
                .iter()
                .filter(|f| in_range && f.kind == kind)
                .min_by(|a, b| (a.omega - seed).abs().total_cmp(&(b.omega - seed).abs()))
                .cloned();
            SeedMatch {
                kind,
                seed,
                in_range,
                found: nearest,
            }
        })
        .collect()
}

/// Intervals of ω where a branch is chaotic: (start, end) of each run of chaotic points
/// (unsettled and failed points end a run).
pub fn chaotic_intervals(points: &[SweepPoint], branch: Branch) -> Vec<(f64, f64)> {
    let pts: Vec<&SweepPoint> = points.iter().filter(|p| p.branch == branch).collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < pts.len() {
        if pts[i].motion() == Motion::Chaotic {
            let start = pts[i].omega();
            while i + 1 < pts.len() && pts[i + 1].motion() == Motion::Chaotic {
                i += 1;
            }
            out.push((start, pts[i].omega()));
        }
        i += 1;
    }
    out
}
