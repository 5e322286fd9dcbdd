//! Criterion benchmarks: the cost of every control step, for N = 4, 10, 20, and forward dynamics
//! and the control step of the fixed-size and the run-time-sized model up to N = 100 (group
//! `any_length`).
//!
//! `cargo bench -p snake-benches` (full), `cargo bench -p snake-benches -- --quick --noplot`
//! (seconds). Inputs are seeded, so runs are comparable.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use nalgebra::{DVector, SVector};
use snakepf::fluid::{EllipticLinks, Fluid};
use snakepf::{
    ActionMode, Compensator, ContactParams, Contacts, Controller, ControllerConfig,
    ControllerState, DynController, DynSnake, Environment, EnvironmentConfig, LoopState, Obstacle,
    Path, PlantState, RobotParams, Scenario, Snake, closed_loop_rk4_step, closed_loop_rk4_step_in,
    simulate,
};
use std::hint::black_box;

mod grounds;

/// A reproducible state: joint angles within the gait's range, moderate rates.
fn state<const D: usize>(seed: u64) -> (SVector<f64, D>, SVector<f64, D>) {
    let mut x = seed;
    let mut next = move || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let q = SVector::<f64, D>::from_fn(|_, _| 0.5 * next());
    let qd = SVector::<f64, D>::from_fn(|_, _| next());
    (q, qd)
}

/// The paper's robot with `N` links, a state of [`state`] and 0.1 N m on every joint.
fn model_point<const N: usize, const J: usize, const D: usize>() -> (
    Snake<N, J, D>,
    SVector<f64, D>,
    SVector<f64, D>,
    SVector<f64, J>,
) {
    let robot = Snake::<N, J, D>::new(RobotParams {
        n_links: N,
        ..RobotParams::paper()
    })
    .unwrap();
    let (q, qd) = state::<D>(N as u64);
    (robot, q, qd, SVector::repeat(0.1))
}

fn model_terms<const N: usize, const J: usize, const D: usize>(c: &mut Criterion) {
    let (robot, q, qd, torques) = model_point::<N, J, D>();
    let mut group = c.benchmark_group("model");
    group.bench_with_input(BenchmarkId::new("mass_matrix", N), &N, |b, _| {
        b.iter(|| robot.mass_matrix(black_box(&q)))
    });
    group.bench_with_input(BenchmarkId::new("coriolis", N), &N, |b, _| {
        b.iter(|| robot.coriolis(black_box(&q), black_box(&qd)))
    });
    group.bench_with_input(BenchmarkId::new("dissipative_force", N), &N, |b, _| {
        b.iter(|| robot.dissipative_force(black_box(&q), black_box(&qd)))
    });
    group.bench_with_input(BenchmarkId::new("mass_matrix_and_bias", N), &N, |b, _| {
        b.iter(|| {
            (
                robot.mass_matrix(black_box(&q)),
                robot.bias_force(black_box(&q), black_box(&qd)),
            )
        })
    });
    group.bench_with_input(BenchmarkId::new("forward_dynamics", N), &N, |b, _| {
        b.iter(|| robot.forward_dynamics(black_box(&q), black_box(&qd), black_box(&torques)))
    });
    group.finish();
    // The same call on the other grounds (the paper's viscous one is `model/forward_dynamics`),
    // and swimming in Kelasidi's water with a 0.05 m/s cross current (docs/model.md §11).
    let mut group = c.benchmark_group("forward_dynamics_by_ground");
    let mut water = Fluid::of_elliptic_links(&EllipticLinks::in_water(0.07, (0.03, 0.05))).unwrap();
    water.current = [0.0, 0.05];
    let swimming = Snake::<N, J, D>::new(robot.params().in_fluid(water)).unwrap();
    let media = grounds::other_grounds()
        .into_iter()
        .map(|(name, ground)| (name, robot.with_ground(ground).unwrap()))
        .chain([("water", swimming)]);
    for (name, model) in media {
        group.bench_with_input(BenchmarkId::new(name, N), &N, |b, _| {
            b.iter(|| model.forward_dynamics(black_box(&q), black_box(&qd), black_box(&torques)))
        });
    }
    group.finish();
}

/// The controller's state the control-step benchmarks evaluate at: a compensator in motion
/// and the projection on the x-axis path of the centre of mass `position`.
fn controller_state(position: nalgebra::Vector2<f64>) -> ControllerState {
    ControllerState {
        compensator: Compensator {
            phi_o: 0.1,
            phi_o_dot: -0.05,
        },
        los_integral: 0.0,
        progress: Some(Path::x_axis().locate(&position)),
        friction: None,
    }
}

fn control<const N: usize, const J: usize, const D: usize>(c: &mut Criterion) {
    let params = RobotParams {
        n_links: N,
        ..RobotParams::paper()
    };
    let plant = Snake::<N, J, D>::new(params).unwrap();
    let controller =
        Controller::<N, J, D>::new(params, ControllerConfig::paper(), Compensator::default())
            .unwrap();
    let (q, qd) = state::<D>(7 * N as u64);
    let state = controller_state(nalgebra::Vector2::new(q[N], q[N + 1]));
    let (compensator, progress) = (state.compensator, state.progress.unwrap());
    let mut group = c.benchmark_group("control");
    group.bench_with_input(BenchmarkId::new("control_step", N), &N, |b, _| {
        b.iter(|| {
            controller.evaluate(
                black_box(1.5),
                black_box(&q),
                black_box(&qd),
                black_box(&state),
            )
        })
    });
    let x = LoopState {
        plant: PlantState { q, qd },
        compensator,
        los_integral: None,
        friction: None,
    };
    let h = 1e-3;
    group.bench_with_input(BenchmarkId::new("closed_loop_rk4_step", N), &N, |b, _| {
        b.iter(|| closed_loop_rk4_step(&plant, &controller, 1.5, black_box(&x), h, progress))
    });
    group.finish();
    if N == 4 {
        closed_loop_among_obstacles(c, &plant, &controller, &x, progress);
    }
}

/// One closed-loop RK4 step (N = 4) among 0, 10 and 1,000 pegs none of which the robot
/// touches (the cost of culling), and with 10 pegs two of which press into it (the cost of
/// contact): docs/model.md §12.
fn closed_loop_among_obstacles<const N: usize, const J: usize, const D: usize>(
    c: &mut Criterion,
    plant: &Snake<N, J, D>,
    controller: &Controller<N, J, D>,
    x: &LoopState<nalgebra::Const<D>>,
    progress: snakepf::PathProgress,
) {
    let mut group = c.benchmark_group("contact");
    let centre = plant.link_positions(&x.plant.q);
    let (cx, cy) = (centre[(0, 0)], centre[(0, 1)]);
    // A grid of pegs 0.5 m apart, starting 3 m to the right of the robot.
    let far = |count: usize| -> Vec<Obstacle> {
        (0..count)
            .map(|k| Obstacle::Circle {
                center: [
                    cx + 3.0 + 0.5 * (k % 40) as f64,
                    cy + 0.5 * (k / 40) as f64 - 5.0,
                ],
                radius: 0.05,
            })
            .collect()
    };
    let mut touching = far(8);
    for (link, side) in [(0, 1.0), (N - 1, -1.0)] {
        let p = centre.row(link);
        touching.push(Obstacle::Circle {
            center: [p[0], p[1] + side * 0.078],
            radius: 0.05,
        });
    }
    let h = 1e-3;
    for (name, mut obstacles) in [
        ("none", Vec::new()),
        ("10_far", far(10)),
        ("1000_far", far(1000)),
        ("10_two_touching", touching),
    ] {
        let contacts = Contacts::new(&mut obstacles, ContactParams::default()).unwrap();
        let touches = plant.with_link_kinematics(&x.plant.q, &x.plant.qd, |links| {
            contacts.report(links).contacts
        });
        assert_eq!(touches > 0, name.contains("touching"), "{name}");
        group.bench_function(BenchmarkId::new("closed_loop_rk4_step", name), |b| {
            b.iter(|| {
                closed_loop_rk4_step_in(
                    plant,
                    &contacts,
                    controller,
                    1.5,
                    black_box(x),
                    h,
                    progress,
                )
            })
        });
    }
    group.finish();
}

/// One control step on each kind of path (N = 4): the paper's line, the `circle` preset's
/// circle, the `circuit` preset's rounded rectangle.
fn control_by_path(c: &mut Criterion) {
    let params = RobotParams::paper();
    let (q, qd) = state::<6>(28);
    let position = nalgebra::Vector2::new(q[4], q[5]);
    let paths = [
        ("straight", Path::x_axis()),
        (
            "circle",
            Scenario::<4, 3, 6>::circle().controller.guidance.path,
        ),
        (
            "circuit",
            Scenario::<4, 3, 6>::circuit().controller.guidance.path,
        ),
    ];
    let mut group = c.benchmark_group("control_by_path");
    for (name, path) in paths {
        let mut config = ControllerConfig::paper();
        config.guidance.path = path;
        let controller =
            Controller::<4, 3, 6>::new(params, config, Compensator::default()).unwrap();
        let state = ControllerState {
            progress: Some(path.locate(&position)),
            ..ControllerState::default()
        };
        group.bench_function(name, |b| {
            b.iter(|| controller.evaluate(black_box(1.5), black_box(&q), black_box(&qd), &state))
        });
    }
    group.finish();
}

fn paper_run(c: &mut Criterion) {
    let mut scenario = Scenario::<4, 3, 6>::paper();
    scenario.simulation.duration = 300.0;
    scenario.simulation.output_interval = 0.05;
    let mut group = c.benchmark_group("scenario");
    group.sample_size(10);
    group.bench_function("paper_300s_1kHz", |b| {
        b.iter(|| {
            let mut last = 0.0;
            simulate(black_box(&scenario), |s| {
                last = s.output.heading.frame.cross_track
            })
            .unwrap();
            last
        })
    });
    group.finish();
}

/// One learning-environment step (a 50 ms control period of the paper's robot in 1 ms RK4
/// steps) in the `offset` mode (the joint law only) and the `none` mode (the paper's whole
/// controller, as `simulate`): the Rust cost under `snakepf_rs.gym`'s `step`.
fn environment_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("environment");
    for (name, action, values) in [
        ("step_offset_50ms", ActionMode::Offset, &[0.1][..]),
        ("step_none_50ms", ActionMode::None, &[][..]),
    ] {
        let config = EnvironmentConfig {
            action,
            time_limit: 1e9,
            corridor: 1e3,
            ..EnvironmentConfig::default()
        };
        let mut env = Environment::<4, 3, 6>::new(Scenario::paper(), config).unwrap();
        group.bench_function(name, |b| {
            b.iter(|| env.step(black_box(values)).unwrap().reward)
        });
    }
    group.finish();
}

/// The exact Jacobians of forward dynamics (dual numbers) against the same three matrices by
/// central differences (two evaluations per column, `2(2D + J)` in all), and forward dynamics
/// in `f32` against `f64`.
fn jacobians<const N: usize, const J: usize, const D: usize>(c: &mut Criterion) {
    let (robot, q, qd, torques) = model_point::<N, J, D>();
    let central = |q: &SVector<f64, D>, qd: &SVector<f64, D>, tau: &SVector<f64, J>| {
        let h = 1e-6;
        let fd = |q: &SVector<f64, D>, qd: &SVector<f64, D>, tau: &SVector<f64, J>| {
            robot.forward_dynamics(q, qd, tau).unwrap()
        };
        let mut wrt_q = nalgebra::SMatrix::<f64, D, D>::zeros();
        let mut wrt_qd = nalgebra::SMatrix::<f64, D, D>::zeros();
        let mut wrt_tau = nalgebra::SMatrix::<f64, D, J>::zeros();
        for k in 0..D {
            let mut step = SVector::<f64, D>::zeros();
            step[k] = h;
            wrt_q.set_column(
                k,
                &((fd(&(q + step), qd, tau) - fd(&(q - step), qd, tau)) / (2.0 * h)),
            );
            wrt_qd.set_column(
                k,
                &((fd(q, &(qd + step), tau) - fd(q, &(qd - step), tau)) / (2.0 * h)),
            );
        }
        for k in 0..J {
            let mut step = SVector::<f64, J>::zeros();
            step[k] = h;
            wrt_tau.set_column(
                k,
                &((fd(q, qd, &(tau + step)) - fd(q, qd, &(tau - step))) / (2.0 * h)),
            );
        }
        (wrt_q, wrt_qd, wrt_tau)
    };
    let single = robot.cast::<f32>();
    let (q32, qd32, torques32) = (
        q.map(|x| x as f32),
        qd.map(|x| x as f32),
        torques.map(|x| x as f32),
    );
    let mut group = c.benchmark_group("jacobians");
    group.bench_with_input(
        BenchmarkId::new("forward_dynamics_jacobians", N),
        &N,
        |b, _| {
            b.iter(|| {
                robot.forward_dynamics_jacobians(black_box(&q), black_box(&qd), black_box(&torques))
            })
        },
    );
    group.bench_with_input(BenchmarkId::new("central_differences", N), &N, |b, _| {
        b.iter(|| central(black_box(&q), black_box(&qd), black_box(&torques)))
    });
    group.bench_with_input(BenchmarkId::new("parameter_jacobian", N), &N, |b, _| {
        b.iter(|| {
            robot.forward_dynamics_parameter_jacobian(
                black_box(&q),
                black_box(&qd),
                black_box(&torques),
            )
        })
    });
    group.bench_with_input(BenchmarkId::new("forward_dynamics_f32", N), &N, |b, _| {
        b.iter(|| single.forward_dynamics(black_box(&q32), black_box(&qd32), black_box(&torques32)))
    });
    group.finish();
}

/// Forward dynamics of the fixed-size model (`fixed/N`) and of the run-time-sized one
/// (`dyn/N`) of the paper's robot with `N` links, at the same state.
fn any_length<const N: usize, const J: usize, const D: usize>(c: &mut Criterion) {
    let (fixed, q, qd, torques) = model_point::<N, J, D>();
    let run_time = <DynSnake>::new(*fixed.params()).unwrap();
    let (dq, dqd, dtorques) = (
        DVector::from_column_slice(q.as_slice()),
        DVector::from_column_slice(qd.as_slice()),
        DVector::from_column_slice(torques.as_slice()),
    );
    let mut group = c.benchmark_group("any_length");
    group.bench_with_input(BenchmarkId::new("fixed", N), &N, |b, _| {
        b.iter(|| fixed.forward_dynamics(black_box(&q), black_box(&qd), black_box(&torques)))
    });
    group.bench_with_input(BenchmarkId::new("dyn", N), &N, |b, _| {
        b.iter(|| run_time.forward_dynamics(black_box(&dq), black_box(&dqd), black_box(&dtorques)))
    });
    // The control step (the paper's controller, the state above on the x-axis path).
    let params = *fixed.params();
    let controller =
        Controller::<N, J, D>::new(params, ControllerConfig::paper(), Compensator::default())
            .unwrap();
    let run_time_controller =
        DynController::<f64>::new(params, ControllerConfig::paper(), Compensator::default())
            .unwrap();
    let state = controller_state(nalgebra::Vector2::new(q[N], q[N + 1]));
    group.bench_with_input(BenchmarkId::new("control_step_fixed", N), &N, |b, _| {
        b.iter(|| controller.evaluate(black_box(1.5), black_box(&q), black_box(&qd), &state))
    });
    group.bench_with_input(BenchmarkId::new("control_step_dyn", N), &N, |b, _| {
        b.iter(|| {
            run_time_controller.evaluate(black_box(1.5), black_box(&dq), black_box(&dqd), &state)
        })
    });
    group.finish();
}

fn all(c: &mut Criterion) {
    model_terms::<4, 3, 6>(c);
    model_terms::<10, 9, 12>(c);
    model_terms::<20, 19, 22>(c);
    control::<4, 3, 6>(c);
    control::<10, 9, 12>(c);
    control::<20, 19, 22>(c);
    control_by_path(c);
    jacobians::<4, 3, 6>(c);
    jacobians::<10, 9, 12>(c);
    paper_run(c);
    environment_step(c);
    any_length::<4, 3, 6>(c);
    any_length::<10, 9, 12>(c);
    any_length::<20, 19, 22>(c);
    any_length::<50, 49, 52>(c);
    any_length::<100, 99, 102>(c);
}

criterion_group!(benches, all);
criterion_main!(benches);
