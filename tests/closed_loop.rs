//! The controllers and the closed loop against the theory (§IV–§V) and the paper's results (§VI).

use nalgebra::SVector;
use snakepf::{
    Compensator, ControlMode, Controller, Friction, Integrator, PlantState, Scenario, SnakeError,
    Switching, rk4_step, run, simulate,
};

type Paper = Scenario<4, 3, 6>;

/// The paper's scenario with the controller's model equal to the plant (no uncertainty).
fn exact_model(mut scenario: Paper) -> Paper {
    scenario.controller.nominal_friction = scenario.robot.friction();
    scenario
}

#[test]
fn on_the_sliding_manifold_joint_errors_decay_exponentially() {
    // Start exactly on s = 0 (Φ̇ = −KΦ) with the exact model and a continuous switching law:
    // s stays 0 and Φ(t) = Φ(0) e^{−k t}.
    let mut scenario = exact_model(Paper::paper());
    scenario.controller.switching = Switching::Saturation {
        boundary_layer: 0.01,
    };
    scenario.controller.joint_control.k = SVector::from([1.0, 2.0, 3.0]);
    scenario.simulation.duration = 3.0;
    scenario.simulation.output_interval = 0.5;
    let gait = scenario
        .controller
        .gait
        .reference(nalgebra::Const::<3>, 0.0);
    let error0 = SVector::<f64, 3>::new(0.2, -0.15, 0.1);
    let k = scenario.controller.joint_control.k;
    for i in 0..3 {
        scenario.initial.q[i] = gait.s[i] - error0[i];
        scenario.initial.qd[i] = gait.s_dot[i] + k[i] * error0[i];
    }
    let result = run(&scenario);
    result.outcome.unwrap();
    for sample in &result.samples {
        for i in 0..3 {
            let expected = error0[i] * (-k[i] * sample.t).exp();
            let actual = sample.output.joint_error[i];
            assert!(
                (actual - expected).abs() < 1e-6,
                "t={}: Φ_{i} = {actual}, e^(-kt) law gives {expected}",
                sample.t
            );
            assert!(
                sample.output.joint_surface[i].abs() < 1e-6,
                "left the sliding manifold"
            );
        }
    }
}

#[test]
fn with_the_exact_model_the_joints_follow_the_commanded_acceleration() {
    let mut scenario = exact_model(Paper::paper());
    scenario.simulation.duration = 20.0;
    let plant = snakepf::Snake::<4, 3, 6>::new(scenario.robot).unwrap();
    let result = run(&scenario);
    result.outcome.unwrap();
    for sample in &result.samples {
        let (q, qd) = (sample.state.plant.q, sample.state.plant.qd);
        let qdd = plant
            .forward_dynamics(&q, &qd, &sample.output.torques)
            .unwrap();
        let err = (qdd.fixed_rows::<3>(0) - sample.output.joint_acceleration_command).amax();
        assert!(
            err < 1e-9 * sample.output.joint_acceleration_command.amax().max(1.0),
            "t={}: q̈_a − ϑ = {err:e}",
            sample.t
        );
    }
}

#[test]
fn paper_scenario_reproduces_the_reported_behaviour() {
    let result = run(&Paper::paper());
    result.outcome.unwrap();
    let summary = result.summary();
    // Figures 3–4: joint and head errors converge within a few seconds.
    assert!(summary.joint_settling_time.unwrap() < 5.0, "{summary}");
    assert!(summary.head_settling_time.unwrap() < 10.0, "{summary}");
    // Figure 2: the compensator states stay bounded.
    let (lo, hi) = summary.phi_o_range;
    assert!(lo > -1.0 && hi < 1.0, "{summary}");
    let max_phi_o_dot = result
        .samples
        .iter()
        .map(|s| s.state.compensator.phi_o_dot.abs())
        .fold(0.0, f64::max);
    assert!(max_phi_o_dot < 5.0, "φ̇_o reached {max_phi_o_dot}");
    // Figure 5: the cross-track error decreases (on average over 50 s windows) until the robot is
    // on the path, and stays in a small band after.
    let window = (50.0 / Paper::paper().simulation.output_interval) as usize;
    let means: Vec<f64> = result
        .samples
        .chunks(window)
        .map(|c| {
            c.iter()
                .map(|s| s.output.heading.frame.cross_track.abs())
                .sum::<f64>()
                / c.len() as f64
        })
        .collect();
    let entered = summary
        .path_settling_time
        .expect("the robot reaches the path");
    for (i, pair) in means.windows(2).enumerate() {
        if ((i + 1) * 50) as f64 <= entered {
            assert!(
                pair[1] < pair[0],
                "cross-track error grew in window {i}: {pair:?}"
            );
        }
    }
    assert!(entered < 900.0, "{summary}");
    for sample in result.samples.iter().filter(|s| s.t > entered) {
        assert!(sample.output.heading.frame.cross_track.abs() < 0.05);
    }
    // …and travels along it, forwards.
    assert!(summary.forward_speed.unwrap() > 0.01, "{summary}");
}

/// The head angle converges for true friction from 0.5× to 4× the nominal. The joints settle
/// to 0.01 rad within 10 s up to 2×, by about 27 s at 3× (`γ = 15` barely dominates the model
/// error there), and not at all at 4×, while the head still converges.
#[test]
fn head_angle_converges_for_true_friction_from_half_to_four_times_nominal() {
    for factor in [0.5, 1.0, 2.0, 3.0, 4.0] {
        let mut scenario = Paper::paper();
        let nominal = scenario.controller.nominal_friction;
        scenario.robot.ct = factor * nominal.ct;
        scenario.robot.cn = factor * nominal.cn;
        scenario.simulation.duration = 60.0;
        let result = run(&scenario);
        result.outcome.unwrap();
        let summary = result.summary();
        assert!(
            summary.head_settling_time.is_some_and(|t| t < 10.0),
            "friction ×{factor}: {summary}"
        );
        let joints = summary.joint_settling_time;
        match factor {
            f if f <= 2.0 => assert!(joints.is_some_and(|t| t < 10.0), "×{factor}: {summary}"),
            3.0 => assert!(
                joints.is_some_and(|t| (20.0..35.0).contains(&t)),
                "{summary}"
            ),
            _ => assert!(joints.is_none(), "×{factor}: {summary}"),
        }
    }
}

/// A smooth scenario (tanh switching) for comparing integrators.
fn smooth() -> Paper {
    let mut scenario = Paper::paper();
    scenario.controller.switching = Switching::Tanh {
        boundary_layer: 0.05,
    };
    scenario.simulation.duration = 20.0;
    scenario.simulation.output_interval = 0.5;
    scenario
}

#[test]
fn rk4_and_dormand_prince_agree_on_a_smooth_scenario() {
    let mut fixed = smooth();
    fixed.simulation.integrator = Integrator::Rk4 { step: 5e-4 };
    let mut adaptive = smooth();
    adaptive.simulation.integrator = Integrator::DormandPrince {
        rtol: 1e-9,
        atol: 1e-11,
        max_step: 0.05,
        min_step: 1e-9,
    };
    let (a, b) = (run(&fixed), run(&adaptive));
    let stats = b.outcome.unwrap();
    a.outcome.unwrap();
    assert_eq!(a.samples.len(), b.samples.len());
    assert!(
        stats.steps < 40_000 / 2,
        "the adaptive solver took {} steps",
        stats.steps
    );
    for (x, y) in a.samples.iter().zip(&b.samples) {
        assert_eq!(x.t, y.t);
        let dq = (x.state.plant.q - y.state.plant.q).amax();
        let dqd = (x.state.plant.qd - y.state.plant.qd).amax();
        assert!(
            dq < 1e-7 && dqd < 1e-6,
            "t={}: |Δq| = {dq:e}, |Δq̇| = {dqd:e}",
            x.t
        );
    }
}

#[test]
fn runs_are_deterministic() {
    let mut scenario = Paper::paper();
    scenario.simulation.duration = 30.0;
    let (a, b) = (run(&scenario), run(&scenario));
    assert_eq!(a.outcome, b.outcome);
    assert_eq!(a.samples, b.samples, "two runs of one scenario differ");
}

#[test]
fn sampled_controller_is_a_zero_order_hold_of_controller_step() {
    // simulate() in sampled mode equals a hand-written digital loop around Controller::step.
    let mut scenario = Paper::paper();
    let (period, h) = (0.01, 1e-3);
    scenario.simulation.duration = 5.0;
    scenario.simulation.output_interval = period;
    scenario.simulation.control = ControlMode::Sampled { period };
    let result = run(&scenario);
    result.outcome.unwrap();

    let plant = snakepf::Snake::<4, 3, 6>::new(scenario.robot).unwrap();
    let mut controller =
        Controller::<4, 3, 6>::new(scenario.robot, scenario.controller, Compensator::default())
            .unwrap();
    let mut x = PlantState {
        q: scenario.initial.q,
        qd: scenario.initial.qd,
    };
    for (k, sample) in result.samples.iter().enumerate() {
        let t = k as f64 * period;
        assert_eq!(sample.t, t);
        assert!(
            (sample.state.plant.q - x.q).amax() < 1e-12,
            "t={t}: states differ"
        );
        let output = controller.step(t, &x.q, &x.qd, period).unwrap();
        assert!(
            (output.torques - sample.output.torques).amax() < 1e-12,
            "t={t}: torques differ"
        );
        for i in 0..10 {
            x = rk4_step(t + i as f64 * h, &x, h, |_, s| {
                plant.plant_rate(s, &output.torques)
            })
            .unwrap();
        }
    }
}

#[test]
fn a_fast_digital_controller_behaves_like_the_continuous_one() {
    // With `sign`, the sampled loop chatters with an amplitude that grows with the period
    // (about 0.003 rad at 1 kHz, 0.03 rad at 100 Hz).
    let mut scenario = Paper::paper();
    scenario.simulation.duration = 30.0;
    scenario.simulation.control = ControlMode::Sampled { period: 1e-3 };
    let result = run(&scenario);
    result.outcome.unwrap();
    let summary = result.summary();
    assert!(
        summary.head_settling_time.is_some_and(|t| t < 10.0),
        "{summary}"
    );
    let late = result.samples.iter().filter(|s| s.t > 10.0);
    let joint_error = late
        .map(|s| s.output.joint_error.amax())
        .fold(0.0, f64::max);
    assert!(
        joint_error < 0.005,
        "joint errors after 10 s reach {joint_error}"
    );
}

#[test]
fn torque_limit_is_respected() {
    let mut scenario = Paper::paper();
    scenario.simulation.duration = 10.0;
    scenario.controller.joint_control.torque_limit = Some(0.1);
    let result = run(&scenario);
    result.outcome.unwrap();
    let peak = result
        .samples
        .iter()
        .map(|s| s.output.torques.amax())
        .fold(0.0, f64::max);
    assert!(peak <= 0.1 && peak > 0.09, "peak torque {peak}");
    // The run says how often the limit clipped, per sample and in the summary.
    let summary = result.summary();
    let flagged = result
        .samples
        .iter()
        .filter(|s| s.evaluations.clipped > 0)
        .count();
    assert!(flagged > 10, "{flagged} samples flagged");
    assert!(summary.clipped_evaluations >= flagged as u64);
    assert!(summary.clipped_evaluations < summary.control_evaluations);
    assert!(summary.to_string().contains("torque limit active in"));
    let mut unlimited = Paper::paper();
    unlimited.simulation.duration = 1.0;
    assert!(
        !run(&unlimited)
            .summary()
            .to_string()
            .contains("torque limit"),
        "no limit, no line"
    );
}

#[test]
fn the_peak_torque_is_taken_over_every_control_evaluation() {
    // In continuous mode the law runs at every RK4 stage: four evaluations per step, one more
    // at each output sample, and the peak over all of them bounds the peak over the samples.
    let mut scenario = Paper::paper();
    scenario.simulation.duration = 5.0;
    let result = run(&scenario);
    let stats = result.outcome.unwrap();
    let steps = 5000;
    let samples = result.samples.len() as u64;
    assert_eq!(stats.evaluations.count, 4 * steps + samples);
    let summary = result.summary();
    assert_eq!(summary.control_evaluations, stats.evaluations.count);
    let sampled_peak = result
        .samples
        .iter()
        .map(|s| s.output.torques.amax())
        .fold(0.0, f64::max);
    assert!(summary.peak_torque >= sampled_peak);
    assert_eq!(summary.peak_torque, stats.evaluations.peak_torque);
}

#[test]
fn an_observer_can_stop_a_run() {
    struct StopAt(f64, usize);
    impl snakepf::Observer<nalgebra::U3, nalgebra::U6> for StopAt {
        fn sample(&mut self, _: &snakepf::Sample<3, 6>) {
            self.1 += 1;
        }
        fn progress(&mut self, time: f64) -> std::ops::ControlFlow<()> {
            if time >= self.0 {
                std::ops::ControlFlow::Break(())
            } else {
                std::ops::ControlFlow::Continue(())
            }
        }
    }
    let mut observer = StopAt(3.0, 0);
    let outcome = snakepf::simulate_observed(&Paper::paper(), &mut observer);
    match outcome {
        // Asked every PROGRESS_STEPS = 1024 steps of 1 ms: the first time past 3 s is 3.072 s.
        Err(SnakeError::Interrupted { time }) => assert!((time - 3.072).abs() < 1e-9, "{time}"),
        other => panic!("{other:?}"),
    }
    assert_eq!(observer.1, 62, "samples at 0, 0.05, …, 3.05 s");
}

#[test]
fn extreme_finite_gains_overflow_with_an_error_not_nan() {
    let mut scenario = Paper::paper();
    scenario.controller.gait.frequency = 1e308;
    let controller =
        Controller::<4, 3, 6>::new(scenario.robot, scenario.controller, Compensator::default())
            .unwrap();
    let q = SVector::<f64, 6>::zeros();
    let error = controller
        .evaluate(1.0, &q, &q, &Compensator::default().into())
        .unwrap_err();
    assert!(matches!(error, SnakeError::Overflow { .. }), "{error}");
    // In a run the overflow is a divergence at a time.
    scenario.simulation.duration = 1.0;
    let outcome = run(&scenario).outcome;
    assert!(
        matches!(outcome, Err(SnakeError::Diverged { time, .. }) if time == 0.0),
        "{outcome:?}"
    );
}

/// Whether a divergence report is consistent: a non-finite value, or a bound of `limits` crossed
/// by the quantity it names.
fn crossed_its_bound(quantity: &str, value: f64, limits: &snakepf::Limits) -> bool {
    !value.is_finite()
        || (quantity.contains("velocity") && value > limits.max_rate)
        || (quantity.contains("distance") && value > limits.max_distance)
        || (quantity.contains("phi_o") && value.abs() > limits.max_offset)
}

#[test]
fn divergence_stops_the_run_with_time_and_quantity_and_keeps_the_samples() {
    // Absurd gains with a coarse step blow up.
    let mut scenario = Paper::paper();
    scenario.controller.joint_control.k = SVector::repeat(1e6);
    scenario.controller.joint_control.gamma = SVector::repeat(1e6);
    scenario.simulation.duration = 10.0;
    scenario.simulation.integrator = Integrator::Rk4 { step: 0.05 };
    scenario.simulation.output_interval = 0.05;
    let result = run(&scenario);
    match result.outcome {
        Err(SnakeError::Diverged {
            time,
            quantity,
            value,
        }) => {
            assert!(time > 0.0 && time < 10.0);
            assert!(
                crossed_its_bound(quantity, value, &scenario.simulation.limits),
                "{quantity} = {value}"
            );
            assert!(
                !result.samples.is_empty(),
                "samples before the divergence are kept"
            );
            assert!(result.samples.last().unwrap().t <= time);
        }
        other => panic!("expected a divergence, got {other:?}"),
    }
}

#[test]
fn singular_compensator_is_an_error_not_an_infinity() {
    let mut scenario = Paper::paper();
    scenario.controller.head_control.min_beta_sum = 10.0; // |Σβ| is about 1.5
    let mut samples = 0;
    let outcome = simulate(&scenario, |_| samples += 1);
    assert!(
        matches!(outcome, Err(SnakeError::SingularCompensator { time, .. }) if time == 0.0),
        "{outcome:?}"
    );
    assert_eq!(samples, 0);
}

#[test]
fn adaptive_step_collapse_is_reported() {
    // A nearly discontinuous law (tanh with a boundary layer of 1e-12) with an absurdly tight
    // tolerance: the adaptive solver's step collapses at the switching surface, and the run
    // says so instead of crawling.
    let mut scenario = Paper::paper();
    scenario.simulation.duration = 10.0;
    scenario.controller.switching = Switching::Tanh {
        boundary_layer: 1e-12,
    };
    scenario.simulation.integrator = Integrator::DormandPrince {
        rtol: 1e-13,
        atol: 1e-15,
        max_step: 0.01,
        min_step: 1e-7,
    };
    let outcome = run(&scenario).outcome;
    assert!(
        matches!(outcome, Err(SnakeError::Diverged { quantity, .. }) if quantity.contains("step")),
        "{outcome:?}"
    );
}

#[test]
fn sign_switching_with_the_adaptive_integrator_is_refused_in_continuous_mode() {
    let mut scenario = Paper::paper();
    scenario.simulation.duration = 1.0;
    scenario.simulation.integrator = Integrator::dormand_prince();
    let error = scenario.validate().unwrap_err();
    assert_eq!(
        error.field_path().map(|f| f.to_string()).as_deref(),
        Some("simulation.integrator")
    );
    assert!(
        error.to_string().contains("discontinuous `sign`"),
        "{error}"
    );
    // Sampled control holds the law between instants: the adaptive integrator then works.
    scenario.simulation.control = ControlMode::Sampled { period: 0.01 };
    let result = run(&scenario);
    assert!(result.outcome.is_ok(), "{:?}", result.outcome);
}

#[test]
fn step_budget_bounds_the_work() {
    let mut scenario = smooth();
    scenario.simulation.integrator = Integrator::DormandPrince {
        rtol: 1e-6,
        atol: 1e-9,
        max_step: 0.01,
        min_step: 1e-12,
    };
    scenario.simulation.limits.max_steps = 100;
    let outcome = run(&scenario).outcome;
    assert!(
        matches!(outcome, Err(SnakeError::Diverged { quantity, value, .. }) if quantity.contains("max_steps") && value == 100.0),
        "{outcome:?}"
    );
}

#[test]
fn invalid_scenarios_name_the_field() {
    type Mutation = Box<dyn Fn(&mut Paper)>;
    let cases: Vec<(Mutation, &str)> = vec![
        (Box::new(|s| s.robot.link_mass = -1.0), "robot.link_mass"),
        (
            Box::new(|s| {
                s.controller.nominal_friction = Friction {
                    ct: f64::NAN,
                    cn: 1.0,
                }
            }),
            "controller.nominal_friction.ct",
        ),
        (
            Box::new(|s| s.controller.gait.amplitude = 0.0),
            "controller.gait.amplitude",
        ),
        (
            Box::new(|s| s.controller.joint_control.k[1] = -2.0),
            "controller.joint_control.k[1]",
        ),
        (
            Box::new(|s| s.controller.joint_control.gamma[0] = f64::INFINITY),
            "controller.joint_control.gamma[0]",
        ),
        (
            Box::new(|s| s.controller.joint_control.torque_limit = Some(0.0)),
            "controller.joint_control.torque_limit",
        ),
        (
            Box::new(|s| s.controller.head_control.lambda = 0.0),
            "controller.head_control.lambda",
        ),
        (
            Box::new(|s| s.controller.head_control.min_beta_sum = 0.0),
            "controller.head_control.min_beta_sum",
        ),
        (
            Box::new(|s| {
                s.controller.switching = Switching::Tanh {
                    boundary_layer: -1.0,
                }
            }),
            "controller.switching.tanh.boundary_layer",
        ),
        (
            Box::new(|s| s.controller.guidance.look_ahead = f64::NAN),
            "controller.guidance.look_ahead",
        ),
        (
            Box::new(|s| {
                s.controller.guidance.path = snakepf::Path::Straight {
                    from: [1.0, 1.0],
                    to: [1.0, 1.0],
                }
            }),
            "controller.guidance.path.straight.to",
        ),
        (Box::new(|s| s.initial.q[2] = f64::NAN), "initial.q[2]"),
        (
            Box::new(|s| s.simulation.duration = 0.0),
            "simulation.duration",
        ),
        (
            Box::new(|s| s.simulation.output_interval = 0.0012345),
            "simulation.output_interval",
        ),
        (
            Box::new(|s| s.simulation.integrator = Integrator::Rk4 { step: -1e-3 }),
            "simulation.integrator.rk4.step",
        ),
        (
            Box::new(|s| s.simulation.control = ControlMode::Sampled { period: 0.03 }),
            "simulation.output_interval",
        ),
        (
            Box::new(|s| s.simulation.control = ControlMode::Sampled { period: 0.0125 }),
            "simulation.control.sampled.period",
        ),
        (
            Box::new(|s| s.simulation.limits.max_steps = 10),
            "simulation.duration",
        ),
    ];
    for (mutate, field) in cases {
        let mut scenario = Paper::paper();
        mutate(&mut scenario);
        match scenario.validate() {
            Err(error) => assert_eq!(
                error.field_path().map(|f| f.to_string()).as_deref(),
                Some(field),
                "{error}"
            ),
            other => panic!("expected an error naming {field}, got {other:?}"),
        }
        assert!(run(&scenario).outcome.is_err() && run(&scenario).samples.is_empty());
    }
    let mut wrong_n = Paper::paper();
    wrong_n.robot.n_links = 5;
    assert_eq!(
        wrong_n.validate(),
        Err(SnakeError::LinkCountMismatch {
            found: 5,
            expected: 4
        })
    );
}

#[test]
fn gait_reference_matches_the_formula() {
    let gait = snakepf::Gait::paper();
    for t in [0.0, 0.37, 12.5, 999.9] {
        let reference = gait.reference(nalgebra::Const::<19>, t);
        for i in 0..19 {
            let phase = gait.frequency * t + i as f64 * gait.phase_shift;
            let (alpha, omega) = (gait.amplitude, gait.frequency);
            assert!((reference.s[i] - alpha * phase.sin()).abs() < 1e-13);
            assert!((reference.s_dot[i] - alpha * omega * phase.cos()).abs() < 1e-13);
            assert!((reference.s_ddot[i] + alpha * omega * omega * phase.sin()).abs() < 1e-13);
        }
    }
}

#[test]
fn too_large_a_step_and_extreme_friction_are_reported_with_time_and_quantity() {
    let mut coarse = Paper::paper();
    coarse.simulation.duration = 50.0;
    coarse.simulation.integrator = Integrator::Rk4 { step: 0.25 };
    coarse.simulation.output_interval = 0.25;
    let mut sticky = Paper::paper();
    sticky.simulation.duration = 5.0;
    sticky.robot.cn = 1e7;
    sticky.robot.ct = 1e6;
    for (name, scenario) in [("step 0.25 s", coarse), ("c_n = 1e7", sticky)] {
        let result = run(&scenario);
        match result.outcome {
            Err(SnakeError::Diverged {
                time,
                quantity,
                value,
            }) => {
                assert!(
                    time > 0.0 && time <= scenario.simulation.duration,
                    "{name}: t = {time}"
                );
                assert!(
                    crossed_its_bound(quantity, value, &scenario.simulation.limits),
                    "{name}: {quantity} = {value}"
                );
                assert!(
                    !result.samples.is_empty() && result.samples.last().unwrap().t <= time,
                    "{name}"
                );
            }
            other => panic!("{name}: expected a divergence, got {other:?}"),
        }
    }
}

#[test]
fn every_non_finite_input_of_the_control_law_is_named() {
    for switching in [
        Switching::Sign,
        Switching::Saturation {
            boundary_layer: 0.05,
        },
    ] {
        let mut config = Paper::paper().controller;
        config.switching = switching;
        let controller =
            Controller::<4, 3, 6>::new(Paper::paper().robot, config, Compensator::default())
                .unwrap();
        let q = SVector::<f64, 6>::from_column_slice(&[0.3, -0.2, 0.1, 0.5, 1.0, -2.0]);
        let qd = SVector::<f64, 6>::from_column_slice(&[0.1, 0.2, -0.3, 0.05, 0.01, 0.02]);
        let c = Compensator {
            phi_o: 0.1,
            phi_o_dot: -0.2,
        };
        assert!(controller.evaluate(1.0, &q, &qd, &c.into()).is_ok());
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let named = |result: Result<_, SnakeError>| match result {
                Err(SnakeError::NonFiniteInput { argument }) => argument,
                other => panic!("{switching:?}, {bad}: {other:?}"),
            };
            assert_eq!(named(controller.evaluate(bad, &q, &qd, &c.into())), "t");
            for i in 0..6 {
                let (mut q_bad, mut qd_bad) = (q, qd);
                q_bad[i] = bad;
                qd_bad[i] = bad;
                assert_eq!(
                    named(controller.evaluate(1.0, &q_bad, &qd, &c.into())),
                    "q",
                    "q[{i}]"
                );
                assert_eq!(
                    named(controller.evaluate(1.0, &q, &qd_bad, &c.into())),
                    "qd",
                    "qd[{i}]"
                );
            }
            for c_bad in [
                Compensator { phi_o: bad, ..c },
                Compensator {
                    phi_o_dot: bad,
                    ..c
                },
            ] {
                assert_eq!(
                    named(controller.evaluate(1.0, &q, &qd, &c_bad.into())),
                    "compensator"
                );
            }
        }
    }
}

/// `closed_loop_rate` computes the ground-independent link terms once for the plant and the
/// controller when they are the same body: the result is the separate evaluation's, to the bit;
/// with another body (a controller built for a heavier robot) it evaluates them apart.
#[test]
fn the_fused_closed_loop_rate_is_the_separate_one() {
    use snakepf::{ControllerState, LoopState, PlantState, closed_loop_rate};
    let scenario = Paper::circuit();
    let plant = snakepf::Snake::<4, 3, 6>::new(scenario.robot).unwrap();
    let q = SVector::<f64, 6>::from_column_slice(&[0.3, -0.2, 0.1, 0.5, 1.0, -2.0]);
    let qd = SVector::<f64, 6>::from_column_slice(&[0.1, 0.2, -0.3, 0.05, 0.01, 0.02]);
    let x = LoopState {
        plant: PlantState { q, qd },
        compensator: Compensator {
            phi_o: 0.1,
            phi_o_dot: -0.2,
        },
        los_integral: None,
        friction: None,
    };
    let progress = scenario
        .controller
        .guidance
        .path
        .locate(&nalgebra::Vector2::new(1.0, -2.0));
    for robot in [
        scenario.robot,
        snakepf::RobotParams {
            link_mass: 0.7,
            ..scenario.robot
        },
    ] {
        let controller =
            Controller::<4, 3, 6>::new(robot, scenario.controller, Compensator::default()).unwrap();
        let fused = closed_loop_rate(&plant, &controller, 1.5, &x, progress).unwrap();
        let state = ControllerState {
            compensator: x.compensator,
            los_integral: 0.0,
            progress: Some(progress),
            friction: None,
        };
        let output = controller.evaluate(1.5, &q, &qd, &state).unwrap();
        let qdd = plant.forward_dynamics(&q, &qd, &output.torques).unwrap();
        assert_eq!(fused.plant.q, qd);
        assert_eq!(fused.plant.qd, qdd, "{robot:?}");
        assert_eq!(fused.compensator.phi_o_dot, output.phi_o_ddot);
    }
}

/// `closed_loop_rk4_step` is `rk4_step` of `closed_loop_rate` to the bit (it computes each
/// stage time's gait reference once), with the evaluations of its four stages counted, on the
/// paper's straight path and on a route, with integral LOS and a torque limit that clips.
#[test]
fn the_closed_loop_rk4_step_is_rk4_of_the_closed_loop_rate() {
    use snakepf::{LoopState, PlantState, closed_loop_rate, closed_loop_rk4_step, rk4_step};
    let q = SVector::<f64, 6>::from_column_slice(&[0.3, -0.2, 0.1, 0.5, 1.0, -2.0]);
    let qd = SVector::<f64, 6>::from_column_slice(&[0.1, 0.2, -0.3, 0.05, 0.01, 0.02]);
    let mut with_integral = Paper::circuit();
    with_integral.controller.guidance.integral_gain = 0.5;
    with_integral.controller.joint_control.torque_limit = Some(0.05);
    for scenario in [Paper::paper(), with_integral] {
        let plant = snakepf::Snake::<4, 3, 6>::new(scenario.robot).unwrap();
        let controller =
            Controller::<4, 3, 6>::new(scenario.robot, scenario.controller, Compensator::default())
                .unwrap();
        let x = LoopState {
            plant: PlantState { q, qd },
            compensator: Compensator {
                phi_o: 0.1,
                phi_o_dot: -0.2,
            },
            los_integral: scenario.controller.guidance.has_integral().then_some(0.3),
            friction: None,
        };
        let progress = scenario
            .controller
            .guidance
            .path
            .locate(&nalgebra::Vector2::new(1.0, -2.0));
        let (t, h) = (1.3, 1e-3);
        let (fused, evaluations) =
            closed_loop_rk4_step(&plant, &controller, t, &x, h, progress).unwrap();
        let separate = rk4_step(t, &x, h, |ts, s| {
            closed_loop_rate(&plant, &controller, ts, s, progress)
        })
        .unwrap();
        assert_eq!(fused, separate);
        assert_eq!(evaluations.count, 4);
        let limited = scenario.controller.joint_control.torque_limit.is_some();
        assert_eq!(evaluations.clipped, if limited { 4 } else { 0 });
        let output = controller
            .evaluate(t, &q, &qd, &x.controller_state(progress))
            .unwrap();
        assert!(evaluations.peak_torque >= output.torques.amax());
    }
}

/// Each bound of `simulation.limits` stops the run when the state crosses it, naming the
/// quantity and its value: the distance of the CM (the robot starts on the path 4.95 m from the
/// origin and moves away along it, so a 4.9 m limit stops the first step, and 5 m a later one),
/// the largest velocity, the offset.
#[test]
fn every_limit_stops_the_run_at_its_bound() {
    let mut scenario = Paper::paper();
    scenario.simulation.duration = 30.0;
    scenario.initial.q[4] = 4.95;
    scenario.initial.q[5] = 0.0;
    let stopped = |scenario: &Paper| match run(scenario).outcome {
        Err(SnakeError::Diverged {
            time,
            quantity,
            value,
        }) => (time, quantity, value),
        other => panic!("the run should stop at a limit: {other:?}"),
    };
    for (limit, first_step) in [(4.9, true), (5.0, false)] {
        let mut near = scenario;
        near.simulation.limits.max_distance = limit;
        let (time, quantity, value) = stopped(&near);
        assert!(quantity.contains("distance"), "{quantity}");
        assert!(value > limit, "{value}");
        if first_step {
            assert!(
                time == 1e-3 && (value - 4.95).abs() < 1e-3,
                "{time} {value}"
            );
        } else {
            assert!(time > 1e-3 && value < limit + 0.01, "{time} {value}");
        }
    }
    let mut slow = scenario;
    slow.simulation.limits.max_rate = 0.05;
    let (_, quantity, value) = stopped(&slow);
    assert!(
        quantity.contains("velocity") && value > 0.05,
        "{quantity} {value}"
    );
    let mut narrow = scenario;
    narrow.simulation.limits.max_offset = 0.01;
    let (_, quantity, value) = stopped(&narrow);
    assert!(
        quantity.contains("phi_o") && value.abs() > 0.01,
        "{quantity} {value}"
    );
}
