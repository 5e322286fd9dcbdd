//! Where does the paper's assumption A.II (`β_i < 0` for every joint, in every shape) hold?
//!
//! For `N = 2..=10` (the paper's link proportions), finds by bisection the largest box
//! `|φ_i| <= a` in which every `β_i < 0`, searching each box from all its corners with a
//! coordinate hill-climb on `max_i β_i`, and prints the shape where it first fails.
//!
//! Run: `cargo run --release --example beta_region`

use nalgebra::SVector;
use snakepf::{RobotParams, Snake, SnakeError};

/// The largest `max_i β_i` found in the box `|φ_i| <= a`, with the shape that attains it.
fn worst_shape<const N: usize, const J: usize, const D: usize>(
    robot: &Snake<N, J, D>,
    a: f64,
) -> (f64, SVector<f64, D>) {
    let mut best = (f64::NEG_INFINITY, SVector::zeros());
    for corner in 0..(1u32 << J) {
        let mut q = SVector::<f64, D>::zeros();
        for i in 0..J {
            q[i] = if corner >> i & 1 == 1 { a } else { -a };
        }
        let mut value = robot.beta(&q).max();
        let mut step = a / 4.0;
        while step > 1e-5 {
            let mut improved = false;
            for i in 0..J {
                for direction in [-1.0, 1.0] {
                    let mut trial = q;
                    trial[i] = (trial[i] + direction * step).clamp(-a, a);
                    let trial_value = robot.beta(&trial).max();
                    if trial_value > value {
                        (value, q, improved) = (trial_value, trial, true);
                    }
                }
            }
            if !improved {
                step /= 2.0;
            }
        }
        if value > best.0 {
            best = (value, q);
        }
    }
    best
}

fn report<const N: usize, const J: usize, const D: usize>() -> Result<(), SnakeError> {
    let robot = Snake::<N, J, D>::new(RobotParams {
        n_links: N,
        ..RobotParams::paper()
    })?;
    let pi = core::f64::consts::PI;
    if worst_shape(&robot, pi).0 < 0.0 {
        println!("{N:>3} | holds for every shape");
        return Ok(());
    }
    let (mut holds, mut fails) = (0.0, pi);
    while fails - holds > 1e-6 {
        let mid = 0.5 * (holds + fails);
        if worst_shape(&robot, mid).0 < 0.0 {
            holds = mid
        } else {
            fails = mid
        }
    }
    let (_, shape) = worst_shape(&robot, fails);
    let joints: Vec<String> = shape.iter().take(J).map(|x| format!("{x:+.3}")).collect();
    println!(
        "{N:>3} | {holds:.4} rad ({:5.1}°) | [{}]",
        holds.to_degrees(),
        joints.join(", ")
    );
    Ok(())
}

fn main() -> Result<(), SnakeError> {
    println!("  N | A.II holds for all |φ_i| <= a | first failing shape φ (β_1 reaches 0)");
    report::<2, 1, 4>()?;
    report::<3, 2, 5>()?;
    report::<4, 3, 6>()?;
    report::<5, 4, 7>()?;
    report::<6, 5, 8>()?;
    report::<7, 6, 9>()?;
    report::<8, 7, 10>()?;
    report::<9, 8, 11>()?;
    report::<10, 9, 12>()
}
