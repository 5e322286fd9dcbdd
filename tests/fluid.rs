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

/// Water with linear drag only, of the viscous ground's coefficients of `params`.
fn linear_drag(params: &RobotParams) -> Fluid {
    Fluid {
        drag: Drag {
            linear: DragCoefficients {
                ct: params.ct,
                cn: params.cn,
            },
            quadratic: DragCoefficients::default(),
        },
        ..Fluid::default()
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
        let fluid = linear_drag(&params);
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
    let scenario = scenario_from_json::<nalgebra::U4, nalgebra::U3, nalgebra::U6>(&text).unwrap();
    let fluid = scenario.robot.fluid.unwrap();
    assert_eq!(fluid.drag.linear.cn, 8.4);
    assert_eq!(fluid.drag.quadratic, DragCoefficients::default());
    assert_eq!((fluid.added_mass, fluid.current), (0.0, [0.0, 0.0]));
    assert_eq!(fluid.torque, FluidTorque::default());
    // Written back, the document keeps the fluid and no ground.
    let written = snakepf::io::scenario_to_json(&scenario).unwrap();
    assert!(written.contains("\"fluid\"") && !written.contains("\"ct\": 2"));
    assert_eq!(
        scenario_from_json::<nalgebra::U4, nalgebra::U3, nalgebra::U6>(&written).unwrap(),
        scenario
    );
    let field = |text: String| match scenario_from_json::<nalgebra::U4, nalgebra::U3, nalgebra::U6>(
        &text,
    ) {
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

/// The partial feedback linearisation in water does what eq. (26) promises on the model it was
/// computed from: the fluid's forward dynamics under its torques gives the commanded joint
/// accelerations and the unactuated accelerations it predicts, `θ̈_N = f_θN + β·ϑ` among them.
fn linearization_in_water_is_exact<const N: usize, const J: usize, const D: usize>(seed: u64) {
    let mut rng = Rng::new(seed);
    for _ in 0..6 {
        let params = random_params(&mut rng, N).in_fluid(water([0.0, 0.0]));
        let model = Snake::<N, J, D>::new(params).unwrap();
        let (q, qd) = random_state::<D>(&mut rng);
        let command = rng.vector::<J>(-3.0, 3.0);
        let pfl = model.partial_linearization(&q, &qd);
        let torques = pfl.joint_torques(&command);
        let qdd = model.forward_dynamics(&q, &qd, &torques).unwrap();
        let scale = 1.0 + command.amax();
        assert!(
            (qdd.fixed_rows::<J>(0) - command).amax() < 1e-10 * scale,
            "{qdd} vs {command}"
        );
        let unactuated = pfl.unactuated_acceleration(&command);
        assert!((qdd.fixed_rows::<3>(J) - unactuated).amax() < 1e-10 * scale);
        assert!((pfl.f[0] + pfl.beta.dot(&command) - qdd[J]).abs() < 1e-10 * scale);
        // β is the mass operator's alone: the same at rest as at this velocity.
        let at_rest = model.beta(&q);
        assert!((at_rest - pfl.beta).amax() < 1e-12 * (1.0 + pfl.beta.amax()));
        // M̄ is the torques' response to the joint accelerations: symmetric positive definite.
        let m_bar = pfl.m_bar();
        assert!((m_bar - m_bar.transpose()).amax() < 1e-12 * m_bar.amax());
        assert!(m_bar.cholesky().is_some());
        let predicted = m_bar * command + pfl.torque_offset();
        assert!((predicted - torques).amax() < 1e-12 * (1.0 + torques.amax()));
    }
}

#[test]
fn the_linearization_in_water_gives_the_commanded_joint_accelerations() {
    linearization_in_water_is_exact::<3, 2, 5>(41);
    linearization_in_water_is_exact::<4, 3, 6>(42);
    linearization_in_water_is_exact::<10, 9, 12>(43);
}

#[test]
fn the_linearization_in_water_without_added_mass_is_the_viscous_grounds() {
    let mut rng = Rng::new(8);
    for _ in 0..10 {
        let params = random_params(&mut rng, 5);
        let fluid = linear_drag(&params);
        let on_ground = <snakepf::snake!(5)>::new(params).unwrap();
        let in_water = <snakepf::snake!(5)>::new(params.in_fluid(fluid)).unwrap();
        let (q, qd) = random_state::<7>(&mut rng);
        let command = rng.vector::<4>(-3.0, 3.0);
        let (a, b) = (
            on_ground.partial_linearization(&q, &qd),
            in_water.partial_linearization(&q, &qd),
        );
        assert!(
            rel_err(b.f.iter(), a.f.iter()) < 1e-12,
            "{} vs {}",
            a.f,
            b.f
        );
        assert!(rel_err(b.beta.iter(), a.beta.iter()) < 1e-12);
        let (ta, tb) = (a.joint_torques(&command), b.joint_torques(&command));
        assert!(rel_err(tb.iter(), ta.iter()) < 1e-12, "{ta} vs {tb}");
        assert!((a.m_bar() - b.m_bar()).amax() < 1e-12 * a.m_bar().amax());
    }
}

#[test]
fn a_nominal_fluid_is_validated_and_knows_no_current() {
    use snakepf::{Compensator, Controller, ControllerConfig};
    let named = |fluid: Fluid| {
        let config = ControllerConfig::<nalgebra::U3> {
            nominal_fluid: Some(fluid),
            ..ControllerConfig::paper()
        };
        match Controller::<4, 3, 6>::new(RobotParams::paper(), config, Compensator::default()) {
            Err(error) => error.field_path().unwrap().to_string(),
            Ok(_) => panic!("accepted"),
        }
    };
    assert_eq!(
        named(water([0.0, 0.05])),
        "controller.nominal_fluid.current[1]"
    );
    let mut fluid = water([0.0, 0.0]);
    fluid.drag.linear.ct = -1.0;
    assert_eq!(named(fluid), "controller.nominal_fluid.drag.linear.ct");
    // A controller that believes in the water linearises in it.
    let config = ControllerConfig::<nalgebra::U3> {
        nominal_fluid: Some(water([0.0, 0.0])),
        ..ControllerConfig::paper()
    };
    let controller =
        Controller::<4, 3, 6>::new(RobotParams::paper(), config, Compensator::default()).unwrap();
    assert_eq!(
        controller.nominal_model().params().fluid,
        Some(water([0.0, 0.0]))
    );
}

/// Mean cross-track error (m) and speed along the path (m/s) over the last third of a run of
/// `scenario`, from its samples.
fn settled(scenario: &snakepf::Scenario<10, 9, 12>) -> (f64, f64) {
    let duration = scenario.simulation.duration;
    let (mut sum, mut count) = (0.0, 0usize);
    let (mut first, mut last) = (None, (0.0, 0.0));
    snakepf::simulate(scenario, |sample| {
        if sample.t >= duration * 2.0 / 3.0 {
            let frame = sample.output.heading.frame;
            sum += frame.cross_track;
            count += 1;
            first.get_or_insert((sample.t, frame.along_track));
            last = (sample.t, frame.along_track);
        }
    })
    .unwrap();
    let (t0, s0) = first.unwrap();
    (sum / count as f64, (last.1 - s0) / (last.0 - t0))
}

#[test]
fn the_swimming_preset_crosses_its_current_onto_the_path_with_integral_los_only() {
    let preset = snakepf::Scenario::<10, 9, 12>::preset("swimming").unwrap();
    assert_eq!(snakepf::preset_link_count("swimming"), Some(10));
    assert_eq!(preset.robot.fluid.unwrap().current, [0.0, 0.05]);
    assert_eq!(preset.controller.nominal_fluid.unwrap().current, [0.0, 0.0]);
    assert_eq!(preset.controller.gait.envelope, snakepf::Envelope::Eel);
    // Still water: the speed the example reports (examples/swimming.py, 0.247 m/s).
    let mut still = preset;
    still.robot.fluid.as_mut().unwrap().current = [0.0, 0.0];
    let (offset, speed) = settled(&still);
    assert!((speed - 0.247).abs() < 0.002, "{speed}");
    assert!(offset.abs() < 0.01, "{offset}");
    // Integral LOS: on the path across the current.
    let (offset, across) = settled(&preset);
    assert!(offset.abs() < 0.01, "{offset}");
    assert!(across > 0.9 * speed, "{across}");
    // Plain LOS: left downstream where the heading into the current balances it,
    // e = Δ V / sqrt(U² − V²).
    let mut plain = preset;
    plain.controller.guidance.integral_gain = 0.0;
    let (offset, _) = settled(&plain);
    let look_ahead = preset.controller.guidance.look_ahead;
    let predicted = look_ahead * 0.05 / (speed * speed - 0.05 * 0.05).sqrt();
    assert!(
        offset > 0.2 && (offset - predicted).abs() < 0.1 * predicted,
        "{offset} vs {predicted}"
    );
}

#[test]
fn the_eel_envelope_grows_towards_the_tail() {
    let gait = snakepf::Gait {
        envelope: snakepf::Envelope::Eel,
        ..snakepf::Gait::paper()
    };
    let lateral = snakepf::Gait::paper().reference(nalgebra::Const::<9>, 0.7);
    let eel = gait.reference(nalgebra::Const::<9>, 0.7);
    for i in 0..9 {
        // φ_i = α (N − i)/(N + 1) sin(ωt + (i − 1)δ), joint i = 1 … N − 1 from the tail.
        let factor = (10 - (i + 1)) as f64 / 11.0;
        assert!((eel.s[i] - factor * lateral.s[i]).abs() < 1e-15);
        assert!((eel.s_dot[i] - factor * lateral.s_dot[i]).abs() < 1e-15);
        assert!((eel.s_ddot[i] - factor * lateral.s_ddot[i]).abs() < 1e-15);
    }
    // In a document: "eel" by name; absent, the paper's lateral undulation.
    let text = r#"{"robot": {"n_links": 4, "link_mass": 0.5, "half_length": 0.1, "link_inertia": 0.0016, "ct": 2, "cn": 20}, "controller": {"gait": {"envelope": "eel"}}}"#;
    let scenario =
        snakepf::io::scenario_from_json::<nalgebra::U4, nalgebra::U3, nalgebra::U6>(text).unwrap();
    assert_eq!(scenario.controller.gait.envelope, snakepf::Envelope::Eel);
    assert_eq!(
        scenario.controller.gait.amplitude,
        snakepf::Gait::paper().amplitude
    );
    let lateral = text.replace(r#"{"envelope": "eel"}"#, "{}");
    let scenario =
        snakepf::io::scenario_from_json::<nalgebra::U4, nalgebra::U3, nalgebra::U6>(&lateral)
            .unwrap();
    assert_eq!(scenario.controller.gait, snakepf::Gait::paper());
}
