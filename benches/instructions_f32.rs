//! Instruction counts of the hot paths in `f32` (the single-precision build of the same code),
//! for `benches/callgrind.sh`; a binary of its own, apart from the `f64` counts (see
//! `counted.rs`).

mod counted;
mod grounds;

entry_points! {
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
