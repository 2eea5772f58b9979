//! The exports of an FMU binary: [`register_fmu!`](crate::register_fmu) defines the 44
//! `fmi2*` and 75 `fmi3*` functions of the standard in the crate that builds the binary, each
//! forwarding to this crate's implementation (`ffi.rs`, `fmi3/ffi.rs`) with the registered
//! model. Nothing else is exported, and no function of the binary is looked up through the
//! dynamic linker: a process that has loaded other FMUs on this layer (Motor, Load, the C
//! library) with global binding cannot make one binary run another's model (issue 29).
//!
//! The list below is the standard's, in the order of its headers (`fmi2FunctionTypes.h`,
//! `fmi3FunctionTypes.h`); `tests/python/test_exports.py` checks each binary's symbol table
//! against those headers.

#![allow(unsafe_code)]

/// What the exports call: the implementations of both versions.
#[doc(hidden)]
#[allow(ambiguous_glob_reexports)]
pub mod imp {
    pub use crate::fmi2::ffi::*;
    pub use crate::fmi3::ffi::*;
}

/// The C types of both versions, which the exports take (and [`register_fmu!`](crate::register_fmu)
/// re-exports beside them).
pub mod types {
    pub use crate::fmi2::ffi::types::*;
    pub use crate::fmi3::ffi::types::*;
    pub use std::ffi::c_char;
}

/// One export: `fmu` marks a function that is passed the registered model, `unsafe` one whose
/// contract is the caller's (the implementation's `# Safety` section), `safe` one without.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi_export {
    ($fmu:path; fmu unsafe $name:ident($($a:ident: $t:ty),*) -> $r:ty) => {
        #[doc = concat!("`", stringify!($name), "` of the registered model.")]
        ///
        /// # Safety
        /// As the `fmi` crate's implementation of the same name.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name($($a: $t),*) -> $r {
            // SAFETY: the caller's arguments, passed on unchanged under the same contract.
            unsafe { $crate::exports::imp::$name(&$fmu, $($a),*) }
        }
    };
    ($fmu:path; unsafe $name:ident($($a:ident: $t:ty),*) $(-> $r:ty)?) => {
        #[doc = concat!("`", stringify!($name), "` of the registered model.")]
        ///
        /// # Safety
        /// As the `fmi` crate's implementation of the same name.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name($($a: $t),*) $(-> $r)? {
            // SAFETY: the caller's arguments, passed on unchanged under the same contract.
            unsafe { $crate::exports::imp::$name($($a),*) }
        }
    };
    ($fmu:path; safe $name:ident($($a:ident: $t:ty),*) $(-> $r:ty)?) => {
        #[doc = concat!("`", stringify!($name), "` of the registered model.")]
        #[unsafe(no_mangle)]
        pub extern "C" fn $name($($a: $t),*) $(-> $r)? {
            $crate::exports::imp::$name($($a),*)
        }
    };
}

/// Every function of FMI 2.0 and FMI 3.0, exported over the model `$fmu` (a static
/// [`Fmu`](crate::fmi2::ffi::Fmu)).
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi_exports {
    ($fmu:path) => {
        $crate::__fmi_export! { $fmu; safe fmi2GetTypesPlatform() -> *const c_char }
        $crate::__fmi_export! { $fmu; safe fmi2GetVersion() -> *const c_char }
        $crate::__fmi_export! { $fmu; unsafe fmi2SetDebugLogging(c: fmi2Component, loggingOn: fmi2Boolean, nCategories: usize, categories: *const fmi2String) -> fmi2Status }
        $crate::__fmi_export! { $fmu; fmu unsafe fmi2Instantiate(instanceName: fmi2String, fmuType: fmi2Type, fmuGUID: fmi2String, fmuResourceLocation: fmi2String, functions: *const fmi2CallbackFunctions, visible: fmi2Boolean, loggingOn: fmi2Boolean) -> fmi2Component }
        $crate::__fmi_export! { $fmu; unsafe fmi2FreeInstance(c: fmi2Component) }
        $crate::__fmi_export! { $fmu; safe fmi2SetupExperiment(c: fmi2Component, toleranceDefined: fmi2Boolean, tolerance: fmi2Real, startTime: fmi2Real, stopTimeDefined: fmi2Boolean, stopTime: fmi2Real) -> fmi2Status }
        $crate::__fmi_export! { $fmu; safe fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status }
        $crate::__fmi_export! { $fmu; safe fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status }
        $crate::__fmi_export! { $fmu; safe fmi2Terminate(c: fmi2Component) -> fmi2Status }
        $crate::__fmi_export! { $fmu; safe fmi2Reset(c: fmi2Component) -> fmi2Status }
        $crate::__fmi_export! { $fmu; unsafe fmi2GetReal(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Real) -> fmi2Status }
        $crate::__fmi_export! { $fmu; unsafe fmi2GetInteger(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Integer) -> fmi2Status }
        $crate::__fmi_export! { $fmu; unsafe fmi2GetBoolean(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Boolean) -> fmi2Status }
        $crate::__fmi_export! { $fmu; unsafe fmi2GetString(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2String) -> fmi2Status }
        $crate::__fmi_export! { $fmu; unsafe fmi2SetReal(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Real) -> fmi2Status }
        $crate::__fmi_export! { $fmu; unsafe fmi2SetInteger(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Integer) -> fmi2Status }
        $crate::__fmi_export! { $fmu; unsafe fmi2SetBoolean(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Boolean) -> fmi2Status }
        $crate::__fmi_export! { $fmu; unsafe fmi2SetString(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2String) -> fmi2Status }
        $crate::__fmi_export! { $fmu; unsafe fmi2GetFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status }
        $crate::__fmi_export! { $fmu; unsafe fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status }
        $crate::__fmi_export! { $fmu; unsafe fmi2FreeFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status }
        $crate::__fmi_export! { $fmu; unsafe fmi2SerializedFMUstateSize(c: fmi2Component, FMUstate: fmi2FMUstate, size: *mut usize) -> fmi2Status }
        $crate::__fmi_export! { $fmu; unsafe fmi2SerializeFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate, serializedState: *mut fmi2Byte, size: usize) -> fmi2Status }
        $crate::__fmi_export! { $fmu; unsafe fmi2DeSerializeFMUstate(c: fmi2Component, serializedState: *const fmi2Byte, size: usize, FMUstate: *mut fmi2FMUstate) -> fmi2Status }
        $crate::__fmi_export! { $fmu; safe fmi2GetDirectionalDerivative(c: fmi2Component, vUnknown_ref: *const fmi2ValueReference, nUnknown: usize, vKnown_ref: *const fmi2ValueReference, nKnown: usize, dvKnown: *const fmi2Real, dvUnknown: *mut fmi2Real) -> fmi2Status }
        $crate::__fmi_export! { $fmu; safe fmi2EnterEventMode(c: fmi2Component) -> fmi2Status }
        $crate::__fmi_export! { $fmu; unsafe fmi2NewDiscreteStates(c: fmi2Component, fmi2eventInfo: *mut fmi2EventInfo) -> fmi2Status }
        $crate::__fmi_export! { $fmu; safe fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status }
        $crate::__fmi_export! { $fmu; unsafe fmi2CompletedIntegratorStep(c: fmi2Component, noSetFMUStatePriorToCurrentPoint: fmi2Boolean, enterEventMode: *mut fmi2Boolean, terminateSimulation: *mut fmi2Boolean) -> fmi2Status }
        $crate::__fmi_export! { $fmu; safe fmi2SetTime(c: fmi2Component, time: fmi2Real) -> fmi2Status }
        $crate::__fmi_export! { $fmu; unsafe fmi2SetContinuousStates(c: fmi2Component, x: *const fmi2Real, nx: usize) -> fmi2Status }
        $crate::__fmi_export! { $fmu; unsafe fmi2GetDerivatives(c: fmi2Component, derivatives: *mut fmi2Real, nx: usize) -> fmi2Status }
        $crate::__fmi_export! { $fmu; unsafe fmi2GetEventIndicators(c: fmi2Component, eventIndicators: *mut fmi2Real, ni: usize) -> fmi2Status }
        $crate::__fmi_export! { $fmu; unsafe fmi2GetContinuousStates(c: fmi2Component, x: *mut fmi2Real, nx: usize) -> fmi2Status }
        $crate::__fmi_export! { $fmu; unsafe fmi2GetNominalsOfContinuousStates(c: fmi2Component, x_nominal: *mut fmi2Real, nx: usize) -> fmi2Status }
        $crate::__fmi_export! { $fmu; safe fmi2SetRealInputDerivatives(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, order: *const fmi2Integer, value: *const fmi2Real) -> fmi2Status }
        $crate::__fmi_export! { $fmu; safe fmi2GetRealOutputDerivatives(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, order: *const fmi2Integer, value: *mut fmi2Real) -> fmi2Status }
        $crate::__fmi_export! { $fmu; safe fmi2DoStep(c: fmi2Component, currentCommunicationPoint: fmi2Real, communicationStepSize: fmi2Real, noSetFMUStatePriorToCurrentPoint: fmi2Boolean) -> fmi2Status }
        $crate::__fmi_export! { $fmu; safe fmi2CancelStep(c: fmi2Component) -> fmi2Status }
        $crate::__fmi_export! { $fmu; unsafe fmi2GetStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Status) -> fmi2Status }
        $crate::__fmi_export! { $fmu; unsafe fmi2GetRealStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status }
        $crate::__fmi_export! { $fmu; unsafe fmi2GetIntegerStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Integer) -> fmi2Status }
        $crate::__fmi_export! { $fmu; unsafe fmi2GetBooleanStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Boolean) -> fmi2Status }
        $crate::__fmi_export! { $fmu; unsafe fmi2GetStringStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2String) -> fmi2Status }
        $crate::__fmi_export! { $fmu; safe fmi3GetVersion() -> *const c_char }
        $crate::__fmi_export! { $fmu; unsafe fmi3SetDebugLogging(instance: fmi3Instance, loggingOn: fmi3Boolean, nCategories: usize, categories: *const fmi3String) -> fmi3Status }
        $crate::__fmi_export! { $fmu; fmu unsafe fmi3InstantiateModelExchange(instanceName: fmi3String, instantiationToken: fmi3String, resourcePath: fmi3String, visible: fmi3Boolean, loggingOn: fmi3Boolean, instanceEnvironment: fmi3InstanceEnvironment, logMessage: fmi3LogMessageCallback) -> fmi3Instance }
        $crate::__fmi_export! { $fmu; fmu unsafe fmi3InstantiateCoSimulation(instanceName: fmi3String, instantiationToken: fmi3String, resourcePath: fmi3String, visible: fmi3Boolean, loggingOn: fmi3Boolean, eventModeUsed: fmi3Boolean, earlyReturnAllowed: fmi3Boolean, requiredIntermediateVariables: *const fmi3ValueReference, nRequiredIntermediateVariables: usize, instanceEnvironment: fmi3InstanceEnvironment, logMessage: fmi3LogMessageCallback, intermediateUpdate: fmi3IntermediateUpdateCallback) -> fmi3Instance }
        $crate::__fmi_export! { $fmu; fmu unsafe fmi3InstantiateScheduledExecution(instanceName: fmi3String, instantiationToken: fmi3String, resourcePath: fmi3String, visible: fmi3Boolean, loggingOn: fmi3Boolean, instanceEnvironment: fmi3InstanceEnvironment, logMessage: fmi3LogMessageCallback, clockUpdate: fmi3ClockUpdateCallback, lockPreemption: fmi3LockPreemptionCallback, unlockPreemption: fmi3UnlockPreemptionCallback) -> fmi3Instance }
        $crate::__fmi_export! { $fmu; unsafe fmi3FreeInstance(instance: fmi3Instance) }
        $crate::__fmi_export! { $fmu; safe fmi3EnterInitializationMode(instance: fmi3Instance, toleranceDefined: fmi3Boolean, tolerance: fmi3Float64, startTime: fmi3Float64, stopTimeDefined: fmi3Boolean, stopTime: fmi3Float64) -> fmi3Status }
        $crate::__fmi_export! { $fmu; safe fmi3ExitInitializationMode(instance: fmi3Instance) -> fmi3Status }
        $crate::__fmi_export! { $fmu; safe fmi3EnterEventMode(instance: fmi3Instance) -> fmi3Status }
        $crate::__fmi_export! { $fmu; safe fmi3Terminate(instance: fmi3Instance) -> fmi3Status }
        $crate::__fmi_export! { $fmu; safe fmi3Reset(instance: fmi3Instance) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3GetFloat32(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Float32, nValues: usize) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3GetFloat64(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Float64, nValues: usize) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3GetInt8(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Int8, nValues: usize) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3GetUInt8(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3UInt8, nValues: usize) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3GetInt16(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Int16, nValues: usize) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3GetUInt16(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3UInt16, nValues: usize) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3GetInt32(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Int32, nValues: usize) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3GetUInt32(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3UInt32, nValues: usize) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3GetInt64(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Int64, nValues: usize) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3GetUInt64(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3UInt64, nValues: usize) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3GetBoolean(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Boolean, nValues: usize) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3GetString(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3String, nValues: usize) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3GetBinary(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, valueSizes: *mut usize, values: *mut fmi3Binary, nValues: usize) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3GetClock(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Clock) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3SetFloat32(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Float32, nValues: usize) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3SetFloat64(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Float64, nValues: usize) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3SetInt8(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Int8, nValues: usize) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3SetUInt8(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3UInt8, nValues: usize) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3SetInt16(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Int16, nValues: usize) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3SetUInt16(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3UInt16, nValues: usize) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3SetInt32(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Int32, nValues: usize) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3SetUInt32(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3UInt32, nValues: usize) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3SetInt64(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Int64, nValues: usize) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3SetUInt64(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3UInt64, nValues: usize) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3SetBoolean(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Boolean, nValues: usize) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3SetString(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3String, nValues: usize) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3SetBinary(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, valueSizes: *const usize, values: *const fmi3Binary, nValues: usize) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3SetClock(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Clock) -> fmi3Status }
        $crate::__fmi_export! { $fmu; safe fmi3GetNumberOfVariableDependencies(instance: fmi3Instance, valueReference: fmi3ValueReference, nDependencies: *mut usize) -> fmi3Status }
        $crate::__fmi_export! { $fmu; safe fmi3GetVariableDependencies(instance: fmi3Instance, dependent: fmi3ValueReference, elementIndicesOfDependent: *mut usize, independents: *mut fmi3ValueReference, elementIndicesOfIndependents: *mut usize, dependencyKinds: *mut fmi3DependencyKind, nDependencies: usize) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3GetFMUState(instance: fmi3Instance, FMUState: *mut fmi3FMUState) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3SetFMUState(instance: fmi3Instance, FMUState: fmi3FMUState) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3FreeFMUState(instance: fmi3Instance, FMUState: *mut fmi3FMUState) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3SerializedFMUStateSize(instance: fmi3Instance, FMUState: fmi3FMUState, size: *mut usize) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3SerializeFMUState(instance: fmi3Instance, FMUState: fmi3FMUState, serializedState: *mut fmi3Byte, size: usize) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3DeserializeFMUState(instance: fmi3Instance, serializedState: *const fmi3Byte, size: usize, FMUState: *mut fmi3FMUState) -> fmi3Status }
        $crate::__fmi_export! { $fmu; safe fmi3GetDirectionalDerivative(instance: fmi3Instance, unknowns: *const fmi3ValueReference, nUnknowns: usize, knowns: *const fmi3ValueReference, nKnowns: usize, seed: *const fmi3Float64, nSeed: usize, sensitivity: *mut fmi3Float64, nSensitivity: usize) -> fmi3Status }
        $crate::__fmi_export! { $fmu; safe fmi3GetAdjointDerivative(instance: fmi3Instance, unknowns: *const fmi3ValueReference, nUnknowns: usize, knowns: *const fmi3ValueReference, nKnowns: usize, seed: *const fmi3Float64, nSeed: usize, sensitivity: *mut fmi3Float64, nSensitivity: usize) -> fmi3Status }
        $crate::__fmi_export! { $fmu; safe fmi3EnterConfigurationMode(instance: fmi3Instance) -> fmi3Status }
        $crate::__fmi_export! { $fmu; safe fmi3ExitConfigurationMode(instance: fmi3Instance) -> fmi3Status }
        $crate::__fmi_export! { $fmu; safe fmi3GetIntervalDecimal(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, intervals: *mut fmi3Float64, qualifiers: *mut fmi3IntervalQualifier) -> fmi3Status }
        $crate::__fmi_export! { $fmu; safe fmi3GetIntervalFraction(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, counters: *mut fmi3UInt64, resolutions: *mut fmi3UInt64, qualifiers: *mut fmi3IntervalQualifier) -> fmi3Status }
        $crate::__fmi_export! { $fmu; safe fmi3GetShiftDecimal(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, shifts: *mut fmi3Float64) -> fmi3Status }
        $crate::__fmi_export! { $fmu; safe fmi3GetShiftFraction(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, counters: *mut fmi3UInt64, resolutions: *mut fmi3UInt64) -> fmi3Status }
        $crate::__fmi_export! { $fmu; safe fmi3SetIntervalDecimal(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, intervals: *const fmi3Float64) -> fmi3Status }
        $crate::__fmi_export! { $fmu; safe fmi3SetIntervalFraction(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, counters: *const fmi3UInt64, resolutions: *const fmi3UInt64) -> fmi3Status }
        $crate::__fmi_export! { $fmu; safe fmi3SetShiftDecimal(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, shifts: *const fmi3Float64) -> fmi3Status }
        $crate::__fmi_export! { $fmu; safe fmi3SetShiftFraction(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, counters: *const fmi3UInt64, resolutions: *const fmi3UInt64) -> fmi3Status }
        $crate::__fmi_export! { $fmu; safe fmi3EvaluateDiscreteStates(instance: fmi3Instance) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3UpdateDiscreteStates(instance: fmi3Instance, discreteStatesNeedUpdate: *mut fmi3Boolean, terminateSimulation: *mut fmi3Boolean, nominalsOfContinuousStatesChanged: *mut fmi3Boolean, valuesOfContinuousStatesChanged: *mut fmi3Boolean, nextEventTimeDefined: *mut fmi3Boolean, nextEventTime: *mut fmi3Float64) -> fmi3Status }
        $crate::__fmi_export! { $fmu; safe fmi3EnterContinuousTimeMode(instance: fmi3Instance) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3CompletedIntegratorStep(instance: fmi3Instance, noSetFMUStatePriorToCurrentPoint: fmi3Boolean, enterEventMode: *mut fmi3Boolean, terminateSimulation: *mut fmi3Boolean) -> fmi3Status }
        $crate::__fmi_export! { $fmu; safe fmi3SetTime(instance: fmi3Instance, time: fmi3Float64) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3SetContinuousStates(instance: fmi3Instance, continuousStates: *const fmi3Float64, nContinuousStates: usize) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3GetContinuousStateDerivatives(instance: fmi3Instance, derivatives: *mut fmi3Float64, nContinuousStates: usize) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3GetEventIndicators(instance: fmi3Instance, eventIndicators: *mut fmi3Float64, nEventIndicators: usize) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3GetContinuousStates(instance: fmi3Instance, continuousStates: *mut fmi3Float64, nContinuousStates: usize) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3GetNominalsOfContinuousStates(instance: fmi3Instance, nominals: *mut fmi3Float64, nContinuousStates: usize) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3GetNumberOfEventIndicators(instance: fmi3Instance, nEventIndicators: *mut usize) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3GetNumberOfContinuousStates(instance: fmi3Instance, nContinuousStates: *mut usize) -> fmi3Status }
        $crate::__fmi_export! { $fmu; safe fmi3EnterStepMode(instance: fmi3Instance) -> fmi3Status }
        $crate::__fmi_export! { $fmu; safe fmi3GetOutputDerivatives(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, orders: *const fmi3Int32, values: *mut fmi3Float64, nValues: usize) -> fmi3Status }
        $crate::__fmi_export! { $fmu; unsafe fmi3DoStep(instance: fmi3Instance, currentCommunicationPoint: fmi3Float64, communicationStepSize: fmi3Float64, noSetFMUStatePriorToCurrentPoint: fmi3Boolean, eventHandlingNeeded: *mut fmi3Boolean, terminateSimulation: *mut fmi3Boolean, earlyReturn: *mut fmi3Boolean, lastSuccessfulTime: *mut fmi3Float64) -> fmi3Status }
        $crate::__fmi_export! { $fmu; safe fmi3ActivateModelPartition(instance: fmi3Instance, clockReference: fmi3ValueReference, activationTime: fmi3Float64) -> fmi3Status }
    };
}

/// Registers `$model` (an [`FmuModel`](crate::FmuModel)) as the model behind this binary:
/// defines the standard's `fmi2*` and `fmi3*` functions here, in the crate that builds the
/// FMU's `cdylib`, and nothing else. Write it once, at the root of that crate; the exports
/// are also callable from Rust as `crate::fmi2DoStep` and so on (tests, the fuzzer).
#[macro_export]
macro_rules! register_fmu {
    ($model:ty) => {
        /// The model behind this binary's exports.
        static FMI_REGISTERED_FMU: $crate::fmi2::ffi::Fmu = $crate::fmi2::ffi::Fmu::of::<$model>();

        /// The standard's functions of this FMU binary (see the `fmi` crate's `exports`).
        #[doc(hidden)]
        #[allow(non_snake_case, clippy::missing_safety_doc)]
        pub mod fmi_exports {
            pub use $crate::exports::types::*;
            $crate::__fmi_exports!(super::FMI_REGISTERED_FMU);
        }
        pub use fmi_exports::*;
    };
}
