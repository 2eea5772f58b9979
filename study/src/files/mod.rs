//! The files a study writes and reads back, each with one type: run.toml
//! ([`run_record`]), resume.toml ([`resume`]), a sweep's points.csv and summary.csv
//! ([`sweep_csv`]), a map's map.csv, map.toml and figure ([`map_files`]), and a
//! continuation's branch.csv, special_points.csv and figure ([`branch_csv`],
//! [`continuation_files`]).

pub mod branch_csv;
pub mod calibration_files;
pub mod continuation_files;
pub mod curves_files;
pub mod map_files;
pub mod margins_files;
pub mod resume;
pub mod run_record;
pub mod sweep_csv;

use crate::plot::PlotError;
use std::path::PathBuf;

/// A CSV table in memory (the `csv` crate: quoting where a field needs it).
pub(crate) struct CsvTable(csv::Writer<Vec<u8>>);

impl CsvTable {
    pub(crate) fn new(header: Vec<String>) -> Self {
        let mut t = CsvTable(csv::Writer::from_writer(Vec::new()));
        t.row(header);
        t
    }
    pub(crate) fn row(&mut self, fields: Vec<String>) {
        self.0.write_record(fields).expect("writing to memory");
    }
    pub(crate) fn text(self) -> String {
        let bytes = self.0.into_inner().expect("writing to memory");
        String::from_utf8(bytes).expect("fields are UTF-8")
    }
}

/// A number, or an empty field for none (NaN: no record, or nothing computed).
pub(crate) fn num(v: f64) -> String {
    if v.is_finite() { v.to_string() } else { String::new() }
}

/// A file that could not be written, or a figure that could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum FileError {
    #[error("cannot write {}: {source}", path.display())]
    Write {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error(transparent)]
    Plot(#[from] PlotError),
}

/// Writes `text` to `path`; returns the path.
pub(crate) fn write(path: PathBuf, text: &str) -> Result<PathBuf, FileError> {
    std::fs::write(&path, text).map_err(|source| FileError::Write {
        path: path.clone(),
        source,
    })?;
    Ok(path)
}
