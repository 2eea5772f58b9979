//! Following one curve by pseudo-arclength continuation in (y, x, p): predict along the
//! tangent, correct on the hyperplane through the prediction orthogonal to it, adapt the
//! step to how hard the corrector worked. A curve turns back in the plane like any other
//! point (the arclength moves on), and passes its cusps, where its shadow in the plane
//! reverses, smoothly. Between every two points the tests of [`super::codim2`] are compared
//! and each sign change is refined; where the curve leaves the box it is landed on the
//! edge exactly.

use super::codim2::{Codim2, Codim2Point, Tests, crossed, planar_distance, refine, tests};
use super::plane::Side;
use super::point::{CurvePoint, correct, correct_near, curve_point, tangent};
use super::system::{System, Unknowns, index};
use crate::orbits::branch::{multiplier_change, next_step};
use crate::orbits::corrector::CorrectorOptions;
use crate::orbits::special::Kind;
use wormgear::error::Result;

/// Settings of a curve's continuation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurveOptions {
    pub corrector: CorrectorOptions,
    /// Arclength steps in the scaled unknowns (the state, and each axis over its range).
    pub ds_initial: f64,
    pub ds_min: f64,
    pub ds_max: f64,
    /// Points per curve (each way from its start) at the most.
    pub max_points: usize,
    /// Codimension-two points are refined until both axes are bracketed to this, relative
    /// to their ranges.
    pub refine_tolerance: f64,
}

impl Default for CurveOptions {
    fn default() -> Self {
        Self {
            corrector: CorrectorOptions::default(),
            ds_initial: 0.01,
            ds_min: 1e-6,
            ds_max: 0.05,
            max_points: 2000,
            refine_tolerance: 1e-7,
        }
    }
}

/// Why a curve ended, in one direction.
#[derive(Clone, Debug, PartialEq)]
pub enum CurveEnding {
    /// It left the box across this edge (the curve's last point lies on it).
    Exit {
        side: Side,
        upper: bool,
    },
    /// It came back to its first point: a closed curve.
    Closed,
    /// The corrector failed even with the smallest step.
    Lost(String),
    MaxPoints,
    Interrupted,
}

impl CurveEnding {
    pub fn describe(&self, plane: &super::plane::Plane) -> String {
        match self {
            CurveEnding::Exit { side, upper } => {
                let (lo, hi) = plane.range(*side);
                format!(
                    "left the box at {} = {}",
                    plane.axis(*side).name(),
                    if *upper { hi } else { lo }
                )
            }
            CurveEnding::Closed => "closed on its first point".into(),
            CurveEnding::Lost(why) => format!("lost: {why}"),
            CurveEnding::MaxPoints => "stopped at the point budget".into(),
            CurveEnding::Interrupted => "interrupted".into(),
        }
    }
}

/// A followed half-curve: its points, its codimension-two points (each after the point it
/// was found after) and how it ended.
pub struct Followed {
    pub points: Vec<CurvePoint>,
    pub codim2: Vec<(usize, Codim2Point)>,
    pub ending: CurveEnding,
}

/// What [`follow`] reports after every point; returning false stops the curve.
pub type OnPoint<'a> = dyn FnMut(&CurvePoint) -> bool + 'a;

struct Follower<'a> {
    system: &'a System,
    o: &'a CurveOptions,
    points: Vec<CurvePoint>,
    tests: Tests,
    codim2: Vec<(usize, Codim2Point)>,
    ds: f64,
    leapt_from: Option<usize>,
    leaping: Option<usize>,
    retrying: bool,
    /// Points accepted in a row at a step below STALL_STEP first steps.
    stalled: usize,
    stalls: usize,
    /// Why the leaps under way were needed.
    leap_reason: Option<String>,
}

/// Follows the curve of `system` from `first` (its tangent gives the direction) until it
/// leaves the box or ends otherwise.
pub fn follow(system: &System, first: CurvePoint, o: &CurveOptions, on_point: &mut OnPoint) -> Result<Followed> {
    let mut f = Follower {
        system,
        o,
        tests: tests(&first),
        points: vec![first],
        codim2: Vec::new(),
        ds: o.ds_initial,
        leapt_from: None,
        leaping: None,
        retrying: false,
        stalled: 0,
        stalls: 0,
        leap_reason: None,
    };
    let ending = loop {
        if f.points.len() >= o.max_points {
            break CurveEnding::MaxPoints;
        }
        let before = f.points.len();
        match f.advance()? {
            // The point an ending landed on (an edge of the box) is reported as well.
            Some(ending) => {
                if f.points.len() > before {
                    on_point(f.last());
                }
                break ending;
            }
            None if f.points.len() > before && !on_point(f.last()) => break CurveEnding::Interrupted,
            None => {}
        }
    };
    Ok(Followed {
        points: f.points,
        codim2: f.codim2,
        ending,
    })
}

/// The sizes of a leap past a point where the corrector stalls, in first steps.
const LEAPS: [f64; 4] = [1.0, 3.0, 0.3, 10.0];

/// A curve that takes STALL_POINTS points in a row at steps below STALL_STEP first steps
/// stalls.
const STALL_STEP: f64 = 1e-2;
const STALL_POINTS: usize = 40;
/// Stalls leapt past before the curve counts as lost.
const MAX_STALLS: usize = 3;

/// The largest distance a multiplier may move in one step: farther, it may have crossed
/// the unit circle twice, which no sign change shows.
const MAX_MULTIPLIER_CHANGE: f64 = 0.2;

impl Follower<'_> {
    fn last(&self) -> &CurvePoint {
        self.points.last().expect("a curve has its start")
    }

    fn advance(&mut self) -> Result<Option<CurveEnding>> {
        let a = self.last().clone();
        let pred = a.z + a.tangent * self.ds;
        let border = a.next_border.clone();
        let attempt = if self.retrying {
            correct(
                self.system,
                &pred,
                &pred,
                &a.tangent,
                border.as_ref(),
                &self.o.corrector,
            )
        } else {
            correct_near(self.system, &pred, &a.tangent, &a, &self.o.corrector)
        }
        .and_then(|(z, ev, it)| Ok((z, tangent(&ev.jacobian, &a.tangent)?, ev, it)));
        let (z, t, ev, it) = match attempt {
            Ok(found) => found,
            // A prediction beyond the box (where a parameter may be out of its range, a
            // damping below zero): the curve is landed on the edge from the last point.
            Err(e) => return self.land_or_shrink(&a, &pred, &e.to_string()),
        };
        let far = (z - a.z).norm() > 2.0 * self.ds || t.dot(&a.tangent) < 0.8;
        if far && self.ds > 16.0 * self.o.ds_min {
            return Ok(self.shrink("the step left the curve"));
        }
        let p = curve_point(self.system, z, ev, t, (border, it))?;
        if multiplier_change(&a.multipliers, &p.multipliers) > MAX_MULTIPLIER_CHANGE
            && self.ds > 16.0 * self.o.ds_min
            && self.leaping.is_none()
        {
            return Ok(self.shrink("the multipliers moved too far"));
        }
        if let Some((side, upper)) = self.edge_crossed(&a, &p.z) {
            let end = self.land(&a, &p.z, side, upper)?;
            self.accept(&a, end)?;
            return Ok(Some(CurveEnding::Exit { side, upper }));
        }
        self.leaping = None;
        self.retrying = false;
        self.accept(&a, p)?;
        self.stalled = if self.ds < STALL_STEP * self.o.ds_initial {
            self.stalled + 1
        } else {
            0
        };
        if self.stalled >= STALL_POINTS {
            // Creeping at a tiny step: the corrector converges, but slowly, on a Jacobian
            // that does not hold (a kink between the point and its perturbed flows). A
            // leap lands beyond it, as after a failed step.
            self.stalled = 0;
            self.stalls += 1;
            if self.stalls > MAX_STALLS {
                return Ok(Some(CurveEnding::Lost(format!(
                    "the curve stalls (below {STALL_STEP:.0e} first steps for {STALL_POINTS} points, {MAX_STALLS} times)"
                ))));
            }
            return Ok(self.shrink_to_leap("the curve stalls"));
        }
        self.ds = next_step(self.ds, it, self.o.ds_max);
        // Closed: back at the first point, heading the same way (two ends of a curve can lie
        // close together, a narrow window's two doublings, but they are passed in
        // opposite directions).
        let first = &self.points[0];
        let last = self.last();
        if self.points.len() > 10 && (last.z - first.z).norm() < 0.5 * self.ds && last.tangent.dot(&first.tangent) > 0.9
        {
            return Ok(Some(CurveEnding::Closed));
        }
        Ok(None)
    }

    /// After a failed correction from `pred`: the landing on the box's edge when `pred` lies
    /// beyond it, else a shorter step.
    fn land_or_shrink(&mut self, a: &CurvePoint, pred: &Unknowns, why: &str) -> Result<Option<CurveEnding>> {
        if let Some((side, upper)) = self.edge_crossed(a, pred)
            && let Ok(end) = self.land(a, pred, side, upper)
        {
            self.accept(a, end)?;
            return Ok(Some(CurveEnding::Exit { side, upper }));
        }
        Ok(self.shrink(why))
    }

    /// The edge the step from `a` (inside) to `p` (a point or a prediction) crossed first,
    /// if it left the box.
    fn edge_crossed(&self, a: &CurvePoint, p: &Unknowns) -> Option<(Side, bool)> {
        let plane = &self.system.plane;
        let at = |side: Side| p[index(side)] * plane.scale(side);
        let (px, py) = (at(Side::X), at(Side::Y));
        if plane.contains(px, py) {
            return None;
        }
        let mut best: Option<(f64, Side, bool)> = None;
        for (side, va, vp) in [(Side::X, a.x, px), (Side::Y, a.y, py)] {
            let (lo, hi) = plane.range(side);
            for (bound, upper, out) in [(lo, false, vp < lo), (hi, true, vp > hi)] {
                if out {
                    let frac = (bound - va) / (vp - va);
                    if best.is_none_or(|(f, _, _)| frac < f) {
                        best = Some((frac, side, upper));
                    }
                }
            }
        }
        best.map(|(_, side, upper)| (side, upper))
    }

    /// A failed step: the next is half as long; below the smallest step, one leap from
    /// each point (as a branch does, [`crate::orbits::branch`]): a longer step lands beyond
    /// a point where the defining system is not smooth.
    fn shrink(&mut self, why: &str) -> Option<CurveEnding> {
        self.retrying = true;
        if let Some(k) = self.leaping {
            let Some(next) = LEAPS.get(k + 1) else {
                self.leaping = None;
                let first = self.leap_reason.take().unwrap_or_default();
                return Some(CurveEnding::Lost(format!(
                    "{first}; no leap of {LEAPS:?} first steps got past it (the last: {why})"
                )));
            };
            self.leaping = Some(k + 1);
            self.ds = next * self.o.ds_initial;
            return None;
        }
        self.ds /= 2.0;
        if self.ds >= self.o.ds_min {
            return None;
        }
        self.shrink_to_leap(why)
    }

    /// The first leap from the last point, or the curve is lost if it leapt from there
    /// before.
    fn shrink_to_leap(&mut self, why: &str) -> Option<CurveEnding> {
        self.retrying = true;
        if self.leapt_from == Some(self.points.len()) {
            return Some(CurveEnding::Lost(format!("{why} (step {:.1e})", self.ds)));
        }
        self.leap_reason = Some(format!("{why} at step {:.1e}", self.ds));
        self.leapt_from = Some(self.points.len());
        self.leaping = Some(0);
        self.ds = LEAPS[0] * self.o.ds_initial;
        None
    }

    /// The point where the curve leaves the box across the edge (`side`, `upper`), between
    /// `a` (inside) and `p` (outside).
    fn land(&self, a: &CurvePoint, p: &Unknowns, side: Side, upper: bool) -> Result<CurvePoint> {
        let (lo, hi) = self.system.plane.range(side);
        on_line(
            self.system,
            (a, p),
            side,
            if upper { hi } else { lo },
            &self.o.corrector,
        )
    }

    /// Adds `p` after `a`, with the codimension-two points between them.
    fn accept(&mut self, a: &CurvePoint, p: CurvePoint) -> Result<()> {
        let tp = tests(&p);
        let s_b = a.tangent.dot(&(p.z - a.z));
        let kinds = crossed(self.system.kind, &self.tests, &tp);
        let mut found: Vec<(f64, Codim2Point)> = Vec::new();
        // A cusp reverses both components of the planar tangent: the turns it shows are
        // the cusp's.
        let mut cusp = false;
        for c in kinds.iter().filter(|c| **c == Codim2::Cusp) {
            if let Some(cp) = self.refine(*c, (a, &p, &tp), s_b)? {
                cusp = true;
                found.push((a.tangent.dot(&(cp.point.z - a.z)), cp));
            }
        }
        for &c in kinds.iter().filter(|c| **c != Codim2::Cusp) {
            if cusp && matches!(c, Codim2::Turn { .. }) {
                continue;
            }
            if let Some(cp) = self.refine(c, (a, &p, &tp), s_b)? {
                // Surfaces grazed at once (the model's symmetry pairs some) are one
                // meeting: the first surface's.
                let grazing = |k: Codim2| matches!(k, Codim2::Meets(Kind::Grazing { .. }));
                let twin = grazing(cp.kind)
                    && found.iter().any(|(_, f)| {
                        grazing(f.kind) && planar_distance(&f.point, &cp.point) <= 10.0 * self.o.refine_tolerance
                    });
                if !twin {
                    found.push((a.tangent.dot(&(cp.point.z - a.z)), cp));
                }
            }
        }
        found.sort_by(|x, y| x.0.total_cmp(&y.0));
        let at = self.points.len() - 1;
        self.codim2.extend(found.into_iter().map(|(_, cp)| (at, cp)));
        self.points.push(p);
        self.tests = tp;
        Ok(())
    }

    fn refine(
        &self,
        c: Codim2,
        (a, p, tp): (&CurvePoint, &CurvePoint, &Tests),
        s_b: f64,
    ) -> Result<Option<Codim2Point>> {
        refine(
            self.system,
            c,
            (a, &self.tests),
            (p, tp),
            s_b,
            (&self.o.corrector, self.o.refine_tolerance),
        )
    }
}

/// The curve's point where axis `side` equals `value`, between its points `a` and `b` (on
/// either side of the line; `b` may be a prediction): the corrector with that axis held, from the chord's
/// interpolation.
pub fn on_line(
    system: &System,
    (a, b): (&CurvePoint, &Unknowns),
    side: Side,
    value: f64,
    o: &CorrectorOptions,
) -> Result<CurvePoint> {
    let k = index(side);
    let target = value / system.plane.scale(side);
    let frac = (target - a.z[k]) / (b[k] - a.z[k]);
    let frac = if frac.is_finite() { frac.clamp(0.0, 1.0) } else { 0.5 };
    let mut pred = a.z + (b - a.z) * frac;
    pred[k] = target;
    let mut c = Unknowns::zeros();
    c[k] = 1.0;
    let (z, ev, it) = correct_near(system, &pred, &c, a, o)?;
    let t = tangent(&ev.jacobian, &a.tangent)?;
    curve_point(system, z, ev, t, (a.next_border.clone(), it))
}
