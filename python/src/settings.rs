//! The settings a Python call describes, layered as the CLI layers them: the built-in defaults,
//! then a run folder's settings or a settings file, then `overrides` (a dict of the same
//! sections and keys), then `env`. The library checks the result and names the layer at fault.

use std::path::PathBuf;

use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

use crate::errors;
use neurogen::spec::Settings;

/// Where a Python call's settings come from.
#[derive(Default)]
pub struct Sources<'py> {
    pub env: Option<String>,
    pub settings: Option<PathBuf>,
    pub run: Option<PathBuf>,
    pub overrides: Option<Bound<'py, PyDict>>,
}

/// The checked settings of `sources`.
pub fn resolve(sources: &Sources<'_>) -> PyResult<Settings> {
    let mut layers: Vec<(String, toml::Table)> = Vec::new();
    match (&sources.run, &sources.settings) {
        (Some(_), Some(_)) => {
            return Err(errors::argument("run", "a run folder or a settings file (settings=), not both"));
        }
        (Some(dir), None) => {
            let of_run = neurogen::run::settings_of(dir).map_err(errors::input)?;
            let origin = dir.join(neurogen::run::SETTINGS_FILE).display().to_string();
            layers.push((
                origin.clone(),
                Settings::parse_layer(&of_run.to_toml(), &origin).map_err(errors::input)?,
            ));
        }
        (None, Some(path)) => {
            let text = neurogen::error::read_text(path).map_err(errors::input)?;
            let origin = path.display().to_string();
            layers.push((origin.clone(), Settings::parse_layer(&text, &origin).map_err(errors::input)?));
        }
        (None, None) => {}
    }
    if let Some(dict) = &sources.overrides {
        let toml::Value::Table(table) = to_toml(dict.as_any(), "overrides")? else {
            return Err(errors::argument("overrides", "a dict"));
        };
        layers.push(("overrides".into(), table));
    }
    if let Some(env) = &sources.env {
        let mut t = toml::Table::new();
        t.insert("environment".into(), toml::Value::String(env.clone()));
        layers.push(("env".into(), t));
    }
    Settings::from_layers(&layers).map_err(errors::input)
}

/// A Python value as TOML: bools, ints, floats, strings, lists and dicts of them.
fn to_toml(v: &Bound<'_, PyAny>, path: &str) -> PyResult<toml::Value> {
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        let i: i64 = v.extract().map_err(|_| errors::argument(path, "an integer that fits 64 bits"))?;
        return Ok(toml::Value::Integer(i));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract()?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(v.extract()?));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let items: Vec<Bound<'_, PyAny>> = v.extract()?;
        let values = items.iter().enumerate().map(|(i, x)| to_toml(x, &format!("{path}[{i}]")));
        return Ok(toml::Value::Array(values.collect::<PyResult<_>>()?));
    }
    if let Ok(dict) = v.extract::<Bound<'_, PyDict>>() {
        let mut table = toml::Table::new();
        for (k, x) in dict.iter() {
            let key: String = k.extract().map_err(|_| errors::argument(path, "a dict with string keys"))?;
            let value = to_toml(&x, &format!("{path}[{key:?}]"))?;
            table.insert(key, value);
        }
        return Ok(toml::Value::Table(table));
    }
    Err(errors::argument(path, format!("a bool, number, string, list or dict, not {}", v.get_type().name()?)))
}
