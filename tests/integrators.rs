//! The integrators: RK4's order, Dormand–Prince's error estimate and its step-size control.

use nalgebra::SVector;
use snakepf::{AdaptiveStepper, PlantState, SnakeError, Tolerances, dormand_prince_step, rk4_step};

/// The harmonic oscillator `q̈ = −q` as a plant state: exact solution `q = cos t`.
fn oscillator(_: f64, x: &PlantState<1>) -> Result<PlantState<1>, SnakeError> {
    Ok(PlantState { q: x.qd, qd: -x.q })
}

fn start() -> PlantState<1> {
    PlantState {
        q: SVector::from([1.0]),
        qd: SVector::from([0.0]),
    }
}

fn rk4_error(h: f64) -> f64 {
    let steps = (1.0 / h).round() as usize;
    let mut x = start();
    for k in 0..steps {
        x = rk4_step(k as f64 * h, &x, h, oscillator).unwrap();
    }
    (x.q[0] - 1.0f64.cos()).abs()
}

#[test]
fn rk4_is_fourth_order() {
    let ratio = rk4_error(0.02) / rk4_error(0.01);
    assert!((ratio - 16.0).abs() < 0.5, "error ratio {ratio}");
}

#[test]
fn dormand_prince_estimates_its_error() {
    let tol = Tolerances {
        rtol: 1e-10,
        atol: 1e-12,
    };
    let (small, small_error) = dormand_prince_step(0.0, &start(), 0.01, tol, oscillator).unwrap();
    assert!((small.q[0] - 0.01f64.cos()).abs() < 1e-13);
    let (_, large_error) = dormand_prince_step(0.0, &start(), 0.5, tol, oscillator).unwrap();
    assert!(
        small_error < 1.0 && large_error > 1.0,
        "{small_error} {large_error}"
    );
    // The estimate is the local error of the embedded fourth-order solution, O(h⁵); at these
    // step sizes halving h divides it by 16 to 32 (the O(h⁶) term still counts here).
    let (_, coarse) = dormand_prince_step(0.0, &start(), 0.04, tol, oscillator).unwrap();
    let (_, fine) = dormand_prince_step(0.0, &start(), 0.02, tol, oscillator).unwrap();
    let ratio = coarse / fine;
    assert!(ratio > 16.0 && ratio < 36.0, "{ratio}");
}

#[test]
fn the_adaptive_stepper_reaches_the_event_and_meets_the_tolerance() {
    let tol = Tolerances {
        rtol: 1e-9,
        atol: 1e-12,
    };
    let mut stepper = AdaptiveStepper::new(tol, 1e-9, 0.5, 0.5);
    let (mut x, mut t, mut rejected) = (start(), 0.0, 0);
    while t < 2.0 {
        match stepper.step(t, &x, 2.0, oscillator).unwrap() {
            Some((next, time)) => (x, t) = (next, time),
            None => rejected += 1,
        }
    }
    assert_eq!(t, 2.0, "lands on the event exactly");
    assert!((x.q[0] - 2.0f64.cos()).abs() < 1e-8);
    assert!(rejected >= 1, "the first 0.5 s step is too long for 1e-9");
}

#[test]
fn the_adaptive_stepper_reports_a_collapse() {
    let tol = Tolerances {
        rtol: 1e-15,
        atol: 1e-300,
    };
    // A right-hand side with a jump at t = 0.1 (a discontinuity defeats error control).
    let jump = |t: f64, _: &PlantState<1>| {
        Ok(PlantState {
            q: SVector::from([if t < 0.1 { 0.0 } else { 1e6 }]),
            qd: SVector::zeros(),
        })
    };
    let mut stepper = AdaptiveStepper::new(tol, 1e-6, 0.05, 0.05);
    let (mut x, mut t) = (start(), 0.0);
    let error = loop {
        match stepper.step(t, &x, 1.0, jump) {
            Ok(Some((next, time))) => (x, t) = (next, time),
            Ok(None) => {}
            Err(error) => break error,
        }
    };
    assert!(
        matches!(error, SnakeError::Diverged { quantity, time, .. } if quantity.contains("min_step") && (0.09..0.11).contains(&time)),
        "{error:?}"
    );
}
