//! Where a chain's per-link and per-joint items live: one implementation of every `O(N)` sweep
//! for a length fixed at compile time (nalgebra's [`Const`], items in a stack array: the
//! `no_std`, allocation-free path) and a length chosen at run time ([`Dyn`], items in a heap
//! vector; with the `alloc` feature).
//!
//! [`Dyn`]: nalgebra::Dyn
//!
//! The sweeps are written once over a [`Links`] length: indexing, loops to `value()`, and
//! arrays made by [`Links::array`]. A compile-time length compiles to the code of a sweep
//! written for that length (the loop bounds are constants); a run-time length pays the
//! allocation of each scratch array and the loop bounds it reads.

use crate::real::Real;
use core::fmt::Debug;
use core::ops::{Index, IndexMut};
use nalgebra::allocator::Allocator;
use nalgebra::{Const, DefaultAllocator, Dim, OMatrix, OVector, SMatrix, SVector, U2};

/// A length (of the links, or of the joints) and the storage of one item per index:
/// implemented by nalgebra's [`Const<N>`] (a stack array) and, with `alloc`, [`Dyn`](nalgebra::Dyn) (a heap
/// vector). Vectors of numbers inside the model are nalgebra's `OVector<T, N>` of the same
/// length; what a user's code sees ([`PerLink`]) needs no allocator bounds.
pub trait Links: Dim {
    /// One `E` per index: `[E; N]` for [`Const<N>`], a `Vec<E>` for [`Dyn`](nalgebra::Dyn).
    type Array<E: Copy + PartialEq + Debug>: Clone
        + Debug
        + PartialEq
        + Index<usize, Output = E>
        + IndexMut<usize>
        + AsRef<[E]>;

    /// The array with `item(i)` at each index `i`, in order.
    fn array<E: Copy + PartialEq + Debug>(self, item: impl FnMut(usize) -> E) -> Self::Array<E>;

    /// The vector with `item(i)` at each index `i`. A short fixed length fills a zero vector
    /// in a loop, which LLVM unrolls (dropping the zeros) where it leaves nalgebra's `from_fn`
    /// out of line; a longer one (see `UNROLLED_FILL`) uses nalgebra's.
    fn vector<T: Real>(self, item: impl FnMut(usize) -> T) -> OVector<T, Self>
    where
        DefaultAllocator: Allocator<Self>;

    /// The `self × 2` matrix with `entry(i, c)` at each place: two link vectors side by side.
    fn pair<T: Real>(self, entry: impl FnMut(usize, usize) -> T) -> OMatrix<T, Self, U2>
    where
        DefaultAllocator: Allocator<Self, U2>;

    /// What [`Links::entries`] returns: `[T; N]` for [`Const<N>`], `[T]` for
    /// [`Dyn`](nalgebra::Dyn).
    type Entries<T: Real>: ?Sized + Index<usize, Output = T>;

    /// A vector's entries, to index in a sweep: a fixed length's array, a run-time length's
    /// slice. A slice's index is one bounds check, where nalgebra's index of a run-time-sized
    /// vector also tests its shape (`benches/callgrind.sh`: run-time forward dynamics counts
    /// 4 % fewer instructions at `N = 20`, 6 % fewer at `N = 100`). A fixed length keeps its
    /// array type: the same sweeps over a slice of it counted more (742 more instructions of
    /// forward dynamics at `N = 20`).
    fn entries<T: Real>(v: &OVector<T, Self>) -> &Self::Entries<T>
    where
        DefaultAllocator: Allocator<Self>;

    /// `1/pivot_k = (k + 1)/(k + 2)`, `k < self.value()`: the inverse pivots of the chain's
    /// Laplacian `L = tridiag(−1, 2, −1)` of this size, the Thomas algorithm's factors (`chain`
    /// module). A compile-time length reads a table built at compile time; a run-time one
    /// divides, to the same `f64`.
    fn inverse_pivot(self, k: usize) -> f64;
}

/// The longest fixed length whose vectors are filled by an unrolled loop rather than nalgebra's
/// `from_fn` (`benches/callgrind.sh`: the loop saves 40 to 120 instructions of forward dynamics
/// at `N = 4` and `10` and costs 1,000 at `N = 20`, where it is not unrolled).
const UNROLLED_FILL: usize = 12;

/// One `E` per link of a robot of `N` links (`[E; N]` for a fixed `N`): the link forces'
/// storage, for example.
pub type PerLink<N, E> = <N as Links>::Array<E>;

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
    type Array<E: Copy + PartialEq + Debug> = [E; L];
    type Entries<T: Real> = [T; L];

    #[inline(always)]
    fn entries<T: Real>(v: &OVector<T, Self>) -> &[T; L] {
        &v.data.0[0]
    }

    #[inline(always)]
    fn array<E: Copy + PartialEq + Debug>(self, item: impl FnMut(usize) -> E) -> [E; L] {
        core::array::from_fn(item)
    }

    #[inline(always)]
    fn vector<T: Real>(self, mut item: impl FnMut(usize) -> T) -> OVector<T, Self> {
        if L > UNROLLED_FILL {
            return SVector::<T, L>::from_fn(|i, _| item(i));
        }
        let mut out = SVector::<T, L>::zeros();
        for (i, x) in out.iter_mut().enumerate() {
            *x = item(i);
        }
        out
    }

    #[inline(always)]
    fn pair<T: Real>(self, entry: impl FnMut(usize, usize) -> T) -> OMatrix<T, Self, U2> {
        let mut entry = entry;
        if L > UNROLLED_FILL {
            return SMatrix::<T, L, 2>::from_fn(entry);
        }
        let mut out = SMatrix::<T, L, 2>::zeros();
        for c in 0..2 {
            for i in 0..L {
                out[(i, c)] = entry(i, c);
            }
        }
        out
    }

    #[inline(always)]
    fn inverse_pivot(self, k: usize) -> f64 {
        LaplacianPivots::<L>::INVERSE[k]
    }
}

#[cfg(feature = "alloc")]
impl Links for nalgebra::Dyn {
    type Array<E: Copy + PartialEq + Debug> = alloc::vec::Vec<E>;
    type Entries<T: Real> = [T];

    fn entries<T: Real>(v: &OVector<T, Self>) -> &[T] {
        v.as_slice()
    }

    fn array<E: Copy + PartialEq + Debug>(
        self,
        item: impl FnMut(usize) -> E,
    ) -> alloc::vec::Vec<E> {
        (0..self.value()).map(item).collect()
    }

    fn vector<T: Real>(self, mut item: impl FnMut(usize) -> T) -> OVector<T, Self> {
        nalgebra::DVector::from_fn(self.value(), |i, _| item(i))
    }

    fn pair<T: Real>(self, entry: impl FnMut(usize, usize) -> T) -> OMatrix<T, Self, U2> {
        OMatrix::<T, Self, U2>::from_fn_generic(self, U2, entry)
    }

    fn inverse_pivot(self, k: usize) -> f64 {
        // Through `i64`: x86-64 converts a signed integer in one instruction and an unsigned
        // one in several; the values (below 2⁵³) are the same.
        let k = k as i64;
        (k + 1) as f64 / (k + 2) as f64
    }
}

/// `Σ_i v_i`, added in index order from zero: nalgebra's `sum` (the same additions, the same
/// bits), over the contiguous slice rather than nalgebra's strided iterator, which a long
/// fixed or run-time length does not optimise (`benches/callgrind.sh --profile
/// control_step_fixed_n100`: about 12 instructions an entry).
#[inline(always)]
pub(crate) fn sum<T: Real, R: Dim>(v: &OVector<T, R>) -> T
where
    DefaultAllocator: Allocator<R>,
{
    v.as_slice().iter().fold(T::zero(), |total, &x| total + x)
}

#[cfg(test)]
mod tests {
    use super::sum;
    use nalgebra::SVector;

    /// `sum` is nalgebra's `sum` to the bit: the same additions from `+0`, in index order,
    /// whatever the magnitudes (a reordering would round differently) and signs of zero.
    #[test]
    fn sum_adds_in_nalgebras_order() {
        let cases = [
            SVector::<f64, 5>::new(1e16, 1.0, -1e16, 1.0, 0.5),
            SVector::<f64, 5>::new(-0.0, -0.0, -0.0, -0.0, -0.0),
            SVector::<f64, 5>::new(0.1, 0.2, 0.3, -0.6, 1e-17),
        ];
        for v in cases {
            assert_eq!(sum(&v).to_bits(), v.sum().to_bits(), "{v:?}");
        }
        // The first case rounds: in index order 1e16 + 1 is 1e16, so the total is 1.5, where
        // the exact sum is 2.5.
        assert_eq!(sum(&cases[0]), 1.5);
    }
}
