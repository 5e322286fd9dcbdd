//! Instruction counts for any number of links, for `benches/callgrind.sh`: forward dynamics and
//! the control step of the fixed-size core and of the run-time-sized one (`DynSnake`,
//! `DynController`) at 4, 10, 20, 50 and 100 links (both paths in one binary, so they compare
//! like for like), and the run-time closed-loop RK4 step; a binary of its own, so that the
//! counts of the other operations stay what they were (see `counted.rs`).

mod counted;
mod grounds;

entry_points! {
    count_forward_dynamics_fixed_n4 => forward_dynamics_fixed::<4, 3, 6>,
    count_forward_dynamics_fixed_n10 => forward_dynamics_fixed::<10, 9, 12>,
    count_forward_dynamics_fixed_n20 => forward_dynamics_fixed::<20, 19, 22>,
    count_forward_dynamics_fixed_n50 => forward_dynamics_fixed::<50, 49, 52>,
    count_forward_dynamics_fixed_n100 => forward_dynamics_fixed::<100, 99, 102>,
    count_forward_dynamics_dyn_n4 => forward_dynamics_dyn::<4, 3, 6>,
    count_forward_dynamics_dyn_n10 => forward_dynamics_dyn::<10, 9, 12>,
    count_forward_dynamics_dyn_n20 => forward_dynamics_dyn::<20, 19, 22>,
    count_forward_dynamics_dyn_n50 => forward_dynamics_dyn::<50, 49, 52>,
    count_forward_dynamics_dyn_n100 => forward_dynamics_dyn::<100, 99, 102>,
    count_control_step_fixed_n4 => control_step::<4, 3, 6>,
    count_control_step_fixed_n10 => control_step::<10, 9, 12>,
    count_control_step_fixed_n20 => control_step::<20, 19, 22>,
    count_control_step_fixed_n50 => control_step::<50, 49, 52>,
    count_control_step_fixed_n100 => control_step::<100, 99, 102>,
    count_control_step_dyn_n4 => control_step_dyn::<4, 3, 6>,
    count_control_step_dyn_n10 => control_step_dyn::<10, 9, 12>,
    count_control_step_dyn_n20 => control_step_dyn::<20, 19, 22>,
    count_control_step_dyn_n50 => control_step_dyn::<50, 49, 52>,
    count_control_step_dyn_n100 => control_step_dyn::<100, 99, 102>,
    count_closed_loop_rk4_step_dyn_n4 => closed_loop_rk4_step_dyn::<4, 3, 6>,
    count_closed_loop_rk4_step_dyn_n20 => closed_loop_rk4_step_dyn::<20, 19, 22>,
}

fn main() {
    // `cargo bench` runs every bench target; this one only counts when asked.
    if std::env::args().any(|a| a == "--count") {
        run_all();
    }
}
