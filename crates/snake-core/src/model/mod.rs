//! The robot model (docs/model.md §1–§2, paper §II.A–§II.C), by pipeline stage:
//! `kinematics` (link angles, positions, velocities, Jacobians), `dynamics` (the `O(N)` hot
//! path: bias forces, friction, forward and inverse dynamics, energy and momenta) and
//! `analysis` (the mass matrix and its derivatives, Christoffel symbols, the damping matrix:
//! the `O(N²)` and dearer terms, for analysis rather than the control loop).
//!
//! All hot-path quantities are computed in *absolute link angles* `θ` with the closed form of
//! Liljebäck et al. (*Snake Robots*, 2013, ch. 2) and mapped to the paper's coordinates
//! `q = [φ; θ_N; p]` through the constant triangular matrix `T` (`θ = T [φ; θ_N]`). `T` is never
//! multiplied out: `Tᵀ M T` is two passes of prefix sums, `T⁻¹` is a difference. The constant
//! matrices `V` and `K` are applied in `O(N)` (see the `chain` module), so the Coriolis vector, the
//! friction force and forward dynamics are all `O(N)`; only the matrices themselves (the mass
//! matrix, its derivatives, the Christoffel symbols, the damping matrix) cost `O(N²)` and more.
mod analysis;
mod dynamics;
mod kinematics;

use crate::error::SnakeError;
use crate::ground::{Ground, LinkLaw};
use crate::links::Links;
use crate::params::RobotParams;
use crate::real::Real;
use nalgebra::allocator::Allocator;
use nalgebra::{Const, DefaultAllocator, Dim, OMatrix, OVector, Scalar, U1, U2, U3, Vector2};

/// A planar snake robot with `N` links, `J = N − 1` joints and `D = N + 2` generalised
/// coordinates, the three lengths fixed at compile time ([`Const`]: the `no_std`,
/// allocation-free model) or chosen at run time ([`Dyn`](nalgebra::Dyn): [`DynSnake`], any
/// number of links, with the `alloc` feature). Write the fixed type with
/// [`snake!`](crate::snake): `snake!(4)` is [`Snake<4, 3, 6>`](Snake).
///
/// The struct is immutable after [`Model::new`] and holds the validated parameters only: the
/// constant matrices of the closed form (`V = Aᵀ(DDᵀ)⁻¹A`, `K = Aᵀ(DDᵀ)⁻¹D`, docs/model.md §2)
/// are applied by `O(N)` sweeps, and built dense only by the analysis terms that need them.
/// Every term is written once, over the lengths (the `links` module); a fixed length compiles
/// to the code of a model written for it.
///
/// `T` is the scalar every term is computed in ([`Real`]: `f64` by default, `f32`, or a dual
/// number with the `autodiff` feature); the parameters are given in `f64` and converted once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Model<N: Links, J: Links, D: Dim, T = f64> {
    params: RobotParams,
    /// The ground's law in force units (from `params`' initial ground, or the one set by
    /// [`Model::with_ground`]).
    law: LinkLaw<T>,
    /// `m`, kg.
    link_mass: T,
    /// `l`, m.
    half_length: T,
    /// `J`, kg m².
    link_inertia: T,
    /// `m l²`, kg m², which every evaluation needs.
    ml2: T,
    /// `N`, `J = N − 1` and `D = N + 2` (zero-sized when fixed at compile time).
    lengths: (N, J, D),
}

/// The model with its lengths fixed at compile time: `N` links, `J = N − 1`, `D = N + 2`
/// (stable Rust cannot write `N − 1` in a type; [`snake!`](crate::snake) spells it from `N`).
/// Its vectors are `SVector`s (`Copy`, on the stack) and nothing allocates (the repository's
/// `tests/allocations.rs` counts forward dynamics, the control step and the closed-loop RK4 step
/// under a counting allocator).
pub type Snake<const N: usize, const J: usize, const D: usize, T = f64> =
    Model<Const<N>, Const<J>, Const<D>, T>;

/// The model with its number of links chosen at run time (`robot.n_links`, any `N ≥ 2`): the
/// same terms as [`Snake`], computed in heap vectors ([`nalgebra::DVector`]). Needs `alloc`.
///
/// Each call allocates its intermediate vectors, as many whatever the number of links (25 for
/// forward dynamics, 46 for the control step, 247 for a closed-loop RK4 step: the repository's
/// `tests/allocations.rs`), so the program's allocator matters: with the C library's `malloc`,
/// allocation is about 30 % of a closed-loop RK4 step at 20 links (`benches/callgrind.sh
/// --profile closed_loop_rk4_step_dyn_n20`); the Python extension links mimalloc for that
/// reason (`#[global_allocator]`), and a Rust program can do the same.
#[cfg(feature = "alloc")]
pub type DynSnake<T = f64> = Model<nalgebra::Dyn, nalgebra::Dyn, nalgebra::Dyn, T>;

/// Declares [`ModelStorage`] with its bounds once, for the trait and its one implementation.
macro_rules! model_storage {
    ($($bound:path),* $(,)?) => {
        /// The storage every model term needs for lengths `N`, `J`, `D`: one bound for the
        /// impl blocks (nalgebra spells storage as `DefaultAllocator: Allocator<…>`; the fixed
        /// 2- and 3-vectors are listed too, as rustc then prefers these bounds over nalgebra's
        /// impls). Implemented by `DefaultAllocator` for every length nalgebra can store.
        pub trait ModelStorage<N: Dim, J: Dim, D: Dim>: $($bound +)* {}

        impl<N: Dim, J: Dim, D: Dim> ModelStorage<N, J, D> for DefaultAllocator where
            DefaultAllocator: $($bound +)*
        {
        }
    };
}

model_storage!(
    Allocator<N>,
    Allocator<J>,
    Allocator<D>,
    Allocator<N, U2>,
    Allocator<J, U2>,
    Allocator<N, N>,
    Allocator<J, J>,
    Allocator<N, D>,
    Allocator<D, D>,
    Allocator<U1, N>,
    Allocator<U1, J>,
    Allocator<U1, D>,
    Allocator<U2>,
    Allocator<U2, U2>,
    Allocator<U3>,
    Allocator<U3, U3>,
);

/// The link-space view of a state: sines, cosines and rates of the absolute link angles, the
/// common intermediate of every model term, so trigonometry runs once per state.
#[derive(Debug, Clone)]
pub(crate) struct LinkState<N: Dim, T: Scalar = f64>
where
    DefaultAllocator: Allocator<N>,
{
    pub(crate) sin: OVector<T, N>,
    pub(crate) cos: OVector<T, N>,
    pub(crate) theta_dot: OVector<T, N>,
}

impl<T: Scalar + Copy, const N: usize> Copy for LinkState<Const<N>, T> {}

/// The ground-independent link-space terms of one state: the link trigonometry and rates, the
/// link-space Coriolis force `W θ̇²` and the link centre-of-mass velocities. Two models of the
/// same body (link mass and half-length; the ground may differ) share it: the closed loop
/// computes it once per stage for the plant and the controller's nominal model.
#[derive(Debug, Clone)]
pub(crate) struct LinkMotion<N: Dim, T: Scalar = f64>
where
    DefaultAllocator: Allocator<N>,
{
    pub(crate) links: LinkState<N, T>,
    pub(crate) coriolis: OVector<T, N>,
    pub(crate) vx: OVector<T, N>,
    pub(crate) vy: OVector<T, N>,
    /// The robot's centre of mass `p`, m.
    pub(crate) centre: Vector2<T>,
}

impl<T: Scalar + Copy, const N: usize> Copy for LinkMotion<Const<N>, T> {}

impl<T: Real, N: Links, J: Links, D: Dim> Model<N, J, D, T>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    /// Builds the model after validating `params` (and, for lengths fixed at compile time,
    /// that `params.n_links == N`, `J == N − 1` and `D == N + 2`).
    pub fn new(params: RobotParams) -> Result<Self, SnakeError> {
        params.validate()?;
        let n = params.n_links;
        for (fixed, expected) in [
            (N::try_to_usize(), n),
            (J::try_to_usize().map(|j| j + 1), n),
            (D::try_to_usize().map(|d| d.saturating_sub(2)), n),
        ] {
            if let Some(length) = fixed
                && length != expected
            {
                return Err(SnakeError::LinkCountMismatch {
                    found: n,
                    expected: length,
                });
            }
        }
        Ok(Self::from_valid(params))
    }

    /// The model of validated parameters, converted to the scalar.
    pub(crate) fn from_valid(params: RobotParams) -> Self {
        let link_mass = T::of(params.link_mass);
        Self::with_scalars(
            params,
            link_mass,
            T::of(params.link_inertia),
            params.initial_ground().link_law(link_mass),
        )
    }

    /// The model of `params` (validated) with its mass, inertia and ground law given in the
    /// scalar: a dual number's derivative part seeds a parameter derivative.
    pub(crate) fn with_scalars(
        params: RobotParams,
        link_mass: T,
        link_inertia: T,
        law: LinkLaw<T>,
    ) -> Self {
        let half_length = T::of(params.half_length);
        let n = params.n_links;
        Self {
            params,
            law,
            link_mass,
            half_length,
            link_inertia,
            ml2: link_mass * half_length * half_length,
            lengths: (N::from_usize(n), J::from_usize(n - 1), D::from_usize(n + 2)),
        }
    }

    /// The same model computing in `U` (for example an `f32` copy of a validated model, or a
    /// dual-number one for derivatives), its parameters converted from their `f64` values.
    pub fn cast<U: Real>(&self) -> Model<N, J, D, U> {
        Model::from_valid(self.params)
    }

    /// The parameters the model was built with.
    pub const fn params(&self) -> &RobotParams {
        &self.params
    }

    /// The number of links `N`.
    #[inline(always)]
    pub fn n_links(&self) -> usize {
        self.lengths.0.value()
    }

    /// `N`, the length of the link vectors, as nalgebra's dimension (`Const<N>` or `Dyn(N)`):
    /// what sizes a vector of this model, `OVector::zeros_generic(model.links(), U1)`.
    #[inline(always)]
    pub const fn links(&self) -> N {
        self.lengths.0
    }

    /// `J = N − 1`, the length of the joint vectors (torques), as nalgebra's dimension.
    #[inline(always)]
    pub const fn joints(&self) -> J {
        self.lengths.1
    }

    /// `D = N + 2`, the length of `q` and `q̇`, as nalgebra's dimension.
    #[inline(always)]
    pub const fn coordinates(&self) -> D {
        self.lengths.2
    }

    /// The same body on the viscous ground of coefficients `(c_t, c_n)` (N s/m) given in the
    /// scalar: an adaptive controller's estimate. The parameters are kept as they are (they
    /// describe the ground the model was built on).
    pub(crate) fn on_viscous_ground(&self, coefficients: Vector2<T>) -> Self {
        Self {
            law: LinkLaw::Viscous(crate::ground::ViscousLaw {
                ct: coefficients[0],
                cn: coefficients[1],
            }),
            ..*self
        }
    }

    /// The same robot on another viscous ground: a copy with friction `(ct, cn)` replaced.
    pub fn with_friction(&self, friction: crate::params::Friction) -> Result<Self, SnakeError> {
        Self::new(self.params.with_friction(friction))
    }

    /// The same robot on `ground` (validated; errors name `robot.ground.…`).
    pub fn with_ground(&self, ground: Ground) -> Result<Self, SnakeError> {
        Self::new(self.params.with_ground(ground))
    }

    /// The ground the model moves on.
    pub const fn ground(&self) -> Ground {
        self.params.initial_ground()
    }

    /// Total mass `N m`, kg.
    pub fn total_mass(&self) -> T {
        T::of(self.n_links() as f64) * self.link_mass
    }

    /// The zero vector of the links (length `N`).
    #[inline(always)]
    pub(crate) fn link_zeros(&self) -> OVector<T, N> {
        OVector::zeros_generic(self.links(), U1)
    }

    /// The zero vector of the joints (length `N − 1`).
    #[inline(always)]
    pub(crate) fn joint_zeros(&self) -> OVector<T, J> {
        OVector::zeros_generic(self.joints(), U1)
    }

    /// The zero vector of the coordinates (length `N + 2`): `q̇` of the robot at rest.
    #[inline(always)]
    pub(crate) fn coordinate_zeros(&self) -> OVector<T, D> {
        OVector::zeros_generic(self.coordinates(), U1)
    }

    /// Panics unless `v` has `N + 2` entries (a check compiled away for a fixed length).
    #[inline(always)]
    pub(crate) fn expect_coordinates(&self, v: &OVector<T, D>) {
        assert!(
            v.nrows() == self.coordinates().value(),
            "a state vector of a {}-link robot has {} entries, got {}",
            self.n_links(),
            self.coordinates().value(),
            v.nrows()
        );
    }

    pub(crate) fn link_state(&self, q: &OVector<T, D>, qd: &OVector<T, D>) -> LinkState<N, T> {
        let theta = self.link_angles(q);
        let mut sin = self.link_zeros();
        let mut cos = sin.clone();
        for i in 0..self.n_links() {
            (sin[i], cos[i]) = Real::sincos(theta[i]);
        }
        LinkState {
            sin,
            cos,
            theta_dot: self.link_angles(qd),
        }
    }

    /// The ground-independent terms of the state `(q, q̇)`.
    pub(crate) fn link_motion(&self, q: &OVector<T, D>, qd: &OVector<T, D>) -> LinkMotion<N, T> {
        let links = self.link_state(q, qd);
        let (vx, vy) = self.link_velocity_components(&links, qd);
        let n = self.n_links();
        LinkMotion {
            coriolis: self.link_coriolis(&links),
            links,
            vx,
            vy,
            centre: Vector2::new(q[n], q[n + 1]),
        }
    }

    /// `true` when `other`'s `LinkMotion` of a state is this model's (same link mass and
    /// half-length, whatever the ground and the link inertia).
    fn shares_link_motion(&self, other: &Self) -> bool {
        self.link_mass == other.link_mass && self.half_length == other.half_length
    }

    /// `J`, kg m², in the model's scalar.
    pub(crate) const fn link_inertia(&self) -> T {
        self.link_inertia
    }

    /// `m l²`, kg m².
    pub(crate) const fn ml2(&self) -> T {
        self.ml2
    }

    /// `m`, kg, in the model's scalar.
    pub(crate) const fn link_mass(&self) -> T {
        self.link_mass
    }

    /// `l`, m, in the model's scalar.
    pub(crate) const fn half_length(&self) -> T {
        self.half_length
    }

    /// Assembles a generalised vector `[φ-and-θ_N part; p part]` (length `N + 2`).
    pub(crate) fn generalized(
        &self,
        angular: &OVector<T, N>,
        planar: &Vector2<T>,
    ) -> OVector<T, D> {
        let n = self.n_links();
        let mut out = self.coordinate_zeros();
        out.rows_generic_mut(0, self.links()).copy_from(angular);
        out[n] = planar.x;
        out[n + 1] = planar.y;
        out
    }
}

/// `Tᵀ v`: prefix sums, `(Tᵀv)_i = Σ_{k<=i} v_k`; maps link-space forces to `[φ; θ_N]` forces.
pub(crate) fn cumsum<T: Real, N: Dim>(v: &OVector<T, N>) -> OVector<T, N>
where
    DefaultAllocator: Allocator<N>,
{
    let mut out = v.clone();
    for i in 1..out.nrows() {
        let before = out[i - 1];
        out[i] += before;
    }
    out
}

/// `M T`: prefix sums along each row (column `j` is the sum of columns `0..=j`).
pub(crate) fn cumsum_columns<T: Real, R: Dim, N: Dim>(m: &OMatrix<T, R, N>) -> OMatrix<T, R, N>
where
    DefaultAllocator: Allocator<R, N>,
{
    let mut out = m.clone();
    for j in 1..out.ncols() {
        for i in 0..out.nrows() {
            let before = out[(i, j - 1)];
            out[(i, j)] += before;
        }
    }
    out
}

/// `Tᵀ M T` for a symmetric `M`: the congruence that carries a link-space matrix to `[φ; θ_N]`
/// coordinates. The result is made exactly symmetric (rounding in the prefix sums is not).
pub(crate) fn congruence_t<T: Real, N: Dim>(m: &OMatrix<T, N, N>) -> OMatrix<T, N, N>
where
    DefaultAllocator: Allocator<N, N>,
{
    let mut out = cumsum_columns(&cumsum_columns(m).transpose());
    out.fill_upper_triangle_with_lower_triangle();
    out
}
