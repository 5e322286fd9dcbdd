//! The preset scenarios ([`PRESETS`]): the paper's and three more, each defined for any number
//! of links, with the fixed-size constructors (`Scenario::<N, J, D>::paper()` …) that call
//! them with `N`.

use super::{Scenario, ScenarioOf};
use crate::control::{Envelope, Gait, Path, Switching, Waypoints};
use crate::fluid::EllipticLinks;
use crate::links::Links;
use crate::model::ModelStorage;
use crate::params::RobotParams;
use nalgebra::{DefaultAllocator, Dim};

/// The names of the preset scenarios ([`Scenario::preset`]).
pub const PRESETS: [&str; 4] = ["paper", "circle", "circuit", "swimming"];

/// The number of links of the robot a preset was made for: 10 for `swimming` (Kelasidi's
/// robot), 4 for the others (the paper's); `None` for a name that is not a preset. Every preset
/// is defined for any number of links.
pub const fn preset_link_count(name: &str) -> Option<usize> {
    match name.as_bytes() {
        b"swimming" => Some(10),
        b"paper" | b"circle" | b"circuit" => Some(4),
        _ => None,
    }
}

impl<N: Links, J: Links, D: Dim> ScenarioOf<N, J, D>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    /// The paper's scenario (docs/model.md §5) for `n_links` links (the paper has 4; a
    /// compile-time `N` must be `n_links`): true friction `c_t = 2, c_n = 20`, nominal
    /// `1, 10`; at rest, straight, 5 m off the x-axis (`p_y = −5`). The gait moves the robot
    /// at about 2 cm/s, so closing the 5 m error takes several hundred seconds (within 5 cm
    /// after about 675 s): the run lasts 1000 s, with RK4 at 1 ms and output every 50 ms.
    pub fn paper_with_links(n_links: usize) -> Self {
        Self::on_robot(RobotParams {
            n_links,
            ..RobotParams::paper()
        })
    }

    /// The `circle` preset for `n_links` links: the paper's robot and controller, starting at
    /// rest at the origin heading +x, 2 m outside the counter-clockwise circle of radius 3 m
    /// about `(0, 5)`; the course preview is the distance from the centre of mass to the head,
    /// `(N − 1) l`, which removes the steady offset the paper's law leaves on a curve (0.28 m
    /// outside here). 1200 s: one lap and a quarter.
    pub fn circle_with_links(n_links: usize) -> Self {
        let mut scenario = Self::paper_with_links(n_links);
        // Indexed from the end of the state (`p_y`), which a fixed `N` that is not `n_links`
        // also has (that scenario then fails validation, rather than here).
        let d = scenario.initial.q.len();
        scenario.initial.q[d - 1] = 0.0;
        let guidance = &mut scenario.controller.guidance;
        guidance.path = Path::Circle {
            center: [0.0, 5.0],
            radius: 3.0,
            clockwise: false,
        };
        guidance.course_preview = n_links.saturating_sub(1) as f64 * scenario.robot.half_length;
        scenario.simulation.duration = 1200.0;
        scenario
    }

    /// The `circuit` preset for `n_links` links: the paper's robot round a closed 6 m × 4 m
    /// rectangle from `(0, 0)` counter-clockwise, corners rounded to 1 m, starting at rest at
    /// `(1, −1)` heading +x (1 m outside the first leg), with the course preview of
    /// [`ScenarioOf::circle_with_links`]; 2000 s, about two laps.
    pub fn circuit_with_links(n_links: usize) -> Self {
        let mut scenario = Self::circle_with_links(n_links);
        let d = scenario.initial.q.len();
        scenario.initial.q[d - 2] = 1.0;
        scenario.initial.q[d - 1] = -1.0;
        scenario.controller.guidance.path = Path::Waypoints {
            points: Waypoints::from_array([[0.0, 0.0], [6.0, 0.0], [6.0, 4.0], [0.0, 4.0]]),
            corner_radius: 1.0,
            closed: true,
        };
        scenario.simulation.duration = 2000.0;
        scenario
    }

    /// The `swimming` preset (docs/model.md §11) for `n_links` links: Kelasidi's underwater
    /// snake robot (Kelasidi, Pettersen, Liljebäck, Gravdahl, IEEE Robotics & Automation
    /// Magazine 23(1), 2016: links of `2l = 0.14` m and `m = 0.6597` kg, neutrally buoyant, of
    /// elliptic cross-section with semi-axes `a = 0.03` m in the plane of motion and
    /// `b = 0.05` m; her robot has `N = 10`) in fresh water with the papers' coefficients
    /// ([`EllipticLinks::in_water`]) and a cross current of 0.05 m/s towards +y.
    /// `J = m ((2l)²/12 + a²/4) = 1.226·10⁻³` kg m², the solid elliptic cylinder of that mass
    /// about the vertical axis. The controller is the paper's sliding mode with the water as
    /// its model (`nominal_fluid`, without the current), boundary-layer switching
    /// (`saturation`, `ε = 0.05`: in water the paper's `sign` chatters, with five times the
    /// RMS torque for the same path), the eel-like gait `α = 30°`, `ω = 150°/s`, `δ = 40°`
    /// (the gentlest of the grid `α` ∈ {20, 30, 45}°, `ω` ∈ {80, 150, 240}°/s,
    /// `δ` ∈ {40, 60, 120}° that swims at least 0.2 m/s, four times the current: the lowest
    /// frequency, then the smallest amplitude; `examples/swimming.py --gaits`), and integral
    /// line-of-sight guidance `Δ = 1.5` m (about one body length), `σ = 0.1` m/s, the gain
    /// that settled within the path band first among 0.05, 0.1, 0.2 and 0.4 m/s (`--gains`;
    /// plain LOS leaves the robot `Δ V/√(U² − V²) ≈ 0.3` m downstream). At rest, straight,
    /// 2 m to the right of the x-axis; 150 s.
    pub fn swimming_with_links(n_links: usize) -> Self {
        const HALF_LENGTH: f64 = 0.07;
        const SEMI_AXES: (f64, f64) = (0.03, 0.05);
        const LINK_MASS: f64 = 0.6597;
        let length = 2.0 * HALF_LENGTH;
        let water = EllipticLinks::in_water(HALF_LENGTH, SEMI_AXES).coefficients();
        let robot = RobotParams {
            n_links,
            link_mass: LINK_MASS,
            half_length: HALF_LENGTH,
            link_inertia: LINK_MASS * (length * length / 12.0 + SEMI_AXES.0 * SEMI_AXES.0 / 4.0),
            ..RobotParams::paper()
        }
        .in_fluid(crate::fluid::Fluid {
            current: [0.0, 0.05],
            ..water
        });
        let mut scenario = Self::on_robot(robot);
        let controller = &mut scenario.controller;
        controller.nominal_fluid = Some(water);
        controller.switching = Switching::Saturation {
            boundary_layer: Switching::default_boundary_layer(),
        };
        controller.gait = Gait {
            amplitude: core::f64::consts::FRAC_PI_6,
            frequency: 150.0 * core::f64::consts::PI / 180.0,
            phase_shift: 40.0 * core::f64::consts::PI / 180.0,
            envelope: Envelope::Eel,
        };
        controller.guidance.look_ahead = 1.5;
        controller.guidance.integral_gain = 0.1;
        let d = scenario.initial.q.len();
        scenario.initial.q[d - 1] = -2.0;
        scenario.simulation.duration = 150.0;
        scenario
    }

    /// The preset called `name` (one of [`PRESETS`]) for `n_links` links (`n_links >= 2`; a
    /// compile-time `N` must be `n_links`), or `None` for another name.
    pub fn preset_with_links(name: &str, n_links: usize) -> Option<Self> {
        match name {
            "paper" => Some(Self::paper_with_links(n_links)),
            "circle" => Some(Self::circle_with_links(n_links)),
            "circuit" => Some(Self::circuit_with_links(n_links)),
            "swimming" => Some(Self::swimming_with_links(n_links)),
            _ => None,
        }
    }

    /// The preset called `name` for `n_links` links, with the one change a robot of another
    /// size than the preset's own ([`preset_link_count`]) needs: `sign` switching becomes
    /// `saturation` with its default boundary layer (`ε = 0.05`). The gait and the gains stay:
    /// the gains are accelerations, which the law turns into torques through the joint-space
    /// mass matrix `M̄`, whose entries grow about as `N³` (the inertia of the body on either
    /// side of a joint), so a longer robot needs no new gains; but `sign` switching makes
    /// `M̄ γ` chatter at every step, and on a long robot that chatter, not the gait, sets the
    /// torque: at `N = 20` the paper's preset peaks at 129 N m (2.6 times the robot's
    /// [`holding_torque`](RobotParams::holding_torque)), the boundary layer at 23 N m, with
    /// the same speed and path (the guide's "Robots of another length";
    /// `examples/long_robots.py`). The preset's own `N` (and a preset that switches otherwise)
    /// is [`ScenarioOf::preset_with_links`] unchanged.
    pub fn scaled_preset_with_links(name: &str, n_links: usize) -> Option<Self> {
        let mut scenario = Self::preset_with_links(name, n_links)?;
        if preset_link_count(name) != Some(n_links)
            && matches!(scenario.controller.switching, Switching::Sign)
        {
            scenario.controller.switching = Switching::Saturation {
                boundary_layer: Switching::default_boundary_layer(),
            };
        }
        Some(scenario)
    }
}

impl<const N: usize, const J: usize, const D: usize> Scenario<N, J, D> {
    /// [`ScenarioOf::paper_with_links`] for `N` links.
    pub fn paper() -> Self {
        Self::paper_with_links(N)
    }

    /// [`ScenarioOf::circle_with_links`] for `N` links.
    pub fn circle() -> Self {
        Self::circle_with_links(N)
    }

    /// [`ScenarioOf::circuit_with_links`] for `N` links.
    pub fn circuit() -> Self {
        Self::circuit_with_links(N)
    }

    /// [`ScenarioOf::swimming_with_links`] for `N` links.
    pub fn swimming() -> Self {
        Self::swimming_with_links(N)
    }

    /// The preset called `name` for `N` links (one of [`PRESETS`]: [`Scenario::paper`],
    /// [`Scenario::circle`], [`Scenario::circuit`], [`Scenario::swimming`]), or `None`.
    ///
    /// # Example
    /// ```
    /// use snake_core::{PRESETS, Scenario};
    /// for name in PRESETS {
    ///     let scenario = Scenario::<4, 3, 6>::preset(name).expect("a preset");
    ///     assert!(scenario.validate().is_ok());
    /// }
    /// assert!(Scenario::<4, 3, 6>::preset("spiral").is_none());
    /// ```
    pub fn preset(name: &str) -> Option<Self> {
        Self::preset_with_links(name, N)
    }

    /// [`ScenarioOf::scaled_preset_with_links`] for `N` links.
    pub fn scaled_preset(name: &str) -> Option<Self> {
        Self::scaled_preset_with_links(name, N)
    }
}
