//! Analysis tools: classification against known regimes, synthetic sequences, detection.

// Independent expectations (exact solutions, the geometry by hand) use the platform's libm,
// not the one implementation the model computes with (clippy.toml).
#![allow(clippy::disallowed_methods)]

#[path = "../../tests/common/mod.rs"]
mod common;
use common::Rng;
use wormgear::analysis::{Motion, classify, detect_period, lyapunov_exponent, poincare_section};
use wormgear::model::State;
use wormgear::ode::{OdeSystem, SolverOptions, Vector};
use wormgear::settle::{LyapunovEstimate, LyapunovMode, PointOptions, PointResult, Status, run_point};
use wormgear::{Params, SimOptions, Simulation};
use wormgear_study::bifurcation::{Branch, Kind, Start, SweepPoint, chaotic_intervals, detect};

/// x'' + 0.3 x' - x + x^3 = gamma cos(1.2 t).
struct Duffing {
    gamma: f64,
}

impl OdeSystem<2> for Duffing {
    fn rhs(&self, t: f64, y: &Vector<2>, dy: &mut Vector<2>) {
        dy[0] = y[1];
        dy[1] = -0.3 * y[1] + y[0] - y[0].powi(3) + self.gamma * (1.2 * t).cos();
    }
}

fn duffing_motion(gamma: f64) -> (Motion, f64) {
    let sys = Duffing { gamma };
    let period = std::f64::consts::TAU / 1.2;
    let opts = SolverOptions::uniform(1e-10, 1e-12);
    let (sec, _) = poincare_section(&sys, 0.0, Vector::<2>::new(1.0, 0.0), period, 500, 200, opts.clone()).unwrap();
    let pts: Vec<[f64; 2]> = sec.iter().map(|v| [v[0], v[1]]).collect();
    let n = detect_period(&pts, 16, 1e-4, None);
    let t_start = 501.0 * period;
    let lam = lyapunov_exponent(&sys, t_start, sec[0], period, 200, 1e-8, |_| {}, &opts).unwrap();
    (classify(n, Some(lam)), lam)
}

#[test]
fn duffing_regimes_are_classified() {
    let expected = [
        (0.20, Motion::Periodic(1)),
        (0.28, Motion::Periodic(2)),
        (0.29, Motion::Periodic(4)),
        (0.37, Motion::Periodic(5)),
        (0.50, Motion::Chaotic),
        (0.65, Motion::Periodic(2)),
    ];
    for (gamma, want) in expected {
        let (got, lam) = duffing_motion(gamma);
        assert_eq!(got, want, "gamma = {gamma} (lyapunov {lam})");
        if want == Motion::Chaotic {
            assert!(lam > 0.05, "chaotic exponent {lam}");
        } else {
            assert!(
                lam < 0.0,
                "gamma = {gamma}: periodic motion has a negative exponent, got {lam}"
            );
        }
    }
}

/// Full meshing at low speed with a large load: xn never leaves drive-side contact and every
/// support stays beyond its clearance, so the system is linear.
fn linear_in_contact() -> Params {
    let mut p = Params {
        input_torque: 3000.0,
        mesh_stiffness_fluctuation: 0.0,
        transmission_error_amplitude: 5e-6,
        ..Params::default()
    };
    p.load_torque = p.balanced_load_torque().unwrap();
    p
}

#[test]
fn a_linear_in_contact_system_is_period_one_without_impacts_and_a_negative_exponent() {
    let p = linear_in_contact();
    // The twin runs only where it decides something: not on a settled period-1 point...
    let r = run_point(&p, 0.3, None, &PointOptions::default()).unwrap();
    assert_eq!((r.period, &r.status), (1, &Status::Ok));
    assert!(r.lyapunov.is_none());
    // ...unless asked for.
    let always = PointOptions {
        lyapunov: LyapunovMode::Always,
        ..PointOptions::default()
    };
    let r = run_point(&p, 0.3, None, &always).unwrap();
    assert_eq!(r.period, 1);
    assert_eq!(r.impacts_per_period, 0.0);
    let lam = r.lyapunov.unwrap();
    assert!(lam.mean + lam.half_width < 0.0, "exponent {lam:?}");
    assert_eq!(r.motion(), Motion::Periodic(1));
    assert!(r.xn_min > 1.0, "always in contact: {}", r.xn_min);
    // No switching surface is ever crossed after the transient.
    let mut q = p.clone();
    q.set_omega(0.3).unwrap();
    let mut sim = Simulation::new(&q, &SimOptions::default()).unwrap();
    sim.advance_to(300.0 * sim.forcing_period()).unwrap();
    sim.take_events();
    sim.advance_to(400.0 * sim.forcing_period()).unwrap();
    assert!(
        sim.events().is_empty(),
        "{:?}",
        &sim.events()[..sim.events().len().min(3)]
    );
}

#[test]
fn synthetic_periodic_sequences_with_noise_are_classified() {
    let mut rng = Rng::new(42);
    let cycle = [[1.0, 0.2], [0.4, -0.5], [-0.8, 0.9]];
    let noisy = |amp: f64, rng: &mut Rng| -> Vec<[f64; 2]> {
        (0..120)
            .map(|k| {
                let c = cycle[k % 3];
                [c[0] + amp * rng.uniform(-1.0, 1.0), c[1] + amp * rng.uniform(-1.0, 1.0)]
            })
            .collect()
    };
    // Noise well inside the tolerance (1e-3 of the attractor size 1.8): period 3.
    assert_eq!(detect_period(&noisy(1e-5, &mut rng), 16, 1e-3, None), 3);
    // Noise beyond it: no period.
    assert_eq!(detect_period(&noisy(1e-2, &mut rng), 16, 1e-3, None), 0);
    // A period-6 pattern is not reported as period 3.
    let six: Vec<[f64; 2]> = (0..120).map(|k| [f64::from(k % 6), 0.0]).collect();
    assert_eq!(detect_period(&six, 16, 1e-3, None), 6);
    // Longer than the limit: none.
    assert_eq!(detect_period(&six, 5, 1e-3, None), 0);
    // Random points: none.
    let random: Vec<[f64; 2]> = (0..120)
        .map(|_| [rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)])
        .collect();
    assert_eq!(detect_period(&random, 16, 1e-3, None), 0);
    // A fixed point with a decaying transient: period 1 relative to the orbit's size.
    let settling: Vec<[f64; 2]> = (0..100).map(|k| [1.0 + 1e-6 * 0.9f64.powi(k), 0.5]).collect();
    assert_eq!(detect_period(&settling, 16, 1e-3, Some(&[0.5, 0.5])), 1);
    assert_eq!(classify(0, Some(0.2)), Motion::Chaotic);
    assert_eq!(classify(0, Some(0.0)), Motion::QuasiPeriodic);
}

fn synthetic(branch: Branch, omega: f64, period: u32, mean: f64, xn_min: f64) -> SweepPoint {
    let section = (0..12)
        .map(|k| [mean + 0.01 * (k % period.max(1) as usize) as f64, 0.0])
        .collect();
    SweepPoint {
        branch,
        start: Start::Continued,
        result: PointResult {
            omega,
            status: Status::Ok,
            motion: if period == 0 {
                Motion::Chaotic
            } else {
                Motion::Periodic(period)
            },
            section,
            period,
            lyapunov: Some(LyapunovEstimate {
                mean: if period == 0 { 0.1 } else { -0.01 },
                half_width: 0.001,
            }),
            impacts_per_period: 0.0,
            impacts_by_side: Some([0.0, 0.0]),
            xn_min,
            xn_max: mean + 1.0,
            transient_periods: 10,
            record_periods: 12,
            end_state: State::zeros(),
            end_tau: 0.0,
        },
    }
}

#[test]
fn jumps_between_synthetic_branches_and_period_doubling_are_detected() {
    // Up branch jumps down at ω = 1.50, down branch jumps up at ω = 1.30: hysteresis on (1.30, 1.50).
    let grid: Vec<f64> = (0..41).map(|i| 1.0 + 0.025 * f64::from(i)).collect();
    let mut pts = Vec::new();
    for &w in &grid {
        let upper = 2.0 + 0.1 * w;
        let lower = 1.0 + 0.1 * w;
        pts.push(synthetic(
            Branch::Up,
            w,
            1,
            if w < 1.4999 { upper } else { lower },
            1.5 - 0.25 * (w - 1.0),
        ));
    }
    for &w in &grid {
        let upper = 2.0 + 0.1 * w;
        let lower = 1.0 + 0.1 * w;
        pts.push(synthetic(
            Branch::Down,
            w,
            1,
            if w < 1.3249 { upper } else { lower },
            1.5 - 0.25 * (w - 1.0),
        ));
    }
    let found = detect(&pts, 1.0, 0.05);
    let jumps: Vec<f64> = found.iter().filter(|f| f.kind == Kind::Jump).map(|f| f.omega).collect();
    assert!(
        jumps.iter().any(|w| (w - 1.5).abs() < 0.03),
        "up-branch jump near 1.50: {jumps:?}"
    );
    assert!(
        jumps.iter().any(|w| (w - 1.325).abs() < 0.03),
        "down-branch jump near 1.325: {jumps:?}"
    );
    assert!(
        found
            .iter()
            .any(|f| f.kind == Kind::Jump && f.detail.contains("hysteresis")),
        "the branches differ on an interval: {found:?}"
    );
    // Grazing: xn_min = 1.5 - 0.25 (ω - 1) reaches b = 1 at ω = 3 - outside; shift b to 1.3: ω = 1.8.
    let graze: Vec<f64> = detect(&pts, 1.3, 0.05)
        .iter()
        .filter(|f| f.kind == Kind::Grazing)
        .map(|f| f.omega)
        .collect();
    assert!(
        graze.iter().all(|w| (w - 1.8).abs() < 1e-9) && !graze.is_empty(),
        "{graze:?}"
    );
    // A smooth branch has no jump.
    let smooth: Vec<SweepPoint> = grid
        .iter()
        .map(|&w| synthetic(Branch::Up, w, 1, 2.0 + 0.1 * w, 2.0))
        .collect();
    assert!(detect(&smooth, 1.0, 0.05).is_empty());
    // Period doubling 1 -> 2 -> 4, then chaos, then back to 1.
    let seq = [
        (1, 1.0),
        (1, 1.1),
        (2, 1.2),
        (2, 1.3),
        (4, 1.4),
        (0, 1.5),
        (0, 1.6),
        (1, 1.7),
    ];
    let pd: Vec<SweepPoint> = seq
        .iter()
        .map(|&(p, w)| synthetic(Branch::Up, w, p, 2.0, 2.0))
        .collect();
    let f = detect(&pd, 1.0, 0.05);
    let at = |k: Kind| f.iter().filter(|x| x.kind == k).map(|x| x.omega).collect::<Vec<_>>();
    assert_eq!(at(Kind::PeriodDoubling), vec![1.2, 1.4]);
    assert_eq!(at(Kind::ChaosOnset), vec![1.5]);
    assert_eq!(at(Kind::ChaosEnd), vec![1.7]);
    assert_eq!(chaotic_intervals(&pd, Branch::Up), vec![(1.5, 1.6)]);
}

/// 14 features of a point (u, v) of a plane curve, through a fixed linear map, with noise.
fn embedded(u: f64, v: f64, rng: &mut Rng, noise: f64) -> [f64; 14] {
    std::array::from_fn(|k| {
        let (a, b) = (((k + 1) as f64).sin(), ((2 * k + 3) as f64).cos());
        3.0 + a * u + b * v + 0.3 * (k as f64) * u * v + noise * rng.uniform(-1.0, 1.0)
    })
}

/// Issue 29, defect 7: "quasi-periodic" only where the section points fill a closed curve.
/// A torus's section (an irrational rotation on a closed, not circular, curve) fills one;
/// a periodic orbit on the same curve (period 23, beyond the largest period tested), a
/// period-16 orbit, a chaotic cloud, the accumulation of a period-doubling cascade (the
/// logistic map at Feigenbaum's point) and a short record do not.
#[test]
fn only_points_that_fill_a_closed_curve_count_as_quasi_periodic() {
    use wormgear::analysis::fills_closed_curve;
    let mut rng = Rng::new(29);
    let tau = std::f64::consts::TAU;
    let curve = |x: f64| (x.cos() + 0.2 * (2.0 * x).cos(), 0.6 * x.sin() + 0.1 * (3.0 * x).sin());
    let on_curve = |rho: f64, n: usize, rng: &mut Rng| -> Vec<[f64; 14]> {
        (0..n)
            .map(|k| {
                let (u, v) = curve(tau * rho * k as f64);
                embedded(u, v, rng, 1e-4)
            })
            .collect()
    };
    let golden = (5f64.sqrt() - 1.0) / 2.0;
    assert!(fills_closed_curve(&on_curve(golden, 400, &mut rng)), "a torus");
    assert!(
        fills_closed_curve(&on_curve(2f64.sqrt() - 1.0, 400, &mut rng)),
        "another rotation"
    );
    // 0.1234567 is within 1e-6 of 10/81: 400 periods see a period-81 orbit, not a curve yet.
    assert!(
        !fills_closed_curve(&on_curve(0.1234567, 400, &mut rng)),
        "near a resonance"
    );
    assert!(
        !fills_closed_curve(&on_curve(3.0 / 23.0, 400, &mut rng)),
        "period 23 on the curve"
    );
    assert!(!fills_closed_curve(&on_curve(golden, 40, &mut rng)), "too few points");
    let period16: Vec<[f64; 14]> = (0..400)
        .map(|k| {
            let (u, v) = curve(tau * f64::from((k * 5) % 16) / 16.0);
            embedded(u, v, &mut rng, 1e-3)
        })
        .collect();
    assert!(!fills_closed_curve(&period16), "period 16");
    let cloud: Vec<[f64; 14]> = (0..400)
        .map(|_| embedded(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), &mut rng, 0.0))
        .collect();
    assert!(!fills_closed_curve(&cloud), "a chaotic cloud");
    // x -> r x (1 - x) at the accumulation of its period doubling, (x_k, x_{k+1}) as the plane.
    let r = 3.569_945_672;
    let mut x = 0.3;
    for _ in 0..10_000 {
        x = r * x * (1.0 - x);
    }
    let feigenbaum: Vec<[f64; 14]> = (0..400)
        .map(|_| {
            let next = r * x * (1.0 - x);
            let p = embedded(x, next, &mut rng, 1e-6);
            x = next;
            p
        })
        .collect();
    assert!(!fills_closed_curve(&feigenbaum), "a cascade's accumulation");
}

/// x'' − 0.2 (1 − x²) x' + x = 0.3 cos(1.7 t): weakly forced off resonance, a torus.
struct ForcedVanDerPol;

impl OdeSystem<2> for ForcedVanDerPol {
    fn rhs(&self, t: f64, y: &Vector<2>, dy: &mut Vector<2>) {
        dy[0] = y[1];
        dy[1] = 0.2 * (1.0 - y[0] * y[0]) * y[1] - y[0] + 0.3 * (1.7 * t).cos();
    }
}

/// A real torus: the forced Van der Pol oscillator's stroboscopic section, integrated by the
/// project's own solver, fills a closed curve; the Duffing oscillator's chaotic one does not.
#[test]
fn a_forced_van_der_pol_torus_fills_a_closed_curve_and_duffing_chaos_does_not() {
    use wormgear::analysis::fills_closed_curve;
    let opts = SolverOptions::uniform(1e-10, 1e-12);
    let period = std::f64::consts::TAU / 1.7;
    let (sec, _) = poincare_section(
        &ForcedVanDerPol,
        0.0,
        Vector::<2>::new(1.0, 0.0),
        period,
        300,
        400,
        opts.clone(),
    )
    .unwrap();
    let torus: Vec<[f64; 2]> = sec.iter().map(|y| [y[0], y[1]]).collect();
    assert!(fills_closed_curve(&torus));
    let duffing = Duffing { gamma: 0.5 };
    let period = std::f64::consts::TAU / 1.2;
    let (sec, _) = poincare_section(&duffing, 0.0, Vector::<2>::new(1.0, 0.0), period, 100, 400, opts).unwrap();
    let chaos: Vec<[f64; 2]> = sec.iter().map(|y| [y[0], y[1]]).collect();
    assert!(!fills_closed_curve(&chaos));
}
