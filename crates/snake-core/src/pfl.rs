//! Partial feedback linearisation (SPEC §3, paper §II.D, eq. (19)–(31)).
//!
//! With `q = [q_a; q_u]`, `q_a = φ` (actuated, `N − 1`) and `q_u = [θ_N, p_x, p_y]`, the torque
//! `ψ = M̄ ϑ − G_au G_uu⁻¹ ĥ_u + ĥ_a` (eq. (26)) makes `q̈_a = ϑ` and `q̈_u = f + g ϑ` on the model
//! it was computed from. The structure of the metric (`p` decouples, SPEC §2) makes every block
//! operation a rank-one update: `G_uu = diag(G_θθ, N m, N m)` and only the `θ_N` row of `G_ua` is
//! non-zero, so no 3 × 3 inverse is needed.

use crate::model::Snake;
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

/// The blocks of the metric in the actuated/unactuated split (eq. (22)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MetricBlocks<const J: usize> {
    /// `G_aa`, `(N − 1) × (N − 1)`.
    pub g_aa: SMatrix<f64, J, J>,
    /// `G_au`, `(N − 1) × 3`.
    pub g_au: SMatrix<f64, J, 3>,
    /// `G_ua = G_auᵀ`, `3 × (N − 1)`.
    pub g_ua: SMatrix<f64, 3, J>,
    /// `G_uu`, `3 × 3`.
    pub g_uu: Matrix3<f64>,
}

/// The partially linearised model at one state (eq. (26)–(31)), computed from the model whose
/// friction the controller believes in (the hats of the paper).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PartialLinearization<const J: usize> {
    /// `M̄ = G_aa − G_au G_uu⁻¹ G_ua` (Schur complement, positive definite), `(N − 1) × (N − 1)`.
    pub m_bar: SMatrix<f64, J, J>,
    /// The drift `f = −G_uu⁻¹ ĥ_u = [f_θN, f_x, f_y]`, rad/s², m/s², m/s².
    pub f: Vector3<f64>,
    /// `β`, the `θ_N` row of `g = −G_uu⁻¹ G_ua` (the other two rows are zero), length `N − 1`:
    /// the head's angular acceleration per unit joint acceleration.
    pub beta: SVector<f64, J>,
    /// `ĥ_a − G_au G_uu⁻¹ ĥ_u`, N m: the torque at `ϑ = 0`.
    pub torque_offset: SVector<f64, J>,
}

impl<const J: usize> PartialLinearization<J> {
    /// Joint torques `ψ = M̄ ϑ + ĥ_a − G_au G_uu⁻¹ ĥ_u` (eq. (26)), N m, for the commanded joint
    /// accelerations `ϑ` (rad/s², length `N − 1`).
    pub fn joint_torques(&self, vartheta: &SVector<f64, J>) -> SVector<f64, J> {
        self.m_bar * vartheta + self.torque_offset
    }

    /// The unactuated accelerations `q̈_u = f + g ϑ` (eq. (27)) that these torques produce on the
    /// model, `[θ̈_N, p̈_x, p̈_y]`.
    pub fn unactuated_acceleration(&self, vartheta: &SVector<f64, J>) -> Vector3<f64> {
        self.f + Vector3::new(self.beta.dot(vartheta), 0.0, 0.0)
    }
}

impl<const N: usize, const J: usize, const D: usize> Snake<N, J, D> {
    /// The metric split into the blocks of eq. (22).
    pub fn metric_blocks(&self, q: &SVector<f64, D>) -> MetricBlocks<J> {
        let g = self.metric(q);
        MetricBlocks {
            g_aa: g.fixed_view::<J, J>(0, 0).into_owned(),
            g_au: g.fixed_view::<J, 3>(0, J).into_owned(),
            g_ua: g.fixed_view::<3, J>(J, 0).into_owned(),
            g_uu: g.fixed_view::<3, 3>(J, J).into_owned(),
        }
    }

    /// `β = −G_{θN,a} / G_{θN,θN}` (the non-zero row of `g`, eq. (27)), length `N − 1`.
    /// The paper assumes `β_i < 0` everywhere (A.II); see the crate docs for where that holds.
    pub fn beta(&self, q: &SVector<f64, D>) -> SVector<f64, J> {
        let g = self.metric(q);
        SVector::<f64, J>::from_fn(|i, _| -g[(J, i)] / g[(J, J)])
    }

    /// The partial feedback linearisation at `(q, q̇)` with this model's friction (eq. (26)–(31)).
    pub fn partial_linearization(
        &self,
        q: &SVector<f64, D>,
        qd: &SVector<f64, D>,
    ) -> PartialLinearization<J> {
        let g = self.metric(q);
        let h = self.bias_force(q, qd);
        let head_inertia = g[(J, J)];
        let coupling = g.fixed_view::<J, 1>(0, J).into_owned();
        let h_a = h.fixed_rows::<J>(0).into_owned();
        PartialLinearization {
            m_bar: g.fixed_view::<J, J>(0, 0) - coupling * coupling.transpose() / head_inertia,
            f: Vector3::new(-h[J], -h[N], -h[N + 1]).component_div(&Vector3::new(
                head_inertia,
                self.total_mass(),
                self.total_mass(),
            )),
            beta: -coupling / head_inertia,
            torque_offset: h_a - coupling * (h[J] / head_inertia),
        }
    }
}
