//! The paper's assumption A.II, `β_i(φ) < 0` for every joint in every shape, tested rather than
//! assumed. It holds for `N = 2`; for `N >= 3` it fails once the tail curls back on itself
//! (the first failures, found by `cargo run --release --example beta_region`, have the tail joints
//! summing to ±π, and it is `β_1`, the tail joint's, that changes sign). These tests pin the box
//! `|φ_i| <= a(N)` where it holds, and a shape outside it where it fails.

mod common;

use common::Rng;
use nalgebra::SVector;
use snakepf::{RobotParams, Snake};

/// `(N, a(N), first failing shape)` from `examples/beta_region.rs` (paper link proportions,
/// `J / (m l²) = 0.32`); `a` rounded down, the shape's nonzero tail joints as printed.
const REGIONS: [(usize, f64, &[f64]); 8] = [
    (3, 2.2828, &[-2.283, -0.859]),
    (4, 1.6268, &[-1.627, -1.515]),
    (5, 1.2344, &[-1.234, -1.234, -0.673]),
    (6, 0.9964, &[-0.996, -0.996, -0.996, -0.152]),
    (7, 0.8377, &[-0.838, -0.838, -0.838, -0.629]),
    (8, 0.7201, &[-0.720, -0.720, -0.720, -0.720, -0.261]),
    (9, 0.6324, &[-0.632, -0.632, -0.632, -0.632, -0.612]),
    (
        10,
        0.5634,
        &[-0.563, -0.563, -0.563, -0.563, -0.563, -0.325],
    ),
];

fn paper_robot<const N: usize, const J: usize, const D: usize>() -> Snake<N, J, D> {
    Snake::new(RobotParams {
        n_links: N,
        ..RobotParams::paper()
    })
    .unwrap()
}

fn check_region<const N: usize, const J: usize, const D: usize>(seed: u64) {
    let robot = paper_robot::<N, J, D>();
    let &(_, a, failing) = REGIONS.iter().find(|(n, _, _)| *n == N).unwrap();
    let mut rng = Rng::new(seed);
    // Inside the box (random shapes and all corners): A.II holds.
    for sample in 0..(5000 + (1usize << J)) {
        let mut q = SVector::<f64, D>::zeros();
        for i in 0..J {
            q[i] = if sample < 1 << J {
                if sample >> i & 1 == 1 { a } else { -a }
            } else {
                rng.uniform(-a, a)
            };
        }
        q[J] = rng.uniform(-3.0, 3.0);
        let beta = robot.beta(&q);
        assert!(
            beta.max() < 0.0,
            "N={N}: β = {beta} at φ = {}",
            q.fixed_rows::<J>(0)
        );
    }
    // Just past the first failing shape (its tail curled 5% further): β_1 > 0, A.II fails.
    let mut q = SVector::<f64, D>::zeros();
    for (i, phi) in failing.iter().enumerate() {
        q[i] = 1.05 * phi;
    }
    let beta = robot.beta(&q);
    assert!(
        beta[0] > 0.0,
        "N={N}: expected β_1 > 0 at φ = {}, got β = {beta}",
        q.fixed_rows::<J>(0)
    );
}

#[test]
fn assumption_a2_holds_in_the_pinned_box_and_fails_beyond() {
    check_region::<3, 2, 5>(3);
    check_region::<4, 3, 6>(4);
    check_region::<5, 4, 7>(5);
    check_region::<6, 5, 8>(6);
    check_region::<7, 6, 9>(7);
    check_region::<8, 7, 10>(8);
    check_region::<9, 8, 11>(9);
    check_region::<10, 9, 12>(10);
}

#[test]
fn assumption_a2_holds_everywhere_for_two_links() {
    let robot = paper_robot::<2, 1, 4>();
    let mut rng = Rng::new(2);
    for _ in 0..10_000 {
        let q = SVector::<f64, 4>::new(
            rng.uniform(-core::f64::consts::PI, core::f64::consts::PI),
            rng.uniform(-3.0, 3.0),
            0.0,
            0.0,
        );
        assert!(robot.beta(&q)[0] < 0.0);
    }
}
