//! Obstacles, walls and pipes: frictional contact between the links and a world of fixed
//! obstacles, as a [`LinkForceModel`] (docs/model.md §12).
//!
//! Each link carries `K = points_per_link` contact circles of radius `r = link_radius`, centred
//! on its axis at `s_j = −l + 2l j/(K−1)`, `j = 0..K−1` (both ends covered). For a contact
//! circle of centre `c` and an obstacle at distance `d` from it (from the peg's centre, or from
//! the closest point of the wall), the penetration is `δ = r + R − d` (peg of radius `R`) or
//! `δ = r − d` (wall), the normal `n` the unit vector from the obstacle towards `c`, the contact
//! point `x = c − r n` on the link's surface, `v` its velocity, `δ̇ = −n·v`. Where `δ > 0`:
//! - normal force `f_n = max(0, k δ^p (1 + d_c δ̇))` (Hunt and Crossley's point contact, as
//!   Drake uses it: `k` the stiffness, `p` the exponent, `d_c` the dissipation);
//! - friction `f_t = −μ f_n tanh(|v_t|/ε) v_t/|v_t|`, `v_t = v − (n·v) n` the slip of `x`
//!   (Coulomb's law, regularised over the slip speed `ε` so that RK4 can integrate it);
//!
//! and the force `f_n n + f_t` acts on the link at `x`. Without dissipation and friction the
//! contact is conservative, with the potential `k δ^(p+1)/(p+1)` per contact circle.
//!
//! Cost: obstacles are sorted by the left edge of their bounding box once, when the
//! [`Contacts`] is made; an evaluation bounds the robot by a box, finds by bisection the
//! obstacles whose boxes can reach it, and tests those against each link's box before any
//! distance is computed. A robot far from every obstacle pays one box and one bisection.

use crate::error::SnakeError;
use crate::links::{Links, PerLink};
use crate::loads::{LinkForceModel, LinkKinematics, LinkWrenches};
use crate::real::Real;
use crate::validate::{check_non_negative, check_positive};
use nalgebra::Vector2;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// A fixed obstacle: a peg (circle) or a wall (segment). A pipe or a channel is two walls.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(rename_all = "snake_case", deny_unknown_fields)
)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
pub enum Obstacle {
    /// A peg: `{"circle": {"center": [x, y], "radius": R}}`.
    Circle {
        /// Centre, m, global frame. Required.
        center: [f64; 2],
        /// Radius `R`, m, `> 0`. Required.
        radius: f64,
    },
    /// A wall: `{"segment": {"from": [x, y], "to": [x, y]}}`, of length `> 0`.
    Segment {
        /// One end, m, global frame. Required.
        from: [f64; 2],
        /// The other end, m, global frame (not `from`). Required.
        to: [f64; 2],
    },
}

/// An axis-aligned box `[min_x, min_y, max_x, max_y]`, m.
type Bounds = [f64; 4];

/// Numbers compared in turn by `f64::total_cmp`.
struct SortKey([f64; 6]);

impl SortKey {
    fn cmp_total(&self, other: &Self) -> core::cmp::Ordering {
        self.0
            .iter()
            .zip(&other.0)
            .map(|(a, b)| a.total_cmp(b))
            .find(|order| order.is_ne())
            .unwrap_or(core::cmp::Ordering::Equal)
    }
}

fn overlap(a: &Bounds, b: &Bounds) -> bool {
    a[0] <= b[2] && b[0] <= a[2] && a[1] <= b[3] && b[1] <= a[3]
}

impl Obstacle {
    /// Checks the obstacle at position `index` of `world.obstacles`: coordinates finite, a
    /// peg's radius `> 0`, a wall's length `> 0`; errors name `world.obstacles[index]…`.
    pub fn validate(&self, index: usize) -> Result<(), SnakeError> {
        let entry = |field, value, reason| SnakeError::invalid_entry(field, index, value, reason);
        let finite =
            |field: &'static str, point: &[f64; 2]| match point.iter().find(|x| !x.is_finite()) {
                Some(&x) => Err(entry(field, x, "every coordinate must be finite")),
                None => Ok(()),
            };
        match self {
            Self::Circle { center, radius } => {
                finite("world.obstacles[].circle.center", center)?;
                if !(radius.is_finite() && *radius > 0.0) {
                    return Err(entry(
                        "world.obstacles[].circle.radius",
                        *radius,
                        "must be finite and > 0",
                    ));
                }
            }
            Self::Segment { from, to } => {
                finite("world.obstacles[].segment.from", from)?;
                finite("world.obstacles[].segment.to", to)?;
                let length = (to[0] - from[0]).hypot(to[1] - from[1]);
                if length <= 0.0 {
                    return Err(entry(
                        "world.obstacles[].segment.to",
                        length,
                        "a wall must have a length > 0 (`to` differs from `from`)",
                    ));
                }
            }
        }
        Ok(())
    }

    /// The order [`Contacts::new`] sorts by: the left edge of the bounding box first (what
    /// culling needs), then the kind and every coordinate, so that the order is total and
    /// sorting a sorted list changes nothing (the sum of the contact forces keeps its order).
    fn sort_key(&self) -> SortKey {
        let left = self.bounds()[0];
        SortKey(match *self {
            Self::Circle { center, radius } => [left, 0.0, center[0], center[1], radius, 0.0],
            Self::Segment { from, to } => [left, 1.0, from[0], from[1], to[0], to[1]],
        })
    }

    /// The obstacle's bounding box, m.
    fn bounds(&self) -> Bounds {
        match *self {
            Self::Circle { center, radius } => [
                center[0] - radius,
                center[1] - radius,
                center[0] + radius,
                center[1] + radius,
            ],
            Self::Segment { from, to } => [
                from[0].min(to[0]),
                from[1].min(to[1]),
                from[0].max(to[0]),
                from[1].max(to[1]),
            ],
        }
    }

    /// The penetration `δ` of a contact circle of centre `c` and radius `r` into the obstacle,
    /// and the unit normal `n` from the obstacle towards `c`, when `δ > 0`. A centre exactly on
    /// a wall takes the wall's left normal; exactly on a peg's centre, `+x`.
    pub fn penetration<T: Real>(&self, c: Vector2<T>, r: T) -> Option<(T, Vector2<T>)> {
        // The closest point, the reach, and a wall's direction (for a centre on the wall).
        let (closest, reach, wall) = match *self {
            Self::Circle { center, radius } => (
                Vector2::new(T::of(center[0]), T::of(center[1])),
                r + T::of(radius),
                None,
            ),
            Self::Segment { from, to } => {
                let a = Vector2::new(T::of(from[0]), T::of(from[1]));
                let u = Vector2::new(T::of(to[0] - from[0]), T::of(to[1] - from[1]));
                let along = ((c - a).dot(&u) / u.norm_squared()).clamp(T::zero(), T::one());
                (a + u * along, r, Some(u))
            }
        };
        let offset = c - closest;
        let distance = offset.norm();
        let depth = reach - distance;
        if depth <= T::zero() {
            return None;
        }
        let normal = match wall {
            _ if distance > T::zero() => offset / distance,
            Some(u) => Vector2::new(-u.y, u.x) / u.norm(),
            None => Vector2::new(T::one(), T::zero()),
        };
        Some((depth, normal))
    }
}

/// The contact law and the links' contact geometry (module documentation). Every field has a
/// default, chosen for the paper's robot (0.5 kg links 0.2 m long) at the scenario's RK4 step
/// of 1 ms (docs/model.md §12 derives them).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(default, deny_unknown_fields)
)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
pub struct ContactParams {
    /// `k`, N/m^p, `> 0`. Default 10⁶: a 20 N push sinks 0.74 mm (2.5 % of the default
    /// radius), 50 N 1.4 mm.
    pub stiffness: f64,
    /// `p`, `>= 1` (1 linear, 1.5 Hertz's law for a sphere). Default 1.5.
    pub exponent: f64,
    /// `d_c`, s/m, `>= 0`: Hunt and Crossley's dissipation; an impact at `v` m/s rebounds with
    /// the restitution `e ≈ 1 − (2/3) d_c v`. Default 2 (e ≈ 0.87 at 0.1 m/s).
    pub dissipation: f64,
    /// `μ`, `>= 0`: Coulomb friction between link and obstacle. Default 0.2.
    pub friction: f64,
    /// `ε`, m/s, `> 0`: the slip speed over which friction rises to `μ f_n` (`tanh`). Default
    /// 0.05.
    pub smoothing: f64,
    /// `r`, m, `> 0`: the links' half-width, the radius of their contact circles. Default 0.03.
    pub link_radius: f64,
    /// `K`, `>= 2`: contact circles per link, evenly spaced from end to end. Default 5.
    pub points_per_link: usize,
}

impl Default for ContactParams {
    fn default() -> Self {
        Self {
            stiffness: 1e6,
            exponent: 1.5,
            dissipation: 2.0,
            friction: 0.2,
            smoothing: 0.05,
            link_radius: 0.03,
            points_per_link: 5,
        }
    }
}

impl ContactParams {
    /// Checks every field in range; errors name `world.contact.<field>`.
    pub fn validate(&self) -> Result<(), SnakeError> {
        check_positive("world.contact.stiffness", self.stiffness)?;
        if !(self.exponent.is_finite() && self.exponent >= 1.0) {
            return Err(SnakeError::invalid(
                "world.contact.exponent",
                self.exponent,
                "must be finite and >= 1 (1 linear, 1.5 Hertz)",
            ));
        }
        check_non_negative("world.contact.dissipation", self.dissipation)?;
        check_non_negative("world.contact.friction", self.friction)?;
        check_positive("world.contact.smoothing", self.smoothing)?;
        check_positive("world.contact.link_radius", self.link_radius)?;
        if self.points_per_link < 2 {
            return Err(SnakeError::invalid(
                "world.contact.points_per_link",
                self.points_per_link as f64,
                "must be >= 2 (a contact circle at each end of the link)",
            ));
        }
        Ok(())
    }

    /// The normal force `max(0, k δ^p (1 + d_c δ̇))`, N, at penetration `depth` (m, `> 0`)
    /// and penetration rate `rate` (m/s).
    #[inline]
    pub fn normal_force<T: Real>(&self, depth: T, rate: T) -> T {
        let elastic = T::of(self.stiffness) * Real::pow(depth, T::of(self.exponent));
        (elastic * (T::one() + T::of(self.dissipation) * rate)).max(T::zero())
    }

    /// The friction force `−μ f_n tanh(|v_t|/ε) v_t/|v_t|`, N, for the slip `slip` (m/s) under
    /// the normal force `normal_force` (N); zero without slip.
    #[inline]
    pub fn friction_force<T: Real>(&self, normal_force: T, slip: Vector2<T>) -> Vector2<T> {
        let speed = slip.norm();
        let epsilon = T::of(self.smoothing);
        // tanh(s/ε)/s, whose limit at s = 0 is 1/ε: smooth for dual numbers too.
        let per_speed = if speed > T::zero() {
            Real::tanh(speed / epsilon) / speed
        } else {
            T::one() / epsilon
        };
        slip * (-T::of(self.friction) * normal_force * per_speed)
    }
}

/// Checks a world: the contact law `params` and every obstacle; errors name
/// `world.contact.<field>` or `world.obstacles[i]…` (in the order given).
pub fn validate(obstacles: &[Obstacle], params: &ContactParams) -> Result<(), SnakeError> {
    params.validate()?;
    for (i, obstacle) in obstacles.iter().enumerate() {
        obstacle.validate(i)?;
    }
    Ok(())
}

/// One active contact, as [`Contacts::for_each_contact`] reports it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact<T = f64> {
    /// The link touching (0-based, tail first).
    pub link: usize,
    /// The contact point `x` relative to the link's centre of mass, m, global frame.
    pub arm: Vector2<T>,
    /// Unit normal `n`, from the obstacle towards the link.
    pub normal: Vector2<T>,
    /// Penetration `δ`, m, `> 0`.
    pub depth: T,
    /// Normal force `f_n`, N, `>= 0` (the force on the link is `f_n n + friction`).
    pub normal_force: T,
    /// Friction force `f_t` on the link, N, global frame.
    pub friction: Vector2<T>,
}

/// What contact does to the robot at one instant, per link: for results and summaries.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactReport<N: Links> {
    /// The normal force `f_n` summed over each link's contacts, N (`[f64; N]` for a length
    /// fixed at compile time).
    pub normal_force: PerLink<N, f64>,
    /// The deepest penetration over every contact, m (0 without contact).
    pub max_depth: f64,
    /// The number of active contacts.
    pub contacts: usize,
}

/// A world of obstacles with its contact law: the [`LinkForceModel`] of contact. `S` holds the
/// obstacles: a mutable slice or array borrowed (no allocation, for embedded use) or, with an
/// allocator, a `Vec<Obstacle>` owned. Build it with [`Contacts::new`], which validates the
/// obstacles and sorts them in place.
///
/// # Example
/// A straight robot lying across a peg is pushed off it:
/// ```
/// use nalgebra::SVector;
/// use snake_core::{ContactParams, Contacts, Obstacle, RobotParams, snake};
///
/// let mut pegs = [Obstacle::Circle { center: [0.0, -0.048], radius: 0.02 }];
/// let contacts = Contacts::new(&mut pegs, ContactParams::default())?;
/// let robot = <snake!(4)>::new(RobotParams::paper())?;
/// let (q, qd) = (SVector::<f64, 6>::zeros(), SVector::<f64, 6>::zeros());
/// let qdd = robot.forward_dynamics_in(&contacts, &q, &qd, &SVector::zeros())?;
/// assert!(qdd[5] > 0.0 && qdd[4].abs() < 1e-12); // pushed up, not sideways
/// # Ok::<(), snake_core::SnakeError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contacts<S> {
    /// Sorted by the left edge of their bounding boxes.
    obstacles: S,
    /// The widest bounding box, m: how far left of the robot an obstacle may start and reach it.
    widest: f64,
    params: ContactParams,
}

impl<S: AsRef<[Obstacle]> + AsMut<[Obstacle]>> Contacts<S> {
    /// Validates `obstacles` (errors name `world.obstacles[i]` in the order given) and
    /// `params`, then sorts `obstacles` in place by the left edge of their bounding boxes.
    pub fn new(mut obstacles: S, params: ContactParams) -> Result<Self, SnakeError> {
        validate(obstacles.as_ref(), &params)?;
        obstacles
            .as_mut()
            .sort_unstable_by(|a, b| a.sort_key().cmp_total(&b.sort_key()));
        let widest = obstacles
            .as_ref()
            .iter()
            .map(|o| {
                let b = o.bounds();
                b[2] - b[0]
            })
            .fold(0.0, f64::max);
        Ok(Self {
            obstacles,
            widest,
            params,
        })
    }
}

impl<S: AsRef<[Obstacle]>> Contacts<S> {
    /// The obstacles, sorted by the left edge of their bounding boxes.
    pub fn obstacles(&self) -> &[Obstacle] {
        self.obstacles.as_ref()
    }

    /// The contact law.
    pub const fn params(&self) -> &ContactParams {
        &self.params
    }

    /// Calls `visit` with every active contact at the instant `links`.
    pub fn for_each_contact<T: Real, N: Links>(
        &self,
        links: &LinkKinematics<'_, N, T>,
        mut visit: impl FnMut(Contact<T>),
    ) {
        let obstacles = self.obstacles();
        if obstacles.is_empty() {
            return;
        }
        let p = &self.params;
        let r = p.link_radius;
        let l = links.half_length();
        let centres = links.centres();
        // Each link's box: its axis' ends, widened by the contact radius.
        let boxes = links.links().array(|i| {
            let (c, t) = (centres[i], links.tangent(i) * l);
            let (ax, bx) = ((c.x - t.x).to_f64(), (c.x + t.x).to_f64());
            let (ay, by) = ((c.y - t.y).to_f64(), (c.y + t.y).to_f64());
            [
                ax.min(bx) - r,
                ay.min(by) - r,
                ax.max(bx) + r,
                ay.max(by) + r,
            ]
        });
        let robot = boxes.as_ref().iter().fold(
            [
                f64::INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::NEG_INFINITY,
            ],
            |u, b| {
                [
                    u[0].min(b[0]),
                    u[1].min(b[1]),
                    u[2].max(b[2]),
                    u[3].max(b[3]),
                ]
            },
        );
        // Only obstacles whose left edge lies in [robot's left − widest, robot's right] can
        // reach the robot's box.
        let first = obstacles.partition_point(|o| o.bounds()[0] < robot[0] - self.widest);
        let last = obstacles.partition_point(|o| o.bounds()[0] <= robot[2]);
        let k = p.points_per_link;
        let radius = T::of(r);
        let spacing = T::of(2.0 / (k - 1) as f64) * l;
        for obstacle in &obstacles[first..last] {
            let bounds = obstacle.bounds();
            if !overlap(&bounds, &robot) {
                continue;
            }
            for (link, link_box) in boxes.as_ref().iter().enumerate() {
                if !overlap(&bounds, link_box) {
                    continue;
                }
                let tangent = links.tangent(link);
                for j in 0..k {
                    let along = spacing * T::of(j as f64) - l;
                    let centre = centres[link] + tangent * along;
                    let Some((depth, normal)) = obstacle.penetration(centre, radius) else {
                        continue;
                    };
                    let arm = tangent * along - normal * radius;
                    let velocity = links.point_velocity(link, arm);
                    let normal_speed = normal.dot(&velocity);
                    let normal_force = p.normal_force(depth, -normal_speed);
                    let slip = velocity - normal * normal_speed;
                    visit(Contact {
                        link,
                        arm,
                        normal,
                        depth,
                        normal_force,
                        friction: p.friction_force(normal_force, slip),
                    });
                }
            }
        }
    }

    /// The normal force per link, the deepest penetration and the number of contacts at the
    /// instant `links`.
    pub fn report<N: Links>(&self, links: &LinkKinematics<'_, N>) -> ContactReport<N> {
        let mut report = ContactReport::<N> {
            normal_force: links.links().array(|_| 0.0),
            max_depth: 0.0,
            contacts: 0,
        };
        self.for_each_contact(links, |c| {
            report.normal_force[c.link] += c.normal_force;
            report.max_depth = report.max_depth.max(c.depth);
            report.contacts += 1;
        });
        report
    }
}

impl<T: Real, N: Links, S: AsRef<[Obstacle]>> LinkForceModel<N, T> for Contacts<S> {
    fn add_wrenches(&self, links: &LinkKinematics<'_, N, T>, wrenches: &mut LinkWrenches<N, T>) {
        self.for_each_contact(links, |c| {
            wrenches.add_at_point(c.link, c.arm, c.normal * c.normal_force + c.friction);
        });
    }

    #[inline]
    fn acts(&self) -> bool {
        !self.obstacles().is_empty()
    }
}
