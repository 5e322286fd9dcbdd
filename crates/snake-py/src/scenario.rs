//! Scenario documents: a Python dict (or JSON text) becomes the typed scenario in one
//! conversion, dict → JSON value → `Scenario<N>`, with errors that carry the dotted path of the
//! offending field from the document's root.

use crate::convert::LinkCount;
use crate::dispatch::dispatch_sized;
use crate::errors::{config_err, scenario_err, type_err};
use nalgebra::{DefaultAllocator, Dim};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PySequence, PyString};
use serde_json::Value;
use snakepf::World;
use snakepf::io::{
    scenario_in_world_from_json_value, scenario_in_world_from_toml, scenario_in_world_to_json,
    scenario_in_world_to_toml, scenario_to_json,
};
use snakepf::{Links, ModelStorage, ScenarioOf};

/// A scenario argument (a dict, or JSON text the user wrote) as a JSON value.
pub(crate) fn scenario_value(obj: &Bound<'_, PyAny>) -> PyResult<Value> {
    if obj.is_instance_of::<PyString>() {
        return json_text(obj, ".", "scenario");
    }
    if !obj.is_instance_of::<PyDict>() {
        return Err(type_err("scenario", "a dict (see paper_scenario())", obj));
    }
    to_json(obj, "")
}

/// JSON text a user passed (a `str`) as a value; invalid JSON is a `ConfigError` naming `field`,
/// its message calling the document `what`.
pub(crate) fn json_text(obj: &Bound<'_, PyAny>, field: &str, what: &str) -> PyResult<Value> {
    let text: String = obj.extract()?;
    serde_json::from_str(&text)
        .map_err(|e| config_err(field, format!("the {what} text is not valid JSON: {e}")))
}

/// A Python value as JSON, rejecting what JSON cannot hold with the dotted path of the value:
/// NaN and infinities (`ConfigError`), and objects that are not dicts, sequences, strings,
/// numbers, booleans or `None` (`TypeError`). NumPy arrays and scalars of any dtype are taken
/// like lists and Python numbers.
pub(crate) fn to_json(obj: &Bound<'_, PyAny>, path: &str) -> PyResult<Value> {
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
    if let Ok(world) = obj.cast::<crate::world::World>() {
        return Ok(world.get().json());
    }
    if let Ok(dict) = obj.cast::<PyDict>() {
        let mut map = serde_json::Map::new();
        for (key, value) in dict.iter() {
            let key: String = key
                .extract()
                .map_err(|_| type_err(here, "a dict with string keys", &key))?;
            let child = if path.is_empty() {
                key.clone()
            } else {
                format!("{path}.{key}")
            };
            map.insert(key, to_json(&value, &child)?);
        }
        return Ok(Value::Object(map));
    }
    if obj.is_instance_of::<PyInt>() {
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
    if obj.is_instance_of::<PyFloat>() {
        return finite_number(obj.extract::<f64>()?, here);
    }
    // NumPy arrays and scalars (any dtype) become Python lists and numbers.
    if obj.hasattr("tolist")? && obj.hasattr("dtype")? {
        return to_json(&obj.call_method0("tolist")?, path);
    }
    if let Ok(sequence) = obj.cast::<PySequence>() {
        let mut items = Vec::new();
        for (i, item) in sequence.try_iter()?.enumerate() {
            items.push(to_json(&item?, &format!("{path}[{i}]"))?);
        }
        return Ok(Value::Array(items));
    }
    // Other numbers (`fractions.Fraction`, `decimal.Decimal`, …).
    if let Ok(x) = obj.extract::<f64>() {
        return finite_number(x, here);
    }
    Err(type_err(here, "a JSON-compatible value", obj))
}

fn finite_number(x: f64, here: &str) -> PyResult<Value> {
    serde_json::Number::from_f64(x)
        .map(Value::Number)
        .ok_or_else(|| config_err(here, format!("`{here}` must be finite, got {x}")))
}

/// `robot.n_links` of a scenario value, to pick the model size.
pub(crate) fn links_of(value: &Value) -> PyResult<usize> {
    let robot = value
        .get("robot")
        .ok_or_else(|| config_err("robot", "the scenario needs a `robot` section".to_owned()))?;
    let n = robot.get("n_links").ok_or_else(|| {
        config_err(
            "robot.n_links",
            "the scenario needs `robot.n_links`, the number of links".to_owned(),
        )
    })?;
    n.as_u64()
        .map(|n| usize::try_from(n).unwrap_or(usize::MAX))
        .ok_or_else(|| {
            config_err(
                "robot.n_links",
                format!("`robot.n_links` must be a whole number of links >= 2, got {n}"),
            )
        })
}

/// Parses and validates a scenario value for `N` links, for a use that has no obstacles to
/// mind (a controller, the path): its `world` section, if any, is validated and left out.
pub(crate) fn parse<N: Links, J: Links, D: Dim>(value: Value) -> PyResult<ScenarioOf<N, J, D>>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    Ok(parse_in_world(value)?.0)
}

/// Parses and validates a scenario value for `N` links and its optional `world` section.
pub(crate) fn parse_in_world<N: Links, J: Links, D: Dim>(
    value: Value,
) -> PyResult<(ScenarioOf<N, J, D>, World)>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    scenario_in_world_from_json_value(value).map_err(scenario_err)
}

/// A scenario and its world as JSON text (the world only when it is not the empty default).
pub(crate) fn in_world_json<N: Links, J: Links, D: Dim>(
    scenario: &ScenarioOf<N, J, D>,
    world: &World,
) -> PyResult<String>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    scenario_in_world_to_json(scenario, world).map_err(scenario_err)
}

/// A scenario argument converted once, for whatever `N` its `robot.n_links` says:
/// `with_scenario!(obj, f(extra…))` calls `f::<N, J, D>(value, extra…)` with the JSON value
/// (fixed lengths up to 20 links, run-time ones beyond: [`dispatch_sized`]),
/// which `f` parses and validates with [`parse`].
macro_rules! with_scenario {
    ($obj:expr, $func:ident($($arg:expr),* $(,)?)) => {{
        let value = $crate::scenario::scenario_value($obj)?;
        let n_links = $crate::scenario::links_of(&value)?;
        $crate::dispatch::dispatch_sized!(n_links, $func(value $(, $arg)*))
    }};
}
pub(crate) use with_scenario;

fn normalized_json<N: Links, J: Links, D: Dim>(value: Value) -> PyResult<String>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    let (scenario, world) = parse_in_world::<N, J, D>(value)?;
    in_world_json(&scenario, &world)
}

fn toml_to_json<N: Links, J: Links, D: Dim>(text: &str) -> PyResult<String>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    let (scenario, world) = scenario_in_world_from_toml::<N, J, D>(text).map_err(scenario_err)?;
    in_world_json(&scenario, &world)
}

fn json_to_toml<N: Links, J: Links, D: Dim>(value: Value) -> PyResult<String>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    let (scenario, world) = parse_in_world::<N, J, D>(value)?;
    scenario_in_world_to_toml(&scenario, &world).map_err(scenario_err)
}

fn preset<N: Links, J: Links, D: Dim>(name: &str, scaled: bool, n_links: usize) -> PyResult<String>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    if let Some((scenario, world)) = snakepf::preset_in_world_with_links::<N, J, D>(name, n_links) {
        return in_world_json(&scenario, &world);
    }
    let scenario = if scaled {
        ScenarioOf::<N, J, D>::scaled_preset_with_links(name, n_links)
    } else {
        ScenarioOf::<N, J, D>::preset_with_links(name, n_links)
    };
    let scenario = scenario.ok_or_else(|| {
        config_err(
            "name",
            format!(
                "unknown preset {name:?}: the presets are {:?}",
                snakepf::PRESETS
                    .iter()
                    .chain(&snakepf::WORLD_PRESETS)
                    .collect::<Vec<_>>()
            ),
        )
    })?;
    scenario_to_json(&scenario).map_err(scenario_err)
}

/// The paper's scenario for `n_links` links, as JSON text.
#[pyfunction]
#[pyo3(signature = (n_links = LinkCount(4)), text_signature = "(n_links=4)")]
pub(crate) fn paper_scenario_json(n_links: LinkCount) -> PyResult<String> {
    dispatch_sized!(n_links.0, preset("paper", false, n_links.0))
}

/// A preset scenario (one of `PRESETS`) for `n_links` links (default: the preset's own robot's,
/// 10 for `swimming`, 4 for the others), as JSON text; `scaled`: `Scenario::scaled_preset`.
#[pyfunction]
#[pyo3(
    signature = (name, n_links = None, scaled = false),
    text_signature = "(name, n_links=None, scaled=False)"
)]
pub(crate) fn preset_scenario_json(
    name: &str,
    n_links: Option<LinkCount>,
    scaled: bool,
) -> PyResult<String> {
    let links = match n_links {
        Some(LinkCount(n)) => n,
        None => snakepf::preset_link_count(name)
            .or(snakepf::world_preset_link_count(name))
            .unwrap_or(4),
    };
    dispatch_sized!(links, preset(name, scaled, links))
}

fn sample_path<N: Links, J: Links, D: Dim>(
    value: Value,
    along_track: &[f64],
) -> PyResult<Vec<[f64; 2]>>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    let path = parse::<N, J, D>(value)?.controller.guidance.path;
    Ok(along_track
        .iter()
        .map(|&s| {
            let p = path.point_at(s);
            [p.x, p.y]
        })
        .collect())
}

/// The points of a scenario's path at the along-track positions `along_track` (m), shape
/// `(M, 2)`: for drawing the path, its arcs included.
#[pyfunction]
pub(crate) fn path_points<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    along_track: Vec<f64>,
) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
    if let Some(bad) = along_track.iter().find(|s| !s.is_finite()) {
        return Err(config_err(
            "along_track",
            format!("`along_track` contains a non-finite value ({bad})"),
        ));
    }
    let points = with_scenario!(scenario, sample_path(&along_track))?;
    let array = numpy::ndarray::Array2::from_shape_fn((points.len(), 2), |(i, j)| points[i][j]);
    Ok(numpy::IntoPyArray::into_pyarray(array, py))
}

/// Validates a scenario (dict or JSON text); returns it complete (every default filled in) as
/// JSON text.
#[pyfunction]
pub(crate) fn validate_scenario_json(scenario: &Bound<'_, PyAny>) -> PyResult<String> {
    with_scenario!(scenario, normalized_json())
}

/// Parses and validates a TOML scenario; returns it complete as JSON text.
#[pyfunction]
pub(crate) fn scenario_toml_to_json(text: &str) -> PyResult<String> {
    let value: Value = snakepf::io::from_toml(text).map_err(scenario_err)?;
    dispatch_sized!(links_of(&value)?, toml_to_json(text))
}

/// A scenario (dict or JSON text) as TOML.
#[pyfunction]
pub(crate) fn scenario_to_toml_text(scenario: &Bound<'_, PyAny>) -> PyResult<String> {
    with_scenario!(scenario, json_to_toml())
}

/// The JSON Schema of a scenario document, as JSON text.
#[pyfunction]
pub(crate) fn scenario_schema_json() -> String {
    snakepf::io::scenario_schema().to_string()
}
