//! Water (`snake_core::fluid`, docs/model.md §11): the fluid's forward dynamics against an
//! independent evaluation (the link forces written out and mapped through the link Jacobians,
//! the added mass in the mass matrix), the limits the papers state (linear drag alone is the
//! viscous ground; a robot drifting with the current feels nothing; sideways in still water a
//! straight robot decelerates link by link), exact Jacobians against finite differences, the
//! published coefficients, and named errors.

mod common;

use common::reference::Reference;
use common::{Rng, random_params, random_state, rel_err, to_dyn};
use nalgebra::{DVector, Matrix2, SMatrix, SVector};
use snakepf::fluid::{Drag, DragCoefficients, EllipticLinks, Fluid, FluidTorque};
use snakepf::{Friction, Ground, RobotParams, Snake};

/// Kelasidi's coefficients (the issue's numbers) with a current.
fn water(current: [f64; 2]) -> Fluid {
    let drag = DragCoefficients {
        ct: 0.2639,
        cn: 8.4,
    };
    Fluid {
        drag: Drag {
            linear: drag,
            quadratic: drag,
        },
        added_mass: 0.3958,
        torque: FluidTorque {
            added_inertia: 2.2988e-7,
            linear: 4.3103e-4,
            quadratic: 2.2629e-5,
        },
        current,
    }
}

/// The robot without ground friction (in water the fluid is the only medium).
fn floating(params: RobotParams) -> RobotParams {
    params.with_ground(Ground::viscous(Friction { ct: 0.0, cn: 0.0 }))
}

/// The fluid's link forces and torques at `(q, q̇)`, written out from the formulas of the
/// module documentation with the reference's kinematics: `(f_x, f_y, τ)` per link.
fn fluid_wrenches(
    reference: &Reference,
    fluid: &Fluid,
    q: &DVector<f64>,
    qd: &DVector<f64>,
) -> (DVector<f64>, DVector<f64>, DVector<f64>) {
    let n = q.len() - 2;
    let theta = reference.angles(q);
    let theta_dot = reference.angles(qd); // θ is linear in q
    let (jx, jy) = reference.jacobians(q);
    let (vx, vy) = (&jx * qd, &jy * qd);
    let [cx, cy] = fluid.current;
    let (lin, quad) = (fluid.drag.linear, fluid.drag.quadratic);
    let (mut fx, mut fy, mut tz) = (DVector::zeros(n), DVector::zeros(n), DVector::zeros(n));
    for i in 0..n {
        let (s, c) = theta[i].sin_cos();
        let (rx, ry) = (vx[i] - cx, vy[i] - cy);
        let vt = c * rx + s * ry;
        let vn = -s * rx + c * ry;
        let w = theta_dot[i];
        let ft = -lin.ct * vt - quad.ct * vt * vt.abs();
        let fnormal =
            -lin.cn * vn - quad.cn * vn * vn.abs() - fluid.added_mass * w * (c * cx + s * cy);
        fx[i] = c * ft - s * fnormal;
        fy[i] = s * ft + c * fnormal;
        tz[i] = -fluid.torque.linear * w - fluid.torque.quadratic * w * w.abs();
    }
    (fx, fy, tz)
}

fn agrees_with_the_independent_evaluation<const N: usize, const J: usize, const D: usize>(
    seed: u64,
) {
    let mut rng = Rng::new(seed);
    for case in 0..8 {
        // Half the cases on a floating robot, half with the ground acting too.
        let params = random_params(&mut rng, N);
        let params = if case % 2 == 0 {
            floating(params)
        } else {
            params
        };
        let robot = Snake::<N, J, D>::new(params).unwrap();
        let reference = Reference::new(params);
        let (q, qd) = random_state::<D>(&mut rng);
        let torques = rng.vector::<J>(-1.0, 1.0);
        let fluid = water([rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2)]);
        let qdd = robot
            .forward_dynamics_in(&fluid, &q, &qd, &torques)
            .unwrap();
        let (fx, fy, tz) = fluid_wrenches(&reference, &fluid, &to_dyn(&q), &to_dyn(&qd));
        let added = vec![Matrix2::new(0.0, 0.0, 0.0, fluid.added_mass); N];
        let rotational = vec![fluid.torque.added_inertia; N];
        let expected = reference.forward_dynamics_loaded(
            &to_dyn(&q),
            &to_dyn(&qd),
            &to_dyn(&torques),
            &fx,
            &fy,
            &tz,
            &added,
            &rotational,
        );
        let error = rel_err(qdd.iter(), expected.iter());
        assert!(
            error < 1e-12,
            "N={N}, case {case}: relative error {error:e}"
        );
    }
}

#[test]
fn forward_dynamics_in_water_agrees_with_the_independent_evaluation() {
    agrees_with_the_independent_evaluation::<3, 2, 5>(31);
    agrees_with_the_independent_evaluation::<4, 3, 6>(32);
    agrees_with_the_independent_evaluation::<10, 9, 12>(33);
}

#[test]
fn linear_drag_alone_is_the_viscous_ground() {
    let mut rng = Rng::new(7);
    for _ in 0..10 {
        let params = random_params(&mut rng, 5);
        let on_ground = <snakepf::snake!(5)>::new(params).unwrap();
        let in_water = <snakepf::snake!(5)>::new(floating(params)).unwrap();
        let fluid = Fluid {
            drag: Drag {
                linear: DragCoefficients {
                    ct: params.ct,
                    cn: params.cn,
                },
                quadratic: DragCoefficients::default(),
            },
            ..Fluid::default()
        };
        let (q, qd) = random_state::<7>(&mut rng);
        let torques = rng.vector::<4>(-1.0, 1.0);
        let a = on_ground.forward_dynamics(&q, &qd, &torques).unwrap();
        let b = in_water
            .forward_dynamics_in(&fluid, &q, &qd, &torques)
            .unwrap();
        assert!(rel_err(b.iter(), a.iter()) < 1e-12, "{a} vs {b}");
    }
}

#[test]
fn a_robot_drifting_with_the_current_feels_no_force() {
    let robot = <snakepf::snake!(6)>::new(floating(RobotParams {
        n_links: 6,
        ..RobotParams::paper()
    }))
    .unwrap();
    let fluid = water([0.07, -0.03]);
    let mut rng = Rng::new(5);
    for _ in 0..5 {
        // Any shape, not turning, moving with the water.
        let mut q = rng.vector::<8>(-1.0, 1.0);
        q[6] = rng.uniform(-3.0, 3.0);
        let mut qd = SVector::<f64, 8>::zeros();
        qd[6] = 0.07;
        qd[7] = -0.03;
        let qdd = robot
            .forward_dynamics_in(&fluid, &q, &qd, &SVector::zeros())
            .unwrap();
        assert!(qdd.amax() < 1e-15, "{qdd}");
    }
}

#[test]
fn sideways_in_still_water_each_link_decelerates_with_its_added_mass() {
    let params = floating(RobotParams {
        n_links: 4,
        link_mass: 0.6597,
        half_length: 0.07,
        ..RobotParams::paper()
    });
    let robot = <snakepf::snake!(4)>::new(params).unwrap();
    let fluid = water([0.0, 0.0]);
    for v in [-0.3, 0.05, 0.2] {
        // Straight along +x, moving along +y (across every link) at v.
        let qd = SVector::<f64, 6>::from([0.0, 0.0, 0.0, 0.0, 0.0, v]);
        let qdd = robot
            .forward_dynamics_in(&fluid, &SVector::zeros(), &qd, &SVector::zeros())
            .unwrap();
        let (cn, cn2) = (fluid.drag.linear.cn, fluid.drag.quadratic.cn);
        let expected = (-cn * v - cn2 * v * v.abs()) / (params.link_mass + fluid.added_mass);
        assert!(
            (qdd[5] - expected).abs() < 1e-13 * expected.abs(),
            "v = {v}"
        );
        assert!(qdd.fixed_rows::<5>(0).amax() < 1e-15);
    }
}

#[test]
fn jacobians_in_water_match_central_differences() {
    let robot = <snakepf::snake!(4)>::new(floating(RobotParams::paper())).unwrap();
    let fluid = water([0.05, 0.02]);
    let mut rng = Rng::new(11);
    let central = |x: &SVector<f64, 6>, f: &dyn Fn(&SVector<f64, 6>) -> SVector<f64, 6>| {
        let h = 1e-6;
        SMatrix::<f64, 6, 6>::from_fn(|i, k| {
            let (mut plus, mut minus) = (*x, *x);
            plus[k] += h;
            minus[k] -= h;
            (f(&plus)[i] - f(&minus)[i]) / (2.0 * h)
        })
    };
    for _ in 0..5 {
        let q = rng.vector::<6>(-0.8, 0.8);
        let qd = rng.vector::<6>(-0.6, 0.6);
        let tau = rng.vector::<3>(-0.3, 0.3);
        let jac = robot
            .forward_dynamics_jacobians_in(&fluid, &q, &qd, &tau)
            .unwrap();
        let f = |q: &SVector<f64, 6>, qd: &SVector<f64, 6>| {
            robot.forward_dynamics_in(&fluid, q, qd, &tau).unwrap()
        };
        assert_eq!(jac.qdd, f(&q, &qd));
        let wrt_q = central(&q, &|x| f(x, &qd));
        let wrt_qd = central(&qd, &|x| f(&q, x));
        assert!(
            (wrt_q - jac.wrt_q).amax() < 1e-6 * jac.wrt_q.amax(),
            "∂q̈/∂q"
        );
        assert!(
            (wrt_qd - jac.wrt_qd).amax() < 1e-6 * jac.wrt_qd.amax(),
            "∂q̈/∂q̇"
        );
    }
}

#[test]
fn the_coefficients_of_elliptic_links_are_the_published_ones() {
    let fluid = Fluid::of_elliptic_links(&EllipticLinks::in_water(0.07, (0.03, 0.05))).unwrap();
    let published = water([0.0, 0.0]);
    // To the four significant digits published: within half a unit of the last one.
    let close = |a: f64, b: f64| (a - b).abs() <= 0.5 * 10f64.powi(b.log10().floor() as i32 - 3);
    assert!(close(fluid.drag.linear.ct, published.drag.linear.ct));
    assert!(close(fluid.drag.linear.cn, published.drag.linear.cn));
    assert_eq!(fluid.drag.quadratic, fluid.drag.linear);
    assert!(close(fluid.added_mass, published.added_mass));
    assert!(close(
        fluid.torque.added_inertia,
        published.torque.added_inertia
    ));
    assert!(close(fluid.torque.linear, published.torque.linear));
    assert!(close(fluid.torque.quadratic, published.torque.quadratic));
    assert_eq!(fluid.current, [0.0, 0.0]);
    let flat = EllipticLinks {
        semi_axes: (0.0, 0.05),
        ..EllipticLinks::in_water(0.07, (0.03, 0.05))
    };
    let error = Fluid::of_elliptic_links(&flat).unwrap_err();
    assert_eq!(error.field_path().unwrap().to_string(), "semi_axes[0]");
}

#[test]
fn bad_fluids_are_named() {
    let named = |fluid: Fluid| match fluid.validate() {
        Err(error) => error.field_path().unwrap().to_string(),
        Ok(()) => panic!("accepted"),
    };
    let mut fluid = water([0.0, 0.0]);
    fluid.drag.quadratic.cn = -1.0;
    assert_eq!(named(fluid), "robot.fluid.drag.quadratic.cn");
    let mut fluid = water([0.0, 0.0]);
    fluid.torque.added_inertia = f64::NAN;
    assert_eq!(named(fluid), "robot.fluid.torque.added_inertia");
    assert_eq!(named(water([0.1, f64::INFINITY])), "robot.fluid.current[1]");
    assert!(water([0.1, -0.2]).validate().is_ok());
}

#[test]
fn a_robot_in_its_fluid_is_the_floating_robot_in_that_world_bit_for_bit() {
    let fluid = water([0.02, -0.05]);
    let swimming = <snakepf::snake!(4)>::new(RobotParams::paper().in_fluid(fluid)).unwrap();
    let floating = <snakepf::snake!(4)>::new(floating(RobotParams::paper())).unwrap();
    let mut rng = Rng::new(3);
    for _ in 0..5 {
        let (q, qd) = random_state::<6>(&mut rng);
        let tau = rng.vector::<3>(-1.0, 1.0);
        assert_eq!(
            swimming.forward_dynamics(&q, &qd, &tau).unwrap(),
            floating.forward_dynamics_in(&fluid, &q, &qd, &tau).unwrap()
        );
        assert_eq!(
            swimming.forward_dynamics_jacobians(&q, &qd, &tau).unwrap(),
            floating
                .forward_dynamics_jacobians_in(&fluid, &q, &qd, &tau)
                .unwrap()
        );
    }
}

#[test]
fn robot_fluid_in_a_document_with_its_defaults_and_named_errors() {
    use snakepf::io::scenario_from_json;
    let robot = r#""n_links": 4, "link_mass": 0.6597, "half_length": 0.07, "link_inertia": 0.0016"#;
    let text = format!(
        r#"{{"robot": {{{robot}, "fluid": {{"drag": {{"linear": {{"ct": 0.2639, "cn": 8.4}}}}}}}}}}"#
    );
    let scenario = scenario_from_json::<4, 3, 6>(&text).unwrap();
    let fluid = scenario.robot.fluid.unwrap();
    assert_eq!(fluid.drag.linear.cn, 8.4);
    assert_eq!(fluid.drag.quadratic, DragCoefficients::default());
    assert_eq!((fluid.added_mass, fluid.current), (0.0, [0.0, 0.0]));
    assert_eq!(fluid.torque, FluidTorque::default());
    // Written back, the document keeps the fluid and no ground.
    let written = snakepf::io::scenario_to_json(&scenario).unwrap();
    assert!(written.contains("\"fluid\"") && !written.contains("\"ct\": 2"));
    assert_eq!(scenario_from_json::<4, 3, 6>(&written).unwrap(), scenario);
    let field = |text: String| match scenario_from_json::<4, 3, 6>(&text) {
        Err(snakepf::io::ScenarioError::Invalid(error)) => error.field_path().unwrap().to_string(),
        Err(snakepf::io::ScenarioError::Parse { path, .. }) => path,
        Err(other) => panic!("{other:?}"),
        Ok(_) => panic!("accepted: {text}"),
    };
    let both = text.replace("\"fluid\"", "\"ct\": 2.0, \"cn\": 20.0, \"fluid\"");
    assert_eq!(field(both), "robot.fluid");
    let negative = text.replace("8.4", "-8.4");
    assert_eq!(field(negative), "robot.fluid.drag.linear.cn");
    let current = text.replace("}}}}", "}}, \"current\": [0.1]}}");
    assert_eq!(field(current), "robot.fluid.current");
}

#[test]
fn the_papers_controller_swims_a_robot_in_still_water() {
    let mut scenario = snakepf::Scenario::<10, 9, 12>::paper();
    let kelasidi = RobotParams {
        n_links: 10,
        link_mass: 0.6597,
        half_length: 0.07,
        ..RobotParams::paper()
    };
    let fluid = Fluid::of_elliptic_links(&EllipticLinks::in_water(0.07, (0.03, 0.05))).unwrap();
    scenario.robot = kelasidi.in_fluid(fluid);
    scenario.simulation.duration = 20.0;
    let mut last = None;
    snakepf::simulate(&scenario, |s| last = Some(*s)).unwrap();
    let last = last.unwrap();
    // Forward along the path, and towards it from 5 m to its right.
    let start = scenario.initial.q;
    assert!(
        last.state.plant.q[10] - start[10] > 0.05,
        "{}",
        last.state.plant.q
    );
    assert!(last.state.plant.q.iter().all(|x| x.is_finite()));
}
