//! Instruction counts of the hot paths, for `benches/callgrind.sh` (callgrind counts are stable
//! on a shared, noisy machine where times are not). Each `count_*` function runs its operation
//! `REPEATS` times; the script divides callgrind's inclusive count by `REPEATS`.

use nalgebra::SVector;
use snakepf::{
    Compensator, Controller, ControllerConfig, ControllerState, LoopState, Path, PlantState, Real,
    RobotParams, Scenario, Snake,
};
use std::hint::black_box;

mod grounds;

const REPEATS: usize = 1000;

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

fn forward_dynamics<const N: usize, const J: usize, const D: usize>() {
    let (plant, _, q, qd) = setup::<f64, N, J, D>(Path::x_axis());
    forward_dynamics_of(&plant, &q, &qd);
}

/// Forward dynamics in single precision (the f32 build of the same code).
fn forward_dynamics_f32<const N: usize, const J: usize, const D: usize>() {
    let (plant, _, q, qd) = setup::<f32, N, J, D>(Path::x_axis());
    forward_dynamics_of(&plant, &q, &qd);
}

/// Forward dynamics on the `k`-th of [`grounds::other_grounds`].
fn forward_dynamics_on<const N: usize, const J: usize, const D: usize>(k: usize) {
    let (plant, _, q, qd) = setup::<f64, N, J, D>(Path::x_axis());
    let plant = plant.with_ground(grounds::other_grounds()[k].1).unwrap();
    forward_dynamics_of(&plant, &q, &qd);
}

fn forward_dynamics_coulomb<const N: usize, const J: usize, const D: usize>() {
    forward_dynamics_on::<N, J, D>(0);
}

fn forward_dynamics_directional<const N: usize, const J: usize, const D: usize>() {
    forward_dynamics_on::<N, J, D>(1);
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

fn control_step<const N: usize, const J: usize, const D: usize>() {
    control_step_on::<f64, N, J, D>(Path::x_axis());
}

/// The control step in single precision.
fn control_step_f32<const N: usize, const J: usize, const D: usize>() {
    control_step_on::<f32, N, J, D>(Path::x_axis());
}

fn control_step_circle<const N: usize, const J: usize, const D: usize>() {
    control_step_on::<f64, N, J, D>(circle());
}

fn control_step_circuit<const N: usize, const J: usize, const D: usize>() {
    control_step_on::<f64, N, J, D>(circuit());
}

fn closed_loop_rk4_step<const N: usize, const J: usize, const D: usize>() {
    let (plant, controller, q, qd) = setup::<f64, N, J, D>(Path::x_axis());
    let x = LoopState {
        plant: PlantState { q, qd },
        compensator: Compensator::default(),
        los_integral: None,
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
macro_rules! entry_points {
    ($($name:ident => $operation:ident::<$n:literal, $j:literal, $d:literal>),* $(,)?) => {
        $(
            #[inline(never)]
            fn $name() {
                // Work after the call keeps it a call (a tail jump would hide this entry
                // point from the profile).
                let marker = black_box(0u8);
                $operation::<$n, $j, $d>();
                black_box(marker);
            }
        )*
        fn run_all() {
            $($name();)*
        }
    };
}

entry_points! {
    count_forward_dynamics_n4 => forward_dynamics::<4, 3, 6>,
    count_forward_dynamics_n10 => forward_dynamics::<10, 9, 12>,
    count_forward_dynamics_n20 => forward_dynamics::<20, 19, 22>,
    count_forward_dynamics_coulomb_n4 => forward_dynamics_coulomb::<4, 3, 6>,
    count_forward_dynamics_coulomb_n10 => forward_dynamics_coulomb::<10, 9, 12>,
    count_forward_dynamics_coulomb_n20 => forward_dynamics_coulomb::<20, 19, 22>,
    count_forward_dynamics_directional_n4 => forward_dynamics_directional::<4, 3, 6>,
    count_forward_dynamics_directional_n10 => forward_dynamics_directional::<10, 9, 12>,
    count_forward_dynamics_directional_n20 => forward_dynamics_directional::<20, 19, 22>,
    count_control_step_n4 => control_step::<4, 3, 6>,
    count_control_step_n10 => control_step::<10, 9, 12>,
    count_control_step_n20 => control_step::<20, 19, 22>,
    count_control_step_circle_n4 => control_step_circle::<4, 3, 6>,
    count_control_step_circuit_n4 => control_step_circuit::<4, 3, 6>,
    count_closed_loop_rk4_step_n4 => closed_loop_rk4_step::<4, 3, 6>,
    count_closed_loop_rk4_step_n10 => closed_loop_rk4_step::<10, 9, 12>,
    count_closed_loop_rk4_step_n20 => closed_loop_rk4_step::<20, 19, 22>,
    count_forward_dynamics_f32_n4 => forward_dynamics_f32::<4, 3, 6>,
    count_forward_dynamics_f32_n10 => forward_dynamics_f32::<10, 9, 12>,
    count_forward_dynamics_f32_n20 => forward_dynamics_f32::<20, 19, 22>,
    count_control_step_f32_n4 => control_step_f32::<4, 3, 6>,
    count_control_step_f32_n10 => control_step_f32::<10, 9, 12>,
    count_control_step_f32_n20 => control_step_f32::<20, 19, 22>,
}

fn main() {
    // `cargo bench` runs every bench target; this one only counts when asked.
    if std::env::args().any(|a| a == "--count") {
        run_all();
    }
}
