//! Kinematics (paper §II.A): link angles, centres of mass, velocities and their Jacobians.

use super::LinkState;
use super::{Snake, cumsum_columns};
use crate::chain::{apply_kt, k_matrix};
use crate::real::Real;
use nalgebra::{Const, SMatrix, SVector, Vector2};

impl<T: Real, const N: usize, const J: usize, const D: usize> Snake<N, J, D, T> {
    /// Absolute link angles `θ_i = Σ_{n=i}^{N−1} φ_n + θ_N` (rad, length `N`, tail first) from
    /// `q` (length `N + 2`). Applied to `q̇` it gives the link angular rates.
    pub fn link_angles(&self, q: &SVector<T, D>) -> SVector<T, N> {
        let mut theta = SVector::<T, N>::zeros();
        theta[N - 1] = q[J];
        for i in (0..J).rev() {
            theta[i] = theta[i + 1] + q[i];
        }
        theta
    }

    /// Link centres of mass, m: row `i` is `(x_i, y_i)` of link `i + 1` (tail first). Uses the
    /// closed form `X = −l Kᵀ cos θ + p_x`, `Y = −l Kᵀ sin θ + p_y`.
    pub fn link_positions(&self, q: &SVector<T, D>) -> SMatrix<T, N, 2> {
        let ls = self.link_state(q, &SVector::zeros());
        let l = self.half_length;
        let offsets = apply_kt(
            Const::<N>,
            Const::<J>,
            &core::array::from_fn(|i| Vector2::new(ls.cos[i], ls.sin[i])),
        );
        SMatrix::<T, N, 2>::from_fn(|i, c| offsets[i][c] * -l + q[N + c])
    }

    /// Each link's centre of mass relative to the robot's, m, tail first: `−l (Kᵀ cos θ,
    /// Kᵀ sin θ)` (the rows of [`Snake::link_positions`] less `p`).
    pub(crate) fn link_offsets(&self, links: &LinkState<Const<N>, T>) -> [Vector2<T>; N] {
        let l = self.half_length;
        apply_kt(
            Const::<N>,
            Const::<J>,
            &core::array::from_fn(|i| Vector2::new(links.cos[i], links.sin[i])),
        )
        .map(|offset| offset * -l)
    }

    /// Link centre-of-mass velocities, m/s: row `i` is `(ẋ_i, ẏ_i)` of link `i + 1`.
    pub fn link_velocities(&self, q: &SVector<T, D>, qd: &SVector<T, D>) -> SMatrix<T, N, 2> {
        let ls = self.link_state(q, qd);
        let (vx, vy) = self.link_velocity_components(&ls, qd);
        SMatrix::<T, N, 2>::from_columns(&[vx, vy])
    }

    /// Position of the tip of the head (the front end of link `N`), m.
    pub fn head_position(&self, q: &SVector<T, D>) -> Vector2<T> {
        let cm = self.link_positions(q).row(N - 1).transpose();
        let theta_head = q[J];
        let l = self.half_length;
        cm + Vector2::new(Real::cos(theta_head), Real::sin(theta_head)) * l
    }

    /// Jacobians of the link centres of mass with respect to `q`, `(∂x/∂q, ∂y/∂q)`, each
    /// `N × (N + 2)`: row `i` maps `q̇` to link `i + 1`'s CM velocity (paper eq. (16)).
    pub fn link_jacobians(&self, q: &SVector<T, D>) -> (SMatrix<T, N, D>, SMatrix<T, N, D>) {
        let ls = self.link_state(q, &SVector::zeros());
        let l = self.half_length;
        let kt = k_matrix::<N>().transpose().map(T::of);
        // In link space ∂X/∂θ = l Kᵀ diag(sin θ), ∂Y/∂θ = −l Kᵀ diag(cos θ); then ·T.
        let jx_theta = cumsum_columns(&SMatrix::<T, N, N>::from_fn(|i, k| {
            l * kt[(i, k)] * ls.sin[k]
        }));
        let jy_theta = cumsum_columns(&SMatrix::<T, N, N>::from_fn(|i, k| {
            -l * kt[(i, k)] * ls.cos[k]
        }));
        let mut jx = SMatrix::<T, N, D>::zeros();
        let mut jy = SMatrix::<T, N, D>::zeros();
        jx.fixed_columns_mut::<N>(0).copy_from(&jx_theta);
        jy.fixed_columns_mut::<N>(0).copy_from(&jy_theta);
        jx.column_mut(N).fill(T::one());
        jy.column_mut(N + 1).fill(T::one());
        (jx, jy)
    }

    /// Link CM velocities `Ẋ = l Kᵀ (sin θ ∘ θ̇) + ṗ_x`, `Ẏ = −l Kᵀ (cos θ ∘ θ̇) + ṗ_y`.
    pub(super) fn link_velocity_components(
        &self,
        ls: &LinkState<Const<N>, T>,
        qd: &SVector<T, D>,
    ) -> (SVector<T, N>, SVector<T, N>) {
        let l = self.half_length;
        let v = apply_kt(
            Const::<N>,
            Const::<J>,
            &core::array::from_fn(|i| {
                let rate = ls.theta_dot[i];
                Vector2::new(ls.sin[i] * rate, -(ls.cos[i] * rate))
            }),
        );
        (
            SVector::<T, N>::from_fn(|i, _| v[i].x * l + qd[N]),
            SVector::<T, N>::from_fn(|i, _| v[i].y * l + qd[N + 1]),
        )
    }
}
