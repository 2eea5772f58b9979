//! Parameters: defaults, dimensionless groups against hand-computed values, validation.

// Independent expectations (exact solutions, the geometry by hand) use the platform's libm,
// not the one implementation the model computes with (clippy.toml).
#![allow(clippy::disallowed_methods)]

use approx::assert_relative_eq;
use wormgear::params::Excitation;
use wormgear::{Error, Formulation, PARAMETERS, Params};

#[test]
fn groups_match_hand_computed_values_for_the_defaults() {
    let g = Params::default().groups().unwrap();
    // ω_n = sqrt(2e9 / 1.2) = 40824.83 rad/s (docs/model.md §5: 40 825).
    assert_relative_eq!(g.omega_n, 40824.829, max_relative = 1e-6);
    assert!((g.omega_n - 40825.0).abs() < 0.5);
    // β = atan(3 * 4 mm / 44 mm) = 15.2551°.
    assert_relative_eq!(g.lead_angle.to_degrees(), 15.2551, epsilon = 1e-4);
    // a1 = cos 20° sin β, a2 = sin 20°, a3 = cos 20° cos β.
    // By hand: cos 20° = 0.9396926, sin β = 0.2631174, cos β = 0.9647638.
    assert_relative_eq!(g.a1, 0.9396926 * 0.2631174, epsilon = 1e-6);
    assert_relative_eq!(g.a2, 0.3420201, epsilon = 1e-6);
    assert_relative_eq!(g.a3, 0.9396926 * 0.9647638, epsilon = 1e-6);
    // The rounded figures of the specification (its a1 = 0.2473 rounds 0.247250 up).
    assert_relative_eq!(g.a1, 0.2473, epsilon = 1e-4);
    assert_relative_eq!(g.a2, 0.3420, epsilon = 1e-4);
    assert_relative_eq!(g.a3, 0.9066, epsilon = 1e-4);
    assert_relative_eq!(g.r1, 0.022, max_relative = 1e-12);
    assert_relative_eq!(g.r2, 0.074, max_relative = 1e-12);
    // fg = 300 / (1.2 * 0.022 * 1e-4 * ωn²) = 300 / 4400 = 0.068182.
    assert_relative_eq!(g.fg, 300.0 / 4400.0, max_relative = 1e-12);
    assert!((g.fg - 0.0682).abs() < 5e-5);
    // fe = 3700 / (1.2 * 0.074 * 1e-4 * ωn²) = 3700 / 14800 = 0.25.
    assert_relative_eq!(g.fe, 0.25, max_relative = 1e-12);
    // The seed's fe uses M2: 3700 / (5.9 * 0.074 * 1e-4 * ωn²).
    assert_relative_eq!(g.fe_seed, 3700.0 / (5.9 * 0.074e-4 * 2e9 / 1.2), max_relative = 1e-12);
    // km = Km / (M1 ωn²) = 1 with ωn automatic.
    assert_relative_eq!(g.km, 1.0, max_relative = 1e-12);
    assert_relative_eq!(g.ka, 0.2);
    assert_relative_eq!(g.xi_p, 0.08);
    assert_relative_eq!(g.em, 0.2, max_relative = 1e-12);
    assert_relative_eq!(g.b, 1.0, max_relative = 1e-12);
    assert_relative_eq!(g.bj, 1.0, max_relative = 1e-12);
    // Support stiffness: worm 1e8 / (1.2 * ωn²) = 0.05, wheel 1e8 / (5.9 * ωn²) = 0.0101695.
    for i in 0..3 {
        assert_relative_eq!(g.k[i], 0.05, max_relative = 1e-12);
        assert_relative_eq!(g.k[i + 3], 0.6 / 59.0, max_relative = 1e-12);
        // ξ = ζ sqrt(k) for C = 2 ζ sqrt(K M).
        assert_relative_eq!(g.xi[i], 0.05 * 0.05f64.sqrt(), max_relative = 1e-12);
        assert_relative_eq!(g.xi[i + 3], 0.05 * (0.6f64 / 59.0).sqrt(), max_relative = 1e-12);
    }
    assert_relative_eq!(g.xi[6], 0.05);
    assert_relative_eq!(g.xi[7], 0.05);
    // μ7 = M1 R1² / I1 = 1.2 * 0.022² / 2.9e-4 = 2.002759, μ8 = 1.2 * 0.074² / 0.016 = 0.41070.
    assert_relative_eq!(g.mu[6], 1.2 * 0.000484 / 2.9e-4, max_relative = 1e-12);
    assert_relative_eq!(g.mu[7], 1.2 * 0.005476 / 0.016, max_relative = 1e-12);
    assert_relative_eq!(g.mu[3], 1.2 / 5.9, max_relative = 1e-12);
    // The default speed puts the seed's ω = 1.2 on the defaults.
    assert_relative_eq!(g.omega, 1.2, max_relative = 1e-12);
    // Static deflection beyond the backlash: fg / a1 = 0.2758 (docs/model.md: 0.276).
    assert_relative_eq!(g.mean_mesh_force(), g.fg / g.a1, max_relative = 1e-12);
    assert!((g.fg / g.a1 - 0.276).abs() < 1e-3);
    // Force scale M1 ωn² b_c = 2e5 N, so the static mesh force is Tg / (a1 R1) = 55.14 kN.
    assert_relative_eq!(g.force_scale, 2e5, max_relative = 1e-12);
    assert_relative_eq!(
        g.mean_mesh_force() * g.force_scale,
        300.0 / (g.a1 * 0.022),
        max_relative = 1e-12
    );
    // 300 / (0.2472495 * 0.022) = 55 152 N; the 55.14 kN uses a1 rounded to 0.2473.
    assert!((g.mean_mesh_force() * g.force_scale - 55_152.2).abs() < 0.5);
    assert!((g.mean_mesh_force() * g.force_scale / 55_140.0 - 1.0).abs() < 5e-4);
}

#[test]
fn default_load_torque_is_the_static_balance() {
    let p = Params::default();
    // Tg a3 R2 / (a1 R1) = Tg cot β R2 / R1 = Tg z2 / z1.
    assert_relative_eq!(
        p.balanced_load_torque().unwrap(),
        300.0 * 37.0 / 3.0,
        max_relative = 1e-12
    );
    assert_relative_eq!(p.load_torque, 3700.0);
}

#[test]
fn mean_load_path_shares_an_imbalance_between_the_dampers() {
    // fe 20 % above balance: P̄ = (a1 μ7 fg/ξ7 + a3 μ8 fe/ξ8) / (a1² μ7/ξ7 + a3² μ8/ξ8).
    let mut p = Params::default();
    p.load_torque *= 1.2;
    let g = p.groups().unwrap();
    let (a1, a3, m7, m8) = (g.a1, g.a3, g.mu[6], g.mu[7]);
    let expected = (a1 * m7 * g.fg / 0.05 + a3 * m8 * g.fe / 0.05) / (a1 * a1 * m7 / 0.05 + a3 * a3 * m8 / 0.05);
    assert_relative_eq!(g.mean_mesh_force(), expected, max_relative = 1e-12);
    // The specification quotes 0.316236 for this case (from its rounded a's).
    assert!((g.mean_mesh_force() - 0.316236).abs() < 2e-3, "{}", g.mean_mesh_force());
}

#[test]
fn every_parameter_is_settable_by_name_and_table_defaults_match_the_struct() {
    use wormgear::params::Rule;
    let d = Params::default();
    for spec in PARAMETERS {
        assert_eq!((spec.get)(&d), spec.default, "{}", spec.name);
        // A valid value different from the default, for every rule.
        let v = match spec.rule {
            Rule::UnitFraction | Rule::AcuteAngle => 0.5,
            Rule::Count => spec.default + 1.0,
            _ => spec.default * 1.5 + 1.0,
        };
        let mut p = Params::default();
        p.set(spec.name, v).unwrap_or_else(|e| panic!("{}: {e}", spec.name));
        assert_eq!(p.get(spec.name).unwrap(), v);
        assert_ne!(p, d, "{} did not change", spec.name);
    }
}

fn field_of(err: Error) -> &'static str {
    match err {
        Error::InvalidParameter { field, .. } => field,
        other => panic!("expected InvalidParameter, got {other:?}"),
    }
}

#[test]
fn invalid_values_are_rejected_with_the_field_name() {
    let cases: &[(&str, f64)] = &[
        ("worm_mass", 0.0),
        ("wheel_mass", -1.0),
        ("worm_inertia", 0.0),
        ("mesh_stiffness", -2e9),
        ("worm_support_stiffness_y", 0.0),
        ("wheel_support_stiffness_z", -5.0),
        ("backlash", -1e-6),
        ("support_clearance", -1e-6),
        ("input_torque", f64::NAN),
        ("load_torque", f64::INFINITY),
        ("mesh_damping_ratio", f64::NAN),
        ("mesh_stiffness_fluctuation", 1.0),
        ("worm_threads", 2.5),
        ("normal_pressure_angle", 2.0),
        ("characteristic_length", 0.0),
    ];
    for &(name, value) in cases {
        // Through the name-based setter: refused, and nothing changes.
        let mut p = Params::default();
        let before = p.clone();
        let err = p.set(name, value).unwrap_err();
        assert_eq!(p, before);
        let msg = err.to_string();
        assert_eq!(field_of(err), name);
        assert!(msg.contains(name), "{msg}");
        // Through a field written directly: validate (and every constructor) refuses.
        let mut q = Params::default();
        (Params::spec(name).unwrap().set)(&mut q, value);
        assert_eq!(field_of(q.validate().unwrap_err()), name);
        assert_eq!(field_of(wormgear::WormGearModel::new(&q).unwrap_err()), name);
    }
}

#[test]
fn unknown_names_list_the_valid_ones() {
    let err = Params::default().set("worm_mas", 1.0).unwrap_err();
    let msg = err.to_string();
    assert!(matches!(err, Error::UnknownParameter { .. }));
    assert!(
        msg.contains("worm_mas") && msg.contains("worm_mass") && msg.contains("mesh_damping_ratio"),
        "{msg}"
    );
}

#[test]
fn shaft_angle_mode_shares_an_imbalance_between_the_inertias() {
    // No torsional dampers: the pair accelerates as one body, I1 a1' = Tg - a1 R1 F and
    // I2 a2' = -Te + a3 R2 F with a2' = r a1', r = a1 R1 / (a3 R2), so
    // F = (r I2 Tg + I1 Te) / (r I2 a1 R1 + I1 a3 R2).
    let mut p = Params {
        excitation: Excitation::ShaftAngle,
        ..Params::default()
    };
    p.load_torque *= 1.2;
    let g = p.groups().unwrap();
    assert_eq!(g.xi[6], 0.0, "no torsional damper to ground");
    assert_eq!(g.xi[7], 0.0);
    let (r1, r2) = (p.worm_pitch_diameter / 2.0, p.normal_module * p.wheel_teeth / 2.0);
    let beta = (p.worm_threads * p.normal_module / p.worm_pitch_diameter).atan();
    let (a1, a3) = (
        p.normal_pressure_angle.cos() * beta.sin(),
        p.normal_pressure_angle.cos() * beta.cos(),
    );
    let r = a1 * r1 / (a3 * r2);
    assert_relative_eq!(r, p.worm_threads / p.wheel_teeth, max_relative = 1e-14);
    let (i1, i2, tg, te) = (p.worm_inertia, p.wheel_inertia, p.input_torque, p.load_torque);
    let expected = (r * i2 * tg + i1 * te) / (r * i2 * a1 * r1 + i1 * a3 * r2);
    assert_relative_eq!(g.mean_mesh_force() * g.force_scale, expected, max_relative = 1e-12);
    // Balanced torques: the mesh carries Tg / (a1 R1), whatever the inertias.
    p.load_torque = p.balanced_load_torque().unwrap();
    let g = p.groups().unwrap();
    assert_relative_eq!(
        g.mean_mesh_force() * g.force_scale,
        tg / (a1 * r1),
        max_relative = 1e-12
    );
}

#[test]
fn excitation_codes_round_trip_and_the_shaft_angle_needs_newton() {
    for e in Excitation::ALL {
        assert_eq!(Excitation::from_code(e.code()), Some(e));
        assert_eq!(Excitation::from_name(e.name()), Some(e));
    }
    assert_eq!(Excitation::default(), Excitation::PrescribedFrequency);
    assert_eq!(Excitation::from_code(3), None);
    let p = Params {
        excitation: Excitation::ShaftAngle,
        formulation: Formulation::SeedLiteral,
        ..Params::default()
    };
    let e = p.validate().unwrap_err().to_string();
    assert!(e.contains("Newton-consistent"), "{e}");
}

#[test]
fn an_absurd_mass_ratio_is_refused() {
    // Found with the fuzzer's inputs: a 1e308 kg.m2 wheel makes its energy overflow.
    let mut p = Params {
        wheel_inertia: 1e308,
        ..Params::default()
    };
    let e = p.validate().unwrap_err();
    assert!(matches!(e, Error::InvalidCombination { .. }), "{e}");
    assert!(e.to_string().contains("u2"), "{e}");
    p.wheel_inertia = 1e3;
    assert!(p.validate().is_ok(), "a heavy but real wheel is fine");
}

#[test]
fn formulation_codes_round_trip() {
    for f in Formulation::ALL {
        assert_eq!(Formulation::from_code(f.code()), Some(f));
        assert_eq!(Formulation::from_name(f.name()), Some(f));
    }
    assert_eq!(Formulation::default(), Formulation::NewtonConsistent);
    assert_eq!(Formulation::from_code(0), None);
}

#[test]
fn the_books_parameter_table_matches_the_code() {
    let chapter = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/parameters.md")).unwrap();
    let table = wormgear::params::markdown_table();
    assert!(
        chapter.contains(&table),
        "docs/parameters.md's table is stale: run `cargo run --example param_table`"
    );
}

#[test]
fn a_load_fluctuation_beyond_any_torque_range_is_refused() {
    // Found by the fuzzer: eps_e = 1e308 was accepted, and after the divergence it made the
    // output power overflow. The fluctuating load is bounded as the load itself is.
    let p = Params {
        load_torque_fluctuation: 1e308,
        ..Params::default()
    };
    let e = p.validate().unwrap_err().to_string();
    assert!(e.contains("eps_e"), "{e}");
    let q = Params {
        load_torque_fluctuation: 0.5,
        ..Params::default()
    };
    assert!(q.validate().is_ok(), "a real fluctuation is fine");
}

#[test]
fn titles_name_every_parameter_that_differs_from_the_defaults() {
    use wormgear::params::changed_parameters;
    let mut p = Params::default();
    assert_eq!(changed_parameters(&p), "defaults");
    p.mesh_stiffness_fluctuation = 0.4;
    p.set_omega(1.3).unwrap();
    // ka, not the damping ratio, and the speed (shown as omega) is not repeated.
    assert_eq!(changed_parameters(&p), "ka = 0.4");
    p.mesh_damping_ratio = 1.0;
    assert_eq!(changed_parameters(&p), "ka = 0.4, xi_p = 1");
    p.load_torque = 1850.0 / 3.0;
    assert!(
        changed_parameters(&p).contains("Te = 616.667"),
        "{}",
        changed_parameters(&p)
    );
}

#[test]
fn short_numbers() {
    use wormgear::params::short;
    assert_eq!(short(616.6666666666666), "616.667");
    assert_eq!(short(5e-5), "5e-5");
    assert_eq!(short(2e9), "2e9");
    assert_eq!(short(0.0029), "0.0029");
    assert_eq!(short(50.0), "50");
    assert_eq!(short(0.0), "0");
}

/// What a tiny value does to the model: `None` if accepted, else the refusal's message.
fn tiny_outcome(p: &Params, name: &str, value: f64) -> Option<String> {
    let mut q = p.clone();
    q.set(name, value)
        .and_then(|_| q.validate())
        .err()
        .map(|e| e.to_string())
}

/// A subnormal value is a tiny value like any other (issue 29, defect 4): for every
/// parameter, and in both excitation modes, 1e-310 and the smallest subnormal are accepted
/// where 1e-300 is and refused where it is, and a refusal says what it is (a quantity out of
/// its range or not finite, never "= NaN" of something the value does not reach). On 543e885
/// a subnormal torsional damping ratio was refused as "the static deflection of a support =
/// NaN", naming a support and a cause that had nothing to do with it, while 1e-300 and 0
/// were accepted.
#[test]
fn subnormal_values_are_treated_as_the_tiny_values_they_are() {
    for excitation in [Excitation::PrescribedFrequency, Excitation::ShaftAngle] {
        let p = Params {
            excitation,
            ..Params::default()
        };
        for spec in PARAMETERS {
            let reference = tiny_outcome(&p, spec.name, 1e-300);
            for v in [1e-310, 4.9e-324] {
                let outcome = tiny_outcome(&p, spec.name, v);
                let what = format!(
                    "{} = {v:e} in {excitation:?} mode: {outcome:?} (1e-300: {reference:?})",
                    spec.name
                );
                assert_eq!(outcome.is_some(), reference.is_some(), "{what}");
                assert!(!outcome.unwrap_or_default().contains("NaN"), "{what}");
            }
        }
    }
    // The case the issue found: accepted, with the static mesh force of an undamped wheel
    // (the worm's damper carries no share: P = fg / a1 in the limit).
    let mut p = Params::default();
    p.set("worm_torsional_damping_ratio", 1e-310).unwrap();
    let g = p.groups().unwrap();
    assert_relative_eq!(g.mean_mesh_force(), g.fg / g.a1, max_relative = 1e-12);
}
