//! The linear baseline's terms (docs/model.md §8): the paper's structure with linear feedback
//! `k s` in place of each switching term, so that on the nominal model the surfaces decay
//! like `e^{−k t}` instead of reaching zero in finite time.

use crate::real::Real;
use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, OVector};

/// `k_s s`, in place of `γσ(s)`: `joint_gain` `k_s` (1/s), `surface` the joints' sliding
/// variables (rad/s).
#[inline(always)]
pub(crate) fn joint_feedback<T: Real, J: Dim>(
    joint_gain: f64,
    surface: &OVector<T, J>,
) -> OVector<T, J>
where
    DefaultAllocator: Allocator<J>,
{
    surface * T::of(joint_gain)
}

/// `k_θ s_θ`, in place of `γ_θ σ(s_θ)`: `head_gain` `k_θ` (1/s).
#[inline(always)]
pub(crate) fn head_feedback<T: Real>(head_gain: f64, surface: T) -> T {
    T::of(head_gain) * surface
}
