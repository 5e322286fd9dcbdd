//! What the policy sees: the observation of a learning environment and its flat layout.

use super::EnvironmentOf;
use crate::control::path::wrap_angle;
use crate::links::Links;
use crate::loads::LinkForceModel;
use crate::model::ModelStorage;
use core::f64::consts::PI;
use nalgebra::allocator::Allocator;
use nalgebra::{Const, DefaultAllocator, Dim, OVector, U1};

/// What the policy sees after a step (or a reset), in this order when flattened
/// ([`Observation::write_to`], `2(N − 1) + 4` numbers). Values are clipped to
/// [`EnvironmentOf::observation_bounds`](super::EnvironmentOf::observation_bounds). `J` is the
/// number of joints, `Const<J>` or `Dyn`.
#[derive(Debug, Clone, PartialEq)]
pub struct Observation<J: Dim>
where
    DefaultAllocator: Allocator<J>,
{
    /// The joint angles `φ`, rad, within `±π`.
    pub joint_angles: OVector<f64, J>,
    /// The joint rates `φ̇`, rad/s, within `±simulation.limits.max_rate`.
    pub joint_rates: OVector<f64, J>,
    /// The head angle relative to the path's course at the projection, `θ_N − χ` wrapped to
    /// `[−π, π)`, rad.
    pub head_angle: f64,
    /// The cross-track error `e` of the centre of mass (positive to the left of the path),
    /// m, within `±environment.corridor`.
    pub cross_track: f64,
    /// `ė`, m/s, within `±simulation.limits.max_rate`.
    pub cross_track_rate: f64,
    /// The speed along the path `ṡ`, m/s, within `±simulation.limits.max_rate`.
    pub along_track_speed: f64,
}

impl<const J: usize> Copy for Observation<Const<J>> {}

impl<const J: usize> Observation<Const<J>> {
    /// The flattened length, `2J + 4`, of a fixed-size observation.
    pub const LEN: usize = 2 * J + 4;
}

impl<J: Dim> Observation<J>
where
    DefaultAllocator: Allocator<J>,
{
    /// The flattened length of an observation of `joints` joints, `2 joints + 4`.
    pub const fn flat_len(joints: usize) -> usize {
        2 * joints + 4
    }

    /// Writes the observation into `out[..2J + 4]`: joint angles, joint rates, head angle,
    /// cross-track error, its rate, speed along the path.
    pub fn write_to(&self, out: &mut [f64]) {
        let j = self.joint_angles.len();
        out[..j].copy_from_slice(self.joint_angles.as_slice());
        out[j..2 * j].copy_from_slice(self.joint_rates.as_slice());
        out[2 * j..Self::flat_len(j)].copy_from_slice(&[
            self.head_angle,
            self.cross_track,
            self.cross_track_rate,
            self.along_track_speed,
        ]);
    }
}

/// The magnitudes of an observation's bounds, which are symmetric and the same for every joint:
/// angles (rad), rates (rad/s, m/s), the cross-track corridor (m).
#[derive(Debug, Clone, Copy)]
struct ObservationLimits {
    angle: f64,
    rate: f64,
    corridor: f64,
}

impl<N: Links, J: Links, D: Dim, W: LinkForceModel<N>> EnvironmentOf<N, J, D, W>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    /// The bounds `(low, high)` observations are clipped to.
    pub fn observation_bounds(&self) -> (Observation<J>, Observation<J>) {
        let limits = self.observation_limits();
        let joints = self.plant.joints();
        let high = Observation {
            joint_angles: OVector::repeat_generic(joints, U1, limits.angle),
            joint_rates: OVector::repeat_generic(joints, U1, limits.rate),
            head_angle: limits.angle,
            cross_track: limits.corridor,
            cross_track_rate: limits.rate,
            along_track_speed: limits.rate,
        };
        let low = Observation {
            joint_angles: -&high.joint_angles,
            joint_rates: -&high.joint_rates,
            head_angle: -limits.angle,
            cross_track: -limits.corridor,
            cross_track_rate: -limits.rate,
            along_track_speed: -limits.rate,
        };
        (low, high)
    }

    /// The magnitudes of [`EnvironmentOf::observation_bounds`], which are symmetric and the
    /// same for every joint.
    fn observation_limits(&self) -> ObservationLimits {
        ObservationLimits {
            angle: PI,
            rate: self.scenario().simulation.limits.max_rate,
            corridor: self.config.corridor,
        }
    }

    /// The observation of the current state.
    pub fn observation(&self) -> Observation<J> {
        // Clipped to `observation_bounds`: each value clamped to its scalar bound.
        let x = &self.episode.state.plant;
        let ObservationLimits {
            angle,
            rate,
            corridor,
        } = self.observation_limits();
        let joints = self.plant.joints();
        let frame = &self.frame;
        Observation {
            joint_angles: x.q.rows_generic(0, joints).map(|v| v.clamp(-angle, angle)),
            joint_rates: x.qd.rows_generic(0, joints).map(|v| v.clamp(-rate, rate)),
            head_angle: wrap_angle(x.q[joints.value()] - frame.course).clamp(-angle, angle),
            cross_track: frame.cross_track.clamp(-corridor, corridor),
            cross_track_rate: frame.cross_track_rate.clamp(-rate, rate),
            along_track_speed: frame.along_track_rate.clamp(-rate, rate),
        }
    }
}
