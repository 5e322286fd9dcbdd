//! Friction adaptation (`controller.adaptation = "friction"`, docs/model.md §13): the momentum
//! the observer uses against the model's own (`G q̇` on `θ_N, p`) and its rate against the
//! model's friction force, the paper's law to the bit at zero gain, the estimate converging from
//! both sides, the paper's law diverging where the adaptive one does not, a mid-run change of
//! the ground, the digital controller's steps, and errors that name the field.

use nalgebra::{SVector, Vector2};
use snakepf::{
    Adaptation, Compensator, Controller, ControllerConfig, Friction, FrictionAdaptation,
    GroundChange, GroundChanges, RobotParams, Sample, Scenario, SnakeError, simulate,
};

type Samples = Vec<Sample<3, 6>>;

/// The paper's scenario on the true viscous ground `(ct, cn)` for `duration` seconds, with the
/// controller's `adaptation`.
fn scenario(ct: f64, cn: f64, duration: f64, adaptation: Adaptation) -> Scenario<4, 3, 6> {
    let mut scenario = Scenario::<4, 3, 6>::paper();
    scenario.robot = scenario.robot.with_friction(Friction { ct, cn });
    scenario.simulation.duration = duration;
    scenario.controller.adaptation = adaptation;
    scenario
}

fn run(scenario: &Scenario<4, 3, 6>) -> Result<Samples, SnakeError> {
    let mut samples = Vec::new();
    simulate(scenario, |s: &Sample<3, 6>| samples.push(*s))?;
    Ok(samples)
}

fn adaptive() -> Adaptation {
    Adaptation::Friction(FrictionAdaptation::default())
}

#[test]
fn zero_gain_is_the_papers_law_to_the_bit() {
    let frozen = Adaptation::Friction(FrictionAdaptation {
        initial_covariance: 0.0,
        ..FrictionAdaptation::default()
    });
    for nominal in [Friction::paper_nominal(), Friction { ct: 2.0, cn: 20.0 }] {
        let mut paper = scenario(2.0, 20.0, 30.0, Adaptation::None);
        paper.controller.nominal_friction = nominal;
        let mut adapted = paper;
        adapted.controller.adaptation = frozen;
        let (a, b) = (run(&paper).unwrap(), run(&adapted).unwrap());
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(&b) {
            assert_eq!(x.state.plant, y.state.plant);
            assert_eq!(x.state.compensator, y.state.compensator);
            assert_eq!(x.output.torques, y.output.torques);
            assert_eq!(
                x.output.friction_estimate,
                Vector2::new(nominal.ct, nominal.cn)
            );
            assert_eq!(
                y.output.friction_estimate,
                Vector2::new(nominal.ct, nominal.cn)
            );
        }
        // The observer ran all along: its momentum followed the robot's.
        assert!(b.last().unwrap().state.friction.is_some());
        assert!(a.last().unwrap().state.friction.is_none());
    }
}

/// The relative error of the final estimate against `(ct, cn)`.
fn final_error(samples: &Samples, ct: f64, cn: f64) -> (f64, f64) {
    let c = samples.last().unwrap().output.friction_estimate;
    ((c[0] - ct).abs() / ct, (c[1] - cn).abs() / cn)
}

#[test]
fn the_estimate_converges_from_both_sides() {
    // The model is (1, 10): a ground twice as rough, and one at half.
    for (ct, cn) in [(2.0, 20.0), (0.5, 5.0)] {
        let samples = run(&scenario(ct, cn, 200.0, adaptive())).unwrap();
        let (et, en) = final_error(&samples, ct, cn);
        assert!(
            et < 0.05 && en < 0.05,
            "ground ({ct}, {cn}): errors {et:.3}, {en:.3}"
        );
        // It moved the right way from the start.
        let early = samples[200].output.friction_estimate;
        assert!(
            (early[1] - 10.0).signum() == (cn - 10.0).signum(),
            "{early}"
        );
    }
}

#[test]
fn the_papers_law_diverges_at_a_third_of_its_friction_and_the_adaptive_law_does_not() {
    let paper = run(&scenario(0.3, 3.0, 60.0, Adaptation::None));
    assert!(paper.is_err(), "the paper's law at 0.3x completed");
    let samples = run(&scenario(0.3, 3.0, 60.0, adaptive())).unwrap();
    let last = samples.last().unwrap();
    assert!(last.t >= 60.0 - 1e-9);
    let (et, en) = final_error(&samples, 0.3, 3.0);
    assert!(et < 0.1 && en < 0.1, "errors {et:.3}, {en:.3}");
}

#[test]
fn the_adaptive_loop_survives_the_ground_dropping_to_a_tenth() {
    let mut scenario = scenario(2.0, 20.0, 200.0, adaptive());
    scenario.robot.ground_changes = GroundChanges::new(&[GroundChange {
        at: 60.0,
        ground: snakepf::Ground::viscous(Friction { ct: 0.2, cn: 2.0 }),
    }])
    .unwrap();
    let samples = run(&scenario).unwrap();
    let before = samples.iter().find(|s| s.t >= 60.0 - 1e-9).unwrap();
    assert!(
        (before.output.friction_estimate[1] - 20.0).abs() < 2.0,
        "{}",
        before.output.friction_estimate
    );
    let (et, en) = final_error(&samples, 0.2, 2.0);
    assert!(et < 0.1 && en < 0.1, "errors {et:.3}, {en:.3}");
}

#[test]
fn the_digital_controller_carries_its_estimate() {
    let robot = RobotParams::paper();
    let config = ControllerConfig {
        adaptation: adaptive(),
        ..ControllerConfig::<nalgebra::U3>::paper()
    };
    let mut controller = Controller::<4, 3, 6>::new(robot, config, Compensator::default()).unwrap();
    let start = controller.state().friction.unwrap();
    assert_eq!(start.coefficients, Vector2::new(1.0, 10.0));
    let q = SVector::<f64, 6>::from_column_slice(&[0.1, -0.2, 0.3, 0.2, 0.0, -5.0]);
    let qd = SVector::<f64, 6>::from_column_slice(&[0.3, -0.1, 0.2, 0.05, 0.04, 0.01]);
    let first = controller.step(0.0, &q, &qd, 0.01).unwrap();
    // The first step starts the filter at the measured momentum: no regressor yet, so no
    // change of the coefficients nor of the filtered momentum; the regressor's filter moves.
    let after = controller.state().friction.unwrap();
    assert_eq!(after.coefficients, start.coefficients);
    assert_eq!(first.friction_estimate, start.coefficients);
    let fresh = controller.fresh_friction_estimate(&q, &qd).unwrap();
    assert_eq!(after.momentum, fresh.momentum);
    assert!(after.regressor.amax() > 0.0);
    // Two more steps from other states: the coefficients move.
    controller.step(0.01, &q, &(qd * 1.5), 0.01).unwrap();
    controller
        .step(0.02, &(q * 1.1), &(qd * 0.5), 0.01)
        .unwrap();
    assert_ne!(
        controller.state().friction.unwrap().coefficients,
        start.coefficients
    );
    // A non-adaptive controller refuses an estimate.
    let mut plain =
        Controller::<4, 3, 6>::new(robot, ControllerConfig::paper(), Compensator::default())
            .unwrap();
    let mut state = *plain.state();
    state.friction = Some(after);
    assert!(matches!(
        plain.set_state(state),
        Err(SnakeError::InvalidChoice {
            field: "friction_estimate",
            ..
        })
    ));
}

/// The paper's scenario as a document with `controller` entries `text` added.
fn document(text: &str) -> String {
    let paper = snakepf::io::scenario_to_json(&Scenario::<4, 3, 6>::paper()).unwrap();
    let mut value: serde_json::Value = serde_json::from_str(&paper).unwrap();
    let extra: serde_json::Value = serde_json::from_str(&format!("{{{text}}}")).unwrap();
    let controller = value["controller"].as_object_mut().unwrap();
    for (key, entry) in extra.as_object().unwrap() {
        controller.insert(key.clone(), entry.clone());
    }
    value.to_string()
}

fn field_of(text: &str) -> String {
    match snakepf::io::scenario_from_json::<nalgebra::U4, nalgebra::U3, nalgebra::U6>(&document(
        text,
    )) {
        Ok(_) => panic!("accepted {text}"),
        Err(error) => error.to_string(),
    }
}

#[test]
fn bad_adaptation_names_the_field() {
    for (text, field) in [
        (
            r#""adaptation": {"friction": {"initial_covariance": -1}}"#,
            "controller.adaptation.friction.initial_covariance",
        ),
        (
            r#""adaptation": {"friction": {"filter": 0}}"#,
            "controller.adaptation.friction.filter",
        ),
        (
            r#""adaptation": {"friction": {"forgetting": -0.1}}"#,
            "controller.adaptation.friction.forgetting",
        ),
        (
            r#""adaptation": {"friction": {"max_covariance": 0}}"#,
            "controller.adaptation.friction.max_covariance",
        ),
        (
            r#""adaptation": {"friction": {"bounds": [2, 10]}}"#,
            "controller.adaptation.friction.bounds[0]",
        ),
        (
            r#""adaptation": {"friction": {"bounds": [0.5, 0.9]}}"#,
            "controller.adaptation.friction.bounds[1]",
        ),
        (r#""adaptation": {"friction": {"gain": [1, 1]}}"#, "gain"),
        (r#""adaptation": "everything""#, "everything"),
        (
            r#""adaptation": "friction", "law": "pd""#,
            "controller.adaptation",
        ),
    ] {
        let message = field_of(text);
        assert!(message.contains(field), "{text}: {message}");
    }
    // The bare name and the tagged form are the same; "none" is the default.
    let bare = snakepf::io::scenario_from_json::<nalgebra::U4, nalgebra::U3, nalgebra::U6>(
        &document(r#""adaptation": "friction""#),
    )
    .unwrap();
    assert_eq!(bare.controller.adaptation, adaptive());
    let tagged = snakepf::io::scenario_from_json::<nalgebra::U4, nalgebra::U3, nalgebra::U6>(
        &document(r#""adaptation": {"friction": {}}"#),
    )
    .unwrap();
    assert_eq!(tagged.controller.adaptation, adaptive());
    let none =
        snakepf::io::scenario_from_json::<nalgebra::U4, nalgebra::U3, nalgebra::U6>(&document(""))
            .unwrap();
    assert_eq!(none.controller.adaptation, Adaptation::None);
    // A document without adaptation is written without it (documents of today stay as they are).
    let text = snakepf::io::scenario_to_json(&none).unwrap();
    assert!(!text.contains("adaptation"));
    let text = snakepf::io::scenario_to_json(&bare).unwrap();
    assert!(text.contains("\"adaptation\""));
}
