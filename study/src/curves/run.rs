//! Every curve of a box: the one-parameter continuation along x at the box's lower y edge
//! ([`crate::orbits::diagram`]), then the curve through each of its folds, period
//! doublings, torus points and grazings, followed both ways across the box.
//!
//! A curve often comes back to the lower edge at another special point of the same kind
//! (the two folds of a jump are one curve, through its cusp; the two period doublings that
//! open and close a window are one curve, over its turn): a special point that lies on a
//! curve already followed starts none. The curves are followed two at a time (the next two
//! special points not yet on a curve), whatever the number of threads, and a curve of the
//! pair that the other covers is dropped: the same curves, in the same order, on any
//! machine.
//!
//! A curve that meets the lower edge nowhere (an isola inside the box, a doubling born at a
//! larger parameter) is not found from there.

use super::codim2::{Codim2, Codim2Point};
use super::follow::{CurveEnding, CurveOptions, Followed, follow, on_line};
use super::plane::{Axis, Plane, Side};
use super::point::{CurvePoint, correct, curve_point, tangent};
use super::system::{System, Unknowns, index};
use crate::bifurcation::linear_grid;
use crate::orbits::branch::ContinuationOptions;
use crate::orbits::corrector::CorrectorOptions;
use crate::orbits::diagram::{self, Diagram};
use crate::orbits::settings::ContinuationSettings;
use crate::orbits::special::{Kind, SpecialPoint};
use crate::orbits::variational::FlowOptions;
use crate::regime::{MapSpec, RegimeMap, map_until};
use crate::settings::SweepSettings;
use std::sync::atomic::{AtomicBool, Ordering};
use wormgear::error::{Error, Result};
use wormgear::params::Params;
use wormgear::settle::PointOptions;

/// What to follow.
#[derive(Clone, Debug)]
pub struct CurvesSpec {
    pub plane: Plane,
    pub flow: FlowOptions,
    pub curve: CurveOptions,
    /// The one-parameter continuation along x at the lower y edge: its options (the
    /// longest period it follows is the longest of the curves).
    pub seed: ContinuationOptions,
    /// The settling of its starting simulation.
    pub settle: PointOptions,
}

impl CurvesSpec {
    /// The spec of the CLI's `continue --curves` and Python's `curves`: the continuation
    /// settings run the seed (and the curves' corrector, at the same tolerance, refined to
    /// the same fraction of the box); `curve_points` per curve each way.
    pub fn from_settings(
        plane: Plane,
        settings: &ContinuationSettings,
        curve_points: usize,
        settle: PointOptions,
    ) -> Result<Self> {
        let (flow, seed) = settings.options()?;
        Ok(Self {
            plane,
            flow,
            curve: CurveOptions {
                corrector: seed.corrector,
                max_points: curve_points,
                refine_tolerance: settings.refine_tolerance,
                ..CurveOptions::default()
            },
            seed,
            settle,
        })
    }

    /// Checks everything before any work.
    pub fn validate_for(&self, params: &Params) -> Result<()> {
        self.plane.validate_for(params)?;
        let o = &self.curve;
        let positive = |v: f64| v.is_finite() && v > 0.0;
        let ordered = o.ds_min <= o.ds_initial && o.ds_initial <= o.ds_max;
        if !(positive(o.ds_min) && positive(o.ds_initial) && positive(o.ds_max) && ordered) {
            return Err(Error::InvalidOption {
                field: "step",
                reason: format!(
                    "the steps must be finite with 0 < min_step ({}) <= step ({}) <= max_step ({})",
                    o.ds_min, o.ds_initial, o.ds_max
                ),
            });
        }
        if !positive(o.refine_tolerance) {
            return Err(Error::InvalidOption {
                field: "refine_tolerance",
                reason: format!("{} must be finite and > 0", o.refine_tolerance),
            });
        }
        if o.max_points < 2 {
            return Err(Error::InvalidOption {
                field: "curve_points",
                reason: format!("{} must be >= 2", o.max_points),
            });
        }
        self.seed_spec(params)?.1.validate()
    }

    /// The brute-force regime map of the box on an `nx` × `ny` grid (ω by the parameter),
    /// drawn under the curves: None for a plane of two SI parameters (a map's columns are
    /// sweeps along ω).
    pub fn map_spec(
        &self,
        params: &Params,
        (nx, ny): (usize, usize),
        settings: SweepSettings,
    ) -> Result<Option<MapSpec>> {
        let (Axis::Omega, Axis::Si { name, .. }) = (&self.plane.x, &self.plane.y) else {
            return Ok(None);
        };
        if nx < 2 || ny < 2 {
            return Err(Error::InvalidOption {
                field: "map",
                reason: format!("{nx} x {ny}: the map needs at least 2 x 2 points"),
            });
        }
        let (x, y) = (self.plane.x_range, self.plane.y_range);
        MapSpec::new(
            params.clone(),
            name,
            linear_grid(y.0, y.1, ny),
            linear_grid(x.0, x.1, nx),
            settings,
        )
        .map(Some)
    }

    /// The one-parameter continuation the curves start from.
    fn seed_spec(&self, params: &Params) -> Result<(Params, diagram::Spec)> {
        let (p, parameter) = self.plane.along_x(params, self.plane.y_range.0)?;
        Ok((
            p,
            diagram::Spec {
                parameter,
                range: self.plane.x_range,
                start: None,
                flow: self.flow,
                options: self.seed,
                settle: self.settle.clone(),
            },
        ))
    }
}

/// One curve, from one end to the other.
#[derive(Clone, Debug)]
pub struct Curve {
    pub id: usize,
    pub system: System,
    /// The seed diagram (0: from the box's lower x end; 1: from its upper end) and its
    /// branch it started from, and the special point's x there.
    pub seed: usize,
    pub seed_branch: usize,
    pub seed_x: f64,
    pub points: Vec<CurvePoint>,
    /// The codimension-two points, each after the point of `points` it was found after.
    pub codim2: Vec<(usize, Codim2Point)>,
    /// How each end ended: the first point's, then the last's.
    pub endings: (CurveEnding, CurveEnding),
}

impl Curve {
    pub fn kind(&self) -> Kind {
        self.system.kind
    }

    pub fn period(&self) -> u32 {
        self.system.period
    }

    /// Every point of the curve where axis `side` equals `value`, solved exactly between
    /// the two points that bracket it.
    pub fn at(&self, side: Side, value: f64, o: &CorrectorOptions) -> Result<Vec<CurvePoint>> {
        let v = |p: &CurvePoint| if side == Side::X { p.x } else { p.y };
        let mut found = Vec::new();
        for w in self.points.windows(2) {
            let (da, db) = (v(&w[0]) - value, v(&w[1]) - value);
            if da == 0.0 {
                found.push(w[0].clone());
            } else if (da < 0.0) != (db < 0.0) && db != 0.0 {
                found.push(on_line(&self.system, (&w[0], &w[1].z), side, value, o)?);
            }
        }
        if let Some(last) = self.points.last()
            && v(last) == value
        {
            found.push(last.clone());
        }
        Ok(found)
    }

    /// Whether the orbit of `sp` (at x, on the lower edge y0) lies on this curve.
    fn covers(&self, kind: Kind, period: u32, sp: &SpecialPoint, y0: f64) -> bool {
        if self.kind() != kind || self.period() != period {
            return false;
        }
        let plane = &self.system.plane;
        let y = sp.point.y();
        let near = |p: &CurvePoint| {
            ((p.x - sp.point.lambda) / plane.scale(Side::X)).abs() <= 1e-4
                && ((p.y - y0) / plane.scale(Side::Y)).abs() <= 1e-4
                && (p.state() - y).amax() <= 1e-3 * y.amax().max(1.0)
        };
        self.points.iter().any(near)
    }
}

/// The seed diagrams and every curve, in the order they were found.
#[derive(Clone, Debug)]
pub struct Curves {
    /// The one-parameter continuation along x at the lower y edge from x's lower end, and,
    /// when none of its branches reaches x's upper end (a branch that folds back to where it
    /// started), a second one from there: a disconnected upper branch starts curves too.
    pub seeds: Vec<Diagram>,
    pub curves: Vec<Curve>,
    /// What was not followed, and why.
    pub notes: Vec<String>,
}

impl Curves {
    /// Whether the run was stopped (the curves hold what was done).
    pub fn interrupted(&self) -> bool {
        self.seeds.iter().any(Diagram::interrupted)
            || self
                .curves
                .iter()
                .any(|c| c.endings.0 == CurveEnding::Interrupted || c.endings.1 == CurveEnding::Interrupted)
    }

    /// Every codimension-two point with its curve, curve by curve, along each.
    pub fn codim2_points(&self) -> impl Iterator<Item = (&Curve, &Codim2Point)> {
        self.curves
            .iter()
            .flat_map(|c| c.codim2.iter().map(move |(_, p)| (c, p)))
    }

    /// Every special point of the seed diagrams.
    pub fn seed_special_points(&self) -> usize {
        self.seeds.iter().map(|d| d.special_points().count()).sum()
    }

    pub fn point_count(&self) -> usize {
        self.curves.iter().map(|c| c.points.len()).sum()
    }
}

/// What a run reports as it goes: the seed diagram's points (branch, period, x), then each
/// curve's (curve id, kind, period, the point).
pub struct Progress<'a> {
    pub seed: &'a (dyn Fn(usize, u32, f64) + Sync),
    pub curve: &'a (dyn Fn(usize, Kind, u32, &CurvePoint) + Sync),
    pub stop: &'a AtomicBool,
}

/// The one-parameter continuation over `spec`'s interval from its lower end and, when none
/// of its branches reaches the upper end (a branch that folds back to where it started),
/// a second one from there: the special points of a disconnected upper branch too.
/// `on_point` returning false stops both.
pub fn seed_diagrams(params: &Params, spec: &diagram::Spec, on_point: &mut diagram::Progress) -> Result<Vec<Diagram>> {
    let mut seeds: Vec<Diagram> = Vec::new();
    let hi = spec.range.1;
    for start in [None, Some(hi)] {
        if start.is_some() && (seeds.iter().any(|d| reaches(d, hi)) || seeds.iter().any(Diagram::interrupted)) {
            break;
        }
        let one = diagram::Spec { start, ..spec.clone() };
        seeds.push(diagram::run(params, &one, &mut *on_point)?);
    }
    Ok(seeds)
}

/// Whether a branch of `d` reaches `x` (to a millionth of it).
fn reaches(d: &Diagram, x: f64) -> bool {
    d.branches
        .iter()
        .any(|b| b.points.iter().any(|p| (p.lambda - x).abs() <= 1e-6 * x.abs().max(1.0)))
}

/// The curves started two at a time.
const PAIR: usize = 2;

/// Follows every curve of `spec`'s box from the special points of the one-parameter
/// continuation along its lower edge.
pub fn run(params: &Params, spec: &CurvesSpec, progress: &Progress) -> Result<Curves> {
    spec.validate_for(params)?;
    let stop = progress.stop;
    let (seed_params, seed_spec) = spec.seed_spec(params)?;
    let seeds = seed_diagrams(&seed_params, &seed_spec, &mut |b, k, p| {
        (progress.seed)(b, k, p.lambda);
        !stop.load(Ordering::Relaxed)
    })?;
    let mut out = Curves {
        seeds,
        curves: Vec::new(),
        notes: Vec::new(),
    };
    let y0 = spec.plane.y_range.0;
    let starts = curve_starts(&mut out, &spec.plane);
    let mut next = 0;
    while next < starts.len() && !stop.load(Ordering::Relaxed) {
        let mut pair = Vec::new();
        while pair.len() < PAIR && next < starts.len() {
            let (b, k, sp) = &starts[next];
            if !out.curves.iter().any(|c| c.covers(sp.kind, *k, sp, y0)) {
                pair.push((*b, *k, sp.clone()));
            }
            next += 1;
        }
        let first_id = out.curves.len();
        let traced: Vec<Result<Curve>> = {
            use rayon::prelude::*;
            pair.par_iter()
                .enumerate()
                .map(|(i, (b, k, sp))| one_curve(params, spec, (first_id + i, *b, *k), sp, progress))
                .collect()
        };
        for (result, (b, k, sp)) in traced.into_iter().zip(&pair) {
            match result {
                Ok(mut c) => {
                    if out.curves.iter().any(|o| o.covers(sp.kind, *k, sp, y0)) {
                        continue;
                    }
                    c.id = out.curves.len();
                    out.curves.push(c);
                }
                Err(e) => out.notes.push(format!(
                    "the {} at {} = {:.8} (seed {}, branch {}, period {k}) starts no curve: {e}",
                    sp.kind.label(),
                    spec.plane.x.name(),
                    sp.point.lambda,
                    b.0,
                    b.1
                )),
            }
        }
    }
    Ok(out)
}

/// A seed's special point that starts a curve: (seed, branch), the branch's period, the point.
type Start = ((usize, usize), u32, SpecialPoint);

/// The special points of the seeds that start curves, in their order; what starts none (a
/// second surface grazed at the same point) is noted in `out`.
fn curve_starts(out: &mut Curves, plane: &Plane) -> Vec<Start> {
    let mut starts: Vec<Start> = Vec::new();
    for (s, d) in out.seeds.iter().enumerate() {
        for (b, sp) in d.special_points() {
            // Two surfaces grazed at the same point of a branch (the model's symmetry makes
            // some pairs touch at once) are one curve.
            let twin = starts.iter().find(|(tb, _, t)| {
                *tb == (s, b.id)
                    && matches!((t.kind, sp.kind), (Kind::Grazing { .. }, Kind::Grazing { .. }))
                    && (t.point.lambda - sp.point.lambda).abs() <= 1e-9 * sp.point.lambda.abs().max(1.0)
            });
            if let Some((_, _, t)) = twin {
                out.notes.push(format!(
                    "the grazing of {} at {} = {:.8} (seed {s}, branch {}) is the grazing of {} there: one curve",
                    sp.kind.surface_label(),
                    plane.x.name(),
                    sp.point.lambda,
                    b.id,
                    t.kind.surface_label()
                ));
                continue;
            }
            starts.push(((s, b.id), b.period, sp.clone()));
        }
    }
    starts
}

/// [`run`], then the regime map of `map` (when given and not stopped): the map only when
/// complete (a stopped map is left out).
pub fn run_with_map(
    params: &Params,
    spec: &CurvesSpec,
    map: Option<&MapSpec>,
    progress: &Progress,
) -> Result<(Curves, Option<RegimeMap>)> {
    let curves = run(params, spec, progress)?;
    let regime_map = match map {
        Some(ms) if !progress.stop.load(Ordering::Relaxed) => {
            let columns = map_until(ms, &|_| {}, progress.stop)?;
            let m = RegimeMap::from_columns(ms, columns)?;
            m.is_complete(ms).then_some(m)
        }
        _ => None,
    };
    Ok((curves, regime_map))
}

/// The first point of the curve through the seed's special point `sp` (of a branch of
/// `period`) at the lower edge y0: the defining system solved with y held at y0, its
/// tangent oriented into the box.
fn start(system: &mut System, sp: &SpecialPoint, y0: f64, o: &CorrectorOptions) -> Result<CurvePoint> {
    let (model, _) = system.model(sp.point.lambda, y0)?;
    let n = model.neutral_rotation();
    let y = sp.point.y();
    system.gauge = n.dot(&y);
    let z0 = system.join(&y, sp.point.lambda, y0);
    let border = system.border_at(&sp.point.monodromy, &n)?;
    let mut c = Unknowns::zeros();
    c[index(Side::Y)] = 1.0;
    let o = CorrectorOptions {
        max_iterations: 25,
        ..*o
    };
    let (z, ev, it) = correct(system, &z0, &z0, &c, border.as_ref(), &o)?;
    let t = tangent(&ev.jacobian, &c)?;
    curve_point(system, z, ev, t, (border, it))
}

/// The curve through `sp`, followed both ways (one way from the lower edge when it enters
/// the box there).
fn one_curve(
    params: &Params,
    spec: &CurvesSpec,
    (id, (seed, branch), period): (usize, (usize, usize), u32),
    sp: &SpecialPoint,
    progress: &Progress,
) -> Result<Curve> {
    let y0 = spec.plane.y_range.0;
    let mut system = System::new(params.clone(), spec.plane.clone(), sp.kind, period, spec.flow)?;
    let first = start(&mut system, sp, y0, &spec.curve.corrector)?;
    let stop = progress.stop;
    let mut on_point = |p: &CurvePoint| {
        (progress.curve)(id, sp.kind, period, p);
        !stop.load(Ordering::Relaxed)
    };
    let enters = first.tangent[index(Side::Y)] > 1e-3;
    let forward = follow(&system, first.clone(), &spec.curve, &mut on_point)?;
    let mut back = first;
    back.tangent = -back.tangent;
    let backward = if enters {
        Followed {
            points: vec![back],
            codim2: Vec::new(),
            ending: CurveEnding::Exit {
                side: Side::Y,
                upper: false,
            },
        }
    } else {
        follow(&system, back, &spec.curve, &mut on_point)?
    };
    // The backward half reversed, then the forward half (which repeats the start).
    let offset = backward.points.len() - 1;
    let mut points: Vec<CurvePoint> = backward.points.into_iter().rev().collect();
    for p in &mut points[..=offset] {
        p.tangent = -p.tangent;
    }
    points.extend(forward.points.into_iter().skip(1));
    let mut codim2: Vec<(usize, Codim2Point)> = backward
        .codim2
        .into_iter()
        .map(|(i, mut c)| {
            c.point.tangent = -c.point.tangent;
            (offset - i - 1, c)
        })
        .rev()
        .collect();
    codim2.extend(forward.codim2.into_iter().map(|(i, c)| (i + offset, c)));
    // Where the curve leaves the box, at either end: EP, on the edge exactly.
    let exit = |ending: &CurveEnding, p: &CurvePoint| match *ending {
        CurveEnding::Exit { side, upper } => Some(Codim2Point {
            kind: Codim2::Exit { side, upper },
            point: p.clone(),
            refined_to: 0.0,
        }),
        _ => None,
    };
    if let Some(ep) = exit(&backward.ending, &points[0]) {
        codim2.insert(0, (0, ep));
    }
    let last = points.len() - 1;
    if let Some(ep) = exit(&forward.ending, &points[last]) {
        codim2.push((last, ep));
    }
    Ok(Curve {
        id,
        system,
        seed,
        seed_branch: branch,
        seed_x: sp.point.lambda,
        points,
        codim2,
        endings: (backward.ending, forward.ending),
    })
}
