//! Which estimated parameters (MODEL.md §4) move which bifurcation: one up-sweep per change,
//! each estimated parameter halved and doubled (angles and ratios within their ranges).
//! `cargo run --release --example sensitivity -- [POINTS]`
use wormgear::Params;
use wormgear::analysis::Motion;
use wormgear::bifurcation::{Branch, Kind, SweepOptions, chaotic_intervals, detect, omega_grid, sweep};

fn summary(p: &Params, points: usize) -> String {
    let grid = omega_grid(0.1, 2.5, points).unwrap();
    let opts = SweepOptions {
        chunks: 1,
        ..SweepOptions::default()
    };
    let pts = sweep(p, &grid, &[Branch::Up], &opts, &|_| {}).unwrap();
    let b = p.groups().unwrap().b;
    let found = detect(&pts, b, 0.05 * b);
    let first = |k: Kind| {
        found
            .iter()
            .find(|f| f.kind == k)
            .map_or("-".to_string(), |f| format!("{:.3}", f.omega))
    };
    let chaos: Vec<String> = chaotic_intervals(&pts, Branch::Up)
        .iter()
        .map(|(a, c)| format!("{a:.2}-{c:.2}"))
        .collect();
    let max_period = pts
        .iter()
        .filter_map(|q| {
            if let Motion::Periodic(n) = q.motion() {
                Some(n)
            } else {
                None
            }
        })
        .max()
        .unwrap_or(0);
    format!(
        "{:>8} {:>8} {:>8} {:>10} {:>5}  {}",
        first(Kind::Grazing),
        first(Kind::Jump),
        first(Kind::PeriodDoubling),
        first(Kind::ChaosOnset),
        max_period,
        if chaos.is_empty() { "-".into() } else { chaos.join(" ") }
    )
}

fn main() {
    let points: usize = std::env::args().nth(1).map_or(240, |s| s.parse().unwrap());
    println!(
        "{:<44} {:>8} {:>8} {:>8} {:>10} {:>5}  chaos",
        "change", "grazing", "jump", "PD", "chaos", "maxP"
    );
    println!("{:<44} {}", "defaults", summary(&Params::default(), points));
    let changes: &[(&str, &[f64])] = &[
        ("worm_support_stiffness_x", &[0.5, 2.0, 10.0]),
        ("support_damping_ratio", &[0.5, 2.0]),
        ("worm_torsional_damping_ratio", &[0.2, 2.0]),
        ("wheel_torsional_damping_ratio", &[0.2, 2.0]),
        ("mesh_stiffness_fluctuation", &[0.0, 2.0]),
        ("worm_mass", &[0.5, 2.0]),
        ("wheel_mass", &[0.5, 2.0]),
        ("worm_inertia", &[0.5, 2.0]),
        ("wheel_inertia", &[0.5, 2.0]),
        ("normal_pressure_angle", &[0.75, 1.25]),
    ];
    for (name, factors) in changes {
        for f in *factors {
            let mut p = Params::default();
            if *name == "worm_support_stiffness_x" {
                // All six supports together.
                for s in [
                    "worm_support_stiffness_x",
                    "worm_support_stiffness_y",
                    "worm_support_stiffness_z",
                    "wheel_support_stiffness_x",
                    "wheel_support_stiffness_y",
                    "wheel_support_stiffness_z",
                ] {
                    p.set(s, 1e8 * f).unwrap();
                }
            } else {
                let v = p.get(name).unwrap() * f;
                p.set(name, v).unwrap();
            }
            if name.contains("mass") || name.contains("inertia") || name.contains("angle") {
                p.load_torque = p.balanced_load_torque().unwrap();
            }
            let label = if *name == "worm_support_stiffness_x" {
                format!("all support stiffnesses x{f}")
            } else {
                format!("{name} x{f}")
            };
            println!("{label:<44} {}", summary(&p, points));
        }
    }
}
