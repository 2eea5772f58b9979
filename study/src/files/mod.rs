//! The files a study writes and reads back, each with one type: run.toml
//! ([`run_record`]), resume.toml ([`resume`]), a sweep's points.csv and summary.csv
//! ([`sweep_csv`]) and a map's map.csv, map.toml and figure ([`map_files`]).

pub mod map_files;
pub mod resume;
pub mod run_record;
pub mod sweep_csv;
