//! The paper's robot and controller on curved paths: a route of two points is the straight
//! line, a huge circle is its tangent line, the plain LOS law's steady offset on a circle and
//! what integral LOS and the course preview do about it, the circuit lap after lap without the
//! projection jumping, the centre of a circle, and the controller's state in sampled use.

use nalgebra::{SVector, Vector2};
use snakepf::{
    Compensator, ControlMode, Controller, ControllerState, Path, Sample, Scenario, Waypoints, run,
};

type Paper = Scenario<4, 3, 6>;

/// The mean cross-track error and its largest deviation from the mean over the samples after
/// `from` s.
fn steady_offset(samples: &[Sample<3, 6>], from: f64) -> (f64, f64) {
    let errors: Vec<f64> = samples
        .iter()
        .filter(|s| s.t >= from)
        .map(|s| s.output.heading.frame.cross_track)
        .collect();
    let mean = errors.iter().sum::<f64>() / errors.len() as f64;
    let spread = errors.iter().map(|e| (e - mean).abs()).fold(0.0, f64::max);
    (mean, spread)
}

/// The `circle` preset with the paper's guidance law (no preview), output every 0.5 s.
fn paper_law_on_the_circle(duration: f64) -> Paper {
    let mut scenario = Paper::circle();
    scenario.controller.guidance.course_preview = 0.0;
    scenario.simulation.duration = duration;
    scenario.simulation.output_interval = 0.5;
    scenario
}

#[test]
fn a_route_of_two_points_is_the_straight_line() {
    let mut line = Paper::paper();
    line.simulation.duration = 20.0;
    let mut route = line;
    route.controller.guidance.path = Path::Waypoints {
        points: Waypoints::from_array([[0.0, 0.0], [1.0, 0.0]]),
        corner_radius: 0.5,
        closed: false,
    };
    let (a, b) = (run(&line), run(&route));
    a.outcome.unwrap();
    b.outcome.unwrap();
    assert_eq!(a.samples.len(), b.samples.len());
    for (x, y) in a.samples.iter().zip(&b.samples) {
        let difference = (x.state.plant.q - y.state.plant.q)
            .amax()
            .max((x.output.torques - y.output.torques).amax())
            .max((x.output.heading.theta - y.output.heading.theta).abs());
        assert!(difference < 1e-12, "t = {}: {difference}", x.t);
    }
}

#[test]
fn a_huge_circle_is_its_tangent_line() {
    // The paper's x-axis is the tangent of this circle at the origin (its south point, where
    // counter-clockwise travel heads +x); over 60 s the robot covers about 1 m of it.
    let mut line = Paper::paper();
    line.simulation.duration = 60.0;
    let mut circle = line;
    circle.controller.guidance.path = Path::Circle {
        center: [0.0, 1e5],
        radius: 1e5,
        clockwise: false,
    };
    let (a, b) = (run(&line), run(&circle));
    a.outcome.unwrap();
    b.outcome.unwrap();
    // (The along-track positions differ by where they are measured from.)
    let (e0, f0) = (
        a.samples[0].output.heading.frame.along_track,
        b.samples[0].output.heading.frame.along_track,
    );
    for (x, y) in a.samples.iter().zip(&b.samples) {
        let (e, f) = (x.output.heading.frame, y.output.heading.frame);
        assert!((e.cross_track - f.cross_track).abs() < 1e-4, "t = {}", x.t);
        // The curvature 1e-5 /m turns the reference by about 1e-5 rad over the metre
        // travelled; the sliding-mode joints amplify that tenfold.
        assert!((x.output.heading.theta - y.output.heading.theta).abs() < 1e-4);
        assert!(
            (x.state.plant.q - y.state.plant.q).amax() < 1e-3,
            "t = {}",
            x.t
        );
        assert!(((e.along_track - e0) - (f.along_track - f0)).abs() < 1e-4);
    }
}

#[test]
fn the_paper_law_settles_outside_a_circle() {
    // Radius 3 m, Δ = 3 m: the head steers along the circle while the centre of mass, 0.3 m
    // behind it, lags outside: the robot settles 0.28 m outside (see docs/model.md §6).
    let result = run(&paper_law_on_the_circle(1000.0));
    result.outcome.unwrap();
    let (mean, spread) = steady_offset(&result.samples, 800.0);
    assert!((-0.30..-0.25).contains(&mean), "offset {mean}");
    assert!(spread < 0.01, "not steady: ±{spread}");
}

#[test]
fn the_course_preview_removes_the_offset() {
    // The `circle` preset: the course previewed 0.3 m ahead (centre of mass to head).
    let mut scenario = Paper::circle();
    scenario.simulation.duration = 1000.0;
    scenario.simulation.output_interval = 0.5;
    let result = run(&scenario);
    result.outcome.unwrap();
    let (mean, spread) = steady_offset(&result.samples, 800.0);
    assert!(
        mean.abs() < 0.01 && spread < 0.01,
        "offset {mean} ± {spread}"
    );
}

#[test]
fn integral_los_reduces_the_offset_slowly() {
    let mut scenario = paper_law_on_the_circle(2400.0);
    scenario.controller.guidance.integral_gain = 0.05;
    let result = run(&scenario);
    result.outcome.unwrap();
    // Still swinging at 600 s, within a centimetre after 2200 s.
    let early = steady_offset(
        &result
            .samples
            .iter()
            .filter(|s| s.t <= 600.0)
            .copied()
            .collect::<Vec<_>>(),
        400.0,
    );
    assert!(early.1 > 0.2, "{early:?}");
    let (mean, spread) = steady_offset(&result.samples, 2200.0);
    assert!(
        mean.abs() < 0.01 && spread < 0.01,
        "offset {mean} ± {spread}"
    );
    // The integral state is part of the loop: it ends where it stands in for the plain law's
    // offset, σ e_int ≈ e_plain ≈ −0.28 m.
    let e_int = result.samples.last().unwrap().state.los_integral.unwrap();
    assert!(
        (0.05 * e_int + 0.28).abs() < 0.05,
        "sigma e_int = {}",
        0.05 * e_int
    );
}

#[test]
fn anti_windup_lets_integral_los_converge_sooner() {
    // The same law with its integral term limited to 0.4 m: within a centimetre by 1000 s.
    let mut scenario = paper_law_on_the_circle(1200.0);
    scenario.controller.guidance.integral_gain = 0.1;
    scenario.controller.guidance.integral_limit = Some(0.4);
    let result = run(&scenario);
    result.outcome.unwrap();
    let (mean, spread) = steady_offset(&result.samples, 1000.0);
    assert!(
        mean.abs() < 0.01 && spread < 0.015,
        "offset {mean} ± {spread}"
    );
    let largest = result
        .samples
        .iter()
        .map(|s| (0.1 * s.state.los_integral.unwrap()).abs())
        .fold(0.0, f64::max);
    assert!(
        largest <= 0.4 + 1e-3,
        "the integral term reached {largest} m"
    );
}

#[test]
fn round_the_circuit_lap_after_lap_without_jumps() {
    let result = run(&Paper::circuit());
    result.outcome.unwrap();
    let summary = result.summary();
    assert_eq!(summary.laps, Some(2));
    let entry = summary.path_entry_time.unwrap();
    assert!(entry < 400.0, "{entry}");
    // Per leg, once on the path: small cross-track errors on every leg.
    let mut squares = [0.0; 4];
    let mut counts = [0usize; 4];
    let mut largest = [0.0f64; 4];
    for pair in result.samples.windows(2) {
        let (a, b) = (pair[0].output.heading.frame, pair[1].output.heading.frame);
        // The projection moves on smoothly: to a neighbouring piece at most, never to a far leg.
        let (from, to) = (a.progress.piece, b.progress.piece);
        assert!(
            to == from || to == (from + 1) % 8 || from == (to + 1) % 8,
            "piece {from} -> {to} at {}",
            pair[1].t
        );
        let to = b.progress.leg();
        assert!(
            (b.along_track - a.along_track).abs() < 0.01,
            "t = {}",
            pair[1].t
        );
        assert!((b.course - a.course).abs() < 0.05, "t = {}", pair[1].t);
        if pair[1].t > entry + 100.0 {
            squares[to] += b.cross_track * b.cross_track;
            counts[to] += 1;
            largest[to] = largest[to].max(b.cross_track.abs());
        }
    }
    for leg in 0..4 {
        let rms = (squares[leg] / counts[leg] as f64).sqrt();
        assert!(
            rms < 0.03 && largest[leg] < 0.08,
            "leg {leg}: rms {rms}, max {}",
            largest[leg]
        );
    }
    // The course is unwrapped: after two laps and a bit, the head has turned by more than 4π.
    let last = result.samples.last().unwrap();
    assert!(last.output.heading.frame.course > 4.0 * core::f64::consts::PI);
    // ...and so has θ_N, within the gait's swing of the course.
    let theta_n = last.state.plant.q[3];
    assert!(
        (theta_n - last.output.heading.frame.course).abs() < 1.0,
        "theta_N = {theta_n}"
    );
    assert!(last.output.head_error.abs() < 0.2);
}

#[test]
fn at_the_centre_of_a_circle_the_controller_does_not_divide_by_zero() {
    let scenario = Paper::circle();
    let controller =
        Controller::<4, 3, 6>::new(scenario.robot, scenario.controller, Compensator::default())
            .unwrap();
    let mut q = SVector::<f64, 6>::zeros();
    q[5] = 5.0; // the centre
    let qd = SVector::<f64, 6>::from_column_slice(&[0.1, -0.1, 0.05, 0.02, 0.01, 0.0]);
    let out = controller
        .evaluate(1.0, &q, &qd, &ControllerState::default())
        .unwrap();
    assert!(out.torques.iter().all(|t| t.is_finite()));
    assert!(out.heading.theta.is_finite() && out.heading.theta_ddot.is_finite());
    // A run that starts at the centre leaves it and finds the circle.
    let mut from_the_centre = scenario;
    from_the_centre.initial.q[5] = 5.0;
    from_the_centre.simulation.duration = 400.0;
    let result = run(&from_the_centre);
    result.outcome.unwrap();
    let last = result.samples.last().unwrap().output.heading.frame;
    assert!(last.cross_track.abs() < 1.0, "{last:?}");
}

#[test]
fn the_controller_carries_its_progress_from_step_to_step() {
    // Sampled control at 10 ms round the circuit: the controller's own state, as firmware runs
    // it, and the run's, agree on the leg.
    let mut scenario = Paper::circuit();
    scenario.simulation.control = ControlMode::Sampled { period: 0.01 };
    scenario.simulation.duration = 600.0;
    let result = run(&scenario);
    result.outcome.unwrap();
    let legs: Vec<usize> = result
        .samples
        .iter()
        .map(|s| s.output.heading.frame.progress.leg())
        .collect();
    assert_eq!(legs[0], 0);
    assert!(legs.contains(&1), "never reached the second leg");

    let mut controller =
        Controller::<4, 3, 6>::new(scenario.robot, scenario.controller, Compensator::default())
            .unwrap();
    assert_eq!(controller.state().progress, None);
    let sample = &result.samples[result.samples.len() / 2];
    let (q, qd) = (sample.state.plant.q, sample.state.plant.qd);
    let first = controller.step(sample.t, &q, &qd, 0.01).unwrap();
    let progress = controller.state().progress.unwrap();
    assert_eq!(progress, first.heading.frame.progress);
    assert_eq!(progress.leg(), sample.output.heading.frame.progress.leg());
    // A state from elsewhere must name one of this path's pieces.
    let mut foreign = *controller.state();
    foreign.progress = Some(snakepf::PathProgress {
        piece: 8,
        ..progress
    });
    assert!(controller.set_state(foreign).is_err());
    // Tracking from the controller's state at the same position keeps the same projection.
    let position = Vector2::new(q[4], q[5]);
    assert_eq!(
        scenario
            .controller
            .guidance
            .path
            .track(&progress, &position),
        progress
    );
}
