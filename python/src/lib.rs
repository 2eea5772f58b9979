//! `wormgear._native`: the Python bindings (PyO3). Thin by design: every number comes from
//! the `wormgear` and `wormgear-study` libraries through the same functions the CLI calls
//! (the sweep settings, the simulate record loop, the map's columns and files), so the two
//! give the same bits. The Python part of the package (`python/wormgear/`) shapes the
//! results (DataFrames, result objects) and drives Dask.
//!
//! Modules, each using only those above it: `errors` (the exception classes of the one
//! table of error kinds), `detach` (long calls without the GIL, Ctrl-C between points),
//! `options` (counts, and the sweep settings by the table's names), `params`,
//! `simulate`, `sweep`, `map`, `continuation`, `curves`.

#![forbid(unsafe_code)]

mod continuation;
mod curves;
mod detach;
mod errors;
mod map;
mod options;
mod params;
mod simulate;
mod sweep;

use numpy::PyArray1;
use pyo3::prelude::*;

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // Load numpy's C API now: loaded lazily, a pending Ctrl-C could interrupt the import
    // inside the first array made after a long call.
    let _ = PyArray1::<f64>::zeros(m.py(), 0, false);
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("WORMGEAR_VERSION", wormgear::VERSION)?;
    m.add("SWEEP_SETTINGS", options::table(m.py())?)?;
    m.add("CONTINUATION_SETTINGS", continuation::table(m.py())?)?;
    errors::register(m)?;
    m.add_class::<params::PyParams>()?;
    m.add_class::<map::PyMapSpec>()?;
    m.add_function(wrap_pyfunction!(simulate::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::grid, m)?)?;
    m.add_function(wrap_pyfunction!(map::run_column, m)?)?;
    m.add_function(wrap_pyfunction!(map::failed_column, m)?)?;
    m.add_function(wrap_pyfunction!(map::run_map, m)?)?;
    m.add_function(wrap_pyfunction!(map::map_csv, m)?)?;
    m.add_function(wrap_pyfunction!(map::map_table, m)?)?;
    m.add_function(wrap_pyfunction!(map::map_tally, m)?)?;
    m.add_function(wrap_pyfunction!(map::write_map, m)?)?;
    m.add_function(wrap_pyfunction!(continuation::continuation, m)?)?;
    m.add_function(wrap_pyfunction!(curves::curves, m)?)?;
    m.add_function(wrap_pyfunction!(curves::margins, m)?)?;
    Ok(())
}
