//! The 34 `fmi2*` exports of the Co-Simulation API. This file and `capi.rs` are the only
//! places with `unsafe`: they turn C pointers into Rust references and slices, and every
//! export runs inside a panic boundary so that no panic crosses `extern "C"`.
//!
//! The C type names below mirror the FMI 2.0 typedefs; the generated header declares them
//! itself unless the official headers were included first (see `cbindgen.toml`).

#![allow(non_camel_case_types, non_snake_case, clippy::missing_safety_doc)]

use super::instance::{Instance, LogSink, Status, StatusKind, StatusValue};
use super::state::Snapshot;
use super::xml::guid;
use std::ffi::{CStr, CString, c_char, c_int, c_uint, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::ptr::NonNull;

pub type fmi2Component = *mut c_void;
pub type fmi2ComponentEnvironment = *mut c_void;
pub type fmi2FMUstate = *mut c_void;
pub type fmi2ValueReference = c_uint;
pub type fmi2Real = f64;
pub type fmi2Integer = c_int;
pub type fmi2Boolean = c_int;
pub type fmi2Char = c_char;
pub type fmi2String = *const fmi2Char;
pub type fmi2Byte = c_char;
pub type fmi2Status = c_int;
pub type fmi2Type = c_int;
pub type fmi2StatusKind = c_int;

pub type fmi2CallbackLogger =
    Option<unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...)>;
pub type fmi2CallbackAllocateMemory = Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>;
pub type fmi2CallbackFreeMemory = Option<unsafe extern "C" fn(*mut c_void)>;
pub type fmi2StepFinished = Option<unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2Status)>;

#[repr(C)]
pub struct fmi2CallbackFunctions {
    pub logger: fmi2CallbackLogger,
    pub allocateMemory: fmi2CallbackAllocateMemory,
    pub freeMemory: fmi2CallbackFreeMemory,
    pub stepFinished: fmi2StepFinished,
    pub componentEnvironment: fmi2ComponentEnvironment,
}

const FMI2_TRUE: fmi2Boolean = 1;
const FMI2_FALSE: fmi2Boolean = 0;
const FMI2_CO_SIMULATION: fmi2Type = 1;
const ERROR: fmi2Status = Status::Error as fmi2Status;

/// The importer's logger. Messages are passed as the format with every '%' doubled, so
/// that no part of a message can be read as a conversion.
struct CLogger {
    logger: unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...),
    env: fmi2ComponentEnvironment,
    name: CString,
}

// SAFETY: the FMI standard requires the component environment to remain valid for the
// instance's lifetime, and calls on one instance are serialized by the importer; the
// logger is only called from the thread making the current call.
unsafe impl Send for CLogger {}

fn c_text(s: &str) -> CString {
    CString::new(s.replace('\0', " ")).unwrap_or_default()
}

impl CLogger {
    fn emit(&self, status: Status, category: &str, message: &str) {
        let cat = c_text(category);
        // The message is the format itself, with '%' escaped: importers that printf their
        // callback arguments and importers that show the string as it is both see the text.
        let msg = c_text(&message.replace('%', "%%"));
        // SAFETY: the logger and environment come from the importer's callback struct
        // (valid for the instance's lifetime); both strings are NUL-terminated CStrings that
        // outlive the call; the format holds no conversion, so no variadic argument is read.
        unsafe {
            (self.logger)(
                self.env,
                self.name.as_ptr(),
                status as fmi2Status,
                cat.as_ptr(),
                msg.as_ptr(),
            );
        }
    }

    fn sink(self) -> LogSink {
        Box::new(move |status, category, message| self.emit(status, category, message))
    }
}

fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "panic".to_string())
}

/// Runs `f` on the instance behind `c` inside a panic boundary. A null component is
/// refused with fmi2Error (there is no instance to log to); a panic becomes fmi2Fatal.
fn guarded(c: fmi2Component, func: &str, f: impl FnOnce(&mut Instance) -> Status) -> fmi2Status {
    let Some(ptr) = NonNull::new(c.cast::<Instance>()) else {
        return ERROR;
    };
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: a non-null component is a pointer returned by fmi2Instantiate
        // (Box::into_raw) and not yet freed; FMI forbids concurrent calls on one instance,
        // so this is the only live reference.
        let inst = unsafe { &mut *ptr.as_ptr() };
        f(inst)
    }));
    match result {
        Ok(s) => s as fmi2Status,
        Err(p) => {
            let msg = panic_text(p.as_ref());
            catch_unwind(AssertUnwindSafe(|| {
                // SAFETY: as above; the borrow taken inside the unwound closure has ended.
                let inst = unsafe { &mut *ptr.as_ptr() };
                inst.fatal(func, &msg)
            }))
            .unwrap_or(Status::Fatal) as fmi2Status
        }
    }
}

/// Borrows `n` elements at `p`; a null pointer is only allowed for `n == 0`.
///
/// # Safety
/// A non-null `p` must point to `n` readable elements that stay valid during the call.
unsafe fn slice_in<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: guaranteed by the caller (the FMI contract for array arguments).
        Some(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

/// Mutable counterpart of [`slice_in`].
///
/// # Safety
/// A non-null `p` must point to `n` writable elements that stay valid during the call.
unsafe fn slice_out<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: guaranteed by the caller (the FMI contract for array arguments).
        Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

/// # Safety
/// A non-null `s` must be a NUL-terminated string valid during the call.
unsafe fn text<'a>(s: fmi2String) -> Option<&'a str> {
    if s.is_null() {
        return None;
    }
    // SAFETY: guaranteed by the caller.
    unsafe { CStr::from_ptr(s) }.to_str().ok()
}

macro_rules! need {
    ($inst:ident, $func:expr, $opt:expr, $what:literal) => {
        match $opt {
            Some(v) => v,
            None => return $inst.bad_argument($func, concat!($what, " is a null pointer")),
        }
    };
}

// ---------------------------------------------------------------- common functions

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    let _ = (fmuResourceLocation, visible);
    let made = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: a non-null callback struct is provided by the importer and valid for the
        // instance's lifetime (FMI 2.0, fmi2Instantiate).
        let callbacks = unsafe { functions.as_ref() }?;
        // SAFETY: FMI strings are NUL-terminated and valid during the call.
        let name = unsafe { text(instanceName) };
        let sink = callbacks.logger.map(|logger| {
            CLogger {
                logger,
                env: callbacks.componentEnvironment,
                name: c_text(name.unwrap_or("")),
            }
            .sink()
        });
        let early_error = |msg: &str| {
            if let Some(s) = &sink {
                s(Status::Error, "logStatusError", &format!("fmi2Instantiate: {msg}"));
            }
        };
        let Some(name) = name else {
            early_error("instanceName is null or not UTF-8");
            return None;
        };
        if fmuType != FMI2_CO_SIMULATION {
            early_error(&format!("fmuType {fmuType}: this FMU supports Co-Simulation (1) only"));
            return None;
        }
        // SAFETY: as above.
        match unsafe { text(fmuGUID) } {
            Some(g) if g == guid() => {}
            Some(g) => {
                early_error(&format!("GUID {g} does not match this binary's {}", guid()));
                return None;
            }
            None => {
                early_error("fmuGUID is null");
                return None;
            }
        }
        let inst = Instance::new(name, sink, loggingOn != FMI2_FALSE);
        Some(Box::into_raw(Box::new(inst)).cast::<c_void>())
    }));
    made.ok().flatten().unwrap_or(std::ptr::null_mut())
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    if c.is_null() {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: `c` came from Box::into_raw in fmi2Instantiate and is freed only here.
        drop(unsafe { Box::from_raw(c.cast::<Instance>()) });
    }));
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    const F: &str = "fmi2SetDebugLogging";
    guarded(c, F, |inst| {
        // SAFETY: FMI array argument of nCategories strings.
        let cats = need!(inst, F, unsafe { slice_in(categories, nCategories) }, "categories");
        let mut names = Vec::with_capacity(cats.len());
        for &p in cats {
            // SAFETY: each element is a NUL-terminated string valid during the call.
            names.push(need!(inst, F, unsafe { text(p) }, "a category name (or not UTF-8)"));
        }
        inst.set_debug_logging(loggingOn != FMI2_FALSE, &names)
    })
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    toleranceDefined: fmi2Boolean,
    tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    guarded(c, "fmi2SetupExperiment", |inst| {
        let tol = (toleranceDefined != FMI2_FALSE).then_some(tolerance);
        let stop = (stopTimeDefined != FMI2_FALSE).then_some(stopTime);
        inst.setup_experiment(tol, startTime, stop)
    })
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    guarded(c, "fmi2EnterInitializationMode", |inst| {
        inst.enter_initialization_mode()
    })
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    guarded(c, "fmi2ExitInitializationMode", |inst| inst.exit_initialization_mode())
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    guarded(c, "fmi2Terminate", |inst| inst.terminate())
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    guarded(c, "fmi2Reset", |inst| inst.reset())
}

// ---------------------------------------------------------------- getters and setters

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2GetReal";
    guarded(c, F, |inst| {
        // SAFETY: FMI array arguments of nvr elements.
        let vrs = need!(inst, F, unsafe { slice_in(vr, nvr) }, "vr");
        // SAFETY: as above.
        let out = need!(inst, F, unsafe { slice_out(value, nvr) }, "value");
        inst.get_real(vrs, out)
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    const F: &str = "fmi2GetInteger";
    guarded(c, F, |inst| {
        // SAFETY: FMI array arguments of nvr elements.
        let vrs = need!(inst, F, unsafe { slice_in(vr, nvr) }, "vr");
        // SAFETY: as above.
        let out = need!(inst, F, unsafe { slice_out(value, nvr) }, "value");
        inst.get_integer(vrs, out)
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    const F: &str = "fmi2GetBoolean";
    guarded(c, F, |inst| {
        // SAFETY: FMI array arguments of nvr elements.
        let vrs = need!(inst, F, unsafe { slice_in(vr, nvr) }, "vr");
        // SAFETY: as above.
        let out = need!(inst, F, unsafe { slice_out(value, nvr) }, "value");
        let mut tmp = vec![false; nvr];
        let s = inst.get_boolean(vrs, &mut tmp);
        if s == Status::Ok {
            for (o, b) in out.iter_mut().zip(tmp) {
                *o = if b { FMI2_TRUE } else { FMI2_FALSE };
            }
        }
        s
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    const F: &str = "fmi2GetString";
    guarded(c, F, |inst| {
        // SAFETY: FMI array arguments of nvr elements.
        let vrs = need!(inst, F, unsafe { slice_in(vr, nvr) }, "vr");
        // SAFETY: as above.
        let _out = need!(inst, F, unsafe { slice_out(value, nvr) }, "value");
        inst.get_string(vrs)
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2SetReal";
    guarded(c, F, |inst| {
        // SAFETY: FMI array arguments of nvr elements.
        let vrs = need!(inst, F, unsafe { slice_in(vr, nvr) }, "vr");
        // SAFETY: as above.
        let vals = need!(inst, F, unsafe { slice_in(value, nvr) }, "value");
        inst.set_real(vrs, vals)
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    const F: &str = "fmi2SetInteger";
    guarded(c, F, |inst| {
        // SAFETY: FMI array arguments of nvr elements.
        let vrs = need!(inst, F, unsafe { slice_in(vr, nvr) }, "vr");
        // SAFETY: as above.
        let vals = need!(inst, F, unsafe { slice_in(value, nvr) }, "value");
        inst.set_integer(vrs, vals)
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    const F: &str = "fmi2SetBoolean";
    guarded(c, F, |inst| {
        // SAFETY: FMI array arguments of nvr elements.
        let vrs = need!(inst, F, unsafe { slice_in(vr, nvr) }, "vr");
        // SAFETY: as above.
        let vals = need!(inst, F, unsafe { slice_in(value, nvr) }, "value");
        let bools: Vec<bool> = vals.iter().map(|v| *v != FMI2_FALSE).collect();
        inst.set_boolean(vrs, &bools)
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    const F: &str = "fmi2SetString";
    guarded(c, F, |inst| {
        // SAFETY: FMI array arguments of nvr elements.
        let vrs = need!(inst, F, unsafe { slice_in(vr, nvr) }, "vr");
        // SAFETY: as above.
        let _vals = need!(inst, F, unsafe { slice_in(value, nvr) }, "value");
        inst.set_string(vrs)
    })
}

// ---------------------------------------------------------------- FMU states

/// Tags a boxed snapshot so that a pointer of another kind is recognised and refused.
struct FmuStateBox {
    tag: u64,
    snap: Snapshot,
}

const STATE_TAG: u64 = 0x5752_4d47_4541_5253;

/// # Safety
/// A non-null `s` must be a state from fmi2GetFMUstate/fmi2DeSerializeFMUstate not yet freed.
unsafe fn state_ref<'a>(s: fmi2FMUstate) -> Option<&'a mut FmuStateBox> {
    // SAFETY: guaranteed by the caller.
    let b = unsafe { s.cast::<FmuStateBox>().as_mut() }?;
    (b.tag == STATE_TAG).then_some(b)
}

fn boxed_state(snap: Snapshot) -> fmi2FMUstate {
    Box::into_raw(Box::new(FmuStateBox { tag: STATE_TAG, snap })).cast()
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    const F: &str = "fmi2GetFMUstate";
    guarded(c, F, |inst| {
        // SAFETY: the importer passes a valid fmi2FMUstate* (FMI 2.0).
        let slot = need!(inst, F, unsafe { FMUstate.as_mut() }, "FMUstate");
        let snap = match inst.get_fmu_state() {
            Ok(s) => *s,
            Err(e) => return e,
        };
        if slot.is_null() {
            *slot = boxed_state(snap);
        } else {
            // SAFETY: a non-null *FMUstate must be a state this FMU returned earlier.
            match unsafe { state_ref(*slot) } {
                Some(b) => b.snap = snap,
                None => return inst.bad_argument(F, "*FMUstate is not an FMU state of this FMU"),
            }
        }
        Status::Ok
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    const F: &str = "fmi2SetFMUstate";
    guarded(c, F, |inst| {
        // SAFETY: the importer passes a state obtained from this FMU and not yet freed.
        match unsafe { state_ref(FMUstate) } {
            Some(b) => inst.set_fmu_state(&b.snap),
            None => inst.bad_argument(F, "FMUstate is null or not an FMU state of this FMU"),
        }
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    const F: &str = "fmi2FreeFMUstate";
    guarded(c, F, |inst| {
        if let Err(e) = inst.check_fmu_state_call(F) {
            return e;
        }
        // SAFETY: the importer passes a valid fmi2FMUstate*.
        let slot = need!(inst, F, unsafe { FMUstate.as_mut() }, "FMUstate");
        if slot.is_null() {
            return Status::Ok;
        }
        // SAFETY: a non-null state came from this FMU and is freed only here.
        if unsafe { state_ref(*slot) }.is_none() {
            return inst.bad_argument(F, "*FMUstate is not an FMU state of this FMU");
        }
        // SAFETY: checked above; Box::into_raw in `boxed_state` made it.
        drop(unsafe { Box::from_raw(slot.cast::<FmuStateBox>()) });
        *slot = std::ptr::null_mut();
        Status::Ok
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    const F: &str = "fmi2SerializedFMUstateSize";
    guarded(c, F, |inst| {
        if let Err(e) = inst.check_fmu_state_call(F) {
            return e;
        }
        // SAFETY: the importer passes a valid size_t*.
        let size = need!(inst, F, unsafe { size.as_mut() }, "size");
        // SAFETY: a state from this FMU, not yet freed.
        let Some(b) = (unsafe { state_ref(FMUstate) }) else {
            return inst.bad_argument(F, "FMUstate is null or not an FMU state of this FMU");
        };
        *size = Instance::serialize(&b.snap).len();
        Status::Ok
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    const F: &str = "fmi2SerializeFMUstate";
    guarded(c, F, |inst| {
        if let Err(e) = inst.check_fmu_state_call(F) {
            return e;
        }
        // SAFETY: a state from this FMU, not yet freed.
        let Some(b) = (unsafe { state_ref(FMUstate) }) else {
            return inst.bad_argument(F, "FMUstate is null or not an FMU state of this FMU");
        };
        let bytes = Instance::serialize(&b.snap);
        if size != bytes.len() {
            let msg = format!("size {size} differs from fmi2SerializedFMUstateSize's {}", bytes.len());
            return inst.bad_argument(F, &msg);
        }
        // SAFETY: the importer provides `size` writable bytes.
        let out = need!(
            inst,
            F,
            unsafe { slice_out(serializedState.cast::<u8>(), size) },
            "serializedState"
        );
        out.copy_from_slice(&bytes);
        Status::Ok
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    const F: &str = "fmi2DeSerializeFMUstate";
    guarded(c, F, |inst| {
        // SAFETY: the importer provides `size` readable bytes.
        let bytes = need!(
            inst,
            F,
            unsafe { slice_in(serializedState.cast::<u8>(), size) },
            "serializedState"
        );
        // SAFETY: the importer passes a valid fmi2FMUstate*.
        let slot = need!(inst, F, unsafe { FMUstate.as_mut() }, "FMUstate");
        match inst.deserialize(bytes) {
            Ok(snap) => {
                if !slot.is_null() {
                    // SAFETY: a non-null *FMUstate must be a state from this FMU; reuse it.
                    if let Some(b) = unsafe { state_ref(*slot) } {
                        b.snap = *snap;
                        return Status::Ok;
                    }
                }
                *slot = boxed_state(*snap);
                Status::Ok
            }
            Err(e) => e,
        }
    })
}

// ---------------------------------------------------------------- not provided

const NO_DERIVATIVES: &str =
    "not provided: this FMU declares providesDirectionalDerivative=\"false\" and maxOutputDerivativeOrder=\"0\"";

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    vUnknown_ref: *const fmi2ValueReference,
    nUnknown: usize,
    vKnown_ref: *const fmi2ValueReference,
    nKnown: usize,
    dvKnown: *const fmi2Real,
    dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    let _ = (vUnknown_ref, nUnknown, vKnown_ref, nKnown, dvKnown, dvUnknown);
    guarded(c, "fmi2GetDirectionalDerivative", |inst| {
        inst.unsupported("fmi2GetDirectionalDerivative", NO_DERIVATIVES)
    })
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    let _ = (vr, nvr, order, value);
    guarded(c, "fmi2SetRealInputDerivatives", |inst| {
        inst.unsupported(
            "fmi2SetRealInputDerivatives",
            "not provided: canInterpolateInputs=\"false\", inputs are held constant over a step",
        )
    })
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *mut fmi2Real,
) -> fmi2Status {
    let _ = (vr, nvr, order, value);
    guarded(c, "fmi2GetRealOutputDerivatives", |inst| {
        inst.unsupported("fmi2GetRealOutputDerivatives", NO_DERIVATIVES)
    })
}

// ---------------------------------------------------------------- stepping and status

#[unsafe(no_mangle)]
pub extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    let _ = noSetFMUStatePriorToCurrentPoint;
    guarded(c, "fmi2DoStep", |inst| {
        inst.do_step(currentCommunicationPoint, communicationStepSize)
    })
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    guarded(c, "fmi2CancelStep", |inst| {
        inst.unsupported(
            "fmi2CancelStep",
            "not provided: fmi2DoStep is synchronous (canRunAsynchronuously=\"false\"), so no step is ever in progress",
        )
    })
}

fn status_query(
    c: fmi2Component,
    func: &'static str,
    kind: fmi2StatusKind,
    write: impl FnOnce(&mut Instance, StatusValue) -> Status,
) -> fmi2Status {
    guarded(c, func, |inst| {
        let Some(k) = StatusKind::from_code(kind) else {
            return inst.bad_argument(func, &format!("unknown fmi2StatusKind {kind}"));
        };
        match inst.get_status(func, k) {
            Ok(v) => write(inst, v),
            Err(e) => e,
        }
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Status) -> fmi2Status {
    const F: &str = "fmi2GetStatus";
    status_query(c, F, s, |inst, v| {
        // SAFETY: the importer passes a valid fmi2Status*.
        let out = need!(inst, F, unsafe { value.as_mut() }, "value");
        match v {
            StatusValue::Status(st) => {
                *out = st as fmi2Status;
                Status::Ok
            }
            _ => inst.bad_argument(F, "this status kind is not an fmi2Status (use the matching getter)"),
        }
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status {
    const F: &str = "fmi2GetRealStatus";
    status_query(c, F, s, |inst, v| {
        // SAFETY: the importer passes a valid fmi2Real*.
        let out = need!(inst, F, unsafe { value.as_mut() }, "value");
        match v {
            StatusValue::Real(t) => {
                *out = t;
                Status::Ok
            }
            _ => inst.bad_argument(F, "only fmi2LastSuccessfulTime is a Real status"),
        }
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    const F: &str = "fmi2GetIntegerStatus";
    let _ = value;
    status_query(c, F, s, |inst, _| {
        inst.bad_argument(F, "there are no Integer statuses in FMI 2.0")
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    const F: &str = "fmi2GetBooleanStatus";
    status_query(c, F, s, |inst, v| {
        // SAFETY: the importer passes a valid fmi2Boolean*.
        let out = need!(inst, F, unsafe { value.as_mut() }, "value");
        match v {
            StatusValue::Boolean(b) => {
                *out = if b { FMI2_TRUE } else { FMI2_FALSE };
                Status::Ok
            }
            _ => inst.bad_argument(F, "only fmi2Terminated is a Boolean status"),
        }
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    const F: &str = "fmi2GetStringStatus";
    let _ = value;
    status_query(c, F, s, |inst, _| {
        inst.bad_argument(
            F,
            "only fmi2PendingStatus is a String status, and no step is ever pending",
        )
    })
}
