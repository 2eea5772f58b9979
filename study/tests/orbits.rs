//! Periodic orbits, their multipliers and their continuation, each against an expectation
//! computed another way: central differences of the plain flow, a monodromy built column by
//! column with fixed-step RK4, Liouville's formula with a trace from differences of the
//! right-hand side, and brute-force sweeps of the same preset.

use nalgebra::Complex;
use wormgear::Params;
use wormgear::analysis::Motion;
use wormgear::dof::{DOF, STATE_DIM, State};
use wormgear::model::{Jacobian, Sides, WormGearModel};
use wormgear::ode::{OdeSystem, Solver, SolverOptions, rk4_fixed};
use wormgear::settle::{PointOptions, run_point};
use wormgear_study::bifurcation::{Branch as SweepBranch, SweepPoint, sweep};
use wormgear_study::orbits::diagram::{Diagram, Spec, run};
use wormgear_study::orbits::problem::Parameter;
use wormgear_study::orbits::profile::profile;
use wormgear_study::orbits::shooting::{ShootingOptions, complement_basis, multipliers, shoot};
use wormgear_study::orbits::special::Kind;
use wormgear_study::orbits::variational::{FlowOptions, JacobianSource, Matrix, flow, flow_state, flow_with};
use wormgear_study::params_file::preset;
use wormgear_study::settings::SweepOptions;

fn seed() -> Params {
    preset("seed").unwrap()
}

fn model_at(omega: f64) -> WormGearModel {
    let mut p = seed();
    p.set_omega(omega).unwrap();
    WormGearModel::new(&p).unwrap()
}

/// The settled period-k orbit at `omega`, by shooting from a settled simulation.
fn orbit(omega: f64) -> wormgear_study::orbits::shooting::Orbit {
    let p = seed();
    let settled = run_point(&p, omega, None, &PointOptions::default()).unwrap();
    let Motion::Periodic(k) = settled.motion else {
        panic!("omega = {omega}: {:?}", settled.motion)
    };
    shoot(&p, omega, k, &settled.end_state, &ShootingOptions::default()).unwrap()
}

fn tight() -> FlowOptions {
    FlowOptions {
        rtol: 1e-12,
        atol: 1e-14,
        ..FlowOptions::default()
    }
}

/// ∂φ/∂y0 by central differences of the state's flow alone, step `eps` per component.
fn central_differences(model: &WormGearModel, t0: f64, y0: &State, duration: f64, eps: f64) -> Matrix {
    let mut m = Matrix::zeros();
    for c in 0..STATE_DIM {
        let mut plus = *y0;
        let mut minus = *y0;
        plus[c] += eps;
        minus[c] -= eps;
        let d = (flow_state(model, t0, &plus, duration, &tight()).unwrap()
            - flow_state(model, t0, &minus, duration, &tight()).unwrap())
            / (2.0 * eps);
        m.set_column(c, &d);
    }
    m
}

/// ∂f/∂y_c at `(tau, y)` by central differences of the right-hand side.
fn rhs_difference(model: &WormGearModel, tau: f64, y: &State, c: usize) -> State {
    let (mut a, mut b) = (*y, *y);
    a[c] += 1e-7;
    b[c] -= 1e-7;
    let (mut fa, mut fb) = (State::zeros(), State::zeros());
    model.rhs(tau, &a, &mut fa);
    model.rhs(tau, &b, &mut fb);
    (fa - fb) / 2e-7
}

fn relative_difference(a: &Matrix, b: &Matrix) -> f64 {
    (a - b).amax() / b.amax()
}

/// The first two crossings of any switching surface from `(0, y0)`.
fn first_two_events(model: &WormGearModel, y0: &State) -> (f64, f64) {
    let mut solver = Solver::new(model, 0.0, *y0, SolverOptions::uniform(1e-12, 1e-14)).unwrap();
    let mut times = Vec::new();
    while times.len() < 2 {
        let out = solver.step(model, 1e3).unwrap();
        if let Some(set) = out.events {
            times.push(set.t);
        }
    }
    (times[0], times[1])
}

/// A Jacobian that drops the contact terms (every dead zone taken as inside its clearance).
struct WithoutContact;
impl JacobianSource for WithoutContact {
    fn jacobian(&self, model: &WormGearModel, tau: f64, _sides: Sides) -> Jacobian {
        model.jacobian(tau, Sides::default()).unwrap()
    }
}

/// A Jacobian with the sign of the dampers to ground flipped.
struct FlippedDamping;
impl JacobianSource for FlippedDamping {
    fn jacobian(&self, model: &WormGearModel, tau: f64, sides: Sides) -> Jacobian {
        let mut j = model.jacobian(tau, sides).unwrap();
        for i in 0..DOF {
            j[(DOF + i, DOF + i)] = -j[(DOF + i, DOF + i)];
        }
        j
    }
}

#[test]
fn across_a_single_kink_the_variational_flow_matches_central_differences_and_a_wrong_jacobian_does_not() {
    // ω = 0.7: the teeth separate once a period. The interval holds exactly the first
    // crossing, in its middle.
    let model = model_at(0.7);
    let y_orbit = orbit(0.7).y0;
    let (t1, t2) = first_two_events(&model, &y_orbit);
    let half = 0.4 * (t2 - t1).min(t1);
    let t0 = t1 - half;
    let y0 = flow_state(&model, 0.0, &y_orbit, t0, &tight()).unwrap();
    let (e1, e2) = first_two_events(&model, &y0);
    assert!(
        e1 < 2.0 * half && e2 > 2.0 * half,
        "one crossing inside: {e1} {e2} {}",
        2.0 * half
    );
    let fd = central_differences(&model, t0, &y0, 2.0 * half, 1e-5);
    let var = flow(&model, t0, &y0, 2.0 * half, &FlowOptions::default()).unwrap();
    let err = relative_difference(&var.jacobian, &fd);
    assert!(
        err < 1e-6,
        "variational vs central differences across a kink: {err:.2e}"
    );
    // The saltation matrix is the identity: across the kink Φ is continuous, and only the
    // slope changed. A Jacobian without the contact terms, or with a sign flipped, is far off.
    for (name, wrong) in [
        (
            "without contact",
            flow_with(&model, &WithoutContact, t0, &y0, 2.0 * half, &FlowOptions::default()),
        ),
        (
            "flipped damping",
            flow_with(&model, &FlippedDamping, t0, &y0, 2.0 * half, &FlowOptions::default()),
        ),
    ] {
        let e = relative_difference(&wrong.unwrap().jacobian, &fd);
        assert!(e > 1e-3, "{name}: {e:.2e} should be caught");
    }
}

/// The multipliers of `m` across the neutral direction, matched to `reference` in order.
fn assert_multipliers_match(m: &[Complex<f64>], reference: &[Complex<f64>], tol: f64, what: &str) {
    assert_eq!(m.len(), reference.len());
    // Matched greedily, nearest first: the order by modulus may differ where moduli tie.
    let mut free: Vec<Complex<f64>> = reference.to_vec();
    for mu in m {
        let (i, d) = free
            .iter()
            .enumerate()
            .map(|(i, r)| (i, (r - mu).norm()))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        assert!(d < tol, "{what}: multiplier {mu} is {d:.2e} from the nearest reference");
        free.swap_remove(i);
    }
}

// The platform's ln in Liouville's check: an expectation computed apart from wormgear::trig.
#[allow(clippy::disallowed_methods)]
#[test]
fn multipliers_match_central_differences_of_the_period_map_and_liouville() {
    let p = seed();
    for omega in [0.7, 0.95] {
        let o = orbit(omega);
        let model = model_at(omega);
        let duration = f64::from(o.period) * std::f64::consts::TAU / omega;
        let fd = central_differences(&model, 0.0, &o.y0, duration, 1e-5);
        let err = relative_difference(&o.monodromy, &fd);
        assert!(err < 1e-6, "omega {omega}: monodromy vs differences {err:.2e}");
        let n = model.neutral_rotation();
        assert_multipliers_match(&o.multipliers, &multipliers(&fd, &n), 1e-5, &format!("omega {omega}"));
        // Liouville: det M = exp(∫ trace J dτ), with the trace from differences of the
        // right-hand side (the same at every point: the dampers act everywhere).
        let trace: f64 = (0..STATE_DIM).map(|i| rhs_difference(&model, 0.3, &o.y0, i)[i]).sum();
        let log_det: f64 = o.multipliers.iter().map(|m| m.norm().ln()).sum();
        let rel = (log_det - duration * trace).abs() / (duration * trace).abs();
        assert!(
            rel < 1e-7,
            "omega {omega}: Liouville {log_det} vs {} ({rel:.1e})",
            duration * trace
        );
        assert!(p.validate().is_ok());
    }
}

#[test]
fn in_a_regime_that_never_separates_the_multipliers_match_a_fixed_step_monodromy() {
    // ω = 0.3: the teeth stay in contact and no support crosses its clearance, so the
    // motion is linear with time-periodic coefficients, and the difference of two
    // trajectories is the monodromy applied to their initial difference, for any size.
    let omega = 0.3;
    let o = orbit(omega);
    assert_eq!(o.period, 1);
    let model = model_at(omega);
    let duration = std::f64::consts::TAU / omega;
    let pr = profile(&model, &o.y0, duration, 1, &FlowOptions::default()).unwrap();
    assert_eq!(pr.crossings, 0, "the regime must not cross any surface");
    assert!(pr.g_min[0].value > 0.01, "xn stays above b by {}", pr.g_min[0].value);
    let steps = 40_000;
    let base = rk4_fixed(&model, 0.0, &o.y0, duration, steps);
    let mut m = Matrix::zeros();
    let eps = 1e-4;
    for c in 0..STATE_DIM {
        let mut y = o.y0;
        y[c] += eps;
        m.set_column(c, &((rk4_fixed(&model, 0.0, &y, duration, steps) - base) / eps));
    }
    let n = model.neutral_rotation();
    assert_multipliers_match(&o.multipliers, &multipliers(&m, &n), 1e-6, "linear regime");
    let q = complement_basis(&n);
    assert!(((q.transpose() * q) - nalgebra::SMatrix::<f64, 15, 15>::identity()).amax() < 1e-14);
}

fn seed_diagram(range: (f64, f64)) -> Diagram {
    let spec = Spec {
        parameter: Parameter::Omega,
        range,
        start: None,
        flow: FlowOptions::default(),
        options: Default::default(),
        settle: SweepOptions::default().point,
    };
    run(&seed(), &spec, &mut |_, _, _| true).unwrap()
}

fn two_way(grid: &[f64], point: PointOptions) -> Vec<SweepPoint> {
    let opts = SweepOptions { point, chunks: 1 };
    sweep(
        &seed(),
        grid,
        &[SweepBranch::Up, SweepBranch::Down],
        &opts,
        &|_| {},
        &std::sync::atomic::AtomicBool::new(false),
    )
    .unwrap()
}

fn grid(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let n = ((hi - lo) / step).round() as usize;
    (0..=n).map(|i| lo + step * i as f64).collect()
}

fn special(d: &Diagram, branch: usize, kind: Kind) -> Vec<f64> {
    d.branches[branch]
        .special
        .iter()
        .filter(|(_, s)| s.kind == kind)
        .map(|(_, s)| s.point.lambda)
        .collect()
}

#[test]
fn the_seed_branch_folds_bracket_the_hysteresis_and_its_period_doubling_lies_between_the_sweeps_classes() {
    let d = seed_diagram((0.3, 1.2));
    let folds = special(&d, 0, Kind::Fold);
    assert_eq!(folds.len(), 2, "the jump's two folds: {folds:?}");
    let (lo, hi) = (folds[0].min(folds[1]), folds[0].max(folds[1]));
    // Where a fine two-way sweep's branches differ (the hysteresis): inside the folds, and
    // close to them.
    let step = 0.001;
    let pts = two_way(&grid(0.55, 0.65, step), SweepOptions::default().point);
    let (up, down): (Vec<&SweepPoint>, Vec<&SweepPoint>) = pts.iter().partition(|p| p.branch == SweepBranch::Up);
    let differ: Vec<f64> = up
        .iter()
        .zip(&down)
        .filter(|(u, d)| (u.result.xn_max - d.result.xn_max).abs() > 0.05)
        .map(|(u, _)| u.omega())
        .collect();
    let (first, last) = (differ[0], *differ.last().unwrap());
    assert!(
        lo < first && last < hi,
        "folds {lo}, {hi} around the hysteresis [{first}, {last}]"
    );
    assert!(
        first - lo < 3.0 * step && hi - last < 3.0 * step,
        "folds {lo}, {hi} vs [{first}, {last}]"
    );
    // The period doubling: between the up sweep's last period-1 point and its first period-2.
    // Near it the multiplier is close to −1 and a transient alternates for long: the sweep
    // classifies after 3000 periods.
    // Three doublings on [0.3, 1.2]: a narrow period-2 window just inside the upper fold
    // (0.613 to 0.621, an inverse pair) and the one that starts the period-2 branch, near 0.866.
    let pd = special(&d, 0, Kind::PeriodDoubling);
    assert_eq!(pd.len(), 3, "{pd:?}");
    let window: Vec<f64> = pd.iter().copied().filter(|w| *w < hi).collect();
    assert!(
        window.len() == 2 && window.iter().all(|w| *w > lo),
        "{pd:?} within the folds {lo}, {hi}"
    );
    let pd: Vec<f64> = pd.into_iter().filter(|w| *w > 0.8).collect();
    assert_eq!(pd.len(), 1, "{pd:?}");
    let pts = two_way(&grid(0.85, 0.88, 0.002), PointOptions::fixed(3000, 32));
    let up: Vec<&SweepPoint> = pts.iter().filter(|p| p.branch == SweepBranch::Up).collect();
    let first_p2 = up.iter().find(|p| p.motion() == Motion::Periodic(2)).unwrap().omega();
    let last_p1 = up
        .iter()
        .rfind(|p| p.motion() == Motion::Periodic(1) && p.omega() < first_p2)
        .unwrap()
        .omega();
    assert!(
        last_p1 < pd[0] && pd[0] < first_p2,
        "PD {} between {last_p1} and {first_p2}",
        pd[0]
    );
    // The period-2 branch born there is stable at first.
    let child = d
        .branches
        .iter()
        .find(|b| b.parent == Some(0) && (b.points[0].lambda - pd[0]).abs() < 1e-3)
        .expect("a branch born at the doubling");
    assert_eq!(child.period, 2);
    assert!(child.points[1].stable());
}

#[test]
fn stable_orbits_of_the_branches_are_the_settled_sections_of_a_two_way_sweep() {
    let d = seed_diagram((0.3, 1.2));
    // Well-damped stable orbits.
    let mut chosen: Vec<(f64, u32, f64)> = Vec::new();
    for b in &d.branches {
        for p in &b.points {
            if p.stable() && p.multipliers[0].norm() < 0.97 {
                chosen.push((p.lambda, b.period, xn_of(p.lambda, &p.y())));
            }
        }
    }
    assert!(chosen.len() >= 10, "{} stable points", chosen.len());
    // The sweep's grid: the chosen points within a fine uniform grid, so that each sweep
    // follows its attractor as the brute-force diagram does (up the lower branch of the
    // jump, down the upper).
    let mut sweep_grid = grid(0.3, 1.2, 0.006);
    sweep_grid.extend(chosen.iter().map(|c| c.0));
    sweep_grid.sort_by(f64::total_cmp);
    sweep_grid.dedup();
    // From a neighbour's end state the transient is small, and 900 periods at multipliers
    // below 0.97 leave 1e-12 of it.
    let pts = two_way(&sweep_grid, PointOptions::fixed(900, 16));
    let range = d.branches[0]
        .points
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.profile.xn_min), b.max(p.profile.xn_max))
        });
    let scale = range.1 - range.0;
    let mut worst: f64 = 0.0;
    let compared = chosen.len();
    for (omega, period, xn) in chosen {
        let best = pts
            .iter()
            .filter(|p| p.omega() == omega && p.motion() == Motion::Periodic(period))
            .flat_map(|p| p.result.section.iter().map(|s| (s[0] - xn).abs()))
            .fold(f64::INFINITY, f64::min);
        assert!(
            best < 1e-6 * scale,
            "omega {omega} period {period}: {best:.2e} of a {scale} range"
        );
        worst = worst.max(best / scale);
    }
    eprintln!("{compared} stable orbits, the worst {worst:.1e} of the xn range from the sweep");
}

fn xn_of(omega: f64, y: &State) -> f64 {
    wormgear::analysis::features(&model_at(omega), 0.0, y)[0]
}

#[test]
fn the_jacobian_on_each_side_is_the_derivative_of_the_right_hand_side_there() {
    let model = model_at(0.7);
    let base = orbit(0.7).y0;
    // Points in contact on either flank, and inside the backlash.
    let b = model.groups().b;
    for (target, mesh) in [(b + 0.5, true), (0.0, false), (-b - 0.3, true)] {
        let mut y = base;
        let xn = wormgear::analysis::features(&model, 0.4, &y)[0];
        y[7] += (target - xn) / model.mesh_direction()[7];
        let sides = model.sides(0.4, &y);
        assert_eq!(sides.mesh, mesh);
        let j = model.jacobian(0.4, sides).unwrap();
        // The structured product J Φ is the full one.
        let phi = Matrix::from_fn(|r, c| ((r * 7 + c * 3) % 11) as f64 - 5.0 + 0.1 * c as f64);
        let mut prod = Matrix::zeros();
        model
            .jacobian_product(0.4, sides, phi.as_slice(), prod.as_mut_slice())
            .unwrap();
        let full = j * phi;
        assert!(
            (prod - full).amax() <= 1e-12 * full.amax(),
            "J Φ (mesh in contact: {mesh})"
        );
        for supports in [[true; 6], [true, false, true, false, false, true]] {
            let s = Sides { mesh, supports };
            model
                .jacobian_product(0.4, s, phi.as_slice(), prod.as_mut_slice())
                .unwrap();
            let full = model.jacobian(0.4, s).unwrap() * phi;
            assert!((prod - full).amax() <= 1e-12 * full.amax(), "J Φ ({s:?})");
        }
        for c in 0..STATE_DIM {
            let d = rhs_difference(&model, 0.4, &y, c);
            let err = (j.column(c) - d).amax() / d.amax().max(1.0);
            assert!(err < 1e-6, "column {c} (mesh in contact: {mesh}): {err:.1e}");
        }
    }
}

#[test]
fn the_cascade_is_followed_to_period_8_each_branch_between_its_parents_doublings_and_the_sweep_agrees_between_them() {
    let spec = Spec {
        parameter: Parameter::Omega,
        range: (0.9, 1.7),
        start: None,
        flow: FlowOptions::default(),
        options: Default::default(),
        settle: SweepOptions::default().point,
    };
    let d = run(&seed(), &spec, &mut |_, _, _| true).unwrap();
    let mut born_at = vec![0.9];
    let mut parent_pd = Vec::new();
    for k in [2u32, 4, 8] {
        let b = d
            .branches
            .iter()
            .find(|b| b.period == k)
            .unwrap_or_else(|| panic!("no period-{k} branch"));
        // It runs from one doubling of its parent to the other, through the nonsmooth
        // points the corrector leaps over.
        let pd = special(&d, b.id, Kind::PeriodDoubling);
        assert_eq!(pd.len(), 2, "period {k}: {pd:?} ({})", b.ending.describe());
        if k > 2 {
            let (first, last) = (b.points[0].lambda, b.points.last().unwrap().lambda);
            assert_eq!(b.ending, wormgear_study::orbits::branch::Ending::Collapsed);
            let parents: &Vec<f64> = &parent_pd;
            assert!(
                parents.iter().any(|p| (p - first).abs() < 1e-9) && parents.iter().any(|p| (p - last).abs() < 1e-6),
                "period {k} from {first} to {last}, parent's doublings {parents:?}"
            );
        }
        let (lo, hi) = (pd[0].min(pd[1]), pd[0].max(pd[1]));
        born_at.push(lo);
        parent_pd = vec![lo, hi];
    }
    // The doublings nest and come closer (a converging cascade).
    let gaps: Vec<f64> = born_at.windows(2).skip(1).map(|w| w[1] - w[0]).collect();
    assert!(gaps.windows(2).all(|g| g[1] < g[0]), "doublings at {born_at:?}");
    // Brute force from rest, with long transients, between consecutive doublings: the
    // period the continuation says is stable there.
    let opts = PointOptions::fixed(3000, 64);
    for (w, k) in [
        (0.5 * (born_at[1] + born_at[2]), 4),
        (0.5 * (born_at[2] + born_at[3]), 8),
    ] {
        let b = d.branches.iter().find(|b| b.period == k).unwrap();
        let near = b
            .points
            .iter()
            .min_by(|p, q| (p.lambda - w).abs().total_cmp(&(q.lambda - w).abs()))
            .unwrap();
        assert!(near.stable(), "period {k} at {} unstable", near.lambda);
        let r = run_point(&seed(), w, None, &opts).unwrap();
        assert_eq!(r.motion, Motion::Periodic(k), "omega {w}");
    }
}

#[test]
fn a_period_doubling_found_along_an_si_parameter_is_where_the_omega_continuation_at_that_value_finds_it() {
    // At ω = 0.85 the seed preset is period 1 (its doubling in ω is at 0.865); less mesh
    // damping moves that doubling down to 0.85.
    let omega = 0.85;
    let spec = |parameter: Parameter, range: (f64, f64), start: Option<f64>| Spec {
        parameter,
        range,
        start,
        flow: FlowOptions::default(),
        options: Default::default(),
        settle: SweepOptions::default().point,
    };
    let along = spec(
        Parameter::si("mesh_damping_ratio", omega).unwrap(),
        (0.03, 0.12),
        Some(0.12),
    );
    let d = run(&seed(), &along, &mut |_, _, _| true).unwrap();
    let pd = special(&d, 0, Kind::PeriodDoubling);
    assert_eq!(pd.len(), 1, "{pd:?}");
    let xi = pd[0];
    assert!(0.03 < xi && xi < 0.08, "{xi}");
    // The same orbits, continued in ω at that damping.
    let mut p = seed();
    p.set("mesh_damping_ratio", xi).unwrap();
    let d = run(&p, &spec(Parameter::Omega, (0.8, 0.9), None), &mut |_, _, _| true).unwrap();
    let pd_omega = special(&d, 0, Kind::PeriodDoubling);
    assert_eq!(pd_omega.len(), 1, "{pd_omega:?}");
    assert!((pd_omega[0] - omega).abs() < 1e-5, "{} vs {omega}", pd_omega[0]);
}
