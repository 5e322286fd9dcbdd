//! `snakepf`: the snake robot model and its sliding-mode path-following controllers.
//!
//! This crate is the `std` face of [`snake_core`] (which is `no_std` and re-exported here
//! whole): it reads and writes scenarios as TOML or JSON, with errors that name the offending
//! field, and collects a run's samples into memory. Embedded users depend on `snake-core`.

pub use snake_core::*;

pub mod io;

/// A finished (or stopped) closed-loop run: every sample recorded, and how the run ended.
#[derive(Debug, Clone)]
pub struct Run<const J: usize, const D: usize> {
    /// The output samples in time order, up to the end or to the failure.
    pub samples: Vec<Sample<J, D>>,
    /// `Ok` with the run's statistics, or the error that stopped it. The samples recorded
    /// before a failure are kept.
    pub outcome: Result<RunStats, SnakeError>,
}

impl<const J: usize, const D: usize> Run<J, D> {
    /// The paper-style summary of the recorded samples (0.01 rad for the angles, 5 cm for the path).
    pub fn summary(&self) -> Summary {
        let mut builder = SummaryBuilder::new(0.01, 0.05);
        self.samples.iter().for_each(|s| builder.observe(s));
        builder.finish()
    }
}

/// Runs `scenario` and keeps every sample.
pub fn run<const N: usize, const J: usize, const D: usize>(
    scenario: &Scenario<N, J, D>,
) -> Run<J, D> {
    let capacity = (scenario.simulation.duration / scenario.simulation.output_interval)
        .clamp(0.0, 1e7) as usize
        + 2;
    let mut samples = Vec::with_capacity(capacity);
    let outcome = simulate(scenario, |sample| samples.push(*sample));
    Run { samples, outcome }
}
