//! Line-of-sight guidance along any straight line (eq. (59)): the sign of the cross-track
//! error, the course, and the analytic derivatives of `θ_ref` against finite differences.

use nalgebra::Vector2;
use snakepf::{Guidance, HeadingReference, Path};

fn line(from: [f64; 2], to: [f64; 2]) -> Guidance {
    Guidance {
        look_ahead: 2.0,
        path: Path::Straight { from, to },
        ..Guidance::paper()
    }
}

/// The plain LOS heading at `p` moving with `ṗ`, `p̈`.
fn heading(
    guidance: &Guidance,
    p: &Vector2<f64>,
    p_dot: &Vector2<f64>,
    p_ddot: &Vector2<f64>,
) -> HeadingReference {
    let path = &guidance.path;
    guidance.heading(path.frame(&path.locate(p), p, p_dot, p_ddot), 0.0)
}

#[test]
fn cross_track_error_is_positive_to_the_left_of_travel() {
    let zero = Vector2::zeros();
    for (from, to, left, course) in [
        ([0.0, 0.0], [1.0, 0.0], [0.5, 1.0], 0.0),
        ([0.0, 0.0], [-1.0, 0.0], [0.5, -1.0], core::f64::consts::PI),
        (
            [1.0, 1.0],
            [2.0, 2.0],
            [0.0, 1.0],
            core::f64::consts::FRAC_PI_4,
        ),
        (
            [0.0, 0.0],
            [0.0, -3.0],
            [1.0, 0.0],
            -core::f64::consts::FRAC_PI_2,
        ),
    ] {
        let guidance = line(from, to);
        let p = Vector2::new(left[0], left[1]);
        let here = heading(&guidance, &p, &zero, &zero);
        assert!(here.frame.cross_track > 0.0, "{from:?}→{to:?}: {here:?}");
        assert!((here.frame.course - course).abs() < 1e-12);
        // Left of the path, LOS steers right of the course (towards the path).
        assert!(here.theta < course);
        // The mirror point is to the right, with the opposite error and correction.
        let mirror = heading(&guidance, &(2.0 * project(&guidance, &p) - p), &zero, &zero);
        assert!((mirror.frame.cross_track + here.frame.cross_track).abs() < 1e-12);
        assert!((mirror.theta - course + (here.theta - course)).abs() < 1e-12);
    }
}

/// The foot of the perpendicular from `p` to the guidance line.
fn project(guidance: &Guidance, p: &Vector2<f64>) -> Vector2<f64> {
    let Path::Straight { from, to } = guidance.path else {
        unreachable!("a straight line")
    };
    let (a, b) = (Vector2::new(from[0], from[1]), Vector2::new(to[0], to[1]));
    let t = (b - a).normalize();
    a + t * t.dot(&(p - a))
}

#[test]
fn the_paper_law_on_the_x_axis() {
    let guidance = Guidance::paper();
    let zero = Vector2::zeros();
    for y in [-5.0, -1.0, 0.0, 0.3, 4.0] {
        let here = heading(&guidance, &Vector2::new(7.0, y), &zero, &zero);
        assert!((here.theta - (-(y / 3.0_f64).atan())).abs() < 1e-15);
        assert_eq!(here.frame.along_track, 7.0);
    }
}

#[test]
fn heading_rates_match_finite_differences() {
    // p(t) = p0 + v t + a t²/2 along a line at an arbitrary angle.
    let guidance = line([0.5, -1.0], [2.0, 0.3]);
    let (p0, v, a) = (
        Vector2::new(-1.0, 2.0),
        Vector2::new(0.3, -0.4),
        Vector2::new(-0.05, 0.02),
    );
    let at = |t: f64| {
        heading(
            &guidance,
            &(p0 + v * t + a * (0.5 * t * t)),
            &(v + a * t),
            &a,
        )
    };
    let h = 1e-4;
    for t in [0.0, 1.0, 5.0] {
        let now = at(t);
        let theta_dot = (at(t + h).theta - at(t - h).theta) / (2.0 * h);
        let theta_ddot = (at(t + h).theta_dot - at(t - h).theta_dot) / (2.0 * h);
        assert!(
            (now.theta_dot - theta_dot).abs() < 1e-8,
            "{t}: {}",
            now.theta_dot - theta_dot
        );
        assert!((now.theta_ddot - theta_ddot).abs() < 1e-8, "{t}");
        let e_dot = (at(t + h).frame.cross_track - at(t - h).frame.cross_track) / (2.0 * h);
        assert!((now.frame.cross_track_rate - e_dot).abs() < 1e-9);
    }
}

/// Integral LOS and the course preview on a circle: `θ̇_ref`, `θ̈_ref` and `ė_int` against
/// finite differences, with `e_int(t)` integrated along the motion.
#[test]
fn integral_and_preview_rates_match_finite_differences() {
    let guidance = Guidance {
        look_ahead: 2.0,
        path: Path::Circle {
            center: [0.0, 4.0],
            radius: 3.0,
            clockwise: false,
        },
        integral_gain: 0.3,
        integral_limit: None,
        course_preview: 0.3,
    };
    let (p0, v, a) = (
        Vector2::new(0.5, -0.5),
        Vector2::new(0.3, 0.1),
        Vector2::new(-0.02, 0.04),
    );
    let path = guidance.path;
    let frame = |t: f64| {
        let p = p0 + v * t + a * (0.5 * t * t);
        path.frame(&path.locate(&p), &p, &(v + a * t), &a)
    };
    // e_int(t) by RK4 from e_int(0) = 0.4, in steps of 1e-3 s.
    let integral_at = |t: f64| {
        let steps = (t / 1e-3).round().max(1.0) as usize;
        let h = t / steps as f64;
        let rate = |s: f64, i: f64| guidance.heading(frame(s), i).integral_rate;
        (0..steps).fold(0.4, |i, k| {
            let s = k as f64 * h;
            let k1 = rate(s, i);
            let k2 = rate(s + h / 2.0, i + h / 2.0 * k1);
            let k3 = rate(s + h / 2.0, i + h / 2.0 * k2);
            let k4 = rate(s + h, i + h * k3);
            i + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        })
    };
    let at = |t: f64| guidance.heading(frame(t), integral_at(t));
    let h = 1e-3;
    for t in [1.0, 4.0] {
        let now = at(t);
        let (before, after) = (at(t - h), at(t + h));
        let theta_dot = (after.theta - before.theta) / (2.0 * h);
        let theta_ddot = (after.theta_dot - before.theta_dot) / (2.0 * h);
        let integral_rate = (integral_at(t + h) - integral_at(t - h)) / (2.0 * h);
        assert!(
            (now.theta_dot - theta_dot).abs() < 1e-6,
            "{t}: {} vs {theta_dot}",
            now.theta_dot
        );
        assert!(
            (now.theta_ddot - theta_ddot).abs() < 1e-6,
            "{t}: {} vs {theta_ddot}",
            now.theta_ddot
        );
        assert!((now.integral_rate - integral_rate).abs() < 1e-8, "{t}");
        // The preview turns the course by L/R ahead on the circle.
        assert!(
            (now.theta - (now.frame.course + 0.3 / 3.0)
                + (frame(t).cross_track + 0.3 * integral_at(t)).atan2(2.0))
            .abs()
                < 1e-12
        );
    }
}
