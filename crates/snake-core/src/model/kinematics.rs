//! Kinematics (paper §II.A): link angles, centres of mass, velocities and their Jacobians.

use super::LinkState;
use super::{Snake, cumsum_columns};
use crate::chain::{apply_kt, k_matrix};
use nalgebra::{SMatrix, SVector, Vector2};

impl<const N: usize, const J: usize, const D: usize> Snake<N, J, D> {
    /// Absolute link angles `θ_i = Σ_{n=i}^{N−1} φ_n + θ_N` (rad, length `N`, tail first) from
    /// `q` (length `N + 2`). Applied to `q̇` it gives the link angular rates.
    pub fn link_angles(&self, q: &SVector<f64, D>) -> SVector<f64, N> {
        let mut theta = SVector::<f64, N>::zeros();
        theta[N - 1] = q[J];
        for i in (0..J).rev() {
            theta[i] = theta[i + 1] + q[i];
        }
        theta
    }

    /// Link centres of mass, m: row `i` is `(x_i, y_i)` of link `i + 1` (tail first). Uses the
    /// closed form `X = −l Kᵀ cos θ + p_x`, `Y = −l Kᵀ sin θ + p_y`.
    pub fn link_positions(&self, q: &SVector<f64, D>) -> SMatrix<f64, N, 2> {
        let ls = self.link_state(q, &SVector::zeros());
        let l = self.params.half_length;
        let offsets = apply_kt::<N, J>(&core::array::from_fn(|i| {
            Vector2::new(ls.cos[i], ls.sin[i])
        }));
        SMatrix::<f64, N, 2>::from_fn(|i, c| offsets[i][c] * -l + q[N + c])
    }

    /// Link centre-of-mass velocities, m/s: row `i` is `(ẋ_i, ẏ_i)` of link `i + 1`.
    pub fn link_velocities(&self, q: &SVector<f64, D>, qd: &SVector<f64, D>) -> SMatrix<f64, N, 2> {
        let ls = self.link_state(q, qd);
        let (vx, vy) = self.link_velocity_components(&ls, qd);
        SMatrix::<f64, N, 2>::from_columns(&[vx, vy])
    }

    /// Position of the tip of the head (the front end of link `N`), m.
    pub fn head_position(&self, q: &SVector<f64, D>) -> Vector2<f64> {
        let cm = self.link_positions(q).row(N - 1).transpose();
        let theta_head = q[J];
        let l = self.params.half_length;
        cm + Vector2::new(libm::cos(theta_head), libm::sin(theta_head)) * l
    }

    /// Jacobians of the link centres of mass with respect to `q`, `(∂x/∂q, ∂y/∂q)`, each
    /// `N × (N + 2)`: row `i` maps `q̇` to link `i + 1`'s CM velocity (paper eq. (16)).
    pub fn link_jacobians(&self, q: &SVector<f64, D>) -> (SMatrix<f64, N, D>, SMatrix<f64, N, D>) {
        let ls = self.link_state(q, &SVector::zeros());
        let l = self.params.half_length;
        let kt = k_matrix::<N>().transpose();
        // In link space ∂X/∂θ = l Kᵀ diag(sin θ), ∂Y/∂θ = −l Kᵀ diag(cos θ); then ·T.
        let jx_theta = cumsum_columns(&SMatrix::<f64, N, N>::from_fn(|i, k| {
            l * kt[(i, k)] * ls.sin[k]
        }));
        let jy_theta = cumsum_columns(&SMatrix::<f64, N, N>::from_fn(|i, k| {
            -l * kt[(i, k)] * ls.cos[k]
        }));
        let mut jx = SMatrix::<f64, N, D>::zeros();
        let mut jy = SMatrix::<f64, N, D>::zeros();
        jx.fixed_columns_mut::<N>(0).copy_from(&jx_theta);
        jy.fixed_columns_mut::<N>(0).copy_from(&jy_theta);
        jx.column_mut(N).fill(1.0);
        jy.column_mut(N + 1).fill(1.0);
        (jx, jy)
    }

    /// Link CM velocities `Ẋ = l Kᵀ (sin θ ∘ θ̇) + ṗ_x`, `Ẏ = −l Kᵀ (cos θ ∘ θ̇) + ṗ_y`.
    pub(super) fn link_velocity_components(
        &self,
        ls: &LinkState<N>,
        qd: &SVector<f64, D>,
    ) -> (SVector<f64, N>, SVector<f64, N>) {
        let l = self.params.half_length;
        let v = apply_kt::<N, J>(&core::array::from_fn(|i| {
            let rate = ls.theta_dot[i];
            Vector2::new(ls.sin[i] * rate, -(ls.cos[i] * rate))
        }));
        (
            SVector::<f64, N>::from_fn(|i, _| v[i].x * l + qd[N]),
            SVector::<f64, N>::from_fn(|i, _| v[i].y * l + qd[N + 1]),
        )
    }
}
