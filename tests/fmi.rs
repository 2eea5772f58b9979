//! The FMI layer through its safe Rust API (the C boundary is tested from fmpy and C).

use std::sync::{Arc, Mutex};
use wormgear::capi::WgParams;
use wormgear::fmi::instance::{Func, Status, StatusValue, st};

type Instance = wormgear::fmi::instance::Instance<wormgear::fmi::slave::Slave>;

/// fmi2StatusKind codes.
const LAST_SUCCESSFUL_TIME: i32 = 2;
const TERMINATED: i32 = 3;
use wormgear::fmi::variables::{Causality, Kind, find, variables};
use wormgear::fmi::xml::{check_model_description, model_description};
use wormgear::{PARAMETERS, Params};

fn vr(name: &str) -> u32 {
    variables().iter().find(|v| v.name == name).unwrap().value_reference
}

type Log = Arc<Mutex<Vec<(Status, String, String)>>>;

fn instance() -> (Instance, Log) {
    let log: Log = Arc::default();
    let sink = log.clone();
    let inst = Instance::new(
        "test",
        Some(Box::new(move |s, c, m| {
            sink.lock().unwrap().push((s, c.to_string(), m.to_string()))
        })),
        false,
    );
    (inst, log)
}

fn initialized() -> (Instance, Log) {
    let (mut i, log) = instance();
    assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    (i, log)
}

fn real(i: &mut Instance, name: &str) -> f64 {
    let mut v = [0.0];
    assert_eq!(i.get_real(&[vr(name)], &mut v), Status::Ok);
    v[0]
}

#[test]
fn checked_in_model_description_matches_the_table() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/modelDescription.xml");
    let xml = std::fs::read_to_string(path).unwrap();
    let diffs = check_model_description(&xml);
    assert!(
        diffs.is_empty(),
        "modelDescription.xml differs from the table:\n{}",
        diffs.join("\n")
    );
    assert_eq!(
        xml,
        model_description(),
        "regenerate with `cargo run --example model_description > modelDescription.xml`"
    );
}

#[test]
fn the_check_finds_a_changed_unit_start_and_a_missing_variable() {
    let xml = model_description();
    let changed = xml.replacen("unit=\"N/m\"", "unit=\"N\"", 1);
    assert!(check_model_description(&changed).iter().any(|d| d.contains("unit")));
    let changed = xml.replacen("start=\"0.08\"", "start=\"0.09\"", 1);
    assert!(
        check_model_description(&changed)
            .iter()
            .any(|d| d.contains("mesh_damping_ratio"))
    );
    let first = xml.find("    <ScalarVariable").unwrap();
    let end = xml[first..].find("</ScalarVariable>\n").unwrap() + first + "</ScalarVariable>\n".len();
    let removed = format!("{}{}", &xml[..first], &xml[end..]);
    assert!(!check_model_description(&removed).is_empty());
    assert!(!check_model_description("<notxml").is_empty());
}

#[test]
fn every_parameter_is_a_variable_with_its_unit_and_default() {
    for (i, spec) in PARAMETERS.iter().enumerate() {
        let v = find(Kind::Real, 1 + i as u32).unwrap();
        assert_eq!(v.name, spec.name);
        assert_eq!(v.start, Some(spec.default));
        assert_eq!(v.unit.unwrap_or("1"), spec.unit);
    }
    let names: Vec<&str> = variables().iter().map(|v| v.name.as_str()).collect();
    let mut unique = names.clone();
    unique.sort();
    unique.dedup();
    assert_eq!(unique.len(), names.len(), "duplicate names");
    for input in ["input_torque", "load_torque", "worm_speed"] {
        let v = variables().iter().find(|v| v.name == input).unwrap();
        assert_eq!(v.causality, Causality::Input);
    }
}

#[test]
fn wrong_state_calls_fail_with_illegal_call_sequence_and_reset_recovers() {
    let (mut i, log) = instance();
    assert_eq!(i.do_step(0.0, 1e-5), Status::Error);
    assert_eq!(i.state(), st::ERROR);
    assert!(
        log.lock()
            .unwrap()
            .iter()
            .any(|(s, _, m)| *s == Status::Error && m.contains("illegal call sequence"))
    );
    // In Error only the recovery paths work.
    assert_eq!(i.enter_initialization_mode(), Status::Error);
    assert_eq!(i.reset(), Status::Ok);
    assert_eq!(i.state(), st::INSTANTIATED);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    assert_eq!(i.do_step(0.0, 1e-5), Status::Ok);
}

#[test]
fn refused_sets_change_nothing() {
    let (mut i, _) = instance();
    let (damping, mass) = (vr("mesh_damping_ratio"), vr("worm_mass"));
    // One bad value in a batch: neither value is taken.
    assert_eq!(i.set_real(&[damping, mass], &[0.5, -1.0]), Status::Error);
    assert_eq!(i.state(), st::ERROR);
    assert_eq!(
        real(&mut i, "mesh_damping_ratio"),
        0.08,
        "getters work in Error; nothing was taken"
    );
    assert_eq!(real(&mut i, "worm_mass"), 1.2);
    assert_eq!(i.reset(), Status::Ok);
    assert_eq!(i.set_real(&[damping, 99_999], &[0.5, 1.0]), Status::Error);
    assert_eq!(i.reset(), Status::Ok);
    assert_eq!(i.set_real(&[damping], &[f64::NAN]), Status::Error);
    // Error state still allows reading: the values are the untouched defaults.
    let (mut j, _) = initialized();
    assert_eq!(
        j.set_real(&[mass], &[2.0]),
        Status::Error,
        "fixed parameter after initialization"
    );
    assert_eq!(real(&mut j, "worm_mass"), 1.2);
    let (mut k, _) = initialized();
    assert_eq!(
        k.set_real(&[damping], &[0.5]),
        Status::Ok,
        "tunable parameter after initialization"
    );
    assert_eq!(real(&mut k, "mesh_damping_ratio"), 0.5);
    assert_eq!(
        k.set_real(&[vr("mesh_force")], &[1.0]),
        Status::Error,
        "outputs are not settable"
    );
}

#[test]
fn steps_must_be_positive_and_at_the_instance_time() {
    for (tc, h) in [
        (0.0, -1e-5),
        (0.0, 0.0),
        (0.0, f64::NAN),
        (f64::INFINITY, 1e-5),
        (1e-3, 1e-5),
    ] {
        let (mut i, log) = initialized();
        assert_eq!(i.do_step(tc, h), Status::Error, "tc {tc}, h {h}");
        assert!(!log.lock().unwrap().is_empty());
        assert_eq!(real(&mut i, "mesh_force"), {
            let (mut fresh, _) = initialized();
            real(&mut fresh, "mesh_force")
        });
    }
}

#[test]
fn divergence_is_discard_with_last_good_time_and_terminated() {
    let (mut i, _) = instance();
    assert_eq!(i.set_integer(&[vr("formulation")], &[2]), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    let mut t = 0.0;
    let status = loop {
        let s = i.do_step(t, 1e-5);
        if s != Status::Ok {
            break s;
        }
        t += 1e-5;
        assert!(t < 0.01, "the seed-literal form did not diverge");
    };
    assert_eq!(status, Status::Discard);
    assert_eq!(i.state(), st::STEP_FAILED);
    let Ok(StatusValue::Real(last)) = i.get_status(Func::GetRealStatus, LAST_SUCCESSFUL_TIME) else {
        panic!()
    };
    assert!(
        last >= t && last < t + 1e-5,
        "last good time {last} in [{t}, {})",
        t + 1e-5
    );
    assert_eq!(
        i.get_status(Func::GetBooleanStatus, TERMINATED),
        Ok(StatusValue::Boolean(true))
    );
    assert_eq!(i.terminate(), Status::Ok);
}

#[test]
fn the_event_log_is_drained_after_a_discarded_step_too() {
    // The seed-literal form, in one long step: crossings are located (and logged) before it
    // diverges; the step's log must not stay behind in the model after the Discard.
    let log: Log = Arc::default();
    let sink = log.clone();
    let mut i = Instance::new(
        "drain",
        Some(Box::new(move |s, c, m| {
            sink.lock().unwrap().push((s, c.to_string(), m.to_string()))
        })),
        true,
    );
    assert_eq!(i.set_integer(&[vr("formulation")], &[2]), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    assert_eq!(i.do_step(0.0, 0.05), Status::Discard);
    let logged = log.lock().unwrap().iter().filter(|m| m.1 == "logEvents").count();
    assert!(
        logged > 0,
        "the discarded step located no crossing: the test would test nothing"
    );
    let stepper = i.model().stepper().expect("running");
    assert!(
        stepper.simulation().events().is_empty(),
        "{} events left",
        stepper.simulation().events().len()
    );
}

fn run(i: &mut Instance, t0: f64, steps: usize, h: f64) -> Vec<f64> {
    let mut out = Vec::new();
    for k in 0..steps {
        assert_eq!(i.do_step(t0 + k as f64 * h, h), Status::Ok);
        out.push(real(i, "mesh_force"));
    }
    out
}

#[test]
fn serialized_state_continues_bit_for_bit_and_corruption_is_refused() {
    let (mut a, _) = initialized();
    run(&mut a, 0.0, 300, 1e-5);
    let snap = a.get_fmu_state().unwrap();
    let bytes = Instance::serialize(&snap);
    let ref_run = run(&mut a, 3e-3, 200, 1e-5);
    let (mut b, _) = instance();
    let restored = b.deserialize(&bytes).unwrap();
    assert_eq!(b.set_fmu_state(&restored), Status::Ok);
    assert_eq!(b.state(), st::STEP_COMPLETE);
    assert_eq!(
        run(&mut b, 3e-3, 200, 1e-5),
        ref_run,
        "the restored instance must continue identically"
    );

    for cut in 0..bytes.len() {
        let (mut c, _) = instance();
        assert!(c.deserialize(&bytes[..cut]).is_err(), "truncated at {cut}");
    }
    for pos in 0..bytes.len() {
        let mut bad = bytes.clone();
        bad[pos] ^= 0x5a;
        let (mut c, _) = instance();
        assert!(c.deserialize(&bad).is_err(), "flipped byte {pos}");
    }
}

#[test]
fn instances_on_threads_are_independent() {
    let damping = [0.08, 1.0, 1.2, 0.5];
    let alone: Vec<Vec<f64>> = damping
        .iter()
        .map(|&d| {
            let (mut i, _) = instance();
            assert_eq!(i.set_real(&[vr("mesh_damping_ratio")], &[d]), Status::Ok);
            assert_eq!(i.enter_initialization_mode(), Status::Ok);
            assert_eq!(i.exit_initialization_mode(), Status::Ok);
            run(&mut i, 0.0, 400, 1e-5)
        })
        .collect();
    let threads: Vec<_> = damping
        .iter()
        .map(|&d| {
            std::thread::spawn(move || {
                let (mut i, _) = instance();
                assert_eq!(i.set_real(&[vr("mesh_damping_ratio")], &[d]), Status::Ok);
                assert_eq!(i.enter_initialization_mode(), Status::Ok);
                assert_eq!(i.exit_initialization_mode(), Status::Ok);
                run(&mut i, 0.0, 400, 1e-5)
            })
        })
        .collect();
    for (t, expected) in threads.into_iter().zip(&alone) {
        assert_eq!(&t.join().unwrap(), expected);
    }
    assert_ne!(alone[0], alone[1]);
}

fn names<'a>(c: &'a [&'a str]) -> impl Iterator<Item = Option<&'a str>> + Clone {
    c.iter().map(|s| Some(*s))
}

#[test]
fn debug_logging_is_restricted_to_the_categories_asked_for() {
    let (mut i, log) = initialized();
    // Only logEvents: events are logged, solver statistics are not (defect 4 of issue #8).
    assert_eq!(i.set_debug_logging(true, names(&["logEvents"])), Status::Ok);
    run(&mut i, 0.0, 200, 1e-5);
    let seen = |c: &str| log.lock().unwrap().iter().filter(|(_, k, _)| k == c).count();
    assert!(seen("logEvents") > 0);
    assert_eq!(seen("logSolver"), 0);
    // Adding logSolver by itself switches logEvents off; switching it off again leaves nothing.
    assert_eq!(i.set_debug_logging(true, names(&["logSolver"])), Status::Ok);
    log.lock().unwrap().clear();
    run(&mut i, 2e-3, 50, 1e-5);
    assert!(seen("logSolver") > 0 && seen("logEvents") == 0);
    assert_eq!(i.set_debug_logging(false, names(&["logSolver"])), Status::Ok);
    log.lock().unwrap().clear();
    run(&mut i, 2.5e-3, 50, 1e-5);
    assert!(log.lock().unwrap().is_empty());
    // All of them, by naming none.
    assert_eq!(i.set_debug_logging(true, names(&[])), Status::Ok);
    run(&mut i, 3e-3, 50, 1e-5);
    assert!(seen("logSolver") > 0 && seen("logEvents") > 0);
    // An unknown category is an error and changes nothing.
    let before = log.lock().unwrap().len();
    assert_eq!(i.set_debug_logging(false, names(&["logNothing"])), Status::Error);
    assert_eq!(log.lock().unwrap().len(), before + 1, "only the error is logged");
}

#[test]
fn native_parameter_struct_maps_every_field() {
    // Give every parameter a distinct valid value, round-trip through the C struct.
    let mut p = Params::default();
    for (k, spec) in PARAMETERS.iter().enumerate() {
        let v = match spec.rule {
            wormgear::params::Rule::UnitFraction => 0.01 * (k + 1) as f64,
            wormgear::params::Rule::AcuteAngle => 0.3 + 0.001 * k as f64,
            wormgear::params::Rule::Count => 3.0 + k as f64,
            // A speed that keeps the mesh frequency within range at omega_n = 30 rad/s.
            _ if spec.name == "worm_speed" => 1000.0 + k as f64,
            _ => spec.default * 1.1 + k as f64,
        };
        p.set(spec.name, v).unwrap();
    }
    // The time scale near sqrt(Km / M1) (distinct from the automatic 0), so that the
    // frequencies stay within the model's range.
    p.natural_frequency = 1.01 * (p.mesh_stiffness / p.worm_mass).sqrt();
    p.formulation = wormgear::Formulation::SeedLiteral;
    let c = WgParams::from(&p);
    assert_eq!(c.to_params().unwrap(), p);
    assert_eq!(std::mem::size_of::<WgParams>(), 8 * PARAMETERS.len() + 8);
    let mut bad = c;
    bad.worm_mass = 0.0;
    assert!(bad.to_params().unwrap_err().to_string().contains("worm_mass"));
}

#[test]
fn every_output_stays_finite_when_the_static_mesh_force_is_denormal() {
    // Found by the fuzzer: a denormal input torque with a huge wheel inertia left a static
    // mesh force too small to divide by, and the dynamic factor came out infinite. (Such an
    // inertia is now refused, as its energy is not representable (tests/params.rs); denormal
    // torques give the denormal static force alone.)
    let (mut i, log) = instance();
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    let set = [vr("input_torque"), vr("load_torque")];
    assert_eq!(
        i.set_real(&set, &[1e-311, 1e-311]),
        Status::Ok,
        "{:?}",
        log.lock().unwrap().last()
    );
    let mut static_force = [0.0];
    assert_eq!(i.get_real(&[vr("static_mesh_force")], &mut static_force), Status::Ok);
    assert!(
        static_force[0] > 0.0 && static_force[0] < f64::MIN_POSITIVE,
        "the static mesh force {} is not denormal",
        static_force[0]
    );
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    assert_eq!(i.do_step(0.0, 9.0e-5), Status::Ok);
    let reals: Vec<u32> = variables()
        .iter()
        .filter(|v| v.kind == Kind::Real)
        .map(|v| v.value_reference)
        .collect();
    let mut out = vec![0.0; reals.len()];
    assert_eq!(
        i.get_real(&reals, &mut out),
        Status::Ok,
        "{:?}",
        log.lock().unwrap().last()
    );
    assert!(out.iter().all(|v| v.is_finite()));
    assert_eq!(real(&mut i, "dynamic_factor"), 0.0);
}
