//! The settings a Python call describes, layered as the CLI layers them: the built-in defaults,
//! then a run folder's settings or a settings file, then `overrides` (a dict of the same
//! sections and keys), then `env`. The library checks the result and names the layer at fault.

use std::path::PathBuf;

use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

use crate::errors;
use neurogen::error::Origin;
use neurogen::spec::Settings;

/// The layer a call's `overrides` make, as errors name it.
const OVERRIDES: Origin = Origin::Argument("overrides");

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
    let mut layers: Vec<(Origin, toml::Table)> = Vec::new();
    match (&sources.run, &sources.settings) {
        (Some(_), Some(_)) => {
            return Err(errors::argument("run", "a run folder or a settings file (settings=), not both"));
        }
        (Some(dir), None) => {
            let of_run = neurogen::run::settings_of(dir).map_err(errors::input)?;
            let origin = Origin::from(dir.join(neurogen::run::SETTINGS_FILE));
            layers.push((
                origin.clone(),
                Settings::parse_layer(&of_run.to_toml(), &origin).map_err(errors::input)?,
            ));
        }
        (None, Some(path)) => {
            let text = neurogen::error::read_text(path).map_err(errors::input)?;
            let origin = Origin::from(path.as_path());
            layers.push((origin.clone(), Settings::parse_layer(&text, &origin).map_err(errors::input)?));
        }
        (None, None) => {}
    }
    if let Some(dict) = &sources.overrides {
        let toml::Value::Table(table) = to_toml(dict.as_any(), "overrides", 0)? else {
            return Err(errors::argument("overrides", "a dict"));
        };
        layers.push((OVERRIDES, table));
    }
    if let Some(env) = &sources.env {
        layers.push((Origin::Argument("env"), neurogen::task::layer_named(env)));
    }
    let mut settings = Settings::from_layers(&layers).map_err(errors::input)?;
    if !layers.iter().any(|(_, layer)| layer.contains_key("name")) {
        settings.name = derived_name(sources, &layers, &settings);
    }
    Ok(settings)
}

/// An unnamed run's name, as the CLI names one: the settings file's stem when the file sets more
/// than the environment and mode, then the environment (and `-modular`) when the file does not
/// name the run or the call chose the environment or mode.
fn derived_name(sources: &Sources<'_>, layers: &[(Origin, toml::Table)], settings: &Settings) -> String {
    let file = sources.settings.as_deref().zip(layers.first().map(|(_, t)| t));
    let chose = |t: &toml::Table| t.contains_key("environment") || t.contains_key("mode");
    let overrides_chose = layers.iter().any(|(origin, t)| *origin == OVERRIDES && chose(t));
    // What the overrides change, as the CLI's flags add theirs (`-pop20-gen5`): key and value.
    let mut changes = Vec::new();
    if let Some((_, overrides)) = layers.iter().find(|(origin, _)| *origin == OVERRIDES) {
        leaves(overrides, &mut changes);
    }
    neurogen::spec::derived_name(file, sources.env.is_some() || overrides_chose, settings, changes)
}

/// `population20`, `mutationcreep`... for every value `table` sets but the environment, the mode
/// and the name (which the name already says).
fn leaves(table: &toml::Table, parts: &mut Vec<String>) {
    for (key, value) in table {
        match value {
            _ if matches!(key.as_str(), "environment" | "mode" | "name") => {}
            toml::Value::Table(t) => leaves(t, parts),
            toml::Value::String(s) => parts.push(format!("{key}{s}")),
            other => parts.push(format!("{key}{other}")),
        }
    }
}

/// How deep `overrides` may nest: settings are two or three levels deep.
const MAX_DEPTH: usize = 16;

/// A Python value as TOML: bools, ints, floats, strings, lists and dicts of them.
fn to_toml(v: &Bound<'_, PyAny>, path: &str, depth: usize) -> PyResult<toml::Value> {
    if depth > MAX_DEPTH {
        return Err(errors::argument(
            path,
            format!("settings nested at most {MAX_DEPTH} deep (a dict that holds itself?)"),
        ));
    }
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
        let values = items.iter().enumerate().map(|(i, x)| to_toml(x, &format!("{path}[{i}]"), depth + 1));
        return Ok(toml::Value::Array(values.collect::<PyResult<_>>()?));
    }
    if let Ok(dict) = v.extract::<Bound<'_, PyDict>>() {
        let mut table = toml::Table::new();
        for (k, x) in dict.iter() {
            let key: String = k.extract().map_err(|_| errors::argument(path, "a dict with string keys"))?;
            let value = to_toml(&x, &format!("{path}[{key:?}]"), depth + 1)?;
            table.insert(key, value);
        }
        return Ok(toml::Value::Table(table));
    }
    // A numpy scalar (np.int64(10), np.float32(0.5), np.True_) is the Python value it holds.
    if v.py().import("numpy")?.getattr("generic").and_then(|g| v.is_instance(&g)).unwrap_or(false) {
        return to_toml(&v.call_method0("item")?, path, depth + 1);
    }
    Err(errors::argument(path, format!("a bool, number, string, list or dict, not {}", v.get_type().name()?)))
}
