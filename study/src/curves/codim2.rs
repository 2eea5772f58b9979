//! The codimension-two points along a curve: test functions evaluated at every point of the
//! curve, a sign change between two points refined on the arclength between them (Illinois'
//! regula falsi, every trial a corrected point of the curve), as
//! [`crate::orbits::special`] does along a branch.
//!
//! - **CP** (cusp, on a fold curve): two folds meet and the hysteresis between them
//!   vanishes. The curve is smooth in (y, x, p) there, but its tangent lies along the
//!   state alone, so its shadow in the plane stops and turns back: the planar tangent
//!   (t_x, t_y) reverses. The test is its dot product with the planar tangent of the last
//!   point; a zero where the planar tangent is not small is a sharp turn, not a cusp, and is
//!   left to the turning tests.
//! - **TP** (turning point): the curve's extreme in one axis, where that component of the
//!   tangent changes sign. Along a period-doubling curve, the turn in the parameter is the
//!   value beyond which that doubling exists nowhere on the speed range.
//! - **LPPD** (fold–flip), **LPNS**, **PDNS**: the curve meets a curve of the other kind,
//!   where the other kind's test function of [`crate::orbits::special`] changes sign
//!   (Π (μ − 1), Π (μ + 1), Π (|μ|² − 1) over the complex pairs).
//! - **LPGR**, **PDGR**, **GRGR**: the curve meets a grazing curve, where an extreme of a
//!   switching function passes zero: the orbit starts or stops touching a surface, and the
//!   curve has a kink.
//! - **EP**: the curve leaves the box (landed on its edge exactly, by [`super::follow`]).

use super::plane::{Plane, Side};
use super::point::{CurvePoint, correct_near, curve_point, tangent};
use super::system::{System, index};
use crate::orbits::corrector::CorrectorOptions;
use crate::orbits::special::{Kind, falsi_trials};
use nalgebra::Complex;
use wormgear::error::Result;
use wormgear::model::{EVENT_COUNT, Surface};

/// A codimension-two point's kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Codim2 {
    Cusp,
    /// The curve meets a curve of this kind.
    Meets(Kind),
    /// The curve's extreme in one axis.
    Turn {
        side: Side,
        max: bool,
    },
    /// The curve leaves the box across an edge of one axis (`upper`: its maximum).
    Exit {
        side: Side,
        upper: bool,
    },
}

/// A kind's place in the labels' order (LP, PD, NS, GR).
fn order(k: Kind) -> usize {
    match k {
        Kind::Fold | Kind::Collapse => 0,
        Kind::PeriodDoubling => 1,
        Kind::NeimarkSacker => 2,
        Kind::Grazing { .. } => 3,
    }
}

impl Codim2 {
    /// The label in the files: CP, TP, EP, or the two kinds that meet (LPPD, PDGR, ...),
    /// MatCont's names where it has them.
    pub fn label(self, curve: Kind) -> String {
        match self {
            Codim2::Cusp => "CP".into(),
            Codim2::Turn { .. } => "TP".into(),
            Codim2::Exit { .. } => "EP".into(),
            Codim2::Meets(other) => {
                let (a, b) = if order(curve) <= order(other) {
                    (curve, other)
                } else {
                    (other, curve)
                };
                format!("{}{}", a.label(), b.label())
            }
        }
    }

    /// What it is more exactly: the surface of a grazing, the axis and side of a turn or an
    /// exit.
    pub fn detail(self, curve: Kind, plane: &Plane) -> String {
        let surface = |k: Kind| match k {
            Kind::Grazing { .. } => k.surface_label(),
            _ => String::new(),
        };
        match self {
            Codim2::Cusp => String::new(),
            Codim2::Meets(other) => {
                let (a, b) = (surface(curve), surface(other));
                match (a.is_empty(), b.is_empty()) {
                    (false, false) => format!("{a} & {b}"),
                    (true, _) => b,
                    (false, true) => a,
                }
            }
            Codim2::Turn { side, max } => format!("{} {}", if max { "max" } else { "min" }, plane.axis(side).name()),
            Codim2::Exit { side, upper } => {
                let (lo, hi) = plane.range(side);
                format!("{} = {}", plane.axis(side).name(), if upper { hi } else { lo })
            }
        }
    }
}

/// The test functions at one point of a curve.
#[derive(Clone, Debug)]
pub struct Tests {
    fold: f64,
    doubling: f64,
    torus: (f64, usize),
    grazing: [[f64; 2]; EVENT_COUNT],
    /// The tangent's components along the two axes.
    planar: [f64; 2],
}

/// The test functions at `p`.
pub fn tests(p: &CurvePoint) -> Tests {
    let product = |shift: f64| {
        p.multipliers
            .iter()
            .fold(Complex::new(1.0, 0.0), |acc, m| acc * (m + shift))
            .re
    };
    let upper: Vec<&Complex<f64>> = p.multipliers.iter().filter(|m| m.im > 1e-12).collect();
    Tests {
        fold: product(-1.0),
        doubling: product(1.0),
        torus: (upper.iter().map(|m| m.norm_sqr() - 1.0).product(), upper.len()),
        grazing: std::array::from_fn(|k| [p.profile.g_min[k].value, p.profile.g_max[k].value]),
        planar: [p.tangent[index(Side::X)], p.tangent[index(Side::Y)]],
    }
}

/// The test function of `c` at `t`; the cusp's is measured against the planar tangent at
/// `reference`, the last point before the interval.
fn value(c: Codim2, t: &Tests, reference: &Tests) -> f64 {
    match c {
        Codim2::Cusp => t.planar[0] * reference.planar[0] + t.planar[1] * reference.planar[1],
        Codim2::Turn { side, .. } => t.planar[side.index()],
        Codim2::Meets(Kind::Fold) => t.fold,
        Codim2::Meets(Kind::PeriodDoubling) => t.doubling,
        Codim2::Meets(Kind::NeimarkSacker) => t.torus.0,
        Codim2::Meets(Kind::Grazing { surface, max }) => t.grazing[surface][usize::from(max)],
        Codim2::Meets(Kind::Collapse) | Codim2::Exit { .. } => f64::NAN,
    }
}

/// A switching function's extreme this close to zero at both ends of a step of a grazing
/// curve lies on it (dimensionless displacement; the corrector holds the curve's own to
/// 1e-10).
const COINCIDENT: f64 = 1e-8;

/// The codimension-two points whose test function changed sign between `a` and `b` on a
/// curve of `curve` kind. A turn's `max` is filled in when it is refined.
pub fn crossed(curve: Kind, a: &Tests, b: &Tests) -> Vec<Codim2> {
    let mut candidates = vec![
        Codim2::Turn {
            side: Side::X,
            max: false,
        },
        Codim2::Turn {
            side: Side::Y,
            max: false,
        },
    ];
    if curve == Kind::Fold {
        candidates.push(Codim2::Cusp);
    }
    for other in [Kind::Fold, Kind::PeriodDoubling] {
        if other != curve {
            candidates.push(Codim2::Meets(other));
        }
    }
    // Along a torus curve the product vanishes all along: its own pair is on the circle.
    if curve != Kind::NeimarkSacker && a.torus.1 == b.torus.1 && a.torus.1 > 0 {
        candidates.push(Codim2::Meets(Kind::NeimarkSacker));
    }
    for surface in 0..EVENT_COUNT {
        for max in [false, true] {
            let g = Kind::Grazing { surface, max };
            if g != curve {
                candidates.push(Codim2::Meets(g));
            }
        }
    }
    // Along a grazing curve, another surface's extreme that stays at zero is grazed at
    // the same time (the orbit touches both at once, by the model's symmetry): the curves
    // coincide and meet nowhere.
    let coincident = |c: Codim2, va: f64, vb: f64| {
        matches!((curve, c), (Kind::Grazing { .. }, Codim2::Meets(Kind::Grazing { .. })))
            && va.abs().max(vb.abs()) < COINCIDENT
    };
    let changed = |c: Codim2| {
        let (va, vb) = (value(c, a, a), value(c, b, a));
        va.is_finite() && vb.is_finite() && (va < 0.0) != (vb < 0.0) && !coincident(c, va, vb)
    };
    candidates.retain(|&c| changed(c));
    candidates
}

/// A refined codimension-two point.
#[derive(Clone, Debug)]
pub struct Codim2Point {
    pub kind: Codim2,
    pub point: CurvePoint,
    /// The width of the last bracket, the larger of the two axes' (scaled by their ranges):
    /// how well the point is known.
    pub refined_to: f64,
}

/// The point at arclength `s` from `a` along its tangent.
pub fn point_at(system: &System, a: &CurvePoint, s: f64, o: &CorrectorOptions) -> Result<CurvePoint> {
    let pred = a.z + a.tangent * s;
    let (z, ev, it) = correct_near(system, &pred, &a.tangent, a, o)?;
    let t = tangent(&ev.jacobian, &a.tangent)?;
    curve_point(system, z, ev, t, (a.next_border.clone(), it))
}

/// The larger of the two axes' distances between `p` and `q`, each over its range.
pub fn planar_distance(p: &CurvePoint, q: &CurvePoint) -> f64 {
    [Side::X, Side::Y]
        .iter()
        .map(|&s| (p.z[index(s)] - q.z[index(s)]).abs())
        .fold(0.0, f64::max)
}

/// Refines the zero of `c`'s test function between `a` and `b` (arclength `s_b` apart) to
/// `tolerance` in both axes (scaled). Returns None for a cusp candidate that is a sharp
/// turn.
pub fn refine(
    system: &System,
    c: Codim2,
    (a, ta): (&CurvePoint, &Tests),
    (b, tb): (&CurvePoint, &Tests),
    s_b: f64,
    (o, tolerance): (&CorrectorOptions, f64),
) -> Result<Option<Codim2Point>> {
    let (mut s_lo, mut f_lo, mut p_lo) = (0.0, value(c, ta, ta), a.clone());
    let (mut s_hi, mut f_hi, mut p_hi) = (s_b, value(c, tb, ta), b.clone());
    let mut side = 0i8;
    for _ in 0..60 {
        // A turn's axis is flat in s: its bracket must close in s as well.
        if planar_distance(&p_lo, &p_hi) <= tolerance && (s_hi - s_lo) <= 1e-6 {
            break;
        }
        let Some((s, p)) = falsi_trials((s_lo, f_lo), (s_hi, f_hi))
            .into_iter()
            .find_map(|s| point_at(system, a, s, o).ok().map(|p| (s, p)))
        else {
            break;
        };
        let f = value(c, &tests(&p), ta);
        if (f < 0.0) == (f_lo < 0.0) {
            (s_lo, f_lo, p_lo) = (s, f, p);
            if side == -1 {
                f_hi /= 2.0;
            }
            side = -1;
        } else {
            (s_hi, f_hi, p_hi) = (s, f, p);
            if side == 1 {
                f_lo /= 2.0;
            }
            side = 1;
        }
    }
    let refined_to = planar_distance(&p_lo, &p_hi);
    let best = if f_lo.abs() <= f_hi.abs() { p_lo } else { p_hi };
    let kind = match c {
        Codim2::Cusp => {
            let norm = |t: &Tests| (t.planar[0] * t.planar[0] + t.planar[1] * t.planar[1]).sqrt();
            let tb_ = tests(&best);
            if norm(&tb_) > 0.1 * norm(ta).max(norm(tb)) {
                return Ok(None);
            }
            c
        }
        // The axis grows up to a maximum: its tangent component was positive before.
        Codim2::Turn { side, .. } => Codim2::Turn {
            side,
            max: ta.planar[side.index()] > 0.0,
        },
        _ => c,
    };
    Ok(Some(Codim2Point {
        kind,
        point: best,
        refined_to,
    }))
}

/// The surface label of a grazing curve's kind (empty for the others).
pub fn surface_of(kind: Kind) -> String {
    match kind {
        Kind::Grazing { surface, .. } => Surface::from_index(surface).label(),
        _ => String::new(),
    }
}
