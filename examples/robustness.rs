//! How far the paper's controller carries: joint and head errors against a friction mismatch,
//! and the chattering of a sampled (digital) controller with `sign` against its period.
//!
//! Run: `cargo run --release --example robustness`

use snakepf::{ControlMode, Run, Scenario, SnakeError, run};

/// The largest joint error and the largest head error after `after` seconds.
fn late_errors(result: &Run<nalgebra::U3, nalgebra::U6>, after: f64) -> (f64, f64) {
    result
        .samples
        .iter()
        .filter(|s| s.t > after)
        .fold((0.0, 0.0), |(joint, head), s| {
            (
                joint.max(s.output.joint_error.amax()),
                head.max(s.output.head_error.abs()),
            )
        })
}

/// Robot time of the friction runs, s: long enough to see settling (3× settles after about
/// 30 s).
const DURATION: f64 = 120.0;

/// The errors are reported over the last `WINDOW` seconds of the run.
const WINDOW: f64 = 20.0;

fn settling(time: Option<f64>) -> String {
    time.map_or("never".to_owned(), |t| format!("{t:.2} s"))
}

fn main() -> Result<(), SnakeError> {
    println!(
        "true friction / nominal | joints settle (0.01 rad) | head settles (0.01 rad) | max joint error, last {WINDOW} s | max head error, last {WINDOW} s"
    );
    for factor in [0.5, 1.0, 2.0, 3.0, 4.0] {
        let mut scenario = Scenario::<4, 3, 6>::paper();
        let nominal = scenario.controller.nominal_friction;
        scenario.robot.ct = factor * nominal.ct;
        scenario.robot.cn = factor * nominal.cn;
        scenario.simulation.duration = DURATION;
        let result = run(&scenario);
        result.outcome?;
        let (joint, head) = late_errors(&result, DURATION - WINDOW);
        let summary = result.summary();
        println!(
            "{factor:>23.1} | {:>25} | {:>23} | {joint:>30.4} | {head:>29.4}",
            settling(summary.joint_settling_time),
            settling(summary.head_settling_time)
        );
    }
    println!("\ncontrol period (sampled, sign) | max joint error after 20 s");
    for period in [0.001, 0.002, 0.005, 0.01] {
        let mut scenario = Scenario::<4, 3, 6>::paper();
        scenario.simulation.duration = 40.0;
        scenario.simulation.output_interval = 0.01;
        scenario.simulation.control = ControlMode::Sampled { period };
        let result = run(&scenario);
        result.outcome?;
        println!(
            "{:>28.0} ms | {:>26.4}",
            1e3 * period,
            late_errors(&result, 20.0).0
        );
    }
    Ok(())
}
