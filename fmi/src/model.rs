//! What the generic FMI layer (`instance.rs`, `saved_state.rs`, the `ffi.rs` of each version) needs of a model: values
//! by value reference, the experiment set-up, the step, and its state as bytes. A model
//! knows nothing of the state machine, the statuses, the logging rules or the C types; it
//! is to this layer what `model.h` is to Reference-FMUs' `fmi2Functions.c`.

pub use crate::description::Kind;
pub use crate::state_machine::SavedIn;

/// How a communication step ended.
#[derive(Debug)]
pub enum StepOutcome<E> {
    Ok,
    /// The model cannot go on (it diverged, or its step budget ran out) and stays at its
    /// last good time: fmi2Discard.
    Discard(String),
    /// A step that must not be taken (fmi2Error): nothing changed.
    Error(E),
}

/// The model's own log categories during a step: `enabled` says whether a category is
/// switched on (format nothing for one that is not), `log` passes a message on.
pub struct StepLog<'a> {
    pub enabled: &'a dyn Fn(&str) -> bool,
    pub log: &'a dyn Fn(&str, &str),
}

/// What an event update (fmi2NewDiscreteStates, fmi3UpdateDiscreteStates) changed.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EventUpdate {
    /// The continuous states jumped (the importer must read them again and restart).
    pub values_changed: bool,
    pub nominals_changed: bool,
    pub terminate: bool,
    /// The next time event, if there is one.
    pub next_time: Option<f64>,
}

/// What fmi2CompletedIntegratorStep (fmi3CompletedIntegratorStep) reports.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CompletedStep {
    /// The importer must enter event mode.
    pub enter_event_mode: bool,
    /// The model cannot go on from this point (its state left the range it can resolve):
    /// the importer is told terminateSimulation, and the layer logs why.
    pub terminate: Option<String>,
}

const NO_MODEL_EXCHANGE: &str = "this FMU has no Model Exchange interface";

/// A model the FMI layer can wrap.
pub trait FmuModel: Clone + Send + Sized + 'static {
    /// Why a call was refused (the layer logs its message with fmi2Error).
    type Error: std::fmt::Display;

    /// The model's own log categories (name, description); the layer adds its status
    /// categories after them.
    const LOG_CATEGORIES: &'static [(&'static str, &'static str)];
    /// The first bytes of a serialized state, and the version of the payload's format.
    const STATE_MAGIC: [u8; 8];
    const STATE_VERSION: u16;

    /// The value reference of the independent variable (time, in s) that an FMI 3.0 model
    /// description declares; no other variable may have it. The layer answers for it.
    const TIME_VALUE_REFERENCE: u32;

    /// The GUID of the model description this model implements (fmi2Instantiate refuses
    /// any other). It is FMI 3.0's instantiationToken too: both descriptions are written from
    /// the one variable table by the build that makes the binary.
    fn guid() -> &'static str;
    /// The type of the variable with value reference `vr` (`None`: no such variable). FMI 3.0
    /// has a getter per type and refuses a value reference of another type.
    fn kind_of(vr: u32) -> Option<Kind>;
    /// The model as fmi2Instantiate (and fmi2Reset) leave it.
    fn new() -> Self;
    fn setup_experiment(&mut self, tolerance: Option<f64>, start_time: f64) -> Result<(), Self::Error>;
    fn enter_initialization(&mut self) -> Result<(), Self::Error>;
    fn exit_initialization(&mut self) -> Result<(), Self::Error>;

    /// Reads `vrs` into `out` (same length): all or nothing.
    fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), Self::Error>;
    fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<(), Self::Error>;
    /// `write(k, value)` stores the k-th value.
    fn get_boolean(&mut self, vrs: &[u32], write: &mut dyn FnMut(usize, bool)) -> Result<(), Self::Error>;
    /// Sets `vrs` to `values` (same length): all or nothing; a value the model cannot run
    /// with is refused here, not at the next step.
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), Self::Error>;
    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), Self::Error>;
    /// `value(k)` is the k-th value.
    fn set_boolean(&mut self, vrs: &[u32], value: &dyn Fn(usize) -> bool) -> Result<(), Self::Error>;

    /// One communication step from `t` to `t + h`. A step refused with
    /// [`StepOutcome::Error`] changes nothing.
    fn do_step(&mut self, t: f64, h: f64, log: &StepLog) -> StepOutcome<Self::Error>;
    /// fmi2LastSuccessfulTime.
    fn last_successful_time(&self) -> f64;
    /// fmi2Terminated: the model cannot continue.
    fn terminated(&self) -> bool;

    /// The parameters that cannot change during a run whose values differ in `other`, as
    /// "name: this -> other" (fmi2SetFMUstate warns with the list).
    fn fixed_parameter_changes(&self, other: &Self) -> Vec<String>;
    /// The model's state as bytes: the payload of a serialized FMU state.
    fn write_state(&self, out: &mut Vec<u8>);
    /// Reads a payload [`write_state`](Self::write_state) wrote (all of `payload`), checking
    /// every value as strictly as the setters would; the error says what is wrong.
    fn read_state(payload: &[u8], saved_in: SavedIn) -> Result<Self, String>;

    // Model Exchange: optional. The defaults say the model has none (instantiation for
    // Model Exchange is then refused with the reason).

    /// The number of continuous states and of event indicators.
    const CONTINUOUS_STATES: usize = 0;
    const EVENT_INDICATORS: usize = 0;
    /// Turns a new model into one the importer integrates (instantiation for Model
    /// Exchange, and reset).
    fn model_exchange(&mut self) -> Result<(), String> {
        Err(NO_MODEL_EXCHANGE.into())
    }
    fn set_time(&mut self, _t: f64) -> Result<(), String> {
        Err(NO_MODEL_EXCHANGE.into())
    }
    /// `x` has [`CONTINUOUS_STATES`](Self::CONTINUOUS_STATES) finite values.
    fn set_continuous_states(&mut self, _x: &[f64]) -> Result<(), String> {
        Err(NO_MODEL_EXCHANGE.into())
    }
    fn continuous_states(&mut self, _x: &mut [f64]) -> Result<(), String> {
        Err(NO_MODEL_EXCHANGE.into())
    }
    fn derivatives(&mut self, _dx: &mut [f64]) -> Result<(), String> {
        Err(NO_MODEL_EXCHANGE.into())
    }
    fn event_indicators(&mut self, _z: &mut [f64]) -> Result<(), String> {
        Err(NO_MODEL_EXCHANGE.into())
    }
    fn nominals(&mut self, _n: &mut [f64]) -> Result<(), String> {
        Err(NO_MODEL_EXCHANGE.into())
    }
    /// Event mode: updates the discrete state (the model's modes) at the current point.
    fn update_discrete_states(&mut self) -> Result<EventUpdate, String> {
        Err(NO_MODEL_EXCHANGE.into())
    }
    /// An accepted integrator step ended at the current point: whether to enter event mode,
    /// and whether the simulation must end here.
    fn completed_integrator_step(&mut self) -> Result<CompletedStep, String> {
        Err(NO_MODEL_EXCHANGE.into())
    }
}
