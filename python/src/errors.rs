//! The exception classes, made here from the one table of error kinds
//! (`wormgear::error::ErrorKind::info`): each kind is bound to its class by the
//! `PythonException` value the table gives, never by a name looked up at raise time.
//! Each class derives from the built-in it refines (ValueError for bad input,
//! ArithmeticError for a blown-up trajectory), so that code catching those keeps working.

use pyo3::exceptions::{PyArithmeticError, PyException, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyTuple, PyType};
use wormgear::error::{Error, PythonException};

static CLASSES: PyOnceLock<Vec<Py<PyType>>> = PyOnceLock::new();

/// The built-in a class refines.
type Builtin = fn(Python<'_>) -> Bound<'_, PyType>;

/// A class's name, its built-in base (besides WormgearError) and its docstring.
// The closures stay: `Python::get_type::<T>` as a path does not coerce to the higher-ranked
// `Builtin` (its lifetimes are early-bound).
#[allow(clippy::redundant_closure_for_method_calls)]
fn spec(which: PythonException) -> (&'static str, Option<Builtin>, &'static str) {
    use PythonException as P;
    match which {
        P::WormgearError => ("WormgearError", None, "Base class of every wormgear error."),
        P::InvalidParameterError => (
            "InvalidParameterError",
            Some(|py| py.get_type::<PyValueError>()),
            "A parameter out of its range, an unknown name, or a combination the model cannot integrate. `field` is the parameter's name.",
        ),
        P::InvalidOptionError => (
            "InvalidOptionError",
            Some(|py| py.get_type::<PyValueError>()),
            "A solver, settling or grid option out of range. `field` is the option's name.",
        ),
        P::DivergenceError => (
            "DivergenceError",
            Some(|py| py.get_type::<PyArithmeticError>()),
            "The trajectory left every physical bound, or the step size underflowed.",
        ),
        P::StepBudgetError => (
            "StepBudgetError",
            Some(|py| py.get_type::<PyRuntimeError>()),
            "The solver's step budget ran out: the motion is not resolvable at the tolerance.",
        ),
    }
}

/// Makes every class and adds it to the module (at import).
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    let classes = CLASSES.get_or_try_init(py, || -> PyResult<Vec<Py<PyType>>> {
        let mut made: Vec<Py<PyType>> = Vec::new();
        for which in PythonException::ALL {
            let (name, builtin, doc) = spec(which);
            let bases = match builtin {
                None => PyTuple::new(py, [py.get_type::<PyException>()])?,
                Some(b) => PyTuple::new(py, [made[0].bind(py).clone(), b(py)])?,
            };
            let dict = PyDict::new(py);
            dict.set_item("__doc__", doc)?;
            dict.set_item("__module__", "wormgear")?;
            dict.set_item("field", py.None())?;
            let class = py.get_type::<PyType>().call1((name, bases, dict))?;
            made.push(class.cast_into::<PyType>()?.unbind());
        }
        Ok(made)
    })?;
    for (which, class) in PythonException::ALL.into_iter().zip(classes) {
        m.add(spec(which).0, class.bind(py))?;
    }
    Ok(())
}

fn class(py: Python<'_>, which: PythonException) -> Bound<'_, PyType> {
    let k = PythonException::ALL
        .iter()
        .position(|w| *w == which)
        .expect("every class is in ALL");
    CLASSES.get(py).expect("the classes are made at import")[k]
        .bind(py)
        .clone()
}

/// An exception of class `which` with `message` and `.field`.
pub fn typed(which: PythonException, message: String, field: Option<String>) -> PyErr {
    Python::attach(|py| {
        let made = (|| -> PyResult<PyErr> {
            let instance = class(py, which).call1((message,))?;
            instance.setattr("field", field)?;
            Ok(PyErr::from_value(instance))
        })();
        made.unwrap_or_else(|e| e)
    })
}

/// A library error as its typed exception, with `.field` where it names one.
pub fn py_err(e: Error) -> PyErr {
    typed(e.kind().info().python, e.to_string(), e.field().map(String::from))
}

pub fn check<T>(r: wormgear::Result<T>) -> PyResult<T> {
    r.map_err(py_err)
}
