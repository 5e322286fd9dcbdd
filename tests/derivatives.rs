//! The exact Jacobians (forward-mode automatic differentiation, feature `autodiff`) against
//! central finite differences, against each other (the closed loop's Jacobian by the chain
//! rule and by differentiating the composed function), and their value parts against the plain
//! `f64` evaluations to the bit.

mod common;

use common::Rng;
use nalgebra::{Const, SMatrix, SVector};
use snakepf::{
    Compensator, Controller, ControllerConfig, ControllerState, Coulomb, Dual64, Ground, GroundLaw,
    RobotParams, Snake, SnakeError, Switching,
};

/// Central differences of `f` at `x`, step `h` in every coordinate.
fn central<const K: usize, const R: usize>(
    x: &SVector<f64, K>,
    h: f64,
    f: impl Fn(&SVector<f64, K>) -> SVector<f64, R>,
) -> SMatrix<f64, R, K> {
    let mut out = SMatrix::<f64, R, K>::zeros();
    for k in 0..K {
        let (mut plus, mut minus) = (*x, *x);
        plus[k] += h;
        minus[k] -= h;
        out.set_column(k, &((f(&plus) - f(&minus)) / (2.0 * h)));
    }
    out
}

/// `max |a − b| / max |b|`.
fn relative<const R: usize, const C: usize>(a: &SMatrix<f64, R, C>, b: &SMatrix<f64, R, C>) -> f64 {
    (a - b).amax() / b.amax()
}

fn robot<const N: usize>(ground: Option<Ground>) -> RobotParams {
    let params = RobotParams {
        n_links: N,
        ..RobotParams::paper()
    };
    match ground {
        Some(ground) => params.with_ground(ground),
        None => params,
    }
}

fn coulomb() -> Ground {
    Ground {
        law: GroundLaw::Coulomb(Coulomb {
            mu_t: 0.02,
            mu_n: 0.2,
            smoothing: 0.05,
        }),
        gravity: 9.81,
    }
}

fn dynamics_jacobians_match_central_differences<const N: usize, const J: usize, const D: usize>(
    ground: Option<Ground>,
) {
    let model = Snake::<N, J, D>::new(robot::<N>(ground)).unwrap();
    let mut rng = Rng::new(7 + N as u64);
    for _ in 0..5 {
        let q = rng.vector::<D>(-0.8, 0.8);
        let qd = rng.vector::<D>(-0.6, 0.6);
        let tau = rng.vector::<J>(-0.3, 0.3);
        let jac = model.forward_dynamics_jacobians(&q, &qd, &tau).unwrap();
        // The value part is the plain evaluation, to the bit.
        assert_eq!(jac.qdd, model.forward_dynamics(&q, &qd, &tau).unwrap());
        let h = 1e-6;
        let wrt_q = central(&q, h, |x| model.forward_dynamics(x, &qd, &tau).unwrap());
        let wrt_qd = central(&qd, h, |x| model.forward_dynamics(&q, x, &tau).unwrap());
        let wrt_tau = central(&tau, h, |x| model.forward_dynamics(&q, &qd, x).unwrap());
        assert!(relative(&wrt_q, &jac.wrt_q) < 1e-6, "∂q̈/∂q, N = {N}");
        assert!(relative(&wrt_qd, &jac.wrt_qd) < 1e-6, "∂q̈/∂q̇, N = {N}");
        assert!(
            relative(&wrt_tau, &jac.wrt_torques) < 1e-6,
            "∂q̈/∂ψ, N = {N}"
        );
        // The dynamics are invariant under translation (why the exact Jacobian does not
        // evaluate the position's columns): the differences see no p either.
        assert!(wrt_q.fixed_columns::<2>(N).amax() == 0.0);
    }
}

#[test]
fn forward_dynamics_jacobians_match_central_differences() {
    dynamics_jacobians_match_central_differences::<4, 3, 6>(None);
    dynamics_jacobians_match_central_differences::<10, 9, 12>(None);
    dynamics_jacobians_match_central_differences::<4, 3, 6>(Some(coulomb()));
}

#[test]
fn parameter_jacobian_matches_central_differences() {
    let base = robot::<4>(None);
    let model = Snake::<4, 3, 6>::new(base).unwrap();
    let mut rng = Rng::new(11);
    let q = rng.vector::<6>(-0.8, 0.8);
    let qd = rng.vector::<6>(-0.6, 0.6);
    let tau = rng.vector::<3>(-0.3, 0.3);
    let exact = model
        .forward_dynamics_parameter_jacobian(&q, &qd, &tau)
        .unwrap();
    let parameters = SVector::<f64, 4>::new(base.link_mass, base.link_inertia, base.ct, base.cn);
    let qdd = |p: &SVector<f64, 4>| {
        let params = RobotParams {
            link_mass: p[0],
            link_inertia: p[1],
            ct: p[2],
            cn: p[3],
            ..base
        };
        Snake::<4, 3, 6>::new(params)
            .unwrap()
            .forward_dynamics(&q, &qd, &tau)
            .unwrap()
    };
    // Steps relative to each parameter's size (the inertia is 0.0016 kg m²).
    for k in 0..4 {
        let h = 1e-6 * parameters[k];
        let (mut plus, mut minus) = (parameters, parameters);
        plus[k] += h;
        minus[k] -= h;
        let column = (qdd(&plus) - qdd(&minus)) / (2.0 * h);
        let error = (column - exact.column(k)).amax() / exact.column(k).amax();
        assert!(error < 1e-6, "column {k}: relative error {error:e}");
    }
    // More friction brakes harder, and a heavier body accelerates less under the same torques.
    assert!(exact.column(0).amax() > 0.0 && exact.column(3).amax() > 0.0);
}

#[test]
fn parameter_jacobian_needs_the_viscous_ground() {
    let model = Snake::<4, 3, 6>::new(robot::<4>(Some(coulomb()))).unwrap();
    let zero = SVector::<f64, 6>::zeros();
    match model.forward_dynamics_parameter_jacobian(&zero, &zero, &SVector::zeros()) {
        Err(SnakeError::InvalidChoice { field, .. }) => assert_eq!(field, "robot.ground"),
        other => panic!("expected an error naming robot.ground, got {other:?}"),
    }
}

/// A controller with a continuous switching function (central differences need a smooth law)
/// and one with the paper's `sign`, at states where no sliding variable is near zero.
fn controllers() -> [Controller<4, 3, 6>; 2] {
    let mut smooth = ControllerConfig::paper();
    smooth.switching = Switching::Tanh {
        boundary_layer: 0.5,
    };
    let compensator = Compensator {
        phi_o: 0.05,
        phi_o_dot: -0.02,
    };
    [smooth, ControllerConfig::paper()]
        .map(|config| Controller::new(RobotParams::paper(), config, compensator).unwrap())
}

#[test]
fn control_jacobians_match_central_differences() {
    let mut rng = Rng::new(3);
    let state = ControllerState::from(Compensator {
        phi_o: 0.05,
        phi_o_dot: -0.02,
    });
    for controller in controllers() {
        let mut checked = 0;
        while checked < 5 {
            let (t, q, qd) = (
                rng.uniform(0.0, 10.0),
                rng.vector::<6>(-0.8, 0.8),
                rng.vector::<6>(-0.6, 0.6),
            );
            let output = controller.evaluate(t, &q, &qd, &state).unwrap();
            if output.joint_surface.amin() < 1e-3 || output.head_surface.abs() < 1e-3 {
                continue; // a sign switch within the differences' reach
            }
            let jac = controller.control_jacobians(t, &q, &qd, &state).unwrap();
            assert_eq!(jac.torques, output.torques);
            let torques = |q: &SVector<f64, 6>, qd: &SVector<f64, 6>| {
                controller.evaluate(t, q, qd, &state).unwrap().torques
            };
            let h = 1e-6;
            let wrt_q = central(&q, h, |x| torques(x, &qd));
            let wrt_qd = central(&qd, h, |x| torques(&q, x));
            assert!(relative(&wrt_q, &jac.wrt_q) < 1e-6, "∂ψ/∂q");
            assert!(relative(&wrt_qd, &jac.wrt_qd) < 1e-6, "∂ψ/∂q̇");
            checked += 1;
        }
    }
}

/// The closed loop's `q̈(q, q̇) = f(q, q̇, ψ(q, q̇))`: its Jacobian by the chain rule from the two
/// Jacobians, against the dual-number derivative of the composition (the controller and the
/// plant in dual numbers, one seed through both).
#[test]
fn closed_loop_jacobian_is_the_composition_of_the_two() {
    let plant = Snake::<4, 3, 6>::new(RobotParams::paper()).unwrap();
    let state = ControllerState::from(Compensator {
        phi_o: 0.05,
        phi_o_dot: -0.02,
    });
    let mut rng = Rng::new(5);
    for controller in controllers() {
        let (t, q, qd) = (1.3, rng.vector::<6>(-0.8, 0.8), rng.vector::<6>(-0.6, 0.6));
        let law = controller.control_jacobians(t, &q, &qd, &state).unwrap();
        let dynamics = plant
            .forward_dynamics_jacobians(&q, &qd, &law.torques)
            .unwrap();
        let chain_q = dynamics.wrt_q + dynamics.wrt_torques * law.wrt_q;
        let chain_qd = dynamics.wrt_qd + dynamics.wrt_torques * law.wrt_qd;

        let (dual_plant, dual_controller) = (plant.cast::<Dual64>(), controller.cast::<Dual64>());
        let dual_state = state.cast::<Dual64>();
        let composed = |seed_q: Option<usize>, seed_qd: Option<usize>| {
            let lift = |v: &SVector<f64, 6>, seed: Option<usize>| {
                SVector::<Dual64, 6>::from_fn(|i, _| {
                    Dual64::new(v[i], if seed == Some(i) { 1.0 } else { 0.0 })
                })
            };
            let (q, qd) = (lift(&q, seed_q), lift(&qd, seed_qd));
            let psi = dual_controller
                .evaluate(Dual64::from_re(t), &q, &qd, &dual_state)
                .unwrap()
                .torques;
            dual_plant
                .forward_dynamics(&q, &qd, &psi)
                .unwrap()
                .map(|a| a.eps)
        };
        let direct_q = SMatrix::<f64, 6, 6>::from_columns(&core::array::from_fn::<_, 6, _>(|k| {
            composed(Some(k), None)
        }));
        let direct_qd = SMatrix::<f64, 6, 6>::from_columns(&core::array::from_fn::<_, 6, _>(|k| {
            composed(None, Some(k))
        }));
        assert!(relative(&chain_q, &direct_q) < 1e-12);
        assert!(relative(&chain_qd, &direct_qd) < 1e-12);
    }
}

/// A world generic over its scalar: a spring pulling every link's centre of mass towards the
/// origin (so the dynamics depend on where the robot is), a drag on the links' rates, and a
/// constant added inertia across each link.
struct Tether {
    stiffness: f64,
}

impl<T: snakepf::Real, const N: usize> snakepf::LinkForceModel<Const<N>, T> for Tether {
    fn add_wrenches(
        &self,
        links: &snakepf::LinkKinematics<'_, Const<N>, T>,
        wrenches: &mut snakepf::LinkWrenches<Const<N>, T>,
    ) {
        let centres = links.centres();
        for (i, centre) in centres.iter().enumerate() {
            wrenches.add_at_centre(i, centre * -T::of(self.stiffness));
            wrenches.add_torque(i, links.angular_velocity(i) * T::of(-0.01));
        }
    }

    fn added_inertia(
        &self,
        _: &snakepf::LinkKinematics<'_, Const<N>, T>,
    ) -> Option<[snakepf::AddedInertia<T>; N]> {
        Some([snakepf::AddedInertia::normal(T::of(0.3), T::of(2e-4)); N])
    }
}

#[test]
fn jacobians_with_a_world_match_central_differences() {
    let model = <snakepf::snake!(5)>::new(robot::<5>(None)).unwrap();
    let world = Tether { stiffness: 2.0 };
    let mut rng = Rng::new(99);
    for _ in 0..5 {
        let q = rng.vector::<7>(-0.8, 0.8);
        let qd = rng.vector::<7>(-0.6, 0.6);
        let tau = rng.vector::<4>(-0.3, 0.3);
        let jac = model
            .forward_dynamics_jacobians_in(&world, &q, &qd, &tau)
            .unwrap();
        let f = |q: &SVector<f64, 7>, qd: &SVector<f64, 7>, tau: &SVector<f64, 4>| {
            model.forward_dynamics_in(&world, q, qd, tau).unwrap()
        };
        assert_eq!(jac.qdd, f(&q, &qd, &tau));
        let h = 1e-6;
        let wrt_q = central(&q, h, |x| f(x, &qd, &tau));
        let wrt_qd = central(&qd, h, |x| f(&q, x, &tau));
        let wrt_tau = central(&tau, h, |x| f(&q, &qd, x));
        assert!(relative(&wrt_q, &jac.wrt_q) < 1e-6, "∂q̈/∂q");
        assert!(relative(&wrt_qd, &jac.wrt_qd) < 1e-6, "∂q̈/∂q̇");
        assert!(relative(&wrt_tau, &jac.wrt_torques) < 1e-6, "∂q̈/∂ψ");
        // The tether breaks translation invariance, and the exact Jacobian sees it.
        assert!(jac.wrt_q.fixed_columns::<2>(5).amax() > 0.1);
    }
}
