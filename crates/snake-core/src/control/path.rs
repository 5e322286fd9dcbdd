//! Desired paths — straight lines, circles, waypoint routes with rounded corners — and the
//! robot's frame on them (cross-track error, course, along-track position, with time
//! derivatives), the projection tracked along the path.
//!
//! A route is a sequence of *pieces*: piece `2j` is leg `j` (the straight part of the segment
//! from `points[j]` to `points[j + 1]`), piece `2j + 1` the corner at the end of leg `j` (a
//! circular arc tangent to both legs, or, with `corner_radius = 0`, a sharp corner of zero
//! length). The projection is *tracked*: [`PathProgress`] remembers the piece the robot was on
//! and each new projection starts there and moves to a neighbouring piece only when it runs off
//! the end of its piece, so a route that comes back near itself never makes the projection jump
//! to a far leg. Only [`Path::locate`] (the start of a run, a controller after `reset`)
//! searches every piece for the nearest.

use crate::error::SnakeError;
use crate::real::Real;
use crate::validate::{check_each, check_finite, check_non_negative, check_positive};
use core::f64::consts::{FRAC_PI_2, PI};
use nalgebra::{ComplexField, Vector2};
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// Most points a waypoint route may have (the route is stored inline, without allocation).
pub const MAX_WAYPOINTS: usize = 64;

/// Within this fraction of its radius from an arc's centre the frame is that of the tangent
/// line at the last tracked projection (course held, no course rates): there the projection is
/// ill-defined (at the centre) or spins fast (its rates grow like `1/ρ`, `1 − κe = ρ/R`), and
/// a robot would be asked to turn faster than it can. The controller never divides by zero,
/// and the reference stays bounded; leaving the disc, the course switches to the arc's.
pub const CENTRE_FRACTION: f64 = 0.1;

/// A desired path in the plane. The guidance law only asks a path for the robot's
/// [`PathFrame`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(rename_all = "snake_case", deny_unknown_fields)
)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
// The route's points are stored inline (no allocation in the core): a `Path` is ~1 KiB.
#[allow(clippy::large_enum_variant)]
pub enum Path {
    /// The straight line through `from` and `to` (m), travelled from `from` towards `to`.
    /// The paper's path (the default) is the x-axis: `from = [0, 0]`, `to = [1, 0]`.
    /// The along-track position is measured from `from`.
    Straight {
        /// A point on the line, `[x, y]`, m, finite. Required.
        from: [f64; 2],
        /// A second point, `[x, y]`, m, finite and not `from`; it sets the direction of
        /// travel. Required.
        to: [f64; 2],
    },
    /// A circle, travelled counter-clockwise unless `clockwise`, for ever (the course and the
    /// along-track position keep growing over the laps). The along-track position is measured
    /// from the circle's point east of the centre, `center + [radius, 0]`.
    Circle {
        /// The centre, `[x, y]`, m, finite. Required.
        center: [f64; 2],
        /// The radius, m, finite and `> 0`. Required.
        radius: f64,
        /// Travel clockwise. Default false (counter-clockwise).
        #[cfg_attr(feature = "serde", serde(default))]
        clockwise: bool,
    },
    /// Straight legs through `points`, each corner replaced by the circular arc of radius
    /// `corner_radius` tangent to both legs. An open route continues along its first leg's
    /// extension before the first point and its last leg's extension after the last point; a
    /// closed one joins the last point back to the first and goes round for ever. The
    /// along-track position is measured from the first point (open) or from the end of the
    /// arc at the first point (closed).
    Waypoints {
        /// The waypoints `[[x, y], …]`, m, finite: at least 2 (3 for a closed route), at most
        /// 64, no point equal to the one before it, no leg that turns straight back along the
        /// previous one. Required.
        #[cfg_attr(feature = "schemars", schemars(with = "crate::schema::Points"))]
        points: Waypoints,
        /// Radius of the arcs that round the corners, m, `>= 0`; `0` keeps the corners sharp
        /// (the projection switches legs where it passes the corner, and the course jumps
        /// there). It must fit: on every leg the two arcs' tangent lengths
        /// `r tan(|α|/2)` (`α` the turn at the corner) may not exceed the leg. Default 0.
        #[cfg_attr(feature = "serde", serde(default))]
        corner_radius: f64,
        /// Join the last point back to the first and go round for ever. Default false.
        #[cfg_attr(feature = "serde", serde(default))]
        closed: bool,
    },
}

/// The points of a waypoint route, stored inline (at most [`MAX_WAYPOINTS`]).
#[derive(Clone, Copy, PartialEq)]
pub struct Waypoints {
    xy: [[f64; 2]; MAX_WAYPOINTS],
    len: usize,
}

impl Waypoints {
    /// The route through `points`, or `None` if there are more than [`MAX_WAYPOINTS`].
    pub fn new(points: &[[f64; 2]]) -> Option<Self> {
        let mut xy = [[0.0; 2]; MAX_WAYPOINTS];
        xy.get_mut(..points.len())?.copy_from_slice(points);
        Some(Self {
            xy,
            len: points.len(),
        })
    }

    /// The route through the `M` points (checked at compile time: `M <= MAX_WAYPOINTS`).
    pub const fn from_array<const M: usize>(points: [[f64; 2]; M]) -> Self {
        const { assert!(M <= MAX_WAYPOINTS, "too many waypoints") };
        let mut xy = [[0.0; 2]; MAX_WAYPOINTS];
        let mut i = 0;
        while i < M {
            xy[i] = points[i];
            i += 1;
        }
        Self { xy, len: M }
    }

    /// The points, m.
    pub fn as_slice(&self) -> &[[f64; 2]] {
        &self.xy[..self.len]
    }
}

impl core::fmt::Debug for Waypoints {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_list().entries(self.as_slice()).finish()
    }
}

#[cfg(feature = "serde")]
impl Serialize for Waypoints {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_seq(self.as_slice())
    }
}

#[cfg(feature = "serde")]
impl<'de> Deserialize<'de> for Waypoints {
    fn deserialize<De: serde::Deserializer<'de>>(deserializer: De) -> Result<Self, De::Error> {
        struct Visitor;
        impl<'de> serde::de::Visitor<'de> for Visitor {
            type Value = Waypoints;
            fn expecting(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
                write!(f, "a list of at most {MAX_WAYPOINTS} points [x, y]")
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                seq: A,
            ) -> Result<Waypoints, A::Error> {
                let mut out = Waypoints {
                    xy: [[0.0; 2]; MAX_WAYPOINTS],
                    len: 0,
                };
                out.len = crate::spelling::fill_from_seq(seq, &mut out.xy, &self)?;
                Ok(out)
            }
        }
        deserializer.deserialize_seq(Visitor)
    }
}

/// Where the tracked projection is: the piece and the unwrapped along-track position and
/// course at the piece's start. Part of the controller's state.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(deny_unknown_fields)
)]
pub struct PathProgress<T = f64> {
    /// The piece: 0 for a line or a circle; on a route `2j` for leg `j`, `2j + 1` for the
    /// corner at its end.
    pub piece: usize,
    /// Along-track position of the piece's start, m (grows by the lap length every lap).
    pub piece_start: T,
    /// Course at the piece's start, rad, unwrapped (grows by the route's total turn every
    /// lap).
    pub piece_course: T,
    /// Along-track position of the projection, m.
    pub along_track: T,
}

impl<T: Real> Default for PathProgress<T> {
    /// The start of piece 0, at along-track 0 with course 0.
    fn default() -> Self {
        Self {
            piece: 0,
            piece_start: T::zero(),
            piece_course: T::zero(),
            along_track: T::zero(),
        }
    }
}

impl<T: Real> PathProgress<T> {
    /// The same projection in the scalar `U` (through `f64`).
    pub fn cast<U: Real>(&self) -> PathProgress<U> {
        PathProgress {
            piece: self.piece,
            piece_start: U::of(self.piece_start.to_f64()),
            piece_course: U::of(self.piece_course.to_f64()),
            along_track: U::of(self.along_track.to_f64()),
        }
    }

    /// The route leg the projection is on (a corner counts with the leg it ends); 0 for a line
    /// or a circle.
    pub const fn leg(&self) -> usize {
        self.piece / 2
    }
}

/// Where the robot is relative to the path, with time derivatives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathFrame<T = f64> {
    /// Signed cross-track error `e`, m: positive to the left of the direction of travel.
    pub cross_track: T,
    /// `ė`, m/s.
    pub cross_track_rate: T,
    /// `ë`, m/s².
    pub cross_track_accel: T,
    /// Along-track position `s*` of the robot's projection on the path, m (unwrapped).
    pub along_track: T,
    /// `ṡ* = t·ṗ / (1 − κe)`, m/s.
    pub along_track_rate: T,
    /// `s̈*`, m/s².
    pub along_track_accel: T,
    /// The path's course angle `χ` at the projection, rad, unwrapped: continuous over laps.
    pub course: T,
    /// `χ̇ = κ ṡ*`, rad/s (zero on a straight piece).
    pub course_rate: T,
    /// `χ̈`, rad/s² (zero on a straight piece).
    pub course_accel: T,
    /// Signed curvature `κ` at the projection, 1/m (positive turning left).
    pub curvature: T,
    /// The tracked projection, to start the next one from.
    pub progress: PathProgress<T>,
}

impl<T: Real> Default for PathFrame<T> {
    /// Every quantity zero, at [`PathProgress::default`].
    fn default() -> Self {
        Self {
            cross_track: T::zero(),
            cross_track_rate: T::zero(),
            cross_track_accel: T::zero(),
            along_track: T::zero(),
            along_track_rate: T::zero(),
            along_track_accel: T::zero(),
            course: T::zero(),
            course_rate: T::zero(),
            course_accel: T::zero(),
            curvature: T::zero(),
            progress: PathProgress::default(),
        }
    }
}

impl Path {
    /// The paper's path: the global x-axis, travelled towards `+x`.
    pub const fn x_axis() -> Self {
        Self::Straight {
            from: [0.0, 0.0],
            to: [1.0, 0.0],
        }
    }

    /// Checks the geometry; errors name `controller.guidance.path.<kind>.<field>[i]`.
    pub fn validate(&self) -> Result<(), SnakeError> {
        match self {
            Self::Straight { from, to } => {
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
            Self::Circle { center, radius, .. } => {
                check_each(
                    "controller.guidance.path.circle.center",
                    center,
                    check_finite,
                )?;
                check_positive("controller.guidance.path.circle.radius", *radius)
            }
            Self::Waypoints {
                points,
                corner_radius,
                closed,
            } => Route::new(points, *corner_radius, *closed).validate(),
        }
    }

    /// The path as geometry, borrowing a route's points (nothing copied).
    fn shape<T: Real>(&self) -> Shape<'_, T> {
        match self {
            Self::Straight { from, to } => Shape::Line(Line::new(from, to)),
            Self::Circle {
                center,
                radius,
                clockwise,
            } => Shape::Circle(Arc {
                centre: Vector2::new(T::of(center[0]), T::of(center[1])),
                radius: T::of(*radius),
                turn: if *clockwise { -T::one() } else { T::one() },
            }),
            Self::Waypoints {
                points,
                corner_radius,
                closed,
            } => Shape::Route(Route::new(points, *corner_radius, *closed)),
        }
    }

    /// The projection of `p` (m) found by searching the whole path for the nearest point: the
    /// start of tracking.
    pub fn locate<T: Real>(&self, p: &Vector2<T>) -> PathProgress<T> {
        match self.shape() {
            Shape::Route(route) => route.locate(p),
            _ => self.track(&PathProgress::default(), p),
        }
    }

    /// The projection of `p` (m) tracked from `progress`: [`Path::frame`]'s `progress`.
    pub fn track<T: Real>(&self, progress: &PathProgress<T>, p: &Vector2<T>) -> PathProgress<T> {
        match self.shape() {
            Shape::Line(line) => line.projection(p),
            Shape::Circle(arc) => {
                let (start, beta, held) = arc.circle_angles(progress, p);
                arc.progress_at(&start, beta, held, arc.offset(p).2)
            }
            Shape::Route(route) => route.track(progress, p).0,
        }
    }

    /// The frame of a point `p` moving with velocity `ṗ` and acceleration `p̈`, its projection
    /// tracked from `progress` (the previous one, or [`Path::locate`]'s).
    pub fn frame<T: Real>(
        &self,
        progress: &PathProgress<T>,
        p: &Vector2<T>,
        p_dot: &Vector2<T>,
        p_ddot: &Vector2<T>,
    ) -> PathFrame<T> {
        match self.shape() {
            Shape::Line(line) => line.frame(p, p_dot, p_ddot),
            Shape::Circle(arc) => {
                let (start, beta, held) = arc.circle_angles(progress, p);
                arc.frame(&start, beta, held, p, p_dot, p_ddot)
            }
            Shape::Route(route) => route.frame(progress, p, p_dot, p_ddot),
        }
    }

    /// What is constant about the path's geometry, worked out once for a control loop: with
    /// it, [`Path::frame_prepared`] and [`Path::track_prepared`] do not redo a line's
    /// direction and course at every evaluation.
    pub(crate) fn prepared<T: Real>(&self) -> PreparedPath<T> {
        match self {
            Self::Straight { from, to } => PreparedPath(Some(Line::new(from, to))),
            _ => PreparedPath(None),
        }
    }

    /// [`Path::frame`], given `self.prepared()`: the same numbers.
    #[inline(always)]
    pub(crate) fn frame_prepared<T: Real>(
        &self,
        prepared: &PreparedPath<T>,
        progress: &PathProgress<T>,
        p: &Vector2<T>,
        p_dot: &Vector2<T>,
        p_ddot: &Vector2<T>,
    ) -> PathFrame<T> {
        match &prepared.0 {
            Some(line) => line.frame(p, p_dot, p_ddot),
            None => self.frame(progress, p, p_dot, p_ddot),
        }
    }

    /// [`Path::track`], given `self.prepared()`: the same numbers.
    #[inline(always)]
    pub(crate) fn track_prepared<T: Real>(
        &self,
        prepared: &PreparedPath<T>,
        progress: &PathProgress<T>,
        p: &Vector2<T>,
    ) -> PathProgress<T> {
        match &prepared.0 {
            Some(line) => line.projection(p),
            None => self.track(progress, p),
        }
    }

    /// The course `χ(s* + distance)` (rad, unwrapped) and the curvature there (1/m):
    /// `distance >= 0` m further along the path than the projection `progress`.
    pub fn course_ahead<T: Real>(&self, progress: &PathProgress<T>, distance: T) -> (T, T) {
        match self.shape() {
            Shape::Line(_) => (progress.piece_course, T::zero()),
            Shape::Circle(arc) => {
                let beta = (progress.along_track + distance) / arc.radius;
                (arc.turn * (T::of(FRAC_PI_2) + beta), arc.turn / arc.radius)
            }
            Shape::Route(route) => route.course_ahead(progress, distance),
        }
    }

    /// The point of the path at along-track position `along` (m; closed paths repeat every
    /// lap, open routes and lines extend beyond their ends): for drawing the path.
    pub fn point_at<T: Real>(&self, along: T) -> Vector2<T> {
        match self.shape() {
            Shape::Line(line) => line.from + line.direction * (along / line.direction.norm()),
            Shape::Circle(arc) => {
                let angle = arc.turn * along / arc.radius;
                arc.centre + Vector2::new(Real::cos(angle), Real::sin(angle)) * arc.radius
            }
            Shape::Route(route) => route.point_at(along),
        }
    }

    /// `Ok` if `progress` can be a projection on this path: finite numbers, a piece below
    /// [`Path::piece_count`] (for restoring a saved controller or environment; errors name
    /// `state.progress`).
    pub fn check_progress<T: Real>(&self, progress: &PathProgress<T>) -> Result<(), SnakeError> {
        let p = progress;
        crate::validate::ensure_finite(
            "progress",
            &[p.piece_start, p.piece_course, p.along_track],
        )?;
        if p.piece >= self.piece_count() {
            return Err(SnakeError::invalid(
                "state.progress.piece",
                p.piece as f64,
                "must be one of the path's pieces (below Path::piece_count)",
            ));
        }
        Ok(())
    }

    /// How many pieces the path has (per lap): 1 for a line or a circle; a route's legs and
    /// corners. [`PathProgress::piece`] is below it.
    pub fn piece_count(&self) -> usize {
        match self.shape::<f64>() {
            Shape::Route(route) => route.pieces(),
            _ => 1,
        }
    }

    /// The along-track length of one lap of a closed path (circle, closed route), m.
    pub fn lap_length(&self) -> Option<f64> {
        match self.shape::<f64>() {
            Shape::Line(_) => None,
            Shape::Circle(arc) => Some(2.0 * PI * arc.radius),
            Shape::Route(route) => route.closed.then(|| route.length_to(route.pieces())),
        }
    }

    /// The along-track position of the last waypoint of an open route, m.
    pub fn route_end(&self) -> Option<f64> {
        match self.shape::<f64>() {
            Shape::Route(route) if !route.closed => Some(route.length_to(route.pieces())),
            _ => None,
        }
    }
}

/// A path as geometry.
enum Shape<'a, T> {
    /// A straight line.
    Line(Line<T>),
    /// A whole circle.
    Circle(Arc<T>),
    /// A waypoint route.
    Route(Route<'a, T>),
}

/// A path's constant geometry (see [`Path::prepared`]): a line's; nothing for the others.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PreparedPath<T = f64>(Option<Line<T>>);

/// The line through `from` and `to`, travelled towards `to`: what is constant about it.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Line<T> {
    from: Vector2<T>,
    /// `to − from`.
    direction: Vector2<T>,
    /// The unit direction.
    tangent: Vector2<T>,
    /// The course `atan2` of the direction, rad.
    course: T,
}

impl<T: Real> Line<T> {
    fn new(from: &[f64; 2], to: &[f64; 2]) -> Self {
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
    fn projection(&self, p: &Vector2<T>) -> PathProgress<T> {
        PathProgress {
            piece: 0,
            piece_start: T::zero(),
            piece_course: self.course,
            along_track: self.tangent.dot(&(p - self.from)),
        }
    }

    fn frame(&self, p: &Vector2<T>, p_dot: &Vector2<T>, p_ddot: &Vector2<T>) -> PathFrame<T> {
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
fn line_frame<T: Real>(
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

/// `x` wrapped to `[−π, π)`, rad.
pub(crate) fn wrap_angle<T: Real>(x: T) -> T {
    let (pi, two_pi) = (T::of(PI), T::of(2.0 * PI));
    x - two_pi * Real::floor((x + pi) / two_pi)
}

/// `(−u_y, u_x)`: `u` turned a quarter left.
fn left_normal<T: Real>(u: &Vector2<T>) -> Vector2<T> {
    Vector2::new(-u.y, u.x)
}

fn cross<T: Real>(a: &Vector2<T>, b: &Vector2<T>) -> T {
    a.x * b.y - a.y * b.x
}

/// A circular arc (or a whole circle) travelled in the direction `turn` (`+1` left,
/// counter-clockwise; `−1` right).
struct Arc<T> {
    centre: Vector2<T>,
    radius: T,
    turn: T,
}

impl<T: Real> Arc<T> {
    /// The point `point` of the arc's circle turned by `angle` (rad, counter-clockwise) about
    /// the centre.
    fn rotated(&self, point: &Vector2<T>, angle: T) -> Vector2<T> {
        let a = point - self.centre;
        let (s, c) = (Real::sin(angle), Real::cos(angle));
        self.centre + Vector2::new(c * a.x - s * a.y, s * a.x + c * a.y)
    }

    /// For a whole circle, from the last projection `progress`: the progress at the circle's
    /// start (the east point), the angle `β` travelled to `p`'s projection (unwrapped from the
    /// last one) and the last one's angle, held near the centre.
    fn circle_angles(&self, progress: &PathProgress<T>, p: &Vector2<T>) -> (PathProgress<T>, T, T) {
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
    fn offset(&self, p: &Vector2<T>) -> (Vector2<T>, T, bool) {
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
    fn progress_at(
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
    fn frame(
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

/// A waypoint route's geometry, computed on demand from its points (nothing is stored but the
/// points).
struct Route<'a, T> {
    points: &'a [[f64; 2]],
    radius: T,
    closed: bool,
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
    fn new(points: &'a Waypoints, radius: f64, closed: bool) -> Self {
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
    fn pieces(&self) -> usize {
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
    fn length_to(&self, k: usize) -> T {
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
    fn track(&self, progress: &PathProgress<T>, p: &Vector2<T>) -> (PathProgress<T>, Piece<T>) {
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

    fn frame(
        &self,
        progress: &PathProgress<T>,
        p: &Vector2<T>,
        p_dot: &Vector2<T>,
        p_ddot: &Vector2<T>,
    ) -> PathFrame<T> {
        let (at, piece) = self.track(progress, p);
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
    fn validate(&self) -> Result<(), SnakeError> {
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The prepared path gives `frame` and `track` to the bit, on lines in every direction (its
    /// line is worked out once) and on the other shapes (which it passes through).
    #[test]
    fn the_prepared_path_is_the_path_to_the_bit() {
        let square = Waypoints::from_array([[0.0, 0.0], [4.0, 0.0], [4.0, 3.0], [0.0, 3.0]]);
        let paths = [
            Path::x_axis(),
            Path::Straight {
                from: [1.5, -2.0],
                to: [-0.3, 0.7],
            },
            Path::Straight {
                from: [0.0, 0.0],
                to: [0.0, -1e-3],
            },
            Path::Circle {
                center: [0.0, 5.0],
                radius: 3.0,
                clockwise: true,
            },
            Path::Waypoints {
                points: square,
                corner_radius: 0.5,
                closed: true,
            },
        ];
        for path in &paths {
            let prepared = path.prepared();
            let mut progress = path.locate(&Vector2::new(0.3, -0.4));
            for k in 0..40 {
                let t = f64::from(k) * 0.37;
                let p = Vector2::new(3.0 * libm::cos(t) + 0.1 * t, 2.0 * libm::sin(1.3 * t));
                let (p_dot, p_ddot) = (Vector2::new(0.2, -t), Vector2::new(-t, 0.05));
                let frame = path.frame(&progress, &p, &p_dot, &p_ddot);
                let ours = path.frame_prepared(&prepared, &progress, &p, &p_dot, &p_ddot);
                assert_eq!(ours, frame, "{path:?} at {p:?}");
                let tracked = path.track_prepared(&prepared, &progress, &p);
                assert_eq!(tracked, path.track(&progress, &p), "{path:?} at {p:?}");
                progress = tracked;
            }
        }
    }
}
