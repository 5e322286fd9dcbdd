//! The learning environment (`snake_core::environment`): the `none` mode is `simulate` bit for
//! bit (ground changes included), the `torque` mode is the open-loop rollout bit for bit, the
//! `offset` and `gait` actions do what they say, the reward's terms are the quantities they
//! name, and episodes end as documented; in a world (`Environment::new_in`) the same holds
//! against `simulate_in` and `rollout_in`; autoreset in both of Gymnasium's modes.

use nalgebra::{Const, Matrix2, SVector, Vector2};
use snakepf::{
    ActionMode, AddedInertia, AutoReset, AutoResetting, Environment, EnvironmentConfig, Friction,
    GivenLoads, Ground, GroundChange, GroundChanges, LinkWrenches, PlantState, Scenario,
    SnakeError, Termination, rollout, rollout_in, simulate, simulate_in,
};
use std::ops::ControlFlow;

type Env4 = Environment<4, 3, 6>;

/// The default configuration with `action`, and a corridor wide enough for the paper's start
/// 5 m off the path.
fn config(action: ActionMode) -> EnvironmentConfig {
    EnvironmentConfig {
        action,
        corridor: 10.0,
        ..EnvironmentConfig::default()
    }
}

/// The states `simulate` samples every `period` for `steps` periods.
fn simulated(scenario: &Scenario<4, 3, 6>, period: f64, steps: usize) -> Vec<PlantState<6>> {
    let mut scenario = *scenario;
    scenario.simulation.output_interval = period;
    scenario.simulation.duration = steps as f64 * period;
    let mut states = Vec::new();
    simulate(&scenario, |s| states.push(s.state.plant)).unwrap();
    states
}

#[test]
fn none_mode_is_simulate_bit_for_bit() {
    let scenario = Scenario::<4, 3, 6>::paper();
    let mut env = Env4::new(scenario, config(ActionMode::None)).unwrap();
    let expected = simulated(&scenario, 0.05, 60);
    assert_eq!(env.state().state.plant, expected[0]);
    for (k, want) in expected.iter().enumerate().skip(1) {
        let step = env.step(&[]).unwrap();
        assert!(step.termination.is_none());
        assert_eq!(env.state().state.plant, *want, "after {k} steps");
    }
}

#[test]
fn none_mode_follows_ground_changes_at_their_time() {
    let mut scenario = Scenario::<4, 3, 6>::paper();
    let heavy = Ground::viscous(Friction { ct: 4.0, cn: 40.0 });
    let change = GroundChange {
        at: 0.0374,
        ground: heavy,
    };
    scenario.robot.ground_changes = GroundChanges::new(&[change]).unwrap();
    let mut env = Env4::new(scenario, config(ActionMode::None)).unwrap();
    let expected = simulated(&scenario, 0.05, 4);
    for want in &expected[1..] {
        env.step(&[]).unwrap();
        assert_eq!(env.state().state.plant, *want);
    }
    // Without the change the run differs from the first period on.
    let mut unchanged = Env4::new(Scenario::paper(), config(ActionMode::None)).unwrap();
    unchanged.step(&[]).unwrap();
    assert_ne!(unchanged.state().state.plant, expected[1]);
}

#[test]
fn torque_mode_is_the_rollout_bit_for_bit() {
    let scenario = Scenario::<4, 3, 6>::paper();
    let mut env = Env4::new(scenario, config(ActionMode::Torque)).unwrap();
    let plant = snakepf::Snake::<4, 3, 6>::new(scenario.robot).unwrap();
    let torques = [[0.1, -0.2, 0.05], [-0.3, 0.0, 0.2], [0.4, 0.1, -0.1]];
    for (k, tau) in torques.iter().enumerate() {
        // Period k spans [k T, (k + 1) T] in 50 equal RK4 steps.
        let dt = ((k + 1) as f64 * 0.05 - k as f64 * 0.05) / 50.0;
        let mut states = Vec::new();
        let initial = env.state().state.plant;
        let held = [SVector::from(*tau); 50];
        rollout(&plant, &initial, &held, dt, |_, x| {
            states.push(*x);
            ControlFlow::Continue(())
        })
        .unwrap();
        let step = env.step(tau).unwrap();
        assert_eq!(env.state().state.plant, states[50], "period {k}");
        // The joint work is the rectangle rule of |ψ φ̇| on the RK4 steps.
        let work: f64 = states[..50]
            .iter()
            .map(|x| (0..3).map(|j| (tau[j] * x.qd[j]).abs()).sum::<f64>() * dt)
            .sum();
        assert!((step.terms.energy - work).abs() <= 1e-12 * work);
    }
}

#[test]
fn torque_actions_are_clipped_to_the_bound() {
    let scenario = Scenario::<4, 3, 6>::paper();
    let mut clipped = Env4::new(scenario, config(ActionMode::Torque)).unwrap();
    let mut at_bound = clipped;
    assert_eq!(clipped.action_bound(2), Some((-1.0, 1.0)));
    assert_eq!(clipped.action_bound(3), None);
    clipped.step(&[5.0, -7.0, 0.5]).unwrap();
    at_bound.step(&[1.0, -1.0, 0.5]).unwrap();
    assert_eq!(clipped.state(), at_bound.state());
}

#[test]
fn offset_action_shifts_the_joints_and_turns_the_robot() {
    let scenario = Scenario::<4, 3, 6>::paper();
    let offset = 0.3;
    let mut env = Env4::new(scenario, config(ActionMode::Offset)).unwrap();
    env.reset(0.0, 0.0).unwrap();
    let mut straight = env;
    let period = 0.05;
    let gait_period = 2.0 * std::f64::consts::PI / scenario.controller.gait.frequency;
    let steps = (2.0 * gait_period / period).round() as usize;
    let mut joint_sum = SVector::<f64, 3>::zeros();
    for k in 0..2 * steps {
        env.step(&[offset]).unwrap();
        straight.step(&[0.0]).unwrap();
        if k >= steps {
            joint_sum += env.state().state.plant.q.fixed_rows::<3>(0);
        }
    }
    // Over whole gait periods (after the first) the joints average to the offset.
    let mean = joint_sum / steps as f64;
    for j in 0..3 {
        assert!(
            (mean[j] - offset).abs() < 0.02,
            "joint {j}: mean {}",
            mean[j]
        );
    }
    // A positive offset turns the robot clockwise: its heading falls below the straight run's.
    let heading = |e: &Env4| e.state().state.plant.q[3];
    assert!(heading(&env) < heading(&straight) - 0.1);
}

#[test]
fn the_offset_action_is_kept_for_the_next_period_and_clipped() {
    let scenario = Scenario::<4, 3, 6>::paper();
    let mut env = Env4::new(scenario, config(ActionMode::Offset)).unwrap();
    env.step(&[0.2]).unwrap();
    assert_eq!(env.state().offset, 0.2);
    env.step(&[-10.0]).unwrap();
    let bound = 2.0 * scenario.controller.gait.amplitude;
    assert_eq!(env.state().offset, -bound);
}

#[test]
fn gait_action_with_the_scenarios_gait_is_the_offset_action() {
    let scenario = Scenario::<4, 3, 6>::paper();
    let gait = scenario.controller.gait;
    let mut offset = Env4::new(scenario, config(ActionMode::Offset)).unwrap();
    let mut gait_env = Env4::new(scenario, config(ActionMode::Gait)).unwrap();
    for k in 0..100 {
        let phi_o = 0.1 * (k as f64 * 0.1).sin();
        offset.step(&[phi_o]).unwrap();
        gait_env
            .step(&[phi_o, gait.amplitude, gait.frequency])
            .unwrap();
    }
    // The phase ∫ω dt is summed per period instead of ωt: equal to rounding.
    let (a, b) = (offset.state().state.plant, gait_env.state().state.plant);
    assert!((a.q - b.q).amax() < 1e-9, "{}", (a.q - b.q).amax());
    let phase = gait_env.state().phase;
    assert!((phase - gait.frequency * 5.0).abs() < 1e-12);
}

#[test]
fn gait_frequency_changes_keep_the_phase_continuous() {
    let scenario = Scenario::<4, 3, 6>::paper();
    let mut env = Env4::new(scenario, config(ActionMode::Gait)).unwrap();
    let gait = scenario.controller.gait;
    for k in 0..40 {
        let frequency = if k % 2 == 0 { 0.5 } else { 2.0 } * gait.frequency;
        env.step(&[0.0, gait.amplitude, frequency]).unwrap();
    }
    // The phase advanced by ∫ω dt over the alternating frequencies.
    let expected = 20.0 * 0.05 * (0.5 + 2.0) * gait.frequency;
    assert!((env.state().phase - expected).abs() < 1e-12);
    // Back at a steady frequency the joints track the gait at the accumulated phase.
    for _ in 0..100 {
        env.step(&[0.0, gait.amplitude, gait.frequency]).unwrap();
    }
    let q = env.state().state.plant.q;
    let phase = env.state().phase;
    for j in 0..3 {
        let reference = gait.amplitude * (phase + j as f64 * gait.phase_shift).sin();
        assert!(
            (q[j] - reference).abs() < 0.01,
            "joint {j}: {} against {reference}",
            q[j]
        );
    }
    // A zero frequency stops the gait.
    env.step(&[0.0, gait.amplitude, 0.0]).unwrap();
    assert_eq!(env.state().phase, phase);
}

#[test]
fn reward_terms_are_progress_cross_track_and_work() {
    let scenario = Scenario::<4, 3, 6>::paper();
    let mut env = Env4::new(scenario, config(ActionMode::None)).unwrap();
    let before = *env.frame();
    let step = env.step(&[]).unwrap();
    let after = env.frame();
    assert_eq!(step.terms.progress, after.along_track - before.along_track);
    // 5 m off the path, the squared error over 50 ms is 25 · 0.05 m² s, to the motion.
    assert!((step.terms.cross_track - 25.0 * 0.05).abs() < 1e-3);
    assert!(step.terms.energy > 0.0);
    let w = env.config().reward;
    let expected = w.progress * step.terms.progress
        - w.cross_track * step.terms.cross_track
        - w.energy * step.terms.energy;
    assert_eq!(step.reward, expected);
}

#[test]
fn reset_places_the_robot_by_offset_and_heading() {
    let scenario = Scenario::<4, 3, 6>::circle();
    let mut env = Env4::new(scenario, config(ActionMode::Offset)).unwrap();
    let observation = env.reset(0.3, 0.2).unwrap();
    assert!((observation.cross_track - 0.3).abs() < 1e-12);
    assert!((observation.head_angle - 0.2).abs() < 1e-12);
    assert_eq!(observation.joint_angles, SVector::<f64, 3>::zeros());
    assert_eq!(env.time(), 0.0);
    let paper = Scenario::<4, 3, 6>::paper();
    let mut env = Env4::new(paper, config(ActionMode::Offset)).unwrap();
    env.reset(-5.0, 0.0).unwrap();
    assert_eq!(env.state().state.plant.q, paper.initial.q);
}

#[test]
fn episodes_truncate_at_the_time_limit() {
    let scenario = Scenario::<4, 3, 6>::paper();
    let mut env = Env4::new(
        scenario,
        EnvironmentConfig {
            time_limit: 0.2,
            ..EnvironmentConfig::default()
        },
    )
    .unwrap();
    env.reset(0.0, 0.0).unwrap();
    let flags: Vec<bool> = (0..4)
        .map(|_| env.step(&[0.0]).unwrap().truncated)
        .collect();
    assert_eq!(flags, [false, false, false, true]);
}

#[test]
fn leaving_the_corridor_terminates_with_the_penalty() {
    let scenario = Scenario::<4, 3, 6>::paper();
    let mut env = Env4::new(
        scenario,
        EnvironmentConfig {
            corridor: 0.52,
            ..EnvironmentConfig::default()
        },
    )
    .unwrap();
    // Heading straight away from the path, 0.5 m off it.
    env.reset(0.5, std::f64::consts::FRAC_PI_2).unwrap();
    let mut steps = 0;
    let ending = loop {
        let step = env.step(&[0.0]).unwrap();
        steps += 1;
        if let Some(termination) = step.termination {
            break (termination, step);
        }
        assert!(steps < 2000, "never left the corridor");
    };
    let (termination, step) = ending;
    let Termination::LeftCorridor { cross_track } = termination else {
        panic!("{termination:?}");
    };
    assert!(cross_track > 0.52);
    assert_eq!(step.observation.cross_track, 0.52);
    let w = env.config().reward;
    let unpenalised = w.progress * step.terms.progress
        - w.cross_track * step.terms.cross_track
        - w.energy * step.terms.energy;
    assert_eq!(step.reward, unpenalised - w.termination);
}

#[test]
fn a_diverging_run_terminates_with_the_last_finite_state() {
    // The sliding mode diverges when the true ground is much lighter than its model.
    let mut scenario = Scenario::<4, 3, 6>::paper();
    scenario.robot = scenario.robot.with_friction(Friction { ct: 0.3, cn: 3.0 });
    let mut env = Env4::new(scenario, config(ActionMode::None)).unwrap();
    let termination = (0..100)
        .find_map(|_| env.step(&[]).unwrap().termination)
        .expect("the run should diverge within 5 s");
    assert!(
        matches!(
            termination,
            Termination::Failed(SnakeError::Diverged { .. })
        ),
        "{termination:?}"
    );
    let x = env.state().state.plant;
    assert!(x.q.iter().chain(x.qd.iter()).all(|v| v.is_finite()));
    let observation = env.observation();
    assert!(observation.joint_rates.amax() <= scenario.simulation.limits.max_rate);
}

#[test]
fn bad_actions_and_configurations_are_named() {
    let scenario = Scenario::<4, 3, 6>::paper();
    let mut env = Env4::new(scenario, config(ActionMode::Gait)).unwrap();
    let before = *env.state();
    let field = |e: SnakeError| e.field_path().map(|f| f.to_string());
    assert_eq!(
        field(env.step(&[0.0]).unwrap_err()).as_deref(),
        Some("action")
    );
    assert_eq!(
        env.step(&[0.0, f64::NAN, 1.0]).unwrap_err(),
        SnakeError::NonFiniteInput { argument: "action" }
    );
    assert_eq!(*env.state(), before);

    let invalid = |config: EnvironmentConfig| field(Env4::new(scenario, config).unwrap_err());
    let base = EnvironmentConfig::default();
    assert_eq!(
        invalid(EnvironmentConfig {
            control_period: 0.0,
            ..base
        })
        .as_deref(),
        Some("environment.control_period")
    );
    assert_eq!(
        invalid(EnvironmentConfig {
            initial_offset: [1.0, -1.0],
            ..base
        })
        .as_deref(),
        Some("environment.initial_offset")
    );
    let mut reward = base.reward;
    reward.energy = -1.0;
    assert_eq!(
        invalid(EnvironmentConfig { reward, ..base }).as_deref(),
        Some("environment.reward.energy")
    );
    let mut adaptive = scenario;
    adaptive.simulation.integrator = snakepf::Integrator::DormandPrince {
        rtol: 1e-6,
        atol: 1e-9,
        max_step: 0.01,
        min_step: 1e-9,
    };
    adaptive.controller.switching = snakepf::Switching::Saturation {
        boundary_layer: 0.05,
    };
    assert_eq!(
        field(Env4::new(adaptive, base).unwrap_err()).as_deref(),
        Some("simulation.integrator")
    );
    assert!(
        Env4::new(scenario, base)
            .unwrap()
            .reset(f64::NAN, 0.0)
            .is_err()
    );
}

/// An environment truncating after four steps, stepped as `mode` says, its next start 0.3 m
/// off the path; and the same environment stepped by hand.
fn truncating(mode: AutoReset) -> (AutoResetting<4, 3, 6>, Env4) {
    let config = EnvironmentConfig {
        time_limit: 0.2,
        ..EnvironmentConfig::default()
    };
    let mut by_hand = Env4::new(Scenario::paper(), config).unwrap();
    by_hand.reset(0.0, 0.0).unwrap();
    let mut auto = AutoResetting::new(by_hand, mode);
    auto.set_next_start(0.3, 0.1);
    (auto, by_hand)
}

#[test]
fn next_step_autoreset_resets_in_the_step_after_the_end_and_ignores_its_action() {
    let (mut auto, mut by_hand) = truncating(AutoReset::NextStep);
    for _ in 0..3 {
        let step = auto.step(&[0.1]).unwrap();
        assert_eq!(step.observation, by_hand.step(&[0.1]).unwrap().observation);
        assert!(!step.reset && !step.truncated);
    }
    let last = auto.step(&[0.1]).unwrap();
    assert_eq!(last.observation, by_hand.step(&[0.1]).unwrap().observation);
    assert!(last.truncated && !last.reset && last.final_observation.is_none());
    // The next step resets from the chosen start; its action is not applied.
    let reset = auto.step(&[5.0]).unwrap();
    let first = by_hand.reset(0.3, 0.1).unwrap();
    assert!(reset.reset && !reset.truncated && reset.termination.is_none());
    assert_eq!((reset.observation, reset.reward), (first, 0.0));
    assert_eq!(auto.environment().state(), by_hand.state());
    // And the episode goes on from there.
    assert_eq!(
        auto.step(&[0.1]).unwrap().observation,
        by_hand.step(&[0.1]).unwrap().observation
    );
}

#[test]
fn same_step_autoreset_resets_in_the_ending_step_and_keeps_its_last_observation() {
    let (mut auto, mut by_hand) = truncating(AutoReset::SameStep);
    for _ in 0..3 {
        auto.step(&[0.1]).unwrap();
        by_hand.step(&[0.1]).unwrap();
    }
    let last = auto.step(&[0.1]).unwrap();
    let ended = by_hand.step(&[0.1]).unwrap();
    let first = by_hand.reset(0.3, 0.1).unwrap();
    assert!(last.truncated && last.reset);
    assert_eq!(last.final_observation, Some(ended.observation));
    assert_eq!((last.observation, last.reward), (first, ended.reward));
    assert_eq!(auto.environment().state(), by_hand.state());
    // A reset by hand clears nothing it should not: the next step is an ordinary step.
    assert_eq!(
        auto.reset(0.0, 0.0).unwrap(),
        by_hand.reset(0.0, 0.0).unwrap()
    );
    assert!(!auto.step(&[0.1]).unwrap().reset);
}

/// A world for the environment tests: a steady push on every link and added mass normal to
/// the links (a crude fluid), constant so that runs can be compared step by step.
fn pushing_world() -> GivenLoads<Const<4>> {
    let mut wrenches = LinkWrenches::<Const<4>>::zeros();
    for i in 0..4 {
        wrenches.add_at_centre(i, Vector2::new(0.05, -0.02 * i as f64));
    }
    let inertia = AddedInertia {
        translational: Matrix2::new(0.0, 0.0, 0.0, 0.3),
        rotational: 1e-4,
    };
    GivenLoads {
        wrenches,
        added_inertia: Some([inertia; 4]),
    }
}

#[test]
fn in_a_world_the_torque_mode_is_the_rollout_in_that_world_bit_for_bit() {
    let scenario = Scenario::<4, 3, 6>::paper();
    let world = pushing_world();
    let mut env = Environment::new_in(scenario, config(ActionMode::Torque), world).unwrap();
    let plant = snakepf::Snake::<4, 3, 6>::new(scenario.robot).unwrap();
    let tau = SVector::from([0.1, -0.2, 0.05]);
    let initial = env.state().state.plant;
    let mut last = initial;
    rollout_in(&plant, &world, &initial, &[tau; 100], 1e-3, |_, x| {
        last = *x;
        ControlFlow::Continue(())
    })
    .unwrap();
    env.step(tau.as_slice()).unwrap();
    env.step(tau.as_slice()).unwrap();
    assert_eq!(env.state().state.plant, last);
    // The world acts: without it the robot is elsewhere.
    let mut bare = Env4::new(scenario, config(ActionMode::Torque)).unwrap();
    bare.step(tau.as_slice()).unwrap();
    bare.step(tau.as_slice()).unwrap();
    assert!((bare.state().state.plant.q - last.q).norm() > 1e-4);
}

#[test]
fn in_a_world_the_none_mode_is_simulate_in_that_world_bit_for_bit() {
    let scenario = Scenario::<4, 3, 6>::paper();
    let world = pushing_world();
    let mut env = Environment::new_in(scenario, config(ActionMode::None), world).unwrap();
    let mut sampled = scenario;
    sampled.simulation.output_interval = 0.05;
    sampled.simulation.duration = 0.5;
    let mut expected = Vec::new();
    let mut observer = |s: &snakepf::Sample<3, 6>| expected.push(s.state.plant);
    simulate_in(&sampled.validated().unwrap(), &world, &mut observer).unwrap();
    for want in &expected[1..] {
        env.step(&[]).unwrap();
        assert_eq!(env.state().state.plant, *want);
    }
}
