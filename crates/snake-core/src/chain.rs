//! `O(N)` operators of the chain's closed form (docs/model.md §2), so that no hot-path term needs an
//! `N × N` matrix.
//!
//! With `A` (`1, 1` on each row's diagonal pair) and `D` (`1, −1`), the `(N−1) × N` matrices of
//! the joint constraints, and the tridiagonal `L = DDᵀ = tridiag(−1, 2, −1)`:
//! `V = AᵀL⁻¹A`, `K = AᵀL⁻¹D`. Applying either is two bidiagonal products and one tridiagonal
//! solve (Thomas, with the pivots of `L` known in closed form: `(k + 2)/(k + 1)`). The link-space
//! inertia `M_θ = J I + m l² (S V S + C V C)` is identity plus a structured low-rank term, so
//! `M_θ⁻¹` follows from the Woodbury identity with a block-tridiagonal (2 × 2 blocks) capacitance
//! matrix: one `O(N)` block-Thomas solve.

use nalgebra::{Matrix2, SMatrix, SVector, Vector2};

/// A pair of link-space vectors as the columns of an `N × 2` matrix (x and y components, or
/// sine and cosine parts): every operator below works on both at once.
pub(crate) type Pair<const N: usize> = SMatrix<f64, N, 2>;

/// `1/pivot_k = (k + 1)/(k + 2)`: the inverse pivots of `L = tridiag(−1, 2, −1)`, a table built
/// at compile time.
struct LaplacianPivots<const J: usize>;

impl<const J: usize> LaplacianPivots<J> {
    const INVERSE: [f64; J] = {
        let mut table = [0.0; J];
        let mut k = 0;
        while k < J {
            table[k] = (k + 1) as f64 / (k + 2) as f64;
            k += 1;
        }
        table
    };
}

/// `Aᵀ L⁻¹`, `N × (N − 1)`, with `L⁻¹` in closed form: entry `(i, j)` (1-based) of the inverse of
/// `tridiag(−1, 2, −1)` is `min(i, j) (N − max(i, j)) / N`.
fn at_laplacian_inverse<const N: usize, const J: usize>() -> SMatrix<f64, N, J> {
    let laplacian_inverse = SMatrix::<f64, J, J>::from_fn(|i, j| {
        let (lo, hi) = (i.min(j) + 1, i.max(j) + 1);
        (lo * (N - hi)) as f64 / N as f64
    });
    let a = SMatrix::<f64, J, N>::from_fn(|i, j| if j == i || j == i + 1 { 1.0 } else { 0.0 });
    a.transpose() * laplacian_inverse
}

/// The dense `V = AᵀL⁻¹A`, `N × N` (`O(N³)` to build): for the analysis terms only.
pub(crate) fn v_matrix<const N: usize, const J: usize>() -> SMatrix<f64, N, N> {
    let a = SMatrix::<f64, J, N>::from_fn(|i, j| if j == i || j == i + 1 { 1.0 } else { 0.0 });
    at_laplacian_inverse::<N, J>() * a
}

/// The dense `K = AᵀL⁻¹D`, `N × N` (`O(N³)` to build): for the analysis terms only.
pub(crate) fn k_matrix<const N: usize, const J: usize>() -> SMatrix<f64, N, N> {
    let d = SMatrix::<f64, J, N>::from_fn(|i, j| match j {
        _ if j == i => 1.0,
        _ if j == i + 1 => -1.0,
        _ => 0.0,
    });
    at_laplacian_inverse::<N, J>() * d
}

/// `A x` (`N − 1` rows): `(A x)_k = x_k + x_{k+1}`.
fn sum_adjacent<const N: usize, const J: usize>(x: &Pair<N>) -> Pair<J> {
    Pair::<J>::from_fn(|k, c| x[(k, c)] + x[(k + 1, c)])
}

/// `D x` (`N − 1` rows): `(D x)_k = x_k − x_{k+1}`.
fn difference<const N: usize, const J: usize>(x: &Pair<N>) -> Pair<J> {
    Pair::<J>::from_fn(|k, c| x[(k, c)] - x[(k + 1, c)])
}

/// `Aᵀ y` (`N` rows): `(Aᵀy)_i = y_{i−1} + y_i`.
fn spread_sum<const N: usize, const J: usize>(y: &Pair<J>) -> Pair<N> {
    Pair::<N>::from_fn(
        |i, c| if i > 0 { y[(i - 1, c)] } else { 0.0 } + if i < J { y[(i, c)] } else { 0.0 },
    )
}

/// `Dᵀ y` (`N` rows): `(Dᵀy)_i = y_i − y_{i−1}`.
fn spread_difference<const N: usize, const J: usize>(y: &Pair<J>) -> Pair<N> {
    Pair::<N>::from_fn(
        |i, c| if i < J { y[(i, c)] } else { 0.0 } - if i > 0 { y[(i - 1, c)] } else { 0.0 },
    )
}

/// `L⁻¹ y` for `L = tridiag(−1, 2, −1)`, by the Thomas algorithm with tabulated pivots.
fn solve_laplacian<const J: usize>(y: &Pair<J>) -> Pair<J> {
    let inverse = &LaplacianPivots::<J>::INVERSE;
    let mut x = *y;
    // Forward sweep: z_k = (y_k + z_{k−1}) / pivot_k.
    for k in 0..J {
        for c in 0..2 {
            let previous = if k > 0 { x[(k - 1, c)] } else { 0.0 };
            x[(k, c)] = (x[(k, c)] + previous) * inverse[k];
        }
    }
    // Back substitution: x_k = z_k + x_{k+1} / pivot_k.
    for k in (0..J.saturating_sub(1)).rev() {
        for c in 0..2 {
            x[(k, c)] += x[(k + 1, c)] * inverse[k];
        }
    }
    x
}

/// `V x = Aᵀ L⁻¹ A x`, column by column.
pub(crate) fn apply_v<const N: usize, const J: usize>(x: &Pair<N>) -> Pair<N> {
    spread_sum(&solve_laplacian(&sum_adjacent::<N, J>(x)))
}

/// `K x = Aᵀ L⁻¹ D x`, column by column.
pub(crate) fn apply_k<const N: usize, const J: usize>(x: &Pair<N>) -> Pair<N> {
    spread_sum(&solve_laplacian(&difference::<N, J>(x)))
}

/// `Kᵀ x = Dᵀ L⁻¹ A x`, column by column.
pub(crate) fn apply_kt<const N: usize, const J: usize>(x: &Pair<N>) -> Pair<N> {
    spread_difference(&solve_laplacian(&sum_adjacent::<N, J>(x)))
}

/// `M_θ x = J x + m l² (sin ∘ V(sin ∘ x) + cos ∘ V(cos ∘ x))`.
pub(crate) fn apply_link_inertia<const N: usize, const J: usize>(
    inertia: f64,
    ml2: f64,
    sin: &SVector<f64, N>,
    cos: &SVector<f64, N>,
    x: &SVector<f64, N>,
) -> SVector<f64, N> {
    let v = apply_v::<N, J>(&Pair::<N>::from_columns(&[
        sin.component_mul(x),
        cos.component_mul(x),
    ]));
    x * inertia + (sin.component_mul(&v.column(0)) + cos.component_mul(&v.column(1))) * ml2
}

/// `M_θ⁻¹ r` in `O(N)`, one pass: with `U = [S Aᵀ, C Aᵀ]`, `M_θ = J I + m l² U blockdiag(L⁻¹, L⁻¹) Uᵀ`,
/// so `M_θ⁻¹ r = (r − U y)/J` where `(J/(m l²) blockdiag(L, L) + UᵀU) y = Uᵀ r`. Grouping `y`
/// per joint makes that matrix block tridiagonal with 2 × 2 blocks
/// `(2J/(m l²)) I + E_k + E_{k+1}` on the diagonal and `−(J/(m l²)) I + E_{k+1}` beside it,
/// `E_i = (sin θ_i, cos θ_i)ᵀ(sin θ_i, cos θ_i)`; it is symmetric positive definite, so block
/// Gaussian elimination without pivoting is stable. `None` if a pivot block is singular
/// (non-finite input).
fn solve_link_inertia_once<const N: usize, const J: usize>(
    inertia: f64,
    ml2: f64,
    sin: &SVector<f64, N>,
    cos: &SVector<f64, N>,
    r: &SVector<f64, N>,
) -> Option<SVector<f64, N>> {
    let ratio = inertia / ml2;
    let outer = |i: usize| {
        let (s, c) = (sin[i], cos[i]);
        Matrix2::new(s * s, s * c, s * c, c * c)
    };
    // Forward elimination: pivots P_k and the reduced right-hand sides z_k.
    let mut pivots_inv = [Matrix2::<f64>::zeros(); J];
    let mut z = [Vector2::<f64>::zeros(); J];
    let mut coupling_prev = Matrix2::<f64>::zeros(); // block (k−1, k)
    for k in 0..J {
        let (e_k, e_next) = (outer(k), outer(k + 1));
        let rhs_k = Vector2::new(
            sin[k] * r[k] + sin[k + 1] * r[k + 1],
            cos[k] * r[k] + cos[k + 1] * r[k + 1],
        );
        let mut pivot = Matrix2::identity() * (2.0 * ratio) + e_k + e_next;
        let mut rhs = rhs_k;
        if k > 0 {
            // Block (k, k−1) is the transpose of (k−1, k); both are symmetric here.
            let factor = coupling_prev * pivots_inv[k - 1];
            pivot -= factor * coupling_prev;
            rhs -= factor * z[k - 1];
        }
        pivots_inv[k] = pivot.try_inverse()?;
        z[k] = rhs;
        coupling_prev = Matrix2::identity() * -ratio + e_next;
    }
    // Back substitution: y_k = P_k⁻¹ (z_k − B_k y_{k+1}), B_k the block (k, k+1).
    let mut y = [Vector2::<f64>::zeros(); J];
    for k in (0..J).rev() {
        let mut rhs = z[k];
        if k + 1 < J {
            let coupling = Matrix2::identity() * -ratio + outer(k + 1);
            rhs -= coupling * y[k + 1];
        }
        y[k] = pivots_inv[k] * rhs;
    }
    // M_θ⁻¹ r = (r − U y)/J with (U y)_i = sin_i (y_{i−1} + y_i)_x + cos_i (y_{i−1} + y_i)_y.
    Some(SVector::<f64, N>::from_fn(|i, _| {
        let mut acc = Vector2::zeros();
        if i > 0 {
            acc += y[i - 1];
        }
        if i < J {
            acc += y[i];
        }
        (r[i] - (sin[i] * acc.x + cos[i] * acc.y)) / inertia
    }))
}

/// `J/(m l²)` below which [`solve_link_inertia`] refines its solution.
pub(crate) const REFINE_BELOW: f64 = 0.1;

/// `M_θ⁻¹ r` in `O(N)` (see [`solve_link_inertia_once`]). The last step of the Woodbury solve
/// divides by `J`, which is not backward stable when `J ≪ m l²` (a nearly straight chain of
/// nearly point-like links makes `M_θ` ill-conditioned: the relative residual grows like
/// `10⁻¹⁵ N/(J/(m l²))`, about `10⁻⁸` at `N = 20`, `J/(m l²) = 10⁻³`). Below [`REFINE_BELOW`]
/// one step of iterative refinement brings the residual back to rounding level; uniform rods
/// (`J/(m l²) = 1/3`) do not need it and pay nothing. `None` for non-finite input.
pub(crate) fn solve_link_inertia<const N: usize, const J: usize>(
    inertia: f64,
    ml2: f64,
    sin: &SVector<f64, N>,
    cos: &SVector<f64, N>,
    r: &SVector<f64, N>,
) -> Option<SVector<f64, N>> {
    let x = solve_link_inertia_once::<N, J>(inertia, ml2, sin, cos, r)?;
    if inertia >= REFINE_BELOW * ml2 {
        return Some(x);
    }
    let residual = r - apply_link_inertia::<N, J>(inertia, ml2, sin, cos, &x);
    Some(x + solve_link_inertia_once::<N, J>(inertia, ml2, sin, cos, &residual)?)
}
