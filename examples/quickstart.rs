//! Simulates the default worm-gear pair at ω = 1.2 and prints the steady-state response.
//! `cargo run --release --example quickstart`

use wormgear::{Params, SimOptions, Simulation};

fn main() -> Result<(), wormgear::Error> {
    let params = Params::default();
    let mut sim = Simulation::new(&params, &SimOptions::default())?;
    let period = sim.forcing_period();
    sim.advance_to(300.0 * period)?;
    sim.reset_impacts();
    sim.take_events();
    let times: Vec<f64> = (1..=50).map(|k| sim.tau() + f64::from(k) * period).collect();
    let section = sim.sample(&times)?;
    let g = sim.model().groups().clone();
    println!(
        "wormgear quickstart: defaults, omega = {:.3}, omega_n = {:.1} rad/s",
        g.omega, g.omega_n
    );
    println!("Poincare section (every forcing period) of the last 50 periods, first 8:");
    for (t, y) in times.iter().zip(&section).take(8) {
        let o = sim.model().outputs(*t, y);
        println!(
            "  tau = {:10.3}  xn = {:+.6}  xn' = {:+.6}  Fm = {:9.1} N",
            t, o.xn, o.xn_dot, o.mesh_force
        );
    }
    let imp = sim.impacts();
    println!(
        "impacts over 50 periods: {} drive side, {} back side; solver: {:?}",
        imp.drive_side,
        imp.back_side,
        sim.stats()
    );
    Ok(())
}
