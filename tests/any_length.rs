//! The model with its number of links chosen at run time (`DynSnake`): the same terms as the
//! fixed-size model, to the bit, where both exist (N = 2 to 20), and the independent geometric
//! formulation of `tests/common/reference.rs` beyond them (N = 21 to 200).

mod common;

use common::reference::Reference;
use common::{Rng, random_params, rel_err};
use core::ops::ControlFlow;
use nalgebra::{DVector, SVector};
use snakepf::{
    Coulomb, DynPlantState, DynSnake, Fluid, Ground, GroundLaw, PlantState, RobotParams, Snake,
    SnakeError,
};

/// A random state of `n` links: joint angles in ±π, any heading and position, rates in ±2.
fn random_dyn_state(rng: &mut Rng, n: usize) -> (DVector<f64>, DVector<f64>) {
    let d = n + 2;
    let mut q = DVector::from_fn(d, |_, _| {
        rng.uniform(-core::f64::consts::PI, core::f64::consts::PI)
    });
    q[n] = rng.uniform(-10.0, 10.0);
    q[n + 1] = rng.uniform(-10.0, 10.0);
    (q, DVector::from_fn(d, |_, _| rng.uniform(-2.0, 2.0)))
}

/// Forward dynamics, inverse dynamics, the mass matrix, the link positions and the energy of
/// the fixed model of `N` links and of the run-time one, on the same parameters and states:
/// the same numbers to the bit.
fn run_time_model_is_the_fixed_model<const N: usize, const J: usize, const D: usize>(
    params: RobotParams,
    seed: u64,
) {
    let fixed = Snake::<N, J, D>::new(params).unwrap();
    let run_time = <DynSnake>::new(params).unwrap();
    assert_eq!(run_time.n_links(), N);
    let mut rng = Rng::new(seed);
    for _ in 0..5 {
        let (q, qd) = random_dyn_state(&mut rng, N);
        let torques = DVector::from_fn(J, |_, _| rng.uniform(-1.0, 1.0));
        let (qf, qdf) = (
            SVector::<f64, D>::from_column_slice(q.as_slice()),
            SVector::<f64, D>::from_column_slice(qd.as_slice()),
        );
        let tf = SVector::<f64, J>::from_column_slice(torques.as_slice());
        let a_fixed = fixed.forward_dynamics(&qf, &qdf, &tf).unwrap();
        let a_run = run_time.forward_dynamics(&q, &qd, &torques).unwrap();
        assert_eq!(
            a_fixed.as_slice(),
            a_run.as_slice(),
            "N = {N}: forward dynamics"
        );
        assert_eq!(
            fixed.inverse_dynamics(&qf, &qdf, &a_fixed).as_slice(),
            run_time.inverse_dynamics(&q, &qd, &a_run).as_slice(),
            "N = {N}: inverse dynamics"
        );
        assert_eq!(
            fixed.mass_matrix(&qf).as_slice(),
            run_time.mass_matrix(&q).as_slice()
        );
        assert_eq!(
            fixed.link_positions(&qf).as_slice(),
            run_time.link_positions(&q).as_slice()
        );
        // Energy and momentum are reductions, which nalgebra accumulates in another order
        // for heap vectors (its dot product): equal to rounding, not to the bit.
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-14 * a.abs().max(1.0);
        assert!(close(
            fixed.kinetic_energy(&qf, &qdf),
            run_time.kinetic_energy(&q, &qd)
        ));
        assert!(close(
            fixed.angular_momentum(&qf, &qdf),
            run_time.angular_momentum(&q, &qd)
        ));
        // The control path's model terms and the analysis tensors.
        let (pfl_fixed, pfl_run) = (
            fixed.partial_linearization(&qf, &qdf),
            run_time.partial_linearization(&q, &qd),
        );
        // A fixed-size linearisation is `Copy` (a compile-time check).
        fn is_copy<C: Copy>(_: &C) {}
        is_copy(&pfl_fixed);
        assert_eq!(pfl_fixed.f, pfl_run.f, "N = {N}: drift");
        assert_eq!(pfl_fixed.beta.as_slice(), pfl_run.beta.as_slice());
        assert_eq!(
            pfl_fixed.joint_torques(&tf).as_slice(),
            pfl_run.joint_torques(&torques).as_slice(),
            "N = {N}: linearising torques"
        );
        assert_eq!(pfl_fixed.m_bar().as_slice(), pfl_run.m_bar().as_slice());
        assert_eq!(fixed.beta(&qf).as_slice(), run_time.beta(&q).as_slice());
        let (gamma_fixed, gamma_run) = (
            fixed.christoffel_second_kind(&qf).unwrap(),
            run_time.christoffel_second_kind(&q).unwrap(),
        );
        assert_eq!(gamma_run.len(), D);
        for (a, b) in gamma_fixed.iter().zip(&gamma_run) {
            assert_eq!(a.as_slice(), b.as_slice(), "N = {N}: Christoffel symbols");
        }
        let (jac_fixed, jac_run) = (
            fixed.forward_dynamics_jacobians(&qf, &qdf, &tf).unwrap(),
            run_time
                .forward_dynamics_jacobians(&q, &qd, &torques)
                .unwrap(),
        );
        assert_eq!(jac_fixed.wrt_q.as_slice(), jac_run.wrt_q.as_slice());
        assert_eq!(jac_fixed.wrt_qd.as_slice(), jac_run.wrt_qd.as_slice());
        assert_eq!(
            jac_fixed.wrt_torques.as_slice(),
            jac_run.wrt_torques.as_slice()
        );
        match (
            fixed.forward_dynamics_parameter_jacobian(&qf, &qdf, &tf),
            run_time.forward_dynamics_parameter_jacobian(&q, &qd, &torques),
        ) {
            (Ok(a), Ok(b)) => assert_eq!(a.as_slice(), b.as_slice()),
            (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string()),
            _ => panic!("N = {N}: the parameter Jacobian fails on one model only"),
        }
        // Integration: ten RK4 steps of the plant.
        let mut end_fixed = None;
        let mut end_run = None;
        let inputs_fixed = vec![tf; 10];
        let inputs_run = vec![torques.clone(); 10];
        snakepf::rollout(
            &fixed,
            &PlantState { q: qf, qd: qdf },
            &inputs_fixed,
            1e-3,
            |_, x| {
                end_fixed = Some(*x);
                ControlFlow::Continue(())
            },
        )
        .unwrap();
        snakepf::rollout(
            &run_time,
            &DynPlantState {
                q: q.clone(),
                qd: qd.clone(),
            },
            &inputs_run,
            1e-3,
            |_, x| {
                end_run = Some(x.clone());
                ControlFlow::Continue(())
            },
        )
        .unwrap();
        let (end_fixed, end_run) = (end_fixed.unwrap(), end_run.unwrap());
        assert_eq!(
            end_fixed.q.as_slice(),
            end_run.q.as_slice(),
            "N = {N}: rollout"
        );
        assert_eq!(end_fixed.qd.as_slice(), end_run.qd.as_slice());
    }
}

#[test]
fn the_run_time_model_gives_the_fixed_models_bits_on_every_ground_and_in_water() {
    let paper = RobotParams::paper();
    let coulomb = paper.with_ground(Ground {
        law: GroundLaw::Coulomb(Coulomb {
            mu_t: 0.1,
            mu_n: 0.5,
            smoothing: 0.01,
        }),
        gravity: 9.81,
    });
    let swimming = paper.in_fluid(Fluid::default());
    for (k, base) in [paper, coulomb, swimming].into_iter().enumerate() {
        let seed = 10 * k as u64;
        run_time_model_is_the_fixed_model::<2, 1, 4>(RobotParams { n_links: 2, ..base }, seed);
        run_time_model_is_the_fixed_model::<4, 3, 6>(base, seed + 1);
        run_time_model_is_the_fixed_model::<10, 9, 12>(
            RobotParams {
                n_links: 10,
                ..base
            },
            seed + 2,
        );
        run_time_model_is_the_fixed_model::<20, 19, 22>(
            RobotParams {
                n_links: 20,
                ..base
            },
            seed + 3,
        );
    }
}

#[test]
fn the_reference_coriolis_by_links_is_the_christoffel_one() {
    let mut rng = Rng::new(7);
    for n in [2, 3, 6] {
        let reference = Reference::new(random_params(&mut rng, n));
        let (q, qd) = random_dyn_state(&mut rng, n);
        let (a, b) = (
            reference.coriolis_by_links(&q, &qd),
            reference.coriolis(&q, &qd),
        );
        assert!(rel_err(a.iter(), b.iter()) < 1e-12, "N = {n}: {a} vs {b}");
    }
}

#[test]
fn long_chains_agree_with_the_geometric_formulation() {
    let mut rng = Rng::new(2026);
    for n in [21, 50, 100, 200] {
        let params = random_params(&mut rng, n);
        let robot = <DynSnake>::new(params).unwrap();
        let reference = Reference::new(params);
        for _ in 0..2 {
            let (q, qd) = random_dyn_state(&mut rng, n);
            let torques = DVector::from_fn(n - 1, |_, _| rng.uniform(-1.0, 1.0));
            let g = robot.mass_matrix(&q);
            let g_ref = reference.mass_matrix(&q);
            assert!(
                rel_err(g.iter(), g_ref.iter()) < 1e-10,
                "N = {n}: mass matrix"
            );
            let a = robot.forward_dynamics(&q, &qd, &torques).unwrap();
            let a_ref = reference.forward_dynamics_by_links(&q, &qd, &torques);
            // The reference solves a dense (N + 2)² system whose condition number grows with
            // N (about 1e7 at N = 200 for these links); the O(N) solve is backward stable.
            assert!(
                rel_err(a.iter(), a_ref.iter()) < 1e-7,
                "N = {n}: forward dynamics"
            );
            // Inverse dynamics undoes forward dynamics, to rounding relative to the largest
            // force in the balance (the centripetal and friction terms of a long chain whose
            // link rates add up along it).
            let tau = robot.inverse_dynamics(&q, &qd, &a);
            let mut applied = DVector::zeros(n + 2);
            applied.rows_mut(0, n - 1).copy_from(&torques);
            let scale = robot.bias_force(&q, &qd).amax().max(1.0);
            assert!(
                (tau - &applied).amax() / scale < 1e-12,
                "N = {n}: inverse dynamics"
            );
            let (px, py) = reference.positions(&q);
            let positions = robot.link_positions(&q);
            assert!(rel_err(positions.column(0).iter(), px.iter()) < 1e-10);
            assert!(rel_err(positions.column(1).iter(), py.iter()) < 1e-10);
            // The control law's linearisation: its torques for commanded joint accelerations
            // ϑ give, in the reference's dynamics, q̈_a = ϑ and θ̈_N = f_θN + β·ϑ (eq. (26)-(28)).
            let command = DVector::from_fn(n - 1, |_, _| rng.uniform(-3.0, 3.0));
            let pfl = robot.partial_linearization(&q, &qd);
            let linearising = pfl.joint_torques(&command);
            let a_ref = reference.forward_dynamics_by_links(&q, &qd, &linearising);
            let head = pfl.f[0] + pfl.beta.dot(&command);
            let mut expected = a_ref.clone();
            expected.rows_mut(0, n - 1).copy_from(&command);
            expected[n - 1] = head;
            assert!(
                rel_err(a_ref.rows(0, n).iter(), expected.rows(0, n).iter()) < 1e-7,
                "N = {n}: partial feedback linearisation"
            );
            if n <= 50 {
                let dg = robot.mass_matrix_derivatives(&q);
                let dg_ref = reference.mass_matrix_derivatives(&q);
                for (a, b) in dg.iter().zip(&dg_ref).take(n - 1) {
                    assert!(rel_err(a.iter(), b.iter()) < 1e-10, "N = {n}: ∂G/∂q");
                }
            }
        }
    }
}

#[test]
fn link_counts_out_of_range_are_errors_naming_the_field() {
    for n in [0, 1, RobotParams::MAX_LINKS + 1, 1_000_000_000] {
        let error = <DynSnake>::new(RobotParams {
            n_links: n,
            ..RobotParams::paper()
        })
        .unwrap_err();
        assert_eq!(
            error.field_path().unwrap().path,
            "robot.n_links",
            "n_links = {n}: {error}"
        );
    }
    // A fixed model refuses parameters of another length.
    assert!(matches!(
        Snake::<4, 3, 6>::new(RobotParams {
            n_links: 5,
            ..RobotParams::paper()
        }),
        Err(SnakeError::LinkCountMismatch {
            found: 5,
            expected: 4
        })
    ));
    // A run-time model's forward dynamics checks the lengths of its arguments.
    let robot = <DynSnake>::new(RobotParams {
        n_links: 30,
        ..RobotParams::paper()
    })
    .unwrap();
    let (q, qd) = (DVector::zeros(32), DVector::zeros(32));
    for (q, qd, torques, argument, expected) in [
        (DVector::zeros(31), qd.clone(), DVector::zeros(29), "q", 32),
        (q.clone(), DVector::zeros(33), DVector::zeros(29), "qd", 32),
        (q.clone(), qd.clone(), DVector::zeros(30), "torques", 29),
    ] {
        match robot.forward_dynamics(&q, &qd, &torques) {
            Err(SnakeError::LengthMismatch {
                argument: a,
                expected: e,
                ..
            }) => {
                assert_eq!((a, e), (argument, expected));
            }
            other => panic!("{argument}: {other:?}"),
        }
    }
    assert!(robot.forward_dynamics(&q, &qd, &DVector::zeros(29)).is_ok());
}

#[test]
fn a_state_of_another_length_stops_the_run_time_model_with_a_message() {
    let robot = <DynSnake>::new(RobotParams {
        n_links: 30,
        ..RobotParams::paper()
    })
    .unwrap();
    for wrong in [31, 33, 0] {
        let q = DVector::zeros(wrong);
        let message = std::panic::catch_unwind(|| robot.mass_matrix(&q))
            .unwrap_err()
            .downcast::<String>()
            .unwrap();
        assert_eq!(
            *message,
            format!("a state vector of a 30-link robot has 32 entries, got {wrong}")
        );
        assert!(std::panic::catch_unwind(|| robot.linear_momentum(&q)).is_err());
        // The Result methods say which argument.
        let torques = DVector::zeros(29);
        assert!(matches!(
            robot.forward_dynamics(&q, &q, &torques),
            Err(SnakeError::LengthMismatch { argument: "q", found, expected: 32 }) if found == wrong
        ));
    }
}
