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

mod arc;
mod line;
mod route;

use crate::error::SnakeError;
use crate::real::Real;
use arc::{Arc, Circle};
use core::f64::consts::PI;
use line::Line;
use nalgebra::Vector2;
use route::Route;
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
            Self::Straight { from, to } => line::validate(from, to),
            Self::Circle { center, radius, .. } => arc::validate(center, *radius),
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
            } => Shape::Circle(Circle(Arc {
                centre: Vector2::new(T::of(center[0]), T::of(center[1])),
                radius: T::of(*radius),
                turn: if *clockwise { -T::one() } else { T::one() },
            })),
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
        self.shape().locate(p)
    }

    /// The projection of `p` (m) tracked from `progress`: [`Path::frame`]'s `progress`.
    pub fn track<T: Real>(&self, progress: &PathProgress<T>, p: &Vector2<T>) -> PathProgress<T> {
        self.shape().track(progress, p)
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
        self.shape().frame(progress, p, p_dot, p_ddot)
    }

    /// What is constant about the path's geometry, worked out once for a control loop: with
    /// it, [`Path::frame_prepared`] and [`Path::track_prepared`] do not redo a line's
    /// direction and course at every evaluation.
    pub(crate) fn prepared<T: Real>(&self) -> PreparedPath<T> {
        match self {
            Self::Straight { from, to } => PreparedPath(Some(Line::new(from, to))),
            Self::Circle { .. } | Self::Waypoints { .. } => PreparedPath(None),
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
            Some(line) => line.frame_at(p, p_dot, p_ddot),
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
        self.shape().course_ahead(progress, distance)
    }

    /// The point of the path at along-track position `along` (m; closed paths repeat every
    /// lap, open routes and lines extend beyond their ends): for drawing the path.
    pub fn point_at<T: Real>(&self, along: T) -> Vector2<T> {
        self.shape().point_at(along)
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
        self.shape::<f64>().piece_count()
    }

    /// The along-track length of one lap of a closed path (circle, closed route), m.
    pub fn lap_length(&self) -> Option<f64> {
        self.shape::<f64>().lap_length()
    }

    /// The along-track position of the last waypoint of an open route, m.
    pub fn route_end(&self) -> Option<f64> {
        self.shape::<f64>().route_end()
    }
}

/// The geometry of one kind of path, as the guidance and the drawing ask for it. Each kind has
/// its file (`line`, `arc`, `route`) and implements this; [`Shape`] dispatches to them with one
/// exhaustive `match` per method, so a new kind is a compile error at each place that must
/// handle it (and at each method it has not implemented).
trait PathShape<T: Real> {
    /// The projection of `p`, searching the whole path (the start of tracking). By default the
    /// tracked projection from the path's start, for shapes whose projection is unique.
    fn locate(&self, p: &Vector2<T>) -> PathProgress<T> {
        self.track(&PathProgress::default(), p)
    }

    /// The projection of `p` tracked from `progress`.
    fn track(&self, progress: &PathProgress<T>, p: &Vector2<T>) -> PathProgress<T>;

    /// The frame of `p` moving with `ṗ` and `p̈`, its projection tracked from `progress`.
    fn frame(
        &self,
        progress: &PathProgress<T>,
        p: &Vector2<T>,
        p_dot: &Vector2<T>,
        p_ddot: &Vector2<T>,
    ) -> PathFrame<T>;

    /// The course (rad, unwrapped) and curvature (1/m) `distance` m beyond `progress`.
    fn course_ahead(&self, progress: &PathProgress<T>, distance: T) -> (T, T);

    /// The point at along-track position `along`, m.
    fn point_at(&self, along: T) -> Vector2<T>;

    /// How many pieces the path has per lap (1 but for routes).
    fn piece_count(&self) -> usize {
        1
    }

    /// The length of one lap of a closed path, m; `None` for an open one.
    fn lap_length(&self) -> Option<T>;

    /// The along-track position of an open route's last point, m; `None` for other shapes.
    fn route_end(&self) -> Option<T> {
        None
    }
}

/// A path as geometry.
enum Shape<'a, T> {
    /// A straight line.
    Line(Line<T>),
    /// A whole circle.
    Circle(Circle<T>),
    /// A waypoint route.
    Route(Route<'a, T>),
}

impl<T: Real> PathShape<T> for Shape<'_, T> {
    fn locate(&self, p: &Vector2<T>) -> PathProgress<T> {
        match self {
            Self::Line(line) => line.locate(p),
            Self::Circle(circle) => circle.locate(p),
            Self::Route(route) => route.locate(p),
        }
    }

    fn track(&self, progress: &PathProgress<T>, p: &Vector2<T>) -> PathProgress<T> {
        match self {
            Self::Line(line) => line.track(progress, p),
            Self::Circle(circle) => circle.track(progress, p),
            Self::Route(route) => route.track(progress, p),
        }
    }

    fn frame(
        &self,
        progress: &PathProgress<T>,
        p: &Vector2<T>,
        p_dot: &Vector2<T>,
        p_ddot: &Vector2<T>,
    ) -> PathFrame<T> {
        match self {
            Self::Line(line) => line.frame(progress, p, p_dot, p_ddot),
            Self::Circle(circle) => circle.frame(progress, p, p_dot, p_ddot),
            Self::Route(route) => route.frame(progress, p, p_dot, p_ddot),
        }
    }

    fn course_ahead(&self, progress: &PathProgress<T>, distance: T) -> (T, T) {
        match self {
            Self::Line(line) => line.course_ahead(progress, distance),
            Self::Circle(circle) => circle.course_ahead(progress, distance),
            Self::Route(route) => route.course_ahead(progress, distance),
        }
    }

    fn point_at(&self, along: T) -> Vector2<T> {
        match self {
            Self::Line(line) => line.point_at(along),
            Self::Circle(circle) => circle.point_at(along),
            Self::Route(route) => route.point_at(along),
        }
    }

    fn piece_count(&self) -> usize {
        match self {
            Self::Line(line) => line.piece_count(),
            Self::Circle(circle) => circle.piece_count(),
            Self::Route(route) => route.piece_count(),
        }
    }

    fn lap_length(&self) -> Option<T> {
        match self {
            Self::Line(line) => line.lap_length(),
            Self::Circle(circle) => circle.lap_length(),
            Self::Route(route) => route.lap_length(),
        }
    }

    fn route_end(&self) -> Option<T> {
        match self {
            Self::Line(line) => line.route_end(),
            Self::Circle(circle) => circle.route_end(),
            Self::Route(route) => route.route_end(),
        }
    }
}

/// A path's constant geometry (see [`Path::prepared`]): a line's; nothing for the others.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PreparedPath<T = f64>(Option<Line<T>>);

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
