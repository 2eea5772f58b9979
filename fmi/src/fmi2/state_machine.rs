//! FMI 2.0's side of the state machine (FMI 2.0.4 §4.2.4 for Co-Simulation, §3.2.3 for
//! Model Exchange): the C name of each operation and the states it may be called in, as the
//! two [`Standard`]s [`Fmi2`] and [`Fmi2Me`]; and `fmi2StatusKind`.

use crate::description::Kind;
use crate::state_machine::{Func, MeFunc, SavedIn, Standard, exchange_mask, saved_in_exchange, st};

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
