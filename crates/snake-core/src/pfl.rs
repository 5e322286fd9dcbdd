//! Partial feedback linearisation (docs/model.md §3, paper §II.D, eq. (19)–(31)).
//!
//! With `q = [q_a; q_u]`, `q_a = φ` (actuated, `N − 1`) and `q_u = [θ_N, p_x, p_y]`, the torque
//! `ψ = M̄ ϑ − G_au G_uu⁻¹ ĥ_u + ĥ_a` (eq. (26)) makes `q̈_a = ϑ` and `q̈_u = f + g ϑ` on the model
//! it was computed from.
//!
//! The control loop never forms `M̄`. Because `p` decouples (`G_uu = diag(G_θθ, N m, N m)`) and
//! only the `θ_N` row of `G_ua` is non-zero, eq. (26) is a hybrid-dynamics problem in link
//! space: with `ϑ` given, every link's angular acceleration is `θ̈_i = θ̈_N + σ_i`,
//! `σ_i = Σ_{k>=i} ϑ_k`; joint torques cannot turn the whole robot, so the sum of the link-space
//! equations `1ᵀ(M_θ θ̈ + c_θ + F_θ) = 0` fixes `θ̈_N`, and `ψ` is the prefix sum of
//! `M_θ θ̈ + c_θ + F_θ`. With `u = M_θ 1`: `β_k = −Σ_{i<=k} u_i / Σ_i u_i` (= `−G_{θN,k}/G_{θN,θN}`)
//! and `f_θN = −1ᵀ(c_θ + F_θ)/Σ_i u_i`. Every step is `O(N)`.

use crate::chain::apply_link_inertia;
use crate::model::{LinkMotion, LinkState, Snake};
use crate::real::Real;
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

/// The blocks of the mass matrix in the actuated/unactuated split (eq. (22)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassMatrixBlocks<const J: usize, T = f64> {
    /// `G_aa`, `(N − 1) × (N − 1)`.
    pub g_aa: SMatrix<T, J, J>,
    /// `G_au`, `(N − 1) × 3`.
    pub g_au: SMatrix<T, J, 3>,
    /// `G_ua = G_auᵀ`, `3 × (N − 1)`.
    pub g_ua: SMatrix<T, 3, J>,
    /// `G_uu`, `3 × 3`.
    pub g_uu: Matrix3<T>,
}

/// The partially linearised model at one state (eq. (26)–(31)), for the friction of the model
/// it was computed from (the controller's nominal model: the hats of the paper).
#[derive(Debug, Clone, Copy)]
pub struct PartialLinearization<'a, const N: usize, const J: usize, const D: usize, T = f64> {
    model: &'a Snake<N, J, D, T>,
    q: SVector<T, D>,
    links: LinkState<N, T>,
    /// `u = M_θ 1`.
    rotation_inertia: SVector<T, N>,
    /// `c_θ + F_θ`: the link-space bias force.
    link_bias: SVector<T, N>,
    /// The drift `f = −G_uu⁻¹ ĥ_u = [f_θN, f_x, f_y]` (eq. (28)), rad/s², m/s², m/s².
    pub f: Vector3<T>,
    /// `β`, the `θ_N` row of `g = −G_uu⁻¹ G_ua` (eq. (28); the other rows are zero), length
    /// `N − 1`: the head's angular acceleration per unit joint acceleration.
    pub beta: SVector<T, J>,
}

impl<T: Real, const N: usize, const J: usize, const D: usize> PartialLinearization<'_, N, J, D, T> {
    /// Joint torques `ψ = M̄ ϑ + ĥ_a − G_au G_uu⁻¹ ĥ_u` (eq. (26)), N m, for the commanded joint
    /// accelerations `ϑ` (rad/s², length `N − 1`); `O(N)`.
    #[inline(always)]
    pub fn joint_torques(&self, joint_acceleration_command: &SVector<T, J>) -> SVector<T, J> {
        let theta_ddot_head = self.f[0] + self.beta.dot(joint_acceleration_command);
        // θ̈ = θ̈_N 1 + σ with σ_i = Σ_{k>=i} ϑ_k.
        let mut sigma = SVector::<T, N>::zeros();
        for i in (0..J).rev() {
            sigma[i] = sigma[i + 1] + joint_acceleration_command[i];
        }
        let link_torques = self.rotation_inertia * theta_ddot_head
            + apply_link_inertia::<T, N, J>(
                self.model.link_inertia(),
                self.model.ml2(),
                &self.links.sin,
                &self.links.cos,
                &sigma,
            )
            + self.link_bias;
        let mut torques = SVector::<T, J>::zeros();
        let mut running = T::zero();
        for i in 0..J {
            running += link_torques[i];
            torques[i] = running;
        }
        torques
    }

    /// The unactuated accelerations `q̈_u = f + g ϑ` (eq. (27)) that these torques produce on the
    /// model, `[θ̈_N, p̈_x, p̈_y]`.
    pub fn unactuated_acceleration(
        &self,
        joint_acceleration_command: &SVector<T, J>,
    ) -> Vector3<T> {
        self.f
            + Vector3::new(
                self.beta.dot(joint_acceleration_command),
                T::zero(),
                T::zero(),
            )
    }

    /// `ĥ_a − G_au G_uu⁻¹ ĥ_u`, N m: the torques at `ϑ = 0`.
    pub fn torque_offset(&self) -> SVector<T, J> {
        self.joint_torques(&SVector::zeros())
    }

    /// `M̄ = G_aa − G_au G_uu⁻¹ G_ua` (Schur complement, positive definite), `(N − 1) × (N − 1)`.
    /// Built from the mass matrix, `O(N²)`: for analysis; the torque law does not need it.
    pub fn m_bar(&self) -> SMatrix<T, J, J> {
        let g = self.model.mass_matrix(&self.q);
        let coupling = g.fixed_view::<J, 1>(0, J).into_owned();
        g.fixed_view::<J, J>(0, 0) - coupling * coupling.transpose() / g[(J, J)]
    }
}

impl<T: Real, const N: usize, const J: usize, const D: usize> Snake<N, J, D, T> {
    /// The mass matrix split into the blocks of eq. (22).
    pub fn mass_matrix_blocks(&self, q: &SVector<T, D>) -> MassMatrixBlocks<J, T> {
        let g = self.mass_matrix(q);
        MassMatrixBlocks {
            g_aa: g.fixed_view::<J, J>(0, 0).into_owned(),
            g_au: g.fixed_view::<J, 3>(0, J).into_owned(),
            g_ua: g.fixed_view::<3, J>(J, 0).into_owned(),
            g_uu: g.fixed_view::<3, 3>(J, J).into_owned(),
        }
    }

    /// `β = −G_{θN,a} / G_{θN,θN}` (the non-zero row of `g`, eq. (27)), length `N − 1`, in `O(N)`.
    /// The paper assumes `β_i < 0` everywhere (A.II); see the crate docs for where that holds.
    pub fn beta(&self, q: &SVector<T, D>) -> SVector<T, J> {
        let links = self.link_state(q, &SVector::zeros());
        beta_from(&self.rotation_inertia(&links))
    }

    /// The partial feedback linearisation at `(q, q̇)` with this model's friction (eq. (26)–(31)),
    /// `O(N)`.
    pub fn partial_linearization(
        &self,
        q: &SVector<T, D>,
        qd: &SVector<T, D>,
    ) -> PartialLinearization<'_, N, J, D, T> {
        self.partial_linearization_with(&self.link_motion(q, qd), q)
    }

    /// [`Snake::partial_linearization`] from the state's [`LinkMotion`] (computed by this model
    /// or one of the same body).
    #[inline(always)]
    pub(crate) fn partial_linearization_with(
        &self,
        motion: &LinkMotion<N, T>,
        q: &SVector<T, D>,
    ) -> PartialLinearization<'_, N, J, D, T> {
        let rotation_inertia = self.rotation_inertia(&motion.links);
        let (dissipation, planar) = self.link_dissipation(motion);
        let link_bias = motion.coriolis + dissipation;
        PartialLinearization {
            model: self,
            q: *q,
            links: motion.links,
            rotation_inertia,
            link_bias,
            f: Vector3::new(
                -link_bias.sum() / rotation_inertia.sum(),
                -planar[0] / self.total_mass(),
                -planar[1] / self.total_mass(),
            ),
            beta: beta_from(&rotation_inertia),
        }
    }

    /// `u = M_θ 1`.
    fn rotation_inertia(&self, links: &LinkState<N, T>) -> SVector<T, N> {
        apply_link_inertia::<T, N, J>(
            self.link_inertia(),
            self.ml2(),
            &links.sin,
            &links.cos,
            &SVector::repeat(T::one()),
        )
    }
}

/// `β_k = −Σ_{i<=k} u_i / Σ_i u_i`.
fn beta_from<T: Real, const N: usize, const J: usize>(
    rotation_inertia: &SVector<T, N>,
) -> SVector<T, J> {
    let total = rotation_inertia.sum();
    let mut beta = SVector::<T, J>::zeros();
    let mut running = T::zero();
    for k in 0..J {
        running += rotation_inertia[k];
        beta[k] = -running / total;
    }
    beta
}
