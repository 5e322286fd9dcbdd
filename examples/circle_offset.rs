//! The steady cross-track offset the paper's LOS law leaves on a circle, and what integral LOS
//! does about it: `cargo run --release --example circle_offset`.
//!
//! The paper's robot and controller start at rest at the origin heading +x, 2 m outside a
//! counter-clockwise circle of radius `R` centred at `(0, R + 2)`. The offset is the mean
//! cross-track error `e` over the last 200 s of the run (negative: outside the circle); the
//! spread is the largest `|e − mean|` over the same window.

use snakepf::{Path, Sample, Scenario, simulate};
use std::thread;

/// One run's steady cross-track error: (mean, spread) over the last `window` seconds, m.
fn steady_offset(
    radius: f64,
    look_ahead: f64,
    (integral_gain, integral_limit, course_preview): (f64, Option<f64>, f64),
    duration: f64,
) -> (f64, f64) {
    let mut scenario = Scenario::<4, 3, 6>::paper();
    scenario.initial.q[5] = 0.0;
    scenario.controller.guidance.look_ahead = look_ahead;
    scenario.controller.guidance.integral_gain = integral_gain;
    scenario.controller.guidance.integral_limit = integral_limit;
    scenario.controller.guidance.course_preview = course_preview;
    scenario.controller.guidance.path = Path::Circle {
        center: [0.0, radius + 2.0],
        radius,
        clockwise: false,
    };
    scenario.simulation.duration = duration;
    scenario.simulation.output_interval = 0.5;
    let window = 200.0;
    let mut errors = Vec::new();
    simulate(&scenario, |s: &Sample<3, 6>| {
        if s.t >= duration - window {
            errors.push(s.output.heading.frame.cross_track);
        }
    })
    .expect("the run completes");
    let mean = errors.iter().sum::<f64>() / errors.len() as f64;
    let spread = errors.iter().map(|e| (e - mean).abs()).fold(0.0, f64::max);
    (mean, spread)
}

/// Runs `jobs` on every core, keeping their order.
fn parallel<T: Send + 'static>(jobs: Vec<Box<dyn FnOnce() -> T + Send>>) -> Vec<T> {
    let cores = thread::available_parallelism().map_or(1, |n| n.get());
    let mut results = Vec::new();
    let mut jobs = jobs.into_iter().peekable();
    while jobs.peek().is_some() {
        let batch: Vec<_> = jobs.by_ref().take(cores).map(thread::spawn).collect();
        results.extend(batch.into_iter().map(|h| h.join().expect("a run panicked")));
    }
    results
}

/// Prints the offset over radius × look-ahead for one guidance setting.
fn offset_table(title: &str, course_preview: f64) {
    let radii = [2.0, 3.0, 5.0, 10.0];
    let look_aheads = [1.5, 3.0, 6.0];
    println!("{title}: steady offset, m (mean e over 800-1000 s ± largest deviation; - = outside)");
    let jobs = radii
        .iter()
        .flat_map(|&r| {
            look_aheads.iter().map(move |&d| {
                Box::new(move || steady_offset(r, d, (0.0, None, course_preview), 1000.0))
                    as Box<dyn FnOnce() -> _ + Send>
            })
        })
        .collect();
    let offsets = parallel(jobs);
    print!("{:>10}", "R \\ Delta");
    for d in look_aheads {
        print!("{:>18}", format!("{d} m"));
    }
    println!();
    for (i, r) in radii.iter().enumerate() {
        print!("{:>10}", format!("{r} m"));
        for j in 0..look_aheads.len() {
            let (mean, spread) = offsets[i * look_aheads.len() + j];
            print!("{:>18}", format!("{mean:+.3} ± {spread:.3}"));
        }
        println!();
    }
    println!();
}

fn main() {
    offset_table("plain LOS (the paper's law)", 0.0);
    offset_table("course preview L = 0.3 m (CM to head)", 0.3);
    println!(
        "integral LOS on R = 3 m, Delta = 3 m: offset (mean e over the last 200 s) by duration"
    );
    // (name, (integral gain, integral limit, course preview)).
    let settings = [
        ("plain", (0.0, None, 0.0)),
        ("ILOS 0.05", (0.05, None, 0.0)),
        ("ILOS 0.1", (0.1, None, 0.0)),
        ("ILOS 0.3", (0.3, None, 0.0)),
        ("ILOS 1", (1.0, None, 0.0)),
        ("ILOS 0.05 limit 0.4", (0.05, Some(0.4), 0.0)),
        ("ILOS 0.1 limit 0.4", (0.1, Some(0.4), 0.0)),
        ("ILOS 0.3 limit 0.4", (0.3, Some(0.4), 0.0)),
        ("preview 0.3", (0.0, None, 0.3)),
        ("preview+ILOS 0.05", (0.05, None, 0.3)),
    ];
    let durations = [600.0, 1200.0, 2400.0];
    let jobs = settings
        .iter()
        .flat_map(|&(_, guidance)| {
            durations.iter().map(move |&t| {
                Box::new(move || steady_offset(3.0, 3.0, guidance, t))
                    as Box<dyn FnOnce() -> _ + Send>
            })
        })
        .collect();
    let results = parallel(jobs);
    print!("{:>20}", "guidance");
    for t in durations {
        print!("{:>18}", format!("{t} s"));
    }
    println!();
    for (i, (name, _)) in settings.iter().enumerate() {
        print!("{name:>20}");
        for j in 0..durations.len() {
            let (mean, spread) = results[i * durations.len() + j];
            print!("{:>18}", format!("{mean:+.3} ± {spread:.3}"));
        }
        println!();
    }
}
