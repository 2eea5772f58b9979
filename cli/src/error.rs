//! The CLI's errors: what the user gave wrong, what the model refused, what could not be
//! read or written, and what could not be drawn.

use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// A bad argument or parameter file; the message says which and why.
    #[error("{0}")]
    Usage(String),
    /// The model refused the parameters or the run (typed: divergence, budget, ...).
    #[error(transparent)]
    Model(#[from] wormgear::Error),
    #[error("cannot {action} {}: {source}", path.display())]
    Io {
        action: &'static str,
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error(transparent)]
    Plot(#[from] wormgear_study::plot::PlotError),
    #[error(transparent)]
    File(#[from] wormgear_study::files::FileError),
    /// SIGINT: what was complete is written, and run.toml says `interrupted`.
    #[error("interrupted: the complete part ({done}) is in {}, marked `status = \"interrupted\"` in its run.toml", dir.display())]
    Interrupted { dir: PathBuf, done: String },
}

pub fn usage(message: impl Into<String>) -> CliError {
    CliError::Usage(message.into())
}

/// An I/O failure with what was being done and to which path.
pub fn io(action: &'static str, path: &Path) -> impl FnOnce(std::io::Error) -> CliError {
    let path = path.to_path_buf();
    move |source| CliError::Io { action, path, source }
}
