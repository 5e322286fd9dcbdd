//! The operations `benches/callgrind.sh` counts, generic in the size and the scalar, shared by
//! the two counting binaries: `instructions` (f64) and `instructions_f32`. The scalars are
//! counted in separate binaries because what else a binary contains moves the f64 counts by
//! up to tens of instructions (the same code: with the f32 entries in the same binary, the f64
//! control step at N = 4 counted 8 more, the RK4 step at N = 10 21 more; part of it in libm's
//! `rem_pio2`, compiled differently). Each binary uses a part of this module.
#![allow(dead_code)]

use nalgebra::{DVector, SVector};
use snakepf::fluid::{EllipticLinks, Fluid};
use snakepf::{
    Adaptation, AddedInertia, Compensator, Controller, ControllerConfig, ControllerState, Friction,
    FrictionAdaptation, GivenLoads, Ground, LinkWrenches, LoopState, Path, PlantState, Real,
    RobotParams, Scenario, Snake,
};
use snakepf::{DynController, DynSnake, MechanicalState};
use std::hint::black_box;

use crate::grounds;

pub(crate) const REPEATS: usize = 1000;

/// The paper's robot and controller with `N` links on `path`, computing in `T`, at a state
/// away from every symmetry.
fn setup<T: Real, const N: usize, const J: usize, const D: usize>(
    path: Path,
) -> (
    Snake<N, J, D, T>,
    Controller<N, J, D, T>,
    SVector<T, D>,
    SVector<T, D>,
) {
    let params = RobotParams {
        n_links: N,
        ..RobotParams::paper()
    };
    let plant = Snake::new(params).unwrap();
    let mut config = ControllerConfig::paper();
    config.guidance.path = path;
    let at_rest = Compensator {
        phi_o: T::zero(),
        phi_o_dot: T::zero(),
    };
    let controller = Controller::new(params, config, at_rest).unwrap();
    let q = SVector::<T, D>::from_fn(|i, _| T::of(0.3 * ((i as f64) * 1.7).sin()));
    let qd = SVector::<T, D>::from_fn(|i, _| T::of(0.5 * ((i as f64) * 0.9).cos()));
    (plant, controller, q, qd)
}

/// The circle of the `circle` preset: radius 3 m about (0, 5).
fn circle() -> Path {
    Scenario::<4, 3, 6>::circle().controller.guidance.path
}

/// The route of the `circuit` preset: a 6 m × 4 m rectangle, corners rounded to 1 m.
fn circuit() -> Path {
    Scenario::<4, 3, 6>::circuit().controller.guidance.path
}

pub(crate) fn forward_dynamics<const N: usize, const J: usize, const D: usize>() {
    let (plant, _, q, qd) = setup::<f64, N, J, D>(Path::x_axis());
    forward_dynamics_of(&plant, &q, &qd);
}

/// Forward dynamics of the fixed-size model of any `N` (the robot and the state of
/// [`forward_dynamics`], without its controller), for lengths beyond the bindings' sizes.
pub(crate) fn forward_dynamics_fixed<const N: usize, const J: usize, const D: usize>() {
    let params = RobotParams {
        n_links: N,
        ..RobotParams::paper()
    };
    let plant = Snake::<N, J, D>::new(params).unwrap();
    let q = SVector::<f64, D>::from_fn(|i, _| 0.3 * ((i as f64) * 1.7).sin());
    let qd = SVector::<f64, D>::from_fn(|i, _| 0.5 * ((i as f64) * 0.9).cos());
    forward_dynamics_of(&plant, &q, &qd);
}

/// Forward dynamics of the run-time-sized model (`DynSnake`) of `N` links at the state of
/// [`forward_dynamics_fixed`]: the same numbers, in heap vectors (their allocations counted).
pub(crate) fn forward_dynamics_dyn<const N: usize, const J: usize, const D: usize>() {
    let params = RobotParams {
        n_links: N,
        ..RobotParams::paper()
    };
    let plant = <DynSnake>::new(params).unwrap();
    let q = DVector::from_fn(D, |i, _| 0.3 * ((i as f64) * 1.7).sin());
    let qd = DVector::from_fn(D, |i, _| 0.5 * ((i as f64) * 0.9).cos());
    let torques = DVector::from_element(J, 0.1);
    for _ in 0..REPEATS {
        black_box(
            plant
                .forward_dynamics(black_box(&q), black_box(&qd), black_box(&torques))
                .unwrap(),
        );
    }
}

/// The paper's controller of `N` links sized at run time (`DynController`) and its plant, at the
/// state of [`forward_dynamics_fixed`].
fn dyn_setup<const N: usize, const D: usize>()
-> (DynSnake, DynController, DVector<f64>, DVector<f64>) {
    let params = RobotParams {
        n_links: N,
        ..RobotParams::paper()
    };
    let plant = <DynSnake>::new(params).unwrap();
    let controller =
        DynController::<f64>::new(params, ControllerConfig::paper(), Compensator::default())
            .unwrap();
    let q = DVector::from_fn(D, |i, _| 0.3 * ((i as f64) * 1.7).sin());
    let qd = DVector::from_fn(D, |i, _| 0.5 * ((i as f64) * 0.9).cos());
    (plant, controller, q, qd)
}

/// [`control_step`] of the run-time-sized controller (its allocations counted).
pub(crate) fn control_step_dyn<const N: usize, const J: usize, const D: usize>() {
    let (_, controller, q, qd) = dyn_setup::<N, D>();
    let state = ControllerState {
        compensator: Compensator {
            phi_o: 0.1,
            phi_o_dot: -0.05,
        },
        los_integral: 0.0,
        progress: Some(Path::x_axis().locate(&nalgebra::Vector2::new(q[N], q[N + 1]))),
        friction: None,
    };
    for _ in 0..REPEATS {
        black_box(
            controller
                .evaluate(black_box(1.5), black_box(&q), black_box(&qd), &state)
                .as_ref()
                .unwrap(),
        );
    }
}

/// [`closed_loop_rk4_step`] of the run-time-sized plant and controller.
pub(crate) fn closed_loop_rk4_step_dyn<const N: usize, const J: usize, const D: usize>() {
    let (plant, controller, q, qd) = dyn_setup::<N, D>();
    let progress = Path::x_axis().locate(&nalgebra::Vector2::new(q[N], q[N + 1]));
    let x = LoopState {
        plant: MechanicalState { q, qd },
        compensator: Compensator::default(),
        los_integral: None,
        friction: None,
    };
    for _ in 0..REPEATS {
        let next =
            snakepf::closed_loop_rk4_step(&plant, &controller, 1.5, black_box(&x), 1e-3, progress);
        black_box(next.unwrap());
    }
}

/// Forward dynamics in single precision (the f32 build of the same code).
pub(crate) fn forward_dynamics_f32<const N: usize, const J: usize, const D: usize>() {
    let (plant, _, q, qd) = setup::<f32, N, J, D>(Path::x_axis());
    forward_dynamics_of(&plant, &q, &qd);
}

/// Forward dynamics on the `k`-th of [`grounds::other_grounds`].
fn forward_dynamics_on<const N: usize, const J: usize, const D: usize>(k: usize) {
    let (plant, _, q, qd) = setup::<f64, N, J, D>(Path::x_axis());
    let plant = plant.with_ground(grounds::other_grounds()[k].1).unwrap();
    forward_dynamics_of(&plant, &q, &qd);
}

pub(crate) fn forward_dynamics_coulomb<const N: usize, const J: usize, const D: usize>() {
    forward_dynamics_on::<N, J, D>(0);
}

pub(crate) fn forward_dynamics_directional<const N: usize, const J: usize, const D: usize>() {
    forward_dynamics_on::<N, J, D>(1);
}

/// Forward dynamics with a wrench on every link (the isotropic solve) and with an added
/// inertia across every link as well (the general chain solve): the underwater snake's
/// added mass `diag(0, 0.3958)` kg and rotational added inertia.
pub(crate) fn forward_dynamics_wrenches<const N: usize, const J: usize, const D: usize>() {
    forward_dynamics_loaded::<N, J, D>(None);
}

pub(crate) fn forward_dynamics_added_inertia<const N: usize, const J: usize, const D: usize>() {
    forward_dynamics_loaded::<N, J, D>(Some(AddedInertia::normal(0.3958, 2.2988e-7)));
}

/// Forward dynamics of the robot swimming (no ground friction) in Kelasidi's water with a cross
/// current: linear and quadratic drag, added mass and the fluid torque.
pub(crate) fn forward_dynamics_water<const N: usize, const J: usize, const D: usize>() {
    let (plant, _, q, qd) = setup::<f64, N, J, D>(Path::x_axis());
    let floating = Ground::viscous(Friction { ct: 0.0, cn: 0.0 });
    let plant = plant.with_ground(floating).unwrap();
    let mut water = Fluid::of_elliptic_links(&EllipticLinks::in_water(0.07, (0.03, 0.05))).unwrap();
    water.current = [0.0, 0.05];
    let torques = SVector::<f64, J>::repeat(0.1);
    for _ in 0..REPEATS {
        black_box(
            plant
                .forward_dynamics_in(black_box(&water), black_box(&q), black_box(&qd), &torques)
                .unwrap(),
        );
    }
}

fn forward_dynamics_loaded<const N: usize, const J: usize, const D: usize>(
    added: Option<AddedInertia>,
) {
    let (plant, _, q, qd) = setup::<f64, N, J, D>(Path::x_axis());
    let mut wrenches = LinkWrenches::zeros();
    for i in 0..N {
        wrenches.add_at_centre(i, nalgebra::Vector2::new(0.1, -0.05 * i as f64));
        wrenches.add_torque(i, 0.01);
    }
    let loads = GivenLoads {
        wrenches,
        added_inertia: added.map(|a| [a; N]),
    };
    let torques = SVector::<f64, J>::repeat(0.1);
    for _ in 0..REPEATS {
        black_box(
            plant
                .forward_dynamics_in(black_box(&loads), black_box(&q), black_box(&qd), &torques)
                .unwrap(),
        );
    }
}

fn forward_dynamics_of<T: Real, const N: usize, const J: usize, const D: usize>(
    plant: &Snake<N, J, D, T>,
    q: &SVector<T, D>,
    qd: &SVector<T, D>,
) {
    let torques = SVector::<T, J>::repeat(T::of(0.1));
    for _ in 0..REPEATS {
        black_box(
            plant
                .forward_dynamics(black_box(q), black_box(qd), black_box(&torques))
                .unwrap(),
        );
    }
}

/// One evaluation of the control law on `path`, the projection tracked from the last one.
fn control_step_on<T: Real, const N: usize, const J: usize, const D: usize>(path: Path) {
    let (_, controller, q, qd) = setup::<T, N, J, D>(path);
    let state = ControllerState {
        compensator: Compensator {
            phi_o: T::of(0.1),
            phi_o_dot: T::of(-0.05),
        },
        los_integral: T::zero(),
        progress: Some(path.locate(&nalgebra::Vector2::new(q[N], q[N + 1]))),
        friction: None,
    };
    for _ in 0..REPEATS {
        // By reference: the output is checked, not copied.
        black_box(
            controller
                .evaluate(black_box(T::of(1.5)), black_box(&q), black_box(&qd), &state)
                .as_ref()
                .unwrap(),
        );
    }
}

pub(crate) fn control_step<const N: usize, const J: usize, const D: usize>() {
    control_step_on::<f64, N, J, D>(Path::x_axis());
}

/// The control step in single precision.
pub(crate) fn control_step_f32<const N: usize, const J: usize, const D: usize>() {
    control_step_on::<f32, N, J, D>(Path::x_axis());
}

/// The control step of the `swimming` preset's controller (the sliding mode linearised in the
/// water, `controller.nominal_fluid`; boundary-layer switching, eel-like gait, integral LOS).
pub(crate) fn control_step_water<const N: usize, const J: usize, const D: usize>() {
    let (_, _, q, qd) = setup::<f64, N, J, D>(Path::x_axis());
    let preset = Scenario::<N, J, D>::swimming();
    let controller =
        Controller::<N, J, D>::new(preset.robot, preset.controller, Compensator::default())
            .unwrap();
    let state = ControllerState {
        compensator: Compensator {
            phi_o: 0.1,
            phi_o_dot: -0.05,
        },
        los_integral: 0.2,
        progress: Some(Path::x_axis().locate(&nalgebra::Vector2::new(q[N], q[N + 1]))),
        friction: None,
    };
    for _ in 0..REPEATS {
        black_box(
            controller
                .evaluate(black_box(1.5), black_box(&q), black_box(&qd), &state)
                .as_ref()
                .unwrap(),
        );
    }
}

/// The adaptive law's controller (`controller.adaptation = "friction"`) at a state away from
/// every symmetry, and its state with an estimate under way.
fn adaptive_setup<const N: usize, const J: usize, const D: usize>() -> (
    Controller<N, J, D>,
    ControllerState,
    SVector<f64, D>,
    SVector<f64, D>,
) {
    let (_, _, q, qd) = setup::<f64, N, J, D>(Path::x_axis());
    let params = RobotParams {
        n_links: N,
        ..RobotParams::paper()
    };
    let config = ControllerConfig {
        adaptation: Adaptation::Friction(FrictionAdaptation::default()),
        ..ControllerConfig::paper()
    };
    let controller = Controller::<N, J, D>::new(params, config, Compensator::default()).unwrap();
    let mut estimate = controller.fresh_friction_estimate(&q, &qd).unwrap();
    // An estimate under way: off the nominal, the filter and the covariance filled.
    estimate.coefficients = nalgebra::Vector2::new(1.7, 18.0);
    estimate.momentum *= 0.9;
    estimate.regressor = nalgebra::Matrix3x2::from_fn(|i, k| 0.1 * (i + 2 * k + 1) as f64);
    estimate.covariance = nalgebra::Matrix2::new(50.0, -3.0, -3.0, 40.0);
    let state = ControllerState {
        compensator: Compensator {
            phi_o: 0.1,
            phi_o_dot: -0.05,
        },
        los_integral: 0.0,
        progress: Some(Path::x_axis().locate(&nalgebra::Vector2::new(q[N], q[N + 1]))),
        friction: Some(estimate),
    };
    (controller, state, q, qd)
}

/// The control step of the adaptive law: the sliding mode linearised on the estimate.
pub(crate) fn control_step_adaptive<const N: usize, const J: usize, const D: usize>() {
    let (controller, state, q, qd) = adaptive_setup::<N, J, D>();
    for _ in 0..REPEATS {
        black_box(
            controller
                .evaluate(black_box(1.5), black_box(&q), black_box(&qd), &state)
                .as_ref()
                .unwrap(),
        );
    }
}

/// The friction estimator's rates at the same state (what the adaptive law adds besides its
/// control step).
pub(crate) fn friction_estimator<const N: usize, const J: usize, const D: usize>() {
    let (controller, state, q, qd) = adaptive_setup::<N, J, D>();
    for _ in 0..REPEATS {
        black_box(
            controller
                .friction_rate(black_box(&q), black_box(&qd), &state)
                .unwrap(),
        );
    }
}

pub(crate) fn control_step_circle<const N: usize, const J: usize, const D: usize>() {
    control_step_on::<f64, N, J, D>(circle());
}

pub(crate) fn control_step_circuit<const N: usize, const J: usize, const D: usize>() {
    control_step_on::<f64, N, J, D>(circuit());
}

pub(crate) fn closed_loop_rk4_step<const N: usize, const J: usize, const D: usize>() {
    let (plant, controller, q, qd) = setup::<f64, N, J, D>(Path::x_axis());
    let x = LoopState {
        plant: PlantState { q, qd },
        compensator: Compensator::default(),
        los_integral: None,
        friction: None,
    };
    let progress = Path::x_axis().locate(&nalgebra::Vector2::new(q[N], q[N + 1]));
    for _ in 0..REPEATS {
        let next =
            snakepf::closed_loop_rk4_step(&plant, &controller, 1.5, black_box(&x), 1e-3, progress);
        black_box(next.unwrap());
    }
}

/// One non-generic, never-inlined entry point per (operation, N), so each gets its own line in
/// the callgrind profile: `count_<operation>_n<N>`.
#[macro_export]
macro_rules! entry_points {
    ($($name:ident => $operation:ident::<$n:literal, $j:literal, $d:literal>),* $(,)?) => {
        $(
            #[inline(never)]
            fn $name() {
                // Work after the call keeps it a call (a tail jump would hide this entry
                // point from the profile).
                let marker = std::hint::black_box(0u8);
                $crate::counted::$operation::<$n, $j, $d>();
                std::hint::black_box(marker);
            }
        )*
        fn run_all() {
            $($name();)*
        }
    };
}
