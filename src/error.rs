//! The crate's error type. Every failure is typed; nothing returns a garbage state.

use thiserror::Error;

#[derive(Debug, Clone, PartialEq, Error)]
pub enum Error {
    /// A parameter is out of its valid range. `field` is the parameter's name.
    #[error("invalid parameter `{field}` = {value}: {reason}")]
    InvalidParameter {
        field: &'static str,
        value: f64,
        reason: &'static str,
    },
    /// Each parameter is valid but together they make a model that cannot be integrated
    /// (non-finite groups, frequencies or loads far outside any physical range).
    #[error("the parameters give {quantity} = {value:e}: {reason}")]
    InvalidCombination {
        quantity: &'static str,
        value: f64,
        reason: String,
    },
    /// A parameter name that does not exist.
    #[error("unknown parameter `{name}`; valid names are: {valid}")]
    UnknownParameter { name: String, valid: String },
    /// A solver or simulation option is out of range.
    #[error("invalid option `{field}`: {reason}")]
    InvalidOption { field: &'static str, reason: String },
    /// The solution left every physical bound (non-finite or enormous state).
    #[error("integration diverged at tau = {t}: {reason}")]
    Diverged { t: f64, reason: String },
    /// The step-size controller needed a step below the minimum: the solution is
    /// blowing up or is not resolvable at the requested tolerance.
    #[error(
        "step size underflow at tau = {t}: h = {h:e} is below the minimum {h_min:e} (the solution is diverging or too stiff for the tolerance)"
    )]
    StepSizeUnderflow { t: f64, h: f64, h_min: f64 },
    /// More steps than the budget of one `advance_to` call (`SimOptions::max_steps` per
    /// forcing period of the interval, or a study point's total).
    #[error(
        "the step budget of {budget} steps ran out at tau = {t}, before tau = {target}: the motion is not resolvable at this tolerance (the parameters make it too stiff, or it diverges)"
    )]
    StepBudgetExhausted { t: f64, target: f64, budget: u64 },
    /// A bad argument to an API call (time going backwards, non-finite state, ...).
    #[error("invalid argument: {0}")]
    InvalidArgument(String),
    /// A saved state that cannot be restored: truncated, corrupted, or holding a value that
    /// no setter would accept.
    #[error("{0}")]
    InvalidSnapshot(String),
}

impl Error {
    /// True for the failures that mean "the trajectory blew up" (an FMU reports these as
    /// `fmi2Discard`).
    pub fn is_divergence(&self) -> bool {
        matches!(self, Error::Diverged { .. } | Error::StepSizeUnderflow { .. })
    }
}

pub type Result<T> = std::result::Result<T, Error>;
