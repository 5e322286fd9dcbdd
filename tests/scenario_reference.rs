//! `docs/scenario.md` is generated from the scenario's JSON Schema (itself generated from the
//! Rust types), so the reference cannot drift from the code: this test regenerates it and fails
//! when the file differs (`SNAKEPF_BLESS=1 cargo test --test scenario_reference` rewrites it).
//! Every example in it is parsed and validated.

mod common;

use serde_json::Value;
use snakepf::Scenario;
use snakepf::io::{scenario_from_toml, scenario_schema};
use std::fmt::Write;

/// The robot section the examples follow.
fn robot() -> &'static str {
    common::PAPER_ROBOT_TOML.trim_start()
}

/// `(title, TOML after the robot section)`: one example of every variant. A body that starts
/// with its own `[robot]` section is the whole document.
const EXAMPLES: [(&str, &str); 17] = [
    (
        "The paper's scenario on this robot: nothing but the robot",
        "",
    ),
    (
        "A 20 s run",
        "[simulation]
duration = 20.0
",
    ),
    (
        "Switching: the paper's `sign` (the default)",
        "[controller]
switching = \"sign\"
",
    ),
    (
        "Switching: a boundary layer by name (default width 0.05)",
        "[controller]
switching = \"saturation\"
",
    ),
    (
        "Switching: `tanh` with its width",
        "[controller.switching.tanh]
boundary_layer = 0.01
",
    ),
    (
        "Integrator: RK4 with another step",
        "[simulation.integrator.rk4]
step = 0.0005
",
    ),
    (
        "Integrator: adaptive Dormand–Prince (needs a continuous switching law or sampled control)",
        "[controller]
switching = \"saturation\"

[simulation.integrator.dormand_prince]
rtol = 1e-6
atol = 1e-9
",
    ),
    (
        "Control: a digital controller at 100 Hz",
        "[simulation.control.sampled]
period = 0.01
",
    ),
    (
        "Path: a straight line at 45°, travelled towards +x, +y",
        "[controller.guidance]
look_ahead = 2.0

[controller.guidance.path.straight]
from = [0.0, 0.0]
to = [1.0, 1.0]
",
    ),
    (
        "Path: a circle of radius 3 m (the `circle` preset), the course previewed 0.3 m ahead",
        "[initial]
q = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]

[controller.guidance]
course_preview = 0.3

[controller.guidance.path.circle]
center = [0.0, 5.0]
radius = 3.0
",
    ),
    (
        "Path: a closed route with rounded corners (the `circuit` preset's rectangle)",
        "[controller.guidance]
course_preview = 0.3

[controller.guidance.path.waypoints]
points = [[0.0, 0.0], [6.0, 0.0], [6.0, 4.0], [0.0, 4.0]]
corner_radius = 1.0
closed = true
",
    ),
    (
        "Path: an open route with sharp corners, and integral LOS",
        "[controller.guidance]
integral_gain = 0.05

[controller.guidance.path.waypoints]
points = [[0.0, -5.0], [10.0, -5.0], [10.0, 5.0], [20.0, 5.0]]
",
    ),
    (
        "Initial state, gains and a torque limit",
        "[initial]
q = [0.1, -0.1, 0.0, 0.5, 0.0, -3.0]
qd = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]

[controller.joint_control]
k = [2.0, 2.0, 2.0]
gamma = [20.0, 20.0, 20.0]
torque_limit = 0.3

[controller.head_control]
lambda = 2.0
",
    ),
    (
        "Another ground: dry (Coulomb) friction in place of `ct`, `cn` (a whole document)",
        "[robot]
n_links = 4
link_mass = 0.5
half_length = 0.1
link_inertia = 0.0016

[robot.ground]
gravity = 9.81

[robot.ground.coulomb]
mu_t = 0.02
mu_n = 0.2
smoothing = 0.01
",
    ),
    (
        "A ground change: from 400 s on, scales (directional friction)",
        "[[robot.ground_changes]]
at = 400.0

[robot.ground_changes.ground.directional]
mu_forward = 0.01
mu_backward = 0.05
mu_normal = 0.2
",
    ),
    (
        "A baseline controller: model-free PD with its default gains",
        "[controller]
law = \"pd\"
",
    ),
    (
        "The paper's structure with linear feedback in place of the sliding mode",
        "[controller.law.linear]
joint_gain = 20.0
head_gain = 5.0
",
    ),
];

fn resolve<'a>(schema: &'a Value, node: &'a Value) -> &'a Value {
    match node["$ref"].as_str() {
        Some(reference) => {
            let name = reference.trim_start_matches("#/$defs/");
            resolve(schema, &schema["$defs"][name])
        }
        None => node,
    }
}

fn type_of(node: &Value) -> String {
    match &node["type"] {
        Value::String(t) if t == "array" => {
            let items = node["items"]["type"].as_str().unwrap_or("value");
            match node["maxItems"].as_u64() {
                Some(n) => format!("{n} {items}s"),
                None => format!("list of {items}s"),
            }
        }
        Value::String(t) => t.clone(),
        Value::Array(types) => types
            .iter()
            .filter_map(Value::as_str)
            .collect::<Vec<_>>()
            .join(" or "),
        _ => "table".to_owned(),
    }
}

fn cell(text: &str) -> String {
    text.replace('|', "\\|").replace('\n', " ")
}

/// One table row per leaf field under `path`, recursing into tables and variants.
fn rows(schema: &Value, path: &str, node: &Value, out: &mut String) {
    let node = resolve(schema, node);
    let Some(properties) = node["properties"].as_object() else {
        return;
    };
    for (name, property) in properties {
        let field = if path.is_empty() {
            name.clone()
        } else {
            format!("{path}.{name}")
        };
        let description = property["description"].as_str().unwrap_or("");
        // A variant field: `anyOf` (bare names allowed) or `oneOf` (tagged only).
        let variants = property["anyOf"]
            .as_array()
            .and_then(|any| any.iter().find(|v| v.get("$ref").is_some()))
            .map(|tagged| resolve(schema, tagged))
            .unwrap_or_else(|| resolve(schema, property));
        if let Some(one_of) = variants["oneOf"].as_array() {
            let names: Vec<String> = one_of
                .iter()
                .map(|v| match v["const"].as_str() {
                    Some(unit) => format!("`\"{unit}\"`"),
                    None => {
                        let tag = v["properties"].as_object().unwrap().keys().next().unwrap();
                        format!("`{tag}`")
                    }
                })
                .collect();
            let bare = if property.get("anyOf").is_some() {
                " (a variant with defaults for all its parameters may be written as its bare name)"
            } else {
                ""
            };
            writeln!(
                out,
                "| `{field}` | one of {} | {}{bare} |",
                names.join(", "),
                cell(description)
            )
            .unwrap();
            for variant in one_of {
                if let Some(tagged) = variant["properties"].as_object() {
                    let (tag, body) = tagged.iter().next().unwrap();
                    let variant_description = variant["description"].as_str().unwrap_or("");
                    writeln!(
                        out,
                        "| `{field}.{tag}` | table | {} |",
                        cell(variant_description)
                    )
                    .unwrap();
                    rows(schema, &format!("{field}.{tag}"), body, out);
                }
            }
            continue;
        }
        // A table, or an optional table (`anyOf` a table and null).
        let target = variants;
        if target.get("properties").is_some() {
            writeln!(out, "| `{field}` | table | {} |", cell(description)).unwrap();
            rows(schema, &field, target, out);
            continue;
        }
        // A list of tables: its entries' fields as `field[].…`.
        let entries = resolve(schema, &target["items"]);
        if entries.get("properties").is_some() {
            writeln!(
                out,
                "| `{field}` | list of tables | {} |",
                cell(description)
            )
            .unwrap();
            rows(schema, &format!("{field}[]"), entries, out);
            continue;
        }
        writeln!(
            out,
            "| `{field}` | {} | {} |",
            type_of(target),
            cell(description)
        )
        .unwrap();
    }
}

fn reference() -> String {
    let schema = scenario_schema();
    let mut out = String::new();
    out.push_str(
        "# The scenario format\n\n\
         <!-- Generated from the Rust types by `tests/scenario_reference.rs`; do not edit. \
         Regenerate with `SNAKEPF_BLESS=1 cargo test --test scenario_reference`. -->\n\n",
    );
    writeln!(out, "{}\n", schema["description"].as_str().unwrap()).unwrap();
    out.push_str(
        "A scenario is a TOML or JSON document (or, from Python, a dict). Units are SI: m, s, \
         kg, rad, N. Lists of one value per joint have `N − 1` entries and state vectors \
         `N + 2` (`q = [φ_1 … φ_{N−1}, θ_N, p_x, p_y]`). Unknown keys are rejected, and every \
         error names the field by its dotted path from the root, list entries included \
         (`controller.joint_control.gamma[2]`). The machine-readable form of this page is the \
         JSON Schema: `snakepf_rs.scenario_schema()`, `python -m snakepf_rs scenario schema`, \
         or `snakepf::io::scenario_schema()` in Rust.\n\n\
         Beyond the ranges below, validation checks that the output interval (and the control \
         period) are whole multiples of the RK4 step, that the run fits in \
         `simulation.limits.max_steps`, and that `dormand_prince` is not asked to integrate the \
         discontinuous `sign` law in continuous control.\n\n",
    );
    out.push_str("## Fields\n\n| field | type | meaning, unit, range, default |\n|---|---|---|\n");
    rows(&schema, "", &schema, &mut out);
    out.push_str(
        "\n## Examples\n\nEach example is a complete document: the `robot` section\n\n```toml\n",
    );
    out.push_str(robot());
    out.push_str(
        "```\n\nfollowed by what is shown (an example that starts with its own `[robot]` is the \
         whole document).\n",
    );
    for (title, body) in EXAMPLES {
        write!(out, "\n### {title}\n\n").unwrap();
        if body.is_empty() {
            out.push_str("(no more sections)\n");
        } else {
            write!(out, "```toml\n{body}```\n").unwrap();
        }
    }
    out
}

#[test]
fn every_example_is_a_valid_scenario() {
    for (title, body) in EXAMPLES {
        let document = if body.starts_with("[robot]") {
            body.to_owned()
        } else {
            format!("{}\n{body}", robot())
        };
        let scenario: Result<Scenario<4, 3, 6>, _> = scenario_from_toml(&document);
        assert!(scenario.is_ok(), "{title}: {scenario:?}");
    }
}

#[test]
fn docs_scenario_md_is_generated_from_the_schema() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/scenario.md");
    let generated = reference();
    if std::env::var_os("SNAKEPF_BLESS").is_some() {
        std::fs::write(path, &generated).unwrap();
    }
    let on_disk = std::fs::read_to_string(path).unwrap_or_default();
    assert!(
        on_disk == generated,
        "docs/scenario.md is stale: run `SNAKEPF_BLESS=1 cargo test --test scenario_reference`"
    );
}

#[test]
fn the_reference_names_every_leaf_field() {
    let text = reference();
    for field in [
        "`robot.n_links`",
        "`controller.gait.amplitude`",
        "`controller.joint_control.gamma`",
        "`controller.switching.saturation.boundary_layer`",
        "`controller.guidance.path.straight.to`",
        "`initial.compensator.phi_o`",
        "`simulation.integrator.dormand_prince.min_step`",
        "`simulation.control.sampled.period`",
        "`simulation.limits.max_steps`",
    ] {
        assert!(text.contains(field), "{field} missing");
    }
}
