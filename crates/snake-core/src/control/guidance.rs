//! Paths and line-of-sight guidance (paper §V.B, eq. (59)).

use crate::error::SnakeError;
use crate::params::{check_each, check_finite, check_positive};
use nalgebra::Vector2;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// A desired path in the plane. The guidance law only asks a path for the robot's
/// [`PathFrame`]; a new kind of path is a new variant with its own frame, and the controllers do
/// not change.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(rename_all = "snake_case", deny_unknown_fields)
)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
pub enum Path {
    /// The straight line through `from` and `to` (m), travelled from `from` towards `to`.
    /// The paper's path (the default) is the x-axis: `from = [0, 0]`, `to = [1, 0]`.
    Straight {
        /// A point on the line, `[x, y]`, m, finite. Required.
        from: [f64; 2],
        /// A second point, `[x, y]`, m, finite and not `from`; it sets the direction of
        /// travel. Required.
        to: [f64; 2],
    },
}

/// Where the robot is relative to the path, with time derivatives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathFrame {
    /// Signed cross-track error `e`, m: positive to the left of the direction of travel.
    pub cross_track: f64,
    /// `ė`, m/s.
    pub cross_track_rate: f64,
    /// `ë`, m/s².
    pub cross_track_accel: f64,
    /// Along-track coordinate of the robot's projection on the path, m.
    pub along_track: f64,
    /// The path's course angle `χ` at the projection, rad.
    pub course: f64,
    /// `χ̇`, rad/s (zero for a straight line).
    pub course_rate: f64,
    /// `χ̈`, rad/s² (zero for a straight line).
    pub course_accel: f64,
}

impl Path {
    /// The paper's path: the global x-axis, travelled towards `+x`.
    pub const fn x_axis() -> Self {
        Self::Straight {
            from: [0.0, 0.0],
            to: [1.0, 0.0],
        }
    }

    /// Checks the geometry; errors name `controller.guidance.path.<variant>.<field>[i]`.
    pub fn validate(&self) -> Result<(), SnakeError> {
        match *self {
            Self::Straight { from, to } => {
                check_each(
                    "controller.guidance.path.straight.from",
                    &from,
                    check_finite,
                )?;
                check_each("controller.guidance.path.straight.to", &to, check_finite)?;
                let length = libm::hypot(to[0] - from[0], to[1] - from[1]);
                if length.is_finite() && length > 0.0 {
                    Ok(())
                } else {
                    Err(SnakeError::invalid(
                        "controller.guidance.path.straight.to",
                        length,
                        "must differ from `from` (the distance between them is shown)",
                    ))
                }
            }
        }
    }

    /// The frame of a point `p` moving with velocity `ṗ` and acceleration `p̈`.
    pub fn frame(
        &self,
        p: &Vector2<f64>,
        p_dot: &Vector2<f64>,
        p_ddot: &Vector2<f64>,
    ) -> PathFrame {
        match *self {
            Self::Straight { from, to } => {
                let direction = Vector2::new(to[0] - from[0], to[1] - from[1]);
                let tangent = direction / direction.norm();
                let normal = Vector2::new(-tangent.y, tangent.x);
                let course = libm::atan2(direction.y, direction.x);
                let offset = p - Vector2::new(from[0], from[1]);
                PathFrame {
                    cross_track: normal.dot(&offset),
                    cross_track_rate: normal.dot(p_dot),
                    cross_track_accel: normal.dot(p_ddot),
                    along_track: tangent.dot(&offset),
                    course,
                    course_rate: 0.0,
                    course_accel: 0.0,
                }
            }
        }
    }
}

/// Line-of-sight guidance: steer towards the point a look-ahead distance `Δ` down the path.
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
    /// The desired path. Default: the x-axis, travelled towards +x.
    #[cfg_attr(
        feature = "serde",
        serde(deserialize_with = "crate::spelling::bare_or_tagged")
    )]
    pub path: Path,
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
pub struct HeadingReference {
    /// `θ_ref = χ − arctan(e/Δ)`, rad (eq. (59) for the x-axis: `−arctan(p_y/Δ)`).
    pub theta: f64,
    /// `θ̇_ref`, rad/s.
    pub theta_dot: f64,
    /// `θ̈_ref`, rad/s².
    pub theta_ddot: f64,
    /// The robot's frame on the path.
    pub frame: PathFrame,
}

impl Guidance {
    /// The paper's guidance: `Δ = 3 m` along the x-axis.
    pub const fn paper() -> Self {
        Self {
            look_ahead: 3.0,
            path: Path::x_axis(),
        }
    }

    /// Checks the look-ahead distance and the path.
    pub fn validate(&self) -> Result<(), SnakeError> {
        check_positive("controller.guidance.look_ahead", self.look_ahead)?;
        self.path.validate()
    }

    /// The LOS heading for a robot at `p` with velocity `ṗ` and acceleration `p̈` (all m-based).
    /// With `u = e/Δ`: `d/dt arctan(u) = u̇/(1 + u²)` and
    /// `d²/dt² arctan(u) = ü/(1 + u²) − 2u u̇²/(1 + u²)²`.
    pub fn heading(
        &self,
        p: &Vector2<f64>,
        p_dot: &Vector2<f64>,
        p_ddot: &Vector2<f64>,
    ) -> HeadingReference {
        let frame = self.path.frame(p, p_dot, p_ddot);
        let u = frame.cross_track / self.look_ahead;
        let u_dot = frame.cross_track_rate / self.look_ahead;
        let u_ddot = frame.cross_track_accel / self.look_ahead;
        let w = 1.0 / (1.0 + u * u);
        HeadingReference {
            theta: frame.course - libm::atan(u),
            theta_dot: frame.course_rate - u_dot * w,
            theta_ddot: frame.course_accel - (u_ddot * w - 2.0 * u * u_dot * u_dot * w * w),
            frame,
        }
    }
}
