//! Kinematics (paper §II.A): link angles, centres of mass, velocities and their Jacobians.

use super::{LinkState, Model, ModelStorage, cumsum_columns};
use crate::chain::{LinkPairs, apply_kt, k_matrix};
use crate::links::Links;
use crate::real::Real;
use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector, U2, Vector2};

impl<T: Real, N: Links, J: Links, D: Dim> Model<N, J, D, T>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    /// Absolute link angles `θ_i = Σ_{n=i}^{N−1} φ_n + θ_N` (rad, length `N`, tail first) from
    /// `q` (length `N + 2`). Applied to `q̇` it gives the link angular rates.
    ///
    /// # Panics
    /// If `q` does not have `N + 2` entries, which only a run-time-sized model
    /// ([`DynSnake`](crate::DynSnake)) can be given: every term of the state goes through here
    /// (or [`Model::linear_momentum`], which checks too), so a vector of another length stops
    /// with this message rather than read past its end or ignore its tail. The `Result`
    /// methods ([`Model::forward_dynamics`] and those built on it) return
    /// [`SnakeError::LengthMismatch`](crate::SnakeError::LengthMismatch) instead.
    pub fn link_angles(&self, q: &OVector<T, D>) -> OVector<T, N> {
        self.expect_coordinates(q);
        let j = self.joints().value();
        let mut theta = self.link_zeros();
        theta[j] = q[j];
        for i in (0..j).rev() {
            theta[i] = theta[i + 1] + q[i];
        }
        theta
    }

    /// Link centres of mass, m: row `i` is `(x_i, y_i)` of link `i + 1` (tail first). Uses the
    /// closed form `X = −l Kᵀ cos θ + p_x`, `Y = −l Kᵀ sin θ + p_y`.
    pub fn link_positions(&self, q: &OVector<T, D>) -> OMatrix<T, N, U2> {
        let ls = self.link_state(q, &self.coordinate_zeros());
        let l = self.half_length;
        let n = self.n_links();
        let offsets = apply_kt(
            self.links(),
            self.joints(),
            &self.links().array(|i| Vector2::new(ls.cos[i], ls.sin[i])),
        );
        self.links().pair(|i, c| offsets[i][c] * -l + q[n + c])
    }

    /// Each link's centre of mass relative to the robot's, m, tail first: `−l (Kᵀ cos θ,
    /// Kᵀ sin θ)` (the rows of [`Model::link_positions`] less `p`).
    pub(crate) fn link_offsets(&self, links: &LinkState<N, T>) -> LinkPairs<N, T> {
        let l = self.half_length;
        let along = apply_kt(
            self.links(),
            self.joints(),
            &self
                .links()
                .array(|i| Vector2::new(links.cos[i], links.sin[i])),
        );
        self.links().array(|i| along[i] * -l)
    }

    /// Link centre-of-mass velocities, m/s: row `i` is `(ẋ_i, ẏ_i)` of link `i + 1`.
    pub fn link_velocities(&self, q: &OVector<T, D>, qd: &OVector<T, D>) -> OMatrix<T, N, U2> {
        let ls = self.link_state(q, qd);
        let (vx, vy) = self.link_velocity_components(&ls, qd);
        OMatrix::<T, N, U2>::from_columns(&[vx, vy])
    }

    /// Position of the tip of the head (the front end of link `N`), m.
    pub fn head_position(&self, q: &OVector<T, D>) -> Vector2<T> {
        let j = self.joints().value();
        let positions = self.link_positions(q);
        let cm = Vector2::new(positions[(j, 0)], positions[(j, 1)]);
        let theta_head = q[j];
        let l = self.half_length;
        cm + Vector2::new(Real::cos(theta_head), Real::sin(theta_head)) * l
    }

    /// Jacobians of the link centres of mass with respect to `q`, `(∂x/∂q, ∂y/∂q)`, each
    /// `N × (N + 2)`: row `i` maps `q̇` to link `i + 1`'s CM velocity (paper eq. (16)).
    pub fn link_jacobians(&self, q: &OVector<T, D>) -> (OMatrix<T, N, D>, OMatrix<T, N, D>) {
        let ls = self.link_state(q, &self.coordinate_zeros());
        let l = self.half_length;
        let n = self.n_links();
        let kt = k_matrix(self.links()).transpose().map(T::of);
        // In link space ∂X/∂θ = l Kᵀ diag(sin θ), ∂Y/∂θ = −l Kᵀ diag(cos θ); then ·T.
        let jx_theta = cumsum_columns(&OMatrix::<T, N, N>::from_fn_generic(
            self.links(),
            self.links(),
            |i, k| l * kt[(i, k)] * ls.sin[k],
        ));
        let jy_theta = cumsum_columns(&OMatrix::<T, N, N>::from_fn_generic(
            self.links(),
            self.links(),
            |i, k| -l * kt[(i, k)] * ls.cos[k],
        ));
        let mut jx = OMatrix::<T, N, D>::zeros_generic(self.links(), self.coordinates());
        let mut jy = jx.clone();
        jx.columns_generic_mut(0, self.links()).copy_from(&jx_theta);
        jy.columns_generic_mut(0, self.links()).copy_from(&jy_theta);
        jx.column_mut(n).fill(T::one());
        jy.column_mut(n + 1).fill(T::one());
        (jx, jy)
    }

    /// Link CM velocities `Ẋ = l Kᵀ (sin θ ∘ θ̇) + ṗ_x`, `Ẏ = −l Kᵀ (cos θ ∘ θ̇) + ṗ_y`.
    pub(super) fn link_velocity_components(
        &self,
        ls: &LinkState<N, T>,
        qd: &OVector<T, D>,
    ) -> (OVector<T, N>, OVector<T, N>) {
        let l = self.half_length;
        let n = self.n_links();
        let v = apply_kt(
            self.links(),
            self.joints(),
            &self.links().array(|i| {
                let rate = ls.theta_dot[i];
                Vector2::new(ls.sin[i] * rate, -(ls.cos[i] * rate))
            }),
        );
        (
            self.links().vector(|i| v[i].x * l + qd[n]),
            self.links().vector(|i| v[i].y * l + qd[n + 1]),
        )
    }
}
