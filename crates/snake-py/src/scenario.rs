//! Scenario documents: Python dicts cross the boundary as JSON text and are parsed by the
//! `snakepf` schema (so errors carry the dotted path of the offending field).

use crate::dispatch::dispatch;
use crate::errors::{config_err, scenario_err, type_err};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PySequence, PyString};
use snakepf::Scenario;
use snakepf::io::{scenario_from_json, scenario_from_toml, scenario_to_json, scenario_to_toml};

/// The JSON text of a scenario given as a dict (or as JSON text).
pub(crate) fn scenario_text(obj: &Bound<'_, PyAny>) -> PyResult<String> {
    if obj.is_instance_of::<PyString>() {
        return obj.extract();
    }
    if !obj.is_instance_of::<PyDict>() {
        return Err(type_err(
            "scenario",
            "a dict (see paper_scenario())",
            &type_name(obj),
        ));
    }
    Ok(to_json(obj, "")?.to_string())
}

fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map_or_else(|_| "?".to_owned(), |n| n.to_string())
}

/// A Python value as JSON, rejecting what JSON cannot hold with the dotted path of the value:
/// NaN and infinities (`ConfigError`), and objects that are not dicts, sequences, strings,
/// numbers, booleans or `None` (`TypeError`). NumPy arrays and scalars are accepted.
fn to_json(obj: &Bound<'_, PyAny>, path: &str) -> PyResult<serde_json::Value> {
    use serde_json::Value;
    let here = if path.is_empty() { "scenario" } else { path };
    if obj.is_none() {
        return Ok(Value::Null);
    }
    if let Ok(flag) = obj.cast::<PyBool>() {
        return Ok(Value::Bool(flag.is_true()));
    }
    if let Ok(text) = obj.cast::<PyString>() {
        return Ok(Value::String(text.to_string()));
    }
    if let Ok(dict) = obj.cast::<PyDict>() {
        let mut map = serde_json::Map::new();
        for (key, value) in dict.iter() {
            let key: String = key
                .extract()
                .map_err(|_| type_err(here, "a dict with string keys", &type_name(&key)))?;
            let child = if path.is_empty() {
                key.clone()
            } else {
                format!("{path}.{key}")
            };
            map.insert(key, to_json(&value, &child)?);
        }
        return Ok(Value::Object(map));
    }
    if obj.is_instance_of::<PyInt>()
        || (!obj.is_instance_of::<PyFloat>() && obj.hasattr("__index__")?)
    {
        if let Ok(n) = obj.extract::<i64>() {
            return Ok(Value::from(n));
        }
        if let Ok(n) = obj.extract::<u64>() {
            return Ok(Value::from(n));
        }
        return Err(config_err(
            here,
            format!("`{here}` is an integer too large to represent"),
        ));
    }
    if let Ok(x) = obj.extract::<f64>() {
        return serde_json::Number::from_f64(x)
            .map(Value::Number)
            .ok_or_else(|| config_err(here, format!("`{here}` must be finite, got {x}")));
    }
    if obj.hasattr("tolist")? {
        return to_json(&obj.call_method0("tolist")?, path);
    }
    if let Ok(sequence) = obj.cast::<PySequence>() {
        let mut items = Vec::new();
        for (i, item) in sequence.try_iter()?.enumerate() {
            items.push(to_json(&item?, &format!("{path}[{i}]"))?);
        }
        return Ok(Value::Array(items));
    }
    Err(type_err(here, "a JSON-compatible value", &type_name(obj)))
}

/// `robot.n_links` of a JSON scenario, to pick the model size.
pub(crate) fn links_of_json(text: &str) -> PyResult<usize> {
    let value: serde_json::Value = serde_json::from_str(text)
        .map_err(|e| config_err(".", format!("scenario is not valid JSON: {e}")))?;
    links_of(
        value
            .get("robot")
            .and_then(|r| r.get("n_links"))
            .and_then(serde_json::Value::as_u64),
    )
}

fn links_of(n: Option<u64>) -> PyResult<usize> {
    n.map(|n| usize::try_from(n).unwrap_or(usize::MAX))
        .ok_or_else(|| {
            config_err(
                "robot.n_links",
                "scenario needs `robot.n_links`, a positive integer".to_owned(),
            )
        })
}

/// Parses and validates a JSON scenario for `N` links.
pub(crate) fn parse<const N: usize, const J: usize, const D: usize>(
    text: &str,
) -> PyResult<Scenario<N, J, D>> {
    scenario_from_json(text).map_err(scenario_err)
}

fn normalized_json<const N: usize, const J: usize, const D: usize>(text: &str) -> PyResult<String> {
    scenario_to_json(&parse::<N, J, D>(text)?).map_err(scenario_err)
}

fn toml_to_json<const N: usize, const J: usize, const D: usize>(text: &str) -> PyResult<String> {
    let scenario: Scenario<N, J, D> = scenario_from_toml(text).map_err(scenario_err)?;
    scenario_to_json(&scenario).map_err(scenario_err)
}

fn json_to_toml<const N: usize, const J: usize, const D: usize>(text: &str) -> PyResult<String> {
    scenario_to_toml(&parse::<N, J, D>(text)?).map_err(scenario_err)
}

fn paper<const N: usize, const J: usize, const D: usize>() -> PyResult<String> {
    scenario_to_json(&Scenario::<N, J, D>::paper()).map_err(scenario_err)
}

/// The paper's scenario (SPEC §5) for `n_links` links, as JSON text.
#[pyfunction]
#[pyo3(signature = (n_links = 4))]
pub(crate) fn paper_scenario_json(n_links: usize) -> PyResult<String> {
    dispatch!(n_links, paper())
}

/// Validates a scenario (dict or JSON text); returns it as normalised JSON text.
#[pyfunction]
pub(crate) fn validate_scenario_json(scenario: &Bound<'_, PyAny>) -> PyResult<String> {
    let text = scenario_text(scenario)?;
    dispatch!(links_of_json(&text)?, normalized_json(&text))
}

/// Parses and validates a TOML scenario; returns it as JSON text.
#[pyfunction]
pub(crate) fn scenario_toml_to_json(text: &str) -> PyResult<String> {
    let value: serde_json::Value = snakepf::io::from_toml(text).map_err(scenario_err)?;
    let n = links_of(
        value
            .get("robot")
            .and_then(|r| r.get("n_links"))
            .and_then(serde_json::Value::as_u64),
    )?;
    dispatch!(n, toml_to_json(text))
}

/// A scenario (dict or JSON text) as TOML.
#[pyfunction]
pub(crate) fn scenario_to_toml_text(scenario: &Bound<'_, PyAny>) -> PyResult<String> {
    let text = scenario_text(scenario)?;
    dispatch!(links_of_json(&text)?, json_to_toml(&text))
}
