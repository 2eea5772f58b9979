//! Adaptive settling against long fixed runs, and the honesty of the classification.

use wormgear::Params;
use wormgear::analysis::{CHAOS_THRESHOLD, Motion};
use wormgear::settle::{PointOptions, Status};
use wormgear_study::bifurcation::{Branch, SweepPoint, omega_grid, sweep};
use wormgear_study::settings::SweepOptions;

/// The shipped seed preset (presets/seed.toml), read as any user's file would be.
fn seed_preset() -> Params {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../presets/seed.toml")).unwrap();
    let table: toml::Table = text.parse().unwrap();
    let mut p = Params::default();
    for (k, v) in &table {
        p.set(k, v.as_float().expect("numbers")).unwrap();
    }
    p
}

fn run(p: &Params, grid: &[f64], point: PointOptions) -> Vec<SweepPoint> {
    let opts = SweepOptions {
        point: PointOptions {
            sim: SweepOptions::default().point.sim,
            ..point
        },
        chunks: 1,
    };
    sweep(
        p,
        grid,
        &[Branch::Up, Branch::Down],
        &opts,
        &|_| {},
        &std::sync::atomic::AtomicBool::new(false),
    )
    .unwrap()
}

/// What a reference run and an adaptive run are compared on: the period, or chaos.
fn class(p: &SweepPoint) -> String {
    match p.motion() {
        Motion::Periodic(n) => format!("period-{n}"),
        m => m.label(),
    }
}

fn check_invariants(points: &[SweepPoint]) {
    for p in points {
        let r = &p.result;
        match &r.status {
            // An unsettled point never carries a period.
            Status::Unsettled => assert_eq!((r.period, r.motion), (0, Motion::Undetermined), "{}", r.omega),
            Status::Ok => assert_ne!(r.motion, Motion::Undetermined),
            Status::Failed(f) => panic!("omega {}: {}", r.omega, f.message),
        }
        // Chaos only where λ's lower bound is above the threshold.
        if r.motion == Motion::Chaotic {
            let l = r.lyapunov.expect("chaos comes with an exponent");
            assert!(l.mean - l.half_width > CHAOS_THRESHOLD, "{}: {l:?}", r.omega);
        }
        assert_eq!(r.section.len() as u32, r.record_periods);
    }
}

/// A 61-point grid over the seed's range, both directions: the adaptive run against 1500
/// transient and 400 recorded periods at every point.
#[test]
fn adaptive_settling_agrees_with_long_fixed_runs_on_the_period() {
    let grid = omega_grid(0.1, 2.5, 61).unwrap();
    for (name, p) in [("defaults", Params::default()), ("seed preset", seed_preset())] {
        let adaptive = run(&p, &grid, PointOptions::default());
        let reference = run(&p, &grid, PointOptions::fixed(1500, 400));
        check_invariants(&adaptive);
        let agree = adaptive
            .iter()
            .zip(&reference)
            .filter(|(a, r)| class(a) == class(r))
            .count();
        let share = agree as f64 / adaptive.len() as f64;
        let differ: Vec<String> = adaptive
            .iter()
            .zip(&reference)
            .filter(|(a, r)| class(a) != class(r))
            .map(|(a, r)| format!("{:.4} {}: {} vs {}", a.omega(), a.branch.name(), class(a), class(r)))
            .collect();
        eprintln!("{name}: {agree}/{} agree; {differ:?}", adaptive.len());
        assert!(
            share >= 0.98,
            "{name}: {agree}/{} agree; differ: {differ:?}",
            adaptive.len()
        );
        // The adaptive run is much shorter on average.
        let periods: u32 = adaptive
            .iter()
            .map(|p| p.result.transient_periods + p.result.record_periods)
            .sum();
        assert!(
            f64::from(periods) < 0.5 * 1900.0 * adaptive.len() as f64,
            "{name}: {periods} periods"
        );
    }
}

#[test]
fn the_seed_preset_shows_the_seeds_sequence() {
    // Period 1 with impacts past the grazing, period doubling, chaos, period 1 again.
    let p = seed_preset();
    let grid = [0.45, 0.6, 0.95, 1.45, 2.0];
    let pts = run(&p, &grid, PointOptions::default());
    check_invariants(&pts);
    let up: Vec<&SweepPoint> = pts.iter().filter(|q| q.branch == Branch::Up).collect();
    let motions: Vec<Motion> = up.iter().map(|q| q.motion()).collect();
    assert_eq!(
        motions,
        [
            Motion::Periodic(1),
            Motion::Periodic(1),
            Motion::Periodic(2),
            Motion::Chaotic,
            Motion::Periodic(1)
        ],
        "{:?}",
        up.iter()
            .map(|q| (q.omega(), q.result.status.label()))
            .collect::<Vec<_>>()
    );
    // No impacts before the grazing (0.51), impacts after it.
    assert_eq!(up[0].result.impacts_per_period, 0.0);
    assert!(up[1].result.impacts_per_period > 0.5);
}

#[test]
fn a_point_has_an_overall_step_budget_and_an_absurd_omega_is_refused_at_once() {
    use wormgear::Error;
    use wormgear::settle::run_point;
    let p = Params::default();
    // ω = 1e-9: a forcing period of 1e9 natural periods cannot be resolved in 2e5 steps.
    match run_point(&p, 1e-9, None, &PointOptions::default()) {
        Err(Error::InvalidArgument(m)) => assert!(m.contains("max_steps_per_period"), "{m}"),
        other => panic!("{:?}", other.map(|r| r.status)),
    }
    // A healthy point with a point budget far below what it needs stops at that budget.
    let tight = PointOptions {
        max_steps_per_point: 2_000,
        ..PointOptions::default()
    };
    match run_point(&p, 1.2, None, &tight) {
        Err(Error::StepBudgetExhausted { budget, .. }) => assert_eq!(budget, 2_000),
        other => panic!("{:?}", other.map(|r| r.status)),
    }
}

#[test]
fn a_diverged_sweep_reports_divergence_not_an_invalid_argument() {
    use wormgear::Formulation;
    // The printed equations: they diverge.
    let p = Params {
        formulation: Formulation::SeedLiteral,
        ..Params::default()
    };
    let points = run(&p, &[1.0, 1.2], PointOptions::default());
    assert_eq!(points.len(), 4);
    for pt in &points {
        match &pt.result.status {
            Status::Failed(f) => assert!(f.kind.info().divergence, "{}", f.message),
            other => panic!("{other:?}"),
        }
    }
}
