//! Work-precision of the two Runge–Kutta pairs on the gear (issue #7): for rtol 1e-7 … 1e-10,
//! the cost of one forcing period (µs, right-hand-side evaluations) and the error after 20
//! periods against a reference at rtol 1e-13. Two problems: the defaults at ω = 1.2 (period 1
//! with impacts) and the seed preset at ω = 0.95 (period 2 with impacts).
//!
//! `cargo bench --bench work_precision` prints a table; with `-- --json` one JSON object per
//! line (benches/sweep.py reads them and adds scipy's RK45 in the same run).

use std::time::Instant;
use wormgear::model::State;
use wormgear::ode::Method;
use wormgear::{Params, SimOptions, Simulation};

const PERIODS: f64 = 20.0;
const REPEATS: usize = 5;

fn seed_preset() -> Params {
    Params {
        input_torque: 50.0,
        load_torque: 50.0 * 37.0 / 3.0,
        worm_inertia: 2.9e-3,
        wheel_inertia: 0.16,
        ..Params::default()
    }
}

/// (final state, rhs evaluations, seconds)
fn run(p: &Params, method: Method, rtol: f64) -> (State, u64, f64) {
    let (y, stats, secs) = run_stats(p, method, rtol);
    (y, stats.rhs_evals, secs)
}

fn run_stats(p: &Params, method: Method, rtol: f64) -> (State, wormgear::ode::SolverStats, f64) {
    let opts = SimOptions {
        rtol,
        atol: rtol * 1e-2,
        method: Some(method),
        record_events: false,
        ..SimOptions::default()
    };
    let start = Instant::now();
    let mut sim = Simulation::new(p, &opts).expect("valid");
    sim.advance_to(PERIODS * sim.forcing_period()).expect("bounded");
    (*sim.state(), sim.stats(), start.elapsed().as_secs_f64())
}

fn main() {
    let json = std::env::args().any(|a| a == "--json");
    let problems = [("defaults", Params::default(), 1.2), ("seed", seed_preset(), 0.95)];
    if !json {
        println!(
            "{:>9} {:>8} {:>7} {:>12} {:>12} {:>10}",
            "problem", "method", "rtol", "us/period", "evals/period", "error"
        );
    }
    for (name, mut p, omega) in problems {
        p.set_omega(omega).unwrap();
        let (reference, _, _) = run(&p, Method::Dop853, 1e-13);
        let scale = reference.amax();
        if json {
            let y: Vec<String> = reference.iter().map(|v| format!("{v:e}")).collect();
            println!(
                "{{\"problem\":\"{name}\",\"omega\":{omega},\"periods\":{PERIODS},\"reference\":[{}]}}",
                y.join(",")
            );
        }
        for rtol in [1e-7, 1e-8, 1e-9, 1e-10] {
            for method in [Method::Dopri5, Method::Dop853] {
                let runs: Vec<(State, u64, f64)> = (0..REPEATS).map(|_| run(&p, method, rtol)).collect();
                let secs = runs.iter().map(|r| r.2).fold(f64::INFINITY, f64::min);
                let (y, evals, _) = runs[0];
                let err = (y - reference).amax() / scale;
                let us = secs / PERIODS * 1e6;
                let epp = evals as f64 / PERIODS;
                if json {
                    println!(
                        "{{\"problem\":\"{name}\",\"method\":\"{}\",\"rtol\":{rtol:e},\"us_per_period\":{us},\"evals_per_period\":{epp},\"error\":{err:e}}}",
                        method.name()
                    );
                } else {
                    let st = run_stats(&p, method, rtol).1;
                    let per = |v: u64| v as f64 / PERIODS;
                    println!(
                        "{name:>9} {:>8} {rtol:>7.0e} {us:>12.1} {epp:>12.0} {err:>10.1e}   steps {:.0}, rejected {:.0}, events {:.1}",
                        method.name(),
                        per(st.accepted),
                        per(st.rejected),
                        per(st.events)
                    );
                }
            }
        }
    }
}
