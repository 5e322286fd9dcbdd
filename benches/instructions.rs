//! Instruction counts of the hot paths in `f64`, for `benches/callgrind.sh` (callgrind counts
//! are stable on a shared, noisy machine where times are not). Each `count_*` function runs its
//! operation `REPEATS` times; the script divides callgrind's inclusive count by `REPEATS`. The
//! operations are in `counted.rs`; the `f32` ones count in `instructions_f32.rs`.

mod counted;
mod grounds;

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
    count_forward_dynamics_wrenches_n4 => forward_dynamics_wrenches::<4, 3, 6>,
    count_forward_dynamics_wrenches_n10 => forward_dynamics_wrenches::<10, 9, 12>,
    count_forward_dynamics_wrenches_n20 => forward_dynamics_wrenches::<20, 19, 22>,
    count_forward_dynamics_added_inertia_n4 => forward_dynamics_added_inertia::<4, 3, 6>,
    count_forward_dynamics_added_inertia_n10 => forward_dynamics_added_inertia::<10, 9, 12>,
    count_forward_dynamics_added_inertia_n20 => forward_dynamics_added_inertia::<20, 19, 22>,
    count_forward_dynamics_water_n4 => forward_dynamics_water::<4, 3, 6>,
    count_forward_dynamics_water_n10 => forward_dynamics_water::<10, 9, 12>,
    count_forward_dynamics_water_n20 => forward_dynamics_water::<20, 19, 22>,
    count_control_step_n4 => control_step::<4, 3, 6>,
    count_control_step_n10 => control_step::<10, 9, 12>,
    count_control_step_n20 => control_step::<20, 19, 22>,
    count_control_step_circle_n4 => control_step_circle::<4, 3, 6>,
    count_control_step_circuit_n4 => control_step_circuit::<4, 3, 6>,
    count_closed_loop_rk4_step_n4 => closed_loop_rk4_step::<4, 3, 6>,
    count_closed_loop_rk4_step_n10 => closed_loop_rk4_step::<10, 9, 12>,
    count_closed_loop_rk4_step_n20 => closed_loop_rk4_step::<20, 19, 22>,
}

fn main() {
    // `cargo bench` runs every bench target; this one only counts when asked.
    if std::env::args().any(|a| a == "--count") {
        run_all();
    }
}
