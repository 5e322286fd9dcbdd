//! The paper's robot (§VI): its model at the initial state and at a bent shape.
//!
//! Run: `cargo run --release --example paper`

use nalgebra::SVector;
use snakepf::{RobotParams, SnakeError, snake};

fn main() -> Result<(), SnakeError> {
    let robot = <snake!(4)>::new(RobotParams::paper())?;
    let q = SVector::<f64, 6>::from_column_slice(&[0.5, -0.3, 0.2, 0.0, 0.0, -5.0]);
    let qd = SVector::<f64, 6>::from_column_slice(&[0.1, 0.2, -0.1, 0.05, 0.01, 0.0]);
    println!("paper robot {:?}\nq = {}", robot.params(), q.transpose());
    println!("G(q) = {}", robot.metric(&q));
    println!("c(q, q̇) = {}", robot.coriolis(&q, &qd).transpose());
    println!(
        "F_diss(q, q̇) = {}",
        robot.dissipative_force(&q, &qd).transpose()
    );
    println!("β(q) = {}", robot.beta(&q).transpose());
    Ok(())
}
