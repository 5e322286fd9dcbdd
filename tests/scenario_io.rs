//! Scenarios as TOML and JSON: round trips, and errors that name the field.

use snakepf::io::{
    ScenarioError, scenario_from_json, scenario_from_toml, scenario_to_json, scenario_to_toml,
};
use snakepf::{Scenario, SnakeError};

mod common;

type Paper = Scenario<4, 3, 6>;

#[test]
fn paper_scenario_round_trips_through_toml_and_json() {
    let paper = Paper::paper();
    let toml = scenario_to_toml(&paper).unwrap();
    assert_eq!(
        scenario_from_toml::<nalgebra::U4, nalgebra::U3, nalgebra::U6>(&toml).unwrap(),
        paper,
        "{toml}"
    );
    let json = scenario_to_json(&paper).unwrap();
    assert_eq!(
        scenario_from_json::<nalgebra::U4, nalgebra::U3, nalgebra::U6>(&json).unwrap(),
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
    // A missing field of `robot` (the one required section).
    let missing = toml.replacen("link_mass = 0.5\n", "", 1);
    assert_eq!(parse_path(scenario_from_toml(&missing)), "robot");
    // Wrong type inside a list: the path names the entry.
    value["controller"]["joint_control"]["k"] = serde_json::json!([2.0, "x", 2.0]);
    assert_eq!(
        parse_path(scenario_from_json(&value.to_string())),
        "controller.joint_control.k[1]"
    );
    // Wrong type inside a variant.
    let mut value: serde_json::Value = serde_json::from_str(&json).unwrap();
    value["controller"]["guidance"]["path"]["straight"]["to"] = serde_json::json!([1.0, "y"]);
    assert_eq!(
        parse_path(scenario_from_json(&value.to_string())),
        "controller.guidance.path.straight.to[1]"
    );
    // Not a document at all.
    assert!(matches!(
        scenario_from_json::<nalgebra::U4, nalgebra::U3, nalgebra::U6>("{\"robot\": "),
        Err(ScenarioError::Parse { .. })
    ));
    assert!(matches!(
        scenario_from_json::<nalgebra::U4, nalgebra::U3, nalgebra::U6>("{} trailing"),
        Err(ScenarioError::Parse { .. })
    ));
}

#[test]
fn out_of_range_values_are_rejected_after_parsing() {
    let toml = scenario_to_toml(&Paper::paper()).unwrap();
    // TOML can spell NaN and infinity; validation rejects them with the field's name.
    for bad in ["nan", "inf", "-inf", "-0.5"] {
        let text = toml.replacen("link_mass = 0.5", &format!("link_mass = {bad}"), 1);
        match scenario_from_toml::<nalgebra::U4, nalgebra::U3, nalgebra::U6>(&text) {
            Err(ScenarioError::Invalid(SnakeError::InvalidParameter { field, .. })) => {
                assert_eq!(field, "robot.link_mass")
            }
            other => panic!("{bad}: {other:?}"),
        }
    }
    let wrong_n = toml.replacen("n_links = 4", "n_links = 5", 1);
    assert!(matches!(
        scenario_from_toml::<nalgebra::U4, nalgebra::U3, nalgebra::U6>(&wrong_n),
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

fn message(result: Result<Paper, ScenarioError>) -> String {
    match result {
        Err(error) => error.to_string(),
        Ok(_) => panic!("expected an error"),
    }
}

#[test]
fn wrong_lengths_are_explained_in_the_users_terms() {
    let k = message(scenario_from_json(
        r#"{"robot": {"n_links": 4, "link_mass": 0.5, "half_length": 0.1,
            "link_inertia": 0.0016, "ct": 2, "cn": 20},
            "controller": {"joint_control": {"k": [2, 2]}}}"#,
    ));
    assert!(
        k.contains("expected 3 values, one per joint for N = 4, got 2"),
        "{k}"
    );
    let q = message(scenario_from_json(
        r#"{"robot": {"n_links": 4, "link_mass": 0.5, "half_length": 0.1,
            "link_inertia": 0.0016, "ct": 2, "cn": 20},
            "initial": {"q": [0, 0, 0, 0, 0, 0, 0]}}"#,
    ));
    assert!(
        q.contains("expected 6 values [phi_1 .. phi_3, theta_N, p_x, p_y] for N = 4, got 7"),
        "{q}"
    );
}

use common::PAPER_ROBOT_TOML as ROBOT_ONLY;

#[test]
fn a_robot_alone_is_the_papers_scenario_on_that_robot() {
    let scenario: Paper = scenario_from_toml(ROBOT_ONLY).unwrap();
    assert_eq!(scenario, Paper::paper());
    let heavier = ROBOT_ONLY.replace("link_mass = 0.5", "link_mass = 0.7");
    let scenario: Paper = scenario_from_toml(&heavier).unwrap();
    assert_eq!(scenario.robot.link_mass, 0.7);
    assert_eq!(scenario.controller, Paper::paper().controller);
    assert_eq!(scenario.simulation, Paper::paper().simulation);
    // One field of a section: the rest of the section keeps the paper's values.
    let short = format!("{ROBOT_ONLY}\n[simulation]\nduration = 20\n");
    let scenario: Paper = scenario_from_toml(&short).unwrap();
    assert_eq!(scenario.simulation.duration, 20.0);
    assert_eq!(
        scenario.simulation.output_interval,
        Paper::paper().simulation.output_interval
    );
    let gains = format!("{ROBOT_ONLY}\n[controller.head_control]\nlambda = 2\n");
    let scenario: Paper = scenario_from_toml(&gains).unwrap();
    assert_eq!(scenario.controller.head_control.lambda, 2.0);
    assert_eq!(scenario.controller.head_control.gamma_theta, 10.0);
    assert_eq!(scenario.controller.gait, Paper::paper().controller.gait);
}

#[test]
fn variants_with_default_parameters_may_be_written_by_name() {
    use snakepf::{ControlMode, Integrator, Switching};
    let doc = format!(
        "{ROBOT_ONLY}\n[controller]\nswitching = \"saturation\"\n[simulation]\ncontrol = \"sampled\"\n"
    );
    let scenario: Paper = scenario_from_toml(&doc).unwrap();
    assert_eq!(
        scenario.controller.switching,
        Switching::Saturation {
            boundary_layer: Switching::default_boundary_layer()
        }
    );
    assert_eq!(
        scenario.simulation.control,
        ControlMode::Sampled {
            period: ControlMode::default_period()
        }
    );
    let doc = format!("{ROBOT_ONLY}\n[simulation]\nintegrator = \"rk4\"\n");
    let scenario: Paper = scenario_from_toml(&doc).unwrap();
    assert_eq!(scenario.simulation.integrator, Integrator::default());
    // The tagged spelling with some parameters left out.
    let doc = format!(
        "{ROBOT_ONLY}\n[controller.switching.tanh]\n[simulation]\ncontrol = \"sampled\"\n[simulation.integrator.dormand_prince]\nrtol = 1e-6\n"
    );
    let scenario: Paper = scenario_from_toml(&doc).unwrap();
    assert_eq!(
        scenario.controller.switching,
        Switching::Tanh {
            boundary_layer: 0.05
        }
    );
    assert!(matches!(
        scenario.simulation.integrator,
        Integrator::DormandPrince { rtol, atol, .. } if rtol == 1e-6 && atol == Integrator::default_atol()
    ));
    // A name that is not a variant, and a variant whose parameters have no default.
    let bad = format!("{ROBOT_ONLY}\n[controller]\nswitching = \"bang_bang\"\n");
    assert_eq!(parse_path(scenario_from_toml(&bad)), "controller.switching");
    assert!(message(scenario_from_toml(&bad)).contains("unknown variant `bang_bang`"));
    let bad = format!("{ROBOT_ONLY}\n[controller.guidance]\npath = \"straight\"\n");
    assert!(
        message(scenario_from_toml(&bad)).contains("missing field `from`"),
        "{}",
        message(scenario_from_toml(&bad))
    );
}

#[test]
fn toml_errors_give_the_line_and_column_of_the_users_file() {
    let syntax = format!("{ROBOT_ONLY}\n[simulation]\nduration = = 3\n");
    let text = message(scenario_from_toml(&syntax));
    assert!(text.contains("line 11, column"), "{text}");
    let typed = ROBOT_ONLY.replace("half_length = 0.1", "half_length = \"long\"");
    let text = message(scenario_from_toml(&typed));
    assert!(
        text.contains("robot.half_length") && text.contains("line 5, column 15"),
        "{text}"
    );
}

#[test]
fn the_schema_describes_every_field() {
    let schema = snakepf::io::scenario_schema();
    assert_eq!(schema["required"], serde_json::json!(["robot"]));
    // Every property of every definition has a description that gives a default or says it
    // is required.
    let defs = schema["$defs"].as_object().unwrap();
    let mut checked = 0;
    for (name, def) in defs {
        let objects = std::iter::once(def).chain(
            def["oneOf"].as_array().into_iter().flatten().flat_map(|v| {
                v["properties"]
                    .as_object()
                    .into_iter()
                    .flat_map(|p| p.values())
            }),
        );
        for object in objects {
            let Some(properties) = object["properties"].as_object() else {
                continue;
            };
            for (field, property) in properties {
                let description = property["description"].as_str().unwrap_or("");
                let lower = description.to_lowercase();
                assert!(
                    lower.contains("default") || lower.contains("required"),
                    "{name}.{field}: {description:?}"
                );
                checked += 1;
            }
        }
    }
    assert!(checked > 30, "only {checked} fields checked");
}

/// The schema carries the defaults of defaulted structs as values, the generic ones (the
/// compensator state, generic over its scalar) included.
#[test]
fn the_schema_gives_default_values() {
    let schema = snakepf::io::scenario_schema();
    let compensator = &schema["$defs"]["Compensator"]["properties"];
    assert_eq!(compensator["phi_o"]["default"], serde_json::json!(0.0));
    assert_eq!(compensator["phi_o_dot"]["default"], serde_json::json!(0.0));
    let gait = &schema["$defs"]["Gait"]["properties"];
    assert!(gait["amplitude"]["default"].is_number(), "{gait}");
}
