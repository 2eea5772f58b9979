//! The worm-gear model: both formulations row by row, energy, divergence, sampling.

// Independent expectations (exact solutions, the geometry by hand) use the platform's libm,
// not the one implementation the model computes with (clippy.toml).
#![allow(clippy::disallowed_methods)]

mod common;
use approx::assert_relative_eq;
use common::Rng;
use wormgear::model::{Contact, STATE_DIM, State, dead_zone};
use wormgear::ode::OdeSystem;
use wormgear::{Error, Formulation, Params, SimOptions, Simulation, WormGearModel};

fn f(x: f64, b: f64) -> f64 {
    // The dead zone written out again, independently of the library's.
    if x > b {
        x - b
    } else if x < -b {
        x + b
    } else {
        0.0
    }
}

#[test]
fn the_branch_free_dead_zone_is_the_three_case_formula_to_the_bit() {
    // The library computes x − clamp(x, −b, b); the corners, both zeros, the neighbours of
    // the corners and infinities must give the same bits as the cases written out.
    let mut rng = Rng::new(29);
    for b in [0.0, 1e-300, 0.05, 0.5, 1.0, 3.7e4] {
        let mut xs = vec![0.0, -0.0, b, -b, f64::INFINITY, f64::NEG_INFINITY, 1e300, -1e300];
        for c in [b, -b] {
            xs.extend([
                c.next_up(),
                c.next_down(),
                c.next_up().next_up(),
                c.next_down().next_down(),
            ]);
        }
        let w = 2.0 * b.max(1e-3);
        xs.extend((0..2000).map(|_| rng.uniform(-w, w)));
        for x in xs {
            assert_eq!(dead_zone(x, b).to_bits(), f(x, b).to_bits(), "x = {x:e}, b = {b:e}");
        }
    }
}

/// Parameters with every group non-trivial (phases, fluctuations) so that no term hides.
fn rich_params(formulation: Formulation) -> Params {
    Params {
        formulation,
        transmission_error_phase: 0.7,
        mesh_stiffness_phase: -0.4,
        load_torque_fluctuation: 0.3,
        load_torque: 3100.0,
        ..Params::default()
    }
}

fn random_state(rng: &mut Rng) -> State {
    State::from_fn(|_, _| rng.uniform(-3.0, 3.0))
}

#[test]
fn seed_literal_rows_equal_the_printed_equations() {
    let p = rich_params(Formulation::SeedLiteral);
    let m = WormGearModel::new(&p).unwrap();
    let g = p.groups().unwrap();
    let mut rng = Rng::new(7);
    for _ in 0..20 {
        let y = random_state(&mut rng);
        let tau = rng.uniform(0.0, 50.0);
        let mut dy = State::zeros();
        m.rhs(tau, &y, &mut dy);
        let [x1, y1, z1, x2, y2, z2, t1, t2] = [y[0], y[1], y[2], y[3], y[4], y[5], y[6], y[7]];
        let [dx1, dy1, dz1, dx2, dy2, dz2, dt1, dt2] = [y[8], y[9], y[10], y[11], y[12], y[13], y[14], y[15]];
        let w = g.omega;
        let (r1, r2) = (g.r1 / g.bc, g.r2 / g.bc);
        let (a1, a2, a3) = (g.a1, g.a2, g.a3);
        // x_n = a1 (x1 - x2 + R1 θ1) + a2 (y1 - y2) - a3 (z1 - z2 - R2 θ2) - em cos(ωτ + ψ1)
        let xn = a1 * (x1 - x2 + r1 * t1) + a2 * (y1 - y2) - a3 * (z1 - z2 - r2 * t2) - g.em * (w * tau + g.psi1).cos();
        let xnd = a1 * (dx1 - dx2 + r1 * dt1) + a2 * (dy1 - dy2) - a3 * (dz1 - dz2 - r2 * dt2)
            + g.em * w * (w * tau + g.psi1).sin();
        let kp = g.km * (1.0 + g.ka * (w * tau + g.phi1).cos());
        let (xp, fx) = (g.xi_p, f(xn, g.b));
        let bj = g.bj;
        let expected = [
            -2.0 * g.xi[0] * dx1 - g.k[0] * f(x1, bj) - a1 * xp * xnd - a1 * kp * fx,
            -2.0 * g.xi[1] * dy1 - g.k[1] * f(y1, bj) - a2 * xp * xnd - a2 * kp * fx,
            -2.0 * g.xi[2] * dz1 - g.k[2] * f(z1, bj) + a3 * xp * xnd + a3 * kp * fx,
            -2.0 * g.xi[3] * dx2 - g.k[3] * f(x2, bj) + a1 * xp * xnd + a1 * kp * fx,
            -2.0 * g.xi[4] * dy2 - g.k[4] * f(y2, bj) + a2 * xp * xnd + a2 * kp * fx,
            -2.0 * g.xi[5] * dz2 - g.k[5] * f(z2, bj) - a3 * xp * xnd - a3 * kp * fx,
            // θ1'' + 2ξg θ1' + a1 kp f + a3 kp f = fg - fe cos(ωτ), fe = Te / (M2 R2 bc ωn²)
            -2.0 * g.xi[6] * dt1 - (a1 + a3) * kp * fx + g.fg - g.fe_seed * (w * tau).cos(),
            // θ2'' + 2ξe θ2' - a1 kp f - a3 kp f = -fe cos(ωτ)
            -2.0 * g.xi[7] * dt2 + (a1 + a3) * kp * fx - g.fe_seed * (w * tau).cos(),
        ];
        for i in 0..8 {
            assert_relative_eq!(dy[i], y[8 + i], max_relative = 1e-15);
            assert!(
                (dy[8 + i] - expected[i]).abs() <= 1e-12 * expected[i].abs().max(1.0),
                "row {i}: {} vs {}",
                dy[8 + i],
                expected[i]
            );
        }
    }
}

#[test]
fn consistent_rows_equal_newtons_law() {
    let p = rich_params(Formulation::NewtonConsistent);
    let m = WormGearModel::new(&p).unwrap();
    let g = p.groups().unwrap();
    let gv = [g.a1, g.a2, -g.a3, -g.a1, -g.a2, g.a3, g.a1, g.a3];
    let mut rng = Rng::new(11);
    for _ in 0..20 {
        let y = random_state(&mut rng);
        let tau = rng.uniform(0.0, 50.0);
        let mut dy = State::zeros();
        m.rhs(tau, &y, &mut dy);
        let ph = g.omega * tau;
        let xn: f64 = (0..8).map(|i| gv[i] * y[i]).sum::<f64>() - g.em * (ph + g.psi1).cos();
        let xnd: f64 = (0..8).map(|i| gv[i] * y[8 + i]).sum::<f64>() + g.em * g.omega * (ph + g.psi1).sin();
        let pm = g.km * (1.0 + g.ka * (ph + g.phi1).cos()) * f(xn, g.b) + 2.0 * g.xi_p * xnd;
        let q = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, g.fg, g.fe * (1.0 + g.eps_e * ph.cos())];
        for i in 0..8 {
            let spring = if i < 6 { g.k[i] * f(y[i], g.bj) } else { 0.0 };
            let expected = -2.0 * g.xi[i] * y[8 + i] - spring + g.mu[i] * (q[i] - gv[i] * pm);
            assert_relative_eq!(dy[8 + i], expected, epsilon = 1e-12, max_relative = 1e-12);
        }
    }
}

#[test]
fn consistent_worm_translation_rows_are_the_seed_rows_with_twice_the_mesh_damping() {
    let pc = rich_params(Formulation::NewtonConsistent);
    let mut ps = rich_params(Formulation::SeedLiteral);
    ps.mesh_damping_ratio = 2.0 * pc.mesh_damping_ratio;
    let mc = WormGearModel::new(&pc).unwrap();
    let ms = WormGearModel::new(&ps).unwrap();
    let g = pc.groups().unwrap();
    let mut rng = Rng::new(3);
    for _ in 0..20 {
        let yc = random_state(&mut rng);
        // The same configuration in the seed's coordinates: θ = u b_c / R.
        let mut ys = yc;
        for (k, r) in [(6, g.r1), (7, g.r2)] {
            ys[k] = yc[k] * g.bc / r;
            ys[8 + k] = yc[8 + k] * g.bc / r;
        }
        let tau = rng.uniform(0.0, 20.0);
        let (mut dc, mut ds) = (State::zeros(), State::zeros());
        mc.rhs(tau, &yc, &mut dc);
        ms.rhs(tau, &ys, &mut ds);
        assert_relative_eq!(
            mc.mesh_force(tau, &yc).1,
            ms.mesh_force(tau, &ys).1,
            max_relative = 1e-12
        );
        for i in 8..11 {
            assert_relative_eq!(dc[i], ds[i], epsilon = 1e-12, max_relative = 1e-12);
        }
        // ...and with the seed's own ξp they differ by a_i ξp xn' exactly.
        let mut ds0 = State::zeros();
        let ms0 = WormGearModel::new(&rich_params(Formulation::SeedLiteral)).unwrap();
        ms0.rhs(tau, &ys, &mut ds0);
        let xnd = ms0.mesh_force(tau, &ys).2;
        for (i, a) in [(8, g.a1), (9, g.a2), (10, -g.a3)] {
            assert_relative_eq!(ds0[i] - dc[i], a * g.xi_p * xnd, epsilon = 1e-12, max_relative = 1e-10);
        }
    }
}

/// Conservative set-up of docs/model.md §7: no damping, ka = 0, em = 0, no loads.
fn conservative(formulation: Formulation) -> Params {
    common::conservative(Params {
        formulation,
        ..Params::default()
    })
}

/// A start that crosses the backlash and every clearance many times.
fn lively_state() -> State {
    let mut y = State::zeros();
    let v = [0.9, -0.7, 0.8, -0.5, 0.6, -0.4, 2.5, -1.5];
    for (i, vi) in v.iter().enumerate() {
        y[8 + i] = *vi;
    }
    y[0] = 1.4;
    y[6] = 2.0;
    y
}

#[test]
fn consistent_form_conserves_energy_across_kinks() {
    let p = conservative(Formulation::NewtonConsistent);
    let opts = SimOptions {
        rtol: 1e-10,
        atol: 1e-12,
        ..SimOptions::default()
    };
    let mut sim = Simulation::with_state(&p, &opts, 0.0, lively_state()).unwrap();
    let h0 = sim.model().energy(0.0, sim.state());
    assert!(h0 > 1.0);
    let mut worst = 0.0f64;
    for k in 1..=100 {
        sim.advance_to(10.0 * f64::from(k)).unwrap();
        let h = sim.model().energy(sim.tau(), sim.state());
        worst = worst.max(((h - h0) / h0).abs());
    }
    let mesh = sim.events().iter().filter(|e| e.surface.index() < 2).count();
    let support = sim.events().len() - mesh;
    assert!(mesh > 50 && support > 200, "crossings: mesh {mesh}, supports {support}");
    eprintln!(
        "energy: relative drift {worst:e}, {mesh} mesh and {support} support crossings, {:?}",
        sim.stats()
    );
    assert!(worst < 1e-7, "relative energy drift {worst:e}");
}

#[test]
fn seed_literal_form_does_not_conserve_energy() {
    let p = conservative(Formulation::SeedLiteral);
    let opts = SimOptions {
        rtol: 1e-10,
        atol: 1e-12,
        ..SimOptions::default()
    };
    let mut y = lively_state();
    let g = p.groups().unwrap();
    y[6] /= g.r1 / g.bc;
    y[14] /= g.r1 / g.bc;
    y[7] = 0.0;
    y[15] = 0.0;
    let mut sim = Simulation::with_state(&p, &opts, 0.0, y).unwrap();
    let h0 = sim.model().energy(0.0, sim.state());
    let outcome = sim.advance_to(1000.0);
    eprintln!("seed-literal conservative run: {outcome:?} at tau {}", sim.tau());
    match outcome {
        Err(e) => assert!(e.is_divergence(), "{e}"),
        Ok(()) => {
            let h = sim.model().energy(sim.tau(), sim.state());
            assert!(
                ((h - h0) / h0).abs() > 1e-3,
                "seed-literal energy drift only {}",
                (h - h0) / h0
            );
        }
    }
}

#[test]
fn seed_literal_defaults_diverge_with_an_error_within_a_bounded_number_of_steps() {
    let p = Params {
        formulation: Formulation::SeedLiteral,
        ..Params::default()
    };
    let mut sim = Simulation::new(&p, &SimOptions::default()).unwrap();
    let period = sim.forcing_period();
    let err = sim.advance_to(300.0 * period).unwrap_err();
    eprintln!("seed-literal defaults: {err} after {:?}", sim.stats());
    assert!(err.is_divergence(), "{err}");
    assert!(matches!(err, Error::Diverged { .. }), "{err}");
    assert!(sim.stats().accepted < 20_000, "{:?}", sim.stats());
    assert!(sim.tau() < 300.0 * period);
    // The state held is the last good one: finite.
    assert!(sim.state().iter().all(|v| v.is_finite()));
}

#[test]
fn consistent_defaults_stay_bounded() {
    let mut sim = Simulation::new(&Params::default(), &SimOptions::default()).unwrap();
    let period = sim.forcing_period();
    sim.advance_to(300.0 * period).unwrap();
    let out = sim.outputs();
    assert!(out.xn.abs() < 10.0 && out.p.abs() < 10.0, "{out:?}");
}

#[test]
fn step_budget_exhaustion_is_an_error() {
    let opts = SimOptions {
        max_steps: 10,
        ..SimOptions::default()
    };
    let mut sim = Simulation::new(&Params::default(), &opts).unwrap();
    // The budget is per forcing period of the interval: 10 × (1000 / T + 1) steps.
    let per = (1000.0 / sim.forcing_period()) as u64 + 1;
    let err = sim.advance_to(1000.0).unwrap_err();
    assert!(
        matches!(err, Error::StepBudgetExhausted { budget, .. } if budget == 10 * per),
        "{err}"
    );
    // The default budget lets a long interval through in one call.
    let mut sim = Simulation::new(&Params::default(), &SimOptions::default()).unwrap();
    sim.advance_to(20_000.0).unwrap();
}

#[test]
fn dense_sampling_matches_integrating_to_each_time() {
    let opts = SimOptions {
        rtol: 1e-10,
        atol: 1e-12,
        ..SimOptions::default()
    };
    let p = Params::default();
    let mut a = Simulation::new(&p, &opts).unwrap();
    let period = a.forcing_period();
    let times: Vec<f64> = (1..=40).map(|k| 0.37 * period * f64::from(k)).collect();
    let sampled = a.sample(&times).unwrap();
    let mut b = Simulation::new(&p, &opts).unwrap();
    for (t, ys) in times.iter().zip(&sampled) {
        b.advance_to(*t).unwrap();
        assert_eq!(b.tau(), *t);
        let diff = (b.state() - ys).amax();
        assert!(diff < 1e-6, "at tau {t}: {diff:e}");
    }
}

#[test]
fn events_and_contact_state_agree() {
    let mut sim = Simulation::new(&Params::default(), &SimOptions::default()).unwrap();
    let period = sim.forcing_period();
    sim.advance_to(200.0 * period).unwrap();
    let b = sim.model().groups().b;
    for e in sim.events() {
        // At the event time the switching function is zero to far below atol.
        let mut probe = Simulation::new(&Params::default(), &SimOptions::default()).unwrap();
        if e.tau > 20.0 {
            break;
        }
        probe.advance_to(e.tau).unwrap();
        let xn = probe.outputs().xn;
        if e.surface.index() == 0 {
            assert!((xn - b).abs() < 1e-7, "xn - b = {:e} at an event", xn - b);
        }
    }
    let impacts = sim.impacts();
    let counted = sim.events().iter().filter(|e| e.impact().is_some()).count() as u64;
    assert_eq!(impacts.total(), counted);
    let out = sim.outputs();
    // The contact state from its definition (docs/model.md): beyond ±b the flanks touch.
    let expected = if out.xn > b {
        Contact::DriveSide
    } else if out.xn < -b {
        Contact::BackSide
    } else {
        Contact::Separated
    };
    assert_eq!(out.contact, expected);
    // ... and the event log's last mesh crossing agrees with it.
    let last = sim.events().iter().rev().find(|e| e.surface.index() < 2);
    if let Some(e) = last {
        let inside = matches!(expected, Contact::Separated);
        let entering = e.impact().is_some();
        assert_eq!(inside, !entering, "last mesh crossing {e:?}, contact {expected:?}");
    }
}

#[test]
fn si_outputs_scale_consistently() {
    let p = Params::default();
    let m = WormGearModel::new(&p).unwrap();
    let g = p.groups().unwrap();
    let y = m.equilibrium_state();
    let out = m.outputs(0.0, &y);
    // At equilibrium P = P̄ (at τ = 0 the stiffness is km (1 + ka); rebuild it by hand).
    let expected_p = g.km * (1.0 + g.ka) * dead_zone(out.xn, g.b);
    assert_relative_eq!(out.p, expected_p, max_relative = 1e-12);
    assert_relative_eq!(out.mesh_force, out.p * 1.2 * (2e9 / 1.2) * 1e-4, max_relative = 1e-12);
    // Support force x1 = Kx1 (X1 - Bj) for X1 below -Bj: K f(X) in N.
    let x1 = y[0] * 1e-4;
    assert_relative_eq!(out.support_forces[0], 1e8 * (x1 + 1e-4), max_relative = 1e-9);
    let si = m.si_state(&y);
    assert_relative_eq!(si.rotations[1], y[7] * 1e-4 / 0.074, max_relative = 1e-12);
    assert_eq!(STATE_DIM, 16);
}

#[test]
fn energy_changes_by_the_work_of_the_torques_less_the_damping() {
    // docs/model.md §7 with damping and constant torques (ka = 0, em = 0, no load
    // fluctuation): from the equations of §4,
    //     dH/dτ = u1' fg + u2' fe − Σ 2 ξ_i q_i'² / μ_i − 2 ξp xn'².
    // Integrated along a trajectory that crosses the backlash and the clearances, the
    // balance must close to the quadrature's accuracy.
    let p = Params {
        mesh_stiffness_fluctuation: 0.0,
        transmission_error_amplitude: 0.0,
        load_torque_fluctuation: 0.0,
        ..Params::default()
    };
    let opts = SimOptions {
        rtol: 1e-11,
        atol: 1e-13,
        ..SimOptions::default()
    };
    let mut sim = Simulation::with_state(&p, &opts, 0.0, lively_state()).unwrap();
    let model = sim.model().clone();
    let g = model.groups().clone();
    let n = 40_000; // Simpson panels (an even number), dτ = 1e-3
    let end = 40.0;
    let times: Vec<f64> = (0..=n).map(|k| end * k as f64 / n as f64).collect();
    let states = sim.sample(&times).unwrap();
    let rate = |tau: f64, y: &State| {
        let xn_dot = model.outputs(tau, y).xn_dot;
        let damping: f64 = (0..8).map(|i| 2.0 * g.xi[i] * y[8 + i] * y[8 + i] / g.mu[i]).sum();
        y[14] * g.fg + y[15] * g.fe - damping - 2.0 * g.xi_p * xn_dot * xn_dot
    };
    let h = end / n as f64;
    let mut work = 0.0;
    let mut scale = 0.0;
    for (k, (tau, y)) in times.iter().zip(&states).enumerate() {
        let w = if k == 0 || k == n {
            1.0
        } else if k % 2 == 1 {
            4.0
        } else {
            2.0
        };
        let r = rate(*tau, y);
        work += w * r * h / 3.0;
        scale += w * r.abs() * h / 3.0;
    }
    let dh = model.energy(end, &states[n]) - model.energy(0.0, &states[0]);
    let crossings = sim.events().len();
    eprintln!("ΔH = {dh:.9e}, work − dissipation = {work:.9e}, |integrand| = {scale:.3e}, {crossings} crossings");
    assert!(crossings > 10, "the trajectory must cross the kinks: {crossings}");
    assert!(scale > 0.1, "the test needs real work and dissipation: {scale}");
    assert!((dh - work).abs() < 1e-6 * scale, "ΔH {dh:e} vs {work:e}");
}
