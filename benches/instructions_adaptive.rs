//! Instruction counts of the adaptive law's control step (`controller.adaptation =
//! "friction"`) and of its friction estimator's rates, for `benches/callgrind.sh`; a binary of its own, so that the counts of the
//! other operations stay what they were (see `counted.rs`).

mod counted;
mod grounds;

entry_points! {
    count_control_step_adaptive_n4 => control_step_adaptive::<4, 3, 6>,
    count_control_step_adaptive_n10 => control_step_adaptive::<10, 9, 12>,
    count_control_step_adaptive_n20 => control_step_adaptive::<20, 19, 22>,
    count_friction_estimator_n4 => friction_estimator::<4, 3, 6>,
    count_friction_estimator_n10 => friction_estimator::<10, 9, 12>,
    count_friction_estimator_n20 => friction_estimator::<20, 19, 22>,
}

fn main() {
    // `cargo bench` runs every bench target; this one only counts when asked.
    if std::env::args().any(|a| a == "--count") {
        run_all();
    }
}
