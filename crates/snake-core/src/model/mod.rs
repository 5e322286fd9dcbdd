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
use crate::params::RobotParams;
use nalgebra::{SMatrix, SVector, Vector2};

/// A planar snake robot with `N` links, `J = N − 1` joints and `D = N + 2` generalised
/// coordinates. Write the type with [`snake!`](crate::snake): `snake!(4)` is `Snake<4, 3, 6>`.
///
/// The struct is immutable after [`Snake::new`] and holds the validated parameters only: the
/// constant matrices of the closed form (`V = Aᵀ(DDᵀ)⁻¹A`, `K = Aᵀ(DDᵀ)⁻¹D`, docs/model.md §2)
/// are applied by `O(N)` sweeps, and built dense only by the analysis terms that need them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Snake<const N: usize, const J: usize, const D: usize> {
    params: RobotParams,
    /// The ground's law in force units (from `params`' initial ground, or the one set by
    /// [`Snake::with_ground`]).
    law: LinkLaw,
    /// `m l²`, kg m², which every evaluation needs.
    ml2: f64,
}

/// The link-space view of a state: sines, cosines and rates of the absolute link angles, the
/// common intermediate of every model term, so trigonometry runs once per state.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LinkState<const N: usize> {
    pub(crate) sin: SVector<f64, N>,
    pub(crate) cos: SVector<f64, N>,
    pub(crate) theta_dot: SVector<f64, N>,
}

/// The ground-independent link-space terms of one state: the link trigonometry and rates, the
/// link-space Coriolis force `W θ̇²` and the link centre-of-mass velocities. Two models of the
/// same body (link mass and half-length; the ground may differ) share it: the closed loop
/// computes it once per stage for the plant and the controller's nominal model.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LinkMotion<const N: usize> {
    pub(crate) links: LinkState<N>,
    pub(crate) coriolis: SVector<f64, N>,
    pub(crate) vx: SVector<f64, N>,
    pub(crate) vy: SVector<f64, N>,
}

impl<const N: usize, const J: usize, const D: usize> Snake<N, J, D> {
    const SHAPE_OK: () = assert!(
        N >= 2 && J + 1 == N && D == N + 2,
        "Snake<N, J, D> needs N >= 2, J == N - 1 and D == N + 2: write the type as snake!(N)"
    );

    /// Builds the model after validating `params` (and that `params.n_links == N`).
    pub fn new(params: RobotParams) -> Result<Self, SnakeError> {
        let () = Self::SHAPE_OK;
        params.validate()?;
        if params.n_links != N {
            return Err(SnakeError::LinkCountMismatch {
                found: params.n_links,
                expected: N,
            });
        }
        Ok(Self {
            law: params.initial_ground().link_law(params.link_mass),
            ml2: params.link_mass * params.half_length * params.half_length,
            params,
        })
    }

    /// The parameters the model was built with.
    pub const fn params(&self) -> &RobotParams {
        &self.params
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
    pub fn total_mass(&self) -> f64 {
        N as f64 * self.params.link_mass
    }

    pub(crate) fn link_state(&self, q: &SVector<f64, D>, qd: &SVector<f64, D>) -> LinkState<N> {
        let theta = self.link_angles(q);
        let mut sin = SVector::<f64, N>::zeros();
        let mut cos = SVector::<f64, N>::zeros();
        for i in 0..N {
            (sin[i], cos[i]) = libm::sincos(theta[i]);
        }
        LinkState {
            sin,
            cos,
            theta_dot: self.link_angles(qd),
        }
    }

    /// The ground-independent terms of the state `(q, q̇)`.
    pub(crate) fn link_motion(&self, q: &SVector<f64, D>, qd: &SVector<f64, D>) -> LinkMotion<N> {
        let links = self.link_state(q, qd);
        let (vx, vy) = self.link_velocity_components(&links, qd);
        LinkMotion {
            coriolis: self.link_coriolis(&links),
            links,
            vx,
            vy,
        }
    }

    /// `true` when `other`'s `LinkMotion` of a state is this model's (same link mass and
    /// half-length, whatever the ground and the link inertia).
    fn shares_link_motion(&self, other: &Self) -> bool {
        self.params.link_mass == other.params.link_mass
            && self.params.half_length == other.params.half_length
    }

    /// `m l²`, kg m².
    pub(crate) const fn ml2(&self) -> f64 {
        self.ml2
    }
}

/// Assembles a generalised vector `[φ-and-θ_N part; p part]` (length `N + 2`).
pub(crate) fn generalized<const N: usize, const D: usize>(
    angular: &SVector<f64, N>,
    planar: &Vector2<f64>,
) -> SVector<f64, D> {
    let mut out = SVector::<f64, D>::zeros();
    out.fixed_rows_mut::<N>(0).copy_from(angular);
    out.fixed_rows_mut::<2>(N).copy_from(planar);
    out
}

/// `Err(NonFiniteInput)` naming `argument` if any value is NaN or infinite.
pub(crate) fn ensure_finite(argument: &'static str, values: &[f64]) -> Result<(), SnakeError> {
    if values.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(SnakeError::NonFiniteInput { argument })
    }
}

/// `Tᵀ v`: prefix sums, `(Tᵀv)_i = Σ_{k<=i} v_k`; maps link-space forces to `[φ; θ_N]` forces.
pub(crate) fn cumsum<const N: usize>(v: &SVector<f64, N>) -> SVector<f64, N> {
    let mut out = *v;
    for i in 1..N {
        out[i] += out[i - 1];
    }
    out
}

/// `M T`: prefix sums along each row (column `j` is the sum of columns `0..=j`).
pub(crate) fn cumsum_columns<const R: usize, const N: usize>(
    m: &SMatrix<f64, R, N>,
) -> SMatrix<f64, R, N> {
    let mut out = *m;
    for j in 1..N {
        for i in 0..R {
            out[(i, j)] += out[(i, j - 1)];
        }
    }
    out
}

/// `Tᵀ M T` for a symmetric `M`: the congruence that carries a link-space matrix to `[φ; θ_N]`
/// coordinates. The result is made exactly symmetric (rounding in the prefix sums is not).
pub(crate) fn congruence_t<const N: usize>(m: &SMatrix<f64, N, N>) -> SMatrix<f64, N, N> {
    let mut out = cumsum_columns(&cumsum_columns(m).transpose());
    out.fill_upper_triangle_with_lower_triangle();
    out
}
