//! Line-of-sight guidance (paper §V.B, eq. (59)), on any [`Path`], with optional integral
//! action (integral LOS) against the steady offset the plain law leaves on curves.

use super::path::{Path, PathFrame};
use crate::error::SnakeError;
use crate::real::Real;
use crate::validate::{check_non_negative, check_positive};
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// Line-of-sight guidance: steer towards the point a look-ahead distance `Δ` down the path,
/// `θ_ref = χ(s*) − arctan((e + σ e_int)/Δ)` (`σ = 0`: the paper's law, eq. (59)).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(default, deny_unknown_fields)
)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
pub struct Guidance {
    /// Look-ahead distance `Δ`, m, `> 0`. Default 3.
    pub look_ahead: f64,
    /// The desired path: `straight`, `circle` or `waypoints`. Default: the x-axis, travelled
    /// towards +x.
    #[cfg_attr(
        feature = "serde",
        serde(deserialize_with = "crate::spelling::bare_or_tagged")
    )]
    pub path: Path,
    /// Integral LOS gain `σ`, m/s, `>= 0` (Børhaug and Pettersen's ILOS): the controller
    /// integrates `ė_int = Δe / ((e + σe_int)² + Δ²)` (`e_int` in s, starting at 0) and steers
    /// by `θ_ref = χ − arctan((e + σe_int)/Δ)`, which removes the steady cross-track offset
    /// the plain law leaves on a curve, slowly at this robot's speed. Default 0: the paper's
    /// law, no integral state.
    pub integral_gain: f64,
    /// Anti-windup of integral LOS: while `|σ e_int|` is at least this (m, `> 0`), `e_int`
    /// stops growing in magnitude (conditional integration), so the integral term never
    /// shifts the steering point by more than this. Default: none (the plain ILOS law).
    pub integral_limit: Option<f64>,
    /// Course preview `L`, m, `>= 0`: steer by the path's course `L` m ahead of the
    /// projection, `θ_ref = χ(s* + L) − arctan(…)`, with `χ̇ = κ(s* + L) ṡ*`. On a curve the
    /// plain law (`L = 0`) leaves the centre of mass outside the path, by about
    /// `Δ · tan(L_head/R)` with `L_head` the distance from the centre of mass to the head: the
    /// head, which the compensator steers, is that far ahead on the curve. `L = L_head`
    /// (`(N − 1) l`, 0.3 m for the paper's robot) removes most of the offset at once.
    /// Default 0: the paper's law.
    pub course_preview: f64,
}

impl Default for Guidance {
    /// The paper's guidance, [`Guidance::paper`].
    fn default() -> Self {
        Self::paper()
    }
}

impl Default for Path {
    /// The paper's path, [`Path::x_axis`].
    fn default() -> Self {
        Self::x_axis()
    }
}

/// The heading reference and its time derivatives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeadingReference<T = f64> {
    /// `θ_ref = χ − arctan((e + σe_int)/Δ)`, rad (eq. (59) for the x-axis: `−arctan(p_y/Δ)`).
    pub theta: T,
    /// `θ̇_ref`, rad/s.
    pub theta_dot: T,
    /// `θ̈_ref`, rad/s².
    pub theta_ddot: T,
    /// `ė_int`, the rate of the integral LOS state (0 without integral action).
    pub integral_rate: T,
    /// The robot's frame on the path.
    pub frame: PathFrame<T>,
}

impl Guidance {
    /// The paper's guidance: `Δ = 3 m` along the x-axis, no integral action.
    pub const fn paper() -> Self {
        Self {
            look_ahead: 3.0,
            path: Path::x_axis(),
            integral_gain: 0.0,
            integral_limit: None,
            course_preview: 0.0,
        }
    }

    /// Checks the look-ahead distance, the integral gain and the path.
    pub fn validate(&self) -> Result<(), SnakeError> {
        check_positive("controller.guidance.look_ahead", self.look_ahead)?;
        check_non_negative("controller.guidance.integral_gain", self.integral_gain)?;
        check_non_negative("controller.guidance.course_preview", self.course_preview)?;
        if let Some(limit) = self.integral_limit {
            check_positive("controller.guidance.integral_limit", limit)?;
        }
        self.path.validate()
    }

    /// `true` when the law has an integral state.
    pub fn has_integral(&self) -> bool {
        self.integral_gain > 0.0
    }

    /// The LOS heading for the robot's `frame` on the path and the integral state `e_int`.
    /// With `u = (e + σe_int)/Δ` and `w = 1/(1 + u²)`: `θ̇_ref = χ̇ − u̇w`,
    /// `θ̈_ref = χ̈ − (üw − 2uu̇²w²)`; `ė_int = ew/Δ`, `ë_int = (ėw + eẇ)/Δ`, `ẇ = −2uu̇w²`.
    pub fn heading<T: Real>(&self, frame: PathFrame<T>, integral: T) -> HeadingReference<T> {
        let (course, course_rate, course_accel) = if self.course_preview > 0.0 {
            let (course, curvature) = self
                .path
                .course_ahead(&frame.progress, T::of(self.course_preview));
            (
                course,
                curvature * frame.along_track_rate,
                curvature * frame.along_track_accel,
            )
        } else {
            (frame.course, frame.course_rate, frame.course_accel)
        };
        let delta = T::of(self.look_ahead);
        let sigma = T::of(self.integral_gain);
        let (e, e_dot, e_ddot) = (
            frame.cross_track,
            frame.cross_track_rate,
            frame.cross_track_accel,
        );
        // Integral action is on (σ > 0) and not held by the anti-windup limit.
        let integrating = sigma > T::zero()
            && !self.integral_limit.is_some_and(|limit| {
                (sigma * integral).abs() >= T::of(limit) && e * integral > T::zero()
            });
        let u = (e + sigma * integral) / delta;
        let w = T::one() / (T::one() + u * u);
        let integral_rate = if integrating {
            e * w / delta
        } else {
            T::zero()
        };
        let u_dot = (e_dot + sigma * integral_rate) / delta;
        let integral_accel = if integrating {
            let w_dot = -T::of(2.0) * u * u_dot * w * w;
            (e_dot * w + e * w_dot) / delta
        } else {
            T::zero()
        };
        let u_ddot = (e_ddot + sigma * integral_accel) / delta;
        HeadingReference {
            theta: course - Real::atan(u),
            theta_dot: course_rate - u_dot * w,
            theta_ddot: course_accel - (u_ddot * w - T::of(2.0) * u * u_dot * u_dot * w * w),
            integral_rate,
            frame,
        }
    }
}
