//! The model-free PD baseline (Liljebäck et al., *Snake Robots*, 2013; docs/model.md §8): PD
//! joint control of the gait plus an offset, the offset steered proportionally by the heading
//! error of the mean link angle. No model and no compensator state.

use crate::control::controller::Compensator;
use crate::control::guidance::HeadingReference;
use crate::control::path::wrap_angle;
use crate::real::Real;
use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, OVector};

/// The joint offset `φ_o = −k_φ (θ_ref − θ̄)`, `φ̇_o = −k_φ (θ̇_ref − mean θ̇)`, for the mean
/// link angle `θ̄` and its rate (rad, rad/s): a positive offset turns the robot clockwise
/// (`β < 0`, eq. (27)), hence the opposite sign of the heading error.
#[inline(always)]
pub(crate) fn offset<T: Real>(
    heading_gain: f64,
    heading: &HeadingReference<T>,
    mean_angle: T,
    mean_rate: T,
) -> Compensator<T> {
    let heading_gain = T::of(heading_gain);
    Compensator {
        phi_o: -heading_gain * wrap_angle(heading.theta - mean_angle),
        phi_o_dot: -heading_gain * (heading.theta_dot - mean_rate),
    }
}

/// The joint torques `ψ = k_p Φ + k_d Φ̇` (N m) of the joint errors `Φ` (rad) and their rates.
#[inline(always)]
pub(crate) fn torques<T: Real, J: Dim>(
    kp: f64,
    kd: f64,
    error: &OVector<T, J>,
    error_rate: &OVector<T, J>,
) -> OVector<T, J>
where
    DefaultAllocator: Allocator<J>,
{
    error * T::of(kp) + error_rate * T::of(kd)
}
