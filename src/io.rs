//! Scenarios as TOML and JSON documents, the same schema as the serde types of `snake-core`.

use crate::{EnvironmentConfig, Links, ModelStorage, ScenarioOf, SnakeError, World};
use nalgebra::{DefaultAllocator, Dim};
use serde::de::DeserializeOwned;

/// Why a scenario document was rejected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The document is not valid TOML/JSON, or does not fit the schema (unknown or missing key,
    /// wrong type, wrong array length). `path` is the dotted path of the offending field
    /// (`"."` for the document itself: a syntax error names no field).
    #[error("scenario{}: {message}", FieldOf(path))]
    Parse {
        /// Dotted path of the field, e.g. `controller.joint_control.k`.
        path: String,
        /// What was wrong.
        message: String,
    },
    /// The document parsed but a value is out of range.
    #[error("scenario {0}")]
    Invalid(#[from] SnakeError),
}

/// ` field `path`` for a field's path, nothing for the document itself (`"."`).
struct FieldOf<'a>(&'a str);

impl core::fmt::Display for FieldOf<'_> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self.0 {
            "." => Ok(()),
            path => write!(f, " field `{path}`"),
        }
    }
}

fn parse_error(path: String, message: String) -> ScenarioError {
    let path = if path.is_empty() || path == "." {
        ".".to_owned()
    } else {
        path
    };
    ScenarioError::Parse { path, message }
}

fn validated<N: Links, J: Links, D: Dim>(
    scenario: ScenarioOf<N, J, D>,
) -> Result<ScenarioOf<N, J, D>, ScenarioError>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    Ok(scenario.validated()?.into_scenario())
}

/// Parses and validates a scenario from TOML.
///
/// # Example
/// Only `robot` is required (the other sections take the paper's values); a wrong field is
/// named with its dotted path:
/// ```
/// use nalgebra::{U3, U4, U6};
/// use snakepf::io::{ScenarioError, scenario_from_toml, scenario_to_toml};
/// use snakepf::Scenario;
///
/// let text = r#"
/// [robot]
/// n_links = 4
/// link_mass = 0.5
/// half_length = 0.1
/// link_inertia = 0.0016
/// ct = 2.0
/// cn = 20.0
///
/// [simulation]
/// duration = 30.0
/// "#;
/// let scenario: Scenario<4, 3, 6> = scenario_from_toml(text)?;
/// assert_eq!(scenario.simulation.duration, 30.0);
/// assert_eq!(scenario.controller, Scenario::<4, 3, 6>::paper().controller);
/// // A complete document reads back to the same scenario.
/// let again: Scenario<4, 3, 6> = scenario_from_toml(&scenario_to_toml(&scenario)?)?;
/// assert_eq!(again, scenario);
///
/// let bad = text.replace("duration = 30.0", "duration = -1.0");
/// // The lengths as nalgebra's types: `U4` is `Const<4>` (or `Dyn` for any number of links).
/// let error = scenario_from_toml::<U4, U3, U6>(&bad).unwrap_err();
/// assert!(error.to_string().contains("simulation.duration"), "{error}");
/// # Ok::<(), ScenarioError>(())
/// ```
pub fn scenario_from_toml<N: Links, J: Links, D: Dim>(
    text: &str,
) -> Result<ScenarioOf<N, J, D>, ScenarioError>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    validated(from_toml(text)?)
}

/// Parses and validates a scenario from JSON.
pub fn scenario_from_json<N: Links, J: Links, D: Dim>(
    text: &str,
) -> Result<ScenarioOf<N, J, D>, ScenarioError>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    validated(from_json(text)?)
}

/// Any schema type from TOML, with the failing field's path in the error and, where the TOML
/// parser knows it, the line and column in `text`.
pub fn from_toml<T: DeserializeOwned>(text: &str) -> Result<T, ScenarioError> {
    let located = |e: toml::de::Error| match e.span() {
        Some(span) => {
            let (line, column) = line_and_column(text, span.start);
            format!("line {line}, column {column}: {}", e.message())
        }
        None => e.message().to_owned(),
    };
    let deserializer =
        toml::Deserializer::parse(text).map_err(|e| parse_error(String::new(), located(e)))?;
    serde_path_to_error::deserialize(deserializer).map_err(|e| {
        let path = e.path().to_string();
        parse_error(path, located(e.into_inner()))
    })
}

/// The 1-based line and column (in characters) of byte `offset` of `text`.
fn line_and_column(text: &str, offset: usize) -> (usize, usize) {
    let (mut line, mut column) = (1, 1);
    for (_, c) in text.char_indices().take_while(|&(i, _)| i < offset) {
        (line, column) = if c == '\n' {
            (line + 1, 1)
        } else {
            (line, column + 1)
        };
    }
    (line, column)
}

/// Any schema type from a JSON value already in memory (a binding's dict, converted): errors
/// name the field's path and quote no line or column (the user wrote no JSON text).
pub fn from_json_value<T: DeserializeOwned>(value: serde_json::Value) -> Result<T, ScenarioError> {
    serde_path_to_error::deserialize(value).map_err(|e| {
        let path = e.path().to_string();
        parse_error(path, e.into_inner().to_string())
    })
}

/// Parses and validates a scenario from a JSON value.
pub fn scenario_from_json_value<N: Links, J: Links, D: Dim>(
    value: serde_json::Value,
) -> Result<ScenarioOf<N, J, D>, ScenarioError>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    validated(from_json_value(value)?)
}

/// A scenario and the world it runs in from a JSON value: the document's optional top-level
/// `world` section (obstacles and contact law, docs/model.md §12) is read as a [`World`] (the
/// empty plane without it), the rest as the scenario. Errors name the field from the
/// document's root (`world.obstacles[2].circle.radius`).
///
/// # Example
/// ```
/// use nalgebra::{U3, U4, U6};
/// use snakepf::io::scenario_in_world_from_json_value;
/// let document = serde_json::json!({
///     "robot": {"n_links": 4, "link_mass": 0.5, "half_length": 0.1, "link_inertia": 0.0016,
///               "ct": 2.0, "cn": 20.0},
///     "world": {"obstacles": [{"circle": {"center": [1.0, 0.2], "radius": 0.05}}]},
/// });
/// let (scenario, world) = scenario_in_world_from_json_value::<U4, U3, U6>(document.clone())?;
/// assert_eq!(world.obstacles.len(), 1);
/// assert_eq!(world.contact, snakepf::ContactParams::default());
///
/// let mut bad = document;
/// bad["world"]["obstacles"][0]["circle"]["radius"] = (-1.0).into();
/// let error = scenario_in_world_from_json_value::<U4, U3, U6>(bad).unwrap_err();
/// assert!(error.to_string().contains("world.obstacles[0].circle.radius"), "{error}");
/// # Ok::<(), snakepf::io::ScenarioError>(())
/// ```
pub fn scenario_in_world_from_json_value<N: Links, J: Links, D: Dim>(
    mut value: serde_json::Value,
) -> Result<(ScenarioOf<N, J, D>, World), ScenarioError>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    let world = value
        .as_object_mut()
        .and_then(|document| document.remove("world"));
    let scenario = scenario_from_json_value(value)?;
    let world = match world {
        Some(world) => world_from_json_value(world)?,
        None => World::default(),
    };
    Ok((scenario, world))
}

/// [`scenario_in_world_from_json_value`] from TOML text (a `[world]` table, `[[world.obstacles]]`
/// entries); a document without a world keeps the line and column in its errors.
pub fn scenario_in_world_from_toml<N: Links, J: Links, D: Dim>(
    text: &str,
) -> Result<(ScenarioOf<N, J, D>, World), ScenarioError>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    let value: serde_json::Value = from_toml(text)?;
    if value.get("world").is_none() {
        return Ok((scenario_from_toml(text)?, World::default()));
    }
    scenario_in_world_from_json_value(value)
}

/// A world from a JSON value (the scenario's `world` section), validated; errors name
/// `world.<field>`.
pub fn world_from_json_value(value: serde_json::Value) -> Result<World, ScenarioError> {
    let world: World = section_from_json_value("world", value)?;
    world.validate()?;
    Ok(world)
}

/// A scenario and its world as one JSON value: the scenario's document with a `world` section
/// when the world is not the default one (so that a scenario without a world reads back as it
/// was written).
pub fn scenario_in_world_to_json_value<N: Links, J: Links, D: Dim>(
    scenario: &ScenarioOf<N, J, D>,
    world: &World,
) -> Result<serde_json::Value, ScenarioError>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    let to_value = |e: serde_json::Error| parse_error(String::new(), e.to_string());
    let mut value = serde_json::to_value(scenario).map_err(to_value)?;
    if *world != World::default()
        && let Some(document) = value.as_object_mut()
    {
        document.insert(
            "world".into(),
            serde_json::to_value(world).map_err(to_value)?,
        );
    }
    Ok(value)
}

/// A scenario and its world as pretty JSON: without a world section when the world is the
/// default one (the text [`scenario_to_json`] writes, field for field in the same order).
pub fn scenario_in_world_to_json<N: Links, J: Links, D: Dim>(
    scenario: &ScenarioOf<N, J, D>,
    world: &World,
) -> Result<String, ScenarioError>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    if *world == World::default() {
        return scenario_to_json(scenario);
    }
    let value = scenario_in_world_to_json_value(scenario, world)?;
    serde_json::to_string_pretty(&value).map_err(|e| parse_error(String::new(), e.to_string()))
}

/// A scenario and its world as TOML: the scenario's document, then a `[world]` table when the
/// world is not the default one.
pub fn scenario_in_world_to_toml<N: Links, J: Links, D: Dim>(
    scenario: &ScenarioOf<N, J, D>,
    world: &World,
) -> Result<String, ScenarioError>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    let mut text = scenario_to_toml(scenario)?;
    if *world != World::default() {
        #[derive(serde::Serialize)]
        struct Document<'a> {
            world: &'a World,
        }
        let section = toml::to_string(&Document { world })
            .map_err(|e| parse_error(String::new(), e.to_string()))?;
        text.push('\n');
        text.push_str(&section);
    }
    Ok(text)
}

/// A learning environment's configuration from a JSON value (the fields of
/// [`EnvironmentConfig`], each optional), validated; errors name `environment.<field>`.
pub fn environment_from_json_value(
    value: serde_json::Value,
) -> Result<EnvironmentConfig, ScenarioError> {
    let config: EnvironmentConfig = section_from_json_value("environment", value)?;
    config.validate()?;
    Ok(config)
}

/// The section `name` of a document from its JSON value alone: errors name its fields from the
/// document's root (`name.<field>`), as if the whole document had been read.
fn section_from_json_value<T: DeserializeOwned>(
    name: &str,
    value: serde_json::Value,
) -> Result<T, ScenarioError> {
    let mut document: std::collections::BTreeMap<String, T> =
        from_json_value(serde_json::json!({ name: value }))?;
    // The map has the one key just put in.
    document
        .remove(name)
        .ok_or_else(|| parse_error(name.to_owned(), "missing".to_owned()))
}

/// A learning environment's configuration as JSON, every field present.
pub fn environment_to_json(config: &EnvironmentConfig) -> Result<String, ScenarioError> {
    serde_json::to_string(config).map_err(|e| parse_error(String::new(), e.to_string()))
}

/// Any schema type from JSON, with the failing field's path in the error.
pub fn from_json<T: DeserializeOwned>(text: &str) -> Result<T, ScenarioError> {
    let mut deserializer = serde_json::Deserializer::from_str(text);
    let value = serde_path_to_error::deserialize(&mut deserializer).map_err(|e| {
        let path = e.path().to_string();
        parse_error(path, e.into_inner().to_string())
    })?;
    deserializer
        .end()
        .map_err(|e| parse_error(String::new(), e.to_string()))?;
    Ok(value)
}

/// The JSON Schema (draft 2020-12) of a scenario document, generated from the Rust types: every
/// field with its description (unit, valid range, default), which fields are required (only
/// `robot` and its fields), and every variant's spelling. Lists whose length depends on the
/// number of links `N` say so in their description.
pub fn scenario_schema() -> serde_json::Value {
    let mut schema = schemars::schema_for!(crate::Scenario<4, 3, 6>).to_value();
    // The `world` section is read beside the scenario (`scenario_in_world_from_json_value`).
    let mut world = schemars::schema_for!(World).to_value();
    if let (Some(defs), Some(world_defs)) = (
        schema.get_mut("$defs").and_then(|d| d.as_object_mut()),
        world.as_object_mut().and_then(|w| w.remove("$defs")),
    ) && let Some(world_defs) = world_defs.as_object()
    {
        defs.extend(world_defs.clone());
    }
    if let Some(world) = world.as_object_mut() {
        world.remove("$schema");
        world.insert(
            "description".into(),
            "The obstacles the robot moves among (pegs and walls) and the contact law between \
             them and the links. Optional: the default is the empty plane."
                .into(),
        );
    }
    schema["properties"]["world"] = world;
    schema["title"] = "snakepf scenario".into();
    schema["description"] = "A closed-loop run of a planar snake robot under sliding-mode \
        path-following control: the robot, the controller, the initial state and the \
        simulation settings. Only `robot` is required; every other section and field takes \
        the value of the paper's scenario. Lists of one value per joint have N - 1 entries, \
        state vectors N + 2; the defaults shown for them are those of N = 4."
        .into();
    plain_descriptions(&mut schema);
    schema
}

/// Rust doc links (`` [`Name`] ``) read as plain code in a schema.
fn plain_descriptions(value: &mut serde_json::Value) {
    match value {
        serde_json::Value::Object(map) => {
            for (key, child) in map.iter_mut() {
                match child {
                    serde_json::Value::String(text) if key == "description" => {
                        *text = text
                            .replace("[`", "`")
                            .replace("`]", "`")
                            .replace('\n', " ");
                    }
                    _ => plain_descriptions(child),
                }
            }
        }
        serde_json::Value::Array(items) => items.iter_mut().for_each(plain_descriptions),
        _ => {}
    }
}

/// A scenario as TOML.
pub fn scenario_to_toml<N: Links, J: Links, D: Dim>(
    scenario: &ScenarioOf<N, J, D>,
) -> Result<String, ScenarioError>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    toml::to_string(scenario).map_err(|e| parse_error(String::new(), e.to_string()))
}

/// A scenario as pretty JSON.
pub fn scenario_to_json<N: Links, J: Links, D: Dim>(
    scenario: &ScenarioOf<N, J, D>,
) -> Result<String, ScenarioError>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    serde_json::to_string_pretty(scenario).map_err(|e| parse_error(String::new(), e.to_string()))
}
