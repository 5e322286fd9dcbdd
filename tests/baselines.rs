//! The baseline control laws (docs/model.md §8) against their own equations: the PD law's
//! torques and heading offset written out, and the linear law's surfaces decaying
//! exponentially on the nominal model.

mod common;

use common::Rng;
use nalgebra::SVector;
use snakepf::{
    ControlLaw, Controller, ControllerConfig, ControllerState, RobotParams, Sample, Scenario,
    simulate,
};

#[test]
fn the_pd_law_is_its_equations() {
    let (kp, kd, heading_gain) = (0.7, 0.04, 0.25);
    let config = ControllerConfig::<nalgebra::U3> {
        law: ControlLaw::Pd {
            kp,
            kd,
            heading_gain,
        },
        ..ControllerConfig::paper()
    };
    let controller =
        Controller::<4, 3, 6>::new(RobotParams::paper(), config, Default::default()).unwrap();
    let gait = config.gait;
    let delta = config.guidance.look_ahead;
    let mut rng = Rng::new(7);
    for _ in 0..100 {
        let t = rng.uniform(0.0, 100.0);
        let q = rng.vector::<6>(-1.0, 1.0);
        let qd = rng.vector::<6>(-0.5, 0.5);
        let out = controller
            .evaluate(t, &q, &qd, &ControllerState::default())
            .unwrap();
        // Line-of-sight along the x-axis: θ_ref = −atan(y/Δ).
        let (y, y_dot) = (q[5], qd[5]);
        let theta_ref = -(y / delta).atan();
        let theta_ref_dot = -delta * y_dot / (delta * delta + y * y);
        // Mean link angle: θ_i = Σ_{k>=i} φ_k + θ_N.
        let angles: Vec<f64> = (0..4)
            .map(|i| (i..3).map(|k| q[k]).sum::<f64>() + q[3])
            .collect();
        let rates: Vec<f64> = (0..4)
            .map(|i| (i..3).map(|k| qd[k]).sum::<f64>() + qd[3])
            .collect();
        let mean = angles.iter().sum::<f64>() / 4.0;
        let mean_rate = rates.iter().sum::<f64>() / 4.0;
        let error = (theta_ref - mean + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
            - std::f64::consts::PI;
        let phi_o = -heading_gain * error;
        let phi_o_dot = -heading_gain * (theta_ref_dot - mean_rate);
        for i in 0..3 {
            let phase = gait.frequency * t + i as f64 * gait.phase_shift;
            let reference = gait.amplitude * phase.sin() + phi_o;
            let reference_rate = gait.amplitude * gait.frequency * phase.cos() + phi_o_dot;
            let expected = kp * (reference - q[i]) + kd * (reference_rate - qd[i]);
            assert!(
                (out.torques[i] - expected).abs() < 1e-12,
                "joint {i}: {} vs {expected}",
                out.torques[i]
            );
        }
        assert!((out.compensator.phi_o - phi_o).abs() < 1e-12);
        assert_eq!(out.phi_o_ddot, 0.0);
    }
}

/// On its own nominal model the linear law makes every surface decay like `e^{−k t}`: the
/// products `s(t) e^{k t}` stay at their initial values.
#[test]
fn the_linear_law_decays_its_surfaces_exponentially_on_the_nominal_model() {
    let (joint_gain, head_gain) = (3.0, 5.0);
    let mut scenario = Scenario::<4, 3, 6>::paper();
    scenario.controller.law = ControlLaw::Linear {
        joint_gain,
        head_gain,
    };
    // The plant is the controller's model.
    scenario.robot = scenario
        .robot
        .with_friction(scenario.controller.nominal_friction);
    scenario.initial.q = SVector::<f64, 6>::new(0.2, -0.1, 0.3, 0.4, 0.0, -1.0);
    scenario.simulation.duration = 1.0;
    let mut samples: Vec<Sample<3, 6>> = Vec::new();
    simulate(&scenario, |s: &Sample<3, 6>| samples.push(*s)).unwrap();
    let first = samples[0].output;
    let last = samples.last().unwrap();
    let t = last.t;
    for i in 0..3 {
        let scaled = last.output.joint_surface[i] * (joint_gain * t).exp();
        let initial = first.joint_surface[i];
        assert!(
            (scaled - initial).abs() < 1e-6 * initial.abs().max(1e-3),
            "joint {i}: s(0) = {initial}, s(t) e^(kt) = {scaled}"
        );
    }
    let scaled = last.output.head_surface * (head_gain * t).exp();
    let initial = first.head_surface;
    assert!(
        (scaled - initial).abs() < 1e-6 * initial.abs(),
        "head: s(0) = {initial}, s(t) e^(kt) = {scaled}"
    );
    // The sliding mode on the same model reaches its surfaces in finite time instead.
    let mut sliding = scenario;
    sliding.controller.law = ControlLaw::SlidingMode;
    let mut end = None;
    simulate(&sliding, |s: &Sample<3, 6>| end = Some(*s)).unwrap();
    assert!(end.unwrap().output.joint_surface.amax() < 0.05);
}

#[test]
fn invalid_gains_name_the_field() {
    for (law, field) in [
        (
            r#"{"linear": {"joint_gain": 0}}"#,
            "controller.law.linear.joint_gain",
        ),
        (
            r#"{"linear": {"head_gain": -1}}"#,
            "controller.law.linear.head_gain",
        ),
        (r#"{"pd": {"kp": 0}}"#, "controller.law.pd.kp"),
        (r#"{"pd": {"kd": -1}}"#, "controller.law.pd.kd"),
        (
            r#"{"pd": {"heading_gain": -0.1}}"#,
            "controller.law.pd.heading_gain",
        ),
    ] {
        let doc = format!(
            r#"{{"robot": {{"n_links": 4, "link_mass": 0.5, "half_length": 0.1, "link_inertia": 0.0016, "ct": 2, "cn": 20}}, "controller": {{"law": {law}}}}}"#
        );
        match snakepf::io::scenario_from_json::<nalgebra::U4, nalgebra::U3, nalgebra::U6>(&doc) {
            Err(snakepf::io::ScenarioError::Invalid(error)) => {
                assert_eq!(error.field_path().unwrap().to_string(), field, "{error}");
            }
            other => panic!("{law}: {other:?}"),
        }
    }
    // Bare names mean the default gains.
    let doc = r#"{"robot": {"n_links": 4, "link_mass": 0.5, "half_length": 0.1, "link_inertia": 0.0016, "ct": 2, "cn": 20}, "controller": {"law": "pd"}}"#;
    let scenario: Scenario<4, 3, 6> = snakepf::io::scenario_from_json(doc).unwrap();
    assert_eq!(scenario.controller.law, ControlLaw::pd());
}

/// In the closed loop the PD law's torques at every sample are its equations at the sampled
/// state, and its offset steers towards the path: from 5 m to the right of the line, heading
/// along it, the robot turns left (the mean link angle grows towards `θ_ref > 0`) and closes on
/// the line.
#[test]
fn the_pd_closed_loop_turns_towards_the_path() {
    let mut scenario = Scenario::<4, 3, 6>::paper();
    scenario.controller.law = ControlLaw::pd();
    scenario.simulation.duration = 60.0;
    let controller = Controller::<4, 3, 6>::new(
        scenario.robot,
        scenario.controller,
        scenario.initial.compensator,
    )
    .unwrap();
    let mut samples: Vec<Sample<3, 6>> = Vec::new();
    simulate(&scenario, |s: &Sample<3, 6>| samples.push(*s)).unwrap();
    for s in &samples {
        let state = ControllerState {
            progress: Some(s.output.heading.frame.progress),
            ..ControllerState::default()
        };
        let again = controller
            .evaluate(s.t, &s.state.plant.q, &s.state.plant.qd, &state)
            .unwrap();
        assert_eq!(again.torques, s.output.torques, "at t = {}", s.t);
    }
    let last = samples.last().unwrap();
    let q = &last.state.plant.q;
    let mean_angle = (0..4)
        .map(|i| (i..3).map(|k| q[k]).sum::<f64>() + q[3])
        .sum::<f64>()
        / 4.0;
    assert!(mean_angle > 0.2, "mean heading {mean_angle} rad after 60 s");
    assert!(q[5] > -4.9, "still at y = {} m", q[5]);
}

/// The paper's controller diverges on a ground lighter than its model (0.3× the nominal
/// friction): the linearisation cancels friction that is not there, and the bounded switching
/// gain cannot hold the resulting negative damping. At 0.4× it holds, and both baselines
/// survive 0.3×.
#[test]
fn the_sliding_mode_diverges_below_a_third_of_the_model_friction() {
    let run = |scale: f64, law: ControlLaw| {
        let mut scenario = Scenario::<4, 3, 6>::paper();
        scenario.robot.ct = scale;
        scenario.robot.cn = 10.0 * scale;
        scenario.controller.law = law;
        scenario.simulation.duration = 10.0;
        simulate(&scenario, |_: &Sample<3, 6>| {})
    };
    match run(0.3, ControlLaw::SlidingMode) {
        Err(snakepf::SnakeError::Diverged { time, .. }) => assert!(time < 3.0, "at {time} s"),
        other => panic!("expected a divergence, got {other:?}"),
    }
    run(0.4, ControlLaw::SlidingMode).unwrap();
    run(0.3, ControlLaw::linear()).unwrap();
    run(0.3, ControlLaw::pd()).unwrap();
}
