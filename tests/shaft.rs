//! The shaft-angle excitation mode and the shaft ports (issue 10, parts 1 and 2): the mesh
//! phase follows the worm's own angle, the rigid-body rotations are states, and the pair
//! conserves energy and balances power.

use approx::assert_relative_eq;
use std::f64::consts::TAU;
use wormgear::params::Excitation;
use wormgear::si_simulation::Stepper;
use wormgear::{Params, SimOptions};

fn shaft_params() -> Params {
    Params {
        excitation: Excitation::ShaftAngle,
        ..Params::default()
    }
}

/// No damping, no torques.
fn undamped_unloaded(mut p: Params) -> Params {
    p.mesh_damping_ratio = 0.0;
    p.support_damping_ratio = 0.0;
    p.worm_torsional_damping_ratio = 0.0;
    p.wheel_torsional_damping_ratio = 0.0;
    p.input_torque = 0.0;
    p.load_torque = 0.0;
    p
}

fn tight() -> SimOptions {
    SimOptions {
        rtol: 1e-11,
        atol: 1e-13,
        ..SimOptions::default()
    }
}

/// x mod 2π for x = z1 · speed · t with every factor an exact double, computed in 64.64
/// fixed point from π's published hexadecimal digits: independent of the model's
/// double-double arithmetic, and exact to about 1e-18 rad for phases below 2^40 rad.
fn exact_phase_mod_tau(z1: f64, speed: f64, t: f64) -> f64 {
    // 2π · 2^64 = 0x6_487E_D511_0B46_11A6 (2π = 6.487ED5110B4611A62633...₁₆).
    const TAU_FIXED: u128 = 0x6_487E_D511_0B46_11A6;
    fn parts(x: f64) -> (u128, i32) {
        // x = m · 2^e with an integer mantissa m.
        let bits = x.to_bits();
        let exp = ((bits >> 52) & 0x7ff) as i32;
        let frac = u128::from(bits & ((1 << 52) - 1));
        assert!(x > 0.0 && exp > 0, "positive normal numbers only");
        (frac | (1 << 52), exp - 1075)
    }
    let (mz, ez) = parts(z1);
    let (ms, es) = parts(speed);
    let (mt, et) = parts(t);
    // z1 has few significant bits: shift its mantissa down first, so the product fits.
    let (mz, ez) = (mz >> mz.trailing_zeros(), ez + mz.trailing_zeros() as i32);
    let product = mz * ms * mt; // < 2^(53 + 53 + bits of z1)
    let shift = ez + es + et + 64;
    let fixed = if shift >= 0 {
        product << shift
    } else {
        product >> -shift
    };
    (fixed % TAU_FIXED) as f64 / 2f64.powi(64)
}

#[test]
fn the_fixed_point_reference_is_right() {
    // 2π · 1 s at 1 rad/s is one turn: the rest is 0 (to the reference's resolution).
    assert!(exact_phase_mod_tau(1.0, TAU, 1.0) < 1e-15 || exact_phase_mod_tau(1.0, TAU, 1.0) > TAU - 1e-15);
    assert_relative_eq!(exact_phase_mod_tau(3.0, 1.5, 0.25), 1.125, max_relative = 1e-15);
    let (z1, n, t): (f64, f64, f64) = (3.0, 16329.93161855452, 12.5);
    let naive = (z1 * n * t).rem_euclid(TAU);
    assert!((exact_phase_mod_tau(z1, n, t) - naive).abs() < 1e-9);
}

#[test]
fn the_shaft_angle_does_not_drift_over_a_million_mesh_periods() {
    // A free, unloaded pair at constant speed (teeth centred in the backlash, no excitation):
    // the mesh phase must stay z1 · speed · t however long the run.
    let mut p = undamped_unloaded(shaft_params());
    p.mesh_stiffness_fluctuation = 0.0;
    p.transmission_error_amplitude = 0.0;
    let opts = SimOptions {
        max_step_fraction: 1e3,
        ..SimOptions::default()
    };
    let mut s = Stepper::new(&p, &opts, 0.0).unwrap();
    let start = s.outputs();
    assert_eq!(start.contact_state, 0, "the unloaded pair starts separated");
    let speed = p.initial_worm_speed;
    let mesh_period = TAU / (p.worm_threads * speed);
    // 10⁶ mesh periods in 20 000 communication steps of 50 periods each.
    let dt = 50.0 * mesh_period;
    let mut worst: f64 = 0.0;
    for k in 1..=20_000 {
        s.step(dt).unwrap();
        if k % 1000 == 0 {
            let o = s.outputs();
            let exact = exact_phase_mod_tau(p.worm_threads, speed, s.time());
            let mut err = (o.mesh_phase - exact).abs();
            err = err.min(TAU - err);
            worst = worst.max(err);
            assert_eq!(o.worm_shaft_speed, speed, "constant speed");
        }
    }
    let periods = s.time() / mesh_period;
    assert!(periods > 0.999e6, "{periods} mesh periods");
    assert!(
        worst < 1e-9,
        "phase error {worst:e} rad after {periods:.0} mesh periods"
    );
    // The f64 total angle agrees to its own resolution, and the wheel follows at z1/z2.
    let o = s.outputs();
    assert_relative_eq!(o.worm_shaft_angle, speed * s.time(), max_relative = 1e-14);
    assert_relative_eq!(
        o.wheel_shaft_angle / o.worm_shaft_angle,
        p.worm_threads / p.wheel_teeth,
        max_relative = 1e-12
    );
}

#[test]
fn both_modes_conserve_energy_undamped_and_unloaded() {
    // Shaft-angle mode is autonomous, so it conserves the stored energy even with the
    // stiffness fluctuation and the transmission error (their reaction torques act on the
    // worm). Both modes start with the teeth in motion and cross the kinks.
    for (excitation, ka, em) in [
        (Excitation::PrescribedFrequency, 0.0, 0.0),
        (Excitation::ShaftAngle, 0.0, 0.0),
        (Excitation::ShaftAngle, 0.2, 2e-5),
    ] {
        let mut p = undamped_unloaded(Params {
            excitation,
            ..Params::default()
        });
        p.mesh_stiffness_fluctuation = ka;
        p.transmission_error_amplitude = em;
        // A slow shaft keeps the rotational energy on the scale of the vibration's.
        p.initial_worm_speed = 0.05 * p.omega_n() / p.worm_threads;
        p.worm_speed = p.initial_worm_speed;
        let mut s = Stepper::new(&p, &tight(), 0.0).unwrap();
        // Kick the worm off its support and the teeth into contact.
        let mut y = *s.state();
        y[0] = 2.5;
        y[8 + 6] = 0.5;
        let tau = s.simulation().tau();
        let mut sim = s.simulation().clone();
        sim.set_state(tau, y).unwrap();
        s = stepper_with(s, sim);
        let model = s.simulation().model().clone();
        let h0 = model.energy(s.simulation().tau(), s.state());
        let mut drift: f64 = 0.0;
        let mut impacts = 0;
        for _ in 0..400 {
            s.step(2e-5).unwrap();
            let h = s.simulation().model().energy(s.simulation().tau(), s.state());
            drift = drift.max((h - h0).abs());
            impacts = s.outputs().impact_count;
        }
        assert!(impacts > 0, "{excitation:?}: the run must cross the kinks");
        assert!(
            drift <= 1e-8 * h0,
            "{excitation:?} ka {ka} em {em}: energy drift {drift:e} of {h0:e}"
        );
    }
}

/// A stepper continuing from another simulation's state (the state was set by hand).
fn stepper_with(s: Stepper, sim: wormgear::Simulation) -> Stepper {
    let mut snap = s.snapshot();
    snap.sim = sim.snapshot();
    let mut out = s.clone();
    out.restore(&snap).unwrap();
    out
}

/// ∫ f over [0, n·h] by Simpson's rule on n+1 equally spaced samples (n even).
fn simpson(samples: &[f64], h: f64) -> f64 {
    let n = samples.len() - 1;
    assert!(n.is_multiple_of(2));
    let inner: f64 = samples[1..n]
        .iter()
        .enumerate()
        .map(|(i, v)| if i % 2 == 0 { 4.0 * v } else { 2.0 * v })
        .sum();
    h / 3.0 * (samples[0] + inner + samples[n])
}

#[test]
fn shaft_power_balances_the_change_of_stored_energy() {
    // Unbalanced torques accelerate the pair; damping, excitation and impacts all on:
    // input - output - dissipated power integrates to the change of stored energy.
    let mut p = shaft_params();
    p.initial_worm_speed = 0.4 * p.omega_n() / p.worm_threads;
    p.input_torque *= 1.3;
    p.mesh_damping_ratio = 0.02;
    let mut s = Stepper::new(&p, &tight(), 0.0).unwrap();
    let h = 2e-7;
    let n = 4000;
    let (mut net, mut energy) = (Vec::new(), Vec::new());
    let mut dissipated = Vec::new();
    for k in 0..=n {
        if k > 0 {
            s.step(h).unwrap();
        }
        let o = s.outputs();
        net.push(o.input_power - o.output_power - o.dissipated_power);
        dissipated.push(o.dissipated_power);
        energy.push(o.stored_energy);
    }
    let work = simpson(&net, h);
    let change = energy[n] - energy[0];
    let through = simpson(&dissipated, h);
    assert!(
        change.abs() > 10.0 * through.abs(),
        "the window must see the acceleration"
    );
    assert!(
        (work - change).abs() <= 1e-6 * change.abs(),
        "work {work:e} J vs stored-energy change {change:e} J (dissipated {through:e} J)"
    );
    let o = s.outputs();
    assert!(
        o.worm_shaft_speed > p.initial_worm_speed,
        "the surplus torque accelerates the worm"
    );
    assert_relative_eq!(
        o.mesh_frequency,
        p.worm_threads * o.worm_shaft_speed,
        max_relative = 1e-15
    );
}

#[test]
fn the_mesh_keeps_the_shafts_at_the_ratio_on_average() {
    // Balanced torques, all excitation on, the default damping: the speeds fluctuate at the
    // mesh frequency, but over whole periods the wheel turns at z1/z2 of the worm.
    let mut p = shaft_params();
    p.initial_worm_speed = 0.8 * p.omega_n() / p.worm_threads;
    let mut s = Stepper::new(&p, &SimOptions::default(), 0.0).unwrap();
    let mesh_period = TAU / (p.worm_threads * p.initial_worm_speed);
    let per = 40;
    // A transient from the static start, then a window of whole mesh periods: in a
    // steady state the mesh deflection is about the same at both ends (the pair is
    // autonomous, so not exactly periodic in time: the excitation draws on the rotation).
    for _ in 0..(1000 * per) {
        s.step(mesh_period / f64::from(per)).unwrap();
    }
    let o0 = s.outputs();
    for _ in 0..(2000 * per) {
        s.step(mesh_period / f64::from(per)).unwrap();
    }
    let o = s.outputs();
    let worm = o.worm_shaft_angle - o0.worm_shaft_angle;
    let wheel = o.wheel_shaft_angle - o0.wheel_shaft_angle;
    let ratio = p.worm_threads / p.wheel_teeth;
    // The angles differ from the ratio only by the bounded mesh deflection.
    let lag = (wheel - ratio * worm).abs();
    assert!(lag < 1e-3, "the wheel lags {lag:e} rad behind the kinematic angle");
    assert_relative_eq!(wheel / worm, ratio, max_relative = 1e-6);
    // With balanced torques and nothing holding the speed, the power the mesh dampers
    // dissipate comes from the rotation: the pair slows, slightly.
    let slowed = 1.0 - o.worm_shaft_speed / p.initial_worm_speed;
    assert!((0.0..1e-2).contains(&slowed), "the worm slowed by {slowed:e}");
}

#[test]
fn communication_points_do_not_change_the_motion() {
    // The rigid rotation is moved out of the state at every communication point: a run with
    // twice as many points follows the same motion to the solver's tolerance.
    let mut p = shaft_params();
    p.initial_worm_speed = 1.1 * p.omega_n() / p.worm_threads;
    let run = |steps: usize| {
        let mut s = Stepper::new(&p, &tight(), 0.0).unwrap();
        for _ in 0..steps {
            s.step(2e-3 / steps as f64).unwrap();
        }
        s.outputs()
    };
    let (a, b) = (run(200), run(400));
    assert_relative_eq!(a.worm_shaft_angle, b.worm_shaft_angle, max_relative = 1e-10);
    assert_relative_eq!(a.wheel_shaft_speed, b.wheel_shaft_speed, max_relative = 1e-8);
    assert!((a.xn - b.xn).abs() < 1e-6, "xn {} vs {}", a.xn, b.xn);
}

#[test]
fn the_shaft_rotation_survives_a_snapshot() {
    let p = shaft_params();
    let mut s = Stepper::new(&p, &SimOptions::default(), 0.0).unwrap();
    for _ in 0..50 {
        s.step(1e-5).unwrap();
    }
    let mut w = wormgear::codec::Writer(Vec::new());
    s.write(&mut w);
    let mut r = wormgear::codec::Reader::new(&w.0);
    let mut back = Stepper::read(&mut r, &SimOptions::default(), false).unwrap();
    assert!(r.at_end());
    for _ in 0..50 {
        s.step(1e-5).unwrap();
        back.step(1e-5).unwrap();
    }
    assert_eq!(s.outputs(), back.outputs(), "the restored run repeats the same bits");
    assert!(s.rotation().is_some());
}

#[test]
fn a_snapshot_taken_at_another_shaft_speed_restores() {
    // The largest step follows the mesh frequency: after the shaft slowed twentyfold the
    // solver may take steps far above what the starting speed allowed, and its snapshot must
    // still restore (the check uses the snapshot's own frequency).
    let mut p = undamped_unloaded(shaft_params());
    p.mesh_stiffness_fluctuation = 0.0;
    p.transmission_error_amplitude = 0.0;
    let opts = SimOptions::default();
    let mut sim = wormgear::Simulation::new(&p, &opts).unwrap();
    let slow = sim.model().omega() / 20.0;
    sim.rebase_rotation(0.0, slow).unwrap();
    let h_start = opts.h_max(p.worm_threads * p.initial_worm_speed / p.omega_n());
    sim.advance_to(200.0 * h_start).unwrap();
    let snap = sim.snapshot();
    assert!(
        snap.solver.h > 10.0 * h_start,
        "the free pair steps at the slow speed's limit"
    );
    let mut fresh = wormgear::Simulation::new(&p, &opts).unwrap();
    fresh.restore(&snap).unwrap();
    assert_eq!(fresh.snapshot(), snap);
}
