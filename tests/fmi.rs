//! The FMI layer through its safe Rust API (the C boundary is tested from fmpy and C).

use fmi::instance::{Func, Status, StatusValue, st};
use std::sync::{Arc, Mutex};

type Instance = fmi::instance::Instance<wormgear::fmu::slave::Slave>;

/// fmi2StatusKind codes.
const LAST_SUCCESSFUL_TIME: i32 = 2;
const TERMINATED: i32 = 3;
use wormgear::PARAMETERS;
use wormgear::fmu::variables::{Causality, Kind, find, variables};
use wormgear::fmu::xml::{check_model_description, model_description};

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
            sink.lock().unwrap().push((s, c.to_string(), m.to_string()));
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

fn real<S: fmi::instance::Standard>(
    i: &mut fmi::instance::Instance<wormgear::fmu::slave::Slave, S>,
    name: &str,
) -> f64 {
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
            sink.lock().unwrap().push((s, c.to_string(), m.to_string()));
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

/// An instance of the gear under standard `S` (FMI 2.0 or FMI 3.0 Co-Simulation), with its
/// log, every category on.
fn logged<S: fmi::instance::Standard>() -> (fmi::instance::Instance<wormgear::fmu::slave::Slave, S>, Log) {
    let log: Log = Arc::default();
    let sink = log.clone();
    let inst = fmi::instance::Instance::new(
        "edge",
        Some(Box::new(move |s, c, m| {
            sink.lock().unwrap().push((s, c.to_string(), m.to_string()));
        })),
        true,
    );
    (inst, log)
}

/// Issue 29, defect 2: shaft-angle mode under a torque nothing balances. On 543e885 every
/// step said OK while the dimensionless ω passed 1210 at step 64 and 9529 at step 512 (the
/// limit fmi2SetReal puts on a prescribed ω is 1e3), ever slower. Now the step that takes
/// the speed beyond 1e3 ends in Discard, logs why, and the last good time is inside that
/// step, where the state stays (ω there within the limit); FMI 2.0 and FMI 3.0 alike.
fn runaway_ends_in_discard<S: fmi::instance::Standard>() {
    let (mut i, log) = logged::<S>();
    let fmi3 = S::VERSION.starts_with('3');
    let shaft = if fmi3 {
        i.set_enumeration(&[vr("excitation_mode")], &[2])
    } else {
        i.set_integer(&[vr("excitation_mode")], &[2])
    };
    assert_eq!(shaft, Status::Ok);
    assert_eq!(i.set_real(&[vr("input_torque")], &[1e6]), Status::Ok);
    // FMI 3.0 takes the start time with initialization mode (FMI 2.0: fmi2SetupExperiment).
    let entered = if fmi3 {
        i.enter_initialization_mode_with(None, 0.0, None)
    } else {
        assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
        i.enter_initialization_mode()
    };
    assert_eq!(entered, Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    let (h, mut t, mut steps) = (1e-4, 0.0, 0);
    let mut omega_before = real(&mut i, "omega");
    let status = loop {
        let s = i.do_step(t, h);
        if s != Status::Ok {
            break s;
        }
        let omega = real(&mut i, "omega");
        assert!(omega <= 1e3, "step {steps}: OK at omega = {omega}");
        assert!(omega > omega_before, "the worm speeds up under the torque");
        omega_before = omega;
        t += h;
        steps += 1;
        assert!(
            steps < 64,
            "no discard before step 64, where 543e885 was at omega = 1210"
        );
    };
    assert_eq!(status, Status::Discard);
    // What fmi2GetRealStatus(fmi2LastSuccessfulTime) and fmi3DoStep's lastSuccessfulTime report.
    let last = fmi::FmuModel::last_successful_time(i.model());
    if !fmi3 {
        assert_eq!(
            i.get_status(Func::GetRealStatus, LAST_SUCCESSFUL_TIME),
            Ok(StatusValue::Real(last))
        );
    }
    assert!(t <= last && last < t + h, "last good time {last} in [{t}, {})", t + h);
    let omega = real(&mut i, "omega");
    assert!(
        omega > omega_before && omega <= 1e3,
        "the state stays at the last good point: omega {omega}"
    );
    let why = last_logged(&log, Status::Discard);
    assert!(why.contains("ran away") && why.contains("omega"), "{why}");
}

/// The last message logged with `status`.
fn last_logged(log: &Log, status: Status) -> String {
    let log = log.lock().unwrap();
    let found = log.iter().rev().find(|m| m.0 == status);
    found
        .unwrap_or_else(|| panic!("nothing logged with {status:?}"))
        .2
        .clone()
}

#[test]
fn a_shaft_angle_runaway_ends_in_discard_with_its_reason_in_fmi2() {
    runaway_ends_in_discard::<fmi::fmi2::Fmi2>();
}

#[test]
fn a_shaft_angle_runaway_ends_in_discard_with_its_reason_in_fmi3() {
    runaway_ends_in_discard::<fmi::fmi3::Fmi3>();
}

/// Issue 29, defect 3: a largest step the solver cannot use. On 543e885 solver_max_step =
/// 1e-12 (down to 1e-310) was accepted and every fmi2DoStep(1e-5) then discarded. Now it is
/// refused when set, with the smallest usable value: 2π/ω_n over the step budget of 1e5
/// steps, 1.539e-9 s at the defaults' ω_n = 40825 rad/s; that value itself is accepted, and
/// steps with it.
#[test]
fn a_largest_step_the_solver_cannot_use_is_refused_when_set_with_the_smallest_usable_one() {
    let smallest = std::f64::consts::TAU / (2e9f64 / 1.2).sqrt() / 1e5;
    for bad in [1e-12, 1e-310, smallest * (1.0 - 1e-9)] {
        let (mut i, log) = logged::<fmi::fmi2::Fmi2>();
        assert_eq!(i.set_real(&[vr("solver_max_step")], &[bad]), Status::Error, "{bad:e}");
        let log = log.lock().unwrap();
        let m = &log.last().expect("logged").2;
        assert!(
            m.contains("solver_max_step") && m.contains("smallest usable value 1.539e-9 s"),
            "{m}"
        );
    }
    let (mut i, _) = logged::<fmi::fmi2::Fmi2>();
    assert_eq!(
        i.set_real(&[vr("solver_max_step")], &[smallest * (1.0 + 1e-9)]),
        Status::Ok
    );
    assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    // One forcing period and more in one step: within the budget at the smallest usable step.
    assert_eq!(i.do_step(0.0, 2e-4), Status::Ok);
    // A natural frequency set later that makes the set step unusable is refused too.
    let mut i = Instance::new("again", None, false);
    assert_eq!(i.set_real(&[vr("solver_max_step")], &[2e-9]), Status::Ok);
    assert_eq!(i.set_real(&[vr("natural_frequency")], &[1e4]), Status::Error);
}

/// Issue 29, defect 2 in Model Exchange: the importer holds the states, so a runaway shows
/// at its completed integrator step. A worm rotation rate that puts ω beyond 1e3 is told
/// terminateSimulation (fmi2OK, the reason logged as a warning); at the speed before it, the
/// simulation goes on. FMI 2.0's Model Exchange (FMI 3.0's is the same layer's call).
#[test]
fn a_shaft_angle_runaway_in_model_exchange_ends_the_simulation_at_the_integrator_step() {
    let log: Log = Arc::default();
    let sink = log.clone();
    let sink: fmi::instance::LogSink =
        Box::new(move |s, c, m| sink.lock().unwrap().push((s, c.to_string(), m.to_string())));
    let Ok(mut i) =
        fmi::instance::Instance::<wormgear::fmu::slave::Slave, fmi::fmi2::Fmi2Me>::new_exchange("me", Some(sink), true)
    else {
        panic!("the gear has a Model Exchange interface")
    };
    assert_eq!(i.set_integer(&[vr("excitation_mode")], &[2]), Status::Ok);
    assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    let _ = i.new_discrete_states().expect("event mode");
    assert_eq!(i.enter_continuous_time_mode(), Status::Ok);
    let mut x = [0.0; wormgear::me_point::STATES];
    assert_eq!(
        i.get_continuous(fmi::state_machine::MeFunc::GetContinuousStates, &mut x),
        Status::Ok
    );
    // θ1' = (ω − ω0) ω_n / z1 (rad/s) puts the mesh frequency at ω.
    let (omega0, omega_n, z1) = (real(&mut i, "omega"), (2e9f64 / 1.2).sqrt(), 3.0);
    let rate = |omega: f64| (omega - omega0) * omega_n / z1;
    let worm_rate = wormgear::dof::DOF + 6;
    for (omega, terminate) in [(999.0, false), (1001.0, true)] {
        x[worm_rate] = rate(omega);
        assert_eq!(i.set_continuous_states(&x), Status::Ok);
        assert!(
            (real(&mut i, "omega") - omega).abs() < 1e-6 * omega,
            "the state puts omega at {omega}"
        );
        assert_eq!(
            i.completed_integrator_step(),
            Ok((false, terminate)),
            "at omega = {omega}"
        );
    }
    let why = last_logged(&log, Status::Warning);
    assert!(why.contains("terminateSimulation") && why.contains("ran away"), "{why}");
}

/// Issue 29, defect 5: FMI 3.0's description names the statuses of its log categories by
/// FMI 3.0's names (543e885 described them as fmi2Warning, fmi2Discard, fmi2Error and
/// fmi2Fatal), and FMI 2.0's keeps its own.
#[test]
fn each_description_names_the_statuses_of_its_log_categories_by_its_own_standard() {
    let categories = |xml: &str| {
        let (a, b) = (
            xml.find("<LogCategories>").unwrap(),
            xml.find("</LogCategories>").unwrap(),
        );
        xml[a..b].to_string()
    };
    let three = categories(&wormgear::fmu::xml::model_description3());
    let two = categories(&model_description());
    for status in ["Warning", "Discard", "Error", "Fatal"] {
        assert!(
            three.contains(&format!("Messages returned with fmi3{status}")),
            "{three}"
        );
        assert!(two.contains(&format!("Messages returned with fmi2{status}")), "{two}");
    }
    assert!(!three.contains("fmi2"), "{three}");
    assert!(!two.contains("fmi3"), "{two}");
}
