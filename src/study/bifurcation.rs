//! Bifurcation diagrams over the mesh frequency: parallel sweeps with continuation, and the
//! detection of grazing, jumps, period doubling and chaos from the swept points.
//!
//! Continuation: along a branch each ω starts from its neighbour's end state, so that the
//! up and down sweeps follow coexisting attractors and hysteresis shows. For parallelism the
//! grid of each branch is split into contiguous chunks (one task each, run by rayon); the
//! first point of a chunk starts from the static equilibrium with a doubled transient. That
//! seam is the one place where a branch may switch attractor; with `chunks = 1` there is none.

use crate::analysis::{Motion, PointOptions, PointResult, run_point};
use crate::error::{Error, Result};
use crate::params::Params;
use rayon::prelude::*;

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
}

#[derive(Clone, Debug, PartialEq)]
pub struct SweepOptions {
    pub point: PointOptions,
    /// Contiguous chunks per branch (0: one per rayon thread).
    pub chunks: usize,
}

impl Default for SweepOptions {
    fn default() -> Self {
        Self {
            point: PointOptions {
                sim: crate::sim::SimOptions {
                    rtol: 1e-7,
                    atol: 1e-9,
                    record_events: false,
                    ..Default::default()
                },
                ..PointOptions::default()
            },
            chunks: 0,
        }
    }
}

/// One swept point.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepPoint {
    pub branch: Branch,
    pub result: PointResult,
}

impl SweepPoint {
    pub fn omega(&self) -> f64 {
        self.result.omega
    }
    pub fn motion(&self) -> Motion {
        self.result.motion()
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
    Ok((0..points)
        .map(|i| min + (max - min) * i as f64 / (points - 1) as f64)
        .collect())
}

/// Sweeps `grid` (ascending) along each of `branches`. `progress` is called once per point.
/// The result holds every branch's points in ascending ω.
pub fn sweep(
    params: &Params,
    grid: &[f64],
    branches: &[Branch],
    opts: &SweepOptions,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<SweepPoint>> {
    opts.point.validate()?;
    if grid.windows(2).any(|w| w[0] >= w[1]) {
        return Err(Error::InvalidArgument(
            "the omega grid must be strictly ascending".into(),
        ));
    }
    let chunks = if opts.chunks == 0 {
        rayon::current_num_threads()
    } else {
        opts.chunks
    };
    let per_chunk = grid.len().div_ceil(chunks.max(1)).max(1);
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
    let results: Vec<Result<Vec<SweepPoint>>> = tasks
        .par_iter()
        .map(|(branch, omegas)| {
            let mut out = Vec::with_capacity(omegas.len());
            let mut state = None;
            for (i, &omega) in omegas.iter().enumerate() {
                let mut o = opts.point.clone();
                if i == 0 {
                    o.transient_periods *= 2;
                }
                let r = run_point(params, omega, state.as_ref(), &o)
                    .map_err(|e| Error::InvalidArgument(format!("at omega = {omega} ({}): {e}", branch.name())))?;
                state = Some(r.end_state);
                out.push(SweepPoint {
                    branch: *branch,
                    result: r,
                });
                progress();
            }
            Ok(out)
        })
        .collect();
    let mut all = Vec::with_capacity(grid.len() * branches.len());
    for r in results {
        all.extend(r?);
    }
    all.sort_by(|a, b| {
        (a.branch.name(), a.omega())
            .partial_cmp(&(b.branch.name(), b.omega()))
            .expect("finite")
    });
    // Branch order as requested, ascending ω within each.
    let mut ordered = Vec::with_capacity(all.len());
    for &b in branches {
        ordered.extend(all.iter().filter(|p| p.branch == b).cloned());
    }
    Ok(ordered)
}

/// A detected bifurcation.
#[derive(Clone, Debug, PartialEq)]
pub struct Bifurcation {
    pub kind: Kind,
    /// Location, to the resolution of the sweep (interpolated for grazing).
    pub omega: f64,
    pub branch: Branch,
    pub detail: String,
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

/// The seed's reported bifurcations for ξp = 0.08 (MODEL.md §6).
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

/// Detects bifurcations along each branch (points of one branch in ascending ω) and where
/// the branches disagree. `b` is the dimensionless backlash; `jump_threshold` is the change
/// in the mean section xn (units of b_c) that counts as a jump between neighbours.
pub fn detect(points: &[SweepPoint], b: f64, jump_threshold: f64) -> Vec<Bifurcation> {
    let mut found = Vec::new();
    for branch in [Branch::Up, Branch::Down] {
        let pts: Vec<&SweepPoint> = points.iter().filter(|p| p.branch == branch).collect();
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
            let push = |found: &mut Vec<Bifurcation>, kind, omega, detail: String| {
                found.push(Bifurcation {
                    kind,
                    omega,
                    branch,
                    detail,
                })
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
                    push(&mut found, Kind::PeriodDoubling, c.omega, format!("period {p} -> {q}"))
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
                    push(&mut found, Kind::Jump, c.omega, detail)
                }
                (Motion::Periodic(p), Motion::Chaotic) => {
                    push(&mut found, Kind::ChaosOnset, c.omega, format!("period {p} -> chaos"))
                }
                (Motion::Chaotic, Motion::Periodic(q)) => {
                    push(&mut found, Kind::ChaosEnd, c.omega, format!("chaos -> period {q}"))
                }
                _ => {}
            }
        }
    }
    // Hysteresis: the branches disagree at the same ω (different period or section).
    let up: Vec<&SweepPoint> = points.iter().filter(|p| p.branch == Branch::Up).collect();
    let down: Vec<&SweepPoint> = points.iter().filter(|p| p.branch == Branch::Down).collect();
    if !up.is_empty() && up.len() == down.len() {
        let differs: Vec<bool> = up
            .iter()
            .zip(&down)
            .map(|(u, d)| {
                u.motion() != d.motion() || (section_mean(&u.result) - section_mean(&d.result)).abs() > jump_threshold
            })
            .collect();
        let mut i = 0;
        while i < differs.len() {
            if differs[i] {
                let start = i;
                while i + 1 < differs.len() && differs[i + 1] {
                    i += 1;
                }
                let (lo, hi) = (up[start].omega(), up[i].omega());
                found.push(Bifurcation {
                    kind: Kind::Jump,
                    omega: lo,
                    branch: Branch::Down,
                    detail: format!("hysteresis: up and down branches differ on [{lo:.4}, {hi:.4}]"),
                });
                if hi > lo {
                    found.push(Bifurcation {
                        kind: Kind::Jump,
                        omega: hi,
                        branch: Branch::Up,
                        detail: format!("hysteresis: up and down branches differ on [{lo:.4}, {hi:.4}]"),
                    });
                }
            }
            i += 1;
        }
    }
    found.sort_by(|a, b| a.omega.partial_cmp(&b.omega).expect("finite"));
    found
}

/// Intervals of ω where a branch is chaotic: (start, end) of each run of chaotic points.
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
