//! The closed-form model against the paper's geometric formulation, finite differences and the
//! structural identities of a Lagrangian system.

mod common;

use common::reference::Reference;
use common::{Rng, random_params, random_state, rel_err, to_dyn};
use nalgebra::{SMatrix, SVector};
use snakepf::{Snake, snake};

const STATES_PER_SIZE: usize = 20;

fn min_eigenvalue<const D: usize>(m: &SMatrix<f64, D, D>) -> f64 {
    nalgebra::DMatrix::from_column_slice(D, D, m.as_slice())
        .symmetric_eigenvalues()
        .min()
}

fn agrees_with_geometric_model<const N: usize, const J: usize, const D: usize>(seed: u64) {
    let mut rng = Rng::new(seed);
    for _ in 0..STATES_PER_SIZE {
        let params = random_params(&mut rng, N);
        let robot = Snake::<N, J, D>::new(params).unwrap();
        let reference = Reference::new(params);
        let (q, qd) = random_state::<D>(&mut rng);
        let torques = rng.vector::<J>(-1.0, 1.0);
        let (qx, qdx) = (to_dyn(&q), to_dyn(&qd));

        let g = robot.mass_matrix(&q);
        let g_ref = reference.mass_matrix(&qx);
        assert!(
            rel_err(g.iter(), g_ref.iter()) < 1e-10,
            "N={N}: metric {g} vs {g_ref}"
        );

        let (px, py) = reference.positions(&qx);
        let pos = robot.link_positions(&q);
        assert!(
            rel_err(pos.column(0).iter(), px.iter()) < 1e-10,
            "N={N}: x positions"
        );
        assert!(
            rel_err(pos.column(1).iter(), py.iter()) < 1e-10,
            "N={N}: y positions"
        );

        let c = robot.coriolis(&q, &qd);
        let c_ref = reference.coriolis(&qx, &qdx);
        assert!(
            rel_err(c.iter(), c_ref.iter()) < 1e-10,
            "N={N}: coriolis {c} vs {c_ref}"
        );

        let f = robot.dissipative_force(&q, &qd);
        let f_ref = reference.dissipative_force(&qx, &qdx);
        assert!(
            rel_err(f.iter(), f_ref.iter()) < 1e-10,
            "N={N}: friction {f} vs {f_ref}"
        );

        let qdd = robot.forward_dynamics(&q, &qd, &torques).unwrap();
        let qdd_ref = reference.forward_dynamics(&qx, &qdx, &to_dyn(&torques));
        assert!(
            rel_err(qdd.iter(), qdd_ref.iter()) < 1e-10,
            "N={N}: qdd {qdd} vs {qdd_ref}"
        );

        let gamma = robot.christoffel_first_kind(&q);
        let gamma_ref = reference.christoffel_first_kind(&qx);
        let all =
            |g: &[SMatrix<f64, D, D>]| g.iter().flat_map(|m| m.iter().copied()).collect::<Vec<_>>();
        let flat_ref: Vec<f64> = gamma_ref.iter().flat_map(|m| m.iter().copied()).collect();
        assert!(
            rel_err(all(&gamma).iter(), flat_ref.iter()) < 1e-10,
            "N={N}: Christoffel symbols"
        );
    }
}

#[test]
fn closed_form_matches_geometric_formulation() {
    agrees_with_geometric_model::<2, 1, 4>(2);
    agrees_with_geometric_model::<3, 2, 5>(3);
    agrees_with_geometric_model::<4, 3, 6>(4);
    agrees_with_geometric_model::<7, 6, 9>(7);
    agrees_with_geometric_model::<10, 9, 12>(10);
    agrees_with_geometric_model::<16, 15, 18>(16);
}

fn derivatives_match_finite_differences<const N: usize, const J: usize, const D: usize>(seed: u64) {
    let mut rng = Rng::new(seed);
    let h = 1e-6;
    for _ in 0..STATES_PER_SIZE {
        let robot = Snake::<N, J, D>::new(random_params(&mut rng, N)).unwrap();
        let (q, qd) = random_state::<D>(&mut rng);
        let dg = robot.mass_matrix_derivatives(&q);
        let mut dg_fd = [SMatrix::<f64, D, D>::zeros(); D];
        for (k, fd) in dg_fd.iter_mut().enumerate() {
            let mut e = SVector::<f64, D>::zeros();
            e[k] = h;
            *fd = (robot.mass_matrix(&(q + e)) - robot.mass_matrix(&(q - e))) / (2.0 * h);
            let scale = robot.mass_matrix(&q).amax();
            assert!(
                (dg[k] - *fd).amax() < 1e-7 * scale,
                "N={N}: ∂G/∂q^{k}: {} vs {}",
                dg[k],
                fd
            );
        }

        // Christoffel symbols from the finite-difference derivatives.
        let gamma = robot.christoffel_first_kind(&q);
        let gamma_scale = gamma.iter().map(|m| m.amax()).fold(1e-12, f64::max);
        for k in 0..D {
            let from_fd = SMatrix::<f64, D, D>::from_fn(|i, j| {
                0.5 * (dg_fd[i][(k, j)] + dg_fd[j][(k, i)] - dg_fd[k][(i, j)])
            });
            assert!(
                (gamma[k] - from_fd).amax() < 1e-7 * gamma_scale,
                "N={N}: Γ_{{..,{k}}} vs finite differences"
            );
            assert_eq!(
                gamma[k],
                gamma[k].transpose(),
                "N={N}: Γ_{{ij,{k}}} = Γ_{{ji,{k}}}"
            );
        }

        // c = Σ Γ_{ij,k} q̇^i q̇^j equals the tensor-free Coriolis vector.
        let c_tensor = SVector::<f64, D>::from_fn(|k, _| (qd.transpose() * gamma[k] * qd)[0]);
        let c = robot.coriolis(&q, &qd);
        assert!(
            rel_err(c.iter(), c_tensor.iter()) < 1e-10,
            "N={N}: coriolis vs tensor"
        );

        // Ġ − 2C is skew-symmetric, with C_kj = Σ_i Γ_{ij,k} q̇^i.
        let g_dot = (0..D).fold(SMatrix::<f64, D, D>::zeros(), |acc, i| acc + dg[i] * qd[i]);
        let c_matrix =
            SMatrix::<f64, D, D>::from_fn(|k, j| (0..D).map(|i| gamma[k][(i, j)] * qd[i]).sum());
        let n_matrix = g_dot - c_matrix * 2.0;
        let skew_err = (n_matrix + n_matrix.transpose()).amax();
        assert!(
            skew_err < 1e-12 * g_dot.amax().max(1.0),
            "N={N}: Ġ − 2C not skew ({skew_err:e})"
        );

        // Second kind: G Γ^·_ij = Γ_ij,·.
        let second = robot.christoffel_second_kind(&q).unwrap();
        let g = robot.mass_matrix(&q);
        for i in 0..D {
            for j in 0..D {
                let raised = SVector::<f64, D>::from_fn(|k, _| second[k][(i, j)]);
                let lowered = SVector::<f64, D>::from_fn(|k, _| gamma[k][(i, j)]);
                assert!(
                    (g * raised - lowered).amax() < 1e-10 * gamma_scale,
                    "N={N}: Γ^k_ij"
                );
            }
        }

        // Friction is linear in q̇ through the damping matrix, which is symmetric PSD.
        let damping = robot.damping_matrix(&q);
        let f = robot.dissipative_force(&q, &qd);
        assert!(
            rel_err((damping * qd).iter(), f.iter()) < 1e-10,
            "N={N}: F_diss = D q̇"
        );
        assert!((damping - damping.transpose()).amax() < 1e-12 * damping.amax());
        let min_eig = min_eigenvalue(&damping);
        assert!(
            min_eig > -1e-10 * damping.amax(),
            "N={N}: D(q) has eigenvalue {min_eig}"
        );
        assert!(f.dot(&qd) >= 0.0, "N={N}: friction adds energy");
    }
}

#[test]
fn mass_matrix_derivatives_and_christoffel_symbols_match_finite_differences() {
    derivatives_match_finite_differences::<2, 1, 4>(20);
    derivatives_match_finite_differences::<3, 2, 5>(30);
    derivatives_match_finite_differences::<4, 3, 6>(40);
    derivatives_match_finite_differences::<7, 6, 9>(70);
    derivatives_match_finite_differences::<10, 9, 12>(100);
}

fn metric_is_spd_and_invariant<const N: usize, const J: usize, const D: usize>(seed: u64) {
    let mut rng = Rng::new(seed);
    for _ in 0..STATES_PER_SIZE {
        let robot = Snake::<N, J, D>::new(random_params(&mut rng, N)).unwrap();
        let (q, _) = random_state::<D>(&mut rng);
        let g = robot.mass_matrix(&q);
        assert_eq!(g, g.transpose(), "N={N}: G symmetric");
        assert!(g.cholesky().is_some(), "N={N}: G positive definite");
        assert!(min_eigenvalue(&g) > 0.0);
        // Block diagonal: p decouples from the angles.
        assert!(g.fixed_view::<N, 2>(0, N).iter().all(|&x| x == 0.0));
        // Turning (θ_N) and moving (p) the whole robot leaves G unchanged.
        let mut moved = q;
        moved[J] += rng.uniform(-3.0, 3.0);
        moved[N] += rng.uniform(-5.0, 5.0);
        moved[N + 1] += rng.uniform(-5.0, 5.0);
        assert!(
            rel_err(robot.mass_matrix(&moved).iter(), g.iter()) < 1e-13,
            "N={N}: G not invariant"
        );
    }
}

#[test]
fn metric_is_symmetric_positive_definite_and_invariant() {
    metric_is_spd_and_invariant::<2, 1, 4>(200);
    metric_is_spd_and_invariant::<4, 3, 6>(400);
    metric_is_spd_and_invariant::<10, 9, 12>(1000);
    metric_is_spd_and_invariant::<20, 19, 22>(2000);
}

#[test]
fn inverse_dynamics_inverts_forward_dynamics() {
    let mut rng = Rng::new(77);
    let robot = <snake!(5)>::new(random_params(&mut rng, 5)).unwrap();
    for _ in 0..STATES_PER_SIZE {
        let (q, qd) = random_state::<7>(&mut rng);
        let torques = rng.vector::<4>(-2.0, 2.0);
        let qdd = robot.forward_dynamics(&q, &qd, &torques).unwrap();
        let tau = robot.inverse_dynamics(&q, &qd, &qdd);
        let expected = SVector::<f64, 7>::from_fn(|i, _| if i < 4 { torques[i] } else { 0.0 });
        assert!((tau - expected).amax() < 1e-10, "{tau} vs {expected}");
        // The O(N) link-space form is the equations of motion with the dense mass matrix.
        let arbitrary = rng.vector::<7>(-3.0, 3.0);
        let dense = robot.mass_matrix(&q) * arbitrary + robot.bias_force(&q, &qd);
        let fast = robot.inverse_dynamics(&q, &qd, &arbitrary);
        assert!(
            rel_err(fast.iter(), dense.iter()) < 1e-12,
            "{fast} vs {dense}"
        );
    }
}

#[test]
fn link_velocities_are_time_derivatives_of_positions() {
    let mut rng = Rng::new(5);
    let robot = <snake!(6)>::new(random_params(&mut rng, 6)).unwrap();
    let (q, qd) = random_state::<8>(&mut rng);
    let h = 1e-6;
    let fd =
        (robot.link_positions(&(q + qd * h)) - robot.link_positions(&(q - qd * h))) / (2.0 * h);
    assert!((robot.link_velocities(&q, &qd) - fd).amax() < 1e-8);
    let (jx, jy) = robot.link_jacobians(&q);
    assert!((jx * qd - robot.link_velocities(&q, &qd).column(0)).amax() < 1e-12);
    assert!((jy * qd - robot.link_velocities(&q, &qd).column(1)).amax() < 1e-12);
    // The mean of the link CMs is p, and consecutive links meet at their joint.
    let pos = robot.link_positions(&q);
    assert!(
        (pos.column(0).mean() - q[6]).abs() < 1e-12 && (pos.column(1).mean() - q[7]).abs() < 1e-12
    );
    let theta = robot.link_angles(&q);
    let l = robot.params().half_length;
    for i in 0..5 {
        let front = pos.row(i) + nalgebra::RowVector2::new(theta[i].cos(), theta[i].sin()) * l;
        let back =
            pos.row(i + 1) - nalgebra::RowVector2::new(theta[i + 1].cos(), theta[i + 1].sin()) * l;
        assert!((front - back).amax() < 1e-12, "joint {i} is broken");
    }
    let head = robot.head_position(&q);
    assert!((head.x - pos[(5, 0)] - l * theta[5].cos()).abs() < 1e-12);
    assert!((head.y - pos[(5, 1)] - l * theta[5].sin()).abs() < 1e-12);
}

/// Forward dynamics is backward stable even when the link inertia is tiny against `m l²`
/// (nearly point-like links make `M_θ` ill-conditioned, worst when the chain is straight):
/// `G q̈ + h` reproduces the torques to rounding level.
fn backward_stable<const N: usize, const J: usize, const D: usize>(seed: u64) {
    let mut rng = Rng::new(seed);
    for ratio in [1e-4, 1e-3, 1e-2, 0.099, 0.101, 0.32, 1.0] {
        let params = snakepf::RobotParams {
            n_links: N,
            link_mass: 2.0,
            half_length: 0.5,
            link_inertia: ratio * 2.0 * 0.25,
            ct: 1.0,
            cn: 10.0,
            ..snakepf::RobotParams::paper()
        };
        let robot = Snake::<N, J, D>::new(params).unwrap();
        for trial in 0..10 {
            let q = if trial == 0 {
                SVector::<f64, D>::zeros()
            } else {
                rng.vector::<D>(-0.3, 0.3)
            };
            let qd = rng.vector::<D>(-1.0, 1.0);
            let torques = rng.vector::<J>(-1.0, 1.0);
            let qdd = robot.forward_dynamics(&q, &qd, &torques).unwrap();
            let tau = robot.inverse_dynamics(&q, &qd, &qdd);
            let expected = SVector::<f64, D>::from_fn(|i, _| if i < J { torques[i] } else { 0.0 });
            let scale = robot.bias_force(&q, &qd).amax().max(torques.amax());
            let residual = (tau - expected).amax() / scale;
            assert!(
                residual < 1e-11,
                "N={N}, J/(ml²)={ratio}: residual {residual:e}"
            );
        }
    }
}

#[test]
fn forward_dynamics_is_backward_stable_for_thin_links() {
    backward_stable::<4, 3, 6>(41);
    backward_stable::<10, 9, 12>(42);
    backward_stable::<20, 19, 22>(43);
}

#[test]
fn extreme_velocities_overflow_with_an_error_not_nan() {
    let robot = <snake!(4)>::new(snakepf::RobotParams::paper()).unwrap();
    let q = SVector::<f64, 6>::from_column_slice(&[0.3, -0.2, 0.1, 0.5, 0.0, 0.0]);
    let qd = SVector::<f64, 6>::repeat(1e200);
    let error = robot
        .forward_dynamics(&q, &qd, &SVector::zeros())
        .unwrap_err();
    assert!(
        matches!(error, snakepf::SnakeError::Overflow { quantity } if quantity.contains("forward dynamics")),
        "{error}"
    );
    // Large but representable velocities are fine.
    let qd = SVector::<f64, 6>::repeat(1e100);
    let qdd = robot.forward_dynamics(&q, &qd, &SVector::zeros()).unwrap();
    assert!(qdd.iter().all(|a| a.is_finite()));
}

#[test]
fn rollout_records_every_state_and_reports_divergence_with_the_states_so_far() {
    use snakepf::{PlantState, SnakeError, rollout};
    use std::ops::ControlFlow;
    let robot = <snake!(4)>::new(snakepf::RobotParams::paper()).unwrap();
    let start = PlantState {
        q: SVector::<f64, 6>::from_column_slice(&[0.3, -0.2, 0.1, 0.5, 0.0, 0.0]),
        qd: SVector::zeros(),
    };
    let torques = vec![SVector::<f64, 3>::new(0.1, 0.0, -0.1); 100];
    let mut states = Vec::new();
    rollout(&robot, &start, &torques, 1e-3, |k, x| {
        states.push((k, *x));
        ControlFlow::Continue(())
    })
    .unwrap();
    assert_eq!(states.len(), 101);
    assert_eq!(states[0].1, start);
    // The same as stepping by hand.
    let mut x = start;
    for input in &torques {
        x = snakepf::rk4_step(0.0, &x, 1e-3, |_, s| robot.plant_rate(s, input)).unwrap();
    }
    assert_eq!(states[100].1, x);
    // Huge torques blow the state up: the error says when, and the states before it stand.
    let huge = vec![SVector::<f64, 3>::new(1e150, 0.0, -1e150); 1000];
    let mut recorded = 0;
    let error = rollout(&robot, &start, &huge, 1e-3, |_, _| {
        recorded += 1;
        ControlFlow::Continue(())
    })
    .unwrap_err();
    match error {
        SnakeError::Diverged { time, .. } => {
            assert!(time > 0.0 && time <= 1.0, "{time}");
            assert_eq!(recorded as f64, (time / 1e-3).round(), "{time}");
        }
        other => panic!("{other:?}"),
    }
    // The recorder may stop it.
    let stopped = rollout(&robot, &start, &torques, 1e-3, |k, _| {
        if k == 10 {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    });
    assert!(
        matches!(stopped, Err(SnakeError::Interrupted { time }) if (time - 0.01).abs() < 1e-12)
    );
}

#[test]
fn every_non_finite_input_of_forward_dynamics_is_named() {
    let robot = <snake!(4)>::new(snakepf::RobotParams::paper()).unwrap();
    let q = SVector::<f64, 6>::from_column_slice(&[0.3, -0.2, 0.1, 0.5, 1.0, -2.0]);
    let qd = SVector::<f64, 6>::from_column_slice(&[0.1, 0.2, -0.3, 0.05, 0.01, 0.02]);
    let torques = SVector::<f64, 3>::new(0.1, -0.1, 0.05);
    let named = |result: Result<_, snakepf::SnakeError>| match result {
        Err(snakepf::SnakeError::NonFiniteInput { argument }) => argument,
        other => panic!("{other:?}"),
    };
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for i in 0..6 {
            let (mut q_bad, mut qd_bad) = (q, qd);
            q_bad[i] = bad;
            qd_bad[i] = bad;
            assert_eq!(named(robot.forward_dynamics(&q_bad, &qd, &torques)), "q");
            assert_eq!(named(robot.forward_dynamics(&q, &qd_bad, &torques)), "qd");
        }
        for i in 0..3 {
            let mut t_bad = torques;
            t_bad[i] = bad;
            assert_eq!(named(robot.forward_dynamics(&q, &qd, &t_bad)), "torques");
        }
    }
}
