//! Heap allocations on the control path, counted by a counting global allocator (this test
//! binary's only: `allocation-counter` counts the allocations of the calling thread while a
//! closure runs). The fixed-size core never allocates: not in forward dynamics (on a ground,
//! in water with added mass), the control step (on a ground, and linearised in the water), nor
//! the closed-loop RK4 step. The run-time-sized core allocates its intermediate vectors, a
//! number per call that does not grow with the number of links (`O(1)` allocations of `O(N)`
//! bytes), and frees every one before it returns.
//!
//! `cargo test --test allocations -- --nocapture` prints the run-time counts.

use allocation_counter::{AllocationInfo, measure};
use nalgebra::allocator::Allocator;
use nalgebra::{Const, DefaultAllocator, Dim, Dyn, OVector, U1};
use snakepf::{
    Compensator, ControllerConfig, ControllerOf, ControllerState, Links, LoopState,
    MechanicalState, Model, ModelStorage, Path, RobotParams, ScenarioOf,
};
use std::hint::black_box;

/// The operations counted, in the order [`control_path_allocations`] returns them.
const OPERATIONS: [&str; 5] = [
    "forward dynamics",
    "forward dynamics in water",
    "control step",
    "control step in water",
    "closed-loop RK4 step",
];

/// A state away from every symmetry (the one `benches/counted.rs` counts), of `n` links.
fn state<D: Dim>(n: usize) -> (OVector<f64, D>, OVector<f64, D>)
where
    DefaultAllocator: Allocator<D>,
{
    let d = D::from_usize(n + 2);
    (
        OVector::from_fn_generic(d, U1, |i, _| 0.3 * ((i as f64) * 1.7).sin()),
        OVector::from_fn_generic(d, U1, |i, _| 0.5 * ((i as f64) * 0.9).cos()),
    )
}

/// The allocations of one call of each of [`OPERATIONS`] for a robot of `n` links (the
/// paper's, and the `swimming` preset's in water: drag, added mass, the fluid torque and a
/// current, with the controller linearised in the water), everything built
/// beforehand and each operation run once before it is counted.
fn control_path_allocations<N: Links, J: Links, D: Dim>(n: usize) -> [AllocationInfo; 5]
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    let params = RobotParams {
        n_links: n,
        ..RobotParams::paper()
    };
    let plant = Model::<N, J, D>::new(params).unwrap();
    let controller =
        ControllerOf::<N, J, D>::new(params, ControllerConfig::paper(), Compensator::default())
            .unwrap();
    let swimming = ScenarioOf::<N, J, D>::swimming_with_links(n);
    let swimmer = Model::<N, J, D>::new(swimming.robot).unwrap();
    let swimming_controller = ControllerOf::<N, J, D>::new(
        swimming.robot,
        swimming.controller.clone(),
        Compensator::default(),
    )
    .unwrap();
    let (q, qd) = state::<D>(n);
    let torques = OVector::<f64, J>::from_element_generic(J::from_usize(n - 1), U1, 0.1);
    let progress = Path::x_axis().locate(&nalgebra::Vector2::new(q[n], q[n + 1]));
    let controller_state = ControllerState {
        compensator: Compensator {
            phi_o: 0.1,
            phi_o_dot: -0.05,
        },
        los_integral: 0.0,
        progress: Some(progress),
        friction: None,
    };
    let loop_state = LoopState {
        plant: MechanicalState {
            q: q.clone(),
            qd: qd.clone(),
        },
        compensator: Compensator::default(),
        los_integral: None,
        friction: None,
    };
    let operations: [&dyn Fn(); 5] = [
        &|| {
            black_box(plant.forward_dynamics(&q, &qd, &torques).unwrap());
        },
        &|| {
            black_box(swimmer.forward_dynamics(&q, &qd, &torques).unwrap());
        },
        &|| {
            black_box(
                controller
                    .evaluate(1.5, &q, &qd, &controller_state)
                    .unwrap(),
            );
        },
        &|| {
            black_box(
                swimming_controller
                    .evaluate(1.5, &q, &qd, &controller_state)
                    .unwrap(),
            );
        },
        &|| {
            black_box(
                snakepf::closed_loop_rk4_step(
                    &plant,
                    &controller,
                    1.5,
                    &loop_state,
                    1e-3,
                    progress,
                )
                .unwrap(),
            );
        },
    ];
    operations.map(|operation| {
        operation();
        measure(operation)
    })
}

/// The counter counts: without it the zero counts below would prove nothing.
#[test]
fn the_counter_counts_this_threads_allocations() {
    let info = measure(|| {
        black_box(vec![1.0_f64; 100]);
    });
    assert_eq!(info.count_total, 1);
    assert_eq!(info.bytes_total, 800);
}

/// The fixed-size core's control path allocates nothing, at every size the bindings compile
/// (2 to 20 links; 4, 10 and 20 here).
#[test]
fn the_fixed_size_control_path_never_allocates() {
    let counts = [
        (
            4,
            control_path_allocations::<Const<4>, Const<3>, Const<6>>(4),
        ),
        (
            10,
            control_path_allocations::<Const<10>, Const<9>, Const<12>>(10),
        ),
        (
            20,
            control_path_allocations::<Const<20>, Const<19>, Const<22>>(20),
        ),
    ];
    for (n, infos) in counts {
        for (operation, info) in OPERATIONS.iter().zip(infos) {
            assert_eq!(
                info.count_total, 0,
                "N = {n}: {operation} allocated {} times ({} bytes)",
                info.count_total, info.bytes_total
            );
        }
    }
}

/// The run-time-sized core allocates the same number of times per call at 21, 50, 100 and
/// 200 links (the bytes grow with `N`, the count does not), and keeps nothing.
#[test]
fn the_run_time_control_path_allocates_a_number_independent_of_the_length() {
    let lengths = [21, 50, 100, 200];
    let counts = lengths.map(control_path_allocations::<Dyn, Dyn, Dyn>);
    for (k, operation) in OPERATIONS.iter().enumerate() {
        let per_length: Vec<(u64, u64)> = counts
            .iter()
            .map(|infos| (infos[k].count_total, infos[k].bytes_total))
            .collect();
        eprintln!("{operation}: (allocations, bytes) at N = {lengths:?}: {per_length:?}");
        let first = counts[0][k].count_total;
        assert!(first > 0, "{operation}: the run-time core allocates");
        for (n, infos) in lengths.iter().zip(&counts) {
            assert_eq!(
                infos[k].count_total, first,
                "{operation}: {} allocations at N = {n}, {first} at N = {}",
                infos[k].count_total, lengths[0]
            );
            assert_eq!(
                infos[k].count_current, 0,
                "{operation} at N = {n} keeps memory"
            );
        }
    }
}
