//! The FMI 2.0 Co-Simulation state machine as data: the statuses, the states as bits (so
//! that a set of states is a mask), every function with the states it may be called in
//! (FMI 2.0.4, section 4.2.4), and which states a saved FMU state may restore.

/// Where in the FMI state machine a saved state was taken, as far as a model cares.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SavedIn {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
}

impl SavedIn {
    /// After fmi2ExitInitializationMode.
    pub fn initialized(self) -> bool {
        matches!(self, SavedIn::StepComplete | SavedIn::StepFailed | SavedIn::Terminated)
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
            _ => "invalid",
        }
    }

    /// True for exactly one state bit.
    pub fn is_state(s: u16) -> bool {
        s.count_ones() == 1 && s <= FATAL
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
}

impl Func {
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

    /// The C name.
    pub fn name(self) -> &'static str {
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
        }
    }

    /// The states the function may be called in.
    pub fn allowed(self) -> u16 {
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
        }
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

pub fn valid_saved_state(s: u16) -> bool {
    saved_in(s).is_some()
}
