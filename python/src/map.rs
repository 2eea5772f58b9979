//! Regime maps: `wormgear.MapSpec` (picklable by its exact TOML form, which a Dask task
//! receives), a column as bytes, the map on rayon, and the map's table and files from
//! columns in any order.

use crate::detach::run_detached;
use crate::errors::{check, py_err};
use crate::options::{count, sweep_settings};
use crate::params::{PyParams, params_of};
use numpy::PyArray1;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use std::sync::atomic::AtomicBool;
use std::sync::mpsc;
use wormgear::error::Error;
use wormgear_study::files::map_files;
use wormgear_study::regime::{self, MapColumn, MapSpec, RegimeMap};

fn array<'py>(py: Python<'py>, v: Vec<f64>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_vec(py, v)
}

/// What a regime map sweeps (checked in full when made): picklable by its exact TOML form,
/// which is what a Dask task receives.
#[pyclass(name = "MapSpec", module = "wormgear", frozen)]
pub struct PyMapSpec {
    inner: MapSpec,
}

#[pymethods]
impl PyMapSpec {
    /// `settings` are the sweep settings by name (`wormgear._native.SWEEP_SETTINGS`).
    #[new]
    #[pyo3(signature = (params, parameter, values, omega, **settings))]
    fn new(
        params: &Bound<'_, PyAny>,
        parameter: &str,
        values: Vec<f64>,
        omega: Vec<f64>,
        settings: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let s = sweep_settings(settings)?;
        Ok(Self {
            inner: check(MapSpec::new(params_of(params)?, parameter, values, omega, s))?,
        })
    }

    #[staticmethod]
    fn from_toml(text: &str) -> PyResult<Self> {
        Ok(Self {
            inner: check(MapSpec::from_toml(text))?,
        })
    }

    fn to_toml(&self) -> String {
        self.inner.to_toml()
    }

    #[getter]
    fn parameter(&self) -> String {
        self.inner.parameter.clone()
    }

    #[getter]
    fn values(&self) -> Vec<f64> {
        self.inner.values.clone()
    }

    #[getter]
    fn omega(&self) -> Vec<f64> {
        self.inner.omegas.clone()
    }

    #[getter]
    fn params(&self) -> PyParams {
        PyParams {
            inner: self.inner.params.clone(),
        }
    }

    /// Columns (values of the parameter), each one task.
    #[getter]
    fn columns(&self) -> usize {
        self.inner.columns()
    }

    /// Map points (omega x values); each runs on both branches.
    #[getter]
    fn points(&self) -> usize {
        self.inner.points()
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let from_toml = py.get_type::<PyMapSpec>().getattr("from_toml")?;
        Ok((from_toml, (self.inner.to_toml(),)))
    }

    fn __repr__(&self) -> String {
        format!(
            "wormgear.MapSpec({} columns of {} x {} omega points)",
            self.inner.columns(),
            self.inner.parameter,
            self.inner.omegas.len()
        )
    }
}

/// One column of a map, computed without the GIL (a panic inside is a failed column, see
/// `regime::column_until`).
fn column_bytes(spec: &MapSpec, index: usize, stop: &AtomicBool) -> wormgear::Result<Vec<u8>> {
    regime::column_until(spec, index, stop).map(|c| c.to_bytes())
}

/// Runs column `index` of the spec given as TOML (a Dask task's body): the column's bytes.
/// It uses `threads` cores (default 1: a Dask task is one thread's work; the column's two
/// branches then run one after the other), whatever the machine has.
#[pyfunction]
#[pyo3(signature = (spec_toml, index, threads=None))]
pub fn run_column<'py>(
    py: Python<'py>,
    spec_toml: &str,
    index: &Bound<'py, PyAny>,
    threads: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyBytes>> {
    let index = count("index", Some(index), 0, (0, u32::MAX.into()))? as usize;
    let threads = count("threads", threads.as_ref(), 1, (1, 4096))? as usize;
    let spec = check(MapSpec::from_toml_for_column(spec_toml, index))?;
    if index >= spec.columns() {
        return Err(py_err(Error::InvalidArgument(format!(
            "column {index} of a map of {} columns",
            spec.columns()
        ))));
    }
    let pool = thread_pool(threads)?;
    let bytes = run_detached(
        py,
        |stop, _: &mpsc::Sender<()>| pool.install(|| column_bytes(&spec, index, stop)),
        |_, ()| Ok(()),
    )?;
    Ok(PyBytes::new(py, &check(bytes)?))
}

fn thread_pool(threads: usize) -> PyResult<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// A column whose task could not run (a lost worker, ...): every cell `failed: reason`.
#[pyfunction]
pub fn failed_column<'py>(py: Python<'py>, spec: &PyMapSpec, index: usize, reason: &str) -> Bound<'py, PyBytes> {
    PyBytes::new(py, &MapColumn::failed(&spec.inner, index, reason).to_bytes())
}

/// Runs every column on rayon (`threads`: None is one per core); `on_column(index, bytes)`
/// sees each complete column as it finishes. Returns the columns' bytes in column order.
#[pyfunction]
#[pyo3(signature = (spec, threads=None, on_column=None))]
pub fn run_map<'py>(
    py: Python<'py>,
    spec: &PyMapSpec,
    threads: Option<Bound<'py, PyAny>>,
    on_column: Option<Bound<'py, PyAny>>,
) -> PyResult<Vec<Bound<'py, PyBytes>>> {
    let spec = &spec.inner;
    let pool = match threads.as_ref().filter(|t| !t.is_none()) {
        Some(t) => Some(thread_pool(count("threads", Some(t), 1, (1, 4096))? as usize)?),
        None => None,
    };
    let columns = run_detached(
        py,
        |stop, tx: &mpsc::Sender<(usize, Vec<u8>)>| {
            let tx = std::sync::Mutex::new(tx.clone());
            // The library's map: once stopped, a column cut short is left out.
            let body = || {
                regime::map_until(
                    spec,
                    &|c| {
                        let _ = tx.lock().map(|t| t.send((c.index, c.to_bytes())));
                    },
                    stop,
                )
            };
            match &pool {
                Some(p) => p.install(body),
                None => body(),
            }
        },
        |py, (j, b)| match &on_column {
            Some(f) => f.call1((j, PyBytes::new(py, &b))).map(|_| ()),
            None => Ok(()),
        },
    )?;
    Ok(check(columns)?
        .iter()
        .map(|c| PyBytes::new(py, &c.to_bytes()))
        .collect())
}

fn assemble(spec: &MapSpec, columns: Vec<Vec<u8>>) -> PyResult<RegimeMap> {
    let cols = columns
        .iter()
        .map(|b| MapColumn::from_bytes(b))
        .collect::<wormgear::Result<Vec<_>>>();
    check(RegimeMap::from_columns(spec, check(cols)?))
}

/// map.csv of the columns (any order; missing ones are left out).
#[pyfunction]
pub fn map_csv(spec: &PyMapSpec, columns: Vec<Vec<u8>>) -> PyResult<String> {
    Ok(assemble(&spec.inner, columns)?.csv(&spec.inner.params))
}

/// The map's table as columns (the columns of map.csv, numbers as arrays).
#[pyfunction]
pub fn map_table<'py>(py: Python<'py>, spec: &PyMapSpec, columns: Vec<Vec<u8>>) -> PyResult<Bound<'py, PyDict>> {
    let map = assemble(&spec.inner, columns)?;
    let cells: Vec<_> = map.cells().collect();
    let col = |f: &dyn Fn(f64, &regime::MapCell) -> f64| array(py, cells.iter().map(|(v, c)| f(*v, c)).collect());
    let d = PyDict::new(py);
    d.set_item("omega", col(&|_, c| c.omega))?;
    d.set_item(spec.inner.parameter.as_str(), col(&|v, _| v))?;
    d.set_item("branch", cells.iter().map(|(_, c)| c.branch.name()).collect::<Vec<_>>())?;
    d.set_item("start", cells.iter().map(|(_, c)| c.start.name()).collect::<Vec<_>>())?;
    d.set_item(
        "status",
        cells.iter().map(|(_, c)| c.status.label()).collect::<Vec<_>>(),
    )?;
    d.set_item(
        "motion",
        cells.iter().map(|(_, c)| c.motion.label()).collect::<Vec<_>>(),
    )?;
    d.set_item(
        "period",
        PyArray1::from_vec(py, cells.iter().map(|(_, c)| i64::from(c.period)).collect()),
    )?;
    d.set_item("impacts_per_period", col(&|_, c| c.impacts_per_period))?;
    d.set_item("lyapunov", col(&|_, c| c.lyapunov))?;
    d.set_item("lyapunov_err", col(&|_, c| c.lyapunov_err))?;
    d.set_item("xn_min", col(&|_, c| c.xn_min))?;
    d.set_item("xn_max", col(&|_, c| c.xn_max))?;
    let count_col = |f: &dyn Fn(&regime::MapCell) -> u32| {
        PyArray1::from_vec(py, cells.iter().map(|(_, c)| i64::from(f(c))).collect())
    };
    d.set_item("transient_periods", count_col(&|c| c.transient_periods))?;
    d.set_item("record_periods", count_col(&|c| c.record_periods))?;
    let units: Vec<(f64, f64)> = cells
        .iter()
        .map(|(v, c)| map.engineering_units(&spec.inner.params, *v, c.omega))
        .collect();
    d.set_item("worm_rpm", array(py, units.iter().map(|u| u.0).collect()))?;
    d.set_item("mesh_hz", array(py, units.iter().map(|u| u.1).collect()))?;
    d.set_item(
        "regime",
        cells.iter().map(|(_, c)| c.regime().label()).collect::<Vec<_>>(),
    )?;
    Ok(d)
}

/// Writes map.csv, map.toml, map.png and map.svg into `out` (created); returns the paths.
#[pyfunction]
pub fn write_map(
    py: Python<'_>,
    spec: &PyMapSpec,
    columns: Vec<Vec<u8>>,
    out: std::path::PathBuf,
    executor: &str,
) -> PyResult<Vec<String>> {
    let map = assemble(&spec.inner, columns)?;
    std::fs::create_dir_all(&out)
        .map_err(|e| pyo3::exceptions::PyOSError::new_err(format!("cannot create {}: {e}", out.display())))?;
    let inner = &spec.inner;
    let paths = py
        .detach(|| map_files::write_files(&out, inner, &map, "wormgear (Python) regime_map", executor))
        .map_err(|e| pyo3::exceptions::PyOSError::new_err(e.to_string()))?;
    Ok(paths.iter().map(|p| p.display().to_string()).collect())
}

/// Counts of (ok, unsettled, failed) cells and the hysteresis cells of the columns.
#[pyfunction]
pub fn map_tally(spec: &PyMapSpec, columns: Vec<Vec<u8>>) -> PyResult<(usize, usize, usize, usize)> {
    let map = assemble(&spec.inner, columns)?;
    let (a, b, c) = map.tally();
    Ok((a, b, c, map.hysteresis().len()))
}
