//! The paper's controller on robots of 30 and 100 links: the scaled paper scenario (the paper's
//! links, `saturation` switching, `k = 2`, `γ = 15` on every joint) with the gait's phase shift
//! set to put `w` waves on the body (`δ = 2π w/(N − 1)`) and its amplitude per joint, 300 s each.
//! `tests/long_robots.rs` pins what this table shows.
//!
//! Run: `cargo run --release --example long_chains`

use snakepf::{Scenario, run};

/// One row: the run of `N` links with `waves` waves of `amplitude` rad (the paper's own gait if
/// `waves` is `None`).
fn row<const N: usize, const J: usize, const D: usize>(waves: Option<f64>, amplitude: f64) {
    let mut scenario = Scenario::<N, J, D>::scaled_preset("paper").expect("a preset");
    scenario.simulation.duration = 300.0;
    let gait = &mut scenario.controller.gait;
    if let Some(waves) = waves {
        gait.phase_shift = 2.0 * core::f64::consts::PI * waves / (N as f64 - 1.0);
        gait.amplitude = amplitude;
    }
    let (delta, alpha) = (gait.phase_shift, gait.amplitude);
    let result = run(&scenario);
    let s = result.summary();
    let entry = s
        .path_entry_time
        .map_or("never".to_owned(), |t| format!("{t:.1} s"));
    let (lo, hi) = s.phi_o_range;
    println!(
        "| {N} | {} | {delta:.3} | {alpha:.2} | {} | {entry} | {:.3} | {:.1} | [{lo:+.2}, {hi:+.2}] | {:.0} | {:.0} |",
        waves.map_or("paper".to_owned(), |w| format!("{w}")),
        if result.outcome.is_ok() { "yes" } else { "no" },
        s.final_cross_track,
        100.0 * s.mean_along_track_speed,
        s.peak_torque,
        s.holding_torque.unwrap_or(f64::NAN),
    );
}

fn main() {
    println!(
        "| N | waves | δ (rad) | α (rad) | completes | within 5 cm at | final cross-track (m) | mean speed (cm/s) | φ_o range (rad) | peak torque (N m) | holding torque (N m) |"
    );
    println!("|---:|---|---:|---:|---|---:|---:|---:|---|---:|---:|");
    row::<30, 29, 32>(None, 0.0);
    for (waves, amplitude) in [(1.0, 0.2), (1.5, 0.2), (2.0, 0.2), (1.5, 0.35)] {
        row::<30, 29, 32>(Some(waves), amplitude);
    }
    row::<100, 99, 102>(None, 0.0);
    for (waves, amplitude) in [(1.5, 0.1), (2.0, 0.1), (3.0, 0.06)] {
        row::<100, 99, 102>(Some(waves), amplitude);
    }
}
