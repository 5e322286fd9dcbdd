//! The model's door for new physics (docs/model.md §10): what the world does to the links.
//!
//! Forward dynamics takes, beside the joint torques, a [`LinkForceModel`]: anything that puts a
//! *wrench* on each link (a force and a torque, [`LinkWrenches`]) and, optionally, an *added
//! inertia* on each link ([`AddedInertia`]: a force proportional to the link's acceleration,
//! as a fluid's added mass is). Fluids, contacts and a user's own disturbances are such models,
//! and several combine as a tuple `(a, b)`; the robot's ground, the paper's friction, is
//! evaluated by the model itself beside them (the `ground` module), at the paper's cost. Forces are handed in, as Pinocchio's `fext`, rather than switched on as modes: one
//! algorithm serves every world.
//!
//! Conventions: forces are in the global frame, N, acting at each link's centre of mass
//! ([`LinkWrenches::add_at_point`] moves a force applied elsewhere there, adding its moment);
//! torques are about the link's centre of mass, N m, counter-clockwise positive. A model sees
//! the links through [`LinkKinematics`] (their angles, rates, centre-of-mass velocities and,
//! on demand, positions).
//!
//! Cost: a model that adds nothing (or only forces and torques) keeps forward dynamics on its
//! `O(N)` isotropic solve; an added inertia switches it to the general `O(N)` chain solve of
//! the `chain` module (constraint forces by a block-tridiagonal elimination), which accepts any
//! symmetric positive semi-definite translational block per link.

use crate::links::{Links, PerLink};
use crate::model::LinkMotion;
use crate::real::Real;
use nalgebra::allocator::Allocator;
use nalgebra::{Const, DefaultAllocator, DimName, Matrix2, Vector2};

/// A force and a torque on every link: `force[i]` (global frame, N) at link `i + 1`'s centre
/// of mass (tail first) and `torque[i]` (N m) about it. For a fixed number of links `N` the
/// type is `LinkWrenches<Const<N>>` (`force` an array, `torque` an `SVector`).
#[derive(Debug, Clone, PartialEq)]
pub struct LinkWrenches<N: Links, T: Real = f64> {
    /// Force on each link's centre of mass, global frame, N.
    pub force: PerLink<N, Vector2<T>>,
    /// Torque on each link about its centre of mass, N m (counter-clockwise positive).
    pub torque: PerLink<N, T>,
}

impl<T: Real, const N: usize> Copy for LinkWrenches<Const<N>, T> {}

impl<T: Real, N: Links + DimName> LinkWrenches<N, T> {
    /// No force and no torque on any link of a robot of a fixed length. The entries are
    /// negative zeros, the identity of IEEE addition (`−0 + x` is `x` for every `x`, `+0 + x`
    /// is not for `x = −0`), so a model that adds its forces into a fresh buffer gives its own
    /// values to the bit.
    pub fn zeros() -> Self {
        Self::zeros_of(N::name())
    }
}

impl<T: Real, N: Links> LinkWrenches<N, T> {
    /// [`LinkWrenches::zeros`] for `links` links (a length fixed or chosen at run time).
    pub fn zeros_of(links: N) -> Self {
        Self::from_forces(links.array(|_| Vector2::repeat(T::of(-0.0))))
    }

    /// The forces `force` (global frame, N, at each link's centre of mass) and no torque.
    pub fn from_forces(force: PerLink<N, Vector2<T>>) -> Self {
        let links = N::from_usize(force.as_ref().len());
        Self {
            force,
            torque: links.array(|_| T::of(-0.0)),
        }
    }

    /// Adds `force` (global frame, N) at link `link`'s centre of mass (0-based, tail first).
    #[inline]
    pub fn add_at_centre(&mut self, link: usize, force: Vector2<T>) {
        self.force[link] += force;
    }

    /// Adds `force` (global frame, N) applied at the point `arm` (m, global frame) from link
    /// `link`'s centre of mass: the same force at the centre of mass and its moment `arm × force`.
    #[inline]
    pub fn add_at_point(&mut self, link: usize, arm: Vector2<T>, force: Vector2<T>) {
        self.force[link] += force;
        self.torque[link] += arm.x * force.y - arm.y * force.x;
    }

    /// Adds `torque` (N m, counter-clockwise positive) to link `link`.
    #[inline]
    pub fn add_torque(&mut self, link: usize, torque: T) {
        self.torque[link] += torque;
    }

    /// The sum of all the forces, N.
    pub fn total_force(&self) -> Vector2<T> {
        self.force
            .as_ref()
            .iter()
            .fold(Vector2::zeros(), |sum, f| sum + f)
    }

    /// `true` when every entry is finite.
    pub fn is_finite(&self) -> bool {
        self.force
            .as_ref()
            .iter()
            .all(|f| f.x.is_finite() && f.y.is_finite())
            && self.torque.as_ref().iter().all(|t| t.is_finite())
    }
}

/// A link's added inertia: the part of an external force that is proportional to the link's
/// acceleration, moved to the left-hand side of the equations of motion so that they stay
/// solvable. On a link whose centre of mass accelerates at `a` and turns at `θ̈`, it acts as the
/// force `−R(θ) A R(θ)ᵀ a` and the torque `−λ θ̈`, with `A = translational` given in the link
/// frame (first axis along the link, towards the head; second normal to it) and
/// `λ = rotational`. A fluid's added mass in the normal direction `μ_n` (Kelasidi et al. 2016)
/// is `A = diag(0, μ_n)`. Terms of the fluid force that depend on the velocity only (drag, or
/// the rate of change of the added mass's momentum) are wrenches, not added inertia.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AddedInertia<T = f64> {
    /// `A`, kg: symmetric positive semi-definite, in the link frame `(t, n)`.
    pub translational: Matrix2<T>,
    /// `λ`, kg m², `>= 0`.
    pub rotational: T,
}

impl<T: Real> AddedInertia<T> {
    /// No added inertia.
    pub fn zero() -> Self {
        Self {
            translational: Matrix2::zeros(),
            rotational: T::zero(),
        }
    }

    /// Added mass `normal` (kg) across the link only, and rotational added inertia
    /// `rotational` (kg m²): `A = diag(0, normal)`, the underwater snake's model.
    pub fn normal(normal: T, rotational: T) -> Self {
        Self {
            translational: Matrix2::new(T::zero(), T::zero(), T::zero(), normal),
            rotational,
        }
    }

    /// `true` when `A` is symmetric positive semi-definite and `λ >= 0`, every entry finite.
    pub fn is_valid(&self) -> bool {
        let a = &self.translational;
        let finite = a.iter().all(|x| x.is_finite()) && self.rotational.is_finite();
        finite
            && a[(0, 1)] == a[(1, 0)]
            && a[(0, 0)] >= T::zero()
            && a[(1, 1)] >= T::zero()
            && a[(0, 0)] * a[(1, 1)] - a[(0, 1)] * a[(1, 0)] >= T::zero()
            && self.rotational >= T::zero()
    }
}

/// What a [`LinkForceModel`] sees of the robot at one instant: each link's orientation,
/// angular rate and centre-of-mass velocity, and (computed on demand, `O(N)`) the centres of
/// mass themselves.
#[derive(Debug, Clone, Copy)]
pub struct LinkKinematics<'a, N: Links, T: Real = f64> {
    /// `N`.
    links: N,
    sin: &'a [T],
    cos: &'a [T],
    theta_dot: &'a [T],
    vx: &'a [T],
    vy: &'a [T],
    centre: Vector2<T>,
    half_length: T,
}

impl<'a, T: Real, N: Links> LinkKinematics<'a, N, T> {
    pub(crate) fn new(motion: &'a LinkMotion<N, T>, half_length: T) -> Self
    where
        DefaultAllocator: Allocator<N>,
    {
        Self {
            links: motion.vx.shape_generic().0,
            sin: motion.links.sin.as_slice(),
            cos: motion.links.cos.as_slice(),
            theta_dot: motion.links.theta_dot.as_slice(),
            vx: motion.vx.as_slice(),
            vy: motion.vy.as_slice(),
            centre: motion.centre,
            half_length,
        }
    }

    /// The number of links `N`.
    #[inline]
    pub fn n_links(&self) -> usize {
        self.links.value()
    }

    /// Link `link`'s entry of `values` (one per link), indexed within the first `N` so that a
    /// fixed `N` and a loop to it need no bounds check per link.
    #[inline(always)]
    fn at(&self, values: &[T], link: usize) -> T {
        values[..self.links.value()][link]
    }

    /// Half the length of a link `l`, m.
    pub const fn half_length(&self) -> T {
        self.half_length
    }

    /// The robot's centre of mass `p`, m.
    pub const fn robot_centre(&self) -> Vector2<T> {
        self.centre
    }

    /// Unit vector along link `link` (towards the head), `(cos θ_i, sin θ_i)`.
    #[inline]
    pub fn tangent(&self, link: usize) -> Vector2<T> {
        Vector2::new(self.at(self.cos, link), self.at(self.sin, link))
    }

    /// Unit normal of link `link`, `(−sin θ_i, cos θ_i)` (the tangent turned a quarter turn
    /// counter-clockwise).
    #[inline]
    pub fn normal(&self, link: usize) -> Vector2<T> {
        Vector2::new(-self.at(self.sin, link), self.at(self.cos, link))
    }

    /// Angular rate `θ̇_i` of link `link`, rad/s.
    #[inline]
    pub fn angular_velocity(&self, link: usize) -> T {
        self.at(self.theta_dot, link)
    }

    /// Velocity of link `link`'s centre of mass, global frame, m/s.
    #[inline]
    pub fn velocity(&self, link: usize) -> Vector2<T> {
        Vector2::new(self.at(self.vx, link), self.at(self.vy, link))
    }

    /// Velocity of the point `arm` (m, global frame) from link `link`'s centre of mass,
    /// `v_i + θ̇_i × arm`, m/s.
    #[inline]
    pub fn point_velocity(&self, link: usize, arm: Vector2<T>) -> Vector2<T> {
        let w = self.angular_velocity(link);
        self.velocity(link) + Vector2::new(-w * arm.y, w * arm.x)
    }

    /// The links' length `N` (zero-sized when fixed at compile time).
    pub(crate) const fn links(&self) -> N {
        self.links
    }

    /// Every link's centre of mass, m (tail first), `O(N)` (call it once per evaluation): the
    /// chain walked from the tail, each joint `l (t_i + t_{i+1})` from the centre before it,
    /// then shifted so that the mean is the robot's centre of mass.
    pub fn centres(&self) -> PerLink<N, Vector2<T>> {
        let n = self.n_links();
        let mut out = self.links().array(|_| Vector2::zeros());
        for i in 1..n {
            out[i] = out[i - 1] + (self.tangent(i - 1) + self.tangent(i)) * self.half_length;
        }
        let mean = out.as_ref().iter().fold(Vector2::zeros(), |sum, r| sum + r) / T::of(n as f64);
        self.links().array(|i| out[i] - mean + self.centre)
    }
}

/// A producer of link wrenches and added inertia: a ground, a fluid, contacts, a disturbance.
/// Forward dynamics asks it once per evaluation. Implement it for every [`Real`] scalar (as
/// below) and the same model runs in `f32` and gives exact Jacobians in dual numbers.
///
/// # Example
/// A uniform current dragging every link's centre of mass towards the water's velocity:
/// ```
/// use nalgebra::{SVector, Vector2};
/// use snake_core::{LinkForceModel, LinkKinematics, LinkWrenches, Links, Real, RobotParams, snake};
///
/// struct Current {
///     drag: f64,
///     velocity: Vector2<f64>,
/// }
///
/// impl<T: Real, N: Links> LinkForceModel<N, T> for Current {
///     fn add_wrenches(&self, links: &LinkKinematics<'_, N, T>, wrenches: &mut LinkWrenches<N, T>) {
///         let water = self.velocity.map(T::of);
///         for i in 0..links.n_links() {
///             wrenches.add_at_centre(i, (water - links.velocity(i)) * T::of(self.drag));
///         }
///     }
/// }
///
/// let robot = <snake!(4)>::new(RobotParams::paper()).unwrap();
/// let (q, qd) = (SVector::<f64, 6>::zeros(), SVector::<f64, 6>::zeros());
/// let current = Current { drag: 2.0, velocity: Vector2::new(0.1, 0.0) };
/// let qdd = robot.forward_dynamics_in(&current, &q, &qd, &SVector::zeros()).unwrap();
/// // At rest, straight and unactuated, the robot is pushed downstream: 4 × 0.2 N on 2 kg.
/// assert!((qdd[4] - 0.4).abs() < 1e-12 && qdd[5].abs() < 1e-12);
/// ```
pub trait LinkForceModel<N: Links, T: Real = f64> {
    /// Adds this model's wrench on every link at the instant `links` to `wrenches` (never
    /// overwrites: other models have added theirs).
    fn add_wrenches(&self, links: &LinkKinematics<'_, N, T>, wrenches: &mut LinkWrenches<N, T>);

    /// `false` when the model never adds anything (only [`NoLoads`]): forward dynamics then
    /// skips the external terms altogether, so the robot on its ground alone costs what it
    /// cost before the hooks. The default: `true`.
    #[inline(always)]
    fn acts(&self) -> bool {
        true
    }

    /// This model's added inertia on every link, if it has any (the default: none).
    fn added_inertia(
        &self,
        links: &LinkKinematics<'_, N, T>,
    ) -> Option<PerLink<N, AddedInertia<T>>> {
        let _ = links;
        None
    }
}

/// Nothing beyond the robot's own ground.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct NoLoads;

impl<T: Real, N: Links> LinkForceModel<N, T> for NoLoads {
    #[inline(always)]
    fn add_wrenches(&self, _: &LinkKinematics<'_, N, T>, _: &mut LinkWrenches<N, T>) {}

    #[inline(always)]
    fn acts(&self) -> bool {
        false
    }
}

/// Loads given as numbers rather than computed from the state: constant wrenches and an
/// optional constant added inertia, in `f64` and converted to the scalar of the model that asks
/// (so the same loads serve an `f32` model and a dual-number one for exact Jacobians, as
/// constants). What the Python `Robot.forward_dynamics` takes.
#[derive(Debug, Clone, PartialEq)]
pub struct GivenLoads<N: Links> {
    /// The wrench on every link.
    pub wrenches: LinkWrenches<N>,
    /// The added inertia of every link, if any.
    pub added_inertia: Option<PerLink<N, AddedInertia>>,
}

impl<const N: usize> Copy for GivenLoads<Const<N>> {}

impl<T: Real, N: Links> LinkForceModel<N, T> for GivenLoads<N> {
    fn add_wrenches(&self, _: &LinkKinematics<'_, N, T>, wrenches: &mut LinkWrenches<N, T>) {
        for i in 0..self.wrenches.torque.as_ref().len() {
            let f = self.wrenches.force[i];
            wrenches.force[i] += Vector2::new(T::of(f.x), T::of(f.y));
            wrenches.torque[i] += T::of(self.wrenches.torque[i]);
        }
    }

    fn added_inertia(
        &self,
        links: &LinkKinematics<'_, N, T>,
    ) -> Option<PerLink<N, AddedInertia<T>>> {
        self.added_inertia.as_ref().map(|added| {
            links.links().array(|i| AddedInertia {
                translational: added[i].translational.map(T::of),
                rotational: T::of(added[i].rotational),
            })
        })
    }
}

impl<T: Real, N: Links, M: LinkForceModel<N, T> + ?Sized> LinkForceModel<N, T> for &M {
    #[inline(always)]
    fn add_wrenches(&self, links: &LinkKinematics<'_, N, T>, wrenches: &mut LinkWrenches<N, T>) {
        (**self).add_wrenches(links, wrenches);
    }

    #[inline(always)]
    fn acts(&self) -> bool {
        (**self).acts()
    }

    fn added_inertia(
        &self,
        links: &LinkKinematics<'_, N, T>,
    ) -> Option<PerLink<N, AddedInertia<T>>> {
        (**self).added_inertia(links)
    }
}

/// Two models acting together: their wrenches add, and so do their added inertias.
impl<T: Real, N: Links, A: LinkForceModel<N, T>, B: LinkForceModel<N, T>> LinkForceModel<N, T>
    for (A, B)
{
    #[inline(always)]
    fn add_wrenches(&self, links: &LinkKinematics<'_, N, T>, wrenches: &mut LinkWrenches<N, T>) {
        self.0.add_wrenches(links, wrenches);
        self.1.add_wrenches(links, wrenches);
    }

    #[inline(always)]
    fn acts(&self) -> bool {
        self.0.acts() || self.1.acts()
    }

    fn added_inertia(
        &self,
        links: &LinkKinematics<'_, N, T>,
    ) -> Option<PerLink<N, AddedInertia<T>>> {
        match (self.0.added_inertia(links), self.1.added_inertia(links)) {
            (None, None) => None,
            (Some(a), None) | (None, Some(a)) => Some(a),
            (Some(a), Some(b)) => Some(links.links().array(|i| AddedInertia {
                translational: a[i].translational + b[i].translational,
                rotational: a[i].rotational + b[i].rotational,
            })),
        }
    }
}
