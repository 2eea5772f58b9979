//! `wormgear.continuation`: periodic orbits followed over an interval, the twin of
//! `wormgear continue`. The same spec, the same run and the same files
//! (`wormgear_study::files::continuation_files`), so the tables are the CLI's bytes.

use crate::detach::run_detached_keeping;
use crate::errors::{check, py_err};
use crate::options::{U32, count, sweep_settings};
use crate::params::params_of;
use pyo3::exceptions::PyOSError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::atomic::Ordering;
use wormgear::error::Error;
use wormgear::params::Params;
use wormgear_study::bifurcation::SweepPoint;
use wormgear_study::files::continuation_files::{Tables, special_table, write_files};
use wormgear_study::files::run_record::{ContinueJob, Job, RunRecord, RunStatus};
use wormgear_study::orbits::diagram::{Diagram, Spec, run, two_way_sweep};
use wormgear_study::orbits::problem::Parameter;
use wormgear_study::orbits::settings::{self, ContinuationSettings};
use wormgear_study::settings::{SETTINGS, SweepSettings};

/// The keywords split into the continuation settings and the sweep settings (which settle
/// the starting simulation and run the two-way sweep).
pub(crate) fn settings_of<'py>(
    py: Python<'py>,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<(ContinuationSettings, SweepSettings)> {
    let mut cs = ContinuationSettings::default();
    let sweep = PyDict::new(py);
    for (k, v) in kwargs.map(|k| k.iter().collect::<Vec<_>>()).unwrap_or_default() {
        let name: String = k.extract()?;
        let Some(field) = settings::SETTINGS.iter().map(|s| s.0).find(|n| *n == name) else {
            if !SETTINGS.iter().any(|s| s.name == name) {
                return Err(py_err(Error::InvalidOption {
                    field: "settings",
                    reason: format!(
                        "unknown keyword `{name}`; the continuation settings are {}, the sweep settings {}",
                        settings::names(),
                        wormgear_study::settings::names()
                    ),
                }));
            }
            sweep.set_item(k, v)?;
            continue;
        };
        if v.is_none() {
            continue;
        }
        let text = if ["max_period", "max_points"].contains(&field) {
            count(field, Some(&v), 0, U32)?.to_string()
        } else {
            format!("{:?}", v.extract::<f64>()?)
        };
        check(cs.set(field, &text))?;
    }
    Ok((cs, sweep_settings(Some(&sweep))?))
}

/// The continued parameter: `omega`, or an SI parameter at the fixed `omega`.
fn parameter_of(name: &str, omega: Option<f64>) -> PyResult<Parameter> {
    match (name, omega) {
        ("omega", None) => Ok(Parameter::Omega),
        ("omega", Some(_)) => Err(py_err(Error::InvalidOption {
            field: "omega",
            reason: "is the fixed omega of an SI parameter's continuation; continuing omega, give only the range"
                .into(),
        })),
        (_, None) => Err(py_err(Error::InvalidOption {
            field: "omega",
            reason: format!("continuing {name} needs the fixed omega"),
        })),
        (_, Some(w)) => check(Parameter::si(name, w)),
    }
}

/// The run and the sweep, on a worker thread; progress (branch, period, parameter) per orbit.
/// Returns them, and whether Ctrl-C stopped them (they then hold what was done).
fn compute(
    py: Python<'_>,
    p: &Params,
    spec: &Spec,
    sweep_points: usize,
    progress: Option<Bound<'_, PyAny>>,
) -> PyResult<(Diagram, Vec<SweepPoint>, bool)> {
    let (out, pending) = run_detached_keeping(
        py,
        |stop, tx: &std::sync::mpsc::Sender<(usize, u32, f64)>| {
            let d = run(p, spec, &mut |b, k, pt| {
                let _ = tx.send((b, k, pt.lambda));
                !stop.load(Ordering::Relaxed)
            })?;
            let sweep = if sweep_points > 0 && !stop.load(Ordering::Relaxed) {
                two_way_sweep(p, spec, sweep_points, &spec.settle, &|_| {}, stop)?
            } else {
                Vec::new()
            };
            Ok::<_, Error>((d, sweep))
        },
        |_, (b, k, lambda)| match &progress {
            Some(f) => f.call1((b, k, lambda)).map(|_| ()),
            None => Ok(()),
        },
    );
    match pending {
        None => check(out?).map(|(d, sweep)| (d, sweep, false)),
        // Ctrl-C: the branches so far are a result (the Python side raises
        // ContinuationInterrupted with them); any other error is raised as it is.
        Some(e) if e.is_instance_of::<pyo3::exceptions::PyKeyboardInterrupt>(py) => match out {
            Ok(Ok((d, sweep))) => Ok((d, sweep, true)),
            _ => Err(e),
        },
        Some(e) => Err(e),
    }
}

/// One dict per branch: id, period, parent, orbits, first and last parameter, ending.
fn branches<'py>(py: Python<'py>, d: &Diagram) -> PyResult<Vec<Bound<'py, PyDict>>> {
    d.branches
        .iter()
        .map(|b| {
            let row = PyDict::new(py);
            row.set_item("id", b.id)?;
            row.set_item("period", b.period)?;
            row.set_item("parent", b.parent)?;
            row.set_item("orbits", b.points.len())?;
            row.set_item("first", b.points.first().map(|q| q.lambda))?;
            row.set_item("last", b.points.last().map(|q| q.lambda))?;
            row.set_item("ending", b.ending.describe())?;
            Ok(row)
        })
        .collect()
}

/// Writes the files and run.toml (with `status`) into `dir`; returns the paths.
fn write_out(
    dir: &PathBuf,
    (p, spec, job): (&Params, &Spec, Job),
    found: (&Diagram, &[SweepPoint], &Tables),
    status: RunStatus,
) -> PyResult<Vec<String>> {
    let os = |e: &dyn std::fmt::Display| PyOSError::new_err(format!("{}: {e}", dir.display()));
    std::fs::create_dir_all(dir).map_err(|e| os(&e))?;
    let record = RunRecord::start(dir, p, job).map_err(|e| os(&e))?;
    let mut paths = write_files(dir, p, spec, found).map_err(|e| PyOSError::new_err(e.to_string()))?;
    record.write(status).map_err(|e| os(&e))?;
    paths.push(record.path().to_path_buf());
    Ok(paths.iter().map(|q| q.display().to_string()).collect())
}

/// Periodic orbits continued in `parameter` over `range` = (min, max): `omega`, or an SI
/// parameter at the fixed `omega`. Returns a dict of branch.csv's and special_points.csv's
/// text (`branch`, `special_points`), the sweep's (`sweep_summary`, `sweep_points`, None
/// without a sweep), `branches` (one dict per branch), `table` (the CLI's printed table),
/// `notes`, `orbits`, `files` (what `out` got) and `interrupted` (Ctrl-C stopped it: the
/// rest holds the branches so far, and run.toml says so).
#[pyfunction]
#[pyo3(signature = (params, range, parameter="omega", omega=None, start=None, sweep_points=None, out=None, *, progress=None, **settings))]
#[allow(clippy::too_many_arguments)] // the Python signature, keyword by keyword
pub fn continuation<'py>(
    py: Python<'py>,
    params: &Bound<'py, PyAny>,
    range: (f64, f64),
    parameter: &str,
    omega: Option<f64>,
    start: Option<f64>,
    sweep_points: Option<Bound<'py, PyAny>>,
    out: Option<PathBuf>,
    progress: Option<Bound<'py, PyAny>>,
    settings: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let p = params_of(params)?;
    check(p.validate())?;
    let sweep_points = count("sweep_points", sweep_points.as_ref(), 0, (0, 100_000))? as usize;
    let parameter = parameter_of(parameter, omega)?;
    let (cs, ss) = settings_of(py, settings)?;
    let (flow, options) = check(cs.options())?;
    let sweep_opts = check(ss.options())?;
    let spec = Spec {
        parameter,
        range,
        start,
        flow,
        options,
        settle: sweep_opts.point.clone(),
    };
    check(spec.validate_for(&p))?;
    let ran = SweepSettings {
        rtol: Some(sweep_opts.point.sim.rtol),
        atol: Some(sweep_opts.point.sim.atol),
        ..ss
    };
    let mut job = ContinueJob::new(&spec, cs, sweep_points, ran);
    let (d, sweep, interrupted) = compute(py, &p, &spec, sweep_points, progress)?;
    job.found(&d);
    let result = PyDict::new(py);
    let name = spec.parameter.name();
    let tables = Tables::of(&p, &spec.parameter, &d, &sweep);
    result.set_item("branch", &tables.branch)?;
    result.set_item("special_points", &tables.special_points)?;
    result.set_item("sweep_points", tables.sweep.as_ref().map(|s| &s.0))?;
    result.set_item("sweep_summary", tables.sweep.as_ref().map(|s| &s.1))?;
    result.set_item("branches", branches(py, &d)?)?;
    result.set_item("table", special_table(&d, name))?;
    result.set_item("notes", d.notes.clone())?;
    result.set_item("orbits", d.orbit_count())?;
    let status = if interrupted || d.interrupted() {
        RunStatus::Interrupted
    } else {
        RunStatus::Complete
    };
    let files = match &out {
        Some(dir) => write_out(dir, (&p, &spec, Job::Continue(job)), (&d, &sweep, &tables), status)?,
        None => Vec::new(),
    };
    result.set_item("files", files)?;
    result.set_item("interrupted", status == RunStatus::Interrupted)?;
    Ok(result)
}

/// The continuation settings for Python: one dict per setting (name, default, help).
pub fn table(py: Python<'_>) -> PyResult<Bound<'_, pyo3::types::PyList>> {
    let rows = pyo3::types::PyList::empty(py);
    let defaults = ContinuationSettings::default();
    for (name, help) in settings::SETTINGS {
        let row = PyDict::new(py);
        row.set_item("name", name)?;
        row.set_item("default", defaults.value(name))?;
        row.set_item("help", help)?;
        rows.append(row)?;
    }
    Ok(rows)
}
