//! Event location when surfaces cross together or the switching functions misbehave:
//! simultaneous crossings switch in one event, nothing livelocks, chattering is resolved.

// Independent expectations (exact solutions, the geometry by hand) use the platform's libm,
// not the one implementation the model computes with (clippy.toml).
#![allow(clippy::disallowed_methods)]

mod common;
use wormgear::model::{EVENT_COUNT, Surface, dead_zone};
use wormgear::ode::{Direction, OdeSystem, Solver, SolverOptions, Vector, illinois};
use wormgear::{Params, SimOptions, Simulation};

/// Three identical, uncoupled clearance oscillators x_i'' = -f(x_i; B): from identical starts
/// every crossing happens on all three surfaces at the same instant.
struct Triple {
    b: f64,
}

impl OdeSystem<6> for Triple {
    fn rhs(&self, _t: f64, y: &Vector<6>, dy: &mut Vector<6>) {
        for i in 0..3 {
            dy[i] = y[3 + i];
            dy[3 + i] = -dead_zone(y[i], self.b);
        }
    }
    fn event_count(&self) -> usize {
        6
    }
    fn event_functions(&self, _t: f64, y: &Vector<6>, g: &mut [f64]) {
        for i in 0..3 {
            g[2 * i] = y[i] - self.b;
            g[2 * i + 1] = y[i] + self.b;
        }
    }
}

#[test]
fn surfaces_that_cross_at_the_same_instant_switch_together() {
    let (b, a) = (0.5, 1.0);
    let sys = Triple { b };
    // The analytic crossing times of one oscillator (see tests/solver.rs).
    let pi = std::f64::consts::PI;
    let t1 = pi / 2.0;
    let times = [t1, t1 + 2.0 * b / a, t1 + 2.0 * b / a + pi, t1 + 4.0 * b / a + pi];
    for offset in [0.0, 1e-15, 1e-14] {
        // Identical starts, then starts a rounding error apart (within the resolvable time).
        let y0 = Vector::<6>::from_column_slice(&[b + a, b + a + offset, b + a - offset, 0.0, 0.0, 0.0]);
        let mut s = Solver::new(&sys, 0.0, y0, SolverOptions::uniform(1e-12, 1e-14)).unwrap();
        let mut sets = Vec::new();
        let mut steps = 0;
        while s.t() < times[3] + 0.5 {
            let out = s.step(&sys, times[3] + 0.5).unwrap();
            steps += 1;
            assert!(steps < 10_000, "offset {offset}: no progress at t = {}", s.t());
            if let Some(set) = out.events {
                sets.push(set);
            }
        }
        assert_eq!(
            sets.len(),
            4,
            "offset {offset}: one event per crossing instant: {sets:?}"
        );
        for (set, t) in sets.iter().zip(times) {
            assert_eq!(set.len(), 3, "offset {offset}: all three switch together at {t}");
            assert!((set.t - t).abs() < 1e-9, "offset {offset}: at {} vs {t}", set.t);
        }
        let dirs: Vec<Direction> = sets.iter().map(|s| s.hits().next().unwrap().direction).collect();
        assert_eq!(
            dirs,
            [
                Direction::Falling,
                Direction::Falling,
                Direction::Rising,
                Direction::Rising
            ]
        );
    }
}

/// y' = -y with a switching function that flips sign every 1e-15 of t, far below the
/// location tolerance: no crossing can be resolved.
struct Noise;

impl OdeSystem<1> for Noise {
    fn rhs(&self, _t: f64, y: &Vector<1>, dy: &mut Vector<1>) {
        dy[0] = -y[0];
    }
    fn event_count(&self) -> usize {
        1
    }
    fn event_functions(&self, t: f64, _y: &Vector<1>, g: &mut [f64]) {
        g[0] = if ((t * 1e15).floor() as i64).rem_euclid(2) == 0 {
            1.0
        } else {
            -1.0
        };
    }
}

#[test]
fn an_unresolvable_switching_function_neither_stalls_nor_spoils_the_solution() {
    let mut s = Solver::new(&Noise, 0.0, Vector::<1>::new(1.0), SolverOptions::uniform(1e-8, 1e-10)).unwrap();
    let mut steps = 0u64;
    while s.t() < 1.0 {
        s.step(&Noise, 1.0).unwrap();
        steps += 1;
        assert!(steps < 5_000, "no progress: t = {}", s.t());
    }
    // The surface does not touch the dynamics: the solution is still e^-t to the tolerance.
    assert!((s.y()[0] - (-1.0f64).exp()).abs() < 1e-7, "{}", s.y()[0]);
}

#[test]
fn illinois_finds_roots_on_the_post_crossing_side() {
    let f = |x: f64| x * x * x - 2.0;
    let root = 2f64.powf(1.0 / 3.0);
    let r = illinois(f, 1.0, f(1.0), 2.0, f(2.0), 1e-13);
    assert!((r - root).abs() < 1e-12, "{r}");
    assert!(f(r) >= 0.0, "on the b side (f(b) > 0): f({r}) = {}", f(r));
    // Bracket given the other way round: the result is on the side of the second end.
    let r = illinois(f, 2.0, f(2.0), 1.0, f(1.0), 1e-13);
    assert!((r - root).abs() < 1e-12 && f(r) <= 0.0, "{r}");
    // A linear function is solved at once, exactly up to rounding.
    let g = |x: f64| 3.0 * x - 1.0;
    let r = illinois(g, 0.0, g(0.0), 1.0, g(1.0), 1e-15);
    assert!((r - 1.0 / 3.0).abs() < 1e-15);
}

#[test]
fn surface_indices_round_trip_and_labels_are_unique() {
    let mut labels = Vec::new();
    for i in 0..EVENT_COUNT {
        let s = Surface::from_index(i);
        assert_eq!(s.index(), i);
        labels.push(s.label());
    }
    labels.sort();
    labels.dedup();
    assert_eq!(labels.len(), EVENT_COUNT, "{labels:?}");
    assert_eq!(Surface::from_index(0), Surface::MeshDrive);
    assert_eq!(Surface::from_index(3), Surface::Support { coord: 0, upper: false });
}

/// The livelock: all six supports at 3e8 N/m, 50 N.m balanced, inertias with motor
/// and load. x1, y1 and z1 reach their clearances together; before the fix the events
/// "z1+bj falling / y1-bj rising" repeated until a budget of 5e7 steps ran out.
fn coincident_supports() -> Params {
    let mut p = Params {
        worm_support_stiffness_x: 3e8,
        worm_support_stiffness_y: 3e8,
        worm_support_stiffness_z: 3e8,
        wheel_support_stiffness_x: 3e8,
        wheel_support_stiffness_y: 3e8,
        wheel_support_stiffness_z: 3e8,
        input_torque: 50.0,
        load_torque: 616.6667,
        worm_inertia: 0.0029,
        wheel_inertia: 0.16,
        ..Params::default()
    };
    p.set_omega(0.7).unwrap();
    p
}

#[test]
fn the_coincident_support_case_finishes_with_a_bounded_event_count() {
    let p = coincident_supports();
    let mut sim = Simulation::new(&p, &SimOptions::default()).unwrap();
    let periods = 1500.0;
    sim.advance_to(periods * sim.forcing_period()).unwrap();
    let stats = sim.stats();
    let events = sim.events().len() as f64;
    assert!(
        events / periods < 60.0,
        "{events} crossings over {periods} periods ({stats:?})"
    );
    assert!(
        (stats.accepted as f64) / periods < 2000.0,
        "{} steps over {periods} periods",
        stats.accepted
    );
    // Coincident crossings did happen (several surfaces at one instant): the case is exercised.
    let mut same_instant = 0;
    for w in sim.events().windows(2) {
        if w[0].tau == w[1].tau {
            same_instant += 1;
        }
    }
    assert!(same_instant > 0, "no simultaneous crossings seen");
}

#[test]
fn the_undamped_unloaded_variant_conserves_energy_through_the_coincident_configuration() {
    use wormgear::WormGearModel;
    use wormgear::ode::Method;
    // Find a point where several support surfaces switch at one instant in the case.
    let p = coincident_supports();
    let model = WormGearModel::new(&p).unwrap();
    let mut s = Solver::new(
        &model,
        0.0,
        model.equilibrium_state(),
        SolverOptions::uniform(1e-8, 1e-10),
    )
    .unwrap();
    let (tau0, y0) = loop {
        let out = s.step(&model, 1e6).unwrap();
        if let Some(set) = out.events
            && set.len() >= 2
            && set.hits().all(|h| h.index >= 2)
        {
            break (s.t(), *s.y());
        }
        assert!(s.t() < 2e4, "no simultaneous support crossings found");
    };
    // The same gear without damping, fluctuation, transmission error or loads, from there.
    let conservative = common::conservative(p);
    for method in [Method::Dopri5, Method::Dop853] {
        let opts = SimOptions {
            rtol: 1e-10,
            atol: 1e-12,
            method: Some(method),
            ..SimOptions::default()
        };
        let mut sim = Simulation::with_state(&conservative, &opts, tau0, y0).unwrap();
        let h0 = sim.model().energy(tau0, &y0);
        let mut worst = 0.0f64;
        for k in 1..=50 {
            sim.advance_to(tau0 + 20.0 * f64::from(k)).unwrap();
            let h = sim.model().energy(sim.tau(), sim.state());
            worst = worst.max(((h - h0) / h0).abs());
        }
        assert!(sim.events().len() > 50, "{method:?}: crossings {}", sim.events().len());
        assert!(worst < 1e-7, "{method:?}: relative energy drift {worst:e}");
    }
}

#[test]
fn the_look_ahead_does_not_stall_at_a_near_tangency() {
    // The seed preset at ω = 0.95 and rtol 1e-9: near τ = 124 the mesh approaches its surface
    // tangentially; a look-ahead that cut every step short of the predicted crossing shrank
    // the steps geometrically until the step size underflowed.
    use wormgear::ode::Method;
    let mut p = Params {
        input_torque: 50.0,
        load_torque: 50.0 * 37.0 / 3.0,
        worm_inertia: 2.9e-3,
        wheel_inertia: 0.16,
        ..Params::default()
    };
    p.set_omega(0.95).unwrap();
    for method in [Method::Dop853, Method::Dopri5] {
        let opts = SimOptions {
            rtol: 1e-9,
            atol: 1e-11,
            method: Some(method),
            ..SimOptions::default()
        };
        let mut sim = Simulation::new(&p, &opts).unwrap();
        sim.advance_to(300.0).unwrap_or_else(|e| panic!("{method:?}: {e}"));
        let steps = sim.stats().accepted as f64 / (300.0 / sim.forcing_period());
        assert!(steps < 200.0, "{method:?}: {steps} steps per period");
    }
}

/// A clearance oscillator x'' = -f(x; B) - 0.02 x' driven at ω = 1.3, whose switching functions
/// count their evaluations; `bounded` gives the locator bounds on their travel.
struct Counted {
    bounded: bool,
    evaluations: std::cell::Cell<u64>,
}

impl OdeSystem<2> for Counted {
    fn rhs(&self, t: f64, y: &Vector<2>, dy: &mut Vector<2>) {
        dy[0] = y[1];
        dy[1] = -dead_zone(y[0], 0.5) - 0.02 * y[1] + 0.4 * (1.3 * t).cos();
    }
    fn event_count(&self) -> usize {
        2
    }
    fn event_functions(&self, _t: f64, y: &Vector<2>, g: &mut [f64]) {
        self.evaluations.set(self.evaluations.get() + 1);
        g[0] = y[0] - 0.5;
        g[1] = y[0] + 0.5;
    }
    fn event_travel(&self, dense: &wormgear::ode::DenseStep<2>, travel: &mut [f64]) -> bool {
        travel.fill(dense.travels()[0]);
        self.bounded
    }
}

#[test]
fn screening_skips_the_samples_of_steps_that_cannot_reach_a_surface_and_changes_no_bit() {
    // The same run with and without the travel bounds: every located event, every step end
    // and the end state are the same bits, and the bounded run evaluates the switching
    // functions far less often (only the step ends of steps far from a surface).
    let run = |bounded: bool| {
        let sys = Counted {
            bounded,
            evaluations: std::cell::Cell::new(0),
        };
        let mut s = Solver::new(
            &sys,
            0.0,
            Vector::<2>::new(1.2, 0.0),
            SolverOptions::uniform(1e-9, 1e-11),
        )
        .unwrap();
        let mut ends = Vec::new();
        let mut events = Vec::new();
        while s.t() < 300.0 {
            let out = s.step(&sys, 300.0).unwrap();
            ends.push(out.t_end.to_bits());
            if let Some(set) = out.events {
                events.push((set.t.to_bits(), set.switched));
            }
        }
        (
            ends,
            events,
            s.y()[0].to_bits(),
            s.y()[1].to_bits(),
            sys.evaluations.get(),
        )
    };
    let (ends_a, events_a, x_a, v_a, calls_a) = run(false);
    let (ends_b, events_b, x_b, v_b, calls_b) = run(true);
    assert!(events_a.len() > 50, "{} events", events_a.len());
    assert_eq!(events_a, events_b);
    assert_eq!(ends_a, ends_b);
    assert_eq!((x_a, v_a), (x_b, v_b));
    assert!(
        calls_b * 2 < calls_a,
        "{calls_b} evaluations with the bounds, {calls_a} without"
    );
}

/// The crossing times of the defaults at `omega` over `periods` forcing periods from the
/// static equilibrium, with the solver's counters.
fn crossings(
    omega: f64,
    periods: f64,
    rtol: f64,
    method: wormgear::ode::Method,
) -> (Vec<f64>, wormgear::ode::SolverStats) {
    let mut p = Params::default();
    p.set_omega(omega).unwrap();
    let opts = SimOptions {
        rtol,
        atol: rtol * 1e-2,
        method: Some(method),
        ..SimOptions::default()
    };
    let mut sim = Simulation::new(&p, &opts).unwrap();
    sim.advance_to(periods * sim.forcing_period()).unwrap();
    (sim.events().iter().map(|e| e.tau).collect(), sim.stats())
}

#[test]
fn a_step_retaken_to_a_crossing_passes_its_own_error_test() {
    // Defaults at ω = 1.454, DOP853 at rtol 1e-10: the trial across the separation near
    // τ = 37.9 had an order-8 estimate (err5²/err3) of 0.23, as the stages past the kink
    // shrank it, while the retake that ends on the kink had 18, and was never tested:
    // the impact that followed was 4.6e-8 late. Every crossing time now agrees with
    // Dormand–Prince at rtol 1e-13 to the tolerance's order.
    use wormgear::ode::Method;
    let (reference, _) = crossings(1.454, 15.0, 1e-13, Method::Dopri5);
    let (times, _) = crossings(1.454, 15.0, 1e-10, Method::Dop853);
    assert!(reference.len() > 20, "{} crossings", reference.len());
    assert_eq!(times.len(), reference.len());
    let worst = times
        .iter()
        .zip(&reference)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-9, "a crossing time is {worst:e} off");
}

#[test]
fn steps_land_on_predicted_crossings_instead_of_being_rejected_across_them() {
    // A trial across a kink is rejected however little of it lies past the kink (the slope's
    // jump enters every stage there); the solver ends the step before such a trial on the
    // crossing its last interpolant predicts. Defaults at ω = 1.2 (two crossings a period):
    // before, each crossing cost Dormand–Prince 5.6 rejected steps at rtol 1e-7 and DOP853
    // 8.7 at 1e-10; now the rejections left are mostly the controller's own (DOP853's
    // estimate rises steeply with the step in contact), and the crossing times are as
    // accurate as the tolerance asks (DOP853's within a few hundred times its rtol: its
    // order-8 estimate, err5²/err3, runs low in contact; before, 1.3e-8 to 1.6e-8 at
    // ω = 1.2, 1.454 and 1.638).
    use wormgear::ode::Method;
    let (reference, _) = crossings(1.2, 100.0, 1e-13, Method::Dopri5);
    for (method, rtol, bound, per_crossing) in [(Method::Dopri5, 1e-7, 1e-6, 0.5), (Method::Dop853, 1e-10, 3e-8, 2.0)] {
        let (times, stats) = crossings(1.2, 100.0, rtol, method);
        assert_eq!(times.len(), reference.len(), "{method:?}");
        assert!(times.len() > 150, "{method:?}: {} crossings", times.len());
        assert!(
            (stats.rejected as f64) < per_crossing * stats.events as f64,
            "{method:?}: {} rejected steps for {} crossings",
            stats.rejected,
            stats.events
        );
        let worst = times
            .iter()
            .zip(&reference)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(worst < bound, "{method:?}: a crossing time is {worst:e} off");
    }
}

#[test]
fn a_restored_snapshot_continues_a_landing_run_bit_for_bit() {
    // A landing is decided when a step ends and lives in the proposed step alone, so a solver
    // rebuilt from a snapshot (which holds no interpolant) every few steps takes the same
    // steps to the bit as one that runs on (DOP853's earlier look-ahead kept a flag outside
    // the snapshot).
    use wormgear::ode::Method;
    let sys = Counted {
        bounded: true,
        evaluations: std::cell::Cell::new(0),
    };
    for method in [Method::Dopri5, Method::Dop853] {
        let opts = SolverOptions::uniform(1e-9, 1e-11).with_method(method);
        let run = |restore_every: Option<usize>| {
            let mut s = Solver::new(&sys, 0.0, Vector::<2>::new(1.2, 0.0), opts.clone()).unwrap();
            let mut ends = Vec::new();
            let mut events = 0;
            while s.t() < 200.0 {
                let out = s.step(&sys, 200.0).unwrap();
                ends.push((out.t_end.to_bits(), out.events.map(|e| e.switched)));
                events += u64::from(out.events.is_some());
                if let Some(k) = restore_every
                    && ends.len() % k == 0
                {
                    let snap = s.snapshot();
                    let mut fresh = Solver::new(&sys, snap.t, snap.y, opts.clone()).unwrap();
                    fresh.restore(&sys, &snap).unwrap();
                    s = fresh;
                }
            }
            (ends, s.y().map(f64::to_bits), events)
        };
        let (ends, y, events) = run(None);
        assert!(events > 50, "{method:?}: {events} events");
        assert!(ends == run(Some(7)).0 && y == run(Some(7)).1, "{method:?}");
    }
}
