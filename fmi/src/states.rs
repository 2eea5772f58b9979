//! The Co-Simulation state machine as data: the statuses, the states as bits (so that a set
//! of states is a mask), every function of an API with the states it may be called in, and
//! which states a saved FMU state may restore.
//!
//! One [`Func`] per operation, shared by the FMI versions (fmi2GetReal and fmi3GetFloat64 are
//! both [`Func::GetReal`]); a [`Standard`] names each and gives its mask: [`Fmi2`] here, FMI
//! 3.0 in `fmi3/states.rs`. The reachable states of FMI 3.0 Co-Simulation without Event Mode
//! map one to one onto FMI 2.0's (Step Mode is StepComplete's bit, Step Discarded
//! StepFailed's), so one instance type serves both.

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
    /// field, state.rs): a state one API wrote is refused by the other with a clear message.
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

/// FMI 2.0 Co-Simulation.
pub struct Fmi2;

impl Standard for Fmi2 {
    const VERSION: &'static str = "2.0";
    const STATE_TAG: u8 = 0;
    fn name(func: Func) -> &'static str {
        func.name()
    }
    fn allowed(func: Func) -> u16 {
        func.allowed()
    }
    fn state_name(s: u16) -> &'static str {
        st::name(s)
    }
    const TYPED: bool = false;
    const DECLARES_TIME: bool = false;
    fn type_name(kind: Kind) -> &'static str {
        kind.xml_element()
    }
}

impl Func {
    /// The FMI 2.0 functions that act on an instance.
    pub const ALL: [Func; 30] = [
        Func::SetDebugLogging,
        Func::SetupExperiment,
        Func::EnterInitializationMode,
        Func::ExitInitializationMode,
        Func::Terminate,
        Func::Reset,
        Func::GetReal,
        Func::GetInteger,
        Func::GetBoolean,
        Func::GetString,
        Func::SetReal,
        Func::SetInteger,
        Func::SetBoolean,
        Func::SetString,
        Func::GetFmuState,
        Func::SetFmuState,
        Func::FreeFmuState,
        Func::SerializedFmuStateSize,
        Func::SerializeFmuState,
        Func::DeSerializeFmuState,
        Func::GetDirectionalDerivative,
        Func::SetRealInputDerivatives,
        Func::GetRealOutputDerivatives,
        Func::DoStep,
        Func::CancelStep,
        Func::GetStatus,
        Func::GetRealStatus,
        Func::GetIntegerStatus,
        Func::GetBooleanStatus,
        Func::GetStringStatus,
    ];

    /// The six functions of FMU states (get, set, free, size, serialize, deserialize).
    pub fn is_fmu_state(self) -> bool {
        matches!(
            self,
            Func::GetFmuState
                | Func::SetFmuState
                | Func::FreeFmuState
                | Func::SerializedFmuStateSize
                | Func::SerializeFmuState
                | Func::DeSerializeFmuState
        )
    }

    /// The FMI 2.0 C name ("" for a function FMI 2.0 does not have).
    fn name(self) -> &'static str {
        match self {
            Func::SetDebugLogging => "fmi2SetDebugLogging",
            Func::SetupExperiment => "fmi2SetupExperiment",
            Func::EnterInitializationMode => "fmi2EnterInitializationMode",
            Func::ExitInitializationMode => "fmi2ExitInitializationMode",
            Func::Terminate => "fmi2Terminate",
            Func::Reset => "fmi2Reset",
            Func::GetReal => "fmi2GetReal",
            Func::GetInteger => "fmi2GetInteger",
            Func::GetBoolean => "fmi2GetBoolean",
            Func::GetString => "fmi2GetString",
            Func::SetReal => "fmi2SetReal",
            Func::SetInteger => "fmi2SetInteger",
            Func::SetBoolean => "fmi2SetBoolean",
            Func::SetString => "fmi2SetString",
            Func::GetFmuState => "fmi2GetFMUstate",
            Func::SetFmuState => "fmi2SetFMUstate",
            Func::FreeFmuState => "fmi2FreeFMUstate",
            Func::SerializedFmuStateSize => "fmi2SerializedFMUstateSize",
            Func::SerializeFmuState => "fmi2SerializeFMUstate",
            Func::DeSerializeFmuState => "fmi2DeSerializeFMUstate",
            Func::GetDirectionalDerivative => "fmi2GetDirectionalDerivative",
            Func::SetRealInputDerivatives => "fmi2SetRealInputDerivatives",
            Func::GetRealOutputDerivatives => "fmi2GetRealOutputDerivatives",
            Func::DoStep => "fmi2DoStep",
            Func::CancelStep => "fmi2CancelStep",
            Func::GetStatus => "fmi2GetStatus",
            Func::GetRealStatus => "fmi2GetRealStatus",
            Func::GetIntegerStatus => "fmi2GetIntegerStatus",
            Func::GetBooleanStatus => "fmi2GetBooleanStatus",
            Func::GetStringStatus => "fmi2GetStringStatus",
            Func::EnterEventMode => "fmi2EnterEventMode",
            Func::UpdateDiscreteStates => "fmi2NewDiscreteStates",
            Func::ModelExchange(m) => me_name2(m),
            _ => "",
        }
    }

    /// The states the FMI 2.0 function may be called in (none for a function FMI 2.0 does not
    /// have).
    fn allowed(self) -> u16 {
        use st::*;
        // Every state of a live instance (not Fatal).
        const LIVE: u16 = INSTANTIATED
            | INITIALIZATION_MODE
            | STEP_COMPLETE
            | STEP_IN_PROGRESS
            | STEP_FAILED
            | STEP_CANCELED
            | TERMINATED
            | ERROR;
        const AFTER_INSTANTIATION: u16 =
            INITIALIZATION_MODE | STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR;
        const SETTABLE: u16 = INSTANTIATED | INITIALIZATION_MODE | STEP_COMPLETE;
        match self {
            Func::SetDebugLogging => LIVE,
            Func::SetupExperiment | Func::EnterInitializationMode => INSTANTIATED,
            Func::ExitInitializationMode => INITIALIZATION_MODE,
            Func::Terminate => STEP_COMPLETE | STEP_FAILED,
            Func::Reset
            | Func::GetFmuState
            | Func::SetFmuState
            | Func::FreeFmuState
            | Func::SerializedFmuStateSize
            | Func::SerializeFmuState
            | Func::DeSerializeFmuState => LIVE & !STEP_IN_PROGRESS,
            Func::GetReal | Func::GetInteger | Func::GetBoolean | Func::GetString => AFTER_INSTANTIATION,
            Func::GetDirectionalDerivative => AFTER_INSTANTIATION,
            Func::SetReal | Func::SetInteger | Func::SetBoolean | Func::SetString => SETTABLE,
            Func::SetRealInputDerivatives => SETTABLE,
            Func::GetRealOutputDerivatives => STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR,
            Func::DoStep => STEP_COMPLETE,
            Func::CancelStep => STEP_IN_PROGRESS,
            Func::GetStatus
            | Func::GetRealStatus
            | Func::GetIntegerStatus
            | Func::GetBooleanStatus
            | Func::GetStringStatus => STEP_COMPLETE | STEP_IN_PROGRESS | STEP_FAILED | TERMINATED,
            // Model Exchange's functions, on a Co-Simulation instance: refused as not provided.
            Func::EnterEventMode | Func::UpdateDiscreteStates | Func::ModelExchange(_) => LIVE,
            _ => 0,
        }
    }
}

/// FMI 2.0's name of a Model Exchange function.
fn me_name2(m: MeFunc) -> &'static str {
    match m {
        MeFunc::EnterContinuousTimeMode => "fmi2EnterContinuousTimeMode",
        MeFunc::CompletedIntegratorStep => "fmi2CompletedIntegratorStep",
        MeFunc::SetTime => "fmi2SetTime",
        MeFunc::SetContinuousStates => "fmi2SetContinuousStates",
        MeFunc::GetContinuousStateDerivatives => "fmi2GetDerivatives",
        MeFunc::GetEventIndicators => "fmi2GetEventIndicators",
        MeFunc::GetContinuousStates => "fmi2GetContinuousStates",
        MeFunc::GetNominalsOfContinuousStates => "fmi2GetNominalsOfContinuousStates",
        MeFunc::GetNumberOfEventIndicators | MeFunc::GetNumberOfContinuousStates => "",
    }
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

/// FMI 2.0 Model Exchange (FMI 2.0.4 §3.2.3, the table of the Model Exchange state machine):
/// FMI 2.0's names, and Model Exchange's states and masks. FMU states are provided as in
/// Co-Simulation, under a tag of their own (a state restores only through the interface that
/// saved it).
pub struct Fmi2Me;

impl Standard for Fmi2Me {
    const VERSION: &'static str = "2.0";
    const STATE_TAG: u8 = 0x12;
    const TYPED: bool = false;
    const DECLARES_TIME: bool = false;
    const MODEL_EXCHANGE: bool = true;
    const INITIALIZED: u16 = st::EVENT_MODE;

    fn name(func: Func) -> &'static str {
        func.name()
    }

    fn allowed(func: Func) -> u16 {
        use st::*;
        const LIVE: u16 = INSTANTIATED | INITIALIZATION_MODE | EVENT_MODE | CONTINUOUS_TIME_MODE | TERMINATED | ERROR;
        const READABLE: u16 = LIVE & !INSTANTIATED;
        const SETTABLE: u16 = INSTANTIATED | INITIALIZATION_MODE | EVENT_MODE | CONTINUOUS_TIME_MODE;
        if let Some(mask) = exchange_mask(func, READABLE) {
            return mask;
        }
        match func {
            Func::SetDebugLogging | Func::Reset => LIVE,
            Func::SetupExperiment | Func::EnterInitializationMode => INSTANTIATED,
            Func::ExitInitializationMode => INITIALIZATION_MODE,
            Func::Terminate => EVENT_MODE | CONTINUOUS_TIME_MODE,
            Func::GetReal | Func::GetInteger | Func::GetBoolean | Func::GetString => READABLE,
            Func::SetReal | Func::SetInteger | Func::SetBoolean | Func::SetString => SETTABLE,
            f if f.is_fmu_state() => LIVE,
            Func::GetDirectionalDerivative => READABLE,
            // Co-Simulation's and FMI 3.0's functions.
            _ => 0,
        }
    }

    fn state_name(s: u16) -> &'static str {
        st::name(s)
    }

    fn type_name(kind: Kind) -> &'static str {
        kind.xml_element()
    }

    fn saved_in(bits: u16) -> Option<SavedIn> {
        saved_in_exchange(bits)
    }
}

/// fmi2StatusKind.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StatusKind {
    DoStepStatus,
    PendingStatus,
    LastSuccessfulTime,
    Terminated,
}

impl StatusKind {
    pub fn from_code(c: i32) -> Option<Self> {
        match c {
            0 => Some(StatusKind::DoStepStatus),
            1 => Some(StatusKind::PendingStatus),
            2 => Some(StatusKind::LastSuccessfulTime),
            3 => Some(StatusKind::Terminated),
            _ => None,
        }
    }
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
