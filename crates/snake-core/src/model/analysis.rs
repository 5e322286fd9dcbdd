//! Analysis terms (paper §II.B–C): the mass matrix `G` (the paper's metric) and its derivatives,
//! the Christoffel symbols and the damping matrix. They cost `O(N²)` to `O(N³)` and build the
//! dense chain matrices they need; the dynamics never call them.

use super::{LinkState, Model, ModelStorage, Snake, congruence_t};
use crate::chain::v_matrix;
use crate::error::SnakeError;
use crate::links::Links;
use crate::real::Real;
#[cfg(feature = "alloc")]
use alloc::{vec, vec::Vec};
use nalgebra::{Cholesky, DefaultAllocator, Dim, OMatrix, OVector, SMatrix, SVector, U1};
#[cfg(feature = "alloc")]
use nalgebra::{DMatrix, DVector};

impl<T: Real, N: Links, J: Links, D: Dim> Model<N, J, D, T>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    /// The mass matrix `G(q)` (the paper's Riemannian metric, eq. (6)), `(N + 2) × (N + 2)`, kg m² / kg m / kg:
    /// `blockdiag(Tᵀ M_θ T, N m I₂)` with `M_θ = J I + m l² V ∘ cos(θ_i − θ_j)`.
    /// Symmetric positive definite; depends on the joint angles `φ` only.
    pub fn mass_matrix(&self, q: &OVector<T, D>) -> OMatrix<T, D, D> {
        let ls = self.link_state(q, &self.coordinate_zeros());
        let v = v_matrix(self.links()).map(T::of);
        let g_theta = congruence_t(&self.link_inertia_matrix(&ls, &v));
        let (n, d) = (self.n_links(), self.coordinates());
        let mut g = OMatrix::<T, D, D>::zeros_generic(d, d);
        g.generic_view_mut((0, 0), (self.links(), self.links()))
            .copy_from(&g_theta);
        g[(n, n)] = self.total_mass();
        g[(n + 1, n + 1)] = self.total_mass();
        g
    }

    /// The damping matrix `D(q)` with `F_diss = D(q) q̇`, `(N + 2) × (N + 2)`, symmetric positive
    /// semi-definite: `Σ_i J_iᵀ R_i diag(c_t, c_n) R_iᵀ J_i`. Cost `O(N³)`; for analysis.
    /// On a Coulomb ground (not linear in `q̇`) it is the slope at rest, `∂F_diss/∂q̇` at
    /// `q̇ = 0`, with `c = μ m g/ε` (the mean of the forward and backward slopes for the
    /// directional law).
    pub fn damping_matrix(&self, q: &OVector<T, D>) -> OMatrix<T, D, D> {
        let (jx, jy) = self.link_jacobians(q);
        let theta = self.link_angles(q);
        let (ct, cn) = self.law.slope_at_rest();
        let d = self.coordinates();
        let mut damping = OMatrix::<T, D, D>::zeros_generic(d, d);
        for i in 0..self.n_links() {
            let (s, c) = Real::sincos(theta[i]);
            // R diag(ct, cn) Rᵀ = [[a, b], [b, d]].
            let (a, b, d) = (
                ct * c * c + cn * s * s,
                (ct - cn) * s * c,
                ct * s * s + cn * c * c,
            );
            let (rx, ry) = (jx.row(i), jy.row(i));
            damping += rx.transpose() * (rx * a + ry * b) + ry.transpose() * (rx * b + ry * d);
        }
        damping
    }

    /// `M_θ = J I + m l² V ∘ cos(θ_i − θ_j)`, the inertia in absolute angles.
    fn link_inertia_matrix(&self, ls: &LinkState<N, T>, v: &OMatrix<T, N, N>) -> OMatrix<T, N, N> {
        let ml2 = self.ml2();
        OMatrix::<T, N, N>::from_fn_generic(self.links(), self.links(), |i, j| {
            let cos_ij = ls.cos[i] * ls.cos[j] + ls.sin[i] * ls.sin[j];
            let diagonal = if i == j { self.link_inertia } else { T::zero() };
            diagonal + ml2 * v[(i, j)] * cos_ij
        })
    }

    /// `W = m l² V ∘ sin(θ_i − θ_j)`.
    fn sine_coupling(&self, ls: &LinkState<N, T>, v: &OMatrix<T, N, N>) -> OMatrix<T, N, N> {
        let ml2 = self.ml2();
        OMatrix::<T, N, N>::from_fn_generic(self.links(), self.links(), |i, j| {
            ml2 * v[(i, j)] * (ls.sin[i] * ls.cos[j] - ls.cos[i] * ls.sin[j])
        })
    }
    /// Writes `∂G/∂q^k` into `out[k]` (`out` holds `N + 2` zero matrices): the one
    /// implementation behind [`Snake::mass_matrix_derivatives`] and
    /// [`DynSnake::mass_matrix_derivatives`](crate::DynSnake).
    ///
    /// Only the joint angles enter `G`, so `out[k]` stays zero for `k >= N − 1` (`θ_N`, `p`).
    /// In link space `∂M_ij/∂θ_m = −m l² V_ij sin(θ_i − θ_j)(δ_im − δ_jm)`; with `θ = T q_θ`,
    /// `∂M/∂φ_k` keeps the pairs with exactly one of `i, j` at or behind joint `k`.
    fn write_mass_matrix_derivatives(&self, q: &OVector<T, D>, out: &mut [OMatrix<T, D, D>]) {
        let ls = self.link_state(q, &self.coordinate_zeros());
        let w = self.sine_coupling(&ls, &v_matrix(self.links()).map(T::of));
        let links = self.links();
        for (k, dg) in out.iter_mut().enumerate().take(self.joints().value()) {
            // T_ik = 1 when link i lies at or behind joint k (i <= k, 0-based).
            let dm = OMatrix::<T, N, N>::from_fn_generic(links, links, |i, j| {
                let t_ik = T::of(f64::from(u8::from(i <= k)));
                let t_jk = T::of(f64::from(u8::from(j <= k)));
                -w[(i, j)] * (t_ik - t_jk)
            });
            dg.generic_view_mut((0, 0), (links, links))
                .copy_from(&congruence_t(&dm));
        }
    }

    /// Writes the Christoffel symbols of the first kind into `out` (`N + 2` matrices):
    /// `out[k][(i, j)] = Γ_{ij,k} = ½(∂G_kj/∂q^i + ∂G_ki/∂q^j − ∂G_ij/∂q^k)`.
    fn write_christoffel_first_kind(&self, dg: &[OMatrix<T, D, D>], out: &mut [OMatrix<T, D, D>]) {
        let d = self.coordinates();
        for (k, gamma) in out.iter_mut().enumerate() {
            *gamma = OMatrix::<T, D, D>::from_fn_generic(d, d, |i, j| {
                T::of(0.5) * (dg[i][(k, j)] + dg[j][(k, i)] - dg[k][(i, j)])
            });
        }
    }

    /// Raises the first index of the symbols of the first kind in `symbols` in place (paper
    /// eq. (7), `Γ^k_ij = G^{kl} Γ_{ij,l}`), with the Cholesky factor of `G(q)`.
    fn raise_christoffel_index(
        &self,
        q: &OVector<T, D>,
        symbols: &mut [OMatrix<T, D, D>],
    ) -> Result<(), SnakeError> {
        let chol = Cholesky::new(self.mass_matrix(q)).ok_or(SnakeError::NotPositiveDefinite)?;
        let d = self.coordinates();
        for i in 0..d.value() {
            for j in 0..d.value() {
                let lowered = OVector::<T, D>::from_fn_generic(d, U1, |l, _| symbols[l][(i, j)]);
                let raised = chol.solve(&lowered);
                for (k, gamma) in symbols.iter_mut().enumerate() {
                    gamma[(i, j)] = raised[k];
                }
            }
        }
        Ok(())
    }
}

impl<T: Real, const N: usize, const J: usize, const D: usize> Snake<N, J, D, T> {
    /// Partial derivatives of the mass matrix, `out[k] = ∂G/∂q^k` (each `(N + 2) × (N + 2)`).
    ///
    /// Only the joint angles enter `G`, so `out[k]` is zero for `k >= N − 1` (`θ_N`, `p`).
    /// Cost `O(N³)`: for the Christoffel symbols, not for the control loop.
    pub fn mass_matrix_derivatives(&self, q: &SVector<T, D>) -> [SMatrix<T, D, D>; D] {
        let mut out = [SMatrix::<T, D, D>::zeros(); D];
        self.write_mass_matrix_derivatives(q, &mut out);
        out
    }

    /// Christoffel symbols of the first kind (paper eq. (17)),
    /// `out[k][(i, j)] = Γ_{ij,k} = ½(∂G_kj/∂q^i + ∂G_ki/∂q^j − ∂G_ij/∂q^k)`.
    /// Symmetric in `(i, j)`. Cost `O(N³)` plus `O(N³)` to fill; not needed by the dynamics, which
    /// use [`Snake::coriolis`].
    pub fn christoffel_first_kind(&self, q: &SVector<T, D>) -> [SMatrix<T, D, D>; D] {
        let dg = self.mass_matrix_derivatives(q);
        let mut out = [SMatrix::<T, D, D>::zeros(); D];
        self.write_christoffel_first_kind(&dg, &mut out);
        out
    }

    /// Christoffel symbols of the second kind (paper eq. (7)),
    /// `out[k][(i, j)] = Γ^k_ij = G^{kl} Γ_{ij,l}`.
    pub fn christoffel_second_kind(
        &self,
        q: &SVector<T, D>,
    ) -> Result<[SMatrix<T, D, D>; D], SnakeError> {
        let mut out = self.christoffel_first_kind(q);
        self.raise_christoffel_index(q, &mut out)?;
        Ok(out)
    }
}

#[cfg(feature = "alloc")]
impl<T: Real> crate::DynSnake<T> {
    /// [`Snake::mass_matrix_derivatives`] for a robot sized at run time: `N + 2` matrices.
    pub fn mass_matrix_derivatives(&self, q: &DVector<T>) -> Vec<DMatrix<T>> {
        let d = self.coordinates().value();
        let mut out = vec![DMatrix::<T>::zeros(d, d); d];
        self.write_mass_matrix_derivatives(q, &mut out);
        out
    }

    /// [`Snake::christoffel_first_kind`] for a robot sized at run time.
    pub fn christoffel_first_kind(&self, q: &DVector<T>) -> Vec<DMatrix<T>> {
        let dg = self.mass_matrix_derivatives(q);
        let mut out = dg.clone();
        self.write_christoffel_first_kind(&dg, &mut out);
        out
    }

    /// [`Snake::christoffel_second_kind`] for a robot sized at run time.
    pub fn christoffel_second_kind(&self, q: &DVector<T>) -> Result<Vec<DMatrix<T>>, SnakeError> {
        let mut out = self.christoffel_first_kind(q);
        self.raise_christoffel_index(q, &mut out)?;
        Ok(out)
    }
}
