//! Links the core's model and dynamics into a `no_std` artifact.
#![no_std]

use core::panic::PanicInfo;
use nalgebra::SVector;
use snake_core::{PlantState, RobotParams, rk4_step, snake};

#[panic_handler]
fn panic(_: &PanicInfo) -> ! {
    loop {}
}

/// One RK4 step of the paper's robot from a bent shape; returns `|q̇|` or NaN on error.
#[unsafe(no_mangle)]
pub extern "C" fn nostd_check_step(joint_angle: f64) -> f64 {
    let Ok(robot) = <snake!(4)>::new(RobotParams::paper()) else {
        return f64::NAN;
    };
    let mut q = SVector::<f64, 6>::zeros();
    q[0] = joint_angle;
    let x = PlantState { q, qd: SVector::zeros() };
    let torques = robot.partial_linearization(&x.q, &x.qd).joint_torques(&SVector::repeat(1.0));
    match rk4_step(0.0, &x, 1e-3, |_, s| robot.plant_rate(s, &torques)) {
        Ok(next) => next.qd.norm(),
        Err(_) => f64::NAN,
    }
}
