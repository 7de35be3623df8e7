//! The library's errors as Python exceptions: what a user gave wrong is an `InputError` (a
//! `ValueError`) with the CLI's message, naming where the value came from and the fix; and the
//! checks of a Python call's own arguments.

use std::path::{Path, PathBuf};

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::{PyErr, create_exception};

create_exception!(
    neurogen,
    InputError,
    PyValueError,
    "A setting, file, folder or argument neurogen refuses: the message names where it came from and the fix."
);

/// A refused input, with the library's message; what the CLI calls a flag is an argument here.
pub fn input(e: neurogen::error::InputError) -> PyErr {
    match e {
        neurogen::error::InputError::Field {
            file: neurogen::error::Origin::CommandLine,
            field,
            expected,
        } => argument(&field, expected),
        e => InputError::new_err(neurogen::error::chain(&e)),
    }
}

/// An error from the library's edges: an input error when that is what it is, else a runtime
/// error with the whole chain of causes.
pub fn any(e: anyhow::Error) -> PyErr {
    match e.downcast::<neurogen::error::InputError>() {
        Ok(e) => input(e),
        Err(e) => PyRuntimeError::new_err(format!("{e:#}")),
    }
}

/// An argument of a Python call refused: `name`: what it must be.
pub fn argument(name: &str, expected: impl std::fmt::Display) -> PyErr {
    InputError::new_err(format!("argument `{name}`: expected {expected}"))
}

/// An integer argument from 0 to `max`, or the refusal naming it (not Python's OverflowError).
pub fn count(value: &Bound<'_, PyAny>, name: &str, max: u64) -> PyResult<u64> {
    let refused = || argument(name, format!("an integer from 0 to {max}, not {}", repr(value)));
    let n: u64 = if value.is_instance_of::<pyo3::types::PyBool>() {
        return Err(refused());
    } else {
        value.call_method0("__index__").and_then(|i| i.extract()).map_err(|_| refused())?
    };
    if n > max { Err(refused()) } else { Ok(n) }
}

/// An optional integer argument ([`count`]), `default` when None.
pub fn count_or(value: Option<&Bound<'_, PyAny>>, name: &str, max: u64, default: u64) -> PyResult<u64> {
    match value.filter(|v| !v.is_none()) {
        Some(v) => count(v, name, max),
        None => Ok(default),
    }
}

/// A `seed` argument, from 0 to the CLI's largest `--seed` (a settings file's signed 64 bits),
/// or None: a seed Python takes is one the CLI can replay.
pub fn seed(value: Option<&Bound<'_, PyAny>>) -> PyResult<Option<u64>> {
    match value.filter(|v| !v.is_none()) {
        Some(v) => Ok(Some(count(v, "seed", neurogen::spec::MAX_SEED)?)),
        None => Ok(None),
    }
}

/// A `seed` argument ([`seed`]), `default` when None.
pub fn seed_or(value: Option<&Bound<'_, PyAny>>, default: u64) -> PyResult<u64> {
    Ok(seed(value)?.unwrap_or(default))
}

/// A `threads` argument: 0 or None for one per core, at most the library's bound.
pub fn threads(value: Option<&Bound<'_, PyAny>>) -> PyResult<usize> {
    Ok(count_or(value, "threads", neurogen::ga::MAX_THREADS as u64, 0)? as usize)
}

/// A Python value as the user would write it, short.
pub fn repr(value: &Bound<'_, PyAny>) -> String {
    let text = value.repr().map(|r| r.to_string()).unwrap_or_else(|_| "an unprintable value".into());
    if text.chars().count() > 60 { format!("{}...", text.chars().take(57).collect::<String>()) } else { text }
}

/// The `.rrd` path a recording argument names, checked before any work.
pub fn recording_path(name: &str, path: PathBuf) -> PyResult<PathBuf> {
    if path.extension().is_none_or(|e| e != "rrd") {
        return Err(argument(name, format!("a path ending in .rrd, not `{}`", path.display())));
    }
    neurogen::error::check_output_file(name, Path::new(&path)).map_err(input)?;
    Ok(path)
}
