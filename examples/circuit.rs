//! The paper's robot round the `circuit` preset: a closed 6 m × 4 m rectangle with corners
//! rounded to 1 m, lap after lap, the course previewed 0.3 m ahead. Prints the summary and the
//! cross-track error on each leg once the robot is on the path.
//!
//! Run: `cargo run --release --example circuit`

use snakepf::{Scenario, run};

fn main() {
    let scenario = Scenario::<4, 3, 6>::circuit();
    let result = run(&scenario);
    let summary = result.summary();
    println!("snakepf — the paper's robot round the circuit (6 m x 4 m, corners rounded to 1 m)");
    println!("{summary}");
    if let Some(entry) = summary.path_entry_time {
        println!(
            "\ncross-track error per leg after {entry:.0} s (a corner counts with the leg it ends):"
        );
        println!(
            "{:>5} {:>10} {:>10} {:>9}",
            "leg", "RMS, m", "max, m", "samples"
        );
        for leg in 0..4 {
            let errors: Vec<f64> = result
                .samples
                .iter()
                .filter(|s| s.t >= entry && s.output.heading.frame.progress.leg() == leg)
                .map(|s| s.output.heading.frame.cross_track)
                .collect();
            let rms = (errors.iter().map(|e| e * e).sum::<f64>() / errors.len() as f64).sqrt();
            let largest = errors.iter().map(|e| e.abs()).fold(0.0, f64::max);
            println!("{leg:>5} {rms:>10.4} {largest:>10.4} {:>9}", errors.len());
        }
    }
    if let Err(error) = result.outcome {
        eprintln!("the run failed: {error}");
        std::process::exit(1);
    }
}
