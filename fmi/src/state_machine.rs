//! The state machine as data, for both FMI versions: the statuses, the states as bits (so
//! that a set of states is a mask), the operations an API's functions perform, and which
//! states a saved FMU state may restore.
//!
//! One [`Func`] per operation, shared by the FMI versions (fmi2GetReal and fmi3GetFloat64 are
//! both [`Func::GetReal`]); a [`Standard`] names each and gives its mask: FMI 2.0's in
//! `fmi2/state_machine.rs`, FMI 3.0's in `fmi3/state_machine.rs`. The reachable states of
//! FMI 3.0 Co-Simulation without Event Mode map one to one onto FMI 2.0's (Step Mode is
//! StepComplete's bit, Step Discarded StepFailed's), so one instance type serves both.

use crate::description::Kind;

/// Where in the FMI state machine a saved state was taken, as far as a model cares.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SavedIn {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    /// Model Exchange's modes.
    EventMode,
    ContinuousTimeMode,
}

impl SavedIn {
    /// After ExitInitializationMode.
    pub fn initialized(self) -> bool {
        !matches!(self, SavedIn::Instantiated | SavedIn::InitializationMode)
    }
}

/// fmi2Status.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
#[repr(i32)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
    Pending = 5,
}

/// FMI 2.0 Co-Simulation states, as bits so that a set of states is a mask.
pub mod st {
    pub const INSTANTIATED: u16 = 1 << 0;
    pub const INITIALIZATION_MODE: u16 = 1 << 1;
    pub const STEP_COMPLETE: u16 = 1 << 2;
    pub const STEP_IN_PROGRESS: u16 = 1 << 3;
    pub const STEP_FAILED: u16 = 1 << 4;
    pub const STEP_CANCELED: u16 = 1 << 5;
    pub const TERMINATED: u16 = 1 << 6;
    pub const ERROR: u16 = 1 << 7;
    pub const FATAL: u16 = 1 << 8;
    /// Model Exchange's modes (FMI 2.0.4 §3.2.3): discrete changes, and integration.
    pub const EVENT_MODE: u16 = 1 << 9;
    pub const CONTINUOUS_TIME_MODE: u16 = 1 << 10;

    /// The FMI 2.0 name of a state.
    pub fn name(s: u16) -> &'static str {
        match s {
            INSTANTIATED => "Instantiated",
            INITIALIZATION_MODE => "InitializationMode",
            STEP_COMPLETE => "StepComplete",
            STEP_IN_PROGRESS => "StepInProgress",
            STEP_FAILED => "StepFailed",
            STEP_CANCELED => "StepCanceled",
            TERMINATED => "Terminated",
            ERROR => "Error",
            FATAL => "Fatal",
            EVENT_MODE => "EventMode",
            CONTINUOUS_TIME_MODE => "ContinuousTimeMode",
            _ => "invalid",
        }
    }

    /// True for exactly one state bit.
    pub fn is_state(s: u16) -> bool {
        s.count_ones() == 1 && s <= CONTINUOUS_TIME_MODE
    }
}

/// The functions of the Co-Simulation API that act on an instance, each with the states it
/// may be called in (FMI 2.0.4, section 4.2.4, the table of the Co-Simulation state machine).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Func {
    SetDebugLogging,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFmuState,
    SetFmuState,
    FreeFmuState,
    SerializedFmuStateSize,
    SerializeFmuState,
    DeSerializeFmuState,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
    // FMI 3.0 only: the types this layer has no variables of, Enumerations (Int64), and the
    // capabilities an FMU on it does not have.
    GetInt64,
    SetInt64,
    GetOtherType(OtherType),
    SetOtherType(OtherType),
    GetVariableDependencies,
    GetNumberOfVariableDependencies,
    GetAdjointDerivative,
    EnterConfigurationMode,
    ExitConfigurationMode,
    Clock(ClockFunc),
    EvaluateDiscreteStates,
    UpdateDiscreteStates,
    EnterEventMode,
    EnterStepMode,
    ActivateModelPartition,
    ModelExchange(MeFunc),
}

/// The FMI 3.0 variable types this layer has no variables of.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum OtherType {
    Float32,
    Int8,
    UInt8,
    Int16,
    UInt16,
    UInt32,
    UInt64,
    Binary,
    Clock,
}

/// FMI 3.0's clock functions (Scheduled Execution and event-mode Co-Simulation).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ClockFunc {
    GetIntervalDecimal,
    GetIntervalFraction,
    GetShiftDecimal,
    GetShiftFraction,
    SetIntervalDecimal,
    SetIntervalFraction,
    SetShiftDecimal,
    SetShiftFraction,
}

/// FMI 3.0's Model Exchange functions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MeFunc {
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    SetTime,
    SetContinuousStates,
    GetContinuousStateDerivatives,
    GetEventIndicators,
    GetContinuousStates,
    GetNominalsOfContinuousStates,
    GetNumberOfEventIndicators,
    GetNumberOfContinuousStates,
}

/// An FMI version's API: the C name of each function and the states it may be called in.
pub trait Standard: Send + 'static {
    /// The version as fmiXGetVersion returns it.
    const VERSION: &'static str;
    /// The tag of this API's serialized FMU states (the high byte of the header's version
    /// field, saved_state.rs): a state one API wrote is refused by the other with a clear message.
    const STATE_TAG: u8;
    /// The C name of `func`.
    fn name(func: Func) -> &'static str;
    /// The states `func` may be called in.
    fn allowed(func: Func) -> u16;
    /// The name of a state, in this version's words.
    fn state_name(s: u16) -> &'static str;
    /// One getter and setter per type, each refusing another type's value references.
    const TYPED: bool;
    /// The description declares the time as a variable, which the layer answers for.
    const DECLARES_TIME: bool;
    /// The name of a variable type in this version's words.
    fn type_name(kind: Kind) -> &'static str;
    /// The interface is Model Exchange (the importer integrates the states).
    const MODEL_EXCHANGE: bool = false;
    /// The state ExitInitializationMode enters: Step Mode, or Event Mode for Model Exchange.
    const INITIALIZED: u16 = st::STEP_COMPLETE;
    /// The states a saved FMU state may restore (Co-Simulation's by default).
    fn saved_in(bits: u16) -> Option<SavedIn> {
        saved_in(bits)
    }
}

/// The states a Model Exchange instance's saved state may restore.
pub fn saved_in_exchange(bits: u16) -> Option<SavedIn> {
    Some(match bits {
        st::INSTANTIATED => SavedIn::Instantiated,
        st::INITIALIZATION_MODE => SavedIn::InitializationMode,
        st::EVENT_MODE => SavedIn::EventMode,
        st::CONTINUOUS_TIME_MODE => SavedIn::ContinuousTimeMode,
        st::TERMINATED => SavedIn::Terminated,
        _ => return None,
    })
}

/// The masks of Model Exchange's own functions, the same in FMI 2.0 and 3.0 (`readable`: the
/// states the getters may be called in); `None` for any other function.
pub fn exchange_mask(func: Func, readable: u16) -> Option<u16> {
    use st::*;
    Some(match func {
        Func::EnterEventMode => EVENT_MODE | CONTINUOUS_TIME_MODE,
        Func::UpdateDiscreteStates => EVENT_MODE,
        Func::ModelExchange(m) => match m {
            MeFunc::EnterContinuousTimeMode => EVENT_MODE,
            MeFunc::CompletedIntegratorStep | MeFunc::SetContinuousStates => CONTINUOUS_TIME_MODE,
            MeFunc::SetTime => EVENT_MODE | CONTINUOUS_TIME_MODE,
            // The counts (FMI 3.0): known from instantiation on.
            MeFunc::GetNumberOfEventIndicators | MeFunc::GetNumberOfContinuousStates => readable | INSTANTIATED,
            _ => readable,
        },
        _ => return None,
    })
}

/// The FMI states a saved state may restore: the states an instance can be in when it is
/// saved, except Error, Fatal and the unreachable asynchronous ones (no step is ever in
/// progress or canceled here); `None` for any other bit pattern.
pub fn saved_in(s: u16) -> Option<SavedIn> {
    Some(match s {
        st::INSTANTIATED => SavedIn::Instantiated,
        st::INITIALIZATION_MODE => SavedIn::InitializationMode,
        st::STEP_COMPLETE => SavedIn::StepComplete,
        st::STEP_FAILED => SavedIn::StepFailed,
        st::TERMINATED => SavedIn::Terminated,
        _ => return None,
    })
}
