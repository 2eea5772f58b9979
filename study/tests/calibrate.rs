//! Calibration recovers known parameters: two parameters of the seed preset perturbed, then
//! fitted back from the preset's own special points.

use std::sync::atomic::AtomicBool;
use wormgear_study::calibrate::{CalibrationSpec, FreeParameter, Target, TargetKind, calibrate, found, start_params};
use wormgear_study::orbits::branch::ContinuationOptions;
use wormgear_study::params_file::preset;
use wormgear_study::settings::SweepOptions;

fn spec(targets: Vec<Target>, free: Vec<FreeParameter>) -> CalibrationSpec {
    CalibrationSpec {
        targets,
        free,
        hold: Vec::new(),
        omega: (0.7, 1.9),
        flow: Default::default(),
        options: ContinuationOptions {
            max_period: 1,
            refine_tolerance: 1e-11,
            ..ContinuationOptions::default()
        },
        settle: SweepOptions::default().point,
        max_iterations: 30,
        tolerance: 1e-10,
    }
}

fn free(name: &'static str, lo: f64, hi: f64) -> FreeParameter {
    FreeParameter { name, lo, hi }
}

#[test]
fn calibration_recovers_two_perturbed_parameters_from_the_presets_own_special_points() {
    let truth = preset("seed").unwrap();
    let stop = AtomicBool::new(false);
    // The doubling that opens the period-2 region and the one that closes it (above the
    // jump and its narrow window, which a perturbed damping would close).
    let kinds = [(TargetKind::PeriodDoubling, 1), (TargetKind::PeriodDoubling, 2)];
    let probe: Vec<Target> = kinds
        .iter()
        .map(|&(kind, order)| Target {
            kind,
            order,
            value: 1.0,
        })
        .collect();
    let frees = vec![
        free("mesh_damping_ratio", 0.04, 0.16),
        free("mesh_stiffness_fluctuation", 0.1, 0.4),
    ];
    let values = found(&truth, &spec(probe.clone(), frees.clone()), &stop).unwrap();
    let targets: Vec<Target> = probe
        .iter()
        .zip(&values)
        .map(|(t, v)| Target { value: *v, ..t.clone() })
        .collect();
    let mut start = truth.clone();
    start.set("mesh_damping_ratio", 0.08 * 1.1).unwrap();
    start.set("mesh_stiffness_fluctuation", 0.2 * 0.9).unwrap();
    let s = spec(targets, frees);
    let mut seen = 0;
    let c = calibrate(&start, &s, &mut |_| seen += 1, &stop).unwrap();
    assert!(c.converged, "{}: {:?}", c.reason, c.iterations);
    for (v, want) in c.values.iter().zip([0.08, 0.2]) {
        assert!(
            (v - want).abs() <= 1e-6 * want,
            "{v} against {want} ({:?})",
            c.iterations
        );
    }
    assert!(c.residuals.iter().all(|r| r.abs() <= 1e-10), "{:?}", c.residuals);
    assert!(c.active.iter().all(|(lo, hi)| !lo && !hi));
    assert!(c.condition.is_finite() && c.condition >= 1.0);
    assert_eq!(seen, c.iterations.len());
    // The cost falls at every accepted iteration.
    assert!(c.iterations.windows(2).all(|w| w[1].cost < w[0].cost));
}

#[test]
fn calibration_refuses_bad_input_before_any_work() {
    let p = preset("seed").unwrap();
    let t = |kind, order, value| Target { kind, order, value };
    let good = || {
        spec(
            vec![t(TargetKind::PeriodDoubling, 1, 0.9)],
            vec![free("mesh_damping_ratio", 0.04, 0.16)],
        )
    };
    assert!(TargetKind::parse("fold").is_ok() && TargetKind::parse("bogus").is_err());
    assert!(start_params(&p, &good()).is_ok());
    let mut held = good();
    held.hold = vec![("mesh_damping_ratio".into(), 0.1)];
    assert!(
        start_params(&p, &held)
            .unwrap_err()
            .to_string()
            .contains("both free and held")
    );
    let mut excluded = good();
    excluded.free = vec![free("mesh_damping_ratio", 0.1, 0.2)];
    assert!(
        start_params(&p, &excluded)
            .unwrap_err()
            .to_string()
            .contains("exclude the start")
    );
    let mut unknown = good();
    unknown.free = vec![free("no_such_parameter", 0.1, 0.2)];
    assert!(start_params(&p, &unknown).is_err());
    let mut outside = good();
    outside.targets = vec![t(TargetKind::Fold, 1, 3.0)];
    assert!(start_params(&p, &outside).is_err());
    // A target with no matching point: found at the first evaluation, before any step.
    let mut missing = good();
    missing.targets = vec![t(TargetKind::Grazing, 1, 0.8)];
    let stop = AtomicBool::new(false);
    let e = calibrate(&p, &missing, &mut |_| panic!("no iteration"), &stop).unwrap_err();
    assert!(e.to_string().contains("0 grazing point(s)"), "{e}");
}
