//! `wormgear.simulate`: one operating point through the CLI's record loop
//! (`Simulation::run_record`), so that the arrays are the CLI's timeseries.csv, bit for bit.

use crate::detach::run_detached;
use crate::errors::{check, py_err};
use crate::options::{U32, count};
use crate::params::params_of;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::atomic::Ordering;
use std::sync::mpsc;
use wormgear::error::Error;
use wormgear::model::{COORDINATES, DOF};
use wormgear::simulation::{ContactEvent, ImpactCount, RecordEnd, SimOptions, Simulation};

/// Most samples one call returns (some 5 GB of arrays), as the CLI's timeseries.csv.
const MAX_SAMPLES: u64 = 20_000_000;

/// The samples of one run, in columns.
#[derive(Default)]
struct Series {
    tau: Vec<f64>,
    states: Vec<f64>,
    xn: Vec<f64>,
    xn_dot: Vec<f64>,
    power: Vec<f64>,
    contact: Vec<i64>,
    t: Vec<f64>,
    mesh_force: Vec<f64>,
    dynamic_factor: Vec<f64>,
    support_forces: Vec<f64>,
}

/// What a run recorded.
struct Run {
    series: Series,
    end: RecordEnd,
    events: Vec<ContactEvent>,
    dropped: u64,
    impacts: ImpactCount,
}

fn array<'py>(py: Python<'py>, v: Vec<f64>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_vec(py, v)
}

/// The record: the CLI's loop, its samples kept as columns.
fn record(sim: &mut Simulation, shape: (u32, u32, u32), stop: &dyn Fn() -> bool) -> wormgear::Result<Run> {
    let model = sim.model().clone();
    let g = model.groups().clone();
    let static_force = g.mean_mesh_force() * g.force_scale;
    let mut s = Series::default();
    let end = sim.run_record(shape, stop, &mut |_| {}, &mut |tau, y| {
        let o = model.outputs(tau, y);
        s.tau.push(tau);
        s.states.extend((0..2 * DOF).map(|k| y[k]));
        s.xn.push(o.xn);
        s.xn_dot.push(o.xn_dot);
        s.power.push(o.p);
        s.contact.push(i64::from(o.contact.code()));
        s.t.push(tau / g.omega_n);
        s.mesh_force.push(o.mesh_force);
        s.dynamic_factor.push(o.mesh_force / static_force);
        s.support_forces.extend(o.support_forces.iter());
    })?;
    let (events, dropped) = sim.take_events();
    Ok(Run {
        series: s,
        end,
        events,
        dropped,
        impacts: sim.impacts(),
    })
}

#[pyfunction]
#[pyo3(signature = (params, omega=None, periods=None, transient=None, samples=None, *, rtol=None, atol=None, method="auto", events=true))]
#[allow(clippy::too_many_arguments)]
pub fn simulate<'py>(
    py: Python<'py>,
    params: &Bound<'py, PyAny>,
    omega: Option<f64>,
    periods: Option<Bound<'py, PyAny>>,
    transient: Option<Bound<'py, PyAny>>,
    samples: Option<Bound<'py, PyAny>>,
    rtol: Option<f64>,
    atol: Option<f64>,
    method: &str,
    events: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let mut p = params_of(params)?;
    // The CLI's defaults: 100 periods after 300, 64 samples per period.
    let periods = count("periods", periods.as_ref(), 100, (1, U32.1))? as u32;
    let transient = count("transient", transient.as_ref(), 300, U32)? as u32;
    let samples = count("samples", samples.as_ref(), 64, (1, U32.1))? as u32;
    let total = u64::from(periods) * u64::from(samples) + 1;
    if total > MAX_SAMPLES {
        return Err(py_err(Error::InvalidOption {
            field: "samples",
            reason: format!("periods x samples + 1 = {total} is beyond {MAX_SAMPLES} samples per call"),
        }));
    }
    let omega = match omega {
        Some(w) => w,
        None => check(p.groups())?.omega,
    };
    if !(omega.is_finite() && omega > 0.0) {
        return Err(py_err(Error::InvalidOption {
            field: "omega",
            reason: format!("{omega} must be finite and > 0"),
        }));
    }
    check(p.set_omega(omega))?;
    // The CLI's simulate defaults: rtol 1e-8, atol rtol / 100.
    let (rtol, atol) = check(wormgear::simulation::tolerances(rtol, atol, 1e-8))?;
    let opts = SimOptions {
        rtol,
        atol,
        method: check(wormgear::ode::Method::choice(method))?,
        record_events: events,
        max_logged_events: 2_000_000,
        ..SimOptions::default()
    };
    let mut sim = check(Simulation::new(&p, &opts))?;
    let shape = (transient, periods, samples);
    let run = run_detached(
        py,
        |stop, _: &mpsc::Sender<()>| record(&mut sim, shape, &|| stop.load(Ordering::Relaxed)),
        |_, ()| Ok(()),
    )?;
    let run = check(run)?;
    let d = result(py, &p, omega, run)?;
    d.set_item("samples", samples)?;
    d.set_item("rtol", rtol)?;
    d.set_item("atol", atol)?;
    // The pair that ran (`auto` resolved by the tolerance).
    d.set_item("method", opts.resolved_method().name())?;
    Ok(d)
}

/// The result as a dict of arrays (the Python part makes it a SimulationResult).
fn result<'py>(py: Python<'py>, p: &wormgear::Params, omega: f64, run: Run) -> PyResult<Bound<'py, PyDict>> {
    let Run {
        series: s,
        end,
        events: ev,
        dropped,
        impacts,
    } = run;
    let n = s.tau.len();
    let d = PyDict::new(py);
    d.set_item("omega", omega)?;
    let (rpm, hz) = p.engineering_units(omega);
    d.set_item("worm_rpm", rpm)?;
    d.set_item("mesh_hz", hz)?;
    d.set_item("tau", array(py, s.tau))?;
    d.set_item("t", array(py, s.t))?;
    d.set_item("states", array(py, s.states).reshape([n, 2 * DOF])?)?;
    let state_names: Vec<String> = COORDINATES
        .iter()
        .map(ToString::to_string)
        .chain(COORDINATES.iter().map(|c| format!("{c}_dot")))
        .collect();
    d.set_item("state_names", state_names)?;
    d.set_item("xn", array(py, s.xn))?;
    d.set_item("xn_dot", array(py, s.xn_dot))?;
    d.set_item("P", array(py, s.power))?;
    d.set_item("contact", PyArray1::from_vec(py, s.contact))?;
    d.set_item("mesh_force_N", array(py, s.mesh_force))?;
    d.set_item("dynamic_factor", array(py, s.dynamic_factor))?;
    d.set_item("support_forces_N", array(py, s.support_forces).reshape([n, 6])?)?;
    let support_names: Vec<String> = COORDINATES[..6]
        .iter()
        .map(|c| format!("support_force_{c}_N"))
        .collect();
    d.set_item("support_force_names", support_names)?;
    let e = PyDict::new(py);
    e.set_item("tau", array(py, ev.iter().map(|x| x.tau).collect()))?;
    e.set_item("surface", ev.iter().map(|x| x.surface.label()).collect::<Vec<_>>())?;
    e.set_item(
        "direction",
        ev.iter().map(ContactEvent::direction_name).collect::<Vec<_>>(),
    )?;
    e.set_item("kind", ev.iter().map(ContactEvent::kind).collect::<Vec<_>>())?;
    d.set_item("events", e)?;
    d.set_item("events_dropped", dropped)?;
    d.set_item("impacts_drive", impacts.drive_side)?;
    d.set_item("impacts_back", impacts.back_side)?;
    d.set_item("transient_impacts", end.transient_impacts.total())?;
    d.set_item("periods", end.recorded)?;
    d.set_item("transient", end.transient)?;
    Ok(d)
}
