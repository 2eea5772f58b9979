//! FMI 3.0 Co-Simulation as a [`Standard`]: the C name of every function of
//! `fmi3Functions.h` and the states it may be called in (FMI 3.0.2, sections 2.3.1, 4.2 and
//! the state machine of Co-Simulation).
//!
//! The reachable states are Instantiated, Initialization Mode, Step Mode, Step Discarded (a
//! step that returned fmi3Discard: the model diverged and stays at its last good time),
//! Terminated, and this layer's Error and Fatal. They share FMI 2.0's bits (Step Mode is
//! StepComplete's, Step Discarded StepFailed's), so the instance and its saved states are
//! FMI 2.0's. Configuration, Reconfiguration, Event, Intermediate Update and Clock
//! Activation Mode are never entered (no structural parameters, `hasEventMode="false"`,
//! `providesIntermediateUpdate="false"`, no clocks): the functions that act only in them are
//! refused as an illegal call sequence in every state, and the functions that would enter
//! them are refused as not provided.

use crate::description::Kind;
use crate::state_machine::{
    ClockFunc, Func, MeFunc, OtherType, SavedIn, Standard, exchange_mask, saved_in_exchange, st,
};

/// FMI 3.0 Co-Simulation.
pub struct Fmi3;

use st::{ERROR, INITIALIZATION_MODE, INSTANTIATED, TERMINATED};
/// FMI 3.0's Step Mode and Step Discarded, on FMI 2.0's bits.
pub const STEP_MODE: u16 = st::STEP_COMPLETE;
pub const STEP_DISCARDED: u16 = st::STEP_FAILED;

/// Every state of a live instance (not Fatal).
const LIVE: u16 = INSTANTIATED | INITIALIZATION_MODE | STEP_MODE | STEP_DISCARDED | TERMINATED | ERROR;
/// Where values may be read: after instantiation (in Error too, for diagnosis, as FMI 2.0).
const READABLE: u16 = LIVE & !INSTANTIATED;
/// Where values may be set (which values: the model's causality and variability rules).
const SETTABLE: u16 = INSTANTIATED | INITIALIZATION_MODE | STEP_MODE;

impl Standard for Fmi3 {
    const VERSION: &'static str = "3.0";
    const STATE_TAG: u8 = 3;
    const TYPED: bool = true;
    const DECLARES_TIME: bool = true;

    fn name(func: Func) -> &'static str {
        match func {
            Func::SetDebugLogging => "fmi3SetDebugLogging",
            Func::EnterInitializationMode => "fmi3EnterInitializationMode",
            Func::ExitInitializationMode => "fmi3ExitInitializationMode",
            Func::Terminate => "fmi3Terminate",
            Func::Reset => "fmi3Reset",
            Func::GetReal => "fmi3GetFloat64",
            Func::GetInteger => "fmi3GetInt32",
            Func::GetInt64 => "fmi3GetInt64",
            Func::GetBoolean => "fmi3GetBoolean",
            Func::GetString => "fmi3GetString",
            Func::SetReal => "fmi3SetFloat64",
            Func::SetInteger => "fmi3SetInt32",
            Func::SetInt64 => "fmi3SetInt64",
            Func::SetBoolean => "fmi3SetBoolean",
            Func::SetString => "fmi3SetString",
            Func::GetOtherType(t) => other_names(t).0,
            Func::SetOtherType(t) => other_names(t).1,
            Func::GetNumberOfVariableDependencies => "fmi3GetNumberOfVariableDependencies",
            Func::GetVariableDependencies => "fmi3GetVariableDependencies",
            Func::GetFmuState => "fmi3GetFMUState",
            Func::SetFmuState => "fmi3SetFMUState",
            Func::FreeFmuState => "fmi3FreeFMUState",
            Func::SerializedFmuStateSize => "fmi3SerializedFMUStateSize",
            Func::SerializeFmuState => "fmi3SerializeFMUState",
            Func::DeSerializeFmuState => "fmi3DeserializeFMUState",
            Func::GetDirectionalDerivative => "fmi3GetDirectionalDerivative",
            Func::GetAdjointDerivative => "fmi3GetAdjointDerivative",
            Func::EnterConfigurationMode => "fmi3EnterConfigurationMode",
            Func::ExitConfigurationMode => "fmi3ExitConfigurationMode",
            Func::Clock(c) => clock_name(c),
            Func::EvaluateDiscreteStates => "fmi3EvaluateDiscreteStates",
            Func::UpdateDiscreteStates => "fmi3UpdateDiscreteStates",
            Func::EnterEventMode => "fmi3EnterEventMode",
            Func::EnterStepMode => "fmi3EnterStepMode",
            Func::GetRealOutputDerivatives => "fmi3GetOutputDerivatives",
            Func::DoStep => "fmi3DoStep",
            Func::ActivateModelPartition => "fmi3ActivateModelPartition",
            Func::ModelExchange(m) => me_name(m),
            // FMI 2.0 only.
            Func::SetupExperiment
            | Func::SetRealInputDerivatives
            | Func::CancelStep
            | Func::GetStatus
            | Func::GetRealStatus
            | Func::GetIntegerStatus
            | Func::GetBooleanStatus
            | Func::GetStringStatus => "",
        }
    }

    fn allowed(func: Func) -> u16 {
        match func {
            Func::SetDebugLogging | Func::Reset => LIVE,
            Func::EnterInitializationMode => INSTANTIATED,
            Func::ExitInitializationMode => INITIALIZATION_MODE,
            Func::Terminate => STEP_MODE | STEP_DISCARDED,
            Func::GetReal
            | Func::GetInteger
            | Func::GetInt64
            | Func::GetBoolean
            | Func::GetString
            | Func::GetOtherType(_) => READABLE,
            Func::SetReal
            | Func::SetInteger
            | Func::SetInt64
            | Func::SetBoolean
            | Func::SetString
            | Func::SetOtherType(_) => SETTABLE,
            Func::GetFmuState
            | Func::SetFmuState
            | Func::FreeFmuState
            | Func::SerializedFmuStateSize
            | Func::SerializeFmuState
            | Func::DeSerializeFmuState => LIVE,
            // Not provided; refused (after this check) with the reason.
            Func::GetNumberOfVariableDependencies | Func::GetVariableDependencies => LIVE,
            Func::GetDirectionalDerivative | Func::GetAdjointDerivative => READABLE,
            Func::GetRealOutputDerivatives => STEP_MODE | STEP_DISCARDED | TERMINATED | ERROR,
            Func::EnterConfigurationMode => INSTANTIATED | STEP_MODE,
            Func::EnterEventMode => STEP_MODE,
            Func::Clock(_) => LIVE,
            Func::ModelExchange(_) => LIVE,
            Func::DoStep => STEP_MODE,
            // Only in modes this FMU never enters (Configuration, Reconfiguration, Event,
            // Clock Activation): an illegal call sequence everywhere.
            Func::ExitConfigurationMode
            | Func::EvaluateDiscreteStates
            | Func::UpdateDiscreteStates
            | Func::EnterStepMode
            | Func::ActivateModelPartition => 0,
            Func::SetupExperiment
            | Func::SetRealInputDerivatives
            | Func::CancelStep
            | Func::GetStatus
            | Func::GetRealStatus
            | Func::GetIntegerStatus
            | Func::GetBooleanStatus
            | Func::GetStringStatus => 0,
        }
    }

    fn state_name(s: u16) -> &'static str {
        match s {
            STEP_MODE => "StepMode",
            STEP_DISCARDED => "StepDiscarded",
            s => st::name(s),
        }
    }

    fn type_name(kind: Kind) -> &'static str {
        match kind {
            Kind::Real => "Float64",
            Kind::Integer => "Int32",
            Kind::Boolean => "Boolean",
            Kind::Enumeration => "Enumeration",
        }
    }
}

/// The getter and the setter of a type no variable of this layer has.
fn other_names(t: OtherType) -> (&'static str, &'static str) {
    match t {
        OtherType::Float32 => ("fmi3GetFloat32", "fmi3SetFloat32"),
        OtherType::Int8 => ("fmi3GetInt8", "fmi3SetInt8"),
        OtherType::UInt8 => ("fmi3GetUInt8", "fmi3SetUInt8"),
        OtherType::Int16 => ("fmi3GetInt16", "fmi3SetInt16"),
        OtherType::UInt16 => ("fmi3GetUInt16", "fmi3SetUInt16"),
        OtherType::UInt32 => ("fmi3GetUInt32", "fmi3SetUInt32"),
        OtherType::UInt64 => ("fmi3GetUInt64", "fmi3SetUInt64"),
        OtherType::Binary => ("fmi3GetBinary", "fmi3SetBinary"),
        OtherType::Clock => ("fmi3GetClock", "fmi3SetClock"),
    }
}

fn clock_name(c: ClockFunc) -> &'static str {
    match c {
        ClockFunc::GetIntervalDecimal => "fmi3GetIntervalDecimal",
        ClockFunc::GetIntervalFraction => "fmi3GetIntervalFraction",
        ClockFunc::GetShiftDecimal => "fmi3GetShiftDecimal",
        ClockFunc::GetShiftFraction => "fmi3GetShiftFraction",
        ClockFunc::SetIntervalDecimal => "fmi3SetIntervalDecimal",
        ClockFunc::SetIntervalFraction => "fmi3SetIntervalFraction",
        ClockFunc::SetShiftDecimal => "fmi3SetShiftDecimal",
        ClockFunc::SetShiftFraction => "fmi3SetShiftFraction",
    }
}

fn me_name(m: MeFunc) -> &'static str {
    match m {
        MeFunc::EnterContinuousTimeMode => "fmi3EnterContinuousTimeMode",
        MeFunc::CompletedIntegratorStep => "fmi3CompletedIntegratorStep",
        MeFunc::SetTime => "fmi3SetTime",
        MeFunc::SetContinuousStates => "fmi3SetContinuousStates",
        MeFunc::GetContinuousStateDerivatives => "fmi3GetContinuousStateDerivatives",
        MeFunc::GetEventIndicators => "fmi3GetEventIndicators",
        MeFunc::GetContinuousStates => "fmi3GetContinuousStates",
        MeFunc::GetNominalsOfContinuousStates => "fmi3GetNominalsOfContinuousStates",
        MeFunc::GetNumberOfEventIndicators => "fmi3GetNumberOfEventIndicators",
        MeFunc::GetNumberOfContinuousStates => "fmi3GetNumberOfContinuousStates",
    }
}

/// FMI 3.0 Model Exchange: FMI 3.0's names, Model Exchange's states (Event Mode and
/// Continuous-Time Mode, on FMI 2.0 Model Exchange's bits) and masks (FMI 3.0.2 §3.2 and the
/// Model Exchange state machine). FMU states as in Co-Simulation, under a tag of their own.
pub struct Fmi3Me;

use st::{CONTINUOUS_TIME_MODE, EVENT_MODE};
/// Every state of a live Model Exchange instance (not Fatal).
const ME_LIVE: u16 = INSTANTIATED | INITIALIZATION_MODE | EVENT_MODE | CONTINUOUS_TIME_MODE | TERMINATED | ERROR;
const ME_READABLE: u16 = ME_LIVE & !INSTANTIATED;
const ME_SETTABLE: u16 = INSTANTIATED | INITIALIZATION_MODE | EVENT_MODE | CONTINUOUS_TIME_MODE;

impl Standard for Fmi3Me {
    const VERSION: &'static str = "3.0";
    const STATE_TAG: u8 = 0x13;
    const TYPED: bool = true;
    const DECLARES_TIME: bool = true;
    const MODEL_EXCHANGE: bool = true;
    const INITIALIZED: u16 = EVENT_MODE;

    fn name(func: Func) -> &'static str {
        Fmi3::name(func)
    }

    fn allowed(func: Func) -> u16 {
        if let Some(mask) = exchange_mask(func, ME_READABLE) {
            return mask;
        }
        match func {
            Func::SetDebugLogging | Func::Reset => ME_LIVE,
            Func::EnterInitializationMode => INSTANTIATED,
            Func::ExitInitializationMode => INITIALIZATION_MODE,
            Func::Terminate => EVENT_MODE | CONTINUOUS_TIME_MODE,
            Func::GetReal
            | Func::GetInteger
            | Func::GetInt64
            | Func::GetBoolean
            | Func::GetString
            | Func::GetOtherType(_) => ME_READABLE,
            Func::SetReal
            | Func::SetInteger
            | Func::SetInt64
            | Func::SetBoolean
            | Func::SetString
            | Func::SetOtherType(_) => ME_SETTABLE,
            f if f.is_fmu_state() => ME_LIVE,
            Func::GetNumberOfVariableDependencies | Func::GetVariableDependencies => ME_LIVE,
            Func::GetDirectionalDerivative | Func::GetAdjointDerivative => ME_READABLE,
            Func::EnterConfigurationMode => INSTANTIATED,
            Func::Clock(_) => ME_LIVE,
            // Co-Simulation's, Scheduled Execution's and the unentered modes' functions.
            _ => 0,
        }
    }

    fn state_name(s: u16) -> &'static str {
        st::name(s)
    }

    fn type_name(kind: Kind) -> &'static str {
        Fmi3::type_name(kind)
    }

    fn saved_in(bits: u16) -> Option<SavedIn> {
        saved_in_exchange(bits)
    }
}
