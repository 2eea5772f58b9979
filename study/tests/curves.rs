//! Curves of special points in (ω, ξp) on the seed preset, checked against what does not
//! use them: the one-parameter continuation at fixed ξp (another algorithm: test functions
//! bracketed along a branch, not a defining system), two-way brute-force sweeps (the
//! hysteresis a cusp ends) and plain simulations (where impacts begin).

use std::sync::atomic::AtomicBool;
use wormgear::Params;
use wormgear::settle::run_point;
use wormgear_study::bifurcation::{Branch as SweepBranch, SweepPoint, sweep};
use wormgear_study::curves::codim2::Codim2;
use wormgear_study::curves::plane::{Plane, Side};
use wormgear_study::curves::run::{Curves, CurvesSpec, Progress, run};
use wormgear_study::orbits::branch::ContinuationOptions;
use wormgear_study::orbits::diagram::{self, Diagram};
use wormgear_study::orbits::problem::Parameter;
use wormgear_study::orbits::settings::ContinuationSettings;
use wormgear_study::orbits::special::Kind;
use wormgear_study::params_file::preset;
use wormgear_study::settings::SweepOptions;

const XI: &str = "mesh_damping_ratio";

fn seed_at(xi: f64) -> Params {
    let mut p = preset("seed").unwrap();
    p.set(XI, xi).unwrap();
    p
}

fn period_one() -> ContinuationSettings {
    ContinuationSettings {
        max_period: 1,
        ..ContinuationSettings::default()
    }
}

fn spec(omega: (f64, f64), xi: (f64, f64)) -> CurvesSpec {
    let plane = Plane::omega_and(XI, omega, xi).unwrap();
    CurvesSpec::from_settings(plane, &period_one(), 2000, SweepOptions::default().point).unwrap()
}

fn curves(omega: (f64, f64), xi: (f64, f64)) -> Curves {
    let stop = AtomicBool::new(false);
    let progress = Progress {
        seed: &|_, _, _| {},
        curve: &|_, _, _, _| {},
        stop: &stop,
    };
    run(&preset("seed").unwrap(), &spec(omega, xi), &progress).unwrap()
}

/// The one-parameter continuation along ω at ξp = `xi`, period 1 only.
fn diagram_at(xi: f64, omega: (f64, f64)) -> Diagram {
    diagram_up_to(xi, omega, 1)
}

/// The one-parameter continuation along ω at ξp = `xi`, doublings followed to `max_period`.
fn diagram_up_to(xi: f64, omega: (f64, f64), max_period: u32) -> Diagram {
    let spec = diagram::Spec {
        parameter: Parameter::Omega,
        range: omega,
        start: None,
        flow: Default::default(),
        options: ContinuationOptions {
            max_period,
            ..ContinuationOptions::default()
        },
        settle: SweepOptions::default().point,
    };
    diagram::run(&seed_at(xi), &spec, &mut |_, _, _| true).unwrap()
}

/// Where the curves of `kind` cross ξp = `xi`, ascending.
fn crossings(c: &Curves, kind: Kind, xi: f64) -> Vec<f64> {
    let o = wormgear_study::orbits::corrector::CorrectorOptions::default();
    let mut x: Vec<f64> = c
        .curves
        .iter()
        .filter(|cv| cv.kind() == kind)
        .flat_map(|cv| cv.at(Side::Y, xi, &o).unwrap())
        .map(|p| p.x)
        .collect();
    x.sort_by(f64::total_cmp);
    x.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    x
}

fn specials(d: &Diagram, kind: Kind) -> Vec<f64> {
    let mut x: Vec<f64> = d
        .special_points()
        .filter(|(_, sp)| sp.kind == kind)
        .map(|(_, sp)| sp.point.lambda)
        .collect();
    x.sort_by(f64::total_cmp);
    x
}

fn two_way(p: &Params, grid: &[f64]) -> Vec<SweepPoint> {
    let opts = SweepOptions {
        point: SweepOptions::default().point,
        chunks: 1,
    };
    sweep(
        p,
        grid,
        &[SweepBranch::Up, SweepBranch::Down],
        &opts,
        &|_| {},
        &AtomicBool::new(false),
    )
    .unwrap()
}

fn grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n).map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64).collect()
}

#[test]
fn the_fold_and_doubling_curves_pass_through_the_one_parameter_special_points_at_each_damping() {
    let omega = (0.55, 0.7);
    let c = curves(omega, (0.02, 0.3));
    for xi in [0.04, 0.1] {
        let d = diagram_at(xi, omega);
        for kind in [Kind::Fold, Kind::PeriodDoubling] {
            let (from_curves, from_branch) = (crossings(&c, kind, xi), specials(&d, kind));
            assert_eq!(
                from_curves.len(),
                from_branch.len(),
                "{} at xi_p = {xi}: curves {from_curves:?}, branch {from_branch:?}",
                kind.label()
            );
            for (a, b) in from_curves.iter().zip(&from_branch) {
                assert!(
                    (a - b).abs() <= 1e-6,
                    "{} at xi_p = {xi}: curve {a}, branch {b}",
                    kind.label()
                );
            }
        }
    }
    // At 0.1 the jump's two folds are still there, the window's doublings are not: the
    // doubling curve turned below (at its TP in xi_p).
    let d = diagram_at(0.1, omega);
    assert_eq!(specials(&d, Kind::Fold).len(), 2);
    assert!(specials(&d, Kind::PeriodDoubling).is_empty());
    let turn = c
        .codim2_points()
        .find(|(cv, cp)| {
            cv.kind() == Kind::PeriodDoubling
                && matches!(
                    cp.kind,
                    Codim2::Turn {
                        side: Side::Y,
                        max: true
                    }
                )
        })
        .expect("the window's doubling curve turns in xi_p")
        .1;
    assert!((0.04..0.1).contains(&turn.point.y), "{}", turn.point.y);
}

/// Whether the up and down sweeps settled on different orbits at each ω (their xn ranges
/// differ by more than `tol`).
fn differs(points: &[SweepPoint], tol: f64) -> Vec<(f64, bool)> {
    let up: Vec<&SweepPoint> = points.iter().filter(|p| p.branch == SweepBranch::Up).collect();
    let down: Vec<&SweepPoint> = points.iter().filter(|p| p.branch == SweepBranch::Down).collect();
    up.iter()
        .map(|u| {
            let d = down
                .iter()
                .find(|d| d.omega().to_bits() == u.omega().to_bits())
                .unwrap();
            let gap = (u.result.xn_max - d.result.xn_max)
                .abs()
                .max((u.result.xn_min - d.result.xn_min).abs());
            (u.omega(), gap > tol)
        })
        .collect()
}

#[test]
fn the_jump_ends_at_the_cusp_where_the_two_way_sweep_stops_showing_hysteresis() {
    let c = curves((0.55, 0.7), (0.02, 0.3));
    let cusps: Vec<_> = c.codim2_points().filter(|(_, cp)| cp.kind == Codim2::Cusp).collect();
    assert_eq!(cusps.len(), 1, "{cusps:?}");
    let cusp = &cusps[0].1.point;
    assert!(cusp.y > 0.1 && cusp.y < 0.3, "the cusp at xi_p = {}", cusp.y);
    // Below the cusp: two folds, bistable between them (the up sweep holds the upper
    // orbit, the down sweep the lower) and nowhere else.
    let below = cusp.y - 0.03;
    let folds = crossings(&c, Kind::Fold, below);
    assert_eq!(folds.len(), 2, "{folds:?}");
    let (lo, hi) = (folds[0], folds[1]);
    let h = (hi - lo) / 12.0;
    let sweep = two_way(&seed_at(below), &grid(lo - 4.0 * h, hi + 4.0 * h, 21));
    for (w, d) in differs(&sweep, 1e-3) {
        if w > lo + h && w < hi - h {
            assert!(d, "omega {w} inside the folds [{lo}, {hi}]: the sweeps agree");
        } else if w < lo - h || w > hi + h {
            assert!(!d, "omega {w} outside the folds [{lo}, {hi}]: the sweeps differ");
        }
    }
    // Above it: no fold, and no hysteresis anywhere near.
    let above = cusp.y + 0.02;
    assert!(crossings(&c, Kind::Fold, above).is_empty());
    let sweep = two_way(&seed_at(above), &grid(cusp.x - 0.04, cusp.x + 0.04, 21));
    assert!(
        differs(&sweep, 1e-3).iter().all(|(_, d)| !d),
        "hysteresis above the cusp"
    );
}

#[test]
fn a_period_doubling_curve_turns_at_the_damping_above_which_the_branch_has_no_doubling() {
    let omega = (0.75, 1.9);
    let c = curves(omega, (0.02, 0.3));
    let (cv, turn) = c
        .codim2_points()
        .find(|(cv, cp)| {
            cv.kind() == Kind::PeriodDoubling
                && matches!(
                    cp.kind,
                    Codim2::Turn {
                        side: Side::Y,
                        max: true
                    }
                )
        })
        .expect("the doubling curve turns in xi_p");
    // Both of its ends are the lower edge's two doublings: one curve over its turn.
    assert_eq!(cv.points.first().unwrap().y, 0.02);
    assert_eq!(cv.points.last().unwrap().y, 0.02);
    let top = turn.point.y;
    let below = diagram_at(top - 0.003, omega);
    let pd = specials(&below, Kind::PeriodDoubling);
    assert_eq!(pd.len(), 2, "{pd:?}");
    assert!(
        pd[0] < turn.point.x && turn.point.x < pd[1],
        "{pd:?} around {}",
        turn.point.x
    );
    let above = diagram_at(top + 0.003, omega);
    assert!(specials(&above, Kind::PeriodDoubling).is_empty());
}

#[test]
fn the_grazing_curve_is_where_impacts_begin() {
    let c = curves((0.45, 0.75), (0.02, 0.5));
    let point = SweepOptions::default().point;
    for xi in [0.2, 0.45] {
        let x = crossings(&c, Kind::Grazing { surface: 0, max: false }, xi);
        assert_eq!(x.len(), 1, "{x:?}");
        let p = seed_at(xi);
        let before = run_point(&p, x[0] - 0.005, None, &point).unwrap();
        let after = run_point(&p, x[0] + 0.005, None, &point).unwrap();
        assert_eq!(before.impacts_per_period, 0.0, "xi_p = {xi}, omega {}", x[0] - 0.005);
        assert!(after.impacts_per_period > 0.0, "xi_p = {xi}, omega {}", x[0] + 0.005);
    }
}

#[test]
fn bad_input_is_refused_before_any_work() {
    let base = preset("seed").unwrap();
    let bad_steps = ContinuationSettings {
        step: 1.0,
        max_step: 0.5,
        ..ContinuationSettings::default()
    };
    let plane = Plane::omega_and(XI, (0.5, 0.7), (0.02, 0.3)).unwrap();
    assert!(CurvesSpec::from_settings(plane.clone(), &bad_steps, 2000, SweepOptions::default().point).is_err());
    let s = CurvesSpec::from_settings(plane, &period_one(), 1, SweepOptions::default().point).unwrap();
    assert!(s.validate_for(&base).is_err(), "a curve of one point");
    // A corner of the box the parameters refuse (a negative damping).
    let negative = spec((0.5, 0.7), (-0.1, 0.3));
    assert!(negative.validate_for(&base).is_err());
    let stop = AtomicBool::new(false);
    let progress = Progress {
        seed: &|_, _, _| panic!("no work before the checks"),
        curve: &|_, _, _, _| panic!("no work before the checks"),
        stop: &stop,
    };
    assert!(run(&base, &negative, &progress).is_err());
    let ok = spec((0.5, 0.7), (0.02, 0.3));
    assert!(ok.map_spec(&base, (1, 5), Default::default()).is_err());
    let m = ok.map_spec(&base, (5, 3), Default::default()).unwrap().unwrap();
    assert_eq!((m.omegas.len(), m.values.len()), (5, 3));
    assert_eq!((m.omegas[0], m.omegas[4], m.values[2]), (0.5, 0.7, 0.3));
}

#[test]
fn the_defining_systems_jacobian_matches_central_differences_of_its_residual() {
    use wormgear_study::curves::system::{EQUATIONS, UNKNOWNS};
    let c = curves((0.55, 0.7), (0.02, 0.3));
    for cv in &c.curves {
        let sys = &cv.system;
        // Points away from the ends (where a box edge was landed on), every 20th.
        for q in cv.points.iter().skip(5).step_by(20) {
            let b = q.next_border.as_ref();
            let ev = sys.evaluate(&q.z, b).unwrap();
            let (mut diff, mut size) = ([0.0f64; EQUATIONS], [0.0f64; EQUATIONS]);
            for j in 0..UNKNOWNS {
                let h = 1e-6;
                let (mut zp, mut zm) = (q.z, q.z);
                zp[j] += h;
                zm[j] -= h;
                let fd = (sys.residual(&zp, b).unwrap() - sys.residual(&zm, b).unwrap()) / (2.0 * h);
                for i in 0..EQUATIONS {
                    diff[i] = diff[i].max((fd[i] - ev.jacobian[(i, j)]).abs());
                    size[i] = size[i].max(fd[i].abs());
                }
            }
            let g = (0..EQUATIONS - 1)
                .map(|i| diff[i] / size[i].max(1.0))
                .fold(0.0, f64::max);
            let psi = diff[EQUATIONS - 1] / size[EQUATIONS - 1].max(1e-12);
            let at = format!("{} curve at ({}, {})", cv.kind().label(), q.x, q.y);
            // The orbit's rows come from the variational equations (1e-9 to 3e-7 here);
            // the test function's from a symmetric difference of two variational flows,
            // whose error grows near a grazing (the vector field's kink): 2e-7 far from
            // one, 2.3e-3 at 0.01 from it.
            assert!(g <= 1e-6, "{at}: the orbit's rows differ by {g:e}");
            assert!(psi <= 1e-2, "{at}: the test function's row differs by {psi:e}");
        }
    }
}

#[test]
fn margins_along_each_axis_are_where_the_curves_cross_the_operating_points_lines() {
    use wormgear_study::curves::margins::{Boundary, Free, MarginsSpec, margins};
    let mut p = seed_at(0.08);
    p.set_omega(0.7).unwrap();
    let spec = MarginsSpec {
        curves: spec((0.45, 1.9), (0.02, 0.3)),
    };
    let stop = AtomicBool::new(false);
    let progress = Progress {
        seed: &|_, _, _| {},
        curve: &|_, _, _, _| {},
        stop: &stop,
    };
    let m = margins(&p, &spec, &progress).unwrap();
    assert!((m.at.0 - 0.7).abs() < 1e-12 && m.at.1 == 0.08, "{:?}", m.at);
    let o = wormgear_study::orbits::corrector::CorrectorOptions::default();
    let find = |b: Boundary, side: Side, above: bool| {
        m.nearest
            .iter()
            .find(|n| n.boundary == b && n.along == side && n.above == above)
            .unwrap_or_else(|| panic!("no {} {side:?} above={above}: {:?}", b.label(), m.nearest))
    };
    // Along omega at xi_p = 0.08: the next doubling above 0.7 is where the PD curve crosses
    // xi_p = 0.08 first above it (another computation: the curve solved on that line).
    let pd = find(Boundary::PeriodDoubling, Side::X, true);
    let on_line = crossings(&m.curves, Kind::PeriodDoubling, 0.08);
    let next = on_line.iter().copied().find(|x| *x > 0.7).unwrap();
    assert!((pd.value - next).abs() <= 1e-6, "{} against {next}", pd.value);
    assert!((pd.distance - (next - 0.7)).abs() <= 1e-6);
    // Below it, the jump's fold, where the fold curve crosses the line.
    let jump = find(Boundary::Jump, Side::X, false);
    let folds = crossings(&m.curves, Kind::Fold, 0.08);
    assert!(
        folds.iter().any(|x| (x - jump.value).abs() <= 1e-6),
        "{} not in {folds:?}",
        jump.value
    );
    // Along xi_p at omega = 0.7, the nearest boundary of each kind is where a curve of that
    // kind crosses omega = 0.7 nearest 0.08.
    for n in m.nearest.iter().filter(|n| n.along == Side::Y) {
        let kind = match n.boundary {
            Boundary::ImpactOnset => continue,
            Boundary::Jump => Kind::Fold,
            Boundary::PeriodDoubling => Kind::PeriodDoubling,
            Boundary::Torus => continue,
        };
        let ys: Vec<f64> = m
            .curves
            .curves
            .iter()
            .filter(|c| c.kind() == kind && c.period() == n.period)
            .flat_map(|c| c.at(Side::X, 0.7, &o).unwrap())
            .map(|q| q.y)
            .collect();
        assert!(
            ys.iter().any(|y| (y - n.value).abs() <= 1e-6),
            "{} along xi_p at {}: curves cross at {ys:?}",
            n.boundary.label(),
            n.value
        );
    }
    // The range answers are the curves' extremes: the doublings' highest turn and the
    // jump's cusp.
    let free = |b: Boundary| m.free.iter().find(|(k, _)| *k == b).unwrap().1.clone();
    let Free::Above { value: pd_free, .. } = free(Boundary::PeriodDoubling) else {
        panic!("{:?}", free(Boundary::PeriodDoubling));
    };
    let top = m
        .curves
        .codim2_points()
        .filter(|(c, cp)| {
            c.kind() == Kind::PeriodDoubling
                && matches!(
                    cp.kind,
                    Codim2::Turn {
                        side: Side::Y,
                        max: true
                    }
                )
        })
        .map(|(_, cp)| cp.point.y)
        .fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(pd_free, top);
    let Free::Above { value: jump_free, .. } = free(Boundary::Jump) else {
        panic!("{:?}", free(Boundary::Jump));
    };
    // Two jumps: the small one just above the grazing and the large one; the higher cusp.
    let cusp = m
        .curves
        .codim2_points()
        .filter(|(_, cp)| cp.kind == Codim2::Cusp)
        .map(|(_, cp)| cp.point.y)
        .fold(f64::NEG_INFINITY, f64::max);
    assert!((jump_free - cusp).abs() <= 1e-9, "{jump_free} against the cusp {cusp}");
    // The torus: the range is free above the highest NS curve inside it, or everywhere.
    assert!(
        !matches!(free(Boundary::Torus), Free::NotWithinBox),
        "{:?}",
        free(Boundary::Torus)
    );
}

#[test]
fn the_grazing_curve_is_the_regime_maps_impact_onset_boundary_within_a_cell() {
    use wormgear_study::regime::{RegimeMap, map_until};
    let s = spec((0.45, 0.75), (0.02, 0.5));
    let c = curves((0.45, 0.75), (0.02, 0.5));
    let base = preset("seed").unwrap();
    let ms = s.map_spec(&base, (31, 5), Default::default()).unwrap().unwrap();
    let m = RegimeMap::from_columns(&ms, map_until(&ms, &|_| {}, &AtomicBool::new(false)).unwrap()).unwrap();
    let cell = (0.75 - 0.45) / 30.0;
    for col in &m.columns {
        // The up sweep's first cell that impacts, and the grazing curve on that row.
        let onset = col
            .cells
            .iter()
            .filter(|x| x.branch == SweepBranch::Up)
            .find(|x| x.impacts_per_period > 0.0)
            .expect("impacts somewhere on the row")
            .omega;
        let x = crossings(&c, Kind::Grazing { surface: 0, max: false }, col.value);
        assert_eq!(x.len(), 1, "xi_p = {}: {x:?}", col.value);
        assert!(
            onset >= x[0] && onset - x[0] <= cell,
            "xi_p = {}: the map's first impacting cell {onset}, the grazing curve {}",
            col.value,
            x[0]
        );
    }
}

#[test]
fn torus_curves_pass_through_the_one_parameter_ns_points_and_meet_the_doubling_curve_where_it_meets_them() {
    use wormgear_study::curves::system::{EQUATIONS, UNKNOWNS};
    let omega = (0.58, 0.64);
    let plane = Plane::omega_and(XI, omega, (0.02, 0.08)).unwrap();
    let two = ContinuationSettings {
        max_period: 2,
        ..ContinuationSettings::default()
    };
    let s = CurvesSpec::from_settings(plane, &two, 2000, SweepOptions::default().point).unwrap();
    let stop = AtomicBool::new(false);
    let progress = Progress {
        seed: &|_, _, _| {},
        curve: &|_, _, _, _| {},
        stop: &stop,
    };
    let c = run(&preset("seed").unwrap(), &s, &progress).unwrap();
    let ns = Kind::NeimarkSacker;
    assert!(c.curves.iter().any(|cv| cv.kind() == ns), "no torus curve");
    // At xi_p = 0.03, every torus point of the one-parameter continuation (periods 1 and 2)
    // is where a torus curve crosses the line. (The curves cross it once more, at 0.62084,
    // on a period-2 orbit the continuation at 0.03 does not reach: on its period-2 branch
    // the complex pair has |mu| = 0.94 there, rising to 1 at its own torus point 0.62126.)
    let d = diagram_up_to(0.03, omega, 2);
    let (from_curves, from_branch) = (crossings(&c, ns, 0.03), specials(&d, ns));
    assert!(from_branch.len() >= 3, "{from_branch:?}");
    for b in &from_branch {
        assert!(
            from_curves.iter().any(|a| (a - b).abs() <= 1e-6),
            "NS at xi_p = 0.03 on the branch at {b}: the curves cross at {from_curves:?}"
        );
    }
    assert!(from_curves.len() <= from_branch.len() + 1, "{from_curves:?}");
    // Where the torus curve meets the doubling curve, found from either: the torus test
    // along the PD curve, the doubling test along the NS curve.
    let meets = |on: Kind| -> Vec<(f64, f64)> {
        c.codim2_points()
            .filter(|(cv, cp)| cv.kind() == on && cp.kind.label(on) == "PDNS")
            .map(|(_, cp)| (cp.point.x, cp.point.y))
            .collect()
    };
    let (on_ns, on_pd) = (meets(ns), meets(Kind::PeriodDoubling));
    assert!(!on_ns.is_empty(), "no PDNS point on a torus curve");
    for (x, y) in &on_ns {
        assert!(
            on_pd
                .iter()
                .any(|(u, v)| (u - x).abs() <= 1e-6 && (v - y).abs() <= 1e-6),
            "PDNS at ({x}, {y}) on the torus curve, {on_pd:?} on the doubling curves"
        );
    }
    // The torus test function's row of the Jacobian against central differences.
    let cv = c.curves.iter().find(|cv| cv.kind() == ns).unwrap();
    for q in cv.points.iter().skip(5).step_by(25) {
        let ev = cv.system.evaluate(&q.z, None).unwrap();
        let (mut diff, mut size) = (0.0f64, 0.0f64);
        for j in 0..UNKNOWNS {
            let h = 1e-6;
            let (mut zp, mut zm) = (q.z, q.z);
            zp[j] += h;
            zm[j] -= h;
            let fd = (cv.system.residual(&zp, None).unwrap() - cv.system.residual(&zm, None).unwrap()) / (2.0 * h);
            diff = diff.max((fd[EQUATIONS - 1] - ev.jacobian[(EQUATIONS - 1, j)]).abs());
            size = size.max(fd[EQUATIONS - 1].abs());
        }
        assert!(
            diff <= 1e-3 * size,
            "torus row at ({}, {}): {diff:e} of {size:e}",
            q.x,
            q.y
        );
    }
}
