//! `snakepf`: the snake robot model and its sliding-mode path-following controllers.
//!
//! This crate is the `std` face of [`snake_core`] (which is `no_std` and re-exported here
//! whole): it reads and writes scenarios as TOML or JSON, with errors that name the offending
//! field, and collects a run's samples into memory. Embedded users depend on `snake-core`.

pub use snake_core::*;

pub mod io;
mod world;

pub use world::{
    ContactRecord, PEG_SPACING, WORLD_PRESETS, World, pegs_scenario, preset_in_world,
    preset_in_world_with_links, world_preset_link_count,
};

use core::ops::ControlFlow;
use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim};

/// A finished (or stopped) closed-loop run: every sample recorded, and how the run ended.
#[derive(Debug, Clone)]
pub struct Run<J: Dim, D: Dim>
where
    DefaultAllocator: Allocator<J> + Allocator<D>,
{
    /// The output samples in time order, up to the end or to the failure.
    pub samples: Vec<SampleOf<J, D>>,
    /// `Ok` with the run's statistics, or the error that stopped it. The samples recorded
    /// before a failure are kept.
    pub outcome: Result<RunStats, SnakeError>,
    /// The path the robot followed (for the summary's laps and route end).
    pub path: Path,
    /// One period of the scenario's gait `2π/ω`, s: how long before the end the summary
    /// requires a criterion to have held for it to count as settled.
    pub gait_period: f64,
    /// The robot (for the summary's judgement of the peak torque).
    pub robot: RobotParams,
    /// The contact with obstacles at each sample; `None` for a run without obstacles.
    pub contact: Option<ContactRecord>,
}

impl<J: Dim, D: Dim> Run<J, D>
where
    DefaultAllocator: Allocator<J> + Allocator<D>,
{
    /// The paper-style summary of the recorded samples (0.01 rad for the angles, 5 cm for the
    /// path; a settling time counts if its criterion held for at least one gait period before
    /// the end; the peak torque judged against the robot's holding torque).
    pub fn summary(&self) -> Summary {
        let mut builder = SummaryBuilder::new(0.01, 0.05)
            .confirming(self.gait_period)
            .for_path(&self.path)
            .for_robot(&self.robot);
        for (k, sample) in self.samples.iter().enumerate() {
            builder.observe(sample);
            if let Some(contact) = &self.contact {
                builder.observe_contact(contact.max_depth[k], contact.link_forces(k));
            }
        }
        builder.finish()
    }
}

/// Runs `scenario` and keeps every sample.
pub fn run<N: Links, J: Links, D: Dim>(scenario: &ScenarioOf<N, J, D>) -> Run<J, D>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    run_observed(scenario, |_| ControlFlow::Continue(()))
}

/// [`run`], asking `progress(time)` every [`PROGRESS_STEPS`] integrator steps whether to go on
/// (`ControlFlow::Break` stops the run with [`SnakeError::Interrupted`]; the samples so far are
/// kept).
pub fn run_observed<N: Links, J: Links, D: Dim>(
    scenario: &ScenarioOf<N, J, D>,
    progress: impl FnMut(f64) -> ControlFlow<()>,
) -> Run<J, D>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    run_in_world(scenario, &World::default(), progress)
}

/// [`run_observed`] among the obstacles of `world`, with their contact forces on the links
/// (docs/model.md §12); the run records the contact at every sample ([`Run::contact`]). In a
/// world without obstacles, the run without a world to the bit. An invalid world (its contact
/// law included, with or without obstacles) ends the run before it starts, with the error
/// naming the field.
pub fn run_in_world<N: Links, J: Links, D: Dim>(
    scenario: &ScenarioOf<N, J, D>,
    world: &World,
    progress: impl FnMut(f64) -> ControlFlow<()>,
) -> Run<J, D>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    let capacity = (scenario.simulation.duration / scenario.simulation.output_interval)
        .clamp(0.0, 1e7) as usize
        + 2;
    let mut collector = Collector {
        samples: Vec::with_capacity(capacity),
        progress,
    };
    // One mechanism for every world: contacts without obstacles never act, so a run in the
    // empty plane is the run without a world, to the bit.
    let mut contact = None;
    let outcome = scenario.clone().validated().and_then(|valid| {
        let contacts = world.contacts()?;
        let outcome = simulate_in(&valid, &contacts, &mut collector);
        if !world.obstacles.is_empty() {
            contact = Some(world::record(&contacts, &valid.plant(), &collector.samples));
        }
        outcome
    });
    Run {
        samples: collector.samples,
        outcome,
        path: scenario.controller.guidance.path,
        gait_period: core::f64::consts::TAU / scenario.controller.gait.frequency,
        robot: scenario.robot,
        contact,
    }
}

/// The observer of [`run_observed`]: keeps every sample, asks `progress`.
struct Collector<J: Dim, D: Dim, P>
where
    DefaultAllocator: Allocator<J> + Allocator<D>,
{
    samples: Vec<SampleOf<J, D>>,
    progress: P,
}

impl<J: Dim, D: Dim, P: FnMut(f64) -> ControlFlow<()>> Observer<J, D> for Collector<J, D, P>
where
    DefaultAllocator: Allocator<J> + Allocator<D>,
{
    fn sample(&mut self, sample: &SampleOf<J, D>) {
        self.samples.push(sample.clone());
    }
    fn progress(&mut self, time: f64) -> ControlFlow<()> {
        (self.progress)(time)
    }
}
