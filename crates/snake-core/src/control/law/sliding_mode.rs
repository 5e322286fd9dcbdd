//! The paper's sliding-mode terms (eq. (44) and (57)): the switching feedback that drives the
//! joint surfaces `s` and the head surface `s_θ` to zero in finite time.

use crate::control::switching::Switching;
use crate::real::Real;
use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, OVector};

/// `γσ(s)`, joint by joint (eq. (44)): `gamma` the switching gains `γ_i` (rad/s²), `surface`
/// the joints' sliding variables `s_i` (rad/s).
#[inline(always)]
pub(crate) fn joint_feedback<T: Real, J: Dim>(
    gamma: &OVector<T, J>,
    switching: &Switching,
    surface: &OVector<T, J>,
) -> OVector<T, J>
where
    DefaultAllocator: Allocator<J>,
{
    gamma.component_mul(&surface.map(|s| switching.apply(s)))
}

/// `γ_θ σ(s_θ)` (eq. (57)): `gamma_theta` the head's switching gain (rad/s²), `surface` the
/// head surface `s_θ` (rad/s).
#[inline(always)]
pub(crate) fn head_feedback<T: Real>(gamma_theta: f64, switching: &Switching, surface: T) -> T {
    T::of(gamma_theta) * switching.apply(surface)
}
