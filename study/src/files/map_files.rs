//! A regime map's files: map.csv (one row per cell), map.png and map.svg (the regime
//! chart), and map.toml: the spec ([`MapSpec::to_toml`], which [`MapSpec::from_toml`] and
//! the CLI's `--params` read back) and a `[run]` table ([`MapRun`]) saying what produced the
//! map and how complete it is.

use super::{FileError, write};
use crate::plot::{self, MapFigure};
use crate::regime::{MapSpec, RegimeMap};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use wormgear::error::{Error, Result};
use wormgear::params::{PARAMETERS, Params};

/// map.toml's `[run]` table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MapRun {
    /// What ran it: "wormgear map", "wormgear (Python) regime_map".
    pub producer: String,
    /// Where the columns ran: "local, 2 threads", "dask tcp://...".
    pub executor: String,
    pub complete: bool,
    pub columns_done: usize,
    pub columns: usize,
    pub cells_ok: usize,
    pub cells_unsettled: usize,
    pub cells_failed: usize,
    pub hysteresis_cells: usize,
}

impl MapRun {
    pub fn of(spec: &MapSpec, map: &RegimeMap, producer: &str, executor: &str) -> Self {
        let (ok, unsettled, failed) = map.tally();
        Self {
            producer: producer.into(),
            executor: executor.into(),
            complete: map.is_complete(spec),
            columns_done: map.columns.len(),
            columns: spec.columns(),
            cells_ok: ok,
            cells_unsettled: unsettled,
            cells_failed: failed,
            hysteresis_cells: map.hysteresis().len(),
        }
    }
}

#[derive(Serialize, Deserialize)]
struct RunTable {
    run: MapRun,
}

/// Writes map.toml into `dir`; returns its path.
pub fn write_spec(dir: &Path, spec: &MapSpec, run: &MapRun) -> std::result::Result<PathBuf, FileError> {
    let table = toml::to_string(&RunTable { run: run.clone() }).expect("a map record is TOML");
    write(dir.join("map.toml"), &format!("{}\n{table}", spec.to_toml()))
}

/// Reads a directory's map.toml back: the spec, and the record of the run that wrote it.
pub fn read_spec(dir: &Path) -> Result<(MapSpec, MapRun)> {
    let path = dir.join("map.toml");
    let bad = |why: String| Error::InvalidArgument(format!("{}: {why}", path.display()));
    let text = std::fs::read_to_string(&path).map_err(|e| bad(e.to_string()))?;
    let run: RunTable = toml::from_str(&text).map_err(|e| bad(e.to_string()))?;
    Ok((MapSpec::from_toml(&text).map_err(|e| bad(e.to_string()))?, run.run))
}

/// Writes a map's files into `dir` (which must exist): map.csv, map.toml, map.png and
/// map.svg. `producer` and `executor` say what ran it. Returns the paths written.
pub fn write_files(
    dir: &Path,
    spec: &MapSpec,
    map: &RegimeMap,
    producer: &str,
    executor: &str,
) -> std::result::Result<Vec<PathBuf>, FileError> {
    let mut written = vec![write(dir.join("map.csv"), &map.csv(&spec.params))?];
    written.push(write_spec(dir, spec, &MapRun::of(spec, map, producer, executor))?);
    if !map.columns.is_empty() {
        let png = dir.join("map.png");
        let unit = PARAMETERS
            .iter()
            .find(|p| p.name == spec.parameter)
            .map_or("", |p| p.unit);
        let title = format!(
            "Regime map over omega and {} ({}){}",
            spec.parameter,
            wormgear::params::changed_parameters(&spec.params),
            if map.is_complete(spec) { "" } else { ", partial" }
        );
        let y_desc = if unit == "1" {
            format!("{} (dimensionless)", spec.parameter)
        } else {
            format!("{} [{unit}]", spec.parameter)
        };
        plot::regime_map(
            &png,
            map,
            &MapFigure {
                title: &title,
                y_desc: &y_desc,
            },
        )?;
        written.push(png.clone());
        written.push(plot::svg_path(&png));
    }
    Ok(written)
}

impl RegimeMap {
    /// map.csv: one row per cell, columns by value, the up branch then the down branch, in
    /// ascending ω. Numbers are Rust's shortest round-trip form (read back to the same bits);
    /// an empty field is "none" (no record, or no exponent computed).
    pub fn csv(&self, params: &Params) -> String {
        let mut out = format!(
            "omega,{},branch,start,status,motion,period,impacts_per_period,lyapunov,lyapunov_err,xn_min,xn_max,transient_periods,record_periods,worm_rpm,mesh_hz\n",
            self.parameter
        );
        let num = |v: f64| if v.is_finite() { v.to_string() } else { String::new() };
        for (value, c) in self.cells() {
            let units = self.engineering_units(params, value, c.omega);
            let status = c.status.label();
            out.push_str(&format!(
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
                c.omega,
                value,
                c.branch.name(),
                c.start.name(),
                status,
                c.motion.label(),
                c.period,
                num(c.impacts_per_period),
                num(c.lyapunov),
                num(c.lyapunov_err),
                num(c.xn_min),
                num(c.xn_max),
                c.transient_periods,
                c.record_periods,
                num(units.0),
                num(units.1),
            ));
        }
        out
    }
}
