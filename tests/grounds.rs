//! Grounds (docs/model.md §7): every friction law against the independent formulation, its
//! dissipation, the viscous ground against `ct`/`cn` bit for bit, ground changes at their exact
//! time, and invalid grounds named by field.

mod common;

use common::reference::Reference;
use common::{Rng, rel_err};
use nalgebra::{DVector, SVector};
use snakepf::{
    Coulomb, Directional, Friction, Ground, GroundChange, GroundChanges, GroundLaw, LoopState,
    PlantState, RobotParams, Scenario, Snake, SnakeError, closed_loop_rate, rk4_step, simulate,
};

/// One ground of each law, with speeds around the smoothing band of the Coulomb laws.
fn grounds() -> [Ground; 4] {
    [
        Ground::viscous(Friction { ct: 2.0, cn: 20.0 }),
        Ground {
            law: GroundLaw::Coulomb(Coulomb {
                mu_t: 0.1,
                mu_n: 0.5,
                smoothing: 0.01,
            }),
            gravity: 9.81,
        },
        Ground {
            law: GroundLaw::Directional(Directional {
                mu_forward: 0.05,
                mu_backward: 0.3,
                mu_normal: 0.5,
                smoothing: 0.02,
            }),
            gravity: 3.7,
        },
        Ground {
            law: GroundLaw::Coulomb(Coulomb {
                mu_t: 0.0,
                mu_n: 1.0,
                smoothing: 1e-4,
            }),
            gravity: 9.81,
        },
    ]
}

fn to_d<const D: usize>(v: &SVector<f64, D>) -> DVector<f64> {
    DVector::from_column_slice(v.as_slice())
}

/// The library's friction force and forward dynamics against the reference (per-link forces
/// through the link Jacobians, `q̈` by LU of the metric), to 1e-12, and the dissipation.
fn against_reference<const N: usize, const J: usize, const D: usize>(seed: u64) {
    let mut rng = Rng::new(seed);
    for ground in grounds() {
        let params = RobotParams::paper().with_ground(ground);
        let params = RobotParams {
            n_links: N,
            ..params
        };
        let robot = Snake::<N, J, D>::new(params).unwrap();
        let reference = Reference::new(params);
        for trial in 0..50 {
            let q = rng.vector::<D>(-1.5, 1.5);
            // Slow states (inside the smoothing band) and fast ones.
            let speed = if trial % 2 == 0 { 0.02 } else { 1.0 };
            let qd = rng.vector::<D>(-speed, speed);
            let torques = rng.vector::<J>(-0.5, 0.5);
            let force = robot.dissipative_force(&q, &qd);
            let expected = reference.dissipative_force(&to_d(&q), &to_d(&qd));
            let err = rel_err(force.iter(), expected.iter());
            assert!(err < 1e-12, "{ground:?}: F_diss off by {err:e}");
            let qdd = robot.forward_dynamics(&q, &qd, &torques).unwrap();
            let expected = reference.forward_dynamics(&to_d(&q), &to_d(&qd), &to_d(&torques));
            let err = rel_err(qdd.iter(), expected.iter());
            assert!(err < 1e-10, "{ground:?}: qdd off by {err:e}");
            // Power of the friction: −F_dissᵀq̇ <= 0, and each link's f·v <= 0.
            assert!(force.dot(&qd) >= 0.0, "{ground:?}: friction does work");
            let forces = robot.link_friction_forces(&q, &qd);
            let velocities = robot.link_velocities(&q, &qd);
            for i in 0..N {
                let power = forces.row(i).dot(&velocities.row(i));
                assert!(power <= 0.0, "{ground:?}: link {i} gains {power} W");
            }
        }
    }
}

#[test]
fn every_law_matches_the_reference_and_dissipates() {
    against_reference::<4, 3, 6>(1);
    against_reference::<10, 9, 12>(2);
}

#[test]
fn the_directional_law_switches_its_coefficient_with_the_sliding_direction() {
    let ground = grounds()[2];
    let robot = Snake::<4, 3, 6>::new(RobotParams::paper().with_ground(ground)).unwrap();
    let q = SVector::<f64, 6>::zeros(); // straight along +x: v_t = ṗ_x
    let weight = 0.5 * 3.7;
    for (vx, mu) in [(0.5, 0.05), (-0.5, 0.3)] {
        let qd = SVector::<f64, 6>::new(0.0, 0.0, 0.0, 0.0, vx, 0.0);
        let fx = robot.link_friction_forces(&q, &qd).column(0).into_owned();
        let expected = -weight * mu * (vx / 0.02_f64).tanh();
        assert!(
            fx.iter().all(|f| (f - expected).abs() < 1e-15),
            "{fx} vs {expected}"
        );
    }
}

/// A 30 s paper run with the ground given either way.
fn paper_run_with(robot: RobotParams) -> Vec<snakepf::Sample<3, 6>> {
    let mut scenario = Scenario::<4, 3, 6>::on_robot(robot);
    scenario.simulation.duration = 30.0;
    let mut samples = Vec::new();
    simulate(&scenario, |s: &snakepf::Sample<3, 6>| samples.push(*s)).unwrap();
    samples
}

#[test]
fn a_viscous_ground_is_ct_cn_to_the_last_bit() {
    let paper = RobotParams::paper();
    let as_ground = paper.with_ground(Ground::viscous(paper.friction()));
    let (a, b) = (paper_run_with(paper), paper_run_with(as_ground));
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.state, y.state, "at t = {}", x.t);
        assert_eq!(x.output.torques, y.output.torques, "at t = {}", x.t);
    }
    // And in a document: `ground = {viscous = …}` parses to the same run.
    let doc = r#"{"robot": {"n_links": 4, "link_mass": 0.5, "half_length": 0.1,
        "link_inertia": 0.0016, "ground": {"viscous": {"ct": 2.0, "cn": 20.0}}}}"#;
    let parsed: Scenario<4, 3, 6> = snakepf::io::scenario_from_json(doc).unwrap();
    assert_eq!(parsed.robot, as_ground);
}

/// The run with a change at `t_c` (between output samples, off the RK4 grid) against the same
/// algorithm written out: RK4 on the first ground up to `t_c`, on the second after, each span
/// cut into steps of about 1 ms. Bit for bit.
#[test]
fn a_ground_change_switches_exactly_at_its_time() {
    let change_at = 0.0374;
    let second = grounds()[1];
    let mut scenario = Scenario::<4, 3, 6>::paper();
    scenario.simulation.duration = 0.1;
    scenario.robot.ground_changes = GroundChanges::new(&[GroundChange {
        at: change_at,
        ground: second,
    }])
    .unwrap();
    let mut samples = Vec::new();
    simulate(&scenario, |s: &snakepf::Sample<3, 6>| samples.push(*s)).unwrap();

    let first_plant = Snake::<4, 3, 6>::new(RobotParams::paper()).unwrap();
    let second_plant = first_plant.with_ground(second).unwrap();
    let controller = snakepf::Controller::<4, 3, 6>::new(
        scenario.robot,
        scenario.controller,
        scenario.initial.compensator,
    )
    .unwrap();
    let path = scenario.controller.guidance.path;
    let mut x = LoopState {
        plant: PlantState {
            q: scenario.initial.q,
            qd: scenario.initial.qd,
        },
        compensator: scenario.initial.compensator,
        los_integral: None,
        friction: None,
    };
    let position = |x: &LoopState<nalgebra::U6>| nalgebra::Vector2::new(x.plant.q[4], x.plant.q[5]);
    let mut progress = path.locate(&position(&x));
    let mut t = 0.0;
    for (plant, end) in [(&first_plant, change_at), (&second_plant, 0.05)] {
        let steps = ((end - t) / 1e-3_f64).round();
        let h = (end - t) / steps;
        for i in 0..steps as usize {
            let ts = t + i as f64 * h;
            let at = progress;
            x = rk4_step(ts, &x, h, |s, y| {
                closed_loop_rate(plant, &controller, s, y, at)
            })
            .unwrap();
            progress = path.track(&progress, &position(&x));
        }
        t = end;
    }
    let sample = samples.iter().find(|s| (s.t - 0.05).abs() < 1e-12).unwrap();
    assert_eq!(sample.state, x);
    // The first ground alone gives another state at 0.05 s: the change mattered.
    assert_ne!(paper_run_with(RobotParams::paper())[1].state, x);
}

fn validation_error(robot: &str) -> SnakeError {
    let doc = format!(
        r#"{{"robot": {{"n_links": 4, "link_mass": 0.5, "half_length": 0.1, "link_inertia": 0.0016, {robot}}}}}"#
    );
    match snakepf::io::scenario_from_json::<nalgebra::U4, nalgebra::U3, nalgebra::U6>(&doc) {
        Err(snakepf::io::ScenarioError::Invalid(error)) => error,
        other => panic!("{robot}: expected a validation error, got {other:?}"),
    }
}

#[test]
fn invalid_grounds_name_the_field() {
    let cases = [
        (
            r#""ground": {"coulomb": {"mu_t": -0.1, "mu_n": 0.5}}"#,
            "robot.ground.coulomb.mu_t",
        ),
        (
            r#""ground": {"coulomb": {"mu_t": 0.1, "mu_n": 0.5, "smoothing": 0}}"#,
            "robot.ground.coulomb.smoothing",
        ),
        (
            r#""ground": {"directional": {"mu_forward": 0.1, "mu_backward": 0.2, "mu_normal": 0.5, "smoothing": -1}}"#,
            "robot.ground.directional.smoothing",
        ),
        (
            r#""ground": {"viscous": {"ct": 1, "cn": -2}}"#,
            "robot.ground.viscous.cn",
        ),
        (
            r#""ground": {"viscous": {"ct": 1, "cn": 2}, "gravity": 0}"#,
            "robot.ground.gravity",
        ),
        (
            r#""ct": 2, "cn": 20, "ground": {"viscous": {"ct": 1, "cn": 2}}"#,
            "robot.ground",
        ),
        (r#""cn": 20"#, "robot.ct"),
        (
            r#""ct": 2, "cn": 20, "ground_changes": [{"at": 5, "ground": {"viscous": {"ct": 1, "cn": 2}}}, {"at": 3, "ground": {"viscous": {"ct": 1, "cn": 2}}}]"#,
            "robot.ground_changes[1].at",
        ),
        (
            r#""ct": 2, "cn": 20, "ground_changes": [{"at": 0, "ground": {"viscous": {"ct": 1, "cn": 2}}}]"#,
            "robot.ground_changes[0].at",
        ),
        (
            r#""ct": 2, "cn": 20, "ground_changes": [{"at": 1, "ground": {"coulomb": {"mu_t": 0.1, "mu_n": -1}}}]"#,
            "robot.ground_changes[0].ground.coulomb.mu_n",
        ),
    ];
    for (robot, field) in cases {
        let error = validation_error(robot);
        assert_eq!(
            error.field_path().unwrap().to_string(),
            field,
            "{robot}: {error}"
        );
        assert!(error.to_string().contains(field), "{error}");
    }
    // A ground with two laws, or none, does not parse, and says what a ground is.
    for ground in [
        r#"{"viscous": {"ct": 1, "cn": 2}, "coulomb": {"mu_t": 0.1, "mu_n": 0.5}}"#,
        r#"{"gravity": 9.81}"#,
    ] {
        let doc = format!(
            r#"{{"robot": {{"n_links": 4, "link_mass": 0.5, "half_length": 0.1, "link_inertia": 0.0016, "ground": {ground}}}}}"#
        );
        let error =
            snakepf::io::scenario_from_json::<nalgebra::U4, nalgebra::U3, nalgebra::U6>(&doc)
                .unwrap_err();
        let message = error.to_string();
        assert!(message.contains("exactly one law"), "{message}");
        assert!(message.contains("robot.ground"), "{message}");
    }
}

#[test]
fn a_coulomb_ground_round_trips_through_a_document() {
    let mut scenario = Scenario::<4, 3, 6>::paper();
    scenario.robot = scenario.robot.with_ground(grounds()[2]);
    scenario.robot.ground_changes = GroundChanges::new(&[GroundChange {
        at: 100.0,
        ground: grounds()[1],
    }])
    .unwrap();
    let text = snakepf::io::scenario_to_json(&scenario).unwrap();
    let robot = &serde_json::from_str::<serde_json::Value>(&text).unwrap()["robot"];
    assert!(
        robot.get("ct").is_none() && robot.get("cn").is_none(),
        "{robot}"
    );
    let back: Scenario<4, 3, 6> = snakepf::io::scenario_from_json(&text).unwrap();
    assert_eq!(back, scenario);
}
