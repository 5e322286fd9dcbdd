//! Links the core's model, controller and closed-loop simulation into a `no_std` artifact.
#![no_std]

use core::panic::PanicInfo;
use snake_core::{
    Compensator, Controller, ControllerConfig, PlantState, RobotParams, Scenario, Snake,
    SummaryBuilder, rk4_step, simulate,
};

#[panic_handler]
fn panic(_: &PanicInfo) -> ! {
    loop {}
}

/// The paper's robot: one control step, then a short closed-loop run; returns the torque norm
/// plus the final cross-track error, or NaN on error.
#[unsafe(no_mangle)]
pub extern "C" fn nostd_check_step(t: f64) -> f64 {
    let Ok(mut controller) =
        Controller::<4, 3, 6>::new(RobotParams::paper(), ControllerConfig::paper(), Compensator::default())
    else {
        return f64::NAN;
    };
    let mut scenario = Scenario::<4, 3, 6>::paper();
    let Ok(output) = controller.step(t, &scenario.initial.q, &scenario.initial.qd, 1e-3) else {
        return f64::NAN;
    };
    scenario.simulation.duration = 1.0;
    let mut summary = SummaryBuilder::new(0.01, 0.05);
    match simulate(&scenario, |sample| summary.observe(sample)) {
        Ok(_) => output.torques.norm() + summary.finish().final_cross_track,
        Err(_) => f64::NAN,
    }
}

/// The same robot in single precision, as on an FPU without doubles: one `f32` control step
/// and one `f32` RK4 step of the plant under its torques; returns the head angle after the
/// step, or NaN on error.
#[unsafe(no_mangle)]
pub extern "C" fn nostd_check_step_f32(t: f32) -> f32 {
    let Ok(mut controller) = Controller::<4, 3, 6, f32>::new(
        RobotParams::paper(),
        ControllerConfig::paper(),
        Compensator::default(),
    )
    else {
        return f32::NAN;
    };
    let Ok(plant) = Snake::<4, 3, 6, f32>::new(RobotParams::paper()) else {
        return f32::NAN;
    };
    let initial = Scenario::<4, 3, 6>::paper().initial;
    let x = PlantState { q: initial.q.map(|v| v as f32), qd: initial.qd.map(|v| v as f32) };
    let Ok(output) = controller.step(t, &x.q, &x.qd, 1e-3) else {
        return f32::NAN;
    };
    match rk4_step(t, &x, 1e-3, |_, s: &PlantState<6, f32>| plant.plant_rate(s, &output.torques)) {
        Ok(next) => next.q[3],
        Err(_) => f32::NAN,
    }
}
