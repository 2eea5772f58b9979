//! `wormgear.Params`: the model's SI parameters by name.

use crate::errors::{check, typed};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use wormgear::error::PythonException;
use wormgear::params::{PARAMETERS, Params};

/// The model's SI parameters, by name (`wormgear.Params.names()`): `Params(load_torque=500)`,
/// `p.mesh_damping_ratio = 0.1`. Every value is checked against its rule when set, and the
/// whole model when it runs; a bad value raises InvalidParameterError (a ValueError) naming
/// the field. `to_dict`/`from_dict` and `to_toml`/`from_toml` round-trip to the bit.
#[pyclass(name = "Params", module = "wormgear")]
#[derive(Clone)]
pub struct PyParams {
    pub inner: Params,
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
        typed(
            PythonException::InvalidParameterError,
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

pub fn params_of(obj: &Bound<'_, PyAny>) -> PyResult<Params> {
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
