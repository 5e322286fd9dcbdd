//! Scenarios as TOML and JSON documents, the same schema as the serde types of `snake-core`.

use crate::{Scenario, SnakeError};
use serde::de::DeserializeOwned;

/// Why a scenario document was rejected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The document is not valid TOML/JSON, or does not fit the schema (unknown or missing key,
    /// wrong type, wrong array length). `path` is the dotted path of the offending field
    /// (`"."` for the document itself).
    #[error("scenario field `{path}`: {message}")]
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

fn parse_error(path: String, message: String) -> ScenarioError {
    let path = if path.is_empty() || path == "." {
        ".".to_owned()
    } else {
        path
    };
    ScenarioError::Parse { path, message }
}

fn validated<const N: usize, const J: usize, const D: usize>(
    scenario: Scenario<N, J, D>,
) -> Result<Scenario<N, J, D>, ScenarioError> {
    scenario.validate()?;
    Ok(scenario)
}

/// Parses and validates a scenario from TOML.
pub fn scenario_from_toml<const N: usize, const J: usize, const D: usize>(
    text: &str,
) -> Result<Scenario<N, J, D>, ScenarioError> {
    validated(from_toml(text)?)
}

/// Parses and validates a scenario from JSON.
pub fn scenario_from_json<const N: usize, const J: usize, const D: usize>(
    text: &str,
) -> Result<Scenario<N, J, D>, ScenarioError> {
    validated(from_json(text)?)
}

/// Any schema type from TOML, with the failing field's path in the error.
pub fn from_toml<T: DeserializeOwned>(text: &str) -> Result<T, ScenarioError> {
    let deserializer = toml::Deserializer::parse(text)
        .map_err(|e| parse_error(String::new(), e.message().to_owned()))?;
    serde_path_to_error::deserialize(deserializer).map_err(|e| {
        let path = e.path().to_string();
        parse_error(path, e.into_inner().message().to_owned())
    })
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

/// A scenario as TOML.
pub fn scenario_to_toml<const N: usize, const J: usize, const D: usize>(
    scenario: &Scenario<N, J, D>,
) -> Result<String, ScenarioError> {
    toml::to_string(scenario).map_err(|e| parse_error(String::new(), e.to_string()))
}

/// A scenario as pretty JSON.
pub fn scenario_to_json<const N: usize, const J: usize, const D: usize>(
    scenario: &Scenario<N, J, D>,
) -> Result<String, ScenarioError> {
    serde_json::to_string_pretty(scenario).map_err(|e| parse_error(String::new(), e.to_string()))
}
