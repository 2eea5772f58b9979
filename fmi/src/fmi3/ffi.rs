//! The exports of `fmi3Functions.h` (FMI 3.0), all of them, for the model the FMU's crate
//! registers with [`register_fmu!`](crate::register_fmu): FMI 3.0 Co-Simulation and Model
//! Exchange over the same instances as FMI 2.0 (`Instance<M, Fmi3>`, `Instance<M, Fmi3Me>`),
//! behind a registry of their own.
//!
//! As in FMI 2.0's `ffi.rs`: every call on an instance goes through `guarded` (a live
//! instance of this API, the call sequence checked before any argument, the panic
//! boundary); null pointers and bad sizes are refused with fmi3Error and a logged message;
//! a function for a capability this FMU lacks (Scheduled Execution, clocks, Co-Simulation's
//! event mode, configuration mode, derivatives; Model Exchange's functions on a
//! Co-Simulation instance) returns fmi3Error with the reason. Every variable is a scalar, so each getter and setter needs `nValues`
//! equal to `nValueReferences`.
//!
//! The C type names mirror the FMI 3.0 typedefs. cbindgen:ignore (the generated header
//! declares the native and FMI 2.0 APIs; FMI 3.0 importers use the standard's headers).

#![allow(unsafe_code)]
#![allow(non_camel_case_types, non_snake_case)]

use super::Fmi3;
use crate::ffi_toolkit::{catch, inject_fault, slice_in, slice_out, text};
use crate::fmi2::ffi::{Fmu, c_text};
use crate::instance::{Component, Func, LogSink, Standard, Status};
use crate::registry::{NotOurs, Registry, State};
use crate::state_machine::{ClockFunc, MeFunc, OtherType};
use std::ffi::c_char;

/// The C types of FMI 3.0 (`fmi3PlatformTypes.h`, `fmi3FunctionTypes.h`), as this layer
/// declares them (re-exported by [`register_fmu!`](crate::register_fmu) beside the exports).
pub mod types {
    #![allow(non_camel_case_types, missing_docs)]
    use std::ffi::{c_char, c_int, c_void};

    pub type fmi3Instance = *mut c_void;
    pub type fmi3InstanceEnvironment = *mut c_void;
    pub type fmi3FMUState = *mut c_void;
    pub type fmi3ValueReference = u32;
    pub type fmi3Float32 = f32;
    pub type fmi3Float64 = f64;
    pub type fmi3Int8 = i8;
    pub type fmi3UInt8 = u8;
    pub type fmi3Int16 = i16;
    pub type fmi3UInt16 = u16;
    pub type fmi3Int32 = i32;
    pub type fmi3UInt32 = u32;
    pub type fmi3Int64 = i64;
    pub type fmi3UInt64 = u64;
    pub type fmi3Boolean = bool;
    pub type fmi3Char = c_char;
    pub type fmi3String = *const fmi3Char;
    pub type fmi3Byte = u8;
    pub type fmi3Binary = *const fmi3Byte;
    pub type fmi3Clock = bool;
    pub type fmi3Status = c_int;
    pub type fmi3DependencyKind = c_int;
    pub type fmi3IntervalQualifier = c_int;

    pub type fmi3LogMessageCallback =
        Option<unsafe extern "C" fn(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String)>;
    pub type fmi3IntermediateUpdateCallback =
        Option<unsafe extern "C" fn(fmi3InstanceEnvironment, f64, bool, bool, bool, bool, *mut bool, *mut f64)>;
    pub type fmi3ClockUpdateCallback = Option<unsafe extern "C" fn(fmi3InstanceEnvironment)>;
    pub type fmi3LockPreemptionCallback = Option<unsafe extern "C" fn()>;
    pub type fmi3UnlockPreemptionCallback = Option<unsafe extern "C" fn()>;
}
pub use types::*;

/// The FMI 3.0 instances and FMU states (FMI 2.0's are another registry).
static REGISTRY: Registry = Registry::new();

/// How many FMU states made by `instance` are alive (none once it is freed).
pub fn fmu_states_of(instance: fmi3Instance) -> usize {
    REGISTRY.states_of(instance)
}

fn guarded(instance: fmi3Instance, func: Func, f: impl FnOnce(&mut dyn Component) -> Status) -> fmi3Status {
    REGISTRY.guarded::<Fmi3>(instance, func, f) as fmi3Status
}

macro_rules! need {
    ($inst:ident, $func:expr, $opt:expr, $what:literal) => {
        match $opt {
            Some(v) => v,
            None => return $inst.bad_argument(Fmi3::name($func), concat!($what, " is a null pointer")),
        }
    };
}

/// The importer's logMessage callback.
struct CLogger {
    log: unsafe extern "C" fn(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String),
    env: fmi3InstanceEnvironment,
}

// SAFETY: the FMI standard requires the instance environment to remain valid for the
// instance's lifetime, and calls on one instance are serialized by the importer; the
// callback is only called from the thread making the current call.
unsafe impl Send for CLogger {}

impl CLogger {
    fn emit(&self, status: Status, category: &str, message: &str) {
        let (cat, msg) = (c_text(category), c_text(message));
        // SAFETY: the callback and environment come from fmi3Instantiate* (valid for the
        // instance's lifetime); both strings are NUL-terminated and outlive the call.
        unsafe { (self.log)(self.env, status as fmi3Status, cat.as_ptr(), msg.as_ptr()) }
    }

    fn sink(self) -> LogSink {
        Box::new(move |status, category, message| self.emit(status, category, message))
    }
}

// ---------------------------------------------------------------- instances

/// "3.0".
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

/// What every fmi3Instantiate* checks: the name and the token (`Err`: the reason, for the
/// caller to log).
///
/// # Safety
/// Both strings NULL or NUL-terminated.
unsafe fn checked_name<'a>(fmu: &Fmu, name: fmi3String, token: fmi3String) -> Result<&'a str, String> {
    let guid = (fmu.guid)();
    // SAFETY: FMI strings are NUL-terminated and valid during the call.
    let Some(name) = (unsafe { text(name) }) else {
        return Err("instanceName is null or not UTF-8".into());
    };
    // SAFETY: as above.
    match unsafe { text(token) } {
        Some(t) if t == guid => Ok(name),
        Some(t) => Err(format!("instantiationToken {t} does not match this binary's {guid}")),
        None => Err("instantiationToken is null".into()),
    }
}

fn sink_of(log: fmi3LogMessageCallback, env: fmi3InstanceEnvironment) -> Option<LogSink> {
    log.map(|log| CLogger { log, env }.sink())
}

fn refuse(sink: &Option<LogSink>, func: &str, why: &str) -> fmi3Instance {
    if let Some(s) = sink {
        s(Status::Error, "logStatusError", &format!("{func}: {why}"));
    }
    std::ptr::null_mut()
}

/// A Co-Simulation instance, or NULL with a logged reason. This FMU has no event mode and
/// no intermediate update: `eventModeUsed` must be false and no intermediate variables may
/// be required; `earlyReturnAllowed` is accepted (a step never returns early).
///
/// # Safety
/// Strings NULL or NUL-terminated; `requiredIntermediateVariables` NULL or `n` value
/// references; `logMessage` NULL or a function of the FMI type, valid with
/// `instanceEnvironment` for the instance's lifetime.
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    fmu: &'static Fmu,
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    eventModeUsed: fmi3Boolean,
    earlyReturnAllowed: fmi3Boolean,
    requiredIntermediateVariables: *const fmi3ValueReference,
    nRequiredIntermediateVariables: usize,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    intermediateUpdate: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    const NAME: &str = "fmi3InstantiateCoSimulation";
    let _ = (
        resourcePath,
        visible,
        earlyReturnAllowed,
        requiredIntermediateVariables,
        intermediateUpdate,
    );
    // SAFETY: the caller's strings and callback.
    unsafe {
        instantiate(
            fmu,
            NAME,
            (instanceName, instantiationToken),
            (instanceEnvironment, logMessage),
            |name, sink| {
                if eventModeUsed {
                    return Err((sink, "eventModeUsed: this FMU declares hasEventMode=\"false\""));
                }
                if nRequiredIntermediateVariables != 0 {
                    let why = "requiredIntermediateVariables: this FMU declares providesIntermediateUpdate=\"false\"";
                    return Err((sink, why));
                }
                Ok((fmu.instantiate3)(name, sink, loggingOn))
            },
        )
    }
}

/// What every fmi3Instantiate* does around `make`: the panic boundary, the logger, the name
/// and token checks, the registry. `make` returns the instance, or the logger back with the
/// reason it refused (logged here).
///
/// # Safety
/// The strings NULL or NUL-terminated; the callback NULL or of the FMI type, valid with the
/// environment for the instance's lifetime.
unsafe fn instantiate(
    fmu: &'static Fmu,
    func: &str,
    (name, token): (fmi3String, fmi3String),
    (env, log): (fmi3InstanceEnvironment, fmi3LogMessageCallback),
    make: impl FnOnce(&str, Option<LogSink>) -> Result<Box<dyn Component>, (Option<LogSink>, &'static str)>,
) -> fmi3Instance {
    let made = catch(|| {
        inject_fault(func);
        let sink = sink_of(log, env);
        // SAFETY: the caller's strings.
        let name = match unsafe { checked_name(fmu, name, token) } {
            Ok(n) => n,
            Err(why) => return refuse(&sink, func, &why),
        };
        match make(name, sink) {
            Ok(inst) => REGISTRY.insert(inst),
            Err((sink, why)) => refuse(&sink, func, why),
        }
    });
    made.unwrap_or(std::ptr::null_mut())
}

/// A Model Exchange instance, or NULL with a logged reason.
///
/// # Safety
/// As [`fmi3InstantiateCoSimulation`].
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    fmu: &'static Fmu,
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
) -> fmi3Instance {
    let _ = (resourcePath, visible);
    // SAFETY: the caller's strings and callback.
    unsafe {
        instantiate(
            fmu,
            "fmi3InstantiateModelExchange",
            (instanceName, instantiationToken),
            (instanceEnvironment, logMessage),
            // The layer logs why a model has no Model Exchange interface.
            |name, sink| (fmu.instantiate3_me)(name, sink, loggingOn).map_err(|_| (None, "")),
        )
    }
}

/// Not provided: NULL, with the reason logged.
///
/// # Safety
/// As [`fmi3InstantiateCoSimulation`].
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    fmu: &'static Fmu,
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    clockUpdate: fmi3ClockUpdateCallback,
    lockPreemption: fmi3LockPreemptionCallback,
    unlockPreemption: fmi3UnlockPreemptionCallback,
) -> fmi3Instance {
    let _ = (fmu, instanceName, instantiationToken, resourcePath, visible, loggingOn);
    let _ = (clockUpdate, lockPreemption, unlockPreemption);
    let sink = sink_of(logMessage, instanceEnvironment);
    let why = "this FMU has no Scheduled Execution interface (no clocks, no model partitions)";
    catch(|| refuse(&sink, "fmi3InstantiateScheduledExecution", why)).unwrap_or(std::ptr::null_mut())
}

/// Frees an instance and every FMU state it still holds (NULL and unknown pointers are
/// ignored).
///
/// # Safety
/// `instance` NULL or from fmi3Instantiate*; no other call may run on it.
pub unsafe extern "C" fn fmi3FreeInstance(instance: fmi3Instance) {
    let _ = catch(|| REGISTRY.free(instance));
}

/// # Safety
/// `categories` NULL (with `nCategories` = 0) or `nCategories` pointers, each NULL or a
/// NUL-terminated string.
pub unsafe extern "C" fn fmi3SetDebugLogging(
    instance: fmi3Instance,
    loggingOn: fmi3Boolean,
    nCategories: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    const F: Func = Func::SetDebugLogging;
    guarded(instance, F, |inst| {
        // SAFETY: an FMI array of nCategories string pointers.
        let names = unsafe { slice_in(categories, nCategories) };
        let names = need!(inst, F, names, "categories");
        // SAFETY: each entry is NULL or a NUL-terminated string valid during the call.
        let name = |k: usize| unsafe { text(names[k]) };
        inst.set_debug_logging(loggingOn, nCategories, &name)
    })
}

// ---------------------------------------------------------------- the life cycle

/// The experiment's set-up (FMI 2.0's fmi2SetupExperiment) and Initialization Mode.
pub extern "C" fn fmi3EnterInitializationMode(
    instance: fmi3Instance,
    toleranceDefined: fmi3Boolean,
    tolerance: fmi3Float64,
    startTime: fmi3Float64,
    stopTimeDefined: fmi3Boolean,
    stopTime: fmi3Float64,
) -> fmi3Status {
    guarded(instance, Func::EnterInitializationMode, |inst| {
        let tolerance = toleranceDefined.then_some(tolerance);
        let stop = stopTimeDefined.then_some(stopTime);
        inst.enter_initialization_mode_with(tolerance, startTime, stop)
    })
}

/// Leaves Initialization Mode for Step Mode (no event mode).
pub extern "C" fn fmi3ExitInitializationMode(instance: fmi3Instance) -> fmi3Status {
    guarded(instance, Func::ExitInitializationMode, |inst| {
        inst.exit_initialization_mode()
    })
}

pub extern "C" fn fmi3Terminate(instance: fmi3Instance) -> fmi3Status {
    guarded(instance, Func::Terminate, |inst| inst.terminate())
}

pub extern "C" fn fmi3Reset(instance: fmi3Instance) -> fmi3Status {
    guarded(instance, Func::Reset, |inst| inst.reset())
}

// ---------------------------------------------------------------- getters and setters

/// A getter's arrays: `nValues` must be `nValueReferences` (every variable is a scalar), and
/// an array may be NULL only if it is empty.
///
/// # Safety
/// Each non-null array holds its count of elements (FMI's contract).
unsafe fn getter_arrays<'a, T>(
    inst: &mut dyn Component,
    f: Func,
    vrs: *const fmi3ValueReference,
    nvr: usize,
    values: *mut T,
    nvalues: usize,
) -> Result<(&'a [u32], &'a mut [T]), Status> {
    scalars(inst, f, nvr, nvalues)?;
    // SAFETY: as the caller guarantees.
    let vrs = unsafe { slice_in(vrs, nvr) }.ok_or_else(|| null(inst, f, "valueReferences"))?;
    // SAFETY: as the caller guarantees.
    let out = unsafe { slice_out(values, nvalues) }.ok_or_else(|| null(inst, f, "values"))?;
    Ok((vrs, out))
}

/// A setter's arrays, as [`getter_arrays`].
///
/// # Safety
/// As [`getter_arrays`].
unsafe fn setter_arrays<'a, T>(
    inst: &mut dyn Component,
    f: Func,
    vrs: *const fmi3ValueReference,
    nvr: usize,
    values: *const T,
    nvalues: usize,
) -> Result<(&'a [u32], &'a [T]), Status> {
    scalars(inst, f, nvr, nvalues)?;
    // SAFETY: as the caller guarantees.
    let vrs = unsafe { slice_in(vrs, nvr) }.ok_or_else(|| null(inst, f, "valueReferences"))?;
    // SAFETY: as the caller guarantees.
    let vals = unsafe { slice_in(values, nvalues) }.ok_or_else(|| null(inst, f, "values"))?;
    Ok((vrs, vals))
}

fn null(inst: &mut dyn Component, f: Func, what: &str) -> Status {
    inst.bad_argument(Fmi3::name(f), &format!("{what} is a null pointer"))
}

/// Every variable is a scalar: one value per value reference.
fn scalars(inst: &mut dyn Component, f: Func, nvr: usize, nvalues: usize) -> Result<(), Status> {
    if nvr == nvalues {
        return Ok(());
    }
    let msg = format!("nValues {nvalues} differs from nValueReferences {nvr}: every variable of this FMU is a scalar");
    Err(inst.bad_argument(Fmi3::name(f), &msg))
}

/// Float64 variables and the time.
///
/// # Safety
/// `valueReferences` and `values` NULL (with a count of 0) or arrays of their counts.
pub unsafe extern "C" fn fmi3GetFloat64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    const F: Func = Func::GetReal;
    guarded(instance, F, |inst| {
        // SAFETY: the caller's arrays of their counts.
        match unsafe { getter_arrays(inst, F, valueReferences, nValueReferences, values, nValues) } {
            Ok((vrs, out)) => inst.get_real(vrs, out),
            Err(s) => s,
        }
    })
}

/// Float64 parameters and inputs.
///
/// # Safety
/// As [`fmi3GetFloat64`].
pub unsafe extern "C" fn fmi3SetFloat64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    const F: Func = Func::SetReal;
    guarded(instance, F, |inst| {
        // SAFETY: the caller's arrays of their counts.
        match unsafe { setter_arrays(inst, F, valueReferences, nValueReferences, values, nValues) } {
            Ok((vrs, vals)) => inst.set_real(vrs, vals),
            Err(s) => s,
        }
    })
}

/// Int32 variables (the counters).
///
/// # Safety
/// `valueReferences` and `values` NULL (with a count of 0) or arrays of their counts.
pub unsafe extern "C" fn fmi3GetInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Int32,
    nValues: usize,
) -> fmi3Status {
    const F: Func = Func::GetInteger;
    guarded(instance, F, |inst| {
        // SAFETY: the caller's arrays of their counts.
        match unsafe { getter_arrays(inst, F, valueReferences, nValueReferences, values, nValues) } {
            Ok((vrs, out)) => inst.get_integer(vrs, out),
            Err(s) => s,
        }
    })
}

/// Int32 variables (none is settable).
///
/// # Safety
/// As [`fmi3GetFloat64`].
pub unsafe extern "C" fn fmi3SetInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Int32,
    nValues: usize,
) -> fmi3Status {
    const F: Func = Func::SetInteger;
    guarded(instance, F, |inst| {
        // SAFETY: the caller's arrays of their counts.
        match unsafe { setter_arrays(inst, F, valueReferences, nValueReferences, values, nValues) } {
            Ok((vrs, vals)) => inst.set_integer(vrs, vals),
            Err(s) => s,
        }
    })
}

/// Enumerations (FMI 3.0 reads and writes them as Int64).
///
/// # Safety
/// `valueReferences` and `values` NULL (with a count of 0) or arrays of their counts.
pub unsafe extern "C" fn fmi3GetInt64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Int64,
    nValues: usize,
) -> fmi3Status {
    const F: Func = Func::GetInt64;
    guarded(instance, F, |inst| {
        // SAFETY: the caller's arrays of their counts.
        match unsafe { getter_arrays(inst, F, valueReferences, nValueReferences, values, nValues) } {
            Ok((vrs, out)) => get_enumerations(inst, vrs, out),
            Err(s) => s,
        }
    })
}

/// Enumerations; a value beyond the model's integers is no item of any.
///
/// # Safety
/// As [`fmi3GetFloat64`].
pub unsafe extern "C" fn fmi3SetInt64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Int64,
    nValues: usize,
) -> fmi3Status {
    const F: Func = Func::SetInt64;
    guarded(instance, F, |inst| {
        // SAFETY: the caller's arrays of their counts.
        match unsafe { setter_arrays(inst, F, valueReferences, nValueReferences, values, nValues) } {
            Ok((vrs, vals)) => set_enumerations(inst, vrs, vals),
            Err(s) => s,
        }
    })
}

/// Boolean variables.
///
/// # Safety
/// `valueReferences` and `values` NULL (with a count of 0) or arrays of their counts.
pub unsafe extern "C" fn fmi3GetBoolean(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Boolean,
    nValues: usize,
) -> fmi3Status {
    const F: Func = Func::GetBoolean;
    guarded(instance, F, |inst| {
        // SAFETY: the caller's arrays of their counts.
        match unsafe { getter_arrays(inst, F, valueReferences, nValueReferences, values, nValues) } {
            Ok((vrs, out)) => inst.get_boolean(vrs, &mut |k, b| out[k] = b),
            Err(s) => s,
        }
    })
}

/// Boolean variables (none is settable); the values are read as bytes (any nonzero byte is
/// true), so that no byte is an invalid `bool`.
///
/// # Safety
/// As [`fmi3GetFloat64`].
pub unsafe extern "C" fn fmi3SetBoolean(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Boolean,
    nValues: usize,
) -> fmi3Status {
    const F: Func = Func::SetBoolean;
    let bytes = values.cast::<u8>();
    guarded(instance, F, |inst| {
        // SAFETY: the caller's arrays of their counts.
        match unsafe { setter_arrays(inst, F, valueReferences, nValueReferences, bytes, nValues) } {
            Ok((vrs, vals)) => inst.set_boolean(vrs, &|k| vals[k] != 0),
            Err(s) => s,
        }
    })
}

fn get_enumerations(inst: &mut dyn Component, vrs: &[u32], out: &mut [i64]) -> Status {
    let mut narrow = vec![0i32; vrs.len()];
    let s = inst.get_enumeration(vrs, &mut narrow);
    if s == Status::Ok {
        out.iter_mut().zip(&narrow).for_each(|(o, v)| *o = i64::from(*v));
    }
    s
}

fn set_enumerations(inst: &mut dyn Component, vrs: &[u32], values: &[i64]) -> Status {
    let mut narrow = Vec::with_capacity(values.len());
    for (vr, v) in vrs.iter().zip(values) {
        match i32::try_from(*v) {
            Ok(n) => narrow.push(n),
            Err(_) => {
                let msg = format!("value {v} of value reference {vr} is no item of its enumeration");
                return inst.bad_argument(Fmi3::name(Func::SetInt64), &msg);
            }
        }
    }
    inst.set_enumeration(vrs, &narrow)
}

/// The getters and setters of the types no variable of this FMU has: an empty list
/// succeeds, any value reference is unknown.
macro_rules! no_variables {
    ($($get:ident, $set:ident, $ty:ty, $getf:expr, $setf:expr, $type_name:literal;)*) => {$(
        /// This FMU has no variables of this type: an empty list succeeds.
        ///
        /// # Safety
        /// As [`fmi3GetFloat64`].
                pub unsafe extern "C" fn $get(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            values: *mut $ty,
            nValues: usize,
        ) -> fmi3Status {
            const F: Func = $getf;
            guarded(instance, F, |inst| {
                // SAFETY: the caller's arrays of their counts.
                match unsafe { getter_arrays(inst, F, valueReferences, nValueReferences, values, nValues) } {
                    Ok((vrs, _)) => inst.no_variables(F, $type_name, vrs),
                    Err(s) => s,
                }
            })
        }

        /// This FMU has no variables of this type: an empty list succeeds.
        ///
        /// # Safety
        /// As [`fmi3GetFloat64`].
                pub unsafe extern "C" fn $set(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            values: *const $ty,
            nValues: usize,
        ) -> fmi3Status {
            const F: Func = $setf;
            guarded(instance, F, |inst| {
                // SAFETY: the caller's arrays of their counts.
                match unsafe { setter_arrays(inst, F, valueReferences, nValueReferences, values, nValues) } {
                    Ok((vrs, _)) => inst.no_variables(F, $type_name, vrs),
                    Err(s) => s,
                }
            })
        }
    )*};
}

no_variables! {
    fmi3GetFloat32, fmi3SetFloat32, fmi3Float32, Func::GetOtherType(OtherType::Float32), Func::SetOtherType(OtherType::Float32), "Float32";
    fmi3GetInt8, fmi3SetInt8, fmi3Int8, Func::GetOtherType(OtherType::Int8), Func::SetOtherType(OtherType::Int8), "Int8";
    fmi3GetUInt8, fmi3SetUInt8, fmi3UInt8, Func::GetOtherType(OtherType::UInt8), Func::SetOtherType(OtherType::UInt8), "UInt8";
    fmi3GetInt16, fmi3SetInt16, fmi3Int16, Func::GetOtherType(OtherType::Int16), Func::SetOtherType(OtherType::Int16), "Int16";
    fmi3GetUInt16, fmi3SetUInt16, fmi3UInt16, Func::GetOtherType(OtherType::UInt16), Func::SetOtherType(OtherType::UInt16), "UInt16";
    fmi3GetUInt32, fmi3SetUInt32, fmi3UInt32, Func::GetOtherType(OtherType::UInt32), Func::SetOtherType(OtherType::UInt32), "UInt32";
    fmi3GetUInt64, fmi3SetUInt64, fmi3UInt64, Func::GetOtherType(OtherType::UInt64), Func::SetOtherType(OtherType::UInt64), "UInt64";
    fmi3GetString, fmi3SetString, fmi3String, Func::GetString, Func::SetString, "String";
}

/// This FMU has no Binary variables: an empty list succeeds.
///
/// # Safety
/// As [`fmi3GetFloat64`], with `valueSizes` of `nValues` too.
pub unsafe extern "C" fn fmi3GetBinary(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    valueSizes: *mut usize,
    values: *mut fmi3Binary,
    nValues: usize,
) -> fmi3Status {
    const F: Func = Func::GetOtherType(OtherType::Binary);
    guarded(instance, F, |inst| {
        // SAFETY: the caller's arrays of their counts.
        let sizes = unsafe { getter_arrays(inst, F, valueReferences, nValueReferences, valueSizes, nValues) };
        // SAFETY: as above.
        let arrays =
            sizes.and_then(|_| unsafe { getter_arrays(inst, F, valueReferences, nValueReferences, values, nValues) });
        match arrays {
            Ok((vrs, _)) => inst.no_variables(F, "Binary", vrs),
            Err(s) => s,
        }
    })
}

/// This FMU has no Binary variables: an empty list succeeds.
///
/// # Safety
/// As [`fmi3GetBinary`].
pub unsafe extern "C" fn fmi3SetBinary(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    valueSizes: *const usize,
    values: *const fmi3Binary,
    nValues: usize,
) -> fmi3Status {
    const F: Func = Func::SetOtherType(OtherType::Binary);
    guarded(instance, F, |inst| {
        // SAFETY: the caller's arrays of their counts.
        let sizes = unsafe { setter_arrays(inst, F, valueReferences, nValueReferences, valueSizes, nValues) };
        // SAFETY: as above.
        let arrays =
            sizes.and_then(|_| unsafe { setter_arrays(inst, F, valueReferences, nValueReferences, values, nValues) });
        match arrays {
            Ok((vrs, _)) => inst.no_variables(F, "Binary", vrs),
            Err(s) => s,
        }
    })
}

/// This FMU has no clocks: an empty list succeeds (a clock has one value per reference).
///
/// # Safety
/// `valueReferences` and `values` NULL (with a count of 0) or arrays of
/// `nValueReferences`.
pub unsafe extern "C" fn fmi3GetClock(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Clock,
) -> fmi3Status {
    const F: Func = Func::GetOtherType(OtherType::Clock);
    let n = nValueReferences;
    guarded(instance, F, |inst| {
        // SAFETY: the caller's arrays of nValueReferences.
        match unsafe { getter_arrays(inst, F, valueReferences, n, values, n) } {
            Ok((vrs, _)) => inst.no_variables(F, "Clock", vrs),
            Err(s) => s,
        }
    })
}

/// This FMU has no clocks: an empty list succeeds.
///
/// # Safety
/// As [`fmi3GetClock`].
pub unsafe extern "C" fn fmi3SetClock(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Clock,
) -> fmi3Status {
    const F: Func = Func::SetOtherType(OtherType::Clock);
    let (n, bytes) = (nValueReferences, values.cast::<u8>());
    guarded(instance, F, |inst| {
        // SAFETY: the caller's arrays of nValueReferences, read as bytes.
        match unsafe { setter_arrays(inst, F, valueReferences, n, bytes, n) } {
            Ok((vrs, _)) => inst.no_variables(F, "Clock", vrs),
            Err(s) => s,
        }
    })
}

// ---------------------------------------------------------------- FMU states

/// Saves the instance's state into `*FMUState`: a new state if it is NULL, else the state it
/// points to (which must be one of this FMU's FMI 3.0 states).
///
/// # Safety
/// `FMUState` must point to a writable fmi3FMUState.
pub unsafe extern "C" fn fmi3GetFMUState(instance: fmi3Instance, FMUState: *mut fmi3FMUState) -> fmi3Status {
    const F: Func = Func::GetFmuState;
    guarded(instance, F, |inst| {
        // SAFETY: the importer passes a valid fmi3FMUState*.
        let slot = unsafe { FMUState.as_mut() };
        let slot = need!(inst, F, slot, "FMUState");
        let snap = match inst.get_fmu_state() {
            Ok(s) => s,
            Err(e) => return e,
        };
        store(inst, F, instance, slot, snap)
    })
}

/// Puts `snap` into `*slot`: a new registered state if it is NULL, else the registered
/// state it names.
fn store(inst: &mut dyn Component, f: Func, owner: fmi3Instance, slot: &mut fmi3FMUState, snap: State) -> Status {
    if slot.is_null() {
        *slot = REGISTRY.new_state(owner, snap);
        return Status::Ok;
    }
    // SAFETY: followed only if registered (this FMU made it and has not freed it).
    match unsafe { REGISTRY.state(owner, *slot) } {
        Ok(b) => {
            *b = snap;
            Status::Ok
        }
        Err(why) => not_ours(inst, f, "*FMUState", why),
    }
}

/// Refuses a state pointer with its reason: `what` names the argument.
fn not_ours(inst: &mut dyn Component, f: Func, what: &str, why: NotOurs) -> Status {
    inst.bad_argument(Fmi3::name(f), &format!("{what} {}", why.reason()))
}

/// # Safety
/// `FMUState` NULL or a value this FMU returned (anything else is refused).
pub unsafe extern "C" fn fmi3SetFMUState(instance: fmi3Instance, FMUState: fmi3FMUState) -> fmi3Status {
    const F: Func = Func::SetFmuState;
    guarded(instance, F, |inst| {
        // SAFETY: followed only if registered.
        match unsafe { REGISTRY.state(instance, FMUState) } {
            Ok(b) => inst.set_fmu_state(&**b),
            Err(why) => not_ours(inst, F, "FMUState", why),
        }
    })
}

/// Frees `*FMUState` and sets it to NULL (a NULL state is fine).
///
/// # Safety
/// `FMUState` must point to a writable fmi3FMUState.
pub unsafe extern "C" fn fmi3FreeFMUState(instance: fmi3Instance, FMUState: *mut fmi3FMUState) -> fmi3Status {
    const F: Func = Func::FreeFmuState;
    guarded(instance, F, |inst| {
        // SAFETY: the importer passes a valid fmi3FMUState*.
        let slot = unsafe { FMUState.as_mut() };
        let slot = need!(inst, F, slot, "FMUState");
        if slot.is_null() {
            return Status::Ok;
        }
        // SAFETY: only checks the registry.
        if let Err(why) = unsafe { REGISTRY.state(instance, *slot) } {
            return not_ours(inst, F, "*FMUState", why);
        }
        REGISTRY.free_state(instance, *slot);
        *slot = std::ptr::null_mut();
        Status::Ok
    })
}

/// # Safety
/// `size` must point to a writable size_t; `FMUState` as in [`fmi3SetFMUState`].
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    const F: Func = Func::SerializedFmuStateSize;
    guarded(instance, F, |inst| {
        // SAFETY: the importer passes a valid size_t*.
        let size = unsafe { size.as_mut() };
        let size = need!(inst, F, size, "size");
        // SAFETY: followed only if registered.
        let b = match unsafe { REGISTRY.state(instance, FMUState) } {
            Ok(b) => b,
            Err(why) => return not_ours(inst, F, "FMUState", why),
        };
        *size = b.serialize().len();
        Status::Ok
    })
}

/// The state's bytes: FMI 2.0's framing with FMI 3.0's tag (`saved_state.rs`).
///
/// # Safety
/// `serializedState` must point to `size` writable bytes; `FMUState` as in
/// [`fmi3SetFMUState`].
pub unsafe extern "C" fn fmi3SerializeFMUState(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    serializedState: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    const F: Func = Func::SerializeFmuState;
    guarded(instance, F, |inst| {
        // SAFETY: followed only if registered.
        let b = match unsafe { REGISTRY.state(instance, FMUState) } {
            Ok(b) => b,
            Err(why) => return not_ours(inst, F, "FMUState", why),
        };
        let bytes = b.serialize();
        if size != bytes.len() {
            let msg = format!("size {size} differs from fmi3SerializedFMUStateSize's {}", bytes.len());
            return inst.bad_argument(Fmi3::name(F), &msg);
        }
        // SAFETY: the importer provides `size` writable bytes.
        let out = unsafe { slice_out(serializedState, size) };
        let out = need!(inst, F, out, "serializedState");
        out.copy_from_slice(&bytes);
        Status::Ok
    })
}

/// Checks a serialized state as strictly as the setters would check its values, and stores
/// it into `*FMUState` (a new state if NULL).
///
/// # Safety
/// `serializedState` must point to `size` readable bytes; `FMUState` to a writable
/// fmi3FMUState.
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    instance: fmi3Instance,
    serializedState: *const fmi3Byte,
    size: usize,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    const F: Func = Func::DeSerializeFmuState;
    guarded(instance, F, |inst| {
        // SAFETY: the importer provides `size` readable bytes.
        let bytes = unsafe { slice_in(serializedState, size) };
        let bytes = need!(inst, F, bytes, "serializedState");
        // SAFETY: the importer passes a valid fmi3FMUState*.
        let slot = unsafe { FMUState.as_mut() };
        let slot = need!(inst, F, slot, "FMUState");
        match inst.deserialize(bytes) {
            Ok(snap) => store(inst, F, instance, slot, snap),
            Err(e) => e,
        }
    })
}

// ---------------------------------------------------------------- stepping

/// Integrates from `currentCommunicationPoint` (which must be the instance's time) over
/// `communicationStepSize` seconds, landing exactly on the end. No event handling is ever
/// needed and a step never returns early; after a discarded step (the model diverged)
/// `terminateSimulation` is true and `lastSuccessfulTime` is where the model stays.
///
/// # Safety
/// The four output pointers must be writable (each is checked for NULL first).
pub unsafe extern "C" fn fmi3DoStep(
    instance: fmi3Instance,
    currentCommunicationPoint: fmi3Float64,
    communicationStepSize: fmi3Float64,
    noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    eventHandlingNeeded: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    earlyReturn: *mut fmi3Boolean,
    lastSuccessfulTime: *mut fmi3Float64,
) -> fmi3Status {
    const F: Func = Func::DoStep;
    let _ = noSetFMUStatePriorToCurrentPoint;
    guarded(instance, F, |inst| {
        // SAFETY: the importer passes valid pointers to its outputs.
        let event = unsafe { eventHandlingNeeded.as_mut() };
        let event = need!(inst, F, event, "eventHandlingNeeded");
        // SAFETY: as above.
        let terminate = unsafe { terminateSimulation.as_mut() };
        let terminate = need!(inst, F, terminate, "terminateSimulation");
        // SAFETY: as above.
        let early = unsafe { earlyReturn.as_mut() };
        let early = need!(inst, F, early, "earlyReturn");
        // SAFETY: as above.
        let last = unsafe { lastSuccessfulTime.as_mut() };
        let last = need!(inst, F, last, "lastSuccessfulTime");
        let status = inst.do_step(currentCommunicationPoint, communicationStepSize);
        *event = false;
        *early = false;
        *terminate = inst.terminated();
        *last = inst.last_successful_time();
        status
    })
}

// ---------------------------------------------------------------- not provided

/// Exports that take an instance and refuse the call with the reason (fmi3Error, after the
/// call-sequence check), whatever their other arguments are.
macro_rules! not_provided {
    ($($name:ident ( $($arg:ident : $ty:ty),* ) => $func:expr, $why:expr;)*) => {$(
        /// Not provided: fmi3Error with the reason logged (after the state check).
                pub extern "C" fn $name(instance: fmi3Instance, $($arg: $ty),*) -> fmi3Status {
            let _ = ($($arg,)*);
            const F: Func = $func;
            guarded(instance, F, |inst| inst.unsupported(F, $why))
        }
    )*};
}

const NO_DERIVATIVES: &str = "not provided: this FMU declares providesDirectionalDerivatives=\"false\", providesAdjointDerivatives=\"false\" and maxOutputDerivativeOrder=\"0\"";
const NO_DEPENDENCIES: &str = "not provided: providesPerElementDependencies=\"false\"; the ModelStructure of modelDescription.xml lists each output's dependencies";
const NO_CLOCKS: &str = "not provided: this FMU has no clocks";
const NO_CONFIGURATION: &str = "not provided: this FMU has no structural parameters";
const ONLY_IN_UNENTERED_MODES: &str = "only allowed in a mode this FMU never enters";

not_provided! {
    fmi3EnterStepMode() => Func::EnterStepMode, ONLY_IN_UNENTERED_MODES;
    fmi3EnterConfigurationMode() => Func::EnterConfigurationMode, NO_CONFIGURATION;
    fmi3ExitConfigurationMode() => Func::ExitConfigurationMode, ONLY_IN_UNENTERED_MODES;
    fmi3EvaluateDiscreteStates() => Func::EvaluateDiscreteStates, ONLY_IN_UNENTERED_MODES;
    fmi3ActivateModelPartition(clockReference: fmi3ValueReference, activationTime: fmi3Float64)
        => Func::ActivateModelPartition, ONLY_IN_UNENTERED_MODES;
    fmi3GetNumberOfVariableDependencies(valueReference: fmi3ValueReference, nDependencies: *mut usize)
        => Func::GetNumberOfVariableDependencies, NO_DEPENDENCIES;
    fmi3GetVariableDependencies(
        dependent: fmi3ValueReference,
        elementIndicesOfDependent: *mut usize,
        independents: *mut fmi3ValueReference,
        elementIndicesOfIndependents: *mut usize,
        dependencyKinds: *mut fmi3DependencyKind,
        nDependencies: usize
    ) => Func::GetVariableDependencies, NO_DEPENDENCIES;
    fmi3GetDirectionalDerivative(
        unknowns: *const fmi3ValueReference,
        nUnknowns: usize,
        knowns: *const fmi3ValueReference,
        nKnowns: usize,
        seed: *const fmi3Float64,
        nSeed: usize,
        sensitivity: *mut fmi3Float64,
        nSensitivity: usize
    ) => Func::GetDirectionalDerivative, NO_DERIVATIVES;
    fmi3GetAdjointDerivative(
        unknowns: *const fmi3ValueReference,
        nUnknowns: usize,
        knowns: *const fmi3ValueReference,
        nKnowns: usize,
        seed: *const fmi3Float64,
        nSeed: usize,
        sensitivity: *mut fmi3Float64,
        nSensitivity: usize
    ) => Func::GetAdjointDerivative, NO_DERIVATIVES;
    fmi3GetOutputDerivatives(
        valueReferences: *const fmi3ValueReference,
        nValueReferences: usize,
        orders: *const fmi3Int32,
        values: *mut fmi3Float64,
        nValues: usize
    ) => Func::GetRealOutputDerivatives, NO_DERIVATIVES;
    fmi3GetIntervalDecimal(
        valueReferences: *const fmi3ValueReference,
        nValueReferences: usize,
        intervals: *mut fmi3Float64,
        qualifiers: *mut fmi3IntervalQualifier
    ) => Func::Clock(ClockFunc::GetIntervalDecimal), NO_CLOCKS;
    fmi3GetIntervalFraction(
        valueReferences: *const fmi3ValueReference,
        nValueReferences: usize,
        counters: *mut fmi3UInt64,
        resolutions: *mut fmi3UInt64,
        qualifiers: *mut fmi3IntervalQualifier
    ) => Func::Clock(ClockFunc::GetIntervalFraction), NO_CLOCKS;
    fmi3GetShiftDecimal(valueReferences: *const fmi3ValueReference, nValueReferences: usize, shifts: *mut fmi3Float64)
        => Func::Clock(ClockFunc::GetShiftDecimal), NO_CLOCKS;
    fmi3GetShiftFraction(
        valueReferences: *const fmi3ValueReference,
        nValueReferences: usize,
        counters: *mut fmi3UInt64,
        resolutions: *mut fmi3UInt64
    ) => Func::Clock(ClockFunc::GetShiftFraction), NO_CLOCKS;
    fmi3SetIntervalDecimal(valueReferences: *const fmi3ValueReference, nValueReferences: usize, intervals: *const fmi3Float64)
        => Func::Clock(ClockFunc::SetIntervalDecimal), NO_CLOCKS;
    fmi3SetIntervalFraction(
        valueReferences: *const fmi3ValueReference,
        nValueReferences: usize,
        counters: *const fmi3UInt64,
        resolutions: *const fmi3UInt64
    ) => Func::Clock(ClockFunc::SetIntervalFraction), NO_CLOCKS;
    fmi3SetShiftDecimal(valueReferences: *const fmi3ValueReference, nValueReferences: usize, shifts: *const fmi3Float64)
        => Func::Clock(ClockFunc::SetShiftDecimal), NO_CLOCKS;
    fmi3SetShiftFraction(
        valueReferences: *const fmi3ValueReference,
        nValueReferences: usize,
        counters: *const fmi3UInt64,
        resolutions: *const fmi3UInt64
    ) => Func::Clock(ClockFunc::SetShiftFraction), NO_CLOCKS;
}

// ---------------------------------------------------------------- Model Exchange

/// Event Mode, from Continuous-Time Mode (Model Exchange; a Co-Simulation instance has no
/// event mode: `hasEventMode="false"`).
pub extern "C" fn fmi3EnterEventMode(instance: fmi3Instance) -> fmi3Status {
    guarded(instance, Func::EnterEventMode, |inst| inst.enter_event_mode())
}

/// The discrete update of Event Mode: the contact modes switch here, and nowhere else.
///
/// # Safety
/// The six output pointers must be writable (each is checked for NULL first).
pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
    instance: fmi3Instance,
    discreteStatesNeedUpdate: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    nominalsOfContinuousStatesChanged: *mut fmi3Boolean,
    valuesOfContinuousStatesChanged: *mut fmi3Boolean,
    nextEventTimeDefined: *mut fmi3Boolean,
    nextEventTime: *mut fmi3Float64,
) -> fmi3Status {
    const F: Func = Func::UpdateDiscreteStates;
    guarded(instance, F, |inst| {
        // SAFETY: the importer passes valid pointers to its outputs.
        let again = need!(
            inst,
            F,
            unsafe { discreteStatesNeedUpdate.as_mut() },
            "discreteStatesNeedUpdate"
        );
        // SAFETY: as above.
        let terminate = need!(inst, F, unsafe { terminateSimulation.as_mut() }, "terminateSimulation");
        // SAFETY: as above.
        let nominals = need!(
            inst,
            F,
            unsafe { nominalsOfContinuousStatesChanged.as_mut() },
            "nominalsOfContinuousStatesChanged"
        );
        // SAFETY: as above.
        let values = need!(
            inst,
            F,
            unsafe { valuesOfContinuousStatesChanged.as_mut() },
            "valuesOfContinuousStatesChanged"
        );
        // SAFETY: as above.
        let defined = need!(
            inst,
            F,
            unsafe { nextEventTimeDefined.as_mut() },
            "nextEventTimeDefined"
        );
        // SAFETY: as above.
        let next = need!(inst, F, unsafe { nextEventTime.as_mut() }, "nextEventTime");
        match inst.new_discrete_states() {
            Ok(u) => {
                (*again, *terminate, *nominals, *values) = (false, u.terminate, u.nominals_changed, u.values_changed);
                (*defined, *next) = (u.next_time.is_some(), u.next_time.unwrap_or(0.0));
                Status::Ok
            }
            Err(s) => s,
        }
    })
}

pub extern "C" fn fmi3EnterContinuousTimeMode(instance: fmi3Instance) -> fmi3Status {
    guarded(instance, Func::ModelExchange(MeFunc::EnterContinuousTimeMode), |inst| {
        inst.enter_continuous_time_mode()
    })
}

/// # Safety
/// `enterEventMode` and `terminateSimulation` must point to writable booleans.
pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
    instance: fmi3Instance,
    noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    enterEventMode: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
) -> fmi3Status {
    const F: Func = Func::ModelExchange(MeFunc::CompletedIntegratorStep);
    let _ = noSetFMUStatePriorToCurrentPoint;
    guarded(instance, F, |inst| {
        // SAFETY: the importer passes valid pointers.
        let enter = need!(inst, F, unsafe { enterEventMode.as_mut() }, "enterEventMode");
        // SAFETY: as above.
        let terminate = need!(inst, F, unsafe { terminateSimulation.as_mut() }, "terminateSimulation");
        match inst.completed_integrator_step() {
            Ok((e, t)) => {
                (*enter, *terminate) = (e, t);
                Status::Ok
            }
            Err(s) => s,
        }
    })
}

pub extern "C" fn fmi3SetTime(instance: fmi3Instance, time: fmi3Float64) -> fmi3Status {
    guarded(instance, Func::ModelExchange(MeFunc::SetTime), |inst| {
        inst.set_time(time)
    })
}

/// # Safety
/// `continuousStates` must point to `nContinuousStates` readable values.
pub unsafe extern "C" fn fmi3SetContinuousStates(
    instance: fmi3Instance,
    continuousStates: *const fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    const F: Func = Func::ModelExchange(MeFunc::SetContinuousStates);
    guarded(instance, F, |inst| {
        // SAFETY: an FMI array of nContinuousStates.
        let x = unsafe { slice_in(continuousStates, nContinuousStates) };
        let x = need!(inst, F, x, "continuousStates");
        inst.set_continuous_states(x)
    })
}

/// The four getters of the continuous part, one body.
///
/// # Safety
/// `out` must point to `n` writable values.
unsafe fn continuous(instance: fmi3Instance, which: MeFunc, out: *mut fmi3Float64, n: usize) -> fmi3Status {
    let f = Func::ModelExchange(which);
    guarded(instance, f, |inst| {
        // SAFETY: an FMI array of n.
        match unsafe { slice_out(out, n) } {
            Some(out) => inst.get_continuous(which, out),
            None => null(inst, f, "the array"),
        }
    })
}

/// # Safety
/// `derivatives` must point to `nContinuousStates` writable values.
pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(
    instance: fmi3Instance,
    derivatives: *mut fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    // SAFETY: passed on.
    unsafe {
        continuous(
            instance,
            MeFunc::GetContinuousStateDerivatives,
            derivatives,
            nContinuousStates,
        )
    }
}

/// The switching functions as continuous residuals (never exactly 0).
///
/// # Safety
/// `eventIndicators` must point to `nEventIndicators` writable values.
pub unsafe extern "C" fn fmi3GetEventIndicators(
    instance: fmi3Instance,
    eventIndicators: *mut fmi3Float64,
    nEventIndicators: usize,
) -> fmi3Status {
    // SAFETY: passed on.
    unsafe { continuous(instance, MeFunc::GetEventIndicators, eventIndicators, nEventIndicators) }
}

/// # Safety
/// `continuousStates` must point to `nContinuousStates` writable values.
pub unsafe extern "C" fn fmi3GetContinuousStates(
    instance: fmi3Instance,
    continuousStates: *mut fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    // SAFETY: passed on.
    unsafe {
        continuous(
            instance,
            MeFunc::GetContinuousStates,
            continuousStates,
            nContinuousStates,
        )
    }
}

/// # Safety
/// `nominals` must point to `nContinuousStates` writable values.
pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(
    instance: fmi3Instance,
    nominals: *mut fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    // SAFETY: passed on.
    unsafe {
        continuous(
            instance,
            MeFunc::GetNominalsOfContinuousStates,
            nominals,
            nContinuousStates,
        )
    }
}

/// The two counts, one body.
///
/// # Safety
/// `out` must point to a writable size_t.
unsafe fn count(instance: fmi3Instance, which: MeFunc, out: *mut usize) -> fmi3Status {
    let f = Func::ModelExchange(which);
    guarded(instance, f, |inst| {
        // SAFETY: the importer passes a valid size_t*.
        let Some(out) = (unsafe { out.as_mut() }) else {
            return null(inst, f, "the count");
        };
        match inst.number_of(which) {
            Ok(n) => {
                *out = n;
                Status::Ok
            }
            Err(s) => s,
        }
    })
}

/// # Safety
/// `nEventIndicators` must point to a writable size_t.
pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(
    instance: fmi3Instance,
    nEventIndicators: *mut usize,
) -> fmi3Status {
    // SAFETY: passed on.
    unsafe { count(instance, MeFunc::GetNumberOfEventIndicators, nEventIndicators) }
}

/// # Safety
/// `nContinuousStates` must point to a writable size_t.
pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(
    instance: fmi3Instance,
    nContinuousStates: *mut usize,
) -> fmi3Status {
    // SAFETY: passed on.
    unsafe { count(instance, MeFunc::GetNumberOfContinuousStates, nContinuousStates) }
}
