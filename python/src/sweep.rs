//! `wormgear.bifurcation`: a sweep with the CLI's settings and numbers, its summary.csv and
//! points.csv as columns; and `wormgear.grid`, the CLI's `MIN:MAX:POINTS`.

use crate::detach::run_detached;
use crate::errors::{check, py_err};
use crate::options::{count, sweep_settings};
use crate::params::params_of;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::mpsc;
use wormgear::error::Error;
use wormgear::params::Params;
use wormgear_study::bifurcation::{self, Branch, SweepPoint};
use wormgear_study::regime::MAX_MAP_POINTS;

fn array<'py>(py: Python<'py>, v: Vec<f64>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_vec(py, v)
}

/// summary.csv and points.csv of the CLI, as columns.
fn sweep_tables<'py>(
    py: Python<'py>,
    p: &Params,
    pts: &[SweepPoint],
) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyDict>)> {
    let nan = f64::NAN;
    let col = |f: &dyn Fn(&SweepPoint) -> f64| array(py, pts.iter().map(f).collect());
    let units = |w: f64| p.engineering_units(w);
    let s = PyDict::new(py);
    s.set_item("omega", col(&|q| q.result.omega))?;
    s.set_item("branch", pts.iter().map(|q| q.branch.name()).collect::<Vec<_>>())?;
    s.set_item("start", pts.iter().map(|q| q.start.name()).collect::<Vec<_>>())?;
    s.set_item(
        "status",
        pts.iter().map(|q| q.result.status.label()).collect::<Vec<_>>(),
    )?;
    s.set_item(
        "motion",
        pts.iter().map(|q| q.result.motion.label()).collect::<Vec<_>>(),
    )?;
    s.set_item(
        "period",
        PyArray1::from_vec(py, pts.iter().map(|q| i64::from(q.result.period)).collect()),
    )?;
    s.set_item("impacts_per_period", col(&|q| q.result.impacts_per_period))?;
    s.set_item("xn_min", col(&|q| q.result.xn_min))?;
    s.set_item("xn_max", col(&|q| q.result.xn_max))?;
    s.set_item("lyapunov", col(&|q| q.result.lyapunov.map_or(nan, |l| l.mean)))?;
    s.set_item(
        "lyapunov_err",
        col(&|q| q.result.lyapunov.map_or(nan, |l| l.half_width)),
    )?;
    let count = |f: &dyn Fn(&SweepPoint) -> u32| PyArray1::from_vec(py, pts.iter().map(|q| i64::from(f(q))).collect());
    s.set_item("transient_periods", count(&|q| q.result.transient_periods))?;
    s.set_item("record_periods", count(&|q| q.result.record_periods))?;
    s.set_item("worm_rpm", col(&|q| units(q.result.omega).0))?;
    s.set_item("mesh_hz", col(&|q| units(q.result.omega).1))?;
    s.set_item(
        "detail",
        pts.iter().map(|q| q.result.status.detail()).collect::<Vec<_>>(),
    )?;
    let section = || pts.iter().flat_map(|q| q.result.section.iter().map(move |x| (q, x)));
    let pt = PyDict::new(py);
    pt.set_item("omega", array(py, section().map(|(q, _)| q.result.omega).collect()))?;
    pt.set_item("branch", section().map(|(q, _)| q.branch.name()).collect::<Vec<_>>())?;
    pt.set_item("xn", array(py, section().map(|(_, x)| x[0]).collect()))?;
    pt.set_item("xn_dot", array(py, section().map(|(_, x)| x[1]).collect()))?;
    pt.set_item(
        "worm_rpm",
        array(py, section().map(|(q, _)| units(q.result.omega).0).collect()),
    )?;
    pt.set_item(
        "mesh_hz",
        array(py, section().map(|(q, _)| units(q.result.omega).1).collect()),
    )?;
    Ok((s, pt))
}

/// A sweep along the ascending `omega` grid, both directions by default; `settings` are
/// the sweep settings by name (`wormgear._native.SWEEP_SETTINGS`). Returns (summary, points).
#[pyfunction(name = "bifurcation")]
#[pyo3(signature = (params, omega, both_directions=true, *, progress=None, **settings))]
pub fn sweep<'py>(
    py: Python<'py>,
    params: &Bound<'py, PyAny>,
    omega: Vec<f64>,
    both_directions: bool,
    progress: Option<Bound<'py, PyAny>>,
    settings: Option<&Bound<'py, PyDict>>,
) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyDict>)> {
    let p = params_of(params)?;
    let opts = check(sweep_settings(settings)?.options())?;
    check(p.validate())?;
    let branches: &[Branch] = if both_directions {
        &[Branch::Up, Branch::Down]
    } else {
        &[Branch::Up]
    };
    let total = omega.len() * branches.len();
    let mut done = 0usize;
    let pts = run_detached(
        py,
        |stop, tx: &mpsc::Sender<()>| {
            let tx = std::sync::Mutex::new(tx.clone());
            let on_point = |_: &SweepPoint| {
                let _ = tx.lock().map(|t| t.send(()));
            };
            bifurcation::sweep(&p, &omega, branches, &opts, &on_point, stop)
        },
        |_, ()| {
            done += 1;
            match &progress {
                Some(f) => f.call1((done, total)).map(|_| ()),
                None => Ok(()),
            }
        },
    )?;
    let pts = check(pts)?;
    sweep_tables(py, &p, &pts)
}

/// `points` values from `min` to `max` inclusive, computed as the CLI computes a
/// `MIN:MAX:POINTS` range (so that the grids agree to the bit).
#[pyfunction]
pub fn grid(min: f64, max: f64, points: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    let points = count("points", Some(points), 0, (2, MAX_MAP_POINTS as u64))? as usize;
    if !(min.is_finite() && max.is_finite() && max > min) {
        return Err(py_err(Error::InvalidArgument(format!(
            "grid({min}, {max}, {points}): needs finite min < max"
        ))));
    }
    Ok(bifurcation::linear_grid(min, max, points))
}
