//! Waypoint routes: straight legs between the points, each corner rounded by a circular arc
//! tangent to both legs (or sharp, with `corner_radius = 0`), open or closed; the projection is
//! tracked piece by piece (see the module above).

use super::arc::Arc;
use super::line::line_frame;
use super::{PathFrame, PathProgress, PathShape, Waypoints, cross, left_normal};
use crate::error::SnakeError;
use crate::real::Real;
use crate::validate::check_non_negative;
use core::f64::consts::PI;
use nalgebra::{ComplexField, Vector2};

/// A waypoint route's geometry, computed on demand from its points (nothing is stored but the
/// points).
pub(super) struct Route<'a, T> {
    points: &'a [[f64; 2]],
    radius: T,
    pub(super) closed: bool,
}

/// One piece of a route.
enum Piece<T> {
    /// A leg from `start` along the unit `direction` for `length` m.
    Line {
        start: Vector2<T>,
        direction: Vector2<T>,
        length: T,
    },
    /// A corner: the arc (radius 0 for a sharp corner, of zero length) from `start`, turning
    /// by `angle` (rad, signed, left positive).
    Corner {
        arc: Arc<T>,
        start: Vector2<T>,
        angle: T,
    },
}

impl<T: Real> Piece<T> {
    /// Length along the path, m.
    fn length(&self) -> T {
        match self {
            Self::Line { length, .. } => *length,
            Self::Corner { arc, angle, .. } => arc.radius * ComplexField::abs(*angle),
        }
    }

    /// The course change along the piece, rad.
    fn turn(&self) -> T {
        match self {
            Self::Line { .. } => T::zero(),
            Self::Corner { angle, .. } => *angle,
        }
    }

    /// The signed angle (rad) travelled along a corner's arc from its start to the radius
    /// through `p`, in `(−π, π]`.
    fn arc_angle(arc: &Arc<T>, start: &Vector2<T>, p: &Vector2<T>) -> T {
        let a = start - arc.centre;
        let r = p - arc.centre;
        arc.turn * Real::atan2(cross(&a, &r), a.dot(&r))
    }

    /// The local along-track coordinate of `p`'s projection, from the piece's start, m.
    fn local(&self, p: &Vector2<T>) -> T {
        match self {
            Self::Line {
                start, direction, ..
            } => direction.dot(&(p - start)),
            Self::Corner { arc, start, .. } => arc.radius * Self::arc_angle(arc, start, p),
        }
    }
}

impl<'a, T: Real> Route<'a, T> {
    pub(super) fn new(points: &'a Waypoints, radius: f64, closed: bool) -> Self {
        Self {
            points: points.as_slice(),
            radius: T::of(radius),
            closed,
        }
    }

    fn point(&self, i: usize) -> Vector2<T> {
        let [x, y] = self.points[i % self.points.len()];
        Vector2::new(T::of(x), T::of(y))
    }

    fn legs(&self) -> usize {
        if self.closed {
            self.points.len()
        } else {
            self.points.len() - 1
        }
    }

    /// Pieces per lap: legs and the corners between them (and, closed, the last corner).
    pub(super) fn pieces(&self) -> usize {
        if self.closed {
            2 * self.legs()
        } else {
            2 * self.legs() - 1
        }
    }

    fn has_corner(&self, i: usize) -> bool {
        self.closed || (i > 0 && i + 1 < self.points.len())
    }

    /// Unit direction of leg `j` and its full length (point to point).
    fn segment(&self, j: usize) -> (Vector2<T>, T) {
        let delta = self.point(j + 1) - self.point(j);
        let length = delta.norm();
        (delta / length, length)
    }

    /// `(sin α, cos α)` of the turn `α` at point `i` (left positive).
    fn corner_turn(&self, i: usize) -> (T, T) {
        let j_in = (i + self.legs() - 1) % self.legs();
        let (u_in, _) = self.segment(j_in);
        let (u_out, _) = self.segment(i % self.legs());
        (cross(&u_in, &u_out), u_in.dot(&u_out))
    }

    /// `tan(|α|/2)` of the turn at point `i` (0 where the route has no corner).
    fn half_turn_tangent(&self, i: usize) -> T {
        if self.has_corner(i) {
            let (sin, cos) = self.corner_turn(i);
            ComplexField::abs(sin) / (T::one() + cos)
        } else {
            T::zero()
        }
    }

    /// How far the arc at point `i` reaches along each leg from the point, m.
    fn tangent_length(&self, i: usize) -> T {
        if self.radius > T::zero() {
            self.radius * self.half_turn_tangent(i)
        } else {
            T::zero()
        }
    }

    fn piece(&self, k: usize) -> Piece<T> {
        let j = (k % self.pieces()) / 2;
        if k.is_multiple_of(2) {
            let (direction, length) = self.segment(j);
            let (before, after) = (self.tangent_length(j), self.tangent_length(j + 1));
            Piece::Line {
                start: self.point(j) + direction * before,
                direction,
                length: length - before - after,
            }
        } else {
            let i = j + 1;
            let (sin, cos) = self.corner_turn(i);
            let (angle, half_tan) = (
                Real::atan2(sin, cos),
                ComplexField::abs(sin) / (T::one() + cos),
            );
            let (u_in, _) = self.segment(j);
            let radius = self.radius;
            let start = self.point(i) - u_in * (radius * half_tan);
            let turn = if angle < T::zero() {
                -T::one()
            } else {
                T::one()
            };
            Piece::Corner {
                arc: Arc {
                    centre: start + left_normal(&u_in) * (turn * radius),
                    radius,
                    turn,
                },
                start,
                angle,
            }
        }
    }

    /// May the projection stop on `piece`, number `k` (all of them but the empty ones; an
    /// open route's end legs always, since they extend)?
    fn resting(&self, k: usize, piece: &Piece<T>) -> bool {
        piece.length() > T::zero() || self.extends_back(k) || self.extends_forward(k)
    }

    fn extends_back(&self, k: usize) -> bool {
        !self.closed && k == 0
    }

    fn extends_forward(&self, k: usize) -> bool {
        !self.closed && k + 1 == self.pieces()
    }

    /// Along-track length of the first `k` pieces, m.
    pub(super) fn length_to(&self, k: usize) -> T {
        (0..k).map(|m| self.piece(m).length()).sum()
    }

    /// Moves `progress` from its piece `current` to the next resting piece (crossing empty
    /// ones) and returns that piece, if there is one.
    fn forward(&self, progress: &mut PathProgress<T>, current: &Piece<T>) -> Option<Piece<T>> {
        if self.extends_forward(progress.piece) {
            return None;
        }
        let (mut length, mut turn) = (current.length(), current.turn());
        loop {
            progress.piece_start += length;
            progress.piece_course += turn;
            progress.piece = (progress.piece + 1) % self.pieces();
            let piece = self.piece(progress.piece);
            if self.resting(progress.piece, &piece) {
                return Some(piece);
            }
            (length, turn) = (piece.length(), piece.turn());
        }
    }

    /// Moves `progress` to the previous resting piece and returns it, if there is one.
    fn backward(&self, progress: &mut PathProgress<T>) -> Option<Piece<T>> {
        if self.extends_back(progress.piece) {
            return None;
        }
        loop {
            progress.piece = (progress.piece + self.pieces() - 1) % self.pieces();
            let piece = self.piece(progress.piece);
            progress.piece_start -= piece.length();
            progress.piece_course -= piece.turn();
            if self.resting(progress.piece, &piece) {
                return Some(piece);
            }
        }
    }

    /// The tracked projection: from `progress`'s piece, on to the next piece while the
    /// projection runs past the end, back to the previous one while it falls before the
    /// start and the previous piece still holds it (so a sharp corner's outside, beyond both
    /// legs, belongs to the leg after it: no chattering). At most one lap of moves.
    /// Returns the projection and its piece.
    fn track_piece(
        &self,
        progress: &PathProgress<T>,
        p: &Vector2<T>,
    ) -> (PathProgress<T>, Piece<T>) {
        let mut at = *progress;
        let mut piece = self.piece(at.piece);
        if !self.resting(at.piece, &piece) {
            piece = self.forward(&mut at, &piece).unwrap_or(piece);
        }
        let mut local = piece.local(p);
        for _ in 0..=self.pieces() {
            if local > piece.length() {
                if let Some(next) = self.forward(&mut at, &piece) {
                    piece = next;
                    local = piece.local(p);
                    continue;
                }
            } else if local < T::zero() {
                let mut previous = at;
                if let Some(before) = self.backward(&mut previous) {
                    let before_local = before.local(p);
                    if before_local < before.length() {
                        (at, piece, local) = (previous, before, before_local);
                        continue;
                    }
                }
            }
            break;
        }
        at.along_track = at.piece_start + local;
        (at, piece)
    }

    /// Distance from `p` to piece `k` (an open route's end legs extended), m.
    fn distance(&self, k: usize, piece: &Piece<T>, p: &Vector2<T>) -> T {
        let local = piece.local(p);
        let length = piece.length();
        match piece {
            Piece::Line {
                start, direction, ..
            } => {
                let low = if self.extends_back(k) {
                    local
                } else {
                    T::zero()
                };
                let high = if self.extends_forward(k) {
                    local
                } else {
                    length
                };
                (p - (start + direction * local.clamp(low.min(high), high))).norm()
            }
            Piece::Corner { arc, start, angle } => {
                if (T::zero()..=length).contains(&local) {
                    ComplexField::abs((p - arc.centre).norm() - arc.radius)
                } else {
                    let end = arc.rotated(start, *angle);
                    (p - start).norm().min((p - end).norm())
                }
            }
        }
    }
}

impl Route<'_, f64> {
    /// Checks the route's document; errors name `controller.guidance.path.waypoints.<field>`.
    pub(super) fn validate(&self) -> Result<(), SnakeError> {
        const POINTS: &str = "controller.guidance.path.waypoints.points";
        const RADIUS: &str = "controller.guidance.path.waypoints.corner_radius";
        let minimum = if self.closed { 3 } else { 2 };
        if self.points.len() < minimum {
            return Err(SnakeError::invalid(
                POINTS,
                self.points.len() as f64,
                if self.closed {
                    "a closed route needs at least 3 points (the count is shown)"
                } else {
                    "a route needs at least 2 points (the count is shown)"
                },
            ));
        }
        for (i, point) in self.points.iter().enumerate() {
            for &value in point {
                if !value.is_finite() {
                    return Err(SnakeError::invalid_entry(
                        POINTS,
                        i,
                        value,
                        "must be finite",
                    ));
                }
            }
        }
        check_non_negative(RADIUS, self.radius)?;
        for j in 0..self.legs() {
            let length = (self.point(j + 1) - self.point(j)).norm();
            if !(length > 0.0 && length.is_finite()) {
                return Err(SnakeError::invalid_entry(
                    POINTS,
                    (j + 1) % self.points.len(),
                    length,
                    "repeats the point before it (the distance between them is shown); a \
                     closed route joins its last point to the first by itself",
                ));
            }
        }
        for i in (0..self.points.len()).filter(|&i| self.has_corner(i)) {
            let (sin, cos) = self.corner_turn(i);
            let angle = Real::atan2(sin, cos);
            if angle.is_nan() || ComplexField::abs(angle) >= PI * (1.0 - 1e-9) {
                return Err(SnakeError::invalid_entry(
                    POINTS,
                    i,
                    angle,
                    "the route turns straight back on itself here (the turn in rad is shown)",
                ));
            }
        }
        // Largest radius that fits: on each leg, r (t_before + t_after) <= length.
        let mut largest = f64::INFINITY;
        let mut tightest = 0;
        for j in 0..self.legs() {
            let demand = self.half_turn_tangent(j) + self.half_turn_tangent(j + 1);
            let (_, length) = self.segment(j);
            if demand > 0.0 && length / demand < largest {
                largest = length / demand;
                tightest = j;
            }
        }
        if self.radius > largest {
            return Err(SnakeError::CornerRadiusTooLarge {
                radius: self.radius,
                largest,
                leg: tightest,
            });
        }
        Ok(())
    }
}

impl<T: Real> PathShape<T> for Route<'_, T> {
    fn track(&self, progress: &PathProgress<T>, p: &Vector2<T>) -> PathProgress<T> {
        self.track_piece(progress, p).0
    }

    fn frame(
        &self,
        progress: &PathProgress<T>,
        p: &Vector2<T>,
        p_dot: &Vector2<T>,
        p_ddot: &Vector2<T>,
    ) -> PathFrame<T> {
        let (at, piece) = self.track_piece(progress, p);
        match piece {
            Piece::Line {
                start, direction, ..
            } => line_frame(&start, &direction, at, p, p_dot, p_ddot),
            Piece::Corner { arc, start, .. } => {
                let beta = Piece::arc_angle(&arc, &start, p);
                let held = if progress.piece == at.piece {
                    (progress.along_track - at.piece_start) / arc.radius
                } else {
                    T::zero()
                };
                arc.frame(&at, beta, held, p, p_dot, p_ddot)
            }
        }
    }

    fn point_at(&self, along: T) -> Vector2<T> {
        let mut local = if self.closed {
            let lap = self.length_to(self.pieces());
            along - lap * Real::floor(along / lap)
        } else {
            along
        };
        let mut k = 0;
        while local > self.piece(k).length() && !self.extends_forward(k) {
            local -= self.piece(k).length();
            k += 1;
        }
        match self.piece(k) {
            Piece::Line {
                start, direction, ..
            } => start + direction * local,
            Piece::Corner { arc, start, .. } => arc.rotated(
                &start,
                arc.turn * local / arc.radius.max(T::of(f64::MIN_POSITIVE)),
            ),
        }
    }

    fn course_ahead(&self, progress: &PathProgress<T>, distance: T) -> (T, T) {
        let mut at = *progress;
        let mut piece = self.piece(at.piece);
        let mut local = progress.along_track - progress.piece_start + distance;
        // At most one lap ahead, however far `distance` reaches.
        for _ in 0..=self.pieces() {
            if local <= piece.length() {
                break;
            }
            let before = at.piece_start;
            match self.forward(&mut at, &piece) {
                Some(next) => piece = next,
                None => break,
            }
            local -= at.piece_start - before;
        }
        match piece {
            Piece::Corner { arc, .. } if arc.radius > T::zero() => (
                at.piece_course + arc.turn * local / arc.radius,
                arc.turn / arc.radius,
            ),
            _ => (at.piece_course, T::zero()),
        }
    }

    /// The nearest point over every piece (the first of equals).
    fn locate(&self, p: &Vector2<T>) -> PathProgress<T> {
        let mut best = (T::of(f64::INFINITY), 0usize);
        for k in 0..self.pieces() {
            let piece = self.piece(k);
            if self.resting(k, &piece) {
                let distance = self.distance(k, &piece, p);
                if distance < best.0 {
                    best = (distance, k);
                }
            }
        }
        let (first_direction, _) = self.segment(0);
        let mut at = PathProgress {
            piece: 0,
            piece_start: T::zero(),
            piece_course: Real::atan2(first_direction.y, first_direction.x),
            along_track: T::zero(),
        };
        let mut piece = self.piece(0);
        while at.piece < best.1 {
            match self.forward(&mut at, &piece) {
                Some(next) => piece = next,
                None => break,
            }
        }
        at.along_track = at.piece_start + piece.local(p);
        at
    }

    fn piece_count(&self) -> usize {
        self.pieces()
    }

    fn lap_length(&self) -> Option<T> {
        self.closed.then(|| self.length_to(self.pieces()))
    }

    fn route_end(&self) -> Option<T> {
        (!self.closed).then(|| self.length_to(self.pieces()))
    }
}
