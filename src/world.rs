//! The world around the robot: fixed obstacles and the contact law between them and the links,
//! the scenario's optional top-level `world` section (docs/model.md §12).

use crate::{
    ContactParams, ContactReport, Contacts, ControlLaw, Links, Model, ModelStorage, Obstacle,
    SampleOf, Scenario, ScenarioOf, SnakeError, contact,
};
use nalgebra::{DefaultAllocator, Dim};

/// The obstacles a scenario's robot moves among, and the contact law. Both fields are
/// optional: the default world is the empty plane, and a run in it is the run without a world,
/// to the bit.
#[derive(
    Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
#[serde(deny_unknown_fields)]
pub struct World {
    /// The pegs (`{"circle": {"center": [x, y], "radius": R}}`) and walls
    /// (`{"segment": {"from": [x, y], "to": [x, y]}}`), m, global frame. Default: none.
    #[serde(default)]
    pub obstacles: Vec<Obstacle>,
    /// The contact law and the links' contact circles; every field optional (defaults for the
    /// paper's robot at a 1 ms RK4 step).
    #[serde(default)]
    pub contact: ContactParams,
}

impl World {
    /// Checks the contact law and every obstacle ([`contact::validate`]); errors name
    /// `world.contact.<field>` or `world.obstacles[i]…`.
    pub fn validate(&self) -> Result<(), SnakeError> {
        contact::validate(&self.obstacles, &self.contact)
    }

    /// This world's [`Contacts`] (its obstacles copied and sorted for culling), the
    /// [`LinkForceModel`](crate::LinkForceModel) of its contact forces; fails as
    /// [`World::validate`] does.
    pub fn contacts(&self) -> Result<Contacts<Vec<Obstacle>>, SnakeError> {
        Contacts::new(self.obstacles.clone(), self.contact)
    }
}

/// The contact of `contacts` at every sample of a run of `plant` (at the output samples, not
/// between them).
pub(crate) fn record<N: Links, J: Links, D: Dim>(
    contacts: &Contacts<Vec<Obstacle>>,
    plant: &Model<N, J, D>,
    samples: &[SampleOf<J, D>],
) -> ContactRecord
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    let n = plant.n_links();
    let mut record = ContactRecord {
        links: n,
        max_depth: Vec::with_capacity(samples.len()),
        normal_force: Vec::with_capacity(samples.len() * n),
    };
    for sample in samples {
        let state = &sample.state.plant;
        let report: ContactReport<N> =
            plant.with_link_kinematics(&state.q, &state.qd, |links| contacts.report(links));
        record.max_depth.push(report.max_depth);
        record
            .normal_force
            .extend_from_slice(report.normal_force.as_ref());
    }
    record
}

/// The contact with obstacles at each output sample of a run.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ContactRecord {
    /// The number of links `N`.
    pub links: usize,
    /// The deepest penetration at each sample, m (0 without contact).
    pub max_depth: Vec<f64>,
    /// The normal force on each link at each sample, N: `N` numbers per sample, in sample
    /// order (tail link first).
    pub normal_force: Vec<f64>,
}

impl ContactRecord {
    /// The normal force on each link at sample `k`, N.
    pub fn link_forces(&self, k: usize) -> &[f64] {
        &self.normal_force[k * self.links..(k + 1) * self.links]
    }
}

/// The presets whose robot moves among obstacles ([`preset_in_world`]).
pub const WORLD_PRESETS: [&str; 2] = ["pegs", "channel"];

/// The spacing of the `pegs` preset's pegs along each row, m.
pub const PEG_SPACING: f64 = 0.25;

/// The preset `name` of [`WORLD_PRESETS`] for `N` links (or `None`), with its world:
/// - `pegs`: obstacle-aided locomotion (Transeth et al., IEEE T-RO 2008). Eight of the paper's
///   links on an isotropic viscous floor (`c_t = c_n = 3` N s/m), where no gait can move the
///   centre of mass (the floor's force is `−c` times the sum of the links' velocities, so
///   `p̈ = −(c/m) ṗ`); the gait alone (`pd` joint control, no heading feedback) with
///   `α = 0.6` rad and a phase shift of `−0.6` rad, between two staggered rows of pegs
///   (radius 0.04 m, `±0.18` m from the x-axis, [`PEG_SPACING`] apart). The crests of the body
///   push on the pegs from inside the rows, so the robot moves towards its head with a wave
///   travelling head to tail only for a negative phase shift (on an anisotropic floor it is the
///   positive one); 60 s.
/// - `channel`: the paper's robot and controller following the x-axis from a start on it,
///   between two walls 0.07 m either side (the robot's links are 0.06 m wide, its undulation
///   ±0.03 m); 60 s.
///
/// # Example
/// ```
/// let (scenario, world) = snakepf::preset_in_world::<8, 7, 10>("pegs").unwrap();
/// assert!(scenario.validate().is_ok() && world.validate().is_ok());
/// assert_eq!(scenario.robot.ct, scenario.robot.cn);
/// assert!(snakepf::preset_in_world::<4, 3, 6>("paper").is_none());
/// ```
pub fn preset_in_world<const N: usize, const J: usize, const D: usize>(
    name: &str,
) -> Option<(Scenario<N, J, D>, World)> {
    preset_in_world_with_links(name, N)
}

/// [`preset_in_world`] for `n_links` links, whose lengths are fixed at compile time (then
/// `n_links` must be `N`) or chosen at run time ([`DynScenario`](crate::DynScenario)).
pub fn preset_in_world_with_links<N: Links, J: Links, D: Dim>(
    name: &str,
    n_links: usize,
) -> Option<(ScenarioOf<N, J, D>, World)>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    match name {
        "pegs" => Some(pegs_with_links(PEG_SPACING, n_links)),
        "channel" => Some(channel(n_links)),
        _ => None,
    }
}

/// The number of links of a world preset's own robot.
pub const fn world_preset_link_count(name: &str) -> Option<usize> {
    match name.as_bytes() {
        b"pegs" => Some(8),
        b"channel" => Some(4),
        _ => None,
    }
}

/// The `pegs` preset with the pegs `spacing` m apart along each row (the rows staggered by half
/// of it), from 10 m behind the robot to 30 m ahead.
pub fn pegs_scenario<const N: usize, const J: usize, const D: usize>(
    spacing: f64,
) -> (Scenario<N, J, D>, World) {
    pegs_with_links(spacing, N)
}

/// [`pegs_scenario`] for `n_links` links.
fn pegs_with_links<N: Links, J: Links, D: Dim>(
    spacing: f64,
    n_links: usize,
) -> (ScenarioOf<N, J, D>, World)
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    let mut scenario = ScenarioOf::<N, J, D>::paper_with_links(n_links);
    scenario.robot.ct = 3.0;
    scenario.robot.cn = 3.0;
    scenario.controller.law = ControlLaw::Pd {
        kp: ControlLaw::default_kp(),
        kd: ControlLaw::default_kd(),
        heading_gain: 0.0,
    };
    scenario.controller.gait.amplitude = 0.6;
    scenario.controller.gait.phase_shift = -0.6;
    // At rest (the paper's start), straight at the origin.
    scenario.initial.q.fill(0.0);
    scenario.simulation.duration = 60.0;
    scenario.simulation.output_interval = 0.05;
    let count = (40.0 / spacing).ceil() as usize;
    let obstacles = (0..count)
        .flat_map(|k| {
            let x = -10.0 + k as f64 * spacing;
            [(x, -0.18), (x + 0.5 * spacing, 0.18)]
        })
        .map(|(x, y)| Obstacle::Circle {
            center: [x, y],
            radius: 0.04,
        })
        .collect();
    let world = World {
        obstacles,
        contact: ContactParams::default(),
    };
    (scenario, world)
}

/// The `channel` preset.
fn channel<N: Links, J: Links, D: Dim>(n_links: usize) -> (ScenarioOf<N, J, D>, World)
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    let mut scenario = ScenarioOf::<N, J, D>::paper_with_links(n_links);
    // At rest (the paper's start), straight at the origin.
    scenario.initial.q.fill(0.0);
    scenario.simulation.duration = 60.0;
    scenario.simulation.output_interval = 0.05;
    let walls = [-0.07, 0.07].map(|y| Obstacle::Segment {
        from: [-2.0, y],
        to: [40.0, y],
    });
    let world = World {
        obstacles: walls.to_vec(),
        contact: ContactParams::default(),
    };
    (scenario, world)
}
