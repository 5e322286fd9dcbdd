//! Scenarios as TOML and JSON: round trips, and errors that name the field.

use snakepf::io::{
    ScenarioError, scenario_from_json, scenario_from_toml, scenario_to_json, scenario_to_toml,
};
use snakepf::{Scenario, SnakeError};

type Paper = Scenario<4, 3, 6>;

#[test]
fn paper_scenario_round_trips_through_toml_and_json() {
    let paper = Paper::paper();
    let toml = scenario_to_toml(&paper).unwrap();
    assert_eq!(
        scenario_from_toml::<4, 3, 6>(&toml).unwrap(),
        paper,
        "{toml}"
    );
    let json = scenario_to_json(&paper).unwrap();
    assert_eq!(
        scenario_from_json::<4, 3, 6>(&json).unwrap(),
        paper,
        "{json}"
    );
}

fn parse_path(result: Result<Paper, ScenarioError>) -> String {
    match result {
        Err(ScenarioError::Parse { path, .. }) => path,
        other => panic!("expected a parse error, got {other:?}"),
    }
}

#[test]
fn schema_errors_name_the_field() {
    let toml = scenario_to_toml(&Paper::paper()).unwrap();
    let json = scenario_to_json(&Paper::paper()).unwrap();

    // Unknown key (a typo).
    let typo = toml.replacen("look_ahead", "look_ahed", 1);
    assert_eq!(
        parse_path(scenario_from_toml(&typo)),
        "controller.guidance.look_ahed"
    );
    // Wrong array length for N = 4.
    let mut value: serde_json::Value = serde_json::from_str(&json).unwrap();
    value["controller"]["joint_control"]["k"] = serde_json::json!([2.0, 2.0]);
    assert_eq!(
        parse_path(scenario_from_json(&value.to_string())),
        "controller.joint_control.k"
    );
    // Wrong type.
    let text = toml.replacen("link_mass = 0.5", "link_mass = \"heavy\"", 1);
    assert_eq!(parse_path(scenario_from_toml(&text)), "robot.link_mass");
    // Missing key.
    let missing = toml.replacen("duration = 1000.0\n", "", 1);
    assert_eq!(parse_path(scenario_from_toml(&missing)), "simulation");
    // Not a document at all.
    assert!(matches!(
        scenario_from_json::<4, 3, 6>("{\"robot\": "),
        Err(ScenarioError::Parse { .. })
    ));
    assert!(matches!(
        scenario_from_json::<4, 3, 6>("{} trailing"),
        Err(ScenarioError::Parse { .. })
    ));
}

#[test]
fn out_of_range_values_are_rejected_after_parsing() {
    let toml = scenario_to_toml(&Paper::paper()).unwrap();
    // TOML can spell NaN and infinity; validation rejects them with the field's name.
    for bad in ["nan", "inf", "-inf", "-0.5"] {
        let text = toml.replacen("link_mass = 0.5", &format!("link_mass = {bad}"), 1);
        match scenario_from_toml::<4, 3, 6>(&text) {
            Err(ScenarioError::Invalid(SnakeError::InvalidParameter { field, .. })) => {
                assert_eq!(field, "robot.link_mass")
            }
            other => panic!("{bad}: {other:?}"),
        }
    }
    let wrong_n = toml.replacen("n_links = 4", "n_links = 5", 1);
    assert!(matches!(
        scenario_from_toml::<4, 3, 6>(&wrong_n),
        Err(ScenarioError::Invalid(SnakeError::LinkCountMismatch {
            found: 5,
            expected: 4
        }))
    ));
}

#[test]
fn the_toml_schema_reads_naturally() {
    let toml = scenario_to_toml(&Paper::paper()).unwrap();
    for expected in [
        "[robot]",
        "n_links = 4",
        "[controller.gait]",
        "switching = \"sign\"",
        "rk4",
        "continuous",
    ] {
        assert!(toml.contains(expected), "`{expected}` missing from\n{toml}");
    }
}
