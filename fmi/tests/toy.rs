//! The generic layer on a model of its own: a first-order lag x' = (u - x) / tau_lag, stepped
//! exactly, behind the 34 exports of the layer. Nothing here belongs to any one product, which
//! is the point: the layer serves any model.

// This test calls the FMU binary through its C entry points (each block with its SAFETY line).
#![allow(unsafe_code)]
// Independent expectations (exact solutions, the geometry by hand) use the platform's libm,
// not the one implementation the model computes with (clippy.toml).
#![allow(clippy::disallowed_methods)]

use fmi::fmi2::ffi::fmu_states_of;
use fmi::{FmuModel, SavedIn, StepLog, StepOutcome};
use std::ffi::CString;

const VR_X: u32 = 0;
const VR_U: u32 = 1;
const VR_TAU: u32 = 2;

#[derive(Clone, Debug, PartialEq)]
struct Lag {
    x: f64,
    u: f64,
    tau_lag: f64,
    t: f64,
    initialized: bool,
}

impl FmuModel for Lag {
    type Error = String;
    const LOG_CATEGORIES: &'static [(&'static str, &'static str)] = &[("logStep", "each step")];
    const STATE_MAGIC: [u8; 8] = *b"LAGTEST\0";
    const STATE_VERSION: u16 = 1;

    const TIME_VALUE_REFERENCE: u32 = 99;

    fn guid() -> &'static str {
        "{lag-test}"
    }
    fn kind_of(vr: u32) -> Option<fmi::model::Kind> {
        [VR_X, VR_U, VR_TAU].contains(&vr).then_some(fmi::model::Kind::Real)
    }
    fn new() -> Self {
        Lag {
            x: 0.0,
            u: 0.0,
            tau_lag: 1.0,
            t: 0.0,
            initialized: false,
        }
    }
    fn setup_experiment(&mut self, _tolerance: Option<f64>, start: f64) -> Result<(), String> {
        self.t = start;
        Ok(())
    }
    fn enter_initialization(&mut self) -> Result<(), String> {
        Ok(())
    }
    fn exit_initialization(&mut self) -> Result<(), String> {
        self.initialized = true;
        Ok(())
    }
    fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), String> {
        for (o, vr) in out.iter_mut().zip(vrs) {
            *o = match *vr {
                VR_X => self.x,
                VR_U => self.u,
                VR_TAU => self.tau_lag,
                _ => return Err(format!("unknown value reference {vr}")),
            };
        }
        Ok(())
    }
    fn get_integer(&mut self, vrs: &[u32], _: &mut [i32]) -> Result<(), String> {
        vrs.first()
            .map_or(Ok(()), |vr| Err(format!("unknown value reference {vr}")))
    }
    fn get_boolean(&mut self, vrs: &[u32], _: &mut dyn FnMut(usize, bool)) -> Result<(), String> {
        vrs.first()
            .map_or(Ok(()), |vr| Err(format!("unknown value reference {vr}")))
    }
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), String> {
        let mut next = self.clone();
        for (vr, v) in vrs.iter().zip(values) {
            match *vr {
                VR_U => next.u = *v,
                VR_TAU if !self.initialized && *v > 0.0 => next.tau_lag = *v,
                VR_TAU => return Err("tau_lag is fixed and > 0".into()),
                _ => return Err(format!("value reference {vr} cannot be set")),
            }
        }
        *self = next;
        Ok(())
    }
    fn set_integer(&mut self, vrs: &[u32], _: &[i32]) -> Result<(), String> {
        vrs.first()
            .map_or(Ok(()), |vr| Err(format!("unknown value reference {vr}")))
    }
    fn set_boolean(&mut self, vrs: &[u32], _: &dyn Fn(usize) -> bool) -> Result<(), String> {
        vrs.first()
            .map_or(Ok(()), |vr| Err(format!("unknown value reference {vr}")))
    }
    fn do_step(&mut self, t: f64, h: f64, log: &StepLog) -> StepOutcome<String> {
        if t != self.t || h.is_nan() || h <= 0.0 {
            return StepOutcome::Error(format!("step {t} + {h} from {}", self.t));
        }
        self.x = self.u + (self.x - self.u) * (-h / self.tau_lag).exp();
        self.t += h;
        if (log.enabled)("logStep") {
            (log.log)("logStep", &format!("t = {}", self.t));
        }
        StepOutcome::Ok
    }
    fn last_successful_time(&self) -> f64 {
        self.t
    }
    fn terminated(&self) -> bool {
        false
    }
    fn fixed_parameter_changes(&self, other: &Self) -> Vec<String> {
        if self.tau_lag == other.tau_lag {
            vec![]
        } else {
            vec![format!("tau_lag: {} -> {}", self.tau_lag, other.tau_lag)]
        }
    }
    fn write_state(&self, out: &mut Vec<u8>) {
        for v in [self.x, self.u, self.tau_lag, self.t] {
            out.extend_from_slice(&v.to_le_bytes());
        }
        out.push(u8::from(self.initialized));
    }
    fn read_state(payload: &[u8], saved_in: SavedIn) -> Result<Self, String> {
        if payload.len() != 33 {
            return Err(format!("{} bytes, 33 expected", payload.len()));
        }
        let f = |k: usize| f64::from_le_bytes(payload[8 * k..8 * k + 8].try_into().unwrap());
        let lag = Lag {
            x: f(0),
            u: f(1),
            tau_lag: f(2),
            t: f(3),
            initialized: payload[32] == 1,
        };
        if lag.initialized != saved_in.initialized() || lag.tau_lag.is_nan() || lag.tau_lag <= 0.0 {
            return Err("inconsistent state".into());
        }
        Ok(lag)
    }
}

fmi::register_fmu!(Lag);

fn instantiate() -> fmi2Component {
    let guid = CString::new(Lag::guid()).unwrap();
    let callbacks = Box::leak(Box::new(fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    }));
    // SAFETY: valid strings; a callback struct that lives for the rest of the test process.
    unsafe { fmi2Instantiate(c"lag".as_ptr(), 1, guid.as_ptr(), c"".as_ptr(), callbacks, 0, 0) }
}

fn get(c: fmi2Component, vr: u32) -> f64 {
    let mut v = f64::NAN;
    // SAFETY: arrays of one element.
    assert_eq!(unsafe { fmi2GetReal(c, &vr, 1, &mut v) }, 0);
    v
}

#[test]
fn the_layer_runs_a_model_it_knows_nothing_of() {
    let c = instantiate();
    assert!(!c.is_null());
    // The state machine is the layer's: a step before initialization is refused.
    assert_eq!(fmi2DoStep(c, 0.0, 0.1, 1), 3);
    assert_eq!(fmi2Reset(c), 0);
    // SAFETY: one-element arrays.
    assert_eq!(unsafe { fmi2SetReal(c, &VR_TAU, 1, &0.5) }, 0);
    assert_eq!(fmi2EnterInitializationMode(c), 0);
    assert_eq!(fmi2ExitInitializationMode(c), 0);
    // SAFETY: as above.
    assert_eq!(unsafe { fmi2SetReal(c, &VR_U, 1, &2.0) }, 0);
    // A fixed parameter after initialization: the model refuses, the layer goes to Error.
    // SAFETY: as above.
    assert_eq!(unsafe { fmi2SetReal(c, &VR_TAU, 1, &1.0) }, 3);
    assert_eq!(fmi2DoStep(c, 0.0, 0.1, 1), 3, "Error state: only recovery calls");
    assert_eq!(fmi2Reset(c), 0);
    // SAFETY: as above.
    unsafe {
        assert_eq!(fmi2SetReal(c, &VR_TAU, 1, &0.5), 0);
        assert_eq!(fmi2EnterInitializationMode(c), 0);
        assert_eq!(fmi2ExitInitializationMode(c), 0);
        assert_eq!(fmi2SetReal(c, &VR_U, 1, &2.0), 0);
    }
    let mut t = 0.0;
    for _ in 0..10 {
        assert_eq!(fmi2DoStep(c, t, 0.1, 1), 0);
        t += 0.1;
    }
    let x = get(c, VR_X);
    let exact = 2.0 * (1.0 - (-t / 0.5).exp());
    assert!((x - exact).abs() < 1e-14, "{x} vs {exact}");

    // FMU states and their bytes, framed by the layer around the model's payload.
    let mut s: fmi2FMUstate = std::ptr::null_mut();
    let mut size = 0usize;
    // SAFETY: a writable slot and size.
    unsafe {
        assert_eq!(fmi2GetFMUstate(c, &mut s), 0);
        assert_eq!(fmi2SerializedFMUstateSize(c, s, &mut size), 0);
    }
    assert_eq!(size, 20 + 33 + 8, "header, payload, checksum");
    let mut bytes = vec![0u8; size];
    // SAFETY: `size` writable bytes.
    let serialized = unsafe { fmi2SerializeFMUstate(c, s, bytes.as_mut_ptr().cast(), size) };
    assert_eq!(serialized, 0);
    assert_eq!(&bytes[..8], b"LAGTEST\0");
    assert_eq!(fmi2DoStep(c, t, 0.5, 1), 0);
    let mut t: fmi2FMUstate = std::ptr::null_mut();
    // SAFETY: `size` readable bytes and a writable slot.
    unsafe {
        assert_eq!(fmi2DeSerializeFMUstate(c, bytes.as_ptr().cast(), size, &mut t), 0);
        assert_eq!(fmi2SetFMUstate(c, t), 0);
    }
    assert_eq!(get(c, VR_X), x, "back where it was saved");
    assert_eq!(fmu_states_of(c), 2);
    // SAFETY: the live instance, freed once; it frees both states.
    unsafe { fmi2FreeInstance(c) };
    assert_eq!(fmu_states_of(c), 0);
}
