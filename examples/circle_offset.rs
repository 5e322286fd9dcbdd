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

/// Runs `run(row, column)` for every cell of the grid on every core; the results by row.
fn grid<R, C>(
    rows: &[R],
    columns: &[C],
    run: impl Fn(R, C) -> (f64, f64) + Copy + Send + 'static,
) -> Vec<Vec<(f64, f64)>>
where
    R: Copy + Send + 'static,
    C: Copy + Send + 'static,
{
    let cells: Vec<(R, C)> = rows
        .iter()
        .flat_map(|&r| columns.iter().map(move |&c| (r, c)))
        .collect();
    let cores = thread::available_parallelism().map_or(1, |n| n.get());
    let mut results = Vec::new();
    for batch in cells.chunks(cores) {
        let running: Vec<_> = batch
            .iter()
            .map(|&(r, c)| thread::spawn(move || run(r, c)))
            .collect();
        results.extend(
            running
                .into_iter()
                .map(|h| h.join().expect("a run panicked")),
        );
    }
    results.chunks(columns.len()).map(<[_]>::to_vec).collect()
}

/// Prints a grid of `mean ± spread` cells under its column labels.
fn print_grid(corner: &str, rows: &[String], columns: &[String], cells: &[Vec<(f64, f64)>]) {
    print!("{corner:>20}");
    for column in columns {
        print!("{column:>18}");
    }
    println!();
    for (row, values) in rows.iter().zip(cells) {
        print!("{row:>20}");
        for (mean, spread) in values {
            print!("{:>18}", format!("{mean:+.3} ± {spread:.3}"));
        }
        println!();
    }
    println!();
}

/// Prints the offset over radius × look-ahead for one course preview.
fn offset_table(title: &str, course_preview: f64) {
    let radii = [2.0, 3.0, 5.0, 10.0];
    let look_aheads = [1.5, 3.0, 6.0];
    println!("{title}: steady offset, m (mean e over 800-1000 s ± largest deviation; - = outside)");
    let cells = grid(&radii, &look_aheads, move |r, d| {
        steady_offset(r, d, (0.0, None, course_preview), 1000.0)
    });
    print_grid(
        "R \\ Delta",
        &radii.map(|r| format!("{r} m")),
        &look_aheads.map(|d| format!("{d} m")),
        &cells,
    );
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
    let guidance = settings.map(|(_, g)| g);
    let cells = grid(&guidance, &durations, |g, t| steady_offset(3.0, 3.0, g, t));
    print_grid(
        "guidance",
        &settings.map(|(name, _)| name.to_owned()),
        &durations.map(|t| format!("{t} s")),
        &cells,
    );
}
