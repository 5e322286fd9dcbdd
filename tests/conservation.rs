//! Physical invariants along trajectories: conservation without friction, the power balance with
//! friction.

mod common;

use common::{Rng, random_params};
use nalgebra::SVector;
use snakepf::{PlantState, RobotParams, Snake, rk4_step};

/// Without friction or torque, 10 s of fine RK4 keep energy, linear momentum and angular momentum
/// about the CM to a relative drift below 1e-8.
fn conserves<const N: usize, const J: usize, const D: usize>(seed: u64) {
    let mut rng = Rng::new(seed);
    let params = RobotParams {
        ct: 0.0,
        cn: 0.0,
        ..random_params(&mut rng, N)
    };
    let robot = Snake::<N, J, D>::new(params).unwrap();
    let mut x = PlantState {
        q: rng.vector::<D>(-1.0, 1.0),
        qd: rng.vector::<D>(-1.0, 1.0),
    };
    let zero = SVector::<f64, J>::zeros();
    let (e0, p0, l0) = (
        robot.kinetic_energy(&x.q, &x.qd),
        robot.linear_momentum(&x.qd),
        robot.angular_momentum(&x.q, &x.qd),
    );
    let (h, steps) = (2e-4, 50_000);
    for step in 0..steps {
        x = rk4_step(step as f64 * h, &x, h, |_, s| robot.plant_rate(s, &zero)).unwrap();
    }
    let energy_drift = (robot.kinetic_energy(&x.q, &x.qd) - e0).abs() / e0;
    let momentum_drift = (robot.linear_momentum(&x.qd) - p0).norm() / p0.norm();
    // Angular momentum can be near zero: measure it against |L| + a typical link's J|θ̇|.
    let angular_scale = l0.abs() + params.link_inertia * x.qd.amax();
    let angular_drift = (robot.angular_momentum(&x.q, &x.qd) - l0).abs() / angular_scale;
    assert!(energy_drift < 1e-8, "N={N}: energy drift {energy_drift:e}");
    assert!(
        momentum_drift < 1e-8,
        "N={N}: linear momentum drift {momentum_drift:e}"
    );
    assert!(
        angular_drift < 1e-8,
        "N={N}: angular momentum drift {angular_drift:e}"
    );
}

#[test]
fn frictionless_motion_conserves_energy_and_momenta() {
    conserves::<2, 1, 4>(1);
    conserves::<4, 3, 6>(2);
    conserves::<7, 6, 9>(3);
}

/// With friction and torques: `dK/dt = ψᵀφ̇ − F_dissᵀq̇`, and friction never adds energy.
fn power_balance<const N: usize, const J: usize, const D: usize>(seed: u64) {
    let mut rng = Rng::new(seed);
    for _ in 0..20 {
        let robot = Snake::<N, J, D>::new(random_params(&mut rng, N)).unwrap();
        let (q, qd) = (rng.vector::<D>(-3.0, 3.0), rng.vector::<D>(-2.0, 2.0));
        let torques = rng.vector::<J>(-1.0, 1.0);
        let qdd = robot.forward_dynamics(&q, &qd, &torques).unwrap();
        let h = 1e-5;
        let energy_rate = (robot.kinetic_energy(&(q + qd * h), &(qd + qdd * h))
            - robot.kinetic_energy(&(q - qd * h), &(qd - qdd * h)))
            / (2.0 * h);
        let dissipated = robot.dissipative_force(&q, &qd).dot(&qd);
        let input_power = torques.dot(&qd.fixed_rows::<J>(0));
        assert!(dissipated >= 0.0, "N={N}: friction adds energy");
        let expected = input_power - dissipated;
        let scale = input_power.abs() + dissipated;
        assert!(
            (energy_rate - expected).abs() < 1e-7 * scale,
            "N={N}: dK/dt = {energy_rate}, expected {expected}"
        );
    }
}

#[test]
fn energy_rate_is_input_power_minus_dissipation() {
    power_balance::<2, 1, 4>(10);
    power_balance::<4, 3, 6>(11);
    power_balance::<10, 9, 12>(12);
}

#[test]
fn zero_torque_and_zero_velocity_stays_at_rest() {
    let robot = <snakepf::snake!(5)>::new(RobotParams {
        n_links: 5,
        ..RobotParams::paper()
    })
    .unwrap();
    let mut x = PlantState {
        q: SVector::<f64, 7>::from_column_slice(&[0.4, -0.3, 0.9, -1.2, 0.7, 1.0, -2.0]),
        qd: SVector::zeros(),
    };
    let start = x;
    for step in 0..1000 {
        x = rk4_step(step as f64 * 1e-3, &x, 1e-3, |_, s| {
            robot.plant_rate(s, &SVector::zeros())
        })
        .unwrap();
    }
    assert_eq!(x, start);
}
