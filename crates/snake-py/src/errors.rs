//! The one conversion point from core errors to Python exceptions.
//!
//! The exception classes live in `snakepf_rs/_errors.py` so that they can inherit from both
//! `snakepf_rs.SnakeError` and the builtin they refine: `ConfigError(SnakeError, ValueError)`,
//! `SimulationError(SnakeError, RuntimeError)`.

use pyo3::PyErr;
use pyo3::exceptions::{PyKeyboardInterrupt, PyTypeError};
use pyo3::prelude::*;
use snakepf::SnakeError;
use snakepf::io::ScenarioError;

pyo3::import_exception!(snakepf_rs._errors, ConfigError);
pyo3::import_exception!(snakepf_rs._errors, SimulationError);
pyo3::import_exception!(snakepf_rs._errors, NumericalError);
pyo3::import_exception!(snakepf_rs._errors, SimulationInterrupted);

/// `ConfigError(message, field)` for bad input, `SimulationError(message, time, quantity)` for
/// a run or control step that failed numerically, `NumericalError(message, quantity)` for a
/// computation whose finite input overflowed, `SimulationInterrupted(message, time)` (a
/// `KeyboardInterrupt`) for a run stopped by Ctrl-C.
pub(crate) fn to_py_err(error: SnakeError) -> PyErr {
    let message = error.to_string();
    if let Some(field) = error.field_path() {
        return ConfigError::new_err((message, field.to_string()));
    }
    match error {
        SnakeError::Diverged { time, quantity, .. } => {
            SimulationError::new_err((message, time, quantity))
        }
        SnakeError::SingularCompensator { time, .. } => {
            SimulationError::new_err((message, time, "sum of beta"))
        }
        SnakeError::NonFiniteInput { argument } | SnakeError::LengthMismatch { argument, .. } => {
            ConfigError::new_err((message, argument))
        }
        SnakeError::Overflow { quantity } => NumericalError::new_err((message, quantity)),
        SnakeError::NotPositiveDefinite => {
            NumericalError::new_err((message, "inertia matrix (not positive definite)"))
        }
        SnakeError::Interrupted { time } => SimulationInterrupted::new_err((message, time)),
        _ => NumericalError::new_err((message, None::<String>)),
    }
}

/// A `NumericalError` for a result that came out non-finite.
pub(crate) fn numerical_err(quantity: &str) -> PyErr {
    NumericalError::new_err((
        format!("`{quantity}` overflowed: the inputs are finite but too large for the computation"),
        quantity.to_owned(),
    ))
}

/// A scenario document that did not parse or validate.
pub(crate) fn scenario_err(error: ScenarioError) -> PyErr {
    match error {
        // A syntax error is the document's, not a field's.
        ScenarioError::Parse { ref path, .. } if path == "." => {
            ConfigError::new_err((error.to_string(), None::<String>))
        }
        ScenarioError::Parse { ref path, .. } => {
            ConfigError::new_err((error.to_string(), path.clone()))
        }
        ScenarioError::Invalid(inner) => to_py_err(inner),
        other => ConfigError::new_err((other.to_string(), None::<String>)),
    }
}

/// A `ConfigError` naming `field`.
pub(crate) fn config_err(field: &str, message: String) -> PyErr {
    ConfigError::new_err((message, field.to_owned()))
}

/// A `TypeError` for an argument of the wrong kind.
pub(crate) fn type_err(argument: &str, expected: &str, found: &Bound<'_, PyAny>) -> PyErr {
    let found = found
        .get_type()
        .name()
        .map_or_else(|_| "?".to_owned(), |n| n.to_string());
    PyTypeError::new_err(format!("`{argument}` must be {expected}, got {found}"))
}

/// Whether `error` (what stopped a computation: Ctrl-C, or an exception of a progress
/// callback) is a `KeyboardInterrupt`: the computation's partial result is then kept and handed
/// over with a `SimulationInterrupted`, any other exception propagates as it is.
pub(crate) fn is_interrupt(py: Python<'_>, error: &PyErr) -> bool {
    error.is_instance_of::<PyKeyboardInterrupt>(py)
}
