//! The paper's scenario (§VI, docs/model.md §5): a 4-link robot starting 5 m off the x-axis, controlled
//! on a nominal model with half the true friction. Prints the summary.
//!
//! Run: `cargo run --release --example paper`

use snakepf::{Scenario, run};
use std::time::Instant;

fn main() {
    let scenario = Scenario::<4, 3, 6>::paper();
    let started = Instant::now();
    let result = run(&scenario);
    let elapsed = started.elapsed();
    let summary = result.summary();
    println!("snakepf — the paper's scenario (N = 4, true c_t, c_n = 2, 20; nominal 1, 10)");
    println!("{summary}");
    println!(
        "simulated {:.0} s of robot time in {:.2} s of wall time",
        summary.final_time,
        elapsed.as_secs_f64()
    );
    if let Err(error) = result.outcome {
        eprintln!("the run failed: {error}");
        std::process::exit(1);
    }
}
