//! Circular arcs: a whole circle as a path ([`Circle`]), and the arcs that round a route's
//! corners.

use super::{CENTRE_FRACTION, PathFrame, PathProgress, PathShape, cross, wrap_angle};
use crate::error::SnakeError;
use crate::real::Real;
use crate::validate::{check_each, check_finite, check_positive};
use core::f64::consts::{FRAC_PI_2, PI};
use nalgebra::Vector2;

/// Checks a circle's document: a finite centre and a positive radius; errors name
/// `controller.guidance.path.circle.<field>`.
pub(super) fn validate(center: &[f64; 2], radius: f64) -> Result<(), SnakeError> {
    check_each(
        "controller.guidance.path.circle.center",
        center,
        check_finite,
    )?;
    check_positive("controller.guidance.path.circle.radius", radius)
}

/// A circular arc (or a whole circle) travelled in the direction `turn` (`+1` left,
/// counter-clockwise; `−1` right).
pub(super) struct Arc<T> {
    pub(super) centre: Vector2<T>,
    pub(super) radius: T,
    pub(super) turn: T,
}

impl<T: Real> Arc<T> {
    /// The point `point` of the arc's circle turned by `angle` (rad, counter-clockwise) about
    /// the centre.
    pub(super) fn rotated(&self, point: &Vector2<T>, angle: T) -> Vector2<T> {
        let a = point - self.centre;
        let (s, c) = (Real::sin(angle), Real::cos(angle));
        self.centre + Vector2::new(c * a.x - s * a.y, s * a.x + c * a.y)
    }

    /// For a whole circle, from the last projection `progress`: the progress at the circle's
    /// start (the east point), the angle `β` travelled to `p`'s projection (unwrapped from the
    /// last one) and the last one's angle, held near the centre.
    pub(super) fn circle_angles(
        &self,
        progress: &PathProgress<T>,
        p: &Vector2<T>,
    ) -> (PathProgress<T>, T, T) {
        let held = progress.along_track / self.radius;
        let r = p - self.centre;
        let beta = held + wrap_angle(self.turn * Real::atan2(r.y, r.x) - held);
        let start = PathProgress {
            piece: 0,
            piece_start: T::zero(),
            piece_course: self.turn * T::of(FRAC_PI_2),
            along_track: progress.along_track,
        };
        (start, beta, held)
    }

    /// `p − centre`, its length `ρ`, and whether `p` is too near the centre to be projected
    /// (`ρ < CENTRE_FRACTION R`, or NaN): the projection is then held.
    pub(super) fn offset(&self, p: &Vector2<T>) -> (Vector2<T>, T, bool) {
        let r = p - self.centre;
        let rho = r.norm();
        (
            r,
            rho,
            // NaN (no projection) counts as near the centre.
            matches!(
                rho.partial_cmp(&(T::of(CENTRE_FRACTION) * self.radius)),
                None | Some(core::cmp::Ordering::Less)
            ),
        )
    }

    /// The projection at angle `beta` along the arc from `start`, or at the held angle `held`
    /// when `p` is `near_centre`.
    pub(super) fn progress_at(
        &self,
        start: &PathProgress<T>,
        beta: T,
        held: T,
        near_centre: bool,
    ) -> PathProgress<T> {
        let angle = if near_centre { held } else { beta };
        PathProgress {
            along_track: start.piece_start + self.radius * angle,
            ..*start
        }
    }

    /// The frame at angle `beta` travelled along the arc from the start of the piece
    /// (`start.piece_start`, `start.piece_course`). `held` is the angle of the last tracked
    /// projection, used where the projection is not defined (near the centre).
    pub(super) fn frame(
        &self,
        start: &PathProgress<T>,
        beta: T,
        held: T,
        p: &Vector2<T>,
        p_dot: &Vector2<T>,
        p_ddot: &Vector2<T>,
    ) -> PathFrame<T> {
        let (r, rho, near_centre) = self.offset(p);
        let progress = self.progress_at(start, beta, held, near_centre);
        let d = self.turn;
        if near_centre {
            // The tangent line at the held projection.
            let course = start.piece_course + d * held;
            let normal = Vector2::new(-Real::sin(course), Real::cos(course));
            return PathFrame {
                cross_track: d * self.radius + normal.dot(&r),
                cross_track_rate: normal.dot(p_dot),
                cross_track_accel: normal.dot(p_ddot),
                along_track: progress.along_track,
                along_track_rate: T::zero(),
                along_track_accel: T::zero(),
                course,
                course_rate: T::zero(),
                course_accel: T::zero(),
                curvature: T::zero(),
                progress,
            };
        }
        // With ρ = |r|: e = d (R − ρ), ρ̇ = r·ṗ/ρ, ρ̈ = (ṗ·ṗ + r·p̈ − ρ̇²)/ρ;
        // χ = χ_0 + dβ with β̇ = d φ̇, φ̇ = (r × ṗ)/ρ², φ̈ = (r × p̈)/ρ² − 2 φ̇ ρ̇/ρ.
        let rho_dot = r.dot(p_dot) / rho;
        let rho_ddot = (p_dot.dot(p_dot) + r.dot(p_ddot) - rho_dot * rho_dot) / rho;
        let phi_dot = cross(&r, p_dot) / (rho * rho);
        let phi_ddot = cross(&r, p_ddot) / (rho * rho) - T::of(2.0) * phi_dot * rho_dot / rho;
        PathFrame {
            cross_track: d * (self.radius - rho),
            cross_track_rate: -d * rho_dot,
            cross_track_accel: -d * rho_ddot,
            along_track: progress.along_track,
            along_track_rate: d * self.radius * phi_dot,
            along_track_accel: d * self.radius * phi_ddot,
            course: start.piece_course + d * beta,
            course_rate: phi_dot,
            course_accel: phi_ddot,
            curvature: d / self.radius,
            progress,
        }
    }
}

/// A whole circle as a path: its east point is where the along-track position starts.
pub(super) struct Circle<T>(pub(super) Arc<T>);

impl<T: Real> PathShape<T> for Circle<T> {
    fn track(&self, progress: &PathProgress<T>, p: &Vector2<T>) -> PathProgress<T> {
        let arc = &self.0;
        let (start, beta, held) = arc.circle_angles(progress, p);
        arc.progress_at(&start, beta, held, arc.offset(p).2)
    }

    fn frame(
        &self,
        progress: &PathProgress<T>,
        p: &Vector2<T>,
        p_dot: &Vector2<T>,
        p_ddot: &Vector2<T>,
    ) -> PathFrame<T> {
        let arc = &self.0;
        let (start, beta, held) = arc.circle_angles(progress, p);
        arc.frame(&start, beta, held, p, p_dot, p_ddot)
    }

    fn course_ahead(&self, progress: &PathProgress<T>, distance: T) -> (T, T) {
        let arc = &self.0;
        let beta = (progress.along_track + distance) / arc.radius;
        (arc.turn * (T::of(FRAC_PI_2) + beta), arc.turn / arc.radius)
    }

    fn point_at(&self, along: T) -> Vector2<T> {
        let arc = &self.0;
        let angle = arc.turn * along / arc.radius;
        arc.centre + Vector2::new(Real::cos(angle), Real::sin(angle)) * arc.radius
    }

    fn lap_length(&self) -> Option<T> {
        Some(T::of(2.0 * PI) * self.0.radius)
    }
}
