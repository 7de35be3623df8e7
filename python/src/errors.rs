//! The library's errors as Python exceptions: what a user gave wrong is an `InputError` (a
//! `ValueError`) with the CLI's message, naming where the value came from and the fix.

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::{PyErr, create_exception};

create_exception!(
    neurogen,
    InputError,
    PyValueError,
    "A setting, file, folder or argument neurogen refuses: the message names where it came from and the fix."
);

/// A refused input, with the library's message.
pub fn input(e: neurogen::error::InputError) -> PyErr {
    InputError::new_err(format!("{e:#}"))
}

/// An error from the library's edges: an input error when that is what it is, else a runtime
/// error with the whole chain of causes.
pub fn any(e: anyhow::Error) -> PyErr {
    if e.downcast_ref::<neurogen::error::InputError>().is_some() {
        InputError::new_err(format!("{e:#}"))
    } else {
        PyRuntimeError::new_err(format!("{e:#}"))
    }
}

/// An argument of a Python call refused: `name`: what it must be.
pub fn argument(name: &str, expected: impl std::fmt::Display) -> PyErr {
    InputError::new_err(format!("argument `{name}`: expected {expected}"))
}
