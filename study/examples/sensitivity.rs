//! Which parameters move which bifurcation: one up-sweep per change, around the defaults or
//! around the seed preset (presets/seed.toml).
//!
//! `cargo run --release --example sensitivity -- [POINTS] [seed]`
//!
//! Columns: the grazing, jump and period doubling nearest to the seed's values (as the CLI's
//! table matches them), the ω from which the branch stays period 1 (the seed's 1.7195), and
//! the chaotic intervals.
use wormgear::Params;
use wormgear::analysis::Motion;
use wormgear_study::bifurcation::{Branch, Kind, chaotic_intervals, compare_with_seed, detect, omega_grid, sweep};
use wormgear_study::settings::SweepOptions;

fn seed_preset() -> Params {
    let text = include_str!("../../presets/seed.toml");
    let table: toml::Table = text.parse().expect("the preset parses");
    let mut p = Params::default();
    for (k, v) in &table {
        p.set(k, v.as_float().expect("numbers")).expect("valid preset");
    }
    p
}

fn summary(p: &Params, points: usize) -> String {
    let grid = omega_grid(0.1, 2.5, points).unwrap();
    let pts = sweep(
        p,
        &grid,
        &[Branch::Up],
        &SweepOptions::default(),
        &|_| {},
        &std::sync::atomic::AtomicBool::new(false),
    )
    .unwrap();
    let b = p.groups().unwrap().b;
    let found = detect(&pts, b, 0.05 * b);
    // The detection of each kind nearest to the seed's value, as the CLI's table matches them.
    let matched = compare_with_seed(&found, 0.1, 2.5);
    let at = |k: Kind| {
        matched
            .iter()
            .find(|m| m.kind == k)
            .and_then(|m| m.found.as_ref())
            .map_or("-".to_string(), |f| format!("{:.3}", f.omega))
    };
    let chaos: Vec<String> = chaotic_intervals(&pts, Branch::Up)
        .iter()
        .map(|(a, c)| format!("{a:.2}-{c:.2}"))
        .collect();
    // The last point that is not period 1 (a failed or unsettled one counts as not).
    let last_other = pts.iter().rposition(|q| q.motion() != Motion::Periodic(1));
    let period1_from = match last_other {
        Some(i) if i + 1 < pts.len() => format!("{:.3}", pts[i + 1].omega()),
        Some(_) => "-".into(),
        None => format!("{:.3}", pts[0].omega()),
    };
    format!(
        "{:>8} {:>8} {:>8} {:>9}  {}",
        at(Kind::Grazing),
        at(Kind::Jump),
        at(Kind::PeriodDoubling),
        period1_from,
        if chaos.is_empty() { "-".into() } else { chaos.join(" ") }
    )
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let points: usize = args.iter().find_map(|a| a.parse().ok()).unwrap_or(240);
    let around_seed = args.iter().any(|a| a == "seed");
    let base = if around_seed { seed_preset() } else { Params::default() };
    println!(
        "{:<40} {:>8} {:>8} {:>8} {:>9}  chaos",
        "change", "grazing", "jump", "PD", "P1 from"
    );
    println!(
        "{:<40} {}",
        if around_seed { "seed preset" } else { "defaults" },
        summary(&base, points)
    );
    let changes: &[(&str, &[f64])] = &[
        ("input_torque", &[0.5, 2.0]),
        ("transmission_error_amplitude", &[0.5, 2.0]),
        ("mesh_damping_ratio", &[0.5, 2.0]),
        ("mesh_stiffness_fluctuation", &[0.0, 2.0]),
        ("worm_inertia", &[0.5, 2.0]),
        ("wheel_inertia", &[0.5, 2.0]),
        ("worm_mass", &[0.5, 2.0]),
        ("all_support_stiffnesses", &[0.5, 2.0]),
        ("support_damping_ratio", &[0.5, 2.0]),
    ];
    for (name, factors) in changes {
        for f in *factors {
            let mut p = base.clone();
            if *name == "all_support_stiffnesses" {
                for s in [
                    "worm_support_stiffness_x",
                    "worm_support_stiffness_y",
                    "worm_support_stiffness_z",
                    "wheel_support_stiffness_x",
                    "wheel_support_stiffness_y",
                    "wheel_support_stiffness_z",
                ] {
                    let v = p.get(s).unwrap() * f;
                    p.set(s, v).unwrap();
                }
            } else {
                let v = p.get(name).unwrap() * f;
                p.set(name, v).unwrap();
            }
            // The load follows the input torque (static balance), as the CLI does.
            p.load_torque = p.balanced_load_torque().unwrap();
            println!("{:<40} {}", format!("{name} x{f}"), summary(&p, points));
        }
    }
}
