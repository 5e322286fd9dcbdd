//! Where a chain's per-link and per-joint items live: one implementation of every `O(N)` sweep
//! for a length fixed at compile time (nalgebra's [`Const`], items in a stack array: the
//! `no_std`, allocation-free path) and a length chosen at run time ([`Dyn`], items in a heap
//! vector; with the `alloc` feature).
//!
//! The sweeps are written once over a [`Links`] length: indexing, loops to `value()`, and
//! arrays made by [`Links::array`]. A compile-time length compiles to the code of a sweep
//! written for that length (the loop bounds are constants); a run-time length pays the
//! allocation of each scratch array and the loop bounds it reads.

use crate::real::Real;
use core::ops::{Index, IndexMut};
use nalgebra::allocator::Allocator;
use nalgebra::{Const, DefaultAllocator, Dim, OMatrix};

/// A length (of the links, or of the joints) and the storage of one item per index.
pub(crate) trait Links: Dim {
    /// One `E` per index: `[E; N]` for [`Const<N>`], a `Vec<E>` for [`Dyn`].
    type Array<E: Copy>: Clone + Index<usize, Output = E> + IndexMut<usize> + AsRef<[E]>;

    /// The array with `item(i)` at each index `i`, in order.
    fn array<E: Copy>(self, item: impl FnMut(usize) -> E) -> Self::Array<E>;

    /// `1/pivot_k = (k + 1)/(k + 2)`, `k < self.value()`: the inverse pivots of the chain's
    /// Laplacian `L = tridiag(−1, 2, −1)` of this size, the Thomas algorithm's factors (`chain`
    /// module). A compile-time length reads a table built at compile time; a run-time one
    /// divides, to the same `f64`.
    fn inverse_pivot(self, k: usize) -> f64;
}

/// `(k + 1)/(k + 2)`, for every `k` of a compile-time length `J`, built at compile time.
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

impl<const L: usize> Links for Const<L> {
    type Array<E: Copy> = [E; L];

    #[inline(always)]
    fn array<E: Copy>(self, item: impl FnMut(usize) -> E) -> [E; L] {
        core::array::from_fn(item)
    }

    #[inline(always)]
    fn inverse_pivot(self, k: usize) -> f64 {
        LaplacianPivots::<L>::INVERSE[k]
    }
}

#[cfg(feature = "alloc")]
impl Links for nalgebra::Dyn {
    type Array<E: Copy> = alloc::vec::Vec<E>;

    fn array<E: Copy>(self, item: impl FnMut(usize) -> E) -> alloc::vec::Vec<E> {
        (0..self.value()).map(item).collect()
    }

    fn inverse_pivot(self, k: usize) -> f64 {
        (k + 1) as f64 / (k + 2) as f64
    }
}

/// The `R × C` matrix with `entry(i, j)` at each place, filled column by column: nalgebra's
/// `from_fn_generic`, always inlined (in the generic sweeps LLVM kept nalgebra's out of line,
/// about 250 instructions more per control step at `N = 10`).
#[inline(always)]
pub(crate) fn matrix_from_fn<T: Real, R: Dim, C: Dim>(
    rows: R,
    columns: C,
    mut entry: impl FnMut(usize, usize) -> T,
) -> OMatrix<T, R, C>
where
    DefaultAllocator: Allocator<R, C>,
{
    let mut out = OMatrix::<T, R, C>::zeros_generic(rows, columns);
    for j in 0..columns.value() {
        for i in 0..rows.value() {
            out[(i, j)] = entry(i, j);
        }
    }
    out
}
