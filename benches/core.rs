//! Core benchmark (issue #2): the adaptive DP5 with event location against fixed-step RK4,
//! at ω = 1.2 with the default parameters.
//!
//! Reports: the cost of one forcing period (ns, right-hand-side evaluations) at rtol 1e-8;
//! the error of both solvers against a reference at rtol 1e-12; and the time ratio at equal
//! accuracy. Run with `cargo bench --bench core`.

use std::hint::black_box;
use std::time::Instant;
use wormgear::model::State;
use wormgear::ode::rk4_fixed;
use wormgear::{Params, SimOptions, Simulation, WormGearModel};

const PERIODS: usize = 20;
const REPEATS: usize = 7;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Adaptive run over `PERIODS` forcing periods: (final state, rhs evaluations, seconds).
fn adaptive(params: &Params, rtol: f64, atol: f64) -> (State, u64, f64) {
    let opts = SimOptions {
        rtol,
        atol,
        record_events: false,
        ..SimOptions::default()
    };
    let start = Instant::now();
    let mut sim = Simulation::new(params, &opts).expect("valid defaults");
    let end = PERIODS as f64 * sim.forcing_period();
    sim.advance_to(end).expect("the consistent defaults do not diverge");
    let secs = start.elapsed().as_secs_f64();
    (*sim.state(), sim.stats().rhs_evals, secs)
}

fn rk4(model: &WormGearModel, steps_per_period: usize) -> (State, f64) {
    let period = std::f64::consts::TAU / model.omega();
    let y0 = model.equilibrium_state();
    let start = Instant::now();
    let y = rk4_fixed(model, 0.0, &y0, PERIODS as f64 * period, PERIODS * steps_per_period);
    (black_box(y), start.elapsed().as_secs_f64())
}

fn main() {
    let mut params = Params::default();
    params.set_omega(1.2).unwrap();
    let model = WormGearModel::new(&params).unwrap();

    let (reference, _, _) = adaptive(&params, 1e-12, 1e-14);
    let err = |y: &State| (y - reference).amax();

    // Adaptive DP5 at the working tolerance.
    let runs: Vec<(State, u64, f64)> = (0..REPEATS).map(|_| adaptive(&params, 1e-8, 1e-10)).collect();
    let (y_dp, evals, _) = runs[0];
    let t_dp = median(runs.iter().map(|r| r.2).collect());
    let e_dp = err(&y_dp);

    // RK4: the coarsest step (by doubling, then bisection on steps per period) that is at
    // least as accurate as DP5 here.
    let mut lo = 8usize;
    let mut hi = lo;
    while err(&rk4(&model, hi).0) > e_dp {
        lo = hi;
        hi *= 2;
        assert!(hi < 1 << 24, "RK4 never reached the adaptive accuracy");
    }
    while hi - lo > hi / 50 + 1 {
        let mid = (lo + hi) / 2;
        if err(&rk4(&model, mid).0) > e_dp {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let n_rk = hi;
    let t_rk = median((0..REPEATS).map(|_| rk4(&model, n_rk).1).collect());
    let e_rk = err(&rk4(&model, n_rk).0);

    let per = PERIODS as f64;
    println!(
        "wormgear core benchmark: defaults, omega = 1.2, {PERIODS} forcing periods from equilibrium, median of {REPEATS}"
    );
    println!("reference: adaptive DP5 at rtol 1e-12, atol 1e-14; error = max |y - y_ref| at the end (units of b_c)");
    println!();
    println!(
        "{:<34} {:>14} {:>16} {:>12}",
        "solver", "ns / period", "rhs / period", "error"
    );
    println!(
        "{:<34} {:>14.0} {:>16.1} {:>12.2e}",
        "DP5 adaptive + events, rtol 1e-8",
        t_dp / per * 1e9,
        evals as f64 / per,
        e_dp
    );
    println!(
        "{:<34} {:>14.0} {:>16.1} {:>12.2e}",
        format!("RK4 fixed, {n_rk} steps / period"),
        t_rk / per * 1e9,
        (4 * n_rk) as f64,
        e_rk
    );
    println!();
    println!("ratio at equal accuracy: RK4 time / DP5 time = {:.2}", t_rk / t_dp);
    println!(
        "                         RK4 rhs  / DP5 rhs  = {:.2}",
        (4 * n_rk * PERIODS) as f64 / evals as f64
    );
}
