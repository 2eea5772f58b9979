//! Design margins of an operating point (ω0, p0): how far it lies from each kind of boundary
//! (impact onset, jump, period doubling, torus) along ω at p0 and along p at ω0, and the
//! smallest p that keeps a whole speed range free of each kind.
//!
//! - Along each axis, the one-parameter continuation ([`crate::orbits::diagram`]) from a
//!   simulation settled at the operating point itself, both ways: the branch the machine
//!   runs on and those it doubles into. The nearest special point of each kind on either
//!   side is a boundary, refined to the continuation's tolerance.
//! - Over the range, the curves of the box (ω range × p range, [`super::run`]): the value
//!   of p above which no curve of a kind crosses the range is the largest p of its curves
//!   inside it, at a refined turning point or where a curve crosses an end of the range
//!   (solved exactly there). A curve that leaves the box across its top keeps the range
//!   unfree up to the box's edge: the answer is then "not within the box".
//!
//! Every answer is as complete as the curves: periods up to `max_period`, and curves that
//! start on the box's lower edge (an isola inside the box is not found).

use super::plane::{Plane, Side};
use super::run::{Curves, CurvesSpec, Progress, run};
use crate::orbits::corrector::CorrectorOptions;
use crate::orbits::diagram::{self, Diagram};
use crate::orbits::problem::Parameter;
use crate::orbits::special::Kind;
use std::sync::atomic::Ordering;
use wormgear::error::{Error, Result};
use wormgear::params::Params;

/// The kinds of boundary a designer asks about.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Boundary {
    /// A grazing: a contact starts or stops (the mesh's: rattle begins).
    ImpactOnset,
    /// A fold: the response jumps.
    Jump,
    PeriodDoubling,
    Torus,
}

impl Boundary {
    pub const ALL: [Boundary; 4] = [Self::ImpactOnset, Self::Jump, Self::PeriodDoubling, Self::Torus];

    pub fn of(kind: Kind) -> Option<Self> {
        match kind {
            Kind::Grazing { .. } => Some(Self::ImpactOnset),
            Kind::Fold => Some(Self::Jump),
            Kind::PeriodDoubling => Some(Self::PeriodDoubling),
            Kind::NeimarkSacker => Some(Self::Torus),
            Kind::Collapse => None,
        }
    }

    pub fn label(self) -> &'static str {
        match self {
            Self::ImpactOnset => "impact onset",
            Self::Jump => "jump",
            Self::PeriodDoubling => "period doubling",
            Self::Torus => "torus",
        }
    }
}

/// The nearest boundary of a kind on one side of the operating point, along one axis.
#[derive(Clone, Debug, PartialEq)]
pub struct Nearest {
    pub boundary: Boundary,
    /// Which axis: x (ω) or y (the parameter).
    pub along: Side,
    /// Below (false) or above (true) the operating point.
    pub above: bool,
    /// Where it is, and the distance from the operating point (positive).
    pub value: f64,
    pub distance: f64,
    /// The period of the branch it lies on, and a grazing's surface.
    pub period: u32,
    pub surface: String,
}

/// The smallest parameter value that keeps the speed range free of a kind of boundary.
#[derive(Clone, Debug, PartialEq)]
pub enum Free {
    /// No curve of the kind crosses the range anywhere in the box.
    Everywhere,
    /// The range is free for every parameter value above this one (within the box).
    Above { value: f64, period: u32 },
    /// A curve of the kind still crosses the range at the box's upper edge.
    NotWithinBox,
}

impl Free {
    /// The answer in words, for the table and the files.
    pub fn describe(&self, parameter: &str) -> String {
        match self {
            Free::Everywhere => "free everywhere in the box".into(),
            Free::Above { value, .. } => format!("{parameter} > {value}"),
            Free::NotWithinBox => "not within the box (a curve crosses the range at its upper edge)".into(),
        }
    }
}

/// What [`margins`] needs.
#[derive(Clone, Debug)]
pub struct MarginsSpec {
    /// The box: ω over the speed range, the parameter over its range.
    pub curves: CurvesSpec,
}

/// The margins of the operating point.
#[derive(Clone, Debug)]
pub struct Margins {
    /// ω0 and p0.
    pub at: (f64, f64),
    pub nearest: Vec<Nearest>,
    /// Per kind, in [`Boundary::ALL`]'s order.
    pub free: Vec<(Boundary, Free)>,
    pub along_omega: Diagram,
    pub along_parameter: Diagram,
    pub curves: Curves,
}

/// A parameter's default range: a quarter to four times its value (which must be > 0).
pub fn default_range(params: &Params, name: &str) -> Result<(f64, f64)> {
    let v = params.get(name)?;
    if !(v.is_finite() && v > 0.0) {
        return Err(Error::InvalidOption {
            field: "range",
            reason: format!("{name} is {v}: its default range (a quarter to four times it) is empty; give the range"),
        });
    }
    Ok((v / 4.0, v * 4.0))
}

impl MarginsSpec {
    /// The operating point of `params`: its ω (from `worm_speed`) and its parameter value,
    /// which must lie inside the box.
    pub fn operating_point(&self, params: &Params) -> Result<(f64, f64)> {
        let plane = &self.curves.plane;
        let super::plane::Axis::Si { name, .. } = plane.y else {
            return Err(Error::InvalidArgument(
                "margins: the plane's second axis is an SI parameter".into(),
            ));
        };
        if plane.x != super::plane::Axis::Omega {
            return Err(Error::InvalidArgument(
                "margins: the plane's first axis is omega".into(),
            ));
        }
        let omega = params.worm_speed * params.worm_threads / params.omega_n();
        let p = params.get(name)?;
        if !plane.contains(omega, p) {
            return Err(Error::InvalidOption {
                field: "range",
                reason: format!(
                    "the operating point (omega = {omega}, {name} = {p}) lies outside the box {}:{} x {}:{}",
                    plane.x_range.0, plane.x_range.1, plane.y_range.0, plane.y_range.1
                ),
            });
        }
        Ok((omega, p))
    }
}

/// The continuation along `side` from the operating point.
fn along(params: &Params, spec: &CurvesSpec, at: (f64, f64), side: Side, progress: &Progress) -> Result<Diagram> {
    let plane = &spec.plane;
    let parameter = match side {
        Side::X => Parameter::Omega,
        Side::Y => Parameter::si(plane.y.name(), at.0)?,
    };
    let mut p = params.clone();
    if side == Side::X {
        p.set(plane.y.name(), at.1)?;
    }
    let d = diagram::Spec {
        parameter,
        range: plane.range(side),
        start: Some(if side == Side::X { at.0 } else { at.1 }),
        flow: spec.flow,
        options: spec.seed,
        settle: spec.settle.clone(),
    };
    d.validate()?;
    diagram::run(&p, &d, &mut |b, k, pt| {
        (progress.seed)(b, k, pt.lambda);
        !progress.stop.load(Ordering::Relaxed)
    })
}

fn nearest(d: &Diagram, side: Side, at: f64) -> Vec<Nearest> {
    let mut out = Vec::new();
    for boundary in Boundary::ALL {
        for above in [false, true] {
            let best = d
                .special_points()
                .filter(|(_, sp)| Boundary::of(sp.kind) == Some(boundary))
                .filter(|(_, sp)| (sp.point.lambda > at) == above && sp.point.lambda != at)
                .min_by(|a, b| (a.1.point.lambda - at).abs().total_cmp(&(b.1.point.lambda - at).abs()));
            if let Some((b, sp)) = best {
                out.push(Nearest {
                    boundary,
                    along: side,
                    above,
                    value: sp.point.lambda,
                    distance: (sp.point.lambda - at).abs(),
                    period: b.period,
                    surface: sp.kind.surface_label(),
                });
            }
        }
    }
    out
}

/// The smallest y that keeps the x range free of curves of `boundary`.
fn free_above(c: &Curves, boundary: Boundary, plane: &Plane, o: &CorrectorOptions) -> Result<Free> {
    let (x_lo, x_hi) = plane.x_range;
    let mut best: Option<(f64, u32)> = None;
    let mut top = false;
    for curve in c.curves.iter().filter(|cv| Boundary::of(cv.kind()) == Some(boundary)) {
        let mut consider = |x: f64, y: f64| {
            if (x_lo..=x_hi).contains(&x) && best.is_none_or(|(b, _)| y > b) {
                best = Some((y, curve.period()));
            }
        };
        for p in &curve.points {
            consider(p.x, p.y);
        }
        for (_, cp) in &curve.codim2 {
            consider(cp.point.x, cp.point.y);
        }
        for edge in [x_lo, x_hi] {
            for p in curve.at(Side::X, edge, o)? {
                consider(p.x, p.y);
            }
        }
        let reaches_top = [&curve.endings.0, &curve.endings.1]
            .iter()
            .zip([curve.points.first(), curve.points.last()])
            .any(|(e, p)| {
                matches!(
                    e,
                    super::follow::CurveEnding::Exit {
                        side: Side::Y,
                        upper: true
                    }
                ) && p.is_some_and(|p| (x_lo..=x_hi).contains(&p.x))
            });
        top |= reaches_top;
    }
    Ok(match (top, best) {
        (true, _) => Free::NotWithinBox,
        (false, None) => Free::Everywhere,
        (false, Some((value, period))) => Free::Above { value, period },
    })
}

/// The margins of the operating point of `params` in `spec`'s box.
pub fn margins(params: &Params, spec: &MarginsSpec, progress: &Progress) -> Result<Margins> {
    spec.curves.validate_for(params)?;
    let at = spec.operating_point(params)?;
    let along_omega = along(params, &spec.curves, at, Side::X, progress)?;
    let along_parameter = along(params, &spec.curves, at, Side::Y, progress)?;
    let curves = run(params, &spec.curves, progress)?;
    let mut nearest_all = nearest(&along_omega, Side::X, at.0);
    nearest_all.extend(nearest(&along_parameter, Side::Y, at.1));
    let o = spec.curves.curve.corrector;
    let free = Boundary::ALL
        .iter()
        .map(|&b| Ok((b, free_above(&curves, b, &spec.curves.plane, &o)?)))
        .collect::<Result<_>>()?;
    Ok(Margins {
        at,
        nearest: nearest_all,
        free,
        along_omega,
        along_parameter,
        curves,
    })
}
