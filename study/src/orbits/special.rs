//! The special points of a branch: where stability is lost or gained, and where the orbit
//! starts or stops touching a surface. Each has a test function that changes sign there,
//! evaluated at every point of the branch; a sign change between two points is refined on
//! the arclength between them (Illinois' regula falsi on the test function, every trial a
//! corrected orbit) until the parameter is known to `refine_tolerance`.
//!
//! - **LP** (fold): the parameter's component of the tangent, which is proportional to
//!   det [Qᵀ(M − I); nᵀ] and so vanishes exactly where a multiplier is +1.
//! - **PD** (period doubling): Π (1 + μ) over the multipliers, det(M + I) across n, which
//!   changes sign where a real multiplier passes −1.
//! - **NS** (Neimark–Sacker): Π (|μ|² − 1) over the complex pairs, compared only between
//!   points with as many pairs.
//! - **GR** (grazing): the minimum and the maximum of each switching function over the
//!   orbit; the orbit touches that surface where one passes zero. The multipliers jump
//!   there (a new contact segment, or one lost).
//! - **Collapse** (on a branch of doubled period 2k): d = y(kT) − y(0), the orbit's shift
//!   over half its period, shrinks to zero where the branch meets the branch of half its
//!   period again (the period doubling undone), and points the other way past it (the
//!   continuation would go on along the same orbits, shifted by kT, or land on the branch
//!   of half the period). The test function is d at the next point projected on d at the
//!   last, less a small floor; the branch ends at its zero, a PD of the branch of half the
//!   period. The parameter turns there too, so the fold test's sign
//!   change that comes with it is not a fold.

use super::corrector::{BranchPoint, CorrectorOptions, branch_point, correct_near, tangent};
use super::problem::Problem;
use super::variational::flow_state;
use nalgebra::Complex;
use wormgear::dof::{STATE_DIM, State};
use wormgear::error::Result;
use wormgear::model::{EVENT_COUNT, Surface};

/// A shift over half the period below this (relative to the state's size, far above the
/// flow's tolerance) makes an orbit of a doubled branch one of half its period: where a
/// step overshoots the collapse onto the branch of half the period, the test function is
/// negative there as it is past the collapse on the mirrored orbits.
const HALF_PERIOD_FLOOR: f64 = 1e-5;

/// The kinds of special point.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Fold,
    PeriodDoubling,
    NeimarkSacker,
    /// The extreme (`max`: the maximum, else the minimum) of switching function `surface`
    /// passes zero.
    Grazing {
        surface: usize,
        max: bool,
    },
    /// A branch of doubled period returns to the branch of half its period.
    Collapse,
}

impl Kind {
    /// The label in the files: LP, PD, NS, GR (AUTO's and BifurcationKit's names).
    pub fn label(self) -> &'static str {
        match self {
            Kind::Fold => "LP",
            Kind::PeriodDoubling | Kind::Collapse => "PD",
            Kind::NeimarkSacker => "NS",
            Kind::Grazing { .. } => "GR",
        }
    }

    /// The surface a grazing touches, labelled as in events.csv ("mesh+b", ...), with the
    /// side the orbit reaches it from.
    pub fn surface_label(self) -> String {
        match self {
            Kind::Grazing { surface, max } => {
                format!(
                    "{} ({})",
                    Surface::from_index(surface).label(),
                    if max { "max" } else { "min" }
                )
            }
            _ => String::new(),
        }
    }
}

/// A refined special point.
#[derive(Clone, Debug)]
pub struct SpecialPoint {
    pub kind: Kind,
    pub point: BranchPoint,
    /// The width of the last bracket in the parameter: how well the point is known.
    pub refined_to: f64,
    /// The multiplier that crossed (None for a grazing).
    pub multiplier: Option<Complex<f64>>,
    pub stable_before: bool,
    pub stable_after: bool,
}

/// The values of every test function at one point.
#[derive(Clone, Debug)]
pub struct Tests {
    fold: f64,
    doubling: f64,
    torus: (f64, usize),
    grazing: [[f64; 2]; EVENT_COUNT],
    /// On a branch of doubled period: y(kT) − y(0) across the neutral direction, and the
    /// size below which the orbit counts as one of half the period.
    half_shift: Option<(State, f64)>,
}

impl Tests {
    /// On a branch of doubled period, y(kT) − y(0) across the neutral direction: the other
    /// copy of the orbit is at y(0) plus it.
    pub fn half_shift(&self) -> Option<&State> {
        self.half_shift.as_ref().map(|(d, _)| d)
    }
}

/// The test functions at `p`, a point of a branch of `problem`.
pub fn tests(problem: &Problem, p: &BranchPoint) -> Result<Tests> {
    let (doubling, torus) = multiplier_tests(&p.multipliers);
    let grazing = std::array::from_fn(|k| [p.profile.g_min[k].value, p.profile.g_max[k].value]);
    let half_shift = if problem.period.is_multiple_of(2) {
        let (model, duration) = problem.model(p.lambda)?;
        let y = p.y();
        let mut d = flow_state(&model, 0.0, &y, duration / 2.0, &problem.flow)? - y;
        model.remove_neutral_rotation(&mut d);
        Some((d, HALF_PERIOD_FLOOR * y.amax().max(1.0)))
    } else {
        None
    };
    Ok(Tests {
        fold: p.tangent[STATE_DIM],
        doubling,
        torus,
        grazing,
        half_shift,
    })
}

/// The period doubling's test function, Π (1 + μ), and the Neimark–Sacker one, Π (|μ|² − 1)
/// over the complex pairs (one of each), with the number of pairs.
fn multiplier_tests(multipliers: &[Complex<f64>]) -> (f64, (f64, usize)) {
    let doubling = multipliers
        .iter()
        .fold(Complex::new(1.0, 0.0), |acc, m| acc * (m + 1.0))
        .re;
    let upper: Vec<&Complex<f64>> = multipliers.iter().filter(|m| m.im > 1e-12).collect();
    let torus = (upper.iter().map(|m| m.norm_sqr() - 1.0).product(), upper.len());
    (doubling, torus)
}

/// The test function of `kind` at `t`; the collapse's is measured against the shift at
/// `reference`, the last point before the interval.
fn value(kind: Kind, t: &Tests, reference: &Tests) -> f64 {
    match kind {
        Kind::Fold => t.fold,
        Kind::PeriodDoubling => t.doubling,
        Kind::NeimarkSacker => t.torus.0,
        Kind::Grazing { surface, max } => t.grazing[surface][usize::from(max)],
        Kind::Collapse => match (&t.half_shift, &reference.half_shift) {
            (Some((d, floor)), Some((r, _))) => d.dot(r) / r.norm() - floor,
            _ => f64::NAN,
        },
    }
}

/// The kinds whose test function changed sign between `a` and `b`.
pub fn crossed(a: &Tests, b: &Tests) -> Vec<Kind> {
    let mut kinds = vec![Kind::Fold, Kind::PeriodDoubling];
    if a.torus.1 == b.torus.1 && a.torus.1 > 0 {
        kinds.push(Kind::NeimarkSacker);
    }
    for surface in 0..EVENT_COUNT {
        for max in [false, true] {
            kinds.push(Kind::Grazing { surface, max });
        }
    }
    kinds.push(Kind::Collapse);
    let changed = |k: Kind| {
        let (va, vb) = (value(k, a, a), value(k, b, a));
        va.is_finite() && vb.is_finite() && (va < 0.0) != (vb < 0.0)
    };
    let collapse = changed(Kind::Collapse);
    kinds.retain(|&k| changed(k) && !(k == Kind::Fold && collapse));
    kinds
}

/// The orbit at arclength `s` from `a` along its tangent.
fn point_at(problem: &Problem, a: &BranchPoint, s: f64, o: &CorrectorOptions) -> Result<BranchPoint> {
    let pred = a.u + a.tangent * s;
    let (u, ev, it) = correct_near(problem, &pred, &a.tangent, a, o)?;
    let t = tangent(&ev, &a.tangent)?;
    branch_point(problem, u, ev, t, it)
}

/// The trials of one step of Illinois' regula falsi on the bracket (s_lo, f_lo), (s_hi,
/// f_hi): the secant's zero (the midpoint where it falls outside), then the midpoint, for
/// when the corrector fails at the first. Special points along a branch and
/// codimension-two points along a curve are refined the same way.
pub(crate) fn falsi_trials((s_lo, f_lo): (f64, f64), (s_hi, f_hi): (f64, f64)) -> [f64; 2] {
    let mid = 0.5 * (s_lo + s_hi);
    let s = (s_lo * f_hi - s_hi * f_lo) / (f_hi - f_lo);
    [if s.is_finite() && s > s_lo && s < s_hi { s } else { mid }, mid]
}

/// Refines the zero of `kind`'s test function between `a` and `b` (arclength `s_b` apart).
pub fn refine(
    problem: &Problem,
    kind: Kind,
    (a, ta): (&BranchPoint, &Tests),
    (b, tb): (&BranchPoint, &Tests),
    s_b: f64,
    o: &CorrectorOptions,
    lambda_tolerance: f64,
) -> Result<SpecialPoint> {
    let (mut s_lo, mut f_lo, mut lam_lo) = (0.0, value(kind, ta, ta), a.lambda);
    let (mut s_hi, mut f_hi, mut lam_hi) = (s_b, value(kind, tb, ta), b.lambda);
    let (mut p_lo, mut p_hi) = (a.clone(), b.clone());
    let mut side = 0i8;
    for _ in 0..60 {
        // A fold's parameter is flat in s: its bracket must close in s as well.
        let closed = (lam_hi - lam_lo).abs() <= lambda_tolerance && (s_hi - s_lo) <= 1e-6;
        if closed {
            break;
        }
        // Where the corrector fails (near a branch point, say), the bisection point; where
        // that fails too, the bracket so far is the answer (its width says how good).
        let Some((s, p)) = falsi_trials((s_lo, f_lo), (s_hi, f_hi))
            .into_iter()
            .find_map(|s| point_at(problem, a, s, o).ok().map(|p| (s, p)))
        else {
            break;
        };
        let Ok(t) = tests(problem, &p) else {
            break;
        };
        let f = value(kind, &t, ta);
        if (f < 0.0) == (f_lo < 0.0) {
            (s_lo, f_lo, lam_lo, p_lo) = (s, f, p.lambda, p);
            if side == -1 {
                f_hi /= 2.0;
            }
            side = -1;
        } else {
            (s_hi, f_hi, lam_hi, p_hi) = (s, f, p.lambda, p);
            if side == 1 {
                f_lo /= 2.0;
            }
            side = 1;
        }
    }
    // The end of the bracket nearer the zero; for a collapse the end still on the doubled
    // branch (the other may lie on the branch of half the period).
    let best = if kind == Kind::Collapse || f_lo.abs() <= f_hi.abs() {
        p_lo
    } else {
        p_hi
    };
    let multiplier = crossing_multiplier(kind, &best);
    Ok(SpecialPoint {
        kind,
        refined_to: (lam_hi - lam_lo).abs(),
        multiplier,
        stable_before: a.stable(),
        stable_after: b.stable(),
        point: best,
    })
}

/// The multiplier that crossed at a refined point: the real one nearest +1 (fold) or −1
/// (period doubling), the complex one nearest the unit circle (Neimark–Sacker).
fn crossing_multiplier(kind: Kind, p: &BranchPoint) -> Option<Complex<f64>> {
    let nearest = |target: &dyn Fn(&Complex<f64>) -> f64| {
        p.multipliers
            .iter()
            .copied()
            .min_by(|x, y| target(x).total_cmp(&target(y)))
    };
    match kind {
        Kind::Fold => nearest(&|m| (m - 1.0).norm()),
        Kind::PeriodDoubling => nearest(&|m| (m + 1.0).norm()),
        // The doubled orbit's +1 is the half-period orbit's −1.
        Kind::Collapse => nearest(&|m| (m - 1.0).norm()),
        Kind::NeimarkSacker => nearest(&|m| {
            if m.im.abs() > 1e-12 {
                (m.norm() - 1.0).abs()
            } else {
                f64::INFINITY
            }
        }),
        Kind::Grazing { .. } => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(multipliers: &[Complex<f64>]) -> Tests {
        let (doubling, torus) = multiplier_tests(multipliers);
        Tests {
            fold: 1.0,
            doubling,
            torus,
            grazing: [[-1.0, 1.0]; EVENT_COUNT],
            half_shift: None,
        }
    }

    fn pair(r: f64, arg: f64) -> [Complex<f64>; 2] {
        let m = Complex::from_polar(r, arg);
        [m, m.conj()]
    }

    #[test]
    fn a_complex_pair_leaving_the_unit_circle_is_a_neimark_sacker_point_and_nothing_else() {
        let inside = [pair(0.99, 1.2), pair(0.5, 2.0)].concat();
        let outside = [pair(1.01, 1.25), pair(0.5, 2.0)].concat();
        assert_eq!(crossed(&at(&inside), &at(&outside)), vec![Kind::NeimarkSacker]);
        // Both pairs leave: the product's sign is back, nothing shows (the step control
        // keeps steps short enough for one crossing).
        let both = [pair(1.01, 1.25), pair(1.02, 2.0)].concat();
        assert!(crossed(&at(&inside), &at(&both)).is_empty());
        // A pair that becomes two real multipliers is not compared.
        let real = [
            vec![Complex::new(0.995, 0.0), Complex::new(1.005, 0.0)],
            pair(0.5, 2.0).to_vec(),
        ]
        .concat();
        assert!(!crossed(&at(&inside), &at(&real)).contains(&Kind::NeimarkSacker));
    }

    #[test]
    fn a_real_multiplier_passing_minus_one_is_a_period_doubling() {
        let before = [vec![Complex::new(-0.98, 0.0)], pair(0.5, 2.0).to_vec()].concat();
        let after = [vec![Complex::new(-1.03, 0.0)], pair(0.5, 2.0).to_vec()].concat();
        assert_eq!(crossed(&at(&before), &at(&after)), vec![Kind::PeriodDoubling]);
        // A pair passing through −1 as a pair changes no sign (|1 + μ|² stays positive).
        assert!(crossed(&at(&pair(0.9, 3.0)), &at(&pair(0.9, -3.0 + std::f64::consts::TAU))).is_empty());
    }
}
