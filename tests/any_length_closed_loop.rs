//! The controllers, scenarios and closed-loop runs of a robot whose number of links is chosen
//! at run time (`DynController`, `DynScenario`) against the fixed-size ones: the same law and
//! the same run, to the bit, on every preset and in every mode of integration and control; and
//! the run-time-sized document, whose per-joint and per-coordinate lists take their length from
//! `robot.n_links`; and the learning environments of both cores, step for step in every action
//! mode, with ground changes, among obstacles and with autoreset.

use nalgebra::{DVector, Dyn, SVector};
use snakepf::io::{scenario_from_json, scenario_to_json};
use snakepf::{
    ActionMode, Adaptation, AutoReset, AutoResettingOf, ControlMode, Controller, ControllerState,
    DynController, DynEnvironment, DynScenario, EnvironmentConfig, EnvironmentOf, Friction,
    FrictionAdaptation, Ground, GroundChange, GroundChanges, Integrator, LinkForceModel,
    Observation, PRESETS, Scenario, ScenarioOf, SnakeError, Switching, run,
};

/// `scenario` for a fixed `N` and its run-time twin: the same samples, bit for bit (time,
/// state, torques, compensator, evaluations).
fn same_run<const N: usize, const J: usize, const D: usize>(scenario: Scenario<N, J, D>) {
    let twin = scenario.to_run_time();
    let (fixed, dynamic) = (run(&scenario), run(&twin));
    assert_eq!(fixed.outcome, dynamic.outcome, "N = {N}");
    assert_eq!(fixed.samples.len(), dynamic.samples.len());
    assert!(fixed.samples.len() > 10);
    for (a, b) in fixed.samples.iter().zip(&dynamic.samples) {
        assert_eq!(a.t, b.t);
        assert_eq!(
            a.state.plant.q.as_slice(),
            b.state.plant.q.as_slice(),
            "N = {N}, t = {}",
            a.t
        );
        assert_eq!(a.state.plant.qd.as_slice(), b.state.plant.qd.as_slice());
        assert_eq!(a.state.compensator, b.state.compensator);
        assert_eq!(a.state.friction, b.state.friction);
        assert_eq!(a.output.torques.as_slice(), b.output.torques.as_slice());
        assert_eq!(
            a.output.joint_surface.as_slice(),
            b.output.joint_surface.as_slice()
        );
        assert_eq!(a.output.heading, b.output.heading);
        assert_eq!(a.evaluations, b.evaluations);
    }
    assert_eq!(fixed.summary(), dynamic.summary());
}

/// Every preset (scaled to `N`), each for `duration` s, in each integration and control mode.
fn every_mode<const N: usize, const J: usize, const D: usize>(duration: f64) {
    for name in PRESETS {
        let mut scenario = Scenario::<N, J, D>::scaled_preset(name).unwrap();
        scenario.simulation.duration = duration;
        same_run(scenario);
    }
    let mut paper = Scenario::<N, J, D>::paper();
    paper.simulation.duration = duration;
    // Sampled control with the friction estimator.
    let mut sampled = paper;
    sampled.simulation.control = ControlMode::Sampled { period: 0.01 };
    sampled.controller.adaptation = Adaptation::Friction(FrictionAdaptation::default());
    same_run(sampled);
    // Dormand–Prince with boundary-layer switching and a torque limit.
    let mut adaptive = paper;
    adaptive.controller.switching = Switching::Saturation {
        boundary_layer: 0.05,
    };
    adaptive.controller.joint_control.torque_limit = Some(0.5);
    adaptive.simulation.integrator = Integrator::DormandPrince {
        rtol: 1e-6,
        atol: 1e-9,
        max_step: 0.01,
        min_step: 1e-9,
    };
    same_run(adaptive);
    // The PD baseline, with the gains per joint differing.
    let mut pd = paper;
    pd.controller.law = snakepf::ControlLaw::pd();
    pd.controller.joint_control.k = SVector::from_fn(|i, _| 1.0 + i as f64);
    same_run(pd);
}

#[test]
fn run_time_runs_are_the_fixed_runs_to_the_bit() {
    every_mode::<4, 3, 6>(3.0);
    every_mode::<10, 9, 12>(2.0);
    every_mode::<20, 19, 22>(1.0);
}

#[test]
fn a_thirty_link_run_is_the_same_in_both_cores() {
    // The long robot of tests/long_robots.rs: one and a half waves on the body.
    let mut scenario = Scenario::<30, 29, 32>::scaled_preset("paper").unwrap();
    scenario.controller.gait.phase_shift = 2.0 * core::f64::consts::PI * 1.5 / 29.0;
    scenario.controller.gait.amplitude = 0.2;
    scenario.simulation.duration = 2.0;
    same_run(scenario);
}

#[test]
fn a_run_time_controller_steps_and_differentiates_as_the_fixed_one() {
    let scenario = Scenario::<10, 9, 12>::circle();
    let mut fixed =
        Controller::<10, 9, 12>::new(scenario.robot, scenario.controller, Default::default())
            .unwrap();
    let dynamic_config = DynScenario::preset_with_links("circle", 10)
        .unwrap()
        .controller;
    let mut dynamic =
        DynController::new(scenario.robot, dynamic_config, Default::default()).unwrap();
    let mut q = scenario.initial.q;
    let mut qd = SVector::<f64, 12>::zeros();
    for k in 0..50 {
        let t = k as f64 * 0.01;
        q[2] = 0.3 * t.sin();
        qd[5] = 0.1 + 0.05 * t;
        let (qv, qdv) = (
            DVector::from_column_slice(q.as_slice()),
            DVector::from_column_slice(qd.as_slice()),
        );
        let a = fixed.step(t, &q, &qd, 0.01).unwrap();
        let b = dynamic.step(t, &qv, &qdv, 0.01).unwrap();
        assert_eq!(a.torques.as_slice(), b.torques.as_slice(), "step {k}");
        assert_eq!(a.phi_o_ddot, b.phi_o_ddot);
        assert_eq!(fixed.state(), dynamic.state());
    }
    let state: ControllerState = *fixed.state();
    let (qv, qdv) = (
        DVector::from_column_slice(q.as_slice()),
        DVector::from_column_slice(qd.as_slice()),
    );
    let a = fixed.control_jacobians(1.0, &q, &qd, &state).unwrap();
    let b = dynamic.control_jacobians(1.0, &qv, &qdv, &state).unwrap();
    assert_eq!(a.wrt_q.as_slice(), b.wrt_q.as_slice());
    assert_eq!(a.wrt_qd.as_slice(), b.wrt_qd.as_slice());
    assert_eq!(b.wrt_q.shape(), (9, 12));
}

/// The control law of the fixed controller of `N` links and of its run-time twin at a state
/// that bends every joint and moves every coordinate: the same output, to the bit.
fn same_law<const N: usize, const J: usize, const D: usize>() {
    let scenario = Scenario::<N, J, D>::scaled_preset("circle").unwrap();
    let fixed = Controller::<N, J, D>::new(scenario.robot, scenario.controller, Default::default())
        .unwrap();
    let dynamic = DynController::<f64>::new(
        scenario.robot,
        scenario.controller.to_run_time(),
        Default::default(),
    )
    .unwrap();
    let q = SVector::<f64, D>::from_fn(|i, _| {
        if i < J {
            0.4 * (0.7 * i as f64).sin()
        } else {
            0.3 + i as f64 * 0.01
        }
    });
    let qd = SVector::<f64, D>::from_fn(|i, _| 0.2 * (1.3 * i as f64).cos());
    let (qv, qdv) = (
        DVector::from_column_slice(q.as_slice()),
        DVector::from_column_slice(qd.as_slice()),
    );
    let state = ControllerState::default();
    let a = fixed.evaluate(2.5, &q, &qd, &state).unwrap();
    let b = dynamic.evaluate(2.5, &qv, &qdv, &state).unwrap();
    assert_eq!(a.torques.as_slice(), b.torques.as_slice(), "N = {N}");
    assert_eq!(a.joint_surface.as_slice(), b.joint_surface.as_slice());
    assert_eq!((a.phi_o_ddot, a.beta_sum), (b.phi_o_ddot, b.beta_sum));
    assert_eq!(a.heading, b.heading);
    assert!(a.torques.iter().all(|tau| tau.is_finite() && *tau != 0.0));
}

#[test]
fn the_control_law_of_long_robots_is_the_fixed_law_to_the_bit() {
    same_law::<21, 20, 23>();
    same_law::<50, 49, 52>();
    same_law::<100, 99, 102>();
    same_law::<200, 199, 202>();
}

/// A 30-link robot's document, with `extra` JSON fields in its `controller` section.
fn document(extra: &str) -> String {
    format!(
        r#"{{"robot": {{"n_links": 30, "link_mass": 0.5, "half_length": 0.1,
             "link_inertia": 0.0016, "ct": 2.0, "cn": 20.0}},
            "controller": {{{extra}}}}}"#
    )
}

#[test]
fn a_run_time_document_takes_its_list_lengths_from_the_robot() {
    // Lists left out take the paper's values for every joint and coordinate.
    let scenario: DynScenario = scenario_from_json(&document("")).unwrap();
    assert_eq!(
        scenario.controller.joint_control.k,
        DVector::repeat(29, 2.0)
    );
    assert_eq!(
        scenario.controller.joint_control.gamma,
        DVector::repeat(29, 15.0)
    );
    assert_eq!(scenario.initial.q.len(), 32);
    assert_eq!(scenario.initial.q[31], -5.0);
    assert_eq!(scenario.initial.qd, DVector::zeros(32));
    // Written as plain lists, and read back to the same scenario.
    let text = scenario_to_json(&scenario).unwrap();
    assert!(!text.contains("nrows"), "{text}");
    let again: DynScenario = scenario_from_json(&text).unwrap();
    assert_eq!(again, scenario);
    // The same document read for a fixed length is the same scenario.
    let fixed: Scenario<30, 29, 32> = scenario_from_json(&document("")).unwrap();
    assert_eq!(
        fixed.controller.joint_control.k.as_slice(),
        scenario.controller.joint_control.k.as_slice()
    );
    assert_eq!(fixed.initial.q.as_slice(), scenario.initial.q.as_slice());
    // Gains given per joint are kept.
    let gains: DynScenario = scenario_from_json(&document(&format!(
        r#""joint_control": {{"k": {:?}}}"#,
        vec![3.0; 29]
    )))
    .unwrap();
    assert_eq!(gains.controller.joint_control.k, DVector::repeat(29, 3.0));
    assert_eq!(
        gains.controller.joint_control.gamma,
        DVector::repeat(29, 15.0)
    );
}

#[test]
fn a_run_time_list_of_the_wrong_length_is_an_error_naming_it() {
    let short = document(r#""joint_control": {"k": [2.0, 2.0, 2.0]}"#);
    let error = scenario_from_json::<Dyn, Dyn, Dyn>(&short).unwrap_err();
    let message = error.to_string();
    assert!(message.contains("controller.joint_control.k"), "{message}");
    assert!(
        message.contains("has 3 values, the robot needs 29"),
        "{message}"
    );
    let state = document("").replace(
        r#""controller": {}"#,
        r#""controller": {}, "initial": {"qd": [0.0, 0.0]}"#,
    );
    let message = scenario_from_json::<Dyn, Dyn, Dyn>(&state)
        .unwrap_err()
        .to_string();
    assert!(message.contains("initial.qd"), "{message}");
    // The controller checks its lists the same way.
    let mut config = DynScenario::paper_with_links(30).controller;
    config.joint_control.gamma = DVector::repeat(5, 15.0);
    match DynController::<f64>::new(
        snakepf::RobotParams {
            n_links: 30,
            ..snakepf::RobotParams::paper()
        },
        config,
        Default::default(),
    ) {
        Err(SnakeError::ListLength {
            field,
            found,
            expected,
            ..
        }) => {
            assert_eq!(
                (field, found, expected),
                ("controller.joint_control.gamma", 5, 29)
            );
        }
        other => panic!("{other:?}"),
    }
    // Too many links is the robot's error, before any list is built.
    let huge = document("").replace(r#""n_links": 30"#, r#""n_links": 1000000000"#);
    let message = scenario_from_json::<Dyn, Dyn, Dyn>(&huge)
        .unwrap_err()
        .to_string();
    assert!(message.contains("n_links"), "{message}");
}

#[test]
fn a_fixed_scenario_is_its_run_time_scenarios_presets() {
    for name in PRESETS {
        for n in [4, 10] {
            let fixed = match n {
                4 => scenario_to_json(&Scenario::<4, 3, 6>::scaled_preset(name).unwrap()),
                _ => scenario_to_json(&Scenario::<10, 9, 12>::scaled_preset(name).unwrap()),
            }
            .unwrap();
            let dynamic = scenario_to_json(
                &ScenarioOf::<Dyn, Dyn, Dyn>::scaled_preset_with_links(name, n).unwrap(),
            )
            .unwrap();
            assert_eq!(fixed, dynamic, "{name}, N = {n}");
        }
    }
}

#[test]
fn a_fixed_scenario_of_another_length_is_an_error_not_a_panic() {
    // The generic constructors take the number of links; a fixed type of another `N` gives a
    // scenario that validation refuses.
    let robot = snakepf::RobotParams {
        n_links: 10,
        ..snakepf::RobotParams::paper()
    };
    let scenarios = [
        Scenario::<4, 3, 6>::on_robot(robot),
        Scenario::<4, 3, 6>::circle_with_links(10),
        Scenario::<4, 3, 6>::circuit_with_links(10),
        Scenario::<4, 3, 6>::swimming_with_links(10),
        snakepf::preset_in_world_with_links::<nalgebra::U4, nalgebra::U3, nalgebra::U6>("pegs", 10)
            .unwrap()
            .0,
    ];
    for scenario in scenarios {
        assert!(matches!(
            scenario.validate(),
            Err(SnakeError::LinkCountMismatch {
                found: 10,
                expected: 4
            })
        ));
    }
}

/// An observation laid out flat, whatever its storage.
fn flat<J: nalgebra::Dim>(observation: &Observation<J>) -> Vec<f64>
where
    nalgebra::DefaultAllocator: nalgebra::allocator::Allocator<J>,
{
    let mut out = vec![0.0; Observation::<J>::flat_len(observation.joint_angles.len())];
    observation.write_to(&mut out);
    out
}

/// The action of step `k` in `mode` for a robot of `joints` joints: values that move, some
/// beyond their bounds (clipped alike in both cores).
fn action(mode: ActionMode, joints: usize, k: usize) -> Vec<f64> {
    let wave = (k as f64 * 0.7).sin();
    match mode {
        ActionMode::None => vec![],
        ActionMode::Offset => vec![0.4 * wave],
        ActionMode::Gait => vec![0.3 * wave, 0.5 + 0.2 * wave, 1.4 + 3.0 * wave],
        ActionMode::Torque => (0..joints)
            .map(|i| 0.3 * (wave + i as f64).cos() * if k == 3 { 100.0 } else { 1.0 })
            .collect(),
    }
}

/// A fixed environment and its run-time twin (the same scenario and world) reset to the same
/// start and stepped with the same actions: every transition and the final state to the bit.
fn same_episodes<const N: usize, const J: usize, const D: usize, W>(
    scenario: Scenario<N, J, D>,
    world: W,
    config: EnvironmentConfig,
    steps: usize,
) where
    W: LinkForceModel<nalgebra::Const<N>> + LinkForceModel<Dyn> + Clone,
{
    let mut fixed = EnvironmentOf::new_in(scenario, config, world.clone()).unwrap();
    let mut dynamic: DynEnvironment<W> =
        EnvironmentOf::new_in(scenario.to_run_time(), config, world).unwrap();
    assert_eq!(flat(&fixed.observation()), flat(&dynamic.observation()));
    assert_eq!(
        flat(&fixed.reset(0.3, -0.2).unwrap()),
        flat(&dynamic.reset(0.3, -0.2).unwrap())
    );
    let (low, high) = fixed.observation_bounds();
    let (dyn_low, dyn_high) = dynamic.observation_bounds();
    assert_eq!((flat(&low), flat(&high)), (flat(&dyn_low), flat(&dyn_high)));
    for i in 0..=J {
        assert_eq!(fixed.action_bound(i), dynamic.action_bound(i));
    }
    for k in 0..steps {
        let a = action(config.action, J, k);
        let (f, d) = (fixed.step(&a).unwrap(), dynamic.step(&a).unwrap());
        let mode = config.action;
        assert_eq!(
            flat(&f.observation),
            flat(&d.observation),
            "{mode:?}, N = {N}, step {k}"
        );
        assert_eq!((f.reward, f.terms), (d.reward, d.terms));
        assert_eq!((f.termination, f.truncated), (d.termination, d.truncated));
    }
    let (f, d) = (fixed.state(), dynamic.state());
    assert_eq!(f.state.plant.q.as_slice(), d.state.plant.q.as_slice());
    assert_eq!(f.state.plant.qd.as_slice(), d.state.plant.qd.as_slice());
    assert_eq!(
        (f.steps, f.progress, f.offset, f.gait, f.phase),
        (d.steps, d.progress, d.offset, d.gait, d.phase)
    );
    assert_eq!(f.state.compensator, d.state.compensator);
    // A saved state restores in the twin.
    let mut restored = d.clone();
    restored.steps = 0;
    dynamic.set_state(restored).unwrap();
    assert_eq!(dynamic.time(), 0.0);
}

const MODES: [ActionMode; 4] = [
    ActionMode::None,
    ActionMode::Offset,
    ActionMode::Gait,
    ActionMode::Torque,
];

fn every_action_mode<const N: usize, const J: usize, const D: usize>() {
    let mut scenario = Scenario::<N, J, D>::scaled_preset("paper").unwrap();
    // A heavier ground from 0.0374 s on: it splits a control period.
    let change = GroundChange {
        at: 0.0374,
        ground: Ground::viscous(Friction { ct: 4.0, cn: 40.0 }),
    };
    scenario.robot.ground_changes = GroundChanges::new(&[change]).unwrap();
    for action in MODES {
        let config = EnvironmentConfig {
            action,
            corridor: 10.0,
            ..EnvironmentConfig::default()
        };
        same_episodes(scenario, snakepf::NoLoads, config, 12);
    }
}

#[test]
fn run_time_environments_step_as_the_fixed_ones_to_the_bit() {
    every_action_mode::<4, 3, 6>();
    every_action_mode::<10, 9, 12>();
    every_action_mode::<20, 19, 22>();
    // Among the pegs, whose contacts act on the links.
    let (pegs, world) = snakepf::preset_in_world::<8, 7, 10>("pegs").unwrap();
    let contacts = world.contacts().unwrap();
    for action in MODES {
        let config = EnvironmentConfig {
            action,
            ..EnvironmentConfig::default()
        };
        same_episodes(pegs, contacts.clone(), config, 8);
    }
}

#[test]
fn a_thirty_link_environment_in_the_none_mode_is_its_simulation() {
    let mut scenario = Scenario::<30, 29, 32>::scaled_preset("paper").unwrap();
    scenario.controller.gait.phase_shift = 2.0 * core::f64::consts::PI * 1.5 / 29.0;
    scenario.controller.gait.amplitude = 0.2;
    let mut scenario = scenario.to_run_time();
    let config = EnvironmentConfig {
        action: ActionMode::None,
        corridor: 10.0,
        ..EnvironmentConfig::default()
    };
    let mut env = DynEnvironment::new(scenario.clone(), config).unwrap();
    scenario.simulation.output_interval = config.control_period;
    scenario.simulation.duration = 20.0 * config.control_period;
    let mut expected = Vec::new();
    snakepf::simulate(&scenario, |s| expected.push(s.state.plant.clone())).unwrap();
    assert_eq!(expected.len(), 21);
    for (k, want) in expected.iter().enumerate().skip(1) {
        let step = env.step(&[]).unwrap();
        assert!(step.termination.is_none());
        assert_eq!(env.state().state.plant, *want, "after {k} steps");
    }
    assert_eq!(env.observation().joint_angles.len(), 29);
    // A torque action has one component per joint.
    let mut torques = DynEnvironment::new(
        scenario,
        EnvironmentConfig {
            action: ActionMode::Torque,
            ..config
        },
    )
    .unwrap();
    assert!(torques.step(&[0.0; 28]).is_err());
    assert!(torques.step(&[0.0; 29]).is_ok());
}

#[test]
fn run_time_autoreset_resets_as_the_fixed_one() {
    let config = EnvironmentConfig {
        time_limit: 0.2,
        ..EnvironmentConfig::default()
    };
    let scenario = Scenario::<6, 5, 8>::scaled_preset("paper").unwrap();
    for mode in [AutoReset::NextStep, AutoReset::SameStep] {
        let mut fixed = AutoResettingOf::new(EnvironmentOf::new(scenario, config).unwrap(), mode);
        let mut dynamic = AutoResettingOf::new(
            DynEnvironment::new(scenario.to_run_time(), config).unwrap(),
            mode,
        );
        // On the path (the preset starts beyond the default corridor), four steps an episode.
        assert_eq!(
            flat(&fixed.reset(0.0, 0.0).unwrap()),
            flat(&dynamic.reset(0.0, 0.0).unwrap())
        );
        fixed.set_next_start(0.3, 0.1);
        dynamic.set_next_start(0.3, 0.1);
        let mut resets = 0;
        for k in 0..11 {
            let a = [0.1 * k as f64];
            let (f, d) = (fixed.step(&a).unwrap(), dynamic.step(&a).unwrap());
            assert_eq!(
                flat(&f.observation),
                flat(&d.observation),
                "{mode:?}, step {k}"
            );
            assert_eq!(
                f.final_observation.as_ref().map(flat),
                d.final_observation.as_ref().map(flat)
            );
            assert_eq!(
                (f.reward, f.truncated, f.reset),
                (d.reward, d.truncated, d.reset)
            );
            resets += usize::from(d.reset);
        }
        assert_eq!(resets, 2, "{mode:?}");
    }
}
