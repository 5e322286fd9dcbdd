//! Physical parameters of the robot (docs/model.md §1, paper §II.A and §II.C).

use crate::error::SnakeError;
use crate::fluid::Fluid;
pub use crate::ground::Friction;
use crate::ground::{Ground, GroundChanges, ROBOT_FIELDS};
use crate::validate::check_positive;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// Standard gravity, m/s² (for [`RobotParams::holding_torque`]; the planar model itself has
/// no gravity).
pub const STANDARD_GRAVITY: f64 = 9.80665;

/// The robot: `n_links` identical rigid links (docs/model.md §1), and the medium it moves in.
///
/// The ground is viscous with `ct`, `cn` (the paper's law), or any [`Ground`] given as
/// `ground`, in which case `ct` and `cn` are absent: NaN in the struct, left out of a document
/// ([`RobotParams::with_ground`] does both). A robot that swims has a `fluid` instead
/// ([`RobotParams::in_fluid`]; docs/model.md §11), and neither a ground nor `ct`, `cn`.
#[derive(Debug, Clone, Copy)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(deny_unknown_fields)
)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
pub struct RobotParams {
    /// Number of links `N`, 2 to 10,000 (link 1 is the tail, link `N` the head). Required, like
    /// every field of `robot`.
    pub n_links: usize,
    /// Mass `m` of each link, kg, `> 0`. Required.
    pub link_mass: f64,
    /// Half-length `l` of each link, m, `> 0` (a link is `2l` long). Required.
    pub half_length: f64,
    /// Moment of inertia `J` of each link about its centre of mass, kg m², `> 0`. Required.
    pub link_inertia: f64,
    /// Tangential viscous friction coefficient `c_t` of the true ground, N s/m, `>= 0`.
    /// Required unless `ground` or `fluid` is given (then it must be left out).
    #[cfg_attr(
        feature = "serde",
        serde(default = "absent", skip_serializing_if = "is_absent")
    )]
    pub ct: f64,
    /// Normal viscous friction coefficient `c_n` of the true ground, N s/m, `>= 0`. Required
    /// unless `ground` or `fluid` is given (then it must be left out).
    #[cfg_attr(
        feature = "serde",
        serde(default = "absent", skip_serializing_if = "is_absent")
    )]
    pub cn: f64,
    /// The true ground, when it is not the viscous `ct`, `cn`: one law (`viscous`, `coulomb`,
    /// `directional`) with an optional `gravity` (docs/model.md §7). Default: none (viscous
    /// with `ct`, `cn`).
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    #[cfg_attr(
        feature = "schemars",
        schemars(with = "Option<crate::ground::GroundDocument>")
    )]
    pub ground: Option<Ground>,
    /// Changes of the ground during a run: a list of `{"at": t, "ground": {…}}`, times `> 0`
    /// and increasing; from `at` on the ground is the change's (at most 16). The run's
    /// integrator steps end exactly at each change. Default: none.
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "GroundChanges::is_empty")
    )]
    #[cfg_attr(
        feature = "schemars",
        schemars(with = "std::vec::Vec<crate::ground::GroundChange>")
    )]
    pub ground_changes: GroundChanges,
    /// The water the robot swims in, instead of a ground (docs/model.md §11): drag, added mass,
    /// fluid torque and current. Default: none (the robot crawls on its ground).
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub fluid: Option<Fluid>,
}

/// A friction coefficient a document left out (the ground is given as `ground`).
#[cfg(feature = "serde")]
const fn absent() -> f64 {
    f64::NAN
}

#[cfg(feature = "serde")]
fn is_absent(value: &f64) -> bool {
    value.is_nan()
}

impl PartialEq for RobotParams {
    /// Field by field, with two absent (NaN) coefficients equal.
    fn eq(&self, other: &Self) -> bool {
        let same = |a: f64, b: f64| a == b || (a.is_nan() && b.is_nan());
        self.n_links == other.n_links
            && self.link_mass == other.link_mass
            && self.half_length == other.half_length
            && self.link_inertia == other.link_inertia
            && same(self.ct, other.ct)
            && same(self.cn, other.cn)
            && self.ground == other.ground
            && self.ground_changes == other.ground_changes
            && self.fluid == other.fluid
    }
}

impl RobotParams {
    /// The robot of the paper's simulation (§VI) with its *true* friction: `N = 4`, `m = 0.5 kg`,
    /// `l = 0.1 m`, `J = 0.0016 kg m²`, `c_t = 2`, `c_n = 20`.
    pub const fn paper() -> Self {
        Self {
            n_links: 4,
            link_mass: 0.5,
            half_length: 0.1,
            link_inertia: 0.0016,
            ct: 2.0,
            cn: 20.0,
            ground: None,
            ground_changes: GroundChanges::new_empty(),
            fluid: None,
        }
    }

    /// The torque that holds half the robot out straight and horizontal against gravity at its
    /// middle joint, `(N m / 2) g (N l / 2) = N² m g l / 4` (N m, `g` =
    /// [`STANDARD_GRAVITY`]): the classic sizing of a snake robot's joint actuators, and so a
    /// scale of the torques a robot of this size can plausibly produce. The planar model has no
    /// gravity; a run whose peak joint torque exceeds this asks for actuators its links could
    /// not carry (the summary says so: [`crate::Summary::implausible_torque`]). 1.96 N m for
    /// the paper's robot, 49 N m for 20 of its links.
    pub fn holding_torque(&self) -> f64 {
        let n = self.n_links as f64;
        n * n * self.link_mass * STANDARD_GRAVITY * self.half_length / 4.0
    }

    /// The viscous coefficients `ct`, `cn` as one value (NaN when the ground is `ground`).
    pub const fn friction(&self) -> Friction {
        Friction {
            ct: self.ct,
            cn: self.cn,
        }
    }

    /// The ground at the start of a run: `ground`, or viscous with `ct`, `cn`; in a fluid,
    /// none (a viscous ground of zero friction: the fluid is the robot's only medium).
    pub const fn initial_ground(&self) -> Ground {
        match (self.ground, self.fluid) {
            (Some(ground), _) => ground,
            (None, Some(_)) => Ground::viscous(Friction { ct: 0.0, cn: 0.0 }),
            (None, None) => Ground::viscous(self.friction()),
        }
    }

    /// The same robot on the viscous ground `friction` (e.g. the controller's nominal model),
    /// with no ground changes and out of any fluid.
    pub const fn with_friction(self, friction: Friction) -> Self {
        Self {
            ct: friction.ct,
            cn: friction.cn,
            ground: None,
            ground_changes: GroundChanges::new_empty(),
            fluid: None,
            ..self
        }
    }

    /// The same robot on `ground` (`ct`, `cn` absent), with no ground changes and out of any
    /// fluid.
    pub const fn with_ground(self, ground: Ground) -> Self {
        Self {
            ct: f64::NAN,
            cn: f64::NAN,
            ground: Some(ground),
            ground_changes: GroundChanges::new_empty(),
            fluid: None,
            ..self
        }
    }

    /// The same robot swimming in `fluid` (no ground: `ct`, `cn` absent, no ground changes).
    pub const fn in_fluid(self, fluid: Fluid) -> Self {
        Self {
            ct: f64::NAN,
            cn: f64::NAN,
            ground: None,
            ground_changes: GroundChanges::new_empty(),
            fluid: Some(fluid),
            ..self
        }
    }

    /// The most links a model accepts: far beyond the hundreds of the field's longest robots,
    /// and small enough that no state or matrix of the model asks for an absurd allocation
    /// (a mass matrix of 10,000 links is 800 MB).
    pub const MAX_LINKS: usize = 10_000;

    /// Checks every field; the error names the first invalid one (`robot.<field>`).
    pub fn validate(&self) -> Result<(), SnakeError> {
        if self.n_links < 2 {
            return Err(SnakeError::invalid(
                "robot.n_links",
                self.n_links as f64,
                "a snake robot needs at least 2 links",
            ));
        }
        if self.n_links > Self::MAX_LINKS {
            return Err(SnakeError::invalid(
                "robot.n_links",
                self.n_links as f64,
                "at most 10000 links (RobotParams::MAX_LINKS)",
            ));
        }
        check_positive("robot.link_mass", self.link_mass)?;
        check_positive("robot.half_length", self.half_length)?;
        check_positive("robot.link_inertia", self.link_inertia)?;
        if let Some(fluid) = &self.fluid {
            if self.ground.is_some()
                || !(self.ct.is_nan() && self.cn.is_nan())
                || !self.ground_changes.is_empty()
            {
                return Err(SnakeError::invalid_choice(
                    "robot.fluid",
                    "a robot swims in robot.fluid or moves on a ground (robot.ct and robot.cn, \
                     robot.ground, robot.ground_changes), not both",
                ));
            }
            return fluid.validate();
        }
        match &self.ground {
            None if self.ct.is_nan() || self.cn.is_nan() => {
                return Err(SnakeError::invalid_choice(
                    if self.ct.is_nan() {
                        "robot.ct"
                    } else {
                        "robot.cn"
                    },
                    "required: give the ground's viscous coefficients robot.ct and robot.cn, \
                     a robot.ground, or a robot.fluid to swim in",
                ));
            }
            None => self.friction().validate("robot.ct", "robot.cn")?,
            Some(_) if !(self.ct.is_nan() && self.cn.is_nan()) => {
                return Err(SnakeError::invalid_choice(
                    "robot.ground",
                    "give the ground either as robot.ground or as robot.ct and robot.cn, \
                     not both",
                ));
            }
            Some(ground) => ground.validate(&ROBOT_FIELDS)?,
        }
        self.ground_changes.validate()
    }
}
