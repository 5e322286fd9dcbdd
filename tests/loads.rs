//! The model hooks (docs/model.md §10): external link wrenches and added inertia in forward
//! dynamics, against the independent geometric formulation, finite differences, the momentum
//! balance and the isotropic solve; and in the closed loop.

mod common;

use common::reference::Reference;
use common::{Rng, random_params, random_state, rel_err, to_dyn};
use nalgebra::{Const, DVector, Matrix2, SVector, Vector2};
use snakepf::{
    AddedInertia, GivenLoads, LinkForceModel, LinkKinematics, LinkWrenches, NoLoads, RobotParams,
    Scenario, Snake, SnakeError, simulate, simulate_in,
};

fn random_wrenches<const N: usize>(rng: &mut Rng) -> LinkWrenches<Const<N>> {
    let mut w = LinkWrenches::zeros();
    for i in 0..N {
        w.add_at_centre(
            i,
            Vector2::new(rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0)),
        );
        w.add_torque(i, rng.uniform(-0.2, 0.2));
    }
    w
}

/// A random symmetric positive semi-definite block (`L Lᵀ`) and rotational term.
fn random_added<const N: usize>(rng: &mut Rng) -> [AddedInertia; N] {
    core::array::from_fn(|_| {
        let l = Matrix2::new(
            rng.uniform(0.0, 1.0),
            0.0,
            rng.uniform(-0.5, 0.5),
            rng.uniform(0.0, 1.0),
        );
        AddedInertia {
            translational: l * l.transpose(),
            rotational: rng.uniform(0.0, 0.01),
        }
    })
}

fn agrees_with_reference<const N: usize, const J: usize, const D: usize>(seed: u64) {
    let mut rng = Rng::new(seed);
    for case in 0..10 {
        let params = random_params(&mut rng, N);
        let robot = Snake::<N, J, D>::new(params).unwrap();
        let reference = Reference::new(params);
        let (q, qd) = random_state::<D>(&mut rng);
        let torques = rng.vector::<J>(-1.0, 1.0);
        let wrenches = random_wrenches::<N>(&mut rng);
        // Half the cases with added inertia (the general chain solve), half without (the
        // isotropic solve with wrenches).
        let added = (case % 2 == 0).then(|| random_added::<N>(&mut rng));
        let loads = GivenLoads {
            wrenches,
            added_inertia: added,
        };
        let qdd = robot
            .forward_dynamics_in(&loads, &q, &qd, &torques)
            .unwrap();
        let blocks: Vec<Matrix2<f64>> = (0..N)
            .map(|i| added.map_or(Matrix2::zeros(), |a| a[i].translational))
            .collect();
        let rotational: Vec<f64> = (0..N)
            .map(|i| added.map_or(0.0, |a| a[i].rotational))
            .collect();
        let qdd_ref = reference.forward_dynamics_loaded(
            &to_dyn(&q),
            &to_dyn(&qd),
            &to_dyn(&torques),
            &DVector::from_fn(N, |i, _| wrenches.force[i].x),
            &DVector::from_fn(N, |i, _| wrenches.force[i].y),
            &DVector::from_column_slice(&wrenches.torque),
            &blocks,
            &rotational,
        );
        assert!(
            rel_err(qdd.iter(), qdd_ref.iter()) < 1e-9,
            "N={N}, case {case}: {qdd} vs {qdd_ref}"
        );
    }
}

#[test]
fn wrenches_and_added_inertia_agree_with_the_geometric_formulation() {
    agrees_with_reference::<2, 1, 4>(1);
    agrees_with_reference::<4, 3, 6>(2);
    agrees_with_reference::<7, 6, 9>(3);
    agrees_with_reference::<12, 11, 14>(4);
}

/// With no added inertia given, the general chain solve and the isotropic one are the same
/// physics: zero blocks through the general solve give the isotropic solve's accelerations.
fn general_solve_matches_isotropic<const N: usize, const J: usize, const D: usize>(seed: u64) {
    let mut rng = Rng::new(seed);
    for _ in 0..10 {
        let robot = Snake::<N, J, D>::new(random_params(&mut rng, N)).unwrap();
        let (q, qd) = random_state::<D>(&mut rng);
        let torques = rng.vector::<J>(-1.0, 1.0);
        let wrenches = random_wrenches::<N>(&mut rng);
        let isotropic = GivenLoads {
            wrenches,
            added_inertia: None,
        };
        let general = GivenLoads {
            wrenches,
            added_inertia: Some([AddedInertia::zero(); N]),
        };
        let a = robot
            .forward_dynamics_in(&isotropic, &q, &qd, &torques)
            .unwrap();
        let b = robot
            .forward_dynamics_in(&general, &q, &qd, &torques)
            .unwrap();
        assert!(rel_err(b.iter(), a.iter()) < 1e-11, "N={N}: {b} vs {a}");
    }
}

#[test]
fn the_general_chain_solve_is_the_isotropic_one_without_added_inertia() {
    general_solve_matches_isotropic::<2, 1, 4>(10);
    general_solve_matches_isotropic::<5, 4, 7>(11);
    general_solve_matches_isotropic::<20, 19, 22>(12);
}

/// An isotropic added mass `a I` and rotational term `λ` on a viscous ground is a robot of
/// link mass `m + a` and inertia `J + λ`.
#[test]
fn isotropic_added_inertia_is_a_heavier_robot() {
    let mut rng = Rng::new(20);
    for _ in 0..10 {
        let params = random_params(&mut rng, 6);
        let (extra_mass, extra_inertia) = (rng.uniform(0.0, 1.0), rng.uniform(0.0, 0.01));
        let robot = <snakepf::snake!(6)>::new(params).unwrap();
        let heavier = <snakepf::snake!(6)>::new(RobotParams {
            link_mass: params.link_mass + extra_mass,
            link_inertia: params.link_inertia + extra_inertia,
            ..params
        })
        .unwrap();
        let (q, qd) = random_state::<8>(&mut rng);
        let torques = rng.vector::<5>(-1.0, 1.0);
        let loads = GivenLoads {
            wrenches: LinkWrenches::zeros(),
            added_inertia: Some(
                [AddedInertia {
                    translational: Matrix2::identity() * extra_mass,
                    rotational: extra_inertia,
                }; 6],
            ),
        };
        let a = robot
            .forward_dynamics_in(&loads, &q, &qd, &torques)
            .unwrap();
        let b = heavier.forward_dynamics(&q, &qd, &torques).unwrap();
        assert!(rel_err(a.iter(), b.iter()) < 1e-11, "{a} vs {b}");
    }
}

/// `NoLoads` and zero wrenches are the plain forward dynamics to the bit.
#[test]
fn no_loads_is_forward_dynamics_to_the_bit() {
    let mut rng = Rng::new(30);
    let robot = <snakepf::snake!(8)>::new(random_params(&mut rng, 8)).unwrap();
    for _ in 0..20 {
        let (q, qd) = random_state::<10>(&mut rng);
        let torques = rng.vector::<7>(-1.0, 1.0);
        let plain = robot.forward_dynamics(&q, &qd, &torques).unwrap();
        let none = robot
            .forward_dynamics_in(&NoLoads, &q, &qd, &torques)
            .unwrap();
        let zero = GivenLoads {
            wrenches: LinkWrenches::zeros(),
            added_inertia: None,
        };
        let zero = robot.forward_dynamics_in(&zero, &q, &qd, &torques).unwrap();
        for k in 0..10 {
            assert_eq!(plain[k].to_bits(), none[k].to_bits());
            assert_eq!(plain[k].to_bits(), zero[k].to_bits());
        }
    }
}

/// A force at a point of a link is the generalised force `J_xᵀ f` of that point: here the
/// head's tip, whose Jacobian is taken by central differences of `head_position`.
#[test]
fn a_force_at_a_point_acts_through_that_point() {
    let mut rng = Rng::new(40);
    let params = random_params(&mut rng, 5);
    let robot = <snakepf::snake!(5)>::new(params).unwrap();
    let (q, qd) = random_state::<7>(&mut rng);
    let torques = rng.vector::<4>(-1.0, 1.0);
    let force = Vector2::new(0.7, -1.3);
    let theta_head = q[4];
    let arm = Vector2::new(theta_head.cos(), theta_head.sin()) * params.half_length;
    let mut wrenches = LinkWrenches::zeros();
    wrenches.add_at_point(4, arm, force);
    let loads = GivenLoads {
        wrenches,
        added_inertia: None,
    };
    let pushed = robot
        .forward_dynamics_in(&loads, &q, &qd, &torques)
        .unwrap();
    let free = robot.forward_dynamics(&q, &qd, &torques).unwrap();
    // G (q̈_pushed − q̈_free) = J_tipᵀ f.
    let generalised = robot.mass_matrix(&q) * (pushed - free);
    let h = 1e-6;
    let expected = SVector::<f64, 7>::from_fn(|k, _| {
        let mut up = q;
        let mut down = q;
        up[k] += h;
        down[k] -= h;
        let column = (robot.head_position(&up) - robot.head_position(&down)) / (2.0 * h);
        column.dot(&force)
    });
    assert!(
        rel_err(generalised.iter(), expected.iter()) < 1e-7,
        "{generalised} vs {expected}"
    );
}

/// Newton's second law for the whole robot: the joint torques and constraint forces are
/// internal, so `N m p̈ + Σ M_a,i a_i = Σ f_i` (ground and external forces). With no added
/// inertia, `N m p̈` is the sum of the forces alone.
#[test]
fn the_robot_obeys_the_momentum_balance() {
    let mut rng = Rng::new(50);
    for _ in 0..10 {
        let params = random_params(&mut rng, 6);
        let robot = <snakepf::snake!(6)>::new(params).unwrap();
        let (q, qd) = random_state::<8>(&mut rng);
        let torques = rng.vector::<5>(-1.0, 1.0);
        let wrenches = random_wrenches::<6>(&mut rng);
        let loads = GivenLoads {
            wrenches,
            added_inertia: None,
        };
        let qdd = robot
            .forward_dynamics_in(&loads, &q, &qd, &torques)
            .unwrap();
        let ground = robot.link_friction_forces(&q, &qd);
        let total =
            Vector2::new(ground.column(0).sum(), ground.column(1).sum()) + wrenches.total_force();
        let momentum_rate = Vector2::new(qdd[6], qdd[7]) * robot.total_mass();
        assert!(rel_err(momentum_rate.iter(), total.iter()) < 1e-12);
    }
}

/// A model that reads the state: a drag on each link's centre-of-mass velocity and a spring
/// torque on the link angles' rates, computed from what `LinkKinematics` gives.
struct Drag {
    coefficient: f64,
}

impl<const N: usize> LinkForceModel<Const<N>> for Drag {
    fn add_wrenches(
        &self,
        links: &LinkKinematics<'_, Const<N>>,
        wrenches: &mut LinkWrenches<Const<N>>,
    ) {
        for i in 0..N {
            wrenches.add_at_centre(i, links.velocity(i) * -self.coefficient);
            wrenches.add_torque(i, -self.coefficient * links.angular_velocity(i));
        }
    }
}

#[test]
fn link_kinematics_give_the_models_view_of_the_robot() {
    let mut rng = Rng::new(60);
    let params = random_params(&mut rng, 5);
    let robot = <snakepf::snake!(5)>::new(params).unwrap();
    let (q, qd) = random_state::<7>(&mut rng);
    // A model that checks what it sees against the model's own kinematics.
    struct Probe {
        centres: nalgebra::SMatrix<f64, 5, 2>,
        velocities: nalgebra::SMatrix<f64, 5, 2>,
        angles: SVector<f64, 5>,
        rates: SVector<f64, 5>,
    }
    impl LinkForceModel<Const<5>> for Probe {
        fn add_wrenches(
            &self,
            links: &LinkKinematics<'_, Const<5>>,
            _: &mut LinkWrenches<Const<5>>,
        ) {
            for (i, centre) in links.centres().iter().enumerate() {
                let r = Vector2::new(self.centres[(i, 0)], self.centres[(i, 1)]);
                assert!((centre - r).norm() < 1e-12, "centre {i}");
                let v = Vector2::new(self.velocities[(i, 0)], self.velocities[(i, 1)]);
                assert!((links.velocity(i) - v).norm() < 1e-12, "velocity {i}");
                let t = Vector2::new(self.angles[i].cos(), self.angles[i].sin());
                assert!((links.tangent(i) - t).norm() < 1e-15);
                assert!(links.normal(i).dot(&t).abs() < 1e-15);
                assert_eq!(links.angular_velocity(i), self.rates[i]);
                // The front end's velocity: the centre's plus the rotation's.
                let tip = links.point_velocity(i, t * links.half_length());
                let expected = v + Vector2::new(-t.y, t.x) * (self.rates[i] * links.half_length());
                assert!((tip - expected).norm() < 1e-12);
            }
        }
    }
    let probe = Probe {
        centres: robot.link_positions(&q),
        velocities: robot.link_velocities(&q, &qd),
        angles: robot.link_angles(&q),
        rates: robot.link_angles(&qd),
    };
    robot
        .forward_dynamics_in(&probe, &q, &qd, &SVector::zeros())
        .unwrap();
}

/// Two models together are their wrenches' sum.
#[test]
fn models_compose_as_a_pair() {
    let mut rng = Rng::new(70);
    let robot = <snakepf::snake!(4)>::new(random_params(&mut rng, 4)).unwrap();
    let (q, qd) = random_state::<6>(&mut rng);
    let torques = rng.vector::<3>(-1.0, 1.0);
    let (a, b) = (
        random_wrenches::<4>(&mut rng),
        random_wrenches::<4>(&mut rng),
    );
    let given = |w, added| GivenLoads {
        wrenches: w,
        added_inertia: added,
    };
    let added = random_added::<4>(&mut rng);
    let mut sum = a;
    for i in 0..4 {
        sum.force[i] += b.force[i];
    }
    for (total, torque) in sum.torque.iter_mut().zip(b.torque) {
        *total += torque;
    }
    let pair = (given(a, Some(added)), given(b, None));
    let together = robot.forward_dynamics_in(&pair, &q, &qd, &torques).unwrap();
    let summed = robot
        .forward_dynamics_in(&given(sum, Some(added)), &q, &qd, &torques)
        .unwrap();
    assert!(rel_err(together.iter(), summed.iter()) < 1e-13);
}

#[test]
fn bad_loads_are_named_errors() {
    let robot = <snakepf::snake!(4)>::new(RobotParams::paper()).unwrap();
    let (q, qd) = (
        SVector::<f64, 6>::repeat(0.1),
        SVector::<f64, 6>::repeat(0.2),
    );
    let torques = SVector::<f64, 3>::zeros();
    let mut not_psd = [AddedInertia::zero(); 4];
    not_psd[2].translational = Matrix2::new(1.0, 2.0, 2.0, 1.0);
    let mut asymmetric = [AddedInertia::zero(); 4];
    asymmetric[0].translational = Matrix2::new(1.0, 0.5, 0.0, 1.0);
    let mut negative = [AddedInertia::zero(); 4];
    negative[3].rotational = -1e-3;
    for added in [not_psd, asymmetric, negative] {
        let loads = GivenLoads {
            wrenches: LinkWrenches::zeros(),
            added_inertia: Some(added),
        };
        match robot.forward_dynamics_in(&loads, &q, &qd, &torques) {
            Err(SnakeError::InvalidChoice { field, .. }) => assert_eq!(field, "added_inertia"),
            other => panic!("expected an added_inertia error, got {other:?}"),
        }
    }
    let mut wrenches = LinkWrenches::zeros();
    wrenches.add_torque(1, f64::NAN);
    let loads = GivenLoads {
        wrenches,
        added_inertia: None,
    };
    assert_eq!(
        robot.forward_dynamics_in(&loads, &q, &qd, &torques),
        Err(SnakeError::NonFiniteInput {
            argument: "link wrenches"
        })
    );
}

/// The closed loop: `simulate_in` with no loads is `simulate` to the bit; a drag of the world
/// slows the robot down, and the run stays finite.
#[test]
fn the_closed_loop_takes_a_world() {
    let mut scenario = Scenario::<4, 3, 6>::paper();
    scenario.simulation.duration = 20.0;
    let mut plain = Vec::new();
    simulate(&scenario, |s| plain.push(s.state.plant.q)).unwrap();
    // The run takes a scenario checked once; an invalid one has no checked form.
    let mut bad = scenario;
    bad.simulation.duration = -1.0;
    match bad.validated() {
        Err(SnakeError::InvalidParameter { field, .. }) => {
            assert_eq!(field, "simulation.duration");
        }
        other => panic!("expected an error naming simulation.duration, got {other:?}"),
    }
    let valid = scenario.validated().unwrap();
    let mut none = Vec::new();
    simulate_in(&valid, &NoLoads, &mut |s: &snakepf::Sample<3, 6>| {
        none.push(s.state.plant.q)
    })
    .unwrap();
    assert_eq!(plain.len(), none.len());
    for (a, b) in plain.iter().zip(&none) {
        for k in 0..6 {
            assert_eq!(a[k].to_bits(), b[k].to_bits());
        }
    }
    let mut dragged = Vec::new();
    simulate_in(
        &valid,
        &Drag { coefficient: 5.0 },
        &mut |s: &snakepf::Sample<3, 6>| dragged.push(s.state.plant.q),
    )
    .unwrap();
    let distance = |run: &[SVector<f64, 6>]| {
        let (first, last) = (run[0], run[run.len() - 1]);
        Vector2::new(last[4] - first[4], last[5] - first[5]).norm()
    };
    assert!(dragged.iter().all(|q| q.iter().all(|x| x.is_finite())));
    assert!(
        distance(&dragged) < 0.8 * distance(&plain),
        "drag: {} m against {} m",
        distance(&dragged),
        distance(&plain)
    );
}

/// The open-loop rollout takes a world too: with none it is `rollout` to the bit, with a
/// constant push on every link the robot's centre of mass accelerates by the push over its
/// mass (on top of what the ground does), checked against `forward_dynamics_in` stepped by
/// hand.
#[test]
fn the_rollout_takes_a_world() {
    let robot = <snakepf::snake!(4)>::new(RobotParams::paper()).unwrap();
    let initial = snakepf::PlantState {
        q: SVector::<f64, 6>::new(0.2, -0.1, 0.3, 0.5, 0.0, 0.0),
        qd: SVector::<f64, 6>::zeros(),
    };
    let torques = vec![SVector::<f64, 3>::new(0.05, -0.02, 0.01); 50];
    let collect = |world: Option<&GivenLoads<Const<4>>>| {
        let mut states = Vec::new();
        let record = |_, x: &snakepf::PlantState<6>| {
            states.push(*x);
            core::ops::ControlFlow::Continue(())
        };
        match world {
            None => snakepf::rollout(&robot, &initial, &torques, 1e-3, record),
            Some(w) => snakepf::rollout_in(&robot, w, &initial, &torques, 1e-3, record),
        }
        .unwrap();
        states
    };
    let plain = collect(None);
    let none = collect(Some(&GivenLoads {
        wrenches: LinkWrenches::zeros(),
        added_inertia: None,
    }));
    for (a, b) in plain.iter().zip(&none) {
        assert_eq!(a, b);
    }
    let mut wrenches = LinkWrenches::zeros();
    for i in 0..4 {
        wrenches.add_at_centre(i, Vector2::new(0.5, 0.0));
    }
    let push = GivenLoads {
        wrenches,
        added_inertia: None,
    };
    let pushed = collect(Some(&push));
    let mut x = initial;
    for input in &torques {
        x = snakepf::rk4_step(0.0, &x, 1e-3, |_, s: &snakepf::PlantState<6>| {
            Ok(snakepf::PlantState {
                q: s.qd,
                qd: robot.forward_dynamics_in(&push, &s.q, &s.qd, input)?,
            })
        })
        .unwrap();
    }
    assert_eq!(pushed.last().unwrap(), &x);
    assert!(pushed.last().unwrap().q[4] > plain.last().unwrap().q[4]);
}
