//! The 34 `fmi2*` exports of the Co-Simulation API: the C side of [`Component`], for the
//! model the FMU's crate registers with [`register_fmu!`](crate::register_fmu). With
//! `ffi_toolkit.rs` this is the only place with `unsafe` in this crate.
//!
//! Every call on an instance goes through `guarded`: the component must be a live instance
//! of this FMU (a registry, so that a freed or foreign pointer is refused, not followed); the
//! call sequence is checked **before** any array argument is looked at; the call runs inside
//! the panic boundary of `ffi_toolkit` (a panic becomes fmi2Fatal with its message logged).
//! FMU states live in a registry too: a state pointer is followed only if this FMU made it,
//! and `fmi2FreeInstance` frees the states an instance still holds.
//!
//! The C type names below mirror the FMI 2.0 typedefs; the generated header declares them
//! itself unless the official headers were included first (see `cbindgen.toml`).

#![allow(unsafe_code)]
#![allow(non_camel_case_types, non_snake_case)]

use crate::ffi_toolkit::{catch, inject_fault, slice_in, slice_out, text};
use crate::fmi2::Fmi2;
use crate::instance::{Component, Func, LogSink, Standard, Status, StatusValue};
use crate::registry::{Boxed, NotOurs, Registry, State};
use crate::state_machine::MeFunc;
use std::ffi::{CString, c_char};

/// The C types of FMI 2.0 (`fmi2TypesPlatform.h`, `fmi2FunctionTypes.h`), as this layer
/// declares them: what an FMU binary's exports take ([`register_fmu!`](crate::register_fmu)
/// re-exports them beside its functions).
pub mod types {
    #![allow(non_camel_case_types, non_snake_case, missing_docs)]
    use std::ffi::{c_char, c_int, c_uint, c_void};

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

    /// What fmi2NewDiscreteStates reports.
    #[repr(C)]
    pub struct fmi2EventInfo {
        pub newDiscreteStatesNeeded: fmi2Boolean,
        pub terminateSimulation: fmi2Boolean,
        pub nominalsOfContinuousStatesChanged: fmi2Boolean,
        pub valuesOfContinuousStatesChanged: fmi2Boolean,
        pub nextEventTimeDefined: fmi2Boolean,
        pub nextEventTime: fmi2Real,
    }

    #[repr(C)]
    pub struct fmi2CallbackFunctions {
        pub logger: fmi2CallbackLogger,
        pub allocateMemory: fmi2CallbackAllocateMemory,
        pub freeMemory: fmi2CallbackFreeMemory,
        pub stepFinished: fmi2StepFinished,
        pub componentEnvironment: fmi2ComponentEnvironment,
    }
}
pub use types::*;

const FMI2_TRUE: fmi2Boolean = 1;
const FMI2_FALSE: fmi2Boolean = 0;
const FMI2_MODEL_EXCHANGE: fmi2Type = 0;
const FMI2_CO_SIMULATION: fmi2Type = 1;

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

pub(crate) fn c_text(s: &str) -> CString {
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

// ---------------------------------------------------------------- the registered model

/// Makes an instance: (instance name, logger, loggingOn).
pub type Instantiate = fn(&str, Option<LogSink>, bool) -> Box<dyn Component>;
/// Makes a Model Exchange instance, or says why the model has none.
pub type InstantiateExchange = fn(&str, Option<LogSink>, bool) -> Result<Box<dyn Component>, String>;

/// The FMU a binary implements: what [`register_fmu!`](crate::register_fmu) defines.
pub struct Fmu {
    /// The GUID of its model description.
    pub guid: fn() -> &'static str,
    /// A new FMI 2.0 Co-Simulation instance.
    pub instantiate: Instantiate,
    /// A new FMI 3.0 Co-Simulation instance.
    pub instantiate3: Instantiate,
    /// A new FMI 2.0 Model Exchange instance (`Err`: the model has none, and why).
    pub instantiate_me: InstantiateExchange,
    /// A new FMI 3.0 Model Exchange instance, likewise.
    pub instantiate3_me: InstantiateExchange,
}

impl Fmu {
    /// The FMU of model `M`: what [`register_fmu!`](crate::register_fmu) passes to the
    /// instantiate functions of the binary it builds.
    pub const fn of<M: crate::FmuModel>() -> Fmu {
        Fmu {
            guid: M::guid,
            instantiate: cs::<M, Fmi2>,
            instantiate3: cs::<M, crate::fmi3::Fmi3>,
            instantiate_me: me2::<M>,
            instantiate3_me: me3::<M>,
        }
    }
}

/// A Co-Simulation instance of `M` under standard `S`.
fn cs<M: crate::FmuModel, S: Standard>(name: &str, sink: Option<LogSink>, logging_on: bool) -> Box<dyn Component> {
    Box::new(crate::instance::Instance::<M, S>::new(name, sink, logging_on))
}

/// An FMI 2.0 Model Exchange instance of `M`.
fn me2<M: crate::FmuModel>(name: &str, sink: Option<LogSink>, on: bool) -> Result<Box<dyn Component>, String> {
    exchange::<M, crate::fmi2::Fmi2Me>(name, sink, on, "fmi2Instantiate")
}

/// An FMI 3.0 Model Exchange instance of `M`.
fn me3<M: crate::FmuModel>(name: &str, sink: Option<LogSink>, on: bool) -> Result<Box<dyn Component>, String> {
    exchange::<M, crate::fmi3::Fmi3Me>(name, sink, on, "fmi3InstantiateModelExchange")
}

/// A Model Exchange instance of `M` under standard `S`, or the reason (logged) it has none.
pub fn exchange<M: crate::FmuModel, S: Standard>(
    name: &str,
    sink: Option<LogSink>,
    logging_on: bool,
    func: &str,
) -> Result<Box<dyn Component>, String> {
    match crate::Instance::<M, S>::new_exchange(name, sink, logging_on) {
        Ok(i) => Ok(Box::new(i)),
        Err((why, i)) => {
            i.log(Status::Error, "logStatusError", &format!("{func}: {why}"));
            Err(why)
        }
    }
}

/// The FMI 2.0 instances and FMU states.
static REGISTRY: Registry = Registry::new();

/// How many FMU states made by `c` are alive (none once `c` is freed): for diagnostics and
/// the test that fmi2FreeInstance frees the states an instance still holds.
pub fn fmu_states_of(c: fmi2Component) -> usize {
    REGISTRY.states_of(c)
}

fn new_state(owner: fmi2Component, snap: State) -> fmi2FMUstate {
    REGISTRY.new_state(owner, snap)
}

/// The snapshot behind a state pointer that instance `c` made and has not freed.
///
/// # Safety
/// As [`Registry::state`].
unsafe fn state<'a>(c: fmi2Component, s: fmi2FMUstate) -> Result<&'a mut State, NotOurs> {
    // SAFETY: passed on.
    unsafe { REGISTRY.state(c, s) }
}

/// Refuses a state pointer with its reason: `what` names the argument.
fn not_ours(inst: &mut dyn Component, f: Func, what: &str, why: NotOurs) -> Status {
    inst.bad_argument(Fmi2::name(f), &format!("{what} {}", why.reason()))
}

/// [`Registry::guarded`] for the FMI 2.0 API.
fn guarded(c: fmi2Component, func: Func, f: impl FnOnce(&mut dyn Component) -> Status) -> fmi2Status {
    REGISTRY.guarded::<Fmi2>(c, func, f) as fmi2Status
}

macro_rules! need {
    ($inst:ident, $func:expr, $opt:expr, $what:literal) => {
        match $opt {
            Some(v) => v,
            None => return $inst.bad_argument(Fmi2::name($func), concat!($what, " is a null pointer")),
        }
    };
}

// ---------------------------------------------------------------- common functions

/// "default": the FMI 2.0 standard types.
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

/// "2.0".
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// Creates a Co-Simulation instance, or returns NULL (with a logged reason where a logger
/// was given).
///
/// # Safety
/// `instanceName` and `fmuGUID` must be NULL or NUL-terminated strings; `functions` must be
/// NULL or point to a callback struct that stays valid for the instance's lifetime, whose
/// logger (if any) is a function of the FMI logger type.
pub unsafe extern "C" fn fmi2Instantiate(
    fmu: &'static Fmu,
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    let _ = (fmuResourceLocation, visible);
    let made = catch(|| {
        inject_fault("fmi2Instantiate");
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
        if fmuType != FMI2_CO_SIMULATION && fmuType != FMI2_MODEL_EXCHANGE {
            early_error(&format!(
                "fmuType {fmuType}: neither Model Exchange (0) nor Co-Simulation (1)"
            ));
            return None;
        }
        // SAFETY: as above.
        match unsafe { text(fmuGUID) } {
            Some(g) if g == (fmu.guid)() => {}
            Some(g) => {
                early_error(&format!("GUID {g} does not match this binary's {}", (fmu.guid)()));
                return None;
            }
            None => {
                early_error("fmuGUID is null");
                return None;
            }
        }
        let on = loggingOn != FMI2_FALSE;
        let inst: Boxed = if fmuType == FMI2_MODEL_EXCHANGE {
            (fmu.instantiate_me)(name, sink, on).ok()?
        } else {
            (fmu.instantiate)(name, sink, on)
        };
        Some(REGISTRY.insert(inst))
    });
    made.ok().flatten().unwrap_or(std::ptr::null_mut())
}

/// Frees an instance and every FMU state it still holds (NULL and unknown pointers are
/// ignored).
///
/// # Safety
/// `c` must be NULL or a component from fmi2Instantiate; no other call may run on it.
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    let _ = catch(|| REGISTRY.free(c));
}

/// # Safety
/// `categories` must be NULL (with `nCategories` = 0) or point to `nCategories` pointers,
/// each NULL or a NUL-terminated string.
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    const F: Func = Func::SetDebugLogging;
    guarded(c, F, |inst| {
        // SAFETY: FMI array argument of nCategories strings.
        let cats = need!(inst, F, unsafe { slice_in(categories, nCategories) }, "categories");
        // Read one name at a time from the caller's array (no copy in proportion to n).
        // SAFETY: each element is NULL or a NUL-terminated string valid during the call.
        let name = |k: usize| unsafe { text(cats[k]) };
        inst.set_debug_logging(loggingOn != FMI2_FALSE, cats.len(), &name)
    })
}

/// Sets the start time and the tolerance (the solver's relative tolerance).
pub extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    toleranceDefined: fmi2Boolean,
    tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    guarded(c, Func::SetupExperiment, |inst| {
        let tol = (toleranceDefined != FMI2_FALSE).then_some(tolerance);
        let stop = (stopTimeDefined != FMI2_FALSE).then_some(stopTime);
        inst.setup_experiment(tol, startTime, stop)
    })
}

pub extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    guarded(c, Func::EnterInitializationMode, |inst| {
        inst.enter_initialization_mode()
    })
}

pub extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    guarded(c, Func::ExitInitializationMode, |inst| inst.exit_initialization_mode())
}

pub extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    guarded(c, Func::Terminate, |inst| inst.terminate())
}

pub extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    guarded(c, Func::Reset, |inst| inst.reset())
}

// ---------------------------------------------------------------- getters and setters

/// # Safety
/// `vr` must point to `nvr` value references and `value` to `nvr` writable doubles (either
/// may be NULL when `nvr` is 0).
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    const F: Func = Func::GetReal;
    guarded(c, F, |inst| {
        // SAFETY: FMI array arguments of nvr elements.
        let vrs = need!(inst, F, unsafe { slice_in(vr, nvr) }, "vr");
        // SAFETY: as above.
        let out = need!(inst, F, unsafe { slice_out(value, nvr) }, "value");
        inst.get_real(vrs, out)
    })
}

/// # Safety
/// As [`fmi2GetReal`], with `value` pointing to `nvr` writable ints.
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    const F: Func = Func::GetInteger;
    guarded(c, F, |inst| {
        // SAFETY: FMI array arguments of nvr elements.
        let vrs = need!(inst, F, unsafe { slice_in(vr, nvr) }, "vr");
        // SAFETY: as above.
        let out = need!(inst, F, unsafe { slice_out(value, nvr) }, "value");
        inst.get_integer(vrs, out)
    })
}

/// # Safety
/// As [`fmi2GetReal`], with `value` pointing to `nvr` writable fmi2Booleans.
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    const F: Func = Func::GetBoolean;
    guarded(c, F, |inst| {
        // SAFETY: FMI array arguments of nvr elements.
        let vrs = need!(inst, F, unsafe { slice_in(vr, nvr) }, "vr");
        // SAFETY: as above.
        let out = need!(inst, F, unsafe { slice_out(value, nvr) }, "value");
        inst.get_boolean(vrs, &mut |k, b| out[k] = if b { FMI2_TRUE } else { FMI2_FALSE })
    })
}

/// This FMU has no String variables: an empty list succeeds, any value reference is unknown.
///
/// # Safety
/// As [`fmi2GetReal`], with `value` pointing to `nvr` writable string pointers.
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    const F: Func = Func::GetString;
    guarded(c, F, |inst| {
        // SAFETY: FMI array arguments of nvr elements.
        let vrs = need!(inst, F, unsafe { slice_in(vr, nvr) }, "vr");
        // SAFETY: as above.
        let _out = need!(inst, F, unsafe { slice_out(value, nvr) }, "value");
        inst.get_string(vrs)
    })
}

/// All or nothing: the values are checked (each, and the model they make together) before
/// any is taken.
///
/// # Safety
/// `vr` must point to `nvr` value references and `value` to `nvr` doubles (either may be
/// NULL when `nvr` is 0).
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    const F: Func = Func::SetReal;
    guarded(c, F, |inst| {
        // SAFETY: FMI array arguments of nvr elements.
        let vrs = need!(inst, F, unsafe { slice_in(vr, nvr) }, "vr");
        // SAFETY: as above.
        let vals = need!(inst, F, unsafe { slice_in(value, nvr) }, "value");
        inst.set_real(vrs, vals)
    })
}

/// # Safety
/// As [`fmi2SetReal`], with `value` pointing to `nvr` ints.
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    const F: Func = Func::SetInteger;
    guarded(c, F, |inst| {
        // SAFETY: FMI array arguments of nvr elements.
        let vrs = need!(inst, F, unsafe { slice_in(vr, nvr) }, "vr");
        // SAFETY: as above.
        let vals = need!(inst, F, unsafe { slice_in(value, nvr) }, "value");
        inst.set_integer(vrs, vals)
    })
}

/// Sets Boolean values (this FMU has none that can be set: an empty list succeeds,
/// anything else is refused).
///
/// # Safety
/// As [`fmi2SetReal`], with `value` pointing to `nvr` fmi2Booleans.
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    const F: Func = Func::SetBoolean;
    guarded(c, F, |inst| {
        // SAFETY: FMI array arguments of nvr elements.
        let vrs = need!(inst, F, unsafe { slice_in(vr, nvr) }, "vr");
        // SAFETY: as above.
        let values = need!(inst, F, unsafe { slice_in(value, nvr) }, "value");
        inst.set_boolean(vrs, &|k| values[k] != FMI2_FALSE)
    })
}

/// This FMU has no String variables: an empty list succeeds, any value reference is unknown.
///
/// # Safety
/// As [`fmi2SetReal`], with `value` pointing to `nvr` string pointers.
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    const F: Func = Func::SetString;
    guarded(c, F, |inst| {
        // SAFETY: FMI array arguments of nvr elements.
        let vrs = need!(inst, F, unsafe { slice_in(vr, nvr) }, "vr");
        // SAFETY: as above.
        let _vals = need!(inst, F, unsafe { slice_in(value, nvr) }, "value");
        inst.set_string(vrs)
    })
}

// ---------------------------------------------------------------- FMU states

/// Saves the instance's state into `*FMUstate`: a new state if it is NULL, else the state
/// it points to (which must be one of this FMU's).
///
/// # Safety
/// `FMUstate` must point to a writable fmi2FMUstate.
pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    const F: Func = Func::GetFmuState;
    guarded(c, F, |inst| {
        // SAFETY: the importer passes a valid fmi2FMUstate* (FMI 2.0).
        let slot = need!(inst, F, unsafe { FMUstate.as_mut() }, "FMUstate");
        let snap = match inst.get_fmu_state() {
            Ok(s) => s,
            Err(e) => return e,
        };
        if slot.is_null() {
            *slot = new_state(c, snap);
        } else {
            // SAFETY: followed only if registered (this FMU made it and has not freed it).
            match unsafe { state(c, *slot) } {
                Ok(b) => *b = snap,
                Err(why) => return not_ours(inst, F, "*FMUstate", why),
            }
        }
        Status::Ok
    })
}

/// # Safety
/// `FMUstate` must be NULL or a value this FMU returned (anything else is refused).
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    const F: Func = Func::SetFmuState;
    guarded(c, F, |inst| {
        // SAFETY: followed only if registered.
        match unsafe { state(c, FMUstate) } {
            Ok(b) => inst.set_fmu_state(&**b),
            Err(why) => not_ours(inst, F, "FMUstate", why),
        }
    })
}

/// Frees `*FMUstate` and sets it to NULL (a NULL state is fine).
///
/// # Safety
/// `FMUstate` must point to a writable fmi2FMUstate.
pub unsafe extern "C" fn fmi2FreeFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    const F: Func = Func::FreeFmuState;
    guarded(c, F, |inst| {
        // SAFETY: the importer passes a valid fmi2FMUstate*.
        let slot = need!(inst, F, unsafe { FMUstate.as_mut() }, "FMUstate");
        if slot.is_null() {
            return Status::Ok;
        }
        // SAFETY: only checks the registry.
        if let Err(why) = unsafe { state(c, *slot) } {
            return not_ours(inst, F, "*FMUstate", why);
        }
        REGISTRY.free_state(c, *slot);
        *slot = std::ptr::null_mut();
        Status::Ok
    })
}

/// # Safety
/// `size` must point to a writable size_t; `FMUstate` as in [`fmi2SetFMUstate`].
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    const F: Func = Func::SerializedFmuStateSize;
    guarded(c, F, |inst| {
        // SAFETY: the importer passes a valid size_t*.
        let size = need!(inst, F, unsafe { size.as_mut() }, "size");
        // SAFETY: followed only if registered.
        let b = match unsafe { state(c, FMUstate) } {
            Ok(b) => b,
            Err(why) => return not_ours(inst, F, "FMUstate", why),
        };
        *size = b.serialize().len();
        Status::Ok
    })
}

/// # Safety
/// `serializedState` must point to `size` writable bytes; `FMUstate` as in
/// [`fmi2SetFMUstate`].
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    const F: Func = Func::SerializeFmuState;
    guarded(c, F, |inst| {
        // SAFETY: followed only if registered.
        let b = match unsafe { state(c, FMUstate) } {
            Ok(b) => b,
            Err(why) => return not_ours(inst, F, "FMUstate", why),
        };
        let bytes = b.serialize();
        if size != bytes.len() {
            let msg = format!("size {size} differs from fmi2SerializedFMUstateSize's {}", bytes.len());
            return inst.bad_argument(Fmi2::name(F), &msg);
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

/// Checks a serialized state as strictly as the setters would check its values, and stores
/// it into `*FMUstate` (a new state if NULL).
///
/// # Safety
/// `serializedState` must point to `size` readable bytes; `FMUstate` to a writable
/// fmi2FMUstate.
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    const F: Func = Func::DeSerializeFmuState;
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
                // SAFETY: followed only if registered to this instance; reuse it. Any other
                // value but another instance's state gets a new state (as NULL does).
                match unsafe { state(c, *slot) } {
                    Ok(b) => *b = snap,
                    Err(NotOurs::OtherInstance) => return not_ours(inst, F, "*FMUstate", NotOurs::OtherInstance),
                    Err(NotOurs::Unknown) => *slot = new_state(c, snap),
                }
                Status::Ok
            }
            Err(e) => e,
        }
    })
}

// ---------------------------------------------------------------- not provided

const NO_DERIVATIVES: &str =
    "not provided: this FMU declares providesDirectionalDerivative=\"false\" and maxOutputDerivativeOrder=\"0\"";

/// Not provided (fmi2Error after the state check).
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
    const F: Func = Func::GetDirectionalDerivative;
    guarded(c, F, |inst| inst.unsupported(F, NO_DERIVATIVES))
}

/// Not provided (fmi2Error after the state check).
pub extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    let _ = (vr, nvr, order, value);
    const F: Func = Func::SetRealInputDerivatives;
    guarded(c, F, |inst| {
        inst.unsupported(
            F,
            "not provided: canInterpolateInputs=\"false\", inputs are held constant over a step",
        )
    })
}

/// Not provided (fmi2Error after the state check).
pub extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *mut fmi2Real,
) -> fmi2Status {
    let _ = (vr, nvr, order, value);
    const F: Func = Func::GetRealOutputDerivatives;
    guarded(c, F, |inst| inst.unsupported(F, NO_DERIVATIVES))
}

// ---------------------------------------------------------------- stepping and status

/// Integrates from `currentCommunicationPoint` (which must be the instance's time) over
/// `communicationStepSize` seconds, landing exactly on the end.
pub extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    let _ = noSetFMUStatePriorToCurrentPoint;
    guarded(c, Func::DoStep, |inst| {
        inst.do_step(currentCommunicationPoint, communicationStepSize)
    })
}

/// Never allowed: fmi2DoStep is synchronous, so no step is ever in progress.
pub extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    const F: Func = Func::CancelStep;
    guarded(c, F, |inst| {
        inst.unsupported(
            F,
            "not provided: fmi2DoStep is synchronous (canRunAsynchronuously=\"false\"), so no step is ever in progress",
        )
    })
}

/// One status getter: a kind this getter does not provide is fmi2Discard (the instance is
/// unchanged); `write` stores a provided value.
fn status_query(
    c: fmi2Component,
    func: Func,
    kind: fmi2StatusKind,
    write: impl FnOnce(&mut dyn Component, StatusValue) -> Status,
) -> fmi2Status {
    guarded(c, func, |inst| match inst.get_status(func, kind) {
        Ok(v) => write(inst, v),
        Err(e) => e,
    })
}

/// fmi2DoStepStatus: the status of the last fmi2DoStep.
///
/// # Safety
/// `value` must point to a writable fmi2Status.
pub unsafe extern "C" fn fmi2GetStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Status) -> fmi2Status {
    const F: Func = Func::GetStatus;
    status_query(c, F, s, |inst, v| {
        // SAFETY: the importer passes a valid fmi2Status*.
        let out = need!(inst, F, unsafe { value.as_mut() }, "value");
        if let StatusValue::Status(st) = v {
            *out = st as fmi2Status;
        }
        Status::Ok
    })
}

/// fmi2LastSuccessfulTime: the last time the integration reached (after a Discard, where the
/// state stays).
///
/// # Safety
/// `value` must point to a writable fmi2Real.
pub unsafe extern "C" fn fmi2GetRealStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status {
    const F: Func = Func::GetRealStatus;
    status_query(c, F, s, |inst, v| {
        // SAFETY: the importer passes a valid fmi2Real*.
        let out = need!(inst, F, unsafe { value.as_mut() }, "value");
        if let StatusValue::Real(t) = v {
            *out = t;
        }
        Status::Ok
    })
}

/// There are no Integer statuses in FMI 2.0: fmi2Discard for every kind.
///
/// # Safety
/// `value` is not written.
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    let _ = value;
    status_query(c, Func::GetIntegerStatus, s, |_, _| Status::Ok)
}

/// fmi2Terminated: true once a step was discarded (the integration cannot go on).
///
/// # Safety
/// `value` must point to a writable fmi2Boolean.
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    const F: Func = Func::GetBooleanStatus;
    status_query(c, F, s, |inst, v| {
        // SAFETY: the importer passes a valid fmi2Boolean*.
        let out = need!(inst, F, unsafe { value.as_mut() }, "value");
        if let StatusValue::Boolean(b) = v {
            *out = if b { FMI2_TRUE } else { FMI2_FALSE };
        }
        Status::Ok
    })
}

/// fmi2PendingStatus only, and no step is ever pending: fmi2Discard.
///
/// # Safety
/// `value` is not written.
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    let _ = value;
    status_query(c, Func::GetStringStatus, s, |_, _| Status::Ok)
}

// ---------------------------------------------------------------- Model Exchange

fn flag(b: bool) -> fmi2Boolean {
    if b { FMI2_TRUE } else { FMI2_FALSE }
}

/// Event Mode, from Continuous-Time Mode (a state, time or step event).
pub extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
    guarded(c, Func::EnterEventMode, |inst| inst.enter_event_mode())
}

/// The discrete update of Event Mode: the contact modes switch here, and nowhere else.
///
/// # Safety
/// `fmi2eventInfo` must point to a writable fmi2EventInfo.
pub unsafe extern "C" fn fmi2NewDiscreteStates(c: fmi2Component, fmi2eventInfo: *mut fmi2EventInfo) -> fmi2Status {
    const F: Func = Func::UpdateDiscreteStates;
    guarded(c, F, |inst| {
        // SAFETY: the importer passes a valid fmi2EventInfo*.
        let info = need!(inst, F, unsafe { fmi2eventInfo.as_mut() }, "fmi2eventInfo");
        match inst.new_discrete_states() {
            Ok(u) => {
                *info = fmi2EventInfo {
                    newDiscreteStatesNeeded: FMI2_FALSE,
                    terminateSimulation: flag(u.terminate),
                    nominalsOfContinuousStatesChanged: flag(u.nominals_changed),
                    valuesOfContinuousStatesChanged: flag(u.values_changed),
                    nextEventTimeDefined: flag(u.next_time.is_some()),
                    nextEventTime: u.next_time.unwrap_or(0.0),
                };
                Status::Ok
            }
            Err(s) => s,
        }
    })
}

pub extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
    guarded(c, Func::ModelExchange(MeFunc::EnterContinuousTimeMode), |inst| {
        inst.enter_continuous_time_mode()
    })
}

/// # Safety
/// `enterEventMode` and `terminateSimulation` must point to writable fmi2Booleans.
pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
    c: fmi2Component,
    noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
    enterEventMode: *mut fmi2Boolean,
    terminateSimulation: *mut fmi2Boolean,
) -> fmi2Status {
    const F: Func = Func::ModelExchange(MeFunc::CompletedIntegratorStep);
    let _ = noSetFMUStatePriorToCurrentPoint;
    guarded(c, F, |inst| {
        // SAFETY: the importer passes valid pointers.
        let enter = need!(inst, F, unsafe { enterEventMode.as_mut() }, "enterEventMode");
        // SAFETY: as above.
        let terminate = need!(inst, F, unsafe { terminateSimulation.as_mut() }, "terminateSimulation");
        match inst.completed_integrator_step() {
            Ok((e, t)) => {
                *enter = flag(e);
                *terminate = flag(t);
                Status::Ok
            }
            Err(s) => s,
        }
    })
}

pub extern "C" fn fmi2SetTime(c: fmi2Component, time: fmi2Real) -> fmi2Status {
    guarded(c, Func::ModelExchange(MeFunc::SetTime), |inst| inst.set_time(time))
}

/// # Safety
/// `x` must point to `nx` readable reals.
pub unsafe extern "C" fn fmi2SetContinuousStates(c: fmi2Component, x: *const fmi2Real, nx: usize) -> fmi2Status {
    const F: Func = Func::ModelExchange(MeFunc::SetContinuousStates);
    guarded(c, F, |inst| {
        // SAFETY: an FMI array of nx elements.
        let x = need!(inst, F, unsafe { slice_in(x, nx) }, "x");
        inst.set_continuous_states(x)
    })
}

/// The four getters of the continuous part, one body.
///
/// # Safety
/// `out` must point to `n` writable reals.
unsafe fn continuous(c: fmi2Component, which: MeFunc, out: *mut fmi2Real, n: usize) -> fmi2Status {
    let f = Func::ModelExchange(which);
    guarded(c, f, |inst| {
        // SAFETY: an FMI array of n elements.
        match unsafe { slice_out(out, n) } {
            Some(out) => inst.get_continuous(which, out),
            None => inst.bad_argument(Fmi2::name(f), "the array is a null pointer"),
        }
    })
}

/// # Safety
/// `derivatives` must point to `nx` writable reals.
pub unsafe extern "C" fn fmi2GetDerivatives(c: fmi2Component, derivatives: *mut fmi2Real, nx: usize) -> fmi2Status {
    // SAFETY: passed on.
    unsafe { continuous(c, MeFunc::GetContinuousStateDerivatives, derivatives, nx) }
}

/// The switching functions as continuous residuals (never exactly 0).
///
/// # Safety
/// `eventIndicators` must point to `ni` writable reals.
pub unsafe extern "C" fn fmi2GetEventIndicators(
    c: fmi2Component,
    eventIndicators: *mut fmi2Real,
    ni: usize,
) -> fmi2Status {
    // SAFETY: passed on.
    unsafe { continuous(c, MeFunc::GetEventIndicators, eventIndicators, ni) }
}

/// # Safety
/// `x` must point to `nx` writable reals.
pub unsafe extern "C" fn fmi2GetContinuousStates(c: fmi2Component, x: *mut fmi2Real, nx: usize) -> fmi2Status {
    // SAFETY: passed on.
    unsafe { continuous(c, MeFunc::GetContinuousStates, x, nx) }
}

/// # Safety
/// `x_nominal` must point to `nx` writable reals.
pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
    c: fmi2Component,
    x_nominal: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    // SAFETY: passed on.
    unsafe { continuous(c, MeFunc::GetNominalsOfContinuousStates, x_nominal, nx) }
}
