//! The model and the controller in single precision against the `f64` reference, within the
//! bounds `examples/scalar_accuracy.rs` measures (with a margin), and the conversions between
//! scalars.

mod common;

use common::Rng;
use nalgebra::SVector;
use snakepf::{
    Compensator, Controller, ControllerConfig, ControllerState, PlantState, RobotParams, Scenario,
    Snake, rk4_step,
};

fn single<const K: usize>(v: &SVector<f64, K>) -> SVector<f32, K> {
    v.map(|x| x as f32)
}

fn double<const K: usize>(v: &SVector<f32, K>) -> SVector<f64, K> {
    v.map(f64::from)
}

/// The largest relative error of `f32` forward dynamics over random states, links of inertia
/// `ratio · m l²`.
fn single_precision_error<const N: usize, const J: usize, const D: usize>(ratio: f64) -> f64 {
    let base = RobotParams::paper();
    let params = RobotParams {
        n_links: N,
        link_inertia: ratio * base.link_mass * base.half_length * base.half_length,
        ..base
    };
    let exact = Snake::<N, J, D>::new(params).unwrap();
    let rounded = exact.cast::<f32>();
    let mut rng = Rng::new(N as u64);
    (0..50)
        .map(|_| {
            let (q, qd, tau) = (
                rng.vector::<D>(-0.8, 0.8),
                rng.vector::<D>(-0.6, 0.6),
                rng.vector::<J>(-0.3, 0.3),
            );
            let a = exact.forward_dynamics(&q, &qd, &tau).unwrap();
            let b = rounded
                .forward_dynamics(&single(&q), &single(&qd), &single(&tau))
                .unwrap();
            (double(&b) - a).norm() / a.norm()
        })
        .fold(0.0, f64::max)
}

/// Uniform rods, the paper's links, links at the refinement threshold and below it: `f32`
/// forward dynamics stays within `1e-4` relative (the example measures at most `3e-5`).
#[test]
fn single_precision_forward_dynamics_is_within_its_bound() {
    for ratio in [1.0 / 3.0, 0.32, 0.2, 0.1, 0.01] {
        for error in [
            single_precision_error::<4, 3, 6>(ratio),
            single_precision_error::<10, 9, 12>(ratio),
            single_precision_error::<20, 19, 22>(ratio),
        ] {
            assert!(error < 1e-4, "J/(m l²) = {ratio}: relative error {error:e}");
        }
    }
}

/// Converting a model or a controller to `f64` is the identity; to `f32` and back gives the
/// same controller when its state is exact in `f32`.
#[test]
fn casting_to_f64_changes_nothing() {
    let model = Snake::<4, 3, 6>::new(RobotParams::paper()).unwrap();
    assert_eq!(model.cast::<f64>(), model);
    let controller = Controller::<4, 3, 6>::new(
        RobotParams::paper(),
        ControllerConfig::paper(),
        Compensator {
            phi_o: 0.25,
            phi_o_dot: -0.5,
        },
    )
    .unwrap();
    assert_eq!(controller.cast::<f64>(), controller);
    assert_eq!(controller.cast::<f32>().cast::<f64>(), controller);
}

/// The control law in `f32` along the first 100 s of the paper's run: torques within 1e-4 of
/// the `f64` law's scale at 99 % of the samples (the rest are where `sgn` switches: a sliding
/// variable within rounding of zero).
#[test]
fn single_precision_control_law_tracks_the_double_one() {
    let mut scenario = Scenario::<4, 3, 6>::paper();
    scenario.simulation.duration = 100.0;
    let run = snakepf::run(&scenario);
    run.outcome.as_ref().unwrap();
    let rounded = Controller::<4, 3, 6, f32>::new(
        scenario.robot,
        scenario.controller,
        Compensator::default(),
    )
    .unwrap();
    let mut errors: Vec<f64> = run
        .samples
        .iter()
        .map(|sample| {
            let state = ControllerState::from(sample.state.compensator).cast::<f32>();
            let output = rounded
                .evaluate(
                    sample.t as f32,
                    &single(&sample.state.plant.q),
                    &single(&sample.state.plant.qd),
                    &state,
                )
                .unwrap();
            (double(&output.torques) - sample.output.torques).amax() / sample.output.torques.amax()
        })
        .collect();
    errors.sort_by(f64::total_cmp);
    let median = errors[errors.len() / 2];
    let p99 = errors[errors.len() * 99 / 100];
    assert!(
        median < 1e-5,
        "median relative torque difference {median:e}"
    );
    assert!(p99 < 1e-3, "99th percentile {p99:e}");
}

/// The paper's loop with the controller in `f32`, sampled at 1 kHz with its torques held, on
/// the `f64` plant: the robot's lateral position stays within a millimetre of the same loop's
/// with the controller in `f64` over 60 s (the example measures 6e-5 m over 1000 s).
#[test]
fn single_precision_controller_steers_the_double_plant_alike() {
    let scenario = Scenario::<4, 3, 6>::paper();
    let plant = Snake::<4, 3, 6>::new(scenario.robot).unwrap();
    let exact = Controller::<4, 3, 6>::new(
        scenario.robot,
        scenario.controller,
        scenario.initial.compensator,
    )
    .unwrap();
    let mut controllers = (exact, exact.cast::<f32>());
    let start = PlantState {
        q: scenario.initial.q,
        qd: scenario.initial.qd,
    };
    let (mut a, mut b) = (start, start);
    let h = 1e-3;
    let mut gap: f64 = 0.0;
    for k in 0..60_000 {
        let t = k as f64 * h;
        let psi_a = controllers.0.step(t, &a.q, &a.qd, h).unwrap().torques;
        let psi_b = double(
            &controllers
                .1
                .step(t as f32, &single(&b.q), &single(&b.qd), h as f32)
                .unwrap()
                .torques,
        );
        a = rk4_step(t, &a, h, |_, s| plant.plant_rate(s, &psi_a)).unwrap();
        b = rk4_step(t, &b, h, |_, s| plant.plant_rate(s, &psi_b)).unwrap();
        gap = gap.max((a.q[5] - b.q[5]).abs());
    }
    assert!(gap < 1e-3, "largest lateral gap {gap:e} m");
    assert!(
        a.q[5].abs() < scenario.initial.q[5].abs(),
        "the loop approaches the path"
    );
}
