//! `wormgear.curves`: curves of special points in a plane, the twin of `wormgear continue
//! --curves`. The same spec, the same run and the same files
//! (`wormgear_study::files::curves_files`), so the tables are the CLI's bytes.

use crate::continuation::settings_of;
use crate::detach::run_detached_keeping;
use crate::errors::{check, py_err};
use crate::options::count;
use pyo3::exceptions::PyOSError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use wormgear::error::Error;
use wormgear::params::Params;
use wormgear_study::curves::plane::{Axis, Plane};
use wormgear_study::curves::point::CurvePoint;
use wormgear_study::curves::run::{CurvesSpec, Progress, run_with_map};
use wormgear_study::files::curves_files::{Tables, write_files};
use wormgear_study::files::run_record::{CurvesJob, Job, RunRecord, RunStatus};
use wormgear_study::orbits::special::Kind;
use wormgear_study::regime::MAX_MAP_POINTS;
use wormgear_study::settings::SweepSettings;

/// A progress report: the seed's (branch, period, x) or a curve's (id, kind, period, x, y).
enum Report {
    Seed(usize, u32, f64),
    Curve(usize, &'static str, u32, f64, f64),
}

/// `work` on a worker thread with a [`Progress`] that reports to the Python `progress`
/// callback. Returns what it found and whether Ctrl-C stopped it (it then holds what was
/// done).
fn compute<T: Send>(
    py: Python<'_>,
    progress: Option<Bound<'_, PyAny>>,
    work: impl FnOnce(&Progress) -> wormgear::error::Result<T> + Send,
) -> PyResult<(T, bool)> {
    let (out, pending) = run_detached_keeping(
        py,
        |stop, tx: &std::sync::mpsc::Sender<Report>| {
            let seed = |b, k, x| {
                let _ = tx.send(Report::Seed(b, k, x));
            };
            let curve = |id, kind: Kind, k, pt: &CurvePoint| {
                let _ = tx.send(Report::Curve(id, kind.label(), k, pt.x, pt.y));
            };
            work(&Progress {
                seed: &seed,
                curve: &curve,
                stop,
            })
        },
        |_, r| match (&progress, r) {
            (Some(f), Report::Seed(b, k, x)) => f.call1(("seed", b, k, x, py.None())).map(|_| ()),
            (Some(f), Report::Curve(id, kind, k, x, y)) => f.call1((kind, id, k, x, y)).map(|_| ()),
            (None, _) => Ok(()),
        },
    );
    match pending {
        None => check(out?).map(|found| (found, false)),
        Some(e) if e.is_instance_of::<pyo3::exceptions::PyKeyboardInterrupt>(py) => match out {
            Ok(Ok(found)) => Ok((found, true)),
            _ => Err(e),
        },
        Some(e) => Err(e),
    }
}

/// Writes run.toml (with `status`) and what `files` writes into `dir`; returns the paths.
fn write_out(
    dir: &PathBuf,
    (p, job, status): (&Params, Job, RunStatus),
    files: impl FnOnce(&std::path::Path) -> Result<Vec<PathBuf>, wormgear_study::files::FileError>,
) -> PyResult<Vec<String>> {
    let os = |e: &dyn std::fmt::Display| PyOSError::new_err(format!("{}: {e}", dir.display()));
    std::fs::create_dir_all(dir).map_err(|e| os(&e))?;
    let record = RunRecord::start(dir, p, job).map_err(|e| os(&e))?;
    let mut paths = files(dir).map_err(|e| PyOSError::new_err(e.to_string()))?;
    record.write(status).map_err(|e| os(&e))?;
    paths.push(record.path().to_path_buf());
    Ok(paths.iter().map(|q| q.display().to_string()).collect())
}

/// The plane: (omega, `parameter`) over `omega` × `range`, or (`along`, `parameter`) at
/// the fixed `omega`.
fn plane_of(
    parameter: &str,
    range: (f64, f64),
    omega: &Bound<'_, PyAny>,
    along: Option<(String, (f64, f64))>,
) -> PyResult<Plane> {
    let y = check(Axis::named(parameter))?;
    match along {
        None => {
            let w: (f64, f64) = omega.extract().map_err(|_| {
                py_err(Error::InvalidOption {
                    field: "omega",
                    reason: "is the plane's omega range (min, max); with `along`, one fixed value".into(),
                })
            })?;
            check(Plane::new(Axis::Omega, y, (w, range), None))
        }
        Some((name, x_range)) => {
            let w: f64 = omega.extract().map_err(|_| {
                py_err(Error::InvalidOption {
                    field: "omega",
                    reason: "with `along` it is the plane's fixed omega, one value".into(),
                })
            })?;
            check(Plane::new(check(Axis::named(&name))?, y, (x_range, range), Some(w)))
        }
    }
}

/// Curves of special points in a plane; returns a dict of the tables' text (`curves`,
/// `codim2_points`, `curve_endings`, `map`: None without a map), `notes`, `files` (what
/// `out` got) and `interrupted`.
#[pyfunction]
#[pyo3(signature = (params, omega, parameter, range, along=None, map=None, curve_points=None, out=None, *, progress=None, **settings))]
#[allow(clippy::too_many_arguments)] // the Python signature, keyword by keyword
pub fn curves<'py>(
    py: Python<'py>,
    params: &Bound<'py, PyAny>,
    omega: &Bound<'py, PyAny>,
    parameter: &str,
    range: (f64, f64),
    along: Option<(String, (f64, f64))>,
    map: Option<(usize, usize)>,
    curve_points: Option<Bound<'py, PyAny>>,
    out: Option<PathBuf>,
    progress: Option<Bound<'py, PyAny>>,
    settings: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let p = crate::params::params_of(params)?;
    check(p.validate())?;
    let plane = plane_of(parameter, range, omega, along)?;
    let curve_points = count("curve_points", curve_points.as_ref(), 2000, (2, 1_000_000))? as usize;
    if let Some((nx, ny)) = map
        && nx.saturating_mul(ny) > MAX_MAP_POINTS
    {
        return Err(py_err(Error::InvalidOption {
            field: "map",
            reason: format!("{nx} x {ny}: beyond {MAX_MAP_POINTS} points"),
        }));
    }
    let (cs, ss) = settings_of(py, settings)?;
    let sweep_opts = check(ss.options())?;
    let spec = check(CurvesSpec::from_settings(
        plane.clone(),
        &cs,
        curve_points,
        sweep_opts.point.clone(),
    ))?;
    check(spec.validate_for(&p))?;
    let map_spec = match map {
        Some(n) => check(spec.map_spec(&p, n, ss.clone()))?,
        None => None,
    };
    let ran = SweepSettings {
        rtol: Some(sweep_opts.point.sim.rtol),
        atol: Some(sweep_opts.point.sim.atol),
        ..ss
    };
    let mut job = CurvesJob::new(&plane, cs, curve_points, map, ran);
    let ((c, m), interrupted) = compute(py, progress, |pr| run_with_map(&p, &spec, map_spec.as_ref(), pr))?;
    job.found(&c);
    let tables = Tables::of(&p, &plane, &c, m.as_ref());
    let result = PyDict::new(py);
    result.set_item("curves", &tables.curves)?;
    result.set_item("codim2_points", &tables.codim2)?;
    result.set_item("curve_endings", &tables.endings)?;
    result.set_item("map", tables.map.as_ref())?;
    result.set_item("notes", c.notes.clone())?;
    let status = if interrupted || c.interrupted() {
        RunStatus::Interrupted
    } else {
        RunStatus::Complete
    };
    let files = match &out {
        Some(dir) => write_out(dir, (&p, Job::Curves(job), status), |d| {
            write_files(d, &p, &plane, (&c, m.as_ref(), &tables))
        })?,
        None => Vec::new(),
    };
    result.set_item("files", files)?;
    result.set_item("interrupted", status == RunStatus::Interrupted)?;
    Ok(result)
}

/// Design margins of the operating point of `params` (its worm_speed and `parameter`'s
/// value) in the box `omega` × `range` (None: a quarter to four times the value); returns a
/// dict of margins.csv's text (`margins`), the printed `table`, the curves' tables
/// (`curves`, `codim2_points`, `curve_endings`), `at` (ω0, p0), `files` and
/// `interrupted`.
#[pyfunction]
#[pyo3(signature = (params, parameter, range=None, omega=(0.1, 2.5), curve_points=None, out=None, *, progress=None, **settings))]
#[allow(clippy::too_many_arguments)] // the Python signature, keyword by keyword
pub fn margins<'py>(
    py: Python<'py>,
    params: &Bound<'py, PyAny>,
    parameter: &str,
    range: Option<(f64, f64)>,
    omega: (f64, f64),
    curve_points: Option<Bound<'py, PyAny>>,
    out: Option<PathBuf>,
    progress: Option<Bound<'py, PyAny>>,
    settings: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    use wormgear_study::curves::margins::{Margins, MarginsSpec, default_range, margins as run_margins};
    use wormgear_study::files::margins_files::{margins_csv, margins_table, write_files as write_margins};
    use wormgear_study::files::run_record::MarginsJob;
    let p = crate::params::params_of(params)?;
    check(p.validate())?;
    let range = match range {
        Some(r) => r,
        None => check(default_range(&p, parameter))?,
    };
    let plane = check(Plane::new(
        Axis::Omega,
        check(Axis::named(parameter))?,
        (omega, range),
        None,
    ))?;
    let curve_points = count("curve_points", curve_points.as_ref(), 2000, (2, 1_000_000))? as usize;
    let (mut cs, ss) = settings_of(py, settings)?;
    if !settings.is_some_and(|s| s.contains("max_period").unwrap_or(false)) {
        cs.max_period = 2;
    }
    let sweep_opts = check(ss.options())?;
    let spec = MarginsSpec {
        curves: check(CurvesSpec::from_settings(
            plane.clone(),
            &cs,
            curve_points,
            sweep_opts.point.clone(),
        ))?,
    };
    check(spec.curves.validate_for(&p))?;
    let at = check(spec.operating_point(&p))?;
    let ran = SweepSettings {
        rtol: Some(sweep_opts.point.sim.rtol),
        atol: Some(sweep_opts.point.sim.atol),
        ..ss
    };
    let mut job = MarginsJob::new(&plane, at, cs, curve_points, ran);
    let (m, interrupted): (Margins, bool) = compute(py, progress, |pr| run_margins(&p, &spec, pr))?;
    job.found(&m);
    let csv = margins_csv(&p, &plane, &m);
    let tables = Tables::of(&p, &plane, &m.curves, None);
    let result = PyDict::new(py);
    result.set_item("margins", &csv)?;
    result.set_item("table", margins_table(&p, &plane, &m))?;
    result.set_item("curves", &tables.curves)?;
    result.set_item("codim2_points", &tables.codim2)?;
    result.set_item("curve_endings", &tables.endings)?;
    result.set_item("at", m.at)?;
    let interrupted =
        interrupted || m.curves.interrupted() || m.along_omega.interrupted() || m.along_parameter.interrupted();
    let status = if interrupted {
        RunStatus::Interrupted
    } else {
        RunStatus::Complete
    };
    let files = match &out {
        Some(dir) => write_out(dir, (&p, Job::Margins(job), status), |d| {
            write_margins(d, &p, &plane, (&m, &csv, &tables))
        })?,
        None => Vec::new(),
    };
    result.set_item("files", files)?;
    result.set_item("interrupted", interrupted)?;
    Ok(result)
}
