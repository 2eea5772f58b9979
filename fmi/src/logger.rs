//! Where an instance's messages go, and which log categories are on.

use crate::model::FmuModel;
use crate::state_machine::Status;

/// A message sink: (status, category, message). Built by the C layer around the
/// importer's logger callback.
pub type LogSink = Box<dyn Fn(Status, &str, &str) + Send>;

/// The log categories of the layer itself, after the model's own.
pub const STATUS_LOG_CATEGORIES: &[(&str, &str)] = &[
    ("logStatusWarning", "Messages returned with fmi2Warning"),
    ("logStatusDiscard", "Messages returned with fmi2Discard (divergence)"),
    (
        "logStatusError",
        "Messages returned with fmi2Error (bad calls, bad values)",
    ),
    ("logStatusFatal", "Messages returned with fmi2Fatal"),
];

/// The same categories as FMI 3.0 describes them: the statuses by FMI 3.0's names.
pub const STATUS_LOG_CATEGORIES3: &[(&str, &str)] = &[
    ("logStatusWarning", "Messages returned with fmi3Warning"),
    ("logStatusDiscard", "Messages returned with fmi3Discard (divergence)"),
    (
        "logStatusError",
        "Messages returned with fmi3Error (bad calls, bad values)",
    ),
    ("logStatusFatal", "Messages returned with fmi3Fatal"),
];

/// How FMI 3.0's description describes the category `name`: the layer's status categories
/// by FMI 3.0's status names, any other category as `description` says.
pub fn description3<'a>(name: &str, description: &'a str) -> &'a str {
    STATUS_LOG_CATEGORIES3
        .iter()
        .find(|(n, _)| *n == name)
        .map_or(description, |(_, d)| d)
}

/// Every log category of an FMU whose model has the categories `model`, in
/// modelDescription.xml's order: the model's, then the layer's.
pub fn categories(
    model: &'static [(&'static str, &'static str)],
) -> impl Iterator<Item = &'static (&'static str, &'static str)> {
    model.iter().chain(STATUS_LOG_CATEGORIES)
}

/// Every log category of an FMU of model `M`, in modelDescription.xml's order.
pub fn log_categories<M: FmuModel>() -> impl Iterator<Item = &'static (&'static str, &'static str)> {
    categories(M::LOG_CATEGORIES)
}

/// Where messages go, and which categories are on.
pub(crate) struct Logger {
    sink: Option<LogSink>,
    pub(crate) names: Vec<&'static str>,
    /// Enabled flag per entry of `names`: the one record of what is logged (debug logging
    /// is on while any category is).
    pub(crate) enabled: Vec<bool>,
}

impl Logger {
    /// Every category of `names` on or off, as fmi2Instantiate's loggingOn says.
    pub(crate) fn new(sink: Option<LogSink>, names: Vec<&'static str>, logging_on: bool) -> Self {
        Self {
            sink,
            enabled: vec![logging_on; names.len()],
            names,
        }
    }

    pub(crate) fn enabled(&self, category: &str) -> bool {
        self.names
            .iter()
            .position(|c| *c == category)
            .is_some_and(|i| self.enabled[i])
    }

    /// Errors and fatal messages are always passed on; everything else only with its
    /// category enabled.
    pub(crate) fn log(&self, status: Status, category: &str, message: &str) {
        if let Some(sink) = &self.sink
            && (status >= Status::Error || self.enabled(category))
        {
            sink(status, category, message);
        }
    }
}
