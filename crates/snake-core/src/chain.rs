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

use crate::links::Links;
use crate::model::LinkState;
use crate::real::Real;
use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, Matrix2, OMatrix, OVector, U2, Vector2};

/// A pair of link-space vectors as the columns of an `N × 2` matrix (x and y components, or
/// sine and cosine parts): the layout of [`apply_v`], whose inputs are products of whole link
/// vectors (`sin ∘ x`, `cos ∘ θ̇²`); [`LinkPairs`] is the link-by-link layout of `K` and `Kᵀ`.
/// Both sweeps work on the two vectors at once.
pub(crate) type Pair<N, T = f64> = OMatrix<T, N, U2>;

/// Entry `(k, l)` (0-based) of `N L⁻¹`, `N` times the inverse of `tridiag(−1, 2, −1)` of size
/// `N − 1`: the integer `(min(k, l) + 1) (N − max(k, l) − 1)`; zero outside the matrix (`k` or
/// `l` of `−1` or `N − 1`), which lets the sums below run over every neighbour.
fn scaled_laplacian_inverse(n: usize, k: isize, l: isize) -> isize {
    let last = n as isize - 2;
    if k < 0 || l < 0 || k > last || l > last {
        return 0;
    }
    (k.min(l) + 1) * (n as isize - k.max(l) - 1)
}

/// The dense `V = AᵀL⁻¹A`, `N × N`, for the analysis terms only: `V_ij` sums `L⁻¹` over the
/// joints next to links `i` and `j` (`A` has ones at `(i − 1, i)` and `(i, i)`), exactly in
/// integers before the one division by `N`; `O(N²)`.
pub(crate) fn v_matrix<N: Dim>(links: N) -> OMatrix<f64, N, N>
where
    DefaultAllocator: Allocator<N, N>,
{
    let n = links.value();
    OMatrix::<f64, N, N>::from_fn_generic(links, links, |i, j| {
        let (i, j) = (i as isize, j as isize);
        let sum: isize = [i - 1, i]
            .iter()
            .map(|&k| scaled_laplacian_inverse(n, k, j - 1) + scaled_laplacian_inverse(n, k, j))
            .sum();
        sum as f64 / n as f64
    })
}

/// The dense `K = AᵀL⁻¹D`, `N × N`, for the analysis terms only (`D` has `1` at `(j, j)` and
/// `−1` at `(j − 1, j)`); `O(N²)`.
pub(crate) fn k_matrix<N: Dim>(links: N) -> OMatrix<f64, N, N>
where
    DefaultAllocator: Allocator<N, N>,
{
    let n = links.value();
    OMatrix::<f64, N, N>::from_fn_generic(links, links, |i, j| {
        let (i, j) = (i as isize, j as isize);
        let sum: isize = [i - 1, i]
            .iter()
            .map(|&k| scaled_laplacian_inverse(n, k, j) - scaled_laplacian_inverse(n, k, j - 1))
            .sum();
        sum as f64 / n as f64
    })
}

/// `A x` (`N − 1` rows): `(A x)_k = x_k + x_{k+1}`.
#[inline(always)]
fn sum_adjacent<T: Real, N: Links, J: Links>(joints: J, x: &Pair<N, T>) -> Pair<J, T>
where
    DefaultAllocator: Allocator<N, U2> + Allocator<J, U2> + Allocator<U2> + Allocator<U2, U2>,
{
    joints.pair(|k, c| x[(k, c)] + x[(k + 1, c)])
}

/// `Aᵀ y` (`N` rows): `(Aᵀy)_i = y_{i−1} + y_i`.
#[inline(always)]
fn spread_sum<T: Real, N: Links, J: Links>(links: N, y: &Pair<J, T>) -> Pair<N, T>
where
    DefaultAllocator: Allocator<N, U2> + Allocator<J, U2> + Allocator<U2> + Allocator<U2, U2>,
{
    let j = y.nrows();
    links.pair(|i, c| {
        (if i > 0 { y[(i - 1, c)] } else { T::zero() }) + if i < j { y[(i, c)] } else { T::zero() }
    })
}

/// `L⁻¹ y` for `L = tridiag(−1, 2, −1)`, by the Thomas algorithm with tabulated pivots, in
/// place of `y`.
#[inline(always)]
fn solve_laplacian<T: Real, J: Links>(y: Pair<J, T>) -> Pair<J, T>
where
    DefaultAllocator: Allocator<J, U2> + Allocator<U2> + Allocator<U2, U2>,
{
    let joints = y.shape_generic().0;
    let j = joints.value();
    let mut x = y;
    // Forward sweep: z_k = (y_k + z_{k−1}) / pivot_k.
    for k in 0..j {
        for c in 0..2 {
            let previous = if k > 0 { x[(k - 1, c)] } else { T::zero() };
            x[(k, c)] = (x[(k, c)] + previous) * T::of(joints.inverse_pivot(k));
        }
    }
    // Back substitution: x_k = z_k + x_{k+1} / pivot_k.
    for k in (0..j.saturating_sub(1)).rev() {
        for c in 0..2 {
            let next = x[(k + 1, c)] * T::of(joints.inverse_pivot(k));
            x[(k, c)] += next;
        }
    }
    x
}

/// `V x = Aᵀ L⁻¹ A x`, column by column, for `N` links and `J = N − 1` joints.
#[inline(always)]
pub(crate) fn apply_v<T: Real, N: Links, J: Links>(joints: J, x: &Pair<N, T>) -> Pair<N, T>
where
    DefaultAllocator: Allocator<N, U2> + Allocator<J, U2> + Allocator<U2> + Allocator<U2, U2>,
{
    spread_sum(
        x.shape_generic().0,
        &solve_laplacian(sum_adjacent(joints, x)),
    )
}

/// Two link-space vectors stored link by link (`x[i]` holds link `i`'s two components): the
/// layout of [`apply_k`] and [`apply_kt`], whose inputs and outputs are made and used link by
/// link (the friction forces; the link velocities, which the friction law reads link by link),
/// so each link's pair stays in one register. The sweeps are the column sweeps' operations in
/// the same order. `benches/callgrind.sh` counted forward dynamics at `N = 20` 6,848
/// instructions before this layout and 6,425 with it (commit b3b704e and its parent); the
/// Coriolis force's `V`, whose input and output are columns, counted more as pairs.
pub(crate) type LinkPairs<N, T = f64> = <N as Links>::Array<Vector2<T>>;

/// `B₂ᵀ L⁻¹ B₁ x` on link pairs, for the bidiagonal `B₁` (`(B₁x)_k = first(x_k, x_{k+1})`) and
/// `B₂ᵀ` (`(B₂ᵀz)_i = last(z_{i−1}, z_i)`, zero beyond the ends).
#[inline(always)]
fn sweep_pairs<T: Real, N: Links, J: Links>(
    links: N,
    joints: J,
    x: &LinkPairs<N, T>,
    first: impl Fn(Vector2<T>, Vector2<T>) -> Vector2<T>,
    last: impl Fn(Vector2<T>, Vector2<T>) -> Vector2<T>,
) -> LinkPairs<N, T> {
    let j = joints.value();
    let mut z = joints.array(|_| Vector2::<T>::zeros());
    // B₁ x, and the forward sweep z_k = ((B₁x)_k + z_{k−1}) / pivot_k, z_{−1} = 0.
    let mut previous = Vector2::<T>::zeros();
    for k in 0..j {
        previous = (first(x[k], x[k + 1]) + previous) * T::of(joints.inverse_pivot(k));
        z[k] = previous;
    }
    // Back substitution: z_k = z_k + z_{k+1} / pivot_k.
    for k in (0..j.saturating_sub(1)).rev() {
        let next = z[k + 1];
        z[k] += next * T::of(joints.inverse_pivot(k));
    }
    links.array(|i| {
        let before = if i > 0 { z[i - 1] } else { Vector2::zeros() };
        let after = if i < j { z[i] } else { Vector2::zeros() };
        last(before, after)
    })
}

/// `K x = Aᵀ L⁻¹ D x` on link pairs.
#[inline(always)]
pub(crate) fn apply_k<T: Real, N: Links, J: Links>(
    links: N,
    joints: J,
    x: &LinkPairs<N, T>,
) -> LinkPairs<N, T> {
    sweep_pairs(
        links,
        joints,
        x,
        |a, b| a - b,
        |before, after| before + after,
    )
}

/// `Kᵀ x = Dᵀ L⁻¹ A x` on link pairs.
#[inline(always)]
pub(crate) fn apply_kt<T: Real, N: Links, J: Links>(
    links: N,
    joints: J,
    x: &LinkPairs<N, T>,
) -> LinkPairs<N, T> {
    sweep_pairs(
        links,
        joints,
        x,
        |a, b| a + b,
        |before, after| after - before,
    )
}

/// `M_θ x = J x + m l² (sin ∘ V(sin ∘ x) + cos ∘ V(cos ∘ x))`, in place of `x` (which every
/// caller builds for it).
#[inline(always)]
pub(crate) fn apply_link_inertia<T: Real, N: Links, J: Links>(
    joints: J,
    inertia: T,
    ml2: T,
    sin: &OVector<T, N>,
    cos: &OVector<T, N>,
    x: OVector<T, N>,
) -> OVector<T, N>
where
    DefaultAllocator:
        Allocator<N> + Allocator<N, U2> + Allocator<J, U2> + Allocator<U2> + Allocator<U2, U2>,
{
    let links = x.shape_generic().0;
    let v = {
        let (s, c, e) = (N::entries(sin), N::entries(cos), N::entries(&x));
        apply_v(
            joints,
            &links.pair(|i, column| {
                if column == 0 {
                    s[i] * e[i]
                } else {
                    c[i] * e[i]
                }
            }),
        )
    };
    x * inertia + (sin.component_mul(&v.column(0)) + cos.component_mul(&v.column(1))) * ml2
}

/// One joint's row of [`solve_chain`]'s elimination: the inverse pivot `P_k⁻¹`, the reduced
/// right-hand side `z_k` (the joint's force `h_k` once back substitution has run) and the block
/// `B_k = (k, k+1)` beside the diagonal that the row forms for the next.
#[derive(Debug, Clone, Copy, PartialEq)]
struct EliminatedRow<T: Real> {
    pivot_inv: Matrix2<T>,
    z: Vector2<T>,
    coupling: Matrix2<T>,
}

/// `M_θ⁻¹ r` in `O(N)`, one pass: with `U = [S Aᵀ, C Aᵀ]`, `M_θ = J I + m l² U blockdiag(L⁻¹, L⁻¹) Uᵀ`,
/// so `M_θ⁻¹ r = (r − U y)/J` where `(J/(m l²) blockdiag(L, L) + UᵀU) y = Uᵀ r`. Grouping `y`
/// per joint makes that matrix block tridiagonal with 2 × 2 blocks
/// `(2J/(m l²)) I + E_k + E_{k+1}` on the diagonal and `−(J/(m l²)) I + E_{k+1}` beside it,
/// `E_i = (sin θ_i, cos θ_i)ᵀ(sin θ_i, cos θ_i)`; it is symmetric positive definite, so block
/// Gaussian elimination without pivoting is stable. `None` if a pivot block is singular
/// (non-finite input).
#[inline(always)]
fn solve_link_inertia_once<T: Real, N: Links, J: Links>(
    joints: J,
    inertia: T,
    ml2: T,
    sin: &OVector<T, N>,
    cos: &OVector<T, N>,
    r: &OVector<T, N>,
) -> Option<OVector<T, N>>
where
    DefaultAllocator: Allocator<N> + Allocator<U2> + Allocator<U2, U2>,
{
    let j = joints.value();
    let links = r.shape_generic().0;
    let (sin, cos, r) = (N::entries(sin), N::entries(cos), N::entries(r));
    let ratio = inertia / ml2;
    let outer = |i: usize| {
        let (s, c) = (sin[i], cos[i]);
        Matrix2::new(s * s, s * c, s * c, c * c)
    };
    let rhs_at = |k: usize| {
        Vector2::new(
            sin[k] * r[k] + sin[k + 1] * r[k + 1],
            cos[k] * r[k] + cos[k + 1] * r[k + 1],
        )
    };
    // Forward elimination: the inverse pivots P_k⁻¹, the reduced right-hand sides z_k and the
    // blocks B_{k−1} = (k−1, k) beside the diagonal (symmetric, as is the matrix). Each row
    // starts as its own unreduced terms, then is reduced in place: no zeros are written first,
    // which for a long robot were `memset`s of their own (`benches/callgrind.sh --profile
    // forward_dynamics_fixed_n100`).
    let mut pivots_inv =
        joints.array(|k| Matrix2::identity() * (T::of(2.0) * ratio) + outer(k) + outer(k + 1));
    // (Row 0 has no block before it.)
    let couplings = joints.array(|k| match k {
        0 => Matrix2::zeros(),
        _ => Matrix2::identity() * -ratio + outer(k),
    });
    let mut z = joints.array(rhs_at);
    pivots_inv[0] = pivots_inv[0].try_inverse()?;
    for k in 1..j {
        let factor = couplings[k] * pivots_inv[k - 1];
        pivots_inv[k] = (pivots_inv[k] - factor * couplings[k]).try_inverse()?;
        let before = z[k - 1];
        z[k] -= factor * before;
    }
    // Back substitution, in place: y_k = P_k⁻¹ (z_k − B_k y_{k+1}), `B_k` row `k + 1`'s block.
    z[j - 1] = pivots_inv[j - 1] * z[j - 1];
    for k in (0..j - 1).rev() {
        let next = z[k + 1];
        z[k] = pivots_inv[k] * (z[k] - couplings[k + 1] * next);
    }
    let y = z;
    // M_θ⁻¹ r = (r − U y)/J with (U y)_i = sin_i (y_{i−1} + y_i)_x + cos_i (y_{i−1} + y_i)_y.
    Some(links.vector(|i| {
        let mut acc = Vector2::zeros();
        if i > 0 {
            acc += y[i - 1];
        }
        if i < j {
            acc += y[i];
        }
        (r[i] - (sin[i] * acc.x + cos[i] * acc.y)) / inertia
    }))
}

/// `M_θ⁻¹ r` in `O(N)` (see [`solve_link_inertia_once`]). The last step of the Woodbury solve
/// divides by `J`, which is not backward stable when `J ≪ m l²` (a nearly straight chain of
/// nearly point-like links makes `M_θ` ill-conditioned: the relative residual grows like
/// `10⁻¹⁵ N/(J/(m l²))`, about `10⁻⁸` at `N = 20`, `J/(m l²) = 10⁻³`). Below [`Real::REFINE_BELOW`]
/// one step of iterative refinement brings the residual back to rounding level; uniform rods
/// (`J/(m l²) = 1/3`) do not need it and pay nothing. `None` for non-finite input.
#[inline(always)]
pub(crate) fn solve_link_inertia<T: Real, N: Links, J: Links>(
    joints: J,
    inertia: T,
    ml2: T,
    sin: &OVector<T, N>,
    cos: &OVector<T, N>,
    r: &OVector<T, N>,
) -> Option<OVector<T, N>>
where
    DefaultAllocator:
        Allocator<N> + Allocator<N, U2> + Allocator<J, U2> + Allocator<U2> + Allocator<U2, U2>,
{
    let x = solve_link_inertia_once(joints, inertia, ml2, sin, cos, r)?;
    if inertia >= T::of(T::REFINE_BELOW) * ml2 {
        return Some(x);
    }
    let residual = r - apply_link_inertia(joints, inertia, ml2, sin, cos, x.clone());
    Some(x + solve_link_inertia_once(joints, inertia, ml2, sin, cos, &residual)?)
}

/// The accelerations of the chain, each link with its own inertia, in `O(N)`: the
/// Newton–Euler equations of the links with the joints' constraint forces `h_k` as unknowns
/// (docs/model.md §10). Link `i` (mass matrix `M_i`, global frame, and rotational inertia
/// `J_i`) under the force `f_i` and the torque `τ_i`, `+h_i` on its front joint and `−h_{i−1}`
/// on its rear one:
/// `M_i a_i = f_i + h_i − h_{i−1}`, `J_i θ̈_i = τ_i + l n_i·(h_i + h_{i−1})`,
/// and each joint keeps its links together, `a_{k+1} − a_k = l (θ̈_k n_k + θ̈_{k+1} n_{k+1}) −
/// l (θ̇_k² t_k + θ̇_{k+1}² t_{k+1})`. Eliminating `a` and `θ̈` leaves a symmetric positive
/// definite block-tridiagonal system in `h` (2 × 2 blocks `P_k = W_k + W_{k+1} + Q_k + Q_{k+1}`
/// on the diagonal, `−(W_{k+1} − Q_{k+1})` beside it, `W_i = M_i⁻¹`, `Q_i = l² n_i n_iᵀ/J_i`),
/// solved by block elimination without pivoting. `mobility[i]` is `(W_i, 1/J_i)`. Returns
/// `(θ̈, a)`, or `None` if a pivot is singular (non-finite input).
pub(crate) fn solve_chain<T: Real, N: Links, J: Links>(
    joints: J,
    half_length: T,
    links: &LinkState<N, T>,
    mobility: &<N as Links>::Array<(Matrix2<T>, T)>,
    force: &LinkPairs<N, T>,
    torque: &OVector<T, N>,
) -> Option<(OVector<T, N>, LinkPairs<N, T>)>
where
    DefaultAllocator: Allocator<N> + Allocator<U2> + Allocator<U2, U2>,
{
    let l = half_length;
    let (sin, cos, theta_dot) = (&links.sin, &links.cos, &links.theta_dot);
    let normal = |i: usize| Vector2::new(-sin[i], cos[i]);
    // Q_i, the free accelerations W_i f_i, the torques' s_i = l τ_i n_i / J_i and the
    // centripetal e_i = l θ̇_i² t_i of each link.
    let q = |i: usize| {
        let n = normal(i);
        n * n.transpose() * (l * l * mobility[i].1)
    };
    let free = |i: usize| mobility[i].0 * force[i];
    let spin = |i: usize| normal(i) * (l * mobility[i].1 * torque[i]);
    let centripetal = |i: usize| Vector2::new(cos[i], sin[i]) * (l * theta_dot[i] * theta_dot[i]);
    // Joint k's equation −P_k h_k + B_{k−1} h_{k−1} + B_k h_{k+1} = g_k, with
    // g_k = (W_k f_k + s_k − e_k) − (W_{k+1} f_{k+1} − s_{k+1} + e_{k+1}); as P h − B h = −g.
    // Forward elimination row by row as the array is filled (in order of the rows), so that no
    // zeros are written first: a long robot's rows would be a `memset` of their own.
    let j = joints.value();
    let mut singular = false;
    let mut q_next = q(0);
    let mut previous = EliminatedRow {
        pivot_inv: Matrix2::<T>::zeros(),
        z: Vector2::zeros(),
        coupling: Matrix2::zeros(),
    };
    let mut rows = joints.array(|k| {
        let q_k = q_next;
        q_next = q(k + 1);
        let diagonal = mobility[k].0 + mobility[k + 1].0 + q_k + q_next;
        let rhs = -((free(k) + spin(k) - centripetal(k))
            - (free(k + 1) - spin(k + 1) + centripetal(k + 1)));
        let (pivot, z) = if k == 0 {
            (diagonal, rhs)
        } else {
            let factor = previous.coupling * previous.pivot_inv;
            (
                diagonal - factor * previous.coupling,
                rhs + factor * previous.z,
            )
        };
        previous = EliminatedRow {
            pivot_inv: pivot.try_inverse().unwrap_or_else(|| {
                singular = true;
                Matrix2::zeros()
            }),
            z,
            coupling: mobility[k + 1].0 - q_next,
        };
        previous
    });
    if singular {
        return None;
    }
    // Back substitution, in place: h_k = P_k⁻¹ (z_k + B_k h_{k+1}).
    rows[j - 1].z = rows[j - 1].pivot_inv * rows[j - 1].z;
    for k in (0..j - 1).rev() {
        let next = rows[k + 1].z;
        rows[k].z = rows[k].pivot_inv * (rows[k].z + rows[k].coupling * next);
    }
    let h = |i: usize| rows[i].z;
    let ahead = |i: usize| if i < j { h(i) } else { Vector2::zeros() };
    let behind = |i: usize| if i > 0 { h(i - 1) } else { Vector2::zeros() };
    let links = torque.shape_generic().0;
    let theta_ddot =
        links.vector(|i| mobility[i].1 * (torque[i] + normal(i).dot(&(ahead(i) + behind(i))) * l));
    let accelerations = links.array(|i| mobility[i].0 * (force[i] + ahead(i) - behind(i)));
    Some((theta_ddot, accelerations))
}

#[cfg(all(test, feature = "alloc"))]
mod tests {
    use super::*;
    use nalgebra::{Const, DMatrix, Dyn};

    /// `(A, D)`, the `(N−1) × N` matrices of the joint constraints, and `L⁻¹ = (DDᵀ)⁻¹` from a
    /// general inverse.
    fn definitions(n: usize) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        let a = DMatrix::<f64>::from_fn(n - 1, n, |i, j| f64::from(u8::from(j == i || j == i + 1)));
        let d = DMatrix::<f64>::from_fn(n - 1, n, |i, j| match j {
            _ if j == i => 1.0,
            _ if j == i + 1 => -1.0,
            _ => 0.0,
        });
        let laplacian_inverse = (&d * d.transpose()).try_inverse().unwrap();
        (a, d, laplacian_inverse)
    }

    /// The operators of links `links` and joints `joints` apply `V = AᵀL⁻¹A`, `K = AᵀL⁻¹D` and
    /// `Kᵀ` as the definitions do.
    fn operators_agree<N: Links, J: Links>(links: N, joints: J)
    where
        DefaultAllocator: Allocator<N, U2> + Allocator<J, U2> + Allocator<U2> + Allocator<U2, U2>,
    {
        let n = links.value();
        let (a, d, laplacian_inverse) = definitions(n);
        let v = a.transpose() * &laplacian_inverse * &a;
        let k = a.transpose() * &laplacian_inverse * &d;
        let x = DMatrix::<f64>::from_fn(n, 2, |i, c| (1.0 + i as f64 * 0.7 + c as f64).sin());
        let column_pair = Pair::<N>::from_fn_generic(links, U2, |i, c| x[(i, c)]);
        let applied = apply_v(joints, &column_pair);
        let dense = &v * &x;
        for (i, c) in (0..n).flat_map(|i| [(i, 0), (i, 1)]) {
            assert!((applied[(i, c)] - dense[(i, c)]).abs() < 1e-12 * n as f64);
        }
        let pairs: LinkPairs<N> = links.array(|i| Vector2::new(x[(i, 0)], x[(i, 1)]));
        for (applied, dense) in [
            (apply_k(links, joints, &pairs), &k * &x),
            (apply_kt(links, joints, &pairs), k.transpose() * &x),
        ] {
            for i in 0..n {
                assert!((applied[i] - Vector2::new(dense[(i, 0)], dense[(i, 1)])).amax() < 1e-11);
            }
        }
    }

    #[test]
    fn closed_forms_match_the_definitions() {
        fn dense_agrees<const N: usize>() {
            let (a, d, laplacian_inverse) = definitions(N);
            let v = a.transpose() * &laplacian_inverse * &a;
            let k = a.transpose() * &laplacian_inverse * &d;
            assert!(
                (DMatrix::from_column_slice(N, N, v_matrix(Const::<N>).as_slice()) - v).amax()
                    < 1e-12
            );
            assert!(
                (DMatrix::from_column_slice(N, N, k_matrix(Const::<N>).as_slice()) - k).amax()
                    < 1e-12
            );
        }
        dense_agrees::<2>();
        dense_agrees::<4>();
        dense_agrees::<9>();
        dense_agrees::<20>();
        operators_agree(Const::<2>, Const::<1>);
        operators_agree(Const::<4>, Const::<3>);
        operators_agree(Const::<9>, Const::<8>);
        operators_agree(Const::<20>, Const::<19>);
    }

    #[test]
    fn run_time_lengths_apply_the_same_operators() {
        for n in [2, 4, 21, 50, 100, 200] {
            operators_agree(Dyn(n), Dyn(n - 1));
        }
    }

    /// A run-time length is the same arithmetic as the compile-time one: equal to the bit.
    #[test]
    fn run_time_and_compile_time_lengths_agree_to_the_bit() {
        const N: usize = 20;
        let sin = OVector::<f64, Const<N>>::from_fn(|i, _| (0.3 * i as f64).sin());
        let cos = OVector::<f64, Const<N>>::from_fn(|i, _| (0.3 * i as f64).cos());
        let r = OVector::<f64, Const<N>>::from_fn(|i, _| 1.0 - 0.1 * i as f64);
        let to_dyn =
            |v: &OVector<f64, Const<N>>| OVector::<f64, Dyn>::from_column_slice(v.as_slice());
        for inertia in [0.3, 0.01] {
            let fixed =
                solve_link_inertia(Const::<{ N - 1 }>, inertia, 1.0, &sin, &cos, &r).unwrap();
            let run_time = solve_link_inertia(
                Dyn(N - 1),
                inertia,
                1.0,
                &to_dyn(&sin),
                &to_dyn(&cos),
                &to_dyn(&r),
            )
            .unwrap();
            assert_eq!(fixed.as_slice(), run_time.as_slice());
        }
        let pairs: LinkPairs<Const<N>> = core::array::from_fn(|i| Vector2::new(sin[i], r[i]));
        let pairs_dyn: LinkPairs<Dyn> = pairs.to_vec();
        assert_eq!(
            apply_k(Const::<N>, Const::<{ N - 1 }>, &pairs).as_slice(),
            apply_k(Dyn(N), Dyn(N - 1), &pairs_dyn).as_slice()
        );
    }
}
