//! `wormgear._native`: the Python bindings (PyO3). Thin by design: every number comes from
//! the `wormgear` library through the same functions the CLI calls (sweep settings, the
//! simulate record loop, the map's columns and files), so the two give the same bits. The
//! Python part of the package (`python/wormgear/`) shapes the results (DataFrames, result
//! objects) and drives Dask.
//!
//! Every long call releases the GIL (`Python::detach`) and runs on a worker thread while the
//! calling thread waits in slices of 100 ms, checking for Ctrl-C between them: a
//! KeyboardInterrupt stops the work between points (or blocks of periods) and is raised.

use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList, PyType};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::Duration;
use wormgear::model::{COORDINATES, DOF};
use wormgear::params::{PARAMETERS, Params};
use wormgear::sim::{SimOptions, Simulation};
use wormgear_study::bifurcation::{self, Branch, SweepPoint, SweepSettings};
use wormgear_study::regime::{self, MapColumn, MapSpec, RegimeMap};

/// The exception class of a library error (defined in `wormgear/_errors.py`, where they
/// also derive from ValueError, ArithmeticError or RuntimeError as fits).
fn error_class(e: &wormgear::Error) -> &'static str {
    use wormgear::Error as E;
    match e {
        E::InvalidParameter { .. } | E::UnknownParameter { .. } | E::InvalidCombination { .. } => {
            "InvalidParameterError"
        }
        E::InvalidOption { .. } | E::InvalidArgument(_) => "InvalidOptionError",
        E::Diverged { .. } | E::StepSizeUnderflow { .. } => "DivergenceError",
        E::StepBudgetExhausted { .. } => "StepBudgetError",
        E::InvalidSnapshot(_) => "WormgearError",
    }
}

/// The field an error is about, if it names one.
fn error_field(e: &wormgear::Error) -> Option<String> {
    use wormgear::Error as E;
    match e {
        E::InvalidParameter { field, .. } | E::InvalidOption { field, .. } => Some(field.to_string()),
        E::UnknownParameter { name, .. } => Some(name.clone()),
        _ => None,
    }
}

/// A library error as its typed Python exception, with `.field` set where there is one.
fn py_err(e: wormgear::Error) -> PyErr {
    typed_error(error_class(&e), e.to_string(), error_field(&e))
}

/// An exception of `wormgear._errors` by class name, with `.field`.
fn typed_error(class: &str, message: String, field: Option<String>) -> PyErr {
    Python::attach(|py| {
        let made = (|| -> PyResult<PyErr> {
            let class = py.import("wormgear._errors")?.getattr(class)?;
            let class = class.cast_into::<PyType>()?;
            let instance = class.call1((message.clone(),))?;
            instance.setattr("field", field)?;
            Ok(PyErr::from_value(instance))
        })();
        made.unwrap_or_else(|_| PyValueError::new_err(message))
    })
}

fn check<T>(r: wormgear::Result<T>) -> PyResult<T> {
    r.map_err(py_err)
}

/// Runs `work` on a scoped thread without the GIL; the calling thread waits for its progress
/// messages, hands each to `on_progress` (with the GIL), and checks for Ctrl-C at least every
/// 100 ms however fast the messages come. On Ctrl-C (or an error from `on_progress`) it sets
/// the stop flag, keeps handing over the messages of the work that winds down (a map's
/// columns that still finish), and raises the error once the work has stopped.
fn run_detached<T: Send, P: Send>(
    py: Python<'_>,
    work: impl FnOnce(&AtomicBool, &mpsc::Sender<P>) -> T + Send,
    mut on_progress: impl FnMut(Python<'_>, P) -> PyResult<()>,
) -> PyResult<T> {
    const SLICE: Duration = Duration::from_millis(100);
    let stop = AtomicBool::new(false);
    let (tx, rx) = mpsc::channel::<P>();
    // The receiver is not Sync; the lock makes the wait shareable with the detached closure.
    let rx = std::sync::Mutex::new(rx);
    let mut pending: Option<PyErr> = None;
    let fail = |e: PyErr, pending: &mut Option<PyErr>| {
        stop.store(true, Ordering::Relaxed);
        pending.get_or_insert(e);
    };
    let result = std::thread::scope(|s| {
        let stop = &stop;
        let handle = s.spawn(move || {
            let out = work(stop, &tx);
            drop(tx);
            out
        });
        let mut checked = std::time::Instant::now();
        loop {
            let next = py.detach(|| {
                rx.lock()
                    .map_err(|_| mpsc::RecvTimeoutError::Disconnected)?
                    .recv_timeout(SLICE)
            });
            match next {
                Ok(msg) => {
                    if let Err(e) = on_progress(py, msg) {
                        fail(e, &mut pending);
                    }
                }
                Err(mpsc::RecvTimeoutError::Timeout) => {}
                Err(mpsc::RecvTimeoutError::Disconnected) => break,
            }
            if checked.elapsed() >= SLICE {
                checked = std::time::Instant::now();
                if let Err(e) = py.check_signals() {
                    fail(e, &mut pending);
                }
            }
        }
        py.detach(|| handle.join())
    });
    // A Ctrl-C that came in the last slice is raised here, before any result is built.
    if let Err(e) = py.check_signals() {
        fail(e, &mut pending);
    }
    if let Some(e) = pending {
        return Err(e);
    }
    result.map_err(|_| PyRuntimeError::new_err("wormgear: internal error (a panic in the native code)"))
}

/// A count option: an int in [min, max], else InvalidOptionError naming the field (not
/// Python's OverflowError, an ArithmeticError that reads like a divergence).
fn count(field: &'static str, v: Option<&Bound<'_, PyAny>>, default: u64, (min, max): (u64, u64)) -> PyResult<u64> {
    let Some(v) = v.filter(|v| !v.is_none()) else {
        return Ok(default);
    };
    let bad = |why: String| py_err(wormgear::Error::InvalidOption { field, reason: why });
    if v.is_instance_of::<pyo3::types::PyBool>() || !v.is_instance_of::<pyo3::types::PyInt>() {
        return Err(bad(format!(
            "must be an integer, not {}",
            v.repr().map(|r| r.to_string()).unwrap_or_default()
        )));
    }
    match v.extract::<i128>() {
        Ok(n) if n >= i128::from(min) && n <= i128::from(max) => Ok(n as u64),
        _ => Err(bad(format!(
            "{} must be in {min}..={max}",
            v.repr().map(|r| r.to_string()).unwrap_or_default()
        ))),
    }
}

const U32: (u64, u64) = (0, u32::MAX as u64);

// ------------------------------------------------------------------------------------------
// Params

/// The model's SI parameters, by name (`wormgear.Params.names()`): `Params(load_torque=500)`,
/// `p.mesh_damping_ratio = 0.1`. Every value is checked against its rule when set, and the
/// whole model when it runs; a bad value raises InvalidParameterError (a ValueError) naming
/// the field. `to_dict`/`from_dict` and `to_toml`/`from_toml` round-trip to the bit.
#[pyclass(name = "Params", module = "wormgear")]
#[derive(Clone)]
struct PyParams {
    inner: Params,
}

fn set_value(p: &mut Params, name: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
    if name == "formulation" {
        let text: String = match value.extract::<String>() {
            Ok(s) => s,
            Err(_) => value.extract::<i64>()?.to_string(),
        };
        return check(p.set_by_name(name, &text));
    }
    let v: f64 = value.extract().map_err(|_| {
        typed_error(
            "InvalidParameterError",
            format!(
                "`{name}` must be a number, not {}",
                value.get_type().name().map(|n| n.to_string()).unwrap_or_default()
            ),
            Some(name.to_string()),
        )
    })?;
    check(p.set(name, v))
}

fn names() -> Vec<&'static str> {
    PARAMETERS.iter().map(|s| s.name).chain(["formulation"]).collect()
}

#[pymethods]
impl PyParams {
    #[new]
    #[pyo3(signature = (**values))]
    fn new(values: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut p = Params::default();
        let mut given = Vec::new();
        if let Some(d) = values {
            for (k, v) in d.iter() {
                let name = k.extract::<String>()?;
                set_value(&mut p, &name, &v)?;
                given.push(name);
            }
        }
        // The CLI's rule: an input torque without a load torque gets the static balance
        // Te = Tg z2/z1 (an unbalanced pair drifts and shifts the mean mesh force), said so.
        let has = |n: &str| given.iter().any(|g| g == n);
        if has("input_torque") && !has("load_torque") {
            p.load_torque = check(p.balanced_load_torque())?;
            if let Some(d) = values {
                let message = format!(
                    "load_torque set to the static balance Tg z2/z1 = {} N m (give load_torque to choose another)",
                    p.load_torque
                );
                let warnings = d.py().import("warnings")?;
                warnings.call_method1(
                    "warn",
                    (message, d.py().get_type::<pyo3::exceptions::PyUserWarning>(), 2),
                )?;
            }
        }
        Ok(Self { inner: p })
    }

    /// Every name `Params` takes (the SI parameters, then `formulation`).
    #[staticmethod]
    fn names() -> Vec<&'static str> {
        names()
    }

    /// The parameter table: one dict per parameter (name, symbol, unit, default,
    /// description).
    #[staticmethod]
    fn describe(py: Python<'_>) -> PyResult<Bound<'_, PyList>> {
        let d = Params::default();
        let rows = PyList::empty(py);
        for s in PARAMETERS {
            let row = PyDict::new(py);
            row.set_item("name", s.name)?;
            row.set_item("symbol", s.symbol)?;
            row.set_item("unit", s.unit)?;
            row.set_item("default", (s.get)(&d))?;
            row.set_item("description", s.description)?;
            rows.append(row)?;
        }
        Ok(rows)
    }

    /// A shipped parameter set: "seed" (the calibrated set of the seed's bifurcation
    /// sequence).
    #[staticmethod]
    fn preset(name: &str) -> PyResult<Self> {
        Ok(Self {
            inner: check(wormgear_study::params_file::preset(name))?,
        })
    }

    fn __getattr__(&self, name: &str) -> PyResult<Py<PyAny>> {
        Python::attach(|py| {
            if name == "formulation" {
                return Ok(self.inner.formulation.name().into_pyobject(py)?.into_any().unbind());
            }
            match self.inner.get(name) {
                Ok(v) => Ok(v.into_pyobject(py)?.into_any().unbind()),
                Err(_) => Err(pyo3::exceptions::PyAttributeError::new_err(format!(
                    "Params has no parameter `{name}` (Params.names() lists them)"
                ))),
            }
        })
    }

    fn __setattr__(&mut self, name: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
        set_value(&mut self.inner, name, value)
    }

    fn __dir__(&self) -> Vec<&'static str> {
        let mut v = names();
        v.extend([
            "to_dict",
            "from_dict",
            "to_toml",
            "from_toml",
            "validate",
            "copy",
            "describe",
            "names",
            "preset",
            "omega",
            "omega_n",
            "engineering_units",
            "with_omega",
        ]);
        v
    }

    /// Every parameter by name (floats, and `formulation` as its name).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for s in PARAMETERS {
            d.set_item(s.name, (s.get)(&self.inner))?;
        }
        d.set_item("formulation", self.inner.formulation.name())?;
        Ok(d)
    }

    /// The defaults with the given values (all checked before any is applied).
    #[staticmethod]
    fn from_dict(values: &Bound<'_, PyDict>) -> PyResult<Self> {
        Self::new(Some(values))
    }

    /// `name = value` TOML (with a comment per parameter), as `wormgear params --toml`
    /// writes it and `--params` reads it.
    fn to_toml(&self) -> String {
        self.inner.to_toml()
    }

    /// The defaults with the pairs of TOML text (a CLI run.toml or map.toml loads too).
    #[staticmethod]
    fn from_toml(text: &str) -> PyResult<Self> {
        let mut p = Params::default();
        check(wormgear_study::params_file::apply_toml(&mut p, text))?;
        Ok(Self { inner: p })
    }

    /// Checks the whole model (each parameter was checked when set).
    fn validate(&self) -> PyResult<()> {
        check(self.inner.validate())
    }

    fn copy(&self) -> Self {
        self.clone()
    }

    /// The dimensionless mesh frequency of the parameters' worm_speed.
    #[getter]
    fn omega(&self) -> PyResult<f64> {
        Ok(check(self.inner.groups())?.omega)
    }

    /// The reference frequency ω_n [rad/s] that makes time and frequency dimensionless.
    #[getter]
    fn omega_n(&self) -> f64 {
        self.inner.omega_n()
    }

    /// A dimensionless mesh frequency as (worm speed [rpm], mesh frequency [Hz]).
    fn engineering_units(&self, omega: f64) -> (f64, f64) {
        self.inner.engineering_units(omega)
    }

    /// A copy whose worm_speed gives the dimensionless mesh frequency `omega`.
    fn with_omega(&self, omega: f64) -> PyResult<Self> {
        let mut p = self.inner.clone();
        check(p.set_omega(omega))?;
        Ok(Self { inner: p })
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyParams>()
            .map(|o| o.borrow().inner.to_toml() == self.inner.to_toml())
            .unwrap_or(false)
    }

    fn __repr__(&self) -> String {
        let changed = wormgear::params::changed_parameters(&self.inner);
        format!("wormgear.Params({changed})")
    }

    /// Pickling (Dask ships parameters to its workers): by the exact TOML form.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let from_toml = py.get_type::<PyParams>().getattr("from_toml")?;
        Ok((from_toml, (self.inner.to_toml(),)))
    }
}

fn params_of(obj: &Bound<'_, PyAny>) -> PyResult<Params> {
    if let Ok(p) = obj.cast::<PyParams>() {
        return Ok(p.borrow().inner.clone());
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        return Ok(PyParams::new(Some(d))?.inner);
    }
    Err(pyo3::exceptions::PyTypeError::new_err(
        "params must be a wormgear.Params or a dict of parameter values",
    ))
}

// ------------------------------------------------------------------------------------------
// Settings

#[allow(clippy::too_many_arguments)]
fn settings(
    rtol: Option<f64>,
    atol: Option<f64>,
    method: &str,
    settling: &str,
    transient: Option<&Bound<'_, PyAny>>,
    transient_converging: Option<&Bound<'_, PyAny>>,
    record: Option<&Bound<'_, PyAny>>,
    lyapunov: &str,
) -> PyResult<SweepSettings> {
    let d = SweepSettings::default();
    Ok(SweepSettings {
        rtol,
        atol,
        method: check(wormgear::ode::Method::choice(method))?,
        settling: check(wormgear::settle::Settling::from_name(settling))?,
        transient: count("transient", transient, d.transient.into(), U32)? as u32,
        transient_converging: count(
            "transient_converging",
            transient_converging,
            d.transient_converging.into(),
            U32,
        )? as u32,
        record: count("record", record, d.record.into(), U32)? as u32,
        lyapunov: check(wormgear::settle::LyapunovMode::from_name(lyapunov))?,
    })
}

fn array<'py>(py: Python<'py>, v: Vec<f64>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_vec(py, v)
}

// ------------------------------------------------------------------------------------------
// simulate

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

/// Most samples one call returns (some 5 GB of arrays), as the CLI's timeseries.csv.
const MAX_SAMPLES: u64 = 20_000_000;

#[pyfunction]
#[pyo3(signature = (params, omega=None, periods=None, transient=None, samples=None, *, rtol=None, atol=None, method="auto", events=true))]
#[allow(clippy::too_many_arguments)]
fn simulate<'py>(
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
        return Err(py_err(wormgear::Error::InvalidOption {
            field: "samples",
            reason: format!("periods x samples + 1 = {total} is beyond {MAX_SAMPLES} samples per call"),
        }));
    }
    let omega = match omega {
        Some(w) => w,
        None => check(p.groups())?.omega,
    };
    if !(omega.is_finite() && omega > 0.0) {
        return Err(py_err(wormgear::Error::InvalidOption {
            field: "omega",
            reason: format!("{omega} must be finite and > 0"),
        }));
    }
    check(p.set_omega(omega))?;
    // The CLI's simulate defaults: rtol 1e-8, atol rtol / 100.
    let (rtol, atol) = check(wormgear::sim::tolerances(rtol, atol, 1e-8))?;
    let opts = SimOptions {
        rtol,
        atol,
        method: check(wormgear::ode::Method::choice(method))?,
        record_events: events,
        max_logged_events: 2_000_000,
        ..SimOptions::default()
    };
    let mut sim = check(Simulation::new(&p, &opts))?;
    let run = run_detached(
        py,
        |stop, _: &mpsc::Sender<()>| {
            let model = sim.model().clone();
            let g = model.groups().clone();
            let static_force = g.mean_mesh_force() * g.force_scale;
            let mut s = Series::default();
            let end = sim.run_record(
                (transient, periods, samples),
                &|| stop.load(Ordering::Relaxed),
                &mut |_| {},
                &mut |tau, y| {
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
                },
            );
            let (ev, dropped) = sim.take_events();
            let impacts = sim.impacts();
            end.map(|end| (s, end, ev, dropped, impacts))
        },
        |_, ()| Ok(()),
    )?;
    let (s, end, ev, dropped, impacts) = check(run)?;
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
        .map(|c| c.to_string())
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
    e.set_item("direction", ev.iter().map(|x| x.direction_name()).collect::<Vec<_>>())?;
    e.set_item("kind", ev.iter().map(|x| x.kind()).collect::<Vec<_>>())?;
    d.set_item("events", e)?;
    d.set_item("events_dropped", dropped)?;
    d.set_item("impacts_drive", impacts.drive_side)?;
    d.set_item("impacts_back", impacts.back_side)?;
    d.set_item("transient_impacts", end.transient_impacts.total())?;
    d.set_item("periods", end.recorded)?;
    d.set_item("transient", end.transient)?;
    d.set_item("samples", samples)?;
    d.set_item("rtol", rtol)?;
    d.set_item("atol", atol)?;
    // The pair that ran (`auto` resolved by the tolerance).
    d.set_item("method", opts.resolved_method().name())?;
    Ok(d)
}

// ------------------------------------------------------------------------------------------
// bifurcation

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
    s.set_item("impacts_per_period", col(&|q| q.result.impacts_per_period()))?;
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

#[pyfunction(name = "bifurcation")]
#[pyo3(signature = (params, omega, both_directions=true, *, rtol=None, atol=None, method="auto", settling="adaptive", transient=None, transient_converging=None, record=None, lyapunov="auto", progress=None))]
#[allow(clippy::too_many_arguments)]
fn sweep<'py>(
    py: Python<'py>,
    params: &Bound<'py, PyAny>,
    omega: Vec<f64>,
    both_directions: bool,
    rtol: Option<f64>,
    atol: Option<f64>,
    method: &str,
    settling: &str,
    transient: Option<Bound<'_, PyAny>>,
    transient_converging: Option<Bound<'_, PyAny>>,
    record: Option<Bound<'_, PyAny>>,
    lyapunov: &str,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyDict>)> {
    let p = params_of(params)?;
    let opts = check(
        settings(
            rtol,
            atol,
            method,
            settling,
            transient.as_ref(),
            transient_converging.as_ref(),
            record.as_ref(),
            lyapunov,
        )?
        .options(),
    )?;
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
            bifurcation::sweep_until(
                &p,
                &omega,
                branches,
                &opts,
                &|_| {
                    let _ = tx.lock().map(|t| t.send(()));
                },
                stop,
            )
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
fn grid(min: f64, max: f64, points: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    let points = count("points", Some(points), 0, (2, regime::MAX_MAP_POINTS as u64))? as usize;
    if !(min.is_finite() && max.is_finite() && max > min) {
        return Err(py_err(wormgear::Error::InvalidArgument(format!(
            "grid({min}, {max}, {points}): needs finite min < max"
        ))));
    }
    Ok(bifurcation::linear_grid(min, max, points))
}

// ------------------------------------------------------------------------------------------
// Regime maps

/// What a regime map sweeps (checked in full when made): picklable by its exact TOML form,
/// which is what a Dask task receives.
#[pyclass(name = "MapSpec", module = "wormgear", frozen)]
struct PyMapSpec {
    inner: MapSpec,
}

#[pymethods]
impl PyMapSpec {
    #[new]
    #[pyo3(signature = (params, parameter, values, omega, *, rtol=None, atol=None, method="auto", settling="adaptive", transient=None, transient_converging=None, record=None, lyapunov="auto"))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        params: &Bound<'_, PyAny>,
        parameter: &str,
        values: Vec<f64>,
        omega: Vec<f64>,
        rtol: Option<f64>,
        atol: Option<f64>,
        method: &str,
        settling: &str,
        transient: Option<Bound<'_, PyAny>>,
        transient_converging: Option<Bound<'_, PyAny>>,
        record: Option<Bound<'_, PyAny>>,
        lyapunov: &str,
    ) -> PyResult<Self> {
        let s = settings(
            rtol,
            atol,
            method,
            settling,
            transient.as_ref(),
            transient_converging.as_ref(),
            record.as_ref(),
            lyapunov,
        )?;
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
fn run_column<'py>(
    py: Python<'py>,
    spec_toml: &str,
    index: &Bound<'py, PyAny>,
    threads: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyBytes>> {
    let index = count("index", Some(index), 0, (0, u32::MAX.into()))? as usize;
    let threads = count("threads", threads.as_ref(), 1, (1, 4096))? as usize;
    let spec = check(MapSpec::from_toml_for_column(spec_toml, index))?;
    if index >= spec.columns() {
        return Err(py_err(wormgear::Error::InvalidArgument(format!(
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
fn failed_column<'py>(py: Python<'py>, spec: &PyMapSpec, index: usize, reason: &str) -> Bound<'py, PyBytes> {
    PyBytes::new(py, &MapColumn::failed(&spec.inner, index, reason).to_bytes())
}

/// Runs every column on rayon (`threads`: None is one per core); `on_column(index, bytes)`
/// sees each complete column as it finishes. Returns the columns' bytes in column order.
#[pyfunction]
#[pyo3(signature = (spec, threads=None, on_column=None))]
fn run_map<'py>(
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
fn map_csv(spec: &PyMapSpec, columns: Vec<Vec<u8>>) -> PyResult<String> {
    Ok(assemble(&spec.inner, columns)?.csv(&spec.inner.params))
}

/// The map's table as columns (the columns of map.csv, numbers as arrays).
#[pyfunction]
fn map_table<'py>(py: Python<'py>, spec: &PyMapSpec, columns: Vec<Vec<u8>>) -> PyResult<Bound<'py, PyDict>> {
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
        cells.iter().map(|(_, c)| c.status.clone()).collect::<Vec<_>>(),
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
fn write_map(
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
        .detach(|| regime::write_files(&out, inner, &map, "wormgear (Python) regime_map", executor))
        .map_err(pyo3::exceptions::PyOSError::new_err)?;
    Ok(paths.iter().map(|p| p.display().to_string()).collect())
}

/// Counts of (ok, unsettled, failed) cells and the hysteresis cells of the columns.
#[pyfunction]
fn map_tally(spec: &PyMapSpec, columns: Vec<Vec<u8>>) -> PyResult<(usize, usize, usize, usize)> {
    let map = assemble(&spec.inner, columns)?;
    let (a, b, c) = map.tally();
    Ok((a, b, c, map.hysteresis().len()))
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // Load numpy's C API now: loaded lazily, a pending Ctrl-C could interrupt the import
    // inside the first array made after a long call.
    let _ = PyArray1::<f64>::zeros(m.py(), 0, false);
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("WORMGEAR_VERSION", wormgear_version())?;
    m.add_class::<PyParams>()?;
    m.add_class::<PyMapSpec>()?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(grid, m)?)?;
    m.add_function(wrap_pyfunction!(run_column, m)?)?;
    m.add_function(wrap_pyfunction!(failed_column, m)?)?;
    m.add_function(wrap_pyfunction!(run_map, m)?)?;
    m.add_function(wrap_pyfunction!(map_csv, m)?)?;
    m.add_function(wrap_pyfunction!(map_table, m)?)?;
    m.add_function(wrap_pyfunction!(map_tally, m)?)?;
    m.add_function(wrap_pyfunction!(write_map, m)?)?;
    Ok(())
}

/// The version of the wormgear library this module was built with.
fn wormgear_version() -> &'static str {
    wormgear::VERSION
}
