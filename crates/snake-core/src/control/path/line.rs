//! A straight line, travelled from `from` towards `to` and beyond both.

use super::{PathFrame, PathProgress, PathShape, left_normal};
use crate::error::SnakeError;
use crate::real::Real;
use crate::validate::{check_each, check_finite};
use nalgebra::Vector2;

/// Checks a line's document: both points finite and distinct; errors name
/// `controller.guidance.path.straight.<field>`.
pub(super) fn validate(from: &[f64; 2], to: &[f64; 2]) -> Result<(), SnakeError> {
    check_each("controller.guidance.path.straight.from", from, check_finite)?;
    check_each("controller.guidance.path.straight.to", to, check_finite)?;
    let length = Real::hypot(to[0] - from[0], to[1] - from[1]);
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

/// The line through `from` and `to`, travelled towards `to`: what is constant about it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Line<T> {
    pub(super) from: Vector2<T>,
    /// `to − from`.
    pub(super) direction: Vector2<T>,
    /// The unit direction.
    tangent: Vector2<T>,
    /// The course `atan2` of the direction, rad.
    course: T,
}

impl<T: Real> Line<T> {
    pub(super) fn new(from: &[f64; 2], to: &[f64; 2]) -> Self {
        let from = Vector2::new(T::of(from[0]), T::of(from[1]));
        let direction = Vector2::new(T::of(to[0]), T::of(to[1])) - from;
        Self {
            from,
            direction,
            tangent: direction / direction.norm(),
            course: Real::atan2(direction.y, direction.x),
        }
    }

    /// The projection of `p`: the course and the along-track position from `from`.
    pub(super) fn projection(&self, p: &Vector2<T>) -> PathProgress<T> {
        PathProgress {
            piece: 0,
            piece_start: T::zero(),
            piece_course: self.course,
            along_track: self.tangent.dot(&(p - self.from)),
        }
    }

    /// The frame of `p` moving with `ṗ`, `p̈`: a line needs no tracked projection.
    pub(super) fn frame_at(
        &self,
        p: &Vector2<T>,
        p_dot: &Vector2<T>,
        p_ddot: &Vector2<T>,
    ) -> PathFrame<T> {
        line_frame(
            &self.from,
            &self.tangent,
            self.projection(p),
            p,
            p_dot,
            p_ddot,
        )
    }
}

/// The frame on a straight piece from `start` along the unit `direction`, the projection `at`
/// (its course and along-track position) already found.
pub(super) fn line_frame<T: Real>(
    start: &Vector2<T>,
    direction: &Vector2<T>,
    at: PathProgress<T>,
    p: &Vector2<T>,
    p_dot: &Vector2<T>,
    p_ddot: &Vector2<T>,
) -> PathFrame<T> {
    let normal = left_normal(direction);
    PathFrame {
        cross_track: normal.dot(&(p - start)),
        cross_track_rate: normal.dot(p_dot),
        cross_track_accel: normal.dot(p_ddot),
        along_track: at.along_track,
        along_track_rate: direction.dot(p_dot),
        along_track_accel: direction.dot(p_ddot),
        course: at.piece_course,
        course_rate: T::zero(),
        course_accel: T::zero(),
        curvature: T::zero(),
        progress: at,
    }
}

impl<T: Real> PathShape<T> for Line<T> {
    fn track(&self, _: &PathProgress<T>, p: &Vector2<T>) -> PathProgress<T> {
        self.projection(p)
    }

    fn frame(
        &self,
        _: &PathProgress<T>,
        p: &Vector2<T>,
        p_dot: &Vector2<T>,
        p_ddot: &Vector2<T>,
    ) -> PathFrame<T> {
        self.frame_at(p, p_dot, p_ddot)
    }

    fn course_ahead(&self, progress: &PathProgress<T>, _: T) -> (T, T) {
        (progress.piece_course, T::zero())
    }

    fn point_at(&self, along: T) -> Vector2<T> {
        self.from + self.direction * (along / self.direction.norm())
    }

    fn lap_length(&self) -> Option<T> {
        None
    }
}
