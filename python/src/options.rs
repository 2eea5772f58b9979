//! Keyword options: counts checked as counts, and the sweep settings by the names, defaults
//! and rules of the one table (`wormgear_study::settings::SETTINGS`).

use crate::errors::{check, py_err};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use wormgear::error::Error;
use wormgear_study::settings::{SETTINGS, SweepSettings, names};

/// The range of a u32 count.
pub const U32: (u64, u64) = (0, u32::MAX as u64);

/// A count option: an int in [min, max], else InvalidOptionError naming the field (not
/// Python's OverflowError, an ArithmeticError that reads like a divergence).
pub fn count(field: &'static str, v: Option<&Bound<'_, PyAny>>, default: u64, (min, max): (u64, u64)) -> PyResult<u64> {
    let Some(v) = v.filter(|v| !v.is_none()) else {
        return Ok(default);
    };
    let bad = |why: String| py_err(Error::InvalidOption { field, reason: why });
    let repr = || v.repr().map(|r| r.to_string()).unwrap_or_default();
    if v.is_instance_of::<pyo3::types::PyBool>() || !v.is_instance_of::<pyo3::types::PyInt>() {
        return Err(bad(format!("must be an integer, not {}", repr())));
    }
    match v.extract::<i128>() {
        Ok(n) if n >= i128::from(min) && n <= i128::from(max) => Ok(n as u64),
        _ => Err(bad(format!("{} must be in {min}..={max}", repr()))),
    }
}

/// The sweep settings given as keywords (None: the default); any other keyword is an
/// InvalidOptionError that lists the settings.
pub fn sweep_settings(kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<SweepSettings> {
    let mut s = SweepSettings::default();
    let Some(kwargs) = kwargs else {
        return Ok(s);
    };
    for (k, v) in kwargs.iter() {
        let name: String = k.extract()?;
        let Some(setting) = SETTINGS.iter().find(|s| s.name == name) else {
            return Err(py_err(Error::InvalidOption {
                field: "settings",
                reason: format!("unknown keyword `{name}`; the sweep settings are {}", names()),
            }));
        };
        if v.is_none() {
            continue;
        }
        let text = if !setting.choices.is_empty() {
            v.extract::<String>()?
        } else if ["rtol", "atol"].contains(&setting.name) {
            format!("{:?}", v.extract::<f64>()?)
        } else {
            count(setting.name, Some(&v), 0, U32)?.to_string()
        };
        check(s.set(setting.name, &text))?;
    }
    Ok(s)
}

/// The table, for Python: one dict per setting (name, default, help, choices).
pub fn table(py: Python<'_>) -> PyResult<Bound<'_, pyo3::types::PyList>> {
    let rows = pyo3::types::PyList::empty(py);
    for s in SETTINGS {
        let row = PyDict::new(py);
        row.set_item("name", s.name)?;
        row.set_item("default", s.default)?;
        row.set_item("help", s.help)?;
        row.set_item("choices", s.choices.to_vec())?;
        rows.append(row)?;
    }
    Ok(rows)
}
