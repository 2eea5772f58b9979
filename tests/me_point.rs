//! The Model Exchange view of the model (src/exchange.rs) against the model and against
//! Co-Simulation: its derivatives are the model's field in SI time, and an independent
//! integrator (classical RK4 with its own event handling, written here) driving it through
//! the latched contact modes reproduces the Co-Simulation stepper's trajectory and its
//! contact events.

use wormgear::me_point::{Exchange, INDICATORS, STATES};
use wormgear::model::{DOF, Surface};
use wormgear::ode::OdeSystem;
use wormgear::params::Excitation;
use wormgear::si_simulation::Stepper;
use wormgear::{Params, SimOptions, State};

#[test]
fn the_derivatives_are_the_models_field_in_si_time_on_the_branches_of_the_state() {
    let p = Params::default();
    let me = Exchange::new(&p, 0.25).expect("valid");
    let omega_n = me.model().groups().omega_n;
    let mut y = me.model().equilibrium_state();
    y[0] += 0.3;
    y[DOF + 3] -= 0.7;
    let t = 0.25 + 1.7 / omega_n;
    let x = me.states_of(&y);
    let mut me = me;
    // Latched on the branches of this state's regions (one support left its equilibrium's).
    me.update_modes(t, &x);
    let mut dx = [0.0; STATES];
    me.derivatives(t, &x, &mut dx);
    let mut dy = State::zeros();
    me.model().rhs(me.tau(t), &me.scaled(&x), &mut dy);
    let want = me.states_of(&(dy * omega_n));
    for i in 0..STATES {
        assert_eq!(dx[i].to_bits(), want[i].to_bits(), "state {i}");
    }
    // The nominals are the scales: the dimensionless state is x / nominal.
    let n = me.nominals();
    let back = me.scaled(&x);
    for i in 0..STATES {
        assert!(
            (x[i] / n[i]).abs() - back[i].abs() < 1e-15 * back[i].abs().max(1.0),
            "state {i}"
        );
    }
}

#[test]
fn indicators_are_the_switching_functions_and_never_zero() {
    use wormgear::Contact;
    let p = Params::default();
    let mut me = Exchange::new(&p, 0.0).expect("valid");
    let latched = me.modes().0[3];
    let bj = me.model().groups().bj;
    // The z1 support exactly on its lower kink (q = -bj, found to the bit through the SI
    // scaling), moving inwards.
    let mut y = me.model().equilibrium_state();
    y[DOF + 2] = 1.0;
    let mut x = me.states_of(&y);
    x[2] = me.states_of(&State::from_fn(|i, _| if i == 2 { -bj } else { 0.0 }))[2];
    for _ in 0..8 {
        let q = me.scaled(&x)[2];
        if q == -bj {
            break;
        }
        x[2] = if q < -bj { x[2].next_up() } else { x[2].next_down() };
    }
    let y_exact = me.scaled(&x);
    assert_eq!(y_exact[2], -bj, "the state sits on the kink");
    assert_eq!(me.update_modes(0.0, &x), latched != Contact::Separated);
    assert_eq!(me.modes().0[3], Contact::Separated, "on the kink, moving in: separated");
    let mut z = [0.0; INDICATORS];
    me.event_indicators(0.0, &x, &mut z);
    let mut g = [0.0; INDICATORS];
    me.model().event_functions(0.0, &y_exact, &mut g);
    assert_eq!(g[7], 0.0);
    assert_eq!(z[7], f64::MIN_POSITIVE, "the separated branch's sign (q + bj > 0)");
    for k in (0..INDICATORS).filter(|k| *k != 7) {
        assert_eq!(z[k], g[k], "indicator {k}");
        assert_ne!(z[k], 0.0);
    }
}

/// Classical RK4 over the Model Exchange interface, with event handling as an importer does
/// it: a sign change of an indicator over a step is bisected to `t_tol`, the step is cut
/// there, and the modes are updated. Returns the end state and the events (time, indicator).
fn rk4_with_events(me: &mut Exchange, t0: f64, t1: f64, h: f64, t_tol: f64) -> ([f64; STATES], Vec<(f64, usize)>) {
    let step = |me: &Exchange, t: f64, x: &[f64; STATES], h: f64| -> [f64; STATES] {
        let mut k = [[0.0; STATES]; 4];
        me.derivatives(t, x, &mut k[0]);
        let add = |a: &[f64; STATES], b: &[f64; STATES], c: f64| -> [f64; STATES] {
            std::array::from_fn(|i| a[i] + c * b[i])
        };
        me.derivatives(t + h / 2.0, &add(x, &k[0], h / 2.0), &mut k[1]);
        me.derivatives(t + h / 2.0, &add(x, &k[1], h / 2.0), &mut k[2]);
        me.derivatives(t + h, &add(x, &k[2], h), &mut k[3]);
        std::array::from_fn(|i| x[i] + h / 6.0 * (k[0][i] + 2.0 * k[1][i] + 2.0 * k[2][i] + k[3][i]))
    };
    let signs = |me: &Exchange, t: f64, x: &[f64; STATES]| -> [bool; INDICATORS] {
        let mut z = [0.0; INDICATORS];
        me.event_indicators(t, x, &mut z);
        z.map(|v| v > 0.0)
    };
    let mut x = me.initial_states();
    let (mut t, mut events) = (t0, Vec::new());
    while t < t1 {
        let hh = h.min(t1 - t);
        let before = signs(me, t, &x);
        let next = step(me, t, &x, hh);
        let after = signs(me, t + hh, &next);
        if before == after {
            (t, x) = (t + hh, next);
            continue;
        }
        // The first crossing: bisect the step fraction.
        let (mut lo, mut hi) = (0.0, hh);
        while hi - lo > t_tol {
            let mid = 0.5 * (lo + hi);
            if signs(me, t + mid, &step(me, t, &x, mid)) == before {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let xe = step(me, t, &x, hi);
        let crossed = signs(me, t + hi, &xe);
        for k in 0..INDICATORS {
            if crossed[k] != before[k] {
                events.push((t + hi, k));
            }
        }
        (t, x) = (t + hi, xe);
        assert!(me.update_modes(t, &x), "an indicator crossed, so a branch changes");
    }
    (x, events)
}

fn compare_with_co_simulation(p: &Params, whole_state: bool) {
    let t_end = 4e-3;
    let mut me = Exchange::new(p, 0.0).expect("valid");
    let omega_n = me.model().groups().omega_n;
    let (x, events) = rk4_with_events(&mut me, 0.0, t_end, 0.004 / omega_n, 1e-14);
    let opts = SimOptions {
        rtol: 1e-11,
        atol: 1e-13,
        ..SimOptions::default()
    };
    let mut cs = Stepper::new(p, &opts, 0.0).expect("valid");
    cs.step(t_end).expect("steps");
    let (cs_events, dropped) = cs.take_events();
    assert_eq!(dropped, 0);
    // The same contact events, at the same times.
    assert!(events.len() > 10, "the run must have contacts: {}", events.len());
    assert_eq!(events.len(), cs_events.len(), "ME {events:?}\nCS {cs_events:?}");
    for ((t, k), e) in events.iter().zip(&cs_events) {
        assert_eq!(Surface::from_index(*k), e.surface);
        let t_cs = e.tau / omega_n;
        assert!((t - t_cs).abs() < 1e-10, "event {k} at {t} s (ME) and {t_cs} s (CS)");
    }
    // The same state at the end, in units of b_c (the rotations in shaft-angle mode differ by
    // the rigid-body rotation CS carries apart: compare the mesh deflection there).
    let y_me = me.scaled(&x);
    let y_cs = cs.state();
    let n = if whole_state { STATES } else { 6 };
    for i in (0..n).chain(DOF..DOF + n.min(6)) {
        assert!(
            (y_me[i] - y_cs[i]).abs() < 1e-6,
            "state {i}: ME {} CS {}",
            y_me[i],
            y_cs[i]
        );
    }
    let tau = me.tau(t_end);
    let (xn_me, _, _) = me.model().zones(tau, &y_me);
    let (xn_cs, _, _) = cs.simulation().model().zones(cs.simulation().tau(), y_cs);
    assert!(
        (xn_me[0] - xn_cs[0]).abs() < 1e-6,
        "xn: ME {} CS {}",
        xn_me[0],
        xn_cs[0]
    );
}

#[test]
fn an_independent_integrator_through_the_latched_modes_follows_co_simulation_with_a_prescribed_frequency() {
    compare_with_co_simulation(&Params::default(), true);
}

#[test]
fn and_in_shaft_angle_mode_where_the_phase_is_a_state() {
    let p = Params {
        excitation: Excitation::ShaftAngle,
        ..Params::default()
    };
    compare_with_co_simulation(&p, false);
}
