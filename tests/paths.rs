//! The paths' geometry: each piece's frame (`e`, `ė`, `ë`, `χ`, `χ̇`, `χ̈`, `s*`, `ṡ*`) against
//! finite differences, the sign of the curvature both ways round, the unwrapped course over
//! laps, the tracked projection (no jumps to a far leg, no chattering at a sharp corner), the
//! centre of a circle, and the validation of the geometry.

mod common;

use common::Rng;
use core::f64::consts::PI;
use nalgebra::Vector2;
use snakepf::{Path, PathFrame, PathProgress, Scenario, SnakeError, Waypoints};

fn route(points: &[[f64; 2]], corner_radius: f64, closed: bool) -> Path {
    Path::Waypoints {
        points: Waypoints::new(points).unwrap(),
        corner_radius,
        closed,
    }
}

fn circle(center: [f64; 2], radius: f64, clockwise: bool) -> Path {
    Path::Circle {
        center,
        radius,
        clockwise,
    }
}

/// The route of the `circuit` preset: a 6 m × 4 m rectangle, corners rounded to 1 m.
fn circuit() -> Path {
    Scenario::<4, 3, 6>::circuit().controller.guidance.path
}

/// A point moving with constant acceleration, its frame tracked along the motion in small
/// steps from `start` (so the projection is the one a run would have at `t`).
struct Motion {
    path: Path,
    p0: Vector2<f64>,
    v: Vector2<f64>,
    a: Vector2<f64>,
}

impl Motion {
    fn position(&self, t: f64) -> Vector2<f64> {
        self.p0 + self.v * t + self.a * (0.5 * t * t)
    }
    fn frame_from(&self, progress: &PathProgress, t: f64) -> PathFrame {
        self.path
            .frame(progress, &self.position(t), &(self.v + self.a * t), &self.a)
    }
    /// The progress at `t`, tracked from `t = 0` in steps of 10 ms.
    fn progress_at(&self, t: f64) -> PathProgress {
        let mut progress = self.path.locate(&self.p0);
        let steps = (t / 0.01).ceil() as usize;
        for k in 1..=steps {
            progress = self
                .path
                .track(&progress, &self.position(t * k as f64 / steps as f64));
        }
        progress
    }
}

/// Central differences of the frame at `t` against its analytic rates.
fn check_rates(motion: &Motion, t: f64, label: &str) {
    let progress = motion.progress_at(t);
    let now = motion.frame_from(&progress, t);
    let h = 1e-5;
    let (before, after) = (
        motion.frame_from(&progress, t - h),
        motion.frame_from(&progress, t + h),
    );
    assert_eq!(
        before.progress.piece, after.progress.piece,
        "{label}: straddles a piece end"
    );
    let rate = |f: fn(&PathFrame) -> f64| (f(&after) - f(&before)) / (2.0 * h);
    let checks: [(&str, f64, f64); 6] = [
        ("e_dot", now.cross_track_rate, rate(|f| f.cross_track)),
        (
            "e_ddot",
            now.cross_track_accel,
            rate(|f| f.cross_track_rate),
        ),
        ("chi_dot", now.course_rate, rate(|f| f.course)),
        ("chi_ddot", now.course_accel, rate(|f| f.course_rate)),
        ("s_dot", now.along_track_rate, rate(|f| f.along_track)),
        (
            "s_dot formula",
            now.along_track_rate,
            tangent(&now).dot(&(motion.v + motion.a * t)) / (1.0 - now.curvature * now.cross_track),
        ),
    ];
    for (name, analytic, numeric) in checks {
        assert!(
            (analytic - numeric).abs() < 1e-6 * (1.0 + analytic.abs()),
            "{label}, t = {t}: {name} analytic {analytic}, numeric {numeric}"
        );
    }
    // χ̇ = κ ṡ*.
    assert!((now.course_rate - now.curvature * now.along_track_rate).abs() < 1e-12);
}

fn tangent(frame: &PathFrame) -> Vector2<f64> {
    Vector2::new(frame.course.cos(), frame.course.sin())
}

#[test]
fn every_piece_frame_matches_finite_differences() {
    let v = Vector2::new(0.3, -0.2);
    let a = Vector2::new(-0.04, 0.03);
    let cases = [
        ("line leg", circuit(), Vector2::new(2.0, -0.5), 1.0),
        ("left arc", circuit(), Vector2::new(5.7, 0.1), 0.5),
        (
            "ccw circle",
            circle([1.0, -2.0], 2.5, false),
            Vector2::new(3.0, 0.0),
            2.0,
        ),
        (
            "cw circle",
            circle([1.0, -2.0], 2.5, true),
            Vector2::new(-1.0, 0.5),
            2.0,
        ),
        (
            "right arc",
            route(&[[0.0, 0.0], [4.0, 0.0], [6.0, -3.0]], 1.5, false),
            Vector2::new(3.5, 0.3),
            0.8,
        ),
        (
            "sharp route leg",
            route(&[[0.0, 0.0], [4.0, 1.0], [6.0, -3.0]], 0.0, false),
            Vector2::new(1.0, 1.0),
            1.0,
        ),
    ];
    for (label, path, p0, t) in cases {
        let motion = Motion { path, p0, v, a };
        check_rates(&motion, t, label);
    }
}

#[test]
fn curvature_and_cross_track_signs_both_ways_round() {
    for clockwise in [false, true] {
        let path = circle([0.0, 0.0], 2.0, clockwise);
        let inside = Vector2::new(1.5, 0.0);
        let frame: PathFrame = path.frame(
            &path.locate(&inside),
            &inside,
            &Vector2::zeros(),
            &Vector2::zeros(),
        );
        let turn = if clockwise { -1.0 } else { 1.0 };
        // Counter-clockwise, the centre is to the left: positive curvature, and a point inside
        // is to the left (e > 0); clockwise both flip.
        assert_eq!(frame.curvature, turn / 2.0);
        assert!((frame.cross_track - turn * 0.5).abs() < 1e-15);
        // At the east point the course is north (ccw) or south (cw).
        assert!((frame.course - turn * PI / 2.0).abs() < 1e-15);
        // A robot moving along the course moves forward along the path.
        let p_dot = Vector2::new(0.0, 0.1 * turn);
        let moving = path.frame(&frame.progress, &inside, &p_dot, &Vector2::zeros());
        assert!(moving.along_track_rate > 0.0 && moving.course_rate * turn > 0.0);
    }
    // A route turning right then left.
    let path = route(
        &[[0.0, 0.0], [4.0, 0.0], [4.0, -4.0], [8.0, -4.0]],
        1.0,
        false,
    );
    let right = Vector2::new(3.5, -0.2);
    let on_right = path.frame(
        &path.locate(&right),
        &right,
        &Vector2::zeros(),
        &Vector2::zeros(),
    );
    assert_eq!((on_right.progress.piece, on_right.curvature), (1, -1.0));
    let left = Vector2::new(4.2, -3.5);
    let on_left = path.frame(
        &path.locate(&left),
        &left,
        &Vector2::zeros(),
        &Vector2::zeros(),
    );
    assert_eq!((on_left.progress.piece, on_left.curvature), (3, 1.0));
}

/// Walks `path` through `points(u)` for `u` from 0 to 1 in `steps` steps, tracking the
/// projection; returns the frames.
fn walk_laps(path: &Path, points: impl Fn(f64) -> Vector2<f64>, steps: usize) -> Vec<PathFrame> {
    let zero = Vector2::zeros();
    let mut progress = path.locate(&points(0.0));
    (0..=steps)
        .map(|k| {
            let p = points(k as f64 / steps as f64);
            let frame = path.frame(&progress, &p, &zero, &zero);
            progress = frame.progress;
            frame
        })
        .collect()
}

#[test]
fn the_course_is_unwrapped_over_three_laps() {
    // Three counter-clockwise laps of a circle, 0.3 m outside it.
    let radius = 3.0;
    let path = circle([0.0, 5.0], radius, false);
    let frames = walk_laps(
        &path,
        |u| {
            let angle = -PI / 2.0 + 6.0 * PI * u;
            Vector2::new(0.0, 5.0) + (radius + 0.3) * Vector2::new(angle.cos(), angle.sin())
        },
        20_000,
    );
    let (first, last) = (frames[0], frames[frames.len() - 1]);
    assert!((last.course - first.course - 6.0 * PI).abs() < 1e-9);
    assert!((last.along_track - first.along_track - 6.0 * PI * radius).abs() < 1e-9);
    let largest_jump = frames
        .windows(2)
        .map(|w| (w[1].course - w[0].course).abs())
        .fold(0.0, f64::max);
    assert!(largest_jump < 1e-2, "course jumped by {largest_jump}");
    assert!(frames.iter().all(|f| (f.cross_track + 0.3).abs() < 1e-12));

    // Three laps of the circuit, 0.2 m inside it: the course grows by 2π a lap, the
    // along-track position by the lap length, and the pieces come round in order.
    let path = circuit();
    let lap = path.lap_length().unwrap();
    assert!((lap - (2.0 * (4.0 + 2.0) + 2.0 * PI)).abs() < 1e-12);
    let frames = walk_laps(&path, |u| inside_circuit(3.0 * u, 0.2), 30_000);
    let (first, last) = (frames[0], frames[frames.len() - 1]);
    assert!(
        (last.course - first.course - 6.0 * PI).abs() < 1e-9,
        "{}",
        last.course
    );
    assert!((last.along_track - first.along_track - 3.0 * lap).abs() < 1e-9);
    for w in frames.windows(2) {
        let next = (w[0].progress.piece + 1) % 8;
        assert!(
            w[1].progress.piece == w[0].progress.piece || w[1].progress.piece == next,
            "{:?} -> {:?}",
            w[0].progress,
            w[1].progress
        );
        assert!((w[1].course - w[0].course).abs() < 1e-2);
    }
    assert!(frames.iter().all(|f| (f.cross_track - 0.2).abs() < 1e-9));
}

/// The point `offset` m inside the circuit after `laps` laps (a fraction of a lap is a
/// fraction of each piece's time), starting at the start of its first leg.
fn inside_circuit(laps: f64, offset: f64) -> Vector2<f64> {
    let r = 1.0 - offset;
    // (start, direction) of the legs and (centre, start angle) of the arcs, counter-clockwise.
    let legs = [
        ([1.0, offset], [4.0, 0.0]),
        ([6.0 - offset, 1.0], [0.0, 2.0]),
        ([5.0, 4.0 - offset], [-4.0, 0.0]),
        ([offset, 3.0], [0.0, -2.0]),
    ];
    let arcs = [
        ([5.0, 1.0], -PI / 2.0),
        ([5.0, 3.0], 0.0),
        ([1.0, 3.0], PI / 2.0),
        ([1.0, 1.0], PI),
    ];
    let piece = (laps.fract() * 8.0) as usize;
    let u = laps.fract() * 8.0 - piece as f64;
    if piece.is_multiple_of(2) {
        let (start, direction) = legs[piece / 2];
        Vector2::new(start[0] + u * direction[0], start[1] + u * direction[1])
    } else {
        let (centre, angle) = arcs[piece / 2];
        let angle = angle + u * PI / 2.0;
        Vector2::new(centre[0] + r * angle.cos(), centre[1] + r * angle.sin())
    }
}

#[test]
fn two_waypoints_are_the_straight_line() {
    let (from, to) = ([1.0, -2.0], [4.0, 2.0]);
    let line = Path::Straight { from, to };
    let two = route(&[from, to], 0.7, false);
    let (v, a) = (Vector2::new(0.3, 0.1), Vector2::new(-0.02, 0.05));
    for p in [[0.0, 0.0], [10.0, -3.0], [-20.0, 5.0], [2.5, 0.0]] {
        let p = Vector2::new(p[0], p[1]);
        let f: PathFrame = line.frame(&line.locate(&p), &p, &v, &a);
        let g = two.frame(&two.locate(&p), &p, &v, &a);
        for (x, y) in [
            (f.cross_track, g.cross_track),
            (f.cross_track_rate, g.cross_track_rate),
            (f.cross_track_accel, g.cross_track_accel),
            (f.along_track, g.along_track),
            (f.along_track_rate, g.along_track_rate),
            (f.course, g.course),
        ] {
            assert!((x - y).abs() < 1e-12, "{p:?}: {f:?} vs {g:?}");
        }
        assert_eq!(
            (g.course_rate, g.course_accel, g.curvature),
            (0.0, 0.0, 0.0)
        );
    }
}

#[test]
fn the_projection_is_tracked_not_searched() {
    // A hairpin: out along y = 0, back along y = 1.
    let path = route(
        &[[0.0, 0.0], [10.0, 0.0], [10.0, 1.0], [0.0, 1.0]],
        0.0,
        false,
    );
    let zero = Vector2::zeros();
    let drifting = Vector2::new(5.0, 0.6);
    // Searched, the point belongs to the return leg (0.4 m away)...
    assert_eq!(path.locate(&drifting).piece, 4);
    // ...tracked from the outbound leg, it stays there: the robot drifted off its leg.
    let outbound = path.locate(&Vector2::new(5.0, 0.1));
    assert_eq!(outbound.piece, 0);
    let frame: PathFrame = path.frame(&outbound, &drifting, &zero, &zero);
    assert_eq!(frame.progress.piece, 0);
    assert!((frame.cross_track - 0.6).abs() < 1e-15);

    // Round a sharp corner from outside: the leg switches once where the projection passes
    // the corner, and never back, even beyond both legs' ends (the corner's outside).
    let path = route(&[[0.0, 0.0], [4.0, 0.0], [4.0, 4.0]], 0.0, false);
    let motion = |k: usize| {
        let u = (k % 1000) as f64 / 1000.0;
        match k / 1000 {
            0 => Vector2::new(4.0 * u, -0.5),
            1 => {
                let angle = -PI / 2.0 + u * PI / 2.0;
                Vector2::new(4.0 + 0.5 * angle.cos(), 0.5 * angle.sin())
            }
            _ => Vector2::new(4.5, 4.0 * u),
        }
    };
    let mut progress = path.locate(&motion(0));
    let mut pieces = vec![progress.piece];
    for k in 0..3000 {
        progress = path.frame(&progress, &motion(k), &zero, &zero).progress;
        if pieces.last() != Some(&progress.piece) {
            pieces.push(progress.piece);
        }
    }
    assert_eq!(pieces, [0, 2]);
    // The course jumped by the turn at the switch.
    assert!((progress.piece_course - PI / 2.0).abs() < 1e-15);
    // Beyond the last point the route continues along its last leg.
    let beyond = Vector2::new(4.5, 10.0);
    let frame = path.frame(&progress, &beyond, &zero, &zero);
    assert_eq!(frame.progress.piece, 2);
    assert!((frame.along_track - 14.0).abs() < 1e-12);
    assert_eq!(path.route_end(), Some(8.0));
}

#[test]
fn the_centre_of_a_circle_gives_a_finite_frame() {
    for path in [
        circle([1.0, 2.0], 3.0, false),
        circle([1.0, 2.0], 3.0, true),
        // The corner arc's centre of a rounded route.
        route(&[[0.0, 0.0], [5.0, 0.0], [5.0, 5.0]], 2.0, false),
    ] {
        let centre = match path {
            Path::Circle { center, .. } => Vector2::new(center[0], center[1]),
            _ => Vector2::new(3.0, 2.0),
        };
        let near = centre + Vector2::new(0.3, -0.3);
        let v = Vector2::new(0.02, -0.01);
        let mut progress = path.locate(&near);
        // Walk onto the centre (and a hair beside it) from the held projection.
        for p in [centre, centre + Vector2::new(1e-9, 0.0), centre] {
            let frame = path.frame(&progress, &p, &v, &v);
            let numbers = [
                frame.cross_track,
                frame.cross_track_rate,
                frame.cross_track_accel,
                frame.along_track,
                frame.along_track_rate,
                frame.course,
                frame.course_rate,
                frame.course_accel,
            ];
            assert!(numbers.iter().all(|x| x.is_finite()), "{path:?}: {frame:?}");
            progress = frame.progress;
        }
    }
    // At the centre, the course is held at the last projection's.
    let path = circle([0.0, 0.0], 3.0, false);
    let east = Vector2::new(0.5, 0.0);
    let held = path.locate(&east);
    let frame = path.frame(
        &held,
        &Vector2::zeros(),
        &Vector2::zeros(),
        &Vector2::zeros(),
    );
    assert_eq!(frame.course, PI / 2.0);
    assert_eq!(frame.cross_track, 3.0);
}

fn invalid(path: Path) -> SnakeError {
    path.validate().expect_err("invalid geometry")
}

fn field(error: &SnakeError) -> String {
    error
        .field_path()
        .map(|f| f.to_string())
        .unwrap_or_default()
}

#[test]
fn invalid_geometry_names_the_field() {
    let cases: [(Path, &str); 9] = [
        (
            route(&[[0.0, 0.0]], 0.0, false),
            "controller.guidance.path.waypoints.points",
        ),
        (
            route(&[[0.0, 0.0], [1.0, 0.0]], 0.0, true),
            "controller.guidance.path.waypoints.points",
        ),
        (
            route(
                &[[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [2.0, 1.0]],
                0.0,
                false,
            ),
            "controller.guidance.path.waypoints.points[2]",
        ),
        (
            route(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 0.0]], 0.0, true),
            "controller.guidance.path.waypoints.points[0]",
        ),
        (
            route(&[[0.0, 0.0], [f64::NAN, 0.0]], 0.0, false),
            "controller.guidance.path.waypoints.points[1]",
        ),
        (
            route(&[[0.0, 0.0], [1.0, 0.0]], -1.0, false),
            "controller.guidance.path.waypoints.corner_radius",
        ),
        (
            route(&[[0.0, 0.0], [2.0, 0.0], [0.0, 0.0]], 0.0, false),
            "controller.guidance.path.waypoints.points[1]",
        ),
        (
            circle([0.0, 0.0], 0.0, false),
            "controller.guidance.path.circle.radius",
        ),
        (
            circle([f64::INFINITY, 0.0], 1.0, false),
            "controller.guidance.path.circle.center[0]",
        ),
    ];
    for (path, expected) in cases {
        let error = invalid(path);
        assert_eq!(field(&error), expected, "{path:?}: {error}");
    }

    // A corner radius that does not fit: the error says the largest that does. A square of
    // side 2 turns 90° at each corner: tan(45°) = 1, so each leg fits r + r <= 2.
    let square = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]];
    assert!(route(&square, 1.0, true).validate().is_ok());
    let error = invalid(route(&square, 1.2, true));
    assert_eq!(
        field(&error),
        "controller.guidance.path.waypoints.corner_radius"
    );
    match error {
        SnakeError::CornerRadiusTooLarge { largest, .. } => assert!((largest - 1.0).abs() < 1e-12),
        other => panic!("{other:?}"),
    }
    assert!(
        error
            .to_string()
            .contains("largest corner radius that fits every leg is 1")
    );
    // Open, the end legs have one arc each: r <= 2 fits the first and last legs, the middle
    // leg (two arcs) limits it to 1.
    assert!(route(&square, 1.0, false).validate().is_ok());
    assert!(route(&square, 1.01, false).validate().is_err());

    // Three collinear points with a corner radius: nothing to round, nothing to fit.
    let collinear = route(&[[0.0, 0.0], [1.0, 0.0], [3.0, 0.0]], 5.0, false);
    assert!(collinear.validate().is_ok());
    let p = Vector2::new(2.0, 0.5);
    let frame: PathFrame = collinear.frame(
        &collinear.locate(&p),
        &p,
        &Vector2::zeros(),
        &Vector2::zeros(),
    );
    assert!((frame.cross_track - 0.5).abs() < 1e-15 && (frame.along_track - 2.0).abs() < 1e-15);
}

/// Random routes (any number of points, any radius that fits, open or closed) and random,
/// hostile positions: every valid route tracks any finite position to a finite frame on one of
/// its pieces, continuous along a random walk, and an invalid one is refused. Nothing panics.
#[test]
fn random_routes_always_give_a_finite_tracked_frame() {
    let mut rng = Rng::new(10);
    let zero = Vector2::zeros();
    let mut valid = 0;
    let mut largest_jump = 0.0f64;
    for case in 0..400 {
        let count = 2 + (rng.next_u64() % 12) as usize;
        let points: Vec<[f64; 2]> = (0..count)
            .map(|_| [rng.uniform(-10.0, 10.0), rng.uniform(-10.0, 10.0)])
            .collect();
        let closed = count >= 3 && rng.next_u64().is_multiple_of(2);
        let sharp = route(&points, 0.0, closed);
        let radius = match sharp.validate() {
            Ok(()) => match route(&points, 1e9, closed).validate() {
                Err(SnakeError::CornerRadiusTooLarge { largest, .. }) => {
                    largest * rng.uniform(0.0, 1.0)
                }
                _ => rng.uniform(0.0, 3.0),
            },
            Err(_) => continue,
        };
        let path = route(&points, radius, closed);
        path.validate()
            .unwrap_or_else(|e| panic!("case {case}: {e}"));
        valid += 1;
        let mut p = Vector2::new(rng.uniform(-15.0, 15.0), rng.uniform(-15.0, 15.0));
        let mut progress = path.locate(&p);
        let mut previous = path.frame(&progress, &p, &zero, &zero);
        for _ in 0..300 {
            let step = Vector2::new(rng.uniform(-0.01, 0.01), rng.uniform(-0.01, 0.01));
            p += step;
            let frame = path.frame(&progress, &p, &step, &zero);
            assert!(frame.progress.piece < path.piece_count(), "case {case}");
            let numbers = [
                frame.cross_track,
                frame.cross_track_rate,
                frame.along_track,
                frame.along_track_rate,
                frame.course,
                frame.course_rate,
                frame.course_accel,
            ];
            assert!(
                numbers.iter().all(|x| x.is_finite()),
                "case {case}: {frame:?}"
            );
            largest_jump = largest_jump.max((frame.along_track - previous.along_track).abs());
            progress = frame.progress;
            previous = frame;
        }
        for far in [1e6, -1e9, 1e300] {
            let frame = path.frame(&progress, &Vector2::new(far, -far), &zero, &zero);
            assert!(frame.progress.piece < path.piece_count());
        }
        let nan = path.frame(&progress, &Vector2::new(f64::NAN, 0.0), &zero, &zero);
        assert!(nan.progress.piece < path.piece_count());
    }
    assert!(valid > 300, "only {valid} valid routes");
    // Steps of at most 1.5 cm move the projection by about as much (more only across the
    // outside of a sharp corner, by the distance to it): never by a far leg's worth.
    assert!(
        largest_jump < 1.0,
        "the projection jumped by {largest_jump} m"
    );
}
