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
    /// What kind of failure this is: the one key of [`ErrorKind::info`], the table that says
    /// how every interface reports it.
    pub fn kind(&self) -> ErrorKind {
        match self {
            Error::InvalidParameter { .. } | Error::InvalidCombination { .. } | Error::UnknownParameter { .. } => {
                ErrorKind::InvalidParameter
            }
            Error::InvalidOption { .. } => ErrorKind::InvalidOption,
            Error::Diverged { .. } => ErrorKind::Diverged,
            Error::StepSizeUnderflow { .. } => ErrorKind::StepSizeUnderflow,
            Error::StepBudgetExhausted { .. } => ErrorKind::StepBudget,
            Error::InvalidArgument(_) => ErrorKind::InvalidArgument,
            Error::InvalidSnapshot(_) => ErrorKind::InvalidSnapshot,
        }
    }

    /// True for the failures that mean "the trajectory blew up".
    pub fn is_divergence(&self) -> bool {
        self.kind().info().divergence
    }

    /// The parameter or option an error is about, if it names one.
    pub fn field(&self) -> Option<&str> {
        match self {
            Error::InvalidParameter { field, .. } | Error::InvalidOption { field, .. } => Some(field),
            Error::UnknownParameter { name, .. } => Some(name),
            _ => None,
        }
    }
}

pub type Result<T> = std::result::Result<T, Error>;

/// The kinds of failure, as every interface distinguishes them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ErrorKind {
    /// A parameter out of range, an unknown name, or a combination that cannot run.
    InvalidParameter,
    /// A solver or study option out of range.
    InvalidOption,
    /// A bad argument to a call.
    InvalidArgument,
    /// The state left every physical bound.
    Diverged,
    /// The step size fell below the minimum (the solution is blowing up, or is too stiff for
    /// the tolerance).
    StepSizeUnderflow,
    /// The step budget ran out.
    StepBudget,
    /// A saved state that cannot be restored.
    InvalidSnapshot,
    /// A bug (a panic caught at a boundary), or a task that could not run at all (a lost
    /// worker): not the model's answer.
    Internal,
}

/// The result codes of the native C API (`wg_*`); `ErrorKind::info` says which each kind
/// of failure returns.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WgStatus {
    Ok = 0,
    /// A null pointer, a non-finite or negative step, a bad option.
    InvalidArgument = 1,
    /// A parameter out of range (the message names it).
    InvalidParameter = 2,
    /// The trajectory diverged; the model keeps its last good state.
    Diverged = 3,
    /// The solver's step budget ran out before the target time.
    StepBudgetExhausted = 4,
    /// A bug: a panic was caught at the boundary.
    InternalError = 5,
}

/// The exception classes of the Python package (`wormgear.InvalidParameterError`, ...): the
/// binding creates one class per variant and binds each kind to its class by this value.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PythonException {
    /// A ValueError.
    InvalidParameterError,
    /// A ValueError.
    InvalidOptionError,
    /// An ArithmeticError.
    DivergenceError,
    /// A RuntimeError.
    StepBudgetError,
    /// The base class of all of them.
    WormgearError,
}

impl PythonException {
    /// Every class, the base class first.
    pub const ALL: [PythonException; 5] = [
        PythonException::WormgearError,
        PythonException::InvalidParameterError,
        PythonException::InvalidOptionError,
        PythonException::DivergenceError,
        PythonException::StepBudgetError,
    ];
}

/// How each kind of failure is reported: by the C API, by the FMU, by the Python package,
/// and in the `status` column of the sweeps' and maps' files.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct KindInfo {
    /// `failed: LABEL` in summary.csv and map.csv.
    pub label: &'static str,
    pub c_status: WgStatus,
    pub python: PythonException,
    /// The trajectory blew up.
    pub divergence: bool,
    /// The FMU cannot go on from here (fmi2Discard at the last good time) rather than a call
    /// that must not be made (fmi2Error).
    pub fmi_discard: bool,
}

impl ErrorKind {
    pub const ALL: [ErrorKind; 8] = [
        ErrorKind::InvalidParameter,
        ErrorKind::InvalidOption,
        ErrorKind::InvalidArgument,
        ErrorKind::Diverged,
        ErrorKind::StepSizeUnderflow,
        ErrorKind::StepBudget,
        ErrorKind::InvalidSnapshot,
        ErrorKind::Internal,
    ];

    /// The table.
    pub const fn info(self) -> KindInfo {
        use PythonException as P;
        use WgStatus as C;
        let (label, c_status, python, divergence, fmi_discard) = match self {
            ErrorKind::InvalidParameter => (
                "invalid parameter",
                C::InvalidParameter,
                P::InvalidParameterError,
                false,
                false,
            ),
            ErrorKind::InvalidOption => (
                "invalid option",
                C::InvalidArgument,
                P::InvalidOptionError,
                false,
                false,
            ),
            ErrorKind::InvalidArgument => (
                "invalid argument",
                C::InvalidArgument,
                P::InvalidOptionError,
                false,
                false,
            ),
            ErrorKind::Diverged => ("diverged", C::Diverged, P::DivergenceError, true, true),
            ErrorKind::StepSizeUnderflow => ("step size underflow", C::Diverged, P::DivergenceError, true, true),
            ErrorKind::StepBudget => ("step budget", C::StepBudgetExhausted, P::StepBudgetError, false, true),
            ErrorKind::InvalidSnapshot => ("invalid snapshot", C::InvalidArgument, P::WormgearError, false, false),
            ErrorKind::Internal => ("internal error", C::InternalError, P::WormgearError, false, false),
        };
        KindInfo {
            label,
            c_status,
            python,
            divergence,
            fmi_discard,
        }
    }

    pub fn label(self) -> &'static str {
        self.info().label
    }

    /// The kind a label names.
    pub fn from_label(label: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.label() == label)
    }
}
