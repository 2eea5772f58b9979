//! The map: its columns run on rayon (or anywhere, as tasks) and assembled in any order into
//! the same bytes; its cells, tallies and hysteresis.

use super::column::{MapCell, MapColumn, Regime, column_until};
use super::spec::MapSpec;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use wormgear::error::{Error, Result};
use wormgear::params::Params;
use wormgear::settle::Status;

/// Runs every column on rayon; `on_column` sees each as it finishes. Once `stop` is set the
/// columns in flight finish their current points and are left out, as are those not started:
/// the result holds the complete columns, in column order.
pub fn map_until(spec: &MapSpec, on_column: &(dyn Fn(&MapColumn) + Sync), stop: &AtomicBool) -> Result<Vec<MapColumn>> {
    let all: Vec<usize> = (0..spec.columns()).collect();
    map_columns_until(spec, &all, on_column, stop)
}

/// [`map_until`] for the columns `indices` only (the rest of an interrupted map).
pub fn map_columns_until(
    spec: &MapSpec,
    indices: &[usize],
    on_column: &(dyn Fn(&MapColumn) + Sync),
    stop: &AtomicBool,
) -> Result<Vec<MapColumn>> {
    spec.check()?;
    let columns: Vec<Option<MapColumn>> = indices
        .par_iter()
        .map(|&j| {
            if stop.load(Ordering::Relaxed) {
                return Ok(None);
            }
            let c = column_until(spec, j, stop)?;
            if stop.load(Ordering::Relaxed) && c.cells.len() < 2 * spec.omegas.len() {
                return Ok(None);
            }
            on_column(&c);
            Ok(Some(c))
        })
        .collect::<Result<_>>()?;
    Ok(columns.into_iter().flatten().collect())
}

/// A map assembled from its columns, in column order.
#[derive(Clone, Debug, PartialEq)]
pub struct RegimeMap {
    pub parameter: String,
    pub columns: Vec<MapColumn>,
}

impl RegimeMap {
    /// Sorts the columns and checks that each belongs to `spec` (index, value, cells).
    pub fn from_columns(spec: &MapSpec, mut columns: Vec<MapColumn>) -> Result<Self> {
        columns.sort_by_key(|c| c.index);
        for c in &columns {
            let expected = spec.values.get(c.index).copied();
            if expected.map(f64::to_bits) != Some(c.value.to_bits()) || c.cells.len() != 2 * spec.omegas.len() {
                return Err(Error::InvalidArgument(format!(
                    "column {} (value {}, {} cells) does not belong to this map",
                    c.index,
                    c.value,
                    c.cells.len()
                )));
            }
        }
        if columns.windows(2).any(|w| w[0].index == w[1].index) {
            return Err(Error::InvalidArgument("a column appears twice".into()));
        }
        Ok(Self {
            parameter: spec.parameter.clone(),
            columns,
        })
    }

    /// True when every column of `spec` is here.
    pub fn is_complete(&self, spec: &MapSpec) -> bool {
        self.columns.len() == spec.columns()
    }

    pub fn cells(&self) -> impl Iterator<Item = (f64, &MapCell)> {
        self.columns
            .iter()
            .flat_map(|c| c.cells.iter().map(move |cell| (c.value, cell)))
    }

    /// Cells whose up and down branches settle to different regimes: the hysteresis
    /// region, as (value, ω).
    pub fn hysteresis(&self) -> Vec<(f64, f64)> {
        self.hysteresis_at()
            .into_iter()
            .map(|(j, i)| (self.columns[j].value, self.columns[j].cells[i].omega))
            .collect()
    }

    /// [`RegimeMap::hysteresis`] as (column position, ω index).
    pub fn hysteresis_at(&self) -> Vec<(usize, usize)> {
        let mut out = Vec::new();
        for (j, c) in self.columns.iter().enumerate() {
            let n = c.cells.len() / 2;
            let (up, down) = c.cells.split_at(n);
            for (i, (u, d)) in up.iter().zip(down).enumerate() {
                let (ru, rd) = (u.regime(), d.regime());
                let settled = |r: Regime| !matches!(r, Regime::Failed | Regime::Unsettled);
                if ru != rd && settled(ru) && settled(rd) {
                    out.push((j, i));
                }
            }
        }
        out
    }

    /// A cell's ω as (worm speed \[rpm\], mesh frequency \[Hz\]). A parameter that scales ω_n (a
    /// stiffness, an inertia) changes the real speed of a given ω: these are the units of the
    /// column's own parameters.
    pub fn engineering_units(&self, params: &Params, value: f64, omega: f64) -> (f64, f64) {
        let mut p = params.clone();
        p.set(&self.parameter, value)
            .map_or((f64::NAN, f64::NAN), |_| p.engineering_units(omega))
    }

    /// Counts of (ok, unsettled, failed) cells.
    pub fn tally(&self) -> (usize, usize, usize) {
        let mut t = (0, 0, 0);
        for (_, c) in self.cells() {
            match c.status {
                Status::Ok => t.0 += 1,
                Status::Unsettled => t.1 += 1,
                Status::Failed(_) => t.2 += 1,
            }
        }
        t
    }
}
