//! FMU states that must be refused, and states that must be freed (issue 8, defects 7 and 9).
//!
//! The deserializer is tested as an attacker would use it: a field of a real serialized state
//! is changed and the checksum recomputed, so that only the checks of the values themselves
//! stand in the way. The byte format is documented at the top of fmi/src/saved_state.rs; the fields
//! changed here are found from the end of the payload, where the running model's state lies.

// This test calls the FMU binary through its C entry points (each block with its SAFETY line).
#![allow(unsafe_code)]

use fmi::fmi2::ffi::{fmi2CallbackFunctions, fmi2Component, fmi2FMUstate, fmu_states_of};
use fmi::instance::{LogSink, Status, st};
use std::sync::{Arc, Mutex};
use wormgear_fmu::{
    fmi2DeSerializeFMUstate, fmi2EnterInitializationMode, fmi2ExitInitializationMode, fmi2FreeFMUstate,
    fmi2FreeInstance, fmi2GetFMUstate, fmi2Instantiate, fmi2SerializeFMUstate, fmi2SerializedFMUstateSize,
    fmi2SetFMUstate,
};

type Instance = fmi::instance::Instance<wormgear::fmu::slave::Slave>;
use fmi::saved_state::checksum;
use wormgear::fmu::variables::{Causality, Kind, variables};
use wormgear::model::{EVENT_COUNT, STATE_DIM};

/// Recomputes the trailing checksum after a change.
fn reseal(bytes: &mut [u8]) {
    let body = bytes.len() - 8;
    let sum = checksum(&bytes[..body]).to_le_bytes();
    bytes[body..].copy_from_slice(&sum);
}

fn instance() -> Instance {
    Instance::new("states", None, false)
}

/// An instance that keeps its last logged message.
fn logged_instance() -> (Instance, Arc<Mutex<String>>) {
    let log = Arc::new(Mutex::new(String::new()));
    let sink = log.clone();
    let sink: LogSink = Box::new(move |_, _, m| *sink.lock().unwrap() = m.to_string());
    (Instance::new("logged", Some(sink), false), log)
}

/// A serialized state of a model that has run 300 steps of 10 µs (it has impacted).
fn running_state() -> Vec<u8> {
    let mut i = instance();
    assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    for k in 0..300 {
        assert_eq!(i.do_step(f64::from(k) * 1e-5, 1e-5), Status::Ok);
    }
    Instance::serialize(&i.get_fmu_state().unwrap())
}

/// Offsets of the running model's fields, counted from the end of the payload (`Slave::write`
/// and the layers' own `write`: stepper, simulation, solver, controller): ..., t_start, t, tau, y[16], h, err_prev, last_rejected (1 byte), the
/// number of switching functions (u32), their sides (f64 each), the two impact counters (u64),
/// the phase anchor (3 f64), the shaft rotation's flag (1 byte: none with a prescribed
/// frequency), Model Exchange's two flags (1 byte each: a Co-Simulation instance has no
/// Model Exchange point); then the 8-byte checksum.
struct Tail {
    impacts: usize,
    signs: usize,
    err_prev: usize,
    h: usize,
    y: usize,
    tau: usize,
    t: usize,
    t_start: usize,
}

fn tail(len: usize) -> Tail {
    let end = len - 8 - 2;
    let impacts = end - 1 - 24 - 16;
    let signs = impacts - 8 * EVENT_COUNT;
    let err_prev = signs - 4 - 1 - 8;
    let h = err_prev - 8;
    let y = h - 8 * STATE_DIM;
    let tau = y - 8;
    let t = tau - 8;
    Tail {
        impacts,
        signs,
        err_prev,
        h,
        y,
        tau,
        t,
        t_start: t - 8,
    }
}

fn put_f64(bytes: &mut [u8], at: usize, v: f64) {
    bytes[at..at + 8].copy_from_slice(&v.to_le_bytes());
}

fn get_f64(bytes: &[u8], at: usize) -> f64 {
    f64::from_le_bytes(bytes[at..at + 8].try_into().unwrap())
}

#[test]
fn the_field_offsets_are_right_so_the_refusals_below_mean_something() {
    let bytes = running_state();
    let at = tail(bytes.len());
    // Read back what the format says is there: the step size and time are positive, the
    // signs are ±1, the impact count is a plausible integer, tau = omega_n * t.
    assert!(get_f64(&bytes, at.h) > 0.0);
    assert!((0..EVENT_COUNT).all(|k| get_f64(&bytes, at.signs + 8 * k).abs() == 1.0));
    let impacts = u64::from_le_bytes(bytes[at.impacts..at.impacts + 8].try_into().unwrap());
    assert!((1..1000).contains(&impacts), "{impacts}");
    let (t, tau) = (get_f64(&bytes, at.t), get_f64(&bytes, at.tau));
    assert!((t - 3e-3).abs() < 1e-12 && tau > t, "t {t}, tau {tau}");
    assert_eq!(get_f64(&bytes, at.t_start), 0.0);
    // Resealed but unchanged, it is accepted.
    let mut same = bytes.clone();
    reseal(&mut same);
    assert!(instance().deserialize(&same).is_ok());
}

#[test]
fn a_recomputed_checksum_does_not_let_an_invalid_value_in() {
    let bytes = running_state();
    let at = tail(bytes.len());
    type Change = Box<dyn Fn(&mut Vec<u8>)>;
    let cases: Vec<(&str, Change, &str)> = vec![
        (
            "impact counter u64::MAX",
            Box::new(move |b| b[at.impacts..at.impacts + 8].copy_from_slice(&u64::MAX.to_le_bytes())),
            "impact counter",
        ),
        (
            "FMI state StepCanceled",
            Box::new(|b| b[10..12].copy_from_slice(&(1u16 << 5).to_le_bytes())),
            "invalid FMI state",
        ),
        (
            "FMI state Error",
            Box::new(|b| b[10..12].copy_from_slice(&(1u16 << 7).to_le_bytes())),
            "invalid FMI state",
        ),
        (
            "FMI state of two bits",
            Box::new(|b| b[10..12].copy_from_slice(&6u16.to_le_bytes())),
            "invalid FMI state",
        ),
        ("step size 0", Box::new(move |b| put_f64(b, at.h, 0.0)), "controller"),
        (
            "step size beyond h_max",
            Box::new(move |b| put_f64(b, at.h, 1e6)),
            "controller",
        ),
        (
            "error estimate 5",
            Box::new(move |b| put_f64(b, at.err_prev, 5.0)),
            "controller",
        ),
        ("a side of 0.5", Box::new(move |b| put_f64(b, at.signs, 0.5)), "side"),
        (
            "a coordinate of 1e300",
            Box::new(move |b| put_f64(b, at.y, 1e300)),
            "divergence bound",
        ),
        (
            "a NaN velocity",
            Box::new(move |b| put_f64(b, at.y + 8 * 9, f64::NAN)),
            "NaN",
        ),
        (
            "tau off the SI time",
            Box::new(move |b| {
                let v = get_f64(b, at.tau);
                put_f64(b, at.tau, v + 1.0);
            }),
            "dimensionless time",
        ),
        (
            "start after the time",
            Box::new(move |b| put_f64(b, at.t_start, 1.0)),
            "times",
        ),
    ];
    for (what, change, reason) in cases {
        let mut bad = bytes.clone();
        change(&mut bad);
        reseal(&mut bad);
        match instance().deserialize(&bad) {
            Ok(_) => panic!("{what}: accepted"),
            Err(s) => assert_eq!(s, Status::Error, "{what}"),
        }
        // The reason is logged: check it through an instance with a logger.
        let (mut i, log) = logged_instance();
        assert!(i.deserialize(&bad).is_err());
        let message = log.lock().unwrap().clone();
        assert!(message.contains(reason), "{what}: {message}");
    }
}

#[test]
fn every_state_the_fmu_saves_deserializes_even_with_a_proposed_step_above_h_max() {
    // Found by the fuzzer: at a loose tolerance the step size proposed for the next step
    // (clamped to h_max only when taken) exceeded h_max, and the deserializer refused the
    // FMU's own state.
    let vr = |name: &str| variables().iter().find(|v| v.name == name).unwrap().value_reference;
    let mut i = instance();
    assert_eq!(i.setup_experiment(Some(7.755250312128116e-4), 0.0, None), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    let set = [
        vr("load_torque_fluctuation"),
        vr("transmission_error_amplitude"),
        vr("wheel_torsional_damping_ratio"),
    ];
    assert_eq!(i.set_real(&set, &[1.1905445225154235e-3, 2e-5, 1e-300]), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    let set = [vr("mesh_damping_ratio"), vr("transmission_error_phase")];
    assert_eq!(
        i.set_real(&set, &[5.881737172603607e-2, 1.3006172140594572]),
        Status::Ok
    );
    assert_eq!(i.do_step(0.0, 1.0940943336619898e-6), Status::Ok);
    // (The fuzzer's second step was 4.163943081280085e-5; since the solver lands its steps on
    // predicted crossings, that one ends with a shortened proposal, so a quarter longer.)
    assert_eq!(i.do_step(1.0940943336619898e-6, 5.2049288516001064e-5), Status::Ok);
    let bytes = Instance::serialize(&i.get_fmu_state().unwrap());
    let at = tail(bytes.len());
    let h_max = 0.1 * std::f64::consts::TAU / 1.2; // a tenth of the forcing period at ω = 1.2
    assert!(
        get_f64(&bytes, at.h) > h_max,
        "the case this test is about: h {}",
        get_f64(&bytes, at.h)
    );
    assert!(instance().deserialize(&bytes).is_ok());
}

#[test]
fn a_state_saved_after_a_discarded_step_round_trips() {
    // Found by the fuzzer: after fmi2Discard the last successful time lies past the instance
    // time (where the model got to), and the deserializer refused the FMU's own state.
    let vr = |name: &str| variables().iter().find(|v| v.name == name).unwrap().value_reference;
    let mut i = instance();
    assert_eq!(i.set_integer(&[vr("formulation")], &[2]), Status::Ok); // seed-literal: diverges
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    assert_eq!(i.do_step(0.0, 0.05), Status::Discard);
    let snap = i.get_fmu_state().unwrap();
    let bytes = Instance::serialize(&snap);
    let mut j = instance();
    assert_eq!(j.set_integer(&[vr("formulation")], &[2]), Status::Ok); // same parameters: no warning
    let back = j.deserialize(&bytes).expect("the FMU's own state after a Discard");
    assert_eq!(j.set_fmu_state(&back), Status::Ok);
    assert_eq!(j.state(), st::STEP_FAILED);
    assert_eq!(Instance::serialize(&j.get_fmu_state().unwrap()), bytes);
}

/// SplitMix64, for reproducible mutations.
fn splitmix(x: &mut u64) -> u64 {
    *x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    let mut z = *x;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

#[test]
fn a_mutated_state_that_is_accepted_runs_like_any_valid_state() {
    let bytes = running_state();
    let reals: Vec<u32> = variables()
        .iter()
        .filter(|v| v.kind == Kind::Real)
        .map(|v| v.value_reference)
        .collect();
    let outputs: Vec<u32> = variables()
        .iter()
        .filter(|v| v.kind == Kind::Real && v.causality == Causality::Output)
        .map(|v| v.value_reference)
        .collect();
    let mut seed = 8u64;
    let mut accepted = 0;
    for _ in 0..2000 {
        let mut bad = bytes.clone();
        for _ in 0..1 + splitmix(&mut seed) % 4 {
            let at = 20 + (splitmix(&mut seed) as usize) % (bad.len() - 28);
            bad[at] ^= 1 << (splitmix(&mut seed) % 8);
        }
        reseal(&mut bad);
        let (mut i, log) = logged_instance();
        let Ok(snap) = i.deserialize(&bad) else { continue };
        accepted += 1;
        let restored = i.set_fmu_state(&snap);
        assert!(matches!(restored, Status::Ok | Status::Warning), "{restored:?}");
        let mut values = vec![0.0; reals.len()];
        assert_eq!(i.get_real(&reals, &mut values), Status::Ok);
        assert!(
            values.iter().all(|v| v.is_finite()),
            "a non-finite value from an accepted state"
        );
        if i.state() == st::STEP_COMPLETE {
            let time = match i.get_status(fmi::instance::Func::GetRealStatus, 2) {
                Ok(fmi::instance::StatusValue::Real(t)) => t,
                other => panic!("{other:?}"),
            };
            let s = i.do_step(time, 1e-4);
            assert!(
                matches!(s, Status::Ok | Status::Discard),
                "{s:?}: {}",
                log.lock().unwrap()
            );
            let mut out = vec![0.0; outputs.len()];
            assert_eq!(i.get_real(&outputs, &mut out), Status::Ok);
            assert!(out.iter().all(|v| v.is_finite()));
            // The work stays within the step budget of a valid state (1e5 steps per forcing
            // period of the interval, at most 12 derivative evaluations a step).
            let (_, stats) = i.model().solver_stats().expect("running");
            assert!(stats.rhs_evals < 2_500_000, "{} evaluations", stats.rhs_evals);
        }
    }
    eprintln!("{accepted} of 2000 mutated states accepted, each restored and stepped");
    // Most one-bit changes of a double stay valid numbers: some must be accepted, or this
    // test would test nothing.
    assert!(accepted > 100, "only {accepted} of 2000 mutations accepted");
}

/// An initialized FMI 2.0 instance through the C API (no logger: the statuses are checked
/// here, the logged reasons in tests/python/test_hardening.py).
fn c_instance(name: &std::ffi::CStr) -> fmi2Component {
    let guid = std::ffi::CString::new(wormgear::fmu::xml::guid()).unwrap();
    let callbacks = fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    };
    // SAFETY: valid strings and a callback struct (copied by fmi2Instantiate).
    let c: fmi2Component = unsafe { fmi2Instantiate(name.as_ptr(), 1, guid.as_ptr(), c"".as_ptr(), &callbacks, 0, 0) };
    assert!(!c.is_null());
    assert_eq!(fmi2EnterInitializationMode(c), 0);
    assert_eq!(fmi2ExitInitializationMode(c), 0);
    c
}

#[test]
fn free_instance_frees_the_fmu_states_it_still_holds() {
    let c = c_instance(c"held");
    let mut held: [fmi2FMUstate; 3] = [std::ptr::null_mut(); 3];
    for s in &mut held {
        // SAFETY: a live instance and a writable slot holding NULL.
        assert_eq!(unsafe { fmi2GetFMUstate(c, s) }, 0);
    }
    assert_eq!(fmu_states_of(c), 3);
    // SAFETY: the live instance, freed once.
    unsafe { fmi2FreeInstance(c) };
    assert_eq!(
        fmu_states_of(c),
        0,
        "the states held by a freed instance are freed with it"
    );
}

#[test]
fn an_fmu_state_is_used_only_by_the_instance_that_saved_it() {
    const ERROR: i32 = 3;
    let (a, b) = (c_instance(c"a"), c_instance(c"b"));
    let mut s: fmi2FMUstate = std::ptr::null_mut();
    // SAFETY: live instances, writable slots and buffers of the stated sizes throughout.
    unsafe {
        assert_eq!(fmi2GetFMUstate(a, &mut s), 0);
        let mut size = 0usize;
        assert_eq!(fmi2SerializedFMUstateSize(a, s, &mut size), 0);
        let mut raw = vec![0u8; size];
        assert_eq!(fmi2SerializeFMUstate(a, s, raw.as_mut_ptr().cast(), size), 0);
        // Every call of b on a's state is refused, and the state stays a's, unchanged.
        let mut slot = s;
        assert_eq!(fmi2SetFMUstate(b, s), ERROR);
        assert_eq!(fmi2GetFMUstate(b, &mut slot), ERROR);
        assert_eq!(fmi2FreeFMUstate(b, &mut slot), ERROR);
        assert_eq!(slot, s, "a refused free leaves the importer's pointer");
        assert_eq!(fmi2SerializedFMUstateSize(b, s, &mut size), ERROR);
        assert_eq!(fmi2SerializeFMUstate(b, s, raw.as_mut_ptr().cast(), size), ERROR);
        assert_eq!(fmi2DeSerializeFMUstate(b, raw.as_ptr().cast(), size, &mut slot), ERROR);
        assert_eq!((fmu_states_of(a), fmu_states_of(b)), (1, 0));
        let mut again = vec![0u8; size];
        assert_eq!(fmi2SerializeFMUstate(a, s, again.as_mut_ptr().cast(), size), 0);
        assert_eq!(again, raw, "b's refused calls left a's state as it was");
        // The way to move a state: its bytes, deserialized by b into a state of b's own.
        let mut mine: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(fmi2DeSerializeFMUstate(b, raw.as_ptr().cast(), size, &mut mine), 0);
        assert_eq!(fmi2SetFMUstate(b, mine), 0);
        assert_eq!((fmu_states_of(a), fmu_states_of(b)), (1, 1));
        assert_eq!(fmi2SetFMUstate(a, s), 0);
        assert_eq!(fmi2FreeFMUstate(a, &mut s), 0);
        assert!(s.is_null());
        fmi2FreeInstance(a);
        fmi2FreeInstance(b);
    }
}
