//! What can go wrong while packing and running the FMU.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum PackError {
    #[error("cannot {action} {}: {source}", path.display())]
    Io {
        action: &'static str,
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{0}")]
    Build(String),
    #[error("{} differs from the variable table{hint}:\n  {}", path.display(), diffs.join("\n  "))]
    ModelDescription {
        path: PathBuf,
        diffs: Vec<String>,
        hint: &'static str,
    },
    #[error("{0} is not UTF-8")]
    NotUtf8(PathBuf),
    #[error("{0} is empty: the FMU's documentation is made of the book's FMU chapters")]
    NoDocumentation(PathBuf),
    #[error("zip: {0}")]
    Zip(#[from] zip::result::ZipError),
    #[error("unexpected FMU layout {found:?}, expected {expected:?}")]
    Layout { found: Vec<String>, expected: Vec<String> },
    #[error("the packed binary differs from the library")]
    BinaryMismatch,
    #[error("cannot load the FMU binary: {0}")]
    Load(#[from] libloading::Error),
    #[error("{call} returned status {status}")]
    Fmi { call: String, status: i32 },
    #[error("fmi2Instantiate returned NULL")]
    Instantiate,
    #[error("CSV: {0}")]
    Csv(#[from] csv::Error),
}

pub type Result<T> = std::result::Result<T, PackError>;

/// An I/O error with what was being done and to which path.
pub fn io(action: &'static str, path: impl Into<PathBuf>) -> impl FnOnce(std::io::Error) -> PackError {
    let path = path.into();
    move |source| PackError::Io { action, path, source }
}
